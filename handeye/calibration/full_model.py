"""The whole measurement chain at once: its Cramér–Rao bound for X and the estimator that reaches it.

The model (the chain of :mod:`handeye.experiments.noise`, every error source a parameter): for view
i with reported pose ``T_gripper2base_i = [R_i, t_i]`` the arm really is at
``[R_i·exp([δω_i]×), t_i + δp_i]`` (δp in the base frame, δω on the gripper side), the camera sees
the board at ``T_target2cam_i = X · T_gripper2base_i,true⁻¹ · T_target2base`` and every corner is
projected with intrinsics ``κ = (fx, fy, cx, cy, k1)`` (the other distortion terms as given), plus
i.i.d. pixel noise.  The nuisance parameters have Gaussian priors (:class:`FullModelPriors`):

* δp_i ~ N(0, σ_rep² I), δω_i ~ N(0, σ_jit² I) — the arm's repeatability and orientation jitter;
* κ ~ N(κ_given, diag σ_κ²) — the intrinsics known to their calibration covariance;
* the touched board origin ``p_touched = t_target2base + δb``, δb ~ N(0, σ_touch²/n_touches I).

A σ of zero fixes its parameter (an exact arm, exact intrinsics, an exact touch).  With every
residual whitened (pixels by σ_px, each prior by its σ) the problem is one least-squares problem
r(θ), θ = (X, T_target2base, δp, δω, κ):

* :func:`crb_full_model` / :func:`full_model_crb`: the bound, the X block of (JᵀJ)⁻¹ at the truth
  (the Bayesian information of the linearised Gaussian model; with a perfect arm and exact intrinsics
  it is the pixel-only bound of :mod:`handeye.calibration.uncertainty`);
* :func:`variance_shares`: the exact split of that covariance into one term per source,
  ``(JᵀJ)⁻¹ J_sᵀ J_s (JᵀJ)⁻¹`` (the rows J_s of source s) — the error budget of the efficient
  estimator with every source present, shares summing to one;
* :func:`ba_full`: the maximum a posteriori estimate of θ — a bundle adjustment over X, the board
  pose, a 6-DOF correction of every robot pose and (optionally) the intrinsics, with the analytic
  Jacobian's sparsity used directly (each view's corners depend on 17 shared parameters and its own
  6: block normal equations, the views eliminated by the Schur complement) — for translation
  designs (with the touch) and rotation designs alike: method ``ba_full``.

X is ``T_gripper2cam`` (the paper's X; OpenCV's ``T_cam2gripper`` is its inverse); its errors are
:func:`handeye.core.metrics.x_error`'s (δθ in rad, camera frame, left-multiplied; δt in mm).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.transforms import geodesic_angle, invert_transform, skews, transform_from
from ..core.validation import Array, DegenerateMotionError, check_array, check_transform, check_transforms, check_vector
from ..world.camera import Checkerboard, PinholeCamera
from .uncertainty import XCovariance

#: The noise sources of the full model, in the order of :func:`variance_shares`.
SOURCES = ("pixel", "repeatability", "jitter", "touch", "intrinsics")
#: The intrinsics the full model can estimate, in the order of ``FullModelPriors.intrinsics_sigma``.
INTRINSICS = ("fx", "fy", "cx", "cy", "k1")
#: Pixel σ the estimator uses when the noise model says 0 (corners trusted to a thousandth of a pixel).
PIXEL_SIGMA_FLOOR_PX = 1e-3
#: Largest orientation spread (rad) of a design that counts as pure translations (as the translation estimators).
PURE_TRANSLATION_TOL_RAD = float(np.radians(0.5))


@dataclass(frozen=True)
class FullModelPriors:
    """The σ of every error source, as the full model uses them (units in the names).

    Attributes
    ----------
    pixel_sigma_px : float
        Std of each corner coordinate, px.
    repeatability_sigma_mm : float
        Prior std per axis of each view's arm position error (base frame), mm; 0 = exact.
    jitter_sigma_rad : float
        Prior std per axis of each view's arm orientation error (gripper side), rad; 0 = exact.
    touch_sigma_mm : float or None
        Std per axis of one touch of the board origin (base frame), mm; 0 = exact; None = no touch.
    n_touches : int
        Touches averaged into the touched origin (its σ is ``touch_sigma_mm / √n_touches``).
    intrinsics_sigma : tuple of 5 floats
        Prior std of (fx, fy, cx, cy, k1) around the intrinsics given (px, px, px, px, 1); 0 = exact.
    """

    pixel_sigma_px: float
    repeatability_sigma_mm: float = 0.0
    jitter_sigma_rad: float = 0.0
    touch_sigma_mm: float | None = None
    n_touches: int = 1
    intrinsics_sigma: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("pixel_sigma_px", "repeatability_sigma_mm", "jitter_sigma_rad") + (("touch_sigma_mm",) if self.touch_sigma_mm is not None else ()):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v) or v < 0:
                raise ValueError(f"`{name}`: expected a finite standard deviation ≥ 0, got {v!r}")
        if isinstance(self.n_touches, bool) or not isinstance(self.n_touches, (int, np.integer)) or self.n_touches < 1:
            raise ValueError(f"`n_touches`: expected a whole number ≥ 1, got {self.n_touches!r}")
        s = np.asarray(self.intrinsics_sigma, dtype=float)
        if s.shape != (5,) or not np.all(np.isfinite(s)) or np.any(s < 0):
            raise ValueError(f"`intrinsics_sigma`: expected 5 finite standard deviations ≥ 0 for {', '.join(INTRINSICS)}, "
                             f"got {self.intrinsics_sigma!r}")

    @property
    def touch_used(self) -> bool:
        return self.touch_sigma_mm is not None

    @classmethod
    def from_noise(cls, noise: Any, *, camera: PinholeCamera, n_touches: int = 1) -> "FullModelPriors":
        """The priors a :class:`~handeye.experiments.noise.NoiseModel` means for intrinsics `camera`.

        The noise model gives the estimators intrinsics off by ``fx·focal_error``, ``fy·focal_error``,
        ``principal_point_error_px`` on cx and cy and ``k1_error`` on k1; those magnitudes are read as
        one σ of the calibration, independent per parameter.  ``n_touches = 0`` means no touch.
        """
        return cls(pixel_sigma_px=float(noise.pixel_sigma_px), repeatability_sigma_mm=float(noise.repeatability_sigma_mm),
                   jitter_sigma_rad=float(noise.jitter_sigma_rad),
                   touch_sigma_mm=float(noise.touch_sigma_mm) if n_touches else None, n_touches=max(int(n_touches), 1),
                   intrinsics_sigma=tuple(float(x) for x in noise.intrinsics_sigma(camera)))


def is_pure_translation(Ts_gripper2base: ArrayLike) -> bool:
    """Whether every pose has the orientation of the first (within :data:`PURE_TRANSLATION_TOL_RAD`)."""
    Ts = np.asarray(Ts_gripper2base, dtype=float)
    return all(geodesic_angle(Ts[0, :3, :3], T[:3, :3]) <= PURE_TRANSLATION_TOL_RAD for T in Ts[1:])


def default_touches(Ts_gripper2base: ArrayLike) -> int:
    """The touches a design brings: 1 for pure translations (the paper's protocol), 0 for rotation designs."""
    return 1 if is_pure_translation(Ts_gripper2base) else 0


@dataclass(frozen=True)
class ParameterGroup:
    """One named group of the full model's parameters.

    Attributes
    ----------
    name : str
        How the layout and its callers address the group.
    size : int
        Its numbers (per view for a per-view group).
    per_view : bool
        One copy per view (the view's own parameters) instead of one shared by every view.
    source : str or None
        The noise source (:data:`SOURCES`) whose unit Gaussian prior the group carries (its numbers are
        whitened: the correction is σ·z); None for the parameters without a prior (X, the board).
    """

    name: str
    size: int
    per_view: bool = False
    source: str | None = None


#: The full vector θ's groups, in its order: X (rad: R_X = exp(δθ_X)·R_X0; mm), the board pose B = ``T_target2base``
#: (the same), each view's whitened position and orientation corrections z_p, z_ω (all views' z_p, then all views'
#: z_ω) and the whitened intrinsics z_κ (:data:`INTRINSICS`).  Adding a parameter is one entry here (plus its
#: Jacobian columns in :meth:`_Model._blocks`).
GROUPS = (ParameterGroup("x_rotation", 3), ParameterGroup("x_translation", 3),
          ParameterGroup("board_rotation", 3), ParameterGroup("board_translation", 3),
          ParameterGroup("position", 3, per_view=True, source="repeatability"),
          ParameterGroup("orientation", 3, per_view=True, source="jitter"),
          ParameterGroup("intrinsics", len(INTRINSICS), source="intrinsics"))


@dataclass(frozen=True)
class ParameterLayout:
    """Where each named parameter group of the full model sits, in the full vector θ and in a view's block.

    Two orders: the full vector θ (:data:`GROUPS`' order, a per-view group's views one after the other) and
    a view's compact block — the shared groups (X, board, intrinsics: ``n_shared`` columns) then that view's
    own (``n_own``) — in which each view's corner residuals are differentiated (:meth:`_Model._blocks`).

    Attributes
    ----------
    n_views : int
        The views n.
    groups : tuple of ParameterGroup
        The groups, in the full vector's order.
    """

    n_views: int
    groups: tuple[ParameterGroup, ...] = GROUPS

    def __post_init__(self) -> None:
        if isinstance(self.n_views, bool) or not isinstance(self.n_views, (int, np.integer)) or self.n_views < 0:
            raise ValueError(f"`n_views`: expected a whole number ≥ 0, got {self.n_views!r}")
        names = [g.name for g in self.groups]
        if len(set(names)) != len(names):
            raise ValueError(f"`groups`: expected distinct names, got {names}")

    def group(self, name: str) -> ParameterGroup:
        for g in self.groups:
            if g.name == name:
                return g
        raise ValueError(f"`name`: expected one of {', '.join(g.name for g in self.groups)}, got {name!r}")

    def _length(self, g: ParameterGroup) -> int:
        return g.size * (self.n_views if g.per_view else 1)

    @property
    def size(self) -> int:
        """The length of θ."""
        return sum(self._length(g) for g in self.groups)

    def slice(self, name: str) -> slice:
        """The group's entries of θ (a per-view group: every view's, view by view)."""
        start = 0
        for g in self.groups:
            if g.name == name:
                return slice(start, start + self._length(g))
            start += self._length(g)
        raise ValueError(f"`name`: expected one of {', '.join(g.name for g in self.groups)}, got {name!r}")

    def span(self, first: str, last: str) -> slice:
        """The entries of θ from group `first` to group `last` inclusive (e.g. X: ``span("x_rotation", "x_translation")``)."""
        return slice(self.slice(first).start, self.slice(last).stop)

    def indices(self, name: str) -> Array:
        """The group's indices in θ: shape (size,) for a shared group, (n, size) for a per-view one (row i: view i's)."""
        g, sl = self.group(name), self.slice(name)
        idx = np.arange(sl.start, sl.stop)
        return idx.reshape(self.n_views, g.size) if g.per_view else idx

    @property
    def shared(self) -> tuple[ParameterGroup, ...]:
        return tuple(g for g in self.groups if not g.per_view)

    @property
    def own(self) -> tuple[ParameterGroup, ...]:
        return tuple(g for g in self.groups if g.per_view)

    @property
    def n_shared(self) -> int:
        """The shared parameters (≤ 17: X, the board, the intrinsics)."""
        return sum(g.size for g in self.shared)

    @property
    def n_own(self) -> int:
        """Each view's own parameters (6: δp_i, δω_i)."""
        return sum(g.size for g in self.own)

    def block_slice(self, name: str) -> slice:
        """The group's columns in a view's compact block (shared groups first, then the view's own)."""
        start = 0
        for g in self.shared + self.own:
            if g.name == name:
                return slice(start, start + g.size)
            start += g.size
        raise ValueError(f"`name`: expected one of {', '.join(g.name for g in self.groups)}, got {name!r}")

    def own_slice(self, name: str) -> slice:
        """A per-view group's entries among a view's own parameters (the block's last ``n_own`` columns)."""
        sl = self.block_slice(name)
        return slice(sl.start - self.n_shared, sl.stop - self.n_shared)

    @property
    def shared_index(self) -> Array:
        """θ's indices of the shared parameters in block order, shape (n_shared,)."""
        return np.concatenate([self.indices(g.name) for g in self.shared]).astype(int)

    @property
    def own_index(self) -> Array:
        """θ's indices of each view's own parameters in block order, shape (n, n_own)."""
        return np.hstack([self.indices(g.name) for g in self.own]).reshape(self.n_views, self.n_own).astype(int)

    @property
    def block_index(self) -> Array:
        """θ's index of every column of each view's block, shape (n, n_shared + n_own)."""
        return np.hstack([np.tile(self.shared_index, (self.n_views, 1)), self.own_index])

    @property
    def prior_index(self) -> Array:
        """θ's indices of the parameters with a unit prior (the whitened nuisances), in θ's order."""
        return np.concatenate([np.ravel(self.indices(g.name)) for g in self.groups if g.source is not None]).astype(int)

    def split(self, theta: ArrayLike) -> dict[str, Array]:
        """θ by group name: shape (size,) for a shared group, (n, size) for a per-view one (copies)."""
        th = np.asarray(theta, dtype=float)
        if th.shape != (self.size,):
            raise ValueError(f"`theta`: expected shape ({self.size},), got {th.shape}")
        return {g.name: th[self.slice(g.name)].reshape((self.n_views, g.size) if g.per_view else (g.size,)).copy() for g in self.groups}

    def join(self, parts: dict[str, ArrayLike]) -> Array:
        """θ from every group's values (the inverse of :meth:`split`)."""
        if set(parts) != {g.name for g in self.groups}:
            raise ValueError(f"`parts`: expected the groups {', '.join(g.name for g in self.groups)}, got {', '.join(parts)}")
        th = np.empty(self.size)
        for g in self.groups:
            v = np.asarray(parts[g.name], dtype=float)
            shape = (self.n_views, g.size) if g.per_view else (g.size,)
            if v.shape != shape:
                raise ValueError(f"`parts[{g.name!r}]`: expected shape {shape}, got {v.shape}")
            th[self.slice(g.name)] = v.ravel()
        return th


class ChainState(NamedTuple):
    """The chain a full parameter vector means (:meth:`_Model.poses`)."""

    T_gripper2cam: Array  #: (4, 4), X
    T_target2base: Array  #: (4, 4), the board B
    position_corrections_mm: Array  #: (n, 3), δp, base frame
    rotation_corrections_rad: Array  #: (n, 3), δω, gripper side
    intrinsics: Array  #: (5,), κ in the order of INTRINSICS


class ViewBlocks(NamedTuple):
    """Each view's whitened corner residuals and their derivatives in compact form (:meth:`_Model._blocks`)."""

    residuals: Array  #: (n, 2m), zeros where there is no data
    jacobian: Array  #: (n, 2m, n_shared + n_own), columns in :meth:`ParameterLayout.block_slice` order
    columns: Array  #: (n, n_shared + n_own), θ's index of each column (:attr:`ParameterLayout.block_index`)


class DenseNormalEquations(NamedTuple):
    """JᵀJ, Jᵀr over the free parameters and rᵀr (:meth:`_Model.normal_equations`)."""

    H: Array
    g: Array
    cost: float


@dataclass(frozen=True)
class BlockNormalEquations:
    """The normal equations in block form over the free parameters, and rᵀr (:meth:`_Model.compact_normal_equations`).

    s are the free shared parameters (k ≤ 17, block order), o each view's free own ones (l ≤ 6); views do
    not couple directly.

    Attributes
    ----------
    H_ss : ndarray, shape (k, k)
    H_so : ndarray, shape (n, k, l)
    H_oo : ndarray, shape (n, l, l)
    g_s : ndarray, shape (k,)
    g_o : ndarray, shape (n, l)
    free_shared : ndarray of bool, shape (n_shared,)
        Which shared parameters (block order) are free.
    free_own : ndarray of bool, shape (n_own,)
        Which of a view's own parameters are free (the same for every view).
    cost : float
        rᵀr of the whitened residuals.
    """

    H_ss: Array
    H_so: Array
    H_oo: Array
    g_s: Array
    g_o: Array
    free_shared: Array
    free_own: Array
    cost: float


class _Model:
    """The whitened residuals r(θ) of the full model around a linearisation point (X0, B0, κ0).

    θ (the full vector, :class:`ParameterLayout`): δθ_X (3, rad: R_X = exp(δθ_X)·R_X0), δt_X (3, mm), δθ_B (3),
    δt_B (3) of B = ``T_target2base``, z_p (3n), z_ω (3n), z_κ (5) — the nuisances whitened (δp = σ_rep·z_p, …).
    Parameters whose σ is 0 are fixed at 0; `free` selects the others.  With `lever_arms` L_i (n, 3, 3) a view's
    position correction also follows its orientation correction, δp_i = σ_rep·z_p,i + σ_jit·L_i·z_ω,i (the
    eye-to-hand carrier, :func:`ba_full`).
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
        self.kappa0 = np.array([camera.fx, camera.fy, camera.cx, camera.cy, camera.dist[0]])
        self.dist_rest = camera.dist[1:]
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

    def _chain(self, th: Array) -> dict[str, Array]:
        """The chain's intermediate quantities for every corner (shapes (n, m, ·))."""
        X, B, dp, dw, kappa = self.poses(th)
        R_true = self.R_G @ Rotation.from_rotvec(dw).as_matrix()  # where the arm really is
        R_base2grip = np.transpose(R_true, (0, 2, 1))
        q_base = self.pts @ B[:3, :3].T + B[:3, 3]  # (m, 3): the corners in the base frame
        q_grip = np.matmul(q_base[None] - (self.t_G + dp)[:, None, :], R_true)  # (n, m, 3): R_trueᵀ·(q − t_true)
        pc = q_grip @ X[:3, :3].T + X[:3, 3]
        x, y = pc[..., 0] / pc[..., 2], pc[..., 1] / pc[..., 2]
        k2, p1, p2, k3 = self.dist_rest
        r2 = x * x + y * y
        radial = 1 + kappa[4] * r2 + k2 * r2**2 + k3 * r2**3
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        uv = np.stack([kappa[0] * xd + kappa[2], kappa[1] * yd + kappa[3]], axis=-1)
        return dict(X=X, B=B, kappa=kappa, R_base2grip=R_base2grip, q_base=q_base, q_grip=q_grip, pc=pc, x=x, y=y, r2=r2,
                    radial=radial, xd=xd, yd=yd, uv=uv)

    def project(self, th: Array) -> Array:
        """Every corner of every view, shape (n, m, 2), px."""
        return self._chain(th)["uv"]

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
        c = self._chain(th)
        n, m = self.n, self.m
        k1, (k2, p1, p2, k3) = c["kappa"][4], self.dist_rest
        fx, fy = c["kappa"][0], c["kappa"][1]
        x, y, r2, rad, z = c["x"], c["y"], c["r2"], c["radial"], c["pc"][..., 2]
        D = k1 + 2 * k2 * r2 + 3 * k3 * r2**2
        dd = np.empty((n, m, 2, 2))  # d(xd, yd)/d(x, y), times the focal lengths
        dd[..., 0, 0] = rad + 2 * x * x * D + 2 * p1 * y + 6 * p2 * x
        dd[..., 0, 1] = dd[..., 1, 0] = 2 * x * y * D + 2 * p1 * x + 2 * p2 * y
        dd[..., 1, 1] = rad + 2 * y * y * D + 6 * p1 * y + 2 * p2 * x
        dd[..., 0, :] *= fx
        dd[..., 1, :] *= fy
        # A = dd · d(x, y)/d pc, written out: d(x, y)/d pc = [[1, 0, −x], [0, 1, −y]] / z
        A = np.empty((n, m, 2, 3))  # (n, m, 2, 3): whitened pixels per camera-frame point
        w = 1 / (z * self.sigma_px)
        for row in range(2):
            A[..., row, 0], A[..., row, 1] = dd[..., row, 0] * w, dd[..., row, 1] * w
            A[..., row, 2] = -(A[..., row, 0] * x + A[..., row, 1] * y)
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
        sk = self.sig_kappa / self.sigma_px
        kap = dict(zip(INTRINSICS, range(cols["intrinsics"].start, cols["intrinsics"].stop)))
        Jb[..., 0, kap["fx"]] = c["xd"] * sk[0]
        Jb[..., 1, kap["fy"]] = c["yd"] * sk[1]
        Jb[..., 0, kap["cx"]] = sk[2]
        Jb[..., 1, kap["cy"]] = sk[3]
        Jb[..., 0, kap["k1"]] = fx * x * r2 * sk[4]
        Jb[..., 1, kap["k1"]] = fy * y * r2 * sk[4]
        Jb[..., cols["position"]] = -A_base * self.priors.repeatability_sigma_mm
        Jb[..., cols["orientation"]] = np.cross(A_grip, c["q_grip"][:, :, None, :]) * self.priors.jitter_sigma_rad
        if self.L is not None:  # δp follows δω through the lever arm: ∂r/∂δp · σ_jit·L_i
            Jb[..., cols["orientation"]] -= np.matmul(A_base.reshape(n, 2 * m, 3), self.L * self.priors.jitter_sigma_rad).reshape(n, m, 2, 3)
        r = ((c["uv"] - self.obs) / self.sigma_px).reshape(n, 2 * m) * self._w if self.obs is not None else np.zeros((n, 2 * m))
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
            g_s[bt] += r_other[:3] / self.touch_sigma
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


#: Levenberg–Marquardt: stop when a step lowers the cost by less than this fraction, or after MAX_ITERATIONS.
RELATIVE_DECREASE_TOL = 1e-12
MAX_ITERATIONS = 100


@dataclass(frozen=True)
class LMResult:
    """What :func:`_levenberg_marquardt` found: the free parameters, rᵀr there, the iterations, and the block normal equations there."""

    x: Array
    cost: float
    iterations: int
    normal_equations: BlockNormalEquations


class SchurSolution(NamedTuple):
    """The solution of the block normal equations (:func:`_schur_solve`)."""

    d_shared: Array  #: (k,), δ_s
    d_own: Array  #: (n, l), δ_o
    S: Array  #: (k, k), the reduced (shared) matrix
    H_oo_inv: Array  #: (n, l, l)


class Posterior(NamedTuple):
    """H⁻¹ from the block normal equations (:func:`_posterior_from_normal_equations`)."""

    shared: Array  #: (k, k), Σ_ss
    own: Array  #: (n, l, n, l), Σ_oo


def _schur_solve(H_ss: Array, H_so: Array, H_oo: Array, g_s: Array, g_o: Array) -> SchurSolution:
    """Solve the block normal equations H·δ = −g by eliminating each view's own parameters (Schur complement).

    Returns δ_s, δ_o, the reduced (shared) matrix S and H_oo⁻¹; only k × k and l × l matrices are
    factorised (k ≤ 17, l ≤ 6), never the whole (k + n·l)².
    """
    Hoo_inv = np.linalg.inv(H_oo) if H_oo.shape[1] else H_oo
    W = H_so @ Hoo_inv  # (n, k, l)
    S = H_ss - np.einsum("nkl,nml->km", W, H_so)
    rhs = -g_s + np.einsum("nkl,nl->k", W, g_o)
    d_s = np.linalg.solve(S, rhs)
    d_o = -(Hoo_inv @ (g_o + np.transpose(H_so, (0, 2, 1)) @ d_s)[..., None])[..., 0] if H_oo.shape[1] else g_o
    return SchurSolution(d_s, d_o, S, Hoo_inv)


def _pack(model: "_Model", d_s: Array, d_o: Array, fs: Array, fo: Array) -> Array:
    """A free-parameter vector from its shared (k,) and own (n, l) parts, `fs` and `fo` their free masks."""
    lay = model.layout
    full = np.zeros(len(model.free))
    full[lay.shared_index[fs]] = d_s
    full[lay.own_index[:, fo]] = d_o
    return full[model.free]


def _levenberg_marquardt(model: "_Model", x0: Array) -> LMResult:
    """Minimise rᵀr of `model` by Levenberg–Marquardt (Marquardt's diagonal scaling) on the block normal equations.

    The sparse structure is used directly: each view's corners depend on the ≤ 17 shared
    parameters and on its own 6 (:meth:`_Model.compact_normal_equations`), so each step solves a
    ≤ 17 × 17 system after eliminating the views' 6 × 6 blocks (:func:`_schur_solve`), as in
    bundle adjustment.  Returns the (undamped) block normal equations at the minimum, for the covariance.
    """
    x = np.array(x0, dtype=float)
    cur = model.compact_normal_equations(model.full(x))
    lam = 1e-3
    it = 0
    for it in range(1, MAX_ITERATIONS + 1):
        H_ss, H_so, H_oo, cost = cur.H_ss, cur.H_so, cur.H_oo, cur.cost
        ds, do = np.maximum(np.diag(H_ss), 1e-300), np.maximum(np.diagonal(H_oo, axis1=1, axis2=2), 1e-300)
        while True:
            d_s, d_o, _, _ = _schur_solve(H_ss + lam * np.diag(ds), H_so, H_oo + lam * (do[..., None] * np.eye(H_oo.shape[1])), cur.g_s, cur.g_o)
            step = _pack(model, d_s, d_o, cur.free_shared, cur.free_own)
            new = model.compact_normal_equations(model.full(x + step))
            if new.cost <= cost or lam > 1e12:
                break
            lam *= 10.0
        if new.cost > cost:  # no step lowers the cost: at the minimum to rounding
            break
        decrease = cost - new.cost
        x, cur = x + step, new
        lam = max(lam / 10.0, 1e-12)
        scaled = max(np.max(np.abs(d_s) * np.sqrt(ds)), np.max(np.abs(d_o) * np.sqrt(do), initial=0.0))
        if decrease <= RELATIVE_DECREASE_TOL * max(cur.cost, 1e-300) or scaled < 1e-9:
            break
    return LMResult(x=x, cost=cur.cost, iterations=it, normal_equations=cur)


def _posterior_from_normal_equations(ne: BlockNormalEquations) -> Posterior:
    """Σ_ss and Σ_oo of H⁻¹ from the block normal equations: the shared block (k, k) and the own blocks (n, l, n, l).

    Σ_ss = S⁻¹ (S the Schur complement, checked for singularity), Σ_oo,ij = δ_ij H_oo,i⁻¹ + W_iᵀ Σ_ss W_j
    with W_i = H_so,i H_oo,i⁻¹.
    """
    H_so, H_oo = ne.H_so, ne.H_oo
    _, _, S, Hoo_inv = _schur_solve(ne.H_ss, H_so, H_oo, ne.g_s, ne.g_o)
    C = _inverse_information(S)
    W = H_so @ Hoo_inv
    n, l = H_oo.shape[0], H_oo.shape[1]
    C_oo = np.einsum("ikl,km,jmq->iljq", W, C, W)
    for i in range(n):
        C_oo[i, :, i, :] += Hoo_inv[i]
    return Posterior(C, C_oo)


def _truth_model(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                 T_target2base: ArrayLike, priors: FullModelPriors, information: bool = True) -> Any:
    """The model linearised at the truth and (`information`) its dense JᵀJ there (J whitened: unit-variance residuals)."""
    if not isinstance(priors, FullModelPriors):
        raise ValueError(f"`priors`: expected a FullModelPriors, got {type(priors).__name__}")
    if priors.pixel_sigma_px <= 0:
        raise ValueError(f"`priors.pixel_sigma_px`: the full-model bound needs corner noise > 0 (exact corners carry infinite "
                         f"information), got {priors.pixel_sigma_px!r}")
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=1e-5)
    X = check_transform(T_gripper2cam, "T_gripper2cam", atol=1e-5)
    B = check_transform(T_target2base, "T_target2base", atol=1e-5)
    model = _Model(board=board, camera=camera, Ts_gripper2base=Ts, X0=X, B0=B, priors=priors, p_touched=B[:3, 3], corners=None)
    return (model, model.normal_equations(np.zeros(model.n_free)).H) if information else model


