"""The records the calibrate stages hand one another: a view, one method's result, a warning.

A :class:`WarningRecord` is what a stage returns when it has something to tell the user: a short stable
``code`` (one per kind of warning, listed in :data:`WARNING_CODES`), the ``message`` the user reads (the
sentence the console and the JSON's ``warnings`` show) and the ``numbers`` it was made from.  Stages return
their records; :func:`handeye.realdata.pipeline.run.calibrate_dataset` gathers them in the order the stages run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ...core.validation import Array

#: Every warning's code, and what it means.  One code, one sentence template, one place that makes it.
WARNING_CODES = {
    "intrinsics-coverage": "the views cover few cells of the image: the distortion is poorly determined",
    "intrinsics-few-views": "fewer views than a 5-coefficient distortion model asks for",
    "intrinsics-view-outlier": "one view reprojects far worse than the others under Zhang's intrinsics",
    "target-ordering": "a view's symmetric target ordering could not be resolved from the robot motion",
    "single-tag-pose": "views see a single AprilTag, whose pose from four corners is far coarser than a board's",
    "single-tag-ambiguous": "a single tag's two IPPE poses reproject nearly alike: its pose may be flipped",
    "conventions-forced": "the declared reading of the poses fits far worse than another, and --force went on",
    "observability": "the motions do not determine X well (the observability report is not healthy)",
    "rotation-poor": "the views take few distinct orientations",
    "weak-design": "the rotations between the views are too small to determine X's translation well",
    "robot-priors-nominal": "no [robot] figures declared: the package's nominal arm is assumed",
    "touch-sigma-nominal": "no [touch] sigma_mm declared: the nominal touch σ is assumed",
    "robot-pose-flagged": "ba_full's correction of one view's robot pose is beyond what the declared arm allows",
    "full-fit-chi2": "ba_full's whitened residuals exceed the χ² limit of its degrees of freedom",
    "robot-priors-misfit": "more than half the views need corrections beyond the declared arm: the priors do not fit",
    "holdout-outlier": "a view's held-out reprojection error is an outlier",
    "views-dropped": "a few flagged views were dropped from the answer and every method refitted without them",
    "flagged-most": "most views are flagged: the model, not the views, is at fault, and none was dropped",
    "methods-disagree": "methods consistent with the data disagree by more than the reported interval",
    "sigma-disagreement": "the bootstrap's σ of ba_full exceeds its posterior σ by more than its scatter allows",
    "touch-sigma-missing": "the recommended method reads the touched origin, whose error is not in the bootstrap",
}


@dataclass(frozen=True)
class WarningRecord:
    """One warning a stage returns.

    Attributes
    ----------
    code : str
        Its kind, a key of :data:`WARNING_CODES` (stable: scripts may test it).
    message : str
        The sentence the user reads (the console's ``warnings:`` and the JSON's ``warnings``).
    numbers : mapping of str to float, int, str or None
        The values the message was made from, unrounded (e.g. ``{"image": ..., "mahalanobis": 7.2}``).
    """

    code: str
    message: str
    numbers: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.code not in WARNING_CODES:
            raise ValueError(f"`code`: expected one of {', '.join(WARNING_CODES)}, got {self.code!r}")


@dataclass
class View:
    """One image: whether it is used, why not, and its measurements; `image` names it relative to the data set (:meth:`Dataset.view_name`).

    Mutable: measurement fills the PnP pose and ordering in, and the pipeline the two flags.
    """

    image: str
    used: bool
    reason: str | None = None
    image_points: Array | None = None
    object_points: Array | None = None
    T_target2cam: Array | None = None
    reprojection_px: float | None = None
    symmetry: str | None = None
    holdout_flag: str | None = None
    correction_flag: str | None = None


@dataclass
class MethodResult:
    """One method on the data: its answer (camera → mount frame), or why it was refused, and how it did.

    ``holdout_*``: RMS over the left-out views of the held-out reprojection RMS (px) and of the predicted board
    pose's distance (mm) and angle (deg) from the view's own PnP pose.  ``consistency_*``: the board's pose in its
    holder frame from every view under this answer, its RMS distance (mm) and RMS angle (deg) to their mean
    (:func:`handeye.calibration.solvers.pose_spread`).  ``holdout_T_cam2mount``: each leave-one-out refit's answer (None
    where declined), the jackknife's replicates (:mod:`~handeye.realdata.pipeline.disagreement`).  Mutable: :func:`~handeye.realdata.pipeline.fitting.evaluate`
    fills it in as it goes.
    """

    name: str
    T_cam2mount: Array | None = None
    T_target2holder: Array | None = None
    refused: str | None = None
    holdout_reprojection_px: float | None = None
    holdout_translation_mm: float | None = None
    holdout_rotation_deg: float | None = None
    consistency_translation_mm: float | None = None
    consistency_rotation_deg: float | None = None
    holdout_per_view_px: list[float] = field(default_factory=list)
    holdout_T_cam2mount: list[Array | None] = field(default_factory=list)
    fit: Any = None
    #: K of the K-fold cross-validation the held-out errors come from; None: leave-one-view-out
    #: (:func:`~handeye.realdata.pipeline.fitting.holdout_folds`).
    holdout_folds: int | None = None


class JsonReadable:
    """Read access by the JSON's keys (``rc["chi2"]``), for code written when these results were dicts.

    ``result[key]`` is ``result.to_dict()[key]``: the JSON's value, rounded as the report rounds it.  New code
    reads the named fields.
    """

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def __getitem__(self, key: str) -> Any:
        return self.to_dict()[key]

    def get(self, key: str, default: Any = None) -> Any:
        """The JSON's value of `key`, or `default` when the JSON has no such key."""
        return self.to_dict().get(key, default)


__all__ = ["JsonReadable", "MethodResult", "View", "WARNING_CODES", "WarningRecord"]
