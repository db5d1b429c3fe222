"""A URDF read as untrusted XML, down to the chain of joints from a root link to a tip link.

The file is parsed with ``defusedxml`` (no DTD, no entity, no external reference: an entity
bomb is refused, not expanded), after a bounded read (:mod:`course_kin.model.file_limits`). Of
URDF only the kinematics is read: ``<link name>``, and each ``<joint name type>`` with its
``<parent link>``, ``<child link>``, ``<origin xyz rpy>`` (metres, radians), ``<axis xyz>``,
``<limit lower upper>`` and ``<mimic>``. Meshes, inertias and the rest are ignored.

Every refusal is one line (:class:`course_kin.model.file_limits.RobotFileError`): not XML, a
xacro macro (expand it first), a joint naming a missing link, a link with two parents, a loop,
an unknown root or tip, and on the chain a mimic, floating or planar joint.
"""

from __future__ import annotations

import math
from decimal import Decimal, InvalidOperation
from typing import NamedTuple

from course_kin.model.file_limits import (
    MAX_ANGLE_DEG,
    MAX_LENGTH_MM,
    MAX_URDF_ELEMENTS,
    RobotFileError,
    describe,
)

#: The joint types read, and those refused on the chain.
MOVING = ("revolute", "continuous", "prismatic")
REFUSED = ("floating", "planar")
_XACRO = "http://www.ros.org/wiki/xacro"


class UrdfJoint(NamedTuple):
    """One joint of a URDF in the package's units: xyz in mm, rpy in radians, limits in
    radians (revolute) or mm (prismatic), None where the file gives none."""

    name: str
    type: str
    parent: str
    child: str
    xyz_mm: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    limits: tuple[float, float] | None
    mimic: str | None


class UrdfTree(NamedTuple):
    name: str
    links: tuple[str, ...]
    joints: dict          # child link -> UrdfJoint


def _fail(path, message, where="", field=""):
    raise RobotFileError(path, where, field, message)


def _parse_xml(data: bytes, path):
    from xml.etree.ElementTree import ParseError

    import defusedxml
    from defusedxml import ElementTree as SafeET

    head = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    if head != b"<":
        _fail(path, "not XML (a URDF starts with '<'), got text that does not")
    try:
        return SafeET.fromstring(data, forbid_dtd=True, forbid_entities=True,
                                 forbid_external=True)
    except defusedxml.DefusedXmlException as exc:
        _fail(path, f"refused: a DTD or entity declaration in untrusted XML "
                    f"({type(exc).__name__}); a URDF needs none")
    except ParseError as exc:
        _fail(path, f"not well-formed XML ({exc})")
    except (ValueError, UnicodeError) as exc:
        _fail(path, f"not readable XML ({type(exc).__name__})")


def _numbers(path, element, attribute, default, where, scale=1):
    text = element.get(attribute) if element is not None else None
    if text is None:
        return default
    parts = text.split()
    if len(parts) != 3:
        _fail(path, f"expected 3 numbers, got {describe(text)}", where, attribute)
    out = []
    for part in parts:
        try:
            value = Decimal(part) * scale
        except InvalidOperation:
            _fail(path, f"expected 3 numbers, got {describe(text)}", where, attribute)
        if not value.is_finite():
            _fail(path, f"expected finite numbers, got {describe(text)}", where, attribute)
        out.append(float(value))
    return tuple(out)


def _number(path, element, attribute, where, scale=1):
    text = element.get(attribute)
    if text is None:
        return None
    try:
        value = Decimal(text.strip()) * scale
    except InvalidOperation:
        _fail(path, f"expected a number, got {describe(text)}", where, attribute)
    if not value.is_finite():
        _fail(path, f"expected a finite number, got {describe(text)}", where, attribute)
    return float(value)


