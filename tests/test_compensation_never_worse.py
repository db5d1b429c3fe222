"""Compensation never returns a command worse than the uncorrected one, in position or in
orientation, and flags a large joint move.

Checked on the PUMA 560 with an independent standard Denavit-Hartenberg product written here
(T = Rz(theta) Tz(d) Tx(a) Rx(alpha), the table of robots/puma560.toml), at random poses,
including poses near the wrist singularity (q5 = 0) where an unguarded correction swung the
wrist.
"""

import numpy as np

from course_kin import load_robot, robot_file
from course_kin.analysis.compensation import LARGE_MOVE_DEG, compensate
from course_kin.cli.main import main

PUMA = load_robot(robot_file("puma560"))
D1, A2, D3, A3, D4 = 671.83, 431.8, 150.05, 20.3, 431.8
ALPHA = np.deg2rad([90, 0, -90, 90, -90, 0])


def _puma(q, dq=None, dl=None):
    dq = np.zeros(6) if dq is None else dq
    d1, a2, d3, a3, d4 = np.array([D1, A2, D3, A3, D4]) + (0.0 if dl is None else dl)
    d = [d1, 0, d3, d4, 0, 0]
    a = [0, a2, a3, 0, 0, 0]
    T = np.eye(4)
    for i, t in enumerate(np.add(q, dq)):
        ct, st, ca, sa = np.cos(t), np.sin(t), np.cos(ALPHA[i]), np.sin(ALPHA[i])
        T = T @ np.array([[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st],
                          [0, sa, ca, d[i]], [0, 0, 0, 1]])
    return T


def _errors(q, c, dq, dl):
    nominal, reached = _puma(q), _puma(c, dq, dl)
    pos = np.linalg.norm(reached[:3, 3] - nominal[:3, 3])
    C = reached[:3, :3] @ nominal[:3, :3].T
    ang = np.arccos(np.clip((np.trace(C) - 1) / 2, -1, 1))
    return pos, ang


def test_the_independent_model_is_the_puma_of_the_package():
    from course_kin import pose_function

    q = np.random.default_rng(0).uniform(-np.pi, np.pi, 6)
    np.testing.assert_allclose(pose_function(PUMA)(q[None])[0], _puma(q), atol=1e-9)


def test_no_corrected_command_is_worse_than_the_uncorrected_one():
    rng = np.random.default_rng(1)
    dq = np.deg2rad(rng.normal(0, 0.2, 6))
    dl = rng.normal(0, 0.5, 5)
    q = rng.uniform(-np.pi, np.pi, (300, 6))
    q[:40, 4] = rng.normal(0, 1e-3, 40)                      # at the wrist singularity
    result = compensate(PUMA, q, dq, dl)
    for qi, ci in zip(q, result.command, strict=True):
        before, after = _errors(qi, qi, dq, dl), _errors(qi, ci, dq, dl)
        assert after[0] <= before[0] + 1e-6 and after[1] <= before[1] + 1e-9
    moved = np.rad2deg(np.max(np.abs(result.command - q), axis=1))
    np.testing.assert_array_equal(result.large_move, moved > LARGE_MOVE_DEG)


def test_a_large_move_is_one_warning_line(tmp_path, capsys):
    q = ["10", "20", "30", "40", "0.0001", "60"]
    errors = ["--dq", "0.3", "-0.2", "0.1", "0.4", "-0.3", "0.2",
              "--dl", "0.5", "-0.4", "0.3", "0.2", "0.1"]
    code = main(["compensate", "--robot", "puma560", "--q", *q, *errors, "--json"])
    out, err = capsys.readouterr()
    import json

    record = json.loads(out)
    assert code == 0
    assert (err.count("warning: the correction moves a joint") == 1) == record["large_move"]


