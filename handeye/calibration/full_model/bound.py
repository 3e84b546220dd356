"""The full model's Cramér–Rao bound for X and its split into one share per noise source.

References
----------
.. [1] H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946 (§32.3).
.. [2] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical parameters",
   *Bulletin of the Calcutta Mathematical Society* 37, 81–91, 1945.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ...core.validation import POSE_ATOL, check_transform, check_transforms
from ...world.camera import Checkerboard, PinholeCamera
from ..uncertainty import XCovariance
from .model import _Model
from .priors import SOURCES, FullModelPriors, default_touches
from .solver import _inverse_information, _posterior_from_normal_equations

def _truth_model(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                 T_target2base: ArrayLike, priors: FullModelPriors, information: bool = True) -> Any:
    """The model linearised at the truth and (`information`) its dense JᵀJ there (J whitened: unit-variance residuals)."""
    if not isinstance(priors, FullModelPriors):
        raise ValueError(f"`priors`: expected a FullModelPriors, got {type(priors).__name__}")
    if priors.pixel_sigma_px <= 0:
        raise ValueError(f"`priors.pixel_sigma_px`: the full-model bound needs corner noise > 0 (exact corners carry infinite "
                         f"information), got {priors.pixel_sigma_px!r}")
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    X = check_transform(T_gripper2cam, "T_gripper2cam", atol=POSE_ATOL)
    B = check_transform(T_target2base, "T_target2base", atol=POSE_ATOL)
    model = _Model(board=board, camera=camera, Ts_gripper2base=Ts, X0=X, B0=B, priors=priors, p_touched=B[:3, 3], corners=None)
    return (model, model.normal_equations(np.zeros(model.n_free)).H) if information else model


def crb_full_model(*, board: Checkerboard, camera: PinholeCamera, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike,
                   T_target2base: ArrayLike, priors: FullModelPriors) -> XCovariance:
    """Cramér–Rao bound of X = ``T_gripper2cam`` under every error source of `priors` at once.

    Parameters
    ----------
    board : Checkerboard
    camera : PinholeCamera
        The true intrinsics (the prior on κ is centred on them).
    Ts_gripper2base : array_like, shape (n, 4, 4)
        The commanded poses, gripper → base, mm.
    T_gripper2cam : array_like, shape (4, 4)
        The true X, gripper → camera.
    T_target2base : array_like, shape (4, 4)
        The true board pose, board → base.
    priors : FullModelPriors
        Every source's σ; ``pixel_sigma_px`` must be > 0.

    Returns
    -------
    XCovariance
        The X block of (JᵀJ)⁻¹, J the whitened Jacobian of the full model at the truth.

    Raises
    ------
    DegenerateMotionError
        Some parameter is not determined (pure translations without a touch).

    References
    ----------
    .. [1] H. Cramér, *Mathematical Methods of Statistics*, 1946; C. R. Rao, *Bull. Calcutta Math. Soc.* 37, 1945.
    """
    model = _truth_model(board=board, camera=camera, Ts_gripper2base=Ts_gripper2base, T_gripper2cam=T_gripper2cam,
                         T_target2base=T_target2base, priors=priors, information=False)
    C_ss = _posterior_from_normal_equations(model.compact_normal_equations(np.zeros(len(model.free)))).shared
    x = model.layout.block_slice("x_translation").stop  # X: the first shared parameters, always free
    return XCovariance(cov=C_ss[:x, :x])


def _design_priors(design: Any, noise: Any, n_touches: int | None) -> FullModelPriors:
    if n_touches is None:
        n_touches = default_touches(design.Ts_gripper2base)
    if isinstance(n_touches, bool) or not isinstance(n_touches, (int, np.integer)) or n_touches < 0:
        raise ValueError(f"`n_touches`: expected a whole number ≥ 0, got {n_touches!r}")
    return FullModelPriors.from_noise(noise, camera=design.camera, n_touches=int(n_touches))


def full_model_crb(*, design: Any, noise: Any, n_touches: int | None = None) -> XCovariance:
    """The full-model bound of a :class:`~handeye.experiments.designs.Design` under a :class:`~handeye.experiments.noise.NoiseModel`.

    `n_touches` touches of the board origin (each with the noise model's touch σ) are averaged;
    None takes the design's own: 1 for pure translations, 0 for rotation designs
    (:func:`default_touches`).  See :func:`crb_full_model`.

    Parameters
    ----------
    design : Design
        Its board, camera (the true intrinsics), poses ``Ts_gripper2base`` (n, 4, 4), X = ``T_gripper2cam`` and
        board pose ``T_target2base``.
    noise : NoiseModel
        The σ of every source (:meth:`FullModelPriors.from_noise`); ``pixel_sigma_px`` must be > 0.
    n_touches : int or None
        Touches of the board origin averaged (≥ 0); None: the design's own.

    Returns
    -------
    XCovariance
        The X block of (JᵀJ)⁻¹ (rad and mm; camera frame, as :func:`handeye.core.metrics.x_error`).

    Raises
    ------
    DegenerateMotionError
        Some parameter is not determined (pure translations without a touch).
    ValueError
        ``n_touches`` not a whole number ≥ 0, or no corner noise.
    """
    return crb_full_model(board=design.board, camera=design.camera, Ts_gripper2base=design.Ts_gripper2base,
                          T_gripper2cam=design.T_gripper2cam, T_target2base=design.T_target2base,
                          priors=_design_priors(design, noise, n_touches))


def variance_shares(*, design: Any, noise: Any, n_touches: int | None = None) -> dict[str, tuple[float, float]]:
    """Each source's share of the full-model variance of X: ``{source: (rotation share, translation share)}``.

    The bound's covariance is split exactly into one term per source, ``A J_sᵀ J_s A`` with
    ``A = (JᵀJ)⁻¹`` and J_s the whitened rows of source s (its corners, its prior or its touch):
    the error budget of the efficient estimator with every source present.  A share is that term's
    trace over the rotation (or translation) block divided by the bound's; the shares of
    :data:`SOURCES` sum to one, and a source the noise model does not have gets 0.

    Parameters
    ----------
    design, noise, n_touches
        As :func:`full_model_crb`.

    Returns
    -------
    dict of str to (float, float)
        For each of :data:`SOURCES`, in that order: its share of the rotation variance and of the translation
        variance of X (each in [0, 1]; each column sums to one).
    """
    model, H = _truth_model(board=design.board, camera=design.camera, Ts_gripper2base=design.Ts_gripper2base,
                            T_gripper2cam=design.T_gripper2cam, T_target2base=design.T_target2base,
                            priors=_design_priors(design, noise, n_touches))
    x = model.layout.span("x_rotation", "x_translation").stop  # X: θ's first parameters, always free
    rot, tra = model.layout.slice("x_rotation"), model.layout.slice("x_translation")
    A = _inverse_information(H)[:x]
    total = A[:, :x]
    O = model._other_rows()[:, model.free]  # touch rows, then the priors' rows (one per free nuisance)
    rows = model.rows_by_source()
    n_pix = rows["pixel"].stop
    parts = {name: (O[sl.start - n_pix:sl.stop - n_pix].T @ O[sl.start - n_pix:sl.stop - n_pix]) for name, sl in rows.items() if name != "pixel"}
    parts["pixel"] = H - sum(parts.values())  # the corners' information J_pixᵀJ_pix
    out = {}
    for name, Hs in parts.items():
        part = A @ Hs @ A.T
        out[name] = tuple(float(np.trace(part[sl, sl]) / np.trace(total[sl, sl])) for sl in (rot, tra))
    return {s: out[s] for s in SOURCES}


__all__ = ["crb_full_model", "full_model_crb", "variance_shares"]
