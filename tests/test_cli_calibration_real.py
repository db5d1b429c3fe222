"""Real campaigns on the command line: a laser tracker's frame, a reflector offset, outliers,
hold-out validation, and the exports and mistakes a real user makes.

Every campaign is written by the test from the independent numpy model of ``tests/conftest.py``
(the measuring frame and the reflector applied here, by hand), never by the package.
"""

import csv
import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from course_kin.cli.main import main

NOMINAL = [350.0, 150.0, 250.0, 220.0, 225.0]
TRUE_DQ_DEG = [0.3, -0.45, 0.2, 0.5, -0.35]
TRUE_DL_MM = [0.6, -0.8, 0.4, -0.2, 0.75]
HEADER = ["q1", "q2", "q3", "q4", "q5", "x", "y", "z"]
R_HEADER = [f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
AXIS = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
TRACKER_R = Rotation.from_rotvec(np.deg2rad(10.0) * AXIS).as_matrix()   # 10 deg, skew axis
TRACKER_T = np.array([700.0, -600.0, 380.0])                            # about 1 m away
REFLECTOR = np.array([30.0, 20.0, 80.0])                                # mm, in the tool frame
NOISE = 0.01


def run_main(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write(path, q_deg, p, R=None, fmt=repr, bom=False):
    with open(path, "w", newline="", encoding="utf-8-sig" if bom else "utf-8") as f:
        w = csv.writer(f)
        w.writerow(HEADER + (R_HEADER if R is not None else []))
        for i in range(len(q_deg)):
            row = [*q_deg[i], *p[i]] + (list(R[i].ravel()) if R is not None else [])
            w.writerow([fmt(float(v)) for v in row])
    return path


def measure(reference, q_deg, frame=False, reflector=False, noise=NOISE, seed=0):
    """Positions (and rotations) of the robot with the hidden errors, as the tracker sees them."""
    rng = np.random.default_rng(seed)
    p, R = [], []
    for q in q_deg:
        T = reference(np.deg2rad(q), NOMINAL, np.deg2rad(TRUE_DQ_DEG), TRUE_DL_MM)[-1]
        point = T[:3, 3] + (T[:3, :3] @ REFLECTOR if reflector else 0.0)
        rot = T[:3, :3]
        if frame:
            point, rot = TRACKER_R @ point + TRACKER_T, TRACKER_R @ rot
        p.append(point + rng.normal(0, noise, 3))
        R.append(rot)
    return np.array(p), np.array(R)


def poses(n, seed):
    return np.random.default_rng(seed).uniform(-170, 170, (n, 5))


@pytest.fixture
def tracker_files(fanuc_reference, tmp_path):
    q = poses(40, 1)
    p, _ = measure(fanuc_reference, q, frame=True, reflector=True, seed=2)
    outliers = [6, 29]
    p[6] += [2.5, -1.0, 3.0]       # the reflector lost its line of sight: gross errors
    p[29] += [-4.0, 0.5, 1.5]
    fresh_q = poses(200, 3)
    fresh_p, _ = measure(fanuc_reference, fresh_q, frame=True, reflector=True, seed=4)
    return (write(tmp_path / "tracker.csv", q, p), write(tmp_path / "fresh.csv", fresh_q, fresh_p),
            outliers)


def test_a_tracker_campaign_end_to_end(tracker_files, capsys):
    campaign, fresh, outliers = tracker_files
    code, out, err = run_main(capsys, "calibrate", str(campaign), "--base", "--tool", "--robust",
                              "--validate", str(fresh), "--json")
    assert code == 0, err
    record = json.loads(out)
    assert record["outliers"] == outliers
    assert len(record["residuals_mm"]) == 40
    assert min(record["residuals_mm"][i] for i in outliers) > 1.0
    noise_rms = NOISE * np.sqrt(3)              # the RMS distance of 3 coordinates of noise
    v = record["validation"]
    assert v["poses"] == 200 and v["rms_mm"] < 3 * noise_rms, v
    np.testing.assert_allclose(record["base"]["translation_mm"], TRACKER_T, atol=1.5)
    turn = Rotation.from_rotvec(np.deg2rad(record["base"]["rotation_vector_deg"])).as_matrix()
    assert np.degrees(np.arccos((np.trace(turn.T @ TRACKER_R) - 1) / 2)) < 0.5
    # the combinations this robot cannot separate are named, never given values
    names = record["parameters"]
    for held in ("dq1", "dq5", "dl0", "dl4"):
        assert record["estimate"][names.index(held)] is None
    text = " ".join(record["null_space"])
    assert "dq1" in text and "base_rz" in text and "dl0" in text and "base_z" in text
    assert "dl4" in text and "tool_y" in text and "dq5" in text
    for name in ("dq2", "dq3", "dq4", "dl1", "dl2", "dl3"):
        i = names.index(name)
        assert abs(record["estimate"][i] - (TRUE_DQ_DEG + TRUE_DL_MM)[i]) < 0.02, name
    # the reflector's x and z are its own; its y carries dl4 (the named combination)
    x, y, z = record["tool"]["offset_mm"]
    assert abs(x - REFLECTOR[0]) < 1 and abs(z - REFLECTOR[2]) < 1
    assert abs(y - (REFLECTOR[1] + TRUE_DL_MM[4])) < 1e-6 + 0.05


def test_plain_calibrate_on_a_tracker_campaign_warns(tracker_files, capsys):
    campaign, _, _ = tracker_files
    code, out, err = run_main(capsys, "calibrate", str(campaign), "--json")
    assert code == 0
    warnings = json.loads(out)["warnings"]
    assert warnings and all(f"warning: {w}" in err for w in warnings)
    assert "--base" in err


@pytest.mark.parametrize("what", ["bom", "5 decimals", "6 decimals"])
def test_real_exports_are_read_and_fitted(fanuc_reference, tmp_path, capsys, what):
    q = poses(30, 5)
    p, R = measure(fanuc_reference, q, noise=0.0)
    digits = {"bom": 17, "5 decimals": 5, "6 decimals": 6}[what]
    path = write(tmp_path / "c.csv", q, p, R, fmt=lambda v: f"{v:.{digits}f}", bom=what == "bom")
    code, out, err = run_main(capsys, "calibrate", str(path), "--json")
    assert code == 0, err
    record = json.loads(out)
    assert np.max(np.abs(np.array(record["estimate"]) - (TRUE_DQ_DEG + TRUE_DL_MM))) < 0.01
    if what != "bom":
        assert 1e-8 < record["rotation_deviation"] < 10.0 ** -(digits - 1)


def _answer(capsys, path, *extra):
    code, out, err = run_main(capsys, "calibrate", str(path), "--json", *extra)
    if code == 2:
        assert out == "" and err.count("\n") == 1 and err.startswith("course-kin: error: ")
        return "error", err
    assert code == 0, err
    record = json.loads(out)
    assert record["warnings"], record
    assert all(f"warning: {w}" in err for w in record["warnings"])
    return "warning", err


def test_identical_poses_are_refused(fanuc_reference, tmp_path, capsys):
    q = np.tile([10.0, 20.0, 30.0, 40.0, 50.0], (20, 1))
    p, _ = measure(fanuc_reference, q, seed=1)
    kind, err = _answer(capsys, write(tmp_path / "c.csv", q, p))
    assert kind == "error" and "same joint values" in err


def test_one_moving_joint_warns_and_gives_no_made_up_values(fanuc_reference, tmp_path, capsys):
    q = np.tile([0.0, 20.0, 30.0, 40.0, 50.0], (30, 1))
    q[:, 0] = np.linspace(-150, 150, 30)
    p, R = measure(fanuc_reference, q, seed=1)
    path = write(tmp_path / "c.csv", q, p, R)
    kind, err = _answer(capsys, path)
    assert kind == "warning" and "rank" in err
    record = json.loads(run_main(capsys, "calibrate", str(path), "--json")[1])
    # every value given is identified honestly, or fitted within a combination and marked so
    # (the model uses it), or null (held at 0): as many fitted as the rank
    assert record["rank"] < 10 and record["estimate"].count(None) == 10 - record["rank"]
    for est, se, true, ok, fitted in zip(record["estimate"], record["std_error"],
                                         TRUE_DQ_DEG + TRUE_DL_MM, record["identifiable"],
                                         record["fitted"], strict=True):
        assert (est is not None) == fitted and (se is not None) == ok
        if ok:
            assert abs(est - true) < 5 * se + 1e-6


def test_two_full_poses_warn(fanuc_reference, tmp_path, capsys):
    q = poses(2, 7)
    p, R = measure(fanuc_reference, q, seed=1)
    kind, err = _answer(capsys, write(tmp_path / "c.csv", q, p, R))
    assert kind == "error" or "residuals beyond" in err or "rank" in err


def test_transposed_rotations_warn(fanuc_reference, tmp_path, capsys):
    q = poses(30, 8)
    p, R = measure(fanuc_reference, q, seed=1)
    kind, err = _answer(capsys, write(tmp_path / "c.csv", q, p, np.swapaxes(R, 1, 2)))
    assert kind == "warning" and "transposed" in err


def test_joints_in_radians_warn(fanuc_reference, tmp_path, capsys):
    q = poses(30, 9)
    p, _ = measure(fanuc_reference, q, seed=1)
    kind, err = _answer(capsys, write(tmp_path / "c.csv", np.deg2rad(q), p))
    assert kind == "warning" and "radians" in err


def test_positions_in_metres_warn(fanuc_reference, tmp_path, capsys):
    q = poses(30, 10)
    p, _ = measure(fanuc_reference, q, seed=1)
    kind, err = _answer(capsys, write(tmp_path / "c.csv", q, p / 1000.0))
    assert kind == "warning" and "metres" in err


def test_noise_options_weight_and_scale(fanuc_reference, tmp_path, capsys):
    """Given noises fix the standard errors: ten times the noise, ten times the errors."""
    q = poses(30, 11)
    p, R = measure(fanuc_reference, q, seed=1)
    path = write(tmp_path / "c.csv", q, p, R)
    a = json.loads(run_main(capsys, "calibrate", str(path), "--json", "--noise-mm", "0.01",
                            "--noise-deg", "0.01")[1])
    b = json.loads(run_main(capsys, "calibrate", str(path), "--json", "--noise-mm", "0.1",
                            "--noise-deg", "0.1")[1])
    np.testing.assert_allclose(np.array(b["std_error"]) / np.array(a["std_error"]), 10, rtol=1e-6)
    assert a["noise"] == {"mm": 0.01, "deg": 0.01, "given": True}
    code, _, err = run_main(capsys, "calibrate", str(path), "--noise-mm", "0")
    assert code == 2 and "--noise-mm: expected a number > 0" in err
