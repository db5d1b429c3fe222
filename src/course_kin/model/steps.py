"""The constant steps of a link, its joint axis, and their matrices (sympy, exact; numpy).

A link (:class:`course_kin.model.scheme.Link`) is

    T_(i-1)_i = before . Trans(offset) . Motion(axis, q) . Rot(rotation_deg) . after

where ``before`` and ``after`` are tuples of constant steps, each one of

- ``("trans", (x, y, z))``: a translation, entries numbers (mm) or length names (``"-a2"``);
- ``("rot", axis, deg)``: a rotation about ``"x"``, ``"y"`` or ``"z"`` by ``deg`` degrees;
- ``("rpy", (roll, pitch, yaw))``: radians, ``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's rule);
- ``("matrix", (r11, r12, ..., r33))``: a rotation matrix, row by row (orthonormal, det +1).

The joint's ``axis`` is ``"x"``, ``"y"``, ``"z"`` or any non-zero vector of three numbers (made a
unit vector; a positive coordinate axis given as a vector becomes its letter).

Exactness in sympy: degrees become multiples of ``pi`` (90 -> ``pi/2``); radians that equal a
multiple of ``pi/12`` to the last bit of a float become it (``1.5707963267948966`` -> ``pi/2``),
any other as the rational its decimal reads (``1.5708`` -> ``3927/2500``), so that the symbolic
and the numeric chain agree with the numbers as written.

>>> rotation_exact(("rpy", (0.0, 0.0, 1.5707963267948966)))
Matrix([
[0, -1, 0],
[1,  0, 0],
[0,  0, 1]])
>>> axis_vector((0, 0, 2.0))
'z'
"""

from __future__ import annotations

import math
import numbers

import numpy

from course_kin._validate import is_finite_number
from course_kin.model.rotations import AXES, rot

#: The kinds of constant step.
STEP_KINDS = ("trans", "rot", "rpy", "matrix")
#: How far from orthonormal a ``matrix`` step may be (entries given to about 10 digits).
ORTHONORMAL_TOL = 1e-9



def axis_vector(axis):
    """The joint axis checked: ``'x'``, ``'y'``, ``'z'`` or a tuple of three floats of norm 1.

    A vector along a positive coordinate axis becomes its letter (exact everywhere after).

    >>> axis_vector("x"), axis_vector((0, 3.0, 4.0))
    ('x', (0.0, 0.6, 0.8))
    """
    if isinstance(axis, str):
        if axis not in AXES:
            raise ValueError(f"Link axis: expected 'x', 'y', 'z', a vector or None, got {axis!r}")
        return axis
    if (not isinstance(axis, tuple | list) or len(axis) != 3
            or not all(is_finite_number(v) for v in axis)):
        raise ValueError(f"Link axis: expected 'x', 'y', 'z' or 3 finite numbers, got {axis!r}")
    norm = math.sqrt(sum(float(v) ** 2 for v in axis))
    if not norm > 1e-9:
        raise ValueError(f"Link axis: expected a non-zero vector, got {axis!r}")
    unit = tuple(float(v) / norm for v in axis)
    for letter, e in zip(AXES, numpy.eye(3), strict=True):
        if unit == tuple(e):
            return letter
    return unit


def check_step(step, where: str = "step"):
    """``step`` if it is one of the constant steps above, else a one-line ValueError.

    >>> check_step(("rot", "x", 90))
    ('rot', 'x', 90)
    >>> try:
    ...     check_step(("rot", "w", 90), "link 2 before")
    ... except ValueError as exc:
    ...     print(str(exc)[:22], "...", str(exc)[-20:])
    link 2 before: expecte ... got ('rot', 'w', 90)
    """
    ok = isinstance(step, tuple) and step and step[0] in STEP_KINDS and _SHAPES[step[0]](step)
    if not ok:
        raise ValueError(f"{where}: expected ('trans', (x, y, z)), ('rot', axis, deg), "
                         f"('rpy', (r, p, y)) or ('matrix', 9 numbers), got {step!r}")
    if step[0] == "matrix":
        R = numpy.array(step[1], dtype=float).reshape(3, 3)
        if numpy.abs(R @ R.T - numpy.eye(3)).max() > ORTHONORMAL_TOL or numpy.linalg.det(R) < 0:
            raise ValueError(f"{where}: expected a rotation matrix (orthonormal to "
                             f"{ORTHONORMAL_TOL:g}, determinant +1), got {step[1]!r}")
    return step


def _numbers(values, count: int, names: bool = False) -> bool:
    """Whether ``values`` is a tuple of ``count`` finite numbers (or length names)."""
    return (isinstance(values, tuple) and len(values) == count
            and all((names and isinstance(v, str)) or is_finite_number(v) for v in values))


#: The shape of each kind of step (its numbers checked; a matrix's rotation checked apart).
_SHAPES = {
    "trans": lambda step: len(step) == 2 and _numbers(step[1], 3, names=True),
    "rot": lambda step: len(step) == 3 and step[1] in AXES and is_finite_number(step[2]),
    "rpy": lambda step: len(step) == 2 and _numbers(step[1], 3),
    "matrix": lambda step: len(step) == 2 and _numbers(step[1], 9),
}


