"""Error metrics: the AX = XB residual of the paper's Table 1 and what it can detect.

With X = ``T_gripper2cam`` (the paper's convention), a motion from pose i to pose j gives

* the camera motion ``M_cam = T_cam_i2cam_j = T_target2cam_j · T_target2cam_i⁻¹`` (Table 1's A) and
* the gripper motion ``M_gripper = T_gripper_i2gripper_j = T_base2gripper_j · T_gripper2base_i``
  (Table 1's B),

and ``M_cam·X = X·M_gripper`` holds exactly (both map gripper-i coordinates to camera-j
coordinates) — the paper's AX = XB.  This matches Table 1's wording: "A represents the camera …,
B the manipulator".  (The paper's A and B of eq. 10 are something else, the direction bases; the
library calls the motions ``M_cam`` and ``M_gripper`` everywhere so that one letter means one thing.)  OpenCV's
``calibrateHandEye`` writes the same constraint for ``T_cam2gripper`` with the roles of the
two motions swapped.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .transforms import geodesic_angle, invert_transform, rotation_from_matrix, rotvec_from_matrix, skew
from .validation import Array, check_array, check_transform


def camera_motion_from_extrinsics(*, T_target2cam_before: ArrayLike, T_target2cam_after: ArrayLike) -> Array:
    """Camera motion ``M_cam = T_cam_i2cam_j = T_target2cam_j · T_target2cam_i⁻¹`` (4, 4), i = before, j = after.

    Parameters
    ----------
    T_target2cam_before, T_target2cam_after : array_like, shape (4, 4)
        The board's pose in the camera (target → camera, mm) before and after the arm's motion.

    Returns
    -------
    M_cam : ndarray, shape (4, 4)
        The camera's motion, camera frame at i → camera frame at j (the paper's A).
    """
    before = check_transform(T_target2cam_before, "T_target2cam_before")
    after = check_transform(T_target2cam_after, "T_target2cam_after")
    return after @ invert_transform(before)


def gripper_motion_from_poses(*, T_gripper2base_before: ArrayLike, T_gripper2base_after: ArrayLike) -> Array:
    """Gripper motion ``M_gripper = T_gripper_i2gripper_j = T_gripper2base_j⁻¹ · T_gripper2base_i`` (4, 4), i = before, j = after.

    Parameters
    ----------
    T_gripper2base_before, T_gripper2base_after : array_like, shape (4, 4)
        The controller's pose (gripper → base, mm) before and after the motion.

    Returns
    -------
    M_gripper : ndarray, shape (4, 4)
        The gripper's motion, gripper frame at i → gripper frame at j (the paper's B).
    """
    before = check_transform(T_gripper2base_before, "T_gripper2base_before")
    after = check_transform(T_gripper2base_after, "T_gripper2base_after")
    return invert_transform(after) @ before


def ax_xb_residual(*, AX: ArrayLike, XB: ArrayLike) -> Array:
    """Element-wise residual ``err = AX − XB``, shape (4, 4), as Table 1 prints it.

    Takes the two products rather than A, X, B so that the paper's printed AX and XB (which
    are not exact rigid transforms) can be checked as printed.

    Parameters
    ----------
    AX, XB : array_like, shape (4, 4)
        The two sides of the hand-eye equation, ``M_cam·X`` and ``X·M_gripper`` (gripper → camera, mm).

    Returns
    -------
    err : ndarray, shape (4, 4)
        ``AX − XB``; its last column holds mm, its rotation block is dimensionless.
    """
    return check_array(AX, "AX", (4, 4)) - check_array(XB, "XB", (4, 4))


def products_from_motions(*, M_cam: ArrayLike, T_gripper2cam: ArrayLike, M_gripper: ArrayLike) -> tuple[Array, Array]:
    """The two sides ``(M_cam·X, X·M_gripper)`` of the hand-eye equation (the paper's AX, XB), each shape (4, 4).

    Parameters
    ----------
    M_cam : array_like, shape (4, 4)
        ``T_cam_i2cam_j`` (see :func:`camera_motion_from_extrinsics`).
    T_gripper2cam : array_like, shape (4, 4)
        X, the paper's hand-eye transform.
    M_gripper : array_like, shape (4, 4)
        ``T_gripper_i2gripper_j`` (see :func:`gripper_motion_from_poses`).

    Returns
    -------
    AX, XB : ndarray, shape (4, 4)
        ``M_cam·X`` and ``X·M_gripper``, both gripper at i → camera at j, mm.
    """
    M_cam = check_transform(M_cam, "M_cam")
    X = check_transform(T_gripper2cam, "T_gripper2cam")
    M_gripper = check_transform(M_gripper, "M_gripper")
    return M_cam @ X, X @ M_gripper


def motions_from_products(*, AX: ArrayLike, XB: ArrayLike, T_gripper2cam: ArrayLike) -> tuple[Array, Array]:
    """Recover the motions ``(M_cam, M_gripper)`` of a check from its printed products AX, XB and X, each (4, 4).

    ``M_cam = (AX)·X⁻¹`` and ``M_gripper = X⁻¹·(XB)``, with the general matrix inverse so that the
    paper's printed (not exactly rigid) matrices can be used; the rotation blocks are then
    projected to the nearest rotation.  This is how the motions behind Table 1, which the
    paper does not print, are read back.

    Parameters
    ----------
    AX, XB : array_like, shape (4, 4)
        The printed products ``M_cam·X`` and ``X·M_gripper`` (mm).
    T_gripper2cam : array_like, shape (4, 4)
        The X they were computed with (gripper → camera, mm; need not be exactly rigid).

    Returns
    -------
    M_cam, M_gripper : ndarray, shape (4, 4)
        Camera motion (camera at i → camera at j) and gripper motion (gripper at i → gripper at j), mm,
        rotation blocks projected to the nearest rotation.
    """
    AX = check_array(AX, "AX", (4, 4))
    XB = check_array(XB, "XB", (4, 4))
    X = check_array(T_gripper2cam, "T_gripper2cam", (4, 4))
    if abs(np.linalg.det(X)) < 1e-9:
        raise ValueError(f"`T_gripper2cam`: expected an invertible 4 × 4 matrix, got det = {np.linalg.det(X):.3g}")
    X_inv = np.linalg.inv(X)
    M_cam, M_gripper = AX @ X_inv, X_inv @ XB
    for label, M in (("AX·X⁻¹", M_cam), ("X⁻¹·XB", M_gripper)):
        M[:3, :3] = rotation_from_matrix(M[:3, :3], name=label)
        M[3] = [0.0, 0.0, 0.0, 1.0]
    return M_cam, M_gripper


def residual_angle_translation(*, AX: ArrayLike, XB: ArrayLike) -> tuple[float, float]:
    """Geodesic angle (radians) and translation distance (mm) between the two sides.

    Rotation blocks that are not exact rotations (printed with 3 decimals) are first projected
    to the nearest rotation (polar decomposition), so the angle is defined.

    Parameters
    ----------
    AX, XB : array_like, shape (4, 4)
        The two sides ``M_cam·X`` and ``X·M_gripper`` of the hand-eye equation, mm.

    Returns
    -------
    angle : float
        Geodesic angle between the two rotation blocks, radians.
    distance : float
        ``|t_AX − t_XB|``, mm.

    References
    ----------
    .. [1] Hartley, R., Trumpf, J., Dai, Y., Li, H. (2013). "Rotation averaging." International Journal of
       Computer Vision 103(3), 267–305 (the geodesic, angular, distance on SO(3)).
    """
    AX = check_array(AX, "AX", (4, 4))
    XB = check_array(XB, "XB", (4, 4))
    angle = geodesic_angle(rotation_from_matrix(AX[:3, :3], name="AX[:3, :3]"), rotation_from_matrix(XB[:3, :3], name="XB[:3, :3]"))
    return angle, float(np.linalg.norm(AX[:3, 3] - XB[:3, 3]))


def residual_jacobian(*, M_cam: ArrayLike, T_gripper2cam: ArrayLike, M_gripper: ArrayLike) -> Array:
    """Sensitivity of ``AX − XB`` to an error in X, shape (12, 6).

    X is perturbed as ``R ← exp([δθ]×)·R``, ``t ← t + δt``; rows are the 12 entries of the top
    three rows of the residual (row-major), columns are (δθx, δθy, δθz, δtx, δty, δtz).  The
    residual is linear in (δθ, δt) to first order:

    * rotation block: ``R_A·[δθ]×·R − [δθ]×·R·R_B``,
    * translation block: ``(R_A − I)·δt − [δθ]×·R·t_B``.

    A perturbation in the null space of this matrix cannot be seen by the check.

    Parameters
    ----------
    M_cam : array_like, shape (4, 4)
        ``T_cam_i2cam_j``, the camera's motion (A), mm.
    T_gripper2cam : array_like, shape (4, 4)
        X at which the sensitivity is taken (gripper → camera, mm).
    M_gripper : array_like, shape (4, 4)
        ``T_gripper_i2gripper_j``, the gripper's motion (B), mm.

    Returns
    -------
    J : ndarray, shape (12, 6)
        ``∂ vec(AX − XB)[:3] / ∂(δθ [rad], δt [mm])``.
    """
    M_cam = check_transform(M_cam, "M_cam")
    X = check_transform(T_gripper2cam, "T_gripper2cam")
    M_gripper = check_transform(M_gripper, "M_gripper")
    R_A, R, R_B, t_B = M_cam[:3, :3], X[:3, :3], M_gripper[:3, :3], M_gripper[:3, 3]
    J = np.zeros((12, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1.0
        W, dt = skew(e[:3]), e[3:]
        d_rot = R_A @ W @ R - W @ R @ R_B
        d_trans = (R_A - np.eye(3)) @ dt - W @ R @ t_B
        J[:, k] = np.column_stack([d_rot, d_trans]).ravel()
    return J


def undetectable_directions(jacobians: list[ArrayLike] | ArrayLike, *, rtol: float = 1e-9) -> Array:
    """Orthonormal basis, shape (6, m), of X-errors (δθ, δt) that no residual in the set detects.

    Parameters
    ----------
    jacobians : sequence of array_like, each shape (12, 6)
        From :func:`residual_jacobian`, one per motion pair of the check.
    rtol : float
        Singular values below ``rtol · max(1, largest)`` count as zero.

    Returns
    -------
    basis : ndarray, shape (6, m)
        Columns spanning the common null space (δθ in rad, δt in mm); m = 0 when every error is seen.
    """
    if isinstance(jacobians, np.ndarray) and jacobians.ndim == 2:
        jacobians = [jacobians]
    if len(jacobians) == 0:
        raise ValueError("`jacobians`: expected at least one (12, 6) Jacobian, got none")
    J = np.vstack([check_array(j, f"jacobians[{i}]", (12, 6)) for i, j in enumerate(jacobians)])
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.sum(s > rtol * max(1.0, s[0])))
    return Vt[rank:].T


def x_error(*, estimate: ArrayLike, truth: ArrayLike) -> Array:
    """Error of an estimated transform against the truth, shape (6,): (δθ in rad, δt in mm).

    ``estimate = [exp([δθ]×)·R_true, t_true + δt]``: for X = ``T_gripper2cam`` δθ is expressed in the
    camera frame (so δθ_z is the error about the optical axis); |δθ| is the geodesic angle.  The
    estimate's rotation block is first projected to the nearest rotation, so the paper's
    un-orthonormalised R can be scored.  Keyword-only: the two arguments have the same shape.

    Parameters
    ----------
    estimate, truth : array_like, shape (4, 4)
        Transforms between the same two frames (e.g. both ``T_gripper2cam``); both rotation blocks
        are projected to the nearest rotation.

    Returns
    -------
    error : ndarray, shape (6,)
        ``(δθx, δθy, δθz)`` in radians (destination frame's axes), then ``(δtx, δty, δtz)`` in mm.

    References
    ----------
    .. [1] Hartley, R., Trumpf, J., Dai, Y., Li, H. (2013). "Rotation averaging." International Journal of
       Computer Vision 103(3), 267–305 (the geodesic, angular, distance on SO(3)).
    """
    E = check_array(estimate, "estimate", (4, 4))
    T = check_array(truth, "truth", (4, 4))
    R_err = rotation_from_matrix(E[:3, :3], name="estimate") @ rotation_from_matrix(T[:3, :3], name="truth").T
    return np.concatenate([rotvec_from_matrix(R_err), E[:3, 3] - T[:3, 3]])


def target2cam_from_poses(*, Ts_gripper2base: ArrayLike, T_gripper2cam: ArrayLike, T_target2base: ArrayLike) -> Array:
    """The eye-in-hand chain: ``T_target2cam_i = T_gripper2cam · T_gripper2base_i⁻¹ · T_target2base``.

    Parameters
    ----------
    Ts_gripper2base : array_like, shape (n, 4, 4) or (4, 4)
        Where the gripper is (gripper → base), mm.
    T_gripper2cam : array_like, shape (4, 4)
        The hand-eye transform (the paper's X).
    T_target2base : array_like, shape (4, 4)
        Where the board is (board → base).

    Returns
    -------
    ndarray, shape (n, 4, 4) or (4, 4)
        Board → camera at each pose (what PnP measures without noise); the shape follows the input.
    """
    G = np.asarray(Ts_gripper2base, dtype=float)
    single = G.ndim == 2
    G = check_array(G[None] if single else G, "Ts_gripper2base", (None, 4, 4))
    X = check_array(T_gripper2cam, "T_gripper2cam", (4, 4))
    P = check_array(T_target2base, "T_target2base", (4, 4))
    out = np.stack([X @ invert_transform(g, check=False) @ P for g in G])
    return out[0] if single else out


def motions_from_gripper_translations(ds_gripper: ArrayLike, *, T_gripper2cam: ArrayLike) -> list[tuple[Array, Array]]:
    """The motions ``(M_cam, M_gripper)`` of pure gripper translations, as a perfect camera would see them.

    ``M_gripper = [I | d]`` and ``M_cam = X·M_gripper·X⁻¹`` (so ``M_cam·X = X·M_gripper`` exactly):
    the motions a check of the paper's kind (Table 1) would have with noise-free data.

    Parameters
    ----------
    ds_gripper : array_like, shape (n, 3) or (3,)
        Translations of the gripper motions ``T_gripper_i2gripper_j``, mm.
    T_gripper2cam : array_like, shape (4, 4)
        X, the hand-eye transform the camera side is generated with.

    Returns
    -------
    list of (ndarray, ndarray), each shape (4, 4)
        One ``(M_cam, M_gripper)`` per translation; ``M_cam`` is camera i → camera j.

    Examples
    --------
    >>> import numpy as np
    >>> (M_cam, M_gripper), = motions_from_gripper_translations([[10.0, 0.0, 0.0]], T_gripper2cam=np.eye(4))
    >>> M_cam[:3, 3].tolist()
    [10.0, 0.0, 0.0]
    """
    ds = np.asarray(ds_gripper, dtype=float)
    ds = check_array(ds[None] if ds.ndim == 1 else ds, "ds_gripper", (None, 3))
    X = check_transform(T_gripper2cam, "T_gripper2cam")
    X_inv = invert_transform(X, check=False)
    out = []
    for d in ds:
        M_gripper = np.eye(4)
        M_gripper[:3, 3] = d
        out.append((X @ M_gripper @ X_inv, M_gripper))
    return out


def residuals_from_motions(motions: list[tuple[ArrayLike, ArrayLike]], *, T_gripper2cam: ArrayLike) -> Array:
    """The check ``AX − XB`` of an estimate X on each motion pair, shape (n, 4, 4).

    Parameters
    ----------
    motions : sequence of (array_like, array_like), each shape (4, 4)
        ``(M_cam, M_gripper)`` pairs (camera i → camera j, gripper i → gripper j), e.g. from
        :func:`motions_from_gripper_translations` or the Table 1 read-back.
    T_gripper2cam : array_like, shape (4, 4)
        The estimate of X under test.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        ``M_cam·X − X·M_gripper`` per pair (:func:`products_from_motions`, :func:`ax_xb_residual`).

    Raises
    ------
    ValueError
        If `motions` is empty, or a motion or X is not a rigid transform.
    """
    if len(motions) == 0:
        raise ValueError("`motions`: expected at least one (M_cam, M_gripper) pair, got none")
    out = []
    for M_cam, M_gripper in motions:
        AX, XB = products_from_motions(M_cam=M_cam, T_gripper2cam=T_gripper2cam, M_gripper=M_gripper)
        out.append(ax_xb_residual(AX=AX, XB=XB))
    return np.stack(out)
