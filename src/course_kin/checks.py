"""Checks for the exercises: friendly feedback for a student, a fixed line for the test suite.

Each check prints one line, ``Correct: ...`` or ``Not yet: ...`` with a hint, and returns True
or False. It never raises, whatever the answer (a student should read a hint, not a traceback),
never evaluates text, and answers within a few seconds (:data:`TIME_CAP` for a symbolic
comparison). The notebooks store the ``Correct`` line from the reference solution, so strict nbval
fails if a solution or the package ever changes the answer.

The notebooks call :func:`check_answer` with an exercise id: the expected value comes from the
answer key (:mod:`course_kin.exercises`), never from the cell, and the verdict is recorded in
:data:`RESULTS` (read by :mod:`course_kin.grading`).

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

import contextlib
import math
import numbers
import random
import threading
import time

import numpy as np

#: Seconds a symbolic comparison may take before the check gives up with "Not yet".
TIME_CAP = 3.0
#: exercise id -> True/False: the last verdict of :func:`check_answer` for it in this kernel.
RESULTS: dict[str, bool] = {}

_MAX_NODES = 200_000      # sympy nodes (or list items) a check is willing to look at
_MAX_DEPTH = 64           # nesting of lists, and of sympy expressions
_MAX_DIGITS = 2_000       # an exact integer with more digits than this is not a course answer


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


def kind_of(answer) -> str:
    """A few words naming the type of ``answer`` for a message."""
    if isinstance(answer, bool | np.bool_):
        return "a bool"
    if isinstance(answer, str):
        return "a string"
    if isinstance(answer, np.ndarray):
        return f"a numpy array of shape {answer.shape}"
    return f"a {type(answer).__name__}"


def _nesting_ok(answer) -> bool:
    """True when ``answer`` (lists, tuples, sets, dicts) is at most _MAX_DEPTH deep and not huge."""
    stack, seen = [(answer, 0)], 0
    while stack:
        item, depth = stack.pop()
        seen += 1
        if depth > _MAX_DEPTH or seen > _MAX_NODES:
            return False
        if isinstance(item, list | tuple | set | frozenset):
            stack.extend((x, depth + 1) for x in item)
        elif isinstance(item, dict):
            stack.extend((x, depth + 1) for x in item.values())
    return True


def _sympy_size_ok(expr) -> bool:
    """True when a sympy object is small enough to compare: node count, depth and digits bounded."""
    import sympy

    stack, seen = [(expr, 0)], 0
    while stack:
        node, depth = stack.pop()
        seen += 1
        if depth > _MAX_DEPTH or seen > _MAX_NODES:
            return False
        if isinstance(node, sympy.Integer) and abs(int(node)).bit_length() > 3.33 * _MAX_DIGITS:
            return False
        if isinstance(node, sympy.Rational) and not isinstance(node, sympy.Integer):
            if max(abs(node.p), node.q).bit_length() > 3.33 * _MAX_DIGITS:
                return False
        if isinstance(node, sympy.Pow) and node.exp.is_Number and abs(node.exp) > 10_000:
            return False
        if isinstance(node, sympy.MatrixBase):
            stack.extend((x, depth + 1) for x in node)
        elif isinstance(node, sympy.Basic):
            if node.is_Function and any(a.is_Number and abs(a) > 10_000 for a in node.args):
                return False   # factorial(10**7) and its kind
            stack.extend((x, depth + 1) for x in node.args)
    return True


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
        except TimeoutError:
            reason = f"checking it took more than {TIME_CAP:g} s"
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


def _run_capped(job, cap):
    """``job()`` in a daemon thread; its result, or ``TimeoutError`` after ``cap`` seconds."""
    box: list = []

    def target():
        try:
            box.append((True, job()))
        except BaseException as exc:  # noqa: BLE001 - reported to the caller
            box.append((False, exc))

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(cap)
    if not box:
        raise TimeoutError
    ok, value = box[0]
    if not ok:
        raise value
    return value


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
    :data:`TIME_CAP` seconds (agreement at every point is accepted if simplifying takes longer).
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
    ok, detail = _symbolic_verdict(answer, expected)
    return _report(ok, what, detail, "" if ok or detail.startswith("no answer yet") else hint)


def symbolic_difference(answer, expected) -> str:
    """``""`` when ``answer`` equals the sympy ``expected`` (as :func:`check_symbolic` decides),
    else the reason; never raises."""
    ok, detail = _symbolic_verdict(answer, expected)
    return "" if ok else detail


def _symbolic_verdict(answer, expected) -> tuple[bool, str]:
    start = time.monotonic()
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
        try:
            gap = _run_capped(lambda: _numeric_difference(answer, expected, symbols), TIME_CAP)
        except TimeoutError:
            return False, (f"the comparison took more than {TIME_CAP:g} s; "
                           "simplify the answer first")
        if not gap <= 1e-20:
            more = (" (it has symbols the expected answer does not: " + ", ".join(extra) + ")"
                    if extra else "")
            return False, ("the difference is not 0 at random values of the symbols" + more)
        left = TIME_CAP - (time.monotonic() - start)
        try:
            def exact():
                diff = sympy.simplify(answer - expected)
                return diff.is_zero_matrix if is_matrix else diff == 0
            zero = _run_capped(exact, max(0.5, left))
        except TimeoutError:
            zero = True   # equal at every random point, to 30 digits: accepted
        if zero is False:
            return False, ("the difference does not simplify to 0")
        return True, ""
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return False, (f"could not compare ({type(exc).__name__})")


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


class _Forbidden(Exception):
    pass


@contextlib.contextmanager
def _no_general_inverse(active: bool):
    """Within the block, numpy's general inverse and solvers (and the package's inverse) raise.

    Patched and restored by the calling thread, so that a student's function still running after
    the time cap cannot leave numpy patched.
    """
    if not active:
        yield
        return
    import importlib

    from course_kin import transforms

    saved = {name: getattr(np.linalg, name) for name in ("inv", "pinv", "solve", "tensorinv")}
    package_code = transforms.inverse.__code__
    try:
        inner = importlib.import_module("numpy.linalg._linalg")   # numpy >= 2
    except ImportError:  # pragma: no cover - numpy 1
        inner = importlib.import_module("numpy.linalg.linalg")
    kernels = getattr(inner, "_umath_linalg", None)

    def refuse(name):
        def forbidden(*_a, **_k):
            raise _Forbidden(f"np.linalg.{name}")
        return forbidden

    def package_inverse(*_a, **_k):   # its code replaces the package's for the call
        raise RuntimeError("course_kin.transforms.inverse is the answer itself; write your own")

    class Kernels:   # numpy's compiled inverse and solvers, refused; the rest passed through
        def __getattr__(self, name):
            if name in ("inv", "solve", "solve1"):
                raise _Forbidden("np.linalg.inv (or solve)")
            return getattr(kernels, name)
    try:
        for name in saved:
            setattr(np.linalg, name, refuse(name))
        if kernels is not None:
            inner._umath_linalg = Kernels()
        transforms.inverse.__code__ = package_inverse.__code__
        yield
    finally:
        for name, f in saved.items():
            setattr(np.linalg, name, f)
        if kernels is not None:
            inner._umath_linalg = kernels
        transforms.inverse.__code__ = package_code


def check_function(what: str, function, trials, hint: str = "", forbid_inverse: bool = False
                   ) -> bool:
    """A student's function, called on fresh inputs: ``trials`` yields ``(args, verify)`` pairs.

    ``verify(result)`` returns ``""`` for a right result or a reason. Each call runs within
    :data:`TIME_CAP` seconds; an exception in the student's function is a "Not yet" naming it.
    With ``forbid_inverse``, a function that calls ``np.linalg.inv`` (or ``pinv``, ``solve``)
    gets "Not yet": the exercise asks for the short formula.

    >>> def double(x):
    ...     return 2 * x
    >>> check_function("doubling", double, [((3,), lambda r: "" if r == 6 else "not 6")])
    Correct: doubling
    True
    """
    try:
        if function is None:
            return _report(False, what, "no answer yet (the value is None)")
        if not callable(function):
            return _report(False, what, f"expected a function (def ...), got {kind_of(function)}",
                           hint)
        for args, verify in trials:
            try:
                with _no_general_inverse(forbid_inverse):
                    result = _run_capped(lambda args=args: function(*args), TIME_CAP)
            except TimeoutError:
                return _report(False, what, f"the function took more than {TIME_CAP:g} s", hint)
            except _Forbidden as exc:
                return _report(False, what, f"the function calls {exc}, which the exercise "
                               "forbids", hint)
            except Exception as exc:  # noqa: BLE001 - the student's error, reported
                return _report(False, what, f"the function raised {type(exc).__name__}: "
                               f"{str(exc)[:80]}", hint)
            reason = _run_capped(lambda result=result, verify=verify: verify(result), TIME_CAP)
            if reason:
                return _report(False, what, reason, hint)
        return _report(True, what)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return _report(False, what, f"could not run the check ({type(exc).__name__})", hint)


def check_answer(exercise: str, answer) -> bool:
    """Check ``answer`` to the exercise ``exercise`` against the answer key; record the verdict.

    The expected value, tolerance and hint come from :mod:`course_kin.exercises`, for the
    student's numbers (:func:`course_kin.exercises.seed`).

    >>> check_answer("00-frame-of-T03", 0)
    Correct: T_0_3 expresses frame {3} in frame {0}
    True
    >>> RESULTS["00-frame-of-T03"]
    True
    """
    from course_kin import exercises

    try:
        ok = bool(exercises.run(exercise, answer))
    except KeyError:
        ok = _report(False, exercise, "this exercise is not in the answer key")
    except Exception as exc:  # noqa: BLE001 - a check never raises
        ok = _report(False, exercise, f"could not check ({type(exc).__name__})")
    RESULTS[exercise] = ok
    return ok
