"""Plan a protocol before any image is taken: predicted accuracy, and what accuracy is achievable.

:func:`predict_accuracy` linearises every error source of the full measurement model — the model
of :mod:`handeye.calibration.full_model` and its bound — through the whole chain
(:func:`handeye.experiments.noise.measurements_from_errors`) *and the chosen estimator*: corner
noise (per coordinate), the touch (per axis), the arm's position repeatability and orientation
jitter at each view, and the intrinsics given to the estimators (fx, fy, cx, cy, k1, independent,
each with the σ the noise model's error means, :meth:`~handeye.experiments.noise.NoiseModel.intrinsics_sigma`).
``Σ_X = Σ_k σ_k² g_k g_kᵀ`` with ``g_k = ∂(δθ, δt)/∂n_k`` by finite differences, so the prediction
holds for any estimator, efficient or not, as long as the errors are small enough to be linear
(:func:`monte_carlo` draws the same errors instead; notebook 09 compares them).  The prediction
also carries the full-model Cramér–Rao bound of the design (what the best estimator could reach).

:func:`achievable_table` is the table of issue 10: per design and noise cell, the full-model bound
with each source's share, against a Monte Carlo of every estimator that runs on the design
(``python -m handeye achievable``); :func:`advice_by_goal` reads it per image budget and goal.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from ..calibration.full_model import INTRINSICS, default_touches, full_model_crb, variance_shares
from ..calibration.names import SOLVERS
from ..calibration.uncertainty import XCovariance
from ..core.console import fit_width
from ..core.metrics import x_error
from ..core.transforms import invert_transform
from ..core.validation import Array, MethodRefused
from ..paper.data import PAPER_MOVES_MM
from ..world.camera import BoardOutOfViewError
from ..world.scene import Scene, paper_scene
from .designs import Design, rotation_design, run_method, supported_methods, translation_design
from .noise import NOMINAL, REALISTIC, MeasurementErrors, NoiseModel, measurements_from_errors, random_errors, random_measurements
from .study import held_out_points, task_error_mm
from .trials import errors_deg_mm, run_trials, summarise_errors, worker_pool


@dataclass(frozen=True)
class Prediction:
    """Predicted RMS errors of X, each noise source's share of the variance, the bias and the full-model bound.

    Attributes
    ----------
    rotation_rms_deg, translation_rms_mm : float
        Predicted RMS error of X's rotation (deg) and translation (mm): √(variance + bias²).
    rotation_share, translation_share : dict of str → float
        Each source's share of the predicted variance (keys of :data:`SOURCES`), summing to 1.
    rotation_bias_deg, translation_bias_mm : float
        The estimator's error on exact data (0 for a consistent estimator).
    rotation_bound_deg, translation_bound_mm : float or None
        The design's full-model Cramér–Rao bound
        (:func:`~handeye.calibration.full_model.full_model_crb`); None where it does not apply (no
        corner noise).
    """

    rotation_rms_deg: float
    translation_rms_mm: float
    rotation_share: dict[str, float]
    translation_share: dict[str, float]
    rotation_bias_deg: float = 0.0
    translation_bias_mm: float = 0.0
    rotation_bound_deg: float | None = None
    translation_bound_mm: float | None = None


def x_from_errors(design: Design, estimator: str, errors: MeasurementErrors, noise: NoiseModel) -> Array:
    """X (``T_gripper2cam``) that `estimator` returns from `design`'s measurements under `errors`."""
    return run_method(estimator, design=design, measurements=measurements_from_errors(design, errors, noise=noise))


def _with_touches(noise: NoiseModel, n_touches: int) -> NoiseModel:
    if isinstance(n_touches, bool) or not isinstance(n_touches, (int, np.integer)) or n_touches < 1:
        raise ValueError(f"`n_touches`: expected a whole number ≥ 1, got {n_touches!r}")
    return replace(noise, touch_sigma_mm=noise.touch_sigma_mm / np.sqrt(n_touches))


#: The sources: (label, field of MeasurementErrors, finite-difference step).  Their σ come from :func:`source_sigmas`.
SOURCES = (("pixel", "corners_px", 1e-3), ("touch", "touch_mm", 1e-3), ("repeatability", "position_mm", 1e-3),
           ("jitter", "rotation_rad", 1e-6), ("intrinsics", "intrinsics", None))
