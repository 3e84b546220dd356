"""Speed and memory of `calibrate` on large data sets (issue 19's target: 200 views ≤ 60 s wall and ≤ 1 GB on 2 cores).

Two image sizes (``--size``), each a data set of :func:`handeye.realdata.simulated.write_simulated_dataset`,
eye-in-hand, rotation design:

* ``752x480``: what ``python -m handeye simulate --save-dataset DIR --views N`` writes (the paper's camera, f ≈
  1333 px, the 9 × 6 chessboard of 25 mm, no ``[camera]``: Zhang from the images), the set the issue timed at 833 s.
* ``1920x1200``: a 1920 × 1200 px camera with f = 1800 px (no distortion) and a chessboard of 24 × 17 inner corners
  of 20 mm (520 × 380 mm printed; at the design's 0.8–1.0 m it fills about 1040 × 760 px, neighbouring corners
  ≥ 30 px apart), no ``[camera]`` table, so the intrinsics are calibrated (Zhang) from the same images.

Then ``calibrate_dataset(..., bootstrap=100)``: every method with its cross-validation (leave-one-view-out up to
:data:`~handeye.realdata.pipeline.fitting.KFOLD_ABOVE` views, K-fold beyond) and the bootstrap.

The data set is written in a child process (outside the timing, and outside the peak memory: rendering a
1920 × 1200 image at 4× supersampling takes ~200 MB), so the peak RSS printed is the calibrating process's.
Stages are timed in CPU seconds (``time.process_time``: every thread of the process, so the figures do not
depend on what else the machine runs; the total is printed as wall time too, with the machine's load) by wrapping
the pipeline's steps (``detect_views``, ``intrinsics_for``, ``check_conventions``, ``evaluate`` — one method on all
views plus its cross-validation —, ``model_uncertainty``, ``uncertainty_from_bootstrap``) where
:func:`~handeye.realdata.calibrate.calibrate_dataset` looks them up (its stage modules); the rest (PnP per view,
symmetry resolution, observability) is "other".

``--compare-cv N`` instead measures what the K-fold's held-out errors mean: on one set of N views it prints, for a
few methods, the leave-one-out RMS and the K-fold RMS over several random fold assignments (their mean and
scatter), so the two can be compared (docs/calibrate.md quotes the run).

Run:  python benchmarks/bench_calibrate.py [--views 30 100 200] [--size 752x480 1920x1200] [--seed 0] [--bootstrap 100]
      [--keep DIR] [--compare-cv 60]
Prints measured figures; asserts nothing (timings are not tests).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

#: The benchmark's cameras and boards, by image size (module docstring); None: the simulator's defaults.
SIZES = {"752x480": (None, None, "zhang"),
         "1920x1200": (dict(width=1920, height=1200, fx=1800.0, fy=1800.0, cx=959.5, cy=599.5), ("chessboard", (24, 17), 20.0), "zhang")}
VIEWS = (30, 100, 200)
TARGET_S, TARGET_GB = 60.0, 1.0


def write(folder: Path, views: int, seed: int, size: str) -> None:
    from handeye.realdata.simulated import write_simulated_dataset
    from handeye.vision.targets import Target
    from handeye.world.camera import PinholeCamera

    camera, board, intrinsics = SIZES[size]
    write_simulated_dataset(folder, rng=np.random.default_rng(seed), setup="eye_in_hand", target="chessboard" if board is None else Target(*board),
                            design="rotations", n_views=views, intrinsics=intrinsics, camera=None if camera is None else PinholeCamera(**camera))


def _cpu_seconds() -> float:
    """User + system CPU time of this process, every thread, s."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _timed(module, name: str, seconds: dict[str, float], label: str | None = None) -> None:
    inner = getattr(module, name)

    @functools.wraps(inner)
    def wrapper(*args, **kwargs):
        t0 = time.process_time()
        try:
            return inner(*args, **kwargs)
        finally:
            seconds[label or name] += time.process_time() - t0

    setattr(module, name, wrapper)


