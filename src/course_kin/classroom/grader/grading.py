"""Grade one submission: its notebooks run in a sandbox, its answers judged in a process of its
own.

Each student hands in a folder (its name is the student's) holding their copies of the course's
notebooks. :func:`grade_submission` copies the folder with limits (:mod:`.intake`; the
submission is never touched); the judge's process (:mod:`.judging`) reads the copied notebooks
and puts the course's check cells back by exercise id (:mod:`.notebooks`); one sandbox
(:mod:`.sandbox`) runs them, each in a fresh kernel with a time limit per cell and per notebook.
In there the check cells only hand the answers back as data
(:mod:`course_kin.classroom.kernel.check`, :mod:`course_kin.classroom.kernel.answer_data`); the
key is not importable (its subpackage is replaced by a folder holding :func:`key_stub`, the
student's numbers only). The judge's process then reads what came back and judges it with the
key (:mod:`.verdicts`), for the student's seed (the roster's, when given), each exercise under a
CPU limit: the grader's own process never parses anything the submission made.

Rows: ``student,notebook,exercise,status,seed``, status one of :data:`STATUSES`. Many
submissions: :mod:`course_kin.classroom.grader.batch`.
"""

from __future__ import annotations

import json
import secrets
import tomllib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from course_kin.classroom.grader import judging, sandbox, verdicts, workspace
from course_kin.classroom.grader.intake import copy_submission

#: What a row's status can be: the judge's verdicts ("undecided": the check could not decide
#: within the judge's limits; "refused": an answer or notebook too large to grade) and what
#: happened to the notebook ("error", "timed out").
STATUSES = ("correct", "not yet", "undecided", "refused", "error", "not attempted", "timed out")
COLUMNS = ("student", "notebook", "exercise", "status", "seed")


@dataclass(frozen=True)
class Settings:
    """How to grade: seconds per cell, per notebook and per submission (wall time; its CPU
    time is ``limits.cpu_s``), the sandbox's limits (or no sandbox), and the judge's limits (CPU
    seconds per exercise, memory)."""

    timeout: float = 30.0
    notebook_limit: float = 300.0
    submission_limit: float = 600.0
    limits: sandbox.Limits = sandbox.Limits()
    sandboxed: bool = True
    judge: judging.Limits = judging.Limits()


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


def _prepare(tmp: Path, checks: dict, seed: int | None, trial_seed: int,
             settings: Settings) -> dict:
    """The grading folder: the copy (already made), the built notebooks (read in the judge's
    process, :mod:`.judging`), the plan, the key's stand-in. Returns stem -> "ok", "missing",
    "broken" or "refused"."""
    if seed is not None:   # the roster's seed (or the submission's own) wherever it is read
        (tmp / "work" / "student.toml").unlink(missing_ok=True)
        (tmp / "work" / "student.toml").write_text(f"seed = {seed}\n", encoding="utf-8")
    (tmp / "notebooks").mkdir()
    built = judging.run({"mode": "build", "work": str(tmp / "work"), "out": str(tmp / "notebooks"),
                         "checks": checks}, list(checks), settings.judge)
    exercises = [ex for stem in checks if built[stem] == "ok" for ex, _ in checks[stem]]
    handed = verdicts.plan(exercises, seed, trial_seed)
    (tmp / "plan.json").write_text(json.dumps(handed), encoding="utf-8")
    (tmp / "key").mkdir()
    (tmp / "key" / "__init__.py").write_text(key_stub(seed), encoding="utf-8")
    return built


def _run(tmp: Path, runnable: list, seed: int | None, settings: Settings) -> Path:
    """Run the notebooks (sandboxed unless told otherwise); the file of the runner's output
    (read in the judge's process, never here)."""
    (tmp / "settings.json").write_text(json.dumps({
        "notebooks": runnable, "timeout": settings.timeout,
        "notebook_limit": settings.notebook_limit}), encoding="utf-8")
    env = {"COURSE_KIN_GRADING": "/grading/plan.json", "MPLBACKEND": "Agg",
           "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1",
           "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
    if seed is not None:
        env["COURSE_KIN_SEED"] = str(seed)
    if not settings.sandboxed:   # the runner imports the very package the grader runs
        env["PYTHONPATH"] = str(sandbox.package_dir().parent)
    limit = min(settings.submission_limit, settings.notebook_limit * len(runnable) + 60)
    outcome = sandbox.run_runner(tmp, env, settings.limits, limit, settings.sandboxed)
    path = tmp / "runner.out"   # lines already capped in size (supervise); judged elsewhere
    path.write_bytes(b"".join(line + b"\n" for line in outcome.lines))
    return path


def _judged(output: Path, checks: dict, runnable: list, seed, trial_seed: int,
            settings: Settings) -> dict:
    """(stem, exercise) -> status for the notebooks that ran, judged in the judge's process."""
    items = [[stem, ex] for stem in runnable for ex, _ in checks[stem]]
    job = {"mode": "judge", "output": str(output), "seed": seed, "trial_seed": trial_seed,
           "problem_statuses": list(STATUSES)}
    return judging.run(job, items, settings.judge) if items else {}


def grade_submission(student: str, folder, checks: dict, seed: int | None = None,
                     settings: Settings = Settings()) -> list[dict]:
    """The rows of one submission, for the course's ``checks``
    (:func:`course_kin.classroom.grader.notebooks.course_checks`)."""
    trial_seed = secrets.randbits(63)   # the trials' inputs: new for each submission
    with workspace.grading_folder() as tmp:
        copy_submission(Path(folder), Path(tmp) / "work")
        built = _prepare(Path(tmp), checks, seed, trial_seed, settings)
        runnable = [stem for stem in checks if built[stem] == "ok"]
        judged = {}
        if runnable:
            output = _run(Path(tmp), runnable, seed, settings)
            judged = _judged(output, checks, runnable, seed, trial_seed, settings)
    unrun = {"missing": "not attempted", "broken": "error", "refused": "refused"}
    return [{"student": student, "notebook": stem, "exercise": ex,
             "status": judged.get((stem, ex), "refused") if built[stem] == "ok"
             else unrun.get(built[stem], "refused"),
             "seed": "" if seed is None else str(seed)}
            for stem, cell_checks in checks.items() for ex, _ in cell_checks]


def summary_table(rows) -> str:
    """One line per student: how many exercises in each status.

    >>> print(summary_table([{"student": "ana", "notebook": "00", "exercise": "e",
    ...                       "status": "correct"}]))
    student  correct  not yet  undecided  refused  error  not attempted  timed out  total
    ana            1        0          0        0      0              0          0      1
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

