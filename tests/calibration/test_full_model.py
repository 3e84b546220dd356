from dataclasses import replace

import numpy as np
from scipy.stats import chi2
import pytest

from handeye.calibration import full_model as fm
from handeye.calibration.full_model.model import _Model
from handeye.calibration.methods import estimate_x
from handeye.calibration.uncertainty import crb_rotation_design, crb_translation_design
from handeye.core.metrics import x_error
from handeye.core.numerics import jacobian_from_differences
from handeye.core.validation import DegenerateMotionError
from handeye.experiments import designs
from handeye.experiments.noise import NOMINAL, REALISTIC, NoiseModel, random_measurements
from handeye.experiments.trials import errors_deg_mm
from handeye.world.camera import project_points
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def scene():
    return paper_scene(distortion=True)


@pytest.fixture(scope="module")
def both(scene):
    return {"translations": designs.translation_design(scene, 3), "rotations": designs.rotation_design(scene, 4)}


def _args(d):
    return dict(board=d.board, camera=d.camera, Ts_gripper2base=d.Ts_gripper2base, T_gripper2cam=d.T_gripper2cam,
                T_target2base=d.T_target2base)


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_a_perfect_arm_and_exact_intrinsics_give_the_pixel_only_bound(both, name):
    d = both[name]
    pixel_only = NoiseModel(pixel_sigma_px=0.1, touch_sigma_mm=0.0)
    full = fm.full_model_crb(design=d, noise=pixel_only)
    old = (crb_translation_design if name == "translations" else crb_rotation_design)(**_args(d), sigma_px=0.1)
    # the old bounds differentiate numerically (central differences, h = 1e-6): agreement to ~1e-8 relative
    np.testing.assert_allclose(full.cov, old.cov, rtol=1e-5, atol=1e-7 * np.abs(old.cov).max())
    assert full.rotation_std_deg == pytest.approx(old.rotation_std_deg, rel=1e-6)
    assert full.translation_std_mm == pytest.approx(old.translation_std_mm, rel=1e-6)


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_the_analytic_jacobian_is_the_derivative_of_the_residuals(both, name):
    d = both[name]
    m = random_measurements(d, REALISTIC, rng=np.random.default_rng(4))
    priors = fm.FullModelPriors.from_noise(REALISTIC, camera=m.camera, n_touches=1)
    model = _Model(board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, X0=d.T_gripper2cam, B0=d.T_target2base,
                   priors=priors, p_touched=m.p_base_touched, corners=np.stack(m.corners))
    x = np.zeros(model.n_free)
    J, Jn = model.jacobian(x), jacobian_from_differences(model.residuals, x)
    lay = model.layout  # every parameter free: residual rows for the corners, the touch and one prior per nuisance
    assert J.shape == (2 * len(d.Ts_gripper2base) * len(d.board.corners) + 3 + len(lay.prior_index), lay.size)
    # central differences with h = 1e-6 on residuals of size ~1e4: truncation and rounding ≲ 1e-6 absolute
    np.testing.assert_allclose(J, Jn, atol=1e-5 * max(1.0, np.abs(Jn).max() * 1e-3))


def test_the_jacobian_with_lever_arms_is_the_derivative_of_the_residuals(both):
    """The eye-to-hand coupling δp = σ_rep·z_p + σ_jit·L·z_ω: its columns too (same tolerance as above)."""
    d = both["rotations"]
    m = random_measurements(d, REALISTIC, rng=np.random.default_rng(5))
    priors = fm.FullModelPriors.from_noise(REALISTIC, camera=m.camera, n_touches=1)
    L = fm.eye_to_hand_lever_arms(d.Ts_gripper2base)
    model = _Model(board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, X0=d.T_gripper2cam, B0=d.T_target2base,
                   priors=priors, p_touched=m.p_base_touched, corners=np.stack(m.corners), lever_arms=L)
    x = np.zeros(model.n_free)
    J, Jn = model.jacobian(x), jacobian_from_differences(model.residuals, x)
    np.testing.assert_allclose(J, Jn, atol=1e-5 * max(1.0, np.abs(Jn).max() * 1e-3))
    plain = _Model(board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, X0=d.T_gripper2cam, B0=d.T_target2base,
                   priors=priors, p_touched=m.p_base_touched, corners=np.stack(m.corners))
    assert np.abs(J - plain.jacobian(x)).max() > 1.0  # the coupling changes the orientation columns


