"""The achievable-accuracy table (``python -m handeye achievable``): its rows, its choices, its advice."""

import pytest

from handeye.calibration.names import SOLVERS
from handeye.experiments import planning
from handeye.experiments.noise import NOMINAL
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


@pytest.fixture(scope="module")
def table():
    # 3 trials: enough for the structure and the bootstrap (≥ 2), not for accuracy claims
    return planning.achievable_table(noise_cells={"nominal": NOMINAL}, trials=3, seed=1, workers=1)


def test_translation_candidates_respect_the_budget_and_keep_the_board_in_view(scene):
    for max_images in (3, 4):
        cands = planning.translation_candidates(scene, max_images=max_images)
        assert cands and all(p.images <= max_images and p.kind == "translations" for p in cands)
        for p in cands:
            p.design.check_in_view()  # raises if a view loses the board
        labels = [p.label for p in cands]
        assert "moves × 1" in labels  # the paper's own protocol is a candidate
        assert not any("× 4" in s for s in labels)  # × 4 loses the board (notebook 09's sweep)
    assert any(p.images == 4 for p in planning.translation_candidates(scene, max_images=4))
    with pytest.raises(ValueError, match="`max_images`: expected a whole number ≥ 3"):
        planning.translation_candidates(scene, max_images=2)


def test_best_translation_protocol_minimises_the_stated_score(scene):
    best, rows = planning.best_translation_protocol(scene, NOMINAL, max_images=4)
    scores = {r["protocol"]: r["score"] for r in rows}
    assert scores["moves × 1"] == pytest.approx(2.0, rel=1e-12)  # the paper's protocol against itself: 1 + 1
    assert scores[best.label] == min(scores.values()) < 2.0
    assert best.images <= 4


def test_more_rotation_views_never_loosen_the_bound(scene):
    # rotation_design(scene, n) starts with the views of the smaller designs, and added views add information
    bounds = [planning.full_bound(planning.Protocol("r", planning.rotation_design(scene, n)), NOMINAL) for n in (3, 6, 10)]
    rot = [b.rotation_std_deg for b in bounds]
    trans = [b.translation_std_mm for b in bounds]
    assert rot[0] > rot[1] > rot[2] > 0 and trans[0] > trans[1] > trans[2] > 0


@pytest.mark.slow
def test_table_rows_methods_and_reasons(table):
    rows = table["cells"]["nominal"]["rows"]
    assert len(rows) == 3 + len(planning.ROTATION_VIEWS)
    assert [r["images"] for r in rows[3:]] == list(planning.ROTATION_VIEWS)
    for r in rows:
        assert r["bound"]["rotation_deg"] > 0 and r["bound"]["translation_mm"] > 0
        assert sum(v["rotation"] for v in r["shares"].values()) == pytest.approx(1.0, abs=1e-6)
        assert "ba_full" in r["methods"]
        for summary in r["methods"].values():
            assert summary["rotation_deg"]["n"] + summary["failures"] == 3
        if r["kind"] == "rotations":
            assert "paper" in r["not_applicable"] and r["best_opencv"] in SOLVERS
            best = r["methods"][r["best_opencv"]]["rotation_deg"]["rms"]
            assert best == min(r["methods"][m]["rotation_deg"]["rms"] for m in SOLVERS if r["methods"][m]["failures"] == 0)
        else:
            assert "paper" in r["methods"] and r["best_opencv"] is None
            assert all(m in r["not_applicable"] and r["not_applicable"][m] for m in SOLVERS)  # each with its reason


@pytest.mark.slow
def test_advice_picks_the_lowest_rms_within_the_budget(table):
    cell = table["cells"]["nominal"]
    advice = planning.advice_by_goal(cell)
    assert {a["goal"] for a in advice} == set(planning.GOALS)
    for a in advice:
        key = planning.GOALS[a["goal"]]
        within = [s[key]["rms"] for r in cell["rows"] if r["images"] <= a["budget"] for s in r["methods"].values()]
        assert a["best"]["rms"] == min(within) and a["best"]["images"] <= a["budget"]
        if a["ratio"] is not None:
            assert a["ratio"] == pytest.approx(a["best_translations"]["rms"] / a["best_rotations"]["rms"], rel=1e-12)


