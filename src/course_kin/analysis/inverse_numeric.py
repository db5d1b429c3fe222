"""The numerical inverse geometric model of any robot file: damped least squares.

For a target pose ``T*`` the residual is ``e(q) = [p(q) - p*; W * log(R(q) R*^T)]`` (mm, and the
rotation vector in rad weighted by ``W`` mm per rad, :data:`ORIENTATION_WEIGHT`). Each step
solves ``(J^T J + lambda^2 I) dq = -J^T e`` with ``J`` the analytic joint Jacobian (the joint
block of the error Jacobian: q enters the model the same way as q + dq). The damping ``lambda``
keeps the step finite where ``J`` loses rank (a singularity); it shrinks after a step that lowers
the cost and grows after one that does not (Levenberg-Marquardt).

How it ends (``status``, as scipy's OptimizeResult says it):

- 0: converged, both residuals below ``tol_mm`` and ``tol_deg``;
- 1: stalled: the cost stopped decreasing with the residual left non-zero: the pose is out of
  reach (too far, or an orientation the arm cannot take), or a local minimum (try other starts);
- 2: the iteration limit was reached first (slow progress: typically near a singularity);
- 3: converged, but outside the robot's joint limits (``scheme.joint_limits``).

``singular_value`` is the smallest singular value of the (weighted) Jacobian at the end: near
zero at a singularity, where some direction of the tool cannot be moved at all.

>>> import numpy as np
>>> from course_kin.numeric.pose import pose_function
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> T = pose_function(SCHEME)(np.deg2rad(PAPER_POSE_DEG))
>>> r = solve_inverse(SCHEME, T, np.deg2rad([40, 10, 20, -10, 80]))
>>> r.success, r.status, r.message
(True, 0, 'converged')
>>> np.rad2deg(r.x).round(6).tolist()
[45.0, 12.0, 22.5, -15.0, 90.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from course_kin._validate import real_array
from course_kin.model.scheme import check_scheme, lengths_or_nominal

#: Weight of a radian of orientation residual, in mm (about the arm's reach).
ORIENTATION_WEIGHT = 500.0
#: Iteration limit of one solve.
MAX_ITERATIONS = 200

MESSAGES = {0: "converged", 1: "stalled: the residual stopped decreasing above the tolerance "
            "(out of reach, or a local minimum: try another start)",
            2: "iteration limit reached (slow progress, typically near a singularity)",
            3: "converged outside the joint limits"}


@dataclass(frozen=True)
class InverseResult:
    """One solve of the numerical inverse, and how it was reached.

    ``x``: the joint values (radians, mm for a prismatic joint); ``success`` (status 0);
    ``status`` and ``message`` (see the module); ``iterations``; ``residual_mm`` and
    ``residual_deg``: the tool's distance and angle from the target at ``x``;
    ``singular_value``: the smallest singular value of the weighted Jacobian at ``x``.
    """

    x: np.ndarray
    success: bool
    status: int
    message: str
    iterations: int
    residual_mm: float
    residual_deg: float
    singular_value: float


def _residual(fk, q, l, p_t, R_t, w):  # noqa: E741
    from course_kin.numeric.pose_error import rotation_vector

    T = fk(q[None, :], l)[0]
    r = np.concatenate([T[:3, 3] - p_t, w * rotation_vector(T[:3, :3] @ R_t.T)])
    return r if w else r[:3]


def _jacobian(scheme, q, l, w):  # noqa: E741
    from course_kin.analysis.calibration.rank import error_jacobian

    J = error_jacobian(scheme, q[None, :], l)[0, :, :scheme.n_joints]
    return np.vstack([J[:3], w * J[3:]]) if w else J[:3]


def _limits_ok(scheme, q) -> bool:
    limits = scheme.joint_limits
    return limits is None or all(band is None or band[0] - 1e-12 <= v <= band[1] + 1e-12
                                 for v, band in zip(q, limits, strict=True))


def solve_inverse(scheme, T, q0=None, *, l=None, orientation: bool = True,  # noqa: E741
                  tol_mm: float = 1e-9, tol_deg: float = 1e-7,
                  max_iterations: int = MAX_ITERATIONS) -> InverseResult:
    """The joint values putting the tool of ``scheme`` at the pose ``T`` (4 x 4, mm), by damped
    least squares from ``q0`` (radians, default zeros); ``orientation=False`` asks for the
    position only. Revolute results are wrapped into (-pi, pi]. See the module for the method
    and the meaning of ``status``."""
    from course_kin.numeric.pose import pose_function
    from course_kin.numeric.pose_error import check_rotations

    check_scheme(scheme)
    n = scheme.n_joints
    T = real_array(T, (4, 4), "T")
    if T.ndim != 2:
        raise ValueError(f"T: expected one 4 x 4 pose, got shape {T.shape}")
    R_t = check_rotations(T[:3, :3]) if orientation else np.eye(3)
    q = np.zeros(n) if q0 is None else real_array(q0, (n,), "q0").astype(float).copy()
    if q.ndim != 1:
        raise ValueError(f"q0: expected one start of {n} values, got shape {q.shape}")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    fk = pose_function(scheme)
    w = ORIENTATION_WEIGHT if orientation else 0.0
    p_t = T[:3, 3]
    r = _residual(fk, q, l, p_t, R_t, w)
    cost, lam, status, it = r @ r, 1e-6, 2, 0
    tol = min(tol_mm, math.radians(tol_deg) * w if w else tol_mm)
    while it < max_iterations:
        if math.sqrt(cost) < tol:
            status = 0
            break
        it += 1
        J = _jacobian(scheme, q, l, w)
        A = J.T @ J
        scale = max(np.trace(A) / n, 1e-30)
        step = -np.linalg.solve(A + lam * scale * np.eye(n), J.T @ r)
        trial = q + step
        r_new = _residual(fk, trial, l, p_t, R_t, w)
        if r_new @ r_new < cost:
            q, r, cost = trial, r_new, r_new @ r_new
            lam = max(lam / 10.0, 1e-15)
            if np.max(np.abs(step)) < 1e-14:
                status = 1
                break
        else:
            lam *= 10.0
            if lam > 1e8:
                status = 1
                break
    pos = float(np.linalg.norm(r[:3]))
    ang = float(np.degrees(np.linalg.norm(r[3:]) / w)) if w else 0.0
    if pos < tol_mm and (not w or ang < tol_deg):
        status = 0
    turns = ~np.array(scheme.prismatic, dtype=bool)
    q = np.where(turns, (q + math.pi) % (2 * math.pi) - math.pi, q)
    if status == 0 and not _limits_ok(scheme, q):
        status = 3
    sv = float(np.linalg.svd(_jacobian(scheme, q, l, w), compute_uv=False)[-1])
    return InverseResult(q, status == 0, status, MESSAGES[status], it, pos, ang, sv)


def all_inverses(scheme, T, *, starts: int = 24, seed: int = 0, l=None,  # noqa: E741
                 orientation: bool = True) -> list[InverseResult]:
    """The distinct converged solutions from ``starts`` random starts (seeded, uniform over
    the joint limits or over [-pi, pi] and [-500, 500] mm): a numerical search for every
    solution, which may miss some (a closed form, where one exists, does not).

    >>> import numpy as np
    >>> from course_kin.numeric.pose import pose_function
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> T = pose_function(SCHEME)(np.deg2rad([45, 12, 22.5, -15, 90]))
    >>> len(all_inverses(SCHEME, T, starts=12))        # both elbows (notebook 13)
    2
    """
    check_scheme(scheme)
    rng = np.random.default_rng(seed)
    limits = scheme.joint_limits
    low = np.array([-500.0 if p else -math.pi for p in scheme.prismatic])
    high = -low
    if limits is not None:
        for j, band in enumerate(limits):
            if band is not None:
                low[j], high[j] = band
    found: list[InverseResult] = []
    for _ in range(starts):
        r = solve_inverse(scheme, T, rng.uniform(low, high), l=l, orientation=orientation)
        if r.status in (0, 3) and not any(_same(r.x, f.x) for f in found):
            found.append(r)
    return sorted(found, key=lambda f: (f.status, tuple(np.round(f.x, 9))))


def _same(a, b) -> bool:
    d = np.abs((a - b + math.pi) % (2 * math.pi) - math.pi)
    return bool(np.max(d) < 1e-6)
