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

The stages live in :mod:`handeye.realdata.pipeline`, one module each: ``measurement`` (steps 2–4),
``conventions`` (5), ``crossval`` (the design checks, the recommendation, the outlier views), ``fitting`` (every
method on the views, cross-validated), ``priors`` and ``corrections`` (``ba_full``'s priors and robot-pose
corrections), ``uncertainty`` and ``bootstrap`` (8), ``report`` (the JSON and the console text, where every
number is rounded) and ``run`` (the stages in order).  Each stage returns its warnings as records
(:class:`~handeye.realdata.pipeline.records.WarningRecord`: a code, the message, the numbers).  This module is
the public path to them.
"""

from __future__ import annotations

from ..calibration.full_model import FullModelPriors
from ..calibration.names import SOLVERS, TRANSLATION_METHODS
from ..experiments.noise import RP_PER_SIGMA
from .dataset import Dataset
from .pipeline.bad_views import MOST_FLAGGED_FRACTION
from .pipeline.bootstrap import bootstrap_dof, touch_warning, uncertainty_from_bootstrap
from .pipeline.conventions import (CONVENTION_FACTOR, ConventionError, Conventions, Reading, check_conventions, convention_message, forced_warning,
                                   pose_readings)
from .pipeline.corrections import (CORRECTION_QUANTILE, RobotCorrections, ViewCorrection, correction_warnings, full_fit_dof, robot_corrections,
                                   tcp_corrections)
from .pipeline.crossval import (CRITERIA, DEFAULT_CRITERION, MIN_ORIENTATIONS, OUTLIER_MADS, TIE_FRACTION, holdout_outliers,
                                observability_warning, orientation_clusters, outlier_views, recommend, rotation_richness_warning)
from .pipeline.disagreement import CONSISTENT_FACTOR, Disagreement
from .pipeline.fitting import (FULL_BA, ROBUST_BA, ROBUST_SCALE_PX, TargetPoints, evaluate, mean_transform, predicted_target2cam, solve,
                               solve_full_model, target_poses_in_holder)
from .pipeline.measurement import DETECTION_THREADS, Intrinsics, Measurements, detect_views, intrinsics_for, measure_views
from .pipeline import priors as _priors
from .pipeline.priors import pixel_sigma_from_pnp, prior_warnings
from .pipeline.records import WARNING_CODES, MethodResult, View, WarningRecord
from .pipeline.report import CalibrationResult, format_result
from .pipeline.run import calibrate_dataset, method_names
from .pipeline.uncertainty import (INTERVAL_PROBABILITY, Interval, Sigma, Uncertainty, interval_from, model_uncertainty, sigma_disagreement,
                                   sigma_multiplier, uncertainty_from_full_model)


def full_model_priors(dataset: Dataset, views: list[View], warn: list[str] | None = None) -> FullModelPriors:
    """The priors of ``ba_full`` on a data set (:func:`handeye.realdata.pipeline.priors.full_model_priors`).

    Parameters
    ----------
    dataset : Dataset
        Its ``[robot]`` and ``[touch]`` tables.
    views : list of View
        The used views (their PnP residuals give the pixel σ).
    warn : list of str, optional
        Kept for notebooks written when the warnings were strings appended to a list: extended with the messages of
        :func:`~handeye.realdata.pipeline.priors.prior_warnings`.  New code calls that function instead.

    Returns
    -------
    FullModelPriors
        Pixel σ (px), repeatability σ per axis (mm), jitter σ per axis (rad), touch σ per axis (mm, or None).
    """
    if warn is not None:
        warn.extend(w.message for w in prior_warnings(dataset))
    return _priors.full_model_priors(dataset, views)


__all__ = ["CONSISTENT_FACTOR", "Disagreement", "MOST_FLAGGED_FRACTION", "CONVENTION_FACTOR", "CORRECTION_QUANTILE", "CRITERIA", "CalibrationResult", "ConventionError", "Conventions", "DEFAULT_CRITERION",
           "DETECTION_THREADS", "FULL_BA", "INTERVAL_PROBABILITY", "Interval", "Intrinsics", "MIN_ORIENTATIONS", "Measurements", "MethodResult",
           "OUTLIER_MADS", "ROBUST_BA", "Reading", "ROBUST_SCALE_PX", "RP_PER_SIGMA", "RobotCorrections", "SOLVERS", "Sigma", "TIE_FRACTION",
           "TRANSLATION_METHODS", "TargetPoints", "Uncertainty", "View", "ViewCorrection", "WARNING_CODES", "WarningRecord", "bootstrap_dof",
           "calibrate_dataset", "check_conventions", "convention_message", "correction_warnings", "detect_views", "evaluate", "forced_warning",
           "format_result", "full_fit_dof", "full_model_priors", "holdout_outliers", "interval_from", "intrinsics_for", "mean_transform",
           "measure_views", "method_names", "model_uncertainty", "observability_warning", "orientation_clusters", "outlier_views",
           "pixel_sigma_from_pnp", "pose_readings", "predicted_target2cam", "prior_warnings", "recommend", "robot_corrections",
           "rotation_richness_warning", "sigma_disagreement", "sigma_multiplier", "solve", "solve_full_model",
           "target_poses_in_holder", "tcp_corrections", "touch_warning", "uncertainty_from_bootstrap", "uncertainty_from_full_model"]
