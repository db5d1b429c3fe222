"""Monte Carlo tolerance analysis against an independent plain-numpy Monte Carlo (rad, mm)."""

import warnings

import numpy as np
import pytest
import sympy

from course_kin.analysis import tolerance as tl
from course_kin.robots import fanuc_lr_mate_100ib as fanuc

SCHEME = fanuc.SCHEME
Q = np.deg2rad([45.0, 12.0, 22.5, -15.0, 90.0])     # the paper's pose
L = np.array([350.0, 150.0, 250.0, 220.0, 225.0])  # the paper's lengths
TOL_DQ = np.deg2rad(0.05)


def _rot(axis, a):
    """Batched rotation matrices about 'x', 'y' or 'z' (plain numpy)."""
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    rows = {
        "x": [[o, z, z], [z, c, -s], [z, s, c]],
        "y": [[c, z, s], [z, o, z], [-s, z, c]],
        "z": [[c, -s, z], [s, c, z], [z, z, o]],
    }[axis]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def _plain_fk(q, l):  # noqa: E741
    """The FANUC's end-effector pose written out link by link: q (N, 5) rad, l (N, 5) mm."""
    N = q.shape[0]
    zero = np.zeros(N)
    links = [
        ("z", q[:, 0], (zero, zero, l[:, 0])),
        ("x", q[:, 1], (zero, l[:, 1], zero)),
        ("x", q[:, 2], (zero, zero, l[:, 2])),
        ("x", q[:, 3], (zero, l[:, 3], zero)),
        ("y", q[:, 4], (zero, zero, zero)),
        (None, None, (zero, l[:, 4], zero)),
    ]
    R = np.broadcast_to(np.eye(3), (N, 3, 3))
    p = np.zeros((N, 3))
    for axis, angle, offset in links:
        p = p + np.einsum("nij,jn->ni", R, np.array(offset))
        if axis is not None:
            R = R @ _rot(axis, angle)
    return R, p


def _independent(tol, samples, seed, distribution):
    rng = np.random.default_rng(seed)
    if distribution == "uniform":
        e = rng.uniform(-tol, tol, (samples, 10))
    else:
        e = rng.normal(0.0, tol / 3.0, (samples, 10))
    Rn, pn = _plain_fk(Q[None, :], L[None, :])
    R, p = _plain_fk(Q + e[:, :5], L + e[:, 5:])
    pos = np.linalg.norm(p - pn, axis=1)
    cos_t = (np.einsum("nij,nij->n", R, np.broadcast_to(Rn, R.shape)) - 1.0) / 2.0
    ang = np.arccos(np.clip(cos_t, -1.0, 1.0))
    return pos, ang


def _stats(x):
    return np.mean(x), np.std(x), np.percentile(x, 95)


@pytest.mark.slow
@pytest.mark.parametrize("distribution", ["uniform", "normal"])
def test_statistics_match_an_independent_monte_carlo_within_one_percent(distribution):
    tol = tl.tolerances(SCHEME, TOL_DQ, 0.1)
    result = tl.monte_carlo(SCHEME, Q, TOL_DQ, 0.1, samples=200_000, seed=1,
                            distribution=distribution)
    pos, ang = _independent(tol, 200_000, 99, distribution)
    for mine, theirs in ((result.position, pos), (result.orientation, ang)):
        for a, b in zip((mine.mean, mine.std, mine.p95, mine.rms),
                        _stats(theirs) + (np.sqrt(np.mean(theirs**2)),), strict=True):
            assert a == pytest.approx(b, rel=0.01)


def test_same_samples_give_the_same_norms_as_plain_numpy(rotation_angle):
    tol = tl.tolerances(SCHEME, np.deg2rad([0.1, 0.2, 0.3, 0.4, 0.5]), [0.5, 0.4, 0.3, 0.2, 0.1])
    result = tl.monte_carlo(SCHEME, Q, tol[:5], tol[5:], samples=2000, seed=3, chunk_size=777)
    e = tl.sample_errors(np.random.default_rng(3), 2000, tol)
    Rn, pn = _plain_fk(Q[None, :], L[None, :])
    R, p = _plain_fk(Q + e[:, :5], L + e[:, 5:])
    np.testing.assert_allclose(result.position_norms, np.linalg.norm(p - pn, axis=1), atol=1e-9)
    expected = np.radians([rotation_angle(Rn[0], Ri) for Ri in R])   # the chord formula
    np.testing.assert_allclose(result.orientation_norms, expected, atol=1e-9)


def test_chunk_size_does_not_change_the_draws():
    a = tl.monte_carlo(SCHEME, Q, 0.002, 0.1, samples=3000, seed=5, chunk_size=3000)
    b = tl.monte_carlo(SCHEME, Q, 0.002, 0.1, samples=3000, seed=5, chunk_size=128)
    np.testing.assert_array_equal(a.position_norms, b.position_norms)
    assert a.as_dict() == b.as_dict()


