"""A URDF chain as a kinematic scheme: one link (frame) per URDF joint from the root to the tip.

A URDF joint places its child link by ``Trans(xyz) . Rot(rpy) . Motion(axis, q)``: the origin
(metres, here mm) and its roll-pitch-yaw (``Rz(yaw) Ry(pitch) Rx(roll)``, radians), then the
joint's motion about or along its axis, a unit vector in the joint frame. In a scheme's link
(:mod:`course_kin.model.chain`) the origin is a constant step ``before`` the motion, so the
symbolic and numeric chains follow the file exactly (:mod:`course_kin.model.steps`).

The error model: each origin component of at least :data:`NOISE_MM` in magnitude becomes a named
length (``l3z`` for the z of the third joint on the chain), so that it carries a length error
``dl3z``; a smaller one (0, or the residue of a CAD export or of printing a rounded float, such
as ``-1.9e-11`` m) stays the constant the file gives, in the pose, and carries no error. So the
model does not follow rounding noise, and the pose is still the file's to the last bit.
:func:`origin_errors` says which errors each joint's origin carries.

``continuous`` joints are revolute without limits; ``limit lower upper`` gives
:attr:`KinematicScheme.joint_limits`; a joint with equal limits is locked: fixed at that value,
said in one warning (:class:`UrdfWarning`). The frames are named after the child links
(``frame_names``), the joints after the URDF's joints (``joint_labels``).

>>> data = b'''<robot name="r1"><link name="base"/><link name="arm"/>
... <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
... <origin xyz="1e-14 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'''
>>> scheme = urdf_scheme(data, "r1.urdf", tip="arm")
>>> scheme.lengths, scheme.nominal_lengths, scheme.joint_limits, scheme.frame_names
(('l1z',), (500.0,), ((-1.0, 1.0),), ('arm',))
>>> scheme.joint_labels, origin_errors(scheme)
(('j1',), (('arm', ('dl1z',)),))
"""

from __future__ import annotations

import math
import warnings

from course_kin.model.file_limits import RobotFileError, check_counts
from course_kin.model.scheme import KinematicScheme, Link
from course_kin.model.urdf_parse import chain, parse_urdf

_KIND = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic",
         "fixed": "fixed"}

#: An origin component smaller than this (mm; 1 micrometre) carries no length error: no
#: arm's offset is machined, or specified, below it, while the files' rounding residues (seen in
#: example-robot-data: 1e-51 to 1e-9 m) and CAD residues (1e-7 m) are all far below it.
NOISE_MM = 1e-3


class UrdfWarning(UserWarning):
    """Something read from a URDF that the user should know (a locked joint, reversed limits):
    one line.

    >>> issubclass(UrdfWarning, UserWarning)
    True
    """


def length_names(index: int, xyz_mm) -> tuple:
    """The offset entries of the ``index``-th joint: a length name per component of at least
    :data:`NOISE_MM` in magnitude, else the file's number (mm).

    >>> length_names(2, (0.0, -1.9e-8, 425.0))
    (0, -1.9e-08, 'l2z')
    """
    return tuple(f"l{index}{c}" if abs(v) >= NOISE_MM else (v or 0)
                 for c, v in zip("xyz", xyz_mm, strict=True))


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
            before = ((("trans", entries),) if any(e != 0 for e in entries)
                      else ()) + (("rpy", joint.rpy),)
            links.append(Link(axis, joint_number, (0, 0, 0), kind, before=before))
        else:
            links.append(Link(axis, joint_number, entries, kind))
    return tuple(links), lengths, tuple(limits)


def locked_note(joint) -> str:
    """The warning line of a locked joint (equal limits, read as fixed).

    >>> from course_kin.model.urdf_parse import UrdfJoint
    >>> elbow = UrdfJoint("elbow", "fixed", "a", "b", (0, 0, 0), (0, 0, 0), (0, 0, 1), None,
    ...                   None, locked=(math.pi / 2, "revolute"))
    >>> print(locked_note(elbow).replace(": ", ":\\n"))
    joint 'elbow' (revolute) has equal limits, lower = upper = 90 deg:
    read as a fixed joint at that value
    """
    value, kind = joint.locked
    shown = f"{math.degrees(value):.6g} deg" if kind != "prismatic" else f"{value:.6g} mm"
    return (f"joint {joint.name!r} ({kind}) has equal limits, lower = upper = {shown}: read as "
            "a fixed joint at that value")


def urdf_scheme(data: bytes, path="<string>", tip: str | None = None,
                root: str | None = None) -> KinematicScheme:
    """The scheme of the chain from ``root`` to ``tip`` of the URDF ``data`` (bytes).

    ``root`` defaults to the top of the tip's tree; ``tip`` may be left out when the tree has
    one leaf. Every refusal is one line (:class:`RobotFileError`); each locked joint on the
    chain is one :class:`UrdfWarning`.

    >>> from course_kin.model.urdf_parse import EXAMPLE
    >>> arm = urdf_scheme(EXAMPLE, "arm.urdf", tip="c")
    >>> arm.n_joints, arm.joint_labels, arm.joint_limits
    (1, ('j1',), ((-1.0, 1.0),))
    """
    tree = parse_urdf(data, path)
    joints, top = chain(tree, tip, root, path)
    end = joints[-1].child if joints else top
    if not any(_KIND[j.type] != "fixed" for j in joints):
        fixed = ("only fixed joints: " + ", ".join(
            j.name + (" (locked: lower = upper)" if j.locked else "") for j in joints)
            if joints else "none")
        raise RobotFileError(path, "", "tip", f"the chain from {top!r} to {end!r} has no moving "
                             f"joint ({fixed}): expected a tip past a revolute, continuous or "
                             "prismatic joint")
    for joint in joints:
        note = locked_note(joint) if joint.locked is not None else joint.note
        if note is not None:
            warnings.warn(note, UrdfWarning, stacklevel=2)
    links, lengths, limits = urdf_links(joints)
    check_counts(path, len(links), len(limits))
    known = None if all(lim == (-math.inf, math.inf) for lim in limits) else limits
    try:
        return KinematicScheme(name=tree.name, links=links, lengths=tuple(lengths),
                               nominal_lengths=tuple(lengths.values()), joint_limits=known,
                               frame_names=tuple(j.child for j in joints),
                               joint_labels=tuple(j.name for j in joints
                                                  if _KIND[j.type] != "fixed"))
    except ValueError as exc:
        raise RobotFileError(path, "", "", str(exc)) from None


def origin_errors(scheme: KinematicScheme) -> tuple:
    """For each frame of a scheme, its name (``frame_names``, else ``frame i``) and the length
    errors its origin carries, in order: what the error model holds, origin by origin (for a
    URDF, frame i is the child link of the chain's i-th joint).

    >>> arm = urdf_scheme(b'''<robot name="arm"><link name="a"/><link name="b"/><link name="c"/>
    ... <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
    ... <joint name="j2" type="fixed"><parent link="b"/><child link="c"/>
    ... <origin xyz="0 0 0.1"/></joint></robot>''', "arm.urdf", tip="c")
    >>> origin_errors(arm)
    (('b', ()), ('c', ('dl2z',)))
    """
    out = []
    for i, link in enumerate(scheme.links, start=1):
        entries = list(link.offset)
        for step in link.before + link.after:
            if step[0] == "trans":
                entries += list(step[1])
        name = scheme.frame_names[i - 1] if scheme.frame_names else f"frame {i}"
        out.append((name, tuple("d" + e.removeprefix("-") for e in entries
                                if isinstance(e, str))))
    return tuple(out)
