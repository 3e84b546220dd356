"""The printed text of a number: which slip (sign, one character, a moved decimal point) explains it.

:func:`classify_discrepancy` and :func:`describe_edit` name the slip between a printed entry and
the value a check implies; :func:`garbled_view_entries` finds view entries no measurement could
produce and reads them back by one-character edits of their text.
"""

from __future__ import annotations

import numpy as np

from ..data import Paper
from .findings import VIEWS, Finding

#: No entry of two views of one board during the protocol can differ by more than the arm's
#: size: the arm moves the camera tens of millimetres between views, and its reach is ~1.3 m.
MAX_VIEW_SPREAD_MM = 2000.0

#: A reading of a garbled entry is plausible if it lies within the views' moves (≤ 100 mm,
#: the paper's are 37 and 55 mm) of the other views' median.
PLAUSIBLE_MOVE_MM = 100.0

#: Characters a one-character edit of a printed number may insert or substitute.
NUMBER_ALPHABET = "0123456789.-"


def _fmt(x: float, decimals: int) -> str:
    return f"{x:.{decimals}f}"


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

    sign: the printed value is −implied at the printed precision; digits: the printed text, sign
    included, is one character away from the implied value's text, or shows the same digits with
    the decimal point moved; arithmetic: anything else (a sign and a digit change together count
    here, as no single slip explains them).

    Parameters
    ----------
    printed_text : str
        The entry as printed (``"-0.682"``).
    implied : float
        The value the other numbers imply for it.
    decimals : int
        Decimals the paper prints for this entry.

    Returns
    -------
    {"sign", "digits", "arithmetic"}
    """
    printed = float(printed_text)
    if printed != 0 and abs(printed + implied) <= 0.5 * 10.0**-decimals + 1e-12:
        return "sign"
    implied_text = _fmt(implied, decimals)
    same_sign = printed_text.startswith("-") == implied_text.startswith("-")
    if same_sign and (_single_edit(printed_text, implied_text)
                      or _digits(printed_text) == _digits(_fmt(implied, max(decimals, 3)).rstrip("0"))):
        return "digits"
    return "arithmetic"


def describe_edit(printed: str, implied: str) -> str:
    """Words for a one-character edit turning `printed` into `implied`, e.g. "'.' printed as '0'".

    Parameters
    ----------
    printed, implied : str
        The printed text and the implied value's text, one character edit apart.

    Returns
    -------
    str
        The edit in words, with the character's position (1-based).
    """
    if len(printed) == len(implied):
        i = next(k for k, (x, y) in enumerate(zip(printed, implied)) if x != y)
        return f"'{implied[i]}' printed as '{printed[i]}' (character {i + 1})"
    if len(printed) > len(implied):
        i = next((k for k in range(len(printed)) if printed[:k] + printed[k + 1:] == implied), 0)
        return f"an extra '{printed[i]}' printed (character {i + 1})"
    i = next((k for k in range(len(implied)) if implied[:k] + implied[k + 1:] == printed), 0)
    return f"'{implied[i]}' dropped (character {i + 1})"


def single_character_edits(text: str) -> set[str]:
    """Every number one character edit (from :data:`NUMBER_ALPHABET`) away from `text`, `text` excluded.

    Parameters
    ----------
    text : str
        A printed number.

    Returns
    -------
    set of str
        Insertions, deletions and substitutions of one character (not all of them parse as numbers).
    """
    out = set()
    for i in range(len(text) + 1):
        for c in NUMBER_ALPHABET:
            out.add(text[:i] + c + text[i:])  # insertion
        if i < len(text):
            out.add(text[:i] + text[i + 1:])  # deletion
            for c in NUMBER_ALPHABET:
                out.add(text[:i] + c + text[i + 1:])  # substitution
    numbers = set()
    for s in out:
        try:
            float(s)
        except ValueError:
            continue
        numbers.add(s)
    numbers.discard(text)
    return numbers


def garbled_view_entries(paper: Paper) -> list[Finding]:
    """Translation entries of W1–W3 that lie farther from the other views than the arm could move them.

    For such an entry every one-character edit of its text is tried; the readings within
    :data:`PLAUSIBLE_MOVE_MM` of the other views are kept, and one printed verbatim elsewhere in the
    paper is preferred (else the nearest).  Limitation: a sign error in a translation entry of a
    view near the optical axis (tens of mm) stays within the arm's moves and is not flagged here.

    Numbers: `measured` is the entry's distance (mm) from the other views' median; ``numbers``
    holds ``others_mm`` (that entry in the other views) and ``readings_mm`` (the plausible
    readings, nearest first).

    Parameters
    ----------
    paper : Paper
        The printed numbers: W1–W3 as printed text, and every other printed number (for verbatim matches).

    Returns
    -------
    list of Finding
        One per garbled entry, with its most plausible reading.
    """
    findings = []
    printed_elsewhere = {(q.name, i): t for q in paper.quantities.values() if not q.is_matrix for i, t in enumerate(q.text)}
    for name in VIEWS:
        q = paper[name]
        others_names = [o for o in VIEWS if o != name]
        for row in range(3):
            others = [float(paper.value(o)[row, 3]) for o in others_names]
            v = float(q.value[row, 3])
            # the median of all views is robust to one garbled view; readings are judged against the others
            if abs(v - float(np.median(others + [v]))) <= MAX_VIEW_SPREAD_MM:
                continue
            ref = float(np.median(others))
            text = q.entry_text((row, 3))
            plausible = sorted((e for e in single_character_edits(text) if abs(float(e) - ref) <= PLAUSIBLE_MOVE_MM),
                               key=lambda e: (abs(float(e) - ref), e))  # ties by text: no set order
            numbers = {"others_mm": others, "readings_mm": [float(e) for e in plausible]}
            where_from = (f"'{text}' is {abs(v - ref):.0f} mm from the same entry of {', '.join(others_names)} "
                          f"({', '.join(f'{x:g}' for x in others)}), more than the arm could move")
            common = dict(where=name, index=[row, 3], printed=v, kind="digits", check="garbled_view_entries",
                          measured=abs(v - ref), unit="mm", numbers=numbers)
            if not plausible:
                findings.append(Finding(
                    implied=None, **common,
                    evidence=f"{where_from}; no one-character edit comes within {PLAUSIBLE_MOVE_MM:.0f} mm of them",
                    verdict=f"{name}[{row}, 3] is garbled and cannot be read back"))
                continue
            confirmed = [e for e in plausible if e in printed_elsewhere.values()]
            best = min(confirmed or plausible, key=lambda e: (abs(float(e) - ref), e))
            confirm = [f"{src} entry {i} prints {t}" for (src, i), t in printed_elsewhere.items() if t == best]
            confirmed_by = [[src, i] for (src, i), t in printed_elsewhere.items() if t == best]
            findings.append(Finding(
                implied=float(best), **common, confirmed_by=confirmed_by,
                evidence=(f"{where_from}; the one-character edits of the text within {PLAUSIBLE_MOVE_MM:.0f} mm of them are "
                          f"{', '.join(plausible)}"
                          + (f"; {', '.join(confirm)}" if confirm else "; none is printed elsewhere, so the nearest is taken")),
                verdict=f"a typesetting error: '{text}' stands for {best} mm ({describe_edit(text, best)}); the reproduction uses {best}",
            ))
    return findings
