"""The concentric orbit: detected from the poses alone, Andreff and Li refused with the reason, the others exact."""

import inspect

import numpy as np
import pytest

import handeye as he
from handeye.calibration import observability, solvers
from handeye.calibration.names import SOLVERS
from handeye.vision import opencv
from handeye.experiments.designs import concentric_orbit_design, rotation_design
from handeye.world.scene import paper_scene

LINEAR = ("andreff", "li")


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


def _about(R, point):
    """Rotation `R` about `point` (base frame), as a 4 × 4."""
    return he.transform_from(R=R, t=point - R @ point)


def _orbit_poses(spread_mm, n=4, angle_deg=30.0):
    """Gripper poses turned about centres spread by `spread_mm` around one point 1.2 m in front of the gripper."""
    G0 = he.transform_from(R=he.matrix_from_rotvec([0.3, -0.2, 0.1]), t=[400.0, -150.0, 600.0])
    centre = G0[:3, :3] @ np.array([0.0, 0.0, 1200.0]) + G0[:3, 3]
    axes = [[1.0, 0.2, 0.1], [-0.3, 1.0, 0.2], [0.6, 0.6, -0.4], [0.1, -0.9, 0.5]]
    dirs = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.6, -0.8, 0.0]]
    out = [G0]
    for a, u in zip(axes[: n - 1], dirs):
        R = he.matrix_from_rotvec(np.radians(angle_deg) * np.asarray(a) / np.linalg.norm(a))
        out.append(_about(R, centre + spread_mm * np.asarray(u)) @ G0)
    return np.stack(out), np.linalg.solve(G0, np.append(centre, 1.0))[:3]


def _kappa(Gs):
    motions = [he.invert_transform(Gs[j]) @ Gs[i] for i in range(len(Gs)) for j in range(i + 1, len(Gs))]
    return observability.orbit_conditioning(np.stack(motions))[0]


def test_the_report_reads_the_robot_poses_only():
    # the data it reads: the robot poses (and the flag that skips checking them when the caller has)
    assert list(inspect.signature(observability.observability_report).parameters) == ["Ts_gripper2base", "check"]
    Gs, _ = _orbit_poses(0.0)
    r = observability.observability_report(Ts_gripper2base=Gs)  # no camera, board or extrinsics anywhere
    assert r.concentric_orbit
    # and it does not depend on where the base frame is
    T = he.transform_from(R=he.matrix_from_rotvec([1.0, 2.0, -0.5]), t=[900.0, -40.0, 300.0])
    moved = observability.observability_report(Ts_gripper2base=np.stack([T @ G for G in Gs]))
    assert moved.concentric_orbit
    np.testing.assert_allclose(moved.orbit_centre, r.orbit_centre, atol=1e-6)


def test_a_common_orbit_centre_is_found_in_the_gripper_frame():
    Gs, centre_gripper = _orbit_poses(0.0)
    r = observability.observability_report(Ts_gripper2base=Gs)
    assert r.classification == "healthy" and r.rotation_determined and r.translation_determined
    assert r.orbit_conditioning < 1e-12 and r.concentric_orbit
    np.testing.assert_allclose(r.orbit_centre, centre_gripper, atol=1e-6)
    for m in LINEAR:
        assert not r.support[m][0] and "every view orbits one point" in r.support[m][1]
    assert all(r.support[m][0] for m in SOLVERS if m not in LINEAR)
    assert "every view orbits one point" in r.summary


def test_rotations_about_the_gripper_origin_are_an_orbit_too():
    """Wrist rotations in place: the flange is the common fixed point, even with the arm's repeatability."""
    rng = np.random.default_rng(31)
    G0 = he.transform_from(R=he.matrix_from_rotvec([0.3, -0.2, 0.1]), t=[400.0, -150.0, 600.0])
    Gs = [G0]
    for a in np.eye(3):
        G = G0 @ he.transform_from(R=he.matrix_from_rotvec(np.radians(30.0) * a), t=np.zeros(3))
        G[:3, 3] += 0.028 * rng.standard_normal(3)
        Gs.append(G)
    r = observability.observability_report(Ts_gripper2base=np.stack(Gs))
    assert r.concentric_orbit and r.orbit_conditioning < 0.01 and np.linalg.norm(r.orbit_centre) < 1.0


def test_pure_translations_are_not_an_orbit():
    G0 = he.transform_from(R=np.eye(3), t=[400.0, -150.0, 600.0])
    Gs = np.stack([G0, G0 @ he.transform_from(R=np.eye(3), t=[0, 37.0, 0]), G0 @ he.transform_from(R=np.eye(3), t=[55.0, 0, 0])])
    r = observability.observability_report(Ts_gripper2base=Gs)
    assert not r.concentric_orbit and r.orbit_conditioning == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("side,flagged", [(0.98, True), (1.02, False)])
