"""The robot-pose corrections ``ba_full`` infers, tested against the arm's priors (:mod:`.priors`).

Owns :func:`tcp_corrections`, :func:`full_fit_dof`, :func:`robot_corrections` (Baarda's data snooping over the
views) and its result (:class:`RobotCorrections`, one :class:`ViewCorrection` per view) with its warnings
(:func:`correction_warnings`).  Positions in mm (base frame), orientations in radians (rotation vectors on the
gripper side); the report shows degrees.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import chi2 as chi2_distribution

from ...calibration.full_model import FullModelFit, FullModelPriors
from ...core.setups import setup_named
from ...core.transforms import invert_transform
from ...core.validation import Array, MethodRefused
from ...world.camera import PinholeCamera
from .fitting import FULL_BA, solve_full_model
from .records import JsonReadable, View, WarningRecord

#: A view's robot-pose correction is flagged when its squared Mahalanobis distance under the prior exceeds the
#: chi-square quantile of this probability (6 degrees of freedom with both priors).  The correction the fit
#: infers is the posterior mean, whose covariance (prior − posterior) is below the prior's, so under the model
#: a view is flagged with probability at most 1 − this: ≤ 0.1 % per view, ≤ 1.5 % for one of 15 views.
CORRECTION_QUANTILE = 0.999


def tcp_corrections(Ts_carrier_fit: Array, Ts_gripper2base: Array, setup: str) -> tuple[Array, Array]:
    """The TCP's corrections from corrected carriers, as the arm's priors describe them, eye-in-hand and eye-to-hand alike.

    Parameters
    ----------
    Ts_carrier_fit : ndarray, shape (n, 4, 4)
        The fitted carriers (:meth:`~handeye.core.setups.Setup.carriers`): ``T_gripper2base`` eye-in-hand,
        ``T_base2gripper`` eye-to-hand, mm.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The measured robot poses, gripper → base, mm.
    setup : str
        ``"eye_in_hand"`` or ``"eye_to_hand"``.

    Returns
    -------
    dpos : ndarray, shape (n, 3)
        The TCP's position change in the base frame, mm.
    drot : ndarray, shape (n, 3)
        Its orientation change on the gripper side, rad (rotation vectors).
    """
    G_fit = setup_named(setup).carriers(Ts_carrier_fit)  # the carrier of a carrier is the pose: inverting twice is the identity
    G = np.asarray(Ts_gripper2base, dtype=float)
    dpos = G_fit[:, :3, 3] - G[:, :3, 3]
    drot = Rotation.from_matrix(np.transpose(G[:, :3, :3], (0, 2, 1)) @ G_fit[:, :3, :3]).as_rotvec()
    return dpos, drot


def _corrections_d2(dp: Array, dw: Array, priors: FullModelPriors) -> tuple[Array, int]:
    """Squared Mahalanobis distances of TCP corrections (δp (n, 3) mm, δω (n, 3) rad) under the priors, and their degrees of freedom."""
    d2, dof = np.zeros(len(dp)), 0
    if priors.repeatability_sigma_mm > 0:
        d2, dof = d2 + np.sum(dp**2, axis=1) / priors.repeatability_sigma_mm**2, dof + 3
    if priors.jitter_sigma_rad > 0:
        d2, dof = d2 + np.sum(dw**2, axis=1) / priors.jitter_sigma_rad**2, dof + 3
    return d2, dof


def full_fit_dof(views: list[View], *, setup: str, priors: FullModelPriors, p_touch_base_mm: Array | None = None) -> int:
    """Degrees of freedom of ``ba_full``'s χ² (rᵀr of its whitened residuals) on `views`.

    The corner coordinates and the touch's 3 rows (eye-in-hand, when used), less the 12 parameters of X and the
    board: each robot-pose correction brings one prior row per parameter, so they cancel.

    Parameters
    ----------
    views : list of View
        The views fitted (their ``image_points`` (m_i, 2)).
    setup : str
        ``"eye_in_hand"`` or ``"eye_to_hand"``.
    priors : FullModelPriors
        Whether the touch is used.
    p_touch_base_mm : ndarray, shape (3,), optional
        The touched board origin in the base frame, mm.

    Returns
    -------
    int
        ``2·Σ m_i − 12`` (+ 3 with the touch).
    """
    n_coords = int(sum(2 * len(v.image_points) for v in views))
    return n_coords - 12 + (3 if (setup_named(setup).touch_possible and priors.touch_used and p_touch_base_mm is not None) else 0)


@dataclass(frozen=True)
class ViewCorrection(JsonReadable):
    """One view's robot-pose correction inferred by ``ba_full``, unrounded.

    Attributes
    ----------
    image : str
        The view's name.
    position_mm : ndarray, shape (3,)
        The TCP's position change in the base frame, mm.
    rotation_rad : ndarray, shape (3,)
        Its orientation change on the gripper side, rad (rotation vector).
    mahalanobis : float or None
        ``√d²`` under the prior (None without a prior on the corrections).
    flagged : bool
        Beyond the limit (:data:`CORRECTION_QUANTILE`).
    source : {"its own image", "the fit"}
        Where the correction comes from: a flagged view's own image once the others are refitted, or the fit.
    """

    image: str
    position_mm: Array
    rotation_rad: Array
    mahalanobis: float | None
    flagged: bool
    source: str

    @property
    def position_norm_mm(self) -> float:
        """|δp|, mm."""
        return float(np.linalg.norm(self.position_mm))

    @property
    def rotation_norm_deg(self) -> float:
        """|δω|, degrees."""
        return float(np.degrees(np.linalg.norm(self.rotation_rad)))

    def to_dict(self) -> dict[str, Any]:
        """The JSON's row (:func:`handeye.realdata.pipeline.report.correction_row_json`)."""
        from .report import correction_row_json

        return correction_row_json(self)


