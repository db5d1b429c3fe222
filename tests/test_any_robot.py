"""Any serial robot: random schemes and DH tables against an independent numpy product.

The reference here does not use the package's chain: it multiplies the elementary transforms
(Trans, Rot, a slide along an axis; for DH tables the textbook formulas, one 4x4 per factor)
written below with plain numpy, from the same description the package is given.
"""

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course_kin.model.chain import chain_numeric, link_matrices
from course_kin.model.dh import dh_scheme
from course_kin.model.perturbation import derive
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.numeric.pose import pose_function
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import PAPER_POSE_DEG, PAPER_T60_NOMINAL

AXES = ("x", "y", "z")
ANGLES_DEG = (90, -90, 180, 270, 30, -45, 12.5, 0)


# --- the independent elementary transforms -------------------------------------------------

def _R(axis, t):
    c, s = np.cos(t), np.sin(t)
    if axis == "x":
        m = [[1, 0, 0], [0, c, -s], [0, s, c]]
    elif axis == "y":
        m = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    else:
        m = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T = np.eye(4)
    T[:3, :3] = m
    return T


def _P(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def _along(axis, d):
    return _P(*(d * np.eye(3)[AXES.index(axis)]))


def _value(entry, lengths):
    """A number, or a (maybe negated) length name looked up in ``lengths``."""
    if isinstance(entry, str):
        return -lengths[entry[1:]] if entry.startswith("-") else lengths[entry]
    return float(entry)


def reference_links(desc, q, lengths):
    """T_0_i for every link of a description [(kind, axis, offset, rotation_deg)]."""
    T, out, j = np.eye(4), [], 0
    for kind, axis, offset, rotation in desc:
        step = _P(*(_value(e, lengths) for e in offset))
        if kind == "revolute":
            step = step @ _R(axis, q[j])
        elif kind == "prismatic":
            step = step @ _along(axis, q[j])
        j += kind != "fixed"
        if rotation is not None:
            step = step @ _R(rotation[0], np.deg2rad(rotation[1]))
        T = T @ step
        out.append(T)
    return out


def reference_dh(rows, convention, q, lengths):
    """T_0_i for every DH frame, straight from the textbook formula of each convention."""
    T, out, j = np.eye(4), [], 0
    for kind, theta_deg, d, a, alpha_deg in rows:
        theta, alpha = np.deg2rad(theta_deg), np.deg2rad(alpha_deg)
        d, a = _value(d, lengths), _value(a, lengths)
        if kind == "revolute":
            theta = theta + q[j]
        elif kind == "prismatic":
            d = d + q[j]
        j += kind != "fixed"
        if convention == "standard":
            T = T @ _R("z", theta) @ _P(0, 0, d) @ _P(a, 0, 0) @ _R("x", alpha)
        else:
            T = T @ _R("x", alpha) @ _P(a, 0, 0) @ _R("z", theta) @ _P(0, 0, d)
        out.append(T)
    return out


# --- random robots ---------------------------------------------------------------------------

def _random_lengths(rng):
    k = int(rng.integers(1, 5))
    return {f"l{i}": float(rng.uniform(20, 500)) for i in range(k)}


def _random_entry(rng, names):
    r = rng.random()
    if r < 0.3:
        return 0
    if r < 0.55:
        return float(rng.uniform(-300, 300))
    name = str(rng.choice(names))
    return "-" + name if rng.random() < 0.4 else name


def random_scheme(rng):
    """A random scheme of 3..8 links: every kind and axis, fixed rotations, named offsets."""
    lengths = _random_lengths(rng)
    names = list(lengths)
    desc, links, j = [], [], 0
    for _ in range(int(rng.integers(3, 9))):
        kind = str(rng.choice(["revolute", "prismatic", "fixed"], p=[0.5, 0.25, 0.25]))
        axis = None if kind == "fixed" else str(rng.choice(AXES))
        offset = tuple(_random_entry(rng, names) for _ in range(3))
        rotation = None
        if rng.random() < 0.5:
            rotation = (str(rng.choice(AXES)), ANGLES_DEG[int(rng.integers(len(ANGLES_DEG)))])
        if kind != "fixed":
            j += 1
        desc.append((kind, axis, offset, rotation))
        links.append(Link(axis, j if kind != "fixed" else None, offset, kind, rotation))
    if j == 0:  # at least one joint
        return random_scheme(rng)
    scheme = KinematicScheme("random", tuple(links), tuple(names),
                             tuple(lengths.values()))
    return scheme, desc, lengths


def random_dh(rng):
    lengths = _random_lengths(rng)
    names = list(lengths)
    rows = []
    for _ in range(int(rng.integers(2, 5))):
        kind = str(rng.choice(["revolute", "prismatic", "fixed"], p=[0.6, 0.3, 0.1]))
        rows.append((kind, ANGLES_DEG[int(rng.integers(len(ANGLES_DEG)))],
                     _random_entry(rng, names), _random_entry(rng, names),
                     ANGLES_DEG[int(rng.integers(len(ANGLES_DEG)))]))
    if all(r[0] == "fixed" for r in rows):
        return random_dh(rng)
    return rows, lengths


def _joint_values(rng, scheme):
    """Random joint values and errors: radians for revolute joints, mm for prismatic ones."""
    slide = np.array(scheme.prismatic)
    q = np.where(slide, rng.uniform(-200, 200, scheme.n_joints),
                 rng.uniform(-np.pi, np.pi, scheme.n_joints))
    dq = np.where(slide, rng.normal(0, 1.0, scheme.n_joints), rng.normal(0, 0.02,
                                                                         scheme.n_joints))
    dl = rng.normal(0, 1.0, len(scheme.lengths))
    return q, dq, dl


def _real(scheme, lengths, q, dq, dl):
    return q + dq, dict(zip(lengths, np.add(list(lengths.values()), dl), strict=True))


# --- the tests -------------------------------------------------------------------------------

def test_random_schemes_chain_numeric():
    rng = np.random.default_rng(101)
    for _ in range(150):
        scheme, desc, lengths = random_scheme(rng)
        q, dq, dl = _joint_values(rng, scheme)
        ours = chain_numeric(scheme, q, None, dq, dl)
        ref = reference_links(desc, *_real(scheme, lengths, q, dq, dl))
        assert len(ours) == len(ref) == scheme.n_frames
        for T, R in zip(ours, ref, strict=True):
            np.testing.assert_allclose(T, R, rtol=0, atol=1e-9)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_dh_chain_numeric(convention):
    rng = np.random.default_rng(202 if convention == "standard" else 303)
    for _ in range(100):
        rows, lengths = random_dh(rng)
        scheme = dh_scheme("dh", lengths, rows, convention)
        q, dq, dl = _joint_values(rng, scheme)
        ours = chain_numeric(scheme, q, None, dq, dl)
        ref = reference_dh(rows, convention, *_real(scheme, lengths, q, dq, dl))
        assert len(ours) == len(rows) == scheme.n_frames   # one frame per DH row
        for i, R in enumerate(ref):  # frame i of the scheme is DH frame {i}
            np.testing.assert_allclose(ours[i], R, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_random_schemes_pose_function_with_errors():
    """The symbolic model with errors (derive, lambdified) equals the independent product."""
    rng = np.random.default_rng(404)
    for _ in range(10):
        scheme, desc, lengths = random_scheme(rng)
        fks = [pose_function(scheme, frame) for frame in range(1, scheme.n_frames + 1)]
        for _ in range(3):
            q, dq, dl = _joint_values(rng, scheme)
            l = np.array(list(lengths.values()))  # noqa: E741
            ref = reference_links(desc, *_real(scheme, lengths, q, dq, dl))
            for fk, R in zip(fks, ref, strict=True):
                np.testing.assert_allclose(fk(q, l, dq, dl), R, rtol=0, atol=1e-9)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_dh_pose_function_with_errors(convention):
    rng = np.random.default_rng(505 if convention == "standard" else 606)
    for _ in range(6):
        rows, lengths = random_dh(rng)
        scheme = dh_scheme("dh", lengths, rows, convention)
        fk = pose_function(scheme)
        for _ in range(3):
            q, dq, dl = _joint_values(rng, scheme)
            ref = reference_dh(rows, convention, *_real(scheme, lengths, q, dq, dl))
            np.testing.assert_allclose(fk(q, None, dq, dl), ref[-1], rtol=0, atol=1e-9)


def test_prismatic_errors_are_per_joint_in_mm():
    """A slide's error dq adds to q in mm; a DH row's fixed link carries no error of its own."""
    scheme = dh_scheme("slide", {"d0": 100.0}, [("prismatic", 0, "d0", 0, 0),
                                                ("revolute", 0, 0, 50, 0)])
    assert scheme.n_joints == 2 and scheme.joint_kinds == ("prismatic", "revolute")
    assert scheme.joint_units == ("mm", "deg") and scheme.prismatic == (True, False)
    assert [s.name for s in scheme.error_parameters] == ["dq1", "dq2", "dd0"]
    T = pose_function(scheme)([10.0, 0.0], None, [0.5, 0.0], [0.25])
    assert T[2, 3] == pytest.approx(100 + 10 + 0.5 + 0.25, abs=1e-12)


def test_quarter_turns_are_exact():
    link = Link(None, None, (0, 0, 0), "fixed", ("y", -90))
    scheme = KinematicScheme("turn", (Link("z", 1, (0, 0, 0)), link), (), ())
    R = link_matrices(scheme)[1][:3, :3]
    assert R == sp.Matrix([[0, 0, -1], [0, 1, 0], [1, 0, 0]])
    assert all(entry.is_Integer for entry in R)
    half = link_matrices(KinematicScheme("h", (Link(None, None, (0, 0, 0), "fixed", ("z", 30)),),
                                         (), ()))[0]
    assert half[0, 0] == sp.sqrt(3) / 2 and half[1, 0] == sp.Rational(1, 2)


def test_fanuc_unchanged():
    """The FANUC read from its file: the paper's scheme, count_ops and numbers as before."""
    assert fanuc.SCHEME == KinematicScheme(
        name="FANUC LR Mate 100iB",
        links=(Link("z", 1, (0, 0, "l0")), Link("x", 2, (0, "l1", 0)),
               Link("x", 3, (0, 0, "l2")), Link("x", 4, (0, "l3", 0)),
               Link("y", 5, (0, 0, 0)), Link(None, None, (0, "l4", 0))),
        lengths=("l0", "l1", "l2", "l3", "l4"),
        nominal_lengths=(350.0, 150.0, 250.0, 220.0, 225.0),
    )
    assert fanuc.SCHEME.joint_units == ("deg",) * 5
    frames = derive(fanuc.SCHEME, errors=True)
    assert sum(sp.count_ops(T) for T in frames) == 564
    assert sp.count_ops(frames[5][:3, 3]) == 72
    T = pose_function(fanuc.SCHEME)(np.deg2rad(PAPER_POSE_DEG))
    np.testing.assert_allclose(T, PAPER_T60_NOMINAL, atol=6e-5)


# Values recorded ONCE from the Robotics Toolbox for Python 1.5.0 (not a dependency):
#   python3 -m venv /tmp/rtb && /tmp/rtb/bin/pip install roboticstoolbox-python
#   robot = roboticstoolbox.models.DH.Puma560(); T = robot.fkine(np.deg2rad(q_deg)).A
# and printed T[:3, :3] and 1000 * T[:3, 3] (the toolbox works in metres) with repr().
PUMA_RTB = [
    ([0, 0, 0, 0, 0, 0], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [452.1, -150.05, 1103.63]),
    ([0, 90, -90, 0, 0, 0], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [20.3, -150.05, 1535.43]),
    ([0, 45, 180, 0, 45, 0], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
     [596.3031485746155, -150.05, 657.4757323419129]),
    ([10, -20, 30, -40, 50, -60],
     [[-0.21553310377241458, 0.6074516536757772, -0.7645573684327376],
      [-0.9214273868921644, 0.13270027428127842, 0.36518790764584586],
      [0.3232909708966629, 0.7831941813191904, 0.531121287922501]],
     [371.49651876828403, -86.85990361533892, 952.9107478692864]),
    ([-135, 60, -15, 170, -95, 45],
     [[-0.8211312769676662, -0.04088867207556914, 0.5692728190255937],
      [0.1788109119458803, 0.9287846450353004, 0.3246317004171551],
      [-0.5420056122906224, 0.3683574346236919, -0.7553427808637083]],
     [-53.01572657521708, 159.18701845886574, 1365.4627451285587]),
]


@pytest.mark.parametrize("q_deg, R, p", PUMA_RTB)
def test_puma560_against_robotics_toolbox(q_deg, R, p):
    scheme = load_robot(robot_file("puma560"))
    q = np.deg2rad(q_deg)
    for T in (chain_numeric(scheme, q)[-1], pose_function(scheme)(q)):
        np.testing.assert_allclose(T[:3, :3], R, rtol=0, atol=1e-12)
        np.testing.assert_allclose(T[:3, 3], p, rtol=0, atol=1e-9)


def test_lr_mate_200id_home_and_derive():
    """The six-axis arm: home pose from its dimensions; derive with errors agrees with the
    numeric chain (its time, under one second, is measured in benchmarks/bench_derive.py)."""
    scheme = load_robot(robot_file("fanuc_lr_mate_200id"))
    assert scheme.n_joints == 6 and scheme.n_frames == 7
    T = chain_numeric(scheme, np.zeros(6))[-1]
    np.testing.assert_allclose(T[:3, 3], [0, 50 + 335 + 80, 330 + 330 + 35], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0, 1, 0], atol=1e-15)  # z out of the flange
    T_sym = derive(scheme, errors=True)[-1]
    values = dict(zip(scheme.q + scheme.l + scheme.dq + scheme.dl,
                      [0.1, -0.2, 0.3, 0.4, -0.5, 0.6, *scheme.nominal_lengths,
                       *([0.01] * 6), *([0.2] * len(scheme.lengths))], strict=True))
    numeric = np.array(T_sym.xreplace(values).evalf(), dtype=float)
    expected = chain_numeric(scheme, [0.1, -0.2, 0.3, 0.4, -0.5, 0.6],
                             dq=[0.01] * 6, dl=[0.2] * len(scheme.lengths))[-1]
    np.testing.assert_allclose(numeric, expected, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_paper_way_agrees_on_a_slide_with_a_fixed_rotation():
    """derive_paper_way (simplify everything) and derive give the same model for a prismatic
    joint and a quarter-turn fixed rotation."""
    from course_kin.model.perturbation import derive_paper_way

    scheme = KinematicScheme("slide arm", (
        Link("z", 1, (0, 0, "h")),
        Link("x", 2, (0, "-a", 0), "prismatic", ("y", 90)),
        Link(None, None, ("a", 0, 0), "fixed", ("z", -90)),
    ), ("h", "a"), (300.0, 50.0))
    for slow, fast in zip(derive_paper_way(scheme), derive(scheme), strict=True):
        assert sp.simplify(sp.Matrix(slow) - fast) == sp.zeros(4, 4)


def test_no_sympy_at_module_level():
    """chain, dh, robot_files and the robots' modules import sympy only inside functions."""
    import ast
    import importlib

    names = ["course_kin.model.chain", "course_kin.model.dh", "course_kin.model.robot_files",
             "course_kin.robots", "course_kin.robots.fanuc_lr_mate_100ib"]
    for name in names:
        tree = ast.parse(Path(importlib.import_module(name).__file__).read_text("utf-8"))
        for node in tree.body:
            if isinstance(node, ast.Import):
                assert all(not a.name.startswith("sympy") for a in node.names), name
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("sympy"), name


def _urdf_tool_point(q):
    """The LR Mate 200iD's flange centre from the ROS-Industrial description, written apart.

    ros-industrial/fanuc, fanuc_lrmate200id_support/urdf/lrmate200id_macro.xacro: joint origins
    (m) 0.330 z, 0.050 x, 0.330 z, 0.035 z, 0.335 x, 0.080 x, axes z, y, -y, -x, -y, -x; ROS's x
    points forward (our y), its y to the left (our -x).
    """
    steps = [((0, 0, 330), "z", 1), ((50, 0, 0), "y", 1), ((0, 0, 330), "y", -1),
             ((0, 0, 35), "x", -1), ((335, 0, 0), "y", -1), ((80, 0, 0), "x", -1)]
    T = np.eye(4)
    for (offset, axis, sign), angle in zip(steps, q, strict=True):
        T = T @ _P(*offset) @ _R(axis, sign * angle)
    return _R("z", np.pi / 2) @ T  # ROS base axes expressed in ours


def test_lr_mate_200id_against_the_ros_description(rng):
    scheme = load_robot(robot_file("fanuc_lr_mate_200id"))
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        ours = chain_numeric(scheme, q)[-1][:3, 3]
        # our q2, q4, q6 turn about +x, +y, +y: the ROS axes y, -x, -x are our -x, -y, -y
        ros = _urdf_tool_point(q * np.array([1, -1, 1, -1, 1, -1]))
        np.testing.assert_allclose(ours, ros[:3, 3], rtol=0, atol=1e-9)