def _joint(path, element, links) -> UrdfJoint:
    name = element.get("name")
    if not name:
        _fail(path, "a joint without a name", "joint", "name")
    where = f"joint {name!r}"
    kind = element.get("type")
    if kind not in (*MOVING, "fixed", *REFUSED):
        _fail(path, f"expected a URDF joint type (revolute, continuous, prismatic, fixed, "
                    f"floating, planar), got {describe(kind)}", where, "type")
    ends = []
    for tag in ("parent", "child"):
        end = element.find(tag)
        link = end.get("link") if end is not None else None
        if not link:
            _fail(path, f"missing <{tag} link=...>", where, tag)
        if link not in links:
            _fail(path, f"{tag} link {link!r} is no <link> of the file", where, tag)
        ends.append(link)
    origin = element.find("origin")
    xyz = _numbers(path, origin, "xyz", (0.0, 0.0, 0.0), where + ", origin", 1000)
    rpy = _numbers(path, origin, "rpy", (0.0, 0.0, 0.0), where + ", origin")
    if any(abs(v) > MAX_LENGTH_MM for v in xyz):
        _fail(path, f"expected |xyz| <= {MAX_LENGTH_MM / 1000:g} m, got {xyz}", where, "xyz")
    if any(abs(v) > math.radians(MAX_ANGLE_DEG) for v in rpy):
        _fail(path, f"expected |rpy| <= {math.radians(MAX_ANGLE_DEG):.4g} rad, got {rpy}",
              where, "rpy")
    axis = _numbers(path, element.find("axis"), "xyz", (1.0, 0.0, 0.0), where + ", axis")
    if kind in MOVING and not math.hypot(*axis) > 1e-9:
        _fail(path, f"expected a non-zero axis, got {axis}", where, "axis")
    limits = None
    limit = element.find("limit")
    if kind in ("revolute", "prismatic") and limit is not None:
        scale = 1000 if kind == "prismatic" else 1
        low = _number(path, limit, "lower", where + ", limit", scale)
        high = _number(path, limit, "upper", where + ", limit", scale)
        low, high = low or 0.0, high or 0.0
        cap = MAX_LENGTH_MM if kind == "prismatic" else math.radians(MAX_ANGLE_DEG)
        if max(abs(low), abs(high)) > cap:
            _fail(path, f"expected limits within +-{cap:.6g}, got [{low:g}, {high:g}]",
                  where, "limit")
        if low > high:
            _fail(path, f"expected lower <= upper, got [{low:g}, {high:g}]", where, "limit")
        limits = (low, high) if low < high else None
    mimic = element.find("mimic")
    return UrdfJoint(name, kind, ends[0], ends[1], xyz, rpy, axis, limits,
                     None if mimic is None else (mimic.get("joint") or "?"))


def parse_urdf(data: bytes, path="<string>") -> UrdfTree:
    """The links and joints of a URDF (bytes), checked to form a tree."""
    root = _parse_xml(data, path)
    tags = [element.tag for element in root.iter()]
    if len(tags) > MAX_URDF_ELEMENTS:
        _fail(path, f"expected at most {MAX_URDF_ELEMENTS} XML elements, got more")
    if any(isinstance(t, str) and t.startswith("{" + _XACRO) for t in tags) or (
            b"xmlns:xacro" in data):
        _fail(path, "a xacro macro, not a plain URDF: expand it first "
                    "(xacro FILE.urdf.xacro > FILE.urdf)")
    if root.tag != "robot":
        _fail(path, f"expected a URDF (a <robot> element), got <{describe(root.tag)[1:-1]}>")
    links = []
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            _fail(path, "a link without a name", "link", "name")
        if name in links:
            _fail(path, "two links have this name", f"link {name!r}")
        links.append(name)
    known = set(links)
    joints, names = {}, set()
    for element in root.findall("joint"):
        joint = _joint(path, element, known)
        if joint.name in names:
            _fail(path, "two joints have this name", f"joint {joint.name!r}")
        names.add(joint.name)
        if joint.child in joints:
            _fail(path, f"link {joint.child!r} is the child of two joints "
                        f"({joints[joint.child].name!r}, {joint.name!r}): a URDF is a tree")
        joints[joint.child] = joint
    if not links:
        _fail(path, "expected at least one <link>, got none")
    return UrdfTree(root.get("name") or "robot", tuple(links), joints)


def leaves(tree: UrdfTree) -> list[str]:
    """The links that are no joint's parent."""
    parents = {j.parent for j in tree.joints.values()}
    return [name for name in tree.links if name not in parents]


def chain(tree: UrdfTree, tip: str | None, root: str | None, path="<string>"):
    """The joints from ``root`` (default: the top of the tip's tree) down to ``tip``, in order,
    and the root's name. ``tip`` may be None when the tree has a single leaf."""
    if tip is None:
        ends = leaves(tree)
        if len(ends) != 1:
            _fail(path, f"expected --tip LINK, the chain's last link (leaves: "
                        f"{', '.join(ends[:8])}{', ...' if len(ends) > 8 else ''})", "", "tip")
        tip = ends[0]
    for option, name in (("tip", tip), ("root", root)):
        if name is not None and name not in tree.links:
            close = ", ".join(leaves(tree)[:8]) if option == "tip" else ", ".join(tree.links[:8])
            _fail(path, f"no link {name!r} in the file (e.g. {close})", "", option)
    joints, seen, link = [], {tip}, tip
    while link != root and link in tree.joints:
        joint = tree.joints[link]
        joints.append(joint)
        link = joint.parent
        if link in seen:
            _fail(path, f"the joints form a loop through link {link!r}: a URDF is a tree")
        seen.add(link)
    if root is not None and link != root:
        _fail(path, f"link {root!r} is not above the tip {tip!r} (the chain's top is "
                    f"{link!r})", "", "root")
    joints.reverse()
    for joint in joints:
        where = f"joint {joint.name!r}"
        if joint.type in REFUSED:
            _fail(path, f"a {joint.type} joint on the chain: expected revolute, continuous, "
                        f"prismatic or fixed", where, "type")
        if joint.mimic is not None:
            _fail(path, f"mimics joint {joint.mimic!r} on the chain: a coupled joint is not a "
                        f"coordinate of its own (choose a tip past it, or unmimic it)",
                  where, "mimic")
    return tuple(joints), link
