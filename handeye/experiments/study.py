"""``python -m handeye study``: how accurate the paper's method is, why, and what to do instead.

Monte Carlo sweeps with common random numbers: every method in a trial sees the same noisy data,
and every level of a factor reuses the same underlying random draws (so differences between levels
are not noise).  One factor at a time around the nominal cell (the noise model's
:data:`~handeye.experiments.noise.NOMINAL`, the paper's moves and board distance, 3 images per
design), plus a joint "realistic" cell (:data:`~handeye.experiments.noise.REALISTIC`).

A factor is either a field of the :class:`~handeye.experiments.noise.NoiseModel` (in its unit:
px, mm, rad, relative) or a design setting of :class:`StudyCell`.

The two headline cells, nominal and realistic, also run ``ba_full`` (the estimator of the full
model) on both designs, on the same measurements as the other methods, next to each design's
full-model Cramér–Rao bound (:func:`~handeye.experiments.noise.full_model_bound`):
:data:`HEADLINE_METHOD`, the ``"headline"`` rows of a result.  The sweeps do not run it (ba_full:
headline cells only, its cost per trial: in these cells it adds about half to a trial's time,
≈ 0.01 s per design measured on the shared 2-core machine).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..core.console import fit_width
from ..core.metrics import ax_xb_residual, camera_motion_from_extrinsics, x_error
from ..core.transforms import invert_transform, transform_from
from ..core.validation import Array, MethodRefused
from ..paper.audit import claimed_table1_maxima, table1_gripper_moves
from ..paper.data import PAPER_MOVES_MM, load_paper
from ..world.camera import BoardOutOfViewError
from ..world.scene import Scene, paper_scene, true_extrinsics
from .designs import Design, rotation_design, run_method, translation_design
from .noise import NOMINAL, REALISTIC, NoiseModel, full_model_bound, pixel_only_bound, random_measurements
from .trials import rms, run_trials, summarise_errors, worker_pool

#: The paper's board distance at position A (W1's tz, corrected), mm.
PAPER_BOARD_DISTANCE_MM = 1254.218


@dataclass(frozen=True)
class StudyCell:
    """One cell of the study: a noise model and the design settings."""

    noise: NoiseModel = NOMINAL
    move_scale: float = 1.0
    board_distance_mm: float = PAPER_BOARD_DISTANCE_MM
    n_images: int = 3

    def with_factor(self, factor: str, value: float) -> "StudyCell":
        """This cell with one factor (a noise-model field or a design setting) set to `value`."""
        if factor in NOISE_FACTORS:
            return replace(self, noise=replace(self.noise, **{factor: float(value)}))
        if factor in DESIGN_FACTORS:
            return replace(self, **{factor: type(getattr(self, factor))(value)})
        raise ValueError(f"`factor`: expected one of {', '.join(NOISE_FACTORS + DESIGN_FACTORS)}, got {factor!r}")

    def factor(self, factor: str) -> float:
        return float(getattr(self.noise, factor) if factor in NOISE_FACTORS else getattr(self, factor))


NOISE_FACTORS = tuple(f.name for f in fields(NoiseModel))
DESIGN_FACTORS = ("move_scale", "board_distance_mm", "n_images")
NOMINAL_CELL = StudyCell()
REALISTIC_CELL = StudyCell(noise=REALISTIC)

#: Methods of the study, with the design each runs on.
STUDY_METHODS = {"paper": "translations", "centroid": "translations", "ba_translation": "translations",
                 "tsai": "rotations", "park": "rotations", "ba_reprojection": "rotations"}

_JITTER_DEG = [0.0, 0.005, 0.01, 0.02, 0.05]
SWEEPS_FULL = {
    "pixel_sigma_px": [0.02, 0.05, 0.1, 0.2, 0.5, 1.0],
    "move_scale": [0.5, 1.0, 1.5, 2.0, 3.0],
    "board_distance_mm": [800.0, 1000.0, PAPER_BOARD_DISTANCE_MM, 1600.0, 2000.0],
    "touch_sigma_mm": [0.1, 0.2, 0.5, 1.0, 2.0],
    "repeatability_sigma_mm": [0.0, 0.014, 0.028, 0.056, 0.1],
    "jitter_sigma_rad": [float(np.radians(d)) for d in _JITTER_DEG],
    "focal_error": [-0.01, -0.003, 0.0, 0.003, 0.01],
    "principal_point_error_px": [0.0, 2.0, 5.0, 10.0],
    "k1_error": [0.0, 0.01, 0.03],
    "n_images": [3, 4, 6, 9],
}
SWEEPS_QUICK = {
    "pixel_sigma_px": [0.02, 0.1, 0.5, 1.0],
    "move_scale": [0.5, 1.0, 2.0, 3.0],
    "board_distance_mm": [800.0, PAPER_BOARD_DISTANCE_MM, 2000.0],
    "touch_sigma_mm": [0.1, 0.5, 2.0],
    "repeatability_sigma_mm": [0.0, 0.028, 0.1],
    "jitter_sigma_rad": [float(np.radians(d)) for d in (0.0, 0.005, 0.05)],
    "focal_error": [-0.01, 0.0, 0.01],
    "principal_point_error_px": [0.0, 5.0],
    "k1_error": [0.0, 0.03],
    "n_images": [3, 6],
}
PRESETS = {"quick": (SWEEPS_QUICK, 30), "full": (SWEEPS_FULL, 400)}

#: The method the headline cells (nominal, realistic) add, on both designs, against the full-model bound.
HEADLINE_METHOD = "ba_full"
#: The headline cells, by name.
HEADLINE_CELLS = {"nominal": NOMINAL_CELL, "realistic": REALISTIC_CELL}


def display_value(factor: str, value: float) -> float:
    """A factor's value in its display unit (degrees for the jitter, the library unit otherwise)."""
    return float(np.degrees(value)) if factor.endswith("_rad") else float(value)


