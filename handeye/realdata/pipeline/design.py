"""The design-strength stage: how strongly the views' rotations determine X's translation, warned and reported.

:func:`handeye.calibration.design_strength.rotation_content_from_poses` measures it (the largest and median rotation
between two views, and how many times worse X's translation is determined than by views turned 40° apart); this
stage turns it into calibrate's warning (:func:`design_warning`) and its JSON (:func:`design_json`).
"""

from __future__ import annotations

import textwrap
from typing import Any

import numpy as np

from ...core.console import WIDTH
from .records import WarningRecord


def design_warning(design: Any) -> WarningRecord | None:
    """A warning when the views' rotations determine X's translation weakly, else None.

    Parameters
    ----------
    design : RotationContent
        :func:`handeye.calibration.design_strength.rotation_content_from_poses` of the views' carriers.

    Returns
    -------
    WarningRecord or None
        Code ``weak-design``, its sentence with the angles (deg), the factor and the weakest direction.
    """
    if not design.weak:
        return None
    return WarningRecord("weak-design", f"design: {design.summary()}",
                         {"largest_angle_deg": float(np.degrees(design.largest_angle_rad)),
                          "median_angle_deg": float(np.degrees(design.median_angle_rad)),
                          "translation_factor": design.translation_factor, "weakest_direction": design.weakest_direction.tolist()})


def design_json(design: Any) -> dict[str, Any]:
    """The rotation content as the JSON holds it: angles in degrees to 0.01°, the factor to 0.01 (None if infinite).

    Parameters
    ----------
    design : RotationContent
        :func:`~handeye.calibration.design_strength.rotation_content_from_poses` of the views' carriers.

    Returns
    -------
    dict
        ``largest_angle_deg``, ``median_angle_deg``, ``translation_factor``, ``weak``, ``weakest_direction``.
    """
    factor = design.translation_factor
    return {"largest_angle_deg": round(float(np.degrees(design.largest_angle_rad)), 2),
            "median_angle_deg": round(float(np.degrees(design.median_angle_rad)), 2),
            "translation_factor": round(factor, 2) if np.isfinite(factor) else None, "weak": design.weak,
            "weakest_direction": np.round(design.weakest_direction, 3).tolist()}


def design_lines(design: Any) -> list[str]:
    """The console's lines under the observability line: the rotation content in one sentence, wrapped.

    Parameters
    ----------
    design : RotationContent or None
        The views' rotation content; None prints nothing.

    Returns
    -------
    list of str
        ``rotations: …`` wrapped at the console's width, continuations indented.
    """
    if design is None:
        return []
    return textwrap.wrap(f"rotations: {design.summary()}", width=WIDTH, subsequent_indent="  ", break_long_words=False,
                         break_on_hyphens=False)


__all__ = ["design_json", "design_lines", "design_warning"]
