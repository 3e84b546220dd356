"""The one list of hand-eye method names, grouped by the motions they need.

* :data:`TRANSLATION_METHODS` — pure translations of the arm plus a touch of the board origin
  (the paper's kind of design): ``paper`` is eq. 11 as printed (not orthonormalised),
  ``paper_polar`` the same projected to the nearest rotation; ``procrustes`` and ``centroid`` its
  least-squares generalisations; ``ba_translation`` a bundle adjustment of every corner;
* :data:`ROTATION_DESIGN_METHODS` — rotations about non-parallel axes: OpenCV's seven
  :data:`SOLVERS` and ``ba_reprojection``, the reprojection bundle adjustment;
* :data:`FULL_MODEL_METHODS` — either kind of design: ``ba_full``, the bundle adjustment of the
  whole measurement chain (X, the board, every robot pose's error, the intrinsics, the touch) of
  :mod:`handeye.calibration.full_model`.

The method registry (:mod:`handeye.calibration.registry`) is built from these tuples, in the order of
:data:`METHODS`, and adds what each method needs; the modules below the registry (the solvers, the
estimators, the observability report) read the names from here.

References
----------
Tsai and Lenz 1989, Park and Martin 1994, Horaud and Dornaika 1995, Andreff et al. 2001, Daniilidis 1999,
Shah 2013, Li et al. 2010 (OpenCV's seven solvers): the full entries are in :mod:`handeye.calibration.registry`.
"""

SOLVERS = ("tsai", "park", "horaud", "andreff", "daniilidis", "shah", "li")
TRANSLATION_METHODS = ("paper", "paper_polar", "procrustes", "centroid", "ba_translation")
ROTATION_DESIGN_METHODS = SOLVERS + ("ba_reprojection",)
FULL_MODEL_METHODS = ("ba_full",)
METHODS = TRANSLATION_METHODS + ("ba_reprojection",) + FULL_MODEL_METHODS + SOLVERS


def check_method(name: str, *, allowed: tuple[str, ...] = METHODS, argument: str = "method") -> str:
    """Return `name` if it is one of `allowed`, else raise ``ValueError`` listing them.

    Parameters
    ----------
    name : str
        A method's name.
    allowed : tuple of str
        The names accepted (default :data:`METHODS`).
    argument : str
        The argument's name, for the message.

    Returns
    -------
    str
        `name`.
    """
    if not isinstance(name, str) or name not in allowed:
        raise ValueError(f"`{argument}`: expected one of {', '.join(allowed)}, got {name!r}")
    return name
