"""The solver of a calibration: one pass over a campaign gives its residuals, its cost and its
normal equations (or the R factor that tells identifiability); Levenberg-Marquardt steps on
them; losses for robustness; the starting measuring frame.

Residuals are whitened: position residuals (mm) over ``noise_mm``, orientation residuals (the
rotation vector of ``R_model R_measured^T``, deg) over ``noise_deg``. The normal equations are
accumulated block by block (:mod:`course_kin.analysis.calibration.model`), the position part and
the orientation part apart, so a million poses never hold a 6,000,000 x 19 Jacobian at once and
the equations for another noise are a sum of two matrices, not another pass.

A pass costs about what the model costs to evaluate (the tool frames, their Jacobian and a
matrix product per block), so the solver spends as few as it can: every trial point's pass also
gives the next equations, and the iteration stops, without a further pass, when the next step
is far inside the estimate's uncertainty.

A robust loss (soft L1, as scipy's ``least_squares``, ``rho(z) = 2 (sqrt(1 + z) - 1)``) is
applied per pose (the squared whitened residual norm of the pose over ``f_scale^2``), by
iteratively reweighted least squares: a gross error in one coordinate down-weights the whole
pose, as it should for a reflector that lost its line of sight.

>>> import numpy as np
>>> from course_kin.analysis.calibration.design import simulate
>>> from course_kin.analysis.calibration.model import Model, State
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> m = simulate(SCHEME, np.zeros(5), [0.5, 0, 0, 0, 0], poses=10, seed=0)
>>> model = Model(SCHEME, m, SCHEME.nominal_lengths, False, False, False, 1.0, 1.0)
>>> active = np.array([True] * 4 + [False] + [True] * 5)            # dq5: not from positions
>>> fit = solve(model, State.zero(model.k), active)
>>> fit.success, fit.message.startswith("converged"), round(float(fit.state.e[5]), 9)
(True, True, 0.5)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from course_kin.analysis.calibration.model import State


class SoftL1:
    """Per-pose soft-L1 weights and cost with the scale ``f_scale`` (whitened units)."""

    def __init__(self, f_scale):
        self.f = float(f_scale)

    def __call__(self, sq, index=None):
        """IRLS weights of the poses ``index`` from their squared norms ``sq``:
        rho'(z) = 1 / sqrt(1 + z), z = |r_i|^2 / f_scale^2."""
        return 1.0 / np.sqrt(1.0 + sq / self.f**2)

    def cost(self, sq):
        return float(np.sum(2.0 * self.f**2 * (np.sqrt(1.0 + sq / self.f**2) - 1.0)))


class Fixed:
    """Fixed per-pose weights (0 leaves an outlier out)."""

    def __init__(self, w):
        self.w = np.asarray(w, dtype=float)

    def __call__(self, sq, index=slice(None)):
        """The weights of the poses ``index`` (``sq``, their squared norms, unused)."""
        return self.w[index]

    def cost(self, sq):
        return float(np.sum(self.w * sq))


@dataclass
class Pass:
    """What one pass over the campaign gave, at one ``state``: the residuals in their units
    (``r_mm`` (3, N), ``r_deg`` (3, N) or None), the whitened squared norm ``sq`` and weight of
    each pose, the cost, and (when asked) the normal equations in parts (``A_mm``, ``g_mm``:
    the position rows; ``A_deg``, ``g_deg``: the orientation rows; weighted, not whitened) or
    the whitened R factor ``R`` of the whole Jacobian."""

    state: State
    loss: object
    noise: tuple
    r_mm: np.ndarray
    r_deg: np.ndarray | None
    sq: np.ndarray
    weights: np.ndarray
    cost: float
    A_mm: np.ndarray | None = None
    g_mm: np.ndarray | None = None
    A_deg: np.ndarray | None = None
    g_deg: np.ndarray | None = None
    R: np.ndarray | None = None

    def normal(self, noise_mm, noise_deg):
        """J^T W J and J^T W r, whitened by the given noise."""
        A, g = self.A_mm / noise_mm**2, self.g_mm / noise_mm**2
        if self.A_deg is not None:
            A, g = A + self.A_deg / noise_deg**2, g + self.g_deg / noise_deg**2
        return A, g

    def serves(self, model, state, loss) -> bool:
        """True when this pass holds the normal equations ``solve`` needs at ``state``."""
        return (self.state is state and self.loss is loss and self.A_mm is not None
                and self.noise == (model.noise_mm, model.noise_deg))


#: Rows of the small QR factorisations a block's Jacobian is reduced by (cache-sized).
QR_ROWS = 1024


