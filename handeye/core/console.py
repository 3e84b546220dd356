"""What the console shows: one progress bar, and text that fits :data:`WIDTH` columns.

* :func:`progress_bar` — ``tqdm`` on stderr, and only when stderr is a terminal.  Every loop that shows
  progress (the Monte Carlo trials, the study's cells, ``calibrate``'s stages) goes through it, so that a
  log redirected to a file or a pipe never receives the bar's carriage-return lines, and a caller's
  ``enabled=False`` (``--quiet``) turns it off everywhere;
* :func:`fit_width` — every report's last step: a line longer than :data:`WIDTH` is wrapped at spaces
  (never cut), its continuation indented under its first word.  Tables are laid out to fit; prose wraps.
"""

from __future__ import annotations

import re
import sys
import textwrap
from collections.abc import Iterable
from typing import Any


def stderr_is_terminal() -> bool:
    """Whether ``sys.stderr`` (as it is now, e.g. replaced by a test) is an interactive terminal.

    Returns
    -------
    bool
        True for a TTY; False for a file, a pipe or an object without ``isatty``.
    """
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty and isatty())
    except (ValueError, OSError):  # a closed or detached stream
        return False


def progress_bar(iterable: Iterable | None = None, *, desc: str, total: int | None = None, unit: str = "it", enabled: bool = True,
                 leave: bool = False) -> Any:
    """A ``tqdm`` bar over `iterable` (or a manual one of `total` steps) on stderr; disabled unless `enabled` and stderr is a terminal.

    Parameters
    ----------
    iterable : iterable, optional
        What to iterate over (``None``: a manual bar, advanced with ``update``).
    desc : str
        The bar's label.
    total : int, optional
        The number of steps (default: ``len(iterable)`` when it has one).
    unit : str
        What one step is ("trial", "cell", "step").
    enabled : bool
        False turns the bar off whatever the terminal (``--quiet``).
    leave : bool
        Keep the finished bar on screen.

    Returns
    -------
    tqdm.tqdm
        A disabled bar is still iterable and accepts ``update`` / ``set_postfix_str``; it writes nothing.
    """
    from tqdm import tqdm

    return tqdm(iterable, desc=desc, total=total, unit=unit, leave=leave, file=sys.stderr,
                disable=not (enabled and stderr_is_terminal()), dynamic_ncols=True)


#: Columns of the console reports (the tables are laid out to fit; longer prose lines are wrapped).
WIDTH = 100


#: A number and the unit after it (kept together when a line is wrapped).
_NUMBER_UNIT = re.compile(r"(\d) (?=(?:%|°|mm|px|deg|s|m)(?![A-Za-z]))")


def fit_width(text: str, width: int = WIDTH) -> str:
    """`text` with every line longer than `width` wrapped at spaces, continuations indented 2 more than the line.

    A line's leading spaces (and a list marker such as ``"12. "`` or ``"- "``) set the continuation's indent;
    a single word longer than the width is left whole rather than cut, and a number stays on the line of its
    unit (``99.9 %``, ``3.2 mm``).

    Parameters
    ----------
    text : str
        One or more lines of a report.
    width : int
        Largest line length, characters (:data:`WIDTH`, 100).

    Returns
    -------
    text : str
        The wrapped text (lines within `width` unchanged).
    """
    out = []
    for line in text.split("\n"):
        if len(line) <= width:
            out.append(line)
            continue
        indent = re.match(r" *", line).group()
        marker = re.match(r" *(\d+\.|[-•*]) ", line)
        hang = " " * (len(marker.group()) if marker else len(indent) + 2)
        glued = _NUMBER_UNIT.sub("\\1\N{NO-BREAK SPACE}", line[len(indent):])  # textwrap breaks at ASCII spaces only
        out.extend(part.replace("\N{NO-BREAK SPACE}", " ")
                   for part in textwrap.wrap(glued, width=width, initial_indent=indent, subsequent_indent=hang,
                                             break_long_words=False, break_on_hyphens=False))
    return "\n".join(out)


__all__ = ["WIDTH", "fit_width", "progress_bar", "stderr_is_terminal"]
