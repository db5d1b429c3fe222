"""A URDF read as untrusted XML, down to the chain of joints from a root link to a tip link.

The file is parsed with ``defusedxml`` (no DTD, no entity, no external reference: an entity
bomb is refused, not expanded), after a bounded read (:mod:`course_kin.model.file_limits`). Of
URDF only the kinematics is read: ``<link name>``, and each ``<joint name type>`` with its
``<parent link>``, ``<child link>``, ``<origin xyz rpy>`` (metres, radians), ``<axis xyz>``,
``<limit lower upper>`` and ``<mimic>``. Meshes, inertias and the rest are ignored.

The whole file is checked only for what makes it a tree (names, parents, children); the joints'
numbers, types, axes and limits are read, and checked, only on the chain that is used (root to
tip): a bad limit on a leg does not block an arm of the same file. A file that xacro wrote is
plain XML (it keeps ``xmlns:xacro`` on ``<robot>``, which is no xacro content); only real xacro
content is refused, named with its line
(:func:`course_kin.model.urdf_xml.xacro_content`).

A joint whose limits are given equal (``lower == upper``) is locked: it is read as a fixed joint
at that value (:attr:`UrdfJoint.locked` names the value, for one warning line). Limits given
reversed (``lower > upper``, PyBullet's files' way of saying "no limit") are read as none, also
with one warning line (:attr:`UrdfJoint.note`).

Every refusal is one line (:class:`course_kin.model.file_limits.RobotFileError`): not XML, xacro
content (expand it first), a joint naming a missing link, a link with two parents, a loop, an
unknown root or tip, and on the chain a mimic, floating or planar joint or a bad number.
"""

from __future__ import annotations

import math
import re
from decimal import Decimal, InvalidOperation
from typing import NamedTuple

from course_kin.model.file_limits import (
    MAX_ANGLE_DEG,
    MAX_LENGTH_MM,
    MAX_RPY_RAD,
    MAX_URDF_ELEMENTS,
    RobotFileError,
    describe,
)
from course_kin.model.urdf_xml import parse_xml, tidy_ends, xacro_content

#: The joint types read, and those refused on the chain.
MOVING = ("revolute", "continuous", "prismatic")
REFUSED = ("floating", "planar")
#: A number of a URDF: ASCII digits, a point, an exponent (and "nan", "inf", refused by name).
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)",
                     re.IGNORECASE | re.ASCII)


#: A two-joint arm, the examples' file: a revolute joint, then a fixed one 0.1 m up.
EXAMPLE = b'''<robot name="arm"><link name="a"/><link name="b"/><link name="c"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint><joint name="j2" type="fixed">
<parent link="b"/><child link="c"/><origin xyz="0 0 0.1"/></joint></robot>'''


class UrdfJoint(NamedTuple):
    """One joint of a URDF in the package's units: xyz in mm, rpy in radians, limits in
    radians (revolute) or mm (prismatic), None where the file gives none. ``locked``: for a
    joint read as fixed because its limits are equal, the value it is locked at (radians or
    mm) and its file type, else None.

    >>> arm = parse_urdf(EXAMPLE, "arm.urdf")
    >>> j1, j2 = chain(arm, "c", None, "arm.urdf")[0]
    >>> j1.name, j1.type, j1.limits, j2.type, j2.xyz_mm
    ('j1', 'revolute', (-1.0, 1.0), 'fixed', (0.0, 0.0, 100.0))
    """

    name: str
    type: str
    parent: str
    child: str
    xyz_mm: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    limits: tuple[float, float] | None
    mimic: str | None
    locked: tuple[float, str] | None = None
    #: A line to tell the user about how the joint was read (reversed limits), or None.
    note: str | None = None


