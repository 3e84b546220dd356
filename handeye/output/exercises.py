"""Self-checks for the notebooks' exercises.

An exercise cell asks the student for a value (``answer = ...``); the check cell compares it with
what the library computes and prints one line: ``correct`` or ``not yet`` with a hint. The expected
value is always computed by the library in the check cell, never typed in.

>>> from handeye.output.exercises import check
>>> check(3.0, expected=3.0 + 1e-9, name="x")
x: correct (3 within 1e-06 of 3)
True
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

_UNANSWERED = (None, Ellipsis)


def _fmt(x: np.ndarray) -> str:
    if x.size == 1:
        return f"{float(x.reshape(-1)[0]):.4g}"
    return np.array2string(np.round(x, 4) + 0.0, separator=", ")


def check(
    answer: ArrayLike | None,
    *,
    expected: ArrayLike,
    name: str = "answer",
    atol: float = 1e-6,
    rtol: float = 0.0,
    hint: str = "",
) -> bool:
    """Print whether `answer` agrees with `expected` and return that as a bool.

    Parameters
    ----------
    answer : array_like or None
        The student's value; ``None`` or ``...`` (not answered yet) prints a reminder.
    expected : array_like
        The value the library computes (same shape as `answer`).
    name : str
        What the answer is, for the printed line.
    atol, rtol : float
        Agreement when ``|answer - expected| <= atol + rtol * |expected|`` for every entry. Say in
        the exercise why the tolerance is what it is (e.g. "to 0.1°: you read it off a plot").
    hint : str
        Printed after ``not yet``.

    Returns
    -------
    bool
        True when the answer agrees.
    """
    if atol < 0 or rtol < 0:
        raise ValueError(f"atol and rtol must be >= 0; got atol={atol}, rtol={rtol}")
    if any(answer is u for u in _UNANSWERED):
        print(f"{name}: not answered yet (replace the ... with your value)")
        return False
    got = np.asarray(answer, dtype=float)
    want = np.asarray(expected, dtype=float)
    if got.shape != want.shape:
        print(f"{name}: not yet: expected an array of shape {want.shape}, got shape {got.shape}")
        return False
    ok = bool(np.all(np.abs(got - want) <= atol + rtol * np.abs(want)))
    tol = f"{atol:g}" if rtol == 0 else f"{atol:g} + {rtol:g}·|expected|"
    if ok:
        print(f"{name}: correct ({_fmt(got)} within {tol} of {_fmt(want)})")
    else:
        print(f"{name}: not yet: {_fmt(got)} is not within {tol} of the library's value" + (f". {hint}" if hint else ""))
    return ok


def check_choice(answer: object, *, expected: object, name: str = "answer", hint: str = "") -> bool:
    """Print whether a categorical `answer` (a method name, a sign, True/False) equals `expected`.

    Parameters
    ----------
    answer : object
        The reader's answer; ``...`` (not answered yet) is said so, not marked wrong.
    expected : object
        The right answer.
    name : str
        What the answer is called in the printed line.
    hint : str
        Added to the line when the answer is wrong.

    Returns
    -------
    bool
        Whether the answer is right.
    """
    if any(answer is u for u in _UNANSWERED):
        print(f"{name}: not answered yet (replace the ... with your choice)")
        return False
    ok = answer == expected
    print(f"{name}: correct" if ok else f"{name}: not yet: {answer!r} is not it" + (f". {hint}" if hint else ""))
    return bool(ok)
