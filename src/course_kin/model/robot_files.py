"""Robot description files (TOML): any serial robot as a few lines of data.

A file names the robot, its lengths (nominal values in mm, in the order of the error vector) and
either its links, each following the rule of :mod:`course_kin.model.chain`
(``T_(i-1)_i = Trans(offset) . Motion(axis, q_i) . Rot(axis, deg)``)::

    name = "FANUC LR Mate 100iB"
    lengths = { l0 = 350, l1 = 150, l2 = 250, l3 = 220, l4 = 225 }
    [[links]]
    joint = "revolute"                    # "revolute", "prismatic" or "fixed"
    axis = "z"                            # x, y or z of frame {i-1}; not for "fixed"
    offset = [0, 0, "l0"]                 # mm: numbers or length names, "-l0" allowed
    rotation = { axis = "x", deg = 90 }   # optional constant rotation, applied last
    limits = [-170, 170]                  # optional, degrees (revolute) or mm (prismatic)

or a Denavit-Hartenberg table (:mod:`course_kin.model.dh`)::

    convention = "standard"               # or "modified" (Craig)
    [[dh]]
    joint = "revolute"
    theta = 0                             # degrees (an offset added to q for a revolute joint)
    d = "d1"                              # mm or a length name
    a = 0                                 # mm or a length name
    alpha = 90                            # degrees
    limits = [-170, 170]                  # optional, degrees (revolute) or mm (prismatic)

A DH row is one frame. Lengths may be negative (``a2 = -425``).

A base (the robot's base frame in the world, before the first link) and a tool (a last, fixed
frame after the flange) are optional tables, each a translation and a rotation (``rpy`` in
degrees, ``Rz(yaw) Ry(pitch) Rx(roll)``; or a ``matrix``; or ``axis`` and ``deg``)::

    [base]
    offset = [0, 0, 120]                  # mm: numbers or length names
    rotation = { rpy = [0, 0, 90] }       # degrees: roll, pitch, yaw
    [tool]
    offset = [0, 0, "t"]
    rotation = { matrix = [[1, 0, 0], [0, -1, 0], [0, 0, -1]] }

Named poses and errors may follow, as ``[[presets]]`` tables (edge units: degrees for a revolute
joint, mm for a prismatic one; ``dq`` and ``dl`` default to zeros)::

    [[presets]]
    name = "home"
    q = [0, 0, 0, 0, 0]                   # one per joint
    dq = [0.1, 0, 0, 0, 0]                # optional, one per joint
    dl = [0.2, 0, 0, 0, 0]                # optional, mm, one per length

Coupled joints: where the controller's reading of a joint is not the model's joint value, a
``[coupling]`` table gives each coupled joint's value as a sum of readings ``J1``, ``J2``...
(a FANUC's J3 is read relative to J2: ``q3 = J2 + J3``); joints not named are their readings.
Readings go in and commands come out through it (:func:`~course_kin.model.scheme.
readings_to_joints`); errors, limits and presets stay in the model's joints::

    coupling = { q3 = { J2 = 1, J3 = 1 } }

An optional ``source`` string may say where the numbers come from. Anything else is refused with
one line naming the file, the link and the field (:class:`RobotFileError`), and so is a file
past the bounds of :mod:`course_kin.model.file_limits` (size, frames, joints, values). A file
ending in ``.urdf`` is read by :mod:`course_kin.model.urdf_scheme` (``tip`` and ``root`` name
its chain).

>>> scheme = load_robot(robot_file("puma560"))
>>> scheme.name, scheme.n_joints, scheme.lengths
('PUMA 560', 6, ('d1', 'a2', 'd3', 'a3', 'd4'))
>>> sorted(shipped_robots())
['fanuc_lr_mate_100ib', 'fanuc_lr_mate_200id', 'puma560']
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path

from course_kin.model.dh import CONVENTIONS, dh_links
from course_kin.model.file_limits import (
    MAX_ANGLE_DEG,
    MAX_FRAMES,
    MAX_LENGTH_MM,
    RobotFileError,
    angle_ok,
    check_counts,
    length_ok,
    read_bounded,
)
from course_kin.model.file_limits import describe as _describe
from course_kin.model.robot_places import PlaceReader
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.model.shipped_robots import robot_file, shipped_robots, shipped_urdfs

__all__ = ["RobotFileError", "load_robot", "published_urdf", "read_robot", "robot_file",
           "shipped_robots", "shipped_urdfs"]

_TOP = {"name", "source", "lengths", "links", "convention", "dh", "presets", "base", "tool",
        "coupling"}
_LINK = {"joint": True, "axis": False, "offset": True, "rotation": False, "limits": False,
         "origin_rotation": False, "frame": False}
_DH = {"joint": True, "theta": True, "d": True, "a": True, "alpha": True, "limits": False}
_ROTATION = {"axis": True, "deg": True}
_AXES = ("x", "y", "z")
_KINDS = ("revolute", "prismatic", "fixed")


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class _Reader(PlaceReader):
    def __init__(self, path):
        self.path = path

    def fail(self, where, field, message):
        raise RobotFileError(self.path, where, field, message)

    def keys(self, table, allowed: dict | set, where):
        for key in table:
            if key not in allowed:
                names = ", ".join(sorted(allowed))
                self.fail(where, key, f"unknown key, expected one of {names}")
        if isinstance(allowed, dict):
            for key, required in allowed.items():
                if required and key not in table:
                    self.fail(where, key, "missing field")

    def number(self, value, where, field, unit):
        if not _is_number(value):
            self.fail(where, field, f"expected a number ({unit}), got {_describe(value)}")
        if not math.isfinite(value):
            self.fail(where, field, f"expected a finite number ({unit}), got {value}")
        if unit == "mm" and not length_ok(value):
            self.fail(where, field, f"expected |value| <= {MAX_LENGTH_MM:g} mm, got {value:.6g}")
        if unit == "degrees" and not angle_ok(value):
            self.fail(where, field, f"expected |angle| <= {MAX_ANGLE_DEG:g} degrees, got "
                                    f"{value:.6g}")
        return value

    def length(self, value, lengths, where, field):
        """A number (mm) or a length name of ``lengths``, maybe with a minus sign."""
        if isinstance(value, str):
            if value.removeprefix("-") not in lengths:
                self.fail(where, field,
                          f"length name {value!r} is not in lengths ({', '.join(lengths)})")
            return value
        if not _is_number(value):
            self.fail(where, field, f"expected a number (mm) or a length name, "
                                    f"got {_describe(value)}")
        return self.number(value, where, field, "mm")

    def choice(self, value, options, where, field):
        if not isinstance(value, str) or value not in options:
            expected = ", ".join(repr(o) for o in options)
            self.fail(where, field, f"expected one of {expected}, got {_describe(value)}")
        return value

    def table(self, value, where, field):
        if not isinstance(value, dict):
            self.fail(where, field, f"expected a table, got {_describe(value)}")
        return value

    def lengths(self, data):
        table = self.table(data.get("lengths", {}), "", "lengths")
        for name, value in table.items():
            if not (name.isidentifier() and name.isascii() and name[0].isalpha()):
                self.fail("lengths", name, "expected a name of letters, digits or _")
            self.number(value, "lengths", name, "mm")
            if value == 0:
                self.fail("lengths", name, "expected a non-zero length (mm, either sign), got 0")
        return table

    def rows(self, data, key):
        rows = data.get(key)
        if not isinstance(rows, list) or not rows:
            self.fail("", key, f"expected at least one [[{key}]] table, got "
                               f"{'none' if rows is None else _describe(rows)}")
        label = "link" if key == "links" else "dh row"
        if len(rows) > MAX_FRAMES:
            self.fail("", key, f"expected at most {MAX_FRAMES} rows (frames), got {len(rows)}")
        for i, row in enumerate(rows, start=1):
            if not isinstance(row, dict):
                self.fail(f"{label} {i}", "", f"expected a table, got {_describe(row)}")
        return rows

    def link(self, row, lengths, where, joint_number):
        self.keys(row, _LINK, where)
        kind = self.choice(row["joint"], _KINDS, where, "joint")
        if kind == "fixed":
            if "axis" in row:
                self.fail(where, "axis", "a fixed link has no axis")
            axis = number = None
        else:
            if "axis" not in row:
                self.fail(where, "axis", "missing field")
            axis, number = self.axis(row["axis"], where), joint_number
        offset = row["offset"]
        if not isinstance(offset, list) or len(offset) != 3:
            self.fail(where, "offset", f"expected 3 entries (numbers in mm or length names), "
                                       f"got {_describe(offset)}")
        offset = tuple(self.length(e, lengths, where, "offset") for e in offset)
        rotation = None
        if "rotation" in row:
            rot = self.table(row["rotation"], where, "rotation")
            self.keys(rot, _ROTATION, where + ", rotation")
            rotation = (self.choice(rot["axis"], _AXES, where + ", rotation", "axis"),
                        self.number(rot["deg"], where + ", rotation", "deg", "degrees"))
        if "frame" in row and not (isinstance(row["frame"], str) and row["frame"]):
            self.fail(where, "frame", f"expected a name, got {_describe(row['frame'])}")
        if "origin_rotation" in row:
            turn = self.rotation_steps(row["origin_rotation"], where, "origin_rotation")
            return Link(axis, number, (0, 0, 0), kind, rotation,
                        before=(("trans", offset),) + turn)
        return Link(axis, number, offset, kind, rotation)

    def axis(self, value, where):
        """'x', 'y', 'z' or a non-zero vector of 3 numbers."""
        if isinstance(value, list):
            if len(value) != 3 or not all(_is_number(v) for v in value):
                self.fail(where, "axis", f"expected 'x', 'y', 'z' or 3 numbers, got "
                                         f"{_describe(value)}")
            if not math.hypot(*value) > 1e-9:
                self.fail(where, "axis", f"expected a non-zero vector, got {_describe(value)}")
            return tuple(float(v) for v in value)
        return self.choice(value, _AXES, where, "axis")

    def limits(self, row, kind, where):
        """The ``limits = [low, high]`` of a joint in internal units, or None."""
        if "limits" not in row:
            return None
        if kind == "fixed":
            self.fail(where, "limits", "a fixed link has no joint to limit")
        unit = "degrees" if kind == "revolute" else "mm"
        low, high = self.values(row, "limits", 2, f"{unit}: low, high", where)
        for value in (low, high):
            self.number(value, where, "limits", unit)
        if not low < high:
            self.fail(where, "limits", f"expected low < high, got [{low:g}, {high:g}]")
        return (math.radians(low), math.radians(high)) if kind == "revolute" else (low, high)

    def dh_row(self, row, lengths, where):
        self.keys(row, _DH, where)
        return (self.choice(row["joint"], _KINDS, where, "joint"),
                self.number(row["theta"], where, "theta", "degrees"),
                self.length(row["d"], lengths, where, "d"),
                self.length(row["a"], lengths, where, "a"),
                self.number(row["alpha"], where, "alpha", "degrees"))

    def values(self, row, key, count, units, where):
        """A list of ``count`` finite numbers (``units`` names each entry's unit)."""
        values = row[key]
        if not isinstance(values, list) or len(values) != count:
            self.fail(where, key, f"expected {count} numbers ({units}), got {_describe(values)}")
        return tuple(float(self.number(v, where, key, units)) for v in values)

    def link_chain(self, data, lengths):
        """The ``[[links]]`` rows read: ``(links, frame names or None, each joint's limits or
        None)``."""
        if "convention" in data:
            self.fail("", "convention", "only for [[dh]] rows, not with [[links]]")
        links, joint, limits = [], 0, []
        rows = self.rows(data, "links")
        frames = None
        if any("frame" in row for row in rows):
            frames = tuple(str(row.get("frame", i)) for i, row in enumerate(rows, 1))
        for i, row in enumerate(rows, start=1):
            link = self.link(row, lengths, f"link {i}", joint + 1)
            joint += link.joint is not None
            links.append(link)
            limit = self.limits(row, link.kind, f"link {i}")
            if link.joint is not None:
                limits.append(limit)
        return tuple(links), frames, limits

    def dh_chain(self, data, lengths):
        """The ``[[dh]]`` rows read in their ``convention``: ``(links, None, each joint's
        limits or None)``."""
        if "convention" not in data:
            self.fail("", "convention", "missing field ('standard' or 'modified')")
        convention = self.choice(data["convention"], CONVENTIONS, "", "convention")
        rows, limits = [], []
        for i, row in enumerate(self.rows(data, "dh"), start=1):
            rows.append(self.dh_row(row, lengths, f"dh row {i}"))
            limit = self.limits(row, rows[-1][0], f"dh row {i}")
            if rows[-1][0] != "fixed":
                limits.append(limit)
        return dh_links(rows, convention), None, limits

    def scheme(self, data) -> KinematicScheme:
        self.keys(data, _TOP, "")
        for key in ("name", "source"):
            if key in data and not isinstance(data[key], str):
                self.fail("", key, f"expected a string, got {_describe(data[key])}")
        if "name" not in data:
            self.fail("", "name", "missing field")
        lengths = self.lengths(data)
        if ("links" in data) == ("dh" in data):
            self.fail("", "links", "expected either [[links]] or [[dh]] rows (with convention)")
        if "links" in data:
            links, frames, limits = self.link_chain(data, lengths)
        else:
            links, frames, limits = self.dh_chain(data, lengths)
        n_before = len(links)
        links = self.placed(data, links, lengths)
        if frames is not None and len(links) > n_before:
            frames += ("tool",)
        check_counts(self.path, len(links), len(limits))
        presets = self.presets(data, links, lengths)
        known, coupling = None, self.coupling(data, links)
        if any(limit is not None for limit in limits):
            known = tuple((-math.inf, math.inf) if limit is None else limit for limit in limits)
        try:
            return KinematicScheme(name=data["name"], links=links, lengths=tuple(lengths),
                                   nominal_lengths=tuple(float(v) for v in lengths.values()),
                                   presets=presets, joint_limits=known, frame_names=frames,
                                   coupling=coupling)
        except ValueError as exc:  # a length name clashing with q1 or shadowing numpy's sin
            self.fail("lengths", "", str(exc))


def read_robot(text: str, path="<string>") -> KinematicScheme:
    """The scheme described by the TOML ``text`` (``path`` only names it in errors).

    >>> read_robot('name = "slide"\\n[[links]]\\njoint = "prismatic"\\naxis = "x"\\n'
    ...            'offset = [0, 0, 0]').joint_units
    ('mm',)
    >>> try:
    ...     read_robot('name = "bad"\\n[[links]]\\njoint = "revolute"\\naxis = "w"\\n'
    ...                'offset = [0, 0, 0]', "bad.toml")
    ... except RobotFileError as error:
    ...     print(error)
    bad.toml, link 1, 'axis': expected one of 'x', 'y', 'z', got 'w'
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RobotFileError(path, "", "", f"not valid TOML ({exc})") from None
    return _Reader(path).scheme(data)


def load_robot(path, tip: str | None = None, root: str | None = None) -> KinematicScheme:
    """The scheme described by the robot file at ``path``: TOML (UTF-8), or a URDF (a name
    ending in ``.urdf``) whose chain runs from ``root`` (default: the tree's root) to the link
    ``tip`` (required for a URDF).

    At most :data:`course_kin.model.file_limits.MAX_FILE_BYTES` bytes are read.

    >>> load_robot(robot_file("puma560")).n_joints
    6
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: expected a file path, got {_describe(path)}")
    suffix = Path(path).suffix.lower()
    if suffix == ".xacro" or str(path).lower().endswith(".urdf.xacro"):
        raise RobotFileError(path, "", "", "a xacro macro file, not a URDF: expand it first "
                                           "(xacro FILE.urdf.xacro > FILE.urdf)")
    if suffix == ".urdf":
        from course_kin.model.urdf_scheme import urdf_scheme

        return urdf_scheme(read_bounded(path), path, tip=tip, root=root)
    for option, value in (("tip", tip), ("root", root)):
        if value is not None:
            raise RobotFileError(path, "", option, "only for a URDF robot (a .urdf file)")
    data = read_bounded(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RobotFileError(path, "", "", f"cannot be read (UnicodeDecodeError: {exc})") from None
    return read_robot(text, path)


def published_urdf(relative: str) -> Path:
    """The path of a URDF published in the ``example-robot-data`` package, e.g.
    ``published_urdf("ur_description/urdf/ur5_robot.urdf")``, relative to the package's
    ``share/example-robot-data/robots``. Nothing is copied. The package (installed with the
    course's locked packages) says BSD 2-Clause in its LICENSE file and BSD-3-Clause in its
    metadata; each robot keeps its maker's licence, named in its folder's README or LICENSE.

    >>> published_urdf("ur_description/urdf/ur5_robot.urdf").name
    'ur5_robot.urdf'
    """
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        dist = distribution("example-robot-data")
    except PackageNotFoundError:
        raise ValueError("published_urdf: expected the example-robot-data package installed "
                         "(pip install example-robot-data), got none") from None
    for file in dist.files or ():
        parts = Path(str(file)).parts
        if "robots" in parts and parts[parts.index("robots") - 1] == "example-robot-data":
            folder = Path(str(dist.locate_file(file)))
            while folder.name != "robots":
                folder = folder.parent
            path = folder / relative
            if ".." in Path(relative).parts or not path.is_file():
                raise ValueError(f"published_urdf: expected a file under {folder}, got "
                                 f"{relative!r}")
            return path
    raise ValueError("published_urdf: expected example-robot-data's robots folder, got none")
