"""What the audit reports: a :class:`Finding` with its evidence in words *and* in numbers.

Also the allowances every check shares: which printed quantities are the views, and the
measurement margin added to the propagated rounding before a physical law is called broken.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import wraps
from typing import Any, TypeVar

import numpy as np

from ..data import Paper

#: Views of one board taken during pure translations (the paper's W1–W3, ``Ts_target2cam`` at
#: positions A, B, C): their rotation blocks should agree and their translation columns differ
#: by a move of the arm (tens of mm).
VIEWS = ("W1", "W2", "W3")

#: Measurement allowance (rad) added to the propagated rounding before an angle that should be
#: zero (camera rotation during a pure translation) or 90° (between b and b') is called
#: inconsistent: checkerboard extrinsics at 1.25 m give orientations to a few tenths of a degree
#: and shift directions over 37–55 mm moves to about half a degree (REFERENCE.md), so 1° is a
#: generous margin, stated rather than derived.
MEASUREMENT_MARGIN = np.radians(1.0)

#: Decimals kept for the numeric evidence in :meth:`Finding.to_dict` (as the report's rows).
JSON_DECIMALS = 6


@dataclass(frozen=True)
class Finding:
    """One erratum or inconsistency.

    Attributes
    ----------
    where : str
        Paper symbol of the quantity (``"W1"``, ``"err2"``), as in :data:`handeye.paper.SYMBOLS`.
    index : list of int or None
        0-based ``[row, column]`` (or ``[entry]``), None for a finding about a whole quantity.
    printed, implied : float, list, str or None
        What the paper prints and what the check implies instead.
    kind : str
        ``"sign" | "digits" | "label" | "arithmetic" | "physics" | "units"``.
    evidence : str
        The computation that supports the finding, with its numbers.
    verdict : str
        One sentence: what is wrong and what follows for the reproduction.
    check : str
        Name of the check that produced it.
    confirmed_by : list of [str, int] or None
        Printed ``[quantity, entry]`` pairs that show the implied reading verbatim.
    measured, expected : float or None
        The number the check measured and the value the method's assumptions require
        (e.g. the camera's rotation during a pure translation, 0°), in `unit`.
    tolerance : float or None
        Largest ``|measured − expected|`` that rounding (and, for physics, the measurement
        margin) explains, in `unit`; the finding exists because it is exceeded.
    unit : str
        ``"deg"``, ``"mm"`` or ``""`` (dimensionless) for `measured`, `expected`, `tolerance`.
    numbers : dict
        The other numbers the evidence quotes, by name (angles in degrees, lengths in mm).
    """

    where: str
    index: list[int] | None
    printed: Any
    implied: Any
    kind: str
    evidence: str
    verdict: str
    check: str
    confirmed_by: list[list[Any]] | None = None
    measured: float | None = None
    expected: float | None = None
    tolerance: float | None = None
    unit: str = ""
    numbers: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        for key in ("measured", "expected", "tolerance"):
            if out[key] is not None:
                out[key] = _rounded(out[key])
        out["numbers"] = {k: _rounded(v) for k, v in self.numbers.items()}
        return out


def _rounded(x: Any) -> Any:
    """Floats (or nested lists of them) rounded to :data:`JSON_DECIMALS`, ``-0.0`` made ``0.0``."""
    if isinstance(x, (list, tuple)):
        return [_rounded(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return round(float(x), JSON_DECIMALS) + 0.0
    return x


def round_like_printed(x: float, decimals: int = 3) -> float:
    """`x` rounded to `decimals` as a plain float (``-0.0`` made ``0.0``): an implied printed value.

    Parameters
    ----------
    x : float
        The recomputed value.
    decimals : int
        Decimals the paper prints.

    Returns
    -------
    float
    """
    return float(np.round(x, decimals)) + 0.0


F = TypeVar("F", bound=Callable[..., Any])


def cached_per_paper(fn: F) -> F:
    """Cache ``fn(paper)`` per paper object (papers hold dicts, so they are keyed by identity).

    The cache keeps the paper alive, so an id is never reused for another paper.  Callers get
    a shallow copy of a cached list or dict, so appending to it does not change the cache.

    Parameters
    ----------
    fn : callable
        A function of one argument, a :class:`~handeye.paper.data.Paper`.

    Returns
    -------
    callable
        `fn` with the cache, same signature.
    """
    cache: dict[int, tuple[Paper, Any]] = {}

    @wraps(fn)
    def wrapper(paper: Paper) -> Any:
        hit = cache.get(id(paper))
        if hit is None or hit[0] is not paper:
            hit = cache[id(paper)] = (paper, fn(paper))
        return type(hit[1])(hit[1])

    wrapper.cache_clear = cache.clear  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]
