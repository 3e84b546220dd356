"""The data set a user brings: a folder with ``dataset.toml``, a pose file and images.

``dataset.toml`` (every key below is known; any other key is an error that names it)::

    setup = "eye_in_hand"            # or "eye_to_hand" (camera fixed, target on the gripper)
    description = "…"                # optional free text (converters record their source here)

    [target]
    type = "chessboard"              # "chessboard" | "charuco" | "circles" | "asymmetric_circles" | "apriltag"
    inner_corners = [8, 6]           # chessboard: inner corners per row, per column
    square_mm = 30.0
    # charuco:  squares = [cols, rows], square_mm, marker_mm, dictionary = "DICT_5X5_100"
    # circles / asymmetric_circles:  grid = [cols, rows], spacing_mm
    # apriltag, one tag:  dictionary = "DICT_APRILTAG_36h11", tag_mm = 48.0 (side of its black square), id = 0
    # apriltag, a grid:   dictionary, tag_mm, grid = [cols, rows], gap_mm (white between tags), first_id
    #                     (the top-left tag's id, the others row by row); origin at the first tag's centre

    [camera]                         # optional: omitted = calibrate the intrinsics from the same images
    fx = 1333.3                      # fx, fy, cx, cy in pixels
    fy = 1333.3
    cx = 375.5
    cy = 239.5
    dist = [0.0, 0.0, 0.0, 0.0, 0.0] # OpenCV (k1, k2, p1, p2, k3); optional (= no distortion)
    # or:  file = "camera.yml"       # OpenCV FileStorage (camera_matrix, distortion_coefficients)

    [poses]
    file = "poses.csv"               # header row, then one row per view: image path (relative), pose numbers
    format = "xyz_rotvec"            # "matrix" | "xyz_quat_xyzw" | "xyz_quat_wxyz" | "xyz_rotvec" | "xyz_euler"
    angles = "rad"                   # "rad" | "deg": required with xyz_rotvec and xyz_euler, refused otherwise
    euler = "xyz"                    # xyz_euler only: scipy's sequence (lower case extrinsic, upper intrinsic)
    unit = "m"                       # unit of the file's translations: "m" | "mm"
    frame = "gripper2base"           # what each pose maps: "gripper2base" | "base2gripper"
    # images = "images/*.png"        # optional: the images listed apart (a glob, sorted by number, or a list);
                                     # the pose file then has no image column

    [touch]                          # optional, for the paper's protocol
    origin_base_mm = [77.94, 653.58, -675.23]   # the touched board origin in the base frame (the paper's bP)
    sigma_mm = 0.5                   # optional: 1σ per axis of that touch, mm (tool-tip calibration, pointing,
                                     # arm accuracy); the bootstrap of the paper's methods resamples it. Without
                                     # it their uncertainty leaves the touch out (a warning says so)

    [robot]                          # optional: the arm's published figures, the priors of method ba_full
    repeatability_mm = 0.1           # ISO 9283 pose repeatability RP (the data sheet's ±), mm; 1σ per axis = RP / 3.6
    jitter_deg = 0.005               # 1σ per axis of the orientation error of a reported pose, degrees (rarely
                                     # published: an assumption). Without the table ba_full takes the package's
                                     # nominal arm (handeye.experiments.noise.NOMINAL) and a warning says so

The pose file's lines: a header row, then one row per view; blank lines and lines starting with ``#`` are
skipped; row numbers in messages count data rows from 1, line numbers count every line of the file. The views
are taken in the natural order of their images' paths relative to the folder (``img2`` before ``img10``), and
those paths name them in every report.

:func:`load_dataset` checks all of it before any computation and raises :class:`DatasetError` naming the file,
the row (and line) or key, what was expected and what arrived.  Inside, everything is in mm and radians and
the robot poses are ``Ts_gripper2base`` whatever the file declared.

This module owns the schema's top level and its ``[target]``, ``[camera]``, ``[touch]`` and ``[robot]``
tables, :class:`CameraSpec`, :class:`Dataset` and :func:`load_dataset`.  The pose file and the images are read
by :mod:`handeye.realdata.pose_file`, every key through :class:`handeye.realdata.tables.Table`.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.setups import SETUPS  # noqa: F401  (the one list; dataset.toml's `setup` takes these)
from ..core.validation import Array
from ..vision.targets import Target
from ..world.camera import PinholeCamera
from .filestorage import camera_from_opencv_yaml
from .pose_rows import DatasetError
from .pose_file import FRAMES, MAX_REACH_MM, natural_key, poses_from_table, view_name_of  # noqa: F401
from .tables import Table

__all__ = ["ARUCO_DICTIONARY_SIZES", "CameraSpec", "Dataset", "DatasetError", "TargetSpec", "load_dataset", "natural_key"]

#: Keys of ``[target]`` per type (besides ``type``), in the order messages list them.
TARGET_KEYS = {"chessboard": ("inner_corners", "square_mm"),
               "charuco": ("squares", "square_mm", "marker_mm", "dictionary"),
               "circles": ("grid", "spacing_mm"),
               "asymmetric_circles": ("grid", "spacing_mm"),
               "apriltag": ("dictionary", "tag_mm", "id", "grid", "gap_mm", "first_id")}
TARGET_TYPES = tuple(TARGET_KEYS)
#: ``[target] type = "apriltag"``: the keys of one tag and of a grid of tags (besides ``type``).
APRILTAG_KEYS = {"one tag": ("dictionary", "tag_mm", "id"), "grid": ("dictionary", "tag_mm", "grid", "gap_mm", "first_id")}
#: ``cv2.aruco``'s AprilTag dictionaries, the ones an ``apriltag`` target may name.
APRILTAG_DICTIONARIES = ("DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10", "DICT_APRILTAG_36h11")
#: Markers in OpenCV's predefined ArUco dictionaries (a ChArUco board of c × r squares needs ⌊c·r/2⌋): ArUco's
#: (S. Garrido-Jurado et al., Pattern Recognition 47(6):2280–2292, 2014) and the AprilTag families
#: (J. Wang and E. Olson, "AprilTag 2: efficient and robust fiducial detection", IROS 2016).
ARUCO_DICTIONARY_SIZES = {**{f"DICT_{n}X{n}_{k}": k for n in (4, 5, 6, 7) for k in (50, 100, 250, 1000)},
                          "DICT_ARUCO_ORIGINAL": 1024, "DICT_APRILTAG_16h5": 30, "DICT_APRILTAG_25h9": 35,
                          "DICT_APRILTAG_36h10": 2320, "DICT_APRILTAG_36h11": 587, "DICT_ARUCO_MIP_36h12": 250}


#: The target a data set names: the detector's :class:`handeye.vision.targets.Target` (one definition).
TargetSpec = Target


@dataclass(frozen=True)
class CameraSpec:
    """Intrinsics in pixels and OpenCV distortion (k1, k2, p1, p2, k3); the image size may come later.

    `width` and `height` are set when the camera file states them; otherwise :meth:`pinhole_camera` takes them
    (from :meth:`Dataset.image_size`).  Validated as :class:`~handeye.world.camera.PinholeCamera` validates.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    dist: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    width: int | None = None
    height: int | None = None

    def __post_init__(self) -> None:
        camera = PinholeCamera(width=1 if self.width is None else self.width, height=1 if self.height is None else self.height, fx=self.fx, fy=self.fy,
                               cx=self.cx, cy=self.cy, dist=self.dist)
        for name in ("fx", "fy", "cx", "cy", "dist"):
            object.__setattr__(self, name, getattr(camera, name))

    def pinhole_camera(self, *, width: int | None = None, height: int | None = None) -> PinholeCamera:
        """The camera for images of `width` × `height` pixels (default: the size the camera file states)."""
        for name, given, stored in (("width", width, self.width), ("height", height, self.height)):
            if given is not None and stored is not None and given != stored:
                raise ValueError(f"`{name}`: the intrinsics are for images {self.width} × {self.height}, got {name} = {given}")
        width, height = width or self.width, height or self.height
        if width is None or height is None:
            raise ValueError("`width`, `height`: expected the image size (the camera file does not state it), got None")
        return PinholeCamera(width=width, height=height, fx=self.fx, fy=self.fy, cx=self.cx, cy=self.cy, dist=self.dist)


