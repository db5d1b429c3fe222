"""A class graded as a batch: rosters, rows written as each finishes, resume, jobs, shards,
the gradebook, and the command line (one line and exit status 2 for bad input)."""

import csv
import os
import stat
import textwrap

import pytest

from course_kin.classroom.grader import batch, gradebook, grading, roster
from course_kin.cli.main import main
from grading_helpers import NB00, nb00, set_source, solutions, write

SETTINGS = grading.Settings(timeout=60, notebook_limit=240)


def _read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


# --- rosters ------------------------------------------------------------------------------------

def test_roster_seeds_come_from_the_secret_and_the_name():
    a, b = b"a secret of some length", b"another secret, as long"
    assert roster.seed_of(a, "ana") == roster.seed_of(a, "ana")
    assert roster.seed_of(a, "ana") != roster.seed_of(a, "bob")
    assert roster.seed_of(a, "ana") != roster.seed_of(b, "ana")
    assert all(0 <= roster.seed_of(a, n) < 2**32 for n in ("x", "y", "z"))


def test_cli_roster_writes_the_roster_and_student_files(tmp_path, capsys):
    names = tmp_path / "names.txt"
    names.write_text("ana\n# a comment\n\nbob\n", encoding="utf-8")
    secret, out, students = tmp_path / "secret", tmp_path / "roster.csv", tmp_path / "class"
    students.mkdir()
    argv = ["roster", str(names), "--secret-file", str(secret), "-o", str(out),
            "--students-dir", str(students)]
    assert main(argv) == 0
    assert stat.S_IMODE(os.stat(secret).st_mode) == 0o600
    rows = _read(out)
    assert [r["student"] for r in rows] == ["ana", "bob"]
    seeds = {r["student"]: int(r["seed"]) for r in rows}
    assert seeds == roster.make(["ana", "bob"], secret.read_bytes().strip())
    for name, seed in seeds.items():
        assert (students / name / "student.toml").read_text() == f"seed = {seed}\n"
    first = out.read_bytes()
    capsys.readouterr()
    assert main(argv) == 2                                   # never overwritten unasked
    err = capsys.readouterr().err
    assert "--force" in err and err.count("\n") == 1
    assert out.read_bytes() == first
    out.unlink()
    assert main(argv) == 2                                   # the student files exist
    assert "student.toml" in capsys.readouterr().err and not out.exists()
    assert main([*argv, "--force"]) == 0
    assert out.read_bytes() == first                         # same secret, same seeds
    names.write_text("ana\nan a\n", encoding="utf-8")
    assert main([*argv, "--force"]) == 2
    err = capsys.readouterr().err
    assert "line 2" in err and err.count("\n") == 1


# --- the batch ----------------------------------------------------------------------------------

def _class(tmp_path, n=3):
    folders = []
    for i in range(n):
        nb = nb00()
        if i % 2:
            set_source(solutions(nb)[2], "answer_3 = 3.0")      # one wrong answer
        folders.append(write(tmp_path / "class" / f"s{i}", nb))
    return folders


@pytest.mark.slow
def test_jobs_resume_and_shards_give_the_same_grades(tmp_path):
    """Two notebooks run for real (s0 right, s1 with a wrong answer); s2 hands in none (its
    rows need no kernel: under jobs 2 it starts when one of the others ends and ends before the
    other, so the rows come in out of the folders' order every time).
    The shards, each graded with jobs 1 and merged, and a resumed file equal the jobs-2 run
    byte for byte: four kernels, where a jobs-1 run as well cost eleven (the resumed file holds
    s0 and s1 as after a crash at s2, whose grading needs none)."""
    folders = _class(tmp_path)
    (folders[2] / NB00.name).unlink()
    two = tmp_path / "two.csv"
    rows = batch.grade(folders, two, SETTINGS, notebooks=["00_start_here"], jobs=2)
    assert [r["status"] for r in rows if r["student"] == "s1"] == ["correct", "correct",
                                                                    "not yet"]
    assert [r["status"] for r in rows if r["student"] == "s2"] == ["not attempted"] * 3
    parts = []
    for i in range(2):
        parts.append(tmp_path / f"part{i}.csv")
        batch.grade(folders, parts[-1], SETTINGS, notebooks=["00_start_here"], shard=(i, 2))
    assert {r["student"] for r in _read(parts[0])} == {"s0", "s2"}
    merged = tmp_path / "merged.csv"
    gradebook.merge(parts, merged)
    assert merged.read_bytes() == two.read_bytes()
    # resume: a file holding s0 and s1 (as after a crash) gets s2; s0 and s1 are not regraded
    # (their notebooks, broken now, would give "error" rows)
    partial = tmp_path / "partial.csv"
    partial.write_text("".join(two.read_text().splitlines(keepends=True)[:7]))
    for folder in folders[:2]:
        (folder / NB00.name).write_text("{broken", encoding="utf-8")
    batch.grade(folders, partial, SETTINGS, notebooks=["00_start_here"], resume=True)
    assert partial.read_bytes() == two.read_bytes()


