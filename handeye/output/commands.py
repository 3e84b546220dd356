"""What each command does, once its options are parsed and its outputs checked (:mod:`handeye.output.cli`).

One function per command (``<command>_command(args)``, returning the exit status); each imports what it needs when it runs, so
building the parser (``--help``) loads no numerical library.  Reports are printed wrapped to
:data:`~handeye.core.console.WIDTH` columns; files are written through :mod:`handeye.output.outputs`.
"""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from .outputs import paths_in_folder, staged_folder, write_json, write_text_atomic

def _print(text: str = "") -> None:
    """Print a report line (or lines) on stdout, wrapped to :data:`~handeye.core.console.WIDTH` columns."""
    from ..core.console import fit_width

    print(fit_width(text))



def reproduce_command(args: argparse.Namespace) -> int:
    """``reproduce``: recompute every number the paper prints, audit its errata, print the report (and ``--json``).

    Parameters
    ----------
    args : argparse.Namespace
        ``paper`` (another paper_data TOML, or None) and ``json``.

    Returns
    -------
    int
        0 once the report is printed; a missing ``--paper`` file raises ValueError.
    """
    from ..paper.data import load_paper
    from ..paper.reproduce import build_report, format_report

    if args.paper is not None and not Path(args.paper).is_file():
        raise ValueError(f"`--paper`: expected a TOML file of the paper's printed numbers (the form of paper_data/paper.toml), "
                         f"got {args.paper!r}, which does not exist")
    report = build_report(load_paper(args.paper))
    _print(format_report(report))
    if args.json:
        write_text_atomic(args.json, report.to_json() + "\n")
        print(f"\nJSON report written to {args.json}")
    return 0


def _noise_from_args(args: argparse.Namespace):
    """The noise model of the command-line options (the jitter is given in degrees, as displayed)."""
    import numpy as np

    from ..experiments.noise import NoiseModel

    for option, value in (("--pixel-noise", args.pixel_noise), ("--touch-noise-mm", args.touch_noise_mm),
                          ("--repeatability-mm", args.repeatability_mm), ("--jitter-deg", args.jitter_deg)):
        if not np.isfinite(value) or value < 0:  # named as the user typed it (the jitter is converted to radians below)
            raise ValueError(f"`{option}`: expected a standard deviation ≥ 0, got {value:g}")
    return NoiseModel(pixel_sigma_px=args.pixel_noise, touch_sigma_mm=args.touch_noise_mm, repeatability_sigma_mm=args.repeatability_mm,
                      jitter_sigma_rad=float(np.radians(args.jitter_deg)))


def _dataset_intrinsics(args: argparse.Namespace) -> str:
    """``--intrinsics`` for a saved data set: as asked, else Zhang — but given for a single tag, from whose four corners a
    view Zhang is poor (:data:`handeye.realdata.pipeline.measurement.SINGLE_TAG_ZHANG`: fx 1.7 % off, X 13.5 mm)."""
    if args.intrinsics is None:
        return "given" if args.target == "apriltag" else "zhang"
    return "zhang" if args.intrinsics == "zhang" else "given"


def _save_dataset(args: argparse.Namespace) -> int:
    """``simulate --save-dataset DIR``: a simulated data set in the folder format of ``calibrate``, with its truth."""
    import numpy as np

    from ..realdata.simulated import write_simulated_dataset

    noise = _noise_from_args(args)
    if noise.pixel_sigma_px:
        raise ValueError("`--pixel-noise`: a saved data set has rendered images, whose corners carry their own noise; got "
                         f"{noise.pixel_sigma_px:g} px (use --sensor-noise)")
    out = write_simulated_dataset(args.save_dataset, rng=np.random.default_rng(args.seed), setup=args.setup, target=args.target,
                                  design=args.design, n_views=args.views, pose_format=args.pose_format, unit=args.unit,
                                  angles=args.angles, frame=args.frame, intrinsics=_dataset_intrinsics(args),
                                  noise=noise, sensor_noise=args.sensor_noise, overwrite=args.overwrite)
    print(f"simulated data set written to {out}")  # the paths not wrapped: one with spaces stays on one line
    _print(f"  {args.setup}, {args.target}, {args.design}, {args.views} views, poses as {args.pose_format} in {args.unit}, {args.frame}")
    print(f"ground truth in {Path(out) / 'truth.json'}")
    print(f"calibrate it with:  {args.prog} calibrate {shlex.quote(str(out))}")
    return 0


