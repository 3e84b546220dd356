"""One look per hand-eye method: the colour and marker every figure draws it with.

:data:`METHOD_COLOURS` and :data:`METHOD_MARKERS` are the one place a method's look is set (a new method needs
one entry in each; a name missing here is drawn in grey dots, :func:`method_style`).  No matplotlib is needed
to read them: they are plain colour strings and marker codes.
"""

from __future__ import annotations

#: One colour per hand-eye method, used by every figure that shows methods: warm colours for the
#: translation designs (the paper's kind), cool ones for OpenCV's rotation-design solvers, green
#: for the reprojection bundle adjustment, black for the full-model bundle adjustment.
METHOD_COLOURS = {
    "paper": "#d62728", "paper_polar": "#ff9896", "procrustes": "#e7ba52", "centroid": "#ff7f0e",
    "ba_translation": "#8c564b", "ba_reprojection": "#2ca02c", "ba_full": "#000000",
    "tsai": "#17becf", "park": "#1f77b4", "horaud": "#9467bd", "andreff": "#bcbd22",
    "daniilidis": "#7f7f7f", "shah": "#393b79", "li": "#e377c2",
}
#: One marker per method (a second cue where colours are close or lines overlap, e.g. tsai and park).
METHOD_MARKERS = {
    "paper": "o", "paper_polar": "v", "procrustes": "P", "centroid": "s", "ba_translation": "D",
    "ba_reprojection": "^", "ba_full": "*", "tsai": "x", "park": "o", "horaud": "<", "andreff": ">",
    "daniilidis": "d", "shah": "h", "li": "p",
}
_UNKNOWN_METHOD = {"color": "0.45", "marker": "."}


def method_style(name: str) -> dict[str, str]:
    """The colour and marker every figure uses for a hand-eye method.

    Parameters
    ----------
    name : str
        The method's name (:data:`handeye.calibration.names.METHODS`, e.g. ``"paper"``, ``"park"``).

    Returns
    -------
    style : dict
        ``{"color": …, "marker": …}``, ready to pass to a matplotlib plot call; grey dots for a name not in
        :data:`METHOD_COLOURS`.
    """
    if name not in METHOD_COLOURS:
        return dict(_UNKNOWN_METHOD)
    return {"color": METHOD_COLOURS[name], "marker": METHOD_MARKERS[name]}
