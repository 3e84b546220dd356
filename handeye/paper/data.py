"""The paper's printed numbers, read from ``paper_data/paper.toml`` (the only module that reads it).

Paper symbols ↔ frames (see :mod:`handeye.method` for the full table): W1–W3 are
``T_target2cam`` at positions A, B, C; a, a2 (the paper's a') are ``u_gripper``,
``u2_gripper``; eR, eT of eq. 20–21 are ``T_base2gripper``; bP is ``p_base``; R, T, X are
``R_gripper2cam``, ``t_gripper2cam``, ``T_gripper2cam``; Table 1's AX, XB are the two sides of
``A·X = X·B`` with A the camera motion and B the gripper motion.
"""

from __future__ import annotations

import functools
import importlib.resources
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..core.validation import Array

#: Paper symbols in reading order, as used in reports (a2 is the paper's a').
SYMBOLS = ("W1", "W2", "W3", "a", "a2", "A", "B", "R", "eR", "eT", "bP", "eP", "T", "X",
           "AX1", "XB1", "err1", "AX2", "XB2", "err2")


#: The paper's two moves of the arm (mm), along a and then a′ (the simulations' and the simulated data
#: sets' default).  Not printed: the lengths of the board origin's shifts between the printed views,
#: |t(W2) − t(W1)| = 37.3 mm and |t(W3) − t(W2)| = 54.5 mm (W1's garbled z entry repaired), to the
#: mm; the method uses only their directions (tests/paper/test_data.py recomputes them).
PAPER_MOVES_MM = (37.0, 55.0)


def _decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


@dataclass(frozen=True)
class PrintedQuantity:
    """One printed quantity: its text exactly as printed, and that text parsed.

    Attributes
    ----------
    name : str
        Paper symbol (``"a2"`` for a').
    source, section, role, frame : str
        Equation/table, section heading, ``"input" | "result" | "check"``, frame reading.
    text : tuple of str
        The printed rows (matrices) or entries (vectors).
    value : ndarray, shape (3,), (3, 3) or (4, 4)
        The text parsed as numbers, uncorrected.
    half_unit : ndarray, same shape as `value`
        Rounding half-unit of each entry (0 where exact by construction).
    """

    name: str
    source: str
    section: str
    role: str
    frame: str
    text: tuple[str, ...]
    value: Array
    half_unit: Array
    note: str = ""

    @property
    def is_matrix(self) -> bool:
        return self.value.ndim == 2

    def entry_text(self, index: tuple[int, ...]) -> str:
        """The printed text of one entry, e.g. ``entry_text((2, 3)) == "12540218"`` for W1."""
        if self.is_matrix:
            return self.text[index[0]].split()[index[1]]
        return self.text[index[0]]


@dataclass(frozen=True)
class Paper:
    """All printed quantities, the hardware and the claims of the text."""

    quantities: dict[str, PrintedQuantity]
    hardware: dict[str, Any]
    claims: tuple[dict[str, Any], ...]
    meta: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> PrintedQuantity:
        if name not in self.quantities:
            raise KeyError(f"no printed quantity {name!r}; expected one of {sorted(self.quantities)}")
        return self.quantities[name]

    def value(self, name: str) -> Array:
        """Parsed printed value of `name` (a copy)."""
        return self[name].value.copy()

    def half_unit(self, name: str) -> Array:
        """Rounding half-unit of each entry of `name`."""
        return self[name].half_unit.copy()


