"""``python -m handeye study``: how accurate the paper's method is, why, and what to do instead.

Monte Carlo sweeps with common random numbers: every method in a trial sees the same noisy data,
and every level of a factor reuses the same underlying random draws (so differences between levels
are not noise).  One factor at a time around the nominal cell (the noise model's
:data:`~handeye.experiments.noise.NOMINAL`, the paper's moves and board distance, 3 images per
design), plus a joint "realistic" cell (:data:`~handeye.experiments.noise.REALISTIC`).

A factor is either a field of the :class:`~handeye.experiments.noise.NoiseModel` (in its unit:
px, mm, rad, relative) or a design setting of :class:`StudyCell`.

The two headline cells, nominal and realistic, also run ``ba_full`` (the estimator of the full
model) on both designs, on the same measurements as the other methods, next to each design's
full-model Cramér–Rao bound (:func:`~handeye.experiments.noise.full_model_bound`):
:data:`HEADLINE_METHOD`, the ``"headline"`` rows of a result.  The sweeps do not run it (ba_full:
headline cells only, its cost per trial: in these cells it adds about half to a trial's time,
≈ 0.01 s per design measured on the shared 2-core machine).

This module owns the sweep (:func:`run_cell`, :func:`run_headline_cell`, :func:`run_study`) and the
emulation of the paper's Table 1 check (:func:`table1_emulation`).  The cells, factors, presets and
the designs of a cell are :mod:`handeye.experiments.study_cells`; the results file, the rows, the
drift check (:func:`~handeye.experiments.study_results.agreement`) and the text summary are
:mod:`handeye.experiments.study_results`.  Every name of both is reachable from here too.

References
----------
.. [1] B. Efron, "Bootstrap methods: another look at the jackknife," *The Annals of Statistics*,
   vol. 7, no. 1, pp. 1–26, 1979 (the bootstrap 95 % intervals of every summary).
.. [2] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical
   parameters," *Bulletin of the Calcutta Mathematical Society*, vol. 37, pp. 81–91, 1945;
   H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946 (the bound).
"""

from __future__ import annotations

import time
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from ..core.metrics import ax_xb_residual, camera_motion_from_extrinsics, x_error
from ..core.transforms import invert_transform, transform_from
from ..core.validation import Array, MethodRefused
from ..paper.audit import claimed_table1_maxima, table1_gripper_moves
from ..paper.data import load_paper
from ..world.camera import BoardOutOfViewError
from ..world.scene import Scene, paper_scene
from .designs import Design, run_method, translation_design
from .noise import REALISTIC, NoiseModel, full_model_bound, pixel_only_bound, random_measurements
from .study_cells import (
    DESIGN_FACTORS, HEADLINE_CELLS, HEADLINE_METHOD, MOVE_SIGNS, NOISE_FACTORS, NOMINAL_CELL, PAPER_BOARD_DISTANCE_MM, PRESETS,
    REALISTIC_CELL, STUDY_METHODS, SWEEPS_FULL, SWEEPS_QUICK, StudyCell, cells_of, designs_for, display_value, held_out_points,
    moves_from_design, scene_at_distance, task_error_mm, translation_design_in_view,
)
from .study_results import (
    AGREEMENT_QUANTITIES, COMMITTED_COMMAND, COMMITTED_SEED, RESULTS_FORMAT, agreement, committed_results_path, format_study,
    load_results, provenance, results_text, save_results, study_row,
)
from .trials import rms, run_trials, summarise_errors, worker_pool


def _errors(method: str, design: Design, m, task_points: Array) -> tuple[float, ...]:
    """(rotation rad, about the optical axis, across it, translation mm, task mm) of one method on one trial; NaNs if it fails."""
    if m.Ts_target2cam is None:
        return (np.nan,) * 5
    try:
        X = run_method(method, design=design, measurements=m)
    except (MethodRefused, np.linalg.LinAlgError):  # declined, or a singular system on this draw; anything else is a defect
        return (np.nan,) * 5
    e = x_error(estimate=X, truth=design.T_gripper2cam)
    return (float(np.linalg.norm(e[:3])), float(abs(e[2])), float(np.linalg.norm(e[:2])), float(np.linalg.norm(e[3:])),
            task_error_mm(X, design.T_gripper2cam, task_points))


