import contextlib
import io
import json
from pathlib import Path

import pytest

from handeye.output.cli import main

ROOT = Path(__file__).resolve().parents[2]
#: The real data set of the repository (15 views; calibrate takes ~7 s on it).
ROS_DATASET = ROOT / "datasets" / "ros-industrial-test_set_10x10"

#: Every command that writes JSON, at small sizes (a few seconds each): name → arguments before ``--json``.
SMALL_RUNS = {
    "reproduce": ["reproduce"],
    "simulate": ["simulate", "--corners", "projected"],
    "compare": ["compare", "--trials", "3", "--workers", "1"],
    "achievable": ["achievable", "--trials", "3", "--workers", "1"],
    "study": ["study", "--trials", "2", "--workers", "1"],
    "calibrate": ["calibrate", str(ROS_DATASET), "--bootstrap", "10"],
}


@pytest.fixture(scope="session")
def command_runs(tmp_path_factory):
    """Each command of :data:`SMALL_RUNS` run once through :func:`main`: name → (exit status, stdout, its JSON).

    The study also writes its results file (``"study_results"``: the same stdout, that file's content).
    """
    out = tmp_path_factory.mktemp("runs")
    runs = {}
    for name, args in SMALL_RUNS.items():
        extra = ["--save-results", str(out / "study_results.json")] if name == "study" else []
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
            status = main([*args, "--json", str(out / f"{name}.json"), *extra])
        runs[name] = (status, stdout.getvalue(), json.loads((out / f"{name}.json").read_text(encoding="utf-8")))
    runs["study_results"] = (runs["study"][0], runs["study"][1], json.loads((out / "study_results.json").read_text(encoding="utf-8")))
    return runs
