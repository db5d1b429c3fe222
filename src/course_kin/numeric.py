"""From symbols to numbers: exact substitution that refuses gaps, and fast vectorised poses.

:func:`substitute` puts values into an expression all at once (``xreplace``) and refuses, by
name, any symbol left without a value, so a forgotten parameter can never pass as a number.

:func:`pose_function` turns the derived model into a numpy function of whole batches of poses
(``sympy.lambdify`` with common subexpressions), millions of poses per second.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> fk = pose_function(SCHEME)
>>> T = fk(np.deg2rad([45, 12, 22.5, -15, 90]))
>>> T.shape, round(float(T[2, 3]), 4)
((4, 4), 794.2528)
>>> fk(np.zeros((1000, 5))).shape
(1000, 4, 4)
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy

from course_kin._validate import real_array, real_scalar
from course_kin.chain import KinematicScheme
from course_kin.perturbation import derive
from course_kin.symbols import symbol


class MissingValueError(ValueError):
    """Raised when symbols are left without a value after substitution."""


def substitute(expr, values: dict, *, allow_free: bool = False):
    """Replace symbols by values all at once; refuse, naming them, symbols left over.

    ``values`` maps symbols or symbol names to numbers or expressions. Numbers are checked to be
    finite reals. With ``allow_free=True`` a partial substitution is allowed.

    >>> q1, l0 = sympy.symbols("q1 l0", real=True)
    >>> substitute(l0 * sympy.cos(q1), {"q1": 0, "l0": 350})
    350
    >>> substitute(l0 * sympy.cos(q1), {"q1": 0})
    Traceback (most recent call last):
    ...
    course_kin.numeric.MissingValueError: no value given for: l0
    """
    if not isinstance(values, dict):
        raise TypeError(f"values: expected a dict of symbol -> value, got {type(values).__name__}")
    mapping = {}
    for key, value in values.items():
        sym = symbol(key) if isinstance(key, str) else key
        if not isinstance(sym, sympy.Symbol):
            raise TypeError(f"values: expected symbols or names as keys, got {key!r}")
        if isinstance(value, int) and not isinstance(value, bool):
            value = sympy.Integer(value)
        mapping[sym] = sympy.sympify(real_scalar(value, sym.name))
    result = sympy.sympify(expr).xreplace(mapping)
    left = sorted(result.free_symbols, key=lambda s: s.name)
    if left and not allow_free:
        raise MissingValueError("no value given for: " + ", ".join(s.name for s in left))
    return result


def _arguments(scheme: KinematicScheme, errors: bool):
    return scheme.q + scheme.l + ((scheme.dq + scheme.dl) if errors else ())


@lru_cache(maxsize=32)
def _entry_function(scheme: KinematicScheme, frame: int, errors: bool):
    T = derive(scheme, errors)[frame - 1]
    entries = list(T[:3, :])
    return sympy.lambdify(_arguments(scheme, errors), entries, modules="numpy", cse=True)


def pose_function(scheme: KinematicScheme, frame: int | None = None):
    """A numpy function ``fk(q, l=None, dq=None, dl=None)`` giving T_0_frame (default: the last).

    ``q`` (radians) of shape (n,) or (N, n); ``l`` (mm, default nominal), ``dq`` (radians) and
    ``dl`` (mm) either one vector for all or one row per pose. Returns (4, 4) or (N, 4, 4).
    """
    frame = scheme.n_frames if frame is None else frame
    if isinstance(frame, bool) or not isinstance(frame, int) or not 1 <= frame <= scheme.n_frames:
        raise ValueError(f"frame: expected an integer 1..{scheme.n_frames}, got {frame!r}")
    n, m = scheme.n_joints, len(scheme.lengths)

    def fk(q, l=None, dq=None, dl=None):  # noqa: E741
        q = real_array(q, (n,), "q")
        l = real_array(scheme.nominal_lengths if l is None else l, (m,), "l")  # noqa: E741
        has_errors = dq is not None or dl is not None
        parts = [q, l]
        if has_errors:
            parts.append(np.zeros(n) if dq is None else real_array(dq, (n,), "dq"))
            parts.append(np.zeros(m) if dl is None else real_array(dl, (m,), "dl"))
        try:
            batch = np.broadcast_shapes(*(p.shape[:-1] for p in parts))
        except ValueError:
            names = ("q", "l", "dq", "dl")[: len(parts)]
            sizes = ", ".join(f"{a} {p.shape}" for a, p in zip(names, parts, strict=True))
            raise ValueError(
                f"expected the same number of rows N in every batched argument, got {sizes}"
            ) from None
        if len(batch) > 1:
            raise ValueError(
                f"expected one pose or a batch of shape (N, k), got batch shape {batch}")
        columns = [np.ascontiguousarray(c) if p.ndim > 1 else c
                   for p in parts for c in np.moveaxis(p, -1, 0)]
        entries = _entry_function(scheme, frame, has_errors)(*columns)
        # Filled entry by entry in a (4, 4, N) buffer: each write is contiguous, about 10x
        # faster for large N than strided writes into (N, 4, 4). The result is a (N, 4, 4) view.
        out = np.empty((4, 4) + batch)
        for k, value in enumerate(entries):
            out[k // 4, k % 4] = value
        out[3, :3] = 0.0
        out[3, 3] = 1.0
        return np.moveaxis(out, (0, 1), (-2, -1))

    fk.__doc__ = f"T_0_{frame} of the {scheme.name} for q, l, dq, dl (radians, mm)."
    return fk
