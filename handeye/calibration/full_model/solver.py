"""Levenberg–Marquardt on the full model's block normal equations, the views eliminated by the Schur complement."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...core.validation import Array, DegenerateMotionError
from .layout import BlockNormalEquations
from .model import _Model

#: Levenberg–Marquardt: stop when a step lowers the cost by less than this fraction, or after MAX_ITERATIONS.
RELATIVE_DECREASE_TOL = 1e-12
MAX_ITERATIONS = 100


@dataclass(frozen=True)
class LMResult:
    """What :func:`_levenberg_marquardt` found: the free parameters, rᵀr there, the iterations, and the block normal equations there."""

    x: Array
    cost: float
    iterations: int
    normal_equations: BlockNormalEquations


class SchurSolution(NamedTuple):
    """The solution of the block normal equations (:func:`_schur_solve`)."""

    d_shared: Array  #: (k,), δ_s
    d_own: Array  #: (n, l), δ_o
    S: Array  #: (k, k), the reduced (shared) matrix
    H_oo_inv: Array  #: (n, l, l)


class Posterior(NamedTuple):
    """H⁻¹ from the block normal equations (:func:`_posterior_from_normal_equations`)."""

    shared: Array  #: (k, k), Σ_ss
    own: Array  #: (n, l, n, l), Σ_oo


def _schur_solve(H_ss: Array, H_so: Array, H_oo: Array, g_s: Array, g_o: Array) -> SchurSolution:
    """Solve the block normal equations H·δ = −g by eliminating each view's own parameters (Schur complement).

    Returns δ_s, δ_o, the reduced (shared) matrix S and H_oo⁻¹; only k × k and l × l matrices are
    factorised (k ≤ 17, l ≤ 6), never the whole (k + n·l)².
    """
    Hoo_inv = np.linalg.inv(H_oo) if H_oo.shape[1] else H_oo
    W = H_so @ Hoo_inv  # (n, k, l)
    S = H_ss - np.einsum("nkl,nml->km", W, H_so)
    rhs = -g_s + np.einsum("nkl,nl->k", W, g_o)
    d_s = np.linalg.solve(S, rhs)
    d_o = -(Hoo_inv @ (g_o + np.transpose(H_so, (0, 2, 1)) @ d_s)[..., None])[..., 0] if H_oo.shape[1] else g_o
    return SchurSolution(d_s, d_o, S, Hoo_inv)


def _pack(model: "_Model", d_s: Array, d_o: Array, fs: Array, fo: Array) -> Array:
    """A free-parameter vector from its shared (k,) and own (n, l) parts, `fs` and `fo` their free masks."""
    lay = model.layout
    full = np.zeros(len(model.free))
    full[lay.shared_index[fs]] = d_s
    full[lay.own_index[:, fo]] = d_o
    return full[model.free]


def _levenberg_marquardt(model: "_Model", x0: Array) -> LMResult:
    """Minimise rᵀr of `model` by Levenberg–Marquardt (Marquardt's diagonal scaling) on the block normal equations.

    The sparse structure is used directly: each view's corners depend on the ≤ 17 shared
    parameters and on its own 6 (:meth:`_Model.compact_normal_equations`), so each step solves a
    ≤ 17 × 17 system after eliminating the views' 6 × 6 blocks (:func:`_schur_solve`), as in
    bundle adjustment.  Returns the (undamped) block normal equations at the minimum, for the covariance.
    """
    x = np.array(x0, dtype=float)
    cur = model.compact_normal_equations(model.full(x))
    lam = 1e-3
    it = 0
    for it in range(1, MAX_ITERATIONS + 1):
        H_ss, H_so, H_oo, cost = cur.H_ss, cur.H_so, cur.H_oo, cur.cost
        ds, do = np.maximum(np.diag(H_ss), 1e-300), np.maximum(np.diagonal(H_oo, axis1=1, axis2=2), 1e-300)
        while True:
            d_s, d_o, _, _ = _schur_solve(H_ss + lam * np.diag(ds), H_so, H_oo + lam * (do[..., None] * np.eye(H_oo.shape[1])), cur.g_s, cur.g_o)
            step = _pack(model, d_s, d_o, cur.free_shared, cur.free_own)
            new = model.compact_normal_equations(model.full(x + step))
            if new.cost <= cost or lam > 1e12:
                break
            lam *= 10.0
        if new.cost > cost:  # no step lowers the cost: at the minimum to rounding
            break
        decrease = cost - new.cost
        x, cur = x + step, new
        lam = max(lam / 10.0, 1e-12)
        scaled = max(np.max(np.abs(d_s) * np.sqrt(ds)), np.max(np.abs(d_o) * np.sqrt(do), initial=0.0))
        if decrease <= RELATIVE_DECREASE_TOL * max(cur.cost, 1e-300) or scaled < 1e-9:
            break
    return LMResult(x=x, cost=cur.cost, iterations=it, normal_equations=cur)


def _posterior_from_normal_equations(ne: BlockNormalEquations) -> Posterior:
    """Σ_ss and Σ_oo of H⁻¹ from the block normal equations: the shared block (k, k) and the own blocks (n, l, n, l).

    Σ_ss = S⁻¹ (S the Schur complement, checked for singularity), Σ_oo,ij = δ_ij H_oo,i⁻¹ + W_iᵀ Σ_ss W_j
    with W_i = H_so,i H_oo,i⁻¹.
    """
    H_so, H_oo = ne.H_so, ne.H_oo
    _, _, S, Hoo_inv = _schur_solve(ne.H_ss, H_so, H_oo, ne.g_s, ne.g_o)
    C = _inverse_information(S)
    W = H_so @ Hoo_inv
    n, l = H_oo.shape[0], H_oo.shape[1]
    C_oo = np.einsum("ikl,km,jmq->iljq", W, C, W)
    for i in range(n):
        C_oo[i, :, i, :] += Hoo_inv[i]
    return Posterior(C, C_oo)


def _inverse_information(H: Array) -> Array:
    """H⁻¹ of an information matrix JᵀJ, refusing a singular one (X or the board pose unobservable).

    The test is on the correlation form of H (unit diagonal): its smallest eigenvalue below 1e-12
    (a singular value of the scaled J below 1e-6 of the largest; healthy designs sit above 1e-3).
    """
    d = np.sqrt(np.maximum(np.diag(H), 1e-300))
    e = np.linalg.eigvalsh(H / np.outer(d, d))
    if e[0] < 1e-12 * e[-1]:
        raise DegenerateMotionError(
            f"the design does not determine every parameter of the full model (condition number {np.sqrt(e[-1] / max(e[0], 1e-300)):.3g}); "
            "the motions must turn the arm about two non-parallel axes, or, if they only translate, the board origin must be touched")
    return np.linalg.inv(H)
