"""The constraints that the paper's own data put on a reading of a, a′ (:mod:`handeye.paper.readings`).

Each is a :class:`ConstraintCheck`, ``measured <comparison> limit`` in mm, with the numbers in words:

* ``camera_on_touched_side`` (:func:`board_side_check`) — the flange and the camera on the same side of the
  board's plane: the tool touched the face that the camera photographs;
* ``mount_size`` (:func:`mount_size_check`) — the camera nearer the flange than the board it looks at;
* ``table1`` (:func:`table1_check`) — Table 1's pure-translation motions satisfy ``M_cam·X = X·M_gripper`` to
  within half the shorter motion (:data:`TABLE1_FRACTION_OF_MOTION`; the reason is in the readings' docstring).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.transforms import geodesic_angle, rotation_from_matrix
from ..core.validation import Array
from .data import Paper

#: Table 1's residual must stay below this fraction of the shorter Table 1 motion (see the module docstring).
TABLE1_FRACTION_OF_MOTION = 0.5

#: Names of the constraints, in the order they are tested.
CONSTRAINTS = ("camera_on_touched_side", "mount_size", "table1")

#: Constraints that use only geometry (every one but Table 1, whose verdict rests on its conventions).
GEOMETRIC_CONSTRAINTS = ("camera_on_touched_side", "mount_size")


@dataclass(frozen=True)
class ConstraintCheck:
    """One physical constraint tested on one reading: it passes if ``measured <comparison> limit``.

    Attributes
    ----------
    name : str
        One of :data:`CONSTRAINTS`.
    measured, limit : float
        The quantity tested and its bound, in `unit`.
    unit : str
        ``"mm"``.
    comparison : {"<", ">"}
        How `measured` must compare with `limit`.
    evidence : str
        The numbers in words.
    alternative : float or None
        `measured` under the other reading of the data's own conventions, where the constraint
        has one (Table 1 with the gripper side's sign reversed), else None.
    """

    name: str
    measured: float
    limit: float
    unit: str
    comparison: str
    evidence: str
    alternative: float | None = None

    @property
    def passed_alternative(self) -> bool | None:
        """Whether `alternative` would pass (None if there is none)."""
        if self.alternative is None:
            return None
        return self.alternative < self.limit if self.comparison == "<" else self.alternative > self.limit

    @property
    def passed(self) -> bool:
        return self.measured < self.limit if self.comparison == "<" else self.measured > self.limit

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "measured": round(self.measured, 6) + 0.0, "limit": round(self.limit, 6) + 0.0,
                "unit": self.unit, "comparison": self.comparison, "passed": self.passed, "evidence": self.evidence,
                "alternative": None if self.alternative is None else round(self.alternative, 6) + 0.0,
                "passed_alternative": self.passed_alternative}



def board_side_check(out: dict[str, Array], values: dict[str, Array], touch_view: int) -> ConstraintCheck:
    """The flange's signed distance from the board's plane, positive on the camera's side (camera frame).

    Parameters
    ----------
    out : dict of str to ndarray
        The paper's procedure under this reading (:func:`handeye.paper.procedure.paper_procedure`): ``cP``, ``T``
        (3,), camera frame, mm; ``eP`` (3,), gripper frame, mm.
    values : dict of str to ndarray
        The procedure's inputs (:func:`handeye.paper.procedure.input_values`); ``W1``–``W3`` (4, 4) board → camera.
    touch_view : int
        The view (0, 1, 2 for A, B, C) whose extrinsics give the board's plane.

    Returns
    -------
    ConstraintCheck
        ``camera_on_touched_side``: the flange's height above the board's plane (mm) must be > 0.
    """
    W = values[("W1", "W2", "W3")[touch_view]]
    normal = rotation_from_matrix(W[:3, :3])[:, 2]  # the board's z axis in the camera (its plane's normal)
    cP, T = out["cP"], out["T"]
    camera_side = np.sign(normal @ (np.zeros(3) - cP))
    height = float(camera_side * (normal @ (T - cP)))
    side = "the camera's" if height > 0 else "the far"
    return ConstraintCheck(
        "camera_on_touched_side", height, 0.0, "mm", ">",
        f"the flange is {abs(height):.0f} mm from the board's plane on {side} side (the camera is "
        f"{abs(normal @ cP):.0f} mm from it); the tool touched the face the camera sees only if both are on one side")


def mount_size_check(camera_in_gripper: Array, out: dict[str, Array]) -> ConstraintCheck:
    """The camera's distance from the flange against the flange's distance from the board it looks at.

    Parameters
    ----------
    camera_in_gripper : ndarray, shape (3,)
        The camera's position in the gripper frame, ``−R⁻¹·T``, mm.
    out : dict of str to ndarray
        The paper's procedure under this reading (:func:`handeye.paper.procedure.paper_procedure`): ``cP``, ``T``
        (3,), camera frame, mm; ``eP`` (3,), gripper frame, mm.

    Returns
    -------
    ConstraintCheck
        ``mount_size``: ``|camera_in_gripper|`` (mm) must be < ``|eP|`` (mm).
    """
    size, reach = float(np.linalg.norm(camera_in_gripper)), float(np.linalg.norm(out["eP"]))
    return ConstraintCheck(
        "mount_size", size, reach, "mm", "<",
        f"the camera sits {size:.0f} mm from the flange; the board it looks at is {reach:.0f} mm from the flange (|eP|)")


def table1_translation_residuals(T_gripper2cam: Any, motions: list[tuple[Array, Array]], *, reverse_gripper: bool = False) -> Array:
    """``|translation of M_cam·X − X·M_gripper|`` (mm) for each motion pair, shape (n,).

    Parameters
    ----------
    T_gripper2cam : array_like, shape (4, 4)
        A candidate X (its rotation block need not be orthonormal: the paper's is not).
    motions : list of (M_cam, M_gripper)
        Each (4, 4), e.g. Table 1's read back by :func:`handeye.paper.audit.table1_motions`.
    reverse_gripper : bool
        Reverse the translation of every pure-translation ``M_gripper``, i.e. read the gripper
        side with the opposite convention (a tool motion paired with a camera-side point shift).

    Returns
    -------
    residuals : ndarray, shape (n,)
        One per pair, mm.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    X = np.asarray(T_gripper2cam, dtype=float)
    out = []
    for M_cam, M_gripper in motions:
        M_gripper = np.array(M_gripper, dtype=float)
        if reverse_gripper:
            M_gripper[:3, 3] *= -1.0
        out.append(float(np.linalg.norm((M_cam @ X - X @ M_gripper)[:3, 3])))
    return np.array(out)


def table1_translation_pairs(paper: Paper) -> tuple[list[tuple[Array, Array]], list[str], list[str]]:
    """Table 1's motions usable to test a reading: those whose camera did not rotate.

    A pure translation of the arm cannot rotate the camera; a pair whose read-back ``M_cam``
    rotates by more than the audit's measurement margin (1°) is broken data (pair 1: 7.5°, an
    erratum of the audit), and its residual then depends on T through ``(R_cam − I)·T`` rather
    than on the sign of R.

    Parameters
    ----------
    paper : Paper
        The printed numbers (Table 1's products and X).

    Returns
    -------
    motions : list of (M_cam, M_gripper)
        The usable pairs' motions, each (4, 4).
    used, excluded : list of str
        Table 1's row labels of the pairs kept and left out.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    from . import audit

    motions, used, excluded = [], [], []
    for k in audit.PAIRS:
        M_cam, M_gripper = audit.table1_motions(paper, k)
        if geodesic_angle(np.eye(3), M_cam[:3, :3]) <= audit.MEASUREMENT_MARGIN:
            motions.append((M_cam, M_gripper))
            used.append(k)
        else:
            excluded.append(k)
    return motions, used, excluded


def table1_check(X: Array, motions: list[tuple[Array, Array]], used: list[str], excluded: list[str]) -> ConstraintCheck:
    """Table 1's constraint on X: the largest residual of the usable pairs against half the shorter motion.

    Parameters
    ----------
    X : ndarray, shape (4, 4)
        The reading's X, gripper → camera, mm.
    motions : list of (M_cam, M_gripper)
        The usable pairs (:func:`table1_translation_pairs`), each (4, 4).
    used, excluded : list of str
        Table 1's row labels of the pairs kept and left out (named in the evidence).

    Returns
    -------
    ConstraintCheck
        ``table1``: the largest residual (mm) must be < :data:`TABLE1_FRACTION_OF_MOTION` × the shorter motion;
        ``alternative`` holds the residual with the gripper side's sign reversed.  NaN if no pair is usable.
    """
    if not motions:
        return ConstraintCheck("table1", float("nan"), float("nan"), "mm", "<", "no Table 1 pair has a camera motion without rotation")
    residuals = table1_translation_residuals(X, motions)
    reversed_ = table1_translation_residuals(X, motions, reverse_gripper=True)
    shortest = min(float(np.linalg.norm(M_gripper[:3, 3])) for _, M_gripper in motions)
    limit = TABLE1_FRACTION_OF_MOTION * shortest
    left_out = f" (pair {', '.join(excluded)} left out: its camera rotated during the translation)" if excluded else ""
    return ConstraintCheck(
        "table1", float(residuals.max()), limit, "mm", "<",
        f"|translation of M_cam·X − X·M_gripper| for Table 1's pair {', '.join(used)}{left_out}: "
        + ", ".join(f"{r:.1f}" for r in residuals)
        + f" mm against a limit of {limit:.1f} mm (half the {shortest:.1f} mm motion), A and B taken in one convention as the "
        + "text says; with the gripper side's sign reversed (a tool motion paired with a point shift) it would be "
        + ", ".join(f"{r:.1f}" for r in reversed_) + " mm",
        alternative=float(reversed_.max()))
