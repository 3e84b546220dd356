"""Speed and memory of `calibrate` on a large data set (the issue's target: 30 views ≤ 30 s and ≤ 1 GB on 2 cores).

The data set: :func:`handeye.realdata.simulated.write_simulated_dataset`, eye-in-hand, rotation design, a
1920 × 1200 px camera with f = 1800 px (no distortion) and a chessboard of 24 × 17 inner corners of 20 mm
(520 × 380 mm printed; at the design's 0.8–1.0 m it fills about 1040 × 760 px, neighbouring corners ≥ 30 px
apart), no ``[camera]`` table, so the intrinsics are calibrated (Zhang) from the same images.  Then
``calibrate_dataset(..., bootstrap=100)``: every method with its leave-one-view-out cross-validation.

The data set is written in a child process (outside the timing, and outside the peak memory: rendering a
1920 × 1200 image at 4× supersampling takes ~200 MB), so the peak RSS printed is the calibrating process's.
Stages are timed in CPU seconds (``time.process_time``: every thread of the process, so the figures do not
depend on what else the machine runs; the total is printed as wall time too, with the machine's load) by wrapping the pipeline's steps (``detect_views``, ``intrinsics_for``, ``check_conventions``,
``evaluate`` — one method on all views plus its cross-validation —, ``model_uncertainty``,
``uncertainty_from_bootstrap``) where :func:`~handeye.realdata.calibrate.calibrate_dataset` looks them up (its stage modules);
the rest (PnP per view, symmetry resolution, observability) is "other".

With ``--views`` above :data:`MAX_DIRECT` (e.g. the issue's 200) the benchmark times 15 and 30 views and prints
each stage's power-law projection of its CPU time, labelled as such (``--direct`` runs it anyway; it takes long: the
cross-validation refits every method n times, and OpenCV's solvers take all n(n − 1)/2 pairs of views).

Run:  python benchmarks/bench_calibrate.py [--views 30] [--seed 0] [--bootstrap 100] [--keep DIR] [--direct]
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

#: The benchmark's camera and board (module docstring).
CAMERA = dict(width=1920, height=1200, fx=1800.0, fy=1800.0, cx=959.5, cy=599.5)
BOARD = ("chessboard", (24, 17), 20.0)
TARGET_S, TARGET_GB = 30.0, 1.0
#: Beyond this many views the run is projected from runs at :data:`PROJECT_FROM` views (unless ``--direct``):
#: the leave-one-out cross-validation refits every method n times on n − 1 views, so its time grows as ~n².
MAX_DIRECT = 60
PROJECT_FROM = (15, 30)


def write(folder: Path, views: int, seed: int) -> None:
    from handeye.realdata.simulated import write_simulated_dataset
    from handeye.vision.targets import Target
    from handeye.world.camera import PinholeCamera

    write_simulated_dataset(folder, rng=np.random.default_rng(seed), setup="eye_in_hand", target=Target(*BOARD),
                            design="rotations", n_views=views, intrinsics="zhang", camera=PinholeCamera(**CAMERA))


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
            seconds["evaluate (all views + leave-one-out)"] += per_method[name]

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
    print(f"calibrate: {n_used} of {len(result.views)} views of {CAMERA['width']} × {CAMERA['height']} px, "
          f"{BOARD[1][0]} × {BOARD[1][1]} corners, intrinsics {result.intrinsics_source}, bootstrap {bootstrap}")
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
          f"cx {cam.cx - true_cam['cx']:+.2f} px, cy {cam.cy - true_cam['cy']:+.2f} px (Zhang RMS {result.intrinsics_rms_px:.3f} px)")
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
    used = [v for v in result.views if v.used]
    G = np.array(dataset.Ts_gripper2base)[[k for k, v in enumerate(result.views) if v.used]]
    priors = cal.full_model_priors(dataset, used)
    t0, w0 = time.process_time(), time.perf_counter()
    cal.uncertainty_from_bootstrap(cal.FULL_BA, setup=dataset.setup, Ts_gripper2base=G, views=used, camera=result.camera,
                                   T_ref=full.T_cam2mount, board_ref=full.T_target2holder, rng=np.random.default_rng(seed),
                                   resamples=bootstrap, p_touch_base_mm=dataset.p_touch_base_mm, touch_sigma_mm=dataset.touch_sigma_mm,
                                   priors=priors)
    s, w = time.process_time() - t0, time.perf_counter() - w0
    print(f"  had {cal.FULL_BA} been recommended (the slowest method to refit): its bootstrap takes {s:.1f} s CPU ({w:.1f} s wall) "
          f"instead of {measured_s:.1f} s CPU, so calibrate ≈ {cpu - measured_s + s:.1f} s CPU, ≈ {wall - measured_s * wall / max(cpu, 1e-9) + w:.1f} s wall "
          "(not in the figures below)")


def run(views: int, seed: int, bootstrap: int, keep: Path | None = None) -> dict[str, float]:
    """Write a data set of `views` views (child process, untimed), then calibrate it in another child; its figures."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = keep if keep is not None else Path(tmp) / "dataset"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, __file__, "--write-only", str(folder), "--views", str(views), "--seed", str(seed)], check=True)
        print(f"wrote {views} views into {folder} in {time.perf_counter() - t0:.1f} s (not timed below)", flush=True)
        out = subprocess.run([sys.executable, __file__, "--calibrate-only", str(folder), "--seed", str(seed), "--bootstrap", str(bootstrap)],
                             check=True, stdout=subprocess.PIPE, text=True).stdout
        *report, figures = out.splitlines()  # the child's last line: its figures as JSON, for the projection
        print("\n".join(report), flush=True)
        return json.loads(figures.removeprefix("figures: "))


