"""Exercise checks: one line of feedback, a bool, never an exception on a wrong answer."""

import numpy as np
import pytest
import sympy as sp

from course_kin.checks import check_close, check_equal, check_symbolic

q = sp.Symbol("q", real=True)


def _line(capsys):
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    return out.rstrip("\n")


def test_check_close_correct(capsys):
    assert check_close("the pose", np.eye(4), np.eye(4)) is True
    assert _line(capsys) == "Correct: the pose"
    assert check_close("a number", 1.0 + 1e-12, 1.0) is True
    assert check_close("sympy", sp.Matrix([[sp.pi]]), [[np.pi]]) is True
    assert check_close("loose", 1.001, 1.0, tol=1e-2) is True
    capsys.readouterr()


@pytest.mark.parametrize(
    "answer, expected, detail",
    [
        (None, 1.0, "no answer yet (the value is None)"),
        (np.zeros(3), np.zeros(4), "expected shape (4,), got shape (3,)"),
        ([np.nan], [1.0], "the answer contains NaN or infinity"),
        (2.0, 1.0, "largest difference 1 (tolerance 1e-09)"),
        ("abc", 1.0, "expected numbers, could not read the answer"),
        (sp.Matrix([[q]]), [[1.0]], "expected numbers, could not read the answer"),
    ],
)
def test_check_close_not_yet(capsys, answer, expected, detail):
    assert check_close("x", answer, expected) is False
    line = _line(capsys)
    assert line.startswith("Not yet: x: ") and detail in line


def test_check_close_hint(capsys):
    check_close("x", 2.0, 1.0, hint="look at the sign")
    assert _line(capsys).endswith(". Hint: look at the sign")


def test_check_symbolic(capsys):
    assert check_symbolic("identity", sp.sin(q) ** 2 + sp.cos(q) ** 2, 1) is True
    assert _line(capsys) == "Correct: identity"
    assert check_symbolic("matrix", sp.Matrix([sp.cos(2 * q)]),
                          sp.Matrix([sp.cos(q) ** 2 - sp.sin(q) ** 2])) is True
    capsys.readouterr()
    assert check_symbolic("wrong", sp.sin(q), sp.cos(q), hint="h") is False
    assert _line(capsys) == "Not yet: wrong: the difference does not simplify to 0. Hint: h"
    assert check_symbolic("none", None, q) is False
    assert "no answer yet" in _line(capsys)
    assert check_symbolic("shapes", sp.Matrix([1, 2]), sp.Matrix([1, 2, 3])) is False
    assert _line(capsys).startswith("Not yet: shapes: could not compare")


def test_check_equal(capsys):
    assert check_equal("axis", "z", "z") is True
    assert _line(capsys) == "Correct: axis"
    assert check_equal("count", 5, 6, hint="count the joints") is False
    assert _line(capsys) == "Not yet: count: got 5. Hint: count the joints"
    assert check_equal("set", {q}, {q}) is True
    assert check_equal("none", None, 1) is False
    capsys.readouterr()
