"""Symmetries of targets and choosing a view's ordering from the robot motion (resolve_symmetries)."""

import numpy as np
import pytest

from handeye.core.transforms import geodesic_angle, invert_transform, matrix_from_rotvec
from handeye.vision import opencv as ocv
from handeye.vision import targets as tg
from handeye.world.camera import PinholeCamera, project_points

CAMERA = PinholeCamera(width=640, height=480, fx=550.0, fy=550.0, cx=320.0, cy=240.0)


@pytest.mark.parametrize("type_, size, expected", [
    ("chessboard", (8, 6), {"identity", "rot180"}),  # 9 × 7 squares: the paper's board
    ("chessboard", (7, 5), {"identity", "rot180"}),  # 8 × 6 squares
    ("chessboard", (7, 6), {"identity"}),  # 8 × 7 squares: a turn swaps the colours
    ("chessboard", (8, 8), {"identity", "rot90", "rot180", "rot270"}),  # 9 × 9 squares
    ("chessboard", (7, 7), {"identity", "rot180"}),  # 8 × 8 squares: 90° swaps the colours
    ("circles", (10, 10), {"identity", "rot90", "rot180", "rot270"}),
    ("circles", (7, 5), {"identity", "rot180"}),
    ("asymmetric_circles", (4, 11), {"identity"}),
    ("asymmetric_circles", (4, 10), {"identity", "rot180"}),
])
def test_which_targets_look_the_same_after_a_turn(type_, size, expected):
    assert {s.name for s in tg.target_symmetries(tg.Target(type_, size, 20.0))} == expected


def test_charuco_has_no_symmetry():
    target = tg.Target("charuco", (6, 6), 40.0, 30.0, "DICT_5X5_100")
    assert [s.name for s in tg.target_symmetries(target, include_flips=True)] == ["identity"]


@pytest.mark.parametrize("target", [tg.Target("circles", (6, 6), 25.0), tg.Target("chessboard", (8, 6), 30.0),
                                    tg.Target("asymmetric_circles", (4, 10), 20.0)])
def test_a_symmetry_is_a_rigid_permutation_of_the_points_and_they_form_a_group(target):
    P = target.object_points
    syms = tg.target_symmetries(target, include_flips=True)
    assert syms[0].name == "identity"
    for s in syms:
        T = s.T_sym2target
        np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
        assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
        assert sorted(s.permutation.tolist()) == list(range(len(P)))
        np.testing.assert_allclose(P @ T[:3, :3].T + T[:3, 3], P[s.permutation], atol=1e-9)
        assert s.flips_normal == (T[2, 2] < 0)
    matrices = [s.T_sym2target for s in syms]
    for A in matrices:
        for B in matrices:
            assert any(np.allclose(A @ B, C, atol=1e-9) for C in matrices)


# ------------------------------------------------------------------ simulated eye-in-hand views
T_CAM2GRIPPER = np.eye(4)
T_CAM2GRIPPER[:3, :3] = matrix_from_rotvec([0.05, -0.1, 1.5])
T_CAM2GRIPPER[:3, 3] = [40.0, -25.0, 90.0]
T_TARGET2BASE = np.eye(4)
T_TARGET2BASE[:3, :3] = matrix_from_rotvec([np.pi, 0.0, 0.3])
T_TARGET2BASE[:3, 3] = [800.0, 50.0, 0.0]


def camera_looking_at(centre, position, roll):
    """T_target2cam for a camera at `position` (target frame) looking at `centre`, rolled by `roll` rad."""
    z = centre - position
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    R_cam2target = np.column_stack([x, np.cross(z, x), z]) @ matrix_from_rotvec([0.0, 0.0, roll])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R_cam2target, position
    return invert_transform(T)


