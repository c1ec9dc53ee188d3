"""Movement tables on disk: shortest round-trip floats, one dtype per column, units in both formats."""

import json
import math
import re

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from conftest import REPO
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rapidmove
from rapidmove.errors import DataError, OutputError, ParameterError
from rapidmove.io import tables
from rapidmove.io.stream import table_stream
from rapidmove.io.tables import conform_dtypes, read_table, units_path, write_table
from rapidmove.model.columns import COLUMNS, STATUSES, column_units
from rapidmove.model.parameters import PARAMETERS
from rapidmove.recordings.tables import read_movement_table, write_movement_table
from rapidmove.workflows.sweep import sweep

#: Floats whose text is easy to get wrong: subnormals, the extremes, negative zero, NaN, inf.
SPECIAL = [0.2, 0.1 + 0.2, 1 / 3, 5e-324, -5e-324, 2.2250738585072014e-308,
           2.225073858507201e-308, 1e-300, 1e300, 1.7976931348623157e308, -0.0, 0.0,
           math.nan, math.inf, -math.inf, 1e16, 1e22, 1e23, 123456789012345678.0, 1.0]


def _bits(values):
    """The 64 bits of each float, NaNs made one (the CSV keeps NaN, not its payload)."""
    a = np.asarray(values, dtype=np.float64).copy()
    a[np.isnan(a)] = np.nan
    return a.view(np.uint64)


def _both(frame, folder, **kw):
    """``frame`` written to CSV and Parquet and read back: (csv, parquet)."""
    write_table(frame, folder / "t.csv", **kw)
    write_table(frame, folder / "t.parquet", **kw)
    return read_table(folder / "t.csv"), read_table(folder / "t.parquet")


def _expected_dtype(name):
    column = COLUMNS[name]
    if column.dtype == "category":
        return pd.CategoricalDtype(list(column.categories))
    return pd.api.types.pandas_dtype(column.dtype)


def _assert_documented(table):
    for name in table.columns:
        if name in COLUMNS:
            assert table[name].dtype == _expected_dtype(name), name
            if COLUMNS[name].dtype == "category":
                assert list(table[name].cat.categories) == list(COLUMNS[name].categories), name


# --- numbers -------------------------------------------------------------------------------------

def test_csv_floats_are_the_shortest_round_trip_text(tmp_path):
    out = tmp_path / "t.csv"
    write_table(pd.DataFrame({"amplitude": SPECIAL, "segment": range(len(SPECIAL))}), out)
    lines = out.read_text().splitlines()
    assert lines[0] == "amplitude,segment"
    expected = ["" if math.isnan(v) else repr(v) for v in SPECIAL]
    assert [line.split(",")[0] for line in lines[1:]] == expected
    assert expected[:2] == ["0.2", "0.30000000000000004"] and "-0.0" in expected
    back = read_table(out)["amplitude"]
    assert np.array_equal(_bits(back), _bits(SPECIAL))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(bits=st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=200))
def test_any_double_reads_back_bit_for_bit_from_csv_and_parquet(tmp_path, bits):
    values = np.array(bits, dtype=np.uint64).view(np.float64)
    csv, parquet = _both(pd.DataFrame({"peak_velocity": values}), tmp_path)
    assert np.array_equal(_bits(csv["peak_velocity"]), _bits(values))
    assert np.array_equal(_bits(parquet["peak_velocity"]), _bits(values))


# --- dtypes --------------------------------------------------------------------------------------

_ROWS = st.fixed_dictionaries({
    "mass": st.floats(allow_subnormal=True, width=64),
    "pulse_amplitude": st.floats(allow_subnormal=True, width=64),
    "peak_velocity": st.floats(allow_subnormal=True, width=64),
    "reversals": st.one_of(st.none(), st.integers(0, 2**62)),
    "terminated": st.booleans(),
    "status": st.sampled_from(STATUSES),
    "damping_law": st.sampled_from(COLUMNS["damping_law"].categories),
    "family": st.sampled_from(COLUMNS["family"].categories),
    "note": st.sampled_from(["a", "b,c", 'd"e']),  # a column the table does not know
})


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=st.lists(_ROWS, min_size=1, max_size=30))
def test_csv_and_parquet_give_the_same_frame_and_dtypes(tmp_path, rows):
    frame = pd.DataFrame(rows)
    frame["reversals"] = frame["reversals"].astype("Int64")
    csv, parquet = _both(frame, tmp_path)
    pd.testing.assert_frame_equal(csv, parquet, check_exact=True)
    pd.testing.assert_frame_equal(csv, conform_dtypes(frame), check_exact=True)
    _assert_documented(csv)
    for name in ("mass", "pulse_amplitude", "peak_velocity"):
        assert np.array_equal(_bits(csv[name]), _bits(frame[name]))
    assert csv.attrs["units"] == parquet.attrs["units"] == {
        "mass": "kg", "pulse_amplitude": "m", "peak_velocity": "m/s", "reversals": "1"}


