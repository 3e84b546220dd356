from dataclasses import replace

import numpy as np
import pytest

import handeye as he
from handeye.experiments import designs, noise
from handeye.experiments.noise import NOMINAL, REALISTIC, MeasurementErrors, NoiseModel
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def design():
    return designs.translation_design(paper_scene(distortion=True), 3)


def test_zero_errors_give_the_exact_measurements(design):
    m = noise.measurements_from_errors(design, MeasurementErrors.zeros(design))
    np.testing.assert_allclose(m.Ts_target2cam, design.Ts_target2cam, atol=1e-8)
    np.testing.assert_array_equal(m.Ts_gripper2base_true, design.Ts_gripper2base)
    np.testing.assert_array_equal(m.p_base_touched, design.T_target2base[:3, 3])
    for c, t in zip(m.corners, m.corners_true):
        np.testing.assert_array_equal(c, t)


def test_each_error_enters_where_the_model_says(design):
    e = MeasurementErrors.zeros(design)
    pos = np.array(e.position_mm, copy=True)
    pos[1] = [0.3, 0.0, 0.0]
    rot = np.array(e.rotation_rad, copy=True)
    rot[2] = [0.0, 0.0, 1e-3]
    touch = np.array([0.0, 0.0, 0.5])
    m = noise.measurements_from_errors(design, MeasurementErrors(pos, rot, e.corners_px, touch))
    np.testing.assert_allclose(m.Ts_gripper2base_true[1, :3, 3] - design.Ts_gripper2base[1, :3, 3], [0.3, 0, 0], atol=1e-12)
    angle = he.geodesic_angle(m.Ts_gripper2base_true[2, :3, :3], design.Ts_gripper2base[2, :3, :3])
    assert angle == pytest.approx(1e-3, rel=1e-9)
    np.testing.assert_allclose(m.p_base_touched - design.T_target2base[:3, 3], touch, atol=1e-12)
    np.testing.assert_array_equal(m.Ts_gripper2base, design.Ts_gripper2base)  # the controller reports the commanded poses


def test_random_errors_have_the_model_standard_deviations(design):
    model = NoiseModel(pixel_sigma_px=0.2, touch_sigma_mm=0.5, repeatability_sigma_mm=0.03, jitter_sigma_rad=1e-4)
    rng = np.random.default_rng(7)
    draws = [noise.random_errors(design, model, rng=rng) for _ in range(400)]
    # 400 draws: the standard deviation of a sample std is ≈ σ/√(2N); 5 % is > 4 of those for the smallest sample (1200 values)
    assert np.std([d.corners_px for d in draws]) == pytest.approx(0.2, rel=0.05)
    assert np.std([d.touch_mm for d in draws]) == pytest.approx(0.5, rel=0.05)
    assert np.std([d.position_mm for d in draws]) == pytest.approx(0.03, rel=0.05)
    assert np.std([d.rotation_rad for d in draws]) == pytest.approx(1e-4, rel=0.05)


def test_the_intrinsics_given_to_the_estimators_carry_the_calibration_errors(design):
    model = NoiseModel(focal_error=0.01, principal_point_error_px=2.0, k1_error=0.005)
    cam = model.camera_given(design.camera)
    assert cam.fx == pytest.approx(design.camera.fx * 1.01) and cam.cy == pytest.approx(design.camera.cy + 2.0)
    assert cam.dist[0] == pytest.approx(design.camera.dist[0] + 0.005)
    assert NoiseModel().camera_given(design.camera) is design.camera


def test_one_nominal_setting_with_its_sources():
    assert NOMINAL.repeatability_sigma_mm == pytest.approx(0.1 / 3.6, abs=1e-3)  # UR10 ±0.1 mm = RP ≈ 3.6 σ
    assert NOMINAL.jitter_sigma_deg == pytest.approx(0.005)
    assert REALISTIC.repeatability_sigma_mm == NOMINAL.repeatability_sigma_mm and REALISTIC.pixel_sigma_px > NOMINAL.pixel_sigma_px


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"pixel_sigma_px": -0.1}, r"`pixel_sigma_px`: expected a standard deviation ≥ 0, got -0.1"),
    ({"touch_sigma_mm": float("nan")}, r"`touch_sigma_mm`: expected a finite number, got nan"),
    ({"jitter_sigma_rad": "0.01"}, r"`jitter_sigma_rad`: expected a finite number, got '0.01'"),
    ({"repeatability_sigma_mm": True}, r"`repeatability_sigma_mm`: expected a finite number, got True"),
    ({"focal_error": 0.7}, r"`focal_error`: expected a relative error between −0.5 and 0.5, got 0.7"),
])
def test_bad_noise_model_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        NoiseModel(**kwargs)


def test_pixel_only_bound_applies_only_without_arm_errors(design):
    rot, trans = noise.pixel_only_bound(design, NoiseModel(pixel_sigma_px=0.1))
    assert rot > 0 and trans > 0
    assert noise.pixel_only_bound(design, NoiseModel(pixel_sigma_px=0.1, touch_sigma_mm=0.5))[1] is None
    assert noise.pixel_only_bound(design, replace(NOMINAL)) == (None, None)
    assert noise.pixel_only_bound(design, NoiseModel()) == (None, None)


def test_random_intrinsics_draws_leave_the_other_errors_alone(design):
    fixed = noise.random_errors(design, REALISTIC, rng=np.random.default_rng(5))
    drawn = noise.random_errors(design, REALISTIC, rng=np.random.default_rng(5), intrinsics="random")
    assert fixed.intrinsics is None
    for a in ("position_mm", "rotation_rad", "corners_px", "touch_mm"):
        np.testing.assert_array_equal(getattr(fixed, a), getattr(drawn, a))
    m = noise.measurements_from_errors(design, drawn, noise=REALISTIC)
    got = np.array([m.camera.fx, m.camera.fy, m.camera.cx, m.camera.cy, m.camera.dist[0]])
    true = np.array([design.camera.fx, design.camera.fy, design.camera.cx, design.camera.cy, design.camera.dist[0]])
    np.testing.assert_allclose(got - true, drawn.intrinsics, atol=1e-12)
    assert m.noise is REALISTIC
    # over many draws each error has the σ the fixed error means (2000 draws: ±1.6 % at 1σ; 10 % is > 6σ)
    many = np.array([noise.random_errors(design, REALISTIC, rng=np.random.default_rng(k), intrinsics="random").intrinsics
                     for k in range(2000)])
    np.testing.assert_allclose(many.std(axis=0), REALISTIC.intrinsics_sigma(design.camera), rtol=0.1)
    with pytest.raises(ValueError, match="`intrinsics`: expected one of fixed, random, got 'drawn'"):
        noise.random_errors(design, REALISTIC, rng=np.random.default_rng(5), intrinsics="drawn")


def test_full_model_bound_is_none_without_corner_noise_and_above_the_pixel_only_bound(design):
    assert noise.full_model_bound(design, NoiseModel(touch_sigma_mm=0.5)) == (None, None)
    pixel_only = NoiseModel(pixel_sigma_px=0.1)
    np.testing.assert_allclose(noise.full_model_bound(design, pixel_only), noise.pixel_only_bound(design, pixel_only), rtol=1e-6)
    full = noise.full_model_bound(design, NOMINAL)
    assert full[0] > noise.pixel_only_bound(design, pixel_only)[0]
