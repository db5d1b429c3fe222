"""The complete error model (``identify(..., model="complete")``, ``calibrate --model complete``).

The campaigns are made by a model written here, apart from the package: plain 4 x 4 products
of each link's steps (read off the scheme's links), with a small transform Trans(d) Rot(r)
inserted before every joint's motion and one after the last frame, at planted values (axis
tilts of 0.05 deg, origin offsets of 0.1 mm, a measuring frame turned 25 deg, a reflector). The
same model, fitted by scipy's ``least_squares``, is the independent fit the package's must
equal. Robots: the paper's FANUC, the PUMA 560 and course_arm6 (a URDF).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from course_kin import load_robot, robot_file
from course_kin.analysis.calibration import identify
from course_kin.analysis.calibration.campaigns import Measurements, write_measurements
from course_kin.analysis.calibration.design import random_poses
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME as FANUC

ROBOTS = {"fanuc": FANUC, "puma560": load_robot(robot_file("puma560")),
          "course_arm6": load_robot(robot_file("course_arm6.urdf"))}
NOISE_MM = 0.005
R_TRACKER = Rotation.from_rotvec(np.deg2rad(25.0) * np.array([0.6, -0.8, 0.0])).as_matrix()
T_TRACKER = np.array([1200.0, -400.0, 300.0])
REFLECTOR = np.array([25.0, -15.0, 60.0])
NAME = re.compile(r"^([dr])(\d+|t)([xyz])$")


# --- the independent model ---------------------------------------------------------------------

def _trans(v):
    T = np.eye(4)
    T[:3, 3] = v
    return T


def _rot(R):
    T = np.eye(4)
    T[:3, :3] = R
    return T


def _entry(e, lengths):
    if isinstance(e, str):
        return -lengths[e[1:]] if e.startswith("-") else lengths[e]
    return float(e)


def _constant(step, lengths):
    kind = step[0]
    if kind == "trans":
        return _trans([_entry(e, lengths) for e in step[1]])
    if kind == "rot":
        return _rot(Rotation.from_euler(step[1], step[2], degrees=True).as_matrix())
    if kind == "rpy":
        return _rot(Rotation.from_euler("ZYX", step[1][::-1]).as_matrix())
    return _rot(np.array(step[1], dtype=float).reshape(3, 3))


def _axis(axis):
    if isinstance(axis, str):
        return np.eye(3)["xyz".index(axis)]
    return np.asarray(axis, dtype=float) / np.linalg.norm(axis)


def _errors(values):
    """{origin: (d mm, r deg)} and {joint: dq} from a dict of named values."""
    origins, dq = {}, {}
    for name, v in values.items():
        if name.startswith("dq"):
            dq[int(name[2:])] = v
            continue
        kind, origin, axis = NAME.match(name).groups()
        d, r = origins.setdefault(origin, (np.zeros(3), np.zeros(3)))
        (d if kind == "d" else r)["xyz".index(axis)] = v
    return origins, dq


def _turns(rotvecs):
    return Rotation.from_rotvec(rotvecs).as_matrix()


def tool_frames(scheme, q, values):
    """The tool frames (N, 4, 4) at joint values q (N, n, rad) with the named errors: the
    constant transforms between two joints multiplied together first (4 x 4), then once into
    the N frames."""
    lengths = dict(zip(scheme.lengths, scheme.nominal_lengths, strict=True))
    origins, dq = _errors(values)
    q = np.atleast_2d(q)
    T, C = np.broadcast_to(np.eye(4), (len(q), 4, 4)), np.eye(4)
    for link in scheme.links:
        for step in link.before:
            C = C @ _constant(step, lengths)
        C = C @ _trans([_entry(e, lengths) for e in link.offset])
        if link.kind != "fixed":
            d, r = origins.get(str(link.joint), (np.zeros(3), np.zeros(3)))
            C = C @ _trans(d) @ _rot(_turns(np.deg2rad(r)))
            value = q[:, link.joint - 1]
            M = np.broadcast_to(np.eye(4), (len(q), 4, 4)).copy()
            if link.kind == "revolute":
                value = value + np.deg2rad(dq.get(link.joint, 0.0))
                M[:, :3, :3] = _turns(value[:, None] * _axis(link.axis))
            else:
                M[:, :3, 3] = (value + dq.get(link.joint, 0.0))[:, None] * _axis(link.axis)
            T, C = T @ C @ M, np.eye(4)
        if link.rotation_deg is not None:
            C = C @ _constant(("rot", *link.rotation_deg), lengths)
        for step in link.after:
            C = C @ _constant(step, lengths)
    d, r = origins.get("t", (np.zeros(3), np.zeros(3)))
    return T @ C @ _trans(d) @ _rot(_turns(np.deg2rad(r)))


def measured(scheme, q, values, R_B=R_TRACKER, t_B=T_TRACKER, u=REFLECTOR):
    T = tool_frames(scheme, q, values)
    return (T[:, :3, 3] + T[:, :3, :3] @ u) @ R_B.T + t_B


def planted(scheme, names, seed):
    """0.1 mm at every origin translation, 0.05 deg of tilt at every origin rotation (random
    signs), joint offsets of 0.1 deg (or mm)."""
    signs = np.random.default_rng(seed).choice([-1.0, 1.0], len(names))
    return {n: s * (0.05 if n.startswith("r") else 0.1)
            for n, s in zip(names, signs, strict=True)}


def campaign(scheme, truth, poses, seed):
    q = random_poses(scheme, poses, seed=seed)
    p = measured(scheme, q, truth)
    p = p + np.random.default_rng(seed + 100).normal(0.0, NOISE_MM, p.shape)
    return Measurements(q, p)


def _rms(d):
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def scipy_fit(scheme, names, m):
    """The independent complete fit: every named error, the measuring frame and the reflector,
    by scipy's Levenberg-Marquardt (MINPACK; started at the true frame and reflector, errors at
    zero). Its position RMS. (Its "trf" reached the same RMS, to 1e-11, for 3-4 times the CPU.)"""
    k = len(names)

    def residuals(x):
        values = dict(zip(names, x[:k], strict=True))
        R = Rotation.from_rotvec(x[k:k + 3]).as_matrix()
        return (measured(scheme, m.q, values, R, x[k + 3:k + 6], x[k + 6:]) - m.position).ravel()

    x0 = np.concatenate([np.zeros(k), Rotation.from_matrix(R_TRACKER).as_rotvec(), T_TRACKER,
                         REFLECTOR])
    out = least_squares(residuals, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=2000)
    assert out.success, out.message
    return _rms(out.fun.reshape(-1, 3))


# --- the tests ---------------------------------------------------------------------------------

@pytest.fixture(scope="module", params=sorted(ROBOTS))
def fitted(request):
    scheme = ROBOTS[request.param]
    probe = identify(scheme, campaign(scheme, {}, 60, 0), model="complete", base=True,
                     tool=True)
    truth = planted(scheme, probe.parameters, seed=1)
    m = campaign(scheme, truth, 120, 2)
    fresh = campaign(scheme, truth, 60, 3)
    result = identify(scheme, m, model="complete", base=True, tool=True, noise_mm=NOISE_MM)
    return scheme, truth, m, fresh, result


def test_the_complete_model_recovers_the_truth_within_its_standard_errors(fitted):
    scheme, truth, _, _, result = fitted
    assert result.success
    ok = result.identifiability.identifiable[: len(result.parameters)]
    assert ok.sum() >= 5, result.null_space
    est = result.estimate_deg[ok]
    std = result.std_error_deg[ok]
    true = np.array([truth[n] for n, good in zip(result.parameters, ok, strict=True) if good])
    z = (est - true) / std
    named = dict(zip(np.array(result.parameters)[ok], z.round(2), strict=True))
    assert np.all(np.abs(z) < 4.5), named
    assert 0.3 < np.sqrt(np.mean(z**2)) < 2.0             # honest, neither too wide nor narrow


def test_the_complete_model_predicts_fresh_poses_to_the_noise_and_the_paper_model_does_not(
        fitted):
    scheme, _, m, fresh, result = fitted
    noise = np.sqrt(3) * NOISE_MM                       # the RMS distance of pure noise
    complete = _rms(result.predict(scheme, fresh.q) - fresh.position)
    assert complete < 1.3 * noise
    paper = identify(scheme, m, base=True, tool=True, noise_mm=NOISE_MM)
    left = _rms(paper.predict(scheme, fresh.q) - fresh.position)
    assert left > 3 * noise
    assert any("--model complete" in w for w in paper.warnings)


def test_the_fit_reaches_the_independent_scipy_fit(fitted):
    scheme, truth, m, _, result = fitted
    rms = scipy_fit(scheme, list(truth), m)
    assert result.rms_after == pytest.approx(rms, rel=1e-6)


def test_the_jacobian_is_the_derivative_of_the_tool_frame():
    """At a state away from zero, every kinematic position column against central differences
    of the package's own residuals, and the tool frames against the independent model."""
    from course_kin.analysis.calibration.complete import CompleteModel
    from course_kin.analysis.calibration.model import State

    scheme = ROBOTS["course_arm6"]
    q = random_poses(scheme, 8, seed=4)
    model = CompleteModel(scheme, Measurements(q, np.zeros((8, 3))), scheme.nominal_lengths,
                          False, False, True, 1.0, 1.0)
    e = np.random.default_rng(5).normal(0.0, 0.5, model.k)
    state = State.zero(model.k)._replace(e=e, u=np.array([10.0, -20.0, 30.0]))
    T = model.frames(slice(None), state)
    ours = tool_frames(scheme, q, dict(zip(model.names, e, strict=True)))
    assert np.allclose(np.moveaxis(T, -1, 0), ours, atol=1e-9)
    pos, _ = model.jacobian(slice(None), state, T)
    h = 1e-5
    for j in range(model.k):
        up, down = e.copy(), e.copy()
        up[j] += h
        down[j] -= h
        fd = (model.residuals(slice(None), state._replace(e=up))[0]
              - model.residuals(slice(None), state._replace(e=down))[0]) / (2 * h)
        assert np.allclose(pos[j], fd, atol=1e-6 * max(1.0, np.abs(fd).max())), model.names[j]


