"""Speed of `compare`: 1000 trials of every method on both designs, on 2 processes (target ≤ 60 s).

Run:  python benchmarks/bench_compare.py
Prints measured figures; asserts nothing (timings are not tests).
"""

import time

from handeye.experiments.compare import compare
from handeye.experiments.noise import NoiseModel


def main() -> None:
    t0 = time.perf_counter()
    result = compare(trials=1000, noise=NoiseModel(pixel_sigma_px=0.1), seed=0, workers=2, progress=False)
    wall = time.perf_counter() - t0
    n_methods = len(result["methods"])
    print(f"compare: 1000 trials × {n_methods} runnable method/design pairs in {wall:.1f} s wall on 2 processes "
          f"({1000 / wall:.0f} trials/s; target ≤ 60 s)")
    for r in sorted(result["methods"], key=lambda r: -r["seconds"]):
        print(f"  {r['name']:16s} {r['design']:13s} {1e3 * r['seconds'] / 1000:7.2f} ms per trial")


if __name__ == "__main__":
    main()
