"""The paper's figures, regenerated (the only module that imports matplotlib).

* Figure 1 — the frames base, gripper (end-effector), camera, board and the transforms between them;
* Figure 2 — the arm's kinematic model with its D-H link frames;
* Figure 3 — a photograph in the paper; here the simulated camera's rendered view at position A
  and the arm in the scene;
* Figure 4 — the extrinsics: board poses W1–W3 in the camera frame, from the printed values and
  from the simulation, side by side;
* Figures 5–6 — the accuracy study (:func:`figure_study`), and the plots of a real calibration
  (``calibrate --plots``, notebook 10).

Every plot that shows a hand-eye method draws it with :func:`method_style` (one colour and one
marker per method name, :data:`METHOD_COLOURS`, :data:`METHOD_MARKERS`), so a method looks the same
in every figure.  Legends sit outside the data (below the axes, in an empty panel, or beside them);
every axis names its unit.  :func:`write_figures` writes each as PNG and SVG with identical bytes on
every run (fixed SVG hash salt, no dates or software stamps in the metadata).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.setups import SETUPS, setup_named
from ..core.transforms import invert_transform, rotation_from_matrix, transform_from
from ..core.validation import Array
from ..experiments.simulate import SimulationConfig, simulate_protocol
from ..paper.data import PAPER_MOVES_MM
from ..world.camera import Checkerboard
from ..world.robot import link_frames
from ..world.scene import Scene, paper_scene, true_extrinsics

#: Seed of the simulated data drawn in Figures 3 and 4.
FIGURE_SEED = 20261213

_AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")

#: One colour per hand-eye method, used by every figure that shows methods: warm colours for the
#: translation designs (the paper's kind), cool ones for OpenCV's rotation-design solvers, green
#: for the reprojection bundle adjustment, black for the full-model bundle adjustment.
METHOD_COLOURS = {
    "paper": "#d62728", "paper_polar": "#ff9896", "procrustes": "#e7ba52", "centroid": "#ff7f0e",
    "ba_translation": "#8c564b", "ba_reprojection": "#2ca02c", "ba_full": "#000000",
    "tsai": "#17becf", "park": "#1f77b4", "horaud": "#9467bd", "andreff": "#bcbd22",
    "daniilidis": "#7f7f7f", "shah": "#393b79", "li": "#e377c2",
}
#: One marker per method (a second cue where colours are close or lines overlap, e.g. tsai and park).
METHOD_MARKERS = {
    "paper": "o", "paper_polar": "v", "procrustes": "P", "centroid": "s", "ba_translation": "D",
    "ba_reprojection": "^", "ba_full": "*", "tsai": "x", "park": "o", "horaud": "<", "andreff": ">",
    "daniilidis": "d", "shah": "h", "li": "p",
}
_UNKNOWN_METHOD = {"color": "0.45", "marker": "."}


def method_style(name: str) -> dict[str, str]:
    """The colour and marker every figure uses for method `name` (grey dots for a name not in :data:`METHOD_COLOURS`)."""
    if name not in METHOD_COLOURS:
        return dict(_UNKNOWN_METHOD)
    return {"color": METHOD_COLOURS[name], "marker": METHOD_MARKERS[name]}


def _figure(**kwargs):
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def _axes3d(fig, *args):
    return fig.add_subplot(*args, projection="3d")


def plot_frame(T_frame2world: Array, label: str, *, ax=None, length: float = 100.0):
    """Draw a frame's x, y, z axes (red, green, blue) at its origin, with a label, on `ax` (a new 3D axes if None); returns `ax`.

    An empty `label` draws no text (the figures place their labels apart with :func:`label_points`).
    """
    ax = ax if ax is not None else _axes3d(_figure(), 1, 1, 1)
    o = T_frame2world[:3, 3]
    for k in range(3):
        d = T_frame2world[:3, k] * length
        ax.quiver(o[0], o[1], o[2], d[0], d[1], d[2], color=_AXIS_COLOURS[k], linewidth=1.5, arrow_length_ratio=0.15)
    if label:
        ax.text(o[0], o[1], o[2], f"  {label}", fontsize=9)
    return ax


def plot_board(T_target2world: Array, board: Checkerboard, *, ax=None, color: str = "k", label: str | None = None, linestyle: str = "-"):
    """Draw the board's squares area as an outline and mark its origin, on `ax` (a new 3D axes if None); returns `ax`."""
    ax = ax if ax is not None else _axes3d(_figure(), 1, 1, 1)
    x0, x1, y0, y1 = board.checker_extent
    outline = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0], [x0, y0, 0]], dtype=float)
    pts = outline @ T_target2world[:3, :3].T + T_target2world[:3, 3]
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=color, linestyle=linestyle, label=label)
    o = T_target2world[:3, 3]
    ax.scatter([o[0]], [o[1]], [o[2]], color=color, s=12)
    return ax


