"""File formats, gathered: every name of the data-set files' modules, one import away.

The formats live in four modules, and their names are all reachable here (``formats.write_dataset``,
``from handeye.realdata.formats import dataset_from_visp``):

* :mod:`handeye.realdata.pose_rows` — a pose row ↔ a transform (:func:`transform_from_row`,
  :func:`row_from_transform`, :data:`POSE_FORMATS`, …) and :class:`DatasetError`;
* :mod:`handeye.realdata.filestorage` — OpenCV FileStorage YAML (:func:`read_opencv_yaml`,
  :func:`camera_from_opencv_yaml`);
* :mod:`handeye.realdata.writing` — writing the folder :func:`handeye.realdata.dataset.load_dataset` reads
  (:func:`write_dataset`, :func:`toml_from_dict`);
* :mod:`handeye.realdata.converters` — a data set from ROS-Industrial's ``cal_data.yaml``
  (:func:`dataset_from_ros_industrial`) or ViSP's per-view pose files (:func:`dataset_from_visp`).

This module owns nothing of its own: it is the one place a user (or the docs) names for "the file formats".
"""

from __future__ import annotations

from .converters import (camera_from_ros_industrial, dataset_from_ros_industrial, dataset_from_visp,
                         pose_vector_from_visp_file, target_from_ros_industrial)
from .filestorage import camera_from_opencv_yaml, matrix_from_node, read_opencv_yaml
from .pose_rows import (ANGLE_FORMATS, ANGLE_UNITS, MATRIX_ORTHONORMALITY_TOL, POSE_COLUMNS, POSE_FORMATS,
                        QUATERNION_NORM_TOL, UNIT_SCALES_MM, DatasetError, check_euler_sequence, check_pose_options,
                        row_from_transform, transform_from_row)
from .writing import place_images, toml_from_dict, write_dataset

__all__ = ["ANGLE_FORMATS", "ANGLE_UNITS", "MATRIX_ORTHONORMALITY_TOL", "POSE_COLUMNS", "POSE_FORMATS",
           "QUATERNION_NORM_TOL", "UNIT_SCALES_MM", "DatasetError", "camera_from_opencv_yaml", "camera_from_ros_industrial",
           "check_euler_sequence", "check_pose_options", "dataset_from_ros_industrial", "dataset_from_visp",
           "matrix_from_node", "place_images", "pose_vector_from_visp_file", "read_opencv_yaml", "row_from_transform",
           "target_from_ros_industrial", "toml_from_dict", "transform_from_row", "write_dataset"]
