"""What the generated numeric code computes, as sympy steps: no trigonometric simplification.

The errors enter the model only as ``q + dq`` and ``l + dl``, so the real pose is the nominal
function evaluated at the real joint values and lengths: one generated function of ``(q, l)``
serves both (the caller adds the errors first), and the error Jacobians are the derivatives with
respect to ``q`` and ``l``.

:func:`pose_steps` multiplies the link matrices of :func:`course_kin.model.chain.link_matrices`
frame by frame, each frame's entries held by new symbols (so the work grows with the number of
links, not with the size of a fully expanded product): plain sums of products, no ``TR10i``,
no ``simplify`` (those are for a person reading the result, see
:func:`course_kin.model.perturbation.derive`). Consecutive revolute joints about the same axis
(the FANUC's q2, q3, q4) are folded first: ``Rot(a) Trans(p) Rot(b) = Trans(Rot(a) p) Rot(a + b)``,
so the run is one turn by the sum of its angles, whose cosine and sine are held and updated by
the angle-sum rule, and the frames inside it are never multiplied out.

:func:`jacobian_steps` writes the error Jacobians from twists: the derivative of a link matrix
``L`` with respect to one of its parameters ``x`` is ``dL/dx = Xi L`` with the twist
``Xi = dL/dx L^-1 = [[w]x, v; 0, 0]``, computed (and tidied) on the single link, where it is a
tiny expression. Carried to the base by the frame ``T_0_(i-1) = [R, p]`` before the link, it gives
the columns at the tool point ``p_n``::

    J_w = R w,        J_p = (R w) x (p_n - p) + R v,

summed over the links that hold ``x`` (a length may appear in several offsets).

>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> blocks, T_0_4 = pose_steps(SCHEME, 4)
>>> blocks[0][:2]           # cos and sin of q2 + q3, by the angle-sum rule
[(t0, -sin(q2)*sin(q3) + cos(q2)*cos(q3)), (t1, sin(q2)*cos(q3) + sin(q3)*cos(q2))]
>>> blocks[1][:2]           # then of q2 + q3 + q4
[(t4, t0*cos(q4) - t1*sin(q4)), (t5, t0*sin(q4) + t1*cos(q4))]
>>> T_0_4[2, :]              # the last row of T_0_1 Rot_x(q2 + q3 + q4), the tool point's height
Matrix([[0, t5, t4, l0 + t7]])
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


def _cheap(e) -> bool:
    """Whether ``e`` is used as it stands rather than held: a number, a symbol, or (up to its
    sign) the cosine or sine of a symbol, which the generated code computes once anyway; a sign
    kept in the expression vanishes in the products (``-(-s) c = s c``) where a held ``-s``
    would cost a pass. A sum never is (its negative is a sum too): told at once, without
    asking it for a sign, which costs a sum more than everything else here."""
    if e.is_Add:
        return False
    e = -e if e.could_extract_minus_sign() else e
    return e.is_Number or e.is_Symbol or (isinstance(e, sympy.cos | sympy.sin)
                                          and e.args[0].is_Symbol)


def _held(M, names, block):
    """``M`` with every entry that is not :func:`_cheap` replaced by a new symbol, the pair
    appended to ``block``."""
    H = sympy.Matrix(M)
    for r in range(3):
        for c in range(4):
            if not _cheap(M[r, c]):
                H[r, c] = next(names)
                block.append((H[r, c], M[r, c]))
    return H


def _plain_revolute(link) -> bool:
    """Whether ``link`` is ``Trans(offset) . Rot(axis, q)`` and nothing else."""
    return (link.kind == "revolute" and not link.before and not link.after
            and link.rotation_deg is None)


def _parallel(before, link) -> bool:
    """Whether ``link`` turns about the same axis as the link ``before`` it, both plain revolute
    joints: then ``Rot(a) Trans(p) Rot(b) = Trans(Rot(a) p) Rot(a + b)`` about that axis."""
    return _plain_revolute(before) and _plain_revolute(link) and before.axis == link.axis


def _turn(L, q, c, s):
    """The rotation block of the link matrix ``L`` (a turn by ``q``) with ``cos q``, ``sin q``
    replaced by ``c``, ``s``: the same turn by any angle whose cosine and sine they are."""
    return sympy.Matrix(L[:3, :3]).xreplace({sympy.cos(q): c, sympy.sin(q): s})


class _Run:
    """A run of consecutive parallel revolute joints, folded: the frame ``G`` before it (held)
    and the run's own frame ``[Rot(axis, theta), P]``, theta the sum of its joint angles, whose
    cosine and sine are held symbols updated by the angle-sum rule (one product a joint, not one
    per row of the frame)."""

    def __init__(self, G, L, q):
        self.G, self.L, self.q = G, L, q
        self.c, self.s = sympy.cos(q), sympy.sin(q)
        self.P = sympy.Matrix(L[:3, 3])

    def add(self, L, q, names, block):
        """Fold the next link ``L`` (a turn by ``q`` after an offset) into the run."""
        offset = _turn(self.L, self.q, self.c, self.s) * sympy.Matrix(L[:3, 3])
        c, s = sympy.cos(q), sympy.sin(q)
        sums = (self.c * c - self.s * s, self.s * c + self.c * s)
        self.c, self.s = next(names), next(names)
        block += [(self.c, sums[0]), (self.s, sums[1])]
        P = self.P + offset
        self.P = sympy.Matrix([e if e.is_Number or e.is_Symbol else _hold(e, names, block)
                               for e in P])

    def frame(self):
        """``G`` times the run's frame: the frame after its last joint."""
        H = sympy.Matrix(sympy.BlockMatrix([[_turn(self.L, self.q, self.c, self.s), self.P]]))
        return _product(self.G, H.col_join(sympy.Matrix([[0, 0, 0, 1]])))


