"""The figures: committed files are what `python -m handeye figures` writes now (byte for byte, or to a stated
tolerance where a figure draws numbers that come through rendered images and detection), one colour per method
everywhere, tick labels and point labels that do not overlap, legends that hide no data, a unit on every axis."""

import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from handeye.output import figures
from handeye.output.figures import FIGURES, METHOD_COLOURS, METHOD_MARKERS, STUDY_FIGURES, method_style
from handeye.paper.synthetic import random_transform
from handeye.world.scene import paper_scene

NAMES = [*FIGURES, *STUDY_FIGURES]

COMMITTED = Path(__file__).resolve().parents[2] / "figures"

#: Figures that draw numbers coming through rendered images, corner detection, Zhang calibration and PnP (Figure 4's
#: simulated panel): their last digits differ between machines (docs/reproducibility.md), so what a reader sees is
#: compared to a tolerance — the SVG's drawing with every coordinate to SVG_ATOL_PT, the PNG's pixels to
#: PNG_LEVELS — and every other figure byte for byte.
TOLERANT_FIGURES = {"fig4_extrinsics"}
#: Moving every detected corner by 1e-5 px (HANDEYE_EMULATE_CORNER_JITTER_PX) moves Figure 4's SVG coordinates by
#: at most 1.2e-4 pt (seeds 1 and 2): 1.2e-3 pt at the 1e-4 px allowed between machines
#: (handeye.output.display.CROSS_MACHINE_CORNER_PX); 0.01 pt leaves a factor of 8 on top.  A changed drawing (a line
#: more or less, another label, colour or style) changes the SVG's text, which stays exact.
SVG_ATOL_PT = 0.01
#: The same corner moves change at most 1 gray level in ~120 PNG pixels (antialiased edges; 10× the move: ≤ 10 levels).
#: A marker may also snap to the neighbouring pixel (Agg draws markers on whole pixels): at most 0.05 % of the
#: pixels (300 of Figure 4's 600,000; its three origin dots have ~100 edge pixels) may differ by more.
PNG_LEVELS, PNG_FRACTION_BEYOND = 16, 5e-4
_SVG_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def svg_difference(committed: str, fresh: str) -> str | None:
    """None if two SVGs draw the same up to SVG_ATOL_PT in every number, else what differs."""
    a, b = _SVG_NUMBER.findall(committed), _SVG_NUMBER.findall(fresh)
    if _SVG_NUMBER.sub("#", committed) != _SVG_NUMBER.sub("#", fresh) or len(a) != len(b):
        return "the drawing differs (elements, text or style), not only its coordinates"
    worst = max((abs(float(x) - float(y)) for x, y in zip(a, b)), default=0.0)
    return None if worst <= SVG_ATOL_PT else f"a coordinate moved by {worst:.3g} pt (tolerance {SVG_ATOL_PT} pt)"


def png_difference(committed: Path, fresh: Path) -> str | None:
    """None if two PNGs agree to PNG_LEVELS gray levels in all but PNG_FRACTION_BEYOND of the pixels, else what differs."""
    from PIL import Image

    a = np.asarray(Image.open(committed).convert("RGBA"), dtype=int)
    b = np.asarray(Image.open(fresh).convert("RGBA"), dtype=int)
    if a.shape != b.shape:
        return f"size {a.shape[1]} × {a.shape[0]} px against {b.shape[1]} × {b.shape[0]} px"
    beyond = int((np.abs(a - b).max(axis=2) > PNG_LEVELS).sum())
    allowed = PNG_FRACTION_BEYOND * a.shape[0] * a.shape[1]
    return None if beyond <= allowed else f"{beyond} pixels differ by more than {PNG_LEVELS} levels (at most {allowed:.0f} may)"


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """Every figure as `python -m handeye figures` writes it (the command itself, whatever feeds Figures 5–6)."""
    from handeye.output.cli import main

    out = tmp_path_factory.mktemp("figures")
    assert main(["figures", "--outdir", str(out)]) == 0
    return {p.name: p for p in out.iterdir()}