def project(views: int, seed: int, bootstrap: int, sizes: tuple[int, int] = PROJECT_FROM) -> None:
    """Time at `sizes` and print each stage's power-law projection to `views` (a direct run would take too long)."""
    a, b = (run(n, seed, bootstrap) for n in sizes)
    print(f"\nPROJECTED, not measured: {views} views from the runs at {sizes[0]} and {sizes[1]} views "
          f"(each stage's CPU time s(n) = s({sizes[1]}) · (n / {sizes[1]})^p, p from the two runs)")
    total = 0.0
    for name in a:
        if name in ("total", "cpu", "peak_gb"):
            continue
        p = np.log(max(b[name], 1e-3) / max(a[name], 1e-3)) / np.log(sizes[1] / sizes[0])
        s = b[name] * (views / sizes[1]) ** p
        total += s
        print(f"    {name:40s} {s:9.0f} s  (p = {p:.2f})")
    peak = b["peak_gb"] + (b["peak_gb"] - a["peak_gb"]) * (views - sizes[1]) / (sizes[1] - sizes[0])
    print(f"  total ≈ {total:.0f} s ≈ {total / 60:.0f} min of CPU (target ≤ {TARGET_S:g} s); peak RSS ≈ {peak:.2f} GB (linear in views)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bootstrap", type=int, default=100)
    parser.add_argument("--keep", type=Path, default=None, help="write the data set here and keep it")
    parser.add_argument("--write-only", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--calibrate-only", type=Path, default=None, help="calibrate an already written data set")
    parser.add_argument("--direct", action="store_true", help=f"run more than {MAX_DIRECT} views directly instead of projecting")
    args = parser.parse_args(argv)
    if args.write_only is not None:
        write(args.write_only, args.views, args.seed)
        return
    if args.calibrate_only is not None:
        print("figures: " + json.dumps(calibrate(args.calibrate_only, args.seed, args.bootstrap)))
        return
    if args.views > MAX_DIRECT and not args.direct:
        project(args.views, args.seed, args.bootstrap)
        return
    run(args.views, args.seed, args.bootstrap, args.keep)


if __name__ == "__main__":
    main()
