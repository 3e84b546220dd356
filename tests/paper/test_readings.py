"""The readings of the paper's a, a′ (handeye.paper.readings): each one's R, T, X and the constraints it passes."""

import numpy as np
import pytest

import handeye as he
from handeye.paper import audit, readings
from handeye.paper.synthetic import random_transform, simulate_translation_protocol

#: Exact linear algebra on vectors and transforms of a few hundred mm: only floating-point error remains.
EXACT = 1e-9


@pytest.fixture(scope="module")
def results(paper):
    return {r.reading.name: r for r in readings.evaluate_readings(paper)}


def test_every_frame_and_sign_is_enumerated_once():
    pairs = {(r.frame, r.sign) for r in readings.READINGS}
    assert pairs == {("gripper", 1), ("gripper", -1), ("base", 1), ("base", -1)}
    assert readings.READINGS[0].name == "fixed_point_in_gripper"  # the paper's own, used by the recomputation


def test_u_gripper_of_each_reading_on_the_papers_vectors(paper):
    eR = paper.value("eR")
    a = paper.value("a")
    expected = {"fixed_point_in_gripper": a, "tool_motion_in_gripper": -a, "tool_motion_in_base": -eR @ a, "fixed_point_in_base": eR @ a}
    for name, u in expected.items():
        np.testing.assert_allclose(readings.u_gripper_from_reading(a, reading=name, R_base2gripper=eR), u, rtol=0, atol=0)


def test_the_base_motion_of_the_tool_motion_in_base_is_the_printed_vector(paper):
    # a base-frame jog of the tool by a moves the gripper along a in the base frame
    eR = paper.value("eR")
    for a in (paper.value("a"), paper.value("a2")):
        u = readings.u_gripper_from_reading(a, reading="tool_motion_in_base", R_base2gripper=eR)
        np.testing.assert_allclose(readings.base_motion_from_u_gripper(u, R_base2gripper=eR), a, rtol=0, atol=EXACT)
        # and it inverts the method's own conversion of a base-frame motion
        np.testing.assert_allclose(he.gripper_direction_from_base_motion(R_base2gripper=eR, d_base=a), u, rtol=0, atol=EXACT)


def test_the_papers_reading_reproduces_the_papers_r_and_t(paper, results, report):
    r = results["fixed_point_in_gripper"]
    np.testing.assert_allclose(r.R_gripper2cam, report.quantity("R").recomputed, rtol=0, atol=0)
    np.testing.assert_allclose(r.t_gripper2cam, report.quantity("T").recomputed, rtol=0, atol=0)


def test_flipping_both_signs_rotates_x_by_180_degrees_about_the_tool_axis(results):
    # a → −a, a′ → −a′ keeps a × a′, so A becomes A·diag(−1, −1, 1) and R becomes R·A·diag(−1, −1, 1)·A⁻¹;
    # for the paper's A (a permutation with a sign) that is R·diag(−1, −1, 1)
    R_plus = results["fixed_point_in_gripper"].R_gripper2cam
    R_minus = results["tool_motion_in_gripper"].R_gripper2cam
    np.testing.assert_allclose(R_minus, R_plus @ np.diag([-1.0, -1.0, 1.0]), rtol=0, atol=EXACT)
    assert R_minus[2, 2] == pytest.approx(0.977, abs=5e-4)  # the R₃₃ = +0.977, to the printed 3 decimals
    assert np.linalg.norm(results["tool_motion_in_gripper"].t_gripper2cam) == pytest.approx(188.3, abs=0.05)


def test_base_frame_readings_put_the_camera_beyond_the_board(results):
    for name in ("tool_motion_in_base", "fixed_point_in_base"):
        r = results[name]
        assert not r.check("camera_on_touched_side").passed
        assert not r.check("mount_size").passed
        assert np.linalg.norm(r.t_gripper2cam) > 2000.0  # the 2.4 m of notebook 02
        assert not r.survives_geometry and not r.survives


def test_two_readings_survive_geometry_and_table1_keeps_one_by_its_convention(results):
    listed = list(results.values())
    assert readings.surviving_readings(listed, with_table1=False) == ["fixed_point_in_gripper", "tool_motion_in_gripper"]
    assert readings.surviving_readings(listed) == ["fixed_point_in_gripper"]
    # with Table 1's gripper side read in the opposite convention the verdict flips
    t1_plus, t1_minus = results["fixed_point_in_gripper"].check("table1"), results["tool_motion_in_gripper"].check("table1")
    assert t1_plus.passed and not t1_plus.passed_alternative
    assert t1_minus.passed_alternative and not t1_minus.passed
    verdict = readings.reading_verdict(listed)
    assert "stays ambiguous" in verdict and "tool_motion_in_gripper instead" in verdict


