"""Before and after, honestly: "before" is the nominal model at its best measuring frame and
reflector offset (registered on the same poses), so the improvement printed is the
calibration's; a column that vanishes where the fit starts does not make an estimate diverge;
every parameter the fit moved is printed with its value.

Campaigns are measured with the independent numpy model of tests/conftest.py (FANUC) or with
planted truths; the registration is checked against scipy's ``least_squares`` on that model.
"""

import json

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from course_kin import load_robot, pose_function, robot_file
from course_kin.analysis.calibration import Measurements, identify, random_poses, solver, validate
from course_kin.analysis.calibration.model import Model, State
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
TRUE_DQ = np.deg2rad([0.3, -0.45, 0.2, 0.5, -0.35])
TRUE_DL = np.array([0.6, -0.8, 0.4, -0.2, 0.75])
R_TRACKER = Rotation.from_rotvec(np.deg2rad(25.0) * np.array([0.6, -0.8, 0.0])).as_matrix()
T_TRACKER = np.array([1200.0, -400.0, 300.0])
REFLECTOR = np.array([25.0, -15.0, 60.0])


def _tracker(fanuc_reference, poses, seed, noise=0.01):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    T = fanuc_reference(q, L, TRUE_DQ, TRUE_DL)[-1]
    p = (T[:, :3, 3] + T[:, :3, :3] @ REFLECTOR) @ R_TRACKER.T + T_TRACKER
    return Measurements(q, p + rng.normal(0, noise, p.shape))


def _nominal_points(fanuc_reference, q, x):
    """The nominal model (no error) in the tracker: x = (rotation vector, translation, tool)."""
    R = Rotation.from_rotvec(x[:3]).as_matrix()
    T = fanuc_reference(q, L)[-1]
    return (T[:, :3, 3] + T[:, :3, :3] @ x[6:9]) @ R.T + x[3:6]


def _scipy_registration(fanuc_reference, m):
    x0 = np.r_[Rotation.from_matrix(R_TRACKER).as_rotvec(), T_TRACKER, REFLECTOR]

    def residuals(x):
        return (_nominal_points(fanuc_reference, m.q, x) - m.position).ravel()

    return least_squares(residuals, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15).x


def _rms(d):
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def test_before_is_the_nominal_model_at_its_best_frame_and_reflector(fanuc_reference):
    m = _tracker(fanuc_reference, 40, seed=2)
    result = identify(SCHEME, m, base=True, tool=True)
    x = _scipy_registration(fanuc_reference, m)
    expected = _rms(_nominal_points(fanuc_reference, m.q, x) - m.position)
    assert expected < 5.0                      # the robot's errors, not the reflector's 60 mm
    assert result.rms_before == pytest.approx(expected, rel=1e-6)
    np.testing.assert_allclose(result.registered_tool_offset, x[6:9], atol=1e-6)
    np.testing.assert_allclose(result.registered_base_translation, x[3:6], atol=1e-6)
    assert result.success and result.rms_after < 0.03
    assert "best base and tool" in result.table()
    assert json.loads(json.dumps(result.as_dict()))["registration"]["tool_offset_mm"] == \
        pytest.approx(x[6:9], abs=1e-6)


