"""``python -m handeye calibrate DIR``: a real arm's hand-eye transform from its own images and poses.

The steps, each reported:

1. load and validate the data set (:func:`handeye.realdata.dataset.load_dataset`), before any computation;
2. detect the target in every image (:func:`handeye.vision.opencv.detect_target`); a view without it is
   skipped with the reason; fewer than 3 usable views is an error;
3. intrinsics: given, or Zhang from the same views (RMS, per-view RMS, warnings for poor coverage or too
   few views for the distortion model);
4. extrinsics per view (IPPE + LM) with the per-view reprojection RMS, and the target's symmetric
   orderings resolved consistently across views from the robot motion
   (:func:`handeye.vision.targets.resolve_symmetries`) — never a silent flip;
5. conventions and units checked from the data: the board's pose in its holder frame must agree across
   views; the declared reading of the poses is compared with the inverted poses and the other unit, and
   a reading that fits far better stops the run (exit status 2) unless forced;
6. the observability report, then every applicable method: OpenCV's seven, the paper's method and its
   generalisations when the views are pure translations with a touch, a reprojection bundle
   adjustment with a robust loss, and the full-model bundle adjustment ``ba_full``
   (:func:`handeye.calibration.full_model.ba_full`: X, the board and a 6-DOF correction of every robot
   pose under the arm's priors, :func:`full_model_priors`), whose per-view corrections are reported and
   tested against those priors (:func:`robot_corrections`);
7. which result to trust, measured on the data: leave-one-view-out cross-validation of every method
   (held-out reprojection RMS and board-pose error) and the board-in-fixed-frame consistency (RMS distance
   and RMS angle of each view's board pose to their mean, :func:`handeye.calibration.solvers.pose_spread`,
   the one definition the solvers' checks use too);
   ``auto`` recommends the lowest held-out board-pose error (:data:`DEFAULT_CRITERION`; or the reprojection
   error, ``criterion``); views whose held-out reprojection error is an outlier are flagged;
8. the uncertainty of the answer: from the full model's posterior (``ba_full``'s Jacobian, scaled by its
   residuals when they exceed the model), and from a bootstrap over views of the recommended method; each
   with the multiplier of its σ for a 99.73 % interval per axis (Student's t for the degrees of freedom its
   σ is estimated with), and the wider of the two intervals reported as the answer's.

Frames: eye-in-hand, the answer is ``T_cam2gripper`` (OpenCV's convention; the paper's X is its inverse,
``T_gripper2cam``) and the board is fixed in the base; eye-to-hand, the answer is ``T_cam2base`` and the
board is fixed on the gripper.  Code written for both setups names the two setup-dependent frames once:
the *mount*, the frame the camera is fixed in (gripper eye-in-hand, base eye-to-hand), so the answer is
``T_cam2mount``; and the *holder*, the frame the target is fixed in (base eye-in-hand, gripper
eye-to-hand), so the board's pose is ``T_target2holder``.  Every length in mm, every angle in radians
inside (degrees in reports).
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import chi2 as chi2_distribution
from scipy.stats import norm as norm_distribution
from scipy.stats import t as t_distribution

from ..calibration.full_model import FullModelFit, FullModelPriors, ba_full, eye_to_hand_lever_arms, is_pure_translation
from ..calibration.names import SOLVERS, TRANSLATION_METHODS
from ..calibration.observability import observability_report
from ..calibration.uncertainty import covariance_of_inverse
from ..calibration.solvers import CONSISTENCY_ROTATION_DEG, CONSISTENCY_TRANSLATION_MM, calibrate_opencv, check_solved, pose_spread
from ..core.console import WIDTH, fit_width, progress_bar
from ..core.setups import setup_named
from ..core.metrics import x_error
from ..core.transforms import invert_transform, invert_transforms
from ..core.validation import Array, DegenerateMotionError, MethodRefused
from ..vision import opencv
from ..vision.targets import Target, resolve_symmetries, target_symmetries
from ..world.camera import PinholeCamera
from ..calibration.bundle import ba_reprojection_stacked
from ..experiments.noise import RP_PER_SIGMA
from .dataset import Dataset

#: The robust bundle adjustment's name among the methods.
ROBUST_BA = "ba_reprojection"
#: A reading of the poses "fits far better" than the declared one when its consistency score (largest
#: scatter over its tolerance) is at least this many times smaller — a wrong convention or unit moves the
#: board-in-base scatter from a few mm to hundreds, a factor of ~100, while noise moves it by < 2×.
CONVENTION_FACTOR = 5.0
#: A view is an outlier when its held-out error exceeds the median by this many median absolute deviations
#: (and is at least twice the median): ~ 3.4 σ for normal errors.
OUTLIER_MADS = 5.0
#: Robust loss scale of the bundle adjustment, px: residuals beyond ~1 px (a bad view, a wrong point) are
#: down-weighted (soft L1), below it the loss is quadratic.
ROBUST_SCALE_PX = 1.0
#: The full-model bundle adjustment's name among the methods.
FULL_BA = "ba_full"
#: A view's robot-pose correction is flagged when its squared Mahalanobis distance under the prior exceeds the
#: chi-square quantile of this probability (6 degrees of freedom with both priors).  The correction the fit
#: infers is the posterior mean, whose covariance (prior − posterior) is below the prior's, so under the model
#: a view is flagged with probability at most 1 − this: ≤ 0.1 % per view, ≤ 1.5 % for one of 15 views.
CORRECTION_QUANTILE = 0.999
#: Probability of the per-axis intervals ``calibrate`` reports: that of ±3σ for a Gaussian with a known σ.
INTERVAL_PROBABILITY = 0.9973


class ConventionError(ValueError):
    """The declared reading of the poses fits far worse than another (exit status 2 unless forced)."""


@dataclass
class View:
    """One image: whether it is used, why not, and its measurements; `image` names it relative to the data set (:meth:`Dataset.view_name`)."""

    image: str
    used: bool
    reason: str | None = None
    image_points: Array | None = None
    object_points: Array | None = None
    T_target2cam: Array | None = None
    reprojection_px: float | None = None
    symmetry: str | None = None
    holdout_flag: str | None = None
    correction_flag: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"image": self.image, "used": self.used, "reason": self.reason,
                "reprojection_px": None if self.reprojection_px is None else round(self.reprojection_px, 4),
                "symmetry": self.symmetry, "flag": self.holdout_flag, "robot_correction_flag": self.correction_flag}


@dataclass
class MethodResult:
    """One method on the data: its answer (camera → mount frame), or why it was refused, and how it did.

    ``holdout_*``: RMS over the left-out views of the held-out reprojection RMS (px) and of the predicted board
    pose's distance (mm) and angle (deg) from the view's own PnP pose.  ``consistency_*``: the board's pose in its
    holder frame from every view under this answer, its RMS distance (mm) and RMS angle (deg) to their mean
    (:func:`handeye.calibration.solvers.pose_spread`).
    """

    name: str
    T_cam2mount: Array | None = None
    T_target2holder: Array | None = None
    refused: str | None = None
    holdout_reprojection_px: float | None = None
    holdout_translation_mm: float | None = None
    holdout_rotation_deg: float | None = None
    consistency_translation_mm: float | None = None
    consistency_rotation_deg: float | None = None
    holdout_per_view_px: list[float] = field(default_factory=list)
    fit: Any = None

    def to_dict(self, setup: str) -> dict[str, Any]:
        key = setup_named(setup).hand_eye_names[0]
        r = lambda x, d=4: None if x is None or not np.isfinite(x) else round(float(x), d)  # noqa: E731
        return {"name": self.name, key: None if self.T_cam2mount is None else np.round(self.T_cam2mount, 6).tolist(),
                "holdout_reprojection_px": r(self.holdout_reprojection_px), "holdout_translation_mm": r(self.holdout_translation_mm),
                "holdout_rotation_deg": r(self.holdout_rotation_deg), "consistency_translation_mm": r(self.consistency_translation_mm),
                "consistency_rotation_deg": r(self.consistency_rotation_deg), "refused": self.refused}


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
        from ..calibration.methods import estimate_x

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


def outlier_views(per_view: list[float]) -> list[int]:
    """Indices of views whose held-out error is an outlier (:data:`OUTLIER_MADS` MADs above the median, and > 2× it)."""
    x = np.asarray(per_view, dtype=float)
    med = float(np.nanmedian(x))
    mad = float(np.nanmedian(np.abs(x - med))) or 1e-12
    return [int(k) for k in np.flatnonzero(np.isfinite(x) & (x > med + OUTLIER_MADS * mad) & (x > 2 * med))]


def orientation_clusters(Ts_gripper2base: Array, *, tol_deg: float = 1.0) -> list[list[int]]:
    """Views grouped by orientation: within a group the arm only translated (rotations < `tol_deg` apart)."""
    R = Rotation.from_matrix(np.asarray(Ts_gripper2base)[:, :3, :3])
    groups: list[list[int]] = []
    for k in range(len(R)):
        for g in groups:
            if np.degrees((R[g[0]].inv() * R[k]).magnitude()) < tol_deg:
                g.append(k)
                break
        else:
            groups.append([k])
    return groups


#: Fewer distinct orientations than this, or more than half the views sharing their orientation with another
#: view (pure translations between them), make a design rotation-poor: the rotation is then fixed by few
#: independent motions, and the views that only translate add nothing to it.
MIN_ORIENTATIONS = 5


def rotation_richness_warning(Ts_gripper2base: Array, images: list[str]) -> str | None:
    """A warning when the views take few distinct orientations (a rotation-poor design), else None."""
    groups = orientation_clusters(Ts_gripper2base)
    shared = sum(len(g) for g in groups if len(g) > 1)
    R = Rotation.from_matrix(np.asarray(Ts_gripper2base)[:, :3, :3])
    max_deg = max(np.degrees((R[i].inv() * R[j]).magnitude()) for i in range(len(R)) for j in range(i + 1, len(R)))
    if len(groups) >= MIN_ORIENTATIONS and shared <= len(R) / 2:
        return None
    clusters = "; ".join(f"{len(g)} views ({', '.join(images[k] for k in g[:3])}{', …' if len(g) > 3 else ''})" for g in groups if len(g) > 1)
    return (f"rotation-poor design: the {len(R)} views take {len(groups)} distinct orientations, and {shared} of them share theirs "
            f"with another view (only translated: {clusters}); the largest rotation between two views is {max_deg:.0f}° — add "
            f"views turned about different axes by 20–90° to determine X better")


#: Held-out errors within this fraction of the lowest are a tie (far below the sampling uncertainty of a
#: leave-one-out estimate over a few views; without it, rounding could decide the choice).
TIE_FRACTION = 1e-3
#: What ``auto`` ranks the methods by: the MethodResult attribute, its name in messages, its unit.
CRITERIA = {"translation_mm": ("holdout_translation_mm", "held-out board-pose error", "mm"),
            "reprojection_px": ("holdout_reprojection_px", "held-out reprojection error", "px")}
#: The default criterion.  On 100 simulated data sets with ground truth (the five kinds of
#: tests/realdata/test_calibrate_coverage.py, seeds 20261213 + k and 777000 + k) the method of lowest held-out
#: board-pose error had an error against the truth a median 1.00× the best method's in hindsight (90th percentile
#: 1.81× in rotation, 1.95× in translation); the lowest held-out *reprojection* error picked the robust bundle
#: adjustment in 20 of the 100 — it trusts the commanded poses and fits the pixels it is judged on — for a median
#: 1.26× and 1.44×, 90th percentile 8.25× and 6.24×.  Chosen on those 100 (with an eye-to-hand prior since
#: corrected), it held on 50 more (seeds 424242 + k): 90th percentile 1.72× / 1.65× against 5.21× / 2.78×.  On the
#: real data set the board-pose error, like the board-in-base spread, also ranks ``ba_full`` first.
#: ``benchmarks/bench_recommendation.py`` reruns the comparison.
DEFAULT_CRITERION = "translation_mm"


def recommend(methods: list[MethodResult], *, criterion: str = DEFAULT_CRITERION) -> tuple[str, str]:
    """The method with the lowest held-out error by `criterion` (:data:`CRITERIA`), and why (against the runner-up).

    Methods within :data:`TIE_FRACTION` of the lowest are tied; a tie goes to the method listed
    first in `methods` (the order ``calibrate`` runs them in), so the choice does not hang on the last
    digits of a floating-point sum.
    """
    if criterion not in CRITERIA:
        raise ValueError(f"`criterion`: expected one of {', '.join(CRITERIA)}, got {criterion!r}")
    attr, label, unit = CRITERIA[criterion]
    score = lambda m: getattr(m, attr)  # noqa: E731
    candidates = [m for m in methods if m.refused is None and score(m) is not None]
    if not candidates:
        reason = lambda m: (m.refused if (m.refused or "").startswith(f"{m.name}:")  # noqa: E731
                            else f"{m.name}: {m.refused or 'every refit without one view failed (too few views left to determine X)'}")
        raise DegenerateMotionError("no method could be cross-validated on these views: " + "; ".join(reason(m) for m in methods))
    lowest = min(score(m) for m in candidates)
    tied = [m for m in candidates if score(m) <= lowest * (1 + TIE_FRACTION)]
    best = tied[0]
    why = f"{best.name}: lowest {label} ({score(best):.2f} {unit} RMS over the left-out views"  # as the table shows it
    if len(tied) > 1:
        others = ", ".join(m.name for m in tied[1:])
        why += f"; tied within {TIE_FRACTION:.1%} with {others}, chosen as listed first"
    else:
        ranked = sorted(candidates, key=score)
        if len(ranked) > 1:
            why += f"; next {ranked[1].name} {score(ranked[1]):.2f} {unit}"
    return best.name, why + ")"


# ------------------------------------------------------------------ the full model's priors and corrections
def pixel_sigma_from_pnp(views: list[View]) -> float:
    """σ of one corner coordinate, px, from the views' PnP residuals.

    ``σ² = Σ_i m_i·rms_i² / (2·Σ_i m_i − 6·n)``: the squared residuals of every view's PnP fit (``reprojection_px``,
    the RMS of m_i point distances, so m_i·rms_i² is that view's sum of squares over 2·m_i coordinates) over the
    degrees of freedom left after the 6 pose parameters of each of the n views.  It holds whatever the images
    do not fit with the given intrinsics (lens distortion not modelled, a bent board) as well as the detector's
    noise — the error the full model must treat as pixel noise.
    """
    m = np.array([len(v.image_points) for v in views], dtype=float)
    rms = np.array([v.reprojection_px for v in views], dtype=float)
    dof = 2 * m.sum() - 6 * len(views)
    if dof <= 0:
        raise ValueError(f"`views`: expected more corner coordinates than the 6 pose parameters per view, got {2 * m.sum():.0f} for {len(views)} views")
    return float(np.sqrt(np.sum(m * rms**2) / dof))


def full_model_priors(dataset: Dataset, views: list[View], warn: list[str]) -> FullModelPriors:
    """The priors of ``ba_full`` on a data set: pixel σ from the PnP residuals, the arm's from ``[robot]``, the touch's.

    ``[robot] repeatability_mm`` is the published ISO 9283 RP (σ per axis = RP / :data:`RP_PER_SIGMA`) and
    ``jitter_deg`` the 1σ per axis of the orientation error; a figure not declared is the package's nominal arm
    (:data:`handeye.experiments.noise.NOMINAL`: the UR10's ±0.1 mm, 0.005°), with a warning appended to `warn`.
    The touch (eye-in-hand, ``[touch]``) enters with its declared ``sigma_mm``, or the nominal 0.5 mm with a warning.
    """
    from ..experiments.noise import NOMINAL

    rep = NOMINAL.repeatability_sigma_mm if dataset.repeatability_mm is None else dataset.repeatability_mm / RP_PER_SIGMA
    jit = NOMINAL.jitter_sigma_rad if dataset.jitter_deg is None else float(np.radians(dataset.jitter_deg))
    missing = [k for k in ("repeatability_mm", "jitter_deg") if getattr(dataset, k) is None]
    if missing:
        warn.append(f"{FULL_BA}: no [robot] {' / '.join(missing)} in dataset.toml: assumed the package's nominal arm "
                    f"(repeatability RP {NOMINAL.repeatability_sigma_mm * RP_PER_SIGMA:.2g} mm = σ {NOMINAL.repeatability_sigma_mm:.3g} mm "
                    f"per axis, jitter {NOMINAL.jitter_sigma_deg:.3g}° per axis); declare your arm's published figures")
    touch = None
    if dataset.p_touch_base_mm is not None and setup_named(dataset.setup).touch_possible:
        touch = dataset.touch_sigma_mm
        if touch is None:
            touch = NOMINAL.touch_sigma_mm
            warn.append(f"{FULL_BA}: the touch has no [touch] sigma_mm: assumed {touch:g} mm per axis")
    return FullModelPriors(pixel_sigma_px=pixel_sigma_from_pnp(views), repeatability_sigma_mm=float(rep), jitter_sigma_rad=float(jit),
                           touch_sigma_mm=touch)


def tcp_corrections(Ts_carrier_fit: Array, Ts_gripper2base: Array, setup: str) -> tuple[Array, Array]:
    """The TCP's corrections from corrected carriers: position change in the base frame (n, 3) mm, orientation change on the
    gripper side (n, 3) rad (rotation vectors) — what the arm's priors describe, eye-in-hand and eye-to-hand alike.

    `Ts_carrier_fit` are the fitted carriers (:meth:`~handeye.core.setups.Setup.carriers`): ``T_gripper2base`` eye-in-hand, ``T_base2gripper`` eye-to-hand.
    """
    G_fit = setup_named(setup).carriers(Ts_carrier_fit)  # the carrier of a carrier is the pose: inverting twice is the identity
    G = np.asarray(Ts_gripper2base, dtype=float)
    dpos = G_fit[:, :3, 3] - G[:, :3, 3]
    drot = Rotation.from_matrix(np.transpose(G[:, :3, :3], (0, 2, 1)) @ G_fit[:, :3, :3]).as_rotvec()
    return dpos, drot


def _corrections_d2(dp: Array, dw: Array, priors: FullModelPriors) -> tuple[Array, int]:
    """Squared Mahalanobis distances of TCP corrections (δp (n, 3) mm, δω (n, 3) rad) under the priors, and their degrees of freedom."""
    d2, dof = np.zeros(len(dp)), 0
    if priors.repeatability_sigma_mm > 0:
        d2, dof = d2 + np.sum(dp**2, axis=1) / priors.repeatability_sigma_mm**2, dof + 3
    if priors.jitter_sigma_rad > 0:
        d2, dof = d2 + np.sum(dw**2, axis=1) / priors.jitter_sigma_rad**2, dof + 3
    return d2, dof


def full_fit_dof(views: list[View], *, setup: str, priors: FullModelPriors, p_touch_base_mm: Array | None = None) -> int:
    """Degrees of freedom of ``ba_full``'s χ² (rᵀr of its whitened residuals) on `views`.

    The corner coordinates and the touch's 3 rows (eye-in-hand, when used), less the 12 parameters of X and the
    board: each robot-pose correction brings one prior row per parameter, so they cancel.
    """
    n_coords = int(sum(2 * len(v.image_points) for v in views))
    return n_coords - 12 + (3 if (setup_named(setup).touch_possible and priors.touch_used and p_touch_base_mm is not None) else 0)


def robot_corrections(fit: FullModelFit, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
                      priors: FullModelPriors, p_touch_base_mm: Array | None = None) -> dict[str, Any]:
    """The robot-pose corrections ``ba_full`` infers, per view, against what the arm's priors allow; bad views flagged.

    A correction is the change of a view's gripper → base pose: the TCP's position change in the base frame (mm)
    and its orientation change on the gripper side (deg, rotation vector).  Its squared Mahalanobis distance under
    the prior is ``d² = |δp|²/σ_rep² + |δω|²/σ_jit²`` of those TCP corrections (:func:`tcp_corrections`; to first
    order the model's whitened parameters, eye-to-hand too, :func:`solve_full_model`; a σ of 0 leaves its term out).  A Gaussian prior spreads one bad pose over all the others (five 0.6 mm corrections
    cost less than one of 5 mm), so the views are tested one at a time, as in Baarda's data snooping: the view of
    largest d² above the χ² quantile :data:`CORRECTION_QUANTILE` (3 degrees of freedom per free prior) is flagged
    and the fit repeated without it, until no view is above or half the views are flagged.  A flagged view's
    correction is then the one its own image asks for: the carrier pose ``B·W⁻¹·X`` its PnP pose W implies under
    the final fit's X and board B.  Under the model a good view is flagged in the first round with probability
    ≤ 0.1 % (the fitted correction is the posterior mean, whose covariance is below the prior's).  When half the
    views are flagged and others are still above the limit, the priors (or the camera model) do not fit the data
    at all: the snooping is abandoned and the all-views fit's corrections are reported, every view above the limit
    flagged (``"abandoned"`` in the rule).
    """
    G = np.asarray(Ts_gripper2base, dtype=float)
    n = len(G)
    keep, flagged = list(range(n)), []
    C_fit = np.array(fit.Ts_gripper2base, dtype=float)
    d2, dof = _corrections_d2(*tcp_corrections(C_fit, G, setup), priors)
    first = (C_fit.copy(), d2.copy())
    limit = float(chi2_distribution.ppf(CORRECTION_QUANTILE, dof)) if dof else None
    while limit is not None and len(flagged) < n // 2:
        worst = max(keep, key=lambda k: d2[k])
        if d2[worst] <= limit:
            break
        flagged.append(worst)
        keep = [k for k in range(n) if k not in flagged]
        try:
            _, _, sub = solve_full_model(setup=setup, Ts_gripper2base=G[keep], views=[views[k] for k in keep], camera=camera,
                                         priors=priors, p_touch_base_mm=p_touch_base_mm,
                                         init=(invert_transform(fit.T_gripper2cam), fit.T_target2base))
        except (MethodRefused, np.linalg.LinAlgError):  # declined, or singular; a defect propagates
            break  # the remaining views cannot be fitted alone: keep the last fit's corrections
        C_fit[keep] = sub.Ts_gripper2base
        X, B = sub.T_gripper2cam, sub.T_target2base
        for k in flagged:  # the carrier pose the view's own image implies: W = X·C⁻¹·B, so C = B·W⁻¹·X
            C_fit[k] = B @ invert_transform(views[k].T_target2cam) @ X
        d2, _ = _corrections_d2(*tcp_corrections(C_fit, G, setup), priors)
    abandoned = limit is not None and any(d2[k] > limit for k in keep)
    if abandoned:  # half the views flagged and more still above: the priors do not fit these data, one view at a time means
        # nothing, and poses implied by a fit to the rest extrapolate — report the all-views fit, every view above the limit flagged
        C_fit, d2 = first
        flagged = [k for k in range(n) if d2[k] > limit]
    dpos, drot = tcp_corrections(C_fit, G, setup)
    rows = []
    for k, v in enumerate(views):
        rows.append({"image": v.image, "position_mm": np.round(dpos[k], 4).tolist(), "rotation_deg": np.round(np.degrees(drot[k]), 5).tolist(),
                     "position_norm_mm": round(float(np.linalg.norm(dpos[k])), 4),
                     "rotation_norm_deg": round(float(np.degrees(np.linalg.norm(drot[k]))), 5),
                     "mahalanobis": round(float(np.sqrt(d2[k])), 3) if dof else None,
                     "flagged": k in flagged, "from": "its own image" if (k in flagged and not abandoned) else "the fit"})
    fit_dof = full_fit_dof(views, setup=setup, priors=priors, p_touch_base_mm=p_touch_base_mm)
    fit_limit = float(chi2_distribution.ppf(CORRECTION_QUANTILE, fit_dof))
    return {"sigma_position_mm": priors.repeatability_sigma_mm, "sigma_rotation_deg": float(np.degrees(priors.jitter_sigma_rad)),
            "pixel_sigma_px": round(priors.pixel_sigma_px, 4), "dof": dof,
            "chi2": round(float(fit.chi2), 2), "chi2_dof": fit_dof, "chi2_limit": round(fit_limit, 2), "fit_ok": bool(fit.chi2 <= fit_limit),
            "mahalanobis_limit": None if limit is None else round(float(np.sqrt(limit)), 3),
            "rule": (f"flagged one at a time while the largest Mahalanobis distance under the prior exceeds {np.sqrt(limit):.2f} "
                     f"(χ²_{dof} quantile {CORRECTION_QUANTILE}: ≤ {100 * (1 - CORRECTION_QUANTILE):.1f} % false alarms per view), "
                     "refitting without the flagged views" + ("; abandoned: more than half the views are above the limit, so the "
                                                              "all-views fit's corrections are shown" if abandoned else ""))
            if limit is not None else "no prior on the corrections (exact arm): nothing to test",
            "views": rows, "flagged": [views[k].image for k in sorted(flagged)], "abandoned": bool(abandoned)}


# ------------------------------------------------------------------ conventions and units
def pose_readings(dataset: Dataset) -> dict[str, Array]:
    """The declared reading of the robot poses and the alternatives a user might have meant (mm)."""
    G = np.array(dataset.Ts_gripper2base)
    other = 1e-3 if dataset.declared.get("unit") == "m" else 1e3
    scaled = G.copy()
    scaled[:, :3, 3] *= other
    unit = "mm" if dataset.declared.get("unit") == "m" else "m"
    frame = "base2gripper" if dataset.declared.get("frame") == "gripper2base" else "gripper2base"
    return {"declared": G, f"inverted (frame = {frame!r})": invert_transforms(G), f"other unit (unit = {unit!r})": scaled,
            f"inverted, other unit (frame = {frame!r}, unit = {unit!r})": invert_transforms(scaled)}


def check_conventions(dataset: Dataset, views: list[View], camera: PinholeCamera, *, method: str = "park") -> dict[str, Any]:
    """Board-in-fixed-frame consistency of each reading of the poses, solved with `method`.

    Returns ``{"readings": {name: {"translation_mm", "rotation_deg", "score"}}, "best": name, "declared_ok": bool}``;
    the score is the larger scatter over its tolerance (:data:`~handeye.calibration.solvers.CONSISTENCY_TRANSLATION_MM`
    plus 1° over the board's distance, and 1°).
    """
    used = [v for v in views if v.used]
    distance = float(np.median([np.linalg.norm(v.T_target2cam[:3, 3]) for v in used]))
    tol_mm = CONSISTENCY_TRANSLATION_MM + np.radians(CONSISTENCY_ROTATION_DEG) * distance
    out: dict[str, Any] = {"method": method, "readings": {}, "tolerance_mm": tol_mm, "tolerance_deg": CONSISTENCY_ROTATION_DEG}
    idx = [k for k, v in enumerate(views) if v.used]
    for name, G in pose_readings(dataset).items():
        try:
            T, _ = solve(method, setup=dataset.setup, Ts_gripper2base=G[idx], views=used, camera=camera)
        except MethodRefused as exc:  # a reading the method declines (another unit, an inversion OpenCV fails on); a defect propagates
            out["readings"][name] = {"translation_mm": None, "rotation_deg": None, "score": None, "refused": str(exc)}
            continue
        mm, deg = pose_spread(target_poses_in_holder(setup=dataset.setup, Ts_gripper2base=G[idx], T_cam2mount=T,
                                           Ts_target2cam=np.stack([v.T_target2cam for v in used])))
        out["readings"][name] = {"translation_mm": mm, "rotation_deg": deg, "score": max(mm / tol_mm, deg / CONSISTENCY_ROTATION_DEG)}
    # a reading the solver refuses (units that disagree, no rotation found) does not fit: score ∞
    scored = {k: (np.inf if v["score"] is None else v["score"]) for k, v in out["readings"].items()}
    best = min(scored, key=scored.get)
    out["best"] = best if np.isfinite(scored[best]) else None
    declared = scored["declared"]
    out["declared_ok"] = bool(out["best"] is None or best == "declared"
                              or not (scored[best] * CONVENTION_FACTOR <= declared and declared > 1.0))
    return out


def convention_message(conventions: dict[str, Any], dataset: Dataset) -> str:
    """What to tell a user whose declared reading of the poses fits far worse than another."""
    def fit(r: dict[str, Any]) -> str:
        if r["score"] is None:
            return f"does not solve ({r['refused'][:120]})"
        return f"scatters by {r['translation_mm']:.1f} mm / {r['rotation_deg']:.2f}°"

    best = conventions["best"]
    return (f"the robot poses fit far better read as {best}: the board's pose in its holder frame {fit(conventions['readings'][best])}, "
            f"while as declared (unit = {dataset.declared.get('unit')!r}, frame = {dataset.declared.get('frame')!r}) it "
            f"{fit(conventions['readings']['declared'])} — fix [poses] in dataset.toml, or pass --force to go on")


# ------------------------------------------------------------------ uncertainty
def sigma_multiplier(dof: float) -> float:
    """Half-width, in estimated σ, of a per-axis interval of probability :data:`INTERVAL_PROBABILITY`.

    A σ estimated with ν degrees of freedom is itself uncertain: ``error / σ̂`` follows Student's t with ν
    degrees of freedom, not a Gaussian, so ±3σ̂ holds 99.73 % only for ν → ∞.  With 8 views (ν ≈ 5 for a
    20-resample bootstrap, :func:`bootstrap_dof`) ±3σ̂ holds about 97 % per axis and 83 % on all six axes at
    once; the t quantile (5.42 at ν = 5.1, 4.09 at ν = 9, 3.45 at ν = 19, 3.08 at ν = 100, 3.00 for ν = ∞) keeps
    99.73 %.
    """
    if np.isnan(dof) or dof <= 0:
        raise ValueError(f"`dof`: expected a positive number of degrees of freedom (inf for a known σ), got {dof!r}")
    if np.isinf(dof):
        return float(norm_distribution.ppf(0.5 + INTERVAL_PROBABILITY / 2))
    return float(t_distribution.ppf(0.5 + INTERVAL_PROBABILITY / 2, dof))


def bootstrap_dof(n_views: int, resamples: int) -> float:
    """Degrees of freedom of a bootstrap σ from `resamples` refits over `n_views` views.

    Two independent errors: the views are one sample of n (the bootstrap's σ² scatters like a sample variance,
    ν = n − 1) and B resamples estimate its σ² with the scatter of ν = B − 1.  Their relative variances add,
    2/ν = 2/(n − 1) + 2/(B − 1) (Satterthwaite, first order).  On the simulated data sets the bootstrap σ of one
    axis varied by 35 % (coefficient of variation) over ten seeded 8-view runs, 20 resamples each: ν ≈ 4 against
    the 5.1 this gives (tests/realdata/test_calibrate_coverage.py).
    """
    if n_views < 2 or resamples < 2:
        raise ValueError(f"`n_views`, `resamples`: expected at least 2 of each, got {n_views!r} and {resamples!r}")
    return 1.0 / (1.0 / (n_views - 1) + 1.0 / (resamples - 1))


def uncertainty_from_full_model(fit: FullModelFit, *, dof: int, n_views: int | None = None) -> dict[str, Any]:
    """1σ of ``T_cam2mount`` per axis from ``ba_full``'s posterior, scaled by its residuals when they exceed the model.

    The posterior covariance of X (the Jacobian of the whitened model, :attr:`FullModelFit.x_covariance`) is
    multiplied by ``max(1, χ²/dof)`` — the Birge ratio: a fit whose whitened residuals are larger than the declared
    pixel σ and arm priors allow has errors the model leaves out, and the covariance grows with them — and carried
    to ``T_cam2mount = X⁻¹`` (:func:`~handeye.calibration.uncertainty.covariance_of_inverse`).  This σ models
    every view's arm error, which a bundle adjustment that takes the arm as exact does not: on a simulated arm
    of 0.005° jitter that one's Jacobian claimed 0.017° about the optical axis where its error was 0.3°.

    The σ's degrees of freedom (``dof`` in the result, for ``k_sigma``) are the fit's, `dof`, while the fit passes its
    χ² test (:data:`CORRECTION_QUANTILE`).  When it fails, the excess that scales the covariance is error the model
    leaves out, and what the model leaves out on real data is mostly shared by a view's points (intrinsics,
    distortion): its size is then known from the `n_views` views rather than from the thousands of residuals, and
    ``k_sigma`` takes n − 1 degrees of freedom.
    """
    if isinstance(dof, bool) or not isinstance(dof, (int, np.integer)) or dof < 1:
        raise ValueError(f"`dof`: expected the fit's degrees of freedom, a positive integer (full_fit_dof), got {dof!r}")
    ratio = float(fit.chi2) / dof
    scale = max(1.0, ratio)
    cov = covariance_of_inverse(scale * fit.x_covariance.cov, T=fit.T_gripper2cam)
    sd = np.sqrt(np.diag(cov))
    scaled = (f", scaled by χ²/dof = {ratio:.2f} (the residuals exceed the declared pixel σ and arm priors)" if ratio > 1
              else f" (χ²/dof = {ratio:.2f}: the residuals are within the model, no scaling)")
    nu = dof
    if n_views is not None and n_views >= 2 and fit.chi2 > chi2_distribution.ppf(CORRECTION_QUANTILE, dof):
        nu = n_views - 1
        scaled += f"; the fit fails its χ² test, so the scale rests on the {n_views} views ({nu} degrees of freedom)"
    return {"rotation_deg_1sigma": np.degrees(sd[:3]).tolist(), "translation_mm_1sigma": sd[3:].tolist(),
            "source": f"{FULL_BA}'s posterior covariance{scaled}", "dof": int(nu), "fit_dof": int(dof), "k_sigma": sigma_multiplier(nu)}


def interval_from(model: dict[str, Any], bootstrap: dict[str, Any]) -> dict[str, Any]:
    """The answer's per-axis half-widths of probability :data:`INTERVAL_PROBABILITY`: the wider of the two estimates'.

    Each estimate gives ``k_sigma · σ`` per axis (:func:`sigma_multiplier`); an estimate without σ is left out
    (``calibrate`` leaves the full model out when another method's answer is recommended: its σ is ``ba_full``'s).
    The two fail in different ways — the model's when the data hold errors it does not describe, the bootstrap's
    when the views are few — so the interval takes the wider per axis.  None when neither has a σ.
    """
    parts, names = [], []
    for name, u in (("full model", model), ("bootstrap", bootstrap)):
        if u.get("rotation_deg_1sigma") is None:
            continue
        k = u["k_sigma"]
        parts.append(k * np.concatenate([u["rotation_deg_1sigma"], u["translation_mm_1sigma"]]))
        names.append(f"{name} ±{k:.2f}σ")
    if not parts:
        return {"rotation_deg": None, "translation_mm": None, "probability": INTERVAL_PROBABILITY, "source": "no σ to give an interval"}
    w = np.max(parts, axis=0)
    return {"rotation_deg": w[:3].tolist(), "translation_mm": w[3:].tolist(), "probability": INTERVAL_PROBABILITY,
            "source": "the wider per axis of " + " and ".join(names) if len(names) > 1 else names[0]}


def uncertainty_from_bootstrap(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
                               T_ref: Array, rng: np.random.Generator, resamples: int = 100,
                               p_touch_base_mm: Array | None = None, touch_sigma_mm: float | None = None,
                               board_ref: Array | None = None, priors: FullModelPriors | None = None) -> dict[str, Any]:
    """1σ of ``T_cam2mount`` per axis from refitting `name` on views resampled with replacement.

    For the paper's methods (:data:`~handeye.calibration.names.TRANSLATION_METHODS`), which take the
    translation from the touched origin, each resample also redraws the touch, ``p_touch_base_mm + σ·N(0, I₃)``
    with σ = `touch_sigma_mm` (``[touch] sigma_mm``): resampling views alone keeps the one touch, and its error,
    in every resample, so the spread would leave out the error that dominates the translation.  Without a
    declared σ the touch is kept fixed and the source says so.  They also read *moves* between views, and a view
    drawn twice is a move of length zero: their resamples keep each drawn view once (on average 63 % of the
    views, in their order).  The paper's own method and ``paper_polar`` use the first two moves of whatever views
    they get, so each resample shows them a different pair of moves — the scatter of their answer over the
    design's moves, which resampling with repeats hid (tests/realdata/test_calibrate_coverage.py: with repeats and a
    fixed touch, 8 of 10 seeded runs covered the truth, the misses both paper_polar's; now all 10).
    """
    n, errs, failed = len(views), [], 0
    uses_touch = name in TRANSLATION_METHODS and p_touch_base_mm is not None
    redraw = uses_touch and touch_sigma_mm is not None and touch_sigma_mm > 0
    for _ in range(resamples):
        pick = np.sort(rng.integers(0, n, n))
        if name in TRANSLATION_METHODS:
            pick = np.unique(pick)  # a repeated view is a zero-length move, which the paper's methods cannot use
        touch = p_touch_base_mm + touch_sigma_mm * rng.standard_normal(3) if redraw else p_touch_base_mm
        try:
            T, _ = solve(name, setup=setup, Ts_gripper2base=Ts_gripper2base[pick], views=[views[i] for i in pick], camera=camera,
                         p_touch_base_mm=touch, priors=priors,
                         init=(T_ref, board_ref) if name in (ROBUST_BA, FULL_BA) and board_ref is not None else None)
        except (MethodRefused, np.linalg.LinAlgError):  # a resample the method declines, or a singular one; a defect propagates
            failed += 1
            continue
        errs.append(x_error(estimate=T, truth=T_ref))
    if len(errs) < 2:
        return {"rotation_deg_1sigma": None, "translation_mm_1sigma": None, "source": f"bootstrap over views: {failed} of {resamples} failed"}
    errs = np.array(errs)
    dof = bootstrap_dof(n, len(errs))
    touch_note = ""
    if uses_touch:
        touch_note = (f"; the touched origin redrawn with its declared σ = {touch_sigma_mm:g} mm per axis" if redraw else
                      "; the touched origin kept fixed (no [touch] sigma_mm declared): its error is not included")
    return {"rotation_deg_1sigma": np.degrees(errs[:, :3].std(axis=0, ddof=1)).tolist(),
            "translation_mm_1sigma": errs[:, 3:].std(axis=0, ddof=1).tolist(),
            "source": f"bootstrap over views ({len(errs)} resamples of {n} views with {name}; {failed} degenerate resamples dropped{touch_note})",
            "dof": round(dof, 2), "k_sigma": sigma_multiplier(dof)}


def sigma_disagreement(model: dict[str, Any], bootstrap: dict[str, Any], *, probability: float = CORRECTION_QUANTILE) -> str | None:
    """A warning when one estimator's bootstrap σ exceeds its full-model σ by more than the bootstrap's scatter allows, else None.

    Both σ describe ``ba_full``'s answer (call it only when ``ba_full`` is recommended: another method's bootstrap is
    larger by its efficiency, not by a model error).  A bootstrap σ with ν degrees of freedom (:func:`bootstrap_dof`)
    scatters about the true σ as ``√(χ²_ν/ν)``, so a ratio above ``√(χ²_ν(p)/ν)`` on any axis (p = `probability`, per
    axis) means the views differ from one another by more than the model's pixel σ and arm priors explain.
    """
    if model.get("rotation_deg_1sigma") is None or bootstrap.get("rotation_deg_1sigma") is None:
        return None
    sm = np.concatenate([model["rotation_deg_1sigma"], model["translation_mm_1sigma"]])
    sb = np.concatenate([bootstrap["rotation_deg_1sigma"], bootstrap["translation_mm_1sigma"]])
    nu = float(bootstrap["dof"])
    limit = float(np.sqrt(chi2_distribution.ppf(probability, nu) / nu))
    ratio = np.divide(sb, sm, out=np.zeros_like(sb), where=sm > 0)  # an axis the model holds exactly has no ratio
    k = int(np.argmax(ratio))
    if ratio[k] <= limit:
        return None
    axis = ["rotation about x", "rotation about y", "rotation about z", "translation in x", "translation in y", "translation in z"][k]
    return (f"uncertainty: the bootstrap's σ of {FULL_BA} is {ratio[k]:.1f}× its posterior σ ({axis}), more than the {limit:.2f}× the "
            f"bootstrap's own scatter allows ({100 * probability:g} %, {nu:.1f} degrees of freedom): the views differ by more than the "
            "pixel σ and the arm's priors explain — the interval takes the bootstrap's width; check the intrinsics, the distortion "
            "model and the [robot] figures")


def model_uncertainty(dataset: Dataset, used: list[View], Ts_gripper2base: Array, camera: PinholeCamera, priors: FullModelPriors,
                      full: MethodResult | None) -> dict[str, Any]:
    """The full model's σ (:func:`uncertainty_from_full_model`) from ``ba_full``'s result among the methods, fitting it when absent."""
    no = lambda why: {"rotation_deg_1sigma": None, "translation_mm_1sigma": None, "source": why}  # noqa: E731
    if full is not None and full.fit is None:
        return no(f"full model not possible: {full.refused}")
    if full is not None:
        fit = full.fit
    else:  # one other method was asked for: the full model is fitted for the uncertainty alone
        try:
            _, _, fit = solve_full_model(setup=dataset.setup, Ts_gripper2base=Ts_gripper2base, views=used, camera=camera, priors=priors,
                                         p_touch_base_mm=dataset.p_touch_base_mm)
        except (MethodRefused, np.linalg.LinAlgError) as exc:  # a defect propagates
            return no(f"full model not possible: {exc}")
    dof = full_fit_dof(used, setup=dataset.setup, priors=priors, p_touch_base_mm=dataset.p_touch_base_mm)
    return uncertainty_from_full_model(fit, dof=dof, n_views=len(used))


# ------------------------------------------------------------------ the pipeline
@dataclass
class CalibrationResult:
    """Everything ``calibrate`` found (see :meth:`to_dict` for the JSON)."""

    dataset: Dataset
    views: list[View]
    camera: PinholeCamera
    intrinsics_source: str
    intrinsics_rms_px: float | None
    observability: Any
    conventions: dict[str, Any]
    methods: list[MethodResult]
    recommended: str
    why: str
    uncertainty: dict[str, Any]
    warnings: list[str]
    symmetry_summary: str = ""
    robot_corrections: dict[str, Any] | None = None

    @property
    def setup(self) -> str:
        return self.dataset.setup

    @property
    def best(self) -> MethodResult:
        return next(m for m in self.methods if m.name == self.recommended)

    def to_dict(self) -> dict[str, Any]:
        """The JSON ``calibrate --json`` writes (mm and degrees unless a name says otherwise).

        * ``setup``, ``recommended``, ``why`` (the criterion and the runner-up);
        * ``T_cam2gripper`` / ``T_gripper2cam`` (eye-in-hand) or ``T_cam2base`` / ``T_base2cam`` (eye-to-hand), 4 × 4;
          ``quaternion_xyzw`` and ``translation_m`` of the first;
        * ``uncertainty``: ``rotation_deg_1sigma``, ``translation_mm_1sigma`` (per axis, the full model's posterior,
          :func:`uncertainty_from_full_model`), ``source``, ``dof`` (of the σ), ``fit_dof``, ``k_sigma`` (the 99.73 %
          multiplier);
          ``bootstrap`` (the same keys for the bootstrap of the recommended method, :func:`uncertainty_from_bootstrap`);
          ``interval_99_7``: ``rotation_deg``, ``translation_mm`` (per-axis half-widths, the wider of the two k·σ),
          ``probability``, ``source`` (:func:`interval_from`);
        * ``methods``: per method ``name``, its transform, ``holdout_reprojection_px``, ``holdout_translation_mm``,
          ``holdout_rotation_deg``, ``consistency_translation_mm``, ``consistency_rotation_deg``, ``refused``;
        * ``views``: per image ``image``, ``used``, ``reason``, ``reprojection_px``, ``symmetry``, ``flag``,
          ``robot_correction_flag``;
        * ``intrinsics`` (``fx``, ``fy``, ``cx``, ``cy``, ``dist``, ``source``, ``rms_px``), ``observability``
          (``classification``, ``summary``), ``conventions`` (:func:`check_conventions`), ``robot_corrections``
          (:func:`robot_corrections`, or null), ``warnings``.
        """
        T = self.best.T_cam2mount
        q = Rotation.from_matrix(T[:3, :3]).as_quat(canonical=True)  # x, y, z, w with w ≥ 0 (q and -q: one rotation)
        names = setup_named(self.setup).hand_eye_names
        cam = self.camera
        return {
            "setup": self.setup, "recommended": self.recommended, "why": self.why,
            names[0]: np.round(T, 6).tolist(), names[1]: np.round(invert_transform(T), 6).tolist(),
            "quaternion_xyzw": np.round(q, 9).tolist(), "translation_m": np.round(T[:3, 3] / 1000.0, 9).tolist(),
            "uncertainty": self.uncertainty,
            "methods": [m.to_dict(self.setup) for m in self.methods],
            "views": [v.to_dict() for v in self.views],
            "intrinsics": {"fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy, "dist": list(cam.dist), "source": self.intrinsics_source,
                           "rms_px": self.intrinsics_rms_px},
            "observability": {"classification": self.observability.classification, "summary": self.observability.summary},
            "conventions": self.conventions,
            "robot_corrections": self.robot_corrections,
            "warnings": list(self.warnings),
        }


#: Threads that read and detect images at once: OpenCV's decoding and detection release the GIL, so two
#: threads keep both cores of a two-core machine busy; more would only queue.
DETECTION_THREADS = 2


def detect_views(dataset: Dataset, target: Target, *, threads: int = DETECTION_THREADS) -> list[View]:
    """Detect the target in every image (`threads` at a time, results in the images' order); a view without it is kept with the reason."""
    from concurrent.futures import ThreadPoolExecutor

    def one(path) -> View:
        name = dataset.view_name(path)  # relative to the data set's folder: unique, and the same in every report
        det = opencv.detect_target(opencv.read_gray(path), target, name=name)
        if det.found:
            return View(image=name, used=True, image_points=det.image_points, object_points=det.object_points)
        return View(image=name, used=False, reason=det.reason)

    if threads <= 1:
        return [one(path) for path in dataset.images]
    with ThreadPoolExecutor(max_workers=threads) as pool:
        return list(pool.map(one, dataset.images))


def intrinsics_for(dataset: Dataset, views: list[View], warn: list[str]) -> tuple[PinholeCamera, str, float | None]:
    """The declared intrinsics, or a Zhang calibration from the used views (with coverage warnings)."""
    width, height = dataset.image_size()
    given = dataset.pinhole_camera()
    if given is not None:
        return given, "given", None
    used = [v for v in views if v.used]
    camera, rms, per_view = opencv.intrinsics_from_points([v.image_points for v in used], [v.object_points for v in used], (width, height))
    cells = np.zeros((4, 4), dtype=bool)
    for v in used:
        u = np.clip((v.image_points[:, 0] / width * 4).astype(int), 0, 3)
        w = np.clip((v.image_points[:, 1] / height * 4).astype(int), 0, 3)
        cells[w, u] = True
    if cells.mean() < 0.75:
        warn.append(f"intrinsics: the views cover {cells.sum()} of 16 image cells (4 × 4); the distortion is poorly determined "
                    "near the uncovered edges — add views with the target near the image borders")
    if len(used) < 10:
        warn.append(f"intrinsics: {len(used)} views for a 5-coefficient distortion model (OpenCV's default); 10–20 views "
                    "spread over the image are usual — or give the intrinsics in [camera]")
    for v, e in zip(used, per_view):
        if e > 3 * np.median(per_view) and e > 0.5:
            warn.append(f"intrinsics: view {v.image} reprojects at {e:.2f} px RMS, > 3× the median ({np.median(per_view):.2f} px)")
    return camera, "zhang", rms


@dataclass
class Measurements:
    """Steps 2–4 of the pipeline on a data set: the views with their detections and PnP poses, and the intrinsics.

    Attributes
    ----------
    views : list of View
        Every image, used or not (with the reason); the used ones with ``image_points``, ``object_points`` (in the
        ordering resolved across views), ``T_target2cam`` (target → camera, mm) and ``reprojection_px``.
    camera : PinholeCamera
    intrinsics_source : {"given", "zhang"}
    intrinsics_rms_px : float or None
        Zhang's RMS (None when given).
    symmetry_summary : str
        The table of :func:`handeye.vision.targets.resolve_symmetries` ("" for a target without symmetries).
    warnings : list of str
    Ts_gripper2base : ndarray, shape (n_used, 4, 4)
        The robot poses of the used views, gripper → base, mm.
    """

    views: list[View]
    camera: PinholeCamera
    intrinsics_source: str
    intrinsics_rms_px: float | None
    symmetry_summary: str
    warnings: list[str]
    Ts_gripper2base: Array

    @property
    def used(self) -> list[View]:
        return [v for v in self.views if v.used]


def measure_views(dataset: Dataset, *, stage: Callable[[str], None] | None = None) -> Measurements:
    """Detect the target in every image, calibrate or take the intrinsics, solve every view's PnP and resolve the orderings.

    `stage`, if given, is told the name of each step as it starts (``calibrate``'s progress bar).

    Raises
    ------
    DegenerateMotionError
        Fewer than 3 usable views (naming each skipped image's reason).
    """
    stage = stage or (lambda label: None)
    target = dataset.target
    warn: list[str] = []
    stage(f"detecting the target in {dataset.n_views} images")
    views = detect_views(dataset, target)
    used = [v for v in views if v.used]
    if len(used) < 3:
        raise DegenerateMotionError(f"`{dataset.root}`: expected the target in at least 3 images, found it in {len(used)} of {len(views)}: "
                                    + "; ".join(f"{v.image}: {v.reason}" for v in views if not v.used))
    stage("intrinsics and the board pose of every view" if dataset.camera is None else "the board pose of every view")
    camera, source, rms = intrinsics_for(dataset, views, warn)
    for v in used:
        v.T_target2cam = opencv.extrinsics_from_points(v.image_points, v.object_points, camera)
        v.reprojection_px = opencv.reprojection_rms(v.image_points, v.object_points, camera, v.T_target2cam)
    idx = [k for k, v in enumerate(views) if v.used]
    G = np.array(dataset.Ts_gripper2base)[idx]
    # symmetric orderings, consistently across views
    symmetries = target_symmetries(target)
    summary = ""
    if len(symmetries) > 1:
        res = resolve_symmetries(np.stack([v.T_target2cam for v in used]), G, symmetries, eye_in_hand=setup_named(dataset.setup).camera_on_gripper)
        sym_by_name = {s.name: s for s in symmetries}
        for v, c in zip(used, res.choices):
            v.symmetry = c.symmetry
            if c.symmetry != "identity":
                P = sym_by_name[c.symmetry]
                v.object_points = (np.c_[v.object_points, np.ones(len(v.object_points))] @ np.linalg.inv(P.T_sym2target).T)[:, :3]
                v.T_target2cam = opencv.extrinsics_from_points(v.image_points, v.object_points, camera)
            if c.status not in ("reference", "resolved"):
                warn.append(f"target ordering of {v.image}: {c.status} ({c.method}, mismatch {c.mismatch_deg:.2f}°)")
        summary = res.summary()
    return Measurements(views=views, camera=camera, intrinsics_source=source, intrinsics_rms_px=rms, symmetry_summary=summary,
                        warnings=warn, Ts_gripper2base=G)


def calibrate_dataset(dataset: Dataset, *, method: str = "auto", force: bool = False, rng: np.random.Generator,
                      bootstrap: int = 100, criterion: str = DEFAULT_CRITERION, progress: bool = False) -> CalibrationResult:
    """Run the whole pipeline of the module docstring on a loaded data set.

    `criterion` is what ``auto`` ranks by (:data:`CRITERIA`): the held-out board-pose error (mm, the default)
    or the held-out reprojection error (px).  `progress`: a bar of the stages on stderr
    (:func:`handeye.core.console.progress_bar`: only when stderr is a terminal).

    Raises
    ------
    ConventionError
        Another reading of the poses fits far better than the declared one (unless `force`).
    DegenerateMotionError
        Fewer than 3 usable views, or no method can be run.
    """
    if criterion not in CRITERIA:
        raise ValueError(f"`criterion`: expected one of {', '.join(CRITERIA)}, got {criterion!r}")
    if isinstance(bootstrap, bool) or not isinstance(bootstrap, (int, np.integer)) or bootstrap < 2:
        raise ValueError(f"`bootstrap`: expected a whole number of resamples ≥ 2 (a σ needs two), got {bootstrap!r}")
    names = method_names(dataset)
    if method != "auto":
        if method not in names:
            raise ValueError(f"`method`: expected 'auto' or one of {', '.join(names)}, got {method!r}")
        names = [method]
    # the stages: detection, PnP, conventions, one per method, the robot-pose corrections, the bootstrap
    with progress_bar(desc="calibrate", total=5 + len(names), unit="step", enabled=progress, leave=False) as bar:
        return _calibrate_stages(dataset, names, method=method, force=force, rng=rng, bootstrap=bootstrap, criterion=criterion,
                                 stage=_stage_reporter(bar))


def method_names(dataset: Dataset) -> list[str]:
    """The methods ``calibrate`` runs on `dataset`: the paper's three with a touch (eye-in-hand), OpenCV's seven, the two BAs."""
    names = list(SOLVERS) + [ROBUST_BA, FULL_BA]
    if dataset.p_touch_base_mm is not None and setup_named(dataset.setup).touch_possible:
        names = list(TRANSLATION_METHODS[:3]) + names
    return names


def _stage_reporter(bar: Any) -> Callable[[str | None], None]:
    """``stage(label)``: the previous stage is done (the bar advances), `label` starts (None: the last one ended)."""
    started: list[str] = []

    def stage(label: str | None) -> None:
        if started:
            bar.update()
        if label is not None:
            started.append(label)
            bar.set_description_str(f"calibrate: {label}")

    return stage


def _calibrate_stages(dataset: Dataset, names: list[str], *, method: str, force: bool, rng: np.random.Generator, bootstrap: int,
                      criterion: str, stage: Callable[[str | None], None]) -> CalibrationResult:
    """:func:`calibrate_dataset` once its arguments are checked, telling `stage` each step as it starts."""
    measured = measure_views(dataset, stage=stage)
    views, used, camera, G = measured.views, measured.used, measured.camera, measured.Ts_gripper2base
    source, rms, summary, warn = measured.intrinsics_source, measured.intrinsics_rms_px, measured.symmetry_summary, list(measured.warnings)
    stage("checking the conventions of the poses")
    conventions = check_conventions(dataset, views, camera)
    if not conventions["declared_ok"]:
        msg = convention_message(conventions, dataset)
        if not force:
            raise ConventionError(msg)
        warn.append("forced: " + msg)
    report = observability_report(Ts_gripper2base=setup_named(dataset.setup).carriers(G))
    if report.classification != "healthy":
        warn.append(f"observability: {report.summary}")
    poor = rotation_richness_warning(G, [v.image for v in used])
    if poor:
        warn.append(poor)
    priors = full_model_priors(dataset, used, warn)  # ba_full's, and the full model's uncertainty whatever the method
    results = []
    for m in names:
        stage(f"{m} and its {len(used)} leave-one-out refits")
        results.append(evaluate(m, setup=dataset.setup, Ts_gripper2base=G, views=used, camera=camera,
                                p_touch_base_mm=dataset.p_touch_base_mm, priors=priors))
    stage(f"{FULL_BA}'s robot-pose corrections")
    corrections = None
    full = next((m for m in results if m.name == FULL_BA and m.fit is not None), None)
    if full is not None:
        corrections = robot_corrections(full.fit, setup=dataset.setup, Ts_gripper2base=G, views=used, camera=camera, priors=priors,
                                        p_touch_base_mm=dataset.p_touch_base_mm)
        many = corrections["abandoned"]  # the priors do not fit these data: one warning, not one per view
        for v, row in zip(used, corrections["views"]):
            if row["flagged"]:
                v.correction_flag = (f"{FULL_BA} moves this robot pose by {row['position_norm_mm']:.3f} mm / {row['rotation_norm_deg']:.4f}°, "
                                     f"Mahalanobis distance {row['mahalanobis']:.1f} under the declared arm (limit {corrections['mahalanobis_limit']:.2f})")
                if not many:
                    warn.append(f"view {v.image}: {v.correction_flag}")
        if not corrections["fit_ok"]:
            warn.append(f"{FULL_BA}: its whitened residuals sum to χ² = {corrections['chi2']:.0f} where {corrections['chi2_dof']} degrees of "
                        f"freedom allow ≤ {corrections['chi2_limit']:.0f} ({100 * CORRECTION_QUANTILE:g} %): the pixel σ and the arm's priors "
                        "together do not explain the data — priors too tight"
                        + (" (the corrections are then held small, not flagged)" if not corrections["flagged"] else "")
                        + " or a camera model that leaves errors")
        if many:
            med = float(np.median([r["mahalanobis"] for r in corrections["views"]]))
            warn.append(f"{FULL_BA}: {len(corrections['flagged'])} of {len(used)} views need robot-pose corrections beyond what the declared arm "
                        f"allows (median Mahalanobis distance {med:.1f}, limit {corrections['mahalanobis_limit']:.2f}): not a few bad views but "
                        "priors that do not fit these data — the declared arm figures are optimistic, or the camera model (intrinsics, "
                        "distortion) leaves errors that the fit can only put on the poses")
    recommended, why = recommend(results, criterion=criterion)
    if method != "auto":
        m = results[0]
        attr, label, unit = CRITERIA[criterion]
        value = getattr(m, attr)
        why = f"{method}: asked for (--method)" + (f"; {label} {value:.2f} {unit} RMS over the left-out views" if value is not None else "")
    best = next(m for m in results if m.name == recommended)
    for k in outlier_views(best.holdout_per_view_px):
        used[k].holdout_flag = f"held-out error {best.holdout_per_view_px[k]:.2f} px is an outlier (median {np.nanmedian(best.holdout_per_view_px):.2f} px)"
        warn.append(f"view {used[k].image}: {used[k].holdout_flag}")
    stage(f"the uncertainty ({bootstrap} bootstrap resamples of {recommended})")
    unc = model_uncertainty(dataset, used, G, camera, priors, full=next((m for m in results if m.name == FULL_BA), None))
    unc["bootstrap"] = uncertainty_from_bootstrap(recommended, setup=dataset.setup, Ts_gripper2base=G, views=used, camera=camera,
                                                  T_ref=best.T_cam2mount, board_ref=best.T_target2holder, rng=rng, resamples=bootstrap,
                                                  p_touch_base_mm=dataset.p_touch_base_mm, touch_sigma_mm=dataset.touch_sigma_mm,
                                                  priors=priors)
    # the full model's σ describes ba_full's answer: the interval around another method's answer is its own bootstrap's
    unc["interval_99_7"] = interval_from(unc if recommended == FULL_BA else {}, unc["bootstrap"])
    if recommended == FULL_BA:
        disagreement = sigma_disagreement(unc, unc["bootstrap"])
        if disagreement:
            warn.append(disagreement)
    if recommended in TRANSLATION_METHODS and dataset.touch_sigma_mm is None:
        warn.append(f"uncertainty: {recommended} takes X's translation from the touched origin, whose error is not in the bootstrap: "
                    "declare it as [touch] sigma_mm (1σ per axis, mm)")
    stage(None)
    return CalibrationResult(dataset=dataset, views=views, camera=camera, intrinsics_source=source, intrinsics_rms_px=rms,
                             observability=report, conventions=conventions, methods=results, recommended=recommended, why=why,
                             uncertainty=unc, warnings=warn, symmetry_summary=summary, robot_corrections=corrections)


def format_result(result: CalibrationResult) -> str:
    """The console summary, :data:`~handeye.core.console.WIDTH` columns wide (longer sentences wrapped, never cut).

    Views are named by their image's path relative to the data set's folder (:attr:`View.image`).
    """
    d = result.to_dict()
    key = setup_named(result.setup).hand_eye_names[0]
    n_used = sum(v.used for v in result.views)
    lines = [f"handeye calibrate — {result.dataset.root.name}: {result.setup.replace('_', '-')}, {n_used} of {len(result.views)} views used",
             f"intrinsics ({result.intrinsics_source}): fx {result.camera.fx:.2f}, fy {result.camera.fy:.2f}, cx {result.camera.cx:.2f}, "
             f"cy {result.camera.cy:.2f}" + (f"; Zhang RMS {result.intrinsics_rms_px:.3f} px" if result.intrinsics_rms_px is not None else ""),
             f"observability: {result.observability.summary}", "",
             f"{'method':16s} {'held-out px':>11s} {'held-out mm':>11s} {'held-out °':>10s} {'spread mm':>9s} {'spread °':>8s}"]
    f = lambda x, n=3: "—" if x is None or not np.isfinite(x) else f"{x:.{n}f}"  # noqa: E731
    for m in result.methods:
        if m.refused:
            lines += textwrap.wrap(f"{m.name:16s} refused: {m.refused}", width=WIDTH, subsequent_indent=" " * 17,
                                   break_long_words=False, break_on_hyphens=False)  # continuations under "refused"
            continue
        # held-out px to 0.01 px: on a simulated set the 3rd decimal moved by 3 units when every corner moved
        # by 1e-4 px (docs/reproducibility.md), 10× the largest difference seen between two CPUs
        lines.append(f"{m.name:16s} {f(m.holdout_reprojection_px, 2):>11s} {f(m.holdout_translation_mm, 2):>11s} {f(m.holdout_rotation_deg):>10s} "
                     f"{f(m.consistency_translation_mm, 2):>9s} {f(m.consistency_rotation_deg):>8s}")
    T = np.asarray(d[key])
    u, b = d["uncertainty"], d["uncertainty"]["bootstrap"]
    fmt3 = lambda v: "—" if v is None else "[" + ", ".join(f"{x:.3g}" for x in v) + "]"  # noqa: E731
    lines += ["", f"recommended: {result.why}", f"{key} (mm):"] + ["    " + " ".join(f"{x + 0.0:10.4f}" for x in row) for row in T]
    vec = lambda v: "[" + ", ".join(f"{x + 0.0:.6f}" for x in v) + "]"  # noqa: E731
    lines += [f"{key} as the JSON holds it:", f"    translation_m   (x, y, z; m)  {vec(d['translation_m'])}",
              f"    quaternion_xyzw (x, y, z, w)  {vec(d['quaternion_xyzw'])}"]
    iv = u["interval_99_7"]
    model = "full model" if result.recommended == FULL_BA else f"full model, {FULL_BA}'s answer"
    boot = "bootstrap" if result.recommended == FULL_BA else f"bootstrap of {result.recommended}"
    lines += [f"1σ rotation (deg, per axis): {fmt3(u['rotation_deg_1sigma'])} ({model}) / {fmt3(b['rotation_deg_1sigma'])} ({boot})",
              f"1σ translation (mm, per axis): {fmt3(u['translation_mm_1sigma'])} ({model}) / {fmt3(b['translation_mm_1sigma'])} ({boot})",
              (f"{100 * iv['probability']:.2f} % per axis: rotation ±{fmt3(iv['rotation_deg'])}°, translation ±{fmt3(iv['translation_mm'])} mm "
               f"({iv['source']}" + (f"; the bootstrap's σ has {b['dof']:.1f} degrees of freedom" if b.get("dof") is not None else "") + ")"
               if iv["rotation_deg"] is not None else f"{100 * iv['probability']:.2f} % per axis: {iv['source']}")]
    rc = result.robot_corrections
    if rc is not None:
        w = max(len("view"), *(len(row["image"]) for row in rc["views"]))  # whole names: relative to the data set, unique
        lines += ["", f"robot-pose corrections inferred by {FULL_BA} (prior σ {rc['sigma_position_mm']:.3g} mm, {rc['sigma_rotation_deg']:.3g}° "
                      f"per axis; pixel σ {rc['pixel_sigma_px']:.3g} px from the PnP residuals):",
                  f"  {'view':{w}s} {'|δp| mm':>8s} {'|δω| °':>8s} {'Mahalanobis':>11s}"]
        for row in rc["views"]:
            lines.append(f"  {row['image']:{w}s} {row['position_norm_mm']:8.3f} {row['rotation_norm_deg']:8.4f} "
                         f"{f(row['mahalanobis'], 1):>11s}" + ("  flagged" if row["flagged"] else ""))
        lines.append(f"  {rc['rule']}; {len(rc['flagged'])} of {len(rc['views'])} views flagged")
        lines.append(f"  whole fit: χ² = {rc['chi2']:.0f} for {rc['chi2_dof']} degrees of freedom ({100 * CORRECTION_QUANTILE:g} % limit {rc['chi2_limit']:.0f}): "
                     + ("passes" if rc["fit_ok"] else "fails"))
    skipped = [v for v in result.views if not v.used]
    if skipped:
        lines += ["", "views skipped:"] + [f"  {v.image}: {v.reason}" for v in skipped]
    if result.warnings:
        lines += ["", "warnings:"] + [f"  {w}" for w in result.warnings]
    return fit_width("\n".join(lines))


__all__ = ["CalibrationResult", "ConventionError", "Measurements", "MethodResult", "View", "measure_views", "calibrate_dataset", "check_conventions", "evaluate",
           "full_model_priors", "full_fit_dof", "interval_from", "sigma_disagreement", "model_uncertainty", "pixel_sigma_from_pnp", "bootstrap_dof", "sigma_multiplier",
           "uncertainty_from_bootstrap", "uncertainty_from_full_model", "robot_corrections", "solve_full_model",
           "target_poses_in_holder", "format_result", "mean_transform", "pose_readings", "predicted_target2cam", "recommend", "solve",
           "TargetPoints", "target_points_for"]
