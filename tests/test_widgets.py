"""The explorer driven from code: sliders in, readout and drawing out (no browser needed)."""

import numpy as np
import pytest

from course_kin.analysis.comparison import paper_case
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from course_kin.teaching.widgets import Explorer, explore, paper_presets
from paper_numbers import PAPER_DQ_DEG

# One xdist worker runs every test that draws (under --dist loadgroup), so the other never
# imports matplotlib: see the agg fixture in conftest.py.
pytestmark = [pytest.mark.usefixtures("agg"), pytest.mark.xdist_group("matplotlib")]


@pytest.fixture(scope="module")
def explorer():
    return Explorer()


def _zero_errors(explorer):
    explorer.apply_preset("paper pose, zero errors")


def test_starts_at_the_paper_case(explorer):
    explorer.apply_preset("paper pose and errors")
    case = paper_case()
    assert explorer.position_error_mm == pytest.approx(case.position_error_mm, abs=1e-12)
    assert explorer.orientation_error_deg == pytest.approx(case.orientation_error_deg, abs=1e-12)
    assert "4.585 mm" in explorer.readout
    assert "not magnified" in explorer.readout
    assert explorer.readout in explorer.readout_widget.value
    assert explorer.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_moving_a_slider_changes_readout_and_figure(explorer):
    explorer.apply_preset("paper pose and errors")
    text, png = explorer.readout, bytes(explorer.image.value)
    tool_before = explorer._real.origins()[-1].copy()
    updates = explorer.updates
    explorer.sliders["q2"].value = 30.0  # as a student dragging the slider
    assert explorer.updates == updates + 1
    assert explorer.readout != text
    assert "30.0" in explorer.readout.splitlines()[0]
    assert bytes(explorer.image.value) != png
    assert not np.allclose(explorer._real.origins()[-1], tool_before)


def test_zero_errors_put_the_real_robot_on_the_nominal_one(explorer):
    explorer.sliders["magnification"].value = 100.0
    _zero_errors(explorer)
    assert explorer.position_error_mm == 0.0
    assert explorer.orientation_error_deg == 0.0
    np.testing.assert_allclose(explorer._real.origins(), explorer._nominal.origins(), atol=1e-9)
    assert "0.000 mm" in explorer.readout


def test_magnification_moves_the_drawing_not_the_readout(explorer):
    explorer.apply_preset("paper pose and errors")
    explorer.set_values(magnification=1.0)
    text = explorer.readout.splitlines()[:-1]
    gap_1 = explorer.drawn_tool_gap_mm
    explorer.set_values(magnification=50.0)
    gap_50 = explorer.drawn_tool_gap_mm
    assert explorer.readout.splitlines()[:-1] == text
    assert gap_1 == pytest.approx(explorer.position_error_mm, abs=1e-9)
    assert gap_50 > 30 * gap_1  # about 50 times, the model is close to linear in the errors
    assert "x50" in explorer.readout


def test_dq5_alone_leaves_the_tool_point_where_it_is(explorer):
    updates = explorer.updates
    explorer.apply_preset("paper pose, zero errors", dq5=PAPER_DQ_DEG[4])
    assert explorer.updates == updates + 1
    assert explorer.position_error_mm < 1e-9
    assert explorer.orientation_error_deg == pytest.approx(PAPER_DQ_DEG[4], abs=1e-9)


def test_set_values_updates_once_and_validates(explorer):
    updates = explorer.updates
    explorer.set_values(q1=10.0, q2=20.0, dl0=0.5)
    assert explorer.updates == updates + 1
    assert explorer.values()["dl0"] == 0.5
    with pytest.raises(ValueError, match="expected names among"):
        explorer.set_values(q0=1.0)
    with pytest.raises(ValueError, match=r"dq1: expected a value in \[-1, 1\], got 5"):
        explorer.set_values(dq1=5.0)
    with pytest.raises(TypeError, match="q1: expected a real number"):
        explorer.set_values(q1="ten")
    with pytest.raises(ValueError, match="preset: expected one of"):
        explorer.apply_preset("nope")


