"""``python -m handeye reproduce``: every printed number next to its recomputation, then the errata.

The report ends with the readings of a, a′ (:mod:`handeye.paper.readings`): the recomputation uses the
paper's own reading (a fixed point's shift in the gripper frame), and the report says which other
readings the paper's data also allow, so that the ambiguity of R, T and X travels with them.

Tolerances come from the printed precision: a recomputed entry agrees with a printed one if
they differ by at most the printed entry's rounding half-unit plus the first-order effect of
rounding every input to its printed precision (:func:`first_order_bound`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import audit, readings as readings_of_a
from .method import ROTATION_METHODS, basis_from_directions
from .data import SYMBOLS, Paper, load_paper
from .procedure import INPUTS, input_values, paper_procedure
from .propagation import first_order_bound
from ..core.console import fit_width
from ..core.validation import Array


@dataclass
class QuantityReport:
    """One row of the report (its JSON shape: docs/json.md; schema: handeye/output/schemas/reproduce.schema.json)."""

    name: str
    source: str
    printed: Array
    recomputed: Array | None
    tolerance: Array | None
    verdict: str
    note: str = ""
    variants: dict[str, Array] = field(default_factory=dict)

    @property
    def max_abs_diff(self) -> float | None:
        if self.recomputed is None:
            return None
        return float(np.abs(self.printed - self.recomputed).max())

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "source": self.source,
            "printed": self.printed.tolist(),
            "recomputed": None if self.recomputed is None else np.round(self.recomputed, 6).tolist(),
            "max_abs_diff": None if self.max_abs_diff is None else round(self.max_abs_diff, 6),
            "tolerance": None if self.tolerance is None else round(float(self.tolerance.max()), 6),
            "verdict": self.verdict, "note": self.note,
            "variants": {k: np.round(v, 6).tolist() for k, v in self.variants.items()},
        }


@dataclass
class Report:
    """The reproduction: one row per printed quantity, the errata, the audit's corrections, and the readings of a.

    Attributes
    ----------
    readings : list of ReadingResult
        Every reading of a, a′ with R, T, X and its constraint checks
        (:func:`handeye.paper.readings.evaluate_readings`); the rows above use the paper's own.
    """

    quantities: list[QuantityReport]
    errata: list[audit.Finding]
    corrections: dict[str, Array]
    readings: list[readings_of_a.ReadingResult] = field(default_factory=list)

    def quantity(self, name: str) -> QuantityReport:
        return next(q for q in self.quantities if q.name == name)

    def readings_dict(self) -> dict[str, Any]:
        """The readings of a as JSON: each reading, the survivors with and without Table 1, the verdict."""
        return {"results": [r.to_dict() for r in self.readings],
                "survive_geometry": readings_of_a.surviving_readings(self.readings, with_table1=False),
                "survive": readings_of_a.surviving_readings(self.readings),
                "used_by_recomputation": readings_of_a.READINGS[0].name,
                "verdict": readings_of_a.reading_verdict(self.readings) if self.readings else ""}

    def to_dict(self) -> dict[str, Any]:
        return {"quantities": [q.to_dict() for q in self.quantities], "errata": [f.to_dict() for f in self.errata],
                "readings": self.readings_dict()}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, ensure_ascii=False)


def _verdict(printed: Array, recomputed: Array, tol: Array) -> str:
    return "reproduced" if np.all(np.abs(printed - recomputed) <= tol + 1e-9) else "differs"


#: Quantities the paper's procedure outputs, recomputed from the (corrected) inputs.
DERIVED = ("A", "B", "R", "eP", "T", "X")

#: Table 1's residuals, recomputed as AX − XB from the printed products.
RESIDUALS = {"err" + k: k for k in audit.PAIRS}


@dataclass
class _Recomputation:
    """The procedure run once on the corrected inputs, and per variant, for the rows to draw on."""

    paper: Paper
    values: dict[str, Array]
    recomputed: dict[str, Array]
    by_method: dict[str, dict[str, Array]]

    def tolerance(self, sym: str) -> Array:
        half = {k: self.paper.half_unit(k) for k in INPUTS}
        return self.paper.half_unit(sym) + first_order_bound(lambda v: paper_procedure(v)[sym], self.values, half)


def _uncorrected_inputs(rc: _Recomputation, sym: str) -> dict[str, Array]:
    """B (eq. 10) from the printed views, without the audit's corrections."""
    views = {k: rc.paper.value(k) for k in ("W1", "W2", "W3")}
    return {"uncorrected_inputs": basis_from_directions(views["W2"][:3, 3] - views["W1"][:3, 3], views["W3"][:3, 3] - views["W2"][:3, 3])}


