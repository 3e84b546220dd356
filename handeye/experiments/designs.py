"""Pose designs: where the arm takes the camera, in a scene with ground truth.

* :func:`translation_design` — the paper's: views at A, then after 37 mm along a and 55 mm along
  a' (more views continue the pattern), plus the touch of the board origin;
* :func:`rotation_design` — rotations by ~30° about varied axes, each view aimed at a different
  point near the board (the design AX = XB solvers need, Andreff and Li included);
* :func:`concentric_orbit_design` — a pitfall: every view aimed at the board centre from the same
  distance, which breaks Andreff's (2001) and Li's (2010) linear systems.

A :class:`Design` holds the commanded poses and the truth; :func:`run_method` runs any method of
the registry (:mod:`handeye.calibration.registry`) on a design's measurements, and
:func:`supported_methods` says which can run on a design.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..calibration.full_model import FullModelPriors, default_touches
from ..calibration.observability import observability_report
from ..calibration.problem import Problem
from ..calibration.registry import method_spec
from ..calibration.registry import supported_methods as registry_support
from ..core.metrics import target2cam_from_poses
from ..core.transforms import invert_transform, matrix_from_rotvec, transform_from
from ..core.setups import EYE_IN_HAND
from ..core.validation import Array
from ..paper.data import PAPER_MOVES_MM
from ..world.camera import BoardOutOfViewError, Checkerboard, PinholeCamera, project_points
from ..world.scene import Scene


@dataclass(frozen=True)
class Design:
    """A set of commanded robot poses in a scene, with the truth (frames in the names, mm)."""

    name: str
    Ts_gripper2base: Array
    T_gripper2cam: Array
    T_target2base: Array
    camera: PinholeCamera
    board: Checkerboard

    @property
    def Ts_target2cam(self) -> Array:
        """Board → camera at the commanded poses, shape (n, 4, 4)."""
        return target2cam_from_poses(Ts_gripper2base=self.Ts_gripper2base, T_gripper2cam=self.T_gripper2cam,
                                     T_target2base=self.T_target2base)

    def check_in_view(self) -> None:
        """Raise :class:`~handeye.world.camera.BoardOutOfViewError` if a commanded view loses the board."""
        for k, T in enumerate(self.Ts_target2cam):
            try:
                project_points(self.camera, T, self.board.corners)
            except BoardOutOfViewError as exc:
                raise BoardOutOfViewError(f"design {self.name!r}, view {k}: {exc}") from None


def translation_design(scene: Scene, n_images: int = 3, move_mm: tuple[float, float] = PAPER_MOVES_MM) -> Design:
    """The paper's design: A, +move along a (base y), +move along a' (base x), then −a, −a', … in turn.

    Parameters
    ----------
    scene : Scene
        The arm's pose A, the truth and the board.
    n_images : int
        Views, ≥ 3 (A and two moves).
    move_mm : tuple of 2 floats
        The moves along a and a′, mm (the paper's 37 and 55 mm by default).

    Returns
    -------
    Design
        ``"translations"``: pure translations of pose A (gripper → base, mm) and the scene's truth.
    """
    steps = [np.array([0.0, move_mm[0], 0.0]), np.array([move_mm[1], 0.0, 0.0]),
             np.array([0.0, -move_mm[0], 0.0]), np.array([-move_mm[1] / 2, 0.0, 0.0])]
    poses = [scene.T_gripper2base_A.copy()]
    for k in range(n_images - 1):
        T = poses[-1].copy()
        T[:3, 3] += steps[k % len(steps)] * (1 + k // len(steps))
        poses.append(T)
    return Design("translations", np.stack(poses), scene.T_gripper2cam, scene.T_target2base, scene.camera, scene.board)


#: How far (mm, camera frame of view A: x right, y down, z along the optical axis) the default
#: rotation design moves the board centre in the camera frame from view to view: sideways within
#: the image, and nearer or farther.  The concentric orbit keeps it in one place, which breaks
#: Andreff and Li (see :mod:`handeye.calibration.observability`).
ROTATION_SPREAD_MM = (150.0, 80.0, 200.0)
#: Smallest distance (px) of any inner corner from the image border in an orbit design's views.
VIEW_MARGIN_PX = 40.0


def rotation_design(scene: Scene, n_images: int = 3, angle_deg: float = 30.0) -> Design:
    """Rotations by `angle_deg` about varied axes, the camera aimed at a different point near the board each time.

    Each view turns the camera of view A by `angle_deg` about an axis spread in the image plane
    (multiples of the golden angle, with a roll) and places it so that the board centre lands
    at a different place of the camera frame: up to :data:`ROTATION_SPREAD_MM` sideways, up and
    down, and nearer or farther (the depth alternates).  So the views orbit different centres and
    no point is fixed by every motion: every AX = XB solver, Andreff and Li included, is
    determined.  Deterministic; every view keeps the board's corners :data:`VIEW_MARGIN_PX` inside
    the image (views that would not are skipped).  For the concentric orbit that real users often
    make and that breaks Andreff and Li, see :func:`concentric_orbit_design`.

    Parameters
    ----------
    scene : Scene
        The arm's pose A, the truth and the board.
    n_images : int
        Views, ≥ 3.
    angle_deg : float
        The rotation of every view from view A, degrees.

    Returns
    -------
    Design
        ``"rotations"``: the commanded poses (gripper → base, mm) and the scene's truth.
    """
    return _orbit_design(scene, n_images, angle_deg, spread_mm=ROTATION_SPREAD_MM, name="rotations")


def concentric_orbit_design(scene: Scene, n_images: int = 3, angle_deg: float = 30.0) -> Design:
    """A pitfall: every view aimed at the board centre from the same distance ("point the camera at the board").

    The camera orbits the board centre by `angle_deg` about axes spread in the image plane, with a
    roll (as :func:`rotation_design`, without the spread).  The board centre then has the same
    camera coordinates in every view, so every motion fixes it: X is determined, but Andreff's and
    Li's linear systems are not (the observability report flags ``concentric_orbit`` and refuses
    them); Tsai, Park, Horaud, Daniilidis and Shah are exact.

    Parameters
    ----------
    scene : Scene
        As :func:`rotation_design`'s.
    n_images, angle_deg : int, float
        As :func:`rotation_design`'s (views ≥ 3; degrees).

    Returns
    -------
    Design
        ``"concentric_orbit"``, with the scene's truth.

    References
    ----------
    .. [1] N. Andreff, R. Horaud and B. Espiau, "Robot hand-eye calibration using structure-from-motion",
       Int. J. Robotics Research 20(3), 2001.
    .. [2] A. Li, L. Wang and D. Wu, "Simultaneous robot-world and hand-eye calibration using dual-quaternions
       and Kronecker product", Int. J. Physical Sciences 5(10), 2010.
    """
    return _orbit_design(scene, n_images, angle_deg, spread_mm=(0.0, 0.0, 0.0), name="concentric_orbit")


def _orbit_design(scene: Scene, n_images: int, angle_deg: float, *, spread_mm: tuple[float, float, float], name: str) -> Design:
    T_cam2base_A = scene.T_gripper2base_A @ invert_transform(scene.T_gripper2cam)
    R_cam2base_A = T_cam2base_A[:3, :3]
    centre = scene.T_target2base[:3, :3] @ scene.board.centroid + scene.T_target2base[:3, 3]  # base frame
    q_A = R_cam2base_A.T @ (centre - T_cam2base_A[:3, 3])  # the board centre in camera A's frame
    sx, sy, sz = spread_mm
    poses = [scene.T_gripper2base_A.copy()]
    golden = np.pi * (3 - np.sqrt(5))
    k = 0
    while len(poses) < n_images:
        k += 1
        phi = golden * k
        axis_cam = np.array([np.cos(phi), np.sin(phi), 0.35 * (-1) ** k])
        R = matrix_from_rotvec(np.radians(angle_deg) * (R_cam2base_A @ (axis_cam / np.linalg.norm(axis_cam))))
        R_cam2base = R @ R_cam2base_A
        psi = phi + np.pi  # the board centre shifts along the rotation axis: each motion is a screw, with pitch
        q = q_A + np.array([sx * np.cos(psi), sy * np.sin(psi), sz * (-1) ** (k + 1)])
        T_gripper2base = transform_from(R=R_cam2base, t=centre - R_cam2base @ q) @ scene.T_gripper2cam
        T_target2cam = target2cam_from_poses(Ts_gripper2base=T_gripper2base, T_gripper2cam=scene.T_gripper2cam,
                                             T_target2base=scene.T_target2base)
        if not _in_view(scene.camera, T_target2cam, scene.board):
            if k > 50 * n_images:
                raise RuntimeError(f"could not place the {name} design's views in the image") from None
            continue
        poses.append(T_gripper2base)
    return Design(name, np.stack(poses), scene.T_gripper2cam, scene.T_target2base, scene.camera, scene.board)


def _in_view(camera: PinholeCamera, T_target2cam: Array, board: Checkerboard, margin_px: float = VIEW_MARGIN_PX) -> bool:
    try:
        uv = project_points(camera, T_target2cam, board.corners)
    except BoardOutOfViewError:
        return False
    return bool(np.all((uv >= margin_px) & (uv <= [camera.width - 1 - margin_px, camera.height - 1 - margin_px])))


def supported_methods(design: Design) -> dict[str, tuple[bool, str]]:
    """For every registered method (:func:`~handeye.calibration.registry.method_names`): can it run on `design`, and why not.

    Parameters
    ----------
    design : Design
        The commanded poses (eye-in-hand).

    Returns
    -------
    dict of str → (bool, str)
        Method name → (can run, the observability report's reason if not); each method's rule is its
        registry entry's ``supports`` (``ba_full`` takes the touch on pure translations, as
        :func:`run_method` gives it: then R must be determined).
    """
    report = observability_report(Ts_gripper2base=design.Ts_gripper2base)
    return registry_support(report, design.Ts_gripper2base)


def run_method(name: str, *, design: Design, measurements) -> Array:
    """One method's X (``T_gripper2cam``) from one trial's :class:`~handeye.experiments.noise.Measurements`.

    The method sees what a real calibration sees: the commanded poses, the measured corners and
    extrinsics, the intrinsics it was given and the touched origin — never the truth.  (OpenCV's
    post-solve diagnosis of mixed-up inputs is off: the experiments know their inputs are right.)
    Every method gets the full model's priors from the noise model behind the measurements
    (``measurements.noise``; ``ba_full`` needs them) with the touch on pure-translation designs only,
    as the full-model bound has it (:func:`~handeye.calibration.full_model.default_touches`).

    Parameters
    ----------
    name : str
        A registered method (:func:`~handeye.calibration.registry.method_names`).
    design : Design
        The commanded poses (eye-in-hand) and the board.
    measurements : Measurements
        One trial's extrinsics (n, 4, 4), corners (n arrays (m, 2), px), intrinsics and touched origin
        (base frame, mm).

    Returns
    -------
    ndarray, shape (4, 4)
        ``T_gripper2cam``, mm.

    Raises
    ------
    MethodRefused
        The method declines the design or the measurements (:func:`~handeye.calibration.methods.estimate_x`):
        the callers count it as a failed trial.  Any other exception is a defect and propagates.
    """
    m = measurements
    spec = method_spec(name)
    priors = None
    if m.noise is not None:
        priors = FullModelPriors.from_noise(m.noise, camera=m.camera, n_touches=default_touches(design.Ts_gripper2base))
    problem = Problem(setup=EYE_IN_HAND, Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=m.Ts_target2cam, image_points=m.corners,
                      board=design.board, camera=m.camera, p_base_touched=m.p_base_touched, priors=priors, diagnose=False)
    return spec.fit(problem, None).T_mount2cam
