"""Benchmark: the numeric path, against hand-written numpy, in one run.

1. In-process, ``numeric.pose_function(SCHEME)`` against a tuned hand-written closed form of the
   FANUC LR Mate 100iB's T_0_6 (written below, independently of the package: the same formulas
   entry by entry into a preallocated (4, 4, N) buffer with ufunc ``out=``), for N = 10^5 and
   10^6 poses, without errors (q per pose, nominal l) and with errors (q, dq, dl per pose). The
   two are run interleaved, best CPU time of ``--repeat``; they must agree to 1e-9.
2. Whole process, warm cache: ``course-kin pose --q 45 12 22.5 -15 90 --dq 0.35 0 0 0 0``
   against ``python -c "import numpy"``, best of ``--repeat``, interleaved (subprocess timing).
3. Cold and warm start of ``course-kin pose --robot FILE`` (CPU time of the whole process, user +
   system, from ``resource.getrusage`` of the children): cold in a fresh cache folder (sympy
   imported, the code generated from the link product), warm in the same folder again, for the
   shipped robots (FANUC LR Mate 100iB and 200iD, PUMA 560, the course's six-joint URDF), a
   Panda-like arm (7 joints and a flange, modified DH, 16 frames), a random six-joint DH arm
   with non-round fixed angles, and example-robot-data's z1, xarm7 and so101 URDFs (when
   installed). Budget: cold at most 3 s of CPU for any robot of up to 8 joints and 16 frames.

Ratios are printed as speed relative to the baseline (1.0 = as fast; the package's targets: at
least 1.5 in-process, whole process at most 3x the time of importing numpy). Exit status 1 if
the results disagree or a target is missed.

Usage::

    python benchmarks/bench_numeric.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import numpy as np

MIN_SPEED = 1.5
MAX_PROCESS_RATIO = 3.0
MAX_COLD_CPU = 3.0

PANDA_TOML = """name = "Panda-like arm"
convention = "modified"
lengths = { d1 = 333.0, d3 = 316.0, a4 = 82.5, d5 = 384.0, a7 = 88.0, df = 107.0 }
""" + "".join(f"""
[[dh]]
joint = "{kind}"
theta = 0
d = {d}
a = {a}
alpha = {alpha}
""" for kind, d, a, alpha in [
    ("revolute", '"d1"', 0, 0), ("revolute", 0, 0, -90), ("revolute", '"d3"', 0, 90),
    ("revolute", 0, '"a4"', 90), ("revolute", '"d5"', '"-a4"', -90), ("revolute", 0, 0, 90),
    ("revolute", 0, '"a7"', 90), ("fixed", '"df"', 0, 0)])


#: Example-robot-data's plain URDFs: (name, path under its robots folder, tip, joints).
ERD = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
ERD_URDFS = [("z1", "z1_description/urdf/z1.urdf", "gripperMover", 7),
             ("xarm7", "xarm_description/urdf/xarm7.urdf", "link_eef", 7),
             ("so101", "so_arm_description/urdf/so101.urdf", "gripper_frame_link", 5)]


def random_arm_toml(seed: int = 7) -> str:
    """A six-joint standard DH arm with non-round angles and lengths (3 decimals)."""
    rng = np.random.default_rng(seed)
    lengths, rows = [], []
    for i in range(1, 7):
        lengths += [f"d{i} = {rng.uniform(50, 400):.3f}", f"a{i} = {rng.uniform(50, 400):.3f}"]
        rows.append(f"""
