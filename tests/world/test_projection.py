"""The shared camera model: its closed-form Jacobian against finite differences, with every distortion term."""

from __future__ import annotations

import numpy as np
from scipy.optimize._numdiff import approx_derivative

from handeye.world.camera import PinholeCamera, project_points
from handeye.world.projection import INTRINSIC_NAMES, Intrinsics, projection_from_camera_points

DIST = (0.12, -0.3, 0.002, -0.003, 0.05)  # every one of OpenCV's five coefficients non-zero


def _points(rng: np.random.Generator) -> np.ndarray:
    """Camera-frame points 0.4–0.8 m away, up to ~30° off the axis (r² up to ~0.3: every distortion term matters)."""
    return np.column_stack([rng.uniform(-250, 250, (40, 2)), rng.uniform(400, 800, 40)])


def test_jacobian_with_respect_to_the_point_matches_finite_differences():
    rng = np.random.default_rng(21)
    camera = Intrinsics(1100.0, 1105.0, 641.0, 478.0, DIST)
    P = _points(rng)
    proj = projection_from_camera_points(P, camera, jacobian=True)
    for k in range(len(P)):
        numeric = approx_derivative(lambda p: projection_from_camera_points(p, camera).uv, P[k], method="3-point")
        # central differences with scipy's step (~6e-6 relative) on pixels of ~1e3 px: errors ~1e-6 of the largest entry
        np.testing.assert_allclose(proj.d_point[k], numeric, atol=1e-6 * np.abs(proj.d_point[k]).max())


def test_jacobian_with_respect_to_the_intrinsics_matches_finite_differences():
    rng = np.random.default_rng(22)
    kappa = np.array([1100.0, 1105.0, 641.0, 478.0, *DIST])
    P = _points(rng)

    def uv_of(k: np.ndarray) -> np.ndarray:
        return projection_from_camera_points(P, Intrinsics(*k[:4], tuple(k[4:]))).uv.ravel()

    analytic = projection_from_camera_points(P, Intrinsics(*kappa[:4], tuple(kappa[4:])), intrinsics_jacobian=True).d_intrinsics
    assert analytic.shape == (len(P), 2, len(INTRINSIC_NAMES))
    numeric = approx_derivative(uv_of, kappa, method="3-point").reshape(len(P), 2, len(INTRINSIC_NAMES))
    # the distortion columns are ~1e3 px per unit, the focal ones ~0.3: 1e-6 relative to each column's largest entry
    scale = np.abs(analytic).max(axis=(0, 1))
    np.testing.assert_allclose(analytic / scale, numeric / scale, atol=1e-6)


def test_the_simulator_projects_through_the_shared_model():
    rng = np.random.default_rng(23)
    camera = PinholeCamera(width=1280, height=960, fx=1100.0, fy=1105.0, cx=641.0, cy=478.0, dist=DIST)
    P = _points(rng)
    uv = project_points(camera, np.eye(4), P, check_view=False)
    np.testing.assert_array_equal(uv, projection_from_camera_points(P, camera).uv)  # the same arithmetic, to the bit
