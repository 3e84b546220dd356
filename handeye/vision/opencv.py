"""Everything that calls OpenCV (the only module importing ``cv2``): corners, Zhang calibration, extrinsics.

OpenCV conventions met here: ``solvePnP`` returns the board → camera pose (``T_target2cam``,
the paper's W); ``calibrateCamera`` returns ``K`` and ``(k1, k2, p1, p2, k3)``.

Another machine, emulated: with ``HANDEYE_EMULATE_CORNER_JITTER_PX=1e-5`` in the environment, every point
array a detector returns (:func:`detect_corners`, and :func:`detect_target` for chessboards, ChArUco
boards and circle grids) is moved by that many pixels in a seeded random direction per point
(``HANDEYE_EMULATE_CORNER_JITTER_SEED``, 0 by default) — the size of the differences between two CPUs'
renderings and sub-pixel refinements.  Off by default; docs/reproducibility.md says what it is for.
"""

from __future__ import annotations

import itertools
import os
import zlib

import numpy as np
from numpy.typing import ArrayLike

from ..world.camera import Checkerboard, PinholeCamera
from ..core.validation import Array, check_array


class BoardNotFoundError(ValueError):
    """The checkerboard was not found in an image."""


def _cv2():
    import cv2  # imported lazily: importing handeye does no work

    return cv2


# ---------------------------------------------------------------- emulating another machine
#: Environment variable: move every point a detector returns by this many pixels (a random direction per point),
#: to emulate another CPU, whose last-bit differences in rendering and sub-pixel refinement move corners by
#: ~1e-5 px.  Unset, empty or 0: off (the default).  Read at every detection, never at import.
JITTER_ENV = "HANDEYE_EMULATE_CORNER_JITTER_PX"
#: Environment variable: the seed of that jitter (an integer, 0 by default).
JITTER_SEED_ENV = "HANDEYE_EMULATE_CORNER_JITTER_SEED"


def jitter_from_env() -> tuple[float, int]:
    """``(amplitude_px, seed)`` of the emulated corner jitter, read from the environment now.

    Returns ``(0.0, 0)`` when :data:`JITTER_ENV` is unset or empty (no jitter).

    Raises
    ------
    ValueError
        If either variable is not a number (naming the variable and what it holds).
    """
    raw, raw_seed = os.environ.get(JITTER_ENV, "").strip(), os.environ.get(JITTER_SEED_ENV, "").strip()
    try:
        amplitude = float(raw) if raw else 0.0
    except ValueError:
        raise ValueError(f"`{JITTER_ENV}`: expected a number of pixels (e.g. 1e-5), got {raw!r}") from None
    if not np.isfinite(amplitude) or amplitude < 0:
        raise ValueError(f"`{JITTER_ENV}`: expected a finite number of pixels ≥ 0, got {raw!r}")
    try:
        seed = int(raw_seed) if raw_seed else 0
    except ValueError:
        raise ValueError(f"`{JITTER_SEED_ENV}`: expected an integer seed, got {raw_seed!r}") from None
    return amplitude, seed


def jittered_points(points: ArrayLike, *, amplitude_px: float, rng: np.random.Generator) -> Array:
    """`points` (n, 2) each moved by exactly `amplitude_px` pixels in a random direction (uniform on the circle)."""
    uv = check_array(points, "points", (None, 2))
    angle = rng.uniform(0.0, 2.0 * np.pi, size=len(uv))
    return uv + amplitude_px * np.column_stack([np.cos(angle), np.sin(angle)])


def _as_on_another_machine(points: Array, image: np.ndarray) -> Array:
    """`points` jittered as :data:`JITTER_ENV` asks (unchanged when it is off).

    The generator is seeded with :data:`JITTER_SEED_ENV` and the image's bytes, so the same image gets the same
    jitter whatever the order of the calls (parallel workers, caches).
    """
    amplitude, seed = jitter_from_env()
    if amplitude == 0.0:
        return points
    rng = np.random.default_rng([seed, zlib.crc32(np.ascontiguousarray(image).tobytes()), len(points)])
    return jittered_points(points, amplitude_px=amplitude, rng=rng)


def detect_corners(image: ArrayLike, board: Checkerboard, *, name: str = "image", subpix_window: int = 7) -> Array:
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
    return _as_on_another_machine(corners.reshape(-1, 2).astype(np.float64), img)


