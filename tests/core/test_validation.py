import numpy as np
import pytest

import handeye as he


def test_check_array_names_argument_shape_and_arrival():
    with pytest.raises(ValueError, match=r"`W1`: expected shape \(4, 4\), got an array of shape \(3, 4\)"):
        he.check_array(np.zeros((3, 4)), "W1", (4, 4))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_check_array_refuses_non_finite(bad):
    v = np.array([1.0, bad, 3.0])
    with pytest.raises(ValueError, match=r"`p_base`: expected finite values, got .* at index \[1\]"):
        he.check_vector(v, "p_base")


def test_check_array_refuses_non_numeric():
    with pytest.raises(ValueError, match="`t`: expected a numeric array"):
        he.check_vector(["a", "b", "c"], "t")


def test_zero_vector_refused_when_nonzero_required():
    with pytest.raises(ValueError, match=r"`u_cam`: expected a non-zero vector, got \[0.0, 0.0, 0.0\]"):
        he.check_unit_vector([0, 0, 0], "u_cam")


def test_check_rotation_accepts_rotation_and_returns_float64(rng):
    out = he.check_rotation([[0, 1, 0], [1, 0, 0], [0, 0, -1]], "R_base2gripper")  # ints in, floats out
    assert out.dtype == np.float64
    R = he.synthetic.random_rotation(rng)
    np.testing.assert_array_equal(he.check_rotation(R, "R"), R)


def test_check_rotation_refuses_rotation_vector():
    with pytest.raises(ValueError, match=r"`R_cam2gripper`: expected a 3 × 3 rotation matrix, got an array of shape \(3,\) \(a rotation vector\?"):
        he.check_rotation([0.1, 0.2, 0.3], "R_cam2gripper")


def test_check_rotation_refuses_non_orthonormal(paper):
    with pytest.raises(ValueError, match=r"`R`: expected a rotation matrix with orthonormal columns .* got max \|RᵀR − I\| = 0.18"):
        he.check_rotation(paper.value("R"), "R")


def test_check_rotation_refuses_reflection():
    with pytest.raises(ValueError, match=r"`R_gripper2cam`: expected a rotation matrix with det = \+1, got det = -1 \(det − 1 = -2\)"):
        he.check_rotation(np.diag([1.0, 1.0, -1.0]), "R_gripper2cam")


def test_check_transform_last_row_and_rotation_block(rng):
    T = he.synthetic.random_transform(rng)
    np.testing.assert_array_equal(he.check_transform(T, "T"), T)
    bad = T.copy()
    bad[3, 0] = 0.5
    with pytest.raises(ValueError, match=r"`T_gripper2base`: expected last row \[0, 0, 0, 1\], got \[0.5, 0.0, 0.0, 1.0\]"):
        he.check_transform(bad, "T_gripper2base")
    bad = T.copy()
    bad[:3, :3] *= 1.01
    with pytest.raises(ValueError, match=r"`T_x\[:3, :3\]`: expected a rotation matrix with orthonormal"):
        he.check_transform(bad, "T_x")


def test_check_transforms_names_the_bad_element(rng):
    Ts = np.stack([he.synthetic.random_transform(rng) for _ in range(3)])
    Ts[2, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"`Ts_gripper2base`: expected finite values"):
        he.check_transforms(Ts, "Ts_gripper2base")
    Ts[2, 0, 0] = 5.0
    with pytest.raises(ValueError, match=r"`Ts_gripper2base\[2\]\[:3, :3\]`"):
        he.check_transforms(Ts, "Ts_gripper2base")


def _one_by_one(Ts, name, atol):
    """check_transforms as it was before the stack was checked at once (issue 19 item 6): each entry alone."""
    arr = he.check_array(Ts, name, (None, 4, 4))
    for i, T in enumerate(arr):
        he.check_transform(T, f"{name}[{i}]", atol=atol)
    return arr


