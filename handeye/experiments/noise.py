"""The measurement model: one :class:`NoiseModel`, one way from a design to measurements.

Every experiment (the simulated protocol, the comparison, the study, Table 1's emulation, the
accuracy prediction) turns a :class:`~handeye.experiments.designs.Design` and a noise model into
the data a calibration sees through :func:`measurements_from_errors` — with errors drawn by
:func:`random_errors`, or set one at a time by the linear prediction of
:mod:`handeye.experiments.planning`.

The chain, for view i with commanded pose ``T_gripper2base_i``:

1. the arm reaches ``T_gripper2base_i`` with its position off by ``δp_i`` (base frame, mm) and its
   orientation by ``exp([δω_i]×)`` on the gripper side (rad): repeatability and jitter;
2. the camera sees the board at ``T_target2cam_i = X · T_gripper2base_i,true⁻¹ · T_target2base``;
   its corners project (or are rendered and detected), plus i.i.d. pixel noise per coordinate;
3. PnP with the intrinsics *given* to the estimators (the true ones with the calibration errors
   of the noise model) gives the measured extrinsics;
4. the touch of the board origin is off by ``δb`` per axis (mm).

The nominal setting, in one place (:data:`NOMINAL`), and where each number comes from:

* pixel noise 0.1 px per corner coordinate — sub-pixel checkerboard corners on a real 752 × 480
  camera (the simulator's rendered corners are at ≈ 0.03 px; real images are worse);
* touch error 0.5 mm per axis — jogging a tool tip onto a point is good to 0.2–1 mm;
* arm repeatability σ = 0.028 mm per axis — the UR10's published ±0.1 mm is RP ≈ 3.6 σ (ISO 9283);
* orientation jitter 0.005° per axis during "pure" translations — not published for any arm; an
  assumption of the same order as the repeatability over the wrist's lever arm;
* intrinsics exact (their errors are a separate factor of the study).

:data:`REALISTIC` is every source at once, each at a value a careful lab reaches.

The design's Cramér–Rao bounds under a noise model (:func:`pixel_only_bound`, :func:`full_model_bound`)
live in :mod:`handeye.experiments.noise_bounds` and are reachable from here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

# the full model and the bounds (scipy.optimize, scipy.spatial) are imported where used: the command
# line's `--help` reads NOMINAL and must not pay for them
from ..core.metrics import target2cam_from_poses
from ..core.transforms import matrix_from_rotvec
from ..core.validation import Array
from ..vision import opencv
from ..world.camera import PinholeCamera, project_points
from .noise_bounds import full_model_bound, pixel_only_bound

if TYPE_CHECKING:  # designs imports the full model (scipy): a type here, not an import at run time
    from .designs import Design


@dataclass(frozen=True)
class NoiseModel:
    """Every error source of the measurement chain: one name and one unit per setting.

    Attributes
    ----------
    pixel_sigma_px : float
        Std of i.i.d. Gaussian noise on each corner coordinate, px.
    touch_sigma_mm : float
        Std per axis of the error in touching the board origin, mm.
    repeatability_sigma_mm : float
        Std per axis of the arm's position error at each view, base frame, mm (ISO 9283 RP ≈ 3.6 σ).
    jitter_sigma_rad : float
        Std per axis of the arm's orientation error at each view (gripper side), rad.
    focal_error : float
        Relative error of the focal lengths given to the estimators (0.002 = +0.2 %).
    principal_point_error_px : float
        Error of cx and cy given to the estimators, px.
    k1_error : float
        Error of the radial distortion coefficient k1 given to the estimators.
    """

    pixel_sigma_px: float = 0.0
    touch_sigma_mm: float = 0.0
    repeatability_sigma_mm: float = 0.0
    jitter_sigma_rad: float = 0.0
    focal_error: float = 0.0
    principal_point_error_px: float = 0.0
    k1_error: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v):
                raise ValueError(f"`{f.name}`: expected a finite number, got {v!r}")
            if f.name.endswith("_sigma_px") or f.name.endswith("_sigma_mm") or f.name.endswith("_sigma_rad"):
                if v < 0:
                    raise ValueError(f"`{f.name}`: expected a standard deviation ≥ 0, got {v!r}")
        if not -0.5 < self.focal_error < 0.5:
            raise ValueError(f"`focal_error`: expected a relative error between −0.5 and 0.5, got {self.focal_error!r}")

    @property
    def jitter_sigma_deg(self) -> float:
        """The orientation jitter in degrees (for display)."""
        return float(np.degrees(self.jitter_sigma_rad))

    @property
    def arm_is_perfect(self) -> bool:
        """No repeatability, jitter or touch error: only the camera side is noisy."""
        return self.repeatability_sigma_mm == 0 and self.jitter_sigma_rad == 0 and self.touch_sigma_mm == 0

    @property
    def intrinsics_exact(self) -> bool:
        return self.focal_error == 0 and self.principal_point_error_px == 0 and self.k1_error == 0

    def camera_given(self, camera: PinholeCamera) -> PinholeCamera:
        """The intrinsics the estimators are given: `camera` with this model's calibration errors."""
        if self.intrinsics_exact:
            return camera
        return camera_with_errors(camera, self.intrinsics_errors(camera))

    def intrinsics_errors(self, camera: PinholeCamera) -> Array:
        """This model's (fixed) errors of (fx, fy, cx, cy, k1) for `camera`: px, px, px, px, 1."""
        f, c = self.focal_error, self.principal_point_error_px
        return np.array([camera.fx * f, camera.fy * f, c, c, self.k1_error])

    def intrinsics_sigma(self, camera: PinholeCamera) -> Array:
        """The σ of (fx, fy, cx, cy, k1) that the errors mean (their magnitudes, independent), for `camera`."""
        return np.abs(self.intrinsics_errors(camera))


