"""AprilTag targets in a data set: the [target] table, simulate --target apriltag then calibrate against the truth,
and the single-tag warnings (coarse pose, an ambiguous view, Zhang from four corners a view)."""

import json

import numpy as np
import pytest

import handeye as he
from handeye.core.transforms import matrix_from_rotvec, transform_from
from handeye.output.cli import main
from handeye.realdata.dataset import DatasetError, load_dataset
from handeye.realdata.pipeline.measurement import SINGLE_TAG_POSE_ERROR, measure_views, single_tag_poses
from handeye.realdata.pipeline.records import View
from handeye.realdata.simulated import read_truth, simulated_design, write_simulated_dataset
from handeye.vision import opencv
from handeye.vision.targets import Target
from handeye.world.camera import paper_camera

POSES = '[poses]\nfile = "poses.csv"\nformat = "xyz_rotvec"\nangles = "rad"\nunit = "m"\nframe = "gripper2base"\n'
ROWS = "image,x,y,z,rx,ry,rz\n" + "".join(f"images/{k}.png,0.5,0.{k},0.8,0.1,3.0,0.0{k}\n" for k in range(3))


def _folder(tmp_path, target_table):
    (tmp_path / "images").mkdir(parents=True)
    for k in range(3):
        (tmp_path / "images" / f"{k}.png").write_bytes(b"")
    (tmp_path / "poses.csv").write_text(ROWS, encoding="utf-8")
    (tmp_path / "dataset.toml").write_text(f'setup = "eye_to_hand"\n\n[target]\n{target_table}\n{POSES}', encoding="utf-8")
    return tmp_path


def test_one_tag_and_a_grid_of_tags_load_as_targets(tmp_path):
    one = _folder(tmp_path / "one", 'type = "apriltag"\ndictionary = "DICT_APRILTAG_36h11"\ntag_mm = 48.0\nid = 0\n')
    assert load_dataset(one).target == Target("apriltag", (1, 1), 48.0, 48.0, "DICT_APRILTAG_36h11", 0)
    grid = _folder(tmp_path / "grid", 'type = "apriltag"\ndictionary = "DICT_APRILTAG_25h9"\ntag_mm = 30\ngrid = [4, 3]\n'
                                      'gap_mm = 6\nfirst_id = 20\n')
    assert load_dataset(grid).target == Target("apriltag", (4, 3), 36.0, 30.0, "DICT_APRILTAG_25h9", 20)


@pytest.mark.parametrize("table, message", [
    ('dictionary = "DICT_APRILTAG_36h11"\ntag_mm = 48.0\n', r"missing required key 'id' for type 'apriltag' \(one tag"),
    ('dictionary = "DICT_5X5_100"\ntag_mm = 48.0\nid = 0\n', r"key 'dictionary': expected one of 'DICT_APRILTAG_16h5'"),
    ('dictionary = "DICT_APRILTAG_16h5"\ntag_mm = 48.0\nid = 30\n', r"key 'id': DICT_APRILTAG_16h5 has ids 0–29, got id = 30"),
    ('dictionary = "DICT_APRILTAG_16h5"\ntag_mm = 20\ngrid = [4, 4]\ngap_mm = 5\nfirst_id = 20\n',
     r"key 'first_id': DICT_APRILTAG_16h5 has ids 0–29, got first_id = 20 with 16 tags \(ids up to 35\)"),
    ('dictionary = "DICT_APRILTAG_36h11"\ntag_mm = 40\ngrid = [3, 2]\nfirst_id = 0\n', r"missing required key 'gap_mm'"),
    ('dictionary = "DICT_APRILTAG_36h11"\ntag_mm = 48.0\nid = -1\n', r"key 'id': expected a tag id, a whole number ≥ 0, got -1"),
    ('dictionary = "DICT_APRILTAG_36h11"\ntag_mm = 48.0\nid = 0\nsquare_mm = 30\n', r"unknown key 'square_mm'"),
])
def test_a_bad_apriltag_table_names_the_key(tmp_path, table, message):
    with pytest.raises(DatasetError, match=message):
        load_dataset(_folder(tmp_path, 'type = "apriltag"\n' + table))


#: X from a single tag: its per-view pose error is mostly a depth bias common to every view (SINGLE_TAG_POSE_ERROR:
#: 1.16 of its 1.23 mm), which more views do not average out, so X can be no better than one view's pose; twice a
#: view's RMS error allows the rotation design's lever arms.  Measured on seeds 1–4 (given intrinsics, 10 views):
#: 0.05–0.10° and 1.13–1.41 mm.
TOL_DEG = 2 * SINGLE_TAG_POSE_ERROR["rotation_deg"]
TOL_MM = 2 * SINGLE_TAG_POSE_ERROR["translation_mm"]


