"""`make student` builds the student edition: no reference solutions, no stored outputs, no answer.

It never overwrites an existing folder (a student's work may be there) unless FORCE=1, and no cell
of the edition holds a value of the answer key: numbers in the usual formats, symbolic answers by
their printed form, strings, sets and tuples.
"""

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course_kin.classroom import key as exercises

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")


def _make(folder, *extra):
    return subprocess.run(["make", "-s", "student", f"STUDENT_DIR={folder}", *extra], cwd=ROOT,
                          capture_output=True, text=True)


@pytest.fixture(scope="module")
def edition(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("edition") / "student"
    done = _make(folder)
    assert done.returncode == 0, done.stderr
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


def test_the_exercise_ids_are_kept_for_grading(edition):
    ids = {c["metadata"]["course_kin"]["exercise"] for p in edition.glob("*.ipynb")
           for c in _cells(p) if "course_kin" in c["metadata"]}
    assert ids == set(exercises.EXERCISES)


def test_an_existing_folder_is_never_overwritten(tmp_path):
    folder = tmp_path / "student"
    folder.mkdir()
    work = folder / NOTEBOOKS[0].name
    work.write_text("a student's work", encoding="utf-8")
    refused = _make(folder)
    assert refused.returncode != 0
    assert "exists and may hold a student's work" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    assert work.read_text(encoding="utf-8") == "a student's work"
    forced = _make(folder, "FORCE=1")
    assert forced.returncode == 0, forced.stderr
    assert json.loads(work.read_text(encoding="utf-8"))["cells"]


# -- no answer in the edition -------------------------------------------------------------------

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _numbers(value) -> list[float]:
    try:
        return [float(x) for x in np.asarray(value, dtype=float).reshape(-1)]
    except (TypeError, ValueError):
        return []


def _significant(token: str) -> int:
    digits = re.sub(r"[eE].*$", "", token).lstrip("-").replace(".", "").lstrip("0")
    return len(digits)


def _number_hits(text: str, values: list[float]) -> list[str]:
    hits = []
    for token in NUMBER.findall(text):
        x = float(token)
        decimals = len(token.split(".")[1].split("e")[0]) if "." in token else 0
        for v in values:
            trivial = float(v).is_integer() and abs(v) < 10 and v >= 0
            if trivial:
                continue
            if token == repr(v) or (_significant(token) >= 3 and "e" not in token.lower()
                                    and round(v, decimals) == x):
                hits.append(f"{token} ~ {v}")
    return hits


def _printed(value) -> list[str]:
    """The printed forms of a symbolic or exact answer worth looking for."""
    if isinstance(value, sp.MatrixBase):
        return [s for entry in value for s in _printed(entry)]
    if isinstance(value, sp.Basic):
        if value.is_Number and value.is_Integer:
            return []
        forms = {str(value), str(sp.simplify(value)), sp.latex(value)}
        return [f.replace(" ", "") for f in forms if len(f.replace(" ", "")) >= 5]
    if isinstance(value, str):
        return [f'"{value}"', f"'{value}'"]
    if isinstance(value, set | frozenset | tuple):
        return [s for item in value if isinstance(item, str) for s in _printed(item)]
    return []


LITERAL = re.compile(r"[{(\[]([^{}()\[\]]*)[})\]]")


def _collection_hits(text: str, value) -> list[str]:
    """A literal {..} or (..) in the text holding exactly the items of a set or tuple answer."""
    if not isinstance(value, set | frozenset | tuple) or len(value) < 2:
        return []
    want = [str(x) for x in value]
    hits = []
    for inner in LITERAL.findall(text):
        items = [x.strip().strip("'\"") for x in inner.split(",") if x.strip()]
        same = items == want if isinstance(value, tuple) else sorted(items) == sorted(want)
        if same:
            hits.append(inner)
    return hits


def test_no_cell_of_the_student_edition_holds_an_answer(edition):
    problems = []
    for ex_id, ex in exercises.EXERCISES.items():
        if ex.kind in ("function", "verify"):
            continue   # the check calls the student's function: nothing to give away
        value = exercises.expected(ex_id, seed=None)
        path = next(edition.glob(f"{ex.notebook}_*.ipynb"))
        numbers = [] if isinstance(value, sp.Basic | sp.MatrixBase | set | str) \
            else _numbers(value)
        printed = _printed(value)
        for i, cell in enumerate(_cells(path)):
            text = "".join(cell["source"])
            squeezed = text.replace(" ", "")
            found = _number_hits(text, numbers)
            found += [p for p in printed if p in squeezed]
            found += _collection_hits(text, value)
            if found:
                problems.append(f"{path.name} cell {i}: {ex_id}: {found}")
    # 09's on-axis answer (two shoulder angles) is checked by value too
    q2 = [65.07, -145.98]
    for i, cell in enumerate(_cells(next(edition.glob("09_*.ipynb")))):
        text = "".join(cell["source"])
        if any(re.search(rf"(?<![\d.]){pattern}(?![\d])", text)
               for pattern in (r"65(\.\d+)?\s*°", r"65\s*and", r"-14[56](\.\d+)?")):
            problems.append(f"09 cell {i}: the q2 of exercise 3: {text[:80]!r}")
    assert q2 and not problems, "\n".join(problems)


def test_the_scan_finds_the_old_literal_answers():
    """The scan is not blind: the expected values the check cells used to hold are caught."""
    assert _number_hits('check_close("x", answer_3, -3.0)', [-3.0])
    assert [p for p in _printed(-sp.pi / 12) if p in "check(a,-sp.pi/12)".replace("sp.", "")]
    assert _printed("dq2")[0] in 'check_equal("m", most, "dq2")'
    assert _collection_hits('check_equal("s", with_sin, {"R50", "R60"})', {"R50", "R60"})
    assert _collection_hits("x = {dq1, dq2, dl0}", {sp.Symbol("dq2"), sp.Symbol("dq1"),
                                                     sp.Symbol("dl0")})
    assert _number_hits("print(4.5252)", [4.525193194871011])


def test_a_student_notebook_runs_and_its_checks_say_not_yet(edition):
    """Run from a fresh kernel by nbclient (what nbconvert --execute runs), in this process: a
    `jupyter nbconvert` subprocess cost twice the CPU, most of it importing nbconvert and
    nbformat's IRI grammar again."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    first = edition / NOTEBOOKS[0].name
    nb = nbformat.read(first, as_version=4)
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(edition)}}).execute()
    texts = ["".join(o.get("text", "")) for c in nb.cells if c.cell_type == "code"
             for o in c.get("outputs", [])]
    assert any("Not yet:" in t for t in texts)
    assert not any("Correct:" in t for t in texts)