def simulate(target, rng, *, n=8, pure_translations=3, eye_in_hand=True):
    """Poses T_target2cam and T_gripper2base of `n` views, the first `pure_translations` sharing one orientation."""
    c = target.object_points.mean(axis=0)
    Ts_target2cam, Ts_gripper2base = [], []
    for k in range(n):
        if k < pure_translations:
            T = camera_looking_at(c, c + [0.0, 0.0, -700.0], 0.3)
            T[:3, 3] += [rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(-80, 80)]
        else:
            tilt = rng.uniform(0.2, 0.6)
            azimuth = rng.uniform(0, 2 * np.pi)
            offset = 700.0 * np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), -np.cos(tilt)])
            T = camera_looking_at(c, c + offset, rng.uniform(-np.pi, np.pi))
        Ts_target2cam.append(T)
        if eye_in_hand:  # T_cam2base = T_target2base · T_cam2target; gripper2base = cam2base · gripper2cam
            Ts_gripper2base.append(T_TARGET2BASE @ invert_transform(T) @ invert_transform(T_CAM2GRIPPER))
        else:  # target on the gripper (T_CAM2GRIPPER read as target2gripper), camera fixed in the base (T_TARGET2BASE as cam2base)
            Ts_gripper2base.append(T_TARGET2BASE @ T @ invert_transform(T_CAM2GRIPPER))
    return np.stack(Ts_target2cam), np.stack(Ts_gripper2base)


def detections_in(target, Ts_target2cam, names, rng, *, pixel_sigma=0.0):
    """Detections as a detector would report them: view j in the ordering of symmetry names[j]."""
    syms = {s.name: s for s in tg.target_symmetries(target)}
    out = []
    for T, name in zip(Ts_target2cam, names):
        uv = project_points(CAMERA, T, target.object_points) + pixel_sigma * rng.standard_normal((len(target.object_points), 2))
        n = len(uv)
        out.append(tg.Detection(True, None, uv[syms[name].permutation], target.object_points, np.arange(n), "up to symmetry"))
    return out


def poses_of(detections):
    return np.stack([ocv.extrinsics_from_points(d.image_points, d.object_points, CAMERA) for d in detections])


@pytest.mark.parametrize("target", [tg.Target("circles", (10, 10), 25.4), tg.Target("chessboard", (8, 6), 30.0),
                                    tg.Target("chessboard", (8, 8), 25.0), tg.Target("asymmetric_circles", (4, 10), 20.0)])
def test_resolver_undoes_every_symmetry_from_the_robot_motion(target):
    rng = np.random.default_rng(11)
    names = [s.name for s in tg.target_symmetries(target)]
    Ts_true, Ts_gripper2base = simulate(target, rng, n=10)
    truth = ["identity"] + [names[k % len(names)] for k in range(1, 10)]  # every symmetry at least twice
    dets = detections_in(target, Ts_true, truth, rng, pixel_sigma=0.1)
    res = tg.resolve_symmetries(poses_of(dets), Ts_gripper2base, tg.target_symmetries(target))
    assert [c.symmetry for c in res.choices] == truth
    assert res.ok and all(c.mismatch_deg < 1.0 for c in res.choices)
    assert all(c.method == "rotation angle" for c in res.choices[1:])
    for det, sym, T_true in zip(dets, res.symmetries, Ts_true):
        fixed = tg.relabel(det, target, sym)
        np.testing.assert_allclose(fixed.image_points, project_points(CAMERA, T_true, fixed.object_points), atol=0.5)
        T = ocv.extrinsics_from_points(fixed.image_points, fixed.object_points, CAMERA)
        assert np.degrees(geodesic_angle(T[:3, :3], T_true[:3, :3])) < 0.5
    for T_res, T_true in zip(res.Ts_target2cam, Ts_true):
        assert np.degrees(geodesic_angle(T_res[:3, :3], T_true[:3, :3])) < 0.5


