"""A kinematic scheme as data: links, joints, lengths and the presets a robot file names.

A serial robot is a list of links. Link i carries frame {i} relative to frame {i-1} by one rule,
the same for every link:

    T_(i-1)_i = before . Trans(offset) . Motion(axis, q_j) . Rot(fixed axis, fixed angle) . after

- ``offset``: the origin of the moving part in {i-1}, three entries each a number (mm) or a
  length name such as ``"l1"`` (or ``"-l1"``), so that it carries the error ``dl1``;
- ``Motion``: for a ``revolute`` joint a rotation by ``q_j`` (radians) about the x, y or z axis
  of {i-1}; for a ``prismatic`` joint a translation by ``q_j`` (mm) along that axis; for a
  ``fixed`` link (a tool, or a constant step between two joints) the identity;
- ``Rot``: an optional constant rotation, applied last (``rotation_deg``, degrees so that a
  quarter turn is exact in sympy: 90 becomes ``pi/2``);
- ``before``, ``after``: optional constant steps (translations, rotations: :mod:`course_kin.model.
  steps`), for what the rule above cannot say in one link: a DH row, a URDF joint, a base.

The joint ``axis`` may be any unit vector (a URDF axis); the scheme may know its joints' limits
(``joint_limits``) and name its frames (``frame_names``, a URDF's link names) and its joints
(``joint_labels``, a URDF's joint names).

Joint errors ``dq_j`` enter as ``q_j + dq_j`` for both kinds of joint (radians or mm); length
errors as ``l + dl``. Several links may share no joint (fixed links), so frames and joints are
counted apart: ``n_frames`` is the number of links, ``n_joints`` the number of coordinates.
A scheme is checked once, when it is made, and is immutable after; the matrices it defines are
built in :mod:`course_kin.model.chain`.

>>> slide = KinematicScheme(
...     name="slide", lengths=("h",), nominal_lengths=(100.0,),
...     links=(Link("z", 1, (0, 0, "h"), kind="prismatic", rotation_deg=("x", 90)),))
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
import numpy as np

from course_kin._validate import describe, is_finite_number, real_array
from course_kin.model.coupling import checked_coupling
from course_kin.model.steps import axis_vector, check_step

#: The kinds of link: a joint turning, a joint sliding, or no joint.
KINDS = ("revolute", "prismatic", "fixed")
#: The unit of a joint coordinate at the human edges (CLI, widgets), by kind.
JOINT_UNITS = {"revolute": "deg", "prismatic": "mm"}


@lru_cache(maxsize=1)
def _reserved_names() -> frozenset:
    """Names a length may not take: numpy's, Python's builtins and keywords (``sin``, ``sum``)."""
    return frozenset(dir(numpy)) | frozenset(dir(builtins)) | frozenset(keyword.kwlist)



@dataclass(frozen=True)
class Link:
    """One link: frame {i} relative to frame {i-1}, ``Trans(offset) . Motion . Rot``.

    axis:         'x', 'y' or 'z' (or a vector of 3 numbers), the joint's axis; None for a fixed
                  link.
    joint:        the number of its generalized coordinate (1 for q1), None for a fixed link.
    offset:       the origin of the moving part in {i-1}, three entries each a number (mm) or a
                  length name such as "l1" (or "-l1").
    kind:         'revolute', 'prismatic' or 'fixed'; by default 'revolute' when the link has a
                  joint, 'fixed' when it has none (``Link(axis, joint, offset)`` as before).
    rotation_deg: an optional constant rotation after the motion, ``(axis, angle in degrees)``.
    before:       constant steps applied first (:mod:`course_kin.model.steps`), default none.
    after:        constant steps applied last, default none.

    >>> Link("z", 1, (0, 0, "l0")).kind, Link(None, None, (0, "l4", 0)).kind
    ('revolute', 'fixed')
    """

    axis: str | tuple | None
    joint: int | None
    offset: tuple
    kind: str | None = None
    rotation_deg: tuple | None = None
    before: tuple = ()
    after: tuple = ()

    def __post_init__(self):
        if self.axis is not None:
            object.__setattr__(self, "axis", axis_vector(self.axis))
        for key in ("before", "after"):
            steps = getattr(self, key)
            if not isinstance(steps, tuple):
                raise ValueError(f"Link {key}: expected a tuple of steps, got {steps!r}")
            for step in steps:
                check_step(step, f"Link {key}")
        self._check_joint()
        if not isinstance(self.offset, tuple) or len(self.offset) != 3:
            raise ValueError(f"Link offset: expected a tuple of 3 entries, got {self.offset!r}")
        for entry in self.offset:
            if not (isinstance(entry, str) or is_finite_number(entry)):
                raise ValueError("Link offset: expected finite numbers (mm) or length names, "
                                 f"got {entry!r}")
        self._check_kind()
        r = self.rotation_deg
        if r is not None and not (isinstance(r, tuple) and len(r) == 2 and r[0] in ("x", "y", "z")
                                  and is_finite_number(r[1])):
            raise ValueError("Link rotation_deg: expected (axis 'x', 'y' or 'z', finite angle in "
                             f"degrees), got {r!r}")

    def _check_joint(self):   # an axis and a joint number >= 1 together, or neither
        if (self.axis is None) != (self.joint is None):
            raise ValueError("Link: a joint needs both an axis and a joint number, a fixed link "
                             "neither")
        if self.joint is not None and (isinstance(self.joint, bool)
                                       or not isinstance(self.joint, int) or self.joint < 1):
            raise ValueError(f"Link joint: expected a joint number >= 1, got {self.joint!r}")

    def _check_kind(self):    # 'revolute' by default for a joint, 'fixed' without one
        kind = self.kind
        if kind is None:
            kind = "fixed" if self.joint is None else "revolute"
            object.__setattr__(self, "kind", kind)
        if kind not in KINDS:
            raise ValueError(f"Link kind: expected 'revolute', 'prismatic' or 'fixed', "
                             f"got {kind!r}")
        if (kind == "fixed") != (self.joint is None):
            raise ValueError(f"Link kind: a {kind} link needs " + (
                "no axis and no joint number" if kind == "fixed" else "an axis and a joint"))

    @property
    def length_names(self) -> frozenset:
        """The length names this link uses (in its offset and its steps), without sign."""
        entries = list(self.offset)
        for step in self.before + self.after:
            if step[0] == "trans":
                entries += step[1]
        return frozenset(e.removeprefix("-") for e in entries if isinstance(e, str))


@dataclass(frozen=True)
class Preset:
    """A named pose and set of errors of a robot file, in the file's (edge) units.

    name: a short name such as "home" or "paper".
    q:    one value per joint, degrees for a revolute joint, mm for a prismatic one.
    dq:   the joint errors, same units as ``q`` (default zeros).
    dl:   the length errors, mm, one per length (default zeros).
    :func:`preset_values` turns it into the package's internal units (radians and mm).

    >>> Preset("home", (0.0, 90.0)).dq
    ()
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
            if not isinstance(values, tuple) or not all(is_finite_number(v) for v in values):
                raise ValueError(f"preset {self.name!r} {key}: expected a tuple of finite "
                                 f"numbers, got {values!r}")
            object.__setattr__(self, key, tuple(float(v) for v in values))


