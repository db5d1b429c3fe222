"""Pose-error measures: rotation vector (log of SO(3)), position and orientation errors."""

import numpy as np
import pytest

from course_kin.measures import (
    orientation_error_deg,
    orientation_error_norm_deg,
    position_error,
    position_error_norm,
    rotation_vector,
)
from course_kin.rotations import rotx, roty, rotz
from course_kin.transforms import situation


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


@pytest.mark.parametrize("max_angle", [1e-9, 1e-4, 0.5, 3.0, np.pi - 1e-3])
def test_rotation_vector_inverts_exp(rng, max_angle):
    for _ in range(20):
        w = _random_vector(rng, max_angle)
        np.testing.assert_allclose(rotation_vector(_exp(w)), w, atol=1e-9)


def test_rotation_vector_elementary():
    for f, e in ((rotx, [1, 0, 0]), (roty, [0, 1, 0]), (rotz, [0, 0, 1])):
        for t in (-2.5, -0.1, 0.0, 1e-7, 0.3, 2.9):
            np.testing.assert_allclose(rotation_vector(f(t)), np.multiply(e, t), atol=1e-12)


def test_rotation_vector_at_180_degrees(rng):
    for R, axis in ((np.diag([1.0, -1.0, -1.0]), [1, 0, 0]),
                    (np.diag([-1.0, 1.0, -1.0]), [0, 1, 0]),
                    (np.diag([-1.0, -1.0, 1.0]), [0, 0, 1])):
        np.testing.assert_allclose(np.abs(rotation_vector(R)), np.pi * np.array(axis), atol=1e-12)
    for _ in range(10):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        w = rotation_vector(_exp(np.pi * axis))
        assert np.linalg.norm(w) == pytest.approx(np.pi, abs=1e-9)
        np.testing.assert_allclose(_exp(w), _exp(np.pi * axis), atol=1e-9)
        # just below 180 degrees the sign of the axis is kept
        v = (np.pi - 1e-4) * axis
        np.testing.assert_allclose(rotation_vector(_exp(v)), v, atol=1e-7)


def test_rotation_vector_batched(rng):
    ws = np.array([_random_vector(rng, 3.0) for _ in range(12)]).reshape(3, 4, 3)
    Rs = np.array([_exp(w) for w in ws.reshape(-1, 3)]).reshape(3, 4, 3, 3)
    Rs[0, 0] = np.diag([1.0, -1.0, -1.0])
    ws[0, 0] = [np.pi, 0, 0]
    out = rotation_vector(Rs)
    assert out.shape == (3, 4, 3)
    np.testing.assert_allclose(out, ws, atol=1e-9)


def test_position_error_sign_and_norm():
    T_nom = situation(np.eye(3), [1.0, 2.0, 3.0])
    T_real = situation(np.eye(3), [1.3, 2.4, 3.0])
    np.testing.assert_allclose(position_error(T_nom, T_real), [0.3, 0.4, 0.0], atol=1e-15)
    assert position_error_norm(T_nom, T_real) == pytest.approx(0.5, abs=1e-15)


def test_orientation_error_definition(rng):
    """R_real = exp([w]x) R_nominal, w in degrees, base frame."""
    for _ in range(20):
        R_nom = _exp(_random_vector(rng, 3.0))
        w = _random_vector(rng, 0.1)
        T_nom = situation(R_nom, rng.normal(size=3))
        T_real = situation(_exp(w) @ R_nom, rng.normal(size=3))
        np.testing.assert_allclose(orientation_error_deg(T_nom, T_real), np.degrees(w), atol=1e-9)
        assert orientation_error_norm_deg(T_nom, T_real) == pytest.approx(
            np.degrees(np.linalg.norm(w)), abs=1e-9)
        # base frame, not tool frame: a tool-frame error would be R_nom^T w
        np.testing.assert_allclose(
            orientation_error_deg(T_nom, situation(R_nom @ _exp(w), [0, 0, 0])),
            np.degrees(R_nom @ w), atol=1e-9)


def test_measures_batched(rng):
    T_nom = np.tile(np.eye(4), (5, 1, 1))
    T_real = T_nom.copy()
    T_real[:, :3, 3] = rng.normal(size=(5, 3))
    assert position_error(T_nom, T_real).shape == (5, 3)
    assert position_error_norm(T_nom, T_real).shape == (5,)
    assert orientation_error_deg(T_nom, T_real).shape == (5, 3)
    np.testing.assert_array_equal(orientation_error_norm_deg(T_nom, T_real), np.zeros(5))


def test_identical_poses_give_zero():
    T = situation(rotz(0.7) @ rotx(-0.2), [5, 6, 7])
    assert position_error_norm(T, T) == 0.0
    assert orientation_error_norm_deg(T, T) == 0.0


@pytest.mark.parametrize(
    "f", [position_error, position_error_norm, orientation_error_deg, orientation_error_norm_deg])
def test_bad_input(f):
    with pytest.raises(ValueError, match=r"T_nominal: expected shape \(\.\.\., 4, 4\)"):
        f(np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match="T_real: expected finite numbers"):
        f(np.eye(4), np.full((4, 4), np.nan))
    with pytest.raises(TypeError, match="T_real"):
        f(np.eye(4), "T")


def test_rotation_vector_bad_input():
    with pytest.raises(ValueError, match=r"R: expected shape \(\.\.\., 3, 3\)"):
        rotation_vector(np.eye(4))


def test_rotation_vector_accurate_close_to_180_degrees(rng):
    """Both sides of the switch to the near-180-degree formula (cos t = -0.999)."""
    for angle in np.concatenate([rng.uniform(3.0, np.pi - 1e-9, 30), [np.arccos(-0.999)]]):
        axis = rng.normal(size=3)
        w = angle * axis / np.linalg.norm(axis)
        np.testing.assert_allclose(rotation_vector(_exp(w)), w, atol=1e-8)
