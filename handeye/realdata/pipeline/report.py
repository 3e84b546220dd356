"""The report of ``calibrate``: the JSON (:meth:`CalibrationResult.to_dict`, checked by
``handeye/output/schemas/calibrate.schema.json``) and the console text (:func:`format_result`).

Every rounding a user sees happens here: the stages keep full precision (a median, a limit, a test is computed
on unrounded numbers) and the JSON's and the console's decimals are chosen in this module.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from .design import design_json, design_lines
from ...core.console import WIDTH, fit_width
from ...core.setups import setup_named
from ...core.transforms import invert_transform
from ...world.camera import PinholeCamera
from ..dataset import Dataset
from .conventions import Conventions, Reading
from .corrections import CORRECTION_QUANTILE, RobotCorrections, ViewCorrection
from .fitting import FULL_BA
from .records import MethodResult, View, WarningRecord
from .uncertainty import Interval, Sigma, Uncertainty


@dataclass(frozen=True)
class CalibrationResult:
    """Everything ``calibrate`` found (see :meth:`to_dict` for the JSON).

    Attributes
    ----------
    dataset : Dataset
    views : list of View
        Every image, used or not, with its flags.
    camera : PinholeCamera
    intrinsics_source : {"given", "zhang"}
    intrinsics_rms_px : float or None
    observability : ObservabilityReport
    conventions : Conventions
        :func:`~handeye.realdata.pipeline.conventions.check_conventions`.
    methods : list of MethodResult
        Every method run, in the order run.
    recommended, why : str
        The method recommended and the sentence saying why.
    uncertainty : Uncertainty
    warning_records : tuple of WarningRecord
        The stages' warnings, in the order the stages ran (:attr:`warnings`: their messages).
    symmetry_summary : str
    robot_corrections : RobotCorrections or None
        ``ba_full``'s, when it ran.
    design : RotationContent or None
        The rotation content of the views' motions and X's translation factor
        (:func:`~handeye.calibration.design_strength.rotation_content_from_poses`).
    disagreements : tuple of Disagreement (:func:`~handeye.realdata.pipeline.disagreement.disagreements`)
    """

    dataset: Dataset
    views: list[View]
    camera: PinholeCamera
    intrinsics_source: str
    intrinsics_rms_px: float | None
    observability: Any
    conventions: Conventions
    methods: list[MethodResult]
    recommended: str
    why: str
    uncertainty: Uncertainty
    warning_records: tuple[WarningRecord, ...]
    symmetry_summary: str = ""
    robot_corrections: RobotCorrections | None = None
    design: Any = None
    disagreements: tuple = ()

    @property
    def setup(self) -> str:
        """``"eye_in_hand"`` or ``"eye_to_hand"``."""
        return self.dataset.setup

    @property
    def best(self) -> MethodResult:
        """The recommended method's result."""
        return next(m for m in self.methods if m.name == self.recommended)

    @property
    def warnings(self) -> list[str]:
        """The warnings' messages, as the console and the JSON show them."""
        return [w.message for w in self.warning_records]

    def to_dict(self) -> dict[str, Any]:
        """The JSON ``calibrate --json`` writes (mm and degrees unless a name says otherwise).

        * ``setup``, ``recommended``, ``why`` (the criterion and the runner-up);
        * ``T_cam2gripper`` / ``T_gripper2cam`` (eye-in-hand) or ``T_cam2base`` / ``T_base2cam`` (eye-to-hand), 4 × 4;
          ``quaternion_xyzw`` and ``translation_m`` of the first;
        * ``uncertainty``: ``rotation_deg_1sigma``, ``translation_mm_1sigma`` (per axis, the full model's posterior),
          ``source``, ``dof`` (of the σ), ``fit_dof``, ``k_sigma`` (the 99.73 % multiplier);
          ``bootstrap`` (the same keys for the bootstrap of the recommended method);
          ``interval_99_7``: ``rotation_deg``, ``translation_mm`` (per-axis half-widths, the wider of the two k·σ),
          ``probability``, ``source``;
        * ``methods``: per method ``name``, its transform, ``holdout_reprojection_px``, ``holdout_translation_mm``,
          ``holdout_rotation_deg``, ``consistency_translation_mm``, ``consistency_rotation_deg``, ``refused``;
        * ``views``: per image ``image``, ``used``, ``reason``, ``reprojection_px``, ``symmetry``, ``flag``,
          ``robot_correction_flag``;
        * ``intrinsics`` (``fx``, ``fy``, ``cx``, ``cy``, ``dist``, ``source``, ``rms_px``), ``observability``
          (``classification``, ``summary``), ``conventions``, ``robot_corrections`` (:func:`corrections_json`, or
          null), ``disagreements`` (:meth:`Disagreement.to_dict`), ``warnings`` (the messages).
        """
        T = self.best.T_cam2mount
        q = Rotation.from_matrix(T[:3, :3]).as_quat(canonical=True)  # x, y, z, w with w ≥ 0 (q and -q: one rotation)
        names = setup_named(self.setup).hand_eye_names
        cam = self.camera
        return {
            "setup": self.setup, "recommended": self.recommended, "why": self.why,
            names[0]: np.round(T, 6).tolist(), names[1]: np.round(invert_transform(T), 6).tolist(),
            "quaternion_xyzw": np.round(q, 9).tolist(), "translation_m": np.round(T[:3, 3] / 1000.0, 9).tolist(),
            "uncertainty": uncertainty_json(self.uncertainty),
            "methods": [method_json(m, self.setup) for m in self.methods],
            "views": [view_json(v) for v in self.views],
            "intrinsics": {"fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy, "dist": list(cam.dist), "source": self.intrinsics_source,
                           "rms_px": self.intrinsics_rms_px},
            "observability": {"classification": self.observability.classification, "summary": self.observability.summary,
                              **({} if self.design is None else {"rotation_content": design_json(self.design)})},
            "conventions": conventions_json(self.conventions),
            "robot_corrections": None if self.robot_corrections is None else corrections_json(self.robot_corrections),
            "disagreements": [g.to_dict() for g in self.disagreements], "warnings": self.warnings,
        }


