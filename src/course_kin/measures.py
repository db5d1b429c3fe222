"""How far the real pose is from the nominal one, in units a person can judge.

The entries of ``dT = T_nominal - T_real`` mix millimetres with cosines. Better measures:

- the position error ``p_real - p_nominal`` (mm) and its length;
- the orientation error as one rotation vector ``w`` in the base frame {0}, the axis times the
  angle (degrees) of the small rotation that turns the nominal orientation into the real one:
  ``R_real = exp([w]x) R_nominal``.

Both accept one pose (4, 4) or batches (N, 4, 4).

>>> import numpy as np
>>> from course_kin.rotations import rotz
>>> from course_kin.transforms import situation
>>> T_nom = situation(np.eye(3), [0, 0, 0])
>>> T_real = situation(rotz(np.deg2rad(0.5)), [0.3, 0.4, 0])
>>> round(float(position_error_norm(T_nom, T_real)), 12)
0.5
>>> orientation_error_deg(T_nom, T_real).round(12).tolist()
[0.0, 0.0, 0.5]
"""

from __future__ import annotations

import numpy as np

from course_kin._validate import real_array


def rotation_vector(R) -> np.ndarray:
    """The rotation vector (axis times angle, radians) of rotation matrices (..., 3, 3).

    The logarithm of SO(3), accurate for small angles and near 180 degrees.

    >>> from course_kin.rotations import rotx
    >>> rotation_vector(rotx(0.25)).round(12).tolist()
    [0.25, 0.0, 0.0]
    >>> rotation_vector(np.diag([1.0, -1.0, -1.0])).round(12).tolist()
    [3.14159265359, 0.0, 0.0]
    """
    R = real_array(R, (3, 3), "R")
    skew = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    sin_t = 0.5 * np.linalg.norm(skew, axis=-1)
    cos_t = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(sin_t, cos_t)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(sin_t > 1e-12, theta / (2.0 * sin_t), 0.5 + theta**2 / 12.0)
    w = skew * factor[..., None]
    # Near 180 degrees the skew part vanishes: take the axis from the symmetric part instead,
    # (R + R^T) / 2 = cos(t) I + (1 - cos(t)) k k^T, exact at any angle.
    near_pi = cos_t < -0.999
    if np.any(near_pi):
        Rn, cn = R[near_pi], cos_t[near_pi][:, None, None]
        B = ((Rn + np.swapaxes(Rn, -1, -2)) / 2.0 - cn * np.eye(3)) / (1.0 - cn)
        axis = np.empty((B.shape[0], 3))
        for k, b in enumerate(B):
            col = int(np.argmax(np.diag(b)))
            a = b[:, col] / np.sqrt(b[col, col])
            if np.dot(a, skew[near_pi][k]) < 0:
                a = -a
            axis[k] = a / np.linalg.norm(a)
        w[near_pi] = axis * theta[near_pi][:, None]
    return w


def position_error(T_nominal, T_real) -> np.ndarray:
    """``p_real - p_nominal`` in mm, shape (..., 3)."""
    A = real_array(T_nominal, (4, 4), "T_nominal")
    B = real_array(T_real, (4, 4), "T_real")
    return B[..., :3, 3] - A[..., :3, 3]


def position_error_norm(T_nominal, T_real) -> np.ndarray:
    """The distance (mm) between the real and the nominal tool point."""
    return np.linalg.norm(position_error(T_nominal, T_real), axis=-1)


def orientation_error_deg(T_nominal, T_real) -> np.ndarray:
    """Rotation vector ``w`` (degrees, base frame) with ``R_real = exp([w]x) R_nominal``."""
    A = real_array(T_nominal, (4, 4), "T_nominal")
    B = real_array(T_real, (4, 4), "T_real")
    R_delta = B[..., :3, :3] @ np.swapaxes(A[..., :3, :3], -1, -2)
    return np.rad2deg(rotation_vector(R_delta))


def orientation_error_norm_deg(T_nominal, T_real) -> np.ndarray:
    """The angle (degrees) of the rotation from the nominal to the real orientation."""
    return np.linalg.norm(orientation_error_deg(T_nominal, T_real), axis=-1)
