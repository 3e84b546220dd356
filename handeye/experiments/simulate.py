"""The paper's experiment simulated from pixels, with ground truth.

Scene: :func:`handeye.world.scene.paper_scene`.

Protocol (:func:`simulate_protocol`): image at A; translate the gripper along a = [0 1 0] (base
frame) by ``move_mm[0]``, image at B; along a' = [1 0 0] by ``move_mm[1]``, image at C; jog the tool
tip onto the board origin (touch error); then the paper's method, against the truth.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..core.transforms import geodesic_angle, invert_transform, rotation_from_matrix
from ..core.validation import Array, check_vector
from ..paper.data import PAPER_MOVES_MM
from ..paper.method import ROTATION_METHODS, TranslationTouchCalibration, calibrate_translations_touch, gripper_direction_from_base_motion
from ..vision import opencv
from ..world.camera import PinholeCamera, project_points
from ..world.render import render_board
from ..world.robot import forward_kinematics, translate_gripper
from ..world.scene import Scene, paper_scene, random_calibration_views
from .designs import Design
from .noise import NOMINAL, NoiseModel, random_measurements

@dataclass(frozen=True)
class SimulationConfig:
    """Settings of one simulated run (lengths in mm; noise as in :class:`~handeye.experiments.noise.NoiseModel`).

    Attributes
    ----------
    move_mm : (float, float)
        Lengths of the translations along a and a' (default the paper's, :data:`~handeye.paper.data.PAPER_MOVES_MM`).
    noise : NoiseModel
        Arm, touch and added pixel errors.  The default is the nominal setting without added pixel
        noise: rendered corners carry their own (≈ 0.03 px).
    corners : {"rendered", "projected"}
        Detect corners in rendered images, or use the exact projections (plus the pixel noise).
    intrinsics : {"zhang", "true"}
        Calibrate the intrinsics from `n_calibration_views` views, or use the true ones.
    sensor_noise : float
        Std of image noise when rendering, 8-bit gray levels.
    blur_px : float
        Std of the defocus blur when rendering, px.
    distortion : bool
        Lens distortion (k1 = −0.08, < 1 %), estimated by the Zhang calibration.
    orthonormalisation : str
        How eq. 11's R is made a rotation, one of :data:`handeye.paper.method.ROTATION_METHODS`
        (``paper``: not at all, as printed).
    n_calibration_views : int
        Views for the Zhang calibration.
    """

    move_mm: tuple[float, float] = PAPER_MOVES_MM
    noise: NoiseModel = replace(NOMINAL, pixel_sigma_px=0.0)
    corners: str = "rendered"
    intrinsics: str = "zhang"
    sensor_noise: float = 2.0
    blur_px: float = 0.7
    distortion: bool = True
    orthonormalisation: str = "polar"
    n_calibration_views: int = 12

    def __post_init__(self) -> None:
        if self.corners not in ("rendered", "projected"):
            raise ValueError(f"`corners`: expected 'rendered' or 'projected', got {self.corners!r}")
        if self.intrinsics not in ("zhang", "true"):
            raise ValueError(f"`intrinsics`: expected 'zhang' or 'true', got {self.intrinsics!r}")
        if self.orthonormalisation not in ROTATION_METHODS:
            raise ValueError(f"`orthonormalisation`: expected one of {', '.join(ROTATION_METHODS)}, got {self.orthonormalisation!r}")
        if not isinstance(self.noise, NoiseModel):
            raise ValueError(f"`noise`: expected a handeye.experiments.noise.NoiseModel, got {type(self.noise).__name__}")
        for name in ("sensor_noise", "blur_px"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0 or not np.isfinite(v):
                raise ValueError(f"`{name}`: expected a finite number ≥ 0, got {v!r}")
        if isinstance(self.n_calibration_views, bool) or not isinstance(self.n_calibration_views, int) or self.n_calibration_views < 3:
            raise ValueError(f"`n_calibration_views`: expected a whole number ≥ 3, got {self.n_calibration_views!r}")
        check_move(self.move_mm)


@dataclass
class SimulationResult:
    """Truth, measurements and estimate of one run."""

    scene: Scene
    config: SimulationConfig
    Ts_target2cam_true: Array
    Ts_target2cam: Array
    corners: list[Array]
    corners_true: list[Array]
    corner_orders: list[str]
    images: list[np.ndarray]
    camera_estimate: PinholeCamera
    calibration_rms_px: float | None
    p_base_touched: Array
    calibration: TranslationTouchCalibration
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def X_true(self) -> Array:
        return self.scene.T_gripper2cam

    @property
    def X_est(self) -> Array:
        return self.calibration.T_gripper2cam

    @property
    def rotation_error_deg(self) -> float:
        return float(np.degrees(geodesic_angle(rotation_from_matrix(self.X_est[:3, :3]), self.X_true[:3, :3])))

    @property
    def translation_error_mm(self) -> float:
        return float(np.linalg.norm(self.X_est[:3, 3] - self.X_true[:3, 3]))

    @property
    def corner_rms_px(self) -> float:
        d = np.concatenate([c - t for c, t in zip(self.corners, self.corners_true)])
        return float(np.sqrt((d**2).sum(axis=1).mean()))

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``python -m handeye simulate`` (X as the paper's X, gripper → camera)."""
        r = lambda M: np.round(np.asarray(M, dtype=float), 9).tolist()  # noqa: E731
        return {
            "X_true": r(self.X_true), "X_est": r(self.X_est),
            "rotation_error_deg": round(self.rotation_error_deg, 9),
            "translation_error_mm": round(self.translation_error_mm, 9),
            "corner_rms_px": round(self.corner_rms_px, 9),
            "W": [r(W) for W in self.Ts_target2cam], "W_true": [r(W) for W in self.Ts_target2cam_true],
            "corner_orders": list(self.corner_orders),
            "calibration_rms_px": None if self.calibration_rms_px is None else round(self.calibration_rms_px, 9),
            "camera_estimate": {"fx": self.camera_estimate.fx, "fy": self.camera_estimate.fy, "cx": self.camera_estimate.cx,
                                "cy": self.camera_estimate.cy, "dist": list(self.camera_estimate.dist)},
            "config": {k: (list(v) if isinstance(v, tuple) else asdict(v) if isinstance(v, NoiseModel) else v)
                       for k, v in self.config.__dict__.items()},
        }


