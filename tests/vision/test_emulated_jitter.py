"""The other-machine emulation (HANDEYE_EMULATE_CORNER_JITTER_PX): off by default, and when on it moves every point
each detector returns by the stated amount, reproducibly for a given seed and image."""

import numpy as np
import pytest

from handeye import opencv, render
from handeye.vision import targets
from handeye.world import scene as world_scene

AMPLITUDE_PX = 1e-5


@pytest.fixture(scope="module")
def board_image():
    scene = world_scene.paper_scene(distortion=True)
    W = world_scene.true_extrinsics(scene, scene.T_gripper2base_A)
    img = render.render_board(scene.camera, scene.board, W, blur_px=0.7, noise_sigma=2.0, rng=np.random.default_rng(3))
    return scene.board, img


def _moves(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=1)


def test_the_jitter_is_off_by_default(board_image, monkeypatch):
    board, img = board_image
    monkeypatch.delenv(opencv.JITTER_ENV, raising=False)
    assert opencv.jitter_from_env() == (0.0, 0)
    np.testing.assert_array_equal(opencv.detect_corners(img, board), opencv.detect_corners(img, board))
    monkeypatch.setenv(opencv.JITTER_ENV, "0")
    clean = opencv.detect_corners(img, board)
    monkeypatch.delenv(opencv.JITTER_ENV)
    np.testing.assert_array_equal(clean, opencv.detect_corners(img, board))


def test_detect_corners_moves_every_corner_by_the_stated_amount(board_image, monkeypatch):
    board, img = board_image
    monkeypatch.delenv(opencv.JITTER_ENV, raising=False)
    clean = opencv.detect_corners(img, board)
    monkeypatch.setenv(opencv.JITTER_ENV, str(AMPLITUDE_PX))
    moved = opencv.detect_corners(img, board)
    # each corner by exactly the amplitude (float64 at ~500 px resolves 1e-13 px, so 1e-9 relative is round-off)
    np.testing.assert_allclose(_moves(moved, clean), AMPLITUDE_PX, rtol=1e-6)
    np.testing.assert_array_equal(moved, opencv.detect_corners(img, board))  # same seed, same image: same jitter
    monkeypatch.setenv(opencv.JITTER_SEED_ENV, "2")
    other = opencv.detect_corners(img, board)
    assert np.all(_moves(other, moved) > 0)
    np.testing.assert_allclose(_moves(other, clean), AMPLITUDE_PX, rtol=1e-6)


def _picture_seen(target, rng):
    """A distortion-free camera's view of `target`'s printed picture (a fronto-parallel pose, slightly turned)."""
    from handeye.core.transforms import transform_from
    from handeye.world.camera import PinholeCamera
    from scipy.spatial.transform import Rotation

    picture, A = opencv.target_picture(target)
    camera = PinholeCamera(width=640, height=480, fx=550.0, fy=550.0, cx=320.0, cy=240.0)
    centre = target.object_points.mean(axis=0)
    R = Rotation.from_rotvec([0.15, -0.1, 0.05]).as_matrix()
    T = transform_from(R=R, t=-R @ centre + [0.0, 0.0, 2.2 * np.ptp(target.object_points[:, 0]) + 200.0])
    return opencv.render_target(picture, A, camera, T)


@pytest.mark.parametrize("spec", [
    {"type": "chessboard", "inner_corners": [8, 6], "square_mm": 30.0},
    {"type": "charuco", "squares": [7, 5], "square_mm": 30.0, "marker_mm": 22.0, "dictionary": "DICT_5X5_100"},
    {"type": "circles", "grid": [7, 5], "spacing_mm": 30.0},
    {"type": "asymmetric_circles", "grid": [4, 7], "spacing_mm": 20.0},
])
def test_detect_target_moves_every_point_of_every_target_type(spec, monkeypatch):
    target = targets.target_from_spec(spec)
    img = _picture_seen(target, np.random.default_rng(4))
    monkeypatch.delenv(opencv.JITTER_ENV, raising=False)
    clean = opencv.detect_target(img, target)
    assert clean.found, clean.reason
    monkeypatch.setenv(opencv.JITTER_ENV, str(AMPLITUDE_PX))
    moved = opencv.detect_target(img, target)
    np.testing.assert_array_equal(moved.ids, clean.ids)
    np.testing.assert_allclose(_moves(moved.image_points, clean.image_points), AMPLITUDE_PX, rtol=1e-6)


@pytest.mark.parametrize("name, value, expected", [
    (opencv.JITTER_ENV, "a lot", "`HANDEYE_EMULATE_CORNER_JITTER_PX`: expected a number of pixels"),
    (opencv.JITTER_ENV, "-1e-5", "expected a finite number of pixels ≥ 0, got '-1e-5'"),
    (opencv.JITTER_SEED_ENV, "1.5", "`HANDEYE_EMULATE_CORNER_JITTER_SEED`: expected an integer seed, got '1.5'"),
])
def test_a_malformed_setting_is_refused_naming_the_variable(name, value, expected, monkeypatch):
    monkeypatch.setenv(opencv.JITTER_ENV, "1e-5")
    monkeypatch.setenv(name, value)
    with pytest.raises(ValueError, match=expected.replace("(", r"\(").replace(")", r"\)")):
        opencv.jitter_from_env()
