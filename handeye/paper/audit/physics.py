"""The physics of the protocol: what a pure translation of the arm implies for the printed views.

Paper symbols ↔ frames, for this module: W1–W3 are ``Ts_target2cam`` at positions A, B, C;
a, a' (``a``, ``a2``) are ``u_gripper``, ``u2_gripper``; b, b' are the board origin's shifts
in the camera, ``d_cam = t(W2) − t(W1)`` and ``d2_cam = t(W3) − t(W2)``; B (eq. 10) is
``basis_cam = [b, b', b × b']``.
"""

from __future__ import annotations

import numpy as np

from ...core.transforms import geodesic_angle, rotation_from_matrix
from ...core.validation import Array
from ..data import Paper
from ..method import basis_from_directions
from ..propagation import first_order_bound
from .findings import MEASUREMENT_MARGIN, VIEWS, Finding

#: The 180° symmetry of the 9 × 7 board: its origin detected at the opposite corner.
BOARD_FLIP = np.diag([-1.0, -1.0, 1.0])


def _view_angle(Rs_target2cam: dict[str, Array], first: str, second: str) -> float:
    """Angle (rad) between the board's orientations in the camera at two views (blocks projected to SO(3))."""
    return geodesic_angle(rotation_from_matrix(Rs_target2cam[first]), rotation_from_matrix(Rs_target2cam[second]))


def fixed_camera_rotation(paper: Paper, values: dict[str, Array]) -> list[Finding]:
    """During a pure translation the camera's orientation to the board cannot change.

    Compares the (corrected, polar-projected) rotation blocks of consecutive views against the
    rounding of their printed entries (propagated) plus :data:`MEASUREMENT_MARGIN`; also tries
    the 180° symmetry of the 9 × 7 board (origin detected at the opposite corner).

    Numbers (degrees): `measured` is the rotation between the two views, `expected` 0,
    `tolerance` rounding plus margin; ``numbers`` holds every consecutive pair's angle
    (``"W1 → W2"``, …), ``rounding`` and ``flipped`` (the angle allowing the board's symmetry).

    Parameters
    ----------
    paper : Paper
        The printed numbers (their rounding half-units).
    values : dict of str to ndarray
        The procedure's inputs with the audit's single-entry corrections (paper symbols; mm).

    Returns
    -------
    list of Finding
        One finding per pair of consecutive views whose rotation exceeds the tolerance.
    """
    Rs_target2cam = {v: values.get(v, paper.value(v))[:3, :3] for v in VIEWS}
    pairs = list(zip(VIEWS[:-1], VIEWS[1:]))
    angles = {p: _view_angle(Rs_target2cam, *p) for p in pairs}
    summary = "; ".join(f"{a} → {b}: {np.degrees(angles[(a, b)]):.2f}°" for a, b in pairs)
    angles_deg = {f"{a} → {b}": float(np.degrees(angles[(a, b)])) for a, b in pairs}
    findings = []
    for (first, second), angle in angles.items():
        halves = {v: paper.half_unit(v)[:3, :3] for v in (first, second)}
        rounding = float(first_order_bound(lambda m: _view_angle(m, first, second),
                                           {v: Rs_target2cam[v] for v in (first, second)}, halves))
        if angle <= rounding + MEASUREMENT_MARGIN:
            continue
        flipped = geodesic_angle(rotation_from_matrix(Rs_target2cam[first]) @ BOARD_FLIP, rotation_from_matrix(Rs_target2cam[second]))
        findings.append(Finding(
            where=first, index=None, printed=np.round(Rs_target2cam[first], 3).tolist(),
            implied=np.round(rotation_from_matrix(Rs_target2cam[second]), 3).tolist(), kind="physics",
            evidence=(f"after the single-entry corrections, the board's orientation in the camera changes by {summary}; "
                      f"for {first} → {second} the rounding of the printed entries accounts for ≤ {np.degrees(rounding):.3f}° "
                      f"and the measurement margin is {np.degrees(MEASUREMENT_MARGIN):.0f}°; allowing the 180° symmetry of "
                      f"the 9 × 7 board (origin found at the opposite corner) it is still {np.degrees(flipped):.1f}°"),
            verdict=(f"{first} and {second} cannot both be views of one fixed board taken during a pure translation of the arm; "
                     "the method uses only their translation columns, but the data do not show the motion the method assumes"),
            check="fixed_camera_rotation",
            measured=float(np.degrees(angle)), expected=0.0, tolerance=float(np.degrees(rounding + MEASUREMENT_MARGIN)), unit="deg",
            numbers={**angles_deg, "rounding": float(np.degrees(rounding)), "flipped": float(np.degrees(flipped))},
        ))
    return findings


