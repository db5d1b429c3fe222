"""Feedback for each student: one Markdown file with every exercise, its status, its points and,
for an exercise not yet right, the key's hint.

A student's file is made from that student's rows only and from the key's words and hints,
never from an expected value, so it names no other student and no answer. Text that came from
a submission (the student's name) is escaped for Markdown and HTML.

>>> rows = [{"student": "ana", "notebook": "00_start_here", "exercise": "00-frame-of-T03",
...          "status": "not yet", "seed": ""}]
>>> print(text("ana", rows).splitlines()[0])
# Feedback for ana
"""

from __future__ import annotations

import hashlib
import html
import re
from pathlib import Path

#: What each status means, in the student's words.
MEANING = {
    "correct": "right",
    "not yet": "not right yet: see the hint",
    "undecided": "the grader could not decide within its time limit (simplify your answer)",
    "refused": "too large to grade (an expression, a list or a notebook far beyond the "
               "exercise's size)",
    "error": "a cell before the check raised an error, or the notebook could not be read",
    "not attempted": "no answer was given",
    "timed out": "the notebook ran out of time before this check",
}


def _escaped(value: str) -> str:
    """Plain text for Markdown (and the HTML it may hold): no markup, one line."""
    value = html.escape(" ".join(str(value).split()), quote=True)
    return re.sub(r"([\\`*_{}\[\]()#+\-.!|~])", r"\\\1", value)


def text(student: str, rows) -> str:
    """The Markdown of ``student``'s feedback, from their ``rows`` (``rows`` of others are
    ignored)."""
    from course_kin.classroom import key as answer_key

    mine = [r for r in rows if r["student"] == student]
    points = sum(r["status"] == "correct" for r in mine)
    lines = [f"# Feedback for {_escaped(student)}", "",
             f"Points: {points} of {len(mine)} (one per exercise graded correct).", "",
             "| notebook | exercise | status | points | hint |",
             "|---|---|---|---|---|"]
    for r in mine:
        ex = answer_key.EXERCISES.get(r["exercise"])
        what = ex.what if ex else r["exercise"]
        hint = ex.hint if ex and r["status"] != "correct" else ""
        lines.append(f"| {_escaped(r['notebook'])} | {_escaped(what)} | "
                     f"{_escaped(r['status'])} | {int(r['status'] == 'correct')} | "
                     f"{_escaped(hint)} |")
    lines += ["", "What the statuses mean:", ""]
    lines += [f"- {status}: {meaning}" for status, meaning in MEANING.items()]
    return "\n".join(lines) + "\n"


def file_name(student: str) -> str:
    """The feedback file's name for ``student``: the name itself, or when it holds characters
    other than letters, digits, ``.``, ``_``, ``-``, those replaced and a digest of the name
    added (two names never share a file).

    >>> file_name("ana"), file_name("ana b")
    ('ana.md', 'ana_b-53b1fba9.md')
    """
    name = re.sub(r"[^A-Za-z0-9._-]", "_", student)
    if name != student or name.startswith("."):
        digest = hashlib.sha256(student.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        name = f"{name.lstrip('.')[:80]}-{digest}"
    return f"{name}.md"


def write(folder, student: str, rows) -> Path:
    """Write ``student``'s feedback into ``folder``; returns its path."""
    path = Path(folder) / file_name(student)
    path.write_text(text(student, rows), encoding="utf-8")
    return path
