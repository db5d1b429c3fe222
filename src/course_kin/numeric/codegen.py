"""Numeric code generated from symbolic expressions: plain numpy that writes into a buffer.

:func:`fill_source` writes the source of a plain numpy function ``fill(out, *args)`` that puts
every entry of a list of sympy expressions straight into a preallocated buffer ``out`` (common
subexpressions computed once, the last operation of each entry writing into its slot with
``out=``), so that no result is made as a temporary and copied afterwards. Steps computed before
the entries (the frames of a chain, :mod:`course_kin.numeric.chain_code`) are written first.
Where the source is kept, and when it is trusted, is :mod:`course_kin.numeric.code_cache`.

>>> import sympy
>>> x, y = sympy.symbols("x y", real=True)
>>> print(fill_source([x * y, sympy.cos(x) - y, sympy.Integer(1)], (3,), (x, y)), end="")
import numpy
<BLANKLINE>
def fill(out, v_x, v_y):
    numpy.multiply(v_x, v_y, out=out[0, ...])
    numpy.cos(v_x, out=out[1, ...])
    numpy.subtract(out[1, ...], v_y, out=out[1, ...])
    out[2, ...] = 1.0
"""

from __future__ import annotations

import math
import re

#: Bump when the generated code changes: old cache files then stop matching.
GENERATOR_VERSION = "3"
#: numpy ufuncs that can write a one-argument function straight into the output buffer.
_TEMPORARY = re.compile(r"\bt\d+\b")
_UFUNCS = {"cos", "sin", "tan", "exp", "log", "sqrt", "arctan", "arcsin", "arccos"}


def _emit(expr, target: str, show) -> list[str]:
    """Lines that compute ``expr`` into ``target`` (a slot of ``out``), the last op with out=."""
    if expr.is_Add:
        return _emit_sum(expr, target, show)
    if expr.is_Mul:
        lines = _emit_product(expr, target, show)
        if lines:
            return lines
    if expr.is_Function and len(expr.args) == 1:
        name = {"asin": "arcsin", "acos": "arccos", "atan": "arctan"}.get(
            type(expr).__name__, type(expr).__name__)
        if name in _UFUNCS:
            return [f"numpy.{name}({show(expr.args[0])}, out={target})"]
    if expr.is_Number:
        return [f"{target} = {float(expr)!r}"]
    return [f"{target} = {show(expr)}"]


def _emit_sum(expr, target: str, show) -> list[str]:
    """:func:`_emit` for a sum: the first one or two terms into ``target``, then each other term
    added or subtracted in place (a negative term is subtracted, never negated first)."""
    terms = list(expr.args)
    negative = [t.could_extract_minus_sign() for t in terms]
    pos = [t for t, n in zip(terms, negative, strict=True) if not n]
    neg = [-t for t, n in zip(terms, negative, strict=True) if n]
    simple = bool(pos) and not (pos[0].is_Mul or pos[0].is_Function)
    if len(pos) >= 2 and simple:
        lines = [f"numpy.add({show(pos[0])}, {show(pos[1])}, out={target})"]
        pos = pos[2:]
    elif len(pos) == 1 and neg and simple:
        lines = [f"numpy.subtract({show(pos[0])}, {show(neg[0])}, out={target})"]
        pos, neg = [], neg[1:]
    elif pos:
        lines = _emit(pos[0], target, show)
        pos = pos[1:]
    else:
        lines = _emit(neg[0], target, show) + [f"numpy.negative({target}, out={target})"]
        neg = neg[1:]
    lines += [f"numpy.add({target}, {show(t)}, out={target})" for t in pos]
    lines += [f"numpy.subtract({target}, {show(t)}, out={target})" for t in neg]
    return lines


def _emit_product(expr, target: str, show) -> list[str]:
    """:func:`_emit` for a product (a sign as one negation at the end); [] for a lone factor."""
    import sympy

    coeff, factors = expr.as_coeff_mul()
    if coeff == -1:
        rest = sympy.Mul(*factors)
        return _emit(rest, target, show) + [f"numpy.negative({target}, out={target})"]
    if coeff != 1:
        factors = (coeff,) + factors
    if len(factors) >= 2:
        rest = show(sympy.Mul(*factors[1:]))
        return [f"numpy.multiply({show(factors[0])}, {rest}, out={target})"]
    return []


