"""Calibration targets without OpenCV: their points, their detections and their symmetries.

A target is data (:class:`Target`); a detection in one image is data (:class:`Detection`), made by
:func:`handeye.vision.opencv.detect_target`.  Target frames follow OpenCV: points on the plane
``z = 0`` in mm, ``x`` along a row of the pattern, ``y`` down its columns, ``z`` into the target (away
from a camera that sees its printed side), so a target seen from the front projects with the same
handedness as the image axes (``u`` right, ``v`` down).

Symmetric patterns can be reported in several orderings.  A mirrored ordering describes the target seen
from behind; it is recognised in the image alone and undone by the detector.  The rest — turns of the
pattern about its normal that leave it looking the same — are :func:`target_symmetries`, and
:func:`~handeye.vision.symmetry_choice.resolve_symmetries` (re-exported here) chooses one per view from the
robot motion.  Where the image itself tells (a chessboard's colours, ROS-Industrial's larger origin dot),
:func:`handeye.vision.orientation.orient_detection` uses it.  This module owns the targets, the detections,
the symmetries of a pattern (:class:`Symmetry`, :func:`point_symmetries`, :func:`target_symmetries`) and
relabelling a detection by one (:func:`relabel`).

An AprilTag target (one tag, or a grid of tags of one of OpenCV's AprilTag dictionaries) lists the four
corners of each tag, tag by tag in id order, each tag's corners as ``cv2.aruco`` reports them: top-left,
top-right, bottom-right, bottom-left of the tag as printed.  Its origin is the centre of the first tag
(``first_id``: the single tag, or the top-left tag of a grid), ``x`` along a row of tags, ``y`` down a column,
``z`` into the target; the ids make every corner unique, so it has no symmetries.

ROS-Industrial's "modified circle grid" frame has the same origin (the big dot) as the one used here,
with X = our y, Y = our x and Z = −our z (its +Z comes out of the page).
"""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ..core.validation import Array, check_array
from ..world.camera import Checkerboard
from .symmetry_choice import FIT_DEG, FIT_MM, SymmetryChoice, SymmetryResolution, resolve_symmetries  # noqa: F401

