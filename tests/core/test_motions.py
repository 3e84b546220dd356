"""One tolerance and one test for "the motions are pure translations" (issue 18, item 6)."""

import io
import tokenize
from pathlib import Path

import numpy as np
import pytest

import handeye as he
from handeye.core.motions import PURE_TRANSLATION_TOL_RAD, is_pure_translation, is_translation, pose_pair_angles

PACKAGE = Path(he.__file__).parent


def _poses(angles_deg, axis=(0.0, 0.0, 1.0)):
    """Gripper poses rotated by `angles_deg` about `axis` and translated apart (mm)."""
    axis = np.asarray(axis) / np.linalg.norm(axis)
    return np.stack([he.transform_from(R=he.matrix_from_rotvec(np.radians(a) * axis), t=[400.0 + 37 * k, 55.0 * k, 300.0])
                     for k, a in enumerate(angles_deg)])


def test_the_tolerance_is_half_a_degree_and_the_boundary_is_kept():
    tol_deg = np.degrees(PURE_TRANSLATION_TOL_RAD)
    assert tol_deg == pytest.approx(0.5, abs=1e-12)
    assert is_pure_translation(_poses([0.0, 0.0, tol_deg * 0.999]))
    assert not is_pure_translation(_poses([0.0, 0.0, tol_deg * 1.001]))
    assert is_translation(PURE_TRANSLATION_TOL_RAD) and not is_translation(np.nextafter(PURE_TRANSLATION_TOL_RAD, 1.0))
    assert is_translation(np.array([0.0, 1.0])).tolist() == [True, False]


def test_every_pair_counts_not_only_pairs_with_the_first_pose():
    # each pose is within 0.3° of the first, but poses 1 and 2 differ by 0.6°: not one orientation
    Gs = _poses([0.0, 0.3, -0.3])
    assert not is_pure_translation(Gs)
    assert not is_pure_translation(Gs[[1, 0, 2]])  # the order of the poses does not matter
    i, j, angles = pose_pair_angles(Gs)
    assert (i.tolist(), j.tolist()) == ([0, 0, 1], [1, 2, 2])
    np.testing.assert_allclose(np.degrees(angles), [0.3, 0.3, 0.6], rtol=0, atol=1e-12)
    assert is_pure_translation(Gs[:1])


def test_every_user_of_the_test_agrees_on_either_side_of_the_tolerance():
    """Observability, the full model's touch, ba_full's support and the translation estimators' refusal."""
    from dataclasses import replace

    from handeye.calibration.full_model import default_touches
    from handeye.calibration.observability import observability_report
    from handeye.experiments.designs import supported_methods, translation_design
    from handeye.world.scene import paper_scene

    design = translation_design(paper_scene(), 3)
    for scale, pure in ((0.9, True), (1.1, False)):
        Gs = design.Ts_gripper2base.copy()
        Gs[2] = Gs[2] @ he.transform_from(R=he.matrix_from_rotvec([0.0, 0.0, scale * PURE_TRANSLATION_TOL_RAD]), t=np.zeros(3))
        tilted = replace(design, Ts_gripper2base=Gs)
        assert is_pure_translation(Gs) is pure
        assert (observability_report(Ts_gripper2base=Gs).classification in ("coplanar_translations", "pure_translations")) is pure
        assert default_touches(Gs) == int(pure)
        assert supported_methods(tilted)["ba_full"][0] is pure
        kw = dict(Ts_gripper2base=Gs, Ts_target2cam=tilted.Ts_target2cam, p_base_touched=tilted.T_target2base[:3, 3])
        if pure:
            he.estimate_x("procrustes", **kw)
        else:
            with pytest.raises(he.DegenerateMotionError, match=r"expected pure translations, got pose 2 rotated by 0\.55° from pose 0"):
                he.estimate_x("procrustes", **kw)


def _logical_lines(path: Path):
    """The NUMBER and NAME tokens of each logical line of a Python file (comments and strings left out)."""
    line: list[str] = []
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline):
        if tok.type == tokenize.NEWLINE:
            yield line
            line = []
        elif tok.type in (tokenize.NUMBER, tokenize.NAME, tokenize.OP):
            line.append(tok.string)
    yield line


def test_the_tolerance_is_written_once():
    """A second ``radians(0.5)`` (or ``deg2rad(0.5)``) in the package source fails here: import the constant."""
    home = PACKAGE / "core" / "motions.py"
    copies = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for toks in _logical_lines(path):
            for k in range(len(toks) - 2):
                if toks[k] in ("radians", "deg2rad") and toks[k + 1] == "(" and toks[k + 2] in ("0.5", ".5"):
                    copies.append(str(path.relative_to(PACKAGE)))
    assert copies == [str(home.relative_to(PACKAGE))]
