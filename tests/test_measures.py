"""Pose-error measures: rotation vector (log of SO(3)), position and orientation errors.

Expected values come from Rodrigues' formula typed here (``_exp``) and from hand-checkable cases.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from course_kin.model.rotations import rotx, roty, rotz
from course_kin.model.transforms import situation
from course_kin.numeric.pose_error import (
    check_rotations,
    error_norms,
    orientation_error,
    orientation_error_angle,
    position_error,
    position_error_norm,
    rotation_angle,
    rotation_vector,
)


def _exp(w):
    """Rodrigues' formula, typed here: the rotation of angle |w| about w."""
    t = np.linalg.norm(w)
    if t == 0:
        return np.eye(3)
    k = np.asarray(w) / t
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def _random_vector(rng, max_angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return axis * rng.uniform(0, max_angle)


unit_axes = st.tuples(*[st.floats(-1, 1)] * 3).map(np.array).filter(
    lambda a: np.linalg.norm(a) > 0.1).map(lambda a: a / np.linalg.norm(a))


@settings(max_examples=200, deadline=None)
@given(axis=unit_axes, angle=st.one_of(st.floats(0, 1e-6), st.floats(0, np.pi - 1e-6),
                                       st.floats(np.pi - 1e-3, np.pi - 1e-6)))
def test_log_exp_round_trip(axis, angle):
    """log(exp(w)) = w for |w| < pi: near 0, anywhere, and near 180 degrees."""
    w = angle * axis
    np.testing.assert_allclose(rotation_vector(_exp(w)), w, atol=1e-8)
    assert rotation_angle(_exp(w)) == pytest.approx(angle, abs=1e-8)


@settings(max_examples=100, deadline=None)
@given(axis=unit_axes, gap=st.floats(0, 1e-6))
def test_exp_log_round_trip_at_180_degrees(axis, gap):
    """exp(log(R)) = R up to and at 180 degrees (where w and -w are the same rotation)."""
    R = _exp((np.pi - gap) * axis)
    w = rotation_vector(R)
    assert np.linalg.norm(w) == pytest.approx(np.pi - gap, abs=1e-8)
    np.testing.assert_allclose(_exp(w), R, atol=1e-8)


def test_rotation_vector_elementary():
    for f, e in ((rotx, [1, 0, 0]), (roty, [0, 1, 0]), (rotz, [0, 0, 1])):
        for t in (-2.5, -0.1, 0.0, 1e-7, 0.3, 2.9):
            np.testing.assert_allclose(rotation_vector(f(t)), np.multiply(e, t), atol=1e-12)


def test_rotation_vector_at_180_degrees():
    for R, axis in ((np.diag([1.0, -1.0, -1.0]), [1, 0, 0]),
                    (np.diag([-1.0, 1.0, -1.0]), [0, 1, 0]),
                    (np.diag([-1.0, -1.0, 1.0]), [0, 0, 1])):
        np.testing.assert_allclose(np.abs(rotation_vector(R)), np.pi * np.array(axis), atol=1e-12)


def test_rotation_vector_batched_mixes_both_branches(rng):
    """One batch with angles near 0, in between and near 180 degrees equals one by one."""
    ws = np.array([_random_vector(rng, a) for a in (1e-9, 0.5, 3.0, np.pi - 1e-5) * 6])
    Rs = np.array([_exp(w) for w in ws]).reshape(4, 6, 3, 3)
    out = rotation_vector(Rs)
    assert out.shape == (4, 6, 3)
    np.testing.assert_allclose(out.reshape(-1, 3), ws, atol=1e-8)
    for R, w in zip(Rs.reshape(-1, 3, 3), out.reshape(-1, 3), strict=True):
        np.testing.assert_array_equal(rotation_vector(R), w)


@pytest.mark.parametrize("R, what", [
    (2 * np.eye(3), r"\|R\^T R - I\| up to 3"),
    (np.diag([1.0, 1.0, -1.0]), "reflection"),
    (np.ones((3, 3)) / np.sqrt(3), r"\|R\^T R - I\| up to 1"),
])
def test_non_rotations_are_refused(R, what):
    for f in (rotation_vector, rotation_angle, check_rotations):
        with pytest.raises(ValueError, match=r"R: expected rotation matrices \(orthonormal, det "
                                             r"\+1\), got .*" + what):
            f(R)


def test_nearly_orthonormal_is_accepted():
    R = rotz(0.3).round(8)                          # typed with 8 digits
    assert rotation_angle(R) == pytest.approx(0.3, abs=1e-7)


def test_position_error_sign_and_norm():
    T_nom = situation(np.eye(3), [1.0, 2.0, 3.0])
    T_real = situation(np.eye(3), [1.3, 2.4, 3.0])
    np.testing.assert_allclose(position_error(T_nom, T_real), [0.3, 0.4, 0.0], atol=1e-15)
    assert position_error_norm(T_nom, T_real) == pytest.approx(0.5, abs=1e-15)


def test_orientation_error_definition(rng):
    """R_real = exp([w]x) R_nominal, w in radians, base frame."""
    for _ in range(20):
        R_nom = _exp(_random_vector(rng, 3.0))
        w = _random_vector(rng, 0.1)
        T_nom = situation(R_nom, rng.normal(size=3))
        T_real = situation(_exp(w) @ R_nom, rng.normal(size=3))
        np.testing.assert_allclose(orientation_error(T_nom, T_real), w, atol=1e-11)
        assert orientation_error_angle(T_nom, T_real) == pytest.approx(np.linalg.norm(w),
                                                                       abs=1e-11)
        # base frame, not tool frame: a tool-frame error would be R_nom^T w
        np.testing.assert_allclose(
            orientation_error(T_nom, situation(R_nom @ _exp(w), [0, 0, 0])), R_nom @ w,
            atol=1e-11)


def test_error_norms_equal_the_one_by_one_measures(rng, rotation_angle):
    """The one-matmul fast path against the independent chord formula of conftest."""
    R_nom = _exp(_random_vector(rng, 3.0))
    T_nom = situation(R_nom, rng.normal(size=3) * 100)
    T = np.array([situation(_exp(_random_vector(rng, a)) @ R_nom, rng.normal(size=3))
                  for a in [1e-8, 1e-3, 0.5, 3.1] * 5])
    position, angle = error_norms(T_nom, T)
    np.testing.assert_allclose(position, position_error_norm(T_nom, T), atol=1e-12)
    np.testing.assert_allclose(angle, orientation_error_angle(T_nom, T), atol=1e-12)
    expected = [np.radians(rotation_angle(R_nom, Ti[:3, :3])) for Ti in T]
    np.testing.assert_allclose(angle, expected, atol=1e-7)


def test_error_norms_shapes_are_checked():
    with pytest.raises(ValueError, match=r"T_real: expected a batch of shape \(N, 4, 4\)"):
        error_norms(np.eye(4), np.eye(4))
    with pytest.raises(ValueError, match=r"T_nominal: expected one pose of shape \(4, 4\)"):
        error_norms(np.zeros((2, 4, 4)), np.zeros((2, 4, 4)))


def test_measures_batched(rng):
    T_nom = np.tile(np.eye(4), (5, 1, 1))
    T_real = T_nom.copy()
    T_real[:, :3, 3] = rng.normal(size=(5, 3))
    assert position_error(T_nom, T_real).shape == (5, 3)
    assert position_error_norm(T_nom, T_real).shape == (5,)
    assert orientation_error(T_nom, T_real).shape == (5, 3)
    np.testing.assert_array_equal(orientation_error_angle(T_nom, T_real), np.zeros(5))


def test_identical_poses_give_zero():
    T = situation(rotz(0.7) @ rotx(-0.2), [5, 6, 7])
    assert position_error_norm(T, T) == 0.0
    assert orientation_error_angle(T, T) == 0.0


@pytest.mark.parametrize(
    "f", [position_error, position_error_norm, orientation_error, orientation_error_angle])
def test_bad_input(f):
    with pytest.raises(ValueError, match=r"T_nominal: expected shape \(\.\.\., 4, 4\)"):
        f(np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match="T_real: expected finite numbers"):
        f(np.eye(4), np.full((4, 4), np.nan))
    with pytest.raises(TypeError, match="T_real: expected numbers"):
        f(np.eye(4), "T")


def test_orientation_error_refuses_a_scaled_pose():
    T = np.eye(4)
    T[:3, :3] *= 2
    with pytest.raises(ValueError, match="T_real rotation: expected rotation matrices"):
        orientation_error(np.eye(4), T)


def test_rotation_vector_bad_shape():
    with pytest.raises(ValueError, match=r"R: expected shape \(\.\.\., 3, 3\)"):
        rotation_vector(np.eye(4))


def test_no_module_level_sympy_import():
    """measures and comparison import sympy nowhere at module level (the numeric path)."""
    import ast
    import importlib

    for name in ("course_kin.numeric.pose_error", "course_kin.analysis.comparison"):
        tree = ast.parse(open(importlib.import_module(name).__file__).read())
        top = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
        names = [a.name for n in top for a in n.names] + [getattr(n, "module", "") or ""
                                                           for n in top]
        assert not any(x.split(".")[0] == "sympy" for x in names), name