def test_large_counts_beside_missing_ones_stay_exact(tmp_path):
    frame = pd.DataFrame({"reversals": pd.array([2**62 + 1, None, 2**53 + 1], dtype="Int64"),
                          "segment": [2**63 - 1, 0, -(2**63)]})
    csv, parquet = _both(frame, tmp_path)
    pd.testing.assert_frame_equal(csv, frame, check_exact=True)
    pd.testing.assert_frame_equal(parquet, frame, check_exact=True)


@pytest.fixture(scope="module")
def simulated():
    """A sweep of every status (no damping: not settled; zero commands: never started), and
    one of another model, which has the damping_law and command columns."""
    paper = sweep({"pulse_amplitude": [0.0, 0.1, 0.25], "pulse_duration": [0.1],
                   "step_amplitude": [0.0, 0.02], "damping": [0.0, 4.0]},
                  engine="reference", jobs=1, horizon=0.5)
    other = sweep({"pulse_amplitude": [0.1], "pulse_duration": [0.1], "step_amplitude": [0.02]},
                  damping_law="hill", engine="reference", jobs=1)
    return paper, other


def test_the_engines_columns_are_all_documented(simulated):
    paper, other = simulated
    assert set(paper.columns) | set(other.columns) <= set(COLUMNS)
    assert {"terminated", "below_threshold", "not_settled"} <= set(paper["status"])
    assert paper["reversals"].isna().any() and not paper["reversals"].isna().all()


@pytest.mark.parametrize("which", [0, 1])
def test_a_simulated_table_round_trips_exactly(tmp_path, simulated, which):
    table = simulated[which]
    csv, parquet = _both(table, tmp_path)
    pd.testing.assert_frame_equal(csv, parquet, check_exact=True)
    pd.testing.assert_frame_equal(csv, conform_dtypes(table), check_exact=True)
    _assert_documented(csv)
    assert csv["mass"].dtype == np.float64 and csv["reversals"].dtype == "Int64"
    assert ("damping_law" in csv) == (which == 1) and csv.attrs["units"].get("damping") in (
        None if which else "N (s/m)^p",)
    assert csv.attrs["units"] == parquet.attrs["units"] == column_units(table.columns)
    assert csv.attrs["units"]["mass"] == "kg" and "status" not in csv.attrs["units"]


def test_conforming_never_changes_the_callers_frame():
    frame = pd.DataFrame({"mass": [1, 2], "status": ["gap", "terminated"]})
    out = conform_dtypes(frame)
    assert frame["mass"].dtype == np.int64 and frame["status"].dtype != out["status"].dtype
    assert out["mass"].tolist() == [1.0, 2.0] and out["status"].tolist() == ["gap", "terminated"]
    assert conform_dtypes(out) is out  # nothing to change: the frame itself


def test_an_old_csv_of_17_digits_without_units_reads_as_documented(tmp_path, simulated):
    table = simulated[0]
    old = tmp_path / "old.csv"
    table.to_csv(old, index=False, float_format="%.17g")  # the former writer: "1" for mass 1.0
    assert pd.read_csv(old)["mass"].dtype == np.int64
    back = read_table(old)
    pd.testing.assert_frame_equal(back, conform_dtypes(table), check_exact=True)
    assert back.attrs["units"] == column_units(table.columns)  # simulated: SI
    measured = tmp_path / "measured.csv"
    pd.DataFrame({"amplitude": [1.0], "peak_velocity": [2.0]}).to_csv(measured, index=False)
    assert read_table(measured).attrs["units"] == {}  # neither stored nor simulated: unknown


def test_an_old_parquet_with_a_sidecar_keeps_its_units(tmp_path):
    old = tmp_path / "m.parquet"
    pd.DataFrame({"amplitude": [1.0]}).to_parquet(old, index=False)
    units_path(old).write_text('{"amplitude": "deg"}')
    assert read_table(old).attrs["units"] == {"amplitude": "deg"}


# --- units ---------------------------------------------------------------------------------------

