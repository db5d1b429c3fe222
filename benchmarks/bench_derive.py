"""Benchmark: the paper's way of deriving the error model against ``perturbation.derive``.

The paper ("Geometric model of FANUC LR Mate 100iB considering the dimensional and generalized
coordinates errors") replaces q_i by q_i + dq_i and l_i by l_i + dl_i, then calls ``simplify``
on every link matrix and after every product. ``course_kin.model.perturbation.derive`` holds each
sum
in one stand-in symbol while multiplying and contracts angle sums with a cheap rule instead.

Measured here:

1. in-process: wall time (``time.perf_counter``) of ``derive(SCHEME, errors=True)`` with its
   cache cleared (best of several runs) and of ``derive_paper_way(SCHEME)`` (one run); the same
   fast path for the six-axis FANUC LR Mate 200iD (robot file ``fanuc_lr_mate_200id``), which
   must stay under one second;
2. whole-process: ``python -m course_kin derive --errors --format sympy`` against a process
   that does the paper's way and prints the same matrix (``bench_derive.py --paper-only``),
   imports and interpreter start included;
3. compactness: sympy ``count_ops`` of all six frames and of the position column p6;
4. agreement: the two results are evaluated at seeded random points (every frame, in-process)
   and the two printed 0_6T (whole-process) are read back with ``sympify`` and compared.

Usage::

    python benchmarks/bench_derive.py              # everything (a few minutes: the paper's way
                                                   # runs twice, once in-process, once alone)
    python benchmarks/bench_derive.py --quick      # skip the in-process paper's way
    python benchmarks/bench_derive.py --paper-only # print the paper's 0_6T (used by the above)

Exit status 1 if the results disagree, derive --errors is not at least 30x faster
whole-process, or the six-axis arm's derive with errors takes a second or more.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time

import numpy as np
import sympy

from course_kin.model.perturbation import derive, derive_paper_way
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.model.symbols import symbol
from course_kin.numeric.pose import substitute
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

REQUIRED_SPEEDUP = 30.0
SIX_AXIS_LIMIT_S = 1.0
SEED = 2024
NAMES = [s.name for s in SCHEME.q + SCHEME.l + SCHEME.dq + SCHEME.dl]


def _one_line(T) -> str:
    """The same one-line form as ``course-kin derive --format sympy``."""
    return "Matrix(" + sympy.sstr(sympy.Matrix(T).tolist()) + ")"


def _read_back(text: str) -> sympy.Matrix:
    return sympy.Matrix(sympy.sympify(text.strip(), locals={n: symbol(n) for n in NAMES}))


def _random_points(n: int) -> list[dict]:
    rng = np.random.default_rng(SEED)
    points = []
    for _ in range(n):
        values = np.concatenate([
            rng.uniform(-np.pi, np.pi, 5),   # q1..q5, rad
            rng.uniform(50, 500, 5),         # l0..l4, mm
            rng.normal(0, 0.05, 5),          # dq1..dq5, rad
            rng.normal(0, 2.0, 5),           # dl0..dl4, mm
        ])
        points.append({symbol(n): float(v) for n, v in zip(NAMES, values, strict=True)})
    return points


def _largest_difference(A, B, points) -> float:
    worst = 0.0
    for values in points:
        a = np.array(sympy.Matrix(substitute(A, values)).evalf(30).tolist(), dtype=float)
        b = np.array(sympy.Matrix(substitute(B, values)).evalf(30).tolist(), dtype=float)
        worst = max(worst, float(np.max(np.abs(a - b))))
    return worst


def _run(cmd: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, done.stdout


def paper_only() -> int:
    """Derive the whole model the paper's way and print 0_6T on one line."""
    print(_one_line(derive_paper_way(SCHEME)[-1]))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paper-only", action="store_true", help="print the paper's 0_6T")
    parser.add_argument("--quick", action="store_true", help="skip the in-process paper's way")
    parser.add_argument("--repeat", type=int, default=5, help="runs of the fast path (best of)")
    args = parser.parse_args(argv)
    if args.paper_only:
        return paper_only()

    print(f"course_kin derivation benchmark, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"python {platform.python_version()}, sympy {sympy.__version__}, numpy {np.__version__},"
          f" {platform.machine()}, {os.cpu_count()} cores")
    print()

    # 1. in-process
    fast_times = []
    for _ in range(args.repeat):
        derive.cache_clear()
        t0 = time.perf_counter()
        fast = derive(SCHEME, errors=True)
        fast_times.append(time.perf_counter() - t0)
    t_fast = min(fast_times)
    print("In-process (time.perf_counter)")
    print(f"  derive(errors=True), cache cleared, best of {args.repeat}: {t_fast:.3f} s")
    six_axis = load_robot(robot_file("fanuc_lr_mate_200id"))
    six_times = []
    for _ in range(args.repeat):
        derive.cache_clear()
        t0 = time.perf_counter()
        derive(six_axis, errors=True)
        six_times.append(time.perf_counter() - t0)
    t_six = min(six_times)
    print(f"  {six_axis.name} ({six_axis.n_joints} joints), derive(errors=True), best of"
          f" {args.repeat}: {t_six:.3f} s (required: under {SIX_AXIS_LIMIT_S:.0f} s)")
    slow = None
    if not args.quick:
        t0 = time.perf_counter()
        slow = derive_paper_way(SCHEME)
        t_slow = time.perf_counter() - t0
        print(f"  derive_paper_way (simplify every link and product): {t_slow:.3f} s")
        print(f"  ratio: {t_slow / t_fast:.0f}x faster")
    print()

    # 2. whole process
    python = sys.executable
    cli = [python, "-m", "course_kin", "derive", "--errors", "--format", "sympy"]
    cli_runs = [_run(cli) for _ in range(args.repeat)]
    t_cli = min(t for t, _ in cli_runs)
    t_paper, paper_out = _run([python, os.path.abspath(__file__), "--paper-only"])
    ratio = t_paper / t_cli
    print("Whole process (interpreter start and imports included)")
    print(f"  course-kin derive --errors --format sympy, best of {args.repeat}: {t_cli:.3f} s")
    print(f"  the paper's way in its own process: {t_paper:.3f} s")
    print(f"  ratio: {ratio:.0f}x faster (required: at least {REQUIRED_SPEEDUP:.0f}x)")
    print()

    # 3. compactness
    T6_cli, T6_paper = _read_back(cli_runs[0][1]), _read_back(paper_out)
    print("Compactness (sympy count_ops)")
    print(f"  derive: all six frames {sum(sympy.count_ops(T) for T in fast)},"
          f" p6 {sympy.count_ops(fast[5][:3, 3])}")
    if slow is not None:
        print(f"  paper's way: all six frames {sum(sympy.count_ops(T) for T in slow)},"
              f" p6 {sympy.count_ops(slow[5][:3, 3])}")
    print(f"  printed 0_6T: course-kin {sympy.count_ops(T6_cli)},"
          f" paper's way {sympy.count_ops(T6_paper)}")
    print("  (the paper's printed p6 has 72)")
    print()

    # 4. agreement
    points = _random_points(3)
    worst = _largest_difference(T6_cli, T6_paper, points)
    if slow is not None:
        worst = max(worst, *(_largest_difference(a, b, points) for a, b in zip(fast, slow,
                                                                                 strict=True)))
    scope = "every frame and the printed 0_6T" if slow is not None else "the printed 0_6T"
    print(f"Agreement at {len(points)} seeded random points ({scope}):"
          f" largest difference {worst:.2e}")
    ok = worst < 1e-9 and ratio >= REQUIRED_SPEEDUP and t_six < SIX_AXIS_LIMIT_S
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
