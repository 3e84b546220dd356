"""Simulated data sets with ground truth, in the folder format of a user's real data set.

:func:`write_simulated_dataset` writes what :func:`handeye.realdata.dataset.load_dataset` reads — ``dataset.toml``,
a pose file and one PNG per view — plus ``truth.json`` beside them, so every step of ``python -m handeye calibrate``
can be checked against the truth.  :func:`read_truth` reads ``truth.json`` back (matrices as arrays).  It holds
(mm, radians, 4 × 4 row-major lists): ``setup``; ``T_cam2gripper`` and ``T_gripper2cam`` (eye-in-hand) or
``T_cam2base`` and ``T_base2cam`` (eye-to-hand); the target's pose in its fixed frame, ``T_target2base`` or
``T_target2gripper``; ``target``; ``camera`` (true intrinsics and image size) and ``camera_given`` (what
``[camera]`` says, or null); ``poses`` (how the pose file is written); ``noise`` (the
:class:`~handeye.experiments.noise.NoiseModel` and ``sensor_noise_gray``); ``design`` (its seed-independent
description); ``touch`` (true and written origin, or null); and per view the ``image``, the commanded and true
``T_gripper2base``, the true ``T_target2cam`` and the UR10's joint angles ``q_rad`` for the commanded pose.

The world (seed-independent, :func:`simulated_design`):

* the paper's camera (752 × 480 px, f ≈ 1333 px, no distortion; or the `camera` given: :func:`handeye.vision.opencv.render_target`
  draws through a homography) and the UR10 of :func:`handeye.world.scene.paper_scene`;
* the targets of :data:`TARGETS`, about 250 × 190 mm with a white margin of half a square;
* eye-in-hand: the camera on the flange by the scene's ground-truth X (``T_gripper2cam``); the target lies fixed
  in the base frame, placed so that at the paper's position A it faces the camera :data:`DISTANCE_MM` away, tilted
  by 20° (nearer than the paper's 1.25 m: the target fills ~370 × 280 px and PnP recovers its pose to a few
  tenths of a mm);
* eye-to-hand: the camera fixed on a stand (:data:`T_CAM2BASE`: 1.3 m out and 0.9 m up from the base, looking
  down at 45° at the workspace in front of the arm) and the target on the flange, printed side out, its centre
  20 mm in front of the flange on the flange axis;
* ``design="rotations"``: the target turned by :data:`TILT_DEG` about axes spread by the golden angle (with a
  roll), its centre moved up to :data:`SPREAD_MM` in the camera frame from view to view — rotation-rich and
  non-concentric (every AX = XB solver is determined), with tilts varied enough for a Zhang calibration from
  the same views; views that would not show the whole printed target with :data:`VIEW_MARGIN_PX` to spare,
  or put neighbouring points closer than :data:`MIN_SPACING_PX`, are skipped;
* ``design="translations"`` (eye-in-hand only): the paper's — :func:`handeye.experiments.designs.translation_design`
  from position A (37 mm along base y, 55 mm along base x, …) and the touched target origin in ``[touch]``.

``[robot]`` holds the simulated arm's figures as a data sheet gives them (``repeatability_mm`` = RP =
:data:`~handeye.experiments.noise.RP_PER_SIGMA` × σ, ``jitter_deg``), the priors of ``ba_full``.

Every commanded pose is checked against the UR10's inverse kinematics (the arm reaches it within its joint limits).

The measurement chain, per view (the arm errors of :mod:`handeye.experiments.noise`): the arm reaches the
commanded pose off by the noise model's repeatability and jitter (:func:`~handeye.experiments.noise.actual_poses`);
the pose file holds the *commanded* pose, as a controller reports it; the image is rendered from the *true*
pose, with Gaussian sensor noise (8-bit gray levels).  ``[camera]`` holds the intrinsics given to the user
(the true ones with the noise model's calibration errors, :meth:`~handeye.experiments.noise.NoiseModel.camera_given`),
or is omitted (``intrinsics="zhang"``: calibrate from the same, varied views; refused for pure translations,
whose parallel target planes leave the focal length undetermined).  The touch is the true target origin plus
the touch error.  Random numbers are drawn in a fixed order (positions, orientations, touch, then the images
view by view), so one seed gives the same bytes.
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import shutil
import uuid
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from ..core.setups import setup_named
from ..core.transforms import invert_transform, matrix_from_rotvec, transform_from
from ..core.validation import Array
from ..experiments.designs import translation_design
from ..experiments.noise import NOMINAL, RP_PER_SIGMA, MeasurementErrors, NoiseModel, actual_poses
from ..paper.data import PAPER_MOVES_MM
from ..vision import opencv
from ..vision.targets import Target
from ..world.camera import BoardOutOfViewError, PinholeCamera, project_points
from ..world.robot import UnreachablePoseError, inverse_kinematics
from ..world.scene import paper_scene
from .dataset import FRAMES, SETUPS
from .formats import ANGLE_FORMATS, POSE_FORMATS, check_pose_options, row_from_transform
from .writing import write_dataset

__all__ = ["DESIGNS", "INTRINSICS", "KINDS", "KIND_VIEW_STEP", "SimulatedDesign", "TARGETS", "read_truth", "simulated_design", "write_simulated_dataset"]

#: The simulated targets, about 250 × 190 mm each: a chessboard of 9 × 6 inner corners (10 × 7 squares) of 25 mm,
#: whose colours fix its ordering, and a ChArUco board of 9 × 7 squares of 25 mm with 18 mm markers (48 corners;
#: 7 × 5 squares of 30 mm give 24 corners and twice the PnP error at 1 m).
TARGETS = {"chessboard": Target("chessboard", (9, 6), 25.0),
           "charuco": Target("charuco", (9, 7), 25.0, 18.0, "DICT_5X5_100")}
DESIGNS = ("rotations", "translations")
INTRINSICS = ("given", "zhang")
#: Camera → target centre at the reference view, mm.
DISTANCE_MM = 900.0
#: Tilt of the target in each view of the rotation design (about an axis near the image plane), degrees.
TILT_DEG = 25.0
#: How far the target centre moves in the camera frame from view to view (x, y sideways; z nearer/farther), mm.
SPREAD_MM = (50.0, 30.0, 100.0)
#: The paper's moves along a (base y) and a' (base x), mm.
MOVE_MM = PAPER_MOVES_MM
#: The printed target (with its white margin) stays this far inside the image, px.
VIEW_MARGIN_PX = 10.0
#: Neighbouring target points at least this far apart in the image, px.
MIN_SPACING_PX = 20.0
#: Most views a data set may have (200: the issue's large-data-set benchmark, ``benchmarks/bench_calibrate.py --views 200``).
MAX_VIEWS = 200
#: The printed target's white margin, in squares.
MARGIN_SQUARES = 0.5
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
#: Eye-to-hand: the camera :data:`DISTANCE_MM` from a point of the workspace, looking down at it at 45°.
_LOOK_AT_BASE_MM = np.array([650.0, 250.0, 300.0])
_VIEW_DIRECTION = np.array([-0.55, -0.25, -0.6])  # camera → workspace, base frame


def _camera_pose(look_at: Array, direction: Array, distance: float) -> Array:
    z = direction / np.linalg.norm(direction)
    down = np.array([0.0, 0.0, -1.0])
    y = down - (down @ z) * z
    y /= np.linalg.norm(y)
    return transform_from(R=np.column_stack([np.cross(y, z), y, z]), t=look_at - distance * z)


T_CAM2BASE = _camera_pose(_LOOK_AT_BASE_MM, _VIEW_DIRECTION, DISTANCE_MM)
#: Flange frame of the mounted target's *centre* (the target frame's origin depends on the target type).
_T_CENTRE2GRIPPER = transform_from(R=np.diag([1.0, -1.0, -1.0]), t=[0.0, 0.0, 20.0])
#: Eye-to-hand: a start configuration from which the IK reaches the design's flange poses.
Q_START_EYE_TO_HAND = np.array([0.6, -1.7, -2.2, -1.8, -1.4, 0.0])


@dataclass(frozen=True)
class SimulatedDesign:
    """The seed-independent part of a simulated data set: the world and the commanded poses (mm, radians).

    Attributes
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
    design : {"rotations", "translations"}
    target : Target
    camera : PinholeCamera
        The true intrinsics (no distortion).
    T_cam2mount : ndarray, shape (4, 4)
        Eye-in-hand ``T_cam2gripper`` (camera → gripper); eye-to-hand ``T_cam2base`` (camera → base).
    T_target2holder : ndarray, shape (4, 4)
        Eye-in-hand ``T_target2base``; eye-to-hand ``T_target2gripper``.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The commanded poses, gripper → base.
    qs : ndarray, shape (n, 6)
        The UR10's joint angles reaching them.
    """

    setup: str
    design: str
    target: Target
    camera: PinholeCamera
    T_cam2mount: Array
    T_target2holder: Array
    Ts_gripper2base: Array
    qs: Array

    def Ts_target2cam(self, Ts_gripper2base: Array | None = None) -> Array:
        """Target → camera at `Ts_gripper2base` (default: the commanded poses), shape (n, 4, 4)."""
        Gs = self.Ts_gripper2base if Ts_gripper2base is None else np.asarray(Ts_gripper2base, dtype=float)
        # eye-in-hand T_gripper2cam · T_base2gripper · T_target2base; eye-to-hand T_base2cam · T_gripper2base · T_target2gripper
        return setup_named(self.setup).predicted_target2cam(Ts_gripper2base=Gs, T_cam2mount=self.T_cam2mount,
                                                            T_target2holder=self.T_target2holder)


@functools.lru_cache(maxsize=1)
def _scene():
    return paper_scene()


def _outline(target: Target) -> Array:
    """The printed target's corners (white margin included, as :func:`~handeye.vision.opencv.target_picture` draws it), mm."""
    p = target.pitch_mm
    if target.type == "chessboard":
        x0, x1, y0, y1 = -p, target.size[0] * p, -p, target.size[1] * p
    else:
        x0, x1, y0, y1 = 0.0, target.size[0] * p, 0.0, target.size[1] * p
    m = MARGIN_SQUARES * p
    x0, x1, y0, y1 = x0 - m, x1 + m, y0 - m, y1 + m
    return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])


