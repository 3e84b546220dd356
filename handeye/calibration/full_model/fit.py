"""The full-model bundle adjustment :func:`ba_full`: X, the board pose, every robot pose's error and the intrinsics.

References
----------
.. [1] B. Triggs, P. F. McLauchlan, R. I. Hartley, A. W. Fitzgibbon, "Bundle adjustment — a modern synthesis",
   LNCS 1883, 298–372, 2000.
.. [2] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164–168, 1944; D. W. Marquardt, *Journal of the SIAM*
   11(2), 431–441, 1963.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ...core.transforms import invert_transform, skews, transform_from
from ...core.validation import POSE_ATOL, Array, DegenerateMotionError, check_array, check_transform, check_transforms, check_vector
from ...world.camera import Checkerboard, PinholeCamera
from ..uncertainty import XCovariance
from .model import _Model
from .priors import FullModelPriors, is_pure_translation
from .solver import _levenberg_marquardt, _posterior_from_normal_equations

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

    Returns
    -------
    points : ndarray, shape (m, 3)
        Every point any view saw, target frame, mm (first seen first).
    corners : ndarray, shape (n, m, 2)
        Each view's image of each point, px (0 where the view did not see it).
    seen : ndarray of bool, shape (n, m)
        Which points each view saw.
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
    :func:`~handeye.calibration.levenberg_marquardt.levenberg_marquardt`).  One function for translation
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

    Returns
    -------
    FullModelFit
        X, the board pose, the corrected poses and their corrections, the intrinsics after the fit, the
        posterior covariances, χ² and the iterations.

    Raises
    ------
    DegenerateMotionError
        Pure translations without a touch (the board's and the camera's positions trade off).
    ValueError
        Malformed input.

    References
    ----------
    .. [1] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    if not isinstance(priors, FullModelPriors):
        raise ValueError(f"`priors`: expected a FullModelPriors, got {type(priors).__name__}")
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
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
    X0 = check_transform(T_gripper2cam_init, "T_gripper2cam_init", atol=POSE_ATOL)
    B0 = check_transform(T_target2base_init, "T_target2base_init", atol=POSE_ATOL)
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
    fitted = model.intrinsics(kappa)
    cam = replace(camera, fx=float(fitted.fx), fy=float(fitted.fy), cx=float(fitted.cx), cy=float(fitted.cy),
                  dist=tuple(float(d) for d in fitted.dist))
    lay, n, fo = model.layout, len(Ts), np.flatnonzero(res.normal_equations.free_own)
    x = slice(lay.block_slice("x_rotation").start, lay.block_slice("x_translation").stop)  # X: the first shared columns, always free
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
                        x_covariance=XCovariance(cov=C_ss[x, x]), position_corrections_cov_mm2=cov_p,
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

    Returns
    -------
    ndarray, shape (n, 3, 3)
        L_i, mm per rad: the carrier's position correction per orientation correction.
    """
    G = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    return np.transpose(G[:, :3, :3], (0, 2, 1)) @ skews(G[:, :3, 3])


def board_pose_init(*, Ts_gripper2base: Array, Ts_target2cam: Array, T_gripper2cam: Array, p_base_touched: ArrayLike | None = None) -> Array:
    """A starting board pose (board → base) from X and the views: the first view's, with the touched origin if given.

    Parameters
    ----------
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The robot poses, gripper → base, mm.
    Ts_target2cam : ndarray, shape (n, 4, 4)
        The board in the camera at each view (e.g. PnP), board → camera, mm.
    T_gripper2cam : ndarray, shape (4, 4)
        X, gripper → camera.
    p_base_touched : array_like, shape (3,), optional
        The touched board origin, base frame, mm; replaces the first view's translation.

    Returns
    -------
    ndarray, shape (4, 4)
        ``T_target2base``, its rotation block projected to SO(3).
    """
    B = Ts_gripper2base[0] @ invert_transform(T_gripper2cam, check=False) @ Ts_target2cam[0]
    B = transform_from(R=Rotation.from_matrix(B[:3, :3]).as_matrix(), t=B[:3, 3])
    if p_base_touched is not None:
        B[:3, 3] = np.asarray(p_base_touched, dtype=float)
    return B


__all__ = ["FullModelFit", "ba_full", "board_pose_init", "eye_to_hand_lever_arms", "points_seen_from"]
