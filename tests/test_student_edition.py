"""`make student` builds the student edition: no reference solutions, no stored outputs."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")


@pytest.fixture(scope="module")
def edition(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("student")
    subprocess.run(["make", "-s", "student", f"STUDENT_DIR={folder}"], cwd=ROOT, check=True,
                   capture_output=True, text=True)
    return folder


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text(encoding="utf-8"))["cells"]


def test_every_notebook_without_solutions_or_outputs(edition):
    built = sorted(p.name for p in edition.glob("*.ipynb"))
    assert built == [p.name for p in NOTEBOOKS]
    for original in NOTEBOOKS:
        cells = _cells(edition / original.name)
        solutions = [c for c in _cells(original) if "solution" in c["metadata"].get("tags", [])]
        assert solutions, f"{original.name} has no reference solution to strip"
        assert len(cells) == len(_cells(original)) - len(solutions)
        solution_sources = {"".join(c["source"]) for c in solutions}
        for cell in cells:
            assert "".join(cell["source"]) not in solution_sources, original.name
            assert not cell.get("outputs"), f"{original.name}: outputs left in the student edition"


def test_a_student_notebook_runs_and_its_checks_say_not_yet(edition, tmp_path):
    first = edition / NOTEBOOKS[0].name
    out = tmp_path / "run.ipynb"
    subprocess.run(
        [sys.executable, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute",
         "--output", str(out), str(first)],
        check=True, capture_output=True, text=True, timeout=120,
    )
    texts = ["".join(o.get("text", "")) for c in _cells(out) if c["cell_type"] == "code"
             for o in c.get("outputs", [])]
    assert any("Not yet:" in t for t in texts)
    assert not any("Correct:" in t for t in texts)