def _rounded(x: float | None, decimals: int = 4) -> float | None:
    """`x` rounded for the JSON; None for a missing or non-finite value."""
    return None if x is None or not np.isfinite(x) else round(float(x), decimals)


def view_json(view: View) -> dict[str, Any]:
    """One view in the JSON's ``views``.

    Parameters
    ----------
    view : View

    Returns
    -------
    dict
        ``image``, ``used``, ``reason``, ``reprojection_px`` (4 decimals), ``symmetry``, ``flag``, ``robot_correction_flag``.
    """
    return {"image": view.image, "used": view.used, "reason": view.reason,
            "reprojection_px": None if view.reprojection_px is None else round(view.reprojection_px, 4),
            "symmetry": view.symmetry, "flag": view.holdout_flag, "robot_correction_flag": view.correction_flag}


def method_json(method: MethodResult, setup: str) -> dict[str, Any]:
    """One method in the JSON's ``methods``.

    Parameters
    ----------
    method : MethodResult
    setup : str
        Names the transform's key (``T_cam2gripper`` or ``T_cam2base``).

    Returns
    -------
    dict
        ``name``, the 4 × 4 transform (mm, 6 decimals), the held-out and consistency errors (4 decimals), ``refused``.
    """
    key = setup_named(setup).hand_eye_names[0]
    m = method
    return {"name": m.name, key: None if m.T_cam2mount is None else np.round(m.T_cam2mount, 6).tolist(),
            "holdout_reprojection_px": _rounded(m.holdout_reprojection_px), "holdout_translation_mm": _rounded(m.holdout_translation_mm),
            "holdout_rotation_deg": _rounded(m.holdout_rotation_deg), "consistency_translation_mm": _rounded(m.consistency_translation_mm),
            "consistency_rotation_deg": _rounded(m.consistency_rotation_deg), "refused": m.refused}


