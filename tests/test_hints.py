"""Answers typed by hand at the precision the statement asks are Correct; an answer close but
not within it hears "close: give more digits"; each typical mistake gets the hint that names it.
The mistakes' values are computed here from what the student would do, not taken from the key."""

import numpy as np
import pytest
import sympy as sp

from course_kin.classroom import key
from course_kin.model.rotations import roty
from course_kin.numeric.pose import pose_function
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

FK = pose_function(SCHEME)
FK4 = pose_function(SCHEME, 4)


def _says(capsys, exercise, answer, seed=None):
    ok = key.run(exercise, answer, seed=seed)
    return ok, capsys.readouterr().out


@pytest.mark.parametrize(("exercise", "typed"), [
    ("08-rms-lengths", 0.1291),               # sqrt(5) * 0.1 / sqrt(3) = 0.129099...
    ("06-angle-from-file", 0.7587),
    ("07-dq2-equivalent", 0.168),
])
def test_hand_answers_at_the_asked_digits_are_correct(capsys, exercise, typed):
    ok, out = _says(capsys, exercise, typed)
    assert ok, out


@pytest.mark.parametrize(("exercise", "typed"), [
    ("08-rms-lengths", 0.129), ("06-angle-from-file", 0.76), ("07-dq2-equivalent", 0.17)])
def test_too_few_digits_are_told_so_never_the_formula_again(capsys, exercise, typed):
    ok, out = _says(capsys, exercise, typed)
    assert not ok and "close: give more digits" in out and "Hint" not in out


def test_08_mistakes(capsys):
    t, k = 0.1, 5
    for answer, words in [(np.sqrt(k) * t, "t / sqrt(3), not t"), (k * t**2 / 3, "variance")]:
        ok, out = _says(capsys, "08-rms-lengths", round(answer, 4))
        assert not ok and words in out, out


def test_06_and_07_mistakes(capsys):
    q, dq, dl = np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
    position = np.linalg.norm(FK(q, dq=dq, dl=dl)[:3, 3] - FK(q)[:3, 3])
    ok, out = _says(capsys, "06-angle-from-file", round(float(position), 4))
    assert not ok and "position error" in out
    ok, out = _says(capsys, "06-angle-from-file", np.deg2rad(0.7587297925798647))
    assert not ok and "radians" in out
    from course_kin.analysis.sensitivity import error_jacobians_per_deg
    per_deg = error_jacobians_per_deg(SCHEME, q)[0][2, 1]          # mm of height per degree
    for answer, words in [(np.deg2rad(1 / per_deg), "radians"), (per_deg, "its inverse"),
                          (-1 / per_deg, "the sign")]:
        ok, out = _says(capsys, "07-dq2-equivalent", float(answer))
        assert not ok and words in out, out


def test_01_thirty_read_as_radians(capsys):
    ok, out = _says(capsys, "01-roty30", roty(sp.Integer(30)))
    assert not ok and "read as radians" in out
    ok, out = _says(capsys, "01-roty30", roty(sp.pi / 6))
    assert ok, out


@pytest.mark.parametrize("seed", [None, 8])
def test_04_wrist_mistakes(capsys, seed):
    q_deg = np.array(key.parameters("04-wrist", seed=seed)["q_deg"])
    ok, out = _says(capsys, "04-wrist", FK4(q_deg)[:3, 3], seed)           # degrees as radians
    assert not ok and "np.deg2rad" in out
    ok, out = _says(capsys, "04-wrist", FK(np.deg2rad(q_deg))[:3, 3], seed)  # the tool point
    assert not ok and "frame 4" in out
    paper = FK4(np.deg2rad(PAPER_POSE_DEG))[:3, 3]
    ok, out = _says(capsys, "04-wrist", paper, seed)
    assert ok == (seed is None), out
    if seed is not None:
        assert "paper's pose" in out


@pytest.mark.parametrize("seed", [None, 8])
def test_06_joints_only_mistakes(capsys, seed):
    nums = key.parameters("06-joints-only", seed=seed)
    q, dq = np.deg2rad(nums["q_deg"]), np.deg2rad(nums["dq_deg"])
    with_lengths = np.linalg.norm(FK(q, dq=dq, dl=np.array(nums["dl_mm"]))[:3, 3] - FK(q)[:3, 3])
    ok, out = _says(capsys, "06-joints-only", float(with_lengths), seed)
    assert not ok and "dl = np.zeros(5)" in out
    q_d, dq_d = np.array(nums["q_deg"]), np.array(nums["dq_deg"])
    as_radians = np.linalg.norm(FK(q_d, dq=dq_d)[:3, 3] - FK(q_d)[:3, 3])
    ok, out = _says(capsys, "06-joints-only", float(as_radians), seed)
    assert not ok and "radians" in out
    if seed is not None:
        qp, dqp = np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG)
        paper = np.linalg.norm(FK(qp, dq=dqp)[:3, 3] - FK(qp)[:3, 3])
        ok, out = _says(capsys, "06-joints-only", float(paper), seed)
        assert not ok and "paper's case" in out


def test_10_orientations_kept(capsys):
    from course_kin.analysis.calibration import identify
    from course_kin.classroom.key.calibration import _campaign_10
    half = _campaign_10().subset(slice(0, 20))
    kept = identify(SCHEME, half)                          # the orientations left in
    value = float(kept.estimate_deg[list(kept.parameters).index("dl2")])
    ok, out = _says(capsys, "10-dl2-half", value)
    assert not ok and "kept the orientations" in out


# -- 01-rx-product: right and simplified, right but not simplified, wrong -----------------------

U, V = sp.symbols("u v", real=True)


