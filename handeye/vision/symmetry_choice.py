"""Choosing each view's ordering of a symmetric target from the robot motion, without OpenCV.

A target that looks the same turned (:func:`handeye.vision.targets.target_symmetries`) may be reported in a
different ordering in each view; :func:`resolve_symmetries` picks one per view so that every camera motion
turns by the same angle as its gripper motion (the angle is invariant under the hand-eye transform), and
re-expresses the poses in view 0's target frame.  This module owns that choice, its thresholds
(:data:`FIT_DEG`, :data:`FIT_MM`) and its records (:class:`SymmetryChoice`, :class:`SymmetryResolution`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..core.motions import is_translation
from ..core.transforms import rotvec_from_matrix
from ..core.validation import POSE_ATOL, Array, check_transforms

if TYPE_CHECKING:
    from .targets import Symmetry

#: Default thresholds of :func:`resolve_symmetries`, from the ROS-Industrial data set (15 views, 10 × 10 grid):
#: with its nominal intrinsics a right choice misses the gripper's angle by 1.4–5.1° (median over the other
#: views), with intrinsics calibrated from the same images by 0.3–1.7°; a wrong turn by 30–69°, and by
#: 90°/180° against a view reached by a pure translation.  10° is twice the worst right miss, a third of
#: the best wrong one.  With calibrated intrinsics 3° is the tighter choice.  Translations: right choices
#: miss |t| (or the screw's slide) by 5–52 mm with nominal intrinsics, wrong ones by 55–194 mm.
FIT_DEG = 10.0
FIT_MM = 20.0


@dataclass(frozen=True)
class SymmetryChoice:
    """The symmetry chosen for one view, relative to view 0, and how well it fits.

    `status`: ``"reference"`` (view 0), ``"resolved"``, ``"ambiguous"`` (two symmetries fit equally:
    drop the view or fix its ordering otherwise), ``"no fit"`` (none fits: a bad pose, a bad robot pose
    or a mismatched pair), ``"conflict"`` (the detector fixed the ordering, e.g. by the origin dot,
    and the robot motion says otherwise).  `method`: what decided — ``"view 0"``, ``"rotation angle"``,
    ``"translation"`` or ``"none"``.
    """

    view: int
    symmetry: str
    status: str
    method: str
    mismatch_deg: float
    runner_up: str | None = None
    runner_up_deg: float | None = None
    translation_mm: float | None = None
    runner_up_mm: float | None = None


@dataclass(frozen=True)
class SymmetryResolution:
    """Per-view choices and the poses re-expressed in view 0's target frame."""

    choices: tuple[SymmetryChoice, ...]
    symmetries: tuple[Symmetry, ...]
    Ts_target2cam: Array
    fit_deg: float
    fit_mm: float

    @property
    def ok(self) -> bool:
        """True if every view is the reference or resolved."""
        return all(c.status in ("reference", "resolved") for c in self.choices)

    def summary(self) -> str:
        lines = [f"{'view':>4}  {'symmetry':<10} {'status':<10} {'by':<15} {'mismatch':>9}  runner-up"]
        for c in self.choices:
            ru = "" if c.runner_up is None else f"{c.runner_up} {c.runner_up_deg:.2f}°"
            if c.translation_mm is not None and c.runner_up_mm is not None:
                ru += f" (translation {c.translation_mm:.1f} vs {c.runner_up_mm:.1f} mm)"
            lines.append(f"{c.view:>4}  {c.symmetry:<10} {c.status:<10} {c.method:<15} {c.mismatch_deg:>8.2f}°  {ru}")
        return "\n".join(lines)


def _motion(T_a: Array, T_b: Array, eye_in_hand: bool, *, camera: bool) -> Array:
    """Motion between views a and b whose rotation angle is invariant under the hand-eye transform.

    Eye-in-hand: ``M_cam = T_target2cam_b · T_target2cam_a⁻¹`` and ``M_gripper = T_gripper2base_b⁻¹ ·
    T_gripper2base_a`` (``M_gripper · X = X · M_cam``, X = T_cam2gripper).  Eye-to-hand (target on the
    gripper): ``T_target2cam_a⁻¹ · T_target2cam_b`` and ``T_gripper2base_a⁻¹ · T_gripper2base_b``.
    """
    if eye_in_hand:
        return T_b @ np.linalg.inv(T_a) if camera else np.linalg.inv(T_b) @ T_a
    return np.linalg.inv(T_a) @ T_b


