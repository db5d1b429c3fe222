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

>>> shard_of(["c", "a", "b", "d"], (1, 2))
['b', 'd']
"""

from __future__ import annotations

import csv
import os
import threading
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from course_kin.classroom.grader import grading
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
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path}: expected a grades file with columns "
                             f"{','.join(COLUMNS)}, got {','.join(reader.fieldnames or ())}")
        return list(reader)


def _check_inputs(dirs, checks, roster, shard):
    folders = [Path(folder) for folder in dirs]
    for folder in folders:   # every folder checked before the first kernel starts
        if not folder.is_dir():
            raise ValueError(f"student folder: expected a directory, got {str(folder)!r}")
    names = [folder.name for folder in folders]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"student folders: expected one folder per student, got "
                         f"{', '.join(twice)} more than once")
    if roster is not None:
        missing = [n for n in names if n not in roster]
        if missing:
            raise ValueError(f"--roster: expected every student in the roster, got "
                             f"{', '.join(missing[:5])} not in it")
    if shard is not None:
        i, n = shard
        if not (isinstance(i, int) and isinstance(n, int) and 0 <= i < n):
            raise ValueError(f"shard: expected i/n with 0 <= i < n, got {i}/{n}")
    by_name = dict(zip(names, folders, strict=True))
    return [(name, by_name[name]) for name in shard_of(names, shard)]


def grade(dirs, out_csv, settings: Settings | None = None, course: Path = grading.COURSE,
          notebooks=None, roster: dict[str, int] | None = None, jobs: int = 1,
          resume: bool = False, shard: tuple[int, int] | None = None) -> list[dict]:
    """Grade each student folder in ``dirs`` into the CSV ``out_csv``; returns all its rows.

    ``roster`` (student -> seed) grades each student with the roster's seed whatever the
    submission says; without it, the seed of the submission's ``student.toml``.
    """
    settings = settings or Settings()
    for name, value in (("timeout", settings.timeout),
                        ("notebook_limit", settings.notebook_limit)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ValueError(f"{name}: expected a positive number of seconds, got {value!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: expected a positive integer, got {jobs!r}")
    checks = grading.course_checks(Path(course))
    if not checks:
        raise ValueError(f"course: expected the folder of the course's notebooks, got "
                         f"{str(course)!r}, which holds none")
    if notebooks is not None:
        unknown = sorted(set(notebooks) - set(checks))
        if unknown:
            raise ValueError(f"notebooks: expected names among {', '.join(checks)}, got "
                             f"{', '.join(unknown)}")
        checks = {stem: checks[stem] for stem in notebooks}
    todo = _check_inputs(dirs, checks, roster, shard)
    out_csv = Path(out_csv)
    kept = read_rows(out_csv) if resume and out_csv.exists() else []
    wanted = sum(len(c) for c in checks.values())
    done = {s for s in {r["student"] for r in kept}
            if sum(r["student"] == s for r in kept) == wanted}
    kept = [r for r in kept if r["student"] in done]
    _write(out_csv, kept)
    lock, results = threading.Lock(), {}

    def one(name, folder):
        seed = roster[name] if roster is not None else grading.submitted_seed(folder)
        try:
            rows = grading.grade_submission(name, folder, checks, seed, settings)
        except Exception:  # noqa: BLE001 - no submission stops the batch
            rows = [{"student": name, "notebook": stem, "exercise": ex, "status": "error",
                     "seed": "" if seed is None else str(seed)}
                    for stem, cc in checks.items() for ex, _ in cc]
        with lock:
            results[name] = rows
            _append(out_csv, rows)
        return rows

    pending = [(name, folder) for name, folder in todo if name not in done]
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for future in as_completed([pool.submit(one, *job) for job in pending]):
            future.result()
    order = [name for name, _ in todo] + sorted(done - {name for name, _ in todo})
    kept_by = {}
    for r in kept:
        kept_by.setdefault(r["student"], []).append(r)
    rows = [r for name in order for r in results.get(name, kept_by.get(name, []))]
    _write(out_csv, rows)
    return rows


def _write(path: Path, rows) -> None:
    """Write the whole file at once (a new file beside it, then renamed over it)."""
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _append(path: Path, rows) -> None:
    with open(path, "a", newline="", encoding="utf-8") as f:
        csv.DictWriter(f, fieldnames=COLUMNS).writerows(rows)
        f.flush()
        os.fsync(f.fileno())
