"""The paper's Figures 1–4, regenerated, and the command that writes every figure (``handeye figures``).

* Figure 1 — the frames base, gripper, camera, board and the transforms between them (:func:`figure_frames`);
* Figure 2 — the arm's kinematic model with its D-H link frames (:func:`figure_arm`);
* Figure 3 — a photograph in the paper; here the simulated camera's rendered view at position A and the arm in
  the scene (:func:`figure_scene`);
* Figure 4 — the extrinsics W1–W3, printed and simulated (:func:`figure_extrinsics`);
* :func:`write_figures` — all of them, and Figures 5–6 of the study (:mod:`.study`), as PNG and SVG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...core.transforms import invert_transform, rotation_from_matrix, transform_from
from ...experiments.simulate import SimulationConfig, simulate_protocol
from ...world.robot import link_frames
from ...world.scene import Scene, paper_scene, true_extrinsics
from .canvas import format_axes3d, label_points, line_handle, new_axes3d, new_figure, save_figure, segments
from .drawing import plot_arm, plot_board, plot_board_in_image, plot_frame
from .study import STUDY_FIGURES, figure_study

#: Seed of the simulated data drawn in Figures 3 and 4.
FIGURE_SEED = 20261213

_LINK_STYLES = ("tab:purple", "tab:orange", "tab:cyan", "tab:olive")


def figure_frames(scene: Scene):
    """Figure 1: base, gripper, camera and board frames at position A, and the transforms between them.

    Parameters
    ----------
    scene : Scene
        The simulated scene (:func:`handeye.world.scene.paper_scene`): its frames at position A and X.

    Returns
    -------
    fig : matplotlib.figure.Figure
        7.5 × 7 in, one 3D axes, the legend below it.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    fig = new_figure(figsize=(7.5, 7.0))
    ax = new_axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.17)
    T_gripper2base = scene.T_gripper2base_A
    T_cam2base = T_gripper2base @ invert_transform(scene.T_gripper2cam)
    frames = {"base": np.eye(4), "gripper": T_gripper2base, "camera": T_cam2base, "board": scene.T_target2base}
    for T in frames.values():
        plot_frame(T, "", ax=ax, length=150)
    plot_board(scene.T_target2base, scene.board, ax=ax)
    links = [("base", "gripper", "T_gripper2base: gripper → base (the controller)"),
             ("gripper", "camera", "X = T_gripper2cam: gripper → camera (sought; OpenCV returns T_cam2gripper)"),
             ("camera", "board", "W = T_target2cam: board → camera (the extrinsics)"),
             ("base", "board", "bP: the board origin in the base frame (the touch)")]
    handles = []
    for (a, b, text), colour in zip(links, _LINK_STYLES):
        pa, pb = frames[a][:3, 3], frames[b][:3, 3]
        # X, the transform sought, is the shortest link (under the frames' axes): drawn solid, thick and on top
        style = dict(linestyle="-", linewidth=3.5, zorder=10) if b == "camera" else dict(linestyle="--", linewidth=1.4)
        ax.plot(*np.stack([pa, pb]).T, color=colour, **style)
        handles.append(line_handle(color=colour, label=text, **{k: v for k, v in style.items() if k != "zorder"}))
    format_axes3d(ax, np.stack([T[:3, 3] for T in frames.values()]))
    ax.view_init(elev=20, azim=-60)
    lines = [segments(np.stack([frames[a][:3, 3], frames[b][:3, 3]])) for a, b, _ in links]
    axes_ = [segments(np.stack([T[:3, 3], T[:3, 3] + 150 * T[:3, k]]), 6) for T in frames.values() for k in range(3)]
    label_points(ax, np.stack([T[:3, 3] for T in frames.values()]), list(frames), avoid=np.vstack(lines + axes_), fontsize=10)
    ax.set_title("Figure 1 — frames of the hand-eye system (simulated scene, position A)")
    fig.legend(handles=handles, loc="lower center", fontsize=8, frameon=False, ncol=1,
               title="lines: the transforms between the frames' origins, X solid (axes: x red, y green, z blue)", title_fontsize=8)
    return fig


