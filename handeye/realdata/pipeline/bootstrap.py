"""Step 8 of ``calibrate``, its second estimate: the answer's 1σ per axis from a bootstrap over views of the
recommended method (:func:`uncertainty_from_bootstrap`), with the degrees of freedom of that σ
(:func:`bootstrap_dof`), and the warning when the bootstrap leaves the touch's error out (:func:`touch_warning`).
Rotations in degrees per axis, translations in mm.
"""

from __future__ import annotations

import numpy as np

from ...calibration.full_model import FullModelPriors
from ...calibration.registry import method_spec
from ...core.metrics import x_error
from ...core.validation import Array, MethodRefused
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .fitting import KFOLD_ABOVE, solve
from .records import View, WarningRecord
from .uncertainty import Sigma, sigma_multiplier


def bootstrap_dof(n_views: int, resamples: int) -> float:
    """Degrees of freedom of a bootstrap σ from `resamples` refits over `n_views` views.

    Two independent errors: the views are one sample of n (the bootstrap's σ² scatters like a sample variance,
    ν = n − 1) and B resamples estimate its σ² with the scatter of ν = B − 1.  Their relative variances add,
    2/ν = 2/(n − 1) + 2/(B − 1) (Satterthwaite, first order).  On the simulated data sets the bootstrap σ of one
    axis varied by 35 % (coefficient of variation) over ten seeded 8-view runs, 20 resamples each: ν ≈ 4 against
    the 5.1 this gives (tests/realdata/test_calibrate_coverage.py).

    Parameters
    ----------
    n_views : int
        Views resampled (≥ 2).
    resamples : int
        Successful refits (≥ 2).

    Returns
    -------
    float
        ν = 1 / (1/(n − 1) + 1/(B − 1)).

    References
    ----------
    Satterthwaite, F. E. (1946). An approximate distribution of estimates of variance components. Biometrics
    Bulletin 2(6), 110–114.
    """
    if n_views < 2 or resamples < 2:
        raise ValueError(f"`n_views`, `resamples`: expected at least 2 of each, got {n_views!r} and {resamples!r}")
    return 1.0 / (1.0 / (n_views - 1) + 1.0 / (resamples - 1))


#: Beyond :data:`~handeye.realdata.pipeline.fitting.KFOLD_ABOVE` views the bootstrap draws at most this many
#: view-refits in all (resamples × views): 100 resamples of 40 views, the most the leave-one-out sizes draw.
#: A bundle adjustment's refit costs ∝ its views, so its bootstrap costs what it does at 40 views (OpenCV's, over
#: all pairs, ∝ n).  Fewer resamples make the σ coarser, not wrong — their ν enters the t multiplier
#: (:func:`bootstrap_dof`), so the interval widens instead (200 views: 20 resamples, ν = 17.3, ×3.50 instead of ×3.12 with 100: 12 % wider).
BOOTSTRAP_VIEW_BUDGET = 4000
#: The fewest resamples a capped bootstrap draws: the coverage tests' 20 (tests/realdata/test_calibrate_coverage.py,
#: 8 views, 20 resamples: the interval held the truth in every seeded run).
BOOTSTRAP_MIN_RESAMPLES = 20