def _centre(target: Target) -> Array:
    return target.object_points.mean(axis=0)


def _in_view(camera: PinholeCamera, target: Target, T_target2cam: Array) -> bool:
    """The whole printed target in the image with :data:`VIEW_MARGIN_PX`, seen from the front, points ≥ :data:`MIN_SPACING_PX` apart."""
    if T_target2cam[:3, 2] @ T_target2cam[:3, 3] <= 0:
        return False
    try:
        uv = project_points(camera, T_target2cam, _outline(target))
    except BoardOutOfViewError:
        return False
    m = VIEW_MARGIN_PX
    if not np.all((uv >= m) & (uv <= [camera.width - 1 - m, camera.height - 1 - m])):
        return False
    cols, rows = target.grid
    uv = project_points(camera, T_target2cam, target.object_points, check_view=False).reshape(rows, cols, 2)
    spacing = min(np.linalg.norm(np.diff(uv, axis=0), axis=2).min(), np.linalg.norm(np.diff(uv, axis=1), axis=2).min())
    return bool(spacing >= MIN_SPACING_PX)


def _facing(target: Target, rotvec: Array, centre_cam: Array) -> Array:
    """``T_target2cam``: the target's printed side towards the camera, turned by `rotvec`, its centre at `centre_cam`."""
    R = matrix_from_rotvec(rotvec)
    return transform_from(R=R, t=centre_cam - R @ _centre(target))