def _other_rotation_methods(rc: _Recomputation, sym: str) -> dict[str, Array]:
    """`sym` with each orthonormalisation of eq. 11 other than the paper's."""
    return {m: rc.by_method[m][sym] for m in ROTATION_METHODS[1:]}


def _printed_r(rc: _Recomputation, sym: str) -> dict[str, Array]:
    """T (eq. 12) with the printed, rounded R."""
    return {"printed_R": rc.recomputed["cP"] - rc.paper.value("R") @ rc.recomputed["eP"]}


def _other_touch_views(rc: _Recomputation, sym: str) -> dict[str, Array]:
    """T with cP taken from W2 or W3 instead of W1."""
    return {f"cP_from_W{view + 1}": paper_procedure(rc.values, touch_view=view)["T"] for view in (1, 2)}


def _cp_of_w1(rc: _Recomputation, sym: str) -> dict[str, Array]:
    """cP of W1, which eq. 23 prints under the label eP."""
    return {"cP_of_W1": rc.recomputed["cP"]}


def _t_note(rc: _Recomputation, printed: Array, variants: dict[str, Array], tol: Array) -> str:
    within = [k for k, v in variants.items() if np.all(np.abs(printed - v) <= tol + 1e-9)]
    return ("tolerance widened by the propagated rounding of W (3 decimals) and of bP, eT (2 decimals) through "
            f"|eP| = {np.linalg.norm(rc.recomputed['eP']):.0f} mm; other variants within it: {', '.join(within) or 'none'}")


#: Variants shown next to a derived quantity, in order (its JSON shape: docs/json.md; schema: handeye/output/schemas/reproduce.schema.json).
VARIANTS = {"B": (_uncorrected_inputs,), "R": (_other_rotation_methods,), "X": (_other_rotation_methods,),
            "T": (_other_rotation_methods, _printed_r, _other_touch_views), "eP": (_cp_of_w1,)}

#: Notes on a derived quantity's row: a function of (recomputation, printed, variants, tolerance).
NOTES = {"T": _t_note, "eP": lambda *_: "eq. 23 prints cP of W1 under the label eP (see errata)"}


def _input_row(paper: Paper, sym: str, corrections: dict[str, Array]) -> QuantityReport:
    q = paper[sym]
    note = "input (measured or commanded)"
    if sym in corrections:
        diff = np.argwhere(corrections[sym] != q.value).tolist()
        note += f"; the audit corrects entries {diff}, and the recomputation uses the corrected value"
    return QuantityReport(sym, q.source, q.value, None, None, "not recomputable", note,
                          {"corrected": corrections[sym]} if sym in corrections else {})


def _derived_row(rc: _Recomputation, sym: str) -> QuantityReport:
    q = rc.paper[sym]
    tol = rc.tolerance(sym)
    variants = {k: v for make in VARIANTS.get(sym, ()) for k, v in make(rc, sym).items()}
    note = NOTES[sym](rc, q.value, variants, tol) if sym in NOTES else ""
    return QuantityReport(sym, q.source, q.value, rc.recomputed[sym], tol, _verdict(q.value, rc.recomputed[sym], tol), note, variants)


def _residual_row(paper: Paper, sym: str) -> QuantityReport:
    q = paper[sym]
    recomputed, tol = audit.table1_residual(paper, RESIDUALS[sym])
    return QuantityReport(sym, q.source, q.value, recomputed, tol, _verdict(q.value, recomputed, tol),
                          "recomputed as AX − XB from the printed table")


def _product_row(paper: Paper, sym: str) -> QuantityReport:
    q = paper[sym]
    return QuantityReport(sym, q.source, q.value, None, None, "not recomputable",
                          "needs the camera and arm motions of the check, which the paper does not print; see the Table 1 audit")


