"""Small computations the course notebooks' exercises and tables need (no algorithm of the method here).

* :func:`random_sign_flip` plants one sign error in a rotation block (the kind of erratum the paper's
  W1 and W2 carry), and :func:`sign_error_entry` finds it again from orthonormality alone — the
  library's answer an exercise checks a student's against.
* :func:`group_by_message` turns a per-solver column of long error messages into one line per
  message, so a table need not repeat a 150-character sentence in every row.

>>> import numpy as np
>>> from handeye.output.teaching import random_sign_flip, sign_error_entry
>>> c, s = np.cos(0.5), np.sin(0.5)
>>> R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
>>> bad = random_sign_flip(R, rng=np.random.default_rng(0))
>>> [tuple(int(k) for k in ij) for ij in np.argwhere(bad != R)], sign_error_entry(bad)
([(2, 2)], (2, 2))
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.validation import Array, check_array, orthonormality_error

#: Entries smaller than this (in absolute value) are not flipped: a sign error in a near-zero entry
#: is below the rounding of printed rotation matrices and could not be found.
MIN_FLIP = 0.05


def _rotation_block(M: ArrayLike, name: str) -> Array:
    M = np.asarray(M, dtype=float)
    if M.shape == (4, 4):
        M = M[:3, :3]
    return check_array(M, name, (3, 3))


def random_sign_flip(M: ArrayLike, *, rng: np.random.Generator) -> Array:
    """A copy of `M` with the sign of one randomly chosen entry of its rotation block flipped.

    Parameters
    ----------
    M : array_like, shape (3, 3) or (4, 4)
        A rotation matrix, or a transform whose upper-left block is one (e.g. an extrinsic
        matrix ``T_target2cam``).
    rng : numpy.random.Generator
        Chooses the entry, among those with ``|entry| >= MIN_FLIP``.

    Returns
    -------
    ndarray, same shape as `M`
        The perturbed copy (the translation column, if any, unchanged).

    Raises
    ------
    ValueError
        If `M` is neither (3, 3) nor (4, 4), or no entry is large enough to flip.
    """
    out = np.array(M, dtype=float)
    block = _rotation_block(out, "M")
    candidates = np.argwhere(np.abs(block) >= MIN_FLIP)
    if len(candidates) == 0:
        raise ValueError(f"`M`: expected a rotation block with an entry of magnitude >= {MIN_FLIP}, got max {np.abs(block).max():.3g}")
    i, j = candidates[rng.integers(len(candidates))]
    out[i, j] = -out[i, j]
    return out


def sign_error_entry(M: ArrayLike) -> tuple[int, int]:
    """The entry of `M`'s rotation block whose sign flip makes it closest to orthonormal.

    Every one of the nine single sign flips is tried and the one with the smallest
    ``orthonormality_error`` (max |MᵀM − I|) plus |det − 1| wins (the determinant term decides
    a flip of a ±1 entry, which leaves the columns orthonormal but makes det = −1). Call it only on
    a matrix known to carry one sign error: an exact rotation still returns its best flip.

    Parameters
    ----------
    M : array_like, shape (3, 3) or (4, 4)

    Returns
    -------
    tuple of int
        ``(row, column)`` of the entry, 0-based.
    """
    block = _rotation_block(M, "M")
    errors = np.full((3, 3), np.inf)
    for i in range(3):
        for j in range(3):
            flipped = block.copy()
            flipped[i, j] = -flipped[i, j]
            errors[i, j] = orthonormality_error(flipped) + abs(np.linalg.det(flipped) - 1.0)
    i, j = np.unravel_index(int(np.argmin(errors)), errors.shape)
    return int(i), int(j)


def group_by_message(rows: Iterable[Mapping[str, Any]], *, key: str, name: str) -> list[tuple[str, list[str]]]:
    """Rows that carry a message under `key`, grouped by that message: ``[(message, [names]), …]``.

    Parameters
    ----------
    rows : iterable of mapping
        For example the rows of :func:`handeye.experiments.compare.raw_solver_outcomes`.
    key : str
        The column holding the message (rows where it is missing, None, NaN or empty are skipped).
    name : str
        The column naming each row (e.g. ``"solver"``).

    Returns
    -------
    list of (str, list of str)
        In order of first appearance.

    Raises
    ------
    ValueError
        If a row lacks the `name` column.
    """
    groups: dict[str, list[str]] = {}
    for row in rows:
        if name not in row:
            raise ValueError(f"`rows`: expected every row to have a {name!r} column, got the columns {sorted(row)}")
        message = row.get(key)
        if message is None or (isinstance(message, float) and np.isnan(message)) or message == "":
            continue
        groups.setdefault(str(message), []).append(str(row[name]))
    return list(groups.items())
