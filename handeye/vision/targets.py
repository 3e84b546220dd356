"""Calibration targets without OpenCV: their points, their symmetries, and choosing among symmetric orderings.

A target is data (:class:`Target`); a detection in one image is data (:class:`Detection`), made by
:func:`handeye.vision.opencv.detect_target`.  Target frames follow OpenCV: points on the plane
``z = 0`` in mm, ``x`` along a row of the pattern, ``y`` down its columns, ``z`` into the target (away
from a camera that sees its printed side), so a target seen from the front projects with the same
handedness as the image axes (``u`` right, ``v`` down).

Symmetric patterns can be reported in several orderings.  A mirrored ordering describes the target seen
from behind; it is recognised in the image alone and undone by the detector.  The rest — turns of the
pattern about its normal that leave it looking the same — are :func:`target_symmetries`, and
:func:`resolve_symmetries` chooses one per view from the robot motion.  Where the image itself tells
(a chessboard's colours, ROS-Industrial's larger origin dot), :func:`orient_detection` uses it.

ROS-Industrial's "modified circle grid" frame has the same origin (the big dot) as the one used here,
with X = our y, Y = our x and Z = −our z (its +Z comes out of the page).
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.motions import is_translation
from ..core.transforms import rotvec_from_matrix
from ..core.validation import POSE_ATOL, Array, check_array, check_transforms
from ..world.camera import Checkerboard

#: The target types, as the data-set loader names them.
TARGET_TYPES = ("chessboard", "charuco", "circles", "asymmetric_circles")

#: How a detection's ordering was fixed (:attr:`Detection.orientation`).
ORIENTATIONS = ("unique", "origin dot", "up to symmetry")


@dataclass(frozen=True)
class Target:
    """A planar calibration target.

    Attributes
    ----------
    type : str
        One of :data:`TARGET_TYPES`.
    size : tuple of int
        ``(cols, rows)``: inner corners (``chessboard``), squares (``charuco``), dots per row and rows of
        dots (``circles``, ``asymmetric_circles``; OpenCV's ``patternSize``).
    pitch_mm : float
        Side of a square (``chessboard``, ``charuco``), distance between neighbouring dot centres
        (``circles``), or OpenCV's ``squareSize`` of an asymmetric grid: dots in a row are ``2·pitch_mm``
        apart, rows ``pitch_mm`` apart, odd rows shifted by ``pitch_mm``.
    marker_mm : float or None
        ChArUco only: side of an ArUco marker, smaller than `pitch_mm`.
    dictionary : str or None
        ChArUco only: OpenCV's predefined dictionary, e.g. ``"DICT_5X5_100"``.
    """

    type: str
    size: tuple[int, int]
    pitch_mm: float
    marker_mm: float | None = None
    dictionary: str | None = None

    def __post_init__(self) -> None:
        if self.type not in TARGET_TYPES:
            raise ValueError(f"`type`: expected one of {TARGET_TYPES}, got {self.type!r}")
        size = self.size
        if isinstance(size, (str, bytes)) or not hasattr(size, "__len__") or len(size) != 2:
            raise ValueError(f"`size`: expected (cols, rows), two integers, got {size!r}")
        low = 3 if self.type == "charuco" else 2  # ChArUco: 2 × 2 inner corners at least
        for k, v in enumerate(size):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral) or v < low:
                raise ValueError(f"`size[{k}]`: expected an integer ≥ {low} for a {self.type} target, got {v!r}")
        object.__setattr__(self, "size", (int(size[0]), int(size[1])))
        object.__setattr__(self, "pitch_mm", _positive(self.pitch_mm, "pitch_mm"))
        if self.type == "charuco":
            if self.marker_mm is None or self.dictionary is None:
                raise ValueError(f"`marker_mm`, `dictionary`: expected both for a ChArUco target, got {self.marker_mm!r}, {self.dictionary!r}")
            marker = _positive(self.marker_mm, "marker_mm")
            if marker >= self.pitch_mm:
                raise ValueError(f"`marker_mm`: expected less than the square side pitch_mm = {self.pitch_mm:g}, got {marker:g}")
            if not isinstance(self.dictionary, str) or not self.dictionary.startswith("DICT_"):
                raise ValueError(f"`dictionary`: expected the name of an OpenCV dictionary such as 'DICT_5X5_100', got {self.dictionary!r}")
            object.__setattr__(self, "marker_mm", marker)
        elif self.marker_mm is not None or self.dictionary is not None:
            raise ValueError(f"`marker_mm`, `dictionary`: expected None for a {self.type} target (ChArUco only), "
                             f"got {self.marker_mm!r}, {self.dictionary!r}")

    @property
    def grid(self) -> tuple[int, int]:
        """Detected points per row and per column (a ChArUco board of c × r squares has (c − 1) × (r − 1))."""
        return (self.size[0] - 1, self.size[1] - 1) if self.type == "charuco" else self.size

    def checkerboard(self) -> Checkerboard:
        """The :class:`~handeye.world.camera.Checkerboard` of a chessboard target (the simulator's and renderer's board)."""
        if self.type != "chessboard":
            raise ValueError(f"`type`: expected 'chessboard' for a Checkerboard, got {self.type!r}")
        return Checkerboard(squares=(self.size[0] + 1, self.size[1] + 1), square_mm=self.pitch_mm)

    @property
    def object_points(self) -> Array:
        """Every point of the target in the target frame, shape (n, 3), mm, in OpenCV's order.

        Chessboard and symmetric grid: ``(i·p, j·p, 0)`` row by row (i fastest).  ChArUco: the inner
        chessboard corners in id order, ``((i + 1)·p, (j + 1)·p, 0)`` (origin at the board's outer corner,
        as ``CharucoBoard.getChessboardCorners``).  Asymmetric grid: ``((2i + j mod 2)·p, j·p, 0)``.
        """
        cols, rows = self.size
        if self.type == "charuco":
            cols, rows = cols - 1, rows - 1
        j, i = np.mgrid[0:rows, 0:cols]
        i, j = i.ravel().astype(float), j.ravel().astype(float)
        if self.type == "charuco":
            i, j = i + 1, j + 1
        elif self.type == "asymmetric_circles":
            i = 2 * i + j % 2
        return np.column_stack([i * self.pitch_mm, j * self.pitch_mm, np.zeros(len(i))])


def _positive(value: object, name: str) -> float:
    x = float(check_array(value, name, ()))
    if x <= 0:
        raise ValueError(f"`{name}`: expected a positive length in mm, got {x:g}")
    return x


def target_from_spec(spec: dict) -> Target:
    """A :class:`Target` from the data-set loader's keys (``type`` and ``inner_corners`` + ``square_mm``,
    ``squares`` + ``square_mm`` + ``marker_mm`` + ``dictionary``, or ``grid`` + ``spacing_mm``)."""
    kind = spec.get("type")
    keys = {"chessboard": ("inner_corners", "square_mm"), "charuco": ("squares", "square_mm"),
            "circles": ("grid", "spacing_mm"), "asymmetric_circles": ("grid", "spacing_mm")}
    if kind not in keys:
        raise ValueError(f"`spec['type']`: expected one of {TARGET_TYPES}, got {kind!r}")
    missing = [k for k in keys[kind] + (("marker_mm", "dictionary") if kind == "charuco" else ()) if k not in spec]
    if missing:
        raise ValueError(f"`spec`: expected the keys {missing} for a {kind} target, got {sorted(spec)}")
    size, pitch = spec[keys[kind][0]], spec[keys[kind][1]]
    return Target(kind, tuple(size), pitch, spec.get("marker_mm"), spec.get("dictionary"))


@dataclass(frozen=True)
class Detection:
    """The target in one image, or why it was not found.

    ``image_points[k]`` (pixels) is the image of ``object_points[k]`` (target frame, mm), which is
    ``target.object_points[ids[k]]``.  When not found, the arrays are empty and `reason` says why.
    """

    found: bool
    reason: str | None
    image_points: Array = field(default_factory=lambda: np.zeros((0, 2)))
    object_points: Array = field(default_factory=lambda: np.zeros((0, 3)))
    ids: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    #: One of :data:`ORIENTATIONS` (None when not found).
    orientation: str | None = None
    #: What was done to reach this ordering, in words (polarity, mirrored order undone, origin dot, …).
    notes: tuple[str, ...] = ()
    #: Circle grids: each dot's apparent diameter in pixels (:func:`refine_dots`), in the order of the points.
    sizes_px: Array | None = None


def not_found(reason: str) -> Detection:
    return Detection(found=False, reason=reason)


# ------------------------------------------------------------------ symmetries of a pattern
#: The eight symmetries of a square, as 2 × 2 maps of in-plane coordinates about the pattern's centre.
#: ``rot90`` turns by +90° about the target's z axis; ``flip_*`` mirror the plane, which in space is a
#: half turn about an in-plane axis (z reversed: the target seen from behind).
_D4 = {"identity": ((1, 0), (0, 1)), "rot90": ((0, -1), (1, 0)), "rot180": ((-1, 0), (0, -1)), "rot270": ((0, 1), (-1, 0)),
       "flip_x": ((-1, 0), (0, 1)), "flip_y": ((1, 0), (0, -1)), "flip_diag": ((0, 1), (1, 0)), "flip_antidiag": ((0, -1), (-1, 0))}


@dataclass(frozen=True)
class Symmetry:
    """A turn of the target frame that maps the pattern onto itself.

    A detector that reports the pattern in the ordering of the frame "sym" gives the pose
    ``T_sym2cam = T_target2cam @ T_sym2target``; the point it lists as number ``k`` is target point
    ``permutation[k]``.
    """

    name: str
    T_sym2target: Array
    permutation: NDArray[np.int64]

    @property
    def flips_normal(self) -> bool:
        """True for a mirror of the pattern (the target seen from its back)."""
        return bool(self.T_sym2target[2, 2] < 0)


def _point_symmetries(target: Target) -> list[Symmetry]:
    """Every element of D4 (about the centroid) that maps the point set onto itself (computed once per target)."""
    return list(_point_symmetries_cached(target))


@functools.lru_cache(maxsize=32)
def _point_symmetries_cached(target: Target) -> tuple[Symmetry, ...]:
    # a k-d tree finds each mapped point's nearest target point in O(n log n): a 24 × 17 board has 408 points,
    # and the dense n × n distance matrices cost ~0.1 s per call, three calls per image
    from scipy.spatial import cKDTree

    P = target.object_points
    c = P.mean(axis=0)
    scale = target.pitch_mm
    tree = cKDTree(P[:, :2])
    out = []
    for name, A in _D4.items():
        R = np.eye(3)
        R[:2, :2] = A
        R[2, 2] = np.linalg.det(np.array(A, dtype=float))
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = c - R @ c
        mapped = P @ R.T + T[:3, 3]
        d, perm = tree.query(mapped[:, :2])
        if np.all(d < 1e-6 * scale) and len(np.unique(perm)) == len(P):
            T.setflags(write=False)  # shared by every caller: read-only
            perm = perm.astype(np.int64)
            perm.setflags(write=False)
            out.append(Symmetry(name, T, perm))
    return tuple(out)


def _square_parity(target: Target, xy: Array) -> NDArray[np.int64]:
    """Colour of the chessboard squares containing in-plane points `xy`: 0 for the origin square's colour (black)."""
    k = np.floor(np.asarray(xy) / target.pitch_mm).astype(np.int64)
    return (k[..., 0] + k[..., 1]) % 2


