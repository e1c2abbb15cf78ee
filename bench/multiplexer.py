"""The field's standard classifier-system benchmarks, side by side in one run.

Problems: the 6-, 11- and 20-bit Boolean multiplexers (k address bits select one of 2^k
data bits) and the 3-disjunct 42-bit task of docs/classifier.md (class 1 iff any of three
3-bit conjuncts holds).  Systems: ours (:class:`host.classifiers.xcs.XCS`), scikit-ExSTraCS
and xcsf (the ``[bench]`` extra), each given the same training instances (random inputs
drawn once per problem and seed) and scored on held-out random inputs.

For every system and problem it prints the held-out accuracy at the end, the training
instances after which the held-out accuracy first reached 99 % (ours: checked every
``--check-every`` instances; the peers: reruns with the budgets 1/8, 1/4, 1/2 and 1 of
``--instances``, the first that reaches 99 %), the wall time of the full run and the
population at the end (micro-classifiers; macro-classifiers in brackets where known).

    PYTHONPATH=. python bench/multiplexer.py --problems mux6,mux11 --seeds 2
"""

from __future__ import annotations

import argparse
import time

import numpy as np

PROBLEMS = {"mux6": 6, "mux11": 11, "mux20": 20, "disjunctive42": 41}
#: Training instances each problem gets by default (the usual budgets in the literature).
DEFAULT_INSTANCES = {"mux6": 10000, "mux11": 30000, "mux20": 100000, "disjunctive42": 60000}
DEFAULT_POPULATION = {"mux6": 400, "mux11": 800, "mux20": 2000, "disjunctive42": 2000}
_CONJUNCTS = (((3, 1), (17, 0), (29, 1)), ((8, 1), (22, 1), (35, 0)), ((12, 0), (26, 1), (39, 1)))


