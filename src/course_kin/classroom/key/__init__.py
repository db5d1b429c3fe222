"""The answer key of the course's exercises, keyed by a stable exercise id.

Each check cell of a notebook calls ``check_answer("<id>", answer)`` and carries the id in its
metadata (``{"course_kin": {"exercise": "<id>"}}``), so that
:mod:`course_kin.classroom.grader.grading` can put the course's own check cell back. Every expected
value is computed by the package, never typed in a notebook: one module per topic (``frames``
00-02, ``scheme`` 03-04, ``errors`` 05-06, ``sensitivity`` 07-09, ``calibration`` 10,
``compensation`` 11, ``own_robot`` 12, ``inverse`` 13, their shared FANUC computations in
``fanuc``), and this registry, :data:`EXERCISES`, naming each exercise's words, kind, hint and
expected value.

Per-student numbers: :func:`parameters` gives the pose and errors of the numeric exercises for a
seed. The seed comes from the environment variable ``COURSE_KIN_SEED`` (first) or from a file
``student.toml`` (``seed = 1234``) in the working folder; without either, the numbers are the
paper's, which is what the course's stored outputs use. A seed that is not a whole number >= 0
is refused with one line naming where it came from (:class:`SeedError`;
:mod:`course_kin.classroom.key.students`).

Inside the grader's sandbox this whole subpackage is replaced by a stand-in that knows the
student's numbers and no answer (:func:`course_kin.classroom.grader.grading.key_stub`).

>>> parameters("06-joints-only")["q_deg"]
(45.0, 12.0, 22.5, -15.0, 90.0)
>>> parameters("06-joints-only", seed=7)["q_deg"] != parameters("06-joints-only")["q_deg"]
True
>>> expected("03-same-origin")
(4, 5)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from course_kin.classroom.kernel import answers as checks
from course_kin.classroom.kernel import function_answers, symbolic_answers
from course_kin.classroom.key import (
    calibration,
    compensation,
    errors,
    frames,
    inverse,
    mistakes,
    own_robot,
    scheme,
    sensitivity,
)
from course_kin.classroom.key.students import SEED_ENV, SeedError, seed, student_numbers

__all__ = ["EXERCISES", "BY_HAND", "Exercise", "SEED_ENV", "SeedError", "seed",
           "student_numbers", "parameters", "expected", "run"]


@dataclass(frozen=True)
class Exercise:
    """One exercise: its notebook, the check's words, how to compare, the expected value."""

    notebook: str
    what: str
    kind: str                 # "close", "symbolic", "equal", "function" or "verify"
    expected: Any             # a function of the student's numbers (a dict) giving the value
    hint: str = ""
    tol: float = 1e-9
    per_student: bool = False
    by_hand: bool = False     # derived on paper, then entered (not one package call)
    digits: int | None = None  # significant digits the statement asks of a hand computation
    mistakes: Any = None      # the student's numbers -> [(value, words)] of typical mistakes


