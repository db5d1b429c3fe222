"""Compensating a whole program: 10,000 poses, the elbow's singularity among them, checked pose
by pose on the independent numpy model of tests/conftest.py. Its speed is measured in
benchmarks/bench_calibration.py, never asserted here."""

import csv

import numpy as np
import pytest

from course_kin.analysis.compensation import compensate
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)


def _program(rng, count=10_000):
    q = rng.uniform(-np.pi, np.pi, (count, 5))
    near = rng.choice(count, 300, replace=False)            # the stretched elbow, q3 ~ -90 deg
    q[near, 2] = np.deg2rad(-90.0 + rng.uniform(-0.6, 0.6, 300))
    return q, near


def _reached(reference, angle, q, c, dq, dl):
    """The position (mm) and orientation (deg) gaps of the real tool at the commands ``c`` from
    the nominal one at ``q``: numbers for one pose, arrays for (N, 5) rows."""
    nominal = reference(q, L)[-1]
    real = reference(c, L, dq, dl)[-1]
    return (np.linalg.norm(real[..., :3, 3] - nominal[..., :3, 3], axis=-1),
            angle(nominal[..., :3, :3], real[..., :3, :3]))


def _reachable(reference, q, dl, margin=1e-6):
    """Whether the real arm can put its tool on the nominal pose (plain geometry of this
    robot): with the orientation exact, q1 and the sum q2 + q3 + q4 are fixed, so the wrist
    must lie at the nominal tool point minus the real last link, and the shoulder-to-wrist
    distance must be within the real |l2 - l3| .. l2 + l3."""
    Lr = L + dl
    T = reference(q, L)[-1]
    wrist = T[:, :3, 3] - T[:, :3, :3] @ [0.0, Lr[4], 0.0]
    shoulder = np.stack([-np.sin(q[:, 0]) * Lr[1], np.cos(q[:, 0]) * Lr[1],
                         np.full(len(q), Lr[0])], axis=1)       # Rot_z(q1) (0, l1, 0) + l0 z
    d = np.linalg.norm(wrist - shoulder, axis=1)
    return (abs(Lr[2] - Lr[3]) + margin < d) & (d < Lr[2] + Lr[3] - margin)


def _check_rows(reference, angle, q, result, dq, dl):
    exact = np.asarray(result.exact)
    pos, ang = _reached(reference, angle, q, result.command, dq, dl)
    wrong = exact & ~((pos < 1e-6) & (ang < 1e-5))
    assert not wrong.any(), [(i, pos[i], ang[i]) for i in np.flatnonzero(wrong)]
    hidden = ~exact & ~((pos >= 1e-7) | (ang >= 1e-6))    # never called exact when it is not
    assert not hidden.any(), np.flatnonzero(hidden)
    return exact


def test_ten_thousand_poses_exact_where_called_exact(fanuc_reference, rotation_angle):
    """Errors with which the real arm covers the nominal workspace (l3 longer by more than
    l2's error): an exact solution exists everywhere, the folded elbow (q3 ~ -90) included."""
    rng = np.random.default_rng(17)
    q, near = _program(rng)
    dq, dl = np.deg2rad(rng.uniform(-0.5, 0.5, 5)), np.array([0.05, -0.05, 0.2, 0.6, 0.05])
    assert _reachable(fanuc_reference, q[near], dl).all()
    result = compensate(SCHEME, q, dq, dl)
    exact = _check_rows(fanuc_reference, rotation_angle, q, result, dq, dl)
    assert exact.mean() >= 0.99 and exact[near].mean() >= 0.99
    assert np.all(np.abs(result.command - q) < np.deg2rad(20))   # a correction, not a new pose


def test_poses_the_real_arm_cannot_reach_are_flagged(fanuc_reference, rotation_angle):
    """Errors with which the real elbow cannot fold as far as the nominal one: near q3 = -90
    no exact solution exists; those poses are flagged, the others exact."""
    rng = np.random.default_rng(4)
    q, near = _program(rng, 2000)
    dq, dl = np.deg2rad(rng.uniform(-0.5, 0.5, 5)), np.array([0.3, 0.2, 0.5, -0.3, 0.4])
    reach = _reachable(fanuc_reference, q, dl)
    assert 0.05 < 1 - reach[near].mean()
    result = compensate(SCHEME, q, dq, dl)
    exact = _check_rows(fanuc_reference, rotation_angle, q, result, dq, dl)
    assert not exact[~reach].any()
    assert exact[reach].mean() >= 0.99
    # five joints cannot hold both: never worse than uncorrected in either, checked on the
    # independent model, and the position improved on every pose
    before = _reached(fanuc_reference, rotation_angle, q[~reach], q[~reach], dq, dl)
    after = _reached(fanuc_reference, rotation_angle, q[~reach], result.command[~reach], dq, dl)
    assert np.all(after[0] < before[0] - 1e-3) and np.all(after[1] <= before[1] + 1e-9)
    assert np.all(result.position_error_after <= result.position_error_before + 1e-9)


