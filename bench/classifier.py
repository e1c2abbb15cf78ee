"""Benchmarks of the classifier system (host.classifiers), measured side by side in one run.

Sections (all by default; pick with --only):

- ``speed``: generations per second, population 200, over 6, 60 and 600 messages.
- ``seed1``: the 1989 report's six order-1 messages over 20 seeds: how many reach a classifier
  that classifies all six, and which fields the best ones discriminate on.
- ``aorb``: the "A or B" image classes (host.classifiers.point_classes.a_or_b), 20 seeds, with and
  without crowding: in how many seeds both species survive to the end, or one dominates.
- ``disjunctive``: the 42-bit task "class 1 iff any of three 3-bit conjuncts holds" (4000
  training, 2000 test messages): our GA against scikit-ExSTraCS, xcsf and a decision tree
  (scikit-learn), with wall time, test accuracy and, for ours, per-species survival over
  time.  Baselines that are not installed are reported as such (``pip install .[bench]``).
- ``source``: whether host.pebble_pond.run (the array) gives exactly the reference's
  messages on every image set the experiments use (they run on the reference for speed).
- ``lcs``: the conjunction-of-two-orders images: the full classifier system (host.classifiers.lcs)
  against one GA population per message order, held-out accuracy over seeds.
- ``chains``: the default ``ClassifierSystem()`` on conjunctions of 2, 3 and 4 orders over
  seeds drawn at random at run time (printed), every run reported.
- ``next``: the 1989 report's next steps, each against the per-order GA (or the weighted
  vote) on the same images, over seeds drawn at random at run time (printed): temporal
  rules (host.classifiers.temporal) on ``order_before``; the second-level population
  (host.classifiers.hierarchy) against the weighted vote on the conjunctions "and" and
  "equal" and on triangles; triggering classifiers (host.classifiers.triggering) on
  ``lattice_or_random``; the monitor's derived messages (host.classifiers.monitor) on the
  conjunction "equal" and on triangles.
- ``crowding``: crowding off / on (the report's pool) / on among accurate members, on the
  six-message task and on "A or B", over seeds drawn at random at run time.

Run: ``PYTHONPATH=. python bench/classifier.py [--only speed,seed1,...] [--seeds N]``.
Numbers go to docs/classifier.md and docs/benchmarks.md by hand.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from host.classifiers import ga as clf
from host.classifiers import point_classes as pc

#: The disjunctive task: three conjuncts of three (position, bit) each, on disjoint positions.
CONJUNCTS = {"A": ((3, 1), (17, 0), (29, 1)), "B": ((8, 1), (22, 1), (35, 0)),
             "C": ((12, 0), (26, 1), (39, 1))}
#: Where the image experiments get their Pebble_Pond messages (``--source``).
SOURCE = "array"
#: Our GA's settings on the disjunctive task.
DISJUNCTIVE_GA = dict(population=1000, generations=1000, crowding=True, crowding_factor=4,
                      dont_care_rate=0.9, mutation_rate=0.01, target_class=1, covering=20)


def disjunctive_data(n: int, seed: int):
    """(messages (n, 42) uint8, {conjunct: (n,) bool where it holds})."""
    rng = np.random.default_rng(seed)
    x = rng.integers(0, 2, (n, 41)).astype(np.uint8)
    holds = {k: np.all([x[:, p] == v for p, v in c], axis=0) for k, c in CONJUNCTS.items()}
    y = np.zeros(n, bool)
    for h in holds.values():
        y |= h
    return np.concatenate([x, y[:, None].astype(np.uint8)], axis=1), holds


def say(*a):
    print(*a, flush=True)


def bench_speed(repeats: int = 3) -> dict:
    out = {}
    say("## speed: generations per second, population 200 (offspring 20 a generation)")
    for n in (6, 60, 600):
        rng = np.random.default_rng(n)
        msgs = rng.integers(0, 2, (n, 42)).astype(np.uint8)
        msgs[0, -1], msgs[1, -1] = 0, 1
        gens = {6: 3000, 60: 2000, 600: 1000}[n]
        best = None
        for r in range(repeats):
            t = time.perf_counter()
            clf.evolve(msgs, population=200, generations=gens, seed=r, record_every=gens)
            dt = time.perf_counter() - t
            best = dt if best is None else min(best, dt)
        out[n] = gens / best
        say(f"  {n:4d} messages: {gens / best:8.0f} generations/s  (best of {repeats}, "
            f"{gens} generations)")
    return out


def bench_seed1(seeds: int) -> dict:
    say("## seed1: the 1989 report's six order-1 messages, population 200, 1200 generations, "
        "uniform random start")
    m = clf.SEED_ORDER1_MESSAGES
    solved, fields, firsts, examples = 0, Counter(), [], []
    t = time.perf_counter()
    for seed in range(seeds):
        run = clf.evolve(m, population=200, generations=1200, seed=seed, dont_care_rate=1 / 3,
                         record_every=10)
        if clf.classifies_all(run.best, m):
            solved += 1
            f = tuple(clf.discriminating_fields(run.best, m))
            fields[f] += 1
            hit = np.flatnonzero(run.history.best > 3 * 42)
            firsts.append(int(run.history.generation[hit[0]]))
            if len(examples) < 3:
                examples.append((clf.describe(run.best), run.best_fitness))
    dt = time.perf_counter() - t
    say(f"  all six correct: {solved} of {seeds} seeds ({dt:.1f} s)")
    say(f"  first generation with fitness > 126: median {np.median(firsts):.0f}, "
        f"max {max(firsts)}")
    for f, n in fields.most_common():
        say(f"  discriminating fields {'+'.join(f)}: {n}")
    for d, fit in examples:
        say(f"  e.g. {d}  fitness {fit:.2f}")
    return {"solved": solved, "seeds": seeds, "fields": {"+".join(k): v for k, v in fields.items()},
            "first_generation_median": float(np.median(firsts))}


def bench_aorb(seeds: int) -> dict:
    say("## aorb: 'A or B' two-point images (100 per class), order-1 messages, population "
        "200, 1000 generations")
    c = pc.a_or_b(100, seed=3)
    msgs = [m[0] for m in pc.messages_for_images(c, source=SOURCE)]
    species = {"A": [k for k, x in enumerate(c.criteria) if x == "A"],
               "B": [k for k, x in enumerate(c.criteria) if x == "B"]}
    out = {}
    for covering in (2, 0):
        for crowding in (True, False):
            both, one, none = 0, 0, 0
            t = time.perf_counter()
            for seed in range(seeds):
                run = clf.evolve(msgs, population=200, generations=1000, crowding=crowding,
                                 seed=seed, species=species, dont_care_rate=0.85,
                                 target_class=1, covering=covering, record_every=50)
                a, b = run.history.species["A"][-1], run.history.species["B"][-1]
                both += bool(a and b)
                one += bool(a) != bool(b)
                none += not (a or b)
            dt = time.perf_counter() - t
            key = f"covering={covering} crowding={crowding}"
            out[key] = {"both": both, "one_dominates": one, "neither": none, "seeds": seeds}
            say(f"  {key:28s}: both species alive at the end in {both}/{seeds}, one "
                f"dominates in {one}/{seeds}, neither in {none}/{seeds}  ({dt:.1f} s)")
    return out


def bench_disjunctive(seeds: int, baselines: bool) -> dict:
    say("## disjunctive: class 1 iff any of three 3-bit conjuncts holds; 4000 train, 2000 test")
    train, holds = disjunctive_data(4000, 1)
    test, _ = disjunctive_data(2000, 2)
    out = {"ours": []}
    say(f"  ours: {DISJUNCTIVE_GA}")
    for seed in range(seeds):
        t = time.perf_counter()
        run = clf.evolve(train, seed=seed, species=holds, record_every=50, **DISJUNCTIVE_GA)
        dt = time.perf_counter() - t
        acc = run.accuracy(test)
        sp = run.history.species
        alive = {k: int(v[-1]) for k, v in sp.items() if k != "other"}
        first = {k: (int(run.history.generation[np.flatnonzero(v > 0)[0]])
                     if (v > 0).any() else None) for k, v in sp.items() if k != "other"}
        out["ours"].append({"seed": seed, "wall_s": dt, "test_accuracy": acc,
                            "species_at_end": alive, "first_alive_generation": first,
                            "species_over_time": {k: v.tolist() for k, v in sp.items()},
                            "generations": run.history.generation.tolist()})
        say(f"  ours seed {seed}: {dt:6.1f} s, test accuracy {acc:.4f}, members per species at "
            f"the end {alive}, first alive at generation {first}")
        g = run.history.generation
        marks = [k for k in range(len(g)) if g[k] in (0, 50, 100, 200, 500, 1000)]
        say("     per-species survival: " + "; ".join(
            f"g{g[k]} " + ",".join(f"{n}={int(sp[n][k])}" for n in ("A", "B", "C"))
            for k in marks))
    if not baselines:
        return out
    x_tr, y_tr = train[:, :41].astype(float), train[:, 41].astype(int)
    x_te, y_te = test[:, :41].astype(float), test[:, 41].astype(int)
    try:
        from sklearn.tree import DecisionTreeClassifier

        t = time.perf_counter()
        tree = DecisionTreeClassifier(random_state=0).fit(x_tr, y_tr)
        acc = float((tree.predict(x_te) == y_te).mean())
        dt = time.perf_counter() - t
        out["decision_tree"] = {"wall_s": dt, "test_accuracy": acc}
        say(f"  decision tree (scikit-learn): {dt:6.2f} s, test accuracy {acc:.4f}")
    except Exception as exc:
        out["decision_tree"] = {"error": repr(exc)}
        say(f"  decision tree: not run: {exc!r}")
    try:
        from skExSTraCS import ExSTraCS

        t = time.perf_counter()
        model = ExSTraCS(learning_iterations=40000, N=1000, random_state=0)
        model.fit(x_tr, y_tr)
        acc = float((np.asarray(model.predict(x_te)) == y_te).mean())
        dt = time.perf_counter() - t
        out["exstracs"] = {"wall_s": dt, "test_accuracy": acc,
                           "params": "learning_iterations=40000, N=1000"}
        say(f"  scikit-ExSTraCS (40000 iterations, N=1000): {dt:6.1f} s, test accuracy {acc:.4f}")
    except Exception as exc:
        out["exstracs"] = {"error": repr(exc)}
        say(f"  scikit-ExSTraCS: not run: {exc!r}")
    try:
        import xcsf

        for p_dc in (0.9, 0.5):
            t = time.perf_counter()
            model = xcsf.XCS(x_dim=41, y_dim=2, n_actions=1, omp_num_threads=1, random_state=0,
                             pop_size=1000, max_trials=100000, loss_func="onehot", e0=0.01,
                             condition={"type": "ternary", "args": {"bits": 1,
                                                                     "p_dontcare": p_dc}},
                             prediction={"type": "constant"})
            model.fit(x_tr, np.eye(2)[y_tr], verbose=False)
            acc = float((model.predict(x_te).argmax(1) == y_te).mean())
            dt = time.perf_counter() - t
            out[f"xcsf_p_dontcare_{p_dc}"] = {"wall_s": dt, "test_accuracy": acc}
            say(f"  xcsf (ternary, p_dontcare {p_dc}, 100000 trials, pop 1000): {dt:6.1f} s, "
                f"test accuracy {acc:.4f}")
    except Exception as exc:
        out["xcsf"] = {"error": repr(exc)}
        say(f"  xcsf: not run: {exc!r}")
    return out


def bench_lcs(seeds: int, episodes: int) -> dict:
    from host.classifiers.lcs import ClassifierSystem, train_with_restarts

    say(f"## lcs: conjunction of two orders (kind='equal'), 100 images per class; the full "
        f"classifier system ({episodes} episodes) against one GA population per order")
    train = pc.messages_for_images(pc.conjunction_of_orders(100, seed=1), source=SOURCE)
    test_classes = pc.conjunction_of_orders(100, seed=2)
    test = pc.messages_for_images(test_classes, source=SOURCE)
    out = {"per_order_ga": [], "lcs": [], "lcs_restarts": []}
    for seed in range(seeds):
        t = time.perf_counter()
        ga = clf.evolve_orders(train, seed=seed, population=200, generations=500,
                               dont_care_rate=0.6, record_every=100)
        ga_acc = ga.accuracy(test, test_classes.labels)
        t_ga = time.perf_counter() - t
        t = time.perf_counter()
        cs = ClassifierSystem(seed=seed)
        curve = []
        for _ in range(4):
            cs.train(train, episodes=episodes // 4)
            curve.append(cs.accuracy(test, test_classes.labels))
        t_cs = time.perf_counter() - t
        out["per_order_ga"].append({"seed": seed, "test_accuracy": ga_acc, "wall_s": t_ga})
        out["lcs"].append({"seed": seed, "test_accuracy": curve[-1], "curve": curve,
                           "wall_s": t_cs})
        t = time.perf_counter()
        rs = train_with_restarts(train, episodes=episodes, restart_every=5000, seed=seed)
        t_rs = time.perf_counter() - t
        rs_acc = rs.system.accuracy(test, test_classes.labels)
        out["lcs_restarts"].append({"seed": seed, "test_accuracy": rs_acc, "wall_s": t_rs,
                                    "systems": len(rs.seeds),
                                    "training_accuracy": rs.training_accuracy})
        say(f"  seed {seed}: per-order GA {ga_acc:.3f} ({t_ga:.1f} s); classifier system "
            f"{' -> '.join(f'{a:.3f}' for a in curve)} ({t_cs:.1f} s); with restarts "
            f"{rs_acc:.3f} after {len(rs.seeds)} system(s) ({t_rs:.1f} s)")
    solved = sum(r["test_accuracy"] >= 0.95 for r in out["lcs"])
    solved_r = sum(r["test_accuracy"] >= 0.95 for r in out["lcs_restarts"])
    say(f"  classifier system >= 95 % held-out in {solved}/{seeds} seeds, with restarts "
        f"every 5000 episodes in {solved_r}/{seeds}; per-order GA best "
        f"{max(r['test_accuracy'] for r in out['per_order_ga']):.3f}")
    return out


def _random_seeds(n: int) -> list[int]:
    """Seeds drawn at random now (never a range developed on), printed by the caller."""
    return [int(v) for v in np.random.default_rng().integers(0, 2**31 - 1, n)]


def bench_chains(seeds: int, episodes: int, orders: list[int]) -> dict:
    """The default ClassifierSystem() on conjunctions of 2, 3 and 4 orders (200 training
    images, 200 held out), over seeds drawn at random now; every run is printed."""
    from host.classifiers.lcs import ClassifierSystem

    out: dict = {}
    for n_orders in orders:
        drawn = _random_seeds(seeds)
        say(f"## chains: conjunction of {n_orders} orders (parity), default ClassifierSystem(), "
            f"{episodes} episodes on 200 images; seeds drawn now: {drawn}")
        runs = []
        for seed in drawn:
            tr = pc.messages_for_images(pc.conjunction_of_orders(
                100, seed=seed % 100003, orders=n_orders), source=SOURCE)
            te_c = pc.conjunction_of_orders(100, seed=seed % 100003 + 1, orders=n_orders)
            te = pc.messages_for_images(te_c, source=SOURCE)
            t = time.perf_counter()
            cs = ClassifierSystem(seed=seed).train(tr, episodes=episodes)
            acc = cs.accuracy(te, te_c.labels)
            dt = time.perf_counter() - t
            runs.append({"seed": seed, "held_out_accuracy": acc, "wall_s": dt})
            say(f"  seed {seed:>10}: held-out {acc:.3f} ({dt:.1f} s)")
        ok = sum(r["held_out_accuracy"] >= 0.95 for r in runs)
        say(f"  >= 95 % held-out in {ok}/{len(runs)}")
        out[n_orders] = {"runs": runs, "solved": ok}
    return out


#: The per-order GA of the next-steps section (as the conjunction experiment's).
PER_ORDER = dict(population=200, generations=300, dont_care_rate=0.6, record_every=100)


def _pair_sets(make, seed: int, n_train: int = 100, n_test: int = 100):
    tr_c, te_c = make(n_train, seed % 100003), make(n_test, seed % 100003 + 1)
    return (tr_c, pc.messages_for_images(tr_c, source=SOURCE),
            te_c, pc.messages_for_images(te_c, source=SOURCE))


def _next_one(seed: int) -> dict:
    """Every next step on one seed: {row: held-out accuracy}."""
    from host.classifiers.hierarchy import SecondLevel
    from host.classifiers.monitor import Monitor
    from host.classifiers.next_tasks import lattice_or_random, order_before
    from host.classifiers.temporal import TemporalClassifier, condition_bank, field_form
    from host.classifiers.triggering import TriggeredSystem
    from host.pebble_pond import decode, triggers

    r: dict = {}
    tr_c, tr, te_c, te = _pair_sets(lambda n, s: order_before(n, seed=s), seed)
    forms = {"V": field_form(theta=0), "H": field_form(theta=90),
             "D45": field_form(theta=45), "D135": field_form(theta=135)}
    tc = TemporalClassifier(condition_bank(forms, orders=4), seed=seed).fit(tr, instances=5000)
    r["a temporal rules"] = tc.accuracy(te, te_c.labels)
    r["a per-order GA"] = clf.evolve_orders(tr, orders=2, seed=seed, **PER_ORDER).accuracy(
        te, te_c.labels)        # every image has V and H; orders 3, 4 only some
    for name, make, orders in (
            ("and", lambda n, s: pc.conjunction_of_orders(n, kind="and", seed=s), 2),
            ("equal", lambda n, s: pc.conjunction_of_orders(n, seed=s), 2),
            ("triangles", lambda n, s: pc.triangles(n, seed=s), 3)):
        tr_c, tr, te_c, te = _pair_sets(make, seed)
        sl = SecondLevel(seed=seed).fit(tr, labels=tr_c.labels, orders=orders, **PER_ORDER)
        r[f"b {name}: second level"] = sl.accuracy(te, te_c.labels)
        r[f"b {name}: weighted vote"] = sl.vote_accuracy(te, te_c.labels)
        if name != "and":
            mon = Monitor("consecutive" if name == "equal" else "shared")
            po = clf.evolve_orders(mon.derive_images(tr), seed=seed, **PER_ORDER)
            r[f"d {name}: GA on {mon.combine} derived"] = po.accuracy(
                mon.derive_images(te), te_c.labels)
            r[f"d {name}: GA on messages"] = sl.vote_accuracy(te, te_c.labels)
    tr_c, tr, te_c, te = _pair_sets(lambda n, s: lattice_or_random(n, seed=s), seed)
    r["c triggered classifiers"] = TriggeredSystem(seed=seed).fit(tr, instances=5000).accuracy(
        te, te_c.labels)
    lat = [any(g.kind == "lattice" for g in triggers([decode(x)[0] for x in m])) for m in te]
    r["c 'a lattice trigger fires'"] = float(np.mean(np.array(lat) == te_c.labels))
    r["c per-order GA (3 orders)"] = clf.evolve_orders(tr, orders=3, seed=seed,
                                                       **PER_ORDER).accuracy(te, te_c.labels)
    return r


def bench_next(seeds: int) -> dict:
    """The report's next steps over seeds drawn now; every run printed, then a summary."""
    drawn = _random_seeds(seeds)
    say(f"## next steps: 100 training and 100 held-out images per class; seeds drawn now: "
        f"{drawn}")
    runs = []
    for seed in drawn:
        t = time.perf_counter()
        r = _next_one(seed)
        runs.append({"seed": seed, **r})
        say(f"  seed {seed} ({time.perf_counter() - t:.0f} s): "
            + "; ".join(f"{k} {v:.3f}" for k, v in r.items()))
    say("  row: min / median / max held-out accuracy over the seeds")
    for k in runs[0]:
        if k != "seed":
            v = np.array([run[k] for run in runs])
            say(f"    {k:<40} {v.min():.3f} / {np.median(v):.3f} / {v.max():.3f}")
    return {"runs": runs}


