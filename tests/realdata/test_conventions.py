"""The convention check tries every reading of the pose file a user can get wrong and names the one that fits."""

import dataclasses
import json
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handeye.experiments.designs import rotation_design
from handeye.output.cli import main
from handeye.realdata.dataset import Dataset, load_dataset
from handeye.realdata.pipeline.conventions import CONVENTION_FACTOR, check_conventions, convention_message
from handeye.realdata.pipeline.measurement import measure_views
from handeye.realdata.pipeline.records import View
from handeye.realdata.pose_rows import POSE_COLUMNS, row_from_transform, transform_from_row
from handeye.realdata.simulated import write_simulated_dataset
from handeye.realdata.row_readings import EULER_SEQUENCES, PoseReading, relative_angles, rotation_readings_of
from handeye.world.camera import project_points
from handeye.world.scene import paper_scene

ROOT = Path(__file__).resolve().parents[2]


def _file_rows(Ts_gripper2base, written: PoseReading):
    """The pose file's numbers for `written` (a column-major rotation block: each block transposed)."""
    rows = []
    for T in Ts_gripper2base:
        T = np.linalg.inv(T) if written.frame == "base2gripper" else T
        row = row_from_transform(T, format=written.format, unit=written.unit, angles=written.angles or "rad", euler=written.euler)
        if written.matrix_order == "column":
            row = np.array(row).reshape(4, 4)
            row[:3, :3] = row[:3, :3].T
            row = row.ravel().tolist()
        rows.append(row)
    return np.array(rows)


def design_dataset(written: PoseReading, declared: PoseReading, *, angle_deg: float, n: int = 16, rng: np.random.Generator,
                   tmp: Path = Path("/nonexistent")):
    """A data set of :func:`rotation_design` with noisy robot and camera poses, its file `written` and declared `declared`.

    Noise: 0.05° and 0.2 mm per axis on the robot poses (a good arm's report), 0.05° and 0.3 mm on the camera's (PnP at
    ~0.3 px); the loader's reading of the numbers under `declared`, as :func:`~handeye.realdata.dataset.load_dataset` does.
    """
    design = rotation_design(paper_scene(), n_images=n, angle_deg=angle_deg)

    def noisy(T, deg, mm):
        out = T.copy()
        out[:3, :3] = Rotation.from_rotvec(np.radians(deg) * rng.normal(size=3)).as_matrix() @ T[:3, :3]
        out[:3, 3] += mm * rng.normal(size=3)
        return out

    G = np.stack([noisy(T, 0.05, 0.2) for T in design.Ts_gripper2base])
    values = _file_rows(G, written)
    loaded = np.stack([transform_from_row(v, format=declared.format, unit=declared.unit, angles=declared.angles or "rad",
                                          euler=declared.euler) for v in values])
    loaded = np.linalg.inv(loaded) if declared.frame == "base2gripper" else loaded
    views = []
    for k, T in enumerate(design.Ts_target2cam):
        C = noisy(T, 0.05, 0.3)
        views.append(View(image=f"view_{k:02d}.png", used=True, T_target2cam=C, object_points=design.board.corners,
                          image_points=project_points(design.camera, C, design.board.corners)))
    settings = {"format": declared.format, "unit": declared.unit, "frame": declared.frame, "angles": declared.angles, "euler": declared.euler}
    dataset = Dataset(root=tmp, setup="eye_in_hand", target=None, camera=None, images=tuple(Path(v.image) for v in views),
                      Ts_gripper2base=loaded, declared={"file": "poses.csv", **settings}, pose_values=values)
    return dataset, views, design.camera


EULER_XYZ = PoseReading("xyz_euler", "m", "gripper2base", "deg", "xyz")
ROTVEC = PoseReading("xyz_rotvec", "m", "gripper2base", "rad")
QUAT = PoseReading("xyz_quat_xyzw", "m", "gripper2base")
MATRIX = PoseReading("matrix", "mm", "gripper2base", matrix_order="row")

