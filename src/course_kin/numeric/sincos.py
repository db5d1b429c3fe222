"""The cosine and the sine of one array in one pass, about three times faster than
``numpy.cos`` and ``numpy.sin`` together, to within a few units in the last place.

numpy computes float64 sines and cosines one element at a time (no vector instructions), and
the numeric path needs both of every joint angle: they are most of its time. :func:`sincos`
reduces ``x`` by the nearest multiple ``k h`` of ``h = 2 pi / 512`` (``h`` in two parts, so the
remainder ``r`` is exact to about 1e-30 for ``|x|`` up to :data:`LIMIT`), looks ``cos(k h)``
and ``sin(k h)`` up in a table, and turns by ``r`` (``|r| <= pi / 512``) with short Taylor
polynomials whose first omitted terms are below 1e-19:

.. math::

    \\cos x = C_k + (C_k (\\cos r - 1) - S_k \\sin r), \\qquad
    \\sin x = S_k + (S_k (\\cos r - 1) + C_k \\sin r).

Only plain numpy array operations, each one pass over the data (fast on blocks that stay in
cache, :mod:`course_kin.numeric.blocks`). An element beyond :data:`LIMIT`, a NaN or an infinity
goes to ``numpy.cos`` and ``numpy.sin``. Used by the generated code
(:func:`course_kin.numeric.codegen.fill_source`).

>>> import numpy as np
>>> x = np.linspace(-10.0, 10.0, 10001)
>>> c, s = sincos(x)
>>> bool(np.abs(c - np.cos(x)).max() < 1e-15 and np.abs(s - np.sin(x)).max() < 1e-15)
True
"""

from __future__ import annotations

import math

import numpy as np

#: Table size: ``h = 2 pi / STEPS``.
STEPS = 512
#: ``2 pi`` as ``_TWO_PI + _TWO_PI_LOW``: the double nearest it and the rest.
_TWO_PI, _TWO_PI_LOW = 2.0 * math.pi, 2.4492935982947064e-16
#: ``h`` as ``_H1 + _H2`` (the division by 512 is exact): ``_H1`` has 32 significant bits, so
#: ``k * _H1`` is exact for ``|k| <= 2**20``; ``_H2`` is the rest, the low part of 2 pi included.
_H = _TWO_PI / STEPS
_H1 = math.ldexp(math.floor(math.ldexp(_H, 38)), -38)
_H2 = (_H - _H1) + _TWO_PI_LOW / STEPS
#: The largest ``|x|`` reduced here (``|k| < 2**20``); beyond it numpy's own functions are used.
LIMIT = 2.0**20 * _H