@dataclass(frozen=True)
class RobotCorrections(JsonReadable):
    """What :func:`robot_corrections` found, unrounded (the report rounds: :func:`~handeye.realdata.pipeline.report.corrections_json`).

    Attributes
    ----------
    priors : FullModelPriors
        The priors tested against (σ of the position mm, of the orientation rad, of a pixel px).
    dof : int
        Degrees of freedom of one view's d² (3 per free prior).
    chi2, chi2_dof, chi2_limit : float, int, float
        The whole fit's χ², its degrees of freedom (:func:`full_fit_dof`) and their :data:`CORRECTION_QUANTILE` quantile.
    mahalanobis_limit : float or None
        The per-view limit on √d² (None without a prior on the corrections).
    views : tuple of ViewCorrection
        One per view, in the views' order.
    abandoned : bool
        More than half the views above the limit: the snooping gave up, every view above it is flagged.
    """

    priors: FullModelPriors
    dof: int
    chi2: float
    chi2_dof: int
    chi2_limit: float
    mahalanobis_limit: float | None
    views: tuple[ViewCorrection, ...]
    abandoned: bool

    @property
    def fit_ok(self) -> bool:
        """The whole fit passes its χ² test."""
        return bool(self.chi2 <= self.chi2_limit)

    @property
    def flagged(self) -> list[str]:
        """The flagged views' names, in the views' order."""
        return [v.image for v in self.views if v.flagged]

    def to_dict(self) -> dict[str, Any]:
        """The JSON's ``robot_corrections`` (:func:`handeye.realdata.pipeline.report.corrections_json`)."""
        from .report import corrections_json

        return corrections_json(self)


