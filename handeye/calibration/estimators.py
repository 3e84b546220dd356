"""Estimators beyond the paper, and the uncertainty of any estimator.

For the paper's kind of design (pure translations of the arm plus a touch):

* ``procrustes``: the least-squares generalisation of eq. 11 to N ≥ 2 translations — the rotation
  that best maps the gripper-side shifts onto the camera-side shifts (orthogonal Procrustes on the
  displacements themselves, so long moves weigh more than short ones);
* ``centroid``: the same on the shift of the board's centroid instead of its origin (the centroid
  is where a checkerboard's position is best determined);
* ``ba_translation``: a bundle adjustment of all corners of all images with one shared board
  orientation and the hand-eye rotation, the touch giving T (scipy ``least_squares``).

For rotation-rich designs: ``ba_reprojection``, the reprojection-error bundle adjustment over X and
the board pose (Tabb & Yousef 2017; Koide & Menegatti 2019), started from OpenCV's Park; the same
bundle adjustment with an analytic Jacobian, for the calibrate pipeline, is :mod:`handeye.calibration.bundle`.
Every projection goes through the one camera model, :mod:`handeye.world.projection`.

Their uncertainty is in :mod:`handeye.calibration.uncertainty`.

References
----------
.. [1] A. Tabb, K. M. Ahmad Yousef, "Solving the robot-world hand-eye(s) calibration problem with iterative methods",
   *Machine Vision and Applications* 28, 569–590, 2017.
.. [2] K. Koide, E. Menegatti, "General hand–eye calibration based on reprojection error minimization",
   *IEEE Robotics and Automation Letters* 4(2), 1021–1028, 2019.
.. [3] K. Levenberg, 1944; D. W. Marquardt, 1963 (scipy's ``least_squares(method="lm")``, MINPACK).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares

from ..world.camera import Checkerboard, PinholeCamera
from ..world.projection import projection_from_camera_points
from ..paper.method import point_in_gripper_from_touch, rotation_from_translations, translation_from_touch
from ..core.transforms import inverse_of_checked, matrix_from_rotvec, rotvec_from_matrix, transform_from
from ..core.metrics import target2cam_from_poses
from ..core.motions import is_pure_translation, is_translation, pose_pair_angles
from ..core.validation import POSE_ATOL, Array, DegenerateMotionError, MethodRefused, check_array, check_rotation, check_transform, check_transforms, check_vector
from .bundle import ba_reprojection_stacked
from .names import TRANSLATION_METHODS, check_method



def rotation_procrustes(*, ds_gripper: ArrayLike, ds_cam: ArrayLike) -> Array:
    """``R_gripper2cam`` minimising ``Σ |R·g_i − c_i|²`` over rotations (Kabsch / orthogonal Procrustes).

    Parameters
    ----------
    ds_gripper : array_like, shape (n, 3)
        Shifts of a scene-fixed point in the gripper frame (the paper's k·a), mm.
    ds_cam : array_like, shape (n, 3)
        The matching shifts of the board point in the camera frame (k·b), mm.

    Returns
    -------
    ndarray, shape (3, 3)
        ``R_gripper2cam``, gripper frame → camera frame.

    References
    ----------
    .. [1] W. Kabsch, "A solution for the best rotation to relate two sets of vectors", *Acta Crystallographica*
       A32, 922–923, 1976.

    Raises
    ------
    DegenerateMotionError
        If the gripper shifts do not span at least two directions.
    """
    g = check_array(ds_gripper, "ds_gripper", (None, 3))
    c = check_array(ds_cam, "ds_cam", (len(g), 3))
    s = np.linalg.svd(g, compute_uv=False)
    if len(g) < 2 or s[1] <= 1e-6 * max(s[0], 1e-12):
        raise DegenerateMotionError(f"`ds_gripper`: expected shifts in at least two directions, got singular values {np.round(s, 6).tolist()}")
    U, _, Vt = np.linalg.svd(c.T @ g)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def gripper_shifts(Ts_gripper2base: ArrayLike) -> Array:
    """Shift of a scene-fixed point in the gripper frame for each pose after the first.

    For pure translations: ``−R_base2gripper·(t_i − t_0)``.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base, mm.

    Returns
    -------
    ndarray, shape (n − 1, 3)
        The shifts, gripper frame, mm.
    """
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    R_base2gripper = Ts[0, :3, :3].T
    return np.array([-R_base2gripper @ (T[:3, 3] - Ts[0, :3, 3]) for T in Ts[1:]])


def board_point_shifts(Ts_target2cam: ArrayLike, p_target: ArrayLike) -> Array:
    """Shift of board point `p_target` in the camera frame for each view after the first.

    Parameters
    ----------
    Ts_target2cam : array_like, shape (n, 4, 4)
        Target → camera per view, mm.
    p_target : array_like, shape (3,)
        The board point, target frame, mm.

    Returns
    -------
    ndarray, shape (n − 1, 3)
        Its shifts from the first view, camera frame, mm.
    """
    Ts = check_array(Ts_target2cam, "Ts_target2cam", (None, 4, 4))
    p = check_vector(p_target, "p_target")
    ps_cam = Ts[:, :3, :3] @ p + Ts[:, :3, 3]
    return ps_cam[1:] - ps_cam[0]


def _check_pure_translations(Ts_gripper2base: Array) -> None:
    """Refuse poses that are not pure translations (:func:`~handeye.core.motions.is_pure_translation`), naming the first pair."""
    if not is_pure_translation(Ts_gripper2base):
        i, j, angles = pose_pair_angles(Ts_gripper2base)
        k = int(np.argmin(is_translation(angles)))  # the first pair (in the order (0, 1), (0, 2), …) that rotates
        raise DegenerateMotionError(
            f"`Ts_gripper2base`: expected pure translations, got pose {j[k]} rotated by {np.degrees(angles[k]):.2f}° from pose {i[k]}")


def project(camera: PinholeCamera, T_target2cam: Array, points: Array) -> Array:
    """Projection without checks (inner loop of the finite-difference bundle adjustments and bounds).

    Parameters
    ----------
    camera : PinholeCamera
    T_target2cam : ndarray, shape (4, 4)
        Target → camera, mm (trusted).
    points : ndarray, shape (n, 3)
        Target frame, mm.

    Returns
    -------
    ndarray, shape (n, 2)
        Pixels (the shared camera model, :func:`~handeye.world.projection.projection_from_camera_points`).
    """
    return projection_from_camera_points(points @ T_target2cam[:3, :3].T + T_target2cam[:3, 3], camera).uv


def _translation_model(params: Array, ds_gripper: Array) -> list[Array]:
    """``Ts_target2cam`` of the translation BA: params = (rotvec of R_target2cam, p_cam at view 0, rotvec of R_gripper2cam)."""
    R_target2cam, p_cam_0, R_gripper2cam = matrix_from_rotvec(params[:3]), params[3:6], matrix_from_rotvec(params[6:9])
    return [transform_from(R=R_target2cam, t=p_cam_0 + R_gripper2cam @ d, check=False) for d in np.vstack([np.zeros(3), ds_gripper])]


def ba_translation(*, corners: list[ArrayLike], board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike,
                   R_gripper2cam_init: ArrayLike, T_target2cam_init: ArrayLike) -> tuple[Array, Array, object]:
    """Bundle adjustment for pure-translation designs: all corners, one board orientation, the hand-eye rotation.

    Model for view i: ``T_target2cam_i = [R_target2cam, p_cam + R_gripper2cam·d_i]`` with d_i the known
    gripper-frame shift (:func:`gripper_shifts`).  Unknowns: R_target2cam, p_cam, R_gripper2cam; scipy's
    ``least_squares`` (MINPACK's Levenberg–Marquardt) with finite differences.

    Parameters
    ----------
    corners : list of array_like, shape (m, 2)
        Every board corner per view, px.
    board : Checkerboard
    camera : PinholeCamera
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Pure translations of the first pose, gripper → base, mm.
    R_gripper2cam_init : array_like, shape (3, 3)
        Start of the hand-eye rotation.
    T_target2cam_init : array_like, shape (4, 4)
        Start of the first view's board pose, target → camera, mm.

    Returns
    -------
    R_gripper2cam : ndarray, shape (3, 3)
    p_cam : ndarray, shape (3,)
        The board origin in the camera frame at the first view (the paper's cP).
    result : scipy OptimizeResult
        With ``jac`` for the covariance.
    """
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    obs = np.concatenate([check_array(c, f"corners[{i}]", (len(board.corners), 2)) for i, c in enumerate(corners)])
    ds_gripper = gripper_shifts(Ts)
    T0 = check_transform(T_target2cam_init, "T_target2cam_init", atol=POSE_ATOL)
    x0 = np.concatenate([rotvec_from_matrix(T0[:3, :3]), T0[:3, 3], rotvec_from_matrix(check_rotation(R_gripper2cam_init, "R_gripper2cam_init", atol=POSE_ATOL))])
    pts = board.corners

    def residuals(p: Array) -> Array:
        return np.concatenate([project(camera, T, pts) for T in _translation_model(p, ds_gripper)]).ravel() - obs.ravel()

    res = least_squares(residuals, x0, method="lm", xtol=1e-12, ftol=1e-12)
    return matrix_from_rotvec(res.x[6:9]), res.x[3:6], res


def calibrate_translation_design(
    *,
    Ts_target2cam: ArrayLike,
    Ts_gripper2base: ArrayLike,
    p_base: ArrayLike,
    estimator: str,
    corners: list[ArrayLike] | None = None,
    board: Checkerboard | None = None,
    camera: PinholeCamera | None = None,
) -> Array:
    """X (``T_gripper2cam``) from N ≥ 3 views of pure translations and a touch of the board origin.

    Parameters
    ----------
    Ts_target2cam : array_like, shape (n, 4, 4)
        Extrinsics of the n views (the paper's W1, W2, …).
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper poses of the views (pure translations of the first).
    p_base : array_like, shape (3,)
        The touched board origin, base frame (the paper's bP).
    estimator : {"paper", "paper_polar", "procrustes", "centroid", "ba_translation"}
        ``paper``: eq. 11 from the first two moves (A → B, B → C), not orthonormalised;
        ``paper_polar``: the same, projected to the nearest rotation; ``procrustes`` and ``centroid``:
        all shifts relative to the first view, of the origin or of the centroid; ``ba_translation``:
        the bundle adjustment (needs `corners`, `board`, `camera`).
    corners : list of array_like, shape (m, 2), optional
        Every board corner per view, px (``ba_translation``).
    board : Checkerboard, optional
        ``centroid`` and ``ba_translation``.
    camera : PinholeCamera, optional
        ``ba_translation``.

    Returns
    -------
    ndarray, shape (4, 4)
        X = ``T_gripper2cam``, mm.

    Raises
    ------
    DegenerateMotionError
        Fewer than 3 views, poses that are not pure translations, or shifts in fewer than two directions.
    MethodRefused
        The estimator's board, corners or camera missing.
    ValueError
        Malformed input.
    """
    check_method(estimator, allowed=TRANSLATION_METHODS, argument="estimator")
    Ts_cam = check_array(Ts_target2cam, "Ts_target2cam", (None, 4, 4))
    Ts_grip = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    if len(Ts_cam) != len(Ts_grip):
        raise ValueError(f"`Ts_target2cam`, `Ts_gripper2base`: expected the same number of views, got {len(Ts_cam)} and {len(Ts_grip)}")
    if len(Ts_grip) < 3:
        raise DegenerateMotionError(f"`Ts_gripper2base`: the method {estimator!r} needs at least 3 views (two moves), got {len(Ts_grip)}")
    _check_pure_translations(Ts_grip)
    ds_gripper = gripper_shifts(Ts_grip)
    p_gripper = point_in_gripper_from_touch(T_base2gripper=inverse_of_checked(Ts_grip[0]), p_base=p_base)
    p_cam = Ts_cam[0, :3, 3]
    if estimator in ("paper", "paper_polar"):  # eq. 11 from the moves A → B and B → C (the shifts need not be unit vectors)
        d_cam = [Ts_cam[1, :3, 3] - Ts_cam[0, :3, 3], Ts_cam[2, :3, 3] - Ts_cam[1, :3, 3]]
        d_gripper = [ds_gripper[0], ds_gripper[1] - ds_gripper[0]]
        R = rotation_from_translations(u_gripper=d_gripper[0], u2_gripper=d_gripper[1], u_cam=d_cam[0], u2_cam=d_cam[1],
                                       method="paper" if estimator == "paper" else "polar")
    elif estimator == "procrustes":
        R = rotation_procrustes(ds_gripper=ds_gripper, ds_cam=board_point_shifts(Ts_cam, np.zeros(3)))
    elif estimator == "centroid":
        if board is None:
            raise MethodRefused("`board`: the centroid estimator needs the board, got None")
        R = rotation_procrustes(ds_gripper=ds_gripper, ds_cam=board_point_shifts(Ts_cam, board.centroid))
    else:
        if corners is None or board is None or camera is None:
            raise MethodRefused("`corners`, `board`, `camera`: the bundle adjustment needs all three, got None")
        R0 = rotation_procrustes(ds_gripper=ds_gripper, ds_cam=board_point_shifts(Ts_cam, board.centroid))
        R, p_cam, _ = ba_translation(corners=corners, board=board, camera=camera, Ts_gripper2base=Ts_grip, R_gripper2cam_init=R0,
                                     T_target2cam_init=Ts_cam[0])
    t = translation_from_touch(R_gripper2cam=R, p_cam=p_cam, p_gripper=p_gripper, require_rotation=estimator != "paper")
    return transform_from(R=R, t=t, check=estimator != "paper")


def _rotation_model(params: Array, Ts_gripper2base: Array) -> list[Array]:
    """``Ts_target2cam`` of the reprojection BA: params = (rotvec, t of T_gripper2cam; rotvec, t of T_target2base)."""
    T_gripper2cam = transform_from(R=matrix_from_rotvec(params[:3]), t=params[3:6], check=False)
    T_target2base = transform_from(R=matrix_from_rotvec(params[6:9]), t=params[9:12], check=False)
    return list(target2cam_from_poses(Ts_gripper2base=Ts_gripper2base, T_gripper2cam=T_gripper2cam, T_target2base=T_target2base))


def ba_reprojection(*, corners: list[ArrayLike], board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike,
                    T_gripper2cam_init: ArrayLike, T_target2base_init: ArrayLike, check: bool = True) -> tuple[Array, Array, object]:
    """Reprojection-error bundle adjustment over X and the board pose, for rotation-rich designs.

    Model: ``T_target2cam_i = X · T_gripper2base_i⁻¹ · T_target2base``; every view sees every corner of
    `board` (:func:`ba_reprojection_points` for any target and subsets of its points).

    Parameters
    ----------
    corners : list of array_like, shape (m, 2)
        Every corner of `board` per view, px.
    board : Checkerboard
    camera : PinholeCamera
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base, mm.
    T_gripper2cam_init, T_target2base_init : array_like, shape (4, 4)
        Starting values, mm.
    check : bool
        As :func:`ba_reprojection_points`.

    Returns
    -------
    T_gripper2cam, T_target2base : ndarray, shape (4, 4)
    result : scipy OptimizeResult

    References
    ----------
    .. [1] A. Tabb, K. M. Ahmad Yousef, "Solving the robot-world hand-eye(s) calibration problem with iterative
       methods", *Machine Vision and Applications* 28, 569–590, 2017.
    """
    return ba_reprojection_points(image_points=corners, object_points=[board.corners] * len(corners), camera=camera,
                                  Ts_gripper2base=Ts_gripper2base, T_gripper2cam_init=T_gripper2cam_init,
                                  T_target2base_init=T_target2base_init, check=check)


def ba_reprojection_points(*, image_points: list[ArrayLike], object_points: list[ArrayLike], camera: PinholeCamera,
                           Ts_gripper2base: ArrayLike, T_gripper2cam_init: ArrayLike, T_target2base_init: ArrayLike,
                           loss: str = "linear", f_scale_px: float = 1.0, check: bool = True) -> tuple[Array, Array, object]:
    """The reprojection bundle adjustment of :func:`ba_reprojection` for any planar target, optionally robust.

    :func:`handeye.calibration.bundle.ba_reprojection_stacked` under its first name: every view stacked, the
    analytic Jacobian, the package's Levenberg–Marquardt.

    Parameters
    ----------
    image_points, object_points, camera, Ts_gripper2base, T_gripper2cam_init, T_target2base_init, loss, f_scale_px, check
        As :func:`~handeye.calibration.bundle.ba_reprojection_stacked` (per view (m_i, 2) px and (m_i, 3) mm
        points, (n, 4, 4) carrier poses, (4, 4) starts; eye-to-hand the carriers are ``T_base2gripper``).

    Returns
    -------
    T_gripper2cam, T_target2base : ndarray, shape (4, 4)
    result : scipy OptimizeResult
        With ``jac`` (px per unit of the 12 parameters) and ``fun`` (residuals, px) for the covariance.

    References
    ----------
    .. [1] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    return ba_reprojection_stacked(image_points=image_points, object_points=object_points, camera=camera, Ts_gripper2base=Ts_gripper2base,
                                   T_gripper2cam_init=T_gripper2cam_init, T_target2base_init=T_target2base_init, loss=loss,
                                   f_scale_px=f_scale_px, check=check)
