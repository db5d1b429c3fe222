"""Checks for the exercises: friendly feedback for a student, a fixed line for the test suite.

Each check prints one line, ``Correct: ...`` or ``Not yet: ...`` with a hint, and returns True
or False. It never raises on a wrong answer (a student should read a hint, not a traceback); the
notebooks store the ``Correct`` line from the reference solution, so strict nbval fails if a
solution or the package ever changes the answer.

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
"""

from __future__ import annotations

import numpy as np
import sympy


def _report(ok: bool, what: str, detail: str = "", hint: str = "") -> bool:
    if ok:
        print(f"Correct: {what}")
    else:
        text = f"Not yet: {what}"
        if detail:
            text += f": {detail}"
        if hint:
            text += f". Hint: {hint}"
        print(text)
    return ok


def check_close(what: str, answer, expected, tol: float = 1e-9, hint: str = "") -> bool:
    """Numbers, vectors or matrices equal to ``expected`` within ``tol`` (absolute)."""
    if answer is None:
        return _report(False, what, "no answer yet (the value is None)")
    try:
        a = np.asarray(sympy.Matrix(answer).evalf() if isinstance(answer, sympy.MatrixBase)
                       else answer, dtype=float)
        e = np.asarray(sympy.Matrix(expected).evalf() if isinstance(expected, sympy.MatrixBase)
                       else expected, dtype=float)
    except (TypeError, ValueError) as exc:
        return _report(False, what, f"expected numbers, could not read the answer ({exc})", hint)
    if a.shape != e.shape:
        return _report(False, what, f"expected shape {e.shape}, got shape {a.shape}", hint)
    if not np.all(np.isfinite(a)):
        return _report(False, what, "the answer contains NaN or infinity", hint)
    diff = float(np.max(np.abs(a - e))) if a.size else 0.0
    if diff <= tol:
        return _report(True, what)
    return _report(False, what, f"largest difference {diff:.3g} (tolerance {tol:g})", hint)


def check_symbolic(what: str, answer, expected, hint: str = "") -> bool:
    """A sympy expression or matrix equal to ``expected`` (their difference simplifies to 0).

    >>> q = sympy.Symbol("q", real=True)
    >>> check_symbolic("cos(-q)", sympy.cos(-q), sympy.cos(q))
    Correct: cos(-q)
    True
    >>> check_symbolic("R", np.eye(3), sympy.eye(3), hint="use sympy.pi")
    Not yet: R: expected a sympy expression or Matrix, got a numpy array. Hint: use sympy.pi
    False
    """
    if answer is None:
        return _report(False, what, "no answer yet (the value is None)")
    if isinstance(answer, np.ndarray | np.generic | float):
        kind = "a numpy array" if isinstance(answer, np.ndarray) else "a float"
        return _report(False, what, f"expected a sympy expression or Matrix, got {kind}",
                       hint or "build it from sympy symbols and exact numbers, not floats")
    try:
        diff = sympy.simplify(sympy.sympify(answer) - sympy.sympify(expected))
    except (TypeError, ValueError, sympy.SympifyError, sympy.ShapeError) as exc:
        return _report(False, what, f"could not compare ({exc})", hint)
    zero = diff.is_zero_matrix if isinstance(diff, sympy.MatrixBase) else diff == 0
    if zero:
        return _report(True, what)
    return _report(False, what, "the difference does not simplify to 0", hint)


def check_equal(what: str, answer, expected, hint: str = "") -> bool:
    """An exact answer: a choice, a name, an integer, a set of symbols."""
    if answer is None:
        return _report(False, what, "no answer yet (the value is None)")
    if answer == expected:
        return _report(True, what)
    return _report(False, what, f"got {answer!r}", hint)