def test_eye_to_hand_lever_arms_make_the_tcp_position_error_the_declared_one():
    """A carrier T_base2gripper corrected by (σ_rep·z + L·δω, δω) moves the TCP by σ_rep per axis, independent of δω."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(0)
    G = np.eye(4)
    G[:3, :3] = Rotation.from_rotvec([0.4, -1.0, 2.2]).as_matrix()
    G[:3, 3] = [600.0, -300.0, 900.0]
    L, C = fm.eye_to_hand_lever_arms(G[None])[0], np.linalg.inv(G)
    s_rep, s_jit = 0.028, np.radians(0.005)
    eps, dws = [], []
    for _ in range(4000):
        z, dw = rng.standard_normal(3), s_jit * rng.standard_normal(3)
        Cp = np.eye(4)
        Cp[:3, :3] = C[:3, :3] @ Rotation.from_rotvec(dw).as_matrix()
        Cp[:3, 3] = C[:3, 3] + s_rep * z + L @ dw
        eps.append(np.linalg.inv(Cp)[:3, 3] - G[:3, 3])
        dws.append(dw)
    eps = np.array(eps)
    np.testing.assert_allclose(eps.std(axis=0), s_rep, rtol=0.05)  # 4,000 draws: a σ to ±1.1 %; the lever term alone is 3× larger
    assert np.abs(np.corrcoef(np.c_[eps, dws].T)[:3, 3:]).max() < 0.06  # independent (±0.016 per correlation)


FIELDS = ("pixel_sigma_px", "repeatability_sigma_mm", "jitter_sigma_rad", "touch_sigma_mm", "focal_error",
          "principal_point_error_px", "k1_error")


@pytest.mark.parametrize("name", ["translations", "rotations"])
@pytest.mark.parametrize("field", FIELDS)
def test_the_bound_grows_with_every_sigma(both, name, field):
    d = both[name]
    previous = None
    for factor in (0.0, 1.0, 2.0, 4.0):
        noise = replace(REALISTIC, **{field: getattr(REALISTIC, field) * factor}) if field != "pixel_sigma_px" else \
            replace(REALISTIC, pixel_sigma_px=REALISTIC.pixel_sigma_px * (1 + factor))
        b = fm.full_model_crb(design=d, noise=noise)
        now = np.array([b.rotation_std_deg, b.translation_std_mm])
        if previous is not None:
            assert np.all(now >= previous * (1 - 1e-9)), (field, factor, previous, now)  # never smaller (rounding aside)
            assert np.any(now > previous * (1 + 1e-6)) or (name == "rotations" and field == "touch_sigma_mm"), (field, factor)
        previous = now


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_the_variance_shares_split_the_bound_exactly(both, name):
    shares = fm.variance_shares(design=both[name], noise=REALISTIC)
    assert tuple(shares) == fm.SOURCES
    rot, trans = np.array(list(shares.values())).T
    np.testing.assert_allclose([rot.sum(), trans.sum()], 1.0, atol=1e-9)
    assert np.all(rot >= -1e-12) and np.all(trans >= -1e-12)
    arm_only = fm.variance_shares(design=both[name], noise=NoiseModel(pixel_sigma_px=0.1, touch_sigma_mm=0.5))
    assert arm_only["jitter"] == (0.0, 0.0) and arm_only["intrinsics"] == (0.0, 0.0) and arm_only["repeatability"] == (0.0, 0.0)
    assert shares["touch"] == (0.0, 0.0) if name == "rotations" else shares["touch"][1] > 0  # the rotation design has no touch


def test_more_touches_shrink_the_translation_bound(both):
    d = both["translations"]
    one, four = (fm.full_model_crb(design=d, noise=NOMINAL, n_touches=k) for k in (1, 4))
    assert four.translation_std_mm < one.translation_std_mm
    rot_touched = fm.full_model_crb(design=both["rotations"], noise=NOMINAL, n_touches=1)
    assert rot_touched.translation_std_mm < fm.full_model_crb(design=both["rotations"], noise=NOMINAL).translation_std_mm


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_ba_full_is_exact_on_noise_free_data(both, name):
    d = both[name]
    corners = [project_points(d.camera, T, d.board.corners) for T in d.Ts_target2cam]
    for noise in (NoiseModel(), REALISTIC):  # exact data: the priors' weights do not matter
        priors = fm.FullModelPriors.from_noise(noise, camera=d.camera, n_touches=fm.default_touches(d.Ts_gripper2base))
        X = estimate_x("ba_full", Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=d.Ts_target2cam, corners=corners, board=d.board,
                       camera=d.camera, p_base_touched=d.T_target2base[:3, 3], priors=priors)
        np.testing.assert_allclose(X, d.T_gripper2cam, atol=1e-7)  # LM's tolerances are 1e-10 relative


def test_ba_full_returns_the_pose_corrections_it_infers(both):
    d = both["rotations"]
    m = random_measurements(d, replace(NOMINAL, pixel_sigma_px=0.02, repeatability_sigma_mm=0.5), rng=np.random.default_rng(2))
    priors = fm.FullModelPriors(pixel_sigma_px=0.02, repeatability_sigma_mm=0.5, jitter_sigma_rad=NOMINAL.jitter_sigma_rad)
    B0 = fm.board_pose_init(Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=m.Ts_target2cam, T_gripper2cam=d.T_gripper2cam)
    fit = fm.ba_full(corners=m.corners, board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, priors=priors,
                     T_gripper2cam_init=d.T_gripper2cam, T_target2base_init=B0)
    true_dp = m.Ts_gripper2base_true[:, :3, 3] - d.Ts_gripper2base[:, :3, 3]
    n = len(d.Ts_gripper2base)
    cov = fit.position_corrections_cov_mm2  # posterior covariance of δp, mm²
    assert cov.shape == (3 * n, 3 * n)
    e = (fit.position_corrections_mm - true_dp).ravel()
    assert e @ np.linalg.solve(cov, e) < chi2.ppf(0.999, 3 * n)  # χ²(3n) at 99.9 %: the corrections are as right as they claim
    assert np.sqrt(np.diag(cov)).max() < priors.repeatability_sigma_mm  # and the data told them something (posterior σ below the prior's)
    assert fit.Ts_gripper2base.shape == d.Ts_gripper2base.shape and fit.camera == m.camera  # exact intrinsics stay fixed


def test_bad_input(both):
    d = both["translations"]
    corners = [project_points(d.camera, T, d.board.corners) for T in d.Ts_target2cam]
    priors = fm.FullModelPriors(pixel_sigma_px=0.1, touch_sigma_mm=0.5)
    kw = dict(corners=corners, board=d.board, camera=d.camera, Ts_gripper2base=d.Ts_gripper2base, priors=priors,
              T_gripper2cam_init=d.T_gripper2cam, T_target2base_init=d.T_target2base, p_base_touched=d.T_target2base[:3, 3])
    with pytest.raises(DegenerateMotionError, match="`p_base_touched`: pure translations determine R but not t"):
        fm.ba_full(**{**kw, "p_base_touched": None})
    with pytest.raises(ValueError, match=r"`corners`: expected one \(m, 2\) array per pose \(3\), got 2"):
        fm.ba_full(**{**kw, "corners": corners[:2]})
    with pytest.raises(ValueError, match=r"`corners\[1\]`"):
        fm.ba_full(**{**kw, "corners": [corners[0], corners[1][:5], corners[2]]})
    with pytest.raises(ValueError, match="`priors`: expected a FullModelPriors, got dict"):
        fm.ba_full(**{**kw, "priors": {"pixel_sigma_px": 0.1}})
    with pytest.raises(ValueError, match="`priors`: the method 'ba_full' needs the σ of every error source"):
        estimate_x("ba_full", Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=d.Ts_target2cam, corners=corners, board=d.board,
                   camera=d.camera, p_base_touched=d.T_target2base[:3, 3])
    with pytest.raises(ValueError, match="corner noise > 0"):
        fm.full_model_crb(design=d, noise=NoiseModel(touch_sigma_mm=0.5))
    with pytest.raises(DegenerateMotionError, match="if they only translate, the board origin must be touched"):
        fm.full_model_crb(design=d, noise=NOMINAL, n_touches=0)
    with pytest.raises(ValueError, match="`n_touches`: expected a whole number ≥ 0, got -1"):
        fm.full_model_crb(design=d, noise=NOMINAL, n_touches=-1)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"pixel_sigma_px": -0.1}, r"`pixel_sigma_px`: expected a finite standard deviation ≥ 0, got -0.1"),
    ({"jitter_sigma_rad": float("nan")}, r"`jitter_sigma_rad`: expected a finite standard deviation ≥ 0, got nan"),
    ({"touch_sigma_mm": -1.0}, r"`touch_sigma_mm`: expected a finite standard deviation ≥ 0, got -1.0"),
    ({"n_touches": 0}, r"`n_touches`: expected a whole number ≥ 1, got 0"),
    ({"intrinsics_sigma": (1.0, 1.0)}, r"`intrinsics_sigma`: expected 5 finite standard deviations ≥ 0 for fx, fy, cx, cy, k1"),
])
def test_bad_priors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fm.FullModelPriors(**{"pixel_sigma_px": 0.1, **kwargs})


@pytest.mark.slow
@pytest.mark.parametrize("name", ["translations", "rotations"])
@pytest.mark.parametrize("cell", ["nominal", "realistic"])
def test_ba_full_reaches_the_full_model_bound(both, name, cell):
    """A seeded Monte Carlo of ba_full (intrinsics errors drawn per trial, as the bound assumes) matches the bound."""
    d, noise = both[name], {"nominal": NOMINAL, "realistic": REALISTIC}[cell]
    rng = np.random.default_rng(10)
    trials = 80
    errs = []
    for _ in range(trials):
        m = random_measurements(d, noise, rng=rng, intrinsics="random")
        errs.append(errors_deg_mm(designs.run_method("ba_full", design=d, measurements=m), d.T_gripper2cam))
    rms = np.sqrt(np.mean(np.square(errs), axis=0))
    bound = fm.full_model_crb(design=d, noise=noise)
    ratio = rms / [bound.rotation_std_deg, bound.translation_std_mm]
    # 80 trials: the RMS of a χ²-like error has ≤ 1/√(2·80) ≈ 8 % relative sampling error (1 dof, the worst case);
    # 0.75–1.25 is ±3σ of it around 1
    assert np.all((ratio > 0.75) & (ratio < 1.25)), ratio


def _realistic_fit(d, seed):
    """Seeded REALISTIC measurements of design `d` and ba_full's keyword arguments for them (the touch on translations)."""
    m = random_measurements(d, REALISTIC, rng=np.random.default_rng(seed))
    touch = m.p_base_touched if fm.is_pure_translation(d.Ts_gripper2base) else None
    priors = fm.FullModelPriors.from_noise(REALISTIC, camera=m.camera, n_touches=fm.default_touches(d.Ts_gripper2base))
    B0 = fm.board_pose_init(Ts_gripper2base=d.Ts_gripper2base, Ts_target2cam=m.Ts_target2cam, T_gripper2cam=d.T_gripper2cam,
                            p_base_touched=touch)
    return m, dict(corners=m.corners, board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, priors=priors,
                   T_gripper2cam_init=d.T_gripper2cam, T_target2base_init=B0, p_base_touched=touch)


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_the_fits_posterior_is_the_bound_evaluated_at_the_estimate(both, name):
    d = both[name]
    m, kw = _realistic_fit(d, 8)
    fit = fm.ba_full(**kw)
    bound = fm.full_model_crb(design=d, noise=REALISTIC)
    # the same information, at the estimate and with the given intrinsics instead of the truth: a few per cent apart
    assert fit.x_covariance.rotation_std_deg == pytest.approx(bound.rotation_std_deg, rel=0.05)
    assert fit.x_covariance.translation_std_mm == pytest.approx(bound.translation_std_mm, rel=0.05)
    assert fit.camera != m.camera  # the intrinsics moved within their prior
    held = fm.ba_full(**kw, estimate_intrinsics=False)
    assert held.camera == m.camera
    assert held.x_covariance.rotation_std_deg < fit.x_covariance.rotation_std_deg  # claiming exact intrinsics claims more