@pytest.mark.slow
def test_format_names_every_row_and_marks_what_does_not_apply(table):
    text = planning.format_achievable(table)
    for r in table["cells"]["nominal"]["rows"]:
        assert r["protocol"] in text
    lines = text.splitlines()
    assert all(len(line) <= 100 for line in lines)
    # a protocol's name has its own line, its numbers the next one
    rotation_lines = [lines[k + 1] for k, line in enumerate(lines) if line.startswith("  rotations,")]
    assert len(rotation_lines) == len(planning.ROTATION_VIEWS) and all(line.split()[-4] == "—" for line in rotation_lines)  # the paper column


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="`trials`: expected a whole number ≥ 2"):
        planning.achievable_table(trials=1)
    with pytest.raises(ValueError, match="`noise_cells`: expected a non-empty dict"):
        planning.achievable_table(noise_cells={}, trials=2)
    with pytest.raises(ValueError, match="`noise_cells`: expected a non-empty dict"):
        planning.achievable_table(noise_cells={"x": 0.1}, trials=2)


def test_fewest_rotation_views_is_the_first_size_that_meets_the_budget(scene):
    n = planning.fewest_rotation_views(scene, NOMINAL, rotation_deg=0.05, max_views=8)
    bound = lambda k: planning.full_bound(planning.Protocol("r", planning.rotation_design(scene, k)), NOMINAL).rotation_std_deg  # noqa: E731
    assert n is not None and bound(n) <= 0.05 < bound(n - 1)
    assert planning.fewest_rotation_views(scene, NOMINAL, rotation_deg=1e-4, max_views=4) is None  # out of reach: said, not faked
    with pytest.raises(ValueError, match="`rotation_deg`: expected an accuracy > 0"):
        planning.fewest_rotation_views(scene, NOMINAL, rotation_deg=0.0)


@pytest.mark.slow
def test_display_rows_and_summaries_agree_with_the_table(table):
    cell = table["cells"]["nominal"]
    rows = planning.table_rows(table, "nominal", quantity="translation_mm")
    assert [r["protocol"] for r in rows] == [r["protocol"] for r in cell["rows"]]
    first = cell["rows"][0]
    assert rows[0]["bound"] == f"{first['bound']['translation_mm']:.3g}" and rows[0]["best OpenCV"] == "—"
    e = planning.efficiency_range(table, "nominal")
    ratios = [r["methods"]["ba_full"]["rotation_deg"]["rms"] / r["bound"]["rotation_deg"] for r in cell["rows"]]
    assert e["rotation"] == (min(ratios), max(ratios))
    for miss in planning.bound_coverage(table, "nominal"):
        lo, hi = miss["interval"]
        assert not lo <= miss["bound"] <= hi
    v = planning.translations_against_rotations(table, "nominal", views=6)
    assert v["bound_rotation"] == pytest.approx(cell["rows"][2]["bound"]["rotation_deg"] / cell["rows"][5]["bound"]["rotation_deg"], rel=1e-12)
    with pytest.raises(ValueError, match="`views`: expected one of the table's rotation designs"):
        planning.translations_against_rotations(table, "nominal", views=5)
    shares = planning.share_rows(table, "nominal")
    assert set(shares[0]) == {"protocol", "pixel", "repeatability", "jitter", "touch", "intrinsics"}
    assert len(planning.advice_rows(table, "nominal")) == len({r["images"] for r in cell["rows"]}) * len(planning.GOALS)
    with pytest.raises(ValueError, match="`quantity`: expected one of"):
        planning.table_rows(table, "nominal", quantity="rotation")
