"""Every target type through OpenCV: detecting a chessboard, a ChArUco board, a circle grid or AprilTags; drawing and rendering one.

This module owns :func:`detect_target` (OpenCV's detector for each type of
:class:`~handeye.vision.targets.Target`, then the checks and ordering of :mod:`handeye.vision.orientation`),
:func:`target_picture` (the printed target as an image) and :func:`render_target` (that picture seen by a
camera, for the simulated data sets), and the two poses of a single square tag (:func:`tag_pose_solutions`).  OpenCV comes from :func:`handeye.vision.opencv.cv2_module` (the
package's one ``import cv2``); the public names are re-exported by :mod:`handeye.vision.opencv`.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array, check_array
from ..world.camera import Checkerboard, PinholeCamera
from .jitter import jittered_as_env_asks
from .orientation import PLANE_MISFIT, orient_detection, plane_misfit, refine_dots
from .targets import Detection, Target, not_found


def _cv2():
    """``cv2``, from the one module that imports it (imported here on first call: no import cycle)."""
    from .opencv import cv2_module

    return cv2_module()


def _gray8(image: ArrayLike, name: str) -> np.ndarray:
    """`image` as 2-D uint8: grayscale as is, 3-channel BGR (OpenCV's order) converted; anything else refused."""
    img = np.asarray(image)
    if img.dtype != np.uint8 or not (img.ndim == 2 or (img.ndim == 3 and img.shape[2] == 3)):
        raise ValueError(f"`{name}`: expected an 8-bit grayscale (h, w) or BGR (h, w, 3) image of dtype uint8, "
                         f"got shape {img.shape} of dtype {img.dtype}")
    return img if img.ndim == 2 else _cv2().cvtColor(img, _cv2().COLOR_BGR2GRAY)


def _blob_detector(cv2, *, dark: bool, image_area: int, strict: bool):
    """``SimpleBlobDetector`` for small dots, from ~3 px across (area 8 px²) to 2 % of the image (an origin dot
    seen from close up; larger blobs are background regions, which break the grid search).

    Strict: round (circularity ≥ 0.7), convex (≥ 0.9) blobs seen at ≥ 3 thresholds — few false blobs, so
    the grid search does not get lost in text and clutter.  Otherwise tolerant of tilt (inertia ratio
    ≥ 0.05) and pixelation (circularity ≥ 0.5, convexity ≥ 0.8, 2 thresholds) for small or oblique dots.
    """
    p = cv2.SimpleBlobDetector_Params()
    p.minThreshold, p.maxThreshold, p.thresholdStep = 10, 240, 10
    p.minRepeatability, p.minDistBetweenBlobs = (3 if strict else 2), 2.0
    p.filterByColor, p.blobColor = True, 0 if dark else 255
    p.filterByArea, p.minArea, p.maxArea = True, 8.0, 0.02 * image_area
    p.filterByCircularity, p.minCircularity = True, (0.7 if strict else 0.5)
    p.filterByConvexity, p.minConvexity = True, (0.9 if strict else 0.8)
    p.filterByInertia, p.minInertiaRatio = True, (0.1 if strict else 0.05)
    return cv2.SimpleBlobDetector_create(p)


def _detect_chessboard(img: np.ndarray, target: Target, name: str) -> Detection:
    from .opencv import BoardNotFoundError, detect_corners  # the corner API (no import cycle: imported on call)

    cv2 = _cv2()
    board = Checkerboard(squares=(target.size[0] + 1, target.size[1] + 1), square_mm=target.pitch_mm)
    notes: tuple[str, ...] = ()
    try:
        uv = detect_corners(img, board, name=name)
    except BoardNotFoundError as exc:
        found, corners = cv2.findChessboardCornersSB(img, target.size, flags=cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_ACCURACY)
        if not found:
            return not_found(f"{exc}; findChessboardCornersSB finds none either")
        uv = jittered_as_env_asks(corners.reshape(-1, 2).astype(np.float64), img)
        notes = ("findChessboardCornersSB (findChessboardCorners failed)",)
    n = len(uv)
    return Detection(True, None, uv, target.object_points, np.arange(n, dtype=np.int64), notes=notes)


def _dictionary(target: Target):
    cv2 = _cv2()
    code = getattr(cv2.aruco, target.dictionary, None)
    if not isinstance(code, int):
        raise ValueError(f"`target.dictionary`: expected one of OpenCV's predefined ArUco dictionaries (e.g. 'DICT_5X5_100'), got {target.dictionary!r}")
    return cv2.aruco.getPredefinedDictionary(code)


def _charuco_board(target: Target):
    return _cv2().aruco.CharucoBoard(target.size, float(target.pitch_mm), float(target.marker_mm), _dictionary(target))


def _detect_apriltag(img: np.ndarray, target: Target) -> Detection:
    """The target's tags found by ``ArucoDetector`` (corners refined to sub-pixel), four corners each, in id order."""
    cv2 = _cv2()
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    corners, ids, _ = cv2.aruco.ArucoDetector(_dictionary(target), params).detectMarkers(img)
    seen = [] if ids is None else [int(i) for i in np.ravel(ids)]
    index = {int(t): k for k, t in enumerate(target.tag_ids)}
    mine = [(index[i], c.reshape(4, 2)) for i, c in zip(seen, corners) if i in index and seen.count(i) == 1]
    twice = sorted({i for i in seen if i in index and seen.count(i) > 1})
    ids_wanted = f"id {target.first_id}" if len(index) == 1 else f"ids {target.first_id}–{target.first_id + len(index) - 1}"
    if not mine:
        others = sorted(set(seen) - set(index))
        return not_found(f"AprilTag: no tag of {ids_wanted} of {target.dictionary} found"
                         + (f" (other ids of it seen: {others[:10]})" if others else "") + (f" (seen twice: {twice})" if twice else "")
                         + ": tag not in view, too small or blurred, or another dictionary or id")
    mine.sort(key=lambda kc: kc[0])
    k = np.concatenate([4 * t + np.arange(4) for t, _ in mine]).astype(np.int64)
    uv = jittered_as_env_asks(np.concatenate([c for _, c in mine]).astype(np.float64), img)
    notes = (f"{len(mine)} of {len(index)} tags",) + ((f"ids seen twice, left out: {twice}",) if twice else ())
    return Detection(True, None, uv, target.object_points[k], k, orientation="unique", notes=notes)


def tag_pose_solutions(image_points: ArrayLike, object_points: ArrayLike, camera: PinholeCamera, *,
                       refine: bool = True) -> tuple[list[Array], list[float]]:
    """The two poses of one square tag from its four corners (IPPE), the better first.

    ``solvePnPGeneric`` with ``SOLVEPNP_IPPE_SQUARE`` gives the two poses of a planar square that explain its
    corners (the second a flip of the tilt about the line of sight); the better one is then refined by
    Levenberg–Marquardt (``solvePnPRefineLM``; on 180 rendered views of a 48 or 100 mm tag its rotation error
    drops by up to half near fronto-parallel views).  The second is left as IPPE gives it: refined, it often
    slides into the first's minimum.  When their reprojection errors are close, the image does not tell which
    one is the tag's pose.

    Parameters
    ----------
    image_points : array_like, shape (4, 2)
        The tag's corners, pixels, in ``cv2.aruco``'s order (top-left, top-right, bottom-right, bottom-left).
    object_points : array_like, shape (4, 3)
        The same corners in the target frame, mm (:attr:`handeye.vision.targets.Target.object_points` of one
        tag: a square on z = 0, in that order).
    camera : PinholeCamera
        Intrinsics and distortion.
    refine : bool
        Refine the better solution (default); False returns both as IPPE gives them.

    Returns
    -------
    Ts_target2cam : list of ndarray, shape (4, 4)
        Target frame → camera frame, mm; the better solution first.
    rms_px : list of float
        Each solution's RMS reprojection error, pixels (the better first).

    References
    ----------
    T. Collins and A. Bartoli, "Infinitesimal plane-based pose estimation", International Journal of Computer
    Vision 109(3):252–286, 2014 (IPPE, and its two solutions for a plane).
    """
    cv2 = _cv2()
    obj = check_array(object_points, "object_points", (4, 3))
    uv = check_array(image_points, "image_points", (4, 2))
    centre = obj.mean(axis=0)
    flip = np.diag([1.0, -1.0, -1.0])  # IPPE_SQUARE's frame: y up, z out of the tag (ours: y down, z into it)
    local = (obj - centre) @ flip.T
    side = float(np.linalg.norm(local[1] - local[0]))
    if not np.allclose(local[:, :2], 0.5 * side * np.array([[-1, 1], [1, 1], [1, -1], [-1, -1]]), atol=1e-6 * side):
        raise ValueError("`object_points`: expected one tag's four corners (a square on z = 0, top-left, top-right, "
                         f"bottom-right, bottom-left), got {obj.tolist()}")
    dist, criteria = np.array(camera.dist), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-15)
    _, rvecs, tvecs, _ = cv2.solvePnPGeneric(local, uv, camera.K, dist, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    T_target2local = np.eye(4)
    T_target2local[:3, :3], T_target2local[:3, 3] = flip, -flip @ centre
    out = []
    for r, t in zip(rvecs, tvecs):
        proj, _ = cv2.projectPoints(local, r, t, camera.K, dist)
        out.append([float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - uv) ** 2, axis=1)))), r, t])
    out.sort(key=lambda e: e[0])
    if refine:
        out[0][1], out[0][2] = cv2.solvePnPRefineLM(local, uv, camera.K, dist, out[0][1], out[0][2], criteria=criteria)
        proj, _ = cv2.projectPoints(local, out[0][1], out[0][2], camera.K, dist)
        out[0][0] = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - uv) ** 2, axis=1))))
    Ts = []
    for _, r, t in out:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = cv2.Rodrigues(r)[0], t.ravel()
        Ts.append(T @ T_target2local)
    return Ts, [e for e, _, _ in out]


