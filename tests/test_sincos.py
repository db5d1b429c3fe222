"""numeric.sincos against numpy's and mpmath's cosine and sine, element by element; the fold of
parallel revolute joints (numeric.chain_code) against the plain link product and central
differences, on arms typed here."""

import mpmath
import numpy as np
import pytest

from course_kin.analysis.sensitivity import error_jacobians
from course_kin.model.chain import chain_numeric
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.numeric.pose import _pose_source, pose_function
from course_kin.numeric.sincos import LIMIT, sincos

ULP_ONE = np.spacing(1.0)      # 2.2e-16: the spacing of floats at 1


@pytest.mark.parametrize("scale", [1e-6, 1.0, np.pi, 100.0, LIMIT])
def test_sincos_is_within_one_spacing_of_numpy(scale):
    x = np.random.default_rng(int(scale * 7) % 1000).uniform(-scale, scale, 100_000)
    c, s = sincos(x)
    assert np.abs(c - np.cos(x)).max() <= ULP_ONE
    assert np.abs(s - np.sin(x)).max() <= ULP_ONE


def test_sincos_against_mpmath():
    mpmath.mp.dps = 40
    x = np.random.default_rng(1).uniform(-LIMIT, LIMIT, 300)
    c, s = sincos(x)
    exact_c = np.array([float(mpmath.cos(mpmath.mpf(float(v)))) for v in x])
    exact_s = np.array([float(mpmath.sin(mpmath.mpf(float(v)))) for v in x])
    assert np.abs(c - exact_c).max() <= ULP_ONE and np.abs(s - exact_s).max() <= ULP_ONE


def test_sincos_special_values_and_elements_alone():
    x = np.array([0.0, -0.0, np.pi, -np.pi / 2, 2 * LIMIT, -1e300, np.nan, np.inf, -np.inf, 3.0])
    c, s = sincos(x)
    with np.errstate(invalid="ignore"):
        np.testing.assert_allclose(c, np.cos(x), atol=ULP_ONE)
        np.testing.assert_allclose(s, np.sin(x), atol=ULP_ONE)
    for i, v in enumerate(x):                    # a number alone gives the batch's bits
        one = sincos(v)
        assert np.array_equal([one[0], one[1]], [c[i], s[i]], equal_nan=True)
    empty = sincos(np.empty(0))
    assert empty[0].shape == empty[1].shape == (0,)


def test_a_few_elements_give_the_bits_of_a_long_batch():
    """Up to FEW elements take the Python-float path, more the numpy passes: the same bits,
    at random angles, at the table's half steps (rounding to even), at the edge of LIMIT and
    for the values reduced by numpy (a small batch holding one falls back whole)."""
    from course_kin.numeric.sincos import FEW, STEPS

    rng = np.random.default_rng(8)
    h = 2 * np.pi / STEPS
    x = np.concatenate([rng.uniform(-20.0, 20.0, 4000), rng.uniform(-LIMIT, LIMIT, 500),
                        (np.arange(-600, 600) + 0.5) * h, [LIMIT, -LIMIT, np.nextafter(LIMIT, 0),
                        np.nextafter(LIMIT, np.inf), 1.5 * LIMIT, np.nan, np.inf, -0.0]])
    c, s = sincos(x)                                           # the long batch: numpy passes
    for size in range(1, FEW + 1):
        for start in range(0, len(x) - size, 7):
            few = sincos(x[start:start + size].copy())
            assert np.array_equal(few[0], c[start:start + size], equal_nan=True), start
            assert np.array_equal(few[1], s[start:start + size], equal_nan=True), start
    square = sincos(x[:4].reshape(2, 2))
    assert square[0].shape == (2, 2) and np.array_equal(square[1].ravel(), s[:4])


def _arm(links, lengths):
    return KinematicScheme(name="typed arm", links=links, lengths=tuple(lengths),
                           nominal_lengths=tuple(lengths.values()))


#: Parallel axes from the first joint on, a run broken by a slide and a fixed turn, a run about
#: a general axis: the fold must change nothing but the work.
ARMS = {
    "planar 3R": _arm((Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)),
                       Link("z", 3, ("l2", 0, 0)), Link(None, None, ("l3", 0, 0))),
                      {"l1": 300.0, "l2": 250.0, "l3": 80.0}),
    "broken runs": _arm((Link("x", 1, (0, 0, "h")), Link("x", 2, (0, "a", 0)),
                         Link("x", 3, (0, 0, "b"), kind="prismatic"),
                         Link("x", 4, (0, "a", 0), rotation_deg=("y", 30)),
                         Link("x", 5, (0, 0, "b")), Link("x", 6, (0, "a", 0))),
                        {"h": 400.0, "a": 120.0, "b": -75.0}),
    "general axis": _arm((Link((0.0, 0.6, 0.8), 1, (0, 0, "h")),
                          Link((0.0, 0.6, 0.8), 2, ("a", 0, 0)),
                          Link((0.0, 0.6, 0.8), 3, ("a", "h", 0))),
                         {"h": 200.0, "a": 150.0}),
}


@pytest.mark.parametrize("name", sorted(ARMS))
def test_folded_runs_equal_the_plain_product(name):
    scheme = ARMS[name]
    rng = np.random.default_rng(4)
    q = rng.uniform(-np.pi, np.pi, (50, scheme.n_joints))
    dq = rng.normal(0, 0.01, (50, scheme.n_joints))
    dl = rng.normal(0, 0.5, (50, len(scheme.lengths)))
    l = np.asarray(scheme.nominal_lengths)  # noqa: E741
    T = pose_function(scheme)(q, l, dq, dl)
    for i in range(50):
        assert np.abs(T[i] - chain_numeric(scheme, q[i], l, dq[i], dl[i])[-1]).max() < 1e-9


@pytest.mark.parametrize("name", sorted(ARMS))
def test_folded_jacobians_equal_central_differences(name):
    scheme = ARMS[name]
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, scheme.n_joints)
    l = np.asarray(scheme.nominal_lengths)  # noqa: E741
    Jp, _ = error_jacobians(scheme, q, l)
    h, k = 1e-6, scheme.n_joints
    for j in range(scheme.n_errors):
        e = np.zeros(scheme.n_errors)
        e[j] = h
        plus = chain_numeric(scheme, q, l, e[:k], e[k:])[-1][:3, 3]
        minus = chain_numeric(scheme, q, l, -e[:k], -e[k:])[-1][:3, 3]
        np.testing.assert_allclose(Jp[:, j], (plus - minus) / (2 * h), atol=1e-5)


def test_the_fanuc_code_folds_q2_q3_q4_and_pairs_every_sine():
    """Five joints, five sincos calls, no lone sine or cosine; the angle sums by products."""
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    source = _pose_source(SCHEME, SCHEME.n_frames)
    assert source.count("= sincos(") == 5
    assert "numpy.sin(" not in source and "numpy.cos(" not in source
    assert "v_q2 + v_q3" not in source           # sums by the angle-sum rule, not new angles
