"""Coverage of ``calibrate``'s reported uncertainty: the truth lies within it in ≥ 90 % of seeded runs.

For every kind of simulated data set (eye-in-hand and eye-to-hand × chessboard and ChArUco, rotation design, and
the paper's eye-in-hand translations with the touched origin), :data:`N_SEEDS` data sets are written with seeds
``SEED0 + k`` and calibrated (``method="auto"``; the simulated sets declare their touch error, ``[touch] sigma_mm``).
A run *covers* the truth when the recommended answer's error (:func:`handeye.core.metrics.x_error` of
``T_cam2mount`` against the true ``T_cam2gripper`` / ``T_cam2base``: rotation per axis in degrees, translation per
axis in mm) is within the interval ``calibrate`` reports, ``result.uncertainty["interval_99_7"]``, on every one of
the six axes: per axis the wider of the full model's ±k·σ and the bootstrap's ±k·σ, each k Student's t quantile of
99.73 % for the degrees of freedom its σ is estimated with (:func:`handeye.realdata.calibrate.sigma_multiplier`).

Why ≥ 90 % of runs: a per-axis interval of 99.73 % that is right holds on all six axes (at worst independent) with
0.9973⁶ ≈ 98.4 %; a run fails only when the reported σ is too small (or the error is not Gaussian), so ≥ 90 % of 10
runs leaves room for one unlucky run.  It is a weak test of the σ itself: with k ≈ 5.4 for 8 views the largest
|error| / half-width over a kind's runs is 0.48–0.75, so every σ could be twice too small and the kinds would still
cover 9 or 10 of 10 (a reviewer's replay).  The σ are therefore also held from both sides by the RMS of error/σ over
a kind's runs and axes: :func:`test_reported_sigmas_are_not_inflated` (≥ :data:`MIN_Z_RMS`) and
:func:`test_reported_sigmas_are_not_too_small` (≤ :data:`MAX_Z_RMS` times what a right σ gives: 1 for the full
model, whose σ rests on thousands of residuals; √(ν/(ν − 2)), the RMS of Student's t, for the bootstrap's).
Measured power (every σ divided by f on the same runs): the full model's bound fails at f = 1.5 on four of the five
kinds and at f = 2 on all; the bootstrap's only at f = 2, on two of the five kinds — its t tails (ν ≈ 4–5) leave the
RMS of 60 values too uncertain for a tighter bound with 10 runs (on seeds 777000 + k the right σ gave 1.00–1.79).

Why not ±3σ of the bootstrap, as this module first asked: a σ from 8 views and 20 resamples has ~5 degrees of
freedom (:func:`~handeye.realdata.calibrate.bootstrap_dof`), so ``error / σ̂`` is Student's t, not Gaussian, and
±3σ̂ holds 97 % per axis and 83 % on six axes *even when the bootstrap is unbiased*: the criterion itself expected
to fail about one run in six.  It did — the eye-in-hand ChArUco kind covered 8 of 10 (``ba_full`` at 3.1σ and 3.3σ
about x, below).
"""

from __future__ import annotations

import numpy as np
import pytest

import handeye as he
from handeye.realdata.calibrate import calibrate_dataset
from handeye.realdata import simulated_world
from handeye.realdata.dataset import load_dataset
from handeye.realdata.simulated import KIND_VIEW_STEP, KINDS, read_truth, write_simulated_dataset

pytestmark = pytest.mark.slow

#: Seeded runs per kind; the module takes ~1 min on 2 cores.
N_SEEDS = 10
SEED0 = 20261213
#: Bootstrap resamples per run; the share of runs the interval must cover; the least RMS of error/σ (a σ twice too
#: large gives ~0.5) and the largest, as a multiple of a right σ's (a σ twice too small gives ~2; 60 correlated values
#: estimate an RMS to ~±15 %) (module docstring).
BOOTSTRAP = 20
MIN_COVERAGE = 0.9
MIN_Z_RMS = 0.5
MAX_Z_RMS = 1.5
#: Run k of a rotation kind takes its views from term DESIGN_STEP·k of the design's golden-angle sequence
#: (``first_view``), so the runs sample the rendering's per-view errors too, not only the noise (see below).
DESIGN_STEP = KIND_VIEW_STEP
#: A weak design beside the five kinds (issue 19): the eye-in-hand chessboard kind with the target turned by
#: WEAK_TILT_DEG instead of simulated_world.TILT_DEG (25°), so no two views are more than ~10° apart — the design
#: where the methods disagree (Park, Daniilidis, Shah 2–6× ba_full's held-out error, their answers 1–18 of its
#: intervals away, Tsai refused).  Measured (H, 5 runs of 10 views): the recommended answer's interval held the truth
#: in every run (largest |error| / half-width 0.72): the methods that lie outside it are the wrong ones, so the interval
#: is not widened to cover them; the disagreement is stated instead (pipeline/disagreement.py).
WEAK_TILT_DEG = 5.0
COVERAGE_KINDS = {**KINDS, "eye_in_hand-chessboard-weak-rotations": {**KINDS["eye_in_hand-chessboard-rotations"], "tilt_deg": WEAK_TILT_DEG}}


