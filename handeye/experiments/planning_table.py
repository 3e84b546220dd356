"""What accuracy is achievable, per design: the full-model bound against every estimator (issue 10's table).

:func:`achievable_table` (``python -m handeye achievable``): per noise cell (:data:`NOISE_CELLS`)
and per protocol of :func:`table_protocols` — the paper's, the best pure-translation protocols
with at most 3 and 4 images (:func:`best_translation_protocol` over :func:`translation_candidates`)
and rotation designs of :data:`ROTATION_VIEWS` views — the full-model Cramér–Rao bound [1]_ with
each source's share, against a Monte Carlo of every estimator that runs on the design, with
bootstrap 95 % intervals [2]_.  :func:`fewest_rotation_views` answers the inverse question from
the bound alone.  Reading the table (advice, display rows, the text) is
:mod:`handeye.experiments.planning_advice`; the prediction for one design is
:mod:`handeye.experiments.planning`, which re-exports every name of this module.

References
----------
.. [1] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical
   parameters," *Bulletin of the Calcutta Mathematical Society*, vol. 37, pp. 81–91, 1945;
   H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946.
.. [2] B. Efron, "Bootstrap methods: another look at the jackknife," *The Annals of Statistics*,
   vol. 7, no. 1, pp. 1–26, 1979.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from ..calibration.full_model import default_touches, full_model_crb, variance_shares
from ..calibration.names import SOLVERS
from ..calibration.uncertainty import XCovariance
from ..core.transforms import invert_transform
from ..core.validation import MethodRefused
from ..paper.data import PAPER_MOVES_MM
from ..world.camera import BoardOutOfViewError
from ..world.scene import Scene, paper_scene
from .designs import Design, rotation_design, run_method, supported_methods, translation_design
from .noise import NOMINAL, REALISTIC, NoiseModel, noise_with_touches, random_measurements
from .study_cells import held_out_points, task_error_mm
from .trials import errors_deg_mm, run_trials, summarise_errors, worker_pool


#: The noise cells of the achievable-accuracy table.
NOISE_CELLS = {"nominal": NOMINAL, "realistic": REALISTIC}
#: Sizes of the rotation designs of the table (3 and 4 match the translation protocols' budgets).
ROTATION_VIEWS = (3, 4, 6, 10)
#: The move scales (× the paper's moves, :data:`~handeye.paper.data.PAPER_MOVES_MM`) tried for the best translation protocol.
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
        """The number of views (images) of the design."""
        return len(self.design.Ts_gripper2base)


def design_with_optical_axis_move(design: Design, move_mm: float = OPTICAL_AXIS_MOVE_MM) -> Design:
    """`design` plus one more view after a move of `move_mm` along the camera's optical axis (towards the board).

    Parameters
    ----------
    design : Design
        The design to extend; its last view is the start of the move.
    move_mm : float
        Length of the move along the camera's z axis (base frame direction at the last view), mm.

    Returns
    -------
    Design
        `design` with n + 1 poses ``Ts_gripper2base``, the new one the last translated by the move.
    """
    T = design.Ts_gripper2base[-1].copy()
    T_cam2base = T @ invert_transform(design.T_gripper2cam)
    T[:3, 3] += move_mm * T_cam2base[:3, 2]
    return replace(design, Ts_gripper2base=np.concatenate([design.Ts_gripper2base, T[None]]))


def full_bound(protocol: Protocol, noise: NoiseModel) -> XCovariance:
    """The full-model Cramér–Rao bound of X for `protocol` under `noise` (every source at once).

    Parameters
    ----------
    protocol : Protocol
        The design and the touches averaged.
    noise : NoiseModel
        Every error source (the touch error that of one touch).

    Returns
    -------
    XCovariance
        :func:`~handeye.calibration.full_model.full_model_crb` of the protocol.
    """
    return full_model_crb(design=protocol.design, noise=noise, n_touches=protocol.n_touches)


def translation_candidates(scene: Scene, *, max_images: int = 4) -> list[Protocol]:
    """Pure-translation protocols with at most `max_images` images that keep the board in view.

    The paper's moves scaled by :data:`MOVE_SCALES`; with four images, a fourth view either
    continuing the paper's pattern in the board's plane or after :data:`OPTICAL_AXIS_MOVE_MM` along
    the optical axis; each with :data:`TOUCH_COUNTS` touches averaged.

    Parameters
    ----------
    scene : Scene
        The paper's scene (its arm pose A, board and camera).
    max_images : int
        At most this many images (≥ 3).

    Returns
    -------
    list of Protocol
        The candidates that keep the board in every view.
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
    paper's protocol's, so degrees and millimetres weigh alike.

    Parameters
    ----------
    scene : Scene
        The paper's scene.
    noise : NoiseModel
        Every error source.
    max_images : int
        At most this many images (≥ 3).

    Returns
    -------
    protocol : Protocol
        The candidate with the least score.
    candidates : list of dict
        Every candidate's label, images, touches, bound (deg, mm) and score: the evidence for the choice.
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

    Parameters
    ----------
    scene : Scene
        The paper's scene.
    noise : NoiseModel
        Every error source (it decides the best translation protocols).

    Returns
    -------
    protocols : list of Protocol
        The table's rows, in order.
    candidates : dict of str → list of dict
        The translation candidates' bounds, ``{"max 3 images": …, "max 4 images": …}``.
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
    with bootstrap 95 % intervals [2]_.  The Monte Carlo draws every source the bound models, the
    intrinsics errors too (per trial, with the σ the noise model's errors mean: the user's
    calibration error is unknown to them), so bound and Monte Carlo describe the same experiment.
    ``best_opencv`` is the OpenCV solver with the lowest RMS rotation error among those that never
    failed (chosen on the same trials, so slightly optimistic).

    Parameters
    ----------
    noise_cells : dict of str → NoiseModel, optional
        The noise cells, by name (default :data:`NOISE_CELLS`).
    trials : int
        Monte Carlo trials per row and cell (≥ 2, for the bootstrap); trial k of row r in cell c
        is seeded ``[seed, c, r, k]``.
    seed : int
        The seed of every trial and (``[seed, 99]``) of the bootstrap.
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
            noise_p = noise_with_touches(noise, p.n_touches) if p.n_touches else noise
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


def fewest_rotation_views(scene: Scene, noise: NoiseModel, *, rotation_deg: float, translation_mm: float | None = None,
                          max_views: int = 12) -> int | None:
    """The fewest views of :func:`~handeye.experiments.designs.rotation_design` whose full-model bound meets an accuracy budget.

    Parameters
    ----------
    scene : Scene
        The scene the rotation designs are built in.
    noise : NoiseModel
        Every error source.
    rotation_deg : float
        Largest acceptable RMS rotation error of X (the bound's √tr Σ_θ), degrees.
    translation_mm : float, optional
        Largest acceptable RMS translation error of X, mm (no limit if None).
    max_views : int
        Views tried, from 3 up.

    Returns
    -------
    int or None
        The number of views; None if even `max_views` views do not meet the budget.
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
