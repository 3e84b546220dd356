"""OpenCV FileStorage YAML read without OpenCV: ``!!opencv-matrix`` nodes as arrays, a camera file's intrinsics.

This module owns PyYAML's loader for OpenCV's tags, turning matrix nodes into arrays
(:func:`matrix_from_node`, also used for ViSP's pose files), :func:`read_opencv_yaml` and
:func:`camera_from_opencv_yaml` (the ``[camera] file = "camera.yml"`` of a data set).  Both are re-exported by
:mod:`handeye.realdata.formats`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import yaml

from ..core.validation import Array
from .pose_rows import DatasetError


class _MatrixNode(dict):
    """An ``!!opencv-matrix`` mapping, converted to an array once its key is known (for messages)."""


class _FileStorageLoader(yaml.SafeLoader):
    """PyYAML's safe loader plus OpenCV's ``!!opencv-matrix`` and ``!!opencv-nd-matrix`` tags."""


def _construct_matrix(loader: yaml.SafeLoader, node: yaml.Node) -> _MatrixNode:
    return _MatrixNode(loader.construct_mapping(node, deep=True))


_FileStorageLoader.add_constructor("tag:yaml.org,2002:opencv-matrix", _construct_matrix)
_FileStorageLoader.add_constructor("tag:yaml.org,2002:opencv-nd-matrix", _construct_matrix)


def matrix_from_node(node: Mapping, where: str) -> Array:
    """The array an OpenCV matrix node describes: ``rows, cols, data`` (or ``sizes, data``).

    Parameters
    ----------
    node : mapping
        ``rows`` and ``cols`` (or ``sizes``, a list), positive integers, and ``data``: that many numbers,
        row-major (strings such as ``'1e-05'`` are read as numbers).
    where : str
        How messages name the node (file and key).

    Returns
    -------
    ndarray, shape (rows, cols) or `sizes`

    Raises
    ------
    DatasetError
        A malformed size, non-numeric data or a count of values that does not fit the size.
    """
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
        return matrix_from_node(value, where)
    if isinstance(value, dict):
        return {k: _convert_nodes(v, f"{where}.{k}") for k, v in value.items()}
    return value


def read_opencv_yaml(path: str | os.PathLike) -> dict:
    """The top-level mapping of an OpenCV FileStorage YAML file, matrices as ndarrays.

    Reads what ``cv::FileStorage`` writes (a ``%YAML:1.0`` first line in OpenCV 4, ``%YAML 1.2`` in OpenCV 5,
    then ``!!opencv-matrix`` nodes of ``rows``, ``cols``, ``dt``, ``data``) with PyYAML, without OpenCV; untagged
    ``rows, cols, data`` mappings (ROS's ``camera_info`` YAML) are read as matrices too.

    Parameters
    ----------
    path : str or path-like
        The YAML file.

    Returns
    -------
    dict
        Top-level keys → values; matrices (at any depth) as ndarrays of their ``rows × cols``.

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

    Parameters
    ----------
    path : str or path-like
        An OpenCV FileStorage YAML file (``cv::FileStorage``, ``calibrateCamera``'s samples, ROS ``camera_info``).

    Returns
    -------
    dict
        ``fx, fy, cx, cy`` in pixels, ``dist`` (if the file has it) and ``width, height`` (if it states them):
        the keys of :class:`~handeye.realdata.dataset.CameraSpec`.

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
