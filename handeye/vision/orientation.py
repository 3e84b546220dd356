"""What the image itself tells about a detection, without OpenCV: its plane fit, its dots, its ordering.

A detector's points are checked and completed here before any pose is computed: :func:`plane_misfit` refuses
an assignment of the grid that no plane → image homography (:func:`homography_from_points`) explains;
:func:`refine_dots` measures each dot's centre and apparent size from its own pixels; and
:func:`orient_detection` fixes as much of the ordering as the image shows (a mirrored ordering, a
chessboard's colours, ROS-Industrial's larger origin dot), leaving the rest to
:func:`handeye.vision.symmetry_choice.resolve_symmetries`.  The chessboard-only helpers of the older
corner API (:data:`CORNER_ORDERS`, :func:`reorder_corners`, :func:`orient_corners`) put corners in the
order of a reference instead.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.validation import Array, check_array
from ..world.camera import Checkerboard
from .targets import ID_TYPES, Detection, Target, not_found, point_symmetries, relabel, square_parity, target_symmetries

def homography_from_points(object_xy: ArrayLike, image_uv: ArrayLike) -> Array:
    """Plane → image homography by the normalised direct linear transform: ``uv ~ H @ (x, y, 1)``.

    Parameters
    ----------
    object_xy : array_like, shape (n, 2)
        Points in the target plane (target frame x, y; mm), n ≥ 4.
    image_uv : array_like, shape (n, 2)
        Their images, pixels.

    Returns
    -------
    ndarray, shape (3, 3)
        H, scaled so that ``H[2, 2] = 1``.

    References
    ----------
    R. I. Hartley, "In defense of the eight-point algorithm", IEEE Trans. Pattern Analysis and Machine
    Intelligence 19(6):580–593, 1997 (the normalisation).
    """
    X = check_array(object_xy, "object_xy", (None, 2))
    U = check_array(image_uv, "image_uv", (len(X), 2))
    if len(X) < 4:
        raise ValueError(f"`object_xy`: expected at least 4 points for a homography, got {len(X)}")

    def normaliser(P: Array) -> Array:
        c = P.mean(axis=0)
        s = math.sqrt(2.0) / max(float(np.mean(np.linalg.norm(P - c, axis=1))), 1e-12)
        return np.array([[s, 0.0, -s * c[0]], [0.0, s, -s * c[1]], [0.0, 0.0, 1.0]])

    Nx, Nu = normaliser(X), normaliser(U)
    x = np.column_stack([X, np.ones(len(X))]) @ Nx.T
    u = np.column_stack([U, np.ones(len(U))]) @ Nu.T
    zero = np.zeros_like(x)
    A = np.vstack([np.hstack([x, zero, -u[:, :1] * x]), np.hstack([zero, x, -u[:, 1:2] * x])])
    H = np.linalg.svd(A, full_matrices=False)[2][-1].reshape(3, 3)
    H = np.linalg.inv(Nu) @ H @ Nx
    return H / H[2, 2]


def _apply_homography(H: Array, xy: Array) -> Array:
    p = np.column_stack([xy, np.ones(len(xy))]) @ H.T
    return p[:, :2] / p[:, 2:3]


def _is_mirrored(detection: Detection) -> bool:
    """True if the ordering shows the target from behind: the plane → image map reverses orientation.

    The Jacobian of ``x ↦ H x`` has determinant ``det H / w³`` (w the third homogeneous coordinate);
    a target seen from its printed side keeps the image's handedness (positive determinant).
    """
    xy = detection.object_points[:, :2]
    H = homography_from_points(xy, detection.image_points)
    w = H[2] @ np.append(xy.mean(axis=0), 1.0)
    return bool(np.linalg.det(H) / w**3 < 0)


#: Largest distance, in image spacings of neighbouring points, by which a homography may miss a detected
#: point: lens distortion bends a grid by a fraction of a spacing, a wrong assignment by one or more.
PLANE_MISFIT = 0.5


def plane_misfit(detection: Detection) -> float:
    """Largest residual of the plane → image homography over the points, in median neighbour spacings.

    Parameters
    ----------
    detection : Detection
        A found detection (≥ 4 points): its object points (mm) and image points (pixels).

    Returns
    -------
    float
        ``max ‖H(x) − uv‖`` over the points divided by the median distance from a point to its nearest
        neighbour in the image; above :data:`PLANE_MISFIT`, the grid was assigned wrongly.
    """
    uv = detection.image_points
    H = homography_from_points(detection.object_points[:, :2], uv)
    residual = np.linalg.norm(_apply_homography(H, detection.object_points[:, :2]) - uv, axis=1)
    d = np.linalg.norm(uv[:, None] - uv[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return float(residual.max() / np.median(d.min(axis=1)))


def _bilinear(image: NDArray, uv: Array) -> Array:
    img = np.asarray(image, dtype=float)
    u = np.clip(uv[:, 0], 0, img.shape[1] - 1.001)
    v = np.clip(uv[:, 1], 0, img.shape[0] - 1.001)
    u0, v0 = np.floor(u).astype(int), np.floor(v).astype(int)
    a, b = u - u0, v - v0
    return ((1 - a) * (1 - b) * img[v0, u0] + a * (1 - b) * img[v0, u0 + 1]
            + (1 - a) * b * img[v0 + 1, u0] + a * b * img[v0 + 1, u0 + 1])


def _origin_square_dark(image: NDArray, detection: Detection, target: Target) -> float:
    """Mean gray level of the inner squares of the origin square's colour minus that of the others (< 0: dark)."""
    nx, ny = target.size
    b, a = np.mgrid[0 : ny - 1, 0 : nx - 1]
    centres = (np.column_stack([a.ravel(), b.ravel()]) + 0.5) * target.pitch_mm
    H = homography_from_points(detection.object_points[:, :2], detection.image_points)
    gray = _bilinear(image, _apply_homography(H, centres))
    parity = square_parity(target, centres)
    return float(gray[parity == 0].mean() - gray[parity == 1].mean())


