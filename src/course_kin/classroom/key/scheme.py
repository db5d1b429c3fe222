"""The answer key of notebooks 03-04: the FANUC's kinematic scheme and its nominal model.

Each ``eNN_name(nums)`` takes the student's numbers and returns the expected answer; the
registry that names them is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

import numpy as np

import course_kin.classroom.key.fanuc as fanuc
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME


def _listing():
    from course_kin.teaching import paper_listing

    return paper_listing


def e03_O6(_):
    return fanuc.fk()(np.zeros(SCHEME.n_joints))[:3, 3]


def e03_parallel(_):
    return {link.joint for link in SCHEME.links if link.axis == "x"}


def e03_same(_):
    return next((i - 1, i) for i, link in enumerate(SCHEME.links, start=1)
                if link.offset == (0, 0, 0))


def e04_wrist(nums):
    return fanuc.fk(4)(np.deg2rad(nums["q_deg"]))[:3, 3]


def e04_p6(_):
    return fanuc.derive(False)[5][:3, 3].xreplace({q: 0 for q in SCHEME.q})


def e04_sin(_):
    listing = _listing()
    return {name for name in listing.NAMES if ("sin(", "s(") in listing.slips(name)}
