"""Benchmark: the Monte Carlo tolerance analysis, whole process, against plain numpy and the
paper's way of evaluating the model.

The paper ("Geometric model of FANUC LR Mate 100iB considering the dimensional and generalized
coordinates errors") evaluates its symbolic model by substituting numbers and evaluating
(MATLAB ``subs`` then ``double``). Here, for 10^6 samples of the 10 errors at the paper's pose:

1. ``course-kin tolerance ... --samples 1000000 --json`` as a subprocess: interpreter start,
   loading the generated model and Jacobians (from the cache folder once warm; the first, cold
   run also imports sympy and derives), sampling, statistics, JSON, all included;
2. a plain numpy script doing the same (a hand-written closed form of the FANUC's 0_6T, the same
   draws' distribution, the same four statistics of the two norms), as a subprocess;
3. the paper's way, ``T.subs(values).evalf()`` per sample on the derived symbolic 0_6T, timed on
   a few samples and extrapolated to 10^6 (in-process, the derivation not counted);
4. Robotics Toolbox for Python (``ETS.eval``), only if it is importable (it is not a dependency).

5. in-process (``--repeat`` but at least 5 interleaved runs, best kept): the same plain numpy
   Monte Carlo as a function against ``tolerance.monte_carlo`` with its model compiled; the
   ratio must be at most 1.2.

Each subprocess is run ``--repeat`` times, the runs of the two interleaved, and the best wall
and CPU times kept (the machine is shared: a burst of load should not hit one side only). The
ratios are printed; exit status 1 if the package takes more than 1.5 times the plain script, or if
the two disagree by more than 1 % on mean, std or p95.

Usage::

    python benchmarks/bench_tolerance.py [--samples 1000000] [--repeat 3] [--paper-samples 20]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

MAX_RATIO = 1.5
POSE = ["45", "12", "22.5", "-15", "90"]
TOL_DQ, TOL_DL = 0.05, 0.1

PLAIN_MC = r'''
import numpy as np


def plain_mc(N, tol_dq, tol_dl):
    """The whole Monte Carlo in plain numpy: tol_dq in degrees, tol_dl in mm."""
    q = np.deg2rad([45.0, 12.0, 22.5, -15.0, 90.0])
    l = np.array([350.0, 150.0, 250.0, 220.0, 225.0])
    rng = np.random.default_rng(12345)
    tol = np.array([tol_dq] * 5 + [tol_dl] * 5)
    e = rng.uniform(-tol, tol, (N, 10))

    def pose(q1, q2, q3, q4, q5, l0, l1, l2, l3, l4):
        """FANUC LR Mate 100iB: R = Rz(q1) Rx(q2+q3+q4) Ry(q5), tool point p."""
        a = q2 + q3 + q4
        c1, s1, c5, s5 = np.cos(q1), np.sin(q1), np.cos(q5), np.sin(q5)
        ca, sa = np.cos(a), np.sin(a)
        y = l1 - l2 * np.sin(q2) + l3 * np.cos(q2 + q3) + l4 * ca
        z = l0 + l2 * np.cos(q2) + l3 * np.sin(q2 + q3) + l4 * sa
        R = [[c1 * c5 - s1 * sa * s5, -s1 * ca, c1 * s5 + s1 * sa * c5],
             [s1 * c5 + c1 * sa * s5, c1 * ca, s1 * s5 - c1 * sa * c5],
             [-ca * s5, sa, ca * c5]]
        return R, (-s1 * y, c1 * y, z)

    Rn, pn = pose(*q, *l)
    dq = np.deg2rad(e[:, :5])
    R, p = pose(*(q[i] + dq[:, i] for i in range(5)), *(l[i] + e[:, 5 + i] for i in range(5)))
    pos = np.sqrt(sum((p[i] - pn[i]) ** 2 for i in range(3)))
    trace = sum(R[i][j] * Rn[i][j] for i in range(3) for j in range(3))
    ang = np.degrees(np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0)))

    def stats(x):
        return {"mean": float(x.mean()), "std": float(x.std()),
                "p95": float(np.percentile(x, 95)), "max": float(x.max())}

    return {"samples": N, "position_error_mm": stats(pos), "orientation_error_deg": stats(ang)}
'''

PLAIN_SCRIPT = PLAIN_MC + r'''
import json, sys

print(json.dumps(plain_mc(int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]))))
'''

#: In-process, the package's Monte Carlo (model compiled beforehand) against ``plain_mc``.
MAX_INPROCESS_RATIO = 1.2


def _in_process(n: int, repeat: int) -> tuple[float, float]:
    """Best seconds of ``plain_mc`` and of ``tolerance.monte_carlo`` in this process, the runs
    interleaved; the package's model is compiled (one warm-up call) before timing, as the plain
    script has nothing to compile."""
    import numpy as np

    from course_kin.analysis.tolerance import monte_carlo
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    namespace: dict = {}
    exec(PLAIN_MC, namespace)  # noqa: S102 - our own source text, above
    plain_mc = namespace["plain_mc"]
    q = np.deg2rad([float(v) for v in POSE])
    monte_carlo(SCHEME, q, np.deg2rad(TOL_DQ), TOL_DL, samples=1000)       # compile the model
    best = {"plain": float("inf"), "package": float("inf")}
    for _ in range(repeat):
        t0 = time.perf_counter()
        plain_mc(n, TOL_DQ, TOL_DL)
        best["plain"] = min(best["plain"], time.perf_counter() - t0)
        t0 = time.perf_counter()
        monte_carlo(SCHEME, q, np.deg2rad(TOL_DQ), TOL_DL, samples=n)
        best["package"] = min(best["package"], time.perf_counter() - t0)
    return best["plain"], best["package"]


def _timed(cmd: list[str]) -> tuple[float, float, dict]:
    """Wall and CPU seconds (user + system, of the child) of one run, and its JSON output."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, json.loads(proc.stdout)


