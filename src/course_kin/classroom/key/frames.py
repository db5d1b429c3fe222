"""The answer key of notebooks 00-02: conventions, rotation matrices, situation matrices.

Each ``eNN_name(nums)`` takes the student's numbers (:func:`course_kin.classroom.key.students.
student_numbers`) and returns the expected answer, or for a "function" exercise its trials; the
registry that names them is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

import course_kin.classroom.key.fanuc as fanuc
from course_kin.classroom.kernel import answers as checks
from course_kin.classroom.kernel import symbolic_answers
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_POSE_DEG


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
    """Trials for a ``product(A, B)`` of two rotations about x: fresh symbols and exact angles.

    Each result must equal ``rotx(a + b)`` and be simplified
    (:func:`~course_kin.classroom.kernel.symbolic_answers.simplified_difference`). The exact
    angles are pi/7 and pi/11, whose sines and cosines sympy keeps as they are (those of pi/5
    become nested roots, which no simplification folds back into one cosine). A result equal to
    ``rotx(a - b)`` or ``rotx(b - a)`` is told that one matrix was transposed.
    """
    import sympy

    from course_kin.model.rotations import rotx
    u, v = sympy.symbols("u v", real=True)
    pairs = [(u, v), (sympy.pi / 7, sympy.pi / 11), (u, -2 * u)]

    def verify(a, b):
        def reason(result):
            why = symbolic_answers.simplified_difference(result, rotx(a + b))
            if why.startswith("the difference is not 0") and any(
                    not symbolic_answers.symbolic_difference(result, rotx(d))
                    for d in (a - b, b - a)):
                return ("that is Rx(a - b): one of the matrices was transposed (or inverted); "
                        "multiply A @ B as they come")
            return why
        return reason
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


def e02_inverse(nums):
    """Trials for ``invert(T)``: random situation matrices (the short formula is the statement's
    advice: the check judges the result, not the way)."""
    from course_kin.model.transforms import situation
    rng = np.random.default_rng(nums.get("trial_seed"))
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
    """O_2 in {0}: the position column of the FANUC's first two link matrices multiplied, which
    needs no simplification (the entries of ``derive``'s T_0_2, without deriving all six frames:
    0.15 s of CPU in the student's kernel)."""
    import sympy

    from course_kin.model.chain import link_matrices
    T_0_1, T_1_2 = link_matrices(fanuc.SCHEME)[:2]
    return sympy.ImmutableMatrix((T_0_1 @ T_1_2)[:3, 3])
