"""The fit function of every method family, with the one signature ``fit(problem, start=None) -> Fit``.

* :func:`opencv_fit` — one of OpenCV's seven AX = XB / AX = ZB solvers (:mod:`handeye.calibration.solvers`);
* :func:`translation_fit` — the paper's eq. 11 and its generalisations, on pure translations with the touch
  (:func:`~handeye.calibration.estimators.calibrate_translation_design`);
* :func:`fit_ba_reprojection` — the reprojection bundle adjustment over X and the target pose;
* :func:`fit_ba_full` — the full model's bundle adjustment (:func:`~handeye.calibration.full_model.ba_full`).

Each declines what it cannot handle with :class:`~handeye.core.validation.MethodRefused` (its subclass
:class:`~handeye.core.validation.DegenerateMotionError` when the motions cannot determine X); any other
exception is a defect.  :mod:`handeye.calibration.registry` names them and says what each needs.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
Triggs, McLauchlan, Hartley and Fitzgibbon 2000 (bundle adjustment), likewise.
"""

from __future__ import annotations

from collections.abc import Callable

from ..core.transforms import inverse_of_checked, invert_transform
from ..core.validation import POSE_ATOL, DegenerateMotionError, MethodRefused, check_transforms
from .bundle import ba_reprojection_stacked
from .estimators import ba_reprojection_points, calibrate_translation_design
from .full_model import ba_full, board_pose_init, eye_to_hand_lever_arms, is_pure_translation
from .observability import observability_report
from .problem import Fit, Problem, board_from_views, target_points_for
from .solvers import calibrate_opencv, calibrate_opencv_checked, check_pose_pairs, check_solved

#: A fit function: the one signature of every method.
FitFunction = Callable[[Problem, "Fit | None"], Fit]


def opencv_fit(name: str) -> FitFunction:
    """The fit function of OpenCV's solver `name` (:func:`~handeye.calibration.solvers.calibrate_opencv`).

    Parameters
    ----------
    name : str
        The solver, one of :data:`~handeye.calibration.names.SOLVERS`.

    Returns
    -------
    callable
        The method's fit function; `start` is not used (the solvers are closed-form), the target
        pose is not estimated (``T_target2holder`` None).
    """
    def fit(problem: Problem, start: Fit | None = None) -> Fit:
        sol = calibrate_opencv(Ts_gripper2base=problem.Ts_gripper2base, Ts_target2cam=problem.Ts_target2cam, method=name,
                               setup=problem.setup, diagnose=problem.diagnose)
        return Fit(T_cam2mount=sol.T_cam2mount, T_mount2cam=getattr(sol, problem.setup.hand_eye_names[1]))

    fit.__name__ = fit.__qualname__ = f"fit_{name}"
    return fit


def translation_fit(name: str) -> FitFunction:
    """The fit function of the translation estimator `name` (pure translations plus the touch).

    Parameters
    ----------
    name : str
        One of :data:`~handeye.calibration.names.TRANSLATION_METHODS`.

    Returns
    -------
    callable
        ``fit(problem, start=None) -> Fit``: refuses without the touch (which needs the target fixed in the
        base, eye-in-hand); reads `board` and `image_points`, or the views' points put in one order
        (:func:`~handeye.calibration.problem.target_points_for`).  ``paper``'s R is eq. 11 as printed, not
        a rotation: its inverse is taken unchecked.
    """
    def fit(problem: Problem, start: Fit | None = None) -> Fit:
        if not problem.setup.touch_possible:
            raise MethodRefused(f"`setup`: the method {name!r} needs the touched board origin in the base frame, which needs the "
                                f"board fixed in the base (eye-in-hand), got {problem.setup.label}")
        if problem.p_base_touched is None:
            raise MethodRefused(f"`p_base_touched`: the method {name!r} needs the touched board origin (base frame, mm), got None")
        board, corners = problem.board, problem.image_points
        if board is None and problem.object_points is not None:
            board, corners = target_points_for(problem)
        X = calibrate_translation_design(Ts_target2cam=problem.Ts_target2cam, Ts_gripper2base=problem.Ts_gripper2base,
                                         p_base=problem.p_base_touched, estimator=name, corners=corners, board=board, camera=problem.camera)
        return Fit(T_cam2mount=invert_transform(X, check=name != "paper"), T_mount2cam=X)

    fit.__name__ = fit.__qualname__ = f"fit_{name}"
    return fit


