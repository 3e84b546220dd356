"""load_dataset: a valid folder loads; every kind of bad input raises DatasetError naming file, row/key and value."""

import numpy as np
import pytest
from PIL import Image

from handeye.realdata.dataset import CameraSpec, DatasetError, load_dataset

TOML = """\
setup = "eye_in_hand"

[target]
type = "chessboard"
inner_corners = [8, 6]
square_mm = 30.0

[camera]
fx = 1333.3
fy = 1333.3
cx = 375.5
cy = 239.5
dist = [0.0, 0.0, 0.0, 0.0, 0.0]

[poses]
file = "poses.csv"
format = "xyz_rotvec"
angles = "rad"
unit = "m"
frame = "gripper2base"

[touch]
origin_base_mm = [77.94, 653.58, -675.23]
"""

HEADER = "image,x,y,z,rx,ry,rz\n"
ROWS = ["images/0.png,0.50,0.10,0.80,0.10,3.00,0.05",
        "images/1.png,0.55,0.00,0.75,-0.20,2.90,0.10",
        "# a comment line, skipped",
        "",
        "images/2.png,0.45,-0.10,0.85,0.30,3.05,-0.10",
        "images/3.png,0.60,0.05,0.70,0.00,2.80,0.20"]
# data rows: row 1 = line 2, row 2 = line 3, row 3 = line 6, row 4 = line 7

SQUARE_MATRIX = "0,-1,0,0.5,1,0,0,0.1,0,0,1,0.8,0,0,0,1"  # a quarter turn about z


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "images").mkdir()
    for k in range(5):
        (tmp_path / "images" / f"{k}.png").write_bytes(b"")
    (tmp_path / "dataset.toml").write_text(TOML, encoding="utf-8")
    (tmp_path / "poses.csv").write_text(HEADER + "\n".join(ROWS) + "\n", encoding="utf-8")
    return tmp_path


def edit_toml(root, old, new):
    text = (root / "dataset.toml").read_text(encoding="utf-8")
    assert old in text, old
    (root / "dataset.toml").write_text(text.replace(old, new, 1), encoding="utf-8")


def write_csv(root, text):
    (root / "poses.csv").write_text(text, encoding="utf-8")


def edit_row(root, row, old, new):
    """Replace `old` by `new` in data row `row` (1-based) of the valid pose file."""
    rows = [r for r in ROWS if r and not r.startswith("#")]
    lines = HEADER + "\n".join(ROWS) + "\n"
    assert old in rows[row - 1]
    write_csv(root, lines.replace(rows[row - 1], rows[row - 1].replace(old, new, 1)))


def use_format(root, fmt, rows, *, header, angles=None):
    edit_toml(root, 'format = "xyz_rotvec"\nangles = "rad"', f'format = "{fmt}"' + (f'\nangles = "{angles}"' if angles else ""))
    write_csv(root, header + "\n" + "\n".join(rows) + "\n")


def matrix_rows(first):
    return [f"images/0.png,{first}"] + [f"images/{k}.png,{SQUARE_MATRIX}" for k in (1, 2, 3)]


MATRIX_HEADER = "image," + ",".join(f"T{i}{j}" for i in range(4) for j in range(4))
QUAT_HEADER = "image,x,y,z,qx,qy,qz,qw"


def test_valid_folder_loads(folder):
    ds = load_dataset(folder)
    assert ds.setup == "eye_in_hand" and ds.n_views == 4
    assert [p.name for p in ds.images] == ["0.png", "1.png", "2.png", "3.png"]
    assert ds.Ts_gripper2base.shape == (4, 4, 4)
    np.testing.assert_allclose(ds.Ts_gripper2base[:, :3, 3], [[500, 100, 800], [550, 0, 750], [450, -100, 850], [600, 50, 700]],
                               rtol=0, atol=1e-9)
    assert ds.camera == CameraSpec(1333.3, 1333.3, 375.5, 239.5)
    np.testing.assert_array_equal(ds.p_touch_base_mm, [77.94, 653.58, -675.23])
    assert ds.target.object_points.shape == (48, 3)
    assert load_dataset(folder / "dataset.toml").n_views == 4