def sigma_json(sigma: Sigma) -> dict[str, Any]:
    """One σ estimate in the JSON: ``rotation_deg_1sigma``, ``translation_mm_1sigma``, ``source`` and, with a σ,
    ``dof`` (the full model's an integer, a bootstrap's to 2 decimals), ``fit_dof`` (the full model's) and ``k_sigma``.

    Parameters
    ----------
    sigma : Sigma

    Returns
    -------
    dict
        The σ per axis (deg, mm) unrounded, as lists.
    """
    out: dict[str, Any] = {"rotation_deg_1sigma": None if sigma.rotation_deg is None else np.asarray(sigma.rotation_deg).tolist(),
                           "translation_mm_1sigma": None if sigma.translation_mm is None else np.asarray(sigma.translation_mm).tolist(),
                           "source": sigma.source}
    if sigma.rotation_deg is None:
        return out
    if sigma.fit_dof is not None:  # the full model's
        out.update(dof=int(sigma.dof), fit_dof=int(sigma.fit_dof), k_sigma=sigma.k_sigma)
    else:
        out.update(dof=round(sigma.dof, 2), k_sigma=sigma.k_sigma)
    return out


def interval_json(interval: Interval) -> dict[str, Any]:
    """The JSON's ``interval_99_7``.

    Parameters
    ----------
    interval : Interval

    Returns
    -------
    dict
        ``rotation_deg``, ``translation_mm`` (half-widths per axis, unrounded lists, or None), ``probability``, ``source``.
    """
    listed = lambda v: None if v is None else np.asarray(v).tolist()  # noqa: E731
    return {"rotation_deg": listed(interval.rotation_deg), "translation_mm": listed(interval.translation_mm),
            "probability": interval.probability, "source": interval.source}


def uncertainty_json(uncertainty: Uncertainty) -> dict[str, Any]:
    """The JSON's ``uncertainty``: the full model's σ (:func:`sigma_json`), with ``bootstrap`` and ``interval_99_7`` in it.

    Parameters
    ----------
    uncertainty : Uncertainty

    Returns
    -------
    dict
    """
    return {**sigma_json(uncertainty.model), "bootstrap": sigma_json(uncertainty.bootstrap), "interval_99_7": interval_json(uncertainty.interval)}


def reading_json(reading: Reading) -> dict[str, Any]:
    """One reading of the poses in the JSON's ``conventions.readings``.

    Parameters
    ----------
    reading : Reading

    Returns
    -------
    dict
        ``translation_mm``, ``rotation_deg``, ``score`` (unrounded, None when refused), ``angle_deg`` (the relative-angle
        mismatch, None when not ranked) and, when refused, ``refused``.
    """
    out = {"translation_mm": reading.translation_mm, "rotation_deg": reading.rotation_deg, "score": reading.score,
           "angle_deg": reading.angle_deg}
    return out if reading.refused is None else {**out, "refused": reading.refused}


def conventions_json(conventions: Conventions) -> dict[str, Any]:
    """The JSON's ``conventions``.

    Parameters
    ----------
    conventions : Conventions

    Returns
    -------
    dict
        ``method``, ``readings`` (:func:`reading_json` by name: those solved), ``tolerance_mm``, ``tolerance_deg``, ``best``,
        ``declared_ok``, ``fix`` (the ``[poses]`` edits that give the best reading) and ``rotation_readings_tried``.
    """
    c = conventions
    return {"method": c.method, "readings": {name: reading_json(r) for name, r in c.readings.items()}, "tolerance_mm": c.tolerance_mm,
            "tolerance_deg": c.tolerance_deg, "best": c.best, "declared_ok": c.declared_ok, "fix": c.fix,
            "rotation_readings_tried": c.rotation_readings_tried}


def correction_row_json(row: ViewCorrection) -> dict[str, Any]:
    """One view's robot-pose correction in the JSON.

    Parameters
    ----------
    row : ViewCorrection

    Returns
    -------
    dict
        ``image``, ``position_mm`` (4 decimals), ``rotation_deg`` (5), their norms, ``mahalanobis`` (3), ``flagged``, ``from``.
    """
    return {"image": row.image, "position_mm": np.round(row.position_mm, 4).tolist(),
            "rotation_deg": np.round(np.degrees(row.rotation_rad), 5).tolist(),
            "position_norm_mm": round(row.position_norm_mm, 4), "rotation_norm_deg": round(row.rotation_norm_deg, 5),
            "mahalanobis": None if row.mahalanobis is None else round(row.mahalanobis, 3),
            "flagged": row.flagged, "from": row.source}