def test_rows_are_on_disk_as_each_submission_finishes(tmp_path, monkeypatch):
    """A crash (here: the grader interrupted at the second student) loses nothing graded."""
    folders = _class(tmp_path)
    out = tmp_path / "g.csv"
    seen = []

    def grade_submission(student, folder, checks, seed, settings):
        if seen:
            assert [r["student"] for r in _read(out)] == ["s0"] * 3   # already on disk
            raise KeyboardInterrupt
        seen.append(student)
        return [{"student": student, "notebook": "00_start_here", "exercise": ex,
                 "status": "correct", "seed": ""} for ex, _ in checks["00_start_here"]]
    monkeypatch.setattr(grading, "grade_submission", grade_submission)
    with pytest.raises(KeyboardInterrupt):
        batch.grade(folders, out, SETTINGS, notebooks=["00_start_here"])
    assert [r["student"] for r in _read(out)] == ["s0"] * 3


def test_a_submission_that_breaks_the_grader_gets_error_rows(tmp_path, monkeypatch):
    folders = _class(tmp_path, 2)

    def grade_submission(student, folder, checks, seed, settings):
        if student == "s0":
            raise OSError("no space left")
        return [{"student": student, "notebook": "00_start_here", "exercise": ex,
                 "status": "correct", "seed": ""} for ex, _ in checks["00_start_here"]]
    monkeypatch.setattr(grading, "grade_submission", grade_submission)
    rows = batch.grade(folders, tmp_path / "g.csv", SETTINGS, notebooks=["00_start_here"])
    assert [r["status"] for r in rows] == ["error"] * 3 + ["correct"] * 3


def test_the_gradebook_has_points_per_notebook_and_the_total(tmp_path):
    rows = [{"student": s, "notebook": nb, "exercise": f"{nb}-{i}", "status": st, "seed": "5"}
            for s, marks in (("ana", "cc.cn"), ("bob", "nn.cc"))
            for nb, part in zip(("00", "01"), marks.split("."), strict=True)
            for i, st in enumerate("correct" if m == "c" else "not yet" for m in part)]
    path = tmp_path / "book.csv"
    gradebook.write(path, rows)
    assert _read(path) == [{"student": "ana", "seed": "5", "00": "2", "01": "1", "total": "3",
                            "undecided": "0", "refused": "0"},
                           {"student": "bob", "seed": "5", "00": "0", "01": "2", "total": "2",
                            "undecided": "0", "refused": "0"}]


def test_merging_refuses_a_student_in_two_shards(tmp_path):
    row = {"student": "ana", "notebook": "00", "exercise": "e", "status": "correct", "seed": ""}
    for name in ("a.csv", "b.csv"):
        batch.write_rows(tmp_path / name, [row])
    with pytest.raises(ValueError, match="expected each student in one shard"):
        gradebook.merge([tmp_path / "a.csv", tmp_path / "b.csv"], tmp_path / "m.csv")


# --- the command line ---------------------------------------------------------------------------

