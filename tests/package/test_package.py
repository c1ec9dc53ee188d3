"""The installed package: metadata, the public API and the entry points."""

import subprocess
import sys
from importlib.metadata import metadata
from pathlib import Path

from conftest import REPO

import rapidmove

ROOT = REPO


def test_licence_is_bsd_and_shipped():
    assert metadata("rapidmove")["License-Expression"] == "BSD-3-Clause"
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
    assert (ROOT / "CITATION.cff").is_file() and (ROOT / "CHANGELOG.md").is_file()
    assert (Path(rapidmove.__file__).parent / "py.typed").is_file()


def test_every_public_name_resolves():
    for name in rapidmove.__all__:
        assert getattr(rapidmove, name) is not None, name
    assert callable(rapidmove.segment) and callable(rapidmove.fit_plant)


def test_import_stays_light():
    # the lazily exported workflows must not pull pandas, scipy or numba into a bare import
    code = ("import sys, rapidmove; "
            "print(sorted(m for m in ('pandas', 'scipy', 'numba') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_python_dash_m_runs_the_cli():
    out = subprocess.run([sys.executable, "-m", "rapidmove", "--version"], capture_output=True,
                         text=True)
    assert out.returncode == 0 and rapidmove.__version__ in out.stdout + out.stderr
    bad = subprocess.run([sys.executable, "-m", "rapidmove", "simulate", "--mass", "0"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
