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
