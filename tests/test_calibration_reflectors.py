"""Several reflectors on one tool (a ``reflector`` column: three rows per pose, one offset per
reflector identified with ``--tool``), a reflector moved between two measuring sessions, and
the noise warning's candidates for a robot whose coupling is already declared.

Campaigns are measured with the independent numpy model of tests/conftest.py (the paper's
FANUC) at planted errors, tracker frame and reflector offsets; nothing here comes from a real
campaign's files.
"""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from course_kin import load_robot, robot_file
from course_kin.analysis.calibration import (
    Measurements,
    identify,
    read_measurements,
    simulate,
    validate,
    write_measurements,
)
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
TRUE_DQ = np.deg2rad([0.3, -0.45, 0.2, 0.5, -0.35])
TRUE_DL = np.array([0.6, -0.8, 0.4, -0.2, 0.75])
R_TRACKER = Rotation.from_rotvec(np.deg2rad(25.0) * np.array([0.6, -0.8, 0.0])).as_matrix()
T_TRACKER = np.array([1200.0, -400.0, 300.0])
#: Three reflectors on a nest, mm in the tool frame (labels 1, 2, 3).
NEST = np.array([[120.0, 10.0, 40.0], [-30.0, 90.0, 60.0], [40.0, -70.0, 150.0]])


def _points(fanuc_reference, q, offsets, R=R_TRACKER, t=T_TRACKER):
    """Each pose seen by each reflector: rows pose-major, labels 1..K, positions (N K, 3)."""
    T = fanuc_reference(q, L, TRUE_DQ, TRUE_DL)[-1]
    p = T[:, None, :3, 3] + np.einsum("nij,kj->nki", T[:, :3, :3], offsets)
    labels = np.tile(np.arange(1, len(offsets) + 1), len(q))
    return p.reshape(-1, 3) @ R.T + t, labels


def _nest(fanuc_reference, poses, seed, noise=0.0, offsets=NEST):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    p, labels = _points(fanuc_reference, q, offsets)
    return Measurements(np.repeat(q, len(offsets), axis=0),
                        p + rng.normal(0, noise, p.shape), reflector=labels)


def _rms(d):
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def test_three_reflectors_each_get_an_offset_and_predict_fresh_poses(fanuc_reference):
    m = _nest(fanuc_reference, 15, seed=1)
    result = identify(SCHEME, m, base=True, tool=True)
    assert result.success and result.reflectors == (1, 2, 3)
    assert result.rms_after < 1e-6 and np.shape(result.tool_offset) == (3, 3)
    # the last joint's offset turns the whole nest: it is one combination with all offsets
    (turn,) = [c for c in result.null_space if "dq5" in c]
    assert all(f"tool{k}_" in turn for k in (1, 2, 3))
    fresh = _nest(fanuc_reference, 10, seed=2)
    predicted = result.predict(SCHEME, fresh.q, reflector=fresh.reflector)
    assert _rms(predicted - fresh.position) < 1e-6
    # the same rows read as one reflector cannot be fitted: the offsets are what tells them
    single = identify(SCHEME, Measurements(m.q, m.position), base=True, tool=True)
    assert single.rms_after > 20.0
    record = json.loads(json.dumps(result.as_dict()))
    assert record["tool"]["reflectors"] == [1, 2, 3]
    assert [len(row) for row in record["tool"]["offset_mm"]] == [3, 3, 3]
    assert "tool offset (reflector 3):" in result.table()
    assert "tool2_x" in result.identifiability.parameters


def test_a_robot_file_of_a_nest_calibration_is_refused_in_one_line(fanuc_reference, tmp_path):
    """A robot file has one tool point: written from a three-reflector result, by the API as by
    the CLI, it is refused, never written with one of the offsets or a stacked array."""
    from course_kin.analysis.calibration.written import calibrated_robot_text

    result = identify(SCHEME, _nest(fanuc_reference, 15, seed=1), base=True, tool=True)
    for model in ("paper", "complete"):
        if model == "complete":
            result = identify(SCHEME, _nest(fanuc_reference, 15, seed=1), base=True, tool=True,
                              model="complete")
        with pytest.raises(ValueError, match="one reflector") as caught:
            calibrated_robot_text(robot_file("fanuc_lr_mate_100ib"), SCHEME, result)
        assert "\n" not in str(caught.value) and "got 3 reflectors" in str(caught.value)


