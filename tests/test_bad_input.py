"""Bad input across the public API and the command line: each case asserts the exception type and that
the message names the argument, what was expected and what arrived.

One table per area; every row is ``(call, exception type, regex)``, the regex holding the argument's
name and a fragment of what was expected or what arrived.
"""

import json
import os

import numpy as np
import pytest

import handeye as he
from handeye.calibration import estimators, observability, solvers
from handeye.output import cli, outputs
from handeye.paper.synthetic import random_transform
from handeye.world.camera import Checkerboard, PinholeCamera

RNG_SEED = 20261214


def _rotation_poses(n=5):
    """Rotation-rich gripper poses and the matching board → camera extrinsics (exact), mm."""
    rng = np.random.default_rng(RNG_SEED)
    X, board, G0 = random_transform(rng), random_transform(rng, scale_mm=500), random_transform(rng, scale_mm=400)
    Gs = [G0]
    for _ in range(n - 1):
        axis = rng.standard_normal(3)
        G = G0.copy()
        G[:3, :3] = G0[:3, :3] @ he.matrix_from_rotvec(np.radians(rng.uniform(25, 60)) * axis / np.linalg.norm(axis))
        G[:3, 3] += rng.normal(0, 60, 3)
        Gs.append(G)
    Gs = np.stack(Gs)
    return Gs, np.stack([X @ he.invert_transform(G) @ board for G in Gs])


GS, WS = _rotation_poses()
REFLECTION = np.diag([1.0, 1.0, -1.0])
SHEAR = np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


def _with(Ts, index, fn):
    out = np.array(Ts, dtype=float, copy=True)
    fn(out[index])
    return out


def _nan_at(T):
    T[0, 3] = np.nan


def _scaled(T):
    T[:3, :3] *= 1.01


def _metres(Ts):
    out = np.array(Ts, dtype=float, copy=True)
    out[:, :3, 3] /= 1000.0
    return out


def _opencv(**kw):
    args = {"Ts_gripper2base": GS, "Ts_target2cam": WS, "method": "park"}
    return solvers.calibrate_opencv(**{**args, **kw})


def _translation_views():
    """Three board → camera extrinsics of the paper's kind (pure translations)."""
    return np.stack([he.transform_from(R=np.eye(3), t=t) for t in ([0.0, 0, 500], [37.0, 0, 500], [37.0, 55, 500])])


def _touch(**kw):
    args = {"Ts_target2cam": _translation_views(), "u_gripper": [1.0, 0, 0], "u2_gripper": [0, 1.0, 0],
            "T_base2gripper": np.eye(4), "p_base": [0.0, 0, 0]}
    return he.calibrate_translations_touch(**{**args, **kw})


def _translation_design_poses():
    return np.stack([he.transform_from(R=np.eye(3), t=t) for t in ([400.0, 0, 300], [400.0, 37, 300], [455.0, 37, 300])])


def _translation_design(**kw):
    args = {"Ts_target2cam": _translation_views(), "Ts_gripper2base": _translation_design_poses(), "p_base": [500.0, 0, 0],
            "estimator": "procrustes"}
    return estimators.calibrate_translation_design(**{**args, **kw})


def _camera(**kw):
    args = {"width": 640, "height": 480, "fx": 800.0, "fy": 800.0, "cx": 320.0, "cy": 240.0}
    return PinholeCamera(**{**args, **kw})