def covered_runs(kind: dict, folder, *, n_seeds: int = N_SEEDS) -> list[dict]:
    """Per seeded run: the recommended method, its error, the interval and both σ (deg, mm per axis), whether it covers."""
    runs = []
    join = lambda u, a, b: None if u.get(a) is None else np.concatenate([u[a], u[b]])  # noqa: E731
    kind = dict(kind)
    tilt = kind.pop("tilt_deg", simulated_world.TILT_DEG)
    for k in range(n_seeds):
        design = {"first_view": DESIGN_STEP * k} if kind["design"] == "rotations" else {}
        saved, simulated_world.TILT_DEG = simulated_world.TILT_DEG, tilt  # the rotation design reads it as it draws the views
        try:
            path = write_simulated_dataset(folder / f"seed{k}", rng=np.random.default_rng(SEED0 + k), **kind, **design)
        finally:
            simulated_world.TILT_DEG = saved
        truth = read_truth(path)
        result = calibrate_dataset(load_dataset(path), rng=np.random.default_rng(SEED0 + k), bootstrap=BOOTSTRAP)
        key = "T_cam2gripper" if kind["setup"] == "eye_in_hand" else "T_cam2base"

        def error_of(T):
            e = he.x_error(estimate=T, truth=truth[key])
            return np.concatenate([np.degrees(e[:3]), e[3:]])

        u = result.uncertainty
        full = next(m for m in result.methods if m.name == "ba_full")
        error = error_of(result.best.T_cam2mount)
        interval = join(u["interval_99_7"], "rotation_deg", "translation_mm")
        runs.append({"seed": SEED0 + k, "method": result.recommended, "error": error, "interval": interval,
                     "sigma_bootstrap": join(u["bootstrap"], "rotation_deg_1sigma", "translation_mm_1sigma"),
                     "sigma_model": join(u, "rotation_deg_1sigma", "translation_mm_1sigma"),
                     "bootstrap_dof": u["bootstrap"].get("dof"),
                     "error_ba_full": None if full.T_cam2mount is None else error_of(full.T_cam2mount),
                     "covered": interval is not None and bool(np.all(np.abs(error) <= interval))})
    return runs


_RUNS: dict[str, list[dict]] = {}


def runs_of(name: str, tmp_path_factory) -> list[dict]:
    """The kind's runs, computed once for both tests."""
    if name not in _RUNS:
        _RUNS[name] = covered_runs(COVERAGE_KINDS[name], tmp_path_factory.mktemp(name))
    return _RUNS[name]


def _describe(runs: list[dict]) -> str:
    f = lambda v: "—" if v is None else "[" + ", ".join(f"{x:.3g}" for x in v) + "]"  # noqa: E731
    return "\n".join(f"seed {r['seed']} {r['method']}: error {f(r['error'])}, interval ±{f(r['interval'])}, "
                     f"σ bootstrap {f(r['sigma_bootstrap'])}, σ full model {f(r['sigma_model'])}"
                     + ("" if r["covered"] else "  NOT COVERED") for r in runs)


