"""The flagged views and the answer: a few flagged views are dropped and the methods refitted without them; when
most views are flagged the fault is the model, and none is dropped.

Owns :data:`MOST_FLAGGED_FRACTION`, :func:`flagged_views`, :func:`views_to_drop`, :func:`mark_dropped` and the
two warnings (:func:`dropped_warning`, :func:`model_fault_warning`).  A view is flagged when ``ba_full``'s
robot-pose correction of it is beyond what the declared arm allows (:mod:`.corrections`) or its held-out error
under the recommended method is an outlier (:func:`~handeye.realdata.pipeline.crossval.holdout_outliers`).
Rotations in degrees and translations in mm in messages.
"""

from __future__ import annotations

import numpy as np

from ...core.metrics import x_error
from ...core.validation import Array
from .disagreement import AXES
from .records import View, WarningRecord
from .uncertainty import Interval

#: At most this share of the used views is dropped; more flagged views mean a model that does not fit (none dropped).
#: Measured (H, issue 19; 26 simulated sets of 10 views, seeds 2–9, eye-in-hand and eye-to-hand): with one or two
#: robot poses moved by 3 mm and 1° the moved views were flagged every time (1–2 of 10, once with one held-out outlier
#: beside them), and dropping them brought the answer's translation error from 2.4–14 mm to 0.07–0.38 mm, the
#: interval still holding the truth; with the arm 3× worse than declared (its [robot] figures a third of the truth),
#: 0–1 of 10 views were flagged and dropped, and the answer still covered.  So a few bad views are ≤ 20 % of them.
#: The committed sets are far beyond: the 10x10 Kinect set 15 of 15 flagged (the snooping abandoned, χ² 14× its
#: limit); the ChArUco eye-to-hand set 7 of 16 (44 %: six robot poses asking for 3.9–14 mm / 0.55–1.15° on a
#: 0.1 mm arm, and a held-out outlier; χ² 8.6× its limit).  Refitted without those 7, the 9 left still fail the χ²
#: test (4.4× its limit) and flag one more, and X moves by (2.6, −2.3, 1.5) mm, inside the all-views interval: a model
#: (arm figures, camera model, time stamps) that does not fit, which dropping views would hide.  A quarter lies between.
MOST_FLAGGED_FRACTION = 0.25
#: Views are dropped only when at least this many remain: each leave-one-out refit then has 4 views (3 motions, two
#: to determine X and one more), so the refitted methods can be cross-validated as the first fit was.
MIN_VIEWS_LEFT = 5


def flagged_views(used: list[View]) -> list[int]:
    """The indices of the used views that carry a flag (a robot-pose correction or a held-out outlier).

    Parameters
    ----------
    used : list of View
        The used views, their ``correction_flag`` and ``holdout_flag`` set.

    Returns
    -------
    list of int
        Indices into `used`, ascending.
    """
    return [k for k, v in enumerate(used) if v.correction_flag or v.holdout_flag]


def views_to_drop(flagged: list[int], n_used: int, *, abandoned: bool = False) -> list[int]:
    """The flagged views to drop from the answer: all of them when they are few, none when most views are flagged.

    Parameters
    ----------
    flagged : list of int
        The flagged views' indices (:func:`flagged_views`).
    n_used : int
        How many views were used.
    abandoned : bool
        ``ba_full``'s data snooping gave up (more than half the views beyond the arm's figures): drop none.

    Returns
    -------
    list of int
        The indices to drop (empty when the share flagged exceeds :data:`MOST_FLAGGED_FRACTION`, or fewer than :data:`MIN_VIEWS_LEFT` would remain).
    """
    if abandoned or not flagged or len(flagged) > MOST_FLAGGED_FRACTION * n_used or n_used - len(flagged) < MIN_VIEWS_LEFT:
        return []
    return list(flagged)


def _reason(view: View) -> str:
    return "; ".join(f for f in (view.correction_flag, view.holdout_flag) if f)


