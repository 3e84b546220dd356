"""AprilTag targets: the layout, the detection on rendered images, IPPE's two poses of one tag, and how coarsely one
tag determines a view's pose against a board at the same pixel noise."""

import numpy as np
import pytest

from handeye.core.transforms import invert_transform, matrix_from_rotvec, transform_from
from handeye.realdata.pipeline.measurement import AMBIGUITY_RATIO, BOARD_POSE_ERROR, SINGLE_TAG_POSE_ERROR
from handeye.realdata.simulated_world import TARGETS, simulated_design
from handeye.vision import opencv
from handeye.vision import targets as tg
from handeye.vision.pose_noise import pose_errors
from handeye.world.camera import paper_camera, project_points

TAG = tg.Target("apriltag", (1, 1), 48.0, 48.0, "DICT_APRILTAG_36h11", 0)
GRID = tg.Target("apriltag", (3, 2), 50.0, 40.0, "DICT_APRILTAG_36h11", 5)


def _view(tilt_deg, distance_mm=900.0, axis=(1.0, 0.4, 0.0)):
    axis = np.array(axis) / np.linalg.norm(axis)
    return transform_from(R=matrix_from_rotvec(np.radians(tilt_deg) * axis), t=np.array([10.0, -5.0, distance_mm]))


def _image(target, T, rng, noise=2.0):
    picture, A = opencv.target_picture(target, px_per_mm=8.0, margin_mm=0.5 * target.pitch_mm)
    img = opencv.render_target(picture, A, paper_camera(), T).astype(float) + noise * rng.standard_normal((480, 752))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def test_a_single_tag_is_centred_with_corners_in_arucos_order():
    s = 24.0
    assert np.allclose(TAG.object_points, [[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]])
    assert TAG.tag_ids.tolist() == [0]
    assert [s.name for s in tg.target_symmetries(TAG)] == ["identity"]


def test_a_grid_lists_its_tags_row_by_row_from_the_first_id():
    P = GRID.object_points.reshape(6, 4, 3)
    assert np.allclose(P.mean(axis=1)[:, :2], [[0, 0], [50, 0], [100, 0], [0, 50], [50, 50], [100, 50]])
    assert np.allclose(P[4, 2, :2] - P[4, 0, :2], [40.0, 40.0])  # bottom-right minus top-left of one tag: its side
    assert GRID.tag_ids.tolist() == [5, 6, 7, 8, 9, 10]
    assert len(tg.target_symmetries(GRID, include_flips=True)) == 1


@pytest.mark.parametrize("kwargs, message", [
    (dict(size=(1, 1), pitch_mm=48.0, marker_mm=48.0, dictionary="DICT_APRILTAG_36h11"), "`first_id`"),
    (dict(size=(1, 1), pitch_mm=48.0, marker_mm=48.0, dictionary="DICT_APRILTAG_36h11", first_id=-1), "`first_id`"),
    (dict(size=(2, 2), pitch_mm=40.0, marker_mm=40.0, dictionary="DICT_APRILTAG_36h11", first_id=0), "`marker_mm`: expected less than the tag pitch"),
    (dict(size=(1, 1), pitch_mm=48.0, dictionary="DICT_APRILTAG_36h11", first_id=0), "`marker_mm`, `dictionary`"),
])
def test_a_bad_apriltag_target_is_refused_naming_the_argument(kwargs, message):
    with pytest.raises(ValueError, match=message):
        tg.Target("apriltag", **kwargs)


def test_target_from_spec_reads_one_tag_and_a_grid():
    assert tg.target_from_spec({"type": "apriltag", "dictionary": "DICT_APRILTAG_36h11", "tag_mm": 48, "id": 0}) == TAG
    spec = {"type": "apriltag", "dictionary": "DICT_APRILTAG_36h11", "tag_mm": 40, "grid": [3, 2], "gap_mm": 10, "first_id": 5}
    assert tg.target_from_spec(spec) == GRID
    with pytest.raises(ValueError, match=r"\['gap_mm', 'first_id'\]"):
        tg.target_from_spec({"type": "apriltag", "dictionary": "DICT_APRILTAG_36h11", "tag_mm": 40, "grid": [3, 2]})


