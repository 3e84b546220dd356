"""The paper's procedure on inputs named by its symbols (eq. 7–13 as the paper applies them).

The paper's symbols map to frames once, here: ``W1, W2, W3`` are ``T_target2cam`` at the positions
A, B, C; ``a, a2`` (a′) the gripper-side unit shifts (the printed vectors read literally, as eq. 4's
shift of a fixed point in the gripper frame; :mod:`handeye.paper.readings` tests the other readings);
``eR, eT`` the rotation and translation of ``T_base2gripper`` at A; ``bP`` the touched board origin in the base frame; the outputs ``A, B`` are
the direction bases of eq. 10, ``R, T`` the parts of X = ``T_gripper2cam``, ``eP`` and ``cP`` the
board origin in the gripper and camera frames.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..core.transforms import transform_from
from ..core.validation import Array
from .data import Paper
from .method import calibrate_translations_touch

#: Inputs of the paper's procedure (paper symbols).
INPUTS = ("W1", "W2", "W3", "a", "a2", "eR", "eT", "bP")


def paper_procedure(values: Mapping[str, Array], *, method: str = "paper", touch_view: int = 0) -> dict[str, Array]:
    """The paper's procedure on inputs given in its symbols; returns A, B, R, eP, cP, T, X.

    Parameters
    ----------
    values : mapping
        ``W1, W2, W3`` (4, 4) board → camera at A, B, C; ``a, a2`` (3,); ``eR`` (3, 3) and
        ``eT`` (3,), base → gripper at A; ``bP`` (3,) the touched origin in the base frame.
    method : str
        Orthonormalisation of eq. 11 (:data:`handeye.paper.method.ROTATION_METHODS`; ``"paper"``: none).
    touch_view : int
        The view (0, 1, 2 for A, B, C) whose extrinsics give cP.

    Returns
    -------
    dict of str to ndarray
        ``A``, ``B`` (3, 3) the bases of eq. 10 (gripper, camera); ``R`` (3, 3) gripper → camera (eq. 11);
        ``eP``, ``cP`` (3,) the touched point in the gripper and camera frames, mm; ``T`` (3,) (eq. 12), mm;
        ``X`` (4, 4) gripper → camera.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    cal = calibrate_translations_touch(
        Ts_target2cam=np.stack([values["W1"], values["W2"], values["W3"]]),
        u_gripper=values["a"],
        u2_gripper=values["a2"],
        T_base2gripper=transform_from(R=values["eR"], t=values["eT"]),
        p_base=values["bP"],
        touch_view=touch_view,
        method=method,
    )
    return {"A": cal.basis_gripper, "B": cal.basis_cam, "R": cal.R_gripper2cam, "eP": cal.p_gripper,
            "cP": cal.p_cam, "T": cal.t_gripper2cam, "X": cal.T_gripper2cam}


def input_values(paper: Paper, corrections: Mapping[str, Array]) -> dict[str, Array]:
    """The procedure's inputs as printed, with the audit's single-entry corrections applied.

    Parameters
    ----------
    paper : Paper
        The printed numbers.
    corrections : mapping of str to ndarray
        Symbol → corrected value (:func:`handeye.paper.audit.corrections`); symbols not listed are taken as printed.

    Returns
    -------
    dict of str to ndarray
        Every input symbol (:data:`INPUTS`: W1–W3, a, a2, eR, eT, bP) as float64, mm.
    """
    return {k: np.array(corrections.get(k, paper.value(k)), dtype=float) for k in INPUTS}
