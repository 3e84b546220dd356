"""Speed of the full model: ``ba_full`` and the full-model bound on 3, 10 and 30 views (target ≤ 1 s for 30 views).

Run:  python benchmarks/bench_full_model.py
Prints measured figures (median of a few runs, one process, the nominal noise); asserts nothing.
"""

import time

import numpy as np

from handeye.calibration.full_model import full_model_crb
from handeye.experiments.designs import rotation_design, run_method, translation_design
from handeye.experiments.noise import NOMINAL, random_measurements
from handeye.world.scene import paper_scene

REPEATS = 5


def _median_seconds(f) -> float:
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    scene = paper_scene(distortion=True)
    rng = np.random.default_rng(0)
    print(f"ba_full and the full-model bound, nominal noise, median of {REPEATS} runs (target: ba_full ≤ 1 s for 30 views)")
    for make in (translation_design, rotation_design):
        for n in (3, 10, 30):
            d = make(scene, n)
            m = random_measurements(d, NOMINAL, rng=rng)
            fit = _median_seconds(lambda: run_method("ba_full", design=d, measurements=m))
            bound = _median_seconds(lambda: full_model_crb(design=d, noise=NOMINAL))
            print(f"  {d.name:13s} {n:3d} views ({n * len(d.board.corners) * 2:5d} residuals of corners): "
                  f"ba_full {fit:6.3f} s (with its start), bound {bound:6.3f} s")


if __name__ == "__main__":
    main()
