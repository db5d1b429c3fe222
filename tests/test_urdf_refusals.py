"""Bad URDFs and robot files past their bounds: each refused in one line, exit status 2, no
traceback, nothing evaluated; and ``robot convert`` writes a TOML that reads back the same."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from course_kin.cli.main import main

DATA = Path(__file__).parent / "data"

ARM = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"/><link name="upper"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="tip"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.5"/><axis xyz="0 1 0"/></joint>
</robot>
"""

BOMB = """<?xml version="1.0"?>
<!DOCTYPE robot [
 <!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa">
 <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
 <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
 <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
 <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
 <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
]>
<robot name="&f;"><link name="base"/></robot>
"""

#: name -> (file text, extra options, a phrase the one line must hold)
BAD = {
    "not XML": ("name = 'a TOML file named .urdf'\n", ["--tip", "tip"], "not XML"),
    "broken XML": (ARM.replace("</robot>", ""), ["--tip", "tip"], "not well-formed XML"),
    "entity bomb": (BOMB, ["--tip", "base"], "DTD or entity"),
    "missing parent": (ARM.replace('<parent link="upper"/>', '<parent link="elbow"/>'),
                       ["--tip", "tip"], "parent link 'elbow' is no <link>"),
    "loop": (ARM.replace('<parent link="base"/><child link="upper"/>',
                         '<parent link="tip"/><child link="upper"/>'),
             ["--tip", "tip"], "loop"),
    "two parents": (ARM.replace('<parent link="upper"/><child link="tip"/>',
                                '<parent link="base"/><child link="upper"/>'),
                    ["--tip", "upper"], "child of two joints"),
    "unknown tip": (ARM, ["--tip", "gripper"], "no link 'gripper'"),
    "unknown root": (ARM, ["--tip", "tip", "--root", "floor"], "no link 'floor'"),
    "mimic on the chain": (ARM.replace('<axis xyz="0 1 0"/>',
                                       '<axis xyz="0 1 0"/><mimic joint="j1"/>'),
                           ["--tip", "tip"], "mimics joint 'j1' on the chain"),
    "floating on the chain": (ARM.replace('type="revolute"><parent link="upper"',
                                          'type="floating"><parent link="upper"'),
                              ["--tip", "tip"], "floating joint on the chain"),
    "planar on the chain": (ARM.replace('type="revolute"><parent link="upper"',
                                        'type="planar"><parent link="upper"'),
                            ["--tip", "tip"], "planar joint on the chain"),
    "xacro": (ARM.replace('<robot name="two">',
                          '<robot name="two" xmlns:xacro="http://www.ros.org/wiki/xacro">'),
              ["--tip", "tip"], "xacro FILE.urdf.xacro > FILE.urdf"),
    "bad number": (ARM.replace('xyz="0 0 0.3"', 'xyz="0 0 __import__"'), ["--tip", "tip"],
                   "expected 3 numbers"),
    "huge offset": (ARM.replace('xyz="0 0 0.3"', 'xyz="0 0 1e300"'), ["--tip", "tip"],
                    "expected |xyz| <= 100 m"),
    "no joint": (ARM, ["--tip", "base"], "has no joint"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_urdf_is_one_line_exit_2(tmp_path, capsys, case):
    text, options, phrase = BAD[case]
    path = tmp_path / "robot.urdf"
    path.write_text(text, encoding="utf-8")
    code = main(["pose", "--robot", str(path), *options, "--q", "0", "0"])
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("course-kin: error: robot.urdf")
    assert phrase in lines[0]
    assert "Traceback" not in err and "internal error" not in err


def test_a_xacro_file_name_is_refused_with_a_hint(tmp_path, capsys):
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(ARM, encoding="utf-8")
    code = main(["pose", "--robot", str(path), "--tip", "tip", "--q", "0", "0"])
    err = capsys.readouterr().err
    assert code == 2 and "xacro FILE.urdf.xacro > FILE.urdf" in err and len(err.splitlines()) == 1


def test_a_file_past_the_size_cap_is_refused_without_reading_it_whole(tmp_path, capsys):
    from course_kin.model.file_limits import MAX_FILE_BYTES

    path = tmp_path / "big.urdf"
    with open(path, "wb") as handle:
        handle.write(ARM.encode()[:-12] + b"<!--" + b" " * (MAX_FILE_BYTES + 10) + b"-->"
                     + b"</robot>")
    code = main(["pose", "--robot", str(path), "--tip", "tip", "--q", "0", "0"])
    err = capsys.readouterr().err
    assert code == 2 and f"at most {MAX_FILE_BYTES} bytes" in err


@pytest.mark.slow
def test_the_entity_bomb_in_a_fresh_process_is_one_line(tmp_path):
    path = tmp_path / "bomb.urdf"
    path.write_text(BOMB, encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "course_kin", "pose", "--robot", str(path),
                          "--tip", "base", "--q", "0"], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 2 and run.stdout == ""
    assert len(run.stderr.strip().splitlines()) == 1 and "entity" in run.stderr


def test_tip_and_root_are_only_for_a_urdf(capsys):
    code = main(["pose", "--robot", "puma560", "--tip", "x", "--q", "0", "0", "0", "0", "0", "0"])
    err = capsys.readouterr().err
    assert code == 2 and "--tip: only for a URDF robot" in err


# --- robot convert -------------------------------------------------------------------------------

def test_convert_writes_a_toml_that_reads_back_the_same_chain(tmp_path, capsys):
    from course_kin.model.chain import chain_numeric
    from course_kin.model.robot_files import load_robot

    source = DATA / "industrial_on_track.urdf"
    target = tmp_path / "track.toml"
    code = main(["robot", "convert", str(source), "--tip", "spray_tcp", "-o", str(target)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out.startswith(f"wrote {target}")
    back, urdf = load_robot(target), load_robot(source, tip="spray_tcp")
    assert back.links == urdf.links and back.lengths == urdf.lengths
    assert back.nominal_lengths == urdf.nominal_lengths
    assert back.frame_names == urdf.frame_names
    np.testing.assert_allclose(back.joint_limits, urdf.joint_limits, rtol=1e-15)
    q = [1200.0, 0.3, -0.4, 0.5, 1.0, -2.0, 0.7]
    for A, B in zip(chain_numeric(back, q), chain_numeric(urdf, q), strict=True):
        np.testing.assert_array_equal(A, B)


def test_convert_never_overwrites_without_force(tmp_path, capsys):
    target = tmp_path / "arm.toml"
    target.write_text("keep me", encoding="utf-8")
    argv = ["robot", "convert", str(DATA / "ur5_like.urdf"), "--tip", "tool0", "-o", str(target)]
    assert main(argv) == 2
    assert "--force" in capsys.readouterr().err and target.read_text() == "keep me"
    assert main([*argv, "--force"]) == 0
    assert target.read_text(encoding="utf-8").startswith("# Converted from ur5_like.urdf")


def test_convert_refuses_a_bad_urdf_in_one_line(tmp_path, capsys):
    path = tmp_path / "x.urdf"
    path.write_text(BOMB, encoding="utf-8")
    code = main(["robot", "convert", str(path), "--tip", "base", "-o", str(tmp_path / "x.toml")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and not (tmp_path / "x.toml").exists()


# --- TOML: limits, base and tool, bounds ---------------------------------------------------------

TOML = """name = "slide and turn"
lengths = { h = 400, a = -250 }
[base]
offset = [100, 0, 50]
rotation = { rpy = [0, 0, 90] }
[[links]]
joint = "prismatic"
axis = "z"
offset = [0, 0, "h"]
limits = [0, 300]
[[links]]
joint = "revolute"
axis = "z"
offset = ["a", 0, 0]
limits = [-90, 120]
[tool]
offset = [0, 0, 30]
rotation = { matrix = [[1, 0, 0], [0, -1, 0], [0, 0, -1]] }
"""


def test_toml_limits_base_and_tool(tmp_path):
    from course_kin.model.chain import chain_numeric
    from course_kin.model.robot_files import read_robot

    scheme = read_robot(TOML)
    assert scheme.joint_limits == ((0.0, 300.0), (-math.pi / 2, math.radians(120)))
    assert scheme.n_frames == 3 and scheme.nominal_lengths == (400.0, -250.0)
    T = chain_numeric(scheme, [10.0, math.pi / 2])[-1]
    # base: 100 along x, 50 up, turned 90 deg about z; then up 410, -250 along the base's x
    # (the world's y), the turn of 90 deg, and the tool: 30 along the flange's z (up), then
    # its z flipped down
    np.testing.assert_allclose(T[:3, 3], [100.0, -250.0, 50 + 410 + 30], atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)


@pytest.mark.parametrize(("old", "new", "phrase"), [
    ("limits = [0, 300]", "limits = [300, 0]", "expected low < high"),
    ("limits = [-90, 120]", "limits = [-900, 120]", "|angle| <= 720 degrees"),
    ("h = 400", "h = 1e300", "|value| <= 100000 mm"),
    ("offset = [100, 0, 50]", "offset = [1e6, 0, 50]", "|value| <= 100000 mm"),
    ("rotation = { rpy = [0, 0, 90] }", "rotation = { matrix = [[1, 1, 0], [0, 1, 0], [0, 0, 1]] }",
     "expected a rotation matrix"),
    ("[tool]", "[tool]\nlimits = [0, 1]", "unknown key"),
])
def test_toml_bounds_are_one_line(old, new, phrase):
    from course_kin.model.robot_files import RobotFileError, read_robot

    with pytest.raises(RobotFileError) as info:
        read_robot(TOML.replace(old, new), "bad.toml")
    assert phrase in str(info.value) and "\n" not in str(info.value)


def test_a_table_past_the_row_cap_is_refused_at_once(tmp_path, capsys):
    rows = "".join('[[dh]]\njoint = "revolute"\ntheta = 0\nd = 1\na = 1\nalpha = 0\n'
                   for _ in range(50))
    path = tmp_path / "long.toml"
    path.write_text('name = "long"\nconvention = "standard"\n' + rows, encoding="utf-8")
    code = main(["pose", "--robot", str(path), "--q", *["0"] * 50])
    err = capsys.readouterr().err
    assert code == 2 and "at most 16 rows" in err and len(err.splitlines()) == 1


def test_a_dh_table_is_one_frame_per_row(capsys):
    from course_kin.model.robot_files import load_robot, robot_file

    puma = load_robot(robot_file("puma560"))
    assert puma.n_frames == 6
    code = main(["derive", "--robot", "puma560", "--frame", "6"])
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("T60 = 0_6T")


def test_simulated_poses_lie_inside_the_limits():
    from course_kin.analysis.calibration.design import random_poses
    from course_kin.model.robot_files import load_robot

    scheme = load_robot(DATA / "arm_with_hand.urdf", tip="leftfinger")
    q = random_poses(scheme, 500, seed=1)
    low, high = np.array(scheme.joint_limits).T
    assert np.all(q >= low) and np.all(q <= high)
    assert q[:, 7].max() > 30.0           # the finger's 0..40 mm is used, not +-100 mm


def test_sliders_follow_the_limits():
    from course_kin.model.robot_files import load_robot
    from course_kin.teaching.explorer_settings import joint_ranges

    scheme = load_robot(DATA / "industrial_on_track.urdf")
    ranges = joint_ranges(scheme)
    assert ranges[0][:2] == (0.0, 3500.0)
    assert ranges[1][:2] == (round(math.degrees(-2.618), 6), round(math.degrees(2.618), 6))
