"""First-order propagation of the rounding of printed numbers."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from ..core.validation import Array


def first_order_bound(f: Callable[[dict[str, Array]], Array], values: Mapping[str, Array], half_units: Mapping[str, Array],
                      *, step: float = 1e-6) -> Array:
    """Worst-case first-order change of ``f(values)`` when each input entry moves by its half-unit.

    ``Σ_k |∂f/∂x_k| · h_k`` with central differences; entries with ``h_k = 0`` (exact) are skipped.

    Parameters
    ----------
    f : callable
        Maps a dict of arrays (same keys and shapes as `values`) to an array or float.
    values : mapping of str to ndarray
        Where to linearise.
    half_units : mapping of str to ndarray
        Rounding half-unit of each entry, for the keys that are rounded.
    step : float
        Central-difference step, in each entry's own unit.

    Returns
    -------
    bound : ndarray
        Shape of ``f(values)``: the largest change of each output entry, in its unit.
    """
    base = {k: np.array(v, dtype=float) for k, v in values.items()}
    out = np.zeros_like(np.asarray(f(base), dtype=float))
    for name, h in half_units.items():
        h = np.asarray(h, dtype=float)
        for idx in zip(*np.nonzero(h)):
            plus = {k: v.copy() for k, v in base.items()}
            minus = {k: v.copy() for k, v in base.items()}
            plus[name][idx] += step
            minus[name][idx] -= step
            out = out + np.abs((np.asarray(f(plus)) - np.asarray(f(minus))) / (2 * step)) * h[idx]
    return out
