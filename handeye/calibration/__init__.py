"""Hand-eye calibration from measurements: observability, OpenCV's solvers, the package's estimators,
the method registry (one entry per method, :mod:`handeye.calibration.registry`), and uncertainty
(Cramér–Rao bounds, propagated covariance)."""
