"""What a set of robot poses can determine of the hand-eye transform, before any solving.

For a gripper motion ``B = T_gripper_i2gripper_j`` and the camera motion it causes,
``A = X·B·X⁻¹``, an error ``X ← X·exp(η)`` (η = (ω, v) in the gripper frame) changes ``A·X − X·B``
by ``X·(B·η̂ − η̂·B)`` to first order.  So the errors no motion can reveal are the η whose hat
commutes with every B: the null space of the stacked maps ``η ↦ B·η̂ − η̂·B``.  It depends on the
robot poses alone.  Two classic cases fall out of it:

* pure translations (``B = [I, t]``): ``B·η̂ − η̂·B = [0, −ω × t]``, so two non-parallel translations
  fix the rotation, and nothing fixes the translation — the paper's reason for the touch;
* rotations about parallel axes: the translation along the common axis stays free.

A third case does not leave X undetermined but breaks two of OpenCV's linear solvers: the
**concentric orbit** (every view aimed at one point from the same distance).  If one point ``c`` of
the gripper frame is fixed by every gripper motion (``R·c + t = c``), the camera motions all fix
``X·c`` as well, and the translation rows of Andreff's
(``R_cam2gripper·t_cam + (I − R_gripper)·t_cam2gripper = t_gripper``, per motion) and Li's Kronecker
systems gain a null vector: the scale of the stacked rotation unknowns traded against a
translation along the direction of that point.  OpenCV's ``solve(…, DECOMP_SVD)``
returns the minimum-norm member of the family, so on exact data the translation is wrong (by
108 mm along ``R_cam2gripper·c_cam`` for Andreff in the paper's scene in mm, 966 mm in the solvers'
unit, :func:`~handeye.calibration.solvers.length_unit_of`: the norm depends on the unit) and with noise the
rotation scale can reach zero ("determinant(R) is null").  Tsai, Park, Horaud, Daniilidis and
Shah solve the rotation first and are exact.  :func:`orbit_conditioning` measures how nearly the
motions share a fixed point.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..core.motions import PURE_TRANSLATION_TOL_RAD, is_translation, rotation_angles
from ..core.transforms import invert_transforms, skew
from ..core.validation import POSE_ATOL, Array, DegenerateMotionError, check_transforms
from .names import SOLVERS, TRANSLATION_METHODS

#: Below this pair translation (mm) a pure-translation motion counts as static.
TRANSLATION_TOL_MM = 0.5
#: Rotations smaller than this (rad) determine R only weakly: flagged as small.
SMALL_ROTATION = np.radians(5.0)
#: OpenCV's Tsai (since 4.10) keeps only pairs with 0.3 ≤ 2·sin(θ/2) ≤ 1.7, i.e. θ in
#: [17.25°, 116.42°]; with fewer than 2 such pairs it logs an error and returns the identity.
#: Measured on the pinned OpenCV (tests/test_solvers.py pins the behaviour).
TSAI_WINDOW = (2 * np.arcsin(0.15), 2 * np.arcsin(0.85))
#: Below this orbit conditioning (see :func:`orbit_conditioning`) the views count as one orbit and
#: Andreff and Li are refused.  Chosen from a sweep in the paper's scene: 30° orbits whose centres
#: are spread by 0–300 mm around the board centre, pixel noise 0.1 and 0.3 px, 3, 6 and 10 views.
#: RMS translation error of Andreff (and Li) over that of Park on the same data, 0.1 px:
#:
#: ========  ==========================================================================
#: views     κ → Andreff / Park (Li / Park)
#: ========  ==========================================================================
#: 3         0.006 → 77× (19×), 0.017 → 23× (6.4×), 0.050 → 12× (3.1×), 0.105 → 7.9× (2.9×)
#: 6         0.006 → 350× (170×), 0.034 → 24× (35×), 0.052 → 10× (20×), 0.123 → 4.0× (13×)
#: 10        0.007 → 200× (79×), 0.014 → 59× (40×), 0.043 → 9.6× (16×), 0.065 → 5.4× (11×), 0.153 → 2.5× (6.7×)
#: ========  ==========================================================================
#:
#: At 0.3 px the ratios are the same or lower (the errors ~3 times larger); near κ = 0 OpenCV fails
#: with "determinant(R) is null".  At κ = 0.05 Andreff is about 10 times worse than Park, whatever
#: the number of views; a ratio, unlike an error in mm, does not depend on the noise level.  Li
#: grows the same way, from a floor (1.5–8× at κ ≈ 0.3) that no design removes: its Kronecker
#: system weighs unitless rotation rows against translation rows in mm (fed metres, it comes
#: within 1.2–1.7× of Park at κ ≈ 0.15–0.3).  The flip at the threshold is tested in
#: tests/calibration/test_observability_orbits.py.
CONCENTRIC_TOL = 0.05
#: Lever (mm) of the floor of the reference motion in :func:`orbit_conditioning`: a camera this far
#: from the least-moving point, so rotations about the gripper origin itself still count as an orbit.
ORBIT_LEVER_MM = 100.0



@dataclass(frozen=True)
class ObservabilityReport:
    """What the poses determine.  Directions are in the gripper frame.

    Attributes
    ----------
    classification : str
        ``static | parallel_translations | coplanar_translations | pure_translations |
        small_rotations | parallel_rotation_axes | healthy``.
    rotation_determined, translation_determined : bool
    free_rotation_axes, free_translation_directions : ndarray, shape (k, 3)
        Orthonormal bases of the errors in ω and in v that no motion reveals.
    pair_angles_deg : ndarray
        Rotation angle of every pose pair (i < j), degrees.
    orbit_conditioning : float
        κ of :func:`orbit_conditioning`: 0 when every motion fixes one point, 1 for pure translations.
    orbit_centre : ndarray, shape (3,)
        The point of the gripper frame that the motions move least (mm): the common orbit centre
        when `concentric_orbit`.
    concentric_orbit : bool
        The motions rotate and κ < :data:`CONCENTRIC_TOL`: Andreff and Li are refused.
    support : dict
        For each solver name: ``(can_run, reason)``.
    """

    classification: str
    rotation_determined: bool
    translation_determined: bool
    free_rotation_axes: Array
    free_translation_directions: Array
    pair_angles_deg: Array
    n_poses: int
    orbit_conditioning: float = 1.0
    orbit_centre: Array = field(default_factory=lambda: np.zeros(3))
    concentric_orbit: bool = False
    support: dict[str, tuple[bool, str]] = field(default_factory=dict)

    @property
    def summary(self) -> str:
        rot = "determined" if self.rotation_determined else (
            f"free about {np.round(self.free_rotation_axes, 3).tolist()}" if len(self.free_rotation_axes) < 3 else "not determined at all")
        trans = "determined" if self.translation_determined else (
            "not determined at all" if len(self.free_translation_directions) == 3 else
            f"free along {np.round(self.free_translation_directions, 3).tolist()}")
        advice = {
            "static": "the arm did not move (translations below 0.5 mm: the package expects millimetres)",
            "parallel_translations": "add a translation in another direction",
            "coplanar_translations": "pure translations determine R but not t; touch a known point (the paper) or add two rotations about non-parallel axes",
            "pure_translations": "pure translations determine R but not t; touch a known point (the paper) or add two rotations about non-parallel axes",
            "parallel_rotation_axes": "add a rotation about another axis",
            "small_rotations": "rotations this small determine X only weakly; use larger rotations (20–90°)",
            "healthy": "",
        }[self.classification]
        orbit = (f"; every view orbits one point, {np.round(self.orbit_centre, 1).tolist()} mm in the gripper frame "
                 f"(orbit conditioning {self.orbit_conditioning:.3f} < {CONCENTRIC_TOL})" if self.concentric_orbit else "")
        return (f"{self.n_poses} poses, {self.classification.replace('_', ' ')}: rotation {rot}; translation {trans}{orbit}"
                + (f" — {advice}" if advice else ""))


def _hat(eta: Array) -> Array:
    out = np.zeros((4, 4))
    out[:3, :3] = skew(eta[:3])
    out[:3, 3] = eta[3:]
    return out


#: Relative singular-value threshold of the determinacy test: a direction constrained only by
#: rotations smaller than PURE_TRANSLATION_TOL_RAD (|R − I| ≈ θ) counts as undetermined, as in the classification.
NULL_RTOL = 2 * np.sin(PURE_TRANSLATION_TOL_RAD / 2)


def _null_space(M: Array, rtol: float = NULL_RTOL) -> Array:
    # the thin SVD when M has at least as many rows as columns (the m × m U of a full one costs O(m²) memory and time)
    _, s, Vt = np.linalg.svd(M, full_matrices=M.shape[0] < M.shape[1])
    rank = int(np.sum(s > rtol * max(1.0, s[0] if s.size else 1.0)))
    return Vt[rank:].T


def orbit_conditioning(motions: ArrayLike) -> tuple[float, Array]:
    """How nearly the gripper motions share a fixed point: κ and the least-moving point.

    A point ``y`` of the gripper frame moves by ``d_k(y) = (R_k − I)·y + t_k`` under motion k (it
    stays put only on the motion's screw axis).  With ``y*`` the least-squares solution of the
    stacked system ``(R_k − I)·y = −t_k``,

    ``κ = √(Σ_k |d_k(y*)|²) / √(Σ_k |t_k|² + Σ_k (2 sin(θ_k/2) · ℓ)²)``,  ℓ = :data:`ORBIT_LEVER_MM`:

    how far the least-moving point moves, over how far the gripper origin moves (floored by the
    motion of a point ℓ off the rotation axes, which a camera on the gripper is at least).  It is
    dimensionless, between 0 (a common fixed point: a concentric orbit) and about 1 (pure
    translations, where every point moves alike), and does not depend on the base frame.
    Andreff's and Li's near-null singular value (the scale of R against t along ``y*``) falls with
    κ; :data:`CONCENTRIC_TOL` is the threshold.

    Parameters
    ----------
    motions : array_like, shape (k, 4, 4)
        Gripper motions ``T_gripper_i2gripper_j``, mm.

    Returns
    -------
    kappa : float
    y : ndarray, shape (3,)
        The least-moving point, gripper frame, mm.
    """
    Bs = np.asarray(motions, dtype=float)
    M = (Bs[:, :3, :3] - np.eye(3)).reshape(-1, 3)
    t = Bs[:, :3, 3].reshape(-1)
    y = np.linalg.lstsq(M, -t, rcond=None)[0]
    chord = np.linalg.norm(Bs[:, :3, :3] - np.eye(3), axis=(1, 2)) / np.sqrt(2)  # |R − I|_F = √2 · 2 sin(θ/2)
    reference = np.sqrt(t @ t + np.sum((chord * ORBIT_LEVER_MM) ** 2))
    if reference == 0.0:  # static: every point stays put
        return 0.0, y
    return float(np.linalg.norm(M @ y + t) / reference), y



def observability_report(*, Ts_gripper2base: ArrayLike, check: bool = True) -> ObservabilityReport:
    """Classify a set of gripper poses and say which parts of X they determine (see the module docstring).

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4)
        Gripper poses, n ≥ 2.
    check : bool
        Check the poses (:data:`~handeye.core.validation.POSE_ATOL`, as every public function taking
        robot poses), default; ``False`` for a stack the caller has already checked.

    Returns
    -------
    ObservabilityReport
        The classification, what of X the poses determine (rotation, translation, the free directions),
        the concentric-orbit test and, per solver and translation estimator, whether it can run
        (``support``: name → (bool, reason)).
    """
    Gs = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL) if check else np.asarray(Ts_gripper2base, dtype=float)
    n = len(Gs)
    if n < 2:
        raise DegenerateMotionError(f"`Ts_gripper2base`: expected at least 2 poses, got {n}")
    # every pair i < j, in the order (0, 1), (0, 2), …, (1, 2), …: M_gripper = T_gripper2base_j⁻¹ · T_gripper2base_i
    i, j = np.triu_indices(n, 1)
    motions = invert_transforms(Gs)[j] @ Gs[i]
    angles = rotation_angles(motions[:, :3, :3])
    translations = is_translation(angles)
    # The errors no motion reveals commute with every motion; motions that commute with the motions from pose 0
    # commute with their products, i.e. with every pair motion.  So the n − 1 motions from pose 0 give the same
    # null space as all n(n − 1)/2 pairs, at O(n) instead of O(n²) cost (the pair angles below still use all pairs).
    star = motions[: n - 1].copy()
    star[translations[: n - 1], :3, :3] = np.eye(3)  # below the tolerance a motion is a translation, in both tests
    H = np.stack([_hat(e) for e in np.eye(6)])  # (6, 4, 4)
    commutators = np.einsum("kab,ebc->keac", star, H) - np.einsum("eab,kbc->keac", H, star)  # (n − 1, 6, 4, 4)
    # per motion the 12 entries of the top 3 × 4 block (row-major) are rows, the 6 error directions columns
    J = commutators[:, :, :3, :].reshape(n - 1, 6, 12).transpose(0, 2, 1).reshape(-1, 6)
    # Make J dimensionless: translation residuals (mm) and v (mm) over the typical motion length L.
    # Then J_trans,ω shrinks by L, J_trans,v and the rotation rows are unchanged, every entry is O(θ).
    trans_dirs = motions[:, :3, 3]
    L = max(1.0, float(np.linalg.norm(trans_dirs, axis=1).max()))
    trans_rows = np.arange(3, J.shape[0], 4)
    J[np.ix_(trans_rows, np.arange(3))] /= L
    null = _null_space(J)
    # free directions: the ω and v parts of the undetectable errors
    free_w = _orth(null[:3].T) if null.size else np.zeros((0, 3))
    free_v = _orth(null[3:].T) if null.size else np.zeros((0, 3))
    moving = np.linalg.norm(trans_dirs, axis=1) > TRANSLATION_TOL_MM
    if np.all(translations):  # core.motions.is_pure_translation(Gs), from the angles at hand
        if not moving.any():
            cls = "static"
        else:
            rank = np.linalg.matrix_rank(trans_dirs[moving] / np.linalg.norm(trans_dirs[moving], axis=1, keepdims=True), tol=np.sin(np.radians(1.0)))
            cls = {1: "parallel_translations", 2: "coplanar_translations"}.get(rank, "pure_translations")
    else:
        R = motions[~translations, :3, :3]
        w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
        norms = np.linalg.norm(w, axis=1)
        # every pair's axis at once (a Python loop over the n(n − 1)/2 pairs took 0.12 s per report at 200 views)
        half = norms <= 1e-12
        rot_axes = w / np.where(half, 1.0, norms)[:, None]
        for k in np.flatnonzero(half):  # a half turn: its skew part vanishes
            rot_axes[k] = _axis_of_half_turn(R[k])
        axes_rank = np.linalg.matrix_rank(rot_axes, tol=np.sin(np.radians(2.0)))
        if axes_rank < 2:
            cls = "parallel_rotation_axes"
        elif angles.max() < SMALL_ROTATION:
            cls = "small_rotations"
        else:
            cls = "healthy"
    rot_ok, trans_ok = len(free_w) == 0, len(free_v) == 0
    kappa, centre = orbit_conditioning(motions)
    concentric = bool(not np.all(translations) and kappa < CONCENTRIC_TOL)
    report = ObservabilityReport(classification=cls, rotation_determined=rot_ok, translation_determined=trans_ok,
                                 free_rotation_axes=free_w, free_translation_directions=free_v,
                                 pair_angles_deg=np.degrees(angles), n_poses=n, orbit_conditioning=kappa,
                                 orbit_centre=centre, concentric_orbit=concentric)
    object.__setattr__(report, "support", _support(report, angles))
    return report


def _orth(M: Array, rtol: float = 1e-6) -> Array:
    """Orthonormal basis (rows) of the span of the rows of `M`."""
    if M.size == 0:
        return np.zeros((0, 3))
    _, s, Vt = np.linalg.svd(M)
    rank = int(np.sum(s > rtol * max(1.0, s[0])))
    return Vt[:rank]


def _axis_of_half_turn(R: Array) -> Array:
    w, V = np.linalg.eigh((R + np.eye(3)) / 2)
    return V[:, np.argmax(w)]


def _support(report: ObservabilityReport, angles: Array) -> dict[str, tuple[bool, str]]:
    """Which solvers can run on the design, and why not."""
    out: dict[str, tuple[bool, str]] = {}
    # AX = XB solvers need rotations about two non-parallel axes, whatever a numerical rank says
    full = report.rotation_determined and report.translation_determined and report.classification in ("healthy", "small_rotations")
    for s in SOLVERS:
        if s == "andreff" and report.classification == "pure_translations":
            out[s] = (False, "pure translations: Andreff's linear system recovers R (with no rotation its translation rows reduce to R_cam2gripper · t(M_cam) = t(M_gripper)) "
                             "but not t; ask for the rotation only")
        elif not full:
            out[s] = (False, report.summary)
        elif s in ("andreff", "li") and report.concentric_orbit:
            out[s] = (False, _concentric_reason(s, report))
        elif s == "tsai":
            inside = int(np.sum((angles >= TSAI_WINDOW[0]) & (angles <= TSAI_WINDOW[1])))
            if inside < 2:
                out[s] = (False, f"OpenCV's Tsai keeps only pose pairs rotated by {np.degrees(TSAI_WINDOW[0]):.1f}–"
                                 f"{np.degrees(TSAI_WINDOW[1]):.1f}°; {inside} of {len(angles)} pairs qualify (needs 2)")
            else:
                out[s] = (True, "")
        else:
            out[s] = (True, "")
    pure = report.classification in ("coplanar_translations", "pure_translations")
    for s in TRANSLATION_METHODS:
        out[s] = (True, "") if pure else (False, f"needs pure translations in at least two directions; the design is {report.classification.replace('_', ' ')}")
    return out


def _concentric_reason(method: str, report: ObservabilityReport) -> str:
    name = {"andreff": "Andreff's", "li": "Li's"}[method]
    return (f"every view orbits one point ({np.round(report.orbit_centre, 1).tolist()} mm in the gripper frame; orbit conditioning "
            f"{report.orbit_conditioning:.3f} < {CONCENTRIC_TOL}): {name} linear system trades the scale of R against t along "
            "the direction of that point, so its translation is wrong (or OpenCV fails with 'determinant(R) is null'); add views "
            "that move the camera off the orbit, e.g. translations or rotations about other centres, or use tsai, park, horaud, "
            "daniilidis or shah, which are exact on this design")
