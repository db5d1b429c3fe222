"""What the generated numeric code computes, as sympy steps: no trigonometric simplification.

The errors enter the model only as ``q + dq`` and ``l + dl``, so the real pose is the nominal
function evaluated at the real joint values and lengths: one generated function of ``(q, l)``
serves both (the caller adds the errors first), and the error Jacobians are the derivatives with
respect to ``q`` and ``l``.

:func:`pose_steps` multiplies the link matrices of :func:`course_kin.model.chain.link_matrices`
frame by frame, each frame's entries held by new symbols (so the work grows with the number of
links, not with the size of a fully expanded product): plain sums of products, no ``TR10i``,
no ``simplify`` (those are for a person reading the result, see
:func:`course_kin.model.perturbation.derive`).

:func:`jacobian_steps` writes the error Jacobians from twists: the derivative of a link matrix
``L`` with respect to one of its parameters ``x`` is ``dL/dx = Xi L`` with the twist
``Xi = dL/dx L^-1 = [[w]x, v; 0, 0]``, computed (and tidied) on the single link, where it is a
tiny expression. Carried to the base by the frame ``T_0_(i-1) = [R, p]`` before the link, it gives
the columns at the tool point ``p_n``::

    J_w = R w,        J_p = (R w) x (p_n - p) + R v,

summed over the links that hold ``x`` (a length may appear in several offsets).

>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> blocks, T_0_2 = pose_steps(SCHEME, 2)
>>> blocks                  # T_0_1's entries, held
[[(t0, cos(q1)), (t1, -sin(q1)), (t2, sin(q1)), (t3, cos(q1))]]
>>> T_0_2[:3, 3].T          # then T_0_2 = T_0_1 T_1_2 in terms of them
Matrix([[l1*t1, l1*t3, l0]])
"""

from __future__ import annotations

from functools import lru_cache

import sympy

from course_kin.model.chain import link_matrices

#: The names of the frame entries held between steps: ``t`` like the temporaries of
#: :func:`course_kin.numeric.codegen.fill_source`, from the same numbering.
SYMBOLS = "t"


def _numbers(expr):
    """``expr`` with its exact non-rational constants as floats (``cos(24319*pi/45000)``), so the
    product is made of numbers and symbols, not of ever longer exact trigonometric terms."""
    if expr.is_Rational or expr.is_Symbol:
        return expr
    return expr.replace(lambda e: e.is_number and not e.is_Rational, lambda e: e.evalf())


@lru_cache(maxsize=8)
def _links(scheme) -> tuple:
    """The link matrices of ``scheme`` with their constants as floats (made once a process: the
    pose and the Jacobians of one robot share them)."""
    return tuple(sympy.ImmutableMatrix(L.applyfunc(_numbers)) for L in link_matrices(scheme))


def _product(F, L):
    """The 3 x 4 upper block of ``F @ L`` for two situation matrices (last rows 0 0 0 1),
    skipping zeros: a plain sum of products per entry."""
    rows = []
    for r in range(3):
        row = []
        for c in range(4):
            terms = [F[r, k] * L[k, c] for k in range(3) if F[r, k] != 0 and L[k, c] != 0]
            if c == 3:
                terms.append(F[r, 3])
            row.append(sympy.Add(*terms))
        rows.append(row)
    return sympy.Matrix(rows + [[0, 0, 0, 1]])


def _held(M, names, block):
    """``M`` with every entry that is not a number or a symbol replaced by a new symbol, the
    pair appended to ``block``."""
    H = sympy.Matrix(M)
    for r in range(3):
        for c in range(4):
            if not (M[r, c].is_Number or M[r, c].is_Symbol):
                H[r, c] = next(names)
                block.append((H[r, c], M[r, c]))
    return H


def _frames(links, names):
    """``(blocks, frames)``: the frames T_0_1 .. T_0_n, all but the last held by symbols."""
    blocks, frames = [], [links[0]]
    for L in links[1:]:
        block = []
        held = _held(frames[-1], names, block)
        frames[-1] = held
        if block:
            blocks.append(block)
        frames.append(_product(held, L))
    return blocks, frames