def _reference_view(target: Target) -> Array:
    """The target straight ahead at :data:`DISTANCE_MM`, tilted by 20° (PnP determines a nearly fronto-parallel
    target's tilt poorly: 0.1° and more from corners off by 0.1 px)."""
    return _facing(target, np.radians([15.0, 12.0, 5.0]), np.array([0.0, 0.0, DISTANCE_MM]))


def _rotation_views(target: Target, camera: PinholeCamera, n: int, reachable, first_view: int = 0) -> list[Array]:
    """`n` target → camera poses of the rotation design (see the module docstring) that `reachable` accepts,
    taken along the golden-angle sequence from its term `first_view` on."""
    golden = math.pi * (3 - math.sqrt(5))
    sx, sy, sz = SPREAD_MM
    views: list[Array] = []
    k = first_view - 1
    while len(views) < n:
        k += 1
        if k - first_view > 40 * n + 40:
            raise ValueError(f"`n_views`: could place only {len(views)} views of the {target.size[0]} × {target.size[1]} "
                             f"{target.type} of {target.pitch_mm:g} mm in the image, got n_views = {n}; use fewer views or a smaller target")
        phi = golden * k
        axis = np.array([math.cos(phi), math.sin(phi), 0.35 * (-1) ** k])
        psi = phi + math.pi
        centre = np.array([sx * math.cos(psi), sy * math.sin(psi), DISTANCE_MM + sz * (-1) ** (k + 1)])
        T = _facing(target, math.radians(TILT_DEG) * axis / np.linalg.norm(axis), centre)
        if _in_view(camera, target, T) and reachable(T):
            views.append(T)
    return views


