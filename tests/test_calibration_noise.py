"""Residuals judged against a stated noise: a model that misses an error says so and names the
candidates; too many outliers, repeated rows and absurd magnitudes each get one line; no raw
Python warning reaches the user.

The campaigns are measured with independent numpy models written here (the FANUC's chain with
a tilted axis, a probe mounted off the tool frame), so what the package misses is planted.
"""

import json
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from course_kin.analysis.calibration import Measurements, identify
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
TRUE_DQ = np.deg2rad([0.3, -0.45, 0.2, 0.5, -0.35])
TRUE_DL = np.array([0.6, -0.8, 0.4, -0.2, 0.75])


def _rot(axis, t):
    return Rotation.from_rotvec(np.eye(3)["xyz".index(axis)] * t).as_matrix()


def _fanuc(q, tilt_deg=0.0):
    """The FANUC LR Mate 100iB's tool frame (the paper's scheme: Rz, Rx, Rx, Rx, Ry with the
    lengths along z, y, z, y, y) with the hidden errors, joint 2 turning about an x axis
    tilted by ``tilt_deg`` about y (no error of the paper's model does that)."""
    q1, q2, q3, q4, q5 = np.add(q, TRUE_DQ)
    l0, l1, l2, l3, l4 = L + TRUE_DL
    tilt = _rot("y", np.deg2rad(tilt_deg))
    steps = [(_rot("z", q1), [0, 0, l0]), (tilt @ _rot("x", q2) @ tilt.T, [0, l1, 0]),
             (_rot("x", q3), [0, 0, l2]), (_rot("x", q4), [0, l3, 0]),
             (_rot("y", q5), [0, 0, 0]), (np.eye(3), [0, l4, 0])]
    R, p = np.eye(3), np.zeros(3)
    for Ri, pi in steps:
        p = p + R @ np.array(pi, dtype=float)
        R = R @ Ri
    return R, p


def _campaign(poses=60, seed=1, noise=0.02, noise_deg=0.01, tilt_deg=0.0, probe_deg=0.0,
              rotations=False):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    frames = [_fanuc(qi, tilt_deg) for qi in q]
    p = np.array([f[1] for f in frames]) + rng.normal(0, noise, (poses, 3))
    R = None
    if rotations:
        probe = _rot("x", np.deg2rad(probe_deg))
        turn = Rotation.from_rotvec(np.deg2rad(rng.normal(0, noise_deg, (poses, 3)))).as_matrix()
        R = turn @ np.array([f[0] for f in frames]) @ probe
    return Measurements(q, p, R)


def _residual_lines(result, kind):
    return [w for w in result.warnings if w.startswith("the fit leaves") and kind in w]


@pytest.mark.parametrize("noise_mm", [None, 0.02])
def test_an_unmodelled_axis_tilt_is_named(noise_mm):
    """J2's axis tilted 0.05 degrees leaves about 0.25 mm RMS, 12 times a 0.02 mm noise: said,
    whether the noise was given or a tracker's typical noise is assumed."""
    result = identify(SCHEME, _campaign(tilt_deg=0.05), noise_mm=noise_mm)
    assert 0.1 < result.rms_after < 0.5
    lines = _residual_lines(result, "in position")
    assert len(lines) == 1
    assert "axis misalignment" in lines[0] and "coupled joints" in lines[0]
    assert ("given noise" in lines[0]) == (noise_mm is not None)
    assert ("assumed" in lines[0]) == (noise_mm is None)


def test_a_probe_mounted_off_the_tool_frame_is_named():
    result = identify(SCHEME, _campaign(probe_deg=0.5, rotations=True))
    assert 0.2 < result.rms_deg_after < 0.6
    lines = _residual_lines(result, "in orientation")
    assert len(lines) == 1 and "a rotation of the measured frame" in lines[0]


@pytest.mark.parametrize("rotations", [False, True])
def test_a_campaign_the_model_explains_gets_no_residual_line(rotations):
    result = identify(SCHEME, _campaign(rotations=rotations))
    assert result.warnings == []


def test_a_high_outlier_share_is_one_line():
    m = _campaign(poses=80, seed=3)
    rng = np.random.default_rng(4)
    bad = rng.choice(80, 32, replace=False)                          # 40 %
    p = m.position.copy()
    p[bad] += rng.normal(0, 2.0, (32, 3))
    result = identify(SCHEME, Measurements(m.q, p), robust=True)
    lines = [w for w in result.warnings if "set aside as outliers" in w]
    assert len(lines) == 1 and "of 80 poses" in lines[0]
    assert len(result.outliers) > 8