@dataclass(frozen=True, eq=False)
class Dataset:
    """A loaded, validated data set.

    Attributes
    ----------
    root : Path
        The folder holding ``dataset.toml``.
    setup : {"eye_in_hand", "eye_to_hand"}
    target : TargetSpec
    camera : CameraSpec or None
        None: the intrinsics are to be calibrated from the images (Zhang).
    images : tuple of Path
        One image per view, in the natural order of their names (``img2`` before ``img10``; :meth:`view_name`),
        whatever the order of the pose file's rows or of ``[poses] images``.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        Robot poses, gripper (tool flange / TCP) frame → base frame, mm; inverted if the file held base2gripper.
        Read-only, as is `p_touch_base_mm`.
    declared : dict
        What the files said: ``file``, ``format``, ``unit``, ``frame``, ``angles``, ``euler`` (None when not used).
    p_touch_base_mm : ndarray, shape (3,), or None
        The touched board origin in the base frame, mm (the paper's bP).
    touch_sigma_mm : float or None
        ``[touch] sigma_mm``: the declared 1σ error per axis of `p_touch_base_mm`, mm (None: not declared).
    description : str
    repeatability_mm : float or None
        ``[robot] repeatability_mm``: the arm's published ISO 9283 repeatability RP, mm (None: not declared).
    jitter_deg : float or None
        ``[robot] jitter_deg``: 1σ per axis of a reported pose's orientation error, degrees (None: not declared).
    pose_values : ndarray, shape (n, k), or None
        The pose file's numbers per view, in the views' order, as written (None: a data set built in code); the
        convention check reads them every other way a user might have meant (:mod:`handeye.realdata.row_readings`).
    """

    root: Path
    setup: str
    target: TargetSpec
    camera: CameraSpec | None
    images: tuple[Path, ...]
    Ts_gripper2base: Array
    declared: dict = field(default_factory=dict)
    p_touch_base_mm: Array | None = None
    description: str = ""
    touch_sigma_mm: float | None = None
    repeatability_mm: float | None = None
    jitter_deg: float | None = None
    pose_values: Array | None = None

    @property
    def n_views(self) -> int:
        return len(self.images)

    def view_name(self, path: Path) -> str:
        """A view's name: its image's path relative to :attr:`root` (``pose_00/image.png``), or the whole path outside it.

        Unique within a data set (an image named twice is refused), and the same in the console, the JSON and the plots.
        """
        return view_name_of(path, self.root)

    @property
    def view_names(self) -> list[str]:
        """Every view's name (:meth:`view_name`), in the views' order."""
        return [self.view_name(p) for p in self.images]

    def image_size(self) -> tuple[int, int]:
        """(width, height) in pixels, the same for every image whose header reads (Pillow); an unreadable file is skipped
        here and reported as a skipped view by the detection."""
        from PIL import Image, UnidentifiedImageError

        sizes = {}
        for path in self.images:
            try:
                with Image.open(path) as image:
                    sizes[path] = image.size
            except (OSError, UnidentifiedImageError):
                continue
        if not sizes:
            raise DatasetError(f"{self.root}: cannot read any of the {len(self.images)} images (expected image files OpenCV and Pillow read)")
        first = next(iter(sizes))
        for path, size in sizes.items():
            if size != sizes[first]:
                raise DatasetError(f"{path}: expected every image to be {sizes[first][0]} × {sizes[first][1]} like {first.name}, "
                                   f"got {size[0]} × {size[1]}")
        return sizes[first]

    def pinhole_camera(self) -> PinholeCamera | None:
        """The declared camera with the images' size, or None when the intrinsics are to be calibrated."""
        if self.camera is None:
            return None
        width, height = self.image_size()
        return self.camera.pinhole_camera(width=width, height=height)


