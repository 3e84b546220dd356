"""handeye: reproduction of *A hand-eye calibration method for 6 DOF robot* (Liu, He, Ping, Qi).

Transforms are named ``T_<src>2<dst>`` (``p_dst = T_src2dst @ p_src``), in millimetres and
radians.  The paper's X is ``T_gripper2cam``; OpenCV's ``calibrateHandEye`` returns its
inverse, ``T_cam2gripper``.  Importing the package does no work.
"""

from .audit import Finding, classify_discrepancy
from .method import (
    EQUATION_OUTPUTS,
    ROTATION_METHODS,
    TranslationTouchCalibration,
    basis_from_directions,
    calibrate_translations_touch,
    displacement_from_extrinsics,
    gripper_direction_from_base_motion,
    point_in_gripper_from_touch,
    rotation_from_translations,
    translation_from_touch,
)
from .metrics import (
    ax_xb_residual,
    camera_motion_from_extrinsics,
    gripper_motion_from_poses,
    motions_from_products,
    products_from_motions,
    residual_angle_translation,
    residual_jacobian,
    undetectable_directions,
)
from .paper import SYMBOLS, Paper, PrintedQuantity, load_paper, paper_from_dict, raw_paper_data, rounding_orthonormality_bound
from .reproduce import Report, build_report, first_order_bound, format_report, input_values, paper_procedure
from . import audit, synthetic
from .transforms import (
    apply_transform,
    geodesic_angle,
    invert_transform,
    matrix_from_rotvec,
    rotation_angle,
    rotation_from_matrix,
    skew,
    transform_from,
)
from .validation import (
    DegenerateMotionError,
    check_array,
    check_not_parallel,
    check_rotation,
    check_transform,
    check_transforms,
    check_unit_vector,
    check_vector,
    orthonormality_error,
)

__version__ = "0.1.0"
