"""The chain of situation matrices a kinematic scheme defines (symbolic and numeric).

Each link carries its frame relative to the one before by one rule, the same for every link,
stated once in :mod:`course_kin.model.scheme`: ``T_(i-1)_i = before . Trans(offset) .
Motion(axis, q_j) . Rot(fixed axis, fixed angle) . after``, the errors entering as ``q + dq``
and ``l + dl``. This module builds those matrices, in sympy or numerically, and composes them.

The same generic code serves every robot: the FANUC LR Mate 100iB is just one scheme
(:mod:`course_kin.robots.fanuc_lr_mate_100ib`), read from a robot file like any other
(:mod:`course_kin.model.robot_files`); Denavit-Hartenberg tables become schemes in
:mod:`course_kin.model.dh`.

>>> import numpy, sympy
>>> arm = KinematicScheme(
...     name="planar 2R", lengths=("l1", "l2"), nominal_lengths=(1.0, 1.0),
...     links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)), Link(None, None, ("l2", 0, 0))))
>>> frames = compose(link_matrices(arm))
>>> sympy.simplify(frames[-1][0, 3])
l1*cos(q1) + l2*cos(q1 + q2)
>>> [T[:3, 3].round(6).tolist() for T in chain_numeric(arm, [0.0, numpy.pi / 2])]
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]

A prismatic joint moves along its axis by q (mm); a fixed rotation of 90 degrees is exact:

>>> slide = KinematicScheme(
...     name="slide", lengths=("h",), nominal_lengths=(100.0,),
...     links=(Link("z", 1, (0, 0, "h"), kind="prismatic", rotation_deg=("x", 90)),))
>>> link_matrices(slide)[0]
Matrix([
[1, 0,  0,      0],
[0, 0, -1,      0],
[0, 1,  0, h + q1],
[0, 0,  0,      1]])
>>> slide.joint_kinds, slide.joint_units
(('prismatic',), ('mm',))
"""
from __future__ import annotations

import math

import numpy

from course_kin._validate import real_array
from course_kin.model.rotations import rot
from course_kin.model.scheme import KinematicScheme, Link, lengths_or_nominal  # noqa: F401
from course_kin.model.steps import (
    exact_degrees,
    exact_rational,
    rotation_exact,
    rotation_float,
    turn_exact,
    turn_float,
    unit_exact,
    unit_float,
)
from course_kin.model.transforms import situation

_exact_degrees = exact_degrees
#: A robot file's number as an exact rational from its decimal digits (no nsimplify search).
_exact = exact_rational


def _offset_entry(entry, lengths: dict):
    if isinstance(entry, str):
        sign = -1 if entry.startswith("-") else 1
        return sign * lengths[entry.removeprefix("-")]
    return entry


def _steps_exact(steps, lengths: dict):
    """The product of constant steps as one sympy 4 x 4 matrix (None when there are none)."""
    import sympy

    out = None
    for step in steps:
        if step[0] == "trans":
            T = situation(sympy.eye(3), sympy.Matrix(
                [_offset_entry(e, lengths) if isinstance(e, str) else exact_rational(e)
                 for e in step[1]]))
        else:
            T = situation(rotation_exact(step), sympy.zeros(3, 1))
        out = T if out is None else out @ T
    return out


def _steps_float(steps, lengths: dict):
    out = None
    for step in steps:
        if step[0] == "trans":
            T = situation(numpy.eye(3), [float(_offset_entry(e, lengths)) for e in step[1]])
        else:
            T = situation(rotation_float(step), numpy.zeros(3))
        out = T if out is None else out @ T
    return out


def _framed(T, before, after):
    if before is not None:
        T = before @ T
    if after is not None:
        T = T @ after
    return T


def link_constants(scheme: KinematicScheme, l=None) -> list[tuple]:  # noqa: E741
    """Per link, the constant parts around its motion, floats: ``(A, B)`` (4 x 4 each) with
    ``T_(i-1)_i = A . Motion(axis, q) . B``, ``A = before . Trans(offset)`` and
    ``B = Rot(rotation_deg) . after``, at the lengths ``l`` (mm, default nominal). What a
    numeric model that inserts its own transforms beside the motion builds on.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> A, B = link_constants(SCHEME)[0]
    >>> A[:3, 3].tolist(), B.shape
    ([0.0, 0.0, 350.0], (4, 4))
    """
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    lengths = dict(zip(scheme.lengths, (float(v) for v in l), strict=True))
    out = []
    for link in scheme.links:
        p = numpy.array([float(_offset_entry(e, lengths)) for e in link.offset])
        R = numpy.eye(3)
        if link.rotation_deg is not None:
            axis, angle = link.rotation_deg
            R = rot(axis, math.radians(float(angle)))
        A = _framed(situation(numpy.eye(3), p), _steps_float(link.before, lengths), None)
        B = _framed(situation(R, numpy.zeros(3)), None, _steps_float(link.after, lengths))
        out.append((numpy.asarray(A, dtype=float), numpy.asarray(B, dtype=float)))
    return out