def _detect_charuco(img: np.ndarray, target: Target, *, min_corners: int = 4) -> Detection:
    cv2 = _cv2()
    board = _charuco_board(target)
    corners, ids, marker_corners, marker_ids = cv2.aruco.CharucoDetector(board).detectBoard(img)
    n_markers = 0 if marker_ids is None else len(marker_ids)
    if corners is None or ids is None or len(ids) < min_corners:
        got = 0 if ids is None else len(ids)
        return not_found(f"ChArUco: {got} corner(s) interpolated from {n_markers} marker(s) of {target.dictionary}; "
                         f"at least {min_corners} needed (board not in view, wrong dictionary or size)")
    obj, uv = board.matchImagePoints(corners, ids)
    ids = np.asarray(ids, dtype=np.int64).ravel()
    obj, uv = obj.reshape(-1, 3).astype(np.float64), jittered_as_env_asks(uv.reshape(-1, 2).astype(np.float64), img)
    centred = obj[:, :2] - obj[:, :2].mean(axis=0)
    if np.linalg.svd(centred, compute_uv=False)[-1] < 1e-6 * target.pitch_mm:
        return not_found(f"ChArUco: the {len(ids)} corners seen are collinear (no pose from a line)")
    return Detection(True, None, uv, obj, ids, orientation="unique",
                        notes=(f"{len(ids)} of {len(target.object_points)} corners from {n_markers} markers",))


