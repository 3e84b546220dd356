"""OpenCV's solvers behind the checked API: conventions, degeneracy, version-dependent behaviour."""

import numpy as np
import pytest

import handeye as he
from handeye import observability, opencv, solvers
from handeye.paper.synthetic import random_transform


def _rotation_poses(rng, n=5, lo=25.0, hi=60.0):
    G0 = random_transform(rng, scale_mm=400)
    out = [G0]
    for _ in range(n - 1):
        G = G0.copy()
        axis = rng.standard_normal(3)
        G[:3, :3] = G0[:3, :3] @ he.matrix_from_rotvec(np.radians(rng.uniform(lo, hi)) * axis / np.linalg.norm(axis))
        G[:3, 3] += rng.normal(0, 60, 3)
        out.append(G)
    return np.stack(out)


def _translation_poses(rng, steps):
    G = [random_transform(rng, scale_mm=400)]
    for d in steps:
        g = G[-1].copy()
        g[:3, 3] += d
        G.append(g)
    return np.stack(G)


def test_opencv_version_is_the_pinned_one():
    assert opencv.opencv_version().startswith("5.")


@pytest.mark.parametrize("method", observability.SOLVERS)
def test_eye_in_hand_round_trip(method, rng):
    X = random_transform(rng)  # T_gripper2cam, the paper's X
    board = random_transform(rng, scale_mm=500)  # T_target2base
    Gs = _rotation_poses(rng)
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    sol = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=method)
    np.testing.assert_allclose(sol.T_gripper2cam, X, atol=1e-6)
    np.testing.assert_allclose(sol.T_cam2gripper, he.invert_transform(X), atol=1e-6)  # OpenCV's direction
    with pytest.raises(ValueError, match="eye-in-hand: it has no eye-to-hand"):
        sol.T_cam2base


@pytest.mark.parametrize("method", observability.SOLVERS)
def test_eye_to_hand_round_trip(method, rng):
    C = random_transform(rng, scale_mm=800)  # T_base2cam: the camera is fixed
    Q = random_transform(rng, scale_mm=100)  # T_target2gripper: the board rides on the gripper
    Gs = _rotation_poses(rng)
    Ws = np.stack([C @ G @ Q for G in Gs])
    sol = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=method, setup="eye_to_hand")
    np.testing.assert_allclose(sol.T_base2cam, C, atol=1e-6)
    np.testing.assert_allclose(sol.T_cam2base, he.invert_transform(C), atol=1e-6)


def test_swapping_the_two_lists_is_not_silently_accepted(rng):
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _rotation_poses(rng)
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    sol = solvers.calibrate_opencv(Ts_gripper2base=Ws, Ts_target2cam=Gs, method="park")  # the classic bug
    assert np.abs(sol.T_gripper2cam - X).max() > 1.0  # a different, wrong answer: keyword names are the guard


def test_pure_translations_are_refused_by_every_solver_and_andreff_gives_r(rng):
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _translation_poses(rng, [[0, 37, 0], [55, 0, 0], [0, 0, 30]])
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    for m in observability.SOLVERS:
        with pytest.raises(he.DegenerateMotionError, match="pure translations"):
            solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=m)
    sol = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="andreff", rotation_only=True)
    np.testing.assert_allclose(sol.T_gripper2cam[:3, :3], X[:3, :3], atol=1e-9)
    assert np.all(np.isnan(sol.T_gripper2cam[:3, 3]))


def test_what_raw_opencv_does_on_the_papers_motion_set(rng):
    """Two orthogonal translations (3 poses): OpenCV returns identity, NaN or wrong rotations without raising."""
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _translation_poses(rng, [[0, 37, 0], [55, 0, 0]])
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    tsai = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="tsai", check=False)
    np.testing.assert_allclose(tsai.T_cam2gripper[:3, :3], np.eye(3), atol=0)  # the silent identity
    with pytest.raises(he.DegenerateMotionError):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="tsai")


