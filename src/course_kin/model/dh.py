"""Denavit-Hartenberg tables turned into kinematic schemes.

Two conventions, one row per joint, ``theta`` and ``alpha`` in degrees, ``d`` and ``a`` numbers
(mm) or length names (so that they carry length errors ``dl``):

- ``"standard"`` (Denavit-Hartenberg, Spong, Corke's ``DHRobot``):
  ``T_(i-1)_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``;
- ``"modified"`` (Craig): ``T_(i-1)_i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i + q_i) Tz(d_i)``,
  the row holding ``alpha_(i-1), a_(i-1), theta_i, d_i``.

For a revolute joint ``theta`` is an offset added to ``q_i``; for a prismatic joint ``d`` is,
``d_i + q_i`` the slide (mm). A ``fixed`` row has no joint at all.

A scheme's links follow one rule, ``before . Trans(offset) . Motion(z, q) . Rot(axis, angle) .
after`` (:mod:`course_kin.model.chain`), so each DH row is ONE link, frame i of the scheme the DH
frame {i}:

- standard: ``Trans(0, 0, d) . Motion(z, q) . Rot(z, theta)`` then ``after`` =
  ``Trans(a, 0, 0) . Rot(x, alpha)`` (``Tz(d)`` commutes with ``Rz``);
- modified: ``before`` = ``Trans(a, 0, 0) . Rot(x, alpha)``, then ``Trans(0, 0, d) . Motion(z, q)
  . Rot(z, theta)`` (``Rx(alpha) Tx(a) = Tx(a) Rx(alpha)``, and ``Tz`` commutes with ``Rz``).

Steps of zero size (``a = 0``, ``alpha = 0``) are left out. Each joint keeps one coordinate
``q_i`` and one error ``dq_i``; a ``fixed`` row carries none.

>>> import numpy as np
>>> from course_kin.model.chain import chain_numeric
>>> arm = dh_scheme("planar 2R", {"a1": 1.0, "a2": 1.0},
...                 [("revolute", 0, 0, "a1", 0), ("revolute", 0, 0, "a2", 0)])
>>> arm.n_joints, arm.n_frames
(2, 2)
>>> chain_numeric(arm, [0.0, np.pi / 2])[-1][:3, 3].round(12).tolist()
[1.0, 1.0, 0.0]
"""

from __future__ import annotations

from typing import NamedTuple

from course_kin.model.scheme import KINDS, KinematicScheme, Link

CONVENTIONS = ("standard", "modified")


class DHRow(NamedTuple):
    """One row of a DH table: joint kind, theta and alpha (degrees), d and a (mm or names).

    >>> DHRow("revolute", 0, "d1", 0, -90).alpha_deg
    -90
    """

    joint: str
    theta_deg: float
    d: float | str
    a: float | str
    alpha_deg: float


def _rotation(axis: str, angle):
    return None if angle == 0 else (axis, angle)


def _zero(value) -> bool:
    return not isinstance(value, str) and value == 0


def dh_links(rows, convention: str = "standard") -> tuple[Link, ...]:
    """The scheme's links (one per row) of a DH table in the given convention.

    >>> dh_links([("revolute", 90, "d1", 0, -90)])
    (Link(axis='z', joint=1, offset=(0, 0, 'd1'), kind='revolute', rotation_deg=('z', 90), \
before=(), after=(('rot', 'x', -90),)),)
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"convention: expected 'standard' or 'modified', got {convention!r}")
    links = []
    joint = 0
    for i, raw in enumerate(rows, start=1):
        try:
            row = DHRow(*raw)
        except TypeError:
            raise ValueError(
                f"DH row {i}: expected (joint, theta_deg, d, a, alpha_deg), got {raw!r}"
            ) from None
        if row.joint not in KINDS:
            raise ValueError(
                f"DH row {i} joint: expected 'revolute', 'prismatic' or 'fixed', got {row.joint!r}"
            )
        if row.joint == "fixed":
            axis, number = None, None
        else:
            joint += 1
            axis, number = "z", joint
        theta = _rotation("z", row.theta_deg)
        steps = (() if _zero(row.a) else (("trans", (row.a, 0, 0)),)) + (
            () if row.alpha_deg == 0 else (("rot", "x", row.alpha_deg),))
        if convention == "standard":
            links.append(Link(axis, number, (0, 0, row.d), row.joint, theta, after=steps))
        else:
            links.append(Link(axis, number, (0, 0, row.d), row.joint, theta, before=steps))
    if not links:
        raise ValueError("DH table: expected at least one row, got none")
    return tuple(links)


def dh_scheme(name: str, lengths: dict, rows, convention: str = "standard") -> KinematicScheme:
    """A :class:`~course_kin.model.chain.KinematicScheme` from a DH table.

    ``lengths`` maps each length name to its nominal value (mm), in order.

    >>> arm = dh_scheme("slide and turn", {"h": 100.0},
    ...                 [("prismatic", 0, "h", 0, 0), ("revolute", 0, 0, 0, 90)])
    >>> arm.joint_kinds, arm.lengths
    (('prismatic', 'revolute'), ('h',))
    """
    return KinematicScheme(
        name=name,
        links=dh_links(rows, convention),
        lengths=tuple(lengths),
        nominal_lengths=tuple(float(v) for v in lengths.values()),
    )
