"""The real-data pipeline on simulated data sets with ground truth, and on the committed real data set."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import handeye as he
from handeye.output.cli import main
from handeye.realdata import calibrate
from handeye.realdata.dataset import load_dataset
from handeye.realdata.formats import dataset_from_ros_industrial
from handeye.realdata.simulated import read_truth, write_simulated_dataset

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "datasets" / "ros-industrial-test_set_10x10"


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    return write_simulated_dataset(tmp_path_factory.mktemp("sim") / "eih", rng=np.random.default_rng(11), n_views=6)


@pytest.fixture(scope="module")
def result(simulated):
    return calibrate.calibrate_dataset(load_dataset(simulated), rng=np.random.default_rng(0), bootstrap=20)


def test_every_step_against_the_truth(simulated, result):
    truth = read_truth(simulated)
    assert all(v.used for v in result.views) and result.intrinsics_source == "given"
    assert max(v.reprojection_px for v in result.views) < 0.5
    e = he.x_error(estimate=result.best.T_cam2mount, truth=truth["T_cam2gripper"])
    assert np.degrees(np.linalg.norm(e[:3])) < 0.1 and np.linalg.norm(e[3:]) < 1.0
    ran = [m for m in result.methods if m.refused is None]
    assert {"park", "tsai", calibrate.ROBUST_BA} <= {m.name for m in ran}
    for m in ran:  # consistent data: every good method puts the board in one place
        assert m.holdout_reprojection_px is not None
    assert result.conventions["declared_ok"] and result.conventions["best"] == "declared"
    assert not any("rotation-poor" in w for w in result.warnings)  # every view turned


def test_the_reported_uncertainty_covers_the_error(simulated, result):
    """The reported 99.73 % interval holds the true error, axis by axis, and is the wider of the two k·σ per axis."""
    truth = read_truth(simulated)
    e = he.x_error(estimate=result.best.T_cam2mount, truth=truth["T_cam2gripper"])
    u, boot, iv = result.uncertainty, result.uncertainty["bootstrap"], result.uncertainty["interval_99_7"]
    assert np.all(np.abs(np.degrees(e[:3])) <= np.array(iv["rotation_deg"]))
    assert np.all(np.abs(e[3:]) <= np.array(iv["translation_mm"]))
    assert all(s > 0 for s in u["rotation_deg_1sigma"]) and u["source"].startswith("ba_full's posterior")
    for key, part in (("rotation_deg", "rotation_deg_1sigma"), ("translation_mm", "translation_mm_1sigma")):
        np.testing.assert_allclose(iv[key], np.maximum(u["k_sigma"] * np.array(u[part]), boot["k_sigma"] * np.array(boot[part])))
    # 6 views and 20 resamples: the bootstrap's σ has 1 / (1/5 + 1/19) = 3.96 degrees of freedom, so k is far above 3
    from scipy.stats import t

    assert boot["dof"] == pytest.approx(3.96, abs=0.01) and boot["k_sigma"] == pytest.approx(t.ppf(0.99865, 1 / (1 / 5 + 1 / 19)), rel=1e-9)
    assert boot["k_sigma"] > 6 and 3.0 < u["k_sigma"] < 3.05


def test_sigma_multiplier_is_students_t_quantile():
    assert calibrate.sigma_multiplier(1e9) == pytest.approx(3.0, abs=1e-3)  # a known σ: ±3σ is 99.73 %
    assert calibrate.sigma_multiplier(float("inf")) == pytest.approx(3.0, abs=1e-3)
    assert calibrate.sigma_multiplier(7) == pytest.approx(4.53, abs=0.01)
    assert calibrate.sigma_multiplier(5) > calibrate.sigma_multiplier(7) > calibrate.sigma_multiplier(100)
    assert calibrate.sigma_multiplier(calibrate.bootstrap_dof(8, 2)) > 100  # 2 resamples (ν = 0.875): a σ that says little
    with pytest.raises(ValueError, match=r"`dof`: expected a positive number of degrees of freedom \(inf for a known σ\), got 0"):
        calibrate.sigma_multiplier(0)


def test_bootstrap_dof_adds_the_views_and_the_resamples_scatter():
    assert calibrate.bootstrap_dof(8, 20) == pytest.approx(1 / (1 / 7 + 1 / 19))
    assert calibrate.bootstrap_dof(8, 10**9) == pytest.approx(7, rel=1e-6)  # infinitely many resamples: n − 1
    with pytest.raises(ValueError, match=r"expected at least 2 of each, got 1 and 20"):
        calibrate.bootstrap_dof(1, 20)


def test_interval_takes_the_wider_per_axis_and_skips_a_missing_sigma():
    model = calibrate.Sigma(np.array([0.01, 0.02, 0.03]), np.array([1.0, 1.0, 1.0]), "model", dof=100, k_sigma=3.0, fit_dof=100)
    boot = calibrate.Sigma(np.array([0.02, 0.005, 0.01]), np.array([0.1, 2.0, 0.5]), "bootstrap", dof=5.0, k_sigma=5.0)
    iv = calibrate.interval_from(model, boot)
    np.testing.assert_allclose(iv.rotation_deg, [0.1, 0.06, 0.09])
    np.testing.assert_allclose(iv.translation_mm, [3.0, 10.0, 3.0])
    assert iv.source == "the wider per axis of full model ±3.00σ and bootstrap ±5.00σ"
    missing = calibrate.Sigma(None, None, "x")
    np.testing.assert_allclose(calibrate.interval_from(missing, boot).rotation_deg, [0.1, 0.025, 0.05])
    np.testing.assert_allclose(calibrate.interval_from(None, boot).rotation_deg, [0.1, 0.025, 0.05])
    assert calibrate.interval_from(missing, missing).rotation_deg is None


def test_the_full_model_sigma_grows_with_an_excess_chi2(result):
    """Scaled by χ²/dof when the residuals exceed the model (Birge ratio), untouched when they do not."""
    fit = next(m for m in result.methods if m.name == "ba_full").fit
    base = calibrate.uncertainty_from_full_model(fit, dof=int(fit.chi2 * 2))  # χ²/dof = 0.5: no scaling
    four = calibrate.uncertainty_from_full_model(fit, dof=max(1, int(round(fit.chi2 / 4))))  # χ²/dof ≈ 4: σ doubles
    ratio = fit.chi2 / max(1, int(round(fit.chi2 / 4)))
    np.testing.assert_allclose(four.rotation_deg, np.sqrt(ratio) * base.rotation_deg, rtol=1e-9)
    assert "no scaling" in base.source and f"scaled by χ²/dof = {ratio:.2f}" in four.source
    # a fit that fails its χ² test: the scale rests on the views, and k on their degrees of freedom
    failing = calibrate.uncertainty_from_full_model(fit, dof=max(1, int(round(fit.chi2 / 4))), n_views=6)
    assert failing.dof == 5 and failing.k_sigma == pytest.approx(calibrate.sigma_multiplier(5))
    assert "fails its χ² test, so the scale rests on the 6 views (5 degrees of freedom)" in failing.source
    passing = calibrate.uncertainty_from_full_model(fit, dof=int(fit.chi2 * 2), n_views=6)
    assert passing.dof == passing.fit_dof == int(fit.chi2 * 2)
    with pytest.raises(ValueError, match=r"`dof`: expected the fit's degrees of freedom, a positive integer \(full_fit_dof\), got 0"):
        calibrate.uncertainty_from_full_model(fit, dof=0)


def test_a_single_method_still_gets_the_full_model_sigma(simulated):
    one = calibrate.calibrate_dataset(load_dataset(simulated), method="tsai", rng=np.random.default_rng(0), bootstrap=5)
    assert [m.name for m in one.methods] == ["tsai"]
    assert one.uncertainty["rotation_deg_1sigma"] is not None and one.uncertainty["source"].startswith("ba_full's posterior")
    assert "tsai" in one.uncertainty["bootstrap"]["source"]


def test_the_json_has_the_documented_fields(result):
    d = result.to_dict()
    assert {"setup", "recommended", "T_cam2gripper", "T_gripper2cam", "quaternion_xyzw", "translation_m", "uncertainty", "methods",
            "views", "intrinsics", "observability", "warnings"} <= set(d)
    assert {"rotation_deg_1sigma", "translation_mm_1sigma", "source", "bootstrap", "interval_99_7"} <= set(d["uncertainty"])
    assert {"rotation_deg", "translation_mm", "probability", "source"} <= set(d["uncertainty"]["interval_99_7"])
    for m in d["methods"]:
        assert {"name", "T_cam2gripper", "holdout_reprojection_px", "holdout_translation_mm", "holdout_rotation_deg",
                "consistency_translation_mm", "consistency_rotation_deg", "refused"} <= set(m)
    np.testing.assert_allclose(np.array(d["T_cam2gripper"]) @ np.array(d["T_gripper2cam"]), np.eye(4), atol=1e-3)  # 6 decimals, |t| ~ 100 mm
    json.dumps(d)  # serialisable


@pytest.mark.parametrize(("edit", "reading"), [
    (('unit = "m"', 'unit = "mm"'), "other unit (unit = 'm')"),
    (('frame = "gripper2base"', 'frame = "base2gripper"'), "inverted (frame = 'gripper2base')"),
])
def test_a_convention_mix_up_is_caught_and_named(simulated, tmp_path, edit, reading, capsys):
    bad = tmp_path / "bad"
    shutil.copytree(simulated, bad)
    toml = (bad / "dataset.toml").read_text()
    assert edit[0] in toml
    (bad / "dataset.toml").write_text(toml.replace(*edit))
    with pytest.raises(calibrate.ConventionError, match=r"fit far better read as " + reading.replace("(", r"\(").replace(")", r"\)")):
        calibrate.calibrate_dataset(load_dataset(bad), rng=np.random.default_rng(0), bootstrap=5)
    # the command stops with status 2 and writes nothing
    assert main(["calibrate", str(bad), "--json", str(tmp_path / "out.json")]) == 2
    assert not (tmp_path / "out.json").exists()
    assert "fit far better read as" in capsys.readouterr().err


def test_simulate_save_dataset_then_calibrate(tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["simulate", "--save-dataset", str(out), "--views", "6", "--target", "charuco", "--pose-format", "xyz_quat_wxyz",
                 "--unit", "mm", "--seed", "3"]) == 0
    assert (out / "truth.json").is_file() and "calibrate it with" in capsys.readouterr().out
    assert main(["calibrate", str(out), "--bootstrap", "5", "--json", str(tmp_path / "cal.json"), "--plots", str(tmp_path / "plots")]) == 0
    d = json.loads((tmp_path / "cal.json").read_text())
    e = he.x_error(estimate=np.array(d["T_cam2gripper"]), truth=read_truth(out)["T_cam2gripper"])
    assert np.degrees(np.linalg.norm(e[:3])) < 0.2 and np.linalg.norm(e[3:]) < 2.0
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["calibration_consistency.png", "calibration_frames.png",
                                                                      "calibration_residuals.png"]


def test_a_view_without_the_target_is_skipped_with_its_reason(simulated, tmp_path):
    folder = tmp_path / "blank"
    shutil.copytree(simulated, folder)
    first = sorted((folder / "images").iterdir())[0]
    from handeye.vision import opencv

    opencv.write_image(first, np.full((480, 752), 128, dtype=np.uint8))
    res = calibrate.calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0), bootstrap=5)
    skipped = [v for v in res.views if not v.used]
    assert len(skipped) == 1 and "contrast" in skipped[0].reason


@pytest.mark.parametrize("keep", [200, 0])  # a truncated PNG (its header survives, the pixels do not), an empty file
def test_a_corrupt_image_is_a_skipped_view_with_its_reason(simulated, tmp_path, keep):
    folder = tmp_path / "corrupt"
    shutil.copytree(simulated, folder)
    images = sorted((folder / "images").iterdir())
    images[1].write_bytes(images[1].read_bytes()[:keep])
    res = calibrate.calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0), bootstrap=5)
    skipped = [v for v in res.views if not v.used]
    assert [v.image for v in skipped] == [f"images/{images[1].name}"]
    assert skipped[0].reason.startswith(f"unreadable image ({keep} bytes): OpenCV cannot decode it")
    assert sum(v.used for v in res.views) == len(images) - 1 and res.best.T_cam2mount is not None
    assert f"images/{images[1].name}" in calibrate.format_result(res)  # the console names it, with its reason


def test_fewer_than_three_usable_views_is_an_error(simulated, tmp_path):
    folder = tmp_path / "few"
    shutil.copytree(simulated, folder)
    from handeye.vision import opencv

    for image in sorted((folder / "images").iterdir())[:4]:
        opencv.write_image(image, np.full((480, 752), 128, dtype=np.uint8))
    with pytest.raises(he.DegenerateMotionError, match="expected the target in at least 3 images, found it in 2 of 6"):
        calibrate.calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0))


@pytest.mark.slow
def test_the_real_data_set_end_to_end(tmp_path):
    """ROS-Industrial's 15 real views: every view found, ba_full recommended by held-out board-pose error, mix-ups caught."""
    folder = dataset_from_ros_industrial(REAL / "cal_data.yaml", target={"type": "circles", "grid": [10, 10], "spacing_mm": 25.4},
                                         out_dir=tmp_path / "rosi", camera={"fx": 550.0, "fy": 550.0, "cx": 320.0, "cy": 240.0})
    # the committed dataset.toml is what the converter writes (same target, camera and poses)
    committed, converted = load_dataset(REAL), load_dataset(folder)
    np.testing.assert_allclose(committed.Ts_gripper2base, converted.Ts_gripper2base, atol=1e-9)
    assert committed.target == converted.target
    res = calibrate.calibrate_dataset(committed, rng=np.random.default_rng(0), bootstrap=10)
    assert all(v.used for v in res.views)
    assert res.recommended == calibrate.FULL_BA
    best = res.best
    others = [m for m in res.methods if m.refused is None and m.name != best.name]
    assert best.holdout_translation_mm < min(m.holdout_translation_mm for m in others)
    # and the tightest board-in-base spread, the other measure that needs no truth; by held-out pixels the robust BA is ahead
    assert best.consistency_translation_mm < min(m.consistency_translation_mm for m in others)
    assert calibrate.recommend(res.methods, criterion="reprojection_px")[0] == calibrate.ROBUST_BA
    # the board-in-base scatter of a good calibration of this rig: ~1–2 cm and ~2° with nominal intrinsics
    assert best.consistency_translation_mm < 25 and best.consistency_rotation_deg < 4
    # two clusters of five views that only translate: the diagnostics say rotation-poor
    assert any("rotation-poor design" in w and "10 of them share" in w for w in res.warnings)


