import numpy as np
import pytest

from handeye.output.exercises import check, check_choice


def test_check_correct_and_wrong(capsys):
    assert check(1.0, expected=1.0 + 1e-9, name="x")
    assert "x: correct" in capsys.readouterr().out
    assert not check(1.1, expected=1.0, name="x", atol=0.05, hint="look again")
    out = capsys.readouterr().out
    assert "not yet" in out and "look again" in out


def test_check_unanswered_and_shape(capsys):
    assert not check(..., expected=1.0)
    assert "not answered" in capsys.readouterr().out
    assert not check([1.0, 2.0], expected=np.zeros(3))
    assert "shape (3,)" in capsys.readouterr().out


def test_check_relative_tolerance():
    assert check(105.0, expected=100.0, atol=0.0, rtol=0.06)
    assert not check(107.0, expected=100.0, atol=0.0, rtol=0.06)


def test_check_rejects_negative_tolerance():
    with pytest.raises(ValueError, match="atol"):
        check(1.0, expected=1.0, atol=-1.0)


def test_check_choice(capsys):
    assert check_choice("park", expected="park")
    assert not check_choice("tsai", expected="park")
    assert not check_choice(None, expected="park")