def _apriltag_from_table(t: Table) -> TargetSpec:
    keys = APRILTAG_KEYS["grid" if "grid" in t.doc else "one tag"]
    t.check_keys(("type", *keys), ("type", *keys), f" for type 'apriltag' ({'a grid of tags' if 'grid' in t.doc else 'one tag; a grid gives grid'})")
    dictionary, tag = t.enum("dictionary", APRILTAG_DICTIONARIES), t.number("tag_mm", positive=True)
    size, pitch = (1, 1), tag
    if "grid" in t.doc:
        size, pitch = t.int_pair("grid", "tags per row, rows of tags", minimum=1), tag + t.number("gap_mm", positive=True)
    key = "first_id" if "grid" in t.doc else "id"
    first = t.doc[key]
    if isinstance(first, bool) or not isinstance(first, int) or first < 0:
        raise DatasetError(f"{t.where(key)}: expected a tag id, a whole number ≥ 0, {t.got(first)}")
    n, available = size[0] * size[1], ARUCO_DICTIONARY_SIZES[dictionary]
    if first + n > available:
        raise DatasetError(f"{t.where(key)}: {dictionary} has ids 0–{available - 1}, got {key} = {first}"
                           + (f" with {n} tags (ids up to {first + n - 1})" if n > 1 else ""))
    return TargetSpec("apriltag", size, pitch, tag, dictionary, first)


