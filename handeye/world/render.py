"""Grayscale images of the checkerboard seen by the paper's camera.

Each pixel is the average of the board's reflectance over the pixel's footprint on the board,
computed in closed form per board axis (a separable box filter over the footprint's axis-aligned
bounding box in board coordinates).  That is exact for a board aligned with the pixel grid and an
approximation otherwise: for the paper's board, turned ~158° in the image, edge pixels differ from a
48 × 48 supersampled reference by ~13 gray levels RMS (of 180), and the detected corners by a few
hundredths of a pixel — an anti-aliasing that a detector has to work with, not an exact one.  Distortion is applied by tracing each pixel's undistorted ray.  Optional
Gaussian blur (defocus) and sensor noise follow; the result is quantised to 8 bits, as a real
camera's output is, so a detector has to work on it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.ndimage import gaussian_filter

from .camera import BoardOutOfViewError, Checkerboard, PinholeCamera, pixel_rays, project_points
from ..core.validation import Array, check_transform

#: Gray levels (8-bit) of the black squares, the white squares and margin, and the background.
BLACK, WHITE, BACKGROUND = 35.0, 215.0, 110.0


def _box_square_wave(x: Array, w: Array, s: float, lo: float, hi: float) -> Array:
    """Average over [x − w, x + w] of the ±1 square wave (squares of side `s`, +1 on [0, s)) times the indicator of [lo, hi].

    Integrating only over the part of the footprint inside the squares makes the board's outer edge
    exact along this axis.
    """
    def integral(t: Array) -> Array:  # ∫₀ᵗ f, a triangle wave of period 2s
        return s * (1.0 - np.abs(np.mod(t / s, 2.0) - 1.0))
    w = np.maximum(w, 1e-9)
    a, b = np.clip(x - w, lo, hi), np.clip(x + w, lo, hi)
    return (integral(b) - integral(a)) / (2.0 * w)


def _box_inside(x: Array, w: Array, lo: float, hi: float) -> Array:
    """Fraction of [x − w, x + w] inside [lo, hi]."""
    w = np.maximum(w, 1e-9)
    return np.clip((np.minimum(x + w, hi) - np.maximum(x - w, lo)) / (2.0 * w), 0.0, 1.0)


def board_coordinates(camera: PinholeCamera, T_target2cam: ArrayLike, roi: tuple[slice, slice] | None = None) -> tuple[Array, Array, Array]:
    """Board-plane coordinates (x, y) in mm hit by every pixel's ray, and a mask of rays that hit it in front.

    A pixel's ray is ``s·(u, v, 1)`` in normalized undistorted coordinates; it meets the board
    plane ``n·(p − t) = 0`` (n the board normal, t its origin, camera frame) at
    ``s = n·t / n·(u, v, 1)``, and the board coordinates are ``R[:, :2]ᵀ (s·(u, v, 1) − t)``.

    Parameters
    ----------
    camera : PinholeCamera
        Intrinsics and distortion; one ray per pixel (:func:`pixel_rays`).
    T_target2cam : array_like, shape (4, 4)
        Board → camera pose (mm).
    roi : (slice, slice), optional
        Rows and columns of the image to compute (default: every pixel).

    Returns
    -------
    x, y : ndarray, shape (h, w)
        Board-frame coordinates of each ray's hit point, mm (0 where the ray misses).
    hit : ndarray of bool, shape (h, w)
        True where the ray meets the board's plane in front of the camera.
    """
    T = check_transform(T_target2cam, "T_target2cam")
    R, t = T[:3, :3], T[:3, 3]
    rays = pixel_rays(camera)
    if roi is not None:
        rays = rays[roi]
    u, v = rays[..., 0], rays[..., 1]
    n = R[:, 2]
    denom = n[0] * u + n[1] * v + n[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (n @ t) / denom
    hit = np.isfinite(s) & (s > 0)
    s = np.where(hit, s, 0.0)
    ex, ey = R[:, 0], R[:, 1]
    x = s * (ex[0] * u + ex[1] * v + ex[2]) - ex @ t
    y = s * (ey[0] * u + ey[1] * v + ey[2]) - ey @ t
    return x, y, hit


def render_board(
    camera: PinholeCamera,
    board: Checkerboard,
    T_target2cam: ArrayLike,
    *,
    blur_px: float = 0.0,
    noise_sigma: float = 0.0,
    rng: np.random.Generator | None = None,
    require_full_view: bool = True,
) -> np.ndarray:
    """Render the board as an 8-bit grayscale image, shape (height, width).

    Parameters
    ----------
    camera : PinholeCamera
        The camera (intrinsics in px, distortion); the image is ``camera.height × camera.width``.
    board : Checkerboard
        The board (squares in mm, margins, inner-corner count).
    T_target2cam : array_like, shape (4, 4)
        Board → camera pose (the paper's extrinsic matrix W), mm.
    blur_px : float
        Standard deviation of a Gaussian defocus blur, pixels (0: none).
    noise_sigma : float
        Standard deviation of additive sensor noise, gray levels; needs `rng`.
    rng : numpy.random.Generator
        Required when ``noise_sigma > 0``.
    require_full_view : bool
        Raise :class:`BoardOutOfViewError` if an inner corner leaves the image.

    Returns
    -------
    image : ndarray of uint8, shape (height, width)
        Gray levels 0–255, antialiased by the area of each pixel on the board's squares.
    """
    if require_full_view:
        project_points(camera, T_target2cam, board.corners)
    if noise_sigma > 0 and rng is None:
        raise ValueError("`rng`: expected a numpy Generator when noise_sigma > 0, got None")
    img = np.full((camera.height, camera.width), BACKGROUND)
    roi = _board_roi(camera, board, T_target2cam)
    if roi is not None:
        img[roi] = _render_region(camera, board, T_target2cam, roi)
    if blur_px > 0:
        img = gaussian_filter(img, blur_px, mode="nearest")
    if noise_sigma > 0:
        img = img + noise_sigma * rng.standard_normal(img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


def _board_roi(camera: PinholeCamera, board: Checkerboard, T_target2cam: ArrayLike, pad_px: int = 8) -> tuple[slice, slice] | None:
    """Pixel window holding the board's image (outer edge and margin), padded; None if it is not in view.

    Only this window is computed: outside it every pixel is background.  The padding covers
    the curvature of the board's edges under the lens distortion (< 1 %, a few pixels).
    """
    x0, x1, y0, y1 = board.checker_extent
    m = board.margin_mm
    xs, ys = np.linspace(x0 - m, x1 + m, 9), np.linspace(y0 - m, y1 + m, 9)
    edge = np.array([(x, y, 0.0) for x in xs for y in (ys[0], ys[-1])] + [(x, y, 0.0) for y in ys for x in (xs[0], xs[-1])])
    try:
        uv = project_points(camera, T_target2cam, edge, check_view=False)
    except BoardOutOfViewError:
        return (slice(0, camera.height), slice(0, camera.width))  # part of the board behind the camera: do it all
    c0 = int(np.clip(np.floor(uv[:, 0].min()) - pad_px, 0, camera.width))
    c1 = int(np.clip(np.ceil(uv[:, 0].max()) + pad_px + 1, 0, camera.width))
    r0 = int(np.clip(np.floor(uv[:, 1].min()) - pad_px, 0, camera.height))
    r1 = int(np.clip(np.ceil(uv[:, 1].max()) + pad_px + 1, 0, camera.height))
    if c1 <= c0 or r1 <= r0:
        return None
    return (slice(r0, r1), slice(c0, c1))


def _render_region(camera: PinholeCamera, board: Checkerboard, T_target2cam: ArrayLike, roi: tuple[slice, slice]) -> Array:
    """Box-filtered board reflectance (gray levels, float) over the pixel window `roi`."""
    x, y, hit = board_coordinates(camera, T_target2cam, roi)
    # footprint of a pixel on the board, per board axis (half-widths)
    wx = 0.5 * (np.abs(np.gradient(x, axis=1)) + np.abs(np.gradient(x, axis=0)))
    wy = 0.5 * (np.abs(np.gradient(y, axis=1)) + np.abs(np.gradient(y, axis=0)))
    x0, x1, y0, y1 = board.checker_extent
    m = board.margin_mm
    # reflectance inside the squares: (W + B)/2 + (B − W)/2 · f(x)·f(y), f = ±1 (+1: black); white margin outside
    checker = _box_square_wave(x, wx, board.square_mm, x0, x1) * _box_square_wave(y, wy, board.square_mm, y0, y1)
    in_checker = _box_inside(x, wx, x0, x1) * _box_inside(y, wy, y0, y1)
    in_board = _box_inside(x, wx, x0 - m, x1 + m) * _box_inside(y, wy, y0 - m, y1 + m)
    img = BACKGROUND + in_board * (WHITE - BACKGROUND) + 0.5 * (BLACK - WHITE) * (in_checker + checker)
    return np.where(hit, img, BACKGROUND)


__all__ = ["render_board", "board_coordinates", "BoardOutOfViewError", "BLACK", "WHITE", "BACKGROUND"]