def _inverse_information(H: Array) -> Array:
    """H⁻¹ of an information matrix JᵀJ, refusing a singular one (X or the board pose unobservable).

    The test is on the correlation form of H (unit diagonal): its smallest eigenvalue below 1e-12
    (a singular value of the scaled J below 1e-6 of the largest; healthy designs sit above 1e-3).
    """
    d = np.sqrt(np.maximum(np.diag(H), 1e-300))
    e = np.linalg.eigvalsh(H / np.outer(d, d))
    if e[0] < 1e-12 * e[-1]:
        raise DegenerateMotionError(
            f"the design does not determine every parameter of the full model (condition number {np.sqrt(e[-1] / max(e[0], 1e-300)):.3g}); "
            "the motions must turn the arm about two non-parallel axes, or, if they only translate, the board origin must be touched")
    return np.linalg.inv(H)


def crb_full_model(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                   T_target2base: ArrayLike, priors: FullModelPriors) -> XCovariance:
    """Cramér–Rao bound of X = ``T_gripper2cam`` under every error source of `priors` at once.

    Parameters
    ----------
    board : Checkerboard
    camera : PinholeCamera
        The true intrinsics (the prior on κ is centred on them).
    Ts_gripper2base : array_like, shape (n, 4, 4)
        The commanded poses, gripper → base, mm.
    T_gripper2cam : array_like, shape (4, 4)
        The true X, gripper → camera.
    T_target2base : array_like, shape (4, 4)
        The true board pose, board → base.
    priors : FullModelPriors
        Every source's σ; ``pixel_sigma_px`` must be > 0.

    Returns
    -------
    XCovariance
        The X block of (JᵀJ)⁻¹, J the whitened Jacobian of the full model at the truth.

    Raises
    ------
    DegenerateMotionError
        Some parameter is not determined (pure translations without a touch).
    """
    model = _truth_model(board=board, camera=camera, Ts_gripper2base=Ts_gripper2base, T_gripper2cam=T_gripper2cam,
                         T_target2base=T_target2base, priors=priors, information=False)
    C_ss = _posterior_from_normal_equations(model.compact_normal_equations(np.zeros(len(model.free)))).shared
    x = model.layout.block_slice("x_translation").stop  # X: the first shared parameters, always free
    return XCovariance(cov=C_ss[:x, :x])


