"""Jobs over their size limits are refused at once, from the counts alone: one line naming the
size of each axis, exit status 2, nothing built, simulated or written.

Every test makes the work fail loudly if it starts: the engine, the map's grid, the Shapley
sampling and the output stream all raise AssertionError, which the command line does not turn
into exit status 2; for the sweep and the sensitivity analysis so does building a range's values
(``Linspace.take``). (``rapidmove map`` builds each axis it is given, at most
``MAX_RANGE_POINTS`` values, before the map's size is checked.)
"""

import pytest

from rapidmove.cli import main


class Started(AssertionError):
    """Work started that the limit should have stopped."""


def _fail(what):
    def fail(*args, **kwargs):
        raise Started(f"{what} was called before the limit was checked")

    return fail


@pytest.fixture
def no_work(monkeypatch):
    """Every way a sweep, map or sensitivity run starts its work raises Started."""
    import rapidmove.analysis.cells as cells
    import rapidmove.analysis.mapping as mapping
    import rapidmove.analysis.sensitivity as sensitivity
    import rapidmove.io.stream as stream
    import rapidmove.workflows.sweep as sweep

    monkeypatch.setattr(sweep, "run_movements", _fail("the engine"))
    monkeypatch.setattr(cells, "run_movements", _fail("the engine"))
    monkeypatch.setattr(stream, "table_stream", _fail("the table stream"))
    monkeypatch.setattr(mapping, "cartesian_grid", _fail("the map's grid"))
    monkeypatch.setattr(sensitivity, "shapley_effects", _fail("the Shapley sampling"))


@pytest.fixture
def no_range_built(monkeypatch):
    """Building the values of a range start:stop:num raises Started."""
    from rapidmove.batch.grid import Linspace

    monkeypatch.setattr(Linspace, "take", _fail("Linspace.take (the range built)"))


def _refused(capsys, tmp_path, argv):
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == []
    return err


@pytest.mark.parametrize("argv, expected", [
    # 10^8 movements: over the reference engine's 10^7
    (["--engine", "reference", "--pulse-amplitude=0.1:0.2:100000001"],
     "sweep grid: got 100000001 combinations (pulse_amplitude 100000001); expected at most "
     "10000000 movements"),
    # 10^10 movements: over the batch engine's 10^9, each range within it
    (["--pulse-amplitude=0.1:0.2:100000", "--pulse-duration=0.05:0.2:100000"],
     "sweep grid: got 10000000000 combinations (pulse_amplitude 100000 x pulse_duration "
     "100000); expected at most 1000000000 movements"),
    # one range of more points than a sweep may have movements
    (["--pulse-amplitude=0.1:0.2:1000000001"],
     "--pulse-amplitude: got '0.1:0.2:1000000001'; num in start:stop:num must be a whole number "
     "from 2 to 1000000000"),
    # a range whose count has more digits than Python converts to an int
    (["--pulse-amplitude=0.1:0.2:" + "9" * 5000], "--pulse-amplitude: got '0.1:0.2:"),
])
@pytest.mark.parametrize("suffix", [".csv", ".parquet", "/"])
def test_a_sweep_over_its_limits_is_refused_before_any_work(argv, expected, suffix, no_work,
                                                            no_range_built, capsys, tmp_path):
    out = str(tmp_path / "s") + suffix
    err = _refused(capsys, tmp_path, ["sweep", *argv, "--step-amplitude", "0.02", "--out", out,
                                      "--quiet"])
    assert err.startswith(f"error: {expected}"), err


def test_a_sweep_in_memory_is_refused_over_its_limit(no_work, no_range_built):
    from rapidmove.batch.grid import Linspace
    from rapidmove.errors import ParameterError
    from rapidmove.workflows.sweep import MAX_TABLE_MOVEMENTS, sweep

    values = {"pulse_amplitude": Linspace(0.05, 0.1, MAX_TABLE_MOVEMENTS + 1),
              "pulse_duration": [0.1], "step_amplitude": [0.02]}
    with pytest.raises(ParameterError, match=f"^sweep grid: got {MAX_TABLE_MOVEMENTS + 1} "
                                             f"combinations .* at most {MAX_TABLE_MOVEMENTS} "
                                             "movements in memory"):
        sweep(values)


