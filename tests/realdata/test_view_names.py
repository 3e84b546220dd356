"""Views are named by their image's path relative to the data set, uniquely, in natural order, in every report.

The regression: a data set stored as ``pose_00/image.png`` … showed every view as "image.png" on the residual
plot's axis, a skipped view lost its folder, and the console kept the last 24 characters of a name.
"""

from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from handeye.realdata.calibrate import View, detect_views, format_result
from handeye.realdata.dataset import load_dataset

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

[poses]
file = "poses.csv"
format = "xyz_rotvec"
angles = "rad"
unit = "m"
frame = "gripper2base"
"""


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
    (tmp_path / "dataset.toml").write_text(TOML, encoding="utf-8")
    (tmp_path / "poses.csv").write_text("image,x,y,z,rx,ry,rz\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return tmp_path


def test_views_are_named_relative_to_the_data_set_and_sorted_naturally(nested):
    ds = load_dataset(nested)
    assert ds.view_names == [f"pose_{k}/image.png" for k in range(12)]
    # each pose travelled with its image: view k's x is 0.5 + 0.01 k m
    np.testing.assert_allclose(ds.Ts_gripper2base[:, 0, 3], [500.0 + 10.0 * k for k in range(12)], atol=1e-9)


def test_a_skipped_view_keeps_its_folder(nested):
    ds = load_dataset(nested)
    views = detect_views(ds, ds.target, threads=1)
    assert [v.image for v in views] == ds.view_names and not any(v.used for v in views)
    assert all(v.reason for v in views)


def _result_with(names):
    views = [View(image=n, used=False, reason="no chessboard found") for n in names]
    rows = [{"image": n, "position_norm_mm": 0.1, "rotation_norm_deg": 0.01, "mahalanobis": 2.0, "flagged": False} for n in names]
    return views, rows


def test_the_console_prints_whole_names():
    """The robot-corrections table and the skipped views show each name whole (not its last 24 characters)."""
    names = [f"session_2026_12_21/camera_left/pose_{k:02d}/image.png" for k in range(3)]
    views, rows = _result_with(names)
    fake = SimpleNamespace(views=views, robot_corrections={"views": rows, "sigma_position_mm": 0.028, "sigma_rotation_deg": 0.005,
                                                            "pixel_sigma_px": 0.3, "rule": "rule", "flagged": [], "chi2": 1.0,
                                                            "chi2_dof": 3, "chi2_limit": 9.0, "fit_ok": True})
    lines = _corrections_lines(fake)
    for n in names:
        assert any(line.startswith(f"  {n} ") for line in lines), lines
        assert f"  {n}: no chessboard found" in lines


def _corrections_lines(fake):
    """format_result's output for a result whose calibration parts are stubbed (only the view listings are read)."""
    T = np.eye(4)
    best = SimpleNamespace(name="park", T_cam2mount=T, refused=None, holdout_reprojection_px=1.0, holdout_translation_mm=1.0,
                           holdout_rotation_deg=0.1, consistency_translation_mm=1.0, consistency_rotation_deg=0.1)
    unc = {"rotation_deg_1sigma": None, "translation_mm_1sigma": None,
           "bootstrap": {"rotation_deg_1sigma": None, "translation_mm_1sigma": None},
           "interval_99_7": {"probability": 0.9973, "rotation_deg": None, "source": "none"}}
    d = {"T_cam2gripper": T.tolist(), "uncertainty": unc, "translation_m": [0.0, 0.0, 0.0], "quaternion_xyzw": [0.0, 0.0, 0.0, 1.0]}
    result = SimpleNamespace(**vars(fake), to_dict=lambda: d, setup="eye_in_hand", dataset=SimpleNamespace(root=SimpleNamespace(name="set")),
                             intrinsics_source="given", camera=SimpleNamespace(fx=1.0, fy=1.0, cx=1.0, cy=1.0), intrinsics_rms_px=None,
                             observability=SimpleNamespace(summary="healthy"), methods=[best], why="park: asked for",
                             recommended="park", warnings=[])
    return format_result(result).splitlines()


def test_the_residual_plot_labels_every_view_by_its_relative_name():
    from handeye.output import figures

    names = [f"pose_{k:02d}/image.png" for k in range(4)]
    views = [SimpleNamespace(image=n, used=True, reprojection_px=0.2, holdout_flag=None) for n in names]
    best = SimpleNamespace(name="park", holdout_per_view_px=[1.0, 1.2, 0.9, 1.1])
    fig = figures.figure_calibration_residuals(SimpleNamespace(views=views, best=best, dataset=SimpleNamespace(root=SimpleNamespace(name="set"))))
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == names
