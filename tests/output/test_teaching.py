"""handeye.output.teaching: the planted sign error is found again; messages are grouped once each."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handeye.output.teaching import MIN_FLIP, group_by_message, random_sign_flip, sign_error_entry


def test_sign_error_found_for_random_rotations():
    # every planted flip of an entry >= MIN_FLIP must be recovered exactly (no tolerance: an index)
    rng = np.random.default_rng(11)
    for _ in range(200):
        R = Rotation.random(random_state=rng).as_matrix()
        bad = random_sign_flip(R, rng=rng)
        (i, j), = np.argwhere(bad != R)
        assert sign_error_entry(bad) == (i, j)
        assert abs(R[i, j]) >= MIN_FLIP


def test_transform_keeps_translation():
    rng = np.random.default_rng(3)
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    T[:3, 3] = [10.0, -20.0, 1200.0]
    bad = random_sign_flip(T, rng=rng)
    assert bad.shape == (4, 4)
    np.testing.assert_array_equal(bad[:, 3], T[:, 3])
    assert np.count_nonzero(bad != T) == 1


def test_bad_input():
    with pytest.raises(ValueError, match="`M`"):
        random_sign_flip(np.eye(2), rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="magnitude"):
        random_sign_flip(np.zeros((3, 3)), rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="'solver'"):
        group_by_message([{"raises": "x"}], key="raises", name="solver")


def test_group_by_message():
    rows = [{"solver": "a", "raises": "boom"}, {"solver": "b", "raises": None}, {"solver": "c", "raises": "boom"},
            {"solver": "d", "raises": float("nan")}, {"solver": "e", "raises": "other"}, {"solver": "f"}]
    assert group_by_message(rows, key="raises", name="solver") == [("boom", ["a", "c"]), ("other", ["e"])]
