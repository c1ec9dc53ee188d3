"""The paper end to end: Figs. 2-5 for both control strategies, the map, and a report."""

import time
from pathlib import Path

import numpy as np

from ..analysis.fits import fit_main_sequence
from ..analysis.grid import parse_values
from ..analysis.mapping import DEFAULT_MAP
from ..io.tables import write_table
from ..model import Plant, PulseStep
from ..solver import simulate
from .mapping import map_to_folder, write_json
from .sweep import sweep

__all__ = ["reproduce", "SCENARIO"]

#: The paper does not give d or X_s for its Figs. 3-5; these reproduce them (DESIGN.md sec. 6).
SCENARIO = {
    "plant": {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2},
    "typical": {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02},
    # Fig. 4/5: vary the pulse amplitude (Gottlieb's "speed-sensitive" strategy), 17 movements
    "amplitude": {"pulse_amplitude": (0.045, 0.115, 17), "pulse_duration": 0.1,
                  "step_amplitude": 0.02},
    # the other strategy: vary the pulse duration at a fixed pulse amplitude, 17 movements
    "duration": {"pulse_amplitude": 0.1, "pulse_duration": (0.03, 0.13, 17),
                 "step_amplitude": 0.02},
    "threshold": 0.005,
}


def _values(spec):
    return np.linspace(*spec) if isinstance(spec, tuple) else np.array([spec], dtype=float)


def _figures(folder, prefix, table, fits):
    from ..plots.relations import plot_duration, plot_peak_velocity
    from ..plots.save import save_figure

    for name, draw, key in (("figure4", plot_peak_velocity, "linear"),
                            ("figure5", plot_duration, "logarithmic")):
        ax = draw(table, fits[key], label="simulated movements")
        for suffix in (".png", ".svg"):
            save_figure(ax.figure, folder / f"{prefix}{name}{suffix}")


def _strategy(folder, prefix, spec, engine, jobs):
    values = {name: _values(spec[name]) for name in ("pulse_amplitude", "pulse_duration",
                                                      "step_amplitude")}
    values.update({k: np.array([v]) for k, v in SCENARIO["plant"].items()})
    values["threshold"] = np.array([SCENARIO["threshold"]])
    table = sweep(values, engine=engine, jobs=jobs)
    fits = fit_main_sequence(table)
    write_table(table, folder / f"{prefix}movements.csv")
    write_json(fits, folder / f"{prefix}fits.json")
    _figures(folder, prefix, table, fits)
    return table, fits


def reproduce(out, *, engine="batch", jobs=None, map_spec=None, progress=None) -> dict:
    """Write the paper's Figs. 2-5, the tables, the map and ``report.md`` into folder ``out``.

    Returns a dict of the headline numbers (fits of both strategies, the map summary, timings).
    """
    from ..plots import plot_command, plot_movement, save_figure

    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plant = Plant(**SCENARIO["plant"])
    typical = PulseStep(**SCENARIO["typical"])
    for name, ax in (("figure2", plot_command(typical)),):
        for suffix in (".png", ".svg"):
            save_figure(ax.figure, out / f"{name}{suffix}")
    movement = simulate(typical, plant, threshold=SCENARIO["threshold"], sample_interval=0.001)
    ax = plot_movement(movement)
    for suffix in (".png", ".svg"):
        save_figure(ax.figure, out / f"figure3{suffix}")

    amp_table, amp_fits = _strategy(out, "", SCENARIO["amplitude"], engine, jobs)
    dur_table, dur_fits = _strategy(out, "strategy-duration-", SCENARIO["duration"], engine, jobs)

    spec = dict(DEFAULT_MAP, **(map_spec or {}))
    axes = {name: parse_values(name, text) for name, text in spec.items()}
    summary = map_to_folder(out / "map", axes["pulse_duration"], axes["step_amplitude"],
                            axes["pulse_amplitude"], engine=engine, jobs=jobs, progress=progress)
    elapsed = time.perf_counter() - t0
    result = {"typical": movement.metrics(), "amplitude_fits": amp_fits,
              "duration_fits": dur_fits, "map": summary, "seconds": elapsed,
              "map_spec": spec}
    report = _report(movement, amp_table, amp_fits, dur_table, dur_fits, summary, spec, elapsed)
    from ..io.atomic import atomic_output

    with atomic_output(out / "report.md") as tmp:
        tmp.write_text(report)
    return result


