"""The course's check cells, and the notebook a submission is graded with.

A check cell carries its exercise id in its metadata (``{"course_kin": {"exercise": "<id>"}}``),
as nbgrader does with its cell ids; :func:`build` puts the course's own check cells back into a
student's notebook by that id (a check the student deleted is appended at the end).

>>> exercise_of({"metadata": {"course_kin": {"exercise": "00-deg"}}})
'00-deg'

A submitted notebook is measured by :func:`oversize` before nbformat reads or :func:`build`
rebuilds it: past :data:`MAX_CELLS` cells or :data:`MAX_CELL_CHARS` in one cell's source it is
not built (its exercises are "refused"), whatever its size in bytes.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

#: The course's notebooks in a checkout of the repository (``--course`` elsewhere).
COURSE = Path(__file__).resolve().parents[4] / "notebooks"
#: The most cells a submitted notebook may have (the course's have at most 57).
MAX_CELLS = 2_000
#: The longest source of one cell, in characters (the course's longest is under 3,000).
MAX_CELL_CHARS = 200_000


def oversize(raw) -> str | None:
    """Why the notebook ``raw`` (its JSON, parsed and not yet read by nbformat) is too large to
    build, or None; a shape nbformat would refuse anyway is left to it.

    >>> oversize({"cells": [{"cell_type": "code", "source": "x = 1"}] * 3})
    >>> oversize({"cells": [{"source": ""}] * 100_000})
    'more than 2000 cells (100000)'
    >>> oversize({"cells": [{"source": ["x" * 150_000, "y" * 150_000]}]})
    'a cell of more than 200000 characters'
    """
    cells = raw.get("cells") if isinstance(raw, dict) else None
    if not isinstance(cells, list):
        return None
    if len(cells) > MAX_CELLS:
        return f"more than {MAX_CELLS} cells ({len(cells)})"
    for cell in cells:
        source = cell.get("source", "") if isinstance(cell, dict) else ""
        parts = source if isinstance(source, list) else [source]
        if sum(len(part) for part in parts if isinstance(part, str)) > MAX_CELL_CHARS:
            return f"a cell of more than {MAX_CELL_CHARS} characters"
    return None


def nbformat():
    """The ``nbformat`` module, imported without jsonschema's optional IRI checker.

    nbformat validates with ``jsonschema``, whose format checkers import ``rfc3987_syntax`` when
    it is installed (JupyterLab's ``jupyter-events`` brings it); that package builds three
    Earley parsers of the RFC 3987 grammar at import: 1.9 s of CPU in every process that reads a
    notebook (the grader, each judge, each sandbox's runner), about half of a graded
    submission's cost. No notebook schema uses the ``iri`` formats, so the grader's processes
    mark the module absent (jsonschema then leaves those two formats unchecked) before the
    first import; a process that imported it already keeps it.

    >>> nbformat().v4.new_code_cell("1 + 1").source
    '1 + 1'
    """
    sys.modules.setdefault("rfc3987_syntax", None)
    import nbformat as module

    return module


def exercise_of(cell) -> str | None:
    """The exercise id in a cell's metadata (``{"course_kin": {"exercise": id}}``), or None."""
    meta = cell.get("metadata") if isinstance(cell, dict) else None
    meta = meta.get("course_kin") if isinstance(meta, dict) else None
    ex = meta.get("exercise") if isinstance(meta, dict) else None
    return ex if isinstance(ex, str) else None


def course_checks(course: Path = COURSE) -> dict[str, list[tuple[str, str]]]:
    """For each course notebook (its stem), its check cells in order: ``(exercise, source)``.

    The course's notebooks are the instructor's, not a submission's: a notebook of format 4 is
    read as the JSON it is (a source's lines joined, as nbformat's reader joins them), without
    importing nbformat and validating the course in the grader's process (0.3 s of CPU per
    grader run); another format is read and converted by nbformat.

    A course notebook that cannot be read is a ValueError naming it (the instructor's file to
    mend), never a traceback:

    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = (folder / "00_x.ipynb").write_text("[1, 2]")
    >>> course_checks(folder)
    Traceback (most recent call last):
    ...
    ValueError: course: expected notebooks of nbformat 4, got 00_x.ipynb: not a JSON object
    """
    out = {}
    for path in sorted(Path(course).glob("[0-9][0-9]_*.ipynb")):
        try:
            out[path.stem] = _checks(path)
        except Exception as err:  # noqa: BLE001 - whatever nbformat raises: one line
            lines = str(err).splitlines() or [type(err).__name__]
            raise ValueError(f"course: expected notebooks of nbformat 4, got {path.name}: "
                             f"{lines[0]}") from None
    return out


def _checks(path: Path) -> list[tuple[str, str]]:
    raw = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(raw, dict):
        raise ValueError("not a JSON object")
    cells = raw.get("cells") if raw.get("nbformat") == 4 \
        else nbformat().read(path, as_version=4).cells
    if not isinstance(cells, list) or not all(isinstance(c, dict) for c in cells):
        raise ValueError("its cells are not a list of cells")
    return [(exercise_of(c), _source(c)) for c in cells
            if c.get("cell_type") == "code" and exercise_of(c)]


def _source(cell) -> str:
    source = cell.get("source", "")
    source = "".join(source) if isinstance(source, list) and all(
        isinstance(line, str) for line in source) else source
    if not isinstance(source, str):
        raise ValueError(f"the source of check cell {exercise_of(cell)} is not text")
    return source


def build(student_nb, checks: list[tuple[str, str]]):
    """The notebook to run: the student's cells (without their metadata or outputs) with the
    course's check cells put back by id; a check missing from the submission is appended."""
    v4 = nbformat().v4
    wanted = dict(checks)
    cells, placed = [], set()

    def check_cell(ex):
        placed.add(ex)
        return v4.new_code_cell(wanted[ex], metadata={"course_kin": {"exercise": ex}})
    for cell in student_nb.cells:
        kind = cell.get("cell_type")
        ex = exercise_of(cell) if kind == "code" else None
        if ex in wanted and ex not in placed:
            cells.append(check_cell(ex))
        elif kind == "code":
            source = cell.get("source", "")
            cells.append(v4.new_code_cell(source if isinstance(source, str) else ""))
    cells += [check_cell(ex) for ex, _ in checks if ex not in placed]
    return v4.new_notebook(cells=cells, metadata={"kernelspec": {
        "name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}})
