"""The errata audit: systematic checks of the printed numbers, each finding with its evidence.

No finding is typed in.  Each check below runs over every quantity it applies to and reports
what it finds: where, what is printed, what is implied, the kind of error
(``sign | digits | label | arithmetic | physics | units``), the evidence and a verdict.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .method import EQUATION_OUTPUTS, basis_from_directions
from .metrics import motions_from_products
from .paper import Paper, rounding_orthonormality_bound
from .transforms import geodesic_angle, rotation_from_matrix
from .validation import Array, orthonormality_error

#: Equation inputs, in the paper's symbols (eq. 12: T = cP − R·eP; eq. 13: eP = eR·bP + eT).
EQUATION_INPUTS = {12: ("cP", "R", "eP"), 13: ("eR", "bP", "eT")}

#: Quantities whose 3 × 3 block should be a rotation (W: extrinsics; eR, A: exact).  R is
#: audited through its "orthogonalization" claim, B through b ⟂ b', and X, AX, XB (which
#: inherit R's non-orthonormality) through :func:`table1_consistency`.
ROTATION_BLOCKS = ("W1", "W2", "W3", "eR", "A")

#: Views of one board taken during pure translations: their rotation blocks should agree and
#: their translation columns differ by a move of the arm (tens of mm).
VIEWS = ("W1", "W2", "W3")

#: Largest camera rotation (rad) accepted between views of a pure translation: the rounding of
#: 3-decimal entries moves the angle by < 0.1°, and checkerboard extrinsics at 1.25 m are good
#: to a few tenths of a degree, so 1° leaves a wide margin.
FIXED_ROTATION_TOL = np.radians(1.0)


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
    """

    where: str
    index: list[int] | None
    printed: Any
    implied: Any
    kind: str
    evidence: str
    verdict: str
    check: str

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _r(x: float, d: int = 3) -> float:
    return float(np.round(x, d)) + 0.0


def _fmt(x: float, d: int) -> str:
    return f"{x:.{d}f}"


def _digits(text: str) -> str:
    return text.lstrip("+-").replace(".", "").lstrip("0")


def _single_edit(a: str, b: str) -> bool:
    """True if `a` and `b` differ by one substituted, inserted or deleted character."""
    if a == b:
        return False
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b)) == 1
    if abs(len(a) - len(b)) != 1:
        return False
    short, long_ = sorted((a, b), key=len)
    return any(long_[:i] + long_[i + 1:] == short for i in range(len(long_)))


def classify_discrepancy(printed_text: str, implied: float, decimals: int) -> str:
    """``"sign"``, ``"digits"`` or ``"arithmetic"`` for a printed entry that should be `implied`.

    sign: the printed value is −implied at the printed precision; digits: the printed text is
    one character away from the implied value's text, or shows the same digits with the
    decimal point moved; arithmetic: anything else.
    """
    printed = float(printed_text)
    implied_text = _fmt(implied, decimals)
    if printed != 0 and abs(printed + implied) <= 0.5 * 10.0**-decimals + 1e-12:
        return "sign"
    stripped = printed_text.lstrip("+-")
    if _single_edit(stripped, implied_text.lstrip("+-")) or _digits(printed_text) == _digits(_fmt(implied, max(decimals, 3)).rstrip("0")):
        return "digits"
    return "arithmetic"


def _single_character_edits(text: str) -> set[str]:
    """Every string one character edit away from `text` using digits, '.', '-' (for garbled numbers)."""
    alphabet = "0123456789.-"
    out = set()
    for i in range(len(text) + 1):
        for c in alphabet:
            out.add(text[:i] + c + text[i:])  # insertion
        if i < len(text):
            out.add(text[:i] + text[i + 1:])  # deletion
            for c in alphabet:
                out.add(text[:i] + c + text[i + 1:])  # substitution
    good = set()
    for s in out:
        try:
            float(s)
        except ValueError:
            continue
        good.add(s)
    good.discard(text)
    return good


