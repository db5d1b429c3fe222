"""The grader's verdicts: an answer handed back as data, rebuilt and judged by the key.

The graded kernel only hands back data (:mod:`course_kin.classroom.kernel.check`). Here the
value is rebuilt (:func:`course_kin.classroom.kernel.answer_data.load`: without evaluation,
within size limits) and judged by the key's own check (:func:`course_kin.classroom.key.run`)
for the student's seed; the status is the one the check's printed line gives
(:func:`course_kin.classroom.kernel.verdict.status_of`), so a grade is what the student's own
check says. A function answer comes back as its results on the trials :func:`plan` picked,
and the key's check calls a stand-in that hands those results back in order.

These functions run in the grader's judge, a process of its own per submission that the grader
kills at a CPU and memory limit (:mod:`course_kin.classroom.grader.judging`): the checks run
there without their threads' time caps (:func:`course_kin.classroom.kernel.cpu_cap.uncapped`),
and a check that runs away ends with the process, its exercise "undecided".

>>> from course_kin.classroom.kernel import answer_data
>>> judge("00-frame-of-T03", answer_data.dump(0), None)
'correct'
>>> judge("00-frame-of-T03", answer_data.dump(3), None)
'not yet'
>>> judge("00-frame-of-T03", answer_data.dump(None), None)
'not attempted'
>>> import sympy as sp
>>> judge("00-frame-of-T03", answer_data.dump(sp.Pow(3, 10**8, evaluate=False)), None)
'refused'
"""

from __future__ import annotations

import contextlib
import io
import keyword

#: The statuses a judged answer can get (besides those of the notebook's run).
JUDGED = ("correct", "not yet", "undecided", "refused", "not attempted")


def plan(exercises, seed: int | None, trial_seed: int | None = None) -> dict:
    """For the exercises of a notebook: the plan handed to the graded kernel (kinds, and the
    trial inputs of function exercises as data). With the same ``trial_seed`` the key draws the
    same trials again, in the judge."""
    from course_kin.classroom import key as answer_key
    from course_kin.classroom.kernel import answer_data

    handed = {}
    for exercise in exercises:
        ex = answer_key.EXERCISES.get(exercise)
        if ex is None:
            continue
        handed[exercise] = {"kind": ex.kind}
        if ex.kind == "function":
            trials = answer_key.expected(exercise, seed=seed, trial_seed=trial_seed)
            handed[exercise]["trials"] = [[answer_data.dump(a) for a in args]
                                          for args, _ in trials]
    return handed


class _Replay:
    """A function answer's recorded calls, handed back in order to the key's check: its results,
    or what went wrong in the graded kernel (an exception of the same name, a timeout)."""

    def __init__(self, calls: list):
        self.calls = iter(calls)

    def __call__(self, *_args):
        from course_kin.classroom.kernel import answer_data
        from course_kin.classroom.kernel.check import CALL_CAP
        from course_kin.classroom.kernel.cpu_cap import CheckTimeout

        call = next(self.calls, None)
        if not isinstance(call, dict):
            raise RuntimeError("no result came back for this call")
        if "result" in call:
            return answer_data.load(call["result"])
        if call.get("timeout") is True:
            raise CheckTimeout(CALL_CAP)
        name, _, message = str(call.get("raised", "")).partition(": ")
        kind = name if name.isidentifier() and not keyword.iskeyword(name) else "Exception"
        raise type(kind, (Exception,), {})(message[:80])


def judge(exercise: str, data, seed: int | None, trial_seed: int | None = None) -> str:
    """The status of one handed-back answer, one of :data:`JUDGED` (in the grader, called in its
    judge, a process it can kill; in this process for a quick look and the doctests)."""
    from course_kin.classroom import key as answer_key
    from course_kin.classroom.kernel import answer_data
    from course_kin.classroom.kernel.cpu_cap import uncapped
    from course_kin.classroom.kernel.verdict import status_of

    ex = answer_key.EXERCISES.get(exercise)
    if ex is None:
        return "not yet"
    if isinstance(data, dict) and data.get("t") == "calls":
        if ex.kind != "function" or not isinstance(data.get("v"), list):
            return "not yet"
        answer = _Replay(data["v"])
    else:
        answer = answer_data.load(data)
        if isinstance(answer, answer_data.TooLarge):
            return "refused"
        if answer is None:
            return "not attempted"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed), uncapped():
        try:
            answer_key.run(exercise, answer, seed=seed, trial_seed=trial_seed)
        except MemoryError:
            return "refused"
        except Exception:  # noqa: BLE001 - a check never raises; if it does, not credited
            return "not yet"
    status = status_of(printed.getvalue()) or "not yet"
    if status != "correct" and "(MemoryError)" in printed.getvalue():
        return "refused"   # the check ran out of the judge's memory: too large to grade
    return status
