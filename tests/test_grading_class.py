"""A class graded by the command line with --jobs 2: hostile answers (an enormous power, an
answer too slow to compare, one too large to read) and hostile folder names (spreadsheet
formulas, a newline, full-width signs) beside honest neighbours; every CSV cell safe, one
feedback file per student naming no one else and no answer. The names never reach a sandbox
(a submission is run from a copy named ``work``): one of them hands in an honest notebook, run
for real and all correct, the others hand in nothing (their rows, gradebook lines and feedback
files are made all the same, without a kernel each).

The whole run is one subprocess bounded by a timeout (the judge's and the sandbox's own limits
end every part of it), never by an elapsed-time assert."""

import csv
import os
import subprocess
import sys
import unicodedata

import pytest

from course_kin.classroom.grader import csv_files, sandbox
from grading_helpers import nb00, set_source, solutions, write

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(sandbox.available() != "", reason=sandbox.available() or "-")]

NAMES = ['=HYPERLINK("evil.example","ana")', "+SUM(1,1)", "@cmd", "-2+3",
         "line\nbreak", "\uff1d1+1", "tab\there"]


def _with_answer_1(text: str):
    nb = nb00()
    set_source(solutions(nb)[0], text)
    return nb


def _with_answer_3(text: str):
    nb = nb00()
    set_source(solutions(nb)[2], text)
    return nb


def _class(root):
    write(root / "a_honest", nb00())
    write(root / "z_honest", nb00())
    write(root / "h_power", _with_answer_1("import sympy as sp\n"
                                           "answer_1 = sp.Pow(3, 10**8, evaluate=False)\n"))
    write(root / "h_slow", _with_answer_1(     # right, but no simplify decides it in time
        "import sympy as sp\nq = sp.Symbol('q', real=True)\nc = sp.cos(q)\n"
        "answer_1 = -sp.pi / 12 + sp.Add(*[(sp.sin(k * q)**2 + sp.cos(k * q)**2 - 1) * c**k\n"
        "                                  for k in range(1, 60)])\n"))
    write(root / "h_range", _with_answer_3("answer_3 = range(10**18)\n"))
    write(root / NAMES[0], nb00())
    for name in NAMES[1:]:
        (root / name).mkdir()
    return sorted(root.iterdir())


def _formula_free(path) -> list[str]:
    """The cells of a CSV that a spreadsheet would run, or that hold a control character."""
    bad = []
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.reader(f):
            for cell in row:
                first = unicodedata.normalize("NFKC", cell[:1])
                if first in ("=", "+", "-", "@", "\t", "\r") or any(
                        unicodedata.category(c).startswith("C") for c in cell):
                    bad.append(cell)
    return bad


def test_a_class_with_hostile_answers_and_names(tmp_path):
    folders = _class(tmp_path / "class")
    out, book, feedback = tmp_path / "grades.csv", tmp_path / "book.csv", tmp_path / "feedback"
    # --judge-cpu 0.5: each answer gets 0.5-1.5 s of the judge's CPU (its limit is set in whole
    # seconds); the honest ones take milliseconds, the slow one burns no more than that
    cmd = [sys.executable, "-m", "course_kin", "grade", *map(str, folders), "--out", str(out),
           "--gradebook", str(book), "--feedback", str(feedback), "--jobs", "2",
           "--timeout", "120", "--notebook-limit", "300", "--judge-cpu", "0.5",
           "--judge-memory", "1536", "--course", str(tmp_path / "course")]
    (tmp_path / "course").mkdir()
    nb_path = sandbox.package_dir().parents[1] / "notebooks" / "00_start_here.ipynb"
    (tmp_path / "course" / nb_path.name).write_bytes(nb_path.read_bytes())
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1500,
                          env={**os.environ, "PYTHONPATH": str(sandbox.package_dir().parent)})
    assert done.returncode == 0, done.stderr[-2000:]

    with open(out, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    by = {}
    for r in rows:
        by.setdefault(csv_files.read_cell(r["student"]), {})[r["exercise"]] = r["status"]
    assert by["a_honest"] == by["z_honest"] == {"00-deg": "correct", "00-frame-of-T03": "correct",
                                                "00-delta-sign": "correct"}
    assert by["h_power"]["00-deg"] == "refused"
    assert by["h_slow"]["00-deg"] == "undecided"
    assert by["h_range"]["00-delta-sign"] == "refused"
    for name in ("h_power", "h_slow"):
        assert by[name]["00-delta-sign"] == "correct"
    assert len(by) == 5 + len(NAMES)
    named = {name: statuses for name, statuses in by.items()
             if not name.startswith(("h_", "a_", "z_"))}
    assert set(named.pop(NAMES[0]).values()) == {"correct"}
    assert all(set(s.values()) == {"not attempted"} for s in named.values()), named
    assert _formula_free(out) == [] and _formula_free(book) == []
    assert "'=HYPERLINK(\"\"evil.example\"\",\"\"ana\"\")" in out.read_text(encoding="utf-8")
    assert "line\\u000abreak" in out.read_text(encoding="utf-8")

    with open(book, newline="", encoding="utf-8") as f:
        gradebook = {csv_files.read_cell(r["student"]): r for r in csv.DictReader(f)}
    assert gradebook["h_slow"]["undecided"] == "1" and gradebook["h_power"]["refused"] == "1"
    assert gradebook["a_honest"]["total"] == "3"

    files = sorted(feedback.iterdir())
    assert len(files) == len(by)
    for path in files:
        text = path.read_text(encoding="utf-8")
        assert "pi/12" not in text and "-3.0" not in text and "0.0" not in text
        for other in ("a_honest", "z_honest", "h_power", "h_slow", "h_range"):
            if not path.name.startswith(other):
                assert other not in text and other.replace("_", "\\_") not in text, \
                    (path.name, other)
    power = (feedback / "h_power.md").read_text(encoding="utf-8")
    assert "| refused |" in power and "Points: 2 of 3" in power
