"""The measurement model of a calibration: kinematic errors, the measuring frame (base) and the
measured point's offset from the tool frame (tool); its residuals and its Jacobian, pose block by
pose block.

A tracker measures in its own frame {M} a reflector, not the tool point. The model of pose i:

.. math::

    p_i = R_B\\,(p_6(q_i + \\Delta q, l + \\Delta l) + R_6\\, u) + t_B, \\qquad
    R_i = R_B\\, R_6(q_i + \\Delta q, l + \\Delta l),

with the base ``(R_B, t_B)`` (frame {0} in {M}; the residuals are taken in the axes of {0},
which changes no length) and the tool offset ``u`` (mm, in the tool frame). The unknowns, in the
units a person reads: the kinematic errors (deg for a revolute joint, mm otherwise), then with
``base`` a translation ``base_x..base_z`` (mm, along the axes of {0}) and a turn
``base_rx..base_rz`` (deg, about the axes of {0}) applied on the right of the current base, then
with ``tool`` ``tool_x..tool_z`` (mm). Each step composes the base with its increment (a right
perturbation), so the Jacobian is exact at every linearisation point.

Layout. A campaign of a million poses is worked in blocks of :data:`BLOCK_POSES`, and inside a
block every quantity is held coordinate-major, the poses last (*planes*): a position is
``(3, N)``, a rotation ``(3, 3, N)``, the Jacobian ``(p, 3, N)``, the layout the generated code
writes. So each arithmetic step runs over N contiguous numbers, and a block's normal equations
are one matrix product. Residuals and Jacobians are kept in their units (mm, deg) and whitened
by the solver (:mod:`course_kin.analysis.calibration.solver`), so a new noise estimate never
needs the Jacobian again.
"""

from __future__ import annotations

import math

import numpy as np

#: Poses per block.
BLOCK_POSES = 65_536
DEG = math.pi / 180.0


def rotvec_planes(A, B):
    """The rotation vectors (rad, (3, N)) of ``A_i B_i^T`` for rotations held as planes
    (3, 3, N): ``vee(C - C^T) = 2 sin(t) axis`` and ``trace C = 1 + 2 cos t``, no 3 x 3 product.

    >>> from scipy.spatial.transform import Rotation
    >>> R = Rotation.from_rotvec([[0.1, -0.2, 0.3]]).as_matrix()
    >>> planes = np.moveaxis(R, 0, -1)
    >>> rotvec_planes(planes, np.moveaxis(np.eye(3)[None], 0, -1)).ravel().round(12).tolist()
    [0.1, -0.2, 0.3]
    """
    def c(i, j):                                             # (A B^T)[i, j], per pose
        return A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]

    skew_part = np.stack([c(2, 1) - c(1, 2), c(0, 2) - c(2, 0), c(1, 0) - c(0, 1)])
    cos_t = 0.5 * (c(0, 0) + c(1, 1) + c(2, 2) - 1.0)
    sin_t = 0.5 * np.sqrt(np.einsum("in,in->n", skew_part, skew_part))
    theta = np.arctan2(sin_t, cos_t)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(sin_t > 1e-12, theta / (2.0 * sin_t), 0.5 + theta**2 / 12.0)
    return skew_part * factor


