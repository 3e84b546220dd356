"""The stages of ``calibrate`` (:mod:`handeye.realdata.calibrate` is their public path), one module each:

``records`` (the view, a method's result, a warning), ``measurement`` (detection, intrinsics, PnP, orderings),
``conventions`` (the readings of the pose file), ``fitting`` (every method on the views, cross-validated),
``crossval`` (the design checks, the recommendation, the outlier views), ``priors`` and ``corrections``
(``ba_full``'s priors and robot-pose corrections), ``uncertainty`` and ``bootstrap`` (the answer's σ and
interval), ``report`` (the JSON and the console text) and ``run`` (the stages in order).  Nothing is imported
here: importing the package costs nothing.
"""
