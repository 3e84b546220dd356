"""Which held-out error should ``calibrate --method auto`` rank by?  Measured on simulated data sets with ground truth.

For every kind of simulated data set of :data:`handeye.realdata.simulated.KINDS` (eye-in-hand and eye-to-hand ×
chessboard and ChArUco on the rotation design, and the paper's eye-in-hand translations with the touch) and every
seed ``seed0 + k`` (k < ``--runs``), the data set is written and calibrated once; then, for each criterion of
:data:`handeye.realdata.calibrate.CRITERIA`, :func:`~handeye.realdata.calibrate.recommend` picks a method and its
error against the truth (rotation angle, translation distance of ``T_cam2mount``) is divided by the smallest error
any method reached on that data set (the best choice in hindsight).  Printed per kind and pooled: the median and
90th percentile of that ratio, and how often each method was picked.

The default criterion (``DEFAULT_CRITERION``) was chosen from seeds 20261213 and 777000 and checked on 424242::

    python benchmarks/bench_recommendation.py --seed0 20261213 777000
    python benchmarks/bench_recommendation.py --seed0 424242

Takes about a second per data set on 2 cores (150 data sets: ~3 min).
"""

from __future__ import annotations

import argparse
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np



def picks_on(kind: dict, seed: int, k: int, folder: Path) -> dict[str, tuple[str, float, float]]:
    """Per criterion: the method picked, its rotation and translation error over the best in hindsight."""
    import handeye as he
    from handeye.realdata import calibrate as cal
    from handeye.realdata.dataset import load_dataset
    from handeye.realdata.simulated import KIND_VIEW_STEP, read_truth, write_simulated_dataset

    design = {"first_view": KIND_VIEW_STEP * k} if kind["design"] == "rotations" else {}
    path = write_simulated_dataset(folder, rng=np.random.default_rng(seed), **kind, **design)
    truth = read_truth(path)["T_cam2gripper" if kind["setup"] == "eye_in_hand" else "T_cam2base"]
    result = cal.calibrate_dataset(load_dataset(path), rng=np.random.default_rng(seed), bootstrap=3)
    errors = {}
    for m in result.methods:
        if m.T_cam2mount is not None:
            e = he.x_error(estimate=m.T_cam2mount, truth=truth)
            errors[m.name] = (np.degrees(np.linalg.norm(e[:3])), np.linalg.norm(e[3:]))
    best_deg, best_mm = min(v[0] for v in errors.values()), min(v[1] for v in errors.values())
    out = {}
    for criterion in cal.CRITERIA:
        name = cal.recommend(result.methods, criterion=criterion)[0]
        out[criterion] = (name, errors[name][0] / best_deg, errors[name][1] / best_mm)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed0", type=int, nargs="+", default=[20261213], help="first seed of each series (default 20261213)")
    parser.add_argument("--runs", type=int, default=10, help="data sets per kind and series (default 10)")
    args = parser.parse_args(argv)
    from handeye.realdata.calibrate import CRITERIA, DEFAULT_CRITERION
    from handeye.realdata.simulated import KINDS

    rows: list[tuple[str, dict]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, kind in KINDS.items():
            for seed0 in args.seed0:
                for k in range(args.runs):
                    rows.append((name, picks_on(kind, seed0 + k, k, Path(tmp) / f"{name}-{seed0}-{k}")))
    print(f"{len(rows)} data sets (seeds {', '.join(str(s) for s in args.seed0)} + k, k < {args.runs}); "
          f"error of the pick / the best method's in hindsight, median [90th percentile]; default criterion {DEFAULT_CRITERION}")
    for kind in list(KINDS) + ["all"]:
        sel = [r for n, r in rows if kind in ("all", n)]
        print(f"\n{kind} ({len(sel)} data sets)")
        for criterion in CRITERIA:
            deg = np.array([r[criterion][1] for r in sel])
            mm = np.array([r[criterion][2] for r in sel])
            picked = Counter(r[criterion][0] for r in sel).most_common()
            print(f"  {criterion:16s} rotation {np.median(deg):.2f} [{np.percentile(deg, 90):.2f}]  translation {np.median(mm):.2f} "
                  f"[{np.percentile(mm, 90):.2f}]  picks: " + ", ".join(f"{m} {c}" for m, c in picked))


if __name__ == "__main__":
    main()