def figure_arm(scene: Scene):
    """Figure 2: the arm's kinematic model, its D-H link frames at position A.

    Parameters
    ----------
    scene : Scene
        The simulated scene (:func:`handeye.world.scene.paper_scene`): its arm and the joints at position A.

    Returns
    -------
    fig : matplotlib.figure.Figure
        7.5 × 6.5 in, one 3D axes, the frames numbered 0–6.
    """
    fig = new_figure(figsize=(7.5, 6.5))
    ax = new_axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.02, right=0.95, top=0.95, bottom=0.05)
    plot_arm(scene, scene.q_A, ax=ax, frames=True, length=80)
    origins = link_frames(scene.arm, scene.q_A)[:, :3, 3]
    format_axes3d(ax, origins)
    ax.view_init(elev=20, azim=-60)
    Ts = link_frames(scene.arm, scene.q_A)
    tips = np.concatenate([segments(np.stack([T[:3, 3], T[:3, 3] + 80 * T[:3, k]]), 6) for T in Ts for k in range(3)])
    label_points(ax, origins, [f"{i}" for i in range(len(origins))], avoid=np.vstack([segments(origins), tips]), fontsize=10, radius_pt=10)
    ax.set_title(f"Figure 2 — {scene.arm.name}, standard D-H frames 0–6 at position A")
    return fig


def figure_scene(scene: Scene, *, rng: np.random.Generator):
    """Figure 3: the simulated camera's view at position A, and the arm, camera and board in the scene.

    Parameters
    ----------
    scene : Scene
        The simulated scene (:func:`handeye.world.scene.paper_scene`): arm, camera and board at position A.
    rng : numpy.random.Generator
        Source of the simulated noise. (the rendered image's sensor noise)


    Returns
    -------
    fig : matplotlib.figure.Figure
        12 × 5 in: the image (px) and a 3D axes (mm).
    """
    from ...world.render import render_board

    fig = new_figure(figsize=(12, 5))
    fig.subplots_adjust(left=0.05, right=0.97, top=0.88, bottom=0.1, wspace=0.02)
    ax_img = fig.add_subplot(1, 2, 1)
    W = true_extrinsics(scene, scene.T_gripper2base_A)
    img = render_board(scene.camera, scene.board, W, blur_px=0.7, noise_sigma=2.0, rng=rng)
    ax_img.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
    ax_img.set_title(f"rendered view at position A ({scene.camera.width} × {scene.camera.height} px)")
    ax_img.set_xlabel("u (px)")
    ax_img.set_ylabel("v (px)")
    ax = new_axes3d(fig, 1, 2, 2)
    plot_arm(scene, scene.q_A, ax=ax)
    T_cam2base = scene.T_gripper2base_A @ invert_transform(scene.T_gripper2cam)
    plot_frame(T_cam2base, "", ax=ax, length=150)
    plot_board(scene.T_target2base, scene.board, ax=ax)
    cam_o = T_cam2base[:3, 3]
    for c in scene.board.corners[[0, scene.board.inner[0] - 1, -scene.board.inner[0], -1]]:
        p = scene.T_target2base[:3, :3] @ c + scene.T_target2base[:3, 3]
        ax.plot(*np.stack([cam_o, p]).T, color="tab:orange", linewidth=0.8)
    origins = link_frames(scene.arm, scene.q_A)[:, :3, 3]
    pts = np.vstack([origins, scene.T_target2base[:3, 3][None]])
    format_axes3d(ax, pts, zoom=1.15)
    ax.view_init(elev=15, azim=-50)
    label_points(ax, np.stack([origins[0], cam_o, scene.T_target2base[:3, 3]]), ["base", "camera", "board"],
                 avoid=segments(origins), fontsize=9)
    ax.set_title("arm, camera and board (Figure 3 substitute)\norange: the camera's lines of sight to the outer corners", fontsize=10)
    return fig



