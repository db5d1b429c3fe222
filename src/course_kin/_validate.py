"""Checks shared by the public entry points: one clear line on what was expected and what came.

Every public function of the package validates its arguments with these helpers, so a wrong type,
a NaN or a wrong shape is reported where it enters, not as a strange number three calls later.
"""

from __future__ import annotations

import math
import numbers
import sys

import numpy as np


def loaded_sympy():
    """The sympy module if it is already imported, else None: when sympy was never imported,
    no value can be a sympy object, and the numeric path need not pay for importing it.

    >>> import sympy
    >>> loaded_sympy() is sympy
    True
    """
    return sys.modules.get("sympy")


def is_symbolic(*values) -> bool:
    """True when any argument is a sympy object (the result should then be exact).

    >>> import sympy
    >>> is_symbolic(1.0, sympy.Symbol("q"))
    True
    >>> is_symbolic(1.0, 2)
    False
    """
    sp = loaded_sympy()
    return sp is not None and any(isinstance(v, sp.Basic | sp.MatrixBase) for v in values)


def is_finite_number(value) -> bool:
    """True for a finite real number that is not a bool (an int, a float, a numpy number): what
    a robot's numbers (offsets, angles, lengths) must be.

    >>> [is_finite_number(v) for v in (2, 1.5, np.float32(3), True, float("nan"), "1")]
    [True, True, True, False, False, False]
    """
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(float(value)))


def describe(value) -> str:
    """A short description of a value for error messages.

    >>> describe("abc")
    "str 'abc'"
    >>> describe(float("nan"))
    'float nan'
    """
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape}"
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


def real_scalar(value, name: str = "value"):
    """Return ``value`` as a float, or unchanged if it is a real sympy expression.

    Raises TypeError for non-numbers and ValueError for NaN or infinity.

    >>> real_scalar(2)
    2.0
    >>> real_scalar(float("inf"), "q1")
    Traceback (most recent call last):
    ...
    ValueError: q1: expected a finite real number, got float inf
    """
    sp = loaded_sympy()
    if sp is not None and isinstance(value, sp.Basic):
        if value.is_real is False or value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            raise ValueError(f"{name}: expected a real sympy expression, got {value}")
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf":
            value = value.item()
        else:
            raise TypeError(f"{name}: expected a real number, got {describe(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name}: expected a finite real number, got {describe(value)}")
    return x


def real_array(values, shape_tail: tuple[int, ...], name: str = "values", *,
               finite: bool = True) -> np.ndarray:
    """Return ``values`` as a finite float64 array whose trailing shape is ``shape_tail``.

    Leading dimensions (a batch) are allowed: ``(5,)`` and ``(N, 5)`` both pass for ``(5,)``.
    ``finite=False`` leaves the finiteness check to the caller (who must then do it).

    >>> real_array([1, 2, 3], (3,)).dtype
    dtype('float64')
    >>> real_array([1, 2], (3,), "p")
    Traceback (most recent call last):
    ...
    ValueError: p: expected shape (..., 3), got shape (2,)
    """
    if isinstance(values, str | bytes) or is_symbolic(values):
        raise TypeError(f"{name}: expected numbers, got {describe(values)}")
    try:
        arr = np.asarray(values)
    except ValueError as exc:  # ragged nested lists
        raise ValueError(f"{name}: expected a rectangular array of numbers ({exc})") from None
    if arr.dtype == object or arr.dtype.kind not in "iuf" or arr.dtype == bool:
        raise TypeError(f"{name}: expected real numbers, got an array of dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    k = len(shape_tail)
    if arr.ndim < k or arr.shape[arr.ndim - k :] != tuple(shape_tail):
        tail = ", ".join(str(s) for s in shape_tail)
        raise ValueError(f"{name}: expected shape (..., {tail}), got shape {arr.shape}")
    if finite and not all_finite(arr):
        raise ValueError(f"{name}: expected finite numbers, got NaN or infinity")
    return arr


def all_finite(arr: np.ndarray) -> bool:
    """True when every entry of the float array ``arr`` is finite (no NaN, no infinity).

    A sum is finite when every term is (one fast pass, no temporary array); only when it is not
    (a NaN, an infinity, or a finite overflow) are the entries checked one by one.

    >>> all_finite(np.array([1.0, 2.0])), all_finite(np.array([1e308, 1e308]))
    (True, True)
    >>> all_finite(np.array([1.0, np.inf])), all_finite(np.array([[np.nan]]))
    (False, False)
    """
    with np.errstate(over="ignore", invalid="ignore"):
        total = float(np.add.reduce(arr, axis=None))
    return math.isfinite(total) or bool(np.isfinite(arr).all())