def test_preset_buttons(explorer):
    explorer.set_values(q1=0.0, dq1=0.2)
    explorer.buttons["paper pose and errors"].click()
    assert explorer.values()["q1"] == 45.0
    assert explorer.values()["dq1"] == 0.35
    explorer.buttons["zero pose, zero errors"].click()
    assert all(v == 0.0 for k, v in explorer.values().items() if k != "magnification")


def test_other_schemes_get_error_free_presets_only():
    assert sorted(paper_presets(SCHEME)) == [
        "paper pose and errors", "paper pose, zero errors", "zero pose, zero errors"]
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme"):
        Explorer(scheme="fanuc")
    with pytest.raises(ValueError, match="preset: expected one of"):
        Explorer(preset="none")


def test_explore_returns_the_explorer(capsys):
    explorer = explore(magnification=10.0)
    assert isinstance(explorer, Explorer)
    assert explorer.values()["magnification"] == 10.0


def test_close_closes_every_widget():
    explorer = Explorer()
    widgets = [explorer.widget, explorer.image, explorer.readout_widget,
               *explorer.sliders.values(), *explorer.buttons.values()]
    explorer.close()
    assert all(w.comm is None for w in widgets)
    assert all(w.layout.comm is None for w in widgets[1:])


def test_readout_against_the_independent_model(explorer, fanuc_reference, rotation_angle):
    """The paper's case through the sliders (degrees) equals the plain-numpy model's errors."""
    explorer.apply_preset("paper pose and errors")
    q = np.deg2rad([45.0, 12.0, 22.5, -15.0, 90.0])
    dq = np.deg2rad([0.35, 0.151, 0.255, 0.009, 0.425])
    dl = [0.235, 0.12, -0.07, 0.115, -0.089]
    lengths = [350.0, 150.0, 250.0, 220.0, 225.0]
    nominal, real = fanuc_reference(q, lengths)[-1], fanuc_reference(q, lengths, dq, dl)[-1]
    np.testing.assert_allclose(explorer.position_error, real[:3, 3] - nominal[:3, 3], atol=1e-9)
    assert explorer.orientation_error_deg == pytest.approx(
        rotation_angle(nominal[:3, :3], real[:3, :3]), abs=1e-7)
    assert np.linalg.norm(explorer.orientation_error_vector_deg) == pytest.approx(
        explorer.orientation_error_deg, rel=1e-12)


def test_the_readout_is_a_pose_comparison(explorer):
    from course_kin.analysis.comparison import PoseComparison

    assert isinstance(explorer.comparison, PoseComparison)
    assert explorer.T_nominal is explorer.comparison.nominal


def test_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
        Explorer("fanuc")


# --- any robot: the PUMA 560 (DH), the LR Mate 200iD, a scheme with a prismatic joint ---------

def _robot(name):
    from course_kin.model.robot_files import load_robot, robot_file

    return load_robot(robot_file(name))


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _tool_line(point):
    return "tool point, nominal  p = (" + ", ".join(f"{v:+9.3f}" for v in point) + ") mm"


def test_puma560_explorer_follows_the_robotics_toolbox():
    """Tool points recorded once from the Robotics Toolbox (see tests/test_any_robot.py)."""
    scheme = _robot("puma560")
    explorer = Explorer(scheme)
    # one "<name> pose, zero errors" per preset of the file (none carries errors), zero once
    expected = {f"{p.name} pose, zero errors" for p in scheme.presets} | {"zero pose, zero errors"}
    assert sorted(explorer.presets) == sorted(expected) and len(expected) >= 2
    assert explorer.sliders["q1"].description == "q1 (deg)"
    assert explorer.sliders["dd1"].description == "dd1 (mm)"
    explorer.apply_preset("ready pose, zero errors")
    assert explorer.readout.splitlines()[0] == "pose q = (0.0, 90.0, -90.0, 0.0, 0.0, 0.0) deg"
    assert _tool_line([20.3, -150.05, 1535.43]) in explorer.readout
    explorer.set_values(q1=10, q2=-20, q3=30, q4=-40, q5=50, q6=-60)
    assert _tool_line([371.49651876828403, -86.85990361533892, 952.9107478692864]) \
        in explorer.readout
    # dq1 turns the whole arm about the base z axis by 0.5 deg
    explorer.apply_preset("ready pose, zero errors")
    explorer.sliders["dq1"].value = 0.5
    expected = _rz(np.deg2rad(0.5)) @ [20.3, -150.05, 1535.43] - [20.3, -150.05, 1535.43]
    np.testing.assert_allclose(explorer.position_error, expected, atol=1e-9)
    assert f"|dp| = {np.linalg.norm(expected):.3f} mm" in explorer.readout
    labels = [t for t in explorer._nominal.labels() if t]   # one frame per DH row, numbered
    numbers = [n for t in labels for n in t.strip("{}").split(",")]
    assert sorted(numbers, key=int) == [str(i) for i in range(7)]  # each frame labelled once