def test_orientation_clusters_group_pure_translations():
    T = np.stack([np.eye(4)] * 3 + [he.transform_from(R=he.matrix_from_rotvec([0, 0, 0.5]), t=[0, 0, 0])])
    T[1, :3, 3] = [10.0, 0, 0]
    assert calibrate.orientation_clusters(T) == [[0, 1, 2], [3]]
    poor = calibrate.rotation_richness_warning(T, list("abcd"))
    assert poor.code == "rotation-poor" and "rotation-poor design: the 4 views take 2 distinct orientations" in poor.message
    assert poor.numbers["orientations"] == 2 and poor.numbers["shared"] == 3


def test_the_touch_error_enters_the_papers_bootstrap_only_when_declared(tmp_path):
    path = write_simulated_dataset(tmp_path / "trans", rng=np.random.default_rng(4), design="translations", n_views=6)
    ds = load_dataset(path)
    assert ds.touch_sigma_mm == read_truth(path)["noise"]["touch_sigma_mm"]  # the simulator declares the error it drew
    declared = calibrate.calibrate_dataset(ds, method="procrustes", rng=np.random.default_rng(1), bootstrap=20)
    assert f"the touched origin redrawn with its declared σ = {ds.touch_sigma_mm:g} mm per axis" in declared.uncertainty["bootstrap"]["source"]
    text = (path / "dataset.toml").read_text(encoding="utf-8")
    (path / "dataset.toml").write_text("\n".join(line for line in text.splitlines() if not line.startswith("sigma_mm")) + "\n",
                                       encoding="utf-8")
    fixed = calibrate.calibrate_dataset(load_dataset(path), method="procrustes", rng=np.random.default_rng(1), bootstrap=20)
    assert "the touched origin kept fixed (no [touch] sigma_mm declared)" in fixed.uncertainty["bootstrap"]["source"]
    assert any(w.startswith("uncertainty: procrustes takes X's translation from the touched origin") for w in fixed.warnings)


