"""Writing a data set folder: ``dataset.toml`` as TOML text, the pose file, and the images of a converted set.

This module owns :func:`write_dataset` (what :func:`handeye.realdata.dataset.load_dataset` reads back),
:func:`toml_from_dict` (the small TOML writer it needs: the standard library reads TOML but does not write it)
and :func:`place_images` (the converters' copies or references).  The first two are re-exported by
:mod:`handeye.realdata.formats`.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .pose_rows import POSE_COLUMNS, DatasetError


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
    """TOML text of a mapping of scalars and one level of tables (what ``dataset.toml`` needs).

    Parameters
    ----------
    doc : mapping
        Keys → numbers, strings, booleans or lists of them, or → mappings of those (tables, written after
        the top-level keys).

    Returns
    -------
    str
        The TOML text, one key per line, floats written with full precision (``repr``).

    Raises
    ------
    ValueError, TypeError
        A non-finite number, or a value of another type.
    """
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
    out_dir : str or path-like
        The folder to write (created with its parents).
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
    description : str, optional
        The data set's free-text ``description`` (converters record their source there).
    overwrite : bool
        Replace an existing ``dataset.toml``; otherwise refuse with ``FileExistsError``.

    Returns
    -------
    Path
        `out_dir`.  The values are not validated here: read the folder back with
        :func:`handeye.realdata.dataset.load_dataset`.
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


def place_images(sources: Sequence[Path], out_dir: Path, copy_images: bool) -> list[str]:
    """The images of a converted data set, copied into ``out_dir/images/`` or referenced where they are.

    Parameters
    ----------
    sources : sequence of Path
        The original images, one per view.
    out_dir : Path
        The data set folder.
    copy_images : bool
        Copy them (distinct file names needed) or reference the originals by a path relative to `out_dir`.

    Returns
    -------
    list of str
        Per view, the image path relative to `out_dir` with POSIX separators (the pose file's image column).

    Raises
    ------
    DatasetError
        Two different images of the same file name to copy.
    """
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
