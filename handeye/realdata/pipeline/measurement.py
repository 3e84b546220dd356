"""Steps 2–4 of ``calibrate``: the target detected in every image, the intrinsics, every view's PnP pose, and the
target's symmetric orderings resolved consistently across views.

Owns :func:`detect_views`, :func:`intrinsics_for`, :func:`measure_views`, :func:`single_tag_poses` (a single AprilTag's
pose from its four corners, and what that costs) and their results (:class:`Intrinsics`,
:class:`Measurements`); their warnings are records (:class:`~handeye.realdata.pipeline.records.WarningRecord`)
in those results.  Frames: ``T_target2cam`` target → camera, mm; image points in px.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...core.setups import setup_named
from ...core.validation import Array, DegenerateMotionError
from ...vision import opencv
from ...vision.targets import Target, resolve_symmetries, target_symmetries
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .records import View, WarningRecord

#: A single AprilTag's pose against a board's at the same pixel noise, measured on rendered images
#: (``benchmarks/bench_tag_pose.py --views 40 --seed 0``: the eye-in-hand rotation design's 40 views, 900 mm away,
#: tilted 25°, 2 gray levels of sensor noise): RMS rotation error (deg) and RMS error of the target centre's position
#: (mm) of each view's pose, for the simulated 100 mm tag (128 px across, median) and the 9 × 7 ChArUco board of 25 mm
#: squares.  The tag's corners are L-shaped (not saddles: ~0.12 px RMS after sub-pixel refinement) and only four;
#: their refinement pulls them inwards, so the tag looks 0.125 % smaller in every view (std 0.035 %): of the 1.2 mm,
#: 1.16 mm is a bias along the line of sight common to all views (std 0.41 mm), which more views do not average out.
SINGLE_TAG_POSE_ERROR = {"tag_mm": 100.0, "tag_px": 128.0, "rotation_deg": 0.101, "translation_mm": 1.227, "depth_bias_pct": 0.125}
#: Zhang's intrinsics from a single tag (four corners a view): ``simulate --save-dataset DIR --target apriltag`` (its
#: default seed, 10 views, intrinsics calibrated) gave fx 1.7 % low and X 13.5 mm off along z (truth in truth.json).
SINGLE_TAG_ZHANG = {"fx_pct": 1.7, "x_error_mm": 13.5}
BOARD_POSE_ERROR = {"board": "a 9 × 7 ChArUco board of 25 mm squares", "rotation_deg": 0.024, "translation_mm": 0.080}
#: A single tag's view is ambiguous when IPPE's second solution reprojects within this factor of the first's RMS:
#: on 360 rendered views of 48 and 100 mm tags at 0–25° of tilt (2 gray levels of noise), every view where the
#: unrefined better solution was the wrong one had a ratio ≤ 2.2, and correct views went down to 1.2.
AMBIGUITY_RATIO = 3.0

#: Threads that read and detect images at once: OpenCV's decoding and detection release the GIL, so two
#: threads keep both cores of a two-core machine busy; more would only queue.
DETECTION_THREADS = 2


def detect_views(dataset: Dataset, target: Target, *, threads: int = DETECTION_THREADS) -> list[View]:
    """Detect the target in every image, `threads` at a time; a view without it, or unreadable, is kept with the reason.

    Parameters
    ----------
    dataset : Dataset
        The loaded data set (its images, in their order).
    target : Target
        The target to detect.
    threads : int
        Images read and detected at once (1: one after the other).

    Returns
    -------
    list of View
        One per image, in the images' order: ``used`` with ``image_points`` (m, 2) px and ``object_points``
        (m, 3) mm in the target frame, or not used with the detector's ``reason``.
    """
    from concurrent.futures import ThreadPoolExecutor

    def one(path) -> View:
        name = dataset.view_name(path)  # relative to the data set's folder: unique, and the same in every report
        try:
            image = opencv.read_gray(path)
        except opencv.UnreadableImage:  # a corrupt file is one bad view, not a stopped run
            size = path.stat().st_size if path.is_file() else 0
            return View(image=name, used=False, reason=f"unreadable image ({size} bytes): OpenCV cannot decode it (corrupt, truncated "
                                                       "or not an image); export it again or drop its row from the pose file")
        det = opencv.detect_target(image, target, name=name)
        if det.found:
            return View(image=name, used=True, image_points=det.image_points, object_points=det.object_points)
        return View(image=name, used=False, reason=det.reason)

    if threads <= 1:
        return [one(path) for path in dataset.images]
    with ThreadPoolExecutor(max_workers=threads) as pool:
        return list(pool.map(one, dataset.images))


@dataclass(frozen=True)
class Intrinsics:
    """The camera ``calibrate`` uses, where it comes from, and what its calibration warned about.

    Attributes
    ----------
    camera : PinholeCamera
    source : {"given", "zhang"}
    rms_px : float or None
        Zhang's RMS reprojection error, px (None when given).
    warnings : tuple of WarningRecord
        Poor coverage of the image, too few views, a view far worse than the others (Zhang only).
    """

    camera: PinholeCamera
    source: str
    rms_px: float | None
    warnings: tuple[WarningRecord, ...] = ()


def intrinsics_for(dataset: Dataset, views: list[View]) -> Intrinsics:
    """The declared intrinsics, or a Zhang calibration from the used views (with coverage warnings).

    Parameters
    ----------
    dataset : Dataset
        Its ``[camera]`` table, if any, and its image size.
    views : list of View
        The detections (:func:`detect_views`); the used ones calibrate the camera when none is given.

    Returns
    -------
    Intrinsics
        The camera, its source and Zhang's RMS (px), and the warnings.
    """
    width, height = dataset.image_size()
    given = dataset.pinhole_camera()
    if given is not None:
        return Intrinsics(given, "given", None)
    used = [v for v in views if v.used]
    camera, rms, per_view = opencv.intrinsics_from_points([v.image_points for v in used], [v.object_points for v in used], (width, height))
    cells = np.zeros((4, 4), dtype=bool)
    for v in used:
        u = np.clip((v.image_points[:, 0] / width * 4).astype(int), 0, 3)
        w = np.clip((v.image_points[:, 1] / height * 4).astype(int), 0, 3)
        cells[w, u] = True
    warnings = []
    if cells.mean() < 0.75:
        warnings.append(WarningRecord("intrinsics-coverage", f"intrinsics: the views cover {cells.sum()} of 16 image cells (4 × 4); the "
                                      "distortion is poorly determined near the uncovered edges — add views with the target near the "
                                      "image borders", {"cells_covered": int(cells.sum()), "cells": 16}))
    if len(used) < 10:
        warnings.append(WarningRecord("intrinsics-few-views", f"intrinsics: {len(used)} views for a 5-coefficient distortion model "
                                      "(OpenCV's default); 10–20 views spread over the image are usual — or give the intrinsics in [camera]",
                                      {"views": len(used)}))
    median = float(np.median(per_view))
    for v, e in zip(used, per_view):
        if e > 3 * median and e > 0.5:
            warnings.append(WarningRecord("intrinsics-view-outlier", f"intrinsics: view {v.image} reprojects at {e:.2f} px RMS, > 3× the "
                                          f"median ({median:.2f} px)", {"image": v.image, "rms_px": float(e), "median_px": median}))
    return Intrinsics(camera, "zhang", rms, tuple(warnings))


@dataclass(frozen=True)
class Measurements:
    """Steps 2–4 of the pipeline on a data set: the views with their detections and PnP poses, and the intrinsics.

    Attributes
    ----------
    views : list of View
        Every image, used or not (with the reason); the used ones with ``image_points``, ``object_points`` (in the
        ordering resolved across views), ``T_target2cam`` (target → camera, mm) and ``reprojection_px``.
    camera : PinholeCamera
    intrinsics_source : {"given", "zhang"}
    intrinsics_rms_px : float or None
        Zhang's RMS (None when given).
    symmetry_summary : str
        The table of :func:`handeye.vision.targets.resolve_symmetries` ("" for a target without symmetries).
    warnings : tuple of WarningRecord
        The intrinsics', the single tag's (:func:`single_tag_poses`) and the orderings' warnings.
    Ts_gripper2base : ndarray, shape (n_used, 4, 4)
        The robot poses of the used views, gripper → base, mm.
    """

    views: list[View]
    camera: PinholeCamera
    intrinsics_source: str
    intrinsics_rms_px: float | None
    symmetry_summary: str
    warnings: tuple[WarningRecord, ...]
    Ts_gripper2base: Array

    @property
    def used(self) -> list[View]:
        """The views the target was found in, in the images' order."""
        return [v for v in self.views if v.used]


