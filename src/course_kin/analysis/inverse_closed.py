"""The closed-form inverse geometric model of the FANUC LR Mate 100iB (and of every robot file
with its kinematic scheme): the joint values that put the tool at a given pose, every solution.

The scheme (the paper's, notebook 03): joints about z, x, x, x, y; the shoulder at height l0 and
l1 ahead of joint 1's axis, the upper arm l2, the forearm l3, the tool point l4 along the axis of
joint 5. Derived from the direct model:

- orientation: ``R = Rz(q1) Rx(s) Ry(q5)`` with ``s = q2 + q3 + q4``; the tool's y axis (column
  2 of R) is ``(-sin q1 cos s, cos q1 cos s, sin s)``, so ``sin s = R[2, 1]``,
  ``q1 = atan2(-R[0, 1], R[1, 1])``, ``q5 = atan2(-R[2, 0], R[2, 2])`` (for cos s > 0; the other
  branch is ``q1 + pi``, ``pi - s``, ``q5 + pi``, the same rotation);
- the wrist point ``w = p - l4 * R[:, 1]`` (the tool point lies on joint 5's axis, l4 from it);
- every point of the arm lies in the vertical plane through joint 1's axis turned by q1: the
  wrist's distance from that plane, ``cos q1 w_x + sin q1 w_y``, must be zero. That is the fifth
  equation a 5-axis arm imposes on a 6-dimensional pose: its reachable poses form a
  5-dimensional set, and a pose off it has no solution (status 1);
- in that plane, from the shoulder, the wrist is at ``(Y, Z)`` with
  ``Y^2 + Z^2 = l2^2 + l3^2 + 2 l2 l3 sin q3`` (the law of cosines: the elbow angle between upper
  arm and forearm is ``90 deg + q3``): two elbow solutions ``q3`` and ``pi - q3``, none when the
  wrist is nearer than ``|l2 - l3|`` or farther than ``l2 + l3`` (status 2);
- ``(Y, Z)`` is ``(l3 cos q3, l2 + l3 sin q3)`` turned by q2: ``q2 = atan2(Z, Y) - atan2(l2 +
  l3 sin q3, l3 cos q3)``; then ``q4 = s - q2 - q3``.

Up to four solutions (two orientation branches times two elbows). When the tool's y axis is
vertical (cos s = 0) the orientation fixes only a combination of q1 and q5: q1 is then taken
from the wrist point's direction (and if the wrist is on joint 1's axis too, infinitely many
solutions exist: q1 = 0 is reported, status 3). Every solution is checked with the direct model
(``residual_mm``, ``residual_deg``).

>>> import numpy as np
>>> from course_kin.numeric.pose import pose_function
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> T = pose_function(SCHEME)(np.deg2rad(PAPER_POSE_DEG))
>>> r = closed_form_inverse(SCHEME, T)
>>> r.success, r.status, r.elbow           # the reach-back branch is too far here
(True, 0, ('up', 'down'))
>>> r.solutions_deg.round(4).tolist()
[[45.0, 12.0, 22.5, -15.0, 90.0], [45.0, -50.6157, 157.5, -87.3843, 90.0]]
>>> bool(r.residual_mm.max() < 1e-9)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from course_kin._validate import real_array
from course_kin.model.scheme import check_scheme, lengths_or_nominal

#: A wrist farther than this from the arm's plane (mm) makes the pose unreachable (status 1).
PLANE_TOL_MM = 1e-6
#: |cos(q2 + q3 + q4)| below this is the vertical tool axis (q1 and q5 not separable).
VERTICAL_TOL = 1e-9

#: status -> what it says.
STATUS = {0: "solutions found", 1: "the pose is outside the 5-dimensional set this arm reaches",
          2: "the wrist point is out of the arm's reach",
          3: "infinitely many solutions (tool axis vertical, wrist on joint 1's axis)"}

_PATTERN = (("z", (0, 0, 1)), ("x", (0, 1, 0)), ("x", (0, 0, 1)), ("x", (0, 1, 0)),
            ("y", (0, 0, 0)), (None, (0, 1, 0)))


@dataclass(frozen=True)
class ClosedFormResult:
    """Every solution of the inverse and how it was reached (like scipy's OptimizeResult).

    ``solutions``: (k, 5) joint values in radians, k from 0 to 4, each within (-pi, pi];
    ``elbow``: "up" or "down" per solution (the elbow above or below the line from the
    shoulder to the wrist, for the arm reaching forward); ``residual_mm``, ``residual_deg``:
    per solution, how far the direct model puts the tool from the target; ``plane_mm``: the
    wrist's distance from the arm's plane (0 on a reachable pose); ``success``, ``status``
    (:data:`STATUS`), ``message``; ``iterations`` is 0 (no iteration: a closed form).
    """

    solutions: np.ndarray
    elbow: tuple[str, ...]
    residual_mm: np.ndarray
    residual_deg: np.ndarray
    plane_mm: float
    success: bool
    status: int
    message: str
    iterations: int = 0
    within_limits: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    @property
    def solutions_deg(self) -> np.ndarray:
        """The solutions in degrees."""
        return np.rad2deg(self.solutions)


def arm_lengths(scheme, l=None) -> tuple[float, ...]:  # noqa: E741
    """(l0, l1, l2, l3, l4) in mm of a scheme shaped like the FANUC's, or ValueError saying
    where it differs (the closed form holds for that shape only; use the numerical inverse).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> arm_lengths(SCHEME)
    (350.0, 150.0, 250.0, 220.0, 225.0)
    """
    check_scheme(scheme)
    values = dict(zip(scheme.lengths, lengths_or_nominal(scheme, l).tolist(), strict=True))
    links = scheme.links
    if len(links) != len(_PATTERN):
        raise ValueError(f"{scheme.name}: expected the FANUC's 6 links (joints about z, x, x, "
                         f"x, y and a tool link), got {len(links)} links")
    out = []
    for i, (link, (axis, place)) in enumerate(zip(links, _PATTERN, strict=True), start=1):
        entries = [values[e] if isinstance(e, str) and e in values
                   else (-values[e[1:]] if isinstance(e, str) else float(e)) for e in link.offset]
        shape_ok = (link.axis == axis and link.kind in (None, "revolute", "fixed")
                    and link.rotation_deg is None and not link.before and not link.after
                    and all(entries[k] == 0 for k in range(3) if not place[k]))
        if not shape_ok:
            raise ValueError(f"{scheme.name}: link {i} is not the FANUC's (expected a joint "
                             f"about {axis or 'nothing'} with its offset along "
                             f"{'xyz'[place.index(1)] if 1 in place else 'none'}); use "
                             "the numerical inverse")
        if 1 in place:
            out.append(entries[place.index(1)])
    return tuple(float(v) for v in out)


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def _branches(R, w):
    """The orientation branches (q1, s, q5): two, or from the wrist when the tool axis is
    vertical; the flag says whether infinitely many solutions exist."""
    c_s = math.hypot(R[0, 1], R[1, 1])
    if c_s > VERTICAL_TOL:
        q1 = math.atan2(-R[0, 1], R[1, 1])
        s = math.atan2(R[2, 1], c_s)
        q5 = math.atan2(-R[2, 0], R[2, 2])
        return [(q1, s, q5), (q1 + math.pi, math.pi - s, q5 + math.pi)], False
    s = math.copysign(math.pi / 2, R[2, 1])
    many = math.hypot(w[0], w[1]) < PLANE_TOL_MM
    q1 = 0.0 if many else math.atan2(-w[0], w[1])
    out = []
    for a in (q1, q1 + math.pi):
        # Ry(q5) = Rx(s)^T Rz(a)^T R: its entries (0, 0) and (0, 2) are cos q5 and sin q5
        M = _rx(s).T @ _rz(a).T @ R
        out.append((a, s, math.atan2(M[0, 2], M[0, 0])))
    return out, many


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _elbows(lengths, q1, w):
    """The (q2, q3, elbow) pairs putting the wrist at ``w`` in the plane of q1; [] out of reach."""
    l0, l1, l2, l3, _ = lengths
    Y = -math.sin(q1) * w[0] + math.cos(q1) * w[1] - l1
    Z = w[2] - l0
    s3 = (Y * Y + Z * Z - l2 * l2 - l3 * l3) / (2 * l2 * l3)
    if abs(s3) > 1 + 1e-12:
        return []
    a = math.asin(max(-1.0, min(1.0, s3)))
    out = []
    for q3 in (a, math.pi - a) if abs(s3) < 1 else (a,):
        q2 = math.atan2(Z, Y) - math.atan2(l2 + l3 * math.sin(q3), l3 * math.cos(q3))
        elbow = (-l2 * math.sin(q2), l2 * math.cos(q2))      # from the shoulder, in the plane
        out.append((q2, q3, "up" if elbow[0] * Z - elbow[1] * Y < 0 else "down"))
    return out


def wrist_reach(scheme, T, l=None) -> tuple[float, float, float]:  # noqa: E741
    """For the forward branch (cos(q2 + q3 + q4) >= 0) of the target ``T``: the distance from
    the shoulder to the wrist point the arm must span (mm), and the span its upper arm and
    forearm allow, ``(needed, |l2 - l3|, l2 + l3)``, all for the lengths ``l``.

    >>> import numpy as np
    >>> from course_kin.numeric.pose import pose_function
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> needed, low, high = wrist_reach(SCHEME, pose_function(SCHEME)(np.zeros(5)))
    >>> import math
    >>> bool(abs(needed - math.hypot(250, 220)) < 1e-9), low, high   # at zero: the elbow square
    (True, 30.0, 470.0)
    """
    l0, l1, l2, l3, l4 = arm_lengths(scheme, l)
    T = real_array(T, (4, 4), "T")
    R = T[:3, :3]
    w = T[:3, 3] - l4 * R[:, 1]
    q1 = _branches(R, w)[0][0][0]
    Y = -math.sin(q1) * w[0] + math.cos(q1) * w[1] - l1
    return math.hypot(Y, w[2] - l0), abs(l2 - l3), l2 + l3


def closed_form_inverse(scheme, T, l=None, plane_tol_mm: float = PLANE_TOL_MM):  # noqa: E741
    """Every joint solution (radians) putting the tool of a FANUC-shaped ``scheme`` at the pose
    ``T`` (4 x 4, mm), for lengths ``l`` (default nominal); see the module for the derivation.

    A pose whose wrist lies within ``plane_tol_mm`` of the arm's plane is solved for the wrist
    put on the plane (its residual then shows the distance). Returns a
    :class:`ClosedFormResult`.
    """
    from course_kin.numeric.pose import pose_function
    from course_kin.numeric.pose_error import (
        check_rotations,
        orientation_error_angle,
        position_error_norm,
    )

    lengths = arm_lengths(scheme, l)
    T = real_array(T, (4, 4), "T")
    if T.ndim != 2:
        raise ValueError(f"T: expected one 4 x 4 pose, got shape {T.shape}")
    R = check_rotations(T[:3, :3])
    w = T[:3, 3] - lengths[4] * R[:, 1]
    branches, many = _branches(R, w)
    rows, elbows, plane = [], [], 0.0
    reached_plane = False
    for q1, s, q5 in branches:
        off = math.cos(q1) * w[0] + math.sin(q1) * w[1]
        plane = abs(off)
        if plane > plane_tol_mm:
            continue
        reached_plane = True
        on_plane = w - off * np.array([math.cos(q1), math.sin(q1), 0.0])
        for q2, q3, elbow in _elbows(lengths, q1, on_plane):
            rows.append(_wrap([q1, q2, q3, s - q2 - q3, q5]))
            elbows.append(elbow)
    q = np.array(rows).reshape(-1, 5)
    if len(q):
        fk = pose_function(scheme)
        reached = fk(q, lengths_or_nominal(scheme, l))
        res_mm = position_error_norm(T, reached)
        res_deg = np.degrees(orientation_error_angle(T, reached))
    else:
        res_mm = res_deg = np.zeros(0)
    status = (3 if many else 0) if len(q) else (2 if reached_plane else 1)
    message = STATUS[status]
    if status == 1:
        message += (f": the wrist point lies {plane:.6g} mm off the vertical plane its "
                    "orientation sets for the arm")
    elif status == 2:
        message += f" (upper arm and forearm span {abs(lengths[2] - lengths[3]):g} to " \
                   f"{lengths[2] + lengths[3]:g} mm from the shoulder)"
    return ClosedFormResult(q, tuple(elbows), res_mm, res_deg, plane, bool(len(q)), status,
                            message, 0, _inside(scheme, q))


def _inside(scheme, q) -> np.ndarray:
    """Per solution: within the scheme's joint limits (True when it has none)."""
    limits = scheme.joint_limits
    if limits is None:
        return np.ones(len(q), dtype=bool)
    ok = np.ones(len(q), dtype=bool)
    for j, band in enumerate(limits):
        if band is not None:
            ok &= (q[:, j] >= band[0] - 1e-12) & (q[:, j] <= band[1] + 1e-12)
    return ok
