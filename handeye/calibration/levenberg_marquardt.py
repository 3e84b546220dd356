"""The package's one Levenberg–Marquardt loop, on block normal equations with each view's own parameters eliminated.

A bundle adjustment's parameters split into k *shared* ones (X, the board, the intrinsics) and, per view, l *own*
ones (the full model's pose corrections; none for the reprojection bundle adjustment).  The views do not couple
directly, so the normal equations ``H·δ = −g`` have the arrow shape

``[[H_ss, H_so,1 … H_so,n], [H_so,iᵀ, H_oo,i (block diagonal)]]``

and each step eliminates the views' l × l blocks (the Schur complement ``S = H_ss − Σ H_so,i H_oo,i⁻¹ H_so,iᵀ``),
factorising only k × k and l × l matrices, never the (k + n·l)² system.  The caller supplies the normal equations
at a point (:class:`BlockNormalEquations`, the Gauss–Newton ones ``JᵀJ``, ``Jᵀr`` of its whitened or robustly
weighted residuals) and how a shared and per-view step map onto its parameter vector.

Users: :func:`handeye.calibration.full_model.ba_full` (k ≤ 17, l ≤ 6) and
:func:`handeye.calibration.bundle.ba_reprojection_stacked` (k = 12, l = 0).

References
----------
.. [1] K. Levenberg, "A method for the solution of certain non-linear problems in least squares",
   *Quarterly of Applied Mathematics* 2(2), 164–168, 1944.
.. [2] D. W. Marquardt, "An algorithm for least-squares estimation of nonlinear parameters",
   *Journal of the SIAM* 11(2), 431–441, 1963.
.. [3] B. Triggs, P. F. McLauchlan, R. I. Hartley, A. W. Fitzgibbon, "Bundle adjustment — a modern synthesis",
   *Vision Algorithms: Theory and Practice*, LNCS 1883, 298–372, 2000 (§6.1, the Schur complement).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..core.validation import Array, DegenerateMotionError

#: Floor of the damping's diagonal (Marquardt's scaling), so that a parameter without information still gets a step.
DIAGONAL_FLOOR = 1e-12
#: The damping λ's start, factor and bounds: ×10 after a step that does not lower the cost, ÷10 after one that does.
LAMBDA_START, LAMBDA_FACTOR, LAMBDA_MIN, LAMBDA_MAX = 1e-3, 10.0, 1e-12, 1e12


@dataclass(frozen=True)
class BlockNormalEquations:
    """The normal equations in block form over the free parameters, and the cost.

    s are the free shared parameters (k), o each view's free own ones (l, the same for every view); views do not
    couple directly.

    Attributes
    ----------
    H_ss : ndarray, shape (k, k)
    H_so : ndarray, shape (n, k, l)
    H_oo : ndarray, shape (n, l, l)
    g_s : ndarray, shape (k,)
    g_o : ndarray, shape (n, l)
    free_shared : ndarray of bool, shape (n_shared,)
        Which shared parameters (block order) are free.
    free_own : ndarray of bool, shape (n_own,)
        Which of a view's own parameters are free (the same for every view).
    cost : float
        The cost whose Gauss–Newton normal equations these are (rᵀr of whitened residuals for the full model).
    """

    H_ss: Array
    H_so: Array
    H_oo: Array
    g_s: Array
    g_o: Array
    free_shared: Array
    free_own: Array
    cost: float


class SchurSolution(NamedTuple):
    """The solution of the block normal equations (:func:`schur_solve`)."""

    d_shared: Array  #: (k,), δ_s
    d_own: Array  #: (n, l), δ_o
    S: Array  #: (k, k), the reduced (shared) matrix
    H_oo_inv: Array  #: (n, l, l)


class Posterior(NamedTuple):
    """H⁻¹ from the block normal equations (:func:`posterior_from_normal_equations`)."""

    shared: Array  #: (k, k), Σ_ss
    own: Array  #: (n, l, n, l), Σ_oo


@dataclass(frozen=True)
class LMResult:
    """What :func:`levenberg_marquardt` found.

    Attributes
    ----------
    x : ndarray, shape (p,)
        The parameters at the minimum.
    cost : float
        The cost there.
    iterations : int
        Outer iterations (a rejected last one included).
    evaluations : int
        Calls of the normal equations.
    converged : bool
        A stopping test held (False: the iteration limit).
    message : str
        Which test stopped the loop.
    normal_equations : BlockNormalEquations
        The (undamped) normal equations at `x`, for the covariance.
    """

    x: Array
    cost: float
    iterations: int
    evaluations: int
    converged: bool
    message: str
    normal_equations: BlockNormalEquations


def schur_solve(H_ss: Array, H_so: Array, H_oo: Array, g_s: Array, g_o: Array) -> SchurSolution:
    """Solve the block normal equations H·δ = −g by eliminating each view's own parameters (Schur complement).

    Parameters
    ----------
    H_ss, H_so, H_oo : ndarray, shapes (k, k), (n, k, l), (n, l, l)
        The blocks of H (:class:`BlockNormalEquations`); l may be 0 (no per-view parameters).
    g_s, g_o : ndarray, shapes (k,), (n, l)
        The gradient's blocks.

    Returns
    -------
    SchurSolution
        δ_s (k,), δ_o (n, l), the reduced matrix S (k, k) and H_oo⁻¹ (n, l, l); only k × k and l × l matrices
        are factorised.

    References
    ----------
    .. [1] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000, §6.1.
    """
    if H_oo.shape[1] == 0:  # no per-view parameters: S is H_ss
        return SchurSolution(np.linalg.solve(H_ss, -g_s), g_o, H_ss, H_oo)
    Hoo_inv = np.linalg.inv(H_oo)
    W = H_so @ Hoo_inv  # (n, k, l)
    S = H_ss - np.einsum("nkl,nml->km", W, H_so)
    rhs = -g_s + np.einsum("nkl,nl->k", W, g_o)
    d_s = np.linalg.solve(S, rhs)
    d_o = -(Hoo_inv @ (g_o + np.transpose(H_so, (0, 2, 1)) @ d_s)[..., None])[..., 0]
    return SchurSolution(d_s, d_o, S, Hoo_inv)


def levenberg_marquardt(normal_equations: Callable[[Array], BlockNormalEquations], x0: Array, *,
                        step_from: Callable[[Array, Array], Array], ftol: float, xtol: float = 0.0, xtol_scaled: float = 0.0,
                        max_iterations: int) -> LMResult:
    """Minimise a cost by Levenberg–Marquardt with Marquardt's diagonal scaling, on block normal equations.

    Each iteration solves ``(H + λ·diag H) δ = −g`` by :func:`schur_solve`; a step that does not lower the cost
    is retried with λ ×10 (up to :data:`LAMBDA_MAX`), an accepted one divides λ by 10.  Stops when the cost falls
    by ≤ ``ftol`` of its new value, when ``|δ| ≤ xtol·(xtol + |x|)`` (scipy's test), when
    ``max |δ_i|·√H_ii < xtol_scaled`` (the step in units of the parameters' σ), when no step lowers the cost (a
    refused step below either step tolerance counts: the minimum is reached to it), or after `max_iterations`.
    A tolerance of 0 turns its test off.

    Parameters
    ----------
    normal_equations : callable
        ``x ↦ BlockNormalEquations`` at parameters x (p,): H, g and the cost.
    x0 : ndarray, shape (p,)
        The start.
    step_from : callable
        ``(δ_s (k,), δ_o (n, l)) ↦ δ (p,)``: the blocks' step as a step of x.
    ftol, xtol, xtol_scaled : float
        The stopping tolerances (≥ 0; see above).
    max_iterations : int
        The iteration limit.

    Returns
    -------
    LMResult
        The minimum, the cost there, the counts, the stopping reason and the undamped normal equations there.

    References
    ----------
    .. [1] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164–168, 1944.
    .. [2] D. W. Marquardt, *Journal of the SIAM* 11(2), 431–441, 1963.
    .. [3] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    x = np.array(x0, dtype=float)
    cur = normal_equations(x)
    lam, evaluations, it, converged, message = LAMBDA_START, 1, 0, False, "iteration limit reached"
    for it in range(1, max_iterations + 1):
        ds = np.maximum(np.diag(cur.H_ss), DIAGONAL_FLOOR)
        do = np.maximum(np.diagonal(cur.H_oo, axis1=1, axis2=2), DIAGONAL_FLOOR)
        while True:
            damped_oo = cur.H_oo + lam * (do[..., None] * np.eye(cur.H_oo.shape[1]))
            d_s, d_o, _, _ = schur_solve(cur.H_ss + lam * np.diag(ds), cur.H_so, damped_oo, cur.g_s, cur.g_o)
            step = step_from(d_s, d_o)
            new = normal_equations(x + step)
            evaluations += 1
            small_step = np.linalg.norm(step) <= xtol * (xtol + np.linalg.norm(x))
            scaled = max(np.max(np.abs(d_s) * np.sqrt(ds), initial=0.0), np.max(np.abs(d_o) * np.sqrt(do), initial=0.0))
            # accepted; or refused while already below a step tolerance (at the minimum to it: a smaller one cannot
            # lower the cost by more than rounding, as MINPACK's test on its trust radius); or λ at its bound
            if new.cost <= cur.cost or small_step or scaled < xtol_scaled or lam > LAMBDA_MAX:
                break
            lam *= LAMBDA_FACTOR
        if new.cost > cur.cost:  # no step lowers the cost: at the minimum to the tolerances or to rounding
            converged, message = True, "no step lowers the cost"
            break
        decrease = cur.cost - new.cost
        x, cur, lam = x + step, new, max(lam / LAMBDA_FACTOR, LAMBDA_MIN)
        if decrease <= ftol * max(cur.cost, 1e-300) or small_step or scaled < xtol_scaled:
            converged = True
            message = "the step is below `xtol`" if small_step else ("the scaled step is below `xtol_scaled`" if scaled < xtol_scaled
                                                                     else "the cost falls by less than `ftol`")
            break
    return LMResult(x=x, cost=cur.cost, iterations=it, evaluations=evaluations, converged=converged, message=message,
                    normal_equations=cur)


def posterior_from_normal_equations(ne: BlockNormalEquations) -> Posterior:
    """Σ_ss and Σ_oo of H⁻¹ from the block normal equations: the shared block and the own blocks.

    Σ_ss = S⁻¹ (S the Schur complement, checked by :func:`inverse_information`), Σ_oo,ij = δ_ij H_oo,i⁻¹ + W_iᵀ Σ_ss W_j
    with W_i = H_so,i H_oo,i⁻¹.

    Parameters
    ----------
    ne : BlockNormalEquations
        At the minimum (whitened residuals: H⁻¹ is the covariance).

    Returns
    -------
    Posterior
        Σ_ss (k, k) and Σ_oo (n, l, n, l).

    Raises
    ------
    DegenerateMotionError
        S is singular (:func:`inverse_information`).
    """
    H_so, H_oo = ne.H_so, ne.H_oo
    _, _, S, Hoo_inv = schur_solve(ne.H_ss, H_so, H_oo, ne.g_s, ne.g_o)
    C = inverse_information(S)
    W = H_so @ Hoo_inv
    n, l = H_oo.shape[0], H_oo.shape[1]
    # W_iᵀ Σ_ss W_j for every pair as one product of the stacked W (np.einsum of the three operands at once
    # summed over k and m for every (i, j): 1.1 s of a 200-view ba_full fit, issue 19)
    W_stacked = W.transpose(0, 2, 1).reshape(n * l, W.shape[1])
    C_oo = (W_stacked @ C @ W_stacked.T).reshape(n, l, n, l)
    for i in range(n):
        C_oo[i, :, i, :] += Hoo_inv[i]
    return Posterior(C, C_oo)


def inverse_information(H: Array) -> Array:
    """H⁻¹ of an information matrix JᵀJ, refusing a singular one (X or the board pose unobservable).

    The test is on the correlation form of H (unit diagonal): its smallest eigenvalue below 1e-12
    (a singular value of the scaled J below 1e-6 of the largest; healthy designs sit above 1e-3).

    Parameters
    ----------
    H : ndarray, shape (p, p)
        Symmetric positive semi-definite.

    Returns
    -------
    ndarray, shape (p, p)
        H⁻¹.

    Raises
    ------
    DegenerateMotionError
        H is singular to that test.
    """
    d = np.sqrt(np.maximum(np.diag(H), 1e-300))
    e = np.linalg.eigvalsh(H / np.outer(d, d))
    if e[0] < 1e-12 * e[-1]:
        raise DegenerateMotionError(
            f"the design does not determine every parameter of the full model (condition number {np.sqrt(e[-1] / max(e[0], 1e-300)):.3g}); "
            "the motions must turn the arm about two non-parallel axes, or, if they only translate, the board origin must be touched")
    return np.linalg.inv(H)


__all__ = ["BlockNormalEquations", "LMResult", "Posterior", "SchurSolution", "inverse_information", "levenberg_marquardt",
           "posterior_from_normal_equations", "schur_solve"]