def _parse(name: str, spec: dict[str, Any]) -> PrintedQuantity:
    if "rows" in spec:
        text = tuple(spec["rows"])
        cells = [row.split() for row in text]
        if len({len(c) for c in cells}) != 1:
            raise ValueError(f"paper_data: {name}: expected rows of equal length, got {[len(c) for c in cells]}")
        value = np.array([[float(x) for x in row] for row in cells])
        decimals = np.array([[_decimals(x) for x in row] for row in cells])
    elif "entries" in spec:
        text = tuple(spec["entries"])
        value = np.array([float(x) for x in text])
        decimals = np.array([_decimals(x) for x in text])
    else:
        raise ValueError(f"paper_data: {name}: expected `rows` or `entries`")
    d = int(spec.get("decimals", decimals.max()))
    half = np.full(value.shape, 0.5 * 10.0 ** (-d))
    if spec.get("exact", False):
        half[:] = 0.0
    if value.shape == (4, 4):
        half[3] = 0.0  # the homogeneous row [0 0 0 1] (or [0 0 0 0] for err) is exact
    return PrintedQuantity(
        name=name,
        source=spec["source"],
        section=spec.get("section", ""),
        role=spec["role"],
        frame=spec.get("frame", ""),
        text=text,
        value=value,
        half_unit=half,
        note=spec.get("text_as_printed", ""),
    )


def default_paper_path() -> Path:
    """Location of ``paper.toml``: shipped in the package as ``handeye.paper_data``.

    Returns
    -------
    Path
        The file's path in this installation (editable or wheel).
    """
    return Path(str(importlib.resources.files("handeye.paper_data") / "paper.toml"))


def paper_from_dict(raw: dict[str, Any]) -> Paper:
    """Build a :class:`Paper` from the parsed TOML structure (``quantities``, ``hardware``, ``claims``).

    Lets an engineer audit their own readings, or a test build a variant of the paper.

    Parameters
    ----------
    raw : dict
        The TOML file as nested dicts (:func:`raw_paper_data`): each quantity's printed rows as text, its
        source equation, role and rounding.

    Returns
    -------
    Paper
        The printed numbers, parsed but never corrected.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    if "quantities" not in raw:
        raise ValueError("paper data: expected a [quantities] table, got keys " + repr(sorted(raw)))
    quantities = {name: _parse(name, spec) for name, spec in raw["quantities"].items()}
    missing = [s for s in SYMBOLS if s not in quantities]
    if missing:
        raise ValueError(f"paper data: expected every symbol of {SYMBOLS}, missing {missing}")
    return Paper(quantities=quantities, hardware=raw.get("hardware", {}), claims=tuple(raw.get("claims", ())), meta=raw.get("meta", {}))


def raw_paper_data(path: str | Path | None = None) -> dict[str, Any]:
    """The TOML file as nested dicts (a fresh copy each call).

    Parameters
    ----------
    path : str or Path, optional
        Another file of the same form (default :func:`default_paper_path`).

    Returns
    -------
    dict
        ``quantities``, ``hardware`` and ``claims`` tables, values as printed (text).
    """
    with open(Path(path) if path is not None else default_paper_path(), "rb") as fh:
        return tomllib.load(fh)


@functools.cache
def _load(path: str) -> Paper:
    return paper_from_dict(raw_paper_data(path))


def load_paper(path: str | Path | None = None) -> Paper:
    """Read the paper's printed numbers (cached; nothing is read at import time).

    Parameters
    ----------
    path : str or Path, optional
        Another TOML file of the same form, e.g. an engineer's own readings.

    Returns
    -------
    Paper
        Every printed quantity (matrices in mm, as printed), the hardware and the claims.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    return _load(str(Path(path) if path is not None else default_paper_path()))


def rounding_orthonormality_bound(half_unit: float) -> float:
    """Largest ``max |MᵀM − I|`` that rounding alone can cause in a rotation printed to ±`half_unit`.

    Each entry of ``MᵀM`` is a dot product of two columns: a change of at most h in each of
    the 6 entries changes it by at most ``h·(Σ|u_k| + Σ|v_k|) + 3h² ≤ 2√3·h + 3h²``.
    For 3 printed decimals (h = 5e-4) that is 1.73e-3.

    Parameters
    ----------
    half_unit : float
        Half the last printed digit's unit, h (5e-4 for 3 decimals), dimensionless.

    Returns
    -------
    bound : float
        ``2√3·h + 3h²``, dimensionless.
    """
    return 2.0 * np.sqrt(3.0) * half_unit + 3.0 * half_unit**2