def _tables():
    k = np.arange(STEPS)
    # by symmetry from the first octant, so that the table is exactly symmetric (0, 1, -1 exact)
    eighth = STEPS // 8
    j = k % (STEPS // 4)
    quarter = k // (STEPS // 4)
    m = np.where(j <= eighth, j, STEPS // 4 - j)
    angle = m * _H + m * (_TWO_PI_LOW / STEPS)
    a, b = np.cos(angle), np.sin(angle)
    c0, s0 = np.where(j <= eighth, a, b), np.where(j <= eighth, b, a)   # cos, sin of j h
    cos = np.choose(quarter, [c0, -s0, -c0, s0])
    sin = np.choose(quarter, [s0, c0, -s0, -c0])
    return np.ascontiguousarray(cos), np.ascontiguousarray(sin)


_COS, _SIN = _tables()
_COS_LIST, _SIN_LIST = _COS.tolist(), _SIN.tolist()
_PER_STEP = 1.0 / _H
_MAX_STEPS = 2.0**20


def sincos(x):
    """``(cos(x), sin(x))`` of a float64 array or number ``x``, as two new arrays (numpy
    numbers for a number). Every element's result depends on that element alone (never on the
    size of the batch or on the other elements), so a pose is the same alone or in any batch.

    >>> c, s = sincos(np.array([0.0, np.pi / 2, np.pi, 3.0, 1e6, np.inf]))
    >>> np.round(c, 15).tolist()
    [1.0, 0.0, -1.0, -0.989992496600446, 0.936752127533145, nan]
    >>> x = np.linspace(-20.0, 20.0, 999)
    >>> all(tuple(sincos(v)) == (c, s) for v, c, s in zip(x, *sincos(x)))   # alone as in a batch
    True
    """
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 0:
        return _one(float(x))
    if x.size <= FEW:
        few = _few(x)
        if few is not None:
            return few
    k = np.multiply(x, _PER_STEP)
    np.rint(k, out=k)
    low = np.minimum.reduce(k, axis=None, initial=0.0)
    high = np.maximum.reduce(k, axis=None, initial=0.0)
    if -_MAX_STEPS <= low and high <= _MAX_STEPS:
        return _reduced(x, k)
    wide = ~(np.abs(k) <= _MAX_STEPS)               # NaN, infinity or too large: numpy's own
    k[wide] = 0.0
    c, s = _reduced(np.where(wide, 0.0, x), k)
    with np.errstate(invalid="ignore"):             # cos(inf) is NaN, said by the result
        c[wide], s[wide] = np.cos(x[wide]), np.sin(x[wide])
    return c, s


def _one(x: float):
    """:func:`sincos` of one number: the same operations in the same order on Python floats
    (IEEE double arithmetic, as numpy's), so the result is the array path's to the last bit."""
    k = x * _PER_STEP
    k = float(round(k)) if abs(k) <= 2 * _MAX_STEPS else math.inf  # half to even, as rint
    if not abs(k) <= _MAX_STEPS:
        with np.errstate(invalid="ignore"):         # as for an array
            return np.cos(np.float64(x)), np.sin(np.float64(x))
    r = (x - k * _H1) - k * _H2
    ck, sk = _COS_LIST[int(k) & (STEPS - 1)], _SIN_LIST[int(k) & (STEPS - 1)]
    r2 = r * r
    sin_r = ((r2 * (1.0 / 120.0) - 1.0 / 6.0) * r2) * r + r
    cos_r = ((r2 * (-1.0 / 720.0) + 1.0 / 24.0) * r2 - 0.5) * r2
    return (np.float64((ck * cos_r - sk * sin_r) + ck),
            np.float64((sk * cos_r + ck * sin_r) + sk))


#: Up to this many elements, :func:`sincos` works on Python floats (:func:`_one`): the
#: twenty numpy passes of :func:`_reduced` cost more than the few elements themselves.
FEW = 4


def _few(x):
    """:func:`sincos` of a small array element by element (:func:`_one`, the same result to the
    last bit), or None if an element is not reduced here (NaN, infinity, beyond
    :data:`LIMIT`): those take the array path."""
    values = x.ravel().tolist()
    if not all(abs(v) <= LIMIT for v in values):
        return None
    pairs = [_one(v) for v in values]
    c = np.array([p[0] for p in pairs]).reshape(x.shape)
    s = np.array([p[1] for p in pairs]).reshape(x.shape)
    return c, s


def _reduced(x, k):
    """``(cos(x), sin(x))`` from ``k``, the nearest whole number of steps ``h`` (``|k| <=
    2**20``; ``k`` is overwritten)."""
    r = np.multiply(k, _H1)
    np.subtract(x, r, out=r)
    index = k.astype(np.intp)
    np.multiply(k, _H2, out=k)
    np.subtract(r, k, out=r)                        # r = x - k h, |r| <= pi / 512 (or wide)
    np.bitwise_and(index, STEPS - 1, out=index)
    ck, sk = _COS.take(index), _SIN.take(index)
    r2 = np.multiply(r, r, out=k)
    # sin r = r + r^3 (-1/6 + r^2 / 120);  cos r - 1 = r^2 (-1/2 + r^2 (1/24 - r^2 / 720))
    sin_r = np.multiply(r2, 1.0 / 120.0)
    sin_r -= 1.0 / 6.0
    sin_r *= r2
    sin_r *= r
    sin_r += r
    cos_r = np.multiply(r2, -1.0 / 720.0, out=r)
    cos_r += 1.0 / 24.0
    cos_r *= r2
    cos_r -= 0.5
    cos_r *= r2
    # cos x = C + (C (cos r - 1) - S sin r);  sin x = S + (S (cos r - 1) + C sin r)
    c = np.multiply(ck, cos_r)
    s = np.multiply(sk, cos_r, out=cos_r)
    t = np.multiply(sk, sin_r, out=r2)
    c -= t
    c += ck
    np.multiply(ck, sin_r, out=sin_r)
    s += sin_r
    s += sk
    return c, s
