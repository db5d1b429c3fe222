"""The symbolic results printed in the paper, kept as text, with their typesetting slips mended.

The paper "Geometric model of FANUC LR Mate 100iB considering the dimensional and generalized
coordinates errors" prints the situation matrices of frames 2 to 6 in the base frame, with the
errors, in MATLAB's notation shortened to ``c(...)`` and ``s(...)``: ``T20`` whole, then the
rotation blocks ``R30 .. R60`` and the position vectors ``p3 .. p6``. :data:`PRINTED` holds them
exactly as printed, entry by entry, a ``"\\n"`` marking where the paper breaks a long entry.

The printed text has a few slips that a reader must mend before it means anything:

- the digit ``1`` stands for the letter ``l`` in the lengths: ``11`` is ``l1``, ``10`` is ``l0``
  (and, in the paper's substitution listing, ``d10`` is ``dl0``);
- one entry writes ``sin(`` where all the others use the short form ``s(``;
- at a line break the paper repeats the operator on the next line (``q3+`` / ``+q4``,
  ``...)*`` / ``*c(...)``), a typesetting habit: the operator is meant once.

:func:`corrected` applies these mends, :func:`slips` lists the ones met, and :func:`parse` turns
an entry into sympy with the package's own real symbols
(:func:`course_kin.model.symbols.symbol`), so
that it can be compared with :func:`course_kin.model.perturbation.derive`.

>>> PRINTED["T20"][2][3]
'dl0 + 10'
>>> corrected("T20")[2][3]
'dl0 + l0'
>>> slips("p3")
[('10', 'l0'), ('11', 'l1'), ('12', 'l2')]
>>> parse("T20")[0, 3]
-(dl1 + l1)*sin(dq1 + q1)
>>> parse("T20", errors=False)[0, 3]
-l1*sin(q1)
>>> BLOCKS["p3"]  # frame 3, its position column
(3, 'p')
"""

from __future__ import annotations

import re

import sympy

from course_kin.model.symbols import symbol

_Q234 = "dq2+dq3+dq4+q2+q3+q4"