def _design_priors(design: Any, noise: Any, n_touches: int | None) -> FullModelPriors:
    if n_touches is None:
        n_touches = default_touches(design.Ts_gripper2base)
    if isinstance(n_touches, bool) or not isinstance(n_touches, (int, np.integer)) or n_touches < 0:
        raise ValueError(f"`n_touches`: expected a whole number ≥ 0, got {n_touches!r}")
    return FullModelPriors.from_noise(noise, camera=design.camera, n_touches=int(n_touches))


def full_model_crb(*, design: Any, noise: Any, n_touches: int | None = None) -> XCovariance:
    """The full-model bound of a :class:`~handeye.experiments.designs.Design` under a :class:`~handeye.experiments.noise.NoiseModel`.

    `n_touches` touches of the board origin (each with the noise model's touch σ) are averaged;
    None takes the design's own: 1 for pure translations, 0 for rotation designs
    (:func:`default_touches`).  See :func:`crb_full_model`.
    """
    return crb_full_model(board=design.board, camera=design.camera, Ts_gripper2base=design.Ts_gripper2base,
                          T_gripper2cam=design.T_gripper2cam, T_target2base=design.T_target2base,
                          priors=_design_priors(design, noise, n_touches))


def variance_shares(*, design: Any, noise: Any, n_touches: int | None = None) -> dict[str, tuple[float, float]]:
    """Each source's share of the full-model variance of X: ``{source: (rotation share, translation share)}``.

    The bound's covariance is split exactly into one term per source, ``A J_sᵀ J_s A`` with
    ``A = (JᵀJ)⁻¹`` and J_s the whitened rows of source s (its corners, its prior or its touch):
    the error budget of the efficient estimator with every source present.  A share is that term's
    trace over the rotation (or translation) block divided by the bound's; the shares of
    :data:`SOURCES` sum to one, and a source the noise model does not have gets 0.
    """
    model, H = _truth_model(board=design.board, camera=design.camera, Ts_gripper2base=design.Ts_gripper2base,
                            T_gripper2cam=design.T_gripper2cam, T_target2base=design.T_target2base,
                            priors=_design_priors(design, noise, n_touches))
    x = model.layout.span("x_rotation", "x_translation").stop  # X: θ's first parameters, always free
    A = _inverse_information(H)[:x]
    total = A[:, :x]
    O = model._other_rows()[:, model.free]  # touch rows, then the priors' rows (one per free nuisance)
    rows = model.rows_by_source()
    n_pix = rows["pixel"].stop
    parts = {name: (O[sl.start - n_pix:sl.stop - n_pix].T @ O[sl.start - n_pix:sl.stop - n_pix]) for name, sl in rows.items() if name != "pixel"}
    parts["pixel"] = H - sum(parts.values())  # the corners' information J_pixᵀJ_pix
    out = {}
    for name, Hs in parts.items():
        part = A @ Hs @ A.T
        out[name] = (float(np.trace(part[:3, :3]) / np.trace(total[:3, :3])), float(np.trace(part[3:, 3:]) / np.trace(total[3:, 3:])))
    return {s: out[s] for s in SOURCES}


