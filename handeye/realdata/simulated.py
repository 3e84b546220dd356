"""Simulated data sets with ground truth, in the folder format of a user's real data set.

:func:`write_simulated_dataset` writes what :func:`handeye.realdata.dataset.load_dataset` reads — ``dataset.toml``,
a pose file and one PNG per view — plus ``truth.json`` beside them, so every step of ``python -m handeye calibrate``
can be checked against the truth (:mod:`handeye.realdata.simulated_truth` says what it holds; :func:`read_truth`
reads it back).  The world and the commanded poses are seed-independent (:func:`simulated_design`,
:mod:`handeye.realdata.simulated_world`, whose names are re-exported here).

``[robot]`` holds the simulated arm's figures as a data sheet gives them (``repeatability_mm`` = RP =
:data:`~handeye.experiments.noise.RP_PER_SIGMA` × σ, ``jitter_deg``), the priors of ``ba_full``.

The measurement chain, per view (the arm errors of :mod:`handeye.experiments.noise`): the arm reaches the
commanded pose off by the noise model's repeatability and jitter (:func:`~handeye.experiments.noise.actual_poses`);
the pose file holds the *commanded* pose, as a controller reports it; the image is rendered from the *true*
pose, with Gaussian sensor noise (8-bit gray levels).  ``[camera]`` holds the intrinsics given to the user
(the true ones with the noise model's calibration errors, :meth:`~handeye.experiments.noise.NoiseModel.camera_given`),
or is omitted (``intrinsics="zhang"``: calibrate from the same, varied views; refused for pure translations,
whose parallel target planes leave the focal length undetermined).  The touch is the true target origin plus
the touch error.  Random numbers are drawn in a fixed order (positions, orientations, touch, then the images
view by view), so one seed gives the same bytes.  This module owns that chain and writing the folder
(:func:`write_simulated_dataset`), and the kinds of data set the package's own checks use (:data:`KINDS`).
"""

from __future__ import annotations

import math
import os
import shutil
import uuid
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..core.transforms import invert_transform
from ..core.validation import Array
from ..experiments.noise import NOMINAL, RP_PER_SIGMA, MeasurementErrors, NoiseModel, actual_poses
from ..vision import opencv
from ..vision.targets import Target
from ..world.camera import PinholeCamera
from .dataset import FRAMES
from .pose_rows import ANGLE_FORMATS, POSE_FORMATS, check_pose_options, row_from_transform
from .simulated_truth import camera_table, read_truth, target_table, truth_record, truth_text  # noqa: F401
from .simulated_world import (DESIGNS, DISTANCE_MM, MARGIN_SQUARES, MAX_VIEWS, MIN_SPACING_PX, MOVE_MM, SPREAD_MM,  # noqa: F401
                              T_CAM2BASE, TARGETS, TILT_DEG, VIEW_MARGIN_PX, SimulatedDesign, check_choice,
                              simulated_design, target_in_view)
from .writing import write_dataset

__all__ = ["DESIGNS", "INTRINSICS", "KINDS", "KIND_VIEW_STEP", "SimulatedDesign", "TARGETS", "read_truth", "simulated_design", "write_simulated_dataset"]

INTRINSICS = ("given", "zhang")
#: The printed target's resolution and the renderer's supersampling.
PX_PER_MM = 8.0
SUPERSAMPLE = 4
#: The five kinds of data set the package's own checks calibrate (tests/realdata/test_calibrate_coverage.py,
#: benchmarks/bench_recommendation.py): eye-in-hand and eye-to-hand × chessboard and ChArUco on the rotation design,
#: and the paper's eye-in-hand translations with the touch — keyword arguments of :func:`write_simulated_dataset`.
KINDS = {
    "eye_in_hand-chessboard-rotations": dict(setup="eye_in_hand", target="chessboard", design="rotations", n_views=8),
    "eye_in_hand-charuco-rotations": dict(setup="eye_in_hand", target="charuco", design="rotations", n_views=8),
    "eye_to_hand-chessboard-rotations": dict(setup="eye_to_hand", target="chessboard", design="rotations", n_views=8),
    "eye_to_hand-charuco-rotations": dict(setup="eye_to_hand", target="charuco", design="rotations", n_views=8),
    "eye_in_hand-chessboard-translations": dict(setup="eye_in_hand", target="chessboard", design="translations", n_views=6),
}

