"""The answer key of notebook 12 (your own robot): verifiers of a DH table and of a robot
file, and the flange's shift; the registry is :data:`course_kin.classroom.key.EXERCISES`.

A verifier returns ``""`` for a right answer, else the reason.
"""

from __future__ import annotations

import numpy as np

from course_kin.classroom.kernel import answers as checks

#: Notebook 12's working pose of the LR Mate 200iD.
WORK_12_DEG = (30.0, 20.0, -10.0, 0.0, -60.0, 0.0)


SCARA_LENGTHS = {"h": 400.0, "a1": 325.0, "a2": 225.0, "t": 100.0}


def _kind_reason(answer, types, wanted: str) -> str:
    if answer is None:
        return "no answer yet (the value is None)"
    if not isinstance(answer, types) or isinstance(answer, bool):
        return f"expected {wanted}, got {checks.kind_of(answer)}"
    return ""


def _shipped(name: str):
    from course_kin.model.robot_files import load_robot, robot_file
    return load_robot(robot_file(name))


def fanuc_dh(nums):
    """A verifier: a standard DH table whose last frame ends at the 100iB's O_4 for any q1..q3."""
    from course_kin.model.chain import chain_numeric
    from course_kin.model.dh import dh_scheme
    paper = _shipped("fanuc_lr_mate_100ib")
    lengths = dict(zip(paper.lengths, paper.nominal_lengths, strict=True))
    rng = np.random.default_rng(nums.get("trial_seed"))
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


def scara_file(nums):
    """A verifier: the TOML text of a SCARA whose tool poses match the reference's."""
    from course_kin.model.dh import dh_scheme
    from course_kin.model.robot_files import read_robot
    from course_kin.numeric.pose import pose_function
    reference = dh_scheme("SCARA", SCARA_LENGTHS,
                          [("revolute", 0, "h", "a1", 0), ("revolute", 0, 0, "a2", 0),
                           ("prismatic", 0, 0, 0, 0), ("revolute", 0, "-t", 0, 0)])
    rng = np.random.default_rng(nums.get("trial_seed"))
    q = rng.uniform(-1, 1, (20, 4)) * [np.pi, np.pi, 150, np.pi]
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
