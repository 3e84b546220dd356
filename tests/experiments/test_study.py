import json

import numpy as np
import pytest

from handeye.experiments import study
from handeye.experiments.noise import NOMINAL, NoiseModel, full_model_bound
from handeye.output.cli import main
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


def test_scene_at_distance_moves_the_board_along_the_line_of_sight_of_its_centre(scene):
    def board_at_A(sc):
        return sc.T_gripper2cam @ np.linalg.inv(sc.T_gripper2base_A) @ sc.T_target2base

    W0 = board_at_A(scene)
    c0 = W0[:3, :3] @ scene.board.centroid + W0[:3, 3]
    for distance in (800.0, 2000.0):
        W = board_at_A(study.scene_at_distance(scene, distance))
        assert W[2, 3] == pytest.approx(distance)  # the origin's depth, as the paper's W1 gives it
        np.testing.assert_allclose(W[:3, :3], W0[:3, :3], atol=1e-12)  # same orientation
        c = W[:3, :3] @ scene.board.centroid + W[:3, 3]
        np.testing.assert_allclose(c / np.linalg.norm(c), c0 / np.linalg.norm(c0), atol=1e-12)  # the centre stays on its ray
    np.testing.assert_allclose(board_at_A(study.scene_at_distance(scene, study.PAPER_BOARD_DISTANCE_MM)), W0, atol=1e-9)
    with pytest.raises(ValueError, match="`distance_mm`: expected a positive depth in mm, got -1"):
        study.scene_at_distance(scene, -1.0)


def test_every_board_distance_of_the_full_sweep_keeps_the_board_in_view(scene):
    """Regression: at 800 mm a corner left the image already at A (the board was moved along its corner's ray) and the point was skipped."""
    for distance in study.SWEEPS_FULL["board_distance_mm"]:
        designs = study.designs_for(scene, study.NOMINAL_CELL.with_factor("board_distance_mm", distance))
        designs["translations"].check_in_view()  # raises if a corner leaves the image
        assert study.moves_from_design(designs["translations"]) == [37.0, 55.0]  # the paper's moves, unchanged


def test_translation_moves_are_reversed_when_that_keeps_the_board_in_view(scene):
    sc = study.scene_at_distance(scene, 1000.0)
    with pytest.raises(study.BoardOutOfViewError):
        study.translation_design(sc, 3, move_mm=(92.5, 137.5)).check_in_view()  # the paper's signs lose the board
    d = study.translation_design_in_view(sc, 3, move_mm=(92.5, 137.5))
    d.check_in_view()
    assert study.moves_from_design(d) == [-92.5, -137.5]  # same lengths, other way
    with pytest.raises(study.BoardOutOfViewError, match="no sign of the moves .111 mm along a, 165 mm along a'. keeps the board in view"):
        study.translation_design_in_view(study.scene_at_distance(scene, 800.0), 3, move_mm=(111.0, 165.0))


def test_cells_of_runs_the_shared_nominal_cell_once():
    for preset, (sweeps, _) in study.PRESETS.items():
        cells = study.cells_of(preset)
        assert cells[-1] == study.REALISTIC_CELL and cells.count(study.NOMINAL_CELL) == 1
        nominal_levels = sum(study.NOMINAL_CELL.factor(f) in [float(v) for v in levels] for f, levels in sweeps.items())
        assert len(cells) == sum(map(len, sweeps.values())) - nominal_levels + 1 + 1  # + the nominal once, + realistic


def test_cell_rows_and_common_random_numbers(scene):
    a = study.run_cell(study.NOMINAL_CELL, trials=4, seed=1, scene=scene)
    b = study.run_cell(study.NOMINAL_CELL, trials=4, seed=1, scene=scene)
    assert [r["method"] for r in a] == list(study.STUDY_METHODS)
    assert a == b  # the same draws give the same numbers
    for r in a:
        lo, hi = r["rotation_deg"]["rms_ci"]
        assert lo <= r["rotation_deg"]["rms"] <= hi and r["failures"] == 0
        assert r["rotation_about_axis_rms_deg"] <= r["rotation_deg"]["rms"] + 1e-12