def _format_axes3d(ax, points: Array, *, nbins: int = 4, zoom: float = 1.0) -> None:
    """Equal aspect around `points` (n, 3) in mm, at most `nbins` ticks per axis (no overlapping labels), units on the axes."""
    from matplotlib.ticker import MaxNLocator

    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1.0) * 1.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))
    ax.tick_params(labelsize=8, pad=1)
    ax.set_xlabel("x (mm)", labelpad=2)
    ax.set_ylabel("y (mm)", labelpad=2)
    ax.set_zlabel("z (mm)", labelpad=2)



_OFFSET_DIRECTIONS = [(np.cos(a), np.sin(a)) for a in np.radians([45, 135, -45, -135, 0, 180, 90, -90])]


def _segments(points: Array, n: int = 12) -> Array:
    """`n` points along each segment of the polyline `points` (m, 3): obstacles for :func:`label_points`."""
    points = np.asarray(points, dtype=float)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.concatenate([a + t * (b - a) for a, b in zip(points[:-1], points[1:])])


def label_points(ax, points: Array, labels: list[str], *, avoid: Array | None = None, fontsize: float = 9,
                 radius_pt: float = 14.0, color: str = "k") -> None:
    """Label 3D points (n, 3) on a 3D axes, each label pushed to the side where it overlaps no other label or point.

    Call it after the limits and the view are set: the points (and the extra points `avoid`, shape
    (m, 3), e.g. samples along the drawn lines) are projected with the axes' current view, then each
    label takes, greedily, the one of eight directions (at `radius_pt` points from its point, with a
    thin leader line) whose text box keeps farthest from those points and the labels placed before it.
    """
    from mpl_toolkits.mplot3d import proj3d

    points = np.asarray(points, dtype=float).reshape(-1, 3)
    extra = np.zeros((0, 3)) if avoid is None else np.asarray(avoid, dtype=float).reshape(-1, 3)
    allp = np.vstack([points, extra])
    x2, y2, _ = proj3d.proj_transform(allp[:, 0], allp[:, 1], allp[:, 2], ax.get_proj())
    xy = np.column_stack([x2, y2])
    scale = 72.0 / ax.figure.dpi
    disp = ax.transData.transform(xy) * scale  # display points
    placed: list[tuple[Array, Array]] = []  # (centre, half size) of the text boxes, in points
    for k, text in enumerate(labels):
        if not text:
            continue
        half = np.array([0.3 * fontsize * len(text) + 2, 0.6 * fontsize + 1])
        best, best_score = None, -np.inf
        others = np.delete(disp, k, axis=0)
        for dx, dy in _OFFSET_DIRECTIONS:
            off = np.array([dx, dy]) * radius_pt
            centre = disp[k] + off + np.sign(np.round([dx, dy], 6)) * half
            gaps = list(np.max(np.abs(centre - others) - half, axis=1))  # > 0: the point is outside the box
            gaps += [np.max(np.abs(centre - c) - (half + h)) for c, h in placed]
            score = min(gaps) if gaps else 0.0
            if score > best_score + 1e-9:
                best, best_score = (off, centre), score
        off, centre = best
        placed.append((centre, half))
        ha = "left" if off[0] > 1e-6 else "right" if off[0] < -1e-6 else "center"
        va = "bottom" if off[1] > 1e-6 else "top" if off[1] < -1e-6 else "center"
        ax.annotate(text, xy=xy[k], xycoords="data", xytext=off, textcoords="offset points", ha=ha, va=va,
                    fontsize=fontsize, color=color, arrowprops=dict(arrowstyle="-", color="0.55", linewidth=0.6, shrinkA=0, shrinkB=1))