def calibrate(folder: Path, seed: int, bootstrap: int) -> dict[str, float]:
    """Calibrate the data set in `folder`, print the figures; return the seconds per stage, ``total`` and ``peak_gb``."""
    from handeye.core.metrics import x_error
    from handeye.realdata import calibrate as cal
    from handeye.realdata.dataset import load_dataset
    from handeye.realdata.simulated import read_truth

    seconds: dict[str, float] = defaultdict(float)
    per_method: dict[str, float] = {}
    from handeye.realdata.pipeline import measurement, run as pipeline

    # wrapped where the pipeline looks each step up (handeye.realdata.pipeline: measurement's steps, then run's)
    for module, name in ((measurement, "detect_views"), (measurement, "intrinsics_for"), (pipeline, "check_conventions"),
                         (pipeline, "model_uncertainty"), (pipeline, "uncertainty_from_bootstrap")):
        _timed(module, name, seconds)
    evaluate = pipeline.evaluate

    def timed_evaluate(name, **kwargs):
        t0 = time.process_time()
        try:
            return evaluate(name, **kwargs)
        finally:
            per_method[name] = time.process_time() - t0
            seconds["evaluate (all views + held out)"] += per_method[name]

    pipeline.evaluate = timed_evaluate
    cpu0, load0 = _cpu_seconds(), os.getloadavg()[0]
    wall0 = time.perf_counter()
    t0 = time.process_time()
    dataset = load_dataset(folder)
    seconds["load_dataset"] = time.process_time() - t0
    t1 = time.process_time()
    result = cal.calibrate_dataset(dataset, rng=np.random.default_rng(seed), bootstrap=bootstrap)
    total = time.perf_counter() - wall0
    cpu = _cpu_seconds() - cpu0
    load1 = os.getloadavg()[0]
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2  # ru_maxrss in KiB on Linux
    seconds["other"] = (time.process_time() - t1) - sum(v for k, v in seconds.items() if k != "load_dataset")

    truth = read_truth(folder)
    n_used = sum(v.used for v in result.views)
    folds = {m.holdout_folds for m in result.methods if m.T_cam2mount is not None}
    print(f"calibrate: {n_used} of {len(result.views)} views of {result.camera.width} × {result.camera.height} px, "
          f"{len(result.views[0].object_points) if result.views[0].used else '?'} corners, intrinsics {result.intrinsics_source}, "
          f"held out {'leave-one-view-out' if folds == {None} else f'{folds.pop()}-fold'}, bootstrap {bootstrap} asked")
    print(f"  {result.uncertainty.bootstrap.source}")
    print(f"  total {total:.1f} s wall (target ≤ {TARGET_S:g} s), {cpu:.1f} s CPU (all threads), peak RSS {peak_gb:.2f} GB "
          f"(target ≤ {TARGET_GB:g} GB); machine load average {load0:.1f} → {load1:.1f} on {os.cpu_count()} cores")
    if max(load0, load1) > (os.cpu_count() or 1):
        print("  (the machine was busy with other work: the wall time is inflated; on an idle machine it is about the CPU time,"
              " less what the two detection threads overlap)")
    print("  per stage, CPU seconds (all threads; what the stage costs whatever else the machine runs):")
    for name, s in seconds.items():
        print(f"    {name:40s} {s:7.2f} s")
    print("  evaluate, per method, CPU seconds:")
    for name, s in sorted(per_method.items(), key=lambda kv: -kv[1]):
        print(f"    {name:40s} {s:7.2f} s")
    cam, true_cam = result.camera, truth["camera"]
    print(f"  intrinsics vs truth: fx {cam.fx - true_cam['fx']:+.2f} px, fy {cam.fy - true_cam['fy']:+.2f} px, "
          f"cx {cam.cx - true_cam['cx']:+.2f} px, cy {cam.cy - true_cam['cy']:+.2f} px ({result.intrinsics_source}"
          + (f", Zhang RMS {result.intrinsics_rms_px:.3f} px)" if result.intrinsics_rms_px is not None else ")"))
    T_true = truth["T_cam2gripper"]
    b = result.uncertainty["bootstrap"]
    print(f"  error vs truth (rotation deg, translation mm, per axis; recommended {result.recommended}):")
    for m in result.methods:
        if m.T_cam2mount is None:
            print(f"    {m.name:16s} refused: {m.refused}")
            continue
        e = x_error(estimate=m.T_cam2mount, truth=T_true)
        r, t = np.degrees(e[:3]), e[3:]
        print(f"    {m.name:16s} rot [{', '.join(f'{x:+.4f}' for x in r)}] trans [{', '.join(f'{x:+.3f}' for x in t)}]"
              f"{'  <- recommended' if m.name == result.recommended else ''}")
    if b["rotation_deg_1sigma"] is not None:
        print(f"  bootstrap 1σ: rot [{', '.join(f'{x:.4f}' for x in b['rotation_deg_1sigma'])}] deg, "
              f"trans [{', '.join(f'{x:.3f}' for x in b['translation_mm_1sigma'])}] mm")
    _worst_case_bootstrap(cal, dataset, result, seed, bootstrap, seconds["uncertainty_from_bootstrap"], cpu, total)
    return {**seconds, "total": total, "cpu": cpu, "peak_gb": peak_gb}


