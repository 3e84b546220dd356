"""The handeye command line: reproduce the paper's numbers, simulate, calibrate your own arm, compare the methods.

The commands: ``reproduce``, ``simulate``, ``calibrate``, ``compare``, ``study``, ``achievable``, ``figures`` and
``book`` (the first paragraph above is ``handeye --help``'s description: plain text, no markup).
What every command promises (:func:`main`): bad input ends with one line naming the option and exit status 2;
a file system error (``OSError``) with one line and status 1; Ctrl-C with one line and status 130; a reader
that stops reading (``| head``) with nothing more and status 141 — never a traceback, and never a partial file
(outputs are written to a temporary name, then renamed; a missing ``--plots``, ``--save-images`` or ``--outdir``
folder appears only when its files are complete, :func:`_staged_folder`).
Every output path is checked writable before any work (:data:`OUTPUT_OPTIONS`).  Each JSON a command writes
has a JSON Schema (draft 2020-12) in ``handeye/output/schemas/<command>.schema.json`` (the study's results file:
``study_results.schema.json``).
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import shlex
import sys
from collections.abc import Iterator
from pathlib import Path

#: Every option naming something a command writes: attribute → (how the user spells it, "file" or "folder").
OUTPUT_OPTIONS = {"json": ("--json", "file"), "save_results": ("--save-results", "file"), "plots": ("--plots", "folder"),
                  "save_dataset": ("--save-dataset", "folder"), "save_images": ("--save-images", "folder"),
                  "outdir": ("--outdir", "folder"), "dir": ("DIR", "folder")}


def prog_from_argv0(argv0: str) -> str:
    """How the user called the program: ``python -m handeye`` (``__main__.py``) or ``handeye`` (the console script)."""
    return "python -m handeye" if Path(argv0).name == "__main__.py" else "handeye"


def _nearest_existing(p: Path) -> Path:
    """`p`, or its nearest ancestor that exists (a file or a folder; the root at the last)."""
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _probe_writable(folder: Path, option: str, path: str) -> None:
    """Create and remove a file in the existing `folder`; ``ValueError`` naming `option` if the system refuses.

    "Not writable" is said only when the system refuses the permission (``EACCES``, ``EPERM``, ``EROFS``); any other
    refusal (``/proc``: "No such file or directory") is quoted as the system's words.
    """
    import tempfile

    try:
        fd, tmp = tempfile.mkstemp(prefix=".handeye-probe.", dir=folder)
    except OSError as exc:
        if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
            why = f"folder {str(folder)!r} is not writable ({exc.strerror or exc})"
        else:
            why = f"a file cannot be created in folder {str(folder)!r} (the system says: {exc.strerror or exc})"
        raise ValueError(f"`{option}`: expected a place that can be written, got {path!r}: {why}") from None
    os.close(fd)
    os.unlink(tmp)


def _check_output_path(path: str, option: str = "--json") -> Path:
    """`path` as a Path if a file can be written there, else ``ValueError`` naming the option (:func:`main`: exit 2)."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"`{option}`: expected a file path, got {path!r}, which is a folder")
    if not p.parent.is_dir():
        existing = _nearest_existing(p.parent)
        if existing.exists() and not existing.is_dir():  # /tmp/afile/x.json: the system would say "Not a directory"
            raise ValueError(f"`{option}`: expected a file in an existing folder, got {path!r}, inside {str(existing)!r}, which is a file")
        raise ValueError(f"`{option}`: expected a file in an existing folder, got {path!r} (folder {str(p.parent)!r} does not exist)")
    _probe_writable(p.parent, option, path)
    return p


