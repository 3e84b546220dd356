"""Table 1, the paper's AX = XB check: its printed products read back, recomputed and audited.

Paper symbols ↔ frames, for this module: X is ``T_gripper2cam`` (printed in eq. 24–25), R its
rotation block ``R_gripper2cam``; A is the camera motion ``M_cam`` (camera i → camera j)
and B the gripper motion ``M_gripper`` (gripper i → gripper j), so ``A·X = X·B``; AX1,
XB1, err1 and AX2, XB2, err2 are the printed products and their residual for the two pairs.
The paper prints neither A nor B; they are read back as ``A = AX·X⁻¹`` and ``B = X⁻¹·XB``.

Library functions for the read-back (used by the study and notebook 04):
:func:`table1_products`, :func:`table1_motions`, :func:`table1_gripper_moves`,
:func:`table1_residual`; the audit itself is :func:`table1_consistency`.
"""

from __future__ import annotations

import numpy as np

from ...core.metrics import ax_xb_residual, motions_from_products
from ...core.transforms import geodesic_angle
from ...core.validation import Array
from ..data import Paper
from ..propagation import first_order_bound
from .findings import MEASUREMENT_MARGIN, Finding, cached_per_paper, round_like_printed
from .repairs import corrected_values
from .text import classify_discrepancy

#: Table 1's rows: the two motion pairs of the check.
PAIRS = ("1", "2")

#: An entry of XB's rotation block differs from R's if they are more than the printed 0.001 apart.
PRINTED_UNIT = 1e-3


def _check_pair(pair: str) -> str:
    if pair not in PAIRS:
        raise ValueError(f"`pair`: expected one of Table 1's rows {PAIRS}, got {pair!r}")
    return pair


def table1_residual(paper: Paper, pair: str) -> tuple[Array, Array]:
    """AX − XB recomputed from the printed row `pair` of Table 1, and its rounding tolerance.

    Parameters
    ----------
    paper : Paper
        The printed numbers (Table 1's rows and X).
    pair : str
        Table 1's row label (one of :data:`PAIRS`).

    Returns
    -------
    residual : ndarray, shape (4, 4)
        ``AX − XB`` from the printed products, uncorrected (what the err column should print).
    tolerance : ndarray, shape (4, 4)
        Sum of the half-units of the printed err, AX and XB entries (0 on the homogeneous row).
    """
    k = _check_pair(pair)
    residual = ax_xb_residual(AX=paper.value("AX" + k), XB=paper.value("XB" + k))
    tolerance = paper.half_unit("err" + k) + paper.half_unit("AX" + k) + paper.half_unit("XB" + k)
    return residual, tolerance


def _xb_misprints(paper: Paper, k: str) -> list[Finding]:
    """XB's rotation block against R (pure-translation motions keep it), and the err entries it fed."""
    findings = []
    R_gripper2cam = paper.value("R")
    AX, XB, err = paper.value("AX" + k), paper.value("XB" + k), paper["err" + k]
    diff = np.abs(XB[:3, :3] - R_gripper2cam)
    for i, j in zip(*np.nonzero(diff > PRINTED_UNIT)):
        text = paper["XB" + k].entry_text((i, j))
        r_ij = float(R_gripper2cam[i, j])
        findings.append(Finding(
            where="XB" + k, index=[int(i), int(j)], printed=float(XB[i, j]), implied=r_ij,
            kind=classify_discrepancy(text, r_ij, 3),
            evidence=(f"for pure-translation motions XB's rotation block is X's R; {int((diff <= PRINTED_UNIT).sum())} of 9 "
                      f"entries of XB{k} equal R exactly, entry [{i}, {j}] prints {text} where R has {r_ij:.3f}"),
            verdict=f"a misprint in XB{k}[{i}, {j}]: {text} for {r_ij:.3f}",
            check="table1_consistency",
            numbers={"entries_equal_to_R": int((diff <= PRINTED_UNIT).sum())},
        ))
        recomputed = AX[i, j] - r_ij
        if abs(err.value[i, j] - (AX[i, j] - XB[i, j])) < 1e-9:
            findings.append(Finding(
                where="err" + k, index=[int(i), int(j)], printed=float(err.value[i, j]), implied=round_like_printed(recomputed),
                kind="arithmetic",
                evidence=f"err{k}[{i}, {j}] = {err.value[i, j]:.3f} = AX{k} − XB{k} with the misprinted {text}; with {r_ij:.3f} it is {recomputed:.3f}",
                verdict=f"the err column was computed from the misprinted XB{k}[{i}, {j}], so the typo was in the authors' data, not only in typesetting",
                check="table1_consistency",
                numbers={"xb_printed": float(XB[i, j]), "xb_implied": r_ij},
            ))
    return findings


