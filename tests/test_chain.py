"""The kinematic scheme as data, link matrices, composition and the plain numeric chain."""

import numpy as np
import pytest
import sympy as sp

from course_kin.model.chain import chain_numeric, compose, link_matrices
from course_kin.model.rotations import rotx, roty, rotz
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.model.symbols import symbol
from course_kin.model.transforms import check_situation, situation
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import (
    PAPER_DL_MM,
    PAPER_DQ_DEG,
    PAPER_LENGTHS_MM,
    PAPER_POSE_DEG,
    PAPER_T60_NOMINAL,
)

SCHEME = fanuc.SCHEME


def test_fanuc_scheme_is_the_papers(fanuc_reference, rng):
    """The FANUC's scheme, read from its robot file, gives the paper's links T10..T65 (typed
    independently in tests/conftest.py) at random joint values, lengths and errors, and its
    'paper' preset holds the paper's program pose and errors (typed from the paper here)."""
    assert SCHEME.n_joints == 5 and SCHEME.n_frames == 6
    assert SCHEME.lengths == ("l0", "l1", "l2", "l3", "l4")
    assert SCHEME.nominal_lengths == PAPER_LENGTHS_MM
    for _ in range(20):
        q, dq = rng.uniform(-np.pi, np.pi, 5), rng.normal(0, 0.01, 5)
        l, dl = rng.uniform(50, 500, 5), rng.normal(0, 1, 5)  # noqa: E741
        for ours, theirs in zip(chain_numeric(SCHEME, q, l, dq, dl),
                                fanuc_reference(q, l, dq, dl), strict=True):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)
    preset = next(p for p in SCHEME.presets if p.name == "paper")
    assert preset.q == PAPER_POSE_DEG and preset.dq == PAPER_DQ_DEG and preset.dl == PAPER_DL_MM


def test_scheme_symbols():
    names = [s.name for s in SCHEME.q + SCHEME.l + SCHEME.dq + SCHEME.dl]
    assert names == (
        [f"q{i}" for i in range(1, 6)] + [f"l{i}" for i in range(5)]
        + [f"dq{i}" for i in range(1, 6)] + [f"dl{i}" for i in range(5)]
    )
    assert all(s.is_real for s in SCHEME.error_parameters)
    assert SCHEME.error_parameters == SCHEME.dq + SCHEME.dl
    assert SCHEME.q[0] == symbol("q1") == sp.Symbol("q1", real=True)


def test_link_matrices_are_the_papers():
    q1, q2, q3, q4, q5 = SCHEME.q
    l0, l1, l2, l3, l4 = SCHEME.l
    expected = [
        situation(rotz(q1), [0, 0, l0]),
        situation(rotx(q2), [0, l1, 0]),
        situation(rotx(q3), [0, 0, l2]),
        situation(rotx(q4), [0, l3, 0]),
        situation(roty(q5), [0, 0, 0]),
        situation(sp.eye(3), [0, l4, 0]),
    ]
    assert link_matrices(SCHEME) == expected


def test_link_matrices_with_replacements():
    real_q = [q + d for q, d in zip(SCHEME.q, SCHEME.dq, strict=True)]
    real_l = [v + d for v, d in zip(SCHEME.l, SCHEME.dl, strict=True)]
    T10 = link_matrices(SCHEME, q=real_q, l=real_l)[0]
    assert T10[0, 0] == sp.cos(SCHEME.q[0] + SCHEME.dq[0])
    assert T10[2, 3] == SCHEME.l[0] + SCHEME.dl[0]


def test_link_matrices_wrong_counts():
    with pytest.raises(ValueError, match="expected 5 joint and 5 length values, got 4 and 5"):
        link_matrices(SCHEME, q=SCHEME.q[:4])
    with pytest.raises(ValueError, match="got 5 and 6"):
        link_matrices(SCHEME, l=SCHEME.l + (sp.Symbol("x"),))


def test_compose_numeric_and_symbolic():
    rng = np.random.default_rng(7)
    mats = [situation(rotz(t), rng.normal(size=3)) for t in rng.normal(size=4)]
    frames = compose(mats)
    assert len(frames) == 4
    np.testing.assert_allclose(frames[-1], mats[0] @ mats[1] @ mats[2] @ mats[3], atol=1e-12)
    np.testing.assert_array_equal(frames[0], mats[0])
    a, b = sp.symbols("a b", real=True)
    sym = compose([situation(rotz(a), [1, 0, 0]), situation(rotz(b), [1, 0, 0])],
                  simplify=sp.simplify)
    assert sym[1][0, 3] == sp.cos(a) + 1
    assert sym[1][0, 0] == sp.cos(a + b)
    assert compose([]) == []


