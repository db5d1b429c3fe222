"""The error-augmented model: symbolic equals numeric, compactness, caching, the paper's way."""

import numpy as np
import pytest
import sympy as sp

from course_kin.model.chain import chain_numeric, compose, link_matrices
from course_kin.model.perturbation import contract, derive, derive_paper_way, perturbation_map
from course_kin.numeric.pose import substitute
from course_kin.robots import fanuc_lr_mate_100ib as fanuc

SCHEME = fanuc.SCHEME


def _values(q, lengths, dq=None, dl=None):
    vals = dict(zip(SCHEME.q, q, strict=True)) | dict(zip(SCHEME.l, lengths, strict=True))
    if dq is not None:
        vals |= dict(zip(SCHEME.dq, dq, strict=True)) | dict(zip(SCHEME.dl, dl, strict=True))
    return {k: float(v) for k, v in vals.items()}


def _evaluate(T, values):
    return np.array(sp.Matrix(substitute(T, values)).evalf(20).tolist(), dtype=float)


def test_derive_shape_and_types():
    for errors in (True, False):
        frames = derive(SCHEME, errors=errors)
        assert isinstance(frames, tuple) and len(frames) == 6
        for T in frames:
            assert isinstance(T, sp.ImmutableMatrix) and T.shape == (4, 4)
            assert list(T[3, :]) == [0, 0, 0, 1]


def test_derive_free_symbols():
    nominal = set(SCHEME.q + SCHEME.l)
    everything = nominal | set(SCHEME.dq + SCHEME.dl)
    assert set().union(*(T.free_symbols for T in derive(SCHEME, errors=False))) == nominal
    assert set().union(*(T.free_symbols for T in derive(SCHEME, errors=True))) == everything
    # frame 6 depends on every parameter; frame 1 only on q1, l0 and their errors
    assert derive(SCHEME)[5].free_symbols == everything
    q1, l0 = SCHEME.q[0], SCHEME.l[0]
    assert derive(SCHEME)[0].free_symbols == {q1, l0, SCHEME.dq[0], SCHEME.dl[0]}
    assert all(s.is_real for s in derive(SCHEME)[5].free_symbols)


def test_derive_is_cached():
    assert derive(SCHEME, errors=True) is derive(SCHEME, errors=True)
    assert derive(SCHEME, errors=False) is derive(SCHEME, errors=False)
    assert derive(SCHEME, True) is not derive(SCHEME, False)


def test_error_model_equals_the_independent_model_at_random_errors(fanuc_reference):
    """Every frame of the error model, evaluated at random poses, lengths and errors, equals
    the plain-numpy model of tests/conftest.py (typed from the paper's scheme)."""
    rng = np.random.default_rng(2025)
    frames = derive(SCHEME, errors=True)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, 5)
        lengths = np.array(SCHEME.nominal_lengths) * rng.uniform(0.5, 1.5, 5)
        dq = rng.uniform(-0.05, 0.05, 5)
        dl = rng.uniform(-2.0, 2.0, 5)
        expected = fanuc_reference(q, lengths, dq, dl)
        values = _values(q, lengths, dq, dl)
        for T, E in zip(frames, expected, strict=True):
            np.testing.assert_allclose(_evaluate(T, values), E, atol=1e-10)


@pytest.mark.parametrize("errors", [True, False])
def test_symbolic_equals_numeric_every_frame(errors, rng):
    for _ in range(4):
        q = rng.uniform(-np.pi, np.pi, 5)
        lengths = rng.uniform(50, 500, 5)
        dq = rng.normal(0, 0.05, 5) if errors else None
        dl = rng.normal(0, 2.0, 5) if errors else None
        values = _values(q, lengths, dq, dl)
        numeric = chain_numeric(SCHEME, q, lengths, dq, dl)
        for T_sym, T_num in zip(derive(SCHEME, errors=errors), numeric, strict=True):
            np.testing.assert_allclose(_evaluate(T_sym, values), T_num, rtol=0, atol=1e-9)


