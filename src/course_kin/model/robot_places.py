"""The base, the tool and the rotations of a robot file (TOML), as constant steps; its presets
and its coupled joints.

Part of the reader of :mod:`course_kin.model.robot_files` (a mixin of its reader: ``fail``,
``table``, ``keys``, ``values``, ``number``, ``choice`` and ``length`` come from there).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from course_kin.model.file_limits import MAX_RPY_RAD
from course_kin.model.file_limits import describe as _describe
from course_kin.model.scheme import JOINT_UNITS, Link, Preset
from course_kin.model.steps import check_step

_ROTATION = {"axis": True, "deg": True}
_PLACE = {"offset": False, "rotation": False}
_PRESET = {"name": True, "q": True, "dq": False, "dl": False}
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
            if any(abs(v) > MAX_RPY_RAD for v in rpy):
                self.fail(where, "rpy_rad", f"expected |angle| <= {MAX_RPY_RAD:g} rad, got "
                                            f"{rpy}")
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

    def coupling(self, data, links):
        """The ``[coupling]`` table as the matrix C of ``q = C J`` (rows), or None."""
        if "coupling" not in data:
            return None
        kinds = [link.kind for link in links if link.joint is not None]
        n = len(kinds)
        names = {f"q{i}": i - 1 for i in range(1, n + 1)}
        C = [[float(i == j) for j in range(n)] for i in range(n)]
        for key, row in self.table(data["coupling"], "", "coupling").items():
            if key not in names:
                self.fail("coupling", key, f"expected a joint q1..q{n}")
            for reading, value in self.table(row, "coupling", key).items():
                if reading.removeprefix("J") not in {str(i) for i in range(1, n + 1)}:
                    self.fail("coupling", key, f"expected readings J1..J{n}, got {reading!r}")
                self.number(value, "coupling", key, "a coefficient")
                j = int(reading[1:]) - 1
                if value != 0 and kinds[j] != kinds[names[key]]:
                    self.fail("coupling", key, f"{reading} is {kinds[j]}, {key} "
                                               f"{kinds[names[key]]}: kinds cannot mix")
                C[names[key]][j] = float(value)
        if abs(np.linalg.det(np.array(C))) < 1e-9:
            self.fail("coupling", "", "expected each joint told by the readings (an invertible "
                                      "combination), got a singular one")
        return tuple(map(tuple, C))

    def presets(self, data, links, lengths):
        rows = data.get("presets", [])
        if not isinstance(rows, list):
            self.fail("", "presets", f"expected [[presets]] tables, got {_describe(rows)}")
        kinds = [link.kind for link in links if link.joint is not None]
        units = "/".join(sorted({JOINT_UNITS[k] for k in kinds})) or "none"
        out, names = [], set()
        for i, row in enumerate(rows, start=1):
            where = f"preset {i}"
            if not isinstance(row, dict):
                self.fail(where, "", f"expected a table, got {_describe(row)}")
            if "name" not in row:
                self.fail(where, "name", "missing field")
            if not isinstance(row["name"], str) or not row["name"]:
                self.fail(where, "name", f"expected a non-empty string, got "
                                         f"{_describe(row['name'])}")
            where = f"preset {row['name']!r}"
            self.keys(row, _PRESET, where)
            if row["name"] in names:
                self.fail(where, "name", "another preset has this name")
            names.add(row["name"])
            joint_units = f"{units}, one per joint"
            q = self.values(row, "q", len(kinds), joint_units, where)
            dq = (self.values(row, "dq", len(kinds), joint_units, where) if "dq" in row
                  else ())
            dl = (self.values(row, "dl", len(lengths), "mm, one per length", where)
                  if "dl" in row else ())
            out.append(Preset(row["name"], q, dq, dl))
        return tuple(out)
