"""The one module that imports ``cv2``: corners, Zhang calibration, poses, image files — and the way in.

OpenCV conventions met here: ``solvePnP`` returns the target → camera pose (``T_target2cam``, the paper's
W); ``calibrateCamera`` returns ``K`` and ``(k1, k2, p1, p2, k3)``.  This module owns the import
(:func:`cv2_module`, imported on first use: importing handeye does no work), the chessboard corners of the
paper's board (:func:`detect_corners`), Zhang calibration, PnP, reprojection, reading and writing images,
and OpenCV's settings.  Two sibling modules take OpenCV from :func:`cv2_module` and are re-exported here, so
that ``opencv.<name>`` reaches every OpenCV call: :mod:`handeye.vision.opencv_targets` (detecting every
target type, drawing and rendering targets) and :mod:`handeye.vision.opencv_handeye` (OpenCV's hand-eye
solvers, raw).  The emulated jitter of another machine (:mod:`handeye.vision.jitter`) and the corner
orders (:mod:`handeye.vision.orientation`) are pure numpy and re-exported here under their old names.
"""

from __future__ import annotations

import os

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array, check_array
from ..world.camera import Checkerboard, PinholeCamera
from .jitter import JITTER_ENV, JITTER_SEED_ENV, jitter_from_env, jittered_as_env_asks, jittered_points  # noqa: F401
from .opencv_handeye import HAND_EYE_METHODS, ROBOT_WORLD_METHODS, hand_eye_raw, robot_world_raw  # noqa: F401
from .opencv_targets import detect_target, render_target, tag_pose_solutions, target_picture  # noqa: F401
from .orientation import CORNER_ORDERS, orient_corners, reorder_corners  # noqa: F401


class BoardNotFoundError(ValueError):
    """The checkerboard was not found in an image."""


def cv2_module():
    """OpenCV's ``cv2`` module, imported on first use: the package's one ``import cv2``.

    Returns
    -------
    module
        ``cv2``, for this module and its two siblings (:mod:`~handeye.vision.opencv_targets`,
        :mod:`~handeye.vision.opencv_handeye`).
    """
    import cv2  # imported lazily: importing handeye does no work

    return cv2


#: The old private name of :func:`cv2_module` (tests and notebooks read OpenCV's flag values through it).
_cv2 = cv2_module


def detect_corners(image: ArrayLike, board: Checkerboard, *, name: str = "image", subpix_window: int = 7) -> Array:
    """Inner corners of `board` in `image`, sub-pixel refined, in OpenCV's order.

    ``findChessboardCorners`` (adaptive threshold, normalised image), then ``cornerSubPix`` (to 1e-4 px or
    50 iterations).  The order may start at either end (the 9 × 7 board's 180° symmetry): see
    :func:`~handeye.vision.orientation.orient_corners`.

    Parameters
    ----------
    image : array_like, shape (h, w), uint8
        An 8-bit grayscale image.
    board : Checkerboard
        The board whose ``board.inner`` corners are sought.
    name : str
        How messages name the image (a file name).
    subpix_window : int
        Half-size in pixels of ``cornerSubPix``'s search window (a window of ``2·w + 1`` pixels).

    Returns
    -------
    ndarray, shape (n, 2)
        Pixel coordinates ``(u, v)`` of the ``n = nx·ny`` inner corners, rows of ``nx``.

    Raises
    ------
    BoardNotFoundError
        Naming the image and the reason (no contrast, or no pattern found).
    """
    cv2 = cv2_module()
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise ValueError(f"`{name}`: expected an 8-bit grayscale image (2-D uint8), got {img.ndim}-D {img.dtype}")
    if int(img.max()) - int(img.min()) < 20:
        raise BoardNotFoundError(f"{name}: board not found: the image has almost no contrast (gray levels {img.min()}–{img.max()})")
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(img, board.inner, flags=flags)
    if not found:
        raise BoardNotFoundError(
            f"{name}: board not found: OpenCV finds no {board.inner[0]} × {board.inner[1]} inner-corner pattern "
            "(board partly outside the image, too blurred, or too small)")
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    corners = cv2.cornerSubPix(img, corners, (subpix_window, subpix_window), (-1, -1), criteria)
    return jittered_as_env_asks(corners.reshape(-1, 2).astype(np.float64), img)