def _reduced(J, noise):
    """The R factors (stacked) of the whitened Jacobian rows ``J / noise`` ((p, 3, N) planes),
    taken in pieces of :data:`QR_ROWS` rows: the same R^T R, the same dependencies, and each
    factorisation small enough to stay in cache (several times faster than one tall one)."""
    p = J.shape[0]
    M = J.reshape(p, -1) / noise
    rows = M.shape[1]
    whole = rows - rows % QR_ROWS
    parts = []
    if whole:
        pieces = M[:, :whole].reshape(p, -1, QR_ROWS).transpose(1, 2, 0)
        parts.append(np.linalg.qr(pieces, mode="r").reshape(-1, p))
    if whole < rows:
        parts.append(M[:, whole:].T)
    return np.concatenate(parts)


def _add_normal(parts, blocks, w):
    """Add a block's J^T W J and J^T W r (``blocks``: (J, r) for positions, then orientations)
    to ``parts``; the per-pose weights ``w`` (or None) are applied in place (the block's own)."""
    p = blocks[0][0].shape[0]
    for i, (J, r) in enumerate(blocks):
        if w is not None:
            root = np.sqrt(w)
            J *= root
            r *= root
        M = J.reshape(p, -1)
        parts[2 * i] += M @ M.T
        parts[2 * i + 1] += M @ r.reshape(-1)