def test_lr_mate_200id_explorer_home_and_sliders():
    explorer = Explorer(_robot("fanuc_lr_mate_200id"))
    assert list(explorer.presets) == ["zero pose, zero errors"]  # its 'home' is the zero pose
    assert [n for n in explorer.sliders if n.startswith("dl")] == [f"dl{i}" for i in range(6)]
    home = [0.0, 50 + 335 + 80, 330 + 330 + 35]   # l1 + l4 + l5 ahead, l0 + l2 + l3 up
    assert _tool_line(home) in explorer.readout
    explorer.sliders["q1"].value = 90.0
    assert _tool_line([-home[1], 0.0, home[2]]) in explorer.readout
    explorer.sliders["dl0"].value = 0.5                      # the base height lifts the tool
    np.testing.assert_allclose(explorer.position_error, [0, 0, 0.5], atol=1e-12)


def _slide_arm():
    from course_kin.model.scheme import KinematicScheme, Link

    return KinematicScheme("RPR", (
        Link("z", 1, (0, 0, "h")),
        Link("x", 2, (0, 0, 0), kind="prismatic"),
        Link("y", 3, (0, 0, 0)),
        Link(None, None, (0, 0, "-a")),
    ), ("h", "a"), (400.0, 300.0))


def test_prismatic_joint_slider_in_mm():
    explorer = Explorer(_slide_arm())
    q2, dq2 = explorer.sliders["q2"], explorer.sliders["dq2"]
    assert (q2.description, dq2.description) == ("q2 (mm)", "dq2 (mm)")
    assert (q2.min, q2.max) == (-700.0, 700.0)              # the reach, h + a
    explorer.set_values(q1=30.0, q2=200.0, q3=20.0)
    t1, t3 = np.deg2rad(30.0), np.deg2rad(20.0)
    tool = np.array([0, 0, 400.0]) + _rz(t1) @ (np.array([200.0, 0, 0])
                                                + _ry(t3) @ [0, 0, -300.0])
    assert explorer.readout.splitlines()[0] == "pose q = (30.0 deg, 200.0 mm, 20.0 deg)"
    assert _tool_line(tool) in explorer.readout
    explorer.sliders["dq2"].value = 0.5                     # 0.5 mm more slide, along x1
    np.testing.assert_allclose(explorer.position_error, _rz(t1) @ [0.5, 0, 0], atol=1e-9)
    assert explorer.orientation_error_deg == 0.0
    with pytest.raises(ValueError, match=r"q2: expected a value in \[-700, 700\], got 800"):
        explorer.set_values(q2=800.0)


def test_set_values_names_every_group():
    from course_kin.model.scheme import KinematicScheme, Link

    one = KinematicScheme("1R", (Link("z", 1, (0, 0, 0)),), (), ())
    explorer = Explorer(one)
    with pytest.raises(ValueError, match="expected names among q1, dq1, magnification, got 'x'"):
        explorer.set_values(x=1.0)


def test_the_default_robot_is_read_lazily():
    import subprocess
    import sys

    code = ("import sys, course_kin.teaching.widgets, course_kin.teaching.plotting; "
            "print([m for m in sys.modules if 'fanuc' in m])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
    assert Explorer().scheme == SCHEME
