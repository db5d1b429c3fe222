"""``course-kin --robot FILE``: any robot file through the command line, checked independently.

Random schemes and DH tables are written to TOML files here and given to ``course-kin pose
--robot FILE --json``; the poses are compared with the plain numpy products of the elementary
transforms of ``tests/test_any_robot.py`` (not the package's chain). Prismatic joints' units
(mm at the edge and inside) are checked in sensitivity, tolerance and calibration against
finite differences of that same independent product.
"""

import csv
import json

import numpy as np
import pytest

from course_kin.cli.main import main
from test_any_robot import random_dh, random_scheme, reference_dh, reference_links

# --- writing robot files (TOML) --------------------------------------------------------------


def _toml_value(v):
    return f'"{v}"' if isinstance(v, str) else repr(float(v))


def _header(lengths, name="random arm"):
    table = ", ".join(f"{k} = {v!r}" for k, v in lengths.items())
    return f'name = "{name}"\nlengths = {{ {table} }}\n'


def links_file(desc, lengths) -> str:
    out = [_header(lengths)]
    for kind, axis, offset, rotation in desc:
        out.append(f'[[links]]\njoint = "{kind}"\n')
        if axis is not None:
            out.append(f'axis = "{axis}"\n')
        out.append("offset = [" + ", ".join(_toml_value(e) for e in offset) + "]\n")
        if rotation is not None:
            out.append(f'rotation = {{ axis = "{rotation[0]}", deg = {float(rotation[1])!r} }}\n')
    return "".join(out)


def dh_file(rows, lengths, convention) -> str:
    out = [_header(lengths, "random dh"), f'convention = "{convention}"\n']
    for kind, theta, d, a, alpha in rows:
        out.append(f'[[dh]]\njoint = "{kind}"\ntheta = {float(theta)!r}\nd = {_toml_value(d)}\n'
                   f"a = {_toml_value(a)}\nalpha = {float(alpha)!r}\n")
    return "".join(out)


def _kinds_of_links(desc):
    return [kind for kind, *_ in desc if kind != "fixed"]


def _kinds_of_dh(rows):
    return [row[0] for row in rows if row[0] != "fixed"]


def edge_values(rng, kinds, n_lengths):
    """Random joint values and errors in the CLI's units: deg (revolute) and mm (prismatic)."""
    slide = np.array([k == "prismatic" for k in kinds])
    n = len(kinds)
    q = np.where(slide, rng.uniform(-200, 200, n), rng.uniform(-180, 180, n))
    dq = np.where(slide, rng.normal(0, 1.0, n), rng.normal(0, 1.0, n))
    dl = rng.normal(0, 1.0, n_lengths)
    return q, dq, dl, slide


def internal(values, slide):
    return np.where(slide, values, np.deg2rad(values))


def _args(flag, values):
    return [flag, *(repr(float(v)) for v in values)]


