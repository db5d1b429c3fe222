"""From symbols to numbers: exact substitution that refuses gaps, and fast vectorised poses.

:func:`substitute` puts values into an expression all at once (``xreplace``) and refuses, by
name, any symbol left without a value, so a forgotten parameter can never pass as a number.

:func:`pose_function` turns the derived model into a numpy function of whole batches of poses,
millions of poses per second: its code is generated from the model
(:mod:`course_kin.numeric.codegen`:
common subexpressions once, every entry written straight into the result) and cached on disk, so
that once the cache is warm the numeric path does not even import sympy. One generated function
of ``(q, l)`` gives the nominal and the real pose: the errors enter only as ``q + dq`` and
``l + dl``.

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

import math
from functools import lru_cache

import numpy as np

from course_kin._validate import all_finite, describe, real_array, real_scalar
from course_kin.model.scheme import check_scheme
from course_kin.numeric.blocks import fill_in_blocks


class MissingValueError(ValueError):
    """Raised when symbols are left without a value after substitution.

    >>> import sympy
    >>> try:
    ...     substitute(sympy.Symbol("l0"), {})
    ... except MissingValueError as exc:
    ...     print(exc)
    no value given for: l0
    """


def substitute(expr, values: dict, *, allow_free: bool = False):
    """Replace symbols by values all at once; refuse, naming them, symbols left over.

    ``expr`` is a sympy expression or matrix (text is refused, never parsed). ``values`` maps
    symbols or symbol names to numbers or sympy expressions. Numbers are checked to be finite
    reals. With ``allow_free=True`` a partial substitution is allowed.

    >>> import sympy
    >>> q1, l0 = sympy.symbols("q1 l0", real=True)
    >>> substitute(l0 * sympy.cos(q1), {"q1": 0, "l0": 350})
    350
    >>> substitute(l0 * sympy.cos(q1), {"q1": 0})
    Traceback (most recent call last):
    ...
    course_kin.numeric.pose.MissingValueError: no value given for: l0
    >>> substitute("l0", {"l0": 1})
    Traceback (most recent call last):
    ...
    TypeError: expr: expected a sympy expression, got str 'l0' (text is never evaluated)
    """
    import sympy

    from course_kin.model.symbols import symbol

    if not isinstance(expr, sympy.Basic | sympy.MatrixBase):
        if isinstance(expr, bool) or not isinstance(expr, int | float | np.integer | np.floating):
            extra = " (text is never evaluated)" if isinstance(expr, str | bytes) else ""
            raise TypeError(f"expr: expected a sympy expression, got {describe(expr)}{extra}")
        value = real_scalar(expr, "expr")
        expr = sympy.Integer(expr) if isinstance(expr, int | np.integer) else sympy.Float(value)
    if not isinstance(values, dict):
        raise TypeError(f"values: expected a dict of symbol -> value, got {type(values).__name__}")
    mapping = {}
    for key, value in values.items():
        sym = symbol(key) if isinstance(key, str) else key
        if not isinstance(sym, sympy.Symbol):
            raise TypeError(f"values: expected symbols or names as keys, got {key!r}")
        if isinstance(value, int) and not isinstance(value, bool):
            value = sympy.Integer(value)
        value = real_scalar(value, sym.name)  # a string is refused here, never parsed
        mapping[sym] = value if isinstance(value, sympy.Basic) else sympy.Float(value)
    result = expr.xreplace(mapping)
    left = sorted(result.free_symbols, key=lambda s: s.name)
    if left and not allow_free:
        raise MissingValueError("no value given for: " + ", ".join(s.name for s in left))
    return result


def _pose_source(scheme, frame: int) -> str:
    """The generated source of ``fill(out, q..., l...)`` for T_0_frame: the link product frame
    by frame (:func:`course_kin.numeric.chain_code.pose_steps`), common subexpressions once, no
    trigonometric simplification. The real pose is the same code at ``q + dq``, ``l + dl``."""
    import sympy

    from course_kin.numeric.chain_code import SYMBOLS, pose_steps
    from course_kin.numeric.codegen import fill_source

    names = sympy.numbered_symbols(SYMBOLS)
    blocks, T = pose_steps(scheme, frame, names)
    return fill_source(list(T), (4, 4), scheme.q + scheme.l, steps=blocks, names=names)


@lru_cache(maxsize=32)
def _pose_filler(scheme, frame: int):
    from course_kin.numeric.code_cache import code_key, load_or_build, scheme_key

    key = code_key("pose", scheme_key(scheme), frame)
    return load_or_build(key, lambda: _pose_source(scheme, frame))


def _columns(q, l, dq, dl):  # noqa: E741
    """The arguments of a generated pose ``fill`` as columns (views; a single vector gives
    numbers, broadcast by numpy) and the errors to add to them (None where there are none)."""
    def split(p, count):
        return [None] * count if p is None else list(p.T if p.ndim > 1 else p)

    n, m = q.shape[-1], l.shape[-1]
    return split(q, n) + split(l, m), split(dq, n) + split(dl, m)


def _check_finite(parts: dict) -> None:
    for name, p in parts.items():
        if not all_finite(p):
            raise ValueError(f"{name}: expected finite numbers, got NaN or infinity")


def _unused_inputs(scheme, frame: int) -> tuple[list[int], list[int]]:
    """The joints and lengths (indices) that T_0_frame does not depend on: the links after
    ``frame``'s, and lengths named in no offset up to it. Their finiteness is checked apart."""
    links = scheme.links[:frame]
    joints = {link.joint for link in links if link.joint is not None}
    named = {e.lstrip("-") for link in links for e in link.offset if isinstance(e, str)}
    return ([i for i in range(scheme.n_joints) if i + 1 not in joints],
            [k for k, name in enumerate(scheme.lengths) if name not in named])