def target_symmetries(target: Target, *, include_flips: bool = False) -> list[Symmetry]:
    """The orderings a detector may report `target` in, each a :class:`Symmetry`; identity first.

    Only turns that leave the pattern *looking* the same count: for a chessboard, the squares'
    colours must be kept too.  A chessboard of nx × ny inner corners therefore has a 180° ambiguity
    exactly when nx + ny is even (squares (nx + 1) × (ny + 1): both odd or both even), and, when square
    (nx = ny), 90° ones when nx is even; the other turns swap the colours, which the detector reads off
    the image.  A symmetric circle grid has 180° (any size) and 90°/270° (square); an asymmetric grid
    has 180° when its number of rows is even.  ChArUco has none (the markers are unique).

    With `include_flips`, the mirrors too (as half turns about in-plane axes: the target seen from
    behind); :func:`handeye.vision.opencv.detect_target` undoes them from the image, so the resolver
    does not need them.
    """
    if target.type == "charuco":
        syms = [Symmetry("identity", np.eye(4), np.arange(len(target.object_points), dtype=np.int64))]
    else:
        syms = _point_symmetries(target)
    if target.type == "chessboard":
        centre = np.array([[0.5, 0.5]]) * target.pitch_mm  # the square between corners 0, 1, nx, nx + 1
        syms = [s for s in syms if _square_parity(target, centre @ s.T_sym2target[:2, :2].T + s.T_sym2target[:2, 3])[0] == 0]
    return [s for s in syms if include_flips or not s.flips_normal]


