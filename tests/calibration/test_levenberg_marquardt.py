"""The one Levenberg–Marquardt core: the Schur-eliminated steps reach the dense problem's minimum and covariance."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares

from handeye.calibration.levenberg_marquardt import BlockNormalEquations, levenberg_marquardt, posterior_from_normal_equations

T = np.linspace(0.0, 2.0, 9)  # sample times of every "view"


def _problem(rng: np.random.Generator, n: int = 5):
    """Views i = 0…n−1 observe y_ij = b·exp(a·t_j) + c_i + d_i·t_j: shared (a, b), own (c_i, d_i), noise 0.01."""
    a, b = -0.7, 2.0
    c, d = rng.normal(0, 1, n), rng.normal(0, 0.5, n)
    y = b * np.exp(a * T)[None] + c[:, None] + d[:, None] * T[None] + 0.01 * rng.standard_normal((n, len(T)))
    return y


def _split(x: np.ndarray, n: int):
    return x[:2], x[2:].reshape(n, 2)  # (a, b), then (c_i, d_i) view by view


def _residuals_and_blocks(x: np.ndarray, y: np.ndarray):
    n = len(y)
    (a, b), own = _split(x, n)
    e = np.exp(a * T)
    r = b * e[None] + own[:, :1] + own[:, 1:] * T[None] - y  # (n, m)
    J_s = np.broadcast_to(np.stack([b * T * e, e], axis=-1), (n, len(T), 2))  # ∂r/∂(a, b)
    J_o = np.broadcast_to(np.stack([np.ones_like(T), T], axis=-1), (n, len(T), 2))  # ∂r/∂(c_i, d_i)
    return r, J_s, J_o


def _normal_equations(y: np.ndarray):
    def ne(x: np.ndarray) -> BlockNormalEquations:
        r, J_s, J_o = _residuals_and_blocks(x, y)
        JsT, JoT = np.transpose(J_s, (0, 2, 1)), np.transpose(J_o, (0, 2, 1))
        return BlockNormalEquations(H_ss=(JsT @ J_s).sum(axis=0), H_so=JsT @ J_o, H_oo=JoT @ J_o, g_s=(JsT @ r[..., None]).sum(axis=0)[:, 0],
                                    g_o=(JoT @ r[..., None])[..., 0], free_shared=np.ones(2, bool), free_own=np.ones(2, bool),
                                    cost=float(np.sum(r**2)))
    return ne


def test_the_schur_eliminated_minimum_and_covariance_are_the_dense_problems():
    y = _problem(np.random.default_rng(31))
    n = len(y)
    x0 = np.concatenate([[-0.3, 1.0], np.zeros(2 * n)])
    res = levenberg_marquardt(_normal_equations(y), x0, step_from=lambda d_s, d_o: np.concatenate([d_s, d_o.ravel()]),
                              ftol=1e-14, xtol_scaled=1e-10, max_iterations=100)
    dense = least_squares(lambda x: _residuals_and_blocks(x, y)[0].ravel(), x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert res.converged and res.iterations < 50
    # the same minimum, measured in the parameters' σ (noise 0.01): stopping when χ² falls by ≤ 1e-14 of itself leaves
    # the parameters ≲ √(1e-14·45 residuals) ≈ 1e-6 σ from the minimum (measured: 2e-7 σ); 1e-5 σ is that with margin
    C = np.linalg.inv(dense.jac.T @ dense.jac)
    np.testing.assert_array_less(np.abs(res.x - dense.x) / (0.01 * np.sqrt(np.diag(C))), 1e-5)
    assert res.cost == pytest.approx(2 * dense.cost, rel=1e-10)  # rᵀr here, ½rᵀr in scipy
    # the posterior's blocks are those of (JᵀJ)⁻¹ of the dense Jacobian
    post = posterior_from_normal_equations(res.normal_equations)
    np.testing.assert_allclose(post.shared, C[:2, :2], rtol=1e-6)
    own = C[2:, 2:].reshape(n, 2, n, 2)
    np.testing.assert_allclose(post.own, own, atol=1e-6 * np.abs(own).max())


def test_without_per_view_parameters_it_solves_rosenbrock():
    """l = 0 (the reprojection bundle adjustment's case): Rosenbrock's valley as residuals (10(x₁ − x₀²), 1 − x₀), minimum (1, 1)."""
    def ne(x: np.ndarray) -> BlockNormalEquations:
        r = np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]])
        J = np.array([[-20 * x[0], 10.0], [-1.0, 0.0]])
        return BlockNormalEquations(H_ss=J.T @ J, H_so=np.zeros((0, 2, 0)), H_oo=np.zeros((0, 0, 0)), g_s=J.T @ r, g_o=np.zeros((0, 0)),
                                    free_shared=np.ones(2, bool), free_own=np.zeros(0, bool), cost=float(r @ r))

    res = levenberg_marquardt(ne, np.array([-1.2, 1.0]), step_from=lambda d_s, d_o: d_s, ftol=0.0, xtol=1e-12, max_iterations=200)
    assert res.converged
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-9)  # a zero-residual minimum: Gauss–Newton converges quadratically


def test_the_iteration_limit_is_reported():
    y = _problem(np.random.default_rng(32))
    res = levenberg_marquardt(_normal_equations(y), np.concatenate([[-0.3, 1.0], np.zeros(2 * len(y))]),
                              step_from=lambda d_s, d_o: np.concatenate([d_s, d_o.ravel()]), ftol=0.0, max_iterations=2)
    assert not res.converged and res.iterations == 2 and res.message == "iteration limit reached"
