"""How far the real pose is from the nominal one: the one source of the pose-error formulas.

The entries of ``dT = T_nominal - T_real`` mix millimetres with cosines. Better measures:

- the position error ``p_real - p_nominal`` (mm) and its length;
- the orientation error as one rotation vector ``w`` in the base frame {0}, the axis times the
  angle (radians) of the small rotation that turns the nominal orientation into the real one:
  ``R_real = exp([w]x) R_nominal``, and its angle ``|w|``.

Units: mm and radians, like the whole package (degrees only in names ending ``_deg``). Every
function accepts one pose (4, 4) or batches (N, 4, 4); rotations are checked to be rotations
(orthonormal, det +1, to :data:`ROTATION_TOLERANCE`).

>>> import numpy as np
>>> from course_kin.model.rotations import rotz
>>> from course_kin.model.transforms import situation
>>> T_nom = situation(np.eye(3), [0, 0, 0])
>>> T_real = situation(rotz(0.5), [0.3, 0.4, 0])
>>> round(float(position_error_norm(T_nom, T_real)), 12)           # the 3-4-5 triangle
0.5
>>> orientation_error(T_nom, T_real).round(12).tolist()            # 0.5 rad about z
[0.0, 0.0, 0.5]
"""

from __future__ import annotations

import numpy as np

from course_kin._validate import real_array

#: How far from orthonormal (largest entry of ``R^T R - I``) a matrix may be and still count
#: as a rotation: loose enough for matrices typed with a few digits, tight enough to refuse
#: a scaled or sheared matrix.
ROTATION_TOLERANCE = 1e-6


def check_rotations(R, name: str = "R") -> np.ndarray:
    """``R`` (..., 3, 3) as float64 if every matrix is a rotation; else ValueError.

    >>> check_rotations(2 * np.eye(3))
    Traceback (most recent call last):
    ...
    ValueError: R: expected rotation matrices (orthonormal, det +1), got |R^T R - I| up to 3
    """
    R = real_array(R, (3, 3), name)
    gap = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(initial=0.0)
    if gap > ROTATION_TOLERANCE:
        raise ValueError(f"{name}: expected rotation matrices (orthonormal, det +1), "
                         f"got |R^T R - I| up to {gap:.3g}")
    if np.any(np.linalg.det(R) < 0):
        raise ValueError(f"{name}: expected rotation matrices (orthonormal, det +1), "
                         "got a reflection (det -1)")
    return R


def _skew_part(R):
    """``vee(R - R^T)`` = 2 sin(angle) axis."""
    return np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                     R[..., 1, 0] - R[..., 0, 1]], axis=-1)


def rotation_vector(R) -> np.ndarray:
    """The rotation vector (axis times angle, radians) of rotation matrices (..., 3, 3).

    The logarithm of SO(3), accurate for small angles and near 180 degrees (there the axis comes
    from the symmetric part, vectorised). Non-rotations are refused (:func:`check_rotations`).

    >>> from course_kin.model.rotations import rotx
    >>> rotation_vector(rotx(0.25)).round(12).tolist()
    [0.25, 0.0, 0.0]
    >>> rotation_vector(np.diag([1.0, -1.0, -1.0])).round(12).tolist()   # pi about x
    [3.14159265359, 0.0, 0.0]
    """
    return rotation_log(check_rotations(R))


def rotation_log(R) -> np.ndarray:
    """:func:`rotation_vector` of matrices the caller knows to be rotations, unchecked: the one
    logarithm of SO(3) of the package (a calibration's residuals take it per pose, where a
    check per pass would cost as much as the log). ``R`` may be any view whose last two axes
    are the matrix (e.g. ``np.moveaxis(planes, -1, 0)`` of planes (3, 3, N)).

    >>> rotation_log(np.diag([-1.0, 1.0, -1.0])[None]).round(12).tolist()   # pi about y
    [[0.0, 3.14159265359, 0.0]]
    """
    skew = _skew_part(R)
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
        rows = np.arange(B.shape[0])
        col = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)   # largest |k_i|
        axis = B[rows, :, col] / np.sqrt(B[rows, col, col])[:, None]
        flip = np.einsum("ij,ij->i", axis, skew[near_pi]) < 0          # sign from sin(t) k
        axis[flip] *= -1.0
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        w[near_pi] = axis * theta[near_pi][:, None]
    return w


