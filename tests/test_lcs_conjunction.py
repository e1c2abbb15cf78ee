"""The full classifier systems (host.classifiers.lcs): Holland's bucket brigade (message
list, posting, bids) and the default chain system, on the conjunction-of-orders task the
one-population-per-order GA cannot learn."""

import numpy as np
import pytest

from host.classifiers import ga as clf
from host.classifiers import point_classes as pc
from host.classifiers.ga import _pack, message_matrix
from host.classifiers.lcs import (
    DECIDER,
    POSTER,
    BucketBrigadeConfig,
    BucketBrigadeSystem,
    ClassifierSystem,
    train_with_restarts,
)
from host.errors import UserError


def words_of(messages):
    return [int(w) for w in _pack(message_matrix(messages)[:, :41])]


def tiny_chain(**config):
    """Four classifiers: poster 0 passes message bit 40 into a 1-bit tag; decider 1 reads
    tag 1 and says class 1; decider 2 reads tag 0 and says class 0; poster 3 never matches."""
    cfg = BucketBrigadeConfig(population=4, tag_bits=1, ga_offspring=1, crowding_factor=1,
                    bid_noise=0.0, covering=False, **config)
    cs = BucketBrigadeSystem(cfg, seed=0)
    cs.env[:] = 2
    cs.env[3, 0] = 1                       # bit 0 is 0 in the messages below
    cs.tag[:] = 2
    cs.tag[1, 0], cs.tag[2, 0] = 1, 0
    cs.kind[:] = [POSTER, DECIDER, DECIDER, POSTER]
    cs.action[:] = [0, 1, 0, 0]
    cs.out[0, 0] = 40                      # pass bit 40 through
    cs.out[3, 0] = -1
    cs.strength[:] = 10.0
    cs._refresh()
    return cs


def message(bit40: int, class_bit: int) -> str:
    return "0" * 40 + str(bit40) + str(class_bit)


def test_a_poster_passes_a_message_bit_through_and_the_decider_reading_it_decides():
    cs = tiny_chain()
    for bit in (0, 1):
        ep = cs.episode(words_of([message(bit, 0), message(0, 0)]), learn=False)
        assert list(ep.posted[0]) == [bit] and ep.posted[0][bit] == [0]
        assert ep.decision == bit and ep.winner == (1 if bit else 2)


def test_the_bucket_brigade_pays_bids_back_across_message_order_and_rewards_the_decider():
    cs = tiny_chain(tax=0.0, bid=0.1, reward=10.0, penalty=10.0)
    spec0 = 0.0                   # poster 0 specifies nothing
    spec1 = 1 / 42                # decider 1 specifies its tag bit: 1 of 41 + 1 positions
    bid0 = 0.1 * 10 * (1 + spec0) / 2
    bid1 = 0.1 * 10 * (1 + spec1) / 2
    ep = cs.episode(words_of([message(1, 1), message(0, 1)]), label=1, learn=True)
    assert ep.decision == 1
    # poster 0: pays its bid to the environment, is paid the decider's bid
    assert cs.strength[0] == pytest.approx(10 - bid0 + bid1)
    # decider 1: pays its bid to its supplier, earns the reward
    assert cs.strength[1] == pytest.approx(10 - bid1 + 10)
    assert cs.strength[2] == pytest.approx(10) and cs.strength[3] == pytest.approx(10)
    # a wrong decision costs the penalty
    cs.action[1] = 0
    before = cs.strength[1]
    cs.episode(words_of([message(1, 1), message(0, 1)]), label=1, learn=True)
    bid1b = 0.1 * before * (1 + spec1) / 2
    assert cs.strength[1] == pytest.approx(before - bid1b - 10)


def test_the_tax_takes_a_fraction_of_every_strength_each_step():
    cs = tiny_chain(tax=0.1)
    cs.kind[:] = POSTER      # nobody decides: only the tax and the posters' bids move
    cs._refresh()
    cs.strength[3] = 5.0
    cs.episode(words_of([message(0, 0), message(0, 0)]), label=0, learn=True)
    assert cs.strength[3] == pytest.approx(5.0 * 0.9 * 0.9)


def test_the_genetic_step_keeps_the_shares_of_posters_and_deciders():
    cs = BucketBrigadeSystem(BucketBrigadeConfig(population=60, ga_offspring=6), seed=3)
    posters = int((cs.kind == POSTER).sum())
    for _ in range(20):
        cs.strength[:] = np.random.default_rng(_).random(60) * 10 + 0.1
        cs.genetic_step()
    assert int((cs.kind == POSTER).sum()) == posters
    assert set(np.unique(cs.env)) <= {0, 1, 2} and set(np.unique(cs.tag)) <= {0, 1, 2}


