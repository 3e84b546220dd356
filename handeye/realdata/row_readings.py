"""Every reading of a pose file's numbers a user can get wrong, and the rotations and transforms each gives.

A pose file's numbers (:data:`~handeye.realdata.pose_rows.POSE_COLUMNS`) can be read more ways than the one
``[poses]`` declares: the frame (gripper2base or base2gripper), the unit of the translations, and — derived from
the raw numbers of the file's format only — the rotation: for six numbers (``xyz_rotvec``, ``xyz_euler``) a
rotation vector or one of the 24 Euler sequences (12 axis orders, extrinsic lower case or intrinsic upper case,
scipy's spelling) in radians or degrees; for seven, the quaternion order (xyzw or wxyz); for sixteen, the rotation
block row-major or column-major.  A quaternion file cannot be Euler angles, so each format has its own set
(:func:`rotation_readings_of`).  :class:`PoseReading` is one reading, named by the ``[poses]`` lines that give it
(:meth:`PoseReading.name_from`, :meth:`PoseReading.fix_from`).  Rotations go through scipy; nothing here
hand-writes a parametrisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.transforms import invert_transforms
from ..core.validation import Array
from .pose_rows import QUATERNION_NORM_TOL, UNIT_SCALES_MM

#: The 12 axis orders of Euler angles (6 Tait–Bryan, 6 proper); scipy reads lower case as extrinsic, upper as intrinsic.
EULER_ORDERS = tuple(a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c)
#: Every Euler sequence a user might have meant: the 12 orders, extrinsic and intrinsic.
EULER_SEQUENCES = EULER_ORDERS + tuple(s.upper() for s in EULER_ORDERS)
#: The largest angle (rad) an Euler angle or a rotation vector's norm may have in a plausible reading, as the loader allows.
MAX_ANGLE_RAD = 2 * math.pi + 1e-9

#: What each setting of ``[poses]`` changes, in the words of a reading's name.
_CHANGE_WORDS = {"frame": "inverted", "unit": "other unit", "euler": "other Euler sequence",
                 "angles": "other angle unit", "matrix_order": "rotation blocks column-major"}
_FORMAT_WORDS = {"xyz_rotvec": "a rotation vector", "xyz_euler": "Euler angles", "xyz_quat_xyzw": "other quaternion order",
                 "xyz_quat_wxyz": "other quaternion order"}


@dataclass(frozen=True)
class PoseReading:
    """One way of reading a pose file's numbers: its ``[poses]`` settings (and the matrix order, no setting).

    Attributes
    ----------
    format : str
        One of :data:`~handeye.realdata.pose_rows.POSE_FORMATS`.
    unit : {"m", "mm"}
        Unit of the translations.
    frame : {"gripper2base", "base2gripper"}
        What each pose maps.
    angles : {"rad", "deg"} or None
        Unit of the angles (``xyz_rotvec``, ``xyz_euler``; None otherwise).
    euler : str or None
        scipy's Euler sequence (``xyz_euler``; None otherwise).
    matrix_order : {"row", "column"} or None
        How a ``matrix`` row's rotation block is laid out (``"column"`` is no ``[poses]`` setting: the file must
        be rewritten); None for the other formats.
    """

    format: str
    unit: str
    frame: str
    # the settings of the rotation only: a motion's angle does not depend on the unit or the frame (relative_angles)
    angles: str | None = None
    euler: str | None = None
    matrix_order: str | None = None

    def settings(self) -> dict[str, str | None]:
        """The reading's settings by ``[poses]`` key (and ``matrix_order``)."""
        return {"frame": self.frame, "unit": self.unit, "format": self.format, "angles": self.angles, "euler": self.euler,
                "matrix_order": self.matrix_order}

    def described(self) -> str:
        """The reading's ``[poses]`` settings as the user reads them, e.g. ``"format = 'xyz_euler', euler = 'XYZ', angles = 'deg', unit = 'm', frame = 'gripper2base'"``."""
        shown = {k: v for k, v in self.settings().items() if v is not None and k != "matrix_order"}
        order = ["format", "euler", "angles", "unit", "frame"]
        text = ", ".join(f"{k} = {shown[k]!r}" for k in order if k in shown)
        return text + (", rotation blocks column-major" if self.matrix_order == "column" else "")

    def changes_from(self, declared: PoseReading) -> dict[str, tuple[str | None, str | None]]:
        """The settings that differ from `declared`'s, as (declared value, this reading's value), in :meth:`settings` order."""
        mine, theirs = self.settings(), declared.settings()
        return {k: (theirs[k], v) for k, v in mine.items() if theirs[k] != v}

    def name_from(self, declared: PoseReading) -> str:
        """The reading's name beside `declared`: ``"declared"``, or what changes and the settings, e.g. ``"other Euler sequence (euler = 'xyz')"``."""
        changes = self.changes_from(declared)
        if not changes:
            return "declared"
        keys = [k for k in changes if "format" not in changes or k not in ("euler", "angles")]  # a new format names its own
        words = ", ".join(_FORMAT_WORDS[self.format] if k == "format" else _CHANGE_WORDS[k] for k in keys)
        shown = [f"{k} = {v!r}" for k, (_, v) in changes.items() if v is not None and k != "matrix_order"]
        return f"{words} ({', '.join(shown)})" if shown else words

    def fix_from(self, declared: PoseReading, *, toml: str = "dataset.toml", pose_file: str = "the pose file") -> str:
        """The edits that turn `declared` into this reading: the ``[poses]`` lines of `toml`, and the rewrite of `pose_file` no setting does.

        Parameters
        ----------
        declared : PoseReading
            The declared reading.
        toml, pose_file : str
            How the sentence names the data set's ``dataset.toml`` and its pose file.

        Returns
        -------
        str
            E.g. ``in [poses] of dataset.toml: change `euler = "XYZ"` to `euler = "xyz"```; "" when nothing changes.
        """
        edits, rewrite = [], ""
        for key, (old, new) in self.changes_from(declared).items():
            if key == "matrix_order":
                rewrite = (f"rewrite each rotation block of {pose_file} transposed (row-major: T00, T01, T02 is its first row; "
                           "no [poses] setting reads a column-major block)")
            elif old is None:
                edits.append(f'add `{key} = "{new}"`')
            elif new is None:
                edits.append(f'delete `{key} = "{old}"`')
            else:
                edits.append(f'change `{key} = "{old}"` to `{key} = "{new}"`')
        return "; ".join(([f"in [poses] of {toml}: " + "; ".join(edits)] if edits else []) + ([rewrite] if rewrite else []))