def measure_views(dataset: Dataset, *, stage: Callable[[str], None] | None = None) -> Measurements:
    """Detect the target in every image, calibrate or take the intrinsics, solve every view's PnP and resolve the orderings.

    Parameters
    ----------
    dataset : Dataset
        The loaded data set.
    stage : callable, optional
        Told the name of each step as it starts (``calibrate``'s progress bar).

    Returns
    -------
    Measurements
        The views (the used ones with their PnP pose target → camera, mm), the camera, the used views' robot
        poses (n_used, 4, 4) gripper → base, mm, and the warnings.

    Raises
    ------
    DegenerateMotionError
        Fewer than 3 usable views (naming each skipped image's reason).
    """
    stage = stage or (lambda label: None)
    target = dataset.target
    stage(f"detecting the target in {dataset.n_views} images")
    views = detect_views(dataset, target)
    used = [v for v in views if v.used]
    if len(used) < 3:
        raise DegenerateMotionError(f"`{dataset.root}`: expected the target in at least 3 images, found it in {len(used)} of {len(views)}: "
                                    + "; ".join(f"{v.image}: {v.reason}" for v in views if not v.used))
    stage("intrinsics and the board pose of every view" if dataset.camera is None else "the board pose of every view")
    intrinsics = intrinsics_for(dataset, views)
    camera, warnings = intrinsics.camera, list(intrinsics.warnings)
    for v in used:
        v.T_target2cam = opencv.extrinsics_from_points(v.image_points, v.object_points, camera)
        v.reprojection_px = opencv.reprojection_rms(v.image_points, v.object_points, camera, v.T_target2cam)
    if target.type == "apriltag":
        warnings += single_tag_poses(used, camera, zhang=intrinsics.source == "zhang")
    idx = [k for k, v in enumerate(views) if v.used]
    G = np.array(dataset.Ts_gripper2base)[idx]
    # symmetric orderings, consistently across views
    symmetries = target_symmetries(target)
    summary = ""
    if len(symmetries) > 1:
        res = resolve_symmetries(np.stack([v.T_target2cam for v in used]), G, symmetries, eye_in_hand=setup_named(dataset.setup).camera_on_gripper)
        sym_by_name = {s.name: s for s in symmetries}
        for v, c in zip(used, res.choices):
            v.symmetry = c.symmetry
            if c.symmetry != "identity":
                P = sym_by_name[c.symmetry]
                v.object_points = (np.c_[v.object_points, np.ones(len(v.object_points))] @ np.linalg.inv(P.T_sym2target).T)[:, :3]
                v.T_target2cam = opencv.extrinsics_from_points(v.image_points, v.object_points, camera)
            if c.status not in ("reference", "resolved"):
                warnings.append(WarningRecord("target-ordering", f"target ordering of {v.image}: {c.status} ({c.method}, mismatch "
                                              f"{c.mismatch_deg:.2f}°)", {"image": v.image, "status": c.status,
                                                                          "mismatch_deg": float(c.mismatch_deg)}))
        summary = res.summary()
    return Measurements(views=views, camera=camera, intrinsics_source=intrinsics.source, intrinsics_rms_px=intrinsics.rms_px,
                        symmetry_summary=summary, warnings=tuple(warnings), Ts_gripper2base=G)