def resamples_for(asked: int, n_views: int, *, kfold_above: int = KFOLD_ABOVE) -> int:
    """The bootstrap's resample count: `asked` up to `kfold_above` views, capped by :data:`BOOTSTRAP_VIEW_BUDGET` beyond.

    Parameters
    ----------
    asked : int
        Resamples asked for (``--bootstrap``, ≥ 2).
    n_views : int
        Views used.
    kfold_above : int
        As :func:`~handeye.realdata.pipeline.fitting.holdout_folds`: at or below it nothing is capped, so the
        committed sets' outputs do not move.

    Returns
    -------
    int
        ``asked``, or ``min(asked, max(BOOTSTRAP_MIN_RESAMPLES, BOOTSTRAP_VIEW_BUDGET // n_views))`` beyond `kfold_above`.
    """
    if n_views <= kfold_above:
        return asked
    return min(asked, max(BOOTSTRAP_MIN_RESAMPLES, BOOTSTRAP_VIEW_BUDGET // n_views))


def uncertainty_from_bootstrap(name: str, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
                               T_ref: Array, rng: np.random.Generator, resamples: int = 100,
                               p_touch_base_mm: Array | None = None, touch_sigma_mm: float | None = None,
                               board_ref: Array | None = None, priors: FullModelPriors | None = None) -> Sigma:
    """1σ of ``T_cam2mount`` per axis from refitting `name` on views resampled with replacement.

    For the paper's methods (those that need the touch, ``needs_touch`` in the registry), which take the
    translation from the touched origin, each resample also redraws the touch, ``p_touch_base_mm + σ·N(0, I₃)``
    with σ = `touch_sigma_mm` (``[touch] sigma_mm``): resampling views alone keeps the one touch, and its error,
    in every resample, so the spread would leave out the error that dominates the translation.  Without a
    declared σ the touch is kept fixed and the source says so.  They also read *moves* between views, and a view
    drawn twice is a move of length zero: their resamples keep each drawn view once (on average 63 % of the
    views, in their order).  The paper's own method and ``paper_polar`` use the first two moves of whatever views
    they get, so each resample shows them a different pair of moves — the scatter of their answer over the
    design's moves, which resampling with repeats hid (tests/realdata/test_calibrate_coverage.py: with repeats and a
    fixed touch, 8 of 10 seeded runs covered the truth, the misses both paper_polar's; now all 10).

    Parameters
    ----------
    name : str
        The method refitted.
    setup : str
        ``"eye_in_hand"`` or ``"eye_to_hand"``.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The views' robot poses, gripper → base, mm.
    views : list of View
        The n used views.
    camera : PinholeCamera
        The intrinsics.
    T_ref : ndarray, shape (4, 4)
        The all-views answer ``T_cam2mount`` (mm) the resamples' errors are measured from.
    rng : numpy.random.Generator
        Draws the resamples (and the touches).
    resamples : int
        Refits drawn.
    p_touch_base_mm : ndarray, shape (3,), optional
        The touched board origin in the base frame, mm.
    touch_sigma_mm : float, optional
        Its declared 1σ per axis, mm.
    board_ref : ndarray, shape (4, 4), optional
        The all-views board in its holder frame (mm): with `T_ref`, the bundle adjustments' start.
    priors : FullModelPriors, optional
        ``ba_full``'s priors.

    Returns
    -------
    Sigma
        1σ per axis (deg, mm, ``ddof=1`` over the successful refits) with ``dof`` (:func:`bootstrap_dof`) and
        ``k_sigma``; no σ when fewer than 2 refits succeeded.
    """
    n, errs, failed = len(views), [], 0
    spec = method_spec(name)
    uses_touch = spec.needs_touch and p_touch_base_mm is not None
    redraw = uses_touch and touch_sigma_mm is not None and touch_sigma_mm > 0
    for _ in range(resamples):
        pick = np.sort(rng.integers(0, n, n))
        if spec.family == "translation":
            pick = np.unique(pick)  # a repeated view is a zero-length move, which the paper's methods cannot use
        touch = p_touch_base_mm + touch_sigma_mm * rng.standard_normal(3) if redraw else p_touch_base_mm
        try:
            T, _ = solve(name, setup=setup, Ts_gripper2base=Ts_gripper2base[pick], views=[views[i] for i in pick], camera=camera,
                         p_touch_base_mm=touch, priors=priors,
                         init=(T_ref, board_ref) if spec.takes_start and board_ref is not None else None)
        except (MethodRefused, np.linalg.LinAlgError):  # a resample the method declines, or a singular one; a defect propagates
            failed += 1
            continue
        errs.append(x_error(estimate=T, truth=T_ref))
    if len(errs) < 2:
        return Sigma(None, None, f"bootstrap over views: {failed} of {resamples} failed")
    errs = np.array(errs)
    dof = bootstrap_dof(n, len(errs))
    touch_note = ""
    if uses_touch:
        touch_note = (f"; the touched origin redrawn with its declared σ = {touch_sigma_mm:g} mm per axis" if redraw else
                      "; the touched origin kept fixed (no [touch] sigma_mm declared): its error is not included")
    return Sigma(rotation_deg=np.degrees(errs[:, :3].std(axis=0, ddof=1)), translation_mm=errs[:, 3:].std(axis=0, ddof=1),
                 source=f"bootstrap over views ({len(errs)} resamples of {n} views with {name}; {failed} degenerate resamples dropped{touch_note})",
                 dof=dof, k_sigma=sigma_multiplier(dof))


def touch_warning(recommended: str, dataset: Dataset) -> WarningRecord | None:
    """A warning when the recommended method reads the touched origin and the touch's σ is not declared, else None.

    Parameters
    ----------
    recommended : str
        The recommended method.
    dataset : Dataset
        Its ``[touch] sigma_mm``.

    Returns
    -------
    WarningRecord or None
        Code ``touch-sigma-missing``.
    """
    if not method_spec(recommended).needs_touch or dataset.touch_sigma_mm is not None:
        return None
    return WarningRecord("touch-sigma-missing", f"uncertainty: {recommended} takes X's translation from the touched origin, whose error is "
                         "not in the bootstrap: declare it as [touch] sigma_mm (1σ per axis, mm)", {"method": recommended})


__all__ = ["BOOTSTRAP_MIN_RESAMPLES", "BOOTSTRAP_VIEW_BUDGET", "bootstrap_dof", "resamples_for", "touch_warning", "uncertainty_from_bootstrap"]
