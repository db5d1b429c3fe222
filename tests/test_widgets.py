"""The explorer driven from code: sliders in, readout and drawing out (no browser needed)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from course_kin.comparison import paper_case
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DQ_DEG, SCHEME
from course_kin.widgets import Explorer, explore, paper_presets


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
    from course_kin.comparison import PoseComparison

    assert isinstance(explorer.comparison, PoseComparison)
    assert explorer.T_nominal is explorer.comparison.nominal


def test_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
        Explorer("fanuc")