#: Finite-difference steps of the intrinsics (fx, fy, cx, cy in px; k1).
INTRINSICS_STEPS = (1e-3, 1e-3, 1e-3, 1e-3, 1e-6)


def source_sigmas(design: Design, noise: NoiseModel) -> dict[str, Array]:
    """The σ of every scalar error of each source, shaped like its field of :class:`MeasurementErrors`."""
    zero = MeasurementErrors.zeros(design)
    return {"pixel": np.full(zero.corners_px.shape, noise.pixel_sigma_px), "touch": np.full(3, noise.touch_sigma_mm),
            "repeatability": np.full(zero.position_mm.shape, noise.repeatability_sigma_mm),
            "jitter": np.full(zero.rotation_rad.shape, noise.jitter_sigma_rad), "intrinsics": noise.intrinsics_sigma(design.camera)}


def predict_accuracy(*, design: Design, estimator: str, noise: NoiseModel, n_touches: int = 1) -> Prediction:
    """Predicted RMS rotation (deg) and translation (mm) error of X for a planned design and estimator.

    The linear propagation of every source of the full model through the chain and `estimator`
    (module docstring), with the design's full-model bound beside it.

    Parameters
    ----------
    design : Design
        The planned poses, camera, board and (nominal) truth, e.g. from
        :func:`handeye.experiments.designs.translation_design` or ``rotation_design``.
    estimator : str
        Any method of :data:`handeye.calibration.names.METHODS` that can run on the design.
    noise : NoiseModel
        The error sources; the intrinsics errors are read as σ (independent per parameter).
    n_touches : int
        Touches averaged (the touch error's std divides by √n); used by the translation methods
        and by ``ba_full`` when the data carry a touch.
    """
    noise = _with_touches(noise, n_touches)
    zero = replace(MeasurementErrors.zeros(design), intrinsics=np.zeros(len(INTRINSICS)))
    X0 = x_from_errors(design, estimator, zero, noise)
    bias = x_error(estimate=X0, truth=design.T_gripper2cam)
    sigmas = source_sigmas(design, noise)
    cov = {}
    for label, key, h in SOURCES:
        c = np.zeros((6, 6))
        for idx in np.ndindex(getattr(zero, key).shape):
            sigma = sigmas[label][idx]
            if sigma <= 0:
                continue
            step = INTRINSICS_STEPS[idx[0]] if h is None else h
            arrays = {k: np.array(getattr(zero, k), copy=True) for k in ("position_mm", "rotation_rad", "corners_px", "touch_mm", "intrinsics")}
            arrays[key][idx] = step
            g = x_error(estimate=x_from_errors(design, estimator, MeasurementErrors(**arrays), noise), truth=X0) / step
            c += sigma**2 * np.outer(g, g)
        cov[label] = c
    total = sum(cov.values())
    rot_var, trans_var = np.trace(total[:3, :3]), np.trace(total[3:, 3:])
    share = lambda blk, var: {k: (float(np.trace(v[blk, blk]) / var) if var > 0 else 0.0) for k, v in cov.items()}  # noqa: E731
    b_rot, b_trans = float(np.linalg.norm(bias[:3])), float(np.linalg.norm(bias[3:]))
    # the touches are already averaged into `noise`: one touch of that σ for pure translations, none for rotation designs
    bound = full_model_crb(design=design, noise=noise, n_touches=default_touches(design.Ts_gripper2base)) if noise.pixel_sigma_px > 0 else None
    return Prediction(rotation_rms_deg=float(np.degrees(np.sqrt(rot_var + b_rot**2))), translation_rms_mm=float(np.sqrt(trans_var + b_trans**2)),
                      rotation_share=share(slice(0, 3), rot_var), translation_share=share(slice(3, 6), trans_var),
                      rotation_bias_deg=float(np.degrees(b_rot)), translation_bias_mm=b_trans,
                      rotation_bound_deg=None if bound is None else bound.rotation_std_deg,
                      translation_bound_mm=None if bound is None else bound.translation_std_mm)


def design_with_optical_axis_move(design: Design, move_mm: float = 40.0) -> Design:
    """`design` plus one more view after a move of `move_mm` along the camera's optical axis (towards the board)."""
    T = design.Ts_gripper2base[-1].copy()
    T_cam2base = T @ invert_transform(design.T_gripper2cam)
    T[:3, 3] += move_mm * T_cam2base[:3, 2]
    return replace(design, Ts_gripper2base=np.concatenate([design.Ts_gripper2base, T[None]]))