def _camera_rotation(products: dict[str, Array]) -> float:
    """Rotation (rad) of the camera motion A = AX·X⁻¹ read back from printed products."""
    M_cam, _ = motions_from_products(AX=products["AX"], XB=products["XB"], T_gripper2cam=products["X"])
    return geodesic_angle(np.eye(3), M_cam[:3, :3])


def _rotating_camera(paper: Paper, k: str) -> list[Finding]:
    """AX's rotation block is that of M_cam times R; for a pure-translation M_gripper, M_cam cannot rotate."""
    AX = paper.value("AX" + k)
    products = {"AX": AX, "XB": paper.value("XB" + k), "X": paper.value("X")}
    angle = _camera_rotation(products)
    halves = {"AX": paper.half_unit("AX" + k), "X": paper.half_unit("X")}
    rounding = float(first_order_bound(_camera_rotation, products, halves))
    if angle <= rounding + MEASUREMENT_MARGIN:
        return []
    return [Finding(
        where="AX" + k, index=None, printed=np.round(AX[:3, :3], 3).tolist(), implied=np.round(paper.value("R"), 3).tolist(),
        kind="physics",
        evidence=(f"XB{k}'s rotation block is R, so the arm did not rotate; then A = X·B·X⁻¹ cannot rotate either, "
                  f"yet A = AX{k}·X⁻¹ is a rotation of {np.degrees(angle):.2f}°; the rounding of the printed AX{k} and X "
                  f"accounts for ≤ {np.degrees(rounding):.3f}°"),
        verdict=f"the camera measured a {np.degrees(angle):.1f}° rotation during a motion without rotation: the check's camera data show the same inconsistency as W1–W3",
        check="table1_consistency",
        measured=float(np.degrees(angle)), expected=0.0, tolerance=float(np.degrees(rounding + MEASUREMENT_MARGIN)), unit="deg",
        numbers={"rounding": float(np.degrees(rounding))},
    )]


def _err_entries(paper: Paper, k: str) -> list[Finding]:
    """Printed err entries that are not AX − XB within the rounding of the three printed numbers."""
    AX, XB, err = paper.value("AX" + k), paper.value("XB" + k), paper["err" + k]
    residual, tolerance = table1_residual(paper, k)
    findings = []
    for i, j in zip(*np.nonzero(np.abs(err.value - residual) > tolerance + 1e-12)):
        text = err.entry_text((i, j))
        tol = float(tolerance[i, j])
        findings.append(Finding(
            where="err" + k, index=[int(i), int(j)], printed=float(err.value[i, j]), implied=round_like_printed(residual[i, j]),
            kind=classify_discrepancy(text, float(residual[i, j]), 3),
            evidence=(f"AX{k}[{i}, {j}] − XB{k}[{i}, {j}] = {AX[i, j]:.3f} − ({XB[i, j]:.3f}) = {residual[i, j]:.3f}; "
                      f"printed {text}; rounding allows ±{tol:.4f}"),
            verdict=f"err{k}[{i}, {j}] is not AX{k} − XB{k}: printed {text}, implied {residual[i, j]:.3f}",
            check="table1_consistency",
            measured=float(err.value[i, j]), expected=float(residual[i, j]), tolerance=tol, unit="mm" if j == 3 else "",
        ))
    return findings


