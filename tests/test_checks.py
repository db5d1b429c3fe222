"""Exercise checks: one line of feedback, a bool, never an exception, within a time cap.

Every exercise of the answer key is fed the reference value (it passes) and a dozen kinds of wrong
answer (each gets "Not yet" or "no answer yet", no exception). The time cap counts CPU time, so
these verdicts are the same on a loaded machine (``/work/shared/tools/under-load -- pytest``);
no test here reads the wall clock.
"""

import json
import re
import threading
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course_kin.classroom import key as exercises
from course_kin.classroom.kernel import answers as checks
from course_kin.classroom.kernel import cpu_cap
from course_kin.classroom.kernel.answers import check_close, check_equal, check_verify
from course_kin.classroom.kernel.check import check_answer
from course_kin.classroom.kernel.function_answers import check_function
from course_kin.classroom.kernel.symbolic_answers import check_symbolic
from course_kin.model.perturbation import derive
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"

q = sp.Symbol("q", real=True)
CHECK = re.compile(r"\bcheck_(answer|close|symbolic|equal|function|verify)\s*\(")


def _line(capsys):
    out = capsys.readouterr().out
    assert out.count("\n") == 1, out
    return out.rstrip("\n")


def test_check_close_correct(capsys):
    assert check_close("the pose", np.eye(4), np.eye(4)) is True
    assert _line(capsys) == "Correct: the pose"
    assert check_close("a number", 1.0 + 1e-12, 1.0) is True
    assert check_close("sympy", sp.Matrix([[sp.pi]]), [[np.pi]]) is True
    assert check_close("loose", 1.001, 1.0, tol=1e-2) is True
    assert check_close("a tuple", (0.0, 0.425), np.array([0.0, 0.425])) is True
    capsys.readouterr()


@pytest.mark.parametrize(
    "answer, expected, detail",
    [
        (None, 1.0, "no answer yet (the value is None)"),
        (np.zeros(3), np.zeros(4), "expected shape (4,), got shape (3,)"),
        (np.zeros(3), 1.0, "expected a single number, got shape (3,)"),
        ([np.nan], [1.0], "the answer contains NaN or infinity"),
        (2.0, 1.0, "largest difference 1 (tolerance 1e-09)"),
        ("abc", 1.0, "got a string"),
        (sp.Matrix([[q]]), [[1.0]], "expected numbers, could not read the answer"),
        (True, 1.0, "True/False are not numbers"),
        ([True, False], [1.0, 0.0], "True/False are not numbers"),
        (10**400, 1.0, "could not read the answer (OverflowError)"),
        ([1 + 5j], [1.0], "complex"),
        (np.array([1 + 5j]), [1.0], "complex"),
        ({1, 2}, [1.0, 2.0], "got a set"),
        ({"a": 1.0}, 1.0, "got a dict"),
    ],
)
def test_check_close_not_yet(capsys, answer, expected, detail):
    assert check_close("x", answer, expected) is False
    line = _line(capsys)
    assert line.startswith("Not yet: x: ") and detail in line


def test_check_close_hint(capsys):
    check_close("x", 2.0, 1.0, hint="look at the sign")
    assert _line(capsys).endswith(". Hint: look at the sign")


def test_a_3000_deep_list_is_refused_quickly(capsys):
    deep = [1.0]
    for _ in range(3000):
        deep = [deep]
    assert check_close("x", deep, 1.0) is False
    assert check_symbolic("x", deep, sp.Matrix([1])) is False
    assert check_equal("x", deep, {1}) is False
    capsys.readouterr()


def test_check_symbolic(capsys):
    assert check_symbolic("identity", sp.sin(q) ** 2 + sp.cos(q) ** 2, 1) is True
    assert _line(capsys) == "Correct: identity"
    assert check_symbolic("matrix", sp.Matrix([sp.cos(2 * q)]),
                          sp.Matrix([sp.cos(q) ** 2 - sp.sin(q) ** 2])) is True
    capsys.readouterr()
    assert check_symbolic("wrong", sp.sin(q), sp.cos(q), hint="h") is False
    assert _line(capsys) == ("Not yet: wrong: the difference is not 0 at random values of the "
                             "symbols. Hint: h")
    assert check_symbolic("none", None, q) is False
    assert "no answer yet" in _line(capsys)
    assert check_symbolic("shapes", sp.Matrix([1, 2]), sp.Matrix([1, 2, 3])) is False
    assert "expected shape (3, 1), got shape (2, 1)" in _line(capsys)


