"""Outputs that cannot be written exit 2 in one line; multi-file outputs are all or nothing;
figures are byte-identical from run to run."""

import errno
import os
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import tree
from matplotlib.figure import Figure

import rapidmove
from rapidmove.cli import main
from rapidmove.errors import OutputError

SMALL_MAP = ["--pulse-duration", "0.05,0.1", "--step-amplitude", "0,0.02",
             "--pulse-amplitude", "0.02:0.16:10", "--engine", "reference", "--quiet"]
SMALL_SWEEP = ["--pulse-amplitude", "0.05,0.1", "--engine", "reference", "--quiet"]
LONG = "n" * 300
ROOT_LINUX = pytest.mark.skipif(not sys.platform.startswith("linux") or os.geteuid() != 0,
                                reason="os.access says yes under /proc and /sys only to root on Linux")


def one_line_error(capsys, *words):
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    for word in words:
        assert word in err, (word, err)
    return err


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A CSV recording of one simulated hand movement (t_s, x_m) at 500 Hz."""
    m = rapidmove.simulate(rapidmove.PulseStep(0.1, 0.1, 0.02), sample_interval=0.002)
    t = np.arange(0, 1.5, 0.002)
    x = np.interp(t - 0.3, m.trajectory.t, m.trajectory.x, left=0.0)
    path = tmp_path_factory.mktemp("rec") / "rec.csv"
    pd.DataFrame({"t_s": t, "x_m": x}).to_csv(path, index=False)
    return path


def enospc_savefig(monkeypatch, when=lambda fname: True):
    """Figure.savefig writes half a figure and fails as on a full disk (when ``when(fname)``)."""
    real = Figure.savefig

    def savefig(self, fname, **kwargs):
        if not when(str(fname)):
            return real(self, fname, **kwargs)
        with open(fname, "wb") as fh:
            fh.write(b"half a figure")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(fname))

    monkeypatch.setattr(Figure, "savefig", savefig)


# --- paths that look writable but are not ------------------------------------------------------

@ROOT_LINUX
@pytest.mark.parametrize("argv", [
    ["figure", "pulse-step", "--out", "/proc/rapidmove-test.png"],
    ["sweep", *SMALL_SWEEP, "--out", "/proc/rapidmove-test.csv"],
    ["simulate", "--trajectory", "/sys/rapidmove-test.csv"],
    ["simulate", "--plot", "/sys/kernel/rapidmove-test.svg"],
    ["map", *SMALL_MAP, "--out", "/proc/rapidmove-test"],
    ["map", *SMALL_MAP, "--out", "/sys/rapidmove-test"],
    ["reproduce", "--quiet", "--out", "/proc/rapidmove-test"],
    ["sensitivity", "--n", "4", "--quiet", "--out", "/sys/rapidmove-test"],
])
def test_proc_and_sys_exit_2(capsys, argv):
    assert os.access(os.path.dirname(argv[-1]), os.W_OK)  # what the old check trusted
    assert main(argv) == 2
    one_line_error(capsys, argv[-1], "cannot")
    assert not os.path.exists(argv[-1])


@ROOT_LINUX
def test_segment_into_proc_exits_2(capsys, recording):
    assert main(["segment", str(recording), "--out", "/proc/rapidmove-test.csv"]) == 2
    one_line_error(capsys, "--out", "/proc/rapidmove-test.csv")


@pytest.mark.parametrize("argv", [
    ["figure", "pulse-step", "--out", f"{LONG}.png"],
    ["sweep", *SMALL_SWEEP, "--out", f"{LONG}.csv"],
    ["simulate", "--trajectory", f"{LONG}.csv"],
    ["simulate", "--plot", f"{LONG}.pdf"],
    ["map", *SMALL_MAP, "--out", LONG],
    ["reproduce", "--quiet", "--out", LONG],
    ["sensitivity", "--n", "4", "--quiet", "--out", LONG],
    ["segment", "REC", "--out", f"{LONG}.csv"],
])
def test_a_name_too_long_exits_2(tmp_path, capsys, recording, argv):
    argv = [str(recording) if a == "REC" else str(tmp_path / a) if a.startswith(LONG) else a
            for a in argv]
    assert main(argv) == 2
    one_line_error(capsys, "bytes long", "allows at most 255")
    assert tree(tmp_path) == {}


def test_a_folder_that_is_not_writable_for_a_user(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    assert main(["figure", "pulse-step", "--out", str(ro / "f.png")]) == 2
    one_line_error(capsys, "--out", "Permission denied")


# --- a full disk --------------------------------------------------------------------------------

@pytest.fixture
def small_disk(tmp_path):
    """A 512 KiB tmpfs with only ``room`` bytes left (call ``fill(room)``); root only."""
    if os.geteuid() != 0 or not shutil.which("mount"):
        pytest.skip("mounting a tmpfs needs root (the monkeypatched ENOSPC tests still run)")
    mnt = tmp_path / "disk"
    mnt.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", str(mnt)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")

    def fill(room):
        (mnt / "filler").mkdir()
        st = os.statvfs(mnt)
        with open(mnt / "filler" / "zeros", "wb") as fh:
            fh.write(b"\0" * (st.f_bavail * st.f_frsize - room))

    try:
        yield mnt, fill
    finally:
        subprocess.run(["umount", str(mnt)], check=True)


def test_full_disk_single_file(small_disk, capsys):
    disk, fill = small_disk
    fill(8192)
    before = tree(disk)
    assert main(["figure", "pulse-step", "--out", str(disk / "f.png")]) == 2
    one_line_error(capsys, str(disk / "f.png"), "No space left on device")
    assert tree(disk) == before


def test_full_disk_map_leaves_the_folder_as_it_was(small_disk, capsys):
    disk, fill = small_disk
    old = disk / "old"
    old.mkdir()
    (old / "map.csv").write_text("an earlier map\n")
    (old / "notes.txt").write_text("mine\n")
    fill(16384)  # room for map.csv, not for the heat maps
    before = tree(disk)
    for out in (disk / "new", old):
        assert main(["map", *SMALL_MAP, "--out", str(out)]) == 2
        err = one_line_error(capsys, "No space left on device")
        assert err.startswith(f"error: {out}/map-") and "cannot be written" in err, err
        assert tree(disk) == before


def test_full_disk_simulated_single_file(tmp_path, capsys, monkeypatch):
    enospc_savefig(monkeypatch)
    assert main(["figure", "pulse-step", "--out", str(tmp_path / "f.png")]) == 2
    one_line_error(capsys, f"{tmp_path / 'f.png'}: cannot be written (No space left on device)")
    assert tree(tmp_path) == {}


def test_full_disk_simulated_sweep(tmp_path, capsys, monkeypatch):
    def to_csv(self, path, **kwargs):
        with open(path, "w") as fh:
            fh.write("half,a\n")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(pd.DataFrame, "to_csv", to_csv)
    (tmp_path / "t.csv").write_text("old\n")
    assert main(["sweep", *SMALL_SWEEP, "--out", str(tmp_path / "t.csv")]) == 2
    one_line_error(capsys, f"{tmp_path / 't.csv'}: cannot be written (No space left on device)")
    assert tree(tmp_path) == {"t.csv": b"old\n"}


# --- several files: all or nothing --------------------------------------------------------------

def test_map_jobs_0_creates_nothing(tmp_path, capsys):
    out = tmp_path / "mapdir"
    assert main(["map", *SMALL_MAP, "--jobs", "0", "--out", str(out)]) == 2
    one_line_error(capsys, "--jobs: got 0; expected a whole number >= 1")
    assert tree(tmp_path) == {}


def test_reproduce_jobs_0_creates_nothing(tmp_path, capsys):
    out = tmp_path / "repro"
    assert main(["reproduce", "--jobs", "0", "--quiet", "--out", str(out)]) == 2
    one_line_error(capsys, "--jobs: got 0; expected a whole number >= 1")
    assert tree(tmp_path) == {}


@pytest.mark.parametrize("existing", [False, True])
def test_map_failing_late_leaves_the_folder_as_it_was(tmp_path, capsys, monkeypatch, existing):
    out = tmp_path / "mapdir"
    if existing:
        out.mkdir()
        (out / "map.csv").write_text("an earlier map\n")
        (out / "notes.txt").write_text("mine\n")
    before = tree(tmp_path)
    enospc_savefig(monkeypatch, when=lambda fname: "map-log-r2.svg" in fname)
    assert main(["map", *SMALL_MAP, "--out", str(out)]) == 2
    one_line_error(capsys, str(out / "map-log-r2.svg"), "No space left on device")
    assert tree(tmp_path) == before


def test_map_into_an_existing_folder_merges(tmp_path, capsys):
    out = tmp_path / "mapdir"
    out.mkdir()
    (out / "map.csv").write_text("an earlier map\n")
    (out / "notes.txt").write_text("mine\n")
    assert main(["map", *SMALL_MAP, "--out", str(out)]) == 0
    files = tree(out)
    assert files.pop("notes.txt") == b"mine\n"
    assert sorted(files) == ["map-linear-r2.png", "map-linear-r2.svg", "map-log-r2.png",
                             "map-log-r2.svg", "map.csv", "map.units.json", "summary.json"]
    assert len(pd.read_csv(out / "map.csv")) == 4


def _small_reproduce(out):
    from rapidmove.analysis.claims import FamilySpec
    from rapidmove.workflows.reproduce import reproduce

    families = {"pulse-amplitude": FamilySpec("pulse-amplitude", tuple(np.linspace(0.02, 0.2, 8)),
                                              (("pulse_duration", 0.1), ("step_amplitude", 0.02)))}
    return reproduce(out, jobs=2, families=families, sensitivity_n=4,
                     map_spec={"pulse_duration": "0.1", "step_amplitude": "0",
                               "pulse_amplitude": "0.02:0.16:8"},
                     dimensionless_spec={"d_omega": "1", "xs_over_dstar": "0",
                                         "xp_over_dstar": "0.2:8:8"})


@pytest.mark.parametrize("existing", [False, True])
def test_reproduce_failing_late_leaves_the_folder_as_it_was(tmp_path, monkeypatch, existing):
    out = tmp_path / "repro"
    if existing:
        out.mkdir()
        (out / "figure2.png").write_bytes(b"an earlier figure")
        (out / "notes.txt").write_text("mine\n")
    before = tree(tmp_path)
    enospc_savefig(monkeypatch, when=lambda fname: "figure4" in fname)  # after figure2, 3, tables
    with pytest.raises(OutputError, match=r"figure4\.png: cannot be written \(No space left"):
        _small_reproduce(out)
    assert tree(tmp_path) == before


def test_segment_tracker_saccades_of_a_csv_writes_nothing(tmp_path, capsys, recording):
    out = tmp_path / "seg.csv"
    assert main(["segment", str(recording), "--out", str(out), "--tracker-saccades",
                 str(tmp_path / "tracker.csv")]) == 2
    one_line_error(capsys, "--tracker-saccades", "no tracker events")
    assert tree(tmp_path) == {}


def test_segment_failing_table_write_leaves_no_sidecar(tmp_path, capsys, recording, monkeypatch):
    def to_csv(self, path, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(pd.DataFrame, "to_csv", to_csv)
    out = tmp_path / "seg.csv"
    assert main(["segment", str(recording), "--out", str(out)]) == 2
    one_line_error(capsys, f"{out}: cannot be written (No space left on device)")
    assert tree(tmp_path) == {}


def test_segment_writes_the_table_and_its_units(tmp_path, capsys, recording):
    out = tmp_path / "seg.csv"
    assert main(["segment", str(recording), "--out", str(out)]) == 0
    assert sorted(tree(tmp_path)) == ["seg.csv", "seg.units.json"]
    assert len(pd.read_csv(out)) == 1


def test_simulate_failing_plot_leaves_no_trajectory(tmp_path, capsys, monkeypatch):
    enospc_savefig(monkeypatch)
    (tmp_path / "old.csv").write_text("old\n")
    assert main(["simulate", "--trajectory", str(tmp_path / "t.csv"), "--plot",
                 str(tmp_path / "f.png")]) == 2
    one_line_error(capsys, str(tmp_path / "f.png"), "No space left on device")
    assert tree(tmp_path) == {"old.csv": b"old\n"}


def test_sensitivity_failing_late_writes_nothing(tmp_path, capsys, monkeypatch):
    enospc_savefig(monkeypatch, when=lambda fname: "sensitivity.svg" in fname)
    out = tmp_path / "sens"
    assert main(["sensitivity", "--n", "4", "--pulse-amplitude", "0.005:0.15:24", "--no-oat",
                 "--quiet", "--out", str(out)]) == 2
    one_line_error(capsys, str(out / "sensitivity.svg"), "No space left on device")
    assert tree(tmp_path) == {}


# --- byte-identical figures ---------------------------------------------------------------------

@pytest.mark.parametrize("suffix", [".svg", ".pdf", ".png"])
def test_figures_are_byte_identical(tmp_path, capsys, suffix):
    paths = [tmp_path / f"{name}{suffix}" for name in ("a", "b")]
    for path in paths:
        assert main(["figure", "pulse-step", "--out", str(path)]) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()
    plots = [tmp_path / f"p{name}{suffix}" for name in ("a", "b")]
    for path in plots:
        assert main(["simulate", "--plot", str(path)]) == 0
    data = plots[0].read_bytes()
    assert data == plots[1].read_bytes()
    assert b"CreationDate" not in data and b"<dc:date>" not in data


def test_svg_is_byte_identical_across_processes(tmp_path):
    code = "import sys; from rapidmove.cli import main; sys.exit(main(sys.argv[1:]))"
    paths = [tmp_path / f"{name}.svg" for name in ("a", "b")]
    for path in paths:
        subprocess.run([sys.executable, "-c", code, "figure", "pulse-step", "--out", str(path)],
                       check=True, capture_output=True)
    assert paths[0].read_bytes() == paths[1].read_bytes()