def calibrate_intrinsics(corner_sets: list[ArrayLike], board: Checkerboard, image_size: tuple[int, int]) -> tuple[PinholeCamera, float]:
    """Zhang calibration (``cv2.calibrateCamera``) from several views of the board.

    :func:`intrinsics_from_points` with the board's corners as the object points of every view.

    Parameters
    ----------
    corner_sets : list of array_like, each shape (n, 2)
        Detected corners of each view (pixels), in the order of ``board.corners``; at least 3 views.
    board : Checkerboard
        The board; its corners, shape (n, 3), mm in the target frame, are the object points.
    image_size : (int, int)
        ``(width, height)`` of the images, pixels.

    Returns
    -------
    camera : PinholeCamera
        The estimated camera (k3 fixed at 0, as is usual for a low-distortion lens).
    rms : float
        RMS reprojection error over every corner, pixels.

    References
    ----------
    Z. Zhang, "A flexible new technique for camera calibration", IEEE Trans. Pattern Analysis and Machine
    Intelligence 22(11):1330–1334, 2000.
    """
    camera, rms, _ = intrinsics_from_points(corner_sets, [board.corners] * len(corner_sets), image_size, names="corner_sets")
    return camera, rms


def intrinsics_from_points(image_points: list[ArrayLike], object_points: list[ArrayLike], image_size: tuple[int, int], *,
                           names: str = "image_points") -> tuple[PinholeCamera, float, list[float]]:
    """Zhang calibration from several views of any planar target.

    ``cv2.calibrateCamera`` with k3 fixed at 0 (a five-coefficient model rarely needs it with a
    low-distortion lens, and it is the first term to over-fit with few views).

    Parameters
    ----------
    image_points : list of array_like, each shape (n_i, 2)
        Per view, the detected points in pixels; at least 3 views.
    object_points : list of array_like, each shape (n_i, 3)
        Per view, the same points in the target frame, mm (z = 0).
    image_size : (int, int)
        ``(width, height)`` of the images, pixels.
    names : str
        How messages name `image_points` (:func:`calibrate_intrinsics` says ``corner_sets``).

    Returns
    -------
    camera : PinholeCamera
        The estimated intrinsics and distortion ``(k1, k2, p1, p2, 0)`` for images of `image_size`.
    rms : float
        OpenCV's RMS reprojection error over every point, pixels.
    per_view : list of float
        RMS reprojection error of each view, pixels.

    References
    ----------
    Z. Zhang, "A flexible new technique for camera calibration", IEEE Trans. Pattern Analysis and Machine
    Intelligence 22(11):1330–1334, 2000.
    """
    cv2 = cv2_module()
    if len(image_points) < 3 or len(object_points) != len(image_points):
        raise ValueError(f"`{names}`: expected at least 3 views (one set of object points each) for Zhang calibration, "
                         f"got {len(image_points)} image and {len(object_points)} object point sets")
    obj = [check_array(o, f"object_points[{i}]", (None, 3)).astype(np.float32) for i, o in enumerate(object_points)]
    img = [check_array(c, f"{names}[{i}]", (len(o), 2)).astype(np.float32) for i, (c, o) in enumerate(zip(image_points, obj))]
    rms, K, dist, rvecs, tvecs = cv2.calibrateCamera(obj, img, tuple(int(x) for x in image_size), None, None, flags=cv2.CALIB_FIX_K3)
    per_view = []
    for o, c, r, t in zip(obj, img, rvecs, tvecs):
        proj, _ = cv2.projectPoints(o, r, t, K, dist)
        per_view.append(float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - c) ** 2, axis=1)))))
    d = tuple(float(x) for x in np.ravel(dist)[:5])
    cam = PinholeCamera(width=int(image_size[0]), height=int(image_size[1]), fx=float(K[0, 0]), fy=float(K[1, 1]),
                        cx=float(K[0, 2]), cy=float(K[1, 2]), dist=d)  # type: ignore[arg-type]
    return cam, float(rms), per_view


def extrinsics_from_corners(corners: ArrayLike, board: Checkerboard, camera: PinholeCamera) -> Array:
    """The extrinsic matrix of one image, ``T_target2cam`` (the paper's W), from the board's corners.

    :func:`extrinsics_from_points` with the board's corners as the object points.

    Parameters
    ----------
    corners : array_like, shape (n, 2)
        Detected corners in pixels, in the order of ``board.corners``.
    board : Checkerboard
        The board; its corners, shape (n, 3), mm in the target frame.
    camera : PinholeCamera
        The camera that took the image.

    Returns
    -------
    ndarray, shape (4, 4)
        The board's pose in the camera frame (mm), as :func:`extrinsics_from_points` computes it.
    """
    c = check_array(corners, "corners", (len(board.corners), 2))
    return extrinsics_from_points(c, board.corners, camera)


