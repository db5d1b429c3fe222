"""The first-order error model against finite differences of the exact model.

Units: radians and mm everywhere, degrees only in the ``_deg`` functions."""

import numpy as np
import pytest
import sympy

from course_kin.analysis import sensitivity as sens
from course_kin.model.chain import chain_numeric
from course_kin.numeric.pose_error import orientation_error
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG

SCHEME = fanuc.SCHEME
K = len(SCHEME.error_parameters)


def _exact(q, l, e):  # noqa: E741
    """The exact pose error, by the plain-numpy chain (independent of sympy)."""
    nominal = chain_numeric(SCHEME, q, l)[-1]
    real = chain_numeric(SCHEME, q, l, e[:5], e[5:])[-1]
    return real[:3, 3] - nominal[:3, 3], orientation_error(nominal, real)


def _finite_differences(q, l, h=1e-4):  # noqa: E741
    Jp, Jw = np.zeros((3, K)), np.zeros((3, K))
    for k in range(K):
        e = np.zeros(K)
        e[k] = h
        pp, wp = _exact(q, l, e)
        pm, wm = _exact(q, l, -e)
        Jp[:, k] = (pp - pm) / (2 * h)
        Jw[:, k] = (wp - wm) / (2 * h)
    return Jp, Jw


def test_jacobians_equal_finite_differences_at_random_poses():
    rng = np.random.default_rng(20240)
    for _ in range(12):
        q = rng.uniform(-np.pi, np.pi, 5)
        l = np.array(SCHEME.nominal_lengths) * rng.uniform(0.5, 1.5, 5)  # noqa: E741
        Jp, Jw = sens.error_jacobians(SCHEME, q, l)
        Fp, Fw = _finite_differences(q, l)
        assert np.max(np.abs(Jp - Fp)) < 1e-4       # mm per rad, entries up to ~1000
        assert np.max(np.abs(Jw - Fw)) < 1e-7


def test_batch_equals_one_by_one():
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (6, 5))
    Jp, Jw = sens.error_jacobians(SCHEME, q)
    assert Jp.shape == Jw.shape == (6, 3, K)
    for i in range(6):
        a, b = sens.error_jacobians(SCHEME, q[i])
        np.testing.assert_allclose(Jp[i], a, atol=1e-12)
        np.testing.assert_allclose(Jw[i], b, atol=1e-12)


def test_simplified_and_raw_symbolic_jacobians_agree():
    raw = sens.symbolic_jacobians(SCHEME, simplify=False)
    tidy = sens.symbolic_jacobians(SCHEME, simplify=True)
    rng = np.random.default_rng(3)
    symbols = SCHEME.q + SCHEME.l
    for _ in range(3):
        values = dict(zip(symbols, rng.uniform(-2, 2, 5).tolist()
                          + list(SCHEME.nominal_lengths), strict=True))
        for A, B in zip(raw, tidy, strict=True):
            a = np.array(A.xreplace(values).evalf(), dtype=float)
            b = np.array(B.xreplace(values).evalf(), dtype=float)
            np.testing.assert_allclose(a, b, atol=1e-10)


def test_orientation_columns_are_joint_axes_and_lengths_do_not_turn():
    _, Jw = sens.symbolic_jacobians(SCHEME)
    assert Jw[:, 5:] == sympy.zeros(3, 5)
    assert Jw[:, 0].T == sympy.Matrix([[0, 0, 1]])
    # joints 2, 3, 4 are parallel (x axes turned by q1)
    assert Jw[:, 1] == Jw[:, 2] == Jw[:, 3]


def test_deg_jacobians_are_the_radian_ones_per_degree():
    q = np.deg2rad(PAPER_POSE_DEG)
    Jp, Jw = sens.error_jacobians(SCHEME, q)
    Dp, Dw = sens.error_jacobians_per_deg(SCHEME, q)
    per_deg = np.pi / 180
    np.testing.assert_allclose(Dp[:, :5], Jp[:, :5] * per_deg, rtol=1e-15)   # mm/rad -> mm/deg
    np.testing.assert_array_equal(Dp[:, 5:], Jp[:, 5:])                     # mm/mm
    np.testing.assert_array_equal(Dw[:, :5], Jw[:, :5])                     # rad/rad = deg/deg
    np.testing.assert_allclose(Dw[:, 5:], Jw[:, 5:] / per_deg, rtol=1e-15)   # rad/mm -> deg/mm


