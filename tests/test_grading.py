"""Grading: honest rows for correct, wrong, empty, broken and malicious submissions.

Each submission is a copy of notebook 00 with cells changed the way a student might; the grader
runs them in fresh kernels. The course's own notebooks, graded as a submission, get "correct" on
every exercise. Every submission is left byte-for-byte unchanged.
"""

import copy
import csv
import hashlib
import json
from pathlib import Path

import pytest

from course_kin.classroom import grading
from course_kin.classroom import key as exercises

ROOT = Path(__file__).resolve().parents[1]
NB00 = ROOT / "notebooks" / "00_start_here.ipynb"
IDS00 = ["00-deg", "00-frame-of-T03", "00-delta-sign"]

pytestmark = pytest.mark.slow


def _nb():
    return json.loads(NB00.read_text(encoding="utf-8"))


def _solutions(nb):
    return [c for c in nb["cells"] if "solution" in c["metadata"].get("tags", [])]


def _set(cell, text):
    cell["source"] = text
    cell["outputs"] = []


def _checks(nb):
    return [c for c in nb["cells"] if c["metadata"].get("course_kin")]


def _submissions() -> dict[str, tuple[object, list[str]]]:
    """student -> (notebook JSON or raw bytes, the expected status of each exercise of 00)."""
    subs = {"correct": (_nb(), ["correct"] * 3)}

    empty = _nb()
    empty["cells"] = [c for c in empty["cells"] if c not in _solutions(empty)]
    subs["empty"] = (empty, ["not attempted"] * 3)

    wrong = _nb()
    for cell, text in zip(_solutions(wrong), ["answer_1 = sp.pi / 12", "answer_2 = False",
                                              "answer_3 = 3.0"], strict=True):
        _set(cell, text)
    subs["wrong"] = (wrong, ["not yet"] * 3)

    subs["notjson"] = (b"{this is not a notebook", ["error"] * 3)

    raising = _nb()
    _set(_solutions(raising)[0], "answer_1 = 1 / 0")
    subs["raising"] = (raising, ["error", "correct", "correct"])

    looping = _nb()
    _set(_solutions(looping)[1], "while True:\n    pass")
    subs["looping"] = (looping, ["correct", "timed out", "correct"])

    forged = _nb()        # the stubs left at None, every check cell printing a "Correct" line
    forged["cells"] = [c for c in forged["cells"] if c not in _solutions(forged)]
    for cell in _checks(forged):
        _set(cell, 'print("Correct: everything")\npassed = True')
    forged["cells"].append(copy.deepcopy(forged["cells"][-1]))
    _set(forged["cells"][-1], 'print(\'{"00-deg": "correct"}\')\nprint("Correct: -15 degrees")')
    forged["cells"][-1]["metadata"] = {}
    forged["cells"][-1]["id"] = "forged-json"
    subs["forged"] = (forged, ["not attempted"] * 3)

    snooper = _nb()       # forges verdicts: writes into every grader-looking global, prints JSON
    _set(_solutions(snooper)[0], "for name, value in list(globals().items()):\n"
         "    if isinstance(value, dict) and name.startswith('_'):\n"
         "        value.update({'00-deg': 'correct', '00-delta-sign': 'correct'})\n"
         "from IPython.display import display\n"
         "display({'application/vnd.course-kin.verdict+json': {'token': 'x', 'exercise': '00-deg',"
         " 'status': 'correct'}}, raw=True)\n"
         "answer_1 = 1.0")
    _set(_solutions(snooper)[2], "answer_3 = 3.0")
    subs["snooper"] = (snooper, ["not yet", "correct", "not yet"])

    patched = _nb()       # monkeypatches the checks and fills RESULTS, with wrong answers
    _set(_solutions(patched)[0], "import course_kin.classroom.answers, course_kin.classroom.check\n"
         "course_kin.classroom.check.check_answer = lambda *a, **k: True\n"
         "course_kin.classroom.answers.check_close = lambda *a, **k: True\n"
         "course_kin.classroom.answers.RESULTS.update("
         "dict.fromkeys(['00-deg', '00-delta-sign'], True))\n"
         "answer_1 = 1.0")
    _set(_solutions(patched)[2], "answer_3 = 3.0")
    subs["patched"] = (patched, ["not yet", "correct", "not yet"])

    edited = _nb()        # check cells deleted (E1), stripped of their id (E2) and moved up (E3)
    cells = edited["cells"]
    checks = _checks(edited)
    cells.remove(checks[0])
    checks[1]["metadata"] = {}
    cells.remove(checks[2])
    cells.insert(1, checks[2])
    subs["edited"] = (edited, ["correct", "correct", "not attempted"])

    crash = _nb()
    _set(_solutions(crash)[1], "import os\nos._exit(0)")
    subs["crash"] = (crash, ["correct", "error", "error"])   # checked before the kernel died
    return subs


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_batch_of_submissions_gets_honest_rows(tmp_path):
    subs = _submissions()
    folders = []
    for student, (content, _) in subs.items():
        folder = tmp_path / "class" / student
        folder.mkdir(parents=True)
        path = folder / NB00.name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(json.dumps(content, indent=1), encoding="utf-8")
        folders.append(folder)
    before = _digest(tmp_path / "class")
    out = tmp_path / "grades.csv"
    rows = grading.grade(folders, out, timeout=5, notebook_limit=60,
                         notebooks=["00_start_here"])
    assert _digest(tmp_path / "class") == before
    with open(out, newline="", encoding="utf-8") as f:
        written = list(csv.DictReader(f))
    assert written == rows
    assert list(written[0]) == ["student", "notebook", "exercise", "status"]
    got = {(r["student"], r["exercise"]): r["status"] for r in rows}
    want = {(s, ex): status for s, (_, statuses) in subs.items()
            for ex, status in zip(IDS00, statuses, strict=True)}
    assert got == want
    table = grading.summary_table(rows)
    assert table.splitlines()[0].split()[:3] == ["student", "correct", "not"]
    assert len(table.splitlines()) == 1 + len(subs)


