"""Compensation: correct the joint commands so the real robot reaches what the program asked for.

The program asks for joint values ``q``; the nominal model says the tool should then be at
``T_nominal(q)``. The real robot (the model with the errors ``dq``, ``dl``) commanded with ``q_c``
is at ``T_real(q_c) = T(q_c + dq, l + dl)``. The corrected command solves
``p_real(q_c) = p_nominal(q)`` (3 equations, n unknowns) and, among such commands, makes the
orientation error ``angle(R_real(q_c), R_nominal(q))`` smallest.

How: ``scipy.optimize.least_squares`` on ``[W * position residual (mm); orientation residual
(rotation vector, deg counted as mm)]`` with ``W = POSITION_WEIGHT``, from ``q_c = q - dq``; then a
few minimum-norm Newton steps on the position alone make it exact to rounding (they move the
joints by about 1/W of the orientation residual). The joint Jacobian of the real robot at ``q_c``
is the error Jacobian's joint block at ``(q_c + dq, l + dl)``: analytic again.

On the FANUC both can be exact at once (DESIGN.md): the orientation depends only on q1,
q2 + q3 + q4 and q5, and the length errors act in the arm's plane.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DQ_DEG, PAPER_DL_MM
>>> c = compensate(SCHEME, np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG), PAPER_DL_MM)
>>> bool(c.position_error_after < 1e-9), bool(c.orientation_error_after_deg < 1e-6)
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from course_kin._validate import real_array
from course_kin.analysis.calibration import error_jacobian
from course_kin.model.scheme import check_scheme, lengths_or_nominal
from course_kin.numeric.pose_error import (
    orientation_error_angle,
    position_error_norm,
    rotation_vector,
)

#: Weight of a millimetre of position residual against a degree of orientation residual.
POSITION_WEIGHT = 1e4


@dataclass(frozen=True)
class CompensationResult:
    """Corrected commands and the errors before (command q) and after (command q_c).

    ``q`` and ``command`` (radians, mm for a prismatic joint) are (n,) for one pose or (N, n) for
    a batch; the errors (position in mm, orientation in radians; ``_deg`` properties in degrees)
    are floats or (N,). ``joint_units`` ('deg' or 'mm' per joint, the scheme's) says how the
    joints are shown; empty means every joint revolute.
    """

    q: np.ndarray
    command: np.ndarray
    position_error_before: np.ndarray
    position_error_after: np.ndarray
    orientation_error_before: np.ndarray
    orientation_error_after: np.ndarray
    joint_units: tuple[str, ...] = ()

    def _edge(self, values):
        """Joint values in the units a person reads: degrees (revolute) or mm (prismatic)."""
        units = self.joint_units or ("deg",) * np.shape(values)[-1]
        return np.where(np.array(units) == "deg", np.rad2deg(values), values)

    @property
    def command_deg(self):
        """The command in degrees (mm for a prismatic joint, see ``joint_units``)."""
        return self._edge(self.command)

    @property
    def orientation_error_before_deg(self):
        return np.rad2deg(self.orientation_error_before)

    @property
    def orientation_error_after_deg(self):
        return np.rad2deg(self.orientation_error_after)

    def as_dict(self) -> dict:
        """JSON-ready record (the ``compensate --json`` output), degrees and mm.

        The joints are under ``q_deg`` and ``command_deg`` when every joint turns; with a
        prismatic joint under ``q`` and ``command``, in the units of ``joint_units`` (listed).
        """

        def plain(a):
            a = np.asarray(a, dtype=float)
            return a.tolist() if a.ndim else float(a)

        units = self.joint_units or ("deg",) * np.shape(self.q)[-1]
        suffix = "_deg" if all(u == "deg" for u in units) else ""
        joints = {"q" + suffix: plain(self._edge(self.q)),
                  "command" + suffix: plain(self.command_deg)}
        if not suffix:
            joints["joint_units"] = list(units)
        return {
            **joints,
            "position_error_mm": {"before": plain(self.position_error_before),
                                  "after": plain(self.position_error_after)},
            "orientation_error_deg": {"before": plain(self.orientation_error_before_deg),
                                      "after": plain(self.orientation_error_after_deg)},
        }

    def table(self) -> str:
        """A plain-text report: one line per pose."""
        q = np.atleast_2d(self._edge(self.q))
        c = np.atleast_2d(self.command_deg)
        units = self.joint_units or ("deg",) * q.shape[1]
        cols = [np.atleast_1d(a) for a in (self.position_error_before, self.position_error_after,
                                           self.orientation_error_before_deg,
                                           self.orientation_error_after_deg)]
        n = q.shape[1]
        lines = [f"{'pose':>4}  " + " ".join(f"{f'c{j + 1} {units[j]}':>9}" for j in range(n))
                 + f"  {'pos before':>10} {'pos after':>10} {'ori before':>10} {'ori after':>10}",
                 " " * 6 + " " * (10 * n) + f"{'mm':>11} {'mm':>10} {'deg':>10} {'deg':>10}"]
        for i in range(q.shape[0]):
            cmd = " ".join(f"{v:9.4f}" for v in c[i])
            lines.append(f"{i + 1:>4}  {cmd}  {cols[0][i]:10.4f} {_small(cols[1][i]):>10}"
                         f" {cols[2][i]:10.4f} {_small(cols[3][i]):>10}")
        return "\n".join(lines)


def _small(value: float) -> str:
    """An error after compensation: rounding-level values shown as '< 1e-9', not as noise."""
    return "< 1e-9" if value < 1e-9 else f"{value:.2e}"


def _one(fk, scheme, q, dq, dl, l):  # noqa: E741
    from scipy.optimize import least_squares

    n = scheme.n_joints
    target = fk(q, l)
    p_t, R_t = target[:3, 3], target[:3, :3]
    w_rot = 180.0 / math.pi

    def real(c):
        return fk(c, l, dq, dl)

    def residuals(c):
        T = real(c)
        return np.concatenate([POSITION_WEIGHT * (T[:3, 3] - p_t),
                               w_rot * rotation_vector(T[:3, :3] @ R_t.T)])

    def jac(c):
        J = error_jacobian(scheme, (c + dq)[None], l + dl)[0, :, :n]
        return np.concatenate([POSITION_WEIGHT * J[:3], w_rot * J[3:]])

    fit = least_squares(residuals, q - dq, jac=jac, method="lm", xtol=1e-14, ftol=1e-14,
                        gtol=1e-14)
    c = fit.x
    for _ in range(5):                       # position exact: minimum-norm Newton steps
        r = real(c)[:3, 3] - p_t
        if np.linalg.norm(r) < 1e-12:
            break
        Jp = error_jacobian(scheme, (c + dq)[None], l + dl)[0, :3, :n]
        c = c - np.linalg.pinv(Jp) @ r
    return c


def _errors(fk, q, c, dq, dl, l):  # noqa: E741
    nominal = fk(q, l)
    reached = fk(c, l, dq, dl)
    return position_error_norm(nominal, reached), orientation_error_angle(nominal, reached)


def compensate(scheme, q, dq, dl, l=None) -> CompensationResult:  # noqa: E741
    """The corrected command for the robot with errors ``dq`` (rad, mm for a prismatic joint) and
    ``dl`` (mm) at the program pose ``q`` (radians or mm, (n,) or a batch (N, n)); see the module
    for the method."""
    from course_kin.numeric.pose import pose_function

    check_scheme(scheme)
    n = scheme.n_joints
    q = real_array(q, (n,), "q")
    if q.ndim > 2:
        raise ValueError(f"q: expected shape (n,) or (N, n), got {q.shape}")
    dq = real_array(dq, (n,), "dq")
    dl = real_array(dl, (len(scheme.lengths),), "dl")
    if dq.ndim != 1 or dl.ndim != 1:
        raise ValueError("dq, dl: expected one vector of errors for all poses")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    fk = pose_function(scheme)
    rows = np.atleast_2d(q)
    command = np.array([_one(fk, scheme, qi, dq, dl, l) for qi in rows])
    before = _errors(fk, rows, rows, dq, dl, l)
    after = _errors(fk, rows, command, dq, dl, l)
    if q.ndim == 1:
        return CompensationResult(q, command[0], float(before[0][0]), float(after[0][0]),
                                  float(before[1][0]), float(after[1][0]), scheme.joint_units)
    return CompensationResult(q, command, before[0], after[0], before[1], after[1],
                              scheme.joint_units)