class UrdfTree(NamedTuple):
    """The structure of a URDF: its links and, per child link, the joints naming it as child
    (one in a tree), each ``(name, parent, element)``; numbers are read by :func:`chain`.

    >>> arm = parse_urdf(EXAMPLE, "arm.urdf")
    >>> arm.name, arm.links, sorted(arm.joints)
    ('arm', ('a', 'b', 'c'), ['b', 'c'])
    """

    name: str
    links: tuple[str, ...]
    joints: dict          # child link -> list of (joint name, parent link, XML element)


def _fail(path, message, where="", field=""):
    raise RobotFileError(path, where, field, message)


def _decimal(path, part, text, where, attribute, cap, unit, scale, convert=True):
    """One number of an attribute, scaled, within ``cap`` (in the scaled unit); the Decimal
    itself (unscaled) when not ``convert``."""
    what = "3 numbers" if len(text.split()) == 3 else "a number"
    if not _NUMBER.fullmatch(part):       # as C's strtod reads them: no '1_000', no other digits
        _fail(path, f"expected {what}, got {describe(text)}", where, attribute)
    try:
        value = Decimal(part)
    except InvalidOperation:
        _fail(path, f"expected {what}, got {describe(text)}", where, attribute)
    if not value.is_finite():
        _fail(path, f"expected finite numbers, got {describe(text)}", where, attribute)
    if abs(value) > Decimal(repr(cap)) / scale:   # compared before scaling: no overflow
        _fail(path, f"expected each |value| <= {cap / scale:.6g} {unit}, got {describe(text)}",
              where, attribute)
    return float(value * scale) if convert else value


def _numbers(path, element, attribute, default, where, cap, unit, scale=1):
    text = element.get(attribute) if element is not None else None
    if text is None:
        return default
    parts = text.split()
    if len(parts) != 3:
        _fail(path, f"expected 3 numbers, got {describe(text)}", where, attribute)
    return tuple(_decimal(path, p, text, where, attribute, cap, unit, scale) for p in parts)


def _number(path, element, attribute, where, cap, unit, scale=1):
    text = element.get(attribute)
    if text is None:
        return None
    return _decimal(path, text.strip(), text, where, attribute, cap, unit, scale)


def _limits(path, element, kind, where):
    """``(low, high)`` of a revolute or prismatic joint (radians or mm), or None; and a note
    or None. A side past the cap (two turns, 100 m: ``-999999``, a file's way of saying "no
    limit") is read as no limit on that side, said in the note."""
    limit = element.find("limit")
    if kind not in ("revolute", "prismatic") or limit is None:
        return None, None
    scale, unit = (1000, "m") if kind == "prismatic" else (1, "rad")
    cap = MAX_LENGTH_MM if kind == "prismatic" else math.radians(MAX_ANGLE_DEG)
    sides, loose = [], []
    for attribute, unlimited in (("lower", -math.inf), ("upper", math.inf)):
        text = limit.get(attribute)
        if text is None:
            sides.append(0.0)          # URDF's default
            continue
        value = _decimal(path, text.strip(), text, where + ", limit", attribute, math.inf,
                         unit, 1, convert=False)
        if abs(value) > Decimal(repr(cap)) / scale:
            loose.append(f"{attribute} = {text.strip()} {unit}")
            sides.append(unlimited)
        else:
            sides.append(float(value * scale))
    if limit.get("lower") is None and limit.get("upper") is None:
        return None, None
    note = None
    if loose:
        note = (f"joint {element.get('name')!r}: limit {', '.join(loose)} is past "
                f"{cap / scale:.6g} {unit}, no limit: read as none on that side")
    return (sides[0], sides[1]), note


def _blank_limit(element) -> bool:
    """A ``<limit>`` whose lower, upper, effort and velocity are all 0: what some CAD exporters
    (SolidWorks' URDF exporter among them) write when no limit was filled in, not a joint locked
    at 0; peers (pinocchio) read such a joint as moving. Read without limits, with one line.

    >>> import xml.etree.ElementTree as ET
    >>> _blank_limit(ET.fromstring('<joint><limit lower="0" upper="0" effort="0" velocity="0"/>'
    ...                            '</joint>'))
    True
    >>> _blank_limit(ET.fromstring('<joint><limit lower="0" upper="0" effort="10" velocity="1"/>'
    ...                            '</joint>'))
    False
    """
    limit = element.find("limit")
    if limit is None:
        return False
    try:
        return all(float(limit.get(k, "nan")) == 0.0
                   for k in ("lower", "upper", "effort", "velocity"))
    except ValueError:
        return False