def trusted_pose_function(scheme, frame: int | None = None):
    """T_0_frame as :func:`pose_function` gives it, for callers below the public edge that
    already checked everything: ``fk(q, l, dq=None, dl=None)`` with float64 arrays of the right
    shapes (``l`` given), no checks at all (not even for overflow: the caller's own results
    show it). The scheme is trusted to be a :class:`~course_kin.model.scheme.KinematicScheme`.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> fk = trusted_pose_function(SCHEME)
    >>> float(fk(np.zeros(5), np.array(SCHEME.nominal_lengths))[2, 3])   # l0 + l2
    600.0
    """
    frame = scheme.n_frames if frame is None else frame
    filler = _pose_filler(scheme, frame)

    def fk(q, l, dq=None, dl=None):  # noqa: E741
        batch = np.broadcast_shapes(*(p.shape[:-1] for p in (q, l, dq, dl) if p is not None))
        out = np.empty((4, 4) + batch)
        with np.errstate(over="ignore", invalid="ignore"):
            fill_in_blocks(filler, out, *_columns(q, l, dq, dl))
        return np.moveaxis(out, (0, 1), (-2, -1))

    return fk


def _pose_arguments(scheme, q, l, dq, dl):  # noqa: E741
    """``(parts, batch)``: the arguments of ``fk`` by name as float64 arrays (``l`` nominal if
    not given, an error not given left out; finiteness not yet checked) and the batch shape, or
    a one-line ValueError for shapes that do not fit."""
    n, m = scheme.n_joints, len(scheme.lengths)
    parts = {"q": real_array(q, (n,), "q", finite=False),
             "l": (np.asarray(scheme.nominal_lengths, dtype=np.float64) if l is None
                   else real_array(l, (m,), "l", finite=False))}
    for name, value, size in (("dq", dq, n), ("dl", dl, m)):
        if value is not None:
            parts[name] = real_array(value, (size,), name, finite=False)
    try:
        batch = np.broadcast_shapes(*(p.shape[:-1] for p in parts.values()))
    except ValueError:
        sizes = ", ".join(f"{a} {p.shape}" for a, p in parts.items())
        raise ValueError(
            f"expected the same number of rows N in every batched argument, got {sizes}"
        ) from None
    if len(batch) > 1:
        raise ValueError(f"expected one pose or a batch of shape (N, k), got batch shape {batch}")
    return parts, batch


