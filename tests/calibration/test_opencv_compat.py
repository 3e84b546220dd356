"""``he.calibrate_hand_eye``: OpenCV's signature and answer, with the package's checks where OpenCV has none."""

import warnings

import numpy as np
import pytest

import handeye as he
from handeye import opencv
from handeye.calibration import opencv_compat, solvers
from handeye.calibration.solvers import HandEyeConsistencyWarning
from handeye.realdata.simulated import simulated_design

# The same OpenCV function is called on the same float64 numbers, so the answers are the same to the last bit;
# 1e-12 only leaves room for a reordering of the stacking.
SAME = 1e-12


@pytest.fixture(scope="module")
def eye_in_hand():
    """A realistic eye-in-hand set (10 rotation-rich views, the board in front of the camera): poses and the truth."""
    d = simulated_design()
    Ts_target2cam = np.stack([he.invert_transform(d.T_cam2mount) @ he.invert_transform(G) @ d.T_target2holder for G in d.Ts_gripper2base])
    return d.Ts_gripper2base, Ts_target2cam, d.T_cam2mount


def _noisy(Ts, rng, *, mm=0.3, deg=0.05):
    out = Ts.copy()
    for T in out:
        T[:3, :3] = T[:3, :3] @ he.matrix_from_rotvec(np.radians(deg) * rng.standard_normal(3))
        T[:3, 3] += rng.normal(0.0, mm, 3)
    return out


def _lists(G, W):
    """OpenCV's four lists: 3 × 3 rotations and 3 × 1 translations."""
    return [g[:3, :3] for g in G], [g[:3, 3:4] for g in G], [w[:3, :3] for w in W], [w[:3, 3:4] for w in W]


@pytest.mark.parametrize("method", opencv.HAND_EYE_METHODS)
def test_the_answer_is_opencvs(method, eye_in_hand, rng):
    """On noisy data (where the methods differ), the result is cv2.calibrateHandEye's, shaped as cv2 shapes it:
    on the translations divided by their median norm (then scaled back), which Tsai, Park and Horaud do not feel."""
    G, W, _ = eye_in_hand
    W = _noisy(W, rng)
    R, t = he.calibrate_hand_eye(*_lists(G, W), method=method)
    unit = solvers.length_unit_of(G, W)
    R_cv, t_cv = opencv.hand_eye_raw(G[:, :3, :3], G[:, :3, 3] / unit, W[:, :3, :3], W[:, :3, 3] / unit, method)
    assert R.shape == (3, 3) and t.shape == (3, 1)
    np.testing.assert_allclose(R, R_cv, rtol=0, atol=SAME)
    np.testing.assert_allclose(t.ravel(), t_cv * unit, rtol=0, atol=SAME * unit)
    if method in ("tsai", "park", "horaud"):  # the raw answer in mm, to rounding
        R_mm, t_mm = opencv.hand_eye_raw(G[:, :3, :3], G[:, :3, 3], W[:, :3, :3], W[:, :3, 3], method)
        np.testing.assert_allclose(R, R_mm, rtol=0, atol=1e-12)
        np.testing.assert_allclose(t.ravel(), t_mm, rtol=0, atol=1e-9)


@pytest.mark.parametrize("method", opencv_compat.METHODS)
def test_noise_free_recovery_of_t_cam2gripper(method, eye_in_hand):
    """Every accepted method, the robot–world solvers too, recovers OpenCV's T_cam2gripper from exact poses."""
    G, W, T_cam2gripper = eye_in_hand
    R, t = he.calibrate_hand_eye(*_lists(G, W), method=method)
    np.testing.assert_allclose(R, T_cam2gripper[:3, :3], atol=1e-8)
    np.testing.assert_allclose(t.ravel(), T_cam2gripper[:3, 3], atol=1e-6)  # mm, at ~300 mm: 1e-8 relative


def test_opencv_flags_name_the_same_methods():
    """``method=cv2.CALIB_HAND_EYE_PARK`` works unchanged: the flag values are those of the installed OpenCV."""
    cv2 = opencv._cv2()
    for value, name in opencv_compat.OPENCV_FLAGS.items():
        assert getattr(cv2, f"CALIB_HAND_EYE_{name.upper()}") == value
        assert opencv_compat.method_from_opencv(value) == name
    with pytest.raises(ValueError, match=r"`method`: expected one of tsai, park, .* got 'PARK'"):
        opencv_compat.method_from_opencv("PARK")
    with pytest.raises(ValueError, match="got True"):
        opencv_compat.method_from_opencv(True)  # a bool is not a flag