#: The target types, as the data-set loader names them.
TARGET_TYPES = ("chessboard", "charuco", "circles", "asymmetric_circles", "apriltag")
#: Types whose points carry their own ids (decoded markers): one ordering, no symmetries.
ID_TYPES = ("charuco", "apriltag")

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
        dots (``circles``, ``asymmetric_circles``; OpenCV's ``patternSize``), tags per row and rows of tags
        (``apriltag``; ``(1, 1)`` for a single tag).
    pitch_mm : float
        Side of a square (``chessboard``, ``charuco``), distance between neighbouring dot centres
        (``circles``), or OpenCV's ``squareSize`` of an asymmetric grid: dots in a row are ``2·pitch_mm``
        apart, rows ``pitch_mm`` apart, odd rows shifted by ``pitch_mm``.  AprilTag: distance between
        neighbouring tag centres, the tag side plus the gap (a single tag: its side).
    marker_mm : float or None
        ChArUco: side of an ArUco marker, smaller than `pitch_mm`.  AprilTag: side of a tag's black square
        (AprilTag's and ``cv2.aruco``'s tag size), less than `pitch_mm` in a grid.
    dictionary : str or None
        ChArUco and AprilTag: OpenCV's predefined dictionary, e.g. ``"DICT_5X5_100"``, ``"DICT_APRILTAG_36h11"``.
    first_id : int or None
        AprilTag only: the id of the first tag (the single tag's id); a grid's tags are numbered row by row from it.
    """

    type: str
    size: tuple[int, int]
    pitch_mm: float
    marker_mm: float | None = None
    dictionary: str | None = None
    first_id: int | None = None

    def __post_init__(self) -> None:
        if self.type not in TARGET_TYPES:
            raise ValueError(f"`type`: expected one of {TARGET_TYPES}, got {self.type!r}")
        size = self.size
        if isinstance(size, (str, bytes)) or not hasattr(size, "__len__") or len(size) != 2:
            raise ValueError(f"`size`: expected (cols, rows), two integers, got {size!r}")
        low = {"charuco": 3, "apriltag": 1}.get(self.type, 2)  # ChArUco: 2 × 2 inner corners at least; one tag
        for k, v in enumerate(size):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral) or v < low:
                raise ValueError(f"`size[{k}]`: expected an integer ≥ {low} for a {self.type} target, got {v!r}")
        object.__setattr__(self, "size", (int(size[0]), int(size[1])))
        object.__setattr__(self, "pitch_mm", _positive(self.pitch_mm, "pitch_mm"))
        if self.type in ID_TYPES:
            if self.marker_mm is None or self.dictionary is None:
                raise ValueError(f"`marker_mm`, `dictionary`: expected both for a {self.type} target, got {self.marker_mm!r}, {self.dictionary!r}")
            marker = _positive(self.marker_mm, "marker_mm")
            single = self.type == "apriltag" and self.size == (1, 1)
            if marker > self.pitch_mm or (marker == self.pitch_mm and not single):
                raise ValueError(f"`marker_mm`: expected less than the {'tag pitch' if self.type == 'apriltag' else 'square side'} "
                                 f"pitch_mm = {self.pitch_mm:g}, got {marker:g}")
            if not isinstance(self.dictionary, str) or not self.dictionary.startswith("DICT_"):
                raise ValueError(f"`dictionary`: expected the name of an OpenCV dictionary such as 'DICT_5X5_100', got {self.dictionary!r}")
            object.__setattr__(self, "marker_mm", marker)
        elif self.marker_mm is not None or self.dictionary is not None:
            raise ValueError(f"`marker_mm`, `dictionary`: expected None for a {self.type} target (ChArUco and AprilTag only), "
                             f"got {self.marker_mm!r}, {self.dictionary!r}")
        if self.type == "apriltag":
            if isinstance(self.first_id, (bool, np.bool_)) or not isinstance(self.first_id, numbers.Integral) or self.first_id < 0:
                raise ValueError(f"`first_id`: expected the first tag's id, an integer ≥ 0, for an AprilTag target, got {self.first_id!r}")
            object.__setattr__(self, "first_id", int(self.first_id))
        elif self.first_id is not None:
            raise ValueError(f"`first_id`: expected None for a {self.type} target (AprilTag only), got {self.first_id!r}")

    @property
    def tag_ids(self) -> NDArray[np.int64]:
        """AprilTag: the tags' ids in the order of :attr:`object_points` (row by row from `first_id`); else empty."""
        n = self.size[0] * self.size[1] if self.type == "apriltag" else 0
        return (self.first_id or 0) + np.arange(n, dtype=np.int64)

    @property
    def grid(self) -> tuple[int, int]:
        """Detected points per row and per column (a ChArUco board of c × r squares has (c − 1) × (r − 1));
        AprilTag: tags per row and per column (four corners each)."""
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
        AprilTag: tag ``k = j·cols + i`` (id ``first_id + k``) centred at ``(i·p, j·p, 0)``, its corners
        ``4k … 4k + 3`` at ``(∓s/2, ∓s/2)``, ``(±s/2, ∓s/2)`` … in ``cv2.aruco``'s order (top-left, top-right,
        bottom-right, bottom-left), s = `marker_mm`.
        """
        cols, rows = self.size
        if self.type == "apriltag":
            j, i = np.divmod(np.arange(cols * rows), cols)
            centres = np.column_stack([i, j]).astype(float) * self.pitch_mm
            corners = 0.5 * float(self.marker_mm) * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
            xy = (centres[:, None, :] + corners[None, :, :]).reshape(-1, 2)
            return np.column_stack([xy, np.zeros(len(xy))])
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
    """A :class:`Target` from the keys of a data set's ``[target]`` table.

    Parameters
    ----------
    spec : dict
        ``type`` and, by type: ``inner_corners`` + ``square_mm`` (chessboard); ``squares`` + ``square_mm`` +
        ``marker_mm`` + ``dictionary`` (ChArUco); ``grid`` + ``spacing_mm`` (circle grids); ``dictionary`` +
        ``tag_mm`` and ``id`` (one AprilTag) or ``grid`` + ``gap_mm`` + ``first_id`` (a grid of tags).  Lengths in mm.

    Returns
    -------
    Target
        Validated as :class:`Target` validates.

    Raises
    ------
    ValueError
        An unknown type or a missing key, naming the keys expected and those given.
    """
    kind = spec.get("type")
    if kind == "apriltag":
        single = "grid" not in spec
        missing = [k for k in (("dictionary", "tag_mm", "id") if single else ("dictionary", "tag_mm", "grid", "gap_mm", "first_id"))
                   if k not in spec]
        if missing:
            raise ValueError(f"`spec`: expected the keys {missing} for an apriltag target, got {sorted(spec)}")
        tag = float(spec["tag_mm"])
        size, pitch = ((1, 1), tag) if single else (tuple(spec["grid"]), tag + float(spec["gap_mm"]))
        return Target("apriltag", size, pitch, tag, spec["dictionary"], spec["id" if single else "first_id"])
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
    """A detection that did not find the target, saying why.

    Parameters
    ----------
    reason : str
        The sentence a user reads (what was tried, what failed).

    Returns
    -------
    Detection
        ``found=False``, empty arrays.
    """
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


def point_symmetries(target: Target) -> list[Symmetry]:
    """Every symmetry of a square (about the points' centroid) that maps `target`'s point set onto itself.

    Mirrors included, colours ignored (:func:`target_symmetries` keeps those that leave the pattern looking
    the same).  Computed once per target and cached: the shared arrays are read-only.

    Parameters
    ----------
    target : Target

    Returns
    -------
    list of Symmetry
        Identity first, in the order of the eight symmetries of a square (turns, then mirrors).
    """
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


def square_parity(target: Target, xy: Array) -> NDArray[np.int64]:
    """Colour of the chessboard squares that contain in-plane points `xy`.

    Parameters
    ----------
    target : Target
        A chessboard (its `pitch_mm` is the square's side).
    xy : array, shape (..., 2)
        Points in the target plane, mm (target frame x, y).

    Returns
    -------
    ndarray of int, shape (...)
        0 for the origin square's colour (dark), 1 for the other.
    """
    k = np.floor(np.asarray(xy) / target.pitch_mm).astype(np.int64)
    return (k[..., 0] + k[..., 1]) % 2


def target_symmetries(target: Target, *, include_flips: bool = False) -> list[Symmetry]:
    """The orderings a detector may report `target` in, each a :class:`Symmetry`; identity first.

    Only turns that leave the pattern *looking* the same count: for a chessboard, the squares'
    colours must be kept too.  A chessboard of nx × ny inner corners therefore has a 180° ambiguity
    exactly when nx + ny is even (squares (nx + 1) × (ny + 1): both odd or both even), and, when square
    (nx = ny), 90° ones when nx is even; the other turns swap the colours, which the detector reads off
    the image.  A symmetric circle grid has 180° (any size) and 90°/270° (square); an asymmetric grid
    has 180° when its number of rows is even.  ChArUco and AprilTag targets have none (the markers' ids are read).

    Parameters
    ----------
    target : Target
    include_flips : bool
        Also the mirrors (as half turns about in-plane axes: the target seen from behind);
        :func:`handeye.vision.opencv.detect_target` undoes them from the image, so the resolver does not
        need them.

    Returns
    -------
    list of Symmetry
        The identity first; a group (closed under composition).
    """
    if target.type in ID_TYPES:
        syms = [Symmetry("identity", np.eye(4), np.arange(len(target.object_points), dtype=np.int64))]
    else:
        syms = point_symmetries(target)
    if target.type == "chessboard":
        centre = np.array([[0.5, 0.5]]) * target.pitch_mm  # the square between corners 0, 1, nx, nx + 1
        syms = [s for s in syms if square_parity(target, centre @ s.T_sym2target[:2, :2].T + s.T_sym2target[:2, 3])[0] == 0]
    return [s for s in syms if include_flips or not s.flips_normal]


def relabel(detection: Detection, target: Target, symmetry: Symmetry) -> Detection:
    """The detection re-expressed in the target frame, given that it was made in `symmetry`'s frame.

    The points are sorted by their new ids, so that a full grid lists ``target.object_points`` in order.

    Parameters
    ----------
    detection : Detection
        Made in the ordering of `symmetry`'s frame (returned unchanged if not found).
    target : Target
        The detected target.
    symmetry : Symmetry
        One of :func:`target_symmetries` or :func:`point_symmetries` of `target`.

    Returns
    -------
    Detection
        Ids, object points, image points and dot sizes re-ordered; a note says which symmetry relabelled it.
    """
    if not detection.found:
        return detection
    ids = symmetry.permutation[detection.ids]
    order = np.argsort(ids, kind="stable")
    sizes = None if detection.sizes_px is None else detection.sizes_px[order]
    return replace(detection, ids=ids[order], object_points=target.object_points[ids[order]],
                   image_points=detection.image_points[order], sizes_px=sizes,
                   notes=detection.notes + (f"relabelled by {symmetry.name}",))
