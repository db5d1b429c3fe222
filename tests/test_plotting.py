"""Tests of course_kin.teaching.plotting: drawings are created, move in place, and bad shapes are
refused."""

import numpy as np
import pytest
import sympy as sp

from course_kin.model.chain import chain_numeric
from course_kin.model.rotations import deg, rotx, rotz
from course_kin.model.transforms import situation
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from course_kin.teaching import plotting
from paper_numbers import PAPER_POSE_DEG

# One xdist worker runs every test that draws (under --dist loadgroup), so the other never
# imports matplotlib: see the agg fixture in conftest.py.
pytestmark = [pytest.mark.usefixtures("agg"), pytest.mark.xdist_group("matplotlib")]


@pytest.fixture
def ax():
    fig, ax = plotting.new_axes_3d(title="test", view=(20, 45))
    yield ax
    import matplotlib.pyplot as plt

    plt.close(fig)


def _paper_frames():
    return chain_numeric(SCHEME, [deg(a) for a in PAPER_POSE_DEG])


def test_new_axes_labels_and_view(ax):
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (mm)", "y (mm)", "z (mm)")
    assert ax.get_title() == "test"
    assert (ax.elev, ax.azim) == (20, 45)


def test_new_axes_rejects_bad_view():
    import matplotlib.pyplot as plt

    with pytest.raises(ValueError, match="view"):
        plotting.new_axes_3d(view=(1, 2, 3))
    plt.close("all")


def test_draw_frame_axes_are_the_columns_of_R(ax):
    T = situation(rotx(0.3) @ rotz(1.1), [10.0, -20.0, 5.0])
    f = plotting.draw_frame(ax, T, length=7.0, label="{a}")
    assert [line.get_color() for line in f.lines] == list(plotting.AXIS_COLORS)
    for j, line in enumerate(f.lines):
        xs, ys, zs = line.get_data_3d()
        start, end = np.array([xs[0], ys[0], zs[0]]), np.array([xs[1], ys[1], zs[1]])
        np.testing.assert_allclose(start, T[:3, 3])
        np.testing.assert_allclose((end - start) / 7.0, T[:3, j], atol=1e-12)
    assert f.text.get_text().strip() == "{a}"


