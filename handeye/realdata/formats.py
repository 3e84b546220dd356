"""File formats: pose rows ↔ transforms, OpenCV FileStorage YAML, writing a data set, and converters.

A pose row is what a robot controller or a calibration tool writes for one view: a translation and a
rotation in one of :data:`POSE_FORMATS`.  :func:`transform_from_row` turns it into a homogeneous transform in
millimetres, :func:`row_from_transform` goes back.  Rotations go through
:class:`scipy.spatial.transform.Rotation` (quaternions, rotation vectors, Euler angles); nothing here
hand-writes a rotation parametrisation.

:func:`write_dataset` writes the folder :func:`handeye.realdata.dataset.load_dataset` reads (``dataset.toml`` and
``poses.csv``).  Two converters build such a folder from what users already have:
:func:`dataset_from_ros_industrial` (ROS-Industrial ``industrial_calibration``'s ``cal_data.yaml``) and
:func:`dataset_from_visp` (ViSP's per-view ``pose_rPe_<k>.yaml`` files).  They copy the images into
``out_dir/images/`` by default, so the folder is self-contained; ``copy_images=False`` references the
originals by a path relative to `out_dir` instead.  The pose numbers are written exactly as read (in the
source's units and parametrisation, declared in ``dataset.toml``), so the new folder can be checked against
the original line by line.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import yaml
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.transforms import rotation_from_matrix
from ..core.validation import Array, check_transform, orthonormality_error


class DatasetError(ValueError):
    """A user's data set is malformed: the message names the file, the row or key, what was expected and what arrived."""


#: Column names of each pose format, in file order (translations first; ``matrix`` is row-major 4 × 4).
POSE_COLUMNS: dict[str, tuple[str, ...]] = {
    "matrix": tuple(f"T{i}{j}" for i in range(4) for j in range(4)),
    "xyz_quat_xyzw": ("x", "y", "z", "qx", "qy", "qz", "qw"),
    "xyz_quat_wxyz": ("x", "y", "z", "qw", "qx", "qy", "qz"),
    "xyz_rotvec": ("x", "y", "z", "rx", "ry", "rz"),
    "xyz_euler": ("x", "y", "z", "a1", "a2", "a3"),
}
POSE_FORMATS = tuple(POSE_COLUMNS)
#: Formats whose rotation numbers are angles (and so take ``angles = "rad" | "deg"``).
ANGLE_FORMATS = ("xyz_rotvec", "xyz_euler")
ANGLE_UNITS = ("rad", "deg")
#: Millimetres per unit of a pose file's translations.
UNIT_SCALES_MM = {"m": 1000.0, "mm": 1.0}
#: Allowed ``max |RᵀR − I|`` of a ``matrix`` row (printed matrices are not exact rotations).
MATRIX_ORTHONORMALITY_TOL = 1e-4
#: Allowed ``|‖q‖ − 1|`` of a quaternion row; quaternions within it are normalised.
QUATERNION_NORM_TOL = 1e-3


def check_euler_sequence(seq: object, name: str = "euler") -> str:
    """Return `seq` if it is a scipy Euler sequence: 3 of ``x y z`` (extrinsic) or ``X Y Z`` (intrinsic), no axis twice in a row."""
    if (not isinstance(seq, str) or len(seq) != 3 or not (set(seq) <= set("xyz") or set(seq) <= set("XYZ"))
            or seq[0] == seq[1] or seq[1] == seq[2]):
        raise ValueError(f"{name}: expected scipy's Euler sequence, 3 letters of 'xyz' (lower case: extrinsic, "
                         f"fixed axes) or of 'XYZ' (upper case: intrinsic, moving axes), no axis twice in a row "
                         f"(e.g. 'xyz', 'ZYX', 'zyz'), got {seq!r}")
    return seq