def _angle_between(u: Array, v: Array) -> float:
    return float(np.arccos(np.clip(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)), -1.0, 1.0)))


def _shifts_cam(Ts_target2cam: dict[str, Array]) -> tuple[Array, Array]:
    """The board origin's shifts in the camera, b = t(W2) − t(W1) and b' = t(W3) − t(W2) (eq. 7)."""
    t = {v: Ts_target2cam[v][:3, 3] for v in VIEWS}
    return t["W2"] - t["W1"], t["W3"] - t["W2"]


def _shift_angle(Ts_target2cam: dict[str, Array]) -> float:
    return _angle_between(*_shifts_cam(Ts_target2cam))


def perpendicular_shifts(paper: Paper, values: dict[str, Array]) -> list[Finding]:
    """a ⟂ a' must give b ⟂ b': a rotation preserves angles (eq. 8–10).

    The angle between b and b' is compared with that between a and a' against the propagated
    rounding of the six translation entries plus :data:`MEASUREMENT_MARGIN`.

    Numbers: `measured` is ∠(b, b'), `expected` ∠(a, a'), `tolerance` rounding plus margin
    (degrees); ``numbers`` holds ``rounding`` (deg), ``norm_d_cam``, ``norm_d2_cam`` (|b|, |b'|,
    mm) and ``det_basis_cam`` (det B).

    Parameters
    ----------
    paper : Paper
        The printed numbers (the half-units of W1–W3 and a, a′).
    values : dict of str to ndarray
        The procedure's inputs with the audit's single-entry corrections (paper symbols; mm).

    Returns
    -------
    list of Finding
        One finding if ∠(b, b′) misses ∠(a, a′) by more than the tolerance, else none.
    """
    Ts_target2cam = {v: values.get(v, paper.value(v)) for v in VIEWS}
    d_cam, d2_cam = _shifts_cam(Ts_target2cam)
    if min(np.linalg.norm(d_cam), np.linalg.norm(d2_cam)) == 0:
        return [Finding(where="B", index=None, printed=None, implied=None, kind="physics",
                        evidence="two consecutive views have the same translation column", verdict="a translation did not move the board in the camera",
                        check="perpendicular_shifts")]
    angle_gripper = _angle_between(paper.value("a"), paper.value("a2"))
    angle_cam = _shift_angle(Ts_target2cam)
    rounding = float(first_order_bound(_shift_angle, Ts_target2cam, {v: paper.half_unit(v) for v in VIEWS}))
    if abs(angle_cam - angle_gripper) <= rounding + MEASUREMENT_MARGIN:
        return []
    det_basis_cam = float(np.linalg.det(basis_from_directions(d_cam, d2_cam)))
    return [Finding(
        where="B", index=None, printed=np.round(paper.value("B"), 3).tolist(), implied=None, kind="physics",
        evidence=(f"∠(a, a') = {np.degrees(angle_gripper):.2f}° but ∠(b, b') = {np.degrees(angle_cam):.2f}° "
                  f"(|b| = {np.linalg.norm(d_cam):.2f} mm, |b'| = {np.linalg.norm(d2_cam):.2f} mm, from W1–W3); rounding accounts "
                  f"for ≤ {np.degrees(rounding):.4f}°, the measurement margin is {np.degrees(MEASUREMENT_MARGIN):.0f}°; so "
                  f"det B = {det_basis_cam:.4f}, not 1, and B·A⁻¹ cannot be a rotation"),
        verdict=(f"the camera-side shifts are {np.degrees(abs(angle_cam - angle_gripper)):.1f}° from the angle of the arm's moves: "
                 "the commanded moves, the arm, or the extrinsics are off by far more than the method tolerates"),
        check="perpendicular_shifts",
        measured=float(np.degrees(angle_cam)), expected=float(np.degrees(angle_gripper)),
        tolerance=float(np.degrees(rounding + MEASUREMENT_MARGIN)), unit="deg",
        numbers={"rounding": float(np.degrees(rounding)), "norm_d_cam": float(np.linalg.norm(d_cam)),
                 "norm_d2_cam": float(np.linalg.norm(d2_cam)), "det_basis_cam": det_basis_cam},
    )]