def corner_error_summary(result: SimulationResult) -> list[dict[str, float]]:
    """Per view: RMS corner error, its mean (common shift, px), its radial mean (scale bias, px), and the W error.

    A non-zero mean or radial component is a *systematic* error within the view, which i.i.d.
    noise of the same RMS does not have; PnP turns a scale bias into a depth error of the board.

    Parameters
    ----------
    result : SimulationResult
        A run of :func:`simulate_protocol` (its measured and true corners and extrinsics).

    Returns
    -------
    list of dict
        Per view ``{"view": "W1"…, "rms_px", "mean_u_px", "mean_v_px", "radial_px", "depth_error_mm"}``:
        the radial mean is the corner error's mean component away from the view's corner centroid (px), the
        depth error the measured minus the true board depth, camera z (mm).
    """
    rows = []
    for k, (c, t, W, Wt) in enumerate(zip(result.corners, result.corners_true, result.Ts_target2cam, result.Ts_target2cam_true)):
        e = c - t
        r = t - t.mean(axis=0)
        radial = float(np.mean((e * r).sum(axis=1) / np.linalg.norm(r, axis=1)))
        rows.append({"view": f"W{k + 1}", "rms_px": float(np.sqrt((e**2).sum(axis=1).mean())), "mean_u_px": float(e[:, 0].mean()),
                     "mean_v_px": float(e[:, 1].mean()), "radial_px": radial, "depth_error_mm": float(W[2, 3] - Wt[2, 3])})
    return rows


