"""The paper's method: the rotation from two translations (eq. 7–11), the translation from a touch (eq. 12–13).

Paper symbols and frame names (the one place they are mapped; see also :mod:`handeye.paper`):

=============  =====================================================================
paper          this library
=============  =====================================================================
R, T, X        ``R_gripper2cam``, ``t_gripper2cam``, ``T_gripper2cam`` (``cP = R·eP + T``)
eR, eT (eq. 3) ``R_cam2gripper``, ``t_cam2gripper`` (eq. 3 calls R⁻¹ "eR")
eR, eT (eq.13) ``R_base2gripper``, ``t_base2gripper`` (the same symbol, another transform)
W1, W2, W3     ``Ts_target2cam``: board (target) → camera extrinsics at positions A, B, C
a, a'          ``u_gripper``, ``u2_gripper``: unit shift of a scene-fixed point in the gripper frame
b, b'          ``u_cam``, ``u2_cam``: unit shift of the board origin in the camera frame
A, B (eq. 10)  ``basis_gripper = [a, a', a×a']``, ``basis_cam = [b, b', b×b']``
bP, eP, cP     ``p_base``, ``p_gripper``, ``p_cam``: the touched board origin in each frame
=============  =====================================================================

OpenCV's ``calibrateHandEye`` returns ``T_cam2gripper``, the inverse of the paper's X.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core.transforms import rotation_from_matrix, transform_from
from ..core.validation import POSE_ATOL, Array, check_array, check_not_parallel, check_rotation, check_transform, check_unit_vector, check_vector

#: Orthonormalisation variants of eq. 11 accepted by :func:`rotation_from_translations`.
ROTATION_METHODS = ("paper", "gram_schmidt", "gram_schmidt_reversed", "polar")

#: What each of the paper's equations computes, in the paper's symbols (used by the audit of
#: the text's equation references).
EQUATION_OUTPUTS = {7: "a", 8: "a", 9: "a'", 10: "A", 11: "R", 12: "T", 13: "eP"}


def displacement_from_extrinsics(*, T_target2cam_before: ArrayLike, T_target2cam_after: ArrayLike) -> Array:
    """Shift of the board origin in the camera frame between two views (the paper's k·b, eq. 7).

    The 4th column of an extrinsic matrix ``T_target2cam`` is the board origin in camera
    coordinates (the paper's cP), so ``cP' − cP`` is the difference of the two columns.

    Parameters
    ----------
    T_target2cam_before, T_target2cam_after : array_like, shape (4, 4)
        Board → camera extrinsics before and after a pure translation of the gripper.
        Only the translation columns are used, so the rotation blocks need not be exact
        (the paper's are printed with 3 decimals).

    Returns
    -------
    d_cam : ndarray, shape (3,)
        ``t_after − t_before`` in millimetres, camera frame.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    before = check_array(T_target2cam_before, "T_target2cam_before", (4, 4))
    after = check_array(T_target2cam_after, "T_target2cam_after", (4, 4))
    return after[:3, 3] - before[:3, 3]


def basis_from_directions(u: ArrayLike, u2: ArrayLike, *, names: tuple[str, str] = ("u", "u2")) -> Array:
    """The matrix ``[û, û2, û × û2]`` of eq. 10 (the paper's A from a, a' and B from b, b').

    Parameters
    ----------
    u, u2 : array_like, shape (3,)
        Two non-parallel directions (any length; each is scaled to unit length first).
    names : (str, str)
        Argument names used in error messages.

    Returns
    -------
    basis : ndarray, shape (3, 3)
        Columns û, û2 and their cross product, as eq. 17–18 print them (the third column has
        length sin∠(u, u2), so the matrix is orthonormal only if u ⟂ u2).

    Raises
    ------
    ValueError
        A zero-length direction.
    DegenerateMotionError
        Parallel directions, checked before any division.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    check_not_parallel(u, u2, names)
    u = check_unit_vector(u, names[0])
    u2 = check_unit_vector(u2, names[1])
    return np.column_stack([u, u2, np.cross(u, u2)])


def _gram_schmidt(u: Array, u2: Array) -> Array:
    """Orthonormal ``[e1, e2, e1×e2]`` with e1 along `u` and e2 in the plane of `u`, `u2`."""
    e1 = u / np.linalg.norm(u)
    e2 = u2 - (u2 @ e1) * e1
    e2 /= np.linalg.norm(e2)
    return np.column_stack([e1, e2, np.cross(e1, e2)])


def rotation_from_translations(
    *,
    u_gripper: ArrayLike,
    u2_gripper: ArrayLike,
    u_cam: ArrayLike,
    u2_cam: ArrayLike,
    method: str = "paper",
) -> Array:
    """Hand-eye rotation from two translations, ``R_gripper2cam`` with ``R·a = b``, ``R·a' = b'``.

    Parameters
    ----------
    u_gripper, u2_gripper : array_like, shape (3,)
        The paper's a, a': directions in which a scene-fixed point's coordinates move in the
        gripper frame during the first and second translation (eq. 4, ``eP' = eP + k·a``).
    u_cam, u2_cam : array_like, shape (3,)
        The paper's b, b': the board origin's shift in the camera frame for the same two
        translations (eq. 7), e.g. from :func:`displacement_from_extrinsics`.
    method : {"paper", "gram_schmidt", "gram_schmidt_reversed", "polar"}
        ``"paper"``: ``B·A⁻¹`` as eq. 11 writes it; a rotation only if the angle between b, b'
        equals that between a, a'.  ``"gram_schmidt"``: orthonormalise each pair keeping the
        first direction, then ``B·Aᵀ``.  ``"gram_schmidt_reversed"``: the same keeping the
        second direction.  ``"polar"``: the rotation nearest to ``B·A⁻¹`` (SVD).

    Returns
    -------
    R_gripper2cam : ndarray, shape (3, 3)
        Gripper → camera rotation (the paper's R).  Exactly orthonormal for every method but
        ``"paper"``.

    Raises
    ------
    ValueError
        Unknown `method`, or a zero or non-finite direction.
    DegenerateMotionError
        Parallel translations on either side, checked before solving.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    if method not in ROTATION_METHODS:
        raise ValueError(f"`method`: expected one of {ROTATION_METHODS}, got {method!r}")
    A = basis_from_directions(u_gripper, u2_gripper, names=("u_gripper", "u2_gripper"))  # eq. 10, A
    B = basis_from_directions(u_cam, u2_cam, names=("u_cam", "u2_cam"))  # eq. 10, B
    if method == "paper":
        return B @ np.linalg.inv(A)  # eq. 11
    if method == "polar":
        return rotation_from_matrix(B @ np.linalg.inv(A))
    if method == "gram_schmidt":
        return _gram_schmidt(B[:, 0], B[:, 1]) @ _gram_schmidt(A[:, 0], A[:, 1]).T
    # gram_schmidt_reversed: keep the second direction exactly (R·a' = b').
    return _gram_schmidt(B[:, 1], B[:, 0]) @ _gram_schmidt(A[:, 1], A[:, 0]).T


def gripper_direction_from_base_motion(*, R_base2gripper: ArrayLike, d_base: ArrayLike) -> Array:
    """Unit shift of a scene-fixed point in the gripper frame when the gripper translates by `d_base`.

    A fixed point's gripper coordinates move opposite to the gripper: ``−R_base2gripper·d̂``.
    The paper instead enters the commanded vector itself as a (eq. 17); see notebook 02.

    Parameters
    ----------
    R_base2gripper : array_like, shape (3, 3)
        Base → gripper rotation, constant during a pure translation.
    d_base : array_like, shape (3,)
        Gripper translation in the base frame (any non-zero length).

    Returns
    -------
    u_gripper : ndarray, shape (3,)
        Unit vector, gripper frame: the a of eq. 4.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    R = check_rotation(R_base2gripper, "R_base2gripper", atol=POSE_ATOL)
    return -R @ check_unit_vector(d_base, "d_base")


def point_in_gripper_from_touch(*, T_base2gripper: ArrayLike, p_base: ArrayLike) -> Array:
    """The touched point in the gripper frame, ``eP = eR·bP + eT`` (eq. 13).

    Parameters
    ----------
    T_base2gripper : array_like, shape (4, 4)
        Base → gripper transform at the pose where the board was imaged (the inverse of the
        controller's gripper → base pose; the paper's eR, eT of eq. 20–21).
    p_base : array_like, shape (3,)
        The board origin in the base frame, read from the controller with the tool tip on it
        (the paper's bP, eq. 22), mm.

    Returns
    -------
    p_gripper : ndarray, shape (3,)
        The board origin in the gripper frame (the paper's eP), mm.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    T = check_transform(T_base2gripper, "T_base2gripper", atol=POSE_ATOL)
    return T[:3, :3] @ check_vector(p_base, "p_base") + T[:3, 3]  # eq. 13


def translation_from_touch(
    *, R_gripper2cam: ArrayLike, p_cam: ArrayLike, p_gripper: ArrayLike, require_rotation: bool = True
) -> Array:
    """Hand-eye translation ``T = cP − R·eP`` (eq. 12).

    Parameters
    ----------
    R_gripper2cam : array_like, shape (3, 3)
        Gripper → camera rotation (the paper's R).  With ``require_rotation=False`` any
        3 × 3 matrix is accepted, so that the paper's un-orthonormalised eq. 11 result can be
        propagated exactly as the paper does.
    p_cam : array_like, shape (3,)
        The same point in the camera frame (the paper's cP: 4th column of the extrinsics), mm.
    p_gripper : array_like, shape (3,)
        The point in the gripper frame (the paper's eP, from :func:`point_in_gripper_from_touch`), mm.
    require_rotation : bool
        Check `R_gripper2cam` as a rotation (False: any 3 × 3 matrix, as the paper propagates it).

    Returns
    -------
    t_gripper2cam : ndarray, shape (3,)
        The gripper origin in the camera frame (the paper's T), mm.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    if require_rotation:
        R = check_rotation(R_gripper2cam, "R_gripper2cam")
    else:
        R = check_array(R_gripper2cam, "R_gripper2cam", (3, 3))
    return check_vector(p_cam, "p_cam") - R @ check_vector(p_gripper, "p_gripper")  # eq. 12


@dataclass(frozen=True)
class TranslationTouchCalibration:
    """Every intermediate quantity of the paper's procedure (frames in the field names).

    Attributes
    ----------
    d_cam, d2_cam : ndarray, shape (3,)
        Board-origin shifts in the camera frame, B − A and C − B (the paper's k·b, k'·b'), mm.
    basis_gripper, basis_cam : ndarray, shape (3, 3)
        The paper's A and B of eq. 10.
    R_gripper2cam : ndarray, shape (3, 3)
        The paper's R (eq. 11, or an orthonormalised variant).
    p_cam, p_gripper : ndarray, shape (3,)
        The touched board origin in the camera frame (cP) and the gripper frame (eP), mm.
    t_gripper2cam : ndarray, shape (3,)
        The paper's T (eq. 12), mm.
    T_gripper2cam : ndarray, shape (4, 4)
        The paper's X (gripper → camera).  OpenCV's ``T_cam2gripper`` is its inverse.
    """

    d_cam: Array
    d2_cam: Array
    basis_gripper: Array
    basis_cam: Array
    R_gripper2cam: Array
    p_cam: Array
    p_gripper: Array
    t_gripper2cam: Array
    T_gripper2cam: Array


def calibrate_translations_touch(
    *,
    Ts_target2cam: ArrayLike,
    u_gripper: ArrayLike,
    u2_gripper: ArrayLike,
    T_base2gripper: ArrayLike,
    p_base: ArrayLike,
    touch_view: int = 0,
    method: str = "paper",
) -> TranslationTouchCalibration:
    """The paper's whole procedure (section "The summary of the hand-eye calibration process").

    Parameters
    ----------
    Ts_target2cam : array_like, shape (3, 4, 4)
        Board → camera extrinsics at positions A, B, C (the paper's W1, W2, W3): A → B is the
        first pure translation, B → C the second.  Only the translation columns enter.
    u_gripper, u2_gripper : array_like, shape (3,)
        The paper's a, a' (see :func:`rotation_from_translations`).
    T_base2gripper : array_like, shape (4, 4)
        Base → gripper transform at the view `touch_view` (the paper's eR, eT at A).
    p_base : array_like, shape (3,)
        The board origin touched with the tool tip, base frame (the paper's bP), mm.
    touch_view : int
        Which view's extrinsics give cP (the paper uses position A, index 0).
    method : str
        Orthonormalisation of eq. 11, see :func:`rotation_from_translations`.

    Returns
    -------
    TranslationTouchCalibration

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    Ts = check_array(Ts_target2cam, "Ts_target2cam", (3, 4, 4))
    if isinstance(touch_view, bool) or not isinstance(touch_view, (int, np.integer)) or touch_view not in (0, 1, 2):
        raise ValueError(f"`touch_view`: expected the integer 0, 1 or 2 (position A, B or C), got {touch_view!r}")
    d_cam = displacement_from_extrinsics(T_target2cam_before=Ts[0], T_target2cam_after=Ts[1])
    d2_cam = displacement_from_extrinsics(T_target2cam_before=Ts[1], T_target2cam_after=Ts[2])
    for name, d in (("Ts_target2cam[1] − Ts_target2cam[0]", d_cam), ("Ts_target2cam[2] − Ts_target2cam[1]", d2_cam)):
        if np.linalg.norm(d) < 1e-9:
            raise ValueError(f"`Ts_target2cam`: expected the board origin to move between views, got a zero shift {name}")
    R = rotation_from_translations(u_gripper=u_gripper, u2_gripper=u2_gripper, u_cam=d_cam, u2_cam=d2_cam, method=method)
    p_cam = Ts[touch_view, :3, 3].copy()
    p_gripper = point_in_gripper_from_touch(T_base2gripper=T_base2gripper, p_base=p_base)
    t = translation_from_touch(R_gripper2cam=R, p_cam=p_cam, p_gripper=p_gripper, require_rotation=method != "paper")
    return TranslationTouchCalibration(
        d_cam=d_cam,
        d2_cam=d2_cam,
        basis_gripper=basis_from_directions(u_gripper, u2_gripper, names=("u_gripper", "u2_gripper")),
        basis_cam=basis_from_directions(d_cam, d2_cam, names=("u_cam", "u2_cam")),
        R_gripper2cam=R,
        p_cam=p_cam,
        p_gripper=p_gripper,
        t_gripper2cam=t,
        T_gripper2cam=transform_from(R=R, t=t, check=method != "paper"),
    )
