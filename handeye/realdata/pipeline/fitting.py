"""The methods on a data set's views: one method solved (`solve`, `solve_full_model`), and one method
cross-validated (`evaluate`: all views, the board-in-holder consistency, leave-one-view-out refits).

This block is moved verbatim from ``handeye/realdata/calibrate.py`` (only its imports changed) so that the method
registry (issue 18 item 2) can replace its dispatch in one place.  Frames: the *mount* (the frame the camera is
fixed in) and the *holder* (the frame the target is fixed in), :mod:`handeye.realdata.calibrate`; mm and radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...calibration.full_model import FullModelFit, FullModelPriors, ba_full, eye_to_hand_lever_arms, is_pure_translation
from ...calibration.names import SOLVERS, TRANSLATION_METHODS
from ...calibration.observability import observability_report
from ...calibration.solvers import calibrate_opencv, check_solved, pose_spread
from ...core.metrics import x_error
from ...core.setups import setup_named
from ...core.transforms import invert_transform
from ...core.validation import Array, DegenerateMotionError, MethodRefused
from ...vision import opencv
from ...world.camera import PinholeCamera
from ..bundle import ba_reprojection_stacked
from .records import MethodResult, View

#: The robust bundle adjustment's name among the methods.
ROBUST_BA = "ba_reprojection"
#: Robust loss scale of the bundle adjustment, px: residuals beyond ~1 px (a bad view, a wrong point) are
#: down-weighted (soft L1), below it the loss is quadratic.
ROBUST_SCALE_PX = 1.0
#: The full-model bundle adjustment's name among the methods.
FULL_BA = "ba_full"


# ------------------------------------------------------------------ poses in the holder frame
def mean_transform(Ts: Array) -> Array:
    """The mean of rigid transforms (n, 4, 4): mean translation and scipy's mean rotation (chordal L2)."""
    out = np.eye(4)
    out[:3, :3] = Rotation.from_matrix(Ts[:, :3, :3]).mean().as_matrix()
    out[:3, 3] = Ts[:, :3, 3].mean(axis=0)
    return out


def target_poses_in_holder(*, setup: str, Ts_gripper2base: Array, T_cam2mount: Array, Ts_target2cam: Array) -> Array:
    """The board in the frame where it is fixed, one per view: base (eye-in-hand) or gripper (eye-to-hand).

    Eye-in-hand: ``T_target2base_i = T_gripper2base_i · T_cam2gripper · T_target2cam_i``; eye-to-hand:
    ``T_target2gripper_i = T_gripper2base_i⁻¹ · T_cam2base · T_target2cam_i``.
    """
    return setup_named(setup).targets_in_holder(Ts_gripper2base=Ts_gripper2base, T_cam2mount=T_cam2mount, Ts_target2cam=Ts_target2cam)


def predicted_target2cam(*, setup: str, T_gripper2base: Array, T_cam2mount: Array, T_target2holder: Array) -> Array:
    """The board → camera pose a calibration predicts for a view from its robot pose alone."""
    return setup_named(setup).predicted_target2cam(Ts_gripper2base=np.asarray(T_gripper2base)[None], T_cam2mount=T_cam2mount,
                                                   T_target2holder=T_target2holder)[0]


# ------------------------------------------------------------------ methods
def solve_full_model(*, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera, priors: FullModelPriors,
                     p_touch_base_mm: Array | None = None, init: tuple[Array, Array] | None = None) -> tuple[Array, Array, FullModelFit]:
    """``ba_full`` on the views: ``(T_cam2mount, T_target2holder, fit)``.

    The full model's chain is ``T_target2cam_i = X · C_i⁻¹ · B`` with the carrier ``C_i`` corrected to
    ``[R_i·exp([δω_i]×), t_i + δp_i]``.  Eye-in-hand, ``C_i = T_gripper2base_i`` and X = ``T_gripper2cam``
    (the paper's X, the inverse of the ``T_cam2gripper`` returned): δp is the TCP's position error in the
    base frame and δω its orientation error on the gripper side, as the priors mean them.  Eye-to-hand, the
    carrier is the inverted pose ``T_base2gripper`` (as :meth:`~handeye.core.setups.Setup.carriers` gives every method) and X =
    ``T_base2cam``: a correction (δp, δω) of the carrier moves the TCP by ``−R_Cᵀ·δp − δω × t_G`` in the base frame,
    so the position correction is tied to the orientation one through the lever arm
    (:func:`~handeye.calibration.full_model.eye_to_hand_lever_arms`) and the TCP's position and orientation errors
    get the arm's independent priors, as eye-in-hand.  (Without it the lever-arm term σ_jit·|t_G| — 0.09 mm for
    0.005° at 1 m — made the TCP's position prior 2–3.6 times the declared repeatability.)  The intrinsics are held at the given ones (no
    calibration covariance is declared); the touch is used eye-in-hand when declared (its σ in `priors`).
    Without `init` it starts from OpenCV's Park, or on pure translations with the touch (the paper's protocol,
    which Park cannot solve) from the ``centroid`` estimator, as :func:`handeye.calibration.methods.estimate_x` does.
    """
    carriers = setup_named(setup).carriers(Ts_gripper2base)
    touch = p_touch_base_mm if (setup_named(setup).touch_possible and priors.touch_used) else None
    report = None
    if touch is None:
        report = observability_report(Ts_gripper2base=carriers)
        if not (report.rotation_determined and report.translation_determined):
            raise DegenerateMotionError(f"{FULL_BA}: {report.summary}")
    Ws = np.stack([v.T_target2cam for v in views])
    if init is None and touch is not None and is_pure_translation(carriers):  # Park cannot start it: the paper's protocol can
        T0, board0 = solve("centroid", setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera, p_touch_base_mm=touch)
    elif init is None:
        T0 = check_solved(f"{FULL_BA}: its start, park,", calibrate_opencv(
            Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ws, method="park", setup=setup, diagnose=False, report=report).T_cam2mount)
        board0 = mean_transform(target_poses_in_holder(setup=setup, Ts_gripper2base=Ts_gripper2base, T_cam2mount=T0, Ts_target2cam=Ws))
    else:
        T0, board0 = init
    fit = ba_full(corners=[v.image_points for v in views], object_points=[v.object_points for v in views], board=None, camera=camera,
                  Ts_gripper2base=carriers, priors=priors, T_gripper2cam_init=invert_transform(T0), T_target2base_init=board0,
                  p_base_touched=touch, estimate_intrinsics=False,
                  lever_arms=None if setup_named(setup).camera_on_gripper else eye_to_hand_lever_arms(Ts_gripper2base))
    return invert_transform(fit.T_gripper2cam), fit.T_target2base, fit