def _wrapped(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def test_the_command_is_the_nearest_exact_one_within_the_limits(tmp_path):
    """q4 at 99.9 deg of a +-100 deg range, the robot's J4 reading 0.3 deg high: the natural
    correction (q4 = 100.2) leaves the range; the wrist's other solution (the real angles
    q4 - 180, -q5, q6 + 180: the same tool pose) is inside, and is what comes back."""
    from scipy.optimize import least_squares

    text = robot_file("puma560").read_text()
    rows = text.split("[[dh]]")
    rows[4] = rows[4].rstrip("\n") + "\nlimits = [-100, 100]\n\n"
    path = tmp_path / "puma_limited.toml"
    path.write_text("[[dh]]".join(rows))
    limited = load_robot(path)
    q = np.radians([20.0, 30.0, -40.0, 99.9, 35.0, 10.0])
    dq = np.radians([0.1, -0.1, 0.05, -0.3, 0.1, 0.05])
    dl = np.array([0.2, -0.1, 0.1, 0.05, -0.2])
    result = compensate(limited, q, dq, dl)
    c = result.command
    assert result.exact and result.within_limits and np.radians(-100) <= c[3] <= np.radians(100)
    before, after = _errors(q, q, dq, dl), _errors(q, c, dq, dl)
    assert after[0] < 1e-6 and after[1] < 1e-9 < before[1]
    # the natural solution, found here with scipy on the independent model, then flipped
    def residual(x):
        T, N = _puma(x, dq, dl), _puma(q)
        return np.concatenate([T[:3, 3] - N[:3, 3], 500 * (T[:3, :3] - N[:3, :3]).ravel()])

    natural = least_squares(residual, q - dq, xtol=1e-15, ftol=1e-15).x
    assert natural[3] > np.radians(100)
    flipped = natural + [0, 0, 0, -np.pi, 0, np.pi]
    flipped[4] = -(natural[4] + dq[4]) - dq[4]              # the real joint's angle turns sign
    assert np.abs(_wrapped(c - flipped)).max() < 1e-6


def _independent_ratio(q, dq, dl):
    """Smallest over largest singular value of the independent model's joint Jacobian (finite
    differences; orientation as small rotations times 500 mm)."""
    T0 = _puma(q, dq, dl)
    cols = []
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1e-6
        T = _puma(q + e, dq, dl)
        W = (T[:3, :3] @ T0[:3, :3].T - (T[:3, :3] @ T0[:3, :3].T).T) / 2
        cols.append(np.concatenate([T[:3, 3] - T0[:3, 3], 500 * W[[2, 0, 1], [1, 2, 0]]]) / 1e-6)
    s = np.linalg.svd(np.array(cols).T, compute_uv=False)
    return s[-1] / s[0]


def test_near_singular_is_flagged_where_the_jacobian_says_so(capsys):
    rng = np.random.default_rng(11)
    dq = np.deg2rad(rng.normal(0, 0.1, 6))
    dl = rng.normal(0, 0.2, 5)
    q = rng.uniform(-2.5, 2.5, (12, 6))
    q[:4, 4] = [1e-4, -3e-4, 2e-3, 5e-3]                     # the wrist straight
    result = compensate(PUMA, q, dq, dl)
    expected = np.array([_independent_ratio(c, dq, dl) < 1e-2 for c in result.command])
    assert expected[:2].all() and not expected[6:].all()
    np.testing.assert_array_equal(result.near_singular, expected)
    code = main(["compensate", "--robot", "puma560", "--q", "10", "20", "30", "40", "0.0001",
                 "60", "--dq", "0.3", "-0.2", "0.1", "0.4", "-0.3", "0.2",
                 "--dl", "0.5", "-0.4", "0.3", "0.2", "0.1"])
    err = capsys.readouterr().err
    assert code == 0 and err.count("near a singularity (its joint Jacobian") == 1
    assert main(["compensate", "--q", "45", "12", "22.5", "-15", "90", "--dq", "0.35", "0.151",
                 "0.255", "0.009", "0.425", "--dl", "0.235", "0.12", "-0.07", "0.115",
                 "-0.089"]) == 0
    assert "singularity" not in capsys.readouterr().err


def _turn(axis: int, angle: float) -> np.ndarray:
    """The rotation about coordinate axis ``axis`` (0 x, 1 y, 2 z) by ``angle``, written out."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    R = np.eye(4)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    if axis == 1:   # about y the signs of the sines are the other way round
        R[i, j], R[j, i] = s, -s
    return R


def _fanuc(q, tilts):
    """The FANUC of robots/fanuc_lr_mate_100ib.toml by hand (axes z, x, x, x, y; origins
    (0,0,l0), (0,l1,0), (0,0,l2), (0,l3,0), 0, then the tool point (0,l4,0)) with a small
    transform before each joint: an independent five-joint model whose axes are tilted."""
    offsets = [(0, 0, 350.0), (0, 150.0, 0), (0, 0, 250.0), (0, 220.0, 0), (0, 0, 0)]
    axes = [2, 0, 0, 0, 1]
    T = np.eye(4)
    for j in range(5):
        A = np.eye(4)
        A[:3, 3] = offsets[j]
        T = T @ A @ tilts[j] @ _turn(axes[j], q[j])
    tool = np.eye(4)
    tool[1, 3] = 225.0
    return T @ tool


def _angle(X, N):
    """The angle (rad) of the rotation between the two frames, from their chord:
    ``|R_X - R_N|_F = 2 sqrt(2) sin(angle / 2)`` (what scipy's ``Rotation.magnitude`` gives, to
    1e-15, at a sixth of the CPU: SLSQP calls it thousands of times)."""
    chord = np.linalg.norm(X[:3, :3] - N[:3, :3]) / (2.0 * np.sqrt(2.0))
    return float(2.0 * np.arcsin(min(chord, 1.0)))


def _scipy_best(q, tilts, limit):
    """scipy's smallest position error (SLSQP from ``q``) turning the tool no further than
    ``limit`` (rad), on the independent model; None when it does not converge.

    ``ftol`` (absolute, on the squared distance in mm^2) 1e-12: 1e-10 of a 0.1 mm optimum's, far
    below the 1 % compared; at 1e-14, the poses whose optimum is near 0 mm never converged and
    ran SLSQP's 300 iterations for nothing (two of five compared, now four)."""
    from scipy.optimize import minimize

    N = _fanuc(q, [np.eye(4)] * 5)
    best = minimize(lambda x: np.sum((_fanuc(x, tilts)[:3, 3] - N[:3, 3]) ** 2), q,
                    method="SLSQP", options={"ftol": 1e-12, "maxiter": 300},
                    constraints=[{"type": "ineq",
                                  "fun": lambda x: limit - _angle(_fanuc(x, tilts), N)}])
    if not best.success or _angle(_fanuc(best.x, tilts), N) > limit + 1e-9:
        return None
    return float(np.linalg.norm(_fanuc(best.x, tilts)[:3, 3] - N[:3, 3]))


def test_the_written_out_turns_are_rotations_about_their_axes():
    from scipy.spatial.transform import Rotation

    for axis in range(3):
        want = Rotation.from_rotvec(np.eye(3)[axis] * 0.7).as_matrix()
        assert np.allclose(_turn(axis, 0.7)[:3, :3], want, atol=1e-15)


def _tilted_fanuc(rng):
    """Random tilts (0.2 deg, 0.5 mm) and the FANUC's robot file carrying them (each link's
    offset moved by the tilt's translation, its rotation as origin_rotation)."""
    from scipy.spatial.transform import Rotation

    from course_kin.model.robot_files import read_robot

    tilts = []
    for _ in range(5):
        E = np.eye(4)
        E[:3, :3] = Rotation.from_rotvec(np.radians(rng.normal(0, 0.2, 3))).as_matrix()
        E[:3, 3] = rng.normal(0, 0.5, 3)
        tilts.append(E)
    lengths = {"l0": 350.0, "l1": 150.0, "l2": 250.0, "l3": 220.0, "l4": 225.0}
    rows = robot_file("fanuc_lr_mate_100ib").read_text().split("[[links]]")
    for j in range(5):
        row = rows[j + 1]
        start = row.index("offset = [") + len("offset = [")
        end = row.index("]", start)
        values = [lengths.get(e.strip().strip('"')) or float(e) for e in row[start:end].split(",")]
        shifted = ", ".join(repr(v + float(d)) for v, d in zip(values, tilts[j][:3, 3],
                                                                strict=True))
        turn = f"origin_rotation = {{ matrix = {tilts[j][:3, :3].tolist()} }}\n"
        rows[j + 1] = row[:row.index("offset = [")] + turn + "offset = [" + shifted + row[end:]
    return tilts, read_robot("[[links]]".join(rows))


def test_five_joints_never_worse_over_many_random_calibrations():
    """The paper's 5-DOF FANUC with random axis tilts and origin shifts (no exact correction
    in general): over 4 random robots and 12 poses each, the command is never worse than the
    uncorrected one in position (distance) or orientation (angle), checked on the independent
    model above; and where it is not exact its position error is within 1 % (+1e-6 mm) of the
    smallest one that scipy finds turning the tool no further (SLSQP from the uncorrected
    command, the same constraint), on up to 5 such poses."""
    fanuc = load_robot(robot_file("fanuc_lr_mate_100ib"))
    rng = np.random.default_rng(31)
    compared, tried = 0, 0
    for _ in range(4):
        tilts, real = _tilted_fanuc(rng)
        q = rng.uniform(-2.5, 2.5, (12, 5))
        out = compensate(fanuc, q, real=real)
        for qi, ci, exact in zip(q, out.command, np.atleast_1d(out.exact), strict=True):
            N = _fanuc(qi, [np.eye(4)] * 5)
            B, A = _fanuc(qi, tilts), _fanuc(ci, tilts)
            pos_b, pos_a = (np.linalg.norm(X[:3, 3] - N[:3, 3]) for X in (B, A))
            assert pos_a <= pos_b + 1e-6 and _angle(A, N) <= _angle(B, N) + 1e-9
            if exact or tried >= 5:
                continue
            tried += 1
            best = _scipy_best(qi, tilts, _angle(B, N))
            if best is not None:
                compared += 1
                assert pos_a <= 1.01 * best + 1e-6, (pos_a, best)
    assert compared >= 2
