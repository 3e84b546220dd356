"""handeye: reproduction of *A hand-eye calibration method for 6 DOF robot* (Liu, He, Ping, Qi).

Transforms are named ``T_<src>2<dst>`` (``p_dst = T_src2dst @ p_src``), in millimetres and
radians.  The paper's X is ``T_gripper2cam``; OpenCV's ``calibrateHandEye`` returns its
inverse, ``T_cam2gripper``.  Importing the package does no work.

The folders read in the order of the story:

* :mod:`handeye.core` — transforms, validators, AX = XB metrics;
* :mod:`handeye.paper` — the paper's data, its method, the errata audit, the reproduction report;
* :mod:`handeye.world` — the simulated arm, camera, board, renderer and the paper's scene;
* :mod:`handeye.vision` — detection, Zhang calibration, PnP (OpenCV);
* :mod:`handeye.calibration` — observability, OpenCV's solvers, estimators, uncertainty;
* :mod:`handeye.experiments` — noise model, designs, trials, simulation, comparison, study, planning;
* :mod:`handeye.output` — figures, notebook display, command line.

Submodules are reachable by their short names too (``he.camera``, ``from handeye import study``),
imported on first use.  So are the entry points a user reaches for first (:data:`FUNCTIONS`):

* ``he.estimate_x(method, Ts_gripper2base=…, Ts_target2cam=…)`` — X = ``T_gripper2cam`` by any method;
* ``he.load_dataset(folder)`` and ``he.calibrate_dataset(dataset, rng=…)`` — a real arm's images and poses;
* ``he.calibrate_hand_eye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, method="park")`` —
  ``cv2.calibrateHandEye``'s signature and result (``R_cam2gripper``, ``t_cam2gripper``) with this
  package's checks (docs/from_opencv.md).
"""

from importlib import import_module
from typing import TYPE_CHECKING

#: The package's version, its one source (pyproject.toml reads it; ``handeye --version`` prints it).
__version__ = "0.1.0"

from .core.metrics import (
    ax_xb_residual,
    camera_motion_from_extrinsics,
    gripper_motion_from_poses,
    motions_from_products,
    products_from_motions,
    residual_angle_translation,
    residual_jacobian,
    undetectable_directions,
    x_error,
)
from .core.transforms import (
    apply_transform,
    geodesic_angle,
    invert_transform,
    matrix_from_rotvec,
    rotation_angle,
    rotation_from_matrix,
    rotvec_from_matrix,
    skew,
    transform_from,
)
from .core.validation import (
    DegenerateMotionError,
    MethodRefused,
    check_array,
    check_not_parallel,
    check_rotation,
    check_transform,
    check_transforms,
    check_unit_vector,
    check_vector,
    orthonormality_error,
)
from .paper.audit import Finding, classify_discrepancy
from .paper.data import SYMBOLS, Paper, PrintedQuantity, load_paper, paper_from_dict, raw_paper_data, rounding_orthonormality_bound
from .paper.method import (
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
from .paper.procedure import INPUTS, input_values, paper_procedure
from .paper.propagation import first_order_bound
from .paper.reproduce import Report, build_report, format_report

#: Short names of the submodules (``he.camera`` is :mod:`handeye.world.camera`), imported on first use.
SUBMODULES = {
    "transforms": "core.transforms", "validation": "core.validation", "metrics": "core.metrics", "numerics": "core.numerics",
    "console": "core.console", "motions": "core.motions", "setups": "core.setups",
    "method": "paper.method", "procedure": "paper.procedure", "propagation": "paper.propagation",
    "audit": "paper.audit", "reproduce": "paper.reproduce", "synthetic": "paper.synthetic", "readings": "paper.readings",
    "robot": "world.robot", "camera": "world.camera", "render": "world.render", "scene": "world.scene",
    "opencv": "vision.opencv",
    "observability": "calibration.observability", "solvers": "calibration.solvers", "estimators": "calibration.estimators",
    "uncertainty": "calibration.uncertainty", "full_model": "calibration.full_model",
    "noise": "experiments.noise", "designs": "experiments.designs", "trials": "experiments.trials",
    "simulate": "experiments.simulate", "compare": "experiments.compare", "study": "experiments.study",
    "planning": "experiments.planning",
    "figures": "output.figures", "display": "output.display", "cli": "output.cli",
    "exercises": "output.exercises", "teaching": "output.teaching", "book": "output.book",
    "opencv_compat": "calibration.opencv_compat", "registry": "calibration.registry",
    "design_strength": "calibration.design_strength",
}

#: Functions offered at the top level and the modules they live in, imported on first use (the real-data
#: pipeline pulls in scipy.stats: ~1 s that ``import handeye`` and ``handeye reproduce`` need not pay).
FUNCTIONS = {
    "estimate_x": "calibration.methods",
    "calibrate_hand_eye": "calibration.opencv_compat",
    "load_dataset": "realdata.dataset",
    "calibrate_dataset": "realdata.calibrate",
}

if TYPE_CHECKING:  # what the names above are, for type checkers and editors
    from .calibration.methods import estimate_x
    from .calibration.opencv_compat import calibrate_hand_eye
    from .realdata.calibrate import calibrate_dataset
    from .realdata.dataset import load_dataset


def __getattr__(name: str):
    if name in SUBMODULES:
        module = import_module(f".{SUBMODULES[name]}", __name__)
        globals()[name] = module
        return module
    if name in FUNCTIONS:
        function = getattr(import_module(f".{FUNCTIONS[name]}", __name__), name)
        globals()[name] = function
        return function
    raise AttributeError(f"module 'handeye' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(SUBMODULES) | set(FUNCTIONS))