@pytest.mark.slow  # regenerates every figure (with the CLI of the time, the quick study included: ~1.5 min)
def test_every_figure_is_written_as_png_and_svg(fresh):
    assert set(fresh) == {f"{n}.{e}" for n in NAMES for e in ("png", "svg")}


@pytest.mark.slow
@pytest.mark.parametrize("name", [f"{n}.{e}" for n in NAMES for e in ("png", "svg")])
def test_committed_figure_is_not_stale(fresh, name):
    committed = COMMITTED / name
    assert committed.exists(), f"{committed} is missing: run `python -m handeye figures`"
    stem, ext = name.rsplit(".", 1)
    if stem in TOLERANT_FIGURES:
        why = svg_difference(committed.read_text(), fresh[name].read_text()) if ext == "svg" else png_difference(committed, fresh[name])
        assert why is None, f"{name} is stale ({why}): run `python -m handeye figures`"
    else:
        assert committed.read_bytes() == fresh[name].read_bytes(), f"{name} is stale: run `python -m handeye figures`"


def test_the_tolerant_comparison_sees_a_changed_drawing_and_passes_a_moved_coordinate():
    svg = '<path d="M 10.000000 20.500000 L 30.250000 40.000000" style="stroke: #1f77b4"/>'
    assert svg_difference(svg, svg.replace("20.500000", "20.503000")) is None
    assert "moved by 0.03 pt" in svg_difference(svg, svg.replace("20.500000", "20.530000"))
    assert "drawing differs" in svg_difference(svg, svg.replace("#1f77b4", "#ff7f0e"))
    assert "drawing differs" in svg_difference(svg, svg.replace(" L 30.250000 40.000000", ""))


def test_the_pixel_comparison_passes_antialiasing_and_sees_a_changed_figure(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(11)
    base = rng.integers(0, 256, size=(100, 200, 3), dtype=np.uint8)
    paths = {}
    for label, img in (("base", base), ("aa", np.clip(base.astype(int) + rng.integers(-3, 4, base.shape), 0, 255)),
                       ("changed", np.where(np.arange(200)[None, :, None] < 20, 255 - base, base))):
        paths[label] = tmp_path / f"{label}.png"
        Image.fromarray(np.asarray(img, dtype=np.uint8)).save(paths[label])
    assert png_difference(paths["base"], paths["aa"]) is None
    assert "pixels differ by more than 16 levels" in png_difference(paths["base"], paths["changed"])


@pytest.mark.slow
def test_svg_has_no_date(fresh):
    text = fresh["fig1_frames.svg"].read_text()
    assert "<dc:date>" not in text


# ------------------------------------------------------------------ helpers: what a reader sees, measured on the drawn figure
def _renderer(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _overlapping(boxes, *, pad_px: float = 0.0):
    """Pairs of display boxes that overlap by more than `pad_px` pixels in both directions."""
    out = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            if min(a.x1, b.x1) - max(a.x0, b.x0) > pad_px and min(a.y1, b.y1) - max(a.y0, b.y0) > pad_px:
                out.append((i, j))
    return out


def _visible_tick_boxes(axis, renderer):
    lo, hi = sorted(axis.get_view_interval())
    span = hi - lo
    boxes, texts = [], []
    for tick in axis.get_major_ticks():
        if not tick.label1.get_visible() or not tick.label1.get_text() or not lo - 1e-9 * span <= tick.get_loc() <= hi + 1e-9 * span:
            continue
        boxes.append(tick.label1.get_window_extent(renderer))
        texts.append(tick.label1.get_text())
    return boxes, texts


def _assert_tick_labels_apart(ax, renderer, where):
    axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])
    for axis in axes:
        boxes, texts = _visible_tick_boxes(axis, renderer)
        assert len(boxes) >= 2, f"{where}: fewer than two tick labels on an axis ({texts})"
        clash = _overlapping(boxes)
        assert not clash, f"{where}: tick labels overlap: {[(texts[i], texts[j]) for i, j in clash]}"


def _assert_units(ax, where):
    labels = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
    for label in labels:
        assert "(" in label and ")" in label, f"{where}: axis label {label!r} names no unit"


