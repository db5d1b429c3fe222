"""Robot files: the shipped ones, and every kind of bad file refused in one line."""

from pathlib import Path

import numpy as np
import pytest

from course_kin.model.chain import chain_numeric
from course_kin.model.dh import dh_links, dh_scheme
from course_kin.model.robot_files import (
    RobotFileError,
    load_robot,
    read_robot,
    robot_file,
    shipped_robots,
)
from course_kin.model.scheme import KinematicScheme, Link, Preset, preset, preset_values

GOOD = """\
name = "test arm"
lengths = { l0 = 100, l1 = 50 }
[[links]]
joint = "revolute"
axis = "z"
offset = [0, 0, "l0"]
[[links]]
joint = "prismatic"
axis = "x"
offset = [0, "-l1", 2.5]
rotation = { axis = "y", deg = 90 }
[[links]]
joint = "fixed"
offset = [0, 0, 0]
"""

DH = """\
name = "dh arm"
lengths = { d1 = 300, a2 = 200 }
convention = "modified"
[[dh]]
joint = "revolute"
theta = 0
d = "d1"
a = 0
alpha = 0
[[dh]]
joint = "prismatic"
theta = 90
d = 0
a = "a2"
alpha = -90
"""


def test_shipped_robots():
    assert shipped_robots() == ("fanuc_lr_mate_100ib", "fanuc_lr_mate_200id", "puma560")
    for name in shipped_robots():
        path = robot_file(name)
        assert path.is_file() and path.suffix == ".toml"
        assert "source" in path.read_text(encoding="utf-8")
        scheme = load_robot(path)
        assert scheme.n_joints in (5, 6)
    with pytest.raises(ValueError, match="robot: expected one of fanuc_lr_mate_100ib, .*got"):
        robot_file("kuka")