def test_ba_full_on_partial_views_is_exact_and_uses_only_the_points_seen(both):
    """Per-view object points (a partial ChArUco view): each view a different subset, in its own order."""
    d = both["rotations"]
    rng = np.random.default_rng(5)
    m = len(d.board.corners)
    picks = [rng.permutation(m)[: m - 7 * k] for k in range(len(d.Ts_target2cam))]  # view k misses 7k points, shuffled
    corners = [project_points(d.camera, T, d.board.corners[p]) for T, p in zip(d.Ts_target2cam, picks)]
    priors = fm.FullModelPriors.from_noise(REALISTIC, camera=d.camera, n_touches=0)
    X0 = d.T_gripper2cam.copy()
    X0[:3, 3] += 2.0  # start 3.5 mm off
    kw = dict(corners=corners, board=None, camera=d.camera, Ts_gripper2base=d.Ts_gripper2base, priors=priors,
              T_gripper2cam_init=X0, T_target2base_init=d.T_target2base)
    fit = fm.ba_full(**kw, object_points=[d.board.corners[p] for p in picks])
    np.testing.assert_allclose(fit.T_gripper2cam, d.T_gripper2cam, atol=1e-7)  # exact data: LM's 1e-10 relative tolerances
    # a wrong measurement of a point the view does not list must not matter; one it lists must
    pts, obs, seen = fm.points_seen_from([d.board.corners[p] for p in picks], corners)
    assert seen.sum() == sum(len(p) for p in picks) and seen[0].all() and not seen[-1].all()
    assert pts.shape == (m, 3)
    with pytest.raises(ValueError, match=r"`object_points`: expected one \(m_i, 3\) array per view \(4\), got 3"):
        fm.ba_full(**kw, object_points=[d.board.corners[p] for p in picks][:3])
    with pytest.raises(ValueError, match=r"`object_points\[0\]`: expected distinct target points"):
        fm.ba_full(**{**kw, "corners": [np.vstack([corners[0], corners[0][:1]])] + corners[1:]},
                   object_points=[np.vstack([d.board.corners[picks[0]], d.board.corners[picks[0][:1]]])] + [d.board.corners[p] for p in picks[1:]])
    with pytest.raises(ValueError, match="`board`: expected a Checkerboard"):
        fm.ba_full(**kw)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_the_layout_splits_and_joins_every_parameter_exactly_once(n):
    lay = fm.ParameterLayout(n)
    assert lay.size == 12 + 6 * n + len(fm.INTRINSICS) and (lay.n_shared, lay.n_own) == (17, 6)  # the module docstring's 17 + 6n
    every = np.concatenate([np.ravel(lay.indices(g.name)) for g in lay.groups])
    np.testing.assert_array_equal(every, np.arange(lay.size))  # θ's groups tile it in order, no gap, no overlap
    np.testing.assert_array_equal(np.sort(np.r_[lay.shared_index, lay.own_index.ravel()]), np.arange(lay.size))
    for i in range(n):  # a view's block: the shared parameters, then its own, each where block_slice says
        for g in lay.groups:
            want = lay.indices(g.name)[i] if g.per_view else lay.indices(g.name)
            np.testing.assert_array_equal(lay.block_index[i, lay.block_slice(g.name)], want)
    np.testing.assert_array_equal(lay.prior_index, np.arange(lay.slice("position").start, lay.size))  # the whitened nuisances
    rng = np.random.default_rng(3)
    th = rng.standard_normal(lay.size)
    parts = lay.split(th)
    assert parts["position"].shape == (n, 3) and parts["intrinsics"].shape == (len(fm.INTRINSICS),)
    np.testing.assert_array_equal(lay.join(parts), th)  # join ∘ split = id
    again = lay.split(lay.join(parts))
    assert all(np.array_equal(again[k], parts[k]) for k in parts)  # split ∘ join = id
    np.testing.assert_array_equal(parts["orientation"][n - 1], th[12 + 3 * n + 3 * (n - 1):12 + 6 * n])  # view by view