# ---------------------------------------------------------------- checks on single numbers
def garbled_view_entries(paper: Paper) -> list[Finding]:
    """Translation entries of W1–W3 whose magnitude is impossible next to the other views.

    The views differ by moves of the arm (the camera moves tens of mm), so the same entry of
    two views cannot differ by orders of magnitude.  For an outlier, every one-character edit
    of its text is tried; the edit closest to the other views is the implied value, and it is
    confirmed if it appears verbatim elsewhere in the paper.
    """
    findings = []
    printed_elsewhere = {
        (q.name, i): t
        for q in paper.quantities.values()
        for i, t in enumerate(q.text if not q.is_matrix else [])
    }
    for name in VIEWS:
        q = paper[name]
        for row in range(3):
            others = [paper.value(o)[row, 3] for o in VIEWS if o != name]
            v = q.value[row, 3]
            ref = float(np.median([paper.value(o)[row, 3] for o in VIEWS]))
            if abs(ref) < 1.0 or 0.2 < abs(v / ref) < 5.0:
                continue
            text = q.entry_text((row, 3))
            # Plausible readings lie within an arm's move (100 mm) of the views' median;
            # one printed verbatim elsewhere in the paper wins, else the nearest.
            plausible = [s for s in _single_character_edits(text) if abs(float(s) - ref) < 100.0]
            if not plausible:
                continue
            confirmed = [s for s in plausible if s in printed_elsewhere.values()]
            best = min(confirmed or plausible, key=lambda s: abs(float(s) - ref))
            confirm = [f"{src} entry {i} prints {t}" for (src, i), t in printed_elsewhere.items() if t == best]
            readings = ", ".join(sorted(plausible, key=lambda s: abs(float(s) - ref)))
            findings.append(Finding(
                where=name, index=[row, 3], printed=float(v), implied=float(best), kind="digits",
                evidence=(f"printed text '{text}' is {abs(v / ref):.0f}× the same entry of the other views "
                          f"({', '.join(f'{o}: {x:g}' for o, x in zip([o for o in VIEWS if o != name], others))}); "
                          f"the one-character edits of the text within 100 mm of the other views are {readings}"
                          + (f"; {', '.join(confirm)}" if confirm else "")),
                verdict=f"a typesetting error: '{text}' stands for {best} mm (decimal point printed as a digit); the reproduction uses {best}",
                check="garbled_view_entries",
            ))
    return findings


def _orthonormality_along_entry(M: Array, i: int, j: int, grid: Array) -> Array:
    """max |MᵀM − I| for every value of entry (i, j) on `grid`, vectorised."""
    Ms = np.repeat(M[None], grid.size, axis=0)
    Ms[:, i, j] = grid
    G = np.einsum("nki,nkj->nij", Ms, Ms) - np.eye(3)
    return np.abs(G).reshape(grid.size, -1).max(axis=1)


def single_entry_corrections(paper: Paper, *, corrected: dict[str, Array] | None = None) -> list[Finding]:
    """For each printed rotation block that rounding cannot explain, the one entry whose change restores it.

    A rotation printed with 3 decimals can miss orthonormality by at most
    :func:`handeye.paper.rounding_orthonormality_bound` (1.7e-3).  Above that, each of the 9
    entries is varied over [−1.2, 1.2] in steps of 0.001; an entry whose best value brings the
    error back under the bound is reported (a sign if the best value is −printed).
    """
    findings = []
    grid = np.round(np.arange(-1.2, 1.2005, 0.001), 3)
    for name in ROTATION_BLOCKS:
        q = paper[name]
        M = (corrected or {}).get(name, q.value)[:3, :3]
        h = float(q.half_unit[:3, :3].max())
        bound = rounding_orthonormality_bound(h) if h > 0 else 1e-12
        err = orthonormality_error(M)
        if err <= bound:
            continue
        best = None
        for i in range(3):
            for j in range(3):
                errs = _orthonormality_along_entry(M, i, j, grid)
                ok = grid[errs <= bound]
                if ok.size == 0:
                    continue
                # Every value in `ok` restores orthonormality at the printed precision; prefer
                # the sign flip when it is among them, else the best value.
                flipped = -round(float(M[i, j]), 3)
                v = flipped if np.any(np.abs(ok - flipped) < 1e-9) else float(grid[int(np.argmin(errs))])
                e = float(errs[int(np.argmin(np.abs(grid - v)))])
                span = (float(ok.min()), float(ok.max()))
                if best is None or e < best[3]:
                    best = (i, j, v, e, span)
        i, j, v, e, span = best
        text = q.entry_text((i, j))
        kind = classify_discrepancy(text, float(v), 3)
        det_before = np.linalg.det(M)
        M2 = M.copy()
        M2[i, j] = v
        findings.append(Finding(
            where=name, index=[i, j], printed=float(M[i, j]), implied=_r(v), kind=kind,
            evidence=(f"as printed max |MᵀM − I| = {err:.4f} (det {det_before:.4f}), above the 3-decimal rounding bound "
                      f"{bound:.4f}; any value of entry [{i}, {j}] in [{span[0]:.3f}, {span[1]:.3f}] restores it; with "
                      f"{v:.3f} it is {e:.4f} (det {np.linalg.det(M2):.4f}); no other single entry does as well"),
            verdict=f"{'a sign' if kind == 'sign' else 'a digit'} error in {name}[{i}, {j}]: printed {text}, implied {v:.3f}",
            check="single_entry_corrections",
        ))
    return findings