def link_matrices(scheme: KinematicScheme, q=None, l=None) -> list:  # noqa: E741
    """The symbolic situation matrices T_(i-1)_i of every link, i = 1 .. n_frames.

    ``q`` and ``l`` replace the joint and length symbols (e.g. ``q1 + dq1``); by default they are
    the scheme's own symbols.

    >>> arm = KinematicScheme(
    ...     name="planar 2R", lengths=("l1", "l2"), nominal_lengths=(1.0, 1.0),
    ...     links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)),
    ...            Link(None, None, ("l2", 0, 0))))
    >>> link_matrices(arm)[1]
    Matrix([
    [cos(q2), -sin(q2), 0, l1],
    [sin(q2),  cos(q2), 0,  0],
    [      0,        0, 1,  0],
    [      0,        0, 0,  1]])
    """
    import sympy

    q = scheme.q if q is None else tuple(q)
    l = scheme.l if l is None else tuple(l)  # noqa: E741
    if len(q) != scheme.n_joints or len(l) != len(scheme.lengths):
        raise ValueError(
            f"{scheme.name}: expected {scheme.n_joints} joint and {len(scheme.lengths)} length "
            f"values, got {len(q)} and {len(l)}"
        )
    lengths = dict(zip(scheme.lengths, l, strict=True))
    out = []
    for link in scheme.links:
        p = sympy.Matrix([_offset_entry(e, lengths) if isinstance(e, str) else _exact(e)
                          for e in link.offset])
        if link.kind == "revolute":
            R = turn_exact(link.axis, q[link.joint - 1])
        else:
            R = sympy.eye(3)
            if link.kind == "prismatic":
                p = p + unit_exact(link.axis) * q[link.joint - 1]
        if link.rotation_deg is not None:
            axis, angle = link.rotation_deg
            R = R @ rot(axis, _exact_degrees(angle))
        out.append(_framed(situation(R, p), _steps_exact(link.before, lengths),
                           _steps_exact(link.after, lengths)))
    return out


def compose(matrices, simplify=None) -> list:
    """Chain products: from ``[T_0_1, T_1_2, ...]`` the list ``[T_0_1, T_0_2, ...]``.

    ``simplify``, if given, is applied to every product (the paper simplifies after each).
    Works for sympy matrices and for numpy arrays alike.

    >>> import numpy as np
    >>> from course_kin.model.transforms import situation
    >>> step = situation(np.eye(3), [1.0, 0, 0])
    >>> [float(T[0, 3]) for T in compose([step, step, step])]  # 1, 2, 3 mm along x
    [1.0, 2.0, 3.0]
    """
    frames = []
    for T in matrices:
        current = T if not frames else frames[-1] @ T
        if simplify is not None:
            current = simplify(current)
        frames.append(current)
    return frames


def chain_numeric(scheme: KinematicScheme, q, l=None, dq=None, dl=None) -> list[numpy.ndarray]:  # noqa: E741
    """Every T_0_i for one pose, in plain floating point (no sympy): an independent path.

    ``q`` in radians (revolute joints) or mm (prismatic joints), ``l`` in mm (default: the
    nominal lengths), errors default to zero.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> frames = chain_numeric(SCHEME, np.zeros(5))
    >>> len(frames), (frames[-1][:3, 3] + 0.0).tolist()      # (0, l1 + l3 + l4, l0 + l2)
    (6, [0.0, 595.0, 600.0])
    >>> float(chain_numeric(SCHEME, np.zeros(5), dl=[2.0, 0, 0, 0, 0])[-1][2, 3])   # l0 + dl0 + l2
    602.0
    """
    n, m = scheme.n_joints, len(scheme.lengths)
    q = real_array(q, (n,), "q")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    dq = numpy.zeros(n) if dq is None else real_array(dq, (n,), "dq")
    dl = numpy.zeros(m) if dl is None else real_array(dl, (m,), "dl")
    if q.ndim != 1 or l.ndim != 1 or dq.ndim != 1 or dl.ndim != 1:
        raise ValueError(
            "chain_numeric: expected one pose (1-D arrays); batches go to numeric.pose_function"
        )
    qr, lr = q + dq, l + dl
    lengths = dict(zip(scheme.lengths, (float(v) for v in lr), strict=True))
    links = []
    for link in scheme.links:
        p = numpy.array([float(_offset_entry(e, lengths)) for e in link.offset])
        if link.kind == "revolute":
            R = turn_float(link.axis, float(qr[link.joint - 1]))
        else:
            R = numpy.eye(3)
            if link.kind == "prismatic":
                p = p + unit_float(link.axis) * float(qr[link.joint - 1])
        if link.rotation_deg is not None:
            axis, angle = link.rotation_deg
            R = R @ rot(axis, math.radians(float(angle)))
        links.append(_framed(situation(R, p), _steps_float(link.before, lengths),
                             _steps_float(link.after, lengths)))
    return compose(links)
