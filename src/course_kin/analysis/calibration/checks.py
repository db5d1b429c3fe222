"""Warnings of a calibration: what a fit cannot say by its numbers alone, said in a sentence.

Each check looks at the campaign and the fit and, when something is doubtful, returns one
sentence that says what was seen and what to try (never a silent fit):

- the residual far above the noise (a measuring frame or a reflector not modelled?);
- an estimate implausible for a calibration (above :data:`PLAUSIBLE_DEG` or
  :data:`PLAUSIBLE_MM`: radians? metres? a measuring frame?);
- measured positions spread far more or less than the model's (metres? joints in radians?);
- rotations that match the model better transposed (written column by column?);
- a rank below the robot's own (the poses do not move enough joints);
- few residuals left beyond the unknowns (standard errors resting on a handful of numbers).
"""

from __future__ import annotations

import numpy as np

#: An identified joint error above this (deg) is implausible for a calibration.
PLAUSIBLE_DEG = 5.0
#: An identified length or prismatic error above this (mm) is implausible.
PLAUSIBLE_MM = 10.0
#: Without a given noise, a residual above this (mm RMS) is far above any tracker's noise.
PLAUSIBLE_RESIDUAL_MM = 1.0
#: With a given noise, a residual RMS above this many times the noise is warned about.
NOISE_FACTOR = 3.0
#: Fewer residuals than this beyond the unknowns: the standard errors are unreliable.
MIN_DOF = 10
_HINT = "radians? metres? a measuring frame? see --base (and --tool for a reflector offset)"


def _residual(model, result, chi2_dof):
    after = result.rms_after
    if result.noise_given:
        ratio = float(np.sqrt(chi2_dof))
        if ratio > NOISE_FACTOR:
            return [f"the residual is {ratio:.3g} times the given noise (RMS {after:.4g} mm "
                    f"against {model.noise_mm:g} mm per coordinate): a wrong model, "
                    "outliers (see --robust), or " + _HINT]
        return []
    if after > PLAUSIBLE_RESIDUAL_MM:
        return [f"RMS residual {after:.4g} mm after the fit, far above a tracker's noise "
                f"(0.01-0.1 mm): {_HINT}"]
    return []


def _implausible(scheme, result):
    bad = []
    for name, unit, ok, v in zip(result.parameters, result.units, result.identifiable,
                                 result.estimate_deg, strict=True):
        limit = PLAUSIBLE_DEG if unit == "deg" else PLAUSIBLE_MM
        if ok and abs(v) > limit:
            bad.append(f"{name} = {v:.4g} {unit}")
    if not bad:
        return []
    return [f"implausible estimates ({', '.join(bad)}; a calibration expects below "
            f"{PLAUSIBLE_DEG:g} deg and {PLAUSIBLE_MM:g} mm): {_HINT}"]


#: The heuristics look at no more poses than this (the first ones).
LOOK_POSES = 20_000


def _spread(scheme, model):
    m = model.m.subset(slice(0, LOOK_POSES))
    nominal = model.fk(m.q, model.l)[:, :3, 3]
    a = np.sqrt(np.mean(np.sum((nominal - nominal.mean(0)) ** 2, axis=1)))
    b = np.sqrt(np.mean(np.sum((m.position - m.position.mean(0)) ** 2, axis=1)))
    out = []
    revolute = ~np.array(scheme.prismatic, dtype=bool)
    q_deg = np.rad2deg(m.q[:, revolute])
    if revolute.any() and len(m) >= 4 and np.max(np.abs(q_deg)) <= 2 * np.pi + 1e-9 \
            and np.ptp(q_deg) > 0:
        out.append(f"every joint value is within +-{np.max(np.abs(q_deg)):.3g}: joints in "
                   "radians? the file gives revolute joints in degrees")
    if a > 0 and b > 0 and not 0.5 < b / a < 2.0:
        hint = ("positions in metres (the file gives mm)?" if b / a < 0.01
                else "joints in radians, or the wrong robot?")
        out.append(f"the measured positions spread {b / a:.3g} times as far as the model's "
                   f"({b:.4g} mm against {a:.4g} mm RMS about their centre): {hint}")
    return out


