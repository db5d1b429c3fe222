"""URDF robots through ``course-kin pose --robot FILE.urdf --tip LINK --json``, checked against
an independent forward kinematics written here: the standard library's XML parser, and its own
rotations (roll-pitch-yaw from the elementary matrices written out, a joint's turn from a unit
quaternion), none of the package's code. The six URDFs of ``tests/data`` were written for these
tests (industrial six-axis arms, one on a track, a seven-axis arm, an arm with a hand on a tree
with a mimic joint off the chain, a UR5-like arm from its published numbers).

No usable URDF library is pinned by the course (the ones on PyPI bring meshes, trimesh and lxml
along), so the oracle is this plain numpy one.
"""

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from course_kin.cli.main import main

DATA = Path(__file__).parent / "data"

#: (file, tip) of the robots checked, and the number of joints of each chain.
ROBOTS = [
    ("industrial_6axis_a.urdf", "tool0", 6),
    ("industrial_6axis_b.urdf", "tool0", 6),
    ("industrial_on_track.urdf", "spray_tcp", 7),
    ("seven_axis.urdf", "tcp", 7),
    ("arm_with_hand.urdf", "hand_tcp", 7),
    ("arm_with_hand.urdf", "leftfinger", 8),
    ("ur5_like.urdf", "tool0", 6),
]


# --- the oracle: a URDF's forward kinematics, written independently -----------------------------

def _floats(text, default):
    return [float(v) for v in text.split()] if text else default


