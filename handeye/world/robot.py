"""A 6-DOF serial arm with standard Denavit–Hartenberg kinematics.

The paper's Ping-Fang robot has unpublished D-H parameters, so the simulation uses one
documented arm, chosen here and nowhere else: the **Universal Robots UR10**, whose standard
D-H parameters are published by the manufacturer.  Why this arm: a 6-DOF serial arm with a
spherical-ish wrist and 1.3 m reach, so it reaches both the paper's camera pose at position A
(gripper 0.8 m out and 0.48 m up, pointing down: eq. 20–21) and the touched board origin
(|bP| = 0.95 m, eq. 22); published repeatability ±0.1 mm, typical of the industrial arms the
paper compares itself with.

Convention (standard D-H, as in Craig's "distal" form and Corke's ``RevoluteDH``): link i is
``Rz(θ_i + offset_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)``; lengths in mm, angles in radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core.transforms import matrix_from_rotvec, rotvec_from_matrix
from ..core.validation import Array, check_array, check_transform, check_vector


class UnreachablePoseError(ValueError):
    """The arm cannot reach a pose (out of reach, or only outside its joint limits)."""


@dataclass(frozen=True)
class RevoluteDH:
    """One revolute joint in standard D-H form.

    Attributes
    ----------
    d_mm : float
        Offset along the previous z axis, mm.
    a_mm : float
        Length along the new x axis, mm.
    alpha_rad : float
        Twist about the new x axis, radians.
    offset_rad : float
        Joint-angle offset added to the joint variable, radians.
    q_min_rad, q_max_rad : float
        Joint limits, radians.
    """

    d_mm: float
    a_mm: float
    alpha_rad: float
    offset_rad: float = 0.0
    q_min_rad: float = -2 * np.pi
    q_max_rad: float = 2 * np.pi

    def transform(self, q: float) -> Array:
        """``T_link(i)2link(i-1)`` for joint angle `q`, shape (4, 4)."""
        th = q + self.offset_rad
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(self.alpha_rad), np.sin(self.alpha_rad)
        return np.array([
            [ct, -st * ca, st * sa, self.a_mm * ct],
            [st, ct * ca, -ct * sa, self.a_mm * st],
            [0.0, sa, ca, self.d_mm],
            [0.0, 0.0, 0.0, 1.0],
        ])


@dataclass(frozen=True)
class SerialArm:
    """A serial arm: its links, where the numbers come from, and its published figures."""

    name: str
    links: tuple[RevoluteDH, ...]
    source: str
    reach_mm: float
    repeatability_mm: float

    @property
    def n_joints(self) -> int:
        return len(self.links)

    @property
    def max_reach_mm(self) -> float:
        """Geometric bound on the flange's distance from the shoulder (sum of the link lengths after joint 1)."""
        return float(sum(abs(link.a_mm) + abs(link.d_mm) for link in self.links[1:]))


#: The simulated arm (the one place the choice is made; see the module docstring).
UR10 = SerialArm(
    name="Universal Robots UR10",
    links=(
        RevoluteDH(d_mm=127.3, a_mm=0.0, alpha_rad=np.pi / 2),
        RevoluteDH(d_mm=0.0, a_mm=-612.0, alpha_rad=0.0),
        RevoluteDH(d_mm=0.0, a_mm=-572.3, alpha_rad=0.0),
        RevoluteDH(d_mm=163.941, a_mm=0.0, alpha_rad=np.pi / 2),
        RevoluteDH(d_mm=115.7, a_mm=0.0, alpha_rad=-np.pi / 2),
        RevoluteDH(d_mm=92.2, a_mm=0.0, alpha_rad=0.0),
    ),
    source="Universal Robots, 'DH parameters for calculations of kinematics and dynamics' (UR10, CB3/e-Series)",
    reach_mm=1300.0,
    repeatability_mm=0.1,
)

NOMINAL_ARM = UR10


def check_joints(arm: SerialArm, q: ArrayLike, name: str = "q") -> Array:
    """Return joint vector `q` (n,), refusing a wrong length, NaN, or a value outside the joint limits.

    Parameters
    ----------
    arm : SerialArm
        The arm (its number of links and joint limits, rad).
    q : array_like, shape (n,)
        Joint angles, radians.
    name : str
        The argument's name, quoted in a refusal.

    Returns
    -------
    q : ndarray, shape (n,)
        float64 joint angles, radians.
    """
    q = check_array(q, name, (arm.n_joints,))
    for i, (qi, link) in enumerate(zip(q, arm.links)):
        if not link.q_min_rad <= qi <= link.q_max_rad:
            raise ValueError(f"`{name}`: joint {i + 1} = {qi:.3f} rad is outside its limits [{link.q_min_rad:.3f}, {link.q_max_rad:.3f}]")
    return q