def test_plain_pandas_and_pyarrow_see_the_units_of_a_parquet_table(tmp_path, simulated):
    out = tmp_path / "s.parquet"
    write_table(simulated[0], out)
    units = column_units(simulated[0].columns)
    assert pd.read_parquet(out).attrs == {"units": units}
    schema = pq.read_schema(out)
    assert json.loads(schema.metadata[b"PANDAS_ATTRS"]) == {"units": units}
    assert schema.field("pulse_duration").metadata == {b"unit": b"s"}
    assert schema.field("status").metadata is None
    assert not units_path(out).exists()  # Parquet: no sidecar


def test_a_csv_has_its_units_sidecar(tmp_path, simulated):
    out = tmp_path / "s.csv"
    write_table(simulated[0], out)
    assert json.loads(units_path(out).read_text()) == column_units(simulated[0].columns)
    assert units_path(out).name == "s.units.json"


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_measured_tables_own_units_are_kept(tmp_path, suffix):
    table = pd.DataFrame({"onset_time": [0.5], "amplitude": [10.0], "peak_velocity": [300.0],
                          "reversals": [0], "terminated": [True], "status": ["terminated"]})
    table.attrs["units"] = {"onset_time": "s", "amplitude": "deg", "peak_velocity": "deg/s",
                            "reversals": "1", "gone": "m"}  # a unit of no column is dropped
    out = tmp_path / f"m{suffix}"
    write_movement_table(table, out)
    back = read_movement_table(out)
    assert back.attrs["units"] == {"onset_time": "s", "amplitude": "deg",
                                   "peak_velocity": "deg/s", "reversals": "1"}
    assert back.attrs["source"] == out.name
    assert "units" in table.attrs and len(table.attrs["units"]) == 5  # the caller's untouched


def test_a_maps_cell_table_has_the_unit_of_every_quantity(tmp_path, monkeypatch):
    from rapidmove.plots import save
    from rapidmove.workflows.mapping import map_to_folder

    monkeypatch.setattr(save, "save_figure", lambda *args, **kwargs: None)  # the table alone
    map_to_folder(tmp_path / "map", [0.1], [0.0, 0.02], np.linspace(0.02, 0.16, 8), jobs=1)
    cells = read_table(tmp_path / "map" / "map.csv")
    numeric = [c for c in cells.columns if cells[c].dtype.kind in "fi"]
    assert set(cells.attrs["units"]) == set(numeric) and len(numeric) >= 10
    assert cells.attrs["units"]["linear_slope"] == "1/s" and cells.attrs["units"]["log_slope"] == "s"


def test_explicit_units_win_and_bad_ones_are_refused(tmp_path):
    frame = pd.DataFrame({"amplitude": [1.0]})
    frame.attrs["units"] = {"amplitude": "m"}
    write_table(frame, tmp_path / "a.csv", units={"amplitude": "mm"})
    assert read_table(tmp_path / "a.csv").attrs["units"] == {"amplitude": "mm"}
    with pytest.raises(ParameterError, match="^units: expected the units as an object"):
        write_table(frame, tmp_path / "b.csv", units={"amplitude": 1})
    assert not (tmp_path / "b.csv").exists()
    (tmp_path / "c.csv").write_text("amplitude\n1\n")
    units_path(tmp_path / "c.csv").write_text("[1]")
    with pytest.raises(DataError, match=r"c\.units\.json: expected a JSON object"):
        read_table(tmp_path / "c.csv")


def test_every_simulated_column_has_its_si_unit():
    for name, spec in PARAMETERS.items():
        assert COLUMNS[name].unit == spec.unit and COLUMNS[name].dtype == "float64"
    assert column_units(["amplitude", "peak_velocity", "duration", "termination_time"]) == {
        "amplitude": "m", "peak_velocity": "m/s", "duration": "s", "termination_time": "s"}
    for column in COLUMNS.values():
        assert column.dtype in ("float64", "Int64", "int64", "bool", "category")
        assert (column.dtype == "category") == bool(column.categories)
        assert column.unit is None or column.dtype in ("float64", "Int64", "int64")


def test_the_category_lists_follow_their_sources():
    from rapidmove.analysis.families import FAMILIES
    from rapidmove.laws import LAWS
    from rapidmove.model.commands import SHAPES
    from rapidmove.solver.result import Status

    # status codes index the categories: the simulator's four come first, in code order
    assert STATUSES[:4] == tuple(Status.from_code(c).value for c in range(4))
    assert COLUMNS["family"].categories == tuple(FAMILIES)
    assert COLUMNS["damping_law"].categories == tuple(LAWS)
    assert COLUMNS["command"].categories == tuple(SHAPES)


