"""Every subcommand through the installed ``rapidmove`` entry point, as a user runs it: a real
run where it is quick, ``--help`` where a run takes minutes (those runs are tested in
process, through ``main``, elsewhere)."""

import json
import shutil
import subprocess

import pandas as pd
import pytest
from conftest import SHARED_DATA

from rapidmove.cli import COMMANDS

EXE = shutil.which("rapidmove")
ASC = (SHARED_DATA / "eyelink"
       / "example_eyelink_events.asc")

pytestmark = pytest.mark.skipif(EXE is None, reason="the rapidmove entry point is not installed")


def run(*args, cwd=None):
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


@pytest.mark.parametrize("name", [name for name, _module, _help in COMMANDS])
def test_every_subcommand_has_help(name):
    out = run(name, "--help")
    assert out.returncode == 0 and out.stdout.startswith(f"usage: rapidmove {name}")


def test_simulate_json():
    out = run("simulate", "--format", "json")
    assert out.returncode == 0
    assert abs(json.loads(out.stdout)["peak_velocity"] - 0.29466148633) < 1e-7


def test_figure_sweep_fit_plot(tmp_path):
    assert run("figure", "pulse-step", "--out", tmp_path / "f.png").returncode == 0
    table = tmp_path / "s.csv"
    out = run("sweep", "--pulse-amplitude", "0.03:0.2:12", "--out", table)
    assert out.returncode == 0 and "12 movements" in out.stdout
    assert len(pd.read_csv(table)) == 12
    fit = run("fit", table)
    assert fit.returncode == 0 and "linear:" in fit.stdout
    plot = run("plot-main-sequence", table, "--out", tmp_path / "ms.png")
    assert plot.returncode == 0 and (tmp_path / "ms.png").stat().st_size > 10_000


def test_command_then_simulate_gives_the_targets():
    out = run("command", "--amplitude", "0.03", "--peak-velocity", "0.29", "--step-amplitude",
              "0.02", "--format", "json")
    assert out.returncode == 0
    cmd = json.loads(out.stdout)["command"]
    sim = run("simulate", "--format", "json",
              *[f"--{k.replace('_', '-')}={v!r}" for k, v in cmd.items()])
    mv = json.loads(sim.stdout)
    assert abs(mv["termination_position"] / 0.03 - 1) < 1e-6
    assert abs(mv["peak_velocity"] / 0.29 - 1) < 1e-6


@pytest.mark.skipif(not ASC.is_file(), reason="the EyeLink recording is not in ../shared/data")
def test_segment_eyelink(tmp_path):
    out = run("segment", ASC, "--pixels-per-degree", "21.75", "--out", tmp_path / "m.csv")
    assert out.returncode == 0 and "250 Hz" in out.stdout
    assert len(pd.read_csv(tmp_path / "m.csv")) > 150


def test_bad_input_is_one_line_exit_2():
    out = run("simulate", "--mass", "0")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "--mass" in out.stderr