def test_every_row_twice_is_one_line():
    m = _campaign(poses=40, seed=5)
    twice = Measurements(np.repeat(m.q, 2, axis=0), np.repeat(m.position, 2, axis=0))
    lines = [w for w in identify(SCHEME, twice).warnings if "repeat another row" in w]
    assert len(lines) == 1 and lines[0].startswith("40 of 80 rows")
    assert not any("repeat" in w for w in identify(SCHEME, m).warnings)


@pytest.mark.parametrize("scale, words", [(1e300, "positions: expected mm within"),
                                          (1e7, "positions: expected mm within")])
def test_absurd_magnitudes_are_one_line(tmp_path, capsys, scale, words):
    m = _campaign(poses=20, seed=6)
    with pytest.raises(ValueError, match=words):
        identify(SCHEME, Measurements(m.q, m.position * scale))
    path = tmp_path / "c.csv"
    rows = np.column_stack([np.rad2deg(m.q), m.position * scale])
    path.write_text("q1,q2,q3,q4,q5,x,y,z\n"
                    + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    assert main(["calibrate", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and words in captured.err


def test_no_raw_warning_reaches_the_user(tmp_path, capsys):
    """Two poses measured over and over: the points are on a line, so scipy's registration
    warns that the rotation is not defined. The user reads sentences, not a UserWarning."""
    m = _campaign(poses=2, seed=7)
    q = np.tile(m.q, (6, 1))
    p = np.tile(m.position, (6, 1)) + np.random.default_rng(8).normal(0, 0.01, (12, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = identify(SCHEME, Measurements(q, p), base=True)
    assert any("lie on a line" in w for w in result.warnings)
    path = tmp_path / "c.csv"
    rows = np.column_stack([np.rad2deg(q), p])
    path.write_text("q1,q2,q3,q4,q5,x,y,z\n"
                    + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    code = main(["calibrate", str(path), "--base", "--json"])
    captured = capsys.readouterr()
    assert code == 0 and "Warning:" not in captured.err and "warnings.warn" not in captured.err
    assert all(line.startswith("warning: ") for line in captured.err.splitlines())
    assert json.loads(captured.out)["warnings"]


def _sweeps(sag_mm=0.0):
    """Each joint swept alone through -150..150 deg from a home pose; with ``sag_mm``, a drop
    along z growing with the square of q2 (no error of the model does that)."""
    home = np.deg2rad([0.0, 20.0, 30.0, 40.0, 50.0])
    q = []
    for j in range(5):
        for t in np.linspace(-150.0, 150.0, 16):
            x = home.copy()
            x[j] = np.deg2rad(t)
            q.append(x)
    q = np.array(q)
    p = np.array([_fanuc(qi)[1] for qi in q])
    p[:, 2] -= sag_mm * (np.rad2deg(q[:, 1]) / 150.0) ** 2
    return q, p + np.random.default_rng(0).normal(0, 0.01, p.shape)


def test_outliers_that_are_the_model_failing_are_said_to_be_systematic():
    """--robust sets aside the ends of a sweep where the model is weakest; the result says
    they look systematic and gives the RMS over all poses beside the inliers'."""
    q, p = _sweeps(sag_mm=0.6)
    result = identify(SCHEME, Measurements(q, p), robust=True)
    assert len(result.outliers) >= 3
    lines = [w for w in result.warnings if "look systematic" in w]
    assert len(lines) == 1 and f"{result.rms_all_mm:.4g} mm" in lines[0]
    assert result.rms_all_mm > 3 * result.rms_after
    assert "outliers included" in result.table()
    assert result.as_dict()["rms_residual_mm"]["after_all_poses"] == pytest.approx(
        float(np.sqrt(np.mean(result.residuals_mm**2))))


def test_gross_outliers_are_not_called_systematic():
    q, p = _sweeps()
    rng = np.random.default_rng(1)
    bad = rng.choice(len(q), 6, replace=False)
    p[bad] += rng.normal(0, 3.0, (6, 3))                      # the beam broken six times
    result = identify(SCHEME, Measurements(q, p), robust=True)
    assert sorted(result.outliers) == sorted(bad.tolist())
    assert not any("systematic" in w for w in result.warnings)