@dataclass(frozen=True)
class FullModelFit:
    """The result of :func:`ba_full`.

    Attributes
    ----------
    T_gripper2cam : ndarray, shape (4, 4)
        X, gripper → camera.
    T_target2base : ndarray, shape (4, 4)
        The board pose, board → base.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The corrected robot poses, gripper → base (where the fit puts the arm).
    position_corrections_mm : ndarray, shape (n, 3)
        δp per view, base frame.
    rotation_corrections_rad : ndarray, shape (n, 3)
        δω per view, gripper side (rotation vectors).
    camera : PinholeCamera
        The intrinsics after the fit (the given ones where they were held fixed).
    x_covariance : XCovariance
        The posterior covariance of X at the fit ((JᵀJ)⁻¹ of the whitened model).
    position_corrections_cov_mm2 : ndarray, shape (3n, 3n)
        The posterior covariance of the position corrections (view by view, x y z), mm².
    rotation_corrections_std_rad : ndarray, shape (n, 3)
        The posterior σ of the orientation corrections, rad.
    chi2 : float
        rᵀr of the whitened residuals at the fit (≈ the number of corner coordinates if the σ are right).
    iterations : int
        Levenberg–Marquardt iterations.
    """

    T_gripper2cam: Array
    T_target2base: Array
    Ts_gripper2base: Array
    position_corrections_mm: Array
    rotation_corrections_rad: Array
    camera: PinholeCamera
    x_covariance: XCovariance
    position_corrections_cov_mm2: Array
    rotation_corrections_std_rad: Array
    chi2: float
    iterations: int