def _data_axes(fig):
    """Axes that show data (a 3D axes reports `axison` False: it draws its own axes)."""
    return [ax for ax in fig.axes if (ax.axison or ax.name == "3d") and (ax.lines or ax.collections or ax.patches or ax.images)]


def _assert_legends_hide_no_data(fig, renderer, where):
    """A legend drawn inside a data panel must not cover any plotted point (lines' vertices, bars, scatter points)."""
    for ax in _data_axes(fig):
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(renderer)
        pts = [ax.transData.transform(line.get_xydata()) for line in ax.lines if len(line.get_xydata())]
        pts += [ax.transData.transform([[p.get_x() + p.get_width() / 2, p.get_height()]]) for p in ax.patches]
        pts += [c.get_offset_transform().transform(c.get_offsets()) for c in ax.collections if len(c.get_offsets())]
        pts = np.vstack(pts)
        inside = (pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)
        assert not inside.any(), f"{where}: the legend covers {int(inside.sum())} plotted points"


# ------------------------------------------------------------------ one colour per method
def test_every_method_has_its_own_colour_and_a_marker():
    """Every registered method (a new one: its entry in the registry plus its colour and marker here)."""
    from handeye.calibration.registry import method_names

    names = list(method_names())
    assert set(names) <= set(METHOD_COLOURS) and set(names) <= set(METHOD_MARKERS)
    colours = [METHOD_COLOURS[n] for n in names]
    assert len(set(colours)) == len(colours), "two methods share a colour"
    assert method_style("park") == {"color": METHOD_COLOURS["park"], "marker": METHOD_MARKERS["park"]}
    assert method_style("not_a_method")["color"] not in colours


def _study_result(factors=("pixel_sigma_px", "focal_error", "n_images", "jitter_sigma_rad"), methods=("paper", "park", "ba_reprojection")):
    """A study result in the shape `run_study` returns, with made-up errors (the plot, not the study, is under test)."""
    levels = {"pixel_sigma_px": [0.02, 0.1, 0.5, 1.0], "focal_error": [-0.01, -0.003, 0.0, 0.003, 0.01], "n_images": [3, 4, 6, 9],
              "jitter_sigma_rad": list(np.radians([0.0, 0.005, 0.05]))}
    nominal = {"pixel_sigma_px": 0.1, "focal_error": 0.0, "n_images": 3, "jitter_sigma_rad": float(np.radians(0.005))}
    sweeps = []
    for f in factors:
        for m, scale in zip(methods, (1.0, 0.3, 0.1)):
            for k, v in enumerate(levels[f]):
                shown = float(np.degrees(v)) if f.endswith("_rad") else float(v)
                stats = lambda s: {"rms": s, "rms_ci": [0.8 * s, 1.2 * s]}  # noqa: E731
                sweeps.append({"factor": f, "value": v, "display_value": shown, "method": m,
                               "design": "translations" if m == "paper" else "rotations",
                               "rotation_deg": stats(scale * (1 + k)), "translation_mm": stats(20 * scale * (1 + k))})
    return {"preset": "test", "trials": 5, "nominal": nominal, "sweeps": sweeps,
            "skipped": [{"factor": "n_images", "value": 12, "display_value": 12.0, "reason": "view 3: corners outside (e.g. at (1, 2))"}]}


@pytest.fixture(scope="module")
def study_figures():
    """Both study figures of the made-up result, drawn once: quantity → (figure, renderer)."""
    out = {}
    for quantity in ("rotation_deg", "translation_mm"):
        fig = figures.figure_study(_study_result(), quantity=quantity)
        out[quantity] = (fig, _renderer(fig))
    return out


def test_study_figure_draws_each_method_in_its_colour_with_the_legend_outside_the_data(study_figures):
    fig, renderer = study_figures["rotation_deg"]
    data = _data_axes(fig)
    assert len(data) == 4
    for ax in data:
        drawn = {(line.get_color(), line.get_marker()) for line in ax.lines if line.get_marker() not in (None, "None", "")}
        assert drawn == {(method_style(m)["color"], method_style(m)["marker"]) for m in ("paper", "park", "ba_reprojection")}
        assert ax.get_legend() is None, "the legend sits in a data panel"
        _assert_units(ax, ax.get_xlabel())
        _assert_tick_labels_apart(ax, renderer, ax.get_xlabel())
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    assert len(legends) == 1 and [t.get_text() for t in legends[0].get_texts()][:3] == [
        "paper (translations design)", "park (rotations design)", "ba_reprojection (rotations design)"]


