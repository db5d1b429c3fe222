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

from course_kin.classroom.kernel import answers
from course_kin.classroom.kernel.bounds import MAX_BITS, nesting_ok, sympy_size_ok
from course_kin.classroom.kernel.cpu_cap import CheckTimeout, run_capped, thread_cpu_clock
from course_kin.classroom.kernel.verdict import report, undecided


def _by_name(answer, expected):
    """Replace the answer's symbols by the expected's symbols of the same name (real=True etc.)."""
    ours = {s.name: s for s in getattr(expected, "free_symbols", set())}
    theirs = getattr(answer, "free_symbols", set())
    swap = {s: ours[s.name] for s in theirs if s.name in ours and s != ours[s.name]}
    extra = sorted(s.name for s in theirs if s.name not in ours)
    if swap:
        answer = answer.xreplace(swap)
    return answer, extra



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


def _matches(answer, value) -> bool:
    """``answer`` (sympy) numerically equal to ``value`` (numbers): a typical mistake's result."""
    import sympy

    try:
        if isinstance(answer, sympy.MatrixBase):
            a = np.array(answer.evalf(), dtype=float)
        else:
            a = np.array(float(sympy.N(answer)))
        v = np.asarray(value, dtype=float)
        return a.shape == v.shape and float(np.max(np.abs(a - v))) < 1e-9
    except (TypeError, ValueError, AttributeError):
        return False


