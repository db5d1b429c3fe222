"""Monte Carlo tolerance analysis against an independent plain-numpy Monte Carlo."""

import numpy as np
import pytest

from course_kin import tolerance as tl
from course_kin.robots import fanuc_lr_mate_100ib as fanuc

SCHEME = fanuc.SCHEME
Q = np.deg2rad(fanuc.PAPER_POSE_DEG)
L = np.array(SCHEME.nominal_lengths)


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
    R, p = _plain_fk(Q + np.deg2rad(e[:, :5]), L + e[:, 5:])
    pos = np.linalg.norm(p - pn, axis=1)
    cos_t = (np.einsum("nij,nij->n", R, np.broadcast_to(Rn, R.shape)) - 1.0) / 2.0
    ang = np.degrees(np.arccos(np.clip(cos_t, -1.0, 1.0)))
    return pos, ang


def _stats(x):
    return np.mean(x), np.std(x), np.percentile(x, 95)


@pytest.mark.parametrize("distribution", ["uniform", "normal"])
def test_statistics_match_an_independent_monte_carlo_within_one_percent(distribution):
    tol = tl.tolerances(SCHEME, 0.05, 0.1)
    result = tl.monte_carlo(SCHEME, Q, 0.05, 0.1, samples=200_000, seed=1,
                            distribution=distribution)
    pos, ang = _independent(tol, 200_000, 99, distribution)
    for mine, theirs in ((result.position, pos), (result.orientation, ang)):
        for a, b in zip((mine.mean, mine.std, mine.p95), _stats(theirs), strict=True):
            assert a == pytest.approx(b, rel=0.01)


def test_same_samples_give_the_same_norms_as_plain_numpy():
    tol = tl.tolerances(SCHEME, [0.1, 0.2, 0.3, 0.4, 0.5], [0.5, 0.4, 0.3, 0.2, 0.1])
    result = tl.monte_carlo(SCHEME, Q, tol[:5], tol[5:], samples=5000, seed=3, chunk_size=777)
    e = tl.sample_errors(np.random.default_rng(3), 5000, tol)
    Rn, pn = _plain_fk(Q[None, :], L[None, :])
    R, p = _plain_fk(Q + np.deg2rad(e[:, :5]), L + e[:, 5:])
    np.testing.assert_allclose(result.position_norms, np.linalg.norm(p - pn, axis=1), atol=1e-9)
    from course_kin.measures import rotation_vector

    w = rotation_vector(R @ np.swapaxes(np.broadcast_to(Rn, R.shape), -1, -2))
    np.testing.assert_allclose(result.orientation_norms, np.degrees(np.linalg.norm(w, axis=1)),
                               atol=1e-9)


def test_chunk_size_does_not_change_the_draws():
    a = tl.monte_carlo(SCHEME, Q, 0.1, 0.1, samples=3000, seed=5, chunk_size=3000)
    b = tl.monte_carlo(SCHEME, Q, 0.1, 0.1, samples=3000, seed=5, chunk_size=128)
    np.testing.assert_array_equal(a.position_norms, b.position_norms)
    assert a.as_dict() == b.as_dict()


def test_uniform_draws_stay_in_the_band_and_normal_sigma_is_a_third():
    rng = np.random.default_rng(0)
    tol = np.array([0.3, 3.0])
    u = tl.sample_errors(rng, 100_000, tol, "uniform")
    assert np.all(np.abs(u) <= tol)
    np.testing.assert_allclose(u.std(axis=0), tol / np.sqrt(3), rtol=0.01)
    g = tl.sample_errors(rng, 100_000, tol, "normal")
    np.testing.assert_allclose(g.std(axis=0), tol / 3, rtol=0.01)


def test_linear_prediction_matches_small_tolerances():
    result = tl.monte_carlo(SCHEME, Q, 0.01, 0.01, samples=50_000, seed=2)
    assert result.linear.position_rms == pytest.approx(result.position.rms, rel=0.01)
    assert result.linear.orientation_rms == pytest.approx(result.orientation.rms, rel=0.01)
    assert result.position.max <= result.linear.position_worst * 1.001
    eig = np.linalg.eigvalsh(result.linear.position_covariance)
    assert np.all(eig >= -1e-12)


def test_zero_tolerance_gives_zero_errors():
    result = tl.monte_carlo(SCHEME, Q, 0.0, 0.0, samples=100, seed=0)
    assert result.position.max == 0.0 and result.orientation.max < 1e-6
    assert result.linear.position_worst == 0.0


def test_tightening_ranks_every_parameter():
    rows = tl.tightening_gains(SCHEME, Q, tl.tolerances(SCHEME, 0.05, 0.1))
    assert len(rows) == 10
    values = [r["position_rms"] for r in rows]
    assert values == sorted(values)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"samples": 0}, ValueError),
        ({"samples": -5}, ValueError),
        ({"samples": 1.5}, ValueError),
        ({"distribution": "cauchy"}, ValueError),
        ({"tol_dq_deg": -0.1}, ValueError),
        ({"tol_dl_mm": float("nan")}, ValueError),
        ({"tol_dl_mm": [0.1, 0.2]}, ValueError),
        ({"seed": -1}, ValueError),
        ({"chunk_size": 0}, ValueError),
    ],
)
def test_bad_input(kwargs, error):
    args = {"tol_dq_deg": 0.1, "tol_dl_mm": 0.1, "samples": 10}
    args.update(kwargs)
    with pytest.raises(error):
        tl.monte_carlo(SCHEME, Q, **args)