def _check_output_dir(path: str, option: str) -> Path:
    """`path` as a Path if it is (or can be created as) a writable folder, else ``ValueError`` naming the option."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"`{option}`: expected a folder (it is created if missing), got {path!r}, which is a file")
    existing = _nearest_existing(p)  # the folder is created with its missing parents: the nearest existing one must take it
    if not existing.is_dir():
        raise ValueError(f"`{option}`: expected a folder (it is created if missing), got {path!r}, inside {str(existing)!r}, which is a file")
    _probe_writable(existing, option, path)
    return p


def check_outputs(args: argparse.Namespace) -> None:
    """Check every output path of `args` (:data:`OUTPUT_OPTIONS`) before any work: a long run must not fail at its end."""
    for attr, (option, kind) in OUTPUT_OPTIONS.items():
        value = getattr(args, attr, None)
        if value:
            (_check_output_path if kind == "file" else _check_output_dir)(value, option)


def _write_text_atomic(path: str, text: str, option: str = "--json") -> None:
    """Write `text` to `path` all or nothing: a temporary file in the same folder, then ``os.replace``.

    On any error the temporary file is removed and an existing `path` is left as it was.
    """
    import tempfile

    p = _check_output_path(path, option)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the permissions of a plain open(), not mkstemp's 0600
        os.replace(tmp, p)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.strerror and not exc.filename:  # say which file (main: one line, status 1)
            raise OSError(exc.errno, exc.strerror, str(p)) from None
        raise


def _move_files_into(src: Path, dst: Path) -> None:
    """Rename every file below `src` to the same place below the existing folder `dst` (sub-folders created)."""
    for f in sorted(src.rglob("*")):
        target = dst / f.relative_to(src)
        if f.is_dir():
            target.mkdir(exist_ok=True)
        else:
            os.replace(f, target)


@contextlib.contextmanager
def _staged_folder(folder: str) -> Iterator[Path]:
    """A temporary folder to write into; on success what it holds becomes `folder`, or is renamed into it.

    A missing `folder` (and its missing parents) is staged in a hidden temporary folder beside it, in the nearest
    folder that exists, and appears by one rename on success; an existing `folder` is staged inside itself and
    receives its files one by one.  Each file appears whole or not at all (``os.replace`` within one file system);
    on any error, Ctrl-C included, the temporary folder is removed: `folder` keeps what it held, and a folder
    that did not exist is not created.
    """
    import shutil
    import tempfile

    out = Path(folder)
    if out.is_dir():
        tmp = Path(tempfile.mkdtemp(prefix=".handeye-", suffix=".tmp", dir=out))
        try:
            yield tmp
            _move_files_into(tmp, out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return
    full = Path(os.path.abspath(out))  # "a/../b" as "b": the folders below `existing` are then the ones created
    existing = _nearest_existing(full)  # check_outputs has probed this one: it is a folder that takes new files
    first = full.relative_to(existing).parts[0]  # the missing folder below `existing` that the rename creates
    tmp = Path(tempfile.mkdtemp(prefix=f".{first}.handeye-", suffix=".tmp", dir=existing))
    try:
        staged = tmp / full.relative_to(existing)
        staged.mkdir(parents=True)  # a plain mkdir's permissions (mkdtemp's 0700 stays on `tmp`, which is not kept)
        yield staged
        if (existing / first).exists():  # created meanwhile by someone else: add the files to it
            _move_files_into(tmp / first, existing / first)
        else:
            os.rename(tmp / first, existing / first)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _in_folder(paths: list[Path], staged: Path, folder: str) -> list[Path]:
    """The final paths in `folder` of files written into the `staged` folder."""
    return [Path(folder) / Path(p).relative_to(staged) for p in paths]


def _print(text: str = "") -> None:
    """Print a report line (or lines) on stdout, wrapped to :data:`~handeye.core.console.WIDTH` columns."""
    from ..core.console import fit_width

    print(fit_width(text))


def _write_json(path: str | None, data: object) -> None:
    """Write `data` as indented JSON to `path` (if given), atomically, and say so.

    The JSON is serialised before the disk is touched; a missing folder is refused (``ValueError``, exit status 2).
    """
    if path:
        import json

        _write_text_atomic(path, json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        print(f"JSON written to {path}")  # not wrapped: a path with spaces stays on one line


def _reproduce(args: argparse.Namespace) -> int:
    from ..paper.data import load_paper
    from ..paper.reproduce import build_report, format_report

    if args.paper is not None and not Path(args.paper).is_file():
        raise ValueError(f"`--paper`: expected a TOML file of the paper's printed numbers (the form of paper_data/paper.toml), "
                         f"got {args.paper!r}, which does not exist")
    report = build_report(load_paper(args.paper))
    _print(format_report(report))
    if args.json:
        _write_text_atomic(args.json, report.to_json() + "\n")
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
                                  angles=args.angles, frame=args.frame, intrinsics="zhang" if args.intrinsics == "zhang" else "given",
                                  noise=noise, sensor_noise=args.sensor_noise, overwrite=args.overwrite)
    print(f"simulated data set written to {out}")  # the paths not wrapped: one with spaces stays on one line
    _print(f"  {args.setup}, {args.target}, {args.design}, {args.views} views, poses as {args.pose_format} in {args.unit}, {args.frame}")
    print(f"ground truth in {Path(out) / 'truth.json'}")
    print(f"calibrate it with:  {args.prog} calibrate {shlex.quote(str(out))}")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    import numpy as np

    from ..core.console import progress_bar
    from ..realdata.calibrate import calibrate_dataset, format_result
    from ..realdata.dataset import load_dataset

    dataset = load_dataset(args.folder)
    # a ConventionError (another reading of the poses fits far better) is a ValueError: main() says it, exit status 2
    result = calibrate_dataset(dataset, method=args.method, force=args.force, rng=np.random.default_rng(args.seed),
                               bootstrap=args.bootstrap, criterion=args.rank_by, progress=True)
    _print(format_result(result))
    _write_json(args.json, result.to_dict())
    if args.plots:
        from .figures import write_calibration_plots

        with progress_bar(desc="calibrate: writing the plots", total=1, unit="step") as bar, _staged_folder(args.plots) as staged:
            paths = _in_folder(write_calibration_plots(result, staged), staged, args.plots)
            bar.update()
        for path in paths:
            print(f"plot written to {path}")  # not wrapped: a path with spaces stays on one line
    return 0


def _simulate(args: argparse.Namespace) -> int:
    import numpy as np

    if args.save_dataset:
        return _save_dataset(args)

    from ..vision.opencv import write_image
    from ..core.transforms import invert_transform
    from ..experiments.simulate import SimulationConfig, check_move, simulate_protocol

    config = SimulationConfig(move_mm=check_move(args.move_mm), noise=_noise_from_args(args), corners=args.corners,
                              intrinsics=args.intrinsics, sensor_noise=args.sensor_noise, distortion=not args.no_distortion,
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
        with _staged_folder(args.save_images) as staged:
            for k, img in enumerate(res.images):
                write_image(staged / f"position_{'ABC'[k]}.png", img)
        print(f"{len(res.images)} images written to {args.save_images}" if res.images
              else "no images to save (corners were projected, not rendered)")
    _write_json(args.json, res.to_dict())
    return 0


def _compare(args: argparse.Namespace) -> int:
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
    _write_json(args.json, result)
    return 0


def _study(args: argparse.Namespace) -> int:
    from ..experiments.study import format_study, results_text, run_study

    result = run_study("full" if args.full else "quick", seed=args.seed, workers=args.workers, progress=not args.quiet, trials=args.trials)
    _print(format_study(result))
    _write_json(args.json, result)
    if args.save_results:
        _write_text_atomic(args.save_results, results_text(result), "--save-results")
        print(f"results written to {args.save_results}")  # not wrapped: a path with spaces stays on one line
        _print("  read them with handeye.experiments.study.load_results")
    return 0


def _achievable(args: argparse.Namespace) -> int:
    from ..experiments.planning import achievable_table, format_achievable

    result = achievable_table(trials=args.trials, seed=args.seed, workers=args.workers, progress=not args.quiet)
    _print(format_achievable(result))
    _write_json(args.json, result)
    return 0


def _figures(args: argparse.Namespace) -> int:
    from ..experiments.study import load_results
    from .figures import STUDY_FIGURES, figure_study, save_figure, write_figures

    if Path(args.outdir).exists() and not Path(args.outdir).is_dir():
        raise ValueError(f"`--outdir`: expected a folder (it is created if missing), got {args.outdir!r}, which is a file")
    if args.results is not None and not Path(args.results).is_file():
        raise ValueError(f"`--results`: expected a study results file (written by `study --save-results`), got {args.results!r}, "
                         f"which {'is a folder' if Path(args.results).is_dir() else 'does not exist'}")
    result = load_results(args.results)  # Figures 5–6 from the study's saved results (default: the committed full study)
    with _staged_folder(args.outdir) as staged:  # each figure whole or not at all, even on Ctrl-C
        paths = write_figures(staged, study=None)
        for name, quantity in STUDY_FIGURES.items():
            paths += save_figure(figure_study(result, quantity=quantity), staged / name)
        paths = _in_folder(paths, staged, args.outdir)
    for p in paths:
        print(p)
    return 0


def _book(args: argparse.Namespace) -> int:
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


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from ..experiments.noise import NOMINAL
    from ..core.setups import SETUPS
    from ..paper.data import PAPER_MOVES_MM

    parser = argparse.ArgumentParser(prog=prog_from_argv0(sys.argv[0]), description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"handeye {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="recompute every number the paper prints and audit its errata")
    rep.add_argument("--json", metavar="PATH", help="also write the report as JSON to PATH")
    rep.add_argument("--paper", metavar="TOML", default=None, help="another paper_data file of the same form (default: the paper's)")
    rep.set_defaults(func=_reproduce)

    sim = sub.add_parser("simulate", help="run the paper's protocol in a simulated scene with ground truth")
    sim.add_argument("--seed", type=int, default=0, help="seed of the random generator (default 0)")
    sim.add_argument("--move-mm", type=float, nargs="+", default=list(PAPER_MOVES_MM), metavar="MM",
                     help="length of the translations along a and a' (one value for both; default "
                          f"{' '.join(f'{m:g}' for m in PAPER_MOVES_MM)})")
    sim.add_argument("--pixel-noise", type=float, default=0.0, metavar="PX", help="std of noise added to each corner coordinate, px")
    sim.add_argument("--sensor-noise", type=float, default=2.0, metavar="GRAY", help="std of image noise when rendering, gray levels")
    sim.add_argument("--touch-noise-mm", type=float, default=NOMINAL.touch_sigma_mm, metavar="MM",
                     help="std per axis of the touch error, mm (default %(default)s)")
    sim.add_argument("--repeatability-mm", type=float, default=NOMINAL.repeatability_sigma_mm, metavar="MM",
                     help="std per axis of the arm's position error, mm — a σ, not the data sheet's ± (default %(default)s: the "
                          "UR10's ±0.1 mm ≈ 3.6 σ)")
    sim.add_argument("--jitter-deg", type=float, default=NOMINAL.jitter_sigma_deg, metavar="DEG",
                     help="std per axis of the arm's orientation error, degrees (default %(default)s)")
    sim.add_argument("--corners", choices=("rendered", "projected"), default="rendered",
                     help="detect corners in rendered images, or use exact projections")
    sim.add_argument("--intrinsics", choices=("zhang", "true"), default="zhang", help="Zhang calibration or the true intrinsics")
    sim.add_argument("--orthonormalisation", default="polar", choices=("paper", "gram_schmidt", "gram_schmidt_reversed", "polar"),
                     help="how eq. 11's R is made a rotation (paper: not at all, as printed; default polar)")
    sim.add_argument("--no-distortion", action="store_true", help="a lens without distortion")
    sim.add_argument("--save-images", metavar="DIR", help="write the rendered images at A, B, C as PNG into DIR")
    sim.add_argument("--json", metavar="PATH", help="also write the result as JSON to PATH")
    ds = sim.add_argument_group("--save-dataset: write a simulated data set for `calibrate` instead (with truth.json)")
    ds.add_argument("--save-dataset", metavar="DIR", help="write a data set folder (dataset.toml, poses, images, truth.json) into DIR")
    ds.add_argument("--setup", choices=SETUPS, default=SETUPS[0])
    ds.add_argument("--target", choices=("chessboard", "charuco"), default="chessboard")
    ds.add_argument("--design", choices=("rotations", "translations"), default="rotations",
                    help="rotation-rich views, or the paper's translations with the touched origin (eye-in-hand)")
    ds.add_argument("--views", type=int, default=10, help="number of views (default 10)")
    ds.add_argument("--pose-format", default="xyz_rotvec",
                    choices=("matrix", "xyz_quat_xyzw", "xyz_quat_wxyz", "xyz_rotvec", "xyz_euler"))
    ds.add_argument("--unit", choices=("m", "mm"), default="m", help="unit of the pose file's translations (default m)")
    ds.add_argument("--angles", choices=("rad", "deg"), default="rad")
    ds.add_argument("--frame", choices=("gripper2base", "base2gripper"), default="gripper2base")
    ds.add_argument("--overwrite", action="store_true", help="replace an existing data set folder")
    sim.set_defaults(func=_simulate)

    cal = sub.add_parser("calibrate", help="calibrate a real arm from its own images and robot poses (a dataset.toml folder)")
    cal.add_argument("folder", metavar="DIR", help="folder with dataset.toml (its format: docs/calibrate.md in the project)")
    cal.add_argument("--method", default="auto", help="auto (the lowest held-out error, see --rank-by; default) or a method name")
    cal.add_argument("--rank-by", choices=("translation_mm", "reprojection_px"), default="translation_mm",
                     help="what auto ranks by: the held-out board-pose error (mm; default) or the held-out reprojection error (px)")
    cal.add_argument("--force", action="store_true", help="go on when another reading of the poses fits far better (warned in the JSON)")
    cal.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    cal.add_argument("--bootstrap", type=int, default=100, help="bootstrap resamples of the views (default 100)")
    cal.add_argument("--json", metavar="PATH", help="also write the result as JSON to PATH")
    cal.add_argument("--plots", metavar="DIR", help="write per-view residuals, the board-in-base scatter and the frames as PNG into DIR")
    cal.set_defaults(func=_calibrate)

    cmp = sub.add_parser("compare", help="every method (the paper's, OpenCV's seven, bundle adjustments) on common simulated data")
    cmp.add_argument("--trials", type=int, default=200, help="Monte Carlo trials (default 200)")
    cmp.add_argument("--pixel-noise", type=float, default=0.1, metavar="PX", help="std of corner noise per coordinate, px (default 0.1)")
    cmp.add_argument("--seed", type=int, default=0)
    cmp.add_argument("--images", type=int, default=3, help="images per design, the same budget for every method (default 3)")
    cmp.add_argument("--touch-noise-mm", type=float, default=0.0, metavar="MM", help="std per axis of the touch error (default 0)")
    cmp.add_argument("--repeatability-mm", type=float, default=0.0, metavar="MM", help="std per axis of the arm's position error (default 0)")
    cmp.add_argument("--jitter-deg", type=float, default=0.0, metavar="DEG", help="std per axis of the arm's orientation error (default 0)")
    cmp.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    cmp.add_argument("--quiet", action="store_true", help="no progress bar")
    cmp.add_argument("--json", metavar="PATH", help="also write the result as JSON to PATH")
    cmp.set_defaults(func=_compare)

    st = sub.add_parser("study", help="accuracy study: Monte Carlo sweeps of every error source, the paper's claims tested")
    mode = st.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="few levels and 30 trials per point (default; ≈ 1 min on 2 cores)")
    mode.add_argument("--full", action="store_true", help="all levels and 400 trials per point (≈ 10 min on 2 idle cores, "
                      "benchmarks/bench_study.py)")
    st.add_argument("--trials", type=int, default=None, help="override the trials per point")
    st.add_argument("--seed", type=int, default=0)
    st.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    st.add_argument("--quiet", action="store_true", help="no progress bar")
    st.add_argument("--json", metavar="PATH", help="also write the result as JSON to PATH")
    st.add_argument("--save-results", metavar="PATH", help="also write the results file (JSON with provenance) that "
                    "`figures` and notebook 08 read, e.g. results/study_full.json")
    st.set_defaults(func=_study)

    ach = sub.add_parser("achievable", help="what accuracy each design allows (full-model bound) and how close each estimator gets")
    ach.add_argument("--trials", type=int, default=100, help="Monte Carlo trials per design and noise cell (default 100)")
    ach.add_argument("--seed", type=int, default=0)
    ach.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ach.add_argument("--quiet", action="store_true", help="no progress bar")
    ach.add_argument("--json", metavar="PATH", help="also write the table as JSON to PATH")
    ach.set_defaults(func=_achievable)

    fig = sub.add_parser("figures", help="regenerate every figure into figures/ (PNG and SVG)")
    fig.add_argument("--outdir", default="figures", help="output folder (default: figures)")
    fig.add_argument("--results", metavar="PATH", default=None,
                     help="study results behind Figures 5–6 (default: the committed full study, results/study_full.json)")
    fig.set_defaults(func=_figures)

    book = sub.add_parser("book", help="build the offline HTML book of the executed notebooks (stored outputs, not re-run)")
    book.add_argument("dir", metavar="DIR", nargs="?", default="build/book",
                      help="the book's folder (default build/book); a book built earlier there is replaced, any other content refused")
    book.add_argument("--source", metavar="DIR", default=None,
                      help="the project's folder with README.md, docs/, notebooks/, figures/ (default: the checkout the package runs from)")
    book.set_defaults(func=_book)
    return parser


#: The exit status when the reader of stdout went away (``handeye compare | head -2``): 128 + SIGPIPE, as a shell shows it.
EXIT_BROKEN_PIPE = 141


def main(argv: list[str] | None = None) -> int:
    """Run a command; its exit status: 0, 2 for bad input, 1 for a file system error, 130 for Ctrl-C, 141 for a closed pipe.

    Bad input (a ``ValueError`` naming the argument, or a missing input file) ends with its message and
    status 2; any other ``OSError`` (a disk full, a folder that became read-only) with one line and status 1;
    Ctrl-C with one line and status 130; stdout's reader gone (``| head``) silently with status 141 (what
    the Python documentation recommends, "Note on SIGPIPE").  None of them prints a traceback.
    """
    prog = prog_from_argv0(sys.argv[0])  # known before the parser is built: Ctrl-C may come during its imports
    command = None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        command = args.command
        args.prog = prog
        check_outputs(args)  # before any computation: a long study must not fail at its very end
        status = args.func(args)
        sys.stdout.flush()  # a closed pipe is seen here, not at the interpreter's exit ("Exception ignored …")
        return status
    except KeyboardInterrupt:
        from ..core.console import stderr_is_terminal

        print(f"{chr(10) if stderr_is_terminal() else ''}{prog}{' ' + command if command else ''}: interrupted (Ctrl-C); nothing more was written", file=sys.stderr)
        return 130
    except BrokenPipeError:  # before OSError: the reader has what it wanted, nothing to say
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except (ValueError, FileNotFoundError) as exc:
        print(f"{prog} {command}: error: {exc if isinstance(exc, ValueError) else _one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{prog} {command}: error: {_one_line(exc)}", file=sys.stderr)
        return 1


def _silence_stdout() -> None:
    """Point stdout's file descriptor at ``os.devnull``: the interpreter's last flush then fails no more."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # not a file (a test's StringIO), or closed: nothing is flushed to a pipe
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _one_line(exc: BaseException) -> str:
    """An ``OSError`` as one line: the system's words and the file (``[Errno 13] …`` and tracebacks left out)."""
    if isinstance(exc, OSError) and exc.strerror:
        names = [str(n) for n in (exc.filename, exc.filename2) if n]
        return exc.strerror + (f": {' → '.join(names)}" if names else "")
    return " ".join(str(exc).split()) or type(exc).__name__


if __name__ == "__main__":
    sys.exit(main())
