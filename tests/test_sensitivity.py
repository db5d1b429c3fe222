"""The first-order error model against finite differences of the exact model."""

import numpy as np
import pytest
import sympy

from course_kin import sensitivity as sens
from course_kin.chain import chain_numeric
from course_kin.measures import orientation_error_deg
from course_kin.robots import fanuc_lr_mate_100ib as fanuc

SCHEME = fanuc.SCHEME
K = len(SCHEME.error_parameters)


def _exact(q, l, e):  # noqa: E741
    """The exact pose error, by the plain-numpy chain (independent of sympy)."""
    nominal = chain_numeric(SCHEME, q, l)[-1]
    real = chain_numeric(SCHEME, q, l, np.deg2rad(e[:5]), e[5:])[-1]
    return real[:3, 3] - nominal[:3, 3], orientation_error_deg(nominal, real)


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
        assert np.max(np.abs(Jp - Fp)) < 1e-5
        assert np.max(np.abs(Jw - Fw)) < 1e-5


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


def test_linear_prediction_is_first_order():
    q = np.deg2rad(fanuc.PAPER_POSE_DEG)
    e = sens.error_vector(SCHEME, fanuc.PAPER_DQ_DEG, fanuc.PAPER_DL_MM)
    residuals = []
    for t in (0.1, 0.05):
        lp, lw = sens.linear_pose_error(SCHEME, q, t * e)
        xp, xw = sens.exact_pose_error(SCHEME, q, t * e)
        residuals.append(np.linalg.norm(xp - lp))
    # halving the errors quarters the residual (second order)
    assert residuals[1] / residuals[0] == pytest.approx(0.25, rel=0.05)


def test_exact_pose_error_batch_matches_chain_numeric():
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, 5)
    e = rng.uniform(-1, 1, (4, K))
    dp, dw = sens.exact_pose_error(SCHEME, q, e)
    for i in range(4):
        p, w = _exact(q, None, e[i])
        np.testing.assert_allclose(dp[i], p, atol=1e-9)
        np.testing.assert_allclose(dw[i], w, atol=1e-9)


def test_ranking_sorted_and_named():
    rows = sens.ranking(SCHEME, np.deg2rad(fanuc.PAPER_POSE_DEG))
    assert sorted(r["name"] for r in rows) == sorted(sens.parameter_names(SCHEME))
    values = [r["position"] for r in rows]
    assert values == sorted(values, reverse=True)


@pytest.mark.parametrize(
    "q, error",
    [([0, 0, 0, 0], ValueError), (["a"] * 5, TypeError), ([np.nan] * 5, ValueError)],
)
def test_bad_q(q, error):
    with pytest.raises(error):
        sens.error_jacobians(SCHEME, q)


def test_bad_scheme():
    with pytest.raises(TypeError):
        sens.error_jacobians("fanuc", np.zeros(5))