def _detect_circles(img: np.ndarray, target: Target) -> Detection:
    cv2 = _cv2()
    grid = cv2.CALIB_CB_SYMMETRIC_GRID if target.type == "circles" else cv2.CALIB_CB_ASYMMETRIC_GRID
    tried = []
    for dark, strict, clustering in itertools.product((True, False), (True, False), (False, True)):
        detector = _blob_detector(cv2, dark=dark, image_area=img.size, strict=strict)
        flags = grid | (cv2.CALIB_CB_CLUSTERING if clustering else 0)
        found, centres = cv2.findCirclesGrid(img, target.size, flags=flags, blobDetector=detector)
        how = f"{'dark' if dark else 'light'} dots, {'strict' if strict else 'tolerant'} blobs{', clustering' if clustering else ''}"
        tried.append(how)
        if not found:
            continue
        uv, sizes = refine_dots(img, centres.reshape(-1, 2).astype(np.float64), dark=dark)
        uv = jittered_as_env_asks(uv, img)
        det = Detection(True, None, uv, target.object_points, np.arange(len(uv), dtype=np.int64), notes=(how,), sizes_px=sizes)
        misfit = plane_misfit(det)
        if misfit <= PLANE_MISFIT:
            return det
        tried[-1] += f" (a wrong assignment: a homography misses a dot by {misfit:.1f} spacings)"
    return not_found(f"no {target.size[0]} × {target.size[1]} {target.type.replace('_', ' ')} grid found "
                     f"(tried {'; '.join(tried)}): grid partly outside the image, dots too small or blurred, or another size")


