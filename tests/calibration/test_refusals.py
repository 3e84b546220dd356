"""Refusals are their own exception, and an input is validated once, at the boundary, with one tolerance.

* a method that declines a design or an input raises :class:`MethodRefused` (a ``ValueError``); the comparisons
  show only that as refused, and any other exception inside a method propagates;
* a pose off a rotation by |RᵀR − I| = 4e-6 (a controller's pose printed to 6 digits) is accepted at every public
  entry point, one off by 4e-4 refused at every one, each refusal naming the user's argument (never ``T[:3, :3]``);
* one ``ba_reprojection`` solve makes the observability report once.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from handeye.calibration import consistency, estimators, fits, methods, observability, solvers
from handeye.calibration.opencv_compat import calibrate_hand_eye
from handeye.core import validation
from handeye.core.transforms import invert_transforms
from handeye.core.validation import POSE_ATOL, DegenerateMotionError, MethodRefused, orthonormality_error
from handeye.experiments import compare, designs, study
from handeye.realdata import calibrate
from handeye.realdata.pipeline import fitting
from handeye.world.camera import project_points
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def rotations():
    return designs.rotation_design(paper_scene(distortion=True), 6)


@pytest.fixture(scope="module")
def translations():
    return designs.translation_design(paper_scene(distortion=True), 3)


def _corners(design):
    return [project_points(design.camera, W, design.board.corners) for W in design.Ts_target2cam]


def _views(design):
    return [calibrate.View(image=f"{k}.png", used=True, image_points=c, object_points=design.board.corners, T_target2cam=W)
            for k, (c, W) in enumerate(zip(_corners(design), design.Ts_target2cam))]


def _off_rotation(Ts, err):
    """`Ts` with every rotation block scaled by (1 + err / 2): max |RᵀR − I| ≈ err, det − 1 ≈ 1.5·err."""
    out = np.array(Ts, copy=True)
    out[:, :3, :3] *= 1.0 + err / 2
    return out


def test_a_refusal_is_a_value_error_and_a_degenerate_motion_is_a_refusal():
    assert issubclass(MethodRefused, ValueError)  # callers catching ValueError keep working
    assert issubclass(DegenerateMotionError, MethodRefused)  # the data cannot determine X: a refusal by design


def test_the_solvers_refusal_of_pure_translations_is_a_method_refused(translations):
    with pytest.raises(MethodRefused, match="park: the poses cannot determine X"):
        solvers.calibrate_opencv(Ts_gripper2base=translations.Ts_gripper2base, Ts_target2cam=translations.Ts_target2cam, method="park")


def test_the_papers_method_without_the_touch_is_a_method_refused(translations):
    with pytest.raises(MethodRefused, match="`p_base_touched`: the method 'paper' needs the touched board origin"):
        methods.estimate_x("paper", Ts_gripper2base=translations.Ts_gripper2base, Ts_target2cam=translations.Ts_target2cam)


def test_an_unknown_method_is_a_defect_of_the_call_not_a_refusal(translations):
    with pytest.raises(ValueError, match="`method`: expected one of") as info:
        methods.estimate_x("svd", Ts_gripper2base=translations.Ts_gripper2base, Ts_target2cam=translations.Ts_target2cam)
    assert not isinstance(info.value, MethodRefused)


# ---- the comparisons show a refusal as refused, and let a defect through ----

def _raises(exc):
    def method(*args, **kwargs):
        raise exc
    return method


@pytest.mark.parametrize("defect", [ValueError("a bug inside the method"), ZeroDivisionError("division by zero"), IndexError("index 3")])
def test_evaluate_lets_a_defect_inside_a_method_through(rotations, monkeypatch, defect):
    monkeypatch.setattr(fitting, "fit_method", _raises(defect))
    with pytest.raises(type(defect), match=str(defect)):
        calibrate.evaluate("park", setup="eye_in_hand", Ts_gripper2base=rotations.Ts_gripper2base, views=_views(rotations),
                           camera=rotations.camera)


def test_evaluate_shows_a_real_refusal_as_refused(translations):
    # the paper's protocol on pure translations without the touch: refused, with the reason, not raised
    out = calibrate.evaluate("paper", setup="eye_in_hand", Ts_gripper2base=translations.Ts_gripper2base, views=_views(translations),
                             camera=translations.camera)
    assert out.refused is not None and "touched board origin" in out.refused
    out = calibrate.evaluate("park", setup="eye_in_hand", Ts_gripper2base=translations.Ts_gripper2base, views=_views(translations),
                             camera=translations.camera)
    assert out.refused.startswith("park: the poses cannot determine X")


def test_evaluate_counts_a_refused_refit_as_missing_and_raises_on_a_defective_one(rotations, monkeypatch):
    real = fitting.fit_method
    calls = []

    def refit_refused(name, problem, start=None):
        calls.append(problem.n_views)
        if len(calls) == 2:  # the first held-out refit
            raise DegenerateMotionError("refused on this subset")
        return real(name, problem, start)

    monkeypatch.setattr(fitting, "fit_method", refit_refused)
    out = calibrate.evaluate("park", setup="eye_in_hand", Ts_gripper2base=rotations.Ts_gripper2base, views=_views(rotations),
                             camera=rotations.camera)
    assert out.refused is None and np.isnan(out.holdout_per_view_px[0]) and np.isfinite(out.holdout_per_view_px[1:]).all()

    calls.clear()

    def refit_defective(name, problem, start=None):
        calls.append(1)
        if len(calls) == 2:
            raise ValueError("a bug in a refit")
        return real(name, problem, start)

    monkeypatch.setattr(fitting, "fit_method", refit_defective)
    with pytest.raises(ValueError, match="a bug in a refit"):
        calibrate.evaluate("park", setup="eye_in_hand", Ts_gripper2base=rotations.Ts_gripper2base, views=_views(rotations),
                           camera=rotations.camera)


@pytest.mark.parametrize("defect", [ValueError("a bug inside the method"), ZeroDivisionError("division by zero")])
def test_the_monte_carlo_lets_a_defect_through_and_counts_a_refusal_as_a_failure(rotations, monkeypatch, defect):
    m = SimpleNamespace(Ts_target2cam=rotations.Ts_target2cam)
    points = np.zeros((1, 3))
    monkeypatch.setattr(study, "run_method", _raises(MethodRefused("declined")))
    assert np.isnan(study._errors("park", rotations, m, points)).all()
    monkeypatch.setattr(study, "run_method", _raises(defect))
    with pytest.raises(type(defect)):
        study._errors("park", rotations, m, points)

    monkeypatch.setattr(compare, "random_measurements", lambda design, noise, rng, intrinsics: m)
    args = ([rotations], {rotations.name: ["park"]}, None, np.random.SeedSequence(0), "fixed")
    monkeypatch.setattr(compare, "run_method", _raises(MethodRefused("declined")))
    rot, trans, _ = compare._trial(args)[(rotations.name, "park")]
    assert np.isnan(rot) and np.isnan(trans)
    monkeypatch.setattr(compare, "run_method", _raises(defect))
    with pytest.raises(type(defect)):
        compare._trial(args)


# ---- one tolerance, checked once, at the boundary ----

def _entry_points(design, translations, err):
    """Every public entry point that takes the robot poses, called with poses `err` off a rotation (|RᵀR − I|).

    The eye-to-hand calls get the design's poses inverted: read as eye-to-hand (``T_gripper2base`` of a
    gripper carrying the board), their carriers are the design's poses again — consistent data for that setup too.
    """
    Gs = _off_rotation(design.Ts_gripper2base, err)
    Ge = _off_rotation(invert_transforms(design.Ts_gripper2base), err)
    Ts_translations = _off_rotation(translations.Ts_gripper2base, err)
    W, corners, cam, board = design.Ts_target2cam, _corners(design), design.camera, design.board
    X0 = design.T_gripper2cam
    B0 = design.T_target2base
    tw = translations.Ts_target2cam
    touch = translations.T_target2base[:3, 3]
    return {
        "observability_report": lambda: observability.observability_report(Ts_gripper2base=Gs),
        "check_pose_pairs": lambda: solvers.check_pose_pairs(Gs, W),
        "calibrate_opencv eye-in-hand": lambda: solvers.calibrate_opencv(Ts_gripper2base=Gs, Ts_target2cam=W, method="park", diagnose=False),
        "calibrate_opencv eye-to-hand": lambda: solvers.calibrate_opencv(Ts_gripper2base=Ge, Ts_target2cam=W, method="park",
                                                                        setup="eye_to_hand", diagnose=False),
        "calibrate_hand_eye": lambda: calibrate_hand_eye(list(Gs[:, :3, :3]), list(Gs[:, :3, 3]), list(W[:, :3, :3]), list(W[:, :3, 3]),
                                                         "park", strict=False),
        "estimate_x park": lambda: methods.estimate_x("park", Ts_gripper2base=Gs, Ts_target2cam=W, diagnose=False),
        "estimate_x ba_reprojection": lambda: methods.estimate_x("ba_reprojection", Ts_gripper2base=Gs, Ts_target2cam=W, corners=corners,
                                                                 board=board, camera=cam),
        "ba_reprojection_points": lambda: estimators.ba_reprojection_points(
            image_points=corners, object_points=[board.corners] * len(corners), camera=cam, Ts_gripper2base=Gs,
            T_gripper2cam_init=X0, T_target2base_init=B0),
        "estimate_x procrustes": lambda: methods.estimate_x("procrustes", Ts_gripper2base=Ts_translations, Ts_target2cam=tw,
                                                            p_base_touched=touch),
        "estimate_x paper": lambda: methods.estimate_x("paper", Ts_gripper2base=Ts_translations, Ts_target2cam=tw, p_base_touched=touch),
        "calibrate.solve ba_reprojection eye-in-hand": lambda: calibrate.solve("ba_reprojection", setup="eye_in_hand", Ts_gripper2base=Gs,
                                                                               views=_views(design), camera=cam),
        "calibrate.solve ba_reprojection eye-to-hand": lambda: calibrate.solve("ba_reprojection", setup="eye_to_hand", Ts_gripper2base=Ge,
                                                                               views=_views(design), camera=cam),
    }


def test_poses_a_little_off_a_rotation_are_accepted_at_every_entry_point(rotations, translations):
    err = 4e-6  # a pose printed to 6 digits; check_pose_pairs accepted it, and then the inversion refused it as `T[:3, :3]`
    assert 3e-6 < orthonormality_error(_off_rotation(rotations.Ts_gripper2base, err)[1, :3, :3]) < POSE_ATOL
    for name, call in _entry_points(rotations, translations, err).items():
        call()  # accepted: no ValueError


def test_poses_too_far_off_a_rotation_are_refused_at_every_entry_point_naming_the_argument(rotations, translations):
    for name, call in _entry_points(rotations, translations, 4e-4).items():
        with pytest.raises(ValueError) as info:
            call()
        message = str(info.value)
        assert not isinstance(info.value, MethodRefused), f"{name}: a malformed input is not a refusal"
        expected = "`R_gripper2base[0]`" if name == "calibrate_hand_eye" else "`Ts_gripper2base[0][:3, :3]`"
        assert message.startswith(expected) and "RᵀR − I" in message, f"{name}: {message}"
        assert "`T[:3, :3]`" not in message and "`T`" not in message, f"{name}: {message}"


def test_one_ba_reprojection_solve_checks_the_poses_and_makes_the_observability_report_once(rotations, monkeypatch):
    calls = []
    real = observability.observability_report

    def spy(**kw):
        calls.append(1)
        return real(**kw)

    checked = []
    real_check = validation.check_transforms

    def check_spy(Ts, name, **kw):
        checked.append(name)
        return real_check(Ts, name, **kw)

    for module in (solvers, consistency, fits):  # fits: where every method of the registry looks its helpers up
        monkeypatch.setattr(module, "observability_report", spy)
    for module in (solvers, fits, estimators, observability):
        monkeypatch.setattr(module, "check_transforms", check_spy)
    methods.estimate_x("ba_reprojection", Ts_gripper2base=rotations.Ts_gripper2base, Ts_target2cam=rotations.Ts_target2cam,
                       corners=_corners(rotations), board=rotations.board, camera=rotations.camera)
    assert len(calls) == 1
    assert checked == ["Ts_gripper2base", "Ts_target2cam"]  # each list validated once, at the boundary
    for setup, G in (("eye_in_hand", rotations.Ts_gripper2base), ("eye_to_hand", invert_transforms(rotations.Ts_gripper2base))):
        calls.clear()
        calibrate.solve("ba_reprojection", setup=setup, Ts_gripper2base=G, views=_views(rotations), camera=rotations.camera)
        assert len(calls) == 1, setup
