"""Function answers: a student's function called on the key's trials, each result verified.

>>> check_function("doubling", lambda x: 2 * x, [((2,), lambda r: "" if r == 4 else "not 4")])
Correct: doubling
True
"""

from __future__ import annotations

import contextlib

import numpy as np

from course_kin.classroom.kernel.answers import (
    TIME_CAP,
    _report,
    _undecided,
    kind_of,
)
from course_kin.classroom.kernel.cpu_cap import CheckTimeout
from course_kin.classroom.kernel.cpu_cap import run_capped as _run_capped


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

    from course_kin.model import transforms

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
        raise RuntimeError("course_kin.model.transforms.inverse is the answer itself; "
                           "write your own")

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

    ``verify(result)`` returns ``""`` for a right result or a reason. Each call, and each
    verification, runs within :data:`TIME_CAP` seconds of CPU time (``Undecided: ...`` past
    that); an exception in the student's function is a "Not yet" naming it.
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
            except CheckTimeout as timeout:
                return _undecided(what, timeout, "your function was still running", hint)
            except _Forbidden as exc:
                return _report(False, what, f"the function calls {exc}, which the exercise "
                               "forbids", hint)
            except Exception as exc:  # noqa: BLE001 - the student's error, reported
                return _report(False, what, f"the function raised {type(exc).__name__}: "
                               f"{str(exc)[:80]}", hint)
            try:
                reason = _run_capped(lambda result=result, verify=verify: verify(result),
                                     TIME_CAP)
            except CheckTimeout as timeout:
                return _undecided(what, timeout, "checking what your function returned", hint)
            if reason:
                return _report(False, what, reason, hint)
        return _report(True, what)
    except Exception as exc:  # noqa: BLE001 - a check never raises
        return _report(False, what, f"could not run the check ({type(exc).__name__})", hint)
