"""Substitution that refuses gaps, and vectorised pose functions against the plain chain."""

import warnings

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from course_kin.model.chain import chain_numeric
from course_kin.model.perturbation import derive
from course_kin.numeric.pose import MissingValueError, pose_function, substitute
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import (
    PAPER_DL_MM,
    PAPER_DQ_DEG,
    PAPER_POSE_DEG,
    PAPER_T60_NOMINAL,
    PAPER_T60_REAL,
)

SCHEME = fanuc.SCHEME
q1, l0, x = sp.symbols("q1 l0 x", real=True)


def test_substitute_all_at_once():
    assert substitute(l0 * sp.cos(q1), {"q1": 0, "l0": 350}) == 350
    assert substitute(l0 * sp.cos(q1), {q1: sp.pi, l0: 2}) == -2
    # at once, not one after another: swapping two symbols works
    assert substitute(q1 - l0, {q1: l0, l0: q1}, allow_free=True) == l0 - q1
    # an expression as a value
    assert substitute(sp.cos(q1), {q1: x + 1}, allow_free=True) == sp.cos(x + 1)


def test_substitute_exact_and_float():
    assert substitute(sp.Integer(2) * q1, {"q1": 3}) == 6
    assert isinstance(substitute(q1, {"q1": 3}), sp.Integer)
    assert substitute(q1, {"q1": 0.5}) == sp.Float(0.5)
    assert substitute(q1, {"q1": np.float64(0.25)}) == sp.Float(0.25)


def test_substitute_refuses_missing_symbols_by_name():
    with pytest.raises(MissingValueError, match="^no value given for: l0$"):
        substitute(l0 * sp.cos(q1), {"q1": 0})
    with pytest.raises(MissingValueError, match="^no value given for: l0, q1$"):
        substitute(l0 * sp.cos(q1), {})
    assert issubclass(MissingValueError, ValueError)


def test_substitute_refuses_missing_error_symbols_of_the_model():
    T = derive(SCHEME, errors=True)[5]
    nominal_only = {s: 0.1 for s in SCHEME.q + SCHEME.l}
    names = ", ".join(sorted(s.name for s in SCHEME.dq + SCHEME.dl))
    with pytest.raises(MissingValueError, match=f"^no value given for: {names}$"):
        substitute(T, nominal_only)
    partial = substitute(T, nominal_only, allow_free=True)
    assert partial.free_symbols == set(SCHEME.dq + SCHEME.dl)


def test_substitute_matrix():
    M = sp.Matrix([[q1, l0], [0, 1]])
    assert substitute(M, {"q1": 1, "l0": 2}) == sp.Matrix([[1, 2], [0, 1]])


@pytest.mark.parametrize(
    "values, error, text",
    [
        ({"q1": float("nan")}, ValueError, "q1: expected a finite real number, got float nan"),
        ({"q1": float("inf")}, ValueError, "q1: expected a finite real number"),
        ({"q1": "1"}, TypeError, "q1: expected a real number, got str"),
        ({"q1": None}, TypeError, "q1: expected a real number"),
        ({"q1": 1j}, TypeError, "q1: expected a real number"),
        ({"q1": sp.I}, ValueError, "q1: expected a real sympy expression"),
        ({"2q": 1}, ValueError, "symbol name"),
        ({3: 1}, TypeError, "values: expected symbols or names as keys"),
        ({sp.cos(q1): 1}, TypeError, "values: expected symbols or names as keys"),
    ],
)
def test_substitute_bad_values(values, error, text):
    with pytest.raises(error, match=text):
        substitute(q1, values, allow_free=True)


@pytest.mark.parametrize("bad", [[("q1", 1)], None, "q1=1"])
def test_substitute_values_must_be_a_dict(bad):
    with pytest.raises(TypeError, match="values: expected a dict"):
        substitute(q1, bad)


def _random_inputs(rng, n):
    return (
        rng.uniform(-np.pi, np.pi, (n, 5)),
        rng.uniform(50, 500, (n, 5)),
        rng.normal(0, 0.02, (n, 5)),
        rng.normal(0, 1.0, (n, 5)),
    )


