"""Rigid transforms named ``T_<src>2<dst>``: ``p_dst = T_src2dst @ p_src``.

Units are millimetres and radians.  ``T_cam2gripper`` maps camera coordinates to gripper
coordinates (OpenCV's ``R_cam2gripper, t_cam2gripper``); the paper's X is
``T_gripper2cam`` (``cP = R·eP + T``).  :func:`invert_transform` converts one to the other.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .validation import POSE_ATOL, Array, check_array, check_rotation, check_transform, check_transforms, check_vector


def transform_from(*, R: ArrayLike, t: ArrayLike, check: bool = True) -> Array:
    """Homogeneous transform, shape (4, 4), from rotation `R` (3, 3) and translation `t` (3,).

    With ``check=False`` the rotation block is only shape-checked: used to assemble the
    paper's matrices, which are printed with 3 decimals and are not exact rotations.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        Rotation block of ``T_src2dst``: src axes → dst axes.
    t : array_like, shape (3,)
        Translation block: the src origin in dst coordinates, mm.
    check : bool
        Check that `R` is a rotation (:func:`~handeye.core.validation.check_rotation`); False: shape only.

    Returns
    -------
    T : ndarray, shape (4, 4)
        ``[[R, t], [0, 0, 0, 1]]``, float64.
    """
    R = check_rotation(R, "R") if check else check_array(R, "R", (3, 3))
    t = check_vector(t, "t")
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def invert_transform(T: ArrayLike, *, check: bool = True, name: str = "T") -> Array:
    """Inverse of a rigid transform: ``T_src2dst`` → ``T_dst2src``, shape (4, 4).

    Uses ``Rᵀ`` and ``−Rᵀt``, exact for rotations; `T` is checked first (:func:`check_transform`, its
    default tolerance), a refusal naming `name`.  With ``check=False`` (matrices that are only
    approximately rotations, e.g. the paper's printed ones) the general matrix inverse is used instead.
    For a transform already checked, inverted inside the package, use :func:`inverse_of_checked`.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        A transform ``T_src2dst`` (translation in mm).
    check : bool
        Check `T` as a rigid transform first; False: any invertible 4 × 4 matrix (general inverse).
    name : str
        The argument's name as the caller's user knows it, quoted in a refusal.

    Returns
    -------
    T_inv : ndarray, shape (4, 4)
        ``T_dst2src``.
    """
    if not check:
        return np.linalg.inv(check_array(T, name, (4, 4)))
    return inverse_of_checked(check_transform(T, name))


def inverse_of_checked(T: Array) -> Array:
    """Inverse ``[Rᵀ, −Rᵀt]`` of a rigid transform, shape (4, 4), that the caller has already checked: not checked again.

    The arithmetic of :func:`invert_transform`, to the last bit; for arrays validated at the package's boundary
    (with :data:`~handeye.core.validation.POSE_ATOL`), which a second check with another tolerance must not refuse.

    Parameters
    ----------
    T : ndarray, shape (4, 4)
        A checked rigid transform ``T_src2dst`` (translation in mm).

    Returns
    -------
    T_inv : ndarray, shape (4, 4)
        ``T_dst2src``.
    """
    R, t = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ t
    return out


def invert_transforms(Ts: ArrayLike, *, check: bool = False, name: str = "Ts", atol: float = POSE_ATOL) -> Array:
    """Inverses of a stack of rigid transforms, shape (n, 4, 4): ``Rᵀ`` and ``−Rᵀt`` each (one transform: ``Ts[None]``).

    Exact for rotations.  By default the stack is trusted (``check=False``): for arrays the package has
    already checked at its boundary, which are not checked again with another tolerance.  With
    ``check=True`` it is checked first (:func:`check_transforms`, tolerance `atol`), a refusal naming `name`.

    Parameters
    ----------
    Ts : array_like, shape (n, 4, 4)
        Transforms ``Ts_src2dst`` (translations in mm).
    check : bool
        Check the stack first (False: trusted).
    name : str
        The argument's name quoted in a refusal.
    atol : float
        Tolerance of the check on ``|RᵀR − I|`` and ``det R − 1`` (:data:`~handeye.core.validation.POSE_ATOL`).

    Returns
    -------
    Ts_inv : ndarray, shape (n, 4, 4)
        ``Ts_dst2src``.
    """
    Ts = np.asarray(Ts, dtype=float)
    if check:
        Ts = check_transforms(Ts, name, atol=atol)
    if Ts.ndim != 3 or Ts.shape[1:] != (4, 4):
        raise ValueError(f"`{name}`: expected a stack of shape (n, 4, 4), got shape {Ts.shape}")
    out = np.zeros_like(Ts)
    Rt = np.transpose(Ts[:, :3, :3], (0, 2, 1))
    out[:, :3, :3] = Rt
    out[:, :3, 3] = -np.einsum("nij,nj->ni", Rt, Ts[:, :3, 3])
    out[:, 3, 3] = 1.0
    return out


def apply_transform(T: ArrayLike, p: ArrayLike) -> Array:
    """Map point `p` (3,) with `T` (4, 4): ``T[:3, :3] @ p + T[:3, 3]``.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        ``T_src2dst``.
    p : array_like, shape (3,)
        A point in src coordinates, mm.

    Returns
    -------
    p_dst : ndarray, shape (3,)
        The same point in dst coordinates, mm.
    """
    T = check_array(T, "T", (4, 4))
    return T[:3, :3] @ check_vector(p, "p") + T[:3, 3]


def rotation_from_matrix(M: ArrayLike, *, name: str = "M") -> Array:
    """Nearest rotation to a 3 × 3 matrix in the Frobenius norm (polar decomposition, via SVD).

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Any non-singular matrix, e.g. a printed rotation block rounded to 3 decimals.
    name : str
        The argument's name quoted in a refusal.

    Returns
    -------
    R : ndarray, shape (3, 3)
        ``U·diag(1, 1, det(U Vᵀ))·Vᵀ`` for ``M = U S Vᵀ``: a rotation (det = +1).

    Raises
    ------
    ValueError
        If `M` is singular to working precision (no unique nearest rotation).

    References
    ----------
    .. [1] Higham, N. J. (1986). "Computing the polar decomposition — with applications."
       SIAM J. Sci. Stat. Comput. 7(4), 1160–1174.
    """
    M = check_array(M, name, (3, 3))
    U, s, Vt = np.linalg.svd(M)
    if s[-1] <= 1e-12 * max(s[0], 1.0):
        raise ValueError(f"`{name}`: expected a non-singular 3 × 3 matrix, got singular values {np.round(s, 6).tolist()}")
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def _angle(R: Array) -> float:
    # atan2 of |axis·sin| and cos is accurate at both ends, unlike arccos of the trace.
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    s = 0.5 * math.sqrt((r21 - r12) ** 2 + (r02 - r20) ** 2 + (r10 - r01) ** 2)
    return math.atan2(s, 0.5 * (r00 + r11 + r22 - 1.0))


def rotation_angle(R: ArrayLike, *, name: str = "R") -> float:
    """Rotation angle of `R` in radians, in [0, π] (robust near 0 and π).

    Parameters
    ----------
    R : array_like, shape (3, 3)
        A rotation matrix.
    name : str
        The argument's name quoted in a refusal.

    Returns
    -------
    angle : float
        The angle θ of the axis–angle form, radians.
    """
    return _angle(check_rotation(R, name, atol=POSE_ATOL))


def geodesic_angle(R_a: ArrayLike, R_b: ArrayLike) -> float:
    """Geodesic distance on SO(3) between two rotations, in radians: angle of ``R_aᵀ R_b``.

    Parameters
    ----------
    R_a, R_b : array_like, shape (3, 3)
        Two rotations between the same pair of frames (e.g. an estimate and the truth).

    Returns
    -------
    angle : float
        Radians, in [0, π].
    """
    R_a = check_rotation(R_a, "R_a", atol=POSE_ATOL)
    R_b = check_rotation(R_b, "R_b", atol=POSE_ATOL)
    return _angle(R_a.T @ R_b)


def matrix_from_rotvec(rotvec: ArrayLike) -> Array:
    """Rotation matrix from a rotation vector (axis × angle in radians), Rodrigues' formula.

    ``R = I + (sin θ / θ)·[w]× + ((1 − cos θ) / θ²)·[w]×²`` with ``1 − cos θ = 2 sin²(θ/2)``, which
    keeps full relative precision for small angles; exact at θ = 0 and accurate up to and beyond π.

    Parameters
    ----------
    rotvec : array_like, shape (3,)
        ``w = θ·axis``, radians.

    Returns
    -------
    R : ndarray, shape (3, 3)
        The rotation ``exp([w]×)``.
    """
    w = check_vector(rotvec, "rotvec")
    x, y, z = w.tolist()
    theta = math.sqrt(x * x + y * y + z * z)
    if theta < 1e-8:  # Taylor series: the next terms are below θ⁴/24 < 1e-33
        a, b = 1.0 - theta * theta / 6.0, 0.5 - theta * theta / 24.0
    else:
        a = math.sin(theta) / theta
        b = 2.0 * (math.sin(0.5 * theta) / theta) ** 2
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    return np.array([
        [1.0 - b * (yy + zz), b * xy - a * z, b * xz + a * y],
        [b * xy + a * z, 1.0 - b * (xx + zz), b * yz - a * x],
        [b * xz - a * y, b * yz + a * x, 1.0 - b * (xx + yy)],
    ])


#: Below this cos θ (θ > ~154°) :func:`rotvec_from_matrix` takes the axis from the symmetric part.
_HALF_TURN_COS = -0.9
#: ``2 sin θ`` below which the antisymmetric part is rounding noise (θ within 5e-15 of π): the sign is conventional.
_SIGN_ATOL = 1e-14


def rotvec_from_matrix(R: ArrayLike) -> Array:
    """Rotation vector (axis × angle, radians, angle in [0, π]) of a rotation matrix: the log map.

    Accurate to rounding at every angle, exact half turns included:

    * the angle is ``atan2(sin θ, cos θ)`` from the antisymmetric part and the trace;
    * for θ up to ~154° the axis is the antisymmetric part ``(R − Rᵀ)∨ = 2 sin θ · axis``
      (θ / sin θ → 1 at θ = 0);
    * nearer π, where sin θ vanishes, the axis comes from the symmetric part,
      ``(R + Rᵀ)/2 − cos θ · I = (1 − cos θ) · axis axisᵀ`` (its largest column), and its sign
      from the antisymmetric part; for a half turn (θ within 5e-15 of π, where the antisymmetric
      part is rounding noise and both signs give the same rotation to 1e-14) the axis's
      first largest-magnitude component is positive.

    The matrix is not validated (inner loops of the estimators); pass a rotation.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        Rotation matrix.

    Returns
    -------
    rotvec : ndarray, shape (3,)
        ``θ · axis`` with ``|rotvec| = θ ∈ [0, π]``.
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(R, dtype=float).tolist()
    wx, wy, wz = r21 - r12, r02 - r20, r10 - r01  # 2 sin θ · axis
    s = 0.5 * math.sqrt(wx * wx + wy * wy + wz * wz)
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    theta = math.atan2(s, c)
    if c > _HALF_TURN_COS:
        k = 0.5 * (1.0 + theta * theta / 6.0) if s < 1e-8 else 0.5 * theta / s  # θ / (2 sin θ)
        return np.array([k * wx, k * wy, k * wz])
    # near a half turn: column of (1 − cos θ)·axis axisᵀ with the largest diagonal entry (its largest |axis_i|)
    if r00 >= r11 and r00 >= r22:
        a = (r00 - c, 0.5 * (r10 + r01), 0.5 * (r20 + r02))
    elif r11 >= r22:
        a = (0.5 * (r01 + r10), r11 - c, 0.5 * (r21 + r12))
    else:
        a = (0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c)
    norm = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    k = theta / norm
    if a[0] * wx + a[1] * wy + a[2] * wz < -_SIGN_ATOL * norm:  # 2 sin θ along the axis: the sign, unless rounding
        k = -k
    return np.array([k * a[0], k * a[1], k * a[2]])


def skew(w: ArrayLike) -> Array:
    """Cross-product matrix ``[w]×`` with ``skew(w) @ v == cross(w, v)``.

    Parameters
    ----------
    w : array_like, shape (3,)
        Any vector (unit of the caller's).

    Returns
    -------
    W : ndarray, shape (3, 3)
        The antisymmetric matrix of `w`.
    """
    x, y, z = check_vector(w, "w")
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def skews(ws: ArrayLike) -> Array:
    """:func:`skew` of every vector of a stack: shape (..., 3) → (..., 3, 3), unchecked (for arrays the caller built).

    Parameters
    ----------
    ws : array_like, shape (..., 3)
        A stack of vectors.

    Returns
    -------
    Ws : ndarray, shape (..., 3, 3)
        ``[w]×`` of each.
    """
    v = np.asarray(ws, dtype=float)
    if v.shape[-1:] != (3,):
        raise ValueError(f"`ws`: expected vectors of 3 along the last axis, got shape {v.shape}")
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def mean_transform(Ts: ArrayLike) -> Array:
    """The mean of a stack of rigid transforms: the mean translation and scipy's mean rotation (chordal L2).

    Parameters
    ----------
    Ts : array_like, shape (n, 4, 4)
        Rigid transforms between the same two frames (e.g. the target in its holder frame, one per view), mm.

    Returns
    -------
    ndarray, shape (4, 4)
        The transform whose rotation minimises the summed squared chordal distances to the rotations
        (``scipy.spatial.transform.Rotation.mean``) and whose translation is the mean translation.

    References
    ----------
    .. [1] R. Hartley, J. Trumpf, Y. Dai and H. Li, "Rotation averaging", Int. J. Computer Vision 103(3),
       267–305, 2013 (the chordal L2 mean).
    """
    from scipy.spatial.transform import Rotation

    Ts = np.asarray(Ts, dtype=float)
    out = np.eye(4)
    out[:3, :3] = Rotation.from_matrix(Ts[:, :3, :3]).mean().as_matrix()
    out[:3, 3] = Ts[:, :3, 3].mean(axis=0)
    return out