def single_tag_poses(used: list[View], camera: PinholeCamera, *, zhang: bool = False) -> list[WarningRecord]:
    """Views that see one tag: their pose from its four corners (IPPE), and the warnings a single tag deserves.

    Parameters
    ----------
    used : list of View
        The used views of an AprilTag target; those with four points (one tag) get ``T_target2cam`` (target →
        camera, mm) and ``reprojection_px`` from :func:`handeye.vision.opencv.tag_pose_solutions`.
    camera : PinholeCamera
        The camera the views were taken with.
    zhang : bool
        The intrinsics were calibrated from these views (the warning then says how poorly, :data:`SINGLE_TAG_ZHANG`).

    Returns
    -------
    list of WarningRecord
        ``single-tag-pose`` (how coarsely one tag determines a view's pose, with :data:`SINGLE_TAG_POSE_ERROR`
        and this data set's tag size in pixels) when any view sees one tag, and ``single-tag-ambiguous`` for each
        view whose two IPPE solutions reproject within :data:`AMBIGUITY_RATIO` of each other.
    """
    single = [v for v in used if len(v.image_points) == 4]
    if not single:
        return []
    warnings, sides = [], []
    for v in single:
        Ts, rms = opencv.tag_pose_solutions(v.image_points, v.object_points, camera)
        v.T_target2cam, v.reprojection_px = Ts[0], rms[0]
        sides.append(float(np.linalg.norm(v.image_points - np.roll(v.image_points, 1, axis=0), axis=1).mean()))
        ratio = rms[1] / max(rms[0], 1e-12)
        if ratio < AMBIGUITY_RATIO:
            R = Ts[0][:3, :3].T @ Ts[1][:3, :3]
            apart = float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))
            warnings.append(WarningRecord("single-tag-ambiguous", f"target: the tag's pose in {v.image} may be flipped: IPPE's two "
                                          f"solutions reproject at {rms[0]:.2f} and {rms[1]:.2f} px (ratio {ratio:.1f} < {AMBIGUITY_RATIO:g}), "
                                          f"{apart:.1f}° apart — the tag is seen nearly face-on or small; tilt it more (≥ 15°) or "
                                          "bring it nearer, or drop this view", {"image": v.image, "rms_px": rms[0], "second_rms_px": rms[1],
                                                                                  "ratio": ratio, "apart_deg": apart}))
    t, b, side = SINGLE_TAG_POSE_ERROR, BOARD_POSE_ERROR, float(np.median(sides))
    warnings.insert(0, WarningRecord("single-tag-pose", (
        f"target: {len(single)} of {len(used)} views see a single tag, whose pose comes from its four corners alone (IPPE): on "
        f"simulated images at the same pixel noise a {t['tag_mm']:g} mm tag {t['tag_px']:.0f} px across is off by "
        f"{t['rotation_deg']:.2f}° / {t['translation_mm']:.1f} mm RMS, {b['board']} by {b['rotation_deg']:.3f}° / "
        f"{b['translation_mm']:.2f} mm ({t['rotation_deg'] / b['rotation_deg']:.0f}× / {t['translation_mm'] / b['translation_mm']:.0f}× "
        f"better), mostly a bias: the corners' refinement makes the tag look {t['depth_bias_pct']:g} % smaller in every view, which "
        f"no interval here includes and more views do not average out; here the tag is {side:.0f} px across (median), and the error "
        "grows as it shrinks — expect X to be determined correspondingly coarsely; a grid of tags or a ChArUco board determines "
        "each view far better"
        + (f"; and the intrinsics calibrated from four corners a view are poorly determined (on a simulated set fx came out "
           f"{SINGLE_TAG_ZHANG['fx_pct']:g} % off and X {SINGLE_TAG_ZHANG['x_error_mm']:g} mm off): give them in [camera]" if zhang else "")),
        {"views": len(single), "tag_px": side, "zhang": zhang, **{f"simulated_{k}": v for k, v in t.items()}}))
    return warnings


__all__ = ["AMBIGUITY_RATIO", "BOARD_POSE_ERROR", "DETECTION_THREADS", "Intrinsics", "Measurements", "SINGLE_TAG_POSE_ERROR", "SINGLE_TAG_ZHANG",
           "detect_views", "intrinsics_for", "measure_views", "single_tag_poses"]