def test_a_rendered_tag_is_found_at_its_true_corners_and_another_id_is_not():
    rng = np.random.default_rng(0)
    T = _view(25.0, 600.0)
    img = _image(TAG, T, rng)
    det = opencv.detect_target(img, TAG)
    assert det.found and det.orientation == "unique" and det.ids.tolist() == [0, 1, 2, 3]
    # sub-pixel corners of an L-shaped corner at 2 gray levels of noise: within 0.5 px (0.12 px RMS measured)
    assert np.abs(det.image_points - project_points(paper_camera(), T, TAG.object_points)).max() < 0.5
    other = opencv.detect_target(img, tg.Target("apriltag", (1, 1), 48.0, 48.0, "DICT_APRILTAG_36h11", 7))
    assert not other.found and "no tag of id 7" in other.reason and "other ids of it seen: [0]" in other.reason


def test_a_grid_partly_out_of_view_gives_the_tags_seen_and_its_pose():
    rng = np.random.default_rng(1)
    T = _view(20.0) @ transform_from(R=np.eye(3), t=np.array([-285.0, 0.0, 0.0]))  # the left column out of the image
    det = opencv.detect_target(_image(GRID, T, rng), GRID)
    seen = sorted(set((det.ids // 4).tolist()))
    assert det.found and 0 < len(seen) < 6 and np.allclose(det.object_points, GRID.object_points[det.ids])
    W = opencv.extrinsics_from_points(det.image_points, det.object_points, paper_camera())
    E = invert_transform(T) @ W
    assert np.degrees(np.arccos((np.trace(E[:3, :3]) - 1) / 2)) < 0.5 and np.linalg.norm(E[:3, 3]) < 5.0


def test_ippe_gives_the_true_pose_first_from_exact_corners_and_the_flip_second():
    camera = paper_camera()
    T = _view(25.0, 600.0)
    uv = project_points(camera, T, TAG.object_points)
    Ts, rms = opencv.tag_pose_solutions(uv, TAG.object_points, camera)
    assert np.allclose(Ts[0], T, atol=1e-6) and rms[0] < 1e-6
    assert rms[1] > 0.1 and not np.allclose(Ts[1][:3, :3], T[:3, :3], atol=1e-3)
    with pytest.raises(ValueError, match="`object_points`: expected one tag's four corners"):
        opencv.tag_pose_solutions(uv, TAG.object_points[[1, 0, 2, 3]], camera)


def test_a_face_on_small_tag_is_ambiguous_and_a_tilted_near_one_is_not():
    rng = np.random.default_rng(2)
    ratios = {}
    for name, T in (("face-on", _view(0.0, 1500.0)), ("tilted", _view(30.0, 500.0))):
        det = opencv.detect_target(_image(TAG, T, rng), TAG)
        _, rms = opencv.tag_pose_solutions(det.image_points, det.object_points, paper_camera())
        ratios[name] = rms[1] / rms[0]
    assert ratios["face-on"] < AMBIGUITY_RATIO < ratios["tilted"]


def test_a_single_tag_determines_a_view_coarsely_against_a_board_as_the_warning_says():
    """The numbers calibrate's single-tag warning quotes, measured again (benchmarks/bench_tag_pose.py, 40 views, seed 0)."""
    measured = {}
    for name in ("apriltag", "charuco"):
        d = simulated_design(setup="eye_in_hand", target=name, n_views=40)
        e = pose_errors(TARGETS[name], d.camera, d.Ts_target2cam(), sensor_noise=2.0, rng=np.random.default_rng(0))
        assert np.isfinite(e.rotation_deg).all() and not e.flipped.any()
        measured[name] = e.rms()
    assert measured["apriltag"] == pytest.approx((SINGLE_TAG_POSE_ERROR["rotation_deg"], SINGLE_TAG_POSE_ERROR["translation_mm"]), rel=0.05)
    assert measured["charuco"] == pytest.approx((BOARD_POSE_ERROR["rotation_deg"], BOARD_POSE_ERROR["translation_mm"]), rel=0.05)
    assert measured["apriltag"][0] > 3 * measured["charuco"][0] and measured["apriltag"][1] > 10 * measured["charuco"][1]
