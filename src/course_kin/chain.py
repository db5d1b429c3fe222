"""A kinematic scheme as data, and the chain of situation matrices it defines.

A serial robot is a list of links. Link i carries frame {i} relative to frame {i-1} by one rule,
the same for every link:

    T_(i-1)_i = Trans(offset) . Motion(axis, q_j) . Rot(fixed axis, fixed angle)

- ``offset``: the origin of the moving part in {i-1}, three entries each a number (mm) or a
  length name such as ``"l1"`` (or ``"-l1"``), so that it carries the error ``dl1``;
- ``Motion``: for a ``revolute`` joint a rotation by ``q_j`` (radians) about the x, y or z axis
  of {i-1}; for a ``prismatic`` joint a translation by ``q_j`` (mm) along that axis; for a
  ``fixed`` link (a tool, or a constant step between two joints) the identity;
- ``Rot``: an optional constant rotation, applied last (``rotation_deg``, degrees so that a
  quarter turn is exact in sympy: 90 becomes ``pi/2``).

Joint errors ``dq_j`` enter as ``q_j + dq_j`` for both kinds of joint (radians or mm); length
errors as ``l + dl``. Several links may share no joint (fixed links), so frames and joints are
counted apart: ``n_frames`` is the number of links, ``n_joints`` the number of coordinates.

The same generic code serves every robot: the FANUC LR Mate 100iB is just one scheme
(:mod:`course_kin.robots.fanuc_lr_mate_100ib`), read from a robot file like any other
(:mod:`course_kin.robot_files`); Denavit-Hartenberg tables become schemes in :mod:`course_kin.dh`.

>>> import numpy, sympy
>>> arm = KinematicScheme(
...     name="planar 2R", lengths=("l1", "l2"), nominal_lengths=(1.0, 1.0),
...     links=(Link("z", 1, (0, 0, 0)), Link("z", 2, ("l1", 0, 0)), Link(None, None, ("l2", 0, 0))))
>>> frames = compose(link_matrices(arm))
>>> sympy.simplify(frames[-1][0, 3])
l1*cos(q1) + l2*cos(q1 + q2)
>>> [T[:3, 3].round(6).tolist() for T in chain_numeric(arm, [0.0, numpy.pi / 2])]
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]

A prismatic joint moves along its axis by q (mm); a fixed rotation of 90 degrees is exact:

>>> slide = KinematicScheme(
...     name="slide", lengths=("h",), nominal_lengths=(100.0,),
...     links=(Link("z", 1, (0, 0, "h"), kind="prismatic", rotation_deg=("x", 90)),))
>>> link_matrices(slide)[0]
Matrix([
[1, 0,  0,      0],
[0, 0, -1,      0],
[0, 1,  0, h + q1],
[0, 0,  0,      1]])
>>> slide.joint_kinds, slide.joint_units
(('prismatic',), ('mm',))
"""

from __future__ import annotations

import builtins
import keyword
import math
import numbers
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache

import numpy

from course_kin._validate import lengths_or_nominal, real_array
from course_kin.rotations import AXES, rot
from course_kin.transforms import situation

#: The kinds of link: a joint turning, a joint sliding, or no joint.
KINDS = ("revolute", "prismatic", "fixed")
#: The unit of a joint coordinate at the human edges (CLI, widgets), by kind.
JOINT_UNITS = {"revolute": "deg", "prismatic": "mm"}


@lru_cache(maxsize=1)
def _reserved_names() -> frozenset:
    """Names a length may not take: numpy's, Python's builtins and keywords (``sin``, ``sum``)."""
    return frozenset(dir(numpy)) | frozenset(dir(builtins)) | frozenset(keyword.kwlist)


def _is_number(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(float(value)))


