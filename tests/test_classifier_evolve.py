"""The genetic algorithm of host.classifier: the seed's first experiment, selection,
replacement, crowding, determinism and bad input."""

import numpy as np
import pytest

from host.classifiers import ga as clf
from host.errors import UserError

SEED_MESSAGES = clf.SEED_ORDER1_MESSAGES


def fields_that_differ_between_classes(messages):
    out = set()
    for name, s in clf.field_slices().items():
        if name == "class":
            continue
        v1 = {m[s] for m in messages if m[-1] == "1"}
        v0 = {m[s] for m in messages if m[-1] == "0"}
        if v1 != v0:
            out.add(name)
    return out


def test_the_seeds_six_order_1_messages_are_classified_all_correctly_in_19_of_20_seeds():
    # the seed's random start: uniform over 0 1 # (dont_care_rate 1/3)
    possible = fields_that_differ_between_classes(SEED_MESSAGES)
    assert possible == {"j", "y", "theta"}   # x is 5, 8, 4 in both classes
    solved = 0
    for seed in range(20):
        run = clf.evolve(SEED_MESSAGES, population=200, generations=1200, seed=seed,
                         dont_care_rate=1 / 3, record_every=100, stop_at=3 * 42 + 1)
        if clf.classifies_all(run.best, SEED_MESSAGES):
            solved += 1
            # 3 * 42 for the classifications, plus at most 42 matched bits
            assert 3 * 42 < run.best_fitness <= 4 * 42
            fields = set(clf.discriminating_fields(run.best, SEED_MESSAGES))
            assert fields and fields <= possible
    assert solved >= 19


def test_equal_seeds_give_equal_runs_and_different_seeds_different_ones():
    a = clf.evolve(SEED_MESSAGES, population=50, generations=40, seed=7)
    b = clf.evolve(SEED_MESSAGES, population=50, generations=40, seed=7)
    c = clf.evolve(SEED_MESSAGES, population=50, generations=40, seed=8)
    assert a.population == b.population and a.history.best.tolist() == b.history.best.tolist()
    assert a.population != c.population


def test_the_population_is_classifier_strings_with_their_own_fitness():
    run = clf.evolve(SEED_MESSAGES, population=60, generations=30, seed=3, crowding=True)
    assert len(run.population) == 60
    for c, f in run.population:
        assert len(c) == 42 and set(c) <= set("01#") and c[-1] in "01"
        assert f == pytest.approx(clf.fitness(c, SEED_MESSAGES))
    assert run.best_fitness == max(f for _, f in run.population)
    assert run.history.best[-1] == pytest.approx(run.best_fitness)


def test_the_history_records_every_generation_and_the_best_never_exceeds_the_maximum():
    run = clf.evolve(SEED_MESSAGES, population=40, generations=25, seed=0)
    h = run.history
    assert h.generation.tolist() == list(range(26))
    assert (h.mean <= h.best + 1e-9).all()
    assert (h.best <= 3 * 42 + 42).all()
    assert ((h.distinct >= 1) & (h.distinct <= 40)).all()


def test_stop_at_ends_the_run_at_the_first_generation_reaching_it():
    run = clf.evolve(SEED_MESSAGES, population=200, generations=1200, seed=0, stop_at=127)
    g = run.params["generations_run"]
    assert g < 1200 and run.history.generation[-1] == g
    assert run.history.best[-1] >= 127 and (run.history.best[:-1] < 127).all()


def test_record_every_thins_the_history_but_keeps_the_last_generation():
    run = clf.evolve(SEED_MESSAGES, population=40, generations=25, seed=0, record_every=10)
    assert run.history.generation.tolist() == [0, 10, 20, 25]


def test_a_population_of_the_optimum_keeps_it_and_classifies_the_messages():
    # j's last bit 1 <=> class 1 (the seed's j difference)
    best = "#" * 14 + "1" + "#" * 26 + "1"
    run = clf.evolve(SEED_MESSAGES, population=20, generations=10, seed=0, initial=[best] * 20,
                     mutation_rate=0.0, crossover_rate=1.0)
    assert run.best == best
    assert run.classify(SEED_MESSAGES).tolist() == [0, 0, 0, 1, 1, 1]
    assert run.accuracy(SEED_MESSAGES) == 1.0


def test_crowding_replaces_the_most_similar_member_of_the_pool_and_so_keeps_both_kinds():
    # half the population is A, half its complement B, both with the same fitness; with no
    # crossover and no mutation the offspring are copies of their parents.  The two pools
    # of 10 cover the population, so each copy finds its own kind in its pool (unless all
    # ten of its kind fell in the other pool) and replaces one of them: the counts stay.
    # Without crowding the replaced members are drawn regardless of kind: the counts drift.
    a = "#" * 14 + "1" + "#" * 26 + "1"
    b = "#" * 14 + "0" + "#" * 26 + "0"
    init = [a] * 10 + [b] * 10
    common = dict(population=20, generations=300, seed=1, initial=init, mutation_rate=0.0,
                  crossover_rate=0.0, offspring=2)
    crowded = [c for c, _ in clf.evolve(SEED_MESSAGES, crowding=True, crowding_factor=10,
                                        **common).population]
    assert crowded.count(a) == 10 and crowded.count(b) == 10
    drifted = [c for c, _ in clf.evolve(SEED_MESSAGES, crowding=False, **common).population]
    assert drifted.count(a) + drifted.count(b) == 20 and drifted.count(a) != 10


