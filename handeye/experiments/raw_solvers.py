"""What OpenCV's seven solvers return when nothing checks their input first: the raw answers on a design.

``python -m handeye compare`` compares the package's checked methods; the functions here show what the
checks guard against — :func:`raw_solver_outcomes` on a design's exact data, :func:`orbit_centre_offsets`
the concentric orbit's error along its line, :func:`raw_solver_monte_carlo` the raw solvers under noise.
The solvers get the extrinsics unchecked (``check=False``), consistency warnings suppressed.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..calibration.names import SOLVERS
from ..calibration.observability import observability_report
from ..calibration.solvers import HandEyeConsistencyWarning, HandEyeSolution, calibrate_opencv
from ..core.validation import MethodRefused
from ..vision import opencv
from .designs import Design
from .noise import NoiseModel, random_measurements
from .trials import errors_deg_mm, run_trials, summarise_errors, worker_pool


def raw_solver_outcomes(design: Design) -> list[dict[str, Any]]:
    """What each of OpenCV's solvers returns on `design`'s exact data when nothing checks it first.

    One row per solver: whether the rotation is the identity, whether the result is finite, its
    errors against the truth, and the error message where OpenCV raised.

    Parameters
    ----------
    design : Design
        Commanded poses and the truth (its exact extrinsics are given to the solvers).

    Returns
    -------
    list of dict
        Per solver of :data:`~handeye.calibration.names.SOLVERS`: ``solver``, ``identity``, ``finite``,
        ``rotation_error_deg``, ``translation_error_mm`` (NaN where OpenCV raised) and ``raises``.
    """
    rows = []
    for name in SOLVERS:
        row: dict[str, Any] = {"solver": name, "identity": False, "finite": False, "rotation_error_deg": float("nan"),
                               "translation_error_mm": float("nan"), "raises": None}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the raw answer is the point here, consistency warnings aside
                raw = calibrate_opencv(Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=design.Ts_target2cam, method=name, check=False)
        except MethodRefused as exc:  # OpenCV gave up (with check=False nothing else declines); a defect propagates
            row["raises"] = str(exc)
            rows.append(row)
            continue
        X = raw.T_gripper2cam
        row["identity"] = bool(np.allclose(raw.T_cam2gripper[:3, :3], np.eye(3)))
        row["finite"] = bool(np.all(np.isfinite(X)))
        if row["finite"]:
            row["rotation_error_deg"], row["translation_error_mm"] = errors_deg_mm(X, design.T_gripper2cam)
        rows.append(row)
    return rows


def _raw_solution(design: Design, Ts_target2cam: Any, method: str) -> tuple[HandEyeSolution | None, str | None]:
    """OpenCV's raw answer (``check=False``) for `design`'s poses and the given extrinsics, or the message it raised."""
    try:
        with warnings.catch_warnings():
            # the raw answer is the point here: that it does not fit the data is what is being shown
            warnings.simplefilter("ignore", HandEyeConsistencyWarning)
            return calibrate_opencv(Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=Ts_target2cam, method=method,
                                    check=False), None
    except MethodRefused as exc:  # OpenCV gave up; a defect propagates
        return None, str(exc)


def orbit_centre_offsets(design: Design) -> list[dict[str, Any]]:
    """Each raw OpenCV solver's translation error on `design`'s exact data, along and across its orbit line.

    On a concentric orbit every gripper motion fixes one point ``c`` (the observability report's
    ``orbit_centre``, gripper frame, mm).  A linear solver that solves for a rotation and a
    translation together then gains a null vector: the scale of its R traded against its t along
    ``R·c_src`` (``c_src`` the centre in that transform's source frame), and OpenCV's
    minimum-norm solution picks a wrong member of the family.  For ``calibrateHandEye``
    (unknown ``T_cam2gripper``: Andreff) that moves the camera's position in the gripper frame
    along the line from the camera to the centre, ``R_cam2gripper·c_cam = c − t_cam2gripper``;
    for ``calibrateRobotWorldHandEye`` (unknown ``T_gripper2cam``: Li) it moves the flange's
    position in the camera frame along ``R_gripper2cam·c``, i.e. the camera's position in the
    gripper frame along the line from the flange (gripper origin) to the centre, ``c``.  Each
    row splits the error of the solver's camera position in the gripper frame (``δt_cam2gripper``)
    into its component along its line and the rest.  The solvers get the design's exact
    extrinsics, unchecked (``check=False``); consistency warnings are suppressed, the raw answer
    being the point.

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.

    Returns
    -------
    list of dict
        One row per solver of :data:`~handeye.calibration.names.SOLVERS`: ``solver``, ``line``
        (``"camera → centre"`` or ``"flange → centre"``), ``rotation_error_deg``,
        ``translation_error_mm`` (``|δt_cam2gripper|``), ``along_mm`` (its signed component along the
        unit direction of the line), ``across_mm`` (the norm of the rest) and ``raises`` (OpenCV's
        message, or None); the errors are NaN where OpenCV raised or returned non-finite numbers.
    """
    report = observability_report(Ts_gripper2base=design.Ts_gripper2base)
    X = np.asarray(design.T_gripper2cam, dtype=float)
    R_cam2gripper = X[:3, :3].T
    t_cam2gripper = -R_cam2gripper @ X[:3, 3]
    lines = {"camera → centre": report.orbit_centre - t_cam2gripper, "flange → centre": report.orbit_centre}
    rows = []
    for name in SOLVERS:
        line = "camera → centre" if name in opencv.HAND_EYE_METHODS else "flange → centre"
        u = lines[line] / np.linalg.norm(lines[line])
        sol, message = _raw_solution(design, design.Ts_target2cam, name)
        nan = float("nan")
        row: dict[str, Any] = {"solver": name, "line": line, "rotation_error_deg": nan, "translation_error_mm": nan,
                               "along_mm": nan, "across_mm": nan, "raises": message}
        if sol is not None and np.all(np.isfinite(sol.T_cam2gripper)):
            e = sol.T_cam2gripper[:3, 3] - t_cam2gripper
            along = float(e @ u)
            row.update(rotation_error_deg=errors_deg_mm(sol.T_gripper2cam, X)[0], translation_error_mm=float(np.linalg.norm(e)),
                       along_mm=along, across_mm=float(np.linalg.norm(e - along * u)))
        rows.append(row)
    return rows


def _raw_trial(args: tuple) -> dict[str, tuple[float, float, str | None]]:
    design, noise, seed_seq = args
    m = random_measurements(design, noise, rng=np.random.default_rng(seed_seq))
    out = {}
    for name in SOLVERS:
        if m.Ts_target2cam is None:
            out[name] = (float("nan"), float("nan"), "PnP failed")
            continue
        sol, message = _raw_solution(design, m.Ts_target2cam, name)
        rot, trans = errors_deg_mm(sol.T_gripper2cam, design.T_gripper2cam) if sol is not None else (float("nan"), float("nan"))
        out[name] = (rot, trans, message)
    return out


def raw_solver_monte_carlo(design: Design, noise: NoiseModel, *, trials: int, seed: int, workers: int = 1) -> list[dict[str, Any]]:
    """What OpenCV's raw solvers (``check=False``) return on `design` under `noise`, over `trials` random draws.

    Every trial draws one set of measurements (:func:`~handeye.experiments.noise.random_measurements`)
    and feeds the same extrinsics to all seven solvers, unchecked, so the designs the
    observability report refuses can be seen failing; consistency warnings are suppressed.  A
    trial fails for a solver when OpenCV raises or returns non-finite numbers.

    Parameters
    ----------
    design : Design
        Commanded poses and the truth.
    noise : NoiseModel
        The error sources.
    trials : int
        Number of random draws, ≥ 1 (seeded from ``SeedSequence(seed)``; bootstrap from ``[seed, 99]``).
    seed : int
    workers : int
        Processes.

    Returns
    -------
    list of dict
        One row per solver: ``solver``, ``failures``, ``rotation_rms_deg``, ``translation_rms_mm``,
        ``translation_median_mm``, the summaries ``rotation_deg`` and ``translation_mm`` of
        :func:`~handeye.experiments.trials.summarise_errors` (over the trials that did not fail),
        and ``raises``: OpenCV's most frequent message (None if it never raised).
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"`trials`: expected a whole number ≥ 1, got {trials!r}")
    jobs = [(design, noise, s) for s in np.random.SeedSequence(seed).spawn(trials)]
    with worker_pool(workers) as pool:
        results = run_trials(_raw_trial, jobs, pool=pool, progress=False, desc="raw solvers")
    boot = np.random.default_rng([seed, 99])
    rows = []
    for name in SOLVERS:
        rot = summarise_errors([r[name][0] for r in results], rng=boot)
        trans = summarise_errors([r[name][1] for r in results], rng=boot)
        messages = [r[name][2] for r in results if r[name][2] is not None]
        rows.append({"solver": name, "failures": int(trials - min(rot["n"], trans["n"])), "rotation_rms_deg": rot["rms"],
                     "translation_rms_mm": trans["rms"], "translation_median_mm": trans["median"],
                     "rotation_deg": rot, "translation_mm": trans,
                     "raises": max(set(messages), key=messages.count) if messages else None})
    return rows


__all__ = ["orbit_centre_offsets", "raw_solver_monte_carlo", "raw_solver_outcomes"]
