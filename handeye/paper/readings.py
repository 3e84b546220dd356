"""The readings of the paper's a = [0 1 0], a′ = [1 0 0], each tested against the paper's own data.

The paper commands "translational motion, vector a = [0 1 0]ᵀ" and then a′ = [1 0 0]ᵀ, and enters
both vectors, unchanged, as eq. 4's a (the shift of a scene-fixed point in the gripper frame,
``eP' = eP + k·a``) into A (eq. 17).  It does not say in which frame the controller's vector is
expressed, nor whether it is the tool's motion or the shift of the world seen from the tool.  Each
choice gives the method another ``u_gripper`` (the a that eq. 4 needs) and so another R, T and X:

=========================  =========================================  ==================
reading (``name``)         what the printed vector a is               ``u_gripper``
=========================  =========================================  ==================
``fixed_point_in_gripper``  a fixed point's shift, gripper axes (eq. 4)  ``a``
``tool_motion_in_gripper``  the tool's own motion, its own axes          ``−a``
``tool_motion_in_base``     the tool's motion, base axes                 ``−eR·a``
``fixed_point_in_base``     a fixed point's shift, base axes             ``eR·a``
=========================  =========================================  ==================

(eR is eq. 20's ``R_base2gripper`` at position A; it is a 180° rotation, its own inverse, so it
does not matter whether the controller's reading or its inverse is meant.)  The gripper's physical
displacement in the base frame is ``−eRᵀ·u_gripper`` in every reading.

:func:`evaluate_readings` computes R, T (eq. 11–12, the paper's own procedure) and X for each reading
and tests it against the constraints the paper's data offer (:data:`CONSTRAINTS`):

* ``camera_on_touched_side`` — eR, eT, bP and the views: the flange (gripper origin) and the camera
  must be on the same side of the board's plane: the tool touched the board's face that the camera
  photographs, and a camera cannot see a board through the table it lies on;
* ``mount_size`` — "camera fixed at the end of the robot": the camera is nearer the flange than the
  board it looks at (``|camera in gripper| < |eP|``, the flange-to-board distance of eq. 13);
* ``table1`` — Table 1's motions (read back from the printed products, :func:`handeye.paper.audit.table1_motions`;
  only the pair whose camera did not rotate, :func:`table1_translation_pairs`) must satisfy
  ``M_cam·X = X·M_gripper`` to within half the shorter motion: the readings' R differ
  by 180° rotations, which leave a residual of about twice a motion, while any R within ≈ 29° of the
  truth leaves less than half of one (2·sin(29°/2) = 0.5).  This check assumes what the text says,
  that Table 1's A and B are defined alike ("the camera/manipulator after moving pose relative to
  the previous one"); had the authors paired a camera-side point shift with a gripper-side tool
  motion — the very confusion the reading of a is about — its verdict on the sign would flip.

What cannot tell the readings apart is left out of the checks: the board is in view and in front of
the camera for every reading (its cP is measured), and it lies horizontally in the base frame for every
reading (:attr:`ReadingResult.board_tilt_deg`, a few degrees each; notebook 02 shows it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.transforms import rotation_from_matrix, transform_from
from ..core.validation import Array, check_rotation, check_vector
from .constraints import (CONSTRAINTS, GEOMETRIC_CONSTRAINTS, TABLE1_FRACTION_OF_MOTION, ConstraintCheck, board_side_check,
                          mount_size_check, table1_check, table1_translation_pairs, table1_translation_residuals)
from .data import Paper, load_paper
from .procedure import input_values, paper_procedure

__all__ = [
    "CONSTRAINTS", "GEOMETRIC_CONSTRAINTS", "READINGS", "TABLE1_FRACTION_OF_MOTION", "ConstraintCheck", "Reading", "ReadingResult",
    "base_motion_from_u_gripper", "evaluate_readings", "reading_by_name", "reading_verdict", "surviving_readings",
    "table1_translation_pairs", "table1_translation_residuals", "u_gripper_from_reading",
]


@dataclass(frozen=True)


class Reading:
    """One reading of the printed a, a′.

    Attributes
    ----------
    name : str
        Identifier (see the module docstring's table).
    frame : {"gripper", "base"}
        The axes the printed vector is expressed in.
    sign : {+1, -1}
        +1: the vector is the shift of a scene-fixed point seen from the tool (eq. 4's a);
        −1: it is the tool's own motion (the opposite shift).
    description : str
        The reading in words.
    """

    name: str
    frame: str
    sign: int
    description: str


#: Every reading (frame × sign), the paper's own first.
READINGS = (
    Reading("fixed_point_in_gripper", "gripper", +1, "a fixed point's shift in the gripper frame, as eq. 4 defines a (the paper's)"),
    Reading("tool_motion_in_gripper", "gripper", -1, "the tool's own motion in its own axes (a tool-frame jog)"),
    Reading("tool_motion_in_base", "base", -1, "the tool's motion in the base axes (a base-frame jog)"),
    Reading("fixed_point_in_base", "base", +1, "a fixed point's shift seen from the tool, in base axes"),
)


def reading_by_name(name: str) -> Reading:
    """The :class:`Reading` called `name`; raises ValueError naming the valid ones.

    Parameters
    ----------
    name : str
        One of the names of :data:`READINGS` (``"fixed_point_in_gripper"``, …).

    Returns
    -------
    Reading
    """
    for r in READINGS:
        if r.name == name:
            return r
    raise ValueError(f"`name`: expected one of {[r.name for r in READINGS]}, got {name!r}")


def u_gripper_from_reading(a: Any, *, reading: Reading | str, R_base2gripper: Any) -> Array:
    """The a of eq. 4 (shift of a fixed point, gripper frame) that the printed vector `a` means under `reading`.

    Parameters
    ----------
    a : array_like, shape (3,)
        The printed vector (the paper's a or a′), any non-zero length.
    reading : Reading or str
        One of :data:`READINGS` (or its name).
    R_base2gripper : array_like, shape (3, 3)
        Base → gripper rotation at position A (the paper's eR, eq. 20).

    Returns
    -------
    u_gripper : ndarray, shape (3,)
        Unit vector ``sign · M · â`` with M = I (gripper axes) or ``R_base2gripper`` (base axes).
    """
    r = reading_by_name(reading) if isinstance(reading, str) else reading
    v = check_vector(a, "a", nonzero=True)
    v = v / np.linalg.norm(v)
    M = np.eye(3) if r.frame == "gripper" else check_rotation(R_base2gripper, "R_base2gripper")
    return r.sign * (M @ v) + 0.0


def base_motion_from_u_gripper(u_gripper: Any, *, R_base2gripper: Any) -> Array:
    """The gripper's displacement direction in the base frame, ``−R_base2gripperᵀ·u_gripper``, shape (3,).

    A fixed point's gripper coordinates move opposite to the gripper, so the gripper moves by
    ``−R_gripper2base·u`` (the inverse of :func:`handeye.paper.method.gripper_direction_from_base_motion`).

    Parameters
    ----------
    u_gripper : array_like, shape (3,)
        The shift of a scene-fixed point in the gripper frame (eq. 4's a), non-zero.
    R_base2gripper : array_like, shape (3, 3)
        Base → gripper rotation at position A (the paper's eR).

    Returns
    -------
    d_base : ndarray, shape (3,)
        The gripper's displacement direction, base frame (length of `u_gripper`).
    """
    R = check_rotation(R_base2gripper, "R_base2gripper")
    return -R.T @ check_vector(u_gripper, "u_gripper", nonzero=True)


@dataclass(frozen=True)


class ReadingResult:
    """A reading, what the paper's procedure gives under it, and the constraints it passes.

    Attributes
    ----------
    reading : Reading
    u_gripper, u2_gripper : ndarray, shape (3,)
        The a, a′ of eq. 4 under this reading (gripper frame).
    d_base, d2_base : ndarray, shape (3,)
        The gripper's physical displacement directions in the base frame.
    R_gripper2cam : ndarray, shape (3, 3)
        The paper's R (eq. 11, or the orthonormalisation asked for).
    t_gripper2cam : ndarray, shape (3,)
        The paper's T (eq. 12), mm.
    T_gripper2cam : ndarray, shape (4, 4)
        The paper's X (gripper → camera); OpenCV's ``T_cam2gripper`` is its inverse.
    camera_in_gripper : ndarray, shape (3,)
        The camera's position in the gripper frame, ``−R⁻¹·T``, mm.
    board_normal_base : ndarray, shape (3,)
        The board's z axis (its plane's normal) in the base frame at the touch view, through the
        nearest rotation to R: it is the same up to sign for every reading, so it tests none.
    checks : tuple of ConstraintCheck
        One per :data:`CONSTRAINTS`, in order.
    """

    reading: Reading
    u_gripper: Array
    u2_gripper: Array
    d_base: Array
    d2_base: Array
    R_gripper2cam: Array
    t_gripper2cam: Array
    T_gripper2cam: Array
    camera_in_gripper: Array
    board_normal_base: Array
    checks: tuple[ConstraintCheck, ...]

    @property
    def board_tilt_deg(self) -> float:
        """Angle (degrees) between the board's plane and the base frame's horizontal (x-y) plane."""
        return float(np.degrees(np.arccos(np.clip(abs(self.board_normal_base[2]) / np.linalg.norm(self.board_normal_base), 0.0, 1.0))))

    def check(self, name: str) -> ConstraintCheck:
        """The constraint check called `name` (one of :data:`CONSTRAINTS`)."""
        for c in self.checks:
            if c.name == name:
                return c
        raise ValueError(f"`name`: expected one of {CONSTRAINTS}, got {name!r}")

    @property
    def survives_geometry(self) -> bool:
        """Passes every constraint of :data:`GEOMETRIC_CONSTRAINTS`."""
        return all(self.check(n).passed for n in GEOMETRIC_CONSTRAINTS)

    @property
    def survives(self) -> bool:
        """Passes every constraint, Table 1 included."""
        return all(c.passed for c in self.checks)

    def to_dict(self) -> dict[str, Any]:
        rnd = lambda x: (np.round(np.asarray(x, dtype=float), 6) + 0.0).tolist()  # noqa: E731
        return {"name": self.reading.name, "frame": self.reading.frame, "sign": self.reading.sign,
                "description": self.reading.description,
                "u_gripper": rnd(self.u_gripper), "u2_gripper": rnd(self.u2_gripper),
                "d_base": rnd(self.d_base), "d2_base": rnd(self.d2_base),
                "R": rnd(self.R_gripper2cam), "T": rnd(self.t_gripper2cam), "norm_T_mm": round(float(np.linalg.norm(self.t_gripper2cam)), 6),
                "camera_in_gripper": rnd(self.camera_in_gripper), "board_normal_base": rnd(self.board_normal_base),
                "checks": [c.to_dict() for c in self.checks],
                "survives_geometry": self.survives_geometry, "survives": self.survives}


def evaluate_readings(paper: Paper | None = None, *, method: str = "paper", touch_view: int = 0) -> list[ReadingResult]:
    """Every reading of a, a′ (:data:`READINGS`) with R, T, X and the constraint checks.

    Parameters
    ----------
    paper : Paper, optional
        The printed data (default :func:`handeye.paper.load_paper`); the audit's single-entry
        corrections of W1, W2 are applied, as everywhere in the reproduction.
    method : str
        Orthonormalisation of eq. 11 (:data:`handeye.paper.ROTATION_METHODS`); ``"paper"`` is
        B·A⁻¹ as printed.
    touch_view : int
        The view whose extrinsics give cP (the paper's: 0, W1).

    Returns
    -------
    list of ReadingResult
        In the order of :data:`READINGS`.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    from . import audit  # the audit imports the procedure; imported here to keep the layers one-way

    paper = paper or load_paper()
    values = input_values(paper, audit.corrections(paper))
    motions, used, excluded = table1_translation_pairs(paper)
    results = []
    for r in READINGS:
        v = dict(values)
        v["a"] = u_gripper_from_reading(values["a"], reading=r, R_base2gripper=values["eR"])
        v["a2"] = u_gripper_from_reading(values["a2"], reading=r, R_base2gripper=values["eR"])
        out = paper_procedure(v, method=method, touch_view=touch_view)
        R, T = out["R"], out["T"]
        X = transform_from(R=R, t=T, check=False)
        camera_in_gripper = -np.linalg.solve(R, T)
        R_target2cam = rotation_from_matrix(values[("W1", "W2", "W3")[touch_view]][:3, :3])
        board_normal_base = values["eR"].T @ rotation_from_matrix(R).T @ R_target2cam[:, 2]  # R_gripper2base·R_cam2gripper·z_target
        checks = (board_side_check(out, values, touch_view), mount_size_check(camera_in_gripper, out),
                  table1_check(X, motions, used, excluded))
        results.append(ReadingResult(
            reading=r, u_gripper=v["a"], u2_gripper=v["a2"],
            d_base=base_motion_from_u_gripper(v["a"], R_base2gripper=values["eR"]),
            d2_base=base_motion_from_u_gripper(v["a2"], R_base2gripper=values["eR"]),
            R_gripper2cam=R, t_gripper2cam=T, T_gripper2cam=X, camera_in_gripper=camera_in_gripper,
            board_normal_base=board_normal_base + 0.0, checks=checks))
    return results


def surviving_readings(results: list[ReadingResult], *, with_table1: bool = True) -> list[str]:
    """Names of the readings that pass every constraint (or every geometric one if not `with_table1`).

    Parameters
    ----------
    results : list of ReadingResult
        From :func:`evaluate_readings`.
    with_table1 : bool
        Require Table 1's constraint too (False: :data:`GEOMETRIC_CONSTRAINTS` only).

    Returns
    -------
    list of str
        In the order of `results`.
    """
    return [r.reading.name for r in results if (r.survives if with_table1 else r.survives_geometry)]


def reading_verdict(results: list[ReadingResult]) -> str:
    """One paragraph: which readings survive which constraints, and how far apart their X are.

    Parameters
    ----------
    results : list of ReadingResult
        From :func:`evaluate_readings`.

    Returns
    -------
    str
        The verdict in sentences (angles in degrees, lengths in mm).
    """
    geometric = surviving_readings(results, with_table1=False)
    full = surviving_readings(results)
    text = (f"{len(geometric)} of {len(results)} readings of a, a′ survive the geometric constraints "
            f"({', '.join(geometric) or 'none'}); {len(full)} also survive{'s' if len(full) == 1 else ''} Table 1 "
            f"({', '.join(full) or 'none'}).")
    if len(geometric) > 1:
        by_name = {r.reading.name: r for r in results}
        a, b = (by_name[n] for n in geometric[:2])
        Ra, Rb = rotation_from_matrix(a.R_gripper2cam), rotation_from_matrix(b.R_gripper2cam)
        angle = float(np.degrees(np.arccos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1.0, 1.0))))
        text += (f" {a.reading.name} and {b.reading.name} give rotations {angle:.1f}° apart (|T| = "
                 f"{np.linalg.norm(a.t_gripper2cam):.0f} mm against {np.linalg.norm(b.t_gripper2cam):.0f} mm).")
        alt = [r.reading.name for r in results if r.survives_geometry and r.check("table1").passed_alternative]
        if set(alt) != set(full):
            text += (f" Table 1 separates them only through its conventions: with the gripper side's sign reversed it keeps "
                     f"{', '.join(alt) or 'none'} instead, and the text's word that A and B are defined alike is all that decides."
                     " The reading of a stays ambiguous.")
    return text
