"""The paper's figures, regenerated, and the plots of the study and of a real calibration.

* Figure 1 — the frames base, gripper (end-effector), camera, board and the transforms between them;
* Figure 2 — the arm's kinematic model with its D-H link frames;
* Figure 3 — a photograph in the paper; here the simulated camera's rendered view at position A
  and the arm in the scene;
* Figure 4 — the extrinsics: board poses W1–W3 in the camera frame, from the printed values and
  from the simulation, side by side;
* Figures 5–6 — the accuracy study (:func:`figure_study`), and the plots of a real calibration
  (``calibrate --plots``, notebook 10).

Every plot that shows a hand-eye method draws it with :func:`method_style` (one colour and one
marker per method name, :data:`METHOD_COLOURS`, :data:`METHOD_MARKERS`), so a method looks the same
in every figure.  Legends sit outside the data (below the axes, in an empty panel, or beside them);
every axis names its unit.  :func:`write_figures` writes each as PNG and SVG with identical bytes on
every run (fixed SVG hash salt, no dates or software stamps in the metadata).

The package's modules, each owning one thing (every name is re-exported here, so
``handeye.output.figures.<name>`` is the one path to use):

* :mod:`.canvas` — the drawing surface: the only module of the package that imports matplotlib;
* :mod:`.style` — one colour and one marker per method;
* :mod:`.drawing` — the primitives ``plot_frame``, ``plot_board``, ``plot_arm``, ``plot_board_in_image``;
* :mod:`.paper` — Figures 1–4 and :func:`write_figures`;
* :mod:`.study` — Figures 5–6;
* :mod:`.calibration` — the plots of a real calibration;
* :mod:`.schematic` — the primer's frames schematic.
"""

from .calibration import (figure_calibration_consistency, figure_calibration_frames, figure_calibration_residuals,
                          write_calibration_plots)
from .canvas import label_points, save_figure
from .drawing import plot_arm, plot_board, plot_board_in_image, plot_frame
from .paper import (FIGURE_SEED, FIGURES, figure_arm, figure_extrinsics, figure_frames, figure_images, figure_scene,
                    write_figures)
from .schematic import SCHEMATIC_SETUPS, figure_frames_schematic, plot_frames_schematic
from .study import FACTOR_AXES, STUDY_FIGURES, figure_study
from .style import METHOD_COLOURS, METHOD_MARKERS, method_style

__all__ = [
    "FACTOR_AXES", "FIGURES", "FIGURE_SEED", "METHOD_COLOURS", "METHOD_MARKERS", "SCHEMATIC_SETUPS", "STUDY_FIGURES",
    "figure_arm", "figure_calibration_consistency", "figure_calibration_frames", "figure_calibration_residuals",
    "figure_extrinsics", "figure_frames", "figure_frames_schematic", "figure_images", "figure_scene", "figure_study",
    "label_points", "method_style", "plot_arm", "plot_board", "plot_board_in_image", "plot_frame",
    "plot_frames_schematic", "save_figure", "write_calibration_plots", "write_figures",
]