def test_runs_are_deterministic_for_a_seed():
    imgs = pc.messages_for_images(pc.conjunction_of_orders(10, seed=0), source="reference")
    cfg = BucketBrigadeConfig(population=60, ga_offspring=6)
    a = BucketBrigadeSystem(cfg, seed=5).train(imgs, episodes=300)
    b = BucketBrigadeSystem(cfg, seed=5).train(imgs, episodes=300)
    assert (a.strength == b.strength).all() and (a.env == b.env).all()
    c = ClassifierSystem(seed=5).train(imgs, episodes=300)
    d = ClassifierSystem(seed=5).train(imgs, episodes=300)
    assert (c.pop.p == d.pop.p).all() and c.chain() == d.chain()


def test_the_lcs_learns_the_conjunction_of_two_orders_that_the_per_order_ga_cannot():
    # the messages come from Pebble_Pond on the emulated array
    train = pc.messages_for_images(pc.conjunction_of_orders(100, seed=1), source="array")
    test_classes = pc.conjunction_of_orders(100, seed=2)
    test = pc.messages_for_images(test_classes, source="array")
    per_order = clf.evolve_orders(train, population=200, generations=300, dont_care_rate=0.6,
                                  record_every=100)
    assert per_order.accuracy(test, test_classes.labels) <= 0.65
    cs = ClassifierSystem(seed=2).train(train, episodes=10000)
    assert cs.accuracy(test, test_classes.labels) >= 0.95
    # the chain carries the first message's orientation: its poster passes one of the
    # theta bits that differ between 0 and 90 degrees (34, 36, 37, 39)
    assert any(cs.chain()[0].endswith(f"passes bit {b}") for b in (34, 36, 37, 39))


@pytest.mark.slow
def test_the_default_system_forms_the_chain_on_three_seeds_drawn_now():
    # A run fails when no poster with an informative bit gets its deciders to 90 % on the
    # validation images: measured 40 of 40 runs on seeds drawn at random
    # (docs/classifier.md); computed p <= 0.7 % (0.82 ** 25, the bound before the sources
    # were spread; about 0.1 % now).  At p = 0.7 % two failures of three have probability
    # 3 p^2 = 0.015 %, so asserting at least 2 of 3 holds with > 99.9 % probability.
    # With the joint poster search (the default now) a run fails only when its deciders
    # do not learn: 0 failures in 60 runs (docs/classifier.md), p < 5 % at 95 %
    # confidence, two of three below 0.75 %.
    seeds = [int(s) for s in np.random.default_rng().integers(0, 2**31 - 1, 3)]
    print("seeds", seeds)
    ok = []
    for seed in seeds:
        train = pc.messages_for_images(pc.conjunction_of_orders(100, seed=seed % 100003),
                                       source="reference")
        test_classes = pc.conjunction_of_orders(100, seed=seed % 100003 + 1)
        test = pc.messages_for_images(test_classes, source="reference")
        cs = ClassifierSystem(seed=seed).train(train, episodes=10000)
        ok.append(cs.accuracy(test, test_classes.labels) >= 0.95)
    print("held-out >= 95 %:", ok)
    assert sum(ok) >= 2, (seeds, ok)


@pytest.mark.parametrize("kwargs, text", [
    (dict(population=2), "too small"),
    (dict(population=10, ga_offspring=4, crowding_factor=4), "too small for the selection"),
    (dict(tag_bits=0), "tag_bits"),
    (dict(mutation_rate=2.0), "outside 0..1"),
])
def test_bad_configurations_are_user_errors(kwargs, text):
    with pytest.raises(UserError, match=text):
        BucketBrigadeSystem(BucketBrigadeConfig(**kwargs))


def test_images_with_mixed_class_bits_are_a_user_error():
    with pytest.raises(UserError, match="disagree"):
        BucketBrigadeSystem(BucketBrigadeConfig(population=20, ga_offspring=2)).train(
            [[message(0, 0), message(0, 1)]], episodes=1)


def test_restarts_drop_unpromising_systems_and_keep_the_best():
    imgs = pc.messages_for_images(pc.conjunction_of_orders(10, seed=0), source="reference")
    cfg = BucketBrigadeConfig(population=40, ga_offspring=4)
    # nothing is promising: every chunk is a fresh system, the best by training accuracy
    r = train_with_restarts(imgs, episodes=600, restart_every=200, promising=1.1, target=1.1,
                            config=cfg, seed=1)
    assert r.seeds == [1000, 1001, 1002] and r.episodes == 600
    assert r.system.accuracy(imgs) == max(r.training_accuracy)
    # everything reaches the target: one system gets the whole budget
    r = train_with_restarts(imgs, episodes=600, restart_every=200, target=0.0, config=cfg,
                            seed=1)
    assert r.seeds == [1000] and r.episodes == 600 and r.system.episodes == 600