def robot_corrections(fit: FullModelFit, *, setup: str, Ts_gripper2base: Array, views: list[View], camera: PinholeCamera,
                      priors: FullModelPriors, p_touch_base_mm: Array | None = None) -> RobotCorrections:
    """The robot-pose corrections ``ba_full`` infers, per view, against what the arm's priors allow; bad views flagged.

    A correction is the change of a view's gripper → base pose: the TCP's position change in the base frame (mm)
    and its orientation change on the gripper side (rotation vector).  Its squared Mahalanobis distance under
    the prior is ``d² = |δp|²/σ_rep² + |δω|²/σ_jit²`` of those TCP corrections (:func:`tcp_corrections`; to first
    order the model's whitened parameters, eye-to-hand too, :func:`~handeye.realdata.pipeline.fitting.solve_full_model`;
    a σ of 0 leaves its term out).  A Gaussian prior spreads one bad pose over all the others (five 0.6 mm corrections
    cost less than one of 5 mm), so the views are tested one at a time, as in Baarda's data snooping: the view of
    largest d² above the χ² quantile :data:`CORRECTION_QUANTILE` (3 degrees of freedom per free prior) is flagged
    and the fit repeated without it, until no view is above or half the views are flagged.  A flagged view's
    correction is then the one its own image asks for: the carrier pose ``B·W⁻¹·X`` its PnP pose W implies under
    the final fit's X and board B.  Under the model a good view is flagged in the first round with probability
    ≤ 0.1 % (the fitted correction is the posterior mean, whose covariance is below the prior's).  When half the
    views are flagged and others are still above the limit, the priors (or the camera model) do not fit the data
    at all: the snooping is abandoned and the all-views fit's corrections are reported, every view above the limit
    flagged (``abandoned``).

    Parameters
    ----------
    fit : FullModelFit
        ``ba_full`` on all `views`.
    setup : str
        ``"eye_in_hand"`` or ``"eye_to_hand"``.
    Ts_gripper2base : ndarray, shape (n, 4, 4)
        The views' robot poses, gripper → base, mm.
    views : list of View
        The n used views (PnP poses target → camera, mm).
    camera : PinholeCamera
        The intrinsics, held fixed.
    priors : FullModelPriors
        The arm's, the pixels' and the touch's (:func:`~handeye.realdata.pipeline.priors.full_model_priors`).
    p_touch_base_mm : ndarray, shape (3,), optional
        The touched board origin in the base frame, mm (eye-in-hand).

    Returns
    -------
    RobotCorrections
        Per view the correction, its Mahalanobis distance and flag; the whole fit's χ² test.

    References
    ----------
    Baarda, W. (1968). A testing procedure for use in geodetic networks. Netherlands Geodetic Commission,
    Publications on Geodesy 2(5).
    """
    G = np.asarray(Ts_gripper2base, dtype=float)
    n = len(G)
    keep, flagged = list(range(n)), []
    C_fit = np.array(fit.Ts_gripper2base, dtype=float)
    d2, dof = _corrections_d2(*tcp_corrections(C_fit, G, setup), priors)
    first = (C_fit.copy(), d2.copy())
    limit = float(chi2_distribution.ppf(CORRECTION_QUANTILE, dof)) if dof else None
    while limit is not None and len(flagged) < n // 2:
        worst = max(keep, key=lambda k: d2[k])
        if d2[worst] <= limit:
            break
        flagged.append(worst)
        keep = [k for k in range(n) if k not in flagged]
        try:
            _, _, sub = solve_full_model(setup=setup, Ts_gripper2base=G[keep], views=[views[k] for k in keep], camera=camera,
                                         priors=priors, p_touch_base_mm=p_touch_base_mm,
                                         init=(invert_transform(fit.T_gripper2cam), fit.T_target2base))
        except (MethodRefused, np.linalg.LinAlgError):  # declined, or singular; a defect propagates
            break  # the remaining views cannot be fitted alone: keep the last fit's corrections
        C_fit[keep] = sub.Ts_gripper2base
        X, B = sub.T_gripper2cam, sub.T_target2base
        for k in flagged:  # the carrier pose the view's own image implies: W = X·C⁻¹·B, so C = B·W⁻¹·X
            C_fit[k] = B @ invert_transform(views[k].T_target2cam) @ X
        d2, _ = _corrections_d2(*tcp_corrections(C_fit, G, setup), priors)
    abandoned = limit is not None and any(d2[k] > limit for k in keep)
    if abandoned:  # half the views flagged and more still above: the priors do not fit these data, one view at a time means
        # nothing, and poses implied by a fit to the rest extrapolate — report the all-views fit, every view above the limit flagged
        C_fit, d2 = first
        flagged = [k for k in range(n) if d2[k] > limit]
    dpos, drot = tcp_corrections(C_fit, G, setup)
    rows = tuple(ViewCorrection(image=v.image, position_mm=dpos[k], rotation_rad=drot[k], mahalanobis=float(np.sqrt(d2[k])) if dof else None,
                                flagged=k in flagged, source="its own image" if (k in flagged and not abandoned) else "the fit")
                 for k, v in enumerate(views))
    fit_dof = full_fit_dof(views, setup=setup, priors=priors, p_touch_base_mm=p_touch_base_mm)
    return RobotCorrections(priors=priors, dof=dof, chi2=float(fit.chi2), chi2_dof=fit_dof,
                            chi2_limit=float(chi2_distribution.ppf(CORRECTION_QUANTILE, fit_dof)),
                            mahalanobis_limit=None if limit is None else float(np.sqrt(limit)), views=rows, abandoned=bool(abandoned))


