"""Steps 6–7 of ``calibrate`` around the methods: whether the design can determine X (observability, the views'
distinct orientations), which method to trust (:func:`recommend`, on the leave-one-view-out errors
:func:`~handeye.realdata.pipeline.fitting.evaluate` measures) and which views are outliers under it.

Owns :data:`CRITERIA`, :data:`DEFAULT_CRITERION`, :data:`TIE_FRACTION`, :data:`OUTLIER_MADS`,
:data:`MIN_ORIENTATIONS` and the warnings of those checks.  Rotations in degrees in messages.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from ...core.validation import Array, DegenerateMotionError
from .records import MethodResult, View, WarningRecord

#: A view is an outlier when its held-out error exceeds the median by this many median absolute deviations
#: (and is at least twice the median): ~ 3.4 σ for normal errors.
OUTLIER_MADS = 5.0


def outlier_views(per_view: list[float]) -> list[int]:
    """Indices of views whose held-out error is an outlier (:data:`OUTLIER_MADS` MADs above the median, and > 2× it).

    Parameters
    ----------
    per_view : list of float
        Each view's held-out error (px; NaN for a refit the method declined, never flagged).

    Returns
    -------
    list of int
        The outliers' indices into `per_view`, ascending.
    """
    x = np.asarray(per_view, dtype=float)
    med = float(np.nanmedian(x))
    mad = float(np.nanmedian(np.abs(x - med))) or 1e-12
    return [int(k) for k in np.flatnonzero(np.isfinite(x) & (x > med + OUTLIER_MADS * mad) & (x > 2 * med))]


def orientation_clusters(Ts_gripper2base: Array, *, tol_deg: float = 1.0) -> list[list[int]]:
    """Views grouped by orientation: within a group the arm only translated (rotations < `tol_deg` apart).

    Parameters
    ----------
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        Robot poses, gripper → base, mm.
    tol_deg : float
        Largest rotation between two views of one group, degrees.

    Returns
    -------
    list of list of int
        The groups, each the indices of its views, in the order their first view appears.
    """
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


def rotation_richness_warning(Ts_gripper2base: Array, images: list[str]) -> WarningRecord | None:
    """A warning when the views take few distinct orientations (a rotation-poor design), else None.

    Parameters
    ----------
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The used views' robot poses, gripper → base, mm.
    images : list of str
        Their names (the warning lists a few of each group).

    Returns
    -------
    WarningRecord or None
        Code ``rotation-poor``, with the number of views and orientations, those shared, the largest rotation (deg).
    """
    groups = orientation_clusters(Ts_gripper2base)
    shared = sum(len(g) for g in groups if len(g) > 1)
    R = Rotation.from_matrix(np.asarray(Ts_gripper2base)[:, :3, :3])
    max_deg = max(np.degrees((R[i].inv() * R[j]).magnitude()) for i in range(len(R)) for j in range(i + 1, len(R)))
    if len(groups) >= MIN_ORIENTATIONS and shared <= len(R) / 2:
        return None
    clusters = "; ".join(f"{len(g)} views ({', '.join(images[k] for k in g[:3])}{', …' if len(g) > 3 else ''})" for g in groups if len(g) > 1)
    return WarningRecord("rotation-poor", f"rotation-poor design: the {len(R)} views take {len(groups)} distinct orientations, and {shared} "
                         f"of them share theirs with another view (only translated: {clusters}); the largest rotation between two views "
                         f"is {max_deg:.0f}° — add views turned about different axes by 20–90° to determine X better",
                         {"views": len(R), "orientations": len(groups), "shared": shared, "max_rotation_deg": float(max_deg)})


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

    Parameters
    ----------
    methods : list of MethodResult
        The evaluated methods (:func:`~handeye.realdata.pipeline.fitting.evaluate`), in the order they ran.
    criterion : str
        A key of :data:`CRITERIA`.

    Returns
    -------
    name : str
        The recommended method.
    why : str
        The sentence the report shows: the criterion's value (mm or px, 2 decimals) and the runner-up or the tie.

    Raises
    ------
    DegenerateMotionError
        No method could be cross-validated (each one's reason named).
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



def observability_warning(report: Any) -> WarningRecord | None:
    """A warning when the observability report of the carriers is not healthy, else None.

    Parameters
    ----------
    report : ObservabilityReport
        :func:`handeye.calibration.observability.observability_report` of the views' carriers.

    Returns
    -------
    WarningRecord or None
        Code ``observability``, with the report's classification.
    """
    if report.classification == "healthy":
        return None
    return WarningRecord("observability", f"observability: {report.summary}", {"classification": report.classification})


def holdout_outliers(best: MethodResult, used: list[View]) -> tuple[dict[str, str], tuple[WarningRecord, ...]]:
    """The views whose held-out error under the recommended method is an outlier (:func:`outlier_views`).

    Parameters
    ----------
    best : MethodResult
        The recommended method, with its ``holdout_per_view_px`` (one per used view, px).
    used : list of View
        The used views, in the same order.

    Returns
    -------
    flags : dict of str to str
        Image name → the flag its view carries (``View.holdout_flag``).
    warnings : tuple of WarningRecord
        One ``holdout-outlier`` per flagged view, with its error and the median (px).
    """
    flags, warnings = {}, []
    median = float(np.nanmedian(best.holdout_per_view_px)) if best.holdout_per_view_px else float("nan")
    for k in outlier_views(best.holdout_per_view_px):
        error = best.holdout_per_view_px[k]
        flags[used[k].image] = f"held-out error {error:.2f} px is an outlier (median {median:.2f} px)"
        warnings.append(WarningRecord("holdout-outlier", f"view {used[k].image}: {flags[used[k].image]}",
                                      {"image": used[k].image, "holdout_px": float(error), "median_px": median}))
    return flags, tuple(warnings)


__all__ = ["CRITERIA", "DEFAULT_CRITERION", "MIN_ORIENTATIONS", "OUTLIER_MADS", "TIE_FRACTION", "holdout_outliers", "observability_warning",
           "orientation_clusters", "outlier_views", "recommend", "rotation_richness_warning"]