def plot_arm(scene: Scene, q: Array, *, ax=None, frames: bool = False, length: float = 60.0):
    """Draw the arm's links through its D-H frame origins (and the frames themselves, unlabelled), on `ax` (a new 3D axes if None); returns `ax`."""
    ax = ax if ax is not None else _axes3d(_figure(), 1, 1, 1)
    Ts = link_frames(scene.arm, q)
    p = Ts[:, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", color="0.35", linewidth=3, markersize=4)
    if frames:
        for T in Ts:
            plot_frame(T, "", ax=ax, length=length)
    return ax


_LINK_STYLES = ("tab:purple", "tab:orange", "tab:cyan", "tab:olive")


def figure_frames(scene: Scene):
    """Figure 1: base, gripper, camera and board frames at position A, and the transforms between them."""
    from matplotlib.lines import Line2D

    fig = _figure(figsize=(7.5, 7.0))
    ax = _axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.17)
    T_gripper2base = scene.T_gripper2base_A
    T_cam2base = T_gripper2base @ invert_transform(scene.T_gripper2cam)
    frames = {"base": np.eye(4), "gripper": T_gripper2base, "camera": T_cam2base, "board": scene.T_target2base}
    for T in frames.values():
        plot_frame(T, "", ax=ax, length=150)
    plot_board(scene.T_target2base, scene.board, ax=ax)
    links = [("base", "gripper", "T_gripper2base: gripper → base (the controller)"),
             ("gripper", "camera", "X = T_gripper2cam: gripper → camera (sought; OpenCV returns T_cam2gripper)"),
             ("camera", "board", "W = T_target2cam: board → camera (the extrinsics)"),
             ("base", "board", "bP: the board origin in the base frame (the touch)")]
    handles = []
    for (a, b, text), colour in zip(links, _LINK_STYLES):
        pa, pb = frames[a][:3, 3], frames[b][:3, 3]
        # X, the transform sought, is the shortest link (under the frames' axes): drawn solid, thick and on top
        style = dict(linestyle="-", linewidth=3.5, zorder=10) if b == "camera" else dict(linestyle="--", linewidth=1.4)
        ax.plot(*np.stack([pa, pb]).T, color=colour, **style)
        handles.append(Line2D([], [], color=colour, label=text, **{k: v for k, v in style.items() if k != "zorder"}))
    _format_axes3d(ax, np.stack([T[:3, 3] for T in frames.values()]))
    ax.view_init(elev=20, azim=-60)
    lines = [_segments(np.stack([frames[a][:3, 3], frames[b][:3, 3]])) for a, b, _ in links]
    axes_ = [_segments(np.stack([T[:3, 3], T[:3, 3] + 150 * T[:3, k]]), 6) for T in frames.values() for k in range(3)]
    label_points(ax, np.stack([T[:3, 3] for T in frames.values()]), list(frames), avoid=np.vstack(lines + axes_), fontsize=10)
    ax.set_title("Figure 1 — frames of the hand-eye system (simulated scene, position A)")
    fig.legend(handles=handles, loc="lower center", fontsize=8, frameon=False, ncol=1,
               title="lines: the transforms between the frames' origins, X solid (axes: x red, y green, z blue)", title_fontsize=8)
    return fig


def figure_arm(scene: Scene):
    """Figure 2: the arm's kinematic model, its D-H link frames at position A."""
    fig = _figure(figsize=(7.5, 6.5))
    ax = _axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.05)
    plot_arm(scene, scene.q_A, ax=ax, frames=True, length=80)
    origins = link_frames(scene.arm, scene.q_A)[:, :3, 3]
    _format_axes3d(ax, origins)
    ax.view_init(elev=20, azim=-60)
    Ts = link_frames(scene.arm, scene.q_A)
    tips = np.concatenate([_segments(np.stack([T[:3, 3], T[:3, 3] + 80 * T[:3, k]]), 6) for T in Ts for k in range(3)])
    label_points(ax, origins, [f"{i}" for i in range(len(origins))], avoid=np.vstack([_segments(origins), tips]), fontsize=10, radius_pt=10)
    ax.set_title(f"Figure 2 — {scene.arm.name}, standard D-H frames 0–6 at position A")
    return fig