def monte_carlo(*, design: Design, estimator: str, noise: NoiseModel, n_touches: int = 1, trials: int,
                rng: np.random.Generator) -> tuple[float, float]:
    """RMS rotation (deg) and translation (mm) error of X over `trials` random draws of `noise`.

    The check of :func:`predict_accuracy`: the same chain, with the errors drawn instead of linearised
    (the intrinsics errors too, per trial, with the σ the noise model's errors mean).
    """
    noise = _with_touches(noise, n_touches)
    rot, trans = [], []
    for _ in range(trials):
        errors = random_errors(design, noise, rng=rng, intrinsics="random")
        e = x_error(estimate=x_from_errors(design, estimator, errors, noise), truth=design.T_gripper2cam)
        rot.append(np.linalg.norm(e[:3]))
        trans.append(np.linalg.norm(e[3:]))
    return float(np.degrees(np.sqrt(np.mean(np.square(rot))))), float(np.sqrt(np.mean(np.square(trans))))


def evaluate_protocols(candidates: list[tuple[str, Design, str, int]], *, noise: NoiseModel, trials: int, seed: int) -> list[dict]:
    """Predicted and Monte Carlo accuracy of candidate protocols, with the full-model bound, one row each.

    Parameters
    ----------
    candidates : list of (label, design, estimator, n_touches)
    noise : NoiseModel
    trials : int
        Monte Carlo trials per candidate (seeded ``[seed, k]`` for candidate k).
    """
    rows = []
    for k, (label, design, estimator, touches) in enumerate(candidates):
        p = predict_accuracy(design=design, estimator=estimator, noise=noise, n_touches=touches)
        mc_rot, mc_trans = monte_carlo(design=design, estimator=estimator, noise=noise, n_touches=touches, trials=trials,
                                       rng=np.random.default_rng([seed, k]))
        rows.append({"protocol": label, "images": len(design.Ts_gripper2base), "predicted rotation (deg)": p.rotation_rms_deg,
                     "Monte Carlo (deg)": mc_rot, "bound (deg)": p.rotation_bound_deg, "predicted translation (mm)": p.translation_rms_mm,
                     "Monte Carlo (mm)": mc_trans, "bound (mm)": p.translation_bound_mm,
                     "largest source": max(p.rotation_share, key=p.rotation_share.get)})
    return rows


# ---------------------------------------------------------------------------------------------
# What accuracy is achievable, per design: the full-model bound against the estimators.

#: The noise cells of the achievable-accuracy table.
NOISE_CELLS = {"nominal": NOMINAL, "realistic": REALISTIC}
#: Sizes of the rotation designs of the table (3 and 4 match the translation protocols' budgets).
ROTATION_VIEWS = (3, 4, 6, 10)
#: The move scales (× the paper's 37 and 55 mm) tried for the best translation protocol.
MOVE_SCALES = (1.0, 2.0, 3.0, 3.5)
#: Touches averaged, tried for the best translation protocol.
TOUCH_COUNTS = (1, 4)
#: The move along the optical axis of the four-image translation candidates, mm.
OPTICAL_AXIS_MOVE_MM = 40.0
#: Methods run on each kind of design (those a design cannot run are listed with the reason).
TABLE_METHODS = {"translations": ("paper", "centroid", "ba_full") + SOLVERS, "rotations": SOLVERS + ("ba_reprojection", "ba_full")}


@dataclass(frozen=True)
class Protocol:
    """A planned protocol: a design (poses, camera, board, truth) and the touches of the board origin averaged.

    `n_touches` None takes the design's own: 1 for pure translations (the paper's), 0 for rotation
    designs (:func:`~handeye.calibration.full_model.default_touches`).
    """

    label: str
    design: Design
    n_touches: int | None = None

    def __post_init__(self) -> None:
        if self.n_touches is None:
            object.__setattr__(self, "n_touches", default_touches(self.design.Ts_gripper2base))

    @property
    def kind(self) -> str:
        """``translations`` (pure translations and a touch) or ``rotations``."""
        return "translations" if self.design.name == "translations" else "rotations"

    @property
    def images(self) -> int:
        return len(self.design.Ts_gripper2base)


def full_bound(protocol: Protocol, noise: NoiseModel) -> XCovariance:
    """The full-model Cramér–Rao bound of X for `protocol` under `noise` (every source at once)."""
    return full_model_crb(design=protocol.design, noise=noise, n_touches=protocol.n_touches)


