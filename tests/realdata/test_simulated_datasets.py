"""Simulated data sets: written in the user's folder format, every step checked against truth.json; bad input refused."""

import json
from dataclasses import replace

import numpy as np
import pytest

from handeye.calibration.methods import estimate_x
from handeye.calibration.solvers import calibrate_opencv
from handeye.core.transforms import geodesic_angle, invert_transform, rotvec_from_matrix
from handeye.experiments.noise import NoiseModel
from handeye.realdata import simulated as sim
from handeye.realdata.dataset import load_dataset
from handeye.vision import opencv as ocv
from handeye.vision.targets import Target
from handeye.world.camera import project_points

#: Every supported combination; between them every pose format, both units, both angle units and both frames.
CASES = {
    "eye_in_hand-chessboard-rotations": dict(setup="eye_in_hand", target="chessboard", design="rotations", n_views=6,
                                             pose_format="xyz_rotvec", unit="m", angles="rad"),
    "eye_in_hand-charuco-rotations": dict(setup="eye_in_hand", target="charuco", design="rotations", n_views=6,
                                          pose_format="xyz_quat_wxyz", unit="mm", frame="base2gripper"),
    "eye_to_hand-chessboard-rotations": dict(setup="eye_to_hand", target="chessboard", design="rotations", n_views=6,
                                             pose_format="matrix", unit="m", frame="base2gripper"),
    "eye_to_hand-charuco-rotations": dict(setup="eye_to_hand", target="charuco", design="rotations", n_views=6,
                                          pose_format="xyz_euler", euler="ZYX", angles="deg", unit="mm"),
    "eye_in_hand-chessboard-translations": dict(setup="eye_in_hand", target="chessboard", design="translations", n_views=3,
                                                pose_format="xyz_quat_xyzw", unit="m"),
}
PAPER_SIZE = (752, 480)


def detect(path, target):
    return ocv.detect_target(ocv.read_gray(path), target, name=str(path))


@pytest.fixture(scope="module", params=list(CASES))
def written(request, tmp_path_factory):
    """(kwargs, folder, loaded data set, truth, detections) of one case, seed 20261213."""
    kwargs = CASES[request.param]
    folder = sim.write_simulated_dataset(tmp_path_factory.mktemp("sim") / request.param, rng=np.random.default_rng(20261213), **kwargs)
    ds = load_dataset(folder)
    return kwargs, folder, ds, sim.read_truth(folder), [detect(p, ds.target) for p in ds.images]


def test_folder_holds_the_data_set_and_its_truth(written):
    kwargs, folder, ds, truth, _ = written
    assert sorted(p.name for p in folder.iterdir()) == ["dataset.toml", "images", "poses.csv", "truth.json"]
    assert ds.setup == truth["setup"] == kwargs["setup"]
    assert ds.n_views == len(truth["views"]) == kwargs["n_views"]
    assert [p.relative_to(folder).as_posix() for p in ds.images] == [v["image"] for v in truth["views"]]
    assert ds.target == sim.TARGETS[kwargs["target"]]
    assert ds.declared["format"] == kwargs["pose_format"] and ds.declared["unit"] == kwargs["unit"]
    assert ds.declared["frame"] == kwargs.get("frame", "gripper2base")
    assert ds.declared["euler"] == kwargs.get("euler")
    assert not list(folder.parent.glob(".*.tmp-*")), "the temporary folder must be renamed into place"


