"""Step 5 of ``calibrate``: the conventions and units of the pose file checked from the data.

Owns the readings a user might have meant (:func:`pose_readings`), their board-in-holder consistency
(:func:`check_conventions`), what to tell the user when the declared one fits far worse
(:func:`convention_message`, :class:`ConventionError`) and the warning when ``--force`` goes on
(:func:`forced_warning`).  Lengths in mm, angles in degrees in the results.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...calibration.solvers import CONSISTENCY_ROTATION_DEG, CONSISTENCY_TRANSLATION_MM, pose_spread
from ...core.transforms import invert_transforms
from ...core.validation import Array, MethodRefused
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .fitting import solve, target_poses_in_holder
from .records import JsonReadable, View, WarningRecord

#: A reading of the poses "fits far better" than the declared one when its consistency score (largest
#: scatter over its tolerance) is at least this many times smaller — a wrong convention or unit moves the
#: board-in-base scatter from a few mm to hundreds, a factor of ~100, while noise moves it by < 2×.
CONVENTION_FACTOR = 5.0


class ConventionError(ValueError):
    """The declared reading of the poses fits far worse than another (exit status 2 unless forced)."""


@dataclass(frozen=True)
class Reading(JsonReadable):
    """One reading of the poses, solved: the board's scatter in its holder frame, or why it did not solve.

    Attributes
    ----------
    translation_mm, rotation_deg : float or None
        RMS distance (mm) and angle (deg) of the board's poses to their mean (:func:`~handeye.calibration.solvers.pose_spread`).
    score : float or None
        The larger scatter over its tolerance (None when refused).
    refused : str or None
        The solver's refusal.
    """

    translation_mm: float | None
    rotation_deg: float | None
    score: float | None
    refused: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON's reading (:func:`handeye.realdata.pipeline.report.reading_json`)."""
        from .report import reading_json

        return reading_json(self)


@dataclass(frozen=True)
class Conventions(JsonReadable):
    """What :func:`check_conventions` found.

    Attributes
    ----------
    method : str
        The solver.
    readings : dict of str to Reading
        Per reading (:func:`pose_readings`), in that order.
    tolerance_mm, tolerance_deg : float
        The scatter tolerances (mm: 2 mm plus 1° over the board's median distance; deg).
    best : str or None
        The reading of lowest score (None when none solves).
    declared_ok : bool
        No reading fits :data:`CONVENTION_FACTOR` times better than the declared one.
    """

    method: str
    readings: dict[str, Reading]
    tolerance_mm: float
    tolerance_deg: float
    best: str | None
    declared_ok: bool

    def to_dict(self) -> dict[str, Any]:
        """The JSON's ``conventions`` (:func:`handeye.realdata.pipeline.report.conventions_json`)."""
        from .report import conventions_json

        return conventions_json(self)


def pose_readings(dataset: Dataset) -> dict[str, Array]:
    """The declared reading of the robot poses and the alternatives a user might have meant (mm).

    Parameters
    ----------
    dataset : Dataset
        The loaded data set: its poses (gripper → base, mm, as declared) and its declared ``[poses]`` unit and frame.

    Returns
    -------
    dict of str to ndarray, shape (n, 4, 4)
        ``"declared"``, the inverted poses, the other unit (×1000 or ×0.001 on the translations), and both — each
        named by the ``[poses]`` setting that would give it.
    """
    G = np.array(dataset.Ts_gripper2base)
    other = 1e-3 if dataset.declared.get("unit") == "m" else 1e3
    scaled = G.copy()
    scaled[:, :3, 3] *= other
    unit = "mm" if dataset.declared.get("unit") == "m" else "m"
    frame = "base2gripper" if dataset.declared.get("frame") == "gripper2base" else "gripper2base"
    return {"declared": G, f"inverted (frame = {frame!r})": invert_transforms(G), f"other unit (unit = {unit!r})": scaled,
            f"inverted, other unit (frame = {frame!r}, unit = {unit!r})": invert_transforms(scaled)}


