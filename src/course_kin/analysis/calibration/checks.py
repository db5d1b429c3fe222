"""Warnings of a calibration: what a fit cannot say by its numbers alone, said in a sentence.

Each check looks at the campaign and the fit and, when something is doubtful, returns one
sentence that says what was seen and what to try (never a silent fit):

- the residual several times the noise, in position or in orientation, judged against the
  noise given or, when none is, a tracker's typical noise (:data:`TRACKER_NOISE_MM`,
  :data:`TRACKER_NOISE_DEG`, said in the sentence): the model misses an error, and the
  sentence names the candidates (a measuring frame, a reflector offset or rotation, an axis
  misalignment, coupled joints, outliers, units);
- an estimate implausible for a calibration (above :data:`PLAUSIBLE_DEG` or
  :data:`PLAUSIBLE_MM`: radians? metres? a measuring frame?);
- measured positions spread far more or less than the model's (metres? joints in radians?);
- rotations that match the model better transposed (written column by column?);
- a rank below the robot's own (the poses do not move enough joints);
- few residuals left beyond the unknowns (standard errors resting on a handful of numbers);
- a high share of poses set aside as outliers (something systematic, not gross errors);
- rows repeated exactly (a repeat is not a second measurement: the standard errors shrink).
"""

from __future__ import annotations

import numpy as np

#: An identified joint error above this (deg) is implausible for a calibration.
PLAUSIBLE_DEG = 5.0
#: An identified length or prismatic error above this (mm) is implausible.
PLAUSIBLE_MM = 10.0
#: Without a given noise, a residual above this (mm RMS) is far above any tracker's noise.
PLAUSIBLE_RESIDUAL_MM = 1.0
#: The noise of a laser tracker assumed when none is given: per position coordinate (mm) and
#: per orientation axis of a six-degree-of-freedom probe (deg).
TRACKER_NOISE_MM = 0.03
TRACKER_NOISE_DEG = 0.01
#: A residual RMS (per coordinate or axis) above this many times the noise is warned about.
NOISE_FACTOR = 3.0
#: Fewer residuals than this beyond the unknowns: the standard errors are unreliable.
MIN_DOF = 10
#: More than this share of the poses set aside as outliers is warned about.
OUTLIER_SHARE = 0.1
_HINT = "radians? metres? a measuring frame? see --base (and --tool for a reflector offset)"


def _candidates(model, orientation, far):
    """What a model could be missing when it leaves several times the noise."""
    out = ["units (radians? metres?)"] if far else []
    if not model.base:
        out.append("the measuring frame (--base)")
    if orientation:
        out.append("a rotation of the measured frame against the tool frame (a probe's "
                   "mounting; not modelled: --tool is an offset)")
    elif not model.tool:
        out.append("a reflector offset from the tool frame (--tool)")
    if type(model).__name__ == "Model":
        out.append("an axis misalignment (not in this error model: joint offsets and lengths;"
                   " see --model complete)")
    if model.scheme.coupling is None:     # a declared coupling is already in the model
        out.append("coupled joints (a joint read relative to another, as a FANUC's J3 to J2)")
    out.append("errors no geometric model holds (compliance under gravity or load, backlash, "
               "thermal drift)")
    return out


def _residual(model, result, given, robust):
    """The residual against the noise, position and orientation apart (one line each)."""
    out = []
    kinds = [("position", result.rms_after, given[0], TRACKER_NOISE_MM, "mm", "coordinate")]
    if result.rms_deg_after is not None:
        kinds.append(("orientation", result.rms_deg_after, given[1], TRACKER_NOISE_DEG, "deg",
                      "axis"))
    for kind, rms, noise, typical, unit, per in kinds:
        each = rms / np.sqrt(3.0)
        ratio = each / (noise or typical)
        if not ratio > NOISE_FACTOR:
            continue
        source = (f"the given noise ({noise:g} {unit})" if noise else
                  f"a tracker's typical noise ({typical:g} {unit}, assumed: none was given; "
                  f"--noise-{unit})")
        far = kind == "position" and rms > PLAUSIBLE_RESIDUAL_MM * 10
        hints = _candidates(model, kind == "orientation", far)
        if not robust and kind == "position":
            hints.append("outliers (--robust)")
        out.append(f"the fit leaves {each:.3g} {unit} RMS per {per} in {kind}, {ratio:.3g} "
                   f"times {source}: the model misses an error; candidates: "
                   + ", ".join(hints))
    return out


