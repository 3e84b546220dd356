"""``cv2.calibrateHandEye``'s signature with this package's checks: :func:`calibrate_hand_eye`.

An OpenCV user changes one line::

    R_cam2gripper, t_cam2gripper = cv2.calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam,
                                                        method=cv2.CALIB_HAND_EYE_PARK)
    R_cam2gripper, t_cam2gripper = he.calibrate_hand_eye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam,
                                                         method="park")

and gets the same numbers (the same OpenCV solver is called, through
:func:`handeye.calibration.solvers.calibrate_opencv`, on the translations divided by their median norm and
scaled back: Tsai's, Park's, Horaud's and Shah's to rounding; Andreff's, Daniilidis' and Li's, which raw
depend on the length unit, now do not — their answers in mm are OpenCV's in a unit near the data's size,
:func:`~handeye.calibration.solvers.length_unit_of`), or an error that says what is wrong where OpenCV
returns an identity, NaN or a wrong answer: motions that cannot determine X, robot and camera
translations in different units, pose lists inverted, swapped or from the other setup.  The result is
OpenCV's direction, ``T_cam2gripper``; the paper's X is its inverse, ``T_gripper2cam``.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..core.setups import setup_named
from ..core.transforms import matrix_from_rotvec
from ..core.validation import POSE_ATOL, Array, check_array, check_rotation
from ..vision.opencv import HAND_EYE_METHODS, ROBOT_WORLD_METHODS
from .solvers import HandEyeConsistencyWarning, calibrate_opencv

#: Method names accepted: OpenCV's five ``calibrateHandEye`` methods, then the two robot–world solvers
#: (``calibrateRobotWorldHandEye``), which give the same ``T_cam2gripper`` from the same poses.
METHODS = HAND_EYE_METHODS + ROBOT_WORLD_METHODS
#: OpenCV's ``cv2.CALIB_HAND_EYE_*`` flags (the values of its ``HandEyeCalibrationMethod`` enum), accepted for `method`
#: so that a call keeps its ``method=cv2.CALIB_HAND_EYE_PARK``.  tests/calibration/test_opencv_compat.py checks them
#: against the installed OpenCV.
OPENCV_FLAGS = {0: "tsai", 1: "park", 2: "horaud", 3: "andreff", 4: "daniilidis"}
#: Units accepted for the translations, and their size in millimetres (the checks' tolerances are in mm).
UNITS = {"mm": 1.0, "m": 1000.0}
#: Closest board distance (mm) taken as real: no camera images a calibration target from under 10 mm, while the
#: same poses in metres put it 0.1–3 "mm" away.
MIN_TARGET_DISTANCE_MM = 10.0
#: Farthest median board distance (mm) taken as real: a board a camera can locate for hand-eye calibration sits
#: 0.1–3 m away (20 m leaves a wide margin), while the same poses in millimetres passed with ``unit='m'`` put it
#: 100–3000 "m" away.
MAX_TARGET_DISTANCE_MM = 20_000.0


def method_from_opencv(method: str | int) -> str:
    """The method's name from a name of :data:`METHODS` or a ``cv2.CALIB_HAND_EYE_*`` flag; ``ValueError`` otherwise.

    Parameters
    ----------
    method : str or int
        A name of :data:`METHODS`, or a key of :data:`OPENCV_FLAGS`.

    Returns
    -------
    str
        The method's name.
    """
    if isinstance(method, (int, np.integer)) and not isinstance(method, bool) and int(method) in OPENCV_FLAGS:
        return OPENCV_FLAGS[int(method)]
    if isinstance(method, str) and method in METHODS:
        return method
    raise ValueError(f"`method`: expected one of {', '.join(METHODS)} or a cv2.CALIB_HAND_EYE_* flag "
                     f"({', '.join(f'{k} = {v}' for k, v in OPENCV_FLAGS.items())}), got {method!r}")


def _items(values: ArrayLike | Sequence[ArrayLike], name: str, what: str) -> list:
    """The entries of an OpenCV-style list: a list or tuple of arrays, or one array stacked along axis 0."""
    if isinstance(values, np.ndarray) and values.ndim == 3:
        return list(values)
    if isinstance(values, (list, tuple)):
        return list(values)
    shape = np.shape(values) if isinstance(values, np.ndarray) else type(values).__name__
    raise ValueError(f"`{name}`: expected a list of {what} (one per view), or an array stacking them along axis 0, got {shape}")


def rotations_from_opencv(Rs: ArrayLike | Sequence[ArrayLike], name: str) -> Array:
    """Rotation matrices, shape (n, 3, 3), from OpenCV's list of 3 × 3 matrices or 3 × 1 rotation vectors.

    Parameters
    ----------
    Rs : list of array_like, each shape (3, 3) or (3, 1) / (3,); or ndarray, shape (n, 3, 3), (n, 3, 1) or (n, 3)
        As ``cv2.calibrateHandEye`` takes them: rotation matrices, or rotation vectors (axis × angle, rad).
        An (n, 3) array is n rotation vectors, one per row, except for n = 3: a (3, 3) array is one
        rotation matrix as much as three rotation vectors, so it is refused (a list, or the vectors
        stacked as (3, 3, 1), say which).
    name : str
        The argument's name, for the messages.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        The rotations, checked (:data:`~handeye.core.validation.POSE_ATOL`).
    """
    if isinstance(Rs, np.ndarray) and Rs.ndim == 2 and Rs.shape[1] == 3:
        if Rs.shape[0] == 3:
            raise ValueError(f"`{name}`: expected a list of rotations (one per view) or an array stacking them, got one "
                             "(3, 3) array, which is either one rotation matrix (one view) or three rotation vectors; "
                             "pass a list, or stack rotation matrices as (n, 3, 3) and rotation vectors as (n, 3, 1)")
        Rs = list(Rs)  # n rotation vectors, one per row
    out = []
    for i, R in enumerate(_items(Rs, name, "3 × 3 rotation matrices or 3 × 1 rotation vectors")):
        if np.shape(R) in ((3,), (3, 1), (1, 3)):
            out.append(matrix_from_rotvec(check_array(np.reshape(R, 3), f"{name}[{i}]", (3,))))
        else:
            # POSE_ATOL, as calibrate_opencv checks the assembled poses: loose enough for cv2.Rodrigues' float32 matrices
            out.append(check_rotation(R, f"{name}[{i}]", atol=POSE_ATOL))
    return np.stack(out) if out else np.zeros((0, 3, 3))


def translations_from_opencv(ts: ArrayLike | Sequence[ArrayLike], name: str) -> Array:
    """Translations, shape (n, 3), from OpenCV's list of 3 × 1 vectors (or (3,) ones, or an array (n, 3) / (n, 3, 1)).

    Parameters
    ----------
    ts : list of array_like, each shape (3, 1) or (3,); or ndarray, shape (n, 3) or (n, 3, 1)
        The translations, in the length unit of the call.
    name : str
        The argument's name, for the messages.

    Returns
    -------
    ndarray, shape (n, 3)
    """
    if isinstance(ts, np.ndarray) and ts.ndim == 2 and ts.shape[1] == 3:
        ts = list(ts)
    out = []
    for i, t in enumerate(_items(ts, name, "3 × 1 translations")):
        if np.shape(t) not in ((3,), (3, 1), (1, 3)):
            raise ValueError(f"`{name}[{i}]`: expected a translation of shape (3, 1) or (3,), got shape {np.shape(t)}")
        out.append(check_array(np.reshape(t, 3), f"{name}[{i}]", (3,)))
    return np.stack(out) if out else np.zeros((0, 3))


def transforms_from_opencv(Rs: Array, ts: Array) -> Array:
    """Stack (n, 4, 4) from checked rotations (n, 3, 3) and translations (n, 3).

    Parameters
    ----------
    Rs : ndarray, shape (n, 3, 3)
        Rotations, already checked.
    ts : ndarray, shape (n, 3)
        Translations.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        The rigid transforms ``[Rs | ts]``.
    """
    T = np.tile(np.eye(4), (len(Rs), 1, 1))
    T[:, :3, :3] = Rs
    T[:, :3, 3] = ts
    return T


#: calibrate_opencv's names for the pose lists, and what they are called here (in this order).
_ARGUMENTS = (("`Ts_gripper2base` and `Ts_target2cam`: expected translations", "`t_gripper2base` and `t_target2cam`: expected translations"),
              ("`Ts_gripper2base`", "`R_gripper2base`, `t_gripper2base`"), ("`Ts_target2cam`", "`R_target2cam`, `t_target2cam`"),
              ("calibrate_opencv(", "calibrate_hand_eye("))
#: calibrate_opencv's warning ends so; here, with `strict`, nothing is returned.
_RETURNED = "The X returned is then wrong: fix the input and solve again."
_STRICT = "Nothing is returned: fix the input and solve again (strict=False returns OpenCV's answer, with this as a warning)."


def _in_user_terms(message: str) -> str:
    """calibrate_opencv's message with the pose lists named as the user passed them."""
    for inner, outer in _ARGUMENTS:
        message = message.replace(inner, outer)
    return message


