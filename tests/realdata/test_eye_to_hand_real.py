"""The committed eye-to-hand recording (ROS-Industrial ``test_set_charuco``): loaded, converted and calibrated."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import handeye as he
from handeye.realdata import calibrate
from handeye.realdata.dataset import load_dataset
from handeye.realdata.formats import dataset_from_ros_industrial

SET = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_charuco"
TARGET = {"type": "charuco", "squares": [5, 7], "square_mm": 36.195, "marker_mm": 18.256, "dictionary": "DICT_6X6_250"}
CAMERA = {"fx": 1352.02747, "fy": 1356.14287, "cx": 789.67065, "cy": 627.2995}


def test_the_committed_folder_is_what_the_converter_writes(tmp_path):
    folder = dataset_from_ros_industrial(SET / "cal_data.yaml", target=TARGET, camera=CAMERA, out_dir=tmp_path / "c", copy_images=False)
    committed, converted = load_dataset(SET), load_dataset(folder)
    assert committed.setup == converted.setup == "eye_to_hand"  # from the file's static_camera: true
    np.testing.assert_allclose(committed.Ts_gripper2base, converted.Ts_gripper2base, atol=1e-9)
    assert committed.target == converted.target and len(committed.images) == 16


def _guess_T_cam2base() -> np.ndarray:
    """cal_data.yaml's camera_mount_to_camera_guess: the static camera in the base frame (m → mm)."""
    import yaml

    g = yaml.safe_load((SET / "cal_data.yaml").read_text())["camera_mount_to_camera_guess"]
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([g["qx"], g["qy"], g["qz"], g["qw"]]).as_matrix()
    T[:3, 3] = 1000.0 * np.array([g["x"], g["y"], g["z"]])
    return T


@pytest.mark.slow
def test_calibrate_lands_near_the_sets_own_guess():
    res = calibrate.calibrate_dataset(load_dataset(SET), rng=np.random.default_rng(0), bootstrap=10)
    assert len(res.views) == 16 and all(v.used for v in res.views)  # every board found
    e = he.x_error(estimate=res.best.T_cam2mount, truth=_guess_T_cam2base())
    # the guess is the upstream solver's hand-set start, not a result: only "near" can be asked of it.
    # Measured: 0.20° and 9.7 mm from it; 1° / 25 mm leave room for a change of method, not for a wrong frame
    # (the inverse, or the board's frame, lands metres away)
    assert np.degrees(np.linalg.norm(e[:3])) < 1.0 and np.linalg.norm(e[3:]) < 25.0
    # the board in the gripper across the views: 11.4 mm / 1.21° apart (measured). Six of the 16 robot poses need ~1°
    # corrections under ba_full, and one view is a held-out outlier: 7 of 16 flagged, more than a few bad views
    # (pipeline/bad_views.MOST_FLAGGED_FRACTION), so all stay in the answer and the model is blamed
    assert res.best.consistency_translation_mm < 15 and res.best.consistency_rotation_deg < 2.0
    assert sum(v.correction_flag is not None for v in res.views) >= 1
    assert any(w.code == "flagged-most" for w in res.warning_records)