def _implausible(scheme, result):
    """Estimates too large for a calibration; the complete model's tool rotation is exempt
    with orientations (a probe's mounting, any angle)."""
    bad = []
    mounting = result.used_orientation and result.error_model == "complete"
    for name, unit, ok, v in zip(result.parameters, result.units, result.identifiable,
                                 result.estimate_deg, strict=True):
        limit = PLAUSIBLE_DEG if unit == "deg" else PLAUSIBLE_MM
        if ok and abs(v) > limit and not (mounting and name.startswith("rt")):
            bad.append(f"{name} = {v:.4g} {unit}")
    if not bad:
        return []
    hint = _HINT
    if result.used_orientation and result.error_model == "paper":
        hint += ("; with orientations, a probe turned on the tool (not in --model paper, which "
                 "--tool cannot turn: --model complete identifies the probe's mounting)")
    return [f"implausible estimates ({', '.join(bad)}; a calibration expects below "
            f"{PLAUSIBLE_DEG:g} deg and {PLAUSIBLE_MM:g} mm): {hint}"]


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


def _base(result):
    return np.eye(3) if result.base_rotation is None else result.base_rotation


def _transposed(model, result):
    m = model.m.subset(slice(0, LOOK_POSES))
    if m.rotation is None or not model.orient:
        return []
    from course_kin.numeric.pose_error import rotation_angle

    R = _base(result) @ model.fk(m.q, model.l)[:, :3, :3]
    as_given = np.degrees(np.median(rotation_angle(R @ np.swapaxes(m.rotation, 1, 2))))
    flipped = np.degrees(np.median(rotation_angle(R @ m.rotation)))
    if as_given > 5.0 and flipped < as_given / 3.0:
        return [f"the measured rotations look transposed: the model is {as_given:.3g} deg from "
                f"them as given, {flipped:.3g} deg transposed (median): r11..r33 are row by "
                "row, r12 is row 1, column 2"]
    return []


def structural_rank(scheme, model, names, R_B=None):
    """The identifiability of the same model (with the base ``R_B``) at 40 seeded random poses:
    the robot's own null space, as opposed to a campaign's."""
    from course_kin.analysis.calibration.campaigns import Measurements
    from course_kin.analysis.calibration.design import random_poses
    from course_kin.analysis.calibration.model import State, generic_offsets, preference
    from course_kin.analysis.calibration.rank import analyse
    from course_kin.analysis.calibration.solver import scan

    labels = model.labels                   # each pose seen by every reflector, as measured
    q = np.repeat(random_poses(scheme, 40, seed=0), len(labels), axis=0)
    n = len(q)
    f = None if len(labels) == 1 else np.tile(np.array(labels), 40)
    R = np.broadcast_to(np.eye(3), (n, 3, 3)) if model.orient else None
    probe = model.like(Measurements(q, np.zeros((n, 3)), R, reflector=f))
    u = generic_offsets(len(labels)) if model.tool else np.zeros(3)
    return analyse(scan(probe, State.zero(probe.k, R_B), u).R, names, 40, preference(probe))


def _rank(scheme, model, result):
    ident = result.identifiability
    if ident.rank >= len(ident.parameters):
        return []   # full rank: no spread of poses can tell more (generic.rank <= parameters)
    generic = structural_rank(scheme, model, ident.parameters, _base(result))
    if ident.rank < generic.rank:
        lost = [i for i, ok in enumerate(ident.identifiable) if not ok
                and generic.identifiable[i]]
        return [f"rank {ident.rank} of {len(ident.parameters)}, where poses spread over the "
                f"workspace give {generic.rank}: these poses cannot tell "
                f"{', '.join(ident.parameters[i] for i in lost)} apart from the others ("
                + "; ".join(_how_held(ident, lost, model.k)) + "; move more joints, further)"]
    return []


