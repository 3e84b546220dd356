"""Speed of the simulator: rendering + detecting one 752 × 480 image, and `simulate` end to end.

Targets (issue 3): ≤ 50 ms per image on one core, ≤ 10 s end to end.  Run:
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_simulate.py
Prints measured figures; asserts nothing (timings are not tests).
"""

import time

import numpy as np

from handeye import opencv, render, simulate


def main() -> None:
    opencv.set_threads(1)
    scene = simulate.paper_scene(distortion=True)
    W = simulate.true_extrinsics(scene, scene.T_gripper2base_A)
    rng = np.random.default_rng(0)
    render.render_board(scene.camera, scene.board, W)  # warm the ray cache
    opencv.detect_corners(render.render_board(scene.camera, scene.board, W), scene.board)
    t_render, t_detect = [], []
    for _ in range(30):
        t0 = time.perf_counter()
        img = render.render_board(scene.camera, scene.board, W, blur_px=0.7, noise_sigma=2.0, rng=rng)
        t1 = time.perf_counter()
        opencv.detect_corners(img, scene.board)
        t2 = time.perf_counter()
        t_render.append(t1 - t0)
        t_detect.append(t2 - t1)
    r, d = 1e3 * np.median(t_render), 1e3 * np.median(t_detect)
    print(f"render one image: median {r:.1f} ms; detect + sub-pixel: median {d:.1f} ms; together {r + d:.1f} ms (target ≤ 50 ms)")
    ends = []
    for seed in range(5):
        t0 = time.perf_counter()
        simulate.simulate_protocol(simulate.SimulationConfig(), rng=np.random.default_rng(seed))
        ends.append(time.perf_counter() - t0)
    print(f"simulate end to end (scene, IK, 12 calibration + 3 protocol images, Zhang, PnP, method): "
          f"median {np.median(ends):.2f} s, max {np.max(ends):.2f} s (target ≤ 10 s)")


if __name__ == "__main__":
    main()