def solve(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
          p_touch_base_mm: Array | None = None, init: tuple[Array, Array] | None = None,
          priors: FullModelPriors | None = None) -> tuple[Array, Array]:
    """One method on the given views: ``(T_cam2mount, T_target2holder)`` (the board in its holder frame).

    `init` (the bundle adjustments only): a starting ``(T_cam2mount, T_target2holder)``, e.g. the all-views
    solution when refitting without one view (otherwise OpenCV's Park starts it).  `priors`: the full model's
    (``ba_full`` only, :func:`full_model_priors`).
    Raises DegenerateMotionError (with the reason) when the views cannot determine X for this method.
    """
    Ws = np.stack([v.T_target2cam for v in views])
    if name == FULL_BA:
        if priors is None:
            raise ValueError(f"`priors`: {FULL_BA} needs the full model's priors (full_model_priors), got None")
        T, board, _ = solve_full_model(setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera, priors=priors,
                                       p_touch_base_mm=p_touch_base_mm, init=init)
        return T, board
    if name in SOLVERS:
        # consistency is measured by the caller, for every method alike: no diagnosis here
        T = calibrate_opencv(Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ws, method=name, setup=setup, diagnose=False).T_cam2mount
    elif name in TRANSLATION_METHODS:
        from ...calibration.methods import estimate_x

        if not setup_named(setup).touch_possible or p_touch_base_mm is None:
            raise DegenerateMotionError(f"{name}: the paper's protocol needs an eye-in-hand camera and a touched board origin ([touch])")
        board_points, corners = target_points_for(views)
        X = estimate_x(name, Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ws, p_base_touched=p_touch_base_mm,
                       corners=corners, board=board_points, camera=camera)
        T = invert_transform(X, check=name != "paper")
    elif name == ROBUST_BA:
        carriers = setup_named(setup).carriers(Ts_gripper2base)
        report = observability_report(Ts_gripper2base=carriers)
        if not (report.rotation_determined and report.translation_determined):
            raise DegenerateMotionError(f"{name}: {report.summary}")
        if init is None:  # Park's start, on the report just made (not made twice)
            T0 = check_solved(f"{name}: its start, park,", calibrate_opencv(
                Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ws, method="park", setup=setup, diagnose=False, report=report).T_cam2mount)
            board0 = mean_transform(target_poses_in_holder(setup=setup, Ts_gripper2base=Ts_gripper2base, T_cam2mount=T0, Ts_target2cam=Ws))
        else:
            T0, board0 = init
        T_mount2cam_0 = invert_transform(T0)
        # the BA's model T_target2cam_i = X · carrier_i⁻¹ · board with X = T_fixed-side → cam
        X, board, _ = ba_reprojection_stacked(image_points=[v.image_points for v in views], object_points=[v.object_points for v in views],
                                             camera=camera, Ts_gripper2base=carriers, T_gripper2cam_init=T_mount2cam_0,
                                             T_target2base_init=board0, loss="soft_l1", f_scale_px=ROBUST_SCALE_PX)
        return invert_transform(X), board
    else:
        raise ValueError(f"`name`: expected one of {', '.join(SOLVERS + TRANSLATION_METHODS + (ROBUST_BA, FULL_BA))}, got {name!r}")
    check_solved(name, T)
    board = mean_transform(target_poses_in_holder(setup=setup, Ts_gripper2base=Ts_gripper2base, T_cam2mount=T, Ts_target2cam=Ws))
    return T, board


