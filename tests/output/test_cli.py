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
