"""The check a notebook's exercise cell calls: the answer against the key, the verdict recorded."""

from __future__ import annotations

from course_kin.classroom.answers import RESULTS, _report


def check_answer(exercise: str, answer) -> bool:
    """Check ``answer`` to the exercise ``exercise`` against the answer key; record the verdict.

    The expected value, tolerance and hint come from :mod:`course_kin.classroom.key`, for the
    student's numbers (:func:`course_kin.classroom.key.seed`).

    >>> check_answer("00-frame-of-T03", 0)
    Correct: T_0_3 expresses frame {3} in frame {0}
    True
    >>> RESULTS["00-frame-of-T03"]
    True
    """
    from course_kin.classroom import key as exercises

    try:
        ok = bool(exercises.run(exercise, answer))
    except KeyError:
        ok = _report(False, exercise, "this exercise is not in the answer key")
    except Exception as exc:  # noqa: BLE001 - a check never raises
        ok = _report(False, exercise, f"could not check ({type(exc).__name__})")
    RESULTS[exercise] = ok
    return ok