#: (written, declared, the reading named, the fix named): the slips issue 19 lists
SLIPS = {
    "XYZ declared, xyz written": (EULER_XYZ, PoseReading("xyz_euler", "m", "gripper2base", "deg", "XYZ"),
                                  "other Euler sequence (euler = 'xyz')", 'change `euler = "XYZ"` to `euler = "xyz"`'),
    "zyx declared, xyz written": (EULER_XYZ, PoseReading("xyz_euler", "m", "gripper2base", "deg", "zyx"),
                                  "other Euler sequence (euler = 'xyz')", 'change `euler = "zyx"` to `euler = "xyz"`'),
    "deg declared, rad written": (PoseReading("xyz_euler", "m", "gripper2base", "rad", "xyz"), EULER_XYZ,
                                  "other angle unit (angles = 'rad')", 'change `angles = "deg"` to `angles = "rad"`'),
    "wxyz declared, xyzw written": (QUAT, PoseReading("xyz_quat_wxyz", "m", "gripper2base"),
                                    "other quaternion order (format = 'xyz_quat_xyzw')",
                                    'change `format = "xyz_quat_wxyz"` to `format = "xyz_quat_xyzw"`'),
    "row-major declared, column-major written": (PoseReading("matrix", "mm", "gripper2base", matrix_order="column"), MATRIX,
                                                 "rotation blocks column-major", "rewrite each rotation block of nonexistent/poses.csv transposed"),
    "euler declared, rotvec written": (ROTVEC, PoseReading("xyz_euler", "m", "gripper2base", "rad", "xyz"),
                                       "a rotation vector (format = 'xyz_rotvec')",
                                       'change `format = "xyz_euler"` to `format = "xyz_rotvec"`; delete `euler = "xyz"`'),
    "gripper2base declared, base2gripper written": (PoseReading("xyz_quat_xyzw", "m", "base2gripper"), QUAT,
                                                    "inverted (frame = 'base2gripper')",
                                                    'change `frame = "gripper2base"` to `frame = "base2gripper"`'),
    "mm declared, m written": (QUAT, PoseReading("xyz_quat_xyzw", "mm", "gripper2base"), "other unit (unit = 'm')",
                               'change `unit = "mm"` to `unit = "m"`'),
}


@pytest.mark.parametrize("angle_deg", [30.0, 10.0], ids=["good design", "weak design (pair angles <= 20 deg)"])
@pytest.mark.parametrize("slip", list(SLIPS))
def test_each_wrong_reading_is_refused_with_the_fitting_one_named(slip, angle_deg):
    written, declared, name, fix = SLIPS[slip]
    dataset, views, camera = design_dataset(written, declared, angle_deg=angle_deg, rng=np.random.default_rng(5))
    pairs = np.degrees(relative_angles(np.stack([v.T_target2cam[:3, :3] for v in views])))
    assert pairs.max() <= 2 * angle_deg + 0.5  # the weak design is one: every pair within 20.5°
    c = check_conventions(dataset, views, camera)
    assert not c.declared_ok and c.best == name, {k: r.score for k, r in c.readings.items()}
    message = convention_message(c, dataset)
    assert fix in message and name in message and "--force" in message
    # the fitting reading is consistent: its board scatter is within the tolerance; the declared one's far beyond, or it does not solve
    declared_score = c.readings["declared"].score
    assert c.readings[name].score < 1.0 and (declared_score is None or declared_score > CONVENTION_FACTOR)


@pytest.mark.parametrize("angle_deg", [30.0, 10.0], ids=["good design", "weak design"])
@pytest.mark.parametrize("written", [EULER_XYZ, PoseReading("xyz_euler", "mm", "base2gripper", "rad", "ZYX"), ROTVEC, QUAT,
                                     PoseReading("xyz_quat_wxyz", "m", "gripper2base"), MATRIX], ids=lambda r: f"{r.format}-{r.euler}")
def test_the_declared_reading_passes_when_right(written, angle_deg):
    dataset, views, camera = design_dataset(written, written, angle_deg=angle_deg, rng=np.random.default_rng(6))
    c = check_conventions(dataset, views, camera)
    assert c.declared_ok and c.best == "declared", {k: r.score for k, r in c.readings.items()}


def test_each_format_has_its_own_readings():
    assert len(EULER_SEQUENCES) == 24 and len(set(EULER_SEQUENCES)) == 24
    six = rotation_readings_of(EULER_XYZ)
    assert len(six) == 50 and six[0] == EULER_XYZ and {r.format for r in six} == {"xyz_euler", "xyz_rotvec"}
    assert {r.format for r in rotation_readings_of(QUAT)} == {"xyz_quat_xyzw", "xyz_quat_wxyz"}  # a quaternion is never Euler
    assert [r.matrix_order for r in rotation_readings_of(MATRIX)] == ["row", "column"]
    assert all(len(POSE_COLUMNS[r.format]) == 6 for r in six)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ros-industrial-test_set_10x10", "ros-industrial-test_set_charuco"])