def test_poses_read_back_equal_the_commanded_poses_in_mm(written):
    kwargs, _, ds, truth, _ = written
    commanded = np.stack([v["T_gripper2base_commanded"] for v in truth["views"]])
    np.testing.assert_allclose(ds.Ts_gripper2base[:, :3, 3], commanded[:, :3, 3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(ds.Ts_gripper2base[:, :3, :3], commanded[:, :3, :3], rtol=0, atol=1e-12)
    design = sim.simulated_design(setup=kwargs["setup"], target=kwargs["target"], design=kwargs["design"], n_views=kwargs["n_views"])
    np.testing.assert_allclose(commanded, design.Ts_gripper2base, rtol=0, atol=1e-12)  # the seed does not move the commands


def test_true_poses_are_the_commanded_ones_with_the_arm_errors_and_the_chain_holds(written):
    kwargs, _, _, truth, _ = written
    noise = truth["noise"]
    assert noise == {**vars(sim.DEFAULT_NOISE), "sensor_noise_gray": 2.0}
    for v in truth["views"]:
        G, G_true, W = v["T_gripper2base_commanded"], v["T_gripper2base_true"], v["T_target2cam_true"]
        dp = np.linalg.norm(G_true[:3, 3] - G[:3, 3])
        dw = np.degrees(geodesic_angle(G_true[:3, :3], G[:3, :3]))
        assert 0 < dp < 6 * noise["repeatability_sigma_mm"] and 0 < dw < 6 * np.degrees(noise["jitter_sigma_rad"])
        if kwargs["setup"] == "eye_in_hand":
            chain = truth["T_gripper2cam"] @ invert_transform(G_true) @ truth["T_target2base"]
            np.testing.assert_allclose(truth["T_cam2gripper"], invert_transform(truth["T_gripper2cam"]), rtol=0, atol=1e-12)
        else:
            chain = truth["T_base2cam"] @ G_true @ truth["T_target2gripper"]
            np.testing.assert_allclose(truth["T_cam2base"], invert_transform(truth["T_base2cam"]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(W, chain, rtol=0, atol=1e-9)
        assert W[:3, 2] @ W[:3, 3] > 0, "the target's printed side faces the camera"
        assert 700 < W[2, 3] < 1100


def test_images_exist_with_the_paper_camera_size(written):
    _, _, ds, truth, _ = written
    assert ds.image_size() == PAPER_SIZE == (truth["camera"]["width"], truth["camera"]["height"])
    for path in ds.images:
        image = ocv.read_gray(path)
        assert image.shape == PAPER_SIZE[::-1] and image.dtype == np.uint8
        assert image.min() < 40 and image.max() > 215


def test_target_detected_in_every_image_near_the_true_projections(written):
    _, _, ds, truth, detections = written
    camera = ds.pinhole_camera() or ocv_camera(truth)
    for det, v in zip(detections, truth["views"]):
        assert det.found, det.reason
        assert len(det.ids) == len(ds.target.object_points), "every point of the target is seen"
        np.testing.assert_array_equal(det.object_points, ds.target.object_points[det.ids])
        uv = project_points(camera, v["T_target2cam_true"], det.object_points)
        assert np.abs(det.image_points - uv).max() < 0.3


def ocv_camera(truth):
    from handeye.world.camera import PinholeCamera

    return PinholeCamera(**{k: (tuple(v) if k == "dist" else v) for k, v in truth["camera"].items()})


def test_pnp_with_the_given_intrinsics_recovers_the_true_target_pose(written):
    _, _, ds, truth, detections = written
    camera = ds.pinhole_camera()
    assert camera == ocv_camera(truth), "no intrinsics error in the default noise model"
    for det, v in zip(detections, truth["views"]):
        T = ocv.extrinsics_from_points(det.image_points, det.object_points, camera)
        W = v["T_target2cam_true"]
        assert np.linalg.norm(T[:3, 3] - W[:3, 3]) < 0.5
        assert np.degrees(geodesic_angle(T[:3, :3], W[:3, :3])) < 0.1


def test_hand_eye_calibration_of_the_loaded_data_recovers_the_truth(written):
    kwargs, _, ds, truth, detections = written
    camera = ds.pinhole_camera()
    Ws = np.stack([ocv.extrinsics_from_points(d.image_points, d.object_points, camera) for d in detections])
    if kwargs["design"] == "translations":  # the paper's method: 3 views, moves of 37 and 55 mm, so 0.1 mm of PnP error
        X = estimate_x("procrustes", Ts_gripper2base=ds.Ts_gripper2base, Ts_target2cam=Ws, p_base_touched=ds.p_touch_base_mm)
        assert np.degrees(geodesic_angle(X[:3, :3], truth["T_gripper2cam"][:3, :3])) < 1.0  # turns R by ~0.2°,
        assert np.linalg.norm(X[:3, 3] - truth["T_gripper2cam"][:3, 3]) < 10.0  # and t by 0.9 m × that (+ the touch)
        return
    sol = calibrate_opencv(Ts_gripper2base=ds.Ts_gripper2base, Ts_target2cam=Ws, method="park", setup=ds.setup)
    T_true = truth["T_cam2gripper"] if ds.setup == "eye_in_hand" else truth["T_cam2base"]
    assert np.degrees(geodesic_angle(sol.T_cam2mount[:3, :3], T_true[:3, :3])) < 0.1
    assert np.linalg.norm(sol.T_cam2mount[:3, 3] - T_true[:3, 3]) < 2.0


def _listed(node):
    if isinstance(node, dict):
        return {k: _listed(v) for k, v in node.items()}
    if isinstance(node, np.ndarray):
        return node.tolist()
    if isinstance(node, list):
        return [_listed(v) for v in node]
    return node


def test_truth_json_round_trips(written):
    _, folder, ds, truth, _ = written
    text = (folder / "truth.json").read_text(encoding="utf-8")
    assert json.loads(text) == _listed(truth)
    assert sim.truth_text(_listed(truth)) == text
    assert isinstance(truth["views"][0]["T_target2cam_true"], np.ndarray) and truth["views"][0]["q_rad"].shape == (6,)
    assert sim.read_truth(folder / "truth.json").keys() == truth.keys()
    assert truth["camera_given"] == {k: getattr(ds.camera, k) if k != "dist" else list(ds.camera.dist) for k in ("fx", "fy", "cx", "cy", "dist")}
    assert truth["poses"]["format"] == ds.declared["format"] and truth["design"]["n_views"] == ds.n_views
    assert str(folder) not in text, "no absolute paths: the same seed gives the same bytes anywhere"


def test_translation_design_is_the_papers_with_the_touch(written):
    kwargs, _, ds, truth, _ = written
    if kwargs["design"] != "translations":
        assert ds.p_touch_base_mm is None and truth["touch"] is None
        return
    G = ds.Ts_gripper2base
    np.testing.assert_allclose(G[1:, :3, :3], np.broadcast_to(G[0, :3, :3], (len(G) - 1, 3, 3)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.diff(G[:, :3, 3], axis=0), [[0, 37.0, 0], [55.0, 0, 0]], rtol=0, atol=1e-9)
    touch = truth["touch"]
    np.testing.assert_array_equal(ds.p_touch_base_mm, touch["origin_base_mm_written"])
    np.testing.assert_allclose(touch["origin_base_mm_true"], truth["T_target2base"][:3, 3], rtol=0, atol=0)
    assert 0 < np.linalg.norm(np.subtract(touch["origin_base_mm_written"], touch["origin_base_mm_true"])) < 6 * truth["noise"]["touch_sigma_mm"]


def test_rotation_design_is_rotation_rich_and_reachable(written):
    kwargs, _, ds, truth, _ = written
    if kwargs["design"] != "rotations":
        return
    G = ds.Ts_gripper2base if kwargs["setup"] == "eye_in_hand" else np.stack([invert_transform(g) for g in ds.Ts_gripper2base])
    rotvecs = [rotvec_from_matrix((invert_transform(G[0]) @ g)[:3, :3]) for g in G[1:]]
    angles = np.degrees([np.linalg.norm(w) for w in rotvecs])
    assert angles.min() > 15
    axes = [w / np.linalg.norm(w) for w in rotvecs]
    assert min(np.degrees(np.arccos(min(1.0, abs(a @ b)))) for i, a in enumerate(axes) for b in axes[i + 1:]) > 10
    from handeye.world.robot import forward_kinematics
    from handeye.world.scene import paper_scene

    arm = paper_scene().arm
    for v in truth["views"]:
        np.testing.assert_allclose(forward_kinematics(arm, v["q_rad"]), v["T_gripper2base_commanded"], rtol=0, atol=1e-5)


# ---------------------------------------------------------------- intrinsics, determinism, atomic writing

def test_zhang_omits_the_intrinsics_and_the_views_determine_them(tmp_path):
    folder = sim.write_simulated_dataset(tmp_path / "zhang", rng=np.random.default_rng(5), intrinsics="zhang", n_views=6)
    ds = load_dataset(folder)
    assert ds.camera is None and sim.read_truth(folder)["camera_given"] is None
    dets = [detect(p, ds.target) for p in ds.images]
    camera, rms, _ = ocv.intrinsics_from_points([d.image_points for d in dets], [d.object_points for d in dets], ds.image_size())
    f = sim.read_truth(folder)["camera"]["fx"]
    assert rms < 0.1
    assert abs(camera.fx / f - 1) < 0.015 and abs(camera.fy / f - 1) < 0.015
    assert abs(camera.cx - 375.5) < 10 and abs(camera.cy - 239.5) < 10


def test_intrinsics_errors_of_the_noise_model_are_in_the_camera_table(tmp_path):
    noise = replace(sim.DEFAULT_NOISE, focal_error=0.01, principal_point_error_px=3.0)
    folder = sim.write_simulated_dataset(tmp_path / "off", rng=np.random.default_rng(1), n_views=3, noise=noise, sensor_noise=0)
    ds, truth = load_dataset(folder), sim.read_truth(folder)
    assert ds.camera.fx == pytest.approx(1.01 * truth["camera"]["fx"], rel=1e-12)
    assert ds.camera.cx == pytest.approx(truth["camera"]["cx"] + 3.0, abs=1e-12)
    assert truth["noise"]["focal_error"] == 0.01 and truth["noise"]["sensor_noise_gray"] == 0.0


def _tree(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_the_same_seed_gives_the_same_bytes_and_the_commands_do_not_depend_on_it(tmp_path):
    kw = dict(setup="eye_to_hand", target="charuco", n_views=3)
    a = _tree(sim.write_simulated_dataset(tmp_path / "a", rng=np.random.default_rng(7), **kw))
    b = _tree(sim.write_simulated_dataset(tmp_path / "b", rng=np.random.default_rng(7), **kw))
    c = _tree(sim.write_simulated_dataset(tmp_path / "c", rng=np.random.default_rng(8), **kw))
    assert a == b
    assert a["poses.csv"] == c["poses.csv"] and a["dataset.toml"] == c["dataset.toml"]
    assert a["images/view_00.png"] != c["images/view_00.png"] and a["truth.json"] != c["truth.json"]


def test_an_existing_folder_is_replaced_only_when_asked_and_only_if_it_is_a_data_set(tmp_path):
    rng = np.random.default_rng(3)
    out = sim.write_simulated_dataset(tmp_path / "ds", rng=rng, n_views=3)
    with pytest.raises(FileExistsError, match="exists and is not empty; pass overwrite=True"):
        sim.write_simulated_dataset(out, rng=rng, n_views=3)
    sim.write_simulated_dataset(out, rng=rng, n_views=4, overwrite=True)
    assert load_dataset(out).n_views == 4 and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    other = tmp_path / "photos"
    other.mkdir()
    (other / "holiday.jpg").write_bytes(b"x")
    with pytest.raises(FileExistsError, match="holds no dataset.toml; overwrite=True replaces only a data set folder"):
        sim.write_simulated_dataset(other, rng=rng, n_views=3, overwrite=True)
    with pytest.raises(FileExistsError, match="expected a folder, got the file"):
        sim.write_simulated_dataset(other / "holiday.jpg", rng=rng, n_views=3)
    (tmp_path / "empty").mkdir()
    assert load_dataset(sim.write_simulated_dataset(tmp_path / "empty", rng=rng, n_views=3)).n_views == 3


def test_a_failure_leaves_no_half_written_folder(tmp_path, monkeypatch):
    rng = np.random.default_rng(4)
    old = sim.write_simulated_dataset(tmp_path / "old", rng=rng, n_views=3)
    before = _tree(old)
    calls = []

    def failing(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise OSError("disk full")
        return np.full(PAPER_SIZE[::-1], 128, np.uint8)

    monkeypatch.setattr(sim, "_render", failing)
    with pytest.raises(OSError, match="disk full"):
        sim.write_simulated_dataset(tmp_path / "new", rng=rng, n_views=3)
    calls.clear()
    with pytest.raises(OSError, match="disk full"):
        sim.write_simulated_dataset(old, rng=rng, n_views=3, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]
    assert _tree(old) == before


# ---------------------------------------------------------------- bad arguments

BAD = [
    (dict(rng=12345), ValueError, r"`rng`: expected a numpy.random.Generator .*got int"),
    (dict(setup="eye_on_hand"), ValueError, r"`setup`: expected one of 'eye_in_hand', 'eye_to_hand', got 'eye_on_hand'"),
    (dict(target="circles"), ValueError, r"`target`: expected one of 'chessboard', 'charuco', 'apriltag', got 'circles'"),
    (dict(target=Target("circles", (7, 5), 30.0)), ValueError, r"`target`: expected a chessboard, ChArUco or AprilTag Target .*got a 'circles'"),
    (dict(target=Target("chessboard", (15, 11), 30.0)), ValueError, r"`n_views`: could place only 0 views of the 15 × 11 chessboard .*smaller target"),
    (dict(design="spiral"), ValueError, r"`design`: expected one of 'rotations', 'translations', got 'spiral'"),
    (dict(design="translations", setup="eye_to_hand"), ValueError, r"`design`: 'translations' is the paper's eye-in-hand .*eye_to_hand"),
    (dict(n_views=2), ValueError, r"`n_views`: expected a whole number from 3 .*got 2"),
    (dict(n_views=6.0), ValueError, r"`n_views`: expected a whole number .*got 6.0"),
    (dict(n_views=True), ValueError, r"`n_views`: expected a whole number .*got True"),
    (dict(design="translations", n_views=7), ValueError, r"`n_views`: the translation design moves the chessboard out of the image at view 7; expected at most 6"),
    (dict(pose_format="xyz_quat"), ValueError, r"`pose_format`: expected one of 'matrix', .*got 'xyz_quat'"),
    (dict(unit="cm"), ValueError, r"`unit`: expected one of 'm', 'mm', got 'cm'"),
    (dict(angles="grad"), ValueError, r"`angles`: expected one of 'rad', 'deg', got 'grad'"),
    (dict(pose_format="matrix", angles="deg"), ValueError, r"`angles`: only used with pose formats xyz_rotvec, xyz_euler, got angles = 'deg'"),
    (dict(pose_format="xyz_euler"), ValueError, r"`euler`: expected scipy's Euler sequence.*got None"),
    (dict(pose_format="xyz_euler", euler="xxy"), ValueError, r"`euler`: expected scipy's Euler sequence.*got 'xxy'"),
    (dict(euler="xyz"), ValueError, r"`euler`: only used with format 'xyz_euler', got euler = 'xyz'"),
    (dict(frame="cam2base"), ValueError, r"`frame`: expected one of 'gripper2base', 'base2gripper', got 'cam2base'"),
    (dict(intrinsics="true"), ValueError, r"`intrinsics`: expected one of 'given', 'zhang', got 'true'"),
    (dict(intrinsics="zhang", design="translations"), ValueError, r"`intrinsics`: 'zhang' needs tilted views, got design = 'translations'"),
    (dict(noise=0.1), ValueError, r"`noise`: expected a handeye.experiments.noise.NoiseModel or None, got float"),
    (dict(noise=NoiseModel(pixel_sigma_px=0.1)), ValueError, r"`noise`: expected pixel_sigma_px = 0 .*sensor_noise.*got pixel_sigma_px = 0.1"),
    (dict(noise=NoiseModel(repeatability_sigma_mm=500.0)), ValueError, r"`noise`: view \d+: the arm errors move the target out of the image"),
    (dict(sensor_noise=-1.0), ValueError, r"`sensor_noise`: expected a standard deviation in 8-bit gray levels from 0 to 50, got -1.0"),
    (dict(sensor_noise=float("nan")), ValueError, r"`sensor_noise`: .*got nan"),
    (dict(overwrite="yes"), ValueError, r"`overwrite`: expected True or False, got 'yes'"),
    (dict(out_dir=None), ValueError, r"`out_dir`: expected a folder path, got None"),
]


@pytest.mark.parametrize("bad, error, message", BAD, ids=[next(iter(b)) + f"-{k}" for k, (b, _, _) in enumerate(BAD)])
def test_bad_arguments_are_refused_with_a_clear_message_before_anything_is_written(tmp_path, bad, error, message):
    kwargs = {"out_dir": tmp_path / "ds", "rng": np.random.default_rng(1), "n_views": 3, **bad}
    with pytest.raises(error, match=message):
        sim.write_simulated_dataset(kwargs.pop("out_dir"), **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_keyword_only_arguments():
    with pytest.raises(TypeError):
        sim.write_simulated_dataset("x", np.random.default_rng(1))  # type: ignore[misc]
    with pytest.raises(TypeError, match="rng"):
        sim.write_simulated_dataset("x")  # type: ignore[call-arg]


def test_first_view_gives_another_rich_design_and_is_checked():
    base = sim.simulated_design(setup="eye_in_hand", target="chessboard", design="rotations", n_views=6)
    other = sim.simulated_design(setup="eye_in_hand", target="chessboard", design="rotations", n_views=6, first_view=3)
    assert len(other.Ts_gripper2base) == 6
    assert not np.allclose(base.Ts_gripper2base, other.Ts_gripper2base)
    # the default is the old design: first_view=0 is the same set
    again = sim.simulated_design(setup="eye_in_hand", target="chessboard", design="rotations", n_views=6, first_view=0)
    np.testing.assert_array_equal(base.Ts_gripper2base, again.Ts_gripper2base)
    with pytest.raises(ValueError, match="`first_view`: expected a whole number in \\[0, 1000\\], got -1"):
        sim.simulated_design(first_view=-1)
    with pytest.raises(ValueError, match="`first_view`: only the rotation design"):
        sim.simulated_design(design="translations", n_views=4, first_view=2)