@dataclass(frozen=True)
class Link:
    """One link: frame {i} relative to frame {i-1}, ``Trans(offset) . Motion . Rot``.

    axis:         'x', 'y' or 'z', the joint's axis in {i-1}; None for a fixed link.
    joint:        the number of its generalized coordinate (1 for q1), None for a fixed link.
    offset:       the origin of the moving part in {i-1}, three entries each a number (mm) or a
                  length name such as "l1" (or "-l1").
    kind:         'revolute', 'prismatic' or 'fixed'; by default 'revolute' when the link has a
                  joint, 'fixed' when it has none (``Link(axis, joint, offset)`` as before).
    rotation_deg: an optional constant rotation applied last, ``(axis, angle in degrees)``.
    """

    axis: str | None
    joint: int | None
    offset: tuple
    kind: str | None = None
    rotation_deg: tuple | None = None

    def __post_init__(self):
        if self.axis is not None and self.axis not in AXES:
            raise ValueError(f"Link axis: expected 'x', 'y', 'z' or None, got {self.axis!r}")
        if (self.axis is None) != (self.joint is None):
            raise ValueError(
                "Link: a joint needs both an axis and a joint number, a fixed link neither"
            )
        if self.joint is not None and (isinstance(self.joint, bool)
                                       or not isinstance(self.joint, int) or self.joint < 1):
            raise ValueError(f"Link joint: expected a joint number >= 1, got {self.joint!r}")
        if not isinstance(self.offset, tuple) or len(self.offset) != 3:
            raise ValueError(f"Link offset: expected a tuple of 3 entries, got {self.offset!r}")
        for entry in self.offset:
            if not (isinstance(entry, str) or _is_number(entry)):
                raise ValueError(
                    f"Link offset: expected finite numbers (mm) or length names, got {entry!r}"
                )
        kind = self.kind
        if kind is None:
            kind = "fixed" if self.joint is None else "revolute"
            object.__setattr__(self, "kind", kind)
        if kind not in KINDS:
            raise ValueError(
                f"Link kind: expected 'revolute', 'prismatic' or 'fixed', got {kind!r}"
            )
        if (kind == "fixed") != (self.joint is None):
            raise ValueError(
                f"Link kind: a {kind} link needs "
                + ("no axis and no joint number" if kind == "fixed" else "an axis and a joint")
            )
        r = self.rotation_deg
        if r is not None and not (isinstance(r, tuple) and len(r) == 2 and r[0] in AXES
                                  and _is_number(r[1])):
            raise ValueError(
                "Link rotation_deg: expected (axis 'x', 'y' or 'z', finite angle in degrees), "
                f"got {r!r}"
            )


@dataclass(frozen=True)
class Preset:
    """A named pose and set of errors of a robot file, in the file's (edge) units.

    name: a short name such as "home" or "paper".
    q:    one value per joint, degrees for a revolute joint, mm for a prismatic one.
    dq:   the joint errors, same units as ``q`` (default zeros).
    dl:   the length errors, mm, one per length (default zeros).

    :func:`preset_values` turns it into the package's internal units (radians and mm).
    """

    name: str
    q: tuple[float, ...]
    dq: tuple[float, ...] = ()
    dl: tuple[float, ...] = ()

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Preset name: expected a non-empty string, got {self.name!r}")
        for key in ("q", "dq", "dl"):
            values = getattr(self, key)
            if not isinstance(values, tuple) or not all(_is_number(v) for v in values):
                raise ValueError(
                    f"preset {self.name!r} {key}: expected a tuple of finite numbers, "
                    f"got {values!r}"
                )
            object.__setattr__(self, key, tuple(float(v) for v in values))


