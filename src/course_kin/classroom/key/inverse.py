"""The answer key of notebook 13 (the inverse geometric model): the verifiers of its exercises;
the registry is :data:`course_kin.classroom.key.EXERCISES`.

Each helper takes the student's numbers (a dict: ``q_deg``, ``dq_deg``, ``dl_mm``) and returns
a verifier: ``verify(answer)`` gives ``""`` for a right answer, else the reason, which names the
typical mistake when the answer matches one (a row of R taken for its column, the wrong sign,
the paper's pose instead of the student's, radians for degrees, one elbow only).

The target is printed to 4 decimals; a hand computation from it is accepted to the 2 decimals
the statement asks for (:data:`WRIST_TOL_MM`, :data:`ELBOW_TOL_DEG`); an answer a little farther
gets "close: give more digits".
"""

from __future__ import annotations

import numpy as np

from course_kin.classroom.kernel import answers as checks
from course_kin.robots.fanuc_lr_mate_100ib import (
    PAPER_DL_MM,
    PAPER_DQ_DEG,
    PAPER_POSE_DEG,
    SCHEME,
)

#: Exercise 1 asks for 2 decimals of mm (the 4-decimal target carries about 0.01 mm at l4).
WRIST_TOL_MM = 0.02
#: Exercise 2 asks for 2 decimals of degrees.
ELBOW_TOL_DEG = 0.02
#: How much farther than the tolerance still counts as "close: give more digits".
CLOSE_FACTOR = 20.0
#: Exercise 3's program pose (notebook 11's exercise 3).
COMMAND_13_DEG = (20.0, 40.0, 30.0, -50.0, 60.0)


def _target(q_deg):
    from course_kin.numeric.pose import pose_function
    return pose_function(SCHEME)(np.deg2rad(q_deg))


def exercise_target(numbers) -> np.ndarray:
    """The target T* (4 x 4, mm) of exercises 1 and 2: the pose the student's *real* robot
    reaches at their program pose, ``T(q + dq, l + dl)`` (without a seed the paper's T60nr, not
    the lesson's nominal pose). The nominal arm reaches it too: the errors move the wrist
    within the arm's plane.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import PAPER_T60_REAL
    >>> T = exercise_target({"q_deg": PAPER_POSE_DEG, "dq_deg": PAPER_DQ_DEG,
    ...                      "dl_mm": PAPER_DL_MM})
    >>> bool(np.abs(T - np.array(PAPER_T60_REAL)).max() < 1e-4)       # the paper's printed T60nr
    True
    """
    from course_kin.numeric.pose import pose_function
    return pose_function(SCHEME)(np.deg2rad(numbers["q_deg"]), None,
                                 np.deg2rad(numbers["dq_deg"]), np.array(numbers["dl_mm"]))


def _near(answer, value, tol):
    return float(np.max(np.abs(np.asarray(answer, dtype=float) - np.asarray(value))))


def _single_number(answer):
    """The one real number ``answer`` holds (a number or a list of one), else None."""
    try:
        if isinstance(answer, str | bytes) or np.size(answer) != 1:
            return None
        value = float(np.ravel(np.asarray(answer, dtype=float))[0])
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) else None


def _first_match(answer, tol, mistakes) -> str:
    for value, words in mistakes:
        if _near(answer, value, tol) <= tol:
            return words
    return ""


def wrist_point(numbers):
    """Exercise 1: the wrist point w = p - l4 R[:, 1] of the student's target, mm."""
    T = exercise_target(numbers)
    l4 = SCHEME.nominal_lengths[4]
    p, R = T[:3, 3], T[:3, :3]
    right = p - l4 * R[:, 1]
    paper = _target(PAPER_POSE_DEG)
    nominal = _target(numbers["q_deg"])
    mistakes = (
        (p - l4 * R[1, :], "you took the second row of R; the tool's y axis is its second "
                           "column, T[:3, 1]"),
        (p + l4 * R[:, 1], "the sign: the wrist lies l4 behind the tool point, w = p - l4 y"),
        (p - l4 * R[:, 2], "that is the z axis (third column); the tool point lies on y, the "
                           "axis of joint 5"),
        (p - l4 * R[:, 0], "that is the x axis (first column); the tool point lies on y, the "
                           "axis of joint 5"),
        (p, "that is the tool point p itself; the wrist is l4 = 225 mm back along y"),
        (paper[:3, 3] - l4 * paper[:3, 1], "that is the wrist point of the lesson's target (the "
                                           "paper's nominal pose); use T_mine, printed above"),
        (nominal[:3, 3] - l4 * nominal[:3, 1], "that is the wrist of your nominal pose T(q); the "
                                               "target is your real robot's, T_mine"),
    )

    def verify(answer):
        reason = checks.close_difference(answer, (3,))
        if reason:
            return reason
        miss = _near(answer, right, 0)
        if miss <= WRIST_TOL_MM:
            return ""
        mistake = _first_match(answer, WRIST_TOL_MM, mistakes)
        if mistake:
            return mistake
        if miss <= CLOSE_FACTOR * WRIST_TOL_MM:
            return (f"close: give more digits (off by {miss:.3g} mm; 2 decimals are asked, "
                    "keep 4 in the intermediate steps)")
        return f"off by {miss:.3g} mm: w = p - l4 * (the second column of R)"
    return verify


