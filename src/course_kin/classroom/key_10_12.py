"""The answer key's computations for notebooks 10 (calibration), 11 (compensation) and 12 (your
own robot). Private: :mod:`course_kin.classroom.key` is the one registry; these are its helpers.

Each helper takes the student's numbers (unused here: these exercises are the same for all) and
returns the expected value, or for a "function" exercise its trials, for a "verify" one its
verifier (``""`` for a right answer, else the reason).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from course_kin.classroom import answers as checks
from course_kin.robots.fanuc_lr_mate_100ib import (
    PAPER_DL_MM,
    PAPER_DQ_DEG,
    PAPER_POSE_DEG,
    SCHEME,
)

#: Notebook 10's seed: the hidden errors and the campaign of 40 poses come from it.
SEED_10 = 10
#: Notebook 11's pose for the uncorrected error, and the one the student compensates.
POSE_11_DEG = (0.0, 30.0, 45.0, -30.0, 0.0)
COMMAND_11_DEG = (20.0, 40.0, 30.0, -50.0, 60.0)
#: Notebook 12's working pose of the LR Mate 200iD.
WORK_12_DEG = (30.0, 20.0, -10.0, 0.0, -60.0, 0.0)
SCARA_LENGTHS = {"h": 400.0, "a1": 325.0, "a2": 225.0, "t": 100.0}


def _kind_reason(answer, types, wanted: str) -> str:
    if answer is None:
        return "no answer yet (the value is None)"
    if not isinstance(answer, types) or isinstance(answer, bool):
        return f"expected {wanted}, got {checks.kind_of(answer)}"
    return ""


# -- 10 · calibration -------------------------------------------------------------------------

def fewest_poses(_):
    from course_kin.analysis.calibration import minimum_poses
    return minimum_poses(SCHEME, orientation=False)


@cache
def _campaign_10():
    """Notebook 10's campaign: the hidden errors drawn from its seed, 40 poses, 0.01 mm/deg."""
    from course_kin.analysis.calibration.design import simulate
    rng = np.random.default_rng(SEED_10)
    dq = np.deg2rad(rng.uniform(-0.5, 0.5, 5))
    dl = rng.uniform(-0.8, 0.8, 5)
    return simulate(SCHEME, dq, dl, poses=40, noise_mm=0.01, noise_deg=0.01, orientation=True,
                    seed=SEED_10)


def dl2_half(_):
    from course_kin.analysis.calibration import identify
    from course_kin.analysis.calibration.campaigns import Measurements
    half = _campaign_10().subset(slice(0, 20))
    result = identify(SCHEME, Measurements(half.q, half.position))
    return float(result.estimate_deg[list(result.parameters).index("dl2")])


def null_direction(_):
    """Trials for ``null_direction(J)``: FANUC position Jacobians and random rank-deficient
    matrices; the result must be a unit vector that J sends to zero."""
    from course_kin.analysis.calibration import error_jacobian
    rng = np.random.default_rng()
    matrices = []
    for n in (4, 15):
        J = error_jacobian(SCHEME, rng.uniform(-np.pi, np.pi, (n, 5)))[:, :3]
        matrices.append(J.reshape(-1, J.shape[-1]))
    for rows, cols in ((9, 4), (20, 7)):
        A = rng.normal(size=(rows, cols))
        A[:, -1] = A[:, :-1] @ rng.normal(size=cols - 1)     # one dependent column
        matrices.append(A[:, rng.permutation(cols)])

    def verify(J):
        def check(result):
            reason = checks.close_difference(result, (J.shape[1],))
            if reason:
                return reason
            v = np.asarray(result, dtype=float)
            if abs(np.linalg.norm(v) - 1) > 1e-9:
                return f"the vector's length is {np.linalg.norm(v):.6g}, expected 1"
            moved = np.linalg.norm(J @ v) / np.linalg.norm(J, 2)
            if moved > 1e-9:
                return f"J v is not zero (|J v| / |J| = {moved:.3g})"
            return ""
        return check
    return [((J.copy(),), verify(J)) for J in matrices]


