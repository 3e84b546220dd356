"""Plan a protocol before any image is taken: the predicted accuracy of a design and an estimator.

:func:`predict_accuracy` linearises every error source of the full measurement model — the model
of :mod:`handeye.calibration.full_model` and its bound — through the whole chain
(:func:`handeye.experiments.noise.measurements_from_errors`) *and the chosen estimator*: corner
noise (per coordinate), the touch (per axis), the arm's position repeatability and orientation
jitter at each view, and the intrinsics given to the estimators (fx, fy, cx, cy, k1, independent,
each with the σ the noise model's error means, :meth:`~handeye.experiments.noise.NoiseModel.intrinsics_sigma`).
``Σ_X = Σ_k σ_k² g_k g_kᵀ`` with ``g_k = ∂(δθ, δt)/∂n_k`` by finite differences, so the prediction
holds for any estimator, efficient or not, as long as the errors are small enough to be linear
(:func:`monte_carlo` draws the same errors instead; notebook 09 compares them).  The prediction
also carries the full-model Cramér–Rao bound [1]_ of the design (what the best estimator could reach).

This module owns the prediction.  What accuracy is achievable per design — the table of issue 10,
``python -m handeye achievable`` — is :mod:`handeye.experiments.planning_table`; reading it (advice
per image budget and goal, display rows, the text table) is :mod:`handeye.experiments.planning_advice`.
Every name of both is reachable from here too.

References
----------
.. [1] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical
   parameters," *Bulletin of the Calcutta Mathematical Society*, vol. 37, pp. 81–91, 1945;
   H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..calibration.full_model import INTRINSICS, default_touches, full_model_crb
from ..core.metrics import x_error
from ..core.validation import Array
from .designs import Design, rotation_design, run_method, translation_design
from .noise import MeasurementErrors, NoiseModel, measurements_from_errors, noise_with_touches, random_errors
from .planning_advice import (
    GOALS, advice_by_goal, advice_rows, bound_coverage, efficiency_range, format_achievable, share_rows, table_rows,
    translations_against_rotations,
)
from .planning_table import (
    MOVE_SCALES, NOISE_CELLS, OPTICAL_AXIS_MOVE_MM, ROTATION_VIEWS, TABLE_METHODS, TOUCH_COUNTS, Protocol, achievable_table,
    best_translation_protocol, design_with_optical_axis_move, fewest_rotation_views, full_bound, table_protocols,
    translation_candidates,
)


@dataclass(frozen=True)
class Prediction:
    """Predicted RMS errors of X, each noise source's share of the variance, the bias and the full-model bound.

    Attributes
    ----------
    rotation_rms_deg, translation_rms_mm : float
        Predicted RMS error of X's rotation (deg) and translation (mm): √(variance + bias²).
    rotation_share, translation_share : dict of str → float
        Each source's share of the predicted variance (keys of :data:`SOURCES`), summing to 1.
    rotation_bias_deg, translation_bias_mm : float
        The estimator's error on exact data (0 for a consistent estimator).
    rotation_bound_deg, translation_bound_mm : float or None
        The design's full-model Cramér–Rao bound
        (:func:`~handeye.calibration.full_model.full_model_crb`); None where it does not apply (no
        corner noise).
    """

    rotation_rms_deg: float
    translation_rms_mm: float
    rotation_share: dict[str, float]
    translation_share: dict[str, float]
    rotation_bias_deg: float = 0.0
    translation_bias_mm: float = 0.0
    rotation_bound_deg: float | None = None
    translation_bound_mm: float | None = None



def x_from_errors(design: Design, estimator: str, errors: MeasurementErrors, noise: NoiseModel) -> Array:
    """X (``T_gripper2cam``) that `estimator` returns from `design`'s measurements under `errors`.

    Parameters
    ----------
    design : Design
        The planned poses, camera, board and truth.
    estimator : str
        A method :func:`~handeye.experiments.designs.run_method` runs on the design.
    errors : MeasurementErrors
        The errors of this evaluation (zeros: exact data).
    noise : NoiseModel
        Passed on to the measurements (the intrinsics given, when `errors` carries none; ``ba_full``'s priors).

    Returns
    -------
    ndarray, shape (4, 4)
        The estimate of X, gripper → camera, mm.
    """
    return run_method(estimator, design=design, measurements=measurements_from_errors(design, errors, noise=noise))


#: The sources: (label, field of MeasurementErrors, finite-difference step).  Their σ come from :func:`source_sigmas`.
SOURCES = (("pixel", "corners_px", 1e-3), ("touch", "touch_mm", 1e-3), ("repeatability", "position_mm", 1e-3),
           ("jitter", "rotation_rad", 1e-6), ("intrinsics", "intrinsics", None))
#: Finite-difference steps of the intrinsics (fx, fy, cx, cy in px; k1).
INTRINSICS_STEPS = (1e-3, 1e-3, 1e-3, 1e-3, 1e-6)


def source_sigmas(design: Design, noise: NoiseModel) -> dict[str, Array]:
    """The σ of every scalar error of each source, shaped like its field of :class:`MeasurementErrors`.

    Parameters
    ----------
    design : Design
        The planned design (n views, m corners).
    noise : NoiseModel
        The σ of every source; the intrinsics errors read as σ (:meth:`~handeye.experiments.noise.NoiseModel.intrinsics_sigma`).

    Returns
    -------
    dict of str → ndarray
        Keys the labels of :data:`SOURCES`: ``pixel`` (n, m, 2) px, ``touch`` (3,) mm, ``repeatability``
        (n, 3) mm, ``jitter`` (n, 3) rad, ``intrinsics`` (5,) px, px, px, px, 1.
    """
    zero = MeasurementErrors.zeros(design)
    return {"pixel": np.full(zero.corners_px.shape, noise.pixel_sigma_px), "touch": np.full(3, noise.touch_sigma_mm),
            "repeatability": np.full(zero.position_mm.shape, noise.repeatability_sigma_mm),
            "jitter": np.full(zero.rotation_rad.shape, noise.jitter_sigma_rad), "intrinsics": noise.intrinsics_sigma(design.camera)}


def predict_accuracy(*, design: Design, estimator: str, noise: NoiseModel, n_touches: int = 1) -> Prediction:
    """Predicted RMS rotation (deg) and translation (mm) error of X for a planned design and estimator.

    The linear propagation of every source of the full model through the chain and `estimator`
    (module docstring), with the design's full-model bound beside it.

    Parameters
    ----------
    design : Design
        The planned poses, camera, board and (nominal) truth, e.g. from
        :func:`handeye.experiments.designs.translation_design` or ``rotation_design``.
    estimator : str
        Any method of :data:`handeye.calibration.names.METHODS` that can run on the design.
    noise : NoiseModel
        The error sources; the intrinsics errors are read as σ (independent per parameter).
    n_touches : int
        Touches averaged (the touch error's std divides by √n); used by the translation methods
        and by ``ba_full`` when the data carry a touch.

    Returns
    -------
    Prediction
        The predicted RMS errors, each source's share, the bias on exact data and the design's
        full-model bound.
    """
    noise = noise_with_touches(noise, n_touches)
    zero = replace(MeasurementErrors.zeros(design), intrinsics=np.zeros(len(INTRINSICS)))
    X0 = x_from_errors(design, estimator, zero, noise)
    bias = x_error(estimate=X0, truth=design.T_gripper2cam)
    sigmas = source_sigmas(design, noise)
    cov = {}
    for label, key, h in SOURCES:
        c = np.zeros((6, 6))
        for idx in np.ndindex(getattr(zero, key).shape):
            sigma = sigmas[label][idx]
            if sigma <= 0:
                continue
            step = INTRINSICS_STEPS[idx[0]] if h is None else h
            arrays = {k: np.array(getattr(zero, k), copy=True) for k in ("position_mm", "rotation_rad", "corners_px", "touch_mm", "intrinsics")}
            arrays[key][idx] = step
            g = x_error(estimate=x_from_errors(design, estimator, MeasurementErrors(**arrays), noise), truth=X0) / step
            c += sigma**2 * np.outer(g, g)
        cov[label] = c
    total = sum(cov.values())
    rot_var, trans_var = np.trace(total[:3, :3]), np.trace(total[3:, 3:])
    share = lambda blk, var: {k: (float(np.trace(v[blk, blk]) / var) if var > 0 else 0.0) for k, v in cov.items()}  # noqa: E731
    b_rot, b_trans = float(np.linalg.norm(bias[:3])), float(np.linalg.norm(bias[3:]))
    # the touches are already averaged into `noise`: one touch of that σ for pure translations, none for rotation designs
    bound = full_model_crb(design=design, noise=noise, n_touches=default_touches(design.Ts_gripper2base)) if noise.pixel_sigma_px > 0 else None
    return Prediction(rotation_rms_deg=float(np.degrees(np.sqrt(rot_var + b_rot**2))), translation_rms_mm=float(np.sqrt(trans_var + b_trans**2)),
                      rotation_share=share(slice(0, 3), rot_var), translation_share=share(slice(3, 6), trans_var),
                      rotation_bias_deg=float(np.degrees(b_rot)), translation_bias_mm=b_trans,
                      rotation_bound_deg=None if bound is None else bound.rotation_std_deg,
                      translation_bound_mm=None if bound is None else bound.translation_std_mm)


def monte_carlo(*, design: Design, estimator: str, noise: NoiseModel, n_touches: int = 1, trials: int,
                rng: np.random.Generator) -> tuple[float, float]:
    """RMS rotation (deg) and translation (mm) error of X over `trials` random draws of `noise`.

    The check of :func:`predict_accuracy`: the same chain, with the errors drawn instead of linearised
    (the intrinsics errors too, per trial, with the σ the noise model's errors mean).

    Parameters
    ----------
    design, estimator, noise, n_touches
        As for :func:`predict_accuracy`.
    trials : int
        Random draws.
    rng : numpy.random.Generator
        The source of the draws (:func:`~handeye.experiments.noise.random_errors`, intrinsics ``"random"``).

    Returns
    -------
    rotation_rms_deg, translation_rms_mm : float
        RMS rotation error (deg) and translation error (mm) of X over the trials.
    """
    noise = noise_with_touches(noise, n_touches)
    rot, trans = [], []
    for _ in range(trials):
        errors = random_errors(design, noise, rng=rng, intrinsics="random")
        e = x_error(estimate=x_from_errors(design, estimator, errors, noise), truth=design.T_gripper2cam)
        rot.append(np.linalg.norm(e[:3]))
        trans.append(np.linalg.norm(e[3:]))
    return float(np.degrees(np.sqrt(np.mean(np.square(rot))))), float(np.sqrt(np.mean(np.square(trans))))


def evaluate_protocols(candidates: list[tuple[str, Design, str, int]], *, noise: NoiseModel, trials: int, seed: int) -> list[dict]:
    """Predicted and Monte Carlo accuracy of candidate protocols, with the full-model bound, one row each.

    Parameters
    ----------
    candidates : list of (label, design, estimator, n_touches)
        The protocols: a label, a :class:`~handeye.experiments.designs.Design`, a method that runs on
        it and the touches averaged.
    noise : NoiseModel
        The error sources.
    trials : int
        Monte Carlo trials per candidate.
    seed : int
        Candidate k's trials draw from ``default_rng([seed, k])``.

    Returns
    -------
    list of dict
        One row per candidate: protocol, images, the predicted, Monte Carlo and bound RMS of the
        rotation (deg) and the translation (mm), and the source with the largest rotation share.
    """
    rows = []
    for k, (label, design, estimator, touches) in enumerate(candidates):
        p = predict_accuracy(design=design, estimator=estimator, noise=noise, n_touches=touches)
        mc_rot, mc_trans = monte_carlo(design=design, estimator=estimator, noise=noise, n_touches=touches, trials=trials,
                                       rng=np.random.default_rng([seed, k]))
        rows.append({"protocol": label, "images": len(design.Ts_gripper2base), "predicted rotation (deg)": p.rotation_rms_deg,
                     "Monte Carlo (deg)": mc_rot, "bound (deg)": p.rotation_bound_deg, "predicted translation (mm)": p.translation_rms_mm,
                     "Monte Carlo (mm)": mc_trans, "bound (mm)": p.translation_bound_mm,
                     "largest source": max(p.rotation_share, key=p.rotation_share.get)})
    return rows


#: The names of this module and those it re-exports from :mod:`~handeye.experiments.planning_table` and
#: :mod:`~handeye.experiments.planning_advice` (the old paths of notebooks, docs and the command line).
__all__ = [
    "rotation_design", "translation_design",  # the designs planned, as a notebook reaches them
    "Prediction", "SOURCES", "INTRINSICS_STEPS", "x_from_errors", "source_sigmas", "predict_accuracy", "monte_carlo",
    "evaluate_protocols",
    "NOISE_CELLS", "ROTATION_VIEWS", "MOVE_SCALES", "TOUCH_COUNTS", "OPTICAL_AXIS_MOVE_MM", "TABLE_METHODS", "Protocol",
    "design_with_optical_axis_move", "full_bound", "translation_candidates", "best_translation_protocol", "table_protocols",
    "achievable_table", "fewest_rotation_views",
    "GOALS", "format_achievable", "advice_by_goal", "table_rows", "share_rows", "advice_rows", "efficiency_range",
    "bound_coverage", "translations_against_rotations",
]