def test_the_threshold(side, flagged):
    """Spread the orbit centres until κ sits 2 % below or above CONCENTRIC_TOL: the flag flips there."""
    target = side * observability.CONCENTRIC_TOL
    lo, hi = 0.0, 400.0
    assert _kappa(_orbit_poses(lo)[0]) < target < _kappa(_orbit_poses(hi)[0])
    for _ in range(60):  # κ grows with the spread of the centres
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _kappa(_orbit_poses(mid)[0]) < target else (lo, mid)
    Gs, _ = _orbit_poses(hi)
    r = observability.observability_report(Ts_gripper2base=Gs)
    assert r.orbit_conditioning == pytest.approx(target, rel=1e-6)
    assert r.concentric_orbit == flagged
    for m in LINEAR:
        assert r.support[m][0] != flagged
    assert all(r.support[m][0] for m in SOLVERS if m not in LINEAR)


def _andreff_minimum_norm_miss(c_cam, T_cam2gripper, unit):
    """How far the minimum-norm member of Andreff's family misses t on a concentric orbit, in `unit` (mm, or the solver's).

    The orbit's centre is fixed in the camera (c_cam) and the gripper (c_g = R c_cam + t): every (αR, c_g − αR c_cam)
    solves the linear system; the least-squares solution minimises 3α² + |c_g − αR c_cam|² / unit², and OpenCV
    then normalises αR to R, keeping the translation: it misses t by (1 − α)·|c_cam| along R c_cam.
    """
    R, t = T_cam2gripper[:3, :3], T_cam2gripper[:3, 3]
    alpha = (R @ c_cam + t) @ (R @ c_cam) / (3 * unit**2 + c_cam @ c_cam)
    return (1 - alpha) * np.linalg.norm(c_cam)


@pytest.mark.parametrize("n_images", [3, 6, 10])
def test_andreff_on_the_concentric_orbit_misses_t_by_108_mm_along_r_c(scene, n_images):
    """Regression (the compare issue): the minimum-norm member of Andreff's one-parameter family, on exact data:
    108.06 mm off raw in mm; the solver, in the translations' median norm, takes another member (962–966 mm off)."""
    d = concentric_orbit_design(scene, n_images)
    Ws = d.Ts_target2cam
    c_cam = Ws[0, :3, :3] @ d.board.centroid + Ws[0, :3, 3]  # the same in every view
    np.testing.assert_allclose(Ws[:, :3, :3] @ d.board.centroid + Ws[:, :3, 3], np.tile(c_cam, (n_images, 1)), atol=1e-9)
    truth = he.invert_transform(d.T_gripper2cam)  # T_cam2gripper
    direction = truth[:3, :3] @ c_cam / np.linalg.norm(c_cam)
    G = d.Ts_gripper2base
    R_mm, t_mm = opencv.hand_eye_raw(G[:, :3, :3], G[:, :3, 3], Ws[:, :3, :3], Ws[:, :3, 3], "andreff")
    assert np.linalg.norm(t_mm - truth[:3, 3]) == pytest.approx(108.06, abs=0.01)
    assert _andreff_minimum_norm_miss(c_cam, truth, 1.0) == pytest.approx(108.06, abs=0.01)
    raw = solvers.calibrate_opencv(Ts_gripper2base=G, Ts_target2cam=Ws, method="andreff", check=False)
    np.testing.assert_allclose(raw.T_cam2gripper[:3, :3], truth[:3, :3], atol=1e-9)  # R is right
    dt = raw.T_cam2gripper[:3, 3] - truth[:3, 3]
    unit = solvers.length_unit_of(G, Ws)
    assert np.linalg.norm(dt) == pytest.approx(_andreff_minimum_norm_miss(c_cam, truth, unit), rel=1e-9)
    np.testing.assert_allclose(dt / np.linalg.norm(dt), direction, atol=1e-9)
    with pytest.raises(he.DegenerateMotionError, match="every view orbits one point.*Andreff's linear system trades the scale of R"):
        solvers.calibrate_opencv(Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=Ws, method="andreff")


def test_li_on_the_concentric_orbit_misses_t_along_the_orbit_centre(scene):
    d = concentric_orbit_design(scene, 6)
    Ws = d.Ts_target2cam
    c_cam = Ws[0, :3, :3] @ d.board.centroid + Ws[0, :3, 3]
    raw = solvers.calibrate_opencv(Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=Ws, method="li", check=False)
    dt = raw.T_gripper2cam[:3, 3] - d.T_gripper2cam[:3, 3]
    direction = c_cam - d.T_gripper2cam[:3, 3]  # t_gripper2cam pulled towards the orbit centre as the scale shrinks
    assert np.linalg.norm(dt) > 100.0
    np.testing.assert_allclose(dt / np.linalg.norm(dt), direction / np.linalg.norm(direction), atol=1e-9)
    with pytest.raises(he.DegenerateMotionError, match="every view orbits one point.*Li's linear system"):
        solvers.calibrate_opencv(Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=Ws, method="li")


@pytest.mark.parametrize("n_images", [3, 6, 10])
def test_the_default_rotation_design_is_well_clear_of_the_threshold(scene, n_images):
    r = observability.observability_report(Ts_gripper2base=rotation_design(scene, n_images).Ts_gripper2base)
    assert not r.concentric_orbit and r.orbit_conditioning > 4 * observability.CONCENTRIC_TOL
    assert all(r.support[m][0] for m in SOLVERS)
