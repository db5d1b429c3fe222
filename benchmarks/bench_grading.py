"""What grading costs: CPU per full submission, and the speed-up of ``--jobs 2``.

Issue 16 asks for at most 30 s of CPU per full submission (all the course's notebooks, with
their solutions) and at least 1.6x with two jobs. The script grades the course's own notebooks
as submissions, each in its sandbox (bubblewrap, as ``course-kin grade`` does), and measures

- **CPU per submission**: the grader's own CPU time plus that of every process it waited for
  (``resource.getrusage``: the sandbox, its runner, the kernels), for one submission;
- **speed-up**: the wall time of ``--submissions`` submissions with ``jobs=1`` against
  ``jobs=2`` (the grades must be identical).

Wall times depend on what else the machine does: run it alone. Exit status 1 if a goal is
missed or the two runs disagree.

    python benchmarks/bench_grading.py                   # 2 submissions
    python benchmarks/bench_grading.py --submissions 4
    python benchmarks/bench_grading.py --notebooks 00_start_here 01_rotation_matrices
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

from course_kin.classroom.grader import batch, grading, sandbox

ROOT = Path(__file__).resolve().parents[1]


def _cpu() -> float:
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _class(folder: Path, n: int) -> list[Path]:
    out = []
    for i in range(n):
        student = folder / f"student{i:02d}"
        student.mkdir(parents=True)
        for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
            shutil.copy(path, student / path.name)
        out.append(student)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--submissions", type=int, default=2)
    parser.add_argument("--notebooks", nargs="*", metavar="STEM",
                        help="the notebooks of the speed-up runs (default: all)")
    args = parser.parse_args()
    reason = sandbox.available()
    if reason:
        print(f"bench_grading: {reason}", file=sys.stderr)
        return 1
    settings = grading.Settings(timeout=120, notebook_limit=600)
    print(f"course_kin grading benchmark, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"python {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        folders = _class(Path(tmp) / "class", args.submissions)
        start_cpu, start = _cpu(), time.perf_counter()
        rows = batch.grade(folders[:1], Path(tmp) / "one.csv", settings)
        cpu, wall = _cpu() - start_cpu, time.perf_counter() - start
        wrong = [r for r in rows if r["status"] != "correct"]
        print(f"one full submission ({len(rows)} exercises): CPU {cpu:.1f} s, wall {wall:.1f} s"
              f", {len(wrong)} not correct")
        start = time.perf_counter()
        batch.grade(folders, Path(tmp) / "j1.csv", settings, jobs=1, notebooks=args.notebooks)
        one = time.perf_counter() - start
        start = time.perf_counter()
        batch.grade(folders, Path(tmp) / "j2.csv", settings, jobs=2, notebooks=args.notebooks)
        two = time.perf_counter() - start
        same = (Path(tmp) / "j1.csv").read_bytes() == (Path(tmp) / "j2.csv").read_bytes()
    print(f"{args.submissions} submissions: jobs=1 {one:.1f} s, jobs=2 {two:.1f} s, "
          f"speed-up {one / two:.2f}x, identical grades: {same}")
    ok = cpu <= 30 and one / two >= 1.6 and same and not wrong
    print("goals (CPU <= 30 s, speed-up >= 1.6x): " + ("met" if ok else "NOT met"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
