"""The handeye command line: reproduce the paper's numbers, simulate, calibrate your own arm, compare the methods.

The commands: ``reproduce``, ``simulate``, ``calibrate``, ``compare``, ``study``, ``achievable``, ``figures`` and
``book`` (the first paragraph above is ``handeye --help``'s description: plain text, no markup).
What every command promises (:func:`main`): bad input ends with one line naming the option and exit status 2;
a file system error (``OSError``) with one line and status 1; Ctrl-C with one line and status 130; a reader
that stops reading (``| head``) with nothing more and status 141 — never a traceback, and never a partial file
(outputs are written to a temporary name, then renamed; a missing ``--plots``, ``--save-images`` or ``--outdir``
folder appears only when its files are complete, :func:`handeye.output.outputs.staged_folder`).
Every output path is checked writable before any work (:data:`~handeye.output.outputs.OUTPUT_OPTIONS`).
Each JSON a command writes has a JSON Schema (draft 2020-12) in ``handeye/output/schemas/<command>.schema.json``
(the study's results file: ``study_results.schema.json``).

This module owns the parser and the promises of :func:`main`; what each command does is in
:mod:`handeye.output.commands`, and how outputs are checked and written in :mod:`handeye.output.outputs`.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import commands
from .outputs import OUTPUT_OPTIONS, check_outputs

__all__ = ["EXIT_BROKEN_PIPE", "OUTPUT_OPTIONS", "build_parser", "check_outputs", "main", "prog_from_argv0"]


def prog_from_argv0(argv0: str) -> str:
    """How the user called the program: ``python -m handeye`` (``__main__.py``) or ``handeye`` (the console script).

    Parameters
    ----------
    argv0 : str
        ``sys.argv[0]``.

    Returns
    -------
    str
        The program's name as usage lines and hints print it.
    """
    return "python -m handeye" if Path(argv0).name == "__main__.py" else "handeye"



def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: one sub-parser per command, each bound to its function in :mod:`.commands`.

    Imports only what the help texts need (the noise defaults, the setups, the paper's moves): no optimiser,
    no OpenCV, no matplotlib.

    Returns
    -------
    argparse.ArgumentParser
    """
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
    rep.set_defaults(func=commands.reproduce_command)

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
    sim.add_argument("--intrinsics", choices=("zhang", "true"), default=None,
                     help="Zhang calibration or the true intrinsics (default zhang; with --save-dataset --target apriltag, the "
                          "given intrinsics: Zhang from one tag's four corners a view is poor)")
    sim.add_argument("--orthonormalisation", default="polar", choices=("paper", "gram_schmidt", "gram_schmidt_reversed", "polar"),
                     help="how eq. 11's R is made a rotation (paper: not at all, as printed; default polar)")
    sim.add_argument("--no-distortion", action="store_true", help="a lens without distortion")
    sim.add_argument("--save-images", metavar="DIR", help="write the rendered images at A, B, C as PNG into DIR")
    sim.add_argument("--json", metavar="PATH", help="also write the result as JSON to PATH")
    ds = sim.add_argument_group("--save-dataset: write a simulated data set for `calibrate` instead (with truth.json)")
    ds.add_argument("--save-dataset", metavar="DIR", help="write a data set folder (dataset.toml, poses, images, truth.json) into DIR")
    ds.add_argument("--setup", choices=SETUPS, default=SETUPS[0])
    ds.add_argument("--target", choices=("chessboard", "charuco", "apriltag"), default="chessboard",
                    help="apriltag: one 100 mm tag of DICT_APRILTAG_36h11 (its pose from four corners: coarser)")
    ds.add_argument("--design", choices=("rotations", "translations"), default="rotations",
                    help="rotation-rich views, or the paper's translations with the touched origin (eye-in-hand)")
    ds.add_argument("--views", type=int, default=10, help="number of views (default 10)")
    ds.add_argument("--pose-format", default="xyz_rotvec",
                    choices=("matrix", "xyz_quat_xyzw", "xyz_quat_wxyz", "xyz_rotvec", "xyz_euler"))
    ds.add_argument("--unit", choices=("m", "mm"), default="m", help="unit of the pose file's translations (default m)")
    ds.add_argument("--angles", choices=("rad", "deg"), default="rad")
    ds.add_argument("--frame", choices=("gripper2base", "base2gripper"), default="gripper2base")
    ds.add_argument("--overwrite", action="store_true", help="replace an existing data set folder")
    sim.set_defaults(func=commands.simulate_command)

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
    cal.set_defaults(func=commands.calibrate_command)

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
    cmp.set_defaults(func=commands.compare_command)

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
    st.set_defaults(func=commands.study_command)

    ach = sub.add_parser("achievable", help="what accuracy each design allows (full-model bound) and how close each estimator gets")
    ach.add_argument("--trials", type=int, default=100, help="Monte Carlo trials per design and noise cell (default 100)")
    ach.add_argument("--seed", type=int, default=0)
    ach.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ach.add_argument("--quiet", action="store_true", help="no progress bar")
    ach.add_argument("--json", metavar="PATH", help="also write the table as JSON to PATH")
    ach.set_defaults(func=commands.achievable_command)

    fig = sub.add_parser("figures", help="regenerate every figure into figures/ (PNG and SVG)")
    fig.add_argument("--outdir", default="figures", help="output folder (default: figures)")
    fig.add_argument("--results", metavar="PATH", default=None,
                     help="study results behind Figures 5–6 (default: the committed full study, results/study_full.json)")
    fig.set_defaults(func=commands.figures_command)

    book = sub.add_parser("book", help="build the offline HTML book of the executed notebooks (stored outputs, not re-run)")
    book.add_argument("dir", metavar="DIR", nargs="?", default="build/book",
                      help="the book's folder (default build/book); a book built earlier there is replaced, any other content refused")
    book.add_argument("--source", metavar="DIR", default=None,
                      help="the project's folder with README.md, docs/, notebooks/, figures/ (default: the checkout the package runs from)")
    book.set_defaults(func=commands.book_command)
    return parser


#: The exit status when the reader of stdout went away (``handeye compare | head -2``): 128 + SIGPIPE, as a shell shows it.
EXIT_BROKEN_PIPE = 141


def main(argv: list[str] | None = None) -> int:
    """Run a command; its exit status: 0, 2 for bad input, 1 for a file system error, 130 for Ctrl-C, 141 for a closed pipe.

    Bad input (a ``ValueError`` naming the argument, or a missing input file) ends with its message and
    status 2; any other ``OSError`` (a disk full, a folder that became read-only) with one line and status 1;
    Ctrl-C with one line and status 130; stdout's reader gone (``| head``) silently with status 141 (what
    the Python documentation recommends, "Note on SIGPIPE").  None of them prints a traceback.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status.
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