def _hold(e, names, block):
    sym = next(names)
    block.append((sym, e))
    return sym


def _frames(links, names, scheme_links=None):
    """``(blocks, frames)``: the frames T_0_1 .. T_0_n, all but the last held by symbols.

    With ``scheme_links`` (the :class:`~course_kin.model.scheme.Link` of each matrix), a run
    of consecutive parallel revolute joints (the FANUC's q2, q3, q4) is folded (:class:`_Run`):
    the frames inside it are products of the frame before the run and one turn by the sum of
    its angles, and are not held (only what is used is computed)."""
    blocks, frames, run = [], [links[0]], None
    for i, L in enumerate(links[1:], start=1):
        block = []
        if scheme_links is not None and _parallel(scheme_links[i - 1], scheme_links[i]):
            if run is None:
                G = frames[-2] if i >= 2 else sympy.eye(4)
                q = scheme_links[i - 1].joint
                run = _Run(G, links[i - 1], _joint_symbol(links[i - 1], q))
            run.add(L, _joint_symbol(L, scheme_links[i].joint), names, block)
            frames.append(run.frame())
        else:
            run = None
            frames[-1] = _held(frames[-1], names, block)
            frames.append(_product(frames[-1], L))
        if block:
            blocks.append(block)
    return blocks, frames


def _joint_symbol(L, joint: int):
    """The joint symbol ``q<joint>`` that the link matrix ``L`` turns by."""
    return next(s for s in L.free_symbols if s.name == f"q{joint}")


def pose_steps(scheme, frame: int, names=None):
    """``(blocks, T)``: the steps that hold the frames before ``frame`` (lists of ``(symbol,
    expression)``, each list computed after the ones before it) and T_0_frame's entries in
    terms of them, for the joint and length symbols ``scheme.q``, ``scheme.l``.

    ``names`` (default: ``t0, t1, ...``) gives the symbols of the held entries.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> blocks, T = pose_steps(SCHEME, 1)              # T_0_1: no step before it
    >>> blocks, T[:3, 3].T
    ([], Matrix([[0, 0, l0]]))
    """
    names = sympy.numbered_symbols(SYMBOLS) if names is None else names
    blocks, frames = _frames(_links(scheme)[:frame], names, scheme.links[:frame])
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
    p = list(L[:3, 3])
    dp = [e.diff(x) for e in p]
    w = _turn_rate(sympy.ImmutableMatrix(L[:3, :3]), x)
    if w is None:                               # a pure translation, as for every length
        return [0, 0, 0], [_tidy(e) for e in dp]
    return list(w), [_tidy(a - b) for a, b in zip(dp, _cross(w, p), strict=True)]


@lru_cache(maxsize=256)
def _turn_rate(R, x):
    """``w`` of ``W = dR/dx R^T`` for a rotation block ``R``: entries (2,1), (0,2), (1,0) of W,
    or None if ``R`` does not hold ``x``. Kept per ``(R, x)``: the turn of a joint about a
    coordinate axis is the same block in every robot (``Rot_z(q1)``), and the derivation of
    its (constant) rate is most of the cost of a twist."""
    dR = R.applyfunc(lambda e: e.diff(x))
    if dR.is_zero_matrix:
        return None
    return tuple(_tidy(sum(dR[i, k] * R[j, k] for k in range(3)))
                 for i, j in ((2, 1), (0, 2), (1, 0)))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def jacobian_steps(scheme, names=None):
    """``(blocks, entries)``: the frames as held steps (as :func:`pose_steps`) and the 2 x 3 x k
    entries of ``J_p`` and ``J_w`` (columns: the joints, then the lengths, the order of
    ``scheme.error_names``) in terms of them, for the symbols ``scheme.q``, ``scheme.l``.

    Units: radians and mm (``J_p`` in mm/rad and mm/mm, ``J_w`` in rad/rad and rad/mm).

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> blocks, entries = jacobian_steps(SCHEME)
    >>> len(entries), entries[2 * 10 + 5]            # 2 x 3 x 10; d p_z / d l0 = 1
    (60, 1)
    """
    names = sympy.numbered_symbols(SYMBOLS) if names is None else names
    links = _links(scheme)
    blocks, frames = _frames(links, names, scheme.links)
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