@dataclass(frozen=True)
class KinematicScheme:
    """A serial robot: its links in order, its length names and their nominal values (mm).

    >>> KinematicScheme("1R", (Link("z", 1, (0, 0, 0)), Link("x", 2, (0, 0, 0))), (), ()).dq
    (dq1, dq2)

    ``presets``: named poses and errors (:class:`Preset`, edge units). ``joint_limits``: None,
    or a ``(low, high)`` per joint (radians or mm; ``-inf``/``inf``: no limit on that side).
    ``frame_names``/``joint_labels``: None, or a name per frame/joint (a URDF's). ``coupling``:
    None, or C of ``q = C J`` (:mod:`course_kin.model.coupling`). None of the five takes part
    in comparing or hashing schemes.
    """

    name: str
    links: tuple[Link, ...]
    lengths: tuple[str, ...]
    nominal_lengths: tuple[float, ...]
    presets: tuple[Preset, ...] = field(default=(), compare=False, repr=False)
    joint_limits: tuple | None = field(default=None, compare=False, repr=False)
    frame_names: tuple | None = field(default=None, compare=False, repr=False)
    joint_labels: tuple | None = field(default=None, compare=False, repr=False)
    coupling: tuple | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        self._check_lengths()
        object.__setattr__(self, "coupling", checked_coupling(self.name, self.prismatic,
                                                              self.coupling))
        joints = [link.joint for link in self.links if link.joint is not None]
        if joints != list(range(1, len(joints) + 1)):
            raise ValueError(f"{self.name}: joints must be numbered 1, 2, ... in order, "
                             f"got {joints}")
        for link in self.links:
            for name in sorted(link.length_names):
                if name not in self.lengths:
                    raise ValueError(f"{self.name}: offset {name!r} names no length of "
                                     f"{self.lengths}")
        self._check_presets()
        self._check_limits()
        names = self.frame_names
        if names is not None and (not isinstance(names, tuple) or len(names) != len(self.links)
                                  or not all(isinstance(n, str) for n in names)):
            raise ValueError(f"{self.name}: frame_names: expected {len(self.links)} strings, "
                             f"got {names!r}")
        labels = self.joint_labels
        if labels is not None and (not isinstance(labels, tuple) or len(labels) != self.n_joints
                                   or not all(isinstance(n, str) for n in labels)):
            raise ValueError(f"{self.name}: joint_labels: expected {self.n_joints} strings, "
                             f"got {labels!r}")

    def _check_limits(self):
        limits = self.joint_limits
        if limits is None:
            return
        if not isinstance(limits, tuple) or len(limits) != self.n_joints:
            raise ValueError(f"{self.name}: joint_limits: expected {self.n_joints} (low, high) "
                             f"pairs, got {limits!r}")
        checked = []
        for i, pair in enumerate(limits, start=1):
            ok = isinstance(pair, tuple) and len(pair) == 2 and all(
                isinstance(v, numbers.Real) and not isinstance(v, bool) and not math.isnan(v)
                for v in pair)
            if not ok or not float(pair[0]) < float(pair[1]):
                raise ValueError(f"{self.name}: joint_limits of q{i}: expected (low, high) with "
                                 f"low < high, got {pair!r}")
            checked.append((float(pair[0]), float(pair[1])))
        object.__setattr__(self, "joint_limits", tuple(checked))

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

    def _check_lengths(self):  # as many values, finite and non-zero; names distinct, free
        if len(self.lengths) != len(self.nominal_lengths):
            raise ValueError(f"{self.name}: {len(self.lengths)} length names but "
                             f"{len(self.nominal_lengths)} nominal values")
        if not all(is_finite_number(v) and v != 0 for v in self.nominal_lengths):
            raise ValueError(f"{self.name}: nominal lengths must be finite and non-zero (mm, "
                             f"either sign), got {self.nominal_lengths}")
        if len(set(self.lengths)) != len(self.lengths):
            raise ValueError(f"{self.name}: length names must differ, got {self.lengths}")
        n = sum(link.joint is not None for link in self.links)
        taken = {f"q{i}" for i in range(1, n + 1)} | {f"dq{i}" for i in range(1, n + 1)}
        taken |= {f"d{name}" for name in self.lengths}
        for name in self.lengths:
            if name in taken:
                raise ValueError(f"{self.name}: length name {name!r} clashes with a joint or "
                                 "error symbol")
            if name in _reserved_names():
                raise ValueError(f"{self.name}: length name {name!r} is a Python or numpy name "
                                 "(it would shadow a function in the numeric model), expected "
                                 "another name")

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
        from course_kin.model.symbols import joint_symbols

        return joint_symbols(self.n_joints)

    @cached_property
    def l(self) -> tuple:  # noqa: E743 - the paper's name
        """The length symbols, named as in ``lengths``."""
        from course_kin.model.symbols import symbol

        return tuple(symbol(name) for name in self.lengths)

    @cached_property
    def dq(self) -> tuple:
        """The joint error symbols dq1..dqn."""
        from course_kin.model.symbols import error_symbols

        return error_symbols(self.q)

    @cached_property
    def dl(self) -> tuple:
        """The length error symbols dl0..."""
        from course_kin.model.symbols import error_symbols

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
    """Joint values (or errors) from radians/mm to the edge units (degrees or mm, per kind):
    the inverse of :func:`joints_from_edge`.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> joints_to_edge(SCHEME, [numpy.pi / 2, 0, 0, 0, numpy.pi]).round(12).tolist()
    [90.0, 0.0, 0.0, 0.0, 180.0]
    """
    values = real_array(values, (scheme.n_joints,), "joint values")
    turns = ~numpy.array(scheme.prismatic, dtype=bool)
    return numpy.where(turns, numpy.rad2deg(values), values)


