"""The first-order error model: how each small error moves and turns the tool.

For small errors ``e = (dq1..dq5, dl0..dl4)`` the pose error is, to first order, linear in ``e``:

.. math::

    \\delta p \\approx J_p\\, e, \\qquad \\delta w \\approx J_w\\, e,

where ``delta p = p_real - p_nominal`` (mm) and ``delta w`` is the rotation vector, in the base
frame {0}, of the small rotation with ``R_real = exp([delta w]x) R_nominal``. Both Jacobians are
derived symbolically from the error model of :func:`course_kin.model.perturbation.derive`:

- column k of ``J_p`` is ``d p / d e_k`` at ``e = 0``;
- for a small rotation ``[delta w]x = dR R^T``, so column k of ``J_w`` is
  ``vee(dR/de_k R^T)`` at ``e = 0``.

Units, as everywhere in the package: radians and mm (``J_p`` in mm/rad and mm/mm, ``J_w`` in
rad/rad and rad/mm; errors ``dq`` in radians, ``dl`` in mm; rotation vectors in radians). Only the
functions named ``*_per_deg`` give results per degree, for the tables a person reads (their ``q``
is in radians, as everywhere): :func:`error_jacobians_per_deg` gives mm per degree and mm per mm
for the position, degrees per degree and degrees per mm for the orientation, and
:func:`ranking_per_deg` ranks by a unit error of 1 deg or 1 mm. Errors are in the order of
``scheme.error_parameters`` (joints first).

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> Jp, Jw = error_jacobians(SCHEME, np.deg2rad(PAPER_POSE_DEG))
>>> Jp.shape, Jw.shape
((3, 10), (3, 10))
>>> parameter_names(SCHEME)[5], Jp[:, 5].round(6).tolist()     # dl0 lifts the tool 1 mm per mm
('dl0', [0.0, 0.0, 1.0])
>>> Jw[:, 0].round(6).tolist()                                 # dq1 turns it about z, 1 rad per rad
[0.0, 0.0, 1.0]
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from course_kin._validate import real_array
from course_kin.model.scheme import KinematicScheme, check_scheme, lengths_or_nominal
from course_kin.numeric.error_jacobians import trusted_error_jacobians


def parameter_names(scheme: KinematicScheme) -> tuple[str, ...]:
    """The names of the error parameters in Jacobian-column order: ``('dq1', ..., 'dl4')``.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> parameter_names(SCHEME)
    ('dq1', 'dq2', 'dq3', 'dq4', 'dq5', 'dl0', 'dl1', 'dl2', 'dl3', 'dl4')
    """
    return scheme.error_names


def parameter_units(scheme: KinematicScheme) -> tuple[str, ...]:
    """The unit of each error parameter inside the package: ``'rad'`` for a revolute joint,
    ``'mm'`` for a prismatic joint and for lengths (the units of :func:`error_jacobians` and
    :func:`ranking`).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> parameter_units(SCHEME)[4:6]
    ('rad', 'mm')
    """
    joints = tuple("mm" if p else "rad" for p in scheme.prismatic)
    return joints + ("mm",) * len(scheme.lengths)


def parameter_units_deg(scheme: KinematicScheme) -> tuple[str, ...]:
    """The unit of each error parameter at the edge: ``'deg'`` for a revolute joint, ``'mm'`` for
    a prismatic joint and for lengths (``scheme.joint_units``; the units of
    :func:`error_jacobians_per_deg` and :func:`ranking_per_deg`).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> parameter_units_deg(SCHEME)[:6]
    ('deg', 'deg', 'deg', 'deg', 'deg', 'mm')
    """
    return tuple(scheme.joint_units) + ("mm",) * len(scheme.lengths)


def _vee(W):
    """The vector w of a skew-symmetric matrix [w]x (entries (2,1), (0,2), (1,0))."""
    return [W[2, 1], W[0, 2], W[1, 0]]


def tidy(expr):
    """A cheap simplification for these Jacobians: ``sin^2 -> 1 - cos^2``, expand, then contract
    angle sums (:func:`course_kin.model.perturbation.contract`). Milliseconds where ``simplify``
    takes
    a tenth of a second or more.

    >>> import sympy
    >>> a, b = sympy.symbols("a b", real=True)
    >>> s, c = sympy.sin, sympy.cos
    >>> tidy(s(a)**2 * c(b)**2 + c(a)**2 * c(b)**2 + s(b)**2)
    1
    """
    import sympy
    from sympy.simplify.fu import TR5

    from course_kin.model.perturbation import contract

    return contract(TR5(sympy.expand(expr)))


@lru_cache(maxsize=16)
def symbolic_jacobians(scheme: KinematicScheme, simplify: bool = True):
    """The 3 x k position and orientation Jacobians w.r.t. the errors, symbolic in q and l.

    Units: radians and mm (``J_p`` in mm/rad and mm/mm; ``J_w`` in rad/rad and rad/mm). With
    ``simplify`` (default) every entry is tidied (``sin^2 -> 1 - cos^2``, expand, contract angle
    sums), about 0.1 s for the FANUC; without it the raw derivatives are returned (same values).
    Cached; returned as immutable matrices.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> Jp, Jw = symbolic_jacobians(SCHEME)
    >>> Jp[2, 1]
    -l2*sin(q2) + l3*cos(q2 + q3) + l4*cos(q2 + q3 + q4)
    >>> Jw[:, 4].T
    Matrix([[-sin(q1)*cos(q2 + q3 + q4), cos(q1)*cos(q2 + q3 + q4), sin(q2 + q3 + q4)]])
    """
    import sympy

    from course_kin.model.perturbation import contract, derive

    check_scheme(scheme)
    T = derive(scheme, errors=True)[-1]
    errors = scheme.error_parameters
    at_zero = {e: 0 for e in errors}
    R = sympy.Matrix(T[:3, :3])
    R0_t = R.xreplace(at_zero).T
    p = sympy.Matrix(T[:3, 3])
    Jp = p.jacobian(errors).xreplace(at_zero)
    columns = [_vee(R.diff(e).xreplace(at_zero) * R0_t) for e in errors]
    Jw = sympy.Matrix(columns).T
    if simplify:
        Jp = Jp.applyfunc(contract)
        Jw = Jw.applyfunc(tidy)
    return sympy.ImmutableMatrix(Jp), sympy.ImmutableMatrix(Jw)


def edge_scales(scheme: KinematicScheme) -> tuple[np.ndarray, np.ndarray]:
    """Column factors from the internal units to the edge units, for J_p and J_w.

    A revolute joint's error is in radians inside and degrees at the edge; a prismatic joint's
    and a length's are mm on both sides. So, per column: ``J_p`` (mm per unit error) is
    multiplied by pi/180 for a revolute joint (mm/rad -> mm/deg), by 1 otherwise; ``J_w`` (rad per
    unit error) by 180/pi more, for its result in degrees (rad/rad = deg/deg for a revolute joint,
    rad/mm -> deg/mm for the others).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> sp, sw = edge_scales(SCHEME)
    >>> round(float(sp[0]), 6), float(sp[5]), float(sw[0]), round(float(sw[5]), 4)
    (0.017453, 1.0, 1.0, 57.2958)
    """
    per_deg = math.pi / 180.0
    sp = np.array([per_deg if unit == "deg" else 1.0 for unit in parameter_units_deg(scheme)])
    return sp, sp / per_deg


def error_jacobians(scheme: KinematicScheme, q, l=None):  # noqa: E741
    """Position and orientation Jacobians w.r.t. the errors at joint values ``q`` (radians; mm
    for a prismatic joint).

    ``q`` of shape (n,) or (N, n); ``l`` (mm, default nominal) one vector or one per pose.
    Returns ``(J_p, J_w)``, each (3, k) or (N, 3, k): ``J_p`` in mm/rad (revolute joint errors)
    and mm/mm (prismatic joint and length errors), ``J_w`` in rad/rad and rad/mm
    (:func:`parameter_units`). Columns follow :func:`parameter_names`.
    """
    check_scheme(scheme)
    q = real_array(q, (scheme.n_joints,), "q")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    batch = np.broadcast_shapes(q.shape[:-1], l.shape[:-1])
    if len(batch) > 1:
        raise ValueError(f"expected one pose or a batch of shape (N, k), got batch shape {batch}")
    return trusted_error_jacobians(scheme, q, l)


def error_jacobians_per_deg(scheme: KinematicScheme, q, l=None):  # noqa: E741
    """:func:`error_jacobians` per degree, the units of the tables: ``J_p`` in mm/deg and mm/mm,
    ``J_w`` in deg/deg and deg/mm, per :func:`parameter_units_deg`. The joint values ``q`` are in
    radians (mm for a prismatic joint) and ``l`` in mm, as everywhere.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> Jp, Jw = error_jacobians_per_deg(SCHEME, np.zeros(5))
    >>> Jw[:, 0].round(12).tolist()                   # dq1 turns the tool 1 deg per deg about z
    [0.0, 0.0, 1.0]
    """
    Jp, Jw = error_jacobians(scheme, q, l)
    sp, sw = edge_scales(scheme)
    return Jp * sp, Jw * sw


def error_vector(scheme: KinematicScheme, dq=None, dl=None) -> np.ndarray:
    """The errors as one vector (or rows) in Jacobian order, radians and mm; missing parts 0.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> error_vector(SCHEME, dl=[1, 0, 0, 0, 0]).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    """
    check_scheme(scheme)
    n, m = scheme.n_joints, len(scheme.lengths)
    dq = np.zeros(n) if dq is None else real_array(dq, (n,), "dq")
    dl = np.zeros(m) if dl is None else real_array(dl, (m,), "dl")
    batch = np.broadcast_shapes(dq.shape[:-1], dl.shape[:-1])
    return np.concatenate([np.broadcast_to(dq, batch + (n,)), np.broadcast_to(dl, batch + (m,))],
                          axis=-1)


def _errors(scheme: KinematicScheme, errors) -> np.ndarray:
    return real_array(errors, (check_scheme(scheme).n_errors,), "errors")


def linear_pose_error(scheme: KinematicScheme, q, errors, l=None):  # noqa: E741
    """The first-order prediction ``(J_p e, J_w e)``: position (mm) and rotation vector (rad).

    ``errors`` in Jacobian order, radians and mm, shape (k,) or (N, k) (see
    :func:`error_vector`); ``q`` in radians, one pose.
    """
    e = _errors(scheme, errors)
    Jp, Jw = error_jacobians(scheme, q, l)
    if Jp.ndim != 2:
        raise ValueError("q: expected one pose of shape (n,), got a batch")
    return e @ Jp.T, e @ Jw.T


def exact_pose_error(scheme: KinematicScheme, q, errors, l=None):  # noqa: E741
    """The exact pose error of the full model: ``p_real - p_nominal`` (mm) and the base-frame
    rotation vector from nominal to real (rad), for errors in Jacobian order (rad, mm).

    ``errors`` of shape (k,) or (N, k); ``q`` in radians, one pose (or a batch matching N).
    The measures are :func:`course_kin.numeric.pose_error.position_error` and
    :func:`course_kin.numeric.pose_error.orientation_error`.

    >>> import numpy as np
    >>> from course_kin.robots import fanuc_lr_mate_100ib as fanuc
    >>> dq5 = error_vector(fanuc.SCHEME, dq=[0, 0, 0, 0, 0.01])  # the last joint turns 0.01 rad
    >>> dp, dw = exact_pose_error(fanuc.SCHEME, np.zeros(5), dq5)
    >>> round(float(np.linalg.norm(dp)), 12), round(float(np.linalg.norm(dw)), 12)
    (0.0, 0.01)
    """
    from course_kin.numeric.pose import pose_function
    from course_kin.numeric.pose_error import orientation_error, position_error

    e = _errors(scheme, errors)
    n = scheme.n_joints
    fk = pose_function(scheme)
    nominal = fk(q, l, np.zeros(n), np.zeros(e.shape[-1] - n))  # one compiled model for both
    real = fk(q, l, e[..., :n], e[..., n:])
    return position_error(nominal, real), orientation_error(nominal, real)


def _ranked(scheme, Jp, Jw, units) -> list[dict]:
    if Jp.ndim != 2:
        raise ValueError("q: expected one pose of shape (n,), got a batch")
    pos = np.linalg.norm(Jp, axis=0)
    rot = np.linalg.norm(Jw, axis=0)
    rows = [
        {"name": name, "unit": unit, "position": float(a), "orientation": float(b)}
        for name, unit, a, b in zip(parameter_names(scheme), units, pos, rot, strict=True)
    ]
    return sorted(rows, key=lambda r: (-round(r["position"], 12), -round(r["orientation"], 12)))


def ranking(scheme: KinematicScheme, q, l=None) -> list[dict]:  # noqa: E741
    """The error parameters ranked by how far a unit error (1 rad or 1 mm) moves the tool.

    Each entry: ``name``, ``unit`` (``'rad'`` or ``'mm'``, :func:`parameter_units`),
    ``position`` (mm per unit, the length of the J_p column) and ``orientation`` (rad per unit,
    the length of the J_w column). Sorted by ``position``, then ``orientation``, largest first. A
    radian is a large joint error: for the ranking a person reads (per degree) see
    :func:`ranking_per_deg`.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> top = ranking(SCHEME, np.zeros(5))[0]      # stretched out: l1 + l3 + l4 = 595 mm lever
    >>> top["name"], top["unit"], round(top["position"], 9)
    ('dq1', 'rad', 595.0)
    """
    Jp, Jw = error_jacobians(scheme, q, l)
    return _ranked(scheme, Jp, Jw, parameter_units(scheme))


def ranking_per_deg(scheme: KinematicScheme, q, l=None) -> list[dict]:  # noqa: E741
    """:func:`ranking` per 1 deg (revolute joints) or 1 mm (prismatic joints, lengths), at joint
    values ``q`` in radians (mm for a prismatic joint): ``position``
    in mm per deg or mm per mm, ``orientation`` in deg per deg or deg per mm; ``unit`` is
    ``'deg'`` or ``'mm'`` (:func:`parameter_units_deg`).

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> top = ranking_per_deg(SCHEME, np.zeros(5))[0]  # 595 mm lever: 595 pi / 180 mm a degree
    >>> top["name"], top["unit"], round(top["position"] - 595 * np.pi / 180, 12)
    ('dq1', 'deg', 0.0)
    """
    Jp, Jw = error_jacobians_per_deg(scheme, q, l)
    return _ranked(scheme, Jp, Jw, parameter_units_deg(scheme))
