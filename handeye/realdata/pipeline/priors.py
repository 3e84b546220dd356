"""The full model's priors on a data set: the pixel σ from the PnP residuals, the arm's from ``[robot]``, the touch's.

Owns :func:`pixel_sigma_from_pnp`, :func:`full_model_priors` and what it assumed (:func:`prior_warnings`).
Pixels in px, positions in mm, orientations in radians.
"""

from __future__ import annotations

import numpy as np

from ...calibration.full_model import FullModelPriors
from ...core.setups import setup_named
from ...experiments.noise import RP_PER_SIGMA
from ..dataset import Dataset
from .fitting import FULL_BA
from .records import View, WarningRecord


def pixel_sigma_from_pnp(views: list[View]) -> float:
    """σ of one corner coordinate, px, from the views' PnP residuals.

    ``σ² = Σ_i m_i·rms_i² / (2·Σ_i m_i − 6·n)``: the squared residuals of every view's PnP fit (``reprojection_px``,
    the RMS of m_i point distances, so m_i·rms_i² is that view's sum of squares over 2·m_i coordinates) over the
    degrees of freedom left after the 6 pose parameters of each of the n views.  It holds whatever the images
    do not fit with the given intrinsics (lens distortion not modelled, a bent board) as well as the detector's
    noise — the error the full model must treat as pixel noise.

    Parameters
    ----------
    views : list of View
        Used views with ``image_points`` (m_i, 2) and ``reprojection_px`` (their PnP RMS, px).

    Returns
    -------
    float
        σ per coordinate, px.
    """
    m = np.array([len(v.image_points) for v in views], dtype=float)
    rms = np.array([v.reprojection_px for v in views], dtype=float)
    dof = 2 * m.sum() - 6 * len(views)
    if dof <= 0:
        raise ValueError(f"`views`: expected more corner coordinates than the 6 pose parameters per view, got {2 * m.sum():.0f} for {len(views)} views")
    return float(np.sqrt(np.sum(m * rms**2) / dof))


def full_model_priors(dataset: Dataset, views: list[View]) -> FullModelPriors:
    """The priors of ``ba_full`` on a data set: pixel σ from the PnP residuals, the arm's from ``[robot]``, the touch's.

    ``[robot] repeatability_mm`` is the published ISO 9283 RP (σ per axis = RP / :data:`RP_PER_SIGMA`) and
    ``jitter_deg`` the 1σ per axis of the orientation error; a figure not declared is the package's nominal arm
    (:data:`handeye.experiments.noise.NOMINAL`: the UR10's ±0.1 mm, 0.005°), which :func:`prior_warnings` says.
    The touch (eye-in-hand, ``[touch]``) enters with its declared ``sigma_mm``, or the nominal 0.5 mm.

    Parameters
    ----------
    dataset : Dataset
        Its ``[robot]`` and ``[touch]`` tables.
    views : list of View
        The used views (their PnP residuals give the pixel σ, :func:`pixel_sigma_from_pnp`).

    Returns
    -------
    FullModelPriors
        Pixel σ (px), repeatability σ per axis (mm), jitter σ per axis (rad), touch σ per axis (mm, or None).
    """
    from ...experiments.noise import NOMINAL

    rep = NOMINAL.repeatability_sigma_mm if dataset.repeatability_mm is None else dataset.repeatability_mm / RP_PER_SIGMA
    jit = NOMINAL.jitter_sigma_rad if dataset.jitter_deg is None else float(np.radians(dataset.jitter_deg))
    touch = None
    if dataset.p_touch_base_mm is not None and setup_named(dataset.setup).touch_possible:
        touch = NOMINAL.touch_sigma_mm if dataset.touch_sigma_mm is None else dataset.touch_sigma_mm
    return FullModelPriors(pixel_sigma_px=pixel_sigma_from_pnp(views), repeatability_sigma_mm=float(rep), jitter_sigma_rad=float(jit),
                           touch_sigma_mm=touch)


def prior_warnings(dataset: Dataset) -> tuple[WarningRecord, ...]:
    """What :func:`full_model_priors` assumed for `dataset`: the nominal arm, the nominal touch σ.

    Parameters
    ----------
    dataset : Dataset
        Its ``[robot]`` and ``[touch]`` tables.

    Returns
    -------
    tuple of WarningRecord
        ``robot-priors-nominal`` when a ``[robot]`` figure is missing, ``touch-sigma-nominal`` when a usable touch
        has no ``sigma_mm``.
    """
    from ...experiments.noise import NOMINAL

    warnings = []
    missing = [k for k in ("repeatability_mm", "jitter_deg") if getattr(dataset, k) is None]
    if missing:
        warnings.append(WarningRecord("robot-priors-nominal", f"{FULL_BA}: no [robot] {' / '.join(missing)} in dataset.toml: assumed the "
                                      f"package's nominal arm (repeatability RP {NOMINAL.repeatability_sigma_mm * RP_PER_SIGMA:.2g} mm = σ "
                                      f"{NOMINAL.repeatability_sigma_mm:.3g} mm per axis, jitter {NOMINAL.jitter_sigma_deg:.3g}° per axis); "
                                      "declare your arm's published figures",
                                      {"missing": " / ".join(missing), "repeatability_sigma_mm": NOMINAL.repeatability_sigma_mm,
                                       "jitter_sigma_deg": NOMINAL.jitter_sigma_deg}))
    if dataset.p_touch_base_mm is not None and setup_named(dataset.setup).touch_possible and dataset.touch_sigma_mm is None:
        warnings.append(WarningRecord("touch-sigma-nominal", f"{FULL_BA}: the touch has no [touch] sigma_mm: assumed "
                                      f"{NOMINAL.touch_sigma_mm:g} mm per axis", {"touch_sigma_mm": NOMINAL.touch_sigma_mm}))
    return tuple(warnings)


__all__ = ["RP_PER_SIGMA", "full_model_priors", "pixel_sigma_from_pnp", "prior_warnings"]