def mark_dropped(used: list[View], drop: list[int]) -> list[View]:
    """Mark the views of `drop` unused, their reason the flag; return the views kept.

    Parameters
    ----------
    used : list of View
        The used views, flagged.
    drop : list of int
        Indices into `used` (:func:`views_to_drop`).

    Returns
    -------
    list of View
        The views kept, in order.
    """
    for k in drop:
        used[k].used, used[k].reason = False, f"dropped from the answer: {_reason(used[k])}"
    return [v for k, v in enumerate(used) if k not in drop]


def dropped_warning(dropped: list[View], n_used: int, T_before: Array, T_after: Array, interval: Interval, *, method_before: str,
                    method_after: str) -> WarningRecord:
    """The warning that the flagged views were dropped and the methods refitted, with how far X moved.

    Parameters
    ----------
    dropped : list of View
        The views dropped (named in the message).
    n_used : int
        How many views were used before.
    T_before, T_after : ndarray, shape (4, 4)
        The recommended answer ``T_cam2mount`` (mm) with all the views and without the dropped ones.
    interval : Interval
        The reported per-axis half-widths of the answer without them (deg, mm; None when not reported).
    method_before, method_after : str
        The methods recommended before and after.

    Returns
    -------
    WarningRecord
        Code ``views-dropped``, with the move per axis (rotation deg, translation mm).
    """
    e = x_error(estimate=T_before, truth=T_after)
    rot, trans = np.degrees(e[:3]), e[3:]
    vec = lambda v, n: "[" + ", ".join(f"{x:+.{n}f}" for x in v) + "]"  # noqa: E731
    via = method_after if method_before == method_after else f"{method_after} (with them: {method_before})"
    return WarningRecord("views-dropped", f"dropped from the answer {len(dropped)} of {n_used} views flagged above "
                         f"({', '.join(v.image for v in dropped)}), every method refitted on the {n_used - len(dropped)} left; "
                         f"keeping them would move X ({via}) by {vec(trans, 2)} mm in x, y, z and {vec(rot, 3)}° about x, y, z"
                         + _against(trans, rot, interval),
                         {"dropped": len(dropped), "views": n_used, "move_translation_mm": [float(x) for x in trans],
                          "move_rotation_deg": [float(x) for x in rot]})


def _against(trans: Array, rot: Array, interval: Interval) -> str:
    """How the move compares with the reported interval: the largest move in half-widths, and on which axis."""
    if interval.rotation_deg is None or interval.translation_mm is None:
        return ""
    r = np.abs(np.concatenate([rot, trans])) / np.maximum(np.concatenate([interval.rotation_deg, interval.translation_mm]), 1e-12)
    k = int(np.argmax(r))
    return f" — {r[k]:.1f}× the {100 * interval.probability:.2f} % interval's half-width {AXES[k]}" + (", outside it" if r[k] > 1 else "")


def model_fault_warning(flagged: list[View], n_used: int) -> WarningRecord:
    """The warning that most views are flagged: the model, not the views, is at fault, and none is dropped.

    Parameters
    ----------
    flagged : list of View
        The flagged views.
    n_used : int
        How many views were used.

    Returns
    -------
    WarningRecord
        Code ``flagged-most``, with the counts and the limit.
    """
    names = ", ".join(v.image for v in flagged[:4]) + (", …" if len(flagged) > 4 else "")
    return WarningRecord("flagged-most", f"{len(flagged)} of {n_used} views are flagged ({names}), more than the "
                         f"{MOST_FLAGGED_FRACTION:.0%} that can be a few bad views: the fault is the model — the declared arm figures, "
                         "the intrinsics or the distortion — not the views, so none is dropped and the answer uses all "
                         f"{n_used}; fix the model (declare the arm's [robot] figures, calibrate the intrinsics) and rerun",
                         {"flagged": len(flagged), "views": n_used, "limit_fraction": MOST_FLAGGED_FRACTION})


__all__ = ["MIN_VIEWS_LEFT", "MOST_FLAGGED_FRACTION", "dropped_warning", "flagged_views", "mark_dropped", "model_fault_warning", "views_to_drop"]
