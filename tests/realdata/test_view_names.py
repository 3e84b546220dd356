"""Views are named by their image's path relative to the data set, uniquely, in natural order, in every report.

The regression: a data set stored as ``pose_00/image.png`` … showed every view as "image.png" on the residual
plot's axis, a skipped view lost its folder, and the console kept the last 24 characters of a name. How a data set
names and orders its views on loading: tests/realdata/test_dataset_loading.py (its `nested` folder).
"""

from types import SimpleNamespace

import numpy as np

from handeye.calibration.full_model import FullModelPriors
from handeye.realdata.calibrate import (Interval, RobotCorrections, Sigma, Uncertainty, View, ViewCorrection,
                                        format_result)

def _result_with(names):
    views = [View(image=n, used=False, reason="no chessboard found") for n in names]
    rows = tuple(ViewCorrection(image=n, position_mm=np.array([0.1, 0.0, 0.0]), rotation_rad=np.radians([0.01, 0.0, 0.0]), mahalanobis=2.0,
                                flagged=False, source="the fit") for n in names)
    priors = FullModelPriors(pixel_sigma_px=0.3, repeatability_sigma_mm=0.028, jitter_sigma_rad=float(np.radians(0.005)))
    return views, RobotCorrections(priors=priors, dof=6, chi2=1.0, chi2_dof=3, chi2_limit=9.0, mahalanobis_limit=4.7, views=rows,
                                   abandoned=False)


def test_the_console_prints_whole_names():
    """The robot-corrections table and the skipped views show each name whole (not its last 24 characters)."""
    names = [f"session_2026_12_21/camera_left/pose_{k:02d}/image.png" for k in range(3)]
    views, corrections = _result_with(names)
    lines = _corrections_lines(SimpleNamespace(views=views, robot_corrections=corrections))
    for n in names:
        assert any(line.startswith(f"  {n} ") for line in lines), lines
        assert f"  {n}: no chessboard found" in lines


def _corrections_lines(fake):
    """format_result's output for a result whose calibration parts are stubbed (only the view listings are read)."""
    T = np.eye(4)
    best = SimpleNamespace(name="park", T_cam2mount=T, refused=None, holdout_reprojection_px=1.0, holdout_translation_mm=1.0,
                           holdout_rotation_deg=0.1, consistency_translation_mm=1.0, consistency_rotation_deg=0.1)
    none = Sigma(None, None, "none")
    unc = Uncertainty(model=none, bootstrap=none, interval=Interval(None, None, 0.9973, "none"))
    d = {"T_cam2gripper": T.tolist(), "translation_m": [0.0, 0.0, 0.0], "quaternion_xyzw": [0.0, 0.0, 0.0, 1.0]}
    result = SimpleNamespace(**vars(fake), to_dict=lambda: d, setup="eye_in_hand", dataset=SimpleNamespace(root=SimpleNamespace(name="set")),
                             intrinsics_source="given", camera=SimpleNamespace(fx=1.0, fy=1.0, cx=1.0, cy=1.0), intrinsics_rms_px=None,
                             observability=SimpleNamespace(summary="healthy"), methods=[best], why="park: asked for",
                             recommended="park", warnings=[], uncertainty=unc, design=None)
    return format_result(result).splitlines()


def test_the_residual_plot_labels_every_view_by_its_relative_name():
    from handeye.output import figures

    names = [f"pose_{k:02d}/image.png" for k in range(4)]
    views = [SimpleNamespace(image=n, used=True, reprojection_px=0.2, holdout_flag=None) for n in names]
    best = SimpleNamespace(name="park", holdout_per_view_px=[1.0, 1.2, 0.9, 1.1])
    fig = figures.figure_calibration_residuals(SimpleNamespace(views=views, best=best, dataset=SimpleNamespace(root=SimpleNamespace(name="set"))))
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == names