def _spoil(kind):
    """A stack of 5 rigid transforms with entries spoiled by `kind` (entries 1 and 3 where two are spoiled)."""
    def spoil(Ts):
        if kind == "last-row":
            Ts[3, 3, 0] = 0.5
        elif kind == "last-row-just-beyond":
            Ts[3, 3, 3] = 1.0 + 2e-5
        elif kind == "scaled":
            Ts[3, :3, :3] *= 1.01
        elif kind == "reflection":
            Ts[3, :3, 0] *= -1.0
        elif kind == "two-bad":  # the first one is named, whatever its fault
            Ts[1, :3, :3] *= 1.01
            Ts[3, 3, 0] = 0.5
        elif kind == "last-row-then-rotation":  # one entry, two faults: the last row is named first, as before
            Ts[3, 3, 0] = 0.5
            Ts[3, :3, :3] *= 1.01
        elif kind == "within-tolerance":  # accepted, as before
            Ts[3, :3, :3] *= 1.0 + 2e-6
        return Ts
    return spoil


@pytest.mark.parametrize("kind", ["last-row", "last-row-just-beyond", "scaled", "reflection", "two-bad", "last-row-then-rotation",
                                  "within-tolerance"])
@pytest.mark.parametrize("atol", [he.validation.ROTATION_ATOL, he.validation.POSE_ATOL])
def test_check_transforms_at_once_gives_the_one_by_one_verdict(rng, kind, atol):
    Ts = _spoil(kind)(np.stack([he.synthetic.random_transform(rng) for _ in range(5)]))
    try:
        expected = _one_by_one(Ts, "Ts_gripper2base", atol)
    except ValueError as exc:
        with pytest.raises(ValueError) as info:
            he.check_transforms(Ts, "Ts_gripper2base", atol=atol)
        assert str(info.value) == str(exc)
    else:
        np.testing.assert_array_equal(he.check_transforms(Ts, "Ts_gripper2base", atol=atol), expected)


def test_check_transforms_accepts_an_empty_stack():
    assert he.check_transforms(np.zeros((0, 4, 4)), "Ts").shape == (0, 4, 4)


@pytest.mark.parametrize("v", [[0.0, 1.0, 0.0], [0.0, -2.0, 0.0], [1e-3, 1.0, 0.0]])
def test_parallel_directions_are_degenerate(v):
    with pytest.raises(he.DegenerateMotionError, match=r"`a` and `a2`: expected two non-parallel translation directions") as info:
        he.check_not_parallel([0.0, 1.0, 0.0], v, ("a", "a2"))
    assert isinstance(info.value, ValueError)


def test_non_parallel_directions_pass():
    he.check_not_parallel([0.0, 1.0, 0.0], [0.1, 1.0, 0.0], ("a", "a2"))  # 5.7° apart: accepted


@pytest.mark.parametrize("bad", ["abc", [[1, 2], [3]], {}])
def test_non_numeric_input_is_a_named_value_error(bad):
    with pytest.raises(ValueError, match="`R_x`: expected a numeric"):
        he.check_rotation(bad, "R_x")
    with pytest.raises(ValueError, match="`v`: expected a numeric array"):
        he.check_vector(bad, "v")


def test_unit_vector_of_huge_components_is_not_zero():
    np.testing.assert_allclose(he.check_unit_vector([1e200, 1e200, 0.0], "u"), [2**-0.5, 2**-0.5, 0.0], atol=1e-15, rtol=0)
    with pytest.raises(he.DegenerateMotionError):
        he.check_not_parallel([1e200, 0, 0], [2e200, 1e180, 0], ("a", "a2"))


def test_the_pose_tolerance_is_written_once():
    """Every pose check reads validation.POSE_ATOL; a typed copy would drift from it (issue 18: one table of tolerances)."""
    from pathlib import Path

    import handeye
    from handeye.core.validation import POSE_ATOL

    assert POSE_ATOL == 1e-5
    root = Path(handeye.__file__).parent
    copies = [f"{p.relative_to(root)}:{k}" for p in root.rglob("*.py") if p.name != "validation.py"
              for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if "atol=1e-5" in line.replace(" ", "")]
    assert copies == []
