"""The method registry: every method one entry, every command runs a registered one, and calibrate's adapter."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handeye.calibration import methods, names, registry
from handeye.calibration.fits import opencv_fit
from handeye.calibration.full_model import FullModelPriors, default_touches
from handeye.calibration.problem import Fit, Problem
from handeye.core.setups import EYE_IN_HAND, setup_named
from handeye.core.transforms import invert_transform, invert_transforms, rotvec_from_matrix
from handeye.core.validation import MethodRefused
from handeye.experiments import compare, designs, planning, planning_table, study
from handeye.experiments.noise import NOMINAL, random_measurements
from handeye.realdata import calibrate
from handeye.vision import opencv
from handeye.world.camera import Checkerboard, project_points
from handeye.world.scene import paper_scene

SCENE = paper_scene(distortion=True)


def _toy(name="toy_park", fit=None):
    """A toy method: OpenCV's Park under a new name (or any fit), a rotation-family method."""
    return registry.MethodSpec(name, fit or opencv_fit("park"), "rotation", needs_touch=False, needs_rotations=True, needs_points=False,
                               takes_start=False, unit_sensitive=False, refuses="what Park refuses")


def _raises(exc):
    def fit(problem, start=None):
        raise exc
    return fit


# ---------------------------------------------------------------- the entries

def test_every_method_of_names_is_registered_with_its_spec_in_the_order_of_names():
    assert registry.method_names()[:len(names.METHODS)] == names.METHODS  # compare's rows keep their order
    for name in names.METHODS:
        spec = registry.method_spec(name)
        assert isinstance(spec, registry.MethodSpec) and spec.name == name
    assert set(registry.method_names("translation")) == set(names.TRANSLATION_METHODS)
    assert set(registry.method_names("rotation")) == set(names.ROTATION_DESIGN_METHODS)
    assert set(registry.method_names("full")) == set(names.FULL_MODEL_METHODS)


def test_the_metadata_is_consistent():
    for name in registry.method_names():
        s = registry.method_spec(name)
        assert isinstance(s.refuses, str) and len(s.refuses.split()) >= 5, name  # a sentence: what it declines and why
        if s.family == "translation":
            assert s.needs_touch and not s.needs_rotations and not s.takes_start, name
        if s.family == "rotation":
            assert s.needs_rotations and not s.needs_touch, name
        if s.takes_start:  # the iterative methods reproject the points
            assert s.needs_points, name
    assert not [n for n in names.METHODS if registry.method_spec(n).unit_sensitive]  # OpenCV's solvers run in a unit of their own


def test_an_unknown_name_or_a_second_entry_of_a_name_is_refused():
    with pytest.raises(ValueError, match="`method`: expected one of paper, .*, li, got .svd."):
        registry.method_spec("svd")
    with pytest.raises(ValueError, match="already registered"):
        registry.register(_toy("park"))
    with pytest.raises(ValueError, match="`family`"):
        _toy().__class__("x", opencv_fit("park"), "other", needs_touch=False, needs_rotations=True, needs_points=False,
                         takes_start=False, unit_sensitive=False, refuses="—")


def test_a_temporary_entry_does_not_leak_even_on_an_error():
    with pytest.raises(RuntimeError, match="inside"):
        with registry.registered(_toy()):
            assert "toy_park" in registry.method_names()
            raise RuntimeError("inside")
    assert "toy_park" not in registry.method_names()


# ---------------------------------------------------------------- every command runs a registered method

@pytest.fixture(scope="module")
def rotations():
    return designs.rotation_design(SCENE, 4)


def test_a_registered_method_runs_in_estimate_x_and_run_method(rotations):
    m = random_measurements(rotations, NOMINAL, rng=np.random.default_rng(20261221))
    with registry.registered(_toy()):
        X = methods.estimate_x("toy_park", Ts_gripper2base=rotations.Ts_gripper2base, Ts_target2cam=m.Ts_target2cam, diagnose=False)
        assert np.array_equal(designs.run_method("toy_park", design=rotations, measurements=m), X)
        assert designs.supported_methods(rotations)["toy_park"] == (True, "")
    assert np.array_equal(X, methods.estimate_x("park", Ts_gripper2base=rotations.Ts_gripper2base, Ts_target2cam=m.Ts_target2cam,
                                                diagnose=False))