def test_every_input_shape_opencv_takes_gives_the_same_answer(eye_in_hand):
    """Lists of (3, 3) and (3, 1), stacked arrays (n, 3, 3) and (n, 3), rotation vectors (3, 1): one answer."""
    G, W, _ = eye_in_hand
    reference = he.calibrate_hand_eye(*_lists(G, W))
    stacked = he.calibrate_hand_eye(G[:, :3, :3], G[:, :3, 3], W[:, :3, :3], W[:, :3, 3])
    rvecs = he.calibrate_hand_eye([he.rotvec_from_matrix(g[:3, :3]).reshape(3, 1) for g in G], list(G[:, :3, 3]),
                                  [he.rotvec_from_matrix(w[:3, :3]).reshape(3, 1) for w in W], list(W[:, :3, 3]))
    float32 = he.calibrate_hand_eye(*[[np.float32(a) for a in lst] for lst in _lists(G, W)])
    for other, atol in ((stacked, SAME), (rvecs, 1e-9), (float32, 1e-3)):  # float32: 7 digits of 300 mm
        np.testing.assert_allclose(other[0], reference[0], atol=atol)
        np.testing.assert_allclose(other[1], reference[1], atol=atol)


def test_stacked_rotation_vectors_are_accepted_as_rows_or_columns(eye_in_hand):
    """Rotation vectors stacked (n, 3), one per row, as translations are, or (n, 3, 1): the list's answer."""
    G, W, _ = eye_in_hand
    reference = he.calibrate_hand_eye(*_lists(G, W))
    rows_g = np.stack([he.rotvec_from_matrix(g[:3, :3]) for g in G])
    rows_w = np.stack([he.rotvec_from_matrix(w[:3, :3]) for w in W])
    for shape in ((len(G), 3), (len(G), 3, 1)):
        R, t = he.calibrate_hand_eye(rows_g.reshape(shape), G[:, :3, 3], rows_w.reshape(shape), W[:, :3, 3])
        np.testing.assert_allclose(R, reference[0], atol=1e-9)  # the matrices rebuilt from rotation vectors: 1e-9 as above
        np.testing.assert_allclose(t, reference[1], atol=1e-9)


def test_a_3_by_3_array_is_refused_as_ambiguous_with_both_ways_out(eye_in_hand):
    """With 3 views, (3, 3) could be one rotation matrix or three rotation vectors: refused, saying how to stack them;
    the ways the message names work."""
    G, W, _ = eye_in_hand
    G, W = G[:3], W[:3]
    rows_g = np.stack([he.rotvec_from_matrix(g[:3, :3]) for g in G])
    rows_w = np.stack([he.rotvec_from_matrix(w[:3, :3]) for w in W])
    with pytest.raises(ValueError, match=r"^`R_gripper2base`: expected a list of rotations .* got one \(3, 3\) array, which is either "
                                         r"one rotation matrix \(one view\) or three rotation vectors; pass a list, or stack .* "
                                         r"rotation vectors as \(n, 3, 1\)$"):
        he.calibrate_hand_eye(rows_g, G[:, :3, 3], rows_w, W[:, :3, 3])
    reference = he.calibrate_hand_eye(*_lists(G, W))
    for way in (lambda r: r.reshape(3, 3, 1), list):
        R, t = he.calibrate_hand_eye(way(rows_g), G[:, :3, 3], way(rows_w), W[:, :3, 3])
        np.testing.assert_allclose(R, reference[0], atol=1e-9)
        np.testing.assert_allclose(t, reference[1], atol=1e-9)


def test_eye_to_hand_returns_t_cam2base():
    d = simulated_design(setup="eye_to_hand")
    W = np.stack([he.invert_transform(d.T_cam2mount) @ G @ d.T_target2holder for G in d.Ts_gripper2base])
    R, t = he.calibrate_hand_eye(*_lists(d.Ts_gripper2base, W), setup="eye_to_hand")
    np.testing.assert_allclose(R, d.T_cam2mount[:3, :3], atol=1e-8)
    np.testing.assert_allclose(t.ravel(), d.T_cam2mount[:3, 3], atol=1e-6)


