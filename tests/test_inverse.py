"""The inverse geometric model: the FANUC's closed form and the numerical inverse for any robot.

Expected values come from the direct model (``pose_function``: the inverse's solutions must
reproduce the target), from pinocchio on a URDF nobody here wrote, and from geometric facts of
the scheme (the arm's reach l2 +- l3, the plane of the arm)."""

from pathlib import Path

import numpy as np
import pytest

from course_kin.analysis.inverse_closed import arm_lengths, closed_form_inverse
from course_kin.analysis.inverse_numeric import all_inverses, solve_inverse
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.model.rotations import rotx, rotz
from course_kin.numeric.pose import pose_function
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_POSE_DEG, SCHEME

FK = pose_function(SCHEME)


def _angle_gap(a, b):
    return np.abs((np.asarray(a) - b + np.pi) % (2 * np.pi) - np.pi)


def test_closed_form_recovers_random_poses_and_every_solution_reaches_the_target():
    rng = np.random.default_rng(25)
    counts = set()
    for q in rng.uniform(-np.pi, np.pi, (300, 5)):
        T = FK(q)
        r = closed_form_inverse(SCHEME, T)
        assert r.success and r.status == 0
        assert _angle_gap(r.solutions, q).max(axis=1).min() < 1e-8     # q itself is among them
        back = FK(r.solutions)                                          # each one: the target
        assert np.abs(back - T).max() < 1e-9
        assert r.residual_mm.max() < 1e-9 and r.residual_deg.max() < 1e-9
        counts.add(len(r.solutions))
    assert counts <= {2, 4} and 4 in counts


def test_the_two_elbows_share_the_wrist_and_the_law_of_cosines():
    T = FK(np.deg2rad(PAPER_POSE_DEG))
    r = closed_form_inverse(SCHEME, T)
    assert sorted(r.elbow) == ["down", "up"]
    q3 = r.solutions[:, 2]
    assert abs(np.sin(q3[0]) - np.sin(q3[1])) < 1e-12            # q3 and pi - q3
    wrist = pose_function(SCHEME, 4)(r.solutions)[:, :3, 3]
    assert np.abs(wrist[0] - wrist[1]).max() < 1e-9
    # the distance shoulder-wrist from the direct model, against the law of cosines
    shoulder = pose_function(SCHEME, 2)(r.solutions[0])[:3, 3]
    d2 = np.sum((wrist[0] - shoulder) ** 2)
    assert abs(d2 - (250**2 + 220**2 + 2 * 250 * 220 * np.sin(q3[0]))) < 1e-6


def test_real_lengths_are_used():
    lengths = np.array(SCHEME.nominal_lengths) + PAPER_DL_MM
    q = np.deg2rad([10, 20, 30, -40, 50])
    T = pose_function(SCHEME)(q, lengths)
    r = closed_form_inverse(SCHEME, T, lengths)
    assert _angle_gap(r.solutions, q).max(axis=1).min() < 1e-8
    assert arm_lengths(SCHEME, lengths) == tuple(float(v) for v in lengths)


def test_a_pose_outside_the_five_dimensional_set_has_no_solution():
    T = FK(np.deg2rad(PAPER_POSE_DEG)).copy()
    T[:3, :3] = rotz(np.deg2rad(5.0)) @ T[:3, :3]          # the tool turned about the vertical
    r = closed_form_inverse(SCHEME, T)
    assert not r.success and r.status == 1 and len(r.solutions) == 0
    assert r.plane_mm > 1.0 and "5-dimensional" in r.message
    # a 6-axis arm would take it; the 5-axis one, numerically, stalls with a residual left
    n = solve_inverse(SCHEME, T, np.deg2rad(PAPER_POSE_DEG))
    assert not n.success and n.status == 1 and n.residual_mm > 1e-3


def test_out_of_reach_and_the_folded_elbow():
    T = FK(np.deg2rad(PAPER_POSE_DEG)).copy()
    T[:3, 3] *= 3.0
    r = closed_form_inverse(SCHEME, T)
    assert not r.success and r.status == 2 and "470" in r.message
    n = solve_inverse(SCHEME, T, np.zeros(5))
    assert not n.success and n.status == 1
    folded = closed_form_inverse(SCHEME, FK(np.deg2rad([20, 30, -90, 10, 40])))
    front = np.abs(_angle_gap(folded.solutions[:, 0], np.deg2rad(20))) < 1e-9
    assert front.sum() == 1 and folded.residual_mm.max() < 1e-9  # the double root, q3 = -90


