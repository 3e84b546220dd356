"""One entry point for every hand-eye method: :func:`estimate_x`.

The method names are :data:`handeye.calibration.names.METHODS`; which motions each needs is said
there and decided, for given poses, by :func:`handeye.calibration.observability.observability_report`.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from ..core.transforms import inverse_of_checked
from ..core.validation import POSE_ATOL, Array, DegenerateMotionError, MethodRefused, check_transforms
from ..world.camera import Checkerboard, PinholeCamera
from .estimators import ba_reprojection, calibrate_translation_design
from .full_model import FullModelPriors, ba_full, board_pose_init, is_pure_translation
from .names import METHODS, TRANSLATION_METHODS, check_method
from .solvers import calibrate_opencv, calibrate_opencv_checked, check_pose_pairs, check_solved


def estimate_x(method: str, *, Ts_gripper2base: ArrayLike, Ts_target2cam: ArrayLike, corners: list[ArrayLike] | None = None,
               board: Checkerboard | None = None, camera: PinholeCamera | None = None,
               p_base_touched: ArrayLike | None = None, diagnose: bool = True, priors: FullModelPriors | None = None) -> Array:
    """X = ``T_gripper2cam`` (the paper's X; OpenCV's ``T_cam2gripper`` is its inverse) by one method.

    Parameters
    ----------
    method : str
        One of :data:`~handeye.calibration.names.METHODS`.
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Robot poses as the controller reports them (gripper → base), mm.
    Ts_target2cam : array_like, shape (n, 4, 4)
        Board → camera extrinsics of the same views (PnP), mm.
    corners, board, camera
        The measured corners (n arrays of shape (m, 2), px), the board and the intrinsics given to
        the estimators: needed by ``centroid`` (board), ``ba_translation`` and ``ba_reprojection``.
    p_base_touched : array_like, shape (3,)
        The touched board origin in the base frame (the paper's bP), mm: needed by the
        translation methods.
    diagnose : bool
        OpenCV's solvers: check the data's self-consistency after solving and warn about likely
        mix-ups (:func:`~handeye.calibration.solvers.calibrate_opencv`); experiments with a known
        truth turn it off.
    priors : FullModelPriors, optional
        ``ba_full`` only (needed): the σ of every error source
        (:class:`~handeye.calibration.full_model.FullModelPriors`); it uses the touch when
        `p_base_touched` is given and ``priors.touch_sigma_mm`` is not None, and needs it on pure
        translations.  It starts from ``centroid`` on pure translations, from Park otherwise.

    Raises
    ------
    MethodRefused
        The method declines the input: a needed input missing (the touch, the corners, the priors), or
        OpenCV failing on the data.  Its subclass :class:`DegenerateMotionError`: the poses cannot
        determine X for this method (said before solving).  The comparisons show either as refused.
    ValueError
        Unknown method, or an input malformed (a defect of the call, not a refusal).
    """
    check_method(method, allowed=METHODS)
    if method in TRANSLATION_METHODS:
        if p_base_touched is None:
            raise MethodRefused(f"`p_base_touched`: the method {method!r} needs the touched board origin (base frame, mm), got None")
        return calibrate_translation_design(Ts_target2cam=Ts_target2cam, Ts_gripper2base=Ts_gripper2base, p_base=p_base_touched,
                                            estimator=method, corners=corners, board=board, camera=camera)
    if method == "ba_full":
        return _ba_full(Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ts_target2cam, corners=corners, board=board, camera=camera,
                        p_base_touched=p_base_touched, priors=priors)
    if method == "ba_reprojection":
        if corners is None or board is None or camera is None:
            raise MethodRefused("`corners`, `board`, `camera`: the reprojection bundle adjustment needs all three, got None")
        Gs, Ws = check_pose_pairs(Ts_gripper2base, Ts_target2cam)  # checked once, here: not again inside
        T_gripper2cam_init = check_solved("ba_reprojection: its start, park,", calibrate_opencv_checked(Gs, Ws, method="park", diagnose=False).T_gripper2cam,
                            atol=POSE_ATOL)  # the start's check ba_reprojection_points would make
        T_target2base_init = Gs[0] @ inverse_of_checked(T_gripper2cam_init) @ Ws[0]
        X, _, _ = ba_reprojection(corners=corners, board=board, camera=camera, Ts_gripper2base=Gs, T_gripper2cam_init=T_gripper2cam_init,
                                  T_target2base_init=T_target2base_init, check=False)
        return X
    return calibrate_opencv(Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ts_target2cam, method=method, diagnose=diagnose).T_gripper2cam


def _ba_full(*, Ts_gripper2base: ArrayLike, Ts_target2cam: ArrayLike, corners: list[ArrayLike] | None, board: Checkerboard | None,
             camera: PinholeCamera | None, p_base_touched: ArrayLike | None, priors: FullModelPriors | None) -> Array:
    """``ba_full`` started from ``centroid`` (pure translations, with the touch) or Park (rotation designs)."""
    if corners is None or board is None or camera is None:
        raise MethodRefused("`corners`, `board`, `camera`: the full-model bundle adjustment needs all three, got None")
    if priors is None:
        raise MethodRefused("`priors`: the method 'ba_full' needs the σ of every error source (a FullModelPriors), got None")
    Gs = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    Ws = check_transforms(Ts_target2cam, "Ts_target2cam", atol=POSE_ATOL)
    touch = p_base_touched if priors.touch_used else None
    if is_pure_translation(Gs):
        if touch is None:
            raise DegenerateMotionError("`p_base_touched`: on pure translations 'ba_full' needs the touched board origin "
                                        "(and priors.touch_sigma_mm); pure translations determine R but not t")
        init = calibrate_translation_design(Ts_target2cam=Ws, Ts_gripper2base=Gs, p_base=touch, estimator="centroid", board=board)
    else:
        init = calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="park", diagnose=False).T_gripper2cam
    B0 = board_pose_init(Ts_gripper2base=Gs, Ts_target2cam=Ws, T_gripper2cam=init, p_base_touched=touch)
    return ba_full(corners=corners, board=board, camera=camera, Ts_gripper2base=Gs, priors=priors, T_gripper2cam_init=init,
                   T_target2base_init=B0, p_base_touched=touch).T_gripper2cam