def test_validation_says_before_and_after(fanuc_reference, tmp_path, capsys):
    m = _tracker(fanuc_reference, 40, seed=3)
    fresh = _tracker(fanuc_reference, 30, seed=4)
    result = identify(SCHEME, m, base=True, tool=True)
    check = validate(SCHEME, result, fresh)
    x = _scipy_registration(fanuc_reference, m)
    before = np.linalg.norm(_nominal_points(fanuc_reference, fresh.q, x) - fresh.position, axis=1)
    assert check["before"]["rms_mm"] == pytest.approx(_rms(before[:, None]), rel=1e-6)
    assert check["before"]["max_mm"] == pytest.approx(before.max(), rel=1e-6)
    assert check["rms_mm"] < 0.05 < check["before"]["rms_mm"]
    paths = []
    for name, campaign in (("c.csv", m), ("v.csv", fresh)):
        path = tmp_path / name
        rows = np.column_stack([np.rad2deg(campaign.q), campaign.position])
        path.write_text("q1,q2,q3,q4,q5,x,y,z\n"
                        + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
        paths.append(str(path))
    assert main(["calibrate", paths[0], "--base", "--tool", "--validate", paths[1]]) == 0
    out = capsys.readouterr().out
    line = [s for s in out.splitlines() if s.startswith("validation")][0]
    assert (f"RMS {check['before']['rms_mm']:.4f} mm before, {check['rms_mm']:.4f} mm after"
            in line)


PUMA = load_robot(robot_file("puma560"))


def _puma_campaign(seed, poses=60):
    """Positions of a point 30, 20, 80 mm from the PUMA's tool frame, in a tracker frame."""
    rng = np.random.default_rng(seed)
    dq = np.deg2rad(rng.normal(0, 0.1, PUMA.n_joints))
    dl = rng.normal(0, 0.3, len(PUMA.lengths))
    q = random_poses(PUMA, poses, seed=rng)
    T = pose_function(PUMA)(q, None, dq, dl)
    R = Rotation.from_rotvec(rng.normal(0, 0.5, 3)).as_matrix()
    p = (T[:, :3, 3] + T[:, :3, :3] @ np.array([30.0, 20.0, 80.0])) @ R.T + [1500, -300, 200]
    return Measurements(q, p + rng.normal(0, 0.01, p.shape)), np.r_[np.rad2deg(dq), dl]


@pytest.mark.parametrize("seed", range(4))
def test_the_puma_positions_only_with_a_reflector_stays_within_its_standard_errors(seed):
    """The fit used to start at a zero tool offset, where the wrist roll's column vanishes:
    dq4 went to 1e13 deg. It now starts at the nominal model's registration."""
    m, truth = _puma_campaign(seed)
    result = identify(PUMA, m, base=True, tool=True)
    assert result.success
    ok = result.identifiable
    assert ok[3]                                                  # dq4 is identified
    z = (result.estimate_deg[ok] - truth[ok]) / result.std_error_deg[ok]
    assert np.all(np.abs(z) < 4.5), z
    assert np.all(np.abs(result.estimate_deg) < 2.0)


def test_a_column_vanishing_at_the_start_gets_a_damped_step():
    """From a zero tool offset itself (no registration), the solver neither diverges nor stops:
    Marquardt's scaling is floored and a turn of more than MAX_TURN_DEG is damped."""
    m, truth = _puma_campaign(0)
    model = Model(PUMA, m, PUMA.nominal_lengths, False, True, True, 0.01, 1.0)
    from course_kin.analysis.calibration.solver import register

    nominal, _ = model.predict(m.q, State.zero(model.k))
    start = State.zero(model.k, *register(nominal, m.position))
    active = np.ones(model.p, dtype=bool)
    active[[0, 5, 6]] = False                     # dq1, dq6, dd1: in the base's combinations
    out = solver.solve(model, start, active)
    assert out.success and np.all(np.abs(out.state.e) < 2.0), out.state.e
    np.testing.assert_allclose(out.state.u, [30.0, 20.0, 80.0], atol=0.5)


def test_every_parameter_the_fit_moved_is_printed_with_its_value():
    """course_arm6: some lengths are fitted within a combination (dl4x with dl5x). The JSON
    gives their values, so its numbers (null = held at 0) predict what the fit predicts."""
    arm = load_robot(robot_file("course_arm6.urdf"))
    rng = np.random.default_rng(0)
    dq = np.deg2rad(rng.normal(0, 0.1, arm.n_joints))
    dl = rng.normal(0, 0.3, len(arm.lengths))
    fk = pose_function(arm)
    q = random_poses(arm, 60, seed=rng)
    m = Measurements(q, fk(q, None, dq, dl)[:, :3, 3] + rng.normal(0, 0.01, (60, 3)))
    result = identify(arm, m)
    record = result.as_dict()
    combined = [n for n, ok, f in zip(record["parameters"], record["identifiable"],
                                      record["fitted"], strict=True) if f and not ok]
    assert "dl4x" in combined
    text = result.table()
    for name in combined:
        line = [s for s in text.splitlines() if s.startswith(name + " ")][0]
        assert "held at 0" not in line and "combination" in line
    e = np.array([0.0 if v is None else v for v in record["estimate"]])
    n = arm.n_joints
    fresh = random_poses(arm, 50, seed=9)
    printed = fk(fresh, None, np.deg2rad(e[:n]), e[n:])[:, :3, 3]
    np.testing.assert_allclose(printed, result.predict(arm, fresh), atol=1e-9)
    truth = fk(fresh, None, dq, dl)[:, :3, 3]
    assert np.max(np.linalg.norm(printed - truth, axis=1)) < 0.05


def _moved(m, rotvec_deg, shift):
    """The same poses measured after the tracker moved: a rigid motion of the measurements."""
    R = Rotation.from_rotvec(np.deg2rad(rotvec_deg)).as_matrix()
    return Measurements(m.q, m.position @ R.T + shift), R


def test_a_new_measuring_session_is_registered_or_warned_about(fanuc_reference, tmp_path,
                                                               capsys):
    m = _tracker(fanuc_reference, 40, seed=5)
    result = identify(SCHEME, m, base=True, tool=True)
    fresh, R = _moved(_tracker(fanuc_reference, 30, seed=6), [3.0, -2.0, 5.0], [250, -80, 40])
    plain = validate(SCHEME, result, fresh)
    assert plain["rms_mm"] > 100
    assert len(plain["warnings"]) == 1 and "--session" in plain["warnings"][0]
    session = validate(SCHEME, result, fresh, session=True)
    assert session["rms_mm"] < 0.05 and session["warnings"] == []
    assert session["before"]["rms_mm"] > 10 * session["rms_mm"]
    np.testing.assert_allclose(session["session"]["rotation_vector_deg"], [3.0, -2.0, 5.0],
                               atol=1e-3)
    np.testing.assert_allclose(session["session"]["translation_mm"], [250, -80, 40], atol=0.05)
    paths = []
    for name, campaign in (("c.csv", m), ("v.csv", fresh)):
        rows = np.column_stack([np.rad2deg(campaign.q), campaign.position])
        path = tmp_path / name
        path.write_text("q1,q2,q3,q4,q5,x,y,z\n"
                        + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
        paths.append(str(path))
    args = ["calibrate", paths[0], "--base", "--tool", "--validate", paths[1]]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "new measuring session" in err
    assert main([*args, "--session", "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert json.loads(captured.out)["validation"]["rms_mm"] < 0.05
    assert main(["calibrate", paths[0], "--session"]) == 2
    assert "--session: expected --validate" in capsys.readouterr().err
