"""The pose file of a data set and its images: the ``[poses]`` table read into images and robot poses.

This module owns reading the pose file (a header row, one row per view; blank and ``#`` lines skipped), the
image references (a column of the file, or ``[poses] images``: a glob or a list), the natural order and the
names of the views (:func:`natural_key`, :func:`view_name_of`), and :func:`poses_from_table`, which turns the
``[poses]`` table into images and ``Ts_gripper2base`` in mm.  :mod:`handeye.realdata.dataset` re-exports the
public names.
"""

from __future__ import annotations

import csv
import math
import os
import re
from pathlib import Path

import numpy as np

from ..core.transforms import invert_transform
from ..core.validation import Array
from .pose_rows import ANGLE_FORMATS, ANGLE_UNITS, POSE_COLUMNS, POSE_FORMATS, UNIT_SCALES_MM, DatasetError, check_euler_sequence, transform_from_row
from .tables import Table

#: What each pose of the file maps: gripper → base, or its inverse.
FRAMES = ("gripper2base", "base2gripper")
#: No arm reaches this far (mm): a longer translation means a unit slip (mm declared as m).
MAX_REACH_MM = 100_000.0


def natural_key(path: str) -> list:
    """Sort key that puts ``img2`` before ``img10``: digit runs compare as numbers.

    :func:`~handeye.realdata.dataset.load_dataset` takes the views in this order of their images' paths
    relative to the folder (:func:`view_name_of`).

    Parameters
    ----------
    path : str
        A path or name, e.g. ``"images/img10.png"``.

    Returns
    -------
    list
        Its text and digit runs alternately (``re.split`` on runs of digits), the digit runs as ints.
    """
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", path)]


def view_name_of(path: Path, root: Path) -> str:
    """The name of a view: its image's path relative to the data set's folder.

    Parameters
    ----------
    path : Path
        The image.
    root : Path
        The data set's folder (holding ``dataset.toml``).

    Returns
    -------
    str
        `path` relative to `root` with ``/`` separators, or the whole path (POSIX form) if it lies outside.
    """
    path = Path(path)
    return path.relative_to(root).as_posix() if path.is_relative_to(root) else path.as_posix()


def _image_path(cell: str, root: Path, where: str, seen: dict[Path, str], label: str) -> Path:
    """Check one image reference (relative, existing, not named before) and return its path; `label` names it in `seen`."""
    if not cell:
        raise DatasetError(f"{where}: expected an image path, got an empty cell")
    if Path(cell).is_absolute():
        raise DatasetError(f"{where}: expected an image path relative to {root}, got the absolute path {cell!r}")
    path = Path(os.path.normpath(root / cell))
    if not path.is_file():
        raise DatasetError(f"{where}: image {cell!r} does not exist (looked for {path})")
    key = path.resolve()
    if key in seen:
        raise DatasetError(f"{where}: image {cell!r} is already named by {seen[key]}; expected one row per view")
    seen[key] = label
    return path


def _listed_images(t: Table, root: Path) -> list[Path] | None:
    """The images of ``[poses] images`` (a glob or a list), or None if the pose file names them."""
    if "images" not in t.doc:
        return None
    value, seen = t.doc["images"], {}
    if isinstance(value, str):
        try:
            matches = [p for p in root.glob(value) if p.is_file()]
        except (ValueError, NotImplementedError):
            raise DatasetError(f"{t.where('images')}: expected a glob relative to {root}, got {value!r}") from None
        cells = sorted((p.relative_to(root).as_posix() for p in matches), key=natural_key)
        if not cells:
            raise DatasetError(f"{t.where('images')}: expected the glob {value!r} to match image files in {root}, it matches none")
    elif isinstance(value, list) and all(isinstance(x, str) for x in value):
        cells = value
    else:
        raise DatasetError(f"{t.where('images')}: expected a glob string or a list of image paths, {t.got(value)}")
    return [_image_path(cell, root, f"{t.where('images')} entry {k}", seen, f"entry {k}") for k, cell in enumerate(cells, 1)]


