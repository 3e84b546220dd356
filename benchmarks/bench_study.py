"""Speed of the accuracy study, and the projected duration of the quick and full presets.

Run:  python benchmarks/bench_study.py [--workers N] [--trials N]
Measures trials per second of one cell (all the study's methods, both designs) for every number of
images the presets use (the cost grows with it), then projects each preset from its distinct cells
(:func:`handeye.experiments.study.cells_of`: shared nominal levels run once) and the Table 1
emulation.  Prints measured figures, labelled as measured or projected; asserts nothing.
"""

import argparse
import time

from handeye import study
from handeye.experiments.trials import worker_pool


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trials", type=int, default=40, help="trials per measured cell (default 40)")
    args = parser.parse_args()
    scene = study.paper_scene(distortion=True)
    points = study.held_out_points(scene)
    seconds_per_trial = {}
    n_images = sorted({c.n_images for p in study.PRESETS for c in study.cells_of(p)})
    print(f"methods: {', '.join(study.STUDY_METHODS)}; {args.workers} process(es); {args.trials} trials per measured cell")
    with worker_pool(args.workers) as pool:
        # warm-up, not timed: the workers' start and imports would otherwise be charged to the first cell
        study.run_cell(study.NOMINAL_CELL, trials=2 * args.workers * 8, seed=1, scene=scene, pool=pool, task_points=points)
        for n in n_images:
            cell = study.NOMINAL_CELL.with_factor("n_images", n)
            t0 = time.perf_counter()
            study.run_cell(cell, trials=args.trials, seed=0, scene=scene, pool=pool, task_points=points)
            seconds_per_trial[n] = (time.perf_counter() - t0) / args.trials
            print(f"measured: {n} images per design: {1 / seconds_per_trial[n]:.1f} trials/s")
    t0 = time.perf_counter()
    study.table1_emulation(scene, study.REALISTIC, trials=args.trials, seed=0)
    table1 = (time.perf_counter() - t0) / args.trials
    print(f"measured: Table 1 emulation (one process): {1 / table1:.1f} trials/s")
    for preset, (_, trials) in study.PRESETS.items():
        cells = study.cells_of(preset)
        total = sum(trials * seconds_per_trial[c.n_images] for c in cells) + trials * table1
        print(f"projected: {preset}: {len(cells)} distinct cells × {trials} trials ≈ {total / 60:.1f} min "
              f"with {args.workers} process(es) at the measured rates")


if __name__ == "__main__":
    main()
