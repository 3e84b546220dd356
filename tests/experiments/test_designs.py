"""Pose designs: the default rotation design is exact for every solver; the concentric orbit is a named pitfall."""

import numpy as np
import pytest

from handeye.calibration.full_model import FullModelPriors
from handeye.calibration.methods import estimate_x
from handeye.calibration.names import ROTATION_DESIGN_METHODS
from handeye.core.metrics import x_error
from handeye.experiments.designs import VIEW_MARGIN_PX, concentric_orbit_design, rotation_design, supported_methods
from handeye.world.camera import project_points
from handeye.world.scene import paper_scene

TOL_DEG, TOL_MM = 1e-3, 1e-2


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


def _exact_errors(design, method):
    """(deg, mm) of `method` on the design's exact extrinsics and exact corners."""
    Ws = design.Ts_target2cam
    corners = [project_points(design.camera, W, design.board.corners) for W in Ws]
    X = estimate_x(method, Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=Ws, corners=corners, board=design.board,
                   camera=design.camera, p_base_touched=design.T_target2base[:3, 3],
                   priors=FullModelPriors(pixel_sigma_px=0.1, repeatability_sigma_mm=0.03, jitter_sigma_rad=1e-4) if method == "ba_full" else None)
    e = x_error(estimate=X, truth=design.T_gripper2cam)
    return np.degrees(np.linalg.norm(e[:3])), np.linalg.norm(e[3:])


@pytest.mark.parametrize("n_images", [3, 6, 10])
def test_every_supported_method_is_exact_on_the_default_rotation_design(scene, n_images):
    d = rotation_design(scene, n_images)
    support = supported_methods(d)
    assert all(support[m][0] for m in ROTATION_DESIGN_METHODS + ("ba_full",)), {m: support[m][1] for m in ROTATION_DESIGN_METHODS}
    for m, (ok, _) in support.items():
        if ok:
            deg, mm = _exact_errors(d, m)
            assert deg <= TOL_DEG and mm <= TOL_MM, (m, deg, mm)


@pytest.mark.parametrize("n_images", [3, 6, 10])
def test_the_concentric_orbit_refuses_andreff_and_li_and_the_others_are_exact(scene, n_images):
    d = concentric_orbit_design(scene, n_images)
    support = supported_methods(d)
    for m in ("andreff", "li"):
        ok, reason = support[m]
        assert not ok and "every view orbits one point" in reason and "add views that move the camera off the orbit" in reason
    for m in ROTATION_DESIGN_METHODS + ("ba_full",):
        if m not in ("andreff", "li"):
            assert support[m][0], (m, support[m][1])
            deg, mm = _exact_errors(d, m)
            assert deg <= TOL_DEG and mm <= TOL_MM, (m, deg, mm)


def test_the_concentric_orbit_keeps_the_board_centre_in_one_place_of_the_camera_frame(scene):
    Ws = concentric_orbit_design(scene, 6).Ts_target2cam
    q = Ws[:, :3, :3] @ scene.board.centroid + Ws[:, :3, 3]
    np.testing.assert_allclose(q, np.tile(q[0], (6, 1)), atol=1e-9)
    q = rotation_design(scene, 6).Ts_target2cam
    q = q[:, :3, :3] @ scene.board.centroid + q[:, :3, 3]
    assert np.min([np.linalg.norm(a - b) for i, a in enumerate(q) for b in q[i + 1:]]) > 100.0  # mm: a different place each view


@pytest.mark.parametrize("make", [rotation_design, concentric_orbit_design])
def test_orbit_designs_are_deterministic_start_at_a_and_keep_the_board_in_the_image(scene, make):
    d = make(scene, 10)
    np.testing.assert_array_equal(d.Ts_gripper2base, make(scene, 10).Ts_gripper2base)
    np.testing.assert_array_equal(d.Ts_gripper2base[0], scene.T_gripper2base_A)
    np.testing.assert_array_equal(make(scene, 3).Ts_gripper2base, d.Ts_gripper2base[:3])  # more views extend, not reshuffle
    d.check_in_view()
    for W in d.Ts_target2cam:
        uv = project_points(d.camera, W, d.board.corners)
        assert uv.min() >= VIEW_MARGIN_PX and np.all(uv <= [d.camera.width - 1 - VIEW_MARGIN_PX, d.camera.height - 1 - VIEW_MARGIN_PX])
    R_A = d.Ts_gripper2base[0, :3, :3]
    angles = [np.degrees(np.arccos(np.clip((np.trace(R_A.T @ G[:3, :3]) - 1) / 2, -1, 1))) for G in d.Ts_gripper2base[1:]]
    np.testing.assert_allclose(angles, 30.0, atol=1e-6)  # every view turned by angle_deg from view A


def test_names(scene):
    assert rotation_design(scene, 3).name == "rotations" and concentric_orbit_design(scene, 3).name == "concentric_orbit"