@dataclass(frozen=True)
class _Points:
    """The target's points in the shape :class:`_Model` reads a board (``corners``, (m, 3), target frame, mm)."""

    corners: Array


def points_seen_from(object_points: list[ArrayLike], corners: list[ArrayLike]) -> tuple[Array, Array, Array]:
    """Every view's points merged into one list: ``(points (m, 3), corners (n, m, 2), seen (n, m))``.

    Views may see different subsets of the target (a partial ChArUco view): `points` is the union of
    every view's object points (a point is the same in two views when its coordinates agree to 1e-6 mm),
    `corners` each view's measurement of each point (0 where it saw none) and `seen` which it saw.

    Parameters
    ----------
    object_points : list of array_like, shape (m_i, 3)
        Each view's target points, target frame, mm.
    corners : list of array_like, shape (m_i, 2)
        Their measured images, px, in the same order.
    """
    if not isinstance(object_points, (list, tuple)) or len(object_points) != len(corners):
        raise ValueError(f"`object_points`: expected one (m_i, 3) array per view ({len(corners)}), got "
                         f"{len(object_points) if isinstance(object_points, (list, tuple)) else type(object_points).__name__}")
    key: dict[tuple, int] = {}
    per_view = []
    for i, (P, uv) in enumerate(zip(object_points, corners)):
        P = check_array(P, f"object_points[{i}]", (None, 3))
        uv = check_array(uv, f"corners[{i}]", (len(P), 2))
        idx = [key.setdefault(tuple(p), len(key)) for p in np.round(P, 6).tolist()]
        if len(set(idx)) != len(idx):
            raise ValueError(f"`object_points[{i}]`: expected distinct target points, got a point listed twice")
        per_view.append((idx, uv))
    pts = np.array(list(key), dtype=float).reshape(-1, 3)
    obs = np.zeros((len(corners), len(pts), 2))
    seen = np.zeros((len(corners), len(pts)), dtype=bool)
    for i, (idx, uv) in enumerate(per_view):
        obs[i, idx], seen[i, idx] = uv, True
    return pts, obs, seen