#: Run k of a rotation kind's series takes its views from term ``KIND_VIEW_STEP·k`` of the design's golden-angle
#: sequence (``first_view``), so a series samples the rendering's per-view errors too, not only the noise.
KIND_VIEW_STEP = 8

#: Default arm and touch errors: the nominal model without added corner noise (the images carry sensor noise).
DEFAULT_NOISE = replace(NOMINAL, pixel_sigma_px=0.0)


def _check_noise(noise: object) -> NoiseModel:
    if noise is None:
        return DEFAULT_NOISE
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"`noise`: expected a handeye.experiments.noise.NoiseModel or None, got {type(noise).__name__}")
    if noise.pixel_sigma_px != 0:
        raise ValueError(f"`noise`: expected pixel_sigma_px = 0 (the images carry sensor noise instead: pass sensor_noise), "
                         f"got pixel_sigma_px = {noise.pixel_sigma_px!r}")
    return noise


def _check_sensor_noise(sensor_noise: object) -> float:
    if (isinstance(sensor_noise, bool) or not isinstance(sensor_noise, (int, float, np.integer, np.floating))
            or not math.isfinite(sensor_noise) or not 0 <= sensor_noise <= 50):
        raise ValueError(f"`sensor_noise`: expected a standard deviation in 8-bit gray levels from 0 to 50, got {sensor_noise!r}")
    return float(sensor_noise)


def _check_out_dir(out_dir: object, overwrite: object) -> Path:
    if not isinstance(overwrite, bool):
        raise ValueError(f"`overwrite`: expected True or False, got {overwrite!r}")
    if not isinstance(out_dir, (str, os.PathLike)) or not str(out_dir):
        raise ValueError(f"`out_dir`: expected a folder path, got {out_dir!r}")
    path = Path(out_dir)
    if path.exists() and not path.is_dir():
        raise FileExistsError(f"`out_dir`: expected a folder, got the file {path}")
    if path.is_dir() and any(path.iterdir()):
        if not overwrite:
            raise FileExistsError(f"`out_dir`: {path} exists and is not empty; pass overwrite=True to replace a data set there")
        if not (path / "dataset.toml").is_file():
            raise FileExistsError(f"`out_dir`: {path} is not empty and holds no dataset.toml; overwrite=True replaces only a data set folder")
    return path


def _render(picture: np.ndarray, A: Array, camera: PinholeCamera, T_target2cam: Array, sensor_noise: float,
            rng: np.random.Generator) -> np.ndarray:
    image = opencv.render_target(picture, A, camera, T_target2cam, supersample=SUPERSAMPLE).astype(float)
    noisy = image + sensor_noise * rng.standard_normal(image.shape)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def _poses_table(*, pose_format: str, unit: str, angles: str, euler: str | None, frame: str) -> dict:
    """The ``[poses]`` table (without ``file``) for these options, validated."""
    check_choice(pose_format, "pose_format", POSE_FORMATS)
    check_pose_options(format=pose_format, unit=unit, angles=angles, euler=euler)
    if pose_format not in ANGLE_FORMATS and angles != "rad":
        raise ValueError(f"`angles`: only used with pose formats {', '.join(ANGLE_FORMATS)}, got angles = {angles!r} "
                         f"with pose_format = {pose_format!r}")
    poses = {"format": pose_format, "unit": unit, "frame": check_choice(frame, "frame", FRAMES)}
    if pose_format in ANGLE_FORMATS:
        poses["angles"] = angles
    if pose_format == "xyz_euler":
        poses["euler"] = euler
    return poses


