"""Designing a measurement campaign: random poses, a simulated campaign, and the poses to measure.

A simulated campaign (:func:`simulate`) is what a laser tracker would record on a robot with
known errors, so that :func:`course_kin.analysis.calibration.identify` can be checked against the
truth; :func:`select_poses` picks, from candidates, the poses that reveal the errors best.
"""

from __future__ import annotations

import math

import numpy as np

from course_kin._validate import real_array
from course_kin.analysis.calibration.campaigns import Measurements
from course_kin.analysis.calibration.rank import analyse, campaign_rows
from course_kin.model.scheme import check_scheme, lengths_or_nominal


def random_poses(scheme, count: int, seed=None, limit=math.pi, limit_mm=100.0) -> np.ndarray:
    """``count`` joint vectors uniform in [-limit, limit] (radians) for every revolute joint and
    in [-limit_mm, limit_mm] (mm) for every prismatic one, seeded; inside the robot's
    ``joint_limits`` where it has them (a side without a limit keeps the default span)."""
    check_scheme(scheme)
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 1:
        raise ValueError(f"poses: expected a positive integer, got {count!r}")
    rng = np.random.default_rng(seed)
    span = np.where(np.array(scheme.prismatic, dtype=bool), limit_mm, limit)
    low, high = -span, span
    if scheme.joint_limits is not None:
        bounds = np.array(scheme.joint_limits, dtype=float)
        low = np.where(np.isfinite(bounds[:, 0]), bounds[:, 0], np.minimum(-span, bounds[:, 1]))
        high = np.where(np.isfinite(bounds[:, 1]), bounds[:, 1], np.maximum(span, low))
    return rng.uniform(low, high, (int(count), scheme.n_joints))


def simulate(scheme, dq, dl, poses=40, noise_mm=0.0, noise_deg=0.0, orientation=False,
             seed=None, l=None) -> Measurements:  # noqa: E741
    """A simulated campaign: the robot with the hidden errors ``dq`` (rad) and ``dl`` (mm)
    measured at ``poses`` (a count of random poses, or an N x n array, radians) with Gaussian
    noise of standard deviation ``noise_mm`` on every position coordinate and, with
    ``orientation``, a random rotation of ``noise_deg`` per axis on every orientation. Seeded.
    """
    from scipy.spatial.transform import Rotation

    from course_kin.numeric.pose import pose_function

    check_scheme(scheme)
    for name, v in (("noise_mm", noise_mm), ("noise_deg", noise_deg)):
        if not (isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                and v >= 0):
            raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")
    rng = np.random.default_rng(seed)
    if isinstance(poses, int | np.integer) and not isinstance(poses, bool):
        q = random_poses(scheme, int(poses), rng)
    else:
        q = real_array(poses, (scheme.n_joints,), "poses").reshape(-1, scheme.n_joints)
    dq = real_array(dq, (scheme.n_joints,), "dq")
    dl = real_array(dl, (len(scheme.lengths),), "dl")
    T = pose_function(scheme)(q, lengths_or_nominal(scheme, l), dq, dl)
    p = T[:, :3, 3] + rng.normal(0.0, noise_mm, (len(q), 3)) if noise_mm else T[:, :3, 3].copy()
    R = None
    if orientation:
        R = T[:, :3, :3]
        if noise_deg:
            turn = Rotation.from_rotvec(np.deg2rad(rng.normal(0.0, noise_deg, (len(q), 3))))
            R = turn.as_matrix() @ R
    return Measurements(q, p, R)


def select_poses(scheme, candidates, count: int, l=None, orientation=False,  # noqa: E741
                 mm_per_deg=1.0, passes=3) -> np.ndarray:
    """Indices of ``count`` poses among ``candidates`` (N x n, radians) that maximise the
    observability index O1 on the identifiable parameters (D-optimality: at a fixed number of
    poses O1 is det(J^T J)^(1/2p) / sqrt(count)). Greedy choice, then exchange passes
    (swap a chosen pose for a candidate while that raises the index).
    """
    check_scheme(scheme)
    q = real_array(candidates, (scheme.n_joints,), "candidates").reshape(-1, scheme.n_joints)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= len(q):
        raise ValueError(f"count: expected an integer 1..{len(q)}, got {count!r}")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    rows = campaign_rows(scheme, q, l, orientation, mm_per_deg)
    ok = analyse(rows.reshape(-1, rows.shape[-1]), scheme.error_names, len(q)).identifiable
    rows = rows[:, :, ok]
    info = np.einsum("nri,nrj->nij", rows, rows)            # each candidate's J^T J
    p = info.shape[-1]
    ridge = 1e-9 * np.trace(info.sum(axis=0)) / p * np.eye(p)

    def logdet(A):
        sign, value = np.linalg.slogdet(A)
        return np.where(sign > 0, value, -np.inf)

    chosen: list[int] = []
    A = ridge.copy()
    for _ in range(count):
        scores = logdet(A + info)
        scores[chosen] = -np.inf
        best = int(np.argmax(scores))
        chosen.append(best)
        A = A + info[best]
    for _ in range(passes):
        improved = False
        for slot in range(count):
            base = A - info[chosen[slot]]
            scores = logdet(base + info)
            scores[chosen] = -np.inf
            best = int(np.argmax(scores))
            if scores[best] > logdet(A) + 1e-12:
                chosen[slot] = best
                A = base + info[best]
                improved = True
        if not improved:
            break
    return np.array(sorted(chosen))

