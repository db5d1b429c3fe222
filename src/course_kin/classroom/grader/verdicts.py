"""The grader's verdicts: an answer handed back as data, compared with the key in the grader.

The graded kernel only hands back data (:mod:`course_kin.classroom.kernel.check`); here, in the
grader's own process, the value is rebuilt
(:func:`course_kin.classroom.kernel.answer_data.load`) and judged by the key
(:func:`course_kin.classroom.key.run`) for the student's seed. A function answer comes back as
its results on the trials :func:`plan` picked; the key's verifiers judge them. The check's
printed line is captured, not shown.

>>> from course_kin.classroom.kernel import answer_data
>>> judge("00-frame-of-T03", answer_data.dump(0), None)
'correct'
>>> judge("00-frame-of-T03", answer_data.dump(3), None)
'not yet'
>>> judge("00-frame-of-T03", answer_data.dump(None), None)
'not attempted'
"""

from __future__ import annotations

import contextlib
import io
import threading

#: One verdict at a time: the checks print, and stdout is captured process-wide.
_LOCK = threading.Lock()
#: Seconds a check may take in the grader: generous, since the grader's machine may be loaded
#: and a verdict must not depend on it (the checks' own cap is for a student waiting).
GRADER_CAP = 300.0


@contextlib.contextmanager
def _patient():
    """Within the block (under the lock), the checks' time caps are :data:`GRADER_CAP`."""
    from course_kin.classroom.kernel import answers, function_answers, symbolic_answers

    modules = [m for m in (answers, symbolic_answers, function_answers)
               if isinstance(getattr(m, "TIME_CAP", None), int | float)]
    saved = [m.TIME_CAP for m in modules]
    with _LOCK, contextlib.redirect_stdout(io.StringIO()):
        try:
            for m in modules:
                m.TIME_CAP = max(m.TIME_CAP, GRADER_CAP)
            yield
        finally:
            for m, cap in zip(modules, saved, strict=True):
                m.TIME_CAP = cap


def plan(exercises, seed: int | None) -> tuple[dict, dict]:
    """For the exercises of a notebook: the plan handed to the graded kernel (kinds, and the
    trial inputs of function exercises as data) and, kept here, each function exercise's trials
    with their verifiers."""
    from course_kin.classroom import key as answer_key
    from course_kin.classroom.kernel import answer_data

    handed, kept = {}, {}
    for exercise in exercises:
        ex = answer_key.EXERCISES.get(exercise)
        if ex is None:
            continue
        handed[exercise] = {"kind": ex.kind}
        if ex.kind == "function":
            trials = list(answer_key.expected(exercise, seed=seed))
            kept[exercise] = trials
            handed[exercise]["trials"] = [[answer_data.dump(a) for a in args]
                                          for args, _ in trials]
            handed[exercise]["forbid_inverse"] = exercise == "02-inverse"
    return handed, kept


def judge(exercise: str, data, seed: int | None, trials=None) -> str:
    """The status of one handed-back answer: "correct", "not yet" or "not attempted"."""
    from course_kin.classroom import key as answer_key
    from course_kin.classroom.kernel import answer_data

    ex = answer_key.EXERCISES.get(exercise)
    if ex is None:
        return "not yet"
    if isinstance(data, dict) and data.get("t") == "calls":
        return _judge_calls(ex, data.get("v"), trials)
    answer = answer_data.load(data)
    if answer is None:
        return "not attempted"
    if ex.kind == "function":
        return "not yet"   # not a function (or no trials came back)
    with _patient():
        try:
            ok = answer_key.run(exercise, answer, seed=seed) is True
        except Exception:  # noqa: BLE001 - a check never raises; if it does, not credited
            ok = False
    return "correct" if ok else "not yet"


def _judge_calls(ex, calls, trials) -> str:
    from course_kin.classroom.kernel import answer_data

    if not trials or not isinstance(calls, list) or len(calls) != len(trials):
        return "not yet"
    results = []
    for call in calls:
        if not isinstance(call, dict) or "result" not in call:
            return "not yet"   # it raised, timed out or called a forbidden inverse
        results.append(answer_data.load(call["result"]))
    with _patient():
        try:
            ok = all(verify(result) == "" for (_, verify), result
                     in zip(trials, results, strict=True))
        except Exception:  # noqa: BLE001 - a verifier that fails on the data: not credited
            ok = False
    return "correct" if ok else "not yet"
