"""The measurement model of a calibration and its solver: kinematic errors, the measuring frame
(base) and the measured point's offset from the tool frame (tool), fitted by Gauss-Newton.

A tracker measures in its own frame {M} a reflector, not the tool point. The model of pose i:

.. math::

    p_i = R_B\\,(p_6(q_i + \\Delta q, l + \\Delta l) + R_6\\, u) + t_B, \\qquad
    R_i = R_B\\, R_6(q_i + \\Delta q, l + \\Delta l),

with the base ``(R_B, t_B)`` (frame {0} in {M}; the residuals are taken in the axes of {0},
which changes no length) and the tool offset ``u`` (mm, in the tool
frame). The unknowns, in the units a person reads: the kinematic errors (deg for a revolute
joint, mm otherwise), then with ``base`` a translation ``base_x..base_z`` (mm, along the axes of
{0}) and a turn ``base_rx..base_rz`` (deg, about the axes of {0}) applied on the right of the
current base, then with ``tool`` ``tool_x..tool_z`` (mm). Each step composes the base with its
increment (a right perturbation), so the Jacobian is exact at every linearisation point.

Residuals are whitened: position residuals (mm) over ``noise_mm``, orientation residuals (the
rotation vector of ``R_model R_measured^T``, deg) over ``noise_deg``. The normal equations are
accumulated in blocks of poses (:data:`BLOCK_POSES`), so a million poses never hold a
6,000,000 x 19 Jacobian at once. A robust loss (soft L1, as scipy's ``least_squares``,
``rho(z) = 2 (sqrt(1 + z) - 1)``) is applied per pose (the squared whitened residual norm of the
pose over ``f_scale^2``), by iteratively reweighted least squares: a gross error in one
coordinate down-weights the whole pose, as it should for a reflector that lost its line of
sight.
"""

from __future__ import annotations

import math

import numpy as np

#: Poses per block of the accumulated normal equations.
BLOCK_POSES = 65_536
DEG = math.pi / 180.0


def small_rotvec(A, B):
    """The rotation vectors (rad) of A_i B_i^T for rotations A, B (N, 3, 3), from the rows
    alone: ``vee(C - C^T) = 2 sin(t) axis`` and ``trace C = 1 + 2 cos t`` (no 3 x 3 products,
    no checks: both are rotations here)."""
    def dot(i, j):
        return np.einsum("nk,nk->n", A[:, i], B[:, j])

    skew_part = np.stack([dot(2, 1) - dot(1, 2), dot(0, 2) - dot(2, 0),
                          dot(1, 0) - dot(0, 1)], axis=1)
    cos_t = 0.5 * (np.einsum("nij,nij->n", A, B) - 1.0)
    sin_t = 0.5 * np.linalg.norm(skew_part, axis=1)
    theta = np.arctan2(sin_t, cos_t)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(sin_t > 1e-12, theta / (2.0 * sin_t), 0.5 + theta**2 / 12.0)
    return skew_part * factor[:, None]


def skew(v):
    """[v]x for vectors v (..., 3)."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def rotvec_matrix(w):
    """exp([w]x) for one rotation vector w (rad)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.asarray(w, dtype=float)).as_matrix()


