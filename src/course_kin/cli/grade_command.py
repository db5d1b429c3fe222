"""The ``grade`` command: run students' notebooks and write their verdicts (see the guide).
"""

from __future__ import annotations

from pathlib import Path

from course_kin.cli.common import user_input
from course_kin.cli.parsing import (
    UsageError,
    _Once,
    _OnceFlag,
    finite_float,
)


def _grade_options(p):
    p.add_argument("dirs", nargs="+", metavar="DIR",
                   help="one folder per student, named after the student, holding their notebooks")
    p.add_argument("--out", required=True, metavar="FILE.csv", action=_Once,
                   help="the grades, one row per student, notebook and exercise "
                        "(refused if it exists, unless --force)")
    p.add_argument("--timeout", type=finite_float, default=30.0, metavar="S", action=_Once,
                   help="seconds a cell may run (default 30; an endless loop is stopped)")
    p.add_argument("--notebook-limit", type=finite_float, default=300.0, metavar="S",
                   action=_Once, help="seconds a notebook may run in all (default 300)")
    p.add_argument("--course", metavar="DIR", action=_Once,
                   help="the course's own notebooks, whose check cells are put back (default: "
                        "the notebooks/ folder of this repository)")
    p.add_argument("--force", action=_OnceFlag, help="overwrite FILE.csv if it exists")


def cmd_grade(args) -> str:
    from course_kin.classroom import grading

    for option, value in (("--timeout", args.timeout), ("--notebook-limit", args.notebook_limit)):
        if value <= 0:
            raise UsageError(f"{option}: expected a positive number of seconds, got {value:g}")
    course = Path(args.course) if args.course else grading.COURSE
    if not course.is_dir():
        raise UsageError(f"--course: expected the folder of the course's notebooks, got "
                         f"{str(course)!r}, which is not a folder")
    out = Path(args.out)
    if out.exists() and not args.force:
        raise UsageError(f"--out: expected a new file (or --force to overwrite), got "
                         f"{str(out)!r}, which exists")
    if not out.parent.is_dir():
        raise UsageError(f"--out: expected a file in an existing folder, got {str(out)!r}")
    with user_input():   # only the folders and options are checked before the first kernel
        rows = grading.grade(args.dirs, out, args.timeout, args.notebook_limit, course=course)
    return grading.summary_table(rows) + f"\n{len(rows)} rows in {out}"
