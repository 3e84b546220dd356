"""The paper's camera and board: a pinhole camera with Brown–Conrady distortion, and the 9 × 7 checkerboard.

Hardware (``paper_data`` and ``../shared/REFERENCE.md``): DFK 23GV024, 752 × 480 pixels of 6.0 µm;
Computar M0814-MP2, 8 mm, distortion < 1 %; board of 9 × 7 squares of 30 mm, so 8 × 6 inner corners.
Distortion follows OpenCV's model (k1, k2, p1, p2, k3) so that OpenCV's calibration estimates the
same parameters; the projection and its Jacobian, shared by every user, are :mod:`handeye.world.projection`.

References
----------
.. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 444–462, 1966.
"""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array, check_array, check_transform
from .projection import distorted_from_normalized, projection_from_camera_points

#: Pixel pitch of the DFK 23GV024's MT9V024 sensor, mm.
PIXEL_PITCH_MM = 0.006


#: Lengths of OpenCV's distortion vector: (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, τx, τy]]]]).
OPENCV_DIST_LENGTHS = (4, 5, 8, 12, 14)


class BoardOutOfViewError(ValueError):
    """Part of the board falls outside the image (or behind the camera)."""


def _check_count(value: object, name: str, *, minimum: int, what: str) -> int:
    """`value` as an int ≥ `minimum` (bools and non-integral numbers refused)."""
    expected = f"`{name}`: expected {what}, an integer ≥ {minimum}"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{expected}, got {value!r} of type {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{expected}, got {value}")
    return int(value)


def _check_scalar(value: object, name: str, *, what: str, positive: bool = False, non_negative: bool = False) -> float:
    """`value` as a finite float; with `positive` (`non_negative`) refuse values ≤ 0 (< 0)."""
    x = float(check_array(value, name, ()))
    if (positive and x <= 0) or (non_negative and x < 0):
        sign = "positive" if positive else "non-negative"
        raise ValueError(f"`{name}`: expected a {sign} {what}, got {x:g}")
    return x


def _check_dist(dist: object) -> tuple[float, float, float, float, float]:
    """OpenCV distortion coefficients as the 5-tuple (k1, k2, p1, p2, k3) the model implements."""
    d = check_array(np.ravel(dist) if isinstance(dist, np.ndarray) else dist, "dist", (None,))
    if len(d) not in OPENCV_DIST_LENGTHS:
        raise ValueError(f"`dist`: expected 4, 5, 8, 12 or 14 coefficients (OpenCV's layouts: "
                         f"k1, k2, p1, p2[, k3, …]), got {len(d)}: {d.tolist()}")
    if np.any(d[5:] != 0):
        raise ValueError(f"`dist`: expected only (k1, k2, p1, p2, k3) to be non-zero (the rational, thin-prism and tilt terms "
                         f"of OpenCV's 8/12/14-coefficient models are not implemented here), got {d.tolist()}")
    return tuple(float(x) for x in np.concatenate([d, np.zeros(5)])[:5])  # type: ignore[return-value]


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics in pixels and OpenCV distortion coefficients ``(k1, k2, p1, p2, k3)``.

    `dist` may be given in any of OpenCV's layouts (4, 5, 8, 12 or 14 coefficients, e.g. the
    ``(1, 5)`` array ``calibrateCamera`` returns); it is stored as the 5-tuple, and coefficients
    beyond k3, which this model does not implement, must be zero.

    Raises
    ------
    ValueError
        A non-integral or non-positive image size, a focal length that is not positive and finite,
        a non-finite principal point, or distortion coefficients of another length, non-finite,
        or with non-zero terms beyond k3.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    dist: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        clean = {"width": _check_count(self.width, "width", minimum=1, what="the image width in pixels"),
                 "height": _check_count(self.height, "height", minimum=1, what="the image height in pixels"),
                 "fx": _check_scalar(self.fx, "fx", what="focal length in pixels", positive=True),
                 "fy": _check_scalar(self.fy, "fy", what="focal length in pixels", positive=True),
                 "cx": _check_scalar(self.cx, "cx", what="principal point coordinate in pixels"),
                 "cy": _check_scalar(self.cy, "cy", what="principal point coordinate in pixels"),
                 "dist": _check_dist(self.dist)}
        for field, value in clean.items():  # plain ints, floats and a tuple: hashable, so pixel_rays can cache
            object.__setattr__(self, field, value)

    @property
    def K(self) -> Array:
        """Camera matrix, shape (3, 3)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def without_distortion(self) -> "PinholeCamera":
        return replace(self, dist=(0.0, 0.0, 0.0, 0.0, 0.0))


def paper_camera(*, distortion: bool = False) -> PinholeCamera:
    """The paper's camera: f = 8 mm / 6 µm ≈ 1333 px, principal point at the image centre.

    Parameters
    ----------
    distortion : bool
        Add a barrel distortion k1 = −0.08 that displaces the image corners by ≈ 0.9 % of their
        radius (the lens's "< 1 %"); default none.

    Returns
    -------
    PinholeCamera
        752 × 480 px, fx = fy = 1333.3 px, (cx, cy) = (375.5, 239.5) px.
    """
    f = 8.0 / PIXEL_PITCH_MM
    dist = (-0.08, 0.0, 0.0, 0.0, 0.0) if distortion else (0.0, 0.0, 0.0, 0.0, 0.0)
    return PinholeCamera(width=752, height=480, fx=f, fy=f, cx=375.5, cy=239.5, dist=dist)


def distort_normalized(camera: PinholeCamera, xy: ArrayLike) -> Array:
    """Apply `camera`'s distortion to normalized image coordinates (:func:`~handeye.world.projection.distorted_from_normalized`).

    Parameters
    ----------
    camera : PinholeCamera
        Its ``dist`` (k1, k2, p1, p2, k3) is used.
    xy : array_like, shape (..., 2)
        Undistorted normalized coordinates ``(X/Z, Y/Z)`` (camera frame, dimensionless).

    Returns
    -------
    ndarray, shape (..., 2)
        The distorted normalized coordinates.

    References
    ----------
    .. [1] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 1966.
    """
    return distorted_from_normalized(xy, camera.dist)


def undistort_normalized(camera: PinholeCamera, xy_d: ArrayLike, *, iterations: int = 20) -> Array:
    """Invert :func:`distort_normalized` by fixed-point iteration (as OpenCV's ``undistortPoints``).

    Parameters
    ----------
    camera : PinholeCamera
    xy_d : array_like, shape (..., 2)
        Distorted normalized coordinates (dimensionless).
    iterations : int
        Fixed-point steps ``xy ← xy − (distort(xy) − xy_d)``.

    Returns
    -------
    ndarray, shape (..., 2)
        The undistorted normalized coordinates (a copy of `xy_d` without distortion).
    """
    xy_d = np.asarray(xy_d, dtype=float)
    if not any(camera.dist):
        return xy_d.copy()
    xy = xy_d.copy()
    for _ in range(iterations):
        err = distort_normalized(camera, xy) - xy_d
        xy = xy - err
    return xy


def project_points(camera: PinholeCamera, T_target2cam: ArrayLike, points_target: ArrayLike, *, check_view: bool = True) -> Array:
    """Pixel coordinates of board points seen with board → camera pose `T_target2cam` (the simulator's camera).

    Parameters
    ----------
    camera : PinholeCamera
    T_target2cam : array_like, shape (4, 4)
        Target frame → camera frame, mm.
    points_target : array_like, shape (n, 3)
        Points in the target frame, mm.
    check_view : bool
        Refuse points outside the image (default); points behind the camera are refused either way.

    Returns
    -------
    ndarray, shape (n, 2)
        Pixels (:func:`~handeye.world.projection.projection_from_camera_points`).

    Raises
    ------
    BoardOutOfViewError
        A point behind the camera, or (with ``check_view``) outside the image.
    """
    T = check_transform(T_target2cam, "T_target2cam")
    P = check_array(points_target, "points_target", (None, 3))
    pc = P @ T[:3, :3].T + T[:3, 3]
    if np.any(pc[:, 2] <= 1e-6):
        raise BoardOutOfViewError(f"`T_target2cam`: {int(np.sum(pc[:, 2] <= 1e-6))} board point(s) are behind the camera")
    uv = projection_from_camera_points(pc, camera).uv
    if check_view:
        outside = (uv[:, 0] < 0) | (uv[:, 0] > camera.width - 1) | (uv[:, 1] < 0) | (uv[:, 1] > camera.height - 1)
        if np.any(outside):
            worst = uv[outside][0]
            raise BoardOutOfViewError(
                f"`T_target2cam`: {int(outside.sum())} of {len(uv)} corners fall outside the {camera.width} × {camera.height} image "
                f"(e.g. at pixel ({worst[0]:.0f}, {worst[1]:.0f}))")
    return uv


@functools.lru_cache(maxsize=8)
def pixel_rays(camera: PinholeCamera) -> Array:
    """Undistorted normalized coordinates of every pixel centre (cached; the renderer's rays).

    Parameters
    ----------
    camera : PinholeCamera

    Returns
    -------
    ndarray, shape (height, width, 2)
        Read-only; camera frame, dimensionless.
    """
    u, v = np.meshgrid(np.arange(camera.width, dtype=float), np.arange(camera.height, dtype=float))
    xy_d = np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy], axis=-1)
    rays = undistort_normalized(camera, xy_d)
    rays.setflags(write=False)
    return rays


@dataclass(frozen=True)
class Checkerboard:
    """A checkerboard of `squares` (columns, rows) of `square_mm`, with a white margin of `margin_mm`.

    Raises ``ValueError`` for fewer than 2 squares either way (no inner corner), a square size that
    is not positive and finite, or a negative or non-finite margin.

    The target frame has its origin at the first inner corner, x along the `squares[0]`
    direction, z out of the board's back (OpenCV's convention: corners at ``(i·s, j·s, 0)``).
    """

    squares: tuple[int, int] = (9, 7)
    square_mm: float = 30.0
    margin_mm: float = 20.0

    def __post_init__(self) -> None:
        squares = self.squares
        if isinstance(squares, (str, bytes)) or not hasattr(squares, "__len__") or len(squares) != 2:
            raise ValueError(f"`squares`: expected (columns, rows), two integers ≥ 2, got {squares!r}")
        cols = _check_count(squares[0], "squares[0]", minimum=2, what="the number of columns of squares (a board needs inner corners)")
        rows = _check_count(squares[1], "squares[1]", minimum=2, what="the number of rows of squares (a board needs inner corners)")
        object.__setattr__(self, "squares", (cols, rows))
        object.__setattr__(self, "square_mm", _check_scalar(self.square_mm, "square_mm", what="square size in mm", positive=True))
        object.__setattr__(self, "margin_mm", _check_scalar(self.margin_mm, "margin_mm", what="margin in mm", non_negative=True))

    @property
    def inner(self) -> tuple[int, int]:
        """Inner corners per row and column: (8, 6) for the paper's board."""
        return (self.squares[0] - 1, self.squares[1] - 1)

    @property
    def corners(self) -> Array:
        """Inner corners in the target frame, shape (n, 3), row by row (x fastest), as OpenCV orders them."""
        nx, ny = self.inner
        j, i = np.mgrid[0:ny, 0:nx]
        return np.column_stack([i.ravel() * self.square_mm, j.ravel() * self.square_mm, np.zeros(nx * ny)])

    @property
    def checker_extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the squares, mm."""
        s = self.square_mm
        return (-s, (self.squares[0] - 1) * s, -s, (self.squares[1] - 1) * s)

    @property
    def centroid(self) -> Array:
        """Centre of the inner corners in the target frame, shape (3,)."""
        return self.corners.mean(axis=0)

    @property
    def T_flipped2target(self) -> Array:
        """The board turned by 180° about its normal, with its origin at the opposite inner corner.

        A 9 × 7 board looks the same after this turn, so a detector may report this frame
        instead of the true one: ``T_target2cam_flipped = T_target2cam @ T_flipped2target``.
        """
        nx, ny = self.inner
        T = np.diag([-1.0, -1.0, 1.0, 1.0])
        T[:2, 3] = [(nx - 1) * self.square_mm, (ny - 1) * self.square_mm]
        return T


PAPER_BOARD = Checkerboard()
