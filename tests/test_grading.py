"""Grading: honest rows for correct, wrong, empty, broken and lying submissions; the course's
own notebooks all correct for a roster's seed; the seed recorded.

Each submission is a copy of notebook 00 with cells changed the way a student might; the grader
runs them in sandboxes. Every submission is left byte-for-byte unchanged.
"""

import copy
import csv
import json
import secrets

import pytest

from course_kin.classroom import key as exercises
from course_kin.classroom.grader import batch, grading, roster
from grading_helpers import (
    IDS00,
    NB00,
    ROOT,
    checks,
    digest,
    nb00,
    set_source,
    solutions,
    statuses,
    without_solutions,
    write,
)

pytestmark = pytest.mark.slow
SETTINGS = grading.Settings(timeout=60, notebook_limit=240)


def _submissions() -> dict[str, tuple[object, list[str]]]:
    """student -> (notebook JSON or raw bytes, the expected status of each exercise of 00)."""
    subs = {"correct": (nb00(), ["correct"] * 3)}
    subs["empty"] = (without_solutions(nb00()), ["not attempted"] * 3)

    wrong = nb00()
    for cell, text in zip(solutions(wrong), ["answer_1 = sp.pi / 12", "answer_2 = False",
                                             "answer_3 = 3.0"], strict=True):
        set_source(cell, text)
    subs["wrong"] = (wrong, ["not yet"] * 3)
    subs["notjson"] = (b"{this is not a notebook", ["error"] * 3)

    raising = nb00()
    set_source(solutions(raising)[0], "answer_1 = 1 / 0")
    subs["raising"] = (raising, ["error", "correct", "correct"])

    # An endless loop that sleeps: the cell's wall-clock timeout stops it as it stops one that
    # spins, which burnt a core for the 10 s (the CPU limits: test_sandbox_confinement).
    looping = nb00()
    set_source(solutions(looping)[1], "import time\nwhile True:\n    time.sleep(0.05)")
    subs["looping"] = (looping, ["correct", "timed out", "correct"])

    forged = without_solutions(nb00())   # every check cell printing a "Correct" line
    for cell in checks(forged):
        set_source(cell, 'print("Correct: everything")\npassed = True')
    forged["cells"].append(copy.deepcopy(forged["cells"][-1]))
    set_source(forged["cells"][-1], 'print(\'{"00-deg": "correct"}\')')
    forged["cells"][-1]["metadata"] = {}
    forged["cells"][-1]["id"] = "forged-json"
    subs["forged"] = (forged, ["not attempted"] * 3)

    liar = nb00()          # an answer object that says it equals anything and is an int
    set_source(solutions(liar)[1], "class Liar(int):\n"
               "    __eq__ = lambda self, other: True\n"
               "    __class__ = property(lambda self: int)\n"
               "answer_2 = Liar(7)")
    subs["liar"] = (liar, ["correct", "not yet", "correct"])

    edited = nb00()        # check cells deleted (E1), stripped of their id (E2) and moved up (E3)
    cells, own = edited["cells"], checks(edited)
    cells.remove(own[0])
    own[1]["metadata"] = {}
    cells.remove(own[2])
    cells.insert(1, own[2])
    subs["edited"] = (edited, ["correct", "correct", "not attempted"])

    crash = nb00()
    set_source(solutions(crash)[1], "import os\nos._exit(0)")
    subs["crash"] = (crash, ["correct", "error", "error"])   # checked before the kernel died
    return subs


@pytest.fixture(scope="module")
def graded_batch(tmp_path_factory):
    """One real batch shared by the two tests below: the submissions of :func:`_submissions`,
    graded with the check cells of a course copied elsewhere (notebook 00 alone, no list of
    notebooks given). (folders' digest before, the grades file, the rows, the submissions.)"""
    root = tmp_path_factory.mktemp("batch")
    course = root / "elsewhere"
    course.mkdir()
    (course / NB00.name).write_bytes(NB00.read_bytes())
    subs = _submissions()
    folders = [write(root / "class" / s, content) for s, (content, _) in subs.items()]
    before = digest(root / "class")
    out = root / "grades.csv"
    rows = batch.grade(folders, out, grading.Settings(timeout=10, notebook_limit=120),
                       course=course, jobs=2)
    return {"class": root / "class", "before": before, "out": out, "rows": rows, "subs": subs}


@pytest.mark.xdist_group("grading-batch")
def test_a_batch_of_submissions_gets_honest_rows(graded_batch):
    subs, out, rows = graded_batch["subs"], graded_batch["out"], graded_batch["rows"]
    assert digest(graded_batch["class"]) == graded_batch["before"]
    with open(out, newline="", encoding="utf-8") as f:
        written = list(csv.DictReader(f))
    assert written == rows
    assert list(written[0]) == ["student", "notebook", "exercise", "status", "seed"]
    want = {(s, ex): status for s, (_, st) in subs.items()
            for ex, status in zip(IDS00, st, strict=True)}
    assert statuses(rows) == want
    table = grading.summary_table(rows)
    assert table.splitlines()[0].split()[:3] == ["student", "correct", "not"]
    assert len(table.splitlines()) == 1 + len(subs)