# -- 11 · compensation ------------------------------------------------------------------------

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


# -- 12 · your own robot ----------------------------------------------------------------------

def _shipped(name: str):
    from course_kin.model.robot_files import load_robot, robot_file
    return load_robot(robot_file(name))


def fanuc_dh(_):
    """A verifier: a standard DH table whose last frame ends at the 100iB's O_4 for any q1..q3."""
    from course_kin.model.chain import chain_numeric
    from course_kin.model.dh import dh_scheme
    paper = _shipped("fanuc_lr_mate_100ib")
    lengths = dict(zip(paper.lengths, paper.nominal_lengths, strict=True))
    rng = np.random.default_rng()
    q = np.vstack([np.zeros(3), rng.uniform(-np.pi, np.pi, (19, 3))])
    want = [chain_numeric(paper, [*qi, 0.0, 0.0])[3][:3, 3] for qi in q]

    def verify(rows):
        reason = _kind_reason(rows, list | tuple, "a list of rows (joint, theta_deg, d, a, "
                              "alpha_deg)")
        if reason:
            return reason
        try:
            scheme = dh_scheme("your table", lengths, rows)
        except (TypeError, ValueError) as exc:
            return f"the table cannot be used: {str(exc)[:120]}"
        if scheme.n_joints != 3:
            return f"the table has {scheme.n_joints} joints, expected 3"
        for qi, p in zip(q, want, strict=True):
            got = chain_numeric(scheme, qi)[-1][:3, 3]
            off = float(np.linalg.norm(got - p))
            if off > 1e-6:
                at = "at q = 0" if not qi.any() else "at a random pose"
                return f"{at} your last frame is {off:.4g} mm from O_4"
        return ""
    return verify


def scara_file(_):
    """A verifier: the TOML text of a SCARA whose tool poses match the reference's."""
    from course_kin.model.dh import dh_scheme
    from course_kin.model.robot_files import read_robot
    from course_kin.numeric.pose import pose_function
    reference = dh_scheme("SCARA", SCARA_LENGTHS,
                          [("revolute", 0, "h", "a1", 0), ("revolute", 0, 0, "a2", 0),
                           ("prismatic", 0, 0, 0, 0), ("revolute", 0, "-t", 0, 0)])
    q = np.random.default_rng().uniform(-1, 1, (20, 4)) * [np.pi, np.pi, 150, np.pi]
    want = pose_function(reference)(q)

    def verify(text):
        reason = _kind_reason(text, str, "the file's text (a string)")
        if reason:
            return reason
        try:
            scheme = read_robot(text, "your file")
        except (TypeError, ValueError) as exc:
            return f"the file cannot be used: {str(exc)[:160]}"
        if scheme.n_joints != 4:
            return f"the file describes {scheme.n_joints} joints, expected 4"
        if tuple(scheme.lengths) != tuple(SCARA_LENGTHS):
            got = ", ".join(scheme.lengths)
            return f"expected the lengths h, a1, a2, t in that order, got {got}"
        if not np.allclose(scheme.nominal_lengths, list(SCARA_LENGTHS.values())):
            return "the nominal lengths are not the statement's"
        got = pose_function(scheme)(q)
        off = float(np.max(np.linalg.norm(got[:, :3, 3] - want[:, :3, 3], axis=1)))
        if off > 1e-9:
            return f"at random poses your tool point is up to {off:.4g} mm from the SCARA's"
        if np.max(np.abs(got[:, :3, :3] - want[:, :3, :3])) > 1e-9:
            return "the tool points agree, but not the tool frame's orientation"
        return ""
    return verify


def flange_shift(_):
    from course_kin.analysis import sensitivity
    arm = _shipped("fanuc_lr_mate_200id")
    ranking = sensitivity.ranking_per_deg(arm, np.deg2rad(WORK_12_DEG))
    return 0.01 * next(r["position"] for r in ranking if r["name"] == "dq1")
