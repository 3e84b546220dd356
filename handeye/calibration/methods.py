"""One entry point for every hand-eye method: :func:`estimate_x`, through the registry.

The methods are those of :mod:`handeye.calibration.registry` (the built-ins are
:data:`handeye.calibration.names.METHODS`); which motions each needs is said there and decided, for
given poses, by :func:`handeye.calibration.observability.observability_report`.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from ..core.setups import EYE_IN_HAND
from ..core.validation import Array
from ..world.camera import Checkerboard, PinholeCamera
from .full_model import FullModelPriors
from .problem import Problem
from .registry import method_spec


def estimate_x(method: str, *, Ts_gripper2base: ArrayLike, Ts_target2cam: ArrayLike, corners: list[ArrayLike] | None = None,
               board: Checkerboard | None = None, camera: PinholeCamera | None = None,
               p_base_touched: ArrayLike | None = None, diagnose: bool = True, priors: FullModelPriors | None = None) -> Array:
    """X = ``T_gripper2cam`` (the paper's X; OpenCV's ``T_cam2gripper`` is its inverse) by one method, eye-in-hand.

    Parameters
    ----------
    method : str
        A registered method (:func:`~handeye.calibration.registry.method_names`; the built-ins are
        :data:`~handeye.calibration.names.METHODS`).
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Robot poses as the controller reports them (gripper → base), mm.
    Ts_target2cam : array_like, shape (n, 4, 4)
        Board → camera extrinsics of the same views (PnP), mm.
    corners : list of array_like, shape (m, 2), optional
        The measured corners of every view, px, in the order of ``board.corners``: needed by
        ``ba_translation``, ``ba_reprojection`` and ``ba_full``.
    board : Checkerboard, optional
        The board every view sees whole: needed by ``centroid`` and the bundle adjustments.
    camera : PinholeCamera, optional
        The intrinsics given to the methods that reproject.
    p_base_touched : array_like, shape (3,), optional
        The touched board origin in the base frame (the paper's bP), mm: needed by the
        translation methods.
    diagnose : bool
        OpenCV's solvers: check the data's self-consistency after solving and warn about likely
        mix-ups (:func:`~handeye.calibration.solvers.calibrate_opencv`); experiments with a known
        truth turn it off.
    priors : FullModelPriors, optional
        ``ba_full`` only (needed): the σ of every error source
        (:class:`~handeye.calibration.full_model.FullModelPriors`); it uses the touch when
        `p_base_touched` is given and ``priors.touch_sigma_mm`` is not None, and needs it on pure
        translations.  It starts from ``centroid`` on pure translations, from Park otherwise.

    Returns
    -------
    ndarray, shape (4, 4)
        ``T_gripper2cam``, mm.

    Raises
    ------
    MethodRefused
        The method declines the input: a needed input missing (the touch, the corners, the priors), or
        OpenCV failing on the data.  Its subclass :class:`DegenerateMotionError`: the poses cannot
        determine X for this method (said before solving).  The comparisons show either as refused.
    ValueError
        Unknown method, or an input malformed (a defect of the call, not a refusal).
    """
    spec = method_spec(method)
    problem = Problem(setup=EYE_IN_HAND, Ts_gripper2base=Ts_gripper2base, Ts_target2cam=Ts_target2cam,
                      image_points=corners, board=board, camera=camera,
                      p_base_touched=p_base_touched,
                      priors=priors, diagnose=diagnose)
    return spec.fit(problem, None).T_mount2cam