def _interleaved(commands: dict[str, list[str]], repeat: int) -> dict[str, tuple]:
    """Best wall and CPU time of each command, the runs interleaved (a, b, a, b, ...) so that a
    burst of load on this shared machine hits both alike."""
    best = {name: (float("inf"), float("inf"), None) for name in commands}
    for _ in range(repeat):
        for name, cmd in commands.items():
            wall, cpu, out = _timed(cmd)
            w, c, _ = best[name]
            best[name] = (min(w, wall), min(c, cpu), out)
    return best


def _paper_way(samples: int) -> float:
    """Seconds per sample of subs-and-evaluate on the symbolic 0_6T (derivation excluded)."""
    import numpy as np
    import sympy

    from course_kin.model.perturbation import derive
    from course_kin.robots.fanuc_lr_mate_100ib import PAPER_POSE_DEG, SCHEME

    T = derive(SCHEME, errors=True)[-1]
    rng = np.random.default_rng(1)
    base = dict(zip(SCHEME.q, np.deg2rad(PAPER_POSE_DEG), strict=True))
    base.update(zip(SCHEME.l, SCHEME.nominal_lengths, strict=True))
    zero = {s: 0 for s in SCHEME.error_parameters}
    t0 = time.perf_counter()
    nominal = np.array(T.subs({**base, **zero}).evalf(), dtype=float)
    for _ in range(samples):
        e = rng.uniform(-1, 1, 10) * ([np.deg2rad(TOL_DQ)] * 5 + [TOL_DL] * 5)
        values = {**base, **dict(zip(SCHEME.error_parameters, e, strict=True))}
        real = np.array(T.subs(values).evalf(), dtype=float)
        np.linalg.norm(real[:3, 3] - nominal[:3, 3])
        np.arccos(np.clip((np.trace(real[:3, :3] @ nominal[:3, :3].T) - 1) / 2, -1, 1))
    del sympy
    return (time.perf_counter() - t0) / samples