def test_the_joints_own_motion_is_left_out():
    from course_kin.analysis.calibration.complete import origin_layout

    names = origin_layout(FANUC)[0]
    assert "r1z" not in names and "r2x" not in names and "r5y" not in names
    assert {"r1x", "r1y", "d1z", "r2y", "r2z", "dtx", "rtz"} <= set(names)


def test_the_cli_fits_the_complete_model(tmp_path, capsys):
    scheme = FANUC
    names = identify(scheme, campaign(scheme, {}, 40, 0), model="complete").parameters
    truth = planted(scheme, names, seed=1)
    q = random_poses(scheme, 80, seed=6)
    p = measured(scheme, q, truth, np.eye(3), np.zeros(3), np.zeros(3))
    path = tmp_path / "c.csv"
    write_measurements(path, scheme, Measurements(q, p))
    assert main(["calibrate", str(path), "--model", "complete", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert main(["calibrate", str(path), "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert record["model"] == "complete" and paper["model"] == "paper"
    assert record["parameters"] == list(names)
    assert record["rms_residual_mm"]["after"] < 1e-3 < paper["rms_residual_mm"]["after"] / 30
    assert main(["calibrate", str(path), "--model", "full"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "paper, complete" in err[0]


@pytest.mark.parametrize("name", ["puma560", "course_arm6"])
def test_with_orientations_the_rank_is_everetts_count_and_the_truth_is_found(name):
    """Full poses of a six-revolute arm: 4 R + 6 = 30 independent errors (Everett's count),
    the identifiable ones within their standard errors of the planted truth."""
    scheme = ROBOTS[name]
    names = identify(scheme, campaign(scheme, {}, 40, 0), model="complete").parameters
    truth = planted(scheme, names, seed=1)
    q = random_poses(scheme, 60, seed=7)
    T = tool_frames(scheme, q, truth)
    rng = np.random.default_rng(8)
    p = T[:, :3, 3] + rng.normal(0.0, NOISE_MM, (60, 3))
    turn = Rotation.from_rotvec(rng.normal(0.0, np.deg2rad(0.002), (60, 3))).as_matrix()
    result = identify(scheme, Measurements(q, p, turn @ T[:, :3, :3]), model="complete",
                      noise_mm=NOISE_MM, noise_deg=0.002)
    assert result.identifiability.rank == 30
    ok = result.identifiability.identifiable
    true = np.array([truth[n] for n, good in zip(names, ok, strict=True) if good])
    z = (result.estimate_deg[ok] - true) / result.std_error_deg[ok]
    assert ok.sum() >= 15 and np.all(np.abs(z) < 4.5)
    assert result.rms_deg_after < 2 * np.sqrt(3) * 0.002


def test_compensate_reads_a_complete_calibration(tmp_path, capsys):
    """J2's axis tilted 0.05 deg (no joint or length error can say it): compensate reads the
    complete model's result and its command is never worse on the planted robot, in position
    and orientation (this file's independent chain), and corrects the position."""
    scheme = FANUC
    truth = {"r2y": 0.05}
    q = random_poses(scheme, 40, seed=6)
    path = tmp_path / "c.csv"
    T = tool_frames(scheme, q, truth)
    write_measurements(path, scheme, Measurements(q, T[:, :3, 3], T[:, :3, :3]))
    assert main(["calibrate", str(path), "--model", "complete", "--json"]) == 0
    (tmp_path / "r.json").write_text(capsys.readouterr().out)
    pose = np.radians([0.0, 10.0, 20.0, 0.0, 30.0])
    assert main(["compensate", "--calibration", str(tmp_path / "r.json"), "--json",
                 "--q", "0", "10", "20", "0", "30"]) == 0
    command = np.radians(json.loads(capsys.readouterr().out)["command_deg"])
    nominal = tool_frames(scheme, pose, {})[0]
    before, after = tool_frames(scheme, pose, truth)[0], tool_frames(scheme, command, truth)[0]

    def angle(X):
        return Rotation.from_matrix(X[:3, :3] @ nominal[:3, :3].T).magnitude()

    pos_b, pos_a = (np.linalg.norm(X[:3, 3] - nominal[:3, 3]) for X in (before, after))
    assert pos_a < pos_b / 10 and angle(after) <= angle(before) + 1e-9


def test_write_robot_writes_the_complete_model(tmp_path, capsys):
    scheme = FANUC
    truth = {"r2y": 0.05, "d3x": 0.2}
    q = random_poses(scheme, 40, seed=6)
    path = tmp_path / "c.csv"
    write_measurements(path, scheme, Measurements(q, measured(scheme, q, truth, np.eye(3),
                                                             np.zeros(3), np.zeros(3))))
    out = tmp_path / "robot.toml"
    assert main(["calibrate", str(path), "--model", "complete", "--write-robot", str(out)]) == 0
    assert "calibrated robot written to" in capsys.readouterr().out
    fresh = random_poses(scheme, 5, seed=7)
    for qi, planted in zip(fresh, tool_frames(scheme, fresh, truth), strict=True):
        edge = [repr(float(v)) for v in np.degrees(qi)]
        assert main(["pose", "--robot", str(out), "--q", *edge, "--json"]) == 0
        real = np.array(json.loads(capsys.readouterr().out)["real"])
        assert np.abs(real[:3, 3] - planted[:3, 3]).max() < 1e-6


def test_a_probe_turned_on_the_tool_is_the_set_up_not_the_robot():
    """Full poses measured by a probe turned 70 deg on the tool (its mounting): "before" is the
    nominal model at its best frame, reflector and mounting, the fit's tool rotation is that
    mounting, no estimate is called implausible for it (the paper's model is told where to go)."""
    scheme = ROBOTS["puma560"]
    names = identify(scheme, campaign(scheme, {}, 40, 0), model="complete").parameters
    truth = planted(scheme, names, seed=2)
    q = random_poses(scheme, 50, seed=9)
    T = tool_frames(scheme, q, truth)
    mounting = Rotation.from_rotvec(np.deg2rad(70.0) * np.array([0.48, 0.6, 0.64])).as_matrix()
    p = measured(scheme, q, truth)
    rng = np.random.default_rng(10)
    p = p + rng.normal(0.0, NOISE_MM, p.shape)
    R = R_TRACKER @ T[:, :3, :3] @ mounting
    m = Measurements(q, p, R)
    result = identify(scheme, m, base=True, tool=True, model="complete")
    assert result.rms_deg_before < 0.5 < 60.0               # the robot's tilts, not the probe
    nominal = tool_frames(scheme, q, {})
    angle = Rotation.from_matrix(np.swapaxes(nominal[:, :3, :3], 1, 2) @ R_TRACKER.T @ R)
    assert np.median(np.rad2deg(angle.magnitude())) == pytest.approx(70.0, abs=1.0)
    assert result.rms_after < 3 * NOISE_MM * np.sqrt(3) and result.rms_deg_after < 1e-3
    assert not any("implausible" in w for w in result.warnings), result.warnings
    paper = identify(scheme, m, base=True, tool=True)
    said = " ".join(paper.warnings)
    assert "--model complete identifies the probe's mounting" in said
    # "before" is the nominal model's, whichever error model is fitted after it
    assert paper.rms_before == pytest.approx(result.rms_before, rel=1e-6)
    assert paper.rms_deg_before == pytest.approx(result.rms_deg_before, rel=1e-6)