def relabel(detection: Detection, target: Target, symmetry: Symmetry) -> Detection:
    """The detection re-expressed in the target frame, given that it was made in `symmetry`'s frame.

    The points are sorted by their new ids, so that a full grid lists ``target.object_points`` in order.
    """
    if not detection.found:
        return detection
    ids = symmetry.permutation[detection.ids]
    order = np.argsort(ids, kind="stable")
    sizes = None if detection.sizes_px is None else detection.sizes_px[order]
    return replace(detection, ids=ids[order], object_points=target.object_points[ids[order]],
                   image_points=detection.image_points[order], sizes_px=sizes,
                   notes=detection.notes + (f"relabelled by {symmetry.name}",))


# ------------------------------------------------------------------ ordering from the image alone
def homography_from_points(object_xy: ArrayLike, image_uv: ArrayLike) -> Array:
    """Plane → image homography, shape (3, 3), by the normalised DLT (Hartley): ``uv ~ H @ (x, y, 1)``."""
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
    """Largest residual of the plane → image homography over the points, in median neighbour spacings."""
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
    parity = _square_parity(target, centres)
    return float(gray[parity == 0].mean() - gray[parity == 1].mean())


def refine_dots(image: NDArray, image_points: ArrayLike, *, dark: bool = True, iterations: int = 10) -> tuple[Array, Array]:
    """Centre and apparent diameter (pixels) of the dot at each of `image_points`, from the dot's own pixels.

    In a window reaching 0.75 neighbour spacings, the pixels darker (lighter, if not `dark`) than the
    midpoint of the window's 5th and 95th percentile gray levels are split into connected parts; the part
    under the current centre (or nearest to it), grown by one pixel for its anti-aliased rim, gives the
    centroid weighted by darkness, and the window is moved there until the centre stops moving.  The
    diameter is ``2·√(A/π)``, A the weighted area.  A blob detector may return a fragment of a large or
    unevenly lit dot (an origin dot with glare) instead of the dot: this puts the centre back.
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
    The remaining choice (the appearance symmetries, :func:`target_symmetries`) is left to
    :func:`resolve_symmetries`, unless the group is trivial ("unique").
    """
    if not detection.found or target.type == "charuco":
        return detection
    misfit = plane_misfit(detection)
    if misfit > PLANE_MISFIT:
        return not_found(f"the points found do not lie on a plane in the order given (a homography misses one by "
                         f"{misfit:.2f} point spacings): a wrong assignment of the grid")
    points = _point_symmetries(target)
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


