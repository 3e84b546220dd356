"""The methods on a data set's views, through the method registry: one method solved (:func:`solve`), and one
method cross-validated (:func:`evaluate`: all views, the board-in-holder consistency, leave-one-view-out refits —
K-fold beyond :data:`KFOLD_ABOVE` views, :func:`holdout_folds`).

Every method runs as :func:`handeye.calibration.registry.fit_method` runs it, on a
:class:`~handeye.calibration.problem.Problem` made from the views (:func:`problem_from_views`); which methods take
a start (the bundle adjustments, refitted from the all-views answer) is the registry's ``takes_start``.  Frames:
the *mount* (the frame the camera is fixed in) and the *holder* (the frame the target is fixed in),
:mod:`handeye.realdata.calibrate`; mm and radians.
"""

from __future__ import annotations

import numpy as np

from ...calibration.full_model import FullModelFit, FullModelPriors
from ...calibration.problem import Fit, Problem, TargetPoints, board_from_views
from ...calibration.registry import fit_method, method_spec
from ...calibration.solvers import pose_spread
from ...core.metrics import x_error
from ...core.setups import setup_named
from ...core.transforms import invert_transform, mean_transform
from ...core.validation import Array, MethodRefused
from ...vision import opencv
from ...world.camera import PinholeCamera
from .records import MethodResult, View

#: The robust bundle adjustment's name among the methods.
ROBUST_BA = "ba_reprojection"
#: Robust loss scale of the bundle adjustment, px: residuals beyond ~1 px (a bad view, a wrong point) are
#: down-weighted (soft L1), below it the loss is quadratic.
ROBUST_SCALE_PX = 1.0
#: The full-model bundle adjustment's name among the methods.
FULL_BA = "ba_full"


def problem_from_views(*, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera | None = None,
                       p_touch_base_mm: Array | None = None, priors: FullModelPriors | None = None) -> Problem:
    """The registry's :class:`~handeye.calibration.problem.Problem` for a data set's used views.

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
        Where the camera is mounted.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The robot poses of the views, gripper → base, mm (checked by the loader).
    views : list of View
        The n used views: their image and target points and PnP poses ``T_target2cam``.
    camera : PinholeCamera, optional
        The intrinsics the bundle adjustments reproject with.
    p_touch_base_mm : ndarray, shape (3,), optional
        The touched target origin in the base frame, mm (the paper's protocol).
    priors : FullModelPriors, optional
        The full model's σ of every error source (``ba_full``).

    Returns
    -------
    Problem
        With calibrate's protocol for real views: the robust scale :data:`ROBUST_SCALE_PX` and the view names.
    """
    return Problem(setup=setup_named(setup), Ts_gripper2base=Ts_gripper2base, Ts_target2cam=np.stack([v.T_target2cam for v in views]),
                   image_points=[v.image_points for v in views], object_points=[v.object_points for v in views], camera=camera,
                   p_base_touched=p_touch_base_mm, priors=priors, robust_scale_px=ROBUST_SCALE_PX, view_names=tuple(v.image for v in views))


def _start(init: tuple[Array, Array] | None) -> Fit | None:
    return None if init is None else Fit(init[0], invert_transform(init[0]), init[1])


def solve(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
          p_touch_base_mm: Array | None = None, init: tuple[Array, Array] | None = None,
          priors: FullModelPriors | None = None) -> tuple[Array, Array]:
    """One method on the given views: ``(T_cam2mount, T_target2holder)`` (the board in its holder frame).

    Parameters
    ----------
    name : str
        A registered method (:func:`handeye.calibration.registry.method_names`).
    setup, Ts_gripper2base, views, camera, p_touch_base_mm, priors
        As :func:`problem_from_views`.
    init : tuple of (ndarray (4, 4), ndarray (4, 4)), optional
        A start ``(T_cam2mount, T_target2holder)`` for the methods that take one, e.g. the all-views answer when
        refitting without one view (otherwise they start from OpenCV's Park, or the ``centroid`` estimator on the
        paper's protocol).

    Returns
    -------
    T_cam2mount : ndarray, shape (4, 4)
        Camera → mount: ``T_cam2gripper`` eye-in-hand, ``T_cam2base`` eye-to-hand, mm.
    T_target2holder : ndarray, shape (4, 4)
        The board in its holder frame: estimated by the bundle adjustments, averaged over the views otherwise.

    Raises
    ------
    MethodRefused
        The method declines the views (:class:`~handeye.core.validation.DegenerateMotionError`, with the reason,
        when they cannot determine X for it).
    """
    problem = problem_from_views(setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera,
                                 p_touch_base_mm=p_touch_base_mm, priors=priors)
    fit = fit_method(name, problem, _start(init))
    return fit.T_cam2mount, fit.T_target2holder


