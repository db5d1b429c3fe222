"""The direct geometric model with errors, derived symbolically and fast.

The paper replaces every ``q_i`` by ``q_i + dq_i`` and every ``l_i`` by ``l_i + dl_i``, multiplies
the link matrices and simplifies after every link and every product. That gives compact
expressions but takes about a minute for the six frames of the FANUC, because ``simplify`` tries
many strategies on ever larger expressions.

:func:`derive` reaches the same compact form in a fraction of a second:

1. each sum ``q_i + dq_i`` (and ``l_i + dl_i``) is held by one stand-in symbol while multiplying,
   so the products look like the nominal ones;
2. after every product the entries are expanded, common factors pulled out
   (``factor_terms``), and products of cosines and sines of single angles contracted into sums of
   angles (sympy's Fu rule ``TR10i``: ``cos a cos b - sin a sin b -> cos(a + b)``);
3. at the end the stand-ins are put back with ``xreplace`` (all at once, unlike ``subs``).

The results are cached: a notebook or a command asking again gets the same objects at once.

>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> frames = derive(SCHEME, errors=True)
>>> for term in sympy.Add.make_args(frames[-1][2, 3]):  # z of the tool point, term by term
...     print(term)
dl0
l0
(dl2 + l2)*cos(dq2 + q2)
(dl3 + l3)*sin(dq2 + dq3 + q2 + q3)
(dl4 + l4)*sin(dq2 + dq3 + dq4 + q2 + q3 + q4)
>>> derive(SCHEME, errors=False)[0]
Matrix([
[cos(q1), -sin(q1), 0,  0],
[sin(q1),  cos(q1), 0,  0],
[      0,        0, 1, l0],
[      0,        0, 0,  1]])
"""

from __future__ import annotations

from functools import lru_cache

import sympy
from sympy.simplify.fu import TR10i

from course_kin.model.chain import compose, link_matrices
from course_kin.model.scheme import KinematicScheme, check_scheme


def contract(expr):
    """Expand, pull out common factors and contract angle sums: the fast simplification step.

    >>> a, b = sympy.symbols("a b", real=True)
    >>> contract(sympy.cos(a) * sympy.cos(b) - sympy.sin(a) * sympy.sin(b))
    cos(a + b)
    """
    return TR10i(sympy.factor_terms(sympy.expand(expr)))


def perturbation_map(scheme: KinematicScheme) -> dict:
    """The perturbation ``q_i -> q_i + dq_i``, ``l_i -> l_i + dl_i`` as one substitution map.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> perturbation_map(SCHEME)[SCHEME.q[0]]
    dq1 + q1
    """
    check_scheme(scheme)
    pairs = zip(scheme.q + scheme.l, scheme.dq + scheme.dl, strict=True)
    return {s: s + d for s, d in pairs}


def derive(scheme: KinematicScheme, errors: bool = True) -> tuple[sympy.ImmutableMatrix, ...]:
    """Every T_0_i (i = 1 .. n_frames) of ``scheme``, with the error symbols if ``errors``.

    Returned as immutable matrices (they are cached and shared); ``sympy.Matrix(T)`` gives an
    editable copy.

    >>> from course_kin.model.scheme import Link
    >>> arm = KinematicScheme(
    ...     name="planar 2R", lengths=("l1", "l2"), nominal_lengths=(1.0, 1.0),
    ...     links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)),
    ...            Link(None, None, ("l2", 0, 0))))
    >>> T = derive(arm, errors=True)[-1]
    >>> T[0, 3]
    (dl1 + l1)*cos(dq1 + q1) + (dl2 + l2)*cos(dq1 + dq2 + q1 + q2)
    """
    check_scheme(scheme)
    # One cache entry per (scheme, errors), however the caller spells the arguments.
    return _derive(scheme, bool(errors))


@lru_cache(maxsize=32)
def _derive(scheme: KinematicScheme, errors: bool) -> tuple[sympy.ImmutableMatrix, ...]:
    originals = scheme.q + scheme.l
    stand_ins = tuple(sympy.Dummy(s.name, real=True) for s in originals)
    n = scheme.n_joints
    links = link_matrices(scheme, q=stand_ins[:n], l=stand_ins[n:])
    frames = compose(links, simplify=lambda T: T.applyfunc(contract))
    target = perturbation_map(scheme) if errors else {s: s for s in originals}
    back = {stand: target[orig] for stand, orig in zip(stand_ins, originals, strict=True)}
    return tuple(sympy.ImmutableMatrix(T.xreplace(back)) for T in frames)


derive.cache_clear = _derive.cache_clear
derive.cache_info = _derive.cache_info


def derive_paper_way(scheme: KinematicScheme, n_frames: int | None = None) -> list[sympy.Matrix]:
    """The paper's procedure: perturbed links, ``simplify`` on every link and every product.

    Slow (about a minute for the whole FANUC): kept to compare against, in the benchmark and,
    for the first frames only, in the notebooks.

    >>> from course_kin.model.scheme import Link
    >>> arm = KinematicScheme(name="one joint, one arm", lengths=("l1",), nominal_lengths=(1.0,),
    ...                       links=(Link("z", 1, (0, 0, 0)), Link(None, None, ("l1", 0, 0))))
    >>> derive_paper_way(arm)[-1][1, 3]           # a third of a second: one joint only
    (dl1 + l1)*sin(dq1 + q1)
    """
    n_frames = check_scheme(scheme).n_frames if n_frames is None else n_frames
    if not 1 <= n_frames <= scheme.n_frames:
        raise ValueError(f"n_frames: expected 1..{scheme.n_frames}, got {n_frames}")
    real = perturbation_map(scheme)
    q_real = [real[s] for s in scheme.q]
    l_real = [real[s] for s in scheme.l]
    links = [sympy.simplify(T) for T in link_matrices(scheme, q=q_real, l=l_real)[:n_frames]]
    return compose(links, simplify=sympy.simplify)