def _joint(path, name, parent, element, links) -> UrdfJoint:
    """A joint of the chain read and checked (its links, type, numbers, axis and limits)."""
    where = f"joint {name!r}"
    kind = element.get("type")
    if kind not in (*MOVING, "fixed", *REFUSED):
        _fail(path, f"expected a URDF joint type (revolute, continuous, prismatic, fixed, "
                    f"floating, planar), got {describe(kind)}", where, "type")
    for tag, link in (("parent", parent), ("child", element.find("child").get("link"))):
        if link not in links:
            _fail(path, f"{tag} link {link!r} is no <link> of the file", where, tag)
    origin = element.find("origin")
    xyz = _numbers(path, origin, "xyz", (0.0, 0.0, 0.0), where + ", origin", MAX_LENGTH_MM,
                   "m", 1000)
    rpy = _numbers(path, origin, "rpy", (0.0, 0.0, 0.0), where + ", origin", MAX_RPY_RAD, "rad")
    axis = _numbers(path, element.find("axis"), "xyz", (1.0, 0.0, 0.0), where + ", axis",
                    1e6, "")
    if kind in MOVING and not math.hypot(*axis) > 1e-9:
        _fail(path, f"expected a non-zero axis, got {axis}", where, "axis")
    limits, note = _limits(path, element, kind, where)
    mimic = element.find("mimic")
    mimic = None if mimic is None else (mimic.get("joint") or "?")
    child = element.find("child").get("link")
    if limits is not None and limits[0] == limits[1] and _blank_limit(element):
        note = (f"joint {name!r} has lower, upper, effort and velocity all 0 (an exporter's "
                "blank, not a lock): read without limits")
        limits = None
    if limits is not None and limits[0] == limits[1] and mimic is None:
        return _locked(UrdfJoint(name, kind, parent, child, xyz, rpy, axis, None, None),
                       limits[0])
    if limits is not None and limits[0] > limits[1]:
        unit = "mm" if kind == "prismatic" else "rad"
        note = (f"joint {name!r} has lower > upper ([{limits[0]:g}, {limits[1]:g}] {unit}), "
                "PyBullet's way of saying it has no limit: read without limits")
        limits = None
    elif limits is not None and limits == (-math.inf, math.inf):
        limits = None
    return UrdfJoint(name, kind, parent, child, xyz, rpy, axis, limits, mimic, note=note)


