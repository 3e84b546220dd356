"""Converters (ROS-Industrial, ViSP) write a folder that load_dataset reads back; OpenCV FileStorage camera files."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from scipy.spatial.transform import Rotation

from handeye.realdata.dataset import CameraSpec, DatasetError, load_dataset, natural_key
from handeye.realdata.formats import (camera_from_opencv_yaml, camera_from_ros_industrial, dataset_from_ros_industrial,
                                      dataset_from_visp, pose_vector_from_visp_file, read_opencv_yaml,
                                      target_from_ros_industrial)

ROS_I = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10"  # committed with its licence
CAL_DATA = ROS_I / "cal_data.yaml"
CHESSBOARD = {"type": "chessboard", "inner_corners": [8, 6], "square_mm": 30.0}


def _in_natural_order(entries):
    """cal_data.yaml's entries in the order load_dataset takes the views: the package's own key on the image paths.

    load_dataset sorts on the path relative to the converted folder, ``images/<name>`` as in cal_data.yaml (the
    first test checks it); by reference, on the paths into the ROS-I folder, which share their prefix.
    """
    return sorted(entries, key=lambda e: natural_key(e["image"]))


def test_ros_industrial_set_converts_and_loads(tmp_path):
    out = dataset_from_ros_industrial(CAL_DATA, target=target_from_ros_industrial(CAL_DATA), out_dir=tmp_path / "ros",
                                      camera=camera_from_ros_industrial(CAL_DATA))
    ds = load_dataset(out)
    assert ds.n_views == 15 and ds.setup == "eye_in_hand"  # static_camera: false
    assert ds.declared["format"] == "xyz_quat_xyzw" and ds.declared["unit"] == "m" and ds.declared["frame"] == "gripper2base"
    assert ds.Ts_gripper2base[0, 0, 3] == pytest.approx(716.9496300523684, abs=1e-9)  # x: 0.7169496300523684 m
    entries = _in_natural_order(yaml.safe_load(CAL_DATA.read_text())["data"])  # the views' order (images/2.png before 10)
    for T, entry in zip(ds.Ts_gripper2base, entries):
        pose = yaml.safe_load((ROS_I / entry["pose"]).read_text())
        np.testing.assert_allclose(T[:3, 3], [1000 * pose[k] for k in "xyz"], rtol=0, atol=1e-9)
        R = Rotation.from_quat([pose[k] for k in ("qx", "qy", "qz", "qw")]).as_matrix()
        np.testing.assert_allclose(T[:3, :3], R, rtol=0, atol=1e-9)
    assert [p.relative_to(out).as_posix() for p in ds.images] == [f"images/{Path(e['image']).name}" for e in entries]
    assert ds.target.type == "circles" and ds.target.size == (10, 10) and ds.target.pitch_mm == pytest.approx(25.4)
    assert ds.camera == CameraSpec(550.0, 550.0, 320.0, 240.0)
    assert ds.image_size() == (640, 480)
    assert ds.pinhole_camera().width == 640


def test_ros_industrial_images_by_reference(tmp_path):
    out = dataset_from_ros_industrial(CAL_DATA, target=CHESSBOARD, out_dir=tmp_path / "ros", copy_images=False)
    assert not (out / "images").exists()
    ds = load_dataset(out)
    assert ds.camera is None
    assert [p.resolve() for p in ds.images] == [(ROS_I / e["image"]).resolve() for e in _in_natural_order(yaml.safe_load(CAL_DATA.read_text())["data"])]
    first_row = (out / "poses.csv").read_text().splitlines()[1]
    assert first_row.startswith("../") and first_row.split(",")[0].endswith("images/0.png")


def test_ros_industrial_refuses_to_overwrite(tmp_path):
    dataset_from_ros_industrial(CAL_DATA, target=CHESSBOARD, out_dir=tmp_path)
    with pytest.raises(FileExistsError, match="dataset.toml exists; pass overwrite=True"):
        dataset_from_ros_industrial(CAL_DATA, target=CHESSBOARD, out_dir=tmp_path)
    dataset_from_ros_industrial(CAL_DATA, target=CHESSBOARD, out_dir=tmp_path, overwrite=True, setup="eye_to_hand")
    assert load_dataset(tmp_path).setup == "eye_to_hand"


@pytest.fixture
def ros_copy(tmp_path):
    """A small ROS-I style folder (3 views) to break."""
    src = tmp_path / "src"
    (src / "poses").mkdir(parents=True)
    (src / "images").mkdir()
    data = []
    for k in range(3):
        (src / "poses" / f"{k}.yaml").write_text(f"x: 0.{k + 5}\ny: 0.1\nz: 0.8\nqx: 0.0\nqy: 1.0\nqz: 0.0\nqw: 0.0\n")
        (src / "images" / f"{k}.png").write_bytes(b"")
        data.append({"pose": f"poses/{k}.yaml", "image": f"images/{k}.png"})
    (src / "cal_data.yaml").write_text(yaml.safe_dump({"data": data, "static_camera": True}))
    return src


def test_ros_industrial_small_copy_loads(ros_copy, tmp_path):
    ds = load_dataset(dataset_from_ros_industrial(ros_copy / "cal_data.yaml", target=CHESSBOARD, out_dir=tmp_path / "out"))
    assert ds.setup == "eye_to_hand" and ds.n_views == 3
    np.testing.assert_allclose(ds.Ts_gripper2base[:, :3, 3], [[500, 100, 800], [600, 100, 800], [700, 100, 800]], rtol=0, atol=1e-9)


@pytest.mark.parametrize(("edit", "match"), [
    (lambda s: (s / "poses" / "1.yaml").write_text("x: 0.5\ny: 0.1\nz: 0.8\nqx: 0\nqy: 1\nqz: 0\n"),
     r"poses/1\.yaml: expected keys x, y, z, qx, qy, qz, qw \(a pose in m and a quaternion\), missing qw"),
    (lambda s: (s / "poses" / "2.yaml").write_text("x: 0.5\ny: 0.1\nz: half\nqx: 0\nqy: 1\nqz: 0\nqw: 0\n"),
     r"poses/2\.yaml: expected numbers \(a pose in m and a quaternion\), got z = 'half'"),
    (lambda s: (s / "poses" / "0.yaml").unlink(), r"poses/0\.yaml: cannot read the ROS-Industrial pose file"),
    (lambda s: (s / "images" / "2.png").unlink(), r"cal_data\.yaml: data entry 3: expected the image .*images/2\.png to exist"),
    (lambda s: (s / "cal_data.yaml").write_text("data:\n  - pose: poses/0.yaml\n"),
     r"cal_data\.yaml: data entry 1: expected a mapping with string keys 'pose' and 'image'"),
    (lambda s: (s / "cal_data.yaml").write_text("data: [{pose: poses/0.yaml, image: images/0.png}]\n"),
     r"cal_data\.yaml: key 'static_camera': expected true or false to infer the setup, got None; pass setup="),
    (lambda s: (s / "cal_data.yaml").write_text("data: [\n"), r"cal_data\.yaml: the ROS-Industrial cal_data\.yaml is not valid YAML"),
], ids=["missing key", "not a number", "missing pose file", "missing image", "entry without image", "no static_camera", "bad YAML"])
def test_ros_industrial_bad_input(ros_copy, tmp_path, edit, match):
    edit(ros_copy)
    with pytest.raises(DatasetError, match=match):
        dataset_from_ros_industrial(ros_copy / "cal_data.yaml", target=CHESSBOARD, out_dir=tmp_path / "out")


# --- ViSP -------------------------------------------------------------------------------------------------

#: franka_pose_fPe_1.yaml of ViSP's apps/calibration/hand-eye/data-eye-in-hand, as vpPoseVector::saveYAML writes it.
VISP_YAML = "rows: 6\ncols: 1\ndata: \n  - [0.335091]\n  - [-0.0321497]\n  - [0.30857]\n  - [-3.01226]\n  - [0.0236777]\n  - [-0.451343]\n"
VISP_VALUES = [0.335091, -0.0321497, 0.30857, -3.01226, 0.0236777, -0.451343]


def visp_folder(root: Path, n: int, *, prefix: str = "", suffix: str = ".yaml") -> list[list[float]]:
    rng = np.random.default_rng(4242)
    root.mkdir(parents=True, exist_ok=True)
    vectors = []
    for k in range(1, n + 1):
        v = [float(x) for x in (*rng.uniform(-0.8, 0.8, 3), *Rotation.random(random_state=rng).as_rotvec())]
        vectors.append(v)
        if suffix == ".yaml":
            text = "# pose of the end-effector in the robot base frame\nrows: 6\ncols: 1\ndata:\n" + "".join(f"  - [{x!r}]\n" for x in v)
        else:
            text = "\n".join(repr(x) for x in v) + "\n"
        (root / f"{prefix}pose_rPe_{k}{suffix}").write_text(text)
        Image.new("L", (64, 48)).save(root / f"{prefix}image-{k}.png")
    return vectors


def test_visp_pose_file_as_visp_writes_it(tmp_path):
    (tmp_path / "franka_pose_fPe_1.yaml").write_text(VISP_YAML)
    assert pose_vector_from_visp_file(tmp_path / "franka_pose_fPe_1.yaml") == VISP_VALUES
    (tmp_path / "pose.txt").write_text("# tx ty tz tux tuy tuz\n[0.335091 -0.0321497 0.30857 -3.01226 0.0236777 -0.451343]\n")
    assert pose_vector_from_visp_file(tmp_path / "pose.txt") == VISP_VALUES


@pytest.mark.parametrize("suffix", [".yaml", ".txt"])
def test_visp_round_trip(tmp_path, suffix):
    vectors = visp_folder(tmp_path / "visp", 11, prefix="franka_", suffix=suffix)
    out = dataset_from_visp(tmp_path / "visp", target=CHESSBOARD, out_dir=tmp_path / "out", setup="eye_in_hand",
                            pose_pattern=f"franka_pose_rPe_%d{suffix}", image_pattern="franka_image-%d.png")
    ds = load_dataset(out)
    assert ds.n_views == 11 and ds.declared["format"] == "xyz_rotvec" and ds.declared["angles"] == "rad"
    assert [p.name for p in ds.images] == [f"franka_image-{k}.png" for k in range(1, 12)]  # by index: 10 and 11 last
    for T, v in zip(ds.Ts_gripper2base, vectors):
        np.testing.assert_allclose(T[:3, 3], 1000 * np.array(v[:3]), rtol=0, atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], Rotation.from_rotvec(v[3:]).as_matrix(), rtol=0, atol=1e-12)
    assert ds.image_size() == (64, 48)


@pytest.mark.parametrize(("edit", "match"), [
    (lambda d: (d / "image-2.png").unlink(), r"pose_rPe_2\.yaml: expected its image image-2\.png \(pattern 'image-%d\.png'\) in .*, it does not exist"),
    (lambda d: (d / "pose_rPe_3.yaml").write_text("rows: 6\ncols: 1\ndata:\n  - [0.1]\n  - [0.2]\n"),
     r"pose_rPe_3\.yaml: expected 6 × 1 = 6 values in 'data', got 2"),
    (lambda d: (d / "pose_rPe_1.yaml").write_text("pose: [0.1, 0.2]\n"), r"pose_rPe_1\.yaml: expected a vpPoseVector YAML file .*found no 'rows:' line"),
    (lambda d: [p.unlink() for p in d.glob("pose_rPe_*")], r"visp: expected pose files named like 'pose_rPe_%d\.yaml', found none"),
], ids=["image missing", "short data", "not a pose vector", "no pose files"])
def test_visp_bad_input(tmp_path, edit, match):
    visp_folder(tmp_path / "visp", 4)
    edit(tmp_path / "visp")
    with pytest.raises(DatasetError, match=match):
        dataset_from_visp(tmp_path / "visp", target=CHESSBOARD, out_dir=tmp_path / "out", setup="eye_in_hand")


def test_visp_image_pattern_needs_an_index(tmp_path):
    visp_folder(tmp_path / "visp", 3)
    with pytest.raises(ValueError, match=r"pattern 'image\.png': expected one %d \(or %0Nd\) for the view index, got 0"):
        dataset_from_visp(tmp_path / "visp", target=CHESSBOARD, out_dir=tmp_path / "out", setup="eye_in_hand", image_pattern="image.png")


def test_ros_industrial_same_image_names_refused_when_copying(ros_copy, tmp_path):
    """Copies go to out_dir/images/<name>: two sources of one name cannot both be copied; referenced, they can."""
    (ros_copy / "other").mkdir()
    (ros_copy / "other" / "0.png").write_bytes(b"")
    cal = ros_copy / "cal_data.yaml"
    cal.write_text(cal.read_text().replace("image: images/2.png", "image: other/0.png"))
    with pytest.raises(DatasetError, match=r"images .*images/0\.png and .*other/0\.png: expected distinct file names to copy"):
        dataset_from_ros_industrial(cal, target=CHESSBOARD, out_dir=tmp_path / "out")
    ds = load_dataset(dataset_from_ros_industrial(cal, target=CHESSBOARD, out_dir=tmp_path / "ref", copy_images=False))
    assert ds.images[2].resolve() == (ros_copy / "other" / "0.png").resolve()


def test_visp_images_by_reference(tmp_path):
    visp_folder(tmp_path / "visp", 3)
    out = dataset_from_visp(tmp_path / "visp", target=CHESSBOARD, out_dir=tmp_path / "out", setup="eye_to_hand", copy_images=False)
    assert load_dataset(out).images[0].resolve() == (tmp_path / "visp" / "image-1.png").resolve()


# --- OpenCV FileStorage -----------------------------------------------------------------------------------

CAMERA_YML = """{header}
---
calibration_time: "2026-01-01"
image_width: 752
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.3333333333333333e+03, 0., 375.5, 0., 1.3333333333333333e+03,
       239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -8.0000000000000002e-02, 1e-05, 0., 0., 0. ]