def refine_dots(image: NDArray, image_points: ArrayLike, *, dark: bool = True, iterations: int = 10) -> tuple[Array, Array]:
    """Centre and apparent diameter (pixels) of the dot at each of `image_points`, from the dot's own pixels.

    In a window reaching 0.75 neighbour spacings, the pixels darker (lighter, if not `dark`) than the
    midpoint of the window's 5th and 95th percentile gray levels are split into connected parts; the part
    under the current centre (or nearest to it), grown by one pixel for its anti-aliased rim, gives the
    centroid weighted by darkness, and the window is moved there until the centre stops moving.  The
    diameter is ``2·√(A/π)``, A the weighted area.  A blob detector may return a fragment of a large or
    unevenly lit dot (an origin dot with glare) instead of the dot: this puts the centre back.

    Parameters
    ----------
    image : ndarray, shape (h, w)
        Grayscale image.
    image_points : array_like, shape (n, 2)
        Starting centres, pixels (a blob detector's); their spacing sets each window.
    dark : bool
        Dark dots on a light background (True) or light on dark.
    iterations : int
        Most moves of the window per dot.

    Returns
    -------
    centres : ndarray, shape (n, 2)
        Refined centres, pixels (a dot whose window has no contrast keeps its start).
    diameters : ndarray, shape (n,)
        Apparent diameters, pixels (NaN where none was measured).
    """
    from scipy import ndimage

    img = np.asarray(image, dtype=float)
    uv = check_array(image_points, "image_points", (None, 2))
    d = np.linalg.norm(uv[:, None] - uv[None], axis=2)
    np.fill_diagonal(d, np.inf)
    centres, diameters = uv.copy(), np.full(len(uv), np.nan)
    for k, spacing in enumerate(d.min(axis=1)):
        h = max(2, int(round(0.75 * spacing)))
        c = uv[k].copy()
        for _ in range(iterations):
            r0, c0 = max(0, int(round(c[1])) - h), max(0, int(round(c[0])) - h)
            win = img[r0: int(round(c[1])) + h + 1, c0: int(round(c[0])) + h + 1]
            lo, hi = np.percentile(win, [5, 95])
            if hi - lo < 10 or win.size == 0:
                break
            darkness = np.clip((hi - win) / (hi - lo) if dark else (win - lo) / (hi - lo), 0.0, 1.0)
            labels, n = ndimage.label(darkness > 0.5)
            if n == 0:
                break
            rr, cc = np.mgrid[0: win.shape[0], 0: win.shape[1]]
            at = labels[min(max(int(round(c[1])) - r0, 0), win.shape[0] - 1), min(max(int(round(c[0])) - c0, 0), win.shape[1] - 1)]
            if at == 0:
                cents = np.array(ndimage.center_of_mass(darkness > 0.5, labels, range(1, n + 1))).reshape(-1, 2)
                at = 1 + int(np.argmin(np.linalg.norm(cents - (c[::-1] - [r0, c0]), axis=1)))
            w = darkness * ndimage.binary_dilation(labels == at)
            new = np.array([(w * cc).sum(), (w * rr).sum()]) / w.sum() + [c0, r0]
            moved = np.linalg.norm(new - c)
            c, diameters[k] = new, 2.0 * math.sqrt(w.sum() / math.pi)
            if moved < 1e-3:
                break
        centres[k] = c
    return centres, diameters


#: A dot marks the origin (ROS-Industrial's "modified circle grid") if its diameter is at least this many
#: times the median dot's; that grid's big dot is twice the small ones (≈ 1.8–2.0× in images).
ORIGIN_DOT_RATIO = 1.4


