"""A calibration report: the parameters' correlations (against scipy's least squares on the
independent model of tests/conftest.py), the poses that would improve the conditioning (against
the identifiability of the campaign with that pose added), and calibrate --report's files."""

import csv
import json

import numpy as np
import pytest
from scipy.optimize import least_squares

from course_kin.analysis.calibration import (
    Measurements,
    identifiability,
    identify,
    improving_poses,
)
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

# --report draws its figures: with the other tests that draw (tests/test_plotting.py), on one
# xdist worker under --dist loadgroup, so the other never imports matplotlib.
pytestmark = pytest.mark.xdist_group("matplotlib")

L = np.array(SCHEME.nominal_lengths)
TRUE_DQ = np.deg2rad([0.3, -0.45, 0.2, 0.5, -0.35])
TRUE_DL = np.array([0.6, -0.8, 0.4, -0.2, 0.75])


def _campaign(fanuc_reference, poses=30, seed=3):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    p = fanuc_reference(q, L, TRUE_DQ, TRUE_DL)[-1][:, :3, 3]
    return Measurements(q, p + rng.normal(0, 0.01, p.shape))


def test_the_correlations_are_scipys(fanuc_reference):
    m = _campaign(fanuc_reference)
    result = identify(SCHEME, m)

    def residuals(x):
        dq = np.deg2rad(np.r_[x[:4], 0.0])
        return (fanuc_reference(m.q, L, dq, x[4:])[-1][:, :3, 3] - m.position).ravel()

    fit = least_squares(residuals, np.zeros(9), xtol=1e-14, ftol=1e-14)
    cov = np.linalg.inv(fit.jac.T @ fit.jac)
    s = np.sqrt(np.diag(cov))
    expected = cov / np.outer(s, s)
    ok = [0, 1, 2, 3, 5, 6, 7, 8, 9]                                   # dq5 invisible
    np.testing.assert_allclose(result.correlation[np.ix_(ok, ok)], expected, atol=1e-5)
    assert np.all(np.isnan(result.correlation[4]))


def test_the_improving_poses_are_what_identifiability_says(fanuc_reference):
    m = _campaign(fanuc_reference, poses=12, seed=4)
    result = identify(SCHEME, m)
    best = improving_poses(SCHEME, result, count=4)
    conds = [b["condition_number"] for b in best]
    assert conds == sorted(conds)
    for b in best:
        q = np.vstack([m.q, np.deg2rad(b["q"])])
        expected = identifiability(SCHEME, q).condition_number
        assert abs(b["condition_number"] / expected - 1) < 1e-6
    assert conds[0] < result.identifiability.condition_number


def test_calibrate_report_writes_its_files_and_overwrites_nothing(fanuc_reference, tmp_path,
                                                                  capsys):
    m = _campaign(fanuc_reference)
    path = tmp_path / "c.csv"
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["q1", "q2", "q3", "q4", "q5", "x", "y", "z"])
        writer.writerows([repr(float(v)) for v in (*np.rad2deg(q), *p)]
                         for q, p in zip(m.q, m.position, strict=True))
    folder = tmp_path / "report"
    assert main(["calibrate", str(path), "--report", str(folder)]) == 0
    assert "report written to" in capsys.readouterr().out
    assert sorted(p.name for p in folder.iterdir()) == ["correlation.png", "histogram.png",
                                                        "report.json", "residuals.png"]
    record = json.loads((folder / "report.json").read_text())
    assert len(record["residuals_after_mm"]) == 30 and len(record["improving_poses"]) == 5
    assert record["correlation"][4] == [None] * 10
    before = (folder / "residuals.png").read_bytes()
    assert main(["calibrate", str(path), "--report", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "expected a new or empty directory" in err
    assert (folder / "residuals.png").read_bytes() == before