def scene_at_distance(scene: Scene, distance_mm: float) -> Scene:
    """The paper's scene with the board moved along the line of sight of its centre until its origin is `distance_mm` deep at A.

    The board keeps its orientation, and its centre keeps its place in the image of view A (so a
    nearer board grows about the image point where it was, instead of sliding out of the image as
    it would if its corner, the origin, were kept on its own line of sight).  The depth is the
    origin's, as the paper's W1 gives it (:data:`PAPER_BOARD_DISTANCE_MM`).
    """
    if not np.isfinite(distance_mm) or distance_mm <= 0:
        raise ValueError(f"`distance_mm`: expected a positive depth in mm, got {distance_mm!r}")
    T = true_extrinsics(scene, scene.T_gripper2base_A).copy()  # board → camera at A
    centre = T[:3, :3] @ scene.board.centroid + T[:3, 3]
    sight = centre / np.linalg.norm(centre)
    T[:3, 3] += (distance_mm - T[2, 3]) / sight[2] * sight
    return replace(scene, T_target2base=scene.T_gripper2base_A @ invert_transform(scene.T_gripper2cam) @ T)


#: The signs tried, in order, for the moves along a and a' when the commanded views lose the board.
MOVE_SIGNS = ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))


def translation_design_in_view(scene: Scene, n_images: int, move_mm: tuple[float, float]) -> Design:
    """The paper's translation design, its moves reversed where that keeps every view's board in the image.

    The moves keep their lengths and axes (a = base y, a' = base x, :func:`translation_design`);
    the first of :data:`MOVE_SIGNS` whose views all see every corner is used, so a sweep point
    that would lose the board is measured with the same move lengths rather than skipped
    (:func:`moves_from_design` reads back the signed moves used; the study records them per point).

    Raises
    ------
    BoardOutOfViewError
        No choice of signs keeps the board in view (the message gives the paper's signs' reason).
    """
    first_error = None
    for sa, sb in MOVE_SIGNS:
        d = translation_design(scene, n_images, move_mm=(sa * move_mm[0], sb * move_mm[1]))
        try:
            d.check_in_view()
        except BoardOutOfViewError as exc:
            first_error = first_error or exc
            continue
        return d
    raise BoardOutOfViewError(f"no sign of the moves ({move_mm[0]:g} mm along a, {move_mm[1]:g} mm along a') keeps the board in view; "
                              f"with the paper's signs: {first_error}")


def moves_from_design(design: Design) -> list[float]:
    """The signed first moves along a (base y) and a' (base x) of a translation design, mm (a' None with 2 views)."""
    G = design.Ts_gripper2base[:, :3, 3]
    return [float(G[1, 1] - G[0, 1]), float(G[2, 0] - G[1, 0]) if len(G) > 2 else None]


def designs_for(scene: Scene, cell: StudyCell) -> dict[str, Design]:
    """Both designs for a cell, the translation moves reversed if needed to keep the board in view (:func:`translation_design_in_view`).

    Raises BoardOutOfViewError if no sign of the moves keeps the board in every view.
    """
    sc = scene_at_distance(scene, cell.board_distance_mm)
    t = translation_design_in_view(sc, cell.n_images, move_mm=tuple(m * cell.move_scale for m in PAPER_MOVES_MM))
    return {"translations": t, "rotations": rotation_design(sc, cell.n_images)}


