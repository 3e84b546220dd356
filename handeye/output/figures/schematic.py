"""The primer's schematic (notebook 00): the four frames of hand-eye calibration, for either setup.

:func:`plot_frames_schematic` draws one setup (eye-in-hand or eye-to-hand) on a 2D axes: a sketch of the arm,
the camera and the board, one dot per frame, and one arrow per transform ``T_<src>2<dst>`` drawn from src to dst:
solid for what is measured (the controller's pose, the camera's extrinsics), dashed for what is unknown and
constant (the hand-eye transform and the board's pose).  :func:`figure_frames_schematic` puts both setups side
by side.
"""

from __future__ import annotations

from ...core.setups import SETUPS, setup_named
from .canvas import new_figure, rectangle

#: The set-ups :func:`plot_frames_schematic` draws: both (:data:`handeye.core.setups.SETUPS`).
SCHEMATIC_SETUPS = SETUPS

# Frame positions in the sketch (arbitrary drawing units), per set-up, and where each frame's name goes (points).
_SCHEMATIC_FRAMES = {
    "eye_in_hand": {"base": (0.0, 0.0), "gripper": (3.2, 3.6), "cam": (4.4, 3.1), "target": (4.4, 0.0)},
    "eye_to_hand": {"base": (0.0, 0.0), "gripper": (3.2, 3.6), "cam": (6.6, 2.4), "target": (4.3, 2.4)},
}
_SCHEMATIC_NAME_OFFSETS = {
    "eye_in_hand": {"base": (8, 6), "gripper": (-62, 4), "cam": (10, 4), "target": (8, 6)},
    "eye_to_hand": {"base": (8, 6), "gripper": (-62, 4), "cam": (8, 10), "target": (-52, -16)},
}

# (src, dst, label, measured?, label centre in drawing units, curvature of the arrow)
_SCHEMATIC_ARROWS = {
    "eye_in_hand": [
        ("gripper", "base", "T_gripper2base\n(controller: known)", True, (0.1, 2.6), 0.25),
        ("cam", "gripper", "T_cam2gripper\n(hand-eye: unknown)", False, (5.0, 4.15), -0.5),
        ("target", "cam", "T_target2cam\n(extrinsics: measured)", True, (5.9, 1.5), -0.25),
        ("target", "base", "T_target2base\n(board: unknown, fixed)", False, (2.2, -0.6), 0.25),
    ],
    "eye_to_hand": [
        ("gripper", "base", "T_gripper2base\n(controller: known)", True, (0.1, 2.6), 0.25),
        ("cam", "base", "T_cam2base\n(hand-eye: unknown)", False, (4.4, -0.55), -0.25),
        ("target", "cam", "T_target2cam\n(extrinsics: measured)", True, (5.5, 3.2), -0.3),
        ("target", "gripper", "T_target2gripper\n(board on the gripper:\nunknown, fixed)", False, (2.6, 1.55), -0.4),
    ],
}

_SCHEMATIC_TITLES = {"eye_in_hand": "eye-in-hand (the paper's): camera on the gripper",
           "eye_to_hand": "eye-to-hand: camera fixed, board on the gripper"}

_SCHEMATIC_KNOWN, _SCHEMATIC_UNKNOWN = "#1f77b4", "#d62728"


def _check_schematic_setup(setup: str) -> str:
    return setup_named(setup).name