def figure_scene(scene: Scene, *, rng: np.random.Generator):
    """Figure 3: the simulated camera's view at position A, and the arm, camera and board in the scene."""
    from ..world.render import render_board

    fig = _figure(figsize=(12, 5))
    fig.subplots_adjust(left=0.05, right=0.97, top=0.88, bottom=0.1, wspace=0.02)
    ax_img = fig.add_subplot(1, 2, 1)
    W = true_extrinsics(scene, scene.T_gripper2base_A)
    img = render_board(scene.camera, scene.board, W, blur_px=0.7, noise_sigma=2.0, rng=rng)
    ax_img.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
    ax_img.set_title(f"rendered view at position A ({scene.camera.width} × {scene.camera.height} px)")
    ax_img.set_xlabel("u (px)")
    ax_img.set_ylabel("v (px)")
    ax = _axes3d(fig, 1, 2, 2)
    plot_arm(scene, scene.q_A, ax=ax)
    T_cam2base = scene.T_gripper2base_A @ invert_transform(scene.T_gripper2cam)
    plot_frame(T_cam2base, "", ax=ax, length=150)
    plot_board(scene.T_target2base, scene.board, ax=ax)
    cam_o = T_cam2base[:3, 3]
    for c in scene.board.corners[[0, scene.board.inner[0] - 1, -scene.board.inner[0], -1]]:
        p = scene.T_target2base[:3, :3] @ c + scene.T_target2base[:3, 3]
        ax.plot(*np.stack([cam_o, p]).T, color="tab:orange", linewidth=0.8)
    origins = link_frames(scene.arm, scene.q_A)[:, :3, 3]
    pts = np.vstack([origins, scene.T_target2base[:3, 3][None]])
    _format_axes3d(ax, pts, zoom=1.15)
    ax.view_init(elev=15, azim=-50)
    label_points(ax, np.stack([origins[0], cam_o, scene.T_target2base[:3, 3]]), ["base", "camera", "board"],
                 avoid=_segments(origins), fontsize=9)
    ax.set_title("arm, camera and board (Figure 3 substitute)\norange: the camera's lines of sight to the outer corners", fontsize=10)
    return fig


def plot_board_in_image(camera, T_target2cam: Array, board: Checkerboard, *, ax=None, color: str = "k", label: str | None = None):
    """Draw the board's outline and origin as the camera sees them (pixel coordinates), on `ax` (new axes if None); returns `ax`."""
    ax = ax if ax is not None else _figure().add_subplot(1, 1, 1)
    from ..world.camera import distort_normalized

    x0, x1, y0, y1 = board.checker_extent
    t = np.linspace(0.0, 1.0, 20)
    edge = np.concatenate([np.column_stack([x0 + (x1 - x0) * t, np.full_like(t, y0)]),
                           np.column_stack([np.full_like(t, x1), y0 + (y1 - y0) * t]),
                           np.column_stack([x1 - (x1 - x0) * t, np.full_like(t, y1)]),
                           np.column_stack([np.full_like(t, x0), y1 - (y1 - y0) * t])])
    pts = np.column_stack([edge, np.zeros(len(edge))]) @ T_target2cam[:3, :3].T + T_target2cam[:3, 3]
    uv = distort_normalized(camera, pts[:, :2] / pts[:, 2:3]) * [camera.fx, camera.fy] + [camera.cx, camera.cy]
    ax.plot(uv[:, 0], uv[:, 1], color=color, label=label)
    o = T_target2cam[:3, 3]
    ax.plot([camera.fx * o[0] / o[2] + camera.cx], [camera.fy * o[1] / o[2] + camera.cy], "o", color=color, markersize=5)
    return ax


