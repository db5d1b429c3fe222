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

from course_kin.classroom.kernel.cpu_cap import CheckTimeout
from course_kin.classroom.kernel.cpu_cap import run_capped as _run_capped

#: Seconds of CPU time a step of a check (a symbolic comparison, a call of the student's
#: function, a verifier) may use before the check gives up, saying it could not decide.
TIME_CAP = 3.0
#: exercise id -> True/False: the last verdict of :func:`check_answer` for it in this kernel.
RESULTS: dict[str, bool] = {}

_MAX_NODES = 200_000      # sympy nodes (or list items) a check is willing to look at
_MAX_DEPTH = 64           # nesting of lists, and of sympy expressions
_MAX_DIGITS = 2_000       # an exact integer with more digits than this is not a course answer


def _say(verdict: str, what: str, detail: str = "", hint: str = "") -> None:
    """Print one verdict line: ``<verdict>: <what>[: <detail>][. Hint: <hint>]``."""
    print(f"{verdict}: {what}" + (f": {detail}" if detail else "")
          + (f". Hint: {hint}" if hint else ""))


def _report(ok: bool, what: str, detail: str = "", hint: str = "") -> bool:
    """Print the one line of a verdict, ``Correct: ...`` or ``Not yet: ...``; return ``ok``."""
    if ok:
        _say("Correct", what)
    else:
        _say("Not yet", what, detail, hint)
    return ok


def _undecided(what: str, timeout: CheckTimeout, context: str = "", hint: str = "") -> bool:
    """Print the line of a check that ran out of time, ``Undecided: ...``; return False.

    Not a "Not yet": the answer may be right, the check could not tell in time.
    """
    _say("Undecided", what, f"{timeout}" + (f" ({context})" if context else ""), hint)
    return False


def kind_of(answer) -> str:
    """A few words naming the type of ``answer`` for a message."""
    if isinstance(answer, bool | np.bool_):
        return "a bool"
    if isinstance(answer, str):
        return "a string"
    if isinstance(answer, np.ndarray):
        return f"a numpy array of shape {answer.shape}"
    return f"a {type(answer).__name__}"


def _bounded(root, children, node_ok) -> bool:
    """True when the tree under ``root`` (``children(node)``: its children) is at most
    _MAX_DEPTH deep and _MAX_NODES large and ``node_ok`` holds at every node: a walk with its
    own stack (no recursion limit to hit) that stops at the first node past a bound."""
    stack, seen = [(root, 0)], 0
    while stack:
        node, depth = stack.pop()
        seen += 1
        if depth > _MAX_DEPTH or seen > _MAX_NODES or not node_ok(node):
            return False
        stack.extend((x, depth + 1) for x in children(node))
    return True


def _nesting_ok(answer) -> bool:
    """True when ``answer`` (lists, tuples, sets, dicts) is at most _MAX_DEPTH deep and not huge."""
    def children(item):
        if isinstance(item, list | tuple | set | frozenset):
            return item
        return item.values() if isinstance(item, dict) else ()

    return _bounded(answer, children, lambda item: True)


def _sympy_size_ok(expr) -> bool:
    """True when a sympy object is small enough to compare: node count, depth and digits bounded."""
    import sympy

    def node_ok(node):
        if isinstance(node, sympy.Integer) and abs(int(node)).bit_length() > 3.33 * _MAX_DIGITS:
            return False
        if isinstance(node, sympy.Rational) and not isinstance(node, sympy.Integer):
            if max(abs(node.p), node.q).bit_length() > 3.33 * _MAX_DIGITS:
                return False
        if isinstance(node, sympy.Pow) and node.exp.is_Number and abs(node.exp) > 10_000:
            return False
        # factorial(10**7) and its kind
        return not (isinstance(node, sympy.Basic) and not isinstance(node, sympy.MatrixBase)
                    and node.is_Function
                    and any(a.is_Number and abs(a) > 10_000 for a in node.args))

    def children(node):
        if isinstance(node, sympy.MatrixBase):
            return node
        return node.args if isinstance(node, sympy.Basic) else ()

    return _bounded(expr, children, node_ok)