#: The paper's printed results, entry by entry (rows of strings), slips included.
PRINTED: dict[str, tuple[tuple[str, ...], ...]] = {
    "T20": (
        ("c(dq1 + q1)", "-c(dq2 + q2)*s(dq1 + q1)", "s(dq1 + q1)*s(dq2 + q2)",
         "-s(dq1 + q1)*(dl1 + 11)"),
        ("s(dq1 + q1)", "c(dq1 + q1)*c(dq2 + q2)", "-c(dq1 + q1)*s(dq2 + q2)",
         "c(dq1 + q1)*(dl1 + 11)"),
        ("0", "s(dq2 + q2)", "c(dq2 + q2)", "dl0 + 10"),
        ("0", "0", "0", "1"),
    ),
    "R30": (
        ("c(dq1 + q1)", "-c(dq2 + dq3 + q2 + q3)*s(dq1 + q1)",
         "s(dq2 + dq3 + q2 + q3)*s(dq1 + q1)"),
        ("s(dq1 + q1)", "c(dq2 + dq3 + q2 + q3)*c(dq1 + q1)",
         "-s(dq2 + dq3 + q2 + q3)*c(dq1 + q1)"),
        ("0", "s(dq2 + dq3 + q2 + q3)", "c(dq2 + dq3 + q2 + q3)"),
    ),
    "p3": (
        ("s(dq1 + q1)*s(dq2 + q2)*(dl2 + 12) - s(dq1 + q1)*(dl1 + 11)",),
        ("c(dq1 + q1)*(dl1 + 11) - c(dq1 + q1)*s(dq2 + q2)*(dl2 + 12)",),
        ("dl0 + 10 + c(dq2 + q2)*(dl2 + 12)",),
    ),
    "R40": (
        ("c(dq1+q1)", f"-c({_Q234})*s(dq1+q1)", f"s({_Q234})*s(dq1+q1)"),
        ("s(dq1+q1)", f"c({_Q234})*c(dq1+q1)", f"-s({_Q234})*c(dq1+q1)"),
        ("0", f"s({_Q234})", f"c({_Q234})"),
    ),
    "p4": (
        ("s(dq1+q1)*s(dq2+q2)*(dl2+12) - c(dq2+dq3+q2+q3)*s(dq1+q1)*(dl3+13)"
         " - s(dq1+q1)*(dl1+11)",),
        ("c(dq1+q1)*(dl1+11) + c(dq2+dq3+q2+q3)*c(dq1+q1)*(dl3+13)"
         " - c(dq1+q1)*s(dq2+q2)*(dl2+12)",),
        ("dl0+10+s(dq2+dq3+q2+q3)*(dl3+13) + c(dq2+q2)*(dl2+12)",),
    ),
    "R50": (
        (f"c(dq1+q1)*c(dq5+q5) - s({_Q234})*s(dq1+q1)*s(dq5+q5)",
         "-c(dq2+dq3+dq4+q2+q3+\n+q4)*s(dq1+q1)",
         f"c(dq1+q1)*s(dq5+q5) + s({_Q234})*c(dq5+q5)*s(dq1+q1)"),
        (f"c(dq5+q5)*s(dq1+q1) + s({_Q234})*c(dq1+q1)*s(dq5+q5)",
         f"c({_Q234})*\n*c(dq1+q1)",
         f"s(dq1+q1)*s(dq5+q5) - sin({_Q234})*c(dq1+q1)*c(dq5+q5)"),
        (f"-c({_Q234})*s(dq5+q5)", f"s({_Q234})", f"c({_Q234})*\n*c(dq5+q5)"),
    ),
    "p6": (
        ("s(dq1+q1)*s(dq2+q2)*(dl2+12) - c(dq2+dq3+dq4+q2+q3+q4)*s(dq1+q1)*(dl4+14)"
         " - c(dq2+dq3+q2+q3)*\n*s(dq1+q1)*(dl3+13) - s(dq1+q1)*(dl1+11)",),
        ("c(dq1+q1)*(dl1+11) + c(dq2+dq3+dq4+q2+q3+q4)*c(dq1+q1)*(dl4+14)"
         " + c(dq2+dq3+q2+q3)*c(dq1+\n+q1)*(dl3+13) - c(dq1+q1)*s(dq2+q2)*(dl2+12)",),
        ("dl0+10+s(dq2+dq3+q2+q3)*(dl3+13) + c(dq2+q2)*(dl2+12)"
         " + s(dq2+dq3+dq4+q2+q3+q4)*(dl4+14)",),
    ),
}
# The paper prints p5 identical to p4, and R60 identical to R50 (T65 has no rotation).
PRINTED["p5"] = PRINTED["p4"]
PRINTED["R60"] = PRINTED["R50"]
_ORDER = ("T20", "R30", "p3", "R40", "p4", "R50", "p5", "R60", "p6")
PRINTED = {name: PRINTED[name] for name in _ORDER}

#: The printed names in the paper's order.
NAMES = tuple(PRINTED)

#: Which block of which frame ``0_iT`` each printed name stands for: (i, "T" | "R" | "p").
BLOCKS = {name: (int(name[1]), name[0]) for name in NAMES}

#: Every kind of slip mended, as (printed, meant) examples; ``d10`` occurs in the paper's
#: substitution listing (section 7), the others in the printed results.
KNOWN_SLIPS = (
    ("10", "l0"), ("11", "l1"), ("12", "l2"), ("13", "l3"), ("14", "l4"),
    ("d10", "dl0"),
    ("sin(", "s("),
    ("+\n+", "+"), ("*\n*", "*"),
)