def translation_candidates(scene: Scene, *, max_images: int = 4) -> list[Protocol]:
    """Pure-translation protocols with at most `max_images` images that keep the board in view.

    The paper's moves scaled by :data:`MOVE_SCALES`; with four images, a fourth view either
    continuing the paper's pattern in the board's plane or after :data:`OPTICAL_AXIS_MOVE_MM` along
    the optical axis; each with :data:`TOUCH_COUNTS` touches averaged.
    """
    if isinstance(max_images, bool) or not isinstance(max_images, (int, np.integer)) or max_images < 3:
        raise ValueError(f"`max_images`: expected a whole number ≥ 3 (two moves), got {max_images!r}")
    out = []
    for s in MOVE_SCALES:
        moves = tuple(m * s for m in PAPER_MOVES_MM)
        three = translation_design(scene, 3, move_mm=moves)
        variants = [(f"moves × {s:g}", three)]
        if max_images >= 4:
            variants += [(f"moves × {s:g} + 4th view in plane", translation_design(scene, 4, move_mm=moves)),
                         (f"moves × {s:g} + optical-axis move", design_with_optical_axis_move(three, OPTICAL_AXIS_MOVE_MM))]
        for label, d in variants:
            try:
                d.check_in_view()
            except BoardOutOfViewError:
                continue
            out += [Protocol(label + ("" if k == 1 else f", {k} touches"), d, k) for k in TOUCH_COUNTS]
    return out


def best_translation_protocol(scene: Scene, noise: NoiseModel, *, max_images: int = 4) -> tuple[Protocol, list[dict[str, Any]]]:
    """The translation protocol of :func:`translation_candidates` with the smallest full-model bound.

    "Smallest" is the least ``(σ_θ / σ_θ,paper)² + (σ_t / σ_t,paper)²``: each bound relative to the
    paper's protocol's, so degrees and millimetres weigh alike.  Returns the protocol and every
    candidate's bound (the evidence for the choice).
    """
    paper = full_bound(Protocol("paper", translation_design(scene, 3)), noise)
    rows = []
    for p in translation_candidates(scene, max_images=max_images):
        b = full_bound(p, noise)
        score = (b.rotation_std_deg / paper.rotation_std_deg) ** 2 + (b.translation_std_mm / paper.translation_std_mm) ** 2
        rows.append({"protocol": p.label, "images": p.images, "touches": p.n_touches, "bound_rotation_deg": b.rotation_std_deg,
                     "bound_translation_mm": b.translation_std_mm, "score": float(score), "_protocol": p})
    best = min(rows, key=lambda r: r["score"])
    return best["_protocol"], [{k: v for k, v in r.items() if k != "_protocol"} for r in rows]


def table_protocols(scene: Scene, noise: NoiseModel) -> tuple[list[Protocol], dict[str, list[dict[str, Any]]]]:
    """The rows of the achievable-accuracy table for one noise cell, and the translation candidates' bounds.

    The paper's protocol; the best translation protocol with ≤ 3 and with ≤ 4 images
    (:func:`best_translation_protocol`); rotation designs with :data:`ROTATION_VIEWS` views.
    """
    best3, cand3 = best_translation_protocol(scene, noise, max_images=3)
    best4, cand4 = best_translation_protocol(scene, noise, max_images=4)
    rows = [Protocol("the paper's protocol", translation_design(scene, 3)),
            replace(best3, label=f"best translations ≤ 3: {best3.label}"),
            replace(best4, label=f"best translations ≤ 4: {best4.label}")]
    rows += [Protocol(f"rotations, {n} views", rotation_design(scene, n)) for n in ROTATION_VIEWS]
    return rows, {"max 3 images": cand3, "max 4 images": cand4}


def _table_trial(job: tuple) -> dict[str, tuple[float, float, float]]:
    """One trial of one row in one noise cell: (rotation deg, translation mm, task mm) of each method."""
    design, noise, methods, seed_key, points = job
    rng = np.random.default_rng(seed_key)
    m = random_measurements(design, noise, rng=rng, intrinsics="random")
    out = {}
    for name in methods:
        out[name] = (np.nan, np.nan, np.nan)
        if m.Ts_target2cam is None:
            continue
        try:
            X = run_method(name, design=design, measurements=m)
        except (MethodRefused, np.linalg.LinAlgError):  # declined, or a singular system on this draw; anything else is a defect
            continue
        rot, trans = errors_deg_mm(X, design.T_gripper2cam)
        out[name] = (rot, trans, task_error_mm(X, design.T_gripper2cam, points) if np.isfinite(rot) else np.nan)
    return out