@dataclass(frozen=True)
class TargetPoints:
    """A target's points in one fixed order, in the shape the paper's translation estimators read a board.

    :func:`handeye.calibration.methods.estimate_x` reads two attributes of its ``board`` (a
    :class:`~handeye.world.camera.Checkerboard` in the simulations): ``corners``, the points every view's
    ``corners`` list in that order, and ``centroid``, their mean (the ``centroid`` estimator's point).  A real
    data set's target may be a circle grid, and each view's points come in the order its symmetry resolution
    left them: :func:`target_points_for` puts every view in this one order first.

    Attributes
    ----------
    corners : ndarray, shape (m, 3)
        Target points in the target frame, mm.
    """

    corners: Array

    @property
    def centroid(self) -> Array:
        """Mean of the points, target frame, shape (3,), mm."""
        return self.corners.mean(axis=0)


def target_points_for(views: list[View]) -> tuple[TargetPoints, list[Array]]:
    """The target's points in the first view's order, and every view's image points (m, 2) in that order.

    Raises
    ------
    DegenerateMotionError
        A view does not see the same points as the first (the translation estimators need every point in
        every view).
    """
    ref = np.asarray(views[0].object_points, dtype=float)
    key = {tuple(np.round(p, 6)): k for k, p in enumerate(ref)}
    image_points = []
    for v in views:
        order = [key.get(tuple(np.round(p, 6)), -1) for p in np.asarray(v.object_points, dtype=float)]
        if len(order) != len(ref) or sorted(order) != list(range(len(ref))):
            raise DegenerateMotionError(f"view {v.image}: sees {len(order)} target points, not the {len(ref)} of view {views[0].image}: "
                                        "the paper's protocol needs every point in every view")
        uv = np.empty((len(ref), 2))
        uv[order] = v.image_points
        image_points.append(uv)
    return TargetPoints(ref), image_points


def evaluate(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
             p_touch_base_mm: Array | None = None, priors: FullModelPriors | None = None) -> MethodResult:
    """A method on all views, its board-in-fixed-frame consistency, and its leave-one-view-out errors.

    ``ba_full`` (with `priors`) also keeps its all-views fit in ``fit`` (the per-view robot-pose corrections).
    A method that declines the views (:class:`~handeye.core.validation.MethodRefused`, its subclass
    :class:`~handeye.core.validation.DegenerateMotionError` included) is returned with ``refused`` set, and a
    held-out refit it declines counts as missing; any other exception is a defect and propagates.
    """
    out = MethodResult(name)
    kw = dict(setup=setup, camera=camera, p_touch_base_mm=p_touch_base_mm, priors=priors)
    try:
        if name == FULL_BA:
            T, board_all, out.fit = solve_full_model(setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera,
                                                     priors=priors, p_touch_base_mm=p_touch_base_mm)
        else:
            T, board_all = solve(name, Ts_gripper2base=Ts_gripper2base, views=views, **kw)
    except MethodRefused as exc:
        out.refused = str(exc)
        return out
    kw["init"] = (T, board_all) if name in (ROBUST_BA, FULL_BA) else None
    out.T_cam2mount, out.T_target2holder = T, board_all
    Ws = np.stack([v.T_target2cam for v in views])
    out.consistency_translation_mm, out.consistency_rotation_deg = pose_spread(
        target_poses_in_holder(setup=setup, Ts_gripper2base=Ts_gripper2base, T_cam2mount=T, Ts_target2cam=Ws))
    px, mm, deg = [], [], []
    for j in range(len(views)):
        keep = [i for i in range(len(views)) if i != j]
        try:
            Tj, board = solve(name, Ts_gripper2base=Ts_gripper2base[keep], views=[views[i] for i in keep], **kw)
        except MethodRefused:
            px.append(np.nan), mm.append(np.nan), deg.append(np.nan)
            continue
        W_pred = predicted_target2cam(setup=setup, T_gripper2base=Ts_gripper2base[j], T_cam2mount=Tj, T_target2holder=board)
        px.append(opencv.reprojection_rms(views[j].image_points, views[j].object_points, camera, W_pred))
        e = x_error(estimate=W_pred, truth=views[j].T_target2cam)
        deg.append(float(np.degrees(np.linalg.norm(e[:3]))))
        mm.append(float(np.linalg.norm(e[3:])))
    out.holdout_per_view_px = [float(x) for x in px]
    rms = lambda x: float(np.sqrt(np.nanmean(np.square(x)))) if np.isfinite(x).any() else None  # noqa: E731
    out.holdout_reprojection_px, out.holdout_translation_mm, out.holdout_rotation_deg = rms(px), rms(mm), rms(deg)
    return out


__all__ = ["FULL_BA", "ROBUST_BA", "ROBUST_SCALE_PX", "TargetPoints", "evaluate", "mean_transform", "predicted_target2cam", "solve",
           "solve_full_model", "target_points_for", "target_poses_in_holder"]
