"""Detection of every target type on synthetic images with known poses, not-found cases, and the real data set."""

from pathlib import Path

import numpy as np
import pytest

from handeye.core.transforms import geodesic_angle, matrix_from_rotvec
from handeye.vision import opencv as ocv
from handeye.vision import opencv_targets
from handeye.vision import targets as tg
from handeye.world.camera import PinholeCamera, project_points

CAMERA = PinholeCamera(width=640, height=480, fx=550.0, fy=550.0, cx=320.0, cy=240.0)
DATASET = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10"

TARGETS = {
    "chessboard 8x6 (180° symmetric)": tg.Target("chessboard", (8, 6), 30.0),
    "chessboard 7x6 (colours fix it)": tg.Target("chessboard", (7, 6), 30.0),
    "charuco 7x5": tg.Target("charuco", (7, 5), 40.0, 30.0, "DICT_5X5_100"),
    "circles 7x5": tg.Target("circles", (7, 5), 30.0),
    "circles 10x10 with origin dot": tg.Target("circles", (10, 10), 25.4),
    "asymmetric circles 4x11": tg.Target("asymmetric_circles", (4, 11), 20.0),
}


def pose_facing(target, rotvec, distance, shift=(0.0, 0.0)):
    """T_target2cam: the target's centre at (shift, distance) in the camera, turned by `rotvec`."""
    R = matrix_from_rotvec(rotvec)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.array([shift[0], shift[1], distance]) - R @ target.object_points.mean(axis=0)
    return T


def random_poses(target, rng, n=3):
    size = np.ptp(target.object_points[:, :2], axis=0).max()
    poses = []
    for _ in range(n):
        tilt = rng.uniform(0.15, 0.4) * rng.choice([-1, 1], 2)
        rotvec = np.array([tilt[0], tilt[1], rng.uniform(-np.pi, np.pi)])
        poses.append(pose_facing(target, rotvec, 3.0 * size, rng.uniform(-30, 30, 2)))
    return poses


def render(target, T, **kw):
    picture, A = ocv.target_picture(target, px_per_mm=16.0, origin_dot=kw.pop("origin_dot", False))
    return ocv.render_target(picture, A, CAMERA, T, supersample=8, **kw)


def matching_symmetry(target, detection, T_target2cam):
    """The symmetry in whose ordering `detection` was reported, and the largest pixel error in it."""
    errors = {}
    for s in tg.target_symmetries(target):
        truth = project_points(CAMERA, T_target2cam @ s.T_sym2target, detection.object_points, check_view=False)
        errors[s.name] = float(np.linalg.norm(detection.image_points - truth, axis=1).max())
    name = min(errors, key=errors.get)
    return next(s for s in tg.target_symmetries(target) if s.name == name), errors[name]


@pytest.mark.parametrize("key", list(TARGETS))
def test_detection_within_a_fifth_of_a_pixel_and_pnp_back_to_the_pose(key):
    target = TARGETS[key]
    rng = np.random.default_rng(20261213)
    for T in random_poses(target, rng):
        image = render(target, T, origin_dot=key.endswith("origin dot"))
        det = ocv.detect_target(image, target)
        assert det.found, det.reason
        sym, err = matching_symmetry(target, det, T)
        assert err < 0.2, f"{key}: {err:.3f} px"
        assert np.array_equal(det.object_points, target.object_points[det.ids])
        T_est = ocv.extrinsics_from_points(det.image_points, det.object_points, CAMERA)
        T_true = T @ sym.T_sym2target
        assert np.degrees(geodesic_angle(T_est[:3, :3], T_true[:3, :3])) < 0.3
        assert np.linalg.norm(T_est[:3, 3] - T_true[:3, 3]) < 2.0
        assert ocv.reprojection_rms(det.image_points, det.object_points, CAMERA, T_est) < 0.1
        assert T_est[:3, 2] @ T_est[:3, 3] > 0, "the target must be seen from its printed side (no mirrored ordering)"