def rotation_angle(R) -> np.ndarray:
    """The angle (radians, in [0, pi]) of rotation matrices (..., 3, 3), from trace and skew part.

    >>> from course_kin.model.rotations import roty
    >>> round(float(rotation_angle(roty(-0.75))), 12)
    0.75
    """
    R = check_rotations(R)
    sin_t = 0.5 * np.linalg.norm(_skew_part(R), axis=-1)
    return np.arctan2(sin_t, 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0))


def _poses(T_nominal, T_real):
    A = real_array(T_nominal, (4, 4), "T_nominal")
    B = real_array(T_real, (4, 4), "T_real")
    return A, B


def position_error(T_nominal, T_real) -> np.ndarray:
    """``p_real - p_nominal`` in mm, shape (..., 3).

    >>> T = np.eye(4); T[:3, 3] = 1.0, 2.0, 2.0
    >>> position_error(np.eye(4), T).tolist()
    [1.0, 2.0, 2.0]
    """
    A, B = _poses(T_nominal, T_real)
    return B[..., :3, 3] - A[..., :3, 3]


def position_error_norm(T_nominal, T_real) -> np.ndarray:
    """The distance (mm) between the real and the nominal tool point.

    >>> T = np.eye(4); T[:3, 3] = 1.0, 2.0, 2.0
    >>> float(position_error_norm(np.eye(4), T))
    3.0
    """
    return np.linalg.norm(position_error(T_nominal, T_real), axis=-1)


def _relative_rotation(T_nominal, T_real):
    A, B = _poses(T_nominal, T_real)
    check_rotations(A[..., :3, :3], "T_nominal rotation")
    check_rotations(B[..., :3, :3], "T_real rotation")
    return B[..., :3, :3] @ np.swapaxes(A[..., :3, :3], -1, -2)


def orientation_error(T_nominal, T_real) -> np.ndarray:
    """Rotation vector ``w`` (radians, base frame) with ``R_real = exp([w]x) R_nominal``.

    >>> from course_kin.model.rotations import rotx
    >>> from course_kin.model.transforms import situation
    >>> orientation_error(np.eye(4), situation(rotx(-0.1), [0, 0, 0])).round(12).tolist()
    [-0.1, 0.0, 0.0]
    """
    return rotation_vector(_relative_rotation(T_nominal, T_real))


def orientation_error_angle(T_nominal, T_real) -> np.ndarray:
    """The angle (radians) of the rotation from the nominal to the real orientation: ``|w|``.

    >>> from course_kin.model.rotations import rotx
    >>> from course_kin.model.transforms import situation
    >>> round(float(orientation_error_angle(np.eye(4), situation(rotx(-0.1), [0, 0, 0]))), 12)
    0.1
    """
    return rotation_angle(_relative_rotation(T_nominal, T_real))