def _how_held(ident, lost, k):
    """What became of the parameters ``lost``: fitted within a combination, held at 0 (an
    error), or held at the nominal model's registered value (a base or tool unknown)."""
    groups = {"fitted only within their combination": [], "held at 0": [],
              "held at the nominal model's registered value": []}
    for i in lost:
        key = ("fitted only within their combination" if ident.fitted[i] else
               "held at 0" if i < k else "held at the nominal model's registered value")
        groups[key].append(ident.parameters[i])
    return [f"{', '.join(names)} {how}" for how, names in groups.items() if names]


def _dof(model, result):
    kept = int(result.poses - len(result.outliers)) * model.rows
    dof = kept - result.identifiability.rank
    if dof < MIN_DOF:
        return [f"only {dof} residuals beyond the {result.identifiability.rank} unknowns: the "
                "noise and the standard errors rest on so few numbers that they are unreliable"
                " (measure more poses)"]
    return []


def _outlier_share(result):
    share = len(result.outliers) / result.poses
    if share <= OUTLIER_SHARE:
        return []
    return [f"{len(result.outliers)} of {result.poses} poses ({100 * share:.0f} %) were set "
            "aside as outliers: more than a tracker's gross errors; the model likely misses "
            "an error (poses where it is weakest look like outliers) or the noise is larger "
            "than estimated"]


def _repeats(model):
    """Rows repeated exactly (joints and measurement): a cheap key per row, then exact
    comparison of the rows that share one."""
    m = model.m
    rows = np.column_stack([m.q, m.position] + ([m.rotation.reshape(len(m), 9)]
                                                if m.rotation is not None else []))
    key = rows @ np.random.default_rng(0).normal(size=rows.shape[1])
    order = np.argsort(key, kind="stable")
    same = np.flatnonzero(key[order][1:] == key[order][:-1])
    repeats = int(np.sum(np.all(rows[order[same]] == rows[order[same + 1]], axis=1)))
    if not repeats:
        return []
    return [f"{repeats} of {len(m)} rows repeat another row exactly (same joints, same "
            "measurement): a repeat is not a second measurement, and the standard errors "
            "shrink as if it were (remove the repeats)"]


def warnings_for(scheme, model, result, given=(None, None), robust=False) -> list[str]:
    """Every warning for a fit, in a fixed order (see the module). ``given``: the noise the
    caller gave (mm, deg; None where not given); ``robust``: outliers were looked for."""
    return (_spread(scheme, model) + _transposed(model, result)
            + _residual(model, result, given, robust)
            + _implausible(scheme, result) + _rank(scheme, model, result)
            + _dof(model, result) + _outlier_share(result) + _repeats(model))


#: The poses (at most) the outliers' joint-space clustering is judged on, and the random draws
#: of as many poses it is compared with.
CLUSTER_POSES = 200
CLUSTER_DRAWS = 200


def _nearest(x):
    """The median distance from each point of ``x`` (k, n) to its nearest other point."""
    d = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    np.fill_diagonal(d, np.inf)
    return float(np.median(np.sqrt(d.min(axis=1))))


def _clustered(q, out, rng) -> bool:
    """Whether the distinct poses of the rows ``out`` sit closer together in joint space
    (scaled by each joint's spread) than as many distinct poses drawn at random, in 99 of 100
    draws."""
    poses, which = np.unique(q, axis=0, return_inverse=True)
    mine = np.unique(np.ravel(which)[out])
    if len(mine) < 3 or len(mine) >= len(poses):
        return False
    spread = poses.std(axis=0)
    x = poses / np.where(spread > 0, spread, 1.0)
    draws = [_nearest(x[rng.choice(len(poses), len(mine), replace=False)])
             for _ in range(CLUSTER_DRAWS)]
    return _nearest(x[mine]) < np.quantile(draws, 0.01)


