"""Emulating another machine: every point a detector returns moved by a tiny, seeded amount (pure numpy).

With ``HANDEYE_EMULATE_CORNER_JITTER_PX=1e-5`` in the environment, every point array a detector returns
(:func:`handeye.vision.opencv.detect_corners`, and :func:`handeye.vision.opencv.detect_target` for chessboards,
ChArUco boards and circle grids) is moved by that many pixels in a seeded random direction per point
(``HANDEYE_EMULATE_CORNER_JITTER_SEED``, 0 by default) — the size of the differences between two CPUs'
renderings and sub-pixel refinements.  Off by default; docs/reproducibility.md says what it is for.  This module
owns the two variables, their reading and the jitter; the detectors call :func:`jittered_as_env_asks`.
"""

from __future__ import annotations

import os
import zlib

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array, check_array

#: Environment variable: move every point a detector returns by this many pixels (a random direction per point),
#: to emulate another CPU, whose last-bit differences in rendering and sub-pixel refinement move corners by
#: ~1e-5 px.  Unset, empty or 0: off (the default).  Read at every detection, never at import.
JITTER_ENV = "HANDEYE_EMULATE_CORNER_JITTER_PX"
#: Environment variable: the seed of that jitter (an integer, 0 by default).
JITTER_SEED_ENV = "HANDEYE_EMULATE_CORNER_JITTER_SEED"


def jitter_from_env() -> tuple[float, int]:
    """``(amplitude_px, seed)`` of the emulated corner jitter, read from the environment now.

    Returns
    -------
    amplitude_px : float
        :data:`JITTER_ENV`, pixels; 0.0 when it is unset or empty (no jitter).
    seed : int
        :data:`JITTER_SEED_ENV`; 0 when it is unset or empty.

    Raises
    ------
    ValueError
        If either variable is not a number (naming the variable and what it holds).
    """
    raw, raw_seed = os.environ.get(JITTER_ENV, "").strip(), os.environ.get(JITTER_SEED_ENV, "").strip()
    try:
        amplitude = float(raw) if raw else 0.0
    except ValueError:
        raise ValueError(f"`{JITTER_ENV}`: expected a number of pixels (e.g. 1e-5), got {raw!r}") from None
    if not np.isfinite(amplitude) or amplitude < 0:
        raise ValueError(f"`{JITTER_ENV}`: expected a finite number of pixels ≥ 0, got {raw!r}")
    try:
        seed = int(raw_seed) if raw_seed else 0
    except ValueError:
        raise ValueError(f"`{JITTER_SEED_ENV}`: expected an integer seed, got {raw_seed!r}") from None
    return amplitude, seed


def jittered_points(points: ArrayLike, *, amplitude_px: float, rng: np.random.Generator) -> Array:
    """`points` each moved by exactly `amplitude_px` pixels in a random direction (uniform on the circle).

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Image points, pixels.
    amplitude_px : float
        How far each point moves, pixels.
    rng : numpy.random.Generator
        Draws the n directions.

    Returns
    -------
    ndarray, shape (n, 2)
    """
    uv = check_array(points, "points", (None, 2))
    angle = rng.uniform(0.0, 2.0 * np.pi, size=len(uv))
    return uv + amplitude_px * np.column_stack([np.cos(angle), np.sin(angle)])


def jittered_as_env_asks(points: Array, image: np.ndarray) -> Array:
    """`points` jittered as :data:`JITTER_ENV` asks (unchanged when it is off).

    The generator is seeded with :data:`JITTER_SEED_ENV` and the image's bytes, so the same image gets the same
    jitter whatever the order of the calls (parallel workers, caches).

    Parameters
    ----------
    points : array, shape (n, 2)
        What a detector found in `image`, pixels.
    image : ndarray
        The image they were found in (its bytes seed the jitter).

    Returns
    -------
    ndarray, shape (n, 2)
        `points` itself when the jitter is off, else a jittered copy.
    """
    amplitude, seed = jitter_from_env()
    if amplitude == 0.0:
        return points
    rng = np.random.default_rng([seed, zlib.crc32(np.ascontiguousarray(image).tobytes()), len(points)])
    return jittered_points(points, amplitude_px=amplitude, rng=rng)