def build_report(paper: Paper | None = None) -> Report:
    """Run the audit (:func:`handeye.paper.audit.run_audit`) and the recomputation of every printed quantity.

    The report behind ``python -m handeye reproduce``: one row per symbol of :data:`SYMBOLS`
    (inputs, the procedure's outputs, Table 1's residuals and products), then the errata.

    Parameters
    ----------
    paper : Paper, optional
        The printed numbers (default :func:`handeye.paper.load_paper`).

    Returns
    -------
    Report
        One :class:`QuantityReport` per symbol (printed, recomputed, tolerance from rounding, verdict) and
        the audit's findings.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    paper = paper or load_paper()
    corrections = audit.corrections(paper)
    values = input_values(paper, corrections)
    by_method = {m: paper_procedure(values, method=m) for m in ROTATION_METHODS}
    rc = _Recomputation(paper, values, by_method["paper"], by_method)
    rows = []
    for sym in SYMBOLS:
        if sym in INPUTS:
            rows.append(_input_row(paper, sym, corrections))
        elif sym in DERIVED:
            rows.append(_derived_row(rc, sym))
        elif sym in RESIDUALS:
            rows.append(_residual_row(paper, sym))
        else:
            rows.append(_product_row(paper, sym))
    return Report(rows, audit.run_audit(paper), corrections, readings_of_a.evaluate_readings(paper))


def _matrix_lines(M: Array | None, width: int = 10) -> list[str]:
    if M is None:
        return ["—"]
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.shape[0] == 1:
        M = M.T
    return [" ".join(f"{x + 0.0:{width}.3f}" for x in row) for row in M]


def format_report(report: Report) -> str:
    """Plain-text report: one block per quantity (printed | recomputed), then the errata.

    :data:`~handeye.core.console.WIDTH` columns wide: the notes and the errata's sentences wrap, never cut.

    Parameters
    ----------
    report : Report
        From :func:`build_report`.

    Returns
    -------
    str
        The text ``python -m handeye reproduce`` prints.
    """
    out = ["handeye — reproduction of 'A hand-eye calibration method for 6 DOF robot' (Liu, He, Ping, Qi)",
           "Every recomputed number comes from the printed inputs (paper_data/paper.toml) via handeye.method.", ""]
    counts = {v: sum(q.verdict == v for q in report.quantities) for v in ("reproduced", "differs", "not recomputable")}
    out.append("Summary: " + ", ".join(f"{n} {v}" for v, n in counts.items()) + f"; {len(report.errata)} errata findings")
    out.append("")
    for q in report.quantities:
        diff = "" if q.max_abs_diff is None else f"  max |diff| {q.max_abs_diff:.4f} (tol {float(q.tolerance.max()):.4f})"
        out.append(f"{q.name:5s} {q.source:22s} {q.verdict.upper()}{diff}")
        if q.note:
            out.append(f"      {q.note}")
        left, right = _matrix_lines(q.printed), _matrix_lines(q.recomputed)
        w = max(len(s) for s in left)
        out.append(f"      {'printed':{w}s}   | recomputed")
        for i in range(max(len(left), len(right))):
            lft = left[i] if i < len(left) else ""
            rgt = right[i] if i < len(right) else ""
            out.append(f"      {lft:{w}s}   | {rgt}")
        out.append("")
    out.append(f"Errata ({len(report.errata)})")
    for n, f in enumerate(report.errata, 1):
        idx = "" if f.index is None else f"{f.index}"
        out.append(f"{n:2d}. {f.where}{idx} [{f.kind}] {f.verdict}")
        out.append(f"    evidence: {f.evidence}")
    if report.readings:
        out += ["", f"Reading of a, a′ ({len(report.readings)} readings; the rows above use {readings_of_a.READINGS[0].name})"]
        for r in report.readings:
            verdicts = ", ".join(f"{c.name} {'pass' if c.passed else 'FAIL'}" for c in r.checks)
            out += [f"  {r.reading.name:24s} R[2,2] {r.R_gripper2cam[2, 2] + 0.0:6.3f}  |T| {np.linalg.norm(r.t_gripper2cam):7.1f} mm",
                    f"    checks: {verdicts}"]
        out.append("  " + readings_of_a.reading_verdict(report.readings))
    return fit_width("\n".join(out))
