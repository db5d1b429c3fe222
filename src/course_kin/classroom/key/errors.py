"""The answer key of notebooks 05-06: the model with errors, symbolic and at numbers.

Each ``eNN_name(nums)`` takes the student's numbers and returns the expected answer; the
registry that names them is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

import course_kin.classroom.key.fanuc as fanuc
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME


def e05_height(_):
    return set(fanuc.derive(True)[5][2, 3].free_symbols)


def e05_dl2(_):
    import sympy
    real, nominal = fanuc.derive(True)[5], fanuc.derive(False)[5]
    dl2 = SCHEME.dl[2]
    return sympy.expand(real[2, 3].xreplace({s: 0 for s in SCHEME.error_parameters if s != dl2})
        - nominal[2, 3])


def e05_errors(_):
    return set(fanuc.derive(True)[5][:3, 3].free_symbols) & set(SCHEME.error_parameters)


def e06_joints(nums):
    return float(np.linalg.norm(fanuc.single_errors(nums)[2]))


def e06_dq5(nums):
    _, _, dp, angle = fanuc.single_errors(fanuc.with_only(nums, 4))
    return (float(np.linalg.norm(dp)), angle)


def e06_file(_):
    fk = fanuc.fk()
    q, dq = np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG)
    return fanuc.rotation_angle_deg(fk(q)[:3, :3], fk(q, dq=dq, dl=np.array(PAPER_DL_MM))[:3, :3])
