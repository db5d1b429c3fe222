"""Grade a class: many submissions, each one's rows written as it finishes, in parallel, sharded.

:func:`grade` grades each student folder with
:func:`course_kin.classroom.grader.grading.grade_submission`
and appends its rows to the grades CSV as soon as it is done (flushed to disk: a crash loses only
the submissions being graded; ``resume=True`` skips the students already in the file). No
submission stops the batch: whatever goes wrong while grading one gives that student "error"
rows. ``jobs`` submissions are graded at once; the file is rewritten at the end in the order
of the folders given, so its content does not depend on ``jobs``. ``shard=(i, n)`` grades only
the ``i``-th of ``n`` parts of the class (folders sorted by name, every ``n``-th from the
``i``-th, ``0 <= i < n``); :func:`course_kin.classroom.grader.gradebook.merge` joins the parts.
With ``feedback`` (a folder), each student's feedback file is written as their grading ends
(:mod:`.feedback`). Student names are the folders' names made printable
(:func:`.csv_files.safe_name`), and every CSV cell is safe to open in a spreadsheet.

>>> shard_of(["c", "a", "b", "d"], (1, 2))
['b', 'd']
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from course_kin.classroom.grader import csv_files, feedback, grading, notebooks
from course_kin.classroom.grader.grading import COLUMNS, Settings


def shard_of(names, shard: tuple[int, int] | None):
    """The names of shard ``(i, n)``: sorted, every ``n``-th from the ``i``-th."""
    ordered = sorted(names)
    if shard is None:
        return ordered
    i, n = shard
    return ordered[i::n]


def read_rows(path) -> list[dict]:
    """The rows of a grades CSV (``ValueError`` naming the file if it is not one)."""
    return csv_files.read(path, COLUMNS)


def write_rows(path, rows) -> None:
    """Write a whole grades CSV at once (a new file renamed over the old)."""
    csv_files.write(path, COLUMNS, rows)


def student_folders(dirs) -> list[tuple[str, Path]]:
    """(name, folder) for each student folder; every folder checked before a kernel starts."""
    folders = [Path(folder) for folder in dirs]
    for folder in folders:
        if not folder.is_dir():
            raise ValueError(f"student folder: expected a directory, got {str(folder)!r}")
    names = [csv_files.safe_name(folder.name) for folder in folders]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"student folders: expected one folder per student, got "
                         f"{', '.join(twice)} more than once")
    return list(zip(names, folders, strict=True))


def _check_inputs(dirs, roster, shard):
    named = student_folders(dirs)
    if roster is not None:
        missing = [n for n, _ in named if n not in roster]
        if missing:
            raise ValueError(f"--roster: expected every student in the roster, got "
                             f"{', '.join(missing[:5])} not in it")
    if shard is not None:
        i, n = shard
        if not (isinstance(i, int) and isinstance(n, int) and 0 <= i < n):
            raise ValueError(f"shard: expected i/n with 0 <= i < n, got {i}/{n}")
    by_name = dict(named)
    return [(name, by_name[name]) for name in shard_of(by_name, shard)]


def _check_settings(settings: Settings, jobs) -> None:
    for name, value in (("timeout", settings.timeout),
                        ("notebook_limit", settings.notebook_limit)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ValueError(f"{name}: expected a positive number of seconds, got {value!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: expected a positive integer, got {jobs!r}")


def _course_checks(course, wanted) -> dict:
    checks = notebooks.course_checks(Path(course))
    if not checks:
        raise ValueError(f"course: expected the folder of the course's notebooks, got "
                         f"{str(course)!r}, which holds none")
    if wanted is None:
        return checks
    unknown = sorted(set(wanted) - set(checks))
    if unknown:
        raise ValueError(f"notebooks: expected names among {', '.join(checks)}, got "
                         f"{', '.join(unknown)}")
    return {stem: checks[stem] for stem in wanted}


def _resumed(out_csv: Path, resume: bool, checks: dict) -> dict[str, list[dict]]:
    """The students fully graded in ``out_csv`` (with ``resume``), with their rows."""
    kept: dict[str, list[dict]] = {}
    for r in read_rows(out_csv) if resume and out_csv.exists() else []:
        kept.setdefault(r["student"], []).append(r)
    wanted = sum(len(c) for c in checks.values())
    return {s: rows for s, rows in kept.items() if len(rows) == wanted}


def _error_rows(name: str, checks: dict, seed) -> list[dict]:
    return [{"student": name, "notebook": stem, "exercise": ex, "status": "error",
             "seed": "" if seed is None else str(seed)}
            for stem, cc in checks.items() for ex, _ in cc]


def grade(dirs, out_csv, settings: Settings | None = None, course: Path = notebooks.COURSE,
          notebooks=None, roster: dict[str, int] | None = None, jobs: int = 1,
          resume: bool = False, shard: tuple[int, int] | None = None,
          feedback_dir=None) -> list[dict]:
    """Grade each student folder in ``dirs`` into the CSV ``out_csv``; returns all its rows.

    ``roster`` (student -> seed) grades each student with the roster's seed whatever the
    submission says; without it, the seed of the submission's ``student.toml``. With
    ``feedback_dir``, each graded student's feedback file is written there.
    """
    settings = settings or Settings()
    _check_settings(settings, jobs)
    checks = _course_checks(course, notebooks)
    todo = _check_inputs(dirs, roster, shard)
    out_csv = Path(out_csv)
    done = _resumed(out_csv, resume, checks)
    write_rows(out_csv, [r for rows in done.values() for r in rows])
    lock, results = threading.Lock(), {}

    def one(name, folder):
        seed = roster[name] if roster is not None else grading.submitted_seed(folder)
        try:
            rows = grading.grade_submission(name, folder, checks, seed, settings)
        except Exception:  # noqa: BLE001 - no submission stops the batch
            rows = _error_rows(name, checks, seed)
        with lock:
            results[name] = rows
            csv_files.append(out_csv, COLUMNS, rows)
            if feedback_dir is not None:
                feedback.write(feedback_dir, name, rows)

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for future in as_completed([pool.submit(one, name, folder) for name, folder in todo
                                    if name not in done]):
            future.result()
    order = [name for name, _ in todo] + sorted(set(done) - {name for name, _ in todo})
    rows = [r for name in order for r in results.get(name, done.get(name, []))]
    write_rows(out_csv, rows)
    return rows