def _ik(T_gripper2base: Array, q_start: Array) -> Array | None:
    try:
        return inverse_kinematics(_scene().arm, T_gripper2base, q_start=q_start, tol_mm=1e-6)
    except UnreachablePoseError:
        return None


def _check_choice(value: object, name: str, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"`{name}`: expected one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _check_target(target: object) -> Target:
    if isinstance(target, Target):
        if target.type not in TARGETS:
            raise ValueError(f"`target`: expected a chessboard or ChArUco Target (the renderer draws no circle grids "
                             f"here), got a {target.type!r} target")
        return target
    return TARGETS[_check_choice(target, "target", tuple(TARGETS))]


def _check_n_views(n_views: object, design: str) -> int:
    if isinstance(n_views, bool) or not isinstance(n_views, (int, np.integer)) or not 3 <= n_views <= MAX_VIEWS:
        raise ValueError(f"`n_views`: expected a whole number from 3 (a hand-eye calibration needs ≥ 2 motions) to "
                         f"{MAX_VIEWS}, got {n_views!r}" + (" (≥ 6 recommended for a rotation design)" if design == "rotations" else ""))
    return int(n_views)


def _world(setup: str, target: Target) -> tuple[Array, Array, Callable[[Array], Array], Array]:
    """``(T_cam2mount, T_target2holder, gripper pose from a T_target2cam, IK start)`` of `setup` (module docstring)."""
    scene = _scene()
    if setup_named(setup).camera_on_gripper:
        X = scene.T_gripper2cam
        T_cam2gripper = invert_transform(X)
        T_target2base = scene.T_gripper2base_A @ T_cam2gripper @ _reference_view(target)  # facing the camera at A
        return T_cam2gripper, T_target2base, lambda T_target2cam: T_target2base @ invert_transform(T_target2cam) @ X, scene.q_A
    T_target2gripper = _T_CENTRE2GRIPPER @ transform_from(R=np.eye(3), t=-_centre(target))
    T_gripper2target = invert_transform(T_target2gripper)
    return T_CAM2BASE, T_target2gripper, lambda T_target2cam: T_CAM2BASE @ T_target2cam @ T_gripper2target, Q_START_EYE_TO_HAND


def _translation_poses(target: Target, camera: PinholeCamera, T_target2base: Array, n: int, q_start: Array) -> tuple[Array, list[Array]]:
    """The paper's translation design from position A (eye-in-hand), each view checked in the image and reachable."""
    scene = _scene()
    Gs = translation_design(replace(scene, T_target2base=T_target2base), n, MOVE_MM).Ts_gripper2base
    qs = []
    for k, G in enumerate(Gs):
        if not _in_view(camera, target, scene.T_gripper2cam @ invert_transform(G) @ T_target2base):
            raise ValueError(f"`n_views`: the translation design moves the {target.type} out of the image at view {k + 1}; "
                             f"expected at most {k} views, got n_views = {n}")
        q = _ik(G, q_start)
        if q is None:
            raise ValueError(f"`n_views`: the UR10 does not reach view {k + 1} of the translation design; got n_views = {n}")
        qs.append(q)
    return Gs, qs


def simulated_design(*, setup: str = "eye_in_hand", target: str | Target = "chessboard", design: str = "rotations",
                     n_views: int = 10, camera: PinholeCamera | None = None, first_view: int = 0) -> SimulatedDesign:
    """The world and the commanded poses of a simulated data set (no randomness; see the module docstring).

    `first_view` (rotation design only) starts the design's golden-angle sequence of views at that term, so that
    different values give different, equally rich sets of views (a study over designs; 0 is the default set).

    `camera` (default the paper's, :func:`handeye.world.camera.paper_camera`) only decides which views are in
    the image: the target is placed the same way in the camera frame whatever the camera.

    Raises
    ------
    ValueError
        An unknown `setup`, `target` or `design`; ``design="translations"`` with ``setup="eye_to_hand"``;
        `n_views` not a whole number in [3, :data:`MAX_VIEWS`], or more views than fit in the image.
    """
    setup = _check_choice(setup, "setup", SETUPS)
    tgt = _check_target(target)
    design = _check_choice(design, "design", DESIGNS)
    if design == "translations" and not setup_named(setup).camera_on_gripper:
        raise ValueError(f"`design`: 'translations' is the paper's eye-in-hand protocol (the touched origin is fixed in the base), "
                         f"got it with setup = {setup!r}; use design = 'rotations'")
    n = _check_n_views(n_views, design)
    cam = _check_camera(camera)
    if isinstance(first_view, bool) or not isinstance(first_view, (int, np.integer)) or not 0 <= first_view <= 1000:
        raise ValueError(f"`first_view`: expected a whole number in [0, 1000], got {first_view!r}")
    if first_view and design != "rotations":
        raise ValueError(f"`first_view`: only the rotation design has a sequence of views to start elsewhere, got "
                         f"first_view = {first_view} with design = {design!r}")
    T_cam2mount, T_target2holder, gripper, q_start = _world(setup, tgt)
    if design == "translations":
        Gs, qs = _translation_poses(tgt, cam, T_target2holder, n, q_start)
    else:
        qs = []

        def reachable(T_target2cam: Array) -> bool:
            q = _ik(gripper(T_target2cam), q_start)
            if q is not None:
                qs.append(q)
            return q is not None

        Gs = np.stack([gripper(T) for T in _rotation_views(tgt, cam, n, reachable, int(first_view))])
    arrays = [np.array(a, dtype=float) for a in (T_cam2mount, T_target2holder, Gs, qs)]
    for a in arrays:
        a.setflags(write=False)
    return SimulatedDesign(setup, design, tgt, cam, *arrays)


def _check_camera(camera: object) -> PinholeCamera:
    if camera is None:
        return _scene().camera
    if not isinstance(camera, PinholeCamera):
        raise ValueError(f"`camera`: expected a handeye.world.camera.PinholeCamera or None, got {type(camera).__name__}")
    if any(camera.dist):
        raise ValueError(f"`camera`: expected no distortion (the renderer draws the target through a homography), "
                         f"got dist = {camera.dist}")
    return camera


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


def _matrix(T: Array) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(T)]


