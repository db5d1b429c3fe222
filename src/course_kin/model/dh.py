"""Denavit-Hartenberg tables turned into kinematic schemes.

Two conventions, one row per joint, ``theta`` and ``alpha`` in degrees, ``d`` and ``a`` numbers
(mm) or length names (so that they carry length errors ``dl``):

- ``"standard"`` (Denavit-Hartenberg, Spong, Corke's ``DHRobot``):
  ``T_(i-1)_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``;
- ``"modified"`` (Craig): ``T_(i-1)_i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i + q_i) Tz(d_i)``,
  the row holding ``alpha_(i-1), a_(i-1), theta_i, d_i``.

For a revolute joint ``theta`` is an offset added to ``q_i``; for a prismatic joint ``d`` is,
``d_i + q_i`` the slide (mm). A ``fixed`` row has no joint at all.

A scheme's links follow one rule, ``Trans(offset) . Motion(axis, q) . Rot(axis, angle)``, so each
DH row becomes TWO links (frames), the joint's and a fixed one:

- standard: ``[Motion(z, q) . Rot(z, theta)]`` then ``[Trans(a, 0, d) . Rot(x, alpha)]``
  (``Tz(d) Tx(a)`` is one translation, and ``Rz`` commutes with ``Tz``);
- modified: ``[Trans(a, 0, 0) . Rot(x, alpha)]`` then ``[Trans(0, 0, d) . Motion(z, q) . Rot(z,
  theta)]`` (``Rx(alpha) Tx(a) = Tx(a) Rx(alpha)``, and ``Tz`` commutes with ``Rz``).

Frame 2i of the scheme is the DH frame {i}; the odd frames are the half-way steps. Each joint
keeps one coordinate ``q_i`` and one error ``dq_i`` (the fixed links carry none).

>>> import numpy as np
>>> from course_kin.model.chain import chain_numeric
>>> arm = dh_scheme("planar 2R", {"a1": 1.0, "a2": 1.0},
...                 [("revolute", 0, 0, "a1", 0), ("revolute", 0, 0, "a2", 0)])
>>> arm.n_joints, arm.n_frames
(2, 4)
>>> chain_numeric(arm, [0.0, np.pi / 2])[-1][:3, 3].round(12).tolist()
[1.0, 1.0, 0.0]
"""

from __future__ import annotations

from typing import NamedTuple

from course_kin.model.scheme import KINDS, KinematicScheme, Link

CONVENTIONS = ("standard", "modified")


class DHRow(NamedTuple):
    """One row of a DH table: joint kind, theta and alpha (degrees), d and a (mm or names)."""

    joint: str
    theta_deg: float
    d: float | str
    a: float | str
    alpha_deg: float


def _rotation(axis: str, angle):
    return None if angle == 0 else (axis, angle)


def dh_links(rows, convention: str = "standard") -> tuple[Link, ...]:
    """The scheme's links (two per row) of a DH table in the given convention.

    >>> dh_links([("revolute", 90, "d1", 0, -90)])
    (Link(axis='z', joint=1, offset=(0, 0, 0), kind='revolute', rotation_deg=('z', 90)), \
Link(axis=None, joint=None, offset=(0, 0, 'd1'), kind='fixed', rotation_deg=('x', -90)))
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
        alpha = _rotation("x", row.alpha_deg)
        if convention == "standard":
            links.append(Link(axis, number, (0, 0, 0), row.joint, theta))
            links.append(Link(None, None, (row.a, 0, row.d), "fixed", alpha))
        else:
            links.append(Link(None, None, (row.a, 0, 0), "fixed", alpha))
            links.append(Link(axis, number, (0, 0, row.d), row.joint, theta))
    if not links:
        raise ValueError("DH table: expected at least one row, got none")
    return tuple(links)


def dh_scheme(name: str, lengths: dict, rows, convention: str = "standard") -> KinematicScheme:
    """A :class:`~course_kin.model.chain.KinematicScheme` from a DH table.

    ``lengths`` maps each length name to its nominal value (mm), in order.
    """
    return KinematicScheme(
        name=name,
        links=dh_links(rows, convention),
        lengths=tuple(lengths),
        nominal_lengths=tuple(float(v) for v in lengths.values()),
    )