def test_detection_on_two_threads_gives_what_one_gives():
    ds = load_dataset(REAL)
    one, two = calibrate.detect_views(ds, ds.target, threads=1), calibrate.detect_views(ds, ds.target, threads=2)
    assert [v.image for v in one] == [v.image for v in two] and all(v.used for v in two)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a.image_points, b.image_points)
        np.testing.assert_array_equal(a.object_points, b.object_points)


def test_recommend_breaks_a_near_tie_by_the_listed_order_and_says_so():
    from handeye.realdata.calibrate import TIE_FRACTION, MethodResult, recommend

    a = MethodResult(name="shah", holdout_reprojection_px=1.0000007)
    b = MethodResult(name="ba_full", holdout_reprojection_px=1.0)
    c = MethodResult(name="park", holdout_reprojection_px=1.5)
    name, why = recommend([a, b, c], criterion="reprojection_px")
    assert name == "shah" and "tied within 0.1% with ba_full" in why
    # beyond the tie fraction the lower one wins, with the runner-up named
    b_far = MethodResult(name="ba_full", holdout_reprojection_px=1.0000007 / (1 + 3 * TIE_FRACTION))
    name, why = recommend([a, b_far, c], criterion="reprojection_px")
    assert name == "ba_full" and "next shah" in why