def _origin_dot(detection: Detection, target: Target) -> int | None:
    """Index (in the detection's order) of a grid corner dot much larger than the rest, or None."""
    if detection.sizes_px is None or not np.all(np.isfinite(detection.sizes_px)):
        return None
    cols, rows = target.size
    corners = [0, cols - 1, (rows - 1) * cols, rows * cols - 1]
    sizes = detection.sizes_px
    median = float(np.median(sizes))
    k = max(corners, key=lambda c: sizes[c])
    others = np.delete(sizes, k)
    if sizes[k] >= ORIGIN_DOT_RATIO * median and others.max() < ORIGIN_DOT_RATIO * median:
        return k
    return None


def orient_detection(detection: Detection, target: Target, image: NDArray) -> Detection:
    """Fix what the image tells about the ordering of a full-grid detection; set its `orientation`.

    1. A mirrored ordering (target seen from behind) is relabelled by a mirror of the pattern.
    2. Chessboard: turns that swap the squares' colours are undone so that the square between corners
       0, 1, nx, nx + 1 is the dark one (as the origin square of :class:`handeye.world.camera.Checkerboard`).
    3. Circle grid with one large corner dot: turned so that the dot is point 0 (the origin), if a
       turn of the grid can bring it there.
    The remaining choice (the appearance symmetries, :func:`~handeye.vision.targets.target_symmetries`) is
    left to :func:`~handeye.vision.symmetry_choice.resolve_symmetries`, unless the group is trivial ("unique").

    Parameters
    ----------
    detection : Detection
        A detection of the full grid in the detector's ordering (returned unchanged if not found or ChArUco or AprilTag).
    target : Target
        The detected target.
    image : ndarray, shape (h, w)
        The grayscale image it was found in (for the squares' colours).

    Returns
    -------
    Detection
        Relabelled as the image says, with its :attr:`~handeye.vision.targets.Detection.orientation` set and
        notes saying what was done; or a detection not found, saying why (points off a plane, colours
        unreadable, a mirrored ordering of a pattern without mirror symmetry).
    """
    if not detection.found or target.type in ID_TYPES:
        return detection
    misfit = plane_misfit(detection)
    if misfit > PLANE_MISFIT:
        return not_found(f"the points found do not lie on a plane in the order given (a homography misses one by "
                         f"{misfit:.2f} point spacings): a wrong assignment of the grid")
    points = point_symmetries(target)
    det, notes = detection, list(detection.notes)
    if _is_mirrored(det):
        flips = [s for s in points if s.flips_normal]
        if not flips:
            return not_found("the points were ordered as a mirror image and the pattern has no mirror symmetry")
        det = relabel(det, target, flips[0])
        notes.append(f"mirrored ordering undone ({flips[0].name})")
    proper = [s for s in points if not s.flips_normal]
    if target.type == "chessboard":
        appearance = {s.name for s in target_symmetries(target)}
        swaps = [s for s in proper if s.name not in appearance]
        contrast = _origin_square_dark(image, det, target)
        if swaps and abs(contrast) < 10.0:
            return not_found(f"the squares' colours cannot be read (contrast {abs(contrast):.0f} gray levels): "
                             "the board's orientation would be ambiguous")
        if contrast > 0:
            if swaps:
                det = relabel(det, target, swaps[0])
                notes.append(f"squares' colours: turned by {swaps[0].name} so the origin square is dark")
            else:
                notes.append("squares' colours: the origin square is light (a board with inverted colours)")
    if target.type == "circles":
        k = _origin_dot(det, target)
        if k is not None:
            g = min(proper, key=lambda s: s.permutation[det.ids[k]])
            where, size = int(g.permutation[det.ids[k]]), float(det.sizes_px[k])
            det = relabel(det, target, g) if g.name != "identity" else det
            notes.append(f"origin dot ({size:.1f} px vs median {np.median(det.sizes_px):.1f} px) at point {where}"
                         + (f": turned by {g.name}" if g.name != "identity" else ""))
            return replace(det, orientation="origin dot", notes=tuple(notes))
    unique = len(target_symmetries(target)) == 1
    return replace(det, orientation="unique" if unique else "up to symmetry", notes=tuple(notes))


# ------------------------------------------------------------------ a checkerboard's corners in a reference's order
#: The four orders a detector can return the inner corners of a board with 8 × 6 inner corners in:
#: rows of 8 starting at any of the four outer corners.  "rotated_180" is the board's symmetry (a
#: rigid turn, indistinguishable in the image); the two mirrored orders describe a left-handed
#: board frame (the board "seen from behind").
CORNER_ORDERS = ("as_detected", "rotated_180", "mirrored_rows", "mirrored_columns")


def reorder_corners(corners: ArrayLike, board: Checkerboard, order: str) -> Array:
    """Corners re-indexed by one of :data:`CORNER_ORDERS` (each is its own inverse).

    Parameters
    ----------
    corners : array_like, shape (n, 2)
        Corners of `board` in pixels, rows of ``nx`` (``board.inner = (nx, ny)``, n = nx·ny).
    board : Checkerboard
    order : str
        One of :data:`CORNER_ORDERS`.

    Returns
    -------
    ndarray, shape (n, 2)
        A new array, in the new order.
    """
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
        The board (its ``inner`` corners per row and column).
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
