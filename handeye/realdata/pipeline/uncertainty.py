"""Step 8 of ``calibrate``: the uncertainty of the answer ``T_cam2mount``.

Two estimates of its 1σ per axis — the full model's posterior (:func:`uncertainty_from_full_model`,
:func:`model_uncertainty`) and a bootstrap over views of the recommended method
(:mod:`handeye.realdata.pipeline.bootstrap`) — each a :class:`Sigma` with the degrees of freedom it is estimated
with and the Student-t multiplier of a 99.73 % interval (:func:`sigma_multiplier`); the answer's interval is the
wider per axis (:func:`interval_from`, an :class:`Interval`); a bootstrap far wider than the posterior is a
warning (:func:`sigma_disagreement`).  Rotations in degrees per axis (the σ of a rotation
vector's components), translations in mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import chi2 as chi2_distribution
from scipy.stats import norm as norm_distribution
from scipy.stats import t as t_distribution

from ...calibration.full_model import FullModelFit, FullModelPriors
from ...calibration.uncertainty import covariance_of_inverse
from ...core.validation import Array, MethodRefused
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .corrections import CORRECTION_QUANTILE, full_fit_dof
from .fitting import FULL_BA, solve_full_model
from .records import JsonReadable, MethodResult, View, WarningRecord

#: Probability of the per-axis intervals ``calibrate`` reports: that of ±3σ for a Gaussian with a known σ.
INTERVAL_PROBABILITY = 0.9973


@dataclass(frozen=True)
class Sigma(JsonReadable):
    """One estimate of the answer's 1σ per axis, unrounded.

    Attributes
    ----------
    rotation_deg, translation_mm : ndarray, shape (3,), or None
        1σ of the rotation vector's components (deg) and of the translation (mm); None when the estimate failed.
    source : str
        How it was estimated (the sentence the report shows), or why it could not be.
    dof : float or None
        Degrees of freedom of the σ (the full model's an integer).
    k_sigma : float or None
        Its multiplier for a :data:`INTERVAL_PROBABILITY` interval (:func:`sigma_multiplier`).
    fit_dof : int or None
        The full model's χ² degrees of freedom (None for a bootstrap).
    """

    rotation_deg: Array | None
    translation_mm: Array | None
    source: str
    dof: float | None = None
    k_sigma: float | None = None
    fit_dof: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON's σ (:func:`handeye.realdata.pipeline.report.sigma_json`)."""
        from .report import sigma_json

        return sigma_json(self)


@dataclass(frozen=True)
class Interval(JsonReadable):
    """The answer's per-axis half-widths of probability :data:`INTERVAL_PROBABILITY`.

    Attributes
    ----------
    rotation_deg, translation_mm : ndarray, shape (3,), or None
        Half-widths, deg and mm; None when no estimate had a σ.
    probability : float
    source : str
        Which estimates, with their multipliers.
    """

    rotation_deg: Array | None
    translation_mm: Array | None
    probability: float
    source: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON's ``interval_99_7`` (:func:`handeye.realdata.pipeline.report.interval_json`)."""
        from .report import interval_json

        return interval_json(self)


@dataclass(frozen=True)
class Uncertainty(JsonReadable):
    """The answer's uncertainty: the full model's σ, the bootstrap's, and the interval.

    Attributes
    ----------
    model : Sigma
        ``ba_full``'s posterior σ (of ``ba_full``'s answer, whatever the recommended method).
    bootstrap : Sigma
        The recommended method's bootstrap σ.
    interval : Interval
        The interval around the recommended answer.
    """

    model: Sigma
    bootstrap: Sigma
    interval: Interval

    def to_dict(self) -> dict[str, Any]:
        """The JSON's ``uncertainty`` (:func:`handeye.realdata.pipeline.report.uncertainty_json`)."""
        from .report import uncertainty_json

        return uncertainty_json(self)


def sigma_multiplier(dof: float) -> float:
    """Half-width, in estimated σ, of a per-axis interval of probability :data:`INTERVAL_PROBABILITY`.

    A σ estimated with ν degrees of freedom is itself uncertain: ``error / σ̂`` follows Student's t with ν
    degrees of freedom, not a Gaussian, so ±3σ̂ holds 99.73 % only for ν → ∞.  With 8 views (ν ≈ 5 for a
    20-resample bootstrap, :func:`~handeye.realdata.pipeline.bootstrap.bootstrap_dof`) ±3σ̂ holds about 97 % per axis and 83 % on all six axes at
    once; the t quantile (5.42 at ν = 5.1, 4.09 at ν = 9, 3.45 at ν = 19, 3.08 at ν = 100, 3.00 for ν = ∞) keeps
    99.73 %.

    Parameters
    ----------
    dof : float
        Degrees of freedom of the σ (inf for a known σ).

    Returns
    -------
    float
        The multiplier k: ``±k·σ̂`` holds :data:`INTERVAL_PROBABILITY` per axis.

    References
    ----------
    Student (1908). The probable error of a mean. Biometrika 6(1), 1–25.
    """
    if np.isnan(dof) or dof <= 0:
        raise ValueError(f"`dof`: expected a positive number of degrees of freedom (inf for a known σ), got {dof!r}")
    if np.isinf(dof):
        return float(norm_distribution.ppf(0.5 + INTERVAL_PROBABILITY / 2))
    return float(t_distribution.ppf(0.5 + INTERVAL_PROBABILITY / 2, dof))


def uncertainty_from_full_model(fit: FullModelFit, *, dof: int, n_views: int | None = None) -> Sigma:
    """1σ of ``T_cam2mount`` per axis from ``ba_full``'s posterior, scaled by its residuals when they exceed the model.

    The posterior covariance of X (the Jacobian of the whitened model, :attr:`FullModelFit.x_covariance`) is
    multiplied by ``max(1, χ²/dof)`` — the Birge ratio: a fit whose whitened residuals are larger than the declared
    pixel σ and arm priors allow has errors the model leaves out, and the covariance grows with them — and carried
    to ``T_cam2mount = X⁻¹`` (:func:`~handeye.calibration.uncertainty.covariance_of_inverse`).  This σ models
    every view's arm error, which a bundle adjustment that takes the arm as exact does not: on a simulated arm
    of 0.005° jitter that one's Jacobian claimed 0.017° about the optical axis where its error was 0.3°.

    The σ's degrees of freedom (``dof`` of the result, for ``k_sigma``) are the fit's, `dof`, while the fit passes its
    χ² test (:data:`CORRECTION_QUANTILE`).  When it fails, the excess that scales the covariance is error the model
    leaves out, and what the model leaves out on real data is mostly shared by a view's points (intrinsics,
    distortion): its size is then known from the `n_views` views rather than from the thousands of residuals, and
    ``k_sigma`` takes n − 1 degrees of freedom.

    Parameters
    ----------
    fit : FullModelFit
        ``ba_full``'s fit (its χ², its X = ``T_mount2cam`` and the posterior covariance of X).
    dof : int
        The fit's χ² degrees of freedom (:func:`~handeye.realdata.pipeline.corrections.full_fit_dof`).
    n_views : int, optional
        Views fitted (the σ's degrees of freedom when the fit fails its χ² test).

    Returns
    -------
    Sigma
        1σ per axis (deg, mm) with its source, ``dof``, ``fit_dof`` and ``k_sigma``.

    References
    ----------
    Birge, R. T. (1932). The calculation of errors by the method of least squares. Physical Review 40(2), 207–227.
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
    return Sigma(rotation_deg=np.degrees(sd[:3]), translation_mm=sd[3:], source=f"{FULL_BA}'s posterior covariance{scaled}",
                 dof=int(nu), k_sigma=sigma_multiplier(nu), fit_dof=int(dof))


def interval_from(model: Sigma | None, bootstrap: Sigma | None) -> Interval:
    """The answer's per-axis half-widths of probability :data:`INTERVAL_PROBABILITY`: the wider of the two estimates'.

    Each estimate gives ``k_sigma · σ`` per axis (:func:`sigma_multiplier`); an estimate without σ (or None) is left
    out (``calibrate`` leaves the full model out when another method's answer is recommended: its σ is ``ba_full``'s).
    The two fail in different ways — the model's when the data hold errors it does not describe, the bootstrap's
    when the views are few — so the interval takes the wider per axis.

    Parameters
    ----------
    model, bootstrap : Sigma or None
        The full model's and the bootstrap's σ.

    Returns
    -------
    Interval
        Half-widths per axis (deg, mm), or None in both when neither has a σ.
    """
    parts, names = [], []
    for name, u in (("full model", model), ("bootstrap", bootstrap)):
        if u is None or u.rotation_deg is None:
            continue
        parts.append(u.k_sigma * np.concatenate([u.rotation_deg, u.translation_mm]))
        names.append(f"{name} ±{u.k_sigma:.2f}σ")
    if not parts:
        return Interval(None, None, INTERVAL_PROBABILITY, "no σ to give an interval")
    w = np.max(parts, axis=0)
    return Interval(w[:3], w[3:], INTERVAL_PROBABILITY, "the wider per axis of " + " and ".join(names) if len(names) > 1 else names[0])


def sigma_disagreement(model: Sigma, bootstrap: Sigma, *, probability: float = CORRECTION_QUANTILE) -> WarningRecord | None:
    """A warning when one estimator's bootstrap σ exceeds its full-model σ by more than the bootstrap's scatter allows, else None.

    Both σ describe ``ba_full``'s answer (call it only when ``ba_full`` is recommended: another method's bootstrap is
    larger by its efficiency, not by a model error).  A bootstrap σ with ν degrees of freedom (:func:`~handeye.realdata.pipeline.bootstrap.bootstrap_dof`)
    scatters about the true σ as ``√(χ²_ν/ν)``, so a ratio above ``√(χ²_ν(p)/ν)`` on any axis (p = `probability`, per
    axis) means the views differ from one another by more than the model's pixel σ and arm priors explain.

    Parameters
    ----------
    model, bootstrap : Sigma
        ``ba_full``'s posterior σ and its bootstrap σ (with ``dof``).
    probability : float
        The per-axis quantile of the test.

    Returns
    -------
    WarningRecord or None
        Code ``sigma-disagreement``, with the largest ratio, its axis, the limit and ν.
    """
    if model.rotation_deg is None or bootstrap.rotation_deg is None:
        return None
    sm = np.concatenate([model.rotation_deg, model.translation_mm])
    sb = np.concatenate([bootstrap.rotation_deg, bootstrap.translation_mm])
    nu = float(bootstrap.dof)
    limit = float(np.sqrt(chi2_distribution.ppf(probability, nu) / nu))
    ratio = np.divide(sb, sm, out=np.zeros_like(sb), where=sm > 0)  # an axis the model holds exactly has no ratio
    k = int(np.argmax(ratio))
    if ratio[k] <= limit:
        return None
    axis = ["rotation about x", "rotation about y", "rotation about z", "translation in x", "translation in y", "translation in z"][k]
    return WarningRecord("sigma-disagreement", f"uncertainty: the bootstrap's σ of {FULL_BA} is {ratio[k]:.1f}× its posterior σ ({axis}), more "
                         f"than the {limit:.2f}× the bootstrap's own scatter allows ({100 * probability:g} %, {nu:.1f} degrees of freedom): "
                         "the views differ by more than the pixel σ and the arm's priors explain — the interval takes the bootstrap's "
                         "width; check the intrinsics, the distortion model and the [robot] figures",
                         {"ratio": float(ratio[k]), "axis": axis, "limit": limit, "dof": nu})


def model_uncertainty(dataset: Dataset, used: list[View], Ts_gripper2base: Array, camera: PinholeCamera, priors: FullModelPriors,
                      full: MethodResult | None) -> Sigma:
    """The full model's σ (:func:`uncertainty_from_full_model`) from ``ba_full``'s result among the methods, fitting it when absent.

    Parameters
    ----------
    dataset : Dataset
        Its setup and touch.
    used : list of View
        The used views.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        Their robot poses, gripper → base, mm.
    camera : PinholeCamera
        The intrinsics.
    priors : FullModelPriors
        ``ba_full``'s priors.
    full : MethodResult or None
        ``ba_full`` among the evaluated methods (None when another method alone was asked for: it is fitted here).

    Returns
    -------
    Sigma
        The posterior σ, or no σ with the reason the full model could not be fitted.
    """
    if full is not None and full.fit is None:
        return Sigma(None, None, f"full model not possible: {full.refused}")
    if full is not None:
        fit = full.fit
    else:  # one other method was asked for: the full model is fitted for the uncertainty alone
        try:
            _, _, fit = solve_full_model(setup=dataset.setup, Ts_gripper2base=Ts_gripper2base, views=used, camera=camera, priors=priors,
                                         p_touch_base_mm=dataset.p_touch_base_mm)
        except (MethodRefused, np.linalg.LinAlgError) as exc:  # a defect propagates
            return Sigma(None, None, f"full model not possible: {exc}")
    dof = full_fit_dof(used, setup=dataset.setup, priors=priors, p_touch_base_mm=dataset.p_touch_base_mm)
    return uncertainty_from_full_model(fit, dof=dof, n_views=len(used))


__all__ = ["INTERVAL_PROBABILITY", "Interval", "Sigma", "Uncertainty", "interval_from", "model_uncertainty", "sigma_disagreement",
           "sigma_multiplier", "uncertainty_from_full_model"]