def test_chain_numeric_against_independent_model(fanuc_reference, rng):
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 5)
        lengths = rng.uniform(10, 600, 5)
        dq = rng.normal(0, 0.02, 5)
        dl = rng.normal(0, 1.0, 5)
        ours = chain_numeric(SCHEME, q, lengths, dq, dl)
        ref = fanuc_reference(q, lengths, dq, dl)
        assert len(ours) == 6
        for T, R in zip(ours, ref, strict=True):
            assert T.dtype == np.float64
            np.testing.assert_allclose(T, R, rtol=0, atol=1e-9)
            check_situation(T)


def test_chain_numeric_defaults(fanuc_reference):
    q = np.deg2rad(PAPER_POSE_DEG)
    ours = chain_numeric(SCHEME, q)
    ref = fanuc_reference(q, SCHEME.nominal_lengths)
    np.testing.assert_allclose(ours[-1], ref[-1], atol=1e-9)
    np.testing.assert_allclose(ours[-1], PAPER_T60_NOMINAL, atol=6e-5)


def test_chain_numeric_home_pose():
    """All joints at zero: the arm points along y and up along z."""
    frames = chain_numeric(SCHEME, np.zeros(5))
    origins = [T[:3, 3].tolist() for T in frames]
    assert origins == [
        [0, 0, 350], [0, 150, 350], [0, 150, 600], [0, 370, 600], [0, 370, 600], [0, 595, 600]
    ]


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        ({"q": [0, 0, 0, 0]}, ValueError, r"q: expected shape \(\.\.\., 5\), got shape \(4,\)"),
        ({"q": np.zeros((2, 5))}, ValueError, "one pose"),
        ({"q": [0, 0, np.nan, 0, 0]}, ValueError, "q: expected finite numbers"),
        ({"q": "00000"}, TypeError, "q: expected numbers"),
        ({"q": np.zeros(5), "l": [1, 2, 3]}, ValueError, "l: expected shape"),
        ({"q": np.zeros(5), "dq": [0, 0, 0, np.inf, 0]}, ValueError, "dq: expected finite"),
        ({"q": np.zeros(5), "dl": ["a"] * 5}, TypeError, "dl: expected real numbers"),
        ({"q": [sp.Symbol("x")] * 5}, TypeError, "q: expected"),
    ],
)
def test_chain_numeric_bad_input(kwargs, error, text):
    with pytest.raises(error, match=text):
        chain_numeric(SCHEME, **kwargs)


def test_generic_planar_arm():
    arm = KinematicScheme(
        name="planar 2R",
        links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)), Link(None, None, ("l2", 0, 0))),
        lengths=("l1", "l2"),
        nominal_lengths=(2.0, 1.0),
    )
    assert arm.n_joints == 2 and arm.n_frames == 3
    t1, t2 = 0.4, -1.1
    tip = chain_numeric(arm, [t1, t2])[-1][:3, 3]
    np.testing.assert_allclose(
        tip, [2 * np.cos(t1) + np.cos(t1 + t2), 2 * np.sin(t1) + np.sin(t1 + t2), 0], atol=1e-12
    )
    frames = compose(link_matrices(arm))
    assert sp.simplify(frames[-1][1, 3] - (arm.l[0] * sp.sin(arm.q[0])
                                           + arm.l[1] * sp.sin(arm.q[0] + arm.q[1]))) == 0


def test_old_links_are_revolute_or_fixed():
    assert Link("z", 1, (0, 0, 0)).kind == "revolute"
    assert Link(None, None, (0, 0, 0)).kind == "fixed"
    assert Link("z", 1, (0, 0, 0)) == Link("z", 1, (0, 0, 0), "revolute", None)
    assert SCHEME.joint_kinds == ("revolute",) * 5 and SCHEME.prismatic == (False,) * 5