def corrected_values(paper: Paper, findings: list[Finding]) -> dict[str, Array]:
    """Printed values with every single-entry ``sign`` or ``digits`` finding applied.

    Returns only the quantities that change, each a corrected copy of the printed value.
    Findings about whole quantities, or of other kinds, are evidence, not corrections.
    """
    out: dict[str, Array] = {}
    for f in findings:
        if f.index is None or f.kind not in ("sign", "digits") or not isinstance(f.implied, (int, float)):
            continue
        v = out.setdefault(f.where, paper.value(f.where))
        v[tuple(f.index)] = f.implied
    return out


# ---------------------------------------------------------------- physics of the protocol
def fixed_camera_rotation(paper: Paper, values: dict[str, Array]) -> list[Finding]:
    """During a pure translation the camera's orientation to the board cannot change.

    Compares the (sign-corrected, polar-projected) rotation blocks of consecutive views; also
    tries the 180° symmetry of the 9 × 7 board (origin detected at the opposite corner).
    """
    flip = np.diag([-1.0, -1.0, 1.0])
    rot = {v: rotation_from_matrix(values.get(v, paper.value(v))[:3, :3]) for v in VIEWS}
    pairs = list(zip(VIEWS[:-1], VIEWS[1:]))
    angles = {p: geodesic_angle(rot[p[0]], rot[p[1]]) for p in pairs}
    summary = "; ".join(f"{a} → {b}: {np.degrees(angles[(a, b)]):.2f}°" for a, b in pairs)
    findings = []
    for (first, second), angle in angles.items():
        if angle <= FIXED_ROTATION_TOL:
            continue
        flipped = geodesic_angle(rot[first] @ flip, rot[second])
        findings.append(Finding(
            where=first, index=None, printed=np.round(values.get(first, paper.value(first))[:3, :3], 3).tolist(),
            implied=np.round(rot[second], 3).tolist(), kind="physics",
            evidence=(f"after the single-entry corrections, the board's orientation in the camera changes by {summary} "
                      f"(accepted: ≤ {np.degrees(FIXED_ROTATION_TOL):.0f}°); for {first} → {second}, allowing the 180° "
                      f"symmetry of the 9 × 7 board (origin found at the opposite corner), it is still {np.degrees(flipped):.1f}°"),
            verdict=(f"{first} and {second} cannot both be views of one fixed board taken during a pure translation of the arm; "
                     "the method uses only their translation columns, but the data do not show the motion the method assumes"),
            check="fixed_camera_rotation",
        ))
    return findings