def check_pose_options(*, format: str, unit: str, angles: str, euler: str | None) -> None:
    """Validate the options that say how a pose row is to be read (see :func:`transform_from_row`)."""
    for key, value, allowed in (("format", format, POSE_FORMATS), ("unit", unit, tuple(UNIT_SCALES_MM)),
                                ("angles", angles, ANGLE_UNITS)):
        if value not in allowed:
            raise ValueError(f"`{key}`: expected one of {', '.join(map(repr, allowed))}, got {value!r}")
    if format == "xyz_euler":
        check_euler_sequence(euler, "`euler`")
    elif euler is not None:
        raise ValueError(f"`euler`: only used with format 'xyz_euler', got euler = {euler!r} with format {format!r}")


def _rotation_from_block(M: Array, name: str) -> Array:
    """The rotation block of a ``matrix`` row, checked (last row, det, orthonormality) and made exact by SVD."""
    if not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-9):
        raise ValueError(f"{name}: expected the last matrix row (T30, T31, T32, T33) = (0, 0, 0, 1), got {M[3].tolist()}")
    R = M[:3, :3]
    det = float(np.linalg.det(R))
    if det < 0:
        raise ValueError(f"{name}: expected a rotation block with det = +1, got det = {det:.6g} (a reflection: "
                         "a left-handed frame or a mirrored axis)")
    err = orthonormality_error(R)
    if err > MATRIX_ORTHONORMALITY_TOL:
        raise ValueError(f"{name}: expected a rigid transform, max |RᵀR − I| ≤ {MATRIX_ORTHONORMALITY_TOL:g}, got "
                         f"{err:.3g} (det = {det:.6g}): not a rotation — a scaled or sheared matrix, or rows and columns mixed up?")
    return rotation_from_matrix(R, name="R")


def _rotation_from_numbers(r: Array, *, format: str, degrees: bool, euler: str | None, name: str) -> Array:
    """Rotation matrix (3, 3) from the rotation part of a non-matrix row."""
    if format.startswith("xyz_quat"):
        q = r[[1, 2, 3, 0]] if format == "xyz_quat_wxyz" else r  # scipy wants (x, y, z, w)
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > QUATERNION_NORM_TOL:
            raise ValueError(f"{name}: expected a unit quaternion (|‖q‖ − 1| ≤ {QUATERNION_NORM_TOL:g}), got ‖q‖ = {norm:.6g}")
        return Rotation.from_quat(q / norm).as_matrix()
    r_rad = np.radians(r) if degrees else r
    if format == "xyz_rotvec":
        theta = float(np.linalg.norm(r_rad))
        if theta > 2 * math.pi + 1e-9:
            raise ValueError(f"{name}: expected a rotation vector of norm ≤ 2π (angle in radians), got norm {theta:.6g} rad "
                             f"— suspicious: degrees read as radians? (declare angles = \"deg\")")
        return Rotation.from_rotvec(r_rad).as_matrix()
    big = np.abs(r_rad) > 2 * math.pi + 1e-9
    if np.any(big):
        raise ValueError(f"{name}: expected Euler angles within ±2π rad, got {r.tolist()} ({'deg' if degrees else 'rad'}) "
                         f"— suspicious: degrees read as radians? (declare angles = \"deg\")")
    return Rotation.from_euler(euler, r_rad).as_matrix()


