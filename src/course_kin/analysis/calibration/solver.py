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
>>> from course_kin.analysis.calibration.model import Model
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> m = simulate(SCHEME, np.zeros(5), [0.5, 0, 0, 0, 0], poses=10, seed=0)
>>> model = Model(SCHEME, m, SCHEME.nominal_lengths, False, False, False, 1.0, 1.0)
>>> active = np.array([True] * 4 + [False] + [True] * 5)            # dq5: not from positions
>>> solve(model, active) > 0, round(float(model.e[5]), 9)
(True, 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
    """What one pass over the campaign gave, at one state: the residuals in their units
    (``r_mm`` (3, N), ``r_deg`` (3, N) or None), the whitened squared norm ``sq`` and weight of
    each pose, the cost, and (when asked) the normal equations in parts (``A_mm``, ``g_mm``:
    the position rows; ``A_deg``, ``g_deg``: the orientation rows; weighted, not whitened) or
    the whitened R factor ``R`` of the whole Jacobian."""

    version: int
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


def evaluate(model, state=None, loss=None, normal=True, scan_u=None) -> Pass:
    """One pass over the campaign at ``state`` (default the current one): residuals, cost,
    and the normal equations (``normal``) or, with ``scan_u`` (the tool offset the Jacobian is
    taken at), the R factor of the whitened Jacobian instead."""
    from course_kin.analysis.calibration.rank import reduce_rows

    state = model.state if state is None else state
    N, p = len(model.m), model.p
    nm, nd = model.noise_mm, model.noise_deg
    r_mm = np.empty((3, N))
    r_deg = np.empty((3, N)) if model.orient else None
    sq = np.empty(N)
    weights = np.ones(N)
    parts = ([np.zeros((p, p)) if i % 2 == 0 else np.zeros(p)
              for i in range(4 if model.orient else 2)] if normal else None)
    R = np.zeros((0, p)) if scan_u is not None else None
    for b in model.blocks():
        T = model.frames(b, state)
        rp, rw = model.residuals(b, state, T)
        r_mm[:, b] = rp
        s = np.einsum("an,an->n", rp, rp) / nm**2
        if rw is not None:
            r_deg[:, b] = rw
            s += np.einsum("an,an->n", rw, rw) / nd**2
        sq[b] = s
        w = None if loss is None else loss(s, b)
        if w is not None:
            weights[b] = w
        if not (normal or R is not None):
            continue
        pos, rot = model.jacobian(b, state, T, scan_u)
        if R is not None:
            R = reduce_rows(np.concatenate([R, _reduced(pos, nm)]
                                           + ([_reduced(rot, nd)] if model.orient else [])))
            continue
        for i, (J, r) in enumerate(((pos, rp), (rot, rw))[: 2 if model.orient else 1]):
            if w is not None:                      # in place: both are this block's own
                root = np.sqrt(w)
                J *= root
                r *= root
            M = J.reshape(p, -1)
            parts[2 * i] += M @ M.T
            parts[2 * i + 1] += M @ r.reshape(-1)
    cost = float(sq.sum()) if loss is None else loss.cost(sq)
    out = Pass(model.version, loss, (nm, nd), r_mm, r_deg, sq, weights, cost, R=R)
    if normal:
        out.A_mm, out.g_mm = parts[0], parts[1]
        if model.orient:
            out.A_deg, out.g_deg = parts[2], parts[3]
    return out


def solve(model, active, loss=None, iterations=60) -> int:
    """Levenberg-Marquardt on the accumulated normal equations, from the current state, with
    the per-pose ``loss`` (None: least squares; :class:`SoftL1`; :class:`Fixed` weights).
    Leaves the last pass in ``model.last`` (at the final state). Returns the passes made.

    Converged when the next step's squared length in the metric of the equations is below
    1e-8 of the mean squared residual (the step is then far inside the estimate's uncertainty,
    1e-4 of a standard deviation, and is not taken: the state is the one the last pass
    evaluated), or when a step taken changed the cost by rounding only."""
    residuals = max(len(model.m) * model.rows, 1)
    noise = (model.noise_mm, model.noise_deg)
    last = getattr(model, "last", None)
    if (last is None or last.version != model.version or last.loss is not loss
            or last.noise != noise or last.A_mm is None):
        last = evaluate(model, loss=loss)
    passes = 1
    lam = 1e-6
    for _ in range(iterations):
        A, g = last.normal(*noise)
        A, g = A[np.ix_(active, active)], g[active]
        d = np.diag(A).copy()
        d[d <= 0] = 1.0
        improved = False
        for _ in range(12):
            try:
                delta_a = -np.linalg.solve(A + lam * np.diag(d), g)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            size = float(delta_a @ A @ delta_a)
            if size < 1e-8 * last.cost / residuals:        # negligible: not even taken
                model.last = last
                return passes
            delta = np.zeros(model.p)
            delta[active] = delta_a
            state = model.step(delta)
            trial = evaluate(model, state, loss)
            passes += 1
            if trial.cost <= last.cost * (1 + 1e-15):
                done = (last.cost - trial.cost <= 1e-13 * max(last.cost, 1e-300)
                        or size < 1e-10)                  # flat, or at rounding: taken
                model.accept(state)
                trial.version = model.version
                last = trial
                lam = max(lam / 10, 1e-12)
                improved = True
                break
            lam *= 10
        if not improved or done:
            break
    model.last = last
    return passes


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


def scan(model, u=None):
    """A pass at the current state that also gives the whitened R factor of the Jacobian, the
    kinematic columns taken at the tool offset ``u`` (default the state's)."""
    return evaluate(model, normal=False, scan_u=model.u if u is None else np.asarray(u, float))