def camera_with_errors(camera: PinholeCamera, errors: ArrayLike) -> PinholeCamera:
    """`camera` with errors of its intrinsics added.

    Parameters
    ----------
    camera : PinholeCamera
        The true intrinsics.
    errors : array_like, shape (5,)
        Errors of (fx, fy, cx, cy, k1), in px, px, px, px, 1 (the order of
        :data:`~handeye.calibration.full_model.INTRINSICS`).

    Returns
    -------
    PinholeCamera
        `camera` with ``fx + e0``, ``fy + e1``, ``cx + e2``, ``cy + e3`` and ``k1 + e4``.
    """
    from ..calibration.full_model import INTRINSICS

    e = np.asarray(errors, dtype=float)
    if e.shape != (len(INTRINSICS),) or not np.all(np.isfinite(e)):
        raise ValueError(f"`errors`: expected {len(INTRINSICS)} finite errors of {', '.join(INTRINSICS)}, got {np.asarray(errors)!r}")
    d = list(camera.dist)
    d[0] += e[4]
    return replace(camera, fx=camera.fx + e[0], fy=camera.fy + e[1], cx=camera.cx + e[2], cy=camera.cy + e[3], dist=tuple(d))


#: The nominal setting (sources in the module docstring).
#: ISO 9283's pose repeatability RP is the mean plus 3 standard deviations of the distances of repeated visits
#: from their mean; for an isotropic Gaussian error of σ per axis the distance has mean 1.596 σ and std 0.673 σ,
#: so RP = 3.62 σ, rounded to the factor used throughout (the data sheet's ± → σ per axis).
RP_PER_SIGMA = 3.6
#: The UR10's published pose repeatability, ±0.1 mm (ISO 9283 RP).
UR10_RP_MM = 0.1

NOMINAL = NoiseModel(pixel_sigma_px=0.1, touch_sigma_mm=0.5, repeatability_sigma_mm=round(UR10_RP_MM / RP_PER_SIGMA, 3),
                     jitter_sigma_rad=float(np.radians(0.005)))

#: Every error source at once, each at a value a careful lab reaches.
REALISTIC = replace(NOMINAL, pixel_sigma_px=0.2, jitter_sigma_rad=float(np.radians(0.01)), focal_error=0.002,
                    principal_point_error_px=2.0, k1_error=0.005)


def noise_with_touches(noise: NoiseModel, n_touches: int) -> NoiseModel:
    """`noise` with the touch error of `n_touches` touches averaged: its σ divided by √n.

    Parameters
    ----------
    noise : NoiseModel
        The error sources, ``touch_sigma_mm`` that of one touch.
    n_touches : int
        Touches of the board origin averaged (≥ 1).

    Returns
    -------
    NoiseModel
        `noise` with ``touch_sigma_mm / √n_touches``.
    """
    if isinstance(n_touches, bool) or not isinstance(n_touches, (int, np.integer)) or n_touches < 1:
        raise ValueError(f"`n_touches`: expected a whole number ≥ 1, got {n_touches!r}")
    return replace(noise, touch_sigma_mm=noise.touch_sigma_mm / np.sqrt(n_touches))