def _rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), every entry written out (the URDF's fixed-axis rule)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _quaternion_turn(axis, angle):
    """The rotation by ``angle`` about the unit ``axis``, from the unit quaternion."""
    x, y, z = np.asarray(axis, float) / np.linalg.norm(axis) * math.sin(angle / 2)
    w = math.cos(angle / 2)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def oracle_chain(path, tip):
    """The joints (type, xyz in m, rpy, axis, (lower, upper) or None) from the top to ``tip``."""
    root = ET.parse(path).getroot()
    by_child = {j.find("child").get("link"): j for j in root.iter("joint")}
    out, link = [], tip
    while link in by_child:
        j = by_child[link]
        origin = j.find("origin")
        axis = j.find("axis")
        limit = j.find("limit")
        bounds = None
        if limit is not None and j.get("type") != "continuous":
            bounds = (float(limit.get("lower", 0)), float(limit.get("upper", 0)))
        out.append((j.get("type"),
                    _floats(origin.get("xyz") if origin is not None else None, [0, 0, 0]),
                    _floats(origin.get("rpy") if origin is not None else None, [0, 0, 0]),
                    _floats(axis.get("xyz") if axis is not None else None, [1, 0, 0]),
                    bounds))
        link = j.find("parent").get("link")
    return out[::-1]


def oracle_pose(chain, q):
    """T (mm) of the tip for joint values ``q`` (rad, or m for a prismatic joint)."""
    T = np.eye(4)
    values = iter(q)
    for kind, xyz, rpy, axis, _ in chain:
        step = np.eye(4)
        step[:3, :3] = _rpy_matrix(*rpy)
        step[:3, 3] = xyz
        motion = np.eye(4)
        if kind in ("revolute", "continuous"):
            motion[:3, :3] = _quaternion_turn(axis, next(values))
        elif kind == "prismatic":
            motion[:3, 3] = np.asarray(axis, float) / np.linalg.norm(axis) * next(values)
        T = T @ step @ motion
    T[:3, 3] *= 1000.0
    return T


def random_inside(chain, rng):
    """Joint values inside the file's limits: (values for the oracle, values for --q)."""
    oracle, edge = [], []
    for kind, _, _, _, bounds in chain:
        if kind == "fixed":
            continue
        low, high = bounds if bounds else (-math.pi, math.pi)
        v = rng.uniform(low, high)
        oracle.append(v)
        edge.append(v * 1000.0 if kind == "prismatic" else math.degrees(v))
    return oracle, edge


def rotation_angle_deg(A, B):
    c = (np.trace(A.T @ B) - 1) / 2
    s = np.linalg.norm([(A.T @ B)[2, 1] - (A.T @ B)[1, 2], (A.T @ B)[0, 2] - (A.T @ B)[2, 0],
                        (A.T @ B)[1, 0] - (A.T @ B)[0, 1]]) / 2
    return math.degrees(math.atan2(s, c))


def run_main(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --- the must-hold: pose equals the oracle inside the limits ------------------------------------

def test_the_oracle_is_right_on_a_hand_checked_case():
    """One joint at a quarter turn about z after a 1 m rise: the tip 0.5 m along y."""
    chain = [("revolute", [0, 0, 1.0], [0, 0, 0], [0, 0, 1], None),
             ("fixed", [0.5, 0, 0], [0, 0, 0], [1, 0, 0], None)]
    T = oracle_pose(chain, [math.pi / 2])
    np.testing.assert_allclose(T[:3, 3], [0, 500, 1000], atol=1e-9)
    np.testing.assert_allclose(_rpy_matrix(0.3, 0, 0), _quaternion_turn([1, 0, 0], 0.3),
                               atol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "tip", "joints"), ROBOTS, ids=[f"{n}:{t}" for n, t, _ in ROBOTS])
def test_pose_of_a_urdf_equals_the_independent_fk(capsys, name, tip, joints):
    path = DATA / name
    chain = oracle_chain(path, tip)
    assert sum(kind != "fixed" for kind, *_ in chain) == joints
    rng = np.random.default_rng(sum(map(ord, name + tip)))
    for _ in range(3):
        q, edge = random_inside(chain, rng)
        code, out, err = run_main(capsys, "pose", "--robot", path, "--tip", tip, "--json",
                                  "--q", *(repr(v) for v in edge))
        assert code == 0, err
        assert err == ""            # inside the limits: no warning
        ours = np.array(json.loads(out)["nominal"])
        ref = oracle_pose(chain, q)
        assert np.abs(ours[:3, 3] - ref[:3, 3]).max() <= 1e-6
        assert rotation_angle_deg(ours[:3, :3], ref[:3, :3]) <= 1e-6


def test_joint_limits_are_read_in_internal_units():
    from course_kin.model.robot_files import load_robot

    scheme = load_robot(DATA / "industrial_on_track.urdf", tip="spray_tcp")
    assert scheme.joint_kinds[0] == "prismatic"
    assert scheme.joint_limits[0] == (0.0, 3500.0)          # metres in the file, mm here
    assert scheme.joint_limits[1] == (-2.618, 2.618)        # radians
    b = load_robot(DATA / "industrial_6axis_b.urdf", tip="tool0")
    assert b.joint_limits[5] == (-math.inf, math.inf)       # a continuous joint
    assert b.frame_names[0] == "base_link" and b.frame_names[-1] == "tool0"


def test_a_value_outside_the_limits_is_flagged_in_one_warning_line(capsys):
    code, out, err = run_main(capsys, "pose", "--robot", DATA / "arm_with_hand.urdf", "--tip",
                              "hand_tcp", "--q", 0, 0, 0, 0, 0, 90, 0, "--json")
    assert code == 0 and json.loads(out)["nominal"]
    lines = err.strip().splitlines()
    assert len(lines) == 1, err           # q4 = 0 is outside [-176, -4] deg; the rest inside
    assert lines[0].startswith("course-kin: warning: --q: q4 = 0 deg is outside")


def test_a_tree_needs_a_tip_and_a_single_leaf_does_not(capsys):
    code, _, err = run_main(capsys, "pose", "--robot", DATA / "ur5_like.urdf",
                            "--q", 0, 0, 0, 0, 0, 0)
    assert code == 2 and "tip" in err and "ee_link" in err and "tool0" in err
    from course_kin.model.robot_files import load_robot

    one_leaf = load_robot(DATA / "industrial_on_track.urdf")
    assert one_leaf.frame_names[-1] == "spray_tcp"


def test_root_gives_a_sub_chain():
    from course_kin.model.robot_files import load_robot

    whole = load_robot(DATA / "industrial_6axis_b.urdf", tip="tool0")
    below = load_robot(DATA / "industrial_6axis_b.urdf", tip="tool0", root="base_link")
    assert whole.n_frames == below.n_frames + 1 and whole.n_joints == below.n_joints


def test_each_nonzero_origin_component_is_a_length_with_an_error():
    from course_kin.model.robot_files import load_robot

    ur5 = load_robot(DATA / "ur5_like.urdf", tip="tool0")
    named = dict(zip(ur5.lengths, ur5.nominal_lengths, strict=True))
    assert named == {"l1z": 89.159, "l2y": 135.85, "l3y": -119.7, "l3z": 425.0,
                     "l4z": 392.25, "l5y": 93.0, "l6z": 94.65, "l7y": 82.3}
    assert ur5.n_errors == 6 + 8


# --- the error model does not follow rounding noise ---------------------------------------------

def _with_noise(text: str) -> str:
    """ur5_like with rounding residues written into two origins (as CAD exports leave them)."""
    return (text.replace('xyz="0.0 0.0 0.089159"', 'xyz="-1.9e-11 5.55112e-17 0.089159"', 1)
            .replace('xyz="0.0 0.13585 0.0"', 'xyz="4.2e-10 0.13585 0"', 1))


def test_an_origin_component_below_a_micrometre_carries_no_error(tmp_path, capsys):
    from course_kin.model.robot_files import load_robot
    from course_kin.model.urdf_scheme import NOISE_MM

    text = (DATA / "ur5_like.urdf").read_text(encoding="utf-8")
    assert 'xyz="0.0 0.0 0.089159"' in text and 'xyz="0.0 0.13585 0.0"' in text
    noisy_file = tmp_path / "noisy.urdf"
    noisy_file.write_text(_with_noise(text), encoding="utf-8")
    clean = load_robot(DATA / "ur5_like.urdf", tip="tool0")
    noisy = load_robot(noisy_file, tip="tool0")
    assert NOISE_MM == 1e-3 and noisy.lengths == clean.lengths     # the same error model
    # ... and the noise is still in the pose, as the file gives it (the oracle reads it)
    q = [10, -40, 60, 15, 70, -20]
    for path in (noisy_file,):
        assert main(["pose", "--robot", str(path), "--tip", "tool0", "--q", *map(str, q),
                     "--json"]) == 0
        got = np.array(json.loads(capsys.readouterr().out)["nominal"])
        expected = oracle_pose(oracle_chain(path, "tool0"), np.radians(q))
        assert np.abs(got - expected).max() < 1e-9
    # the tolerance of the two files is the same Monte Carlo, sample for sample
    records = []
    for path in (DATA / "ur5_like.urdf", noisy_file):
        assert main(["tolerance", "--robot", str(path), "--tip", "tool0", "--q", *map(str, q),
                     "--tol-dq", "0.01", "--tol-dl", "0.05", "--samples", "2000", "--json"]) == 0
        records.append(json.loads(capsys.readouterr().out)["position_error_mm"])
    assert records[0]["p95"] == pytest.approx(records[1]["p95"], rel=1e-9)


# --- joint names -------------------------------------------------------------------------------

def test_pose_json_and_tables_name_each_joint(capsys):
    root = ET.parse(DATA / "ur5_like.urdf").getroot()
    moving = [j.get("name") for j in root.findall("joint") if j.get("type") != "fixed"]
    robot = ["--robot", str(DATA / "ur5_like.urdf"), "--tip", "tool0"]
    q = ["0"] * 6
    assert main(["pose", *robot, "--q", *q, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["input"]["joints"] == moving
    assert main(["pose", *robot, "--q", *q]) == 0
    assert f"joints = {moving!r}" in capsys.readouterr().out
    legend = "joints: " + ", ".join(f"q{i} = {n}" for i, n in enumerate(moving, start=1))
    assert main(["sensitivity", *robot, "--q", *q]) == 0
    assert capsys.readouterr().out.rstrip().endswith(legend)
    assert main(["tolerance", *robot, "--q", *q, "--tol-dq", "0.01", "--tol-dl", "0",
                 "--samples", "10"]) == 0
    assert capsys.readouterr().out.rstrip().endswith(legend)


def test_robot_show_lists_the_chain_as_the_file_gives_it(capsys):
    path = DATA / "arm_with_hand.urdf"
    assert main(["robot", "show", str(path), "--tip", "hand_tcp"]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in out[2:] if line.split()[0].isdigit()]
    # the chain from the file by hand: walk up from the tip
    joints = {j.find("child").get("link"): j for j in ET.parse(path).getroot().findall("joint")}
    chain, link = [], "hand_tcp"
    while link in joints:
        chain.append(joints[link])
        link = joints[link].find("parent").get("link")
    chain.reverse()
    assert len(rows) == len(chain)
    for row, joint in zip(rows, chain, strict=True):
        assert row[2] == joint.get("name") and row[3] == joint.get("type")
        assert joint.find("child").get("link") in row
        limit = joint.find("limit")
        if joint.get("type") == "revolute" and limit is not None:
            low = math.degrees(float(limit.get("lower")))
            assert f"[{low:.6g}," in row
    assert main(["robot", "show", str(path)]) == 0          # a tree: its leaves to choose from
    listing = capsys.readouterr().out
    assert "--tip hand_tcp" in listing and "--tip leftfinger" in listing