def solve_full_model(*, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera, priors: FullModelPriors,
                     p_touch_base_mm: Array | None = None, init: tuple[Array, Array] | None = None) -> tuple[Array, Array, FullModelFit]:
    """``ba_full`` on the views, with its fit (:func:`handeye.calibration.fits.fit_ba_full` says the model and its frames).

    Parameters
    ----------
    setup, Ts_gripper2base, views, camera, priors, p_touch_base_mm, init
        As :func:`solve`; `priors` needed.

    Returns
    -------
    T_cam2mount : ndarray, shape (4, 4)
        Camera → mount, mm.
    T_target2holder : ndarray, shape (4, 4)
        The board in its holder frame, as the full model estimates it.
    fit : FullModelFit
        Every parameter, the per-view robot-pose corrections and the posterior.
    """
    problem = problem_from_views(setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera,
                                 p_touch_base_mm=p_touch_base_mm, priors=priors)
    fit = fit_method(FULL_BA, problem, _start(init))
    return fit.T_cam2mount, fit.T_target2holder, fit.detail


def target_poses_in_holder(*, setup: str, Ts_gripper2base: Array, T_cam2mount: Array, Ts_target2cam: Array) -> Array:
    """The board in the frame where it is fixed, one per view: base (eye-in-hand) or gripper (eye-to-hand).

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
        Where the camera is mounted.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The robot poses, gripper → base, mm.
    T_cam2mount : ndarray, shape (4, 4)
        The calibration: ``T_cam2gripper`` eye-in-hand, ``T_cam2base`` eye-to-hand, mm.
    Ts_target2cam : ndarray, shape (n, 4, 4)
        The board in the camera at each view (PnP), mm.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        Eye-in-hand ``T_target2base_i = T_gripper2base_i · T_cam2gripper · T_target2cam_i``; eye-to-hand
        ``T_target2gripper_i = T_gripper2base_i⁻¹ · T_cam2base · T_target2cam_i``.
    """
    return setup_named(setup).targets_in_holder(Ts_gripper2base=Ts_gripper2base, T_cam2mount=T_cam2mount, Ts_target2cam=Ts_target2cam)


def predicted_target2cam(*, setup: str, T_gripper2base: Array, T_cam2mount: Array, T_target2holder: Array) -> Array:
    """The board → camera pose a calibration predicts for a view from its robot pose alone.

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
        Where the camera is mounted.
    T_gripper2base : ndarray, shape (4, 4)
        The view's robot pose, gripper → base, mm.
    T_cam2mount, T_target2holder : ndarray, shape (4, 4)
        The calibration: camera → mount and the board in its holder frame, mm.

    Returns
    -------
    ndarray, shape (4, 4)
        The predicted ``T_target2cam``, mm.
    """
    return setup_named(setup).predicted_target2cam(Ts_gripper2base=np.asarray(T_gripper2base)[None], T_cam2mount=T_cam2mount,
                                                   T_target2holder=T_target2holder)[0]


#: Up to this many views every method is cross-validated leave-one-view-out (n refits); beyond it K-fold
#: (:data:`KFOLDS` refits).  LOO refits every method n times — OpenCV's solvers over all n(n − 1)/2 pairs —, 833 s
#: wall for 200 views on 2 cores (issue 19).  40: the committed real sets (15, 16 views) and every simulated set
#: of the tests and the notebooks (≤ 30 views) keep LOO, so their outputs do not move; at 40 views LOO costs
#: 41 fits of each method, ~7 × K-fold's.
KFOLD_ABOVE = 40
#: K of the K-fold cross-validation beyond :data:`KFOLD_ABOVE` views.  A held-out view is predicted from a fit
#: on (K − 1)/K of the views instead of n − 1: the part of its error that comes from the fit's own error grows
#: as 1/(training views), by n/((K − 1)/K · n) − 1 ≈ 1/(K − 1) relative — 25 % of a term that is itself small
#: beside the view's own PnP scatter once n > 40 (its share ~p/n for p ≈ 6–12 parameters).  Measured on a
#: simulated set of 60 views (benchmarks/bench_calibrate.py --compare-cv, docs/calibrate.md): LOO and 5-fold
#: held-out RMS agree within the scatter of 5-fold over fold assignments.  5 keeps 200 views within a minute.
KFOLDS = 5