def figure_extrinsics(scene: Scene, *, rng: np.random.Generator):
    """Figure 4: board poses W1–W3 seen in the camera's image, printed (left) and simulated (right).

    Each W is drawn as the outline of the board's squares and its origin (dot) as the paper's
    camera would image it.  Printed: eq. 14–16 with the audit's single-entry corrections and the
    rotation blocks projected to the nearest rotation.  The image frame is drawn in grey; parts of
    an outline beyond it are outside the camera's view.

    Parameters
    ----------
    scene : Scene
        The simulated scene (:func:`handeye.world.scene.paper_scene`): its camera (px) and board, for both panels.
    rng : numpy.random.Generator
        Source of the simulated noise. (the simulated protocol: rendering, detection, Zhang calibration)


    Returns
    -------
    fig : matplotlib.figure.Figure
        12 × 5 in: two image-plane panels (px), one legend below both.

    References
    ----------
    .. [1] Liu, J., He, J.-W., Ping, X.-L., Qi, F. "A hand-eye calibration method for 6 DOF robot."
       International Journal of Engineering Sciences & Research Technology (IJESRT).
    """
    from ...paper.data import load_paper
    from ...paper.audit import corrections

    paper = load_paper()
    corrected = corrections(paper)
    sim = simulate_protocol(SimulationConfig(), rng=rng, scene=scene)
    fig = new_figure(figsize=(12, 5.0))
    fig.subplots_adjust(left=0.06, right=0.98, top=0.86, bottom=0.2, wspace=0.15)
    colours = ("tab:blue", "tab:orange", "tab:green")
    panels = (("printed W1–W3 (eq. 14–16)", [corrected.get(k, paper.value(k)) for k in ("W1", "W2", "W3")]),
              ("simulated W1–W3 (rendered images, Zhang calibration)", list(sim.Ts_target2cam)))
    w, h = scene.camera.width, scene.camera.height
    for col, (title, Ws) in enumerate(panels):
        ax = fig.add_subplot(1, 2, col + 1)
        ax.plot([0, w, w, 0, 0], [0, 0, h, h, 0], color="0.6", linewidth=1, zorder=0, label=f"image border ({w} × {h} px)")
        for k, W in enumerate(Ws):
            T = transform_from(R=rotation_from_matrix(W[:3, :3]), t=W[:3, 3])
            plot_board_in_image(scene.camera, T, scene.board, ax=ax, color=colours[k], label=f"W{k + 1} (position {'ABC'[k]})")
        ax.set_xlim(-20, w + 20)
        ax.set_ylim(h + 20, -20)
        ax.set_aspect("equal")
        ax.set_xlabel("u (px)")
        ax.set_ylabel("v (px)")
        ax.set_title(title, fontsize=10)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle("Figure 4 — extrinsics: the board in the camera at positions A, B, C (dot: board origin)")
    return fig


def figure_images(images: list[np.ndarray], titles: list[str]):
    """Rendered images side by side (8-bit grayscale, shown without interpolation; the titles give the size in px).

    Parameters
    ----------
    images : list of ndarray of uint8, each shape (h, w)
        The images, all of the first one's aspect.
    titles : list of str
        One title per image.


    Returns
    -------
    fig : matplotlib.figure.Figure
        One panel per image, no axes ticks.
    """
    h, w = images[0].shape[:2]
    fig = new_figure(figsize=(3.9 * len(images), 3.9 * h / w + 0.5), layout="constrained")
    for k, (img, title) in enumerate(zip(images, titles)):
        ax = fig.add_subplot(1, len(images), k + 1)
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        ax.set_title(f"{title} ({img.shape[1]} × {img.shape[0]} px)", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    return fig

FIGURES = {
    "fig1_frames": lambda scene, rng: figure_frames(scene),
    "fig2_arm": lambda scene, rng: figure_arm(scene),
    "fig3_scene": lambda scene, rng: figure_scene(scene, rng=rng),
    "fig4_extrinsics": lambda scene, rng: figure_extrinsics(scene, rng=rng),
}

def write_figures(outdir: str | Path = "figures", *, seed: int = FIGURE_SEED, study: str | dict | None = "quick") -> list[Path]:
    """Write every figure of the package into `outdir` (PNG and SVG); returns the paths written.

    `study`: what Figures 5–6 are drawn from — a study result already computed or loaded (a dict as
    :func:`handeye.experiments.study.run_study` returns and ``study.load_results`` reads; the
    ``figures`` command passes the committed results), a preset name to run now (``"quick"``,
    ~1.5 min on 2 cores, or ``"full"``), or None to skip them.

    Parameters
    ----------
    outdir : str or Path
        The folder (created if missing).
    seed : int
        Seed of the simulated data of Figures 3–4 (figure k draws from ``default_rng([seed, k])``).
    study : str, dict or None
        See above.

    Returns
    -------
    list of Path
        Each figure's PNG then SVG, in :data:`FIGURES` order, then :data:`STUDY_FIGURES`.
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    scene = paper_scene(distortion=True)
    paths: list[Path] = []
    for k, (name, build) in enumerate(FIGURES.items()):
        rng = np.random.default_rng([seed, k])
        paths += save_figure(build(scene, rng), outdir / name)
    if study is not None:
        if isinstance(study, str):
            from ...experiments.study import run_study

            study = run_study(study, seed=seed, workers=2, progress=False)
        for name, quantity in STUDY_FIGURES.items():
            paths += save_figure(figure_study(study, quantity=quantity), outdir / name)
    return paths
