"""Image classes for the classifier system, their Pebble_Pond messages, and the seed's
second experiment (many training images per class)."""

import pytest

from host.classifiers import ga as clf
from host.classifiers import point_classes as pc
from host.errors import UserError
from host.pebble_pond import reference_messages


def test_triangles_are_a_base_and_an_apex_above_the_right_or_left_half():
    tri = pc.triangles(40, seed=2)
    assert len(tri) == 80 and tri.labels.sum() == 40
    for p, c in zip(tri.points, tri.labels):
        (x0, y0), (x1, y1), (ax, ay) = p
        assert y0 == y1 and ay < y0 and x1 > x0
        mid = (x0 + x1) / 2
        assert (ax > mid) if c == 1 else (ax < mid)
        # three edges meeting at three distinct steps: the order of messages is the edge
        assert len({m.t for m in reference_messages(p, tri.shape)}) == 3


def test_the_seeds_class1_1_triangle_is_one_of_the_shapes_drawn():
    # b = 4, h = 1, d = 1 is the seed's {(5,5) (9,5) (8,4)}; its edges meet at 1, 2, 2
    # so it is excluded by the distinct-step rule; the seed's printed t (0, 1, 2) differ
    ts = sorted(m.t for m in reference_messages([(5, 5), (9, 5), (8, 4)], (16, 16)))
    assert ts == [1, 2, 2]


def test_vertical_and_horizontal_sets_have_theta_0_and_90():
    vh = pc.vertical_horizontal(20, seed=0)
    ims = pc.messages_for_images(vh, source="reference")
    for msgs, c in zip(ims, vh.labels):
        thetas = {clf.fields_of_message(m)["theta"] for m in msgs}
        assert thetas == ({0} if c == 1 else {90})
    assert pc.separating_fields(ims, 1) == ["theta"]


def test_a_or_b_class_1_is_vertical_or_horizontal_and_class_0_slanted():
    ab = pc.a_or_b(60, seed=4)
    for p, c, k in zip(ab.points, ab.labels, ab.criteria):
        dx, dy = p[1] - p[0]
        assert (k == "A") == (c == 1 and dx == 0)
        assert (k == "B") == (c == 1 and dy == 0)
        assert (c == 0) == (dx != 0 and dy != 0)


def test_in_a_or_b_the_one_theta_pattern_for_both_0_and_90_covers_most_of_class_0():
    ab = pc.a_or_b(200, seed=1)
    ims = pc.messages_for_images(ab, source="reference")
    union = "#" * 33 + "0#0##0#0" + "1"
    both = [m[0] for m in ims]
    assert clf.classifies_all(union, [m for m in both if m[-1] == "1"] + ["0" * 42]) is False
    covered0 = sum(all(a in "#" + b for a, b in zip(union[:41], m[:41]))
                   for m in both if m[-1] == "0")
    assert covered0 > 0.6 * 200
    # while theta = 0 and theta = 90 alone each cover their criterion and nothing else
    for theta, crit in ((0, "A"), (90, "B")):
        c = "#" * 33 + format(theta, "08b") + "1"
        matched = [k for k, m in enumerate(both)
                   if all(a == "#" or a == b for a, b in zip(c[:41], m[:41]))]
        assert {ab.criteria[k] for k in matched} == {crit}


def test_in_the_conjunction_of_orders_neither_message_alone_says_anything_about_the_class():
    cj = pc.conjunction_of_orders(40, seed=3)
    ims = pc.messages_for_images(cj, source="reference")
    assert all(len(m) == 2 for m in ims)
    for order in (1, 2):
        for cls in (0, 1):
            thetas = [clf.fields_of_message(m[order - 1])["theta"]
                      for m, c in zip(ims, cj.labels) if c == cls]
            assert sorted(set(thetas)) == [0, 90]
            assert thetas.count(0) == thetas.count(90)
    for m, c in zip(ims, cj.labels):
        t1 = clf.fields_of_message(m[0])["theta"]
        t2 = clf.fields_of_message(m[1])["theta"]
        assert (t1 == t2) == (c == 1)


def test_generators_are_deterministic_for_a_seed():
    for gen in (pc.triangles, pc.vertical_horizontal, pc.a_or_b, pc.conjunction_of_orders):
        a, b = gen(5, seed=11), gen(5, seed=11)
        assert all((p == q).all() for p, q in zip(a.points, b.points))
        assert a.labels.tolist() == b.labels.tolist()


@pytest.mark.parametrize("gen", [pc.triangles, pc.vertical_horizontal, pc.a_or_b,
                                 pc.conjunction_of_orders])
def test_an_empty_class_is_a_user_error(gen):
    with pytest.raises(UserError, match="empty class"):
        gen(0)


def test_an_unknown_message_source_is_a_user_error():
    with pytest.raises(UserError, match="message source"):
        pc.image_messages([(0, 0), (3, 0)], (8, 8), 1, source="telepathy")


def test_many_training_images_classify_held_out_triangles_and_use_the_true_fields():
    train = pc.triangles(60, seed=5)
    test = pc.triangles(100, seed=99)
    # the messages come from Pebble_Pond on the emulated array
    train_msgs = pc.messages_for_images(train, source="array")
    test_msgs = pc.messages_for_images(test, source="array")
    # the fields that truly separate the classes at each order, on a large sample
    sample = pc.messages_for_images(pc.triangles(400, seed=12345), source="reference")
    true_fields = {k: set(pc.separating_fields(sample, k)) for k in (1, 2, 3)}
    assert true_fields[1] == true_fields[2] == {"j", "theta"} and true_fields[3] == set()
    for seed in range(4):
        run = clf.evolve_orders(train_msgs, seed=seed, population=200, generations=1000,
                                dont_care_rate=0.6, record_every=100)
        assert run.accuracy(test_msgs, test.labels) >= 0.95
        complete = 0
        for k in (1, 2):
            order_msgs = [m[k - 1] for m in train_msgs]
            best = run.orders[k - 1].best
            if clf.classifies_all(best, order_msgs):
                complete += 1
                assert set(clf.discriminating_fields(best, order_msgs)) <= true_fields[k]
        assert complete >= 1
        # order 3 (the base) separates nothing: it must not get a say
        assert run.weights[2] < 0.5


@pytest.mark.parametrize("gen", [pc.triangles, pc.vertical_horizontal, pc.a_or_b,
                                 pc.conjunction_of_orders])
def test_the_array_gives_the_reference_messages_for_every_image_class(gen):
    classes = gen(2, seed=7)
    assert pc.resolve_source("auto") == "array"
    assert pc.messages_for_images(classes, source="array") == \
        pc.messages_for_images(classes, source="reference")


def test_a_fine_lattice_metric_gives_the_reference_messages_one_image_at_a_time():
    classes = pc.triangles(2, seed=11)
    seen = []
    got = pc.messages_for_images(classes, source="array", metric="hexadecagonal-x2",
                                 progress=lambda done, total: seen.append((done, total)))
    assert got == pc.messages_for_images(classes, source="reference",
                                         metric="hexadecagonal-x2")
    assert got != pc.messages_for_images(classes, source="reference")   # another metric
    assert seen == [(k + 1, len(classes)) for k in range(len(classes))]
