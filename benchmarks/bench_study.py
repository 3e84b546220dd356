"""Speed of the accuracy study: trials per second of one study cell (all six methods, both designs).

Run:  python benchmarks/bench_study.py
Prints measured figures and the projected duration of the quick and full presets; asserts nothing.
"""

import time
from concurrent.futures import ProcessPoolExecutor

from handeye import study


def main() -> None:
    scene = study.paper_scene(distortion=True)
    points = study.held_out_points(scene)
    trials = 60
    for workers in (1, 2):
        pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
        t0 = time.perf_counter()
        study.run_cell(study.NOMINAL, trials=trials, seed=0, scene=scene, pool=pool, task_points=points)
        rate = trials / (time.perf_counter() - t0)
        if pool:
            pool.shutdown()
        print(f"{workers} process(es): {rate:.1f} trials/s (one trial = every method on both designs)")
    for preset, (sweeps, n) in study.PRESETS.items():
        cells = sum(len(v) for v in sweeps.values()) + 1
        print(f"  → {preset}: {cells} cells × {n} trials ≈ {cells * n / rate / 60:.1f} min at the last rate")


if __name__ == "__main__":
    main()