def ba_full(*, corners: list[ArrayLike], board: Checkerboard | None, camera: PinholeCamera, Ts_gripper2base: ArrayLike,
            priors: FullModelPriors, T_gripper2cam_init: ArrayLike, T_target2base_init: ArrayLike,
            p_base_touched: ArrayLike | None = None, estimate_intrinsics: bool = True,
            object_points: list[ArrayLike] | None = None, lever_arms: ArrayLike | None = None) -> FullModelFit:
    """The full-model bundle adjustment: X, the board pose, every robot pose's error and the intrinsics.

    Minimises the whitened residuals of the module's model — every corner of every view, the
    priors on each view's position and orientation error and on the intrinsics, and the touch —
    by Levenberg–Marquardt with the analytic Jacobian on the block normal equations (each view's
    corners depend on its own pose correction and on the 17 shared parameters only;
    :func:`_levenberg_marquardt`).  One function for translation
    designs (with the touch) and rotation designs (with or without it).

    Parameters
    ----------
    corners : list of array_like, shape (m, 2) (or (m_i, 2) with `object_points`)
        The measured corners of each view, px.
    board : Checkerboard or None
        The board whose ``corners`` every view sees, in that order; None with `object_points`.
    camera : PinholeCamera
        The intrinsics given (the centre of their prior).
    Ts_gripper2base : array_like, shape (n, 4, 4)
        The poses the controller reports, gripper → base, mm.
    priors : FullModelPriors
        Every source's σ; a touch is used if ``priors.touch_sigma_mm`` is not None and
        `p_base_touched` is given.
    T_gripper2cam_init, T_target2base_init : array_like, shape (4, 4)
        Starting values (X, gripper → camera; the board, board → base).
    p_base_touched : array_like, shape (3,), optional
        The touched board origin (mean of ``priors.n_touches`` touches), base frame, mm.
    estimate_intrinsics : bool
        False holds the intrinsics at the given ones whatever their prior.
    object_points : list of array_like, shape (m_i, 3), optional
        Each view's own target points (target frame, mm), in the order of its `corners`: views that see
        different parts of the target (partial ChArUco views, :func:`points_seen_from`).  Replaces `board`.
    lever_arms : array_like, shape (n, 3, 3), optional
        Per view, how the position correction follows the orientation correction: δp_i = σ_rep·z_p + L_i·δω_i with
        z_p ~ N(0, I) independent of δω_i.  None (eye-in-hand: the poses are the TCP's, whose position and
        orientation errors are independent) is L = 0.  Eye-to-hand the carrier is the inverted pose
        ``T_base2gripper`` (R_C, t_C); for the TCP's errors to be independent, L_i = R_C·[t_G]× with t_G the TCP's
        position (:func:`eye_to_hand_lever_arms`).

    Raises
    ------
    DegenerateMotionError
        Pure translations without a touch (the board's and the camera's positions trade off).
    ValueError
        Malformed input.
    """
    if not isinstance(priors, FullModelPriors):
        raise ValueError(f"`priors`: expected a FullModelPriors, got {type(priors).__name__}")
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=1e-5)
    if not isinstance(corners, (list, tuple)) or len(corners) != len(Ts):
        raise ValueError(f"`corners`: expected one (m, 2) array per pose ({len(Ts)}), got "
                         f"{len(corners) if isinstance(corners, (list, tuple)) else type(corners).__name__}")
    if len(Ts) < 2:
        raise DegenerateMotionError(f"`Ts_gripper2base`: expected at least 2 views, got {len(Ts)}")
    seen = None
    if object_points is not None:
        pts, obs, seen = points_seen_from(object_points, corners)
        board = _Points(pts)
    elif board is None:
        raise ValueError("`board`: expected a Checkerboard (every view sees its corners), or per-view `object_points`; got neither")
    else:
        obs = np.stack([check_array(c, f"corners[{i}]", (len(board.corners), 2)) for i, c in enumerate(corners)])
    X0 = check_transform(T_gripper2cam_init, "T_gripper2cam_init", atol=1e-5)
    B0 = check_transform(T_target2base_init, "T_target2base_init", atol=1e-5)
    touch = check_vector(p_base_touched, "p_base_touched") if (p_base_touched is not None and priors.touch_used) else None
    if touch is None:
        priors = replace(priors, touch_sigma_mm=None)
        if is_pure_translation(Ts):
            raise DegenerateMotionError("`p_base_touched`: pure translations determine R but not t without the touch of the board "
                                        "origin; give the touched origin (and its σ in the priors) or add rotations")
    if not estimate_intrinsics:
        priors = replace(priors, intrinsics_sigma=(0.0,) * 5)
    L = None if lever_arms is None else check_array(lever_arms, "lever_arms", (len(Ts), 3, 3))
    model = _Model(board=board, camera=camera, Ts_gripper2base=Ts, X0=X0, B0=B0, priors=priors, p_touched=touch, corners=obs, seen=seen,
                   lever_arms=L)
    # scipy's least_squares was measured first: its sparse path (jac_sparsity, trust region with LSMR) took 1 600–3 000
    # iterations on this badly scaled problem, its dense LM (MINPACK) 5–7 but a dense QR of (2·n·m) × (17 + 6n) per step
    res = _levenberg_marquardt(model, np.zeros(model.n_free))
    C_ss, C_oo = _posterior_from_normal_equations(res.normal_equations)
    th = model.full(res.x)
    X, B, dp, dw, kappa = model.poses(th)
    Ts_fit = Ts.copy()
    Ts_fit[:, :3, :3] = Ts[:, :3, :3] @ Rotation.from_rotvec(dw).as_matrix()
    Ts_fit[:, :3, 3] += dp
    dist = (float(kappa[4]),) + tuple(camera.dist[1:])
    cam = replace(camera, fx=float(kappa[0]), fy=float(kappa[1]), cx=float(kappa[2]), cy=float(kappa[3]), dist=dist)
    lay, n, fo = model.layout, len(Ts), np.flatnonzero(res.normal_equations.free_own)
    pos, ori = lay.own_slice("position"), lay.own_slice("orientation")
    own = np.zeros((n, lay.n_own, n, lay.n_own))
    own[np.ix_(np.arange(n), fo, np.arange(n), fo)] = C_oo
    # δp_i = M_i·(z_p,i, z_ω,i) with M_i = [σ_rep·I, σ_jit·L_i]: its covariance M_i Σ_ij M_jᵀ
    M = np.zeros((n, 3, lay.n_own))
    M[:, :, pos] = priors.repeatability_sigma_mm * np.eye(3)
    if L is not None:
        M[:, :, ori] = priors.jitter_sigma_rad * L
    cov_p = np.einsum("iab,ibjc,jdc->iajd", M, own, M).reshape(3 * n, 3 * n)
    std_w = priors.jitter_sigma_rad * np.sqrt(np.einsum("iaia->ia", own[:, ori, :, ori]))
    return FullModelFit(T_gripper2cam=transform_from(R=X[:3, :3], t=X[:3, 3]), T_target2base=transform_from(R=B[:3, :3], t=B[:3, 3]),
                        Ts_gripper2base=Ts_fit, position_corrections_mm=dp, rotation_corrections_rad=dw, camera=cam,
                        x_covariance=XCovariance(cov=C_ss[:6, :6]), position_corrections_cov_mm2=cov_p,
                        rotation_corrections_std_rad=std_w, chi2=res.cost, iterations=res.iterations)