@pytest.mark.parametrize("argv, expected", [
    (["--pulse-duration", "0.02:0.4:1000", "--step-amplitude", "0:0.1:1000",
      "--pulse-amplitude", "0.005:0.3:1000"],
     "map grid: got 1000000000 movements (pulse_duration 1000 x step_amplitude 1000 x "
     "pulse_amplitude 1000); expected at most 10000000 (they are held in memory)"),
    # the default cells (20 x 21) with 10^7 swept values: each axis within its limit
    (["--pulse-amplitude", "0.005:0.3:10000000"],
     "map grid: got 4200000000 movements (pulse_duration 20 x step_amplitude 21 x "
     "pulse_amplitude 10000000)"),
    (["--family", "target-scaled", "--pulse-ratio", "1:4:100000", "--step-amplitude",
      "0.005:0.1:1000"],
     "map grid: got 2000000000 movements (pulse_duration 20 x pulse_ratio 100000 x "
     "step_amplitude 1000)"),
    (["--dimensionless", "--xp-over-dstar", "0.1:10:10000000"],
     "dimensionless map: got 4650000000 movements (d_omega 15 x xs_over_dstar 31 x "
     "xp_over_dstar 10000000)"),
])
def test_a_map_over_its_limit_is_refused_before_any_work(argv, expected, no_work, monkeypatch,
                                                         capsys, tmp_path):
    import rapidmove.analysis.mapping as mapping

    monkeypatch.setattr(mapping, "dimensionless_map", _fail("the dimensionless map"))
    err = _refused(capsys, tmp_path, ["map", *argv, "--out", str(tmp_path / "m"), "--quiet"])
    assert err.startswith(f"error: {expected}"), err


@pytest.mark.parametrize("argv, expected", [
    (["--n", str(2**30)],
     "sensitivity analysis: got 418759311360 movements (samples 13958643712 x pulse_amplitude "
     "30); expected at most 10000000 (they are held in memory); n (1 + (D - 1) (inner - 1)) = "
     "13958643712 samples in the first batch: lower n, or give fewer pulse amplitudes"),
    (["--n", "2", "--pulse-amplitude", "0.01:0.2:1000000"],
     "sensitivity analysis: got 26000000 movements (samples 26 x pulse_amplitude 1000000)"),
    # fixing parameters drops them from D: 256 x (1 + 1 x 2) samples
    (["--n", "256", "--mass", "1", "--damping", "4", "--stiffness", "60", "--exponent", "0.2",
      "--threshold", "0.005", "--pulse-amplitude", "0.01:0.2:100000"],
     "sensitivity analysis: got 76800000 movements (samples 768 x pulse_amplitude 100000)"),
])
def test_a_sensitivity_run_over_its_limit_is_refused_before_any_work(argv, expected, no_work,
                                                                     no_range_built, capsys,
                                                                     tmp_path):
    err = _refused(capsys, tmp_path, ["sensitivity", *argv, "--out", str(tmp_path / "s"),
                                      "--quiet"])
    assert err.startswith(f"error: {expected}"), err


def test_the_library_refuses_cells_by_values_over_the_limit(monkeypatch):
    import rapidmove.analysis.cells as cells
    import rapidmove.analysis.grid as grid
    from rapidmove.errors import ParameterError

    monkeypatch.setattr(cells, "run_movements", _fail("the engine"))
    monkeypatch.setattr(cells.np, "repeat", _fail("numpy.repeat (the movements built)"))
    monkeypatch.setattr(grid, "MAX_GRID_POINTS", 11)
    with pytest.raises(ParameterError, match=r"^cells x values: got 12 movements \(cells 3 x "
                                             r"pulse_amplitude 4\); expected at most 11"):
        cells.simulate_cells("pulse-amplitude", {"pulse_duration": [0.1, 0.2, 0.3],
                                                 "step_amplitude": 0.02}, [0.1, 0.2, 0.3, 0.4])


def test_within_the_limit_the_map_runs(monkeypatch, capsys, tmp_path):
    """The limit is not off by one: a map of exactly MAX_GRID_POINTS movements gets past it."""
    import rapidmove.analysis.grid as grid
    import rapidmove.analysis.mapping as mapping

    reached = []

    def stop(axes):
        reached.append(axes)
        raise Started("past the limit")

    monkeypatch.setattr(grid, "MAX_GRID_POINTS", 2 * 1 * 8)
    monkeypatch.setattr(mapping, "cartesian_grid", stop)
    with pytest.raises(Started, match="past the limit"):
        main(["map", "--pulse-duration", "0.1,0.2", "--step-amplitude", "0.02",
              "--pulse-amplitude", "0.02:0.12:8", "--out", str(tmp_path / "m"), "--quiet"])
    assert [len(a) for a in reached[0].values()] == [2, 1]
    monkeypatch.setattr(grid, "MAX_GRID_POINTS", 2 * 1 * 8 - 1)
    assert main(["map", "--pulse-duration", "0.1,0.2", "--step-amplitude", "0.02",
                 "--pulse-amplitude", "0.02:0.12:8", "--out", str(tmp_path / "m"), "--quiet"]) == 2
    assert "map grid: got 16 movements" in capsys.readouterr().err