def test_study_figure_shows_the_focal_error_in_percent_and_the_image_count_in_whole_numbers(study_figures):
    fig, _ = study_figures["translation_mm"]
    by_label = {ax.get_xlabel().split("\n")[0]: ax for ax in _data_axes(fig)}
    focal = by_label["focal-length error (% of f)"]
    assert focal.get_xlim()[0] < -0.9 and focal.get_xlim()[1] > 0.9  # ±1 %, not ±0.01
    counts = by_label["images per design (count)"].get_xticks()
    assert np.allclose(counts, np.round(counts))
    assert "not run at 12" in [ax.get_xlabel() for ax in _data_axes(fig) if "images" in ax.get_xlabel()][0]


@pytest.mark.parametrize("quantity", ["rotation_deg", "translation_mm"])
def test_study_figure_uses_plain_numbers_on_its_log_axes(study_figures, quantity):
    fig, _ = study_figures[quantity]
    for ax in _data_axes(fig):
        texts = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
        assert texts and not any("10^" in t or "times" in t for t in texts), texts


def _calibration_result(rng, n=6):
    """A calibration result in the shape `calibrate` returns, built from random poses (the plot is under test)."""
    names = ("ba_reprojection", "park", "tsai", "li")
    views = [SimpleNamespace(image=f"img/{k}.png", used=True, reprojection_px=0.2 + 0.1 * k, holdout_flag="x" if k == 2 else None,
                             T_target2cam=random_transform(rng)) for k in range(n)]
    methods = [SimpleNamespace(name=m, T_cam2mount=random_transform(rng), consistency_translation_mm=1.0 + k,
                               holdout_per_view_px=list(1.0 + rng.random(n))) for k, m in enumerate(names)]
    dataset = SimpleNamespace(root=Path("/data/demo_set"), Ts_gripper2base=np.stack([random_transform(rng) for _ in range(n)]))
    return SimpleNamespace(views=views, methods=methods, dataset=dataset, setup="eye_in_hand", recommended="ba_reprojection",
                           best=methods[0])


def test_calibration_plots_use_the_method_colours():
    result = _calibration_result(np.random.default_rng(7))
    fig = figures.figure_calibration_consistency(result)
    _renderer(fig)
    for ax in fig.axes:
        colours = {c.get_label().split(" ")[0]: tuple(np.round(c.get_facecolor()[0][:3], 3)) for c in ax.collections}
        for name, colour in colours.items():
            from matplotlib.colors import to_rgb

            assert colour == tuple(np.round(to_rgb(METHOD_COLOURS[name]), 3)), name
        _assert_units(ax, "consistency")
    bars = figures.figure_calibration_residuals(result)
    renderer = _renderer(bars)
    from matplotlib.colors import to_rgba

    (held,) = [c for c in bars.axes[0].containers if c.get_label().startswith("held out")]
    assert {to_rgba(p.get_facecolor()) for p in held} == {to_rgba(METHOD_COLOURS["ba_reprojection"])}
    _assert_legends_hide_no_data(bars, renderer, "residuals")
    _assert_units(bars.axes[0], "residuals")


def test_calibration_frames_label_apart():
    fig = figures.figure_calibration_frames(_calibration_result(np.random.default_rng(8)))
    renderer = _renderer(fig)
    boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts if t.get_text()]
    assert len(boxes) == 4 and not _overlapping(boxes)


# ------------------------------------------------------------------ the paper's figures, drawn
@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


@pytest.mark.parametrize("name", ["fig1_frames", "fig2_arm", "fig3_scene"])
def test_3d_figures_have_tick_labels_and_point_labels_apart(scene, name):
    fig = FIGURES[name](scene, np.random.default_rng(1))
    renderer = _renderer(fig)
    for ax in _data_axes(fig):
        _assert_tick_labels_apart(ax, renderer, f"{name}, {ax.get_title()[:30]}")
        _assert_units(ax, name)
        labels = [t for t in ax.texts if t.get_text()]
        clash = _overlapping([t.get_window_extent(renderer) for t in labels])
        assert not clash, f"{name}: labels overlap: {[(labels[i].get_text(), labels[j].get_text()) for i, j in clash]}"