def test_stretched_out_arm_by_hand():
    """At q = 0 the tool is at (0, l1 + l3 + l4, l0 + l2): dq1 moves it 595 mm per rad along -x."""
    Jp, Jw = sens.error_jacobians(SCHEME, np.zeros(5))
    np.testing.assert_allclose(Jp[:, 0], [-595.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(Jw[:, 0], [0.0, 0.0, 1.0], atol=1e-15)
    top = sens.ranking(SCHEME, np.zeros(5))[0]
    assert (top["name"], top["unit"]) == ("dq1", "rad")
    assert top["position"] == pytest.approx(595.0, abs=1e-9)
    top_deg = sens.ranking_per_deg(SCHEME, np.zeros(5))[0]
    assert (top_deg["name"], top_deg["unit"]) == ("dq1", "deg")
    assert top_deg["position"] == pytest.approx(595.0 * np.pi / 180, abs=1e-12)
    assert sens.parameter_units(SCHEME)[0] == "rad" and sens.parameter_units_deg(SCHEME)[0] == "deg"


def test_linear_prediction_is_first_order():
    q = np.deg2rad(PAPER_POSE_DEG)
    e = sens.error_vector(SCHEME, np.deg2rad(PAPER_DQ_DEG), PAPER_DL_MM)
    residuals = []
    for t in (0.1, 0.05):
        lp, lw = sens.linear_pose_error(SCHEME, q, t * e)
        xp, xw = sens.exact_pose_error(SCHEME, q, t * e)
        residuals.append(np.linalg.norm(xp - lp))
    # halving the errors quarters the residual (second order)
    assert residuals[1] / residuals[0] == pytest.approx(0.25, rel=0.05)


def test_exact_pose_error_against_the_independent_model(fanuc_reference, rotation_angle):
    """The paper's case: |dp| = 4.5847 mm as the paper's tables give (notebook 06)."""
    q = np.deg2rad([45, 12, 22.5, -15, 90])
    dq = np.deg2rad([0.35, 0.151, 0.255, 0.009, 0.425])      # the paper's errors, typed here
    dl = [0.235, 0.12, -0.07, 0.115, -0.089]
    dp, dw = sens.exact_pose_error(SCHEME, q, np.concatenate([dq, dl]))
    l = [350, 150, 250, 220, 225]  # noqa: E741
    nominal = fanuc_reference(q, l)[-1]
    real = fanuc_reference(q, l, dq, dl)[-1]
    np.testing.assert_allclose(dp, real[:3, 3] - nominal[:3, 3], atol=1e-10)
    assert np.linalg.norm(dw) == pytest.approx(
        np.radians(rotation_angle(nominal[:3, :3], real[:3, :3])), abs=1e-8)
    assert np.linalg.norm(dp) == pytest.approx(4.5847, abs=1e-4)


def test_exact_pose_error_batch_matches_chain_numeric():
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, 5)
    e = rng.uniform(-1, 1, (4, K)) * np.r_[[0.02] * 5, [1.0] * 5]
    dp, dw = sens.exact_pose_error(SCHEME, q, e)
    for i in range(4):
        p, w = _exact(q, None, e[i])
        np.testing.assert_allclose(dp[i], p, atol=1e-9)
        np.testing.assert_allclose(dw[i], w, atol=1e-12)


def test_ranking_sorted_and_named():
    rows = sens.ranking_per_deg(SCHEME, np.deg2rad(PAPER_POSE_DEG))
    assert sorted(r["name"] for r in rows) == sorted(sens.parameter_names(SCHEME))
    values = [r["position"] for r in rows]
    assert values == sorted(values, reverse=True)


@pytest.mark.parametrize(
    "q, error, match",
    [([0, 0, 0, 0], ValueError, r"q: expected shape \(\.\.\., 5\)"),
     (["a"] * 5, TypeError, "q: expected real numbers"),
     ([np.nan] * 5, ValueError, "q: expected finite numbers")],
)
def test_bad_q(q, error, match):
    with pytest.raises(error, match=match):
        sens.error_jacobians(SCHEME, q)


def test_one_pose_only_where_one_is_meant():
    with pytest.raises(ValueError, match="q: expected one pose"):
        sens.ranking(SCHEME, np.zeros((2, 5)))
    with pytest.raises(ValueError, match="q: expected one pose"):
        sens.linear_pose_error(SCHEME, np.zeros((2, 5)), np.zeros(K))


def test_bad_scheme():
    for f in (sens.error_jacobians, sens.error_jacobians_per_deg, sens.ranking):
        with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
            f("fanuc", np.zeros(5))