# ------------------------------------------------------------------ choosing symmetries from the robot motion
#: Default thresholds of :func:`resolve_symmetries`, from the ROS-Industrial data set (15 views, 10 × 10 grid):
#: with its nominal intrinsics a right choice misses the gripper's angle by 1.4–5.1° (median over the other
#: views), with intrinsics calibrated from the same images by 0.3–1.7°; a wrong turn by 30–69°, and by
#: 90°/180° against a view reached by a pure translation.  10° is twice the worst right miss, a third of
#: the best wrong one.  With calibrated intrinsics 3° is the tighter choice.  Translations: right choices
#: miss |t| (or the screw's slide) by 5–52 mm with nominal intrinsics, wrong ones by 55–194 mm.
FIT_DEG = 10.0
FIT_MM = 20.0


@dataclass(frozen=True)
class SymmetryChoice:
    """The symmetry chosen for one view, relative to view 0, and how well it fits.

    `status`: ``"reference"`` (view 0), ``"resolved"``, ``"ambiguous"`` (two symmetries fit equally:
    drop the view or fix its ordering otherwise), ``"no fit"`` (none fits: a bad pose, a bad robot pose
    or a mismatched pair), ``"conflict"`` (the detector fixed the ordering, e.g. by the origin dot,
    and the robot motion says otherwise).  `method`: what decided — ``"view 0"``, ``"rotation angle"``,
    ``"translation"`` or ``"none"``.
    """

    view: int
    symmetry: str
    status: str
    method: str
    mismatch_deg: float
    runner_up: str | None = None
    runner_up_deg: float | None = None
    translation_mm: float | None = None
    runner_up_mm: float | None = None


