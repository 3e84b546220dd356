"""Drawing primitives shared by the figures: a frame's axes, the board, the arm, the board as the camera images it.

Each ``plot_*`` takes ``ax=None`` (a new axes then) and returns the axes it drew on; lengths are mm, poses are
``T_<src>2<dst>`` (4, 4) homogeneous transforms.
"""

from __future__ import annotations

import numpy as np

from ...core.validation import Array
from ...world.camera import Checkerboard
from ...world.robot import link_frames
from ...world.scene import Scene
from .canvas import new_axes3d, new_figure

_AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")


def plot_frame(T_frame2world: Array, label: str, *, ax=None, length: float = 100.0):
    """Draw a frame's x, y, z axes (red, green, blue) at its origin, with a label.

    An empty `label` draws no text (the figures place their labels apart with :func:`~.canvas.label_points`).

    Parameters
    ----------
    T_frame2world : ndarray, shape (4, 4)
        The frame's pose in the axes' frame ("world": the base in the paper's figures), mm.
    label : str
        Text at the origin ("" for none).
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        The 3D axes to draw on (a new figure's if None).
    length : float
        Length of each drawn axis, mm.

    Returns
    -------
    ax
        The axes drawn on.
    """
    ax = ax if ax is not None else new_axes3d(new_figure(), 1, 1, 1)
    o = T_frame2world[:3, 3]
    for k in range(3):
        d = T_frame2world[:3, k] * length
        ax.quiver(o[0], o[1], o[2], d[0], d[1], d[2], color=_AXIS_COLOURS[k], linewidth=1.5, arrow_length_ratio=0.15)
    if label:
        ax.text(o[0], o[1], o[2], f"  {label}", fontsize=9)
    return ax


def plot_board(T_target2world: Array, board: Checkerboard, *, ax=None, color: str = "k", label: str | None = None, linestyle: str = "-"):
    """Draw the board's squares area as an outline and mark its origin.

    Parameters
    ----------
    T_target2world : ndarray, shape (4, 4)
        The board's pose in the axes' frame, mm.
    board : Checkerboard
        Its squares' extent (mm).
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        The 3D axes to draw on (a new figure's if None).
    color : str
        Colour of the outline and of the origin's dot.
    label : str, optional
        The outline's entry in a legend (none if None).
    linestyle : str
        matplotlib line style of the outline.

    Returns
    -------
    ax
        The axes drawn on.
    """
    ax = ax if ax is not None else new_axes3d(new_figure(), 1, 1, 1)
    x0, x1, y0, y1 = board.checker_extent
    outline = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0], [x0, y0, 0]], dtype=float)
    pts = outline @ T_target2world[:3, :3].T + T_target2world[:3, 3]
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=color, linestyle=linestyle, label=label)
    o = T_target2world[:3, 3]
    ax.scatter([o[0]], [o[1]], [o[2]], color=color, s=12)
    return ax


def plot_arm(scene: Scene, q: Array, *, ax=None, frames: bool = False, length: float = 60.0):
    """Draw the arm's links through its D-H frame origins (and the frames themselves, unlabelled).

    Parameters
    ----------
    scene : Scene
        Holds the arm (standard D-H links, mm).
    q : array_like, shape (n,)
        Joint angles, radians.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        The 3D axes to draw on (a new figure's if None).
    frames : bool
        Also draw each link frame's axes.
    length : float
        Length of those axes, mm.

    Returns
    -------
    ax
        The axes drawn on.
    """
    ax = ax if ax is not None else new_axes3d(new_figure(), 1, 1, 1)
    Ts = link_frames(scene.arm, q)
    p = Ts[:, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", color="0.35", linewidth=3, markersize=4)
    if frames:
        for T in Ts:
            plot_frame(T, "", ax=ax, length=length)
    return ax


def plot_board_in_image(camera, T_target2cam: Array, board: Checkerboard, *, ax=None, color: str = "k", label: str | None = None):
    """Draw the board's outline and origin as the camera sees them (pixel coordinates, distortion applied).

    Parameters
    ----------
    camera : PinholeCamera
        Intrinsics (px) and distortion.
    T_target2cam : ndarray, shape (4, 4)
        Board → camera pose, mm.
    board : Checkerboard
        Its squares' extent (mm).
    ax : matplotlib.axes.Axes, optional
        A 2D axes in pixel coordinates (a new figure's if None).
    color : str
        Line and marker colour.
    label : str, optional
        Legend label of the outline.

    Returns
    -------
    ax
        The axes drawn on.
    """
    ax = ax if ax is not None else new_figure().add_subplot(1, 1, 1)
    from ...world.camera import distort_normalized

    x0, x1, y0, y1 = board.checker_extent
    t = np.linspace(0.0, 1.0, 20)
    edge = np.concatenate([np.column_stack([x0 + (x1 - x0) * t, np.full_like(t, y0)]),
                           np.column_stack([np.full_like(t, x1), y0 + (y1 - y0) * t]),
                           np.column_stack([x1 - (x1 - x0) * t, np.full_like(t, y1)]),
                           np.column_stack([np.full_like(t, x0), y1 - (y1 - y0) * t])])
    pts = np.column_stack([edge, np.zeros(len(edge))]) @ T_target2cam[:3, :3].T + T_target2cam[:3, 3]
    uv = distort_normalized(camera, pts[:, :2] / pts[:, 2:3]) * [camera.fx, camera.fy] + [camera.cx, camera.cy]
    ax.plot(uv[:, 0], uv[:, 1], color=color, label=label)
    o = T_target2cam[:3, 3]
    ax.plot([camera.fx * o[0] / o[2] + camera.cx], [camera.fy * o[1] / o[2] + camera.cy], "o", color=color, markersize=5)
    return ax

