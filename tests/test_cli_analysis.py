"""The `course-kin sensitivity` and `course-kin tolerance` subcommands."""

import json
import subprocess
import sys

import numpy as np
import pytest

from course_kin import cli
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from course_kin.sensitivity import error_jacobians

POSE = ["45", "12", "22.5", "-15", "90"]
NAMES = ["dq1", "dq2", "dq3", "dq4", "dq5", "dl0", "dl1", "dl2", "dl3", "dl4"]


def _run(argv, capsys):
    status = cli.main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_sensitivity_json(capsys):
    status, out, err = _run(["sensitivity", "--q", *POSE, "--json"], capsys)
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data["parameters"] == NAMES
    Jp, Jw = error_jacobians(fanuc.SCHEME, np.deg2rad(fanuc.PAPER_POSE_DEG))
    np.testing.assert_allclose(data["position_jacobian"], Jp, atol=1e-12)
    np.testing.assert_allclose(data["orientation_jacobian"], Jw, atol=1e-12)
    assert np.shape(data["position_jacobian"]) == (3, 10)


def test_sensitivity_json_with_lengths(capsys):
    status, out, _ = _run(["sensitivity", "--q", "0", "0", "0", "0", "0", "--l", "1", "2", "3",
                           "4", "5", "--json"], capsys)
    assert status == 0
    data = json.loads(out)
    # at q = 0 a dq1 error (1 deg) moves the tool sideways by (l1 + l3 + l4) * pi / 180
    assert data["position_jacobian"][0][0] == pytest.approx(-(2 + 4 + 5) * np.pi / 180)


def test_sensitivity_table_ranked(capsys):
    status, out, _ = _run(["sensitivity", "--q", *POSE], capsys)
    assert status == 0
    rows = [line.split() for line in out.splitlines() if line[:4].strip().isdigit()]
    assert [r[0] for r in rows] == [str(i) for i in range(1, 11)]
    assert rows[0][1] == "dq2"
    effects = [float(r[3]) for r in rows]
    assert effects == sorted(effects, reverse=True)
    assert "-0.0000" not in out


def test_tolerance_json(capsys):
    status, out, err = _run(["tolerance", "--q", *POSE, "--tol-dq", "0.05", "--tol-dl", "0.1",
                             "--samples", "20000", "--seed", "4", "--json"], capsys)
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data["samples"] == 20000
    for key in ("position_error_mm", "orientation_error_deg"):
        assert set(data[key]) == {"mean", "std", "p95", "max"}
        s = data[key]
        assert 0 < s["mean"] < s["p95"] < s["max"]
    assert data["linear_prediction"]["position_rms_mm"] == pytest.approx(0.469, abs=0.001)


def test_tolerance_seeded_and_per_parameter(capsys):
    argv = ["tolerance", "--q", *POSE, "--tol-dq", "0.1", "0", "0", "0", "0", "--tol-dl", "0",
            "--samples", "5000", "--distribution", "normal", "--json"]
    _, first, _ = _run(argv, capsys)
    _, second, _ = _run(argv, capsys)
    assert first == second
    data = json.loads(first)
    # only dq1 varies: the orientation error is |dq1| exactly
    assert data["orientation_error_deg"]["max"] <= 0.1 * 1.5
    assert data["distribution"] == "normal"


def test_tolerance_table(capsys):
    status, out, _ = _run(["tolerance", "--q", *POSE, "--tol-dq", "0.05", "--tol-dl", "0.1",
                           "--samples", "2000"], capsys)
    assert status == 0
    assert "position error (mm)" in out and "orientation error (deg)" in out
    assert "linear rms" in out


@pytest.mark.parametrize(
    "extra",
    [
        ["--samples", "0"],
        ["--samples", "-4"],
        ["--samples", "many"],
        ["--samples", "100000000000"],
        ["--tol-dq", "-0.1"],
        ["--tol-dl", "nan"],
        ["--tol-dl", "0.1", "0.2"],
        ["--distribution", "cauchy"],
        ["--seed", "-1"],
        ["--q", "1", "2"],
        ["--l", "1", "2", "3", "4", "0"],
    ],
)
def test_tolerance_bad_input_is_one_line_and_status_2(extra, capsys):
    argv = ["tolerance", "--q", *POSE, "--tol-dq", "0.05", "--tol-dl", "0.1", "--samples", "10"]
    status, out, err = _run(argv + extra, capsys)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("course-kin: error:")


@pytest.mark.parametrize("extra", [["--q", "1", "2", "3", "4", "inf"], ["--q", "1", "2"]])
def test_sensitivity_bad_input(extra, capsys):
    status, _, err = _run(["sensitivity", *extra], capsys)
    assert status == 2 and err.count("\n") == 1


def test_missing_subcommand_lists_the_new_ones(capsys):
    status, _, err = _run([], capsys)
    assert status == 2 and "sensitivity" in err and "tolerance" in err


def test_whole_process_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "course_kin", "tolerance", "--q", *POSE,
                           "--tol-dq", "0.1", "--tol-dl", "0.1", "--samples", "0"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