def test_no_false_alarm_on_the_committed_real_sets(name):
    dataset = load_dataset(ROOT / "datasets" / name)
    measured = measure_views(dataset, stage=lambda label: None)
    c = check_conventions(dataset, measured.views, measured.camera)
    assert c.declared_ok and c.best == "declared" and c.rotation_readings_tried == 2  # xyzw and wxyz
    # the same recording declared x, y, z, w → w, x, y, z (eye-in-hand and eye-to-hand): refused, the file's order named
    wrong = np.stack([transform_from_row(v, format="xyz_quat_wxyz", unit="m") for v in dataset.pose_values])
    slipped = dataclasses.replace(dataset, Ts_gripper2base=wrong, declared={**dataset.declared, "format": "xyz_quat_wxyz"})
    c = check_conventions(slipped, measured.views, measured.camera)
    assert not c.declared_ok and c.best == "other quaternion order (format = 'xyz_quat_xyzw')" and c.readings[c.best].score < 5  # as declared right: 2.69 (10 × 10), 1.15 (ChArUco)


def test_the_check_is_fast_on_30_views():
    """The check on 30 views: the ranking by angles is no solve, so it costs a few Park solves (measured ~0.1 s; 2 s allows a busy machine)."""
    dataset, views, camera = design_dataset(EULER_XYZ, EULER_XYZ, angle_deg=30.0, n=30, rng=np.random.default_rng(7))
    start = time.perf_counter()
    check_conventions(dataset, views, camera)
    assert time.perf_counter() - start < 2.0


@pytest.mark.slow
@pytest.mark.parametrize(("pose_format", "edit", "fix"), [
    ("xyz_euler", ('euler = "xyz"', 'euler = "XYZ"'), 'change `euler = "XYZ"` to `euler = "xyz"`'),
    ("xyz_quat_xyzw", ('format = "xyz_quat_xyzw"', 'format = "xyz_quat_wxyz"'), 'change `format = "xyz_quat_wxyz"` to `format = "xyz_quat_xyzw"`'),
], ids=["XYZ declared, xyz written", "wxyz declared, xyzw written"])
def test_calibrate_stops_on_the_issues_slips_and_force_goes_on(tmp_path, capsys, pose_format, edit, fix):
    """The two slips issue 19 measured (exit 0 with nonsense; the wrong advice "read as inverted"), through the command."""
    out = write_simulated_dataset(tmp_path / "set", rng=np.random.default_rng(11), n_views=6, pose_format=pose_format,
                                  angles="deg" if pose_format == "xyz_euler" else "rad",
                                  euler="xyz" if pose_format == "xyz_euler" else None)
    toml = (out / "dataset.toml").read_text()
    assert edit[0] in toml
    (out / "dataset.toml").write_text(toml.replace(*edit))
    assert main(["calibrate", str(out), "--bootstrap", "5", "--json", str(tmp_path / "out.json")]) == 2
    err = capsys.readouterr().err
    assert fix in err and "inverted" not in err and not (tmp_path / "out.json").exists()
    assert main(["calibrate", str(out), "--bootstrap", "5", "--force", "--json", str(tmp_path / "out.json")]) == 0
    assert "forced: the robot poses fit far better" in capsys.readouterr().out
    assert any(fix in w for w in json.loads((tmp_path / "out.json").read_text())["warnings"])


def test_a_column_major_matrix_file_is_refused_by_the_loader_with_the_layout_named():
    """A whole 4 × 4 written column-major puts the translation in the last row: the loader says so (the check never sees it)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()
    T[:3, 3] = [100.0, 20.0, 300.0]
    with pytest.raises(ValueError, match=r"the translation is in the last row: the file is written column-major") as info:
        transform_from_row(T.T.ravel(), format="matrix")
    assert "row-major (T00, T01, T02, T03 first)" in str(info.value)
    with pytest.raises(ValueError, match=r"got \[0\.0, 0\.0, 0\.0, 2\.0\]$"):  # a last row that is not a translation: no hint
        transform_from_row(np.r_[np.eye(4)[:3].ravel(), 0.0, 0.0, 0.0, 2.0], format="matrix")