def test_draw_frame_update_moves_the_same_artists(ax):
    f = plotting.draw_frame(ax, np.eye(4), label="{0}")
    lines_before = [id(line) for line in f.lines]
    n_lines = len(ax.lines)
    T = situation(rotz(np.pi / 2), [1.0, 2.0, 3.0])
    f.update(T)
    assert [id(line) for line in f.lines] == lines_before
    assert len(ax.lines) == n_lines
    np.testing.assert_allclose(f.origin(), [1.0, 2.0, 3.0])
    xs, ys, zs = f.lines[0].get_data_3d()
    np.testing.assert_allclose([xs[1], ys[1], zs[1]], [1.0, 52.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(f.text.get_position_3d(), [1.0, 2.0, 3.0])


def test_draw_frame_accepts_a_numeric_sympy_matrix(ax):
    T = situation(rotz(sp.pi / 2), [sp.Integer(1), 0, 0])
    f = plotting.draw_frame(ax, T, length=1.0)
    xs, ys, zs = f.lines[0].get_data_3d()
    np.testing.assert_allclose([xs[1], ys[1], zs[1]], [1.0, 1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    "bad, error",
    [
        (np.eye(3), ValueError),
        (np.eye(4)[None], ValueError),
        ([], ValueError),
        (sp.eye(4) * sp.Symbol("q"), ValueError),
        ("T", TypeError),
    ],
)
def test_draw_frame_rejects_bad_input(ax, bad, error):
    with pytest.raises(error, match=r"^T: expected ") as info:
        plotting.draw_frame(ax, bad)
    assert "\n" not in str(info.value)


def test_draw_frame_rejects_bad_length(ax):
    with pytest.raises(ValueError, match="length"):
        plotting.draw_frame(ax, np.eye(4), length=-1.0)


def test_draw_robot_polyline_goes_through_the_origins(ax):
    frames = _paper_frames()
    robot = plotting.draw_robot(ax, frames, label="nominal")
    expected = np.vstack([np.zeros(3)] + [T[:3, 3] for T in frames])
    np.testing.assert_allclose(robot.origins(), expected)
    np.testing.assert_allclose(robot.origins()[-1], [-347.4894, 347.4894, 794.2528], atol=1e-4)
    assert robot.links.get_label() == "nominal"
    assert len(robot.frames) == 6 and robot.base is not None
    # O4 = O5 in the FANUC scheme: one label for both
    assert robot.labels() == ["{0}", "{1}", "{2}", "{3}", "{4,5}", "", "{6}"]


def test_draw_robot_update_moves_every_artist_in_place(ax):
    robot = plotting.draw_robot(ax, _paper_frames())
    n_lines, n_texts = len(ax.lines), len(ax.texts)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 5)
        frames = chain_numeric(SCHEME, q)
        robot.update(frames)
        expected = np.vstack([np.zeros(3)] + [T[:3, 3] for T in frames])
        np.testing.assert_allclose(robot.origins(), expected, atol=1e-9)
        # one marker per distinct origin: O4 = O5 in the FANUC scheme
        np.testing.assert_allclose(robot.markers(), np.delete(expected, 5, axis=0), atol=1e-9)
        for drawing, T in zip(robot.frames, frames, strict=True):
            np.testing.assert_allclose(drawing.origin(), T[:3, 3], atol=1e-9)
    assert (len(ax.lines), len(ax.texts)) == (n_lines, n_texts)


def test_draw_robot_without_frames(ax):
    robot = plotting.draw_robot(ax, _paper_frames(), show_frames=False, linestyle="--")
    assert robot.frames == [] and robot.base is None
    assert len(ax.lines) == 2
    robot.update(chain_numeric(SCHEME, np.zeros(5)))
    np.testing.assert_allclose(robot.origins()[-1], [0.0, 595.0, 600.0])


def test_draw_robot_rejects_bad_frames(ax):
    with pytest.raises(ValueError, match="frames"):
        plotting.draw_robot(ax, [])
    with pytest.raises(ValueError, match=r"frames\[1\]"):
        plotting.draw_robot(ax, [np.eye(4), np.eye(3)])
    with pytest.raises(ValueError, match="frames"):
        plotting.draw_robot(ax, np.zeros((2, 3, 3)))
    robot = plotting.draw_robot(ax, _paper_frames())
    with pytest.raises(ValueError, match="expected 6 matrices, got 2"):
        robot.update(_paper_frames()[:2])


def test_set_equal_3d_cube_around_points_and_artists(ax):
    half = plotting.set_equal_3d(ax, [[0, 0, 0], [100, 20, 50]], margin=0.0)
    assert half == 50.0
    assert [float(v) for v in ax.get_ylim()] == [-40.0, 60.0]
    plotting.draw_robot(ax, _paper_frames())
    half = plotting.set_equal_3d(ax, margin=0.1)
    lo, hi = ax.get_xlim()
    assert np.isclose(hi - lo, 2 * half)
    assert np.isclose(ax.get_zlim()[1] - ax.get_zlim()[0], 2 * half)
    assert half > 794.2528 / 2


def test_set_equal_3d_rejects_bad_points(ax):
    with pytest.raises(ValueError, match="points"):
        plotting.set_equal_3d(ax, [1.0, 2.0])
    with pytest.raises(ValueError, match="margin"):
        plotting.set_equal_3d(ax, [[0, 0, 0]], margin=-1)


# --- any robot: markers and labels on the PUMA 560 (DH), the LR Mate 200iD, a slide ----------

def _robot(name):
    from course_kin.model.robot_files import load_robot, robot_file

    return load_robot(robot_file(name))


def _distinct_count(points):
    """How many different points, by a plain rounding to a micrometre."""
    return len({tuple(np.round(p, 3) + 0.0) for p in points})


@pytest.mark.parametrize("name", ["puma560", "fanuc_lr_mate_200id"])
def test_one_marker_per_distinct_origin(ax, name, rng):
    scheme = _robot(name)
    for q in (np.zeros(scheme.n_joints), rng.uniform(-np.pi, np.pi, scheme.n_joints)):
        frames = chain_numeric(scheme, q)
        robot = plotting.draw_robot(ax, frames, names=plotting.frame_names(scheme))
        origins = np.vstack([np.zeros(3)] + [T[:3, 3] for T in frames])
        assert robot.origins().shape == (scheme.n_frames + 1, 3)
        assert len(robot.markers()) == _distinct_count(origins)
        for p in origins:  # every origin has its marker
            assert np.min(np.linalg.norm(robot.markers() - p, axis=1)) < 1e-9


def test_puma560_numbers_its_frames_once_per_dh_row_and_never_twice_at_one_point(ax):
    scheme = _robot("puma560")
    assert scheme.n_frames == 6                       # one frame per DH row
    assert plotting.frame_names(scheme) is None        # numbered as the table's rows
    robot = plotting.draw_robot(ax, chain_numeric(scheme, np.deg2rad([0, 90, -90, 0, 0, 0])))
    assert len(robot.frames) == 6                     # the six DH frames (the base unlabelled)
    texts = [t for t in ax.texts if t.get_text().strip()]
    positions = [tuple(np.round(t.get_position_3d(), 6)) for t in texts]
    assert len(set(positions)) == len(positions)      # no two labels on one point
    assert robot.labels()[0] == "{0}"                  # frame 1 sits d1 above the base
    assert "{4,5,6}" in robot.labels()                 # the PUMA's wrist: three frames, one point


def test_a_urdf_labels_its_frames_by_its_link_names():
    from pathlib import Path

    from course_kin.model.robot_files import load_robot

    scheme = load_robot(Path(__file__).parent / "data" / "ur5_like.urdf", tip="tool0")
    assert plotting.frame_names(scheme)[0] == "shoulder_link"
    assert plotting.frame_names(scheme)[-1] == "tool0"


def test_the_paper_way_keeps_frame_numbers():
    assert plotting.frame_names(SCHEME) is None
    assert plotting.frame_names(_robot("fanuc_lr_mate_200id")) is None


def test_a_prismatic_joint_parts_frames_and_the_labels_follow(ax):
    from course_kin.model.scheme import KinematicScheme, Link

    slide = KinematicScheme("slide", (
        Link("z", 1, (0, 0, "h")),
        Link("x", 2, (0, 0, 0), kind="prismatic"),
        Link(None, None, (0, 0, "-a")),
    ), ("h", "a"), (400.0, 300.0))
    robot = plotting.draw_robot(ax, chain_numeric(slide, [0.0, 0.0]))
    assert robot.labels() == ["{0}", "{1,2}", "", "{3}"]
    assert len(robot.markers()) == 3
    robot.update(chain_numeric(slide, [0.0, 250.0]))  # the slide moves frame {2} out by 250 mm
    assert robot.labels() == ["{0}", "{1}", "{2}", "{3}"]
    np.testing.assert_allclose(robot.markers(),
                               [[0, 0, 0], [0, 0, 400], [250, 0, 400], [250, 0, 100]], atol=1e-12)


def test_draw_robot_rejects_bad_names(ax):
    with pytest.raises(ValueError, match="names: expected 6 labels"):
        plotting.draw_robot(ax, _paper_frames(), names=["a"])
