"""The `course-kin sensitivity` and `course-kin tolerance` subcommands.

Expected values come from the independent numpy model of ``tests/conftest.py``: Jacobians by
central differences, the linear prediction from its textbook formula, written here.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from course_kin.cli import main as cli

POSE = ["45", "12", "22.5", "-15", "90"]
NOMINAL = [350.0, 150.0, 250.0, 220.0, 225.0]
NAMES = ["dq1", "dq2", "dq3", "dq4", "dq5", "dl0", "dl1", "dl2", "dl3", "dl4"]


def _run(argv, capsys):
    status = cli.main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def _vee(W):
    return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2


def reference_jacobians(frames, q_deg, l_mm, h=1e-6):
    """(J_p, J_w) by central differences of the independent model, per deg and per mm:
    dp in mm, dw the rotation vector of R(+h) R(-h)^T in the base frame, in deg."""
    q = np.deg2rad(q_deg)
    Jp, Jw = np.zeros((3, 10)), np.zeros((3, 10))
    for k in range(10):
        e = np.zeros(10)
        e[k] = h
        plus = frames(q, l_mm, np.deg2rad(e[:5]), e[5:])[5]
        minus = frames(q, l_mm, -np.deg2rad(e[:5]), -e[5:])[5]
        Jp[:, k] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        dR = (plus[:3, :3] - minus[:3, :3]) @ frames(q, l_mm)[5][:3, :3].T / (2 * h)
        Jw[:, k] = np.degrees(_vee(dR))
    return Jp, Jw


def test_sensitivity_json(capsys, fanuc_reference):
    status, out, err = _run(["sensitivity", "--q", *POSE, "--json"], capsys)
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data["parameters"] == NAMES
    assert data["parameter_units"] == ["deg"] * 5 + ["mm"] * 5
    Jp, Jw = reference_jacobians(fanuc_reference, [float(v) for v in POSE], NOMINAL)
    np.testing.assert_allclose(data["position_jacobian"], Jp, atol=1e-6)
    np.testing.assert_allclose(data["orientation_jacobian"], Jw, atol=1e-6)
    assert np.shape(data["position_jacobian"]) == (3, 10)
    # the ranking: the column norms, largest position effect first
    ranked = data["ranking"]
    assert [r["name"] for r in ranked][0] == "dq2"
    for row in ranked:
        k = NAMES.index(row["name"])
        assert row["position"] == pytest.approx(np.linalg.norm(Jp[:, k]), abs=1e-6)
        assert row["orientation"] == pytest.approx(np.linalg.norm(Jw[:, k]), abs=1e-6)
    assert data["input"] == {"q_deg": [45.0, 12.0, 22.5, -15.0, 90.0], "l_mm": NOMINAL}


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


def test_tolerance_json(capsys, fanuc_reference):
    status, out, err = _run(["tolerance", "--q", *POSE, "--tol-dq", "0.05", "--tol-dl", "0.1",
                             "--samples", "20000", "--seed", "4", "--json"], capsys)
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data["samples"] == 20000 and data["seed"] == 4 and data["distribution"] == "uniform"
    for key in ("position_error_mm", "orientation_error_deg"):
        s = data[key]
        assert set(s) == {"mean", "std", "p95", "max", "rms"}
        assert 0 < s["mean"] < s["p95"] < s["max"]
        # the rms of the norms and their mean and (population) std: rms^2 = mean^2 + std^2
        assert s["rms"] ** 2 == pytest.approx(s["mean"] ** 2 + s["std"] ** 2, rel=1e-9)
    # the linear prediction, from its formula: sigma = tol / sqrt(3) (uniform), and
    # rms^2 = trace(J diag(sigma^2) J^T) = sum_k sigma_k^2 |J[:, k]|^2
    Jp, Jw = reference_jacobians(fanuc_reference, [float(v) for v in POSE], NOMINAL)
    sigma = np.array([0.05] * 5 + [0.1] * 5) / math.sqrt(3)
    lin_p = math.sqrt(np.sum(sigma**2 * np.sum(Jp**2, axis=0)))
    lin_w = math.sqrt(np.sum(sigma**2 * np.sum(Jw**2, axis=0)))
    lin = data["linear_prediction"]
    assert lin["position_rms_mm"] == pytest.approx(lin_p, rel=1e-6)
    assert lin["orientation_rms_deg"] == pytest.approx(lin_w, rel=1e-6)
    # so small a band is linear: the Monte Carlo rms agrees with it within its sampling error
    assert data["position_error_mm"]["rms"] == pytest.approx(lin_p, rel=0.02)
    assert data["orientation_error_deg"]["rms"] == pytest.approx(lin_w, rel=0.02)
    # the worst case over the corners of the box, by brute force over the 2^10 corners
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * 10)).reshape(10, -1).T
    corners = signs * np.array([0.05] * 5 + [0.1] * 5)
    assert lin["position_worst_case_mm"] == pytest.approx(
        np.max(np.linalg.norm(corners @ Jp.T, axis=1)), rel=1e-6)
    assert data["position_error_mm"]["max"] <= lin["position_worst_case_mm"] * 1.01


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
    argv = ["tolerance", "--q", *POSE, "--tol-dq", "0.05", "--tol-dl", "0.1", "--samples", "2000"]
    status, out, _ = _run(argv, capsys)
    assert status == 0
    assert "position error (mm)" in out and "orientation error (deg)" in out
    assert "linear rms" in out
    _, js, _ = _run(argv + ["--json"], capsys)
    data = json.loads(js)
    row = next(line for line in out.splitlines() if line.startswith("position error (mm)"))
    shown = [float(v) for v in row[len("position error (mm)"):].replace("|", " ").split()]
    p = data["position_error_mm"]
    lin = data["linear_prediction"]
    expected = [p["mean"], p["std"], p["p95"], p["max"], p["rms"], lin["position_rms_mm"],
                lin["position_worst_case_mm"]]
    np.testing.assert_allclose(shown, expected, atol=5e-5)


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


@pytest.mark.slow
def test_whole_process_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "course_kin", "tolerance", "--q", *POSE,
                           "--tol-dq", "0.1", "--tol-dl", "0.1", "--samples", "0"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
