"""Another machine, emulated: every point a detector returns moved by a seeded 1e-5 px
(``HANDEYE_EMULATE_CORNER_JITTER_PX``), the size of the differences that last-bit arithmetic between two CPUs makes
in rendering and sub-pixel refinement.  The notebooks whose stored outputs come through detection, and the figure
staleness test, must still pass: what they store is what another machine reproduces (docs/reproducibility.md)."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from handeye.vision.opencv import JITTER_ENV, JITTER_SEED_ENV

ROOT = Path(__file__).resolve().parents[2]
#: The notebooks whose stored outputs go through rendered or real images, corner detection and what is fitted to it.
DETECTION_NOTEBOOKS = ("notebooks/05_simulated_arm_camera_board.ipynb", "notebooks/06_pipeline_images_to_x.ipynb",
                       "notebooks/10_calibrate_a_real_arm.ipynb", "notebooks/solutions/10_calibrate_a_real_arm_solutions.ipynb")
#: The calls through which a notebook's numbers come from detected corners.
DETECTION_CALLS = re.compile(r"\b(detect_corners|detect_target|simulate_protocol|protocol_monte_carlo|calibrate_dataset|"
                             r"measure_views|figure_extrinsics)\(")
#: The emulated cross-machine difference of a corner (px) and the seed of the one run CI affords (~1.5 min).
JITTER_PX, SEED = 1e-5, 1


def _code(path: Path) -> str:
    return "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code")


def test_every_notebook_that_goes_through_detection_is_run_perturbed():
    through = {str(p.relative_to(ROOT)) for p in sorted((ROOT / "notebooks").rglob("*.ipynb")) if DETECTION_CALLS.search(_code(p))}
    assert through == set(DETECTION_NOTEBOOKS)


@pytest.mark.slow  # the four notebooks and every figure, once, in a subprocess: ~1.5 min on one core
def test_nothing_fails_on_another_machine():
    env = {**os.environ, JITTER_ENV: str(JITTER_PX), JITTER_SEED_ENV: str(SEED)}
    run = subprocess.run([sys.executable, "-m", "pytest", "-c", str(ROOT / "pyproject.toml"), "--rootdir", str(ROOT),
                          "-p", "no:xdist", "-q", *DETECTION_NOTEBOOKS,
                          "tests/output/test_figures.py::test_committed_figure_is_not_stale"],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=480)
    assert run.returncode == 0, f"with {JITTER_ENV}={JITTER_PX}, {JITTER_SEED_ENV}={SEED}:\n" + run.stdout[-6000:] + run.stderr[-2000:]