def bench_crowding(seeds: int) -> dict:
    """Crowding off, on with the report's pool, and on among accurate members only, on the
    single-species six-message task and the two-species 'A or B' (the report's GA, no
    covering), over seeds drawn at random now."""
    drawn = _random_seeds(seeds)
    say(f"## crowding: seeds drawn now: {drawn}")
    settings = {"off": dict(crowding=False),
                "on, pool of all (the report's)": dict(crowding=True, crowding_pool="all"),
                "on, accurate among accurate": dict(crowding=True, crowding_pool="accurate")}
    m = clf.SEED_ORDER1_MESSAGES
    c = pc.a_or_b(100, seed=drawn[0] % 100003)
    ab = [x[0] for x in pc.messages_for_images(c, source=SOURCE)]
    species = {"A": [k for k, x in enumerate(c.criteria) if x == "A"],
               "B": [k for k, x in enumerate(c.criteria) if x == "B"]}
    out: dict = {}
    for name, kw in settings.items():
        t = time.perf_counter()
        six = [clf.classifies_all(clf.evolve(m, population=200, generations=1200, seed=sd,
                                             dont_care_rate=1 / 3, record_every=100,
                                             stop_at=3 * 42 + 1, **kw).best, m)
               for sd in drawn]
        both = []
        for sd in drawn:
            run = clf.evolve(ab, population=200, generations=1000, seed=sd, species=species,
                             dont_care_rate=0.85, target_class=1, record_every=100, **kw)
            both.append(bool(run.history.species["A"][-1] and run.history.species["B"][-1]))
        dt = time.perf_counter() - t
        out[name] = {"six_solved": int(sum(six)), "aorb_both": int(sum(both)), "seeds": seeds}
        say(f"  crowding {name:32s}: six messages solved {sum(six)}/{seeds} "
            f"{''.join('x' if v else '.' for v in six)}; A or B both species "
            f"{sum(both)}/{seeds} {''.join('x' if v else '.' for v in both)} ({dt:.0f} s)")
    return out


