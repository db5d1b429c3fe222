"""Function answers: a student's function called on the key's trials, each result verified.

The check judges what the function returns, never how it computes it: a rule about the way (no
general inverse, say) is advice in the exercise's statement, not something a check could hold
(a student's function can reach any library).

>>> check_function("doubling", lambda x: 2 * x, [((2,), lambda r: "" if r == 4 else "not 4")])
Correct: doubling
True
"""

from __future__ import annotations

from course_kin.classroom.kernel import answers
from course_kin.classroom.kernel.cpu_cap import CheckTimeout, run_capped
from course_kin.classroom.kernel.verdict import report, undecided


def check_function(what: str, function, trials, hint: str = "") -> bool:
    """A student's function, called on fresh inputs: ``trials`` yields ``(args, verify)`` pairs.

    ``verify(result)`` returns ``""`` for a right result or a reason. Each call, and each
    verification, runs within ``answers.TIME_CAP`` seconds of CPU time (``Undecided: ...`` past
    that); an exception in the student's function is a "Not yet" naming it.

    >>> def double(x):
    ...     return 2 * x
    >>> check_function("doubling", double, [((3,), lambda r: "" if r == 6 else "not 6")])
    Correct: doubling
    True
    """
    try:
        if function is None:
            return report(False, what, "no answer yet (the value is None)")
        if not callable(function):
            return report(False, what, f"expected a function (def ...), got "
                          f"{answers.kind_of(function)}", hint)
        for args, verify in trials:
            try:
                result = run_capped(lambda args=args: function(*args), answers.TIME_CAP)
            except CheckTimeout as timeout:
                return undecided(what, timeout, "your function was still running", hint)
            except Exception as exc:  # noqa: BLE001 - the student's error, reported
                return report(False, what, f"the function raised {type(exc).__name__}: "
                              f"{str(exc)[:80]}", hint)
            try:
                reason = run_capped(lambda result=result, verify=verify: verify(result),
                                    answers.TIME_CAP)
            except CheckTimeout as timeout:
                return undecided(what, timeout, "checking what your function returned", hint)
            if reason:
                return report(False, what, reason, hint)
        return report(True, what)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return report(False, what, f"could not run the check ({type(exc).__name__})", hint)