def _inputs_first(parts: dict, unused: dict, rows: int) -> bool:
    """Check the inputs' finiteness before the result when that is the fewer passes (True), or
    only the inputs the result cannot show (False: the result is checked whole afterwards).

    Non-finite inputs are refused by name and a result that overflows by frame: the entries
    are sums and products of the inputs and of their sines and cosines, so a NaN or an infinity
    in an input they use makes an entry non-finite, and with finite inputs only the position
    column can overflow."""
    if sum(p.size for p in parts.values()) < 9 * rows:
        _check_finite(parts)
        return True
    for name, p in parts.items():
        if unused[name] and not all_finite(p[..., unused[name]]):
            raise ValueError(f"{name}: expected finite numbers, got NaN or infinity")
    return False


def _checked_frame(scheme, frame) -> int:
    frame = scheme.n_frames if frame is None else frame
    if isinstance(frame, bool) or not isinstance(frame, int) or not 1 <= frame <= scheme.n_frames:
        raise ValueError(f"frame: expected an integer 1..{scheme.n_frames}, got {frame!r}")
    return frame


def pose_function(scheme, frame: int | None = None):
    """A numpy function ``fk(q, l=None, dq=None, dl=None)`` giving T_0_frame (default: the last).

    ``q`` (radians) of shape (n,) or (N, n); ``l`` (mm, default nominal), ``dq`` (radians) and
    ``dl`` (mm) either one vector for all or one row per pose. Returns (4, 4) or (N, 4, 4).
    A result that overflows (absurdly large inputs) is refused with ValueError, never returned.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> fk = pose_function(SCHEME)
    >>> (fk(np.zeros(5))[:3, 3] + 0.0).tolist()                # (0, l1 + l3 + l4, l0 + l2)
    [0.0, 595.0, 600.0]
    >>> fk(np.zeros((3, 5)), dl=[1.0, 0, 0, 0, 0])[:, 2, 3].tolist()   # dl0 lifts every pose
    [601.0, 601.0, 601.0]
    >>> fk(np.full(5, np.nan))
    Traceback (most recent call last):
    ...
    ValueError: q: expected finite numbers, got NaN or infinity
    """
    check_scheme(scheme)
    frame = _checked_frame(scheme, frame)
    unused_q, unused_l = _unused_inputs(scheme, frame)
    unused = {"q": unused_q, "l": unused_l, "dq": unused_q, "dl": unused_l}
    filler = _pose_filler(scheme, frame)

    def fk(q, l=None, dq=None, dl=None):  # noqa: E741
        parts, batch = _pose_arguments(scheme, q, l, dq, dl)
        inputs_first = _inputs_first(parts, unused, math.prod(batch))
        # Filled entry by entry in a (4, 4, N) buffer, block by block: each write is
        # contiguous, about 10x faster for large N than strided writes into (N, 4, 4). The
        # errors enter only as q + dq and l + dl: the real pose is the same code there.
        out = np.empty((4, 4) + batch)
        with np.errstate(over="ignore", invalid="ignore"):
            fill_in_blocks(filler, out, *_columns(parts["q"], parts["l"], parts.get("dq"),
                                                  parts.get("dl")))
        if not all_finite(out[:3, 3] if inputs_first else out[:3]):
            _check_finite(parts)
            raise ValueError(f"T_0_{frame}: expected a finite result, got infinity or NaN "
                             "(the inputs are too large for float64)")
        return np.moveaxis(out, (0, 1), (-2, -1))     # a (N, 4, 4) view

    fk.__doc__ = f"T_0_{frame} of the {scheme.name} for q, l, dq, dl (radians, mm)."
    return fk