@pytest.mark.parametrize("frame", [1, 2, 3, 4, 5, 6])
def test_pose_function_every_frame_matches_chain(frame, rng):
    fk = pose_function(SCHEME, frame)
    q, lengths, dq, dl = _random_inputs(rng, 25)
    batch = fk(q, lengths, dq, dl)
    nominal = fk(q, lengths)
    assert batch.shape == (25, 4, 4) and batch.dtype == np.float64
    for k in range(25):
        np.testing.assert_allclose(
            batch[k], chain_numeric(SCHEME, q[k], lengths[k], dq[k], dl[k])[frame - 1], atol=1e-9
        )
        np.testing.assert_allclose(
            nominal[k], chain_numeric(SCHEME, q[k], lengths[k])[frame - 1], atol=1e-9
        )


def test_pose_function_against_independent_model(fanuc_reference, rng):
    fk = pose_function(SCHEME)
    q, lengths, dq, dl = _random_inputs(rng, 40)
    batch = fk(q, lengths, dq, dl)
    for k in range(40):
        np.testing.assert_allclose(
            batch[k], fanuc_reference(q[k], lengths[k], dq[k], dl[k])[5], rtol=0, atol=1e-9
        )


def test_pose_function_defaults_and_broadcasting(rng):
    fk = pose_function(SCHEME)
    q = np.deg2rad(PAPER_POSE_DEG)
    single = fk(q)
    assert single.shape == (4, 4)
    np.testing.assert_allclose(single, PAPER_T60_NOMINAL, atol=6e-5)
    np.testing.assert_allclose(fk(q, SCHEME.nominal_lengths), single, atol=0)
    # zero errors given explicitly = no errors
    np.testing.assert_allclose(fk(q, dq=np.zeros(5)), single, atol=1e-12)
    np.testing.assert_allclose(fk(q, dl=np.zeros(5)), single, atol=1e-12)
    # one error vector for a whole batch of poses
    qs = rng.uniform(-1, 1, (6, 5))
    dq = np.full(5, 0.01)
    out = fk(qs, dq=dq)
    for k in range(6):
        np.testing.assert_allclose(out[k], fk(qs[k], dq=dq), atol=1e-12)
    # one pose, a batch of lengths
    ls = rng.uniform(100, 300, (3, 5))
    assert fk(q, ls).shape == (3, 4, 4)
    np.testing.assert_array_equal(out[:, 3], np.tile([0, 0, 0, 1.0], (6, 1)))
    assert fk(np.zeros((0, 5))).shape == (0, 4, 4)


def test_pose_function_paper_case():
    fk = pose_function(SCHEME)
    real = fk(
        np.deg2rad(PAPER_POSE_DEG), SCHEME.nominal_lengths,
        np.deg2rad(PAPER_DQ_DEG), PAPER_DL_MM,
    )
    np.testing.assert_allclose(real, PAPER_T60_REAL, atol=6e-5)


@pytest.mark.parametrize("bad", [0, 7, -1, 2.0, "6", True])
def test_pose_function_bad_frame(bad):
    with pytest.raises(ValueError, match=r"frame: expected an integer 1\.\.6, got"):
        pose_function(SCHEME, bad)


@pytest.mark.parametrize(
    "args, kwargs, error, text",
    [
        (([0, 0, 0, 0],), {}, ValueError, r"q: expected shape \(\.\.\., 5\), got shape \(4,\)"),
        ((np.zeros((2, 3, 5)),), {}, ValueError, "expected one pose or a batch"),
        (([0, 0, np.nan, 0, 0],), {}, ValueError, "q: expected finite numbers"),
        (("abcde",), {}, TypeError, "q: expected numbers"),
        ((np.zeros(5),), {"l": [1, 2, 3, 4]}, ValueError, "l: expected shape"),
        ((np.zeros(5),), {"dq": [0, 0, 0, 0, np.inf]}, ValueError, "dq: expected finite"),
        ((np.zeros(5),), {"dl": [None] * 5}, TypeError, "dl: expected real numbers"),
        ((np.zeros((3, 5)),), {"l": np.ones((4, 5))}, ValueError,
         r"same number of rows N .*q \(3, 5\), l \(4, 5\)"),
    ],
)
def test_pose_function_bad_input(args, kwargs, error, text):
    with pytest.raises(error, match=text):
        pose_function(SCHEME)(*args, **kwargs)


CODE = "__import__('pathlib').Path({path!r}).touch() or l0"


@pytest.mark.parametrize("expr", [CODE, CODE.encode(), ["l0"], None, True])
def test_substitute_never_evaluates_text(expr, tmp_path):
    marker = tmp_path / "ran"
    if isinstance(expr, str | bytes):
        expr = type(expr)(CODE.format(path=str(marker)), *(("ascii",) if isinstance(expr, bytes)
                                                            else ()))
    with pytest.raises(TypeError, match="^expr: expected a sympy expression, got "):
        substitute(expr, {"l0": 1})
    assert not marker.exists()