def test_view_0_fixes_the_frame_and_the_others_follow_it():
    target = tg.Target("circles", (7, 5), 30.0)
    rng = np.random.default_rng(5)
    Ts_true, Ts_gripper2base = simulate(target, rng, n=6)
    truth = ["rot180", "identity", "rot180", "identity", "identity", "rot180"]
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts_true, truth, rng)), Ts_gripper2base, tg.target_symmetries(target))
    # relative to view 0 (itself turned): the views reported as it was keep their ordering, the others turn
    assert [c.symmetry for c in res.choices] == ["identity", "rot180", "identity", "rot180", "rot180", "identity"]
    assert res.ok


def test_eye_to_hand():
    target = tg.Target("circles", (10, 10), 20.0)
    rng = np.random.default_rng(9)
    Ts_true, Ts_gripper2base = simulate(target, rng, n=8, eye_in_hand=False)
    truth = ["identity", "rot90", "rot270", "identity", "rot180", "rot90", "identity", "rot180"]
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts_true, truth, rng)), Ts_gripper2base,
                                tg.target_symmetries(target), eye_in_hand=False)
    assert [c.symmetry for c in res.choices] == truth and res.ok
    # the rotation angles do not depend on the set-up (R_b R_aᵀ and R_aᵀ R_b are conjugate): the same choices
    other = tg.resolve_symmetries(poses_of(detections_in(target, Ts_true, truth, rng)), Ts_gripper2base, tg.target_symmetries(target))
    assert [c.symmetry for c in other.choices] == truth


def test_half_turn_about_the_normal_cannot_be_told_from_quarter_turns_about_the_optical_axis():
    # A 180° symmetric target, every view turned by ±90° about the optical axis (which is along the target's
    # normal): with the wrong symmetry the camera turns by 90° too, and the slide along the axis is the same.
    target = tg.Target("chessboard", (8, 6), 30.0)
    c = target.object_points.mean(axis=0)
    Ts = np.stack([camera_looking_at(c, c + [0.0, 0.0, -700.0], roll) for roll in (0.0, np.pi / 2, -np.pi / 2)])
    Gs = np.stack([T_TARGET2BASE @ invert_transform(T) @ invert_transform(T_CAM2GRIPPER) for T in Ts])
    rng = np.random.default_rng(1)
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts, ["identity", "rot180", "identity"], rng)), Gs,
                                tg.target_symmetries(target))
    assert [c.status for c in res.choices] == ["reference", "ambiguous", "ambiguous"]
    assert not res.ok and "ambiguous" in res.summary()


def test_a_pure_translation_tells_a_half_turn_by_180_degrees():
    target = tg.Target("chessboard", (8, 6), 30.0)
    rng = np.random.default_rng(2)
    Ts, Gs = simulate(target, rng, n=2, pure_translations=2)
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts, ["identity", "rot180"], rng)), Gs, tg.target_symmetries(target))
    choice = res.choices[1]
    assert choice.symmetry == "rot180" and choice.status == "resolved"
    assert choice.mismatch_deg < 0.01 and choice.runner_up_deg == pytest.approx(180.0, abs=0.01)


@pytest.mark.parametrize("reported", ["identity", "rot180"])
def test_when_the_angles_tie_the_translation_decides(reported):
    # A turn by θ about an axis at 45° to the target's normal, tan(θ/2) = 1/cos 45° (θ ≈ 109.5°): composed with
    # the half turn about the normal it still turns by θ, so only the screw's slide along its axis differs.
    target = tg.Target("chessboard", (8, 6), 30.0)
    c = target.object_points.mean(axis=0)
    T0 = camera_looking_at(c, c + [0.0, 0.0, -700.0], 0.0)
    axis = T0[:3, :3] @ [0.0, 0.0, 1.0] + [0.0, 1.0, 0.0]
    M_cam = np.eye(4)
    M_cam[:3, :3] = matrix_from_rotvec(2 * np.arctan(1 / np.cos(np.pi / 4)) * axis / np.linalg.norm(axis))
    M_cam[:3, 3] = [100.0, -50.0, 30.0]
    Ts = np.stack([T0, M_cam @ T0])
    Gs = np.stack([T_TARGET2BASE @ invert_transform(T) @ invert_transform(T_CAM2GRIPPER) for T in Ts])
    sym = {s.name: s for s in tg.target_symmetries(target)}[reported]
    res = tg.resolve_symmetries(np.stack([Ts[0], Ts[1] @ sym.T_sym2target]), Gs, tg.target_symmetries(target))
    choice = res.choices[1]
    assert choice.runner_up_deg == pytest.approx(choice.mismatch_deg, abs=1e-6)  # the angle cannot tell
    assert (choice.symmetry, choice.status, choice.method) == (reported, "resolved", "translation")
    assert choice.runner_up_mm - choice.translation_mm > tg.FIT_MM


