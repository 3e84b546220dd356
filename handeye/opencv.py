"""Everything that calls OpenCV (the only module importing ``cv2``): corners, Zhang calibration, extrinsics.

OpenCV conventions met here: ``solvePnP`` returns the board → camera pose (``T_target2cam``,
the paper's W); ``calibrateCamera`` returns ``K`` and ``(k1, k2, p1, p2, k3)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .camera import Checkerboard, PinholeCamera
from .validation import Array, check_array


class BoardNotFoundError(ValueError):
    """The checkerboard was not found in an image."""


def _cv2():
    import cv2  # imported lazily: importing handeye does no work

    return cv2


def detect_corners(image: ArrayLike, board: Checkerboard, *, name: str = "image", subpix_window: int = 5) -> Array:
    """Inner corners of `board` in `image`, shape (n, 2), sub-pixel refined, in OpenCV's order.

    The order may start at either end (the 9 × 7 board's 180° symmetry): see
    :func:`orient_corners`.

    Raises
    ------
    BoardNotFoundError
        Naming the image and the reason.
    """
    cv2 = _cv2()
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
    return corners.reshape(-1, 2).astype(np.float64)


def orient_corners(corners: ArrayLike, reference: ArrayLike) -> tuple[Array, bool]:
    """Put detected corners in the order of `reference`, undoing a 180° flip of the origin.

    Parameters
    ----------
    corners : array_like, shape (n, 2)
        Detected corners, in the detector's order.
    reference : array_like, shape (n, 2)
        Corners of the same board in a known order: the previous view of a small motion, or
        the projection of a rough prior pose.

    Returns
    -------
    corners : ndarray, shape (n, 2)
        In the reference's order.
    flipped : bool
        Whether the detector's order was reversed (its origin at the opposite corner).
    """
    c = check_array(corners, "corners", (None, 2))
    ref = check_array(reference, "reference", (len(c), 2))
    keep = np.linalg.norm(c - ref, axis=1).mean()
    flip = np.linalg.norm(c[::-1] - ref, axis=1).mean()
    return (c[::-1].copy(), True) if flip < keep else (c.copy(), False)


def calibrate_intrinsics(corner_sets: list[ArrayLike], board: Checkerboard, image_size: tuple[int, int]) -> tuple[PinholeCamera, float]:
    """Zhang calibration (``cv2.calibrateCamera``) from several views of the board.

    Returns the estimated camera (k3 fixed at 0, as is usual for a low-distortion lens) and the RMS
    reprojection error in pixels.
    """
    cv2 = _cv2()
    if len(corner_sets) < 3:
        raise ValueError(f"`corner_sets`: expected at least 3 views for Zhang calibration, got {len(corner_sets)}")
    obj = [board.corners.astype(np.float32)] * len(corner_sets)
    img = [check_array(c, f"corner_sets[{i}]", (len(board.corners), 2)).astype(np.float32) for i, c in enumerate(corner_sets)]
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, image_size, None, None, flags=cv2.CALIB_FIX_K3)
    d = tuple(float(x) for x in np.ravel(dist)[:5])
    cam = PinholeCamera(width=image_size[0], height=image_size[1], fx=float(K[0, 0]), fy=float(K[1, 1]),
                        cx=float(K[0, 2]), cy=float(K[1, 2]), dist=d)  # type: ignore[arg-type]
    return cam, float(rms)


def extrinsics_from_corners(corners: ArrayLike, board: Checkerboard, camera: PinholeCamera) -> Array:
    """The extrinsic matrix of one image, ``T_target2cam`` (the paper's W), by ``solvePnP``."""
    cv2 = _cv2()
    c = check_array(corners, "corners", (len(board.corners), 2))
    ok, rvec, tvec = cv2.solvePnP(board.corners, c, camera.K, np.array(camera.dist), flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        raise ValueError("`corners`: solvePnP found no pose for these corners")
    R, _ = cv2.Rodrigues(rvec)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = tvec.ravel()
    return T