def fill_source(entries, shape: tuple[int, ...], arguments, name: str = "fill", *,
                steps=(), names=None) -> str:
    """Source of ``def fill(out, *arguments)`` writing ``entries`` (C order of ``shape``) into
    ``out``, an array of shape ``shape + batch``; arguments are numbers or arrays of the batch.

    ``steps``: blocks of ``(symbol, expression)`` computed in order before the entries (each
    block's common subexpressions shared), their symbols usable by later blocks and entries;
    ``names`` the generator of temporaries' symbols (``t0, t1, ...``, continued after the
    steps' own). Needs sympy (``cse`` and the numpy printer); the function it writes needs only
    numpy.

    >>> import sympy
    >>> x = sympy.Symbol("x")
    >>> print(fill_source([sympy.cos(x), sympy.sin(x)], (2,), (x,)), end="")   # both: one sincos
    import numpy
    from course_kin.numeric.sincos import sincos
    <BLANKLINE>
    def fill(out, v_x):
        t0, t1 = sincos(v_x)
        out[0, ...] = t0
        del t0
        out[1, ...] = t1
    """
    import sympy
    from sympy.printing.numpy import NumPyPrinter

    entries = [sympy.sympify(e) for e in entries]
    size = math.prod(shape)
    if len(entries) != size:
        raise ValueError(f"entries: expected {size} for shape {shape}, got {len(entries)}")
    # arguments get a prefix (v_), temporaries are t0, t1, ...: no clash with numpy or out
    renamed = {a: sympy.Symbol(f"v_{a.name}") for a in arguments}
    entries = [e.xreplace(renamed) for e in entries]
    names = sympy.numbered_symbols("t") if names is None else names
    show = NumPyPrinter({"fully_qualified_modules": True}).doprint
    steps = [[(sym, e.xreplace(renamed)) for sym, e in block] for block in steps]
    lines, paired = _paired_trigonometry(steps, entries, set(renamed.values()), names, show)
    steps = [[(sym, e.xreplace(paired)) for sym, e in block] for block in steps]
    lines += _step_lines(steps, names, show)
    lines += _entry_lines([e.xreplace(paired) for e in entries], shape, names, show)
    args = ", ".join(["out"] + [str(renamed[a]) for a in arguments])
    body = "\n".join("    " + line for line in _free_temporaries(lines))
    imports = "import numpy\n" + (f"from {SINCOS} import sincos\n" if paired else "")
    return f"{imports}\ndef {name}({args}):\n{body}\n"


def _step_lines(steps, names, show) -> list[str]:
    """The lines that compute the held ``steps``, block by block, each block's common
    subexpressions once."""
    import sympy

    lines = []
    for block in steps:
        held = [sym for sym, _ in block]
        done, values = sympy.cse([e for _, e in block], symbols=names, order="none")
        lines += [f"{sym} = {show(value)}" for sym, value in done]
        lines += [f"{sym} = {show(value)}" for sym, value in zip(held, values, strict=True)]
    return lines


def _entry_lines(entries, shape, names, show) -> list[str]:
    """The lines that write ``entries`` into their slots of ``out``: common subexpressions once,
    a temporary that is a whole entry computed in its slot and read from there."""
    import sympy

    # out[i, j, ...] is a view even for a single pose (out[i, j] would be a numpy scalar)
    slots = [f"out[{', '.join(str(i) for i in idx)}, ...]" for idx in _indices(shape)]
    replacements, reduced = sympy.cse(entries, symbols=names, order="none")
    made = {sym for sym, _ in replacements}
    home = {}
    for k, e in enumerate(reduced):
        if e in made and e not in home:
            home[e] = k
    lines = []
    for sym, value in replacements:
        if sym in home:
            lines += _emit(value, slots[home[sym]], show)
            lines.append(f"{sym} = {slots[home[sym]]}")
        else:
            lines.append(f"{sym} = {show(value)}")
    for k, e in enumerate(reduced):
        if home.get(e) != k:
            lines += _emit(e, slots[k], show)
    return lines


#: The module whose ``sincos`` the generated code calls for an angle whose cosine and sine it
#: both needs (numpy only; :mod:`course_kin.numeric.sincos`).
SINCOS = "course_kin.numeric.sincos"


def _paired_trigonometry(steps, entries, arguments, names, show):
    """``(lines, mapping)``: for every angle made of the arguments alone whose cosine and sine
    are both used, one line ``t_c, t_s = sincos(angle)`` (one pass instead of two, see
    :mod:`course_kin.numeric.sincos`) and the mapping of ``cos(angle)``, ``sin(angle)`` to the
    two new symbols."""
    import sympy

    found = set()
    for e in [e for block in steps for _, e in block] + list(entries):
        found |= e.atoms(sympy.cos, sympy.sin)
    cosines = {f.args[0] for f in found if isinstance(f, sympy.cos)}
    sines = {f.args[0] for f in found if isinstance(f, sympy.sin)}
    lines, mapping = [], {}
    for angle in sorted(cosines & sines, key=sympy.default_sort_key):
        if not angle.free_symbols <= arguments:
            continue
        c, s = next(names), next(names)
        lines.append(f"{c}, {s} = sincos({show(angle)})")
        mapping[sympy.cos(angle)], mapping[sympy.sin(angle)] = c, s
    return lines, mapping


def _free_temporaries(lines: list[str]) -> list[str]:
    """``lines`` with ``del t3, t5`` after the last use of temporaries, so that their memory is
    handed back (and reused, still in cache) while the rest is computed."""
    last = {}
    for i, line in enumerate(lines):
        for name in _TEMPORARY.findall(line):
            last[name] = i
    out = []
    for i, line in enumerate(lines):
        out.append(line)
        done = [name for name, j in last.items() if j == i and i < len(lines) - 1]
        if done:
            out.append("del " + ", ".join(sorted(done, key=lambda n: int(n[1:]))))
    return out


def _indices(shape):
    if not shape:
        return [()]
    return [(i,) + rest for i in range(shape[0]) for rest in _indices(shape[1:])]
