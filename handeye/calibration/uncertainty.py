"""Uncertainty of X = ``T_gripper2cam``: Cramér–Rao bounds and first-order propagation.

* :func:`crb_translation_design`, :func:`crb_rotation_design`: σ²(JᵀJ)⁻¹ of the reprojection models
  of :func:`~handeye.calibration.estimators.ba_translation` and
  :func:`~handeye.calibration.estimators.ba_reprojection` at the truth — the Cramér–Rao bound under
  i.i.d. pixel noise, J the Jacobian of the projected corners with respect to the parameters;
* :func:`propagated_covariance`: first-order covariance of any estimator, by finite differences;
* :func:`covariance_of_inverse`: a transform's error covariance carried to its inverse's.

These bounds assume a perfect arm and exact intrinsics; the bound under every source of the
noise model at once (arm position and orientation errors, the touch, the intrinsics) is
:func:`handeye.calibration.full_model.full_model_crb`, which reduces to these without them.

Errors are :func:`handeye.core.metrics.x_error`'s (δθ in rad, camera frame; δt in mm).

References
----------
.. [1] H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946 (§32.3).
.. [2] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical parameters",
   *Bulletin of the Calcutta Mathematical Society* 37, 81–91, 1945.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core.metrics import target2cam_from_poses, x_error
from ..core.numerics import jacobian_from_differences
from ..core.transforms import invert_transform, matrix_from_rotvec, rotvec_from_matrix, skew, transform_from
from ..core.validation import POSE_ATOL, Array, DegenerateMotionError, check_array, check_rotation, check_transform, check_transforms, check_vector
from ..world.camera import Checkerboard, PinholeCamera
from .estimators import _rotation_model, _translation_model, gripper_shifts, project

@dataclass(frozen=True)
class XCovariance:
    """First-order covariance of X = ``T_gripper2cam``: rows/cols (δθ in rad, left-multiplied; δt in mm).

    ``rotation_std_deg`` = √tr Σ_θ (the RMS rotation error, degrees); ``translation_std_mm`` = √tr Σ_t.
    """

    cov: Array

    @property
    def rotation_std_deg(self) -> float:
        return float(np.degrees(np.sqrt(np.trace(self.cov[:3, :3]))))

    @property
    def translation_std_mm(self) -> float:
        return float(np.sqrt(np.trace(self.cov[3:, 3:])))


def covariance_of_inverse(covariance: ArrayLike, *, T: ArrayLike) -> Array:
    """First-order covariance of the error of ``T⁻¹``, given that of ``T`` (both in :func:`~handeye.core.metrics.x_error`'s terms).

    With ``T' = [exp([δθ]×)·R, t + δt]`` the inverse is ``T'⁻¹ = [exp([δθ']×)·Rᵀ, −Rᵀt + δt']`` with, to first order,
    ``δθ' = −Rᵀ·δθ`` and ``δt' = −Rᵀ·δt − Rᵀ·[t]×·δθ``: ``Σ' = M Σ Mᵀ``.  E.g. X = ``T_gripper2cam``'s covariance
    (:class:`XCovariance`, the full model's posterior) to that of ``T_cam2gripper``, the transform ``calibrate`` reports.

    Parameters
    ----------
    covariance : array_like, shape (6, 6)
        Covariance of ``T``'s error (δθ in rad, δt in the units of ``T``'s translation).
    T : array_like, shape (4, 4)
        The transform the covariance belongs to (only its rotation and translation enter ``M``).

    Returns
    -------
    ndarray, shape (6, 6)
        Covariance of ``T⁻¹``'s error, same units.
    """
    C = check_array(covariance, "covariance", (6, 6))
    T = check_transform(T, "T", atol=POSE_ATOL)
    Rt = T[:3, :3].T
    M = np.zeros((6, 6))
    M[:3, :3] = -Rt
    M[3:, :3] = -Rt @ skew(T[:3, 3])
    M[3:, 3:] = -Rt
    return M @ C @ M.T


def propagated_covariance(estimate: Callable[[list[Array]], Array], corners: list[ArrayLike], sigma_px: float, *, step: float = 1e-4) -> XCovariance:
    """First-order covariance of any estimator's X under i.i.d. pixel noise of std `sigma_px` per coordinate.

    ``Σ = σ² G Gᵀ`` with ``G = ∂(δθ, δt)/∂corners`` by central differences through `estimate`.

    Parameters
    ----------
    estimate : callable
        The list of corner arrays ↦ ``T_gripper2cam`` (4, 4).
    corners : list of array_like, shape (m, 2)
        The corners per view, px, where the derivative is taken.
    sigma_px : float
        Std of each corner coordinate, px.
    step : float
        The central-difference step, px.

    Returns
    -------
    XCovariance
        Rad and mm, camera frame.
    """
    base = [np.array(c, dtype=float) for c in corners]
    X0 = estimate(base)
    cols = []
    for v in range(len(base)):
        for k in range(base[v].size):
            plus = [c.copy() for c in base]
            minus = [c.copy() for c in base]
            plus[v].flat[k] += step
            minus[v].flat[k] -= step
            cols.append((x_error(estimate=estimate(plus), truth=X0) - x_error(estimate=estimate(minus), truth=X0)) / (2 * step))
    Gm = np.array(cols).T
    return XCovariance(cov=sigma_px**2 * Gm @ Gm.T)


def crb_translation_design(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                           T_target2base: ArrayLike, sigma_px: float) -> XCovariance:
    """Cramér–Rao bound of X for a pure-translation design with an exact touch (pixel noise only).

    The reprojection model of :func:`~handeye.calibration.estimators.ba_translation` at the truth;
    T = p_cam − R·eP with eP exact.

    Parameters
    ----------
    board : Checkerboard
    camera : PinholeCamera
        The true intrinsics.
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Pure translations, gripper → base, mm.
    T_gripper2cam, T_target2base : array_like, shape (4, 4)
        The truth: X (gripper → camera) and the board (board → base), mm.
    sigma_px : float
        Std of each corner coordinate, px.

    Returns
    -------
    XCovariance
        σ²(JᵀJ)⁻¹ carried to X's errors (rad, mm; camera frame).

    Raises
    ------
    DegenerateMotionError
        The design does not determine every parameter.

    References
    ----------
    .. [1] H. Cramér, *Mathematical Methods of Statistics*, 1946; C. R. Rao, *Bull. Calcutta Math. Soc.* 37, 1945.
    """
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    X = check_transform(T_gripper2cam, "T_gripper2cam", atol=POSE_ATOL)
    T_target2base = check_transform(T_target2base, "T_target2base", atol=POSE_ATOL)
    T_target2cam_0 = target2cam_from_poses(Ts_gripper2base=Ts[0], T_gripper2cam=X, T_target2base=T_target2base)
    p_gripper = (invert_transform(Ts[0]) @ T_target2base)[:3, 3]
    ds_gripper = gripper_shifts(Ts)
    params_true = np.concatenate([rotvec_from_matrix(T_target2cam_0[:3, :3]), T_target2cam_0[:3, 3], rotvec_from_matrix(X[:3, :3])])

    def model(p: Array) -> Array:
        return np.concatenate([project(camera, T, board.corners) for T in _translation_model(p, ds_gripper)]).ravel()

    cov_params = sigma_px**2 * _inverse_information(jacobian_from_differences(model, params_true))

    def x_of(p: Array) -> Array:
        R = matrix_from_rotvec(p[6:9])
        return x_error(estimate=transform_from(R=R, t=p[3:6] - R @ p_gripper, check=False), truth=X)

    H = jacobian_from_differences(x_of, params_true)
    return XCovariance(cov=H @ cov_params @ H.T)


def crb_rotation_design(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                        T_target2base: ArrayLike, sigma_px: float) -> XCovariance:
    """Cramér–Rao bound of X for a rotation-rich design (the model of :func:`~handeye.calibration.estimators.ba_reprojection`).

    Parameters
    ----------
    board, camera, Ts_gripper2base, T_gripper2cam, T_target2base, sigma_px
        As :func:`crb_translation_design` (any motions); a design that leaves a parameter undetermined raises
        DegenerateMotionError there and here.

    Returns
    -------
    XCovariance
        The bound on X's errors in the same terms (the Cramér–Rao bound of the references there).
    """
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    X = check_transform(T_gripper2cam, "T_gripper2cam", atol=POSE_ATOL)
    T_target2base = check_transform(T_target2base, "T_target2base", atol=POSE_ATOL)
    params_true = np.concatenate([rotvec_from_matrix(X[:3, :3]), X[:3, 3], rotvec_from_matrix(T_target2base[:3, :3]), T_target2base[:3, 3]])

    def model(p: Array) -> Array:
        return np.concatenate([project(camera, T, board.corners) for T in _rotation_model(p, Ts)]).ravel()

    cov_params = sigma_px**2 * _inverse_information(jacobian_from_differences(model, params_true))

    def x_of(p: Array) -> Array:
        return x_error(estimate=transform_from(R=matrix_from_rotvec(p[:3]), t=p[3:6], check=False), truth=X)

    H = jacobian_from_differences(x_of, params_true)
    return XCovariance(cov=H @ cov_params @ H.T)


def _inverse_information(J: Array) -> Array:
    """(JᵀJ)⁻¹, refusing a design whose information matrix is singular (some parameter unobservable)."""
    scale = np.sqrt(np.maximum(np.sum(J**2, axis=0), 1e-300))
    s = np.linalg.svd(J / scale, compute_uv=False)
    if s[-1] < 1e-6 * s[0]:  # numerical Jacobians resolve ~1e-7; healthy designs sit above 1e-3
        raise DegenerateMotionError(
            f"the design does not determine every parameter (condition number {s[0] / max(s[-1], 1e-300):.3g}); no finite bound exists")
    return np.linalg.inv(J.T @ J)



def random_translation_shifts(*, R_gripper2cam: ArrayLike, p_cam: ArrayLike, p_gripper: ArrayLike, angle_rad: float, trials: int,
                              rng: np.random.Generator) -> Array:
    """How far eq. 12's T moves when R is off by `angle_rad` about random axes, shape (trials,), mm.

    ``T = cP − R·eP``: a rotation error δθ moves T by ``|δR·eP| ≤ |eP|·δθ`` — the lever arm.

    Parameters
    ----------
    R_gripper2cam : array_like, shape (3, 3)
        The true rotation, gripper → camera.
    p_cam, p_gripper : array_like, shape (3,)
        The board origin in the camera frame (cP) and in the gripper frame (eP), mm.
    angle_rad : float
        The rotation error, rad.
    trials : int
        Random axes drawn.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray, shape (trials,)
        |ΔT| per trial, mm.
    """
    R = check_rotation(R_gripper2cam, "R_gripper2cam")
    pc, pg = check_vector(p_cam, "p_cam"), check_vector(p_gripper, "p_gripper")
    axes = rng.standard_normal((trials, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    t_ref = pc - R @ pg
    return np.array([np.linalg.norm((pc - matrix_from_rotvec(angle_rad * a) @ R @ pg) - t_ref) for a in axes])