@dataclass(frozen=True)
class SymmetryResolution:
    """Per-view choices and the poses re-expressed in view 0's target frame."""

    choices: tuple[SymmetryChoice, ...]
    symmetries: tuple[Symmetry, ...]
    Ts_target2cam: Array
    fit_deg: float
    fit_mm: float

    @property
    def ok(self) -> bool:
        """True if every view is the reference or resolved."""
        return all(c.status in ("reference", "resolved") for c in self.choices)

    def summary(self) -> str:
        lines = [f"{'view':>4}  {'symmetry':<10} {'status':<10} {'by':<15} {'mismatch':>9}  runner-up"]
        for c in self.choices:
            ru = "" if c.runner_up is None else f"{c.runner_up} {c.runner_up_deg:.2f}°"
            if c.translation_mm is not None and c.runner_up_mm is not None:
                ru += f" (translation {c.translation_mm:.1f} vs {c.runner_up_mm:.1f} mm)"
            lines.append(f"{c.view:>4}  {c.symmetry:<10} {c.status:<10} {c.method:<15} {c.mismatch_deg:>8.2f}°  {ru}")
        return "\n".join(lines)


def _motion(T_a: Array, T_b: Array, eye_in_hand: bool, *, camera: bool) -> Array:
    """Motion between views a and b whose rotation angle is invariant under the hand-eye transform.

    Eye-in-hand: ``M_cam = T_target2cam_b · T_target2cam_a⁻¹`` and ``M_gripper = T_gripper2base_b⁻¹ ·
    T_gripper2base_a`` (``M_gripper · X = X · M_cam``, X = T_cam2gripper).  Eye-to-hand (target on the
    gripper): ``T_target2cam_a⁻¹ · T_target2cam_b`` and ``T_gripper2base_a⁻¹ · T_gripper2base_b``.
    """
    if eye_in_hand:
        return T_b @ np.linalg.inv(T_a) if camera else np.linalg.inv(T_b) @ T_a
    return np.linalg.inv(T_a) @ T_b


def _screw(M: Array) -> tuple[float, float, float]:
    """Angle (rad), translation along the rotation axis and |translation| (mm) of a motion: the first two are
    invariant under conjugation (a change of frame); the third is too, for a pure translation."""
    w = rotvec_from_matrix(M[:3, :3])
    theta = float(np.linalg.norm(w))
    t = M[:3, 3]
    along = float(w @ t / theta) if theta > 1e-12 else 0.0
    return theta, along, float(np.linalg.norm(t))


def _translation_error(cam: tuple[float, float, float], grip: tuple[float, float, float]) -> float | None:
    """|Δ| of the translation invariant that is well defined for this motion (None if neither is)."""
    if is_translation(grip[0]):
        return abs(cam[2] - grip[2])  # pure translation: |t| is kept
    if grip[0] > math.radians(10.0):
        return abs(abs(cam[1]) - abs(grip[1]))  # the screw's slide along its axis (sign: axis direction)
    return None