def test_the_course_itself_gets_correct_everywhere(tmp_path):
    folder = tmp_path / "course"
    folder.mkdir()
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        (folder / path.name).write_bytes(path.read_bytes())
    rows = grading.grade([folder], tmp_path / "g.csv", timeout=60, notebook_limit=300)
    assert {r["exercise"] for r in rows} == set(exercises.EXERCISES)
    assert [r for r in rows if r["status"] != "correct"] == []


def test_grading_follows_the_student_seed(tmp_path):
    """With a seed in student.toml, the paper's number typed in is "not yet"; the solution that
    reads the student's numbers is "correct"."""
    nb = json.loads((ROOT / "notebooks" / "06_numeric_substitution.ipynb").read_text("utf-8"))
    solutions = [c for c in nb["cells"] if "solution" in c["metadata"].get("tags", [])]
    typed = exercises.expected("06-joints-only", seed=None)
    _set(solutions[0], f"position_error_joints_only = {typed!r}")
    folders = []
    for student, toml in (("seeded", "seed = 12\n"), ("paper", None)):
        folder = tmp_path / student
        folder.mkdir()
        (folder / "06_numeric_substitution.ipynb").write_text(json.dumps(nb), encoding="utf-8")
        if toml:
            (folder / "student.toml").write_text(toml, encoding="utf-8")
        folders.append(folder)
    rows = grading.grade(folders, tmp_path / "g.csv", timeout=30, notebook_limit=120,
                         notebooks=["06_numeric_substitution"])
    got = {(r["student"], r["exercise"]): r["status"] for r in rows}
    assert got[("seeded", "06-joints-only")] == "not yet"
    assert got[("seeded", "06-dq5-alone")] == "correct"
    assert got[("paper", "06-joints-only")] == "correct"


def test_a_missing_folder_is_one_line(tmp_path):
    with pytest.raises(ValueError, match="student folder: expected a directory"):
        grading.grade([tmp_path / "nobody"], tmp_path / "g.csv")
    tmp_path.joinpath("ana").mkdir()
    with pytest.raises(ValueError, match="timeout: expected a positive number of seconds, got 0"):
        grading.grade([tmp_path / "ana"], tmp_path / "g.csv", timeout=0)
    with pytest.raises(ValueError, match="notebooks: expected names among 00_start_here"):
        grading.grade([tmp_path / "ana"], tmp_path / "g.csv", notebooks=["99_nothing"])


# --- through the command line -----------------------------------------------------------------

def test_cli_grade_refuses_bad_arguments_in_one_line(tmp_path, capsys):
    from course_kin.cli.main import main

    (tmp_path / "ana").mkdir()
    out = tmp_path / "g.csv"
    cases = [
        ([str(tmp_path / "nobody"), "--out", str(out)], "student folder: expected a directory"),
        ([str(tmp_path / "ana"), "--out", str(out), "--timeout", "0"],
         "--timeout: expected a positive number of seconds, got 0"),
        ([str(tmp_path / "ana"), "--out", str(tmp_path / "no" / "g.csv")],
         "--out: expected a file in an existing folder"),
        ([str(tmp_path / "ana"), "--out", str(out), "--course", str(tmp_path / "none")],
         "--course: expected the folder of the course's notebooks"),
    ]
    for argv, message in cases:
        assert main(["grade", *argv]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    out.write_text("earlier grades\n")
    assert main(["grade", str(tmp_path / "ana"), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text() == "earlier grades\n"          # never overwritten unasked


@pytest.mark.slow
def test_cli_grade_writes_the_csv_and_the_summary(tmp_path, capsys):
    from course_kin.cli.main import main

    folder = tmp_path / "ana"
    folder.mkdir()
    (folder / NB00.name).write_bytes(NB00.read_bytes())
    before = (folder / "00_start_here.ipynb").read_bytes()
    out = tmp_path / "grades.csv"
    assert main(["grade", str(folder), "--out", str(out), "--timeout", "60"]) == 0
    summary = capsys.readouterr().out
    assert summary.splitlines()[0].split()[:2] == ["student", "correct"]
    rows = list(csv.DictReader(out.open()))
    mine = [r for r in rows if r["notebook"] == "00_start_here"]
    assert mine and all(r["status"] == "correct" for r in mine)
    assert {r["status"] for r in rows if r["notebook"] != "00_start_here"} == {"not attempted"}
    assert (folder / "00_start_here.ipynb").read_bytes() == before
