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

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import handeye.output.cli as cli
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
    p = subprocess.Popen([PYTHON, "-m", "handeye", "compare", "--trials", "2000", "--workers", "2"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(6)  # past the imports, inside the trials
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "Traceback" not in err, err
    assert err.strip() == "python -m handeye compare: interrupted (Ctrl-C); nothing more was written"
    assert time.perf_counter() - t0 < 5  # the workers are stopped, not waited for (≈ 10 s for their chunks)


def test_staged_folder_leaves_nothing_on_failure_and_whole_files_on_success(tmp_path):
    target = tmp_path / "plots"
    with pytest.raises(KeyboardInterrupt):
        with cli._staged_folder(str(target)) as staged:
            (staged / "a.png").write_bytes(b"half")
            raise KeyboardInterrupt
    assert list(target.iterdir()) == []
    with cli._staged_folder(str(target)) as staged:
        (staged / "a.png").write_bytes(b"whole")
    assert [p.name for p in target.iterdir()] == ["a.png"] and (target / "a.png").read_bytes() == b"whole"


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