EXERCISES: dict[str, Exercise] = {
    "00-deg": Exercise("00", "-15 degrees in radians", "symbolic", frames.e00_deg,
                       "pass a sympy Integer or Rational to deg"),
    "00-frame-of-T03": Exercise("00", "the frame in which T_0_3 expresses frame {3}", "equal",
                                lambda _: int("T_0_3".split("_")[1]),
                                "read T_a_b as 'frame b, seen from frame a'"),
    "00-delta-sign": Exercise("00", "nominal minus real", "close",
                              lambda _: 0.0 - (0.0 + 3.0), "Delta T is nominal minus real"),
    "01-roty30": Exercise("01", "roty(30 deg), exactly", "symbolic", frames.e01_roty30,
                          "deg() is exact only for a sympy number, e.g. sp.Integer(30)",
                          mistakes=mistakes.roty30),
    "01-angle-z-xprime": Exercise("01", "angle between z and x' for a rotation about y",
                                  "symbolic", frames.e01_angle,
                                  "x' turns from x towards -z when q > 0; compare cos of it with "
                                  "-sin q"),
    "01-rx-product": Exercise("01", "Rx(a) Rx(b) = Rx(a + b)", "function", frames.e01_product,
                              "multiply A @ B, then simplify the result (sp.simplify or "
                              "sp.trigsimp)"),
    "02-origin-in-2": Exercise("02", "O_0 seen from {2}", "close", frames.e02_origin,
                               "you need the pose of {0} in {2}: invert T_0_2"),
    "02-inverse": Exercise("02", "T_2_1", "function", frames.e02_inverse,
                           "[R^T, -R^T p; 0 0 0 1] with R, p read from T"),
    "02-fanuc-O2": Exercise("02", "O_2 of the FANUC in {0}", "symbolic", frames.e02_O2,
                            "multiply T_0_1 @ T_1_2 and take the last column's first 3 rows"),
    "03-O6-at-zero": Exercise("03", "O_6 with all joints at 0", "close", scheme.e03_O6,
                              "at zero, l1, l3 and l4 lie along y; l0 and l2 along z"),
    "03-parallel-joints": Exercise("03", "the joints with parallel axes", "equal",
                                   scheme.e03_parallel,
                                   "look at the 'rotation' column of the scheme table"),
    "03-same-origin": Exercise("03", "the frames that share their origin", "equal", scheme.e03_same,
                               "which link of the scheme has the origin (0, 0, 0)?"),
    "04-wrist": Exercise("04", "the wrist point at your pose", "close", scheme.e04_wrist,
                         "take the position column T[:3, 3] of frame 4", 1e-6, True,
                         mistakes=mistakes.wrist),
    "04-p6-at-zero": Exercise("04", "the tool point with all joints at zero", "symbolic",
                              scheme.e04_p6,
                              "the offsets along y are l1, l3, l4; along z, l0 and l2"),
    "04-sin-slip": Exercise("04", "the printed matrices with 'sin('", "equal", scheme.e04_sin,
                            "call listing.slips(name) for each name of listing.NAMES"),
    "05-height-symbols": Exercise("05", "the symbols of the tool's height", "equal",
                                  errors.e05_height, "look at .free_symbols of the entry [2, 3]"),
    "05-dl2-height": Exercise("05", "the height change due to dl2", "symbolic", errors.e05_dl2,
                              "link 2 is tilted by q2 from the vertical"),
    "05-errors-in-p6": Exercise("05", "the errors that move the tool point", "equal",
                                errors.e05_errors, "all but one: see section 4"),
    "06-joints-only": Exercise("06", "the position error with joint errors only (mm)", "close",
                               errors.e06_joints,
                               "pass dl = np.zeros(5) and take .position_error_mm",
                               1e-6, True, mistakes=mistakes.joints_only),
    "06-dq5-alone": Exercise("06", "position and orientation error for dq5 alone", "close",
                             errors.e06_dq5,
                             "the tool point lies on the axis of joint 5", 1e-9, True),
    "06-angle-from-file": Exercise("06", "the orientation error read from the file", "close",
                                   errors.e06_file,
                                   "the key is 'orientation_error_deg', then 'angle'",
                                   1e-9, digits=4, mistakes=mistakes.angle_from_file),
    "07-y6": Exercise("07", "the y axis of frame 6 at the pose of the exercise", "close",
                      sensitivity.e07_y6,
                      "the rotation part of T_0_6 holds the axes of frame 6 as columns"),
    "07-dq2-equivalent": Exercise("07", "the height change of that dq2 is 1 mm", "close",
                                  sensitivity.e07_dq2,
                                  "the z row of the dq2 column is mm per degree", digits=3,
                                  mistakes=mistakes.sensitivity_dq2),
    "07-residual-c": Exercise("07", "c, the residual at t = 0.1 divided by 0.1**2", "close",
                              sensitivity.e07_c, "the norm of exact minus linear at 0.1 * e_paper, "
                              "divided by 0.01", 1e-7),
    "07-dq3-at-zero": Exercise("07", "the column of dq3 in J_p with every joint at zero", "close",
                               sensitivity.e07_dq3_at_zero,
                               "axis x0 crossed with the lever O_6 - O_3 (mm per radian), then "
                               "times pi / 180 for mm per degree", 1e-3),
    "08-rms-lengths": Exercise("08", "the linear rms for length tolerances alone", "close",
                               sensitivity.e08_rms,
                               "sigma = t / sqrt(3) for a uniform band, and |J_p,k| = 1",
                               digits=4, mistakes=mistakes.rms_lengths),
    "08-joint-tolerance": Exercise("08", "the linear rms position error with that joint "
                                   "tolerance", "close", sensitivity.e08_tq,
                                   "0.2**2 = (length part) + t_q**2 / 3 * sum of |J_p,k|**2 over "
                                   "the 5 joint columns of Jp (mm per degree); solve for t_q"),
    "08-halve-dq1": Exercise("08", "the linear rms with the dq1 band halved", "close",
                             sensitivity.e08_halve_dq1,
                             "sigma_k = t_k / sqrt(3); only the dq1 term changes, "
                             "to a quarter"),
    "09-dq1-chord": Exercise("09", "the displacement caused by dq1 alone", "close",
                             sensitivity.e09_chord,
                             "r is the distance of the tool point from the z0 axis, hypot(x, y); "
                             "a displacement is a distance, >= 0: take |dq1| (yours may be "
                             "negative), in radians", 1e-6, True),
    "09-most-sensitive": Exercise("09", "your joints ranked by mm per degree", "verify",
                                  sensitivity.e09_most,
                                  "compute |dp| / |dq_k| for each joint error alone, at your "
                                  "pose with your errors, and sort the names from the largest",
                                  per_student=True),
    "09-on-axis": Exercise("09", "dq1 alone moves the tool point by less than 0.01 mm", "verify",
                           sensitivity.e09_on_axis,
                           "the nominal tool point must lie on z0: x = y = 0 (two "
                           "such q2 exist)", per_student=True),
    "10-fewest-poses": Exercise("10", "the fewest poses from positions", "equal",
                                calibration.fewest_poses,
                                "3 N must be larger than the number of unknowns: the 9 errors "
                                "positions can identify (dq5 is held at zero)"),
    "10-dl2-half": Exercise("10", "the estimate of dl2 from 20 poses", "close",
                            calibration.dl2_half,
                            "cal.identify(SCHEME, measurements).estimate lists the ten errors in "
                            "the order dq1..dq5, dl0..dl4", 1e-6, mistakes=mistakes.dl2_half),
    "10-null-direction": Exercise("10", "a unit vector of the null space of J", "function",
                                  calibration.null_direction,
                                  "np.linalg.svd(J) returns U, s, Vt; the right singular vector "
                                  "of the smallest singular value is the last row of Vt"),
    "11-q1-corrected": Exercise("11", "the corrected command of joint 1", "close",
                                compensation.q1_corrected,
                                "the real joint turns by q_c + dq: which q_c gives the nominal q?",
                                1e-8),
    "11-uncorrected": Exercise("11", "the position error of the uncorrected command", "close",
                               compensation.uncorrected,
                               "fk(q, None, DQ, DL) is the real pose and fk(q) the nominal one; "
                               "take the norm of the difference of their last columns"),
    "11-own-command": Exercise("11", "your command puts the real tool on the nominal point",
                               "verify", compensation.own_command,
                               "start from q - dq, then repeat q_c -= pinv(J) @ (p_real(q_c) - "
                               "p_nom(q)) with J the 3 x 5 Jacobian of p_real at q_c"),
    "12-fanuc-dh": Exercise("12", "the tool point of your DH table at 20 random poses", "verify",
                            own_robot.fanuc_dh,
                            "check q = 0 first: the point must be (0, l1 + l3, l0 + l2). theta "
                            "turns x_i about z_(i-1), alpha turns z_i about x_i"),
    "12-scara-file": Exercise("12", "the SCARA of your file at 20 random poses", "verify",
                              own_robot.scara_file,
                              "four joints, in order: revolute z, revolute z, prismatic z, "
                              "revolute z, then a fixed tool link; each offset is where the next "
                              "joint sits, seen from the frame before"),
    "12-flange-shift": Exercise("12", "the flange's shift for dq1 = 0.01 deg", "close",
                                own_robot.flange_shift,
                                "r = hypot(x, y) of the flange point; 0.01 deg is "
                                "np.deg2rad(0.01) rad; an arc is radius times angle"),
    "13-wrist-point": Exercise("13", "your wrist point, w = p - l4 R[:, 1]", "verify",
                               inverse.wrist_point, per_student=True),
    "13-elbows": Exercise("13", "your two elbow angles q3", "verify", inverse.elbows,
                          per_student=True),
    "13-closed-compensation": Exercise("13", "the closed-form compensated command", "verify",
                                       inverse.closed_compensation),
}


