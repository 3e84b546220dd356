"""Disagreement between the methods, stated: which methods consistent with the data differ from the recommended
answer by more than their own scatter explains, by how much, along which axis of X, and whether the reported
interval covers them.

Owns :data:`CONSISTENT_FACTOR`, :class:`Disagreement`, :func:`consistent_methods`, :func:`jackknife_difference`,
:func:`disagreements` and :func:`disagreement_warning`.
Rotations in degrees (about the axes of X's destination frame, :func:`handeye.core.metrics.x_error`), translations
in mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.metrics import x_error
from ...core.validation import Array
from .records import MethodResult, WarningRecord
from .uncertainty import Interval, sigma_multiplier

#: A method is consistent with the data when its held-out board-pose error is at most this multiple of the lowest.
#: Measured (H, issue 19): on the committed 10x10 set, with the solvers in millimetres, Li (5.1×) and Daniilidis
#: (15.6×) were far off and the others within 1.40× of ``ba_full``; with the unit-invariant solvers (item 5) every
#: method is within 1.84× (Li), on the ChArUco eye-to-hand set within 1.48× (Andreff).  On 25 simulated sets of 10 views with 25° turns (good designs, bad
#: poses, an arm 3× worse than declared; eye-in-hand and eye-to-hand) every method but Li was within 2.8× of the lowest, Li at 3.0–25×.
#: Whether they disagree is then their difference against its own jackknife σ (:func:`disagreements`), so the factor
#: only keeps out methods that the held-out error already rejects.  Measured on 26 runs (15 with 25° turns, 11 with
#: 5°: no two views > ~10° apart, Tsai refused): the warning fired once (an arm 3× worse on a weak design,
#: ``ba_reprojection`` 4.4 mm along x at 4.3σ), and the recommended answer's 99.73 % interval held the truth in all
#: 26 runs (largest |error| / half-width 1.00, on that same weak run), while the methods outside the interval had
#: errors of 1–19 half-widths: the methods outside are the wrong ones, so the interval is not widened to cover them.
#: On the real sets: ChArUco, Andreff −27 mm along y at 5.5σ (the interval ±3.4 mm) is stated; on 10x10 the
#: methods lie 35–67 mm along z from ``ba_full`` (3–6× the interval) but within 2.3σ of their leave-one-out scatter
#: (a rotation-poor design: each view moves them far), so nothing is stated there.
CONSISTENT_FACTOR = 3.0
AXES = ("about x", "about y", "about z", "along x", "along y", "along z")


@dataclass(frozen=True)
class Disagreement:
    """One consistent method's answer further from the recommended one than the two methods' own scatter explains.

    Attributes
    ----------
    method : str
        The method.
    difference : ndarray, shape (6,)
        Its answer minus the recommended one: rotation (deg) about x, y, z, then translation (mm) along x, y, z.
    sigma : ndarray, shape (6,)
        The jackknife σ of that difference over the leave-one-out refits (deg, mm).
    k_sigma : float
        The multiplier of σ beyond which the difference is more than the scatter explains (99.73 %, Student's t).
    half_width : ndarray, shape (6,)
        The reported interval's half-widths on the same axes (deg, mm).
    axis : int
        The axis (0–5, :data:`AXES`) where ``|difference| / sigma`` is largest.
    """

    method: str
    difference: np.ndarray
    sigma: np.ndarray
    k_sigma: float
    half_width: np.ndarray
    axis: int

    @property
    def covered(self) -> bool:
        """The reported interval around the recommended answer holds this method's answer on every axis."""
        return bool(np.all(np.abs(self.difference) <= self.half_width))

    def to_dict(self) -> dict[str, Any]:
        """The JSON's row: ``method``, ``axis`` (:data:`AXES`), ``unit``, and on that axis ``difference``, ``sigma``,
        ``half_width`` (deg or mm, 4 significant digits); ``k_sigma``, ``covered``."""
        a, g = self.axis, lambda x: float(f"{x:.4g}")  # noqa: E731
        return {"method": self.method, "axis": AXES[a], "unit": "deg" if a < 3 else "mm", "difference": g(self.difference[a]),
                "sigma": g(self.sigma[a]), "half_width": g(self.half_width[a]), "k_sigma": g(self.k_sigma), "covered": self.covered}


def _as_axes(e: Array) -> Array:
    return np.concatenate([np.degrees(e[:3]), e[3:]])


def jackknife_difference(m: MethodResult, best: MethodResult) -> tuple[Array, Array, int] | None:
    """`m`'s answer minus `best`'s, per axis, and its jackknife σ over the leave-one-out refits both made.

    Parameters
    ----------
    m, best : MethodResult
        Two methods with their ``T_cam2mount`` and ``holdout_T_cam2mount`` (mm) on the same views.

    Returns
    -------
    tuple (difference (6,), sigma (6,), n) or None
        Rotation in deg about x, y, z then translation in mm; n the refits both made (None when fewer than 3).
    """
    pairs = [(a, b) for a, b in zip(m.holdout_T_cam2mount, best.holdout_T_cam2mount) if a is not None and b is not None]
    if len(pairs) < 3:
        return None
    d = _as_axes(x_error(estimate=m.T_cam2mount, truth=best.T_cam2mount))
    reps = np.array([_as_axes(x_error(estimate=a, truth=b)) for a, b in pairs])
    n = len(reps)
    sigma = np.sqrt((n - 1) / n * np.sum((reps - reps.mean(axis=0)) ** 2, axis=0))
    return d, sigma, n


def consistent_methods(methods: list[MethodResult]) -> list[MethodResult]:
    """The methods that ran with held-out board-pose error within :data:`CONSISTENT_FACTOR` of the lowest.

    Parameters
    ----------
    methods : list of MethodResult
        Every method run (its ``holdout_translation_mm``, mm, and ``T_cam2mount``).

    Returns
    -------
    list of MethodResult
        The consistent ones, in the order given.
    """
    ran = [m for m in methods if m.T_cam2mount is not None and m.holdout_translation_mm is not None
           and np.isfinite(m.holdout_translation_mm)]
    if not ran:
        return []
    lowest = min(m.holdout_translation_mm for m in ran)
    return [m for m in ran if m.holdout_translation_mm <= CONSISTENT_FACTOR * lowest]


def disagreements(methods: list[MethodResult], best: MethodResult, interval: Interval) -> list[Disagreement]:
    """The consistent methods whose answer differs from `best`'s by more than the jackknife σ of the difference explains.

    The difference of two methods on the same views is tested against its own scatter: its jackknife σ over the
    leave-one-out refits both methods made (the two answers' errors are correlated, and this σ keeps that), beyond
    Student's t quantile of :data:`~handeye.realdata.pipeline.uncertainty.INTERVAL_PROBABILITY` for n − 1 degrees of freedom.

    Parameters
    ----------
    methods : list of MethodResult
        Every method run.
    best : MethodResult
        The recommended method (its ``T_cam2mount``, mm, and its refits).
    interval : Interval
        The reported per-axis half-widths (``rotation_deg``, ``translation_mm``; None: none reported, nothing tested).

    Returns
    -------
    list of Disagreement
        One per disagreeing method, by decreasing ``|difference| / sigma`` on its axis.

    References
    ----------
    Efron, B., Stein, C. (1981). The jackknife estimate of variance. The Annals of Statistics 9(3), 586–596.
    """
    if interval.rotation_deg is None or interval.translation_mm is None:
        return []
    h = np.concatenate([np.asarray(interval.rotation_deg, dtype=float), np.asarray(interval.translation_mm, dtype=float)])
    found = []
    for m in consistent_methods(methods):
        got = None if m.name == best.name else jackknife_difference(m, best)
        if got is None:
            continue
        d, sigma, n = got
        k = sigma_multiplier(n - 1)
        z = np.abs(d) / np.maximum(sigma, 1e-12)
        if np.max(z) > k:
            found.append(Disagreement(method=m.name, difference=d, sigma=sigma, k_sigma=k, half_width=h, axis=int(np.argmax(z))))
    return sorted(found, key=lambda g: -abs(g.difference[g.axis]) / g.sigma[g.axis])


def disagreement_warning(found: list[Disagreement], best: str, probability: float) -> WarningRecord | None:
    """The warning stating the disagreement (methods, axis, size, the interval it exceeds), or None when there is none.

    Parameters
    ----------
    found : list of Disagreement
        :func:`disagreements`.
    best : str
        The recommended method.
    probability : float
        The interval's probability (0.9973).

    Returns
    -------
    WarningRecord or None
        Code ``methods-disagree``, with per method the axis, the difference and the half-width.
    """
    if not found:
        return None
    unit = lambda a: "°" if a < 3 else " mm"  # noqa: E731
    parts = [f"{g.method} {g.difference[g.axis]:+.3g}{unit(g.axis)} {AXES[g.axis]} ({abs(g.difference[g.axis]) / g.sigma[g.axis]:.1f}σ of "
             f"their difference, σ {g.sigma[g.axis]:.2g}{unit(g.axis)}; the interval ±{g.half_width[g.axis]:.3g}{unit(g.axis)} "
             + ("covers it)" if g.covered else "does not cover it)") for g in found]
    return WarningRecord("methods-disagree", f"methods consistent with the data (held-out board-pose error within "
                         f"{CONSISTENT_FACTOR:g}× the lowest) differ from {best} by more than their own scatter over the views "
                         f"explains ({100 * probability:.2f} %, jackknife of the leave-one-out refits): {'; '.join(parts)} — a "
                         "bias of one method on these data (a camera model or arm figures that do not fit, or a weak design), "
                         "not noise; a design that turns the views more, about more axes, or a better model brings them together",
                         {"methods": ", ".join(g.method for g in found), "axes": ", ".join(AXES[g.axis] for g in found),
                          "covered": all(g.covered for g in found), "largest_difference": float(found[0].difference[found[0].axis])})


__all__ = ["AXES", "CONSISTENT_FACTOR", "Disagreement", "consistent_methods", "disagreement_warning", "disagreements", "jackknife_difference"]
