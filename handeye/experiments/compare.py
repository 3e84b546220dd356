"""``python -m handeye compare``: every method on common simulated data, against the Cramér–Rao bound.

Two designs with the same image budget, both in the paper's scene
(:func:`handeye.world.scene.paper_scene`), from :mod:`handeye.experiments.designs`: the paper's
``translations`` (plus the touch of the board origin) and ``rotations``.

Every trial draws one set of measurements per design from the noise model
(:func:`handeye.experiments.noise.random_measurements`) and feeds the same data to every method
that can run on that design (common random numbers).  Methods that cannot run on a design are
listed under ``degenerate`` with the observability report's reason, grouped by reason.

Each row is scored against two Cramér–Rao bounds: the pixel-noise-only bound of
:mod:`handeye.calibration.uncertainty` (``rotation_crb_deg``, ``translation_crb_mm``: it applies
only with a perfect arm) and the full-model bound of :mod:`handeye.calibration.full_model`
(``rotation_full_bound_deg``, ``translation_full_bound_mm``: every source of the noise model,
the touch on the translation design only).  ``ba_full`` is the estimator of the full model.
The methods are those of the registry (:mod:`handeye.calibration.registry`): a method registered
there is compared too.  What OpenCV's solvers return unchecked (``raw_solver_outcomes``,
``orbit_centre_offsets``, ``raw_solver_monte_carlo``) is :mod:`handeye.experiments.raw_solvers`'s,
importable from here as before.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..calibration.names import SOLVERS
from ..calibration.observability import observability_report
from ..calibration.registry import method_names
from ..core.console import fit_width
from ..core.validation import MethodRefused
from ..vision import opencv
from ..world.scene import paper_scene
from .designs import rotation_design, run_method, supported_methods, translation_design
from .noise import INTRINSICS_DRAWS, NoiseModel, full_model_bound, pixel_only_bound, random_measurements
from .raw_solvers import orbit_centre_offsets, raw_solver_monte_carlo, raw_solver_outcomes  # noqa: F401  (their old home)
from .trials import errors_deg_mm, run_trials, summarise_errors, worker_pool

DESIGNS = ("translations", "rotations")


def _trial(args: tuple) -> dict[tuple[str, str], tuple[float, float, float]]:
    designs, methods, noise, seed_seq, intrinsics = args
    rng = np.random.default_rng(seed_seq)
    out = {}
    for design in designs:
        m = random_measurements(design, noise, rng=rng, intrinsics=intrinsics)
        for name in methods[design.name]:
            t0 = time.perf_counter()
            rot, trans = float("nan"), float("nan")  # PnP failed on a view, or the method declined: a failure
            try:
                if m.Ts_target2cam is not None:
                    rot, trans = errors_deg_mm(run_method(name, design=design, measurements=m), design.T_gripper2cam)
            except (MethodRefused, np.linalg.LinAlgError):  # LinAlgError: a singular system on this noisy draw; anything else is a defect
                pass
            out[(design.name, name)] = (rot, trans, time.perf_counter() - t0)  # ba_full runs on both designs
    return out


def compare(*, trials: int, noise: NoiseModel, seed: int, n_images: int = 3, workers: int = 2, progress: bool = True,
            intrinsics: str = "fixed") -> dict[str, Any]:
    """Monte Carlo comparison of every method; returns the JSON structure of ``python -m handeye compare``.

    `intrinsics` (:data:`~handeye.experiments.noise.INTRINSICS_DRAWS`): ``"fixed"`` gives every
    trial the noise model's intrinsics errors (one calibration, a bias common to all trials);
    ``"random"`` draws them per trial with those magnitudes as σ, the model of the full-model bound.
    Every registered method (:func:`~handeye.calibration.registry.method_names`) runs where it can.

    Parameters
    ----------
    trials : int
        Monte Carlo trials, ≥ 1 (seeded from ``SeedSequence(seed)``; bootstrap from ``[seed, 99]``).
    noise : NoiseModel
        The error sources.
    seed : int
        The seed of the trials.
    n_images : int
        Views per design, ≥ 3.
    workers : int
        Processes.
    progress : bool
        A progress bar on stderr.
    intrinsics : {"fixed", "random"}
        How the intrinsics errors are drawn.

    Returns
    -------
    dict
        ``{"methods": rows, "degenerate": [{"name", "design", "reason"}], "settings": {...}}``; one row per
        method and design it can run on: RMS, median and 95th percentile errors (deg, mm) with their
        bootstrap summaries, both bounds, ``failures`` and ``seconds``.
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"`trials`: expected a whole number ≥ 1, got {trials!r}")
    if isinstance(n_images, bool) or not isinstance(n_images, (int, np.integer)) or n_images < 3:
        raise ValueError(f"`n_images`: expected a whole number ≥ 3 (two motions), got {n_images!r}")
    scene = paper_scene(distortion=True)
    designs = (translation_design(scene, n_images), rotation_design(scene, n_images))
    methods, degenerate = {}, []
    for d in designs:
        sup = supported_methods(d)
        methods[d.name] = [m for m in method_names() if sup[m][0]]
        degenerate += [{"name": m, "design": d.name, "reason": sup[m][1]} for m in method_names() if not sup[m][0]]
    if intrinsics not in INTRINSICS_DRAWS:
        raise ValueError(f"`intrinsics`: expected one of {', '.join(INTRINSICS_DRAWS)}, got {intrinsics!r}")
    jobs = [(designs, methods, noise, s, intrinsics) for s in np.random.SeedSequence(seed).spawn(trials)]
    with worker_pool(workers) as pool:
        results = run_trials(_trial, jobs, pool=pool, progress=progress, desc="compare")
    boot = np.random.default_rng([seed, 99])
    rows = []
    for d in designs:
        crb_deg, crb_mm = pixel_only_bound(d, noise)
        full_deg, full_mm = full_model_bound(d, noise)
        for m in methods[d.name]:
            rot = summarise_errors([r[(d.name, m)][0] for r in results], rng=boot)
            trans = summarise_errors([r[(d.name, m)][1] for r in results], rng=boot)
            rows.append({"name": m, "design": d.name, "n_images": n_images,
                         "rotation_rms_deg": rot["rms"], "translation_rms_mm": trans["rms"],
                         "rotation_median_deg": rot["median"], "rotation_p95_deg": rot["p95"],
                         "translation_median_mm": trans["median"], "translation_p95_mm": trans["p95"],
                         "rotation_deg": rot, "translation_mm": trans,
                         "rotation_crb_deg": crb_deg, "translation_crb_mm": crb_mm,
                         "rotation_full_bound_deg": full_deg, "translation_full_bound_mm": full_mm,
                         "failures": int(trials - rot["n"]), "seconds": float(sum(r[(d.name, m)][2] for r in results))})
    return {"methods": rows, "degenerate": degenerate,
            "settings": {"trials": trials, "seed": seed, "n_images": n_images, "noise": _noise_dict(noise),
                         "pixel_noise": noise.pixel_sigma_px, "touch_noise_mm": noise.touch_sigma_mm, "intrinsics": intrinsics,
                         "opencv": opencv.opencv_version()}}


