"""What a set of poses can tell about the errors: the analytic error Jacobian, its rank, and the
unidentifiable combinations, named.

The columns of the stacked, whitened Jacobian are taken in a fixed order of preference (the
measuring frame, then the tool offset, then the kinematic errors dq1..dqn, dl0..): a column that
the columns kept before it already explain (its part orthogonal to them below
:data:`COLUMN_RTOL` of its length) is **unidentifiable**, held at zero, and the combination it
forms with them is named, e.g. ``'0.71 dq1 - 0.71 base_rz'`` (the robot's first joint and a turn
of the measuring frame about the base's z axis move every pose alike). So the kept columns are
independent (their standard errors finite and honest) and each null direction is sparse and
readable, where the singular vectors of a many-dimensional null space would mix them.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> q = np.random.default_rng(0).uniform(-np.pi, np.pi, (20, 5))
>>> identifiability(SCHEME, q).null_space, identifiability(SCHEME, q, orientation=True).rank
(['dq5'], 10)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from course_kin._validate import real_array
from course_kin.model.scheme import check_scheme, joints_from_edge, lengths_or_nominal

#: A column shorter than this fraction of the longest is zero (the parameter moves nothing).
RANK_RTOL = 1e-8
#: A column is explained by the kept ones when its orthogonal part is below this fraction of
#: its length (exact dependencies leave about 1e-14; a weak but real effect far more).
COLUMN_RTOL = 1e-7
#: A parameter takes part in a named combination when its share there exceeds this.
NULL_SHARE = 1e-6
#: The names and units of the measuring frame's and the tool offset's parameters.
BASE_NAMES = ("base_x", "base_y", "base_z", "base_rx", "base_ry", "base_rz")
BASE_UNITS = ("mm", "mm", "mm", "deg", "deg", "deg")
TOOL_NAMES = ("tool_x", "tool_y", "tool_z")


def error_jacobian(scheme, q, l=None):  # noqa: E741
    """The (N, 6, k) Jacobian of [position (mm); rotation vector (rad)] w.r.t. the errors
    (rad, mm) at joint values ``q`` (N, n, radians) and lengths ``l`` (mm, one or one per pose).

    Rows 0-2 are ``J_p``, rows 3-5 ``J_w`` of
    :func:`course_kin.analysis.sensitivity.error_jacobians`.
    At an estimate ``(dq, dl)`` call it with ``q + dq`` and ``l + dl``.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> J = error_jacobian(SCHEME, np.zeros((1, 5)))
    >>> J.shape, float(J[0, 2, 5])                 # dl0 lifts the tool 1 mm per mm
    ((1, 6, 10), 1.0)
    """
    from course_kin.analysis.sensitivity import error_jacobians

    q = np.atleast_2d(np.asarray(q, dtype=float))
    N = q.shape[0]
    l = np.broadcast_to(lengths_or_nominal(scheme, l), (N, len(scheme.lengths)))  # noqa: E741
    Jp, Jw = error_jacobians(scheme, q, l)
    return np.concatenate([Jp, Jw], axis=-2)


def edge_columns(scheme) -> np.ndarray:
    """Per error: the factor from edge units (deg or mm per joint kind, mm) to internal ones."""
    return np.concatenate([joints_from_edge(scheme, np.ones(scheme.n_joints)),
                           np.ones(len(scheme.lengths))])


@dataclass(frozen=True)
class Identifiability:
    """What a set of poses can tell about the parameters.

    ``parameters`` (the kinematic errors, then ``base_*`` and ``tool_*`` when estimated),
    ``singular_values`` of the whitened stacked Jacobian (all p, largest first), ``rank``,
    ``identifiable`` (p booleans: the parameters the poses tell one by one), ``null_space``
    (each unidentifiable parameter's combination, named: ``'dq5'`` or
    ``'0.71 dl0 - 0.71 base_z'``), and on the identifiable columns:
    ``condition_number``, ``observability_index`` (Borm & Menq's O1: the geometric mean of the
    singular values over sqrt(number of poses)) and ``smallest_singular_value``.
    """

    parameters: tuple[str, ...]
    singular_values: np.ndarray
    rank: int
    identifiable: np.ndarray
    null_space: list[str]
    condition_number: float
    observability_index: float
    smallest_singular_value: float
    #: The parameters fitted (the kept columns); ``identifiable`` leaves out, beside the held
    #: ones, every kept parameter that takes part in a named combination (its value there is
    #: the combination's, not its own).
    fitted: np.ndarray | None = None


def name_combination(v, names) -> str:
    """``v`` (a null direction) as text: one name, or ``'0.71 dq1 - 0.71 base_rz'`` (the
    first term positive, so the text does not depend on the direction's sign).

    >>> name_combination([-1.0, 0.0, 1.0], ["dq1", "dq2", "base_rz"])
    '0.71 dq1 - 0.71 base_rz'
    """
    v = np.asarray(v, dtype=float)
    v = v / v[np.argmax(np.abs(v))]
    parts = [(c, n) for c, n in zip(v, names, strict=True) if abs(c) > NULL_SHARE]
    if len(parts) == 1:
        return parts[0][1]
    v = v / np.linalg.norm(v)
    if v[np.flatnonzero(np.abs(v) > NULL_SHARE)[0]] < 0:       # the first term positive
        v = -v
    text = ""
    for c, n in ((c, n) for c, n in zip(v, names, strict=True) if abs(c) > NULL_SHARE):
        sign = "-" if c < 0 else "+"
        text += (f"{'-' if c < 0 else ''}" if not text else f" {sign} ") + f"{abs(c):.2f} {n}"
    return text


def reduce_rows(J):
    """The R of a QR decomposition of a tall J (same J^T J, singular values and dependencies)."""
    if J.shape[0] > J.shape[1]:
        return np.linalg.qr(J, mode="r")
    return J


def select_columns(R, order):
    """Greedy independent columns of ``R`` in ``order``: (kept mask, {dependent: coefficients})."""
    p = R.shape[1]
    norms = np.linalg.norm(R, axis=0)
    longest = norms.max() if norms.size and norms.max() > 0 else 1.0
    kept: list[int] = []
    Q = np.zeros((R.shape[0], 0))
    dependent = {}
    for j in order:
        c = R[:, j]
        if norms[j] <= RANK_RTOL * longest:
            dependent[j] = np.zeros(0)
            continue
        rest = c - Q @ (Q.T @ c)
        rest = rest - Q @ (Q.T @ rest)               # twice, for orthogonality to rounding
        if np.linalg.norm(rest) <= COLUMN_RTOL * norms[j]:
            dependent[j] = np.linalg.lstsq(R[:, kept], c, rcond=None)[0]
            continue
        kept.append(j)
        Q = np.column_stack([Q, rest / np.linalg.norm(rest)])
    mask = np.zeros(p, dtype=bool)
    mask[kept] = True
    return mask, dependent, kept


def analyse(J, names, poses, order=None) -> Identifiability:
    """Identifiability from a whitened stacked Jacobian ``J`` (rows, p) of ``poses`` poses."""
    p = J.shape[1]
    R = reduce_rows(J)
    order = list(range(p)) if order is None else list(order)
    ok, dependent, kept = select_columns(R, order)
    described = []
    alone = ok.copy()
    for j in order:
        if j in dependent:
            v = np.zeros(p)
            v[j] = 1.0
            if dependent[j].size:
                v[kept[:dependent[j].size]] -= dependent[j]
            described.append(name_combination(v, names))
            alone &= ~(np.abs(v / np.abs(v).max()) > NULL_SHARE)
    s = np.zeros(p)
    sv = np.linalg.svd(R, compute_uv=False)
    s[: sv.size] = sv
    sk = np.linalg.svd(R[:, ok], compute_uv=False) if ok.any() else np.zeros(0)
    if sk.size == 0 or sk[-1] <= 0.0:
        cond, o1, smin = math.inf, 0.0, 0.0
    else:
        cond = float(sk[0] / sk[-1])
        o1 = float(np.exp(np.mean(np.log(sk))) / math.sqrt(poses))
        smin = float(sk[-1])
    return Identifiability(tuple(names), s, int(ok.sum()), alone, described, cond, o1, smin, ok)


def campaign_rows(scheme, q, l, orientation, mm_per_deg):  # noqa: E741
    """The (N, 3 or 6, k) Jacobian in edge units (mm per deg or mm; orientation rows in deg
    counted as ``mm_per_deg`` mm)."""
    J = error_jacobian(scheme, q, l) * edge_columns(scheme)
    if not orientation:
        return J[:, :3]
    return np.concatenate([J[:, :3], mm_per_deg * 180.0 / math.pi * J[:, 3:]], axis=1)


def identifiability(scheme, q, l=None, orientation=False, mm_per_deg=1.0) -> Identifiability:  # noqa: E741
    """Identifiability of the kinematic errors from poses ``q`` (N x n, radians) with positions
    measured (and orientations too if ``orientation``, one degree counted as ``mm_per_deg``
    mm), at the lengths ``l`` (mm, default nominal)."""
    check_scheme(scheme)
    q = real_array(q, (scheme.n_joints,), "q").reshape(-1, scheme.n_joints)
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    rows = campaign_rows(scheme, q, l, orientation, mm_per_deg)
    return analyse(rows.reshape(-1, rows.shape[-1]), scheme.error_names, q.shape[0])
