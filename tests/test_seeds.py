"""The student's seed: where it comes from, what an invalid one says, and notebook 09 following it.

A seed comes from ``COURSE_KIN_SEED`` (first) or ``student.toml`` in the working folder. An invalid
one gives each check one line naming where it came from, never "could not check (ValueError)".
"""

import json
import os
from pathlib import Path

import pytest

from course_kin.classroom import key
from course_kin.classroom.kernel.check import check_answer

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """An empty working folder, no seed in the environment."""
    monkeypatch.delenv(key.SEED_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _line(capsys):
    out = capsys.readouterr().out
    assert out.count("\n") == 1, out
    return out.rstrip("\n")


def test_no_seed_is_the_paper(folder):
    assert key.seed() is None
    assert key.parameters("09-dq1-chord")["dq_deg"][0] == 0.35


def test_the_environment_comes_before_the_file(folder, monkeypatch):
    (folder / "student.toml").write_text("seed = 5\n")
    assert key.seed() == 5
    monkeypatch.setenv(key.SEED_ENV, " 12 ")
    assert key.seed() == 12
    assert key.parameters("09-dq1-chord") == key.student_numbers(12)
    monkeypatch.setenv(key.SEED_ENV, "")           # empty: as if unset
    assert key.seed() == 5


@pytest.mark.parametrize("text, shown", [
    ('seed = "twelve"\n', "'twelve'"),
    ("seed = -3\n", "-3"),
    ("seed = true\n", "True"),
    ("seed = 1.5\n", "1.5"),
    ("name = 'ana'\n", "has no seed"),
    ("seed = = 3\n", "could not be read as TOML"),
])
def test_an_invalid_file_seed_is_one_line_naming_the_file(folder, capsys, text, shown):
    (folder / "student.toml").write_text(text)
    with pytest.raises(key.SeedError) as caught:
        key.seed()
    message = str(caught.value)
    assert "\n" not in message and str(folder.resolve() / "student.toml") in message
    assert shown in message
    for exercise in ("00-deg", "06-joints-only", "09-on-axis", "02-inverse"):
        assert check_answer(exercise, None) is False
        line = _line(capsys)
        assert line.startswith("Cannot check: ") and "student.toml" in line, line
        assert "ValueError" not in line and "could not check" not in line


@pytest.mark.parametrize("value", ["abc", "-1", "12.5", "0x10"])
def test_an_invalid_environment_seed_is_one_line_naming_the_variable(folder, monkeypatch, capsys,
                                                                    value):
    monkeypatch.setenv(key.SEED_ENV, value)
    assert check_answer("06-joints-only", 1.0) is False
    line = _line(capsys)
    assert line.startswith("Cannot check: ") and "COURSE_KIN_SEED" in line, line
    assert value in line
    with pytest.raises(key.SeedError, match="COURSE_KIN_SEED"):
        key.parameters("04-wrist")


def test_a_valid_seed_gives_other_numbers_for_every_per_student_exercise(folder, capsys):
    per_student = [k for k, ex in key.EXERCISES.items() if ex.per_student]
    assert {"04-wrist", "06-joints-only", "09-dq1-chord", "09-most-sensitive",
            "09-on-axis"} <= set(per_student)
    (folder / "student.toml").write_text("seed = 3\n")
    mine, paper = key.parameters("09-dq1-chord"), key.parameters("09-dq1-chord", seed=None)
    assert mine != paper
    chord = key.expected("09-dq1-chord")
    assert check_answer("09-dq1-chord", chord) is True
    assert check_answer("09-dq1-chord", key.expected("09-dq1-chord", seed=None)) is False
    capsys.readouterr()


def _per_student_notebooks():
    names = sorted({ex.notebook for ex in key.EXERCISES.values() if ex.per_student})
    return [next(ROOT.glob(f"notebooks/{n}_*.ipynb")) for n in names]


@pytest.mark.parametrize("path", _per_student_notebooks(), ids=lambda p: p.name[:2])
def test_notebooks_with_per_student_exercises_read_the_students_numbers(path):
    """Each such notebook calls parameters(...) before a per-student exercise's check, and that
    exercise's solution does not use the paper's constants."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    seen_parameters, solution = False, ""
    for cell in cells:
        source = "".join(cell["source"])
        if cell["cell_type"] == "code" and "parameters(" in source:
            seen_parameters = True
        if "solution" in cell["metadata"].get("tags", []):
            solution = source
        ex = cell["metadata"].get("course_kin", {}).get("exercise")
        if ex and key.EXERCISES[ex].per_student:
            assert seen_parameters, (path.name, ex)
            assert "PAPER_" not in solution, (path.name, ex, solution)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 8])   # 8: every joint error negative
def test_notebook_09_with_a_seed_shows_and_accepts_the_students_numbers(tmp_path, seed):
    """Run notebook 09 in a folder with student.toml: its numbers cell prints the student's
    numbers and every check says Correct to the reference solutions."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    path = next(ROOT.glob("notebooks/09_*.ipynb"))
    (tmp_path / "student.toml").write_text(f"seed = {seed}\n")
    nb = nbformat.read(path, as_version=4)
    env = {k: v for k, v in os.environ.items() if k != key.SEED_ENV}
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    old = dict(os.environ)
    os.environ.clear()
    os.environ.update(env)
    try:
        client.execute()
    finally:
        os.environ.clear()
        os.environ.update(old)
    numbers = key.student_numbers(seed)
    printed = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                      and "your joint errors" in c.source for o in c.outputs)
    assert all(f"{x:+.3f}" in printed for x in numbers["dq_deg"]), printed
    verdicts = ["".join(o.get("text", "") for o in c.outputs) for c in nb.cells
                if c.get("metadata", {}).get("course_kin", {}).get("exercise")]
    assert len(verdicts) == 3 and all(v.startswith("Correct:") for v in verdicts), verdicts
