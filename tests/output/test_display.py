import numpy as np
import pytest

from handeye.output import display, figures
from handeye.world.scene import paper_scene


def test_show_rounds_and_removes_negative_zero():
    out = display.show([[-0.00001, 1.23456]], 3)
    assert out.tolist() == [[0.0, 1.235]] and not np.signbit(out[0, 0])


def test_a_figure_is_shown_as_a_deterministic_png_with_a_readable_text_form():
    scene = paper_scene(distortion=True)
    a, b = display.show_figure(figures.figure_arm(scene)), display.show_figure(figures.figure_arm(scene))
    assert a._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n" and a._repr_png_() == b._repr_png_()
    assert repr(a).startswith("[figure: Figure 2") and "Figure size" not in repr(a)


def test_fixed_prints_every_entry_to_its_column_decimals_without_negative_zero():
    M = [[0.69144, -0.00001, -287.60594], [1.0, 2.5, 1.0]]
    assert display.fixed(M, [3, 3, 1]) == "[[0.691  0.000  -287.6]\n [1.000  2.500     1.0]]"
    assert display.fixed([1.5, -0.00001], 3) == "[1.500  0.000]"
    with pytest.raises(ValueError, match="`decimals`: expected one number or one per column \\(3\\), got 2"):
        display.fixed(M, [3, 1])


@pytest.mark.parametrize("sensitivity, decimals", [(540.0, 1), (100.0, 2), (40.0, 2), (5.0, 3), (1e-3, 4), (1e5, 0)])
def test_decimals_for_shows_the_finest_step_above_the_cross_machine_difference(sensitivity, decimals):
    d = display.decimals_for(sensitivity)
    assert d == decimals
    step = sensitivity * display.CROSS_MACHINE_CORNER_PX
    assert d == 0 or d == 4 or 10.0 ** -d >= step > 10.0 ** -(d + 1)


def test_decimals_for_refuses_a_sensitivity_that_is_not_positive():
    with pytest.raises(ValueError, match="`sensitivity_per_px`: expected a finite number > 0, got 0.0"):
        display.decimals_for(0.0)
