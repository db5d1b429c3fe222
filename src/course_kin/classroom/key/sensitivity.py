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
#: The joint errors' names, dq1..dq5 (strings: ranking them needs no sympy).
DQ_NAMES = SCHEME.error_names[:SCHEME.n_joints]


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


#: Two joints whose mm per degree differ by less than this fraction may be ranked either way
#: (a Jacobian's lever arm and the exact displacement of a small error differ by about 1e-5).
RANK_TIE = 0.005


def e09_per_degree(nums) -> np.ndarray:
    """mm of tool motion per degree of each joint error alone (|dp| / |dq_k|), at the pose."""
    return np.array([np.linalg.norm(fanuc.single_errors(fanuc.with_only(nums, k))[2])
                     / abs(nums["dq_deg"][k]) for k in range(SCHEME.n_joints)])


def _ranking(values) -> tuple[str, ...]:
    """The joint errors' names, largest value first."""
    return tuple(DQ_NAMES[i] for i in np.argsort(-np.asarray(values), kind="stable"))


def _names_of(answer) -> tuple[tuple[str, ...] | None, str]:
    """The answer as a permutation of dq1..dq5, or the reason it is not one; never raises."""
    names = list(DQ_NAMES)
    want = f"the {len(names)} names {', '.join(names)}, each once, most sensitive first"
    if isinstance(answer, str | bytes):
        return None, f"expected a list of {want}, got one string"
    if isinstance(answer, np.ndarray):
        answer = answer.reshape(-1).tolist() if answer.size <= 100 else None
    if not isinstance(answer, list | tuple) or len(answer) > 100:
        return None, f"expected a list of {want}, got {checks.kind_of(answer)}"
    got = tuple(x.strip() if isinstance(x, str) else getattr(x, "name", None) for x in answer)
    if not all(isinstance(x, str) for x in got):
        return None, f"expected a list of {want}: every item a string like 'dq2'"
    if sorted(got) != sorted(names):
        shown = repr(list(got))
        return None, f"expected {want}; got {shown if len(shown) <= 60 else shown[:57] + '...'}"
    return got, ""


def e09_most(nums):
    """A verifier: the joints ranked by mm of tool motion per degree of error, at the student's
    pose (it changes with the pose, so it is the student's own ranking), largest first.

    Joints within :data:`RANK_TIE` of each other may come in either order. A wrong ranking that
    is the order of |dp| itself (the sizes of the errors mixed in), the paper's pose's ranking,
    or the right one reversed, is told so.
    """
    per_degree = e09_per_degree(nums)
    value = dict(zip(DQ_NAMES, per_degree, strict=True))
    moved = per_degree * np.abs(nums["dq_deg"])
    paper = e09_per_degree({**nums, "q_deg": tuple(PAPER_POSE_DEG)})

    def verify(answer):
        ranking, why = _names_of(answer)
        if why:
            return why
        if all(value[a] >= value[b] * (1 - RANK_TIE)
               for i, a in enumerate(ranking) for b in ranking[i + 1:]):
            return ""
        if ranking == _ranking(moved):
            return ("that is the order of |dp| itself, which mixes in the sizes of your errors: "
                    "divide each |dp| by |dq_k| in degrees first")
        if ranking == _ranking(paper):
            return "that is the ranking at the paper's pose; rank at your pose, q_mine"
        if ranking[::-1] == _ranking(per_degree):
            return "that is the order from least to most sensitive: put the most sensitive first"
        return "not the order of mm per degree at your pose"
    return verify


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