def figure_extrinsics(scene: Scene, *, rng: np.random.Generator):
    """Figure 4: board poses W1–W3 seen in the camera's image, printed (left) and simulated (right).

    Each W is drawn as the outline of the board's squares and its origin (dot) as the paper's
    camera would image it.  Printed: eq. 14–16 with the audit's single-entry corrections and the
    rotation blocks projected to the nearest rotation.  The image frame is drawn in grey; parts of
    an outline beyond it are outside the camera's view.
    """
    from ..paper.data import load_paper
    from ..paper.audit import corrections

    paper = load_paper()
    corrected = corrections(paper)
    sim = simulate_protocol(SimulationConfig(), rng=rng, scene=scene)
    fig = _figure(figsize=(12, 5.0))
    fig.subplots_adjust(left=0.06, right=0.98, top=0.86, bottom=0.2, wspace=0.15)
    colours = ("tab:blue", "tab:orange", "tab:green")
    panels = (("printed W1–W3 (eq. 14–16)", [corrected.get(k, paper.value(k)) for k in ("W1", "W2", "W3")]),
              ("simulated W1–W3 (rendered images, Zhang calibration)", list(sim.Ts_target2cam)))
    w, h = scene.camera.width, scene.camera.height
    for col, (title, Ws) in enumerate(panels):
        ax = fig.add_subplot(1, 2, col + 1)
        ax.plot([0, w, w, 0, 0], [0, 0, h, h, 0], color="0.6", linewidth=1, zorder=0, label=f"image border ({w} × {h} px)")
        for k, W in enumerate(Ws):
            T = transform_from(R=rotation_from_matrix(W[:3, :3]), t=W[:3, 3])
            plot_board_in_image(scene.camera, T, scene.board, ax=ax, color=colours[k], label=f"W{k + 1} (position {'ABC'[k]})")
        ax.set_xlim(-20, w + 20)
        ax.set_ylim(h + 20, -20)
        ax.set_aspect("equal")
        ax.set_xlabel("u (px)")
        ax.set_ylabel("v (px)")
        ax.set_title(title, fontsize=10)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle("Figure 4 — extrinsics: the board in the camera at positions A, B, C (dot: board origin)")
    return fig


