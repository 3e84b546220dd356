"""The errata audit: systematic checks of the printed numbers, each finding with its evidence.

No finding is typed in.  Each check runs over every quantity it applies to and reports what it
finds: where, what is printed, what is implied, the kind of error
(``sign | digits | label | arithmetic | physics | units``), the evidence in words and in numbers
(:class:`Finding`), and a verdict.  :func:`run_audit` holds the order of the checks:

1. :func:`garbled_view_entries` (:mod:`.text`) and :func:`single_entry_corrections`
   (:mod:`.repairs`): single printed entries, whose repairs become the corrected inputs
   (:func:`corrections`, cached per paper, used by the scene, the figures and the study);
2. :func:`fixed_camera_rotation`, :func:`perpendicular_shifts` (:mod:`.physics`): what a pure
   translation of the arm implies for the views;
3. :func:`table1_consistency` (:mod:`.table1`): the AX = XB check, with the read-back of its
   motions (:func:`table1_motions`, :func:`table1_gripper_moves`);
4. :func:`text_claims` (:mod:`.claims`): the text's labels, equation references and units.
"""

from __future__ import annotations

from ..data import Paper
from ..procedure import input_values
from .claims import CLAIM_CHECKS, EQUATION_INPUTS, ClaimContext, claim_context, claimed_table1_maxima, text_claims
from .findings import MEASUREMENT_MARGIN, VIEWS, Finding, cached_per_paper, round_like_printed
from .physics import fixed_camera_rotation, perpendicular_shifts
from .repairs import ROTATION_BLOCKS, confirming_entries, corrected_values, corrections, entry_findings, single_entry_corrections
from .table1 import (
    PAIRS,
    table1_consistency,
    table1_corrections,
    table1_gripper_moves,
    table1_motions,
    table1_products,
    table1_residual,
)
from .text import MAX_VIEW_SPREAD_MM, PLAUSIBLE_MOVE_MM, classify_discrepancy, describe_edit, garbled_view_entries, single_character_edits

__all__ = [
    "run_audit", "Finding", "VIEWS", "MEASUREMENT_MARGIN",
    "classify_discrepancy", "describe_edit", "single_character_edits", "garbled_view_entries", "MAX_VIEW_SPREAD_MM",
    "PLAUSIBLE_MOVE_MM",
    "ROTATION_BLOCKS", "single_entry_corrections", "corrected_values", "entry_findings", "corrections", "confirming_entries",
    "fixed_camera_rotation", "perpendicular_shifts",
    "PAIRS", "table1_consistency", "table1_corrections", "table1_products", "table1_motions", "table1_gripper_moves",
    "table1_residual",
    "EQUATION_INPUTS", "CLAIM_CHECKS", "ClaimContext", "claim_context", "text_claims", "claimed_table1_maxima",
    "cached_per_paper", "round_like_printed",
]


def run_audit(paper: Paper) -> list[Finding]:
    """Every finding of the audit, in the order of the checks (see the module docstring).

    The physics checks and the claims see the inputs with the single-entry repairs applied;
    Table 1 is audited as printed.

    Parameters
    ----------
    paper : Paper
        The printed numbers (:func:`handeye.paper.load_paper`).

    Returns
    -------
    list of Finding
        Garbled entries and their repairs, Table 1's consistency, the physics checks, then the text's claims.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    entries = entry_findings(paper)
    values = input_values(paper, corrected_values(paper, entries))
    findings = list(entries)
    findings += fixed_camera_rotation(paper, values)
    findings += perpendicular_shifts(paper, values)
    findings += table1_consistency(paper)
    findings += text_claims(paper, values, used=confirming_entries(entries))
    return findings
