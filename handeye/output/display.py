"""Display helpers for the notebooks: rounded matrices, fixed-format numbers at a reproducible precision, figures
shown inline as PNG.

Notebooks import these instead of defining helpers in cells.  Figures are rendered to PNG bytes
here (with reproducible metadata) and displayed as images, so a notebook's stored output holds the
picture — not the text ``<Figure size …>`` that a bare matplotlib ``Figure`` leaves.
"""

from __future__ import annotations

import io
import math

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array


def show(M: ArrayLike, decimals: int = 4) -> Array:
    """`M` rounded for display, with ``-0.0`` turned into ``0.0``.

    Parameters
    ----------
    M : array_like
        Any array (a transform, a vector), in its own unit.
    decimals : int
        Decimals kept.

    Returns
    -------
    ndarray
        Same shape, rounded.
    """
    return np.round(np.asarray(M, dtype=float), decimals) + 0.0


#: The largest difference in a detected corner between two machines that the stored outputs allow for (px): ten times
#: the ~1e-5 px that last-bit differences in rendering and sub-pixel refinement make between CPUs (the size the
#: other-machine emulation, ``HANDEYE_EMULATE_CORNER_JITTER_PX``, uses).  docs/reproducibility.md.
CROSS_MACHINE_CORNER_PX = 1e-4


def decimals_for(sensitivity_per_px: float, *, corner_px: float = CROSS_MACHINE_CORNER_PX, most: int = 4) -> int:
    """Decimals at which a number that comes through detected corners is reproduced on another machine.

    A quantity that moves `sensitivity_per_px` of its units per pixel of corner error differs between machines by
    up to ``sensitivity_per_px · corner_px``; it is shown to the finest step ``10**-d`` not below that (and to at
    most `most` decimals), so two machines print it alike up to a rounding flip of one unit in the last digit —
    which the notebooks' comparison allows (cell tag ``last-digit``, notebooks/conftest.py).

    Parameters
    ----------
    sensitivity_per_px : float
        Units of the quantity per pixel of corner error (e.g. mm/px), > 0; measured by moving every corner by
        1e-5 px (``HANDEYE_EMULATE_CORNER_JITTER_PX``) and dividing the largest change by 1e-5.
    corner_px : float
        The cross-machine corner difference allowed for, px.
    most : int
        The most decimals ever shown.

    Returns
    -------
    int
        Decimals d ≥ 0.

    Examples
    --------
    >>> decimals_for(540.0)  # X's translation in notebook 06: 540 mm/px × 1e-4 px = 0.054 mm → 0.1 mm
    1
    """
    if not (sensitivity_per_px > 0 and math.isfinite(sensitivity_per_px)):
        raise ValueError(f"`sensitivity_per_px`: expected a finite number > 0, got {sensitivity_per_px!r}")
    step = sensitivity_per_px * corner_px
    return int(min(most, max(0, math.floor(-math.log10(step) + 1e-12))))


def fixed(M: ArrayLike, decimals: int | list[int]) -> str:
    """`M` (a vector or a matrix) as text, every entry to `decimals` decimals (one per column if a list), no ``-0``.

    Unlike numpy's printing, the number of decimals does not depend on the values (numpy drops trailing zeros), so
    the same quantity prints in the same format on every machine.  Columns are right-aligned.

    Parameters
    ----------
    M : array_like, shape (n,) or (n, m)
        The numbers, in their own unit.
    decimals : int or list of int
        Decimals for every entry, or one per column.

    Returns
    -------
    str
        One line per row.
    """
    A = np.atleast_2d(np.asarray(M, dtype=float))
    d = [int(decimals)] * A.shape[1] if np.ndim(decimals) == 0 else [int(x) for x in decimals]  # type: ignore[union-attr]
    if len(d) != A.shape[1]:
        raise ValueError(f"`decimals`: expected one number or one per column ({A.shape[1]}), got {len(d)}")
    cells = [[f"{round(float(x), k) + 0.0:.{k}f}" for x, k in zip(row, d)] for row in A]
    widths = [max(len(row[j]) for row in cells) for j in range(A.shape[1])]
    lines = ["[" + "  ".join(c.rjust(w) for c, w in zip(row, widths)) + "]" for row in cells]
    if np.ndim(M) == 1:
        return lines[0]
    return "[" + "\n ".join(lines) + "]"


def png_bytes(fig, *, dpi: int = 100) -> bytes:
    """A matplotlib figure as PNG bytes (no software or date metadata: the same bytes every run).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : int
        Resolution, dots per inch.

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


class FigureImage:
    """A figure rendered once to PNG, shown inline by Jupyter (``_repr_png_``) with a short text form."""

    def __init__(self, fig, *, dpi: int = 100, alt: str | None = None) -> None:
        self.png = png_bytes(fig, dpi=dpi)
        title = fig.get_suptitle() if hasattr(fig, "get_suptitle") else ""
        if not title and fig.axes:
            title = fig.axes[0].get_title()
        self.alt = alt or title or "figure"

    def _repr_png_(self) -> bytes:
        return self.png

    def __repr__(self) -> str:
        return f"[figure: {self.alt}]"


def show_figure(fig, *, dpi: int = 100, alt: str | None = None) -> FigureImage:
    """Return `fig` as an inline image for a notebook cell (its text form names the figure).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to show.
    dpi : int
        Resolution of the PNG, dots per inch.
    alt : str, optional
        The text form (default the figure's title): what a notebook stores beside the PNG and nbval compares.

    Returns
    -------
    FigureImage
        Shown inline by Jupyter; its ``repr`` is ``[figure: <alt>]``.
    """
    return FigureImage(fig, dpi=dpi, alt=alt)
