"""Pose rows ↔ transforms: seeded round trips for every format, known values, conventions, targets' points."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handeye.core.transforms import invert_transform
from handeye.realdata.dataset import TargetSpec, load_dataset
from handeye.realdata.formats import POSE_COLUMNS, row_from_transform, transform_from_row, write_dataset
from handeye.world.camera import Checkerboard

#: (format, angles, euler): every format, rotation vectors and Euler angles in rad and deg, extrinsic and intrinsic.
FORMATS = [("matrix", "rad", None), ("xyz_quat_xyzw", "rad", None), ("xyz_quat_wxyz", "rad", None),
           ("xyz_rotvec", "rad", None), ("xyz_rotvec", "deg", None),
           ("xyz_euler", "rad", "xyz"), ("xyz_euler", "deg", "xyz"), ("xyz_euler", "rad", "ZYX"),
           ("xyz_euler", "deg", "ZYX"), ("xyz_euler", "rad", "zyz"), ("xyz_euler", "deg", "XYZ")]
FORMAT_IDS = [f"{f}-{a}" + (f"-{e}" if e else "") for f, a, e in FORMATS]


def random_Ts_mm(seed: int, n: int = 12) -> np.ndarray:
    rng = np.random.default_rng(seed)
    Ts = np.tile(np.eye(4), (n, 1, 1))
    Ts[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix()
    Ts[:, :3, 3] = rng.uniform(-1500.0, 1500.0, (n, 3))
    return Ts


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize("unit", ["m", "mm"])
@pytest.mark.parametrize(("fmt", "angles", "euler"), FORMATS, ids=FORMAT_IDS)
def test_row_round_trip(fmt, angles, euler, unit):
    for T in random_Ts_mm(20261213):
        row = row_from_transform(T, format=fmt, unit=unit, angles=angles, euler=euler)
        assert len(row) == len(POSE_COLUMNS[fmt])
        back = transform_from_row(row, format=fmt, unit=unit, angles=angles, euler=euler)
        np.testing.assert_allclose(back, T, rtol=0, atol=1e-9)


@pytest.mark.parametrize("frame", ["gripper2base", "base2gripper"])
@pytest.mark.parametrize(("fmt", "angles", "euler"), FORMATS, ids=FORMAT_IDS)
def test_dataset_round_trip(tmp_path, fmt, angles, euler, frame):
    """A seeded pose set written in each format (m, as declared frame) loads back as Ts_gripper2base in mm to 1e-9."""
    Ts_gripper2base = random_Ts_mm(7)
    (tmp_path / "images").mkdir()
    rows = []
    for k, T in enumerate(Ts_gripper2base):
        (tmp_path / "images" / f"{k}.png").write_bytes(b"")
        T_file = T if frame == "gripper2base" else invert_transform(T)
        rows.append((f"images/{k}.png", row_from_transform(T_file, format=fmt, unit="m", angles=angles, euler=euler)))
    poses = {"format": fmt, "unit": "m", "frame": frame}
    if fmt in ("xyz_rotvec", "xyz_euler"):
        poses["angles"] = angles
    if euler:
        poses["euler"] = euler
    write_dataset(tmp_path, setup="eye_in_hand", target={"type": "chessboard", "inner_corners": [8, 6], "square_mm": 30.0},
                  poses=poses, rows=rows)
    ds = load_dataset(tmp_path)
    np.testing.assert_allclose(ds.Ts_gripper2base, Ts_gripper2base, rtol=0, atol=1e-9)
    assert ds.declared == {"file": "poses.csv", "format": fmt, "unit": "m", "frame": frame,
                           "angles": poses.get("angles"), "euler": euler}


QUARTER_TURN_Z = Rz(math.pi / 2)
S = math.sqrt(0.5)


@pytest.mark.parametrize(("fmt", "angles", "rotation"), [
    ("xyz_quat_xyzw", "rad", [0.0, 0.0, S, S]),
    ("xyz_quat_wxyz", "rad", [S, 0.0, 0.0, S]),
    ("xyz_rotvec", "rad", [0.0, 0.0, math.pi / 2]),
    ("xyz_rotvec", "deg", [0.0, 0.0, 90.0]),
], ids=["quat_xyzw", "quat_wxyz", "rotvec_rad", "rotvec_deg"])
def test_known_quarter_turn_about_z(fmt, angles, rotation):
    T = transform_from_row([0.1, -0.2, 0.3, *rotation], format=fmt, unit="m", angles=angles)
    np.testing.assert_allclose(T[:3, :3], QUARTER_TURN_Z, rtol=0, atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], [100.0, -200.0, 300.0], rtol=0, atol=1e-12)


def test_matrix_row_is_row_major():
    M = np.eye(4)
    M[:3, :3] = QUARTER_TURN_Z
    M[:3, 3] = [1.0, 2.0, 3.0]
    np.testing.assert_allclose(transform_from_row(M.ravel(), format="matrix", unit="mm"), M, rtol=0, atol=1e-15)


def test_euler_extrinsic_and_intrinsic_conventions():
    """Lower case: fixed axes, R = Rz(c) Ry(b) Rx(a); upper case: moving axes, R = Rx(a) Ry(b) Rz(c)."""
    a, b, c = 0.3, -0.7, 1.1
    extrinsic = transform_from_row([0, 0, 0, a, b, c], format="xyz_euler", euler="xyz")[:3, :3]
    intrinsic = transform_from_row([0, 0, 0, a, b, c], format="xyz_euler", euler="XYZ")[:3, :3]
    np.testing.assert_allclose(extrinsic, Rz(c) @ Ry(b) @ Rx(a), rtol=0, atol=1e-12)
    np.testing.assert_allclose(intrinsic, Rx(a) @ Ry(b) @ Rz(c), rtol=0, atol=1e-12)
    in_degrees = transform_from_row([0, 0, 0, *np.degrees([a, b, c])], format="xyz_euler", euler="XYZ", angles="deg")
    np.testing.assert_allclose(in_degrees[:3, :3], intrinsic, rtol=0, atol=1e-12)


def test_quaternion_within_tolerance_is_normalised():
    T = transform_from_row([0, 0, 0, 0.0, 0.0, S * 1.0005, S * 1.0005], format="xyz_quat_xyzw")
    np.testing.assert_allclose(T[:3, :3], QUARTER_TURN_Z, rtol=0, atol=1e-12)


def test_printed_matrix_within_tolerance_becomes_a_rotation():
    M = np.eye(4)
    M[:3, :3] = np.round(Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix(), 5)  # printed with 5 decimals
    T = transform_from_row(M.ravel(), format="matrix")
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), rtol=0, atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], M[:3, :3], rtol=0, atol=1e-5)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"format": "xyz_quat"}, r"`format`: expected one of .*got 'xyz_quat'"),
    ({"format": "xyz_rotvec", "unit": "cm"}, r"`unit`: expected one of 'm', 'mm', got 'cm'"),
    ({"format": "xyz_rotvec", "angles": "grad"}, r"`angles`: .*got 'grad'"),
    ({"format": "xyz_euler", "euler": "xxy"}, r"`euler`: expected scipy's Euler sequence.*got 'xxy'"),
    ({"format": "xyz_euler", "euler": "xYz"}, r"`euler`: .*got 'xYz'"),
    ({"format": "xyz_rotvec", "euler": "xyz"}, r"`euler`: only used with format 'xyz_euler'"),
])
def test_bad_options_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        transform_from_row([0.0] * 6, **kwargs)


def test_wrong_count_names_the_argument():
    with pytest.raises(ValueError, match=r"`values`: expected 7 numbers for format 'xyz_quat_wxyz' \(x, y, z, qw, qx, qy, qz\), got 6"):
        transform_from_row([0.0] * 6, format="xyz_quat_wxyz")


def test_non_numbers_name_the_argument():
    with pytest.raises(ValueError, match=r"`values`: expected 6 numbers for format 'xyz_rotvec', got \['a'"):
        transform_from_row(["a", 0, 0, 0, 0, 0], format="xyz_rotvec")


def test_chessboard_points_match_the_checkerboard_model():
    target = TargetSpec("chessboard", (8, 6), 30.0)
    np.testing.assert_array_equal(target.object_points, Checkerboard(squares=(9, 7), square_mm=30.0).corners)
    assert target.checkerboard() == Checkerboard(squares=(9, 7), square_mm=30.0)


def test_symmetric_circles_are_row_major():
    points = TargetSpec("circles", (4, 3), 20.0).object_points
    assert points.shape == (12, 3)
    np.testing.assert_array_equal(points[:5], [[0, 0, 0], [20, 0, 0], [40, 0, 0], [60, 0, 0], [0, 20, 0]])


def test_asymmetric_circles_follow_opencvs_layout():
    """OpenCV's calcBoardCornerPositions: ((2j + i % 2)·s, i·s, 0), i over rows, j over columns."""
    s, cols, rows = 15.0, 4, 11
    points = TargetSpec("asymmetric_circles", (cols, rows), s).object_points
    expected = [((2 * j + i % 2) * s, i * s, 0.0) for i in range(rows) for j in range(cols)]
    np.testing.assert_array_equal(points, expected)


def test_charuco_points_are_inner_corners_from_the_board_corner():
    target = TargetSpec("charuco", (5, 4), 30.0, 22.0, "DICT_5X5_100")
    assert target.grid == (4, 3)
    points = target.object_points
    assert points.shape == (12, 3)
    np.testing.assert_array_equal(points[[0, 1, 4, 11]], [[30, 30, 0], [60, 30, 0], [30, 60, 0], [120, 90, 0]])


@pytest.mark.parametrize(("args", "match"), [
    (("square", (8, 6), 30.0), r"`type`: expected one of"),
    (("chessboard", (1, 6), 30.0), r"`size\[0\]`: expected an integer ≥ 2 for a chessboard target, got 1"),
    (("circles", (4, 4), -2.0), r"`pitch_mm`: expected a positive length"),
    (("chessboard", (8, 6), 30.0, 20.0, "DICT_4X4_50"), r"`marker_mm`, `dictionary`: expected None for a chessboard target \(ChArUco and AprilTag only\)"),
])
def test_target_spec_validates(args, match):
    with pytest.raises(ValueError, match=match):
        TargetSpec(*args)