#: Exercises worked by hand: derived on paper (or from the kinematic scheme), then entered.
BY_HAND = frozenset({"00-frame-of-T03", "00-delta-sign", "01-angle-z-xprime", "02-fanuc-O2",
                     "03-O6-at-zero", "04-p6-at-zero", "05-dl2-height", "06-dq5-alone",
                     "07-dq3-at-zero", "08-rms-lengths", "09-dq1-chord", "10-fewest-poses",
                     "11-q1-corrected", "12-fanuc-dh", "13-wrist-point"})
EXERCISES = {k: replace(v, by_hand=k in BY_HAND) for k, v in EXERCISES.items()}


def parameters(exercise: str, seed: int | None | str = "auto") -> dict:
    """The numbers of ``exercise`` for a student: pose ``q_deg``, errors ``dq_deg``, ``dl_mm``.

    ``seed="auto"`` reads :func:`seed`; ``None`` gives the paper's numbers. Exercises that are
    not per student always get the paper's numbers.
    """
    if exercise not in EXERCISES:
        raise KeyError(exercise)
    if seed == "auto":
        seed = globals()["seed"]()
    return student_numbers(seed if EXERCISES[exercise].per_student else None)


def expected(exercise: str, seed: int | None | str = "auto", trial_seed: int | None = None):
    """The expected value (or, for a "function"/"verify" exercise, its trials/verifier).

    The random inputs of trials and verifiers are fresh each time, unless ``trial_seed`` is
    given: then the same seed gives the same inputs (the grader draws one per submission, so the
    process that judges can remake the trials the graded kernel was given)."""
    return EXERCISES[exercise].expected({**parameters(exercise, seed), "trial_seed": trial_seed})