def declared_reading(declared: dict) -> PoseReading:
    """The reading ``[poses]`` declares.

    Parameters
    ----------
    declared : dict
        :attr:`~handeye.realdata.dataset.Dataset.declared`: ``format``, ``unit``, ``frame``, ``angles``, ``euler``.

    Returns
    -------
    PoseReading
        With ``matrix_order = "row"`` for a ``matrix`` file.
    """
    fmt = declared["format"]
    return PoseReading(format=fmt, unit=declared["unit"], frame=declared["frame"], angles=declared.get("angles"),
                       euler=declared.get("euler"), matrix_order="row" if fmt == "matrix" else None)


def rotation_readings_of(declared: PoseReading) -> list[PoseReading]:
    """Every rotation reading the raw numbers of `declared`'s format allow, with `declared`'s unit and frame (declared first).

    Parameters
    ----------
    declared : PoseReading
        The declared reading.

    Returns
    -------
    list of PoseReading
        Six numbers: a rotation vector or any of :data:`EULER_SEQUENCES`, each in rad and deg (50); seven: both
        quaternion orders; sixteen: both matrix orders.
    """
    base = replace(declared, angles=None, euler=None, matrix_order=None)
    if declared.format == "matrix":
        options = [replace(base, matrix_order=order) for order in ("row", "column")]
    elif declared.format.startswith("xyz_quat"):
        options = [replace(base, format=fmt) for fmt in ("xyz_quat_xyzw", "xyz_quat_wxyz")]
    else:
        options = [replace(base, format="xyz_rotvec", angles=a) for a in ("rad", "deg")]
        options += [replace(base, format="xyz_euler", angles=a, euler=seq) for seq in EULER_SEQUENCES for a in ("rad", "deg")]
    return [declared] + [r for r in options if r != declared]


def frame_and_unit_readings_of(reading: PoseReading) -> list[PoseReading]:
    """`reading` and its three siblings with the other frame, the other unit, and both.

    Parameters
    ----------
    reading : PoseReading

    Returns
    -------
    list of PoseReading
        `reading` first, then the other frame, the other unit, both.
    """
    frame = "base2gripper" if reading.frame == "gripper2base" else "gripper2base"
    unit = "mm" if reading.unit == "m" else "m"
    return [reading, replace(reading, frame=frame), replace(reading, unit=unit), replace(reading, frame=frame, unit=unit)]


