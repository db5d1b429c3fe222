"""Calibration: identify a robot's joint and length errors from measured poses, with the
measuring frame and the reflector's offset when asked, robustly when asked, and say what is
doubtful.

The model and its solver are :mod:`course_kin.analysis.calibration.model`; what the poses can
tell (rank, the unidentifiable combinations named) is :mod:`course_kin.analysis.calibration.rank`;
the warnings are :mod:`course_kin.analysis.calibration.checks`. Because ``dq`` and ``dl`` enter
only as ``q + dq`` and ``l + dl``, the Jacobian at an estimate is the symbolic error Jacobian at
``(q + dq, l + dl)``: analytic, no finite differences.

Units. Inside, radians and mm; the results a person reads say their unit in their name:
``estimate_deg`` and ``std_error_deg`` are in the edge units of ``units`` (deg for a revolute
joint's error, mm for a prismatic joint's and a length's), ``dq`` (rad) and ``dl`` (mm) are
ready for the model.

Weights. ``noise_mm`` (per position coordinate) and ``noise_deg`` (per orientation axis) whiten
the residuals; given, they also fix the standard errors (and a residual far above them is
warned about); not given, both are estimated from the residuals of a first fit.

>>> import numpy as np
>>> from course_kin.analysis.calibration.design import simulate
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_DQ_DEG, PAPER_DL_MM
>>> truth = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
>>> result = identify(SCHEME, simulate(SCHEME, *truth, poses=30, seed=1))
>>> result.null_space, result.warnings
(['dq5'], [])
>>> bool(np.allclose(result.dl, truth[1], atol=1e-9))     # no noise: the lengths exactly
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from course_kin.analysis.calibration.campaigns import Measurements
from course_kin.analysis.calibration.model import Model, preference
from course_kin.analysis.calibration.rank import (
    BASE_NAMES,
    TOOL_NAMES,
    Identifiability,
    analyse,
)
from course_kin.analysis.calibration.solver import (
    Fixed,
    SoftL1,
    evaluate,
    register,
    scan,
    solve,
)
from course_kin.model.scheme import check_scheme, lengths_or_nominal

#: Above this many poses the fit converges on a seeded sample of this size first.
PRESOLVE_POSES = 20_000
#: The soft-L1 scale of ``robust``, in noise units per coordinate.
ROBUST_SCALE = 3.0
#: A pose is an outlier when its squared whitened residual has this small a chance (over all
#: poses together) under the noise: chi-square with 3 or 6 degrees of freedom.
OUTLIER_CHANCE = 0.01


def minimum_poses(scheme, orientation: bool, base: bool = False, tool: bool = False) -> int:
    """The fewest poses with more residuals than unknowns: ``ceil((p + 1) / (3 or 6))``.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> minimum_poses(SCHEME, False), minimum_poses(SCHEME, True), minimum_poses(SCHEME, False,
    ...                                                                          True, True)
    (4, 2, 7)
    """
    p = scheme.n_errors + 6 * bool(base) + 3 * bool(tool)
    return math.ceil((p + 1) / (6 if orientation else 3))


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


@dataclass(frozen=True)
class CalibrationResult:
    """The identified errors, how well they are known, and what is doubtful.

    ``parameters`` and ``units`` (the kinematic errors); ``estimate_deg`` and ``std_error_deg``
    in those units (deg for a revolute joint's error, mm otherwise); where a parameter is not
    identifiable on its own the standard error is NaN and the estimate 0 (held) or the value
    the fit gave it within its combination (the model needs it; ``as_dict`` and ``table`` show
    neither); ``dq`` (rad) and ``dl`` (mm) for the model. With ``base``:
    ``base_rotation`` (3 x 3) and ``base_translation`` (mm), frame {0} in the measuring frame;
    with ``tool``: ``tool_offset`` (mm, in the tool frame). ``base_std`` (mm, deg) and
    ``tool_std`` (mm): standard errors along the axes of {0} and of the tool frame.
    ``rms_before``/``rms_after``: RMS position residual (mm), with the nominal model (and the
    starting base) and with the estimate, over the inliers; the same in deg for orientations.
    ``residuals_mm``: the position residual of every pose; ``outliers``: 0-based indices;
    ``warnings``: one sentence each; ``noise_mm``/``noise_deg``: the noise used (given or
    estimated).
    """

    parameters: tuple[str, ...]
    units: tuple[str, ...]
    identifiability: Identifiability
    estimate_deg: np.ndarray
    std_error_deg: np.ndarray
    dq: np.ndarray
    dl: np.ndarray
    rms_before: float
    rms_after: float
    rms_deg_before: float | None
    rms_deg_after: float | None
    poses: int
    used_orientation: bool
    base_rotation: np.ndarray | None = None
    base_translation: np.ndarray | None = None
    base_std: np.ndarray | None = None
    tool_offset: np.ndarray | None = None
    tool_std: np.ndarray | None = None
    residuals_mm: np.ndarray = field(default_factory=lambda: np.zeros(0))
    outliers: tuple[int, ...] = ()
    warnings: list[str] = field(default_factory=list)
    noise_mm: float = math.nan
    noise_deg: float | None = None
    noise_given: bool = False
    rotation_deviation: float = 0.0
    solver: dict = field(default_factory=dict)

    @property
    def identifiable(self) -> np.ndarray:
        """Per kinematic error: identified (True) or held at zero."""
        return self.identifiability.identifiable[: len(self.parameters)]

    @property
    def null_space(self) -> list[str]:
        return self.identifiability.null_space

    @property
    def estimate(self) -> np.ndarray:
        """The old name of :attr:`estimate_deg` (deg or mm per ``units``)."""
        return self.estimate_deg

    @property
    def std_error(self) -> np.ndarray:
        """The old name of :attr:`std_error_deg` (deg or mm per ``units``)."""
        return self.std_error_deg

    def predict(self, scheme, q) -> np.ndarray:
        """The positions (N, 3, mm, in the measuring frame) the calibrated model predicts at
        joint values ``q`` (N, n, radians)."""
        from course_kin.numeric.pose import pose_function

        T = pose_function(scheme)(np.atleast_2d(q), None, self.dq, self.dl)
        u = np.zeros(3) if self.tool_offset is None else self.tool_offset
        p = T[:, :3, 3] + T[:, :3, :3] @ u
        if self.base_rotation is not None:
            p = p @ self.base_rotation.T + self.base_translation
        return p

    def as_dict(self) -> dict:
        """JSON-ready record (the ``calibrate --json`` output): numbers in deg and mm, ``None``
        where a parameter is unidentifiable."""
        from course_kin.numeric.pose_error import rotation_vector as rotation_vector_of

        ok = self.identifiable
        ident = self.identifiability

        def values(a):
            return [float(v) if good else None for v, good in zip(a, ok, strict=True)]

        out = {
            "parameters": list(self.parameters),
            "units": list(self.units),
            "identifiable": [bool(v) for v in ok],
            "estimate": values(self.estimate_deg),
            "std_error": values(self.std_error_deg),
            "null_space": list(ident.null_space),
            "singular_values": [float(v) for v in ident.singular_values],
            "rank": ident.rank,
            "condition_number": _finite(ident.condition_number),
            "observability_index": _finite(ident.observability_index),
            "rms_residual_mm": {"before": self.rms_before, "after": self.rms_after},
            "poses": self.poses,
            "orientation_used": self.used_orientation,
            "noise": {"mm": self.noise_mm, "deg": self.noise_deg,
                      "given": self.noise_given},
            "rotation_deviation": self.rotation_deviation,
            "outliers": [int(i) for i in self.outliers],
            "residuals_mm": np.asarray(self.residuals_mm, dtype=float).tolist(),
            "warnings": list(self.warnings),
        }
        if self.rms_deg_before is not None:
            out["rms_residual_deg"] = {"before": self.rms_deg_before, "after": self.rms_deg_after}
        if self.base_rotation is not None:
            out["base"] = {
                "translation_mm": [float(v) for v in self.base_translation],
                "rotation_vector_deg": [float(v) for v in
                                        np.rad2deg(rotation_vector_of(self.base_rotation))],
                "std_error": dict(zip(BASE_NAMES, (_finite(v) for v in self.base_std),
                                      strict=True)),
            }
        if self.tool_offset is not None:
            out["tool"] = {"offset_mm": [float(v) for v in self.tool_offset],
                           "std_error_mm": [_finite(v) for v in self.tool_std]}
        return out

    def table(self) -> str:
        """A plain-text report: one line per parameter, the frame and tool, the residuals."""
        from course_kin.numeric.pose_error import rotation_vector as rotation_vector_of

        what = "positions and orientations" if self.used_orientation else "positions"
        lines = [f"identified from {self.poses} poses ({what})"
                 + (f", {len(self.outliers)} outliers set aside" if self.outliers else ""),
                 f"{'parameter':<10} {'estimate':>12} {'std error':>12}  unit"]
        for name, unit, ok, v, s in zip(self.parameters, self.units, self.identifiable,
                                        self.estimate_deg, self.std_error_deg, strict=True):
            if ok:
                lines.append(f"{name:<10} {v:12.5f} {s:12.5f}  {unit}")
            else:
                lines.append(f"{name:<10} {'--':>12} {'--':>12}  {unit}"
                             "  (unidentifiable, held at 0)")
        if self.base_rotation is not None:
            t = self.base_translation
            w = np.rad2deg(rotation_vector_of(self.base_rotation))
            lines.append(f"base: translation {t[0]:.4f} {t[1]:.4f} {t[2]:.4f} mm, rotation "
                         f"vector {w[0]:.5f} {w[1]:.5f} {w[2]:.5f} deg")
        if self.tool_offset is not None:
            u = self.tool_offset
            lines.append(f"tool offset: {u[0]:.4f} {u[1]:.4f} {u[2]:.4f} mm")
        ident = self.identifiability
        lines.append(f"rank {ident.rank} of {len(ident.parameters)}"
                     + (f"; null space: {', '.join(ident.null_space)}" if ident.null_space else ""))
        lines.append(f"condition number {ident.condition_number:.4g}, "
                     f"observability index O1 {ident.observability_index:.4g}")
        lines.append(f"RMS position residual: {self.rms_before:.4f} mm before, "
                     f"{self.rms_after:.4f} mm after")
        if self.rms_deg_before is not None:
            lines.append(f"RMS orientation residual: {self.rms_deg_before:.4f} deg before, "
                         f"{self.rms_deg_after:.4f} deg after")
        if self.outliers:
            lines.append("outliers (0-based poses): " + ", ".join(map(str, self.outliers)))
        return "\n".join(lines)


def _check_noise(name, value):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    return float(value)


def check_campaign(scheme, measurements, orientation=None, base=False, tool=False):
    """Refuse, with one line, what cannot be a campaign to identify from: the wrong number of
    joints, too few poses, or poses that are all the same. Returns ``orientation`` resolved."""
    check_scheme(scheme)
    if not isinstance(measurements, Measurements):
        raise TypeError(f"measurements: expected Measurements, got {type(measurements).__name__}")
    m = measurements
    if m.q.shape[1] != scheme.n_joints:
        raise ValueError(f"measurements: expected {scheme.n_joints} joints, got {m.q.shape[1]}")
    if orientation is None:
        orientation = m.rotation is not None
    if orientation and m.rotation is None:
        raise ValueError("orientation: expected measured rotations, the campaign has none")
    need = minimum_poses(scheme, orientation, base, tool)
    p = scheme.n_errors + 6 * bool(base) + 3 * bool(tool)
    if len(m) < need:
        raise ValueError(f"poses: expected at least {need} poses to identify {p} unknowns, "
                         f"got {len(m)}")
    if np.all(np.ptp(m.q, axis=0) == 0):
        raise ValueError(f"poses: all {len(m)} have the same joint values, expected poses that "
                         "move the joints (one pose tells at most 6 numbers)")
    return bool(orientation)


def _names(scheme, model):
    return (tuple(scheme.error_names) + (BASE_NAMES if model.base else ())
            + (TOOL_NAMES if model.tool else ()))


def _noise_from(last, index, robust):
    """Position (mm) and orientation (deg) noise per coordinate, estimated from the residuals
    of a pass (at the poses ``index``): their RMS, or robustly 1.4826 times their median
    absolute value."""
    def estimate(r):
        r = r[:, index]
        return (1.4826 * float(np.median(np.abs(r))) if robust
                else float(np.sqrt(np.mean(r**2))))

    tiny = 1e-9
    est_w = None if last.r_deg is None else max(estimate(last.r_deg), tiny)
    return max(estimate(last.r_mm), tiny), est_w


def _squares(last, noise_mm, noise_deg):
    """Per pose: the squared whitened residual norm of a pass, at the given noise."""
    sq = np.einsum("an,an->n", last.r_mm, last.r_mm) / noise_mm**2
    if last.r_deg is not None:
        sq += np.einsum("an,an->n", last.r_deg, last.r_deg) / noise_deg**2
    return sq


def identify(scheme, measurements: Measurements, l=None, orientation=None,  # noqa: E741
             base=False, tool=False, robust=False, noise_mm=None, noise_deg=None
             ) -> CalibrationResult:
    """Identify the errors (and with ``base`` the measuring frame, with ``tool`` the measured
    point's offset from the tool frame) from a campaign.

    ``orientation``: use the measured orientations (default: when the campaign has them).
    ``robust``: a soft-L1 loss finds gross outliers, which are then left out of the final fit.
    ``noise_mm``/``noise_deg``: the measurement noise (see the module). Raises ValueError for
    what :func:`check_campaign` refuses.

    A campaign of more than :data:`PRESOLVE_POSES` poses is first fitted on a seeded sample of
    that size (the noise, when not given, is estimated there), then on the whole set, which
    from there takes a pass or two.
    """
    from course_kin.analysis.calibration.checks import warnings_for

    orientation = check_campaign(scheme, measurements, orientation, base, tool)
    noise_mm = _check_noise("noise_mm", noise_mm)
    noise_deg = _check_noise("noise_deg", noise_deg)
    m = measurements
    if not orientation and m.rotation is not None:
        m = Measurements(m.q, m.position)
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    given = noise_mm is not None and (noise_deg is not None or not orientation)
    w_mm = noise_mm or 1.0
    w_deg = noise_deg or (w_mm if noise_mm else 1.0)
    model = Model(scheme, m, l, orientation, base, tool, w_mm, w_deg)
    if base:
        p_nominal, _ = model.predict(m.q)
        model.R_B, model.t_B = register(p_nominal, m.position)
    names = _names(scheme, model)
    # one pass at the start: the residuals before, and the identifiability of the whole set
    # (the kinematic columns at a generic tool offset, which shows the combinations)
    first = scan(model, np.ones(3) if tool else None)
    ident0 = analyse(first.R, names, len(m), preference(model))
    active = ident0.fitted
    N, d = len(m), model.rows
    loss = SoftL1(ROBUST_SCALE * math.sqrt(d)) if robust else None
    passes = 1

    def estimate_noise(target, last, index, robustly):
        if not given:
            p, w = _noise_from(last, index, robustly)
            target.set_noise(noise_mm or p, noise_deg or (w if orientation else w_deg))

    large = N > PRESOLVE_POSES
    if large:                       # converge on a seeded sample first: the whole set then
        pick = np.sort(np.random.default_rng(0).choice(N, PRESOLVE_POSES, replace=False))
        sample = model.sample(pick)
        passes += solve(sample, active, loss)
        estimate_noise(sample, sample.last, slice(None), robust)
        if robust or (orientation and not given):        # the weights changed
            passes += solve(sample, active, loss)
            estimate_noise(sample, sample.last, slice(None), robust)
        model.set_noise(sample.noise_mm, sample.noise_deg)
        model.accept(sample.state)
    if large and robust:
        # the sample's robust fit tells the outliers of the whole set (one pass of residuals;
        # iterating the robust weights over a million poses would take several): the final
        # least-squares fit on the inliers below is the whole set's
        model.last = evaluate(model, normal=False)
        passes += 1
    else:
        passes += solve(model, active, loss)
    if not large:
        estimate_noise(model, model.last, slice(None), robust)
        if robust:
            for _ in range(2):
                passes += solve(model, active, loss)
                estimate_noise(model, model.last, slice(None), True)
        elif orientation and not given:                   # the weights changed
            passes += solve(model, active)
    inliers = np.ones(N, dtype=bool)
    if robust:
        from scipy.special import chdtri

        sq = _squares(model.last, model.noise_mm, model.noise_deg)
        inliers = sq <= chdtri(d, OUTLIER_CHANCE / N)
        if inliers.sum() < minimum_poses(scheme, orientation, base, tool):
            inliers[:] = True
        estimate_noise(model, model.last, inliers, False)
        passes += solve(model, active, Fixed(inliers))
    if not given and not large:     # a large campaign keeps its sample's estimate
        estimate_noise(model, model.last, inliers, False)
    return _result(scheme, model, m, first, ident0, active, inliers, passes, given,
                   warnings_for)


def _result(scheme, model, m, first, ident, active, inliers, passes, given, warnings_for):
    k, N, d = model.k, len(m), model.rows
    last = model.last                  # the pass at the final state, with the inliers' weights
    nm, nd = model.noise_mm, model.noise_deg
    A, _ = last.normal(nm, nd)
    A = A[np.ix_(active, active)]
    sq = _squares(last, nm, nd)
    dof = max(int(inliers.sum()) * d - int(active.sum()), 1)
    chi2_dof = float(sq[inliers].sum()) / dof
    factor = 1.0 if given else chi2_dof
    try:
        cov = factor * np.linalg.inv(A)
        std_active = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        std_active = np.full(int(active.sum()), np.nan)
    std_all = np.full(model.p, np.nan)
    std_all[active] = std_active
    std_all[~ident.identifiable] = np.nan
    est = model.e.copy()

    def rms(r):
        return float(np.sqrt(np.mean(np.einsum("an,an->n", r, r)[inliers])))

    residual_mm = np.sqrt(np.einsum("an,an->n", last.r_mm, last.r_mm))
    pos_before, pos_after = rms(first.r_mm), rms(last.r_mm)
    deg_before = deg_after = None
    if model.orient:
        deg_before, deg_after = rms(first.r_deg), rms(last.r_deg)
    dq, dl = model._errors()
    extra = {}
    at = k
    if model.base:
        extra.update(base_rotation=model.R_B, base_translation=model.t_B,
                     base_std=std_all[at:at + 6])
        at += 6
    if model.tool:
        extra.update(tool_offset=model.u, tool_std=std_all[at:at + 3])
    units = tuple(scheme.joint_units) + ("mm",) * len(scheme.lengths)
    result = CalibrationResult(
        tuple(scheme.error_names), units, ident, est, std_all[:k], dq, dl, pos_before,
        pos_after, deg_before, deg_after, N, model.orient, residuals_mm=residual_mm,
        outliers=tuple(int(i) for i in np.flatnonzero(~inliers)), noise_mm=nm,
        noise_deg=nd if model.orient else None, noise_given=given,
        rotation_deviation=m.rotation_deviation,
        solver={"passes": int(passes), "chi2_per_dof": chi2_dof}, **extra)
    result.warnings.extend(warnings_for(scheme, model, result, chi2_dof))
    return result


__all__ = ["CalibrationResult", "check_campaign", "identify", "minimum_poses"]