@cached_per_paper
def table1_consistency(paper: Paper) -> list[Finding]:
    """err = AX − XB entry by entry, and XB's rotation block against X's (cached per paper object).

    The Table 1 motions are the paper's translations (XB2's rotation block equals R in every
    entry), so XB = X·B keeps R as its rotation block; an entry that differs is a misprint.  For
    each pair, in order: XB's misprints (and the err entries computed from them), the camera's
    rotation during the arm's translation, then err against AX − XB.

    Parameters
    ----------
    paper : Paper
        The printed numbers: Table 1 and the X it was computed with.

    Returns
    -------
    list of Finding
        Misprints and inconsistencies of Table 1, pair by pair.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    findings: list[Finding] = []
    for k in PAIRS:
        findings += _xb_misprints(paper, k)
        findings += _rotating_camera(paper, k)
        findings += _err_entries(paper, k)
    return findings


def table1_corrections(paper: Paper) -> dict[str, Array]:
    """Table 1's printed products and err entries the audit corrects (symbol → corrected copy).

    Parameters
    ----------
    paper : Paper
        The printed numbers: Table 1's AX, XB and err of each pair.

    Returns
    -------
    dict of str to ndarray
        E.g. ``XB1`` (4, 4) with its entry [0, 0] corrected.
    """
    return corrected_values(paper, table1_consistency(paper))


def table1_products(paper: Paper, pair: str, *, corrected: bool = True) -> tuple[Array, Array]:
    """The printed (AX, XB) of row `pair`, each shape (4, 4), with the audit's corrections if `corrected`.

    The correction that matters is XB1[0, 0] = 0.622 (printed 0.682): the misprint alone fakes
    an arm rotation of several degrees.

    Parameters
    ----------
    paper : Paper
        The printed numbers (Table 1's rows and X).
    pair : str
        Table 1's row label (one of :data:`PAIRS`), whose printed products are returned.
    corrected : bool
        Apply :func:`table1_corrections` (False: as printed).

    Returns
    -------
    AX, XB : ndarray, shape (4, 4)
        ``M_cam·X`` and ``X·M_gripper`` as printed (mm).
    """
    k = _check_pair(pair)
    fixed = table1_corrections(paper) if corrected else {}
    return fixed.get("AX" + k, paper.value("AX" + k)), fixed.get("XB" + k, paper.value("XB" + k))


def table1_motions(paper: Paper, pair: str, *, corrected: bool = True) -> tuple[Array, Array]:
    """The motions behind row `pair`, read back with the printed X: ``(M_cam, M_gripper)``.

    ``M_cam = AX·X⁻¹`` (camera i → camera j) and ``M_gripper = X⁻¹·XB``
    (gripper i → gripper j), each shape (4, 4), rotation blocks projected to SO(3)
    (:func:`handeye.metrics.motions_from_products`).

    Parameters
    ----------
    paper : Paper
        The printed numbers: Table 1's AX and XB, and the X they were computed with.
    pair : str
        The row whose motions are read back (:data:`PAIRS`).
    corrected : bool
        Read them from the corrected products (False: as printed).

    Returns
    -------
    M_cam, M_gripper : ndarray, shape (4, 4)
        Camera motion and gripper motion, mm.
    """
    AX, XB = table1_products(paper, pair, corrected=corrected)
    return motions_from_products(AX=AX, XB=XB, T_gripper2cam=paper.value("X"))


def table1_gripper_moves(paper: Paper) -> list[Array]:
    """The arm's translations behind Table 1 (one per pair), each shape (3,), mm, gripper frame.

    The translation of ``M_gripper = X⁻¹·XB`` with the audit's corrections applied.

    Parameters
    ----------
    paper : Paper
        The printed numbers: Table 1's XB of each pair and the printed X.

    Returns
    -------
    list of ndarray, each shape (3,)
        In the order of :data:`PAIRS`, mm.
    """
    return [table1_motions(paper, k)[1][:3, 3].copy() for k in PAIRS]
