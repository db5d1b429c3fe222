"""The generated numeric code of any robot against plain numpy written here: a random six-joint
DH arm with non-round fixed angles, a Panda-like seven-joint arm with its flange (modified DH),
and the shipped robots. Poses to 1e-9 mm, error Jacobians against central differences of the
independent model."""

import numpy as np
import pytest

from course_kin.analysis.sensitivity import error_jacobians
from course_kin.model.dh import dh_scheme
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.numeric.pose import pose_function


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _tr(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def dh_product(rows, lengths, q, convention="standard"):
    """T_0_n of a DH table, typed from the textbook formulas: standard
    Rz(theta + q) Tz(d) Tx(a) Rx(alpha), modified Rx(alpha) Tx(a) Rz(theta + q) Tz(d);
    rows (kind, theta_deg, d, a, alpha_deg), d and a numbers or names (a "-" for minus)."""
    def value(v):
        if isinstance(v, str):
            return -lengths[v[1:]] if v.startswith("-") else lengths[v]
        return float(v)

    T, j = np.eye(4), 0
    for kind, theta, d, a, alpha in rows:
        qj = 0.0
        if kind != "fixed":
            qj, j = q[j], j + 1
        turn = np.radians(theta) + (qj if kind == "revolute" else 0.0)
        slide = value(d) + (qj if kind == "prismatic" else 0.0)
        if convention == "standard":
            T = T @ _rz(turn) @ _tr(0, 0, slide) @ _tr(value(a), 0, 0) @ _rx(np.radians(alpha))
        else:
            T = T @ _rx(np.radians(alpha)) @ _tr(value(a), 0, 0) @ _rz(turn) @ _tr(0, 0, slide)
    return T


def _random_arm(seed):
    rng = np.random.default_rng(seed)
    lengths, rows = {}, []
    for i in range(1, 7):
        lengths[f"d{i}"] = round(float(rng.uniform(50, 400)), 3)
        lengths[f"a{i}"] = round(float(rng.uniform(50, 400)), 3)
        rows.append(("revolute", round(float(rng.uniform(-180, 180)), 3), f"d{i}", f"a{i}",
                     round(float(rng.uniform(-180, 180)), 3)))
    rows[0] = ("revolute", 97.276, "d1", "a1", -108.906)   # the non-round angles
    return lengths, rows


PANDA_LENGTHS = {"d1": 333.0, "d3": 316.0, "a4": 82.5, "d5": 384.0, "a7": 88.0, "df": 107.0}
PANDA_ROWS = [("revolute", 0, "d1", 0, 0), ("revolute", 0, 0, 0, -90),
              ("revolute", 0, "d3", 0, 90), ("revolute", 0, 0, "a4", 90),
              ("revolute", 0, "d5", "-a4", -90), ("revolute", 0, 0, 0, 90),
              ("revolute", 0, 0, "a7", 90), ("fixed", 0, "df", 0, 0)]
PUMA_LENGTHS = {"d1": 671.83, "a2": 431.8, "d3": 150.05, "a3": 20.3, "d4": 431.8}
PUMA_ROWS = [("revolute", 0, "d1", 0, 90), ("revolute", 0, 0, "a2", 0),
             ("revolute", 0, "d3", "a3", -90), ("revolute", 0, "d4", 0, 90),
             ("revolute", 0, 0, 0, -90), ("revolute", 0, 0, 0, 0)]
SLIDER_ROWS = [("revolute", 12.5, "d1", 0, -33.3), ("prismatic", -71.1, 0, "a2", 58.7),
               ("revolute", 0, "d3", "a3", 90)]

ROUND_ROWS = [("revolute", 30, "d1", 0, 45), ("revolute", 120, 0, "a2", 60),   # sqrt(2), sqrt(3)
              ("revolute", -135, "d3", "a3", -30)]

CASES = {
    "round angles": ({"d1": 100.0, "a2": 200.0, "d3": 50.0, "a3": 25.0}, ROUND_ROWS, "standard"),
    "random 1": (*_random_arm(1), "standard"),
    "random 2": (*_random_arm(2), "standard"),
    "panda": (PANDA_LENGTHS, PANDA_ROWS, "modified"),
    "puma": (PUMA_LENGTHS, PUMA_ROWS, "standard"),
    "slider": ({"d1": 120.0, "a2": 45.5, "d3": 80.25, "a3": 10.0}, SLIDER_ROWS, "modified"),
}


def _reference(case, q, dq, dl):
    """T_0_n of ``case`` for rows of q, dq (rad or mm) and dl (mm, one row per pose)."""
    lengths, rows, convention = CASES[case]
    out = []
    for qi, dqi, dli in zip(q, dq, dl, strict=True):
        real = {k: v + e for (k, v), e in zip(lengths.items(), dli, strict=True)}
        out.append(dh_product(rows, real, qi + dqi, convention))
    return np.array(out)


@pytest.mark.parametrize("case", CASES)
def test_pose_equals_an_independent_dh_product(case, rng):
    lengths, rows, convention = CASES[case]
    scheme = dh_scheme(case, lengths, rows, convention)
    n, m = scheme.n_joints, len(lengths)
    q = rng.uniform(-np.pi, np.pi, (20, n))
    dq, dl = rng.normal(0, 0.01, (20, n)), rng.normal(0, 0.5, (20, m))
    fk = pose_function(scheme)
    zeros = np.zeros((20, m))
    np.testing.assert_allclose(fk(q), _reference(case, q, 0 * dq, zeros), rtol=0, atol=1e-9)
    real = fk(q, None, dq, dl)
    np.testing.assert_allclose(real, _reference(case, q, dq, dl), rtol=0, atol=1e-9)
    one = fk(q[0], None, dq[0], dl[0])       # a single pose: the same numbers
    np.testing.assert_allclose(one, real[0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("case", ["random 1", "panda", "slider"])
def test_error_jacobians_equal_differences_of_the_independent_model(case, rng):
    lengths, rows, convention = CASES[case]
    scheme = dh_scheme(case, lengths, rows, convention)
    n, m = scheme.n_joints, len(lengths)
    q = rng.uniform(-np.pi, np.pi, (5, n))
    Jp, Jw = error_jacobians(scheme, q)
    h, none = 1e-6, np.zeros((5, m))
    nominal = _reference(case, q, 0 * q, none)
    for k in range(n + m):
        e = np.zeros((5, n + m))
        e[:, k] = h
        plus = _reference(case, q, e[:, :n], e[:, n:])
        minus = _reference(case, q, -e[:, :n], -e[:, n:])
        dp = (plus[:, :3, 3] - minus[:, :3, 3]) / (2 * h)
        W = (plus[:, :3, :3] - minus[:, :3, :3]) / (2 * h) @ np.swapaxes(nominal[:, :3, :3], 1, 2)
        dw = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=-1)
        np.testing.assert_allclose(Jp[:, :, k], dp, rtol=0, atol=1e-5)
        np.testing.assert_allclose(Jw[:, :, k], dw, rtol=0, atol=1e-8)


def test_the_shipped_puma_equals_its_table(rng):
    scheme = load_robot(robot_file("puma560"))
    q = rng.uniform(-np.pi, np.pi, (20, 6))
    ref = np.array([dh_product(PUMA_ROWS, PUMA_LENGTHS, qi) for qi in q])
    np.testing.assert_allclose(pose_function(scheme)(q), ref, rtol=0, atol=1e-9)


def test_the_shipped_fanucs_equal_their_links(rng, fanuc_reference):
    fanuc = load_robot(robot_file("fanuc_lr_mate_100ib"))
    q, dq, dl = rng.uniform(-3, 3, (20, 5)), rng.normal(0, 0.01, (20, 5)), rng.normal(0, 1, 5)
    L = fanuc.nominal_lengths
    ref = np.array([fanuc_reference(a, L, b, dl)[-1] for a, b in zip(q, dq, strict=True)])
    np.testing.assert_allclose(pose_function(fanuc)(q, None, dq, dl), ref, rtol=0, atol=1e-9)
    # the LR Mate 200iD: Rz Rx Rx Ry Rx Ry and the flange's quarter turn, typed from its file
    arm = load_robot(robot_file("fanuc_lr_mate_200id"))
    l0, l1, l2, l3, l4, l5 = arm.nominal_lengths

    def ry(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, 0, s, 0], [0, 1.0, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])

    def T(qi):
        return (_tr(0, 0, l0) @ _rz(qi[0]) @ _tr(0, l1, 0) @ _rx(qi[1]) @ _tr(0, 0, l2)
                @ _rx(qi[2]) @ _tr(0, 0, l3) @ ry(qi[3]) @ _tr(0, l4, 0) @ _rx(qi[4])
                @ ry(qi[5]) @ _tr(0, l5, 0) @ _rx(-np.pi / 2))

    q6 = rng.uniform(-3, 3, (20, 6))
    np.testing.assert_allclose(pose_function(arm)(q6), np.array([T(qi) for qi in q6]),
                               rtol=0, atol=1e-9)
