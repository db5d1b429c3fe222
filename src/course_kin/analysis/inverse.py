"""The inverse geometric model of any robot file, every solution: the closed form where the scheme
has the FANUC's shape (:mod:`course_kin.analysis.inverse_closed`), else the numerical search from
many starts (:mod:`course_kin.analysis.inverse_numeric`); targets given as position and the
angles of ``R = Rz(rz) Rx(rx) Ry(ry)`` (the FANUC's own decomposition, degrees), one or a CSV
file of them (columns ``x, y, z, rz, rx, ry``, mm and degrees).

>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> s = every_solution(SCHEME, target(-347.4894, 347.4894, 794.2528, 45, 19.5, 90))
>>> s.method, s.success, [round(float(v), 3) for v in s.solutions_deg[0]]
('closed form', True, [45.0, 12.0, 22.5, -15.0, 90.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from course_kin.analysis.calibration.csv_numbers import TableError, read_table
from course_kin.model.scheme import check_scheme

#: The columns of a file of target poses.
TARGET_COLUMNS = ("x", "y", "z", "rz", "rx", "ry")


class TargetFileError(TableError):
    """A file of target poses that cannot be read; one line naming the file and the place."""


@dataclass(frozen=True)
class Solutions:
    """Every solution found for one target, and how (like scipy's OptimizeResult).

    ``solutions`` (k, n) radians (mm for a prismatic joint); ``method`` ('closed form' or
    'damped least squares from N starts'); ``success``, ``status``, ``message`` (the closed
    form's, or 0 / 1 'no start converged'); ``residual_mm``, ``residual_deg``,
    ``within_limits`` and ``labels`` (the elbow, for the closed form) per solution;
    ``iterations`` per solution (0 for the closed form).
    """

    solutions: np.ndarray
    method: str
    success: bool
    status: int
    message: str
    residual_mm: np.ndarray
    residual_deg: np.ndarray
    within_limits: np.ndarray
    labels: tuple[str, ...]
    iterations: tuple[int, ...]
    joint_units: tuple[str, ...]

    @property
    def solutions_deg(self) -> np.ndarray:
        """The solutions in the edge units (degrees, mm for a prismatic joint)."""
        units = np.array(self.joint_units) == "deg"
        return np.where(units, np.rad2deg(self.solutions), self.solutions)


def target(x, y, z, rz=0.0, rx=0.0, ry=0.0) -> np.ndarray:
    """The pose (4 x 4) at ``(x, y, z)`` mm with ``R = Rz(rz) Rx(rx) Ry(ry)``, angles in degrees."""
    from course_kin.model.rotations import rotx, roty, rotz

    T = np.eye(4)
    T[:3, :3] = rotz(np.radians(rz)) @ rotx(np.radians(rx)) @ roty(np.radians(ry))
    T[:3, 3] = (x, y, z)
    for name, value in zip(TARGET_COLUMNS, (x, y, z, rz, rx, ry), strict=True):
        if not np.isfinite(value):
            raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return T


def read_targets(path) -> np.ndarray:
    """The target poses (N, 4, 4) of a CSV file with the columns x, y, z, rz, rx, ry."""
    header, values, _ = read_table(path, TARGET_COLUMNS, TARGET_COLUMNS, error=TargetFileError,
                                   min_rows=1, what="poses")
    rows = np.column_stack([values[:, header.index(c)] for c in TARGET_COLUMNS])
    return np.array([target(*row) for row in rows])


def every_solution(scheme, T, l=None, starts: int = 24,  # noqa: E741
                   plane_tol_mm: float | None = None) -> Solutions:
    """Every solution for the target ``T`` (4 x 4): see the module. ``plane_tol_mm``: how far
    off the arm's plane the closed form accepts the wrist (default
    :data:`~course_kin.analysis.inverse_closed.PLANE_TOL_MM`)."""
    from course_kin.analysis.inverse_closed import PLANE_TOL_MM, arm_lengths, closed_form_inverse
    from course_kin.analysis.inverse_numeric import all_inverses

    check_scheme(scheme)
    try:
        arm_lengths(scheme, l)
        closed = True
    except ValueError:
        closed = False
    if closed:
        tol = PLANE_TOL_MM if plane_tol_mm is None else plane_tol_mm
        r = closed_form_inverse(scheme, T, l, tol)
        return Solutions(r.solutions, "closed form", r.success, r.status, r.message,
                         r.residual_mm, r.residual_deg, r.within_limits, r.elbow,
                         (0,) * len(r.solutions), scheme.joint_units)
    found = all_inverses(scheme, T, starts=starts, l=l)
    q = np.array([f.x for f in found]).reshape(-1, scheme.n_joints)
    ok = bool(found)
    return Solutions(q, f"damped least squares from {starts} starts", ok, 0 if ok else 1,
                     "solutions found (a numerical search: some may be missed)" if ok
                     else "no start converged: the pose is out of reach, or not found",
                     np.array([f.residual_mm for f in found]),
                     np.array([f.residual_deg for f in found]),
                     np.array([f.status == 0 for f in found], dtype=bool),
                     ("",) * len(found), tuple(f.iterations for f in found), scheme.joint_units)


def solutions_record(s: Solutions) -> dict:
    """A JSON-ready record of ``s`` (degrees, mm)."""
    deg = all(u == "deg" for u in s.joint_units)
    key = "q_deg" if deg else "q"
    rows = [{key: joints_to_edge_units(s, i), "residual_mm": float(s.residual_mm[i]),
             "residual_deg": float(s.residual_deg[i]),
             "within_limits": bool(s.within_limits[i]), "label": s.labels[i],
             "iterations": int(s.iterations[i])} for i in range(len(s.solutions))]
    out = {"method": s.method, "success": s.success, "status": s.status,
           "message": s.message, "solutions": rows}
    if not deg:
        out["joint_units"] = list(s.joint_units)
    return out


def joints_to_edge_units(s: Solutions, i: int) -> list[float]:
    """Solution ``i`` in degrees (mm for a prismatic joint), as a list."""
    return [float(v) for v in s.solutions_deg[i]]


def solutions_table(s: Solutions) -> str:
    """A plain-text report: the method and its message, then one line per solution."""
    n = len(s.joint_units)
    lines = [f"{s.method}: {s.message}"]
    if not len(s.solutions):
        return lines[0]
    lines.append(" ".join(f"{f'q{j + 1} {s.joint_units[j]}':>10}" for j in range(n))
                 + f"  {'residual mm':>11} {'deg':>9}  {'label':<5}  limits")
    for i in range(len(s.solutions)):
        q = " ".join(f"{v:10.4f}" for v in s.solutions_deg[i])
        lines.append(f"{q}  {s.residual_mm[i]:11.2e} {s.residual_deg[i]:9.2e}  "
                     f"{s.labels[i]:<5}  {'inside' if s.within_limits[i] else 'OUTSIDE'}")
    return "\n".join(lines)

