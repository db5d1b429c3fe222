"""The package's computations the answer key relies on, for the paper's FANUC: its pose
function, its error Jacobian per degree, the angle between two rotations, the errors of a set
of joint errors, and its symbolic model. Shared by the key's topics (notebooks 03-09).
"""

from __future__ import annotations

import numpy as np

from course_kin.robots.fanuc_lr_mate_100ib import SCHEME


def fk(frame: int | None = None):
    from course_kin.numeric.pose import pose_function
    return pose_function(SCHEME, frame=frame)


def jp_edge(q_deg) -> np.ndarray:
    """J_p at ``q_deg`` in mm per degree (joint columns) and mm per mm (length columns)."""
    from course_kin.analysis.sensitivity import error_jacobians_per_deg

    return error_jacobians_per_deg(SCHEME, np.deg2rad(q_deg))[0]


def rotation_angle_deg(Ra, Rb) -> float:
    """The angle (degrees) of the rotation from ``Ra`` to ``Rb`` (measures' SO(3) angle)."""
    from course_kin.numeric.pose_error import rotation_angle

    return float(np.degrees(rotation_angle(Rb @ Ra.T)))


def single_errors(nums) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Position and orientation errors of the joint errors ``nums``, with only those."""
    pose = fk()
    q, dq = np.deg2rad(nums["q_deg"]), np.deg2rad(nums["dq_deg"])
    T0 = pose(q)
    T1 = pose(q, dq=dq)
    return T0, T1, T1[:3, 3] - T0[:3, 3], rotation_angle_deg(T0[:3, :3], T1[:3, :3])


def with_only(nums, k: int) -> dict:
    dq = [0.0] * 5
    dq[k] = nums["dq_deg"][k]
    return {**nums, "dq_deg": tuple(dq)}


def derive(errors: bool):
    from course_kin.model.perturbation import derive
    return derive(SCHEME, errors=errors)