class Model:
    """Residuals and Jacobian blocks of one campaign; ``state`` holds the current estimate."""

    def __init__(self, scheme, m, l, orientation, base, tool, noise_mm, noise_deg):  # noqa: E741
        from course_kin.analysis.identifiability import edge_columns
        from course_kin.numeric.pose import pose_function

        self.scheme, self.m, self.l = scheme, m, l
        self.fk = pose_function(scheme)
        self.orient, self.base, self.tool = bool(orientation), bool(base), bool(tool)
        self.k = scheme.n_errors
        self.scale = edge_columns(scheme)
        self.p = self.k + 6 * self.base + 3 * self.tool
        self.rows = 6 if self.orient else 3
        self.set_noise(noise_mm, noise_deg)
        self.e = np.zeros(self.k)               # kinematic errors, edge units
        self.R_B, self.t_B = np.eye(3), np.zeros(3)
        self.u = np.zeros(3)
        self.last_normal = None

    def set_noise(self, noise_mm, noise_deg):
        self.noise_mm, self.noise_deg = float(noise_mm), float(noise_deg)

    # --- the model -----------------------------------------------------------------------------
    def _errors(self, e=None):
        e = self.e if e is None else e
        x = e * self.scale
        n = self.scheme.n_joints
        return x[:n], x[n:]

    def predict(self, q, e=None, R_B=None, t_B=None, u=None):
        """Predicted positions (N, 3) and rotations (N, 3, 3) in {M} at joint values q."""
        R_B = self.R_B if R_B is None else R_B
        t_B = self.t_B if t_B is None else t_B
        u = self.u if u is None else u
        dq, dl = self._errors(e)
        T = self.fk(q, self.l, dq, dl)
        p0 = T[:, :3, 3] + T[:, :3, :3] @ u
        return p0 @ R_B.T + t_B, R_B @ T[:, :3, :3]

    def _pose(self, index, state=None):
        """T (N, 4, 4) at the poses ``index``, and the measurements in frame {0}."""
        e, R_B, t_B, u = state or (self.e, self.R_B, self.t_B, self.u)
        dq, dl = self._errors(e)
        T = self.fk(self.m.q[index], self.l, dq, dl)
        identity = not self.base
        p_meas = self.m.position[index] if identity else (self.m.position[index] - t_B) @ R_B
        R_meas = None
        if self.orient:
            R_meas = self.m.rotation[index]
            if not identity:                   # R_B^T R, one BLAS product for all poses
                R_meas = np.tensordot(R_meas, R_B, axes=([1], [0])).transpose(0, 2, 1)
        return T, p_meas, R_meas, u

    def _residuals_from(self, T, p_meas, R_meas, u):
        R6 = T[:, :3, :3]
        p0 = T[:, :3, 3] + R6 @ u
        rp = (p0 - p_meas) / self.noise_mm
        if not self.orient:
            return rp, p0
        rw = small_rotvec(R6, R_meas) / DEG / self.noise_deg
        return np.concatenate([rp, rw], axis=1), p0

    def residuals(self, index, state=None):
        """Whitened residuals (N, rows) of the poses ``index`` at ``state`` (default current),
        in the axes of frame {0} (the same lengths as in {M})."""
        return self._residuals_from(*self._pose(index, state))[0]

    def jacobian_and_residuals(self, index):
        """Whitened Jacobian (N, rows, p) and residuals (N, rows) at the current estimate."""
        from course_kin.analysis.identifiability import error_jacobian

        T, p_meas, R_meas, u = self._pose(index)
        r, p0 = self._residuals_from(T, p_meas, R_meas, u)
        q = self.m.q[index]
        dq, dl = self._errors()
        J = error_jacobian(self.scheme, q + dq, self.l + dl)        # (N, 6, k), rad and mm
        N, k = len(q), self.k
        out = np.zeros((N, self.rows, self.p))
        Jp = out[:, :3, :k]
        Jp[...] = J[:, :3] * self.scale
        Jw = J[:, 3:] * self.scale
        if self.tool and np.any(u):
            v = T[:, :3, :3] @ u                                      # the offset, in {0}
            Jp += np.cross(Jw, v[:, :, None], axis=1)                 # d(R6 u) = dw x (R6 u)
        Jp /= self.noise_mm
        if self.orient:
            out[:, 3:, :k] = Jw / (DEG * self.noise_deg)
        at = k
        if self.base:
            out[:, 0, at], out[:, 1, at + 1], out[:, 2, at + 2] = (1.0 / self.noise_mm,) * 3
            S = -skew(p0) * (DEG / self.noise_mm)                      # right turn of the base
            out[:, :3, at + 3:at + 6] = S
            if self.orient:
                for i in range(3):
                    out[:, 3 + i, at + 3 + i] = 1.0 / self.noise_deg
            at += 6
        if self.tool:
            out[:, :3, at:at + 3] = T[:, :3, :3] / self.noise_mm
        return out, r

    def jacobian(self, index):
        """Whitened Jacobian (N, rows, p) of the poses ``index`` at the current estimate."""
        return self.jacobian_and_residuals(index)[0]

    def step(self, delta):
        """The state after the step ``delta`` (p,): errors and tool added, base composed."""
        k = self.k
        e = self.e + delta[:k]
        R_B, t_B, u = self.R_B, self.t_B, self.u
        at = k
        if self.base:
            t_B = t_B + R_B @ delta[at:at + 3]
            R_B = R_B @ rotvec_matrix(delta[at + 3:at + 6] * DEG)
            at += 6
        if self.tool:
            u = u + delta[at:at + 3]
        return e, R_B, t_B, u

    def accept(self, state):
        self.e, self.R_B, self.t_B, self.u = state

    # --- blocks of poses -----------------------------------------------------------------------
    def blocks(self):
        N = len(self.m)
        for start in range(0, N, BLOCK_POSES):
            yield slice(start, min(N, start + BLOCK_POSES))

    def all_residuals(self, state=None):
        return np.concatenate([self.residuals(b, state) for b in self.blocks()])

    def normal_equations(self, active, weights):
        """J^T W J and J^T W r on the active parameters (weights per pose)."""
        p = int(active.sum())
        A, g = np.zeros((p, p)), np.zeros(p)
        for b in self.blocks():
            J, r = self.jacobian_and_residuals(b)
            J = J[:, :, active]
            w = weights[b][:, None, None]
            Jw = (J * w).reshape(-1, p)
            A += Jw.T @ J.reshape(-1, p)
            g += Jw.T @ r.reshape(-1)
        return A, g


