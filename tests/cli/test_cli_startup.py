"""What the command line imports before it runs: only the command it was given."""

import json
import subprocess
import sys

import pytest

from rapidmove.cli import COMMANDS

CODE = """
import contextlib, io, json, sys
from rapidmove.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    status = main(sys.argv[1:])
print(json.dumps([status, sorted(m for m in sys.modules if m.endswith("_cmd"))]))
"""


def _loaded(*argv):
    out = subprocess.run([sys.executable, "-c", CODE, *argv], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.splitlines()[-1])


def test_help_imports_no_command_module():
    assert _loaded("--help") == [0, []]


@pytest.mark.parametrize("name, module", [("simulate", "simulate_cmd"), ("sweep", "sweep_cmd")])
def test_a_command_imports_its_own_module_alone(name, module):
    assert module in {m for _name, m, _help in COMMANDS}
    assert _loaded(name, "--help") == [0, [f"rapidmove.cli.{module}"]]
