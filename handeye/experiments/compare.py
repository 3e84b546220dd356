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
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np

from ..calibration.names import SOLVERS
from ..calibration.observability import observability_report
from ..calibration.registry import method_names
from ..calibration.solvers import HandEyeConsistencyWarning, HandEyeSolution, calibrate_opencv
from ..core.console import fit_width
from ..core.validation import MethodRefused
from ..vision import opencv
from ..world.scene import paper_scene
from .designs import Design, rotation_design, run_method, supported_methods, translation_design
from .noise import INTRINSICS_DRAWS, NoiseModel, full_model_bound, pixel_only_bound, random_measurements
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


def raw_solver_outcomes(design: Design) -> list[dict[str, Any]]:
    """What each of OpenCV's solvers returns on `design`'s exact data when nothing checks it first.

    One row per solver: whether the rotation is the identity, whether the result is finite, its
    errors against the truth, and the error message where OpenCV raised.
    """
    rows = []
    for name in SOLVERS:
        row: dict[str, Any] = {"solver": name, "identity": False, "finite": False, "rotation_error_deg": float("nan"),
                               "translation_error_mm": float("nan"), "raises": None}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the raw answer is the point here, consistency warnings aside
                raw = calibrate_opencv(Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=design.Ts_target2cam, method=name, check=False)
        except MethodRefused as exc:  # OpenCV gave up (with check=False nothing else declines); a defect propagates
            row["raises"] = str(exc)
            rows.append(row)
            continue
        X = raw.T_gripper2cam
        row["identity"] = bool(np.allclose(raw.T_cam2gripper[:3, :3], np.eye(3)))
        row["finite"] = bool(np.all(np.isfinite(X)))
        if row["finite"]:
            row["rotation_error_deg"], row["translation_error_mm"] = errors_deg_mm(X, design.T_gripper2cam)
        rows.append(row)
    return rows


def observability_table(poses: dict[str, Any]) -> list[dict[str, Any]]:
    """The observability report of each named pose set (``{name: Ts_gripper2base}``), one row each."""
    rows = []
    for name, Ts in poses.items():
        r = observability_report(Ts_gripper2base=Ts)
        rows.append({"design": name, "class": r.classification, "R determined": r.rotation_determined,
                     "T determined": r.translation_determined,
                     "OpenCV solvers that can run": ", ".join(s for s in SOLVERS if r.support[s][0]) or "none"})
    return rows


def degenerate_by_reason(result: dict[str, Any]) -> list[tuple[str, list[str]]]:
    """The methods that cannot run, grouped by reason: ``[(reason, ["name on design", …]), …]``."""
    groups: dict[str, list[str]] = {}
    for d in result["degenerate"]:
        groups.setdefault(d["reason"], []).append(f"{d['name']} ({d['design']})")
    return list(groups.items())