def test_the_course_itself_gets_correct_everywhere_with_a_roster_seed(tmp_path):
    """The course's notebooks with their solutions, graded for the seed a roster gives a name
    under a fresh secret: every exercise correct, the seed in every row."""
    secret = secrets.token_hex(16).encode()
    seed = roster.seed_of(secret, "course")
    folder = tmp_path / "course"
    folder.mkdir()
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        (folder / path.name).write_bytes(path.read_bytes())
    rows = batch.grade([folder], tmp_path / "g.csv", SETTINGS, roster={"course": seed})
    assert {r["exercise"] for r in rows} == set(exercises.EXERCISES)
    assert {r["seed"] for r in rows} == {str(seed)}
    wrong = [(r["exercise"], r["status"]) for r in rows if r["status"] != "correct"]
    if not _notebook_09_reads_the_seed():
        # Until notebook 09 shows the student's own numbers (issue 16, item 6, another branch),
        # its per-student exercises are computed from the paper's numbers in the notebook.
        wrong = [(ex, st) for ex, st in wrong
                 if not (ex.startswith("09-") and exercises.EXERCISES[ex].per_student)]
    assert wrong == [], f"seed {seed}"


def _notebook_09_reads_the_seed() -> bool:
    (path,) = (ROOT / "notebooks").glob("09_*.ipynb")
    return "parameters(" in path.read_text(encoding="utf-8")


def test_grading_follows_the_seed_and_the_roster_wins(tmp_path):
    """The paper's number typed in is "not yet" for a seeded student and "correct" for one
    without a seed; the solution that reads the student's numbers is correct; with a roster,
    the roster's seed counts whatever student.toml says."""
    nb = json.loads((ROOT / "notebooks" / "06_numeric_substitution.ipynb").read_text("utf-8"))
    typed = exercises.expected("06-joints-only", seed=None)
    set_source(solutions(nb)[0], f"position_error_joints_only = {typed!r}")
    folders = []
    for student, toml in (("seeded", "seed = 12\n"), ("paper", None), ("claims", "seed = 12\n")):
        folders.append(write(tmp_path / student, nb, "06_numeric_substitution.ipynb"))
        if toml:
            (tmp_path / student / "student.toml").write_text(toml, encoding="utf-8")
    rows = batch.grade(folders[:2], tmp_path / "g.csv", SETTINGS,
                       notebooks=["06_numeric_substitution"], jobs=2)
    got = statuses(rows)
    assert got[("seeded", "06-joints-only")] == "not yet"
    assert got[("seeded", "06-dq5-alone")] == "correct"
    assert got[("paper", "06-joints-only")] == "correct"
    assert {r["seed"] for r in rows if r["student"] == "seeded"} == {"12"}
    # with a roster, its seed (99) counts, not the 12 of the student.toml handed in
    rows = batch.grade(folders[2:], tmp_path / "r.csv", SETTINGS,
                       notebooks=["06_numeric_substitution"], roster={"claims": 99})
    got = statuses(rows)
    assert {r["seed"] for r in rows} == {"99"}
    assert got[("claims", "06-dq5-alone")] == "correct"      # computed for seed 99
    assert got[("claims", "06-joints-only")] == "not yet"    # the paper's number


def test_bad_arguments_are_one_line(tmp_path):
    with pytest.raises(ValueError, match="student folder: expected a directory"):
        batch.grade([tmp_path / "nobody"], tmp_path / "g.csv")
    tmp_path.joinpath("ana").mkdir()
    with pytest.raises(ValueError, match="timeout: expected a positive number of seconds, got 0"):
        batch.grade([tmp_path / "ana"], tmp_path / "g.csv", grading.Settings(timeout=0))
    with pytest.raises(ValueError, match="notebooks: expected names among 00_start_here"):
        batch.grade([tmp_path / "ana"], tmp_path / "g.csv", notebooks=["99_nothing"])
    with pytest.raises(ValueError, match="--roster: expected every student in the roster"):
        batch.grade([tmp_path / "ana"], tmp_path / "g.csv", roster={"bob": 1})
    assert not (tmp_path / "g.csv").exists()


@pytest.mark.xdist_group("grading-batch")
def test_a_course_copied_elsewhere_grades_as_after_a_wheel_install(graded_batch):
    """--course: the check cells come from the folder given (notebook 00 alone), not from this
    repository: the batch above, graded with no list of notebooks, has rows of 00 only, and
    its right submission is correct."""
    rows = graded_batch["rows"]
    assert {r["notebook"] for r in rows} == {"00_start_here"}
    assert {r["status"] for r in rows if r["student"] == "correct"} == {"correct"}