#: The four orders a detector can return the inner corners of a board with 8 × 6 inner corners in:
#: rows of 8 starting at any of the four outer corners.  "rotated_180" is the board's symmetry (a
#: rigid turn, indistinguishable in the image); the two mirrored orders describe a left-handed
#: board frame (the board "seen from behind").
CORNER_ORDERS = ("as_detected", "rotated_180", "mirrored_rows", "mirrored_columns")


def reorder_corners(corners: ArrayLike, board: Checkerboard, order: str) -> Array:
    """Corners (n, 2) re-indexed by one of :data:`CORNER_ORDERS` (each is its own inverse)."""
    nx, ny = board.inner
    g = check_array(corners, "corners", (nx * ny, 2)).reshape(ny, nx, 2)
    if order == "as_detected":
        out = g
    elif order == "rotated_180":
        out = g[::-1, ::-1]
    elif order == "mirrored_rows":
        out = g[:, ::-1]
    elif order == "mirrored_columns":
        out = g[::-1, :]
    else:
        raise ValueError(f"`order`: expected one of {CORNER_ORDERS}, got {order!r}")
    return out.reshape(-1, 2).copy()


def orient_corners(corners: ArrayLike, board: Checkerboard, reference: ArrayLike) -> tuple[Array, str]:
    """Put detected corners in the order of `reference`, undoing a flip of the detector's origin.

    Parameters
    ----------
    corners : array_like, shape (n, 2)
        Detected corners, in the detector's order.
    board : Checkerboard
    reference : array_like, shape (n, 2)
        Corners of the same board in a known order: the previous view of a small motion, or
        the projection of a rough prior pose.

    Returns
    -------
    corners : ndarray, shape (n, 2)
        In the reference's order.
    order : str
        Which of :data:`CORNER_ORDERS` the detector had used relative to the reference
        (``"rotated_180"``: its origin was at the opposite corner).
    """
    ref = check_array(reference, "reference", (len(board.corners), 2))
    dist = {o: float(np.linalg.norm(reorder_corners(corners, board, o) - ref, axis=1).mean()) for o in CORNER_ORDERS}
    best = min(dist, key=dist.get)
    return reorder_corners(corners, board, best), best


def calibrate_intrinsics(corner_sets: list[ArrayLike], board: Checkerboard, image_size: tuple[int, int]) -> tuple[PinholeCamera, float]:
    """Zhang calibration (``cv2.calibrateCamera``) from several views of the board.

    Returns the estimated camera (k3 fixed at 0, as is usual for a low-distortion lens) and the RMS
    reprojection error in pixels (:func:`intrinsics_from_points` for any target, with per-view RMS).
    """
    camera, rms, _ = intrinsics_from_points(corner_sets, [board.corners] * len(corner_sets), image_size, names="corner_sets")
    return camera, rms


def intrinsics_from_points(image_points: list[ArrayLike], object_points: list[ArrayLike], image_size: tuple[int, int], *,
                           names: str = "image_points") -> tuple[PinholeCamera, float, list[float]]:
    """Zhang calibration from several views of any planar target: ``(camera, RMS px, per-view RMS px)``.

    ``cv2.calibrateCamera`` with k3 fixed at 0 (a five-coefficient model rarely needs it with a
    low-distortion lens, and it is the first term to over-fit with few views).
    """
    cv2 = _cv2()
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
    """The extrinsic matrix of one image, ``T_target2cam`` (the paper's W).

    ``solvePnP`` with IPPE (the closed-form solution for a planar target), then Levenberg–Marquardt
    refinement of the reprojection error to convergence (``solvePnPRefineLM``, tight criteria), so
    that exact corners give the exact pose (to ~1e-9) and noisy ones the least-squares pose.
    """
    cv2 = _cv2()
    c = check_array(corners, "corners", (len(board.corners), 2))
    dist = np.array(camera.dist)
    ok, rvec, tvec = cv2.solvePnP(board.corners, c, camera.K, dist, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise ValueError("`corners`: solvePnP found no pose for these corners")
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-15)
    rvec, tvec = cv2.solvePnPRefineLM(board.corners, c, camera.K, dist, rvec, tvec, criteria=criteria)
    R, _ = cv2.Rodrigues(rvec)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = tvec.ravel()
    return T