def robust_weights(pose_sq, f_scale):
    """Soft-L1 IRLS weights per pose: rho'(z) = 1 / sqrt(1 + z), z = |r_i|^2 / f_scale^2."""
    return 1.0 / np.sqrt(1.0 + pose_sq / f_scale**2)


def solve(model, active, weights_of=None, iterations=60):
    """Levenberg-Marquardt on the accumulated normal equations. ``weights_of(pose_sq)``: the
    per-pose weights from the squared whitened residual norms (None: all 1). Returns the
    number of iterations."""
    N = len(model.m)

    def cost_and_weights(state=None):
        r = model.all_residuals(state)
        sq = np.einsum("ij,ij->i", r, r)
        w = np.ones(N) if weights_of is None else weights_of(sq)
        if weights_of is None:
            return float(sq.sum()), w
        # the robust cost: sum of f^2 rho(z), for the accept test
        return float(weights_of.cost(sq)), w

    cost, w = cost_and_weights()
    lam = 1e-6
    for it in range(1, iterations + 1):
        A, g = model.normal_equations(active, w)
        model.last_normal = A, (model.noise_mm, model.noise_deg)
        d = np.diag(A).copy()
        d[d <= 0] = 1.0
        improved = converged = False
        for _ in range(12):
            try:
                delta_a = -np.linalg.solve(A + lam * np.diag(d), g)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            delta = np.zeros(model.p)
            delta[active] = delta_a
            state = model.step(delta)
            new_cost, new_w = cost_and_weights(state)
            if new_cost <= cost * (1 + 1e-15):
                model.accept(state)
                # converged: the step is far inside the estimate's uncertainty (its squared
                # Mahalanobis length; 1 would be one standard deviation) or the cost is flat
                converged = (float(delta_a @ A @ delta_a) < 1e-8 * max(cost, 1.0) / max(N, 1)
                             or cost - new_cost <= 1e-13 * max(cost, 1e-300)
                             or float(delta_a @ A @ delta_a) < 1e-10)
                cost, w = new_cost, new_w
                lam = max(lam / 10, 1e-12)
                improved = True
                break
            lam *= 10
        if not improved or converged:
            return it
    return iterations


class SoftL1:
    """Per-pose soft-L1 weights and cost with the scale ``f_scale`` (whitened units)."""

    def __init__(self, f_scale):
        self.f = float(f_scale)

    def __call__(self, sq):
        return robust_weights(sq, self.f)

    def cost(self, sq):
        return float(np.sum(2.0 * self.f**2 * (np.sqrt(1.0 + sq / self.f**2) - 1.0)))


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


def scan(model):
    """The whitened R factor of the stacked Jacobian, accumulated block by block."""
    from course_kin.analysis.identifiability import reduce_rows

    R = np.zeros((0, model.p))
    for b in model.blocks():
        J = model.jacobian(b)
        R = reduce_rows(np.concatenate([R, J.reshape(-1, model.p)]))
    return R


def preference(model):
    """The order in which columns are kept: the base and the tool first, then the errors."""
    return list(range(model.k, model.p)) + list(range(model.k))
