"""
The main sequence of a sweep
============================

The paper's speed-sensitive strategy (its Figs. 4-5): the pulse amplitude X_p varied from
0.045 to 0.115 m at d = 0.1 s and X_s = 0.02 m. :func:`rapidmove.run_movements` simulates the
17 movements in one call and returns a table with one row per movement;
:func:`rapidmove.plots.main_sequence.plot_main_sequence` draws peak velocity against amplitude
with the linear fit, and duration against amplitude with the logarithmic fit.
"""

import numpy as np

import rapidmove as rm
from rapidmove.plots.main_sequence import plot_main_sequence

params = {
    "pulse_amplitude": np.linspace(0.045, 0.115, 17),
    "pulse_duration": 0.1,
    "step_amplitude": 0.02,
}
table = rm.run_movements(params, engine="reference", jobs=1)
print(table[["pulse_amplitude", "amplitude", "peak_velocity", "duration", "reversals"]].round(4))

# %%
# Only direct movements (no reversal) are fitted, as in the paper's window.

fig = plot_main_sequence(
    table,
    units={"amplitude": "m", "peak_velocity": "m/s", "duration": "s"},
    max_reversals=0,
    label="simulated",
    title="pulse amplitude 0.045-0.115 m, d = 0.1 s, X_s = 0.02 m",
)
fits = fig.main_sequence_fits["measured"]
linear, logarithmic = fits["linear"], fits["logarithmic"]
print(f"peak_velocity = {linear['slope']:.3f} |A| + {linear['intercept']:.4f}  (R^2 = {linear['r2']:.5f})")
print(
    f"duration = {logarithmic['slope']:.4f} ln|A| + {logarithmic['intercept']:.4f}"
    f"  (R^2 = {logarithmic['r2']:.5f})"
)