def calibrate_command(args: argparse.Namespace) -> int:
    """``calibrate DIR``: calibrate a data set folder, print the result, write ``--json`` and the ``--plots``.

    Parameters
    ----------
    args : argparse.Namespace
        ``folder``, ``method``, ``rank_by``, ``force``, ``seed``, ``bootstrap``, ``json``, ``plots``.

    Returns
    -------
    int
        0 once the result is printed and its files written; a refused data set raises ValueError.
    """
    import numpy as np

    from ..core.console import progress_bar
    from ..realdata.calibrate import calibrate_dataset, format_result
    from ..realdata.dataset import load_dataset

    dataset = load_dataset(args.folder)
    # a ConventionError (another reading of the poses fits far better) is a ValueError: main() says it, exit status 2
    result = calibrate_dataset(dataset, method=args.method, force=args.force, rng=np.random.default_rng(args.seed),
                               bootstrap=args.bootstrap, criterion=args.rank_by, progress=True)
    _print(format_result(result))
    write_json(args.json, result.to_dict())
    if args.plots:
        from .figures import write_calibration_plots

        with progress_bar(desc="calibrate: writing the plots", total=1, unit="step") as bar, staged_folder(args.plots) as staged:
            paths = paths_in_folder(write_calibration_plots(result, staged), staged, args.plots)
            bar.update()
        for path in paths:
            print(f"plot written to {path}")  # not wrapped: a path with spaces stays on one line
    return 0


def simulate_command(args: argparse.Namespace) -> int:
    """``simulate``: the paper's protocol in the simulated scene, X estimated against the truth (or ``--save-dataset``).

    Parameters
    ----------
    args : argparse.Namespace
        The noise options, ``corners``, ``intrinsics``, ``orthonormalisation``, ``save_images``, ``json``, and the ``--save-dataset`` group.

    Returns
    -------
    int
        0 once X and its errors (deg, mm) are printed.
    """
    import numpy as np

    if args.save_dataset:
        return _save_dataset(args)

    from ..vision.opencv import write_image
    from ..core.transforms import invert_transform
    from ..experiments.simulate import SimulationConfig, check_move, simulate_protocol

    config = SimulationConfig(move_mm=check_move(args.move_mm), noise=_noise_from_args(args), corners=args.corners,
                              intrinsics=args.intrinsics or "zhang", sensor_noise=args.sensor_noise, distortion=not args.no_distortion,
                              orthonormalisation=args.orthonormalisation)
    res = simulate_protocol(config, rng=np.random.default_rng(args.seed))
    fmt = lambda M: "\n".join("    " + " ".join(f"{x + 0.0:10.4f}" for x in row) for row in np.asarray(M))  # noqa: E731
    _print(f"handeye simulate — the paper's protocol on a simulated {res.scene.arm.name} (seed {args.seed})")
    _print(f"moves {config.move_mm[0]:g} mm along a, {config.move_mm[1]:g} mm along a' (base frame); corners: {config.corners}; "
          f"intrinsics: {config.intrinsics}; orthonormalisation of eq. 11: {config.orthonormalisation}")
    if res.calibration_rms_px is not None:
        _print(f"Zhang calibration: {config.n_calibration_views} views, reprojection RMS {res.calibration_rms_px:.3f} px")
    _print(f"corner error against the true projections: {res.corner_rms_px:.4f} px RMS; detector orders: {', '.join(res.corner_orders)}")
    for k, W in enumerate(res.Ts_target2cam):
        _print(f"W{k + 1} (T_target2cam at position {'ABC'[k]}):\n{fmt(W)}")
    _print(f"X_true (paper's X = T_gripper2cam):\n{fmt(res.X_true)}")
    _print(f"X_est:\n{fmt(res.X_est)}")
    _print(f"X_est⁻¹ (OpenCV's T_cam2gripper):\n{fmt(invert_transform(res.X_est, check=False))}")
    _print(f"rotation error {res.rotation_error_deg:.4f}°, translation error {res.translation_error_mm:.3f} mm")
    if args.save_images:
        with staged_folder(args.save_images) as staged:
            for k, img in enumerate(res.images):
                write_image(staged / f"position_{'ABC'[k]}.png", img)
        print(f"{len(res.images)} images written to {args.save_images}" if res.images
              else "no images to save (corners were projected, not rendered)")
    write_json(args.json, res.to_dict())
    return 0


def compare_command(args: argparse.Namespace) -> int:
    """``compare``: every method on common simulated data, Monte Carlo errors against the truth and the CRB.

    Parameters
    ----------
    args : argparse.Namespace
        ``trials``, ``images``, ``seed``, ``workers``, ``quiet``, ``json`` and the noise options.

    Returns
    -------
    int
        0 once the table of errors is printed.
    """
    from ..experiments.compare import compare, format_table

    noise = _noise_from_args(args)
    result = compare(trials=args.trials, noise=noise, seed=args.seed, n_images=args.images, workers=args.workers, progress=not args.quiet)
    s = result["settings"]
    _print(f"handeye compare — {s['trials']} trials, {s['n_images']} images per design, seed {s['seed']}, OpenCV {s['opencv']}")
    _print(f"noise: corners {noise.pixel_sigma_px:g} px per coordinate, touch {noise.touch_sigma_mm:g} mm, arm repeatability "
          f"{noise.repeatability_sigma_mm:g} mm, orientation jitter {noise.jitter_sigma_deg:g}° (σ per axis)")
    _print("X is the paper's X (gripper → camera); errors against the truth; CRB: Cramér–Rao bound of the design under pixel noise "
          "alone (— where other noise is present)")
    _print(format_table(result))
    write_json(args.json, result)
    return 0