def _typed(c, s):
    """A rotation about x typed by hand from its cosine and sine."""
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


#: What a student types for each trial of the check (Rx(u) Rx(v), Rx(pi/7) Rx(pi/11),
#: Rx(u) Rx(-2u)), from the addition formulas: one cosine or sine of the summed angle.
BY_HAND = [_typed(sp.cos(V + U), sp.sin(U + V)),
           _typed(sp.cos(18 * sp.pi / 77), sp.sin(18 * sp.pi / 77)),
           _typed(sp.cos(-U), sp.sin(-U))]


def _product_verdict(capsys, function):
    return _says(capsys, "01-rx-product", function)


def test_01_product_by_hand_is_correct(capsys):
    trials = key.expected("01-rx-product")
    assert [verify(typed) for (_, verify), typed in zip(trials, BY_HAND, strict=True)] == [""] * 3
    answers = iter(BY_HAND)
    ok, out = _product_verdict(capsys, lambda A, B: next(answers))
    assert ok, out
    ok, out = _product_verdict(capsys, lambda A, B: sp.simplify(A @ B))    # the reference
    assert ok, out
    ok, out = _product_verdict(capsys, lambda A, B: sp.trigsimp(B @ A))
    assert ok, out


def test_01_product_right_but_not_simplified(capsys):
    for unsimplified in (lambda A, B: A @ B,
                         lambda A, B: _typed(A[1, 1] * B[1, 1] - A[2, 1] * B[2, 1],
                                             A[2, 1] * B[1, 1] + A[1, 1] * B[2, 1])):
        ok, out = _product_verdict(capsys, unsimplified)
        assert not ok and "right, but not simplified" in out and "sp.simplify" in out, out
    half = lambda A, B: _typed(sp.cos(sp.atan2(A[2, 1], A[1, 1]) + sp.atan2(B[2, 1], B[1, 1])),  # noqa: E731
                               (A @ B)[2, 1].simplify())
    ok, out = _product_verdict(capsys, half)
    assert not ok and "right, but not simplified: entry [1, 1]" in out, out


def test_01_product_wrong(capsys):
    ok, out = _product_verdict(capsys, lambda A, B: sp.simplify(A @ B.T))    # Rx(a - b)
    assert not ok and "transposed" in out, out
    ok, out = _product_verdict(capsys, lambda A, B: sp.simplify(A @ B).T)    # Rx(-(a + b))
    assert not ok and "not 0 at random values" in out, out


@pytest.mark.parametrize("answer", [None, "A @ B", [1, 2], lambda A, B: None,
                                    lambda A, B: "A @ B", lambda A, B: [1, 0, 0],
                                    lambda A, B: [[1, 0], [0, 1]], lambda A, B: np.eye(3),
                                    lambda A: A])
def test_01_product_odd_input_is_not_yet(capsys, answer):
    ok, out = _product_verdict(capsys, answer)
    assert not ok and out.startswith("Not yet: ") and out.count("\n") == 1, out


# -- 09-most-sensitive: each student's own ranking -----------------------------------------------

def _lever_ranking(seed, h=1e-7):
    """The joints ranked by mm per degree at the seed's pose, from finite differences of the
    nominal pose function (a joint error dq_k moves the tool as q_k + dq_k would)."""
    q = np.deg2rad(key.student_numbers(seed)["q_deg"])
    p0 = FK(q)[:3, 3]
    per_degree = [np.linalg.norm(FK(q + h * np.eye(5)[k])[:3, 3] - p0) / h * np.pi / 180
                  for k in range(5)]
    return [f"dq{k + 1}" for k in np.argsort(per_degree)[::-1]], per_degree


def test_09_ranking_is_each_students_own():
    rankings = set()
    for seed in range(30):
        ranking, _ = _lever_ranking(seed)
        assert key.run("09-most-sensitive", ranking, seed=seed) is True, seed
        rankings.add(tuple(ranking))
    assert len(rankings) >= 3, rankings


def test_09_ranking_mistakes(capsys):
    seed = 4                                     # its order of |dp| differs from its ranking
    ranking, per_degree = _lever_ranking(seed)
    ok, out = _says(capsys, "09-most-sensitive", ranking, seed)
    assert ok, out
    ok, out = _says(capsys, "09-most-sensitive", ranking[::-1], seed)
    assert not ok and "least to most" in out, out
    dq = np.abs(key.student_numbers(seed)["dq_deg"])
    by_dp = [f"dq{k + 1}" for k in np.argsort(np.array(per_degree) * dq)[::-1]]
    assert by_dp != ranking
    ok, out = _says(capsys, "09-most-sensitive", by_dp, seed)
    assert not ok and "divide each |dp| by |dq_k|" in out, out
    paper, _ = _lever_ranking(None)
    assert paper != ranking
    ok, out = _says(capsys, "09-most-sensitive", paper, seed)
    assert not ok and "paper's pose" in out, out
    ok, out = _says(capsys, "09-most-sensitive", paper[0], seed)           # the old answer
    assert not ok and "got one string" in out, out


@pytest.mark.parametrize("answer", [None, "dq2", ["dq1", "dq2"], ["dq1"] * 5, [1, 2, 3, 4, 5],
                                    np.zeros((2, 7)), {"dq1": 1}, ("dq1", None, 3, "x", 2.0),
                                    10**400, 1 + 5j, True, lambda: "dq1"])
def test_09_odd_input_is_not_yet(capsys, answer):
    ok, out = _says(capsys, "09-most-sensitive", answer, 3)
    assert not ok and out.startswith("Not yet: ") and out.count("\n") == 1, out