def correction_warnings(corrections: RobotCorrections) -> tuple[dict[str, str], tuple[WarningRecord, ...]]:
    """The flags and warnings of ``ba_full``'s robot-pose corrections.

    A flagged view gets a flag (and a warning, unless the snooping was abandoned: then one warning says the priors
    do not fit, not one per view); a fit that fails its χ² test gets one warning.

    Parameters
    ----------
    corrections : RobotCorrections
        :func:`robot_corrections`'s result.

    Returns
    -------
    flags : dict of str to str
        Image name → the flag its view carries (``View.correction_flag``).
    warnings : tuple of WarningRecord
        ``robot-pose-flagged`` (one per flagged view), ``full-fit-chi2``, ``robot-priors-misfit``.
    """
    rc, flags, warnings = corrections, {}, []
    for row in rc.views:
        if row.flagged:
            flags[row.image] = (f"{FULL_BA} moves this robot pose by {row.position_norm_mm:.3f} mm / {row.rotation_norm_deg:.4f}°, "
                                f"Mahalanobis distance {row.mahalanobis:.1f} under the declared arm (limit {rc.mahalanobis_limit:.2f})")
            if not rc.abandoned:
                warnings.append(WarningRecord("robot-pose-flagged", f"view {row.image}: {flags[row.image]}",
                                              {"image": row.image, "position_norm_mm": row.position_norm_mm,
                                               "rotation_norm_deg": row.rotation_norm_deg, "mahalanobis": row.mahalanobis,
                                               "limit": rc.mahalanobis_limit}))
    if not rc.fit_ok:
        warnings.append(WarningRecord("full-fit-chi2", f"{FULL_BA}: its whitened residuals sum to χ² = {rc.chi2:.0f} where {rc.chi2_dof} "
                                      f"degrees of freedom allow ≤ {rc.chi2_limit:.0f} ({100 * CORRECTION_QUANTILE:g} %): the pixel σ and "
                                      "the arm's priors together do not explain the data — priors too tight"
                                      + (" (the corrections are then held small, not flagged)" if not rc.flagged else "")
                                      + " or a camera model that leaves errors",
                                      {"chi2": rc.chi2, "chi2_dof": rc.chi2_dof, "chi2_limit": rc.chi2_limit}))
    if rc.abandoned:
        median = float(np.median([row.mahalanobis for row in rc.views]))  # on the unrounded distances
        warnings.append(WarningRecord("robot-priors-misfit", f"{FULL_BA}: {len(rc.flagged)} of {len(rc.views)} views need robot-pose corrections "
                                      f"beyond what the declared arm allows (median Mahalanobis distance {median:.1f}, limit "
                                      f"{rc.mahalanobis_limit:.2f}): not a few bad views but priors that do not fit these data — the "
                                      "declared arm figures are optimistic, or the camera model (intrinsics, distortion) leaves errors "
                                      "that the fit can only put on the poses",
                                      {"flagged": len(rc.flagged), "views": len(rc.views), "median_mahalanobis": median,
                                       "limit": rc.mahalanobis_limit}))
    return flags, tuple(warnings)


__all__ = ["CORRECTION_QUANTILE", "RobotCorrections", "ViewCorrection", "correction_warnings", "full_fit_dof", "robot_corrections",
           "tcp_corrections"]