def test_recommend_ranks_by_the_held_out_board_pose_error_by_default():
    from handeye.realdata.calibrate import MethodResult, recommend

    reproj = MethodResult(name="ba_reprojection", holdout_reprojection_px=0.20, holdout_translation_mm=0.40)
    full = MethodResult(name="ba_full", holdout_reprojection_px=0.22, holdout_translation_mm=0.18)
    assert recommend([reproj, full]) == ("ba_full", "ba_full: lowest held-out board-pose error (0.18 mm RMS over the left-out views; "
                                                    "next ba_reprojection 0.40 mm)")
    assert recommend([reproj, full], criterion="reprojection_px")[0] == "ba_reprojection"
    with pytest.raises(ValueError, match=r"`criterion`: expected one of translation_mm, reprojection_px, got 'mm'"):
        recommend([reproj, full], criterion="mm")


def test_a_bad_criterion_is_named_before_any_work(simulated, monkeypatch):
    monkeypatch.setattr(calibrate, "measure_views", lambda *a, **k: pytest.fail("measured the views before checking `criterion`"))
    with pytest.raises(ValueError, match=r"`criterion`: expected one of translation_mm, reprojection_px, got 'translation'"):
        calibrate.calibrate_dataset(load_dataset(simulated), rng=np.random.default_rng(0), criterion="translation")