def check_symbolic(what: str, answer, expected, hint: str = "", mistakes=()) -> bool:
    """A sympy expression or matrix equal to ``expected``.

    Compared first at seeded random real values of its symbols (fast, and enough to say
    "Not yet"), then, when those agree, exactly by simplifying the difference, within
    :data:`~course_kin.classroom.kernel.answers.TIME_CAP` seconds of CPU time for both. An answer
    too heavy to evaluate, or whose difference does not simplify, within that time gets
    ``Undecided: ...``, never "Correct" nor "Not yet": agreement at a few points is no proof.
    Symbols made without ``real=True`` are matched by name to the course's symbols. A string is
    refused (text is never evaluated). ``mistakes``: ``(value, words)`` pairs; a wrong answer
    numerically equal to a value gets its words instead of ``hint``.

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
        return undecided(what, timeout, getattr(timeout, "context", ""), hint)
    if not ok:
        for value, words in mistakes:
            if _matches(answer, value):
                return report(False, what, words)
    return report(ok, what, detail, "" if ok or detail.startswith("no answer yet") else hint)


def symbolic_difference(answer, expected) -> str:
    """``""`` when ``answer`` equals the sympy ``expected`` (as :func:`check_symbolic` decides),
    else the reason. Raises only :class:`~course_kin.classroom.kernel.cpu_cap.CheckTimeout`, when
    it cannot decide within ``answers.TIME_CAP`` seconds of CPU time; the calling check reports
    it."""
    ok, detail = _symbolic_verdict(answer, expected)
    return "" if ok else detail


#: Operations (``sympy.count_ops``) an entry of a simplified answer may have beyond the key's.
SIMPLE_MARGIN = 2


def simplified_difference(answer, expected, margin: int = SIMPLE_MARGIN) -> str:
    """``""`` when ``answer`` equals ``expected`` *and* is simplified, else the reason.

    Simplified means: no entry has more than ``margin`` operations (``sympy.count_ops``) beyond
    the same entry of ``expected``, which is written in its simplest form. So ``cos(u + v)``,
    ``cos(v + u)`` or ``2*cos(u)**2 - 1`` for ``cos(2*u)`` pass, while the unexpanded product
    ``cos(u)*cos(v) - sin(u)*sin(v)`` (7 operations against 2) is "right, but not simplified".
    Equality is decided at random points first, then the operations are counted, so an
    unsimplified answer is never simplified here (that is slow); only a small enough one is
    compared exactly.

    >>> import sympy
    >>> u, v = sympy.symbols("u v", real=True)
    >>> simplified_difference(sympy.Matrix([sympy.cos(v + u)]), sympy.Matrix([sympy.cos(u + v)]))
    ''
    >>> simplified_difference(sympy.Matrix([sympy.cos(u) * sympy.cos(v) - sympy.sin(u) *
    ...     sympy.sin(v)]), sympy.Matrix([sympy.cos(u + v)]))  # doctest: +ELLIPSIS
    'right, but not simplified: entry [0, 0] is -sin(u)*sin(v) + cos(u)*cos(v) (7 operations...'
    >>> simplified_difference(sympy.Matrix([sympy.sin(u + v)]), sympy.Matrix([sympy.cos(u + v)]))
    'the difference is not 0 at random values of the symbols'
    """
    ok, detail = _symbolic_verdict(answer, expected, margin)
    return "" if ok else detail


def _not_simple(answer, expected, margin: int) -> str:
    """The first entry of ``answer`` with more than ``margin`` operations beyond ``expected``'s,
    described; ``""`` when there is none. Counting is cheap: nothing is simplified."""
    import sympy

    a = answer if isinstance(answer, sympy.MatrixBase) else sympy.Matrix([answer])
    e = expected if isinstance(expected, sympy.MatrixBase) else sympy.Matrix([expected])
    for i in range(e.rows):
        for j in range(e.cols):
            got, want = sympy.count_ops(a[i, j]), sympy.count_ops(e[i, j])
            if got > want + margin:
                shown = str(a[i, j])
                shown = shown if len(shown) <= 60 else shown[:57] + "..."
                return (f"right, but not simplified: entry [{i}, {j}] is {shown} ({got} "
                        f"operations; its simplest form has {want})")
    return ""


def _as_sympy(answer, expected):
    """``(the answer as a sympy object, "")`` or ``(None, why it cannot be compared)``."""
    import sympy

    if isinstance(answer, str | bytes):
        return None, ("expected a sympy expression, got a string (text is not evaluated: build "
                      "it from sympy symbols, e.g. sympy.cos(q))")
    if isinstance(answer, bool | np.bool_):
        return None, "expected a sympy expression, got a bool"
    if isinstance(answer, np.ndarray | np.generic | float | complex):
        return None, (f"expected a sympy expression or Matrix, got {answers.kind_of(answer)} "
                      "(build it from sympy symbols and exact numbers, not floats)")
    if isinstance(answer, int):
        if abs(answer).bit_length() > MAX_BITS:
            return None, "the answer is an enormous integer"
        answer = sympy.Integer(answer)
    if isinstance(answer, list | tuple) and isinstance(expected, sympy.MatrixBase):
        if not nesting_ok(answer):
            return None, "got a list nested too deeply or far too long"
        try:
            answer = sympy.Matrix(answer)
        except Exception as exc:  # noqa: BLE001
            return None, f"could not read the list as a Matrix ({type(exc).__name__})"
    if not isinstance(answer, sympy.Basic | sympy.MatrixBase):
        return None, f"expected a sympy expression or Matrix, got {answers.kind_of(answer)}"
    if not sympy_size_ok(answer):
        return None, "the expression is far too large to compare; simplify it first"
    return answer, ""


def _shape_refusal(answer, expected) -> str:
    import sympy

    is_matrix = isinstance(expected, sympy.MatrixBase)
    if is_matrix != isinstance(answer, sympy.MatrixBase):
        return "expected a Matrix" if is_matrix else "expected a single expression, not a Matrix"
    if is_matrix and answer.shape != expected.shape:
        return f"expected shape {expected.shape}, got shape {answer.shape}"
    return ""


def _capped(job, cap: float, context: str):
    """``run_capped(job, cap)``, its timeout saying which step ran out (``context``)."""
    try:
        return run_capped(job, cap)
    except CheckTimeout as timeout:
        timeout.context = context
        raise


def _compare(answer, expected, extra, margin: int | None = None) -> tuple[bool, str]:
    """Equal at random points (30 digits), then (with ``margin``) simplified enough, then
    exactly; raises :class:`CheckTimeout` when
    either step runs out of CPU time (the two share :data:`answers.TIME_CAP`)."""
    import sympy

    symbols = sorted(answer.free_symbols | expected.free_symbols, key=lambda s: s.name)
    spent: list = []

    def numeric():
        cpu = thread_cpu_clock(threading.current_thread())
        try:
            return _numeric_difference(answer, expected, symbols)
        finally:
            spent.append(cpu())
    gap = _capped(numeric, answers.TIME_CAP, "comparing it at random values; simplify it first")
    if not gap <= 1e-20:
        more = (" (it has symbols the expected answer does not: " + ", ".join(extra) + ")"
                if extra else "")
        return False, "the difference is not 0 at random values of the symbols" + more
    if margin is not None:   # equal: is it also simplified? (counted, never simplified here)
        bulky = _not_simple(answer, expected, margin)
        if bulky:
            return False, bulky
        if answer == expected:
            return True, ""   # the same expression: nothing to simplify

    def exact():
        return _is_zero(sympy.simplify(answer - expected))
    left = answers.TIME_CAP - (spent[0] if spent else 0.0)   # CPU seconds, not the wall clock
    zero = _capped(exact, max(0.5, left), "equal at random values, but simplifying the "
                   "difference to 0 took too long; simplify your answer first")
    if zero is False:
        return False, "the difference does not simplify to 0"
    if zero is not True:   # sympy could not tell
        timeout = CheckTimeout(answers.TIME_CAP)
        timeout.context = "sympy cannot tell whether the difference is 0"
        raise timeout
    return True, ""


def _is_zero(diff):
    """True, False or None (cannot tell) for a simplified difference: 0 entry by entry; a
    difference of constants (no symbol) evaluated to 50 digits, as sympy's ``equals`` would,
    without its minutes-long attempts at a proof."""
    import sympy

    entries = list(diff) if isinstance(diff, sympy.MatrixBase) else [diff]
    if all(x == 0 for x in entries):
        return True
    if not diff.free_symbols:
        return all(abs(complex(sympy.N(x, 50))) < 1e-40 for x in entries)
    return diff.is_zero_matrix if isinstance(diff, sympy.MatrixBase) else False


def _symbolic_verdict(answer, expected, margin: int | None = None) -> tuple[bool, str]:
    """``(ok, reason)``; raises :class:`CheckTimeout` when a comparison cannot decide. With
    ``margin``, an answer equal at the random points must also be simplified
    (:func:`simplified_difference`) before it is compared exactly."""
    try:
        if answer is None:
            return False, "no answer yet (the value is None)"
        import sympy

        answer, why = _as_sympy(answer, expected)
        if why:
            return False, why
        if not isinstance(expected, sympy.Basic | sympy.MatrixBase | str):
            expected = sympy.sympify(expected)   # the key's value (a number), never text
        why = _shape_refusal(answer, expected)
        if why:
            return False, why
        answer, extra = _by_name(answer, expected)
        return _compare(answer, expected, extra, margin)
    except CheckTimeout:
        raise
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return False, f"could not compare ({type(exc).__name__})"