def transform_from_row(values: ArrayLike, *, format: str, unit: str = "mm", angles: str = "rad",
                       euler: str | None = None, name: str = "`values`") -> Array:
    """Homogeneous transform in mm, shape (4, 4), from one pose row of a file.

    Parameters
    ----------
    values : array_like, shape (k,)
        The row's numbers in the order of ``POSE_COLUMNS[format]``: 16 (``matrix``, row-major), 7
        (``xyz_quat_xyzw``, ``xyz_quat_wxyz``) or 6 (``xyz_rotvec``, ``xyz_euler``).
    format : str
        One of :data:`POSE_FORMATS`.
    unit : {"m", "mm"}
        Unit of the row's translation; the result is in mm.
    angles : {"rad", "deg"}
        Unit of the angles of ``xyz_rotvec`` (axis × angle) and ``xyz_euler``.
    euler : str, optional
        scipy's sequence for ``xyz_euler`` (``"xyz"`` extrinsic, ``"XYZ"`` intrinsic, …); only with that format.
    name : str
        How messages name the row (the loader passes the file, row and line).

    Returns
    -------
    T : ndarray, shape (4, 4)
        The transform the row describes (source frame → destination frame of the file), translation in mm.

    Raises
    ------
    ValueError
        Bad options; a wrong number of values or non-finite values; a ``matrix`` row whose last row is not
        (0, 0, 0, 1), whose rotation block is a reflection or not orthonormal within 1e-4 (within it, the
        nearest rotation is used); a quaternion with |‖q‖ − 1| > 1e-3 (within it, normalised); a rotation
        vector of norm > 2π or an Euler angle beyond ±2π (degrees read as radians?).
    """
    check_pose_options(format=format, unit=unit, angles=angles, euler=euler)
    columns = POSE_COLUMNS[format]
    try:
        v = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {len(columns)} numbers for format {format!r}, got {values!r}") from None
    if v.shape != (len(columns),):
        raise ValueError(f"{name}: expected {len(columns)} numbers for format {format!r} ({', '.join(columns)}), "
                         f"got {v.size}")
    bad = [f"{c} = {x}" for c, x in zip(columns, v) if not math.isfinite(x)]
    if bad:
        raise ValueError(f"{name}: expected finite numbers, got {', '.join(bad)}")
    T = np.eye(4)
    if format == "matrix":
        M = v.reshape(4, 4)
        T[:3, :3] = _rotation_from_block(M, name)
        T[:3, 3] = M[:3, 3]
    else:
        T[:3, :3] = _rotation_from_numbers(v[3:], format=format, degrees=angles == "deg", euler=euler, name=name)
        T[:3, 3] = v[:3]
    T[:3, 3] *= UNIT_SCALES_MM[unit]
    return T


def row_from_transform(T: ArrayLike, *, format: str, unit: str = "mm", angles: str = "rad",
                       euler: str | None = None) -> list[float]:
    """The pose row (numbers in the order of ``POSE_COLUMNS[format]``) of a transform `T` in mm, shape (4, 4).

    The inverse of :func:`transform_from_row` (quaternions come out with scipy's sign choice).
    """
    check_pose_options(format=format, unit=unit, angles=angles, euler=euler)
    T = check_transform(T, "T").copy()
    T[:3, 3] /= UNIT_SCALES_MM[unit]
    if format == "matrix":
        return [float(x) for x in T.ravel()]
    rotation = Rotation.from_matrix(T[:3, :3])
    degrees = angles == "deg"
    if format == "xyz_quat_xyzw":
        r = rotation.as_quat()
    elif format == "xyz_quat_wxyz":
        r = rotation.as_quat()[[3, 0, 1, 2]]
    elif format == "xyz_rotvec":
        r = rotation.as_rotvec(degrees=degrees)
    else:
        r = rotation.as_euler(euler, degrees=degrees)
    return [float(x) for x in np.concatenate([T[:3, 3], r])]


# --- OpenCV FileStorage YAML ------------------------------------------------------------------------------

class _MatrixNode(dict):
    """An ``!!opencv-matrix`` mapping, converted to an array once its key is known (for messages)."""


class _FileStorageLoader(yaml.SafeLoader):
    """PyYAML's safe loader plus OpenCV's ``!!opencv-matrix`` and ``!!opencv-nd-matrix`` tags."""


def _construct_matrix(loader: yaml.SafeLoader, node: yaml.Node) -> _MatrixNode:
    return _MatrixNode(loader.construct_mapping(node, deep=True))


_FileStorageLoader.add_constructor("tag:yaml.org,2002:opencv-matrix", _construct_matrix)
_FileStorageLoader.add_constructor("tag:yaml.org,2002:opencv-nd-matrix", _construct_matrix)