def test_headline_cell_adds_ba_full_against_the_full_model_bound(scene):
    rows, head = study.run_headline_cell(study.NOMINAL_CELL, trials=4, seed=1, scene=scene)
    assert rows == study.run_cell(study.NOMINAL_CELL, trials=4, seed=1, scene=scene)  # ba_full draws nothing: the other rows unchanged
    assert [(r["method"], r["design"]) for r in head] == [("ba_full", "translations"), ("ba_full", "rotations")]
    designs = study.designs_for(scene, study.NOMINAL_CELL)
    for r in head:
        assert (r["rotation_bound_deg"], r["translation_bound_mm"]) == full_model_bound(designs[r["design"]], NOMINAL)
        assert r["failures"] == 0 and r["rotation_deg"]["n"] == 4
        for q, bound, ratio in (("rotation_deg", "rotation_bound_deg", "rotation_rms_over_bound"),
                                ("translation_mm", "translation_bound_mm", "translation_rms_over_bound")):
            assert r[bound] > 0 and r[ratio]["value"] == pytest.approx(r[q]["rms"] / r[bound])
            lo, hi = r[ratio]["ci"]
            assert lo == pytest.approx(r[q]["rms_ci"][0] / r[bound]) and lo <= r[ratio]["value"] <= hi


def test_noise_free_cell_is_exact(scene):
    quiet = study.StudyCell(noise=NoiseModel())
    for r in study.run_cell(quiet, trials=2, seed=0, scene=scene):
        assert r["rotation_deg"]["rms"] < 1e-6 and r["translation_mm"]["rms"] < 1e-5, r["method"]


def test_a_factor_is_a_noise_field_or_a_design_setting():
    cell = study.NOMINAL_CELL.with_factor("jitter_sigma_rad", 1e-4)
    assert cell.noise.jitter_sigma_rad == 1e-4 and cell.factor("jitter_sigma_rad") == 1e-4
    assert study.NOMINAL_CELL.with_factor("n_images", 6.0).n_images == 6
    assert study.display_value("jitter_sigma_rad", np.radians(0.005)) == pytest.approx(0.005)
    with pytest.raises(ValueError, match="`factor`: expected one of .*n_images, got 'colour'"):
        study.NOMINAL_CELL.with_factor("colour", 1.0)


def test_table1_check_cannot_show_the_papers_rotation_entry(scene):
    t = study.table1_emulation(scene, study.REALISTIC, trials=10, seed=0)
    # with realistic noise the rotation block of AX − XB stays an order of magnitude below the printed 0.104
    assert t["check_max_rotation_entry"]["p95"] < t["paper_printed"]["max_rotation_entry"] / 3
    assert t["paper_printed"] == {"max_rotation_entry": 0.104, "max_translation_mm": 1.873}  # read from paper_data
    # the translation column is the camera motion's rotation noise acting over the board distance: per unit of the
    # rotation entry it is a lever arm of the order of the board's 1.25 m (sampled 5–95 %: 0.87–1.25 m over 40 trials)
    ratio = t["check_translation_per_rotation_entry_mm"]["median"]
    assert 0.7 * study.PAPER_BOARD_DISTANCE_MM < ratio < 1.05 * study.PAPER_BOARD_DISTANCE_MM
    assert t["fraction_rotation_at_least_printed"] == 0.0 and 0.0 <= t["fraction_translation_at_most_printed"] <= 1.0


