"""The whole measurement chain at once: its Cramér–Rao bound for X and the estimator that reaches it.

The model (the chain of :mod:`handeye.experiments.noise`, every error source a parameter): for view
i with reported pose ``T_gripper2base_i = [R_i, t_i]`` the arm really is at
``[R_i·exp([δω_i]×), t_i + δp_i]`` (δp in the base frame, δω on the gripper side), the camera sees
the board at ``T_target2cam_i = X · T_gripper2base_i,true⁻¹ · T_target2base`` and every corner is
projected with intrinsics ``κ = (fx, fy, cx, cy, k1)`` (the other distortion terms as given), plus
i.i.d. pixel noise.  The nuisance parameters have Gaussian priors (:class:`FullModelPriors`):

* δp_i ~ N(0, σ_rep² I), δω_i ~ N(0, σ_jit² I) — the arm's repeatability and orientation jitter;
* κ ~ N(κ_given, diag σ_κ²) — the intrinsics known to their calibration covariance;
* the touched board origin ``p_touched = t_target2base + δb``, δb ~ N(0, σ_touch²/n_touches I).

A σ of zero fixes its parameter (an exact arm, exact intrinsics, an exact touch).  With every
residual whitened (pixels by σ_px, each prior by its σ) the problem is one least-squares problem
r(θ), θ = (X, T_target2base, δp, δω, κ):

* :func:`crb_full_model` / :func:`full_model_crb`: the bound, the X block of (JᵀJ)⁻¹ at the truth
  (the Bayesian information of the linearised Gaussian model; with a perfect arm and exact intrinsics
  it is the pixel-only bound of :mod:`handeye.calibration.uncertainty`);
* :func:`variance_shares`: the exact split of that covariance into one term per source,
  ``(JᵀJ)⁻¹ J_sᵀ J_s (JᵀJ)⁻¹`` (the rows J_s of source s) — the error budget of the efficient
  estimator with every source present, shares summing to one;
* :func:`ba_full`: the maximum a posteriori estimate of θ — a bundle adjustment over X, the board
  pose, a 6-DOF correction of every robot pose and (optionally) the intrinsics, with the analytic
  Jacobian's sparsity used directly (each view's corners depend on 17 shared parameters and its own
  6: block normal equations, the views eliminated by the Schur complement) — for translation
  designs (with the touch) and rotation designs alike: method ``ba_full``.

X is ``T_gripper2cam`` (the paper's X; OpenCV's ``T_cam2gripper`` is its inverse); its errors are
:func:`handeye.core.metrics.x_error`'s (δθ in rad, camera frame, left-multiplied; δt in mm).

The package's modules: :mod:`.priors` (the σ of every source), :mod:`.layout` (the parameters by name),
:mod:`.model` (the residuals and their Jacobian), :mod:`.solver` (Levenberg–Marquardt with the Schur
complement), :mod:`.bound` (the bound and the variance shares) and :mod:`.fit` (:func:`ba_full`).  The
projection is the package's one camera model (:mod:`handeye.world.projection`), the loop its one
Levenberg–Marquardt (:mod:`handeye.calibration.levenberg_marquardt`).

References
----------
.. [1] H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946 (§32.3).
.. [2] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical parameters",
   *Bulletin of the Calcutta Mathematical Society* 37, 81–91, 1945.
.. [3] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164–168, 1944; D. W. Marquardt, *Journal of the SIAM*
   11(2), 431–441, 1963.
.. [4] B. Triggs, P. F. McLauchlan, R. I. Hartley, A. W. Fitzgibbon, "Bundle adjustment — a modern synthesis",
   LNCS 1883, 298–372, 2000.
.. [5] D. C. Brown, "Decentering distortion of lenses", *Photogrammetric Engineering* 32(3), 444–462, 1966.
"""

from .bound import crb_full_model, full_model_crb, variance_shares
from .fit import FullModelFit, ba_full, board_pose_init, eye_to_hand_lever_arms, points_seen_from
from .layout import GROUPS, INTRINSICS, BlockNormalEquations, ParameterGroup, ParameterLayout
from .model import PIXEL_SIGMA_FLOOR_PX
from .priors import PURE_TRANSLATION_TOL_RAD, SOURCES, FullModelPriors, default_touches, is_pure_translation
from .solver import MAX_ITERATIONS, RELATIVE_DECREASE_TOL, LMResult

__all__ = ["FullModelFit", "FullModelPriors", "INTRINSICS", "SOURCES", "ba_full", "board_pose_init", "crb_full_model", "eye_to_hand_lever_arms",
           "default_touches", "full_model_crb", "is_pure_translation", "points_seen_from", "variance_shares"]
