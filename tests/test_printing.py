"""Printing in the paper's notation, LaTeX with Delta errors, aligned number tables."""

import numpy as np
import pytest
import sympy as sp

from course_kin.model.perturbation import derive
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from course_kin.teaching.notation import format_matrix, latex, paper_str

q1, q2, dq1, l1, dl1 = sp.symbols("q1 q2 dq1 l1 dl1", real=True)


def test_paper_str_expression():
    assert paper_str(sp.cos(q1 + dq1) * (l1 + dl1)) == "(dl1 + l1)*c(dq1 + q1)"
    assert paper_str(sp.sin(q1) - sp.cos(q2)) == "s(q1) - c(q2)"
    assert paper_str(sp.Integer(3)) == "3"
    # only the function names change, not names that contain "cos" or "sin"
    assert paper_str(sp.Symbol("cosa") + sp.Symbol("basin")) == "basin + cosa"
    assert paper_str(sp.acos(q1)) == "acos(q1)"


def test_paper_str_matrix_row_per_line():
    text = paper_str(sp.Matrix(derive(SCHEME, errors=True)[5]))
    lines = text.splitlines()
    assert len(lines) == 4 and all(line.startswith("[") and line.endswith("]") for line in lines)
    assert lines[3] == "[0, 0, 0, 1]"
    assert "cos(" not in text and "sin(" not in text
    assert "s(dq2 + dq3 + dq4 + q2 + q3 + q4)" in text


def test_paper_str_reads_back_with_c_and_s():
    T = sp.Matrix(derive(SCHEME, errors=True)[3])
    names = {s.name: s for s in T.free_symbols} | {"c": sp.cos, "s": sp.sin}
    rows = [sp.sympify(line, locals=names) for line in paper_str(T).splitlines()]
    assert (sp.Matrix(rows) - T).applyfunc(sp.expand) == sp.zeros(4, 4)


def test_latex_deltas():
    text = latex(sp.sin(q1 + dq1) * (l1 + dl1))
    assert r"\Delta q_{1}" in text and r"\Delta l_{1}" in text and "q_{1}" in text
    assert "dq" not in text and "dl" not in text
    assert latex(sp.Matrix([[q1, dq1]])).count(r"\Delta") == 1
    assert latex(0) == "0"
    assert latex(sp.Symbol("alpha")) == r"\alpha"
    assert latex(sp.Symbol("delta1")) == r"\delta_{1}"  # a Greek letter, not an error
    assert latex(sp.Symbol("dtheta2")) == r"\Delta \theta_{2}"
    assert latex(sp.Symbol("l0")) == "l_{0}"


def test_format_matrix():
    assert format_matrix([[1, -0.5], [0.25, 2]]) == "[ 1.0000 -0.5000]\n[ 0.2500  2.0000]"
    assert format_matrix(np.eye(2), decimals=0) == "[1 0]\n[0 1]"
    # no negative zero
    assert "-0.00" not in format_matrix([[-1e-9, 5.77e-17]], decimals=2)
    lines = format_matrix([[-347.48936, 1.0]]).splitlines()
    assert lines == ["[-347.4894    1.0000]"]


@pytest.mark.parametrize(
    "A, decimals, error, text",
    [
        ([1, 2, 3], 4, ValueError, r"matrix: expected a 2-D array, got shape \(3,\)"),
        ([[1, np.nan]], 4, ValueError, "matrix: expected finite numbers"),
        ([["a"]], 4, TypeError, "matrix: expected real numbers"),
        (np.eye(2), -1, ValueError, "decimals: expected a non-negative integer"),
        (np.eye(2), 2.0, ValueError, "decimals: expected a non-negative integer"),
        (np.eye(2), True, ValueError, "decimals"),
    ],
)
def test_format_matrix_bad(A, decimals, error, text):
    with pytest.raises(error, match=text):
        format_matrix(A, decimals=decimals)


@pytest.mark.parametrize("bad", ["__import__('os').getcwd()", b"q1", None, [q1]])
def test_latex_never_evaluates_text(bad):
    with pytest.raises(TypeError, match="^expr: expected a sympy expression, got "):
        latex(bad)


def test_printing_needs_no_sympy_at_import():
    import subprocess
    import sys

    code = ("import sys, course_kin.teaching.notation as p; "
            "print(p.format_matrix([[1.0]]), 'sympy' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=60)
    assert done.stdout.split() == ["[1.0000]", "False"]
