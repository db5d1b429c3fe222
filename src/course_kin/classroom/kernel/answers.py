"""Checks for the exercises: friendly feedback for a student, a fixed line for the test suite.

Each check prints one line, ``Correct: ...`` or ``Not yet: ...`` with a hint, and returns True
or False. It never raises, whatever the answer (a student should read a hint, not a traceback),
and never evaluates text. Its slow steps (a symbolic comparison, a call of the student's function,
a verifier) each get :data:`TIME_CAP` seconds of *CPU time*, so a loaded machine gives the same
verdicts, only later; a check that runs out prints ``Undecided: ... could not decide within 3 s of
CPU time`` (and returns False), since the answer may be right. The notebooks store the
``Correct`` line from the reference solution, so strict nbval fails if a solution or the package
ever changes the answer.

The notebooks call :func:`check_answer` with an exercise id: the expected value comes from the
answer key (:mod:`course_kin.classroom.key`), never from the cell, and the verdict is recorded in
:data:`RESULTS` (read by :mod:`course_kin.classroom.grader.grading`).

>>> import numpy as np
>>> check_close("the identity", np.eye(2), np.eye(2))
Correct: the identity
True
>>> check_close("the identity", np.zeros((2, 2)), np.eye(2), hint="the diagonal is 1")
Not yet: the identity: largest difference 1 (tolerance 1e-09). Hint: the diagonal is 1
False
>>> check_close("x", None, 1.0)
Not yet: x: no answer yet (the value is None)
False
>>> check_close("x", True, 1.0)
Not yet: x: expected a number, got a bool (True/False are not numbers)
False
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from course_kin._validate import loaded_sympy
from course_kin.classroom.kernel.bounds import nesting_ok, sympy_size_ok
from course_kin.classroom.kernel.cpu_cap import CheckTimeout, run_capped
from course_kin.classroom.kernel.verdict import report, undecided

#: Seconds of CPU time a step of a check (a symbolic comparison, a call of the student's
#: function, a verifier) may use before the check gives up, saying it could not decide.
TIME_CAP = 3.0
#: exercise id -> True/False: the last verdict of :func:`check_answer` for it in this kernel.
RESULTS: dict[str, bool] = {}


def kind_of(answer) -> str:
    """A few words naming the type of ``answer`` for a message."""
    if isinstance(answer, bool | np.bool_):
        return "a bool"
    if isinstance(answer, str):
        return "a string"
    if isinstance(answer, np.ndarray):
        return f"a numpy array of shape {answer.shape}"
    return f"a {type(answer).__name__}"


def _real_number(x) -> bool:
    if isinstance(x, bool | np.bool_ | str | bytes):
        return False
    if isinstance(x, numbers.Real | np.integer | np.floating):
        return True
    sympy = loaded_sympy()
    return sympy is not None and isinstance(x, sympy.Basic) and bool(x.is_number) \
        and x.is_real is True


def _whole_refusal(answer) -> str:
    """Why ``answer`` as a whole cannot be numbers ("" when it may be)."""
    if isinstance(answer, bool | np.bool_):
        return "expected a number, got a bool (True/False are not numbers)"
    if isinstance(answer, str | bytes):
        return "expected a number, got a string (write the number itself, without quotes)"
    if isinstance(answer, complex | np.complexfloating):
        return "expected a real number, got a complex number"
    if isinstance(answer, dict | set | frozenset):
        return f"expected a number or an array, got {kind_of(answer)}"
    if not nesting_ok(answer):
        return "expected numbers, got a list nested too deeply or far too long"
    return ""


def _entry_refusal(x) -> str:
    """Why the entry ``x`` of an answer is not a real number ("" when it is)."""
    if isinstance(x, bool | np.bool_):
        return "expected numbers, got a bool (True/False are not numbers)"
    if isinstance(x, complex | np.complexfloating):
        return "expected real numbers, got a complex number"
    if isinstance(x, str | bytes):
        return "expected numbers, got a string (write numbers, without quotes)"
    if not _real_number(x):
        return f"expected numbers, could not read the answer (an entry is {kind_of(x)})"
    return ""


def _sympy_entries(answer):
    """A sympy Matrix as nested lists of its entries (other answers as they are); ValueError
    when a sympy answer is too large to read."""
    sympy = loaded_sympy()
    if sympy is None:
        return answer
    if isinstance(answer, sympy.MatrixBase | sympy.Basic) and not sympy_size_ok(answer):
        raise ValueError("expected numbers, got an expression far too large")
    if isinstance(answer, sympy.MatrixBase):
        return [[answer[i, j] for j in range(answer.cols)] for i in range(answer.rows)]
    return answer


def _as_real_array(answer):
    """``(array, None)`` for real numbers of any nesting, or ``(None, reason)``."""
    why = _whole_refusal(answer)
    if why:
        return None, why
    try:
        raw = np.asarray(_sympy_entries(answer), dtype=object)
    except ValueError as exc:
        if str(exc).startswith("expected numbers"):
            return None, str(exc)
        return None, f"expected numbers, could not read the answer ({type(exc).__name__})"
    except Exception as exc:  # noqa: BLE001 - any failure is a "Not yet", never a traceback
        return None, f"expected numbers, could not read the answer ({type(exc).__name__})"
    flat = raw.reshape(-1)
    for x in flat:
        why = _entry_refusal(x)
        if why:
            return None, why
    try:
        values = np.array([float(x) for x in flat], dtype=float).reshape(raw.shape)
    except (OverflowError, TypeError, ValueError) as exc:
        return None, f"expected numbers, could not read the answer ({type(exc).__name__})"
    return values, None


#: An answer this many times the rounding of the digits asked is "close: give more digits".
CLOSE_FACTOR = 20.0


def rounding_tolerance(expected, digits: int | None) -> float:
    """Half a unit of the last of ``digits`` significant digits of ``expected``'s largest entry
    (0 when no digits are asked): what rounding a hand computation to those digits leaves.

    >>> rounding_tolerance(0.12909944, 4)
    5e-05
    >>> rounding_tolerance([0.0, 595.0], 3)
    0.5
    """
    if not digits:
        return 0.0
    size = float(np.max(np.abs(np.asarray(expected, dtype=float)))) or 1.0
    return 0.5 * 10.0 ** (math.floor(math.log10(size)) - digits + 1)


def check_close(what: str, answer, expected, tol: float = 1e-9, hint: str = "",
                digits: int | None = None, mistakes=()) -> bool:
    """Numbers, vectors or matrices equal to ``expected`` within ``tol`` (absolute), or within
    the rounding of the ``digits`` significant digits the statement asks for (a hand
    computation), with a little margin for the rounding of intermediate steps.

    ``mistakes``: ``(value, words)`` pairs, the results of the typical mistakes; an answer that
    matches one gets its words, not the generic ``hint``. An answer within
    :data:`CLOSE_FACTOR` times the rounding tolerance (or 0.5 % of the answer) gets "close: give
    more digits".
    Refused with a hint, never raised on: None, bools, strings, complex numbers, symbols, a
    wrong shape, NaN, numbers too large for a float, lists nested too deeply.
    """
    try:
        if answer is None:
            return report(False, what, "no answer yet (the value is None)")
        a, why = _as_real_array(answer)
        if why:
            return report(False, what, why, hint)
        e = np.asarray(_as_real_array(expected)[0], dtype=float)
        if a.shape != e.shape:
            shape = "a single number" if e.shape == () else f"shape {e.shape}"
            return report(False, what, f"expected {shape}, got shape {a.shape}", hint)
        if not np.all(np.isfinite(a)):
            return report(False, what, "the answer contains NaN or infinity", hint)
        diff = float(np.max(np.abs(a - e))) if a.size else 0.0
        by_hand = 1.2 * rounding_tolerance(e, digits)
        if diff <= max(tol, by_hand):
            return report(True, what)
        for value, words in mistakes:
            v = np.asarray(value, dtype=float)
            if v.shape == a.shape and float(np.max(np.abs(a - v))) <= max(tol, by_hand):
                return report(False, what, words)
        size = float(np.max(np.abs(e))) if e.size else 0.0
        if digits and diff <= max(CLOSE_FACTOR * by_hand, 0.005 * size):
            return report(False, what, f"close: give more digits ({digits} significant "
                                        f"digits are asked; off by {diff:.2g})")
        return report(False, what, f"largest difference {diff:.3g} (tolerance "
                                    f"{max(tol, by_hand):g})", hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return report(False, what, f"could not read the answer ({type(exc).__name__})", hint)


def real_scalar(answer) -> tuple[float | None, str]:
    """``(value, "")`` for one real number, else ``(None, reason)``; never raises."""
    if answer is None:
        return None, "no answer yet (the value is None)"
    a, why = _as_real_array(answer)
    if why:
        return None, why
    if a.shape != ():
        return None, f"expected a single number, got shape {a.shape}"
    if not np.isfinite(a):
        return None, "the answer is NaN or infinity"
    return float(a), ""


def close_difference(answer, shape: tuple) -> str:
    """``""`` when ``answer`` reads as finite real numbers of ``shape``, else the reason."""
    a, why = _as_real_array(answer)
    if why:
        return why
    if a.shape != tuple(shape):
        return f"expected shape {tuple(shape)}, got shape {a.shape}"
    if not np.all(np.isfinite(a)):
        return "the result contains NaN or infinity"
    return ""


def check_verify(what: str, answer, verify, hint: str = "") -> bool:
    """An answer accepted by ``verify(answer)`` (``""`` if right, else the reason).

    For exercises with many right answers (a pose where something vanishes, within a tolerance).
    """
    try:
        if answer is None:
            return report(False, what, "no answer yet (the value is None)")
        try:
            reason = run_capped(lambda: verify(answer), TIME_CAP)
        except CheckTimeout as timeout:
            return undecided(what, timeout, "checking your answer", hint)
        return report(not reason, what, reason, hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return report(False, what, f"could not read the answer ({type(exc).__name__})", hint)


def _same_item(a, e) -> bool:
    """One item of an exact answer: ints (not bools), strings, sympy symbols by name."""
    if isinstance(e, bool) or isinstance(a, bool | np.bool_):
        return isinstance(a, bool | np.bool_) and isinstance(e, bool) and bool(a) == e
    if isinstance(e, str):
        return isinstance(a, str) and a.strip() == e
    if isinstance(e, numbers.Integral):
        if isinstance(a, numbers.Integral | np.integer):
            return int(a) == int(e)
        if isinstance(a, float | np.floating) and math.isfinite(a):
            return float(a) == float(e)
        return False
    sympy = loaded_sympy()
    if sympy is not None:
        if isinstance(e, sympy.Symbol):
            return isinstance(a, sympy.Symbol) and a.name == e.name
        if isinstance(e, sympy.Basic):
            return isinstance(a, sympy.Basic) and a == e
    return type(a) is type(e) and a == e


def _key(x):
    sympy = loaded_sympy()
    if sympy is not None and isinstance(x, sympy.Symbol):
        return ("symbol", x.name)
    if isinstance(x, bool | np.bool_):
        return ("bool", bool(x))
    if isinstance(x, str):   # numpy's str_ too
        return ("str", str.__str__(x))
    if isinstance(x, numbers.Integral | np.integer):
        return ("int", int(x))
    if isinstance(x, float | np.floating) and math.isfinite(x) and float(x).is_integer():
        return ("int", int(x))
    return ("other", repr(x)[:200])


def _items(answer) -> list:
    return list(np.asarray(answer).reshape(-1)) if isinstance(answer, np.ndarray) else list(answer)


def _equal_set(what: str, answer, expected, hint: str) -> bool:
    """A set given as any iterable (list, tuple, array), in any order."""
    if isinstance(answer, str | bytes | dict) or not hasattr(answer, "__iter__"):
        return report(False, what, f"expected a collection (a set), got {kind_of(answer)}", hint)
    if not nesting_ok(answer):
        return report(False, what, "the collection is nested too deeply or too long", hint)
    got = {_key(x) for x in _items(answer)}
    if got == {_key(x) for x in expected} and len(got) == len(expected):
        return report(True, what)
    return report(False, what, f"got {len(got)} distinct items, not the right ones", hint)


def _equal_tuple(what: str, answer, expected: tuple, hint: str) -> bool:
    """A tuple given as any sequence of the right length, item by item."""
    if isinstance(answer, str | bytes | dict | set | frozenset) or not hasattr(answer, "__len__"):
        return report(False, what, f"expected a tuple, got {kind_of(answer)}", hint)
    items = _items(answer)
    if len(items) != len(expected):
        return report(False, what, f"expected {len(expected)} items, got {len(items)}", hint)
    if all(_same_item(a, e) for a, e in zip(items, expected, strict=True)):
        return report(True, what)
    return report(False, what, "not these items (or not in this order)", hint)


def _type_refusal(answer, expected) -> str:
    """Why ``answer`` cannot be the integer or string ``expected`` ("" when it may be)."""
    if isinstance(expected, numbers.Integral) and not isinstance(expected, bool):
        if isinstance(answer, bool | np.bool_):
            return "expected an integer, got a bool (True/False are not numbers)"
        if not isinstance(answer, numbers.Integral | np.integer | float | np.floating):
            return f"expected an integer, got {kind_of(answer)}"
    if isinstance(expected, str) and not isinstance(answer, str):
        return f"expected a string, got {kind_of(answer)}"
    return ""


def check_equal(what: str, answer, expected, hint: str = "") -> bool:
    """An exact answer: a choice, a name, an integer, a set or a tuple.

    A set may be given as any iterable (list, tuple, array), in any order; a tuple as any
    sequence of the right length; symbols are compared by name; True/False are not integers.

    >>> check_equal("axes", [4, 2, 3], {2, 3, 4})
    Correct: axes
    True
    >>> check_equal("frame", False, 0)
    Not yet: frame: expected an integer, got a bool (True/False are not numbers)
    False
    """
    try:
        if answer is None:
            return report(False, what, "no answer yet (the value is None)")
        if isinstance(expected, set | frozenset):
            return _equal_set(what, answer, expected, hint)
        if isinstance(expected, tuple):
            return _equal_tuple(what, answer, expected, hint)
        why = _type_refusal(answer, expected)
        if why:
            return report(False, what, why, hint)
        if _same_item(answer, expected):
            return report(True, what)
        shown = repr(answer)
        shown = shown if len(shown) <= 40 else shown[:37] + "..."
        return report(False, what, f"got {shown}", hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return report(False, what, f"could not read the answer ({type(exc).__name__})", hint)
