"""The commands' outputs: every path checked writable before any work, every file written whole or not at all.

:data:`OUTPUT_OPTIONS` lists the options that name something a command writes; :func:`check_outputs` probes each
before the command starts (a long study must not fail at its very end).  A file is written to a temporary name in
its folder, then renamed (:func:`write_text_atomic`); a folder of outputs is filled in a hidden staging folder and
appears by one rename when complete (:func:`staged_folder`), so Ctrl-C or a full disk never leaves a partial file.
Refusals are ``ValueError`` naming the option as the user typed it (the CLI's exit status 2).
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
from collections.abc import Iterator
from pathlib import Path

#: Every option naming something a command writes: attribute → (how the user spells it, "file" or "folder").
OUTPUT_OPTIONS = {"json": ("--json", "file"), "save_results": ("--save-results", "file"), "plots": ("--plots", "folder"),
                  "save_dataset": ("--save-dataset", "folder"), "save_images": ("--save-images", "folder"),
                  "outdir": ("--outdir", "folder"), "dir": ("DIR", "folder")}



def nearest_existing(p: Path) -> Path:
    """`p`, or its nearest ancestor that exists (a file or a folder; the root at the last).

    Parameters
    ----------
    p : Path
        Any path.

    Returns
    -------
    Path
        `p` itself if it exists, else the first of its parents that does.
    """
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def probe_writable(folder: Path, option: str, path: str) -> None:
    """Create and remove a file in the existing `folder`; ``ValueError`` naming `option` if the system refuses.

    "Not writable" is said only when the system refuses the permission (``EACCES``, ``EPERM``, ``EROFS``); any other
    refusal (``/proc``: "No such file or directory") is quoted as the system's words.

    Parameters
    ----------
    folder : Path
        An existing folder.
    option : str
        The option as the user spells it (``"--json"``, ``"--plots"``), named in a refusal.
    path : str
        The path the user gave, quoted in a refusal.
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


def check_output_path(path: str, option: str = "--json") -> Path:
    """`path` as a Path if a file can be written there, else ``ValueError`` naming the option.

    The command line turns the refusal into one line and exit status 2 (:func:`handeye.output.cli.main`).

    Parameters
    ----------
    path : str
        The file the user asked for; its folder must exist.
    option : str
        The option as the user spells it (``"--json"``, ``"--plots"``), named in a refusal.

    Returns
    -------
    Path
    """
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"`{option}`: expected a file path, got {path!r}, which is a folder")
    if not p.parent.is_dir():
        existing = nearest_existing(p.parent)
        if existing.exists() and not existing.is_dir():  # /tmp/afile/x.json: the system would say "Not a directory"
            raise ValueError(f"`{option}`: expected a file in an existing folder, got {path!r}, inside {str(existing)!r}, which is a file")
        raise ValueError(f"`{option}`: expected a file in an existing folder, got {path!r} (folder {str(p.parent)!r} does not exist)")
    probe_writable(p.parent, option, path)
    return p