def test_substitute_refuses_code_in_keys_and_values(tmp_path):
    marker = tmp_path / "ran"
    code = CODE.format(path=str(marker))
    with pytest.raises(ValueError, match="^symbol name: expected letters, digits or _"):
        substitute(l0, {code: 1})
    with pytest.raises(TypeError, match="^l0: expected a real number, got str"):
        substitute(l0, {"l0": code})
    with pytest.raises(TypeError, match="^l0: expected a real number, got str"):
        substitute(l0, {l0: code})
    assert not marker.exists()


def test_substitute_plain_numbers_as_expr():
    assert substitute(2, {}) == 2
    assert substitute(0.5, {"q1": 1}) == sp.Float(0.5)


def test_pose_function_refuses_a_non_scheme():
    with pytest.raises(TypeError, match="^scheme: expected a KinematicScheme, got str 'fanuc'$"):
        pose_function("fanuc")
    with pytest.raises(TypeError, match="^scheme: expected a KinematicScheme, got NoneType"):
        pose_function(None, 6)


@pytest.mark.parametrize("kwargs", [
    {"l": [1e308] * 5},
    {"l": [1e308] * 5, "dq": np.zeros(5)},
    {"dl": [1.7e308] * 5},
])
def test_pose_function_refuses_a_non_finite_result(kwargs):
    fk = pose_function(SCHEME)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning leaks out either
        with pytest.raises(ValueError, match=r"^T_0_6: expected a finite result, got infinity"):
            fk(np.deg2rad(PAPER_POSE_DEG), **kwargs)
        with pytest.raises(ValueError, match=r"^T_0_6: expected a finite result"):
            fk(np.zeros((3, 5)), **kwargs)


def test_pose_function_large_but_finite_is_returned():
    big = pose_function(SCHEME)(np.zeros(5), [1e300] * 5)
    assert np.all(np.isfinite(big)) and big[2, 3] == pytest.approx(2e300)


def test_pose_function_single_pose_matches_independent_model(fanuc_reference):
    q = np.deg2rad(PAPER_POSE_DEG)
    dq, dl = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
    fk = pose_function(SCHEME)
    for frame in range(1, 7):
        ref = fanuc_reference(q, SCHEME.nominal_lengths, dq, dl)[frame - 1]
        np.testing.assert_allclose(pose_function(SCHEME, frame)(q, None, dq, dl), ref,
                                   rtol=0, atol=1e-12)
    assert fk(q).shape == (4, 4)


poses = st.lists(st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False), min_size=5, max_size=5)
small = st.lists(st.floats(-0.05, 0.05, allow_nan=False), min_size=5, max_size=5)
lengths = st.lists(st.floats(10.0, 1000.0, allow_nan=False), min_size=5, max_size=5)


@settings(max_examples=30, deadline=None)
@given(poses, small, small, lengths, st.integers(0, 6))
def test_one_pose_equals_the_same_pose_in_a_batch(q, dq, dl, l, row):  # noqa: E741
    fk = pose_function(SCHEME)
    rng = np.random.default_rng(row)
    qs, dqs, dls = (rng.uniform(-1, 1, (7, 5)) for _ in range(3))
    qs[row], dqs[row], dls[row] = q, dq, dl
    np.testing.assert_allclose(fk(qs, l, dqs, dls)[row], fk(q, l, dq, dl), rtol=0, atol=1e-9)
    np.testing.assert_allclose(fk(qs, l)[row], fk(q, l), rtol=0, atol=1e-9)


@pytest.mark.parametrize("frame", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_pose_function_names_a_non_finite_input_for_every_frame(frame, bad):
    """Whether or not T_0_frame depends on it, a NaN or infinity is refused by name."""
    fk = pose_function(SCHEME, frame)
    good = {"q": np.full((3, 5), 0.1), "l": np.full(5, 100.0), "dq": np.zeros((3, 5)),
            "dl": np.zeros(5)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in good:
            for k in range(5):
                args = {key: value.copy() for key, value in good.items()}
                args[name][..., k] = bad
                with pytest.raises(ValueError, match=f"^{name}: expected finite numbers"):
                    fk(**args)
                if name in ("q", "l"):
                    nominal = {key: args[key] for key in ("q", "l")}
                    with pytest.raises(ValueError, match=f"^{name}: expected finite numbers"):
                        fk(**nominal)
