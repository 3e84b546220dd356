"""Reading the achievable-accuracy table: advice per image budget and goal, display rows, the text table.

Everything here takes a result of :func:`~handeye.experiments.planning_table.achievable_table` and
computes nothing new: :func:`advice_by_goal` (and :func:`advice_rows`) picks the best protocol and
estimator per budget and goal; :func:`table_rows` and :func:`share_rows` are the rows notebook 09
shows; :func:`efficiency_range`, :func:`bound_coverage` and :func:`translations_against_rotations`
are the numbers its prose quotes; :func:`format_achievable` is the text ``python -m handeye
achievable`` prints.  Intervals are the table's bootstrap 95 % intervals [1]_, bounds its
full-model Cramér–Rao bounds.  Every name is reachable from :mod:`handeye.experiments.planning` too.

References
----------
.. [1] B. Efron, "Bootstrap methods: another look at the jackknife," *The Annals of Statistics*,
   vol. 7, no. 1, pp. 1–26, 1979.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core.console import fit_width
from .planning_table import ROTATION_VIEWS


def format_achievable(result: dict[str, Any]) -> str:
    """Plain-text achievable-accuracy table: per cell, the bound and each estimator's RMS (deg / mm).

    Each protocol's name has a line of its own and its numbers the line below, so that the table fits
    :data:`~handeye.core.console.WIDTH` columns without cutting a name; the sentences above it wrap.

    Parameters
    ----------
    result : dict
        An achievable-accuracy table (:func:`~handeye.experiments.planning_table.achievable_table`).

    Returns
    -------
    str
        The text (no final newline).
    """
    s = result["settings"]
    lines = [f"handeye achievable — {s['trials']} trials per row, seed {s['seed']}; X is the paper's X (gripper → camera)",
             "RMS rotation error (deg) / RMS translation error (mm); bound: the full-model Cramér–Rao bound",
             "(every noise source); best OpenCV: the lowest RMS rotation of OpenCV's seven solvers;",
             "— : the method does not apply to the design", ""]
    fmt = lambda m: "—" if m is None or m["rotation_deg"]["rms"] is None else f"{m['rotation_deg']['rms']:.3f} / {m['translation_mm']['rms']:.2f}"  # noqa: E731
    for cell, entry in result["cells"].items():
        lines += [f"{cell} noise:", "  protocol (its numbers on the line below)",
                  f"  {'images':>6s} {'bound':>15s} {'ba_full':>15s} {'best OpenCV':>24s} {'paper':>15s}  largest share"]
        for row in entry["rows"]:
            ms = row["methods"]
            b = row["bound"]
            best = row["best_opencv"]
            cv = "—" if best is None else f"{best} {fmt(ms[best])}"
            top = max(row["shares"], key=lambda k: row["shares"][k]["rotation"])
            lines += [f"  {row['protocol']}",
                      f"  {row['images']:6d} {b['rotation_deg']:6.3f} / {b['translation_mm']:6.2f} {fmt(ms.get('ba_full')):>15s} "
                      f"{cv:>24s} {fmt(ms.get('paper')):>15s}  {top} {100 * row['shares'][top]['rotation']:.0f} %"]
        lines.append("")
    lines.append(f"computed in {result['seconds']:.0f} s")
    return fit_width("\n".join(lines))


#: The goals of the advice: the quantity of a result compared (a key of a method's summary).
GOALS = {"rotation of X": "rotation_deg", "translation of X": "translation_mm", "task near the board": "task_mm"}


def advice_by_goal(cell: dict[str, Any]) -> list[dict[str, Any]]:
    """The best protocol and estimator per image budget and goal, from one cell of :func:`achievable_table`.

    For every budget (the image counts of the cell's rows) and every goal of :data:`GOALS`: among the
    rows with at most that many images and every method that ran on them, the lowest Monte Carlo RMS —
    overall, among pure-translation protocols and among rotation designs — with its bootstrap
    interval, and ``ratio``: the best translation protocol's RMS over the best rotation design's.

    Parameters
    ----------
    cell : dict
        One cell of the table, ``result["cells"][name]`` (its ``rows``).

    Returns
    -------
    list of dict
        Per budget and goal: ``{"budget", "goal", "best", "best_translations", "best_rotations",
        "ratio"}``, each best ``{"protocol", "method", "images", "rms", "rms_ci"}`` or None.
    """
    options = [(row, name, summ) for row in cell["rows"] for name, summ in row["methods"].items()]
    out = []
    for budget in sorted({row["images"] for row in cell["rows"]}):
        for goal, key in GOALS.items():
            t, r = (_best_option(options, budget=budget, key=key, kind=k) for k in ("translations", "rotations"))
            out.append({"budget": budget, "goal": goal, "best": _best_option(options, budget=budget, key=key, kind=None),
                        "best_translations": t, "best_rotations": r, "ratio": (t["rms"] / r["rms"]) if (t and r) else None})
    return out


def _best_option(options: list[tuple], *, budget: int, key: str, kind: str | None) -> dict[str, Any] | None:
    """The (row, method) of `options` with the lowest RMS of `key` within `budget` images (and of `kind`, if given)."""
    cands = [(row, name, s[key]) for row, name, s in options
             if row["images"] <= budget and (kind is None or row["kind"] == kind) and s[key]["rms"] is not None]
    if not cands:
        return None
    row, name, stat = min(cands, key=lambda c: c[2]["rms"])
    return {"protocol": row["protocol"], "method": name, "images": row["images"], "rms": stat["rms"], "rms_ci": stat["rms_ci"]}


def _rms_ci(stat: dict[str, Any]) -> str:
    """``rms [low, high]`` of a :func:`~handeye.experiments.trials.summarise_errors` summary, 3 significant figures."""
    if stat["rms"] is None:
        return "—"
    lo, hi = stat["rms_ci"] if stat["rms_ci"] else (np.nan, np.nan)
    return f"{stat['rms']:.3g} [{lo:.3g}, {hi:.3g}]"


def table_rows(result: dict[str, Any], cell: str, *, quantity: str = "rotation_deg") -> list[dict[str, Any]]:
    """One cell of :func:`achievable_table` as display rows: the bound, then each estimator's RMS [95 % interval].

    `quantity` is ``rotation_deg``, ``translation_mm`` or ``task_mm`` (the bound is shown for the first two).
    Columns: protocol, images, bound, ba_full, ba_full / bound, best OpenCV (name and RMS), paper, centroid.

    Parameters
    ----------
    result : dict
        An achievable-accuracy table (:func:`~handeye.experiments.planning_table.achievable_table`).
    cell : str
        A noise cell of `result` (``"nominal"``, ``"realistic"``).
    quantity : {"rotation_deg", "translation_mm", "task_mm"}
        The quantity shown (a value of :data:`GOALS`).

    Returns
    -------
    list of dict of str → str
        One row per protocol, the numbers formatted to 3 significant figures ("—" where none).
    """
    if quantity not in GOALS.values():
        raise ValueError(f"`quantity`: expected one of {', '.join(GOALS.values())}, got {quantity!r}")
    out = []
    for row in result["cells"][cell]["rows"]:
        ms = row["methods"]
        bound = row["bound"].get(quantity)
        best = row["best_opencv"]
        full = ms["ba_full"][quantity]
        out.append({"protocol": row["protocol"], "images": row["images"], "bound": "—" if bound is None else f"{bound:.3g}",
                    "ba_full": _rms_ci(full),
                    "ba_full / bound": "—" if bound is None or full["rms"] is None else f"{full['rms'] / bound:.2f}",
                    "best OpenCV": "—" if best is None else f"{best} {_rms_ci(ms[best][quantity])}",
                    "paper": _rms_ci(ms["paper"][quantity]) if "paper" in ms else "—",
                    "centroid": _rms_ci(ms["centroid"][quantity]) if "centroid" in ms else "—"})
    return out


def share_rows(result: dict[str, Any], cell: str) -> list[dict[str, Any]]:
    """Each row's variance shares of the full-model bound, in % (rotation / translation), one column per source.

    The shares are :func:`~handeye.calibration.full_model.variance_shares`: each source's term of the
    bound's covariance, its trace over the rotation (translation) block; a column sums to 100 %.

    Parameters
    ----------
    result, cell : dict, str
        The table and the noise cell whose shares are shown (as for :func:`table_rows`).

    Returns
    -------
    list of dict of str → str
        ``{"protocol", <source>: "rotation % / translation %", …}`` per row.
    """
    return [{"protocol": row["protocol"], **{src: f"{100 * v['rotation']:.0f} / {100 * v['translation']:.0f}" for src, v in row["shares"].items()}}
            for row in result["cells"][cell]["rows"]]


def advice_rows(result: dict[str, Any], cell: str) -> list[dict[str, Any]]:
    """:func:`advice_by_goal` of one cell as display rows: per budget and goal, the best of each kind, ``rms [95 % interval]``.

    Parameters
    ----------
    result, cell
        The table and the noise cell whose advice is shown (as for :func:`table_rows`).

    Returns
    -------
    list of dict
        ``{"budget", "goal", "best translation-only", "best rotation design", "ratio"}`` per budget and
        goal (the ratio rounded to 2 decimals, None where a kind has no option).
    """
    def fmt(o: dict[str, Any] | None) -> str:
        if o is None:
            return "—"
        lo, hi = o["rms_ci"]
        return f"{o['protocol'].split(':')[0]}, {o['method']}: {o['rms']:.3g} [{lo:.3g}, {hi:.3g}]"

    return [{"budget": a["budget"], "goal": a["goal"], "best translation-only": fmt(a["best_translations"]),
             "best rotation design": fmt(a["best_rotations"]), "ratio": None if a["ratio"] is None else round(a["ratio"], 2)}
            for a in advice_by_goal(result["cells"][cell])]


def efficiency_range(result: dict[str, Any], cell: str, method: str = "ba_full") -> dict[str, tuple[float, float]]:
    """The smallest and largest ``RMS / bound`` of `method` over the rows of one cell.

    Parameters
    ----------
    result, cell
        The table and the noise cell whose rows are compared with their bounds (as for :func:`table_rows`).
    method : str
        A method of the table's rows (rows without it are left out).

    Returns
    -------
    dict of str → (float, float)
        ``{"rotation": (min, max), "translation": (min, max)}`` of the Monte Carlo RMS over the bound.
    """
    out = {}
    for q, key in (("rotation", "rotation_deg"), ("translation", "translation_mm")):
        r = [row["methods"][method][key]["rms"] / row["bound"][key] for row in result["cells"][cell]["rows"] if method in row["methods"]]
        out[q] = (float(min(r)), float(max(r)))
    return out


def bound_coverage(result: dict[str, Any], cell: str, method: str = "ba_full") -> list[dict[str, Any]]:
    """Where the bootstrap 95 % interval of `method`'s RMS misses the full-model bound, in one cell (rotation and translation).

    One entry per miss: protocol, quantity, the interval and the bound.  An efficient estimator misses
    it in about 5 % of the intervals by chance (each is a 95 % interval).

    Parameters
    ----------
    result, cell
        The table and the noise cell whose intervals are checked (as for :func:`table_rows`).
    method : str
        A method every row of the cell ran.

    Returns
    -------
    list of dict
        ``{"protocol", "quantity", "interval", "bound"}`` per miss (deg or mm).
    """
    out = []
    for row in result["cells"][cell]["rows"]:
        for key in ("rotation_deg", "translation_mm"):
            lo, hi = row["methods"][method][key]["rms_ci"]
            b = row["bound"][key]
            if not lo <= b <= hi:
                out.append({"protocol": row["protocol"], "quantity": key, "interval": (lo, hi), "bound": b})
    return out


def translations_against_rotations(result: dict[str, Any], cell: str, *, views: int = 6) -> dict[str, float]:
    """How far the translation protocols stay behind the `views`-view rotation design in one cell (factors > 1: worse).

    ``bound_rotation`` / ``bound_translation``: the best ≤ 4-image translation protocol's bound over the
    rotation design's; ``paper_rotation`` / ``paper_translation``: the paper's method on the paper's
    protocol over ``ba_full`` on the rotation design (Monte Carlo RMS); ``paper_ba_full_*``: ``ba_full`` on
    the paper's protocol over the same.

    Parameters
    ----------
    result, cell
        The table and the noise cell compared (as for :func:`table_rows`).
    views : int
        Views of the rotation design compared against (one of
        :data:`~handeye.experiments.planning_table.ROTATION_VIEWS`).

    Returns
    -------
    dict
        The six factors above, the best translation protocol's label, and the two bounds compared,
        ``(deg, mm)`` each.
    """
    rows = result["cells"][cell]["rows"]
    paper = rows[0]
    t4 = next(r for r in rows if r["protocol"].startswith("best translations ≤ 4"))
    rot = next((r for r in rows if r["kind"] == "rotations" and r["images"] == views), None)
    if rot is None:
        raise ValueError(f"`views`: expected one of the table's rotation designs {ROTATION_VIEWS}, got {views!r}")
    mc = lambda r, m, k: r["methods"][m][k]["rms"]  # noqa: E731
    return {"bound_rotation": t4["bound"]["rotation_deg"] / rot["bound"]["rotation_deg"],
            "bound_translation": t4["bound"]["translation_mm"] / rot["bound"]["translation_mm"],
            "paper_rotation": mc(paper, "paper", "rotation_deg") / mc(rot, "ba_full", "rotation_deg"),
            "paper_translation": mc(paper, "paper", "translation_mm") / mc(rot, "ba_full", "translation_mm"),
            "paper_ba_full_rotation": mc(paper, "ba_full", "rotation_deg") / mc(rot, "ba_full", "rotation_deg"),
            "paper_ba_full_translation": mc(paper, "ba_full", "translation_mm") / mc(rot, "ba_full", "translation_mm"),
            "best_translations": t4["protocol"], "bound_best_translations": (t4["bound"]["rotation_deg"], t4["bound"]["translation_mm"]),
            "bound_rotations": (rot["bound"]["rotation_deg"], rot["bound"]["translation_mm"])}