def detect_target(image: ArrayLike, target: Target, *, name: str = "image") -> Detection:
    """The target in one image: a :class:`handeye.vision.targets.Detection`, found or not (with the reason).

    Chessboard: ``findChessboardCorners`` and ``cornerSubPix`` (:func:`handeye.vision.opencv.detect_corners`),
    else ``findChessboardCornersSB`` (Duda & Frese 2018).  ChArUco: ``CharucoDetector.detectBoard`` and ``matchImagePoints`` (the
    corners seen, with their ids).  Circle grids: ``findCirclesGrid`` with a blob detector for small dots
    (dark dots first, then light; strict blob filters first, then tolerant; without clustering, then with),
    each dot's centre then taken from its own pixels (:func:`handeye.vision.orientation.refine_dots`), and an
    assignment that does not fit a plane refused.  AprilTag: ``ArucoDetector.detectMarkers`` with the tag
    dictionary and sub-pixel corners; the target's own ids kept (at least one tag), four corners each.  The ordering is then fixed as far
    as the image allows (:func:`handeye.vision.orientation.orient_detection`).

    Parameters
    ----------
    image : array_like, shape (h, w) or (h, w, 3), uint8
        Grayscale or BGR image.
    target : handeye.vision.targets.Target
        What to look for.
    name : str
        How messages name the image (a file name).

    Returns
    -------
    Detection
        Found: image points (pixels), object points (target frame, mm), ids and orientation; not found:
        the reason.

    Raises
    ------
    ValueError
        Only for a malformed image or target; a target not found is a Detection with ``found=False``.

    References
    ----------
    A. Duda and U. Frese, "Accurate detection and localization of checkerboard corners for calibration",
    British Machine Vision Conference (BMVC), 2018 (``findChessboardCornersSB``).  S. Garrido-Jurado,
    R. Muñoz-Salinas, F. J. Madrid-Cuevas and M. J. Marín-Jiménez, "Automatic generation and detection of
    highly reliable fiducial markers under occlusion", Pattern Recognition 47(6):2280–2292, 2014 (ArUco).
    """
    if not isinstance(target, Target):
        raise ValueError(f"`target`: expected a handeye.vision.targets.Target, got {type(target).__name__}")
    img = _gray8(image, name)
    lo, hi = int(img.min()), int(img.max())
    if hi - lo < 20:
        return not_found(f"{name}: the image has almost no contrast (gray levels {lo}–{hi})")
    if target.type == "chessboard":
        det = _detect_chessboard(img, target, name)
    elif target.type == "charuco":
        det = _detect_charuco(img, target)
    elif target.type == "apriltag":
        det = _detect_apriltag(img, target)
    else:
        det = _detect_circles(img, target)
    return orient_detection(det, target, img)