def test_the_layout_refuses_what_it_cannot_place():
    lay = fm.ParameterLayout(2)
    with pytest.raises(ValueError, match=r"`theta`: expected shape \(29,\), got \(28,\)"):
        lay.split(np.zeros(28))
    parts = lay.split(np.zeros(29))
    with pytest.raises(ValueError, match=r"`parts\['position'\]`: expected shape \(2, 3\), got \(6,\)"):
        lay.join({**parts, "position": np.zeros(6)})
    with pytest.raises(ValueError, match="`parts`: expected the groups x_rotation, .*, intrinsics, got x_rotation"):
        lay.join({"x_rotation": parts["x_rotation"]})
    with pytest.raises(ValueError, match="`name`: expected one of x_rotation, .*, got 'k2'"):
        lay.slice("k2")
    with pytest.raises(ValueError, match="`n_views`: expected a whole number ≥ 0, got -1"):
        fm.ParameterLayout(-1)


@pytest.mark.parametrize("lever", [False, True])
def test_the_block_normal_equations_are_the_dense_ones_rearranged(both, lever):
    """The block order (compact_normal_equations) and θ's order (the dense J) place every parameter alike."""
    d = both["rotations"]
    m = random_measurements(d, REALISTIC, rng=np.random.default_rng(6))
    priors = fm.FullModelPriors.from_noise(REALISTIC, camera=m.camera, n_touches=1)
    model = _Model(board=d.board, camera=m.camera, Ts_gripper2base=d.Ts_gripper2base, X0=d.T_gripper2cam, B0=d.T_target2base,
                   priors=priors, p_touched=m.p_base_touched, corners=np.stack(m.corners),
                   lever_arms=fm.eye_to_hand_lever_arms(d.Ts_gripper2base) if lever else None)
    x = np.random.default_rng(7).standard_normal(model.n_free) * 1e-3  # off the linearisation point: the priors' gradients count
    dense, ne = model.normal_equations(x), model.compact_normal_equations(model.full(x))
    lay, n = model.layout, model.n
    pos = np.flatnonzero(model.free)  # θ index → position among the free parameters
    where = -np.ones(lay.size, dtype=int)
    where[pos] = np.arange(len(pos))
    s = where[lay.shared_index[ne.free_shared]]
    o = where[lay.own_index[:, ne.free_own]]  # (n, l)
    scale = np.abs(dense.H).max()
    # the same sums of the same products, in another order: rounding only (1e-12 of the largest entry)
    np.testing.assert_allclose(ne.H_ss, dense.H[np.ix_(s, s)], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(ne.g_s, dense.g[s], rtol=0, atol=1e-12 * np.abs(dense.g).max())
    for i in range(n):
        np.testing.assert_allclose(ne.H_so[i], dense.H[np.ix_(s, o[i])], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(ne.H_oo[i], dense.H[np.ix_(o[i], o[i])], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(ne.g_o[i], dense.g[o[i]], rtol=0, atol=1e-12 * np.abs(dense.g).max())
    assert ne.cost == pytest.approx(dense.cost, rel=1e-12)
    assert not np.any(dense.H[np.ix_(o[0], o[1])])  # views do not couple directly


@pytest.mark.parametrize("name", ["translations", "rotations"])
def test_ba_full_does_not_depend_on_the_order_of_the_views(both, name):
    d = both[name]
    m, kw = _realistic_fit(d, 9)
    n = len(d.Ts_gripper2base)
    order = np.arange(n)[::-1]  # the last view first

    def fit(o):
        return fm.ba_full(**{**kw, "corners": [m.corners[k] for k in o], "Ts_gripper2base": d.Ts_gripper2base[o]})

    a, b = fit(np.arange(n)), fit(order)
    # each run stops when a step lowers χ² by ≤ RELATIVE_DECREASE_TOL·χ²; near the minimum χ² grows by |δ|² (δ in posterior
    # σ), so each estimate is within √(tol·χ²) σ of the minimum and the two within twice that (≈ 5e-5 σ here)
    k = 2 * np.sqrt(fm.RELATIVE_DECREASE_TOL * a.chi2)
    sx = np.sqrt(np.diag(a.x_covariance.cov))
    assert np.all(np.abs(x_error(estimate=b.T_gripper2cam, truth=a.T_gripper2cam)) < k * sx)
    sp = np.sqrt(np.diag(a.position_corrections_cov_mm2)).reshape(n, 3)
    assert np.all(np.abs(b.position_corrections_mm - a.position_corrections_mm[order]) < k * sp[order])
    np.testing.assert_allclose(b.x_covariance.cov, a.x_covariance.cov, rtol=k, atol=0)
    assert b.chi2 == pytest.approx(a.chi2, rel=k**2)