def test_symbols_without_real_true_pass_by_name(capsys):
    l1 = sp.Symbol("l1")     # made with sympy.symbols, no assumptions
    q1 = sp.Symbol("q1")
    assert check_symbolic("x", l1 * sp.cos(q1), SCHEME.l[1] * sp.cos(SCHEME.q[0])) is True
    capsys.readouterr()


def test_strings_are_never_evaluated(capsys, tmp_path):
    marker = tmp_path / "ran"
    attack = f"__import__('pathlib').Path({str(marker)!r}).touch() or -pi/12"
    assert check_symbolic("x", attack, -sp.pi / 12) is False
    assert check_symbolic("x", "l1*cos(q1)", SCHEME.l[1] * sp.cos(SCHEME.q[0])) is False
    assert check_close("x", attack, 1.0) is False
    assert check_equal("x", attack, 0) is False
    assert not marker.exists()
    assert "text is not evaluated" in capsys.readouterr().out


@pytest.mark.parametrize("slow", [
    pytest.param(lambda: sp.Pow(9, sp.Pow(9, 9, evaluate=False), evaluate=False), id="9**9**9"),
    pytest.param(lambda: sp.factorial(10**7, evaluate=False), id="factorial(10**7)"),
    pytest.param(lambda: sp.Integer(7) ** 30000, id="a 25000-digit integer"),
])
def test_huge_expressions_get_not_yet_quickly(capsys, slow):
    assert check_symbolic("x", slow(), -sp.pi / 12) is False
    assert check_close("x", slow(), 1.0) is False
    assert capsys.readouterr().out.count("Not yet") == 2


@pytest.mark.slow
def test_a_realistic_wrong_matrix_is_refused_within_the_cap(capsys):
    """0_6T with errors against 0_6T without (38 s with simplify): refused at random points."""
    assert check_symbolic("T", derive(SCHEME, errors=True)[-1], derive(SCHEME, errors=False)[-1]
                          ) is False
    assert check_symbolic("p", derive(SCHEME, errors=True)[-1][:3, 3],
                          derive(SCHEME, errors=False)[-1][:3, 3]) is False
    capsys.readouterr()


def test_check_equal(capsys):
    assert check_equal("axis", "z", "z") is True
    assert _line(capsys) == "Correct: axis"
    assert check_equal("count", 5, 6, hint="count the joints") is False
    assert _line(capsys) == "Not yet: count: got 5. Hint: count the joints"
    assert check_equal("set", {q}, {q}) is True
    assert check_equal("none", None, 1) is False
    capsys.readouterr()


def test_check_equal_accepts_equivalent_forms_and_refuses_bools(capsys):
    assert check_equal("set as list", [4, 3, 2], {2, 3, 4}) is True
    assert check_equal("set as array", np.array([2, 3, 4]), {2, 3, 4}) is True
    assert check_equal("tuple as array", np.array([4, 5]), (4, 5)) is True
    assert check_equal("tuple as list", [4, 5], (4, 5)) is True
    assert check_equal("symbols by name", [sp.Symbol("q2"), sp.Symbol("l0")],
                       {SCHEME.q[1], SCHEME.l[0]}) is True
    capsys.readouterr()
    assert check_equal("bool", False, 0) is False
    assert "True/False are not numbers" in _line(capsys)
    assert check_equal("tuple order", (5, 4), (4, 5)) is False
    assert check_equal("set missing", [2, 3], {2, 3, 4}) is False
    assert check_equal("set repeated", [2, 3, 3], {2, 3, 4}) is False
    capsys.readouterr()


def test_check_function(capsys):
    def verify(r):
        return "" if r == 6 else "not 6"
    assert check_function("f", lambda x: 2 * x, [((3,), verify)]) is True
    capsys.readouterr()
    assert check_function("f", lambda x: 1 / 0, [((3,), verify)]) is False
    assert "raised ZeroDivisionError" in _line(capsys)


@pytest.fixture
def spin():
    """A function that computes (pure Python) until the test ends, whatever its arguments."""
    stop = threading.Event()

    def spinning(*_args):
        x = 0
        while not stop.is_set():
            x += 1
        return x
    yield spinning
    stop.set()