def _target_from_table(t: Table) -> TargetSpec:
    kind = t.enum("type", TARGET_TYPES)
    if kind == "apriltag":
        return _apriltag_from_table(t)
    keys = TARGET_KEYS[kind]
    t.check_keys(("type", *keys), ("type", *keys), f" for type '{kind}'")
    if kind == "chessboard":
        return TargetSpec(kind, t.int_pair("inner_corners", "inner corners per row, per column"), t.number("square_mm", positive=True))
    if kind != "charuco":
        return TargetSpec(kind, t.int_pair("grid", "circles per row, per column"), t.number("spacing_mm", positive=True))
    squares, square, marker = t.int_pair("squares", "columns, rows of squares"), t.number("square_mm", positive=True), t.number("marker_mm", positive=True)
    if marker >= square:
        raise DatasetError(f"{t.where('marker_mm')}: expected a marker smaller than the square ({square:g} mm), got {marker:g} mm")
    dictionary = t.enum("dictionary", tuple(ARUCO_DICTIONARY_SIZES))
    needed = squares[0] * squares[1] // 2
    if needed > ARUCO_DICTIONARY_SIZES[dictionary]:
        raise DatasetError(f"{t.where('dictionary')}: a board of {squares[0]} × {squares[1]} squares needs {needed} markers, "
                           f"got {dictionary!r} with {ARUCO_DICTIONARY_SIZES[dictionary]}")
    return TargetSpec(kind, squares, square, marker, dictionary)


def _camera_from_table(t: Table, root: Path) -> CameraSpec:
    if "file" in t.doc:
        t.check_keys(("file",), ("file",), " with 'file' (give either file or fx, fy, cx, cy[, dist])")
        path = root / t.string("file")
        if not path.is_file():
            raise DatasetError(f"{t.where('file')}: expected an OpenCV FileStorage file, {path} does not exist")
        values, where = camera_from_opencv_yaml(path), f"{path}:"
    else:
        t.check_keys(("fx", "fy", "cx", "cy", "dist", "file"), ("fx", "fy", "cx", "cy"))
        values = {k: t.number(k, positive=k in ("fx", "fy")) for k in ("fx", "fy", "cx", "cy")}
        if "dist" in t.doc:
            values["dist"] = t.vector("dist")
        where = t.where()
    try:
        return CameraSpec(**{k: (tuple(v) if k == "dist" else v) for k, v in values.items()})
    except ValueError as exc:
        raise DatasetError(f"{where} {exc}") from None