def held_out_points(scene: Scene) -> Array:
    """Board corners in the camera frame seen from 4 held-out poses (a 20° orbit), shape (4·48, 3): for the task error.

    The task error of an estimate X̂ is the mean distance, over these points, between where X̂⁻¹ and
    the true X⁻¹ put them in the gripper frame: how far off the arm would be sent to a point the
    camera sees near the board.
    """
    d = rotation_design(scene, 5, angle_deg=20.0)
    return np.concatenate([d.board.corners @ T[:3, :3].T + T[:3, 3] for T in d.Ts_target2cam[1:]])


def task_error_mm(estimate: Array, truth: Array, points_cam: Array) -> float:
    """Mean distance (mm) between the gripper-frame images of `points_cam` under ``estimate⁻¹`` and ``truth⁻¹``."""
    D = np.linalg.inv(estimate) - invert_transform(truth)
    return float(np.linalg.norm(points_cam @ D[:3, :3].T + D[:3, 3], axis=1).mean())


def _errors(method: str, design: Design, m, task_points: Array) -> tuple[float, ...]:
    """(rotation rad, about the optical axis, across it, translation mm, task mm) of one method on one trial; NaNs if it fails."""
    if m.Ts_target2cam is None:
        return (np.nan,) * 5
    try:
        X = run_method(method, design=design, measurements=m)
    except (MethodRefused, np.linalg.LinAlgError):  # declined, or a singular system on this draw; anything else is a defect
        return (np.nan,) * 5
    e = x_error(estimate=X, truth=design.T_gripper2cam)
    return (float(np.linalg.norm(e[:3])), float(abs(e[2])), float(np.linalg.norm(e[:2])), float(np.linalg.norm(e[3:])),
            task_error_mm(X, design.T_gripper2cam, task_points))


def _trial(args: tuple) -> dict[str, Any]:
    """One trial of one cell: errors of every method (common random numbers across methods and levels).

    With `headline` true, also :data:`HEADLINE_METHOD` on each design, keyed ``(method, design)``,
    on the same measurements (it draws nothing, so the other methods' numbers do not change).
    """
    designs, cell, seed, trial, task_points, headline = args
    rng = np.random.default_rng([seed, trial])  # the same draws at every level of every factor
    out: dict[Any, Any] = {}
    for design_name, design in designs.items():
        m = random_measurements(design, cell.noise, rng=rng)
        for method, d in STUDY_METHODS.items():
            if d == design_name:
                out[method] = _errors(method, design, m, task_points)
        if headline:
            out[(HEADLINE_METHOD, design_name)] = _errors(HEADLINE_METHOD, design, m, task_points)
    return out


def _row(method: str, design: Design, arr: Array, boot: np.random.Generator) -> dict[str, Any]:
    """The summary row of one method's errors over the trials (`arr` shape (trials, 5), :func:`_errors`)."""
    rot = summarise_errors(np.degrees(arr[:, 0]), rng=boot)
    finite = np.isfinite(arr[:, 0])
    return {
        "method": method, "design": design.name,
        "rotation_deg": rot,
        "rotation_about_axis_rms_deg": float(np.degrees(rms(arr[finite, 1]))) if finite.any() else None,
        "rotation_across_axis_rms_deg": float(np.degrees(rms(arr[finite, 2]))) if finite.any() else None,
        "translation_mm": summarise_errors(arr[:, 3], rng=boot),
        "task_mm": summarise_errors(arr[:, 4], rng=boot),
        "failures": int(np.sum(~finite)), "failure_rate": float(np.mean(~finite)),
    }


def _over_bound(summary: dict[str, Any], bound: float | None) -> dict[str, Any]:
    """RMS / bound with its bootstrap 95 % interval (the bound is exact, so the interval is the RMS's, scaled)."""
    if not bound or summary["rms"] is None:
        return {"value": None, "ci": None}
    ci = summary["rms_ci"]
    return {"value": summary["rms"] / bound, "ci": None if ci is None else [ci[0] / bound, ci[1] / bound]}


def _runs(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool, task_points: Array | None, headline: bool):
    designs = designs_for(scene, cell)
    pts = task_points if task_points is not None else held_out_points(scene)
    return designs, run_trials(_trial, [(designs, cell, seed, k, pts, headline) for k in range(trials)], pool=pool)