@pytest.mark.parametrize("angle,works", [(12.0, False), (16.0, False), (18.5, True), (60.0, True), (115.0, True), (118.0, False)])
def test_tsai_rotation_window_of_the_pinned_opencv(angle, works, rng):
    """OpenCV ≥ 4.10 keeps pose pairs with 0.3 ≤ 2 sin(θ/2) ≤ 1.7 (θ in 17.25°–116.42°) and needs 2 of them."""
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    G0 = random_transform(rng, scale_mm=400)
    Gs = [G0.copy(), G0.copy(), G0.copy()]
    Gs[1][:3, :3] = G0[:3, :3] @ he.matrix_from_rotvec(np.radians(angle) * np.array([1.0, 0, 0]))
    Gs[2][:3, :3] = G0[:3, :3] @ he.matrix_from_rotvec(np.radians(angle) * np.array([0, 1.0, 0]))
    Gs[1][:3, 3] += [10, 20, 5]
    Gs[2][:3, 3] += [-10, 5, 20]
    Gs = np.stack(Gs)
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    raw = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="tsai", check=False)
    assert (np.abs(raw.T_gripper2cam - X).max() < 1e-6) == works
    assert raw.report.support["tsai"][0] == works  # the report predicts OpenCV's behaviour
    if not works:
        with pytest.raises(he.DegenerateMotionError, match="Tsai keeps only pose pairs rotated by 17.3–116.4°"):
            solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="tsai")


def test_bad_inputs_are_clear_errors(rng):
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _rotation_poses(rng)
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    with pytest.raises(ValueError, match="expected one camera pose per robot pose, got 5 and 4"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws[:4], method="park")
    with pytest.raises(ValueError, match=r"rotation vectors\?"):
        solvers.calibrate_opencv(Ts_gripper2base=np.zeros((5, 3)), Ts_target2cam=Ws, method="park")
    metres = Ws.copy()
    metres[:, :3, 3] /= 1000.0
    with pytest.raises(ValueError, match="mm mixed with metres"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=metres, method="park")
    nan = Ws.copy()
    nan[2, 0, 3] = np.nan
    with pytest.raises(ValueError, match=r"`Ts_target2cam`: expected finite values"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=nan, method="park")
    with pytest.raises(ValueError, match="`method`: expected one of"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="svd")
    with pytest.raises(ValueError, match="`setup`: expected one of"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="park", setup="hand_in_eye")
    with pytest.raises(ValueError, match="expected at least 3 poses"):
        solvers.calibrate_opencv(Ts_gripper2base=Gs[:2], Ts_target2cam=Ws[:2], method="park")


def test_tiny_rotations_do_not_make_the_papers_design_solvable(rng):
    """Regression: 0.005° of orientation jitter once turned the pure-translation design 'determined'."""
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _translation_poses(rng, [[0, 37, 0], [55, 0, 0]]).copy()
    for G in Gs:  # the arm's repeatability and orientation jitter at each view
        G[:3, 3] += 0.028 * rng.standard_normal(3)
        G[:3, :3] = G[:3, :3] @ he.matrix_from_rotvec(np.radians(0.005) * rng.standard_normal(3))
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    report = observability.observability_report(Ts_gripper2base=Gs)
    assert report.classification == "coplanar_translations"
    assert report.rotation_determined and not report.translation_determined
    for m in observability.SOLVERS:
        with pytest.raises(he.DegenerateMotionError):
            solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=m)


def test_a_base_frame_near_the_tool_is_not_called_mixed_units(rng):
    X, board = random_transform(rng), random_transform(rng, scale_mm=500)
    Gs = _rotation_poses(rng)
    Gs[:, :3, 3] = rng.normal(0, 5, (len(Gs), 3))  # a user frame a few mm from the flange, wrist rotations
    Ws = np.stack([X @ he.invert_transform(G) @ board for G in Gs])
    sol = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method="park")
    np.testing.assert_allclose(sol.T_gripper2cam, X, atol=1e-6)


# ---------------------------------------------------------------- the length unit

