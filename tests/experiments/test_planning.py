from dataclasses import replace

import numpy as np
import pytest

from handeye.calibration.full_model import full_model_crb
from handeye.experiments import designs, planning, study
from handeye.experiments.noise import NOMINAL, NoiseModel
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


@pytest.mark.slow
def test_prediction_matches_monte_carlo(scene):
    d = designs.translation_design(scene, 3)
    model = replace(NOMINAL, jitter_sigma_rad=0.0)
    pred = planning.predict_accuracy(design=d, estimator="centroid", noise=model)
    rows = {r["method"]: r for r in study.run_cell(study.StudyCell(noise=model), trials=150, seed=2, scene=scene)}
    mc = rows["centroid"]
    # the bootstrap interval of 150 trials (±12 %), widened by 15 % for the linearisation
    assert mc["rotation_deg"]["rms_ci"][0] * 0.85 < pred.rotation_rms_deg < mc["rotation_deg"]["rms_ci"][1] * 1.15
    assert abs(sum(pred.rotation_share.values()) - 1) < 1e-9 and pred.rotation_share["pixel"] > 0.8


def test_prediction_and_monte_carlo_use_the_same_chain(scene):
    d = designs.translation_design(scene, 3)
    model = NoiseModel(pixel_sigma_px=0.05)
    pred = planning.predict_accuracy(design=d, estimator="paper_polar", noise=model)
    rot, _ = planning.monte_carlo(design=d, estimator="paper_polar", noise=model, trials=120, rng=np.random.default_rng(3))
    assert rot == pytest.approx(pred.rotation_rms_deg, rel=0.2)  # 120 trials: ±6.5 % (1σ) sampling error of an RMS


def test_intrinsics_errors_enter_as_a_random_source(scene):
    # the full model's reading: the noise model's intrinsics error is one σ of the calibration, independent per parameter
    d = designs.translation_design(scene, 3)
    model = NoiseModel(principal_point_error_px=5.0)
    pred = planning.predict_accuracy(design=d, estimator="paper_polar", noise=model)
    assert pred.rotation_share["intrinsics"] == pytest.approx(1.0, abs=1e-12) and pred.rotation_bias_deg < 1e-9
    assert pred.rotation_bound_deg is None  # no corner noise: exact corners, no finite bound
    rot, _ = planning.monte_carlo(design=d, estimator="paper_polar", noise=model, trials=120, rng=np.random.default_rng(4))
    assert rot == pytest.approx(pred.rotation_rms_deg, rel=0.2)  # 120 trials: ±6.5 % (1σ) sampling error of an RMS


def test_prediction_carries_the_full_model_bound(scene):
    d = designs.translation_design(scene, 3)
    pred = planning.predict_accuracy(design=d, estimator="centroid", noise=NOMINAL, n_touches=4)
    crb = full_model_crb(design=d, noise=NOMINAL, n_touches=4)
    # the prediction averages the touches into the noise model and takes one touch of that σ: the same bound
    assert pred.rotation_bound_deg == pytest.approx(crb.rotation_std_deg, rel=1e-6)
    assert pred.translation_bound_mm == pytest.approx(crb.translation_std_mm, rel=1e-6)
    assert pred.rotation_rms_deg > pred.rotation_bound_deg  # the centroid is not efficient (notebook 09: ≈ 1.4× the bound)
    assert sum(pred.rotation_share.values()) == pytest.approx(1.0, abs=1e-9) and set(pred.rotation_share) == {s[0] for s in planning.SOURCES}


@pytest.mark.slow
def test_the_efficient_estimator_is_predicted_at_the_bound(scene):
    # to first order the MAP estimate's error is (JᵀJ)⁻¹Jᵀr: propagated through ba_full, every source gives back the bound;
    # 3 % for the finite differences through an iterative solver (its tolerances are 1e-10)
    d = designs.rotation_design(scene, 3)
    pred = planning.predict_accuracy(design=d, estimator="ba_full", noise=NOMINAL)
    assert pred.rotation_rms_deg == pytest.approx(pred.rotation_bound_deg, rel=0.03)
    assert pred.translation_rms_mm == pytest.approx(pred.translation_bound_mm, rel=0.03)


def test_more_touches_shrink_the_touch_share(scene):
    d = designs.translation_design(scene, 3)
    model = NoiseModel(touch_sigma_mm=0.5)
    one = planning.predict_accuracy(design=d, estimator="paper_polar", noise=model)
    four = planning.predict_accuracy(design=d, estimator="paper_polar", noise=model, n_touches=4)
    assert four.translation_rms_mm == pytest.approx(one.translation_rms_mm / 2, rel=1e-6)
    with pytest.raises(ValueError, match="`n_touches`: expected a whole number ≥ 1, got 0"):
        planning.predict_accuracy(design=d, estimator="paper_polar", noise=model, n_touches=0)


def test_optical_axis_move_adds_a_view_along_the_optical_axis(scene):
    d = designs.translation_design(scene, 3)
    d4 = planning.design_with_optical_axis_move(d, 40.0)
    assert len(d4.Ts_gripper2base) == 4
    W3, W4 = d4.Ts_target2cam[2], d4.Ts_target2cam[3]
    np.testing.assert_allclose(W4[:3, 3] - W3[:3, 3], [0.0, 0.0, -40.0], atol=1e-9)  # the board comes 40 mm closer, nothing else