def test_a_function_that_computes_too_long_is_undecided_not_wrong(capsys, spin, monkeypatch):
    """The spinner never returns, so a cap of 0.2 s proves what the course's 3 s would (and each
    spinner, left running until the test ends, made the 3 s cost 9 s of CPU)."""
    assert checks.TIME_CAP == 3.0
    assert str(cpu_cap.CheckTimeout(checks.TIME_CAP)) == "could not decide within 3 s of CPU time"
    monkeypatch.setattr(checks, "TIME_CAP", 0.2)
    assert check_function("f", spin, [((3,), lambda r: "")]) is False
    line = _line(capsys)
    assert line.startswith("Undecided: f: could not decide within 0.2 s of CPU time"), line
    assert "Not yet" not in line
    assert check_verify("v", 1.0, spin) is False
    assert _line(capsys).startswith("Undecided: v: could not decide within 0.2 s of CPU time")


def test_the_cap_counts_cpu_time_not_the_wall_clock():
    """A job that waits 0.5 s (no CPU) is well within a 0.05 s CPU cap; a job that computes is
    stopped by the same cap; a job that only waits is given up after IDLE_CAP."""
    pause = threading.Event()
    assert cpu_cap.run_capped(lambda: pause.wait(0.5) or "done", 0.05) == "done"
    stop = threading.Event()

    def compute():
        while not stop.is_set():
            sum(range(1000))
    try:
        with pytest.raises(cpu_cap.CheckTimeout, match="within 0.05 s of CPU time"):
            cpu_cap.run_capped(compute, 0.05)
    finally:
        stop.set()


def test_a_function_that_waits_forever_is_given_up(capsys, monkeypatch):
    monkeypatch.setattr(cpu_cap, "IDLE_CAP", 0.3)
    never = threading.Event()
    assert check_function("f", lambda x: never.wait(), [((3,), lambda r: "")]) is False
    assert _line(capsys).startswith("Undecided: f: waited 0.3 s without computing")
    assert check_verify("v", 1.0, lambda a: never.wait()) is False
    assert _line(capsys).startswith("Undecided: v: waited 0.3 s without computing")


def test_the_inverse_exercise_judges_the_result_not_the_way(capsys, spin, monkeypatch):
    """The short formula is the statement's advice: a check cannot hold a rule about how an
    answer is computed (scipy.linalg.inv, lstsq... are always in reach), so it judges what the
    function returns, and numpy is never patched."""
    import scipy.linalg

    def short(T):
        R, p = T[:3, :3], T[:3, 3]
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = R.T, -R.T @ p
        return out
    inv_before = np.linalg.inv
    for function in (short, np.linalg.inv, scipy.linalg.inv):
        assert check_answer("02-inverse", function) is True
    assert check_answer("02-inverse", lambda T: T.T) is False          # not the inverse
    assert "not the identity" in capsys.readouterr().out
    monkeypatch.setattr(checks, "TIME_CAP", 0.2)     # the spinner never returns: 0.2 s proves it
    assert check_answer("02-inverse", spin) is False
    assert "Undecided: T_2_1: could not decide within 0.2 s" in capsys.readouterr().out
    assert np.linalg.inv is inv_before
    nb = json.loads((NOTEBOOKS / "02_situation_matrices.ipynb").read_text(encoding="utf-8"))
    statement = next("".join(c["source"]) for c in nb["cells"]
                     if "**Exercise 2.**" in "".join(c["source"]))
    assert "judges what it returns, not how" in statement


def test_the_rotation_product_exercise_refuses_the_shortcut(capsys):
    from course_kin.model.rotations import rotx
    a, b = sp.symbols("a b", real=True)
    assert check_answer("01-rx-product", lambda A, B: sp.simplify(A @ B)) is True
    assert check_answer("01-rx-product", lambda A, B: rotx(a + b)) is False
    capsys.readouterr()


