"""``course-kin ik``: every solution for a pose, or for a CSV file of poses; bad input is one line
and exit status 2. The expected joints come from the direct model (``pose`` of the same tool)."""

import json

import numpy as np
import pytest

from course_kin.cli.main import main
from course_kin.numeric.pose import pose_function
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def _pose_args(q_deg):
    T = pose_function(SCHEME)(np.deg2rad(q_deg))
    s = sum(q_deg[1:4])
    x, y, z = (float(v) for v in T[:3, 3])
    return ["--x", repr(x), "--y", repr(y), "--z", repr(z), "--rz", repr(float(q_deg[0])),
            "--rx", repr(float(s)), "--ry", repr(float(q_deg[4]))]


def test_one_pose_gives_every_solution_and_each_reaches_it(capsys):
    q = [30.0, 20.0, -10.0, 15.0, 40.0]
    status, out, err = _run(capsys, "ik", *_pose_args(q), "--json")
    assert status == 0 and err == ""
    record = json.loads(out)
    assert record["method"] == "closed form" and record["success"]
    sols = np.array([s["q_deg"] for s in record["solutions"]])
    assert len(sols) in (2, 4)
    fk = pose_function(SCHEME)
    target = fk(np.deg2rad(q))
    assert np.abs(fk(np.deg2rad(sols)) - target).max() < 1e-8
    assert np.abs(sols - q).max(axis=1).min() < 1e-8


def test_the_text_table_lists_both_elbows(capsys):
    status, out, _ = _run(capsys, "ik", *_pose_args([45.0, 12.0, 22.5, -15.0, 90.0]))
    assert status == 0
    assert "up" in out and "down" in out and "45.0000    12.0000    22.5000" in out


def test_a_program_file(tmp_path, capsys):
    path = tmp_path / "poses.csv"
    a = _pose_args([10.0, 20.0, 30.0, -20.0, 5.0])[1::2]
    path.write_text("x,y,z,rz,rx,ry\n" + ",".join(a) + "\n0,595,600,10,0,0\n")
    status, out, _ = _run(capsys, "ik", "--program", str(path), "--json")
    records = json.loads(out)
    assert status == 0 and len(records) == 2
    assert records[0]["success"] and not records[1]["success"]
    assert records[1]["status"] == 1 and "5-dimensional" in records[1]["message"]


def test_another_robot_goes_numeric(capsys):
    from course_kin.model.robot_files import load_robot, robot_file

    puma = load_robot(robot_file("puma560"))
    T = pose_function(puma)(np.deg2rad([10, -30, 40, 20, 30, -15]))
    # R = Rz(rz) Rx(rx) Ry(ry): recover the angles from T
    R = T[:3, :3]
    rx = np.degrees(np.arcsin(R[2, 1]))
    rz = np.degrees(np.arctan2(-R[0, 1], R[1, 1]))
    ry = np.degrees(np.arctan2(-R[2, 0], R[2, 2]))
    args = [str(float(v)) for v in (T[0, 3], T[1, 3], T[2, 3], rz, rx, ry)]
    names = ("--x", "--y", "--z", "--rz", "--rx", "--ry")
    args = [a for pair in zip(names, args, strict=True) for a in pair]
    status, out, _ = _run(capsys, "ik", "--robot", "puma560", *args, "--json")
    record = json.loads(out)
    assert status == 0 and record["method"].startswith("damped least squares")
    sols = np.deg2rad([s["q_deg"] for s in record["solutions"]])
    assert np.abs(pose_function(puma)(sols) - T).max() < 1e-6


@pytest.mark.parametrize(("argv", "words"), [
    (["--x", "1", "--y", "2", "--z", "3"], "--rz, --rx, --ry: expected the whole pose"),
    (["--x", "1", "--y", "2", "--z", "3", "--rz", "0", "--rx", "0", "--ry", "inf"],
     "--ry: expected a finite number"),
    (["--x", "1", "--x", "2"], "--x"),
    (["--program", "/nonexistent/poses.csv"], "no such file"),
    (["--program", "p.csv", "--x", "1"], "not both"),
    (["--robot", "nope"], "--robot"),
])
def test_bad_input_is_one_line_and_status_2(capsys, argv, words):
    status, out, err = _run(capsys, "ik", *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and words in err


def test_a_program_file_with_a_missing_column(tmp_path, capsys):
    path = tmp_path / "poses.csv"
    path.write_text("x,y,z,rz,rx\n0,595,600,0,0\n")
    status, _, err = _run(capsys, "ik", "--program", str(path))
    assert status == 2 and "missing column 'ry'" in err and len(err.splitlines()) == 1