VALIDATORS = [
    pytest.param(lambda: he.check_array(np.zeros((3, 2)), "pts", (3, 3)), ValueError,
                 r"`pts`: expected shape \(3, 3\), got an array of shape \(3, 2\)", id="check_array-shape"),
    pytest.param(lambda: he.check_array([1.0, np.nan, 3.0], "v", (3,)), ValueError,
                 r"`v`: expected finite values, got nan", id="check_array-nan"),
    pytest.param(lambda: he.check_array("abc", "pts", (None,)), ValueError,
                 r"`pts`: expected a numeric array .*got dtype <U3", id="check_array-string"),
    pytest.param(lambda: he.check_array(np.array([True, False, True]), "mask", (3,)), ValueError,
                 r"`mask`: expected a numeric array .*got dtype bool", id="check_array-bool"),
    pytest.param(lambda: he.check_vector([0.0, 0.0, 0.0], "u", nonzero=True), ValueError,
                 r"`u`: expected a non-zero vector, got \[0.0, 0.0, 0.0\]", id="check_vector-zero"),
    pytest.param(lambda: he.check_vector([1.0, 2.0], "p"), ValueError,
                 r"`p`: expected shape \(3,\), got an array of shape \(2,\)", id="check_vector-length"),
    pytest.param(lambda: he.check_unit_vector([0.0, 0.0, 0.0], "axis"), ValueError,
                 r"`axis`: expected a non-zero vector, got \[0.0, 0.0, 0.0\] \(length 0\)", id="check_unit_vector-zero"),
    pytest.param(lambda: he.check_rotation(np.eye(3) * 1.1, "R_cam2gripper"), ValueError,
                 r"`R_cam2gripper`: expected a rotation matrix with orthonormal columns .*got max \|RᵀR − I\| = 0.21",
                 id="check_rotation-scaled"),
    pytest.param(lambda: he.check_rotation(REFLECTION, "R_cam2gripper"), ValueError,
                 r"`R_cam2gripper`: expected a rotation matrix with det = \+1, got det = -1", id="check_rotation-reflection"),
    pytest.param(lambda: he.check_rotation([0.1, 0.2, 0.3], "R"), ValueError,
                 r"`R`: expected a 3 × 3 rotation matrix, got an array of shape \(3,\) \(a rotation vector\?",
                 id="check_rotation-rotvec"),
    pytest.param(lambda: he.check_rotation(np.eye(3) * (1 + 1e-9j), "R"), ValueError,
                 r"`R`: expected a numeric array .*got dtype complex128", id="check_rotation-complex"),
    pytest.param(lambda: he.check_transform(np.eye(4) + np.diag([0, 0, 0, 1.0]), "T_gripper2base"), ValueError,
                 r"`T_gripper2base`: expected last row \[0, 0, 0, 1\], got \[0.0, 0.0, 0.0, 2.0\]", id="check_transform-last-row"),
    pytest.param(lambda: he.check_transform(np.eye(4)[:3], "T_gripper2base"), ValueError,
                 r"`T_gripper2base`: expected shape \(4, 4\), got an array of shape \(3, 4\)", id="check_transform-shape"),
    pytest.param(lambda: he.check_transforms(_with(GS, 1, _scaled), "Ts_gripper2base"), ValueError,
                 r"`Ts_gripper2base\[1\]\[:3, :3\]`: expected a rotation matrix with orthonormal columns", id="check_transforms-one-bad"),
    pytest.param(lambda: he.check_not_parallel([1.0, 0, 0], [2.0, 0, 1e-4], ("a", "a2")), he.DegenerateMotionError,
                 r"`a` and `a2`: expected two non-parallel translation directions .*got directions 0.00° from parallel",
                 id="check_not_parallel"),
]

TRANSFORMS = [
    pytest.param(lambda: he.transform_from(R=np.eye(3), t=[1.0, 2.0]), ValueError,
                 r"`t`: expected shape \(3,\), got an array of shape \(2,\)", id="transform_from-t-shape"),
    pytest.param(lambda: he.transform_from(R=REFLECTION, t=[0.0, 0, 0]), ValueError,
                 r"`R`: expected a rotation matrix with det = \+1, got det = -1", id="transform_from-reflection"),
    pytest.param(lambda: he.transform_from(R=[0.1, 0.2, 0.3], t=[0.0, 0, 0]), ValueError,
                 r"`R`: expected a 3 × 3 rotation matrix, got an array of shape \(3,\)", id="transform_from-rotvec"),
    pytest.param(lambda: he.transform_from(R=np.eye(3), t=[0.0, np.inf, 0]), ValueError,
                 r"`t`: expected finite values, got inf", id="transform_from-inf"),
    pytest.param(lambda: he.invert_transform(np.eye(3)), ValueError,
                 r"`T`: expected shape \(4, 4\), got an array of shape \(3, 3\)", id="invert_transform-shape"),
    pytest.param(lambda: he.invert_transform(he.transform_from(R=SHEAR, t=[0.0, 0, 0], check=False)), ValueError,
                 r"`T\[:3, :3\]`: expected a rotation matrix with orthonormal columns", id="invert_transform-shear"),
]

