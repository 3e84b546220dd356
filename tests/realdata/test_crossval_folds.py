"""The held-out errors: leave-one-view-out up to a number of views, K-fold beyond it (issue 19 item 6)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handeye.realdata.dataset import load_dataset
from handeye.realdata.pipeline import bootstrap, fitting
from handeye.realdata.pipeline.measurement import measure_views

REAL = Path(__file__).resolve().parents[2] / "datasets" / "ros-industrial-test_set_10x10"


@pytest.mark.parametrize("n", [1, 7, 40, 41, 200])
def test_every_view_is_held_out_exactly_once(n):
    folds = fitting.holdout_folds(n)
    assert sorted(j for fold in folds for j in fold) == list(range(n))
    assert len(folds) == (n if n <= fitting.KFOLD_ABOVE else fitting.KFOLDS)


@pytest.fixture(scope="module")
def measured():
    dataset = load_dataset(REAL)
    return dataset, measure_views(dataset, stage=lambda label: None)


def _evaluate_counting_fits(monkeypatch, measured, **kwargs):
    dataset, m = measured
    calls = []
    fit = fitting.fit_method

    def counting(name, problem, start=None):
        calls.append(problem.n_views)
        return fit(name, problem, start)

    monkeypatch.setattr(fitting, "fit_method", counting)
    out = fitting.evaluate("park", setup=dataset.setup, Ts_gripper2base=m.Ts_gripper2base, views=m.used, camera=m.camera, **kwargs)
    return out, calls


def test_leave_one_out_up_to_the_threshold(monkeypatch, measured):
    n = len(measured[1].used)
    out, calls = _evaluate_counting_fits(monkeypatch, measured, kfold_above=n)
    assert calls == [n] + [n - 1] * n  # the all-views fit, then one refit per view
    assert out.holdout_folds is None and np.isfinite(out.holdout_per_view_px).all()
    default, _ = _evaluate_counting_fits(monkeypatch, measured)  # the committed sets keep LOO: nothing moves
    assert default.holdout_per_view_px == out.holdout_per_view_px and default.holdout_translation_mm == out.holdout_translation_mm


def test_k_fold_beyond_the_threshold(monkeypatch, measured):
    n = len(measured[1].used)
    out, calls = _evaluate_counting_fits(monkeypatch, measured, kfold_above=n - 1, folds=3)
    assert calls[0] == n and len(calls) == 1 + 3 and sum(n - c for c in calls[1:]) == n  # each view left out by one refit
    assert out.holdout_folds == 3 and len(out.holdout_per_view_px) == n and np.isfinite(out.holdout_per_view_px).all()
    loo, _ = _evaluate_counting_fits(monkeypatch, measured)
    # a view predicted from 2/3 of the views instead of n − 1: a different number, of the same size (measured: park
    # 21.05 mm 3-fold, 20.05 mm 5-fold, 19.63 mm leave-one-out on this set: 7 % apart at 3 folds, so 10 %)
    assert out.holdout_per_view_px != loo.holdout_per_view_px
    assert abs(out.holdout_translation_mm / loo.holdout_translation_mm - 1.0) < 0.10


@pytest.mark.parametrize(("asked", "n", "drawn"), [(100, 16, 100), (100, 40, 100), (100, 41, 97), (100, 100, 40), (100, 200, 20),
                                                   (100, 1000, 20), (10, 200, 10), (500, 16, 500)])
def test_the_bootstrap_is_capped_only_beyond_the_k_fold_threshold(asked, n, drawn):
    assert bootstrap.resamples_for(asked, n) == drawn
    assert bootstrap.resamples_for(asked, n, kfold_above=n) == asked  # at or below the threshold: as asked, nothing moves