# (pattern, replacement) in the order they are applied.
_RULES = (
    (re.compile(r"([+*])\n\1"), r"\1"),            # operator repeated at a line break
    (re.compile(r"\bd1([0-4])\b"), r"dl\1"),        # d10 -> dl0
    (re.compile(r"(?<![\w.])1([0-4])\b"), r"l\1"),  # 11 -> l1
    (re.compile(r"\bsin\("), "s("),                 # sin( -> s(
)
_NAME = re.compile(r"[A-Za-z_]\w*")


def _check_name(name):
    if name not in PRINTED:
        raise ValueError(f"name: expected one of {', '.join(NAMES)}, got {name!r}")


def correct_text(text: str) -> str:
    """Mend the slips in one printed entry.

    >>> correct_text("c(dq1+\\n+q1)*(dl1+11)")
    'c(dq1+q1)*(dl1+l1)'
    """
    if not isinstance(text, str):
        raise TypeError(f"text: expected a str, got {type(text).__name__}")
    for pattern, repl in _RULES:
        text = pattern.sub(repl, text)
    return text


def corrected(name: str) -> tuple[tuple[str, ...], ...]:
    """The printed matrix ``name`` (e.g. ``"R50"``) with its slips mended, rows of strings."""
    _check_name(name)
    return tuple(tuple(correct_text(e) for e in row) for row in PRINTED[name])


def slips(name: str) -> list[tuple[str, str]]:
    """The distinct slips in the printed ``name``, as (printed, meant), in the order of
    :data:`KNOWN_SLIPS`.

    >>> slips("R50")
    [('sin(', 's('), ('+\\n+', '+'), ('*\\n*', '*')]
    """
    _check_name(name)
    found = []
    for text in (e for row in PRINTED[name] for e in row):
        for pattern, repl in _RULES:
            for m in pattern.finditer(text):
                pair = (m.group(0), m.expand(repl))
                if pair not in found:
                    found.append(pair)
            text = pattern.sub(repl, text)
    return sorted(found, key=KNOWN_SLIPS.index)


def parse_entry(text: str):
    """One mended entry as a sympy expression: ``c`` is cos, ``s`` is sin, names are real symbols.

    >>> parse_entry("c(dq1 + q1)*(dl1 + l1)")
    (dl1 + l1)*cos(dq1 + q1)
    """
    if not isinstance(text, str):
        raise TypeError(f"text: expected a str, got {type(text).__name__}")
    names = {"c": sympy.cos, "s": sympy.sin}
    for word in _NAME.findall(text):
        if word not in names:
            names[word] = symbol(word)
    return sympy.sympify(text, locals=names)


def parse(name: str, errors: bool = True) -> sympy.Matrix:
    """The printed matrix ``name``, mended, as a sympy Matrix (a column for ``p3 .. p6``).

    With ``errors=False`` every ``dq_i`` and ``dl_i`` is set to 0: the nominal model.
    """
    _check_name(name)
    M = sympy.Matrix([[parse_entry(e) for e in row] for row in corrected(name)])
    if not errors:
        zero = {s: 0 for s in M.free_symbols if s.name.startswith("d")}
        M = M.xreplace(zero)
    return M


def counterpart(name: str, frames) -> sympy.Matrix:
    """The block of ``frames`` (the tuple ``0_1T .. 0_6T``) that the printed ``name`` stands for.

    ``"T20"`` is the whole ``0_2T``, ``"R30"`` its rotation block of ``0_3T``, ``"p3"`` its
    position column.

    >>> from course_kin.model.perturbation import derive
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> counterpart("p3", derive(SCHEME, errors=False)).T
    Matrix([[(-l1 + l2*sin(q2))*sin(q1), (l1 - l2*sin(q2))*cos(q1), l0 + l2*cos(q2)]])
    """
    _check_name(name)
    i, kind = BLOCKS[name]
    if len(frames) < i:
        raise ValueError(f"frames: expected at least {i} matrices for {name}, got {len(frames)}")
    T = sympy.Matrix(frames[i - 1])
    if kind == "T":
        return T
    return T[:3, :3] if kind == "R" else T[:3, 3]
