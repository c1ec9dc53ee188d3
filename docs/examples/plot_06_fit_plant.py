"""
Fitting the plant model to one movement
=======================================

A synthetic movement with a known truth: the paper's typical pulse-step on the paper's plant,
sampled at 200 Hz from a rest at x_0 = 0.01 m with onset t_0 = 0.05 s, plus 50 um of Gaussian
noise. :func:`rapidmove.fit_plant` fits the pulse-step, the onset, the start and the plant per
unit mass (b/m, k/m, p) to the positions by bounded least squares, with standard errors and
95% intervals.
"""

import matplotlib.pyplot as plt
import numpy as np

import rapidmove as rm
from rapidmove.solver.sampling import sample_movement

t = np.arange(0.0, 0.5, 0.005)
truth = 0.01 + sample_movement(rm.PulseStep(0.1, 0.1, 0.02), rm.Plant(), t - 0.05)[0]
x = truth + np.random.default_rng(1).normal(0.0, 50e-6, t.size)

fit = rm.fit_plant(t, x, profile=False)
print(f"converged: {fit.converged}, position RMS {fit.position_rms * 1e6:.1f} um")
for name, estimate, error, (low, high), unit in zip(
    fit.names, fit.estimates, fit.standard_errors, fit.intervals, fit.units, strict=True
):
    print(f"{name:16s} {estimate:10.4f} +/- {error:.4f}  [{low:.4f}, {high:.4f}] {unit}")

# %%
# The samples against the fitted movement.

fine = np.linspace(t[0], t[-1], 500)
fig, ax = plt.subplots(figsize=(7, 3.8), layout="constrained")
ax.plot(t, x * 1000, ".", color="0.5", label="samples (200 Hz, 50 um noise)")
ax.plot(fine, fit.position(fine) * 1000, color="C0", label="fitted plant model")
ax.set_xlabel("time (s)")
ax.set_ylabel("position (mm)")
ax.set_title("power-law plant fitted to one synthetic movement")
ax.legend(loc="lower right")