def check_output_dir(path: str, option: str) -> Path:
    """`path` as a Path if it is (or can be created as) a writable folder, else ``ValueError`` naming the option.

    Parameters
    ----------
    path : str
        The folder the user asked for (created later, with its missing parents, if missing).
    option : str
        The option as the user spells it (``"--json"``, ``"--plots"``), named in a refusal.

    Returns
    -------
    Path
        `path`; the nearest existing folder above it took a probe file.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"`{option}`: expected a folder (it is created if missing), got {path!r}, which is a file")
    existing = nearest_existing(p)  # the folder is created with its missing parents: the nearest existing one must take it
    if not existing.is_dir():
        raise ValueError(f"`{option}`: expected a folder (it is created if missing), got {path!r}, inside {str(existing)!r}, which is a file")
    probe_writable(existing, option, path)
    return p


def check_outputs(args: argparse.Namespace) -> None:
    """Check every output path of `args` (:data:`OUTPUT_OPTIONS`) before any work: a long run must not fail at its end.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line; attributes of :data:`OUTPUT_OPTIONS` that are set are checked.
    """
    for attr, (option, kind) in OUTPUT_OPTIONS.items():
        value = getattr(args, attr, None)
        if value:
            (check_output_path if kind == "file" else check_output_dir)(value, option)


def write_text_atomic(path: str, text: str, option: str = "--json") -> None:
    """Write `text` to `path` all or nothing: a temporary file in the same folder, then ``os.replace``.

    On any error the temporary file is removed and an existing `path` is left as it was.

    Parameters
    ----------
    path : str
        The file to write (checked first, :func:`check_output_path`).
    text : str
        Its whole content (UTF-8).
    option : str
        The option as the user spells it (``"--json"``, ``"--plots"``), named in a refusal.
    """
    import tempfile

    p = check_output_path(path, option)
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


def move_files_into(src: Path, dst: Path) -> None:
    """Rename every file below `src` to the same place below the existing folder `dst` (sub-folders created).

    Parameters
    ----------
    src : Path
        The staging folder.
    dst : Path
        An existing folder on the same file system.
    """
    for f in sorted(src.rglob("*")):
        target = dst / f.relative_to(src)
        if f.is_dir():
            target.mkdir(exist_ok=True)
        else:
            os.replace(f, target)


@contextlib.contextmanager
def staged_folder(folder: str) -> Iterator[Path]:
    """A temporary folder to write into; on success what it holds becomes `folder`, or is renamed into it.

    A missing `folder` (and its missing parents) is staged in a hidden temporary folder beside it, in the nearest
    folder that exists, and appears by one rename on success; an existing `folder` is staged inside itself and
    receives its files one by one.  Each file appears whole or not at all (``os.replace`` within one file system);
    on any error, Ctrl-C included, the temporary folder is removed: `folder` keeps what it held, and a folder
    that did not exist is not created.

    Parameters
    ----------
    folder : str
        The output folder the user asked for (checked by :func:`check_outputs` before).

    Yields
    ------
    staged : Path
        The folder to write into; its files appear in `folder` when the ``with`` block ends without error.
    """
    import shutil
    import tempfile

    out = Path(folder)
    if out.is_dir():
        tmp = Path(tempfile.mkdtemp(prefix=".handeye-", suffix=".tmp", dir=out))
        try:
            yield tmp
            move_files_into(tmp, out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return
    full = Path(os.path.abspath(out))  # "a/../b" as "b": the folders below `existing` are then the ones created
    existing = nearest_existing(full)  # check_outputs has probed this one: it is a folder that takes new files
    first = full.relative_to(existing).parts[0]  # the missing folder below `existing` that the rename creates
    tmp = Path(tempfile.mkdtemp(prefix=f".{first}.handeye-", suffix=".tmp", dir=existing))
    try:
        staged = tmp / full.relative_to(existing)
        staged.mkdir(parents=True)  # a plain mkdir's permissions (mkdtemp's 0700 stays on `tmp`, which is not kept)
        yield staged
        if (existing / first).exists():  # created meanwhile by someone else: add the files to it
            move_files_into(tmp / first, existing / first)
        else:
            os.rename(tmp / first, existing / first)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def paths_in_folder(paths: list[Path], staged: Path, folder: str) -> list[Path]:
    """The final paths in `folder` of files written into the `staged` folder.

    Parameters
    ----------
    paths : list of Path
        Files written below `staged`.
    staged : Path
        The staging folder (:func:`staged_folder`).
    folder : str
        The output folder the files end up in.

    Returns
    -------
    list of Path
        The same files below `folder`, in the same order.
    """
    return [Path(folder) / Path(p).relative_to(staged) for p in paths]



def write_json(path: str | None, data: object) -> None:
    """Write `data` as indented JSON to `path` (if given), atomically, and say so.

    The JSON is serialised before the disk is touched; a missing folder is refused (``ValueError``, exit status 2).

    Parameters
    ----------
    path : str or None
        The ``--json`` file (nothing is written if None or empty).
    data : object
        JSON-serialisable (dicts, lists, numbers, strings).
    """
    if path:
        import json

        write_text_atomic(path, json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        print(f"JSON written to {path}")  # not wrapped: a path with spaces stays on one line
