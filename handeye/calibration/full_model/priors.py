"""The σ of every error source of the full model, and which designs bring the touch of the board origin."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ...core.motions import PURE_TRANSLATION_TOL_RAD, is_pure_translation  # noqa: F401  (re-exported: one tolerance, one test)
from ...world.camera import PinholeCamera
from .layout import INTRINSICS

#: The noise sources of the full model, in the order of :func:`~handeye.calibration.full_model.bound.variance_shares`.
SOURCES = ("pixel", "repeatability", "jitter", "touch", "intrinsics")


@dataclass(frozen=True)
class FullModelPriors:
    """The σ of every error source, as the full model uses them (units in the names).

    Attributes
    ----------
    pixel_sigma_px : float
        Std of each corner coordinate, px.
    repeatability_sigma_mm : float
        Prior std per axis of each view's arm position error (base frame), mm; 0 = exact.
    jitter_sigma_rad : float
        Prior std per axis of each view's arm orientation error (gripper side), rad; 0 = exact.
    touch_sigma_mm : float or None
        Std per axis of one touch of the board origin (base frame), mm; 0 = exact; None = no touch.
    n_touches : int
        Touches averaged into the touched origin (its σ is ``touch_sigma_mm / √n_touches``).
    intrinsics_sigma : tuple of 5 floats
        Prior std of (fx, fy, cx, cy, k1) around the intrinsics given (px, px, px, px, 1); 0 = exact.
    """

    pixel_sigma_px: float
    repeatability_sigma_mm: float = 0.0
    jitter_sigma_rad: float = 0.0
    touch_sigma_mm: float | None = None
    n_touches: int = 1
    intrinsics_sigma: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("pixel_sigma_px", "repeatability_sigma_mm", "jitter_sigma_rad") + (("touch_sigma_mm",) if self.touch_sigma_mm is not None else ()):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v) or v < 0:
                raise ValueError(f"`{name}`: expected a finite standard deviation ≥ 0, got {v!r}")
        if isinstance(self.n_touches, bool) or not isinstance(self.n_touches, (int, np.integer)) or self.n_touches < 1:
            raise ValueError(f"`n_touches`: expected a whole number ≥ 1, got {self.n_touches!r}")
        s = np.asarray(self.intrinsics_sigma, dtype=float)
        if s.shape != (5,) or not np.all(np.isfinite(s)) or np.any(s < 0):
            raise ValueError(f"`intrinsics_sigma`: expected 5 finite standard deviations ≥ 0 for {', '.join(INTRINSICS)}, "
                             f"got {self.intrinsics_sigma!r}")

    @property
    def touch_used(self) -> bool:
        return self.touch_sigma_mm is not None

    @classmethod
    def from_noise(cls, noise: Any, *, camera: PinholeCamera, n_touches: int = 1) -> "FullModelPriors":
        """The priors a :class:`~handeye.experiments.noise.NoiseModel` means for intrinsics `camera`.

        The noise model gives the estimators intrinsics off by ``fx·focal_error``, ``fy·focal_error``,
        ``principal_point_error_px`` on cx and cy and ``k1_error`` on k1; those magnitudes are read as
        one σ of the calibration, independent per parameter.

        Parameters
        ----------
        noise : NoiseModel
            The σ of every source (``pixel_sigma_px``, ``repeatability_sigma_mm``, ``jitter_sigma_rad``,
            ``touch_sigma_mm`` and the intrinsics errors).
        camera : PinholeCamera
            The intrinsics the errors are relative to.
        n_touches : int
            Touches of the board origin averaged; 0 means no touch (``touch_sigma_mm`` None).

        Returns
        -------
        FullModelPriors
        """
        return cls(pixel_sigma_px=float(noise.pixel_sigma_px), repeatability_sigma_mm=float(noise.repeatability_sigma_mm),
                   jitter_sigma_rad=float(noise.jitter_sigma_rad),
                   touch_sigma_mm=float(noise.touch_sigma_mm) if n_touches else None, n_touches=max(int(n_touches), 1),
                   intrinsics_sigma=tuple(float(x) for x in noise.intrinsics_sigma(camera)))


def default_touches(Ts_gripper2base: ArrayLike) -> int:
    """The touches a design brings: 1 for pure translations (the paper's protocol), 0 for rotation designs.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base, mm; :func:`is_pure_translation` decides.

    Returns
    -------
    int
        1 or 0.
    """
    return 1 if is_pure_translation(Ts_gripper2base) else 0


__all__ = ["FullModelPriors", "PURE_TRANSLATION_TOL_RAD", "SOURCES", "default_touches", "is_pure_translation"]