def run(exercise: str, answer, seed: int | None | str = "auto",
        trial_seed: int | None = None) -> bool:
    """Check ``answer`` against the key: prints one line, returns the verdict.

    An invalid seed gives one line naming where the seed came from, for every exercise (per
    student or not: the student should fix the seed before going on), and False.
    """
    ex = EXERCISES[exercise]
    try:
        if seed == "auto":
            seed = globals()["seed"]()
    except SeedError as exc:
        print(f"Cannot check: {ex.what}: {exc}")
        return False
    value = expected(exercise, seed, trial_seed)
    wrong = ex.mistakes(parameters(exercise, seed)) if ex.mistakes else ()
    if ex.kind == "close":
        return checks.check_close(ex.what, answer, value, tol=ex.tol, hint=ex.hint,
                                  digits=ex.digits, mistakes=wrong)
    if ex.kind == "symbolic":
        return symbolic_answers.check_symbolic(ex.what, answer, value, hint=ex.hint,
                                               mistakes=wrong)
    if ex.kind == "equal":
        return checks.check_equal(ex.what, answer, value, hint=ex.hint)
    if ex.kind == "function":
        return function_answers.check_function(ex.what, answer, value, hint=ex.hint)
    return checks.check_verify(ex.what, answer, value, hint=ex.hint)