def achievable_table(*, noise_cells: dict[str, NoiseModel] | None = None, trials: int = 100, seed: int = 0, workers: int = 2,
                     progress: bool = False) -> dict[str, Any]:
    """What accuracy of X each design allows, and how close each estimator gets: ``python -m handeye achievable``.

    For every noise cell (default :data:`NOISE_CELLS`: ``NOMINAL`` and ``REALISTIC``) and every row
    of :func:`table_protocols`: the full-model Cramér–Rao bound (:func:`full_model_crb`) with each
    noise source's share of its variance (:func:`variance_shares`), and a Monte Carlo of every
    method that can run on the design (:data:`TABLE_METHODS`; common random numbers within a
    row) — RMS rotation, translation and task error (:func:`~handeye.experiments.study.task_error_mm`)
    with bootstrap 95 % intervals.  The Monte Carlo draws every source the bound models, the
    intrinsics errors too (per trial, with the σ the noise model's errors mean: the user's
    calibration error is unknown to them), so bound and Monte Carlo describe the same experiment.
    ``best_opencv`` is the OpenCV solver with the lowest RMS rotation error among those that never
    failed (chosen on the same trials, so slightly optimistic).

    Parameters
    ----------
    noise_cells : dict of str → NoiseModel, optional
    trials : int
        Monte Carlo trials per row and cell (≥ 2, for the bootstrap); trial k of row r in cell c
        is seeded ``[seed, c, r, k]``.
    seed : int
    workers : int
        Processes.
    progress : bool
        A progress bar on stderr.

    Returns
    -------
    dict
        ``{"settings", "cells": {name: {"noise", "rows", "translation_candidates"}}, "seconds"}``; each row
        ``{"protocol", "kind", "images", "touches", "bound", "shares", "methods", "not_applicable", "best_opencv"}``.
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 2:
        raise ValueError(f"`trials`: expected a whole number ≥ 2 (bootstrap intervals need two), got {trials!r}")
    cells = NOISE_CELLS if noise_cells is None else noise_cells
    if not isinstance(cells, dict) or not cells or not all(isinstance(v, NoiseModel) for v in cells.values()):
        raise ValueError(f"`noise_cells`: expected a non-empty dict of name → NoiseModel, got {noise_cells!r}")
    t0 = time.perf_counter()
    scene = paper_scene(distortion=True)
    points = held_out_points(scene)
    plan, jobs = [], []
    for c, (cell, noise) in enumerate(cells.items()):
        protocols, candidates = table_protocols(scene, noise)
        for r, p in enumerate(protocols):
            sup = supported_methods(p.design)
            methods = [m for m in TABLE_METHODS[p.kind] if sup.get(m, (True, ""))[0]]
            skipped = {m: sup[m][1] for m in TABLE_METHODS[p.kind] if not sup.get(m, (True, ""))[0]}
            if p.kind == "rotations":
                skipped["paper"] = "needs pure translations of the arm and a touch of the board origin"
            noise_p = _with_touches(noise, p.n_touches) if p.n_touches else noise
            plan.append((cell, r, p, methods, skipped, candidates))
            jobs += [(p.design, noise_p, methods, [seed, c, r, k], points) for k in range(trials)]
    with worker_pool(workers) as pool:
        results = run_trials(_table_trial, jobs, pool=pool, progress=progress, desc="achievable")
    boot = np.random.default_rng([seed, 99])
    out: dict[str, Any] = {"settings": {"trials": trials, "seed": seed}, "cells": {}}
    for i, (cell, r, p, methods, skipped, candidates) in enumerate(plan):
        noise = cells[cell]
        entry = out["cells"].setdefault(cell, {"noise": {k: float(v) for k, v in asdict(noise).items()}, "rows": [],
                                                 "translation_candidates": candidates})
        res = results[i * trials:(i + 1) * trials]
        bound = full_bound(p, noise)
        shares = variance_shares(design=p.design, noise=noise, n_touches=p.n_touches)
        summary = {}
        for m in methods:
            arr = np.array([x[m] for x in res], dtype=float)
            summary[m] = {"rotation_deg": summarise_errors(arr[:, 0], rng=boot), "translation_mm": summarise_errors(arr[:, 1], rng=boot),
                          "task_mm": summarise_errors(arr[:, 2], rng=boot), "failures": int(np.sum(~np.isfinite(arr[:, 0])))}
        opencv = [m for m in methods if m in SOLVERS and summary[m]["failures"] == 0]
        entry["rows"].append({"protocol": p.label, "kind": p.kind, "images": p.images, "touches": p.n_touches,
                              "bound": {"rotation_deg": bound.rotation_std_deg, "translation_mm": bound.translation_std_mm},
                              "shares": {k: {"rotation": float(v[0]), "translation": float(v[1])} for k, v in shares.items()},
                              "methods": summary, "not_applicable": skipped,
                              "best_opencv": min(opencv, key=lambda m: summary[m]["rotation_deg"]["rms"]) if opencv else None})
    out["seconds"] = time.perf_counter() - t0
    return out


def format_achievable(result: dict[str, Any]) -> str:
    """Plain-text achievable-accuracy table: per cell, the bound and each estimator's RMS (deg / mm).

    Each protocol's name has a line of its own and its numbers the line below, so that the table fits
    :data:`~handeye.core.console.WIDTH` columns without cutting a name; the sentences above it wrap.
    """
    s = result["settings"]
    lines = [f"handeye achievable — {s['trials']} trials per row, seed {s['seed']}; X is the paper's X (gripper → camera)",
             "RMS rotation error (deg) / RMS translation error (mm); bound: the full-model Cramér–Rao bound",
             "(every noise source); best OpenCV: the lowest RMS rotation of OpenCV's seven solvers;",
             "— : the method does not apply to the design", ""]
    fmt = lambda m: "—" if m is None or m["rotation_deg"]["rms"] is None else f"{m['rotation_deg']['rms']:.3f} / {m['translation_mm']['rms']:.2f}"  # noqa: E731
    for cell, entry in result["cells"].items():
        lines += [f"{cell} noise:", "  protocol (its numbers on the line below)",
                  f"  {'images':>6s} {'bound':>15s} {'ba_full':>15s} {'best OpenCV':>24s} {'paper':>15s}  largest share"]
        for row in entry["rows"]:
            ms = row["methods"]
            b = row["bound"]
            best = row["best_opencv"]
            cv = "—" if best is None else f"{best} {fmt(ms[best])}"
            top = max(row["shares"], key=lambda k: row["shares"][k]["rotation"])
            lines += [f"  {row['protocol']}",
                      f"  {row['images']:6d} {b['rotation_deg']:6.3f} / {b['translation_mm']:6.2f} {fmt(ms.get('ba_full')):>15s} "
                      f"{cv:>24s} {fmt(ms.get('paper')):>15s}  {top} {100 * row['shares'][top]['rotation']:.0f} %"]
        lines.append("")
    lines.append(f"computed in {result['seconds']:.0f} s")
    return fit_width("\n".join(lines))


#: The goals of the advice: the quantity of a result compared (a key of a method's summary).
GOALS = {"rotation of X": "rotation_deg", "translation of X": "translation_mm", "task near the board": "task_mm"}


def advice_by_goal(cell: dict[str, Any]) -> list[dict[str, Any]]:
    """The best protocol and estimator per image budget and goal, from one cell of :func:`achievable_table`.

    For every budget (the image counts of the cell's rows) and every goal of :data:`GOALS`: among the
    rows with at most that many images and every method that ran on them, the lowest Monte Carlo RMS —
    overall, among pure-translation protocols and among rotation designs — with its bootstrap
    interval, and ``ratio``: the best translation protocol's RMS over the best rotation design's.
    """
    options = [(row, name, summ) for row in cell["rows"] for name, summ in row["methods"].items()]
    out = []
    for budget in sorted({row["images"] for row in cell["rows"]}):
        for goal, key in GOALS.items():
            t, r = (_best_option(options, budget=budget, key=key, kind=k) for k in ("translations", "rotations"))
            out.append({"budget": budget, "goal": goal, "best": _best_option(options, budget=budget, key=key, kind=None),
                        "best_translations": t, "best_rotations": r, "ratio": (t["rms"] / r["rms"]) if (t and r) else None})
    return out


def _best_option(options: list[tuple], *, budget: int, key: str, kind: str | None) -> dict[str, Any] | None:
    """The (row, method) of `options` with the lowest RMS of `key` within `budget` images (and of `kind`, if given)."""
    cands = [(row, name, s[key]) for row, name, s in options
             if row["images"] <= budget and (kind is None or row["kind"] == kind) and s[key]["rms"] is not None]
    if not cands:
        return None
    row, name, stat = min(cands, key=lambda c: c[2]["rms"])
    return {"protocol": row["protocol"], "method": name, "images": row["images"], "rms": stat["rms"], "rms_ci": stat["rms_ci"]}


def fewest_rotation_views(scene: Scene, noise: NoiseModel, *, rotation_deg: float, translation_mm: float | None = None,
                          max_views: int = 12) -> int | None:
    """The fewest views of :func:`~handeye.experiments.designs.rotation_design` whose full-model bound meets an accuracy budget.

    Parameters
    ----------
    scene : Scene
    noise : NoiseModel
    rotation_deg : float
        Largest acceptable RMS rotation error of X (the bound's √tr Σ_θ), degrees.
    translation_mm : float, optional
        Largest acceptable RMS translation error of X, mm (no limit if None).
    max_views : int
        Views tried, from 3 up.

    Returns
    -------
    int or None
        None if even `max_views` views do not meet the budget.
    """
    if not (isinstance(rotation_deg, (int, float, np.floating)) and rotation_deg > 0):
        raise ValueError(f"`rotation_deg`: expected an accuracy > 0 in degrees, got {rotation_deg!r}")
    if translation_mm is not None and not (isinstance(translation_mm, (int, float, np.floating)) and translation_mm > 0):
        raise ValueError(f"`translation_mm`: expected an accuracy > 0 in mm or None, got {translation_mm!r}")
    if isinstance(max_views, bool) or not isinstance(max_views, (int, np.integer)) or max_views < 3:
        raise ValueError(f"`max_views`: expected a whole number ≥ 3 (a rotation design needs three views), got {max_views!r}")
    for n in range(3, max_views + 1):
        b = full_model_crb(design=rotation_design(scene, n), noise=noise)
        if b.rotation_std_deg <= rotation_deg and (translation_mm is None or b.translation_std_mm <= translation_mm):
            return n
    return None


def _rms_ci(stat: dict[str, Any]) -> str:
    """``rms [low, high]`` of a :func:`~handeye.experiments.trials.summarise_errors` summary, 3 significant figures."""
    if stat["rms"] is None:
        return "—"
    lo, hi = stat["rms_ci"] if stat["rms_ci"] else (np.nan, np.nan)
    return f"{stat['rms']:.3g} [{lo:.3g}, {hi:.3g}]"


def table_rows(result: dict[str, Any], cell: str, *, quantity: str = "rotation_deg") -> list[dict[str, Any]]:
    """One cell of :func:`achievable_table` as display rows: the bound, then each estimator's RMS [95 % interval].

    `quantity` is ``rotation_deg``, ``translation_mm`` or ``task_mm`` (the bound is shown for the first two).
    Columns: protocol, images, bound, ba_full, ba_full / bound, best OpenCV (name and RMS), paper, centroid.
    """
    if quantity not in GOALS.values():
        raise ValueError(f"`quantity`: expected one of {', '.join(GOALS.values())}, got {quantity!r}")
    out = []
    for row in result["cells"][cell]["rows"]:
        ms = row["methods"]
        bound = row["bound"].get(quantity)
        best = row["best_opencv"]
        full = ms["ba_full"][quantity]
        out.append({"protocol": row["protocol"], "images": row["images"], "bound": "—" if bound is None else f"{bound:.3g}",
                    "ba_full": _rms_ci(full),
                    "ba_full / bound": "—" if bound is None or full["rms"] is None else f"{full['rms'] / bound:.2f}",
                    "best OpenCV": "—" if best is None else f"{best} {_rms_ci(ms[best][quantity])}",
                    "paper": _rms_ci(ms["paper"][quantity]) if "paper" in ms else "—",
                    "centroid": _rms_ci(ms["centroid"][quantity]) if "centroid" in ms else "—"})
    return out


def share_rows(result: dict[str, Any], cell: str) -> list[dict[str, Any]]:
    """Each row's variance shares of the full-model bound, in % (rotation / translation), one column per source."""
    return [{"protocol": row["protocol"], **{src: f"{100 * v['rotation']:.0f} / {100 * v['translation']:.0f}" for src, v in row["shares"].items()}}
            for row in result["cells"][cell]["rows"]]


def advice_rows(result: dict[str, Any], cell: str) -> list[dict[str, Any]]:
    """:func:`advice_by_goal` of one cell as display rows: per budget and goal, the best of each kind, ``rms [95 % interval]``."""
    def fmt(o: dict[str, Any] | None) -> str:
        if o is None:
            return "—"
        lo, hi = o["rms_ci"]
        return f"{o['protocol'].split(':')[0]}, {o['method']}: {o['rms']:.3g} [{lo:.3g}, {hi:.3g}]"

    return [{"budget": a["budget"], "goal": a["goal"], "best translation-only": fmt(a["best_translations"]),
             "best rotation design": fmt(a["best_rotations"]), "ratio": None if a["ratio"] is None else round(a["ratio"], 2)}
            for a in advice_by_goal(result["cells"][cell])]


def efficiency_range(result: dict[str, Any], cell: str, method: str = "ba_full") -> dict[str, tuple[float, float]]:
    """The smallest and largest ``RMS / bound`` of `method` over the rows of one cell: ``{"rotation": …, "translation": …}``."""
    out = {}
    for q, key in (("rotation", "rotation_deg"), ("translation", "translation_mm")):
        r = [row["methods"][method][key]["rms"] / row["bound"][key] for row in result["cells"][cell]["rows"] if method in row["methods"]]
        out[q] = (float(min(r)), float(max(r)))
    return out


def bound_coverage(result: dict[str, Any], cell: str, method: str = "ba_full") -> list[dict[str, Any]]:
    """Where the bootstrap 95 % interval of `method`'s RMS misses the full-model bound, in one cell (rotation and translation).

    One entry per miss: protocol, quantity, the interval and the bound.  An efficient estimator misses
    it in about 5 % of the intervals by chance (each is a 95 % interval).
    """
    out = []
    for row in result["cells"][cell]["rows"]:
        for key in ("rotation_deg", "translation_mm"):
            lo, hi = row["methods"][method][key]["rms_ci"]
            b = row["bound"][key]
            if not lo <= b <= hi:
                out.append({"protocol": row["protocol"], "quantity": key, "interval": (lo, hi), "bound": b})
    return out


def translations_against_rotations(result: dict[str, Any], cell: str, *, views: int = 6) -> dict[str, float]:
    """How far the translation protocols stay behind the `views`-view rotation design in one cell (factors > 1: worse).

    ``bound_rotation`` / ``bound_translation``: the best ≤ 4-image translation protocol's bound over the
    rotation design's; ``paper_rotation`` / ``paper_translation``: the paper's method on the paper's
    protocol over ``ba_full`` on the rotation design (Monte Carlo RMS); ``paper_ba_full_*``: ``ba_full`` on
    the paper's protocol over the same.
    """
    rows = result["cells"][cell]["rows"]
    paper = rows[0]
    t4 = next(r for r in rows if r["protocol"].startswith("best translations ≤ 4"))
    rot = next((r for r in rows if r["kind"] == "rotations" and r["images"] == views), None)
    if rot is None:
        raise ValueError(f"`views`: expected one of the table's rotation designs {ROTATION_VIEWS}, got {views!r}")
    mc = lambda r, m, k: r["methods"][m][k]["rms"]  # noqa: E731
    return {"bound_rotation": t4["bound"]["rotation_deg"] / rot["bound"]["rotation_deg"],
            "bound_translation": t4["bound"]["translation_mm"] / rot["bound"]["translation_mm"],
            "paper_rotation": mc(paper, "paper", "rotation_deg") / mc(rot, "ba_full", "rotation_deg"),
            "paper_translation": mc(paper, "paper", "translation_mm") / mc(rot, "ba_full", "translation_mm"),
            "paper_ba_full_rotation": mc(paper, "ba_full", "rotation_deg") / mc(rot, "ba_full", "rotation_deg"),
            "paper_ba_full_translation": mc(paper, "ba_full", "translation_mm") / mc(rot, "ba_full", "translation_mm"),
            "best_translations": t4["protocol"], "bound_best_translations": (t4["bound"]["rotation_deg"], t4["bound"]["translation_mm"]),
            "bound_rotations": (rot["bound"]["rotation_deg"], rot["bound"]["translation_mm"])}
