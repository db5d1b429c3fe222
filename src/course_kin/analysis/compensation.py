"""Compensation: correct the joint commands so the real robot reaches what the program asked for.

The program asks for joint values ``q``; the nominal model says the tool should then be at
``T_nominal(q)``. The real robot (the model with the errors ``dq``, ``dl``) commanded with ``q_c``
is at ``T_real(q_c) = T(q_c + dq, l + dl)``; or the real robot is another scheme with the same
joints (``real``: a calibrated robot file, as ``calibrate --write-robot`` writes for either
error model), at ``T_real(q_c)``. The corrected command solves
``T_real(q_c) = T_nominal(q)``: position and orientation, 6 equations in n unknowns.

How: a batched Levenberg-Marquardt (Gauss-Newton with a per-pose damping that grows only when a
step fails) in numpy over all poses at once, on ``[position residual (mm); W * rotation vector
(rad)]`` with ``W = ORIENTATION_WEIGHT`` mm per rad, from ``q_c = q - dq``. The joint Jacobian of
the real robot at ``q_c`` is the error Jacobian's joint block at ``(q_c + dq, l + dl)``:
analytic. Where an exact solution exists the residual goes to zero quadratically, near the
elbow's singularity too (there the damping keeps the steps finite); a pose is called ``exact``
only when both errors are below :data:`EXACT_MM` and :data:`EXACT_DEG`. A pose without an exact
solution gets the position made exact when it can be (a position-first fit, then minimum-norm
Newton steps on the position) and is flagged, never called exact.

A command is never worse than the uncorrected one: neither its position error (the distance
from the nominal tool point) nor its orientation error (the angle of the rotation from the
nominal tool frame) is larger than the uncorrected command's. On a robot of four or five joints
(the paper's FANUC) the tool cannot take every orientation: there "worse" is judged in the same
two numbers, so where making the position exact (with the best orientation the arm reaches
there) would turn the tool further than the uncorrected command, the command with the smallest
position error among those turning it no further is returned, flagged not exact
(:func:`_never_worse`; the uncorrected command itself qualifies, so one always exists). With
three joints or fewer the position fixes the joints (up to a branch) and with them the
orientation, which is then not the arm's to correct: only the position is judged.
``largest_move`` says, per pose, how far the command moves a joint from the program's value
(rad or mm); a move above :data:`LARGE_MOVE_DEG` is far beyond any calibration's errors (a
change of branch, or a pose near a singularity) and is for a person to check.

Joint limits: ``scheme.joint_limits`` (one ``(low, high)`` per joint, radians or mm, or None for
none). A revolute joint's command is moved by whole turns into its range when it can be;
``within_limits`` flags the poses whose command still leaves it.

The solution nearest the program: where the first solve's command is not exact, leaves the
limits or moves a joint far, the solve is started again from ``q`` and from ``q - dq`` with each
revolute joint turned half a turn (where a wrist flip or an elbow's other branch lies); of the
exact commands within the limits the one moving the joints least from ``q`` is kept (a pose
without an exact solution on its branch changes branch only to come within the limits).
``near_singular`` flags a command where the joint Jacobian (orientation weighted as the solve
weighs it) has a smallest singular value below :data:`NEAR_SINGULAR` of its largest: there a
small error needs a large joint move, and the correction is only as good as the errors.

On the FANUC both errors can be removed at once away from the cases above (DESIGN.md): the
orientation depends only on q1, q2 + q3 + q4 and q5, and the length errors act in the arm's plane.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DQ_DEG, PAPER_DL_MM
>>> c = compensate(SCHEME, np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG), PAPER_DL_MM)
>>> bool(c.position_error_after < 1e-9), bool(c.orientation_error_after_deg < 1e-6), c.exact
(True, True, True)
"""

from __future__ import annotations

import math

import numpy as np

from course_kin._validate import real_array
from course_kin.analysis.calibration.rank import error_jacobian
from course_kin.analysis.compensation_result import LARGE_MOVE_DEG, CompensationResult
from course_kin.model.scheme import check_scheme, lengths_or_nominal
from course_kin.numeric.pose_error import (
    orientation_error_angle,
    position_error_norm,
    rotation_log,
)

#: Weight of a radian of orientation residual, in mm (about the arm's reach).
ORIENTATION_WEIGHT = 500.0
#: A pose is exact when the real tool is this close to the nominal one (mm, deg).
EXACT_MM = 1e-7
EXACT_DEG = 1e-6
#: Iterations of the batched solver.
ITERATIONS = 60
#: A command is near a singularity below this ratio of the smallest to the largest singular
#: value of its weighted joint Jacobian (``near_singular``).
NEAR_SINGULAR = 1e-2


