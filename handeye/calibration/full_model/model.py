"""The full model's whitened residuals r(θ) and their analytic Jacobian, view by view (:class:`_Model`).

The corners are projected by the package's one camera model (pinhole and Brown–Conrady distortion,
:func:`handeye.world.projection.projection_from_camera_points`), whose Jacobian enters by the chain rule.

References
----------
.. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 444–462, 1966.
.. [2] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...core.transforms import transform_from
from ...core.validation import Array
from ...world.camera import Checkerboard, PinholeCamera
from ...world.projection import INTRINSIC_NAMES, Intrinsics, projection_from_camera_points, vector_from_intrinsics
from .layout import INTRINSICS, BlockNormalEquations, ChainState, DenseNormalEquations, ParameterLayout, ViewBlocks
from .priors import FullModelPriors

#: Pixel σ the estimator uses when the noise model says 0 (corners trusted to a thousandth of a pixel).
PIXEL_SIGMA_FLOOR_PX = 1e-3


class _Model:
    """The whitened residuals r(θ) of the full model around a linearisation point (X0, B0, κ0).

    θ (the full vector, :class:`ParameterLayout`): δθ_X (3, rad: R_X = exp(δθ_X)·R_X0), δt_X (3, mm), δθ_B (3),
    δt_B (3) of B = ``T_target2base``, z_p (3n), z_ω (3n), z_κ (5) — the nuisances whitened (δp = σ_rep·z_p, …).
    Parameters whose σ is 0 are fixed at 0; `free` selects the others.  With `lever_arms` L_i (n, 3, 3) a view's
    position correction also follows its orientation correction, δp_i = σ_rep·z_p,i + σ_jit·L_i·z_ω,i (the
    eye-to-hand carrier, :func:`~handeye.calibration.full_model.fit.ba_full`).
    """

    def __init__(self, *, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: Array, X0: Array, B0: Array,
                 priors: FullModelPriors, p_touched: Array | None, corners: Array | None, seen: Array | None = None,
                 lever_arms: Array | None = None) -> None:
        self.n, self.m = len(Ts_gripper2base), len(board.corners)
        self.layout = ParameterLayout(self.n)
        self.pts = np.asarray(board.corners, dtype=float)
        # seen (n, m): which points each view measured (partial views); unseen points add no residual and no information
        self.seen = np.ones((self.n, self.m), dtype=bool) if seen is None else np.asarray(seen, dtype=bool)
        self._w = np.repeat(self.seen.astype(float), 2, axis=1)  # (n, 2m): 1 on a measured coordinate, 0 elsewhere
        self.R_G, self.t_G = Ts_gripper2base[:, :3, :3], Ts_gripper2base[:, :3, 3]
        self.L = None if lever_arms is None else np.asarray(lever_arms, dtype=float)
        self.R_X0, self.t_X0, self.R_B0, self.t_B0 = X0[:3, :3], X0[:3, 3], B0[:3, :3], B0[:3, 3]
        self.camera = camera
        self.intrinsics0 = vector_from_intrinsics(camera)  # (9,): every intrinsic, the estimated ones' start
        self.kappa_index = [INTRINSIC_NAMES.index(k) for k in INTRINSICS]  # where INTRINSICS sit among them
        self.kappa0 = self.intrinsics0[self.kappa_index]
        self.priors = priors
        self.sigma_px = priors.pixel_sigma_px if priors.pixel_sigma_px > 0 else PIXEL_SIGMA_FLOOR_PX
        self.sig_kappa = np.asarray(priors.intrinsics_sigma, dtype=float)
        lay = self.layout
        exact_touch = priors.touch_used and priors.touch_sigma_mm == 0
        free = np.zeros(lay.size, dtype=bool)
        free[lay.span("x_rotation", "board_rotation")] = True
        free[lay.slice("board_translation")] = not exact_touch
        free[lay.slice("position")] = priors.repeatability_sigma_mm > 0
        free[lay.slice("orientation")] = priors.jitter_sigma_rad > 0
        free[lay.slice("intrinsics")] = self.sig_kappa > 0
        self.free = free
        self.touch_rows = priors.touch_used and not exact_touch
        self.touch_sigma = priors.touch_sigma_mm / np.sqrt(priors.n_touches) if self.touch_rows else None
        self.p_touched = p_touched
        self.obs = corners
        if exact_touch:  # the touch fixes the board origin: linearise there
            self.t_B0 = np.asarray(p_touched, dtype=float)

    @property
    def n_free(self) -> int:
        return int(self.free.sum())

    def full(self, x: Array) -> Array:
        th = np.zeros(len(self.free))
        th[self.free] = x
        return th

    def poses(self, th: Array) -> ChainState:
        """X, B, δp (n, 3), δω (n, 3) and κ (5,) of a full parameter vector."""
        p = self.layout.split(th)
        X = transform_from(R=Rotation.from_rotvec(p["x_rotation"]).as_matrix() @ self.R_X0, t=self.t_X0 + p["x_translation"], check=False)
        B = transform_from(R=Rotation.from_rotvec(p["board_rotation"]).as_matrix() @ self.R_B0, t=self.t_B0 + p["board_translation"],
                           check=False)
        dp = self.priors.repeatability_sigma_mm * p["position"]
        dw = self.priors.jitter_sigma_rad * p["orientation"]
        if self.L is not None:
            dp = dp + np.einsum("nij,nj->ni", self.L, dw)
        kappa = self.kappa0 + self.sig_kappa * p["intrinsics"]
        return ChainState(X, B, dp, dw, kappa)

    def intrinsics(self, kappa: Array) -> Intrinsics:
        """Every intrinsic with the estimated ones (:data:`INTRINSICS`, values `kappa`) replaced, the others as given."""
        values = self.intrinsics0.copy()
        values[self.kappa_index] = kappa
        return Intrinsics.from_vector(values)

    def _chain(self, th: Array, *, jacobian: bool = False) -> dict[str, Array]:
        """The chain's intermediate quantities for every corner (shapes (n, m, ·)), and their projection (:class:`~handeye.world.projection.Projection`)."""
        X, B, dp, dw, kappa = self.poses(th)
        R_true = self.R_G @ Rotation.from_rotvec(dw).as_matrix()  # where the arm really is
        R_base2grip = np.transpose(R_true, (0, 2, 1))
        q_base = self.pts @ B[:3, :3].T + B[:3, 3]  # (m, 3): the corners in the base frame
        q_grip = np.matmul(q_base[None] - (self.t_G + dp)[:, None, :], R_true)  # (n, m, 3): R_trueᵀ·(q − t_true)
        pc = q_grip @ X[:3, :3].T + X[:3, 3]
        projection = projection_from_camera_points(pc, self.intrinsics(kappa), jacobian=jacobian, intrinsics_jacobian=jacobian)
        return dict(X=X, B=B, R_base2grip=R_base2grip, q_base=q_base, q_grip=q_grip, pc=pc, projection=projection)

    def project(self, th: Array) -> Array:
        """Every corner of every view, shape (n, m, 2), px."""
        return self._chain(th)["projection"].uv

    def rows_by_source(self) -> dict[str, slice]:
        """The residual rows of each source (empty slices for sources that are absent or exact)."""
        n_pix = 2 * self.n * self.m
        k = n_pix + (3 if self.touch_rows else 0)
        out = {"pixel": slice(0, n_pix), "touch": slice(n_pix, k)}
        for g in self.layout.groups:  # the priors' rows, in θ's order (:meth:`_other_residuals`)
            if g.source is not None:
                c = int(self.free[self.layout.slice(g.name)].sum())
                out[g.source] = slice(k, k + c)
                k += c
        return out

    def residuals(self, x: Array) -> Array:
        """The whitened residuals: corners (view by view), touch, priors (free nuisances in order)."""
        th = self.full(x)
        r = ((self.project(th) - self.obs) / self.sigma_px).reshape(self.n, 2 * self.m) * self._w
        return np.concatenate([r.ravel(), self._other_residuals(th)])

    def _other_residuals(self, th: Array) -> Array:
        """The touch's and the priors' whitened residuals."""
        touch = (self.t_B0 + th[self.layout.slice("board_translation")] - self.p_touched) / self.touch_sigma if self.touch_rows else np.zeros(0)
        z = self.layout.prior_index
        return np.concatenate([touch, th[z][self.free[z]]])

    def _blocks(self, th: Array) -> ViewBlocks:
        """Each view's corner residuals and their derivatives in compact form.

        Returns r (n, 2m) whitened residuals (zeros where there is no data), Jb (n, 2m, 23) the
        derivatives with respect to the full-vector parameters idx (n, 23): the 17 shared ones (X,
        board, intrinsics) and the view's own 6 (δp_i, δω_i), in the layout's block order.  X and the
        board are perturbed on the left of their current values, δω on the right of the reported
        orientation: exact at θ = 0 (the linearisation point); elsewhere the rotation columns drop
        the SO(3) Jacobian's O(|δθ|) term, which only the convergence rate sees.
        """
        c = self._chain(th, jacobian=True)
        n, m = self.n, self.m
        proj = c["projection"]
        A = proj.d_point / self.sigma_px  # (n, m, 2, 3): whitened pixels per camera-frame point
        A_grip = (A.reshape(-1, 3) @ c["X"][:3, :3]).reshape(n, m, 2, 3)  # per gripper-frame point
        A_base = np.matmul(A_grip.reshape(n, 2 * m, 3), c["R_base2grip"]).reshape(n, m, 2, 3)  # per base-frame point: A·R_X·R_trueᵀ
        lay = self.layout
        cols = {g.name: lay.block_slice(g.name) for g in lay.groups}
        width = lay.n_shared + lay.n_own
        Jb = np.zeros((n, m, 2, width))
        # a row vector times [v]× is the cross product a × v
        Jb[..., cols["x_rotation"]] = -np.cross(A, (c["pc"] - c["X"][:3, 3])[:, :, None, :])
        Jb[..., cols["x_translation"]] = A
        Jb[..., cols["board_rotation"]] = -np.cross(A_base, (c["q_base"] - c["B"][:3, 3])[None, :, None, :])
        Jb[..., cols["board_translation"]] = A_base
        sk = self.sig_kappa / self.sigma_px  # whitened pixels per whitened intrinsic: ∂uv/∂κ·σ_κ/σ_px
        Jb[..., cols["intrinsics"]] = proj.d_intrinsics[..., self.kappa_index] * sk
        Jb[..., cols["position"]] = -A_base * self.priors.repeatability_sigma_mm
        Jb[..., cols["orientation"]] = np.cross(A_grip, c["q_grip"][:, :, None, :]) * self.priors.jitter_sigma_rad
        if self.L is not None:  # δp follows δω through the lever arm: ∂r/∂δp · σ_jit·L_i
            Jb[..., cols["orientation"]] -= np.matmul(A_base.reshape(n, 2 * m, 3), self.L * self.priors.jitter_sigma_rad).reshape(n, m, 2, 3)
        r = ((proj.uv - self.obs) / self.sigma_px).reshape(n, 2 * m) * self._w if self.obs is not None else np.zeros((n, 2 * m))
        return ViewBlocks(r, Jb.reshape(n, 2 * m, width) * self._w[..., None], lay.block_index)

    def _other_rows(self) -> Array:
        """The derivative rows of the touch and the priors (they are linear), full columns."""
        rows = []
        if self.touch_rows:
            T = np.zeros((3, len(self.free)))
            T[:, self.layout.slice("board_translation")] = np.eye(3) / self.touch_sigma
            rows.append(T)
        z = self.layout.prior_index
        z = z[self.free[z]]
        P = np.zeros((len(z), len(self.free)))
        P[np.arange(len(z)), z] = 1.0
        rows.append(P)
        return np.vstack(rows)

    def jacobian(self, x_free: Array) -> Array:
        """The analytic Jacobian of :meth:`residuals` (free columns), dense (see :meth:`_blocks`)."""
        _, Jb, idx = self._blocks(self.full(x_free))
        n, rows = self.n, Jb.shape[1]
        J = np.zeros((n, rows, len(self.free)))
        for i in range(n):
            J[i][:, idx[i]] = Jb[i]
        return np.vstack([J.reshape(n * rows, -1), self._other_rows()])[:, self.free]

    def compact_normal_equations(self, th: Array) -> BlockNormalEquations:
        """The normal equations in block form, free parameters only, and rᵀr (:class:`BlockNormalEquations`).

        s are the free shared parameters (X, the board, the intrinsics: ≤ 17) and o each view's free own
        ones (≤ 6), in the layout's block order; views do not couple directly.
        """
        r, Jb, _ = self._blocks(th)
        lay = self.layout
        k = lay.n_shared
        JbT = np.transpose(Jb, (0, 2, 1))
        Hb = JbT @ Jb
        gb = (JbT @ r[..., None])[..., 0]
        fs = self.free[lay.shared_index]  # free shared (block order: X, board, κ)
        fo = self.free[lay.own_index[0]]  # free own (δp, δω), the same for every view
        H_ss = Hb[:, :k, :k].sum(axis=0)
        g_s = gb[:, :k].sum(axis=0)
        # the touch (board translation) and the unit priors of the whitened shared nuisances (the intrinsics)
        r_other = self._other_residuals(th)
        if self.touch_rows:
            bt = lay.block_slice("board_translation")
            H_ss[bt, bt] += np.eye(3) / self.touch_sigma**2
            g_s[bt] += r_other[:3] / self.touch_sigma  # the touch's three rows come first (:meth:`_other_residuals`)
        for g in lay.shared:
            if g.source is not None:
                cols, z = lay.block_slice(g.name), self.free[lay.slice(g.name)]
                H_ss[cols, cols] += np.diag(z.astype(float))
                g_s[cols] += th[lay.slice(g.name)] * z
        H_oo = Hb[:, k:, k:] + np.eye(lay.n_own) * fo  # unit priors on the whitened own nuisances
        g_o = gb[:, k:] + th[lay.own_index] * fo
        cost = float(r.ravel() @ r.ravel() + r_other @ r_other)
        return BlockNormalEquations(H_ss=H_ss[np.ix_(fs, fs)], H_so=Hb[:, :k, k:][:, fs][:, :, fo], H_oo=H_oo[:, fo][:, :, fo],
                                    g_s=g_s[fs], g_o=g_o[:, fo], free_shared=fs, free_own=fo, cost=cost)

    def normal_equations(self, x_free: Array) -> DenseNormalEquations:
        """(JᵀJ, Jᵀr, rᵀr) over the free parameters, from the per-view blocks (no large matrix product)."""
        th = self.full(x_free)
        r, Jb, idx = self._blocks(th)
        Hb = np.matmul(np.transpose(Jb, (0, 2, 1)), Jb)  # (n, 23, 23)
        gb = np.matmul(np.transpose(Jb, (0, 2, 1)), r[..., None])[..., 0]
        N = len(self.free)
        H = np.zeros((N, N))
        g = np.zeros(N)
        for i in range(self.n):
            H[np.ix_(idx[i], idx[i])] += Hb[i]
            g[idx[i]] += gb[i]
        O = self._other_rows()
        r_other = self._other_residuals(th)
        H += O.T @ O
        g += O.T @ r_other
        f = self.free
        return DenseNormalEquations(H[np.ix_(f, f)], g[f], float(r.ravel() @ r.ravel() + r_other @ r_other))