@pytest.mark.parametrize("key, orientation", [("chessboard 7x6 (colours fix it)", "unique"), ("charuco 7x5", "unique"),
                                              ("circles 10x10 with origin dot", "origin dot"), ("asymmetric circles 4x11", "unique")])
def test_orderings_the_image_fixes_are_the_true_ones(key, orientation):
    target = TARGETS[key]
    rng = np.random.default_rng(7)
    for T in random_poses(target, rng, n=4):  # turned by up to ±180° about the optical axis
        det = ocv.detect_target(render(target, T, origin_dot=key.endswith("origin dot")), target)
        assert det.found and det.orientation == orientation
        truth = project_points(CAMERA, T, det.object_points, check_view=False)
        assert np.abs(det.image_points - truth).max() < 0.2


def test_symmetric_targets_are_reported_up_to_symmetry():
    target = TARGETS["circles 7x5"]
    det = ocv.detect_target(render(target, pose_facing(target, (0.2, -0.2, 2.5), 600)), target)
    assert det.found and det.orientation == "up to symmetry"
    assert {s.name for s in tg.target_symmetries(target)} == {"identity", "rot180"}


def test_origin_dot_is_point_0_and_twice_the_size():
    target = TARGETS["circles 10x10 with origin dot"]
    T = pose_facing(target, (0.25, 0.1, -2.0), 800)
    det = ocv.detect_target(render(target, T, origin_dot=True), target)
    assert det.ids[0] == 0 and det.sizes_px[0] == pytest.approx(2 * np.median(det.sizes_px), rel=0.15)
    assert np.linalg.norm(det.image_points[0] - project_points(CAMERA, T, target.object_points[:1])[0]) < 0.2


def test_charuco_partly_out_of_view_gives_the_corners_seen_with_their_ids():
    target = TARGETS["charuco 7x5"]
    T = pose_facing(target, (0.2, -0.1, 0.3), 450, shift=(150.0, 0.0))
    det = ocv.detect_target(render(target, T), target)
    assert det.found and 4 <= len(det.ids) < len(target.object_points)
    truth = project_points(CAMERA, T, det.object_points, check_view=False)
    assert np.all((truth[:, 0] >= 0) & (truth[:, 0] < CAMERA.width))
    assert np.abs(det.image_points - truth).max() < 0.2


def test_not_found_says_why():
    target = TARGETS["circles 7x5"]
    blank = np.full((480, 640), 128, np.uint8)
    det = ocv.detect_target(blank, target)
    assert not det.found and "contrast" in det.reason and len(det.image_points) == 0
    circles = render(target, pose_facing(target, (0.2, 0.1, 0.3), 600))
    det = ocv.detect_target(circles, TARGETS["chessboard 8x6 (180° symmetric)"])
    assert not det.found and "8 × 6" in det.reason
    wrong_dictionary = tg.Target("charuco", (7, 5), 40.0, 30.0, "DICT_4X4_50")
    det = ocv.detect_target(render(TARGETS["charuco 7x5"], pose_facing(target, (0.2, 0.1, 0.3), 600)), wrong_dictionary)
    assert not det.found and "DICT_4X4_50" in det.reason


def test_asymmetric_grid_with_even_rows_is_never_misassigned():
    # OpenCV's asymmetric-grid search sometimes assigns a 4 × 10 grid's rows wrongly (not a rigid relabelling):
    # such a detection must come back as not found, never as points.
    target = tg.Target("asymmetric_circles", (4, 10), 20.0)
    rng = np.random.default_rng(3)
    outcomes = []
    for T in [pose_facing(target, (0.1, -0.15, 0.05), 700)] + random_poses(target, rng, n=3):
        det = ocv.detect_target(render(target, T), target)
        outcomes.append(det.found)
        if det.found:
            assert matching_symmetry(target, det, T)[1] < 0.2
        else:
            assert "wrong assignment" in det.reason
    assert not outcomes[0]