def _worst_case_bootstrap(cal, dataset, result, seed: int, bootstrap: int, measured_s: float, cpu: float, wall: float) -> None:
    """The bootstrap refits the recommended method; ``ba_full`` is the slowest to refit: time its bootstrap too, if it was not the one."""
    if result.recommended == cal.FULL_BA:
        return
    full = next((m for m in result.methods if m.name == cal.FULL_BA and m.T_cam2mount is not None), None)
    if full is None:
        return
    from handeye.realdata.pipeline.bootstrap import resamples_for

    used = [v for v in result.views if v.used]
    G = np.array(dataset.Ts_gripper2base)[[k for k, v in enumerate(result.views) if v.used]]
    priors = cal.full_model_priors(dataset, used)
    t0, w0 = time.process_time(), time.perf_counter()
    cal.uncertainty_from_bootstrap(cal.FULL_BA, setup=dataset.setup, Ts_gripper2base=G, views=used, camera=result.camera,
                                   T_ref=full.T_cam2mount, board_ref=full.T_target2holder, rng=np.random.default_rng(seed),
                                   resamples=resamples_for(bootstrap, len(used)), p_touch_base_mm=dataset.p_touch_base_mm, touch_sigma_mm=dataset.touch_sigma_mm,
                                   priors=priors)
    s, w = time.process_time() - t0, time.perf_counter() - w0
    print(f"  had {cal.FULL_BA} been recommended (the slowest method to refit): its bootstrap takes {s:.1f} s CPU ({w:.1f} s wall) "
          f"instead of {measured_s:.1f} s CPU, so calibrate ≈ {cpu - measured_s + s:.1f} s CPU, ≈ {wall - measured_s * wall / max(cpu, 1e-9) + w:.1f} s wall "
          "(not in the figures below)")


