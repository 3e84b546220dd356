"""A study result after the sweep: its results file, its rows, its drift check and its text summary.

* :func:`provenance`, :func:`results_text`, :func:`save_results`, :func:`load_results` and
  :func:`committed_results_path`: the results file (``results/study_full.json``, format
  :data:`RESULTS_FORMAT`) and where a result comes from;
* :func:`study_row`: one method's row at a sweep level or in the realistic cell;
* :func:`agreement`: the drift check — every statistic of one result against the same statistic
  of another, within their combined bootstrap 95 % intervals;
* :func:`format_study`: the plain-text summary ``python -m handeye study`` prints.

The sweep that makes a result is :func:`handeye.experiments.study.run_study`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..core.console import fit_width
from .study_cells import HEADLINE_CELLS, STUDY_METHODS


def provenance() -> dict[str, Any]:
    """Where a result comes from: package version, git commit (and the package files changed since), library versions.

    Returns
    -------
    dict
        ``{"package_version", "git_commit", "uncommitted_package_files", "python", "numpy", "scipy",
        "opencv"}``; the git entries None outside a git checkout.
    """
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

    Returns
    -------
    Path
        The file inside the installed package ``handeye.results``.
    """
    import importlib.resources

    return Path(str(importlib.resources.files("handeye.results") / "study_full.json"))


#: The seed the committed full study was run with (results/README.md).
COMMITTED_SEED = 1
#: The command that writes the committed file.
COMMITTED_COMMAND = f"python -m handeye study --full --seed {COMMITTED_SEED} --save-results results/study_full.json"
_RESULT_KEYS = ("preset", "trials", "seed", "nominal", "sweeps", "skipped", "realistic", "table1", "provenance")


def results_text(result: dict[str, Any]) -> str:
    """A study result as the text of a results file: JSON with the format tag, keys in a fixed order.

    Parameters
    ----------
    result : dict
        A study result (:func:`~handeye.experiments.study.run_study`).

    Returns
    -------
    str
        ``{"format": RESULTS_FORMAT, **result}`` as indented JSON, ending in a newline.
    """
    import json

    missing = [k for k in _RESULT_KEYS if k not in result]
    if missing:
        raise ValueError(f"`result`: expected a study result (run_study), got one without {', '.join(missing)}")
    return json.dumps({"format": RESULTS_FORMAT, **result}, indent=1, ensure_ascii=False) + "\n"


def save_results(result: dict[str, Any], path: str | Path) -> Path:
    """Write a study result to `path` as a results file (:func:`results_text`).

    Parameters
    ----------
    result : dict
        A study result (:func:`~handeye.experiments.study.run_study`).
    path : str or Path
        The file to write, in an existing folder.

    Returns
    -------
    Path
        The path written.
    """
    p = Path(path)
    if not p.parent.is_dir():
        raise ValueError(f"`path`: expected a file in an existing folder, got {str(p)!r}")
    p.write_text(results_text(result), encoding="utf-8")
    return p


def load_results(path: str | Path | None = None) -> dict[str, Any]:
    """A study result read from a results file (default: the committed full study, :func:`committed_results_path`).

    Parameters
    ----------
    path : str or Path, optional
        A results file written by :func:`save_results`.

    Returns
    -------
    dict
        The study result, without the format tag.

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
    """One method's row of a study result: at a sweep level, in the nominal cell or in the realistic cell.

    Parameters
    ----------
    result : dict
        A study result (:func:`~handeye.experiments.study.run_study` or :func:`load_results`).
    method : str
        A method of the result (:data:`~handeye.experiments.study_cells.STUDY_METHODS`).
    factor : str, optional
        The factor swept; None gives the realistic cell, ``"nominal"`` the nominal cell (any factor
        at its nominal level).
    value : float, optional
        The factor's level in display units (degrees for the jitter); needed with a factor other
        than ``"nominal"``.

    Returns
    -------
    dict
        The row (summaries of the rotation, translation and task errors, failures, bounds).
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

    A point is one statistic with its bootstrap 95 % interval [1]_: the RMS of each of
    :data:`AGREEMENT_QUANTITIES` per sweep level and method and in the realistic cell, and the
    medians of the Table 1 emulation, and the same RMS of the headline rows
    (:func:`~handeye.experiments.study.run_headline_cell`) where both results have them.  For each:
    the difference and ``ratio`` = |difference| / root-sum-square of the two intervals'
    half-widths — at most 1 when the two agree within their combined 95 % interval (for
    independent estimates, ≈ 5 % of points exceed 1 by chance).  Points missing from `reference`
    (a level it does not have) are skipped; a point with no interval (every trial failed) in
    either is compared only if both are None.

    Parameters
    ----------
    result, reference : dict
        Two study results (:func:`~handeye.experiments.study.run_study` or :func:`load_results`).

    Returns
    -------
    list of dict
        One per point: ``{"where", "quantity", "statistic", "value", "reference", "difference",
        "allowed", "ratio"}`` (``allowed``: the root-sum-square half-width, in the quantity's unit).

    References
    ----------
    .. [1] B. Efron, "Bootstrap methods: another look at the jackknife," *The Annals of Statistics*,
       vol. 7, no. 1, pp. 1–26, 1979.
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


def format_study(result: dict[str, Any]) -> str:
    """Plain-text summary: RMS rotation, then RMS translation, per factor level and method; the realistic cell, Table 1.

    The tables fit :data:`~handeye.core.console.WIDTH` columns (one quantity per table); the sentences wrap.

    Parameters
    ----------
    result : dict
        A study result (:func:`~handeye.experiments.study.run_study` or :func:`load_results`).

    Returns
    -------
    str
        The text ``python -m handeye study`` prints (no final newline).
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
