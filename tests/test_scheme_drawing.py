"""The kinematic scheme drawn from any robot file: one dashed axis per joint through its frame's
origin, along the direction the direct model turns about (checked by turning the joint a little:
the axis direction is what the joint's origin frame turns about), and the offsets' length names."""

import numpy as np
import pytest

from course_kin.model.chain import chain_numeric
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.teaching.plotting import new_axes_3d
from course_kin.teaching.scheme_drawing import draw_scheme

# One xdist worker runs every test that draws (under --dist loadgroup), so the other never
# imports matplotlib: see the agg fixture in conftest.py.
pytestmark = [pytest.mark.usefixtures("agg"), pytest.mark.xdist_group("matplotlib")]


@pytest.mark.parametrize("name", ["fanuc_lr_mate_100ib", "puma560", "course_arm6.urdf"])
def test_every_joint_axis_is_the_one_the_model_turns_about(name):
    import matplotlib.pyplot as plt

    scheme = load_robot(robot_file(name))
    q = np.random.default_rng(3).uniform(-1, 1, scheme.n_joints)
    fig, ax = new_axes_3d()
    drawing = draw_scheme(ax, scheme, q)
    plt.close(fig)
    assert len(drawing.axes) == scheme.n_joints
    joints = [link.joint for link in scheme.links if link.joint is not None]
    frame_of = {link.joint: k for k, link in enumerate(scheme.links) if link.joint is not None}
    for u, j in zip(drawing.axes, joints, strict=True):
        h = 1e-6
        dq = np.zeros(scheme.n_joints)
        dq[j - 1] = h
        k = frame_of[j]
        R0 = chain_numeric(scheme, q)[k][:3, :3]
        R1 = chain_numeric(scheme, q + dq)[k][:3, :3]
        W = (R1 @ R0.T - np.eye(3)) / h                     # skew matrix of the turning axis
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert np.allclose(w, u, atol=1e-5)


def test_the_fanuc_s_lengths_are_labelled_once_each():
    import matplotlib.pyplot as plt

    fig, ax = new_axes_3d()
    drawing = draw_scheme(ax, load_robot(robot_file("fanuc_lr_mate_100ib")))
    texts = [t.get_text().strip() for t in ax.texts]
    plt.close(fig)
    assert drawing.length_labels == ["l0", "l1", "l2", "l3", "l4"]
    assert all(texts.count(n) == 1 for n in drawing.length_labels)