def error_norms_operator(T_nominal) -> np.ndarray:
    """The (7, 16) matrix ``M`` that turns a flattened pose ``T`` (row-major) into
    ``(cos a, sin(a) k, p - p_nominal)`` of its error from ``T_nominal``.

    With ``R_delta = R R_nom^T``: ``cos a = (trace(R_delta) - 1) / 2`` and
    ``sin(a) k = vee(R_delta - R_delta^T) / 2`` are linear in the entries of ``R`` (and the constant
    ``T[3, 3] = 1`` carries the offsets), so a whole batch of poses costs one matrix product.
    Used by :func:`error_norms`.

    >>> from course_kin.model.rotations import rotz
    >>> from course_kin.model.transforms import situation
    >>> M = error_norms_operator(np.eye(4))
    >>> (M @ situation(rotz(0.5), [3, 4, 0]).ravel()).round(12).tolist()   # cos a, sin(a) k, dp
    [0.87758256189, 0.0, 0.0, 0.479425538604, 3.0, 4.0, 0.0]
    """
    A = real_array(T_nominal, (4, 4), "T_nominal")
    if A.ndim != 2:
        raise ValueError(f"T_nominal: expected one pose of shape (4, 4), got shape {A.shape}")
    Rn = check_rotations(A[:3, :3], "T_nominal rotation")
    M = np.zeros((7, 4, 4))
    M[0, :3, :3] = 0.5 * Rn                   # trace(R Rn^T) = sum of R * Rn
    M[0, 3, 3] = -0.5
    for row, (a, b) in enumerate(((2, 1), (0, 2), (1, 0)), start=1):
        # (R Rn^T)[a, b] - (R Rn^T)[b, a] = sum_k R[a, k] Rn[b, k] - R[b, k] Rn[a, k]
        M[row, a, :3] += 0.5 * Rn[b]
        M[row, b, :3] -= 0.5 * Rn[a]
    for i in range(3):
        M[4 + i, i, 3] = 1.0
        M[4 + i, 3, 3] = -A[i, 3]
    return M.reshape(7, 16)


def error_norms(T_nominal, T_real, operator=None):
    """Position error norms (mm) and orientation error angles (rad) of a batch from one nominal.

    The same quantities as :func:`position_error_norm` and :func:`orientation_error_angle`
    (the angle is ``arctan2(sin a, cos a)`` from the trace and the skew part), for
    ``T_real`` of shape (N, 4, 4) against one ``T_nominal`` (4, 4), computed as one matrix
    product (see :func:`error_norms_operator`; pass it as ``operator`` to reuse it). The rotations
    of ``T_real`` are trusted (not checked): this is the fast path for poses the model made.

    >>> from course_kin.model.rotations import rotx
    >>> from course_kin.model.transforms import situation
    >>> T = np.stack([situation(rotx(0.2), [3, 4, 0]), np.eye(4)])
    >>> [v.round(12).tolist() for v in error_norms(np.eye(4), T)]
    [[5.0, 0.0], [0.2, 0.0]]
    """
    M = error_norms_operator(T_nominal) if operator is None else operator
    T = real_array(T_real, (4, 4), "T_real")
    if T.ndim != 3:
        raise ValueError(f"T_real: expected a batch of shape (N, 4, 4), got shape {T.shape}")
    return trusted_error_norms(M, T)


def trusted_error_norms(M, T):
    """:func:`error_norms` without the checks, for callers that made ``M`` with
    :func:`error_norms_operator` and ``T`` (N, 4, 4) with the model (the Monte Carlo's inner
    loop): fastest on the (N, 4, 4) view of a (4, 4, N) buffer that ``pose_function`` returns.

    >>> from course_kin.model.rotations import rotz
    >>> from course_kin.model.transforms import situation
    >>> T = np.stack([situation(rotz(0.5), [0, 0, 2])])
    >>> [v.round(12).tolist() for v in trusted_error_norms(error_norms_operator(np.eye(4)), T)]
    [[2.0], [0.5]]
    """
    # (16, N): a view when T is the (N, 4, 4) view of a (4, 4, N) buffer, as pose_function gives
    flat = np.moveaxis(T, 0, -1).reshape(16, -1)
    # M is sparse (45 of 112 entries): row by row on contiguous rows, no BLAS call (on a
    # shared machine a threaded gemm for a 7 x 16 matrix costs more than it saves)
    v = np.empty((7, flat.shape[1]))
    for row, out in zip(M, v, strict=True):
        out.fill(row[15])                          # the constant T[3, 3] = 1
        for j in np.flatnonzero(row[:15]):
            out += row[j] * flat[j]
    np.square(v[1:], out=v[1:])
    position = v[4] + v[5]
    position += v[6]
    np.sqrt(position, out=position)
    sin_a = v[1] + v[2]
    sin_a += v[3]
    np.sqrt(sin_a, out=sin_a)
    return position, np.arctan2(sin_a, v[0], out=sin_a)