def _real_number(x) -> bool:
    if isinstance(x, bool | np.bool_ | str | bytes):
        return False
    if isinstance(x, numbers.Real | np.integer | np.floating):
        return True
    try:
        import sympy
    except ImportError:  # pragma: no cover
        return False
    return isinstance(x, sympy.Basic) and bool(x.is_number) and x.is_real is True


def _as_real_array(answer):
    """``(array, None)`` for real numbers of any nesting, or ``(None, reason)``."""
    if isinstance(answer, bool | np.bool_):
        return None, "expected a number, got a bool (True/False are not numbers)"
    if isinstance(answer, str | bytes):
        return None, "expected a number, got a string (write the number itself, without quotes)"
    if isinstance(answer, complex | np.complexfloating):
        return None, "expected a real number, got a complex number"
    if isinstance(answer, dict | set | frozenset):
        return None, f"expected a number or an array, got {kind_of(answer)}"
    if not _nesting_ok(answer):
        return None, "expected numbers, got a list nested too deeply or far too long"
    try:
        import sympy
        if isinstance(answer, sympy.MatrixBase):
            if not _sympy_size_ok(answer):
                return None, "expected numbers, got an expression far too large"
            answer = [[answer[i, j] for j in range(answer.cols)] for i in range(answer.rows)]
        elif isinstance(answer, sympy.Basic):
            if not _sympy_size_ok(answer):
                return None, "expected numbers, got an expression far too large"
    except ImportError:  # pragma: no cover
        pass
    try:
        raw = np.asarray(answer, dtype=object)
    except Exception as exc:  # noqa: BLE001 - any failure is a "Not yet", never a traceback
        return None, f"expected numbers, could not read the answer ({type(exc).__name__})"
    if raw.dtype != object:  # pragma: no cover - dtype=object always gives object
        raw = raw.astype(object)
    flat = raw.reshape(-1)
    for x in flat:
        if isinstance(x, bool | np.bool_):
            return None, "expected numbers, got a bool (True/False are not numbers)"
        if isinstance(x, complex | np.complexfloating):
            return None, "expected real numbers, got a complex number"
        if isinstance(x, str | bytes):
            return None, "expected numbers, got a string (write numbers, without quotes)"
        if not _real_number(x):
            return None, f"expected numbers, could not read the answer (an entry is {kind_of(x)})"
    try:
        values = np.array([float(x) for x in flat], dtype=float).reshape(raw.shape)
    except (OverflowError, TypeError, ValueError) as exc:
        return None, f"expected numbers, could not read the answer ({type(exc).__name__})"
    return values, None


