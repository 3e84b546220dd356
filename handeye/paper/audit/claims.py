"""The claims of the text (labels, equation references, units, orthogonalisation) against the numbers.

Each claim of ``paper_data/paper.toml`` has a ``kind``; :data:`CLAIM_CHECKS` maps each kind to
the function that tests it.  Paper symbols are quoted as the text prints them (cP, eP, R, …;
see :mod:`handeye.paper.method` for their frames).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.transforms import geodesic_angle, rotation_from_matrix
from ...core.validation import Array, orthonormality_error
from ..data import Paper, rounding_orthonormality_bound
from ..method import EQUATION_OUTPUTS, ROTATION_METHODS
from ..procedure import paper_procedure
from .findings import VIEWS, Finding

#: Equation inputs, in the paper's symbols (eq. 12: T = cP − R·eP; eq. 13: eP = eR·bP + eT).
EQUATION_INPUTS = {12: ("cP", "R", "eP"), 13: ("eR", "bP", "eT")}

#: A printed maximum or vector matches a computed one within half a unit of its 3 decimals.
PRINTED_HALF_UNIT = 5e-4

#: Two rotations under one symbol are "the same" within 1° (far below the 178° found).
SAME_ROTATION_DEG = 1.0

#: Which block of a 4 × 4 a ``max_abs`` claim is about, and the key of :func:`claimed_table1_maxima`.
BLOCKS = {"rotation": (slice(0, 3), slice(0, 3)), "translation": (slice(0, 3), 3)}
MAXIMA_KEYS = {"rotation": "max_rotation_entry", "translation": "max_translation_mm"}


@dataclass(frozen=True)
class ClaimContext:
    """What the claims are tested against: the corrected inputs and the procedure run on them.

    Attributes
    ----------
    values : dict
        The procedure's inputs (paper symbols) with the audit's single-entry corrections.
    recomputed : dict
        :func:`handeye.paper.paper_procedure` on `values`.
    r_variants, t_variants : dict
        R and T by every orthonormalisation of :data:`handeye.paper.ROTATION_METHODS`; T also
        from the printed (rounded) R, ``"printed (rounded) R"``.
    used : frozenset of (str, int)
        Entries of printed vectors that confirmed the reading of a garbled entry.
    """

    values: Mapping[str, Array]
    recomputed: Mapping[str, Array]
    r_variants: Mapping[str, Array]
    t_variants: Mapping[str, Array]
    used: frozenset[tuple[str, int]]


def claim_context(paper: Paper, values: Mapping[str, Array], used: set[tuple[str, int]] | frozenset = frozenset()) -> ClaimContext:
    """Run the procedure on `values` once per orthonormalisation, for the claims to compare with.

    Parameters
    ----------
    paper : Paper
        The printed numbers.
    values : mapping of str to ndarray
        The procedure's inputs with the audit's single-entry corrections (paper symbols; mm).
    used : set of (str, int)
        Entries of printed vectors that confirmed the reading of a garbled entry (left out by the
        same-vector claims).

    Returns
    -------
    ClaimContext
        The inputs and the procedure's outputs (R, T, X; mm) under each orthonormalisation of eq. 11.
    """
    by_method = {m: paper_procedure(values, method=m) for m in ROTATION_METHODS}
    recomputed = by_method["paper"]
    t_variants = {m: out["T"] for m, out in by_method.items()}
    t_variants["printed (rounded) R"] = recomputed["cP"] - paper.value("R") @ recomputed["eP"]
    return ClaimContext(values=dict(values), recomputed=recomputed, r_variants={m: out["R"] for m, out in by_method.items()},
                        t_variants=t_variants, used=frozenset(used))


def _max_abs(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    sl = BLOCKS[c["block"]]
    maxima = {q: float(np.abs(paper.value(q)[sl]).max()) for q in c["of"]}
    top = max(maxima.values())
    value = float(c["value"])
    out = []
    if abs(top - value) > PRINTED_HALF_UNIT:
        out.append(Finding(where=c["of"][0], index=None, printed=value, implied=top, kind="arithmetic",
                           evidence=f"largest |entry| of the {c['block']} blocks: {maxima}", verdict=f"the claimed maximum {value} is not the maximum",
                           check="claims", measured=top, expected=value, tolerance=PRINTED_HALF_UNIT, numbers=dict(maxima)))
    expected_unit = "" if c["block"] == "rotation" else "mm"
    if c.get("unit", "") != expected_unit:
        where = max(maxima, key=maxima.get)
        idx = np.unravel_index(np.argmax(np.abs(paper.value(where)[sl])), paper.value(where)[sl].shape)
        index = [int(idx[0]), int(idx[1])] if c["block"] == "rotation" else [int(idx[0]), 3]
        out.append(Finding(
            where=where, index=index, printed=f"{c['value']} {c['unit']}", implied=f"{c['value']} (dimensionless)", kind="units",
            evidence=(f"\"{c['text']}\": the largest |entry| of the rotation blocks of {', '.join(c['of'])} is {top:.3f} "
                      "(at the index given); entries of a rotation matrix are dimensionless, not millimetres"),
            verdict=(f"the unit of the claimed {c['value']} is wrong: a difference of rotation-matrix entries is not a length"
                     + ("" if abs(top - value) <= PRINTED_HALF_UNIT else f" (and the largest entry is {top:.3f}, see the other finding)")),
            check="claims", measured=top, expected=value, tolerance=PRINTED_HALF_UNIT, unit=expected_unit, numbers=dict(maxima),
        ))
    return out


def _equation_output(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    actual = EQUATION_OUTPUTS[c["equation"]]
    if actual == c["symbol"]:
        return []
    return [Finding(where=actual, index=None, printed=c["symbol"], implied=actual, kind="label",
                    evidence=f"{c['where']}: \"{c['text']}\"; equation ({c['equation']}) computes {actual}, not {c['symbol']}",
                    verdict=f"the text names the wrong output of eq. {c['equation']}", check="claims")]


def _equation_inputs(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    inputs = EQUATION_INPUTS[c["equation"]]
    if sorted(c["symbols"]) == sorted(inputs):
        return []
    missing = sorted(set(inputs) - set(c["symbols"]))
    repeated = sorted({s for s in c["symbols"] if c["symbols"].count(s) > 1})
    twice = f" and lists {', '.join(repeated)} twice" if repeated else ""
    lists = f"lists {', '.join(repeated)} twice and " if repeated else ""
    return [Finding(where="T" if c["equation"] == 12 else "eP", index=None, printed=c["symbols"], implied=list(inputs),
                    kind="label",
                    evidence=f"{c['where']}: \"{c['text']}\"; eq. ({c['equation']}) takes {', '.join(inputs)}; the text omits {', '.join(missing)}{twice}",
                    verdict=f"the text {lists}leaves out {', '.join(missing)} among the inputs of eq. {c['equation']}", check="claims")]


def _same_vector(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    """Which computed vector a printed vector equals, against what the text says it is.

    Entries of the printed vector that were used to read back a garbled entry (``ctx.used``) are
    left out of the comparison, so the match is not circular.  Numbers: the distance (mm) to
    each candidate by its label, and ``left_out`` (the entries left out).
    """
    printed = paper.value(c["quantity"])
    keep = np.array([(c["quantity"], i) not in ctx.used for i in range(3)])
    candidates = {f"cP of {w} (its 4th column)": ctx.values.get(w, paper.value(w))[:3, 3] for w in VIEWS}
    recomputed_label = f"{c['symbol']} by eq. 13"
    candidates[recomputed_label] = ctx.recomputed["eP"]
    dists = {k: float(np.abs(printed - x)[keep].max()) for k, x in candidates.items()}
    match = min(dists, key=dists.get)
    claimed = f"cP of {c['from']} (its 4th column)"
    if dists[match] > PRINTED_HALF_UNIT + 1e-9 or match == recomputed_label:
        return []
    view = match.split()[2]
    skipped = [i for i in range(3) if not keep[i]]
    note = (f" (entries {skipped} left out: they served to read a garbled entry of a view)" if skipped else "")
    return [Finding(
        where=c["quantity"], index=None, printed=f"{c['symbol']} from {c['from']}", implied=match, kind="label",
        evidence=("max |difference| to each candidate" + note + ": " + "; ".join(f"{k}: {d:.3f}" for k, d in dists.items())
                  + f"; the text claims {claimed}"),
        verdict=(f"{c['where']} prints cP, the board origin in the camera at position {'ABC'[VIEWS.index(view)]} ({view}), "
                 f"under the label {c['symbol']}; {c['symbol']} itself (eq. 13) is {np.round(ctx.recomputed['eP'], 3).tolist()}"),
        check="claims", measured=dists[match], expected=0.0, tolerance=PRINTED_HALF_UNIT, unit="mm",
        numbers={**dists, "left_out": skipped},
    )]


def _orthonormal(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    R = paper.value(c["quantity"])
    err = orthonormality_error(R)
    bound = rounding_orthonormality_bound(float(paper.half_unit(c["quantity"]).max()))
    if err <= bound:
        return []
    r_diffs = {k: float(np.abs(R - v).max()) for k, v in ctx.r_variants.items()}
    t_diffs = {k: float(np.abs(paper.value("T") - t).max()) for k, t in ctx.t_variants.items()}
    det = float(np.linalg.det(R))
    return [Finding(
        where=c["quantity"], index=None, printed=np.round(R, 3).tolist(), implied=np.round(ctx.r_variants["polar"], 3).tolist(),
        kind="arithmetic",
        evidence=(f"\"{c['text']}\" but max |RᵀR − I| = {err:.3f} (rounding allows {bound:.4f}), det R = {det:.3f}; "
                  "max |printed − variant|: " + ", ".join(f"{k} {d:.4f}" for k, d in r_diffs.items())
                  + "; the printed T (eq. 24) differs from T recomputed with each R by (mm): "
                  + ", ".join(f"{k} {d:.3f}" for k, d in t_diffs.items())),
        verdict="R is B·A⁻¹ without the orthogonalization the text announces; it is not a rotation matrix (implied: the nearest rotation, polar)",
        check="claims", measured=err, expected=0.0, tolerance=bound,
        numbers={"det": det, **{f"R − {k}": d for k, d in r_diffs.items()}, **{f"T − {k} (mm)": d for k, d in t_diffs.items()}},
    )]


def _same_symbol(paper: Paper, c: dict[str, Any], ctx: ClaimContext) -> list[Finding]:
    second = paper.value(c["second"])
    R_cam2gripper = rotation_from_matrix(paper.value("R")).T  # eq. 3: eR = R⁻¹
    angle = np.degrees(geodesic_angle(R_cam2gripper, second))
    if angle < SAME_ROTATION_DEG:
        return []
    return [Finding(
        where=c["second"], index=None, printed=c["symbol"], implied="R_base2gripper (eq. 13); R_cam2gripper = R⁻¹ (eq. 3)", kind="label",
        evidence=f"eq. 3 defines eR as R⁻¹ (camera → end-effector); eq. 20's eR differs from R⁻¹ by {angle:.1f}° and enters eq. 13 as base → end-effector",
        verdict="one symbol names two different rotations; this package calls them R_cam2gripper and R_base2gripper",
        check="claims", measured=float(angle), expected=0.0, tolerance=SAME_ROTATION_DEG, unit="deg",
    )]


#: The function that tests each kind of claim of ``paper.toml``.
CLAIM_CHECKS: dict[str, Callable[[Paper, dict[str, Any], ClaimContext], list[Finding]]] = {
    "max_abs": _max_abs, "equation_output": _equation_output, "equation_inputs": _equation_inputs,
    "same_vector": _same_vector, "orthonormal": _orthonormal, "same_symbol": _same_symbol,
}


def text_claims(paper: Paper, values: Mapping[str, Array], *, used: set[tuple[str, int]] | frozenset = frozenset()) -> list[Finding]:
    """Labels, equation references and units of the text against the numbers, in the order of the claims.

    Parameters
    ----------
    paper : Paper
        The printed numbers and the text's claims.
    values : mapping
        The procedure's inputs with the audit's single-entry corrections (paper symbols).
    used : set of (str, int)
        Entries of printed vectors that confirmed the reading of a garbled entry, which the
        same-vector claims then leave out.

    Returns
    -------
    list of Finding
        One per claim that the numbers contradict (and the evidence of each).

    Raises
    ------
    ValueError
        For a claim of a kind not in :data:`CLAIM_CHECKS`.
    """
    ctx = claim_context(paper, values, used)
    out: list[Finding] = []
    for c in paper.claims:
        if c["kind"] not in CLAIM_CHECKS:
            raise ValueError(f"paper_data claim {c.get('id')!r}: unknown kind {c['kind']!r}; expected one of {sorted(CLAIM_CHECKS)}")
        out += CLAIM_CHECKS[c["kind"]](paper, c, ctx)
    return out


def claimed_table1_maxima(paper: Paper) -> dict[str, float]:
    """The maxima the text claims for Table 1's err, read from the claims (never typed in).

    Parameters
    ----------
    paper : Paper
        The printed numbers and claims.

    Returns
    -------
    dict of str to float
        ``{"max_rotation_entry": 0.104, "max_translation_mm": 1.873}`` for the paper: one
        key per ``max_abs`` claim, by the block it is about (rotation entries dimensionless, translations mm).
    """
    return {MAXIMA_KEYS[c["block"]]: float(c["value"]) for c in paper.claims if c["kind"] == "max_abs"}