PAPER_METHOD = [
    pytest.param(lambda: he.rotation_from_translations(u_gripper=[1.0, 0, 0], u2_gripper=[0, 1.0, 0], u_cam=[1.0, 0, 0],
                                                       u2_cam=[0, 1.0, 0], method="svd"), ValueError,
                 r"`method`: expected one of \('paper', .*got 'svd'", id="rotation_from_translations-method"),
    pytest.param(lambda: he.rotation_from_translations(u_gripper=[1.0, 0, 0], u2_gripper=[-3.0, 0, 0], u_cam=[1.0, 0, 0],
                                                       u2_cam=[0, 1.0, 0]), he.DegenerateMotionError,
                 r"`u_gripper` and `u2_gripper`: expected two non-parallel translation directions", id="rotation_from_translations-parallel"),
    pytest.param(lambda: he.rotation_from_translations(u_gripper=[1.0, 0, 0], u2_gripper=[0, 1.0, 0], u_cam=[0.0, 0, 0],
                                                       u2_cam=[0, 1.0, 0]), ValueError,
                 r"`u_cam`: expected a non-zero vector, got \[0.0, 0.0, 0.0\]", id="rotation_from_translations-zero"),
    pytest.param(lambda: he.rotation_from_translations(u_gripper=[1.0, np.nan, 0], u2_gripper=[0, 1.0, 0], u_cam=[1.0, 0, 0],
                                                       u2_cam=[0, 1.0, 0]), ValueError,
                 r"`u_gripper`: expected finite values, got nan", id="rotation_from_translations-nan"),
    pytest.param(lambda: he.translation_from_touch(R_gripper2cam=np.eye(3) * 2, p_cam=[1.0, 2, 3], p_gripper=[1.0, 2, 3]),
                 ValueError, r"`R_gripper2cam`: expected a rotation matrix with orthonormal columns .*got max \|RᵀR − I\| = 3",
                 id="translation_from_touch-not-rotation"),
    pytest.param(lambda: he.translation_from_touch(R_gripper2cam=np.eye(3), p_cam=[1.0, 2], p_gripper=[1.0, 2, 3]), ValueError,
                 r"`p_cam`: expected shape \(3,\), got an array of shape \(2,\)", id="translation_from_touch-p_cam"),
    pytest.param(lambda: he.translation_from_touch(R_gripper2cam=np.eye(3), p_cam=[1.0, 2, 3], p_gripper=[np.nan, 2, 3]),
                 ValueError, r"`p_gripper`: expected finite values, got nan", id="translation_from_touch-nan"),
    pytest.param(lambda: _touch(Ts_target2cam=_translation_views()[:2]), ValueError,
                 r"`Ts_target2cam`: expected shape \(3, 4, 4\), got an array of shape \(2, 4, 4\)", id="touch-two-views"),
    pytest.param(lambda: _touch(touch_view=3), ValueError,
                 r"`touch_view`: expected the integer 0, 1 or 2 \(position A, B or C\), got 3", id="touch-view-3"),
    pytest.param(lambda: _touch(touch_view=True), ValueError,
                 r"`touch_view`: expected the integer 0, 1 or 2 .*got True", id="touch-view-bool"),
    pytest.param(lambda: _touch(Ts_target2cam=np.stack([np.eye(4)] * 3)), ValueError,
                 r"`Ts_target2cam`: expected the board origin to move between views, got a zero shift", id="touch-no-motion"),
    pytest.param(lambda: _touch(p_base=[0.0, 0]), ValueError,
                 r"`p_base`: expected shape \(3,\), got an array of shape \(2,\)", id="touch-p_base"),
    pytest.param(lambda: _touch(method="qr"), ValueError, r"`method`: expected one of .*got 'qr'", id="touch-method"),
]