def _whole_poses(model, outliers) -> int:
    """With several reflectors: how many poses had every row set aside, when they are two or
    more and at least half of the poses with a row set aside (else 0)."""
    if len(model.labels) == 1 or len(outliers) == 0:
        return 0
    _, which, rows = np.unique(model.m.q, axis=0, return_inverse=True, return_counts=True)
    hit = np.bincount(np.ravel(which)[np.asarray(outliers)], minlength=len(rows))
    whole = int(np.sum((hit == rows) & (rows > 1)))
    return whole if whole >= 2 and 2 * whole >= np.count_nonzero(hit) else 0


def systematic_outliers(model, result, r_mm) -> list[str]:
    """With ``robust``: whether the poses set aside look systematic rather than gross, seen in
    two ways: clustered in joint space (closer to one another than as many poses drawn at
    random from the campaign, in 99 of 100 draws), or residuals that point the same way (the
    mean of their directions longer than 0.5 and than 3 / sqrt(k); a tracker's gross errors
    point anywhere). The joint-space test is over distinct poses (the rows of the reflectors
    of one pose are one pose). With several reflectors, a third: every reflector of two poses
    or more set aside together, and those poses at least half of the poses touched (a
    tracker's gross error spoils one reading, not all of a pose's). ``r_mm``: the position
    residuals (3, N)."""
    out = np.asarray(result.outliers, dtype=int)
    if len(out) < 3:
        return []
    rng = np.random.default_rng(0)
    if len(out) > CLUSTER_POSES:
        out = np.sort(rng.choice(out, CLUSTER_POSES, replace=False))
    seen = []
    if _clustered(model.m.q, out, rng):
        seen.append("they sit together in joint space")
    whole = _whole_poses(model, result.outliers)
    if whole:
        seen.append(f"every reflector of {whole} poses was set aside together: a tracker's "
                    "gross error spoils one reading, not all of a pose's")
    u = r_mm[:, out].T
    u = u / np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-300)
    if np.linalg.norm(u.mean(axis=0)) > max(0.5, 3.0 / np.sqrt(len(out))):
        seen.append("their residuals point the same way")
    if not seen:
        return []
    every = float(np.sqrt(np.mean(result.residuals_mm**2)))
    rows = "poses" if len(model.labels) == 1 else "points"
    return [f"the {len(result.outliers)} {rows} set aside look systematic, not gross ("
            + " and ".join(seen) + "): the model likely misses an error where they are; judge "
            f"the fit by its RMS over all poses ({every:.4g} mm) and on fresh poses "
            f"(--validate), not by the inliers' ({result.rms_after:.4g} mm)"]


#: Validation RMS above this many times the fit's residual is warned about.
VALIDATION_FACTOR = 5.0


def validate(scheme, result, measurements, session: bool = False) -> dict:
    """Predicted against measured positions of fresh poses (mm, in the measuring frame):
    ``rms_mm``, ``max_mm`` and ``poses`` with the calibrated model, and ``before`` (``rms_mm``,
    ``max_mm``) with the nominal model at the base and tool registered on the calibration's
    poses, so the improvement is the calibration's alone.

    ``session``: the fresh poses were measured in a new session (the tracker moved): its frame
    is registered first, on these poses (a rigid motion of the measurements, six unknowns,
    for each model), and given as ``session`` (translation, rotation vector of the new frame
    in the old one). With ``session``, a validation still far beyond the fit's residual is
    tried again with every reflector's offset registered too (a reflector moved on the tool,
    or another probe): when that explains it, ``reflector_moved`` gives the RMS it leaves and
    the largest shift (mm). ``warnings``: a validation far beyond the fit's residual, said
    with its likely causes. A fresh pose's reflector must be one of the calibration's."""
    from course_kin.analysis.calibration.solver import register
    from course_kin.model.scheme import check_scheme
    from course_kin.numeric.pose_error import rotation_vector

    check_scheme(scheme)
    m = measurements
    if m.q.shape[1] != scheme.n_joints:
        raise ValueError(f"measurements: expected {scheme.n_joints} joints, got {m.q.shape[1]}")
    frames = {}

    def distances(nominal):
        p = result.predict(scheme, m.q, nominal, m.reflector)
        if session:                         # measured = R p + t: the new session's frame
            R, t = register(p, m.position)
            frames[nominal] = R, t
            p = p @ R.T + t
        d = np.linalg.norm(p - m.position, axis=1)
        return {"rms_mm": float(np.sqrt(np.mean(d**2))), "max_mm": float(d.max())}

    out = {**distances(False), "poses": len(m), "before": distances(True)}
    if session:
        R, t = frames[False]
        out["session"] = {"translation_mm": [float(v) for v in t],
                          "rotation_vector_deg": [float(v) for v in
                                                  np.rad2deg(rotation_vector(R))]}
    moved = (_remounted(scheme, result, m, frames[False])
             if session and result.tool_offset is not None
             and out["rms_mm"] > VALIDATION_FACTOR * result.rms_after else None)
    if moved is not None:
        out["reflector_moved"] = moved
    out["warnings"] = _far_validation(result, out, session)
    return out


