"""docs/INSTRUCTORS.md holds: its time plan fits each session, its nbgrader and otter lines run.

The minutes of a notebook are the notebook's own estimate (its first cell: "Estimated time: N
minutes"), not a number the guide repeats; a problem's minutes are the guide's.
"""

import json
import re
from pathlib import Path

import pytest

from course_kin.classroom import key
from course_kin.classroom.kernel import answers

ROOT = Path(__file__).resolve().parents[1]
GUIDE = (ROOT / "docs" / "INSTRUCTORS.md").read_text(encoding="utf-8")
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _section(title: str) -> str:
    start = GUIDE.index(title)
    end = GUIDE.find("\n## ", start + 1)
    return GUIDE[start:] if end < 0 else GUIDE[start:end]


def _estimate(path: Path) -> int:
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    text = "".join(cells[0]["source"])
    found = re.search(r"Estimated time:\s*(\d+)\s*minutes", text)
    assert found, f"{path.name}: no 'Estimated time: N minutes' in its first cell"
    return int(found.group(1))


def _sessions():
    """[(session, length, [(item, minutes)], stated total)] from the time plan's table."""
    plan = _section("## A time plan")
    length = int(re.search(r"(\d+)-minute sessions", plan).group(1))
    rows = []
    for line in plan.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[0].isdigit():
            continue
        items = [(m.group(1).strip(" ,"), int(m.group(2)))
                 for m in re.finditer(r"([^(),]+?)\s*\((\d+)\)", cells[1])]
        total = re.fullmatch(r"(\d+) of (\d+)", cells[2])
        assert total, f"session {cells[0]}: total column {cells[2]!r}, expected 'N of {length}'"
        assert int(total.group(2)) == length, cells[0]
        rows.append((int(cells[0]), length, items, int(total.group(1))))
    return rows


def test_the_time_plan_has_eight_sessions_and_every_notebook_once():
    sessions = _sessions()
    assert [s[0] for s in sessions] == list(range(1, 9))
    taught = [item for _, _, items, _ in sessions for item, _ in items if item.isdigit()]
    assert sorted(taught) == [p.name[:2] for p in NOTEBOOKS]


@pytest.mark.parametrize("session", _sessions(), ids=lambda s: f"session {s[0]}")
def test_each_session_fits_its_length(session):
    number, length, items, stated = session
    estimates = {p.name[:2]: _estimate(p) for p in NOTEBOOKS}
    for item, minutes in items:
        if item.isdigit():
            assert minutes == estimates[item], (
                f"session {number}: notebook {item} is given {minutes} min, its first cell "
                f"estimates {estimates[item]}")
    total = sum(minutes for _, minutes in items)
    assert total == stated, f"session {number}: the items sum to {total}, the table says {stated}"
    assert total <= length, f"session {number}: {total} minutes of work in {length}"


def test_the_sum_catches_an_overfull_session():
    """The parser reads what a wrong plan would say (the old session 6: 135 minutes in 90)."""
    row = "| 6 | 08 (45), 09 (30), exam-style problem E (60) | 135 of 90 | hand-in |"
    items = [int(m.group(2)) for m in re.finditer(r"([^(),]+?)\s*\((\d+)\)", row.split("|")[2])]
    assert sum(items) == 135 > 90


# -- the nbgrader and otter lines, run after every check cell of the course ----------------------

def _snippet() -> str:
    nbgrader = _section("### How this fits nbgrader and otter-grader")
    block = re.search(r"```python\n(.*?)```", nbgrader, re.DOTALL)
    assert block, "the nbgrader paragraph has no ```python block"
    return "\n".join(line.strip() for line in block.group(1).splitlines())


def _otter_line() -> str:
    nbgrader = _section("### How this fits nbgrader and otter-grader")
    return re.search(r"`([^`]*check_answer\(\"<id>\", answer\)[^`]*)`", nbgrader).group(1)


def _check_cells():
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            ex = cell["metadata"].get("course_kin", {}).get("exercise")
            if ex:
                yield pytest.param(path.name, ex, "".join(cell["source"]), id=ex)


def _answer_name(source: str, exercise: str) -> str:
    return re.search(rf'check_answer\("{re.escape(exercise)}",\s*(\w+)\)', source).group(1)


@pytest.mark.parametrize("notebook, exercise, source", list(_check_cells()))
def test_the_nbgrader_lines_run_after_every_check_cell(capsys, notebook, exercise, source):
    """In a namespace holding only the answer (as a fresh kernel would after the student's cell):
    a missing answer fails nbgrader's assert (AssertionError, not NameError); a right one passes."""
    snippet = _snippet().replace("<id>", exercise)
    name = _answer_name(source, exercise)
    with pytest.raises(AssertionError):
        exec(compile(source + "\n" + snippet, notebook, "exec"), {name: None})
    if key.EXERCISES[exercise].kind in ("close", "equal", "symbolic"):
        exec(compile(source + "\n" + snippet, notebook, "exec"), {name: key.expected(exercise)})
        assert answers.RESULTS[exercise] is True
    capsys.readouterr()


def test_the_otter_line_runs(capsys):
    line = _otter_line().replace("<id>", "00-frame-of-T03")
    exec(line, {"answer": 0})
    with pytest.raises(AssertionError):
        exec(line, {"answer": 3})
    capsys.readouterr()