def test_prismatic_link_and_fixed_rotation():
    """Trans(offset) . Motion . Rot: the slide adds to the offset, the rotation comes last."""
    arm = KinematicScheme(
        name="slide", lengths=("h",), nominal_lengths=(5.0,),
        links=(Link("y", 1, ("h", 0, 0), "prismatic", ("z", 90)),
               Link("x", 2, (1, 0, 0), "revolute", ("x", -90))),
    )
    T1, T2 = link_matrices(arm)
    q1, q2 = arm.q
    assert T1 == situation(rotz(sp.pi / 2), [arm.l[0], q1, 0])
    assert T2 == situation(rotx(q2) @ rotx(-sp.pi / 2), [1, 0, 0])
    frames = chain_numeric(arm, [2.0, 0.3], dq=[0.5, 0.0])
    np.testing.assert_allclose(frames[0][:3, 3], [5.0, 2.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(frames[1][:3, 3], [5.0, 3.5, 0.0], atol=1e-12)  # {1}'s x is y


def test_negative_length_offset():
    arm = KinematicScheme(
        name="neg", links=(Link("x", 1, (0, "-a", 0)),), lengths=("a",), nominal_lengths=(3.0,)
    )
    assert link_matrices(arm)[0][1, 3] == -arm.l[0]
    np.testing.assert_allclose(chain_numeric(arm, [0.0])[0][:3, 3], [0, -3, 0])


@pytest.mark.parametrize(
    "args, text",
    [
        (("w", 1, (0, 0, 0)), "Link axis: expected 'x', 'y', 'z', a vector or None, got 'w'"),
        (("x", None, (0, 0, 0)), "a joint needs both an axis and a joint number"),
        ((None, 1, (0, 0, 0)), "a joint needs both"),
        (("x", 0, (0, 0, 0)), "Link joint: expected a joint number >= 1, got 0"),
        (("x", 1.0, (0, 0, 0)), "Link joint: expected a joint number"),
        (("x", 1, (0, 0)), "Link offset: expected a tuple of 3 entries"),
        (("x", 1, [0, 0, 0]), "Link offset: expected a tuple of 3 entries"),
        (("x", 1, (0, float("nan"), 0)), "Link offset: expected finite numbers"),
        (("x", 1, (0, True, 0)), "Link offset: expected finite numbers"),
        (("x", True, (0, 0, 0)), "Link joint: expected a joint number"),
        (("x", 1, (0, 0, 0), "spherical"), "Link kind: expected 'revolute', 'prismatic' or"),
        (("x", 1, (0, 0, 0), "fixed"), "a fixed link needs no axis and no joint number"),
        ((None, None, (0, 0, 0), "prismatic"), "a prismatic link needs an axis and a joint"),
        ((None, None, (0, 0, 0), "fixed", ("w", 90)), "Link rotation_deg: expected"),
        ((None, None, (0, 0, 0), "fixed", ("x", "90")), "Link rotation_deg: expected"),
        ((None, None, (0, 0, 0), "fixed", ("x", float("inf"))), "Link rotation_deg: expected"),
        ((None, None, (0, 0, 0), "fixed", "x"), "Link rotation_deg: expected"),
    ],
)
def test_bad_link(args, text):
    with pytest.raises(ValueError, match=text):
        Link(*args)


@pytest.mark.parametrize(
    "kwargs, text",
    [
        ({"lengths": ("a",), "nominal_lengths": (1.0, 2.0)}, "1 length names but 2 nominal values"),
        ({"lengths": ("a",), "nominal_lengths": (0.0,)}, "must be finite and non-zero"),
        ({"lengths": ("a",), "nominal_lengths": (float("nan"),)}, "must be finite and non-zero"),
        ({"links": (Link("x", 2, (0, 0, 0)),)}, r"joints must be numbered 1, 2, \.\.\. in order"),
        ({"links": (Link("x", 1, (0, "b", 0)),)}, "offset 'b' names no length"),
        ({"lengths": ("a", "a"), "nominal_lengths": (1.0, 1.0)}, "length names must differ"),
        ({"lengths": ("q1",)}, "length name 'q1' clashes with a joint or error symbol"),
        ({"lengths": ("dq1",)}, "length name 'dq1' clashes"),
        ({"lengths": ("sin",)}, "length name 'sin' is a Python or numpy name"),
        ({"lengths": ("sum",)}, "length name 'sum' is a Python or numpy name"),
        ({"lengths": ("lambda",)}, "length name 'lambda' is a Python or numpy name"),
        ({"lengths": ("a", "da"), "nominal_lengths": (1.0, 1.0)}, "length name 'da' clashes"),
    ],
)
def test_bad_scheme(kwargs, text):
    base = {"name": "bad", "links": (Link("x", 1, (0, 0, 0)),), "lengths": ("a",),
            "nominal_lengths": (1.0,)}
    base.update(kwargs)
    with pytest.raises(ValueError, match=text):
        KinematicScheme(**base)


def test_symbols_made_in_one_place():
    from course_kin.model.symbols import error_symbols, joint_symbols, length_symbols

    assert joint_symbols(3) == sp.symbols("q1:4", real=True)
    assert length_symbols(2) == sp.symbols("l0:2", real=True)
    assert error_symbols(length_symbols(2)) == sp.symbols("dl0:2", real=True)
    assert symbol("q1") != sp.Symbol("q1")  # assumptions are part of a symbol's identity
    for bad in ("2x", "", "q 1", "q-1", None, 1):
        with pytest.raises(ValueError, match="symbol name: expected letters, digits or _"):
            symbol(bad)
