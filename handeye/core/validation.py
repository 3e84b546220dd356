"""Validators: each ``check_*`` returns a clean float64 array or raises ``ValueError``.

Every message names the argument, says what was expected and what arrived, so that a
user feeding in their own robot's data learns which input is wrong and how.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

# The package's tolerances on rotations, in one table.  A public function checks its inputs once, with
# the tolerance below that fits what it is given; inside, arrays already checked pass with ``check=False``
# (pytransform3d's model), so one input is accepted or refused alike at every entry point.

#: ``max |RᵀR − I|`` and ``|det R − 1|`` for a rotation matrix computed at full floating-point precision
#: (products of a few exact rotations stay within ~1e-15; 1e-6 leaves room for long chains, and still
#: refuses a matrix that is not a rotation).  Printed (rounded) matrices need a looser bound: see
#: :func:`handeye.paper.rounding_orthonormality_bound`.
ROTATION_ATOL = 1e-6
#: The same for poses a user hands in: robot controller poses and camera extrinsics, which arrive as
#: quaternions or matrices printed to 6–7 significant digits (a matrix rounded to 6 decimals is off by
#: up to ~3e-6 in ``RᵀR − I``, a unit quaternion printed with 6 digits by ~2e-6).  Every public function
#: that takes ``Ts_gripper2base`` / ``Ts_target2cam`` or an initial pose checks it with this, and
#: nothing inside re-checks it with a tighter one.
POSE_ATOL = 1e-5


class MethodRefused(ValueError):
    """A method declines a design or input it cannot handle, with the reason (raised before or instead of solving).

    Examples: OpenCV's solvers on pure translations, the paper's methods without a touched board origin,
    a solver the observability report refuses, OpenCV giving up on the data.  The comparisons
    (``calibrate``, ``compare``, ``study``, ``planning``, ``achievable``) show such a method as refused;
    any other exception raised inside a method is a defect and propagates.  A subclass of ``ValueError``,
    so callers catching ``ValueError`` keep working.
    """


class DegenerateMotionError(MethodRefused):
    """The motions given cannot determine what was asked (raised before any solving).

    A refusal by design — the data, not the code, are at fault — so a :class:`MethodRefused`.
    """


def _describe(x: np.ndarray) -> str:
    return f"an array of shape {x.shape}"


def _example(arr: np.ndarray) -> str:
    """The first element of `arr`, as the user would type it (for messages)."""
    first = arr.flat[0] if arr.size else None
    text = repr(first.item() if isinstance(first, np.generic) else first)
    return text if len(text) <= 40 else text[:37] + "..."


def _real_array(x: ArrayLike, name: str) -> np.ndarray:
    """`x` as an ndarray of integers or real floating-point numbers, not yet cast; other dtypes raise."""
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged nesting, objects numpy cannot hold
        raise ValueError(f"`{name}`: expected a numeric array, got {type(x).__name__} ({exc})") from None
    kind = arr.dtype.kind
    if kind in "iuf":
        return arr
    what, hint = {
        "c": ("complex numbers", "; pass x.real if the imaginary part is meant to be dropped"),
        "b": ("True/False values", "; convert with x.astype(float) if they are meant as 1/0"),
        "U": ("strings", ""), "S": ("bytes", ""), "O": ("Python objects", ""),
        "M": ("dates", ""), "m": ("time differences", ""), "V": ("structured records", ""),
    }.get(kind, ("non-numeric values", ""))
    example = f", e.g. {_example(arr)}" if kind in "cUSOMm" and arr.size else ""
    raise ValueError(f"`{name}`: expected a numeric array of integers or real floats, got dtype {arr.dtype} ({what}{example}){hint}")


def check_array(x: ArrayLike, name: str, shape: tuple[int | None, ...]) -> Array:
    """Return `x` as a finite float64 array of the given shape (``None`` = any length).

    Integers and floating-point numbers of any precision are accepted and cast to float64.

    Parameters
    ----------
    x : array_like
        The user's input.
    name : str
        Its argument name, quoted in a refusal (``"Ts_gripper2base"``).
    shape : tuple of int or None
        Expected shape; ``None`` in a position accepts any length there.

    Returns
    -------
    x : ndarray
        A float64 copy (or view) of `x`, of the given shape.

    Raises
    ------
    ValueError
        If `x` is not an array of real numbers (complex, boolean, string and object arrays are
        refused, even a complex one with zero imaginary part), has another shape, or holds NaN or inf.
    """
    arr = _real_array(x, name).astype(np.float64, copy=False)
    expected = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
    if arr.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, arr.shape)):
        raise ValueError(f"`{name}`: expected shape {expected}, got {_describe(arr)}")
    if not np.isfinite(arr).all():
        if arr.ndim == 0:
            raise ValueError(f"`{name}`: expected a finite value, got {arr.item()}")
        bad = np.argwhere(~np.isfinite(arr))[0].tolist()
        raise ValueError(f"`{name}`: expected finite values, got {arr[tuple(bad)]} at index {bad}")
    return arr


def check_vector(v: ArrayLike, name: str, *, nonzero: bool = False) -> Array:
    """Return `v` as a finite 3-vector; with ``nonzero=True`` refuse a zero-length one.

    Parameters
    ----------
    v : array_like, shape (3,)
        The user's vector (a point in mm, a direction, a rotation vector in rad).
    name : str
        Its argument name, quoted in a refusal.
    nonzero : bool
        Refuse the zero vector.

    Returns
    -------
    v : ndarray, shape (3,)
        float64.
    """
    arr = check_array(v, name, (3,))
    if nonzero:
        scale = np.abs(arr).max()
        if scale == 0 or np.linalg.norm(arr / scale) * scale <= 1e-12:
            raise ValueError(f"`{name}`: expected a non-zero vector, got {arr.tolist()} (length 0)")
    return arr


def check_unit_vector(v: ArrayLike, name: str) -> Array:
    """Return `v` scaled to unit length, refusing a zero-length vector (safe for huge components).

    Parameters
    ----------
    v : array_like, shape (3,)
        A direction, any non-zero length.
    name : str
        Its argument name, quoted in a refusal.

    Returns
    -------
    u : ndarray, shape (3,)
        ``v / |v|``.
    """
    arr = check_vector(v, name, nonzero=True)
    arr = arr / np.abs(arr).max()
    return arr / np.linalg.norm(arr)


def orthonormality_error(M: ArrayLike) -> float:
    """Largest entry of ``|MᵀM − I|`` for a 3 × 3 matrix (0 for an exact rotation).

    Parameters
    ----------
    M : array_like, shape (3, 3)
        A candidate rotation block.

    Returns
    -------
    error : float
        ``max |MᵀM − I|``, dimensionless.
    """
    M = np.asarray(M, dtype=np.float64)
    return float(np.abs(M.T @ M - np.eye(3)).max())


def check_rotation(R: ArrayLike, name: str, *, atol: float = ROTATION_ATOL) -> Array:
    """Return `R` as a float64 rotation matrix, shape (3, 3).

    Parameters
    ----------
    R : array_like, shape (3, 3)
        Candidate rotation matrix.
    name : str
        Argument name used in error messages, e.g. ``"R_gripper2cam"``.
    atol : float
        Allowed ``max |RᵀR − I|`` and ``|det R − 1|``.

    Returns
    -------
    R : ndarray, shape (3, 3)
        float64, unchanged (not re-orthonormalised).

    Raises
    ------
    ValueError
        Wrong shape (a rotation vector of shape (3,) included), non-finite entries,
        non-orthonormal columns, or a reflection (det = −1).
    """
    arr = _real_array(R, name)
    if arr.shape == (3,) or arr.shape == (3, 1):
        raise ValueError(
            f"`{name}`: expected a 3 × 3 rotation matrix, got {_describe(arr)} "
            "(a rotation vector? convert it with scipy.spatial.transform.Rotation.from_rotvec)"
        )
    arr = check_array(arr, name, (3, 3))
    err = orthonormality_error(arr)
    if err > atol:
        raise ValueError(
            f"`{name}`: expected a rotation matrix with orthonormal columns (max |RᵀR − I| ≤ {atol:g}), "
            f"got max |RᵀR − I| = {err:.3g}"
        )
    det = float(np.linalg.det(arr))
    if abs(det - 1.0) > max(atol, 1e-9):
        raise ValueError(f"`{name}`: expected a rotation matrix with det = +1, got det = {det:.6g} (det − 1 = {det - 1:.3g})")
    return arr


def check_transform(T: ArrayLike, name: str, *, atol: float = ROTATION_ATOL) -> Array:
    """Return `T` as a float64 homogeneous rigid transform, shape (4, 4).

    Parameters
    ----------
    T : array_like, shape (4, 4)
        Candidate ``T_src2dst`` (translation in mm).
    name : str
        Argument name used in error messages, e.g. ``"T_cam2gripper"``.
    atol : float
        Tolerance of the rotation block's check (:func:`check_rotation`).

    Returns
    -------
    T : ndarray, shape (4, 4)
        float64, unchanged.

    Raises
    ------
    ValueError
        Wrong shape, non-finite entries, a last row other than ``[0, 0, 0, 1]``, or a
        rotation block that is not a rotation (see :func:`check_rotation`).
    """
    arr = check_array(T, name, (4, 4))
    if not np.allclose(arr[3], [0.0, 0.0, 0.0, 1.0], atol=atol, rtol=0.0):
        raise ValueError(f"`{name}`: expected last row [0, 0, 0, 1], got {arr[3].tolist()}")
    check_rotation(arr[:3, :3], f"{name}[:3, :3]", atol=atol)
    return arr


def check_transforms(Ts: ArrayLike, name: str, *, n: int | None = None, atol: float = ROTATION_ATOL) -> Array:
    """Return a stack of rigid transforms, shape (n, 4, 4), each checked by :func:`check_transform`.

    Parameters
    ----------
    Ts : array_like, shape (n, 4, 4)
        Candidate stack ``Ts_src2dst`` (translations in mm).
    name : str
        Argument name used in error messages; a refusal names the entry (``"Ts_gripper2base[3]"``).
    n : int, optional
        Required number of transforms (any if None).
    atol : float
        Tolerance of each rotation block's check.

    Returns
    -------
    Ts : ndarray, shape (n, 4, 4)
        float64, unchanged.
    """
    arr = check_array(Ts, name, (n, 4, 4))
    # the stack at once (one np.allclose per 4 × 4 cost ~10 s per calibrate of 60 views, issue 19): the first entry
    # failing any of check_transform's tests is then checked alone, so the refusal is check_transform's own, naming it
    R = arr[:, :3, :3]
    last_row_bad = np.abs(arr[:, 3] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=1, initial=0.0) > atol
    orth_bad = np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max(axis=(1, 2), initial=0.0) > atol
    det_bad = np.abs(np.linalg.det(R) - 1.0) > max(atol, 1e-9) if len(arr) else np.zeros(0, bool)
    for i in np.flatnonzero(last_row_bad | orth_bad | det_bad):  # raises at the first (rounding at the bound: the next)
        check_transform(arr[i], f"{name}[{int(i)}]", atol=atol)
    return arr


def check_not_parallel(u: ArrayLike, v: ArrayLike, names: tuple[str, str], *, min_angle: float = np.radians(1.0)) -> None:
    """Raise :class:`DegenerateMotionError` if directions `u` and `v` are (anti)parallel.

    Parameters
    ----------
    u, v : array_like, shape (3,)
        Non-zero directions.
    names : (str, str)
        Their argument names, for the message.
    min_angle : float
        Smallest accepted angle between the lines, in radians (default 1°).
    """
    u = check_unit_vector(u, names[0])
    v = check_unit_vector(v, names[1])
    sin_angle = float(np.linalg.norm(np.cross(u, v)))
    if sin_angle < np.sin(min_angle):
        angle = np.degrees(np.arcsin(min(sin_angle, 1.0)))
        raise DegenerateMotionError(
            f"`{names[0]}` and `{names[1]}`: expected two non-parallel translation directions "
            f"(at least {np.degrees(min_angle):.1f}° apart), got directions {angle:.2f}° from parallel; "
            "two parallel translations determine only one axis of the rotation"
        )
