"""The world of a simulated data set and its commanded poses: seed-independent, no images (:func:`simulated_design`).

* the paper's camera (752 × 480 px, f ≈ 1333 px, no distortion; or the `camera` given: :func:`handeye.vision.opencv.render_target`
  draws through a homography) and the UR10 of :func:`handeye.world.scene.paper_scene`;
* the targets of :data:`TARGETS`, about 250 × 190 mm (the single tag 100 mm) with a white margin of half a square (tag);
* eye-in-hand: the camera on the flange by the scene's ground-truth X (``T_gripper2cam``); the target lies fixed
  in the base frame, placed so that at the paper's position A it faces the camera :data:`DISTANCE_MM` away, tilted
  by 20° (nearer than the paper's 1.25 m: the target fills ~370 × 280 px and PnP recovers its pose to a few
  tenths of a mm);
* eye-to-hand: the camera fixed on a stand (:data:`T_CAM2BASE`: 1.3 m out and 0.9 m up from the base, looking
  down at 45° at the workspace in front of the arm) and the target on the flange, printed side out, its centre
  20 mm in front of the flange on the flange axis;
* ``design="rotations"``: the target turned by :data:`TILT_DEG` about axes spread by the golden angle (with a
  roll), its centre moved up to :data:`SPREAD_MM` in the camera frame from view to view — rotation-rich and
  non-concentric (every AX = XB solver is determined), with tilts varied enough for a Zhang calibration from
  the same views; views that would not show the whole printed target with :data:`VIEW_MARGIN_PX` to spare,
  or put neighbouring points closer than :data:`MIN_SPACING_PX`, are skipped;
* ``design="translations"`` (eye-in-hand only): the paper's — :func:`handeye.experiments.designs.translation_design`
  from position A (37 mm along base y, 55 mm along base x, …) and the touched target origin in ``[touch]``.

Every commanded pose is checked against the UR10's inverse kinematics (the arm reaches it within its joint
limits).  This module owns that world (:class:`SimulatedDesign`, :func:`simulated_design`), its numbers
(:data:`TARGETS`, :data:`DISTANCE_MM`, :data:`TILT_DEG`, :data:`SPREAD_MM`, …) and the test of a view
(:func:`target_in_view`); :mod:`handeye.realdata.simulated` renders and writes it, and re-exports its names.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..core.setups import setup_named
from ..core.transforms import invert_transform, matrix_from_rotvec, transform_from
from ..core.validation import Array
from ..experiments.designs import translation_design
from ..paper.data import PAPER_MOVES_MM
from ..vision.targets import Target
from ..world.camera import BoardOutOfViewError, PinholeCamera, project_points
from ..world.robot import UnreachablePoseError, inverse_kinematics
from ..world.scene import paper_scene
from .dataset import SETUPS

#: The simulated targets, about 250 × 190 mm each: a chessboard of 9 × 6 inner corners (10 × 7 squares) of 25 mm,
#: whose colours fix its ordering, and a ChArUco board of 9 × 7 squares of 25 mm with 18 mm markers (48 corners;
#: 7 × 5 squares of 30 mm give 24 corners and twice the PnP error at 1 m); and one AprilTag (36h11, id 0) of :data:`TAG_MM`.
#: The simulated tag's side, mm: ~150 px at :data:`DISTANCE_MM`, as large as the boards' printed height (200 mm) allows with its margin.
TAG_MM = 100.0
TARGETS = {"chessboard": Target("chessboard", (9, 6), 25.0), "charuco": Target("charuco", (9, 7), 25.0, 18.0, "DICT_5X5_100"),
           "apriltag": Target("apriltag", (1, 1), TAG_MM, TAG_MM, "DICT_APRILTAG_36h11", 0)}
DESIGNS = ("rotations", "translations")
#: Camera → target centre at the reference view, mm.
DISTANCE_MM = 900.0
#: Tilt of the target in each view of the rotation design (about an axis near the image plane), degrees.
TILT_DEG = 25.0
#: How far the target centre moves in the camera frame from view to view (x, y sideways; z nearer/farther), mm.
SPREAD_MM = (50.0, 30.0, 100.0)
#: The paper's moves along a (base y) and a' (base x), mm.
MOVE_MM = PAPER_MOVES_MM
#: The printed target (with its white margin) stays this far inside the image, px.
VIEW_MARGIN_PX = 10.0
#: Neighbouring target points at least this far apart in the image, px.
MIN_SPACING_PX = 20.0
#: Most views a data set may have (200: the issue's large-data-set benchmark, ``benchmarks/bench_calibrate.py --views 200``).
MAX_VIEWS = 200
#: The printed target's white margin, in squares.
MARGIN_SQUARES = 0.5

#: Eye-to-hand: the camera :data:`DISTANCE_MM` from a point of the workspace, looking down at it at 45°.
_LOOK_AT_BASE_MM = np.array([650.0, 250.0, 300.0])
_VIEW_DIRECTION = np.array([-0.55, -0.25, -0.6])  # camera → workspace, base frame


def _camera_pose(look_at: Array, direction: Array, distance: float) -> Array:
    z = direction / np.linalg.norm(direction)
    down = np.array([0.0, 0.0, -1.0])
    y = down - (down @ z) * z
    y /= np.linalg.norm(y)
    return transform_from(R=np.column_stack([np.cross(y, z), y, z]), t=look_at - distance * z)


T_CAM2BASE = _camera_pose(_LOOK_AT_BASE_MM, _VIEW_DIRECTION, DISTANCE_MM)
#: Flange frame of the mounted target's *centre* (the target frame's origin depends on the target type).
_T_CENTRE2GRIPPER = transform_from(R=np.diag([1.0, -1.0, -1.0]), t=[0.0, 0.0, 20.0])
#: Eye-to-hand: a start configuration from which the IK reaches the design's flange poses.
Q_START_EYE_TO_HAND = np.array([0.6, -1.7, -2.2, -1.8, -1.4, 0.0])


@dataclass(frozen=True)
class SimulatedDesign:
    """The seed-independent part of a simulated data set: the world and the commanded poses (mm, radians).

    Attributes
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
    design : {"rotations", "translations"}
    target : Target
    camera : PinholeCamera
        The true intrinsics (no distortion).
    T_cam2mount : ndarray, shape (4, 4)
        Eye-in-hand ``T_cam2gripper`` (camera → gripper); eye-to-hand ``T_cam2base`` (camera → base).
    T_target2holder : ndarray, shape (4, 4)
        Eye-in-hand ``T_target2base``; eye-to-hand ``T_target2gripper``.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The commanded poses, gripper → base.
    qs : ndarray, shape (n, 6)
        The UR10's joint angles reaching them.
    """

    setup: str
    design: str
    target: Target
    camera: PinholeCamera
    T_cam2mount: Array
    T_target2holder: Array
    Ts_gripper2base: Array
    qs: Array

    def Ts_target2cam(self, Ts_gripper2base: Array | None = None) -> Array:
        """Target → camera at `Ts_gripper2base` (default: the commanded poses), shape (n, 4, 4)."""
        Gs = self.Ts_gripper2base if Ts_gripper2base is None else np.asarray(Ts_gripper2base, dtype=float)
        # eye-in-hand T_gripper2cam · T_base2gripper · T_target2base; eye-to-hand T_base2cam · T_gripper2base · T_target2gripper
        return setup_named(self.setup).predicted_target2cam(Ts_gripper2base=Gs, T_cam2mount=self.T_cam2mount,
                                                            T_target2holder=self.T_target2holder)


@functools.lru_cache(maxsize=1)
def _scene():
    return paper_scene()


def _outline(target: Target) -> Array:
    """The printed target's corners (white margin included, as :func:`~handeye.vision.opencv.target_picture` draws it), mm."""
    p = target.pitch_mm
    if target.type == "chessboard":
        x0, x1, y0, y1 = -p, target.size[0] * p, -p, target.size[1] * p
    elif target.type == "apriltag":  # the tags' corners are the outline's
        (x0, y0), (x1, y1) = target.object_points[:, :2].min(axis=0), target.object_points[:, :2].max(axis=0)
    else:
        x0, x1, y0, y1 = 0.0, target.size[0] * p, 0.0, target.size[1] * p
    m = MARGIN_SQUARES * p
    x0, x1, y0, y1 = x0 - m, x1 + m, y0 - m, y1 + m
    return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])