def test_species_are_counted_by_the_messages_their_members_cover():
    a = "#" * 14 + "1" + "#" * 26 + "1"   # covers the class-1 messages
    b = "#" * 14 + "0" + "#" * 26 + "0"   # covers the class-0 messages
    junk = "1" * 41 + "1"                  # covers nothing
    init = [a] * 5 + [b] * 3 + [junk] * 2
    run = clf.evolve(SEED_MESSAGES, population=10, generations=0, seed=0, initial=init,
                     species={"ones": [3, 4, 5], "zeros": np.array([1, 1, 1, 0, 0, 0], bool)})
    sp = run.history.species
    assert (sp["ones"][0], sp["zeros"][0], sp["other"][0]) == (5, 3, 2)
    assert run.species_members == {"ones": [0, 1, 2, 3, 4], "zeros": [5, 6, 7]}


def test_the_floor_and_min_shifts_make_negative_fitness_selectable_and_none_refuses_it():
    always_wrong = "#" * 14 + "1" + "#" * 26 + "0"   # predicts 0 for the class-1 messages
    assert clf.fitness(always_wrong, SEED_MESSAGES) < 0
    init = [always_wrong] * 10
    for shift in ("floor", "min", 200.0):
        run = clf.evolve(SEED_MESSAGES, population=10, generations=5, seed=0, initial=init,
                         shift=shift)
        assert len(run.population) == 10
    with pytest.raises(UserError, match="not positive"):
        clf.evolve(SEED_MESSAGES, population=10, generations=5, seed=0, initial=init, shift=None)
    with pytest.raises(UserError, match="not positive"):
        clf.evolve(SEED_MESSAGES, population=10, generations=5, seed=0, initial=init, shift=1.0)


def test_the_roulette_weights_are_the_documented_shifts():
    fit = np.array([-100.0, 10.0, 100.0])
    assert clf._weights(fit, "floor").tolist() == [1.0, 10.0, 100.0]
    assert clf._weights(fit, "min").tolist() == [42.0, 152.0, 242.0]
    assert clf._weights(fit, 101.0).tolist() == [1.0, 111.0, 201.0]
    assert clf._weights(np.array([5.0, 6.0]), None).tolist() == [5.0, 6.0]


def test_target_class_fixes_every_members_prediction():
    run = clf.evolve(SEED_MESSAGES, population=40, generations=50, seed=2, target_class=1,
                     mutation_rate=0.2)
    assert {c[-1] for c, _ in run.population} == {"1"}


def test_covering_puts_members_on_the_uncovered_messages_of_the_target_class():
    junk = "1" * 41 + "1"   # matches no message
    run = clf.evolve(SEED_MESSAGES, population=20, generations=1, seed=0, initial=[junk] * 20,
                     target_class=1, covering=2, offspring=2, mutation_rate=0.0,
                     crossover_rate=0.0, dont_care_rate=0.0)
    made = [c for c, _ in run.population if c != junk]
    # with no # the covering members are copies of class-1 messages
    assert len(made) == 2 and set(made) <= set(SEED_MESSAGES[3:])


@pytest.mark.parametrize("kwargs, text", [
    (dict(population=1), "too small"),
    (dict(population=10, offspring=12), "too small for the selection"),
    (dict(population=20, offspring=6, crowding=True, crowding_factor=4), "too small"),
    (dict(offspring=3), "even"),
    (dict(mutation_rate=1.5), "outside 0..1"),
    (dict(generations=-1), "generations -1 is outside"),
    (dict(shift="sideways"), "shift"),
    (dict(target_class=2), "target_class"),
    (dict(population=20, offspring=2, covering=3), "covering"),
])
def test_bad_parameters_are_user_errors(kwargs, text):
    with pytest.raises(UserError, match=text):
        clf.evolve(SEED_MESSAGES, **kwargs)


def test_a_missing_class_is_a_user_error():
    with pytest.raises(UserError, match="class 0 has no training message"):
        clf.evolve(SEED_MESSAGES[3:], population=20, generations=1)


def test_a_species_covering_both_classes_is_a_user_error():
    with pytest.raises(UserError, match="both classes"):
        clf.evolve(SEED_MESSAGES, population=20, generations=1, species={"s": [0, 3]})


def test_replacement_candidates_are_drawn_by_inverse_weight_without_repeats():
    rng = np.random.default_rng(0)
    w = np.array([1.0, 1.0, 1.0, 1000.0])
    first = [clf._draw_without_replacement(rng, 1.0 / w, 4) for _ in range(300)]
    assert all(sorted(d.tolist()) == [0, 1, 2, 3] for d in first)
    # the heavy member (weight 1000, so 1/w tiny) is drawn last almost always
    assert sum(d[-1] == 3 for d in first) > 280
    # and the draw order is random, not index order, even when all are drawn
    assert len({tuple(d[:3]) for d in first}) > 3
