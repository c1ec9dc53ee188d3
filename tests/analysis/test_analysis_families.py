"""Command families against hand-written commands, and sweeps that use them."""

import numpy as np
import pytest
from conftest import TOLERANCE

import rapidmove as rm
from rapidmove.analysis.families import COMMANDED, FAMILIES, family_commands, get_family
from rapidmove.errors import ParameterError
from rapidmove.workflows.sweep import sweep


def test_pulse_amplitude_family_is_figs_4_and_5():
    c = family_commands("pulse-amplitude", [0.05, 0.08], pulse_duration=0.1, step_amplitude=0.02)
    assert {k: v.tolist() for k, v in c.items()} == {
        "pulse_amplitude": [0.05, 0.08], "pulse_duration": [0.1, 0.1], "step_amplitude": [0.02, 0.02]}


def test_pulse_duration_family():
    c = family_commands("pulse-duration", [0.03, 0.13], pulse_amplitude=0.1, step_amplitude=0.02)
    hand = [rm.PulseStep(0.1, 0.03, 0.02), rm.PulseStep(0.1, 0.13, 0.02)]
    for i, cmd in enumerate(hand):
        assert (c["pulse_amplitude"][i], c["pulse_duration"][i], c["step_amplitude"][i]) == (
            cmd.pulse_amplitude, cmd.pulse_duration, cmd.step_amplitude)


def test_target_scaled_family_scales_the_pulse_with_the_target():
    xs = np.array([0.005, 0.05, -0.1])
    c = family_commands("target-scaled", xs, pulse_duration=0.1, pulse_ratio=2.5)
    assert c["pulse_amplitude"].tolist() == [2.5 * 0.005, 2.5 * 0.05, 2.5 * -0.1]
    assert c["step_amplitude"].tolist() == xs.tolist()
    assert c["pulse_duration"].tolist() == [0.1] * 3


def test_families_name_their_strategies():
    assert set(FAMILIES) == {"pulse-amplitude", "pulse-duration", "target-scaled",
                             "landing-pulse-amplitude", "landing-pulse-duration"}
    assert COMMANDED == ("pulse-amplitude", "pulse-duration", "target-scaled")
    assert "speed-sensitive" in get_family("pulse-amplitude").label
    assert "speed-insensitive" in get_family("pulse-duration").label
    # the landing families: the same strategies, the other pulse parameter solved on target
    for name, solved, fixed in (("landing-pulse-amplitude", "pulse_amplitude", "pulse_duration"),
                                ("landing-pulse-duration", "pulse_duration", "pulse_amplitude")):
        fam = get_family(name)
        assert fam.landing and fam.solved == solved and fam.fixed == (fixed,)
        assert fam.varied == "step_amplitude" and "on target" in fam.label
    with pytest.raises(ParameterError, match="family: got 'landing-pulse-amplitude', whose "
                       "pulse_amplitude is solved per plant"):
        family_commands("landing-pulse-amplitude", [0.02], pulse_duration=0.1)


def test_landing_sweep_lands_every_combination():
    """sweep with a landing family: d x X_s x b, each combination's X_p solved; every movement
    ends on its X_s (1e-9 against the simulator) and repeats the simulator's metrics (the
    batch engine against simulate: the suite's peak-velocity tolerance)."""
    table = sweep({"step_amplitude": [0.01, -0.04], "pulse_duration": [0.08, 0.12],
                   "damping": [4.0, 6.0]}, family="landing-pulse-amplitude", jobs=1)
    assert len(table) == 8 and (table["family"] == "landing-pulse-amplitude").all()
    np.testing.assert_allclose(table["amplitude"], table["step_amplitude"], rtol=1e-9)
    for row in table.itertuples():
        mv = rm.simulate(rm.PulseStep(row.pulse_amplitude, row.pulse_duration,
                                      row.step_amplitude), rm.Plant(damping=row.damping))
        assert mv.reversals == 0
        assert mv.peak_velocity == pytest.approx(row.peak_velocity, rel=TOLERANCE["peak_velocity"])
    with pytest.raises(ParameterError, match="pulse_amplitude: given with the "
                       "landing-pulse-amplitude family"):
        sweep({"step_amplitude": [0.01], "pulse_duration": [0.1], "pulse_amplitude": [0.1]},
              family="landing-pulse-amplitude", jobs=1)
    with pytest.raises(ParameterError, match="pulse_duration: missing; the "
                       "landing-pulse-amplitude family needs it"):
        sweep({"step_amplitude": [0.01]}, family="landing-pulse-amplitude", jobs=1)


@pytest.mark.parametrize("kwargs, word", [
    ({"pulse_duration": 0.1}, "step_amplitude: missing"),
    ({"pulse_duration": 0.1, "step_amplitude": 0.02, "pulse_ratio": 2}, "does not take"),
])
def test_family_bad_arguments(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        family_commands("pulse-amplitude", [0.1], **kwargs)


def test_unknown_family():
    with pytest.raises(ParameterError, match="family: got 'ramp'; expected one of"):
        get_family("ramp")


def test_target_scaled_sweep_rows_are_the_hand_written_movements():
    table = sweep({"step_amplitude": [0.01, 0.04], "pulse_ratio": [1.5, 3.0], "pulse_duration": [0.1],
                   "damping": [4.0, 6.0]}, family="target-scaled", engine="reference", jobs=1)
    assert len(table) == 8 and (table["family"] == "target-scaled").all()
    for row in table.itertuples():
        mv = rm.simulate(rm.PulseStep(row.pulse_ratio * row.step_amplitude, 0.1, row.step_amplitude),
                         rm.Plant(damping=row.damping))
        assert row.pulse_amplitude == pytest.approx(row.pulse_ratio * row.step_amplitude, rel=1e-15)
        assert row.peak_velocity == pytest.approx(mv.peak_velocity, rel=1e-13, nan_ok=True)
        assert row.status == mv.status.value


def test_sweep_refuses_pulse_amplitude_with_target_scaled():
    with pytest.raises(ParameterError, match="pulse_amplitude: given with the target-scaled"):
        sweep({"pulse_amplitude": [0.1], "step_amplitude": [0.02], "pulse_ratio": [2],
               "pulse_duration": [0.1]}, family="target-scaled")


def test_fit_by_family_fits_each_instance(tmp_path, capsys):
    import json

    from rapidmove.analysis.fits import fit_main_sequence
    from rapidmove.cli import main
    from rapidmove.io.tables import write_table

    table = sweep({"step_amplitude": np.linspace(0.005, 0.06, 8), "pulse_ratio": [1.5, 2.5],
                   "pulse_duration": [0.1]}, family="target-scaled", engine="reference", jobs=1)
    path = tmp_path / "ts.csv"
    write_table(table.drop(columns=["pulse_ratio", "family"]), path)  # the ratio is derived again
    assert main(["fit", str(path), "--family", "target-scaled", "--format", "json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["by"] == ["pulse_ratio"] and len(result["groups"]) == 2
    for row in result["slopes"]:
        ratio = row["pulse_ratio"]
        sub = table[np.isclose(table["pulse_ratio"], ratio)]
        ref = fit_main_sequence(sub)
        assert row["peak_velocity_slope"] == pytest.approx(ref["linear"]["slope"], rel=1e-9)
        assert row["duration_log_slope"] == pytest.approx(ref["logarithmic"]["slope"], rel=1e-9)