def test_touch_sigma_is_optional_and_read_in_mm(folder):
    assert load_dataset(folder).touch_sigma_mm is None
    edit_toml(folder, "origin_base_mm = [77.94, 653.58, -675.23]", "origin_base_mm = [77.94, 653.58, -675.23]\nsigma_mm = 0.5")
    assert load_dataset(folder).touch_sigma_mm == 0.5


def test_loaded_arrays_are_read_only(folder):
    ds = load_dataset(folder)
    with pytest.raises(ValueError, match="read-only"):
        ds.Ts_gripper2base[0, 0, 3] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        ds.p_touch_base_mm[0] = 0.0


def test_camera_omitted_means_calibrate(folder):
    text = (folder / "dataset.toml").read_text()
    start, end = text.index("[camera]"), text.index("[poses]")
    (folder / "dataset.toml").write_text(text[:start] + text[end:])
    assert load_dataset(folder).camera is None


def test_images_listed_apart(folder):
    edit_toml(folder, 'frame = "gripper2base"', 'frame = "gripper2base"\nimages = "images/*.png"')
    (folder / "images" / "10.png").write_bytes(b"")
    rows = [",".join(r.split(",")[1:]) for r in ROWS if r and not r.startswith("#")]
    write_csv(folder, "x,y,z,rx,ry,rz\n" + "\n".join(rows + ["0.5,0.2,0.8,0.1,3.0,0.0"] * 2) + "\n")
    ds = load_dataset(folder)
    assert [p.name for p in ds.images] == ["0.png", "1.png", "2.png", "3.png", "4.png", "10.png"]  # sorted by number


def test_unknown_key_names_it_and_lists_the_known_ones(folder):
    edit_toml(folder, "square_mm = 30.0", "square_mm = 30.0\nsquare_size = 30.0")
    with pytest.raises(DatasetError) as info:
        load_dataset(folder)
    message = str(info.value)
    assert "unknown key 'square_size'" in message and "known keys for type 'chessboard': type, inner_corners, square_mm" in message
    assert str(folder / "dataset.toml") in message


def no_toml(root):
    (root / "dataset.toml").unlink()


def bad_utf8(root):
    (root / "poses.csv").write_bytes(b"image,x\n\xff\xfe\xfa")


def missing_camera_file(root):
    edit_toml(root, "fx = 1333.3\nfy = 1333.3\ncx = 375.5\ncy = 239.5\ndist = [0.0, 0.0, 0.0, 0.0, 0.0]", 'file = "camera.yml"')


def camera_file_and_numbers(root):
    edit_toml(root, "fx = 1333.3", 'file = "camera.yml"\nfx = 1333.3')


def euler_format(root, seq):
    edit_toml(root, 'format = "xyz_rotvec"', f'format = "xyz_euler"\neuler = "{seq}"')


def duplicate_image(root):
    edit_row(root, 3, "images/2.png", "images/0.png")


def count_mismatch(root):
    edit_toml(root, 'frame = "gripper2base"', 'frame = "gripper2base"\nimages = ["images/0.png", "images/1.png", "images/2.png", "images/3.png"]')
    write_csv(root, "x,y,z,rx,ry,rz\n0.5,0.1,0.8,0.1,3.0,0.05\n0.5,0.1,0.8,0.2,3.0,0.05\n0.5,0.1,0.8,0.3,3.0,0.05\n")


def two_views(root):
    write_csv(root, HEADER + ROWS[0] + "\n" + ROWS[1] + "\n")


def reflection(root):
    use_format(root, "matrix", matrix_rows("-1,0,0,0.5,0,1,0,0.1,0,0,1,0.8,0,0,0,1"), header=MATRIX_HEADER)