def _noisy_pairs(rng, setup, n=8):
    """n views with rotations 25–60° and PnP-sized noise (0.2°, 0.5 mm on the camera poses): every solver has its own answer."""
    A, B = random_transform(rng, scale_mm=200), random_transform(rng, scale_mm=500)  # X and the board (eye-in-hand), or the reverse
    Gs = _rotation_poses(rng, n=n)
    Ws = np.stack([A @ he.invert_transform(G) @ B if setup == "eye_in_hand" else B @ G @ A for G in Gs])
    for W in Ws:
        W[:3, :3] = W[:3, :3] @ he.matrix_from_rotvec(np.radians(0.2) * rng.standard_normal(3))
        W[:3, 3] += rng.normal(0.0, 0.5, 3)
    return Gs, Ws


def _in_unit(Ts, k):
    out = np.array(Ts, dtype=float, copy=True)
    out[..., :3, 3] *= k
    return out


def _moved(T, T_ref):
    """The rotation between two transforms (rad) and their translations' difference relative to `T_ref`'s."""
    return float(np.linalg.norm(he.rotvec_from_matrix(T[:3, :3].T @ T_ref[:3, :3]))), float(np.linalg.norm(T[:3, 3] - T_ref[:3, 3]) / np.linalg.norm(T_ref[:3, 3]))


# rounding through OpenCV's solvers moves X by ≤ 1.6e-15 rad and 2e-14 relative (measured on the registry's
# designs); raw OpenCV moves Andreff, Daniilidis and Li by 3e-8–7e-6 rad and 1e-7–4e-5 relative (there; here
# 2e-7–4e-7): 1e-9 tells them apart
CLOSED_FORM_RTOL = 1e-9


@pytest.mark.parametrize("setup", ["eye_in_hand", "eye_to_hand"])
@pytest.mark.parametrize("method", observability.SOLVERS)
def test_every_solver_gives_the_same_x_in_any_length_unit(method, setup, rng):
    """Every input translation × 1000 (mm → µm): X's rotation and its translation (scaled back) unchanged.

    Not × 1/1000: the inputs are mm, and the observability report's mm constants (the orbit's lever arm) see
    metres as an orbit about one point, which Andreff and Li refuse."""
    Gs, Ws = _noisy_pairs(rng, setup)
    T = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=method, setup=setup, diagnose=False).T_cam2mount
    T_um = solvers.calibrate_opencv(Ts_gripper2base=_in_unit(Gs, 1000.0), Ts_target2cam=_in_unit(Ws, 1000.0), method=method, setup=setup,
                                    diagnose=False).T_cam2mount
    angle, relative = _moved(_in_unit(T_um, 1e-3), T)
    assert angle < CLOSED_FORM_RTOL and relative < CLOSED_FORM_RTOL, (angle, relative)


@pytest.mark.parametrize("method", ["andreff", "daniilidis"])
def test_raw_opencv_depends_on_the_unit_and_the_solver_is_opencv_in_the_median_translation_unit(method, rng):
    """The test above could fail: raw OpenCV moves with the unit; the solver is OpenCV on translations / their median norm."""
    Gs, Ws = _noisy_pairs(rng, "eye_in_hand")

    def raw(k):
        R, t = opencv.hand_eye_raw(Gs[:, :3, :3], Gs[:, :3, 3] * k, Ws[:, :3, :3], Ws[:, :3, 3] * k, method)
        return he.transform_from(R=R, t=t / k)

    angle, relative = _moved(raw(1000.0), raw(1.0))
    assert angle > 10 * CLOSED_FORM_RTOL and relative > 10 * CLOSED_FORM_RTOL, (angle, relative)  # measured 2e-7–4e-7
    unit = float(np.median(np.linalg.norm(np.concatenate([Gs[:, :3, 3], Ws[:, :3, 3]]), axis=1)))
    assert solvers.length_unit_of(Gs, Ws) == unit
    T = solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=Ws, method=method, diagnose=False).T_cam2gripper
    np.testing.assert_allclose(T, raw(1 / unit), rtol=0, atol=1e-12 * unit)
