"""A URDF chain as a kinematic scheme: one link (frame) per URDF joint from the root to the tip.

A URDF joint places its child link by ``Trans(xyz) . Rot(rpy) . Motion(axis, q)``: the origin
(metres, here mm) and its roll-pitch-yaw (``Rz(yaw) Ry(pitch) Rx(roll)``, radians), then the
joint's motion about or along its axis, a unit vector in the joint frame. In a scheme's link
(:mod:`course_kin.model.chain`) the origin is a constant step ``before`` the motion, so the
symbolic and numeric chains follow the file exactly (:mod:`course_kin.model.steps`).

Each non-zero component of an origin becomes a named length (``l3z`` for the z of the third
joint on the chain), so that it can carry a length error ``dl3z``. ``continuous`` joints are
revolute without limits; ``limit lower upper`` gives :attr:`KinematicScheme.joint_limits`; the
frames are named after the child links (``frame_names``).

>>> data = b'''<robot name="r1"><link name="base"/><link name="arm"/>
... <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
... <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'''
>>> scheme = urdf_scheme(data, "r1.urdf", tip="arm")
>>> scheme.lengths, scheme.nominal_lengths, scheme.joint_limits, scheme.frame_names
(('l1z',), (500.0,), ((-1.0, 1.0),), ('arm',))
"""

from __future__ import annotations

import math

from course_kin.model.file_limits import RobotFileError, check_counts
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.model.urdf_parse import chain, parse_urdf

_KIND = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic",
         "fixed": "fixed"}


def length_names(index: int, xyz_mm) -> tuple:
    """The offset entries of the ``index``-th joint: a length name per non-zero component."""
    return tuple(f"l{index}{c}" if v != 0 else 0 for c, v in zip("xyz", xyz_mm, strict=True))


def urdf_links(joints):
    """The scheme's links, lengths (name -> mm) and joint limits of a URDF chain.

    >>> data = b'''<robot name="r2"><link name="base"/><link name="arm"/><link name="hand"/>
    ... <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    ... <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
    ... <joint name="j2" type="continuous"><parent link="arm"/><child link="hand"/>
    ... <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/></joint></robot>'''
    >>> from course_kin.model.urdf_parse import chain, parse_urdf
    >>> links, lengths, limits = urdf_links(chain(parse_urdf(data), "hand", None)[0])
    >>> lengths, limits[1]                          # a continuous joint has no limit
    ({'l1z': 500.0, 'l2x': 250.0}, (-inf, inf))
    """
    links, lengths, limits = [], {}, []
    number = 0
    for index, joint in enumerate(joints, start=1):
        kind = _KIND[joint.type]
        entries = length_names(index, joint.xyz_mm)
        lengths.update({name: v for name, v in zip(entries, joint.xyz_mm, strict=True)
                        if isinstance(name, str)})
        axis, joint_number = None, None
        if kind != "fixed":
            number += 1
            axis, joint_number = joint.axis, number
            limits.append((-math.inf, math.inf) if joint.limits is None else joint.limits)
        if any(joint.rpy):
            before = ((("trans", entries),) if any(isinstance(e, str) for e in entries)
                      else ()) + (("rpy", joint.rpy),)
            links.append(Link(axis, joint_number, (0, 0, 0), kind, before=before))
        else:
            links.append(Link(axis, joint_number, entries, kind))
    return tuple(links), lengths, tuple(limits)


def urdf_scheme(data: bytes, path="<string>", tip: str | None = None,
                root: str | None = None) -> KinematicScheme:
    """The scheme of the chain from ``root`` to ``tip`` of the URDF ``data`` (bytes).

    ``root`` defaults to the top of the tip's tree; ``tip`` may be left out when the tree has
    one leaf. Every refusal is one line (:class:`RobotFileError`).
    """
    tree = parse_urdf(data, path)
    joints, top = chain(tree, tip, root, path)
    if not joints:
        raise RobotFileError(path, "", "tip", f"the chain from {top!r} to the tip has no joint")
    links, lengths, limits = urdf_links(joints)
    check_counts(path, len(links), len(limits))
    known = None if all(lim == (-math.inf, math.inf) for lim in limits) else limits
    try:
        return KinematicScheme(name=tree.name, links=links, lengths=tuple(lengths),
                               nominal_lengths=tuple(lengths.values()), joint_limits=known,
                               frame_names=tuple(j.child for j in joints))
    except ValueError as exc:
        raise RobotFileError(path, "", "", str(exc)) from None