def _centre(target: Target) -> Array:
    return target.object_points.mean(axis=0)


def target_in_view(camera: PinholeCamera, target: Target, T_target2cam: Array) -> bool:
    """Whether a view shows the whole printed target well enough to be part of a design.

    Parameters
    ----------
    camera : PinholeCamera
        The true camera.
    target : Target
        A chessboard or ChArUco target (its printed outline includes the white margin).
    T_target2cam : array, shape (4, 4)
        Target frame → camera frame, mm.

    Returns
    -------
    bool
        True if the target is seen from its printed side, its outline lies :data:`VIEW_MARGIN_PX` inside the
        image, and neighbouring points are at least :data:`MIN_SPACING_PX` apart.
    """
    if T_target2cam[:3, 2] @ T_target2cam[:3, 3] <= 0:
        return False
    try:
        uv = project_points(camera, T_target2cam, _outline(target))
    except BoardOutOfViewError:
        return False
    m = VIEW_MARGIN_PX
    if not np.all((uv >= m) & (uv <= [camera.width - 1 - m, camera.height - 1 - m])):
        return False
    cols, rows = target.grid
    uv = project_points(camera, T_target2cam, target.object_points, check_view=False)
    if target.type == "apriltag":  # neighbouring points: the corners of each tag
        return bool(np.linalg.norm(uv.reshape(-1, 4, 2) - np.roll(uv.reshape(-1, 4, 2), 1, axis=1), axis=2).min() >= MIN_SPACING_PX)
    uv = uv.reshape(rows, cols, 2)
    spacing = min(np.linalg.norm(np.diff(uv, axis=0), axis=2).min(), np.linalg.norm(np.diff(uv, axis=1), axis=2).min())
    return bool(spacing >= MIN_SPACING_PX)


