"""The answer key's computations for notebooks 00-09: each expected value from the package.

Each ``eNN_name(nums)`` takes the student's numbers
(:func:`course_kin.classroom.key.student_numbers`)
and returns the expected answer, or for a "function"/"verify" exercise the trials or the verifier;
the table that names them is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

from course_kin.classroom import answers as checks
from course_kin.classroom import symbolic_answers
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

# -- the package's computations the key relies on ------------------------------------------------

def _fk(frame: int | None = None):
    from course_kin.numeric.pose import pose_function
    return pose_function(SCHEME, frame=frame)


def _jp_edge(q_deg) -> np.ndarray:
    """J_p at ``q_deg`` in mm per degree (joint columns) and mm per mm (length columns)."""
    from course_kin.analysis.sensitivity import error_jacobians_per_deg

    return error_jacobians_per_deg(SCHEME, np.deg2rad(q_deg))[0]


def _rotation_angle_deg(Ra, Rb) -> float:
    """The angle (degrees) of the rotation from ``Ra`` to ``Rb`` (measures' SO(3) angle)."""
    from course_kin.numeric.pose_error import rotation_angle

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
    from course_kin.model.perturbation import derive
    return derive(SCHEME, errors=errors)


def _listing():
    from course_kin.teaching import paper_listing

    return paper_listing


def e00_deg(_):
    import sympy
    return sympy.pi * sympy.Rational(int(PAPER_POSE_DEG[3]), 180)


def e01_roty30(_):
    import sympy

    from course_kin.model.rotations import roty
    return roty(sympy.pi / 6)


def e01_angle(_):
    import sympy

    from course_kin.model.rotations import direction_angles
    return direction_angles("y", sympy.Symbol("q", real=True))[2, 0]


def e01_product(_):
    """Trials for a ``product(A, B)`` of two rotations about x: fresh symbols and exact angles."""
    import sympy

    from course_kin.model.rotations import rotx
    u, v = sympy.symbols("u v", real=True)
    pairs = [(u, v), (sympy.pi / 7, sympy.pi / 5), (u, -2 * u)]

    def verify(a, b):
        return lambda result: symbolic_answers.symbolic_difference(result, rotx(a + b))
    return [((rotx(a), rotx(b)), verify(a, b)) for a, b in pairs]


def e02_T_0_2():
    from course_kin.model.rotations import deg, rotx, rotz
    from course_kin.model.transforms import situation
    T_0_1 = situation(rotz(deg(90.0)), [100.0, 50.0, 0.0])
    T_1_2 = situation(rotx(deg(45.0)), [0.0, 80.0, 40.0])
    return T_0_1 @ T_1_2


def e02_origin(_):
    T = e02_T_0_2()
    R, p = T[:3, :3], T[:3, 3]
    return -R.T @ p


def e02_inverse(_):
    """Trials for ``invert(T)``: random situation matrices; np.linalg.inv and solve forbidden."""
    from course_kin.model.transforms import situation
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


def e02_O2(_):
    return _derive(False)[1][:3, 3]


def e03_O6(_):
    return _fk()(np.zeros(SCHEME.n_joints))[:3, 3]


def e03_parallel(_):
    return {link.joint for link in SCHEME.links if link.axis == "x"}


def e03_same(_):
    return next((i - 1, i) for i, link in enumerate(SCHEME.links, start=1)
                if link.offset == (0, 0, 0))


def e04_wrist(nums):
    return _fk(4)(np.deg2rad(nums["q_deg"]))[:3, 3]


def e04_p6(_):
    return _derive(False)[5][:3, 3].xreplace({q: 0 for q in SCHEME.q})


def e04_sin(_):
    listing = _listing()
    return {name for name in listing.NAMES if ("sin(", "s(") in listing.slips(name)}


def e05_height(_):
    return set(_derive(True)[5][2, 3].free_symbols)


def e05_dl2(_):
    import sympy
    real, nominal = _derive(True)[5], _derive(False)[5]
    dl2 = SCHEME.dl[2]
    return sympy.expand(real[2, 3].xreplace({s: 0 for s in SCHEME.error_parameters if s != dl2})
        - nominal[2, 3])


def e05_errors(_):
    return set(_derive(True)[5][:3, 3].free_symbols) & set(SCHEME.error_parameters)


def e06_joints(nums):
    return float(np.linalg.norm(_single_errors(nums)[2]))


def e06_dq5(nums):
    _, _, dp, angle = _single_errors(_with_only(nums, 4))
    return (float(np.linalg.norm(dp)), angle)


def e06_file(_):
    fk = _fk()
    q, dq = np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG)
    return _rotation_angle_deg(fk(q)[:3, :3], fk(q, dq=dq, dl=np.array(PAPER_DL_MM))[:3, :3])


#: The pose (deg) of notebook 07's Exercise 1, away from the paper's (whose J_p is printed above
#: the exercise, with the answer in its dl4 row).
Y6_POSE_DEG = (30.0, -40.0, 60.0, 20.0, 45.0)


def e07_y6(_):
    return _fk()(np.deg2rad(Y6_POSE_DEG))[:3, 1]


def e07_dq2(_):
    return float(1.0 / _jp_edge(PAPER_POSE_DEG)[2, 1])


def e07_c(_):
    fk = _fk()
    q = np.deg2rad(PAPER_POSE_DEG)
    dq, dl = 0.1 * np.deg2rad(PAPER_DQ_DEG), 0.1 * np.array(PAPER_DL_MM)
    exact = fk(q, dq=dq, dl=dl)[:3, 3] - fk(q)[:3, 3]
    J = _jp_edge(PAPER_POSE_DEG)
    linear = J @ np.concatenate([np.rad2deg(dq), dl])
    return float(np.linalg.norm(exact - linear) / 0.1**2)


def e07_dq3_at_zero(_):
    return _jp_edge(np.zeros(SCHEME.n_joints))[:, 2]


def e08_rms(_):
    J = _jp_edge(PAPER_POSE_DEG)
    sigma = 0.1 / np.sqrt(3)
    return float(np.sqrt(np.sum(sigma**2 * np.sum(J[:, SCHEME.n_joints:] ** 2, axis=0))))


def e08_tq(_):
    J = _jp_edge(PAPER_POSE_DEG)
    n = SCHEME.n_joints
    length_part = np.sum((0.05 / np.sqrt(3)) ** 2 * np.sum(J[:, n:] ** 2, axis=0))
    return float(np.sqrt((0.2**2 - length_part) * 3 / np.sum(J[:, :n] ** 2)))


def e08_halve_dq1(_):
    J = _jp_edge(PAPER_POSE_DEG)
    t = np.full(SCHEME.n_errors, 0.1)
    t[0] = 0.05
    return float(np.sqrt(np.sum((t / np.sqrt(3)) ** 2 * np.sum(J**2, axis=0))))


def e09_chord(nums):
    return float(np.linalg.norm(_single_errors(_with_only(nums, 0))[2]))


def e09_most(nums):
    per_degree = [np.linalg.norm(_single_errors(_with_only(nums, k))[2]) / abs(nums["dq_deg"][k])
                  for k in range(SCHEME.n_joints)]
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
