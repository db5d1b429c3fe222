"""The typical mistakes of the course's exercises, each as the value it leads to and the words
that name it; the registry (:data:`course_kin.classroom.key.EXERCISES`) gives each exercise its
list, and the check prints those words when an answer matches one, instead of the general hint.

Each function takes the student's numbers (a dict: ``q_deg``, ``dq_deg``, ``dl_mm``) and returns
``[(value, words), ...]``. Mistakes that give the right value by chance (the paper's pose when
the student has no seed) are left out.

>>> [w for _, w in sensitivity_dq2({})][:1]
['that is in radians; the Jacobian Jp of the notebook is per degree: give degrees']
"""

from __future__ import annotations

import numpy as np

import course_kin.classroom.key.fanuc as fanuc
from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG, SCHEME

_RADIANS = "the pose function takes radians: convert your degrees with np.deg2rad"


def _is_paper(nums) -> bool:
    return tuple(nums.get("q_deg", PAPER_POSE_DEG)) == tuple(PAPER_POSE_DEG) and \
        tuple(nums.get("dq_deg", PAPER_DQ_DEG)) == tuple(PAPER_DQ_DEG)


def roty30(_):
    """01-roty30: 30 read as radians (``roty(30)``, or ``deg(30.0)`` that is not exact)."""
    from course_kin.model.rotations import roty
    return [(roty(30.0), "30 was read as radians: roty takes radians, so give it deg(30) "
                         "with an exact 30 (sp.Integer(30)), which is pi/6")]


def wrist(nums):
    """04-wrist: the paper's pose instead of the student's; degrees where radians go; the tool
    point (frame 6) instead of the wrist (frame 4)."""
    q = np.deg2rad(nums["q_deg"])
    out = [(fanuc.fk(4)(np.array(nums["q_deg"], dtype=float))[:3, 3], _RADIANS),
           (fanuc.fk(6)(q)[:3, 3], "that is the tool point O6; the wrist is the origin of "
                                   "frame 4: pose_function(SCHEME, frame=4)")]
    if not _is_paper(nums):
        out.append((fanuc.fk(4)(np.deg2rad(PAPER_POSE_DEG))[:3, 3],
                    "that is the wrist at the paper's pose; use your pose, mine['q_deg']"))
    return out


def joints_only(nums):
    """06-joints-only: the paper's numbers; degrees as radians; the length errors kept."""
    def error(q_deg, dq, dl):
        fk = fanuc.fk()
        q = np.asarray(q_deg, dtype=float)
        return float(np.linalg.norm(fk(q, dq=dq, dl=dl)[:3, 3] - fk(q)[:3, 3]))

    q_rad = np.deg2rad(nums["q_deg"])
    dq_rad = np.deg2rad(nums["dq_deg"])
    out = [(error(nums["q_deg"], np.array(nums["dq_deg"], dtype=float), np.zeros(5)),
            _RADIANS + " (the pose and the errors dq)"),
           (error(q_rad, dq_rad, np.array(nums["dl_mm"], dtype=float)),
            "that includes the length errors: pass dl = np.zeros(5) for joint errors only")]
    if not _is_paper(nums):
        out.append((error(np.deg2rad(PAPER_POSE_DEG), np.deg2rad(PAPER_DQ_DEG), np.zeros(5)),
                    "that is the paper's case; use your numbers, mine['q_deg'] and "
                    "mine['dq_deg']"))
    return out


def angle_from_file(_):
    """06-angle-from-file: the position error read instead; the angle in radians."""
    import course_kin.classroom.key.errors as errors
    angle = errors.e06_file(None)
    fk = fanuc.fk()
    q = np.deg2rad(PAPER_POSE_DEG)
    pos = float(np.linalg.norm(fk(q, dq=np.deg2rad(PAPER_DQ_DEG), dl=np.array(PAPER_DL_MM))
                               [:3, 3] - fk(q)[:3, 3]))
    return [(pos, "that is the position error (mm); the angle is under "
                  "'orientation_error_deg', then 'angle'"),
            (np.deg2rad(angle), "that is in radians; the file gives the angle in degrees")]


def sensitivity_dq2(_):
    """07-dq2-equivalent: radians; the Jacobian entry itself (mm per degree) instead of its
    inverse; the wrong sign."""
    import course_kin.classroom.key.sensitivity as sensitivity
    answer = sensitivity.e07_dq2(None)
    return [(np.deg2rad(answer), "that is in radians; the Jacobian Jp of the notebook is per "
                                 "degree: give degrees"),
            (1.0 / answer, "that is the height per degree of dq2 (mm/deg); the question asks "
                           "for the degrees that give 1 mm: its inverse"),
            (-answer, "the sign: a positive dl0 raises the tool, and so must your dq2")]


def rms_lengths(_):
    """08-rms-lengths: sigma = t (not t / sqrt(3)); the variance (no square root)."""
    t, k = 0.1, len(SCHEME.lengths)
    return [(np.sqrt(k) * t, "sigma of a uniform band +-t is t / sqrt(3), not t"),
            (k * t**2 / 3, "that is the variance: take the square root"),
            (np.sqrt(k) * t / 3, "sigma is t / sqrt(3): divide the variance t**2 by 3, not "
                                 "sigma by 3")]


def dl2_half(_):
    """10-dl2-half: the orientations kept; all 40 poses."""
    import course_kin.classroom.key.calibration as calibration
    return [(calibration.dl2_variant(orientation=True),
             "that fit kept the orientations; from positions only: "
             "Measurements(subset.q, subset.position)"),
            (calibration.dl2_variant(poses=40),
             "that is from all 40 poses; take the first 20, campaign.subset(slice(0, 20))")]
