"""nbval settings for the notebooks: stderr (warnings carry a per-run ipykernel path) is not compared, and every
notebook cell counts as slow (``pytest -m "not slow"`` runs the unit tests alone, in well under a minute).

A cell tagged ``last-digit`` shows numbers that come through rendered images, detection or numerical optimisation,
each printed at a precision its cross-machine difference stays below (docs/reproducibility.md derives them from the
sensitivities).  Such a number can still round the other way on another machine, so nbval compares these cells with
every printed number allowed to differ by one unit in its last printed digit — exactly a rounding flip — and
everything else (text, integers, the number of numbers) exact.
"""

import re

import pytest

#: The tag of a cell whose numbers may differ by one unit in their last printed digit.
LAST_DIGIT_TAG = "last-digit"
#: A printed number (not the digits inside a name such as W1 or DICT_5X5_100).
_NUMBER = re.compile(r"(?<![\w.])[-−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def pytest_collectstart(collector):
    if getattr(collector, "skip_compare", None) is not None:
        collector.skip_compare = collector.skip_compare + ("stderr",)


def _unit(token: str) -> float:
    """One unit in the last printed digit of `token` ("1.25" → 0.01, "3e-5" → 1e-5, "12" → 1)."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (int(exponent or 0) - decimals)


def _is_decimal(token: str) -> bool:
    """A number printed with a decimal point or an exponent; integers (counts, indices) must match exactly."""
    return "." in token or "e" in token.lower()


def _value(token: str) -> float:
    return float(token.replace("−", "-"))


def within_last_digit(test: str, ref: str) -> bool:
    """True if `test` is `ref` up to spacing and up to one unit in the last printed digit of each number.

    Both numbers must be printed to the same digit (a fixed format: numpy's trailing-zero stripping is not one);
    integers (counts, indices, image numbers) and the digits in names must agree exactly.
    """
    t_nums, r_nums = _NUMBER.findall(test), _NUMBER.findall(ref)
    t_text, r_text = (" ".join(_NUMBER.sub(" # ", s).split()) for s in (test, ref))  # spacing around numbers: alignment
    if t_text != r_text or len(t_nums) != len(r_nums):
        return False
    return all(a == b or (_is_decimal(a) and _unit(a) == _unit(b) and abs(_value(a) - _value(b)) <= _unit(a) * (1 + 1e-9))
               for a, b in zip(t_nums, r_nums))


def _reconcile(test_outputs, ref_outputs):
    """`test_outputs`, where a text agrees with the stored one to the last digit, given the stored text (in place)."""
    for t, r in zip(test_outputs, ref_outputs):
        if t.get("output_type") != r.get("output_type") or t.get("name") != r.get("name"):
            continue
        if "text" in t and "text" in r and within_last_digit(t["text"], r["text"]):
            t["text"] = r["text"]
        for key in set(t.get("data", {})) & set(r.get("data", {})):
            if key.startswith("text/") and within_last_digit(t["data"][key], r["data"][key]):
                t["data"][key] = r["data"][key]
    return test_outputs, ref_outputs


def pytest_collection_modifyitems(items):
    for item in items:
        if str(item.fspath).endswith(".ipynb"):
            item.add_marker(pytest.mark.slow)
            cell = getattr(item, "cell", None)
            if cell is not None and LAST_DIGIT_TAG in cell.get("metadata", {}).get("tags", []):
                compare = item.compare_outputs
                item.compare_outputs = lambda test, ref, skip_compare=None, _compare=compare: _compare(*_reconcile(test, ref), skip_compare)