@pytest.mark.parametrize("bad, match", [
    (dict(type="hexagons", size=(4, 4), pitch_mm=10.0), "`type`"),
    (dict(type="circles", size=(1, 4), pitch_mm=10.0), r"`size\[0\]`"),
    (dict(type="circles", size=(4, 4), pitch_mm=-1.0), "`pitch_mm`"),
    (dict(type="charuco", size=(5, 4), pitch_mm=30.0), "`dictionary`"),
    (dict(type="charuco", size=(5, 4), pitch_mm=30.0, marker_mm=35.0, dictionary="DICT_5X5_100"), "`marker_mm`"),
    (dict(type="chessboard", size=(8, 6), pitch_mm=30.0, dictionary="DICT_5X5_100"), "ChArUco and AprilTag only"),
])
def test_target_validation_names_the_argument(bad, match):
    with pytest.raises(ValueError, match=match):
        tg.Target(**bad)


def test_target_from_the_loader_keys():
    assert tg.target_from_spec({"type": "chessboard", "inner_corners": [8, 6], "square_mm": 30}) == tg.Target("chessboard", (8, 6), 30.0)
    spec = {"type": "charuco", "squares": [7, 5], "square_mm": 40, "marker_mm": 30, "dictionary": "DICT_5X5_100"}
    assert tg.target_from_spec(spec) == TARGETS["charuco 7x5"]
    assert tg.target_from_spec({"type": "circles", "grid": [10, 10], "spacing_mm": 25.4}).size == (10, 10)
    with pytest.raises(ValueError, match="spacing_mm"):
        tg.target_from_spec({"type": "circles", "grid": [10, 10]})


def test_charuco_object_points_are_opencvs():
    target = TARGETS["charuco 7x5"]
    board = opencv_targets._charuco_board(target)
    np.testing.assert_allclose(target.object_points, np.asarray(board.getChessboardCorners()).reshape(-1, 3), atol=1e-9)


def test_images_are_validated():
    with pytest.raises(ValueError, match="`image`: expected an 8-bit"):
        ocv.detect_target(np.zeros((480, 640)), TARGETS["circles 7x5"])
    with pytest.raises(ValueError, match="`target`"):
        ocv.detect_target(np.zeros((480, 640), np.uint8), {"type": "circles"})


# ------------------------------------------------------------------ the real data set
def _pose_file(path):
    values = dict(line.split(":") for line in path.read_text().splitlines() if ":" in line)
    x, y, z, qx, qy, qz, qw = (float(values[k]) for k in ("x", "y", "z", "qx", "qy", "qz", "qw"))
    R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                  [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                  [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, 1000.0 * np.array([x, y, z])  # m → mm
    return T


@pytest.fixture(scope="module")
def real_views():
    target = tg.Target("circles", (10, 10), 25.4)
    views = []
    for k in range(15):
        det = ocv.detect_target(ocv.read_gray(DATASET / "images" / f"{k}.png"), target, name=f"images/{k}.png")
        views.append((det, _pose_file(DATASET / "poses" / f"{k}.yaml")))
    return target, views


def test_real_data_set_every_view_found_with_its_origin_dot(real_views):
    target, views = real_views
    for det, _ in views:
        assert det.found, det.reason
        assert det.orientation == "origin dot" and det.ids[0] == 0
        T = ocv.extrinsics_from_points(det.image_points, det.object_points, CAMERA)
        assert ocv.reprojection_rms(det.image_points, det.object_points, CAMERA, T) < 1.0  # nominal intrinsics, no distortion


def test_real_data_set_robot_motion_agrees_with_the_origin_dot(real_views):
    target, views = real_views
    Ts = np.stack([ocv.extrinsics_from_points(d.image_points, d.object_points, CAMERA) for d, _ in views])
    Gs = np.stack([G for _, G in views])
    res = tg.resolve_symmetries(Ts, Gs, tg.target_symmetries(target), orientations=[d.orientation for d, _ in views])
    assert res.ok and all(c.symmetry == "identity" for c in res.choices)
    assert max(c.mismatch_deg for c in res.choices) < 6.0
    assert min(c.runner_up_deg for c in res.choices[1:]) > 25.0