def check_close(what: str, answer, expected, tol: float = 1e-9, hint: str = "") -> bool:
    """Numbers, vectors or matrices equal to ``expected`` within ``tol`` (absolute).

    Refused with a hint, never raised on: None, bools, strings, complex numbers, symbols, a
    wrong shape, NaN, numbers too large for a float, lists nested too deeply.
    """
    try:
        if answer is None:
            return _report(False, what, "no answer yet (the value is None)")
        a, why = _as_real_array(answer)
        if why:
            return _report(False, what, why, hint)
        e = np.asarray(_as_real_array(expected)[0], dtype=float)
        if a.shape != e.shape:
            shape = "a single number" if e.shape == () else f"shape {e.shape}"
            return _report(False, what, f"expected {shape}, got shape {a.shape}", hint)
        if not np.all(np.isfinite(a)):
            return _report(False, what, "the answer contains NaN or infinity", hint)
        diff = float(np.max(np.abs(a - e))) if a.size else 0.0
        if diff <= tol:
            return _report(True, what)
        return _report(False, what, f"largest difference {diff:.3g} (tolerance {tol:g})", hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return _report(False, what, f"could not read the answer ({type(exc).__name__})", hint)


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
            return _report(False, what, "no answer yet (the value is None)")
        try:
            reason = _run_capped(lambda: verify(answer), TIME_CAP)
        except CheckTimeout as timeout:
            return _undecided(what, timeout, "checking your answer", hint)
        return _report(not reason, what, reason, hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return _report(False, what, f"could not read the answer ({type(exc).__name__})", hint)


def _by_name(answer, expected):
    """Replace the answer's symbols by the expected's symbols of the same name (real=True etc.)."""
    import sympy

    ours = {s.name: s for s in getattr(expected, "free_symbols", set())}
    theirs = getattr(answer, "free_symbols", set())
    swap = {s: ours[s.name] for s in theirs if s.name in ours and s != ours[s.name]}
    extra = sorted(s.name for s in theirs if s.name not in ours)
    if swap:
        answer = answer.xreplace(swap)
    return answer, extra, sympy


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
    try:
        import sympy
        if isinstance(e, sympy.Symbol):
            return isinstance(a, sympy.Symbol) and a.name == e.name
        if isinstance(e, sympy.Basic):
            return isinstance(a, sympy.Basic) and a == e
    except ImportError:  # pragma: no cover
        pass
    return type(a) is type(e) and a == e


def _key(x):
    try:
        import sympy
        if isinstance(x, sympy.Symbol):
            return ("symbol", x.name)
    except ImportError:  # pragma: no cover
        pass
    if isinstance(x, bool | np.bool_):
        return ("bool", bool(x))
    if isinstance(x, numbers.Integral | np.integer):
        return ("int", int(x))
    if isinstance(x, float | np.floating) and math.isfinite(x) and float(x).is_integer():
        return ("int", int(x))
    return ("other", repr(x)[:200])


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
            return _report(False, what, "no answer yet (the value is None)")
        if isinstance(expected, set | frozenset):
            if isinstance(answer, str | bytes | dict) or not hasattr(answer, "__iter__"):
                return _report(False, what, f"expected a collection (a set), got "
                               f"{kind_of(answer)}", hint)
            if not _nesting_ok(answer):
                return _report(False, what, "the collection is nested too deeply or too long",
                               hint)
            items = list(np.asarray(answer).reshape(-1)) if isinstance(answer, np.ndarray) \
                else list(answer)
            got = {_key(x) for x in items}
            if got == {_key(x) for x in expected} and len(got) == len(expected):
                return _report(True, what)
            return _report(False, what, f"got {len(got)} distinct items, not the right ones",
                           hint)
        if isinstance(expected, tuple):
            if isinstance(answer, str | bytes | dict | set | frozenset) \
                    or not hasattr(answer, "__len__"):
                return _report(False, what, f"expected a tuple, got {kind_of(answer)}", hint)
            items = list(np.asarray(answer).reshape(-1)) if isinstance(answer, np.ndarray) \
                else list(answer)
            if len(items) != len(expected):
                return _report(False, what, f"expected {len(expected)} items, got {len(items)}",
                               hint)
            if all(_same_item(a, e) for a, e in zip(items, expected, strict=True)):
                return _report(True, what)
            return _report(False, what, "not these items (or not in this order)", hint)
        if isinstance(expected, numbers.Integral) and not isinstance(expected, bool):
            if isinstance(answer, bool | np.bool_):
                return _report(False, what, "expected an integer, got a bool (True/False are "
                               "not numbers)", hint)
            if not isinstance(answer, numbers.Integral | np.integer | float | np.floating):
                return _report(False, what, f"expected an integer, got {kind_of(answer)}", hint)
        if isinstance(expected, str) and not isinstance(answer, str):
            return _report(False, what, f"expected a string, got {kind_of(answer)}", hint)
        if _same_item(answer, expected):
            return _report(True, what)
        shown = repr(answer)
        shown = shown if len(shown) <= 40 else shown[:37] + "..."
        return _report(False, what, f"got {shown}", hint)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return _report(False, what, f"could not read the answer ({type(exc).__name__})", hint)