@dataclass(frozen=True)
class KinematicScheme:
    """A serial robot: its links in order, its length names and their nominal values (mm).

    ``presets`` are named poses and errors (:class:`Preset`, edge units: degrees or mm) read
    from its robot file; they take no part in comparing or hashing schemes.
    """

    name: str
    links: tuple[Link, ...]
    lengths: tuple[str, ...]
    nominal_lengths: tuple[float, ...]
    presets: tuple[Preset, ...] = field(default=(), compare=False, repr=False)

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
        if len(set(self.lengths)) != len(self.lengths):
            raise ValueError(f"{self.name}: length names must differ, got {self.lengths}")
        n = sum(link.joint is not None for link in self.links)
        taken = {f"q{i}" for i in range(1, n + 1)} | {f"dq{i}" for i in range(1, n + 1)}
        taken |= {f"d{name}" for name in self.lengths}
        for name in self.lengths:
            if name in taken:
                raise ValueError(
                    f"{self.name}: length name {name!r} clashes with a joint or error symbol"
                )
            if name in _reserved_names():
                raise ValueError(
                    f"{self.name}: length name {name!r} is a Python or numpy name (it would "
                    "shadow a function in the numeric model), expected another name"
                )
        joints = [link.joint for link in self.links if link.joint is not None]
        if joints != list(range(1, len(joints) + 1)):
            raise ValueError(
                f"{self.name}: joints must be numbered 1, 2, ... in order, got {joints}"
            )
        for link in self.links:
            for entry in link.offset:
                if isinstance(entry, str) and entry.removeprefix("-") not in self.lengths:
                    raise ValueError(
                        f"{self.name}: offset {entry!r} names no length of {self.lengths}"
                    )
        self._check_presets()

    def _check_presets(self):
        if not isinstance(self.presets, tuple) or not all(isinstance(p, Preset)
                                                          for p in self.presets):
            raise ValueError(f"{self.name}: presets: expected a tuple of Preset, "
                             f"got {self.presets!r}")
        names = [p.name for p in self.presets]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.name}: preset names must differ, got {names}")
        n, m = self.n_joints, len(self.lengths)
        filled = []
        for p in self.presets:
            for key, count in (("q", n), ("dq", n), ("dl", m)):
                got = len(getattr(p, key))
                if got != count and not (key != "q" and got == 0):
                    raise ValueError(f"{self.name}: preset {p.name!r} {key}: expected {count} "
                                     f"values, got {got}")
            filled.append(replace(p, dq=p.dq or (0.0,) * n, dl=p.dl or (0.0,) * m))
        object.__setattr__(self, "presets", tuple(filled))

    @property
    def n_joints(self) -> int:
        """The number of generalized coordinates."""
        return sum(link.joint is not None for link in self.links)

    @property
    def n_frames(self) -> int:
        """The number of frames after the base: one per link."""
        return len(self.links)

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """'revolute' or 'prismatic' for each joint q1..qn."""
        return tuple(link.kind for link in self.links if link.joint is not None)

    @property
    def joint_units(self) -> tuple[str, ...]:
        """The unit of each joint at the human edges: 'deg' (revolute) or 'mm' (prismatic).

        Inside the package a revolute coordinate is in radians, a prismatic one in mm.
        """
        return tuple(JOINT_UNITS[kind] for kind in self.joint_kinds)

    @property
    def prismatic(self) -> tuple[bool, ...]:
        """For each joint q1..qn, whether it slides (True) or turns (False)."""
        return tuple(kind == "prismatic" for kind in self.joint_kinds)

    @cached_property
    def q(self) -> tuple:
        """The joint symbols q1..qn (sympy, imported only when asked for)."""
        from course_kin.symbols import joint_symbols

        return joint_symbols(self.n_joints)

    @cached_property
    def l(self) -> tuple:  # noqa: E743 - the paper's name
        """The length symbols, named as in ``lengths``."""
        from course_kin.symbols import symbol

        return tuple(symbol(name) for name in self.lengths)

    @cached_property
    def dq(self) -> tuple:
        """The joint error symbols dq1..dqn."""
        from course_kin.symbols import error_symbols

        return error_symbols(self.q)

    @cached_property
    def dl(self) -> tuple:
        """The length error symbols dl0..."""
        from course_kin.symbols import error_symbols

        return error_symbols(self.l)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joint names ``('q1', ..., 'qn')``, as plain strings (no sympy)."""
        return tuple(f"q{i}" for i in range(1, self.n_joints + 1))

    @property
    def error_names(self) -> tuple[str, ...]:
        """The names of :attr:`error_parameters`, ``('dq1', ..., 'dl0', ...)``, as plain strings
        (no sympy): the order of every vector of errors."""
        return tuple("d" + name for name in self.joint_names + self.lengths)

    @property
    def n_errors(self) -> int:
        """The number of error parameters: one per joint and one per length."""
        return self.n_joints + len(self.lengths)

    @property
    def error_parameters(self) -> tuple:
        """All error symbols, joints first: dq1..dqn, dl0...

        The order used everywhere a vector of errors is meant (Jacobians, samples, CLI)."""
        return self.dq + self.dl


def joints_from_edge(scheme: KinematicScheme, values) -> numpy.ndarray:
    """Joint values (or errors) from the edge units to the internal ones, per joint kind.

    Degrees become radians for a revolute joint; mm stay mm for a prismatic one. The last axis
    of ``values`` runs over the joints (a batch of rows is allowed). The one place for this
    conversion: nothing converts all joints with ``deg2rad``.

    >>> slide_turn = KinematicScheme("RP", (Link("z", 1, (0, 0, 0)),
    ...     Link("x", 2, (0, 0, 0), kind="prismatic")), (), ())
    >>> joints_from_edge(slide_turn, [180, 12.5]).round(6).tolist()
    [3.141593, 12.5]
    """
    values = real_array(values, (scheme.n_joints,), "joint values")
    turns = ~numpy.array(scheme.prismatic, dtype=bool)
    return numpy.where(turns, numpy.deg2rad(values), values)


def joints_to_edge(scheme: KinematicScheme, values) -> numpy.ndarray:
    """Joint values (or errors) from radians/mm to the edge units: degrees or mm, per kind.

    The inverse of :func:`joints_from_edge`.
    """
    values = real_array(values, (scheme.n_joints,), "joint values")
    turns = ~numpy.array(scheme.prismatic, dtype=bool)
    return numpy.where(turns, numpy.rad2deg(values), values)


def preset(scheme: KinematicScheme, name: str) -> Preset:
    """The preset called ``name`` of ``scheme`` (edge units), or a one-line ValueError."""
    for p in scheme.presets:
        if p.name == name:
            return p
    names = ", ".join(repr(p.name) for p in scheme.presets) or "none"
    raise ValueError(f"preset: expected one of {names} for {scheme.name}, got {name!r}")


def preset_values(scheme: KinematicScheme, name: str):
    """The preset ``name`` in internal units: ``(q, dq, dl)``, radians or mm per joint, mm.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> q, dq, dl = preset_values(SCHEME, "paper")
    >>> numpy.rad2deg(q).round(3).tolist()
    [45.0, 12.0, 22.5, -15.0, 90.0]
    """
    p = preset(scheme, name)
    return (joints_from_edge(scheme, p.q), joints_from_edge(scheme, p.dq),
            numpy.array(p.dl, dtype=float))


def _exact_degrees(angle):
    """An angle in degrees as an exact sympy multiple of pi (90 -> pi/2, 22.5 -> pi/8)."""
    import sympy

    return sympy.nsimplify(angle, rational=True) * sympy.pi / 180


def _offset_entry(entry, lengths: dict):
    if isinstance(entry, str):
        sign = -1 if entry.startswith("-") else 1
        return sign * lengths[entry.removeprefix("-")]
    return entry


def _unit(axis: str) -> list[int]:
    return [int(axis == a) for a in AXES]


def link_matrices(scheme: KinematicScheme, q=None, l=None) -> list:  # noqa: E741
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
        p = sympy.Matrix([_offset_entry(e, lengths) if isinstance(e, str) else sympy.nsimplify(e)
                          for e in link.offset])
        if link.kind == "revolute":
            R = rot(link.axis, q[link.joint - 1])
        else:
            R = sympy.eye(3)
            if link.kind == "prismatic":
                p = p + sympy.Matrix(_unit(link.axis)) * q[link.joint - 1]
        if link.rotation_deg is not None:
            axis, angle = link.rotation_deg
            R = R @ rot(axis, _exact_degrees(angle))
        out.append(situation(R, p))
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

    ``q`` in radians (revolute joints) or mm (prismatic joints), ``l`` in mm (default: the
    nominal lengths), errors default to zero.
    """
    n, m = scheme.n_joints, len(scheme.lengths)
    q = real_array(q, (n,), "q")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    dq = numpy.zeros(n) if dq is None else real_array(dq, (n,), "dq")
    dl = numpy.zeros(m) if dl is None else real_array(dl, (m,), "dl")
    if q.ndim != 1 or l.ndim != 1 or dq.ndim != 1 or dl.ndim != 1:
        raise ValueError(
            "chain_numeric: expected one pose (1-D arrays); batches go to numeric.pose_function"
        )
    qr, lr = q + dq, l + dl
    lengths = dict(zip(scheme.lengths, (float(v) for v in lr), strict=True))
    links = []
    for link in scheme.links:
        p = numpy.array([float(_offset_entry(e, lengths)) for e in link.offset])
        if link.kind == "revolute":
            R = rot(link.axis, float(qr[link.joint - 1]))
        else:
            R = numpy.eye(3)
            if link.kind == "prismatic":
                p = p + numpy.array(_unit(link.axis), dtype=float) * float(qr[link.joint - 1])
        if link.rotation_deg is not None:
            axis, angle = link.rotation_deg
            R = R @ rot(axis, math.radians(float(angle)))
        links.append(situation(R, p))
    return compose(links)