def _matrix_from_node(node: Mapping, where: str) -> Array:
    """Array from a ``rows, cols, data`` (or ``sizes, data``) mapping; `where` names it in messages."""
    shape = tuple(node["sizes"]) if "sizes" in node else (node.get("rows"), node.get("cols"))
    if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 1 for s in shape):
        raise DatasetError(f"{where}: expected positive integer 'rows' and 'cols' (or 'sizes'), got {shape}")
    data = node.get("data")
    data = [data] if isinstance(data, (int, float, str)) else data
    try:  # float() also reads '1e-05', which YAML 1.1 leaves a string (its floats need a dot)
        values = [float(x) for x in data]
    except (TypeError, ValueError):
        raise DatasetError(f"{where}: expected 'data', a list of numbers, got {data!r}") from None
    if len(values) != math.prod(shape):
        raise DatasetError(f"{where}: expected {' × '.join(map(str, shape))} = {math.prod(shape)} values in 'data', got {len(values)}")
    return np.array(values).reshape(shape)


def _convert_nodes(value: object, where: str) -> object:
    if isinstance(value, _MatrixNode) or (isinstance(value, dict) and {"rows", "cols", "data"} <= set(value)):
        return _matrix_from_node(value, where)
    if isinstance(value, dict):
        return {k: _convert_nodes(v, f"{where}.{k}") for k, v in value.items()}
    return value


def read_opencv_yaml(path: str | os.PathLike) -> dict:
    """The top-level mapping of an OpenCV FileStorage YAML file, matrices as ndarrays.

    Reads what ``cv::FileStorage`` writes (a ``%YAML:1.0`` first line in OpenCV 4, ``%YAML 1.2`` in OpenCV 5,
    then ``!!opencv-matrix`` nodes of ``rows``, ``cols``, ``dt``, ``data``) with PyYAML, without OpenCV; untagged
    ``rows, cols, data`` mappings (ROS's ``camera_info`` YAML) are read as matrices too.

    Raises
    ------
    DatasetError
        The file cannot be read, is not YAML, is not a mapping, or holds a matrix whose data do not fit its size.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: cannot read the OpenCV FileStorage file: {exc}") from None
    if lines and lines[0].startswith("%YAML"):
        lines[0] = ""  # OpenCV 4's '%YAML:1.0' is not YAML; blanking the line keeps line numbers in messages
    try:
        doc = yaml.load("\n".join(lines), Loader=_FileStorageLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise DatasetError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise DatasetError(f"{path}: expected a mapping of names to values, got {type(doc).__name__}")
    return {k: _convert_nodes(v, f"{path}: key '{k}'") for k, v in doc.items()}


def camera_from_opencv_yaml(path: str | os.PathLike) -> dict:
    """Intrinsics ``{fx, fy, cx, cy, dist[, width, height]}`` from an OpenCV calibration file.

    Keys read: ``camera_matrix`` (3 × 3, required), ``distortion_coefficients`` (optional, OpenCV's order
    k1, k2, p1, p2[, k3, …]; absent = no distortion), ``image_width`` and ``image_height`` (optional).

    Raises
    ------
    DatasetError
        A missing or malformed ``camera_matrix`` (skew, or a last row other than (0, 0, 1)) or distortion vector.
    """
    doc = read_opencv_yaml(path)
    K = doc.get("camera_matrix")
    if K is None:
        raise DatasetError(f"{path}: expected a key 'camera_matrix' (an !!opencv-matrix, 3 × 3), got keys {sorted(doc)}")
    if not isinstance(K, np.ndarray) or K.shape != (3, 3):
        raise DatasetError(f"{path}: key 'camera_matrix': expected a 3 × 3 matrix, got {K!r}")
    if not (np.allclose(K[2], [0, 0, 1], atol=1e-9) and abs(K[1, 0]) < 1e-9 and abs(K[0, 1]) < 1e-9):
        raise DatasetError(f"{path}: key 'camera_matrix': expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew), got {K.tolist()}")
    out: dict = {"fx": float(K[0, 0]), "fy": float(K[1, 1]), "cx": float(K[0, 2]), "cy": float(K[1, 2])}
    dist = doc.get("distortion_coefficients")
    if dist is not None:
        if not isinstance(dist, np.ndarray) or min(dist.shape) != 1:
            raise DatasetError(f"{path}: key 'distortion_coefficients': expected a 1 × k or k × 1 matrix, got {dist!r}")
        out["dist"] = [float(x) for x in dist.ravel()]
    for key, field in (("image_width", "width"), ("image_height", "height")):
        if key in doc:
            out[field] = doc[key]
    return out


# --- writing a data set -----------------------------------------------------------------------------------

def _toml_value(value: object) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise ValueError(f"TOML value: expected a finite number, got {value}")
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # JSON's string escapes are valid in TOML basic strings
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"TOML value: expected a number, string, bool or list, got {type(value).__name__}")


def toml_from_dict(doc: Mapping) -> str:
    """TOML text of a mapping of scalars and one level of tables (what ``dataset.toml`` needs)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in doc.items() if not isinstance(v, Mapping)]
    for k, table in doc.items():
        if isinstance(table, Mapping):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in table.items()]
    return "\n".join(lines) + "\n"


