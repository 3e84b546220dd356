"""Step 5 of ``calibrate``: the conventions and units of the pose file checked from the data.

Owns the readings a user might have meant (:func:`pose_readings`), their board-in-holder consistency
(:func:`check_conventions`), what to tell the user when the declared one fits far worse
(:func:`convention_message`, :class:`ConventionError`) and the warning when ``--force`` goes on
(:func:`forced_warning`).  Lengths in mm, angles in degrees in the results.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...calibration.solvers import CONSISTENCY_ROTATION_DEG, CONSISTENCY_TRANSLATION_MM, pose_spread
from ...core.transforms import invert_transforms
from ...core.validation import Array, MethodRefused
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from ..pose_rows import UNIT_SCALES_MM
from ..row_readings import (PoseReading, declared_reading, frame_and_unit_readings_of, relative_angles, rotation_readings_of,
                            rotations_from_values, transforms_from_values)
from .fitting import solve, target_poses_in_holder
from .records import JsonReadable, View, WarningRecord

#: A reading of the poses "fits far better" than the declared one when its consistency score (largest
#: scatter over its tolerance) is at least this many times smaller — a wrong convention or unit moves the
#: board-in-base scatter from a few mm to hundreds, a factor of ~100, while noise moves it by < 2×.
CONVENTION_FACTOR = 5.0
#: Rotation readings kept for the board test: median relative-angle mismatch within this factor of the best one's
#: plus :data:`ANGLE_KEEP_FLOOR_DEG`.  Measured: the right reading's mismatch is its data's angle noise (0.06° on
#: simulated 16-view designs with 0.05° arm and camera noise, 0.45° on the committed ChArUco set, 1.95° on the
#: 10 × 10 set), a wrong Euler sequence's 0.67° on a design whose pairs turn ≤ 20° and 3–100° otherwise; readings
#: that differ by a fixed axis permutation or an inversion (e.g. ``xyz``, ``yzx``, ``ZYX``; both quaternion orders;
#: both matrix orders) have the same mismatch, so the board test decides between them.
ANGLE_KEEP_FACTOR = 3.0
#: ... plus this (deg): twice the camera's PnP angle noise, so exact data (best ≈ 0) keeps the right reading's jitter.
ANGLE_KEEP_FLOOR_DEG = 0.1
#: At most this many rotation readings besides the declared one are solved (each in 2 frames × 2 units): the largest
#: class of readings with the same mismatch is 6 (the even axis permutations and the inversions of one order), four classes.
MAX_ROTATIONS_KEPT = 24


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
    angle_deg : float or None
        Its rotations' median mismatch of relative angles with the camera's (:func:`rotation_mismatches`, degrees).
    """

    translation_mm: float | None
    rotation_deg: float | None
    score: float | None
    refused: str | None = None
    angle_deg: float | None = None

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
    fix : str or None
        The edits to ``[poses]`` that give the best reading (:meth:`~handeye.realdata.row_readings.PoseReading.fix_from`).
    rotation_readings_tried : int
        How many rotation readings :func:`rotation_mismatches` ranked (the format's set, the implausible left out).
    """

    method: str
    readings: dict[str, Reading]
    tolerance_mm: float
    tolerance_deg: float
    best: str | None
    declared_ok: bool
    fix: str | None = None
    rotation_readings_tried: int = 1

    def to_dict(self) -> dict[str, Any]:
        """The JSON's ``conventions`` (:func:`handeye.realdata.pipeline.report.conventions_json`)."""
        from .report import conventions_json

        return conventions_json(self)


def rotation_mismatches(dataset: Dataset, views: list[View]) -> dict[PoseReading, float]:
    """Each rotation reading of the pose file's numbers against the camera: the median mismatch of the views' relative angles.

    Frame-free, unit-free and X-free (:func:`~handeye.realdata.row_readings.relative_angles`): for the right
    reading a gripper motion turns by the angle its camera motion turns, so no solve is needed.

    Parameters
    ----------
    dataset : Dataset
        Its poses (declared reading), declared ``[poses]`` and raw numbers (``pose_values``; None: the declared reading only).
    views : list of View
        Every view; the used ones' PnP poses (target → camera) are compared.

    Returns
    -------
    dict of PoseReading to float
        Per rotation reading the numbers allow (:func:`~handeye.realdata.row_readings.rotation_readings_of`, the
        declared one first), the median over pairs of used views of ``|angle(gripper motion) − angle(camera motion)|``, degrees.
    """
    idx = [k for k, v in enumerate(views) if v.used]
    camera = relative_angles(np.stack([views[k].T_target2cam[:3, :3] for k in idx]))
    declared = declared_reading(dataset.declared)
    out = {}
    for reading in rotation_readings_of(declared) if dataset.pose_values is not None else [declared]:
        R = dataset.Ts_gripper2base[:, :3, :3] if reading == declared else rotations_from_values(dataset.pose_values, reading)
        if R is not None:
            out[reading] = float(np.degrees(np.median(np.abs(relative_angles(R[idx]) - camera))))
    return out


def rotations_kept(mismatches: dict[PoseReading, float]) -> list[PoseReading]:
    """The rotation readings worth a board-consistency test: the declared one (first) and those close to the best.

    Parameters
    ----------
    mismatches : dict of PoseReading to float
        :func:`rotation_mismatches` (degrees), the declared reading first.

    Returns
    -------
    list of PoseReading
        The declared reading, then at most :data:`MAX_ROTATIONS_KEPT` others whose mismatch is within
        :data:`ANGLE_KEEP_FACTOR` × the best plus :data:`ANGLE_KEEP_FLOOR_DEG`, best first.
    """
    declared = next(iter(mismatches))
    limit = ANGLE_KEEP_FACTOR * min(mismatches.values()) + ANGLE_KEEP_FLOOR_DEG
    close = sorted((r for r, m in mismatches.items() if m <= limit and r != declared), key=mismatches.get)
    return [declared] + close[:MAX_ROTATIONS_KEPT]


def pose_readings(dataset: Dataset, rotations: list[PoseReading] | None = None) -> dict[str, tuple[PoseReading, Array]]:
    """The declared reading of the robot poses and the alternatives a user might have meant (mm), by name.

    Parameters
    ----------
    dataset : Dataset
        The loaded data set: its poses (gripper → base, mm, as declared), its declared ``[poses]`` and raw numbers.
    rotations : list of PoseReading, optional
        The rotation readings to try (default: the declared one); each is tried in both frames and both units.

    Returns
    -------
    dict of str to (PoseReading, ndarray of shape (n, 4, 4))
        ``"declared"`` first, then each other reading named by what it changes and the ``[poses]`` settings that
        give it (:meth:`~handeye.realdata.row_readings.PoseReading.name_from`), with its ``T_gripper2base`` per view.
    """
    declared = declared_reading(dataset.declared)
    G = np.array(dataset.Ts_gripper2base)
    out = {}
    for rotation in rotations or [declared]:
        R = G[:, :3, :3] if rotation == declared else rotations_from_values(dataset.pose_values, rotation)
        for reading in frame_and_unit_readings_of(rotation):
            if rotation == declared:  # from the loaded poses, exactly as the loader read them
                T = G.copy()
                T[:, :3, 3] *= UNIT_SCALES_MM[reading.unit] / UNIT_SCALES_MM[declared.unit]
                T = invert_transforms(T) if reading.frame != declared.frame else T
            else:
                T = transforms_from_values(dataset.pose_values, reading, R)
            out[reading.name_from(declared)] = (reading, T)
    return out


def check_conventions(dataset: Dataset, views: list[View], camera: PinholeCamera, *, method: str = "park") -> Conventions:
    """Board-in-fixed-frame consistency of each plausible reading of the poses, solved with `method`.

    The rotation readings are first ranked by :func:`rotation_mismatches` (no solve) and pruned by
    :func:`rotations_kept`; each kept one is solved in both frames and both units.  The score of a reading is the
    larger scatter over its tolerance (:data:`~handeye.calibration.solvers.CONSISTENCY_TRANSLATION_MM` plus 1° over
    the board's distance, and 1°).

    Parameters
    ----------
    dataset : Dataset
        The data set (its poses and raw numbers, :func:`pose_readings`).
    views : list of View
        Every view; the used ones (PnP poses target → camera, mm) are solved.
    camera : PinholeCamera
        The intrinsics.
    method : str
        The solver each reading is solved with.

    Returns
    -------
    Conventions
        Per reading solved its scatter and score (or its refusal), the best reading, whether the declared one is accepted.
    """
    used = [v for v in views if v.used]
    distance = float(np.median([np.linalg.norm(v.T_target2cam[:3, 3]) for v in used]))
    tol_mm = CONSISTENCY_TRANSLATION_MM + np.radians(CONSISTENCY_ROTATION_DEG) * distance
    mismatches = rotation_mismatches(dataset, views)
    readings: dict[str, Reading] = {}
    settings: dict[str, PoseReading] = {}
    idx = [k for k, v in enumerate(views) if v.used]
    for name, (setting, G) in pose_readings(dataset, rotations_kept(mismatches)).items():
        settings[name] = setting
        angle = mismatches.get(replace(setting, unit=dataset.declared["unit"], frame=dataset.declared["frame"]))
        try:
            T, _ = solve(method, setup=dataset.setup, Ts_gripper2base=G[idx], views=used, camera=camera)
        except MethodRefused as exc:  # a reading the method declines (another unit, an inversion OpenCV fails on); a defect propagates
            readings[name] = Reading(None, None, None, refused=str(exc), angle_deg=angle)
            continue
        mm, deg = pose_spread(target_poses_in_holder(setup=dataset.setup, Ts_gripper2base=G[idx], T_cam2mount=T,
                                           Ts_target2cam=np.stack([v.T_target2cam for v in used])))
        readings[name] = Reading(mm, deg, max(mm / tol_mm, deg / CONSISTENCY_ROTATION_DEG), angle_deg=angle)
    # a reading the solver refuses (units that disagree, no rotation found) does not fit: score ∞
    scored = {k: (np.inf if v.score is None else v.score) for k, v in readings.items()}
    best = min(scored, key=scored.get)
    found = best if np.isfinite(scored[best]) else None
    declared = scored["declared"]
    ok = bool(found is None or best == "declared" or not (scored[best] * CONVENTION_FACTOR <= declared and declared > 1.0))
    fix = None if found in (None, "declared") else settings[found].fix_from(
        # named from the data set's folder (the folder the user passed), not by an absolute path that differs per machine
        settings["declared"], toml=f"{dataset.root.name}/dataset.toml", pose_file=f"{dataset.root.name}/{dataset.declared.get('file', 'poses.csv')}")
    return Conventions(method=method, readings=readings, tolerance_mm=tol_mm, tolerance_deg=CONSISTENCY_ROTATION_DEG, best=found,
                       declared_ok=ok, fix=fix, rotation_readings_tried=len(mismatches))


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
            f"while as declared ({declared_reading(dataset.declared).described()}) it "
            f"{fit(conventions.readings['declared'])} — {conventions.fix}; or pass --force to go on")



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


__all__ = ["CONVENTION_FACTOR", "ConventionError", "Conventions", "Reading", "check_conventions", "convention_message", "forced_warning", "pose_readings",
           "rotation_mismatches", "rotations_kept"]