def rotvec_matrix(w):
    """exp([w]x) for one rotation vector w (rad)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.asarray(w, dtype=float)).as_matrix()


def _times(R, u):
    """``R_n u`` for rotations as planes (3, 3, N) and one vector u: (3, N)."""
    return R[:, 0] * u[0] + R[:, 1] * u[1] + R[:, 2] * u[2]


class Model:
    """Residuals and Jacobian blocks of one campaign; ``state`` is the current estimate
    ``(errors in edge units, R_B, t_B, u)``."""

    def __init__(self, scheme, m, l, orientation, base, tool, noise_mm, noise_deg):  # noqa: E741
        from course_kin.analysis.calibration.rank import edge_columns
        from course_kin.numeric.pose import pose_function, trusted_pose_function

        self.scheme, self.m, self.l = scheme, m, np.asarray(l, dtype=float)
        self.fk = pose_function(scheme)
        self._fk = trusted_pose_function(scheme)
        self.orient, self.base, self.tool = bool(orientation), bool(base), bool(tool)
        self.k = scheme.n_errors
        self.scale = edge_columns(scheme)
        self.p = self.k + 6 * self.base + 3 * self.tool
        self.rows = 6 if self.orient else 3
        self.set_noise(noise_mm, noise_deg)
        self.e = np.zeros(self.k)               # kinematic errors, edge units
        self.R_B, self.t_B = np.eye(3), np.zeros(3)
        self.u = np.zeros(3)
        self.version = 0                         # counts accepted states
        # the campaign as planes, once: joints (n, N), positions (3, N), rotations (3, 3, N)
        self._q = np.ascontiguousarray(m.q.T)
        self._p = np.ascontiguousarray(m.position.T)
        self._R = (np.ascontiguousarray(np.moveaxis(m.rotation, 0, -1)) if self.orient
                   else None)

    def set_noise(self, noise_mm, noise_deg):
        self.noise_mm, self.noise_deg = float(noise_mm), float(noise_deg)

    def sample(self, index):
        """The same model on the poses ``index`` only, at the current state."""
        other = Model(self.scheme, self.m.subset(index), self.l, self.orient, self.base,
                      self.tool, self.noise_mm, self.noise_deg)
        other.accept(self.state)
        return other

    @property
    def state(self):
        return self.e, self.R_B, self.t_B, self.u

    def accept(self, state):
        self.e, self.R_B, self.t_B, self.u = state
        self.version += 1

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

    # --- one block of poses, as planes ---------------------------------------------------------
    def blocks(self):
        N = len(self.m)
        for start in range(0, N, BLOCK_POSES):
            yield slice(start, min(N, start + BLOCK_POSES))

    def frames(self, index, state):
        """The tool frames T (4, 4, N) of the poses ``index`` (a slice) at ``state``."""
        dq, dl = self._errors(state[0])
        q = self._q[:, index].T                           # (N, n), each joint contiguous
        T = self._fk(q, self.l, dq, dl)                   # a view of a (4, 4, N) buffer
        return np.moveaxis(T, (-2, -1), (0, 1))

    def residuals(self, index, state, T=None):
        """Position residuals (mm, (3, N)) and orientation residuals (deg, (3, N), or None) of
        the poses ``index``, in the axes of frame {0}."""
        _, R_B, t_B, u = state
        T = self.frames(index, state) if T is None else T
        R6 = T[:3, :3]
        p0 = T[:3, 3] + _times(R6, u) if self.tool else T[:3, 3]
        p_meas = self._p[:, index]
        if self.base:
            p_meas = R_B.T @ (p_meas - t_B[:, None])
        rw = None
        if self.orient:
            R_meas = self._R[:, :, index]
            if self.base:                                  # R_B^T R, one product for all poses
                R_meas = np.tensordot(R_B.T, R_meas, axes=(1, 0))
            rw = rotvec_planes(R6, R_meas) / DEG
        return p0 - p_meas, rw

    def jacobian(self, index, state, T, u=None):
        """The Jacobian of the residuals of the poses ``index`` w.r.t. the unknowns (edge units):
        position rows (p, 3, N) in mm per unit and orientation rows (p, 3, N) in deg per unit
        (None without orientations). ``u``: the tool offset the kinematic columns see (default
        the state's; the identifiability scan passes a generic one)."""
        from course_kin.analysis.sensitivity import trusted_error_jacobians

        e, _, _, u_state = state
        u = u_state if u is None else u
        dq, dl = self._errors(e)
        Jp, Jw = trusted_error_jacobians(self.scheme, self._q[:, index].T + dq, self.l + dl)
        Jp, Jw = np.moveaxis(Jp, 0, -1), np.moveaxis(Jw, 0, -1)       # (3, k, N) planes
        k, N = self.k, Jp.shape[-1]
        s = self.scale[:, None]
        pos = np.zeros((self.p, 3, N))
        for a in range(3):
            np.multiply(Jp[a], s, out=pos[:k, a])
        R6 = T[:3, :3]
        p0 = T[:3, 3]
        if self.tool and np.any(u):                 # d(R6 u) = dw x (R6 u)
            v = _times(R6, u)
            p0 = p0 + v
            for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
                pos[:k, a] += (Jw[b] * v[c] - Jw[c] * v[b]) * s
        rot = None
        if self.orient:
            rot = np.zeros((self.p, 3, N))
            for a in range(3):
                np.multiply(Jw[a], s / DEG, out=rot[:k, a])
        at = k
        if self.base:
            for i in range(3):
                pos[at + i, i] = 1.0
            # a right turn of the base by w (deg) moves the point in {0} by -w x p0
            c = DEG
            pos[at + 3, 1], pos[at + 3, 2] = -c * p0[2], c * p0[1]
            pos[at + 4, 0], pos[at + 4, 2] = c * p0[2], -c * p0[0]
            pos[at + 5, 0], pos[at + 5, 1] = -c * p0[1], c * p0[0]
            if self.orient:
                for i in range(3):
                    rot[at + 3 + i, i] = 1.0
            at += 6
        if self.tool:
            for b in range(3):
                pos[at + b] = R6[:, b]
        return pos, rot


def preference(model):
    """The order in which columns are kept: the base and the tool first, then the errors."""
    return list(range(model.k, model.p)) + list(range(model.k))