def _facing(target: Target, rotvec: Array, centre_cam: Array) -> Array:
    """``T_target2cam``: the target's printed side towards the camera, turned by `rotvec`, its centre at `centre_cam`."""
    R = matrix_from_rotvec(rotvec)
    return transform_from(R=R, t=centre_cam - R @ _centre(target))


def _reference_view(target: Target) -> Array:
    """The target straight ahead at :data:`DISTANCE_MM`, tilted by 20° (PnP determines a nearly fronto-parallel
    target's tilt poorly: 0.1° and more from corners off by 0.1 px)."""
    return _facing(target, np.radians([15.0, 12.0, 5.0]), np.array([0.0, 0.0, DISTANCE_MM]))


def _rotation_views(target: Target, camera: PinholeCamera, n: int, reachable, first_view: int = 0) -> list[Array]:
    """`n` target → camera poses of the rotation design (see the module docstring) that `reachable` accepts,
    taken along the golden-angle sequence from its term `first_view` on."""
    golden = math.pi * (3 - math.sqrt(5))
    sx, sy, sz = SPREAD_MM
    views: list[Array] = []
    k = first_view - 1
    while len(views) < n:
        k += 1
        if k - first_view > 40 * n + 40:
            raise ValueError(f"`n_views`: could place only {len(views)} views of the {target.size[0]} × {target.size[1]} "
                             f"{target.type} of {target.pitch_mm:g} mm in the image, got n_views = {n}; use fewer views or a smaller target")
        phi = golden * k
        axis = np.array([math.cos(phi), math.sin(phi), 0.35 * (-1) ** k])
        psi = phi + math.pi
        centre = np.array([sx * math.cos(psi), sy * math.sin(psi), DISTANCE_MM + sz * (-1) ** (k + 1)])
        T = _facing(target, math.radians(TILT_DEG) * axis / np.linalg.norm(axis), centre)
        if target_in_view(camera, target, T) and reachable(T):
            views.append(T)
    return views


def _ik(T_gripper2base: Array, q_start: Array) -> Array | None:
    try:
        return inverse_kinematics(_scene().arm, T_gripper2base, q_start=q_start, tol_mm=1e-6)
    except UnreachablePoseError:
        return None