def perpendicular_shifts(paper: Paper, values: dict[str, Array]) -> list[Finding]:
    """a ⟂ a' must give b ⟂ b': a rotation preserves angles (eq. 8–10)."""
    W = [values.get(v, paper.value(v)) for v in VIEWS]
    b, b2 = W[1][:3, 3] - W[0][:3, 3], W[2][:3, 3] - W[1][:3, 3]
    a, a2 = paper.value("a"), paper.value("a2")
    ang_a = np.degrees(np.arccos(a @ a2 / np.linalg.norm(a) / np.linalg.norm(a2)))
    ang_b = np.degrees(np.arccos(b @ b2 / np.linalg.norm(b) / np.linalg.norm(b2)))
    # Rounding of the six translation entries (±5e-4 mm) moves the angle by < 0.01°.
    if abs(ang_b - ang_a) < 1.0:
        return []
    B = basis_from_directions(b, b2)
    return [Finding(
        where="B", index=None, printed=np.round(paper.value("B"), 3).tolist(), implied=None, kind="physics",
        evidence=(f"∠(a, a') = {ang_a:.2f}° but ∠(b, b') = {ang_b:.2f}° (|b| = {np.linalg.norm(b):.2f} mm, "
                  f"|b'| = {np.linalg.norm(b2):.2f} mm, from W1–W3); so det B = {np.linalg.det(B):.4f}, not 1, and "
                  "B·A⁻¹ cannot be a rotation"),
        verdict=("the camera-side shifts are not perpendicular although the arm's were: the commanded moves, the arm, "
                 "or the extrinsics are off by ~10°, far beyond what the method tolerates"),
        check="perpendicular_shifts",
    )]


# ---------------------------------------------------------------- Table 1
def table1_consistency(paper: Paper) -> list[Finding]:
    """err = AX − XB entry by entry, and XB's rotation block against X's.

    The Table 1 motions are the paper's translations (XB2's rotation block equals R in every
    entry), so XB = X·B keeps R as its rotation block; an entry that differs is a misprint.
    """
    findings = []
    R = paper.value("R")
    for k in ("1", "2"):
        AX, XB, err = paper.value("AX" + k), paper.value("XB" + k), paper["err" + k]
        # XB's rotation block against R
        diff = np.abs(XB[:3, :3] - R)
        for i, j in zip(*np.nonzero(diff > 1e-3)):
            text = paper["XB" + k].entry_text((i, j))
            findings.append(Finding(
                where="XB" + k, index=[int(i), int(j)], printed=float(XB[i, j]), implied=float(R[i, j]),
                kind=classify_discrepancy(text, float(R[i, j]), 3),
                evidence=(f"for pure-translation motions XB's rotation block is X's R; {int((diff <= 1e-3).sum())} of 9 "
                          f"entries of XB{k} equal R exactly, entry [{i}, {j}] prints {text} where R has {R[i, j]:.3f}"),
                verdict=f"a misprint in XB{k}[{i}, {j}]: {text} for {R[i, j]:.3f}",
                check="table1_consistency",
            ))
            recomputed = AX[i, j] - R[i, j]
            if abs(err.value[i, j] - (AX[i, j] - XB[i, j])) < 1e-9:
                findings.append(Finding(
                    where="err" + k, index=[int(i), int(j)], printed=float(err.value[i, j]), implied=_r(recomputed),
                    kind="arithmetic",
                    evidence=f"err{k}[{i}, {j}] = {err.value[i, j]:.3f} = AX{k} − XB{k} with the misprinted {text}; with {R[i, j]:.3f} it is {recomputed:.3f}",
                    verdict=f"the err column was computed from the misprinted XB{k}[{i}, {j}], so the typo was in the authors' data, not only in typesetting",
                    check="table1_consistency",
                ))
        # AX's rotation block is R_A·R; for a pure-translation B, R_A must be the identity.
        X = paper.value("X")
        A, _ = motions_from_products(AX=AX, XB=XB, T_gripper2cam=X)
        angle = geodesic_angle(np.eye(3), A[:3, :3])
        if angle > FIXED_ROTATION_TOL:
            findings.append(Finding(
                where="AX" + k, index=None, printed=np.round(AX[:3, :3], 3).tolist(), implied=np.round(R, 3).tolist(), kind="physics",
                evidence=(f"XB{k}'s rotation block is R, so the arm did not rotate; then A = X·B·X⁻¹ cannot rotate either, "
                          f"yet AX{k}·R⁻¹ is a rotation of {np.degrees(angle):.2f}° (rounding of the printed entries moves it by < 0.1°)"),
                verdict=f"the camera measured a {np.degrees(angle):.1f}° rotation during a motion without rotation: the check's camera data show the same inconsistency as W1–W3",
                check="table1_consistency",
            ))
        # err against AX − XB
        resid = AX - XB
        tol = 2 * 5e-4 + float(err.half_unit.max())
        for i, j in zip(*np.nonzero(np.abs(err.value - resid) > tol + 1e-12)):
            text = err.entry_text((i, j))
            findings.append(Finding(
                where="err" + k, index=[int(i), int(j)], printed=float(err.value[i, j]), implied=_r(resid[i, j]),
                kind=classify_discrepancy(text, float(resid[i, j]), 3),
                evidence=(f"AX{k}[{i}, {j}] − XB{k}[{i}, {j}] = {AX[i, j]:.3f} − ({XB[i, j]:.3f}) = {resid[i, j]:.3f}; "
                          f"printed {text}; rounding allows ±{tol:.4f}"),
                verdict=f"err{k}[{i}, {j}] is not AX{k} − XB{k}: printed {text}, implied {resid[i, j]:.3f}",
                check="table1_consistency",
            ))
    return findings