def test_as_dict_speaks_degrees_and_keeps_rms():
    r = tl.monte_carlo(SCHEME, Q, TOL_DQ, 0.1, samples=2000, seed=0)
    d = r.as_dict()
    assert set(d) == {"samples", "distribution", "seed", "position_error_mm",
                      "orientation_error_deg"}
    assert set(d["position_error_mm"]) == {"mean", "std", "p95", "max", "rms"}
    assert d["position_error_mm"]["rms"] == r.position.rms
    assert d["orientation_error_deg"]["max"] == pytest.approx(np.degrees(r.orientation.max),
                                                              rel=1e-15)
    assert r.orientation_deg.mean == pytest.approx(np.degrees(r.orientation.mean), rel=1e-15)


def test_uniform_draws_stay_in_the_band_and_normal_sigma_is_a_third():
    rng = np.random.default_rng(0)
    tol = np.array([0.3, 3.0])
    u = tl.sample_errors(rng, 100_000, tol, "uniform")
    assert np.all(np.abs(u) <= tol)
    np.testing.assert_allclose(u.std(axis=0), tol / np.sqrt(3), rtol=0.01)
    g = tl.sample_errors(rng, 100_000, tol, "normal")
    np.testing.assert_allclose(g.std(axis=0), tol / 3, rtol=0.01)


def test_one_joint_on_a_known_lever():
    """Stretched out, only q1 errs: the tool moves on a circle of radius 595 mm."""
    r = tl.monte_carlo(SCHEME, np.zeros(5), [0.01, 0, 0, 0, 0], 0.0, samples=4000, seed=4)
    np.testing.assert_allclose(r.position_norms, 2 * 595.0 * np.sin(r.orientation_norms / 2),
                               rtol=1e-9)
    assert r.orientation.max <= 0.01


def test_zero_tolerance_gives_zero_errors():
    result = tl.monte_carlo(SCHEME, Q, 0.0, 0.0, samples=100, seed=0)
    assert result.position.max == 0.0 and result.orientation.max < 1e-8


def test_monte_carlo_derives_no_jacobian():
    from course_kin.analysis import sensitivity
    from course_kin.numeric.error_jacobians import jacobian_filler

    jacobian_filler.cache_clear()
    sensitivity.symbolic_jacobians.cache_clear()
    tl.monte_carlo(SCHEME, Q, TOL_DQ, 0.1, samples=100, seed=0)
    assert sensitivity.symbolic_jacobians.cache_info().currsize == 0
    assert jacobian_filler.cache_info().currsize == 0


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"samples": 0}, ValueError, "samples: expected a positive integer, got 0"),
        ({"samples": -5}, ValueError, "samples: expected a positive integer"),
        ({"samples": 1.5}, ValueError, "samples: expected a positive integer"),
        ({"distribution": "cauchy"}, ValueError, "distribution: expected one of uniform, normal"),
        ({"tol_dq": -0.1}, ValueError, "tol_dq: expected non-negative tolerances, got -0.1"),
        ({"tol_dl": float("nan")}, ValueError, "tol_dl: expected finite numbers"),
        ({"tol_dl": [0.1, 0.2]}, ValueError, "tol_dl: expected one number or 5"),
        ({"tol_dq": sympy.Symbol("t")}, TypeError, "tol_dq: expected numbers, got Symbol t"),
        ({"tol_dq": "0.1"}, TypeError, "tol_dq: expected numbers"),
        ({"seed": -1}, ValueError, "seed: expected a non-negative integer or None"),
        ({"chunk_size": 0}, ValueError, "chunk_size: expected a positive integer"),
        ({"samples": 10**9}, ValueError, "samples: expected at most"),
    ],
)
def test_bad_input(kwargs, error, match):
    args = {"tol_dq": 0.001, "tol_dl": 0.1, "samples": 10}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        tl.monte_carlo(SCHEME, Q, **args)


def test_a_symbolic_tolerance_is_one_line():
    with pytest.raises(TypeError, match=r"tol_dq: expected numbers, got Symbol t") as info:
        tl.monte_carlo(SCHEME, Q, sympy.Symbol("t"), 0.1, samples=10)
    assert "\n" not in str(info.value) and "Relational" not in str(info.value)


def test_an_overflow_is_refused_by_name_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # a leaked RuntimeWarning would fail here
        with pytest.raises(ValueError, match="monte_carlo: expected finite position errors"):
            tl.monte_carlo(SCHEME, Q, 0.001, 1e300, samples=100)


def test_statistics_refuse_non_finite_values():
    with pytest.raises(ValueError, match="statistics: expected finite values"):
        tl.Statistics.of([1e300, 1e308, np.inf])
