import json

import numpy as np
import pytest

from handeye.calibration.names import METHODS
from handeye.experiments import compare
from handeye.experiments.noise import NOMINAL, NoiseModel
from handeye.output.cli import main


@pytest.mark.slow
def test_bundle_adjustments_attain_the_pixel_only_cramer_rao_bound():
    res = compare.compare(trials=60, noise=NoiseModel(pixel_sigma_px=0.1), seed=3, workers=1, progress=False)
    row = {(r["name"], r["design"]): r for r in res["methods"]}
    for name, design in (("ba_translation", "translations"), ("ba_reprojection", "rotations")):
        r = row[(name, design)]
        # 60 trials: the RMS has ≈ ±9 % (1σ) sampling error; 0.75–1.35 is ±3σ around 1
        assert 0.75 < r["rotation_rms_deg"] / r["rotation_crb_deg"] < 1.35, name
    paper = row[("paper", "translations")]  # the paper's estimator ignores all but one point per image
    assert paper["rotation_rms_deg"] > 2 * paper["rotation_crb_deg"]


@pytest.mark.slow
def test_ba_full_attains_the_full_model_bound_where_the_others_do_not():
    res = compare.compare(trials=60, noise=NOMINAL, seed=5, workers=1, progress=False)
    row = {(r["name"], r["design"]): r for r in res["methods"]}
    for design in ("translations", "rotations"):
        r = row[("ba_full", design)]
        # 60 trials: ≈ ±9 % (1σ) sampling error of an RMS; 0.7–1.3 is ±3σ around 1
        assert 0.7 < r["rotation_rms_deg"] / r["rotation_full_bound_deg"] < 1.3, design
        assert 0.7 < r["translation_rms_mm"] / r["translation_full_bound_mm"] < 1.3, design
        assert r["rotation_crb_deg"] is None  # the pixel-only bound does not apply with arm errors
    ba = row[("ba_translation", "translations")]  # one shared board orientation absorbs the jitter
    assert ba["rotation_rms_deg"] > 2 * ba["rotation_full_bound_deg"]


def test_without_noise_every_method_that_runs_is_exact():
    res = compare.compare(trials=1, noise=NoiseModel(), seed=0, workers=1, progress=False)
    assert res["methods"]
    for r in res["methods"]:
        assert r["failures"] == 0, r["name"]
        assert r["rotation_rms_deg"] <= 1e-3 and r["translation_rms_mm"] <= 1e-2, (r["name"], r["design"])


def test_compare_json_schema(tmp_path, capsys):
    path = tmp_path / "cmp.json"
    assert main(["compare", "--trials", "4", "--workers", "1", "--quiet", "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    names = {m["name"] for m in data["methods"]} | {d["name"] for d in data["degenerate"]}
    assert names == set(METHODS)
    for m in data["methods"]:
        assert {"name", "design", "n_images", "rotation_rms_deg", "translation_rms_mm", "rotation_crb_deg", "translation_crb_mm",
                "rotation_full_bound_deg", "translation_full_bound_mm", "failures", "seconds", "rotation_deg", "translation_mm"} <= set(m)
        assert m["rotation_full_bound_deg"] > 0 and m["translation_full_bound_mm"] > 0  # the defaults have corner noise
        assert set(m["rotation_deg"]) == {"median", "median_ci", "rms", "rms_ci", "p95", "p95_ci", "n"}
    assert data["settings"]["intrinsics"] == "fixed"
    assert {(m["name"], m["design"]) for m in data["methods"]} >= {("ba_full", "translations"), ("ba_full", "rotations")}
    for d in data["degenerate"]:
        assert d["reason"] and d["design"] in compare.DESIGNS
    out = " ".join(capsys.readouterr().out.split())  # the notes wrap at 100 columns
    assert "cannot run" in out
    # grouped by reason: each reason printed once
    reasons = [" ".join(r.split()) for r, _ in compare.degenerate_by_reason(data)]
    assert all(out.count(r) == 1 for r in reasons)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"trials": 0}, r"`trials`: expected a whole number ≥ 1, got 0"),
    ({"trials": 2.5}, r"`trials`: expected a whole number ≥ 1, got 2.5"),
    ({"n_images": 2}, r"`n_images`: expected a whole number ≥ 3 \(two motions\), got 2"),
    ({"intrinsics": "per-trial"}, r"`intrinsics`: expected one of fixed, random, got 'per-trial'"),
])
def test_compare_bad_arguments(kwargs, match):
    args = {"trials": 2, "noise": NoiseModel(pixel_sigma_px=0.1), "seed": 0, "workers": 1, "progress": False, **kwargs}
    with pytest.raises(ValueError, match=match):
        compare.compare(**args)


def test_cli_rejects_negative_noise_with_a_message(capsys):
    assert main(["compare", "--trials", "2", "--pixel-noise", "-1", "--quiet"]) == 2
    assert "`--pixel-noise`: expected a standard deviation ≥ 0, got -1" in capsys.readouterr().err


def test_the_reader_table_has_both_bounds():
    res = compare.compare(trials=3, noise=NOMINAL, seed=1, workers=1, progress=False)
    rows = compare.summary_rows(res)
    full = [r for r in rows if r["method"] == "ba_full"]
    assert len(full) == 2
    for r in rows:
        assert r["rotation RMS / CRB [95% CI]"] == "—"  # arm errors: the pixel-only bound does not apply
        assert r["rotation RMS / full bound [95% CI]"] != "—" and r["translation RMS / full bound [95% CI]"] != "—"
    # regression: ba_full runs on both designs and each row holds its own design's trials
    by_design = {r["design"]: r for r in res["methods"] if r["name"] == "ba_full"}
    assert by_design["translations"]["rotation_rms_deg"] > 2 * by_design["rotations"]["rotation_rms_deg"]
    groups, header = compare.format_table(res).splitlines()[:2]
    assert groups.split() == ["rotation", "(deg)", "translation", "(mm)"]
    assert header.split()[2:] == ["RMS", "p95", "CRB", "full"] * 2 + ["fail"]