class RealRobot:
    """The real robot as compensation sees it: ``reach(c)`` its tool frames (N, 4, 4) at the
    commands ``c`` (N, n), ``jacobian(c)`` its joint Jacobian there (N, 6, n: position mm,
    orientation rad, per rad or mm of each joint) and ``first`` the offset of the first guess
    (the command ``q - first``). Either the scheme with the errors ``dq``, ``dl`` (the paper's
    model: ``first = dq``), or another scheme with the same joints standing for the real robot
    (a calibrated robot file, :mod:`~course_kin.analysis.calibration.written`; ``first = 0``)."""

    def __init__(self, scheme, dq, dl, l, real=None):  # noqa: E741
        from course_kin.numeric.pose import pose_function

        n = scheme.n_joints
        if real is None:
            fk = pose_function(scheme)
            self.reach = lambda c: fk(c, l, dq, dl)
            self.jacobian = lambda c: error_jacobian(scheme, c + dq, l + dl)[:, :, :n]
            self.first = dq
        else:
            fk, own = pose_function(real), np.array(real.nominal_lengths, dtype=float)
            self.reach = lambda c: fk(c, own)
            self.jacobian = lambda c: error_jacobian(real, c, own)[:, :, :n]
            self.first = np.zeros(n)


def _residuals(robot, c, p_t, R_t, w):
    """[position (mm); w * rotation vector (rad)] of the real tool from the target; both
    rotations come from the pose functions (products of rotations, finite or refused there),
    so the logarithm is taken unchecked (the check cost a third of the log, per iteration)."""
    T = robot.reach(c)
    turn = rotation_log(T[:, :3, :3] @ np.swapaxes(R_t, 1, 2))
    return np.concatenate([T[:, :3, 3] - p_t, w[:, None] * turn], axis=1)


#: Damping factors tried at once by a pose whose last step failed (see :func:`_solve`).
AHEAD = 8


def _solve(robot, c, p_t, R_t, w, iterations=ITERATIONS):
    """Batched Levenberg-Marquardt on [position (mm); w * rotation vector (rad)], ``w`` one
    weight (mm per rad) or one per pose: per pose, a step that lowers the cost is taken and
    the damping divided by 10, one that does not is refused and the damping multiplied by 10;
    a pose stops at a zero cost, a step below 1e-15 or a damping of 1e8, after ``iterations``
    steps tried at most.

    Poses are independent, so each runs its own sequence of tries: a pose whose step failed
    stays where it was (its normal equations ``J^T J``, ``J^T r`` are kept and the Jacobian is
    evaluated only where a pose moved) and tries its next :data:`AHEAD` dampings (x10 each)
    in the same batch, keeping the first that lowers the cost, as trying them one after
    another would: the same commands, with one pose evaluation instead of up to eight
    (near convergence most tries fail)."""
    N, n = c.shape
    w = np.broadcast_to(np.asarray(w, dtype=float), (N,)).copy()
    r = _residuals(robot, c, p_t, R_t, w)
    cost = np.einsum("ij,ij->i", r, r)
    lam, tries, ahead = np.full(N, 1e-12), np.zeros(N, dtype=int), np.ones(N, dtype=int)
    todo = (cost > 1e-26) & (tries < iterations)
    normal = np.empty((N, n, n)), np.empty((N, n)), np.empty(N)   # J^T J, J^T r, its scale
    moved = np.ones(N, dtype=bool)           # the normal equations are those of another c
    while todo.any():
        idx = np.flatnonzero(todo)
        new = idx[moved[idx]]
        if new.size:
            J = robot.jacobian(c[new])
            J[:, 3:] *= w[new, None, None]
            normal[0][new] = np.swapaxes(J, 1, 2) @ J
            normal[1][new] = np.einsum("nri,nr->ni", J, r[new])
            normal[2][new] = np.maximum(np.trace(normal[0][new], axis1=1, axis2=2) / n, 1e-30)
            moved[new] = False
        rows, lams = _dampings(lam[idx], np.minimum(ahead[idx], iterations - tries[idx]))
        at = idx[rows]
        A = normal[0][at] + (lams * normal[2][at])[:, None, None] * np.eye(n)
        step = -np.linalg.solve(A, normal[1][at][:, :, None])[:, :, 0]
        trial = c[at] + step
        r_new = _residuals(robot, trial, p_t[at], R_t[at], w[at])
        cost_new = np.einsum("ij,ij->i", r_new, r_new)
        better = cost_new < cost[at]
        # per pose, its first try that lowers the cost; or, all failed, its last try
        first = np.flatnonzero(better | (np.append(rows[1:], -1) != rows))
        first = first[np.append(True, rows[first[1:]] != rows[first[:-1]])]
        took, pose = better[first], idx[rows[first]]
        tries[pose] += first - np.searchsorted(rows, rows[first]) + 1
        good, kept = pose[took], first[took]
        c[good], r[good], cost[good] = trial[kept], r_new[kept], cost_new[kept]
        moved[good] = True
        lam[pose] = np.where(took, np.maximum(lams[first] / 10.0, 1e-15), lams[first] * 10.0)
        small = np.max(np.abs(step[first]), axis=1) < 1e-15
        ahead[pose] = np.where(took & (first == np.searchsorted(rows, rows[first])), 1, AHEAD)
        todo[pose] = ((cost[pose] > 1e-26) & ~(took & small) & (lam[pose] < 1e8)
                      & (tries[pose] < iterations))
    return c


