"""Calibration: identify the joint and length errors of a robot from measured poses.

The model is the exact one (:func:`course_kin.numeric.pose.pose_function`) with the errors
``e = (dq1..dqn, dl0..dl(m-1))``. Because ``dq`` and ``dl`` enter only as ``q + dq`` and ``l + dl``,
the Jacobian of the pose w.r.t. the errors at an estimate ``e`` is the error Jacobian of
:func:`course_kin.analysis.sensitivity.symbolic_jacobians` evaluated at ``(q + dq, l + dl)`` with
zero
errors: ``scipy.optimize.least_squares`` gets it analytically, no finite differences.

Units and weights. Inside, radians and mm. The solver's unknowns are the errors in the units a
person reads (degrees for joints, mm for lengths), which is also the column scaling of the
Jacobian whose SVD decides identifiability: one degree of a joint error and one millimetre of a
length error count the same. Residuals are the position error in mm and, when orientations are
measured, the orientation error (rotation vector of ``R_model R_measured^T``) in degrees times
``mm_per_deg`` (default 1): a degree of orientation residual counts like a millimetre of position
residual. Choose ``mm_per_deg`` as (position noise in mm) / (orientation noise in deg) to weight
by the measurement noise.

Identifiability. The SVD of the scaled, stacked Jacobian at the measured poses (nominal errors):
singular values below ``RANK_RTOL`` times the largest are zero; each such direction of the null
space is named, and for each one the parameter with the largest share in it is held at zero and
reported as unidentifiable (never given a made-up value). From positions alone the FANUC's dq5 is
invisible: the tool point lies on joint 5's axis.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DQ_DEG, PAPER_DL_MM
>>> truth = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
>>> campaign = simulate(SCHEME, *truth, poses=30, seed=1)
>>> result = identify(SCHEME, campaign)
>>> [name for name, ok in zip(result.parameters, result.identifiable) if not ok]
['dq5']
>>> result.null_space
['dq5']
>>> bool(np.allclose(result.dl, truth[1], atol=1e-9))     # no noise: the lengths exactly
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from course_kin._validate import real_array
from course_kin.analysis.campaigns import Measurements
from course_kin.model.scheme import check_scheme, joints_from_edge, lengths_or_nominal
from course_kin.numeric.pose_error import rotation_angle, rotation_vector

#: Singular values below this fraction of the largest count as zero (rank tolerance).
RANK_RTOL = 1e-8
#: A parameter takes part in a null-space direction when its share there exceeds this.
NULL_SHARE = 1e-6


# --- the model and its analytic Jacobian ---------------------------------------------------------

def error_jacobian(scheme, q, l=None):  # noqa: E741
    """The (N, 6, k) Jacobian of [position (mm); rotation vector (rad)] w.r.t. the errors
    (rad, mm) at joint values ``q`` (N, n, radians) and lengths ``l`` (mm, one or one per pose).

    Rows 0-2 are ``J_p``, rows 3-5 ``J_w`` of
    :func:`course_kin.analysis.sensitivity.symbolic_jacobians`.
    At an estimate ``(dq, dl)`` call it with ``q + dq`` and ``l + dl``.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> J = error_jacobian(SCHEME, np.zeros((1, 5)))
    >>> J.shape, float(J[0, 2, 5])                 # dl0 lifts the tool 1 mm per mm
    ((1, 6, 10), 1.0)
    """
    from course_kin.analysis.sensitivity import error_jacobians

    q = np.atleast_2d(np.asarray(q, dtype=float))
    N = q.shape[0]
    l = np.broadcast_to(lengths_or_nominal(scheme, l), (N, len(scheme.lengths)))  # noqa: E741
    Jp, Jw = error_jacobians(scheme, q, l)
    return np.concatenate([Jp, Jw], axis=-2)


def _edge_columns(scheme) -> np.ndarray:
    """Per-parameter factor from edge units (deg or mm per joint kind, mm) to internal (rad, mm)."""
    return np.concatenate([joints_from_edge(scheme, np.ones(scheme.n_joints)),
                           np.ones(len(scheme.lengths))])


def _split(scheme, e):
    n = scheme.n_joints
    return e[:n], e[n:]


class _Problem:
    """Residuals and Jacobian of one campaign as functions of the errors in edge units."""

    def __init__(self, scheme, measurements, l, use_orientation, mm_per_deg):  # noqa: E741
        from course_kin.numeric.pose import pose_function

        self.scheme = scheme
        self.m = measurements
        self.l = l
        self.fk = pose_function(scheme)
        self.orient = use_orientation
        self.w = mm_per_deg * 180.0 / math.pi          # rad of orientation -> "mm"
        self.scale = _edge_columns(scheme)

    def internal(self, x_edge):
        return _split(self.scheme, x_edge * self.scale)

    def residuals(self, x_edge):
        dq, dl = self.internal(x_edge)
        T = self.fk(self.m.q, self.l, dq, dl)
        r = [(T[:, :3, 3] - self.m.position).ravel()]
        if self.orient:
            turn = T[:, :3, :3] @ np.swapaxes(self.m.rotation, 1, 2)
            r.append(self.w * rotation_vector(turn).ravel())
        return np.concatenate(r)

    def jacobian(self, x_edge):
        dq, dl = self.internal(x_edge)
        J = error_jacobian(self.scheme, self.m.q + dq, self.l + dl) * self.scale
        blocks = [J[:, :3].reshape(-1, J.shape[-1])]
        if self.orient:
            blocks.append(self.w * J[:, 3:].reshape(-1, J.shape[-1]))
        return np.concatenate(blocks)

    def rms(self, x_edge):
        """RMS position residual (mm) and RMS orientation residual (deg or None)."""
        dq, dl = self.internal(x_edge)
        T = self.fk(self.m.q, self.l, dq, dl)
        pos = float(np.sqrt(np.mean(np.sum((T[:, :3, 3] - self.m.position) ** 2, axis=1))))
        if self.m.rotation is None:
            return pos, None
        angles = rotation_angle(T[:, :3, :3] @ np.swapaxes(self.m.rotation, 1, 2))
        return pos, float(np.degrees(np.sqrt(np.mean(angles**2))))


# --- identifiability -----------------------------------------------------------------------------

@dataclass(frozen=True)
class Identifiability:
    """What a set of poses can tell about the errors.

    ``singular_values`` of the scaled stacked Jacobian (all k, largest first; units mm per deg or
    per mm), ``rank``, ``identifiable`` (k booleans), ``null_space`` (each null direction named:
    ``'dq5'`` or a combination like ``'0.71 dq2 - 0.71 dq3'``), and on the identifiable columns:
    ``condition_number``, ``observability_index`` (Borm & Menq's O1: the geometric mean of the
    singular values over sqrt(number of poses)) and ``smallest_singular_value``.
    """

    parameters: tuple[str, ...]
    singular_values: np.ndarray
    rank: int
    identifiable: np.ndarray
    null_space: list[str]
    condition_number: float
    observability_index: float
    smallest_singular_value: float


def _name_combination(v, names) -> str:
    v = v / v[np.argmax(np.abs(v))]
    parts = [(c, n) for c, n in zip(v, names, strict=True) if abs(c) > NULL_SHARE]
    if len(parts) == 1:
        return parts[0][1]
    v = v / np.linalg.norm(v)
    parts = [(c, n) for c, n in zip(v, names, strict=True) if abs(c) > NULL_SHARE]
    text = ""
    for c, n in parts:
        sign = "-" if c < 0 else "+"
        text += (f"{'-' if c < 0 else ''}" if not text else f" {sign} ") + f"{abs(c):.2f} {n}"
    return text


def _svd(J):
    """Singular values and right singular vectors of a tall J, through the R of its QR
    decomposition (same values and vectors, much cheaper for thousands of rows)."""
    if J.shape[0] > J.shape[1]:
        J = np.linalg.qr(J, mode="r")
    _, s, Vt = np.linalg.svd(J, full_matrices=True)
    return s, Vt


def _observability(J, poses) -> tuple[float, float, float]:
    s = _svd(J)[0]
    if s.size == 0 or s[-1] <= 0.0:
        return math.inf, 0.0, 0.0
    o1 = float(np.exp(np.mean(np.log(s))) / math.sqrt(poses))
    return float(s[0] / s[-1]), o1, float(s[-1])


def _identifiability(scheme, J, poses) -> Identifiability:
    names = scheme.error_names
    k = len(names)
    s, Vt = _svd(J)
    s_all = np.zeros(k)
    s_all[: s.size] = s
    tol = RANK_RTOL * (s_all[0] if s_all[0] > 0 else 1.0)
    rank = int(np.sum(s_all > tol))
    null = Vt[rank:]
    identifiable = np.ones(k, dtype=bool)
    described = []
    for v in null:
        described.append(_name_combination(v, names))
        share = np.abs(v) * identifiable
        identifiable[int(np.argmax(share))] = False
    cond, o1, smin = _observability(J[:, identifiable], poses)
    return Identifiability(names, s_all, rank, identifiable, described, cond, o1, smin)


def _campaign_rows(scheme, q, l, orientation, mm_per_deg):  # noqa: E741
    J = error_jacobian(scheme, q, l) * _edge_columns(scheme)
    rows = J[:, :3] if not orientation else np.concatenate(
        [J[:, :3], mm_per_deg * 180.0 / math.pi * J[:, 3:]], axis=1)
    return rows          # (N, 3 or 6, k)


def identifiability(scheme, q, l=None, orientation=False, mm_per_deg=1.0) -> Identifiability:  # noqa: E741
    """Identifiability of the errors from poses ``q`` (N x n, radians) with positions measured
    (and orientations too if ``orientation``), at the nominal lengths ``l`` (mm).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> q = np.random.default_rng(0).uniform(-np.pi, np.pi, (20, 5))
    >>> identifiability(SCHEME, q).null_space, identifiability(SCHEME, q, orientation=True).rank
    (['dq5'], 10)
    """
    check_scheme(scheme)
    q = real_array(q, (scheme.n_joints,), "q").reshape(-1, scheme.n_joints)
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    rows = _campaign_rows(scheme, q, l, orientation, mm_per_deg)
    return _identifiability(scheme, rows.reshape(-1, rows.shape[-1]), q.shape[0])


# --- identification ------------------------------------------------------------------------------

def _finite(value: float) -> float | None:
    """A number for JSON: None instead of inf or NaN (which json.dumps would write as invalid
    JSON)."""
    return float(value) if math.isfinite(value) else None


def minimum_poses(scheme, orientation: bool) -> int:
    """The fewest poses with more residuals than errors: ``ceil((k + 1) / (3 or 6))``.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> minimum_poses(SCHEME, False), minimum_poses(SCHEME, True)
    (4, 2)
    """
    k = scheme.n_errors
    return math.ceil((k + 1) / (6 if orientation else 3))


@dataclass(frozen=True)
class CalibrationResult:
    """The identified errors and how well they are known.

    ``estimate`` and ``std_error`` are in edge units (deg for joints, mm for lengths), with 0 and
    NaN where a parameter is unidentifiable (held at zero); ``dq`` (rad) and ``dl`` (mm) are the
    estimate ready for the model. ``rms_before``/``rms_after``: RMS position residual (mm) with the
    nominal model and with the estimate; ``rms_deg_before``/``rms_deg_after`` the same for the
    orientation (deg) when orientations were measured, else None.
    """

    parameters: tuple[str, ...]
    units: tuple[str, ...]
    identifiability: Identifiability
    estimate: np.ndarray
    std_error: np.ndarray
    dq: np.ndarray
    dl: np.ndarray
    rms_before: float
    rms_after: float
    rms_deg_before: float | None
    rms_deg_after: float | None
    poses: int
    used_orientation: bool
    solver: dict = field(default_factory=dict)

    @property
    def identifiable(self) -> np.ndarray:
        return self.identifiability.identifiable

    @property
    def null_space(self) -> list[str]:
        return self.identifiability.null_space

    def as_dict(self) -> dict:
        """JSON-ready record (the ``calibrate --json`` output): numbers in deg and mm, ``None``
        where a parameter is unidentifiable."""
        ok = self.identifiable
        ident = self.identifiability

        def values(a):
            return [float(v) if good else None for v, good in zip(a, ok, strict=True)]

        out = {
            "parameters": list(self.parameters),
            "units": list(self.units),
            "identifiable": [bool(v) for v in ok],
            "estimate": values(self.estimate),
            "std_error": values(self.std_error),
            "null_space": list(ident.null_space),
            "singular_values": [float(v) for v in ident.singular_values],
            "rank": ident.rank,
            "condition_number": _finite(ident.condition_number),
            "observability_index": _finite(ident.observability_index),
            "rms_residual_mm": {"before": self.rms_before, "after": self.rms_after},
            "poses": self.poses,
            "orientation_used": self.used_orientation,
        }
        if self.rms_deg_before is not None:
            out["rms_residual_deg"] = {"before": self.rms_deg_before, "after": self.rms_deg_after}
        return out

    def table(self) -> str:
        """A plain-text report: one line per parameter, then the residuals and the conditioning."""
        lines = [f"identified from {self.poses} poses "
                 f"({'positions and orientations' if self.used_orientation else 'positions'})",
                 f"{'parameter':<10} {'estimate':>12} {'std error':>12}  unit"]
        for name, unit, ok, v, s in zip(self.parameters, self.units, self.identifiable,
                                        self.estimate, self.std_error, strict=True):
            if ok:
                lines.append(f"{name:<10} {v:12.5f} {s:12.5f}  {unit}")
            else:
                lines.append(f"{name:<10} {'--':>12} {'--':>12}  {unit}"
                             "  (unidentifiable, held at 0)")
        ident = self.identifiability
        lines.append(f"rank {ident.rank} of {len(self.parameters)}"
                     + (f"; null space: {', '.join(ident.null_space)}" if ident.null_space else ""))
        lines.append(f"condition number {ident.condition_number:.4g}, "
                     f"observability index O1 {ident.observability_index:.4g}")
        lines.append(f"RMS position residual: {self.rms_before:.4f} mm before, "
                     f"{self.rms_after:.4f} mm after")
        if self.rms_deg_before is not None:
            lines.append(f"RMS orientation residual: {self.rms_deg_before:.4f} deg before, "
                         f"{self.rms_deg_after:.4f} deg after")
        return "\n".join(lines)


def identify(scheme, measurements: Measurements, l=None, orientation=None,  # noqa: E741
             mm_per_deg=1.0, jacobian="analytic") -> CalibrationResult:
    """Identify the errors from a campaign by least squares.

    ``orientation``: use the measured orientations (default: when the campaign has them).
    ``mm_per_deg``: weight of one degree of orientation residual in mm (see the module).
    ``jacobian``: ``'analytic'`` (default) or ``'2-point'`` (finite differences, for comparison).
    Raises ValueError when there are fewer than :func:`minimum_poses` poses.
    """
    from scipy.optimize import least_squares

    check_scheme(scheme)
    if not isinstance(measurements, Measurements):
        raise TypeError(f"measurements: expected Measurements, got {type(measurements).__name__}")
    if measurements.q.shape[1] != scheme.n_joints:
        raise ValueError(
            f"measurements: expected {scheme.n_joints} joints, got {measurements.q.shape[1]}")
    if orientation is None:
        orientation = measurements.rotation is not None
    if orientation and measurements.rotation is None:
        raise ValueError("orientation: expected measured rotations, the campaign has none")
    need = minimum_poses(scheme, orientation)
    if len(measurements) < need:
        raise ValueError(f"poses: expected at least {need} to identify "
                         f"{scheme.n_errors} errors, got {len(measurements)}")
    if jacobian not in ("analytic", "2-point"):
        raise ValueError(f"jacobian: expected 'analytic' or '2-point', got {jacobian!r}")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    problem = _Problem(scheme, measurements, l, orientation, mm_per_deg)
    k = scheme.n_errors
    J0 = problem.jacobian(np.zeros(k))
    ident = _identifiability(scheme, J0, len(measurements))
    ok = ident.identifiable

    def full(x):
        e = np.zeros(k)
        e[ok] = x
        return e

    fit = least_squares(
        lambda x: problem.residuals(full(x)), np.zeros(int(ok.sum())),
        jac=(lambda x: problem.jacobian(full(x))[:, ok]) if jacobian == "analytic" else "2-point",
        method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    estimate = full(fit.x)
    J = problem.jacobian(estimate)[:, ok]
    r = fit.fun
    dof = max(r.size - int(ok.sum()), 1)
    sigma2 = float(r @ r) / dof
    cov = sigma2 * np.linalg.inv(J.T @ J)
    std = np.full(k, np.nan)
    std[ok] = np.sqrt(np.diag(cov))
    before = problem.rms(np.zeros(k))
    after = problem.rms(estimate)
    dq, dl = problem.internal(estimate)
    names = ident.parameters
    units = tuple(scheme.joint_units) + ("mm",) * len(scheme.lengths)
    return CalibrationResult(
        names, units, ident, estimate, std, dq, dl, before[0], after[0], before[1], after[1],
        len(measurements), bool(orientation),
        {"nfev": int(fit.nfev), "njev": int(fit.njev or 0), "status": int(fit.status)})


# --- simulated campaigns and pose selection ------------------------------------------------------
