"""Conventions every command follows: help for each flag and examples that parse, unknown
flags named with their command, every file written named on stderr ('wrote'/'replaced'),
--quiet, and stdout kept for results."""

import argparse
import shlex

import pytest

from rapidmove.cli import COMMANDS, build_parser, main
from rapidmove.cli._examples import EXAMPLES

NAMES = [name for name, _module, _help in COMMANDS]


def subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


@pytest.mark.parametrize("name", NAMES)
def test_every_flag_has_help_and_the_command_has_examples(name):
    sub = subparsers()[name]
    for action in sub._actions:
        assert action.help and action.help != argparse.SUPPRESS, (name, action.option_strings)
    assert EXAMPLES[name], name
    assert sub.epilog.startswith("examples:")
    for _what, line in EXAMPLES[name]:
        assert f"  {line}" in sub.epilog


@pytest.mark.parametrize(("name", "line"), [(n, line) for n in NAMES for _w, line in EXAMPLES[n]])
def test_every_example_is_a_valid_command_line(name, line):
    words = shlex.split(line)
    assert words[:2] == ["rapidmove", name]
    args, extra = build_parser().parse_known_args(words[1:])
    assert extra == [] and args.subcommand == name


# fit and command print their results; explore serves a page (its downloads are the browser's)
@pytest.mark.parametrize("name", [n for n in NAMES if n not in ("fit", "command", "explore")])
def test_commands_that_write_state_the_overwrite_policy_and_take_quiet(name):
    sub = subparsers()[name]
    assert "replaced FILE" in sub.epilog and "--quiet" in sub._option_string_actions


def test_an_unknown_flag_names_the_command_and_the_flag_meant(capsys):
    assert main(["simulate", "--pulse-amp", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "rapidmove simulate: unrecognized arguments: --pulse-amp" in err
    assert "did you mean --pulse-amplitude?" in err and "rapidmove simulate --help" in err


def test_an_unknown_flag_far_from_any_gets_no_guess(capsys):
    assert main(["map", "--zzzzzz", "--out", "m"]) == 2
    err = capsys.readouterr().err
    assert "rapidmove map: unrecognized arguments: --zzzzzz" in err and "did you mean" not in err


def test_wrote_then_replaced_then_quiet(tmp_path, capsys):
    traj, plot = tmp_path / "t.csv", tmp_path / "f.svg"
    argv = ["simulate", "--trajectory", str(traj), "--plot", str(plot), "--format", "json"]
    assert main(argv) == 0
    first = capsys.readouterr()
    assert first.err.splitlines() == [f"wrote {traj}", f"wrote {plot}"]
    assert first.out.count("\n") == 1 and first.out.startswith("{")  # the result alone
    assert main(argv) == 0
    second = capsys.readouterr()
    assert second.err.splitlines() == [f"replaced {traj}", f"replaced {plot}"]
    assert second.out == first.out
    assert main([*argv, "--quiet"]) == 0
    third = capsys.readouterr()
    assert third.err == "" and third.out == first.out


def test_a_table_and_its_units_sidecar_are_both_named(tmp_path, capsys):
    rec = tmp_path / "rec.csv"
    t = [i / 200 for i in range(400)]
    x = [0.0 if s < 0.5 else min(0.03, 0.03 * (s - 0.5) / 0.2) for s in t]
    rec.write_text("t,x_m\n" + "".join(f"{a},{b}\n" for a, b in zip(t, x, strict=True)))
    out = tmp_path / "movements.csv"
    assert main(["segment", str(rec), "--out", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [f"wrote {out}", f"wrote {tmp_path / 'movements.units.json'}"]


def test_a_folder_output_names_each_file_and_leaves_others_alone(tmp_path, capsys):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    argv = ["sensitivity", "--n", "4", "--pulse-amplitude", "0.04:0.1:4", "--no-oat",
            "--engine", "reference", "--jobs", "1", "--out", str(folder), "--format", "json"]
    assert main(argv) == 0
    err = capsys.readouterr().err.splitlines()
    named = {line.split(" ", 1)[1] for line in err}
    assert all(line.startswith("wrote ") for line in err), err
    assert str(folder / "sensitivity.json") in named and str(folder / "notes.txt") not in named
    assert (folder / "notes.txt").read_text() == "mine"
    assert main(argv) == 0
    err = capsys.readouterr().err.splitlines()
    assert err and all(line.startswith("replaced ") for line in err), err


def test_a_failed_run_names_no_file(tmp_path, capsys):
    out = tmp_path / "f.png"
    assert main(["figure", "pulse-step", "--pulse-duration", "-1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and "wrote" not in err and not out.exists()