def test_a_registered_method_runs_in_compare_on_the_same_draws_as_the_rest():
    with registry.registered(_toy()):
        result = compare.compare(trials=2, noise=NOMINAL, seed=3, workers=1, progress=False)
    rows = {(r["name"], r["design"]): r for r in result["methods"]}
    toy, park = rows[("toy_park", "rotations")], rows[("park", "rotations")]
    assert toy["rotation_deg"] == park["rotation_deg"] and toy["translation_mm"] == park["translation_mm"]  # common random numbers
    assert {"name": "toy_park", "design": "translations",
            "reason": next(d["reason"] for d in result["degenerate"] if d["name"] == "park" and d["design"] == "translations")
            } in result["degenerate"]


def test_a_refusal_shows_as_a_failure_and_a_defect_propagates_in_compare():
    with registry.registered(_toy("toy_refuses", _raises(MethodRefused("declines everything")))):
        result = compare.compare(trials=2, noise=NOMINAL, seed=3, workers=1, progress=False)
    row = next(r for r in result["methods"] if r["name"] == "toy_refuses" and r["design"] == "rotations")
    assert row["failures"] == 2
    with registry.registered(_toy("toy_defect", _raises(KeyError("a bug")))):
        with pytest.raises(KeyError, match="a bug"):
            compare.compare(trials=1, noise=NOMINAL, seed=3, workers=1, progress=False)


def test_a_registered_method_runs_in_the_studys_trials(monkeypatch):
    monkeypatch.setattr(study, "STUDY_METHODS", {**study.STUDY_METHODS, "toy_park": "rotations"})
    with registry.registered(_toy()):
        rows = {r["method"]: r for r in study.run_cell(study.NOMINAL_CELL, trials=2, seed=0, scene=SCENE)}
    assert rows["toy_park"]["rotation_deg"] == rows["park"]["rotation_deg"] and rows["toy_park"]["failures"] == 0


def test_a_registered_method_runs_in_the_achievable_table(monkeypatch):
    monkeypatch.setattr(planning_table, "TABLE_METHODS", {k: v + ("toy_park",) for k, v in planning_table.TABLE_METHODS.items()})
    with registry.registered(_toy()):
        result = planning.achievable_table(noise_cells={"nominal": NOMINAL}, trials=2, workers=1)
    for row in result["cells"]["nominal"]["rows"]:
        if row["kind"] == "rotations":
            assert row["methods"]["toy_park"] == row["methods"]["park"]
        else:  # Park cannot run on translations, nor can its copy: said with the same reason
            assert row["not_applicable"]["toy_park"] == row["not_applicable"]["park"]


# ---------------------------------------------------------------- the length unit

def _scaled(T, k):
    T = np.array(T, dtype=float, copy=True)
    T[..., :3, 3] *= k
    return T


def _problem(d, m, k):
    """The trial's problem with every length × k: poses, board, touch and the priors' mm."""
    b = d.board
    pri = FullModelPriors.from_noise(m.noise, camera=m.camera, n_touches=default_touches(d.Ts_gripper2base))
    pri = dataclasses.replace(pri, repeatability_sigma_mm=pri.repeatability_sigma_mm * k,
                              touch_sigma_mm=None if pri.touch_sigma_mm is None else pri.touch_sigma_mm * k)
    return Problem(setup=EYE_IN_HAND, Ts_gripper2base=_scaled(d.Ts_gripper2base, k), Ts_target2cam=_scaled(m.Ts_target2cam, k),
                   image_points=m.corners, board=Checkerboard(squares=b.squares, square_mm=b.square_mm * k, margin_mm=b.margin_mm * k),
                   camera=m.camera, p_base_touched=m.p_base_touched * k, priors=pri)