def elbows(numbers):
    """Exercise 2: both elbow angles q3 (degrees) of the forward branch of the student's target."""
    from course_kin.analysis.inverse_closed import closed_form_inverse

    T = exercise_target(numbers)
    R = T[:3, :3]
    q1 = np.arctan2(-R[0, 1], R[1, 1])
    sols = closed_form_inverse(SCHEME, T).solutions
    front = sols[np.abs((sols[:, 0] - q1 + np.pi) % (2 * np.pi) - np.pi) < 1e-9]
    right = np.sort(np.rad2deg(front[:, 2]))
    paper = closed_form_inverse(SCHEME, _target(PAPER_POSE_DEG)).solutions
    paper_q3 = np.sort(np.rad2deg(paper[np.abs(paper[:, 0] - np.deg2rad(45.0)) < 1e-9][:, 2]))

    def verify(answer):
        single = _single_number(answer)
        if single is not None and np.min(np.abs(right - single)) <= ELBOW_TOL_DEG:
            return "that is one elbow; the other is 180 - q3: give both, [q3_a, q3_b]"
        reason = checks.close_difference(answer, (len(right),))
        if reason:
            return reason + " (the two elbow angles, degrees)"
        given = np.sort(np.asarray(answer, dtype=float))
        miss = _near(given, right, 0)
        if miss <= ELBOW_TOL_DEG:
            return ""
        if _near(np.sort(np.rad2deg(given)), right, ELBOW_TOL_DEG) <= ELBOW_TOL_DEG:
            return "these look like radians: give degrees (np.rad2deg)"
        if len(right) == len(paper_q3) and _near(given, paper_q3, 0) <= ELBOW_TOL_DEG:
            return ("those are the elbows of the lesson's target (the paper's nominal pose); use "
                    "T_mine, printed above")
        if _near(np.sort(-given), right, 0) <= ELBOW_TOL_DEG:
            return "the sign: sin q3 = (Y^2 + Z^2 - l2^2 - l3^2) / (2 l2 l3), no minus"
        hits = [np.min(np.abs(right - g)) <= ELBOW_TOL_DEG for g in given]
        if len(given) == 2 and sum(hits) == 1:
            good = given[hits.index(True)]
            other = given[hits.index(False)]
            if min(abs(other - good - 180.0), abs(other - good + 180.0)) <= ELBOW_TOL_DEG:
                return "the second elbow is 180 - q3 (not q3 + 180): sin is the same there"
            return "one of the two is right; the other elbow is 180 - q3"
        if miss <= CLOSE_FACTOR * ELBOW_TOL_DEG:
            return (f"close: give more digits (off by {miss:.3g} deg; 2 decimals are asked)")
        return (f"off by {miss:.3g} deg: Y = u . w - l1, Z = w_z - l0 with u = (-sin q1, "
                "cos q1, 0), then the law of cosines")
    return verify


def closed_compensation(_):
    """Exercise 3: a command (deg) putting the real robot's tool on the nominal pose of
    COMMAND_13_DEG (position 1e-6 mm, orientation 1e-6 deg), each joint within 2 degrees."""
    from course_kin.numeric.pose import pose_function
    from course_kin.numeric.pose_error import orientation_error_angle, position_error_norm

    fk = pose_function(SCHEME)
    dq, dl = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
    goal = fk(np.deg2rad(COMMAND_13_DEG))

    def verify(answer):
        reason = checks.close_difference(answer, (5,))
        if reason:
            return reason
        c = np.asarray(answer, dtype=float)
        if np.max(np.abs(np.rad2deg(c) - COMMAND_13_DEG)) <= 2.0:
            return "these look like radians: give degrees (np.rad2deg)"
        far = np.max(np.abs(c - np.array(COMMAND_13_DEG)))
        if far > 2.0:
            return (f"a joint is {far:.3g} degrees from the program's value: take the solution "
                    "next to the program (the same elbow), in degrees")
        reached = fk(np.deg2rad(c), None, dq, dl)
        if np.max(np.abs(np.deg2rad(c) + dq - np.deg2rad(COMMAND_13_DEG))) < 1e-12:
            return "that is q - dq only: the length errors need the real arm's inverse too"
        pos = float(position_error_norm(goal, reached))
        ang = float(np.degrees(orientation_error_angle(goal, reached)))
        if pos > 1e-6 or ang > 1e-6:
            added = fk(np.deg2rad(c) - 2 * dq, None, dq, dl)    # IK + dq instead of IK - dq
            if float(position_error_norm(goal, added)) < 1e-6:
                return "subtract dq (the real joint turns by q_c + dq), do not add it"
            return (f"the real tool is {pos:.3g} mm and {ang:.3g} deg from the nominal pose: "
                    "solve closed_form_inverse with the real lengths l + dl")
        return ""
    return verify