class RenderedDetector:
    """Corners of rendered views: render the board, detect, refine, and resolve the corner order.

    The reference for the order is the true projection (in practice, the projection of the
    commanded pose, which differs from it by the arm's sub-millimetre errors — far less than the
    ~30 px that separate two corner orders).  Keeps the images and the orders found.
    """

    def __init__(self, scene: Scene, config: SimulationConfig, rng: np.random.Generator, label: str) -> None:
        self.scene, self.config, self.rng, self.label = scene, config, rng, label
        self.images: list[np.ndarray] = []
        self.orders: list[str] = []

    def __call__(self, k: int, T_target2cam: Array) -> Array:
        sc, cfg = self.scene, self.config
        true = project_points(sc.camera, T_target2cam, sc.board.corners)
        image = render_board(sc.camera, sc.board, T_target2cam, blur_px=cfg.blur_px, noise_sigma=cfg.sensor_noise, rng=self.rng)
        detected = opencv.detect_corners(image, sc.board, name=self.label.format(k=k))
        corners, order = opencv.orient_corners(detected, sc.board, true)
        self.images.append(image)
        self.orders.append(order)
        return corners


def protocol_design(scene: Scene, move_mm: tuple[float, float]) -> Design:
    """The paper's protocol as commanded poses: A, then `move_mm[0]` along base +y, then `move_mm[1]` along base +x.

    The poses are realised by inverse kinematics along straight lines and checked by forward kinematics.

    Parameters
    ----------
    scene : Scene
        The paper's scene (its arm, joint angles at A, X, board and camera).
    move_mm : (float, float)
        Lengths of the two moves, mm (the paper's: :data:`~handeye.paper.data.PAPER_MOVES_MM`).

    Returns
    -------
    Design
        The three commanded poses ``Ts_gripper2base`` (gripper → base, mm) and the scene's truth.

    Notes
    -----
    These are the moves of the *base-axis* reading of the paper's a = [0 1 0], a′ = [1 0 0]
    (:mod:`handeye.paper.readings`), which notebook 02 rejects on the paper's data; with the simulated
    gripper orientation they shift a scene-fixed point by −x, −y in the gripper frame, not by the
    printed a, a′.  The method does not care: it is given the gripper-frame shifts the poses imply,
    and the truth X is the paper's literal reading.  The accuracy does not depend on the choice either
    (300 trials at 0.1 px: 1.13° / 22.7 mm with these moves against 1.15° / 23.2 mm with base −x, −y,
    within the ±4 % sampling interval), so the moves are kept, and every number computed with them
    stays comparable.
    """
    d1, d2 = np.array([0.0, move_mm[0], 0.0]), np.array([move_mm[1], 0.0, 0.0])
    q_B = translate_gripper(scene.arm, scene.q_A, d_base=d1)
    q_C = translate_gripper(scene.arm, q_B, d_base=d2)
    commanded = np.stack([forward_kinematics(scene.arm, q) for q in (scene.q_A, q_B, q_C)])
    return Design("paper protocol", commanded, scene.T_gripper2cam, scene.T_target2base, scene.camera, scene.board)


def calibrate_camera(scene: Scene, config: SimulationConfig, *, rng: np.random.Generator) -> tuple[PinholeCamera, float | None]:
    """The intrinsics the protocol uses: a Zhang calibration from `config.n_calibration_views` views, or the truth.

    Parameters
    ----------
    scene : Scene
        The scene whose camera and board are imaged.
    config : SimulationConfig
        ``intrinsics`` (``"zhang"`` or ``"true"``), ``n_calibration_views``, ``corners`` (rendered or
        projected) and the pixel noise.
    rng : numpy.random.Generator
        The source of the calibration views, the rendering noise and the corner noise.

    Returns
    -------
    camera : PinholeCamera
        The calibrated intrinsics (the true ones with ``intrinsics="true"``).
    rms_px : float or None
        The calibration's RMS reprojection error, px; None for the true intrinsics.
    """
    if config.intrinsics == "true":
        return scene.camera, None
    views = random_calibration_views(scene, config.n_calibration_views, rng=rng)
    detector = RenderedDetector(scene, config, rng, "calibration view {k}") if config.corners == "rendered" else None
    corners = []
    for k, T in enumerate(views):
        c = detector(k + 1, T) if detector else project_points(scene.camera, T, scene.board.corners)
        corners.append(c + config.noise.pixel_sigma_px * rng.standard_normal(c.shape))
    return opencv.calibrate_intrinsics(corners, scene.board, (scene.camera.width, scene.camera.height))


