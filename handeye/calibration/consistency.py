"""The pose lists checked against themselves: does the board stay put across views under the solved X?

After a solve, :func:`check_consistency` recomputes the board's pose in the fixed frame — the base
(eye-in-hand) or the gripper (eye-to-hand) — from each view with the solved X; with consistent
data these agree to within what noise allows (:data:`CONSISTENCY_TRANSLATION_MM`,
:data:`CONSISTENCY_ROTATION_DEG`; :func:`pose_spread` is the package's one measure of that
scatter).  When they do not, or the solution is implausible, the common mix-ups of
:data:`MIXUPS` are tried (robot poses inverted, which is also the other setup; camera poses
inverted; both; the two lists swapped), each solved again with the same solver, and a
:class:`HandEyeConsistencyWarning` names the reading that fits far better; :func:`mixup_hint` is
the same diagnosis when OpenCV fails on the lists as declared.  :func:`board_consistency` and
:func:`board_on_gripper_consistency` are the checks for a user's own X.

The solvers that call this are :mod:`handeye.calibration.solvers`, which re-exports every public
name here.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..core.setups import Setup
from ..core.transforms import invert_transforms, rotvec_from_matrix
from ..core.validation import POSE_ATOL, Array, check_transform, check_transforms
from .observability import observability_report

#: A solver as the diagnosis calls it: (carrier poses (n, 4, 4), ``Ts_target2cam`` (n, 4, 4), method) →
#: ``T_cam2mount`` (4, 4), rows may hold NaN; raises ``ValueError`` when OpenCV gives up.
Solve = Callable[[Array, Array, str], Array]

#: Largest RMS scatter of the board's orientation across views (degrees) that noise explains.  A real
#: calibration (PnP orientation error 0.02–0.2° per view, robot orientation error ≤ 0.05°, the solved X's
#: own error) scatters by a few tenths of a degree; 1° is ~3× a poor one.  A mix-up scatters by the size of
#: the rotations in the motions (tens of degrees in a rotation-rich design).
CONSISTENCY_ROTATION_DEG = 1.0
#: Fixed part of the position tolerance (mm): robot absolute accuracy (0.1–1 mm) and PnP depth error.
#: The full tolerance adds the lever arm, ``radians(CONSISTENCY_ROTATION_DEG) · d`` with d the median
#: camera–board distance: a 1° orientation error of the camera moves the board it sees by d·π/180
#: (8.7 mm at 500 mm).  A mix-up scatters by the size of the motions' translations (tens to hundreds of mm).
CONSISTENCY_TRANSLATION_MM = 2.0
#: Another reading of the lists is named only if it fits this many times better (scatters over tolerances).
FAR_BETTER = 10.0
#: Fewest views for naming a mix-up.  With 3 views (2 independent motions) an inverted list fits exactly:
#: the half-turn about the common perpendicular of the two motions' screw axes maps each motion onto its
#: inverse, so AX = XB holds for the inverted reading too.  A third independent motion breaks the symmetry.
MIN_VIEWS_FOR_DIAGNOSIS = 4
#: Eye-in-hand plausibility: the camera is taken for misplaced when it sits more than this many times
#: farther from the flange than the board from the base, and farther than half its working distance
#: (a camera on the tool sits within ~100–250 mm of the flange; the board is in the arm's workspace,
#: typically ≥ 300 mm from the base, and the camera looks at it from 200–1000 mm).
CAMERA_OFFSET_RATIO = 2.0

#: The readings of the two lists tried when the declared one does not fit, with what each means.
MIXUPS = {
    "robot_inverted": "the robot poses are inverted (T_base2gripper passed as `Ts_gripper2base`), or the setup is {other}, not {setup}",
    "camera_inverted": "the camera poses are inverted (T_cam2target passed as `Ts_target2cam`)",
    "both_inverted": "both lists are inverted (T_base2gripper and T_cam2target passed)",
    "swapped": "the two lists are swapped (camera poses passed as `Ts_gripper2base`, robot poses as `Ts_target2cam`)",
}


class HandEyeConsistencyWarning(UserWarning):
    """The pose lists do not fit together as declared, and fit far better read another way."""


@dataclass(frozen=True)
class ConsistencyCheck:
    """How well the two pose lists agree under the solved X.

    Attributes
    ----------
    translation_mm, rotation_deg : float
        RMS scatter across views of the board's pose in the fixed frame (base for eye-in-hand,
        gripper for eye-to-hand); NaN translation for a rotation-only solution.
    tolerance_mm, tolerance_deg : float
        What noise explains (:data:`CONSISTENCY_TRANSLATION_MM`, :data:`CONSISTENCY_ROTATION_DEG`).
    board_in_front : bool
        Every ``T_target2cam`` puts the board in front of the camera (t_z > 0), as extrinsics must.
    camera_near_flange : bool
        Eye-in-hand: the solved camera is not implausibly far from the flange (:data:`CAMERA_OFFSET_RATIO`);
        always True for eye-to-hand.
    views_behind : int
        How many views put the board behind the camera.
    camera_offset_mm, board_distance_mm : float
        Eye-in-hand: the solved camera's distance from the flange and the board's mean distance from
        the base (NaN for eye-to-hand and rotation-only solutions).
    alternatives : dict
        ``{reading: (translation_mm, rotation_deg)}`` for the readings of :data:`MIXUPS` tried (only
        when the declared one is inconsistent or implausible).
    suspected : tuple of str
        The readings that fit far better (or, when the declared one is implausible, as well and
        plausibly), in the order of :data:`MIXUPS`; empty when none.

    Notes
    -----
    Swapping the lists, or inverting both, is an exact symmetry of AX = XB (the swapped reading's X is
    ``T_base2target``): the scatter cannot reveal it, only the plausibility checks can.  The board-in-front
    check tells inverted extrinsics apart when the target frame's z points away from the camera (a
    chessboard seen from the front: ``T_cam2target`` then has t_z < 0); with z toward the camera (ArUco
    style, the paper scene) both directions have t_z > 0, and a single inversion is named together with
    its symmetric partner (robot inverted or camera inverted: the data cannot choose).  The flange check
    catches eye-in-hand swaps and double inversions.  An eye-to-hand swap (or, with z toward the camera,
    double inversion) with the robot above its base passes every check and goes unnoticed; with 3 views no
    inversion can be seen at all (:data:`MIN_VIEWS_FOR_DIAGNOSIS`).
    """

    translation_mm: float
    rotation_deg: float
    tolerance_mm: float
    tolerance_deg: float
    board_in_front: bool = True
    camera_near_flange: bool = True
    views_behind: int = 0
    camera_offset_mm: float = float("nan")
    board_distance_mm: float = float("nan")
    alternatives: dict[str, tuple[float, float]] = field(default_factory=dict)
    suspected: tuple[str, ...] = ()

    @property
    def score(self) -> float:
        """Largest scatter over its tolerance (≤ 1: consistent); NaN translation counts as 0."""
        return _score(self.translation_mm, self.rotation_deg, self.tolerance_mm, self.tolerance_deg)

    @property
    def consistent(self) -> bool:
        return bool(self.score <= 1.0)

    @property
    def plausible(self) -> bool:
        return self.consistent and self.board_in_front and self.camera_near_flange


def _score(mm: float, deg: float, tol_mm: float, tol_deg: float) -> float:
    return max(deg / tol_deg, 0.0 if np.isnan(mm) else mm / tol_mm)


def pose_spread(Ts: Array) -> tuple[float, float]:
    """How much poses that should be one pose disagree: RMS distance and RMS angle to their mean pose.

    The package's one definition of board-in-base (eye-to-hand: board-on-gripper) consistency, used by
    :func:`board_consistency`, the solvers' mix-up diagnosis and ``handeye calibrate``
    (``consistency_translation_mm``, ``consistency_rotation_deg``, and the pose readings it compares).
    The mean pose is the mean position and the chordal L2 mean rotation (the rotation nearest to the sum
    of the rotation matrices, scipy's ``Rotation.mean``); both are least-squares centres, so the root mean
    square is the scatter they minimise, and the noise tolerances :data:`CONSISTENCY_TRANSLATION_MM` and
    :data:`CONSISTENCY_ROTATION_DEG` are stated for it.

    Parameters
    ----------
    Ts : ndarray, shape (n, 4, 4)
        The poses, one per view (e.g. ``T_target2base_i``), mm.

    Returns
    -------
    spread_mm : float
        ``√(mean_i |t_i − t̄|²)``, mm.
    spread_deg : float
        ``√(mean_i θ_i²)`` with θ_i the angle of ``R̄ᵀ·R_i``, degrees; NaN when a rotation block is not finite.
    """
    Ts = np.asarray(Ts, dtype=float)
    if Ts.ndim != 3 or Ts.shape[1:] != (4, 4) or len(Ts) == 0:
        raise ValueError(f"`Ts`: expected a stack of poses of shape (n, 4, 4) with n ≥ 1, got shape {Ts.shape}")
    p = Ts[:, :3, 3]
    mm = float(np.sqrt(np.mean(np.sum((p - p.mean(axis=0)) ** 2, axis=1))))
    if not np.all(np.isfinite(Ts[:, :3, :3])):
        return mm, float("nan")
    U, _, Vt = np.linalg.svd(Ts[:, :3, :3].sum(axis=0))
    R_mean = U @ np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))]) @ Vt
    angles = [np.linalg.norm(rotvec_from_matrix(R_mean.T @ R)) for R in Ts[:, :3, :3]]
    return mm, float(np.degrees(np.sqrt(np.mean(np.square(angles)))))


def _checked_lists(Ts_gripper2base: ArrayLike, Ts_target2cam: ArrayLike) -> tuple[Array, Array]:
    G = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL)
    W = check_transforms(Ts_target2cam, "Ts_target2cam", atol=POSE_ATOL)
    if len(G) != len(W) or len(G) < 2:
        raise ValueError(f"`Ts_gripper2base` and `Ts_target2cam`: expected one camera pose per robot pose, at least 2, "
                         f"got {len(G)} and {len(W)}")
    return G, W


def board_consistency(*, Ts_gripper2base: ArrayLike, T_cam2gripper: ArrayLike, Ts_target2cam: ArrayLike) -> tuple[float, float]:
    """Eye-in-hand self-consistency: how much the board's pose in the base differs between views.

    Each view gives ``T_target2base_i = T_gripper2base_i · T_cam2gripper · T_target2cam_i``; the board
    is fixed, so with consistent data and the right X these agree up to noise.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base, mm.
    T_cam2gripper : array_like, shape (4, 4)
        Camera → gripper (OpenCV's eye-in-hand result), mm.
    Ts_target2cam : array_like, shape (n, 4, 4)
        Board → camera, mm.

    Returns
    -------
    spread_mm, spread_deg : float
        RMS distance of the board origin from its mean position (mm) and RMS angle of the board's
        orientation from the chordal mean (degrees), across the n views.
    """
    G, W = _checked_lists(Ts_gripper2base, Ts_target2cam)
    return pose_spread(G @ check_transform(T_cam2gripper, "T_cam2gripper", atol=POSE_ATOL) @ W)


def board_on_gripper_consistency(*, Ts_gripper2base: ArrayLike, T_cam2base: ArrayLike, Ts_target2cam: ArrayLike) -> tuple[float, float]:
    """Eye-to-hand analogue of :func:`board_consistency`: the board's pose on the gripper across views.

    ``T_target2gripper_i = T_gripper2base_i⁻¹ · T_cam2base · T_target2cam_i`` (camera fixed, board
    carried by the gripper).

    Parameters
    ----------
    T_cam2base : array_like, shape (4, 4)
        Camera → base (OpenCV's eye-to-hand result), mm.
    Ts_gripper2base, Ts_target2cam
        As for :func:`board_consistency`.

    Returns
    -------
    spread_mm, spread_deg : float
        The scatter of the board's pose on the gripper, as :func:`board_consistency` measures it in the base.
    """
    G, W = _checked_lists(Ts_gripper2base, Ts_target2cam)
    return pose_spread(invert_transforms(G) @ check_transform(T_cam2base, "T_cam2base", atol=POSE_ATOL) @ W)


def _reading_check(G: Array, W: Array, T: Array, setup: Setup) -> ConsistencyCheck:
    """Scatter and plausibility of one reading of the lists, solved as `T` (camera → fixed)."""
    rotation_only = not np.all(np.isfinite(T[:3, 3]))
    T0 = T.copy()
    T0[:3, 3] = np.where(np.isfinite(T[:3, 3]), T[:3, 3], 0.0)  # NaN · 0 would spoil the rotation blocks too
    board = setup.targets_in_holder(Ts_gripper2base=G, T_cam2mount=T0, Ts_target2cam=W)  # fixed frame per view
    mm, deg = pose_spread(board)
    mm = float("nan") if rotation_only else mm
    distance = float(np.median(np.linalg.norm(W[:, :3, 3], axis=1)))
    tol_mm = CONSISTENCY_TRANSLATION_MM + np.radians(CONSISTENCY_ROTATION_DEG) * distance
    near, offset, board_distance = True, float("nan"), float("nan")
    if setup.camera_on_gripper and not rotation_only:
        offset, board_distance = float(np.linalg.norm(T[:3, 3])), float(np.linalg.norm(board[:, :3, 3].mean(axis=0)))
        near = not (offset > CAMERA_OFFSET_RATIO * board_distance and offset > distance / CAMERA_OFFSET_RATIO)
    behind = int(np.sum(W[:, 2, 3] <= 0))
    return ConsistencyCheck(translation_mm=mm, rotation_deg=deg, tolerance_mm=float(tol_mm), tolerance_deg=CONSISTENCY_ROTATION_DEG,
                            board_in_front=behind == 0, camera_near_flange=near, views_behind=behind,
                            camera_offset_mm=offset, board_distance_mm=board_distance)


def _readings(G: Array, W: Array) -> dict[str, tuple[Array, Array]]:
    Gi, Wi = invert_transforms(G), invert_transforms(W)
    return {"robot_inverted": (Gi, W), "camera_inverted": (G, Wi), "both_inverted": (Gi, Wi), "swapped": (W, G)}


def _try_reading(G: Array, W: Array, setup: Setup, method: str, rotation_only: bool, solve: Solve) -> ConsistencyCheck | None:
    hand = setup.carriers(G)
    if not observability_report(Ts_gripper2base=hand, check=False).support[method][0]:
        return None
    try:
        T = solve(hand, W, method)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if rotation_only:
        T[:3, 3] = np.nan
    return _reading_check(G, W, T, setup)


def check_consistency(G: Array, W: Array, T: Array, *, setup: Setup, method: str, rotation_only: bool, determined: bool,
                      solve: Solve) -> ConsistencyCheck:
    """The declared reading's check; if it is off, try :data:`MIXUPS` and warn when one fits far better.

    Parameters
    ----------
    G, W : ndarray, shape (n, 4, 4)
        The checked lists (:func:`~handeye.calibration.solvers.check_pose_pairs`): ``Ts_gripper2base``
        (gripper → base) and ``Ts_target2cam`` (board → camera), mm.
    T : ndarray, shape (4, 4)
        The solution, ``T_cam2mount`` (camera → gripper eye-in-hand, camera → base eye-to-hand), mm;
        a NaN translation for a rotation-only solution.
    setup : Setup
        Where the camera is mounted and the board held.
    method : str
        The OpenCV solver that gave `T` (:data:`~handeye.calibration.names.SOLVERS`); the readings are solved with it.
    rotation_only : bool
        Only the rotation was asked for: the readings' translations are ignored too.
    determined : bool
        The poses determine what was asked; if not, no reading is tried.
    solve : callable
        The solver call (:data:`Solve`) that gave `T`.

    Returns
    -------
    ConsistencyCheck
        The declared reading's scatter and plausibility; with ``alternatives`` and ``suspected`` when
        the readings were tried (fewer than :data:`MIN_VIEWS_FOR_DIAGNOSIS` views: never).

    Warns
    -----
    HandEyeConsistencyWarning
        A reading of :data:`MIXUPS` fits far better (or as well, plausibly, where the declared one is implausible).
    """
    declared = _reading_check(G, W, T, setup)
    if declared.plausible or not determined or len(G) < MIN_VIEWS_FOR_DIAGNOSIS:
        return declared
    tried, suspects = _diagnose(G, W, declared, setup=setup, method=method, rotation_only=rotation_only, solve=solve)
    out = ConsistencyCheck(**{**declared.__dict__, "alternatives": {k: (v.translation_mm, v.rotation_deg) for k, v in tried.items()},
                              "suspected": tuple(suspects)})
    if suspects:
        warnings.warn(_mixup_message(out, tried, setup, method, len(G)), HandEyeConsistencyWarning, stacklevel=3)
    return out


def _diagnose(G: Array, W: Array, declared: ConsistencyCheck, *, setup: Setup, method: str, rotation_only: bool,
              solve: Solve) -> tuple[dict[str, ConsistencyCheck], list[str]]:
    """The readings of :data:`MIXUPS` that can be solved, and those that fit far better than `declared`."""
    tried = {name: _try_reading(g, w, setup, method, rotation_only, solve) for name, (g, w) in _readings(G, W).items()}
    tried = {k: v for k, v in tried.items() if v is not None and np.isfinite(v.score)}
    if "robot_inverted" in tried:  # the same numbers as the other setup, where a far camera is normal (eye-to-hand)
        tried["robot_inverted"] = ConsistencyCheck(**{**tried["robot_inverted"].__dict__, "camera_near_flange": True})
    score = declared.score if np.isfinite(declared.score) else np.inf  # a NaN solution counts as infinitely off
    # the data say so: a reading that fits far better
    suspects = [k for k, v in tried.items() if v.board_in_front and v.camera_near_flange and score > 1.0 and v.score * FAR_BETTER <= score]
    if not (declared.board_in_front and declared.camera_near_flange):
        # implausible as declared: the readings AX = XB cannot tell from it (they fit as well), if plausible
        suspects += [k for k, v in tried.items() if v.plausible and v.score <= max(score, 1.0) and k not in suspects]
    suspects.sort(key=list(MIXUPS).index)
    return tried, suspects


def mixup_hint(G: Array, W: Array, *, setup: Setup, method: str, rotation_only: bool, solve: Solve) -> str:
    """When OpenCV fails on the declared lists: the mix-up that lets it solve, if one does (else "").

    Parameters
    ----------
    G, W, setup, method, rotation_only, solve
        As for :func:`check_consistency` (no solution: OpenCV failed on the lists as declared).

    Returns
    -------
    str
        ``"; the lists do fit read another way, likely mix-up: …"`` naming each reading of
        :data:`MIXUPS` that solves and fits, with its scatter; "" when none does or with fewer than
        :data:`MIN_VIEWS_FOR_DIAGNOSIS` views.
    """
    if len(G) < MIN_VIEWS_FOR_DIAGNOSIS:
        return ""
    nan = float("nan")
    declared = ConsistencyCheck(translation_mm=nan, rotation_deg=nan, tolerance_mm=nan, tolerance_deg=CONSISTENCY_ROTATION_DEG)
    tried, suspects = _diagnose(G, W, declared, setup=setup, method=method, rotation_only=rotation_only, solve=solve)
    if not suspects:
        return ""
    names = [MIXUPS[k].format(setup=setup.name, other=setup.other.name) + f" ({_spreads(tried[k])})" for k in suspects]
    return "; the lists do fit read another way, likely mix-up: " + "; or ".join(names)


#: A spread below this (mm, deg) is floating-point rounding of an exact fit, not data: its digits differ between
#: CPUs and with the solvers' length unit (2.59e-12 vs 2.62e-12 mm when the unit changed), so it shows as "< 1e-6".
ROUNDING_SPREAD = 1e-6


def _spreads(c: ConsistencyCheck) -> str:
    shown = lambda x: "< 1e-6 " if abs(x) < ROUNDING_SPREAD else f"{x:.3g} "  # noqa: E731
    return f"{shown(c.translation_mm)}mm / {shown(c.rotation_deg).rstrip()}° RMS"


def _mixup_message(check: ConsistencyCheck, tried: dict[str, ConsistencyCheck], setup: Setup, method: str, n: int) -> str:
    where = f"the {setup.holder}"
    head = f"calibrate_opencv({method!r}, {setup.name}): "
    if not np.isfinite(check.score):
        head += f"OpenCV's {method} returns NaN on the pose lists as declared"
    elif not check.consistent:
        head += (f"the pose lists do not fit together as declared: the board's pose in {where} scatters by {_spreads(check)} "
                 f"across the {n} views, where noise explains ≈ {check.tolerance_mm:.3g} mm / {check.tolerance_deg:.3g}°")
    else:
        head += f"the pose lists fit together as declared ({_spreads(check)} across the {n} views)"
    why = []
    if not check.board_in_front:
        why.append(f"`Ts_target2cam` puts the board behind the camera (t_z ≤ 0) in {check.views_behind} of {n} views, "
                   "which extrinsics never do")
    if not check.camera_near_flange:
        why.append(f"the solved camera sits {check.camera_offset_mm:.0f} mm from the flange, the board only "
                   f"{check.board_distance_mm:.0f} mm from the base")
    if why:
        head += ", but implausibly: " + "; ".join(why)
    names = [MIXUPS[k].format(setup=setup.name, other=setup.other.name) + f" ({_spreads(tried[k])})" for k in check.suspected]
    body = (f"; likely mix-up: {names[0]}" if len(names) == 1 else
            "; likely one of these readings, which fit and which AX = XB cannot tell apart: " + "; or ".join(names))
    return head + body + ". The X returned is then wrong: fix the input and solve again."


__all__ = ["CONSISTENCY_ROTATION_DEG", "CONSISTENCY_TRANSLATION_MM", "FAR_BETTER", "MIN_VIEWS_FOR_DIAGNOSIS", "CAMERA_OFFSET_RATIO",
           "MIXUPS", "HandEyeConsistencyWarning", "ConsistencyCheck", "Solve", "pose_spread", "board_consistency",
           "board_on_gripper_consistency", "check_consistency", "mixup_hint"]