def _dampings(lam, ahead):
    """The tries of one pass: ``(rows, lams)``, for each pose (``rows`` its index, in order)
    its damping ``lam`` and then x10, x100, ... (multiplied one at a time, as the refused
    steps would), ``ahead`` of them at most and only while below 1e8 (where a pose stops)."""
    lams, counts = [lam], np.ones(len(lam), dtype=int)
    for j in range(1, int(ahead.max(initial=1))):
        nxt = lams[-1] * 10.0
        go = (j < ahead) & (nxt < 1e8) & (counts == j)
        counts += go
        lams.append(nxt)
    grid = np.stack(lams, axis=1)                     # (P, ahead) tries, by pose
    keep = np.arange(grid.shape[1]) < counts[:, None]
    return np.nonzero(keep)[0], grid[keep]


def _position_newton(robot, c, p_t, steps=6):
    """Minimum-norm Newton steps on the position alone (batched)."""
    for _ in range(steps):
        r = robot.reach(c)[:, :3, 3] - p_t
        if np.max(np.abs(r)) < 1e-12:
            break
        c = c - np.einsum("nij,nj->ni", np.linalg.pinv(robot.jacobian(c)[:, :3]), r)
    return c


def _into_limits(scheme, q, c):
    """Revolute commands moved by whole turns next to the program's value, then into the
    joint limits when that fits; returns (command, within limits per pose)."""
    turns = ~np.array(scheme.prismatic, dtype=bool)
    two_pi = 2.0 * math.pi
    c = np.where(turns, q + (c - q + math.pi) % two_pi - math.pi, c)
    limits = getattr(scheme, "joint_limits", None)
    if limits is None:
        return c, np.ones(len(c), dtype=bool)
    inside = np.ones(len(c), dtype=bool)
    for j, band in enumerate(limits):
        if band is None:
            continue
        low, high = float(band[0]), float(band[1])
        if turns[j]:
            for shift in (two_pi, -two_pi):
                moved = c[:, j] + shift
                fix = ((c[:, j] < low) | (c[:, j] > high)) & (moved >= low) & (moved <= high)
                c[fix, j] = moved[fix]
        inside &= (c[:, j] >= low - 1e-12) & (c[:, j] <= high + 1e-12)
    return c, inside


def commands(scheme, robot, q, target):
    """The corrected commands (N, n), and per pose: exact, within the joint limits; ``robot``
    a :class:`RealRobot`, ``target`` the nominal tool frames (N, 4, 4) at ``q``."""
    p_t, R_t = target[:, :3, 3], target[:, :3, :3]
    full = _solve(robot, q - robot.first, p_t, R_t, ORIENTATION_WEIGHT)
    c = full.copy()
    pos, ang = _errors(robot, target, c)
    exact = (pos < EXACT_MM) & (np.degrees(ang) < EXACT_DEG)
    if not exact.all():                      # no exact solution: the position first
        bad = np.flatnonzero(~exact)
        cb = _solve(robot, c[bad], p_t[bad], R_t[bad], 1e-3)
        cb = _position_newton(robot, cb, p_t[bad])
        pos_b = np.linalg.norm(robot.reach(cb)[:, :3, 3] - p_t[bad], axis=1)  # it decides
        keep = (pos_b < pos[bad]) | ~np.isfinite(pos[bad])
        c[bad[keep]] = cb[keep]
    c = _nearest(scheme, robot, q, c, target)
    c = _never_worse(robot, q, c, target, (full,))
    c, inside = _into_limits(scheme, q, c)
    pos, ang = _errors(robot, target, c)
    exact = (pos < EXACT_MM) & (np.degrees(ang) < EXACT_DEG)
    return c, exact, inside