def _check_lengths(**lists: Array) -> int:
    lengths = {name: len(v) for name, v in lists.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError("`R_gripper2base`, `t_gripper2base`, `R_target2cam`, `t_target2cam`: expected one entry per view in each, got "
                         + ", ".join(f"{n} = {k}" for n, k in lengths.items()))
    n = lengths["R_gripper2base"]
    if n < 3:
        raise ValueError(f"`R_gripper2base`: expected at least 3 views (2 motions), got {n}")
    return n


def _check_unit(ts_target2cam_mm: Array, unit: str) -> None:
    """Refuse board distances no camera images at: metres passed with ``unit='mm'``, millimetres with ``unit='m'``."""
    distance = float(np.median(np.linalg.norm(ts_target2cam_mm, axis=1)))
    shown = f"{distance:.3g} mm" if unit == "mm" else f"{distance / UNITS[unit]:.3g} m"
    if distance < MIN_TARGET_DISTANCE_MM:
        hint = ("metres? pass unit='m' (both lists in the same unit)" if unit == "mm" else
                "pass the translations in metres, or in mm with unit='mm'")
        raise ValueError(f"`t_target2cam`: expected the target at least {MIN_TARGET_DISTANCE_MM:g} mm from the camera, got a median "
                         f"distance of {shown} with unit = {unit!r}; {hint}")
    if distance > MAX_TARGET_DISTANCE_MM:
        hint = ("millimetres? pass unit='mm' (both lists in the same unit)" if unit == "m" else
                "pass the translations in millimetres, or in metres with unit='m'")
        raise ValueError(f"`t_target2cam`: expected the target at most {MAX_TARGET_DISTANCE_MM / 1000:g} m from the camera, got a "
                         f"median distance of {shown} with unit = {unit!r}; {hint}")


def calibrate_hand_eye(R_gripper2base: ArrayLike | Sequence[ArrayLike], t_gripper2base: ArrayLike | Sequence[ArrayLike],
                       R_target2cam: ArrayLike | Sequence[ArrayLike], t_target2cam: ArrayLike | Sequence[ArrayLike],
                       method: str | int = "park", *, setup: str = "eye_in_hand", unit: str = "mm",
                       strict: bool = True) -> tuple[Array, Array]:
    """``cv2.calibrateHandEye`` with checks: the same arguments, the same solver, the same ``(R_cam2gripper, t_cam2gripper)``.

    Parameters
    ----------
    R_gripper2base, t_gripper2base : list of array_like, each shape (3, 3) and (3, 1)
        The robot poses (gripper → base) as the controller reports them, one per view; an array
        stacking them, shape (n, 3, 3) and (n, 3) or (n, 3, 1), also does.  A rotation may be a 3 × 1
        rotation vector, as OpenCV allows; stacked rotation vectors are (n, 3, 1), or (n, 3) for n ≠ 3
        (a (3, 3) array is refused: one rotation matrix, or three rotation vectors?).
    R_target2cam, t_target2cam : list of array_like, each shape (3, 3) and (3, 1)
        The target → camera extrinsics of the same views (``cv2.solvePnP``'s ``rvec``, ``tvec``).
    method : str or int
        One of :data:`METHODS` (``"tsai"``, ``"park"``, ``"horaud"``, ``"andreff"``, ``"daniilidis"``,
        and the robot–world solvers ``"shah"``, ``"li"``), or OpenCV's flag ``cv2.CALIB_HAND_EYE_PARK`` etc.
        (default ``"park"``; OpenCV's default is Tsai, which drops pose pairs rotated by less than
        17° or more than 116° and returns the identity when fewer than two remain).
    setup : {"eye_in_hand", "eye_to_hand"}
        ``"eye_to_hand"`` (camera fixed, target on the gripper): pass the robot poses as the controller
        reports them; the result is then ``(R_cam2base, t_cam2base)``.  OpenCV's eye-to-hand recipe, the
        inverted robot poses (base → gripper) with the default setup, gives the same answer; the two
        together (inverted poses and ``"eye_to_hand"``) are refused.
    unit : {"mm", "m"}
        The unit of both translation lists; the result's translation is in the same unit.  The checks'
        tolerances are in millimetres, hence the question.
    strict : bool
        When the lists fit together far better read another way (inverted, swapped, the other setup),
        raise (default); ``strict=False`` returns OpenCV's answer with a
        :class:`~handeye.calibration.solvers.HandEyeConsistencyWarning` instead.

    Returns
    -------
    R_cam2gripper : ndarray, shape (3, 3)
        Camera → gripper rotation (eye-to-hand: camera → base), OpenCV's direction; the paper's X is
        the inverse transform, ``T_gripper2cam``.
    t_cam2gripper : ndarray, shape (3, 1)
        Camera origin in the gripper frame (eye-to-hand: in the base frame), in `unit`.

    Raises
    ------
    DegenerateMotionError
        The motions cannot determine X with this method (pure translations, rotations about one axis,
        a concentric orbit for Andreff and Li, too few pose pairs in Tsai's window), said before solving.
    ValueError
        Malformed or mismatched lists, fewer than 3 views, an unknown method, setup or unit, robot and
        camera translations in different units, the target nearer than any camera focuses (metres
        passed as mm) or farther than 20 m (millimetres passed with ``unit='m'``), or (with `strict`)
        lists that fit far better read another way.

    Examples
    --------
    >>> R_cam2gripper, t_cam2gripper = he.calibrate_hand_eye(R_g2b, t_g2b, R_t2c, t_t2c, method="park")  # doctest: +SKIP
    """
    name = method_from_opencv(method)
    setup = setup_named(setup).name
    if unit not in UNITS:
        raise ValueError(f"`unit`: expected one of {', '.join(UNITS)}, got {unit!r}")
    Rg, tg = rotations_from_opencv(R_gripper2base, "R_gripper2base"), translations_from_opencv(t_gripper2base, "t_gripper2base")
    Rw, tw = rotations_from_opencv(R_target2cam, "R_target2cam"), translations_from_opencv(t_target2cam, "t_target2cam")
    _check_lengths(R_gripper2base=Rg, t_gripper2base=tg, R_target2cam=Rw, t_target2cam=tw)
    scale = UNITS[unit]
    _check_unit(tw * scale, unit)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            solution = calibrate_opencv(Ts_gripper2base=transforms_from_opencv(Rg, tg * scale),
                                        Ts_target2cam=transforms_from_opencv(Rw, tw * scale), method=name, setup=setup)
        except ValueError as exc:  # DegenerateMotionError included: the same type, the user's names
            raise type(exc)(_in_user_terms(str(exc))) from None
    for w in caught:
        if not issubclass(w.category, HandEyeConsistencyWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)
        elif strict:
            message = _in_user_terms(str(w.message))
            raise ValueError(message.replace(_RETURNED, _STRICT) if _RETURNED in message else f"{message} {_STRICT}")
        else:
            warnings.warn(_in_user_terms(str(w.message)), HandEyeConsistencyWarning, stacklevel=2)
    T = solution.T_cam2mount
    return T[:3, :3].copy(), (T[:3, 3] / scale).reshape(3, 1)


__all__ = ["calibrate_hand_eye", "METHODS", "OPENCV_FLAGS", "UNITS", "method_from_opencv", "rotations_from_opencv",
           "translations_from_opencv", "transforms_from_opencv"]