def test_study_cli(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(study.PRESETS, "quick", ({"pixel_sigma_px": [0.1], "jitter_sigma_rad": [0.0]}, 3))
    path, saved = tmp_path / "study.json", tmp_path / "results.json"
    assert main(["study", "--quick", "--workers", "1", "--quiet", "--json", str(path), "--save-results", str(saved)]) == 0
    data = json.loads(path.read_text())
    assert {"sweeps", "realistic", "table1", "nominal", "provenance"} <= set(data)
    assert {r["method"] for r in data["sweeps"]} == set(study.STUDY_METHODS)
    assert data["cells_run"] == 3  # pixel 0.1 is the nominal cell, run once for both sweeps; + jitter 0; + realistic
    assert data["headline"]["method"] == "ba_full"
    for cell in ("nominal", "realistic"):  # the headline cells run ba_full on both designs
        assert [r["design"] for r in data["headline"][cell]] == ["translations", "rotations"]
    out = " ".join(capsys.readouterr().out.split())  # the report wraps at 100 columns
    assert "Table 1 emulated" in out and "jitter_sigma_deg" in out  # the jitter is shown in degrees
    assert "ba_full: headline cells only, its cost per trial" in out and "realistic rotations" in out
    assert f"results written to {saved}" in out
    loaded = study.load_results(saved)
    assert loaded["sweeps"] == data["sweeps"] and loaded["seed"] == 0 and loaded["preset"] == "quick"


def test_study_cli_refuses_a_results_path_in_a_missing_folder(tmp_path, capsys):
    assert main(["study", "--quick", "--save-results", str(tmp_path / "nowhere" / "r.json")]) == 2
    assert "`--save-results`: expected a file in an existing folder" in capsys.readouterr().err


def test_figures_cli_names_a_missing_results_file(tmp_path, capsys):
    assert main(["figures", "--outdir", str(tmp_path), "--results", str(tmp_path / "none.json")]) == 2
    assert "`--results`: expected a study results file (written by `study --save-results`)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing drawn


def _tiny_result(rms=1.0, half=0.1):
    s = {"median": rms, "median_ci": [rms - half, rms + half], "rms": rms, "rms_ci": [rms - half, rms + half],
         "p95": rms, "p95_ci": [rms - half, rms + half], "n": 30}
    row = {"method": "paper", "design": "translations", **{q: dict(s) for q in study.AGREEMENT_QUANTITIES}}
    return {"preset": "quick", "trials": 30, "seed": 0, "nominal": {}, "skipped": [], "provenance": {},
            "sweeps": [{"factor": "pixel_sigma_px", "value": 0.1, "display_value": 0.1, **row}],
            "realistic": [row], "table1": {"true_rotation_error_deg": dict(s), "paper_printed": {"max_rotation_entry": 0.104}}}


def test_results_file_round_trip_and_bad_files(tmp_path):
    r = _tiny_result()
    p = study.save_results(r, tmp_path / "r.json")
    assert study.load_results(p) == r
    assert json.loads(p.read_text())["format"] == study.RESULTS_FORMAT
    with pytest.raises(FileNotFoundError, match="expected a study results file, got .*missing.json', which does not exist; .*--save-results"):
        study.load_results(tmp_path / "missing.json")
    with pytest.raises(FileNotFoundError, match="which is a folder"):
        study.load_results(tmp_path)
    (tmp_path / "other.json").write_text(json.dumps({"format": "something else"}))
    with pytest.raises(ValueError, match="expected a study results file of format 'handeye-study-results/1', got 'something else'"):
        study.load_results(tmp_path / "other.json")
    (tmp_path / "broken.json").write_text("{")
    with pytest.raises(ValueError, match="which is not JSON"):
        study.load_results(tmp_path / "broken.json")
    with pytest.raises(ValueError, match="`result`: expected a study result .*without provenance"):
        study.save_results({k: v for k, v in r.items() if k != "provenance"}, tmp_path / "x.json")


def test_agreement_ratio_is_the_difference_over_the_combined_half_widths():
    same = study.agreement(_tiny_result(), _tiny_result())
    assert len(same) == 2 * len(study.AGREEMENT_QUANTITIES) + 1 and all(p["ratio"] == 0 for p in same)
    headed = _tiny_result()
    headed["headline"] = {"method": "ba_full", "nominal": [dict(headed["realistic"][0], method="ba_full")], "realistic": []}
    points = study.agreement(headed, headed)
    assert len(points) == len(same) + len(study.AGREEMENT_QUANTITIES)  # the headline row's RMS too
    assert {p["where"] for p in points} >= {"nominal ba_full translations"}
    assert len(study.agreement(headed, _tiny_result())) == len(same)  # a reference without headline rows: skipped
    off = study.agreement(_tiny_result(rms=1.3, half=0.3), _tiny_result(rms=1.0, half=0.4))
    for p in off:
        assert p["allowed"] == pytest.approx(0.5) and p["ratio"] == pytest.approx(0.6)  # |0.3| / hypot(0.3, 0.4)


def test_study_row_finds_a_level_the_nominal_cell_or_the_realistic_cell():
    r = _tiny_result()
    assert study.study_row(r, method="paper", factor="pixel_sigma_px", value=0.1) is r["sweeps"][0]
    r["nominal"] = {"pixel_sigma_px": 0.1}
    assert study.study_row(r, method="paper", factor="nominal") is r["sweeps"][0]
    assert study.study_row(r, method="paper") is r["realistic"][0]
    with pytest.raises(ValueError, match=r"no row for 'paper' at pixel_sigma_px = 0.7 .*levels of pixel_sigma_px: \[0.1\]"):
        study.study_row(r, method="paper", factor="pixel_sigma_px", value=0.7)


def test_provenance_names_the_commit_and_the_libraries():
    p = study.provenance()
    assert {"package_version", "git_commit", "uncommitted_package_files", "numpy", "scipy", "opencv"} <= set(p)
    assert p["git_commit"] is None or len(p["git_commit"]) == 40


def test_unknown_preset():
    with pytest.raises(ValueError, match="`preset`: expected one of"):
        study.run_study("medium")
