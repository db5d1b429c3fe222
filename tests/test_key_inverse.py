"""Notebook 13's checks: a hand computation from the printed (4-decimal) target is accepted at
the 2 decimals asked; each typical mistake gets the hint that names it. The expected values are
computed here from the formulas of the statement, not taken from the key."""

import numpy as np
import pytest

from course_kin.classroom import key
from course_kin.classroom.key.inverse import exercise_target
from course_kin.model.rotations import rotx, roty, rotz
from course_kin.numeric.pose import pose_function
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, SCHEME

L0, L1, L2, L3, L4 = SCHEME.nominal_lengths


def _verdict(capsys, exercise, answer, seed):
    ok = key.run(exercise, answer, seed=seed)
    return ok, capsys.readouterr().out


def _printed(seed):
    return np.round(exercise_target(key.parameters("13-wrist-point", seed=seed)), 4)


def _elbows_by_hand(T):
    R, p = T[:3, :3], T[:3, 3]
    q1 = np.arctan2(-R[0, 1], R[1, 1])
    w = p - L4 * R[:, 1]
    Y = -np.sin(q1) * w[0] + np.cos(q1) * w[1] - L1
    Z = w[2] - L0
    a = np.degrees(np.arcsin((Y * Y + Z * Z - L2 * L2 - L3 * L3) / (2 * L2 * L3)))
    return [round(a, 2), round(180 - a, 2)]


@pytest.mark.parametrize("seed", [None, *range(0, 200, 9)])
def test_hand_answers_from_the_printed_target_are_correct(capsys, seed):
    T = _printed(seed)
    w = np.round(T[:3, 3] - L4 * T[:3, 1], 2)
    ok, out = _verdict(capsys, "13-wrist-point", w.tolist(), seed)
    assert ok, out
    ok, out = _verdict(capsys, "13-elbows", _elbows_by_hand(T)[::-1], seed)
    assert ok, out


@pytest.mark.parametrize("seed", [None, 3])
def test_wrist_mistakes_get_their_hint(capsys, seed):
    T = exercise_target(key.parameters("13-wrist-point", seed=seed))
    p, R = T[:3, 3], T[:3, :3]
    cases = [(p - L4 * R[1, :], "second row"), (p + L4 * R[:, 1], "the sign"),
             (p - L4 * R[:, 2], "z axis"), (p, "tool point p itself"),
             (p - L4 * R[:, 1] + 0.1, "close: give more digits"),
             (p - L4 * R[:, 1] + 50, "off by")]
    paper = pose_function(SCHEME)(np.deg2rad([45, 12, 22.5, -15, 90]))
    cases.append((paper[:3, 3] - L4 * paper[:3, 1], "lesson's target"))
    if seed is not None:
        nominal = pose_function(SCHEME)(np.deg2rad(key.parameters("13-wrist-point",
                                                                  seed=seed)["q_deg"]))
        cases.append((nominal[:3, 3] - L4 * nominal[:3, 1], "your nominal pose"))
    for answer, words in cases:
        ok, out = _verdict(capsys, "13-wrist-point", np.round(answer, 2).tolist(), seed)
        assert not ok and words in out, (words, out)


@pytest.mark.parametrize("seed", [None, 7])
def test_elbow_mistakes_get_their_hint(capsys, seed):
    right = np.array(_elbows_by_hand(exercise_target(key.parameters("13-elbows", seed=seed))))
    cases = [(np.radians(right).tolist(), "radians"), ([float(right[0])], "one elbow"),
             (float(right[1]), "one elbow"), ((-right).tolist(), "the sign"),
             ([right[0], right[0] + 180], "180 - q3"),
             ((right + 0.1).tolist(), "close: give more digits"), ([10.0, 20.0], "off by"),
             ([22.5, 157.5], "lesson's target"), ("22.5, 157.5", "")]
    for answer, words in cases:
        ok, out = _verdict(capsys, "13-elbows", answer, seed)
        assert not ok and words in out, (answer, out)


def test_closed_compensation_accepts_any_right_command_and_names_the_mistakes(capsys):
    fk = pose_function(SCHEME)
    dq, dl = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
    q = np.deg2rad([20.0, 40.0, 30.0, -50.0, 60.0])
    target = fk(q)
    c = q - dq                           # Newton on the full pose, independent of the key
    for _ in range(30):
        T = fk(c, None, dq, dl)
        dR = T[:3, :3] @ target[:3, :3].T
        r = np.concatenate([T[:3, 3] - target[:3, 3],
                            500 * 0.5 * np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0],
                                                  dR[1, 0] - dR[0, 1]])])
        h = 1e-7
        J = np.column_stack([(np.concatenate([fk(c + h * e, None, dq, dl)[:3, 3], np.zeros(3)])
                              - np.concatenate([T[:3, 3], np.zeros(3)])) / h for e in np.eye(5)])
        Jr = []
        for e in np.eye(5):
            Th = fk(c + h * e, None, dq, dl)
            d = Th[:3, :3] @ target[:3, :3].T
            Jr.append(500 * 0.5 * np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0],
                                            d[1, 0] - d[0, 1]]))
        J[3:] = (np.array(Jr).T - r[3:, None]) / h
        c = c - np.linalg.lstsq(J, r, rcond=None)[0]
    ok, out = _verdict(capsys, "13-closed-compensation", np.degrees(c).tolist(), None)
    assert ok, out
    for answer, words in [(c, "radians"), (np.degrees(q - dq), "q - dq only"),
                          (np.degrees(c + 2 * dq), "subtract dq"),
                          (np.degrees(c) + 5, "degrees from the program")]:
        ok, out = _verdict(capsys, "13-closed-compensation", list(answer), None)
        assert not ok and words in out, (words, out)


@pytest.mark.parametrize("seed", [None, 5, 17])
def test_the_target_is_a_pose_of_the_nominal_arm(seed):
    T = exercise_target(key.parameters("13-wrist-point", seed=seed))
    R = T[:3, :3]
    q1, s, q5 = (np.arctan2(-R[0, 1], R[1, 1]), np.arcsin(R[2, 1]),
                 np.arctan2(-R[2, 0], R[2, 2]))
    assert np.abs(rotz(q1) @ rotx(s) @ roty(q5) - R).max() < 1e-12
    w = T[:3, 3] - L4 * R[:, 1]                      # the wrist lies in the arm's plane
    assert abs(np.cos(q1) * w[0] + np.sin(q1) * w[1]) < 1e-9