def eye_to_hand_lever_arms(Ts_gripper2base: ArrayLike) -> Array:
    """L_i = R_C,i·[t_G,i]× for the eye-to-hand carriers ``T_base2gripper_i`` (:func:`ba_full`'s `lever_arms`).

    The carrier C = G⁻¹ corrected to ``[R_C·exp([δω]×), t_C + δp]`` moves the TCP by ``−R_Cᵀ·δp − δω × t_G`` (first
    order; t_G the TCP position in the base frame, mm): with δp = σ_rep·z + R_C·[t_G]×·δω the TCP's position error is
    ``−σ_rep·R_Cᵀ·z``, independent of the orientation error, as a data sheet's repeatability means it.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        The TCP poses, gripper → base, mm (not the carriers).
    """
    G = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=1e-5)
    return np.transpose(G[:, :3, :3], (0, 2, 1)) @ skews(G[:, :3, 3])


def board_pose_init(*, Ts_gripper2base: Array, Ts_target2cam: Array, T_gripper2cam: Array, p_base_touched: ArrayLike | None = None) -> Array:
    """A starting board pose (board → base) from X and the views: the first view's, with the touched origin if given."""
    B = Ts_gripper2base[0] @ invert_transform(T_gripper2cam, check=False) @ Ts_target2cam[0]
    B = transform_from(R=Rotation.from_matrix(B[:3, :3]).as_matrix(), t=B[:3, 3])
    if p_base_touched is not None:
        B[:3, 3] = np.asarray(p_base_touched, dtype=float)
    return B


__all__ = ["FullModelFit", "FullModelPriors", "INTRINSICS", "SOURCES", "ba_full", "board_pose_init", "crb_full_model", "eye_to_hand_lever_arms",
           "default_touches", "full_model_crb", "is_pure_translation", "points_seen_from", "variance_shares"]
