import numpy as np
import pytest

from handeye import camera as hc
from handeye import opencv, render, simulate
from handeye.world import scene as world_scene


@pytest.fixture(scope="module")
def scene():
    return world_scene.paper_scene(distortion=True)


def test_detected_corners_are_sub_pixel_accurate(scene, rng):
    W = world_scene.true_extrinsics(scene, scene.T_gripper2base_A)
    img = render.render_board(scene.camera, scene.board, W, blur_px=0.7, noise_sigma=2.0, rng=rng)
    true = hc.project_points(scene.camera, W, scene.board.corners)
    corners, order = opencv.orient_corners(opencv.detect_corners(img, scene.board), scene.board, true)
    rms = np.sqrt(((corners - true) ** 2).sum(axis=1).mean())
    assert rms < 0.1 and order in opencv.CORNER_ORDERS


def test_a_flipped_origin_is_detected_and_undone(scene):
    W = world_scene.true_extrinsics(scene, scene.T_gripper2base_A)
    true = hc.project_points(scene.camera, W, scene.board.corners)
    for order in opencv.CORNER_ORDERS:
        shuffled = opencv.reorder_corners(true, scene.board, order)
        back, found = opencv.orient_corners(shuffled, scene.board, true)
        assert found == order
        np.testing.assert_array_equal(back, true)


def test_board_not_found_names_the_image():
    blank = np.full((480, 752), 110, np.uint8)
    with pytest.raises(opencv.BoardNotFoundError, match="image at position B: board not found: the image has almost no contrast"):
        opencv.detect_corners(blank, hc.PAPER_BOARD, name="image at position B")
    noise = np.random.default_rng(3).integers(0, 255, (480, 752)).astype(np.uint8)
    with pytest.raises(opencv.BoardNotFoundError, match="view 3: board not found: OpenCV finds no 8 × 6"):
        opencv.detect_corners(noise, hc.PAPER_BOARD, name="view 3")


def test_exact_corners_give_the_exact_extrinsics(scene):
    W = world_scene.true_extrinsics(scene, scene.T_gripper2base_A)
    corners = hc.project_points(scene.camera, W, scene.board.corners)
    np.testing.assert_allclose(opencv.extrinsics_from_corners(corners, scene.board, scene.camera), W, atol=1e-8)


def test_zhang_calibration_recovers_the_intrinsics(scene, rng):
    views = world_scene.random_calibration_views(scene, 12, rng=rng)
    corner_sets = [hc.project_points(scene.camera, T, scene.board.corners) + 0.05 * rng.standard_normal((48, 2)) for T in views]
    cam, rms = opencv.calibrate_intrinsics(corner_sets, scene.board, (752, 480))
    assert rms < 0.1
    assert cam.fx == pytest.approx(scene.camera.fx, rel=5e-3)
    assert cam.dist[0] == pytest.approx(scene.camera.dist[0], abs=0.03)


def test_cv2_is_imported_in_one_module_only():
    """``import cv2`` stands in handeye/vision/opencv.py alone; its siblings take OpenCV from ``opencv.cv2_module``."""
    import re
    from pathlib import Path

    package = Path(opencv.__file__).resolve().parents[1]
    importers = sorted(p.relative_to(package).as_posix() for p in package.rglob("*.py")
                       if re.search(r"^\s*(import cv2|from cv2 import)", p.read_text(encoding="utf-8"), re.M))
    assert importers == ["vision/opencv.py"]
    assert opencv.cv2_module() is opencv._cv2()