def test_cli_grade_refuses_bad_arguments_in_one_line(tmp_path, capsys):
    (tmp_path / "ana").mkdir()
    out = tmp_path / "g.csv"
    bad_roster = tmp_path / "roster.csv"
    bad_roster.write_text("who,what\n")
    cases = [
        ([str(tmp_path / "nobody"), "--out", str(out)], "student folder: expected a directory"),
        ([str(tmp_path / "ana"), "--out", str(out), "--timeout", "0"],
         "--timeout: expected a positive number of seconds, got 0"),
        ([str(tmp_path / "ana"), "--out", str(tmp_path / "no" / "g.csv")],
         "--out: expected a file in an existing folder"),
        ([str(tmp_path / "ana"), "--out", str(out), "--course", str(tmp_path / "none")],
         "--course: expected the folder of the course's notebooks"),
        ([str(tmp_path / "ana"), "--out", str(out), "--shard", "2/2"], "--shard: expected I/N"),
        ([str(tmp_path / "ana"), "--out", str(out), "--jobs", "0"], "--jobs: expected"),
        ([str(tmp_path / "ana"), "--out", str(out), "--roster", str(bad_roster)],
         "expected the header student,seed"),
        ([str(tmp_path / "ana"), "--out", str(out), "--roster", str(tmp_path / "none.csv")],
         "--roster: cannot read"),
        ([str(tmp_path / "ana"), "--out", str(out), "--judge-cpu", "-1"],
         "--judge-cpu: expected a positive number of seconds"),
        ([str(tmp_path / "ana"), "--out", str(out), "--feedback", str(bad_roster)],
         "--feedback: expected a folder"),
        ([str(tmp_path / "ana"), "--out", str(out), "--feedback", str(tmp_path)],
         "--feedback: expected a new or empty folder"),
    ]
    for argv, message in cases:
        assert main(["grade", *argv]) == 2, argv
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    out.write_text("earlier grades\n")
    assert main(["grade", str(tmp_path / "ana"), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text() == "earlier grades\n"          # never overwritten unasked


@pytest.mark.parametrize("text", ["{broken", "[1, 2]", '{"nbformat": 3}', "\udcff",
                                  '{"nbformat": 4, "cells": 3}',
                                  '{"nbformat": 4, "cells": [{"cell_type": "code", '
                                  '"metadata": {"course_kin": {"exercise": "00-deg"}}, '
                                  '"source": 5}]}'])
def test_cli_grade_names_the_course_notebook_it_cannot_read(tmp_path, capsys, text):
    """An instructor's broken --course notebook: one line naming it, exit 2, nothing written."""
    course = tmp_path / "course"
    course.mkdir()
    (course / NB00.name).write_bytes(text.encode("utf-8", "surrogateescape"))
    write(tmp_path / "ana", nb00())
    out = tmp_path / "g.csv"
    assert main(["grade", str(tmp_path / "ana"), "--out", str(out), "--course", str(course)]) == 2
    err = capsys.readouterr().err
    assert f"expected notebooks of nbformat 4, got {NB00.name}: " in err, err
    assert err.count("\n") == 1 and not out.exists()


def test_cli_grade_without_a_sandbox_refuses_unless_told(tmp_path, capsys, monkeypatch):
    from course_kin.classroom.grader import sandbox

    monkeypatch.setattr(sandbox, "available", lambda: "bwrap is not installed")
    write(tmp_path / "ana", nb00())
    out = tmp_path / "g.csv"
    assert main(["grade", str(tmp_path / "ana"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bwrap is not installed" in err and "--no-sandbox" in err and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.slow
def test_cli_grade_writes_grades_and_gradebook_with_the_roster(tmp_path, capsys):
    folder = write(tmp_path / "ana", nb00())
    before = (folder / NB00.name).read_bytes()
    ros = tmp_path / "roster.csv"
    roster.write({"ana": 4242}, ros)
    out, book = tmp_path / "grades.csv", tmp_path / "book.csv"
    assert main(["grade", str(folder), "--out", str(out), "--roster", str(ros),
                 "--gradebook", str(book), "--timeout", "60"]) == 0
    summary = capsys.readouterr().out
    assert summary.splitlines()[0].split()[:2] == ["student", "correct"]
    rows = _read(out)
    mine = [r for r in rows if r["notebook"] == "00_start_here"]
    assert mine and all(r["status"] == "correct" for r in mine)
    assert {r["seed"] for r in rows} == {"4242"}
    assert {r["status"] for r in rows if r["notebook"] != "00_start_here"} == {"not attempted"}
    assert (folder / NB00.name).read_bytes() == before
    (entry,) = _read(book)
    assert entry["student"] == "ana" and entry["00_start_here"] == "3" and entry["total"] == "3"
    # --no-sandbox works too, with a warning line
    out2 = tmp_path / "grades2.csv"
    assert main(["grade", str(folder), "--out", str(out2), "--roster", str(ros),
                 "--no-sandbox", "--timeout", "60"]) == 0
    assert "warning: --no-sandbox" in capsys.readouterr().err
    assert [r["status"] for r in _read(out2)] == [r["status"] for r in rows]
    merged = tmp_path / "merged.csv"
    assert main(["grade-merge", str(out), "--out", str(merged)]) == 0
    assert merged.read_bytes() == out.read_bytes()
    assert main(["grade-merge", str(out), "--out", str(merged)]) == 2


# --- the guide --------------------------------------------------------------------------------

GUIDE = NB00.parents[1] / "docs" / "INSTRUCTORS.md"


def test_the_guides_nbgrader_snippet_runs_after_each_check_cell():
    """The two lines the guide gives for nbgrader, appended to a course check cell of any
    notebook: no NameError; the assert passes for a right answer and fails for a wrong one."""
    text = GUIDE.read_text(encoding="utf-8")
    block = text.split("<!-- nbgrader-snippet -->", 1)[1].split("```python", 1)[1]
    snippet = textwrap.dedent(block.split("```", 1)[0])
    cell = 'from course_kin import check_answer\n\ncorrect = check_answer("03-same-origin", answer)'
    for answer, passes in (((4, 5), True), ((1, 2), False)):
        code = cell + "\n" + snippet.replace('"<id>"', '"03-same-origin"')
        namespace = {"answer": answer}
        if passes:
            exec(code, namespace)
        else:
            with pytest.raises(AssertionError):
                exec(code, namespace)


def test_the_guide_names_every_grading_option():
    from course_kin.cli.main import build_parser

    text = GUIDE.read_text(encoding="utf-8")
    sub = build_parser()._subparsers._group_actions[0].choices
    for command in ("grade", "grade-merge", "roster"):
        assert f"course-kin {command}" in text or f"`{command}" in text
        for action in sub[command]._actions:
            for option in action.option_strings:
                if option.startswith("--") and option != "--help":
                    assert option in text, (command, option)
