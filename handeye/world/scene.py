"""The simulated world of the paper's experiment, with ground truth.

:func:`paper_scene`: the arm of :mod:`handeye.world.robot` holds the paper's camera at the paper's
position A (the inverse of eq. 20–21), the camera is mounted by a ground-truth X built from the
paper's own numbers (the nearest rotation to eq. 11's R, and T from eq. 12 with it), and the 9 × 7
board lies with its origin at the paper's bP, oriented as the paper's W3 (the views W2, W3 agree; W1
does not, see the audit), so the board is ~1.25 m in front of the camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.metrics import target2cam_from_poses
from ..core.transforms import invert_transform, matrix_from_rotvec, rotation_from_matrix, transform_from
from ..core.validation import Array
from ..paper.audit import corrections
from ..paper.data import load_paper
from ..paper.procedure import input_values, paper_procedure
from .camera import BoardOutOfViewError, Checkerboard, PAPER_BOARD, PinholeCamera, paper_camera, project_points
from .robot import NOMINAL_ARM, SerialArm, inverse_kinematics

#: A start configuration from which the IK finds the paper's position A on one branch (elbow up,
#: wrist flipped so the flange points down).
Q_START_A = np.array([1.57, -1.0, -1.5, -2.2, 1.57, 0.0])

#: Named configurations of the arm (radians).
NAMED_CONFIGURATIONS = {"zero": np.zeros(6), "start_A": Q_START_A}


@dataclass(frozen=True)
class Scene:
    """Ground truth of the simulated experiment (frames in the names, mm and radians)."""

    arm: SerialArm
    camera: PinholeCamera
    board: Checkerboard
    T_gripper2cam: Array
    T_target2base: Array
    T_gripper2base_A: Array
    q_A: Array


def paper_scene(*, distortion: bool = False, arm: SerialArm = NOMINAL_ARM) -> Scene:
    """The paper's set-up, reconstructed from its printed numbers (see the module docstring).

    Parameters
    ----------
    distortion : bool
        Give the camera a barrel distortion, k1 = −0.08 (:func:`~handeye.world.camera.paper_camera`; False: an ideal pinhole).
    arm : SerialArm
        The simulated arm (default the UR10, :data:`~handeye.world.robot.NOMINAL_ARM`).

    Returns
    -------
    Scene
        Arm, camera, board, the true X (``T_gripper2cam``), the board's pose in the base and the joints at
        position A, lengths in mm.
    """
    paper = load_paper()
    values = input_values(paper, corrections(paper))  # the audit's reading of W1's garbled entry
    rec = paper_procedure(values)
    R_gripper2cam = rotation_from_matrix(rec["R"])
    T_gripper2cam = transform_from(R=R_gripper2cam, t=rec["cP"] - R_gripper2cam @ rec["eP"])  # eq. 12 with the nearest rotation
    T_gripper2base_A = invert_transform(transform_from(R=values["eR"], t=values["eT"]))
    T_target2cam_A = transform_from(R=rotation_from_matrix(values["W3"][:3, :3]), t=rec["cP"])
    T_target2base = T_gripper2base_A @ invert_transform(T_gripper2cam) @ T_target2cam_A
    q_A = inverse_kinematics(arm, T_gripper2base_A, q_start=Q_START_A)
    return Scene(arm=arm, camera=paper_camera(distortion=distortion), board=PAPER_BOARD, T_gripper2cam=T_gripper2cam,
                 T_target2base=T_target2base, T_gripper2base_A=T_gripper2base_A, q_A=q_A)


def true_extrinsics(scene: Scene, T_gripper2base: Array) -> Array:
    """``T_target2cam`` for the gripper at `T_gripper2base`: X · T_base2gripper · T_target2base.

    Parameters
    ----------
    scene : Scene
        Holds the true X (``T_gripper2cam``) and the board's pose ``T_target2base``.
    T_gripper2base : ndarray, shape (4, 4)
        The gripper's pose, gripper → base, mm.

    Returns
    -------
    T_target2cam : ndarray, shape (4, 4)
        The board in the camera (the paper's W), mm.
    """
    return target2cam_from_poses(Ts_gripper2base=T_gripper2base, T_gripper2cam=scene.T_gripper2cam, T_target2base=scene.T_target2base)


def random_calibration_views(scene: Scene, n: int, *, rng: np.random.Generator, max_tilt_deg: float = 35.0) -> list[Array]:
    """`n` board → camera poses for Zhang calibration: tilted up to `max_tilt_deg`, 0.9–1.5 m away, in view.

    Parameters
    ----------
    scene : Scene
        Its camera and board (every inner corner must be in the image).
    n : int
        Number of views.
    rng : numpy.random.Generator
        Source of the random tilts, distances and positions.
    max_tilt_deg : float
        Largest tilt of the board away from facing the camera, degrees.

    Returns
    -------
    Ts_target2cam : list of ndarray, each shape (4, 4)
        Board → camera poses, mm.

    References
    ----------
    .. [1] Zhang, Z. (2000). "A flexible new technique for camera calibration." IEEE Transactions on Pattern
       Analysis and Machine Intelligence 22(11), 1330–1334.
    """
    views = []
    centroid = scene.board.centroid
    tries = 0
    while len(views) < n:
        tries += 1
        if tries > 100 * n:
            raise RuntimeError(f"could not place {n} calibration views in the image")
        tilt = matrix_from_rotvec(np.radians(max_tilt_deg) * rng.uniform(-1, 1, 3) * [1, 1, 0.5])
        R = tilt @ np.diag([1.0, -1.0, -1.0])  # board facing the camera
        z = rng.uniform(900.0, 1500.0)
        centre = np.array([rng.uniform(-0.15, 0.15) * z, rng.uniform(-0.1, 0.1) * z, z])
        T = transform_from(R=R, t=centre - R @ centroid)
        try:
            project_points(scene.camera, T, scene.board.corners)
        except BoardOutOfViewError:
            continue
        views.append(T)
    return views


def flipped_extrinsics(scene: Scene, T_target2cam: Array) -> Array:
    """What an unresolved 180° flip of the detector's origin turns `T_target2cam` into.

    Parameters
    ----------
    scene : Scene
        Its board knows the flip (``board.T_flipped2target``).
    T_target2cam : ndarray, shape (4, 4)
        The true board → camera pose, mm.

    Returns
    -------
    T_flipped2cam : ndarray, shape (4, 4)
        The pose a detector reports when it numbers the corners from the opposite end, mm.
    """
    return np.asarray(T_target2cam) @ scene.board.T_flipped2target
