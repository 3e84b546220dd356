"""The plots of a real calibration (``handeye calibrate --plots DIR``, notebook 10).

Per-view reprojection residuals, the board's origin in its fixed frame for every method, and the frames with
the recommended X; each method in its :func:`~.style.method_style`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...core.setups import setup_named
from .canvas import format_axes3d, label_points, new_axes3d, new_figure, segments
from .drawing import plot_frame
from .style import method_style


def figure_calibration_residuals(result):
    """Per view: the PnP reprojection RMS and the recommended method's held-out reprojection RMS (px).

    Parameters
    ----------
    result : CalibrationResult
        What :func:`handeye.realdata.calibrate.calibrate_dataset` returns: its used views' PnP RMS (px) and
        the recommended method's held-out RMS per view (px).

    Returns
    -------
    fig : matplotlib.figure.Figure
        One bar pair per used view, outliers marked.
    """
    used = [v for v in result.views if v.used]
    best = result.best
    fig = new_figure(figsize=(max(6.0, 0.45 * len(used) + 2), 3.8), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    x = np.arange(len(used))
    pnp = np.array([v.reprojection_px for v in used], dtype=float)
    held = np.array(best.holdout_per_view_px, dtype=float)
    ax.bar(x - 0.2, pnp, width=0.4, color="0.6", label="PnP fit of the view itself")
    ax.bar(x + 0.2, held, width=0.4, color=method_style(best.name)["color"], label=f"held out, predicted by {best.name}")
    for k, v in enumerate(used):
        if v.holdout_flag:
            ax.annotate("outlier", (k + 0.2, held[k]), xytext=(0, 2), textcoords="offset points", ha="center", va="bottom",
                        fontsize=8, color="tab:red")
    top = np.nanmax(np.concatenate([pnp, held, [1e-9]]))
    ax.set_ylim(0, top * 1.3)  # headroom: the legend and the outlier marks sit above the tallest bar
    ax.set_xticks(x, [v.image for v in used], rotation=60, ha="right", rotation_mode="anchor", fontsize=8)  # relative names: unique
    ax.set_ylabel("reprojection RMS (px)")
    ax.set_xlabel("view (image file)")
    ax.legend(fontsize=8, loc="upper left", ncol=2, frameon=False)
    ax.set_title(f"{result.dataset.root.name}: per-view reprojection error")
    return fig


def figure_calibration_consistency(result):
    """The board's origin in its fixed frame, one point per view, for every method that ran (mm from the mean).

    The fixed frame is the setup's holder (the base for eye-in-hand, the gripper for eye-to-hand); consistent
    data and a right X put every view's point on one spot.

    Parameters
    ----------
    result : CalibrationResult
        What :func:`handeye.realdata.calibrate.calibrate_dataset` returns: every method's X, the views'
        extrinsics and robot poses (mm), the setup.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Two panels (x–y and x–z, mm), one colour and marker per method.
    """
    from ...realdata.calibrate import target_poses_in_holder

    used = [v for v in result.views if v.used]
    G = np.array(result.dataset.Ts_gripper2base)[[k for k, v in enumerate(result.views) if v.used]]
    Ws = np.stack([v.T_target2cam for v in used])
    fig = new_figure(figsize=(10, 4.2), layout="constrained")
    axes = [fig.add_subplot(1, 2, k + 1) for k in range(2)]
    for m in result.methods:
        if m.T_cam2mount is None:
            continue
        p = target_poses_in_holder(setup=result.setup, Ts_gripper2base=G, T_cam2mount=m.T_cam2mount, Ts_target2cam=Ws)[:, :3, 3]
        d = p - p.mean(axis=0)
        best = m.name == result.recommended
        style = method_style(m.name)
        kw = dict(color=style["color"], marker=style["marker"], s=30 if best else 14, linewidths=0.8,
                  label=f"{m.name} ({m.consistency_translation_mm:.1f} mm)" + (" — recommended" if best else ""), zorder=3 if best else 2)
        axes[0].scatter(d[:, 0], d[:, 1], **kw)
        axes[1].scatter(d[:, 0], d[:, 2], **kw)
    frame = setup_named(result.setup).holder
    for ax, (i, j) in zip(axes, (("x", "y"), ("x", "z"))):
        ax.set_xlabel(f"{i} − mean ({frame} frame, mm)")
        ax.set_ylabel(f"{j} − mean ({frame} frame, mm)")
        ax.axhline(0, color="0.8", linewidth=0.8)
        ax.axvline(0, color="0.8", linewidth=0.8)
        ax.set_aspect("equal", adjustable="datalim")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), title="RMS distance to the mean", title_fontsize=7)
    fig.suptitle(f"{result.dataset.root.name}: the board's origin in the {frame} frame, one point per view (consistent data: one spot)")
    return fig


def figure_calibration_frames(result):
    """3D view: base, the gripper at every used view, the camera (recommended X) and the board's mean pose.

    Parameters
    ----------
    result : CalibrationResult
        What :func:`handeye.realdata.calibrate.calibrate_dataset` returns: the recommended X, the used views'
        robot poses and extrinsics (mm), the setup.

    Returns
    -------
    fig : matplotlib.figure.Figure
        One 3D axes, mm; the camera drawn at every view for eye-in-hand, once for eye-to-hand.
    """
    from ...realdata.calibrate import target_poses_in_holder, mean_transform

    used_idx = [k for k, v in enumerate(result.views) if v.used]
    G = np.array(result.dataset.Ts_gripper2base)[used_idx]
    T = result.best.T_cam2mount
    Ws = np.stack([result.views[k].T_target2cam for k in used_idx])
    fig = new_figure(figsize=(7.5, 6.5))
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.05)
    ax = new_axes3d(fig, 1, 1, 1)
    plot_frame(np.eye(4), "", ax=ax, length=150)
    pts = [np.zeros(3)]
    board = mean_transform(target_poses_in_holder(setup=result.setup, Ts_gripper2base=G, T_cam2mount=T, Ts_target2cam=Ws))
    setup = setup_named(result.setup)
    Ts_cam2base = list(setup.cameras_in_base(Ts_gripper2base=G, T_cam2mount=T))
    for k, (g, cam) in enumerate(zip(G, Ts_cam2base)):
        plot_frame(g, "", ax=ax, length=50)
        if setup.camera_on_gripper or k == 0:  # a camera on the base is drawn once
            plot_frame(cam, "", ax=ax, length=40)
        pts += [g[:3, 3], cam[:3, 3]]
    T_target2base = setup.targets_in_base(Ts_gripper2base=G[:1], T_target2holder=board)[0]  # at the first view
    plot_frame(T_target2base, "", ax=ax, length=80)
    pts.append(T_target2base[:3, 3])
    format_axes3d(ax, np.array(pts))
    ax.view_init(elev=20, azim=-60)
    axes_ = [segments(np.stack([F[:3, 3], F[:3, 3] + 50 * F[:3, k]]), 4) for F in [*G, *Ts_cam2base] for k in range(3)]
    label_points(ax, np.stack([np.zeros(3), G[0][:3, 3], Ts_cam2base[0][:3, 3], T_target2base[:3, 3]]),
                 ["base", "gripper (first view)", "camera (first view)", "board (mean)"], avoid=np.vstack(axes_), fontsize=9)
    ax.set_title(f"{result.dataset.root.name}: frames with {result.recommended}'s X (mm)")
    return fig


def write_calibration_plots(result, outdir: str | Path) -> list[Path]:
    """``calibrate --plots DIR``: the residuals, the board-in-fixed-frame scatter and the frames, as PNG.

    Parameters
    ----------
    result : CalibrationResult
        What :func:`handeye.realdata.calibrate.calibrate_dataset` returns (views, methods, data set, setup).
    outdir : str or Path
        The folder (created if missing).

    Returns
    -------
    list of Path
        ``calibration_residuals.png``, ``calibration_consistency.png``, ``calibration_frames.png`` in `outdir`.
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in (("residuals", figure_calibration_residuals), ("consistency", figure_calibration_consistency),
                        ("frames", figure_calibration_frames)):
        p = outdir / f"calibration_{name}.png"
        build(result).savefig(p, format="png", dpi=100, metadata={"Software": None})
        paths.append(p)
    return paths
