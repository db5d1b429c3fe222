"""A URDF chain written as a robot file (TOML) that reads back to the same scheme.

One ``[[links]]`` table per URDF joint on the chain, named after its child link (``frame``),
with its origin as ``offset`` (named lengths, mm) and ``origin_rotation = { rpy_rad = ... }``
(the file's radians, as written), its axis, and its ``limits`` (degrees or mm). Numbers are
written by ``repr``, so that reading the TOML gives the very floats the URDF gave.

>>> data = b'''<robot name="r1"><link name="base"/><link name="arm"/>
... <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
... <origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 1"/></joint></robot>'''
>>> print(urdf_to_toml(data, "r1.urdf", tip="arm"))   # doctest: +ELLIPSIS
# Converted from r1.urdf (URDF), the chain from link 'base' to link 'arm', ...
name = "r1"
source = "URDF r1.urdf, chain base -> arm"
lengths = { l1z = 500.0 }   # mm: each origin component, so that it can carry an error
<BLANKLINE>
[[links]]   # joint 'j1' (revolute): base -> arm
frame = "arm"
joint = "revolute"
axis = "z"
offset = [0, 0, "l1z"]
origin_rotation = { rpy_rad = [0.0, 0.0, 1.5707963267948966] }
<BLANKLINE>
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from course_kin.model.urdf_parse import chain, parse_urdf
from course_kin.model.urdf_scheme import length_names, urdf_links


def _text(value: str) -> str:
    return json.dumps(value, ensure_ascii=False)


def _number(value) -> str:
    return repr(float(value)) if isinstance(value, float) else str(value)


def _entry(value) -> str:
    return _text(value) if isinstance(value, str) else _number(value)


def _axis(axis) -> str:
    return _text(axis) if isinstance(axis, str) else "[" + ", ".join(map(_number, axis)) + "]"


def urdf_to_toml(data: bytes, path="<string>", tip: str | None = None,
                 root: str | None = None) -> str:
    """The robot file (TOML text) of the chain from ``root`` to ``tip`` of the URDF ``data``.

    >>> data = b'''<robot name="r2"><link name="base"/><link name="arm"/><link name="hand"/>
    ... <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    ... <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
    ... <joint name="j2" type="continuous"><parent link="arm"/><child link="hand"/>
    ... <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/></joint></robot>'''
    >>> text = urdf_to_toml(data, "r2.urdf", tip="hand")
    >>> [line for line in text.splitlines() if line.startswith("offset")]
    ['offset = [0, 0, "l1z"]', 'offset = ["l2x", 0, 0]']
    """
    tree = parse_urdf(data, path)
    joints, top = chain(tree, tip, root, path)
    links, lengths, _ = urdf_links(joints)   # the same checks as loading the URDF
    name = Path(str(path)).name
    end = joints[-1].child if joints else top
    out = [f"# Converted from {name} (URDF), the chain from link {top!r} to link {end!r}, by "
           "course-kin robot convert.",
           "# Lengths in mm (the URDF's metres x 1000), origin rotations in the URDF's radians,",
           "# limits in degrees (revolute) or mm (prismatic).",
           f"name = {_text(tree.name)}",
           f"source = {_text(f'URDF {name}, chain {top} -> {end}')}"]
    table = ", ".join(f"{k} = {_number(v)}" for k, v in lengths.items())
    out.append(f"lengths = {{ {table} }}   # mm: each origin component, so that it can carry "
               "an error")
    out.append("")
    for index, (joint, link) in enumerate(zip(joints, links, strict=True), start=1):
        out.append(f"[[links]]   # joint {joint.name!r} ({joint.type}): {joint.parent} -> "
                   f"{joint.child}".replace("\n", " "))
        out.append(f"frame = {_text(joint.child)}")
        out.append(f"joint = {_text(link.kind)}")
        if link.axis is not None:   # the file's own vector: read back, it is made unit alike
            out.append(f"axis = {_axis(link.axis if isinstance(link.axis, str) else joint.axis)}")
        entries = length_names(index, joint.xyz_mm)
        out.append("offset = [" + ", ".join(_entry(e) for e in entries) + "]")
        if any(joint.rpy):
            out.append("origin_rotation = { rpy_rad = ["
                       + ", ".join(_number(v) for v in joint.rpy) + "] }")
        if link.kind != "fixed" and joint.limits is not None:
            low, high = joint.limits
            if link.kind == "revolute":
                low, high = math.degrees(low), math.degrees(high)
            out.append(f"limits = [{_number(low)}, {_number(high)}]")
        out.append("")
    return "\n".join(out)