def check_choice(value: object, name: str, allowed: tuple[str, ...]) -> str:
    """`value`, checked to be one of the strings `allowed`.

    Parameters
    ----------
    value : object
        What the caller passed.
    name : str
        The argument's name, for the message.
    allowed : tuple of str
        The choices.

    Returns
    -------
    str
        `value`.

    Raises
    ------
    ValueError
        Naming the argument, the choices and what arrived.
    """
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"`{name}`: expected one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _check_target(target: object) -> Target:
    if isinstance(target, Target):
        if target.type not in TARGETS:
            raise ValueError(f"`target`: expected a chessboard, ChArUco or AprilTag Target (the renderer draws no circle grids here), got a {target.type!r} target")
        return target
    return TARGETS[check_choice(target, "target", tuple(TARGETS))]


def _check_n_views(n_views: object, design: str) -> int:
    if isinstance(n_views, bool) or not isinstance(n_views, (int, np.integer)) or not 3 <= n_views <= MAX_VIEWS:
        raise ValueError(f"`n_views`: expected a whole number from 3 (a hand-eye calibration needs ≥ 2 motions) to "
                         f"{MAX_VIEWS}, got {n_views!r}" + (" (≥ 6 recommended for a rotation design)" if design == "rotations" else ""))
    return int(n_views)


def _world(setup: str, target: Target) -> tuple[Array, Array, Callable[[Array], Array], Array]:
    """``(T_cam2mount, T_target2holder, gripper pose from a T_target2cam, IK start)`` of `setup` (module docstring)."""
    scene = _scene()
    if setup_named(setup).camera_on_gripper:
        X = scene.T_gripper2cam
        T_cam2gripper = invert_transform(X)
        T_target2base = scene.T_gripper2base_A @ T_cam2gripper @ _reference_view(target)  # facing the camera at A
        return T_cam2gripper, T_target2base, lambda T_target2cam: T_target2base @ invert_transform(T_target2cam) @ X, scene.q_A
    T_target2gripper = _T_CENTRE2GRIPPER @ transform_from(R=np.eye(3), t=-_centre(target))
    T_gripper2target = invert_transform(T_target2gripper)
    return T_CAM2BASE, T_target2gripper, lambda T_target2cam: T_CAM2BASE @ T_target2cam @ T_gripper2target, Q_START_EYE_TO_HAND


def _translation_poses(target: Target, camera: PinholeCamera, T_target2base: Array, n: int, q_start: Array) -> tuple[Array, list[Array]]:
    """The paper's translation design from position A (eye-in-hand), each view checked in the image and reachable."""
    scene = _scene()
    Gs = translation_design(replace(scene, T_target2base=T_target2base), n, MOVE_MM).Ts_gripper2base
    qs = []
    for k, G in enumerate(Gs):
        if not target_in_view(camera, target, scene.T_gripper2cam @ invert_transform(G) @ T_target2base):
            raise ValueError(f"`n_views`: the translation design moves the {target.type} out of the image at view {k + 1}; "
                             f"expected at most {k} views, got n_views = {n}")
        q = _ik(G, q_start)
        if q is None:
            raise ValueError(f"`n_views`: the UR10 does not reach view {k + 1} of the translation design; got n_views = {n}")
        qs.append(q)
    return Gs, qs


