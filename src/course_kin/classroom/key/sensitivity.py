"""The answer key of notebooks 07-09: sensitivity, tolerances and the explorer.

Each ``eNN_name(nums)`` takes the student's numbers and returns the expected answer, or for a
"verify" exercise its verifier; the registry that names them is
:data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

import course_kin.classroom.key.fanuc as fanuc
from course_kin.classroom.kernel import answers as checks
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

#: The pose (deg) of notebook 07's Exercise 1, away from the paper's (whose J_p is printed above
#: the exercise, with the answer in its dl4 row).
Y6_POSE_DEG = (30.0, -40.0, 60.0, 20.0, 45.0)


def e07_y6(_):
    return fanuc.fk()(np.deg2rad(Y6_POSE_DEG))[:3, 1]


def e07_dq2(_):
    return float(1.0 / fanuc.jp_edge(PAPER_POSE_DEG)[2, 1])


def e07_c(_):
    fk = fanuc.fk()
    q = np.deg2rad(PAPER_POSE_DEG)
    dq, dl = 0.1 * np.deg2rad(PAPER_DQ_DEG), 0.1 * np.array(PAPER_DL_MM)
    exact = fk(q, dq=dq, dl=dl)[:3, 3] - fk(q)[:3, 3]
    J = fanuc.jp_edge(PAPER_POSE_DEG)
    linear = J @ np.concatenate([np.rad2deg(dq), dl])
    return float(np.linalg.norm(exact - linear) / 0.1**2)


def e07_dq3_at_zero(_):
    return fanuc.jp_edge(np.zeros(SCHEME.n_joints))[:, 2]


def e08_rms(_):
    J = fanuc.jp_edge(PAPER_POSE_DEG)
    sigma = 0.1 / np.sqrt(3)
    return float(np.sqrt(np.sum(sigma**2 * np.sum(J[:, SCHEME.n_joints:] ** 2, axis=0))))


def e08_tq(_):
    J = fanuc.jp_edge(PAPER_POSE_DEG)
    n = SCHEME.n_joints
    length_part = np.sum((0.05 / np.sqrt(3)) ** 2 * np.sum(J[:, n:] ** 2, axis=0))
    return float(np.sqrt((0.2**2 - length_part) * 3 / np.sum(J[:, :n] ** 2)))


def e08_halve_dq1(_):
    J = fanuc.jp_edge(PAPER_POSE_DEG)
    t = np.full(SCHEME.n_errors, 0.1)
    t[0] = 0.05
    return float(np.sqrt(np.sum((t / np.sqrt(3)) ** 2 * np.sum(J**2, axis=0))))


def e09_chord(nums):
    return float(np.linalg.norm(fanuc.single_errors(fanuc.with_only(nums, 0))[2]))


def e09_most(nums):
    per_degree = [np.linalg.norm(fanuc.single_errors(fanuc.with_only(nums, k))[2])
                  / abs(nums["dq_deg"][k]) for k in range(SCHEME.n_joints)]
    return str(SCHEME.dq[int(np.argmax(per_degree))])


def e09_on_axis(nums):
    """A verifier: q2 (degrees) at which the joint error dq1 alone moves the tool < 0.01 mm."""
    def verify(answer):
        value, why = checks.real_scalar(answer)
        if why:
            return why
        q = list(nums["q_deg"])
        q[1] = value
        moved = e09_chord({**nums, "q_deg": tuple(q)})
        return "" if moved < 0.01 else f"dq1 alone moves the tool point by {moved:.3g} mm there"
    return verify
