"""The check a notebook's exercise cell calls: the answer against the key, the verdict recorded.

In a graded kernel (the environment variable :data:`GRADING` names the grader's plan), the check
does not judge: it hands the answer back as data (:mod:`course_kin.classroom.kernel.answer_data`),
as a display of type :data:`~course_kin.classroom.kernel.answer_data.MIME`, and the grader
compares it with the key in its own process. A function answer is called there on the inputs the
plan gives (the key's trials, picked by the grader) and its results handed back.
"""

from __future__ import annotations

import json
import os

from course_kin.classroom.kernel.answer_data import MIME
from course_kin.classroom.kernel.answers import RESULTS
from course_kin.classroom.kernel.verdict import report

#: Set in a graded kernel: the path of the grader's plan (JSON).
GRADING = "COURSE_KIN_GRADING"
#: Seconds one call of a function answer may take in a graded kernel.
CALL_CAP = 20.0


def check_answer(exercise: str, answer) -> bool:
    """Check ``answer`` to the exercise ``exercise`` against the answer key; record the verdict.

    The expected value, tolerance and hint come from :mod:`course_kin.classroom.key`, for the
    student's numbers (:func:`course_kin.classroom.key.seed`).

    >>> check_answer("00-frame-of-T03", 0)
    Correct: the frame in which T_0_3 expresses frame {3}
    True
    >>> RESULTS["00-frame-of-T03"]
    True
    """
    if os.environ.get(GRADING):
        return hand_back(exercise, answer, os.environ[GRADING])
    from course_kin.classroom import key as exercises

    try:
        ok = bool(exercises.run(exercise, answer))
    except KeyError:
        ok = report(False, exercise, "this exercise is not in the answer key")
    except Exception as exc:  # noqa: BLE001 - a check never raises
        ok = report(False, exercise, f"could not check ({type(exc).__name__})")
    RESULTS[exercise] = ok
    return ok


def hand_back(exercise: str, answer, plan_path: str) -> bool:
    """In a graded kernel: display ``answer`` (or a function's results on the plan's inputs) as
    data for the grader; returns False (the verdict is the grader's, never the kernel's)."""
    from IPython.display import display

    from course_kin.classroom.kernel import answer_data

    try:
        with open(plan_path, encoding="utf-8") as f:
            plan = json.load(f).get(exercise, {})
    except (OSError, ValueError):
        plan = {}
    if plan.get("kind") == "function" and callable(answer):
        data = {"t": "calls", "v": [call_for_grading(answer, trial)
                                    for trial in plan.get("trials", [])]}
    else:
        data = answer_data.dump(answer)
    display({MIME: {"exercise": exercise, "answer": data}}, raw=True)
    print(f"Handed in for grading: {exercise}")
    return False


def call_for_grading(function, trial) -> dict:
    """One call of a function answer on a trial's arguments: its result as data, or what went
    wrong (``raised``, ``timeout``)."""
    from course_kin.classroom.kernel import answer_data
    from course_kin.classroom.kernel.cpu_cap import run_capped

    args = [answer_data.load(a) for a in trial]
    try:
        result = run_capped(lambda: function(*args), CALL_CAP)
    except TimeoutError:
        return {"timeout": True}
    except Exception as exc:  # noqa: BLE001 - the student's error, reported as data
        return {"raised": f"{type(exc).__name__}: {str(exc)[:80]}"}
    return {"result": answer_data.dump(result)}
