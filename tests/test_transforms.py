"""Situation matrices: build, split, inverse, transform a point, validity check."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from course_kin.model.rotations import rotx, roty, rotz
from course_kin.model.transforms import check_situation, inverse, situation, split, transform_point

RNG = np.random.default_rng(20240601)


def _random_situation(rng):
    R = rotz(rng.uniform(-np.pi, np.pi)) @ rotx(rng.uniform(-np.pi, np.pi)) @ roty(
        rng.uniform(-np.pi, np.pi)
    )
    return situation(R, rng.uniform(-500, 500, 3))


def test_build_numeric():
    R = rotz(0.3)
    T = situation(R, [1, 2, 3])
    assert isinstance(T, np.ndarray) and T.dtype == np.float64 and T.shape == (4, 4)
    np.testing.assert_array_equal(T[:3, :3], R)
    np.testing.assert_array_equal(T[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


def test_build_symbolic():
    q, l1 = sp.symbols("q l1", real=True)
    T = situation(rotx(q), [0, l1, 0])
    assert isinstance(T, sp.MatrixBase) and T.shape == (4, 4)
    assert T[:3, 3] == sp.Matrix([0, l1, 0])
    assert list(T[3, :]) == [0, 0, 0, 1]
    # a symbolic position with a numeric rotation is symbolic too
    T2 = situation(np.eye(3), [0, l1, 0])
    assert isinstance(T2, sp.MatrixBase) and T2[1, 3] == l1
    # a column or a row vector is accepted for p
    assert situation(rotx(q), sp.Matrix([[0, l1, 0]])) == T


@pytest.mark.parametrize(
    "R, p, text",
    [
        (np.eye(3), [1, 2], r"p: expected shape \(3,\), got shape \(2,\)"),
        (np.eye(3), [[1, 2, 3]], r"p: expected shape \(3,\)"),
        (np.eye(2), [1, 2, 3], r"R: expected shape \(3, 3\), got shape \(2, 2\)"),
        (np.eye(3), [1, float("nan"), 3], "p: expected finite numbers"),
        (np.full((3, 3), np.inf), [1, 2, 3], "R: expected finite numbers"),
        (sp.eye(2), [1, 2, 3], "R: expected a 3x3 matrix, got 2x2"),
        (sp.eye(3), sp.Matrix([1, 2]), "p: expected a 3x1 matrix, got 2x1"),
    ],
)
def test_build_bad_shapes(R, p, text):
    with pytest.raises(ValueError, match=text):
        situation(R, p)


@pytest.mark.parametrize("bad", ["abc", [["a", "b", "c"]] * 3, None, [[1, 2], [3]]])
def test_build_bad_types(bad):
    with pytest.raises((TypeError, ValueError), match="^R: expected "):
        situation(bad, [0, 0, 0])


def test_split_numeric_returns_copies():
    T = _random_situation(RNG)
    R, p = split(T)
    assert R.shape == (3, 3) and p.shape == (3,)
    np.testing.assert_array_equal(situation(R, p), T)
    R[0, 0] = 99.0
    p[0] = 99.0
    assert T[0, 0] != 99.0 and T[0, 3] != 99.0


def test_split_symbolic():
    q, a = sp.symbols("q a", real=True)
    T = situation(rotz(q), [a, 0, 0])
    R, p = split(T)
    assert R == rotz(q) and p == sp.Matrix([a, 0, 0]) and p.shape == (3, 1)
    assert situation(R, p) == T


def test_split_bad_shape():
    with pytest.raises(ValueError, match=r"T: expected shape \(4, 4\), got shape \(3, 3\)"):
        split(np.eye(3))


def test_inverse_numeric_random():
    for _ in range(20):
        T = _random_situation(RNG)
        Ti = inverse(T)
        np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)
        np.testing.assert_allclose(T @ Ti, np.eye(4), atol=1e-12)
        np.testing.assert_allclose(Ti, np.linalg.inv(T), atol=1e-10)
        check_situation(Ti)


angle = st.floats(-np.pi, np.pi, allow_nan=False)
coordinate = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(angle, angle, angle, st.tuples(coordinate, coordinate, coordinate))
def test_inverse_property(a, b, c, p):
    """inverse(T) undoes T on both sides, is a situation matrix, and inverting twice gives T."""
    T = situation(rotz(a) @ rotx(b) @ roty(c), list(p))
    Ti = inverse(T)
    np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T @ Ti, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(inverse(Ti), T, atol=1e-12)
    np.testing.assert_allclose(Ti[:3, :3], T[:3, :3].T, atol=0)  # the rotation is transposed
    np.testing.assert_allclose(transform_point(Ti, transform_point(T, [1.0, -2.0, 3.0])),
                               [1.0, -2.0, 3.0], atol=1e-9)
    check_situation(Ti)


def test_inverse_symbolic():
    q, a, b = sp.symbols("q a b", real=True)
    T = situation(rotx(q), [a, b, 0])
    assert sp.simplify(inverse(T) * T) == sp.eye(4)
    assert sp.simplify(T * inverse(T)) == sp.eye(4)
    assert isinstance(inverse(T), sp.MatrixBase)


def test_transform_point():
    T = situation(rotz(np.pi / 2), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(transform_point(T, [1, 0, 0]), [1, 1, 0], atol=1e-15)
    # a batch of points
    pts = RNG.normal(size=(7, 3))
    out = transform_point(T, pts)
    homog = (T @ np.c_[pts, np.ones(7)].T).T[:, :3]
    np.testing.assert_allclose(out, homog, atol=1e-12)
    # back again with the inverse
    np.testing.assert_allclose(transform_point(inverse(T), out), pts, atol=1e-12)


def test_transform_point_symbolic():
    q, x = sp.symbols("q x", real=True)
    T = situation(rotz(q), [0, 0, 1])
    expected = sp.Matrix([x * sp.cos(q), x * sp.sin(q), 1])
    assert sp.simplify(transform_point(T, [x, 0, 0]) - expected) == sp.zeros(3, 1)


def test_transform_point_bad():
    with pytest.raises(ValueError, match=r"point: expected shape \(\.\.\., 3\)"):
        transform_point(np.eye(4), [1, 2])


def test_check_situation_good():
    T = _random_situation(RNG)
    assert check_situation(T) is not None
    np.testing.assert_array_equal(check_situation(T), T)
    q = sp.Symbol("q", real=True)
    Ts = situation(rotz(q) * rotx(q), [1, 2, 3])
    assert check_situation(Ts) == Ts
    check_situation(np.eye(4))
    # within tolerance
    noisy = np.eye(4)
    noisy[:3, :3] += 1e-11
    check_situation(noisy)


@pytest.mark.parametrize(
    "make, text",
    [
        (lambda T: T.__setitem__((3, 0), 0.5), r"T: expected bottom row \[0, 0, 0, 1\], got \[0.5"),
        (lambda T: T.__setitem__((3, 3), 2.0), r"T: expected bottom row"),
        (lambda T: T.__setitem__((0, 0), 1.1), r"T: the rotation block is not orthonormal"),
        (lambda T: T.__setitem__((slice(0, 3), slice(0, 3)), 2 * np.eye(3)), "not orthonormal"),
        (lambda T: T.__setitem__((2, 2), -1.0), "determinant -1, expected 1"),
    ],
)
def test_check_situation_bad_numeric(make, text):
    T = np.eye(4)
    make(T)
    with pytest.raises(ValueError, match=text):
        check_situation(T)


def test_check_situation_bad_numeric_tolerance():
    T = np.eye(4)
    T[0, 1] = 1e-6
    check_situation(T, tol=1e-5)
    with pytest.raises(ValueError, match="not orthonormal"):
        check_situation(T, tol=1e-9)


def test_check_situation_bad_symbolic():
    q = sp.Symbol("q", real=True)
    bottom = situation(rotz(q), [0, 0, 0])
    bottom[3, 0] = q
    text = r"T: expected bottom row \[0, 0, 0, 1\], got \[q, 0, 0, 1\]"
    with pytest.raises(ValueError, match=text):
        check_situation(bottom)
    scaled = situation(2 * rotz(q), [0, 0, 0])
    with pytest.raises(ValueError, match="not orthonormal"):
        check_situation(scaled)
    reflection = situation(sp.diag(1, 1, -1), [0, 0, 0])
    with pytest.raises(ValueError, match="determinant -1, expected 1"):
        check_situation(reflection)


@pytest.mark.parametrize(
    "bad, error",
    [(np.eye(3), ValueError), ("T", TypeError), (np.full((4, 4), np.nan), ValueError)],
)
def test_check_situation_bad_input(bad, error):
    with pytest.raises(error, match="^T: expected "):
        check_situation(bad)


def test_symbolic_rotation_keeps_numeric_position_exact():
    q = sp.Symbol("q", real=True)
    T = situation(rotz(q), [1, 0, 2])
    assert isinstance(T, sp.MatrixBase)
    assert list(T[:3, 3]) == [1, 0, 2]
    assert not any(isinstance(e, sp.Float) for e in T)
    with pytest.raises(TypeError, match="p: expected a matrix of numbers or expressions, got str"):
        situation(rotz(q), "abc")


def test_check_situation_on_every_derived_frame_is_fast():
    """Every symbolic 0_iT of the FANUC, with and without errors, passes (at random points)."""
    from course_kin.model.perturbation import derive
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    for errors in (True, False):
        for T in derive(SCHEME, errors=errors):
            assert check_situation(T) == T


def test_check_situation_symbolic_reflection_with_symbols():
    q = sp.Symbol("q", real=True)
    T = situation(sp.diag(1, 1, -1) * rotz(q), [0, 0, 0])
    with pytest.raises(ValueError, match=r"determinant -1 \(at a random point\), expected 1"):
        check_situation(T)