OPENCV = [
    pytest.param(lambda: _opencv(method="svd"), ValueError, r"`method`: expected one of \('tsai', .*got 'svd'", id="opencv-method"),
    pytest.param(lambda: _opencv(setup="hand_in_eye"), ValueError, r"`setup`: expected one of \('eye_in_hand', .*got 'hand_in_eye'",
                 id="opencv-setup"),
    pytest.param(lambda: _opencv(Ts_target2cam=WS[:4]), ValueError,
                 r"`Ts_gripper2base` and `Ts_target2cam`: expected one camera pose per robot pose, got 5 and 4", id="opencv-lengths"),
    pytest.param(lambda: _opencv(Ts_gripper2base=GS[:2], Ts_target2cam=WS[:2]), he.DegenerateMotionError,
                 r"`Ts_gripper2base`: expected at least 3 poses \(2 motions\), got 2", id="opencv-two-poses"),
    pytest.param(lambda: _opencv(Ts_gripper2base=np.zeros((5, 6))), ValueError,
                 r"`Ts_gripper2base`: expected a stack of 4 × 4 transforms, shape \(n, 4, 4\), got shape \(5, 6\) \(rotation vectors\?",
                 id="opencv-rotvecs"),
    pytest.param(lambda: _opencv(Ts_target2cam=_with(WS, 2, _nan_at)), ValueError,
                 r"`Ts_target2cam`: expected finite values, got nan at index \[2, 0, 3\]", id="opencv-nan"),
    pytest.param(lambda: _opencv(Ts_gripper2base=_with(GS, 3, _scaled)), ValueError,
                 r"`Ts_gripper2base\[3\]\[:3, :3\]`: expected a rotation matrix with orthonormal columns .*got max", id="opencv-non-rigid"),
    pytest.param(lambda: _opencv(Ts_target2cam=_metres(WS)), he.MethodRefused, r"`Ts_gripper2base` and `Ts_target2cam`: expected translations in the same unit, .*mm mixed with metres\?",
                 id="opencv-metres"),
    pytest.param(lambda: _opencv(Ts_target2cam=WS[0]), ValueError,
                 r"`Ts_target2cam`: expected shape \(n, 4, 4\), got an array of shape \(4, 4\)", id="opencv-single-matrix"),
    pytest.param(lambda: solvers.board_consistency(Ts_gripper2base=GS, T_cam2gripper=np.eye(4), Ts_target2cam=WS[:4]), ValueError,
                 r"`Ts_gripper2base` and `Ts_target2cam`: expected one camera pose per robot pose, at least 2, got 5 and 4",
                 id="board_consistency-lengths"),
    pytest.param(lambda: solvers.board_consistency(Ts_gripper2base=GS, T_cam2gripper=np.diag([1, 1, -1, 1.0]), Ts_target2cam=WS),
                 ValueError, r"`T_cam2gripper\[:3, :3\]`: expected a rotation matrix with det = \+1, got det = -1",
                 id="board_consistency-reflection"),
    pytest.param(lambda: solvers.board_on_gripper_consistency(Ts_gripper2base=GS, T_cam2base=np.eye(3), Ts_target2cam=WS),
                 ValueError, r"`T_cam2base`: expected shape \(4, 4\), got an array of shape \(3, 3\)", id="board_on_gripper-shape"),
]