def _cell_rows(designs: dict[str, Design], cell: StudyCell, results: list[dict[str, Any]], seed: int) -> list[dict[str, Any]]:
    boot = np.random.default_rng([seed, 99])
    rows = []
    for method, d in STUDY_METHODS.items():
        row = _row(method, designs[d], np.array([r[method] for r in results], dtype=float), boot)
        crb_deg, crb_mm = pixel_only_bound(designs[d], cell.noise)
        rows.append({**row, "rotation_crb_deg": crb_deg, "translation_crb_mm": crb_mm,
                     "efficiency": (row["rotation_deg"]["rms"] / crb_deg) if (crb_deg and row["rotation_deg"]["rms"] is not None) else None,
                     "moves_mm": moves_from_design(designs[d]) if d == "translations" else None})
    return rows


def _headline_rows(designs: dict[str, Design], cell: StudyCell, results: list[dict[str, Any]], seed: int) -> list[dict[str, Any]]:
    boot = np.random.default_rng([seed, 97])  # its own stream: the other rows' intervals stay as they were
    rows = []
    for d, design in designs.items():
        row = _row(HEADLINE_METHOD, design, np.array([r[(HEADLINE_METHOD, d)] for r in results], dtype=float), boot)
        bound_deg, bound_mm = full_model_bound(design, cell.noise)
        rows.append({**row, "rotation_bound_deg": bound_deg, "translation_bound_mm": bound_mm,
                     "rotation_rms_over_bound": _over_bound(row["rotation_deg"], bound_deg),
                     "translation_rms_over_bound": _over_bound(row["translation_mm"], bound_mm)})
    return rows


def run_cell(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool=None, task_points: Array | None = None) -> list[dict[str, Any]]:
    """Every method in one cell; one row per method."""
    designs, results = _runs(cell, trials=trials, seed=seed, scene=scene, pool=pool, task_points=task_points, headline=False)
    return _cell_rows(designs, cell, results, seed)


def run_headline_cell(cell: StudyCell, *, trials: int, seed: int, scene: Scene, pool=None,
                      task_points: Array | None = None) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """A headline cell: the rows of :func:`run_cell` (the same numbers) and the :data:`HEADLINE_METHOD` rows.

    The headline rows, one per design (translations, with the touch; rotations): the summary of
    :func:`run_cell`'s rows, the design's full-model bound (``rotation_bound_deg``,
    ``translation_bound_mm``; :func:`~handeye.experiments.noise.full_model_bound`, None where it
    does not apply) and ``rotation_rms_over_bound`` / ``translation_rms_over_bound``
    (``{"value", "ci"}``, the RMS's bootstrap 95 % interval over the bound).  The study's
    intrinsics errors are those of the noise model in every trial (one calibration: a bias
    common to all trials), while the bound treats them as random, so RMS / bound can exceed 1
    where those errors matter.
    """
    designs, results = _runs(cell, trials=trials, seed=seed, scene=scene, pool=pool, task_points=task_points, headline=True)
    return _cell_rows(designs, cell, results, seed), _headline_rows(designs, cell, results, seed)


def _cell_dict(cell: StudyCell) -> dict[str, Any]:
    return {**asdict(cell.noise), "move_scale": cell.move_scale, "board_distance_mm": cell.board_distance_mm, "n_images": cell.n_images}


def cells_of(preset: str) -> list[StudyCell]:
    """The distinct cells a preset runs, in order: the sweeps' (shared nominal levels once), then the realistic cell."""
    if preset not in PRESETS:
        raise ValueError(f"`preset`: expected one of {tuple(PRESETS)}, got {preset!r}")
    sweeps = PRESETS[preset][0]
    cells = dict.fromkeys(NOMINAL_CELL.with_factor(f, v) for f, levels in sweeps.items() for v in levels)
    return [*cells, REALISTIC_CELL]