def test_good_file_links(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(GOOD, encoding="utf-8")
    scheme = load_robot(path)
    assert scheme.name == "test arm"
    assert scheme.lengths == ("l0", "l1") and scheme.nominal_lengths == (100.0, 50.0)
    assert scheme.links == (
        Link("z", 1, (0, 0, "l0")),
        Link("x", 2, (0, "-l1", 2.5), "prismatic", ("y", 90)),
        Link(None, None, (0, 0, 0)),
    )
    assert scheme.joint_kinds == ("revolute", "prismatic")
    assert load_robot(str(path)) == scheme


def test_good_file_dh():
    scheme = read_robot(DH)
    rows = [("revolute", 0, "d1", 0, 0), ("prismatic", 90, 0, "a2", -90)]
    assert scheme.links == dh_links(rows, "modified")
    assert scheme == dh_scheme("dh arm", {"d1": 300, "a2": 200}, rows, "modified")


def _replace(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


BAD = [
    # (text, the one line expected: file, link, field, what)
    ("name = \"x\"\n[[links]\n", r"^bad\.toml: not valid TOML \("),
    (_replace(GOOD, 'name = "test arm"', 'name = "test arm"\ncolor = "red"'),
     r"^bad\.toml, 'color': unknown key, expected one of "),
    (_replace(GOOD, 'axis = "z"', 'axis = "z"\nspeed = 3'),
     r"^bad\.toml, link 1, 'speed': unknown key"),
    (_replace(GOOD, 'rotation = { axis = "y", deg = 90 }', 'rotation = { axis = "y", rad = 1 }'),
     r"^bad\.toml, link 2, rotation, 'rad': unknown key"),
    (_replace(GOOD, 'joint = "prismatic"', 'joint = "spherical"'),
     r"^bad\.toml, link 2, 'joint': expected one of 'revolute', 'prismatic', 'fixed', "
     r"got 'spherical'$"),
    (_replace(GOOD, 'axis = "x"', 'axis = "w"'),
     r"^bad\.toml, link 2, 'axis': expected one of 'x', 'y', 'z', got 'w'$"),
    (_replace(GOOD, 'rotation = { axis = "y"', 'rotation = { axis = "q"'),
     r"^bad\.toml, link 2, rotation, 'axis': expected one of 'x', 'y', 'z', got 'q'$"),
    (_replace(GOOD, '"-l1"', '"-l7"'),
     r"^bad\.toml, link 2, 'offset': length name '-l7' is not in lengths \(l0, l1\)$"),
    (_replace(DH, 'a = "a2"', 'a = "a3"'),
     r"^bad\.toml, dh row 2, 'a': length name 'a3' is not in lengths \(d1, a2\)$"),
    (_replace(GOOD, 'axis = "z"\n', ''), r"^bad\.toml, link 1, 'axis': missing field$"),
    (_replace(GOOD, 'offset = [0, 0, "l0"]\n', ''),
     r"^bad\.toml, link 1, 'offset': missing field$"),
    (_replace(GOOD, 'joint = "fixed"\n', ''), r"^bad\.toml, link 3, 'joint': missing field$"),
    (_replace(GOOD, 'name = "test arm"\n', ''), r"^bad\.toml, 'name': missing field$"),
    (_replace(DH, 'theta = 90\n', ''), r"^bad\.toml, dh row 2, 'theta': missing field$"),
    (_replace(DH, 'convention = "modified"\n', ''), r"^bad\.toml, 'convention': missing field"),
    (_replace(DH, '"modified"', '"craig"'),
     r"^bad\.toml, 'convention': expected one of 'standard', 'modified', got 'craig'$"),
    (_replace(GOOD, 'offset = [0, 0, 0]', 'offset = [0, 0]'),
     r"^bad\.toml, link 3, 'offset': expected 3 entries"),
    (_replace(GOOD, '2.5]', 'true]'),
     r"^bad\.toml, link 2, 'offset': expected a number \(mm\) or a length name, got True$"),
    (_replace(GOOD, 'deg = 90', 'deg = "90"'),
     r"^bad\.toml, link 2, rotation, 'deg': expected a number \(degrees\), got '90'$"),
    (_replace(GOOD, 'l1 = 50', 'l1 = "50"'),
     r"^bad\.toml, lengths, 'l1': expected a number \(mm\), got '50'$"),
    (_replace(GOOD, 'name = "test arm"', 'name = 7'), r"^bad\.toml, 'name': expected a string"),
    (_replace(DH, 'alpha = -90', 'alpha = [1]'),
     r"^bad\.toml, dh row 2, 'alpha': expected a number \(degrees\), got \[1\]$"),
    (_replace(GOOD, 'joint = "fixed"', 'joint = "fixed"\naxis = "x"'),
     r"^bad\.toml, link 3, 'axis': a fixed link has no axis$"),
    (_replace(GOOD, '2.5]', 'nan]'),
     r"^bad\.toml, link 2, 'offset': expected a finite number \(mm\), got nan$"),
    (_replace(GOOD, 'deg = 90', 'deg = inf'),
     r"^bad\.toml, link 2, rotation, 'deg': expected a finite number \(degrees\), got inf$"),
    (_replace(DH, 'theta = 90', 'theta = -inf'),
     r"^bad\.toml, dh row 2, 'theta': expected a finite number"),
    (_replace(GOOD, 'l0 = 100', 'l0 = 0'),
     r"^bad\.toml, lengths, 'l0': expected a non-zero length \(mm, either sign\), got 0$"),
    (GOOD.split("[[links]]")[0] + "links = []\n",
     r"^bad\.toml, 'links': expected at least one \[\[links\]\] table, got \[\]$"),
    (_replace(GOOD, "lengths = { l0 = 100, l1 = 50 }", "lengths = 5"),
     r"^bad\.toml, 'lengths': expected a table, got 5$"),
    (_replace(GOOD, 'rotation = { axis = "y", deg = 90 }', 'rotation = 90'),
     r"^bad\.toml, link 2, 'rotation': expected a table, got 90$"),
    ('name = "x"\nlinks = [1, 2]\n', r"^bad\.toml, link 1: expected a table, got 1$"),
    ('name = "x"\nlinks = 3\n',
     r"^bad\.toml, 'links': expected at least one \[\[links\]\] table, got 3$"),
    (_replace(GOOD, 'name = "test arm"', 'name = "a"\nname = "b"'), r"^bad\.toml: not valid TOML"),
    ('name = "nothing"\n', r"^bad\.toml, 'links': expected either \[\[links\]\] or \[\[dh\]\]"),
    (GOOD + DH.split("\n", 2)[2].replace('convention = "modified"\n', ""),
     r"^bad\.toml, 'links': expected either \[\[links\]\] or \[\[dh\]\]"),
    (_replace(GOOD, "l1 = 50", "q1 = 50").replace("l1", "q1"),
     r"^bad\.toml, lengths: .*length name 'q1' clashes with a joint or error symbol"),
    (_replace(GOOD, "l1 = 50", "cos = 50").replace("l1", "cos"),
     r"^bad\.toml, lengths: .*length name 'cos' is a Python or numpy name"),
    (_replace(GOOD, "l1 = 50", '"l 1" = 50'),
     r"^bad\.toml, lengths, 'l 1': expected a name of letters, digits or _$"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_file_one_line(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(RobotFileError, match=message) as info:
        load_robot(path)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, ValueError) and info.value.path == str(path)


def test_unreadable_files(tmp_path):
    with pytest.raises(RobotFileError, match=r"^missing\.toml: cannot be read \(FileNotFoundError"):
        load_robot(tmp_path / "missing.toml")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(RobotFileError, match=r"^binary\.toml: cannot be read \(UnicodeDecodeError"):
        load_robot(binary)
    with pytest.raises(TypeError, match="path: expected a file path, got 3"):
        load_robot(3)


def test_error_names_the_place():
    with pytest.raises(RobotFileError, match="link 2") as info:
        read_robot(_replace(GOOD, 'axis = "x"', 'axis = "w"'), Path("/some/dir/arm.toml"))
    assert (info.value.where, info.value.field) == ("link 2", "axis")
    assert str(info.value).startswith("arm.toml, link 2, 'axis'")


def test_dh_tables_refused():
    with pytest.raises(ValueError, match="convention: expected 'standard' or 'modified', got 'x'"):
        dh_links([("revolute", 0, 0, 0, 0)], "x")
    with pytest.raises(ValueError, match="DH table: expected at least one row, got none"):
        dh_links([], "standard")
    with pytest.raises(ValueError, match=r"DH row 1: expected \(joint, theta_deg, d, a"):
        dh_links([("revolute", 0, 0)])
    with pytest.raises(ValueError, match="DH row 2 joint: expected 'revolute', 'prismatic' or "):
        dh_links([("revolute", 0, 0, 0, 0), ("ball", 0, 0, 0, 0)])


def test_dh_fixed_row_has_no_joint():
    scheme = dh_scheme("f", {"a": 10.0}, [("fixed", 90, 0, "a", 0), ("revolute", 0, 0, 0, 0)])
    assert scheme.n_joints == 1 and scheme.n_frames == 2   # one frame per DH row
    T = chain_numeric(scheme, [0.0])[-1]  # Rz(90 deg) then 10 mm along the turned x
    np.testing.assert_allclose(T[:3, 3], [0, 10, 0], atol=1e-12)


PRESETS = GOOD + """\
[[presets]]
name = "rest"
q = [90, 12.5]
[[presets]]
name = "worn"
q = [0, 0]
dq = [0.5, -2]
dl = [0.25, 0]
"""


def test_presets_read_in_edge_units_and_converted_per_joint_kind():
    scheme = read_robot(PRESETS)
    assert [p.name for p in scheme.presets] == ["rest", "worn"]
    rest = preset(scheme, "rest")
    assert rest == Preset("rest", (90.0, 12.5), (0.0, 0.0), (0.0, 0.0))
    q, dq, dl = preset_values(scheme, "rest")
    # joint 1 revolute (degrees -> radians), joint 2 prismatic (mm stay mm)
    np.testing.assert_allclose(q, [np.pi / 2, 12.5], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(dq, [0, 0])
    _, dq, dl = preset_values(scheme, "worn")
    np.testing.assert_allclose(dq, [0.5 * np.pi / 180, -2.0], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(dl, [0.25, 0])
    # presets take no part in comparing or hashing schemes
    assert scheme == read_robot(GOOD) and hash(scheme) == hash(read_robot(GOOD))
    with pytest.raises(ValueError, match=r"preset: expected one of 'rest', 'worn' for test arm, "
                                         r"got 'nope'"):
        preset(scheme, "nope")
    with pytest.raises(ValueError, match="preset: expected one of none for test arm"):
        preset(read_robot(GOOD), "home")


def test_shipped_presets():
    fanuc = load_robot(robot_file("fanuc_lr_mate_100ib"))
    paper = preset(fanuc, "paper")
    # the paper's printed pose and errors (deg, deg, mm)
    assert paper.q == (45, 12, 22.5, -15, 90)
    assert paper.dq == (0.35, 0.151, 0.255, 0.009, 0.425)
    assert paper.dl == (0.235, 0.12, -0.07, 0.115, -0.089)
    for name in shipped_robots():
        scheme = load_robot(robot_file(name))
        assert scheme.presets, name
        for p in scheme.presets:
            assert len(p.q) == scheme.n_joints and len(p.dl) == len(scheme.lengths)


BAD_PRESETS = [
    ('[[presets]]\nq = [0, 0]\n', r"^bad\.toml, preset 1, 'name': missing field$"),
    ('[[presets]]\nname = 3\nq = [0, 0]\n',
     r"^bad\.toml, preset 1, 'name': expected a non-empty string, got 3$"),
    ('[[presets]]\nname = "a"\n', r"^bad\.toml, preset 'a', 'q': missing field$"),
    ('[[presets]]\nname = "a"\nq = [0, 0, 0]\n',
     r"^bad\.toml, preset 'a', 'q': expected 2 numbers \(deg/mm, one per joint\), "
     r"got \[0, 0, 0\]$"),
    ('[[presets]]\nname = "a"\nq = [0, "x"]\n',
     r"^bad\.toml, preset 'a', 'q': expected a number \(deg/mm, one per joint\), got 'x'$"),
    ('[[presets]]\nname = "a"\nq = [0, nan]\n',
     r"^bad\.toml, preset 'a', 'q': expected a finite number"),
    ('[[presets]]\nname = "a"\nq = [0, 0]\ndq = [1]\n',
     r"^bad\.toml, preset 'a', 'dq': expected 2 numbers"),
    ('[[presets]]\nname = "a"\nq = [0, 0]\ndl = [1, 2, 3]\n',
     r"^bad\.toml, preset 'a', 'dl': expected 2 numbers \(mm, one per length\)"),
    ('[[presets]]\nname = "a"\nq = [0, 0]\nspeed = 1\n',
     r"^bad\.toml, preset 'a', 'speed': unknown key, expected one of dl, dq, name, q$"),
    ('[[presets]]\nname = "a"\nq = [0, 0]\n[[presets]]\nname = "a"\nq = [1, 1]\n',
     r"^bad\.toml, preset 'a', 'name': another preset has this name$"),
    ('presets = 3\n', r"^bad\.toml, 'presets': expected \[\[presets\]\] tables, got 3$"),
    ('presets = [3]\n', r"^bad\.toml, preset 1: expected a table, got 3$"),
]


@pytest.mark.parametrize("extra, message", BAD_PRESETS)
def test_bad_presets_one_line(tmp_path, extra, message):
    path = tmp_path / "bad.toml"
    text = GOOD.replace('name = "test arm"\n', 'name = "test arm"\n' + extra
                        if extra.startswith("presets") else 'name = "test arm"\n', 1)
    if not extra.startswith("presets"):
        text += extra
    path.write_text(text, encoding="utf-8")
    with pytest.raises(RobotFileError, match=message) as info:
        load_robot(path)
    assert "\n" not in str(info.value)


def test_preset_in_code_checked_against_the_scheme():
    links = (Link("z", 1, (0, 0, 0)),)
    with pytest.raises(ValueError, match=r"arm: preset 'a' q: expected 1 values, got 2"):
        KinematicScheme("arm", links, (), (), presets=(Preset("a", (1.0, 2.0)),))
    with pytest.raises(ValueError, match=r"preset 'a' q: expected a tuple of finite numbers"):
        Preset("a", (float("nan"),))
    with pytest.raises(ValueError, match=r"arm: preset names must differ"):
        KinematicScheme("arm", links, (), (), presets=(Preset("a", (1.0,)),) * 2)