def test_the_method_exercises_of_10_to_12_refuse_the_usual_slips(capsys):
    """A wrong singular vector, the uncompensated q - dq, a DH table with a wrong offset and a
    SCARA whose tool points up: each gets "Not yet" with the reason, from an independent slip."""
    from paper_numbers import PAPER_DQ_DEG
    slips = {
        "10-null-direction": lambda J: np.linalg.svd(J)[2][0],
        "11-own-command": np.array([20.0, 40.0, 30.0, -50.0, 60.0]) - np.array(PAPER_DQ_DEG),
        "12-fanuc-dh": [("revolute", 90, "l0", "l1", 90), ("revolute", 90, 0, "l2", 0),
                        ("revolute", 90, 0, "l3", 0)],
        "12-scara-file": SCARA_TOML.replace('"-t"', '"t"'),
    }
    reasons = {"10-null-direction": "J v is not zero", "11-own-command": "mm from the nominal",
               "12-fanuc-dh": "at q = 0 your last frame is", "12-scara-file": "mm from the SCARA"}
    for exercise, answer in slips.items():
        assert check_answer(exercise, answer) is False, exercise
        assert reasons[exercise] in _line(capsys), exercise


# -- every exercise of the key ------------------------------------------------------------------

def _slow_symbolic():
    return derive(SCHEME, errors=True)[-1]


def _deep():
    deep = [1]
    for _ in range(3000):
        deep = [deep]
    return deep


WRONG = {
    "None": lambda: None,
    "wrong type (dict)": lambda: {"answer": 1},
    "wrong shape": lambda: np.zeros((2, 7)),
    "negative": lambda: -12345.678,
    "bool": lambda: True,
    "string": lambda: "__import__('os').getcwd()",
    "nested list": lambda: [[[1, 2], [3]], [[4]]],
    "3000-deep list": _deep,
    "complex": lambda: 1 + 5j,
    "10**400": lambda: 10**400,
    "slow symbolic": _slow_symbolic,
    "9**9**9 unevaluated": lambda: sp.Pow(9, sp.Pow(9, 9, evaluate=False), evaluate=False),
    "a function that raises": lambda: (lambda *a: 1 / 0),
}


@pytest.mark.slow
@pytest.mark.parametrize("exercise", sorted(exercises.EXERCISES))
def test_every_exercise_says_not_yet_to_every_kind_of_wrong_answer(capsys, exercise):
    for kind, make in WRONG.items():
        answer = make()
        assert check_answer(exercise, answer) is False, (exercise, kind)
        line = _line(capsys)
        assert line.startswith("Not yet: "), (exercise, kind, line)
        if kind == "None":
            assert "no answer yet" in line
        assert checks.RESULTS[exercise] is False


def _compensated_command(q_deg):
    """The package's compensation of ``q_deg`` for the paper's errors, in degrees."""
    from course_kin.analysis.compensation import compensate
    from paper_numbers import PAPER_DL_MM, PAPER_DQ_DEG
    return compensate(SCHEME, np.deg2rad(q_deg), np.deg2rad(PAPER_DQ_DEG),
                      np.array(PAPER_DL_MM)).command_deg


SCARA_TOML = """
name = "SCARA"
lengths = { h = 400, a1 = 325, a2 = 225, t = 100 }
[[links]]
joint = "revolute"
axis = "z"
offset = [0, 0, "h"]
[[links]]
joint = "revolute"
axis = "z"
offset = ["a1", 0, 0]
[[links]]
joint = "prismatic"
axis = "z"
offset = ["a2", 0, 0]
[[links]]
joint = "revolute"
axis = "z"
offset = [0, 0, 0]
[[links]]
joint = "fixed"
offset = [0, 0, "-t"]
"""


REFERENCE = {   # the reference answer of each exercise, in a form a student would give
    "01-rx-product": lambda: (lambda A, B: sp.simplify(A @ B)),
    "02-inverse": lambda: (lambda T: np.block([[T[:3, :3].T, -T[:3, :3].T @ T[:3, 3:]],
                                              [np.zeros((1, 3)), np.ones((1, 1))]])),
    "02-fanuc-O2": lambda: sp.Matrix([-sp.Symbol("l1") * sp.sin(sp.Symbol("q1")),
                                      sp.Symbol("l1") * sp.cos(sp.Symbol("q1")), sp.Symbol("l0")]),
    "09-most-sensitive": lambda: _ranking_09(),
    "09-on-axis": lambda: 65.07,
    "10-null-direction": lambda: (lambda J: np.linalg.svd(J)[2][-1]),
    "11-own-command": lambda: _compensated_command((20.0, 40.0, 30.0, -50.0, 60.0)),
    "12-fanuc-dh": lambda: [("revolute", 90, "l0", "l1", 90), ("revolute", 90, 0, "l2", 0),
                            ("revolute", -90, 0, "l3", 0)],
    "12-scara-file": lambda: SCARA_TOML,
    "13-wrist-point": lambda: _wrist_13(),
    "13-elbows": lambda: _elbows_13(),
    "13-closed-compensation": lambda: _compensated_command((20.0, 40.0, 30.0, -50.0, 60.0)),
}


