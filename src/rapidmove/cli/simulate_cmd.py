"""``rapidmove simulate``: one movement, its metrics, optionally its trajectory and Fig. 3."""

import json
import sys

from ._args import add_parameter_flags, add_solver_flags, real


def add_arguments(parser):
    add_parameter_flags(parser)
    add_solver_flags(parser)
    out = parser.add_argument_group("output")
    out.add_argument("--format", choices=("text", "json"), default="text",
                     help="metrics as a short summary (text, default) or one JSON object")
    out.add_argument("--trajectory", metavar="FILE.csv",
                     help="write the trajectory (t_s, x_m, v_m_per_s, x_eq_m) as CSV")
    out.add_argument("--plot", metavar="FILE",
                     help="draw the paper's Fig. 3 for this movement (.png, .svg or .pdf)")
    out.add_argument("--sample-interval", type=real(low=0, low_open=True), default=0.001,
                     help="trajectory sampling interval, s (default 0.001)")


def run(args):
    from ..io.atomic import check_output_path
    from ..plots.save import FIGURE_SUFFIXES
    from ..workflows.single import simulate_to_files

    trajectory = (check_output_path("--trajectory", args.trajectory, (".csv",))
                  if args.trajectory is not None else None)
    plot = check_output_path("--plot", args.plot, FIGURE_SUFFIXES) if args.plot is not None else None
    movement = simulate_to_files(
        {name: getattr(args, name) for name in _PARAMETER_NAMES},
        rtol=args.rtol,
        horizon=args.horizon,
        sample_interval=args.sample_interval,
        trajectory=trajectory,
        plot=plot,
    )
    if args.format == "json":
        out = movement.metrics()
        out["peak_time"] = None if movement.peak_time != movement.peak_time else movement.peak_time
        out["status_message"] = movement.status.message
        out["parameters"] = movement.parameters()
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(format_text(movement))
    return 0


_PARAMETER_NAMES = (
    "mass", "damping", "stiffness", "exponent",
    "pulse_amplitude", "pulse_duration", "step_amplitude", "threshold",
)


def format_text(movement):
    """A short human-readable summary with units."""
    p = movement.parameters()
    lines = [
        f"plant:    m = {p['mass']:g} kg, b = {p['damping']:g} N (s/m)^p, "
        f"k = {p['stiffness']:g} N/m, p = {p['exponent']:g}",
        f"command:  X_p = {p['pulse_amplitude']:g} m for d = {p['pulse_duration']:g} s, "
        f"then X_s = {p['step_amplitude']:g} m; threshold {p['threshold']:g} m/s",
        f"status:   {movement.status.message}",
    ]
    if movement.peak_velocity == movement.peak_velocity:
        lines.append(f"peak velocity        V_m = {movement.peak_velocity:.9g} m/s "
                     f"(at t = {movement.peak_time:.6g} s)")
    if movement.terminated:
        lines += [
            f"termination time     T_t = {movement.termination_time:.9g} s",
            f"termination position X_t = {movement.termination_position:.9g} m",
            f"amplitude                = {movement.amplitude:.9g} m",
            f"duration                 = {movement.duration:.9g} s",
            f"reversals                = {movement.reversals}",
        ]
    return "\n".join(lines) + "\n"
