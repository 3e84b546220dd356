"""The calibrate pipeline's records: warnings with stable codes, frozen results, rounding only in the report."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from handeye.calibration.full_model import FullModelPriors
from handeye.realdata import calibrate
from handeye.realdata.dataset import load_dataset
from handeye.realdata.pipeline import corrections, records, report

PIPELINE = Path(calibrate.__file__).parent / "pipeline"
REAL = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10"


@pytest.fixture(scope="module")
def real_result():
    return calibrate.calibrate_dataset(load_dataset(REAL), rng=np.random.default_rng(0), bootstrap=5)


def _warning_sites() -> list[tuple[str, str]]:
    """(module, code) of every ``WarningRecord("code", ...)`` written in the pipeline's modules."""
    sites = []
    for path in sorted(PIPELINE.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "WarningRecord":
                code = node.args[0]
                assert isinstance(code, ast.Constant), f"{path.name}:{node.lineno}: a warning's code is a literal, not computed"
                sites.append((path.name, code.value))
    return sites


def test_each_warning_code_is_made_in_one_place_and_listed():
    codes = [code for _, code in _warning_sites()]
    assert sorted(codes) == sorted(set(codes)), "a code made in two places: two warnings that scripts cannot tell apart"
    assert set(codes) == set(records.WARNING_CODES)  # every listed code is made, every code made is listed


def test_a_warning_with_an_unknown_code_is_refused():
    with pytest.raises(ValueError, match=r"`code`: expected one of intrinsics-coverage, .*, got 'typo'"):
        records.WarningRecord("typo", "a message")


def test_the_json_warnings_are_the_records_messages(real_result):
    recs = real_result.warning_records
    assert real_result.to_dict()["warnings"] == [w.message for w in recs] == real_result.warnings
    codes = [w.code for w in recs]
    # the real data set: nominal arm, rotation-poor, three held-out outliers, the priors misfit
    assert {"robot-priors-nominal", "rotation-poor", "holdout-outlier", "robot-priors-misfit", "full-fit-chi2"} <= set(codes)
    assert codes.count("holdout-outlier") == 3
    outliers = [w for w in recs if w.code == "holdout-outlier"]
    assert all(w.message == f"view {w.numbers['image']}: {v.holdout_flag}" for w in outliers
               for v in real_result.views if v.image == w.numbers["image"])


def test_the_results_are_frozen(real_result):
    rc, unc = real_result.robot_corrections, real_result.uncertainty
    for obj, name in ((real_result, "recommended"), (rc, "chi2"), (rc.views[0], "mahalanobis"), (unc, "model"), (unc.model, "source"),
                      (unc.bootstrap, "dof"), (unc.interval, "probability"), (real_result.warning_records[0], "message")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, None)
    measured = calibrate.measure_views(load_dataset(REAL))
    with pytest.raises(dataclasses.FrozenInstanceError):
        measured.camera = None


def _corrections(mahalanobis, *, norm_mm=0.1, flagged=True, abandoned=True):
    priors = FullModelPriors(pixel_sigma_px=0.3, repeatability_sigma_mm=0.028, jitter_sigma_rad=float(np.radians(0.005)))
    rows = tuple(corrections.ViewCorrection(image=f"{k}.png", position_mm=np.array([norm_mm, 0.0, 0.0]), rotation_rad=np.zeros(3),
                                            mahalanobis=d, flagged=flagged, source="the fit") for k, d in enumerate(mahalanobis))
    return corrections.RobotCorrections(priors=priors, dof=6, chi2=100.0, chi2_dof=50, chi2_limit=90.0, mahalanobis_limit=4.743,
                                        views=rows, abandoned=abandoned)


def test_the_median_is_taken_over_unrounded_distances():
    """2.3496 rounded to 3 decimals is 2.35, whose median prints as 2.4; the unrounded median prints as 2.3."""
    rc = _corrections([2.3496, 2.3496, 9.0, 1.0])
    _, warnings = corrections.correction_warnings(rc)
    (misfit,) = [w for w in warnings if w.code == "robot-priors-misfit"]
    assert misfit.numbers["median_mahalanobis"] == pytest.approx(2.3496, abs=1e-12)
    assert "(median Mahalanobis distance 2.3, limit 4.74)" in misfit.message
    assert rc.to_dict()["views"][0]["mahalanobis"] == 2.35  # the JSON rounds, once, on the way out


def test_the_console_rounds_the_unrounded_correction_once():
    """|δp| = 0.54154 mm: 0.542 to 3 decimals (rounding the JSON's 0.5415 again gave 0.541)."""
    rc = _corrections([59.4], norm_mm=0.5415374, abandoned=False)
    flags, warnings = corrections.correction_warnings(rc)
    assert flags["0.png"].startswith("ba_full moves this robot pose by 0.542 mm / 0.0000°, Mahalanobis distance 59.4")
    assert warnings[0].code == "robot-pose-flagged" and warnings[0].message == f"view 0.png: {flags['0.png']}"
    assert rc["views"][0]["position_norm_mm"] == 0.5415 and rc.views[0].position_norm_mm == pytest.approx(0.5415374)
    table = report._corrections_lines(rc)
    assert any(line.split()[:2] == ["0.png", "0.542"] for line in table), table


def test_the_results_read_by_the_jsons_keys_give_the_jsons_values(real_result):
    rc, unc = real_result.robot_corrections, real_result.uncertainty
    d = real_result.to_dict()
    assert rc["chi2"] == d["robot_corrections"]["chi2"] == round(rc.chi2, 2)
    assert rc["views"] == d["robot_corrections"]["views"] and rc["flagged"] == rc.flagged
    assert unc["bootstrap"]["dof"] == round(unc.bootstrap.dof, 2) and unc["interval_99_7"] == d["uncertainty"]["interval_99_7"]
    assert unc.get("no such key", "absent") == "absent"


def test_the_facade_keeps_every_name():
    missing = [name for name in calibrate.__all__ if not hasattr(calibrate, name)]
    assert missing == []
    warn: list[str] = []  # the notebooks' older call, with a list to extend
    ds = load_dataset(REAL)
    used = calibrate.measure_views(ds).used
    assert calibrate.full_model_priors(ds, used, warn) == calibrate.full_model_priors(ds, used)
    assert warn == [w.message for w in calibrate.prior_warnings(ds)] and warn[0].startswith("ba_full: no [robot]")
