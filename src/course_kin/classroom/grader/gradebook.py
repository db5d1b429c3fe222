"""The gradebook (one row per student, points per notebook and the total) and shard merging.

Points: one per exercise graded "correct". The CSV has the columns ``student``, ``seed``, one per
notebook (its stem), ``total``, and how many exercises were ``undecided`` (the judge could not
decide in its time) and ``refused`` (too large to grade), to look at before publishing; every
cell is safe to open in a spreadsheet (:mod:`.csv_files`).

>>> rows = [{"student": "ana", "notebook": "00", "exercise": "a", "status": "correct",
...          "seed": "7"}, {"student": "ana", "notebook": "00", "exercise": "b",
...          "status": "not yet", "seed": "7"}]
>>> table(rows)
[{'student': 'ana', 'seed': '7', '00': 1, 'total': 1, 'undecided': 0, 'refused': 0}]
"""

from __future__ import annotations

from course_kin.classroom.grader import csv_files
from course_kin.classroom.grader.batch import read_rows, write_rows


def table(rows) -> list[dict]:
    """One dict per student (in the order of ``rows``): seed, points per notebook, total, and
    the counts of "undecided" and "refused" exercises."""
    notebooks = list(dict.fromkeys(r["notebook"] for r in rows))
    students: dict[str, dict] = {}
    for r in rows:
        entry = students.setdefault(r["student"], {"student": r["student"],
                                                   "seed": r.get("seed", ""),
                                                   **dict.fromkeys(notebooks, 0),
                                                   "total": 0, "undecided": 0, "refused": 0})
        entry[r["notebook"]] += r["status"] == "correct"
        entry["total"] += r["status"] == "correct"
        if r["status"] in ("undecided", "refused"):
            entry[r["status"]] += 1
    return list(students.values())


def write(path, rows) -> None:
    """Write the gradebook of ``rows`` to the CSV ``path``."""
    fields = ["student", "seed", *dict.fromkeys(r["notebook"] for r in rows), "total",
              "undecided", "refused"]
    csv_files.write(path, fields, table(rows))


def merge(parts, out) -> list[dict]:
    """Join the grades files of shards into ``out``; a student in two parts is an error."""
    rows, seen = [], {}
    for part in parts:
        mine = read_rows(part)
        for student in dict.fromkeys(r["student"] for r in mine):
            if student in seen:
                raise ValueError(f"{part}: expected each student in one shard, got "
                                 f"{student!r} also in {seen[student]}")
            seen[student] = str(part)
        rows += mine
    rows.sort(key=lambda r: r["student"])   # stable: each student's rows keep their order
    write_rows(out, rows)
    return rows