def _good(scheme, robot, q, c, target):
    """The command moved into the limits, and per pose: exact and inside, inside, the move."""
    c, inside = _into_limits(scheme, q, c)
    pos, ang = _errors(robot, target, c)
    good = (pos < EXACT_MM) & (np.degrees(ang) < EXACT_DEG) & inside
    return c, good, inside, np.max(np.abs(c - q), axis=1)


def _nearest(scheme, robot, q, c, target):
    """Per pose, of the exact commands within the limits found from several starts (see the
    module), the one moving the joints least from ``q``; a command that was not exact becomes
    exact by a change of branch only when it left the limits."""
    c, good, inside, move = _good(scheme, robot, q, c, target)
    turns = ~np.array(scheme.prismatic, dtype=bool)
    far = np.any(np.abs(c - q)[:, turns] > math.radians(LARGE_MOVE_DEG), axis=1)
    idx = np.flatnonzero(~good | far)
    if idx.size == 0:
        return c
    n = len(turns)
    starts = [q[idx]] + [q[idx] - robot.first + math.pi * np.eye(n)[j]
                         for j in np.flatnonzero(turns)]
    for start in starts:
        tried = _solve(robot, start.copy(), target[idx, :3, 3], target[idx, :3, :3],
                       ORIENTATION_WEIGHT)
        tried, ok, _, moved = _good(scheme, robot, q[idx], tried, target[idx])
        # nearer; or exact where there was none, without a change of branch (a large move)
        # unless the first command left the limits
        near = np.max(np.abs(tried - q[idx])[:, turns], axis=1, initial=0.0) <= math.radians(
            LARGE_MOVE_DEG)
        better = ok & np.where(good[idx], moved < move[idx] - 1e-12, ~inside[idx] | near)
        pick = idx[better]
        c[pick], good[pick], move[pick] = tried[better], True, moved[better]
    return c


def singularity_ratio(scheme, c, dq=None, dl=None, l=None, real=None):  # noqa: E741
    """Per command (N, n), the smallest over the largest singular value of the real robot's
    joint Jacobian (``dq``, ``dl`` on ``scheme``, or the scheme ``real``), orientation rows
    times :data:`ORIENTATION_WEIGHT` (0: singular)."""
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    n = scheme.n_joints
    dq = np.zeros(n) if dq is None else dq
    dl = np.zeros(len(scheme.lengths)) if dl is None else dl
    J = RealRobot(scheme, dq, dl, l, real).jacobian(np.atleast_2d(c).astype(float))
    J[:, 3:] *= ORIENTATION_WEIGHT
    s = np.linalg.svd(J, compute_uv=False)
    return s[:, -1] / s[:, 0]


#: Halvings (of the orientation weight's logarithm) in the search for the best position no
#: worse in orientation (see :func:`_trade`).
TRADE_STEPS = 14


def _trade(robot, start, target, idx, limit):
    """At the poses ``idx``, the commands of solves whose orientation weight is bisected (on a
    log scale, 0.01 to 5000 mm per rad, each solve started from the last) toward the smallest
    weight whose command turns the tool no further than ``limit`` (rad, per pose): a smaller
    weight gives a smaller position error and a larger orientation error."""
    lo, hi = np.full(idx.size, math.log(0.01)), np.full(idx.size, math.log(5000.0))
    current, out = start[idx].copy(), []
    for _ in range(TRADE_STEPS):
        mid = (lo + hi) / 2
        current = _solve(robot, current, target[idx, :3, 3], target[idx, :3, :3], np.exp(mid))
        ok = orientation_error_angle(target[idx], robot.reach(current)) <= limit[idx]
        hi, lo = np.where(ok, mid, hi), np.where(ok, lo, mid)
        step = start.copy()
        step[idx] = current
        out.append(step)
    return out


#: Fewest joints with which an arm can turn its tool while holding the tool point (one more
#: than the three the position takes): below it the orientation is not guarded.
TURNING_JOINTS = 4