def test_vertical_tool_axis_takes_q1_from_the_wrist():
    q = np.deg2rad([30, 20, 40, 30, 25])                  # q2 + q3 + q4 = 90: y axis vertical
    T = FK(q)
    r = closed_form_inverse(SCHEME, T)
    assert r.success and r.residual_mm.max() < 1e-9 and r.residual_deg.max() < 1e-7
    assert _angle_gap(r.solutions, q).max(axis=1).min() < 1e-7


def test_other_shapes_are_refused_by_the_closed_form_not_by_the_numeric():
    puma = load_robot(robot_file("puma560"))
    with pytest.raises(ValueError, match="numerical inverse"):
        closed_form_inverse(puma, np.eye(4))
    q = np.deg2rad([10, -30, 40, 20, 30, -15])
    T = pose_function(puma)(q)
    r = solve_inverse(puma, T, q + 0.2)
    assert r.success and r.residual_mm < 1e-9
    assert np.abs(pose_function(puma)(r.x) - T).max() < 1e-9


def test_numeric_agrees_with_the_closed_form_and_finds_both_elbows():
    T = FK(np.deg2rad(PAPER_POSE_DEG))
    closed = closed_form_inverse(SCHEME, T).solutions
    found = all_inverses(SCHEME, T, starts=16)
    assert len(found) == len(closed)
    for f in found:
        assert _angle_gap(closed, f.x).max(axis=1).min() < 1e-7
        assert f.iterations > 0


def test_singular_stretched_arm_is_reported_by_its_singular_value():
    T = FK(np.deg2rad([0, 0, 90, 0, 0]))               # elbow stretched: l2 + l3 from the shoulder
    r = solve_inverse(SCHEME, T, np.deg2rad([10, 10, 60, 10, 10]))
    assert r.success and r.singular_value < 1e-2
    assert np.abs(FK(r.x) - T).max() < 1e-6


def test_joint_limits_are_reported():
    import dataclasses

    limited = dataclasses.replace(SCHEME, joint_limits=tuple((-1.0, 1.0) for _ in range(5)))
    T = FK(np.deg2rad(PAPER_POSE_DEG))                # q5 = 90 deg > 1 rad
    r = solve_inverse(limited, T, np.deg2rad([40, 10, 20, -10, 80]))
    assert not r.success and r.status == 3 and r.residual_mm < 1e-9
    assert not closed_form_inverse(limited, T).within_limits.any()


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="T"):
        closed_form_inverse(SCHEME, np.eye(3))
    bad = np.eye(4)
    bad[:3, :3] = 2 * np.eye(3)
    with pytest.raises(ValueError):
        closed_form_inverse(SCHEME, bad)
    with pytest.raises(ValueError):
        solve_inverse(SCHEME, np.full((4, 4), np.nan))


def _example_robot_data():
    import sysconfig

    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    return root / "robots/xarm_description/urdf/xarm7.urdf"


def test_numeric_inverse_of_a_urdf_nobody_here_wrote_checked_by_pinocchio():
    """example-robot-data's xArm7 (seven joints: redundant, with joint limits)."""
    pin = pytest.importorskip("pinocchio")
    path = _example_robot_data()
    if not path.is_file():
        pytest.skip("example-robot-data not installed")
    arm = load_robot(path, tip="link_eef")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    tool = model.getFrameId("link_eef")
    low, high = np.array(arm.joint_limits).T
    rng = np.random.default_rng(5)
    for q in rng.uniform(low / 2, high / 2, (5, 7)):
        T = pose_function(arm)(q)
        r = solve_inverse(arm, T, q + rng.uniform(-0.2, 0.2, 7))
        assert r.success, r.message
        pin.framesForwardKinematics(model, data, r.x)
        reached = data.oMf[tool]
        pin.framesForwardKinematics(model, data, q)
        target = data.oMf[tool]
        assert np.abs(reached.translation - target.translation).max() * 1000 < 1e-6   # m -> mm
        assert np.abs(reached.rotation - target.rotation).max() < 1e-9


def test_rotx_of_a_reachable_orientation_is_in_the_set():
    # R = Rz(q1) Rx(s) Ry(q5) for any q5: turning the tool about its own axis stays reachable
    T = FK(np.deg2rad(PAPER_POSE_DEG))
    s = np.deg2rad(12 + 22.5 - 15)
    assert np.abs(T[:3, :3] @ np.array([0, 1, 0])
                  - rotz(np.pi / 4) @ rotx(s) @ np.array([0, 1, 0])).max() < 1e-12
