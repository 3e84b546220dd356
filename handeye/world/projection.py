"""The one camera model of the package: pinhole projection, Brown–Conrady distortion, and their Jacobian.

Every user projects through here: the simulator (:func:`handeye.world.camera.project_points`), the
bundle adjustments (:mod:`handeye.calibration.bundle`, :mod:`handeye.calibration.estimators`), the full
model and its bound (:mod:`handeye.calibration.full_model`).  A camera-frame point ``p = (X, Y, Z)`` (mm)
goes to normalized coordinates ``(x, y) = (X/Z, Y/Z)``, is distorted by OpenCV's five coefficients
(k1, k2, p1, p2, k3) — radial ``1 + k1·r² + k2·r⁴ + k3·r⁶`` and the decentring (tangential) terms —

``x_d = x·radial + 2·p1·x·y + p2·(r² + 2x²)``,  ``y_d = y·radial + p1·(r² + 2y²) + 2·p2·x·y``,

and lands at pixel ``(fx·x_d + cx, fy·y_d + cy)``.  The Jacobian (:func:`projection_from_camera_points`
with ``jacobian=True``) is that of the pixels with respect to the camera-frame point and to the nine
intrinsics :data:`INTRINSIC_NAMES`, in closed form.

References
----------
.. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 444–462, 1966.
.. [2] A. E. Conrady, "Decentred lens-systems", *Monthly Notices of the Royal Astronomical Society* 79, 384–390, 1919.
.. [3] OpenCV, "Camera calibration and 3D reconstruction" (``calib3d``): the same five-coefficient model.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array

#: The intrinsics in the order of :attr:`Projection.d_intrinsics`' columns: focal lengths and principal point (px),
#: then OpenCV's distortion coefficients (dimensionless).
INTRINSIC_NAMES = ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3")


class Intrinsics(NamedTuple):
    """Intrinsics as plain numbers, unchecked (what an optimiser varies; :class:`~handeye.world.camera.PinholeCamera` checks).

    Any object with these five attributes projects the same (a ``PinholeCamera`` does).
    """

    fx: float  #: focal length along x, px
    fy: float  #: focal length along y, px
    cx: float  #: principal point, px
    cy: float  #: principal point, px
    dist: tuple[float, float, float, float, float]  #: (k1, k2, p1, p2, k3)

    @classmethod
    def from_vector(cls, values: ArrayLike) -> "Intrinsics":
        """The intrinsics of a vector (9,) in the order of :data:`INTRINSIC_NAMES`."""
        v = np.asarray(values, dtype=float)
        return cls(v[0], v[1], v[2], v[3], tuple(v[4:9]))


def vector_from_intrinsics(camera: Intrinsics) -> Array:
    """A camera's intrinsics as one vector, the inverse of :meth:`Intrinsics.from_vector`.

    Parameters
    ----------
    camera : Intrinsics or PinholeCamera
        Anything with ``fx, fy, cx, cy`` (px) and ``dist`` (k1, k2, p1, p2, k3).

    Returns
    -------
    ndarray, shape (9,)
        In the order of :data:`INTRINSIC_NAMES`.
    """
    return np.array([camera.fx, camera.fy, camera.cx, camera.cy, *camera.dist], dtype=float)


class Projection(NamedTuple):
    """Pixels of camera-frame points and, on request, their derivatives (:func:`projection_from_camera_points`)."""

    uv: Array  #: (..., 2), px
    d_point: Array | None  #: (..., 2, 3), px per mm of the camera-frame point
    d_intrinsics: Array | None  #: (..., 2, 9), px per unit of each of INTRINSIC_NAMES


def distorted_from_normalized(xy: ArrayLike, dist: ArrayLike) -> Array:
    """Brown–Conrady distortion (OpenCV's five coefficients) of normalized image coordinates.

    Parameters
    ----------
    xy : array_like, shape (..., 2)
        Undistorted normalized coordinates ``(X/Z, Y/Z)`` of camera-frame points (dimensionless).
    dist : array_like, shape (5,)
        (k1, k2, p1, p2, k3).

    Returns
    -------
    ndarray, shape (..., 2)
        The distorted normalized coordinates ``(x_d, y_d)``.

    References
    ----------
    .. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 1966.
    """
    xy = np.asarray(xy, dtype=float)
    k1, k2, p1, p2, k3 = dist
    x, y = xy[..., 0], xy[..., 1]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.stack([xd, yd], axis=-1)


def projection_from_camera_points(points_cam: ArrayLike, camera: Intrinsics, *, jacobian: bool = False,
                                  intrinsics_jacobian: bool = False) -> Projection:
    """Pixels of camera-frame points through the pinhole and the distortion, with their closed-form Jacobian.

    Parameters
    ----------
    points_cam : array_like, shape (..., 3)
        Points in the camera frame, mm (in front of the camera: Z > 0; not checked here).
    camera : Intrinsics or PinholeCamera
        Anything with ``fx, fy, cx, cy`` (px) and ``dist`` (k1, k2, p1, p2, k3).
    jacobian : bool
        Also return the derivatives with respect to the point.
    intrinsics_jacobian : bool
        Also return the derivatives with respect to the intrinsics (only where they are estimated: a cost).

    Returns
    -------
    Projection
        ``uv`` (..., 2) px; with `jacobian`, ``d_point`` (..., 2, 3) = ∂uv/∂p (px per mm); with
        `intrinsics_jacobian`, ``d_intrinsics`` (..., 2, 9) = ∂uv/∂(:data:`INTRINSIC_NAMES`); None otherwise.

    References
    ----------
    .. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 1966.
    .. [2] A. E. Conrady, "Decentred lens-systems", *Monthly Notices of the RAS* 79, 1919.
    """
    pc = np.asarray(points_cam, dtype=float)
    xy = pc[..., :2] / pc[..., 2:3]
    xy_d = distorted_from_normalized(xy, camera.dist)
    uv = xy_d * [camera.fx, camera.fy] + [camera.cx, camera.cy]
    if not (jacobian or intrinsics_jacobian):
        return Projection(uv, None, None)
    x, y = xy[..., 0], xy[..., 1]
    r2 = x * x + y * y
    d_point = _point_jacobian(x, y, r2, pc[..., 2], camera) if jacobian else None
    if not intrinsics_jacobian:
        return Projection(uv, d_point, None)
    f = np.array([camera.fx, camera.fy])
    d_k = np.zeros(x.shape + (2, 9))
    d_k[..., 0, 0], d_k[..., 1, 1] = xy_d[..., 0], xy_d[..., 1]
    d_k[..., 0, 2] = d_k[..., 1, 3] = 1.0
    for col, term in ((4, r2), (5, r2**2), (8, r2**3)):  # k1, k2, k3: ∂(x_d, y_d) = (x, y)·r^(2j)
        d_k[..., 0, col], d_k[..., 1, col] = f[0] * x * term, f[1] * y * term
    d_k[..., 0, 6], d_k[..., 1, 6] = f[0] * 2 * x * y, f[1] * (r2 + 2 * y * y)  # p1
    d_k[..., 0, 7], d_k[..., 1, 7] = f[0] * (r2 + 2 * x * x), f[1] * 2 * x * y  # p2
    return Projection(uv, d_point, d_k)


def _point_jacobian(x: Array, y: Array, r2: Array, z: Array, camera: Intrinsics) -> Array:
    """∂uv/∂p (..., 2, 3) at normalized coordinates (x, y), r² = x² + y², depth z (mm)."""
    k1, k2, p1, p2, k3 = camera.dist
    radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
    slope = k1 + 2 * k2 * r2 + 3 * k3 * r2**2  # ∂radial/∂r²
    cross = 2 * x * y * slope + 2 * p1 * x + 2 * p2 * y  # ∂x_d/∂y = ∂y_d/∂x
    dd = np.empty(x.shape + (2, 2))  # ∂(u, v)/∂(x, y): the distortion's Jacobian times the focal lengths
    dd[..., 0, 0] = camera.fx * (radial + 2 * x * x * slope + 2 * p1 * y + 6 * p2 * x)
    dd[..., 0, 1] = camera.fx * cross
    dd[..., 1, 0] = camera.fy * cross
    dd[..., 1, 1] = camera.fy * (radial + 2 * y * y * slope + 6 * p1 * y + 2 * p2 * x)
    d_point = np.empty(x.shape + (2, 3))  # times ∂(x, y)/∂p = [[1, 0, −x], [0, 1, −y]] / Z
    d_point[..., :2] = dd / z[..., None, None]
    d_point[..., 2] = -(d_point[..., 0] * x[..., None] + d_point[..., 1] * y[..., None])
    return d_point


__all__ = ["INTRINSIC_NAMES", "Intrinsics", "Projection", "distorted_from_normalized", "projection_from_camera_points", "vector_from_intrinsics"]
