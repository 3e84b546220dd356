import pytest

from handeye.output.cli import build_parser, main


def test_every_command_has_help(capsys):
    for command in ("reproduce", "simulate", "compare", "study", "figures"):
        with pytest.raises(SystemExit) as exc:
            main([command, "--help"])
        assert exc.value.code == 0
        assert "usage:" in capsys.readouterr().out


def test_bad_input_ends_with_a_message_and_status_2(capsys):
    assert main(["simulate", "--move-mm", "0", "--corners", "projected"]) == 2
    err = capsys.readouterr().err
    assert "simulate: error: `move_mm`: expected non-zero lengths" in err and "Traceback" not in err


def test_unknown_command_is_argparse_status_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["calibrat"])
    assert exc.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_parser_lists_the_commands():
    text = build_parser().format_help()
    for command in ("reproduce", "simulate", "compare", "study", "figures"):
        assert command in text


def test_achievable_is_a_command_and_refuses_too_few_trials(capsys):
    assert "achievable" in build_parser().format_help()
    assert main(["achievable", "--trials", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "achievable: error: `trials`: expected a whole number ≥ 2" in err and "Traceback" not in err


# --- issue 17, item 4: the command line users expect ------------------------------------------------------------

import contextlib
import errno
import io
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import handeye.output.cli as cli
import handeye.output.outputs as outputs
from handeye.core.console import WIDTH, fit_width, progress_bar

PYTHON = sys.executable
CONSOLE_SCRIPT = Path(sys.executable).parent / "handeye"


def test_prog_is_how_the_program_was_called():
    assert cli.prog_from_argv0("/usr/lib/python3/site-packages/handeye/__main__.py") == "python -m handeye"
    assert cli.prog_from_argv0("/home/me/.venv/bin/handeye") == "handeye"
    out = subprocess.run([PYTHON, "-m", "handeye", "--help"], capture_output=True, text=True, check=True).stdout
    assert out.startswith("usage: python -m handeye ")
    if CONSOLE_SCRIPT.exists():
        out = subprocess.run([str(CONSOLE_SCRIPT), "calibrate", "--help"], capture_output=True, text=True, check=True).stdout
        assert out.startswith("usage: handeye calibrate ")


def test_help_does_not_import_the_optimisers():
    """``--help`` reads the noise defaults: scipy.optimize / scipy.spatial (0.7 s of 2 s once) and cv2 stay unloaded."""
    code = ("import sys; from handeye.output.cli import build_parser; build_parser().format_help(); "
            "print([m for m in ('scipy.optimize', 'scipy.spatial', 'scipy.stats', 'cv2', 'matplotlib') if m in sys.modules])")
    out = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.fixture
def unwritable_dir(tmp_path):
    """A folder in which this process cannot create a file (a read-only folder; as root, /sys)."""
    d = tmp_path / "read-only"
    d.mkdir()
    d.chmod(0o555)
    try:
        (d / "probe").touch()
    except OSError:
        yield d
        d.chmod(0o755)
        return
    (d / "probe").unlink()
    d.chmod(0o755)
    try:  # root ignores the mode: /sys refuses new files whoever asks
        (Path("/sys") / ".handeye-probe").touch()
    except OSError:
        yield Path("/sys")
        return
    pytest.skip("no folder that refuses writing is available")


@pytest.mark.parametrize("option", ["--json", "--plots"])
def test_an_unwritable_output_is_refused_before_any_work(unwritable_dir, option, monkeypatch, capsys):
    import handeye.realdata.calibrate as calibrate_module

    def no_work(*args, **kwargs):
        raise AssertionError("calibrate_dataset ran although its output cannot be written")

    monkeypatch.setattr(calibrate_module, "calibrate_dataset", no_work)
    path = unwritable_dir / ("out.json" if option == "--json" else "plots")
    t0 = time.perf_counter()
    assert main(["calibrate", "datasets/ros-industrial-test_set_10x10", option, str(path)]) == 2
    err = capsys.readouterr().err
    assert time.perf_counter() - t0 < 5 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert f"calibrate: error: `{option}`: expected a place that can be written, got {str(path)!r}" in err and "not writable" in err


def test_every_output_option_is_checked(tmp_path):
    """Each option in OUTPUT_OPTIONS exists on its command, so that check_outputs sees it."""
    parser = cli.build_parser()
    dests = {a.dest for sub in parser._subparsers._group_actions[0].choices.values() for a in sub._actions}
    assert set(cli.OUTPUT_OPTIONS) <= dests
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    for attr, (option, kind) in cli.OUTPUT_OPTIONS.items():
        args = cli.argparse.Namespace(**{attr: str(a_file / "below") if kind == "file" else str(a_file)})
        with pytest.raises(ValueError, match=f"`{option}`"):
            cli.check_outputs(args)


def test_an_oserror_is_one_line_with_status_1_and_leaves_no_partial_file(tmp_path, monkeypatch, capsys):
    def disk_full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    out = tmp_path / "report.json"
    assert main(["reproduce", "--json", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.endswith(f" reproduce: error: No space left on device: {out}\n") and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []  # neither the file nor its temporary


def test_ctrl_c_while_the_parser_is_built_is_one_line_with_status_130(monkeypatch, capsys):
    """The first fraction of a second (build_parser imports numpy): no traceback either."""
    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["reproduce"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == f"{cli.prog_from_argv0(sys.argv[0])}: interrupted (Ctrl-C); nothing more was written"


def test_ctrl_c_is_one_line_with_status_130(monkeypatch, capsys):
    import handeye.paper.reproduce as reproduce_module

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduce_module, "build_report", interrupted)
    assert main(["reproduce"]) == 130
    err = capsys.readouterr().err
    assert err.strip().endswith("reproduce: interrupted (Ctrl-C); nothing more was written") and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_ctrl_c_during_a_parallel_run_stops_at_once_without_a_traceback():
    """A real SIGINT to `compare` with two worker processes: one line, status 130, within a second or two."""
    if not Path("/proc/self/stat").is_file():
        pytest.skip("the worker processes are found in /proc")
    p = subprocess.Popen([PYTHON, "-m", "handeye", "compare", "--trials", "2000", "--workers", "2"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120  # past the imports, inside the trials: its two workers have started (however loaded)
        while len(_children_of(p.pid)) < 2:
            assert p.poll() is None and time.monotonic() < deadline, "compare ended or never started its workers"
            time.sleep(0.05)
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:  # a failure leaves no run behind: its workers, then itself
        if p.poll() is None:
            for pid in _children_of(p.pid):
                with contextlib.suppress(ProcessLookupError):  # ended meanwhile
                    os.kill(pid, signal.SIGKILL)
            p.kill()
            p.communicate()
    assert p.returncode == 130 and "Traceback" not in err, err
    assert err.strip() == "python -m handeye compare: interrupted (Ctrl-C); nothing more was written"
    assert time.perf_counter() - t0 < 5  # the workers are stopped, not waited for (≈ 10 s for their chunks)


def _children_of(pid: int) -> list[int]:
    """The processes whose parent is `pid` (field 4 of /proc/<pid>/stat, after the parenthesised name)."""
    children = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[1]) == pid:
            children.append(int(stat.parent.name))
    return children


def test_staged_folder_leaves_nothing_on_failure_and_whole_files_on_success(tmp_path):
    target = tmp_path / "plots"
    with pytest.raises(KeyboardInterrupt):
        with outputs.staged_folder(str(target)) as staged:
            (staged / "a.png").write_bytes(b"half")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []  # no empty `plots` left behind, and no temporary folder beside it
    with outputs.staged_folder(str(target)) as staged:
        (staged / "a.png").write_bytes(b"whole")
    assert [p.name for p in tmp_path.iterdir()] == ["plots"]
    assert [p.name for p in target.iterdir()] == ["a.png"] and (target / "a.png").read_bytes() == b"whole"
    assert target.stat().st_mode & 0o777 == 0o777 & ~_umask()  # a plain mkdir's permissions, not mkdtemp's 0700


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def test_staged_folder_creates_missing_parents_only_on_success(tmp_path):
    target = tmp_path / "a" / "b" / "plots"
    with pytest.raises(OSError):
        with outputs.staged_folder(str(target)) as staged:
            (staged / "sub").mkdir()
            (staged / "sub" / "a.png").write_bytes(b"half")
            raise OSError(28, "No space left on device")
    assert list(tmp_path.iterdir()) == []
    with outputs.staged_folder(str(target)) as staged:
        (staged / "sub").mkdir()
        (staged / "sub" / "a.png").write_bytes(b"whole")
    assert [p.relative_to(tmp_path).as_posix() for p in sorted(tmp_path.rglob("*"))] == [
        "a", "a/b", "a/b/plots", "a/b/plots/sub", "a/b/plots/sub/a.png"]
    with outputs.staged_folder(str(tmp_path / "x" / ".." / "c")) as staged:  # "x/../c" is "c": no "x" is created
        (staged / "a.png").write_bytes(b"whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "c"] and (tmp_path / "c" / "a.png").read_bytes() == b"whole"


def test_staged_folder_adds_to_an_existing_folder_file_by_file(tmp_path):
    target = tmp_path / "figures"
    target.mkdir()
    (target / "keep.txt").write_text("mine")
    (target / "a.png").write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt):
        with outputs.staged_folder(str(target)) as staged:
            (staged / "a.png").write_bytes(b"half")
            raise KeyboardInterrupt
    assert sorted(p.name for p in target.iterdir()) == ["a.png", "keep.txt"] and (target / "a.png").read_bytes() == b"old"
    with outputs.staged_folder(str(target)) as staged:
        (staged / "a.png").write_bytes(b"new")
    assert sorted(p.name for p in target.iterdir()) == ["a.png", "keep.txt"] and (target / "a.png").read_bytes() == b"new"
    assert list(tmp_path.iterdir()) == [target]


def test_ctrl_c_while_the_interrupted_plots_folder_is_missing_leaves_nothing(tmp_path, monkeypatch, capsys):
    """`calibrate --plots DIR` interrupted while the plots are drawn: DIR is not created (it was, empty, before)."""
    import handeye.output.figures as figures_module

    def interrupted(result, folder):
        (Path(folder) / "residuals.png").write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(figures_module, "write_calibration_plots", interrupted)
    import handeye.realdata.calibrate as calibrate_module

    class Result:
        def to_dict(self):
            return {}

    monkeypatch.setattr(calibrate_module, "calibrate_dataset", lambda *args, **kwargs: Result())
    monkeypatch.setattr(calibrate_module, "format_result", lambda result: "")
    assert main(["calibrate", "datasets/ros-industrial-test_set_10x10", "--plots", str(tmp_path / "plots")]) == 130
    assert "interrupted (Ctrl-C)" in capsys.readouterr().err and list(tmp_path.iterdir()) == []


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bars_are_off_when_stderr_is_not_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    list(progress_bar(range(3), desc="trials"))
    assert sys.stderr.getvalue() == ""
    monkeypatch.setattr(sys, "stderr", _Terminal())
    list(progress_bar(range(3), desc="trials"))
    assert "trials" in sys.stderr.getvalue() and "\r" in sys.stderr.getvalue()
    monkeypatch.setattr(sys, "stderr", _Terminal())
    list(progress_bar(range(3), desc="trials", enabled=False))  # --quiet
    assert sys.stderr.getvalue() == ""


def test_compare_writes_no_carriage_returns_into_a_redirected_log(capsys):
    assert main(["compare", "--trials", "2", "--workers", "1"]) == 0  # progress on (no --quiet), stderr captured
    assert "\r" not in capsys.readouterr().err


def test_calibrate_shows_its_stages_on_a_terminal(monkeypatch, tmp_path, capsys):
    import numpy as np

    from handeye.realdata.calibrate import calibrate_dataset
    from handeye.realdata.dataset import load_dataset
    from handeye.realdata.simulated import write_simulated_dataset

    folder = write_simulated_dataset(tmp_path / "sim", rng=np.random.default_rng(3), n_views=5)
    monkeypatch.setattr(sys, "stderr", _Terminal())
    calibrate_dataset(load_dataset(folder), rng=np.random.default_rng(0), bootstrap=5, progress=True)
    shown = sys.stderr.getvalue()
    for stage in ("calibrate: detecting the target in 5 images", "calibrate: checking the conventions", "calibrate: ba_full and its 5",
                  "calibrate: the uncertainty (5 bootstrap resamples"):
        assert stage in shown


def test_fit_width_wraps_at_spaces_and_keeps_the_indent():
    text = "  " + " ".join(["word"] * 40) + "\n12. " + "x" * 20 + " y" * 60 + "\nshort\n" + "z" * 130
    lines = fit_width(text).split("\n")
    assert all(len(line) <= WIDTH for line in lines if not line.startswith("z"))
    assert lines[0].startswith("  word") and lines[1].startswith("    word")  # continuation 2 deeper
    n = next(k for k, line in enumerate(lines) if line.startswith("12. "))
    assert lines[n + 1].startswith("    y")  # under the text, past the list marker
    assert "short" in lines and "z" * 130 in lines  # a word longer than the width is kept whole, not cut
    assert fit_width(text).replace("\n", " ").split() == text.replace("\n", " ").split()  # nothing lost


def test_fit_width_keeps_a_number_with_its_unit():
    # the break would fall between "99.9" and "%" (column 100), as it did in calibrate's χ² warning
    line = "  " + "w" * 93 + " 99.9 % of the views, 3.2 mm and 0.5 px"
    lines = fit_width(line).split("\n")
    assert lines[1].lstrip().startswith("99.9 %")
    assert all("\N{NO-BREAK SPACE}" not in part for part in lines)
    assert fit_width(line).replace("\n", " ").split() == line.split()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["reproduce", "simulate", "compare", "achievable", "study", "calibrate"])
def test_every_console_line_fits_100_columns(command_runs, name):
    status, stdout, _ = command_runs[name]
    assert status == 0 and stdout.count("\n") > 5
    too_long = [line for line in stdout.splitlines() if len(line) > WIDTH]
    assert too_long == []


@pytest.mark.slow
def test_calibrate_prints_the_translation_and_quaternion_of_its_json(command_runs):
    _, stdout, data = command_runs["calibrate"]
    lines = stdout.splitlines()
    t = next(line for line in lines if line.strip().startswith("translation_m"))
    q = next(line for line in lines if line.strip().startswith("quaternion_xyzw"))
    parse = lambda line: [float(x) for x in line[line.index("[") + 1:line.index("]")].split(",")]  # noqa: E731
    assert parse(t) == pytest.approx(data["translation_m"], abs=5e-7)  # printed to 6 decimals (µm)
    assert parse(q) == pytest.approx(data["quaternion_xyzw"], abs=5e-7)
    names = [v["image"] for v in data["views"]]
    assert names == [f"images/{k}.png" for k in range(15)]  # relative to the data set, natural order


# --- review of issue 17: what the user reads --------------------------------------------------------------------


@pytest.mark.parametrize("below", ["x.json", "sub/x.json"])
def test_an_output_inside_a_file_says_so(tmp_path, below, capsys):
    a_file = tmp_path / "afile"
    a_file.write_text("x")
    assert main(["reproduce", "--json", str(a_file / below)]) == 2
    err = capsys.readouterr().err
    assert f"got {str(a_file / below)!r}, inside {str(a_file)!r}, which is a file" in err and "does not exist" not in err


def test_a_missing_folder_is_still_said_missing(tmp_path, capsys):
    assert main(["reproduce", "--json", str(tmp_path / "nowhere" / "x.json")]) == 2
    assert f"(folder {str(tmp_path / 'nowhere')!r} does not exist)" in capsys.readouterr().err


@pytest.mark.parametrize("code, words", [(errno.ENOENT, "a file cannot be created in folder {folder!r} (the system says: "),
                                         (errno.EACCES, "folder {folder!r} is not writable ("),
                                         (errno.EROFS, "folder {folder!r} is not writable (")])
def test_not_writable_is_said_only_when_the_system_refuses_the_permission(tmp_path, monkeypatch, code, words):
    """/proc answers "No such file or directory" to a new file: "not writable (No such file …)" contradicted itself."""
    import tempfile

    def refused(*args, **kwargs):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(tempfile, "mkstemp", refused)
    with pytest.raises(ValueError) as exc:
        outputs.check_output_path(str(tmp_path / "x.json"))
    message = str(exc.value)
    assert words.format(folder=str(tmp_path)) + os.strerror(code) + ")" in message
    assert ("not writable" in message) == (code != errno.ENOENT)


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="a Linux /proc")
def test_proc_is_not_called_unwritable_for_a_missing_file(capsys):
    assert main(["reproduce", "--json", "/proc/x.json"]) == 2
    err = capsys.readouterr().err
    assert "`--json`: expected a place that can be written, got '/proc/x.json': " in err and "not writable (No such" not in err


def test_a_reader_that_stops_reading_ends_the_command_silently_with_status_141():
    """`handeye reproduce | head -2`: the pipe is closed before the report is written (its reader has gone)."""
    p = subprocess.Popen([PYTHON, "-m", "handeye", "reproduce"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # before the child has written anything (it is still importing): its first write meets a closed pipe
    err = p.stderr.read().decode()
    p.wait(timeout=120)
    assert (p.returncode, err) == (141, "")  # 128 + SIGPIPE, what a shell shows


def test_help_is_plain_text_without_markup():
    text = build_parser().format_help()
    description = text.split("\n\n")[1]
    assert "``" not in text and ":func:" not in text and ":mod:" not in text
    assert description.endswith(".") and description[0].isupper(), description


def test_calibrate_help_points_to_the_format_page():
    text = build_parser()._subparsers._group_actions[0].choices["calibrate"].format_help()
    assert "docs/calibrate.md in the project" in " ".join(text.split())
    assert (Path(__file__).resolve().parents[2] / "docs" / "calibrate.md").is_file()


def test_a_long_path_with_spaces_is_printed_whole(tmp_path, capsys):
    folder = tmp_path / ("a folder with spaces " * 4).strip()
    folder.mkdir()
    out = folder / "the report.json"
    assert len(f"JSON report written to {out}") > WIDTH  # fit_width would have broken it at a space
    assert main(["reproduce", "--json", str(out)]) == 0
    assert f"\nJSON report written to {out}\n" in capsys.readouterr().out
    assert main(["compare", "--trials", "2", "--workers", "1", "--quiet", "--json", str(out)]) == 0
    assert f"\nJSON written to {out}\n" in capsys.readouterr().out


def test_the_calibrate_hint_of_a_saved_data_set_quotes_its_path(tmp_path, capsys):
    out = tmp_path / ("my data set " * 8).strip()
    assert main(["simulate", "--save-dataset", str(out), "--views", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    hint = next(line for line in lines if line.startswith("calibrate it with:"))
    assert shlex.split(hint.split(":", 1)[1])[-2:] == ["calibrate", str(out)]
    assert f"simulated data set written to {out}" in lines and f"ground truth in {out / 'truth.json'}" in lines


@pytest.mark.slow
def test_eye_to_hand_calibration_prints_a_quaternion_with_w_positive_and_plots_whole_paths(tmp_path, capsys):
    """The simulated eye-to-hand camera (T_cam2base ≈ 156° about (0.51, 0.79, −0.33)): scipy gives w = −0.21 unless canonical."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    from handeye.realdata.simulated import write_simulated_dataset

    folder = write_simulated_dataset(tmp_path / "e2h", rng=np.random.default_rng(3), setup="eye_to_hand", n_views=5)
    truth = np.array(json.loads((folder / "truth.json").read_text())["T_cam2base"])
    assert Rotation.from_matrix(truth[:3, :3]).as_quat()[3] < -0.1  # what the JSON held before as_quat(canonical=True)
    plots = tmp_path / ("the plots of a calibration " * 4).strip()
    assert main(["calibrate", str(folder), "--bootstrap", "5", "--json", str(tmp_path / "e2h.json"), "--plots", str(plots)]) == 0
    out = capsys.readouterr().out
    data = json.loads((tmp_path / "e2h.json").read_text())
    q = np.array(data["quaternion_xyzw"])
    assert q[3] > 0.1  # the same rotation, the sign that has w ≥ 0
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), np.array(data["T_cam2base"])[:3, :3], atol=2e-6)  # T to 6 decimals
    assert f"[{', '.join(f'{x:.6f}' for x in q)}]" in out  # the console shows the JSON's quaternion
    written = [line.removeprefix("plot written to ") for line in out.splitlines() if line.startswith("plot written to ")]
    assert written and all(Path(p).is_file() and Path(p).parent == plots for p in written)
