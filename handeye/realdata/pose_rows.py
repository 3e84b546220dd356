"""Pose rows ↔ transforms: the numbers a pose file holds for one view, read into a transform and written back.

A pose row is what a robot controller or a calibration tool writes for one view: a translation and a
rotation in one of :data:`POSE_FORMATS`.  :func:`transform_from_row` turns it into a homogeneous transform in
millimetres, :func:`row_from_transform` goes back.  Rotations go through
:class:`scipy.spatial.transform.Rotation` (quaternions, rotation vectors, Euler angles); nothing here
hand-writes a rotation parametrisation.  This module owns the pose rows, their options and tolerances, and
:class:`DatasetError`, the error of every malformed user file (the other file-format modules import it from
here); :mod:`handeye.realdata.formats` gathers every file-format name.
"""

from __future__ import annotations

import math

import numpy as np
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
    """`seq`, checked to be a scipy Euler sequence: 3 of ``x y z`` (extrinsic) or ``X Y Z`` (intrinsic), no axis twice in a row.

    Parameters
    ----------
    seq : object
        The sequence to check, e.g. ``"xyz"``, ``"ZYX"``, ``"zyz"``.
    name : str
        How the message names it (the loader passes the file and key).

    Returns
    -------
    str
        `seq`.

    Raises
    ------
    ValueError
        Naming `name`, what is expected and what arrived.
    """
    if (not isinstance(seq, str) or len(seq) != 3 or not (set(seq) <= set("xyz") or set(seq) <= set("XYZ"))
            or seq[0] == seq[1] or seq[1] == seq[2]):
        raise ValueError(f"{name}: expected scipy's Euler sequence, 3 letters of 'xyz' (lower case: extrinsic, "
                         f"fixed axes) or of 'XYZ' (upper case: intrinsic, moving axes), no axis twice in a row "
                         f"(e.g. 'xyz', 'ZYX', 'zyz'), got {seq!r}")
    return seq


def check_pose_options(*, format: str, unit: str, angles: str, euler: str | None) -> None:
    """Validate the options that say how a pose row is to be read (see :func:`transform_from_row`).

    Parameters
    ----------
    format : str
        One of :data:`POSE_FORMATS`.
    unit : {"m", "mm"}
        Unit of the translations.
    angles : {"rad", "deg"}
        Unit of the angles (read by ``xyz_rotvec`` and ``xyz_euler`` only).
    euler : str or None
        scipy's Euler sequence with ``xyz_euler``; None with any other format.

    Raises
    ------
    ValueError
        Naming the option, what is expected and what arrived.
    """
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
        column_major = np.allclose(M[:, 3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-9)
        raise ValueError(f"{name}: expected the last matrix row (T30, T31, T32, T33) = (0, 0, 0, 1), got {M[3].tolist()}"
                         + (" — the translation is in the last row: the file is written column-major (T00, T10, T20, T30, "
                            "T01, …); write each matrix row-major (T00, T01, T02, T03 first), as format 'matrix' reads it"
                            if column_major else ""))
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
    """The pose row of a transform: the inverse of :func:`transform_from_row`.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        A rigid transform, translation in mm.
    format : str
        One of :data:`POSE_FORMATS`.
    unit : {"m", "mm"}
        Unit of the row's translation.
    angles : {"rad", "deg"}
        Unit of the angles of ``xyz_rotvec`` and ``xyz_euler``.
    euler : str, optional
        scipy's sequence, with ``xyz_euler`` only.

    Returns
    -------
    list of float
        The numbers in the order of ``POSE_COLUMNS[format]`` (quaternions with scipy's sign choice).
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

