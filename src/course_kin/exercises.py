"""The answer key of the course's exercises, keyed by a stable exercise id.

Each check cell of a notebook calls ``check_answer("<id>", answer)`` and carries the id in its
metadata (``{"course_kin": {"exercise": "<id>"}}``), so that :mod:`course_kin.grading` can put
the course's own check cell back. Every expected value is computed here by the package, never
typed in a notebook.

Per-student numbers: :func:`parameters` gives the pose and errors of the numeric exercises for a
seed. The seed comes from the environment variable ``COURSE_KIN_SEED`` or from a file
``student.toml`` (``seed = 1234``) in the working folder; without one, the numbers are the
paper's, which is what the course's stored outputs use.

>>> parameters("06-joints-only")["q_deg"]
(45.0, 12.0, 22.5, -15.0, 90.0)
>>> parameters("06-joints-only", seed=7)["q_deg"] != parameters("06-joints-only")["q_deg"]
True
>>> expected("03-same-origin")
(4, 5)
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from course_kin import _key_10_12 as late
from course_kin import checks
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

SEED_ENV = "COURSE_KIN_SEED"


def seed(folder: str | os.PathLike | None = None) -> int | None:
    """The student's seed: ``$COURSE_KIN_SEED``, else ``student.toml`` in ``folder`` (default
    the working folder), else None (the paper's numbers)."""
    text = os.environ.get(SEED_ENV, "").strip()
    if text:
        try:
            return int(text)
        except ValueError:
            raise ValueError(f"{SEED_ENV}: expected an integer, got {text!r}") from None
    path = Path(folder or ".") / "student.toml"
    if path.is_file():
        value = tomllib.loads(path.read_text(encoding="utf-8")).get("seed")
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{path}: seed: expected an integer, got {value!r}")
        return value
    return None


def student_numbers(seed: int | None) -> dict[str, tuple[float, ...]]:
    """A student's pose (deg) and errors (deg, mm); the paper's for ``seed=None``.

    The pose moves each joint of the paper's by up to 20 degrees (0.5 degree steps); the errors
    keep the paper's sizes' order (0.01 to 0.5 degree, 0.05 to 0.25 mm) with random signs.
    """
    if seed is None:
        return {"q_deg": tuple(PAPER_POSE_DEG), "dq_deg": tuple(PAPER_DQ_DEG),
                "dl_mm": tuple(PAPER_DL_MM)}
    rng = np.random.default_rng([20190301, int(seed)])
    q = np.round((np.array(PAPER_POSE_DEG) + rng.uniform(-20, 20, 5)) * 2) / 2
    dq = np.round(rng.uniform(0.01, 0.5, 5) * rng.choice([-1, 1], 5), 3)
    dl = np.round(rng.uniform(0.05, 0.25, 5) * rng.choice([-1, 1], 5), 3)
    return {"q_deg": tuple(float(x) for x in q), "dq_deg": tuple(float(x) for x in dq),
            "dl_mm": tuple(float(x) for x in dl)}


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


# -- the package's computations the key relies on ------------------------------------------------

def _fk(frame: int | None = None):
    from course_kin.numeric import pose_function
    return pose_function(SCHEME, frame=frame)


def _jp_edge(q_deg) -> np.ndarray:
    """J_p at ``q_deg`` in mm per degree (joint columns) and mm per mm (length columns)."""
    from course_kin.sensitivity import error_jacobians_deg

    return error_jacobians_deg(SCHEME, np.deg2rad(q_deg))[0]


def _rotation_angle_deg(Ra, Rb) -> float:
    """The angle (degrees) of the rotation from ``Ra`` to ``Rb`` (measures' SO(3) angle)."""
    from course_kin.measures import rotation_angle

    return float(np.degrees(rotation_angle(Rb @ Ra.T)))


def _single_errors(nums) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Position and orientation errors of the joint errors ``nums``, with only those."""
    fk = _fk()
    q, dq = np.deg2rad(nums["q_deg"]), np.deg2rad(nums["dq_deg"])
    T0 = fk(q)
    T1 = fk(q, dq=dq)
    return T0, T1, T1[:3, 3] - T0[:3, 3], _rotation_angle_deg(T0[:3, :3], T1[:3, :3])


def _with_only(nums, k: int) -> dict:
    dq = [0.0] * 5
    dq[k] = nums["dq_deg"][k]
    return {**nums, "dq_deg": tuple(dq)}


def _symbols():
    return SCHEME.q, SCHEME.dq, SCHEME.l, SCHEME.dl


def _derive(errors: bool):
    from course_kin.perturbation import derive
    return derive(SCHEME, errors=errors)


def _listing():
    from course_kin import paper_listing

    return paper_listing


def _e00_deg(_):
    import sympy
    return sympy.pi * sympy.Rational(int(PAPER_POSE_DEG[3]), 180)


def _e01_roty30(_):
    import sympy

    from course_kin.rotations import roty
    return roty(sympy.pi / 6)


def _e01_angle(_):
    import sympy

    from course_kin.rotations import direction_angles
    return direction_angles("y", sympy.Symbol("q", real=True))[2, 0]


def _e01_product(_):
    """Trials for a ``product(A, B)`` of two rotations about x: fresh symbols and exact angles."""
    import sympy

    from course_kin.rotations import rotx
    u, v = sympy.symbols("u v", real=True)
    pairs = [(u, v), (sympy.pi / 7, sympy.pi / 5), (u, -2 * u)]

    def verify(a, b):
        return lambda result: checks.symbolic_difference(result, rotx(a + b))
    return [((rotx(a), rotx(b)), verify(a, b)) for a, b in pairs]


def _e02_T_0_2():
    from course_kin.rotations import deg, rotx, rotz
    from course_kin.transforms import situation
    T_0_1 = situation(rotz(deg(90.0)), [100.0, 50.0, 0.0])
    T_1_2 = situation(rotx(deg(45.0)), [0.0, 80.0, 40.0])
    return T_0_1 @ T_1_2


def _e02_origin(_):
    T = _e02_T_0_2()
    R, p = T[:3, :3], T[:3, 3]
    return -R.T @ p


def _e02_inverse(_):
    """Trials for ``invert(T)``: random situation matrices; np.linalg.inv and solve forbidden."""
    from course_kin.transforms import situation
    rng = np.random.default_rng()
    trials = []
    for _ in range(3):
        A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        R = A * np.sign(np.linalg.det(A))
        T = situation(R, rng.uniform(-500, 500, 3))
        expected = np.eye(4)

        def verify(result, T=T, expected=expected):
            reason = checks.close_difference(result, (4, 4))
            if reason:
                return reason
            if np.max(np.abs(np.asarray(result, dtype=float) @ T - expected)) > 1e-9:
                return "T_inverse @ T is not the identity on a random situation matrix"
            return ""
        trials.append(((T.copy(),), verify))
    return trials


def _e02_O2(_):
    return _derive(False)[1][:3, 3]


def _e03_O6(_):
    return _fk()(np.zeros(5))[:3, 3]


def _e03_parallel(_):
    return {link.joint for link in SCHEME.links if link.axis == "x"}


def _e03_same(_):
    return next((i - 1, i) for i, link in enumerate(SCHEME.links, start=1)
                if link.offset == (0, 0, 0))


def _e04_wrist(nums):
    return _fk(4)(np.deg2rad(nums["q_deg"]))[:3, 3]


def _e04_p6(_):
    return _derive(False)[5][:3, 3].xreplace({q: 0 for q in SCHEME.q})


def _e04_sin(_):
    listing = _listing()
    return {name for name in listing.NAMES if ("sin(", "s(") in listing.slips(name)}


def _e05_height(_):
    return set(_derive(True)[5][2, 3].free_symbols)


def _e05_dl2(_):
    import sympy
    real, nominal = _derive(True)[5], _derive(False)[5]
    dl2 = SCHEME.dl[2]
    return sympy.expand(real[2, 3].xreplace({s: 0 for s in SCHEME.error_parameters if s != dl2})
        - nominal[2, 3])


def _e05_errors(_):
    return set(_derive(True)[5][:3, 3].free_symbols) & set(SCHEME.error_parameters)


def _e06_joints(nums):
    return float(np.linalg.norm(_single_errors(nums)[2]))


def _e06_dq5(nums):
    _, _, dp, angle = _single_errors(_with_only(nums, 4))
    return (float(np.linalg.norm(dp)), angle)


def _e06_file(_):
    fk = _fk()
    q, dq = np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG)
    return _rotation_angle_deg(fk(q)[:3, :3], fk(q, dq=dq, dl=np.array(PAPER_DL_MM))[:3, :3])


def _e07_y6(_):
    return _fk()(np.deg2rad(PAPER_POSE_DEG))[:3, 1]


def _e07_dq2(_):
    return float(1.0 / _jp_edge(PAPER_POSE_DEG)[2, 1])


def _e07_c(_):
    fk = _fk()
    q = np.deg2rad(PAPER_POSE_DEG)
    dq, dl = 0.1 * np.deg2rad(PAPER_DQ_DEG), 0.1 * np.array(PAPER_DL_MM)
    exact = fk(q, dq=dq, dl=dl)[:3, 3] - fk(q)[:3, 3]
    J = _jp_edge(PAPER_POSE_DEG)
    linear = J @ np.concatenate([np.rad2deg(dq), dl])
    return float(np.linalg.norm(exact - linear) / 0.1**2)


def _e07_dl0(_):
    return _jp_edge(PAPER_POSE_DEG)[:, SCHEME.n_joints]


def _e08_rms(_):
    J = _jp_edge(PAPER_POSE_DEG)
    sigma = 0.1 / np.sqrt(3)
    return float(np.sqrt(np.sum(sigma**2 * np.sum(J[:, 5:] ** 2, axis=0))))


def _e08_tq(_):
    J = _jp_edge(PAPER_POSE_DEG)
    length_part = np.sum((0.05 / np.sqrt(3)) ** 2 * np.sum(J[:, 5:] ** 2, axis=0))
    return float(np.sqrt((0.2**2 - length_part) * 3 / np.sum(J[:, :5] ** 2)))


def _e08_halve_dq1(_):
    J = _jp_edge(PAPER_POSE_DEG)
    t = np.full(10, 0.1)
    t[0] = 0.05
    return float(np.sqrt(np.sum((t / np.sqrt(3)) ** 2 * np.sum(J**2, axis=0))))


def _e09_chord(nums):
    return float(np.linalg.norm(_single_errors(_with_only(nums, 0))[2]))


def _e09_most(nums):
    per_degree = [np.linalg.norm(_single_errors(_with_only(nums, k))[2]) / abs(nums["dq_deg"][k])
                  for k in range(5)]
    return str(SCHEME.dq[int(np.argmax(per_degree))])


def _e09_on_axis(nums):
    """A verifier: q2 (degrees) at which the joint error dq1 alone moves the tool < 0.01 mm."""
    def verify(answer):
        value, why = checks.real_scalar(answer)
        if why:
            return why
        q = list(nums["q_deg"])
        q[1] = value
        moved = _e09_chord({**nums, "q_deg": tuple(q)})
        return "" if moved < 0.01 else f"dq1 alone moves the tool point by {moved:.3g} mm there"
    return verify


EXERCISES: dict[str, Exercise] = {
    "00-deg": Exercise("00", "-15 degrees in radians", "symbolic", _e00_deg,
                       "pass a sympy Integer or Rational to deg"),
    "00-frame-of-T03": Exercise("00", "T_0_3 expresses frame {3} in frame {0}", "equal",
                                lambda _: int("T_0_3".split("_")[1]),
                                "read T_a_b as 'frame b, seen from frame a'"),
    "00-delta-sign": Exercise("00", "nominal minus real", "close",
                              lambda _: 0.0 - (0.0 + 3.0), "Delta T is nominal minus real"),
    "01-roty30": Exercise("01", "roty(30 deg), exactly", "symbolic", _e01_roty30,
                          "deg() is exact only for a sympy number, e.g. sp.Integer(30)"),
    "01-angle-z-xprime": Exercise("01", "angle between z and x' for a rotation about y",
                                  "symbolic", _e01_angle,
                                  "x' turns from x towards -z when q > 0; compare cos of it with "
                                  "-sin q"),
    "01-rx-product": Exercise("01", "Rx(a) Rx(b) = Rx(a + b)", "function", _e01_product,
                              "return the simplified product A @ B"),
    "02-origin-in-2": Exercise("02", "O_0 seen from {2}", "close", _e02_origin,
                               "you need the pose of {0} in {2}: invert T_0_2"),
    "02-inverse": Exercise("02", "T_2_1", "function", _e02_inverse,
                           "[R^T, -R^T p; 0 0 0 1] with R, p read from T (no np.linalg.inv)"),
    "02-fanuc-O2": Exercise("02", "O_2 of the FANUC in {0}", "symbolic", _e02_O2,
                            "multiply T_0_1 @ T_1_2 and take the last column's first 3 rows"),
    "03-O6-at-zero": Exercise("03", "O_6 with all joints at 0", "close", _e03_O6,
                              "at zero, l1, l3 and l4 lie along y; l0 and l2 along z"),
    "03-parallel-joints": Exercise("03", "the joints with parallel axes", "equal",
                                   _e03_parallel,
                                   "look at the 'rotation' column of the scheme table"),
    "03-same-origin": Exercise("03", "the frames that share their origin", "equal", _e03_same,
                               "which link of the scheme has the origin (0, 0, 0)?"),
    "04-wrist": Exercise("04", "the wrist point at the program pose", "close", _e04_wrist,
                         "take the position column T[:3, 3] of frame 4", 1e-6, True),
    "04-p6-at-zero": Exercise("04", "the tool point with all joints at zero", "symbolic",
                              _e04_p6, "the offsets along y are l1, l3, l4; along z, l0 and l2"),
    "04-sin-slip": Exercise("04", "the printed matrices with 'sin('", "equal", _e04_sin,
                            "call listing.slips(name) for each name of listing.NAMES"),
    "05-height-symbols": Exercise("05", "the symbols of the tool's height", "equal",
                                  _e05_height, "look at .free_symbols of the entry [2, 3]"),
    "05-dl2-height": Exercise("05", "the height change due to dl2", "symbolic", _e05_dl2,
                              "link 2 is tilted by q2 from the vertical"),
    "05-errors-in-p6": Exercise("05", "the errors that move the tool point", "equal",
                                _e05_errors, "all but one: see section 4"),
    "06-joints-only": Exercise("06", "the position error with joint errors only (mm)", "close",
                               _e06_joints, "pass dl = np.zeros(5) and take .position_error_mm",
                               1e-6, True),
    "06-dq5-alone": Exercise("06", "position and orientation error for dq5 alone", "close",
                             _e06_dq5, "the tool point lies on the axis of joint 5", 1e-9, True),
    "06-angle-from-file": Exercise("06", "the orientation error read from the file", "close",
                                   _e06_file, "the key is 'orientation_error_deg', then 'angle'",
                                   1e-9),
    "07-y6": Exercise("07", "the tool axis y6 equals the dl4 column of J_p", "close", _e07_y6,
                      "the rotation part of T_0_6 holds the axes of frame 6 as columns"),
    "07-dq2-equivalent": Exercise("07", "the height change of that dq2 is 1 mm", "close",
                                  _e07_dq2, "the z row of the dq2 column is mm per degree"),
    "07-residual-c": Exercise("07", "c, the residual at t = 0.1 divided by 0.1**2", "close",
                              _e07_c, "the norm of exact minus linear at 0.1 * e_paper, "
                              "divided by 0.01", 1e-7),
    "07-dl0-column": Exercise("07", "the column of dl0 in J_p", "close", _e07_dl0,
                              "the first link only shifts everything above it along z0"),
    "08-rms-lengths": Exercise("08", "the linear rms for length tolerances alone", "close",
                               _e08_rms, "sigma = t / sqrt(3) for a uniform band, and |J_p,k| = 1"),
    "08-joint-tolerance": Exercise("08", "the linear rms position error with that joint "
                                   "tolerance", "close", _e08_tq,
                                   "0.2**2 = (length part) + t_q**2 / 3 * sum of |J_p,k|**2 over "
                                   "the 5 joint columns of Jp (mm per degree); solve for t_q"),
    "08-halve-dq1": Exercise("08", "the linear rms with the dq1 band halved", "close",
                             _e08_halve_dq1, "sigma_k = t_k / sqrt(3); only the dq1 term changes, "
                             "to a quarter"),
    "09-dq1-chord": Exercise("09", "the displacement caused by dq1 alone", "close", _e09_chord,
                             "r is the distance of the tool point from the z0 axis: hypot(x, y)",
                             1e-6, True),
    "09-most-sensitive": Exercise("09", "the most sensitive joint per degree", "equal",
                                  _e09_most, "compute |dp| / dq for each joint; the biggest "
                                  "lever arm wins", per_student=True),
    "09-on-axis": Exercise("09", "dq1 alone moves the tool point by less than 0.01 mm", "verify",
                           _e09_on_axis, "the nominal tool point must lie on z0: x = y = 0 (two "
                           "such q2 exist)", per_student=True),
    "10-fewest-poses": Exercise("10", "the fewest poses from positions", "equal",
                                late.fewest_poses,
                                "3 N must be larger than the number of unknowns, 10"),
    "10-dl2-half": Exercise("10", "the estimate of dl2 from 20 poses", "close", late.dl2_half,
                            "cal.identify(SCHEME, measurements).estimate lists the ten errors in "
                            "the order dq1..dq5, dl0..dl4", 1e-6),
    "10-null-direction": Exercise("10", "a unit vector of the null space of J", "function",
                                  late.null_direction,
                                  "np.linalg.svd(J) returns U, s, Vt; the right singular vector "
                                  "of the smallest singular value is the last row of Vt"),
    "11-q1-corrected": Exercise("11", "the corrected command of joint 1", "close",
                                late.q1_corrected,
                                "the real joint turns by q_c + dq: which q_c gives the nominal q?",
                                1e-8),
    "11-uncorrected": Exercise("11", "the position error of the uncorrected command", "close",
                               late.uncorrected,
                               "fk(q, None, DQ, DL) is the real pose and fk(q) the nominal one; "
                               "take the norm of the difference of their last columns"),
    "11-own-command": Exercise("11", "your command puts the real tool on the nominal point",
                               "verify", late.own_command,
                               "start from q - dq, then repeat q_c -= pinv(J) @ (p_real(q_c) - "
                               "p_nom(q)) with J the 3 x 5 Jacobian of p_real at q_c"),
    "12-fanuc-dh": Exercise("12", "the tool point of your DH table at 20 random poses", "verify",
                            late.fanuc_dh,
                            "check q = 0 first: the point must be (0, l1 + l3, l0 + l2). theta "
                            "turns x_i about z_(i-1), alpha turns z_i about x_i"),
    "12-scara-file": Exercise("12", "the SCARA of your file at 20 random poses", "verify",
                              late.scara_file,
                              "four joints, in order: revolute z, revolute z, prismatic z, "
                              "revolute z, then a fixed tool link; each offset is where the next "
                              "joint sits, seen from the frame before"),
    "12-flange-shift": Exercise("12", "the flange's shift for dq1 = 0.01 deg", "close",
                                late.flange_shift,
                                "r = hypot(x, y) of the flange point; 0.01 deg is "
                                "np.deg2rad(0.01) rad; an arc is radius times angle"),
}


#: Exercises worked by hand: derived on paper (or from the kinematic scheme), then entered.
BY_HAND = frozenset({"00-frame-of-T03", "00-delta-sign", "01-angle-z-xprime", "02-fanuc-O2",
                     "03-O6-at-zero", "04-p6-at-zero", "05-dl2-height", "06-dq5-alone",
                     "07-dl0-column", "08-rms-lengths", "09-dq1-chord", "10-fewest-poses",
                     "11-q1-corrected", "12-fanuc-dh"})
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


def expected(exercise: str, seed: int | None | str = "auto"):
    """The expected value (or, for a "function"/"verify" exercise, its trials/verifier)."""
    return EXERCISES[exercise].expected(parameters(exercise, seed))


def run(exercise: str, answer, seed: int | None | str = "auto") -> bool:
    """Check ``answer`` against the key: prints one line, returns the verdict."""
    ex = EXERCISES[exercise]
    value = expected(exercise, seed)
    if ex.kind == "close":
        return checks.check_close(ex.what, answer, value, tol=ex.tol, hint=ex.hint)
    if ex.kind == "symbolic":
        return checks.check_symbolic(ex.what, answer, value, hint=ex.hint)
    if ex.kind == "equal":
        return checks.check_equal(ex.what, answer, value, hint=ex.hint)
    if ex.kind == "function":
        forbid = exercise == "02-inverse"
        return checks.check_function(ex.what, answer, value, hint=ex.hint, forbid_inverse=forbid)
    return checks.check_verify(ex.what, answer, value, hint=ex.hint)
