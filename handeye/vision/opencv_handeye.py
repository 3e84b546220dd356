"""OpenCV's hand-eye solvers, called raw: ``calibrateHandEye`` and ``calibrateRobotWorldHandEye``.

This module owns the method names (:data:`HAND_EYE_METHODS`, :data:`ROBOT_WORLD_METHODS`), the flag each
maps to, and the two calls with OpenCV's own frames and shapes — no checks beyond OpenCV's; the checked,
frame-named API is :mod:`handeye.calibration.solvers` (and :mod:`handeye.calibration.opencv_compat`).  OpenCV
comes from :func:`handeye.vision.opencv.cv2_module` (the package's one ``import cv2``); the names are
re-exported by :mod:`handeye.vision.opencv`.
"""

from __future__ import annotations

import numpy as np

from ..core.validation import Array


def _cv2():
    """``cv2``, from the one module that imports it (imported here on first call: no import cycle)."""
    from .opencv import cv2_module

    return cv2_module()


#: ``calibrateHandEye`` methods and ``calibrateRobotWorldHandEye`` methods, by name.
HAND_EYE_METHODS = ("tsai", "park", "horaud", "andreff", "daniilidis")
ROBOT_WORLD_METHODS = ("shah", "li")


def _quiet(cv2):
    """Context: silence OpenCV's log (Tsai's "[ERROR] … not enough informative motions"); our report says it instead."""
    import contextlib

    @contextlib.contextmanager
    def ctx():
        logging = getattr(getattr(cv2, "utils", None), "logging", None)
        if logging is None:
            yield
            return
        level = logging.getLogLevel()
        logging.setLogLevel(logging.LOG_LEVEL_SILENT)
        try:
            yield
        finally:
            logging.setLogLevel(level)

    return ctx()


def _opencv_message(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[-1]
    return text.split("error: ", 1)[-1]


def hand_eye_raw(Rs_gripper2base: Array, ts_gripper2base: Array, Rs_target2cam: Array, ts_target2cam: Array, method: str) -> tuple[Array, Array]:
    """``cv2.calibrateHandEye`` exactly as OpenCV defines it (eye-in-hand AX = XB, X = ``T_cam2gripper``).

    No checks beyond OpenCV's own: this is the raw behaviour (identity, NaN or a wrong rotation on
    degenerate motions).  Use :func:`handeye.solvers.calibrate_opencv` for the checked, frame-named API.

    Parameters
    ----------
    Rs_gripper2base : array, shape (n, 3, 3)
        Rotations gripper → base of the n views.
    ts_gripper2base : array, shape (n, 3)
        Translations gripper → base, mm (any unit: the result's translation is in the same one).
    Rs_target2cam : array, shape (n, 3, 3)
        Rotations target → camera (OpenCV's ``R_target2cam``, the paper's W).
    ts_target2cam : array, shape (n, 3)
        Translations target → camera, in the unit of `ts_gripper2base`.
    method : str
        One of :data:`HAND_EYE_METHODS`.

    Returns
    -------
    R_cam2gripper : ndarray, shape (3, 3)
    t_cam2gripper : ndarray, shape (3,)
        The camera → gripper transform's rotation and translation (the inverse of the paper's X).

    Raises
    ------
    ValueError
        When OpenCV raises, with OpenCV's message.

    References
    ----------
    R. Y. Tsai and R. K. Lenz, IEEE Trans. Robotics and Automation 5(3):345–358, 1989 (``tsai``);
    F. C. Park and B. J. Martin, IEEE Trans. Robotics and Automation 10(5):717–721, 1994 (``park``);
    R. Horaud and F. Dornaika, International Journal of Robotics Research 14(3):195–210, 1995 (``horaud``);
    N. Andreff, R. Horaud and B. Espiau, International Journal of Robotics Research 20(3):228–248, 2001
    (``andreff``); K. Daniilidis, International Journal of Robotics Research 18(3):286–298, 1999 (``daniilidis``).
    """
    cv2 = _cv2()
    flag = {"tsai": cv2.CALIB_HAND_EYE_TSAI, "park": cv2.CALIB_HAND_EYE_PARK, "horaud": cv2.CALIB_HAND_EYE_HORAUD,
            "andreff": cv2.CALIB_HAND_EYE_ANDREFF, "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS}[method]
    col = _column_vectors
    try:
        with _quiet(cv2):
            R, t = cv2.calibrateHandEye(list(Rs_gripper2base), col(ts_gripper2base), list(Rs_target2cam), col(ts_target2cam), method=flag)
    except cv2.error as exc:
        raise ValueError(f"OpenCV's calibrateHandEye ({method}) failed: {_opencv_message(exc)}") from None
    return np.asarray(R, dtype=float), np.asarray(t, dtype=float).ravel()


def _column_vectors(ts: Array) -> list[np.ndarray]:
    """Translations as the 3 × 1 column vectors OpenCV's hand-eye functions want."""
    return [np.asarray(t, dtype=float).reshape(3, 1) for t in ts]


def robot_world_raw(Rs_world2cam: Array, ts_world2cam: Array, Rs_base2gripper: Array, ts_base2gripper: Array,
                    method: str) -> tuple[Array, Array, Array, Array]:
    """``cv2.calibrateRobotWorldHandEye`` exactly as OpenCV defines it (AX = ZB, X = base → world, Z = gripper → camera).

    Parameters
    ----------
    Rs_world2cam : array, shape (n, 3, 3)
        Rotations world (target) → camera of the n views.
    ts_world2cam : array, shape (n, 3)
        Translations world → camera, mm (any unit: the results' translations are in the same one).
    Rs_base2gripper, ts_base2gripper : array, shapes (n, 3, 3) and (n, 3)
        The inverse robot poses, base → gripper, translations in the unit of `ts_world2cam`.
    method : {"shah", "li"}
        One of :data:`ROBOT_WORLD_METHODS`.

    Returns
    -------
    R_base2world, t_base2world : ndarray, shapes (3, 3) and (3,)
        The robot base's pose in the world (target) frame.
    R_gripper2cam, t_gripper2cam : ndarray, shapes (3, 3) and (3,)
        The gripper → camera transform (the paper's X).

    Raises
    ------
    ValueError
        If ``cv2.calibrateRobotWorldHandEye`` raises (``cv2.error``); the message ends with OpenCV's.

    References
    ----------
    M. Shah, "Solving the robot-world/hand-eye calibration problem using the Kronecker product", ASME Journal
    of Mechanisms and Robotics 5(3):031007, 2013 (``shah``); A. Li, L. Wang and D. Wu, "Simultaneous robot-world
    and hand-eye calibration using dual-quaternions and Kronecker product", International Journal of the
    Physical Sciences 5(10):1530–1536, 2010 (``li``).
    """
    cv2 = _cv2()
    flag = {"shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH, "li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI}[method]
    col = _column_vectors
    try:
        with _quiet(cv2):
            R_base2world, t_base2world, R_gripper2cam, t_gripper2cam = cv2.calibrateRobotWorldHandEye(
                list(Rs_world2cam), col(ts_world2cam), list(Rs_base2gripper), col(ts_base2gripper), method=flag)
    except cv2.error as exc:
        raise ValueError(f"OpenCV's calibrateRobotWorldHandEye ({method}) failed: {_opencv_message(exc)}") from None
    return (np.asarray(R_base2world, dtype=float), np.asarray(t_base2world, dtype=float).ravel(),
            np.asarray(R_gripper2cam, dtype=float), np.asarray(t_gripper2cam, dtype=float).ravel())
