"""A kinematic scheme as data, and the chain of situation matrices it defines.

A serial robot is a list of links. Link i carries frame {i} relative to frame {i-1}: a rotation
of joint ``q_i`` about one axis of {i-1} (or none, for a fixed link such as a tool), and the
position of the origin of {i} in {i-1}, written with length parameters. Composing
``T_0_i = T_0_(i-1) @ T_(i-1)_i`` gives the pose of every frame in the base frame {0}.

The same generic code serves every robot: the FANUC LR Mate 100iB is just one scheme
(:mod:`course_kin.robots.fanuc_lr_mate_100ib`).

>>> arm = KinematicScheme(
...     name="planar 2R", lengths=("l1", "l2"), nominal_lengths=(1.0, 1.0),
...     links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)), Link(None, None, ("l2", 0, 0))))
>>> frames = compose(link_matrices(arm))
>>> import sympy
>>> sympy.simplify(frames[-1][0, 3])
l1*cos(q1) + l2*cos(q1 + q2)
>>> [T[:3, 3].round(6).tolist() for T in chain_numeric(arm, [0.0, numpy.pi / 2])]
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy

from course_kin._validate import real_array
from course_kin.rotations import AXES, rot
from course_kin.symbols import error_symbols, joint_symbols, symbol
from course_kin.transforms import situation

if TYPE_CHECKING:  # sympy is imported where symbols are made, not on import
    import sympy


@dataclass(frozen=True)
class Link:
    """One link: frame {i} relative to frame {i-1}.

    axis:   'x', 'y' or 'z', the joint's rotation axis in {i-1}; None for a fixed link.
    joint:  the number of its generalized coordinate (1 for q1), None for a fixed link.
    offset: the origin of {i} in {i-1}, three entries each a number (mm) or a length name
            such as "l1" (or "-l1").
    """

    axis: str | None
    joint: int | None
    offset: tuple

    def __post_init__(self):
        if self.axis is not None and self.axis not in AXES:
            raise ValueError(f"Link axis: expected 'x', 'y', 'z' or None, got {self.axis!r}")
        if (self.axis is None) != (self.joint is None):
            raise ValueError(
                "Link: a joint needs both an axis and a joint number, a fixed link neither"
            )
        if self.joint is not None and (not isinstance(self.joint, int) or self.joint < 1):
            raise ValueError(f"Link joint: expected a joint number >= 1, got {self.joint!r}")
        if not isinstance(self.offset, tuple) or len(self.offset) != 3:
            raise ValueError(f"Link offset: expected a tuple of 3 entries, got {self.offset!r}")


@dataclass(frozen=True)
class KinematicScheme:
    """A serial robot: its links in order, its length names and their nominal values (mm)."""

    name: str
    links: tuple[Link, ...]
    lengths: tuple[str, ...]
    nominal_lengths: tuple[float, ...]

    def __post_init__(self):
        if len(self.lengths) != len(self.nominal_lengths):
            raise ValueError(
                f"{self.name}: {len(self.lengths)} length names but "
                f"{len(self.nominal_lengths)} nominal values"
            )
        if any(not v > 0 for v in self.nominal_lengths):
            raise ValueError(
                f"{self.name}: nominal lengths must be positive, got {self.nominal_lengths}"
            )
        joints = [link.joint for link in self.links if link.joint is not None]
        if joints != list(range(1, len(joints) + 1)):
            raise ValueError(
                f"{self.name}: joints must be numbered 1, 2, ... in order, got {joints}"
            )
        for link in self.links:
            for entry in link.offset:
                if isinstance(entry, str) and entry.lstrip("-") not in self.lengths:
                    raise ValueError(
                        f"{self.name}: offset {entry!r} names no length of {self.lengths}"
                    )

    @property
    def n_joints(self) -> int:
        """The number of generalized coordinates."""
        return sum(link.joint is not None for link in self.links)

    @property
    def n_frames(self) -> int:
        """The number of frames after the base: one per link."""
        return len(self.links)

    @cached_property
    def q(self) -> tuple[sympy.Symbol, ...]:
        """The joint symbols q1..qn."""
        return joint_symbols(self.n_joints)

    @cached_property
    def l(self) -> tuple[sympy.Symbol, ...]:  # noqa: E743 - the paper's name
        """The length symbols, named as in ``lengths``."""
        return tuple(symbol(name) for name in self.lengths)

    @cached_property
    def dq(self) -> tuple[sympy.Symbol, ...]:
        """The joint error symbols dq1..dqn."""
        return error_symbols(self.q)

    @cached_property
    def dl(self) -> tuple[sympy.Symbol, ...]:
        """The length error symbols dl0..."""
        return error_symbols(self.l)

    @property
    def error_parameters(self) -> tuple[sympy.Symbol, ...]:
        """All error symbols, joints first: dq1..dqn, dl0...

        The order used everywhere a vector of errors is meant (Jacobians, samples, CLI)."""
        return self.dq + self.dl


def _offset_entry(entry, lengths: dict):
    import sympy

    if isinstance(entry, str):
        sign = -1 if entry.startswith("-") else 1
        return sign * lengths[entry.lstrip("-")]
    return sympy.nsimplify(entry)


def link_matrices(scheme: KinematicScheme, q=None, l=None) -> list[sympy.Matrix]:  # noqa: E741
    """The symbolic situation matrices T_(i-1)_i of every link, i = 1 .. n_frames.

    ``q`` and ``l`` replace the joint and length symbols (e.g. ``q1 + dq1``); by default they are
    the scheme's own symbols.
    """
    import sympy

    q = scheme.q if q is None else tuple(q)
    l = scheme.l if l is None else tuple(l)  # noqa: E741
    if len(q) != scheme.n_joints or len(l) != len(scheme.lengths):
        raise ValueError(
            f"{scheme.name}: expected {scheme.n_joints} joint and {len(scheme.lengths)} length "
            f"values, got {len(q)} and {len(l)}"
        )
    lengths = dict(zip(scheme.lengths, l, strict=True))
    out = []
    for link in scheme.links:
        R = sympy.eye(3) if link.axis is None else rot(link.axis, q[link.joint - 1])
        p = [_offset_entry(e, lengths) for e in link.offset]
        out.append(situation(R, sympy.Matrix(p)))
    return out


def compose(matrices, simplify=None) -> list:
    """Chain products: from ``[T_0_1, T_1_2, ...]`` the list ``[T_0_1, T_0_2, ...]``.

    ``simplify``, if given, is applied to every product (the paper simplifies after each).
    Works for sympy matrices and for numpy arrays alike.
    """
    frames = []
    for T in matrices:
        current = T if not frames else frames[-1] @ T
        if simplify is not None:
            current = simplify(current)
        frames.append(current)
    return frames


def chain_numeric(scheme: KinematicScheme, q, l=None, dq=None, dl=None) -> list[numpy.ndarray]:  # noqa: E741
    """Every T_0_i for one pose, in plain floating point (no sympy): an independent path.

    ``q`` in radians, ``l`` in mm (default: the nominal lengths), errors default to zero.
    """
    n, m = scheme.n_joints, len(scheme.lengths)
    q = real_array(q, (n,), "q")
    l = real_array(scheme.nominal_lengths if l is None else l, (m,), "l")  # noqa: E741
    dq = numpy.zeros(n) if dq is None else real_array(dq, (n,), "dq")
    dl = numpy.zeros(m) if dl is None else real_array(dl, (m,), "dl")
    if q.ndim != 1 or l.ndim != 1 or dq.ndim != 1 or dl.ndim != 1:
        raise ValueError(
            "chain_numeric: expected one pose (1-D arrays); batches go to numeric.pose_function"
        )
    qr, lr = q + dq, l + dl
    lengths = dict(zip(scheme.lengths, lr, strict=True))
    links = []
    for link in scheme.links:
        R = numpy.eye(3) if link.axis is None else rot(link.axis, float(qr[link.joint - 1]))
        p = [float(_offset_entry(e, lengths)) for e in link.offset]
        links.append(situation(R, p))
    return compose(links)
