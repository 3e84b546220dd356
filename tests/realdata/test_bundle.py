"""The one reprojection bundle adjustment: its analytic Jacobian, and scipy's minimum of the same residuals."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize._numdiff import approx_derivative
from scipy.spatial.transform import Rotation

from scipy.optimize import least_squares

from handeye.calibration import estimators
from handeye.calibration.estimators import ba_reprojection_points, project
from handeye.calibration.solvers import pose_spread
from handeye.core.transforms import invert_transform, matrix_from_rotvec, rotvec_from_matrix, transform_from
from handeye.calibration.bundle import StackedViews, _project_with_jacobian, ba_reprojection_stacked, left_jacobian
from handeye.calibration.problem import Problem, target_points_for
from handeye.core.setups import EYE_IN_HAND
from handeye.core.validation import DegenerateMotionError
from handeye.world.camera import PinholeCamera


def _scene(rng: np.random.Generator, *, n_views: int = 6, dist=(0.0,) * 5, noise_px: float = 0.2, outlier_view: int | None = None):
    """Eye-in-hand views of a 6 × 5 grid (20 mm) from cameras tilted by ~17° (1σ) about random axes, 0.5–0.7 m away."""
    camera = PinholeCamera(width=1280, height=960, fx=1100.0, fy=1105.0, cx=641.0, cy=478.0, dist=dist)
    T_gripper2cam = transform_from(R=Rotation.from_rotvec([0.05, -0.1, 1.5]).as_matrix(), t=[30.0, -60.0, 80.0])
    j, i = np.mgrid[0:5, 0:6]
    points = np.column_stack([i.ravel() * 20.0 - 50.0, j.ravel() * 20.0 - 40.0, np.zeros(30)])
    T_target2base = transform_from(R=Rotation.from_rotvec([np.pi, 0.0, 0.2]).as_matrix(), t=[600.0, 50.0, 0.0])
    Ts, uvs = [], []
    for k in range(n_views):
        # the camera on its optical axis at 0.5–0.7 m from the grid's origin, looking at it (+z into the target)
        R_tilt = Rotation.from_rotvec(rng.normal(0.0, 0.3, 3)).as_matrix()
        T_cam2target = transform_from(R=R_tilt, t=R_tilt @ [0.0, 0.0, -rng.uniform(500.0, 700.0)])
        T_cam2base = T_target2base @ T_cam2target
        T_gripper2base = T_cam2base @ T_gripper2cam
        T_target2cam = invert_transform(T_cam2base) @ T_target2base
        pc = points @ T_target2cam[:3, :3].T + T_target2cam[:3, 3]
        uv = np.column_stack([camera.fx * pc[:, 0] / pc[:, 2] + camera.cx, camera.fy * pc[:, 1] / pc[:, 2] + camera.cy])
        uv = uv + rng.normal(0.0, noise_px, uv.shape) + (25.0 if k == outlier_view else 0.0)
        Ts.append(T_gripper2base)
        uvs.append(uv)
    return camera, np.stack(Ts), [points] * n_views, uvs, T_gripper2cam, T_target2base


def test_left_jacobian_is_the_derivative_of_the_rotated_vector_on_both_sides_of_the_series_switch():
    rng = np.random.default_rng(5)
    v = rng.normal(size=3)
    for theta in (0.0, 5e-5, 2e-4, 0.7, 3.0):
        r = rng.normal(size=3)
        r = r / np.linalg.norm(r) * theta
        numeric = approx_derivative(lambda x: Rotation.from_rotvec(x).apply(v), r, method="3-point")
        analytic = np.column_stack([np.cross(left_jacobian(r)[:, k], Rotation.from_rotvec(r).apply(v)) for k in range(3)])
        # central differences of a smooth O(1) function: truncation and rounding errors ~1e-10
        np.testing.assert_allclose(analytic, numeric, atol=1e-8)


@pytest.mark.parametrize("dist", [(0.0,) * 5, (0.12, -0.3, 0.002, -0.003, 0.05)], ids=["pinhole", "distorted"])
def test_analytic_jacobian_matches_finite_differences(dist):
    rng = np.random.default_rng(11)
    camera, G, objs, uvs, X, B = _scene(rng, dist=dist)
    data = StackedViews(objs, uvs, G)
    p = np.concatenate([Rotation.from_matrix(X[:3, :3]).as_rotvec() + 0.01, X[:3, 3] + 1.0,
                        Rotation.from_matrix(B[:3, :3]).as_rotvec() - 0.02, B[:3, 3] - 2.0])
    _, J = _project_with_jacobian(camera, data, p, jac=True)
    numeric = approx_derivative(lambda q: _project_with_jacobian(camera, data, q, jac=False)[0], p, method="3-point")
    # central differences with scipy's step (~6e-6 relative) on pixel coordinates of ~1e3: errors ~1e-6 of the largest entry
    np.testing.assert_allclose(J, numeric, atol=1e-6 * np.abs(J).max())


def _scipy_reference(*, image_points, object_points, camera, Ts_gripper2base, T_gripper2cam_init, T_target2base_init, loss, f_scale_px):
    """The package's first reprojection bundle adjustment: a loop over views, finite differences, scipy's least_squares."""
    x0 = np.concatenate([rotvec_from_matrix(T_gripper2cam_init[:3, :3]), T_gripper2cam_init[:3, 3],
                         rotvec_from_matrix(T_target2base_init[:3, :3]), T_target2base_init[:3, 3]])
    Ts_base2gripper = [invert_transform(G) for G in Ts_gripper2base]
    obs = np.concatenate(image_points).ravel()

    def residuals(p):
        X = transform_from(R=matrix_from_rotvec(p[:3]), t=p[3:6])
        B = transform_from(R=matrix_from_rotvec(p[6:9]), t=p[9:12])
        return np.concatenate([project(camera, X @ G_inv @ B, o) for G_inv, o in zip(Ts_base2gripper, object_points)]).ravel() - obs

    if loss == "linear":
        res = least_squares(residuals, x0, method="lm", xtol=1e-12, ftol=1e-12)
    else:
        res = least_squares(residuals, x0, method="trf", loss=loss, f_scale=f_scale_px, x_scale="jac", xtol=1e-10, ftol=1e-10)
    return transform_from(R=matrix_from_rotvec(res.x[:3]), t=res.x[3:6]), transform_from(R=matrix_from_rotvec(res.x[6:9]), t=res.x[9:12]), res


# soft L1 (calibrate's loss) and Huber are convex in the residual: one minimum, also with a view 25 px off;
# Cauchy is not, and with that view the two optimisers' paths end in different local minima, so it runs without it
@pytest.mark.parametrize("loss, outlier_view", [("linear", None), ("soft_l1", 2), ("huber", 2), ("cauchy", None)])
def test_same_minimum_as_scipys_least_squares(loss, outlier_view):
    rng = np.random.default_rng(7)
    camera, G, objs, uvs, X, B = _scene(rng, outlier_view=outlier_view, dist=(0.05, -0.1, 0.001, -0.001, 0.02))
    start = dict(T_gripper2cam_init=transform_from(R=Rotation.from_rotvec([0.06, -0.09, 1.52]).as_matrix(), t=[35.0, -55.0, 85.0]),
                 T_target2base_init=transform_from(R=Rotation.from_rotvec([np.pi, 0.02, 0.21]).as_matrix(), t=[605.0, 45.0, 3.0]))
    kw = dict(image_points=uvs, object_points=objs, camera=camera, Ts_gripper2base=G, loss=loss, f_scale_px=1.0, **start)
    X1, B1, r1 = _scipy_reference(**kw)
    X2, B2, r2 = ba_reprojection_stacked(**kw)
    assert r2.success
    # both stop at 1e-10 relative cost change; at a minimum the cost is flat to second order, so the parameters
    # agree to ~√1e-10 of their scale (rad, and mm over the 100 mm lever of the points): 1e-5 rad, 1e-3 mm
    np.testing.assert_allclose(X2[:3, :3], X1[:3, :3], atol=1e-5)
    np.testing.assert_allclose(X2[:3, 3], X1[:3, 3], atol=1e-3)
    np.testing.assert_allclose(B2[:3, 3], B1[:3, 3], atol=1e-3)
    assert r2.cost == pytest.approx(r1.cost, rel=1e-8)


def test_the_estimators_bundle_adjustment_is_the_stacked_one():
    camera, G, objs, uvs, X, B = _scene(np.random.default_rng(8))
    kw = dict(image_points=uvs, object_points=objs, camera=camera, Ts_gripper2base=G, T_gripper2cam_init=X, T_target2base_init=B)
    X1, B1, _ = ba_reprojection_points(**kw, loss="soft_l1")
    X2, B2, _ = ba_reprojection_stacked(**kw, loss="soft_l1")
    np.testing.assert_array_equal(X1, X2)  # one implementation: the same numbers to the bit
    np.testing.assert_array_equal(B1, B2)
    X3, _, _ = estimators.ba_reprojection(corners=uvs, board=type("Board", (), {"corners": objs[0]})(), camera=camera, Ts_gripper2base=G,
                                          T_gripper2cam_init=X, T_target2base_init=B)
    np.testing.assert_array_equal(X3, ba_reprojection_stacked(**kw)[0])


def test_bundle_adjustment_refuses_an_unknown_loss():
    camera, G, objs, uvs, X, B = _scene(np.random.default_rng(1))
    with pytest.raises(ValueError, match="`loss`: expected one of linear, soft_l1, huber, cauchy, got 'l2'"):
        ba_reprojection_stacked(image_points=uvs, object_points=objs, camera=camera, Ts_gripper2base=G, T_gripper2cam_init=X,
                                T_target2base_init=B, loss="l2")


def test_target_points_put_every_view_in_the_first_views_order():
    rng = np.random.default_rng(3)
    P = np.column_stack([rng.uniform(0, 100, (12, 2)), np.zeros(12)])
    uv = rng.uniform(0, 500, (12, 2))
    perm = rng.permutation(12)

    def problem(image_points, object_points, names):
        poses = np.tile(np.eye(4), (len(names), 1, 1))
        return Problem(setup=EYE_IN_HAND, Ts_gripper2base=poses, Ts_target2cam=poses, image_points=image_points, object_points=object_points,
                       view_names=names)

    board, image_points = target_points_for(problem([uv, uv[perm]], [P, P[perm]], ("a.png", "b.png")))
    np.testing.assert_array_equal(board.corners, P)
    np.testing.assert_allclose(board.centroid, P.mean(axis=0), atol=1e-12)
    np.testing.assert_array_equal(image_points[1], uv)  # the same image point for the same target point
    with pytest.raises(DegenerateMotionError, match="view c.png: sees 10 target points, not the 12 of view a.png"):
        target_points_for(problem([uv, uv[:10]], [P, P[:10]], ("a.png", "c.png")))


def test_pose_spread_is_the_rms_distance_and_rms_angle_to_the_mean_pose():
    # four poses: positions ±3 mm along x and ±4 mm along y about the mean; rotations ±1°, ±2° about z (mean: none)
    Ts = np.stack([transform_from(R=Rotation.from_euler("z", a, degrees=True).as_matrix(), t=t)
                   for a, t in ((1.0, [3, 0, 0]), (-1.0, [-3, 0, 0]), (2.0, [0, 4, 0]), (-2.0, [0, -4, 0]))])
    mm, deg = pose_spread(Ts)
    assert mm == pytest.approx(np.sqrt((9 + 9 + 16 + 16) / 4), abs=1e-12)  # RMS, not the mean distance 3.5
    assert deg == pytest.approx(np.sqrt((1 + 1 + 4 + 4) / 4), abs=1e-9)