def test_joint_limits_are_respected_or_flagged(fanuc_reference):
    from dataclasses import replace

    rng = np.random.default_rng(3)
    limits = ((-np.pi, np.pi),) + ((-np.deg2rad(100), np.deg2rad(100)),) * 4
    q = rng.uniform(-1, 1, (200, 5)) * np.deg2rad([179.9, 99.9, 99.9, 99.9, 99.9])
    try:
        scheme = replace(SCHEME, joint_limits=limits)
    except TypeError:                 # the scheme has no joint limits yet: add them as data
        scheme = replace(SCHEME)
        object.__setattr__(scheme, "joint_limits", limits)
    dq, dl = np.deg2rad(rng.uniform(-0.5, 0.5, 5)), rng.uniform(-0.8, 0.8, 5)
    result = compensate(scheme, q, dq, dl)
    low, high = np.array(limits).T
    inside = np.all((result.command >= low - 1e-12) & (result.command <= high + 1e-12), axis=1)
    np.testing.assert_array_equal(np.asarray(result.within_limits), inside)
    assert not inside.all() and inside.mean() > 0.9     # some poses at the edge leave the range


def test_compensate_program_cli(fanuc_reference, rotation_angle, tmp_path, capsys):
    rng = np.random.default_rng(5)
    q, _ = _program(rng, 500)
    q_deg = np.rad2deg(q)
    dq_deg, dl = [0.35, 0.151, 0.255, 0.009, 0.425], [0.5, 0.3, 0.4, 0.2, 0.1]
    program = tmp_path / "prog.csv"
    with open(program, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["q1", "q2", "q3", "q4", "q5"])
        w.writerows([repr(float(v)) for v in row] for row in q_deg)
    out_path = tmp_path / "corrected.csv"
    argv = ["compensate", "--program", str(program), "-o", str(out_path),
            "--dq", *map(str, dq_deg), "--dl", *map(str, dl)]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "500 poses" in out
    # 300 of the rows stretch the elbow (q3 ~ -90): one line says they are near a singularity
    assert err.startswith("warning: ") and err.count("\n") == 1 and "near a singularity" in err
    rows = list(csv.DictReader(out_path.open()))
    assert list(rows[0]) == ["q1", "q2", "q3", "q4", "q5", "position_error_mm",
                             "orientation_error_deg", "exact", "within_limits"]
    assert len(rows) == 500
    for row, qi in zip(rows[:50], q, strict=False):
        c = np.deg2rad([float(row[f"q{j}"]) for j in range(1, 6)])
        pos, ang = _reached(fanuc_reference, rotation_angle, qi, c, np.deg2rad(dq_deg), dl)
        if row["exact"] == "true":
            assert pos < 1e-6 and ang < 1e-5
        assert float(row["position_error_mm"]) == pytest.approx(pos, abs=1e-9)
    # never overwrites unasked; --force does: shown with a program of 3 poses (the 500 again
    # cost a second run for an exit status), whose 3 rows then replace the 500
    small = tmp_path / "small.csv"
    small.write_text("".join(program.read_text().splitlines(keepends=True)[:4]))
    again = [*argv[:2], str(small), *argv[3:]]
    assert main(again) == 2
    assert "--force" in capsys.readouterr().err
    assert len(list(csv.DictReader(out_path.open()))) == 500
    assert main([*again, "--force"]) == 0
    capsys.readouterr()
    assert len(list(csv.DictReader(out_path.open()))) == 3


@pytest.mark.parametrize("argv, words", [
    (["--q", "1", "2", "3", "4", "5", "--program", "p.csv"], "--q or --program, not both"),
    (["--program", "missing.csv", "-o", "x.csv"], "no such file"),
    (["--program", "p.csv"], "-o: expected"),
])
def test_compensate_program_bad_input(tmp_path, capsys, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("q1,q2,q3,q4,q5\n1,2,3,4,5\n")
    code = main(["compensate", *argv, "--dq", "0", "0", "0", "0", "0", "--dl", "0", "0", "0",
                 "0", "0"])
    err = capsys.readouterr().err
    assert code == 2 and words in err and err.count("\n") == 1, err