def write_dataset(out_dir: str | os.PathLike, *, setup: str, target: Mapping, poses: Mapping,
                  rows: Sequence[tuple[str, Sequence[float]]], camera: Mapping | None = None,
                  touch: Mapping | None = None, description: str | None = None, overwrite: bool = False,
                  robot: Mapping | None = None) -> Path:
    """Write ``dataset.toml`` and the pose file into `out_dir`; return `out_dir`.

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
    target, camera, touch, robot : mapping
        The ``[target]``, ``[camera]`` (None: omitted, the intrinsics are calibrated), ``[touch]`` and ``[robot]``
        (the arm's figures: ``repeatability_mm``, ``jitter_deg``) tables.
    poses : mapping
        The ``[poses]`` table without ``file`` (``format``, ``unit``, ``frame``, ``angles``, ``euler``);
        ``file`` defaults to ``"poses.csv"``.
    rows : sequence of (str, sequence of float)
        Per view, the image path relative to `out_dir` (POSIX separators) and the pose numbers in the order
        of ``POSE_COLUMNS[poses["format"]]``, written with full precision.
    overwrite : bool
        Replace an existing ``dataset.toml``; otherwise refuse with ``FileExistsError``.

    The values are not validated here: read the folder back with :func:`handeye.realdata.dataset.load_dataset`.
    """
    out_dir = Path(out_dir)
    if (out_dir / "dataset.toml").exists() and not overwrite:
        raise FileExistsError(f"`out_dir`: {out_dir / 'dataset.toml'} exists; pass overwrite=True to replace it")
    out_dir.mkdir(parents=True, exist_ok=True)
    poses = {"file": "poses.csv", **poses}
    doc: dict = {"setup": setup}
    if description is not None:
        doc["description"] = description
    doc["target"] = dict(target)
    if camera is not None:
        doc["camera"] = dict(camera)
    doc["poses"] = poses
    if touch is not None:
        doc["touch"] = dict(touch)
    if robot is not None:
        doc["robot"] = dict(robot)
    with open(out_dir / poses["file"], "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["image", *POSE_COLUMNS.get(poses.get("format"), ())])
        writer.writerows([image, *(repr(float(x)) for x in values)] for image, values in rows)
    (out_dir / "dataset.toml").write_text(toml_from_dict(doc), encoding="utf-8")
    return out_dir


def _place_images(sources: Sequence[Path], out_dir: Path, copy_images: bool) -> list[str]:
    """Image paths relative to `out_dir`: copies in ``out_dir/images/`` or relative references to the originals."""
    if not copy_images:
        return [Path(os.path.relpath(src.resolve(), out_dir.resolve())).as_posix() for src in sources]
    seen: dict[str, Path] = {}
    for src in sources:
        if src.name in seen and seen[src.name].resolve() != src.resolve():
            raise DatasetError(f"images {seen[src.name]} and {src}: expected distinct file names to copy into "
                               f"{out_dir / 'images'}, got the same name twice (pass copy_images=False)")
        seen[src.name] = src
    (out_dir / "images").mkdir(parents=True, exist_ok=True)
    for src in sources:
        shutil.copy2(src, out_dir / "images" / src.name)
    return [f"images/{src.name}" for src in sources]


def _load_yaml(path: Path, what: str) -> object:
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: cannot read the {what}: {exc}") from None
    except yaml.YAMLError as exc:
        raise DatasetError(f"{path}: the {what} is not valid YAML: {exc}") from None


def _numbers_from_mapping(doc: object, keys: Sequence[str], path: Path, what: str) -> list[float]:
    if not isinstance(doc, dict):
        raise DatasetError(f"{path}: expected a {what}, a mapping with keys {', '.join(keys)}, got {type(doc).__name__}")
    missing = [k for k in keys if k not in doc]
    if missing:
        raise DatasetError(f"{path}: expected keys {', '.join(keys)} ({what}), missing {', '.join(missing)}")
    bad = [f"{k} = {doc[k]!r}" for k in keys if isinstance(doc[k], bool) or not isinstance(doc[k], (int, float))]
    if bad:
        raise DatasetError(f"{path}: expected numbers ({what}), got {', '.join(bad)}")
    return [float(doc[k]) for k in keys]


# --- ROS-Industrial industrial_calibration ----------------------------------------------------------------

def target_from_ros_industrial(cal_data_yaml: str | os.PathLike) -> dict:
    """A ``[target]`` table for the ``target_finder`` of a ROS-I ``cal_data.yaml`` (circle grids, spacing in m).

    ``ModifiedCircleGridTargetFinder`` marks its origin with one larger dot; OpenCV's symmetric circle-grid
    detector does not, so the order it reports may be turned with respect to ROS-I's.
    """
    path = Path(cal_data_yaml)
    finder = (_load_yaml(path, "ROS-Industrial cal_data.yaml") or {}).get("target_finder")
    numbers = _numbers_from_mapping(finder, ("rows", "cols", "spacing"), path, "target_finder")
    if not isinstance(finder.get("type"), str) or "CircleGrid" not in finder["type"]:
        raise DatasetError(f"{path}: key 'target_finder.type': expected a circle-grid finder, got {finder.get('type')!r}")
    rows, cols, spacing_m = numbers
    return {"type": "circles", "grid": [int(cols), int(rows)], "spacing_mm": spacing_m * 1000.0}


def camera_from_ros_industrial(cal_data_yaml: str | os.PathLike) -> dict | None:
    """The ``intrinsics`` (fx, fy, cx, cy; no distortion) of a ROS-I ``cal_data.yaml`` as a ``[camera]`` table, or None."""
    path = Path(cal_data_yaml)
    intrinsics = (_load_yaml(path, "ROS-Industrial cal_data.yaml") or {}).get("intrinsics")
    if intrinsics is None:
        return None
    return dict(zip(("fx", "fy", "cx", "cy"), _numbers_from_mapping(intrinsics, ("fx", "fy", "cx", "cy"), path, "intrinsics")))


def dataset_from_ros_industrial(cal_data_yaml: str | os.PathLike, *, target: Mapping, out_dir: str | os.PathLike,
                                camera: Mapping | None = None, setup: str | None = None,
                                copy_images: bool = True, overwrite: bool = False) -> Path:
    """Write a data set folder from ROS-Industrial ``industrial_calibration``'s ``cal_data.yaml``.

    ``cal_data.yaml`` lists ``data: [{pose: poses/N.yaml, image: images/N.png}, …]`` (paths relative to it); each
    pose file holds ``x y z`` (m) and ``qx qy qz qw`` of the tool flange in the robot base frame, so the rows are
    written as ``xyz_quat_xyzw``, ``unit = "m"``, ``frame = "gripper2base"``, in the order of ``data``.

    Parameters
    ----------
    target : mapping
        The ``[target]`` table (see :func:`target_from_ros_industrial` for the file's own circle grid).
    out_dir : path
        Folder to write (created); must not hold a ``dataset.toml`` unless `overwrite`.
    camera : mapping, optional
        The ``[camera]`` table; None omits it (intrinsics calibrated from the images).  ROS-I's nominal
        intrinsics: :func:`camera_from_ros_industrial`.
    setup : {"eye_in_hand", "eye_to_hand"}, optional
        Default: from the file's ``static_camera`` (false → eye_in_hand, true → eye_to_hand).
    copy_images : bool
        Copy the images into ``out_dir/images/`` (default) or reference the originals by a relative path.

    Returns
    -------
    Path
        `out_dir`, to read with :func:`handeye.realdata.dataset.load_dataset`.
    """
    path = Path(cal_data_yaml)
    doc = _load_yaml(path, "ROS-Industrial cal_data.yaml")
    entries = doc.get("data") if isinstance(doc, dict) else None
    if not isinstance(entries, list) or not entries:
        raise DatasetError(f"{path}: expected a key 'data', a list of {{pose: …, image: …}} entries, got {entries!r}")
    images, values = [], []
    for k, entry in enumerate(entries, 1):
        if not isinstance(entry, dict) or not isinstance(entry.get("pose"), str) or not isinstance(entry.get("image"), str):
            raise DatasetError(f"{path}: data entry {k}: expected a mapping with string keys 'pose' and 'image', got {entry!r}")
        pose_path, image_path = path.parent / entry["pose"], path.parent / entry["image"]
        values.append(_numbers_from_mapping(_load_yaml(pose_path, "ROS-Industrial pose file"),
                                            ("x", "y", "z", "qx", "qy", "qz", "qw"), pose_path, "a pose in m and a quaternion"))
        if not image_path.is_file():
            raise DatasetError(f"{path}: data entry {k}: expected the image {image_path} to exist, it does not")
        images.append(image_path)
    if setup is None:
        static = doc.get("static_camera")
        if not isinstance(static, bool):
            raise DatasetError(f"{path}: key 'static_camera': expected true or false to infer the setup, got {static!r}; pass setup=")
        setup = "eye_to_hand" if static else "eye_in_hand"
    out_dir = Path(out_dir)
    rows = list(zip(_place_images(images, out_dir, copy_images), values))
    return write_dataset(out_dir, setup=setup, target=target, camera=camera, rows=rows, overwrite=overwrite,
                         poses={"format": "xyz_quat_xyzw", "unit": "m", "frame": "gripper2base"},
                         description=f"Converted from ROS-Industrial industrial_calibration data {path.resolve()}")


# --- ViSP -------------------------------------------------------------------------------------------------

def pose_vector_from_visp_file(path: str | os.PathLike) -> list[float]:
    """ViSP's ``vpPoseVector`` ``[tx, ty, tz, θux, θuy, θuz]`` (m, rad) from a ``.yaml`` or ``.txt`` file.

    ``vpPoseVector::saveYAML`` writes ``rows: 6``, ``cols: 1``, ``data: [[tx], [ty], …]`` after an optional
    header; the ``.txt`` form holds the 6 numbers separated by white space (``#`` lines, brackets ignored).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: cannot read the ViSP pose file: {exc}") from None
    if path.suffix.lower() in (".yaml", ".yml"):
        lines = text.splitlines()
        start = next((i for i, line in enumerate(lines) if line.startswith("rows:")), None)
        if start is None:
            raise DatasetError(f"{path}: expected a vpPoseVector YAML file with 'rows: 6', 'cols: 1', 'data:', found no 'rows:' line")
        try:
            node = yaml.safe_load("\n".join(lines[start:]))
        except yaml.YAMLError as exc:
            raise DatasetError(f"{path}: not valid YAML: {exc}") from None
        if not isinstance(node, dict):
            raise DatasetError(f"{path}: expected 'rows', 'cols' and 'data' keys, got {node!r}")
        data = node.get("data")
        flat = [x for row in data for x in (row if isinstance(row, list) else [row])] if isinstance(data, list) else data
        values = _matrix_from_node({**node, "data": flat}, f"{path}").ravel()
    else:
        tokens = " ".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))
        try:
            values = np.array([float(t) for t in tokens.replace("[", " ").replace("]", " ").replace(",", " ").split()])
        except ValueError as exc:
            raise DatasetError(f"{path}: expected 6 numbers tx ty tz θux θuy θuz, got a non-number: {exc}") from None
    if values.size != 6:
        raise DatasetError(f"{path}: expected 6 numbers (tx ty tz in m, θux θuy θuz in rad), got {values.size}")
    return [float(x) for x in values]


def _regex_from_pattern(pattern: str) -> re.Pattern:
    """``'pose_rPe_%d.yaml'`` → a regex capturing the index (``%d`` or ``%0Nd``), as ViSP's ``vpIoTools::getIndex``."""
    parts = re.split(r"%0?\d*d", pattern)
    if len(parts) != 2:
        raise ValueError(f"pattern {pattern!r}: expected one %d (or %0Nd) for the view index, got {len(parts) - 1}")
    return re.compile(re.escape(parts[0]) + r"(\d+)" + re.escape(parts[1]) + r"\Z")


def dataset_from_visp(data_dir: str | os.PathLike, *, target: Mapping, out_dir: str | os.PathLike, setup: str,
                      camera: Mapping | None = None, pose_pattern: str = "pose_rPe_%d.yaml",
                      image_pattern: str = "image-%d.png", copy_images: bool = True, overwrite: bool = False) -> Path:
    """Write a data set folder from ViSP's hand-eye acquisition files.

    ViSP's acquisition apps (``visp-acquire-franka-calib-data``, ``visp-acquire-universal-robots-calib-data``)
    save per view an image and a ``vpPoseVector`` file: the end-effector pose in the robot base frame (``rPe``,
    OpenCV's gripper2base), ``[tx ty tz θux θuy θuz]`` in m and rad (axis-angle), named e.g.
    ``franka_image-<k>.png`` and ``franka_pose_rPe_<k>.yaml`` (``pose_fPe_<k>.yaml`` in older releases).  The
    ``visp-compute-eye-in-hand-calibration`` app pairs them by index ``<k>`` as here.

    Parameters
    ----------
    data_dir : path
        Folder holding the pose files and images.
    target, camera : mapping
        The ``[target]`` and ``[camera]`` tables (ViSP's XML camera files are not read: pass the numbers).
    setup : {"eye_in_hand", "eye_to_hand"}
    pose_pattern, image_pattern : str
        File names with ``%d`` (or ``%04d``) for the view index; a ``.txt`` pose file holds the 6 numbers.
    copy_images : bool
        As in :func:`dataset_from_ros_industrial`.

    Returns
    -------
    Path
        `out_dir`, to read with :func:`handeye.realdata.dataset.load_dataset`.

    Raises
    ------
    DatasetError
        No pose file matches `pose_pattern`, a pose file without its image, or a malformed pose file.

    References
    ----------
    ViSP tutorial "Tutorial: Camera eye-in-hand extrinsic calibration",
    https://visp-doc.inria.fr/doxygen/visp-daily/tutorial-calibration-extrinsic-eye-in-hand.html, and
    ``apps/calibration/hand-eye/visp-compute-eye-in-hand-calibration.cpp`` in https://github.com/lagadic/visp.
    """
    data_dir = Path(data_dir)
    regex = _regex_from_pattern(pose_pattern)
    _regex_from_pattern(image_pattern)
    found = sorted((int(m.group(1)), p) for p in data_dir.iterdir() if (m := regex.match(p.name)))
    if not found:
        raise DatasetError(f"{data_dir}: expected pose files named like {pose_pattern!r}, found none")
    images, values = [], []
    for index, pose_path in found:
        image_path = data_dir / (image_pattern % index)
        if not image_path.is_file():
            raise DatasetError(f"{pose_path}: expected its image {image_path.name} (pattern {image_pattern!r}) in {data_dir}, it does not exist")
        values.append(pose_vector_from_visp_file(pose_path))
        images.append(image_path)
    out_dir = Path(out_dir)
    rows = list(zip(_place_images(images, out_dir, copy_images), values))
    return write_dataset(out_dir, setup=setup, target=target, camera=camera, rows=rows, overwrite=overwrite,
                         poses={"format": "xyz_rotvec", "angles": "rad", "unit": "m", "frame": "gripper2base"},
                         description=f"Converted from ViSP pose files {data_dir.resolve() / pose_pattern}")