def test_simulate_apriltag_then_calibrate_recovers_the_truth_and_says_the_tag_is_coarse(tmp_path, capsys):
    out = tmp_path / "tag"
    assert main(["simulate", "--save-dataset", str(out), "--target", "apriltag", "--seed", "1"]) == 0  # intrinsics given by default
    assert "[camera]" in (out / "dataset.toml").read_text()
    assert main(["calibrate", str(out), "--bootstrap", "20", "--json", str(tmp_path / "cal.json")]) == 0
    d = json.loads((tmp_path / "cal.json").read_text())
    e = he.x_error(estimate=np.array(d["T_cam2gripper"]), truth=read_truth(out)["T_cam2gripper"])
    assert np.degrees(np.linalg.norm(e[:3])) < TOL_DEG and np.linalg.norm(e[3:]) < TOL_MM
    single = [w for w in d["warnings"] if "see a single tag" in w]
    assert len(single) == 1 and "10 of 10 views" in single[0] and "0.10° / 1.2 mm" in single[0] and "[camera]" not in single[0]
    assert not any("may be flipped" in w for w in d["warnings"])  # 25° tilts: IPPE's second solution ≥ 50× worse
    assert "see a single tag" in capsys.readouterr().out


def test_zhang_from_a_single_tag_is_said_to_be_poor(tmp_path):
    out = write_simulated_dataset(tmp_path / "zhang", rng=np.random.default_rng(5), target="apriltag", intrinsics="zhang", n_views=8,
                                  setup="eye_to_hand")
    warnings = measure_views(load_dataset(out)).warnings
    single = [w for w in warnings if w.code == "single-tag-pose"]
    assert len(single) == 1 and single[0].numbers["zhang"] and "give them in [camera]" in single[0].message


def test_a_face_on_tag_is_warned_as_possibly_flipped():
    camera = paper_camera()
    tag = Target("apriltag", (1, 1), 48.0, 48.0, "DICT_APRILTAG_36h11", 0)
    picture, A = opencv.target_picture(tag, px_per_mm=8.0, margin_mm=24.0)
    rng = np.random.default_rng(3)
    views = []
    for k, tilt in enumerate((0.0, 30.0)):
        T = transform_from(R=matrix_from_rotvec(np.radians(tilt) * np.array([0.8, 0.6, 0.0])), t=np.array([0.0, 0.0, 1500.0 - 900.0 * k]))
        img = np.clip(np.rint(opencv.render_target(picture, A, camera, T) + 2.0 * rng.standard_normal((480, 752))), 0, 255).astype(np.uint8)
        det = opencv.detect_target(img, tag)
        views.append(View(image=f"view_{k}.png", used=True, image_points=det.image_points, object_points=det.object_points))
    warnings = single_tag_poses(views, camera)
    assert [w.code for w in warnings] == ["single-tag-pose", "single-tag-ambiguous"]
    assert warnings[1].numbers["image"] == "view_0.png" and "may be flipped" in warnings[1].message
    assert all(v.T_target2cam is not None for v in views)


def test_the_single_tag_fits_both_setups_views():
    for setup in ("eye_in_hand", "eye_to_hand"):
        assert len(simulated_design(setup=setup, target="apriltag", n_views=10).Ts_gripper2base) == 10


def test_a_simulated_grid_of_tags_is_measured_like_a_board(tmp_path):
    grid = Target("apriltag", (4, 3), 55.0, 45.0, "DICT_APRILTAG_36h11", 3)
    out = write_simulated_dataset(tmp_path / "grid", rng=np.random.default_rng(6), target=grid, intrinsics="given", n_views=6,
                                  setup="eye_to_hand")
    assert load_dataset(out).target == grid
    m = measure_views(load_dataset(out))
    truth = read_truth(out)
    assert len(m.used) == 6 and not [w for w in m.warnings if w.code.startswith("single-tag")]
    for v, record in zip(m.used, truth["views"]):
        assert len(v.image_points) == 48  # every tag's four corners
        E = np.linalg.inv(np.array(record["T_target2cam_true"])) @ v.T_target2cam
        # this grid's pose error on 40 rendered views of the eye-in-hand design (pose_errors, seed 0): 0.064° and 0.65 mm RMS,
        # worst 0.12° (its L-shaped corners: 1.6× better than the 100 mm single tag, 2.7× worse than the ChArUco board)
        assert np.degrees(np.arccos(np.clip((np.trace(E[:3, :3]) - 1) / 2, -1, 1))) < 2 * 0.064 and np.linalg.norm(E[:3, 3]) < 2 * 0.65