def _rpy_of(R) -> tuple[float, float, float]:
    """Roll, pitch, yaw of a rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    pitch = math.atan2(-R[2][0], math.hypot(R[0][0], R[1][0]))
    if math.hypot(R[0][0], R[1][0]) < 1e-12:   # pitch +-90 deg: roll and yaw share one turn
        return 0.0, pitch, math.atan2(-R[0][1], R[1][1])
    return math.atan2(R[2][1], R[2][2]), pitch, math.atan2(R[1][0], R[0][0])


def _locked(joint: UrdfJoint, value: float) -> UrdfJoint:
    """A joint whose limits are equal (both ``value``), as the fixed joint it is: its turn or
    slide at ``value`` folded into the origin (the same transform); untouched at 0."""
    locked = joint._replace(type="fixed", limits=None, locked=(value, joint.type))
    if value == 0:
        return locked
    from course_kin.model.steps import rotation_float, turn_float, unit_float

    R = rotation_float(("rpy", joint.rpy))
    if joint.type == "prismatic":
        moved = R @ (unit_float(joint.axis) * value)
        return locked._replace(xyz_mm=tuple(float(a + b) for a, b in zip(joint.xyz_mm, moved,
                                                                         strict=True)))
    return locked._replace(rpy=_rpy_of((R @ turn_float(joint.axis, value)).tolist()))


def _structure(path, root):
    """The links and, per child link, the joints naming it: ``(name, parent, element)``."""
    links = []
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            _fail(path, "a link without a name", "link", "name")
        if name in links:
            _fail(path, "two links have this name", f"link {name!r}")
        links.append(name)
    if not links:
        _fail(path, "expected at least one <link>, got none")
    joints, names = {}, set()
    for element in root.findall("joint"):
        name = element.get("name")
        if not name:
            _fail(path, "a joint without a name", "joint", "name")
        if name in names:
            _fail(path, "two joints have this name", f"joint {name!r}")
        names.add(name)
        ends = []
        for tag in ("parent", "child"):
            end = element.find(tag)
            link = end.get("link") if end is not None else None
            if not link:
                _fail(path, f"missing <{tag} link=...>", f"joint {name!r}", tag)
            ends.append(link)
        joints.setdefault(ends[1], []).append((name, ends[0], element))
    return tuple(links), joints


def parse_urdf(data: bytes, path="<string>") -> UrdfTree:
    """The links and joints of a URDF (bytes): its structure, refused only when it is no URDF
    (not XML, xacro content, no ``<robot>``, nameless or twice-named links and joints).

    >>> parse_urdf(b'<robot name="x"><link name="a"/><link name="b"/></robot>').links
    ('a', 'b')
    >>> parse_urdf(b'<robot name="x"><link name="a"/><link name="a"/></robot>', "x.urdf")
    Traceback (most recent call last):
    ...
    course_kin.model.file_limits.RobotFileError: x.urdf, link 'a': two links have this name
    """
    root = parse_xml(tidy_ends(data)[0], path)
    count = sum(1 for _ in root.iter())
    if count > MAX_URDF_ELEMENTS:
        _fail(path, f"expected at most {MAX_URDF_ELEMENTS} XML elements, got {count}")
    found = xacro_content(data)
    if found is not None:
        _fail(path, f"xacro content, not a plain URDF ({found}): expand it first "
                    "(xacro FILE.urdf.xacro > FILE.urdf)")
    if root.tag != "robot":
        _fail(path, f"expected a URDF (a <robot> element), got <{describe(root.tag)[1:-1]}>")
    links, joints = _structure(path, root)
    return UrdfTree(root.get("name") or "robot", links, joints)


def leaves(tree: UrdfTree) -> list[str]:
    """The links that are no joint's parent.

    >>> arm = parse_urdf(EXAMPLE, "arm.urdf")
    >>> leaves(arm)
    ['c']
    """
    parents = {parent for entries in tree.joints.values() for _, parent, _ in entries}
    return [name for name in tree.links if name not in parents]


def _moves(element) -> bool:
    """A joint that moves on its own: revolute, continuous or prismatic, neither locked by
    equal limits nor mimicking another joint."""
    limit = element.find("limit")
    locked = (limit is not None and limit.get("lower") is not None
              and limit.get("lower") == limit.get("upper") and not _blank_limit(element))
    return element.get("type") in MOVING and not locked and element.find("mimic") is None


def arm_tip(tree: UrdfTree):
    """``(tip, None)`` when the tree is a serial arm, else ``(None, why not)``.

    The rule, on the structure alone: take the root-to-leaf chain with the most moving joints
    (the longest on a tie; a chain through a mimic joint only when there is no other). The
    robot is a serial arm when every other moving joint of the file hangs from that chain past
    half of its moving joints (a gripper's fingers, a hand); a moving joint off the chain
    nearer the base is another limb, a leg or a wheel: a legged, multi-limbed or mobile robot.

    >>> arm = parse_urdf(b'<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
    ...     b'<joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint>'
    ...     b'<joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint>'
    ...     b'</robot>')
    >>> arm_tip(arm)
    ('c', None)
    """
    parent = {child: entries[0] for child, entries in tree.joints.items() if len(entries) == 1}
    if not parent:
        return None, "no joint (a single body)"
    parents = {entry[1] for entry in parent.values()}

    def up(link):
        out, seen = [], {link}
        while link in parent:
            out.append(link)
            link = parent[link][1]
            if link in seen:
                break
            seen.add(link)
        return out[::-1]

    chains = {leaf: up(leaf) for leaf in tree.links if leaf not in parents}
    moving = {leaf: [c for c in chain if _moves(parent[c][2])] for leaf, chain in chains.items()}
    def coupled(leaf):             # a mimic joint on the chain: no coordinate of its own
        return any(parent[c][2].find("mimic") is not None for c in chains[leaf])

    tip = max(chains, key=lambda leaf: (bool(moving[leaf]) and not coupled(leaf),
                                        len(moving[leaf]), len(chains[leaf])))
    main = moving[tip]
    if not main:
        return None, "no moving joint"
    on_chain = set(chains[tip])
    for chain in chains.values():
        if any(c not in on_chain and _moves(parent[c][2]) for c in chain):
            shared = sum(1 for c in chain if c in on_chain and _moves(parent[c][2]))
            if shared < len(main) / 2:
                return None, (f"a legged, multi-limbed or mobile robot: moving joints leave "
                              f"its longest chain after {shared} of its {len(main)}")
    return tip, None


def walk(tree: UrdfTree, tip: str, root: str | None, path):
    """The ``(name, parent, element)`` of each joint from ``root`` (or the top) down to
    ``tip``, tip first, and the top link reached.

    >>> tree = parse_urdf(b'''<robot name="arm"><link name="a"/><link name="b"/><link name="c"/>
    ... <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
    ... <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint></robot>''',
    ...                   "arm.urdf")
    >>> entries, top = walk(tree, "c", None, "arm.urdf")
    >>> [name for name, parent, element in entries], top
    (['j2', 'j1'], 'a')
    """
    entries, seen, link = [], {tip}, tip
    while link != root and link in tree.joints:
        named = tree.joints[link]
        if len(named) > 1:
            _fail(path, f"link {link!r} is the child of two joints ({named[0][0]!r}, "
                        f"{named[1][0]!r}): a URDF is a tree")
        entries.append(named[0])
        link = named[0][1]
        if link in seen:
            _fail(path, f"the joints form a loop through link {link!r}: a URDF is a tree")
        seen.add(link)
    return entries, link


def chain(tree: UrdfTree, tip: str | None, root: str | None, path="<string>"):
    """The joints from ``root`` (default: the top of the tip's tree) down to ``tip``, in order,
    read and checked (:class:`UrdfJoint`), and the root's name. ``tip`` may be None when the
    tree has a single leaf. Only these joints are read: the rest of the file may hold anything
    that keeps it a tree.

    >>> arm = parse_urdf(EXAMPLE, "arm.urdf")
    >>> joints, root = chain(arm, None, None, "arm.urdf")
    >>> [j.name for j in joints], root
    (['j1', 'j2'], 'a')
    """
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
    entries, link = walk(tree, tip, root, path)
    if root is not None and link != root:
        _fail(path, f"link {root!r} is not above the tip {tip!r} (the chain's top is "
                    f"{link!r})", "", "root")
    known = set(tree.links)
    joints = tuple(_joint(path, name, parent, element, known)
                   for name, parent, element in reversed(entries))
    for joint in joints:
        where = f"joint {joint.name!r}"
        if joint.type in REFUSED:
            _fail(path, f"a {joint.type} joint on the chain: expected revolute, continuous, "
                        f"prismatic or fixed", where, "type")
        if joint.mimic is not None:
            _fail(path, f"mimics joint {joint.mimic!r} on the chain: a coupled joint is not a "
                        f"coordinate of its own (choose a tip before it, or remove its <mimic>)",
                  where, "mimic")
    return joints, link