def _points(problem: Problem, what: str) -> tuple:
    """The problem's image and object points per view, or a refusal naming `what` needs them."""
    points = problem.points_per_view()
    if points is None:
        raise MethodRefused(f"`corners`, `board`, `camera`: {what} needs all three, got None")
    return points


def _determined_carriers(problem: Problem, method: str):
    """The carriers and their observability report; a refusal when they cannot determine X."""
    carriers = problem.setup.carriers(problem.Ts_gripper2base)
    report = observability_report(Ts_gripper2base=carriers)
    if not (report.rotation_determined and report.translation_determined):
        raise DegenerateMotionError(f"{method}: {report.summary}")
    return carriers, report


def _park_start(problem: Problem, method: str, report) -> tuple:
    """The calibrate pipeline's start: OpenCV's Park (checked a rigid transform) and the target averaged over the views."""
    T0 = check_solved(f"{method}: its start, park,", calibrate_opencv(
        Ts_gripper2base=problem.Ts_gripper2base, Ts_target2cam=problem.Ts_target2cam, method="park", setup=problem.setup,
        diagnose=False, report=report).T_cam2mount)
    return T0, board_from_views(problem, T0)


def fit_ba_reprojection(problem: Problem, start: Fit | None = None) -> Fit:
    """The reprojection bundle adjustment: X and the target pose from every detected point.

    Model ``T_target2cam_i = T_mount2cam · T_mount2holder_i⁻¹ · T_target2holder``, 12 unknowns, the pixel
    residuals of every point [8]_.  Without `start` it starts from OpenCV's Park.  With
    ``problem.robust_scale_px`` None (the simulations): least squares (scipy's Levenberg–Marquardt,
    :func:`~handeye.calibration.estimators.ba_reprojection_points`), the target started at the first view's
    pose.  With a scale (the calibrate pipeline): the observability report first, the target started at its
    pose averaged over the views, and a soft-L1 loss beyond the scale
    (:func:`handeye.calibration.bundle.ba_reprojection_stacked`).

    Parameters
    ----------
    problem : Problem
        Needs the points (`image_points` with `object_points` or `board`) and `camera`.
    start : Fit, optional
        A starting ``T_cam2mount`` and ``T_target2holder`` (e.g. the all-views answer, refitting without a view).

    Returns
    -------
    Fit
        With the fitted ``T_target2holder``.

    Raises
    ------
    MethodRefused
        The points or the camera missing; :class:`~handeye.core.validation.DegenerateMotionError`, the
        motions cannot determine X, or the start is not a rigid transform.

    References
    ----------
    .. [8] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    image_points, object_points = _points(problem, "the reprojection bundle adjustment")
    if problem.robust_scale_px is None:
        Gs, Ws = check_pose_pairs(problem.Ts_gripper2base, problem.Ts_target2cam)  # checked once, here: not again inside
        carriers = problem.setup.carriers(Gs)
        if start is None:
            sol = calibrate_opencv_checked(Gs, Ws, method="park", setup=problem.setup, diagnose=False)
            X0 = check_solved("ba_reprojection: its start, park,", getattr(sol, problem.setup.hand_eye_names[1]), atol=POSE_ATOL)
            B0 = carriers[0] @ inverse_of_checked(X0) @ Ws[0]
        else:
            X0, B0 = start.T_mount2cam, start.T_target2holder
        X, board, _ = ba_reprojection_points(image_points=image_points, object_points=object_points, camera=problem.camera,
                                             Ts_gripper2base=carriers, T_gripper2cam_init=X0, T_target2base_init=B0, check=False)
        return Fit(T_cam2mount=invert_transform(X), T_mount2cam=X, T_target2holder=board)
    carriers, report = _determined_carriers(problem, "ba_reprojection")
    T0, board0 = _park_start(problem, "ba_reprojection", report) if start is None else (start.T_cam2mount, start.T_target2holder)
    X, board, _ = ba_reprojection_stacked(image_points=image_points, object_points=object_points, camera=problem.camera,
                                         Ts_gripper2base=carriers, T_gripper2cam_init=invert_transform(T0), T_target2base_init=board0,
                                         loss="soft_l1", f_scale_px=problem.robust_scale_px)
    return Fit(T_cam2mount=invert_transform(X), T_mount2cam=X, T_target2holder=board)


def fit_ba_full(problem: Problem, start: Fit | None = None) -> Fit:
    """The full model's bundle adjustment: X, the target, every robot pose's error and the intrinsics under priors.

    The chain ``T_target2cam_i = X · C_i⁻¹ · B`` with every carrier ``C_i`` corrected within the priors
    (:func:`~handeye.calibration.full_model.ba_full`; eye-to-hand the position correction follows the
    orientation one through the lever arm, :func:`~handeye.calibration.full_model.eye_to_hand_lever_arms`);
    the intrinsics are estimated where ``priors.intrinsics_sigma`` allows.  The touch is used when the
    target is fixed in the base, given and declared (``priors.touch_sigma_mm``); pure translations need it.
    Without `start`: the ``centroid`` estimator on pure translations with the touch (the paper's protocol,
    which Park cannot solve), OpenCV's Park otherwise; the target started at the first view's pose (with the
    touched origin; ``robust_scale_px`` None, the simulations) or averaged over the views after the
    observability report (the calibrate pipeline).

    Parameters
    ----------
    problem : Problem
        Needs the points, `camera` and `priors`.
    start : Fit, optional
        A starting ``T_cam2mount`` and ``T_target2holder``.

    Returns
    -------
    Fit
        With the fitted ``T_target2holder`` and the :class:`~handeye.calibration.full_model.FullModelFit` in ``detail``.

    Raises
    ------
    MethodRefused
        The points, the camera or the priors missing; :class:`~handeye.core.validation.DegenerateMotionError`,
        the motions cannot determine X (pure translations without the touch).

    References
    ----------
    .. [8] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    points = _points(problem, "the full-model bundle adjustment")
    if problem.priors is None:
        raise MethodRefused("`priors`: the method 'ba_full' needs the σ of every error source (a FullModelPriors), got None")
    priors, s = problem.priors, problem.setup
    touch = problem.p_base_touched if (s.touch_possible and priors.touch_used) else None
    lever_arms = None if s.camera_on_gripper else eye_to_hand_lever_arms(problem.Ts_gripper2base)
    if problem.robust_scale_px is None:
        Gs = check_transforms(problem.Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
        Ws = check_transforms(problem.Ts_target2cam, "Ts_target2cam", atol=POSE_ATOL)
        carriers = s.carriers(Gs)
        if start is not None:
            X0, B0 = start.T_mount2cam, start.T_target2holder
        else:
            if is_pure_translation(carriers):
                if touch is None:
                    raise DegenerateMotionError("`p_base_touched`: on pure translations 'ba_full' needs the touched board origin "
                                                "(and priors.touch_sigma_mm); pure translations determine R but not t")
                X0 = calibrate_translation_design(Ts_target2cam=Ws, Ts_gripper2base=Gs, p_base=touch, estimator="centroid", board=problem.board)
            else:
                X0 = getattr(calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="park", setup=s, diagnose=False),
                             s.hand_eye_names[1])
            B0 = board_pose_init(Ts_gripper2base=carriers, Ts_target2cam=Ws, T_gripper2cam=X0, p_base_touched=touch)
    else:
        carriers = s.carriers(problem.Ts_gripper2base)
        report = None if touch is not None else _determined_carriers(problem, "ba_full")[1]
        if start is None and touch is not None and is_pure_translation(carriers):  # Park cannot start it: the paper's protocol can
            T0 = check_solved("centroid", translation_fit("centroid")(problem).T_cam2mount)
            B0 = board_from_views(problem, T0)
        elif start is None:
            T0, B0 = _park_start(problem, "ba_full", report)
        else:
            T0, B0 = start.T_cam2mount, start.T_target2holder
        X0 = invert_transform(T0)
    whole = problem.object_points is None  # every view sees all of `board`, in its order
    fit = ba_full(corners=points[0], object_points=None if whole else points[1], board=problem.board if whole else None,
                  camera=problem.camera,
                  Ts_gripper2base=carriers, priors=priors, T_gripper2cam_init=X0, T_target2base_init=B0, p_base_touched=touch,
                  lever_arms=lever_arms)
    return Fit(T_cam2mount=invert_transform(fit.T_gripper2cam), T_mount2cam=fit.T_gripper2cam, T_target2holder=fit.T_target2base,
               detail=fit)


__all__ = ["FitFunction", "fit_ba_full", "fit_ba_reprojection", "opencv_fit", "translation_fit"]
