"""Whether arm motions are pure translations: one tolerance, one test.

The paper's protocol moves the arm by pure translations (the orientation held); the translation
estimators, the observability report, the full model's touch and the target-ordering check all ask the
same question of the poses, and answer it here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .validation import Array

#: Largest rotation (rad) of a motion that still counts as a pure translation: 0.5°.  Fifty times the
#: orientation error a careful lab's arm shows at a view (σ 0.005–0.01° per axis, the nominal and
#: realistic noise models of :mod:`handeye.experiments.noise`) and ten times the 0.045° (largest over
#: 20,000 random rotations) that a pose file printing rotation entries to 3 decimals leaves, so a
#: commanded translation is never read as a rotation; a tenth of the 5° below which rotations determine X only weakly
#: (:data:`handeye.calibration.observability.SMALL_ROTATION`), so a rotation design is never read as
#: translations.
PURE_TRANSLATION_TOL_RAD = float(np.radians(0.5))


def rotation_angles(Rs: ArrayLike) -> Array:
    """Rotation angles (rad, in [0, π]) of rotations, accurate at both ends.

    Parameters
    ----------
    Rs : array_like, shape (k, 3, 3)
        Rotation matrices (not checked: callers pass validated poses).

    Returns
    -------
    ndarray, shape (k,)
        atan2 of |axis · sin θ| and cos θ for each rotation.
    """
    Rs = np.asarray(Rs, dtype=float)
    s = 0.5 * np.sqrt((Rs[:, 2, 1] - Rs[:, 1, 2]) ** 2 + (Rs[:, 0, 2] - Rs[:, 2, 0]) ** 2 + (Rs[:, 1, 0] - Rs[:, 0, 1]) ** 2)
    return np.arctan2(s, 0.5 * (np.trace(Rs, axis1=1, axis2=2) - 1.0))


def is_translation(angle_rad: ArrayLike) -> bool | Array:
    """Whether a motion of rotation angle `angle_rad` counts as a pure translation (elementwise).

    Parameters
    ----------
    angle_rad : float or array_like
        Rotation angle(s) of motions, radians.

    Returns
    -------
    bool or ndarray of bool
        ``angle_rad <= PURE_TRANSLATION_TOL_RAD``.
    """
    out = np.asarray(angle_rad) <= PURE_TRANSLATION_TOL_RAD
    return bool(out) if out.ndim == 0 else out


def pose_pair_angles(Ts_gripper2base: ArrayLike) -> tuple[Array, Array, Array]:
    """Rotation angle between the orientations of every pose pair i < j.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper poses (base frame).

    Returns
    -------
    i, j : ndarray of int, shape (n(n − 1)/2,)
        The pairs, in the order (0, 1), (0, 2), …, (1, 2), … (``numpy.triu_indices``).
    angles : ndarray, shape (n(n − 1)/2,)
        Angle (rad) of ``R_j⁻¹ · R_i``, the gripper's rotation from pose i to pose j.
    """
    Rs = np.asarray(Ts_gripper2base, dtype=float)[:, :3, :3]
    i, j = np.triu_indices(len(Rs), 1)
    return i, j, rotation_angles(np.transpose(Rs[j], (0, 2, 1)) @ Rs[i])


def is_pure_translation(Ts_gripper2base: ArrayLike) -> bool:
    """Whether the poses differ by pure translations: every pair's orientations agree within the tolerance.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper poses (base frame); one pose counts as pure translations.

    Returns
    -------
    bool
        :func:`is_translation` of every pair's rotation (:data:`PURE_TRANSLATION_TOL_RAD`).
    """
    return bool(np.all(is_translation(pose_pair_angles(Ts_gripper2base)[2])))


__all__ = ["PURE_TRANSLATION_TOL_RAD", "is_pure_translation", "is_translation", "pose_pair_angles", "rotation_angles"]