def pose_steps(scheme, frame: int, names=None):
    """``(blocks, T)``: the steps that hold the frames before ``frame`` (lists of ``(symbol,
    expression)``, each list computed after the ones before it) and T_0_frame's entries in
    terms of them, for the joint and length symbols ``scheme.q``, ``scheme.l``.

    ``names`` (default: ``t0, t1, ...``) gives the symbols of the held entries.
    """
    names = sympy.numbered_symbols(SYMBOLS) if names is None else names
    blocks, frames = _frames(_links(scheme)[:frame], names)
    return blocks, frames[-1]


def _tidy(expr):
    """Expand, ``sin^2 -> 1 - cos^2``, expand again and round to integers the float coefficients
    within 1e-12 of one: the exact zeros and ones of a single link's twist (a few terms of one
    angle, with the fixed angles' cosines and sines as floats, whose ``c^2 + s^2`` is 1 only to
    rounding)."""
    from sympy.simplify.fu import TR5

    expr = sympy.expand(TR5(sympy.expand(expr)))
    near = {f: sympy.Integer(round(f)) for f in expr.atoms(sympy.Float)
            if abs(f - round(f)) < 1e-12}
    return expr.xreplace(near) if near else expr


def _twist(L, x):
    """``(w, v)`` of ``dL/dx L^-1 = [[w]x, v; 0, 0]`` for one link matrix ``L``: constants and
    short terms. With ``W = dR R^T`` skew, ``v = dp - W p = dp - w x p``."""
    R, p = L[:3, :3], list(L[:3, 3])
    dR, dp = L[:3, :3].diff(x), list(L[:3, 3].diff(x))
    if dR.is_zero_matrix:                       # a pure translation, as for every length
        return [0, 0, 0], [_tidy(e) for e in dp]
    w = [_tidy(sum(dR[i, k] * R[j, k] for k in range(3)))   # entries (2,1), (0,2), (1,0) of W
         for i, j in ((2, 1), (0, 2), (1, 0))]
    return w, [_tidy(a - b) for a, b in zip(dp, _cross(w, p), strict=True)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def jacobian_steps(scheme, names=None):
    """``(blocks, entries)``: the frames as held steps (as :func:`pose_steps`) and the 2 x 3 x k
    entries of ``J_p`` and ``J_w`` (columns: the joints, then the lengths, the order of
    ``scheme.error_names``) in terms of them, for the symbols ``scheme.q``, ``scheme.l``.

    Units: radians and mm (``J_p`` in mm/rad and mm/mm, ``J_w`` in rad/rad and rad/mm).
    """
    names = sympy.numbered_symbols(SYMBOLS) if names is None else names
    links = _links(scheme)
    blocks, frames = _frames(links, names)
    tail = []
    last = frames[-1] = _held(frames[-1], names, tail)
    if tail:
        blocks.append(tail)
    p_n = list(last[:3, 3])
    parameters = scheme.q + scheme.l
    Jp = {x: [0, 0, 0] for x in parameters}
    Jw = {x: [0, 0, 0] for x in parameters}
    for i, L in enumerate(links):
        before = frames[i - 1] if i else sympy.eye(4)
        R, p = before[:3, :3], list(before[:3, 3])
        for x in parameters:
            if not L.has(x):
                continue
            w, v = _twist(L, x)
            w = list(R * sympy.Matrix(w))
            v = list(R * sympy.Matrix(v))
            arm = [a - b for a, b in zip(p_n, p, strict=True)]
            moved = _cross(w, arm)
            Jw[x] = [a + b for a, b in zip(Jw[x], w, strict=True)]
            Jp[x] = [a + b + c for a, b, c in zip(Jp[x], moved, v, strict=True)]
    entries = [Jp[x][r] for r in range(3) for x in parameters]
    entries += [Jw[x][r] for r in range(3) for x in parameters]
    return blocks, [sympy.sympify(e) for e in entries]