OBSERVABILITY_AND_ESTIMATORS = [
    pytest.param(lambda: observability.observability_report(Ts_gripper2base=GS[:1]), he.DegenerateMotionError,
                 r"`Ts_gripper2base`: expected at least 2 poses, got 1", id="observability-one-pose"),
    pytest.param(lambda: observability.observability_report(Ts_gripper2base=GS[:, :3, :3]), ValueError,
                 r"`Ts_gripper2base`: expected shape \(n, 4, 4\), got an array of shape \(5, 3, 3\)", id="observability-shape"),
    pytest.param(lambda: observability.observability_report(Ts_gripper2base=_with(GS, 0, _scaled)), ValueError,
                 r"`Ts_gripper2base\[0\]\[:3, :3\]`: expected a rotation matrix", id="observability-non-rigid"),
    pytest.param(lambda: estimators.rotation_procrustes(ds_gripper=np.zeros((3, 2)), ds_cam=np.zeros((3, 3))), ValueError,
                 r"`ds_gripper`: expected shape \(n, 3\), got an array of shape \(3, 2\)", id="procrustes-shape"),
    pytest.param(lambda: estimators.rotation_procrustes(ds_gripper=np.eye(3), ds_cam=np.eye(3)[:2]), ValueError,
                 r"`ds_cam`: expected shape \(3, 3\), got an array of shape \(2, 3\)", id="procrustes-lengths"),
    pytest.param(lambda: estimators.rotation_procrustes(ds_gripper=[[1.0, 0, 0], [2, 0, 0], [3, 0, 0]], ds_cam=np.eye(3)),
                 he.DegenerateMotionError, r"`ds_gripper`: expected shifts in at least two directions, got singular values",
                 id="procrustes-one-direction"),
    pytest.param(lambda: estimators.board_point_shifts(_translation_views(), [0.0, 0]), ValueError,
                 r"`p_target`: expected shape \(3,\), got an array of shape \(2,\)", id="board_point_shifts-point"),
    pytest.param(lambda: estimators.gripper_shifts(GS[:, :3]), ValueError,
                 r"`Ts_gripper2base`: expected shape \(n, 4, 4\), got an array of shape \(5, 3, 4\)", id="gripper_shifts-shape"),
    pytest.param(lambda: _translation_design(estimator="svd"), ValueError,
                 r"`estimator`: expected one of paper, paper_polar, procrustes, centroid, ba_translation, got 'svd'",
                 id="translation_design-estimator"),
    pytest.param(lambda: _translation_design(Ts_target2cam=_translation_views()[:2]), ValueError,
                 r"`Ts_target2cam`, `Ts_gripper2base`: expected the same number of views, got 2 and 3",
                 id="translation_design-lengths"),
    pytest.param(lambda: _translation_design(Ts_gripper2base=_translation_design_poses()[:2], Ts_target2cam=_translation_views()[:2]),
                 he.DegenerateMotionError, r"`Ts_gripper2base`: the method 'procrustes' needs at least 3 views \(two moves\), got 2",
                 id="translation_design-two-views"),
    pytest.param(lambda: _translation_design(Ts_gripper2base=GS[:3]), he.DegenerateMotionError,
                 r"`Ts_gripper2base`: expected pure translations, got pose 1 rotated by", id="translation_design-rotated"),
    pytest.param(lambda: _translation_design(estimator="centroid"), he.MethodRefused,
                 r"`board`: the centroid estimator needs the board, got None", id="translation_design-centroid-board"),
    pytest.param(lambda: estimators.ba_reprojection_points(image_points=[np.zeros((4, 2))] * 5, object_points=[np.zeros((4, 3))] * 5,
                                                           camera=_camera(), Ts_gripper2base=GS, T_gripper2cam_init=np.eye(4),
                                                           T_target2base_init=np.eye(4), loss="l2"), ValueError,
                 r"`loss`: expected one of linear, soft_l1, huber, cauchy, got 'l2'", id="ba_reprojection-loss"),
    pytest.param(lambda: estimators.ba_reprojection_points(image_points=[np.zeros((4, 2))] * 4, object_points=[np.zeros((4, 3))] * 5,
                                                           camera=_camera(), Ts_gripper2base=GS, T_gripper2cam_init=np.eye(4),
                                                           T_target2base_init=np.eye(4)), ValueError,
                 r"`image_points`, `object_points`: expected one array per pose \(5\), got 4 and 5", id="ba_reprojection-lengths"),
]

CAMERA = [
    pytest.param(lambda: _camera(width=0), ValueError, r"`width`: expected the image width in pixels, an integer ≥ 1, got 0",
                 id="camera-width-0"),
    pytest.param(lambda: _camera(height=480.5), ValueError, r"`height`: expected the image height in pixels, an integer ≥ 1, got 480.5",
                 id="camera-height-float"),
    pytest.param(lambda: _camera(fx=-800.0), ValueError, r"`fx`: expected a positive focal length in pixels, got -800",
                 id="camera-fx-negative"),
    pytest.param(lambda: _camera(cy=np.nan), ValueError, r"`cy`: expected a finite value, got nan", id="camera-cy-nan"),
    pytest.param(lambda: _camera(dist=(0.1, 0.0, 0.0)), ValueError, r"`dist`: expected 4, 5, 8, 12 or 14 coefficients .*got 3",
                 id="camera-dist-length"),
    pytest.param(lambda: _camera(dist=(0.1, 0, 0, 0, 0, 0.01, 0, 0)), ValueError,
                 r"`dist`: expected only \(k1, k2, p1, p2, k3\) to be non-zero .*got \[0.1", id="camera-dist-rational"),
    pytest.param(lambda: Checkerboard(squares=(1, 7)), ValueError,
                 r"`squares\[0\]`: expected the number of columns of squares .*an integer ≥ 2, got 1", id="board-one-column"),
    pytest.param(lambda: Checkerboard(squares="97"), ValueError,
                 r"`squares`: expected \(columns, rows\), two integers ≥ 2, got '97'", id="board-squares-string"),
    pytest.param(lambda: Checkerboard(square_mm=0), ValueError, r"`square_mm`: expected a positive square size in mm, got 0",
                 id="board-square-0"),
    pytest.param(lambda: Checkerboard(margin_mm=-1), ValueError, r"`margin_mm`: expected a non-negative margin in mm, got -1",
                 id="board-margin-negative"),
]


