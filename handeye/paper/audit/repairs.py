"""Single-entry repairs: the one printed entry whose change turns a non-rotation back into a rotation.

:func:`entry_findings` (garbled view entries, then single-entry repairs) and
:func:`corrections` are cached per paper object, below :mod:`handeye.paper.reproduce`, so the
scene, the figures and the study use the audit's reading of the inputs without running the report.
"""

from __future__ import annotations

import numpy as np

from ...core.validation import Array, orthonormality_error
from ..data import Paper, rounding_orthonormality_bound
from .findings import Finding, cached_per_paper, round_like_printed
from .text import classify_discrepancy, garbled_view_entries

#: Quantities whose 3 × 3 block should be a rotation (W: extrinsics; eR, A: exact).  R is
#: audited through its "orthogonalization" claim, B through b ⟂ b', and X, AX, XB (which
#: inherit R's non-orthonormality) through :func:`handeye.paper.audit.table1_consistency`.
ROTATION_BLOCKS = ("W1", "W2", "W3", "eR", "A")

#: Values tried for one entry of a rotation block: [−1.2, 1.2] in steps of the printed 0.001.
ENTRY_GRID = np.round(np.arange(-1.2, 1.2005, 0.001), 3)


def _with_entry_on_grid(M: Array, i: int, j: int, grid: Array) -> Array:
    """Copies of `M`, one per value of entry (i, j) on `grid`, shape (len(grid), 3, 3)."""
    Ms = np.repeat(M[None], grid.size, axis=0)
    Ms[:, i, j] = grid
    return Ms


def _orthonormality_errors(Ms: Array) -> Array:
    """max |MᵀM − I| of each matrix of a stack, vectorised."""
    gram = np.einsum("nki,nkj->nij", Ms, Ms) - np.eye(3)
    return np.abs(gram).reshape(len(Ms), -1).max(axis=1)


def _best_single_entry(M: Array, bound: float) -> tuple[int, int, float, float, tuple[float, float], float] | None:
    """The entry (i, j) and value v that best restore `M` within `bound`, or None if none does.

    Returns ``(i, j, v, error_after, (lowest, highest) value that restores, det_after)``; a sign
    flip is preferred whenever −printed is among the restoring values.
    """
    best = None
    for i in range(3):
        for j in range(3):
            Ms = _with_entry_on_grid(M, i, j, ENTRY_GRID)
            errs = _orthonormality_errors(Ms)
            dets = np.linalg.det(Ms)
            ok_mask = (errs <= bound) & (np.abs(dets - 1) <= bound)
            if not ok_mask.any():
                continue
            ok = ENTRY_GRID[ok_mask]
            flipped = -round(float(M[i, j]), 3)
            k_best = int(np.argmin(np.where(ok_mask, errs, np.inf)))
            v = flipped if np.any(np.abs(ok - flipped) < 1e-9) else float(ENTRY_GRID[k_best])
            k = int(np.argmin(np.abs(ENTRY_GRID - v)))
            if best is None or errs[k] < best[3]:
                best = (i, j, v, float(errs[k]), (float(ok.min()), float(ok.max())), float(dets[k]))
    return best


