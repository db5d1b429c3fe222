"""Showing the model: the paper's ``c(...)``/``s(...)`` notation, LaTeX, and number tables.

>>> import sympy as sp
>>> q1, dq1, l1 = sp.symbols("q1 dq1 l1", real=True)
>>> paper_str(sp.cos(q1 + dq1) * (l1 + 1))
'(l1 + 1)*c(dq1 + q1)'
>>> latex(sp.sin(q1 + dq1))
'\\\\sin{\\\\left(\\\\Delta q_{1} + q_{1} \\\\right)}'
>>> print(format_matrix([[1, -0.5], [0.25, 2]], decimals=4))
[ 1.0000 -0.5000]
[ 0.2500  2.0000]
"""

from __future__ import annotations

import re

import numpy as np

from course_kin._validate import describe, real_array

# sympy is imported by the functions that print expressions, not on import

_TRIG = re.compile(r"\b(cos|sin)\(")


def paper_str(expr) -> str:
    """sympy's text form with ``cos``/``sin`` written ``c``/``s`` as in the paper.

    A matrix is printed one row per line, like the paper's listings.

    >>> import sympy
    >>> q1, q2 = sympy.symbols("q1 q2")
    >>> paper_str(sympy.cos(q1) * sympy.sin(q1 + q2))
    's(q1 + q2)*c(q1)'
    >>> print(paper_str(sympy.Matrix([[sympy.cos(q1), 0], [0, 1]])))
    [c(q1), 0]
    [0, 1]
    """
    import sympy

    if isinstance(expr, sympy.MatrixBase):
        return "\n".join(
            "[" + ", ".join(paper_str(e) for e in expr.row(i)) + "]" for i in range(expr.rows)
        )
    return _TRIG.sub(lambda m: m.group(1)[0] + "(", sympy.sstr(expr))


def _symbol_latex(sym) -> str:
    """``dq1 -> \\Delta q_{1}``; any other name as sympy writes it (``alpha -> \\alpha``)."""
    import sympy
    from sympy.printing.latex import greek_letters_set

    name = sym.name
    m = re.fullmatch(r"d([A-Za-z]+\d*)", name)
    word = re.match(r"[A-Za-z]+", name).group(0) if name[:1].isalpha() else ""
    if m and word.lower() not in greek_letters_set:  # "delta1" is a Greek letter, not an error
        return r"\Delta " + sympy.latex(sympy.Symbol(m.group(1)))
    return sympy.latex(sym)


def latex(expr) -> str:
    """LaTeX with the errors written ``\\Delta q_{1}``, ``\\Delta l_{0}``.

    >>> import sympy
    >>> q1, dq1 = sympy.symbols("q1 dq1")
    >>> print(latex(sympy.cos(q1 + dq1)))
    \\cos{\\left(\\Delta q_{1} + q_{1} \\right)}
    """
    import sympy

    if not isinstance(expr, sympy.Basic | sympy.MatrixBase):
        if isinstance(expr, bool) or not isinstance(expr, int | float | np.integer | np.floating):
            raise TypeError(f"expr: expected a sympy expression, got {describe(expr)}")
        expr = sympy.sympify(expr)  # a plain number, never text
    names = {s: _symbol_latex(s) for s in expr.free_symbols if isinstance(s, sympy.Symbol)}
    return sympy.latex(expr, symbol_names=names)


def format_matrix(A, decimals: int = 4) -> str:
    """A numeric matrix as aligned text rows with a fixed number of decimals.

    >>> print(format_matrix([[1, 0.5], [-2, 1 / 3]], decimals=2))
    [ 1.00  0.50]
    [-2.00  0.33]
    """
    A = real_array(A, (), "matrix")
    if A.ndim != 2:
        raise ValueError(f"matrix: expected a 2-D array, got shape {A.shape}")
    if isinstance(decimals, bool) or not isinstance(decimals, int) or decimals < 0:
        raise ValueError(f"decimals: expected a non-negative integer, got {decimals!r}")
    cells = [[f"{x + 0.0:.{decimals}f}" for x in row] for row in np.round(A, decimals)]
    width = max(len(c) for row in cells for c in row)
    return "\n".join("[" + " ".join(c.rjust(width) for c in row) + "]" for row in cells)