def study_command(args: argparse.Namespace) -> int:
    """``study``: the accuracy study's sweeps (``--quick`` or ``--full``), and its results file (``--save-results``).

    Parameters
    ----------
    args : argparse.Namespace
        ``full``, ``trials``, ``seed``, ``workers``, ``quiet``, ``json``, ``save_results``.

    Returns
    -------
    int
        0 once the study's summary is printed and its files written.
    """
    from ..experiments.study import format_study, results_text, run_study

    result = run_study("full" if args.full else "quick", seed=args.seed, workers=args.workers, progress=not args.quiet, trials=args.trials)
    _print(format_study(result))
    write_json(args.json, result)
    if args.save_results:
        write_text_atomic(args.save_results, results_text(result), "--save-results")
        print(f"results written to {args.save_results}")  # not wrapped: a path with spaces stays on one line
        _print("  read them with handeye.experiments.study.load_results")
    return 0


def achievable_command(args: argparse.Namespace) -> int:
    """``achievable``: the full-model bound of each design and how close each estimator gets.

    Parameters
    ----------
    args : argparse.Namespace
        ``trials``, ``seed``, ``workers``, ``quiet``, ``json``.

    Returns
    -------
    int
        0 once the table is printed.
    """
    from ..experiments.planning import achievable_table, format_achievable

    result = achievable_table(trials=args.trials, seed=args.seed, workers=args.workers, progress=not args.quiet)
    _print(format_achievable(result))
    write_json(args.json, result)
    return 0


def figures_command(args: argparse.Namespace) -> int:
    """``figures``: every figure into ``--outdir`` (Figures 5–6 from the study's results), each file whole.

    Figures 1–4 are drawn from the simulated scene; no study is run.

    Parameters
    ----------
    args : argparse.Namespace
        ``outdir`` and ``results`` (a study results file, default the committed full study).

    Returns
    -------
    int
        0 once every figure is written (their paths printed, one a line).
    """
    from ..experiments.study import load_results
    from .figures import STUDY_FIGURES, figure_study, save_figure, write_figures

    if Path(args.outdir).exists() and not Path(args.outdir).is_dir():
        raise ValueError(f"`--outdir`: expected a folder (it is created if missing), got {args.outdir!r}, which is a file")
    if args.results is not None and not Path(args.results).is_file():
        raise ValueError(f"`--results`: expected a study results file (written by `study --save-results`), got {args.results!r}, "
                         f"which {'is a folder' if Path(args.results).is_dir() else 'does not exist'}")
    result = load_results(args.results)  # Figures 5–6 from the study's saved results (default: the committed full study)
    with staged_folder(args.outdir) as staged:  # each figure whole or not at all, even on Ctrl-C
        paths = write_figures(staged, study=None)
        for name, quantity in STUDY_FIGURES.items():
            paths += save_figure(figure_study(result, quantity=quantity), staged / name)
        paths = paths_in_folder(paths, staged, args.outdir)
    for p in paths:
        print(p)
    return 0


def book_command(args: argparse.Namespace) -> int:
    """``book DIR``: the offline HTML book of the executed notebooks, and a note per never-executed notebook.

    Parameters
    ----------
    args : argparse.Namespace
        ``dir`` (the book's folder) and ``source`` (the project's checkout, default the one installed from).

    Returns
    -------
    int
        0 once the book is built; an installed package without notebooks raises ValueError.
    """
    from .book import build_book, default_source_dir, unexecuted_notebooks

    if args.source is None and not (default_source_dir() / "notebooks").is_dir():
        raise ValueError("the book is built from the project's notebooks, which an installed package does not hold: "
                         "run it from a checkout of the project (pip install -e '.[notebooks]'), or pass --source CHECKOUT")
    source = Path(args.source) if args.source is not None else default_source_dir()
    try:
        pages = build_book(args.dir, source=source)
    except ModuleNotFoundError as exc:
        raise ValueError(str(exc)) from exc
    print(f"book: {len(pages)} pages written to {args.dir}; open {Path(args.dir) / 'index.html'} in a browser (no network needed)")
    for path, n in unexecuted_notebooks(source / "notebooks"):
        print(f"book: note: {path.relative_to(source)} has {n} code cell{'s' if n > 1 else ''} never executed; "
              "its page shows the code without results (execute the notebook and rebuild)")
    return 0