def correction_rule(rc: RobotCorrections) -> str:
    """The sentence that says how the views were flagged.

    Parameters
    ----------
    rc : RobotCorrections

    Returns
    -------
    str
        The limit (2 decimals), its quantile and false-alarm rate, and whether the snooping was abandoned.
    """
    if rc.mahalanobis_limit is None:
        return "no prior on the corrections (exact arm): nothing to test"
    return (f"flagged one at a time while the largest Mahalanobis distance under the prior exceeds {rc.mahalanobis_limit:.2f} "
            f"(χ²_{rc.dof} quantile {CORRECTION_QUANTILE}: ≤ {100 * (1 - CORRECTION_QUANTILE):.1f} % false alarms per view), "
            "refitting without the flagged views" + ("; abandoned: more than half the views are above the limit, so the "
                                                     "all-views fit's corrections are shown" if rc.abandoned else ""))


def corrections_json(rc: RobotCorrections) -> dict[str, Any]:
    """The JSON's ``robot_corrections``.

    Parameters
    ----------
    rc : RobotCorrections

    Returns
    -------
    dict
        The priors' σ (mm, deg), the pixel σ (px, 4 decimals), ``dof``, the χ² test (2 decimals), the limit (3),
        ``rule``, one row per view (:func:`correction_row_json`), ``flagged``, ``abandoned``.
    """
    p = rc.priors
    return {"sigma_position_mm": p.repeatability_sigma_mm, "sigma_rotation_deg": float(np.degrees(p.jitter_sigma_rad)),
            "pixel_sigma_px": round(p.pixel_sigma_px, 4), "dof": rc.dof,
            "chi2": round(rc.chi2, 2), "chi2_dof": rc.chi2_dof, "chi2_limit": round(rc.chi2_limit, 2), "fit_ok": rc.fit_ok,
            "mahalanobis_limit": None if rc.mahalanobis_limit is None else round(rc.mahalanobis_limit, 3),
            "rule": correction_rule(rc), "views": [correction_row_json(r) for r in rc.views], "flagged": rc.flagged,
            "abandoned": rc.abandoned}


