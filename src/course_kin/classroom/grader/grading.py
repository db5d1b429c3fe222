"""Grade one submission: its notebooks run in a sandbox, its answers judged in the grader.

Each student hands in a folder (its name is the student's) holding their copies of the course's
notebooks. :func:`grade_submission` copies the folder with limits (:mod:`.intake`; the
submission is never touched), puts the course's check cells back by exercise id (the id in the
cell's metadata, as nbgrader does with its cell ids; a check the student deleted is appended at
the end), and runs the notebooks in one sandbox (:mod:`.sandbox`), each in a fresh kernel with a
time limit per cell and per notebook. In there the check cells only hand the answers back as
data (:mod:`course_kin.classroom.kernel.check`, :mod:`course_kin.classroom.kernel.answer_data`);
the key is not importable (its subpackage is replaced by a folder holding :func:`key_stub`, the
student's numbers only). The verdicts are made here, in the grader's process, by the key
(:mod:`.verdicts`), for the student's seed (the roster's, when given).

Rows: ``student,notebook,exercise,status,seed``, status one of :data:`STATUSES`. Many
submissions: :mod:`course_kin.classroom.grader.batch`.
"""

from __future__ import annotations

import json
import tomllib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from course_kin.classroom.grader import sandbox, verdicts, workspace
from course_kin.classroom.grader.intake import copy_submission

STATUSES = ("correct", "not yet", "error", "not attempted", "timed out")
COLUMNS = ("student", "notebook", "exercise", "status", "seed")
#: The course's notebooks in a checkout of the repository (``--course`` elsewhere).
COURSE = Path(__file__).resolve().parents[4] / "notebooks"


@dataclass(frozen=True)
class Settings:
    """How to grade: seconds per cell, per notebook and per submission (wall time; its CPU
    time is ``limits.cpu_s``), the sandbox's limits, or no sandbox."""

    timeout: float = 30.0
    notebook_limit: float = 300.0
    submission_limit: float = 600.0
    limits: sandbox.Limits = sandbox.Limits()
    sandboxed: bool = True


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