# --- exact numbers for sympy ----------------------------------------------------------------------

def exact_rational(value):
    """A number as sympy reads its decimal: ``0.425`` -> ``17/40`` (ints stay ints).

    >>> exact_rational(0.425), exact_rational(3)
    (17/40, 3)
    """
    import sympy

    if isinstance(value, numbers.Integral):
        return sympy.Integer(int(value))
    return sympy.Rational(repr(float(value)))


def exact_degrees(angle):
    """An angle in degrees as an exact sympy multiple of pi (90 -> pi/2, 22.5 -> pi/8), from its
    decimal digits (:func:`exact_rational`): ``nsimplify`` gives the same for such numbers but
    searches for a closed form first, most of a cold start for a robot with non-round angles.

    >>> exact_degrees(90), exact_degrees(22.5), exact_degrees(0.1)
    (pi/2, pi/8, pi/1800)
    """
    import sympy

    return exact_rational(angle) * sympy.pi / 180


def exact_radians(angle):
    """An angle in radians, exact: a multiple of pi/12 (or pi/8) when the float is one to the
    last bit or two, else the rational its decimal reads.

    >>> import math
    >>> exact_radians(math.pi / 2), exact_radians(1.5708)
    (pi/2, 3927/2500)
    """
    import sympy

    x = float(angle)
    if x == 0:
        return sympy.Integer(0)
    for m in (1, 2, 3, 4, 6, 8, 12):
        k = round(x * m / math.pi)
        if k and abs(k * math.pi / m - x) <= 4 * math.ulp(x):
            return sympy.Rational(k, m) * sympy.pi
    return exact_rational(x)


def rotation_exact(step):
    """The 3 x 3 sympy rotation of a ``rot``, ``rpy`` or ``matrix`` step.

    >>> rotation_exact(("rot", "z", 90))
    Matrix([
    [0, -1, 0],
    [1,  0, 0],
    [0,  0, 1]])
    """
    import sympy

    kind = step[0]
    if kind == "rot":
        return rot(step[1], exact_degrees(step[2]))
    if kind == "rpy":
        r, p, y = (exact_radians(v) for v in step[1])
        return rot("z", y) @ rot("y", p) @ rot("x", r)
    return sympy.Matrix(3, 3, [exact_rational(v) for v in step[1]])


def rotation_float(step) -> numpy.ndarray:
    """The 3 x 3 float64 rotation of a ``rot``, ``rpy`` or ``matrix`` step.

    >>> rotation_float(("rot", "z", 90)).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    kind = step[0]
    if kind == "rot":
        return rot(step[1], math.radians(float(step[2])))
    if kind == "rpy":
        r, p, y = (float(v) for v in step[1])
        return rot("z", y) @ rot("y", p) @ rot("x", r)
    return numpy.array(step[1], dtype=float).reshape(3, 3)


# --- motions about or along a general axis -----------------------------------------------------

def unit_exact(axis):
    """The axis as a sympy column: exact for a letter; for a general vector (already unit in
    floating point) the rationals its components read, so that no square root of a huge
    integer reaches the generated code.

    >>> unit_exact("y").T
    Matrix([[0, 1, 0]])
    """
    import sympy

    if isinstance(axis, str):
        return sympy.Matrix([int(axis == a) for a in AXES])
    return sympy.Matrix([exact_rational(c) for c in unit_float(axis)])


def unit_float(axis) -> numpy.ndarray:
    """The axis as a float64 unit vector (a letter or any non-zero vector).

    >>> unit_float((0, 3, 4)).tolist(), unit_float("z").tolist()
    ([0.0, 0.6, 0.8], [0.0, 0.0, 1.0])
    """
    if isinstance(axis, str):
        return numpy.array([float(axis == a) for a in AXES])
    v = numpy.array(axis, dtype=float)
    return v / numpy.linalg.norm(v)


def turn_exact(axis, q):
    """The rotation by ``q`` about ``axis`` (Rodrigues' formula for a general axis), sympy.

    >>> import sympy
    >>> q = sympy.Symbol("q")
    >>> turn_exact("x", q)
    Matrix([
    [1,      0,       0],
    [0, cos(q), -sin(q)],
    [0, sin(q),  cos(q)]])
    >>> turn_exact((0.0, 0.6, 0.8), sympy.pi)[0, 0]            # a half turn about a general axis
    -1
    """
    import sympy

    if isinstance(axis, str):
        return rot(axis, q)
    k = unit_exact(axis)
    K = sympy.Matrix([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return sympy.cos(q) * sympy.eye(3) + sympy.sin(q) * K + (1 - sympy.cos(q)) * (k @ k.T)


def turn_float(axis, q: float) -> numpy.ndarray:
    """The rotation by ``q`` (radians) about ``axis``, float64.

    >>> import math
    >>> (turn_float((0.0, 0.0, 2.0), math.pi / 2) @ [1.0, 0.0, 0.0]).round(12).tolist()
    [0.0, 1.0, 0.0]
    """
    if isinstance(axis, str):
        return rot(axis, q)
    k = unit_float(axis)
    K = numpy.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return math.cos(q) * numpy.eye(3) + math.sin(q) * K + (1 - math.cos(q)) * numpy.outer(k, k)
