"""The Cramér–Rao bounds of a design under a :class:`~handeye.experiments.noise.NoiseModel`, as the experiments use them.

* :func:`pixel_only_bound` — corner noise alone (the closed-form bounds of
  :mod:`handeye.calibration.uncertainty`), where no arm error is present;
* :func:`full_model_bound` — every source of the noise model (the full model's bound,
  :func:`handeye.calibration.full_model.full_model_crb`).

Both give (RMS rotation deg, RMS translation mm), None where the bound does not apply, so that
the comparison, the study and the achievable table print "—" instead of a number that means
something else.  The bounds' modules (scipy) are imported where used: reading the noise model
(the command line's ``--help``) must not pay for them.  Both names are reachable from
:mod:`handeye.experiments.noise` too.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..core.validation import DegenerateMotionError

if TYPE_CHECKING:  # types only: noise imports this module, and designs imports the full model
    from .designs import Design
    from .noise import NoiseModel


def pixel_only_bound(design: Design, noise: NoiseModel) -> tuple[float | None, float | None]:
    """The design's Cramér–Rao bound [1]_ (RMS rotation deg, RMS translation mm) under pixel noise alone.

    Parameters
    ----------
    design : Design
        The poses, camera, board and truth (``translations``: the touch bound, otherwise the rotation design's).
    noise : NoiseModel
        Its ``pixel_sigma_px`` is the corner noise; the other sources decide whether the bound applies.

    Returns
    -------
    rotation_deg, translation_mm : float or None
        √tr of the bound's rotation (deg) and translation (mm) blocks.  None where it does not
        apply: no pixel noise, or an arm error present (both), or a touch error (translation: the
        bound assumes an exact touch).

    References
    ----------
    .. [1] C. R. Rao, "Information and the accuracy attainable in the estimation of statistical
       parameters," *Bulletin of the Calcutta Mathematical Society*, vol. 37, pp. 81–91, 1945;
       H. Cramér, *Mathematical Methods of Statistics*, Princeton University Press, 1946.
    """
    from ..calibration.uncertainty import crb_rotation_design, crb_translation_design

    if noise.pixel_sigma_px <= 0 or noise.repeatability_sigma_mm > 0 or noise.jitter_sigma_rad > 0:
        return None, None
    crb = (crb_translation_design if design.name == "translations" else crb_rotation_design)(
        board=design.board, camera=design.camera, Ts_gripper2base=design.Ts_gripper2base, T_gripper2cam=design.T_gripper2cam,
        T_target2base=design.T_target2base, sigma_px=noise.pixel_sigma_px)
    return crb.rotation_std_deg, (crb.translation_std_mm if noise.touch_sigma_mm == 0 else None)


def full_model_bound(design: Design, noise: NoiseModel, *, n_touches: int | None = None) -> tuple[float | None, float | None]:
    """The design's full-model Cramér–Rao bound (RMS rotation deg, RMS translation mm) under every source of `noise`.

    :func:`handeye.calibration.full_model.full_model_crb`, with the design's own touches unless
    `n_touches` is given.  The bound is Cramér's and Rao's (References of :func:`pixel_only_bound`).

    Parameters
    ----------
    design : Design
        The poses, camera, board and truth.
    noise : NoiseModel
        Every source: pixels, touch, the arm's repeatability and jitter, the intrinsics (as σ).
    n_touches : int, optional
        Touches of the board origin in the data (default the design's: 1 for pure translations,
        0 for rotation designs).

    Returns
    -------
    rotation_deg, translation_mm : float or None
        √tr of the bound's rotation (deg) and translation (mm) blocks; None where it does not apply:
        no pixel noise (exact corners), or a design it cannot determine.
    """
    from ..calibration.full_model import full_model_crb

    if noise.pixel_sigma_px <= 0:
        return None, None
    try:
        crb = full_model_crb(design=design, noise=noise, n_touches=n_touches)
    except DegenerateMotionError:
        return None, None
    return crb.rotation_std_deg, crb.translation_std_mm
