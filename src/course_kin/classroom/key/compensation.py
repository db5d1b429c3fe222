"""The answer key of notebook 11 (compensation): the expected values, and the verifier of the
student's own command; the registry is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

from course_kin.classroom.kernel import answers as checks
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

#: Notebook 11's pose for the uncorrected error, and the one the student compensates.
POSE_11_DEG = (0.0, 30.0, 45.0, -30.0, 0.0)


COMMAND_11_DEG = (20.0, 40.0, 30.0, -50.0, 60.0)


def _paper_errors():
    return np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM, dtype=float)


def q1_corrected(_):
    from course_kin.analysis.compensation import compensate
    dq, dl = _paper_errors()
    return float(compensate(SCHEME, np.deg2rad(PAPER_POSE_DEG), dq, dl).command_deg[0])


def uncorrected(_):
    from course_kin.analysis.compensation import compensate
    dq, dl = _paper_errors()
    return float(compensate(SCHEME, np.deg2rad(POSE_11_DEG), dq, dl).position_error_before)


def own_command(_):
    """A verifier: a command (deg) that brings the real tool point to the nominal one of
    COMMAND_11_DEG within 1e-6 mm, each joint within 2 degrees of the program's."""
    from course_kin.numeric.pose import pose_function
    fk = pose_function(SCHEME)
    dq, dl = _paper_errors()
    goal = fk(np.deg2rad(COMMAND_11_DEG))[:3, 3]

    def verify(answer):
        reason = checks.close_difference(answer, (5,))
        if reason:
            return reason
        c = np.asarray(answer, dtype=float)
        far = np.max(np.abs(c - np.array(COMMAND_11_DEG)))
        if far > 2.0:
            return (f"a joint is {far:.3g} degrees from the program's value: expected a small "
                    "correction, in degrees")
        miss = float(np.linalg.norm(fk(np.deg2rad(c), None, dq, dl)[:3, 3] - goal))
        if miss > 1e-6:
            return f"the real tool point is {miss:.3g} mm from the nominal one"
        return ""
    return verify