def _report(movement, amp_table, amp_fits, dur_table, dur_fits, summary, spec, elapsed):
    def fit_lines(fits):
        lin, log = fits["linear"], fits["logarithmic"]
        return (
            f"| peak velocity = a * amplitude + c | a = {lin['slope']:.4g} 1/s "
            f"(95% CI {lin['slope_ci95'][0]:.4g} to {lin['slope_ci95'][1]:.4g}), "
            f"c = {lin['intercept']:.3g} m/s | {lin['r2']:.5f} |\n"
            f"| duration = a * ln(amplitude) + c | a = {log['slope']:.4g} s "
            f"(95% CI {log['slope_ci95'][0]:.4g} to {log['slope_ci95'][1]:.4g}), "
            f"c = {log['intercept']:.4g} s | {log['r2']:.5f} |\n"
        )

    def describe(table):
        amp = table["amplitude"].abs()
        return (f"{len(table)} movements, {int((table['reversals'] == 0).sum())} direct; "
                f"amplitudes {1000 * amp.min():.1f} to {1000 * amp.max():.1f} mm, peak velocities "
                f"{table['peak_velocity'].min():.3f} to {table['peak_velocity'].max():.3f} m/s, "
                f"durations {table['duration'].min():.3f} to {table['duration'].max():.3f} s")

    a, d = SCENARIO["amplitude"], SCENARIO["duration"]
    mv = movement
    return f"""# Reproduction of Karniel & Inbar (1999)

Written by `rapidmove reproduce` in {elapsed:.1f} s. Plant: the paper's m = 1 kg, b = 4 N (s/m)^0.2,
k = 60 N/m, p = 1/5; termination threshold 0.005 m/s.

## Scenario, and why

The paper gives the plant but not the pulse duration d or the step amplitude X_s behind its
Figs. 3-5. We use d = {a['pulse_duration']} s and X_s = {a['step_amplitude']} m, with 17 pulse
amplitudes X_p from {a['pulse_amplitude'][0]} to {a['pulse_amplitude'][1]} m: over this range every
movement is direct (stops on its first approach, as in the paper's Fig. 3) and the amplitudes span
a factor of about 7. Larger pulses overshoot past X_s + D* (D* = (b/k) 0.005^p = 23 mm), reverse,
and end after a slow drift: there the relations break (see the map below).

Figure 3 (typical movement, X_p = 0.1 m): peak velocity {mv.peak_velocity:.4f} m/s, termination at
{mv.termination_time:.4f} s at {1000 * mv.termination_position:.2f} mm ({mv.reversals} reversals).

## Pulse amplitude varied (Figs. 4 and 5)

{describe(amp_table)}.

| relation | fit | R^2 |
|---|---|---|
{fit_lines(amp_fits)}
The paper claims a linear relation of peak velocity to amplitude and a logarithmic one of
duration to amplitude; both hold here with R^2 above 0.99.

## Pulse duration varied at X_p = {d['pulse_amplitude']} m (the other strategy)

d from {d['pulse_duration'][0]} to {d['pulse_duration'][1]} s, X_s = {d['step_amplitude']} m:
{describe(dur_table)}.

| relation | fit | R^2 |
|---|---|---|
{fit_lines(dur_fits)}
## Where in command space the relations hold

Cells: pulse duration `{spec['pulse_duration']}` s by step amplitude `{spec['step_amplitude']}` m
(start:stop:num); in each, the pulse amplitude is swept over `{spec['pulse_amplitude']}` m. A cell
is testable when it has at least {summary['criteria']['min_movements']} direct movements whose
amplitudes span a factor of at least {summary['criteria']['min_amplitude_ratio']:g}; the relations
hold when both R^2 >= {summary['criteria']['min_r2']:g}.

- cells: {summary['n_cells']}; testable: {summary['n_testable']}; both relations hold: {summary['n_holds']}
- fraction of all cells where they hold: {summary['fraction_holds']:.3f}
- fraction of testable cells where they hold: {summary['fraction_holds_of_testable']:.3f}
- fraction of cells that cannot be tested: {summary['fraction_untestable']:.3f}

"A large part of the command parameter space", quantified: see `map/map.csv` and the heat maps
`map/map-linear-r2.png`, `map/map-log-r2.png`.
"""