@dataclass(frozen=True)
class MeasurementErrors:
    """The errors of one trial, explicitly (zero = exact data).

    Attributes
    ----------
    position_mm : ndarray, shape (n, 3)
        Each view's arm position error, base frame.
    rotation_rad : ndarray, shape (n, 3)
        Each view's arm orientation error (rotation vector, gripper side).
    corners_px : ndarray, shape (n, m, 2)
        Each corner's pixel error.
    touch_mm : ndarray, shape (3,)
        The touch error, base frame.
    intrinsics : ndarray, shape (5,) or None
        Errors of the intrinsics given to the estimators, (fx, fy, cx, cy, k1) in px, px, px, px, 1;
        None: the noise model's fixed errors (:meth:`NoiseModel.camera_given`).
    """

    position_mm: Array
    rotation_rad: Array
    corners_px: Array
    touch_mm: Array
    intrinsics: Array | None = None

    @classmethod
    def zeros(cls, design: Design) -> "MeasurementErrors":
        n, m = len(design.Ts_gripper2base), len(design.board.corners)
        return cls(np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, m, 2)), np.zeros(3))


#: How the intrinsics errors of a trial are set: the noise model's fixed offsets, or drawn from them as σ.
INTRINSICS_DRAWS = ("fixed", "random")


def random_errors(design: Design, noise: NoiseModel, *, rng: np.random.Generator, intrinsics: str = "fixed") -> MeasurementErrors:
    """Draw one trial's errors of `noise` for `design` (positions, orientations, corners, touch, in that order).

    Parameters
    ----------
    design : Design
        The n commanded poses and the board of m corners the errors are drawn for.
    noise : NoiseModel
        The σ of every source.
    rng : numpy.random.Generator
        The source of the draws.
    intrinsics : {"fixed", "random"}
        ``"fixed"`` gives every trial the noise model's intrinsics errors (one calibration used for
        every trial, a bias; ``intrinsics`` of the result None); ``"random"`` draws them per trial,
        independent Gaussians with the σ they mean (:meth:`NoiseModel.intrinsics_sigma`) — the model
        of the full-model bound.  The random draw comes after the others, so the other errors are
        the same in both modes.

    Returns
    -------
    MeasurementErrors
        Positions (n, 3) mm and orientations (n, 3) rad of the arm, corners (n, m, 2) px, touch (3,) mm.
    """
    if intrinsics not in INTRINSICS_DRAWS:
        raise ValueError(f"`intrinsics`: expected one of {', '.join(INTRINSICS_DRAWS)}, got {intrinsics!r}")
    n, m = len(design.Ts_gripper2base), len(design.board.corners)
    errors = MeasurementErrors(position_mm=noise.repeatability_sigma_mm * rng.standard_normal((n, 3)),
                               rotation_rad=noise.jitter_sigma_rad * rng.standard_normal((n, 3)),
                               corners_px=noise.pixel_sigma_px * rng.standard_normal((n, m, 2)),
                               touch_mm=noise.touch_sigma_mm * rng.standard_normal(3))
    if intrinsics == "random":
        sigma = noise.intrinsics_sigma(design.camera)
        errors = replace(errors, intrinsics=sigma * rng.standard_normal(sigma.shape))
    return errors


@dataclass(frozen=True)
class Measurements:
    """What a calibration sees in one trial, with the truth behind it.

    Attributes
    ----------
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The poses the controller reports (commanded).
    Ts_gripper2base_true : ndarray, shape (n, 4, 4)
        Where the arm really was.
    Ts_target2cam_true : ndarray, shape (n, 4, 4)
        The true board → camera poses.
    corners, corners_true : list of ndarray, shape (m, 2)
        Measured and true corner positions, px.
    Ts_target2cam : ndarray, shape (n, 4, 4) or None
        PnP of the measured corners with `camera`; None if PnP failed on a view.
    camera : PinholeCamera
        The intrinsics given to the estimators.
    p_base_touched : ndarray, shape (3,)
        The touched board origin, base frame.
    noise : NoiseModel or None
        The noise model behind the data, when known (``ba_full`` takes its priors from it).
    """

    Ts_gripper2base: Array
    Ts_gripper2base_true: Array
    Ts_target2cam_true: Array
    corners: list[Array]
    corners_true: list[Array]
    Ts_target2cam: Array | None
    camera: PinholeCamera
    p_base_touched: Array
    noise: NoiseModel | None = None