def _raw_daniilidis(problem, start=None):
    """OpenCV's Daniilidis on the translations as given (what every solver ran before its unit was its own)."""
    G, W = problem.Ts_gripper2base, problem.Ts_target2cam
    R, t = opencv.hand_eye_raw(G[:, :3, :3], G[:, :3, 3], W[:, :3, :3], W[:, :3, 3], "daniilidis")
    T_cam2gripper = np.eye(4)
    T_cam2gripper[:3, :3], T_cam2gripper[:3, 3] = R, t
    return Fit(T_cam2mount=T_cam2gripper, T_mount2cam=invert_transform(T_cam2gripper))


# Rounding moves a closed-form answer by ≤ 6e-15 rad and 2.3e-14 relative (measured, all of OpenCV's seven and the
# paper's estimators); raw OpenCV's Daniilidis by up to 2.8e-8 rad and 1.3e-7 relative (6.9e-8 on this trial).  The bundle adjustments stop
# at their tolerances: measured ≤ 7.3e-9 rad / 2.8e-8 relative (ba_translation, at its finite-difference
# Jacobian's √ε ≈ 1.5e-8), 5e-10 rad / 1.1e-9 (ba_reprojection, xtol 1e-10), 5e-13 / 2e-12 (ba_full): 1e-6 is
# their bound, 30 × the largest (see the registry's docstring).
CLOSED_FORM_RTOL, ITERATIVE_RTOL = 1e-9, 1e-6


def test_unit_sensitive_says_whether_the_answer_moves_when_every_length_is_scaled():
    """Every length × 1000: X's rotation (rad) and its translation / 1000 (relative) unchanged, but for a unit-sensitive method."""
    iterative = {"ba_translation", "ba_reprojection", "ba_full"}
    raw = registry.MethodSpec("raw_daniilidis", _raw_daniilidis, "rotation", needs_touch=False, needs_rotations=True,
                              needs_points=False, takes_start=False, unit_sensitive=True, refuses="what Daniilidis refuses",
                              supports=registry.method_spec("daniilidis").supports)
    moved = {}
    with registry.registered(raw):
        for d in (designs.rotation_design(SCENE, 5), designs.translation_design(SCENE, 5)):
            m = random_measurements(d, NOMINAL, rng=np.random.default_rng([0, 7]))
            for name in registry.method_names():
                spec = registry.method_spec(name)
                if not designs.supported_methods(d)[name][0]:
                    continue
                X, X_k = spec.fit(_problem(d, m, 1.0)).T_mount2cam, _scaled(spec.fit(_problem(d, m, 1000.0)).T_mount2cam, 1e-3)
                angle = np.linalg.norm(rotvec_from_matrix(X_k[:3, :3].T @ X[:3, :3]))
                moved[name] = max(angle, np.linalg.norm(X_k[:3, 3] - X[:3, 3]) / np.linalg.norm(X[:3, 3]))
    assert set(moved) == set(names.METHODS) | {"raw_daniilidis"}
    for name, x in moved.items():
        if name == "raw_daniilidis":
            assert x > 10 * CLOSED_FORM_RTOL, x  # the test tells a unit-sensitive method
        else:
            assert x < (ITERATIVE_RTOL if name in iterative else CLOSED_FORM_RTOL), (name, x)


# ---------------------------------------------------------------- calibrate's adapter

def _noisy_views(design, rng):
    corners = [project_points(design.camera, W, design.board.corners) + rng.normal(0.0, 0.1, (len(design.board.corners), 2))
               for W in design.Ts_target2cam]
    Ws = design.Ts_target2cam.copy()
    Ws[:, :3, 3] += rng.normal(0.0, 0.2, (len(Ws), 3))  # the PnP poses off the truth, so that every method has its own answer
    return [calibrate.View(image=f"{k}.png", used=True, image_points=c, object_points=design.board.corners, T_target2cam=W)
            for k, (c, W) in enumerate(zip(corners, Ws))]