def _remounted(scheme, result, m, frame):
    """The session's frame and a shift of every reflector's offset (mm, tool frame) registered
    together on the fresh poses, the calibrated model kept: ``{"rms_mm", "shift_mm"}`` (the
    largest shift), or None when that explains little (a reflector moved on the tool, or
    another probe, between the sessions, tells itself by a residual that falls to the fit's)."""
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    u = np.asarray(result.tool_offset, dtype=float)
    labels = np.array(result.reflectors)
    where = (np.zeros(len(m), dtype=int) if u.ndim == 1
             else np.searchsorted(labels, m.reflector))
    base = result.predict(scheme, m.q)              # the calibrated points, the old frame
    T = result.frames(scheme, m.q)
    turn = result.base_rotation if result.base_rotation is not None else np.eye(3)
    R0, t0 = frame

    def residuals(x):
        du = x[6:].reshape(-1, 3)[where]
        p = base + np.einsum("nij,nj->ni", T[:, :3, :3], du) @ turn.T
        R = Rotation.from_rotvec(x[:3]).as_matrix() @ R0
        return (p @ R.T + t0 + x[3:6] - m.position).ravel()

    x0 = np.zeros(6 + u.size)
    fit = least_squares(residuals, x0, method="lm" if 3 * len(m) >= len(x0) else "trf")
    rms = float(np.sqrt(np.mean(np.sum(fit.fun.reshape(-1, 3) ** 2, axis=1))))
    if not (rms <= VALIDATION_FACTOR * result.rms_after and rms < 0.5 * _rms(base, m, frame)):
        return None
    shift = float(np.max(np.linalg.norm(fit.x[6:].reshape(-1, 3), axis=1)))
    return {"rms_mm": rms, "shift_mm": shift}


def _rms(p, m, frame):
    R, t = frame
    d = np.linalg.norm(p @ R.T + t - m.position, axis=1)
    return float(np.sqrt(np.mean(d**2)))


def _far_validation(result, check, session):
    ratio = check["rms_mm"] / max(result.rms_after, 1e-12)
    if ratio <= VALIDATION_FACTOR:
        return []
    causes = ([] if session else ["a new measuring session (the tracker moved since the "
                                  "calibration: --session registers its frame)"])
    moved = check.get("reflector_moved")
    if moved:
        causes.insert(0, f"a reflector moved on the tool (or another probe) between the "
                         f"sessions: with its offset registered too the fresh poses are "
                         f"{moved['rms_mm']:.4g} mm RMS from the model, the offset "
                         f"{moved['shift_mm']:.3g} mm away from the calibration's")
    causes += ["poses outside the calibrated workspace", "an error the model misses"]
    return [f"the fresh poses are {check['rms_mm']:.4g} mm RMS from the calibrated model, "
            f"{ratio:.3g} times the fit's residual ({result.rms_after:.4g} mm): likely "
            + ", or ".join(causes)]
