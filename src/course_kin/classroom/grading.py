"""Grade students' notebooks: a fresh kernel, the course's own checks, one CSV row per exercise.

Each student hands in a folder (its name is the student's) holding their copies of the course's
notebooks. :func:`grade` copies the folder to a temporary place (the submission is never
touched), puts the course's check cells back by exercise id (the id in the cell's metadata, as
nbgrader does with its cell ids; a check the student deleted is appended at the end), runs the
notebook in a fresh kernel with a time limit per cell and per notebook, and writes
``student,notebook,exercise,status`` rows, status one of :data:`STATUSES`.

Credit comes from the checks' verdicts only: each re-inserted check cell reloads the checks,
checks the answer and emits the verdict as its own output (a display of a dedicated type carrying
a random token of this run); the grader reads the outputs of those cells and of no other. Nothing
is kept in the student's namespace, and text a student's cell prints ("Correct: ...") counts for
nothing.

Run it as ``course-kin grade STUDENT_DIR... --out grades.csv`` (see ``course-kin grade --help``).
"""

from __future__ import annotations

import csv
import os
import re
import secrets
import shutil
import tempfile
import threading
from collections import Counter
from pathlib import Path

STATUSES = ("correct", "not yet", "error", "not attempted", "timed out")
COLUMNS = ("student", "notebook", "exercise", "status")
COURSE = Path(__file__).resolve().parents[3] / "notebooks"
_CALL = re.compile(r'check_answer\(\s*"([^"]+)"\s*,\s*(.+?)\)\s*$', re.S)


def _exercise_of(cell) -> str | None:
    meta = cell.get("metadata", {}).get("course_kin", {})
    ex = meta.get("exercise") if isinstance(meta, dict) else None
    return ex if isinstance(ex, str) else None