def _trial(args: tuple) -> dict[str, Any]:
    """One trial of one cell: errors of every method (common random numbers across methods and levels).

    With `headline` true, also :data:`HEADLINE_METHOD` on each design, keyed ``(method, design)``,
    on the same measurements (it draws nothing, so the other methods' numbers do not change).
    """
    designs, cell, seed, trial, task_points, headline = args
    rng = np.random.default_rng([seed, trial])  # the same draws at every level of every factor
    out: dict[Any, Any] = {}
    for design_name, design in designs.items():
        m = random_measurements(design, cell.noise, rng=rng)
        for method, d in STUDY_METHODS.items():
            if d == design_name:
                out[method] = _errors(method, design, m, task_points)
        if headline:
            out[(HEADLINE_METHOD, design_name)] = _errors(HEADLINE_METHOD, design, m, task_points)
    return out


def _row(method: str, design: Design, arr: Array, boot: np.random.Generator) -> dict[str, Any]:
    """The summary row of one method's errors over the trials (`arr` shape (trials, 5), :func:`_errors`)."""
    rot = summarise_errors(np.degrees(arr[:, 0]), rng=boot)
    finite = np.isfinite(arr[:, 0])
    return {
        "method": method, "design": design.name,
        "rotation_deg": rot,
        "rotation_about_axis_rms_deg": float(np.degrees(rms(arr[finite, 1]))) if finite.any() else None,
        "rotation_across_axis_rms_deg": float(np.degrees(rms(arr[finite, 2]))) if finite.any() else None,
        "translation_mm": summarise_errors(arr[:, 3], rng=boot),
        "task_mm": summarise_errors(arr[:, 4], rng=boot),
        "failures": int(np.sum(~finite)), "failure_rate": float(np.mean(~finite)),
    }


def _over_bound(summary: dict[str, Any], bound: float | None) -> dict[str, Any]:
    """RMS / bound with its bootstrap 95 % interval (the bound is exact, so the interval is the RMS's, scaled)."""
    if not bound or summary["rms"] is None:
        return {"value": None, "ci": None}
    ci = summary["rms_ci"]
    return {"value": summary["rms"] / bound, "ci": None if ci is None else [ci[0] / bound, ci[1] / bound]}


def _runs(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool, task_points: Array | None, headline: bool):
    designs = designs_for(scene, cell)
    pts = task_points if task_points is not None else held_out_points(scene)
    return designs, run_trials(_trial, [(designs, cell, seed, k, pts, headline) for k in range(trials)], pool=pool)


def _cell_rows(designs: dict[str, Design], cell: StudyCell, results: list[dict[str, Any]], seed: int) -> list[dict[str, Any]]:
    boot = np.random.default_rng([seed, 99])
    rows = []
    for method, d in STUDY_METHODS.items():
        row = _row(method, designs[d], np.array([r[method] for r in results], dtype=float), boot)
        crb_deg, crb_mm = pixel_only_bound(designs[d], cell.noise)
        rows.append({**row, "rotation_crb_deg": crb_deg, "translation_crb_mm": crb_mm,
                     "efficiency": (row["rotation_deg"]["rms"] / crb_deg) if (crb_deg and row["rotation_deg"]["rms"] is not None) else None,
                     "moves_mm": moves_from_design(designs[d]) if d == "translations" else None})
    return rows


def _headline_rows(designs: dict[str, Design], cell: StudyCell, results: list[dict[str, Any]], seed: int) -> list[dict[str, Any]]:
    boot = np.random.default_rng([seed, 97])  # its own stream: the other rows' intervals stay as they were
    rows = []
    for d, design in designs.items():
        row = _row(HEADLINE_METHOD, design, np.array([r[(HEADLINE_METHOD, d)] for r in results], dtype=float), boot)
        bound_deg, bound_mm = full_model_bound(design, cell.noise)
        rows.append({**row, "rotation_bound_deg": bound_deg, "translation_bound_mm": bound_mm,
                     "rotation_rms_over_bound": _over_bound(row["rotation_deg"], bound_deg),
                     "translation_rms_over_bound": _over_bound(row["translation_mm"], bound_mm)})
    return rows



