"""The ``calibrate`` pipeline itself: its stages in order, and nothing else (each stage lives in its own module,
and returns its results and its warnings).

measurement → conventions → design checks → the methods, cross-validated → ``ba_full``'s robot-pose corrections →
the recommendation and the outlier views → the uncertainty → :class:`~handeye.realdata.pipeline.report.CalibrationResult`.
"""

from __future__ import annotations

import dataclasses

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...calibration.design_strength import rotation_content_from_poses
from ...calibration.names import METHODS, SOLVERS, TRANSLATION_METHODS
from ...calibration.observability import observability_report
from ...calibration.registry import method_names as registered_methods
from ...calibration.registry import method_spec
from ...calibration.full_model import FullModelPriors
from ...core.console import progress_bar
from ...core.setups import setup_named
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .bad_views import dropped_warning, flagged_views, mark_dropped, model_fault_warning, views_to_drop
from .bootstrap import BOOTSTRAP_VIEW_BUDGET, resamples_for, touch_warning, uncertainty_from_bootstrap
from .conventions import ConventionError, check_conventions, convention_message, forced_warning
from .corrections import RobotCorrections, correction_warnings, robot_corrections
from .crossval import CRITERIA, DEFAULT_CRITERION, holdout_outliers, observability_warning, recommend, rotation_richness_warning
from .design import design_warning
from .disagreement import disagreement_warning, disagreements
from .fitting import FULL_BA, KFOLD_ABOVE, ROBUST_BA, evaluate, holdout_folds
from .measurement import measure_views
from .priors import full_model_priors, prior_warnings
from .records import MethodResult, View, WarningRecord
from .report import CalibrationResult
from .uncertainty import (
    Uncertainty,
    interval_from,
    model_uncertainty,
    sigma_disagreement,
)


def calibrate_dataset(dataset: Dataset, *, method: str = "auto", force: bool = False, rng: np.random.Generator,
                      bootstrap: int = 100, criterion: str = DEFAULT_CRITERION, progress: bool = False) -> CalibrationResult:
    """Run the whole pipeline of :mod:`handeye.realdata.calibrate` on a loaded data set.

    Parameters
    ----------
    dataset : Dataset
        The loaded, validated data set.
    method : str
        ``"auto"`` (every applicable method, the recommendation by `criterion`) or one method's name.
    force : bool
        Go on when another reading of the poses fits far better (a warning instead of the error).
    rng : numpy.random.Generator
        Draws the bootstrap's resamples.
    bootstrap : int
        Bootstrap resamples (≥ 2).
    criterion : str
        What ``auto`` ranks by (:data:`~handeye.realdata.pipeline.crossval.CRITERIA`): the held-out board-pose
        error (mm, the default) or the held-out reprojection error (px).
    progress : bool
        A bar of the stages on stderr (:func:`handeye.core.console.progress_bar`: only when stderr is a terminal).

    Returns
    -------
    CalibrationResult
        The answer ``T_cam2mount`` (mm) of the recommended method, every method's errors, the uncertainty, the warnings.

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
    """The methods ``calibrate`` runs on `dataset`: the paper's three with a touch (eye-in-hand), OpenCV's seven, the two BAs,
    then any method registered beyond the built-ins (:func:`handeye.calibration.registry.register`).

    Parameters
    ----------
    dataset : Dataset
        Its setup and touch.

    Returns
    -------
    list of str
        The methods, in the order they run (a tie in the recommendation goes to the first).
    """
    touched = dataset.p_touch_base_mm is not None and setup_named(dataset.setup).touch_possible
    names = (list(TRANSLATION_METHODS[:3]) if touched else []) + list(SOLVERS) + [ROBUST_BA, FULL_BA]
    # a method registered beyond the built-ins runs too, after them, where it can
    return names + [m for m in registered_methods() if m not in METHODS and (touched or not method_spec(m).needs_touch)]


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


@dataclass(frozen=True)
class _Fitted:
    """The methods on one set of views: their results, ``ba_full``'s corrections, the recommendation, the warnings."""

    results: list[MethodResult]
    corrections: RobotCorrections | None
    priors: FullModelPriors
    recommended: str
    why: str
    best: MethodResult
    warnings: list[WarningRecord]


def _fit_views(dataset: Dataset, names: list[str], used: list[View], G: np.ndarray, camera: PinholeCamera, *, method: str,
               criterion: str, stage: Callable[[str | None], None], again: bool = False) -> _Fitted:
    """Every method on `used` (robot poses `G`), cross-validated; ``ba_full``'s corrections; the recommendation; the views' flags set."""
    setup, touch = dataset.setup, dataset.p_touch_base_mm
    priors = full_model_priors(dataset, used)  # ba_full's, and the full model's uncertainty whatever the method
    results, warnings = [], []
    for m in names:
        stage(f"{m} and its {len(holdout_folds(len(used)))} held-out refits" + (" (without the flagged views)" if again else ""))
        results.append(evaluate(m, setup=setup, Ts_gripper2base=G, views=used, camera=camera, p_touch_base_mm=touch, priors=priors))
    stage(f"{FULL_BA}'s robot-pose corrections")
    full = next((m for m in results if m.name == FULL_BA), None)
    corrections, correction_flags = None, {}
    if full is not None and full.fit is not None:
        corrections = robot_corrections(full.fit, setup=setup, Ts_gripper2base=G, views=used, camera=camera, priors=priors, p_touch_base_mm=touch)
        correction_flags, found = correction_warnings(corrections)
        warnings += found
    recommended, why = recommend(results, criterion=criterion)
    if method != "auto":
        attr, label, unit = CRITERIA[criterion]
        value = getattr(results[0], attr)
        why = f"{method}: asked for (--method)" + (f"; {label} {value:.2f} {unit} RMS over the left-out views" if value is not None else "")
    best = next(m for m in results if m.name == recommended)
    holdout_flags, found = holdout_outliers(best, used)
    warnings += found
    for v in used:
        v.correction_flag, v.holdout_flag = correction_flags.get(v.image), holdout_flags.get(v.image)
    return _Fitted(results=results, corrections=corrections, priors=priors, recommended=recommended, why=why, best=best, warnings=warnings)