def test_opencvs_eye_to_hand_recipe_gives_the_setup_answer_and_the_two_together_are_refused(rng):
    """OpenCV's recipe (inverted robot poses, default setup) is the same AX = XB problem: the same T_cam2base as
    setup="eye_to_hand" with the poses as reported, no warning, on noisy poses too; inverting AND declaring is refused."""
    d = simulated_design(setup="eye_to_hand")
    W = _noisy(np.stack([he.invert_transform(d.T_cam2mount) @ G @ d.T_target2holder for G in d.Ts_gripper2base]), rng)
    Gi = np.stack([he.invert_transform(g) for g in d.Ts_gripper2base])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        recipe = he.calibrate_hand_eye(*_lists(Gi, W))
        declared = he.calibrate_hand_eye(*_lists(d.Ts_gripper2base, W), setup="eye_to_hand")
    np.testing.assert_allclose(recipe[0], declared[0], atol=SAME)  # the same solver on the same inverted poses
    np.testing.assert_allclose(recipe[1], declared[1], atol=1e-9)  # mm, at ~1600 mm
    np.testing.assert_allclose(recipe[1].ravel(), d.T_cam2mount[:3, 3], atol=5.0)  # 0.3 mm / 0.05° noise, 1.6 m away: 0.5–1.7 mm on seeds 0–4
    with pytest.raises(ValueError, match=r"calibrate_hand_eye\('park', eye_to_hand\): the pose lists do not fit .*"
                                         r"the robot poses are inverted .*or the setup is eye_in_hand"):
        he.calibrate_hand_eye(*_lists(Gi, W), setup="eye_to_hand")


def test_metres_with_unit_m_give_the_mm_answer_in_metres(eye_in_hand):
    G, W, _ = eye_in_hand
    Rg, tg, Rw, tw = _lists(G, W)
    R_mm, t_mm = he.calibrate_hand_eye(Rg, tg, Rw, tw)
    R_m, t_m = he.calibrate_hand_eye(Rg, [t / 1000 for t in tg], Rw, [t / 1000 for t in tw], unit="m")
    np.testing.assert_allclose(R_m, R_mm, atol=SAME)
    np.testing.assert_allclose(t_m * 1000, t_mm, atol=1e-9)


def test_metres_passed_as_mm_are_refused_with_the_fix(eye_in_hand):
    """In metres the board sits < 10 'mm' from the camera, which no camera images; the checks' mm tolerances would not hold."""
    G, W, _ = eye_in_hand
    Rg, tg, Rw, tw = _lists(G, W)
    with pytest.raises(ValueError, match=r"`t_target2cam`: expected the target at least 10 mm .* metres\? pass unit='m'"):
        he.calibrate_hand_eye(Rg, [t / 1000 for t in tg], Rw, [t / 1000 for t in tw])


def test_millimetres_passed_with_unit_m_are_refused_with_the_fix(eye_in_hand):
    """In mm read as metres the board sits ~300 m from the camera, which no calibration images; refused above 20 m."""
    G, W, _ = eye_in_hand
    with pytest.raises(ValueError, match=r"^`t_target2cam`: expected the target at most 20 m from the camera, got a median "
                                         r"distance of \d+ m with unit = 'm'; millimetres\? pass unit='mm'"):
        he.calibrate_hand_eye(*_lists(G, W), unit="m")


def test_robot_in_metres_camera_in_mm_is_refused(eye_in_hand):
    """OpenCV returns a wrong X silently; here the mix of units is named, with the user's argument names."""
    G, W, _ = eye_in_hand
    Rg, tg, Rw, tw = _lists(G, W)
    with pytest.raises(ValueError, match=r"^`t_gripper2base` and `t_target2cam`: expected translations in the same unit.*mm mixed with metres"):
        he.calibrate_hand_eye(Rg, [t / 1000 for t in tg], Rw, tw)


def test_pure_translations_are_refused_before_solving():
    """OpenCV returns a translation that pure translations cannot determine; here the design is refused and the fix said."""
    d = simulated_design(design="translations", n_views=5)
    W = np.stack([he.invert_transform(d.T_cam2mount) @ he.invert_transform(G) @ d.T_target2holder for G in d.Ts_gripper2base])
    with pytest.raises(he.DegenerateMotionError, match="translation not determined at all — pure translations determine R but not t"):
        he.calibrate_hand_eye(*_lists(d.Ts_gripper2base, W))