def test_the_guide_documents_every_column_with_its_dtype_and_unit():
    page = REPO / "docs" / "guide" / "tables.md"
    rows = re.findall(r"^\| `(\w+)` \| (\w+) \| ([^|]+?) \|", page.read_text(), re.MULTILINE)
    documented = {name: (dtype, None if unit == "-" else unit) for name, dtype, unit in rows}
    assert documented == {name: (c.dtype, c.unit) for name, c in COLUMNS.items()}
    assert list(documented) == list(COLUMNS)


# --- bad values ----------------------------------------------------------------------------------

@pytest.mark.parametrize(("column", "cell", "expected"), [
    ("status", "finished", "one of terminated, below_threshold"),
    ("amplitude", "abc", "a number"),
    ("reversals", "1.5", "a whole number"),
    ("terminated", "maybe", "True or False"),
    ("segment", "", "a whole number \\(never missing\\)"),
])
def test_a_bad_cell_names_the_column_the_value_and_the_line(tmp_path, column, cell, expected):
    good = {"status": "terminated", "amplitude": "0.1", "reversals": "0", "terminated": "True",
            "segment": "0"}
    path = tmp_path / "bad.csv"
    rows = [dict(good), dict(good, **{column: cell}), dict(good)]
    path.write_text(",".join(good) + "\n" + "".join(",".join(r.values()) + "\n" for r in rows))
    got = "has no value" if cell == "" else (
        f"has the value {float(cell) if column == 'reversals' else cell!r}")
    with pytest.raises(DataError, match=f"bad.csv: column '{column}' {got} at line 3; "
                                        f"expected {expected}"):
        read_table(path)


def test_a_frame_that_does_not_fit_is_refused_and_writes_nothing(tmp_path):
    with pytest.raises(DataError, match="^frame: column 'status' has the value 'done' at row 1"):
        write_table(pd.DataFrame({"status": ["terminated", "done"]}), tmp_path / "t.csv")
    assert list(tmp_path.iterdir()) == []


def test_the_reader_is_public():
    assert rapidmove.read_table is tables.read_table and "read_table" in rapidmove.__all__


# --- streaming -----------------------------------------------------------------------------------

def _blocks():
    """Blocks whose first has nothing but NA reversals and one status, later ones others."""
    first = pd.DataFrame({"pulse_amplitude": [0.0, 0.0], "reversals": pd.array([None, None], "Int64"),
                          "terminated": [False, False], "status": ["below_threshold"] * 2})
    second = pd.DataFrame({"pulse_amplitude": [0.1, 1e-300], "reversals": pd.array([0, 3], "Int64"),
                           "terminated": [True, True], "status": ["terminated"] * 2})
    third = pd.DataFrame({"pulse_amplitude": [-0.0], "reversals": pd.array([None], "Int64"),
                          "terminated": [False], "status": pd.Categorical(["step_limit"])})
    return [first, second, third]


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_stream_is_write_table_of_the_concatenation(tmp_path, suffix):
    blocks = _blocks()
    streamed, whole = tmp_path / f"s{suffix}", tmp_path / f"w{suffix}"
    with table_stream(streamed) as write:
        for block in blocks:
            write(block)
    write_table(pd.concat([conform_dtypes(b) for b in blocks], ignore_index=True), whole)
    a, b = read_table(streamed), read_table(whole)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    _assert_documented(a)
    assert a.attrs["units"] == {"pulse_amplitude": "m", "reversals": "1"}
    assert np.signbit(a["pulse_amplitude"].iloc[-1])
    if suffix == ".csv":
        assert streamed.read_bytes() == whole.read_bytes()
        assert units_path(streamed).read_bytes() == units_path(whole).read_bytes()
    else:
        assert pq.ParquetFile(streamed).num_row_groups == 3
        assert pq.read_schema(streamed) == pq.read_schema(whole)
        pd.testing.assert_frame_equal(pd.read_parquet(streamed), pd.read_parquet(whole))
        assert pd.read_parquet(streamed).attrs == {"units": a.attrs["units"]}


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_block_of_other_columns_fails_the_stream_and_leaves_nothing(tmp_path, suffix):
    first, second, _ = _blocks()
    with pytest.raises(ValueError, match="differ from the first block's"), \
            table_stream(tmp_path / f"s{suffix}") as write:
        write(first)
        write(second.drop(columns="status"))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_stream_of_no_block_writes_nothing(tmp_path, suffix):
    with pytest.raises(OutputError, match="no rows were written"), \
            table_stream(tmp_path / f"s{suffix}"):
        pass
    assert list(tmp_path.iterdir()) == []