def extrinsics_from_points(image_points: ArrayLike, object_points: ArrayLike, camera: PinholeCamera) -> Array:
    """``T_target2cam`` from any planar correspondences (target frame, z = 0): IPPE, then LM refinement.

    ``solvePnP`` with IPPE (the closed-form solution for a planar target), then Levenberg–Marquardt
    refinement of the reprojection error to convergence (``solvePnPRefineLM``, 100 iterations or a step
    below 1e-15), so that exact points give the exact pose (to ~1e-9) and noisy ones the least-squares
    pose.  Works for a subset of a target's points (ChArUco) or any target's layout.

    Parameters
    ----------
    image_points : array_like, shape (n, 2)
        Detected points, pixels; n ≥ 4.
    object_points : array_like, shape (n, 3)
        The same points in the target frame, mm, on the plane z = 0.
    camera : PinholeCamera
        Intrinsics and distortion.

    Returns
    -------
    ndarray, shape (4, 4)
        ``T_target2cam``: target frame → camera frame, mm.

    References
    ----------
    T. Collins and A. Bartoli, "Infinitesimal plane-based pose estimation", International Journal of Computer
    Vision 109(3):252–286, 2014 (IPPE).  K. Levenberg, Quarterly of Applied Mathematics 2(2):164–168, 1944;
    D. W. Marquardt, SIAM Journal on Applied Mathematics 11(2):431–441, 1963 (the refinement).
    """
    cv2 = cv2_module()
    obj = check_array(object_points, "object_points", (None, 3))
    uv = check_array(image_points, "image_points", (len(obj), 2))
    if len(obj) < 4:
        raise ValueError(f"`object_points`: expected at least 4 points for a planar pose, got {len(obj)}")
    if np.any(np.abs(obj[:, 2]) > 1e-9):
        raise ValueError(f"`object_points`: expected points on the target plane z = 0, got |z| up to {np.abs(obj[:, 2]).max():g} mm")
    dist = np.array(camera.dist)
    ok, rvec, tvec = cv2.solvePnP(obj, uv, camera.K, dist, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise ValueError("`image_points`: solvePnP found no pose for these points")
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-15)
    rvec, tvec = cv2.solvePnPRefineLM(obj, uv, camera.K, dist, rvec, tvec, criteria=criteria)
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(rvec)[0]
    T[:3, 3] = tvec.ravel()
    return T


def reprojection_rms(image_points: ArrayLike, object_points: ArrayLike, camera: PinholeCamera, T_target2cam: ArrayLike) -> float:
    """RMS distance between `image_points` and the projections of `object_points` (``projectPoints``).

    Parameters
    ----------
    image_points : array_like, shape (n, 2)
        Detected points, pixels.
    object_points : array_like, shape (n, 3)
        The same points in the target frame, mm.
    camera : PinholeCamera
        Intrinsics and distortion.
    T_target2cam : array_like, shape (4, 4)
        Target frame → camera frame, mm.

    Returns
    -------
    float
        ``sqrt(mean ‖uv − project(T · X)‖²)``, pixels.
    """
    cv2 = cv2_module()
    obj = check_array(object_points, "object_points", (None, 3))
    uv = check_array(image_points, "image_points", (len(obj), 2))
    T = check_array(T_target2cam, "T_target2cam", (4, 4))
    proj, _ = cv2.projectPoints(obj, cv2.Rodrigues(T[:3, :3])[0], T[:3, 3], camera.K, np.array(camera.dist))
    return float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - uv) ** 2, axis=1))))


class UnreadableImage(ValueError):
    """An image file OpenCV cannot decode (missing, empty, truncated or not an image)."""


def read_gray(path: str | os.PathLike) -> np.ndarray:
    """An image file as 8-bit grayscale (``cv2.imread`` with ``IMREAD_GRAYSCALE``).

    Parameters
    ----------
    path : str or path-like
        The image file (any format OpenCV reads: PNG, JPEG, BMP, TIFF, …).

    Returns
    -------
    ndarray, shape (h, w), uint8

    Raises
    ------
    UnreadableImage
        A ``ValueError`` naming the path, if it is missing or not an image.
    """
    cv2 = cv2_module()
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise UnreadableImage(f"`path`: expected a readable image file, got {path} (missing or not an image)")
    return img


def write_image(path: str | os.PathLike, image: ArrayLike) -> None:
    """Write an 8-bit grayscale image (``cv2.imwrite``; the format from the suffix, PNG for ``.png``).

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.
    image : array_like, shape (h, w), uint8
        Anything else is refused.
    """
    cv2 = cv2_module()
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise ValueError(f"`image`: expected a 2-D uint8 image, got {img.ndim}-D {img.dtype}")
    if not cv2.imwrite(str(path), img):
        raise ValueError(f"`path`: could not write an image to {path}")


def set_threads(n: int) -> None:
    """Limit OpenCV's worker threads (benchmarks on one core).

    Parameters
    ----------
    n : int
        Threads OpenCV may use (``cv2.setNumThreads``: 0 runs OpenCV's parallel loops sequentially).
    """
    cv2_module().setNumThreads(int(n))


def opencv_version() -> str:
    """The installed OpenCV's version, e.g. ``"4.10.0"`` (reports and benchmarks record it).

    Returns
    -------
    str
        ``cv2.__version__``.
    """
    return cv2_module().__version__
