"""The README stays a page a newcomer reads in a minute, and keeps the two set-up commands.

The measurement narrative lives in ``docs/guide/benchmarks.md`` and ``docs/guide/testing.md``;
the README keeps each set-up command verbatim, as a code line of its own, with its measured
time in the one line after it.
"""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"
MAX_LINES = 100
#: Exactly what a newcomer types: install and reproduce the paper; install and run the tests.
SETUP_COMMANDS = (
    "pip install . && rapidmove reproduce --out rapidmove-reproduction",
    'pip install -e ".[test]" && python -m pytest -q',
)
#: The line after a set-up command (and its blank line): "Measured: " and a time.
MEASURED = re.compile(r"^Measured: .*\b\d+(\.\d+)? (min|s)\b")


def problems(text):
    """What is wrong with a README ``text``, one line each (empty when nothing is)."""
    lines = text.splitlines()
    found = []
    if len(lines) > MAX_LINES:
        found.append(f"{len(lines)} lines, more than {MAX_LINES}: move the details to docs/")
    for command in SETUP_COMMANDS:
        at = [i for i, line in enumerate(lines) if line == "    " + command]
        if not at:
            found.append(f"the set-up command {command!r} is not a code line of its own")
        elif not any(MEASURED.match(line) for line in lines[at[0] + 1 : at[0] + 3]):
            found.append(f"no 'Measured: TIME' line right after {command!r}")
    return found


def test_the_readme_is_short_and_keeps_the_setup_commands():
    assert not problems(README.read_text())


def test_the_check_refuses_a_long_readme_a_changed_command_or_a_missing_time():
    text = README.read_text()
    assert any("more than" in p for p in problems(text + "a line\n" * MAX_LINES))
    changed = text.replace("python -m pytest -q", "pytest")
    assert any("is not a code line" in p for p in problems(changed))
    untimed = re.sub(r"(?m)^Measured: .*$", "Takes a while.", text)
    assert sum("Measured" in p for p in problems(untimed)) == len(SETUP_COMMANDS)