def test_the_command_offers_every_criterion():
    from handeye.output.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    rank = next(a for a in sub.choices["calibrate"]._actions if a.dest == "rank_by")
    assert tuple(rank.choices) == tuple(calibrate.CRITERIA) and rank.default == calibrate.DEFAULT_CRITERION


def test_a_method_asked_for_says_so_and_labels_whose_sigma_is_whose(simulated):
    one = calibrate.calibrate_dataset(load_dataset(simulated), method="tsai", rng=np.random.default_rng(0), bootstrap=5)
    assert one.why.startswith("tsai: asked for (--method); held-out board-pose error ")
    text = calibrate.format_result(one)
    assert "(full model, ba_full's answer) / " in text and "(bootstrap of tsai)" in text
    assert one.uncertainty["interval_99_7"]["source"].startswith("bootstrap ±")  # ba_full's σ does not describe tsai's answer


def test_too_few_resamples_are_named_before_any_work(simulated):
    with pytest.raises(ValueError, match=r"`bootstrap`: expected a whole number of resamples ≥ 2 \(a σ needs two\), got 1"):
        calibrate.calibrate_dataset(load_dataset(simulated), rng=np.random.default_rng(0), bootstrap=1)


def test_the_command_ranks_by_the_chosen_criterion(simulated, capsys):
    assert main(["calibrate", str(simulated), "--bootstrap", "3", "--rank-by", "reprojection_px"]) == 0
    assert "lowest held-out reprojection error" in capsys.readouterr().out
    assert main(["calibrate", str(simulated), "--bootstrap", "3"]) == 0
    assert "lowest held-out board-pose error" in capsys.readouterr().out


def test_a_bootstrap_far_above_the_model_is_reported():
    """The bootstrap σ of a 15-view, 100-resample fit (12.3 degrees of freedom) may exceed the model's by up to 1.65× by chance (99.9 %)."""
    sigma = lambda rot, trans, dof=None: calibrate.Sigma(np.array(rot), np.array(trans), "test", dof=dof)  # noqa: E731
    model = sigma([0.01, 0.01, 0.01], [0.1, 0.1, 0.1])
    nu = calibrate.bootstrap_dof(15, 100)
    near = sigma([0.015, 0.01, 0.01], [0.12, 0.1, 0.1], nu)
    far = sigma([0.01, 0.01, 0.01], [0.1, 0.5, 0.1], nu)
    assert calibrate.sigma_disagreement(model, near) is None
    warning = calibrate.sigma_disagreement(model, far)
    assert warning.message.startswith("uncertainty: the bootstrap's σ of ba_full is 5.0× its posterior σ (translation in y), more than the 1.65")
    assert warning.code == "sigma-disagreement" and warning.numbers["ratio"] == pytest.approx(5.0) and warning.numbers["dof"] == nu
    assert calibrate.sigma_disagreement(calibrate.Sigma(None, None, "none"), far) is None
    exact_z = sigma([0.01, 0.01, 0.0], [0.1, 0.1, 0.1])  # an axis held exactly
    assert "(translation in y)" in calibrate.sigma_disagreement(exact_z, far).message