def build(student_nb, checks: list[tuple[str, str]]):
    """The notebook to run: the student's cells (without their metadata or outputs) with the
    course's check cells put back by id; a check missing from the submission is appended."""
    import nbformat

    wanted = dict(checks)
    cells, placed = [], set()

    def check_cell(ex):
        placed.add(ex)
        return nbformat.v4.new_code_cell(wanted[ex], metadata={"course_kin": {"exercise": ex}})
    for cell in student_nb.cells:
        kind = cell.get("cell_type")
        ex = _exercise_of(cell) if kind == "code" else None
        if ex in wanted and ex not in placed:
            cells.append(check_cell(ex))
        elif kind == "code":
            source = cell.get("source", "")
            cells.append(nbformat.v4.new_code_cell(source if isinstance(source, str) else ""))
    cells += [check_cell(ex) for ex, _ in checks if ex not in placed]
    return nbformat.v4.new_notebook(cells=cells, metadata={"kernelspec": {
        "name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}})


def submitted_seed(folder: Path) -> int | None:
    """The seed of the submission's ``student.toml`` (None without one, or if unreadable)."""
    path = Path(folder) / "student.toml"
    try:
        if not path.is_file() or path.stat().st_size > 10_000:
            return None
        value = tomllib.loads(path.read_text(encoding="utf-8")).get("seed")
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    return value if isinstance(value, int) and not isinstance(value, bool) else None


_STUB = '''"""The answer key inside a graded kernel: the student's numbers only, no answers."""

import json

SEED_ENV = "COURSE_KIN_SEED"
_DATA = json.loads({data!r})


def seed(folder=None):
    return _DATA["seed"]


def student_numbers(seed):
    if seed is None:
        return {{k: tuple(v) for k, v in _DATA["paper"].items()}}
    if seed == _DATA["seed"]:
        return {{k: tuple(v) for k, v in _DATA["student"].items()}}
    raise ValueError(f"this kernel is graded with seed {{_DATA['seed']}}, not {{seed}}")


def parameters(exercise, seed="auto"):
    if exercise not in _DATA["exercises"]:
        raise KeyError(exercise)
    if seed == "auto":
        seed = _DATA["seed"]
    return student_numbers(seed if exercise in _DATA["per_student"] else None)


def __getattr__(name):
    raise AttributeError(f"course_kin.classroom.key.{{name}} is not available while grading")
'''


def key_stub(seed: int | None) -> str:
    """The text of the module that stands for the key in a graded kernel: ``seed``,
    ``student_numbers`` and ``parameters`` for this student; no expected value, no check."""
    from course_kin.classroom import key as answer_key

    data = {"seed": seed, "exercises": sorted(answer_key.EXERCISES),
            "per_student": sorted(k for k, e in answer_key.EXERCISES.items() if e.per_student),
            "paper": answer_key.student_numbers(None),
            "student": answer_key.student_numbers(seed) if seed is not None else None}
    return _STUB.format(data=json.dumps(data))


def _prepare(folder: Path, tmp: Path, checks: dict, seed: int | None) -> tuple[list, dict]:
    """The grading folder: the copy, the built notebooks, the plan, the key's stand-in."""
    import nbformat

    copy_submission(folder, tmp / "work")
    if seed is not None:   # the roster's seed (or the submission's own) wherever it is read
        (tmp / "work" / "student.toml").unlink(missing_ok=True)
        (tmp / "work" / "student.toml").write_text(f"seed = {seed}\n", encoding="utf-8")
    (tmp / "notebooks").mkdir()
    runnable, broken = [], []
    for stem, cell_checks in checks.items():
        path = folder / f"{stem}.ipynb"
        if not path.is_file() or path.is_symlink():
            continue
        try:
            if path.stat().st_size > 20 * 2**20:
                raise ValueError("too large")
            submitted = nbformat.reads(path.read_text(encoding="utf-8"), as_version=4)
            if not isinstance(submitted.get("cells"), list):
                raise ValueError("no cells")
            nbformat.write(build(submitted, cell_checks), tmp / "notebooks" / f"{stem}.ipynb")
            runnable.append(stem)
        except Exception:  # noqa: BLE001 - not JSON, not a notebook: an honest "error"
            broken.append(stem)
    exercises = [ex for stem in runnable for ex, _ in checks[stem]]
    handed, kept = verdicts.plan(exercises, seed)
    (tmp / "plan.json").write_text(json.dumps(handed), encoding="utf-8")
    (tmp / "key").mkdir()
    (tmp / "key" / "__init__.py").write_text(key_stub(seed), encoding="utf-8")
    return runnable, {"broken": broken, "trials": kept}


def _run(tmp: Path, runnable: list, seed: int | None, settings: Settings) -> list[dict]:
    """Run the notebooks (sandboxed unless told otherwise); the runner's lines, parsed."""
    (tmp / "settings.json").write_text(json.dumps({
        "notebooks": runnable, "timeout": settings.timeout,
        "notebook_limit": settings.notebook_limit}), encoding="utf-8")
    env = {"COURSE_KIN_GRADING": "/grading/plan.json", "MPLBACKEND": "Agg",
           "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1",
           "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
    if seed is not None:
        env["COURSE_KIN_SEED"] = str(seed)
    limit = min(settings.submission_limit, settings.notebook_limit * len(runnable) + 60)
    outcome = sandbox.run_runner(tmp, env, settings.limits, limit, settings.sandboxed)
    lines = []
    for line in outcome.lines:
        try:
            record = json.loads(line)
        except ValueError:
            continue
        if isinstance(record, dict) and isinstance(record.get("notebook"), str):
            lines.append(record)
    return lines


def grade_submission(student: str, folder, checks: dict, seed: int | None = None,
                     settings: Settings = Settings()) -> list[dict]:
    """The rows of one submission, for the course's ``checks`` (:func:`course_checks`)."""
    folder = Path(folder)
    with workspace.grading_folder() as tmp:
        runnable, info = _prepare(folder, Path(tmp), checks, seed)
        lines = _run(Path(tmp), runnable, seed, settings) if runnable else []
    by_notebook = {}
    for record in lines:   # a kernel may write lines too: it can only change its own answers
        by_notebook.setdefault(record["notebook"], record)
    rows = []
    for stem, cell_checks in checks.items():
        record = by_notebook.get(stem)
        for ex, _ in cell_checks:
            if stem in info["broken"]:
                status = "error"
            elif stem not in runnable:
                status = "not attempted"
            elif record is None:
                status = "timed out"
            elif record.get("too_large") is True:
                status = "error"
            else:
                status = _status(ex, record, seed, info["trials"].get(ex))
            rows.append({"student": student, "notebook": stem, "exercise": ex,
                         "status": status, "seed": "" if seed is None else str(seed)})
    return rows


def _status(ex: str, record: dict, seed, trials) -> str:
    answers = record.get("answers") if isinstance(record.get("answers"), dict) else {}
    problems = record.get("problems") if isinstance(record.get("problems"), dict) else {}
    problem = problems.get(ex) if problems.get(ex) in STATUSES else None
    if ex in answers:
        got = verdicts.judge(ex, answers[ex], seed, trials)
        if got == "correct":
            return got
        return problem or got
    return problem or ("timed out" if record.get("timed_out") else "error")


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