def load_dataset(folder: str | os.PathLike) -> Dataset:
    """Read and validate the data set in `folder` (or the ``dataset.toml`` file itself).

    Parameters
    ----------
    folder : str or path-like
        The folder holding ``dataset.toml`` (the schema of this module's docstring), or that file.

    Returns
    -------
    Dataset
        Poses as ``Ts_gripper2base`` in mm, shape (n, 4, 4), n ≥ 3, one existing image per view.

    Raises
    ------
    DatasetError
        A missing ``dataset.toml`` or pose file, invalid TOML, an unknown, missing or mistyped key or enum value,
        a malformed pose row (column count, non-numeric or non-finite cell, non-rigid matrix, non-unit
        quaternion, rotation vector beyond 2π), a missing or duplicated image, a pose count that does not match
        the listed images, or fewer than 3 views.  Each message names the file, the row (and line) or key,
        what was expected and what arrived.
    """
    path = Path(folder)
    toml_path = path if path.name == "dataset.toml" else path / "dataset.toml"
    if not toml_path.is_file():
        raise DatasetError(f"{path}: expected a data set folder holding dataset.toml, found no {toml_path}")
    root = toml_path.parent
    try:
        with open(toml_path, "rb") as f:
            doc = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise DatasetError(f"{toml_path}: not valid TOML: {exc}") from None
    top = Table(doc, toml_path, None)
    top.check_keys(("setup", "description", "target", "camera", "poses", "touch", "robot"), ("setup", "target", "poses"))
    setup = top.enum("setup", SETUPS)
    description = top.string("description", "")
    target = _target_from_table(top.table("target"))
    camera_table = top.table("camera")
    camera = None if camera_table is None else _camera_from_table(camera_table, root)
    images, Ts_gripper2base, declared, pose_values = poses_from_table(top.table("poses"), root)
    order = sorted(range(len(images)), key=lambda k: natural_key(view_name_of(images[k], root)))  # stable: names are unique
    images, Ts_gripper2base, pose_values = [images[k] for k in order], Ts_gripper2base[order], pose_values[order]
    touch = top.table("touch")
    p_touch, touch_sigma = None, None
    if touch is not None:
        touch.check_keys(("origin_base_mm", "sigma_mm"), ("origin_base_mm",))
        p_touch = np.array(touch.vector("origin_base_mm", 3))
        p_touch.setflags(write=False)
        if "sigma_mm" in touch.doc:
            touch_sigma = touch.number("sigma_mm")
            if touch_sigma < 0:
                raise DatasetError(f"{touch.where('sigma_mm')}: expected a non-negative number (1σ per axis, mm), {touch.got(touch_sigma)}")
    robot = top.table("robot")
    arm: dict[str, float | None] = {"repeatability_mm": None, "jitter_deg": None}
    if robot is not None:
        robot.check_keys(tuple(arm), ())
        for key in arm:
            if key in robot.doc:
                arm[key] = robot.number(key)
                if arm[key] < 0:
                    raise DatasetError(f"{robot.where(key)}: expected a non-negative number "
                                       f"({'the ISO 9283 repeatability, mm' if key == 'repeatability_mm' else '1σ per axis, degrees'}), "
                                       f"{robot.got(arm[key])}")
    Ts_gripper2base.setflags(write=False)
    pose_values.setflags(write=False)
    return Dataset(root=root, setup=setup, target=target, camera=camera, images=tuple(images),
                   Ts_gripper2base=Ts_gripper2base, declared=declared, p_touch_base_mm=p_touch, description=description,
                   touch_sigma_mm=touch_sigma, pose_values=pose_values, **arm)