def rotations_from_values(values: Array, reading: PoseReading) -> Array | None:
    """The rotations the numbers give under `reading`, as written (before the frame), or None if they cannot be that reading.

    Parameters
    ----------
    values : ndarray, shape (n, k)
        The pose file's numbers per view (:attr:`~handeye.realdata.dataset.Dataset.pose_values`).
    reading : PoseReading
        The reading (its format's column count must be k).

    Returns
    -------
    ndarray, shape (n, 3, 3), or None
        None where the loader would refuse the numbers so read: a quaternion off unit norm by more than
        :data:`~handeye.realdata.pose_rows.QUATERNION_NORM_TOL`, a rotation vector's norm or an Euler angle
        beyond :data:`MAX_ANGLE_RAD`.
    """
    v = np.asarray(values, dtype=float)
    if reading.format == "matrix":
        R = v.reshape(-1, 4, 4)[:, :3, :3]
        R = np.swapaxes(R, 1, 2) if reading.matrix_order == "column" else R
        U, _, Vt = np.linalg.svd(R)  # the loader's nearest rotation (its blocks passed the orthonormality check)
        return U @ Vt
    r = v[:, 3:]
    if reading.format.startswith("xyz_quat"):
        q = r[:, [1, 2, 3, 0]] if reading.format == "xyz_quat_wxyz" else r
        norm = np.linalg.norm(q, axis=1)
        return None if np.any(np.abs(norm - 1.0) > QUATERNION_NORM_TOL) else Rotation.from_quat(q / norm[:, None]).as_matrix()
    r_rad = np.radians(r) if reading.angles == "deg" else r
    if reading.format == "xyz_rotvec":
        return None if np.any(np.linalg.norm(r_rad, axis=1) > MAX_ANGLE_RAD) else Rotation.from_rotvec(r_rad).as_matrix()
    return None if np.any(np.abs(r_rad) > MAX_ANGLE_RAD) else Rotation.from_euler(reading.euler, r_rad).as_matrix()


def transforms_from_values(values: Array, reading: PoseReading, rotations: Array) -> Array:
    """Gripper → base transforms in mm under `reading`, given its rotations.

    Parameters
    ----------
    values : ndarray, shape (n, k)
        The pose file's numbers per view (the translation: the first three, or T03, T13, T23 of a matrix).
    reading : PoseReading
        Its unit and frame are applied here.
    rotations : ndarray, shape (n, 3, 3)
        :func:`rotations_from_values` of the same reading.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        ``T_gripper2base`` per view, mm.
    """
    v = np.asarray(values, dtype=float)
    T = np.tile(np.eye(4), (len(v), 1, 1))
    T[:, :3, :3] = rotations
    T[:, :3, 3] = (v.reshape(-1, 4, 4)[:, :3, 3] if reading.format == "matrix" else v[:, :3]) * UNIT_SCALES_MM[reading.unit]
    return invert_transforms(T) if reading.frame == "base2gripper" else T


def relative_angles(rotations: Array) -> Array:
    """The rotation angle between every two views, upper triangle (rad): the same in any frame, so a test of the reading that needs no X.

    For the right reading, the angle of a gripper motion equals that of the camera's (``A X = X B``: A and B are
    conjugate), whatever X, in either setup, and whichever frame the poses are read in
    (``angle(RᵢRⱼᵀ) = angle(RᵢᵀRⱼ)``).

    Parameters
    ----------
    rotations : ndarray, shape (n, 3, 3)

    Returns
    -------
    ndarray, shape (n (n − 1) / 2,)
        ``angle(Rᵢᵀ Rⱼ)`` for i < j, radians.
    """
    traces = np.einsum("iab,jab->ij", rotations, rotations)
    i, j = np.triu_indices(len(rotations), 1)
    return np.arccos(np.clip((traces[i, j] - 1.0) / 2.0, -1.0, 1.0))


__all__ = ["EULER_ORDERS", "EULER_SEQUENCES", "MAX_ANGLE_RAD", "PoseReading", "declared_reading", "frame_and_unit_readings_of",
           "relative_angles", "rotation_readings_of", "rotations_from_values", "transforms_from_values"]