def figure_images(images: list[np.ndarray], titles: list[str]):
    """Rendered images side by side (8-bit grayscale, shown without interpolation; the titles give the size in px)."""
    h, w = images[0].shape[:2]
    fig = _figure(figsize=(3.9 * len(images), 3.9 * h / w + 0.5), layout="constrained")
    for k, (img, title) in enumerate(zip(images, titles)):
        ax = fig.add_subplot(1, len(images), k + 1)
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        ax.set_title(f"{title} ({img.shape[1]} × {img.shape[0]} px)", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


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


def _log_ticks(ax, values: Array) -> None:
    """Plain-number ticks on a log y axis: 1-2-5 steps within two decades, powers of ten beyond."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values) & (values > 0)]
    decades = np.log10(values.max() / values.min()) if values.size else 1.0
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0) if decades <= 2.2 else (1.0,)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _short_reason(reason: str) -> str:
    """The last clause of a skip reason, without its example (``… (e.g. …)``)."""
    return reason.split(": ")[-1].split(" (e.g.")[0]


def figure_study(result: dict, *, quantity: str = "rotation_deg"):
    """Error against each factor of the study, per method, with bootstrap 95 % bands (RMS).

    One panel per factor (others at their nominal value, dotted line); each method in its
    :func:`method_style`, the legend in an empty panel (or below); sweep points the study skipped
    are marked on the axis with the reason.
    """
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    factors = list(dict.fromkeys(r["factor"] for r in result["sweeps"]))
    methods = list(dict.fromkeys(r["method"] for r in result["sweeps"]))
    designs = {r["method"]: r.get("design") for r in result["sweeps"]}
    ncols = 4
    nrows = int(np.ceil((len(factors) + 1) / ncols))
    fig = _figure(figsize=(4.2 * ncols, 3.3 * nrows), layout="constrained")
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
            _log_ticks(ax, np.concatenate(shown))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10], integer=factor == "n_images"))
        ax.set_xlabel(label, fontsize=9)
        ax.set_ylabel(f"RMS {what} ({unit})", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, which="major", color="0.92", linewidth=0.6)
    handles = [Line2D([], [], color=method_style(m)["color"], marker=method_style(m)["marker"], markersize=5, linewidth=1.3,
                      label=f"{m} ({designs[m]} design)" if designs.get(m) else m) for m in methods]
    handles.append(Line2D([], [], color="0.5", linestyle=":", linewidth=1, label="nominal value of the factor"))
    if len(factors) % ncols:
        lax = fig.add_subplot(nrows, ncols, len(factors) + 1)
        lax.axis("off")
        lax.legend(handles=handles, loc="center", fontsize=8, frameon=False, title="method (design it runs on)", title_fontsize=8)
    else:
        fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"{what.capitalize()} of X against each factor (others nominal, dotted line); {result['trials']} trials per point, "
                 f"bands: bootstrap 95 % CI — {result['preset']} study")
    return fig


FIGURES = {
    "fig1_frames": lambda scene, rng: figure_frames(scene),
    "fig2_arm": lambda scene, rng: figure_arm(scene),
    "fig3_scene": lambda scene, rng: figure_scene(scene, rng=rng),
    "fig4_extrinsics": lambda scene, rng: figure_extrinsics(scene, rng=rng),
}


#: Figures drawn from the accuracy study (name → plotted quantity).
STUDY_FIGURES = {"fig5_study_rotation": "rotation_deg", "fig6_study_translation": "translation_mm"}


def save_figure(fig, path_stem: Path) -> list[Path]:
    """Save `fig` as PNG and SVG with reproducible bytes; returns the two paths."""
    import matplotlib

    paths = []
    with matplotlib.rc_context({"svg.hashsalt": "handeye", "svg.fonttype": "path"}):
        for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
            p = path_stem.with_suffix("." + ext)
            fig.savefig(p, format=ext, dpi=100, metadata=meta)
            paths.append(p)
    return paths


def write_figures(outdir: str | Path = "figures", *, seed: int = FIGURE_SEED, study: str | dict | None = "quick") -> list[Path]:
    """Write every figure of the package into `outdir` (PNG and SVG); returns the paths written.

    `study`: what Figures 5–6 are drawn from — a study result already computed or loaded (a dict as
    :func:`handeye.experiments.study.run_study` returns and ``study.load_results`` reads; the
    ``figures`` command passes the committed results), a preset name to run now (``"quick"``,
    ~1.5 min on 2 cores, or ``"full"``), or None to skip them.
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    scene = paper_scene(distortion=True)
    paths: list[Path] = []
    for k, (name, build) in enumerate(FIGURES.items()):
        rng = np.random.default_rng([seed, k])
        paths += save_figure(build(scene, rng), outdir / name)
    if study is not None:
        if isinstance(study, str):
            from ..experiments.study import run_study

            study = run_study(study, seed=seed, workers=2, progress=False)
        for name, quantity in STUDY_FIGURES.items():
            paths += save_figure(figure_study(study, quantity=quantity), outdir / name)
    return paths


# ------------------------------------------------------------------ a real calibration (handeye calibrate --plots)
def figure_calibration_residuals(result):
    """Per view: the PnP reprojection RMS and the recommended method's held-out reprojection RMS (px)."""
    used = [v for v in result.views if v.used]
    best = result.best
    fig = _figure(figsize=(max(6.0, 0.45 * len(used) + 2), 3.8), layout="constrained")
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
    """The board's origin in its fixed frame, one point per view, for every method that ran (mm from the mean)."""
    from ..realdata.calibrate import target_poses_in_holder

    used = [v for v in result.views if v.used]
    G = np.array(result.dataset.Ts_gripper2base)[[k for k, v in enumerate(result.views) if v.used]]
    Ws = np.stack([v.T_target2cam for v in used])
    fig = _figure(figsize=(10, 4.2), layout="constrained")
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
    """3D view: base, the gripper at every used view, the camera (recommended X) and the board's mean pose."""
    from ..realdata.calibrate import target_poses_in_holder, mean_transform

    used_idx = [k for k, v in enumerate(result.views) if v.used]
    G = np.array(result.dataset.Ts_gripper2base)[used_idx]
    T = result.best.T_cam2mount
    Ws = np.stack([result.views[k].T_target2cam for k in used_idx])
    fig = _figure(figsize=(7.5, 6.5))
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.05)
    ax = _axes3d(fig, 1, 1, 1)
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
    _format_axes3d(ax, np.array(pts))
    ax.view_init(elev=20, azim=-60)
    axes_ = [_segments(np.stack([F[:3, 3], F[:3, 3] + 50 * F[:3, k]]), 4) for F in [*G, *Ts_cam2base] for k in range(3)]
    label_points(ax, np.stack([np.zeros(3), G[0][:3, 3], Ts_cam2base[0][:3, 3], T_target2base[:3, 3]]),
                 ["base", "gripper (first view)", "camera (first view)", "board (mean)"], avoid=np.vstack(axes_), fontsize=9)
    ax.set_title(f"{result.dataset.root.name}: frames with {result.recommended}'s X (mm)")
    return fig


