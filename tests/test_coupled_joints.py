"""Coupled joints in robot files: the controller's readings J are not the model's joints q.

A FANUC reads J3 relative to J2: the model's q3 = J2 + J3. Here a copy of the paper's FANUC
declares that coupling, and every conversion is done by hand in the test (q3 = J2 + J3 in,
J3 = q3 - q2 out), against the uncoupled robot: the same pose for the same arm, a calibration
from a campaign written in readings that recovers the planted errors, commands given back in
readings.
"""

import csv
import json

import numpy as np
import pytest

from course_kin.cli.main import main
from course_kin.model.chain import chain_numeric
from course_kin.model.robot_files import RobotFileError, load_robot, read_robot, robot_file

FANUC = robot_file("fanuc_lr_mate_100ib")
COUPLING = "coupling = { q3 = { J2 = 1, J3 = 1 } }\n"


def _coupled(tmp_path, coupling=COUPLING):
    text = FANUC.read_text().replace("lengths = {", coupling + "lengths = {", 1)
    path = tmp_path / "coupled.toml"
    path.write_text(text)
    return path


def _to_model(J):            # by hand: q3 = J2 + J3
    q = np.array(J, dtype=float)
    q[..., 2] = q[..., 1] + q[..., 2]
    return q


def _to_readings(q):         # by hand: J3 = q3 - q2
    J = np.array(q, dtype=float)
    J[..., 2] = J[..., 2] - J[..., 1]
    return J


def _json(capsys, *argv):
    assert main(list(argv)) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def test_the_papers_fanuc_declares_no_coupling():
    assert load_robot(FANUC).coupling is None


def test_the_coupled_copy_gives_the_pose_of_the_hand_converted_readings(tmp_path, capsys):
    path = _coupled(tmp_path)
    J = [45.0, 12.0, 22.5, -15.0, 90.0]
    mine = _json(capsys, "pose", "--robot", str(path), "--q", *map(str, J), "--json")
    hand = _json(capsys, "pose", "--q", *map(str, _to_model(J)), "--json")
    assert np.abs(np.array(mine["real"]) - np.array(hand["real"])).max() < 1e-9
    plain = _json(capsys, "pose", "--q", *map(str, J), "--json")   # not the same arm pose
    assert np.abs(np.array(mine["real"]) - np.array(plain["real"]))[:3, 3].max() > 10


def test_calibrate_on_readings_recovers_the_planted_errors(tmp_path, capsys):
    path = _coupled(tmp_path)
    scheme = load_robot(FANUC)
    rng = np.random.default_rng(27)
    dq_deg = np.array([0.3, -0.2, 0.25, 0.1, -0.3])
    dl = np.array([0.4, -0.3, 0.5, -0.2, 0.35])
    q_deg = rng.uniform(-150, 150, (40, 5))
    with open(tmp_path / "c.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["q1", "q2", "q3", "q4", "q5", "x", "y", "z"])
        for qi in q_deg:
            T = chain_numeric(scheme, np.radians(qi), dq=np.radians(dq_deg), dl=dl)[-1]
            w.writerow([repr(float(v)) for v in [*_to_readings(qi), *T[:3, 3]]])
    out = _json(capsys, "calibrate", str(tmp_path / "c.csv"), "--robot", str(path), "--json")
    estimate = np.array([np.nan if v is None else v for v in out["estimate"]])
    truth = np.concatenate([dq_deg, dl])
    ok = np.isfinite(estimate)
    assert ok.sum() >= 9 and np.abs(estimate[ok] - truth[ok]).max() < 1e-6
    # the uncoupled robot, given the same readings, cannot fit them
    wrong = _json(capsys, "calibrate", str(tmp_path / "c.csv"), "--json")
    assert wrong["rms_residual_mm"]["after"] > 1.0


def test_simulate_writes_readings(tmp_path, capsys):
    path = _coupled(tmp_path)
    assert main(["simulate", "--robot", str(path), "--poses", "5", "--dq", "0", "0", "0", "0",
                 "0", "--dl", "0", "0", "0", "0", "0", "-o", str(tmp_path / "s.csv")]) == 0
    capsys.readouterr()
    rows = np.loadtxt(tmp_path / "s.csv", delimiter=",", skiprows=1)
    scheme = load_robot(FANUC)
    for row in rows:
        T = chain_numeric(scheme, np.radians(_to_model(row[:5])))[-1]
        assert np.abs(T[:3, 3] - row[5:8]).max() < 1e-9


def test_compensate_and_ik_answer_in_readings(tmp_path, capsys):
    path = _coupled(tmp_path)
    J = [30.0, 20.0, -35.0, 10.0, 60.0]
    errors = ["--dq", "0.2", "-0.1", "0.15", "0.05", "-0.2", "--dl", "0.3", "-0.2", "0.1",
              "0.2", "-0.1"]
    mine = _json(capsys, "compensate", "--robot", str(path), "--q", *map(str, J), *errors,
                 "--json")
    hand = _json(capsys, "compensate", "--q", *map(str, _to_model(J)), *errors, "--json")
    assert np.allclose(mine["q_deg"], J, atol=1e-9)
    assert np.allclose(mine["command_deg"], _to_readings(hand["command_deg"]), atol=1e-9)
    T = np.array(_json(capsys, "pose", "--q", *map(str, _to_model(J)), "--json")["nominal"])
    from scipy.spatial.transform import Rotation

    rz, rx, ry = Rotation.from_matrix(T[:3, :3]).as_euler("ZXY", degrees=True)  # ik's Rz Rx Ry
    pose = ["--x", repr(float(T[0, 3])), "--y", repr(float(T[1, 3])), "--z", repr(float(T[2, 3])),
            "--rz", repr(float(rz)), "--ry", repr(float(ry)), "--rx", repr(float(rx))]
    ik = _json(capsys, "ik", "--robot", str(path), *pose, "--json")
    found = np.array([s["q_deg"] for s in ik["solutions"]])
    assert np.abs(found - np.array(J)).max(axis=1).min() < 1e-6   # the readings come back


@pytest.mark.parametrize("coupling, says", [
    ("coupling = { q9 = { J2 = 1 } }\n", "expected a joint q1..q5"),
    ("coupling = { q3 = { J7 = 1 } }\n", "expected readings J1..J5"),
    ("coupling = { q3 = { J3 = 0 } }\n", "invertible"),
    ('coupling = { q3 = { J2 = "one" } }\n', "expected a number"),
])
def test_a_bad_coupling_is_one_line(tmp_path, capsys, coupling, says):
    path = _coupled(tmp_path, coupling)
    with pytest.raises(RobotFileError, match=says):
        read_robot(path.read_text(), str(path))
    assert main(["pose", "--robot", str(path), "--q", "0", "0", "0", "0", "0"]) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1