def test_inverted_robot_poses_are_refused_and_named(eye_in_hand):
    """T_base2gripper passed as an eye-in-hand set's robot poses (a slip): OpenCV answers; here it is named."""
    G, W, _ = eye_in_hand
    Gi = np.stack([he.invert_transform(g) for g in G])
    with pytest.raises(ValueError, match=r"calibrate_hand_eye\('park', eye_in_hand\): the pose lists do not fit .*"
                                         r"the robot poses are inverted \(T_base2gripper passed as `R_gripper2base`, `t_gripper2base`\)"
                                         r".*Nothing is returned"):
        he.calibrate_hand_eye(*_lists(Gi, W))


def test_inverted_camera_poses_are_refused_and_named(eye_in_hand):
    G, W, _ = eye_in_hand
    Wi = np.stack([he.invert_transform(w) for w in W])
    with pytest.raises(ValueError, match=r"the camera poses are inverted \(T_cam2target passed as `R_target2cam`, `t_target2cam`\)"):
        he.calibrate_hand_eye(*_lists(G, Wi))


def test_strict_false_returns_opencvs_answer_with_a_warning(eye_in_hand):
    G, W, _ = eye_in_hand
    Gi = np.stack([he.invert_transform(g) for g in G])
    with pytest.warns(HandEyeConsistencyWarning, match="the robot poses are inverted") as caught:
        R, t = he.calibrate_hand_eye(*_lists(Gi, W), strict=False)
    assert caught[0].filename == __file__  # the warning points at the caller's line
    R_cv, t_cv = opencv.hand_eye_raw(Gi[:, :3, :3], Gi[:, :3, 3], W[:, :3, :3], W[:, :3, 3], "park")
    np.testing.assert_allclose(R, R_cv, atol=SAME)
    np.testing.assert_allclose(t.ravel(), t_cv, atol=SAME)


def test_consistent_data_raise_no_warning(eye_in_hand, rng):
    G, W, _ = eye_in_hand
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        he.calibrate_hand_eye(*_lists(G, _noisy(W, rng)))


@pytest.mark.parametrize("change, message", [
    (lambda L: (L[0][:5], L[1], L[2], L[3]), r"expected one entry per view in each, got R_gripper2base = 5, t_gripper2base = 10"),
    (lambda L: tuple(x[:2] for x in L), r"`R_gripper2base`: expected at least 3 views \(2 motions\), got 2"),
    (lambda L: (L[0][0], L[1], L[2], L[3]), r"`R_gripper2base`: expected a list of rotations .* got one \(3, 3\) array"),
    (lambda L: (L[0][0][0], L[1], L[2], L[3]), r"`R_gripper2base`: expected a list of 3 × 3 rotation matrices .* got \(3,\)"),
    (lambda L: (L[0], L[1], [1.01 * r for r in L[2]], L[3]), r"`R_target2cam\[0\]`: expected a rotation matrix with orthonormal columns"),
    (lambda L: (L[0], L[0], L[2], L[3]), r"`t_gripper2base\[0\]`: expected a translation of shape \(3, 1\) or \(3,\), got shape \(3, 3\)"),
])
def test_malformed_lists_name_the_argument(change, message, eye_in_hand):
    G, W, _ = eye_in_hand
    with pytest.raises(ValueError, match=message):
        he.calibrate_hand_eye(*change(_lists(G, W)))


def test_unknown_setup_and_unit_are_refused(eye_in_hand):
    G, W, _ = eye_in_hand
    with pytest.raises(ValueError, match=r"`setup`: expected one of \('eye_in_hand', 'eye_to_hand'\), got 'eye-in-hand'"):
        he.calibrate_hand_eye(*_lists(G, W), setup="eye-in-hand")
    with pytest.raises(ValueError, match="`unit`: expected one of mm, m, got 'cm'"):
        he.calibrate_hand_eye(*_lists(G, W), unit="cm")


def test_the_docs_page_example_runs_and_shows_each_outcome(capsys):
    """docs/from_opencv.md's "Try it" block, run as written: the recovered t_cam2gripper, the mix-up named, then
    eye-to-hand's t_cam2base by OpenCV's recipe and by `setup`, both the truth."""
    import re
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "from_opencv.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```python\n(.*?)```", page.split("## Try it", 1)[1], flags=re.S)
    exec(compile(code, "docs/from_opencv.md", "exec"), {})
    first, second, third = capsys.readouterr().out.splitlines()
    truth = simulated_design().T_cam2mount[:3, 3]
    assert first == f"{np.round(truth, 3)} {np.round(truth, 3)}"
    assert "the robot poses are inverted" in second
    truth = np.round(simulated_design(setup="eye_to_hand").T_cam2mount[:3, 3], 3)
    assert third == f"{truth} {truth} {truth}"
