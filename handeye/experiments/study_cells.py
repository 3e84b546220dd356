"""What the study is made of: its cells, factors, presets and methods, and the designs one cell measures.

A cell (:class:`StudyCell`) is a noise model and the design settings (move scale, board distance,
images per design); a factor is one of its fields, swept one at a time around the nominal cell
(:data:`SWEEPS_FULL`, :data:`SWEEPS_QUICK`).  For a cell, :func:`designs_for` builds the two
designs every method of :data:`STUDY_METHODS` runs on (the paper's translations with the board
moved to the cell's distance, and the rotation design), and :func:`held_out_points` with
:func:`task_error_mm` measure the task error of an estimate.  The sweep itself is
:mod:`handeye.experiments.study`; its results files, summaries and drift check are
:mod:`handeye.experiments.study_results`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ..core.transforms import invert_transform
from ..core.validation import Array
from ..paper.data import PAPER_MOVES_MM
from ..world.camera import BoardOutOfViewError
from ..world.scene import Scene, true_extrinsics
from .designs import Design, rotation_design, translation_design
from .noise import NOMINAL, REALISTIC, NoiseModel

#: The paper's board distance at position A (W1's tz, corrected), mm.
PAPER_BOARD_DISTANCE_MM = 1254.218


@dataclass(frozen=True)
class StudyCell:
    """One cell of the study: a noise model and the design settings.

    A factor of the study (:meth:`with_factor`) is a field of `noise` or one of the design settings.

    Attributes
    ----------
    noise : NoiseModel
        Every error source of the measurement chain.
    move_scale : float
        The translation design's moves as a multiple of the paper's (:data:`~handeye.paper.data.PAPER_MOVES_MM`).
    board_distance_mm : float
        Depth of the board origin in the camera at view A, mm (:func:`scene_at_distance`).
    n_images : int
        Images per design.
    """

    noise: NoiseModel = NOMINAL
    move_scale: float = 1.0
    board_distance_mm: float = PAPER_BOARD_DISTANCE_MM
    n_images: int = 3

    def with_factor(self, factor: str, value: float) -> "StudyCell":
        """This cell with one factor (a noise-model field or a design setting) set to `value`."""
        if factor in NOISE_FACTORS:
            return replace(self, noise=replace(self.noise, **{factor: float(value)}))
        if factor in DESIGN_FACTORS:
            return replace(self, **{factor: type(getattr(self, factor))(value)})
        raise ValueError(f"`factor`: expected one of {', '.join(NOISE_FACTORS + DESIGN_FACTORS)}, got {factor!r}")

    def factor(self, factor: str) -> float:
        """The value of one factor in this cell, in its library unit."""
        return float(getattr(self.noise, factor) if factor in NOISE_FACTORS else getattr(self, factor))


NOISE_FACTORS = tuple(f.name for f in fields(NoiseModel))
DESIGN_FACTORS = ("move_scale", "board_distance_mm", "n_images")
NOMINAL_CELL = StudyCell()
REALISTIC_CELL = StudyCell(noise=REALISTIC)

#: Methods of the study, with the design each runs on.
STUDY_METHODS = {"paper": "translations", "centroid": "translations", "ba_translation": "translations",
                 "tsai": "rotations", "park": "rotations", "ba_reprojection": "rotations"}

_JITTER_DEG = [0.0, 0.005, 0.01, 0.02, 0.05]
SWEEPS_FULL = {
    "pixel_sigma_px": [0.02, 0.05, 0.1, 0.2, 0.5, 1.0],
    "move_scale": [0.5, 1.0, 1.5, 2.0, 3.0],
    "board_distance_mm": [800.0, 1000.0, PAPER_BOARD_DISTANCE_MM, 1600.0, 2000.0],
    "touch_sigma_mm": [0.1, 0.2, 0.5, 1.0, 2.0],
    "repeatability_sigma_mm": [0.0, 0.014, 0.028, 0.056, 0.1],
    "jitter_sigma_rad": [float(np.radians(d)) for d in _JITTER_DEG],
    "focal_error": [-0.01, -0.003, 0.0, 0.003, 0.01],
    "principal_point_error_px": [0.0, 2.0, 5.0, 10.0],
    "k1_error": [0.0, 0.01, 0.03],
    "n_images": [3, 4, 6, 9],
}
SWEEPS_QUICK = {
    "pixel_sigma_px": [0.02, 0.1, 0.5, 1.0],
    "move_scale": [0.5, 1.0, 2.0, 3.0],
    "board_distance_mm": [800.0, PAPER_BOARD_DISTANCE_MM, 2000.0],
    "touch_sigma_mm": [0.1, 0.5, 2.0],
    "repeatability_sigma_mm": [0.0, 0.028, 0.1],
    "jitter_sigma_rad": [float(np.radians(d)) for d in (0.0, 0.005, 0.05)],
    "focal_error": [-0.01, 0.0, 0.01],
    "principal_point_error_px": [0.0, 5.0],
    "k1_error": [0.0, 0.03],
    "n_images": [3, 6],
}
PRESETS = {"quick": (SWEEPS_QUICK, 30), "full": (SWEEPS_FULL, 400)}

#: The method the headline cells (nominal, realistic) add, on both designs, against the full-model bound.
HEADLINE_METHOD = "ba_full"
#: The headline cells, by name.
HEADLINE_CELLS = {"nominal": NOMINAL_CELL, "realistic": REALISTIC_CELL}


def display_value(factor: str, value: float) -> float:
    """A factor's value in its display unit (degrees for the jitter, the library unit otherwise).

    Parameters
    ----------
    factor : str
        A factor of the study (:data:`NOISE_FACTORS` or :data:`DESIGN_FACTORS`); a name ending in
        ``_rad`` is an angle.
    value : float
        The factor's value in its library unit (px, mm, rad, relative, count).

    Returns
    -------
    float
        `value` in degrees for an angle, unchanged otherwise.
    """
    return float(np.degrees(value)) if factor.endswith("_rad") else float(value)


def cells_of(preset: str) -> list[StudyCell]:
    """The distinct cells a preset runs, in order: the sweeps' (shared nominal levels once), then the realistic cell.

    Parameters
    ----------
    preset : {"quick", "full"}
        A key of :data:`PRESETS`.

    Returns
    -------
    list of StudyCell
        Each sweep level's cell (the nominal cell once, though every factor has a level there), then
        :data:`REALISTIC_CELL`.
    """
    if preset not in PRESETS:
        raise ValueError(f"`preset`: expected one of {tuple(PRESETS)}, got {preset!r}")
    sweeps = PRESETS[preset][0]
    cells = dict.fromkeys(NOMINAL_CELL.with_factor(f, v) for f, levels in sweeps.items() for v in levels)
    return [*cells, REALISTIC_CELL]


def scene_at_distance(scene: Scene, distance_mm: float) -> Scene:
    """The paper's scene with the board moved along the line of sight of its centre until its origin is `distance_mm` deep at A.

    The board keeps its orientation, and its centre keeps its place in the image of view A (so a
    nearer board grows about the image point where it was, instead of sliding out of the image as
    it would if its corner, the origin, were kept on its own line of sight).  The depth is the
    origin's, as the paper's W1 gives it (:data:`PAPER_BOARD_DISTANCE_MM`).

    Parameters
    ----------
    scene : Scene
        The scene to move the board in (e.g. :func:`~handeye.world.scene.paper_scene`).
    distance_mm : float
        Depth of the board origin in the camera frame at view A (its z), mm; > 0.

    Returns
    -------
    Scene
        `scene` with a new ``T_target2base`` (board → base); everything else unchanged.
    """
    if not np.isfinite(distance_mm) or distance_mm <= 0:
        raise ValueError(f"`distance_mm`: expected a positive depth in mm, got {distance_mm!r}")
    T = true_extrinsics(scene, scene.T_gripper2base_A).copy()  # board → camera at A
    centre = T[:3, :3] @ scene.board.centroid + T[:3, 3]
    sight = centre / np.linalg.norm(centre)
    T[:3, 3] += (distance_mm - T[2, 3]) / sight[2] * sight
    return replace(scene, T_target2base=scene.T_gripper2base_A @ invert_transform(scene.T_gripper2cam) @ T)


#: The signs tried, in order, for the moves along a and a' when the commanded views lose the board.
MOVE_SIGNS = ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))


def translation_design_in_view(scene: Scene, n_images: int, move_mm: tuple[float, float]) -> Design:
    """The paper's translation design, its moves reversed where that keeps every view's board in the image.

    The moves keep their lengths and axes (a = base y, a' = base x, :func:`translation_design`);
    the first of :data:`MOVE_SIGNS` whose views all see every corner is used, so a sweep point
    that would lose the board is measured with the same move lengths rather than skipped
    (:func:`moves_from_design` reads back the signed moves used; the study records them per point).

    Parameters
    ----------
    scene : Scene
        The scene (its board at the cell's distance, :func:`scene_at_distance`).
    n_images : int
        Views of the design (≥ 2).
    move_mm : (float, float)
        Lengths of the moves along a (base y) and a' (base x), mm.

    Returns
    -------
    Design
        The design whose every view sees the whole board.

    Raises
    ------
    BoardOutOfViewError
        No choice of signs keeps the board in view (the message gives the paper's signs' reason).
    """
    first_error = None
    for sa, sb in MOVE_SIGNS:
        d = translation_design(scene, n_images, move_mm=(sa * move_mm[0], sb * move_mm[1]))
        try:
            d.check_in_view()
        except BoardOutOfViewError as exc:
            first_error = first_error or exc
            continue
        return d
    raise BoardOutOfViewError(f"no sign of the moves ({move_mm[0]:g} mm along a, {move_mm[1]:g} mm along a') keeps the board in view; "
                              f"with the paper's signs: {first_error}")


def moves_from_design(design: Design) -> list[float]:
    """The signed first moves along a (base y) and a' (base x) of a translation design.

    Parameters
    ----------
    design : Design
        A translation design (:func:`translation_design_in_view`); its ``Ts_gripper2base``, shape (n, 4, 4).

    Returns
    -------
    list of float
        ``[move along a, move along a']`` in mm, base frame; the second None with 2 views.
    """
    G = design.Ts_gripper2base[:, :3, 3]
    return [float(G[1, 1] - G[0, 1]), float(G[2, 0] - G[1, 0]) if len(G) > 2 else None]


def designs_for(scene: Scene, cell: StudyCell) -> dict[str, Design]:
    """Both designs for a cell, the translation moves reversed if needed to keep the board in view (:func:`translation_design_in_view`).

    Parameters
    ----------
    scene : Scene
        The study's scene (:func:`~handeye.world.scene.paper_scene` with distortion).
    cell : StudyCell
        Its board distance, move scale and number of images are used.

    Returns
    -------
    dict of str → Design
        ``{"translations": …, "rotations": …}``, the keys the values of :data:`STUDY_METHODS` name.

    Raises
    ------
    BoardOutOfViewError
        No sign of the moves keeps the board in every view.
    """
    sc = scene_at_distance(scene, cell.board_distance_mm)
    t = translation_design_in_view(sc, cell.n_images, move_mm=tuple(m * cell.move_scale for m in PAPER_MOVES_MM))
    return {"translations": t, "rotations": rotation_design(sc, cell.n_images)}


def held_out_points(scene: Scene) -> Array:
    """Board corners in the camera frame seen from 4 held-out poses (a 20° orbit): the points of the task error.

    The task error of an estimate X̂ is the mean distance, over these points, between where X̂⁻¹ and
    the true X⁻¹ put them in the gripper frame: how far off the arm would be sent to a point the
    camera sees near the board.

    Parameters
    ----------
    scene : Scene
        The scene whose board and camera are used.

    Returns
    -------
    ndarray, shape (4·m, 3)
        The m board corners of each of the 4 held-out views, camera frame, mm.
    """
    d = rotation_design(scene, 5, angle_deg=20.0)
    return np.concatenate([d.board.corners @ T[:3, :3].T + T[:3, 3] for T in d.Ts_target2cam[1:]])


def task_error_mm(estimate: Array, truth: Array, points_cam: Array) -> float:
    """Mean distance between the gripper-frame images of `points_cam` under ``estimate⁻¹`` and ``truth⁻¹``.

    Parameters
    ----------
    estimate, truth : ndarray, shape (4, 4)
        The estimated and the true X, ``T_gripper2cam`` (gripper → camera), mm.
    points_cam : ndarray, shape (k, 3)
        Points in the camera frame, mm (:func:`held_out_points`).

    Returns
    -------
    float
        The mean distance, mm.
    """
    D = np.linalg.inv(estimate) - invert_transform(truth)
    return float(np.linalg.norm(points_cam @ D[:3, :3].T + D[:3, 3], axis=1).mean())
