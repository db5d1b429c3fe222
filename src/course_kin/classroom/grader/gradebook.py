"""The gradebook (one row per student, points per notebook and the total) and shard merging.

Points: one per exercise graded "correct". The CSV has the columns ``student``, ``seed``, one per
notebook (its stem) and ``total``, ready for a learning platform's import.

>>> rows = [{"student": "ana", "notebook": "00", "exercise": "a", "status": "correct",
...          "seed": "7"}, {"student": "ana", "notebook": "00", "exercise": "b",
...          "status": "not yet", "seed": "7"}]
>>> table(rows)
[{'student': 'ana', 'seed': '7', '00': 1, 'total': 1}]
"""

from __future__ import annotations

import csv
from pathlib import Path

from course_kin.classroom.grader.batch import _write, read_rows


def table(rows) -> list[dict]:
    """One dict per student (in the order of ``rows``): seed, points per notebook, total."""
    notebooks = list(dict.fromkeys(r["notebook"] for r in rows))
    students: dict[str, dict] = {}
    for r in rows:
        entry = students.setdefault(r["student"], {"student": r["student"],
                                                   "seed": r.get("seed", ""),
                                                   **dict.fromkeys(notebooks, 0)})
        entry[r["notebook"]] += r["status"] == "correct"
    for entry in students.values():
        entry["total"] = sum(entry[n] for n in notebooks)
    return list(students.values())


def write(path, rows) -> None:
    """Write the gradebook of ``rows`` to the CSV ``path``."""
    entries = table(rows)
    fields = ["student", "seed", *dict.fromkeys(r["notebook"] for r in rows), "total"]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(entries)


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
    _write(Path(out), rows)
    return rows
