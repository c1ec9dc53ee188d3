"""``rapidmove simulate``: one movement, its metrics, optionally its trajectory and Fig. 3."""

import json
import sys

from ..analysis.mapping import plant_values_text
from ..io.atomic import check_output_path
from ..laws import DEFAULT_LAW
from ..plots.save import FIGURE_SUFFIXES
from ..plots.style import command_text
from ..workflows.single import simulate_to_files
from ._args import add_model_flags, add_parameter_flags, add_solver_flags, model_values, real


def add_arguments(parser):
    add_model_flags(parser)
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
    law, shape, command, values = model_values(args)
    trajectory = (check_output_path("--trajectory", args.trajectory, (".csv",))
                  if args.trajectory is not None else None)
    plot = check_output_path("--plot", args.plot, FIGURE_SUFFIXES) if args.plot is not None else None
    movement = simulate_to_files(
        values,
        damping_law=law,
        command=command if command is not None else shape,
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


def _plant_text(plant):
    """The plant's values (then its law and force, for a law other than the paper's)."""
    law = "" if plant.damping_law == DEFAULT_LAW else f" ({plant.damping_law} law {plant.law.formula})"
    return plant_values_text(plant) + law


def _command_text(c):
    return ("triphasic: " if c.shape == "triphasic" else "") + command_text(c, math=False)


def format_text(movement):
    """A short human-readable summary with units."""
    lines = [
        f"plant:    {_plant_text(movement.plant)}",
        f"command:  {_command_text(movement.command)}; threshold {movement.threshold:g} m/s",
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