def test_a_bad_robot_pose_is_no_fit_and_the_others_still_resolve():
    # Views reached by pure translations; view 3's robot orientation is off by 30°: no turn of the grid
    # (all about its normal, by 0°/90°/180°/270°) makes its camera motions turn by 30°.
    target = tg.Target("circles", (10, 10), 25.4)
    rng = np.random.default_rng(4)
    Ts, Gs = simulate(target, rng, n=7, pure_translations=7)
    Gs[3, :3, :3] = Gs[3, :3, :3] @ matrix_from_rotvec([0.0, np.radians(30.0), 0.0])
    truth = ["identity", "rot90", "identity", "rot180", "rot270", "rot90", "identity"]
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts, truth, rng)), Gs, tg.target_symmetries(target))
    assert res.choices[3].status == "no fit" and res.choices[3].mismatch_deg == pytest.approx(30.0, abs=0.5)
    assert all(c.status in ("reference", "resolved") and c.symmetry == t for c, t in zip(res.choices, truth) if c.view != 3)
    assert not res.ok


def test_a_detector_fixed_ordering_that_the_motion_contradicts_is_a_conflict():
    target = tg.Target("circles", (10, 10), 25.4)
    rng = np.random.default_rng(6)
    Ts, Gs = simulate(target, rng, n=6)
    truth = ["identity"] * 4 + ["rot90", "identity"]
    res = tg.resolve_symmetries(poses_of(detections_in(target, Ts, truth, rng)), Gs, tg.target_symmetries(target),
                                orientations=["origin dot"] * 6)
    assert [c.status for c in res.choices] == ["reference"] + ["resolved"] * 3 + ["conflict", "resolved"]


def test_resolver_validation():
    target = tg.Target("circles", (7, 5), 30.0)
    rng = np.random.default_rng(0)
    Ts, Gs = simulate(target, rng, n=3)
    with pytest.raises(ValueError, match="`symmetries`"):
        tg.resolve_symmetries(Ts, Gs, tg.target_symmetries(target)[1:])
    with pytest.raises(ValueError, match="`Ts_gripper2base`"):
        tg.resolve_symmetries(Ts, Gs[:2], tg.target_symmetries(target))
    with pytest.raises(ValueError, match="`orientations`"):
        tg.resolve_symmetries(Ts, Gs, tg.target_symmetries(target), orientations=["unique"])


def test_symmetries_are_computed_once_per_target_and_shared_read_only():
    # a 24 × 17 board has 408 points; the symmetries are cached per (hashable, frozen) target, so the arrays every
    # caller gets are the same objects and must not be writable
    target = tg.Target("chessboard", (24, 17), 20.0)
    first, again = tg.point_symmetries(target), tg.point_symmetries(tg.Target("chessboard", (24, 17), 20.0))
    assert [s.name for s in first] == ["identity", "rot180", "flip_x", "flip_y"]
    assert all(a is b for a, b in zip(first, again))
    with pytest.raises(ValueError, match="read-only"):
        first[1].permutation[0] = 0
    with pytest.raises(ValueError, match="read-only"):
        first[1].T_sym2target[0, 3] = 0.0
    # the k-d tree matching gives the permutation a direct comparison gives: rot180 maps point k onto n − 1 − k
    np.testing.assert_array_equal(first[1].permutation, np.arange(408)[::-1])
