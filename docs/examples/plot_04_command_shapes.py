"""
Command shapes compared
=======================

The paper's pulse-step against two rival command hypotheses on the paper's plant: a triphasic
command (agonist pulse, antagonist brake X_b = -0.1 m for d_b = 0.03 s, then the step) and a
ramp of x_eq to X_s = 0.05 m over T_r = 0.2 s. Top: the commands
(:func:`rapidmove.plots.plot_command`); bottom: the movements
(:func:`rapidmove.plots.plot_movement`).
"""

import matplotlib.pyplot as plt

import rapidmove as rm
from rapidmove.plots import plot_command, plot_movement

commands = {
    "pulse-step": rm.PulseStep(0.1, 0.1, 0.02),
    "triphasic": rm.Triphasic(0.1, 0.1, -0.1, 0.03, 0.02),
    "ramp": rm.Ramp(step_amplitude=0.05, rise_time=0.2),
}
fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), layout="constrained")
for column, (name, command) in enumerate(commands.items()):
    movement = rm.simulate(command, rm.Plant(), sample_interval=0.001)
    print(
        f"{name:10s} V_m = {movement.peak_velocity:.4f} m/s  T_t = {movement.termination_time:.4f} s  "
        f"X_t = {movement.termination_position * 1000:.2f} mm"
    )
    plot_command(command, ax=axes[0, column])
    axes[0, column].set_title(name)
    plot_movement(movement, ax=axes[1, column])
