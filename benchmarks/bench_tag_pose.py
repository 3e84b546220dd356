"""A single AprilTag's pose against a board's at the same pixel noise, on rendered images.

Renders the simulated data sets' targets (:data:`handeye.realdata.simulated_world.TARGETS`: the 100 mm tag, the
9 × 7 ChArUco board, the 9 × 6 chessboard) at the eye-in-hand rotation design's views (900 mm away, tilted
25° about axes spread by the golden angle), with 2 gray levels of sensor noise, detects each target, solves each
view's pose (IPPE on the tag's four corners; IPPE + LM on the boards) and prints the RMS rotation error (deg), the
RMS error of the target centre's position (mm), the tag's median side in pixels and how often IPPE's second
solution comes close.  The numbers of ``handeye.realdata.pipeline.measurement.SINGLE_TAG_POSE_ERROR`` and
``BOARD_POSE_ERROR`` come from this script (``--views 40 --seed 0``).

Run: ``python benchmarks/bench_tag_pose.py [--views N] [--seed S]`` (about 8 s for 40 views).
"""

from __future__ import annotations

import argparse

import numpy as np

from handeye.realdata.simulated_world import simulated_design
from handeye.vision.pose_noise import pose_errors
from handeye.world.camera import project_points


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for name in ("apriltag", "charuco", "chessboard"):
        d = simulated_design(setup="eye_in_hand", target=name, n_views=args.views)
        Ws = d.Ts_target2cam()
        e = pose_errors(d.target, d.camera, Ws, sensor_noise=2.0, rng=np.random.default_rng(args.seed))
        rot, trans = e.rms()
        line = f"{name:>10}: {np.isfinite(e.rotation_deg).sum()} of {len(Ws)} found, RMS {rot:.3f}° and {trans:.3f} mm"
        if name == "apriltag":
            sides = [np.linalg.norm(np.diff(project_points(d.camera, W, d.target.object_points), axis=0, append=project_points(
                d.camera, W, d.target.object_points)[:1]), axis=1).mean() for W in Ws]
            line += (f"; tag {np.median(sides):.0f} px across (median); IPPE's second solution / first: min "
                     f"{np.nanmin(e.ambiguity):.1f}, median {np.nanmedian(e.ambiguity):.1f}; flipped {int(e.flipped.sum())}")
        print(line)


if __name__ == "__main__":
    main()