def _pose_records(path: Path, where_file: str) -> list[tuple[int, list[str]]]:
    """(line number, cells) of the non-blank, non-comment lines of the pose file."""
    if not path.is_file():
        raise DatasetError(f"{where_file}: expected the pose file {path}, it does not exist")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: cannot read the pose file: {exc}") from None
    return [(n, [c.strip() for c in next(csv.reader([line], skipinitialspace=True))])
            for n, line in enumerate(text.splitlines(), 1) if line.strip() and not line.lstrip().startswith("#")]


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _poses_from_file(path: Path, root: Path, *, options: dict, with_images: bool, where_file: str) -> tuple[list[Path], list[Array], list[list[float]]]:
    """Image paths (if the file has an image column), transforms in mm as the file declares them, and the rows' numbers."""
    records = _pose_records(path, where_file)
    fmt = options["format"]
    columns = (["image"] if with_images else []) + list(POSE_COLUMNS[fmt])
    expected_names = ", ".join(columns)
    if not records:
        raise DatasetError(f"{path}: expected a header row ({expected_names}) and one row per view, got an empty file")
    header_line, header = records[0]
    if header and all(_is_number(c) for c in header[1 if with_images else 0:]):
        raise DatasetError(f"{path}: line {header_line}: expected a header row ({expected_names}) first, got numbers {header}")
    if len(header) != len(columns):
        raise DatasetError(f"{path}: line {header_line} (header): expected {len(columns)} columns for format {fmt!r} "
                           f"({expected_names}), got {len(header)}: {header}")
    images, Ts, rows, seen = [], [], [], {}
    for row, (line, cells) in enumerate(records[1:], 1):
        where = f"{path}: row {row} (line {line})"
        if len(cells) != len(columns):
            raise DatasetError(f"{where}: expected {len(columns)} columns for format {fmt!r} ({expected_names}), got {len(cells)}")
        if with_images:
            images.append(_image_path(cells[0], root, where, seen, f"row {row} (line {line})"))
        values = []
        for col, (name, cell) in enumerate(zip(header, cells), 1):
            if with_images and col == 1:
                continue
            if not _is_number(cell):
                raise DatasetError(f"{where}: column {col} ({name!r}): expected a number, got {cell!r}")
            if not math.isfinite(float(cell)):
                raise DatasetError(f"{where}: column {col} ({name!r}): expected a finite number, got {cell!r}")
            values.append(float(cell))
        try:
            T = transform_from_row(values, name=where, **options)
        except ValueError as exc:
            raise DatasetError(str(exc)) from None
        reach = float(np.linalg.norm(T[:3, 3]))
        if reach > MAX_REACH_MM:
            raise DatasetError(f"{where}: expected a translation within {MAX_REACH_MM / 1000:g} m of the base, got "
                               f"{reach / 1000:.4g} m with unit = {options['unit']!r} — is the file in mm?")
        Ts.append(T)
        rows.append(values)
    return images, Ts, rows


def poses_from_table(t: Table, root: Path) -> tuple[list[Path], Array, dict, Array]:
    """Images and robot poses of a data set, from its ``[poses]`` table and the pose file it names.

    Parameters
    ----------
    t : Table
        The ``[poses]`` table (keys of :mod:`handeye.realdata.dataset`'s schema).
    root : Path
        The data set's folder; the pose file and images are relative to it.

    Returns
    -------
    images : list of Path
        One per view, in the pose file's row order (or the order of ``[poses] images``).
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The poses as gripper → base transforms in mm (inverted when the file holds base2gripper); n ≥ 3.
    declared : dict
        What the table said: ``file``, ``format``, ``unit``, ``frame``, ``angles``, ``euler`` (None when unused).
    values : ndarray, shape (n, k)
        The pose file's numbers, one row per view in the order of `images`, as written (the columns of
        ``POSE_COLUMNS[format]``): what :mod:`handeye.realdata.row_readings` reads other ways.

    Raises
    ------
    DatasetError
        Naming the file, the row (and line) or key, what was expected and what arrived.
    """
    t.check_keys(("file", "format", "angles", "euler", "unit", "frame", "images"), ("file", "format", "unit", "frame"))
    fmt = t.enum("format", POSE_FORMATS)
    options = {"format": fmt, "unit": t.enum("unit", tuple(UNIT_SCALES_MM)), "angles": "rad", "euler": None}
    if fmt in ANGLE_FORMATS:
        if "angles" not in t.doc:
            raise DatasetError(f"{t.where()} missing required key 'angles' for format {fmt!r}: expected 'rad' or 'deg'")
        options["angles"] = t.enum("angles", ANGLE_UNITS)
    elif "angles" in t.doc:
        raise DatasetError(f"{t.where('angles')}: only used with formats {', '.join(ANGLE_FORMATS)}, got angles with format {fmt!r}")
    if fmt == "xyz_euler":
        if "euler" not in t.doc:
            raise DatasetError(f"{t.where()} missing required key 'euler' for format 'xyz_euler': expected scipy's sequence, e.g. 'xyz' or 'ZYX'")
        try:
            options["euler"] = check_euler_sequence(t.doc["euler"], t.where("euler"))
        except ValueError as exc:
            raise DatasetError(str(exc)) from None
    elif "euler" in t.doc:
        raise DatasetError(f"{t.where('euler')}: only used with format 'xyz_euler', got euler with format {fmt!r}")
    frame = t.enum("frame", FRAMES)
    rel = t.string("file")
    listed = _listed_images(t, root)
    images, Ts, rows = _poses_from_file(root / rel, root, options=options, with_images=listed is None, where_file=t.where("file"))
    if listed is not None:
        if len(listed) != len(Ts):
            raise DatasetError(f"{root / rel}: expected one pose row per listed image ({len(listed)} from {t.where('images')}), "
                               f"got {len(Ts)} rows")
        images = listed
    if len(Ts) < 3:
        raise DatasetError(f"{root / rel}: expected at least 3 views (hand-eye calibration needs ≥ 2 motions), got {len(Ts)}")
    Ts_arr = np.array(Ts)
    if frame == "base2gripper":
        Ts_arr = np.array([invert_transform(T) for T in Ts_arr])
    declared = {"file": rel, "format": fmt, "unit": options["unit"], "frame": frame,
                "angles": options["angles"] if fmt in ANGLE_FORMATS else None, "euler": options["euler"]}
    return images, Ts_arr, declared, np.array(rows)