def format_table(result: dict[str, Any]) -> str:
    """The comparison as a plain-text table (RMS, 95th percentile, both bounds; the JSON holds the rest).

    ``CRB`` is the pixel-noise-only bound (— with any arm error), ``full`` the full-model bound.  The table
    fits :data:`~handeye.core.console.WIDTH` columns; the notes below it wrap.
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


def _raw_solution(design: Design, Ts_target2cam: Any, method: str) -> tuple[HandEyeSolution | None, str | None]:
    """OpenCV's raw answer (``check=False``) for `design`'s poses and the given extrinsics, or the message it raised."""
    try:
        with warnings.catch_warnings():
            # the raw answer is the point here: that it does not fit the data is what is being shown
            warnings.simplefilter("ignore", HandEyeConsistencyWarning)
            return calibrate_opencv(Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=Ts_target2cam, method=method,
                                    check=False), None
    except MethodRefused as exc:  # OpenCV gave up; a defect propagates
        return None, str(exc)


def orbit_centre_offsets(design: Design) -> list[dict[str, Any]]:
    """Each raw OpenCV solver's translation error on `design`'s exact data, along and across its orbit line.

    On a concentric orbit every gripper motion fixes one point ``c`` (the observability report's
    ``orbit_centre``, gripper frame, mm).  A linear solver that solves for a rotation and a
    translation together then gains a null vector: the scale of its R traded against its t along
    ``R·c_src`` (``c_src`` the centre in that transform's source frame), and OpenCV's
    minimum-norm solution picks a wrong member of the family.  For ``calibrateHandEye``
    (unknown ``T_cam2gripper``: Andreff) that moves the camera's position in the gripper frame
    along the line from the camera to the centre, ``R_cam2gripper·c_cam = c − t_cam2gripper``;
    for ``calibrateRobotWorldHandEye`` (unknown ``T_gripper2cam``: Li) it moves the flange's
    position in the camera frame along ``R_gripper2cam·c``, i.e. the camera's position in the
    gripper frame along the line from the flange (gripper origin) to the centre, ``c``.  Each
    row splits the error of the solver's camera position in the gripper frame (``δt_cam2gripper``)
    into its component along its line and the rest.  The solvers get the design's exact
    extrinsics, unchecked (``check=False``); consistency warnings are suppressed, the raw answer
    being the point.

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.

    Returns
    -------
    list of dict
        One row per solver of :data:`~handeye.calibration.names.SOLVERS`: ``solver``, ``line``
        (``"camera → centre"`` or ``"flange → centre"``), ``rotation_error_deg``,
        ``translation_error_mm`` (``|δt_cam2gripper|``), ``along_mm`` (its signed component along the
        unit direction of the line), ``across_mm`` (the norm of the rest) and ``raises`` (OpenCV's
        message, or None); the errors are NaN where OpenCV raised or returned non-finite numbers.
    """
    report = observability_report(Ts_gripper2base=design.Ts_gripper2base)
    X = np.asarray(design.T_gripper2cam, dtype=float)
    R_cam2gripper = X[:3, :3].T
    t_cam2gripper = -R_cam2gripper @ X[:3, 3]
    lines = {"camera → centre": report.orbit_centre - t_cam2gripper, "flange → centre": report.orbit_centre}
    rows = []
    for name in SOLVERS:
        line = "camera → centre" if name in opencv.HAND_EYE_METHODS else "flange → centre"
        u = lines[line] / np.linalg.norm(lines[line])
        sol, message = _raw_solution(design, design.Ts_target2cam, name)
        nan = float("nan")
        row: dict[str, Any] = {"solver": name, "line": line, "rotation_error_deg": nan, "translation_error_mm": nan,
                               "along_mm": nan, "across_mm": nan, "raises": message}
        if sol is not None and np.all(np.isfinite(sol.T_cam2gripper)):
            e = sol.T_cam2gripper[:3, 3] - t_cam2gripper
            along = float(e @ u)
            row.update(rotation_error_deg=errors_deg_mm(sol.T_gripper2cam, X)[0], translation_error_mm=float(np.linalg.norm(e)),
                       along_mm=along, across_mm=float(np.linalg.norm(e - along * u)))
        rows.append(row)
    return rows


def _raw_trial(args: tuple) -> dict[str, tuple[float, float, str | None]]:
    design, noise, seed_seq = args
    m = random_measurements(design, noise, rng=np.random.default_rng(seed_seq))
    out = {}
    for name in SOLVERS:
        if m.Ts_target2cam is None:
            out[name] = (float("nan"), float("nan"), "PnP failed")
            continue
        sol, message = _raw_solution(design, m.Ts_target2cam, name)
        rot, trans = errors_deg_mm(sol.T_gripper2cam, design.T_gripper2cam) if sol is not None else (float("nan"), float("nan"))
        out[name] = (rot, trans, message)
    return out


def raw_solver_monte_carlo(design: Design, noise: NoiseModel, *, trials: int, seed: int, workers: int = 1) -> list[dict[str, Any]]:
    """What OpenCV's raw solvers (``check=False``) return on `design` under `noise`, over `trials` random draws.

    Every trial draws one set of measurements (:func:`~handeye.experiments.noise.random_measurements`)
    and feeds the same extrinsics to all seven solvers, unchecked, so the designs the
    observability report refuses can be seen failing; consistency warnings are suppressed.  A
    trial fails for a solver when OpenCV raises or returns non-finite numbers.

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.
    noise : NoiseModel
        The error sources.
    trials : int
        Number of random draws, ≥ 1 (seeded from ``SeedSequence(seed)``; bootstrap from ``[seed, 99]``).
    seed : int
    workers : int
        Processes.

    Returns
    -------
    list of dict
        One row per solver: ``solver``, ``failures``, ``rotation_rms_deg``, ``translation_rms_mm``,
        ``translation_median_mm``, the summaries ``rotation_deg`` and ``translation_mm`` of
        :func:`~handeye.experiments.trials.summarise_errors` (over the trials that did not fail),
        and ``raises``: OpenCV's most frequent message (None if it never raised).
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"`trials`: expected a whole number ≥ 1, got {trials!r}")
    jobs = [(design, noise, s) for s in np.random.SeedSequence(seed).spawn(trials)]
    with worker_pool(workers) as pool:
        results = run_trials(_raw_trial, jobs, pool=pool, progress=False, desc="raw solvers")
    boot = np.random.default_rng([seed, 99])
    rows = []
    for name in SOLVERS:
        rot = summarise_errors([r[name][0] for r in results], rng=boot)
        trans = summarise_errors([r[name][1] for r in results], rng=boot)
        messages = [r[name][2] for r in results if r[name][2] is not None]
        rows.append({"solver": name, "failures": int(trials - min(rot["n"], trans["n"])), "rotation_rms_deg": rot["rms"],
                     "translation_rms_mm": trans["rms"], "translation_median_mm": trans["median"],
                     "rotation_deg": rot, "translation_mm": trans,
                     "raises": max(set(messages), key=messages.count) if messages else None})
    return rows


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