# ---------------------------------------------------------------- claims of the text
def _claim_max_abs(paper: Paper, c: dict[str, Any]) -> list[Finding]:
    blocks = {"rotation": (slice(0, 3), slice(0, 3)), "translation": (slice(0, 3), 3)}
    sl = blocks[c["block"]]
    maxima = {q: float(np.abs(paper.value(q)[sl]).max()) for q in c["of"]}
    top = max(maxima.values())
    value = float(c["value"])
    out = []
    if abs(top - value) > 5e-4:
        out.append(Finding(where=c["of"][0], index=None, printed=value, implied=top, kind="arithmetic",
                           evidence=f"largest |entry| of the {c['block']} blocks: {maxima}", verdict=f"the claimed maximum {value} is not the maximum",
                           check="claims"))
    expected_unit = "" if c["block"] == "rotation" else "mm"
    if c.get("unit", "") != expected_unit:
        where = max(maxima, key=maxima.get)
        idx = np.unravel_index(np.argmax(np.abs(paper.value(where)[sl])), paper.value(where)[sl].shape)
        index = [int(idx[0]), int(idx[1])] if c["block"] == "rotation" else [int(idx[0]), 3]
        out.append(Finding(
            where=where, index=index, printed=f"{c['value']} {c['unit']}", implied=f"{c['value']} (dimensionless)", kind="units",
            evidence=(f"\"{c['text']}\": {top:.3f} is the largest |entry| of the rotation blocks of {', '.join(c['of'])} "
                      "(at the index given); entries of a rotation matrix are dimensionless, not millimetres"),
            verdict="the value is right but its unit is not; an entry difference of 0.104 is a rotation error of several degrees, not a length",
            check="claims",
        ))
    return out


def _claim_equation_output(c: dict[str, Any]) -> list[Finding]:
    actual = EQUATION_OUTPUTS[c["equation"]]
    if actual == c["symbol"]:
        return []
    return [Finding(where=actual, index=None, printed=c["symbol"], implied=actual, kind="label",
                    evidence=f"{c['where']}: \"{c['text']}\"; equation ({c['equation']}) computes {actual}, not {c['symbol']}",
                    verdict=f"the text names the wrong output of eq. {c['equation']}", check="claims")]


def _claim_equation_inputs(c: dict[str, Any]) -> list[Finding]:
    expected = sorted(EQUATION_INPUTS[c["equation"]])
    claimed = sorted(c["symbols"])
    if claimed == expected:
        return []
    missing = sorted(set(expected) - set(claimed))
    return [Finding(where="T" if c["equation"] == 12 else "eP", index=None, printed=c["symbols"], implied=list(EQUATION_INPUTS[c["equation"]]),
                    kind="label",
                    evidence=f"{c['where']}: \"{c['text']}\"; eq. ({c['equation']}) takes {', '.join(EQUATION_INPUTS[c['equation']])}; the text omits {', '.join(missing)} and repeats a symbol",
                    verdict=f"a symbol is misprinted in the inputs of eq. {c['equation']}", check="claims")]