def run_main(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def pose_json(capsys, path, q, dq, dl):
    argv = ["pose", "--robot", path, *_args("--q", q), *_args("--dq", dq)]
    if len(dl):
        argv += _args("--dl", dl)
    code, out, err = run_main(capsys, *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def _real_lengths(lengths, dl):
    return dict(zip(lengths, np.add(list(lengths.values()), dl), strict=True))


# --- pose --robot FILE against the independent product ---------------------------------------

@pytest.mark.parametrize("count, seed", [
    (4, 1010), pytest.param(25, 1111, marks=pytest.mark.slow)])
def test_random_robot_files_pose_json(tmp_path, capsys, count, seed):
    rng = np.random.default_rng(seed)
    for i in range(count):
        _, desc, lengths = random_scheme(rng)
        path = tmp_path / f"arm{i}.toml"
        path.write_text(links_file(desc, lengths), encoding="utf-8")
        for _ in range(2):
            q, dq, dl, slide = edge_values(rng, _kinds_of_links(desc), len(lengths))
            data = pose_json(capsys, path, q, dq, dl)
            nominal = reference_links(desc, internal(q, slide), lengths)[-1]
            real = reference_links(desc, internal(q + dq, slide), _real_lengths(lengths, dl))[-1]
            np.testing.assert_allclose(data["nominal"], nominal, rtol=0, atol=1e-9)
            np.testing.assert_allclose(data["real"], real, rtol=0, atol=1e-9)
            units = ["mm" if s else "deg" for s in slide]
            if "mm" in units:
                assert data["input"]["q"] == list(q) and data["input"]["joint_units"] == units
            else:
                assert data["input"]["q_deg"] == list(q) and "joint_units" not in data["input"]


@pytest.mark.parametrize("count", [3, pytest.param(15, marks=pytest.mark.slow)])
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_dh_files_pose_json(tmp_path, capsys, convention, count):
    rng = np.random.default_rng((2020 if convention == "standard" else 3030) + count)
    for i in range(count):
        rows, lengths = random_dh(rng)
        path = tmp_path / f"dh{i}.toml"
        path.write_text(dh_file(rows, lengths, convention), encoding="utf-8")
        for _ in range(2):
            q, dq, dl, slide = edge_values(rng, _kinds_of_dh(rows), len(lengths))
            data = pose_json(capsys, path, q, dq, dl)
            nominal = reference_dh(rows, convention, internal(q, slide), lengths)[-1]
            real = reference_dh(rows, convention, internal(q + dq, slide),
                                _real_lengths(lengths, dl))[-1]
            np.testing.assert_allclose(data["nominal"], nominal, rtol=0, atol=1e-9)
            np.testing.assert_allclose(data["real"], real, rtol=0, atol=1e-9)


def test_robot_file_with_a_prismatic_joint_pose(tmp_path, capsys):
    """The whole command on a file from disk (in-process: what the output says is all that is
    checked; the real process's exit status and streams are tests/test_cli.py's)."""
    rng = np.random.default_rng(4040)
    _, desc, lengths = random_scheme(rng)
    while "prismatic" not in _kinds_of_links(desc):
        _, desc, lengths = random_scheme(rng)
    path = tmp_path / "arm.toml"
    path.write_text(links_file(desc, lengths), encoding="utf-8")
    q, dq, dl, slide = edge_values(rng, _kinds_of_links(desc), len(lengths))
    code, out, err = run_main(capsys, "pose", "--robot", str(path), *_args("--q", q),
                              *_args("--dq", dq), *_args("--dl", dl), "--json")
    assert code == 0 and err == "", err
    data = json.loads(out)
    real = reference_links(desc, internal(q + dq, slide), _real_lengths(lengths, dl))[-1]
    np.testing.assert_allclose(data["real"], real, rtol=0, atol=1e-9)


def test_shipped_robot_by_name(capsys):
    """PUMA 560 at its ready pose (0, 90, -90, 0, 0, 0): the independent DH product."""
    rows = [("revolute", 0, "d1", 0, 90), ("revolute", 0, 0, "a2", 0),
            ("revolute", 0, "d3", "a3", -90), ("revolute", 0, "d4", 0, 90),
            ("revolute", 0, 0, 0, -90), ("revolute", 0, 0, 0, 0)]
    lengths = {"d1": 671.83, "a2": 431.8, "d3": 150.05, "a3": 20.3, "d4": 431.8}
    q = np.array([0, 90, -90, 0, 0, 0.0])
    data = pose_json(capsys, "puma560", q, np.zeros(6), np.zeros(5))
    np.testing.assert_allclose(data["nominal"], reference_dh(rows, "standard", np.deg2rad(q),
                                                             lengths)[-1], rtol=0, atol=1e-9)


# --- counts, frames and bad files ------------------------------------------------------------

def _one_line_error(code, out, err):
    assert code == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("course-kin: error: "), err
    return lines[0]


@pytest.mark.parametrize("argv, message", [
    (["pose", "--robot", "puma560", "--q", "1", "2", "3", "4", "5"],
     "--q: expected 6 values (q1..q6) for PUMA 560, got 5"),
    (["pose", "--robot", "puma560", "--q", *"123456", "--dq", "1"],
     "--dq: expected 6 values (dq1..dq6) for PUMA 560, got 1"),
    (["pose", "--robot", "puma560", "--q", *"123456", "--dl", "1", "2"],
     "--dl: expected 5 values (dd1, da2, dd3, da3, dd4) for PUMA 560, got 2"),
    (["pose", "--q", *"12345", "--l", "1", "2"],
     "--l: expected 5 values (l0, l1, l2, l3, l4) for FANUC LR Mate 100iB, got 2"),
    (["derive", "--robot", "fanuc_lr_mate_200id", "--frame", "8"],
     "--frame: expected 1..7 (the frames of FANUC LR Mate 200iD), got 8"),
    (["tolerance", "--robot", "puma560", "--q", *"123456", "--tol-dq", "1", "2",
      "--tol-dl", "0"], "--tol-dq: expected 1 value (for all) or 6, got 2"),
    (["compensate", "--robot", "puma560", "--q", *"123456", "--dq", *"12345", "--dl", *"12345"],
     "--dq: expected 6 values (dq1..dq6) for PUMA 560, got 5"),
    (["pose", "--robot", "kuka", "--q", "1"], "--robot: expected a robot file (.toml or .urdf) "
     "or one of fanuc_lr_mate_100ib, fanuc_lr_mate_200id, puma560, course_arm6.urdf, got "
         "'kuka'"),
])
def test_counts_depend_on_the_robot(capsys, argv, message):
    assert _one_line_error(*run_main(capsys, *argv)) == f"course-kin: error: {message}"


GOOD = """\
name = "slide arm"
lengths = { h = 300, t = 50 }
[[links]]
joint = "revolute"
axis = "z"
offset = [0, 0, "h"]
[[links]]
joint = "prismatic"
axis = "x"
offset = [0, 0, 0]
[[links]]
joint = "fixed"
offset = [0, 0, "-t"]
"""


@pytest.mark.parametrize("text, message", [
    ("name = \"x\"\n[[links]\n", "bad.toml: not valid TOML ("),
    (GOOD.replace('"prismatic"', '"spherical"'),
     "bad.toml, link 2, 'joint': expected one of 'revolute', 'prismatic', 'fixed', got "),
    (GOOD.replace('"-t"', '"-w"'), "bad.toml, link 3, 'offset': length name '-w' is not in "),
    (GOOD.replace('axis = "x"\n', ""), "bad.toml, link 2, 'axis': missing field"),
    (GOOD.replace("t = 50", "t = nan"), "bad.toml, lengths, 't': expected a finite number"),
    (GOOD + '[[presets]]\nname = "a"\nq = [1]\n', "bad.toml, preset 'a', 'q': expected 2 "),
])
@pytest.mark.parametrize("command", ["pose", "sensitivity", "derive"])
def test_bad_robot_file_is_one_line(tmp_path, capsys, text, message, command):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    argv = [command, "--robot", path] + ([] if command == "derive" else ["--q", "1", "2"])
    line = _one_line_error(*run_main(capsys, *argv))
    assert line.startswith(f"course-kin: error: {message}"), line


def test_missing_robot_file(tmp_path, capsys):
    line = _one_line_error(*run_main(capsys, "pose", "--robot", tmp_path / "no.toml", "--q", "1"))
    assert line.startswith("course-kin: error: no.toml: cannot be read (FileNotFoundError")


# --- prismatic units against finite differences of the independent product ------------------

SLIDE_DESC = [("revolute", "z", (0, 0, "h"), None), ("prismatic", "x", (0, 0, 0), ("y", 30)),
              ("revolute", "y", (10, 0, 0), None), ("fixed", None, (0, 0, "-t"), None)]
SLIDE_LENGTHS = {"h": 300.0, "t": 50.0}
SLIDE = np.array([False, True, False])


@pytest.fixture
def slide_file(tmp_path):
    path = tmp_path / "slide.toml"
    path.write_text(links_file(SLIDE_DESC, SLIDE_LENGTHS), encoding="utf-8")
    return path


def _fd_columns(q_edge, h=1e-6):
    """Central differences of the tool pose per edge unit of each error (deg or mm; mm):
    position in mm, rotation vector in deg (from (R+ - R-) R^T / 2h, skew)."""
    base = reference_links(SLIDE_DESC, internal(q_edge, SLIDE), SLIDE_LENGTHS)[-1]
    k = len(SLIDE) + len(SLIDE_LENGTHS)
    cols_p, cols_w = [], []
    for j in range(k):
        e = np.zeros(k)
        e[j] = h
        poses = []
        for sign in (1, -1):
            dq, dl = sign * e[:3], sign * e[3:]
            poses.append(reference_links(SLIDE_DESC, internal(q_edge + dq, SLIDE),
                                         _real_lengths(SLIDE_LENGTHS, dl))[-1])
        cols_p.append((poses[0][:3, 3] - poses[1][:3, 3]) / (2 * h))
        W = (poses[0][:3, :3] - poses[1][:3, :3]) @ base[:3, :3].T / (2 * h)
        cols_w.append(np.rad2deg([W[2, 1], W[0, 2], W[1, 0]]))
    return np.array(cols_p).T, np.array(cols_w).T


def test_sensitivity_prismatic_column_per_mm(slide_file, capsys):
    q = np.array([30.0, 120.0, -40.0])
    code, out, err = run_main(capsys, "sensitivity", "--robot", slide_file, *_args("--q", q),
                              "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["parameter_units"] == ["deg", "mm", "deg", "mm", "mm"]
    Jp, Jw = _fd_columns(q)
    np.testing.assert_allclose(data["position_jacobian"], Jp, rtol=0, atol=1e-6)
    np.testing.assert_allclose(data["orientation_jacobian"], Jw, rtol=0, atol=1e-6)
    # a slide's own error moves the tool 1 mm per mm and does not turn it
    assert np.linalg.norm(data["position_jacobian"], axis=0)[1] == pytest.approx(1.0, abs=1e-12)
    ranked = {row["name"]: row for row in data["ranking"]}
    assert ranked["dq2"]["unit"] == "mm" and ranked["dq2"]["position"] == pytest.approx(1.0)
    assert ranked["dq2"]["orientation"] == pytest.approx(0.0, abs=1e-9)
    code, out, _ = run_main(capsys, "sensitivity", "--robot", slide_file, *_args("--q", q))
    assert "q = (30 deg, 120 mm, -40 deg)" in out


def test_tolerance_band_of_a_slide_in_mm(slide_file, capsys):
    """A band of +-2 mm on the slide alone: the tool moves |dq2| <= 2 mm along the slide, not
    2 degrees' worth; mean |dq2| of a uniform band is 1 mm."""
    code, out, err = run_main(capsys, "tolerance", "--robot", slide_file, "--q", "30", "120",
                              "-40", "--tol-dq", "0", "2", "0", "--tol-dl", "0", "--json",
                              "--samples", "20000")
    assert code == 0, err
    data = json.loads(out)
    pos = data["position_error_mm"]
    assert 1.99 < pos["max"] <= 2.0 + 1e-9 and pos["mean"] == pytest.approx(1.0, abs=0.02)
    assert data["orientation_error_deg"]["max"] < 1e-9
    # the linear model is exact for a slide: its worst case is the band, and no range warning
    # (2 mm is not "2 rad beyond the 10 deg range")
    assert data["linear_prediction"]["position_worst_case_mm"] == pytest.approx(2.0, abs=1e-9)
    assert data["linear_prediction"]["note"] == ""
    assert data["input"]["tol_dq"] == [0.0, 2.0, 0.0] and data["input"]["joint_units"] == [
        "deg", "mm", "deg"]
    # a revolute joint's band stays in degrees: q3 turns the tool by exactly its error
    code, out, err = run_main(capsys, "tolerance", "--robot", slide_file, "--q", "30", "120",
                              "-40", "--tol-dq", "0", "0", "0.5", "--tol-dl", "0", "--json",
                              "--samples", "20000")
    assert 0.49 < json.loads(out)["orientation_error_deg"]["max"] <= 0.5 + 1e-9
    code, out, err = run_main(capsys, "tolerance", "--robot", slide_file, "--q", "30", "120",
                              "-40", "--tol-dq", "0", "11", "0", "--tol-dl", "0")
    assert _one_line_error(code, out, err) == (
        "course-kin: error: --tol-dq: expected at most 10 mm on a prismatic joint "
        "(the first-order model's range), got 11")


def test_calibration_jacobian_prismatic_column_in_mm():
    from course_kin.analysis.calibration import error_jacobian
    from course_kin.model.robot_files import read_robot

    scheme = read_robot(links_file(SLIDE_DESC, SLIDE_LENGTHS))
    q = np.array([30.0, 120.0, -40.0])
    J = error_jacobian(scheme, internal(q, SLIDE)[None], None)[0]   # rad, mm inside
    Jp, Jw = _fd_columns(q)                                          # per deg or mm
    per_edge = np.array([np.pi / 180, 1, np.pi / 180, 1, 1])
    np.testing.assert_allclose(J[:3] * per_edge, Jp, rtol=0, atol=1e-6)
    np.testing.assert_allclose(np.rad2deg(J[3:] * per_edge), Jw, rtol=0, atol=1e-6)


def test_simulate_and_calibrate_a_slide(slide_file, tmp_path, capsys):
    """CSV joints in deg and mm; the identified slide error is in mm, the joint's in deg."""
    csv_path = tmp_path / "campaign.csv"
    code, _, err = run_main(capsys, "simulate", "--robot", slide_file, "--dq", "0.3", "1.5",
                            "-0.2", "--dl", "0.4", "-0.6", "--orientation", "--poses", "30",
                            "-o", csv_path)
    assert code == 0, err
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    q2 = np.array([float(r["q2"]) for r in rows])
    q1 = np.array([float(r["q1"]) for r in rows])
    assert np.all(np.abs(q2) <= 100) and np.all(np.abs(q1) <= 180) and np.ptp(q1) > 90
    code, out, err = run_main(capsys, "calibrate", "--robot", slide_file, csv_path, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["units"] == ["deg", "mm", "deg", "mm", "mm"]
    truth = dict(zip(data["parameters"], [0.3, 1.5, -0.2, 0.4, -0.6], strict=True))
    for name, ok, value in zip(data["parameters"], data["identifiable"], data["estimate"],
                               strict=True):
        if ok:
            assert value == pytest.approx(truth[name], abs=1e-6), name
    assert data["identifiable"][0] and data["identifiable"][2]


def test_compensate_a_slide(slide_file, capsys):
    # (at q3 = 30 deg the tool can go as high and low as the errors need; at q3 = -40 the tool
    # hangs almost straight down and the raised base, dh = 0.4 mm, cannot be taken back)
    code, out, err = run_main(capsys, "compensate", "--robot", slide_file, "--q", "30", "120",
                              "30", "--dq", "0.3", "1.5", "-0.2", "--dl", "0.4", "-0.6",
                              "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["joint_units"] == ["deg", "mm", "deg"]
    assert data["q"] == pytest.approx([30, 120, 30], abs=1e-12)
    assert data["position_error_mm"]["after"] < 1e-9 < data["position_error_mm"]["before"]
    # the command reaches the nominal tool point on the robot with the errors (independently)
    c = np.array(data["command"])
    real = reference_links(SLIDE_DESC, internal(c + [0.3, 1.5, -0.2], SLIDE),
                           _real_lengths(SLIDE_LENGTHS, [0.4, -0.6]))[-1]
    nominal = reference_links(SLIDE_DESC, internal(np.array([30, 120, 30.0]), SLIDE),
                              SLIDE_LENGTHS)[-1]
    np.testing.assert_allclose(real[:3, 3], nominal[:3, 3], rtol=0, atol=1e-8)


def test_library_units_per_joint_kind(tmp_path):
    """The library's own units: sensitivity's per kind, the CSV's joints in deg and mm."""
    from course_kin.analysis.calibration.campaigns import (
        Measurements,
        read_measurements,
        write_measurements,
    )
    from course_kin.analysis.sensitivity import edge_scales, parameter_units, parameter_units_deg
    from course_kin.model.robot_files import read_robot

    scheme = read_robot(links_file(SLIDE_DESC, SLIDE_LENGTHS))
    assert parameter_units(scheme) == ("rad", "mm", "rad", "mm", "mm")
    assert parameter_units_deg(scheme) == ("deg", "mm", "deg", "mm", "mm")
    sp, sw = edge_scales(scheme)
    np.testing.assert_allclose(sp, [np.pi / 180, 1, np.pi / 180, 1, 1], rtol=1e-15)
    np.testing.assert_allclose(sw, [1, 180 / np.pi, 1, 180 / np.pi, 180 / np.pi], rtol=1e-15)
    q = np.array([[np.pi / 2, 12.5, -np.pi / 4]])
    path = tmp_path / "m.csv"
    write_measurements(path, scheme, Measurements(q, [[1.0, 2.0, 3.0]]))
    with open(path) as f:
        row = next(csv.DictReader(f))
    assert float(row["q1"]) == pytest.approx(90) and float(row["q2"]) == 12.5
    assert float(row["q3"]) == pytest.approx(-45)
    np.testing.assert_allclose(read_measurements(path, scheme).q, q, rtol=0, atol=1e-15)


def test_a_robot_without_lengths_compensates_without_dl(tmp_path, capsys):
    """Every origin at zero (a cart and a pole turning on it): no length, so no --dl to give;
    a robot with lengths still needs it."""
    path = tmp_path / "cart.toml"
    path.write_text('name = "cart"\n[[links]]\njoint = "prismatic"\naxis = "x"\n'
                    'offset = [0, 0, 0]\n[[links]]\njoint = "revolute"\naxis = "y"\n'
                    'offset = [0, 0, 0]\n', encoding="utf-8")
    assert main(["compensate", "--robot", str(path), "--q", "10", "20", "--dq", "0.1", "0.1",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["position_error_mm"]["after"] < 1e-9 < record["position_error_mm"]["before"]
    assert main(["compensate", "--q", "45", "12", "22.5", "-15", "90", "--dq", *"12345"]) == 2
    assert "--dl: expected 5 values" in capsys.readouterr().err
