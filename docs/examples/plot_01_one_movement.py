"""
One movement and its velocity
=============================

The paper's typical movement: the pulse-step command X_p = 0.1 m for d = 0.1 s, then
X_s = 0.02 m, on the paper's plant (m = 1 kg, b = 4 N (s/m)^p, k = 60 N/m, p = 1/5).
:func:`rapidmove.simulate` integrates it and measures it; asked for a sampled trajectory, it
can be drawn as the paper's Fig. 3 by :func:`rapidmove.plots.plot_movement`, and its command as
Fig. 2 by :func:`rapidmove.plots.plot_command`.
"""

import matplotlib.pyplot as plt

import rapidmove as rm
from rapidmove.plots import plot_command, plot_movement

command = rm.PulseStep(pulse_amplitude=0.1, pulse_duration=0.1, step_amplitude=0.02)
movement = rm.simulate(command, rm.Plant(), sample_interval=0.001)

print(f"peak velocity V_m = {movement.peak_velocity:.4f} m/s at t = {movement.peak_time:.3f} s")
print(f"termination   T_t = {movement.termination_time:.4f} s, X_t = {movement.termination_position:.4f} m")
print(f"reversals: {movement.reversals}, status: {movement.status.value}")

# %%
# The command x_eq(t) (Fig. 2) and the movement it produces (Fig. 3): position, speed on its own
# axis, and x_eq; the movement ends where ``|v|`` falls below 0.005 m/s for good.

fig, (ax_command, ax_movement) = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
plot_command(command, ax=ax_command)
plot_movement(movement, ax=ax_movement)
