"""
Damping laws compared
=====================

The same pulse-step command (X_p = 0.1 m, d = 0.1 s, X_s = 0.02 m) on the three damping laws
at their defaults: the paper's power law ``b sign(v)|v|^p``, Hill's law ``c v / (|v| + v_0)`` and the
power law plus a linear damper ``b sign(v)|v|^p + b_1 v``. Hill's defaults are fitted to the power
law over 0.005-0.4 m/s, so the three movements have much the same size; their speed profiles
differ. :func:`rapidmove.plots.claims.plot_profiles` draws them side by side.
"""

import rapidmove as rm
from rapidmove.plots.claims import plot_profiles

command = rm.PulseStep(0.1, 0.1, 0.02)
laws = ["power", "hill", "power-linear"]
movements = [rm.simulate(command, rm.Plant(damping_law=law), sample_interval=0.001) for law in laws]
for law, mv in zip(laws, movements, strict=True):
    print(
        f"{law:13s} V_m = {mv.peak_velocity:.4f} m/s  T_t = {mv.termination_time:.4f} s  "
        f"X_t = {mv.termination_position * 1000:.2f} mm  reversals = {mv.reversals}"
    )

fig = plot_profiles(movements, labels=laws, title="X_p = 0.1 m, d = 0.1 s, X_s = 0.02 m")
