"""ba_full through calibrate on simulated data sets with ground truth: the truth recovered, a corrupted robot pose
flagged, the [robot] priors read, warned about when absent and refused when malformed."""

import numpy as np
import pytest

import handeye as he
from handeye.core.transforms import invert_transform
from handeye.realdata import calibrate
from handeye.realdata.dataset import DatasetError, load_dataset
from handeye.realdata.simulated import DEFAULT_NOISE, read_truth, write_simulated_dataset

#: The simulator's arm as a data sheet would give it: RP = 3.6 σ (calibrate.RP_PER_SIGMA), jitter in degrees.
ROBOT = (f"\n[robot]\nrepeatability_mm = {DEFAULT_NOISE.repeatability_sigma_mm * calibrate.RP_PER_SIGMA!r}\n"
         f"jitter_deg = {DEFAULT_NOISE.jitter_sigma_deg!r}\n")
CASES = {"eye_in_hand-chessboard": dict(setup="eye_in_hand", target="chessboard"),
         "eye_to_hand-charuco": dict(setup="eye_to_hand", target="charuco", frame="base2gripper")}


def _write(folder, robot=None, **kwargs):
    """A simulated data set; `robot`: its [robot] table replaced by this text ("" = none), None = as written."""
    write_simulated_dataset(folder, rng=np.random.default_rng(20261213), n_views=8, **kwargs)
    if robot is not None:
        toml = (folder / "dataset.toml").read_text(encoding="utf-8")
        assert toml.count("\n[robot]\n") == 1 and toml.rstrip().endswith(f"jitter_deg = {DEFAULT_NOISE.jitter_sigma_deg!r}")  # the last table
        (folder / "dataset.toml").write_text(toml[:toml.index("\n[robot]\n")] + "\n" + robot, encoding="utf-8")
    return folder


def test_the_simulator_writes_its_arm_as_a_data_sheet_would(tmp_path):
    toml = _write(tmp_path / "sheet").joinpath("dataset.toml").read_text(encoding="utf-8")
    assert toml.endswith(ROBOT.lstrip("\n"))


@pytest.fixture(scope="module", params=list(CASES))
def fitted(request, tmp_path_factory):
    """(folder, data set, measurements, priors, warnings, ba_full's MethodResult) of one case."""
    folder = _write(tmp_path_factory.mktemp("full") / request.param, **CASES[request.param])
    ds = load_dataset(folder)
    m = calibrate.measure_views(ds)
    priors = calibrate.full_model_priors(ds, m.used)
    warn = [w.message for w in calibrate.prior_warnings(ds)]
    res = calibrate.evaluate(calibrate.FULL_BA, setup=ds.setup, Ts_gripper2base=m.Ts_gripper2base, views=m.used, camera=m.camera,
                             priors=priors)
    return folder, ds, m, priors, warn, res


def test_the_priors_come_from_the_robot_table_and_the_pnp_residuals(fitted):
    _, ds, m, priors, warn, _ = fitted
    assert priors.repeatability_sigma_mm == pytest.approx(DEFAULT_NOISE.repeatability_sigma_mm, rel=1e-12)
    assert priors.jitter_sigma_rad == pytest.approx(DEFAULT_NOISE.jitter_sigma_rad, rel=1e-12)
    assert not any("[robot]" in w for w in warn)
    # rendered images detected to a few hundredths of a pixel: the PnP residuals say so, and σ is below every view's RMS bound
    assert 0.0 < priors.pixel_sigma_px < max(v.reprojection_px for v in m.used)


def test_ba_full_recovers_the_truth(fitted):
    folder, ds, _, _, _, res = fitted
    assert res.refused is None, res.refused
    truth = read_truth(folder)
    key = "T_cam2gripper" if ds.setup == "eye_in_hand" else "T_cam2base"
    # the fit's posterior σ of X (the paper's X = T_mount2cam, camera frame): the error within 5σ per axis
    # (a Gaussian exceeds 5σ with probability 6e-7), plus 1e-3° / 0.01 mm for the rendering's own bias
    e = he.x_error(estimate=invert_transform(res.T_cam2mount), truth=invert_transform(truth[key]))
    sd = np.sqrt(np.diag(res.fit.x_covariance.cov))
    assert np.all(np.abs(e[:3]) <= 5 * sd[:3] + np.radians(1e-3)), (np.degrees(e[:3]), np.degrees(sd[:3]))
    assert np.all(np.abs(e[3:]) <= 5 * sd[3:] + 0.01), (e[3:], sd[3:])
    assert res.holdout_reprojection_px is not None and np.isfinite(res.holdout_reprojection_px)


def test_consistent_views_are_not_flagged(fitted):
    _, ds, m, priors, _, res = fitted
    rc = calibrate.robot_corrections(res.fit, setup=ds.setup, Ts_gripper2base=m.Ts_gripper2base, views=m.used, camera=m.camera,
                                     priors=priors)
    assert rc.dof == 6 and rc.flagged == [], rc.views
    assert len(rc.views) == len(m.used)


