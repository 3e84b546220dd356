"""The rotation content of a design and its translation factor, checked against the full-model bound."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handeye.calibration.design_strength import WEAK_FACTOR, rotation_content_from_poses
from handeye.calibration.full_model import FullModelPriors, crb_full_model
from handeye.experiments import designs
from handeye.world.scene import paper_scene

SCENE = paper_scene()
PRIORS = FullModelPriors(pixel_sigma_px=0.3, repeatability_sigma_mm=0.028, jitter_sigma_rad=np.radians(0.005))


def _largest_sigma_mm(Ts_gripper2base):
    c = crb_full_model(board=SCENE.board, camera=SCENE.camera, Ts_gripper2base=Ts_gripper2base, T_gripper2cam=SCENE.T_gripper2cam,
                       T_target2base=SCENE.T_target2base, priors=PRIORS)
    return float(np.sqrt(np.linalg.eigvalsh(c.cov[3:, 3:])[-1]))


def test_the_factor_follows_the_bound_where_the_design_is_weak():
    """The module's table: factor / bound's largest σ stays within 1.4–1.7 over orbits of 3–15° (a 5-fold range of σ)."""
    ratios = []
    for angle in (3.0, 5.0, 10.0, 15.0):
        G = designs.rotation_design(SCENE, n_images=16, angle_deg=angle).Ts_gripper2base
        ratios.append(rotation_content_from_poses(G).translation_factor / _largest_sigma_mm(G))
    assert 1.4 < min(ratios) and max(ratios) < 1.7, ratios


def test_pair_angles_below_20_degrees_are_weak_and_30_are_not():
    weak = rotation_content_from_poses(designs.rotation_design(SCENE, n_images=16, angle_deg=10.0).Ts_gripper2base)
    fine = rotation_content_from_poses(designs.rotation_design(SCENE, n_images=16, angle_deg=15.0).Ts_gripper2base)
    assert np.degrees(weak.largest_angle_rad) == pytest.approx(20.0, abs=0.5) and weak.weak
    assert np.degrees(fine.largest_angle_rad) == pytest.approx(30.0, abs=0.5) and not fine.weak
    assert weak.translation_factor > WEAK_FACTOR > fine.translation_factor
    assert "weak design" in weak.summary() and "20.0°" in weak.summary() and "add views turned 30–60°" in weak.summary()
    assert "enough" in fine.summary()


def test_the_small_rotation_set_of_the_issue_is_weak():
    """16 views whose largest pair rotation is ~19° (median ~12°), like the public set that went unflagged."""
    c = rotation_content_from_poses(designs.rotation_design(SCENE, n_images=16, angle_deg=9.65).Ts_gripper2base)
    assert c.weak and 19.0 < np.degrees(c.largest_angle_rad) < 19.6


def test_one_rotation_axis_leaves_a_direction_undetermined():
    G = np.stack([np.eye(4)] * 6)
    for k in range(6):
        G[k, :3, :3] = Rotation.from_rotvec([0, 0, np.radians(20 * k)]).as_matrix()
        G[k, :3, 3] = [10.0 * k, 0, 500]
    c = rotation_content_from_poses(G)
    assert not np.isfinite(c.translation_factor) and c.weak and "not at all" in c.summary()
    assert abs(c.weakest_direction[2]) == pytest.approx(1.0)  # along the common axis


def test_the_base_frame_does_not_matter():
    G = designs.rotation_design(SCENE, n_images=6, angle_deg=20.0).Ts_gripper2base
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = Rotation.from_rotvec([0.3, -1.0, 0.2]).as_matrix(), [100.0, -40.0, 7.0]
    a, b = rotation_content_from_poses(G), rotation_content_from_poses(T @ G)
    assert a.translation_factor == pytest.approx(b.translation_factor, rel=1e-9)
    assert a.median_angle_rad == pytest.approx(b.median_angle_rad, abs=1e-9)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="`Ts_gripper2base`: expected at least 2 poses"):
        rotation_content_from_poses(np.eye(4)[None])
    with pytest.raises(ValueError, match="Ts_gripper2base"):
        rotation_content_from_poses(np.ones((3, 4, 4)))