def run_study(preset: str = "quick", *, seed: int = 0, workers: int = 2, progress: bool = True, trials: int | None = None) -> dict[str, Any]:
    """The whole study: one-factor sweeps around the nominal cell, the realistic cell, and the Table 1 emulation.

    The nominal and realistic cells also run :data:`HEADLINE_METHOD` against the full-model bound
    (:func:`run_headline_cell`; ``result["headline"]``); the sweeps do not (its cost per trial).

    A cell that several sweeps share (each factor's nominal level is the nominal cell) is run once:
    with common random numbers it would give the same numbers every time.  The result carries its
    provenance (:func:`provenance`); :func:`save_results` writes it, :func:`load_results` reads it.
    """
    if preset not in PRESETS:
        raise ValueError(f"`preset`: expected one of {tuple(PRESETS)}, got {preset!r}")
    if trials is not None and (isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 2):
        raise ValueError(f"`trials`: expected a whole number ≥ 2 (bootstrap intervals need two), got {trials!r}")
    sweeps, n_trials = PRESETS[preset]
    n_trials = trials or n_trials
    scene = paper_scene(distortion=True)
    pts = held_out_points(scene)
    cells = [(f, v) for f, levels in sweeps.items() for v in levels]
    out: dict[str, Any] = {"preset": preset, "trials": n_trials, "seed": seed, "methods": dict(STUDY_METHODS),
                           "nominal": _cell_dict(NOMINAL_CELL), "realistic_setting": _cell_dict(REALISTIC_CELL),
                           "sweeps": [], "skipped": []}
    origin = provenance()  # the code as this run loaded it (in a shared tree HEAD may move while it runs)
    t0 = time.perf_counter()
    from ..core.console import progress_bar

    done: dict[StudyCell, list[dict[str, Any]]] = {}
    headline: dict[str, list[dict[str, Any]]] = {}
    with worker_pool(workers) as pool:
        for factor, value in progress_bar(cells, desc="study", unit="cell", enabled=progress):
            cell = NOMINAL_CELL.with_factor(factor, value)
            try:
                if cell not in done and cell == NOMINAL_CELL:
                    done[cell], headline["nominal"] = run_headline_cell(cell, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
                elif cell not in done:
                    done[cell] = run_cell(cell, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
            except BoardOutOfViewError as exc:
                out["skipped"].append({"factor": factor, "value": value, "display_value": display_value(factor, value), "reason": str(exc)})
                continue
            for r in done[cell]:
                out["sweeps"].append({"factor": factor, "value": value, "display_value": display_value(factor, value), **r})
        out["realistic"], headline["realistic"] = run_headline_cell(REALISTIC_CELL, trials=n_trials, seed=seed, scene=scene, pool=pool,
                                                                    task_points=pts)
        extra = "nominal" not in headline  # no sweep has a level at the nominal cell: run it for the headline rows
        if extra:
            _, headline["nominal"] = run_headline_cell(NOMINAL_CELL, trials=n_trials, seed=seed, scene=scene, pool=pool, task_points=pts)
    out["headline"] = {"method": HEADLINE_METHOD, "nominal": headline["nominal"], "realistic": headline["realistic"]}
    out["table1"] = table1_emulation(scene, REALISTIC, trials=n_trials, seed=seed)
    out["seconds"] = time.perf_counter() - t0
    out["cells_run"] = len(done) + 1 + extra
    out["provenance"] = origin
    return out


def provenance() -> dict[str, Any]:
    """Where a result comes from: package version, git commit (and the package files changed since), library versions."""
    import platform
    import subprocess

    import scipy

    from .. import __version__
    from ..vision.opencv import opencv_version

    root = Path(__file__).resolve().parents[2]

    def git(*args: str) -> str | None:
        try:
            return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True).stdout
        except (OSError, subprocess.SubprocessError):
            return None

    commit = git("rev-parse", "HEAD")
    changed = git("status", "--porcelain", "--", "handeye")  # lines "XY path"
    return {"package_version": __version__, "git_commit": None if commit is None else commit.strip(),
            "uncommitted_package_files": None if changed is None else [line[3:] for line in changed.splitlines() if line.strip()],
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__, "opencv": opencv_version()}


#: The format tag of a study results file (:func:`save_results`).
RESULTS_FORMAT = "handeye-study-results/1"


def committed_results_path() -> Path:
    """Location of the committed results of the full preset: ``results/study_full.json`` of the repository.

    Written by ``python -m handeye study --full --save-results results/study_full.json`` (with ``--seed`` and
    ``--trials`` as recorded in the file); shipped in the package as ``handeye.results``, so an installed
    package finds it as an editable one does.
    """
    import importlib.resources

    return Path(str(importlib.resources.files("handeye.results") / "study_full.json"))


#: The seed the committed full study was run with (results/README.md).
COMMITTED_SEED = 1
#: The command that writes the committed file.
COMMITTED_COMMAND = f"python -m handeye study --full --seed {COMMITTED_SEED} --save-results results/study_full.json"
_RESULT_KEYS = ("preset", "trials", "seed", "nominal", "sweeps", "skipped", "realistic", "table1", "provenance")


def results_text(result: dict[str, Any]) -> str:
    """A study result as the text of a results file: JSON with the format tag, keys in a fixed order."""
    import json

    missing = [k for k in _RESULT_KEYS if k not in result]
    if missing:
        raise ValueError(f"`result`: expected a study result (run_study), got one without {', '.join(missing)}")
    return json.dumps({"format": RESULTS_FORMAT, **result}, indent=1, ensure_ascii=False) + "\n"


def save_results(result: dict[str, Any], path: str | Path) -> Path:
    """Write a study result (:func:`run_study`) to `path` as a results file (:func:`results_text`); returns the path."""
    p = Path(path)
    if not p.parent.is_dir():
        raise ValueError(f"`path`: expected a file in an existing folder, got {str(p)!r}")
    p.write_text(results_text(result), encoding="utf-8")
    return p


def load_results(path: str | Path | None = None) -> dict[str, Any]:
    """A study result read from a results file (default: the committed full study, :func:`committed_results_path`).

    Raises
    ------
    FileNotFoundError
        No file at `path` (with the command that writes one).
    ValueError
        The file is not a study results file of this format.
    """
    import json

    p = Path(path) if path is not None else committed_results_path()
    if not p.is_file():
        raise FileNotFoundError(f"`path`: expected a study results file, got {str(p)!r}, which "
                                + ("is a folder" if p.is_dir() else "does not exist")
                                + f"; write one with `python -m handeye study --full --seed {COMMITTED_SEED} --save-results {p}`")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"`path`: expected a study results file (JSON), got {str(p)!r}, which is not JSON: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != RESULTS_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"`path`: expected a study results file of format {RESULTS_FORMAT!r}, got {got!r} in {str(p)!r}")
    missing = [k for k in _RESULT_KEYS if k not in data]
    if missing:
        raise ValueError(f"`path`: the study results in {str(p)!r} lack {', '.join(missing)}")
    return {k: v for k, v in data.items() if k != "format"}


def study_row(result: dict[str, Any], *, method: str, factor: str | None = None, value: float | None = None) -> dict[str, Any]:
    """One method's row of a study result: at a sweep level (`factor` = `value`, the value in display units), or in the realistic cell.

    `factor` None gives the realistic cell; ``factor="nominal"`` the nominal cell (any factor at its nominal level).
    """
    if factor is None:
        rows = [r for r in result["realistic"] if r["method"] == method]
    else:
        if factor == "nominal":
            factor, value = "pixel_sigma_px", result["nominal"]["pixel_sigma_px"]
        if value is None:
            raise ValueError(f"`value`: expected a level of {factor!r} (display units), got None")
        rows = [r for r in result["sweeps"] if r["factor"] == factor and r["method"] == method and np.isclose(r["display_value"], value)]
    if not rows:
        levels = sorted({r["display_value"] for r in result["sweeps"] if r["factor"] == factor})
        raise ValueError(f"`method`, `factor`, `value`: no row for {method!r} at {factor} = {value!r} in this result "
                         f"(methods {', '.join(result.get('methods', STUDY_METHODS))}; levels of {factor}: {levels})")
    return rows[0]


#: The RMS quantities of a method's row compared by :func:`agreement`.
AGREEMENT_QUANTITIES = ("rotation_deg", "translation_mm", "task_mm")


def agreement(result: dict[str, Any], reference: dict[str, Any]) -> list[dict[str, Any]]:
    """Every point of `result` against the same point of `reference` (two study results; e.g. quick and full).

    A point is one statistic with its bootstrap 95 % interval: the RMS of each of
    :data:`AGREEMENT_QUANTITIES` per sweep level and method and in the realistic cell, and the
    medians of the Table 1 emulation, and the same RMS of the headline rows (:func:`run_headline_cell`)
    where both results have them.  For each: the difference and ``ratio`` = |difference| /
    root-sum-square of the two intervals' half-widths — at most 1 when the two agree within their
    combined 95 % interval (for independent estimates, ≈ 5 % of points exceed 1 by chance).
    Points missing from `reference` (a level it does not have) are skipped; a point with no
    interval (every trial failed) in either is compared only if both are None.
    """
    def key(r: dict[str, Any]) -> tuple:
        return (r["factor"], float(r["value"]), r["method"])

    ref_rows = {key(r): r for r in reference["sweeps"]}
    pairs = [(f"{r['factor']}={r['display_value']:g} {r['method']}", r, ref_rows[key(r)]) for r in result["sweeps"] if key(r) in ref_rows]
    ref_real = {r["method"]: r for r in reference["realistic"]}
    pairs += [(f"realistic {r['method']}", r, ref_real[r["method"]]) for r in result["realistic"] if r["method"] in ref_real]
    for cell in HEADLINE_CELLS:  # results written before the headline rows have none
        ref_head = {(r["method"], r["design"]): r for r in reference.get("headline", {}).get(cell, [])}
        pairs += [(f"{cell} {r['method']} {r['design']}", r, ref_head[(r["method"], r["design"])])
                  for r in result.get("headline", {}).get(cell, []) if (r["method"], r["design"]) in ref_head]
    points = [(where, q, "rms", a[q], b[q]) for where, a, b in pairs for q in AGREEMENT_QUANTITIES]
    points += [("table1", q, "median", result["table1"][q], reference["table1"][q]) for q in result["table1"]
               if isinstance(result["table1"][q], dict) and "median" in result["table1"][q] and q in reference["table1"]]
    out = []
    for where, quantity, stat, a, b in points:
        x, y, ca, cb = a[stat], b[stat], a[stat + "_ci"], b[stat + "_ci"]
        if x is None or y is None or ca is None or cb is None:
            ratio = 0.0 if (x is None) == (y is None) else float("inf")
            out.append({"where": where, "quantity": quantity, "statistic": stat, "value": x, "reference": y, "difference": None,
                        "allowed": None, "ratio": ratio})
            continue
        allowed = float(np.hypot((ca[1] - ca[0]) / 2, (cb[1] - cb[0]) / 2))
        d = x - y
        out.append({"where": where, "quantity": quantity, "statistic": stat, "value": x, "reference": y, "difference": d,
                    "allowed": allowed, "ratio": abs(d) / allowed if allowed > 0 else (0.0 if d == 0 else float("inf"))})
    return out


def table1_emulation(scene: Scene, noise: NoiseModel, *, trials: int, seed: int) -> dict[str, Any]:
    """What the paper's Table 1 check would print for the paper's design, next to the true error of X.

    The check: two more pure translations of the arm (as in Table 1, read back by the audit), camera
    motions A measured from fresh images, err = AX − XB with the estimated X; reported as the paper
    does, the largest |entry| of the rotation blocks and of the translation columns.  Also, per
    trial, the translation maximum over the rotation maximum (mm per unit entry), and the fractions
    of trials that print a translation as small as the paper's or a rotation entry as large.
    """
    rng = np.random.default_rng([seed, 7])
    design = translation_design(scene, 3)
    T_gripper2base_0 = design.Ts_gripper2base[0]
    moves = table1_gripper_moves(load_paper())  # the arm's moves behind Table 1, read back by the audit
    # B = T_gripper0→gripper1, a gripper-frame pure translation; the gripper after it: T_gripper2base_0 · B⁻¹
    Ms_gripper = [transform_from(R=np.eye(3), t=d) for d in moves]
    check = replace(design, name="table1 check",
                    Ts_gripper2base=np.stack([T_gripper2base_0] + [T_gripper2base_0 @ invert_transform(M) for M in Ms_gripper]))
    rot_max, trans_max, true_rot, true_trans = [], [], [], []
    for _ in range(trials):
        m = random_measurements(design, noise, rng=rng)
        X = run_method("paper", design=design, measurements=m)
        e = x_error(estimate=X, truth=design.T_gripper2cam)
        true_rot.append(np.degrees(np.linalg.norm(e[:3])))
        true_trans.append(np.linalg.norm(e[3:]))
        mc = random_measurements(check, noise, rng=rng)
        errs = [ax_xb_residual(AX=camera_motion_from_extrinsics(T_target2cam_before=mc.Ts_target2cam[0], T_target2cam_after=T) @ X,
                               XB=X @ M_gripper) for T, M_gripper in zip(mc.Ts_target2cam[1:], Ms_gripper)]
        rot_max.append(max(float(np.abs(err[:3, :3]).max()) for err in errs))
        trans_max.append(max(float(np.abs(err[:3, 3]).max()) for err in errs))
    boot = np.random.default_rng([seed, 98])
    q = lambda x: summarise_errors(x, rng=boot)  # noqa: E731 - the one error summary (median, p95, RMS, intervals)
    printed = claimed_table1_maxima(load_paper())
    rot_max, trans_max = np.array(rot_max), np.array(trans_max)
    return {"setting": "realistic", "check_max_rotation_entry": q(rot_max), "check_max_translation_mm": q(trans_max),
            "true_rotation_error_deg": q(true_rot), "true_translation_error_mm": q(true_trans),
            # the column's size per unit of the rotation entry, trial by trial: ≈ the board distance (mm) if the
            # camera motion's rotation noise, acting over the board distance, makes the translation column
            "check_translation_per_rotation_entry_mm": q(trans_max / rot_max),
            "fraction_translation_at_most_printed": float(np.mean(trans_max <= printed["max_translation_mm"])),
            "fraction_rotation_at_least_printed": float(np.mean(rot_max >= printed["max_rotation_entry"])),
            "paper_printed": printed}


def format_study(result: dict[str, Any]) -> str:
    """Plain-text summary: RMS rotation, then RMS translation, per factor level and method; the realistic cell, Table 1.

    The tables fit :data:`~handeye.core.console.WIDTH` columns (one quantity per table); the sentences wrap.
    """
    methods = list(STUDY_METHODS)
    widths = [max(len(m), 7) for m in methods]
    cells = list(dict.fromkeys((r["factor"], r["display_value"]) for r in result["sweeps"]))
    label = lambda f: f.replace("_rad", "_deg")  # noqa: E731 - the jitter is shown in degrees
    lines = [f"handeye study ({result['preset']}: {result['trials']} trials per point, seed {result['seed']})"]
    for quantity, title, digits in (("rotation_deg", "RMS rotation error of X (deg)", 3), ("translation_mm", "RMS translation error of X (mm)", 2)):
        lines += ["", f"{title}, one factor varied, the others nominal:",
                  f"{'factor':24s} {'value':>8s}" + "".join(f" {m:>{w}s}" for m, w in zip(methods, widths))]
        for factor, value in cells:
            rows = {r["method"]: r for r in result["sweeps"] if r["factor"] == factor and r["display_value"] == value}
            f = lambda r: "—" if r[quantity]["rms"] is None else f"{r[quantity]['rms']:.{digits}f}"  # noqa: E731
            lines.append(f"{label(factor):24s} {value:8g}" + "".join(f" {f(rows[m]):>{w}s}" for m, w in zip(methods, widths)))
    if result.get("skipped"):
        lines += ["", "levels skipped:"] + [f"{label(s['factor']):24s} {s['display_value']:8g} {s['reason']}" for s in result["skipped"]]
    lines += ["", "realistic cell (every source at once): " + ", ".join(
        f"{r['method']} {r['rotation_deg']['rms']:.3f}° / {r['translation_mm']['rms']:.2f} mm" for r in result["realistic"])]
    head = result.get("headline")
    if head:
        lines += ["", f"{head['method']} against the full-model bound (RMS / bound, bootstrap 95 % interval; "
                  f"{head['method']}: headline cells only, its cost per trial):"]
        ratio = lambda q: "—" if q["value"] is None else f"{q['value']:.2f} [{q['ci'][0]:.2f}, {q['ci'][1]:.2f}]"  # noqa: E731
        num = lambda x, f: "—" if x is None else format(x, f)  # noqa: E731
        for cell in HEADLINE_CELLS:
            for r in head.get(cell, []):
                lines.append(f"  {cell:9s} {r['design']:12s} rotation    {num(r['rotation_deg']['rms'], '.4f')}° "
                             f"(bound {num(r['rotation_bound_deg'], '.4f')}°, {ratio(r['rotation_rms_over_bound'])})"
                             + (f", {r['failures']} failed" if r["failures"] else ""))
                lines.append(f"  {'':9s} {'':12s} translation {num(r['translation_mm']['rms'], '.2f')} mm "
                             f"(bound {num(r['translation_bound_mm'], '.2f')} mm, {ratio(r['translation_rms_over_bound'])})")
    t = result["table1"]
    lines += ["", "Table 1 emulated (the paper's check on the paper's design, realistic noise):",
              f"  largest |rotation entry| of err: median {t['check_max_rotation_entry']['median']:.4f} (paper prints {t['paper_printed']['max_rotation_entry']})",
              f"  largest |translation| of err: median {t['check_max_translation_mm']['median']:.2f} mm (paper prints {t['paper_printed']['max_translation_mm']} mm)",
              f"  true error of X meanwhile: median {t['true_rotation_error_deg']['median']:.2f}°, {t['true_translation_error_mm']['median']:.1f} mm"]
    return fit_width("\n".join(lines))
