"""Converters: a data set folder written from what ROS-Industrial's and ViSP's hand-eye tools record.

:func:`dataset_from_ros_industrial` reads ROS-Industrial ``industrial_calibration``'s ``cal_data.yaml`` (and
:func:`target_from_ros_industrial`, :func:`camera_from_ros_industrial` its target and nominal intrinsics);
:func:`dataset_from_visp` reads ViSP's per-view ``pose_rPe_<k>.yaml`` files
(:func:`pose_vector_from_visp_file`).  They copy the images into ``out_dir/images/`` by default, so the folder
is self-contained; ``copy_images=False`` references the originals by a path relative to `out_dir` instead.
The pose numbers are written exactly as read (in the source's units and parametrisation, declared in
``dataset.toml``), so the new folder can be checked against the original line by line.  This module owns the
two converters and their readers; every name is re-exported by :mod:`handeye.realdata.formats`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import yaml

from .filestorage import matrix_from_node
from .pose_rows import DatasetError
from .writing import place_images, write_dataset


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

    Parameters
    ----------
    cal_data_yaml : str or path-like
        The ``cal_data.yaml`` file; its ``target_finder`` holds ``type``, ``rows``, ``cols``, ``spacing`` (m).

    Returns
    -------
    dict
        ``{"type": "circles", "grid": [cols, rows], "spacing_mm": …}``.

    Raises
    ------
    DatasetError
        A missing or malformed ``target_finder``, or a finder that is not a circle grid.
    """
    path = Path(cal_data_yaml)
    finder = (_load_yaml(path, "ROS-Industrial cal_data.yaml") or {}).get("target_finder")
    numbers = _numbers_from_mapping(finder, ("rows", "cols", "spacing"), path, "target_finder")
    if not isinstance(finder.get("type"), str) or "CircleGrid" not in finder["type"]:
        raise DatasetError(f"{path}: key 'target_finder.type': expected a circle-grid finder, got {finder.get('type')!r}")
    rows, cols, spacing_m = numbers
    return {"type": "circles", "grid": [int(cols), int(rows)], "spacing_mm": spacing_m * 1000.0}


def camera_from_ros_industrial(cal_data_yaml: str | os.PathLike) -> dict | None:
    """The nominal intrinsics of a ROS-I ``cal_data.yaml`` as a ``[camera]`` table.

    Parameters
    ----------
    cal_data_yaml : str or path-like
        The ``cal_data.yaml`` file; its optional ``intrinsics`` hold ``fx, fy, cx, cy`` (pixels).

    Returns
    -------
    dict or None
        ``{"fx", "fy", "cx", "cy"}`` (no distortion: the file gives none), or None without ``intrinsics``.
    """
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
    cal_data_yaml : str or path-like
        The ``cal_data.yaml`` file; the pose files and images it lists are relative to its folder.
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
    overwrite : bool
        Replace an existing ``dataset.toml`` in `out_dir`.

    Returns
    -------
    Path
        `out_dir`, to read with :func:`handeye.realdata.dataset.load_dataset`.

    References
    ----------
    ROS-Industrial ``industrial_calibration``, https://github.com/ros-industrial/industrial_calibration
    (the ``cal_data.yaml`` of its test data sets).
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
    rows = list(zip(place_images(images, out_dir, copy_images), values))
    return write_dataset(out_dir, setup=setup, target=target, camera=camera, rows=rows, overwrite=overwrite,
                         poses={"format": "xyz_quat_xyzw", "unit": "m", "frame": "gripper2base"},
                         description=f"Converted from ROS-Industrial industrial_calibration data {path.resolve()}")


# --- ViSP -------------------------------------------------------------------------------------------------

def pose_vector_from_visp_file(path: str | os.PathLike) -> list[float]:
    """ViSP's ``vpPoseVector`` ``[tx, ty, tz, θux, θuy, θuz]`` (m, rad) from a ``.yaml`` or ``.txt`` file.

    ``vpPoseVector::saveYAML`` writes ``rows: 6``, ``cols: 1``, ``data: [[tx], [ty], …]`` after an optional
    header; the ``.txt`` form holds the 6 numbers separated by white space (``#`` lines, brackets ignored).

    Parameters
    ----------
    path : str or path-like
        A ``.yaml``/``.yml`` or ``.txt`` pose file (e.g. ``pose_rPe_3.yaml``).

    Returns
    -------
    list of float
        ``[tx, ty, tz, θux, θuy, θuz]``: translation in m, axis × angle in rad, as written.

    Raises
    ------
    DatasetError
        An unreadable file, malformed YAML or another count than 6 numbers.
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
        values = matrix_from_node({**node, "data": flat}, f"{path}").ravel()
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
    out_dir : path
        Folder to write (created); must not hold a ``dataset.toml`` unless `overwrite`.
    setup : {"eye_in_hand", "eye_to_hand"}
    pose_pattern, image_pattern : str
        File names with ``%d`` (or ``%04d``) for the view index; a ``.txt`` pose file holds the 6 numbers.
    copy_images, overwrite : bool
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
    rows = list(zip(place_images(images, out_dir, copy_images), values))
    return write_dataset(out_dir, setup=setup, target=target, camera=camera, rows=rows, overwrite=overwrite,
                         poses={"format": "xyz_rotvec", "angles": "rad", "unit": "m", "frame": "gripper2base"},
                         description=f"Converted from ViSP pose files {data_dir.resolve() / pose_pattern}")