def evaluate(model, state, loss=None, normal=True, scan_u=None) -> Pass:
    """One pass over the campaign at ``state``: residuals, cost, and the normal equations
    (``normal``) or, with ``scan_u`` (the tool offset the Jacobian is taken at), the R factor of
    the whitened Jacobian instead."""
    from course_kin.analysis.calibration.rank import reduce_rows

    N, p = len(model.m), model.p
    nm, nd = model.noise_mm, model.noise_deg
    r_mm = np.empty((3, N))
    r_deg = np.empty((3, N)) if model.orient else None
    sq, weights = np.empty(N), np.ones(N)
    parts = [np.zeros((p, p)) if i % 2 == 0 else np.zeros(p) for i in range(2 * model.rows // 3)]
    R = np.zeros((0, p)) if scan_u is not None else None
    for b in model.blocks():
        T = model.frames(b, state)
        rp, rw = model.residuals(b, state, T)
        r_mm[:, b] = rp
        sq[b] = np.einsum("an,an->n", rp, rp) / nm**2
        if rw is not None:
            r_deg[:, b] = rw
            sq[b] += np.einsum("an,an->n", rw, rw) / nd**2
        w = None if loss is None else loss(sq[b], b)
        if w is not None:
            weights[b] = w
        if R is not None:
            pos, rot = model.jacobian(b, state, T, scan_u)
            R = reduce_rows(np.concatenate([R, _reduced(pos, nm)]
                                           + ([_reduced(rot, nd)] if model.orient else [])))
        elif normal:
            pos, rot = model.jacobian(b, state, T)
            _add_normal(parts, ((pos, rp), (rot, rw))[: model.rows // 3], w)
    cost = float(sq.sum()) if loss is None else loss.cost(sq)
    out = Pass(state, loss, (nm, nd), r_mm, r_deg, sq, weights, cost, R=R)
    if normal and R is None:
        out.A_mm, out.g_mm = parts[0], parts[1]
        if model.orient:
            out.A_deg, out.g_deg = parts[2], parts[3]
    return out


#: The iteration cap of :func:`solve`.
ITERATIONS = 60
#: The largest change of a joint's angle error (deg) one step may make: a column that (nearly)
#: vanishes at the current state (a wrist roll seen by a point on its axis) would otherwise
#: give a step of any size; such a step is damped until it is within this.
MAX_TURN_DEG = 30.0
#: The damping of a column is at least this share of the largest column's.
SCALE_FLOOR = 1e-9
#: How a solve ends: ``status`` -> ``(success, message)``.
ENDINGS = {
    1: (True, "converged: the next step is far inside the uncertainty of the estimate"),
    2: (True, "converged: the last step changed the cost by rounding only"),
    0: (False, "not converged: the iteration cap was reached with the cost still falling"),
    -1: (False, "not converged: no step lowered the cost, however damped (the model may not "
                "describe the measurements near this estimate)"),
}


@dataclass(frozen=True)
class SolveResult:
    """How one solve ended, as scipy's ``OptimizeResult`` says it: ``success``, ``status`` (a
    key of :data:`ENDINGS`), ``message``; ``nfev``: passes over the campaign; ``nit``:
    iterations; ``cost``: the final cost (the whitened sum of squares, or the loss); ``step``:
    the length of the last step computed, in the metric of the normal equations (in standard
    deviations of the estimate when the noise is right); ``state`` and ``last`` (the pass at
    the final state, with its equations) to go on from."""

    success: bool
    status: int
    message: str
    nfev: int
    nit: int
    cost: float
    step: float
    state: State = field(repr=False)
    last: Pass = field(repr=False)


def _ended(status, nfev, nit, size, last) -> SolveResult:
    success, message = ENDINGS[status]
    return SolveResult(success, status, message, nfev, nit, last.cost, math.sqrt(size),
                       last.state, last)


def _damped_step(model, active, last, loss, lam):
    """Levenberg-Marquardt's inner loop at the pass ``last``: raise the damping ``lam`` until a
    step turns no joint by more than :data:`MAX_TURN_DEG` and lowers the cost (at most 12
    tries). Returns ``(outcome, size, trial, lam, passes)``:
    ``outcome`` is ``"negligible"`` (the step is far inside the uncertainty: not taken),
    ``"lowered"`` (``trial`` is the pass at the new state) or ``"stuck"`` (no step lowered the
    cost); ``size``: the last step's squared length in the metric of the equations."""
    residuals = max(len(model.m) * model.rows, 1)
    A, g = last.normal(model.noise_mm, model.noise_deg)
    A, g = A[np.ix_(active, active)], g[active]
    # Marquardt's scaling, floored: a column that vanishes here still gets damped
    d = np.maximum(np.diag(A), SCALE_FLOOR * max(float(np.max(np.diag(A), initial=0.0)), 1e-300))
    size, passes = math.inf, 0
    for _ in range(12):
        try:
            delta_a = -np.linalg.solve(A + lam * np.diag(d), g)
        except np.linalg.LinAlgError:
            lam *= 10
            continue
        size = float(delta_a @ A @ delta_a)
        if size < 1e-8 * last.cost / residuals:
            return "negligible", size, None, lam, passes
        delta = np.zeros(model.p)
        delta[active] = delta_a
        if np.any(np.abs(delta[model.turns]) > MAX_TURN_DEG):       # a vanishing column's step
            lam *= 10
            continue
        trial = evaluate(model, model.step(last.state, delta), loss)
        passes += 1
        if trial.cost <= last.cost * (1 + 1e-15):
            return "lowered", size, trial, max(lam / 10, 1e-12), passes
        lam *= 10
    return "stuck", size, None, lam, passes


def solve(model, state, active, loss=None, iterations=None, last=None) -> SolveResult:
    """Levenberg-Marquardt on the accumulated normal equations, from ``state``, with the
    per-pose ``loss`` (None: least squares; :class:`SoftL1`; :class:`Fixed` weights), at most
    ``iterations`` (default :data:`ITERATIONS`). ``last``: a pass at ``state`` to start from
    (used when it holds the equations for this model and loss: one pass saved). The model is
    not changed: the result holds the final state and its pass.

    Converged when the next step's squared length in the metric of the equations is below
    1e-8 of the mean squared residual (the step is then far inside the estimate's uncertainty,
    1e-4 of a standard deviation, and is not taken: the state is the one the last pass
    evaluated), or when a step taken changed the cost by rounding only."""
    iterations = ITERATIONS if iterations is None else iterations
    passes = 0
    if last is None or not last.serves(model, state, loss):
        last, passes = evaluate(model, state, loss), 1
    lam, size = 1e-6, math.nan
    for nit in range(1, iterations + 1):
        outcome, size, trial, lam, tried = _damped_step(model, active, last, loss, lam)
        passes += tried
        if outcome != "lowered":
            return _ended(1 if outcome == "negligible" else -1, passes, nit, size, last)
        flat = last.cost - trial.cost <= 1e-13 * max(last.cost, 1e-300) or size < 1e-10
        last = trial
        if flat:
            return _ended(2, passes, nit, size, last)
    return _ended(0, passes, iterations, size, last)


def register(nominal, measured):
    """The rotation and translation with ``R nominal + t ~ measured`` (point-set registration by
    scipy's ``Rotation.align_vectors``, on the centred sets)."""
    from scipy.spatial.transform import Rotation

    a, b = nominal.mean(axis=0), measured.mean(axis=0)
    if len(nominal) < 3:
        return np.eye(3), b - a
    rot, _ = Rotation.align_vectors(measured - b, nominal - a)
    R = rot.as_matrix()
    return R, b - R @ a


def scan(model, state, u=None):
    """A pass at ``state`` that also gives the whitened R factor of the Jacobian, the kinematic
    columns taken at the tool offset ``u`` (default the state's)."""
    return evaluate(model, state, normal=False,
                    scan_u=state.u if u is None else np.asarray(u, dtype=float))