#: A corner detector for rendered views: (view index, true T_target2cam) → corners, shape (m, 2).
Detector = Callable[[int, Array], Array]


def actual_poses(Ts_gripper2base: Array, errors: MeasurementErrors) -> Array:
    """The poses the arm really reaches: commanded positions + δp, orientations · exp([δω]×).

    Parameters
    ----------
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The commanded poses, gripper → base, mm.
    errors : MeasurementErrors
        Its ``position_mm`` (n, 3), base frame, and ``rotation_rad`` (n, 3), gripper side, are used.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        The reached poses, gripper → base, mm (a new array).
    """
    out = np.array(Ts_gripper2base, dtype=float, copy=True)
    for T, dp, dw in zip(out, errors.position_mm, errors.rotation_rad):
        T[:3, 3] += dp
        if np.any(dw):
            T[:3, :3] = T[:3, :3] @ matrix_from_rotvec(dw)
    return out


def measurements_from_errors(design: Design, errors: MeasurementErrors, *, noise: NoiseModel | None = None,
                             camera: PinholeCamera | None = None, detector: Detector | None = None) -> Measurements:
    """The measurements of `design` under the given errors (the chain of the module docstring).

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.
    errors : MeasurementErrors
        From :func:`random_errors`, or set by hand.
    noise : NoiseModel, optional
        Its intrinsics errors give the intrinsics given to the estimators (unless `errors` carries
        its own); it is passed on in the measurements (the priors of ``ba_full``).
    camera : PinholeCamera, optional
        Intrinsics given to the estimators, overriding `noise` and `errors` (e.g. a Zhang calibration).
    detector : callable, optional
        Corners from rendered images instead of exact projections (pixel errors are added on top).

    Returns
    -------
    Measurements
        The reported and true poses, the measured and true corners, the PnP extrinsics (None if PnP
        failed on a view), the intrinsics given and the touched board origin.
    """
    Ts_true = actual_poses(design.Ts_gripper2base, errors)
    Ws_true = target2cam_from_poses(Ts_gripper2base=Ts_true, T_gripper2cam=design.T_gripper2cam, T_target2base=design.T_target2base)
    trues = [project_points(design.camera, W, design.board.corners, check_view=False) for W in Ws_true]
    seen = trues if detector is None else [detector(k, W) for k, W in enumerate(Ws_true)]
    corners = [c + e for c, e in zip(seen, errors.corners_px)]
    if camera is not None:
        cam = camera
    elif errors.intrinsics is not None:
        cam = camera_with_errors(design.camera, errors.intrinsics)
    else:
        cam = noise.camera_given(design.camera) if noise is not None else design.camera
    try:
        Ws = np.stack([opencv.extrinsics_from_corners(c, design.board, cam) for c in corners])
    except ValueError:
        Ws = None
    return Measurements(Ts_gripper2base=np.array(design.Ts_gripper2base, copy=True), Ts_gripper2base_true=Ts_true,
                        Ts_target2cam_true=Ws_true, corners=corners, corners_true=trues, Ts_target2cam=Ws, camera=cam,
                        p_base_touched=design.T_target2base[:3, 3] + errors.touch_mm, noise=noise)


def random_measurements(design: Design, noise: NoiseModel, *, rng: np.random.Generator, camera: PinholeCamera | None = None,
                        detector: Detector | None = None, intrinsics: str = "fixed") -> Measurements:
    """One trial's measurements of `design` under `noise` (:func:`random_errors` then :func:`measurements_from_errors`).

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.
    noise : NoiseModel
        The σ of every source.
    rng : numpy.random.Generator
        The source of the draws.
    camera, detector
        As for :func:`measurements_from_errors`.
    intrinsics : {"fixed", "random"}
        As for :func:`random_errors`.

    Returns
    -------
    Measurements
        What a calibration sees in this trial, with the truth behind it.
    """
    return measurements_from_errors(design, random_errors(design, noise, rng=rng, intrinsics=intrinsics), noise=noise, camera=camera,
                                    detector=detector)
