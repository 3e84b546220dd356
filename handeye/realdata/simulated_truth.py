"""``truth.json``, the ground truth beside a simulated data set: what it holds, writing it, reading it back.

``truth.json`` holds
(mm, radians, 4 × 4 row-major lists): ``setup``; ``T_cam2gripper`` and ``T_gripper2cam`` (eye-in-hand) or
``T_cam2base`` and ``T_base2cam`` (eye-to-hand); the target's pose in its fixed frame, ``T_target2base`` or
``T_target2gripper``; ``target``; ``camera`` (true intrinsics and image size) and ``camera_given`` (what
``[camera]`` says, or null); ``poses`` (how the pose file is written); ``noise`` (the
:class:`~handeye.experiments.noise.NoiseModel` and ``sensor_noise_gray``); ``design`` (its seed-independent
description); ``touch`` (true and written origin, or null); and per view the ``image``, the commanded and true
``T_gripper2base``, the true ``T_target2cam`` and the UR10's joint angles ``q_rad`` for the commanded pose.

This module owns the record (:func:`truth_record`), its text (:func:`truth_text`: each list of numbers on one
line) and :func:`read_truth` (every matrix and joint vector as an array); also the ``[camera]`` and ``[target]``
tables of a simulated set (:func:`camera_table`, :func:`target_table`), written both into ``dataset.toml`` and
here.  :mod:`handeye.realdata.simulated` re-exports :func:`read_truth`.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np

from ..core.setups import setup_named
from ..core.transforms import invert_transform
from ..core.validation import Array
from ..experiments.noise import NoiseModel
from ..vision.targets import Target
from ..world.camera import PinholeCamera
from .simulated_world import SimulatedDesign, design_description

def _matrix(T: Array) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(T)]


def camera_table(camera: PinholeCamera) -> dict:
    """The ``[camera]`` table of a camera, ``{fx, fy, cx, cy, dist}``: the intrinsics a data set gives.

    Parameters
    ----------
    camera : PinholeCamera
        The intrinsics given to the user (``dataset.toml``), or the true or given ones (``truth.json``).

    Returns
    -------
    dict
        Focal lengths and principal point in pixels; ``dist`` as a list in OpenCV's order (k1, k2, p1, p2, k3).
    """
    return {"fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy, "dist": list(camera.dist)}


def target_table(target: Target) -> dict:
    """The ``[target]`` table of a simulated target: the keys the loader reads for its type, lengths in mm.

    Parameters
    ----------
    target : Target
        A chessboard (``inner_corners``, ``square_mm``), a ChArUco board (``squares``, ``square_mm``,
        ``marker_mm``, ``dictionary``) or AprilTags (``dictionary``, ``tag_mm``, ``id``; a grid ``grid``, ``gap_mm``,
        ``first_id``); the simulator draws no circle grids.

    Returns
    -------
    dict
    """
    if target.type == "chessboard":
        return {"type": "chessboard", "inner_corners": list(target.size), "square_mm": target.pitch_mm}
    if target.type == "apriltag":
        if target.size == (1, 1):
            return {"type": "apriltag", "dictionary": target.dictionary, "tag_mm": target.marker_mm, "id": target.first_id}
        return {"type": "apriltag", "dictionary": target.dictionary, "tag_mm": target.marker_mm, "grid": list(target.size),
                "gap_mm": target.pitch_mm - target.marker_mm, "first_id": target.first_id}
    return {"type": "charuco", "squares": list(target.size), "square_mm": target.pitch_mm, "marker_mm": target.marker_mm,
            "dictionary": target.dictionary}


def truth_record(d: SimulatedDesign, Ts_true: Array, Ws_true: Array, names: list[str], given: PinholeCamera | None, noise: NoiseModel,
                 sensor_noise: float, touch_true: Array | None, touch: Array | None, poses: dict) -> dict:
    """The content of ``truth.json`` (this module's docstring lists it).

    Parameters
    ----------
    d : SimulatedDesign
        The world and the commanded poses.
    Ts_true : array, shape (n, 4, 4)
        The poses the arm really reached, gripper → base, mm.
    Ws_true : array, shape (n, 4, 4)
        The true ``T_target2cam`` of each view, mm.
    names : list of str
        Each view's image path relative to the folder.
    given : PinholeCamera or None
        The intrinsics written in ``[camera]`` (None: omitted, to be calibrated).
    noise : NoiseModel
        The arm, touch and intrinsics errors.
    sensor_noise : float
        Std of the images' Gaussian noise, 8-bit gray levels.
    touch_true, touch : array, shape (3,), or None
        The true and the written touched origin in the base frame, mm (None without a touch).
    poses : dict
        The ``[poses]`` table: how the pose file is written.

    Returns
    -------
    dict
        Transforms as 4 × 4 nested lists (row-major), mm and radians.
    """
    s = setup_named(d.setup)
    cam2mount, mount2cam = s.hand_eye_names
    frames = {cam2mount: _matrix(d.T_cam2mount), mount2cam: _matrix(invert_transform(d.T_cam2mount)),
              f"T_target2{s.holder}": _matrix(d.T_target2holder)}
    camera = {f.name: getattr(d.camera, f.name) for f in fields(d.camera)}
    camera["dist"] = list(camera["dist"])
    views = [{"image": name, "T_gripper2base_commanded": _matrix(G), "T_gripper2base_true": _matrix(T), "T_target2cam_true": _matrix(W),
              "q_rad": [float(x) for x in q]}
             for name, G, T, W, q in zip(names, d.Ts_gripper2base, Ts_true, Ws_true, d.qs)]
    return {"about": "Ground truth of a data set simulated by handeye.realdata.simulated: lengths in mm, angles in rad, "
                     "transforms T_<src>2<dst> (p_dst = T @ p_src) as 4 × 4 row-major lists",
            "setup": d.setup, **frames, "target": target_table(d.target), "camera": camera,
            "camera_given": None if given is None else camera_table(given), "poses": poses,
            "noise": {**asdict(noise), "sensor_noise_gray": sensor_noise}, "design": design_description(d),
            "touch": None if touch is None else {"origin_base_mm_true": [float(x) for x in touch_true],
                                                 "origin_base_mm_written": [float(x) for x in touch]},
            "views": views}


_NUMBER_LIST = re.compile(r"\[\n\s*([^\[\]{}\"]*?)\n\s*\]")


def truth_text(truth: dict) -> str:
    """JSON text of `truth`, indented, each list of numbers (a matrix row, a vector) on one line.

    Parameters
    ----------
    truth : dict
        From :func:`truth_record` (any JSON-able mapping).

    Returns
    -------
    str
        The text of ``truth.json``, with a final newline.
    """
    text = json.dumps(truth, indent=1, ensure_ascii=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text) + "\n"


def read_truth(folder: str | os.PathLike) -> dict:
    """``truth.json`` of a simulated data set, with every ``T_*`` and ``q_rad`` entry as an ndarray.

    Parameters
    ----------
    folder : str or path-like
        The data set's folder, or its ``truth.json``.

    Returns
    -------
    dict
        As written (this module's docstring), matrices of shape (4, 4) and joint vectors of shape (6,) as arrays.

    Raises
    ------
    ValueError
        If there is no ``truth.json``.
    """
    path = Path(folder)
    path = path if path.name == "truth.json" else path / "truth.json"
    if not path.is_file():
        raise ValueError(f"`folder`: expected a simulated data set holding truth.json, found no {path}")

    def arrays(node: object, key: str = "") -> object:
        if isinstance(node, dict):
            return {k: arrays(v, k) for k, v in node.items()}
        if isinstance(node, list) and (key.startswith("T_") or key.startswith("q_")):
            return np.array(node, dtype=float)
        if isinstance(node, list):
            return [arrays(v, key) for v in node]
        return node

    return arrays(json.loads(path.read_text(encoding="utf-8")))