def format_result(result: CalibrationResult) -> str:
    """The console summary, :data:`~handeye.core.console.WIDTH` columns wide (longer sentences wrapped, never cut).

    Views are named by their image's path relative to the data set's folder (:attr:`View.image`).  The numbers are
    rounded here, from the unrounded results; the transform is shown as the JSON holds it.

    Parameters
    ----------
    result : CalibrationResult

    Returns
    -------
    str
        The text ``calibrate`` prints.
    """
    d, key, n_used = result.to_dict(), setup_named(result.setup).hand_eye_names[0], sum(v.used for v in result.views)
    lines = [f"handeye calibrate — {result.dataset.root.name}: {result.setup.replace('_', '-')}, {n_used} of {len(result.views)} views used",
             f"intrinsics ({result.intrinsics_source}): fx {result.camera.fx:.2f}, fy {result.camera.fy:.2f}, cx {result.camera.cx:.2f}, "
             f"cy {result.camera.cy:.2f}" + (f"; Zhang RMS {result.intrinsics_rms_px:.3f} px" if result.intrinsics_rms_px is not None else ""),
             f"observability: {result.observability.summary}", *design_lines(result.design), "",
             f"{'method':16s} {'held-out px':>11s} {'held-out mm':>11s} {'held-out °':>10s} {'spread mm':>9s} {'spread °':>8s}"]
    f = lambda x, n=3: "—" if x is None or not np.isfinite(x) else f"{x:.{n}f}"  # noqa: E731
    for m in result.methods:
        if m.refused:
            lines += textwrap.wrap(f"{m.name:16s} refused: {m.refused}", width=WIDTH, subsequent_indent=" " * 17,
                                   break_long_words=False, break_on_hyphens=False)  # continuations under "refused"
            continue
        # held-out px to 0.01 px: on a simulated set the 3rd decimal moved by 3 units when every corner moved
        # by 1e-4 px (docs/reproducibility.md), 10× the largest difference seen between two CPUs
        lines.append(f"{m.name:16s} {f(m.holdout_reprojection_px, 2):>11s} {f(m.holdout_translation_mm, 2):>11s} {f(m.holdout_rotation_deg):>10s} "
                     f"{f(m.consistency_translation_mm, 2):>9s} {f(m.consistency_rotation_deg):>8s}")
    T = np.asarray(d[key])
    u, b, iv = result.uncertainty.model, result.uncertainty.bootstrap, result.uncertainty.interval
    fmt3 = lambda v: "—" if v is None else "[" + ", ".join(f"{x:.3g}" for x in v) + "]"  # noqa: E731
    lines += ["", f"recommended: {result.why}", f"{key} (mm):"] + ["    " + " ".join(f"{x + 0.0:10.4f}" for x in row) for row in T]
    vec = lambda v: "[" + ", ".join(f"{x + 0.0:.6f}" for x in v) + "]"  # noqa: E731
    lines += [f"{key} as the JSON holds it:", f"    translation_m   (x, y, z; m)  {vec(d['translation_m'])}",
              f"    quaternion_xyzw (x, y, z, w)  {vec(d['quaternion_xyzw'])}"]
    model, boot = ("full model", "bootstrap") if result.recommended == FULL_BA else (f"full model, {FULL_BA}'s answer", f"bootstrap of {result.recommended}")
    lines += [f"1σ rotation (deg, per axis): {fmt3(u.rotation_deg)} ({model}) / {fmt3(b.rotation_deg)} ({boot})",
              f"1σ translation (mm, per axis): {fmt3(u.translation_mm)} ({model}) / {fmt3(b.translation_mm)} ({boot})",
              (f"{100 * iv.probability:.2f} % per axis: rotation ±{fmt3(iv.rotation_deg)}°, translation ±{fmt3(iv.translation_mm)} mm "
               f"({iv.source}" + (f"; the bootstrap's σ has {b.dof:.1f} degrees of freedom" if b.dof is not None else "") + ")"
               if iv.rotation_deg is not None else f"{100 * iv.probability:.2f} % per axis: {iv.source}")]
    if result.robot_corrections is not None:
        lines += [""] + _corrections_lines(result.robot_corrections)
    if skipped := [v for v in result.views if not v.used]:
        lines += ["", "views skipped:"] + [f"  {v.image}: {v.reason}" for v in skipped]
    if result.warnings:
        lines += ["", "warnings:"] + [f"  {w}" for w in result.warnings]
    return fit_width("\n".join(lines))


def _corrections_lines(rc: RobotCorrections) -> list[str]:
    """The console's table of ``ba_full``'s robot-pose corrections and its χ² test."""
    f = lambda x, n=3: "—" if x is None or not np.isfinite(x) else f"{x:.{n}f}"  # noqa: E731
    w = max(len("view"), *(len(row.image) for row in rc.views))  # whole names: relative to the data set, unique
    lines = [f"robot-pose corrections inferred by {FULL_BA} (prior σ {rc.priors.repeatability_sigma_mm:.3g} mm, "
             f"{np.degrees(rc.priors.jitter_sigma_rad):.3g}° per axis; pixel σ {rc.priors.pixel_sigma_px:.3g} px from the PnP residuals):",
             f"  {'view':{w}s} {'|δp| mm':>8s} {'|δω| °':>8s} {'Mahalanobis':>11s}"]
    for row in rc.views:
        lines.append(f"  {row.image:{w}s} {row.position_norm_mm:8.3f} {row.rotation_norm_deg:8.4f} "
                     f"{f(row.mahalanobis, 1):>11s}" + ("  flagged" if row.flagged else ""))
    return lines + [f"  {correction_rule(rc)}; {len(rc.flagged)} of {len(rc.views)} views flagged",
                    f"  whole fit: χ² = {rc.chi2:.0f} for {rc.chi2_dof} degrees of freedom ({100 * CORRECTION_QUANTILE:g} % limit "
                    f"{rc.chi2_limit:.0f}): " + ("passes" if rc.fit_ok else "fails")]


__all__ = ["CalibrationResult", "conventions_json", "correction_row_json", "correction_rule", "corrections_json", "format_result", "interval_json", "method_json",
           "reading_json", "sigma_json", "uncertainty_json", "view_json"]