def _problem_from_views(setup, Gs, views, camera, touch, priors):
    return Problem(setup=setup_named(setup), Ts_gripper2base=Gs, Ts_target2cam=np.stack([v.T_target2cam for v in views]),
                   image_points=[v.image_points for v in views], object_points=[v.object_points for v in views], camera=camera,
                   p_base_touched=touch, priors=priors, robust_scale_px=calibrate.ROBUST_SCALE_PX, view_names=tuple(v.image for v in views))


CASES = [("rotations", "eye_in_hand"), ("rotations", "eye_to_hand"), ("translations", "eye_in_hand")]


@pytest.mark.parametrize("kind, setup", CASES)
def test_fit_method_is_calibrates_solve_to_the_bit_in_both_setups(kind, setup):
    rng = np.random.default_rng(20261221)
    d = designs.rotation_design(SCENE, 5) if kind == "rotations" else designs.translation_design(SCENE, 4)
    views = _noisy_views(d, rng)
    # eye-to-hand: the design's poses read as T_gripper2base of a gripper holding the board have the design's poses as carriers
    Gs = d.Ts_gripper2base if setup == "eye_in_hand" else invert_transforms(d.Ts_gripper2base)
    touch = d.T_target2base[:3, 3] + rng.normal(0.0, 0.3, 3) if kind == "translations" else None
    priors = FullModelPriors(pixel_sigma_px=0.1, repeatability_sigma_mm=0.03, jitter_sigma_rad=1e-4,
                             touch_sigma_mm=0.5 if touch is not None else None)
    problem = _problem_from_views(setup, Gs, views, d.camera, touch, priors)
    kw = dict(setup=setup, Ts_gripper2base=Gs, views=views, camera=d.camera, p_touch_base_mm=touch, priors=priors)
    ran = 0
    for name in names.METHODS:
        try:
            T, board = calibrate.solve(name, **kw)
        except MethodRefused:
            with pytest.raises(MethodRefused):
                registry.fit_method(name, problem)
            continue
        fit = registry.fit_method(name, problem)
        assert np.array_equal(fit.T_cam2mount, T) and np.array_equal(fit.T_target2holder, board), name
        ran += 1
        if registry.method_spec(name).takes_start:  # the refit without a view, started from the all-views answer
            start = Fit(T_cam2mount=T, T_mount2cam=np.linalg.inv(T), T_target2holder=board)
            T1, board1 = calibrate.solve(name, **{**kw, "Ts_gripper2base": Gs[1:], "views": views[1:]}, init=(T, board))
            fit1 = registry.fit_method(name, problem.subset(range(1, len(views))), start)
            assert np.array_equal(fit1.T_cam2mount, T1) and np.array_equal(fit1.T_target2holder, board1), name
    assert ran >= (9 if kind == "rotations" else 5)
    *_, full = calibrate.solve_full_model(setup=setup, Ts_gripper2base=Gs, views=views, camera=d.camera, priors=priors, p_touch_base_mm=touch)
    assert np.array_equal(registry.fit_method("ba_full", problem).detail.Ts_gripper2base, full.Ts_gripper2base)


def test_a_registered_method_runs_in_calibrate(tmp_path):
    """calibrate on a data set: the toy runs after the built-ins, cross-validated like Park."""
    from handeye.realdata.dataset import load_dataset
    from handeye.realdata.simulated import write_simulated_dataset

    folder = write_simulated_dataset(tmp_path / "sim", rng=np.random.default_rng(5), n_views=5)
    with registry.registered(_toy()):
        res = calibrate.calibrate_dataset(load_dataset(folder), method="auto", rng=np.random.default_rng(0), bootstrap=3)
    by_name = {m.name: m for m in res.methods}
    assert list(by_name)[-1] == "toy_park"
    assert by_name["toy_park"].holdout_translation_mm == by_name["park"].holdout_translation_mm
    np.testing.assert_array_equal(by_name["toy_park"].T_cam2mount, by_name["park"].T_cam2mount)
    assert "toy_park" not in registry.method_names()