def write_simulated_dataset(out_dir: str | os.PathLike, *, rng: np.random.Generator, setup: str = "eye_in_hand",
                            target: str | Target = "chessboard", design: str = "rotations", n_views: int = 10,
                            pose_format: str = "xyz_rotvec", unit: str = "m", angles: str = "rad", euler: str | None = None,
                            frame: str = "gripper2base", intrinsics: str = "given", noise: NoiseModel | None = None,
                            sensor_noise: float = 2.0, overwrite: bool = False, camera: PinholeCamera | None = None,
                            first_view: int = 0) -> Path:
    """Write a simulated data set with its ground truth into `out_dir`; return `out_dir`.

    The folder is the one :func:`handeye.realdata.dataset.load_dataset` reads (``dataset.toml``, ``poses.csv``,
    ``images/view_NN.png``) plus ``truth.json`` (:func:`read_truth`).  It is written into a temporary folder
    beside `out_dir` and renamed into place, so a failure leaves no half-written folder.

    Parameters
    ----------
    out_dir : path
        Created (with its parents); an existing non-empty folder is replaced only with `overwrite` and only if
        it holds a ``dataset.toml``.
    rng : numpy.random.Generator
        The only source of randomness: the same seed writes the same bytes.
    setup : {"eye_in_hand", "eye_to_hand"}
    target : {"chessboard", "charuco", "apriltag"} or Target
        :data:`TARGETS` (9 × 6 inner corners of 25 mm; 9 × 7 squares of 25 mm, markers 18 mm, DICT_5X5_100; one
        100 mm tag of DICT_APRILTAG_36h11, id 0), or another chessboard, ChArUco or AprilTag
        :class:`~handeye.vision.targets.Target` that fits the views (a chessboard
        that looks the same turned by 180°, even × even inner corners, is detected up to that turn).
    design : {"rotations", "translations"}
        Rotation-rich views, or the paper's translations with the touched origin (eye-in-hand only).
    n_views : int
        3 to :data:`MAX_VIEWS` (≥ 6 recommended for rotations; at most 6 translations stay in view).
    pose_format, unit, angles, euler, frame
        How the pose file is written: one of :data:`~handeye.realdata.formats.POSE_FORMATS`; translations in
        ``"m"`` or ``"mm"``; ``angles`` (``"rad"``, ``"deg"``) for ``xyz_rotvec`` and ``xyz_euler`` (``"rad"``
        is accepted and unused for the others); ``euler``, scipy's sequence, with ``xyz_euler`` only;
        ``"gripper2base"`` or ``"base2gripper"``.
    intrinsics : {"given", "zhang"}
        Write ``[camera]`` (the true intrinsics with the noise model's calibration errors), or omit it so the
        intrinsics are calibrated from the same views (rotations only).
    noise : NoiseModel, optional
        Arm repeatability and jitter, touch error and intrinsics errors; ``pixel_sigma_px`` must be 0.
        Default :data:`DEFAULT_NOISE`.
    sensor_noise : float
        Std of the Gaussian image noise, 8-bit gray levels (0–50).
    overwrite : bool
    camera : PinholeCamera, optional
        The true intrinsics and image size, without distortion; default the paper's 752 × 480 px camera
        (f ≈ 1333 px).  The views are placed in the camera frame as for the paper's camera (target centre
        :data:`DISTANCE_MM` away, the spread of :data:`SPREAD_MM`), so choose the target to fill the image: e.g. a
        1920 × 1200 px camera with f = 1800 px sees 960 × 600 mm at 0.9 m, and a chessboard of 24 × 17 inner
        corners of 20 mm (520 × 380 mm printed) fills about 1040 × 760 px of it, its corners ≥ 30 px apart
        (``benchmarks/bench_calibrate.py``).
    first_view : int
        Rotation design only: start its sequence of views at this term (:func:`simulated_design`); 0 by default.

    Returns
    -------
    Path
        `out_dir`.

    Raises
    ------
    ValueError
        A bad argument, naming it, what was expected and what arrived.
    FileExistsError
        `out_dir` is a file, or a non-empty folder without `overwrite` (or without a ``dataset.toml``).

    References
    ----------
    Z. Zhang, "A flexible new technique for camera calibration", IEEE Trans. Pattern Analysis and Machine
    Intelligence 22(11):1330–1334, 2000 (what ``intrinsics="zhang"`` leaves to the calibration).
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"`rng`: expected a numpy.random.Generator (np.random.default_rng(seed)), got {type(rng).__name__}")
    poses = _poses_table(pose_format=pose_format, unit=unit, angles=angles, euler=euler, frame=frame)
    intrinsics = check_choice(intrinsics, "intrinsics", INTRINSICS)
    if intrinsics == "zhang" and design == "translations":
        raise ValueError("`intrinsics`: 'zhang' needs tilted views, got design = 'translations' (parallel target planes leave "
                         "the focal length undetermined); use intrinsics = 'given' or design = 'rotations'")
    noise = _check_noise(noise)
    sensor_noise = _check_sensor_noise(sensor_noise)
    d = simulated_design(setup=setup, target=target, design=design, n_views=n_views, camera=camera, first_view=first_view)
    path = _check_out_dir(out_dir, overwrite)
    n = len(d.Ts_gripper2base)
    errors = MeasurementErrors(position_mm=noise.repeatability_sigma_mm * rng.standard_normal((n, 3)),
                               rotation_rad=noise.jitter_sigma_rad * rng.standard_normal((n, 3)),
                               corners_px=np.zeros((n, 0, 2)), touch_mm=noise.touch_sigma_mm * rng.standard_normal(3))
    Ts_true = actual_poses(d.Ts_gripper2base, errors)
    Ws_true = d.Ts_target2cam(Ts_true)
    for k, W in enumerate(Ws_true):
        if not target_in_view(d.camera, d.target, W):
            raise ValueError(f"`noise`: view {k + 1}: the arm errors move the target out of the image "
                             f"(repeatability {noise.repeatability_sigma_mm:g} mm, jitter {noise.jitter_sigma_deg:g}°)")
    names = [f"images/view_{k:0{max(2, len(str(n - 1)))}d}.png" for k in range(n)]
    rows = [(name, row_from_transform(G if frame == "gripper2base" else invert_transform(G), format=pose_format, unit=unit,
                                      angles=angles, euler=euler)) for name, G in zip(names, d.Ts_gripper2base)]
    given = noise.camera_given(d.camera)
    camera = camera_table(given) if intrinsics == "given" else None
    touch_true = touch = None
    if d.design == "translations":
        touch_true = d.T_target2holder[:3, 3].copy()  # the target origin in the base frame (the paper's bP)
        touch = touch_true + errors.touch_mm
    picture, A = opencv.target_picture(d.target, px_per_mm=PX_PER_MM, margin_mm=MARGIN_SQUARES * d.target.pitch_mm)
    truth = truth_record(d, Ts_true, Ws_true, names, given if intrinsics == "given" else None, noise, sensor_noise, touch_true, touch,
                   poses)
    tmp = path.parent / f".{path.name}.tmp-{uuid.uuid4().hex[:12]}"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp.mkdir()
    try:
        (tmp / "images").mkdir()
        for name, W in zip(names, Ws_true):
            opencv.write_image(tmp / name, _render(picture, A, d.camera, W, sensor_noise, rng))
        write_dataset(tmp, setup=d.setup, target=target_table(d.target), poses=poses, rows=rows, camera=camera,
                      touch=None if touch is None else {"origin_base_mm": [float(x) for x in touch], "sigma_mm": float(noise.touch_sigma_mm)},
                      description=_description(d, intrinsics, noise, sensor_noise),
                      robot={"repeatability_mm": float(noise.repeatability_sigma_mm * RP_PER_SIGMA), "jitter_deg": float(noise.jitter_sigma_deg)})
        (tmp / "truth.json").write_text(truth_text(truth), encoding="utf-8")
        _move_into_place(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return path


def _move_into_place(tmp: Path, path: Path) -> None:
    """Rename `tmp` to `path`; an existing `path` (checked by :func:`_check_out_dir`) is replaced, or kept if that fails."""
    if not path.exists():
        tmp.rename(path)
        return
    old = path.parent / f".{path.name}.old-{uuid.uuid4().hex[:12]}"
    path.rename(old)
    try:
        tmp.rename(path)
    except BaseException:
        old.rename(path)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _description(d: SimulatedDesign, intrinsics: str, noise: NoiseModel, sensor_noise: float) -> str:
    t = d.target
    if t.type == "chessboard":
        what = f"{t.size[0]} × {t.size[1]} inner corners of {t.pitch_mm:g} mm"
    elif t.type == "charuco":
        what = f"ChArUco {t.size[0]} × {t.size[1]} squares of {t.pitch_mm:g} mm, markers {t.marker_mm:g} mm, {t.dictionary}"
    else:
        what = (f"AprilTag {t.dictionary} id {t.first_id} of {t.marker_mm:g} mm" if t.size == (1, 1) else
                f"AprilTags {t.size[0]} × {t.size[1]} of {t.dictionary} from id {t.first_id}, {t.marker_mm:g} mm, {t.pitch_mm:g} mm apart")
    return (f"Simulated by handeye.realdata.simulated: {d.setup}, {what}, {d.design} design ({len(d.Ts_gripper2base)} views), "
            f"intrinsics {intrinsics}; arm repeatability {noise.repeatability_sigma_mm:g} mm, jitter {noise.jitter_sigma_deg:g}°, "
            f"touch {noise.touch_sigma_mm:g} mm, sensor noise {sensor_noise:g} gray levels (σ). Ground truth in truth.json.")