def _schematic_sketch(ax, setup: str, frames: dict[str, tuple[float, float]]) -> None:
    """The arm (base block, two links, a wrist), the camera box and the board, in light grey."""
    grey = "0.75"
    bx, by = frames["base"]
    gx, gy = frames["gripper"]
    ax.add_patch(rectangle((bx - 0.5, by - 0.35), 1.0, 0.35, color=grey, zorder=0))
    elbow = (bx + 0.9, by + 2.6)
    ax.plot([bx, elbow[0], gx], [by, elbow[1], gy], color=grey, lw=7, solid_capstyle="round", zorder=0)
    ax.plot([gx, gx], [gy, gy - 0.45], color=grey, lw=4, zorder=0)  # the tool
    cx, cy = frames["cam"]
    if setup_named(setup).camera_on_gripper:
        ax.plot([gx, cx], [gy, cy], color=grey, lw=3, zorder=0)  # the bracket
        board = rectangle((frames["target"][0] - 0.9, frames["target"][1] - 0.08), 1.8, 0.16, color="0.35", zorder=0)
        ax.plot([cx, cx - 0.35], [cy, cy - 1.4], color="0.85", lw=1, ls=":", zorder=0)  # field of view
        ax.plot([cx, cx + 0.35], [cy, cy - 1.4], color="0.85", lw=1, ls=":", zorder=0)
    else:
        ax.plot([cx, cx], [cy, -0.35], color=grey, lw=3, zorder=0)  # the camera's stand
        tx, ty = frames["target"]
        ax.plot([gx, gx, tx], [gy - 0.45, ty + 0.75, ty + 0.75], color=grey, lw=3, zorder=0)  # the board's holder
        board = rectangle((tx - 0.08, ty - 0.75), 0.16, 1.5, color="0.35", zorder=0)
        ax.plot([cx, cx - 1.6], [cy, cy + 0.5], color="0.85", lw=1, ls=":", zorder=0)  # field of view
        ax.plot([cx, cx - 1.6], [cy, cy - 0.5], color="0.85", lw=1, ls=":", zorder=0)
    ax.add_patch(board)
    ax.add_patch(rectangle((cx - 0.25, cy - 0.18), 0.5, 0.36, color="0.55", zorder=0))  # the camera body


def plot_frames_schematic(setup: str = "eye_in_hand", *, ax=None):
    """Draw the frames base, gripper, cam, target of one set-up and the transforms between them; returns `ax`.

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"}
        Camera on the gripper (the paper's) or fixed in the workspace with the board on the gripper.
    ax : matplotlib Axes, optional
        A 2D axes to draw on (a new figure's if None).

    Returns
    -------
    ax : matplotlib Axes
        Each arrow runs from a transform's source frame to its destination frame (``T_a2b`` maps
        coordinates in a to coordinates in b); solid blue: measured in every view; dashed red:
        unknown and constant.
    """
    setup = _check_schematic_setup(setup)
    if ax is None:
        ax = new_figure(figsize=(6.4, 4.8)).add_subplot(1, 1, 1)
    frames = _SCHEMATIC_FRAMES[setup]
    _schematic_sketch(ax, setup, frames)
    for name, (x, y) in frames.items():
        ax.plot(x, y, "o", color="black", ms=6, zorder=3)
        ax.annotate(name, (x, y), xytext=_SCHEMATIC_NAME_OFFSETS[setup][name], textcoords="offset points", fontsize=11,
                    fontweight="bold", zorder=4)
    for src, dst, label, measured, (mx, my), rad in _SCHEMATIC_ARROWS[setup]:
        colour = _SCHEMATIC_KNOWN if measured else _SCHEMATIC_UNKNOWN
        ax.annotate("", xy=frames[dst], xytext=frames[src], zorder=2,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.8, "ls": "-" if measured else "--",
                                "shrinkA": 7, "shrinkB": 7, "connectionstyle": f"arc3,rad={rad}"})
        ax.text(mx, my, label, color=colour, fontsize=8.5, ha="center", va="center", family="monospace", zorder=4,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85})
    ax.set_title(_SCHEMATIC_TITLES[setup], fontsize=11)
    ax.set_xlim(-2.6, 7.7)
    ax.set_ylim(-1.4, 4.8)
    ax.set_aspect("equal")
    ax.axis("off")
    return ax


def figure_frames_schematic():
    """Both set-ups side by side, with a one-line key.

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    fig = new_figure(figsize=(13.0, 5.0), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, setup in zip(axes, SCHEMATIC_SETUPS):
        plot_frames_schematic(setup, ax=ax)
    fig.suptitle("The frames of hand-eye calibration; an arrow T_a2b runs from frame a to frame b "
                 "(p_b = T_a2b @ p_a). Solid blue: measured in every view; dashed red: unknown, constant", fontsize=10)
    return fig