def _noise_dict(noise: NoiseModel) -> dict[str, float]:
    return {k: float(v) for k, v in noise.__dict__.items()}


def observability_table(poses: dict[str, Any]) -> list[dict[str, Any]]:
    """The observability report of each named pose set (``{name: Ts_gripper2base}``), one row each.

    Parameters
    ----------
    poses : dict of str → array_like, shape (n, 4, 4)
        Named stacks of gripper poses (gripper → base, mm).

    Returns
    -------
    list of dict
        ``design``, ``class``, ``R determined``, ``T determined`` and the OpenCV solvers that can run.
    """
    rows = []
    for name, Ts in poses.items():
        r = observability_report(Ts_gripper2base=Ts)
        rows.append({"design": name, "class": r.classification, "R determined": r.rotation_determined,
                     "T determined": r.translation_determined,
                     "OpenCV solvers that can run": ", ".join(s for s in SOLVERS if r.support[s][0]) or "none"})
    return rows


def degenerate_by_reason(result: dict[str, Any]) -> list[tuple[str, list[str]]]:
    """The methods that cannot run, grouped by reason: ``[(reason, ["name on design", …]), …]``.

    Parameters
    ----------
    result : dict
        What :func:`compare` returned (its ``"degenerate"`` entries are read).

    Returns
    -------
    list of (str, list of str)
        Each reason with the ``"method (design)"`` entries it applies to, in first-seen order.
    """
    groups: dict[str, list[str]] = {}
    for d in result["degenerate"]:
        groups.setdefault(d["reason"], []).append(f"{d['name']} ({d['design']})")
    return list(groups.items())