@pytest.mark.parametrize(("call", "exc", "match"), VALIDATORS + TRANSFORMS + PAPER_METHOD + OPENCV + OBSERVABILITY_AND_ESTIMATORS + CAMERA)
def test_api_bad_input(call, exc, match):
    with pytest.raises(exc, match=match) as info:
        call()
    assert type(info.value) is exc  # not a subclass standing in (DegenerateMotionError is a ValueError)


def _cli(argv, capsys):
    """Exit status and stderr of ``main(argv)``: argparse's usage errors raise SystemExit(2), ours return 2."""
    try:
        code = cli.main(argv)
    except SystemExit as exit_:
        code = exit_.code
    return code, capsys.readouterr().err


CLI_CASES = [
    pytest.param(["reproduce", "--paper", "missing.toml"], r"reproduce: error: .*`?--paper`?.*expected .*missing\.toml",
                 id="reproduce-missing-paper"),
    pytest.param(["simulate", "--move-mm", "0", "--corners", "projected"],
                 r"simulate: error: `move_mm`: expected non-zero lengths .*got \[0.0, 0.0\]", id="simulate-move-0"),
    pytest.param(["simulate", "--move-mm", "10", "20", "30"], r"simulate: error: `move_mm`: expected one or two lengths, got \[10.0, 20.0, 30.0\]",
                 id="simulate-move-3"),
    pytest.param(["simulate", "--pixel-noise", "-1", "--corners", "projected"],
                 r"simulate: error: `--pixel-noise`: expected a standard deviation ≥ 0, got -1", id="simulate-pixel-noise"),
    pytest.param(["simulate", "--touch-noise-mm", "nan", "--corners", "projected"],
                 r"simulate: error: `--touch-noise-mm`: expected a standard deviation ≥ 0, got nan", id="simulate-touch-nan"),
    pytest.param(["simulate", "--jitter-deg", "-1", "--corners", "projected"],
                 r"simulate: error: `--jitter-deg`: expected a standard deviation ≥ 0, got -1", id="simulate-jitter"),
    pytest.param(["compare", "--trials", "0"], r"compare: error: `trials`: expected a whole number ≥ 1, got 0", id="compare-trials-0"),
    pytest.param(["compare", "--images", "2", "--trials", "1"], r"compare: error: `n_images`: expected a whole number ≥ 3 \(two motions\), got 2",
                 id="compare-images-2"),
    pytest.param(["compare", "--workers", "0", "--trials", "1"], r"compare: error: `workers`: expected a whole number ≥ 1, got 0",
                 id="compare-workers-0"),
    pytest.param(["study", "--trials", "0"], r"study: error: `trials`: expected a whole number ≥ 2 .*got 0", id="study-trials-0"),
    pytest.param(["study", "--workers", "0"], r"study: error: `workers`: expected a whole number ≥ 1, got 0", id="study-workers-0"),
    pytest.param(["frobnicate"], r"argument command: invalid choice: 'frobnicate' \(choose from .*reproduce", id="unknown-command"),
    pytest.param(["compare", "--trials", "many"], r"argument --trials: invalid int value: 'many'", id="compare-trials-text"),
    pytest.param(["simulate", "--corners", "drawn"], r"argument --corners: invalid choice: 'drawn' \(choose from .*rendered",
                 id="simulate-corners-choice"),
    pytest.param(["study", "--quick", "--full"], r"argument --full: not allowed with argument --quick", id="study-quick-and-full"),
    pytest.param(["figures", "--dpi", "300"], r"unrecognized arguments: --dpi 300", id="figures-unknown-option"),
    pytest.param(["reproduce", "--json", os.path.join("no", "such", "folder", "report.json")],
                 r"reproduce: error: `--json`: expected a file in an existing folder, got '.*report\.json' \(folder '.*folder' does not exist\)",
                 id="reproduce-json-missing-folder"),
    pytest.param(["calibrate", "no_such_folder"], r"calibrate: error: .*no_such_folder.*dataset\.toml", id="calibrate-missing-folder"),
    pytest.param(["calibrate", ".", "--bootstrap", "x"], r"argument --bootstrap: invalid int value: 'x'", id="calibrate-bootstrap-text"),
    pytest.param(["simulate", "--save-dataset", "ds", "--pixel-noise", "0.1"],
                 r"simulate: error: `--pixel-noise`: a saved data set has rendered images", id="simulate-save-dataset-pixel-noise"),
]


