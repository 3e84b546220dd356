"""The drawing surface of every figure: the package's only module that imports matplotlib.

It owns what needs matplotlib's own classes — a new figure or 3D axes, a legend handle, a rectangle, a tick
locator, the 3D projection used to place labels, the reproducible save — so the other figure modules only call
methods on the axes and figures they are handed.  Every import of matplotlib happens inside a function: importing
this module costs nothing (``python -m handeye --help`` loads no matplotlib).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...core.validation import Array


def new_figure(**kwargs):
    """A new matplotlib Figure, not attached to pyplot (no GUI, no global state).

    Parameters
    ----------
    **kwargs
        Passed to :class:`matplotlib.figure.Figure` (``figsize`` in inches, ``layout``, …).

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def new_axes3d(fig, *args):
    """A 3D axes added to `fig` at the subplot position `args`.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure that receives the axes.
    *args
        The subplot position, as :meth:`matplotlib.figure.Figure.add_subplot` takes it (``1, 1, 1``).

    Returns
    -------
    ax : mpl_toolkits.mplot3d.Axes3D
    """
    return fig.add_subplot(*args, projection="3d")


def line_handle(**kwargs):
    """A legend entry that draws no data: an empty :class:`matplotlib.lines.Line2D` with the given style.

    Parameters
    ----------
    **kwargs
        Line properties (``color``, ``marker``, ``linestyle``, ``linewidth``, ``label``, …).

    Returns
    -------
    handle : matplotlib.lines.Line2D
    """
    from matplotlib.lines import Line2D

    return Line2D([], [], **kwargs)


def rectangle(xy: tuple[float, float], width: float, height: float, **kwargs):
    """A filled rectangle patch, to add to an axes with ``ax.add_patch``.

    Parameters
    ----------
    xy : (float, float)
        Lower-left corner, in the axes' data units.
    width, height : float
        Its size, in the axes' data units.
    **kwargs
        Patch properties (``color``, ``zorder``, …).

    Returns
    -------
    patch : matplotlib.patches.Rectangle
    """
    from matplotlib.patches import Rectangle

    return Rectangle(xy, width, height, **kwargs)


def max_n_locator(**kwargs):
    """A tick locator placing at most ``nbins`` ticks at "nice" values.

    Parameters
    ----------
    **kwargs
        Passed to :class:`matplotlib.ticker.MaxNLocator` (``nbins``, ``steps``, ``integer``).

    Returns
    -------
    locator : matplotlib.ticker.MaxNLocator
    """
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(**kwargs)


def format_axes3d(ax, points: Array, *, nbins: int = 4, zoom: float = 1.0) -> None:
    """Equal aspect around `points`, at most `nbins` ticks per axis (no overlapping labels), units on the axes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes to set up.
    points : ndarray, shape (n, 3)
        Every point the axes must show, in the axes' frame, mm; the cube around them is 10 % larger.
    nbins : int
        Largest number of tick intervals per axis.
    zoom : float
        Zoom of the box (matplotlib's ``set_box_aspect``), > 1 to fill more of the panel.
    """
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


def segments(points: Array, n: int = 12) -> Array:
    """`n` points along each segment of a polyline: obstacles for :func:`label_points`.

    Parameters
    ----------
    points : array_like, shape (m, 3)
        The polyline's vertices, in the axes' frame, mm.
    n : int
        Samples per segment, both ends included.

    Returns
    -------
    samples : ndarray, shape ((m - 1) * n, 3)
        The samples, segment after segment, in the frame and unit of `points`.
    """
    points = np.asarray(points, dtype=float)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.concatenate([a + t * (b - a) for a, b in zip(points[:-1], points[1:])])


def label_points(ax, points: Array, labels: list[str], *, avoid: Array | None = None, fontsize: float = 9,
                 radius_pt: float = 14.0, color: str = "k") -> None:
    """Label 3D points on a 3D axes, each label pushed to the side where it overlaps no other label or point.

    Call it after the limits and the view are set: the points (and the extra points `avoid`, e.g.
    samples along the drawn lines) are projected with the axes' current view, then each label takes,
    greedily, the one of eight directions (at `radius_pt` points from its point, with a thin leader
    line) whose text box keeps farthest from those points and the labels placed before it.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes, its limits and view already set.
    points : array_like, shape (n, 3)
        The labelled points, in the axes' frame (mm).
    labels : list of str, length n
        One label per point; an empty string leaves its point unlabelled (it still repels the others).
    avoid : array_like, shape (m, 3), optional
        More points the labels keep away from (samples along lines, :func:`segments`), same frame.
    fontsize : float
        Text size, points.
    radius_pt : float
        Distance of a label from its point, points (1/72 inch).
    color : str
        Text colour.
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


def log_ticks(ax, values: Array) -> None:
    """Plain-number ticks on a log y axis: 1-2-5 steps within two decades, powers of ten beyond.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        An axes whose y axis is logarithmic.
    values : array_like, shape (n,)
        Every value the axis shows (band limits included), in the axis' unit; non-finite and
        non-positive values are ignored.
    """
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values) & (values > 0)]
    decades = np.log10(values.max() / values.min()) if values.size else 1.0
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0) if decades <= 2.2 else (1.0,)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def save_figure(fig, path_stem: Path) -> list[Path]:
    """Save `fig` as PNG and SVG with reproducible bytes (fixed SVG hash salt, no date or software stamp).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save, at 100 dpi.
    path_stem : Path
        The file path without its suffix: ``<path_stem>.png`` and ``<path_stem>.svg`` are written.

    Returns
    -------
    paths : list of Path
        The PNG's path, then the SVG's.
    """
    import matplotlib

    paths = []
    with matplotlib.rc_context({"svg.hashsalt": "handeye", "svg.fonttype": "path"}):
        for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
            p = path_stem.with_suffix("." + ext)
            fig.savefig(p, format=ext, dpi=100, metadata=meta)
            paths.append(p)
    return paths
