"""``rapidmove command``: the pulse-step that gives a target amplitude (and V_m or T_t).

A thin layer over :func:`rapidmove.inference.inverse_command`; with the amplitude alone and no
``--pulse-duration`` it prints the one-parameter family X_p(d)
(:func:`rapidmove.inference.command_family`).
"""

import json
import math
import sys

from ..inference import command_family, inverse_command
from ..laws import LAWS, law_parameters
from ..model import Plant
from ..model.parameters import PARAMETERS, plant_parameters
from . import UsageError
from ._args import add_damping_law_flag, real

#: The one-line help of the command (for the registry in ``rapidmove.cli``).
HELP = "find the pulse-step command of a target amplitude (and peak velocity or duration)"



def add_arguments(parser):
    targets = parser.add_argument_group("targets (SI units)")
    targets.add_argument("--amplitude", type=real(), required=True, metavar="M",
                         help="target amplitude X_t, m (non-zero, any sign)")
    second = targets.add_mutually_exclusive_group()
    second.add_argument("--peak-velocity", dest="peak_velocity", type=real(low=0, low_open=True),
                        metavar="M_PER_S", help="target peak velocity V_m, m/s (then X_p and d "
                        "are solved for)")
    second.add_argument("--duration", type=real(low=0, low_open=True), metavar="S",
                        help="target duration T_t, s (then X_p and d are solved for)")
    given = parser.add_argument_group("given command parameters")
    given.add_argument("--pulse-duration", dest="pulse_duration", type=real(low=0, low_open=True),
                       metavar="S", help="d, s, with the amplitude alone (then X_p is solved "
                       "for); without it and without a second target the family X_p(d) is printed")
    given.add_argument("--pulse-amplitude", dest="pulse_amplitude",
                       type=real(PARAMETERS["pulse_amplitude"]), metavar="M",
                       help="X_p, m, beyond X_s in the amplitude's direction, with the amplitude "
                       "alone (then d is solved for; not with --pulse-duration)")
    given.add_argument("--step-amplitude", dest="step_amplitude",
                       type=real(PARAMETERS["step_amplitude"]), metavar="M",
                       help="X_s, m (default 0.02, signed like the amplitude)")
    plant = parser.add_argument_group("plant (SI units)")
    add_damping_law_flag(plant)
    # every law's parameters and the threshold (a flag of another law is an error)
    for name in (*plant_parameters(), "threshold"):
        spec = PARAMETERS[name]
        laws = [law for law, spec_ in LAWS.items() if name in spec_.parameters]
        where = f"; law {', '.join(laws)}" if laws else ""
        plant.add_argument(spec.flag, dest=name, type=real(spec), default=None, metavar="VALUE",
                           help=f"{spec.help} [{spec.unit}] (default {spec.default:g}{where})")
    out = parser.add_argument_group("output")
    out.add_argument("--format", choices=("text", "json"), default="text",
                     help="the command and achieved metrics as text (default) or one JSON object")


def _plant(args):
    names = law_parameters(args.damping_law)
    wrong = [PARAMETERS[n].flag for n in plant_parameters()
             if getattr(args, n) is not None and n not in names]
    if wrong:
        raise UsageError(f"{', '.join(wrong)}: not a parameter of damping law "
                         f"{args.damping_law!r}; its parameters are "
                         f"{', '.join(PARAMETERS[n].flag for n in names)}")
    values = {n: getattr(args, n) for n in names if getattr(args, n) is not None}
    return Plant(**values, damping_law=args.damping_law)


def run(args):
    plant = _plant(args)
    threshold = 0.005 if args.threshold is None else args.threshold
    if (args.peak_velocity is None and args.duration is None and args.pulse_duration is None
            and args.pulse_amplitude is None):
        family = command_family(args.amplitude, step_amplitude=args.step_amplitude, plant=plant,
                                threshold=threshold)
        family.check_reachable()
        if args.format == "json":
            frame = family.to_frame()
            rows = [{k: (None if isinstance(v, float) and math.isnan(v) else v)
                     for k, v in row.items()} for row in frame.to_dict(orient="records")]
            json.dump({"family": rows, "plant": plant.parameters(),
                       "damping_law": plant.damping_law, "threshold": threshold}, sys.stdout)
            sys.stdout.write("\n")
        else:
            sys.stdout.write(format_family(family, plant, threshold))
        return 0
    solution = inverse_command(args.amplitude, peak_velocity=args.peak_velocity,
                               duration=args.duration, pulse_duration=args.pulse_duration,
                               step_amplitude=args.step_amplitude, plant=plant,
                               threshold=threshold, pulse_amplitude=args.pulse_amplitude)
    if args.format == "json":
        json.dump(solution.to_dict(), sys.stdout)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(format_text(solution))
    return 0


def _plant_text(plant, threshold):
    values = ", ".join(f"{n} = {v:g}" + (f" {PARAMETERS[n].unit}" if PARAMETERS[n].unit != "1" else "")
                       for n, v in plant.parameters().items())
    return f"plant:    {plant.damping_law} law, {values}; threshold {threshold:g} m/s"


_TARGET_TEXT = {"amplitude": ("amplitude X_t", "m"), "peak_velocity": ("peak velocity V_m", "m/s"),
                "duration": ("duration T_t", "s")}


def format_text(solution):
    """The command with units, the achieved metrics and the residuals, one item a line."""
    c = solution.command
    targets = ", ".join(f"{_TARGET_TEXT[k][0]} = {v:g} {_TARGET_TEXT[k][1]}"
                        for k, v in solution.targets.items())
    lines = [
        _plant_text(solution.plant, solution.threshold),
        f"targets:  {targets} (solved for {', '.join(solution.free)})",
        f"command:  X_p = {c.pulse_amplitude:.10g} m for d = {c.pulse_duration:.10g} s, "
        f"then X_s = {c.step_amplitude:.10g} m",
    ]
    for name, (label, unit) in _TARGET_TEXT.items():
        value = solution.achieved[name]
        residual = solution.residuals.get(name)
        extra = f" (relative residual {residual:.2g})" if residual is not None else ""
        lines.append(f"achieved: {label:17s} = {value:.10g} {unit}{extra}")
    lines.append(f"achieved: reversals         = {solution.achieved['reversals']}")
    if solution.note:
        lines.append(f"note:     {solution.note}")
    return "\n".join(lines) + "\n"


def format_family(family, plant, threshold):
    """The one-parameter family X_p(d) as a table with units."""
    lines = [
        _plant_text(plant, threshold),
        f"target:   amplitude X_t = {family.amplitude:g} m at X_s = {family.step_amplitude:g} m: "
        "one target for two free parameters (X_p, d), a one-parameter family; pick one with "
        "--pulse-duration, --peak-velocity or --duration",
        f"{'d [s]':>12} {'X_p [m]':>14} {'V_m [m/s]':>12} {'T_t [s]':>12}",
    ]
    for d, xp, vm, tt, why in zip(family.pulse_duration, family.pulse_amplitude,
                                  family.peak_velocity, family.duration, family.reason,
                                  strict=True):
        if math.isnan(xp):
            lines.append(f"{d:12.6g}   none: {why}")
        else:
            lines.append(f"{d:12.6g} {xp:14.8g} {vm:12.6g} {tt:12.6g}")
    return "\n".join(lines) + "\n"
