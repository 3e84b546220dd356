"""The reprojection bundle adjustment with every view stacked, an analytic Jacobian and a robust loss.

The one reprojection bundle adjustment of the package (:func:`handeye.calibration.estimators.ba_reprojection_points`
and ``ba_reprojection`` call it; tests/realdata/test_bundle.py pins that it reaches scipy's minimum): for view i
with carrier pose
``T_carrier2holder_i`` (``T_gripper2base_i`` eye-in-hand, ``T_base2gripper_i`` eye-to-hand),

``T_target2cam_i = T_mount2cam · T_carrier2holder_i⁻¹ · T_target2holder``,

12 unknowns (rotation vector and translation of ``T_mount2cam`` and of ``T_target2holder``), the residuals the
pixel differences of every detected point, a robust loss.  What differs from a scipy ``least_squares`` of the
same residuals (the package's first version) is the cost: the residuals of all views in one array expression
instead of a loop over views; the 2N × 12 Jacobian in closed form instead of 13
residual evaluations per iteration by finite differences; and the package's Levenberg–Marquardt
(:mod:`handeye.calibration.levenberg_marquardt`, here without per-view parameters) on the 12 × 12 normal
equations of the robust cost (:func:`robust_levenberg_marquardt`) instead of scipy's trust region, whose SVD of
the tall Jacobian took ~0.4 s per iteration for 24 480 residuals on a busy two-core machine (multi-threaded
OpenBLAS; 18 ms on one thread).  The calibrate cross-validation refits the bundle adjustment once per view, and
the bootstrap up to 100 times: on 30 views of a 24 × 17 board the 31 fits of its cross-validation took 18 s of
wall time before (the machine's load not recorded) and take 2.6 s of CPU now (benchmarks/bench_calibrate.py).

Closed form: with ``R(r)`` Rodrigues' rotation of the rotation vector r, ``∂(R(r)·v)/∂r = −[R(r)·v]× · J(r)``,
``J(r) = I + (1 − cos θ)/θ² [r]× + (θ − sin θ)/θ³ [r]×²`` (SO(3)'s left Jacobian, θ = |r|); then the camera
model's Jacobian (:func:`handeye.world.projection.projection_from_camera_points`) by the chain rule.

References
----------
.. [1] B. Triggs, P. F. McLauchlan, R. I. Hartley, A. W. Fitzgibbon, "Bundle adjustment — a modern synthesis",
   *Vision Algorithms: Theory and Practice*, LNCS 1883, 298–372, 2000 (§4.3, robust costs).
.. [2] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164–168, 1944; D. W. Marquardt, *Journal of the
   SIAM* 11(2), 431–441, 1963.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import OptimizeResult

from ..core.transforms import invert_transforms, matrix_from_rotvec, rotvec_from_matrix, skews, transform_from
from ..core.validation import POSE_ATOL, Array, check_array, check_transform, check_transforms
from ..world.camera import PinholeCamera
from ..world.projection import projection_from_camera_points
from .levenberg_marquardt import BlockNormalEquations, levenberg_marquardt

#: The robust losses :func:`ba_reprojection_stacked` takes (scipy's names).
LOSSES = ("linear", "soft_l1", "huber", "cauchy")


def left_jacobian(rotvec: ArrayLike) -> Array:
    """SO(3)'s left Jacobian of a rotation vector: ``∂(R(r)·v)/∂r = −[R(r)·v]× · J(r)``.

    Series expansion below θ = 1e-4 rad (the closed form's terms lose all digits there).

    Parameters
    ----------
    rotvec : array_like, shape (3,)
        A rotation vector r (axis × angle, rad).

    Returns
    -------
    ndarray, shape (3, 3)
        ``J(r) = I + (1 − cos θ)/θ² [r]× + (θ − sin θ)/θ³ [r]×²``.
    """
    r = np.asarray(rotvec, dtype=float)
    theta = float(np.linalg.norm(r))
    K = skews(r)
    if theta < 1e-4:
        a, b = 0.5 - theta**2 / 24.0, 1.0 / 6.0 - theta**2 / 120.0
    else:
        a, b = (1.0 - np.cos(theta)) / theta**2, (theta - np.sin(theta)) / theta**3
    return np.eye(3) + a * K + b * (K @ K)


class StackedViews:
    """Every view's points in one array, with the index of each point's view and the views' fixed carrier poses.

    Parameters
    ----------
    object_points : list of ndarray, shapes (m_i, 3)
        Target points (target frame, mm) per view.
    image_points : list of ndarray, shapes (m_i, 2)
        Their detections (px).
    Ts_carrier2holder : ndarray, shape (n, 4, 4)
        Per view, the carrier pose (``T_gripper2base`` eye-in-hand, ``T_base2gripper`` eye-to-hand), checked.
    """

    def __init__(self, object_points: list[Array], image_points: list[Array], Ts_carrier2holder: Array) -> None:
        counts = [len(o) for o in object_points]
        self.view = np.repeat(np.arange(len(counts)), counts)  # (N,)
        Ts_holder2carrier = invert_transforms(Ts_carrier2holder)
        self.points = np.concatenate(object_points)  # (N, 3), target frame
        self.observed = np.concatenate(image_points).ravel()  # (2N,), u0, v0, u1, v1, …
        self.Rs_holder2carrier = Ts_holder2carrier[:, :3, :3]  # (n, 3, 3), per view
        self.t_holder2carrier = Ts_holder2carrier[self.view, :3, 3]  # (N, 3), per point


def _project_with_jacobian(camera: PinholeCamera, data: StackedViews, p: Array, *, jac: bool) -> tuple[Array, Array | None]:
    """Pixels (2N,) of every point under parameters p (12,), and with `jac` their Jacobian (2N, 12)."""
    R_X, t_X, R_B, t_B = matrix_from_rotvec(p[:3]), p[3:6], matrix_from_rotvec(p[6:9]), p[9:12]
    q = data.points @ R_B.T  # R_B·o, holder-frame directions of the points
    C = (R_X @ data.Rs_holder2carrier)[data.view]  # (N, 3, 3): holder frame → camera frame, rotation
    Cq = np.einsum("nij,nj->ni", C, q)
    Xs = Cq + np.einsum("nij,j->ni", C, t_B) + data.t_holder2carrier @ R_X.T  # R_X · (carrier-frame point)
    projection = projection_from_camera_points(Xs + t_X, camera, jacobian=jac)  # the camera-frame points' pixels
    uv = projection.uv.ravel()
    if not jac:
        return uv, None
    n = len(Xs)
    # ∂pc/∂p (N, 3, 12): ∂(R(r)·v)/∂r = −[R(r)·v]× J(r); for the board, C·(−[R_B·o]×) = −[C·R_B·o]× C (C a rotation)
    dpc = np.empty((n, 3, 12))
    dpc[:, :, 0:3] = -(skews(Xs).reshape(-1, 3) @ left_jacobian(p[:3])).reshape(n, 3, 3)
    dpc[:, :, 3:6] = np.eye(3)
    dpc[:, :, 6:9] = -((skews(Cq) @ C).reshape(-1, 3) @ left_jacobian(p[6:9])).reshape(n, 3, 3)
    dpc[:, :, 9:12] = C
    return uv, (projection.d_point @ dpc).reshape(2 * n, 12)


@dataclass(frozen=True)
class _RobustNormalEquations(BlockNormalEquations):
    """The normal equations of the robust cost, with the residuals r (m,), Jacobian J (m, p) and curvature weights h (m,) they came from."""

    residuals: Array
    jacobian: Array
    curvature: Array


#: Robust losses of the squared scaled residual z = (r / f_scale)², as scipy's: ρ(z), ρ'(z) and the curvature weight
#: ρ'(z) + 2z·ρ''(z) of the Gauss–Newton Hessian of ρ(r²) (Triggs et al., *Bundle adjustment — a modern synthesis*, §4.3).
_RHO = {
    "linear": (lambda z: z, lambda z: np.ones_like(z), lambda z: np.ones_like(z)),
    "soft_l1": (lambda z: 2.0 * (np.sqrt(1.0 + z) - 1.0), lambda z: 1.0 / np.sqrt(1.0 + z), lambda z: (1.0 + z) ** -1.5),
    "huber": (lambda z: np.where(z <= 1.0, z, 2.0 * np.sqrt(z) - 1.0), lambda z: np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0))),
              lambda z: np.where(z <= 1.0, 1.0, 0.0)),
    "cauchy": (lambda z: np.log1p(z), lambda z: 1.0 / (1.0 + z), lambda z: (1.0 - z) / (1.0 + z) ** 2),
}
#: Floor of the curvature weight, relative to ρ': beyond the loss's bend (Huber, Cauchy) the exact weight is ≤ 0,
#: and such a residual still gets a little of its IRLS weight so that the p × p system stays positive definite.
CURVATURE_FLOOR = 1e-2


def robust_levenberg_marquardt(fun_jac, x0: Array, *, loss: str, f_scale: float, xtol: float = 1e-10, ftol: float = 1e-10,
                               max_iter: int = 200) -> OptimizeResult:
    """Minimise ``½ f² Σ ρ((r_i / f)²)`` (scipy's robust cost) by the package's Levenberg–Marquardt on the p × p normal equations.

    Each iteration solves ``(JᵀHJ + λ·diag(JᵀHJ)) δ = −Jᵀ(ρ'·r)``: the gradient of the robust cost on the right,
    its Gauss–Newton Hessian with the curvature weights ``H = ρ' + 2z·ρ''`` (floored at
    :data:`CURVATURE_FLOOR`·ρ') on the left (:func:`~handeye.calibration.levenberg_marquardt.levenberg_marquardt`
    with no per-view parameters).  The minimum is scipy's ``least_squares(loss=...)``'s; what differs is the
    linear algebra: a p × p solve (p = 12 here) instead of the SVD of the tall 2N × p Jacobian, which under a
    loaded multi-threaded BLAS cost ~0.4 s per iteration for 24 480 residuals.

    Parameters
    ----------
    fun_jac : callable
        ``p ↦ (r, J)``: residuals (m,) and Jacobian (m, p).
    x0 : ndarray, shape (p,)
        The start.
    loss : {"linear", "soft_l1", "huber", "cauchy"}
        scipy's loss ρ.
    f_scale : float
        Residual scale of the loss (px).
    xtol, ftol : float
        Stop when the step is below ``xtol·(xtol + |x|)`` or the cost falls by less than `ftol` relatively (scipy's tests).
    max_iter : int
        The iteration limit.

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``x``, ``fun`` (residuals), ``jac`` (√H·J: its JᵀJ is the Gauss–Newton Hessian of the robust cost, the
        role of scipy's ``jac`` with a loss), ``cost``, ``nfev``, ``njev``, ``status`` (1 converged, 0 iteration
        limit), ``message``, ``success``.

    References
    ----------
    .. [1] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000, §4.3.
    """
    rho, drho, curvature = _RHO[loss]

    def weights(r: Array) -> tuple[Array, Array]:
        z = (r / f_scale) ** 2
        d = drho(z)
        return d, np.maximum(curvature(z), CURVATURE_FLOOR * d)

    def normal_equations(x: Array) -> _RobustNormalEquations:
        r, J = fun_jac(x)
        d, h = weights(r)
        p = J.shape[1]
        return _RobustNormalEquations(H_ss=(J * h[:, None]).T @ J, H_so=np.zeros((0, p, 0)), H_oo=np.zeros((0, 0, 0)), g_s=J.T @ (d * r),
                                      g_o=np.zeros((0, 0)), free_shared=np.ones(p, dtype=bool), free_own=np.zeros(0, dtype=bool),
                                      cost=0.5 * f_scale**2 * float(np.sum(rho((r / f_scale) ** 2))), residuals=r, jacobian=J,
                                      curvature=h)

    res = levenberg_marquardt(normal_equations, x0, step_from=lambda d_s, d_o: d_s, ftol=ftol, xtol=xtol, max_iterations=max_iter)
    at_minimum = res.normal_equations
    jac = at_minimum.jacobian * np.sqrt(at_minimum.curvature)[:, None]
    return OptimizeResult(x=res.x, fun=at_minimum.residuals, jac=jac, cost=res.cost, nfev=res.evaluations,
                          njev=res.evaluations, status=int(res.converged), message=res.message, success=res.converged)


def ba_reprojection_stacked(*, image_points: list[ArrayLike], object_points: list[ArrayLike], camera: PinholeCamera,
                            Ts_gripper2base: ArrayLike, T_gripper2cam_init: ArrayLike, T_target2base_init: ArrayLike,
                            loss: str = "linear", f_scale_px: float = 1.0, check: bool = True) -> tuple[Array, Array, object]:
    """The reprojection bundle adjustment over X and the board pose, every view stacked (module docstring).

    :func:`handeye.calibration.estimators.ba_reprojection_points` and ``ba_reprojection`` are this function.

    Parameters
    ----------
    image_points, object_points : list of array_like, shapes (m_i, 2) and (m_i, 3)
        Per view, the detected points (px) and the target points they image (target frame, mm).
    camera : PinholeCamera
        The intrinsics, held fixed.
    Ts_gripper2base : array_like, shape (n, 4, 4)
        The camera's carrier per view (gripper → base eye-in-hand; ``T_base2gripper`` eye-to-hand, and then
        "gripper2cam" is base → camera and "target2base" target → gripper), mm.
    T_gripper2cam_init, T_target2base_init : array_like, shape (4, 4)
        Starting values (mm).
    loss : {"linear", "soft_l1", "huber", "cauchy"}
        scipy's loss; anything but ``linear`` down-weights residuals beyond `f_scale_px` (a bad view).
    f_scale_px : float
        The loss's residual scale, px.
    check : bool
        Check the poses and the starting values (:data:`~handeye.core.validation.POSE_ATOL`), default;
        ``False`` for arrays the caller has already checked (the points are checked either way).

    Returns
    -------
    T_gripper2cam, T_target2base : ndarray, shape (4, 4)
        The fit (mm).
    result : scipy.optimize.OptimizeResult
        Its ``jac`` the analytic Jacobian (2N × 12, px per unit of the rotation vectors and per mm, weighted by
        the robust loss) and ``fun`` the residuals (px), for the covariance (:func:`robust_levenberg_marquardt`).

    References
    ----------
    .. [1] B. Triggs et al., "Bundle adjustment — a modern synthesis", LNCS 1883, 2000.
    """
    Ts = check_transforms(Ts_gripper2base, "Ts_gripper2base", atol=POSE_ATOL) if check else np.asarray(Ts_gripper2base, dtype=float)
    if len(image_points) != len(Ts) or len(object_points) != len(Ts):
        raise ValueError(f"`image_points`, `object_points`: expected one array per pose ({len(Ts)}), "
                         f"got {len(image_points)} and {len(object_points)}")
    objs = [check_array(o, f"object_points[{i}]", (None, 3)) for i, o in enumerate(object_points)]
    imgs = [check_array(c, f"image_points[{i}]", (len(o), 2)) for i, (c, o) in enumerate(zip(image_points, objs))]
    if loss not in LOSSES:
        raise ValueError(f"`loss`: expected one of {', '.join(LOSSES)}, got {loss!r}")
    X0 = check_transform(T_gripper2cam_init, "T_gripper2cam_init", atol=POSE_ATOL) if check else np.asarray(T_gripper2cam_init, dtype=float)
    B0 = check_transform(T_target2base_init, "T_target2base_init", atol=POSE_ATOL) if check else np.asarray(T_target2base_init, dtype=float)
    x0 = np.concatenate([rotvec_from_matrix(X0[:3, :3]), X0[:3, 3], rotvec_from_matrix(B0[:3, :3]), B0[:3, 3]])
    data = StackedViews(objs, imgs, Ts)

    def fun_jac(p: Array) -> tuple[Array, Array]:
        uv, J = _project_with_jacobian(camera, data, p, jac=True)
        return uv - data.observed, J

    res = robust_levenberg_marquardt(fun_jac, x0, loss=loss, f_scale=f_scale_px)
    T_gripper2cam = transform_from(R=matrix_from_rotvec(res.x[:3]), t=res.x[3:6])
    T_target2base = transform_from(R=matrix_from_rotvec(res.x[6:9]), t=res.x[9:12])
    return T_gripper2cam, T_target2base, res


__all__ = ["StackedViews", "ba_reprojection_stacked", "left_jacobian", "robust_levenberg_marquardt"]