[[dh]]
joint = "revolute"
theta = {rng.uniform(-180, 180):.3f}
d = "d{i}"
a = "a{i}"
alpha = {rng.uniform(-180, 180):.3f}
""")
    return ('name = "random arm"\nconvention = "standard"\n'
            f"lengths = {{ {', '.join(lengths)} }}\n" + "".join(rows))


def closed_form(q, l, dq=None, dl=None):  # noqa: E741
    """T_0_6 of the FANUC, hand-written: R = Rz(q1) Rx(q2+q3+q4) Ry(q5), tool point p.

    q (N, 5) rad, l (5,) mm, dq (N, 5) rad and dl (N, 5) mm or None. Returns (N, 4, 4).
    """
    q1, q2, q3, q4, q5 = q.T
    l0, l1, l2, l3, l4 = l
    if dq is not None:
        e1, e2, e3, e4, e5 = dq.T
        f0, f1, f2, f3, f4 = dl.T
        q1, q2, q3, q4, q5 = q1 + e1, q2 + e2, q3 + e3, q4 + e4, q5 + e5
        l0, l1, l2, l3, l4 = l0 + f0, l1 + f1, l2 + f2, l3 + f3, l4 + f4
    out = np.empty((4, 4, q.shape[0]))
    o = out
    q23 = q2 + q3
    a = q23 + q4
    c1, s1, c5, s5 = np.cos(q1), np.sin(q1), np.cos(q5), np.sin(q5)
    ca = np.cos(a)
    sa = np.sin(a, out=o[2, 1])
    s1s5, c1s5, s1c5, c1c5 = s1 * s5, c1 * s5, s1 * c5, c1 * c5
    np.multiply(sa, s1s5, out=o[0, 0])
    np.subtract(c1c5, o[0, 0], out=o[0, 0])
    np.multiply(s1, ca, out=o[0, 1])
    np.negative(o[0, 1], out=o[0, 1])
    np.multiply(sa, s1c5, out=o[0, 2])
    np.add(o[0, 2], c1s5, out=o[0, 2])
    np.multiply(sa, c1s5, out=o[1, 0])
    np.add(o[1, 0], s1c5, out=o[1, 0])
    np.multiply(c1, ca, out=o[1, 1])
    np.multiply(sa, c1c5, out=o[1, 2])
    np.subtract(s1s5, o[1, 2], out=o[1, 2])
    np.multiply(ca, s5, out=o[2, 0])
    np.negative(o[2, 0], out=o[2, 0])
    np.multiply(ca, c5, out=o[2, 2])
    y = l1 - l2 * np.sin(q2) + l3 * np.cos(q23) + l4 * ca
    np.multiply(s1, y, out=o[0, 3])
    np.negative(o[0, 3], out=o[0, 3])
    np.multiply(c1, y, out=o[1, 3])
    np.multiply(l2, np.cos(q2), out=o[2, 3])
    o[2, 3] += l0
    o[2, 3] += l3 * np.sin(q23)
    o[2, 3] += l4 * sa
    o[3, :3] = 0.0
    o[3, 3] = 1.0
    return np.moveaxis(out, (0, 1), (-2, -1))


def _best_interleaved(functions: dict, repeat: int) -> dict:
    """Best CPU time (``time.process_time``) of each function, runs interleaved (a, b, b, a):
    on a shared machine the CPU time of this one thread is steadier than the wall time, and the
    work (numpy ufuncs) is single-threaded, so both measure the same thing when the machine idles.
    """
    best = dict.fromkeys(functions, float("inf"))
    order = list(functions.items())
    for _ in range(repeat):
        order.reverse()  # a, b, then b, a: whichever runs first in a round is not always the same
        for name, f in order:
            t0 = time.process_time()
            f()
            best[name] = min(best[name], time.process_time() - t0)
    return best


def in_process(repeat: int) -> bool:
    from course_kin.numeric.pose import pose_function
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    fk = pose_function(SCHEME)
    l = np.array(SCHEME.nominal_lengths)  # noqa: E741
    ok = True
    print(f"In-process CPU time, best of {repeat} interleaved"
          " (speed = hand-written time / package time)")
    for n in (10**5, 10**6):
        rng = np.random.default_rng(n)
        q = rng.uniform(-np.pi, np.pi, (n, 5))
        dq = rng.normal(0, 0.01, (n, 5))
        dl = rng.normal(0, 0.1, (n, 5))
        for label, args in (("no errors", (q, l)), ("with errors", (q, l, dq, dl))):
            agree = float(np.max(np.abs(fk(*args) - closed_form(*args))))
            best = _best_interleaved(
                {"package": lambda a=args: fk(*a), "hand": lambda a=args: closed_form(*a)},
                repeat)
            speed = best["hand"] / best["package"]
            good = speed >= MIN_SPEED and agree < 1e-9
            ok &= good
            print(f"  N = {n:>7}, {label:<11}: pose_function {best['package'] * 1e3:7.1f} ms,"
                  f" hand-written {best['hand'] * 1e3:7.1f} ms, speed {speed:4.2f}"
                  f" (>= {MIN_SPEED}), max |difference| {agree:.1e}" + ("" if good else "  FAIL"))
    return ok


def _process_time(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def whole_process(repeat: int) -> bool:
    exe = shutil.which("course-kin", path=os.path.dirname(sys.executable)) or "course-kin"
    pose = [exe, "pose", "--q", "45", "12", "22.5", "-15", "90", "--dq", "0.35", "0", "0", "0",
            "0"]
    numpy_only = [sys.executable, "-c", "import numpy"]
    subprocess.run(pose, check=True, capture_output=True)  # warm the cache
    best = {"pose": float("inf"), "numpy": float("inf")}
    for _ in range(repeat):
        best["pose"] = min(best["pose"], _process_time(pose))
        best["numpy"] = min(best["numpy"], _process_time(numpy_only))
    ratio = best["pose"] / best["numpy"]
    good = ratio <= MAX_PROCESS_RATIO
    print(f"Whole process, warm cache, best of {repeat} interleaved")
    print(f"  python -c 'import numpy'  {best['numpy'] * 1e3:6.1f} ms")
    print(f"  course-kin pose ...       {best['pose'] * 1e3:6.1f} ms")
    print(f"  ratio {ratio:.2f} (<= {MAX_PROCESS_RATIO})" + ("" if good else "  FAIL"))
    return good


def _cpu_of(cmd: list[str], env: dict) -> float:
    """User + system CPU seconds of one subprocess (and its children)."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cold_and_warm(repeat: int) -> bool:
    import tempfile

    from course_kin.model.robot_files import robot_file

    exe = shutil.which("course-kin", path=os.path.dirname(sys.executable)) or "course-kin"
    folder = tempfile.mkdtemp(prefix="bench_numeric_")
    panda, arm = os.path.join(folder, "panda.toml"), os.path.join(folder, "random.toml")
    with open(panda, "w") as handle:
        handle.write(PANDA_TOML)
    with open(arm, "w") as handle:
        handle.write(random_arm_toml())
    robots = [("FANUC LR Mate 100iB", [str(robot_file("fanuc_lr_mate_100ib"))], 5),
              ("FANUC LR Mate 200iD", [str(robot_file("fanuc_lr_mate_200id"))], 6),
              ("PUMA 560", [str(robot_file("puma560"))], 6),
              ("course_arm6.urdf", [str(robot_file("course_arm6.urdf")), "--tip", "tool0"], 6),
              ("Panda-like, 7 joints + flange", [panda], 7),
              ("random 6-joint DH, non-round", [arm], 6)]
    robots += [(f"example-robot-data {name}", [str(ERD / path), "--tip", tip], n)
               for name, path, tip, n in ERD_URDFS if (ERD / path).exists()]
    ok = True
    print(f"Cold and warm course-kin pose --robot FILE, CPU (user + system) of the whole process,"
          f" best of {repeat}")
    for label, path, n in robots:
        cmd = [exe, "pose", "--robot", *path, "--q", *(["10"] * n), "--dq", *(["0.1"] * n)]
        cold, warm = float("inf"), float("inf")
        for _ in range(repeat):
            cache = tempfile.mkdtemp(prefix="cache_", dir=folder)
            env = dict(os.environ, COURSE_KIN_CACHE=cache)
            cold = min(cold, _cpu_of(cmd, env))
            warm = min(warm, _cpu_of(cmd, env))
            shutil.rmtree(cache)
        good = cold <= MAX_COLD_CPU
        ok &= good
        print(f"  {label:<31} cold {cold:5.2f} s, warm {warm:5.2f} s (cold <= {MAX_COLD_CPU} s)"
              + ("" if good else "  FAIL"))
    shutil.rmtree(folder)
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--cold-only", action="store_true",
                        help="only the cold and warm start of course-kin pose --robot FILE")
    args = parser.parse_args()
    import sympy

    print(f"course_kin numeric benchmark, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, sympy {sympy.__version__},"
          f" {platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    parser_cold = args.cold_only
    ok = True
    if not parser_cold:
        ok &= in_process(args.repeat)
        ok &= whole_process(args.repeat)
    ok &= cold_and_warm(min(args.repeat, 3))
    print("OK" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