def test_the_reflector_column_round_trips_and_bad_labels_are_one_line(fanuc_reference,
                                                                      tmp_path, capsys):
    m = _nest(fanuc_reference, 6, seed=3)
    path = tmp_path / "nest.csv"
    write_measurements(path, SCHEME, m)
    back = read_measurements(path, SCHEME)
    assert back.reflector.tolist() == m.reflector.tolist() and back.reflectors == (1, 2, 3)
    lines = path.read_text().splitlines()
    assert lines[0].endswith(",reflector")
    for label, says in (("0", "expected a label 1..64, got 0"),
                        ("1.5", "expected a label 1..64, got 1.5")):
        bad = tmp_path / f"bad{label}.csv"
        bad.write_text("\n".join(lines[:3] + [lines[3].rsplit(",", 1)[0] + "," + label]
                                 + lines[4:]) + "\n")
        assert main(["calibrate", str(bad), "--base", "--tool"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "line 4: reflector " + says in err


def test_the_cli_checks_reflectors_before_fitting(fanuc_reference, tmp_path, capsys):
    paths = {}
    for name, m in (("fit", _nest(fanuc_reference, 15, seed=4)),
                    ("fresh", _nest(fanuc_reference, 5, seed=5)),
                    ("two", _nest(fanuc_reference, 5, seed=6, offsets=NEST[:2] + 1.0))):
        paths[name] = tmp_path / f"{name}.csv"
        write_measurements(paths[name], SCHEME, m)
    plain = tmp_path / "plain.csv"
    some = _nest(fanuc_reference, 5, 7)
    write_measurements(plain, SCHEME, Measurements(some.q, some.position))
    fourth = tmp_path / "fourth.csv"
    fourth.write_text("\n".join(line[:-1] + "4" if line.endswith(",3") else line
                                for line in paths["fresh"].read_text().splitlines()) + "\n")
    fit = str(paths["fit"])
    for args, says in (
            ([fit, "--base"], "expected --tool (tool=True) to identify each one's offset"),
            ([fit, "--base", "--tool", "--validate", str(plain)],
             "expected a reflector column"),
            ([fit, "--base", "--tool", "--validate", str(fourth)],
             "reflector: expected one of 1, 2, 3"),
            ([fit, "--base", "--tool", "--write-robot", str(tmp_path / "r.toml")],
             "expected one reflector")):
        assert main(["calibrate", *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and says in err, err
    assert not (tmp_path / "r.toml").exists()
    assert main(["calibrate", fit, "--base", "--tool", "--validate", str(paths["fresh"]),
                 "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert json.loads(captured.out)["validation"]["rms_mm"] < 1e-6
    # a file that names only some of the calibration's reflectors is fine
    assert main(["calibrate", fit, "--base", "--tool", "--validate", str(paths["two"]),
                 "--json"]) == 0


def test_a_reflector_moved_between_sessions_is_named(fanuc_reference):
    one = NEST[:1]
    m = _nest(fanuc_reference, 40, seed=8, noise=0.01, offsets=one)
    result = identify(SCHEME, Measurements(m.q, m.position), base=True, tool=True)
    R = Rotation.from_rotvec(np.deg2rad([2.0, -1.0, 4.0])).as_matrix()
    rng = np.random.default_rng(9)
    q = rng.uniform(-np.pi, np.pi, (60, 5))
    shift = np.array([0.6, -0.7, 0.4])              # 1.0 mm, in the tool frame
    for moved, warned in ((np.zeros(3), False), (shift, True)):
        p, _ = _points(fanuc_reference, q, one + moved, R_TRACKER, T_TRACKER)
        p = (p - T_TRACKER) @ R.T + T_TRACKER + [300.0, 50.0, -20.0]   # the tracker moved
        fresh = Measurements(q, p + rng.normal(0, 0.01, p.shape))
        v = validate(SCHEME, result, fresh, session=True)
        assert bool(v["warnings"]) == warned
        if warned:
            assert v["rms_mm"] > 5 * result.rms_after
            assert "a reflector moved on the tool" in v["warnings"][0]
            assert v["reflector_moved"]["shift_mm"] == pytest.approx(1.0, abs=0.05)
            assert v["reflector_moved"]["rms_mm"] < 2 * result.rms_after
        else:
            assert "reflector_moved" not in v


def _coupled_fanuc(tmp_path):
    text = robot_file("fanuc_lr_mate_100ib").read_text()
    path = tmp_path / "coupled.toml"
    path.write_text(text.replace("lengths = {", "coupling = { q3 = { J2 = 1, J3 = 1 } }\n"
                                 "lengths = {", 1))
    return load_robot(path)


def test_a_declared_coupling_is_not_named_as_a_missing_error(tmp_path):
    coupled = _coupled_fanuc(tmp_path)
    assert coupled.coupling is not None
    for scheme, named in ((SCHEME, True), (coupled, False)):
        m = simulate(scheme, np.deg2rad([0.2, 0.1, -0.1, 0.2, 0.1]), np.zeros(5), poses=30,
                     noise_mm=0.2, seed=3)
        said = " ".join(identify(scheme, m, noise_mm=0.01).warnings)
        assert "the model misses an error" in said
        assert ("coupled joints" in said) == named
        assert "compliance under gravity or load" in said


def _robust(fanuc_reference, bad):
    """A 40-pose nest campaign with gross errors (20 mm, any direction) on the rows ``bad``."""
    m = _nest(fanuc_reference, 40, seed=10, noise=0.01)
    kick = np.random.default_rng(11).normal(0, 1, (len(bad), 3))
    p = m.position.copy()
    p[bad] += 20.0 * kick / np.linalg.norm(kick, axis=1, keepdims=True)
    return identify(SCHEME, Measurements(m.q, p, reflector=m.reflector), base=True, tool=True,
                    robust=True)


def test_gross_errors_on_single_readings_are_not_systematic(fanuc_reference):
    bad = np.array([3 * 2, 3 * 13 + 1, 3 * 25 + 2, 3 * 37, 3 * 30 + 1])   # one reflector each
    result = _robust(fanuc_reference, bad)
    assert sorted(result.outliers) == sorted(bad.tolist())
    assert not any("look systematic" in w for w in result.warnings), result.warnings
    assert "outliers (0-based rows)" in result.table()


def test_every_reflector_of_a_pose_set_aside_is_systematic_not_a_cluster(fanuc_reference):
    bad = np.concatenate([3 * k + np.arange(3) for k in (2, 13, 25, 37)])  # 4 poses, all rows
    result = _robust(fanuc_reference, bad)
    assert sorted(result.outliers) == sorted(bad.tolist())
    (said,) = [w for w in result.warnings if "look systematic" in w]
    assert "every reflector of 4 poses was set aside together" in said
    # the rows of one pose share its joints: that alone is no cluster in joint space
    assert "sit together in joint space" not in said


def test_the_report_of_a_nest_campaign_and_of_a_coupled_robot(fanuc_reference, tmp_path,
                                                              capsys):
    path = tmp_path / "nest.csv"
    write_measurements(path, SCHEME, _nest(fanuc_reference, 15, seed=12, noise=0.01))
    assert main(["calibrate", str(path), "--base", "--tool", "--report",
                 str(tmp_path / "report")]) == 0
    record = json.loads((tmp_path / "report" / "report.json").read_text())
    assert len(record["improving_poses"]) == 5 and "tool3_z" in record["parameters"]
    # a pose to measure is a command: for a coupled robot, the controller's readings
    from course_kin.analysis.calibration import improving_poses

    coupled = _coupled_fanuc(tmp_path)
    m = simulate(SCHEME, TRUE_DQ, TRUE_DL, poses=30, noise_mm=0.01, seed=13)
    plain = improving_poses(SCHEME, identify(SCHEME, m), count=3)
    read = improving_poses(coupled, identify(coupled, m), count=3)
    for a, b in zip(plain, read, strict=True):
        assert b["condition_number"] == pytest.approx(a["condition_number"], rel=1e-9)
        np.testing.assert_allclose(b["q"], [a["q"][0], a["q"][1], a["q"][2] - a["q"][1],
                                            *a["q"][3:]], atol=1e-9)
