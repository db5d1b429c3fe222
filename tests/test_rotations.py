"""Rotations about x, y, z: properties (hypothesis), the paper's construction, types, degrees."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from course_kin.model.rotations import (
    deg,
    direction_angles,
    rot,
    rot_direction_cosines,
    rotx,
    roty,
    rotz,
    to_degrees,
)

AXES = ("x", "y", "z")
angles = st.floats(min_value=-4 * np.pi, max_value=4 * np.pi, allow_nan=False)
axes = st.sampled_from(AXES)
FAST = settings(max_examples=40, deadline=None)

q = sp.Symbol("q", real=True)
a, b = sp.symbols("a b", real=True)


def _textbook(axis, t):
    """The rotation written out here, independently of the package."""
    c, s = np.cos(t), np.sin(t)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


@FAST
@given(axes, angles)
def test_orthonormal_with_determinant_one(axis, t):
    R = rot(axis, t)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


@FAST
@given(axes, angles)
def test_inverse_is_transpose(axis, t):
    np.testing.assert_allclose(rot(axis, -t), rot(axis, t).T, atol=1e-12)
    np.testing.assert_allclose(np.linalg.inv(rot(axis, t)), rot(axis, t).T, atol=1e-12)


@FAST
@given(axes, angles, angles)
def test_composition_about_one_axis_adds_angles(axis, t, u):
    np.testing.assert_allclose(rot(axis, t) @ rot(axis, u), rot(axis, t + u), atol=1e-11)


@FAST
@given(axes, angles)
def test_matches_textbook_and_fixes_its_axis(axis, t):
    R = rot(axis, t)
    np.testing.assert_allclose(R, _textbook(axis, t), atol=1e-15)
    e = np.eye(3)[AXES.index(axis)]
    np.testing.assert_allclose(R @ e, e, atol=1e-15)


@FAST
@given(angles)
def test_rotx_roty_rotz_turn_the_next_axis_towards_the_one_after(t):
    """x turns y towards z, y turns z towards x, z turns x towards y, each by t."""
    c, s = np.cos(t), np.sin(t)
    np.testing.assert_allclose(rotx(t) @ [0, 1, 0], [0, c, s], atol=1e-15)
    np.testing.assert_allclose(roty(t) @ [0, 0, 1], [s, 0, c], atol=1e-15)
    np.testing.assert_allclose(rotz(t) @ [1, 0, 0], [c, s, 0], atol=1e-15)
    np.testing.assert_allclose(rotx(t) @ [1, 0, 0], [1, 0, 0], atol=0)
    np.testing.assert_allclose(roty(t) @ [0, 1, 0], [0, 1, 0], atol=0)
    np.testing.assert_allclose(rotz(t) @ [0, 0, 1], [0, 0, 1], atol=0)


def test_rotx_roty_rotz_explicit_at_30_degrees():
    h = np.sqrt(3.0) / 2
    t = np.pi / 6
    np.testing.assert_allclose(rotx(t), [[1, 0, 0], [0, h, -0.5], [0, 0.5, h]], atol=1e-15)
    np.testing.assert_allclose(roty(t), [[h, 0, 0.5], [0, 1, 0], [-0.5, 0, h]], atol=1e-15)
    np.testing.assert_allclose(rotz(t), [[h, -0.5, 0], [0.5, h, 0], [0, 0, 1]], atol=1e-15)
    half, r3 = sp.Rational(1, 2), sp.sqrt(3) / 2
    assert rotx(sp.pi / 6) == sp.Matrix([[1, 0, 0], [0, r3, -half], [0, half, r3]])
    assert roty(sp.pi / 6) == sp.Matrix([[r3, 0, half], [0, 1, 0], [-half, 0, r3]])
    assert rotz(sp.pi / 6) == sp.Matrix([[r3, -half, 0], [half, r3, 0], [0, 0, 1]])


def test_active_right_handed():
    """rotz(90 deg) turns x into y; rotx turns y into z; roty turns z into x."""
    np.testing.assert_allclose(rotz(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rotx(np.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(roty(np.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("axis", AXES)
def test_symbolic_properties(axis):
    R = rot(axis, q)
    assert sp.simplify(R.T * R) == sp.eye(3)
    assert sp.simplify(R.det()) == 1
    assert sp.simplify(rot(axis, a) * rot(axis, b) - rot(axis, a + b)) == sp.zeros(3)
    assert sp.simplify(rot(axis, -q) - R.T) == sp.zeros(3)


@pytest.mark.parametrize("axis", AXES)
def test_paper_direction_cosines_equal_symbolically(axis):
    assert rot_direction_cosines(axis, q) == rot(axis, q)
    assert rot_direction_cosines(axis, q + a) == rot(axis, q + a)
    assert direction_angles(axis, q).shape == (3, 3)


@FAST
@given(axes, angles)
def test_paper_direction_cosines_equal_numerically(axis, t):
    D = rot_direction_cosines(axis, t)
    assert isinstance(D, np.ndarray) and D.dtype == np.float64
    np.testing.assert_allclose(D, rot(axis, t), atol=1e-12)


def test_paper_direction_cosines_float_residue():
    """In floating point cos(pi/2) is not exactly 0: the reason rot() writes 0 itself."""
    D = rot_direction_cosines("z", 0.0)
    assert D[0, 1] != 0.0 and abs(D[0, 1]) < 1e-15
    assert rotz(0.0)[0, 1] == 0.0


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize(
    "value", [q, sp.Integer(1), sp.pi / 3, sp.Rational(1, 2), sp.Symbol("x", real=True) + 1]
)
def test_sympy_in_matrix_out(axis, value):
    R = rot(axis, value)
    assert isinstance(R, sp.MatrixBase)
    assert R.shape == (3, 3)
    assert all(isinstance(e, sp.Basic) for e in R)
    assert not any(isinstance(e, sp.Float) for e in R)  # exact


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("value", [0, 1, 0.5, -2.0, np.float64(0.3), np.float32(0.25), np.int64(2)])
def test_numbers_in_float64_out(axis, value):
    for f in (rot, direction_angles, rot_direction_cosines):
        R = f(axis, value)
        assert isinstance(R, np.ndarray)
        assert R.dtype == np.float64 and R.dtype != object
        assert R.shape == (3, 3)


def test_exact_values_for_symbolic_angles():
    assert rotz(sp.pi / 2) == sp.Matrix([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    assert rotx(sp.pi / 6)[1, 1] == sp.sqrt(3) / 2
    assert roty(deg(sp.Integer(45)))[0, 2] == sp.sqrt(2) / 2


@pytest.mark.parametrize(
    "degrees, radians",
    [
        (sp.Integer(45), sp.pi / 4),
        (sp.Rational("22.5"), sp.pi / 8),
        (sp.Integer(-15), -sp.pi / 12),
        (sp.Integer(90), sp.pi / 2),
        (sp.Integer(180), sp.pi),
        (sp.Rational(1, 2), sp.pi / 360),
    ],
)
def test_degree_conversion_exact(degrees, radians):
    assert deg(degrees) == radians
    assert to_degrees(radians) == degrees
    assert to_degrees(deg(degrees)) == degrees


def test_degree_conversion_symbolic_and_float():
    assert deg(q) == q * sp.pi / 180
    assert to_degrees(deg(q)) == q
    assert deg(180) == pytest.approx(np.pi, abs=0)
    assert isinstance(deg(90), float) and isinstance(to_degrees(1.0), float)
    assert to_degrees(np.pi) == 180.0


@FAST
@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_degree_round_trip_float(x):
    assert to_degrees(deg(x)) == pytest.approx(x, rel=1e-14, abs=1e-12)


@pytest.mark.parametrize("bad", ["w", "", "X", "xy", None, 1])
def test_unknown_axis(bad):
    with pytest.raises(ValueError, match="axis: expected one of 'x', 'y', 'z'"):
        rot(bad, 0.0)
    with pytest.raises(ValueError, match="^axis: expected one of 'x', 'y', 'z', got "):
        direction_angles(bad, 0.0)


@pytest.mark.parametrize("f", [rotx, roty, rotz, deg, to_degrees])
@pytest.mark.parametrize(
    "bad, error, text",
    [
        (float("nan"), ValueError, "finite"),
        (float("inf"), ValueError, "finite"),
        ("1.0", TypeError, "expected a real number, got str"),
        (None, TypeError, "expected a real number"),
        (True, TypeError, "expected a real number"),
        ([1.0], TypeError, "expected a real number"),
        (1 + 2j, TypeError, "expected a real number"),
        (sp.I, ValueError, "real sympy expression"),
        (sp.oo, ValueError, "real sympy expression"),
    ],
)
def test_bad_angles(f, bad, error, text):
    with pytest.raises(error, match=text):
        f(bad)