def write_calibration_plots(result, outdir: str | Path) -> list[Path]:
    """``calibrate --plots DIR``: the residuals, the board-in-fixed-frame scatter and the frames, as PNG."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in (("residuals", figure_calibration_residuals), ("consistency", figure_calibration_consistency),
                        ("frames", figure_calibration_frames)):
        p = outdir / f"calibration_{name}.png"
        build(result).savefig(p, format="png", dpi=100, metadata={"Software": None})
        paths.append(p)
    return paths


# --- The primer's schematic (notebook 00): the four frames of hand-eye calibration -------------------------------
# plot_frames_schematic draws one set-up (eye-in-hand or eye-to-hand) on a 2D axes: a sketch of the arm, the camera
# and the board, one dot per frame, and one arrow per transform T_<src>2<dst> drawn from src to dst: solid for what
# is measured (the controller's pose, the camera's extrinsics), dashed for what is unknown and constant (the
# hand-eye transform and the board's pose). figure_frames_schematic puts both set-ups side by side.
#: The set-ups :func:`plot_frames_schematic` draws: both (:data:`handeye.core.setups.SETUPS`).
SCHEMATIC_SETUPS = SETUPS

# Frame positions in the sketch (arbitrary drawing units), per set-up, and where each frame's name goes (points).
_SCHEMATIC_FRAMES = {
    "eye_in_hand": {"base": (0.0, 0.0), "gripper": (3.2, 3.6), "cam": (4.4, 3.1), "target": (4.4, 0.0)},
    "eye_to_hand": {"base": (0.0, 0.0), "gripper": (3.2, 3.6), "cam": (6.6, 2.4), "target": (4.3, 2.4)},
}
_SCHEMATIC_NAME_OFFSETS = {
    "eye_in_hand": {"base": (8, 6), "gripper": (-62, 4), "cam": (10, 4), "target": (8, 6)},
    "eye_to_hand": {"base": (8, 6), "gripper": (-62, 4), "cam": (8, 10), "target": (-52, -16)},
}

# (src, dst, label, measured?, label centre in drawing units, curvature of the arrow)
_SCHEMATIC_ARROWS = {
    "eye_in_hand": [
        ("gripper", "base", "T_gripper2base\n(controller: known)", True, (0.1, 2.6), 0.25),
        ("cam", "gripper", "T_cam2gripper\n(hand-eye: unknown)", False, (5.0, 4.15), -0.5),
        ("target", "cam", "T_target2cam\n(extrinsics: measured)", True, (5.9, 1.5), -0.25),
        ("target", "base", "T_target2base\n(board: unknown, fixed)", False, (2.2, -0.6), 0.25),
    ],
    "eye_to_hand": [
        ("gripper", "base", "T_gripper2base\n(controller: known)", True, (0.1, 2.6), 0.25),
        ("cam", "base", "T_cam2base\n(hand-eye: unknown)", False, (4.4, -0.55), -0.25),
        ("target", "cam", "T_target2cam\n(extrinsics: measured)", True, (5.5, 3.2), -0.3),
        ("target", "gripper", "T_target2gripper\n(board on the gripper:\nunknown, fixed)", False, (2.6, 1.55), -0.4),
    ],
}

_SCHEMATIC_TITLES = {"eye_in_hand": "eye-in-hand (the paper's): camera on the gripper",
           "eye_to_hand": "eye-to-hand: camera fixed, board on the gripper"}

_SCHEMATIC_KNOWN, _SCHEMATIC_UNKNOWN = "#1f77b4", "#d62728"


def _check_schematic_setup(setup: str) -> str:
    return setup_named(setup).name


def _schematic_sketch(ax, setup: str, frames: dict[str, tuple[float, float]]) -> None:
    """The arm (base block, two links, a wrist), the camera box and the board, in light grey."""
    from matplotlib.patches import Rectangle

    grey = "0.75"
    bx, by = frames["base"]
    gx, gy = frames["gripper"]
    ax.add_patch(Rectangle((bx - 0.5, by - 0.35), 1.0, 0.35, color=grey, zorder=0))
    elbow = (bx + 0.9, by + 2.6)
    ax.plot([bx, elbow[0], gx], [by, elbow[1], gy], color=grey, lw=7, solid_capstyle="round", zorder=0)
    ax.plot([gx, gx], [gy, gy - 0.45], color=grey, lw=4, zorder=0)  # the tool
    cx, cy = frames["cam"]
    if setup_named(setup).camera_on_gripper:
        ax.plot([gx, cx], [gy, cy], color=grey, lw=3, zorder=0)  # the bracket
        board = Rectangle((frames["target"][0] - 0.9, frames["target"][1] - 0.08), 1.8, 0.16, color="0.35", zorder=0)
        ax.plot([cx, cx - 0.35], [cy, cy - 1.4], color="0.85", lw=1, ls=":", zorder=0)  # field of view
        ax.plot([cx, cx + 0.35], [cy, cy - 1.4], color="0.85", lw=1, ls=":", zorder=0)
    else:
        ax.plot([cx, cx], [cy, -0.35], color=grey, lw=3, zorder=0)  # the camera's stand
        tx, ty = frames["target"]
        ax.plot([gx, gx, tx], [gy - 0.45, ty + 0.75, ty + 0.75], color=grey, lw=3, zorder=0)  # the board's holder
        board = Rectangle((tx - 0.08, ty - 0.75), 0.16, 1.5, color="0.35", zorder=0)
        ax.plot([cx, cx - 1.6], [cy, cy + 0.5], color="0.85", lw=1, ls=":", zorder=0)  # field of view
        ax.plot([cx, cx - 1.6], [cy, cy - 0.5], color="0.85", lw=1, ls=":", zorder=0)
    ax.add_patch(board)
    ax.add_patch(Rectangle((cx - 0.25, cy - 0.18), 0.5, 0.36, color="0.55", zorder=0))  # the camera body


def plot_frames_schematic(setup: str = "eye_in_hand", *, ax=None):
    """Draw the frames base, gripper, cam, target of one set-up and the transforms between them; returns `ax`.

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
        Camera on the gripper (the paper's) or fixed in the workspace with the board on the gripper.
    ax : matplotlib Axes, optional
        A 2D axes to draw on (a new figure's if None).

    Returns
    -------
    ax : matplotlib Axes
        Each arrow runs from a transform's source frame to its destination frame (``T_a2b`` maps
        coordinates in a to coordinates in b); solid blue: measured in every view; dashed red:
        unknown and constant.
    """
    setup = _check_schematic_setup(setup)
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(6.4, 4.8)).add_subplot(1, 1, 1)
    frames = _SCHEMATIC_FRAMES[setup]
    _schematic_sketch(ax, setup, frames)
    for name, (x, y) in frames.items():
        ax.plot(x, y, "o", color="black", ms=6, zorder=3)
        ax.annotate(name, (x, y), xytext=_SCHEMATIC_NAME_OFFSETS[setup][name], textcoords="offset points", fontsize=11,
                    fontweight="bold", zorder=4)
    for src, dst, label, measured, (mx, my), rad in _SCHEMATIC_ARROWS[setup]:
        colour = _SCHEMATIC_KNOWN if measured else _SCHEMATIC_UNKNOWN
        ax.annotate("", xy=frames[dst], xytext=frames[src], zorder=2,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.8, "ls": "-" if measured else "--",
                                "shrinkA": 7, "shrinkB": 7, "connectionstyle": f"arc3,rad={rad}"})
        ax.text(mx, my, label, color=colour, fontsize=8.5, ha="center", va="center", family="monospace", zorder=4,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85})
    ax.set_title(_SCHEMATIC_TITLES[setup], fontsize=11)
    ax.set_xlim(-2.6, 7.7)
    ax.set_ylim(-1.4, 4.8)
    ax.set_aspect("equal")
    ax.axis("off")
    return ax


def figure_frames_schematic():
    """Both set-ups side by side, with a one-line key; returns the matplotlib Figure."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.0, 5.0), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, setup in zip(axes, SCHEMATIC_SETUPS):
        plot_frames_schematic(setup, ax=ax)
    fig.suptitle("The frames of hand-eye calibration; an arrow T_a2b runs from frame a to frame b "
                 "(p_b = T_a2b @ p_a). Solid blue: measured in every view; dashed red: unknown, constant", fontsize=10)
    return fig
