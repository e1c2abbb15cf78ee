"""Wall time of one small ``run_program`` call after the first, and where it goes.

Run: ``python bench/program_call.py [--before DIR] [--calls N]``, or
``python bench/program_call.py --cli RUNS [--before DIR]`` for the wall time of
``python -m host.cli --help``.

Times ``run_program("erode3_square", {"SRC": image})`` on a 16 x 16 image (1024 PEs), the
median of N calls after a first one (which assembles and compiles), and the parts of a call:
assembling (``asm.assemble``, cached in model v2), the machine's plan of the program, the
run itself.  With ``--before DIR`` the same script runs on the source tree DIR (e.g. an
export of the main branch) in a subprocess and the two are printed side by side, with the
ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path


def measure(calls: int) -> dict[str, float]:
    import numpy as np

    import asm
    from ais5000 import Machine
    from host.runner import load_program, run_program

    rng = np.random.default_rng(5)
    image = rng.random((16, 16)) < 0.5
    run_program("erode3_square", {"SRC": image})
    out: dict[str, list[float]] = {"run_program": [], "load_program": [], "plan": [],
                                   "machine.run": []}
    for _ in range(calls):
        t0 = time.perf_counter()
        run_program("erode3_square", {"SRC": image})
        out["run_program"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        prog = load_program("erode3_square", shape=image.shape)
        out["load_program"].append(time.perf_counter() - t0)
        m = Machine(pes=1024, mem_bits=max(32768, prog.mem_required))
        m.load(prog)
        t0 = time.perf_counter()
        if hasattr(prog, "plan"):
            prog.plan(m.mem_bits, 1)
        else:
            from ais5000 import fast

            fast.plan(prog.decoded, m.mem_bits)
        out["plan"].append(time.perf_counter() - t0)
        m.write_plane(prog.planes["SRC"].address, image)
        t0 = time.perf_counter()
        m.run()
        out["machine.run"].append(time.perf_counter() - t0)
    _ = asm
    return {k: statistics.median(v) * 1e3 for k, v in out.items()}


def help_times(trees: list[Path], runs: int) -> int:
    """Wall seconds of ``python -m host.cli --help`` in each tree, alternating, and of a bare
    interpreter; printed side by side."""
    times: dict[str, list[float]] = {str(t): [] for t in trees}
    for _ in range(runs):
        for tree in trees:
            env = {**os.environ, "PYTHONPATH": str(tree)}
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "host.cli", "--help"], cwd=tree, env=env,
                           stdout=subprocess.DEVNULL, check=True)
            times[str(tree)].append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    bare = time.perf_counter() - t0
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; wall seconds of "
          f"'python -m host.cli --help', {runs} runs alternating")
    for label, ts in zip(("this tree", "--before tree"), times.values()):
        print(f"{label:22s} median {statistics.median(ts):.3f}  "
              + " ".join(f"{t:.3f}" for t in ts))
    print(f"{'bare python -c pass':22s} {bare:.3f}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", metavar="DIR", help="another source tree to compare with "
                    "(default: none, this tree only)")
    ap.add_argument("--calls", type=int, default=50, help="calls to time (default 50)")
    ap.add_argument("--cli", type=int, metavar="RUNS", default=None,
                    help="instead: time 'python -m host.cli --help' RUNS times in this tree "
                         "and in --before (default: time run_program)")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.cli:
        here = Path(__file__).resolve().parent.parent
        return help_times([here] + ([Path(args.before).resolve()] if args.before else []),
                          args.cli)
    now = measure(args.calls)
    if args.json:
        print(json.dumps(now))
        return 0
    before = None
    if args.before:
        env = {**os.environ, "PYTHONPATH": str(Path(args.before).resolve()),
               "BENCH_NO_PATH": "1"}
        code = ("import runpy, sys; sys.argv = ['x', '--json', '--calls', "
                f"'{args.calls}']; runpy.run_path({str(Path(__file__))!r}, "
                "run_name='__main__')")
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              cwd=Path(args.before).resolve(),
                              text=True, check=True)
        before = json.loads(done.stdout.strip().splitlines()[-1])
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          f"({os.cpu_count()} cores, shared)")
    print(f"median of {args.calls} calls after the first, milliseconds of wall time")
    head = f"{'part':<14}" + (f"{'before':>10}" if before else "") + f"{'now':>10}"
    print(head + ("   ratio" if before else ""))
    for k, v in now.items():
        line = f"{k:<14}" + (f"{before[k]:10.3f}" if before else "") + f"{v:10.3f}"
        if before:
            line += f"   {before[k] / v:5.1f}x"
        print(line)
    return 0


if __name__ == "__main__":
    if "BENCH_NO_PATH" not in os.environ:
        sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    raise SystemExit(main())