def _camera_table(camera: PinholeCamera) -> dict:
    return {"fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy, "dist": list(camera.dist)}


def _target_table(target: Target) -> dict:
    if target.type == "chessboard":
        return {"type": "chessboard", "inner_corners": list(target.size), "square_mm": target.pitch_mm}
    return {"type": "charuco", "squares": list(target.size), "square_mm": target.pitch_mm, "marker_mm": target.marker_mm,
            "dictionary": target.dictionary}


def _design_description(d: SimulatedDesign) -> dict:
    out = {"name": d.design, "n_views": len(d.Ts_gripper2base), "distance_mm": DISTANCE_MM, "arm": _scene().arm.name}
    if d.design == "rotations":
        out.update(tilt_deg=TILT_DEG, spread_mm=list(SPREAD_MM), summary=(
            f"the target turned by {TILT_DEG:g}° about axes spread by the golden angle (with a roll), its centre moved up to "
            f"{SPREAD_MM} mm in the camera frame; views not showing the whole target skipped"))
    else:
        out.update(move_mm=list(MOVE_MM), summary="the paper's: pure translations from position A along base y and x in turn, "
                   "and the touched target origin")
    return out


def _render(picture: np.ndarray, A: Array, camera: PinholeCamera, T_target2cam: Array, sensor_noise: float,
            rng: np.random.Generator) -> np.ndarray:
    image = opencv.render_target(picture, A, camera, T_target2cam, supersample=SUPERSAMPLE).astype(float)
    noisy = image + sensor_noise * rng.standard_normal(image.shape)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def _poses_table(*, pose_format: str, unit: str, angles: str, euler: str | None, frame: str) -> dict:
    """The ``[poses]`` table (without ``file``) for these options, validated."""
    _check_choice(pose_format, "pose_format", POSE_FORMATS)
    check_pose_options(format=pose_format, unit=unit, angles=angles, euler=euler)
    if pose_format not in ANGLE_FORMATS and angles != "rad":
        raise ValueError(f"`angles`: only used with pose formats {', '.join(ANGLE_FORMATS)}, got angles = {angles!r} "
                         f"with pose_format = {pose_format!r}")
    poses = {"format": pose_format, "unit": unit, "frame": _check_choice(frame, "frame", FRAMES)}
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
    target : {"chessboard", "charuco"} or Target
        :data:`TARGETS` (9 × 6 inner corners of 25 mm; 9 × 7 squares of 25 mm, markers 18 mm, DICT_5X5_100), or
        another chessboard or ChArUco :class:`~handeye.vision.targets.Target` that fits the views (a chessboard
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
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"`rng`: expected a numpy.random.Generator (np.random.default_rng(seed)), got {type(rng).__name__}")
    poses = _poses_table(pose_format=pose_format, unit=unit, angles=angles, euler=euler, frame=frame)
    intrinsics = _check_choice(intrinsics, "intrinsics", INTRINSICS)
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
        if not _in_view(d.camera, d.target, W):
            raise ValueError(f"`noise`: view {k + 1}: the arm errors move the target out of the image "
                             f"(repeatability {noise.repeatability_sigma_mm:g} mm, jitter {noise.jitter_sigma_deg:g}°)")
    names = [f"images/view_{k:0{max(2, len(str(n - 1)))}d}.png" for k in range(n)]
    rows = [(name, row_from_transform(G if frame == "gripper2base" else invert_transform(G), format=pose_format, unit=unit,
                                      angles=angles, euler=euler)) for name, G in zip(names, d.Ts_gripper2base)]
    given = noise.camera_given(d.camera)
    camera = _camera_table(given) if intrinsics == "given" else None
    touch_true = touch = None
    if d.design == "translations":
        touch_true = d.T_target2holder[:3, 3].copy()  # the target origin in the base frame (the paper's bP)
        touch = touch_true + errors.touch_mm
    picture, A = opencv.target_picture(d.target, px_per_mm=PX_PER_MM, margin_mm=MARGIN_SQUARES * d.target.pitch_mm)
    truth = _truth(d, Ts_true, Ws_true, names, given if intrinsics == "given" else None, noise, sensor_noise, touch_true, touch,
                   poses)
    tmp = path.parent / f".{path.name}.tmp-{uuid.uuid4().hex[:12]}"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp.mkdir()
    try:
        (tmp / "images").mkdir()
        for name, W in zip(names, Ws_true):
            opencv.write_image(tmp / name, _render(picture, A, d.camera, W, sensor_noise, rng))
        write_dataset(tmp, setup=d.setup, target=_target_table(d.target), poses=poses, rows=rows, camera=camera,
                      touch=None if touch is None else {"origin_base_mm": [float(x) for x in touch], "sigma_mm": float(noise.touch_sigma_mm)},
                      description=_description(d, intrinsics, noise, sensor_noise),
                      robot={"repeatability_mm": float(noise.repeatability_sigma_mm * RP_PER_SIGMA), "jitter_deg": float(noise.jitter_sigma_deg)})
        (tmp / "truth.json").write_text(_dumps(truth), encoding="utf-8")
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
    what = (f"{t.size[0]} × {t.size[1]} inner corners of {t.pitch_mm:g} mm" if t.type == "chessboard"
            else f"ChArUco {t.size[0]} × {t.size[1]} squares of {t.pitch_mm:g} mm, markers {t.marker_mm:g} mm, {t.dictionary}")
    return (f"Simulated by handeye.realdata.simulated: {d.setup}, {what}, {d.design} design ({len(d.Ts_gripper2base)} views), "
            f"intrinsics {intrinsics}; arm repeatability {noise.repeatability_sigma_mm:g} mm, jitter {noise.jitter_sigma_deg:g}°, "
            f"touch {noise.touch_sigma_mm:g} mm, sensor noise {sensor_noise:g} gray levels (σ). Ground truth in truth.json.")


def _truth(d: SimulatedDesign, Ts_true: Array, Ws_true: Array, names: list[str], given: PinholeCamera | None, noise: NoiseModel,
           sensor_noise: float, touch_true: Array | None, touch: Array | None, poses: dict) -> dict:
    s = setup_named(d.setup)
    cam2mount, mount2cam = s.hand_eye_names
    frames = {cam2mount: _matrix(d.T_cam2mount), mount2cam: _matrix(invert_transform(d.T_cam2mount)),
              f"T_target2{s.holder}": _matrix(d.T_target2holder)}
    camera = {f.name: getattr(d.camera, f.name) for f in fields(d.camera)}
    camera["dist"] = list(camera["dist"])
    views = [{"image": name, "T_gripper2base_commanded": _matrix(G), "T_gripper2base_true": _matrix(T), "T_target2cam_true": _matrix(W),
              "q_rad": [float(x) for x in q]}
             for name, G, T, W, q in zip(names, d.Ts_gripper2base, Ts_true, Ws_true, d.qs)]
    return {"about": "Ground truth of a data set simulated by handeye.realdata.simulated: lengths in mm, angles in rad, "
                     "transforms T_<src>2<dst> (p_dst = T @ p_src) as 4 × 4 row-major lists",
            "setup": d.setup, **frames, "target": _target_table(d.target), "camera": camera,
            "camera_given": None if given is None else _camera_table(given), "poses": poses,
            "noise": {**asdict(noise), "sensor_noise_gray": sensor_noise}, "design": _design_description(d),
            "touch": None if touch is None else {"origin_base_mm_true": [float(x) for x in touch_true],
                                                 "origin_base_mm_written": [float(x) for x in touch]},
            "views": views}


_NUMBER_LIST = re.compile(r"\[\n\s*([^\[\]{}\"]*?)\n\s*\]")


def _dumps(truth: dict) -> str:
    """JSON text of `truth`, indented, each list of numbers (a matrix row, a vector) on one line."""
    text = json.dumps(truth, indent=1, ensure_ascii=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text) + "\n"


def read_truth(folder: str | os.PathLike) -> dict:
    """``truth.json`` of a simulated data set, with every ``T_*`` and ``q_rad`` entry as an ndarray."""
    path = Path(folder)
    path = path if path.name == "truth.json" else path / "truth.json"
    if not path.is_file():
        raise ValueError(f"`folder`: expected a simulated data set holding truth.json, found no {path}")

    def arrays(node: object, key: str = "") -> object:
        if isinstance(node, dict):
            return {k: arrays(v, k) for k, v in node.items()}
        if isinstance(node, list) and (key.startswith("T_") or key.startswith("q_")):
            return np.array(node, dtype=float)
        if isinstance(node, list):
            return [arrays(v, key) for v in node]
        return node

    return arrays(json.loads(path.read_text(encoding="utf-8")))