def _transposed(model):
    m = model.m.subset(slice(0, LOOK_POSES))
    if m.rotation is None or not model.orient:
        return []
    from course_kin.numeric.pose_error import rotation_angle

    R = model.R_B @ model.fk(m.q, model.l)[:, :3, :3]
    as_given = np.degrees(np.median(rotation_angle(R @ np.swapaxes(m.rotation, 1, 2))))
    flipped = np.degrees(np.median(rotation_angle(R @ m.rotation)))
    if as_given > 5.0 and flipped < as_given / 3.0:
        return [f"the measured rotations look transposed: the model is {as_given:.3g} deg from "
                f"them as given, {flipped:.3g} deg transposed (median): r11..r33 are row by "
                "row, r12 is row 1, column 2"]
    return []


def structural_rank(scheme, model, names):
    """The identifiability of the same model at 40 seeded random poses: the robot's own null
    space, as opposed to a campaign's."""
    from course_kin.analysis.calibration.campaigns import Measurements
    from course_kin.analysis.calibration.design import random_poses
    from course_kin.analysis.calibration.model import Model, preference
    from course_kin.analysis.calibration.rank import analyse
    from course_kin.analysis.calibration.solver import scan

    q = random_poses(scheme, 40, seed=0)
    R = np.broadcast_to(np.eye(3), (40, 3, 3)) if model.orient else None
    probe = Model(scheme, Measurements(q, np.zeros((40, 3)), R), model.l, model.orient,
                  model.base, model.tool, model.noise_mm, model.noise_deg)
    probe.R_B = model.R_B
    u = np.array([1.0, 1.0, 1.0]) if model.tool else np.zeros(3)
    return analyse(scan(probe, u).R, names, 40, preference(probe))


def _rank(scheme, model, result):
    ident = result.identifiability
    generic = structural_rank(scheme, model, ident.parameters)
    if ident.rank < generic.rank:
        held = [n for n, ok in zip(ident.parameters, ident.identifiable, strict=True) if not ok
                and generic.identifiable[list(ident.parameters).index(n)]]
        return [f"rank {ident.rank} of {len(ident.parameters)}, where poses spread over the "
                f"workspace give {generic.rank}: these poses cannot tell {', '.join(held)} "
                "apart from the others (held at 0; move more joints, further)"]
    return []


def _dof(model, result):
    kept = int(result.poses - len(result.outliers)) * model.rows
    dof = kept - result.identifiability.rank
    if dof < MIN_DOF:
        return [f"only {dof} residuals beyond the {result.identifiability.rank} unknowns: the "
                "noise and the standard errors rest on so few numbers that they are unreliable"
                " (measure more poses)"]
    return []


def warnings_for(scheme, model, result, chi2_dof) -> list[str]:
    """Every warning for a fit, in a fixed order (see the module)."""
    return (_spread(scheme, model) + _transposed(model) + _residual(model, result, chi2_dof)
            + _implausible(scheme, result) + _rank(scheme, model, result)
            + _dof(model, result))


def validate(scheme, result, measurements) -> dict:
    """Predicted against measured positions of fresh poses (mm, in the measuring frame):
    ``rms_mm``, ``max_mm`` and ``poses``."""
    from course_kin.model.scheme import check_scheme

    check_scheme(scheme)
    m = measurements
    if m.q.shape[1] != scheme.n_joints:
        raise ValueError(f"measurements: expected {scheme.n_joints} joints, got {m.q.shape[1]}")
    dist = np.linalg.norm(result.predict(scheme, m.q) - m.position, axis=1)
    return {"rms_mm": float(np.sqrt(np.mean(dist**2))), "max_mm": float(dist.max()),
            "poses": len(m)}
