"""The chain system on chains of three and four steps: the joint poster screen
(host.classifiers.poster_search) and a seeded slice of the conjunction of 3 and 4 orders."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.classifiers import point_classes as pc
from host.classifiers.chains import ChainConfig, ChainSystem
from host.classifiers.poster_search import count_combinations, screen
from host.errors import UserError


@given(st.integers(0, 2**32 - 1), st.integers(2, 4))
def test_the_screen_finds_a_planted_parity_of_one_bit_per_message(seed, n):
    rng = np.random.default_rng(seed)
    bits = [rng.integers(0, 2, (96, 41)) for _ in range(n)]
    planted = [int(p) for p in rng.integers(0, 41, n)]
    y = np.bitwise_xor.reduce([b[:, p] for b, p in zip(bits, planted)])
    positions = [[*rng.permutation(12).tolist(), p] for p in planted]
    positions = [sorted(set(p)) for p in positions]
    best, purity = screen(bits, y, positions, keep=3)[0]
    assert purity == 1.0
    # the best combination explains the labels exactly (the planted one, or one that the
    # data cannot tell from it)
    got = np.bitwise_xor.reduce([b[:, p] for b, p in zip(bits, best)])
    assert (got == y).all() or (got == 1 - y).all()


def test_the_screen_ranks_best_first_and_refuses_too_many_combinations():
    rng = np.random.default_rng(0)
    bits = [rng.integers(0, 2, (64, 41)) for _ in range(3)]
    y = bits[0][:, 1] ^ bits[1][:, 2] ^ bits[2][:, 3]
    ranked = screen(bits, y, [range(8)] * 3, keep=10)
    purities = [p for _, p in ranked]
    assert purities == sorted(purities, reverse=True) and purities[0] == 1.0
    assert max(purities[1:]) < 0.9             # one bit missing: no better than a few cells
    assert count_combinations([range(41)] * 4) == 41 ** 4
    with pytest.raises(UserError, match="combinations"):
        screen(bits, y, [range(41)] * 3, limit=1000)


def test_a_bad_search_is_a_user_error():
    with pytest.raises(UserError, match="search"):
        ChainConfig(search="both").check()


def _run(orders: int, seed: int) -> float:
    train = pc.messages_for_images(pc.conjunction_of_orders(100, seed=seed % 100003,
                                                            orders=orders), source="reference")
    test_c = pc.conjunction_of_orders(100, seed=seed % 100003 + 1, orders=orders)
    test = pc.messages_for_images(test_c, source="reference")
    cs = ChainSystem(seed=seed).train(train, episodes=10000)
    return cs.accuracy(test, test_c.labels)


@pytest.mark.slow
@pytest.mark.parametrize("orders", [3, 4])
def test_chains_of_three_and_four_steps_form_on_a_seed_drawn_now(orders):
    # A run fails (1) when the screen's best combination does not carry the class: with
    # 160 training images in 2^orders cells, a combination missing one step's bit scores
    # near 0.6, a spurious perfect one has probability below 2^-100, and every varying
    # position has a poster (32 posters >= 28 positions), so this does not happen; or (2)
    # when the deciders do not reach 95 % held out in 10000 episodes.  Measured on seeds
    # drawn at random (docs/classifier.md): 20 of 20 runs at three orders and 20 of 20 at
    # four (worst 0.995), and 20 of 20 at two: 0 failures in 60 runs bounds the failure
    # rate below 5 % at 95 % confidence by measurement alone (the margins, 0.995 and
    # above against 0.95, say far less).  One run per order keeps each test under half a
    # minute.
    seed = int(np.random.default_rng().integers(0, 2**31 - 1))
    print("seed", seed)
    acc = _run(orders, seed)
    print(f"{orders} orders: held-out {acc:.3f}")
    assert acc >= 0.95, (seed, acc)