def _ranking_09():
    """The joints ranked by their lever arms (the Jacobian's columns, per degree) at the paper's
    pose, the most sensitive first."""
    from course_kin.analysis.sensitivity import error_jacobians_per_deg
    from paper_numbers import PAPER_POSE_DEG
    J = error_jacobians_per_deg(SCHEME, np.deg2rad(PAPER_POSE_DEG))[0][:, :5]
    return [f"dq{k + 1}" for k in np.argsort(-np.linalg.norm(J, axis=0))]


def _target_13():
    from course_kin.classroom.key.inverse import exercise_target
    return exercise_target(exercises.parameters("13-wrist-point"))


def _wrist_13():
    T = _target_13()
    return T[:3, 3] - SCHEME.nominal_lengths[4] * T[:3, 1]


def _elbows_13():
    """The law of cosines in the arm's plane, written out here (not the package's inverse)."""
    l0, l1, l2, l3, _ = SCHEME.nominal_lengths
    T = _target_13()
    q1 = np.arctan2(-T[0, 1], T[1, 1])
    w = _wrist_13()
    Y, Z = -np.sin(q1) * w[0] + np.cos(q1) * w[1] - l1, w[2] - l0
    a = np.degrees(np.arcsin((Y**2 + Z**2 - l2**2 - l3**2) / (2 * l2 * l3)))
    return [a, 180.0 - a]


@pytest.mark.parametrize("exercise", sorted(exercises.EXERCISES))
def test_every_exercise_passes_its_reference_answer(capsys, exercise):
    answer = REFERENCE[exercise]() if exercise in REFERENCE else exercises.expected(exercise)
    assert check_answer(exercise, answer) is True, capsys.readouterr().out
    assert _line(capsys) == f"Correct: {exercises.EXERCISES[exercise].what}"
    assert checks.RESULTS[exercise] is True


def test_every_check_cell_names_a_key_exercise_and_holds_no_expected_value():
    import json
    seen = set()
    for path in sorted(Path(__file__).resolve().parents[1].glob("notebooks/[0-9][0-9]_*.ipynb")):
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            source = "".join(cell["source"])
            if not CHECK.search(source) or cell["cell_type"] != "code":
                continue
            if "solution" in cell["metadata"].get("tags", []):
                continue
            ex = cell["metadata"].get("course_kin", {}).get("exercise")
            assert ex in exercises.EXERCISES, (path.name, source)
            assert f'check_answer("{ex}", ' in source
            assert "check_close" not in source and "check_symbolic" not in source
            assert exercises.EXERCISES[ex].notebook == path.name[:2]
            seen.add(ex)
    assert seen == set(exercises.EXERCISES)
    per_notebook = {}
    for ex in exercises.EXERCISES.values():
        per_notebook[ex.notebook] = per_notebook.get(ex.notebook, 0) + 1
    assert all(per_notebook[f"{n:02d}"] >= 3 for n in range(14)), per_notebook
    by_hand = {ex.notebook for ex in exercises.EXERCISES.values() if ex.by_hand}
    assert by_hand == {f"{n:02d}" for n in range(14)}


def test_per_student_numbers_follow_the_seed(monkeypatch, tmp_path, capsys):
    paper = exercises.expected("06-joints-only", seed=None)
    mine = exercises.expected("06-joints-only", seed=12)
    assert abs(paper - mine) > 1e-3
    monkeypatch.setenv(exercises.SEED_ENV, "12")
    assert check_answer("06-joints-only", mine) is True
    assert check_answer("06-joints-only", paper) is False
    monkeypatch.delenv(exercises.SEED_ENV)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "student.toml").write_text("seed = 12\n")
    assert exercises.seed() == 12
    assert check_answer("06-joints-only", mine) is True
    capsys.readouterr()