def test_symbolic_equals_independent_reference(fanuc_reference, rng):
    q = rng.uniform(-np.pi, np.pi, 5)
    lengths = rng.uniform(50, 500, 5)
    dq, dl = rng.normal(0, 0.05, 5), rng.normal(0, 2.0, 5)
    values = _values(q, lengths, dq, dl)
    ref = fanuc_reference(q, lengths, dq, dl)
    for T_sym, T_ref in zip(derive(SCHEME), ref, strict=True):
        np.testing.assert_allclose(_evaluate(T_sym, values), T_ref, rtol=0, atol=1e-9)


def test_symbolic_equals_plain_product():
    """derive() is the plain, unsimplified product of the link matrices, only shorter."""
    plain = compose(link_matrices(SCHEME))
    for T_fast, T_plain in zip(derive(SCHEME, errors=False), plain, strict=True):
        diff = sp.Matrix(T_fast - T_plain).applyfunc(lambda e: sp.expand(sp.expand_trig(e)))
        assert diff == sp.zeros(4, 4)


def test_compact_as_the_paper():
    """count_ops of the position column p6 is at most 80 (the paper's printed p6 has 72)."""
    p6 = derive(SCHEME, errors=True)[5][:3, 3]
    assert sp.count_ops(p6) <= 80
    total = sum(sp.count_ops(T) for T in derive(SCHEME, errors=True))
    assert total <= 600
    # the angle sums are contracted as in the paper
    assert sp.sin(sum(SCHEME.q[1:4]) + sum(SCHEME.dq[1:4])) in p6[2].atoms(sp.sin)


def test_papers_p6_z():
    q1, q2, q3, q4, q5 = (q + d for q, d in zip(SCHEME.q, SCHEME.dq, strict=True))
    l0, l1, l2, l3, l4 = (v + d for v, d in zip(SCHEME.l, SCHEME.dl, strict=True))
    z = l0 + sp.sin(q2 + q3) * l3 + sp.cos(q2) * l2 + sp.sin(q2 + q3 + q4) * l4
    assert sp.expand(derive(SCHEME)[5][2, 3] - z) == 0


def test_derive_paper_way_first_frames_equal():
    """The paper's way for 2 frames (fast enough here) gives the same matrices."""
    slow = derive_paper_way(SCHEME, n_frames=2)
    assert len(slow) == 2
    for T_slow, T_fast in zip(slow, derive(SCHEME, errors=True)[:2], strict=True):
        assert sp.simplify(sp.Matrix(T_slow) - T_fast) == sp.zeros(4, 4)


@pytest.mark.parametrize("bad", [0, 7, -1])
def test_derive_paper_way_bad_frames(bad):
    with pytest.raises(ValueError, match=r"n_frames: expected 1\.\.6, got"):
        derive_paper_way(SCHEME, n_frames=bad)


def test_derive_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
        derive("FANUC")


def test_contract():
    a, b, c = sp.symbols("a b c", real=True)
    assert contract(sp.cos(a) * sp.cos(b) - sp.sin(a) * sp.sin(b)) == sp.cos(a + b)
    assert contract(sp.sin(a) * sp.cos(b) + sp.cos(a) * sp.sin(b)) == sp.sin(a + b)
    assert contract(c * sp.cos(a) * sp.cos(b) - c * sp.sin(a) * sp.sin(b)) == c * sp.cos(a + b)
    assert contract(sp.Integer(0)) == 0


def test_perturbation_map():
    rv = perturbation_map(SCHEME)
    assert len(rv) == 10
    assert rv[SCHEME.q[2]] == SCHEME.q[2] + SCHEME.dq[2]
    assert rv[SCHEME.l[4]] == SCHEME.l[4] + SCHEME.dl[4]
    assert set(rv) == set(SCHEME.q + SCHEME.l)


def test_perturbation_map_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str 'FANUC'"):
        perturbation_map("FANUC")
