"""Issue 19 items 4 and 2: flagged views out of the answer (a few) or all kept (most: the model), and a disagreement
between consistent methods stated with its methods, axis and size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import handeye as he
from handeye.realdata.calibrate import calibrate_dataset, format_result
from handeye.realdata.dataset import load_dataset
from handeye.realdata.pipeline.bad_views import MIN_VIEWS_LEFT, MOST_FLAGGED_FRACTION, views_to_drop
from handeye.realdata.pipeline.disagreement import CONSISTENT_FACTOR, disagreement_warning, disagreements
from handeye.realdata.pipeline.records import MethodResult
from handeye.realdata.pipeline.uncertainty import Interval
from handeye.realdata.simulated import read_truth, write_simulated_dataset

REAL = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10"
#: The robot pose corrupted, and by how much: 3 mm along x and 0.0175 rad (1.0°) about x, as a slip in a pose file.
BAD_VIEW, SHIFT_M, TURN_RAD = 5, 0.003, 0.0175


def test_a_few_flagged_views_are_dropped_and_most_are_not():
    assert views_to_drop([2], 10) == [2]
    assert views_to_drop([1, 4], 10) == [1, 4]
    few = int(MOST_FLAGGED_FRACTION * 12)
    assert views_to_drop(list(range(few)), 12) == list(range(few))
    assert views_to_drop(list(range(few + 1)), 12) == []  # more than the share: the model, not the views
    assert views_to_drop([0], 10, abandoned=True) == []  # ba_full's snooping gave up: the priors do not fit
    assert views_to_drop([0], MIN_VIEWS_LEFT) == []  # too few would remain to cross-validate the refits
    assert views_to_drop([0], MIN_VIEWS_LEFT + 1) == [0]


@pytest.fixture(scope="module")
def corrupted(tmp_path_factory):
    path = write_simulated_dataset(tmp_path_factory.mktemp("bad") / "set", rng=np.random.default_rng(7), n_views=10)
    lines = (path / "poses.csv").read_text().splitlines()
    cells = lines[1 + BAD_VIEW].split(",")  # image, x, y, z (m), rx, ry, rz (rad)
    cells[1], cells[4] = repr(float(cells[1]) + SHIFT_M), repr(float(cells[4]) + TURN_RAD)
    lines[1 + BAD_VIEW] = ",".join(cells)
    (path / "poses.csv").write_text("\n".join(lines) + "\n")
    result = calibrate_dataset(load_dataset(path), rng=np.random.default_rng(7), bootstrap=10)
    return path, result


def test_a_corrupted_robot_pose_is_out_of_the_answer(corrupted):
    path, result = corrupted
    bad = f"images/view_{BAD_VIEW:02d}.png"
    view = next(v for v in result.views if v.image == bad)
    assert not view.used and view.reason.startswith("dropped from the answer") and view.correction_flag
    text = format_result(result)
    n_used = sum(v.used for v in result.views)
    assert n_used <= 9 and f"{n_used} of 10 views used" in text.splitlines()[0]  # the line is true
    assert f"  {bad}: dropped from the answer" in text  # listed among the views skipped, with its reason
    dropped = next(w for w in result.warning_records if w.code == "views-dropped")
    assert bad in dropped.message and "refitted" in dropped.message and "interval's half-width" in dropped.message
    # the answer without the bad view is far nearer the truth than the move dropping it made (measured: 0.13 mm
    # from the truth, the move ~3 mm) and within the interval
    e = he.x_error(estimate=result.best.T_cam2mount, truth=read_truth(path)["T_cam2gripper"])
    assert np.linalg.norm(e[3:]) < 0.25 * np.linalg.norm(dropped.numbers["move_translation_mm"])
    iv = result.uncertainty.interval
    assert np.all(np.abs(e[3:]) <= iv.translation_mm) and np.all(np.degrees(np.abs(e[:3])) <= iv.rotation_deg)
    assert result.to_dict()["views"][BAD_VIEW]["used"] is False


@pytest.mark.slow
def test_when_most_views_are_flagged_none_is_dropped_and_the_model_is_blamed():
    result = calibrate_dataset(load_dataset(REAL), rng=np.random.default_rng(0), bootstrap=5)
    assert all(v.used for v in result.views) and "15 of 15 views used" in format_result(result).splitlines()[0]
    most = next(w for w in result.warning_records if w.code == "flagged-most")
    assert most.numbers["flagged"] == 15 and "the fault is the model" in most.message and "none is dropped" in most.message
    assert not any(w.code == "views-dropped" for w in result.warning_records)


def _method(name: str, T: np.ndarray, refits: list[np.ndarray], holdout_mm: float) -> MethodResult:
    return MethodResult(name, T_cam2mount=T, holdout_translation_mm=holdout_mm, holdout_T_cam2mount=refits)


def _shifted(T: np.ndarray, dz_mm: float) -> np.ndarray:
    out = T.copy()
    out[2, 3] += dz_mm
    return out


def test_a_disagreement_beyond_the_methods_scatter_is_stated_with_its_axis_and_size():
    rng = np.random.default_rng(3)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix(), [10.0, 20.0, 30.0]
    refits = [_shifted(T, 0.05 * rng.standard_normal()) for _ in range(10)]  # the recommended method's, 0.05 mm scatter
    best = _method("ba_full", T, refits, 1.0)
    biased = _method("park", _shifted(T, 5.0), [_shifted(R, 5.0 + 0.05 * rng.standard_normal()) for R in refits], 1.2)
    noisy = _method("tsai", _shifted(T, 5.0), [_shifted(R, 30.0 * rng.standard_normal()) for R in refits], 1.3)
    far_off = _method("li", _shifted(T, 80.0), [_shifted(R, 80.0) for R in refits], 1.0 * CONSISTENT_FACTOR * 1.5)
    interval = Interval(rotation_deg=np.full(3, 0.1), translation_mm=np.full(3, 2.0), probability=0.9973, source="test")
    found = disagreements([best, biased, noisy, far_off], best, interval)
    # park is 5 mm off along z with 0.07 mm scatter: stated; tsai's 5 mm is within its 30 mm scatter; li is not
    # consistent with the data (held-out error beyond CONSISTENT_FACTOR × the lowest)
    assert [g.method for g in found] == ["park"]
    w = disagreement_warning(found, "ba_full", 0.9973)
    assert w.code == "methods-disagree" and "park +5 mm along z" in w.message and "±2 mm does not cover it" in w.message
    assert found[0].to_dict() == {**found[0].to_dict(), "method": "park", "axis": "along z", "unit": "mm", "covered": False}
    assert disagreement_warning([], "ba_full", 0.9973) is None
