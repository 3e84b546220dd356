"""Helpers of handeye.experiments.compare that notebook 07 shows: raw solvers on orbits, the reader's table."""

import numpy as np
import pytest

from handeye.calibration.names import SOLVERS
from handeye.experiments import compare, designs
from handeye.experiments.noise import NoiseModel
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


def test_concentric_orbit_moves_andreff_and_li_along_their_lines_only(scene):
    rows = {r["solver"]: r for r in compare.orbit_centre_offsets(designs.concentric_orbit_design(scene, 3))}
    assert set(rows) == set(SOLVERS)
    for name in ("andreff", "li"):
        r = rows[name]
        assert r["raises"] is None
        assert r["rotation_error_deg"] < 1e-6, name  # R exact, t wrong
        assert r["translation_error_mm"] > 50.0, name
        np.testing.assert_allclose(abs(r["along_mm"]), r["translation_error_mm"], rtol=1e-9, atol=0)
        assert r["across_mm"] < 1e-6 * r["translation_error_mm"], name
    assert rows["andreff"]["line"] == "camera → centre" and rows["li"]["line"] == "flange → centre"
    for name in ("tsai", "park", "horaud", "daniilidis", "shah"):
        assert rows[name]["translation_error_mm"] < 1e-6 and rows[name]["rotation_error_deg"] < 1e-6, name


def test_default_rotation_design_leaves_every_raw_solver_exact(scene):
    for r in compare.orbit_centre_offsets(designs.rotation_design(scene, 3)):
        assert r["translation_error_mm"] < 1e-6 and r["rotation_error_deg"] < 1e-6, r["solver"]


def test_raw_monte_carlo_on_exact_data_reproduces_the_exact_answers(scene):
    d = designs.concentric_orbit_design(scene, 3)
    exact = {r["solver"]: r["translation_error_mm"] for r in compare.orbit_centre_offsets(d)}
    rows = {r["solver"]: r for r in compare.raw_solver_monte_carlo(d, NoiseModel(), trials=2, seed=1, workers=1)}
    for name in SOLVERS:
        assert rows[name]["failures"] == 0 and rows[name]["raises"] is None, name
        np.testing.assert_allclose(rows[name]["translation_rms_mm"], exact[name], rtol=1e-6, atol=1e-6)


def test_raw_monte_carlo_concentric_orbit_with_pixel_noise_breaks_andreff(scene):
    d = designs.concentric_orbit_design(scene, 3)
    rows = {r["solver"]: r for r in compare.raw_solver_monte_carlo(d, NoiseModel(pixel_sigma_px=0.1), trials=8, seed=20261213)}
    assert rows["andreff"]["failures"] == 8
    assert "determinant(R) is null" in rows["andreff"]["raises"]
    assert rows["andreff"]["translation_rms_mm"] is None
    assert rows["park"]["failures"] == 0 and rows["park"]["translation_rms_mm"] < 30.0
    # in the translations' median norm Li's normalisation fails on the orbit (164 of 200 trials at notebook 07's
    # 200; off by 1.19 m median where it runs; in mm it failed 29 of 200 and was off by ~1.2 m)
    assert rows["li"]["failures"] == 8 and "determinant(R) is null" in rows["li"]["raises"]


@pytest.mark.parametrize("trials", [0, 2.5, True])
def test_raw_monte_carlo_rejects_bad_trials(scene, trials):
    with pytest.raises(ValueError, match="`trials`"):
        compare.raw_solver_monte_carlo(designs.rotation_design(scene, 3), NoiseModel(), trials=trials, seed=0)


def test_summary_rows_divide_the_interval_by_the_bound_and_dash_a_missing_bound():
    full = {"rms": 0.2, "rms_ci": [0.1, 0.3]}
    result = {"methods": [
        {"name": "ba_translation", "design": "translations", "rotation_deg": full, "translation_mm": {"rms": 4.0, "rms_ci": None},
         "rotation_crb_deg": 0.2, "translation_crb_mm": None, "failures": 0},
        {"name": "andreff", "design": "rotations", "rotation_deg": {"rms": None, "rms_ci": None},
         "translation_mm": {"rms": None, "rms_ci": None}, "rotation_crb_deg": 0.1, "translation_crb_mm": 1.0, "failures": 3},
    ]}
    a, b = compare.summary_rows(result)
    assert a["method"] == "ba_translation" and a["design"] == "translations"
    assert a["rotation RMS (deg) [95% CI]"] == "0.200 [0.100, 0.300]"
    assert a["rotation RMS / CRB [95% CI]"] == "1.00 [0.50, 1.50]"
    assert a["translation RMS (mm) [95% CI]"] == "4.00"
    assert a["translation RMS / CRB [95% CI]"] == "—"
    assert b["rotation RMS (deg) [95% CI]"] == "—" and b["failures"] == 3