def _toolbox(samples: int) -> float | None:
    """Seconds for ``samples`` poses with Robotics Toolbox's ETS.eval, or None if absent."""
    try:
        import numpy as np
        import roboticstoolbox as rtb
    except ImportError:
        print("  Robotics Toolbox: not importable, skipped")
        return None
    # T_(i-1)_i = Trans(offset) Rot(q_i), link by link as in the FANUC's scheme
    ets = (rtb.ET.tz(350) * rtb.ET.Rz() * rtb.ET.ty(150) * rtb.ET.Rx() * rtb.ET.tz(250)
           * rtb.ET.Rx() * rtb.ET.ty(220) * rtb.ET.Rx() * rtb.ET.Ry() * rtb.ET.ty(225))
    rng = np.random.default_rng(2)
    qs = rng.uniform(-1, 1, (samples, 5))
    t0 = time.perf_counter()
    try:
        for q in qs:
            ets.eval(q)
    except (AttributeError, TypeError) as exc:   # another toolbox version: report, do not fail
        print(f"  Robotics Toolbox: ETS.eval unavailable ({exc}), skipped")
        return None
    return time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--paper-samples", type=int, default=20)
    args = parser.parse_args(argv)
    n = args.samples

    print(f"python {platform.python_version()}, {os.cpu_count()} cores, samples {n}, "
          f"best of {args.repeat} runs, tolerances dq {TOL_DQ} deg, dl {TOL_DL} mm (uniform)")
    cli = [sys.executable, "-m", "course_kin", "tolerance", "--q", *POSE, "--tol-dq", str(TOL_DQ),
           "--tol-dl", str(TOL_DL), "--samples", str(n), "--json"]
    with tempfile.TemporaryDirectory() as tmp:
        script = os.path.join(tmp, "plain_mc.py")
        with open(script, "w") as fh:
            fh.write(PLAIN_SCRIPT)
        plain_cmd = [sys.executable, script, str(n), str(TOL_DQ), str(TOL_DL)]
        best = _interleaved({"empty": [sys.executable, "-c", "print('{}')"],
                             "plain": plain_cmd, "package": cli}, args.repeat)
    t_empty = best["empty"][0]
    (t_plain, c_plain, plain), (t_pkg, c_pkg, pkg) = best["plain"], best["package"]

    print(f"  interpreter start alone            {t_empty:8.3f} s")
    print(f"  plain numpy script (whole process) {t_plain:8.3f} s wall, {c_plain:6.3f} s CPU")
    print(f"  course-kin tolerance (whole)       {t_pkg:8.3f} s wall, {c_pkg:6.3f} s CPU")
    print(f"  ratio to plain numpy: wall {t_pkg / t_plain:5.2f}, CPU {c_pkg / c_plain:5.2f} "
          f"(wall must be <= {MAX_RATIO:g})")

    p_in, k_in = _in_process(n, max(args.repeat, 5))
    print(f"  in-process, model compiled: plain {p_in:.3f} s, tolerance.monte_carlo {k_in:.3f} s, "
          f"ratio {k_in / p_in:5.2f} (must be <= {MAX_INPROCESS_RATIO:g})")

    worst = 0.0
    for key in ("position_error_mm", "orientation_error_deg"):
        for stat in ("mean", "std", "p95"):
            a, b = pkg[key][stat], plain[key][stat]
            worst = max(worst, abs(a - b) / abs(b))
    print(f"  largest relative difference of mean/std/p95 (different seeds): {worst:.4f}")

    per_sample = _paper_way(args.paper_samples)
    t_paper = per_sample * n
    print(f"  paper's subs-and-evaluate way      {t_paper:8.0f} s extrapolated from "
          f"{args.paper_samples} samples ({per_sample * 1e3:.1f} ms each): "
          f"{t_paper / t_pkg:.0f}x the package")

    t_rtb = _toolbox(1000)
    if t_rtb is not None:
        print(f"  Robotics Toolbox ETS.eval          {t_rtb * n / 1000:8.1f} s extrapolated "
              f"from 1000 poses (poses only, no statistics)")

    ok = t_pkg / t_plain <= MAX_RATIO and worst <= 0.01 and k_in / p_in <= MAX_INPROCESS_RATIO
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
