"""The committed full study (``results/study_full.json``) is complete, and a fresh quick run agrees with it.

The drift check runs the quick preset (30 trials per point, its default seed 0) and compares every point
with the committed full result (every level; seed 1, so that the two share no random draws) by
:func:`handeye.experiments.study.agreement`: ``ratio = |quick − full| / hypot(h_quick, h_full)``, h the
half-widths of the two bootstrap 95 % intervals.  A point is one RMS (rotation, translation, task error)
of one method at one sweep level or in the realistic cell, or of ``ba_full`` on one design in a headline cell
(nominal, realistic), or a median of the Table 1 emulation.

Criterion, and why it neither flakes nor always passes:

* the runs are seeded, so the check is deterministic: it changes its verdict only when the code's
  numbers change (a change of the random stream is such a change, and then the criterion must hold by
  chance, which is what the levels below are chosen for);
* ``ratio ≤ 1`` is agreement within the combined 95 % interval: for independent points with exact
  intervals 5 % would exceed it by chance.  Here the points are not independent: every level of a
  factor reuses the same draws (common random numbers), so all the levels of one method and quantity
  move together — one quick sample of 30 trials that is 1σ off for one method puts most of that
  method's 47 levels outside at once.  There are only 24 such groups (6 methods × 3 quantities, and
  ``ba_full``'s 2 designs × 3 quantities in the two headline cells), and bootstrap intervals from 30
  trials of skewed errors are a little narrow, so the fraction outside is lumpy: at the committed
  state 22.4 % of the 557 points are outside (centroid and ba_reprojection account for 116 of the
  125, ba_full's headline points for 6), the median ratio is 0.59 (0.34 for exact intervals).  At most
  :data:`MAX_FRACTION_OUTSIDE` = 30 % may be outside: five of the 18 sweep groups wholly outside;
* no point may exceed :data:`MAX_RATIO` = 2.5, ≈ 4.9σ of the difference: by chance ≈ 1e-6 per point,
  so, whatever the correlations, at most 557 × 1e-6 ≈ 6e-4 for any of them (the union bound; at
  the committed state the largest ratio is 1.95).  A change of one method's RMS by more than ≈ 2.5
  combined half-widths (≈ 35 % of the value for the quick run's ± 13 % and the full run's ± 5 %;
  less where the errors scatter little) at any point fails;
* :func:`test_the_check_catches_a_drift` shows that it does: the committed result with one method's
  errors scaled by 1.3, or every method's by 1.15, fails the criterion.
"""

import copy

import pytest

from handeye.experiments import study

MAX_FRACTION_OUTSIDE = 0.30
MAX_RATIO = 2.5


@pytest.fixture(scope="module")
def full():
    return study.load_results()


def test_committed_full_results_are_complete(full):
    assert full["preset"] == "full" and full["trials"] == study.PRESETS["full"][1] and full["seed"] == study.COMMITTED_SEED != 0  # independent of the quick run's seed 0
    assert full["skipped"] == []  # every level of every factor, the 800 mm board included
    methods = list(full["methods"])
    for factor, levels in study.SWEEPS_FULL.items():
        for value in levels:
            rows = [r for r in full["sweeps"] if r["factor"] == factor and r["value"] == value]
            assert [r["method"] for r in rows] == methods, (factor, value)
            for r in rows:
                for q in study.AGREEMENT_QUANTITIES:
                    lo, hi = r[q]["rms_ci"]
                    assert lo <= r[q]["rms"] <= hi and r[q]["n"] + r["failures"] == full["trials"], (factor, value, r["method"], q)
    assert [r["method"] for r in full["realistic"]] == methods
    p = full["provenance"]
    assert len(p["git_commit"]) == 40 and p["uncommitted_package_files"] == []  # run from a clean checkout of one commit


def test_committed_full_results_have_ba_full_against_the_bound_in_the_headline_cells(full):
    head = full["headline"]  # load_results accepted the file (the fixture); the headline cells carry ba_full
    assert head["method"] == "ba_full"
    for cell in ("nominal", "realistic"):
        assert [(r["method"], r["design"]) for r in head[cell]] == [("ba_full", "translations"), ("ba_full", "rotations")], cell
        for r in head[cell]:
            for q, bound, ratio in (("rotation_deg", "rotation_bound_deg", "rotation_rms_over_bound"),
                                    ("translation_mm", "translation_bound_mm", "translation_rms_over_bound")):
                assert r[q]["n"] + r["failures"] == full["trials"] and r[bound] > 0, (cell, r["design"], q)
                v, (lo, hi) = r[ratio]["value"], r[ratio]["ci"]
                assert 0 < lo <= v <= hi < float("inf") and v == pytest.approx(r[q]["rms"] / r[bound]), (cell, r["design"], q)


def _outside(points):
    return [p for p in points if p["ratio"] > 1]


def _verdict(points):
    """The criterion (module docstring): the fraction outside the combined interval, the largest ratio, and whether both pass."""
    fraction = len(_outside(points)) / len(points)
    worst = max(points, key=lambda p: p["ratio"])
    return fraction, worst, fraction <= MAX_FRACTION_OUTSIDE and worst["ratio"] <= MAX_RATIO


@pytest.fixture(scope="module")
def quick():
    return study.run_study("quick", seed=0, workers=2, progress=False)


@pytest.mark.slow
def test_quick_study_agrees_with_the_committed_full_study(quick, full):
    points = study.agreement(quick, full)
    assert len(points) > 500  # every quick point has a full counterpart (the quick levels are full levels)
    fraction, worst, ok = _verdict(points)
    assert ok, (f"{fraction:.1%} of {len(points)} points outside the combined 95 % interval (at most {MAX_FRACTION_OUTSIDE:.0%}), "
                f"largest ratio {worst['ratio']:.2f} (at most {MAX_RATIO}) at {worst['where']} {worst['quantity']}: "
                f"quick {worst['value']}, full {worst['reference']}. If the change is intended, rerun "
                f"`{study.COMMITTED_COMMAND}` and commit it.")


def _scaled(result, factor, method=None):
    """`result` with the RMS of `method` (None: every method) and its interval scaled by `factor`."""
    drifted = copy.deepcopy(result)
    for row in drifted["sweeps"] + drifted["realistic"]:
        if method is None or row["method"] == method:
            for q in study.AGREEMENT_QUANTITIES:
                s = row[q]
                s["rms"], s["rms_ci"] = s["rms"] * factor, [c * factor for c in s["rms_ci"]]
    return drifted


@pytest.mark.slow
@pytest.mark.parametrize("factor, method", [(1.3, "park"), (1.15, None)])
def test_the_check_catches_a_drift(quick, full, factor, method):
    assert not _verdict(study.agreement(quick, _scaled(full, factor, method)))[2]