def link_frames(arm: SerialArm, q: ArrayLike) -> Array:
    """Every link frame in the base frame, ``Ts_link2base`` of shape (n + 1, 4, 4); index 0 is the base.

    Parameters
    ----------
    arm : SerialArm
        Standard D-H links (lengths mm, angles rad).
    q : array_like, shape (n,)
        Joint angles, radians (checked by :func:`check_joints`).

    Returns
    -------
    Ts_link2base : ndarray, shape (n + 1, 4, 4)
        Link i → base, mm; the last is the flange (``T_gripper2base``).

    References
    ----------
    .. [1] Denavit, J., Hartenberg, R. S. (1955). "A kinematic notation for lower-pair mechanisms based on
       matrices." Journal of Applied Mechanics 22, 215–221.
    """
    q = check_joints(arm, q)
    frames = [np.eye(4)]
    for qi, link in zip(q, arm.links):
        frames.append(frames[-1] @ link.transform(qi))
    return np.stack(frames)


def forward_kinematics(arm: SerialArm, q: ArrayLike) -> Array:
    """Flange (gripper) pose ``T_gripper2base`` for joint vector `q`, shape (4, 4).

    Parameters
    ----------
    arm : SerialArm
        The arm: standard D-H links (lengths mm, angles rad), the flange last.
    q : array_like, shape (n,)
        Joint angles, radians (checked by :func:`check_joints`).

    Returns
    -------
    T_gripper2base : ndarray, shape (4, 4)
        Gripper (flange) → base, mm.

    References
    ----------
    .. [1] Denavit, J., Hartenberg, R. S. (1955). "A kinematic notation for lower-pair mechanisms based on
       matrices." Journal of Applied Mechanics 22, 215–221.
    """
    return link_frames(arm, q)[-1]


def _pose_error(T: Array, T_goal: Array) -> Array:
    """(position error mm, orientation error rad × 1000 mm): 1 mrad weighs like 1 mm."""
    rotvec = rotvec_from_matrix(T_goal[:3, :3] @ T[:3, :3].T)
    return np.concatenate([T_goal[:3, 3] - T[:3, 3], 1000.0 * rotvec])


def inverse_kinematics(
    arm: SerialArm,
    T_gripper2base: ArrayLike,
    *,
    q_start: ArrayLike,
    tol_mm: float = 1e-9,
    max_iter: int = 200,
) -> Array:
    """Joint vector reaching `T_gripper2base`, by damped least squares from `q_start`.

    The result is checked by forward kinematics: position within `tol_mm` and orientation
    within `tol_mm`/1000 rad, and every joint within its limits.

    Parameters
    ----------
    arm : SerialArm
        The arm.
    T_gripper2base : array_like, shape (4, 4)
        The pose to reach, gripper → base, mm.
    q_start : array_like, shape (n,)
        Joint angles to start from (rad); the solution stays on this start's branch.
    tol_mm : float
        Position tolerance, mm (orientation: ``tol_mm / 1000`` rad).
    max_iter : int
        Largest number of damped Gauss–Newton steps.

    Returns
    -------
    q : ndarray, shape (n,)
        Joint angles, radians, within the arm's limits.

    Raises
    ------
    UnreachablePoseError
        If no such joint vector is found from `q_start` (out of reach or beyond the limits).

    References
    ----------
    .. [1] Wampler, C. W. (1986). "Manipulator inverse kinematic solutions based on vector formulations and
       damped least-squares methods." IEEE Transactions on Systems, Man, and Cybernetics 16(1), 93–101.
    """
    T_goal = check_transform(T_gripper2base, "T_gripper2base")
    q = check_joints(arm, q_start, "q_start").copy()
    dist = np.linalg.norm(T_goal[:3, 3] - np.array([0.0, 0.0, arm.links[0].d_mm]))
    if dist > arm.max_reach_mm:
        raise UnreachablePoseError(
            f"`T_gripper2base`: expected a pose within the {arm.name}'s reach (at most {arm.max_reach_mm:.0f} mm from the "
            f"shoulder), got one {dist:.0f} mm away")
    lam = 1e-6
    err = _pose_error(forward_kinematics_unchecked(arm, q), T_goal)
    for _ in range(max_iter):
        if np.abs(err).max() < tol_mm:
            break
        J = geometric_jacobian(arm, q)
        J[3:] *= 1000.0  # orientation rows in the units of _pose_error
        step = np.linalg.solve(J.T @ J + lam * np.eye(arm.n_joints), J.T @ err)
        q_new = q + step
        err_new = _pose_error(forward_kinematics_unchecked(arm, q_new), T_goal)
        if np.linalg.norm(err_new) < np.linalg.norm(err):
            q, err, lam = q_new, err_new, max(lam / 10, 1e-12)
        else:
            lam *= 10
            if lam > 1e8:
                break
    if np.abs(err).max() >= tol_mm:
        raise UnreachablePoseError(
            f"`T_gripper2base`: the {arm.name} does not reach this pose from the start configuration "
            f"(remaining error {np.abs(err[:3]).max():.3g} mm, {np.abs(err[3:]).max() / 1000:.3g} rad)")
    q = (q + np.pi) % (2 * np.pi) - np.pi  # wrap to (−π, π]
    try:
        check_joints(arm, q)
    except ValueError as exc:
        raise UnreachablePoseError(f"`T_gripper2base`: reachable only outside the joint limits ({exc})") from None
    return q