def preset(scheme: KinematicScheme, name: str) -> Preset:
    """The preset called ``name`` of ``scheme`` (edge units), or a one-line ValueError.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> preset(SCHEME, "paper").q
    (45.0, 12.0, 22.5, -15.0, 90.0)
    """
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


def check_scheme(scheme, name: str = "scheme"):
    """Return ``scheme`` if it is a :class:`course_kin.model.chain.KinematicScheme`; else TypeError.

    The one scheme check of the package: every public function taking a scheme calls it.

    >>> check_scheme("fanuc")
    Traceback (most recent call last):
    ...
    TypeError: scheme: expected a KinematicScheme, got str 'fanuc'
    """
    if not isinstance(scheme, KinematicScheme):
        raise TypeError(f"{name}: expected a KinematicScheme, got {describe(scheme)}")
    return scheme


def lengths_or_nominal(scheme, l=None, name: str = "l") -> np.ndarray:  # noqa: E741
    """The lengths ``l`` (mm) checked against ``scheme``, or its nominal lengths when None.

    One vector ``(m,)`` or one row per pose ``(N, m)``, finite float64.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> lengths_or_nominal(SCHEME).tolist()
    [350.0, 150.0, 250.0, 220.0, 225.0]
    >>> lengths_or_nominal(SCHEME, [1, 2])
    Traceback (most recent call last):
    ...
    ValueError: l: expected shape (..., 5), got shape (2,)
    """
    values = scheme.nominal_lengths if l is None else l
    return real_array(values, (len(scheme.lengths),), name)
