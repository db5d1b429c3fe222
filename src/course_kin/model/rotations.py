"""Elementary rotations about the x, y and z axes, and exact degree conversion.

Rotations are *active* and right-handed: ``rotz(q) @ v`` turns the vector ``v`` by ``q`` radians
about z. The output type follows the input: a sympy argument gives an exact ``sympy.Matrix``, a
plain number gives a float64 ``numpy`` array.

Two constructions are offered. :func:`rotx`, :func:`roty`, :func:`rotz` write the familiar
cos/sin entries. :func:`rot_direction_cosines` follows the paper's MATLAB functions: it builds the
matrix of the *angles* between the axes of the rotated and the fixed frame and takes the cosine of
every entry, since each entry of a rotation matrix is the cosine of such an angle.

>>> import sympy as sp
>>> q = sp.Symbol("q", real=True)
>>> rotz(q)
Matrix([
[cos(q), -sin(q), 0],
[sin(q),  cos(q), 0],
[     0,       0, 1]])
>>> rotz(q) == rot_direction_cosines("z", q)
True
>>> rotx(deg(90)).round(12).tolist()
[[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
"""

from __future__ import annotations

import numpy as np

from course_kin._validate import is_symbolic, real_scalar

AXES = ("x", "y", "z")


def deg(angle):
    """Convert degrees to radians; exactly (with ``sympy.pi``) for sympy input.

    A plain float is converted in floating point. To get an exact result from a decimal number,
    pass it as a sympy object, e.g. ``deg(sympy.Rational("22.5"))``.

    >>> import sympy as sp
    >>> deg(sp.Integer(45))
    pi/4
    >>> deg(sp.Rational("22.5"))
    pi/8
    >>> round(deg(180), 12)
    3.14159265359
    """
    value = real_scalar(angle, "angle in degrees")
    if is_symbolic(value):
        import sympy as sp

        return value * sp.pi / 180
    return float(np.deg2rad(value))


def to_degrees(angle):
    """Convert radians to degrees; exactly for sympy input.

    >>> import sympy as sp
    >>> to_degrees(sp.pi / 8)
    45/2
    >>> to_degrees(np.pi)
    180.0
    """
    value = real_scalar(angle, "angle in radians")
    if is_symbolic(value):
        import sympy as sp

        return value * 180 / sp.pi
    return float(np.rad2deg(value))


def _check_axis(axis: str) -> str:
    if axis not in AXES:
        raise ValueError(f"axis: expected one of 'x', 'y', 'z', got {axis!r}")
    return axis


def rot(axis: str, q):
    """Rotation matrix about ``axis`` ('x', 'y' or 'z') by the angle ``q`` in radians.

    >>> rot("y", 0.0).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.0, 0.0, 1.0]]
    >>> rot("w", 0.0)
    Traceback (most recent call last):
    ...
    ValueError: axis: expected one of 'x', 'y', 'z', got 'w'
    """
    _check_axis(axis)
    q = real_scalar(q, "angle q (radians)")
    if is_symbolic(q):
        import sympy as sp

        c, s, one, zero = sp.cos(q), sp.sin(q), sp.Integer(1), sp.Integer(0)
        build = sp.Matrix
    else:
        c, s, one, zero = np.cos(q), np.sin(q), 1.0, 0.0

        def build(rows):
            return np.array(rows, dtype=np.float64)

    if axis == "x":
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "y":
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return build(rows)


def rotx(q):
    """Rotation about x by ``q`` radians.

    >>> import sympy as sp
    >>> rotx(sp.pi / 2)
    Matrix([
    [1, 0,  0],
    [0, 0, -1],
    [0, 1,  0]])
    """
    return rot("x", q)


def roty(q):
    """Rotation about y by ``q`` radians.

    >>> import sympy as sp
    >>> roty(sp.pi / 2)
    Matrix([
    [ 0, 0, 1],
    [ 0, 1, 0],
    [-1, 0, 0]])
    """
    return rot("y", q)


def rotz(q):
    """Rotation about z by ``q`` radians.

    >>> import sympy as sp
    >>> rotz(sp.pi / 2)
    Matrix([
    [0, -1, 0],
    [1,  0, 0],
    [0,  0, 1]])
    """
    return rot("z", q)


def direction_angles(axis: str, q):
    """The matrix of angles between the axes of the rotated frame and the fixed frame.

    Entry (i, j) is the angle between fixed axis i and rotated axis j; the rotation matrix is the
    matrix of their cosines. This is the matrix the paper writes inside its ``rotx``, ``roty`` and
    ``rotz`` MATLAB functions.

    >>> import sympy as sp
    >>> q = sp.Symbol("q", real=True)
    >>> direction_angles("x", q)
    Matrix([
    [   0,      pi/2,     pi/2],
    [pi/2,         q, q + pi/2],
    [pi/2, -q + pi/2,        q]])
    """
    _check_axis(axis)
    q = real_scalar(q, "angle q (radians)")
    if is_symbolic(q):
        import sympy as sp

        h, zero = sp.pi / 2, sp.Integer(0)
    else:
        h, zero = np.pi / 2, 0.0
    if axis == "x":
        rows = [[zero, h, h], [h, q, h + q], [h, h - q, q]]
    elif axis == "y":
        rows = [[q, h, h - q], [h, zero, h], [h + q, h, q]]
    else:
        rows = [[q, h + q, h], [h - q, q, h], [h, h, zero]]
    if is_symbolic(q):
        return sp.Matrix(rows)
    return np.array(rows, dtype=np.float64)


def rot_direction_cosines(axis: str, q):
    """The paper's construction: the cosine of every entry of :func:`direction_angles`.

    Note that ``sympy.cos`` of a whole Matrix is *not* taken element by element, hence
    ``applyfunc``. In floating point ``cos(pi/2)`` is ``6.1e-17``, not 0.

    >>> rot_direction_cosines("z", 0.0)[0, 1]
    np.float64(6.123233995736766e-17)
    """
    angles = direction_angles(axis, q)
    if is_symbolic(angles):
        import sympy as sp

        return angles.applyfunc(sp.cos)
    return np.cos(angles)