BAD = {
    # the folder and its TOML
    "no dataset.toml": (no_toml, r"expected a data set folder holding dataset.toml, found no .*dataset\.toml"),
    "TOML syntax": (lambda r: edit_toml(r, "square_mm = 30.0", "square_mm = = 30"), r"dataset\.toml: not valid TOML: .*line 6"),
    "unknown top-level key": (lambda r: edit_toml(r, 'setup = "eye_in_hand"', 'setup = "eye_in_hand"\narm = "ur5"'),
                              r"dataset\.toml: unknown key 'arm'; known keys: setup, description, target"),
    "unknown key in [poses]": (lambda r: edit_toml(r, 'unit = "m"', 'unit = "m"\nunits = "m"'),
                               r"\[poses\] unknown key 'units' \(did you mean 'unit'\?\)"),
    "unknown key in [camera]": (lambda r: edit_toml(r, "fx = 1333.3", "fx = 1333.3\nk1 = 0.1"), r"\[camera\] unknown key 'k1'"),
    "unknown key in [touch]": (lambda r: edit_toml(r, "origin_base_mm", "origin_mm"), r"\[touch\] unknown key 'origin_mm'"),
    "missing setup": (lambda r: edit_toml(r, 'setup = "eye_in_hand"\n', ""), r"dataset\.toml: missing required key 'setup'"),
    "missing unit": (lambda r: edit_toml(r, 'unit = "m"\n', ""), r"\[poses\] missing required key 'unit'"),
    "missing square_mm": (lambda r: edit_toml(r, "square_mm = 30.0\n", ""), r"\[target\] missing required key 'square_mm' for type 'chessboard'"),
    "missing angles": (lambda r: edit_toml(r, 'angles = "rad"\n', ""), r"\[poses\] missing required key 'angles' for format 'xyz_rotvec'"),
    "unknown setup": (lambda r: edit_toml(r, '"eye_in_hand"', '"eye_on_hand"'),
                      r"key 'setup': expected one of 'eye_in_hand', 'eye_to_hand', got 'eye_on_hand' \(str\)"),
    "unknown target type": (lambda r: edit_toml(r, '"chessboard"', '"checkerboard"'), r"\[target\] key 'type': expected one of .*got 'checkerboard'"),
    "unknown format": (lambda r: edit_toml(r, '"xyz_rotvec"', '"xyz_quat"'), r"\[poses\] key 'format': expected one of 'matrix'.*got 'xyz_quat'"),
    "unknown unit": (lambda r: edit_toml(r, 'unit = "m"', 'unit = "cm"'), r"\[poses\] key 'unit': expected one of 'm', 'mm', got 'cm'"),
    "unknown frame": (lambda r: edit_toml(r, '"gripper2base"', '"tcp"'), r"\[poses\] key 'frame': expected one of 'gripper2base', 'base2gripper', got 'tcp'"),
    "unknown angles": (lambda r: edit_toml(r, 'angles = "rad"', 'angles = "degrees"'), r"\[poses\] key 'angles': expected one of 'rad', 'deg', got 'degrees'"),
    "bad euler sequence": (lambda r: euler_format(r, "xxy"), r"\[poses\] key 'euler': expected scipy's Euler sequence.*got 'xxy'"),
    "euler without xyz_euler": (lambda r: edit_toml(r, 'angles = "rad"', 'angles = "rad"\neuler = "xyz"'),
                                r"\[poses\] key 'euler': only used with format 'xyz_euler'"),
    "angles with matrix": (lambda r: edit_toml(r, 'format = "xyz_rotvec"', 'format = "matrix"'),
                           r"\[poses\] key 'angles': only used with formats xyz_rotvec, xyz_euler, got angles with format 'matrix'"),
    "string for a number": (lambda r: edit_toml(r, "square_mm = 30.0", 'square_mm = "30"'),
                            r"\[target\] key 'square_mm': expected a positive finite number, got '30' \(str\)"),
    "float corner count": (lambda r: edit_toml(r, "[8, 6]", "[8.0, 6]"),
                           r"\[target\] key 'inner_corners': expected \[inner corners per row, per column\], two integers ≥ 2, got \[8.0, 6\]"),
    "table expected": (lambda r: (edit_toml(r, "[touch]\norigin_base_mm = [77.94, 653.58, -675.23]", ""),
                                  edit_toml(r, 'setup = "eye_in_hand"', 'setup = "eye_in_hand"\ntouch = "yes"')),
                       r"key 'touch': expected a table \[touch\], got 'yes' \(str\)"),
    "negative focal length": (lambda r: edit_toml(r, "fx = 1333.3", "fx = -1333.3"), r"\[camera\] key 'fx': expected a positive finite number, got -1333.3"),
    "distortion of 3": (lambda r: edit_toml(r, "dist = [0.0, 0.0, 0.0, 0.0, 0.0]", "dist = [0.1, 0.0, 0.0]"),
                        r"\[camera\] `dist`: expected 4, 5, 8, 12 or 14 coefficients .*got 3"),
    "camera file and numbers": (camera_file_and_numbers, r"\[camera\] unknown key 'fx'; known keys with 'file'"),
    "camera file missing": (missing_camera_file, r"\[camera\] key 'file': expected an OpenCV FileStorage file, .*camera\.yml does not exist"),
    "negative touch sigma": (lambda r: edit_toml(r, "[77.94, 653.58, -675.23]", "[77.94, 653.58, -675.23]\nsigma_mm = -0.5"),
                             r"\[touch\] key 'sigma_mm': expected a non-negative number \(1σ per axis, mm\), got -0.5"),
    "touch sigma not a number": (lambda r: edit_toml(r, "[77.94, 653.58, -675.23]", "[77.94, 653.58, -675.23]\nsigma_mm = \"half\""),
                                 r"\[touch\] key 'sigma_mm': expected a finite number"),
    "touch of 2 numbers": (lambda r: edit_toml(r, "[77.94, 653.58, -675.23]", "[77.94, 653.58]"),
                           r"\[touch\] key 'origin_base_mm': expected a list of 3 finite numbers, got \[77.94, 653.58\]"),
    "charuco marker too big": (lambda r: edit_toml(r, 'type = "chessboard"\ninner_corners = [8, 6]',
                                                   'type = "charuco"\nsquares = [5, 7]\nmarker_mm = 30.0\ndictionary = "DICT_5X5_100"'),
                               r"\[target\] key 'marker_mm': expected a marker smaller than the square \(30 mm\), got 30 mm"),
    "charuco dictionary too small": (lambda r: edit_toml(r, 'type = "chessboard"\ninner_corners = [8, 6]',
                                                         'type = "charuco"\nsquares = [15, 15]\nmarker_mm = 22.0\ndictionary = "DICT_4X4_50"'),
                                     r"\[target\] key 'dictionary': a board of 15 × 15 squares needs 112 markers, got 'DICT_4X4_50' with 50"),
    "unknown dictionary": (lambda r: edit_toml(r, 'type = "chessboard"\ninner_corners = [8, 6]',
                                               'type = "charuco"\nsquares = [5, 7]\nmarker_mm = 22.0\ndictionary = "5X5_100"'),
                           r"\[target\] key 'dictionary': expected one of .*got '5X5_100'"),
    "description not a string": (lambda r: edit_toml(r, 'setup = "eye_in_hand"', 'setup = "eye_in_hand"\ndescription = 3'),
                                 r"key 'description': expected a string, got 3 \(int\)"),
    # the pose file
    "pose file missing": (lambda r: edit_toml(r, '"poses.csv"', '"nope.csv"'), r"\[poses\] key 'file': expected the pose file .*nope\.csv, it does not exist"),
    "pose file not UTF-8": (bad_utf8, r"poses\.csv: cannot read the pose file"),
    "empty pose file": (lambda r: write_csv(r, "# nothing yet\n"), r"poses\.csv: expected a header row \(image, x, y, z, rx, ry, rz\) .*got an empty file"),
    "no header": (lambda r: write_csv(r, "\n".join(ROWS) + "\n"), r"poses\.csv: line 1: expected a header row \(image, x, y, z, rx, ry, rz\) first, got numbers"),
    "header of 6 columns": (lambda r: write_csv(r, "image,x,y,z,rx,ry\n" + "\n".join(ROWS)),
                            r"poses\.csv: line 1 \(header\): expected 7 columns for format 'xyz_rotvec' .*got 6"),
    "row of 6 columns": (lambda r: edit_row(r, 2, ",2.90", ""),
                         r"poses\.csv: row 2 \(line 3\): expected 7 columns for format 'xyz_rotvec' \(image, x, y, z, rx, ry, rz\), got 6"),
    "non-numeric cell": (lambda r: edit_row(r, 3, "0.30", "abc"), r"poses\.csv: row 3 \(line 6\): column 5 \('rx'\): expected a number, got 'abc'"),
    "decimal comma": (lambda r: edit_row(r, 1, "0.50,", '"0,50",'), r"poses\.csv: row 1 \(line 2\): column 2 \('x'\): expected a number, got '0,50'"),
    "NaN": (lambda r: edit_row(r, 1, "0.50", "nan"), r"poses\.csv: row 1 \(line 2\): column 2 \('x'\): expected a finite number, got 'nan'"),
    "infinity": (lambda r: edit_row(r, 4, "0.20", "-inf"), r"poses\.csv: row 4 \(line 7\): column 7 \('rz'\): expected a finite number, got '-inf'"),
    "image missing": (lambda r: edit_row(r, 4, "images/3.png", "images/9.png"),
                      r"poses\.csv: row 4 \(line 7\): image 'images/9.png' does not exist \(looked for .*9\.png\)"),
    "empty image cell": (lambda r: edit_row(r, 2, "images/1.png", ""), r"poses\.csv: row 2 \(line 3\): expected an image path, got an empty cell"),
    "absolute image path": (lambda r: edit_row(r, 2, "images/1.png", str(r / "images" / "1.png")),
                            r"poses\.csv: row 2 \(line 3\): expected an image path relative to .*got the absolute path"),
    "duplicate image": (duplicate_image, r"poses\.csv: row 3 \(line 6\): image 'images/0.png' is already named by row 1 \(line 2\)"),
    "pose count vs images": (count_mismatch, r"poses\.csv: expected one pose row per listed image \(4 from .*\[poses\] key 'images'\), got 3 rows"),
    "absolute glob": (lambda r: edit_toml(r, 'frame = "gripper2base"', 'frame = "gripper2base"\nimages = "/images/*.png"'),
                      r"\[poses\] key 'images': expected a glob relative to .*got '/images/\*\.png'"),
    "glob matching nothing": (lambda r: edit_toml(r, 'frame = "gripper2base"', 'frame = "gripper2base"\nimages = "frames/*.jpg"'),
                              r"\[poses\] key 'images': expected the glob 'frames/\*\.jpg' to match image files"),
    "fewer than 3 views": (two_views, r"poses\.csv: expected at least 3 views .*got 2"),
    "rotation vector in degrees": (lambda r: edit_row(r, 2, "2.90", "172.0"),
                                   r"poses\.csv: row 2 \(line 3\): expected a rotation vector of norm ≤ 2π .*got norm 172 rad — suspicious: degrees read as radians\?"),
    "euler angles in degrees": (lambda r: (euler_format(r, "xyz"), edit_row(r, 1, "3.00", "170.0")),
                                r"poses\.csv: row 1 \(line 2\): expected Euler angles within ±2π rad, got \[0\.1, 170\.0, 0\.05\] \(rad\)"),
    "millimetres declared as metres": (lambda r: edit_row(r, 1, "0.50,0.10,0.80", "500.0,100.0,800.0"),
                                       r"poses\.csv: row 1 \(line 2\): expected a translation within 100 m of the base, got 948\.7 m with unit = 'm' — is the file in mm\?"),
    "matrix scaled": (lambda r: use_format(r, "matrix", matrix_rows("0,-1.01,0,0.5,1.01,0,0,0.1,0,0,1,0.8,0,0,0,1"), header=MATRIX_HEADER),
                      r"poses\.csv: row 1 \(line 2\): expected a rigid transform, max \|RᵀR − I\| ≤ 0\.0001, got 0\.0201"),
    "matrix reflection": (reflection, r"poses\.csv: row 1 \(line 2\): expected a rotation block with det = \+1, got det = -1 \(a reflection"),
    "matrix last row": (lambda r: use_format(r, "matrix", matrix_rows("0,-1,0,0.5,1,0,0,0.1,0,0,1,0.8,0.5,0,0,1"), header=MATRIX_HEADER),
                        r"poses\.csv: row 1 \(line 2\): expected the last matrix row \(T30, T31, T32, T33\) = \(0, 0, 0, 1\), got \[0\.5, 0\.0, 0\.0, 1\.0\]"),
    "matrix of 12 numbers": (lambda r: use_format(r, "matrix", ["images/0.png," + SQUARE_MATRIX[:-8]], header=MATRIX_HEADER),
                             r"poses\.csv: row 1 \(line 2\): expected 17 columns for format 'matrix' \(image, T00, .*got 13"),
    "quaternion not unit": (lambda r: use_format(r, "xyz_quat_xyzw", [f"images/{k}.png,0.5,0.1,0.8,0,0,0.75,0.75" for k in range(4)], header=QUAT_HEADER),
                            r"poses\.csv: row 1 \(line 2\): expected a unit quaternion \(\|‖q‖ − 1\| ≤ 0\.001\), got ‖q‖ = 1\.06066"),
}


