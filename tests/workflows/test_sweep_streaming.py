"""Streaming sweeps: the lazy grid, blocks written as they go, atomic files, refusals up front."""

import numpy as np
import pandas as pd
import pytest
from conftest import time_limit

from rapidmove.analysis.grid import cartesian_grid
from rapidmove.batch.grid import MAX_SWEEP_MOVEMENTS, Grid, Linspace, parse_axis
from rapidmove.cli import main
from rapidmove.errors import OutputError, ParameterError
from rapidmove.io.tables import conform_dtypes, units_path, write_table
from rapidmove.workflows import sweep as sweep_module
from rapidmove.workflows.sweep import sweep, sweep_to_file

VALUES = {"mass": [1.0, 1.5], "pulse_amplitude": Linspace(0.03, 0.2, 5),
          "pulse_duration": [0.05, 0.1], "step_amplitude": Linspace(0.01, 0.04, 3)}


@pytest.mark.parametrize(("start", "stop", "num"),
                         [(0.0, 1.0, 5), (1.0, 0.0, 7), (0.5, 0.5, 1), (0.5, 0.5, 4),
                          (-1e20, 1e20, 1001), (5e-324, 1e-323, 9), (0.045, 0.115, 17)])
def test_linspace_is_numpy_linspace_bit_for_bit(start, stop, num):
    lazy = Linspace(start, stop, num)
    assert np.array_equal(np.asarray(lazy), np.linspace(start, stop, num))
    index = np.array([num - 1, 0, num // 2])
    assert np.array_equal(lazy.take(index), np.linspace(start, stop, num)[index])


def test_grid_blocks_are_the_cartesian_product_in_order():
    axes = {"a": [1.0, 2.0, 3.0], "b": Linspace(10, 20, 4), "c": [5.0, 6.0]}
    whole = cartesian_grid({k: np.asarray(v) for k, v in axes.items()})
    grid = Grid(axes)
    assert grid.size == 24 and grid.describe() == "a 3 x b 4 x c 2"
    for start, stop in [(0, 24), (0, 5), (5, 17), (23, 24), (7, 7)]:
        block = grid.block(start, stop)
        for name in axes:
            assert np.array_equal(block[name], whole[name][start:stop])


def test_huge_grid_is_indexed_without_being_built():
    grid = Grid({"a": Linspace(0, 1, 10**5), "b": Linspace(0, 1, 10**5), "c": [1.0, 2.0]})
    assert grid.size == 2 * 10**10
    block = grid.block(grid.size - 3, grid.size)
    assert block["a"].tolist() == [1.0] * 3 and block["c"].tolist() == [2.0, 1.0, 2.0]


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_streamed_table_equals_the_in_memory_one(tmp_path, suffix):
    whole = sweep(VALUES, jobs=2)
    ref = tmp_path / f"whole{suffix}"
    write_table(whole, ref)
    calls = []
    out = tmp_path / f"streamed{suffix}"
    summary = sweep_to_file(VALUES, out, chunk=7, jobs=2,
                            progress=lambda done, total: calls.append((done, total)))
    assert summary.movements == len(whole) == 60
    assert summary.terminated == int(whole["terminated"].sum())
    if suffix == ".csv":
        assert out.read_bytes() == ref.read_bytes()
        assert units_path(out).read_bytes() == units_path(ref).read_bytes()
    else:
        import pyarrow.parquet as pq

        assert pq.ParquetFile(out).num_row_groups == 9  # 60 rows in blocks of 7
        pd.testing.assert_frame_equal(pd.read_parquet(out), pd.read_parquet(ref))
        # the file has the documented dtypes (rapidmove.model.columns.COLUMNS)
        pd.testing.assert_frame_equal(pd.read_parquet(out), conform_dtypes(whole))
    dones = [d for d, _ in calls]
    assert dones == sorted(dones) and dones[-1] == 60 and {t for _, t in calls} == {60}
    assert dones[0] == 0  # before the kernel loads
    assert len(calls) >= 9
    sidecars = [units_path(p).name for p in (ref, out)] if suffix == ".csv" else []
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([ref.name, out.name, *sidecars])


def test_streamed_family_equals_in_memory(tmp_path):
    values = {"step_amplitude": Linspace(0.01, 0.03, 4), "pulse_ratio": [1.5, 2.0, 3.0],
              "pulse_duration": [0.1]}
    whole = sweep(values, family="target-scaled", engine="batch", jobs=1)
    out = tmp_path / "f.parquet"
    sweep_to_file(values, out, family="target-scaled", chunk=5, jobs=1)
    pd.testing.assert_frame_equal(pd.read_parquet(out), conform_dtypes(whole))
    assert "pulse_ratio" in whole.columns and (whole["family"] == "target-scaled").all()


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_failed_stream_leaves_no_file_and_keeps_the_old_one(tmp_path, monkeypatch, suffix, error):
    real = sweep_module.run_movements
    blocks = []

    def fails_on_the_third_block(*args, **kwargs):
        blocks.append(1)
        if len(blocks) == 3:
            raise error("stopped")
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_movements", fails_on_the_third_block)
    out = tmp_path / f"s{suffix}"
    with pytest.raises(error):
        sweep_to_file(VALUES, out, chunk=7, jobs=1)
    assert list(tmp_path.iterdir()) == []
    out.write_bytes(b"old")
    blocks.clear()
    with pytest.raises(error):
        sweep_to_file(VALUES, out, chunk=7, jobs=1)
    assert [p.name for p in tmp_path.iterdir()] == [out.name] and out.read_bytes() == b"old"


def _cli(capsys, *argv):
    code = main(list(argv))
    err = capsys.readouterr().err.strip()
    return code, err


def test_cli_sweep_streams_to_the_same_table(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_module, "STREAM_CHUNK", 4)
    argv = ["--pulse-amplitude", "0.05:0.15:5", "--step-amplitude", "0.02,0.03", "--quiet"]
    assert main(["sweep", *argv, "--out", str(tmp_path / "s.parquet")]) == 0
    assert "10 movements" in capsys.readouterr().out
    streamed = pd.read_parquet(tmp_path / "s.parquet")
    whole = sweep({"pulse_amplitude": np.linspace(0.05, 0.15, 5), "pulse_duration": [0.1],
                   "step_amplitude": [0.02, 0.03]})
    pd.testing.assert_frame_equal(streamed, conform_dtypes(whole))
    assert pq_row_groups(tmp_path / "s.parquet") == 3


def pq_row_groups(path):
    import pyarrow.parquet as pq

    return pq.ParquetFile(path).num_row_groups


def test_too_many_movements_is_refused_up_front_with_the_size(tmp_path, capsys):
    with time_limit(5):
        code, err = _cli(capsys, "sweep", "--pulse-amplitude", "0.1:0.2:100000000",
                         "--pulse-duration", "0.05:0.1:100", "--out", str(tmp_path / "s.parquet"))
    assert code == 2 and len(err.splitlines()) == 1
    assert "10000000000 combinations" in err and f"at most {MAX_SWEEP_MOVEMENTS}" in err
    assert "(pulse_amplitude 100000000 x pulse_duration 100)" in err  # axes of one value left out
    assert "about 6 hours of work" in err
    assert list(tmp_path.iterdir()) == []


def test_reference_engine_limit(tmp_path, capsys):
    with time_limit(5):
        code, err = _cli(capsys, "sweep", "--engine", "reference", "--pulse-amplitude",
                         "0.1:0.2:100000", "--pulse-duration", "0.05:0.1:1000",
                         "--out", str(tmp_path / "s.csv"))
    assert code == 2 and "100000000 combinations" in err and "reference engine" in err
    assert list(tmp_path.iterdir()) == []


def test_range_is_not_built_before_its_size_is_checked():
    with time_limit(2):
        axis = parse_axis("pulse_amplitude", "0.1:0.2:1000000000")
        assert isinstance(axis, Linspace) and len(axis) == 10**9
        with pytest.raises(ParameterError, match="from 2 to 1000000000"):
            parse_axis("pulse_amplitude", "0.1:0.2:1000000001")
        with pytest.raises(ParameterError, match=r"^--mass: got 0\.0; expected a finite number > 0"):
            parse_axis("mass", "0:1:100000000")
        with pytest.raises(ParameterError, match="num in start:stop:num"):
            parse_axis("mass", "1:2:" + "9" * 5000)


def test_output_larger_than_the_free_space_is_refused(tmp_path, capsys, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9 - 10**6, 10**6))
    code, err = _cli(capsys, "sweep", "--pulse-amplitude", "0.1:0.2:100000", "--out",
                     str(tmp_path / "s.csv"))
    assert code == 2 and len(err.splitlines()) == 1
    # 480 bytes a row of 25 columns estimated (measured: 305)
    assert err.startswith("error: --out: a table of 100000 movements needs about 0.048 GB")
    assert "0.001 GB free" in err
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(OutputError, match="^out: a table of 100000 movements"):
        sweep_to_file({"pulse_amplitude": Linspace(0.1, 0.2, 10**5), "pulse_duration": [0.1],
                       "step_amplitude": [0.02]}, tmp_path / "s.parquet")


def test_bad_axis_values_are_refused_before_any_work(tmp_path):
    with pytest.raises(ParameterError, match="^mass: row 1: got -1.0"):
        sweep_to_file({"mass": [1.0, -1.0], "pulse_amplitude": [0.1], "pulse_duration": [0.1],
                       "step_amplitude": [0.02]}, tmp_path / "s.csv")
    with pytest.raises(ParameterError, match=r"^pulse_amplitude: got 1\.5e\+20; expected"):
        sweep_to_file({"step_amplitude": [1e10, 5e19], "pulse_ratio": [3.0],
                       "pulse_duration": [0.1]}, tmp_path / "s.csv", family="target-scaled")
    assert list(tmp_path.iterdir()) == []


def test_in_memory_sweep_limit_points_to_streaming():
    with pytest.raises(ParameterError, match="sweep_to_file"):
        sweep({"pulse_amplitude": Linspace(0.1, 0.2, 10**4), "pulse_duration": Linspace(0, 1, 10**4),
               "step_amplitude": [0.02]})


def test_tiny_sample_interval_is_refused_with_the_size(tmp_path, capsys):
    with time_limit(10):
        code, err = _cli(capsys, "simulate", "--sample-interval", "1e-12", "--trajectory",
                         str(tmp_path / "t.csv"))
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith("error: --sample-interval: got 1e-12; expected a finite number >=")
    assert "at most 2000000 trajectory samples" in err
    assert "asks for 2.961e+11 samples, 1.32e+04 GiB" in err  # 0.296 s / 1e-12 s, 48 B each
    assert list(tmp_path.iterdir()) == []


def test_the_first_compiled_call_is_the_smallest_then_calls_follow_the_pace(monkeypatch):
    from rapidmove.batch import blocks, run_movements

    monkeypatch.setattr(blocks, "BLOCK_SECONDS", 1e-9)  # any pace: the smallest calls
    calls = []
    grid = Grid({"pulse_amplitude": Linspace(0.05, 0.1, 1300), "step_amplitude": [0.02]})
    run_movements(dict(grid.block(0, grid.size), pulse_duration=0.1), jobs=1,
                  progress=lambda done, total: calls.append(done))
    assert calls == [512, 1024, 1300]
    monkeypatch.setattr(blocks, "BLOCK_SECONDS", 1e9)  # any pace: the largest after the first
    calls.clear()
    grid = Grid({"pulse_amplitude": Linspace(0.05, 0.1, 20000), "step_amplitude": [0.02]})
    run_movements(dict(grid.block(0, grid.size), pulse_duration=0.1), jobs=1,
                  progress=lambda done, total: calls.append(done))
    assert calls == [512, 512 + blocks.BLOCK, 20000]
