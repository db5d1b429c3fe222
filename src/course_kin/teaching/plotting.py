"""3D pictures of frames and of a serial robot, with artists that move in place.

A situation matrix ``T_a_b`` is drawn as its three axes: segments from the origin of {b} along the
columns of its rotation block, coloured x red, y green, z blue (the usual RGB = xyz rule). A robot
is drawn from the list of its frames ``T_0_1 .. T_0_n`` (for instance from
:func:`course_kin.model.chain.chain_numeric`): the base frame {0} at the identity, one polyline
through
the origins ``O_0, O_1, ..., O_n``, a marker on every origin, and each frame.

Every drawing keeps its matplotlib artists and has an ``update`` method that moves them with
``set_data_3d`` instead of clearing the axes and drawing again, so that a slider can redraw the
robot quickly. matplotlib is imported only inside the functions; importing this module costs
nothing but numpy.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import numpy as np
>>> from course_kin.model.chain import chain_numeric
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> fig, ax = new_axes_3d(title="FANUC LR Mate 100iB, all joints at 0")
>>> robot = draw_robot(ax, chain_numeric(SCHEME, np.zeros(5)))
>>> robot.origins()[-1].tolist()        # the tool point O_6, mm
[0.0, 595.0, 600.0]
>>> robot.update(chain_numeric(SCHEME, [np.pi / 2, 0, 0, 0, 0]))
>>> robot.origins()[-1].round(6).tolist()
[-595.0, 0.0, 600.0]
>>> draw_frame(ax, np.eye(3))
Traceback (most recent call last):
...
ValueError: T: expected a 4x4 situation matrix, got shape (3, 3)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from course_kin._validate import describe, loaded_sympy, real_array

#: Colours of the x, y and z axes of a drawn frame.
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def as_situation_array(T, name: str = "T") -> np.ndarray:
    """A 4x4 float64 array from a numpy array or a sympy Matrix with numeric entries.

    >>> import sympy as sp
    >>> as_situation_array(sp.eye(4)).dtype
    dtype('float64')
    >>> as_situation_array(sp.eye(4) * sp.Symbol("a"))
    Traceback (most recent call last):
    ...
    ValueError: T: expected numeric entries, got the free symbols [a]
    """
    sympy = loaded_sympy()   # T can be a sympy Matrix only once sympy is imported
    if sympy is not None and isinstance(T, sympy.MatrixBase):
        free = sorted(T.free_symbols, key=str)
        if free:
            raise ValueError(f"{name}: expected numeric entries, got the free symbols {free}")
        try:
            T = np.array(T.evalf(), dtype=np.float64)
        except TypeError:
            raise ValueError(f"{name}: expected real numeric entries, got {describe(T)}") from None
    if isinstance(T, list | tuple) and len(T) == 0:
        kind = type(T).__name__
        raise ValueError(f"{name}: expected a 4x4 situation matrix, got an empty {kind}")
    arr = real_array(T, (), name)
    if arr.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4x4 situation matrix, got shape {arr.shape}")
    return arr


def _as_frames(frames, name: str = "frames") -> list[np.ndarray]:
    if isinstance(frames, np.ndarray):
        if frames.ndim != 3 or frames.shape[1:] != (4, 4):
            raise ValueError(f"{name}: expected a list of 4x4 matrices, got shape {frames.shape}")
        frames = list(frames)
    if not isinstance(frames, list | tuple) or len(frames) == 0:
        got = describe(frames)
        raise ValueError(f"{name}: expected a non-empty list of 4x4 matrices, got {got}")
    return [as_situation_array(T, f"{name}[{i}]") for i, T in enumerate(frames)]


def new_axes_3d(figsize=(6, 6), title=None, view=None):
    """A new figure with one 3D axes labelled x, y, z in mm; returns ``(fig, ax)``.

    ``view``, if given, is the camera ``(elevation, azimuth)`` in degrees, e.g. ``(20, 45)``.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> fig, ax = new_axes_3d(title="empty")
    >>> ax.get_xlabel(), ax.get_title()
    ('x (mm)', 'empty')
    """
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    ax = fig.add_subplot(projection="3d")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    if title is not None:
        ax.set_title(str(title))
    if view is not None:
        if len(view) != 2:
            raise ValueError(f"view: expected (elevation, azimuth) in degrees, got {view!r}")
        ax.view_init(elev=float(view[0]), azim=float(view[1]))
    return fig, ax


def _axis_segments(T: np.ndarray, length: float):
    """Three (xs, ys, zs) segments: origin -> origin + length * column j of R."""
    origin = T[:3, 3]
    segs = []
    for j in range(3):
        tip = origin + length * T[:3, j]
        segs.append(([origin[0], tip[0]], [origin[1], tip[1]], [origin[2], tip[2]]))
    return segs


@dataclass
class FrameDrawing:
    """The artists of one drawn frame: three Line3D (x, y, z) and an optional text label."""

    lines: tuple
    text: object | None
    length: float

    def update(self, T) -> None:
        """Move the drawn axes (and the label) to the frame ``T`` (4x4), in place."""
        T = as_situation_array(T)
        for line, (xs, ys, zs) in zip(self.lines, _axis_segments(T, self.length), strict=True):
            line.set_data_3d(xs, ys, zs)
        if self.text is not None:
            self.text.set_position_3d(tuple(T[:3, 3]))

    def origin(self) -> np.ndarray:
        """The drawn origin, read back from the artists (shape (3,))."""
        xs, ys, zs = self.lines[0].get_data_3d()
        return np.array([xs[0], ys[0], zs[0]], dtype=np.float64)


def draw_frame(ax, T, length=50.0, label=None, alpha=1.0) -> FrameDrawing:
    """Draw the frame ``T`` (4x4 numpy array or numeric sympy Matrix) on the 3D axes ``ax``.

    Its axes are segments of ``length`` mm, x red, y green, z blue; ``label`` (e.g. ``"{1}"``) is
    written at the origin. Returns a :class:`FrameDrawing` whose ``update(T)`` moves it.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from course_kin.model.rotations import rotz
    >>> from course_kin.model.transforms import situation
    >>> fig, ax = new_axes_3d()
    >>> f = draw_frame(ax, np.eye(4), length=10, label="{0}")
    >>> f.update(situation(rotz(np.pi / 2), [5.0, 0.0, 0.0]))
    >>> [float(v) for v in f.lines[0].get_data_3d()[1]]   # the x axis now points along y
    [0.0, 10.0]
    """
    T = as_situation_array(T)
    if not (isinstance(length, int | float) and np.isfinite(length) and length > 0):
        raise ValueError(f"length: expected a positive number of mm, got {describe(length)}")
    lines = []
    for color, (xs, ys, zs) in zip(AXIS_COLORS, _axis_segments(T, float(length)), strict=True):
        (line,) = ax.plot(xs, ys, zs, color=color, linewidth=2.0, alpha=alpha)
        lines.append(line)
    text = None
    if label is not None:
        x, y, z = T[:3, 3]
        text = ax.text(x, y, z, f" {label}" if label else "", fontsize=9, alpha=alpha)
    return FrameDrawing(lines=tuple(lines), text=text, length=float(length))


@dataclass
class RobotDrawing:
    """The artists of one drawn robot.

    ``links``: the polyline through the origins; ``joints``: the markers, one per distinct origin;
    ``base``: frame {0}; ``frames``: the drawn frames (empty if they are hidden), frame
    ``drawn[k]`` of the list given to ``update``.
    """

    links: object
    joints: object
    base: FrameDrawing | None
    frames: list = field(default_factory=list)
    n_frames: int = 0
    drawn: list = field(default_factory=list)
    names: list | None = None

    def update(self, frames) -> None:
        """Move every artist to the new frames ``T_0_1 .. T_0_n`` (same n), without redrawing."""
        mats = _as_frames(frames)
        if len(mats) != self.n_frames:
            raise ValueError(f"frames: expected {self.n_frames} matrices, got {len(mats)}")
        pts = _origins(mats)
        self.links.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        marks = distinct_points(pts)
        self.joints.set_data_3d(marks[:, 0], marks[:, 1], marks[:, 2])
        for drawing, k in zip(self.frames, self.drawn, strict=True):
            drawing.update(mats[k])
        if self.base is not None:  # frames may meet or part (a prismatic joint): label again
            labels = _frame_labels(pts, self.names)
            for drawing, k in zip([self.base, *self.frames], [-1, *self.drawn], strict=True):
                drawing.text.set_text(f" {labels[k + 1]}" if labels[k + 1] else "")

    def labels(self) -> list[str]:
        """The label texts drawn now: the base first, then the drawn frames ('' for none)."""
        if self.base is None:
            return []
        return [d.text.get_text().strip() for d in [self.base, *self.frames]]

    def origins(self) -> np.ndarray:
        """The drawn origins ``O_0 .. O_n`` read back from the polyline, shape (n+1, 3)."""
        return np.column_stack([np.asarray(v, dtype=np.float64) for v in self.links.get_data_3d()])

    def markers(self) -> np.ndarray:
        """The drawn markers read back, one per distinct origin, shape (m, 3)."""
        return np.column_stack([np.asarray(v, dtype=np.float64)
                                for v in self.joints.get_data_3d()])


def _origins(mats: list[np.ndarray]) -> np.ndarray:
    return np.vstack([np.zeros(3)] + [T[:3, 3] for T in mats])


#: Origins closer than this (mm) count as one point: one marker, one label.
SAME_POINT_MM = 1e-6
#: Labels of origins closer than this fraction of the drawing's size are written as one (short
#: links, such as the LR Mate 200iD's 35 mm and 50 mm offsets, would print them on top of each
#: other); the markers stay one per distinct point.
LABEL_GAP = 0.06


def _groups(pts: np.ndarray, tol: float = SAME_POINT_MM) -> list[list[int]]:
    """Indices of ``pts`` grouped by points within ``tol`` mm, in order of first appearance."""
    groups: list[list[int]] = []
    for i, p in enumerate(pts):
        for members in groups:
            if np.max(np.abs(pts[members[0]] - p)) <= tol:
                members.append(i)
                break
        else:
            groups.append([i])
    return groups


def distinct_points(pts) -> np.ndarray:
    """The points of ``pts`` (shape (N, 3)) with coincident ones kept once, in order.

    >>> distinct_points([[0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 0]]).tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """
    pts = np.asarray(pts, dtype=np.float64)
    return pts[[members[0] for members in _groups(pts)]]


def frame_names(scheme) -> list[str | None] | None:
    """Labels for the frames {1}..{n} of ``scheme``, or None for the default numbers {i}.

    A scheme written the paper's way (or a DH table, one frame per row) has one frame per joint
    (and maybe a last tool frame): its frames keep their numbers. A scheme that names its frames
    (a URDF's links, ``scheme.frame_names``) gets those names. A scheme with fixed frames between
    its joints gets its *joint* frames labelled ``q1``..``qn`` (the joint's axis passes through
    that frame's origin), the last frame ``tool``, and no label on the steps between.

    >>> from course_kin.model.scheme import KinematicScheme, Link
    >>> arm = KinematicScheme("2R", (Link("z", 1, (0, 0, 0)), Link(None, None, ("a1", 0, 0)),
    ...     Link("z", 2, (0, 0, 0)), Link(None, None, ("a2", 0, 0))), ("a1", "a2"), (1.0, 1.0))
    >>> frame_names(arm)
    ['q1', None, 'q2', 'tool']
    """
    links = scheme.links
    if getattr(scheme, "frame_names", None) is not None:
        return list(scheme.frame_names)
    if all(link.joint is not None for link in links[:-1]):
        return None
    names: list[str | None] = [None if link.joint is None else f"q{link.joint}"
                               for link in links]
    if links[-1].joint is None:
        names[-1] = "tool"
    return names


def _frame_labels(pts: np.ndarray, names=None) -> list[str | None]:
    """One label per distinct origin (or close group, :data:`LABEL_GAP`), on its first frame;
    None on every other frame.

    Index 0 is the base {0}. By default frames are numbered, those sharing an origin in one
    label such as ``{4,5}`` (``{0,1}`` with the base); with ``names`` (one per frame {1}..{n},
    None for no label) the names at one origin are joined, e.g. ``{0}, q1``.
    """
    labels: list[str | None] = [None] * len(pts)
    size = float(np.max(np.ptp(pts, axis=0))) if len(pts) else 0.0
    for members in _groups(pts, max(SAME_POINT_MM, LABEL_GAP * size)):
        if names is None:
            labels[members[0]] = "{" + ",".join(str(m) for m in members) + "}"
            continue
        shown = [m for m in members if m == 0 or names[m - 1] is not None]
        if shown:  # on the first frame drawn there
            labels[shown[0]] = ", ".join("{0}" if m == 0 else names[m - 1] for m in shown)
    return labels


def draw_robot(ax, frames, color="0.25", label=None, frame_length=40.0, show_frames=True,
               linestyle="-", linewidth=3.0, names=None) -> RobotDrawing:
    """Draw a serial robot from its frames ``T_0_1 .. T_0_n`` (list of 4x4 numpy arrays).

    The base frame {0} is drawn at the identity, the links as one polyline through the origins
    ``O_0 .. O_n`` (``label`` goes to the legend), one marker on every distinct origin and, if
    ``show_frames``, the frames with their axes of ``frame_length`` mm. Labels: one per distinct
    origin (or group of close ones, :data:`LABEL_GAP`), so that frames never print their labels
    on top of each other: by default the frame numbers (``{4,5}`` for two frames at one point),
    or the ``names`` of the frames (one per frame, None for a frame not to draw, see
    :func:`frame_names`). Returns a :class:`RobotDrawing` whose ``update(frames)`` moves all of
    it in place.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> fig, ax = new_axes_3d()
    >>> draw_robot(ax, [np.eye(4)[:3]])
    Traceback (most recent call last):
    ...
    ValueError: frames[0]: expected a 4x4 situation matrix, got shape (3, 4)
    """
    mats = _as_frames(frames)
    if names is not None and (not isinstance(names, list | tuple) or len(names) != len(mats)):
        raise ValueError(f"names: expected {len(mats)} labels (or None), got {describe(names)}")
    pts = _origins(mats)
    marks = distinct_points(pts)
    (links,) = ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=color, linestyle=linestyle,
                       linewidth=linewidth, label=label, solid_capstyle="round")
    (joints,) = ax.plot(marks[:, 0], marks[:, 1], marks[:, 2], linestyle="none", marker="o",
                        markersize=6, markerfacecolor="white", markeredgecolor=color)
    base, drawn, index = None, [], []
    if show_frames:
        labels = _frame_labels(pts, names)
        base = draw_frame(ax, np.eye(4), length=frame_length, label=labels[0])
        for k, (T, text) in enumerate(zip(mats, labels[1:], strict=True)):
            if names is not None and names[k] is None:
                continue
            drawn.append(draw_frame(ax, T, length=frame_length, label=text or ""))
            index.append(k)
    return RobotDrawing(links=links, joints=joints, base=base, frames=drawn,
                        n_frames=len(mats), drawn=index,
                        names=None if names is None else list(names))


def _artist_points(ax) -> np.ndarray:
    chunks = []
    for line in ax.lines:
        data = getattr(line, "get_data_3d", None)
        if data is not None:
            xs, ys, zs = data()
            chunks.append(np.column_stack([np.ravel(xs), np.ravel(ys), np.ravel(zs)]))
    if not chunks:
        return np.zeros((1, 3))
    return np.vstack(chunks).astype(np.float64)


def set_equal_3d(ax, points=None, margin=0.1):
    """Give the 3D axes equal scales on x, y, z around ``points`` (shape (N, 3)).

    Without points, the lines drawn on ``ax`` are used. ``margin`` widens the cube by that
    fraction of its half side. Returns the half side of the cube in mm.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> fig, ax = new_axes_3d()
    >>> set_equal_3d(ax, [[0, 0, 0], [100, 20, 50]], margin=0.0)
    50.0
    >>> [float(v) for v in ax.get_xlim() + ax.get_zlim()]
    [0.0, 100.0, -25.0, 75.0]
    >>> set_equal_3d(ax, [1, 2])
    Traceback (most recent call last):
    ...
    ValueError: points: expected shape (N, 3), got shape (2,)
    """
    if points is None:
        pts = _artist_points(ax)
    else:
        pts = real_array(points, (), "points")
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] == 0:
            raise ValueError(f"points: expected shape (N, 3), got shape {pts.shape}")
    if not (isinstance(margin, int | float) and np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin: expected a number >= 0, got {describe(margin)}")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    center = (lo + hi) / 2
    half = float(np.max(hi - lo)) / 2 * (1 + margin)
    if half == 0:
        half = 1.0
    cx, cy, cz = (float(c) for c in center)
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_zlim(cz - half, cz + half)
    ax.set_box_aspect((1, 1, 1))
    return half