def write_image(path, image: ArrayLike) -> None:
    """Write an 8-bit grayscale image as PNG (``cv2.imwrite``), refusing anything else."""
    cv2 = _cv2()
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise ValueError(f"`image`: expected a 2-D uint8 image, got {img.ndim}-D {img.dtype}")
    if not cv2.imwrite(str(path), img):
        raise ValueError(f"`path`: could not write an image to {path}")


def set_threads(n: int) -> None:
    """Limit OpenCV's worker threads (benchmarks on one core)."""
    _cv2().setNumThreads(int(n))


# ---------------------------------------------------------------- hand-eye solvers (raw OpenCV calls)
#: ``calibrateHandEye`` methods and ``calibrateRobotWorldHandEye`` methods, by name.
HAND_EYE_METHODS = ("tsai", "park", "horaud", "andreff", "daniilidis")
ROBOT_WORLD_METHODS = ("shah", "li")


def _quiet(cv2):
    """Context: silence OpenCV's log (Tsai's "[ERROR] … not enough informative motions"); our report says it instead."""
    import contextlib

    @contextlib.contextmanager
    def ctx():
        logging = getattr(getattr(cv2, "utils", None), "logging", None)
        if logging is None:
            yield
            return
        level = logging.getLogLevel()
        logging.setLogLevel(logging.LOG_LEVEL_SILENT)
        try:
            yield
        finally:
            logging.setLogLevel(level)

    return ctx()


