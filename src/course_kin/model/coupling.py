"""Coupled joints: the controller's readings J are not always the model's joint values q.

A FANUC reads J3 relative to J2, so that the model's q3 = J2 + J3. A scheme's ``coupling`` is
the matrix C of ``q = C J`` (internal units: radians, mm), invertible, never mixing a revolute
joint with a prismatic one; a robot file declares it in ``[coupling]``
(:mod:`course_kin.model.robot_files`). Readings become joint values where they come in (the
joints of ``pose``, a campaign's or a program's columns) and go back out where commands leave
(``compensate``, ``ik``); errors, limits and presets are the model's joints'.
"""

from __future__ import annotations

import numpy as np

__all__ = ["checked_coupling", "joints_to_readings", "readings_to_joints"]


def checked_coupling(name: str, prismatic, C) -> tuple | None:
    """``C`` as a tuple of float rows (None stays None), or a one-line ValueError (shape,
    finite, kinds, invertible).

    >>> checked_coupling("2R", (False, False), [[1, 0], [1, 1]])
    ((1.0, 0.0), (1.0, 1.0))
    """
    if C is None:
        return None
    n = len(prismatic)
    try:
        M = np.array(C, dtype=float)
    except (TypeError, ValueError):
        M = np.zeros(0)
    if M.shape != (n, n) or not np.all(np.isfinite(M)):
        raise ValueError(f"{name}: coupling: expected {n} x {n} finite numbers, got {C!r}")
    kinds = np.array(prismatic, dtype=bool)
    if np.any((M != 0) & (kinds[:, None] != kinds[None, :])):
        raise ValueError(f"{name}: coupling: a revolute joint's value cannot take a prismatic "
                         "joint's reading (or the reverse)")
    if not np.linalg.cond(M) < 1e9:
        raise ValueError(f"{name}: coupling: expected an invertible matrix (each reading "
                         "telling one joint), got a singular one")
    return tuple(tuple(float(v) for v in row) for row in M)


def readings_to_joints(scheme, readings) -> np.ndarray:
    """The model's joint values from the controller's readings (internal units, the last axis
    over the joints): ``q = C J`` with the scheme's ``coupling`` C, the readings themselves
    when there is none. The one place where a reading becomes a joint value.

    >>> from course_kin.model.scheme import KinematicScheme, Link
    >>> arm = KinematicScheme("2R", (Link("x", 1, (0, 0, 0)), Link("x", 2, (0, 0, 1.0))),
    ...                       (), (), coupling=((1, 0), (1, 1)))     # q2 = J1 + J2
    >>> readings_to_joints(arm, [0.5, 0.25]).tolist()
    [0.5, 0.75]
    """
    readings = np.asarray(readings, dtype=float)
    if scheme.coupling is None:
        return readings
    return readings @ np.array(scheme.coupling).T


def joints_to_readings(scheme, q) -> np.ndarray:
    """The controller's readings (commands) for the model's joint values ``q``: the inverse of
    :func:`readings_to_joints`.

    >>> from course_kin.model.scheme import KinematicScheme, Link
    >>> arm = KinematicScheme("2R", (Link("x", 1, (0, 0, 0)), Link("x", 2, (0, 0, 1.0))),
    ...                       (), (), coupling=((1, 0), (1, 1)))
    >>> joints_to_readings(arm, [0.5, 0.75]).tolist()
    [0.5, 0.25]
    """
    q = np.asarray(q, dtype=float)
    if scheme.coupling is None:
        return q
    return np.linalg.solve(np.array(scheme.coupling), q.reshape(-1, q.shape[-1]).T).T.reshape(
        q.shape)