def run_cell(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool=None, task_points: Array | None = None) -> list[dict[str, Any]]:
    """Every method of :data:`STUDY_METHODS` in one cell, with common random numbers; one row per method.

    Parameters
    ----------
    cell : StudyCell
        The noise model and the design settings.
    trials : int
        Monte Carlo trials; trial k draws from ``default_rng([seed, k])``, at every level of every factor.
    seed : int
        The study's seed (the bootstrap of the summaries draws from ``[seed, 99]``).
    scene : Scene
        The study's scene (:func:`~handeye.world.scene.paper_scene` with distortion).
    pool : Executor, optional
        Worker processes (:func:`~handeye.experiments.trials.worker_pool`); None runs in this process.
    task_points : ndarray, shape (k, 3), optional
        Camera-frame points of the task error, mm (default :func:`held_out_points` of `scene`).

    Returns
    -------
    list of dict
        Per method: the rotation, translation and task error summaries
        (:func:`~handeye.experiments.trials.summarise_errors`), the RMS about and across the optical
        axis, failures, the pixel-only Cramér–Rao bound [2]_ and the efficiency, the signed moves used.

    Raises
    ------
    BoardOutOfViewError
        No sign of the moves keeps the board in every view of the cell's translation design.
    """
    designs, results = _runs(cell, trials=trials, seed=seed, scene=scene, pool=pool, task_points=task_points, headline=False)
    return _cell_rows(designs, cell, results, seed)


def run_headline_cell(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool=None,
                      task_points: Array | None = None) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """A headline cell: the rows of :func:`run_cell` (the same numbers) and the :data:`HEADLINE_METHOD` rows.

    The headline rows, one per design (translations, with the touch; rotations): the summary of
    :func:`run_cell`'s rows, the design's full-model bound (``rotation_bound_deg``,
    ``translation_bound_mm``; :func:`~handeye.experiments.noise.full_model_bound`, None where it
    does not apply) and ``rotation_rms_over_bound`` / ``translation_rms_over_bound``
    (``{"value", "ci"}``, the RMS's bootstrap 95 % interval [1]_ over the bound).  The study's
    intrinsics errors are those of the noise model in every trial (one calibration: a bias
    common to all trials), while the bound treats them as random, so RMS / bound can exceed 1
    where those errors matter.

    Parameters
    ----------
    cell, trials, seed, scene, pool, task_points
        As for :func:`run_cell`; the headline rows' bootstrap draws from ``[seed, 97]``, so the
        other rows' intervals are those of :func:`run_cell`.

    Returns
    -------
    rows : list of dict
        :func:`run_cell`'s rows.
    headline_rows : list of dict
        One row per design, as described above.
    """
    designs, results = _runs(cell, trials=trials, seed=seed, scene=scene, pool=pool, task_points=task_points, headline=True)
    return _cell_rows(designs, cell, results, seed), _headline_rows(designs, cell, results, seed)


def _cell_dict(cell: StudyCell) -> dict[str, Any]:
    return {**asdict(cell.noise), "move_scale": cell.move_scale, "board_distance_mm": cell.board_distance_mm, "n_images": cell.n_images}


