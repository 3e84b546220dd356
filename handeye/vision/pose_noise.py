"""How well one image determines a target's pose: rendered views, detected, solved, compared with the truth.

:func:`pose_errors` renders a target at known poses (:func:`handeye.vision.opencv.render_target`, Gaussian sensor
noise), detects it, solves each view's PnP pose — IPPE on a single tag's four corners
(:func:`~handeye.vision.opencv.tag_pose_solutions`), IPPE + Levenberg–Marquardt on every other target
(:func:`~handeye.vision.opencv.extrinsics_from_points`) — and returns the rotation and translation errors against
the truth.  It measures the single tag's coarser pose against a board's at the same pixel noise
(``benchmarks/bench_tag_pose.py``, and the numbers calibrate states in its single-tag warning).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.transforms import invert_transform
from ..core.validation import Array
from ..world.camera import PinholeCamera
from . import opencv
from .targets import Target


@dataclass(frozen=True)
class PoseErrors:
    """Per view, the PnP pose's error against the truth (NaN where the target was not found).

    Attributes
    ----------
    rotation_deg : ndarray, shape (n,)
        Angle of ``R_true⁻¹ R_est``, degrees.
    translation_mm : ndarray, shape (n,)
        Distance between the estimated and the true position of the target's centre (the mean of its points)
        in the camera frame, mm: a board's origin at its corner would add its rotation error times its size.
    flipped : ndarray of bool, shape (n,)
        Single tag only: the better IPPE solution was the wrong one (the other is nearer the truth).
    ambiguity : ndarray, shape (n,)
        Single tag only: the two IPPE solutions' reprojection RMS, second / first (NaN for other targets).
    """

    rotation_deg: Array
    translation_mm: Array
    flipped: Array
    ambiguity: Array

    def rms(self) -> tuple[float, float]:
        """RMS rotation error (deg) and translation error (mm) over the views found."""
        return float(np.sqrt(np.nanmean(self.rotation_deg ** 2))), float(np.sqrt(np.nanmean(self.translation_mm ** 2)))


def _angle_deg(R: Array) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def pose_errors(target: Target, camera: PinholeCamera, Ts_target2cam: Array, *, sensor_noise: float, rng: np.random.Generator,
                px_per_mm: float = 8.0, margin_mm: float | None = None) -> PoseErrors:
    """Render `target` at each true pose, detect it, solve its pose and return the errors.

    Parameters
    ----------
    target : Target
        A chessboard, ChArUco board or AprilTag target.
    camera : PinholeCamera
        The true camera, no distortion (the renderer's homography).
    Ts_target2cam : array, shape (n, 4, 4)
        True target → camera poses, mm.
    sensor_noise : float
        Std of the Gaussian image noise, 8-bit gray levels.
    rng : numpy.random.Generator
        The noise's only source.
    px_per_mm : float
        Resolution of the printed target (:func:`~handeye.vision.opencv.target_picture`).
    margin_mm : float, optional
        Its white margin, mm; default half the pitch (the simulated data sets').

    Returns
    -------
    PoseErrors
        One entry per pose.
    """
    picture, A = opencv.target_picture(target, px_per_mm=px_per_mm, margin_mm=0.5 * target.pitch_mm if margin_mm is None else margin_mm)
    n, centre = len(Ts_target2cam), np.append(target.object_points.mean(axis=0), 1.0)
    rot, trans, flipped, ambiguity = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, dtype=bool), np.full(n, np.nan)
    for k, T_true in enumerate(np.asarray(Ts_target2cam, dtype=float)):
        image = opencv.render_target(picture, A, camera, T_true).astype(float) + sensor_noise * rng.standard_normal((camera.height, camera.width))
        det = opencv.detect_target(np.clip(np.rint(image), 0, 255).astype(np.uint8), target)
        if not det.found:
            continue
        if target.type == "apriltag" and len(det.ids) == 4:
            Ts, errors = opencv.tag_pose_solutions(det.image_points, det.object_points, camera)
            T = Ts[0]
            ambiguity[k] = errors[1] / max(errors[0], 1e-12)
            flipped[k] = _angle_deg(T_true[:3, :3].T @ Ts[1][:3, :3]) < _angle_deg(T_true[:3, :3].T @ T[:3, :3])
        else:
            T = opencv.extrinsics_from_points(det.image_points, det.object_points, camera)
        E = invert_transform(T_true) @ T
        rot[k], trans[k] = _angle_deg(E[:3, :3]), float(np.linalg.norm((T - T_true)[:3] @ centre))
    return PoseErrors(rot, trans, flipped, ambiguity)


__all__ = ["PoseErrors", "pose_errors"]
