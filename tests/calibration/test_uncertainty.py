import numpy as np
import pytest

import handeye as he
from handeye import estimators, opencv
from handeye.experiments import designs
from handeye.experiments.noise import MeasurementErrors, measurements_from_errors
from handeye.world.camera import project_points
from handeye.paper.synthetic import random_rotation
from handeye.calibration import uncertainty
from handeye.world import scene as world_scene


@pytest.fixture(scope="module")
def scene():
    return world_scene.paper_scene(distortion=True)


def test_propagated_covariance_matches_monte_carlo_for_the_papers_estimator(scene):
    d = designs.translation_design(scene, 3)
    sigma = 0.05
    p_base = d.T_target2base[:3, 3]

    def estimate(corners):
        Ws = np.stack([opencv.extrinsics_from_corners(c, d.board, d.camera) for c in corners])
        return estimators.calibrate_translation_design(Ts_target2cam=Ws, Ts_gripper2base=d.Ts_gripper2base, p_base=p_base, estimator="paper_polar")

    exact = [project_points(d.camera, W, d.board.corners) for W in d.Ts_target2cam]
    pred = uncertainty.propagated_covariance(estimate, exact, sigma)
    rng = np.random.default_rng(11)
    errs = [he.x_error(estimate=estimate([c + sigma * rng.standard_normal(c.shape) for c in exact]), truth=d.T_gripper2cam) for _ in range(300)]
    rms_rot = np.degrees(np.sqrt(np.mean(np.sum(np.array(errs)[:, :3] ** 2, axis=1))))
    assert rms_rot == pytest.approx(pred.rotation_std_deg, rel=0.15)  # 300 trials: ~6 % sampling error


def test_crb_refuses_a_design_that_cannot_determine_x(scene):
    d = designs.translation_design(scene, 3)  # pure translations: T unobservable without the touch
    with pytest.raises(he.DegenerateMotionError, match="does not determine every parameter"):
        uncertainty.crb_rotation_design(board=d.board, camera=d.camera, Ts_gripper2base=d.Ts_gripper2base,
                                       T_gripper2cam=d.T_gripper2cam, T_target2base=d.T_target2base, sigma_px=0.1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_covariance_of_inverse_matches_sampled_inverses(seed):
    """First order: the covariance carried to T⁻¹ equals that of sampled inverses (small errors; 20,000 draws estimate a σ to 0.5 %, judged at ±2 %)."""
    from handeye.calibration.uncertainty import covariance_of_inverse
    from handeye.core.transforms import invert_transform, matrix_from_rotvec

    rng = np.random.default_rng(seed)
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(rng.normal(size=3))
    T[:3, 3] = rng.uniform(-300, 300, 3)
    A = rng.normal(size=(6, 6)) * np.r_[1e-4, 1e-4, 1e-4, 0.1, 0.1, 0.1][:, None]
    C = A @ A.T
    errs = []
    for d in rng.multivariate_normal(np.zeros(6), C, 20000):
        Ti = T.copy()
        Ti[:3, :3] = matrix_from_rotvec(d[:3]) @ T[:3, :3]
        Ti[:3, 3] += d[3:]
        errs.append(he.x_error(estimate=invert_transform(Ti), truth=invert_transform(T)))
    sampled = np.cov(np.array(errs).T)
    carried = covariance_of_inverse(C, T=T)
    np.testing.assert_allclose(np.sqrt(np.diag(carried)), np.sqrt(np.diag(sampled)), rtol=0.02)
    # the off-diagonal terms too, as correlations (a correlation from 20,000 draws is good to ±0.007; judged at ±0.03)
    scale = np.sqrt(np.outer(np.diag(sampled), np.diag(sampled)))
    np.testing.assert_allclose(carried / scale, sampled / scale, atol=0.03)
    # and the map is its own inverse: carrying twice gives the covariance back
    np.testing.assert_allclose(covariance_of_inverse(carried, T=invert_transform(T)), C, rtol=1e-9, atol=1e-15)


def test_covariance_of_inverse_names_a_bad_argument():
    from handeye.calibration.uncertainty import covariance_of_inverse

    with pytest.raises(ValueError, match="covariance"):
        covariance_of_inverse(np.eye(5), T=np.eye(4))