def course_checks(course: Path = COURSE) -> dict[str, list[tuple[str, str]]]:
    """For each course notebook (its stem), its check cells in order: ``(exercise, source)``."""
    import nbformat

    out = {}
    for path in sorted(Path(course).glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        out[path.stem] = [(_exercise_of(c), c.source) for c in nb.cells
                          if c.cell_type == "code" and _exercise_of(c)]
    return out


def _injected(source: str, exercise: str, token: str) -> str:
    """The course's check cell with its ``check_answer`` call routed through the grader's."""
    match = _CALL.search(source)
    if not match or match.group(1) != exercise:
        raise ValueError(f"check cell of {exercise}: expected a check_answer({exercise!r}, ...) "
                         "call at its end")
    answer = match.group(2)
    call = (f'__import__("importlib").reload('
            f'__import__("course_kin.classroom.grading", fromlist=["_"]))'
            f'.verdict("{exercise}", lambda: {answer}, "{token}")')
    return source[: match.start()] + call + source[match.end():]


MIME = "application/vnd.course-kin.verdict+json"


def verdict(exercise: str, get, token: str) -> bool:
    """Run in the graded kernel by a re-inserted check cell: check the answer ``get()`` with
    freshly reloaded checks, and emit the status as this cell's own output (a display of type
    :data:`MIME` carrying ``token``); nothing is kept in the student's namespace."""
    import importlib

    from IPython.display import display

    import course_kin.classroom.answers
    import course_kin.classroom.check
    import course_kin.classroom.key
    import course_kin.classroom.key_00_09
    import course_kin.classroom.key_10_12
    importlib.reload(course_kin.classroom.answers)
    for module in (course_kin.classroom.key_00_09, course_kin.classroom.key_10_12,
                   course_kin.classroom.key):
        importlib.reload(module)
    checks = importlib.reload(course_kin.classroom.check)
    try:
        answer = get()
    except Exception:  # noqa: BLE001 - a deleted stub: NameError
        answer = None
    if answer is None:
        checks.check_answer(exercise, None)
        status = "not attempted"
    else:
        status = "correct" if checks.check_answer(exercise, answer) is True else "not yet"
    display({MIME: {"token": token, "exercise": exercise, "status": status}}, raw=True)
    return status == "correct"


def build(student_nb, checks: list[tuple[str, str]], token: str):
    """The notebook to run: the student's cells with the course's checks put back by id.

    Returns ``(notebook, segments)``: ``segments[i]`` is the exercise whose check closes the
    part of the notebook cell ``i`` belongs to (None after the last check).
    """
    import nbformat

    wanted = dict(checks)
    cells, placed = [], set()
    for cell in student_nb.cells:
        if cell.get("cell_type") not in ("code", "markdown", "raw"):
            continue
        ex = _exercise_of(cell) if cell.get("cell_type") == "code" else None
        if ex in wanted and ex not in placed:
            cells.append(nbformat.v4.new_code_cell(_injected(wanted[ex], ex, token),
                                                   metadata={"course_kin": {"exercise": ex}}))
            placed.add(ex)
        elif cell.get("cell_type") == "code":
            cells.append(nbformat.v4.new_code_cell(cell.get("source", "")))
        else:
            cells.append(nbformat.v4.new_markdown_cell(cell.get("source", "")))
    for ex, source in checks:
        if ex not in placed:
            cells.append(nbformat.v4.new_code_cell(_injected(source, ex, token),
                                                   metadata={"course_kin": {"exercise": ex}}))
    nb = nbformat.v4.new_notebook(cells=cells, metadata={"kernelspec": {
        "name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}})
    segments, pending = [None] * len(cells), None
    for i in range(len(cells) - 1, -1, -1):
        ex = _exercise_of(cells[i])
        pending = ex or pending
        segments[i] = pending
    return nb, segments


def _results(nb, token: str) -> dict[str, str]:
    """Exercise -> status, read from the outputs of the re-inserted check cells only."""
    found = {}
    for cell in nb.cells:
        ex = _exercise_of(cell)
        if ex is None:
            continue
        for out in cell.get("outputs", []):
            data = out.get("data", {}).get(MIME) if out.get("output_type") == "display_data" \
                else None
            if isinstance(data, dict) and data.get("token") == token \
                    and data.get("exercise") == ex and data.get("status") in STATUSES:
                found[ex] = data["status"]
    return found


def _problems(nb, segments) -> dict[str, str]:
    """Exercise -> "timed out" or "error" for the parts of the notebook where a cell failed."""
    found: dict[str, str] = {}
    for cell, ex in zip(nb.cells, segments, strict=True):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error" and ex is not None:
                kind = "timed out" if out.get("ename") == "KeyboardInterrupt" else "error"
                if found.get(ex) != "timed out":
                    found[ex] = kind
    return found


def run_notebook(nb, cwd: Path, timeout: float, limit: float) -> tuple[object, bool]:
    """Execute ``nb`` in a fresh kernel in ``cwd``; returns ``(nb, timed_out)``, never raises."""
    from nbclient import NotebookClient

    env = {k: v for k, v in os.environ.items() if k != "COURSE_KIN_SEED"}
    client = NotebookClient(nb, timeout=timeout, allow_errors=True, interrupt_on_timeout=True,
                            kernel_name="python3", resources={"metadata": {"path": str(cwd)}},
                            iopub_timeout=5)
    state = {"timed_out": False}

    def work():
        try:
            client.execute(env=env, cwd=str(cwd))
        except Exception:  # noqa: BLE001 - a dead or hung kernel: the rows say so
            pass

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    worker.join(limit)
    if worker.is_alive():
        state["timed_out"] = True
        try:
            if client.km is not None:
                client.km.shutdown_kernel(now=True)
        except Exception:  # noqa: BLE001
            pass
        worker.join(10)
    return nb, state["timed_out"]


def grade_notebook(student: str, folder: Path, stem: str, checks, timeout: float, limit: float
                   ) -> list[dict]:
    """The rows of one student's notebook."""
    import nbformat

    exercises = [ex for ex, _ in checks]

    def rows(status_of):
        return [{"student": student, "notebook": stem, "exercise": ex, "status": status_of(ex)}
                for ex in exercises]

    path = folder / f"{stem}.ipynb"
    if not path.is_file():
        return rows(lambda ex: "not attempted")
    try:
        submitted = nbformat.reads(path.read_text(encoding="utf-8"), as_version=4)
        if not isinstance(submitted.get("cells"), list):
            raise ValueError("no cells")
    except Exception:  # noqa: BLE001 - not JSON, not a notebook: an honest "error"
        return rows(lambda ex: "error")
    token = "g" + secrets.token_hex(12)
    with tempfile.TemporaryDirectory(prefix="course-kin-grade-") as tmp:
        work = Path(tmp) / "work"
        shutil.copytree(folder, work, symlinks=True)
        try:
            nb, segments = build(submitted, checks, token)
        except Exception:  # noqa: BLE001
            return rows(lambda ex: "error")
        nb, timed_out = run_notebook(nb, work, timeout, limit)
    results = _results(nb, token)
    problems = _problems(nb, segments)

    def status(ex):
        got = results.get(ex)
        if got == "correct":
            return "correct"
        if ex in problems:
            return problems[ex]
        if got is None:
            return "timed out" if timed_out else "error"
        return got
    return rows(status)


def grade(dirs, out_csv, timeout: float = 30.0, notebook_limit: float = 300.0,
          course: Path = COURSE, notebooks=None) -> list[dict]:
    """Grade each student folder in ``dirs``; write the CSV ``out_csv``; return the rows.

    ``timeout`` limits each cell (seconds; an endless loop is interrupted), ``notebook_limit``
    each notebook (its kernel is killed). ``notebooks`` (stems) restricts the course's notebooks.
    """
    for name, value in (("timeout", timeout), ("notebook_limit", notebook_limit)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise ValueError(f"{name}: expected a positive number of seconds, got {value!r}")
    checks = course_checks(Path(course))
    if notebooks is not None:
        unknown = sorted(set(notebooks) - set(checks))
        if unknown:
            raise ValueError(f"notebooks: expected names among {', '.join(checks)}, got "
                             f"{', '.join(unknown)}")
        checks = {stem: checks[stem] for stem in notebooks}
    folders = [Path(folder) for folder in dirs]
    for folder in folders:   # every folder checked before the first kernel starts
        if not folder.is_dir():
            raise ValueError(f"student folder: expected a directory, got {str(folder)!r}")
    rows = []
    for folder in folders:
        for stem, cell_checks in checks.items():
            rows.extend(grade_notebook(folder.name, folder, stem, cell_checks, timeout,
                                       notebook_limit))
    with open(out_csv, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return rows


def summary_table(rows) -> str:
    """One line per student: how many exercises in each status.

    >>> print(summary_table([{"student": "ana", "notebook": "00", "exercise": "e",
    ...                       "status": "correct"}]))
    student  correct  not yet  error  not attempted  timed out  total
    ana            1        0      0              0          0      1
    """
    counts: dict[str, Counter] = {}
    for row in rows:
        counts.setdefault(row["student"], Counter())[row["status"]] += 1
    width = max([len("student")] + [len(s) for s in counts])
    head = "student".ljust(width) + "".join(f"  {s}" for s in STATUSES) + "  total"
    lines = [head]
    for student, c in counts.items():
        lines.append(student.ljust(width) + "".join(f"  {c[s]:>{len(s)}}" for s in STATUSES)
                     + f"  {sum(c.values()):>5}")
    return "\n".join(lines)