def _opencv_message(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[-1]
    return text.split("error: ", 1)[-1]


def hand_eye_raw(Rs_gripper2base: Array, ts_gripper2base: Array, Rs_target2cam: Array, ts_target2cam: Array, method: str) -> tuple[Array, Array]:
    """``cv2.calibrateHandEye`` exactly as OpenCV defines it: returns ``(R_cam2gripper, t_cam2gripper)``.

    No checks beyond OpenCV's own: this is the raw behaviour (identity, NaN or a wrong rotation on
    degenerate motions).  Use :func:`handeye.solvers.calibrate_opencv` for the checked, frame-named API.
    """
    cv2 = _cv2()
    flag = {"tsai": cv2.CALIB_HAND_EYE_TSAI, "park": cv2.CALIB_HAND_EYE_PARK, "horaud": cv2.CALIB_HAND_EYE_HORAUD,
            "andreff": cv2.CALIB_HAND_EYE_ANDREFF, "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS}[method]
    col = _column_vectors
    try:
        with _quiet(cv2):
            R, t = cv2.calibrateHandEye(list(Rs_gripper2base), col(ts_gripper2base), list(Rs_target2cam), col(ts_target2cam), method=flag)
    except cv2.error as exc:
        raise ValueError(f"OpenCV's calibrateHandEye ({method}) failed: {_opencv_message(exc)}") from None
    return np.asarray(R, dtype=float), np.asarray(t, dtype=float).ravel()


def _column_vectors(ts: Array) -> list[np.ndarray]:
    """Translations as the 3 × 1 column vectors OpenCV's hand-eye functions want."""
    return [np.asarray(t, dtype=float).reshape(3, 1) for t in ts]


def robot_world_raw(Rs_world2cam: Array, ts_world2cam: Array, Rs_base2gripper: Array, ts_base2gripper: Array,
                    method: str) -> tuple[Array, Array, Array, Array]:
    """``cv2.calibrateRobotWorldHandEye``: returns ``(R_base2world, t_base2world, R_gripper2cam, t_gripper2cam)``."""
    cv2 = _cv2()
    flag = {"shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH, "li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI}[method]
    col = _column_vectors
    try:
        with _quiet(cv2):
            R_base2world, t_base2world, R_gripper2cam, t_gripper2cam = cv2.calibrateRobotWorldHandEye(
                list(Rs_world2cam), col(ts_world2cam), list(Rs_base2gripper), col(ts_base2gripper), method=flag)
    except cv2.error as exc:
        raise ValueError(f"OpenCV's calibrateRobotWorldHandEye ({method}) failed: {_opencv_message(exc)}") from None
    return (np.asarray(R_base2world, dtype=float), np.asarray(t_base2world, dtype=float).ravel(),
            np.asarray(R_gripper2cam, dtype=float), np.asarray(t_gripper2cam, dtype=float).ravel())


def opencv_version() -> str:
    return _cv2().__version__


# ---------------------------------------------------------------- every target type (see handeye.vision.targets)
def _gray8(image: ArrayLike, name: str) -> np.ndarray:
    """`image` as 2-D uint8: grayscale as is, 3-channel BGR (OpenCV's order) converted; anything else refused."""
    img = np.asarray(image)
    if img.dtype != np.uint8 or not (img.ndim == 2 or (img.ndim == 3 and img.shape[2] == 3)):
        raise ValueError(f"`{name}`: expected an 8-bit grayscale (h, w) or BGR (h, w, 3) image of dtype uint8, "
                         f"got shape {img.shape} of dtype {img.dtype}")
    return img if img.ndim == 2 else _cv2().cvtColor(img, _cv2().COLOR_BGR2GRAY)


def read_gray(path) -> np.ndarray:
    """An image file as 8-bit grayscale (``cv2.imread``); ValueError naming the path if it cannot be read."""
    cv2 = _cv2()
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise ValueError(f"`path`: expected a readable image file, got {path} (missing or not an image)")
    return img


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


def _detect_chessboard(img: np.ndarray, target, name: str):
    from . import targets as tg

    cv2 = _cv2()
    board = Checkerboard(squares=(target.size[0] + 1, target.size[1] + 1), square_mm=target.pitch_mm)
    notes: tuple[str, ...] = ()
    try:
        uv = detect_corners(img, board, name=name)
    except BoardNotFoundError as exc:
        found, corners = cv2.findChessboardCornersSB(img, target.size, flags=cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_ACCURACY)
        if not found:
            return tg.not_found(f"{exc}; findChessboardCornersSB finds none either")
        uv = _as_on_another_machine(corners.reshape(-1, 2).astype(np.float64), img)
        notes = ("findChessboardCornersSB (findChessboardCorners failed)",)
    n = len(uv)
    return tg.Detection(True, None, uv, target.object_points, np.arange(n, dtype=np.int64), notes=notes)


def _charuco_board(target):
    cv2 = _cv2()
    code = getattr(cv2.aruco, target.dictionary, None)
    if not isinstance(code, int):
        raise ValueError(f"`target.dictionary`: expected one of OpenCV's predefined ArUco dictionaries (e.g. 'DICT_5X5_100'), got {target.dictionary!r}")
    dictionary = cv2.aruco.getPredefinedDictionary(code)
    return cv2.aruco.CharucoBoard(target.size, float(target.pitch_mm), float(target.marker_mm), dictionary)


def _detect_charuco(img: np.ndarray, target, *, min_corners: int = 4):
    from . import targets as tg

    cv2 = _cv2()
    board = _charuco_board(target)
    corners, ids, marker_corners, marker_ids = cv2.aruco.CharucoDetector(board).detectBoard(img)
    n_markers = 0 if marker_ids is None else len(marker_ids)
    if corners is None or ids is None or len(ids) < min_corners:
        got = 0 if ids is None else len(ids)
        return tg.not_found(f"ChArUco: {got} corner(s) interpolated from {n_markers} marker(s) of {target.dictionary}; "
                            f"at least {min_corners} needed (board not in view, wrong dictionary or size)")
    obj, uv = board.matchImagePoints(corners, ids)
    ids = np.asarray(ids, dtype=np.int64).ravel()
    obj, uv = obj.reshape(-1, 3).astype(np.float64), _as_on_another_machine(uv.reshape(-1, 2).astype(np.float64), img)
    centred = obj[:, :2] - obj[:, :2].mean(axis=0)
    if np.linalg.svd(centred, compute_uv=False)[-1] < 1e-6 * target.pitch_mm:
        return tg.not_found(f"ChArUco: the {len(ids)} corners seen are collinear (no pose from a line)")
    return tg.Detection(True, None, uv, obj, ids, orientation="unique",
                        notes=(f"{len(ids)} of {len(target.object_points)} corners from {n_markers} markers",))


def _detect_circles(img: np.ndarray, target):
    from . import targets as tg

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
        uv, sizes = tg.refine_dots(img, centres.reshape(-1, 2).astype(np.float64), dark=dark)
        uv = _as_on_another_machine(uv, img)
        det = tg.Detection(True, None, uv, target.object_points, np.arange(len(uv), dtype=np.int64), notes=(how,), sizes_px=sizes)
        misfit = tg.plane_misfit(det)
        if misfit <= tg.PLANE_MISFIT:
            return det
        tried[-1] += f" (a wrong assignment: a homography misses a dot by {misfit:.1f} spacings)"
    return tg.not_found(f"no {target.size[0]} × {target.size[1]} {target.type.replace('_', ' ')} grid found "
                        f"(tried {'; '.join(tried)}): grid partly outside the image, dots too small or blurred, or another size")


def detect_target(image: ArrayLike, target, *, name: str = "image"):
    """The target in one image: a :class:`handeye.vision.targets.Detection`, found or not (with the reason).

    Chessboard: ``findChessboardCorners`` and ``cornerSubPix`` (:func:`detect_corners`), else
    ``findChessboardCornersSB``.  ChArUco: ``CharucoDetector.detectBoard`` and ``matchImagePoints`` (the
    corners seen, with their ids).  Circle grids: ``findCirclesGrid`` with a blob detector for small dots
    (dark dots first, then light; strict blob filters first, then tolerant; without clustering, then with),
    each dot's centre then taken from its own pixels (:func:`handeye.vision.targets.refine_dots`), and an
    assignment that does not fit a plane refused.  The ordering is then fixed as far
    as the image allows (:func:`handeye.vision.targets.orient_detection`).

    Parameters
    ----------
    image : array_like, shape (h, w) or (h, w, 3), uint8
        Grayscale or BGR image.
    target : handeye.vision.targets.Target

    Raises
    ------
    ValueError
        Only for a malformed image or target; a target not found is a Detection with ``found=False``.
    """
    from . import targets as tg

    if not isinstance(target, tg.Target):
        raise ValueError(f"`target`: expected a handeye.vision.targets.Target, got {type(target).__name__}")
    img = _gray8(image, name)
    lo, hi = int(img.min()), int(img.max())
    if hi - lo < 20:
        return tg.not_found(f"{name}: the image has almost no contrast (gray levels {lo}–{hi})")
    if target.type == "chessboard":
        det = _detect_chessboard(img, target, name)
    elif target.type == "charuco":
        det = _detect_charuco(img, target)
    else:
        det = _detect_circles(img, target)
    return tg.orient_detection(det, target, img)


def extrinsics_from_points(image_points: ArrayLike, object_points: ArrayLike, camera: PinholeCamera) -> Array:
    """``T_target2cam`` from any planar correspondences (target frame, z = 0): IPPE, then LM refinement.

    The generalisation of :func:`extrinsics_from_corners` to a subset of a target's points (ChArUco)
    or to any target's layout.
    """
    cv2 = _cv2()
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
    """RMS distance in pixels between `image_points` and the projections of `object_points` (``projectPoints``)."""
    cv2 = _cv2()
    obj = check_array(object_points, "object_points", (None, 3))
    uv = check_array(image_points, "image_points", (len(obj), 2))
    T = check_array(T_target2cam, "T_target2cam", (4, 4))
    proj, _ = cv2.projectPoints(obj, cv2.Rodrigues(T[:3, :3])[0], T[:3, 3], camera.K, np.array(camera.dist))
    return float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - uv) ** 2, axis=1))))


def target_picture(target, *, px_per_mm: float = 8.0, margin_mm: float | None = None, dot_mm: float | None = None,
                   origin_dot: bool = False) -> tuple[np.ndarray, Array]:
    """The printed target as an 8-bit image, and ``A`` (3, 3) mapping target mm to its pixels: ``uv ~ A @ (x, y, 1)``.

    Pixel centres are at integer coordinates.  Chessboard: squares drawn on a white margin, the square
    at the origin dark (as :class:`Checkerboard`).  ChArUco: ``CharucoBoard.generateImage``.  Circle grids:
    black dots (`dot_mm` across; half the pitch by default, 0.7·pitch for an asymmetric grid) drawn with
    ``cv2.circle`` (anti-aliased, sub-pixel centres) on white; with `origin_dot`, dot 0 twice as large
    (ROS-Industrial's modified circle grid).
    """
    cv2 = _cv2()
    p = target.pitch_mm
    m = p if margin_mm is None else float(margin_mm)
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
