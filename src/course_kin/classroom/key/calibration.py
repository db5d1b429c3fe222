"""The answer key of notebook 10 (calibration): each helper takes the student's numbers (unused:
these exercises are the same for all) and returns the expected value, or for a "function"
exercise its trials; the registry is :data:`course_kin.classroom.key.EXERCISES`.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from course_kin.classroom.kernel import answers as checks
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

#: Notebook 10's seed: the hidden errors and the campaign of 40 poses come from it.
SEED_10 = 10


def fewest_poses(_):
    """The fewest position-only poses with more residuals than the errors positions can
    identify: the rank of a stacked Jacobian of many random poses (9: dq5 is invisible), plus
    one, over 3 residuals a pose."""
    import math

    from course_kin.analysis.calibration.rank import identifiability
    rng = np.random.default_rng(SEED_10)
    rank = identifiability(SCHEME, rng.uniform(-np.pi, np.pi, (30, 5))).rank
    return math.ceil((rank + 1) / 3)


@cache
def _campaign_10():
    """Notebook 10's campaign: the hidden errors drawn from its seed, 40 poses, 0.01 mm/deg."""
    from course_kin.analysis.calibration.design import simulate
    rng = np.random.default_rng(SEED_10)
    dq = np.deg2rad(rng.uniform(-0.5, 0.5, 5))
    dl = rng.uniform(-0.8, 0.8, 5)
    return simulate(SCHEME, dq, dl, poses=40, noise_mm=0.01, noise_deg=0.01, orientation=True,
                    seed=SEED_10)


def dl2_variant(poses: int = 20, orientation: bool = False) -> float:
    """dl2 identified from the first ``poses`` poses of notebook 10's campaign, from positions
    only or (``orientation=True``) with the orientations kept (a typical mistake)."""
    from course_kin.analysis.calibration import identify
    from course_kin.analysis.calibration.campaigns import Measurements
    part = _campaign_10().subset(slice(0, poses))
    result = identify(SCHEME, part if orientation else Measurements(part.q, part.position))
    return float(result.estimate_deg[list(result.parameters).index("dl2")])


def dl2_half(_):
    return dl2_variant()


def null_direction(nums):
    """Trials for ``null_direction(J)``: FANUC position Jacobians and random rank-deficient
    matrices; the result must be a unit vector that J sends to zero."""
    from course_kin.analysis.calibration import error_jacobian
    rng = np.random.default_rng(nums.get("trial_seed"))
    matrices = []
    for n in (4, 15):
        J = error_jacobian(SCHEME, rng.uniform(-np.pi, np.pi, (n, 5)))[:, :3]
        matrices.append(J.reshape(-1, J.shape[-1]))
    for rows, cols in ((9, 4), (20, 7)):
        A = rng.normal(size=(rows, cols))
        A[:, -1] = A[:, :-1] @ rng.normal(size=cols - 1)     # one dependent column
        matrices.append(A[:, rng.permutation(cols)])

    def verify(J):
        def check(result):
            reason = checks.close_difference(result, (J.shape[1],))
            if reason:
                return reason
            v = np.asarray(result, dtype=float)
            if abs(np.linalg.norm(v) - 1) > 1e-9:
                return f"the vector's length is {np.linalg.norm(v):.6g}, expected 1"
            moved = np.linalg.norm(J @ v) / np.linalg.norm(J, 2)
            if moved > 1e-9:
                return f"J v is not zero (|J v| / |J| = {moved:.3g})"
            return ""
        return check
    return [((J.copy(),), verify(J)) for J in matrices]
