"""No exercise's answer is printed before its check: the stored outputs (one clean run without a
seed, the paper's numbers, which are also the website's) are searched for each expected value
of the key, in every cell before the exercise's statement; a printed number counts when the
check would accept it as typed (within the exercise's tolerance, or the rounding of the digits
its statement asks). A seed changes only the student's own numbers, which the exercise cells
print themselves."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from course_kin.classroom import key
from course_kin.classroom.kernel.answers import rounding_tolerance

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9][0-9]_*.ipynb"))
NUMBER = re.compile(r"-?\d+\.\d+|-?\d+")


def _outputs(cell) -> str:
    text = []
    for out in cell.get("outputs", []):
        if "text" in out:
            text.append("".join(out["text"]))
        for mime in ("text/plain", "text/latex", "text/html"):
            if mime in out.get("data", {}):
                text.append("".join(out["data"][mime]))
    return "\n".join(text)


def _numbers(value) -> list[float] | None:
    """The numbers of an expected value that a print could show; None for other answers."""
    if isinstance(value, bool) or callable(value):
        return None
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    return [float(x) for x in a] if a.size else None


def _shown(numbers: list[float], text: str, accept: float | None = None) -> bool:
    """Every number of the answer printed in ``text``, to 3 decimals or more; an answer of whole
    numbers only when one of them has two digits or more (0, 1 or a count are everywhere)."""
    if all(abs(x - round(x)) < 1e-12 for x in numbers):
        if all(abs(x) < 10 for x in numbers):
            return False
        return all(re.search(rf"(?<![\d.]){int(round(x))}(\.0+)?(?![\d.])", text)
                   for x in numbers if abs(x) >= 10)
    printed = [float(t) for t in NUMBER.findall(text) if "." in t and len(t.split(".")[1]) >= 3]
    if not printed:
        return False
    found = []
    for x in numbers:
        if accept is None:    # the number as printed, to its own last decimal
            near = [abs(p - x) <= 0.6 * 10.0 ** -len(f"{p!r}".split(".")[1].rstrip("0") or "0")
                    for p in printed]
        else:                 # the number the check would accept, typed as printed
            near = [abs(p - x) <= accept for p in printed]
        found.append(any(near))
    return all(found)


def leaks(path: Path) -> list[str]:
    nb = json.loads(path.read_text(encoding="utf-8"))
    cells = nb["cells"]
    out = []
    for i, cell in enumerate(cells):
        ex = cell["metadata"].get("course_kin", {}).get("exercise")
        if not ex or key.EXERCISES[ex].kind not in ("close", "equal"):
            continue
        entry = key.EXERCISES[ex]
        numbers = _numbers(key.expected(ex, seed=None))
        if numbers is None:
            continue
        # the statement is the markdown cell above the stub; look at everything before it
        start = max(j for j in range(i) if cells[j]["cell_type"] == "markdown")
        before = "\n".join(_outputs(c) for c in cells[:start])
        accept = None if entry.kind == "equal" else max(
            entry.tol, 1.2 * rounding_tolerance(numbers, entry.digits))
        if _shown(numbers, before, accept):
            out.append(f"{ex} ({', '.join(f'{x:.6g}' for x in numbers)})")
    return out


#: Answers that the lesson's output shows, each with the reason it stays (for now).
KNOWN = {
    "06-dq5-alone": "the answer (0 mm, dq5) is the student's own dq5, an input printed with the "
                    "pose: the exercise is to see why",
    "06-angle-from-file": "the exercise reads back from a file the case the lesson computes",
}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_answer_is_printed_before_its_exercise(path):
    found = [x for x in leaks(path) if x.split(" ")[0] not in KNOWN]
    assert found == []


def test_the_known_leaks_are_still_there():
    """An entry of KNOWN whose leak is gone leaves the list (so that it cannot hide a new one)."""
    found = {x.split(" ")[0] for path in NOTEBOOKS for x in leaks(path)}
    assert set(KNOWN) <= found, set(KNOWN) - found


def test_the_search_finds_a_printed_answer():
    assert _shown([44.65], "c1 deg\n 44.6500  11.9071")
    assert _shown([0.1291], "rms 0.129")
    assert not _shown([0.1291], "rms 0.13")
    assert _shown([0.0, 595.0, 600.0], "reach 595.0 mm, height 600 mm")
    assert not _shown([0.0, 595.0, 600.0], "reach 595.0 mm, height 6000 mm")
    assert not _shown([4.0], "4 poses")          # small whole numbers are not searched
    assert _shown([1.5, -2.25], "x = 1.500, y = -2.250")
    assert not _shown([0.0232401], "residual 0.0232 mm", accept=1e-7)   # 4 decimals refused
    assert _shown([0.7587298], "angle 0.7587 deg", accept=6e-5)       # 4 digits accepted
