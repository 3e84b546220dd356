"""The notebooks' comparison of a cell tagged ``last-digit`` (notebooks/conftest.py): every printed number may differ
by one unit in its last printed digit (a rounding flip), and nothing else may differ."""

import importlib.util
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def nbconf():
    spec = importlib.util.spec_from_file_location("notebooks_conftest", ROOT / "notebooks" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("test, ref", [
    ("X: -287.61 mm", "X: -287.60 mm"),                  # a rounding flip
    ("[ 0.691  -0.719]", "[0.691 -0.719]"),               # column alignment
    ("<td>1334.08</td>", "<td>1334.09</td>"),             # pandas' HTML
    ("error 0.000°", "error -0.001°"),
    ("within 1e-09 of 0.155", "within 1e-09 of 0.156"),
])
def test_a_rounding_flip_passes(nbconf, test, ref):
    assert nbconf.within_last_digit(test, ref)


@pytest.mark.parametrize("test, ref", [
    ("X: -287.62 mm", "X: -287.60 mm"),                  # two units: more than a flip
    ("X: -287.6 mm", "X: -287.60 mm"),                   # another format
    ("X: -287.60 mm", "Y: -287.60 mm"),                  # other text
    ("[0.691 -0.719]", "[0.691 -0.719 1.0]"),             # a number more
    ("error 8.1 mm", "error 8.1 deg"),
    ("W2 (position B)", "W1 (position B)"),              # digits in a name
    ("14 of 15 views used", "15 of 15 views used"),      # a count
])
def test_anything_else_fails(nbconf, test, ref):
    assert not nbconf.within_last_digit(test, ref)


def test_only_texts_that_agree_to_the_last_digit_take_the_stored_text(nbconf):
    ref = [nbformat.v4.new_output("stream", name="stdout", text="t = 8.13 mm\n"),
           nbformat.v4.new_output("execute_result", data={"text/plain": "1.25", "text/html": "<b>1.25</b>"}, execution_count=1)]
    test = [nbformat.v4.new_output("stream", name="stdout", text="t = 8.12 mm\n"),
            nbformat.v4.new_output("execute_result", data={"text/plain": "1.26", "text/html": "<b>1.28</b>"}, execution_count=1)]
    nbconf._reconcile(test, ref)
    assert test[0]["text"] == "t = 8.13 mm\n" and test[1]["data"]["text/plain"] == "1.25"
    assert test[1]["data"]["text/html"] == "<b>1.28</b>"  # three units off: left for nbval to report