def holdout_folds(n_views: int, *, kfold_above: int = KFOLD_ABOVE, folds: int = KFOLDS) -> list[list[int]]:
    """The held-out sets of the cross-validation: one view each up to `kfold_above` views, else `folds` sets.

    Parameters
    ----------
    n_views : int
        Views used (n).
    kfold_above : int
        Beyond this many views, K-fold (:data:`KFOLD_ABOVE`).
    folds : int
        K (:data:`KFOLDS`).

    Returns
    -------
    list of list of int
        The views held out by each refit: ``[[0], [1], …, [n − 1]]`` (leave-one-view-out), or K interleaved sets
        ``[[0, K, 2K, …], [1, K + 1, …], …]`` — views in capture order, so each fold spans the whole capture
        (deterministic: the held-out errors need no random draw, and a re-run gives the same numbers).
    """
    if n_views <= kfold_above:
        return [[j] for j in range(n_views)]
    return [list(range(k, n_views, folds)) for k in range(folds)]


def evaluate(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
             p_touch_base_mm: Array | None = None, priors: FullModelPriors | None = None,
             kfold_above: int = KFOLD_ABOVE, folds: int = KFOLDS) -> MethodResult:
    """A method on all views, its board-in-fixed-frame consistency, and its held-out errors.

    Up to `kfold_above` views the held-out errors are leave-one-view-out; beyond it, K-fold (:func:`holdout_folds`):
    each view is still held out once and predicted from a fit without it, so every per-view and RMS figure
    means the same (:data:`KFOLDS` says how close).

    Parameters
    ----------
    name : str
        A registered method.
    setup, Ts_gripper2base, views, camera, p_touch_base_mm, priors
        As :func:`problem_from_views`.
    kfold_above, folds : int
        As :func:`holdout_folds`.

    Returns
    -------
    MethodResult
        The all-views answer, its board-in-holder spread (mm, °) and the held-out errors (px, mm, °; RMS and per
        view).  A method whose fit carries a detail (``ba_full``'s per-view robot-pose corrections) keeps it in
        ``fit``.  A method that declines the views (:class:`~handeye.core.validation.MethodRefused`) is returned with
        ``refused`` set, and a held-out refit it declines counts as missing for its views; any other exception is
        a defect and propagates.
    """
    out = MethodResult(name)
    problem = problem_from_views(setup=setup, Ts_gripper2base=Ts_gripper2base, views=views, camera=camera,
                                 p_touch_base_mm=p_touch_base_mm, priors=priors)
    try:
        fit = fit_method(name, problem)
    except MethodRefused as exc:
        out.refused = str(exc)
        return out
    out.fit = fit.detail
    start = fit if method_spec(name).takes_start else None
    out.T_cam2mount, out.T_target2holder = fit.T_cam2mount, fit.T_target2holder
    out.consistency_translation_mm, out.consistency_rotation_deg = pose_spread(problem.setup.targets_in_holder(
        Ts_gripper2base=Ts_gripper2base, T_cam2mount=fit.T_cam2mount, Ts_target2cam=problem.Ts_target2cam))
    n = len(views)
    px, mm, deg = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    out.holdout_folds = None if n <= kfold_above else folds
    for held_out in holdout_folds(n, kfold_above=kfold_above, folds=folds):
        try:
            held = fit_method(name, problem.subset(np.setdiff1d(np.arange(n), held_out).tolist()), start)
        except MethodRefused:
            out.holdout_T_cam2mount.append(None)
            continue  # its views count as missing
        out.holdout_T_cam2mount.append(held.T_cam2mount)
        for j in held_out:
            W_pred = predicted_target2cam(setup=setup, T_gripper2base=Ts_gripper2base[j], T_cam2mount=held.T_cam2mount,
                                          T_target2holder=held.T_target2holder)
            px[j] = opencv.reprojection_rms(views[j].image_points, views[j].object_points, camera, W_pred)
            e = x_error(estimate=W_pred, truth=views[j].T_target2cam)
            deg[j], mm[j] = float(np.degrees(np.linalg.norm(e[:3]))), float(np.linalg.norm(e[3:]))
    out.holdout_per_view_px = [float(x) for x in px]
    rms = lambda x: float(np.sqrt(np.nanmean(np.square(x)))) if np.isfinite(x).any() else None  # noqa: E731
    out.holdout_reprojection_px, out.holdout_translation_mm, out.holdout_rotation_deg = rms(px), rms(mm), rms(deg)
    return out


__all__ = ["FULL_BA", "KFOLDS", "KFOLD_ABOVE", "ROBUST_BA", "ROBUST_SCALE_PX", "TargetPoints", "board_from_views", "evaluate", "holdout_folds", "predicted_target2cam",
           "mean_transform", "problem_from_views", "solve", "solve_full_model", "target_poses_in_holder"]
