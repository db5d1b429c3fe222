"""The first-order tolerance prediction: the pose-error covariance ``J S J^T``, without sampling.

For independent errors with standard deviations ``sigma_k`` (from the tolerance bands, see
:func:`course_kin.analysis.tolerance.standard_deviations`) the first-order pose error ``J e`` has
the
covariance ``J S J^T`` with ``S = diag(sigma^2)``, ``J`` the Jacobians of
:func:`course_kin.analysis.sensitivity.error_jacobians`. Units: radians and mm (tolerances,
Jacobians,
covariances in mm^2 and rad^2, rms and worst cases in mm and rad); ``as_dict`` is the JSON edge and
speaks degrees, as its keys say.

The model is first order: it holds while the errors are small. A prediction beyond its range is
*flagged*, not refused (the numbers are still what the linear model says, and a student may want
to see how wrong it gets): :attr:`LinearPrediction.valid` is False and
:attr:`LinearPrediction.note` says why, when a joint band exceeds :data:`MAX_JOINT_BAND` (10 deg)
or the linear worst-case position error exceeds the arm's reach (the sum of its lengths). Results
that overflow (inf or NaN) are refused (ValueError).

:func:`analyse` runs the Monte Carlo of :mod:`course_kin.analysis.tolerance` and this prediction
for the
same bands: what ``course-kin tolerance`` prints.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> # stretched out (q = 0), only q1 errs: |dp| = 595 mm * |dq1|, uniform sigma = tol / sqrt(3)
>>> tol = np.array([0.001, 0, 0, 0, 0, 0, 0, 0, 0, 0])
>>> pred = linear_prediction(SCHEME, np.zeros(5), tol)
>>> round(pred.position_rms - 0.595 / 3**0.5, 12), round(pred.position_worst, 12)
(0.0, 0.595)
>>> pred.valid, pred.note
(True, '')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from course_kin._validate import real_array
from course_kin.analysis.tolerance import (
    NORMAL_SIGMAS,
    ToleranceResult,
    checked_distribution,
    monte_carlo_arguments,
    trusted_monte_carlo,
)
from course_kin.model.scheme import KinematicScheme, check_scheme, lengths_or_nominal

#: The largest band of a revolute joint (radians, 10 deg) for which the first-order model is
#: trusted (a prismatic joint's translation is linear in its error, so it has no such limit): the
#: second-order terms are ``O(tol^2)``, about 9 % of the first-order ones at 10 deg.
MAX_JOINT_BAND = math.radians(10.0)

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class LinearPrediction:
    """The first-order prediction of the pose error for independent errors.

    ``position_covariance`` (mm^2) and ``orientation_covariance`` (rad^2) are ``J S J^T``;
    ``*_rms`` the predicted root mean square of the norms (square root of the trace, mm and rad);
    ``*_worst`` the largest linear norm over the corners of the tolerance box (the bound for the
    uniform bands; for the normal distribution the corners are the 3-sigma points). ``valid`` is
    False, and ``note`` says why, when the tolerances are beyond the first-order model's range.
    """

    position_covariance: np.ndarray
    orientation_covariance: np.ndarray
    position_rms: float
    orientation_rms: float
    position_worst: float
    orientation_worst: float
    valid: bool = True
    note: str = ""

    def as_dict(self) -> dict:
        """Plain lists and floats (JSON-ready), the orientation in degrees as the keys say."""
        return {
            "position_covariance_mm2": self.position_covariance.tolist(),
            "orientation_covariance_deg2": (self.orientation_covariance * _DEG**2).tolist(),
            "position_rms_mm": self.position_rms,
            "orientation_rms_deg": self.orientation_rms * _DEG,
            "position_worst_case_mm": self.position_worst,
            "orientation_worst_case_deg": self.orientation_worst * _DEG,
            "valid": self.valid,
            "note": self.note,
        }


def _sigmas(tol: np.ndarray, distribution: str) -> np.ndarray:
    """The standard deviations of :func:`course_kin.analysis.tolerance.standard_deviations`,
    for checked input."""
    return tol / (math.sqrt(3.0) if distribution == "uniform" else NORMAL_SIGMAS)


def _corner_worst(J: np.ndarray, tol: np.ndarray) -> float:
    """max |J v| over the corners v of the box |v_k| <= tol_k (a convex maximum), by an exact
    branch and bound instead of all 2^k corners (20 parameters: a million).

    With the generators ``g_i = tol_i J_i`` (largest first) a corner is ``sum s_i g_i``; the
    signs are fixed one generator at a time, a partial sum ``p`` keeping only while
    ``|p| + sum_rest |g_i|`` (no completion reaches further) is at least the value of a corner
    already known (:func:`_greedy_corner`), so the best corner is never dropped. ``v`` and
    ``-v`` have one norm: the first sign is +. The result is the all-corners maximum to
    rounding (1e-15 of it).

    >>> J = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    >>> round(_corner_worst(J, np.array([1.0, 2.0, 3.0])), 12) == round(float(np.hypot(3, 5)), 12)
    True
    """
    active = np.flatnonzero((tol > 0) & np.any(J != 0, axis=0))
    if active.size == 0:
        return 0.0
    G = (J[:, active] * tol[active]).T                      # (m, rows): the generators
    size = np.linalg.norm(G, axis=1)
    order = np.argsort(-size, kind="stable")
    G, size = G[order], size[order]
    if not np.all(np.isfinite(size)):
        return math.inf                                     # an overflow, refused by the caller
    rest = np.concatenate([np.cumsum(size[::-1])[::-1], [0.0]])    # rest[i] = sum_{j>=i} |g_j|
    known = _greedy_corner(G)
    keep = known * (1.0 - 1e-9)                             # margin for the bounds' rounding
    partial = G[:1].copy()
    for i in range(1, len(G)):
        partial = np.concatenate([partial + G[i], partial - G[i]])
        partial = partial[np.linalg.norm(partial, axis=1) + rest[i + 1] >= keep]
    return float(max(np.max(np.linalg.norm(partial, axis=1)), known))


def _greedy_corner(G: np.ndarray) -> float:
    """The largest |sum s_i g_i| of corners reached by the ascent ``s <- sign(G (G^T s))``
    (each step does not decrease the norm) from every generator's own direction: a corner's
    value, the lower bound of :func:`_corner_worst`."""
    signs = np.where(G @ G.T >= 0.0, 1.0, -1.0)             # row j: the signs toward g_j
    for _ in range(len(G) + 1):
        turned = np.where((signs @ G) @ G.T >= 0.0, 1.0, -1.0)
        if np.array_equal(turned, signs):
            break
        signs = turned
    return float(np.max(np.linalg.norm(signs @ G, axis=1)))


def _range_note(scheme: KinematicScheme, tol: np.ndarray, l: np.ndarray,  # noqa: E741
                position_worst: float) -> str:
    notes = []
    # Only turning joints bend the model: a prismatic joint enters the pose linearly.
    joint = tol[: scheme.n_joints][~np.array(scheme.prismatic, dtype=bool)]
    if np.any(joint > MAX_JOINT_BAND):
        notes.append(f"joint tolerance up to {math.degrees(joint.max()):.3g} deg exceeds "
                     f"{math.degrees(MAX_JOINT_BAND):g} deg")
    reach = float(np.sum(np.abs(l)))
    if position_worst > reach:
        notes.append(f"linear worst case {position_worst:.3g} mm exceeds the arm's reach "
                     f"{reach:g} mm")
    if not notes:
        return ""
    return "beyond the first-order model's range: " + "; ".join(notes)


def linear_prediction(scheme: KinematicScheme, q, tol, distribution: str = "uniform",
                      l=None) -> LinearPrediction:  # noqa: E741
    """First-order covariance ``J S J^T`` of the pose error at joint values ``q`` (radians).

    ``tol`` in Jacobian order, radians and mm (see
    :func:`course_kin.analysis.tolerance.tolerances`);
    ``S = diag(sigma^2)`` with the sigmas of
    :func:`course_kin.analysis.tolerance.standard_deviations`.
    Flags (``valid``, ``note``) tolerances beyond the model's range; refuses an overflow.
    """
    return trusted_linear_prediction(*_checked(scheme, q, l, tol, distribution))


def _checked(scheme, q, l, tol, distribution) -> tuple:  # noqa: E741
    """``(scheme, q, l, tol, distribution)`` checked once (one pose, float64 arrays)."""
    check_scheme(scheme)
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    q = real_array(q, (scheme.n_joints,), "q")
    if q.ndim != 1 or l.ndim != 1:
        raise ValueError("q: expected one pose of shape (n,), got a batch")
    tol = real_array(tol, (scheme.n_errors,), "tol")
    if tol.ndim != 1 or np.any(tol < 0):
        raise ValueError(f"tol: expected {scheme.n_errors} non-negative tolerances, got {tol}")
    return scheme, q, l, tol, checked_distribution(distribution)


def trusted_linear_prediction(scheme: KinematicScheme, q: np.ndarray, l: np.ndarray,  # noqa: E741
                              tol: np.ndarray, distribution: str) -> LinearPrediction:
    """:func:`linear_prediction` for callers that checked every argument (one pose ``q`` (n,),
    ``l`` (m,), ``tol`` (k,), float64, radians and mm): nothing is checked again."""
    from course_kin.numeric.error_jacobians import trusted_error_jacobians

    Jp, Jw = trusted_error_jacobians(scheme, q, l)
    with np.errstate(all="ignore"):
        var = _sigmas(tol, distribution) ** 2
        Cp = (Jp * var) @ Jp.T
        Cw = (Jw * var) @ Jw.T
        values = dict(
            position_covariance=Cp,
            orientation_covariance=Cw,
            position_rms=float(np.sqrt(np.trace(Cp))),
            orientation_rms=float(np.sqrt(np.trace(Cw))),
            position_worst=_corner_worst(Jp, tol),
            orientation_worst=_corner_worst(Jw, tol),
        )
    bad = [k for k, v in values.items() if not np.all(np.isfinite(v))]
    if bad:
        raise ValueError(f"linear_prediction: expected finite results, got inf or NaN in "
                         f"{', '.join(bad)} (the tolerances are far too large)")
    note = _range_note(scheme, tol, l, values["position_worst"])
    return LinearPrediction(**values, valid=not note, note=note)


def tightening_gains(scheme: KinematicScheme, q, tol, distribution: str = "uniform",
                     l=None, factor: float = 0.5) -> list[dict]:  # noqa: E741
    """Which tolerance to tighten first: the linear RMS position (mm) and orientation (rad)
    errors when each band alone is multiplied by ``factor``, best (lowest position RMS) first.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> from course_kin.analysis.tolerance import tolerances
    >>> # stretched out, equal bands: halving dq1 (595 mm lever, the longest) gains most
    >>> tol = tolerances(SCHEME, 0.001, 0.0)
    >>> tightening_gains(SCHEME, np.zeros(5), tol)[0]["name"]
    'dq1'
    """
    from course_kin.analysis.sensitivity import parameter_names

    scheme, q, l, tol, distribution = _checked(scheme, q, l, tol, distribution)  # noqa: E741
    rows = []
    for k, name in enumerate(parameter_names(scheme)):
        t = tol.copy()
        t[k] *= factor
        pred = trusted_linear_prediction(scheme, q, l, t, distribution)
        rows.append({"name": name, "position_rms": pred.position_rms,
                     "orientation_rms": pred.orientation_rms})
    return sorted(rows, key=lambda r: (round(r["position_rms"], 12), r["orientation_rms"]))


@dataclass(frozen=True)
class ToleranceAnalysis:
    """The Monte Carlo (:class:`course_kin.analysis.tolerance.ToleranceResult`) and the first-order
    prediction (:class:`LinearPrediction`) for the same bands."""

    monte_carlo: ToleranceResult
    linear: LinearPrediction

    def as_dict(self) -> dict:
        """The JSON of ``course-kin tolerance``: the Monte Carlo summary (mm, deg) and the
        ``linear_prediction``."""
        return {**self.monte_carlo.as_dict(), "linear_prediction": self.linear.as_dict()}


def analyse(scheme: KinematicScheme, q, tol_dq, tol_dl, *, l=None,  # noqa: E741
            samples: int = 100_000, seed: int | None = 0, distribution: str = "uniform",
            chunk_size: int | None = None) -> ToleranceAnalysis:
    """:func:`course_kin.analysis.tolerance.monte_carlo` and :func:`linear_prediction` for the same
    bands
    (``tol_dq`` in radians, ``tol_dl`` in mm; the other arguments as for ``monte_carlo``)."""
    extra = () if chunk_size is None else (chunk_size,)
    arguments = monte_carlo_arguments(scheme, q, tol_dq, tol_dl, l, samples, seed, distribution,
                                      *extra)      # checked once, for both
    result = trusted_monte_carlo(*arguments)
    scheme, q, l = arguments[:3]  # noqa: E741
    linear = trusted_linear_prediction(scheme, q, l, result.tolerances, result.distribution)
    return ToleranceAnalysis(monte_carlo=result, linear=linear)