def _group_table(symmetries: list[Symmetry]) -> list[list[int]]:
    """``table[a][b]``: the index of ``S_a · S_b`` in `symmetries` (which must be closed under products)."""
    Ts = [s.T_sym2target for s in symmetries]
    table = []
    for A in Ts:
        row = [next((k for k, C in enumerate(Ts) if np.allclose(A @ B, C, atol=1e-6)), -1) for B in Ts]
        if -1 in row:
            raise ValueError(f"`symmetries`: expected a group (closed under composition, as target_symmetries returns), "
                             f"got {[s.name for s in symmetries]}")
        table.append(row)
    return table


def resolve_symmetries(Ts_target2cam: ArrayLike, Ts_gripper2base: ArrayLike, symmetries: list[Symmetry], *,
                       eye_in_hand: bool = True, orientations: list[str | None] | None = None,
                       fit_deg: float = FIT_DEG, fit_mm: float = FIT_MM) -> SymmetryResolution:
    """Choose each view's symmetry so that every camera motion turns by the same angle as its gripper motion.

    The rotation angle of a motion is invariant under the hand-eye transform (``M_gripper · X = X ·
    M_cam`` makes them conjugate; it does not even depend on the set-up, eye-in-hand or not).  If views
    i and j are reported in the orderings of ``S_i`` and ``S_j``, their camera motion is
    ``T_j · S_h⁻¹ · T_i⁻¹`` with ``S_h = S_i⁻¹ S_j``: each pair of views says which *relative* symmetry h
    fits.  A pair decides if one h fits (mismatch ``|θ(M_cam) − θ(M_gripper)| ≤ fit_deg``) and every other
    misses by at least `fit_deg` more — or, when the angles tie, the translation invariant tells them
    apart by at least `fit_mm`.  View 0 keeps its ordering (a symmetry of every view at once only renames
    the target frame; X does not change), and the deciding pairs are followed out from it, the surest
    first.  A view that no chain of deciding pairs reaches is ``"ambiguous"``: several orderings of it
    (with others) explain the motion equally.  Each view's fit is then the median mismatch over all the
    other views; above `fit_deg` it is ``"no fit"``.

    Parameters
    ----------
    Ts_target2cam : array_like, shape (n, 4, 4)
        Target → camera poses as detected (each possibly in a symmetric ordering), mm.
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base poses of the same views, mm.
    symmetries : list of Symmetry
        From :func:`target_symmetries` (a group containing the identity).
    eye_in_hand : bool
        Camera on the gripper (True) or fixed, with the target on the gripper (False); only the
        translation invariants depend on it.
    orientations : list of str or None, optional
        :attr:`Detection.orientation` per view: a view whose ordering the detector fixed ("unique",
        "origin dot") is cross-checked — a resolved non-identity choice is a ``"conflict"``.
    fit_deg : float
        Default :data:`FIT_DEG` (10°): pose errors from uncalibrated intrinsics give a few degrees,
        robot errors hundredths, while a wrong turn of a 90°/180° symmetry gives tens of degrees —
        exactly 90°/180° against a view reached by a pure translation.
    fit_mm : float
        Default :data:`FIT_MM` (20 mm), on |t| for pure translations (rotation below
        :data:`~handeye.core.motions.PURE_TRANSLATION_TOL_RAD`, 0.5°) and on the slide along the
        screw axis for turns above 10°.  Translations are in mm, as the target's pitch.

    Returns
    -------
    SymmetryResolution
    """
    Ts_cam = check_transforms(Ts_target2cam, "Ts_target2cam", atol=POSE_ATOL)
    Ts_grip = check_transforms(Ts_gripper2base, "Ts_gripper2base", n=len(Ts_cam), atol=POSE_ATOL)
    names = [s.name for s in symmetries]
    if "identity" not in names:
        raise ValueError(f"`symmetries`: expected a list containing the identity (from target_symmetries), got {names}")
    if orientations is not None and len(orientations) != len(Ts_cam):
        raise ValueError(f"`orientations`: expected one per view ({len(Ts_cam)}), got {len(orientations)}")
    table, n, m, e = _group_table(symmetries), len(Ts_cam), len(symmetries), names.index("identity")
    inverse = [row.index(e) for row in table]
    inv_sym = [np.linalg.inv(s.T_sym2target) for s in symmetries]

    def mismatch(i: int, j: int, h: int) -> tuple[float, float | None]:
        """Angle (degrees) and translation (mm) mismatch of views i, j with view j relabelled by h relative to i."""
        cam = _screw(_motion(Ts_cam[i], Ts_cam[j] @ inv_sym[h], eye_in_hand, camera=True))
        grip = _screw(_motion(Ts_grip[i], Ts_grip[j], eye_in_hand, camera=False))
        return math.degrees(abs(cam[0] - grip[0])), _translation_error(cam, grip)

    pair = {(i, j): [mismatch(i, j, h) for h in range(m)] for i in range(n) for j in range(n) if i != j}
    edges = {}  # (i, j) -> (rank, h, method): the relative symmetry the pair decides, and how surely
    for (i, j), scores in pair.items():
        order = sorted(range(m), key=lambda h: scores[h][0])
        best, rest = order[0], order[1:]
        if scores[best][0] > fit_deg:
            continue
        if not rest or scores[rest[0]][0] - scores[best][0] >= fit_deg:
            edges[i, j] = ((1, scores[rest[0]][0] - scores[best][0] if rest else 180.0), best, "rotation angle")
            continue
        tied = [h for h in order if scores[h][0] - scores[best][0] < fit_deg]
        if any(scores[h][1] is None for h in tied):
            continue
        by_mm = sorted(tied, key=lambda h: scores[h][1])
        margin = scores[by_mm[1]][1] - scores[by_mm[0]][1]
        if margin >= fit_mm:
            edges[i, j] = ((0, margin), by_mm[0], "translation")
    choice, method = [e] + [-1] * (n - 1), ["view 0"] + ["none"] * (n - 1)
    while True:  # Prim's tree from view 0 over the deciding pairs, surest first
        frontier = [(rank, i, j, h, how) for (i, j), (rank, h, how) in edges.items() if choice[i] >= 0 and choice[j] < 0]
        if not frontier:
            break
        rank, i, j, h, how = max(frontier, key=lambda f: f[0])
        choice[j], method[j] = table[choice[i]][h], how
    reached = [c >= 0 for c in choice]

    def fit(j: int, c: int) -> tuple[float, float | None]:
        """Median mismatches of view j in symmetry c against every other view in its current choice."""
        scores = [pair[i, j][table[inverse[choice[i]]][c]] for i in range(n) if i != j and choice[i] >= 0]
        if not scores:
            return math.inf, None
        mm = [s[1] for s in scores if s[1] is not None]
        return float(np.median([s[0] for s in scores])), (float(np.median(mm)) if mm else None)

    for j in range(1, n):  # views no deciding pair reaches: their best guess, flagged below
        if not reached[j]:
            choice[j] = min(range(m), key=lambda c: fit(j, c)[0])
    choices = []
    for j in range(n):
        (deg, mm), c = fit(j, choice[j]), choice[j]
        others = sorted(((fit(j, k), k) for k in range(m) if k != c), key=lambda x: x[0][0])
        ru = others[0] if others else None
        if j == 0:
            status = "reference"
        elif deg > fit_deg:
            status = "no fit"
        elif not reached[j]:
            status = "ambiguous"
        elif orientations is not None and orientations[j] in ("unique", "origin dot") and c != e:
            status = "conflict"
        else:
            status = "resolved"
        choices.append(SymmetryChoice(j, names[c], status, method[j], deg, None if ru is None else names[ru[1]],
                                      None if ru is None else ru[0][0], mm, None if ru is None else ru[0][1]))
    Ts = np.stack([Ts_cam[j] @ inv_sym[choice[j]] for j in range(n)])
    return SymmetryResolution(tuple(choices), tuple(symmetries[c] for c in choice), Ts, float(fit_deg), float(fit_mm))