def simulated_design(*, setup: str = "eye_in_hand", target: str | Target = "chessboard", design: str = "rotations",
                     n_views: int = 10, camera: PinholeCamera | None = None, first_view: int = 0) -> SimulatedDesign:
    """The world and the commanded poses of a simulated data set (no randomness; see the module docstring).

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
    target : {"chessboard", "charuco", "apriltag"} or Target
        One of :data:`TARGETS`, or another chessboard, ChArUco or AprilTag target that fits the views.
    design : {"rotations", "translations"}
        Rotation-rich views, or the paper's translations (eye-in-hand only).
    n_views : int
        3 to :data:`MAX_VIEWS`.
    camera : PinholeCamera, optional
        Default the paper's (:func:`handeye.world.camera.paper_camera`); it only decides which views are in
        the image: the target is placed the same way in the camera frame whatever the camera.
    first_view : int
        Rotation design only: start the design's golden-angle sequence of views at this term (0 to 1000), so
        that different values give different, equally rich sets of views (a study over designs; 0 is the
        default set).

    Returns
    -------
    SimulatedDesign
        Read-only arrays: the hand-eye and target mounts, the commanded ``Ts_gripper2base`` (mm) and the
        UR10's joint angles reaching them.

    Raises
    ------
    ValueError
        An unknown `setup`, `target` or `design`; ``design="translations"`` with ``setup="eye_to_hand"``;
        `n_views` not a whole number in [3, :data:`MAX_VIEWS`], or more views than fit in the image.
    """
    setup = check_choice(setup, "setup", SETUPS)
    tgt = _check_target(target)
    design = check_choice(design, "design", DESIGNS)
    if design == "translations" and not setup_named(setup).camera_on_gripper:
        raise ValueError(f"`design`: 'translations' is the paper's eye-in-hand protocol (the touched origin is fixed in the base), "
                         f"got it with setup = {setup!r}; use design = 'rotations'")
    n = _check_n_views(n_views, design)
    cam = _check_camera(camera)
    if isinstance(first_view, bool) or not isinstance(first_view, (int, np.integer)) or not 0 <= first_view <= 1000:
        raise ValueError(f"`first_view`: expected a whole number in [0, 1000], got {first_view!r}")
    if first_view and design != "rotations":
        raise ValueError(f"`first_view`: only the rotation design has a sequence of views to start elsewhere, got "
                         f"first_view = {first_view} with design = {design!r}")
    T_cam2mount, T_target2holder, gripper, q_start = _world(setup, tgt)
    if design == "translations":
        Gs, qs = _translation_poses(tgt, cam, T_target2holder, n, q_start)
    else:
        qs = []

        def reachable(T_target2cam: Array) -> bool:
            q = _ik(gripper(T_target2cam), q_start)
            if q is not None:
                qs.append(q)
            return q is not None

        Gs = np.stack([gripper(T) for T in _rotation_views(tgt, cam, n, reachable, int(first_view))])
    arrays = [np.array(a, dtype=float) for a in (T_cam2mount, T_target2holder, Gs, qs)]
    for a in arrays:
        a.setflags(write=False)
    return SimulatedDesign(setup, design, tgt, cam, *arrays)


def _check_camera(camera: object) -> PinholeCamera:
    if camera is None:
        return _scene().camera
    if not isinstance(camera, PinholeCamera):
        raise ValueError(f"`camera`: expected a handeye.world.camera.PinholeCamera or None, got {type(camera).__name__}")
    if any(camera.dist):
        raise ValueError(f"`camera`: expected no distortion (the renderer draws the target through a homography), "
                         f"got dist = {camera.dist}")
    return camera


def design_description(d: SimulatedDesign) -> dict:
    """The seed-independent description of a design, as ``truth.json`` records it under ``design``.

    Parameters
    ----------
    d : SimulatedDesign
        From :func:`simulated_design`.

    Returns
    -------
    dict
        ``name``, ``n_views``, ``distance_mm`` and ``arm``; the design's own numbers — ``tilt_deg`` and
        ``spread_mm`` for rotations, ``move_mm`` for the paper's translations —; and a one-sentence ``summary``
        of how the views were chosen.
    """
    out = {"name": d.design, "n_views": len(d.Ts_gripper2base), "distance_mm": DISTANCE_MM, "arm": _scene().arm.name}
    if d.design == "rotations":
        out.update(tilt_deg=TILT_DEG, spread_mm=list(SPREAD_MM), summary=(
            f"the target turned by {TILT_DEG:g}° about axes spread by the golden angle (with a roll), its centre moved up to "
            f"{SPREAD_MM} mm in the camera frame; views not showing the whole target skipped"))
    else:
        out.update(move_mm=list(MOVE_MM), summary="the paper's: pure translations from position A along base y and x in turn, "
                   "and the touched target origin")
    return out