def single_entry_corrections(paper: Paper, *, corrected: dict[str, Array] | None = None) -> list[Finding]:
    """For each printed rotation block that rounding cannot explain, the one entry whose change restores it.

    A rotation printed with 3 decimals can miss orthonormality by at most
    :func:`handeye.paper.rounding_orthonormality_bound` (1.7e-3) and its determinant 1 by about as
    much.  Above that, each of the 9 entries is varied over :data:`ENTRY_GRID`; an entry whose
    change brings both back under the bound is reported (a sign if −printed is among the values
    that do).  A block no single entry repairs, and an orthonormal reflection (det = −1, a whole
    row or column of signs flipped), are reported as such.

    Numbers: `measured` is max |MᵀM − I| as printed, `expected` 0, `tolerance` the rounding
    bound; ``numbers`` holds ``det`` and, for a repair, ``restoring_range``, ``error_after``
    and ``det_after``.

    Parameters
    ----------
    paper : Paper
        The printed numbers.
    corrected : dict of str to ndarray, optional
        Values already corrected (garbled digits), used instead of the printed ones.

    Returns
    -------
    list of Finding
        One per rotation block beyond the rounding bound: a ``sign`` or ``digits`` repair of one entry, or
        ``arithmetic`` when no single entry explains it.
    """
    findings = []
    for name in ROTATION_BLOCKS:
        q = paper[name]
        M = (corrected or {}).get(name, q.value)[:3, :3]
        h = float(q.half_unit[:3, :3].max())
        bound = rounding_orthonormality_bound(h) if h > 0 else 1e-12
        err, det = orthonormality_error(M), float(np.linalg.det(M))
        if err <= bound and abs(det - 1) <= bound:
            continue
        common = dict(where=name, check="single_entry_corrections", measured=err, expected=0.0, tolerance=bound)
        if err <= bound:
            findings.append(Finding(
                index=None, printed=np.round(M, 3).tolist(), implied=np.round(-M, 3).tolist(), kind="sign", **common,
                numbers={"det": det},
                evidence=f"the columns are orthonormal (max |MᵀM − I| = {err:.4f}) but det = {det:.4f}: a reflection",
                verdict=f"the rotation block of {name} is a reflection: the signs of a whole row or column are flipped"))
            continue
        best = _best_single_entry(M, bound)
        if best is None:
            findings.append(Finding(
                index=None, printed=np.round(M, 3).tolist(), implied=None, kind="arithmetic", **common,
                numbers={"det": det},
                evidence=(f"max |MᵀM − I| = {err:.4f}, det = {det:.4f}; the rounding bound is {bound:.4f}, and no change of a "
                          "single entry brings both back within it"),
                verdict=f"the rotation block of {name} is not a rotation and no single-entry correction explains it"))
            continue
        i, j, v, err_after, span, det_after = best
        text = q.entry_text((i, j))
        kind = classify_discrepancy(text, float(v), 3)
        findings.append(Finding(
            index=[i, j], printed=float(M[i, j]), implied=round_like_printed(v), kind=kind, **common,
            numbers={"det": det, "restoring_range": list(span), "error_after": err_after, "det_after": det_after},
            evidence=(f"as printed max |MᵀM − I| = {err:.4f} (det {det:.4f}), above the 3-decimal rounding bound "
                      f"{bound:.4f}; any value of entry [{i}, {j}] in [{span[0]:.3f}, {span[1]:.3f}] restores it; with "
                      f"{v:.3f} it is {err_after:.4f} (det {det_after:.4f}); no other single entry does as well"),
            verdict=f"a {'sign' if kind == 'sign' else 'digit'} error in {name}[{i}, {j}]: printed {text}, implied {v:.3f}",
        ))
    return findings


def corrected_values(paper: Paper, findings: list[Finding]) -> dict[str, Array]:
    """Printed values with every single-entry ``sign`` or ``digits`` finding applied.

    Returns only the quantities that change, each a corrected copy of the printed value.
    Findings about whole quantities, or of other kinds, are evidence, not corrections.

    Parameters
    ----------
    paper : Paper
        The printed numbers.
    findings : list of Finding
        Findings of the audit; those with an entry index and an implied value are applied.

    Returns
    -------
    dict of str to ndarray
        Paper symbol → corrected copy (the printed shape, mm where the quantity has a unit).
    """
    out: dict[str, Array] = {}
    for f in findings:
        if f.index is None or f.kind not in ("sign", "digits") or not isinstance(f.implied, (int, float)):
            continue
        v = out.setdefault(f.where, paper.value(f.where))
        v[tuple(f.index)] = f.implied
    return out


@cached_per_paper
def entry_findings(paper: Paper) -> list[Finding]:
    """The audit's findings about single printed entries (garbled digits, then single-entry repairs).

    Cached per paper object (the repairs search a 9 × 2401 grid), so the scene, the figures and the
    study can use the corrections without running the report.

    Parameters
    ----------
    paper : Paper
        The printed numbers (the findings are cached per paper object).

    Returns
    -------
    list of Finding
        :func:`~handeye.paper.audit.text.garbled_view_entries`, then :func:`single_entry_corrections`.
    """
    found = garbled_view_entries(paper)
    return found + single_entry_corrections(paper, corrected=corrected_values(paper, found))


def corrections(paper: Paper) -> dict[str, Array]:
    """The printed inputs the audit corrects (paper symbol → corrected value): see :func:`entry_findings`.

    Parameters
    ----------
    paper : Paper
        The printed numbers: the inputs W1–W3, eR and the vectors that confirm a garbled entry.

    Returns
    -------
    dict of str to ndarray
        E.g. ``W1`` and ``W2`` (4, 4), each with one entry corrected; symbols not listed are taken as printed.
    """
    return corrected_values(paper, entry_findings(paper))


def confirming_entries(findings: list[Finding]) -> set[tuple[str, int]]:
    """(quantity, entry) pairs of printed vectors that confirmed the reading of a garbled entry.

    Parameters
    ----------
    findings : list of Finding
        The audit's findings (their ``confirmed_by`` lists).

    Returns
    -------
    set of (str, int)
        Paper symbol and flat entry index of each confirming entry.
    """
    return {(src, i) for f in findings for src, i in (f.confirmed_by or [])}