#: The eye-in-hand chessboard kind's small mean error across seeds (−0.010° about x, −0.19 mm in y, 9 of 10 runs the
#: same sign about x) is not the arm: with the true robot poses and the PnP extrinsics Park keeps it (−0.0098 ±
#: 0.0015°), with the commanded poses and the true extrinsics it is gone (−0.0018 ± 0.0018°); nor a shift of the
#: corners (mean detected − true projection 0.0005 / −0.0008 px) or a mean PnP rotation error (≤ 0.0011°).  Every seed
#: uses the same 8 poses (the design is fixed; the seeds draw only the noise), and about half of each corner's error
#: repeats from seed to seed (correlation 0.45–0.50 between seeds, same view and corner): a deterministic error of
#: the rendered images, seen through the same 8 views every time, so a fixed offset rather than a bias of the method.
#: The bootstrap over views sees it only as view-to-view scatter.  Before ``ba_full`` joined the methods the kind
#: covered 9 of 10; with it (recommended in 4 of the 10 runs, with a tighter bootstrap σ) 7 of 10, every miss about x
#: (−0.013 to −0.026° at 3.4–5.3σ): with one fixed design the runs sample a single realisation of the rendering's
#: per-view errors.  So run k now takes its views from term DESIGN_STEP·k of the design's sequence (``first_view``):
#: the chessboard kind then covers ≥ 9 of 10, but the eye-in-hand ChArUco kind 8 of 10 (``ba_full`` at 3.1σ and
#: 3.3σ about x).  Measured there (seeds 20261213–22): the PnP poses scatter as i.i.d. corner noise predicts (RMS of
#: error/predicted σ 0.91–1.05 on the six axes), the per-corner errors carry a board-fixed part of only ~0.005 mm,
#: and the bootstrap σ of one axis varied by 35 % between runs — about what ~5 degrees of freedom give.  So the
#: misses are the ±3σ̂ criterion's own, which expected ~83 % coverage (module docstring); with the t quantile
#: (±5.42σ̂ at 5.1 degrees of freedom) and the full model's ±3σ beside it, the interval covers.  Left: about x and
#: along y, eye-in-hand, ``ba_full``'s error is 1.2–1.6× its posterior σ over these runs (RMS of error/σ 1.36 and 1.76
#: about x on the chessboard and ChArUco kinds; ~1 elsewhere) — within what ten runs can tell for the chessboard, not
#: quite for ChArUco; the interval's bootstrap part covers it.
#: The paper's translation design (history, seeds 20261213–22): with the bootstrap resampling views alone it covered
#: the truth in 7 of 10 runs; redrawing the touch with its declared σ ([touch] sigma_mm) gave 8 of 10, the two misses
#: paper_polar's (rotation at 5σ), whose answer uses the first two moves of the views it gets; resampling each drawn
#: view once (a repeated view is a zero move) gave 10 of 10 (calibrate.uncertainty_from_bootstrap).


@pytest.mark.parametrize("name", list(COVERAGE_KINDS))
def test_truth_within_the_reported_interval_in_90_percent_of_runs(name, tmp_path_factory):
    runs = runs_of(name, tmp_path_factory)
    coverage = np.mean([r["covered"] for r in runs])
    assert coverage >= MIN_COVERAGE, (f"{name}: the truth is within the reported 99.73 % interval on every axis in "
                                      f"{coverage:.0%} of {len(runs)} runs, expected ≥ {MIN_COVERAGE:.0%}\n{_describe(runs)}")


@pytest.mark.parametrize("name", list(COVERAGE_KINDS))
def test_reported_sigmas_are_not_inflated(name, tmp_path_factory):
    """RMS over runs and axes of error/σ ≥ :data:`MIN_Z_RMS`: the bootstrap's σ against the recommended answer's error,
    the full model's against ``ba_full``'s (the answer it describes)."""
    runs = runs_of(name, tmp_path_factory)
    for label, sigma, error in (("bootstrap", "sigma_bootstrap", "error"), ("full model", "sigma_model", "error_ba_full")):
        z = [r[error] / r[sigma] for r in runs if r[sigma] is not None and r[error] is not None]
        assert len(z) >= MIN_COVERAGE * len(runs), f"{name}: {label} σ missing in {len(runs) - len(z)} of {len(runs)} runs"
        rms = float(np.sqrt(np.mean(np.square(z))))
        assert rms >= MIN_Z_RMS, (f"{name}: RMS of error / σ ({label}) over {len(z)} runs × 6 axes is {rms:.2f}, expected ≥ "
                                  f"{MIN_Z_RMS} (a σ twice too large gives ~0.5)\n{_describe(runs)}")


@pytest.mark.parametrize("name", list(COVERAGE_KINDS))
def test_reported_sigmas_are_not_too_small(name, tmp_path_factory):
    """RMS over runs and axes of error/σ ≤ :data:`MAX_Z_RMS` × a right σ's: 1 (full model), √(ν/(ν − 2)) (bootstrap, ν its median dof)."""
    runs = runs_of(name, tmp_path_factory)
    nu = float(np.median([r["bootstrap_dof"] for r in runs if r["bootstrap_dof"] is not None]))
    expected = {"bootstrap": np.sqrt(nu / (nu - 2)) if nu > 2 else np.inf, "full model": 1.0}
    for label, sigma, error in (("bootstrap", "sigma_bootstrap", "error"), ("full model", "sigma_model", "error_ba_full")):
        z = [r[error] / r[sigma] for r in runs if r[sigma] is not None and r[error] is not None]
        rms = float(np.sqrt(np.mean(np.square(z))))
        limit = MAX_Z_RMS * expected[label]
        assert rms <= limit, (f"{name}: RMS of error / σ ({label}) over {len(z)} runs × 6 axes is {rms:.2f}, expected ≤ {limit:.2f} "
                              f"({MAX_Z_RMS} × {expected[label]:.2f}, a right σ's; the bootstrap's ν = {nu:.1f})\n{_describe(runs)}")
