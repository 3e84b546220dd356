"""Exact (noise-free) synthetic data for the paper's protocol, for tests and notebooks.

A full simulator with images and noise is a later layer; this module only composes
transforms, so that the method can be checked against a known truth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.metrics import target2cam_from_poses
from ..core.transforms import invert_transform, matrix_from_rotvec, transform_from
from ..core.validation import Array, check_transform, check_vector
from .method import gripper_direction_from_base_motion


def random_rotation(rng: np.random.Generator) -> Array:
    """Rotation matrix drawn uniformly from SO(3) (scipy's ``Rotation.random``).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    R : ndarray, shape (3, 3)
        A rotation, Haar-distributed.
    """
    return Rotation.random(rng=rng).as_matrix()


def random_transform(rng: np.random.Generator, *, scale_mm: float = 300.0) -> Array:
    """Rigid transform with a uniform rotation and a normal translation of std `scale_mm`.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    scale_mm : float
        Standard deviation of each translation component, mm.

    Returns
    -------
    T : ndarray, shape (4, 4)
        A rigid transform (frames as the caller names them), mm.
    """
    return transform_from(R=random_rotation(rng), t=scale_mm * rng.standard_normal(3))


def perturb_rotation(R: ArrayLike, rotvec: ArrayLike) -> Array:
    """``exp([rotvec]×) · R``: `R` rotated by a small rotation vector (radians), left side.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        A rotation src → dst.
    rotvec : array_like, shape (3,)
        The perturbation, dst axes, radians.

    Returns
    -------
    R_perturbed : ndarray, shape (3, 3)
    """
    return matrix_from_rotvec(rotvec) @ np.asarray(R, dtype=float)


@dataclass(frozen=True)
class TranslationProtocol:
    """Exact measurements of the paper's protocol.

    Attributes
    ----------
    Ts_target2cam : ndarray, shape (3, 4, 4)
        Board → camera extrinsics at A, B, C (the paper's W1–W3).
    Ts_gripper2base : ndarray, shape (3, 4, 4)
        Gripper poses at A, B, C.
    u_gripper, u2_gripper : ndarray, shape (3,)
        Shift directions of a scene-fixed point in the gripper frame (the paper's a, a').
    T_base2gripper : ndarray, shape (4, 4)
        Base → gripper at A (the paper's eR, eT).
    p_base : ndarray, shape (3,)
        The board origin in the base frame (the paper's bP, touched exactly).
    """

    Ts_target2cam: Array
    Ts_gripper2base: Array
    u_gripper: Array
    u2_gripper: Array
    T_base2gripper: Array
    p_base: Array


def simulate_translation_protocol(
    *,
    T_gripper2cam: ArrayLike,
    T_gripper2base: ArrayLike,
    T_target2base: ArrayLike,
    d_base: ArrayLike,
    d2_base: ArrayLike,
) -> TranslationProtocol:
    """Exact measurements for: view at A, translate by `d_base`, view at B, translate by `d2_base`, view at C.

    Parameters
    ----------
    T_gripper2cam : array_like, shape (4, 4)
        Ground-truth hand-eye transform (the paper's X).
    T_gripper2base : array_like, shape (4, 4)
        Gripper pose at A.
    T_target2base : array_like, shape (4, 4)
        Board pose, fixed.
    d_base, d2_base : array_like, shape (3,)
        The two gripper translations in the base frame, mm.

    Returns
    -------
    TranslationProtocol
        The extrinsics W1–W3 and gripper poses at A, B, C, the shift directions a, a′ in the gripper frame,
        ``T_base2gripper`` at A and the touched board origin ``p_base`` (mm), all noise-free.
    """
    X = check_transform(T_gripper2cam, "T_gripper2cam")
    T_A = check_transform(T_gripper2base, "T_gripper2base")
    T_target2base = check_transform(T_target2base, "T_target2base")
    d1 = check_vector(d_base, "d_base", nonzero=True)
    d2 = check_vector(d2_base, "d2_base", nonzero=True)
    poses = np.stack([T_A, T_A, T_A])
    poses[1, :3, 3] += d1
    poses[2, :3, 3] += d1 + d2
    R_base2gripper = T_A[:3, :3].T
    return TranslationProtocol(
        Ts_target2cam=target2cam_from_poses(Ts_gripper2base=poses, T_gripper2cam=X, T_target2base=T_target2base),
        Ts_gripper2base=poses,
        u_gripper=gripper_direction_from_base_motion(R_base2gripper=R_base2gripper, d_base=d1),
        u2_gripper=gripper_direction_from_base_motion(R_base2gripper=R_base2gripper, d_base=d2),
        T_base2gripper=invert_transform(T_A),
        p_base=T_target2base[:3, 3].copy(),
    )