def _screw(M: Array) -> tuple[float, float, float]:
    """Angle (rad), translation along the rotation axis and |translation| (mm) of a motion: the first two are
    invariant under conjugation (a change of frame); the third is too, for a pure translation."""
    w = rotvec_from_matrix(M[:3, :3])
    theta = float(np.linalg.norm(w))
    t = M[:3, 3]
    along = float(w @ t / theta) if theta > 1e-12 else 0.0
    return theta, along, float(np.linalg.norm(t))


def _translation_error(cam: tuple[float, float, float], grip: tuple[float, float, float]) -> float | None:
    """|Δ| of the translation invariant that is well defined for this motion (None if neither is)."""
    if is_translation(grip[0]):
        return abs(cam[2] - grip[2])  # pure translation: |t| is kept
    if grip[0] > math.radians(10.0):
        return abs(abs(cam[1]) - abs(grip[1]))  # the screw's slide along its axis (sign: axis direction)
    return None


def _group_table(symmetries: list[Symmetry]) -> list[list[int]]:
    """``table[a][b]``: the index of ``S_a · S_b`` in `symmetries` (which must be closed under products)."""
    Ts = [s.T_sym2target for s in symmetries]
    table = []
    for A in Ts:
        row = [next((k for k, C in enumerate(Ts) if np.allclose(A @ B, C, atol=1e-6)), -1) for B in Ts]
        if -1 in row:
            raise ValueError(f"`symmetries`: expected a group (closed under composition, as target_symmetries returns), "
                             f"got {[s.name for s in symmetries]}")
        table.append(row)
    return table