def _calibrate_stages(dataset: Dataset, names: list[str], *, method: str, force: bool, rng: np.random.Generator, bootstrap: int,
                      criterion: str, stage: Callable[[str | None], None]) -> CalibrationResult:
    """:func:`calibrate_dataset` once its arguments are checked, telling `stage` each step as it starts."""
    setup, touch = dataset.setup, dataset.p_touch_base_mm
    measured = measure_views(dataset, stage=stage)
    used, camera, G = measured.used, measured.camera, measured.Ts_gripper2base
    warnings = list(measured.warnings)
    stage("checking the conventions of the poses")
    conventions = check_conventions(dataset, measured.views, camera)
    if not conventions.declared_ok:
        if not force:
            raise ConventionError(convention_message(conventions, dataset))
        warnings.append(forced_warning(conventions, dataset))
    report = observability_report(Ts_gripper2base=setup_named(setup).carriers(G))
    design = rotation_content_from_poses(setup_named(setup).carriers(G))
    warnings += [w for w in (observability_warning(report), design_warning(design), rotation_richness_warning(G, [v.image for v in used])) if w]
    warnings += prior_warnings(dataset)
    first = _fit_views(dataset, names, used, G, camera, method=method, criterion=criterion, stage=stage)
    flagged = flagged_views(used)
    drop = views_to_drop(flagged, len(used), abandoned=first.corrections is not None and first.corrections.abandoned)
    fitted = first
    if drop:  # a few flagged views: out of the answer, every method refitted on the rest (their flags' warnings stay)
        n_used, dropped = len(used), [used[k] for k in drop]
        warnings += [w for w in first.warnings if w.code in ("robot-pose-flagged", "holdout-outlier")]
        used, G = mark_dropped(used, drop), G[[k for k in range(n_used) if k not in drop]]
        fitted = _fit_views(dataset, names, used, G, camera, method=method, criterion=criterion, stage=stage, again=True)
        at = len(warnings)  # the warning is made once the interval is known, and goes here
        warnings += fitted.warnings
    else:
        warnings += first.warnings
        if flagged:
            warnings.append(model_fault_warning([used[k] for k in flagged], len(used)))
    # the corrections shown are those the flags came from (a dropped view's among them); a refit's new flags are its warnings
    corrections = first.corrections
    results, priors, recommended, why, best = fitted.results, fitted.priors, fitted.recommended, fitted.why, fitted.best
    full = next((m for m in results if m.name == FULL_BA), None)
    resamples = resamples_for(bootstrap, len(used))  # beyond KFOLD_ABOVE views capped, with the reason in the source
    stage(f"the uncertainty ({resamples} bootstrap resamples of {recommended})")
    model = model_uncertainty(dataset, used, G, camera, priors, full=full)
    boot = uncertainty_from_bootstrap(recommended, setup=setup, Ts_gripper2base=G, views=used, camera=camera, T_ref=best.T_cam2mount,
                                      board_ref=best.T_target2holder, rng=rng, resamples=resamples, p_touch_base_mm=touch,
                                      touch_sigma_mm=dataset.touch_sigma_mm, priors=priors)
    if resamples < bootstrap and boot.dof is not None:
        boot = dataclasses.replace(boot, source=f"{boot.source}; {resamples} of the {bootstrap} asked: beyond {KFOLD_ABOVE} views at most "
                                   f"{BOOTSTRAP_VIEW_BUDGET} view-refits, the fewer resamples' scatter in the degrees of freedom")
    # the full model's σ describes ba_full's answer: the interval around another method's answer is its own bootstrap's
    uncertainty = Uncertainty(model=model, bootstrap=boot, interval=interval_from(model if recommended == FULL_BA else None, boot))
    if recommended == FULL_BA:
        warnings += [w for w in (sigma_disagreement(model, boot),) if w]
    warnings += [w for w in (touch_warning(recommended, dataset),) if w]
    if drop:
        warnings.insert(at, dropped_warning(dropped, n_used, first.best.T_cam2mount, fitted.best.T_cam2mount, uncertainty.interval,
                                            method_before=first.recommended, method_after=fitted.recommended))
    disagreeing = disagreements(results, best, uncertainty.interval)
    warnings += [w for w in (disagreement_warning(disagreeing, recommended, uncertainty.interval.probability),) if w]
    stage(None)
    return CalibrationResult(dataset=dataset, views=measured.views, camera=camera, intrinsics_source=measured.intrinsics_source,
                             intrinsics_rms_px=measured.intrinsics_rms_px, observability=report, conventions=conventions, methods=results,
                             recommended=recommended, why=why, uncertainty=uncertainty, warning_records=tuple(warnings),
                             symmetry_summary=measured.symmetry_summary, robot_corrections=corrections, design=design,
                             disagreements=tuple(disagreeing))


__all__ = ["calibrate_dataset", "method_names"]