def check_conventions(dataset: Dataset, views: list[View], camera: PinholeCamera, *, method: str = "park") -> Conventions:
    """Board-in-fixed-frame consistency of each reading of the poses, solved with `method`.

    The score of a reading is the larger scatter over its tolerance
    (:data:`~handeye.calibration.solvers.CONSISTENCY_TRANSLATION_MM` plus 1° over the board's distance, and 1°).

    Parameters
    ----------
    dataset : Dataset
        The data set (its poses, :func:`pose_readings`).
    views : list of View
        Every view; the used ones (PnP poses target → camera, mm) are solved.
    camera : PinholeCamera
        The intrinsics.
    method : str
        The solver each reading is solved with.

    Returns
    -------
    Conventions
        Per reading its scatter and score (or its refusal), the best reading, whether the declared one is accepted.
    """
    used = [v for v in views if v.used]
    distance = float(np.median([np.linalg.norm(v.T_target2cam[:3, 3]) for v in used]))
    tol_mm = CONSISTENCY_TRANSLATION_MM + np.radians(CONSISTENCY_ROTATION_DEG) * distance
    readings: dict[str, Reading] = {}
    idx = [k for k, v in enumerate(views) if v.used]
    for name, G in pose_readings(dataset).items():
        try:
            T, _ = solve(method, setup=dataset.setup, Ts_gripper2base=G[idx], views=used, camera=camera)
        except MethodRefused as exc:  # a reading the method declines (another unit, an inversion OpenCV fails on); a defect propagates
            readings[name] = Reading(None, None, None, refused=str(exc))
            continue
        mm, deg = pose_spread(target_poses_in_holder(setup=dataset.setup, Ts_gripper2base=G[idx], T_cam2mount=T,
                                           Ts_target2cam=np.stack([v.T_target2cam for v in used])))
        readings[name] = Reading(mm, deg, max(mm / tol_mm, deg / CONSISTENCY_ROTATION_DEG))
    # a reading the solver refuses (units that disagree, no rotation found) does not fit: score ∞
    scored = {k: (np.inf if v.score is None else v.score) for k, v in readings.items()}
    best = min(scored, key=scored.get)
    found = best if np.isfinite(scored[best]) else None
    declared = scored["declared"]
    ok = bool(found is None or best == "declared" or not (scored[best] * CONVENTION_FACTOR <= declared and declared > 1.0))
    return Conventions(method=method, readings=readings, tolerance_mm=tol_mm, tolerance_deg=CONSISTENCY_ROTATION_DEG, best=found, declared_ok=ok)


def convention_message(conventions: Conventions, dataset: Dataset) -> str:
    """What to tell a user whose declared reading of the poses fits far worse than another.

    Parameters
    ----------
    conventions : Conventions
        :func:`check_conventions`'s result.
    dataset : Dataset
        Its declared ``[poses]`` unit and frame.

    Returns
    -------
    str
        The sentence: both readings' scatter (mm, 1 decimal; deg, 2) and what to fix.
    """
    def fit(r: Reading) -> str:
        if r.score is None:
            return f"does not solve ({r.refused[:120]})"
        return f"scatters by {r.translation_mm:.1f} mm / {r.rotation_deg:.2f}°"

    best = conventions.best
    return (f"the robot poses fit far better read as {best}: the board's pose in its holder frame {fit(conventions.readings[best])}, "
            f"while as declared (unit = {dataset.declared.get('unit')!r}, frame = {dataset.declared.get('frame')!r}) it "
            f"{fit(conventions.readings['declared'])} — fix [poses] in dataset.toml, or pass --force to go on")



def forced_warning(conventions: Conventions, dataset: Dataset) -> WarningRecord:
    """The warning ``--force`` leaves when the declared reading fits far worse than another.

    Parameters
    ----------
    conventions : Conventions
        :func:`check_conventions`'s result, with ``declared_ok`` false.
    dataset : Dataset
        Its declared ``[poses]`` unit and frame.

    Returns
    -------
    WarningRecord
        Code ``conventions-forced``; the numbers are the declared and the best reading's scores.
    """
    return WarningRecord("conventions-forced", "forced: " + convention_message(conventions, dataset),
                         {"best": conventions.best, "declared_score": conventions.readings["declared"].score,
                          "best_score": conventions.readings[conventions.best].score})


__all__ = ["CONVENTION_FACTOR", "ConventionError", "Conventions", "Reading", "check_conventions", "convention_message", "forced_warning", "pose_readings"]