def _never_worse(robot, q, c, target, others=()):
    """Per pose, the command ``c`` where it is no worse than the uncorrected ``q``: neither its
    position error (distance) nor its orientation error (angle) larger. Where ``c`` is worse
    in either, the candidate no worse in both with the smallest position error: ``others``
    (the full-pose compromise), the compromises that trade orientation for position
    (:func:`_trade`), the first guess ``q - first`` and ``q`` itself (no worse by definition).

    On a robot of six joints or more ``c`` is worse only where no exact solution was found. On
    one of four or five (the paper's FANUC) the tool cannot take every orientation: where the
    position made exact, with the best orientation the arm can reach there, turns the tool
    further than the uncorrected command does, the command with the smallest position error
    among those that turn it no further is returned (flagged not exact): a correction that
    trades one error for a larger other is not a correction. With three joints or fewer
    (:data:`TURNING_JOINTS`) the orientation at a tool point is not the arm's to choose (the
    position fixes the joints, up to a branch), so only the position is judged there."""
    turning = q.shape[1] >= TURNING_JOINTS
    pos_q, ang_q = _errors(robot, target, q)
    ang_q = ang_q if turning else np.full(len(q), np.inf)
    pos, ang = _errors(robot, target, c)
    bad = (pos > pos_q + 1e-9) | (ang > ang_q + 1e-12)
    if not bad.any():
        return c
    start = others[0] if others else q - robot.first
    trades = _trade(robot, start, target, np.flatnonzero(bad), ang_q) if turning else []
    out, best = c.copy(), np.where(bad, np.inf, -np.inf)
    for guess in [*others, *trades, q - robot.first, q]:
        pos, ang = _errors(robot, target, guess)
        pick = (pos <= pos_q + 1e-9) & (ang <= ang_q + 1e-12) & (pos < best)
        out[pick], best[pick] = guess[pick], pos[pick]
    return out


def _errors(robot, target, c):
    reached = robot.reach(c)
    return position_error_norm(target, reached), orientation_error_angle(target, reached)


def compensate(scheme, q, dq=None, dl=None, l=None, real=None) -> CompensationResult:  # noqa: E741
    """The corrected command at the program pose ``q`` (radians or mm, (n,) or a batch (N, n))
    for the robot with errors ``dq`` (rad, mm for a prismatic joint) and ``dl`` (mm), or for
    the real robot ``real``: a scheme with the same joints whose tool frame is the real one (a
    calibrated robot file; then ``dq`` and ``dl`` are not given). The target is ``scheme``'s
    nominal tool frame at ``q``; see the module for the method."""
    check_scheme(scheme)
    n = scheme.n_joints
    q = real_array(q, (n,), "q")
    if q.ndim > 2:
        raise ValueError(f"q: expected shape (n,) or (N, n), got {q.shape}")
    if real is not None:
        _check_real(scheme, real, dq, dl)
        dq, dl = np.zeros(n), np.zeros(len(scheme.lengths))
    dq = real_array(dq, (n,), "dq")
    dl = real_array(dl, (len(scheme.lengths),), "dl")
    if dq.ndim != 1 or dl.ndim != 1:
        raise ValueError("dq, dl: expected one vector of errors for all poses")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    from course_kin.numeric.pose import pose_function

    robot = RealRobot(scheme, dq, dl, l, real)
    rows = np.atleast_2d(q).astype(float)
    target = pose_function(scheme)(rows, l)
    command, exact, inside = commands(scheme, robot, rows, target)
    before = _errors(robot, target, rows)
    after = _errors(robot, target, command)
    singular = singularity_ratio(scheme, command, dq, dl, l, real) < NEAR_SINGULAR
    if q.ndim == 1:
        return CompensationResult(q, command[0], float(before[0][0]), float(after[0][0]),
                                  float(before[1][0]), float(after[1][0]), scheme.joint_units,
                                  bool(exact[0]), bool(inside[0]), bool(singular[0]))
    return CompensationResult(q, command, before[0], after[0], before[1], after[1],
                              scheme.joint_units, exact, inside, singular)


def _check_real(scheme, real, dq, dl):
    """``real`` stands for ``scheme``'s robot: a scheme with the same joints, and no errors
    given beside it."""
    check_scheme(real)
    if dq is not None or dl is not None:
        raise ValueError("real: expected the real robot or the errors dq, dl, not both")
    if real.joint_kinds != scheme.joint_kinds:
        raise ValueError(f"real: expected a robot with the joints of {scheme.name} "
                         f"({', '.join(scheme.joint_kinds)}), got {real.name} with "
                         f"{', '.join(real.joint_kinds) or 'none'}")