avg_reprojection_error: 0.12
"""


@pytest.mark.parametrize("header", ["%YAML:1.0", "%YAML 1.2"], ids=["opencv4", "opencv5"])
def test_opencv_yaml_reader(tmp_path, header):
    (tmp_path / "camera.yml").write_text(CAMERA_YML.format(header=header))
    doc = read_opencv_yaml(tmp_path / "camera.yml")
    assert doc["camera_matrix"].shape == (3, 3) and doc["distortion_coefficients"].shape == (1, 5)
    assert camera_from_opencv_yaml(tmp_path / "camera.yml") == {
        "fx": 1333.3333333333333, "fy": 1333.3333333333333, "cx": 375.5, "cy": 239.5,
        "dist": [-0.08, 1e-05, 0.0, 0.0, 0.0], "width": 752, "height": 480}


def dataset_with_camera_file(root: Path, yml: str) -> Path:
    visp_folder(root / "visp", 3)
    out = dataset_from_visp(root / "visp", target=CHESSBOARD, out_dir=root / "out", setup="eye_in_hand",
                            camera={"file": "camera.yml"})
    (out / "camera.yml").write_text(yml)
    return out


def test_dataset_with_camera_file(tmp_path):
    ds = load_dataset(dataset_with_camera_file(tmp_path, CAMERA_YML.format(header="%YAML:1.0")))
    assert ds.camera == CameraSpec(1333.3333333333333, 1333.3333333333333, 375.5, 239.5, (-0.08, 1e-05, 0.0, 0.0, 0.0), 752, 480)
    assert ds.camera.pinhole_camera().width == 752
    with pytest.raises(ValueError, match=r"`width`: the intrinsics are for images 752 × 480, got width = 64"):
        ds.pinhole_camera()  # the images are 64 × 48


@pytest.mark.parametrize(("old", "new", "match"), [
    ("rows: 3\n   cols: 3", "rows: 3\n   cols: 2", r"camera\.yml: key 'camera_matrix': expected 3 × 2 = 6 values in 'data', got 9"),
    ("1.3333333333333333e+03, 0., 375.5", "1.3333333333333333e+03, 2., 375.5",
     r"camera\.yml: key 'camera_matrix': expected \[\[fx, 0, cx\], \[0, fy, cy\], \[0, 0, 1\]\] \(no skew\)"),
    ("camera_matrix:", "K:", r"camera\.yml: expected a key 'camera_matrix' \(an !!opencv-matrix, 3 × 3\), got keys"),
    ("cols: 5\n   dt: d\n   data: [ -8.0000000000000002e-02, 1e-05, 0., 0., 0. ]",
     "cols: 8\n   dt: d\n   data: [ -8.0000000000000002e-02, 1e-05, 0., 0., 0., 0.1, 0., 0. ]",
     r"camera\.yml: `dist`: expected only \(k1, k2, p1, p2, k3\) to be non-zero .*got \[-0\.08, 1e-05, 0\.0, 0\.0, 0\.0, 0\.1"),
    ("   rows: 1\n   cols: 5", "   rows: 1\n   cols: 5\n  bad", r"camera\.yml: not valid YAML"),
    ("image_width: 752", "image_width: 752.5", r"camera\.yml: `width`: expected the image width in pixels"),
], ids=["data count", "skew", "no camera_matrix", "rational model", "bad YAML", "fractional width"])
def test_bad_camera_file(tmp_path, old, new, match):
    yml = CAMERA_YML.format(header="%YAML:1.0")
    assert old in yml
    out = dataset_with_camera_file(tmp_path, yml.replace(old, new))
    with pytest.raises(DatasetError, match=match):
        load_dataset(out)
