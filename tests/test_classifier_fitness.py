"""The seed's fitness, message encoding and bad input of host.classifier."""

import numpy as np
import pytest
from hypothesis import given

from host.classifiers import ga as clf
from host.errors import UserError
from tests.strategies import classifier_messages, classifier_strings


def naive_fitness(c: str, messages: list[str]) -> float:
    """The seed's two components, one message at a time, straight from classifier.md."""
    L = len(c)
    score = 0
    matched_bits = []
    for m in messages:
        if all(a == "#" or a == b for a, b in zip(c[:-1], m[:-1])):
            score += L if c[-1] == m[-1] else -L
        matched_bits.append(sum(a == "#" or a == b for a, b in zip(c, m)))
    return score + sum(matched_bits) / len(messages)


def test_the_six_seed_messages_are_the_printed_decimal_fields_in_their_widths():
    m = clf.SEED_ORDER1_MESSAGES
    assert len(m) == 6 and all(len(s) == 42 for s in m)
    assert clf.fields_of_message(m[0]) == dict(t=0, i=0, j=2, x=5, y=5, waves=0, theta=135,
                                               **{"class": 0})
    assert clf.fields_of_message(m[4]) == dict(t=0, i=0, j=1, x=8, y=7, waves=0, theta=45,
                                               **{"class": 1})
    # theta 45 is 00101101 and 135 is 10000111 in 8 bits, the last field before the class
    assert m[3][33:41] == "00101101" and m[0][33:41] == "10000111"


def test_the_seeds_worked_example_scores_3_times_42_plus_40():
    # class 1 predicted; j = 0001 and theta's first bit 0: each class-0 message mismatches
    # j twice, theta once and the class bit: 38 matched bits, class-1 messages 42
    c = ["#"] * 42
    c[11:15] = "0001"
    c[33] = "0"
    c[41] = "1"
    c = "".join(c)
    assert clf.fitness(c, clf.SEED_ORDER1_MESSAGES) == 3 * 42 + 40 == 166
    assert clf.classifies_all(c, clf.SEED_ORDER1_MESSAGES)


def test_a_wrong_classification_costs_l_points():
    m = clf.SEED_ORDER1_MESSAGES
    everything_is_1 = "#" * 41 + "1"
    # 3 correct, 3 incorrect; matches 42 bits of class 1 and 41 of class 0
    assert clf.fitness(everything_is_1, m) == 0 * 42 + (3 * 42 + 3 * 41) / 6


@given(classifier_strings(), classifier_messages())
def test_vectorised_fitness_equals_the_one_message_at_a_time_definition(c, messages):
    assert clf.fitness(c, messages) == pytest.approx(naive_fitness(c, messages), abs=1e-9)


@given(classifier_messages(min_size=2, both_classes=True))
def test_fitness_many_scores_every_row_like_fitness(messages):
    rng = np.random.default_rng(len(messages))
    pop = ["".join(rng.choice(list("01##"), 41)) + "01"[k % 2] for k in range(7)]
    many = clf.fitness_many(pop, messages)
    assert many == pytest.approx([naive_fitness(c, messages) for c in pop])


def test_discriminating_bits_are_the_specified_bits_where_the_other_class_differs():
    c = "0" * 14 + "1" + "#" * 26 + "1"
    # t, i and j's first two bits are 0 in every message; j's last two bits differ
    assert clf.discriminating_bits(c, clf.SEED_ORDER1_MESSAGES) == [13, 14]
    assert clf.discriminating_fields(c, clf.SEED_ORDER1_MESSAGES) == ["j"]


def test_field_slices_tile_the_42_bits_in_the_seeds_order():
    s = clf.field_slices()
    assert [k for k in s] == ["t", "i", "j", "x", "y", "waves", "theta", "class"]
    assert [sl.stop - sl.start for sl in s.values()] == [7, 4, 4, 7, 7, 4, 8, 1]
    assert s["class"].start == 41


def test_our_encoding_agrees_with_pebble_ponds():
    from host.pebble_pond import Message, encode

    msg = Message(5, 1, 3, 100, 7, 2, 179)
    assert encode(msg, 1) == clf.message_from_fields(5, 1, 3, 100, 7, 2, 179, 1)


@pytest.mark.parametrize("messages, text", [
    (["0" * 41], "41 bits"),
    (["0" * 41 + "2"], "'2'"),
    ([], "no messages"),
    ([42], "not a string"),
])
def test_bad_messages_are_user_errors(messages, text):
    with pytest.raises(UserError, match=text):
        clf.fitness("#" * 41 + "1", messages)


@pytest.mark.parametrize("c, text", [
    ("#" * 41, "41 positions"),
    ("#" * 40 + "x1", "'x'"),
    ("#" * 42, "class position"),
    ("#" * 40 + "é1", "'é'"),
])
def test_bad_classifiers_are_user_errors(c, text):
    with pytest.raises(UserError, match=text):
        clf.fitness(c, clf.SEED_ORDER1_MESSAGES)


def test_a_field_value_too_big_for_its_width_is_a_user_error():
    with pytest.raises(UserError, match="theta=256"):
        clf.message_from_fields(0, 0, 1, 0, 0, 0, 256, 1)


@given(classifier_messages(min_size=2, both_classes=True))
def test_population_votes_sum_the_positive_fitness_of_matching_members_by_class(messages):
    rng = np.random.default_rng(len(messages) + 1)
    pop = ["".join(rng.choice(list("01###"), 41)) + "01"[k % 2] for k in range(9)]
    fit = rng.normal(50, 80, 9)
    votes = clf.population_votes(clf.classifier_matrix(pop), fit, messages)
    for j, m in enumerate(messages):
        want = [0.0, 0.0]
        for c, f in zip(pop, fit):
            if all(a == "#" or a == b for a, b in zip(c[:-1], m[:-1])):
                want[int(c[-1])] += max(f, 0.0)
        assert votes[j].tolist() == pytest.approx(want)


@given(classifier_messages(min_size=1))
def test_distinct_counts_the_distinct_classifier_strings(messages):
    pop = [m[:-1].replace("1", "#", 3) + m[-1] for m in messages] * 2
    codes = clf.classifier_matrix(pop)
    assert clf._count_distinct(codes) == len(set(pop))
