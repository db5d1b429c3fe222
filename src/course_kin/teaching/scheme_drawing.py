"""The kinematic scheme of a robot file, drawn: the robot at a pose with its frames, each joint's
axis as a dashed line through its frame's origin (labelled q1, q2, ...), and each link labelled
with the length names of its offset (l0, l1, ...), like the paper's figure of the FANUC's
scheme. Everything comes from the scheme (the robot file), so it draws any robot.

The axis of joint i: the link's motion turns frame {i} about ``axis`` expressed in frame {i-1},
at the origin O_i, so the drawn line runs through O_i along ``R_0_(i-1) @ axis`` (equal to
``R_0_i @ axis``: a rotation leaves its own axis in place).

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> from course_kin.teaching.plotting import new_axes_3d
>>> fig, ax = new_axes_3d()
>>> d = draw_scheme(ax, SCHEME)
>>> d.length_labels
['l0', 'l1', 'l2', 'l3', 'l4']
>>> d.axis_labels
['q1', 'q2', 'q3', 'q4', 'q5']
>>> [round(float(v), 6) for v in d.axes[1]]   # joint 2 turns about x, through O_2
[1.0, 0.0, 0.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from course_kin.model.scheme import check_scheme


@dataclass(frozen=True)
class SchemeDrawing:
    """What was drawn: the robot (a :class:`~course_kin.teaching.plotting.RobotDrawing`), the
    joint axes' directions in {0} (one per joint), their labels and the length labels."""

    robot: object
    axes: list
    axis_labels: list
    length_labels: list


def _axis_vector(axis) -> np.ndarray:
    if isinstance(axis, str):
        return np.eye(3)["xyz".index(axis)]
    return np.asarray(axis, dtype=float)


def _length_names(link) -> str:
    names = [e.lstrip("-") for e in link.offset if isinstance(e, str)]
    return ", ".join(names)


def draw_scheme(ax, scheme, q=None, axis_length: float = 120.0,
                frame_length: float = 50.0) -> SchemeDrawing:
    """Draw ``scheme`` at the joint values ``q`` (radians, mm; default all zero) on the 3D axes
    ``ax``: the robot with its frames, each joint axis dashed through its origin and labelled
    ``q<i>``, each link labelled with the lengths of its offset at the middle of its segment."""
    from course_kin.model.chain import chain_numeric
    from course_kin.teaching.plotting import draw_robot, frame_names

    check_scheme(scheme)
    q = np.zeros(scheme.n_joints) if q is None else q
    frames = chain_numeric(scheme, q)
    robot = draw_robot(ax, frames, frame_length=frame_length, names=frame_names(scheme))
    previous = [np.eye(4), *frames[:-1]]
    axes, axis_labels, length_labels = [], [], []
    for link, before, T in zip(scheme.links, previous, frames, strict=True):
        start, end = before[:3, 3], T[:3, 3]
        names = _length_names(link)
        if names and np.linalg.norm(end - start) > 1e-9:
            mid = (start + end) / 2
            ax.text(*mid, f"  {names}", fontsize=10, color="tab:purple", fontweight="bold")
            length_labels.append(names)
        if link.joint is None:
            continue
        u = before[:3, :3] @ _axis_vector(link.axis)
        ends = np.array([end - axis_length / 2 * u, end + axis_length / 2 * u])
        ax.plot(ends[:, 0], ends[:, 1], ends[:, 2], linestyle="--", color="0.35", linewidth=1.2)
        tip = ends[1]
        ax.text(*tip, f" q{link.joint}", fontsize=10, color="0.2", fontstyle="italic")
        axes.append(u)
        axis_labels.append(f"q{link.joint}")
    return SchemeDrawing(robot, axes, axis_labels, length_labels)