def test_table1_check_leaves_out_the_pair_whose_camera_rotated(paper):
    motions, used, excluded = readings.table1_translation_pairs(paper)
    assert used == ["2"] and excluded == ["1"]  # pair 1's camera rotates 7.5° (an erratum of the audit)
    for M_cam, _ in motions:
        assert he.geodesic_angle(np.eye(3), M_cam[:3, :3]) <= audit.MEASUREMENT_MARGIN


def test_table1_residual_is_zero_for_the_true_x_and_twice_the_motion_for_the_flipped_one(rng):
    X = random_transform(rng)
    d = np.array([10.0, -40.0, 3.0])
    M_gripper = he.transform_from(R=np.eye(3), t=d)
    M_cam = X @ M_gripper @ he.invert_transform(X)
    res = readings.table1_translation_residuals(X, [(M_cam, M_gripper)])
    np.testing.assert_allclose(res, 0.0, rtol=0, atol=EXACT)
    # reversing the gripper side: R·(−d) against R·d
    res_rev = readings.table1_translation_residuals(X, [(M_cam, M_gripper)], reverse_gripper=True)
    np.testing.assert_allclose(res_rev, 2 * np.linalg.norm(d), rtol=1e-12, atol=0)


def test_a_synthetic_base_frame_jog_needs_the_tool_motion_in_base_reading(rng):
    # a synthetic experiment whose controller vectors are base-frame jogs: the right u_gripper recovers X exactly
    X_true = random_transform(rng)
    proto = simulate_translation_protocol(T_gripper2cam=X_true, T_gripper2base=random_transform(rng, scale_mm=600),
                                          T_target2base=random_transform(rng, scale_mm=600),
                                          d_base=np.array([0.0, 37.0, 0.0]), d2_base=np.array([55.0, 0.0, 0.0]))
    R_base2gripper = proto.T_base2gripper[:3, :3]
    u = readings.u_gripper_from_reading([0, 1, 0], reading="tool_motion_in_base", R_base2gripper=R_base2gripper)
    np.testing.assert_allclose(u, proto.u_gripper, rtol=0, atol=EXACT)


def test_unknown_reading_and_bad_vectors_raise():
    with pytest.raises(ValueError, match="`name`: expected one of"):
        readings.reading_by_name("tool_frame")
    with pytest.raises(ValueError, match="`a`"):
        readings.u_gripper_from_reading([0, 0, 0], reading="tool_motion_in_base", R_base2gripper=np.eye(3))
    with pytest.raises(ValueError, match="`R_base2gripper`"):
        readings.u_gripper_from_reading([0, 1, 0], reading="tool_motion_in_base", R_base2gripper=np.ones((3, 3)))


def test_every_orthonormalisation_gives_the_same_survivors(paper):
    for method in he.ROTATION_METHODS:
        listed = readings.evaluate_readings(paper, method=method)
        assert readings.surviving_readings(listed, with_table1=False) == ["fixed_point_in_gripper", "tool_motion_in_gripper"], method
        assert readings.surviving_readings(listed) == ["fixed_point_in_gripper"], method


def test_report_carries_the_readings(report):
    data = report.to_dict()["readings"]
    assert data["used_by_recomputation"] == "fixed_point_in_gripper"
    assert data["survive_geometry"] == ["fixed_point_in_gripper", "tool_motion_in_gripper"]
    assert data["survive"] == ["fixed_point_in_gripper"]
    assert [r["name"] for r in data["results"]] == [r.name for r in readings.READINGS]
    assert all({"name", "measured", "limit", "passed", "evidence"} <= set(c) for r in data["results"] for c in r["checks"])
    assert "Reading of a, a′" in he.format_report(report)


def test_the_board_lies_flat_in_every_reading_so_flatness_tests_none(results):
    # the board's normal in the base frame is vertical to a few degrees whatever the reading: W's tilt of
    # ≈ 7° from the optical axis, with the camera axis within ≈ 7° of the tool axis, bounds it by ≈ 15°
    tilts = [r.board_tilt_deg for r in results.values()]
    assert max(tilts) < 15.0
    np.testing.assert_allclose(tilts, tilts[0], rtol=0, atol=1e-9)  # the same for all: it discriminates nothing