def resolve_symmetries(Ts_target2cam: ArrayLike, Ts_gripper2base: ArrayLike, symmetries: list[Symmetry], *,
                       eye_in_hand: bool = True, orientations: list[str | None] | None = None,
                       fit_deg: float = FIT_DEG, fit_mm: float = FIT_MM) -> SymmetryResolution:
    """Choose each view's symmetry so that every camera motion turns by the same angle as its gripper motion.

    The rotation angle of a motion is invariant under the hand-eye transform (``M_gripper · X = X ·
    M_cam`` makes them conjugate; it does not even depend on the set-up, eye-in-hand or not).  If views
    i and j are reported in the orderings of ``S_i`` and ``S_j``, their camera motion is
    ``T_j · S_h⁻¹ · T_i⁻¹`` with ``S_h = S_i⁻¹ S_j``: each pair of views says which *relative* symmetry h
    fits.  A pair decides if one h fits (mismatch ``|θ(M_cam) − θ(M_gripper)| ≤ fit_deg``) and every other
    misses by at least `fit_deg` more — or, when the angles tie, the translation invariant tells them
    apart by at least `fit_mm`.  View 0 keeps its ordering (a symmetry of every view at once only renames
    the target frame; X does not change), and the deciding pairs are followed out from it, the surest
    first.  A view that no chain of deciding pairs reaches is ``"ambiguous"``: several orderings of it
    (with others) explain the motion equally.  Each view's fit is then the median mismatch over all the
    other views; above `fit_deg` it is ``"no fit"``.

    Parameters
    ----------
    Ts_target2cam : array_like, shape (n, 4, 4)
        Target → camera poses as detected (each possibly in a symmetric ordering), mm.
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper → base poses of the same views, mm.
    symmetries : list of Symmetry
        From :func:`~handeye.vision.targets.target_symmetries` (a group containing the identity).
    eye_in_hand : bool
        Camera on the gripper (True) or fixed, with the target on the gripper (False); only the
        translation invariants depend on it.
    orientations : list of str or None, optional
        :attr:`~handeye.vision.targets.Detection.orientation` per view: a view whose ordering the detector fixed ("unique",
        "origin dot") is cross-checked — a resolved non-identity choice is a ``"conflict"``.
    fit_deg : float
        Default :data:`FIT_DEG` (10°): pose errors from uncalibrated intrinsics give a few degrees,
        robot errors hundredths, while a wrong turn of a 90°/180° symmetry gives tens of degrees —
        exactly 90°/180° against a view reached by a pure translation.
    fit_mm : float
        Default :data:`FIT_MM` (20 mm), on |t| for pure translations (rotation below
        :data:`~handeye.core.motions.PURE_TRANSLATION_TOL_RAD`, 0.5°) and on the slide along the
        screw axis for turns above 10°.  Translations are in mm, as the target's pitch.

    Returns
    -------
    SymmetryResolution
        Per view its :class:`SymmetryChoice`, the chosen symmetries, and the poses re-expressed in view 0's
        target frame, shape (n, 4, 4), mm.

    References
    ----------
    R. C. Prim, "Shortest connection networks and some generalizations", Bell System Technical Journal
    36(6):1389–1401, 1957 (the tree grown from view 0 over the deciding pairs, surest first).
    """
    Ts_cam = check_transforms(Ts_target2cam, "Ts_target2cam", atol=POSE_ATOL)
    Ts_grip = check_transforms(Ts_gripper2base, "Ts_gripper2base", n=len(Ts_cam), atol=POSE_ATOL)
    names = [s.name for s in symmetries]
    if "identity" not in names:
        raise ValueError(f"`symmetries`: expected a list containing the identity (from target_symmetries), got {names}")
    if orientations is not None and len(orientations) != len(Ts_cam):
        raise ValueError(f"`orientations`: expected one per view ({len(Ts_cam)}), got {len(orientations)}")
    table, n, m, e = _group_table(symmetries), len(Ts_cam), len(symmetries), names.index("identity")
    inverse = [row.index(e) for row in table]
    inv_sym = [np.linalg.inv(s.T_sym2target) for s in symmetries]

    def mismatch(i: int, j: int, h: int) -> tuple[float, float | None]:
        """Angle (degrees) and translation (mm) mismatch of views i, j with view j relabelled by h relative to i."""
        cam = _screw(_motion(Ts_cam[i], Ts_cam[j] @ inv_sym[h], eye_in_hand, camera=True))
        grip = _screw(_motion(Ts_grip[i], Ts_grip[j], eye_in_hand, camera=False))
        return math.degrees(abs(cam[0] - grip[0])), _translation_error(cam, grip)

    pair = {(i, j): [mismatch(i, j, h) for h in range(m)] for i in range(n) for j in range(n) if i != j}
    edges = {}  # (i, j) -> (rank, h, method): the relative symmetry the pair decides, and how surely
    for (i, j), scores in pair.items():
        order = sorted(range(m), key=lambda h: scores[h][0])
        best, rest = order[0], order[1:]
        if scores[best][0] > fit_deg:
            continue
        if not rest or scores[rest[0]][0] - scores[best][0] >= fit_deg:
            edges[i, j] = ((1, scores[rest[0]][0] - scores[best][0] if rest else 180.0), best, "rotation angle")
            continue
        tied = [h for h in order if scores[h][0] - scores[best][0] < fit_deg]
        if any(scores[h][1] is None for h in tied):
            continue
        by_mm = sorted(tied, key=lambda h: scores[h][1])
        margin = scores[by_mm[1]][1] - scores[by_mm[0]][1]
        if margin >= fit_mm:
            edges[i, j] = ((0, margin), by_mm[0], "translation")
    choice, method = [e] + [-1] * (n - 1), ["view 0"] + ["none"] * (n - 1)
    while True:  # Prim's tree from view 0 over the deciding pairs, surest first
        frontier = [(rank, i, j, h, how) for (i, j), (rank, h, how) in edges.items() if choice[i] >= 0 and choice[j] < 0]
        if not frontier:
            break
        rank, i, j, h, how = max(frontier, key=lambda f: f[0])
        choice[j], method[j] = table[choice[i]][h], how
    reached = [c >= 0 for c in choice]

    def fit(j: int, c: int) -> tuple[float, float | None]:
        """Median mismatches of view j in symmetry c against every other view in its current choice."""
        scores = [pair[i, j][table[inverse[choice[i]]][c]] for i in range(n) if i != j and choice[i] >= 0]
        if not scores:
            return math.inf, None
        mm = [s[1] for s in scores if s[1] is not None]
        return float(np.median([s[0] for s in scores])), (float(np.median(mm)) if mm else None)

    for j in range(1, n):  # views no deciding pair reaches: their best guess, flagged below
        if not reached[j]:
            choice[j] = min(range(m), key=lambda c: fit(j, c)[0])
    choices = []
    for j in range(n):
        (deg, mm), c = fit(j, choice[j]), choice[j]
        others = sorted(((fit(j, k), k) for k in range(m) if k != c), key=lambda x: x[0][0])
        ru = others[0] if others else None
        if j == 0:
            status = "reference"
        elif deg > fit_deg:
            status = "no fit"
        elif not reached[j]:
            status = "ambiguous"
        elif orientations is not None and orientations[j] in ("unique", "origin dot") and c != e:
            status = "conflict"
        else:
            status = "resolved"
        choices.append(SymmetryChoice(j, names[c], status, method[j], deg, None if ru is None else names[ru[1]],
                                      None if ru is None else ru[0][0], mm, None if ru is None else ru[0][1]))
    Ts = np.stack([Ts_cam[j] @ inv_sym[choice[j]] for j in range(n)])
    return SymmetryResolution(tuple(choices), tuple(symmetries[c] for c in choice), Ts, float(fit_deg), float(fit_mm))