@pytest.mark.parametrize(("edit", "match"), list(BAD.values()), ids=list(BAD))
def test_bad_input_raises_dataset_error(folder, edit, match):
    edit(folder)
    with pytest.raises(DatasetError, match=match):
        load_dataset(folder)


def test_dataset_error_is_a_value_error():
    assert issubclass(DatasetError, ValueError)


# ------------------------------------------------------------------ view names (relative, unique, natural order)
@pytest.fixture
def nested(tmp_path):
    """Twelve views stored as ``pose_<k>/image.png`` (blank images), their rows in the file's (lexical) order."""
    names = sorted(f"pose_{k}/image.png" for k in range(12))  # pose_0, pose_1, pose_10, pose_11, pose_2, …
    rows = []
    for name in names:
        k = int(name.split("_")[1].split("/")[0])
        (tmp_path / name).parent.mkdir()
        Image.new("L", (64, 48), 128).save(tmp_path / name)
        rows.append(f"{name},{0.5 + 0.01 * k:.2f},0.1,0.8,0.1,3.0,0.05")  # x encodes the view's number
    (tmp_path / "dataset.toml").write_text(TOML, encoding="utf-8")  # this module's set, its poses replaced below
    (tmp_path / "poses.csv").write_text("image,x,y,z,rx,ry,rz\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return tmp_path


def test_views_are_named_relative_to_the_data_set_and_sorted_naturally(nested):
    ds = load_dataset(nested)
    assert ds.view_names == [f"pose_{k}/image.png" for k in range(12)]
    # each pose travelled with its image: view k's x is 0.5 + 0.01 k m
    np.testing.assert_allclose(ds.Ts_gripper2base[:, 0, 3], [500.0 + 10.0 * k for k in range(12)], atol=1e-9)


def test_a_skipped_view_keeps_its_folder(nested):
    ds = load_dataset(nested)
    from handeye.realdata.calibrate import detect_views

    views = detect_views(ds, ds.target, threads=1)
    assert [v.image for v in views] == ds.view_names and not any(v.used for v in views)
    assert all(v.reason for v in views)