def run(views: int, seed: int, bootstrap: int, size: str, keep: Path | None = None) -> dict[str, float]:
    """Write a data set of `views` views (child process, untimed), then calibrate it in another child; its figures."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = keep if keep is not None else Path(tmp) / "dataset"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, __file__, "--write-only", str(folder), "--views", str(views), "--seed", str(seed), "--size", size],
                       check=True)
        print(f"wrote {views} views of {size} px into {folder} in {time.perf_counter() - t0:.1f} s (not timed below)", flush=True)
        out = subprocess.run([sys.executable, __file__, "--calibrate-only", str(folder), "--seed", str(seed), "--bootstrap", str(bootstrap)],
                             check=True, stdout=subprocess.PIPE, text=True).stdout
        *report, figures = out.splitlines()  # the child's last line: its figures as JSON, for the summary
        print("\n".join(report), flush=True)
        return json.loads(figures.removeprefix("figures: "))


def compare_cv(views: int, seed: int, methods: tuple[str, ...] = ("park", "ba_reprojection", "ba_full"), assignments: int = 5) -> None:
    """Leave-one-out against K-fold on one simulated set of `views` views (752 × 480): held-out RMS per method."""
    from handeye.realdata.dataset import load_dataset
    from handeye.realdata.pipeline import fitting
    from handeye.realdata.pipeline.measurement import measure_views
    from handeye.realdata.pipeline.priors import full_model_priors

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "dataset"
        write(folder, views, seed, "752x480")
        dataset = load_dataset(folder)
        m = measure_views(dataset, stage=lambda label: None)
    used, G = m.used, m.Ts_gripper2base
    priors = full_model_priors(dataset, used)
    rng = np.random.default_rng(seed)
    orders = [rng.permutation(len(used)) for _ in range(assignments)]  # K-fold's interleaved folds on a shuffled order
    print(f"held-out RMS on {len(used)} views, leave-one-out vs {fitting.KFOLDS}-fold over {assignments} random fold assignments "
          "(mean ± standard deviation over the assignments)")
    for name in methods:
        def rms(order, kfold_above):
            r = fitting.evaluate(name, setup=dataset.setup, Ts_gripper2base=G[order], views=[used[i] for i in order], camera=m.camera,
                                 priors=priors, kfold_above=kfold_above)
            return np.array([r.holdout_translation_mm, r.holdout_rotation_deg, r.holdout_reprojection_px])
        loo = rms(np.arange(len(used)), len(used))
        k = np.array([rms(order, 0) for order in orders])
        mean, sd = k.mean(axis=0), k.std(axis=0, ddof=1)
        print(f"  {name:16s} " + ", ".join(f"{label} LOO {a:.3f}, K-fold {b:.3f} ± {c:.3f} ({(b - a) / c:+.1f} sd)"
                                           for label, a, b, c in zip(("mm", "deg", "px"), loo, mean, sd)), flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, nargs="+", default=list(VIEWS))
    parser.add_argument("--size", choices=list(SIZES), nargs="+", default=list(SIZES))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bootstrap", type=int, default=100)
    parser.add_argument("--keep", type=Path, default=None, help="write the data set here and keep it (one size, one number of views)")
    parser.add_argument("--write-only", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--calibrate-only", type=Path, default=None, help="calibrate an already written data set")
    parser.add_argument("--compare-cv", type=int, default=None, metavar="N", help="compare leave-one-out and K-fold on N views instead")
    args = parser.parse_args(argv)
    if args.write_only is not None:
        write(args.write_only, args.views[0], args.seed, args.size[0])
        return
    if args.calibrate_only is not None:
        print("figures: " + json.dumps(calibrate(args.calibrate_only, args.seed, args.bootstrap)))
        return
    if args.compare_cv is not None:
        compare_cv(args.compare_cv, args.seed)
        return
    rows = [(size, n, run(n, args.seed, args.bootstrap, size, args.keep)) for size in args.size for n in args.views]
    print(f"\nsummary (targets: ≤ {TARGET_S:g} s wall and ≤ {TARGET_GB:g} GB at 200 views on 2 cores; "
          "wall time is inflated when the machine is busy, see each run's load):")
    for size, n, f in rows:
        print(f"  {size:>9s} px, {n:4d} views: {f['total']:6.1f} s wall, {f['cpu']:6.1f} s CPU, peak RSS {f['peak_gb']:.2f} GB")


if __name__ == "__main__":
    main()
