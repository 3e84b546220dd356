"""Figures 5–6: the accuracy study's error against each factor, per method, with bootstrap bands.

:func:`figure_study` draws a study result (:func:`handeye.experiments.study.run_study`, or the committed
results read by ``study.load_results``); :data:`FACTOR_AXES` labels each factor's axis with its unit.
"""

from __future__ import annotations

import numpy as np

from ...paper.data import PAPER_MOVES_MM
from .canvas import line_handle, log_ticks, max_n_locator, new_figure
from .style import method_style

#: The study's factors on the axes: (label with unit, scale from the study's display value).
FACTOR_AXES = {
    "pixel_sigma_px": ("corner noise σ (px per coordinate)", 1.0),
    "move_scale": (f"move length (× the paper's {' / '.join(f'{m:g}' for m in PAPER_MOVES_MM)} mm)", 1.0),
    "board_distance_mm": ("board distance at position A (mm)", 1.0),
    "touch_sigma_mm": ("touch error σ (mm per axis)", 1.0),
    "repeatability_sigma_mm": ("arm repeatability σ (mm per axis)", 1.0),
    "jitter_sigma_rad": ("orientation jitter σ (deg per axis)", 1.0),
    "focal_error": ("focal-length error (% of f)", 100.0),
    "principal_point_error_px": ("principal-point error (px)", 1.0),
    "k1_error": ("k1 error (dimensionless)", 1.0),
    "n_images": ("images per design (count)", 1.0),
}


def _short_reason(reason: str) -> str:
    """The last clause of a skip reason, without its example (``… (e.g. …)``)."""
    return reason.split(": ")[-1].split(" (e.g.")[0]


def figure_study(result: dict, *, quantity: str = "rotation_deg"):
    """Error against each factor of the study, per method, with bootstrap 95 % bands (RMS).

    One panel per factor (others at their nominal value, dotted line); each method in its
    :func:`~.style.method_style`, the legend in an empty panel (or below); sweep points the study skipped
    are marked on the axis with the reason.

    Parameters
    ----------
    result : dict
        A study result (:func:`handeye.experiments.study.run_study`, or ``study.load_results``): ``sweeps``
        (factor, value, method, RMS and its interval), ``nominal``, ``skipped``, ``trials``, ``preset``.
    quantity : {"rotation_deg", "translation_mm", "task_mm"}
        What is plotted: the rotation error of X (deg), its translation error (mm) or the task error (mm).

    Returns
    -------
    fig : matplotlib.figure.Figure

    References
    ----------
    .. [1] Efron, B. (1979). "Bootstrap methods: another look at the jackknife." The Annals of Statistics 7(1),
       1–26.
    """
    factors = list(dict.fromkeys(r["factor"] for r in result["sweeps"]))
    methods = list(dict.fromkeys(r["method"] for r in result["sweeps"]))
    designs = {r["method"]: r.get("design") for r in result["sweeps"]}
    ncols = 4
    nrows = int(np.ceil((len(factors) + 1) / ncols))
    fig = new_figure(figsize=(4.2 * ncols, 3.3 * nrows), layout="constrained")
    unit = "deg" if quantity == "rotation_deg" else "mm"
    what = {"rotation_deg": "rotation error", "translation_mm": "translation error", "task_mm": "task error"}[quantity]
    for k, factor in enumerate(factors):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        label, scale = FACTOR_AXES.get(factor, (factor, 1.0))
        shown = []
        for method in methods:
            rows = [r for r in result["sweeps"] if r["factor"] == factor and r["method"] == method and r[quantity]["rms"] is not None]
            if not rows:
                continue
            style = method_style(method)
            x = np.array([r["display_value"] for r in rows], dtype=float) * scale
            y = np.array([r[quantity]["rms"] for r in rows])
            lo = np.array([r[quantity]["rms_ci"][0] for r in rows])
            hi = np.array([r[quantity]["rms_ci"][1] for r in rows])
            ax.plot(x, y, "-", color=style["color"], marker=style["marker"], markersize=4, linewidth=1.3)
            ax.fill_between(x, lo, hi, color=style["color"], alpha=0.15, linewidth=0)
            shown += [lo, hi]
        nominal = result["nominal"][factor]
        ax.axvline((np.degrees(nominal) if factor.endswith("_rad") else nominal) * scale, color="0.5", linestyle=":", linewidth=1)
        skipped = [s for s in result.get("skipped", []) if s["factor"] == factor]
        for s in skipped:
            ax.axvline(s["display_value"] * scale, color="0.8", linestyle="-", linewidth=5, alpha=0.6, zorder=0)
        if skipped:
            values = ", ".join(f"{s['display_value'] * scale:g}" for s in skipped)
            label += f"\n(grey: not run at {values}, {_short_reason(skipped[0]['reason'])})"
        ax.set_yscale("log")
        if shown:
            log_ticks(ax, np.concatenate(shown))
        ax.xaxis.set_major_locator(max_n_locator(nbins=5, steps=[1, 2, 2.5, 5, 10], integer=factor == "n_images"))
        ax.set_xlabel(label, fontsize=9)
        ax.set_ylabel(f"RMS {what} ({unit})", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, which="major", color="0.92", linewidth=0.6)
    handles = [line_handle(color=method_style(m)["color"], marker=method_style(m)["marker"], markersize=5, linewidth=1.3,
                      label=f"{m} ({designs[m]} design)" if designs.get(m) else m) for m in methods]
    handles.append(line_handle(color="0.5", linestyle=":", linewidth=1, label="nominal value of the factor"))
    if len(factors) % ncols:
        lax = fig.add_subplot(nrows, ncols, len(factors) + 1)
        lax.axis("off")
        lax.legend(handles=handles, loc="center", fontsize=8, frameon=False, title="method (design it runs on)", title_fontsize=8)
    else:
        fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"{what.capitalize()} of X against each factor (others nominal, dotted line); {result['trials']} trials per point, "
                 f"bands: bootstrap 95 % CI — {result['preset']} study")
    return fig


#: Figures drawn from the accuracy study (name → plotted quantity).
STUDY_FIGURES = {"fig5_study_rotation": "rotation_deg", "fig6_study_translation": "translation_mm"}