def run_study(preset: str = "quick", *, seed: int = 0, workers: int = 2, progress: bool = True, trials: int | None = None) -> dict[str, Any]:
    """The whole study: one-factor sweeps around the nominal cell, the realistic cell, and the Table 1 emulation.

    The nominal and realistic cells also run :data:`HEADLINE_METHOD` against the full-model bound
    (:func:`run_headline_cell`; ``result["headline"]``); the sweeps do not (its cost per trial).

    A cell that several sweeps share (each factor's nominal level is the nominal cell) is run once:
    with common random numbers it would give the same numbers every time.  The result carries its
    provenance (:func:`provenance`); :func:`save_results` writes it, :func:`load_results` reads it.

    Parameters
    ----------
    preset : {"quick", "full"}
        The sweeps and the default trials per cell (:data:`PRESETS`).
    seed : int
        The seed of every trial (``[seed, k]``) and of the bootstrap.
    workers : int
        Processes (:func:`~handeye.experiments.trials.worker_pool`).
    progress : bool
        A progress bar over the cells on stderr.
    trials : int, optional
        Trials per cell (≥ 2, for the bootstrap), instead of the preset's.

    Returns
    -------
    dict
        ``{"preset", "trials", "seed", "methods", "nominal", "realistic_setting", "sweeps", "skipped",
        "realistic", "headline", "table1", "seconds", "cells_run", "provenance"}``: each sweep row is
        :func:`run_cell`'s row with its ``factor``, ``value`` and ``display_value``; a level whose
        board leaves the view is in ``skipped`` with the reason.
    """
    if preset not in PRESETS:
        raise ValueError(f"`preset`: expected one of {tuple(PRESETS)}, got {preset!r}")
    if trials is not None and (isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 2):
        raise ValueError(f"`trials`: expected a whole number ≥ 2 (bootstrap intervals need two), got {trials!r}")
    sweeps, n_trials = PRESETS[preset]
    n_trials = trials or n_trials
    scene = paper_scene(distortion=True)
    pts = held_out_points(scene)
    cells = [(f, v) for f, levels in sweeps.items() for v in levels]
    out: dict[str, Any] = {"preset": preset, "trials": n_trials, "seed": seed, "methods": dict(STUDY_METHODS),
                           "nominal": _cell_dict(NOMINAL_CELL), "realistic_setting": _cell_dict(REALISTIC_CELL),
                           "sweeps": [], "skipped": []}
    origin = provenance()  # the code as this run loaded it (in a shared tree HEAD may move while it runs)
    t0 = time.perf_counter()
    from ..core.console import progress_bar

    done: dict[StudyCell, list[dict[str, Any]]] = {}
    headline: dict[str, list[dict[str, Any]]] = {}
    with worker_pool(workers) as pool:
        for factor, value in progress_bar(cells, desc="study", unit="cell", enabled=progress):
            cell = NOMINAL_CELL.with_factor(factor, value)
            try:
                if cell not in done and cell == NOMINAL_CELL:
                    done[cell], headline["nominal"] = run_headline_cell(cell, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
                elif cell not in done:
                    done[cell] = run_cell(cell, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
            except BoardOutOfViewError as exc:
                out["skipped"].append({"factor": factor, "value": value, "display_value": display_value(factor, value), "reason": str(exc)})
                continue
            for r in done[cell]:
                out["sweeps"].append({"factor": factor, "value": value, "display_value": display_value(factor, value), **r})
        out["realistic"], headline["realistic"] = run_headline_cell(REALISTIC_CELL, trials=n_trials, seed=seed, scene=scene, pool=pool,
                                                                    task_points=pts)
        extra = "nominal" not in headline  # no sweep has a level at the nominal cell: run it for the headline rows
        if extra:
            _, headline["nominal"] = run_headline_cell(NOMINAL_CELL, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
    out["headline"] = {"method": HEADLINE_METHOD, "nominal": headline["nominal"], "realistic": headline["realistic"]}
    out["table1"] = table1_emulation(scene, REALISTIC, trials=n_trials, seed=seed)
    out["seconds"] = time.perf_counter() - t0
    out["cells_run"] = len(done) + 1 + extra
    out["provenance"] = origin
    return out


def table1_emulation(scene: Scene, noise: NoiseModel, *, trials: int, seed: int) -> dict[str, Any]:
    """What the paper's Table 1 check would print for the paper's design, next to the true error of X.

    The check: two more pure translations of the arm (as in Table 1, read back by the audit), camera
    motions A measured from fresh images, err = AX − XB with the estimated X; reported as the paper
    does, the largest |entry| of the rotation blocks and of the translation columns.  Also, per
    trial, the translation maximum over the rotation maximum (mm per unit entry), and the fractions
    of trials that print a translation as small as the paper's or a rotation entry as large.

    Parameters
    ----------
    scene : Scene
        The paper's scene (:func:`~handeye.world.scene.paper_scene`).
    noise : NoiseModel
        The error sources of every image and pose (the study uses :data:`~handeye.experiments.noise.REALISTIC`).
    trials : int
        Monte Carlo trials.
    seed : int
        The trials draw from ``default_rng([seed, 7])``, the bootstrap of the summaries from ``[seed, 98]``.

    Returns
    -------
    dict
        Summaries (:func:`~handeye.experiments.trials.summarise_errors`: median, RMS, p95 with
        bootstrap intervals [1]_) of the check's largest rotation entry and translation (mm), of the
        true rotation (deg) and translation (mm) error of X and of their ratio per trial; the two
        fractions; and ``paper_printed``, what Table 1 prints.
    """
    rng = np.random.default_rng([seed, 7])
    design = translation_design(scene, 3)
    T_gripper2base_0 = design.Ts_gripper2base[0]
    moves = table1_gripper_moves(load_paper())  # the arm's moves behind Table 1, read back by the audit
    # B = T_gripper0→gripper1, a gripper-frame pure translation; the gripper after it: T_gripper2base_0 · B⁻¹
    Ms_gripper = [transform_from(R=np.eye(3), t=d) for d in moves]
    check = replace(design, name="table1 check",
                    Ts_gripper2base=np.stack([T_gripper2base_0] + [T_gripper2base_0 @ invert_transform(M) for M in Ms_gripper]))
    rot_max, trans_max, true_rot, true_trans = [], [], [], []
    for _ in range(trials):
        m = random_measurements(design, noise, rng=rng)
        X = run_method("paper", design=design, measurements=m)
        e = x_error(estimate=X, truth=design.T_gripper2cam)
        true_rot.append(np.degrees(np.linalg.norm(e[:3])))
        true_trans.append(np.linalg.norm(e[3:]))
        mc = random_measurements(check, noise, rng=rng)
        errs = [ax_xb_residual(AX=camera_motion_from_extrinsics(T_target2cam_before=mc.Ts_target2cam[0], T_target2cam_after=T) @ X,
                               XB=X @ M_gripper) for T, M_gripper in zip(mc.Ts_target2cam[1:], Ms_gripper)]
        rot_max.append(max(float(np.abs(err[:3, :3]).max()) for err in errs))
        trans_max.append(max(float(np.abs(err[:3, 3]).max()) for err in errs))
    boot = np.random.default_rng([seed, 98])
    q = lambda x: summarise_errors(x, rng=boot)  # noqa: E731 - the one error summary (median, p95, RMS, intervals)
    printed = claimed_table1_maxima(load_paper())
    rot_max, trans_max = np.array(rot_max), np.array(trans_max)
    return {"setting": "realistic", "check_max_rotation_entry": q(rot_max), "check_max_translation_mm": q(trans_max),
            "true_rotation_error_deg": q(true_rot), "true_translation_error_mm": q(true_trans),
            # the column's size per unit of the rotation entry, trial by trial: ≈ the board distance (mm) if the
            # camera motion's rotation noise, acting over the board distance, makes the translation column
            "check_translation_per_rotation_entry_mm": q(trans_max / rot_max),
            "fraction_translation_at_most_printed": float(np.mean(trans_max <= printed["max_translation_mm"])),
            "fraction_rotation_at_least_printed": float(np.mean(rot_max >= printed["max_rotation_entry"])),
            "paper_printed": printed}


#: The names of this module and those it re-exports from :mod:`~handeye.experiments.study_cells` and
#: :mod:`~handeye.experiments.study_results` (the old paths of notebooks, docs and the command line).
__all__ = [
    "run_cell", "run_headline_cell", "run_study", "table1_emulation",
    "PAPER_BOARD_DISTANCE_MM", "StudyCell", "NOISE_FACTORS", "DESIGN_FACTORS", "NOMINAL_CELL", "REALISTIC_CELL", "STUDY_METHODS",
    "SWEEPS_FULL", "SWEEPS_QUICK", "PRESETS", "HEADLINE_METHOD", "HEADLINE_CELLS", "MOVE_SIGNS", "display_value", "cells_of",
    "scene_at_distance", "translation_design_in_view", "moves_from_design", "designs_for", "held_out_points", "task_error_mm",
    "provenance", "RESULTS_FORMAT", "committed_results_path", "COMMITTED_SEED", "COMMITTED_COMMAND", "results_text",
    "save_results", "load_results", "study_row", "AGREEMENT_QUANTITIES", "agreement", "format_study",
]
