"""Symbolic answers: an expression or matrix compared with the key's, exactly or at random points.

>>> import sympy as sp
>>> q = sp.Symbol("q", real=True)
>>> check_symbolic("cos^2 + sin^2", sp.cos(q)**2 + sp.sin(q)**2, sp.Integer(1))
Correct: cos^2 + sin^2
True
"""

from __future__ import annotations

import math
import random
import threading

import numpy as np

from course_kin.classroom.kernel.answers import (
    _MAX_DIGITS,
    TIME_CAP,
    _by_name,
    _nesting_ok,
    _report,
    _sympy_size_ok,
    _undecided,
    kind_of,
)
from course_kin.classroom.kernel.cpu_cap import CheckTimeout
from course_kin.classroom.kernel.cpu_cap import run_capped as _run_capped
from course_kin.classroom.kernel.cpu_cap import thread_cpu_clock as _thread_cpu_clock


def _numeric_difference(answer, expected, symbols, points: int = 4) -> float:
    """Largest |answer - expected| at seeded random real points (30 digits), relative to scale."""
    import sympy

    rng = random.Random(20190301)
    worst = 0.0
    for _ in range(points):
        at = {s: sympy.Float(rng.uniform(-2.5, 2.5), 30) for s in symbols}
        a = sympy.Matrix(answer).xreplace(at) if isinstance(answer, sympy.MatrixBase) \
            else sympy.Matrix([answer]).xreplace(at)
        e = sympy.Matrix(expected).xreplace(at) if isinstance(expected, sympy.MatrixBase) \
            else sympy.Matrix([expected]).xreplace(at)
        for x, y in zip(a, e, strict=True):
            vx, vy = complex(sympy.N(x, 30)), complex(sympy.N(y, 30))
            if not (math.isfinite(vx.real) and math.isfinite(vx.imag)):
                return math.inf
            worst = max(worst, abs(vx - vy) / max(1.0, abs(vy)))
    return worst


def check_symbolic(what: str, answer, expected, hint: str = "") -> bool:
    """A sympy expression or matrix equal to ``expected``.

    Compared first at seeded random real values of its symbols (fast, and enough to say
    "Not yet"), then, when those agree, exactly by simplifying the difference, within
    :data:`TIME_CAP` seconds of CPU time for both (agreement at every point is accepted if
    simplifying takes longer). An answer too heavy to evaluate within that time gets
    ``Undecided: ...``, not "Not yet".
    Symbols made without ``real=True`` are matched by name to the course's symbols. A string is
    refused (text is never evaluated).

    >>> import sympy
    >>> q = sympy.Symbol("q", real=True)
    >>> check_symbolic("cos(-q)", sympy.cos(-q), sympy.cos(q))
    Correct: cos(-q)
    True
    >>> check_symbolic("R", np.eye(2), sympy.eye(2)) # doctest: +ELLIPSIS
    Not yet: R: expected a sympy expression or Matrix, got a numpy array of shape (2, 2) (build...
    False
    >>> check_symbolic("cos q", "cos(q)", sympy.cos(q)) # doctest: +ELLIPSIS
    Not yet: cos q: expected a sympy expression, got a string (text is not evaluated: ...
    False
    """
    try:
        ok, detail = _symbolic_verdict(answer, expected)
    except CheckTimeout as timeout:
        return _undecided(what, timeout, "comparing it at random values; simplify it first",
                          hint)
    return _report(ok, what, detail, "" if ok or detail.startswith("no answer yet") else hint)


def symbolic_difference(answer, expected) -> str:
    """``""`` when ``answer`` equals the sympy ``expected`` (as :func:`check_symbolic` decides),
    else the reason. Raises only :class:`~course_kin.classroom.kernel.cpu_cap.CheckTimeout`, when it
    cannot decide within :data:`TIME_CAP` seconds of CPU time; the calling check reports it."""
    ok, detail = _symbolic_verdict(answer, expected)
    return "" if ok else detail


def _symbolic_verdict(answer, expected) -> tuple[bool, str]:
    """``(ok, reason)``; raises :class:`CheckTimeout` when the numeric comparison runs out."""
    try:
        if answer is None:
            return False, ("no answer yet (the value is None)")
        import sympy

        if isinstance(answer, str | bytes):
            return False, ("expected a sympy expression, got a string (text is not "
                           "evaluated: build it from sympy symbols, e.g. sympy.cos(q))")
        if isinstance(answer, bool | np.bool_):
            return False, ("expected a sympy expression, got a bool")
        if isinstance(answer, np.ndarray | np.generic | float | complex):
            return False, (f"expected a sympy expression or Matrix, got {kind_of(answer)} (build "
                           "it from sympy symbols and exact numbers, not floats)")
        if isinstance(answer, int):
            if abs(answer).bit_length() > 3.33 * _MAX_DIGITS:
                return False, ("the answer is an enormous integer")
            answer = sympy.Integer(answer)
        if isinstance(answer, list | tuple) and isinstance(expected, sympy.MatrixBase):
            if not _nesting_ok(answer):
                return False, ("got a list nested too deeply or far too long")
            try:
                answer = sympy.Matrix(answer)
            except Exception as exc:  # noqa: BLE001
                return False, (f"could not read the list as a Matrix "
                               f"({type(exc).__name__})")
        if not isinstance(answer, sympy.Basic | sympy.MatrixBase):
            return False, (f"expected a sympy expression or Matrix, got "
                           f"{kind_of(answer)}")
        if not _sympy_size_ok(answer):
            return False, ("the expression is far too large to compare; simplify "
                           "it first")
        if not isinstance(expected, sympy.Basic | sympy.MatrixBase | str):
            expected = sympy.sympify(expected)   # the key's value (a number), never text
        is_matrix = isinstance(expected, sympy.MatrixBase)
        if is_matrix != isinstance(answer, sympy.MatrixBase):
            want = "a Matrix" if is_matrix else "a single expression, not a Matrix"
            return False, (f"expected {want}")
        if is_matrix and answer.shape != expected.shape:
            return False, (f"expected shape {expected.shape}, got shape "
                           f"{answer.shape}")
        answer, extra, _ = _by_name(answer, expected)
        symbols = sorted(answer.free_symbols | expected.free_symbols, key=lambda s: s.name)
        spent: list = []

        def numeric():
            cpu = _thread_cpu_clock(threading.current_thread())
            try:
                return _numeric_difference(answer, expected, symbols)
            finally:
                spent.append(cpu())
        gap = _run_capped(numeric, TIME_CAP)   # CheckTimeout goes to the calling check
        if not gap <= 1e-20:
            more = (" (it has symbols the expected answer does not: " + ", ".join(extra) + ")"
                    if extra else "")
            return False, ("the difference is not 0 at random values of the symbols" + more)
        left = TIME_CAP - (spent[0] if spent else 0.0)   # CPU seconds, not the wall clock
        try:
            def exact():
                diff = sympy.simplify(answer - expected)
                return diff.is_zero_matrix if is_matrix else diff == 0
            zero = _run_capped(exact, max(0.5, left))
        except CheckTimeout:
            zero = True   # equal at every random point, to 30 digits: accepted
        if zero is False:
            return False, ("the difference does not simplify to 0")
        return True, ""
    except CheckTimeout:
        raise
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return False, (f"could not compare ({type(exc).__name__})")