def _claim_same_vector(paper: Paper, c: dict[str, Any], values: dict[str, Array], recomputed: dict[str, Array]) -> list[Finding]:
    v = paper.value(c["quantity"])
    candidates = {f"cP of {w} (translation column)": values.get(w, paper.value(w))[:3, 3] for w in VIEWS}
    candidates[f"{c['symbol']} recomputed by eq. 13"] = recomputed["eP"]
    dists = {k: float(np.abs(v - x).max()) for k, x in candidates.items()}
    match = min(dists, key=dists.get)
    claimed = f"cP of {c['from']} (translation column)"
    if dists[match] < 5e-4 + 1e-9 and match != f"{c['symbol']} recomputed by eq. 13":
        return [Finding(
            where=c["quantity"], index=None, printed=f"{c['symbol']} from {c['from']}", implied=match, kind="label",
            evidence=("max |difference| to each candidate: " + "; ".join(f"{k}: {d:.3f}" for k, d in dists.items())
                      + f"; the text claims {claimed}"),
            verdict=f"eq. 23 prints cP, the board origin in the camera at position A ({match}), under the label eP; eP itself (eq. 13) is {np.round(recomputed['eP'], 3).tolist()}",
            check="claims",
        )]
    return []


def _claim_orthonormal(paper: Paper, c: dict[str, Any], recomputed: dict[str, Array], variants: dict[str, Array],
                       t_variants: dict[str, Array]) -> list[Finding]:
    R = paper.value(c["quantity"])
    err = orthonormality_error(R)
    bound = rounding_orthonormality_bound(float(paper.half_unit(c["quantity"]).max()))
    if err <= bound:
        return []
    diffs = {k: float(np.abs(R - v).max()) for k, v in variants.items()}
    return [Finding(
        where=c["quantity"], index=None, printed=np.round(R, 3).tolist(), implied=np.round(variants["polar"], 3).tolist(), kind="arithmetic",
        evidence=(f"\"{c['text']}\" but max |RᵀR − I| = {err:.3f} (rounding allows {bound:.4f}), det R = {np.linalg.det(R):.3f}; "
                  "max |printed − variant|: " + ", ".join(f"{k} {d:.4f}" for k, d in diffs.items())
                  + "; the printed T (eq. 24) differs from T recomputed with each R by (mm): "
                  + ", ".join(f"{k} {float(np.abs(paper.value('T') - t).max()):.3f}" for k, t in t_variants.items())),
        verdict="R is B·A⁻¹ without the orthogonalization the text announces; it is not a rotation matrix (implied: the nearest rotation, polar)",
        check="claims",
    )]


def _claim_same_symbol(paper: Paper, c: dict[str, Any]) -> list[Finding]:
    second = paper.value(c["second"])
    R = rotation_from_matrix(paper.value("R"))
    angle = np.degrees(geodesic_angle(R.T, second))
    if angle < 1.0:
        return []
    return [Finding(
        where=c["second"], index=None, printed=c["symbol"], implied="R_base2gripper (eq. 13); R_cam2gripper = R⁻¹ (eq. 3)", kind="label",
        evidence=f"eq. 3 defines eR as R⁻¹ (camera → end-effector); eq. 20's eR differs from R⁻¹ by {angle:.1f}° and enters eq. 13 as base → end-effector",
        verdict="one symbol names two different rotations; this package calls them R_cam2gripper and R_base2gripper",
        check="claims",
    )]


def text_claims(paper: Paper, values: dict[str, Array], recomputed: dict[str, Array], r_variants: dict[str, Array],
                t_variants: dict[str, Array]) -> list[Finding]:
    """Labels, equation references and units of the text against the numbers."""
    out: list[Finding] = []
    for c in paper.claims:
        kind = c["kind"]
        if kind == "max_abs":
            out += _claim_max_abs(paper, c)
        elif kind == "equation_output":
            out += _claim_equation_output(c)
        elif kind == "equation_inputs":
            out += _claim_equation_inputs(c)
        elif kind == "same_vector":
            out += _claim_same_vector(paper, c, values, recomputed)
        elif kind == "orthonormal":
            out += _claim_orthonormal(paper, c, recomputed, r_variants, t_variants)
        elif kind == "same_symbol":
            out += _claim_same_symbol(paper, c)
        else:
            raise ValueError(f"paper_data claim {c.get('id')!r}: unknown kind {kind!r}")
    return out
