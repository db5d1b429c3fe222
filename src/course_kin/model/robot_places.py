"""The base, the tool and the rotations of a robot file (TOML), as constant steps.

Part of the reader of :mod:`course_kin.model.robot_files` (a mixin of its reader: ``fail``,
``table``, ``keys``, ``values``, ``number``, ``choice`` and ``length`` come from there).
"""

from __future__ import annotations

import math
from dataclasses import replace

from course_kin.model.file_limits import MAX_ANGLE_DEG
from course_kin.model.file_limits import describe as _describe
from course_kin.model.scheme import Link
from course_kin.model.steps import check_step

_ROTATION = {"axis": True, "deg": True}
_PLACE = {"offset": False, "rotation": False}
_AXES = ("x", "y", "z")


class PlaceReader:
    """Reads ``[base]``, ``[tool]`` and rotation tables into steps (see ``robot_files``).

    >>> from course_kin.model.robot_files import read_robot
    >>> arm = read_robot('''name = "turned base"
    ... lengths = { h = 100.0 }
    ... base = { offset = [0, 0, 50], rotation = { axis = "z", deg = 90 } }
    ... [[links]]
    ... joint = "revolute"
    ... axis = "z"
    ... offset = [0, 0, "h"]
    ... ''')
    >>> arm.links[0].before                          # the [base] table, read by this mixin
    (('trans', (0, 0, 50)), ('rot', 'z', 90))
    """

    def rotation_steps(self, value, where, key="rotation"):
        """A rotation: ``{rpy = [r, p, y]}`` (degrees), ``{rpy_rad = [...]}`` (radians, as a
        URDF), ``{matrix = [[...]]}`` or ``{axis, deg}``, as constant steps."""
        rot = self.table(value, where, key)
        where = where + ", " + key
        if "rpy" in rot or "matrix" in rot or "rpy_rad" in rot:
            if len(rot) != 1:
                self.fail(where, "", "expected one of rpy, rpy_rad, matrix or (axis, deg), got "
                                     + ", ".join(sorted(rot)))
        if "rpy_rad" in rot:
            rpy = self.values(rot, "rpy_rad", 3, "radians: roll, pitch, yaw", where)
            if any(abs(v) > math.radians(MAX_ANGLE_DEG) for v in rpy):
                self.fail(where, "rpy_rad", f"expected |angle| <= "
                                            f"{math.radians(MAX_ANGLE_DEG):.4g} rad, got {rpy}")
            return (("rpy", rpy),) if any(rpy) else ()
        if "rpy" in rot:
            r, p, y = self.values(rot, "rpy", 3, "degrees: roll, pitch, yaw", where)
            for v in (r, p, y):
                self.number(v, where, "rpy", "degrees")
            return tuple(("rot", a, v) for a, v in (("z", y), ("y", p), ("x", r)) if v != 0)
        if "matrix" in rot:
            rows = rot["matrix"]
            if not isinstance(rows, list) or len(rows) != 3:
                self.fail(where, "matrix", f"expected 3 rows of 3 numbers, got {_describe(rows)}")
            entries = []
            for row in rows:
                entries += self.values({"matrix": row}, "matrix", 3, "a rotation's entries",
                                       where)
            try:
                return (check_step(("matrix", tuple(entries)), "rotation matrix"),)
            except ValueError as exc:
                self.fail(where, "matrix", str(exc).split(": ", 1)[1])
        self.keys(rot, _ROTATION, where)
        return (("rot", self.choice(rot["axis"], _AXES, where, "axis"),
                 self.number(rot["deg"], where, "deg", "degrees")),)

    def place(self, data, key, lengths):
        """The ``[base]`` or ``[tool]`` table as constant steps (translation, then rotation)."""
        table = self.table(data[key], "", key)
        self.keys(table, _PLACE, key)
        steps = ()
        if "offset" in table:
            offset = table["offset"]
            if not isinstance(offset, list) or len(offset) != 3:
                self.fail(key, "offset", f"expected 3 entries (numbers in mm or length names), "
                                         f"got {_describe(offset)}")
            offset = tuple(self.length(e, lengths, key, "offset") for e in offset)
            steps += (("trans", offset),)
        if "rotation" in table:
            steps += self.rotation_steps(table["rotation"], key)
        return steps

    def placed(self, data, links, lengths):
        """The links with the ``[base]`` steps before the first and the ``[tool]`` frame after
        the last (a fixed link)."""
        if "base" in data:
            first = links[0]
            links = (replace(first, before=self.place(data, "base", lengths) + first.before),
                     *links[1:])
        if "tool" in data:
            links = (*links, Link(None, None, (0, 0, 0), "fixed",
                                  before=self.place(data, "tool", lengths)))
        return links
