"""The output layer: temporaries named after their owner, stale ones removed, folders all or nothing."""

import errno
import os
import subprocess
import sys

import pytest
from conftest import tree

from rapidmove.errors import OutputError
from rapidmove.io.atomic import atomic_output, check_output_folder, check_output_path, remove_stale
from rapidmove.io.staging import output_folder, staged_outputs


def dead_pid():
    """The pid of a process that has exited (and been reaped)."""
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], check=True,
                          capture_output=True, text=True)
    return int(done.stdout)


def test_temporary_is_named_after_the_output_and_the_process(tmp_path):
    target = tmp_path / "t.csv"
    with atomic_output(target) as tmp:
        name = tmp.name
        assert tmp.parent == tmp_path and tmp.exists()
        tmp.write_text("x")
    assert name.startswith(f".t.csv.{os.getpid()}.") and name.endswith(".part")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old")
    with pytest.raises(OutputError, match=r"t\.csv: cannot be written \(No space left on device\)"):
        with atomic_output(target) as tmp:
            tmp.write_text("half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))
    assert tree(tmp_path) == {"t.csv": b"old"}


def test_an_interrupt_leaves_no_temporary(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with atomic_output(tmp_path / "t.csv") as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    assert tree(tmp_path) == {}


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    dead, alive = dead_pid(), os.getppid()
    stale_file = tmp_path / f".t.csv.{dead}.0123abcd.part"
    stale_dir = tmp_path / f".t.csv.{dead}.4567abcd.part"
    live = tmp_path / f".t.csv.{alive}.89abcdef.part"
    own = tmp_path / f".t.csv.{os.getpid()}.00000000.part"
    other = tmp_path / f".u.csv.{dead}.0123abcd.part"
    for path in (stale_file, live, own, other):
        path.write_text("x")
    stale_dir.mkdir()
    (stale_dir / "t.csv").write_text("x")
    assert sorted(remove_stale(tmp_path, "t.csv")) == sorted([stale_file, stale_dir])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in (live, own, other))


def test_a_long_name_that_fits_is_written(tmp_path):
    """The temporary's name is longer than the output's: it is shortened to fit."""
    target = tmp_path / ("n" * 250 + ".csv")
    check_output_path("--out", target, (".csv",))
    with atomic_output(target) as tmp:
        tmp.write_text("x")
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


@pytest.mark.parametrize("check", [check_output_path, check_output_folder])
def test_a_name_too_long_is_caught_before_writing(tmp_path, check):
    with pytest.raises(OutputError, match="304 bytes long.*allows at most 255"):
        check("--out", tmp_path / ("n" * 300 + ".csv"))
    assert tree(tmp_path) == {}


def test_a_new_folder_appears_complete_or_not_at_all(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError):
        with output_folder(out) as folder:
            (folder / "a.csv").write_text("a")
            raise RuntimeError("later step failed")
    assert tree(tmp_path) == {}
    with output_folder(out) as folder:
        (folder / "a.csv").write_text("a")
        assert not out.exists()
    assert tree(tmp_path) == {"out": None, "out/a.csv": b"a"}


def test_an_existing_folder_is_merged_into_only_on_success(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "a.csv").write_text("old a")
    (out / "keep.txt").write_text("mine")
    before = tree(tmp_path)
    with pytest.raises(RuntimeError):
        with output_folder(out) as folder:
            (folder / "a.csv").write_text("new a")
            (folder / "b.csv").write_text("b")
            raise RuntimeError("later step failed")
    assert tree(tmp_path) == before
    with output_folder(out) as folder:
        (folder / "a.csv").write_text("new a")
        (folder / "sub").mkdir()
        (folder / "sub" / "c.csv").write_text("c")
    assert tree(out) == {"a.csv": b"new a", "keep.txt": b"mine", "sub": None, "sub/c.csv": b"c"}


def test_a_move_that_fails_half_way_is_undone(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.csv").write_text("old a")
    before = tree(tmp_path)
    real = os.replace
    calls = []

    def failing(src, dst, **kwargs):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(src))
        return real(src, dst, **kwargs)

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(OutputError, match="No space left on device"):
        with output_folder(out) as folder:
            for name in ("a.csv", "b.csv", "c.csv", "d.csv"):
                (folder / name).write_text("new")
    monkeypatch.setattr(os, "replace", real)
    assert len(calls) >= 3
    assert tree(tmp_path) == before


def test_files_in_different_folders_appear_together(tmp_path):
    (tmp_path / "x").mkdir()
    (tmp_path / "y").mkdir()
    with pytest.raises(RuntimeError):
        with staged_outputs() as stage:
            stage.file(tmp_path / "x" / "a.csv").write_text("a")
            raise RuntimeError
    assert tree(tmp_path) == {"x": None, "y": None}
    with staged_outputs() as stage:
        staged = stage.file(tmp_path / "x" / "a.csv")
        staged.write_text("a")
        staged.with_name("a.units.json").write_text("{}")  # a sidecar comes along
        stage.file(tmp_path / "y" / "b.csv").write_text("b")
    assert tree(tmp_path) == {"x": None, "y": None, "x/a.csv": b"a", "x/a.units.json": b"{}",
                              "y/b.csv": b"b"}
