"""Images to measurements: targets, their detection, Zhang calibration and PnP.

* :mod:`~handeye.vision.targets` — targets, detections and the symmetries of a pattern (no OpenCV);
* :mod:`~handeye.vision.orientation` — what the image tells about a detection: plane fit, dots, ordering;
* :mod:`~handeye.vision.symmetry_choice` — each view's ordering of a symmetric target, from the robot motion;
* :mod:`~handeye.vision.jitter` — another machine, emulated (corners moved by a seeded ~1e-5 px);
* :mod:`~handeye.vision.opencv` — the one module importing ``cv2`` (corners, Zhang, PnP, image files), and
  the way in to its two siblings, which take OpenCV from it: :mod:`~handeye.vision.opencv_targets` (every
  target type: detection, drawing, rendering) and :mod:`~handeye.vision.opencv_handeye` (OpenCV's hand-eye
  solvers, raw).
"""