@pytest.mark.parametrize(("argv", "match"), CLI_CASES)
def test_cli_bad_input_is_status_2_and_names_the_option(argv, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # relative paths land here, and nothing may be written
    code, err = _cli(argv, capsys)
    assert code == 2, err
    assert "Traceback" not in err
    import re

    assert re.search(match, err), err
    assert list(tmp_path.rglob("*")) == []


def test_figures_into_a_file_is_status_2_and_names_the_option(tmp_path, capsys):
    blocker = tmp_path / "figures"
    blocker.write_text("not a folder\n", encoding="utf-8")
    code, err = _cli(["figures", "--outdir", str(blocker)], capsys)
    assert code == 2 and "`--outdir`" in err and str(blocker) in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]


# --- atomic JSON output: no half-written file after an error -------------------------------------------------


def test_json_into_a_missing_folder_is_refused_and_writes_nothing(tmp_path, capsys):
    target = tmp_path / "missing" / "sim.json"
    code, err = _cli(["simulate", "--corners", "projected", "--intrinsics", "true", "--json", str(target)], capsys)
    assert code == 2 and f"`--json`: expected a file in an existing folder, got '{target}'" in err
    assert list(tmp_path.rglob("*")) == []


def test_json_onto_a_folder_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"`--json`: expected a file path, got '.*', which is a folder"):
        outputs.write_json(str(tmp_path), {"a": 1})
    assert list(tmp_path.iterdir()) == []


def test_unserialisable_data_leave_no_file(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(TypeError, match="not JSON serializable"):
        outputs.write_json(str(target), {"x": object()})
    assert list(tmp_path.iterdir()) == []


def test_a_failing_serialiser_leaves_the_old_file_untouched(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text('{"old": true}\n', encoding="utf-8")

    def boom(*args, **kwargs):
        raise RuntimeError("serialiser failed")

    monkeypatch.setattr(json, "dumps", boom)
    with pytest.raises(RuntimeError, match="serialiser failed"):
        outputs.write_json(str(target), {"new": True})
    assert target.read_text(encoding="utf-8") == '{"old": true}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_a_failure_while_writing_removes_the_temporary_file(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text('{"old": true}\n', encoding="utf-8")

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        outputs.write_json(str(target), {"new": True})
    assert target.read_text(encoding="utf-8") == '{"old": true}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]  # the temporary file is gone


def test_a_successful_write_is_complete_and_leaves_no_temporary(tmp_path, capsys):
    target = tmp_path / "out.json"
    outputs.write_json(str(target), {"x": [1, 2, 3], "name": "Rø"})
    assert json.loads(target.read_text(encoding="utf-8")) == {"x": [1, 2, 3], "name": "Rø"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # a plain file's permissions, not mkstemp's 0600
    assert f"JSON written to {target}" in capsys.readouterr().out


def test_reproduce_writes_its_json_atomically(tmp_path, capsys):
    target = tmp_path / "report.json"
    assert cli.main(["reproduce", "--json", str(target)]) == 0
    assert json.loads(target.read_text(encoding="utf-8"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_the_suite_has_at_least_50_cases():
    api = VALIDATORS + TRANSFORMS + PAPER_METHOD + OPENCV + OBSERVABILITY_AND_ESTIMATORS + CAMERA
    assert len(api) + len(CLI_CASES) + 1 >= 50  # + the figures case