@pytest.mark.parametrize("case", list(CASES))
def test_a_robot_pose_off_by_5_mm_is_flagged(case, tmp_path):
    """View 3's recorded position moved 5 mm (3 mm on each axis of the file): its correction, and only its, is flagged."""
    folder = _write(tmp_path / case, **CASES[case])
    lines = (folder / "poses.csv").read_text(encoding="utf-8").splitlines()
    header, rows = lines[0], lines[1:]
    cells = rows[3].split(",")
    ds0 = load_dataset(folder)
    scale = 1e-3 if ds0.declared["unit"] == "m" else 1.0
    if ds0.declared["format"] == "matrix":
        for k in (3, 7, 11):  # the translation column of the row-major matrix
            cells[1 + k] = repr(float(float(cells[1 + k]) + 5.0 / np.sqrt(3) * scale))
    else:
        for k in (1, 2, 3):
            cells[k] = repr(float(float(cells[k]) + 5.0 / np.sqrt(3) * scale))
    rows[3] = ",".join(cells)
    (folder / "poses.csv").write_text("\n".join([header] + rows) + "\n", encoding="utf-8")
    res = calibrate.calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0), bootstrap=5, method=calibrate.FULL_BA)
    rc = res.robot_corrections
    assert rc.flagged == [res.views[3].image], rc.views
    # the flagged view's correction is the one its own image asks for: the 5 mm back, to the PnP pose's error along the
    # optical axis and the arm's simulated repeatability (a few 0.01 mm each at these distances; 0.25 mm leaves room)
    assert rc.views[3].source == "its own image" and abs(rc.views[3].position_norm_mm - 5.0) < 0.25
    assert max(r.mahalanobis for r in rc.views if not r.flagged) <= rc.mahalanobis_limit  # the others are clean again
    assert res.views[3].correction_flag and any(res.views[3].image in w and "Mahalanobis" in w for w in res.warnings)
    d = res.to_dict()
    assert d["robot_corrections"]["views"][3]["flagged"] and d["views"][3]["robot_correction_flag"]
    text = " ".join(calibrate.format_result(res).split())  # the report wraps at 100 columns
    assert "robot-pose corrections inferred by ba_full" in text and "1 of 8 views flagged" in text
    assert "whole fit: χ² = " in text


def test_missing_priors_warn_and_take_the_nominal_arm(tmp_path):
    folder = _write(tmp_path / "plain", robot="")
    ds = load_dataset(folder)
    assert ds.repeatability_mm is None and ds.jitter_deg is None
    m = calibrate.measure_views(ds)
    priors = calibrate.full_model_priors(ds, m.used)
    warn = [w.message for w in calibrate.prior_warnings(ds)]
    assert any("no [robot] repeatability_mm / jitter_deg" in w and "nominal arm" in w for w in warn)
    from handeye.experiments.noise import NOMINAL
    assert priors.repeatability_sigma_mm == NOMINAL.repeatability_sigma_mm and priors.jitter_sigma_rad == NOMINAL.jitter_sigma_rad


@pytest.mark.parametrize(("robot", "match"), [
    ("repeatability_mm = -0.1", r"\[robot\] key 'repeatability_mm': expected a non-negative number \(the ISO 9283 repeatability, mm\), got -0.1"),
    ("repeatability_mm = nan", r"\[robot\] key 'repeatability_mm': expected a finite number, got nan"),
    ('repeatability_mm = "0.1"', r"\[robot\] key 'repeatability_mm': expected a finite number, got '0.1' \(str\)"),
    ("jitter_deg = true", r"\[robot\] key 'jitter_deg': expected a finite number, got True \(bool\)"),
    ("jitter_deg = -0.01", r"\[robot\] key 'jitter_deg': expected a non-negative number \(1σ per axis, degrees\), got -0.01"),
    ("repeatability = 0.1", r"\[robot\] unknown key 'repeatability' \(did you mean 'repeatability_mm'\?\)"),
])
def test_bad_prior_values_name_the_key(tmp_path, robot, match):
    folder = _write(tmp_path / "bad", robot=f"\n[robot]\n{robot}\n")
    with pytest.raises(DatasetError, match=match):
        load_dataset(folder)


def test_priors_far_too_tight_fail_the_fits_chi_square(tmp_path):
    """A declared arm 300× better than the simulated one (RP 0.0003 mm): the prior holds every correction small (none
    flagged), and the residuals it leaves fail the fit's χ² test, which one warning reports."""
    folder = _write(tmp_path / "tight", robot="\n[robot]\nrepeatability_mm = 0.0003\njitter_deg = 0.00002\n")
    res = calibrate.calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0), bootstrap=5, method=calibrate.FULL_BA)
    rc = res.robot_corrections
    assert not rc.fit_ok and rc.chi2 > rc.chi2_limit
    assert sum("do not explain the data" in w for w in res.warnings) == 1


def test_consistent_priors_pass_the_fits_chi_square(fitted):
    _, ds, m, priors, _, res = fitted
    rc = calibrate.robot_corrections(res.fit, setup=ds.setup, Ts_gripper2base=m.Ts_gripper2base, views=m.used, camera=m.camera,
                                     priors=priors)
    assert rc.fit_ok, (rc.chi2, rc.chi2_limit)
    assert rc.chi2_dof == sum(2 * len(v.image_points) for v in m.used) - 12


@pytest.mark.slow
def test_on_the_real_data_set_ba_full_beats_opencv_and_its_corrections_indict_the_model():
    """ROS-Industrial's Kinect set under the nominal arm (its arm is not named): ba_full's held-out error is below every
    OpenCV solver's, every view needs a correction beyond the prior and the fit fails its χ² test (notebook 10)."""
    from pathlib import Path

    real = load_dataset(Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10")
    res = calibrate.calibrate_dataset(real, rng=np.random.default_rng(0), bootstrap=5)
    by_name = {m.name: m for m in res.methods}
    full = by_name[calibrate.FULL_BA]
    assert full.refused is None
    assert full.holdout_reprojection_px < min(by_name[n].holdout_reprojection_px for n in calibrate.SOLVERS)
    rc = res.robot_corrections
    assert any("no [robot]" in w for w in res.warnings)
    assert not rc.fit_ok and rc.abandoned and "abandoned" in res.to_dict()["robot_corrections"]["rule"] and len(rc.flagged) > len(rc.views) / 2
    assert sum("priors that do not fit these data" in w for w in res.warnings) == 1