def bench_source() -> dict:
    say("## source: are the array's messages (host.pebble_pond.run) the reference's, for the "
        "image sets the experiments use?")
    sets = [("triangles 60/class seed 5", pc.triangles(60, seed=5)),
            ("triangles 100/class seed 99", pc.triangles(100, seed=99)),
            ("a_or_b 100/class seed 3", pc.a_or_b(100, seed=3)),
            ("conjunction 100/class seed 1", pc.conjunction_of_orders(100, seed=1)),
            ("conjunction 100/class seed 2", pc.conjunction_of_orders(100, seed=2))]
    out = {}
    for name, c in sets:
        t = time.perf_counter()
        arr = pc.messages_for_images(c, source="array")
        t_arr = time.perf_counter() - t
        t = time.perf_counter()
        ref = pc.messages_for_images(c, source="reference")
        t_ref = time.perf_counter() - t
        out[name] = {"equal": arr == ref, "array_s": t_arr, "reference_s": t_ref}
        say(f"  {name}: equal {arr == ref}; array {t_arr:.1f} s, reference {t_ref:.2f} s")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only",
                    default="speed,seed1,aorb,disjunctive,lcs,source,chains,next,crowding",
                    help="sections (default all)")
    ap.add_argument("--chain-seeds", type=int, default=20,
                    help="random seeds per chain length (default 20)")
    ap.add_argument("--chain-episodes", type=int, default=10000,
                    help="episodes of each chains run (default 10000)")
    ap.add_argument("--chain-orders", default="2,3,4", help="chain lengths (default 2,3,4)")
    ap.add_argument("--next-seeds", type=int, default=10,
                    help="random seeds of the next-steps section (default 10)")
    ap.add_argument("--crowding-seeds", type=int, default=10,
                    help="random seeds of the crowding section (default 10)")
    ap.add_argument("--lcs-seeds", type=int, default=8,
                    help="seeds of the lcs section (default %(default)s)")
    ap.add_argument("--lcs-episodes", type=int, default=40000,
                    help="training episodes per lcs run (default %(default)s)")
    ap.add_argument("--seeds", type=int, default=20, help="seeds for seed1 and aorb "
                    "(default %(default)s)")
    ap.add_argument("--disjunctive-seeds", type=int, default=3,
                    help="seeds of the disjunctive section (default %(default)s)")
    ap.add_argument("--no-baselines", action="store_true",
                    help="disjunctive: skip the library baselines (default: run them)")
    ap.add_argument("--json", help="write every figure to this JSON file "
                    "(default: not written)")
    ap.add_argument("--source", default="array", choices=("array", "reference"),
                    help="Pebble_Pond messages for the image experiments (default array)")
    args = ap.parse_args(argv)
    which = set(args.only.split(","))
    global SOURCE
    SOURCE = args.source
    say(f"image experiments' messages: source={SOURCE}")
    res = {}
    if "speed" in which:
        res["speed"] = bench_speed()
    if "seed1" in which:
        res["seed1"] = bench_seed1(args.seeds)
    if "aorb" in which:
        res["aorb"] = bench_aorb(args.seeds)
    if "disjunctive" in which:
        res["disjunctive"] = bench_disjunctive(args.disjunctive_seeds, not args.no_baselines)
    if "lcs" in which:
        res["lcs"] = bench_lcs(args.lcs_seeds, args.lcs_episodes)
    if "source" in which:
        res["source"] = bench_source()
    if "chains" in which:
        res["chains"] = bench_chains(args.chain_seeds, args.chain_episodes,
                                     [int(o) for o in args.chain_orders.split(",")])
    if "next" in which:
        res["next"] = bench_next(args.next_seeds)
    if "crowding" in which:
        res["crowding"] = bench_crowding(args.crowding_seeds)
    if args.json:
        from host.files import atomic_write_json

        atomic_write_json(args.json, res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