def geometric_jacobian(arm: SerialArm, q: Array) -> Array:
    """Geometric Jacobian of the flange, shape (6, n): rows (v in mm/rad, ω in rad/rad), base frame.

    Parameters
    ----------
    arm : SerialArm
        The arm.
    q : ndarray, shape (n,)
        Joint angles, radians (not checked: the inner loop of :func:`inverse_kinematics`).

    Returns
    -------
    J : ndarray, shape (6, n)
        Column i: the flange's linear velocity (mm/rad) and angular velocity (rad/rad) in the base frame
        per unit rate of joint i.
    """
    frames = [np.eye(4)]
    for qi, link in zip(q, arm.links):
        frames.append(frames[-1] @ link.transform(qi))
    p_end = frames[-1][:3, 3]
    J = np.empty((6, arm.n_joints))
    for i in range(arm.n_joints):
        z, p = frames[i][:3, 2], frames[i][:3, 3]
        J[:3, i] = np.cross(z, p_end - p)
        J[3:, i] = z
    return J


def forward_kinematics_unchecked(arm: SerialArm, q: Array) -> Array:
    """Forward kinematics without validation (inner loop of :func:`inverse_kinematics`).

    Parameters
    ----------
    arm : SerialArm
        The arm's standard D-H links.
    q : ndarray, shape (n,)
        Joint angles, radians, trusted (not checked against the limits).

    Returns
    -------
    T_gripper2base : ndarray, shape (4, 4)
        Gripper (flange) → base, mm.
    """
    T = np.eye(4)
    for qi, link in zip(q, arm.links):
        T = T @ link.transform(qi)
    return T


def translate_gripper(arm: SerialArm, q: ArrayLike, *, d_base: ArrayLike, steps: int = 10) -> Array:
    """Joints after a pure translation of the gripper by `d_base` (base frame, mm), orientation held.

    Follows the straight line in `steps` increments (as a controller's linear move does), so
    the arm stays on one IK branch; the end pose is checked by forward kinematics.

    Parameters
    ----------
    arm : SerialArm
        The arm.
    q : array_like, shape (n,)
        Joint angles at the start, radians.
    d_base : array_like, shape (3,)
        The gripper's displacement, base frame, mm.
    steps : int
        Increments along the line.

    Returns
    -------
    q_end : ndarray, shape (n,)
        Joint angles after the move, radians.

    Raises
    ------
    UnreachablePoseError
        If the line leaves the workspace or the joint limits.
    """
    q = check_joints(arm, q)
    d = check_vector(d_base, "d_base")
    T0 = forward_kinematics(arm, q)
    for k in range(1, steps + 1):
        T = T0.copy()
        T[:3, 3] += d * k / steps
        try:
            q = inverse_kinematics(arm, T, q_start=q)
        except UnreachablePoseError as exc:
            raise UnreachablePoseError(
                f"`d_base`: the translation by {np.round(d, 3).tolist()} mm leaves the workspace at {100 * k / steps:.0f}% of the way ({exc})"
            ) from None
    T_end = forward_kinematics(arm, q)
    assert_pose = np.abs(T_end[:3, 3] - (T0[:3, 3] + d)).max()
    if assert_pose > 1e-6 or np.abs(T_end[:3, :3] - T0[:3, :3]).max() > 1e-9:
        raise UnreachablePoseError(f"`d_base`: forward kinematics does not confirm the translation (off by {assert_pose:.3g} mm)")
    return q
