"""Small numerical tools shared by the bounds and the tests of analytic Jacobians."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .validation import Array


def jacobian_from_differences(f: Callable[[Array], Array], x: Array, *, step: float = 1e-6) -> Array:
    """Central-difference Jacobian of `f` at `x`, shape (len(f(x)), len(x)).

    Parameters
    ----------
    f : callable
        Maps a parameter vector (p,) to a residual vector (m,).
    x : ndarray, shape (p,)
        Where the Jacobian is taken.
    step : float
        The difference step, in the units of `x` (truncation error O(step²), rounding O(ε/step)).

    Returns
    -------
    J : ndarray, shape (m, p)
        ``∂f/∂x``, column k from ``(f(x + step·e_k) − f(x − step·e_k)) / (2·step)``.
    """
    if not step > 0:
        raise ValueError(f"`step`: expected a positive number, got {step!r}")
    x = np.asarray(x, dtype=float)
    cols = []
    for k in range(len(x)):
        e = np.zeros_like(x)
        e[k] = step
        cols.append((f(x + e) - f(x - e)) / (2 * step))
    return np.array(cols).T
