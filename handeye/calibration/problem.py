"""What every hand-eye method reads and returns: a :class:`Problem` in, a :class:`Fit` out.

One :class:`Problem` carries a calibration's data in both setups: the :class:`~handeye.core.setups.Setup`,
the robot poses and the target's poses in the camera, and whatever else a method may need (each view's
image and object points, the board, the intrinsics, the touched origin, the full model's priors).  A
method of :mod:`handeye.calibration.registry` answers with a :class:`Fit`: the camera in its mount frame,
and the target in its holder frame where the method estimates it.  :func:`target_points_for` puts every
view's points in one order, as the translation estimators read them; :func:`board_from_views` is the
target's pose averaged over the views under a given answer (the pose a method that does not estimate it
is given).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.setups import Setup
from ..core.transforms import mean_transform
from ..core.validation import Array, DegenerateMotionError
from ..world.camera import PinholeCamera


@dataclass(frozen=True)
class Problem:
    """The data of one calibration, as every method of the registry reads it.

    The pose stacks are kept as given: each method validates what it reads once, at its own entry
    (:func:`~handeye.calibration.solvers.check_pose_pairs` and its like), so that a refusal names the
    user's argument and every entry point gives the same verdict (tests/calibration/test_refusals.py).

    Attributes
    ----------
    setup : Setup
        Eye-in-hand or eye-to-hand (:func:`~handeye.core.setups.setup_named`).
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The robot poses the controller reports, gripper → base, mm.
    Ts_target2cam : ndarray, shape (n, 4, 4)
        The target's pose in the camera at each view (PnP), target → camera, mm.
    image_points : sequence of ndarray, shapes (m_i, 2), optional
        Each view's detected points, px: in the order of ``board.corners`` when `board` is given,
        else in the order of that view's `object_points`.
    object_points : sequence of ndarray, shapes (m_i, 3), optional
        Each view's target points (target frame, mm), for targets seen in part; None when every view
        sees all of `board`.
    board : object, optional
        A target every view sees whole: ``corners`` (m, 3), mm, and ``centroid`` (3,), mm — a
        :class:`~handeye.world.camera.Checkerboard` in the simulations, a :class:`TargetPoints`.
    camera : PinholeCamera, optional
        The intrinsics given to the methods that reproject.
    p_base_touched : ndarray, shape (3,), optional
        The touched target origin in the base frame (the paper's bP), mm.
    priors : FullModelPriors, optional
        The full model's σ of every error source (``ba_full``).
    robust_scale_px : float, optional
        None: the simulations' protocol — least squares, a bundle adjustment started from the first
        view's target pose.  A scale (px): the calibrate pipeline's protocol for real views, any of which
        may be bad — the reprojection bundle adjustment's soft-L1 loss beyond this scale, the bundle
        adjustments started from the target pose averaged over the views (no one view sets it) after
        the observability report of the carriers.
    diagnose : bool
        OpenCV's solvers: check the lists' self-consistency after solving and warn about likely mix-ups
        (:func:`~handeye.calibration.solvers.calibrate_opencv`); off where the inputs are known right.
    view_names : tuple of str, optional
        A name per view, for the messages (the image file, in ``calibrate``).
    """

    setup: Setup
    Ts_gripper2base: Array
    Ts_target2cam: Array
    image_points: Sequence[Array] | None = None
    object_points: Sequence[Array] | None = None
    board: Any = None
    camera: PinholeCamera | None = None
    p_base_touched: Array | None = None
    priors: Any = None
    robust_scale_px: float | None = None
    diagnose: bool = False
    view_names: tuple[str, ...] | None = None

    @property
    def n_views(self) -> int:
        """The number of views."""
        return len(self.Ts_gripper2base)

    def subset(self, indices: Sequence[int]) -> Problem:
        """The same problem restricted to the views `indices` (in that order), e.g. all but one for cross-validation.

        Parameters
        ----------
        indices : sequence of int
            Views to keep.

        Returns
        -------
        Problem
            The per-view fields cut to `indices`; the rest shared.
        """
        keep = [int(i) for i in indices]
        cut = lambda xs: None if xs is None else tuple(xs[i] for i in keep)  # noqa: E731
        return replace(self, Ts_gripper2base=np.asarray(self.Ts_gripper2base)[keep], Ts_target2cam=np.asarray(self.Ts_target2cam)[keep],
                       image_points=cut(self.image_points), object_points=cut(self.object_points), view_names=cut(self.view_names))

    def points_per_view(self) -> tuple[Sequence[Array], Sequence[Array]] | None:
        """Each view's image points (m_i, 2), px, and target points (m_i, 3), mm; None if a method would lack them.

        Returns
        -------
        tuple of (sequence of ndarray, sequence of ndarray), or None
            ``(image_points, object_points)``: the object points of every view are ``board.corners`` when
            the problem has a board and no `object_points`.  None without `image_points` or `camera`, or
            with neither `object_points` nor `board`.
        """
        if self.image_points is None or self.camera is None or (self.object_points is None and self.board is None):
            return None
        objects = self.object_points if self.object_points is not None else [self.board.corners] * len(self.image_points)
        return self.image_points, objects


@dataclass(frozen=True)
class Fit:
    """A method's answer on a :class:`Problem`.

    Both directions of the hand-eye transform are kept as the method made them (the one it solved for
    and its inverse), so that neither is the inverse of an inverse.

    Attributes
    ----------
    T_cam2mount : ndarray, shape (4, 4)
        Camera → the frame the camera is mounted in: ``T_cam2gripper`` eye-in-hand (OpenCV's result), ``T_cam2base``
        eye-to-hand, mm.
    T_mount2cam : ndarray, shape (4, 4)
        Its inverse: the paper's X, ``T_gripper2cam``, eye-in-hand; ``T_base2cam`` eye-to-hand.
    T_target2holder : ndarray, shape (4, 4), optional
        The target in the frame that holds it (``T_target2base`` eye-in-hand, ``T_target2gripper`` eye-to-hand),
        where the method estimates it (the bundle adjustments); None otherwise.
    detail : object, optional
        What else the method returns: ``ba_full``'s :class:`~handeye.calibration.full_model.FullModelFit`.
    """

    T_cam2mount: Array
    T_mount2cam: Array
    T_target2holder: Array | None = None
    detail: Any = None


@dataclass(frozen=True)
class TargetPoints:
    """A target's points in one fixed order, in the shape the paper's translation estimators read a board.

    :func:`handeye.calibration.estimators.calibrate_translation_design` reads two attributes of its ``board``
    (a :class:`~handeye.world.camera.Checkerboard` in the simulations): ``corners``, the points every
    view's ``corners`` list in that order, and ``centroid``, their mean (the ``centroid`` estimator's
    point).  A real data set's target may be a circle grid, and each view's points come in the order its
    symmetry resolution left them: :func:`target_points_for` puts every view in this one order first.

    Attributes
    ----------
    corners : ndarray, shape (m, 3)
        Target points in the target frame, mm.
    """

    corners: Array

    @property
    def centroid(self) -> Array:
        """Mean of the points, target frame, shape (3,), mm."""
        return self.corners.mean(axis=0)


def target_points_for(problem: Problem) -> tuple[TargetPoints, list[Array]]:
    """The target's points in the first view's order, and every view's image points in that order.

    Parameters
    ----------
    problem : Problem
        With `image_points` and `object_points`.

    Returns
    -------
    target : TargetPoints
        The first view's target points, mm.
    image_points : list of ndarray, shape (m, 2)
        Every view's image points, px, reordered to `target`'s order.

    Raises
    ------
    DegenerateMotionError
        A view does not see the same points as the first (the translation estimators need every point in
        every view).
    """
    names = problem.view_names or tuple(f"#{k}" for k in range(problem.n_views))
    ref = np.asarray(problem.object_points[0], dtype=float)
    key = {tuple(np.round(p, 6)): k for k, p in enumerate(ref)}
    image_points = []
    for name, uv_view, obj in zip(names, problem.image_points, problem.object_points):
        order = [key.get(tuple(np.round(p, 6)), -1) for p in np.asarray(obj, dtype=float)]
        if len(order) != len(ref) or sorted(order) != list(range(len(ref))):
            raise DegenerateMotionError(f"view {name}: sees {len(order)} target points, not the {len(ref)} of view {names[0]}: "
                                        "the paper's protocol needs every point in every view")
        uv = np.empty((len(ref), 2))
        uv[order] = uv_view
        image_points.append(uv)
    return TargetPoints(ref), image_points


def board_from_views(problem: Problem, T_cam2mount: ArrayLike) -> Array:
    """The target in its holder frame under `T_cam2mount`, averaged over the views.

    Parameters
    ----------
    problem : Problem
        The views.
    T_cam2mount : array_like, shape (4, 4)
        Camera → mount frame, mm.

    Returns
    -------
    ndarray, shape (4, 4)
        ``T_target2holder``: the mean translation and scipy's mean rotation (chordal L2) of the views'
        ``T_mount2holder_i · T_cam2mount · T_target2cam_i``.
    """
    return mean_transform(problem.setup.targets_in_holder(Ts_gripper2base=problem.Ts_gripper2base, T_cam2mount=T_cam2mount,
                                                          Ts_target2cam=problem.Ts_target2cam))


__all__ = ["Fit", "Problem", "TargetPoints", "board_from_views", "target_points_for"]