def simulate_protocol(config: SimulationConfig, *, rng: np.random.Generator, scene: Scene | None = None) -> SimulationResult:
    """Run the paper's protocol once in the simulated scene (see the module docstring).

    Parameters
    ----------
    config : SimulationConfig
        The moves, the noise, how corners and intrinsics are obtained, the orthonormalisation.
    rng : numpy.random.Generator
        The source of every random draw of the run.
    scene : Scene, optional
        The scene (default :func:`~handeye.world.scene.paper_scene` with ``config.distortion``).

    Returns
    -------
    SimulationResult
        Truth, measurements and the paper's estimate of X (``T_gripper2cam``).
    """
    scene = scene or paper_scene(distortion=config.distortion)
    design = protocol_design(scene, config.move_mm)
    design.check_in_view()
    cam_est, rms = calibrate_camera(scene, config, rng=rng)
    detector = RenderedDetector(scene, config, rng, "image at position {k}") if config.corners == "rendered" else None
    m = random_measurements(design, config.noise, rng=rng, camera=cam_est, detector=detector)
    if m.Ts_target2cam is None:
        raise ValueError("`config`: PnP found no pose for a view of the protocol (corner noise far too large?)")
    T_gripper2base_A = design.Ts_gripper2base[0]
    R_base2gripper = T_gripper2base_A[:3, :3].T
    d1 = design.Ts_gripper2base[1, :3, 3] - design.Ts_gripper2base[0, :3, 3]
    d2 = design.Ts_gripper2base[2, :3, 3] - design.Ts_gripper2base[1, :3, 3]
    cal = calibrate_translations_touch(
        Ts_target2cam=m.Ts_target2cam,
        u_gripper=gripper_direction_from_base_motion(R_base2gripper=R_base2gripper, d_base=d1),
        u2_gripper=gripper_direction_from_base_motion(R_base2gripper=R_base2gripper, d_base=d2),
        T_base2gripper=invert_transform(T_gripper2base_A),
        p_base=m.p_base_touched,
        method=config.orthonormalisation,
    )
    return SimulationResult(scene=scene, config=config, Ts_target2cam_true=m.Ts_target2cam_true, Ts_target2cam=m.Ts_target2cam,
                            corners=m.corners, corners_true=m.corners_true,
                            corner_orders=detector.orders if detector else ["as_detected"] * 3, images=detector.images if detector else [],
                            camera_estimate=cam_est, calibration_rms_px=rms, p_base_touched=m.p_base_touched, calibration=cal)


def protocol_monte_carlo(config: SimulationConfig, *, trials: int, rng: np.random.Generator, scene: Scene | None = None) -> tuple[Array, Array]:
    """Rotation (deg) and translation (mm) errors of X over `trials` runs of the protocol.

    Parameters
    ----------
    config : SimulationConfig
        The settings of every run.
    trials : int
        Runs (≥ 1).
    rng : numpy.random.Generator
        The source of every run's draws, in turn.
    scene : Scene, optional
        As for :func:`simulate_protocol`.

    Returns
    -------
    rotation_deg, translation_mm : ndarray, shape (trials,)
        Each run's rotation error (deg) and translation error (mm) of X.
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"`trials`: expected a whole number ≥ 1, got {trials!r}")
    scene = scene or paper_scene(distortion=config.distortion)
    runs = [simulate_protocol(config, rng=rng, scene=scene) for _ in range(trials)]
    return np.array([r.rotation_error_deg for r in runs]), np.array([r.translation_error_mm for r in runs])


def check_move(move_mm: Any) -> tuple[float, float]:
    """Parse ``--move-mm`` (one length for both moves, or two).

    Parameters
    ----------
    move_mm : float or sequence of float
        One length for both moves, or the two lengths, mm; finite and non-zero.

    Returns
    -------
    (float, float)
        The lengths along a and a', mm.
    """
    v = np.atleast_1d(np.asarray(move_mm, dtype=float))
    if v.size == 1:
        v = np.repeat(v, 2)
    if v.size != 2:
        raise ValueError(f"`move_mm`: expected one or two lengths, got {v.tolist()}")
    check_vector(np.append(v, 1.0), "move_mm")
    if np.any(v == 0):
        raise ValueError(f"`move_mm`: expected non-zero lengths (a move of 0 mm gives no direction), got {v.tolist()}")
    return float(v[0]), float(v[1])
