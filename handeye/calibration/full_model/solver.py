"""The full model's Levenberg–Marquardt: the package's one loop (:mod:`handeye.calibration.levenberg_marquardt`) on its block normal equations.

Each view's corners depend on the ≤ 17 shared parameters (X, the board, the intrinsics) and on the view's own 6
(δp_i, δω_i) (:meth:`~handeye.calibration.full_model.model._Model.compact_normal_equations`), so each step solves a
≤ 17 × 17 system after eliminating the views' 6 × 6 blocks by the Schur complement, as in bundle adjustment.

References
----------
.. [1] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164–168, 1944.
.. [2] D. W. Marquardt, *Journal of the SIAM* 11(2), 431–441, 1963.
.. [3] B. Triggs, P. F. McLauchlan, R. I. Hartley, A. W. Fitzgibbon, "Bundle adjustment — a modern synthesis",
   LNCS 1883, 298–372, 2000.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...core.validation import Array
from ..levenberg_marquardt import (LMResult, Posterior, SchurSolution, inverse_information, levenberg_marquardt,
                                   posterior_from_normal_equations, schur_solve)
from .model import _Model

#: Levenberg–Marquardt: stop when a step lowers the cost by less than this fraction, or after MAX_ITERATIONS.
RELATIVE_DECREASE_TOL = 1e-12
#: ... or when the step is below this many posterior σ in every parameter (``max |δ_i|·√H_ii``).
SCALED_STEP_TOL = 1e-9
MAX_ITERATIONS = 100

# the loop's pieces under the names the full model's modules used before the loop was shared
_schur_solve, _posterior_from_normal_equations, _inverse_information = schur_solve, posterior_from_normal_equations, inverse_information


def _step_from(model: _Model) -> Callable[[Array, Array], Array]:
    """``(δ_s, δ_o) ↦`` the free-parameter step of `model` (θ's order), its free masks read once."""
    lay = model.layout
    fs, fo = model.free[lay.shared_index], model.free[lay.own_index[0]]
    shared, own = lay.shared_index[fs], lay.own_index[:, fo]

    def step(d_s: Array, d_o: Array) -> Array:
        full = np.zeros(len(model.free))
        full[shared] = d_s
        full[own] = d_o
        return full[model.free]

    return step


def _levenberg_marquardt(model: _Model, x0: Array) -> LMResult:
    """Minimise rᵀr of `model` over its free parameters from `x0` (:func:`~handeye.calibration.levenberg_marquardt.levenberg_marquardt`).

    Returns the minimum with the (undamped) block normal equations there, for the covariance.
    """
    return levenberg_marquardt(lambda x: model.compact_normal_equations(model.full(x)), x0, step_from=_step_from(model),
                               ftol=RELATIVE_DECREASE_TOL, xtol_scaled=SCALED_STEP_TOL, max_iterations=MAX_ITERATIONS)


__all__ = ["LMResult", "MAX_ITERATIONS", "Posterior", "RELATIVE_DECREASE_TOL", "SCALED_STEP_TOL", "SchurSolution"]