def test_figure1_names_every_transform_in_a_legend_below_the_drawing(scene):
    fig = figures.figure_frames(scene)
    renderer = _renderer(fig)
    (legend,) = fig.legends
    texts = [t.get_text() for t in legend.get_texts()]
    assert [t.split(":")[0] for t in texts] == ["T_gripper2base", "X = T_gripper2cam", "W = T_target2cam", "bP"]
    assert "OpenCV returns T_cam2gripper" in texts[1]
    assert legend.get_window_extent(renderer).y1 <= fig.axes[0].get_tightbbox(renderer).y0 + 40  # below the 3D box


@pytest.mark.slow  # simulates the protocol (rendering, Zhang calibration): a few seconds
def test_figure4_has_one_legend_below_both_panels(scene):
    fig = figures.figure_extrinsics(scene, rng=np.random.default_rng(2))
    renderer = _renderer(fig)
    assert all(ax.get_legend() is None for ax in fig.axes) and len(fig.legends) == 1
    top = fig.legends[0].get_window_extent(renderer).y1
    assert all(top <= ax.get_window_extent(renderer).y0 for ax in fig.axes)
    for ax in fig.axes:
        _assert_units(ax, "figure 4")
        _assert_tick_labels_apart(ax, renderer, "figure 4")


def test_the_figures_keep_the_titles_the_notebooks_print(scene):
    """A notebook's stored text output of a figure is its title (`show_figure`); changing it breaks nbval there."""
    from handeye.output.display import show_figure

    assert repr(show_figure(figures.figure_frames(scene))) == "[figure: Figure 1 — frames of the hand-eye system (simulated scene, position A)]"
    assert repr(show_figure(figures.figure_arm(scene))) == "[figure: Figure 2 — Universal Robots UR10, standard D-H frames 0–6 at position A]"


def test_saving_a_figure_twice_gives_the_same_bytes(scene, tmp_path):
    a = figures.save_figure(figures.figure_arm(scene), tmp_path / "a")
    b = figures.save_figure(figures.figure_arm(scene), tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert b"<dc:date>" not in a[1].read_bytes()


@pytest.mark.slow  # draws Figures 1–4 too (Figure 4 simulates the protocol)
def test_write_figures_draws_figures_5_and_6_from_a_given_study_result(tmp_path):
    paths = figures.write_figures(tmp_path, study=_study_result())
    assert {p.name for p in paths} == {f"{n}.{e}" for n in NAMES for e in ("png", "svg")}
    assert (tmp_path / "fig5_study_rotation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_frames_schematic_draws_both_setups_with_every_transform():
    from handeye.output.figures import SCHEMATIC_SETUPS, figure_frames_schematic

    fig = figure_frames_schematic()
    assert len(fig.axes) == len(SCHEMATIC_SETUPS) == 2
    texts = [" ".join(t.get_text() for t in ax.texts) for ax in fig.axes]
    for name in ("T_gripper2base", "T_cam2gripper", "T_target2cam", "T_target2base"):
        assert name in texts[0]
    for name in ("T_gripper2base", "T_cam2base", "T_target2cam", "T_target2gripper"):
        assert name in texts[1]


def test_frames_schematic_rejects_an_unknown_setup():
    from handeye.output.figures import plot_frames_schematic

    with pytest.raises(ValueError, match="`setup`: expected one of"):
        plot_frames_schematic("eye_on_table")


def test_matplotlib_is_imported_by_one_module_only():
    """The figures package draws through `figures.canvas`; no other module of the package imports matplotlib."""
    import ast

    package = Path(__file__).resolve().parents[2] / "handeye"
    importers = set()
    for path in package.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            if any(n.split(".")[0] in ("matplotlib", "mpl_toolkits") for n in names):
                importers.add(path.relative_to(package.parent).as_posix())
    assert importers == {"handeye/output/figures/canvas.py"}