def format_table(result: dict[str, Any]) -> str:
    """The comparison as a plain-text table (RMS, 95th percentile, both bounds; the JSON holds the rest).

    ``CRB`` is the pixel-noise-only bound (— with any arm error), ``full`` the full-model bound.  The table
    fits :data:`~handeye.core.console.WIDTH` columns; the notes below it wrap.

    Parameters
    ----------
    result : dict
        :func:`compare`'s result, its rows and its ``"degenerate"`` entries.

    Returns
    -------
    str
        The table and the reasons the other methods cannot run.
    """
    f = lambda x, d=3: "—" if x is None else f"{x:.{d}f}"  # noqa: E731
    stats = ("RMS", "p95", "CRB", "full")
    lines = [f"{'':16s} {'':12s} {'rotation (deg)':^32s}  {'translation (mm)':^32s}".rstrip(),
             f"{'method':16s} {'design':12s}" + "".join(f" {h:>7s}" for h in stats) + " " + "".join(f" {h:>7s}" for h in stats)
             + f" {'fail':>4s}"]
    for r in result["methods"]:
        rot = (r["rotation_rms_deg"], r["rotation_p95_deg"], r["rotation_crb_deg"], r["rotation_full_bound_deg"])
        tra = (r["translation_rms_mm"], r["translation_p95_mm"], r["translation_crb_mm"], r["translation_full_bound_mm"])
        lines.append(f"{r['name']:16s} {r['design']:12s}" + "".join(f" {f(x):>7s}" for x in rot) + " "
                     + "".join(f" {f(x, 2):>7s}" for x in tra) + f" {r['failures']:4d}")
    groups = degenerate_by_reason(result)
    if groups:
        lines += ["", "cannot run (observability report):"]
        for reason, names in groups:
            lines.append(f"  {', '.join(names)}:")
            lines.append(f"      {reason}")
    return fit_width("\n".join(lines))


def _rms_with_ci(summary: dict[str, Any], scale: float | None, decimals: int) -> str:
    if scale is None or summary["rms"] is None:
        return "—"
    text = f"{summary['rms'] / scale:.{decimals}f}"
    if summary["rms_ci"] is not None:
        lo, hi = summary["rms_ci"]
        text += f" [{lo / scale:.{decimals}f}, {hi / scale:.{decimals}f}]"
    return text


def summary_rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The comparison's columns a reader needs, formatted: one row per method and design.

    RMS errors with their bootstrap 95 % intervals, RMS / CRB with the interval divided by the
    (pixel-noise-only) bound — "—" where the bound does not apply —, RMS / full-model bound the
    same way, and the failures.  The median, the 95th percentile and their intervals stay in
    `result` (the JSON).

    Parameters
    ----------
    result : dict
        The output of :func:`compare`.

    Returns
    -------
    list of dict
        Keys ``method``, ``design``, ``rotation RMS (deg) [95% CI]``, ``rotation RMS / CRB [95% CI]``,
        ``rotation RMS / full bound [95% CI]``, ``translation RMS (mm) [95% CI]``,
        ``translation RMS / CRB [95% CI]``, ``translation RMS / full bound [95% CI]``, ``failures``;
        values are strings but for the failures.
    """
    return [{"method": r["name"], "design": r["design"],
             "rotation RMS (deg) [95% CI]": _rms_with_ci(r["rotation_deg"], 1.0, 3),
             "rotation RMS / CRB [95% CI]": _rms_with_ci(r["rotation_deg"], r["rotation_crb_deg"], 2),
             "rotation RMS / full bound [95% CI]": _rms_with_ci(r["rotation_deg"], r.get("rotation_full_bound_deg"), 2),
             "translation RMS (mm) [95% CI]": _rms_with_ci(r["translation_mm"], 1.0, 2),
             "translation RMS / CRB [95% CI]": _rms_with_ci(r["translation_mm"], r["translation_crb_mm"], 2),
             "translation RMS / full bound [95% CI]": _rms_with_ci(r["translation_mm"], r.get("translation_full_bound_mm"), 2),
             "failures": r["failures"]} for r in result["methods"]]
