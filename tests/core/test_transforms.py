import numpy as np
import pytest

import handeye as he
from handeye.paper.synthetic import random_rotation, random_transform


def test_invert_transform_round_trip(rng):
    for _ in range(50):
        T = random_transform(rng)
        np.testing.assert_allclose(he.invert_transform(T) @ T, np.eye(4), atol=1e-12, rtol=0)
        np.testing.assert_allclose(he.invert_transform(he.invert_transform(T)), T, atol=1e-12, rtol=0)


def test_invert_unchecked_matches_general_inverse(paper):
    X = paper.value("X")  # not an exact rigid transform
    np.testing.assert_allclose(he.invert_transform(X, check=False) @ X, np.eye(4), atol=1e-12, rtol=0)
    with pytest.raises(ValueError, match="orthonormal"):
        he.invert_transform(X)


def test_apply_transform_names_frames(rng):
    T_cam2gripper = random_transform(rng)
    p_cam = rng.standard_normal(3)
    p_gripper = he.apply_transform(T_cam2gripper, p_cam)
    np.testing.assert_allclose(he.apply_transform(he.invert_transform(T_cam2gripper), p_gripper), p_cam, atol=1e-12, rtol=0)


def test_rotation_from_matrix_is_identity_on_rotations_and_nearest_otherwise(rng):
    R = random_rotation(rng)
    np.testing.assert_allclose(he.rotation_from_matrix(R), R, atol=1e-12, rtol=0)
    M = R + 0.05 * rng.standard_normal((3, 3))
    Q = he.rotation_from_matrix(M)
    assert he.orthonormality_error(Q) < 1e-12 and np.linalg.det(Q) > 0
    for _ in range(200):  # no other rotation is nearer
        other = he.matrix_from_rotvec(0.05 * rng.standard_normal(3)) @ Q
        assert np.linalg.norm(M - other) >= np.linalg.norm(M - Q) - 1e-12


def test_rotation_from_singular_matrix_raises():
    with pytest.raises(ValueError, match="`M`: expected a non-singular"):
        he.rotation_from_matrix(np.zeros((3, 3)))


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, np.pi / 2, np.pi - 1e-7, np.pi])
def test_rotation_angle_from_rotvec(angle, rng):
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    R = he.matrix_from_rotvec(angle * axis)
    assert he.rotation_angle(R) == pytest.approx(angle, abs=1e-9)


def test_geodesic_angle_is_symmetric_and_invariant(rng):
    for _ in range(20):
        A, B, C = (random_rotation(rng) for _ in range(3))
        d = he.geodesic_angle(A, B)
        assert he.geodesic_angle(B, A) == pytest.approx(d, abs=1e-12)
        assert he.geodesic_angle(C @ A, C @ B) == pytest.approx(d, abs=1e-9)


def test_skew_is_cross_product(rng):
    w, v = rng.standard_normal(3), rng.standard_normal(3)
    np.testing.assert_allclose(he.skew(w) @ v, np.cross(w, v), atol=1e-15, rtol=0)


def test_skews_is_skew_of_every_vector(rng):
    from handeye.core.transforms import skews

    ws = rng.standard_normal((4, 5, 3))
    S = skews(ws)
    assert S.shape == (4, 5, 3, 3)
    np.testing.assert_array_equal(S[2, 3], he.skew(ws[2, 3]))
    with pytest.raises(ValueError, match=r"`ws`: expected vectors of 3 along the last axis, got shape \(4, 2\)"):
        skews(np.zeros((4, 2)))


def test_transform_from_checks_rotation():
    with pytest.raises(ValueError, match="`R`: expected a rotation matrix"):
        he.transform_from(R=np.ones((3, 3)), t=[0, 0, 0])
    T = he.transform_from(R=np.ones((3, 3)), t=[1, 2, 3], check=False)
    assert T[0, 3] == 1 and T[3, 3] == 1


def test_invert_transforms_matches_invert_transform_per_item():
    from handeye.core.transforms import invert_transform, invert_transforms

    rng = np.random.default_rng(4)
    Ts = np.stack([random_transform(rng) for _ in range(5)])
    inv = invert_transforms(Ts)
    for T, Ti in zip(Ts, inv):
        np.testing.assert_allclose(Ti, invert_transform(T), atol=1e-12)
        np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)


def test_invert_transforms_rejects_a_single_matrix():
    from handeye.core.transforms import invert_transforms

    with pytest.raises(ValueError, match=r"`Ts`: expected a stack of shape \(n, 4, 4\), got shape \(4, 4\)"):
        invert_transforms(np.eye(4))