def target_picture(target: Target, *, px_per_mm: float = 8.0, margin_mm: float | None = None, dot_mm: float | None = None,
                   origin_dot: bool = False) -> tuple[np.ndarray, Array]:
    """The printed target as an 8-bit image, and the map from target mm to its pixels.

    Pixel centres are at integer coordinates.  Chessboard: squares drawn on a white margin, the square
    at the origin dark (as :class:`~handeye.world.camera.Checkerboard`).  ChArUco:
    ``CharucoBoard.generateImage``.  AprilTag: ``generateImageMarker`` (one-bit black border) per tag, a tag a
    whole number of pixels per bit, each placed to the nearest pixel (a grid whose pitch is not a whole number
    of pixels is drawn up to half a pixel off).  Circle grids: black dots drawn with ``cv2.circle`` (anti-aliased,
    sub-pixel centres) on white.

    Parameters
    ----------
    target : Target
    px_per_mm : float
        Resolution; rounded so that a square (or the pitch) is a whole number of pixels.
    margin_mm : float, optional
        White margin around the pattern, mm; default one pitch.
    dot_mm : float, optional
        Circle grids: a dot's diameter, mm; default half the pitch (0.7·pitch for an asymmetric grid).
    origin_dot : bool
        Circle grids: dot 0 twice as large (ROS-Industrial's modified circle grid).

    Returns
    -------
    picture : ndarray, shape (h, w), uint8
    A : ndarray, shape (3, 3)
        Target plane (x, y in mm) → picture pixels: ``uv ~ A @ (x, y, 1)``.
    """
    cv2 = _cv2()
    p = target.pitch_mm
    m = p if margin_mm is None else float(margin_mm)
    if target.type == "apriltag":
        dictionary, s = _dictionary(target), float(target.marker_mm)
        bits = dictionary.markerSize + 2
        side = bits * max(1, round(px_per_mm * s / bits))  # a whole number of pixels per bit
        k, mp = side / s, round(side / s * m)
        cols, rows = target.size
        w, h = (round(k * p * (n - 1)) + side + 2 * mp for n in (cols, rows))
        img = np.full((h, w), 255, np.uint8)
        for n, tag in enumerate(target.tag_ids):
            x, y = (mp + round(k * p * c) for c in (n % cols, n // cols))
            img[y: y + side, x: x + side] = cv2.aruco.generateImageMarker(dictionary, int(tag), side, borderBits=1)
        c0 = mp - 0.5 + side / 2  # pixel coordinate of the first tag's centre, the target origin
        return img, np.array([[k, 0.0, c0], [0.0, k, c0], [0.0, 0.0, 1.0]])
    k = round(px_per_mm * p) / p  # a whole number of pixels per square / pitch: edges on pixel boundaries
    if target.type in ("chessboard", "charuco"):
        cols, rows = (target.size[0] + 1, target.size[1] + 1) if target.type == "chessboard" else target.size
        sq, mp = round(k * p), round(k * m)
        w, h = cols * sq + 2 * mp, rows * sq + 2 * mp
        x0 = mp - 0.5 + (sq if target.type == "chessboard" else 0)  # pixel coordinate of target x = 0
        if target.type == "charuco":
            img = _charuco_board(target).generateImage((w, h), marginSize=mp, borderBits=1)
        else:
            b, a = np.mgrid[0:rows, 0:cols]
            squares = np.where((a + b) % 2 == 0, 0, 255).astype(np.uint8)
            img = np.full((h, w), 255, np.uint8)
            img[mp: mp + rows * sq, mp: mp + cols * sq] = np.repeat(np.repeat(squares, sq, axis=0), sq, axis=1)
        A = np.array([[k, 0.0, x0], [0.0, k, x0], [0.0, 0.0, 1.0]])
        return img, A
    P = target.object_points[:, :2]
    d = (0.5 if target.type == "circles" else 0.7) * p if dot_mm is None else float(dot_mm)
    extent = P.max(axis=0) + 2 * m
    w, h = (np.ceil(extent * k)).astype(int)
    A = np.array([[k, 0.0, m * k - 0.5], [0.0, k, m * k - 0.5], [0.0, 0.0, 1.0]])
    img = np.full((h, w), 255, np.uint8)
    shift = 8
    for n, (u, v) in enumerate(P * k + m * k - 0.5):
        r = (d if not (origin_dot and n == 0) else 2 * d) * k / 2
        cv2.circle(img, (round(u * 2**shift), round(v * 2**shift)), round(r * 2**shift), 0, -1, cv2.LINE_AA, shift)
    return img, A


def render_target(picture: np.ndarray, A_target2picture: ArrayLike, camera: PinholeCamera, T_target2cam: ArrayLike, *,
                  supersample: int = 4, background: int = 110) -> np.ndarray:
    """The picture of a target (:func:`target_picture`) seen by a distortion-free camera, 8-bit gray.

    ``warpPerspective`` with the plane → image homography ``K [r1 r2 t]`` into an image `supersample`
    times finer (pixel centres kept: ``u_fine = s·u + (s − 1)/2``), then averaged down (``INTER_AREA``).

    Parameters
    ----------
    picture : ndarray, shape (h, w), uint8
        From :func:`target_picture`.
    A_target2picture : array_like, shape (3, 3)
        Target plane (mm) → picture pixels, from :func:`target_picture`.
    camera : PinholeCamera
        Intrinsics and image size; no distortion (a homography cannot bend lines).
    T_target2cam : array_like, shape (4, 4)
        Target frame → camera frame, mm.
    supersample : int
        Rendering resolution per image pixel and axis.
    background : int
        Gray level (0–255) outside the picture.

    Returns
    -------
    ndarray, shape (camera.height, camera.width), uint8
    """
    cv2 = _cv2()
    if any(camera.dist):
        raise ValueError(f"`camera`: expected no distortion (a homography cannot bend lines), got dist = {camera.dist}")
    T = check_array(T_target2cam, "T_target2cam", (4, 4))
    A = check_array(A_target2picture, "A_target2picture", (3, 3))
    s = int(supersample)
    S = np.array([[s, 0.0, (s - 1) / 2], [0.0, s, (s - 1) / 2], [0.0, 0.0, 1.0]])
    H = S @ camera.K @ T[:3, [0, 1, 3]] @ np.linalg.inv(A)
    fine = cv2.warpPerspective(picture, H, (camera.width * s, camera.height * s), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=int(background))
    return cv2.resize(fine, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
