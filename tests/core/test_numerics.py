import numpy as np
import pytest

from handeye.core.numerics import jacobian_from_differences


def test_jacobian_of_a_known_function():
    def f(x):
        return np.array([x[0] ** 2 * x[1], np.sin(x[1]), x[0] + 3 * x[1]])

    x = np.array([1.5, -0.7])
    exact = np.array([[2 * x[0] * x[1], x[0] ** 2], [0.0, np.cos(x[1])], [1.0, 3.0]])
    # central differences: truncation error ~ f''' h² / 6 ≈ 1e-12 at h = 1e-6, rounding ~ 1e-16 / 1e-6 = 1e-10
    np.testing.assert_allclose(jacobian_from_differences(f, x), exact, atol=1e-8)


def test_jacobian_rejects_a_non_positive_step():
    with pytest.raises(ValueError, match="`step`: expected a positive number, got 0"):
        jacobian_from_differences(lambda x: x, np.zeros(2), step=0)