def make(problem: str, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random inputs of ``problem`` and their classes."""
    bits = PROBLEMS[problem]
    X = rng.integers(0, 2, (n, bits)).astype(np.int8)
    if problem.startswith("mux"):
        k = {6: 2, 11: 3, 20: 4}[bits]
        addr = X[:, :k].astype(int) @ (1 << np.arange(k - 1, -1, -1))
        return X, X[np.arange(n), k + addr].astype(np.int8)
    y = np.zeros(n, bool)
    for conj in _CONJUNCTS:
        y |= np.all([X[:, p] == v for p, v in conj], axis=0)
    return X, y.astype(np.int8)


def run_ours(X, y, Xte, yte, instances, population, check_every, seed):
    from host.classifiers.xcs import XCS, XCSConfig

    t0 = time.perf_counter()
    xcs = XCS(XCSConfig(population=population), seed=seed)
    reached = None
    done = 0
    while done < instances:
        step = min(check_every, instances - done)
        xcs.fit(X, y, instances=step)
        done += step
        if (reached is None and xcs.score(Xte[:500], yte[:500]) >= 0.99
                and xcs.score(Xte, yte) >= 0.99):
            reached = done
    wall = time.perf_counter() - t0
    return dict(accuracy=xcs.score(Xte, yte), to99=reached, wall_s=wall, size=xcs.size(),
                macro=xcs.macro_size())


def run_exstracs(X, y, Xte, yte, iterations, population, seed):
    from skExSTraCS import ExSTraCS

    t0 = time.perf_counter()
    model = ExSTraCS(learning_iterations=int(iterations), N=population, random_state=seed)
    model.fit(X.astype(float), y.astype(int))
    wall = time.perf_counter() - t0
    acc = float((np.asarray(model.predict(Xte.astype(float))) == yte).mean())
    pop_set = getattr(getattr(model, "population", None), "popSet", None)
    size = None if pop_set is None else int(sum(c.numerosity for c in pop_set))
    macro = None if pop_set is None else len(pop_set)
    return dict(accuracy=acc, wall_s=wall, size=size, macro=macro)


def run_xcsf(X, y, Xte, yte, trials, population, seed):
    import xcsf

    t0 = time.perf_counter()
    model = xcsf.XCS(x_dim=X.shape[1], y_dim=2, n_actions=1, omp_num_threads=1,
                     random_state=seed, pop_size=population, max_trials=int(trials),
                     loss_func="onehot", e0=0.01,
                     condition={"type": "ternary", "args": {"bits": 1, "p_dontcare": 0.5}},
                     prediction={"type": "constant"})
    model.fit(X.astype(float), np.eye(2)[y], verbose=False)
    wall = time.perf_counter() - t0
    acc = float((model.predict(Xte.astype(float)).argmax(1) == yte).mean())
    size = None
    for attr in ("pset_num", "pset_size"):
        if hasattr(model, attr):
            size = int(getattr(model, attr)())
            break
    return dict(accuracy=acc, wall_s=wall, size=size, macro=None)


def run_peer(fn, X, y, Xte, yte, instances, population, seed):
    """A peer at the full budget, and the smallest of 1/8, 1/4, 1/2, 1 of it reaching 99 %."""
    full = fn(X, y, Xte, yte, instances, population, seed)
    to99 = instances if full["accuracy"] >= 0.99 else None
    if to99 is not None:
        for frac in (8, 4, 2):
            if fn(X, y, Xte, yte, instances // frac, population, seed)["accuracy"] >= 0.99:
                to99 = instances // frac
                break
    full["to99"] = to99
    return full


def fmt(r):
    if "error" in r:
        return f"not run ({r['error']})"
    to99 = f"{r['to99']:>7}" if r["to99"] is not None else "  never"
    size = "?" if r["size"] is None else str(r["size"])
    if r.get("macro") is not None:
        size += f" [{r['macro']}]"
    return f"{100 * r['accuracy']:7.2f} %  to 99 %: {to99}  {r['wall_s']:7.1f} s  pop {size}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problems", default="mux6,mux11,mux20,disjunctive42",
                    help="comma-separated: " + ", ".join(PROBLEMS) + " (default all)")
    ap.add_argument("--seeds", type=int, default=1, help="runs per problem (default 1)")
    ap.add_argument("--instances", type=int, default=None,
                    help="training instances (default per problem: " +
                         ", ".join(f"{k} {v}" for k, v in DEFAULT_INSTANCES.items()) + ")")
    ap.add_argument("--check-every", type=int, default=1000,
                    help="our held-out check interval (default 1000)")
    ap.add_argument("--systems", default="ours,exstracs,xcsf",
                    help="comma-separated systems (default ours,exstracs,xcsf)")
    ap.add_argument("--no-peer-budgets", action="store_true",
                    help="run the peers at the full budget only (no 99 %% search; "
                         "default: search)")
    args = ap.parse_args(argv)
    rng0 = np.random.default_rng()
    seeds = [int(s) for s in rng0.integers(0, 2**31 - 1, args.seeds)]
    print(f"seeds (drawn at random now): {seeds}")
    systems = args.systems.split(",")
    for problem in args.problems.split(","):
        if problem not in PROBLEMS:
            raise SystemExit(f"unknown problem {problem!r}: use {', '.join(PROBLEMS)}")
        n_inst = args.instances or DEFAULT_INSTANCES[problem]
        pop = DEFAULT_POPULATION[problem]
        print(f"\n{problem}: {n_inst} training instances, population {pop}, "
              "2000 held-out random inputs")
        for seed in seeds:
            rng = np.random.default_rng(seed)
            X, y = make(problem, n_inst, rng)
            Xte, yte = make(problem, 2000, rng)
            for name in systems:
                try:
                    if name == "ours":
                        r = run_ours(X, y, Xte, yte, n_inst, pop, args.check_every, seed % 1000)
                    else:
                        fn = run_exstracs if name == "exstracs" else run_xcsf
                        r = (fn(X, y, Xte, yte, n_inst, pop, seed % 1000) | {"to99": None}
                             if args.no_peer_budgets else
                             run_peer(fn, X, y, Xte, yte, n_inst, pop, seed % 1000))
                except Exception as exc:  # a peer that is not installed or fails
                    r = {"error": repr(exc)[:80]}
                print(f"  seed {seed:>10}  {name:<9} {fmt(r)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
