"""``rapidmove map``: where in command space the main-sequence relations hold."""

from ..analysis.claims import ModelSpec
from ..analysis.families import COMMANDED
from ..analysis.grid import parse_axis_spec
from ..analysis.mapping import DEFAULT_DIMENSIONLESS_MAP, MapCriteria
from ..distributed.cluster import open_client
from ..laws import law_parameters
from ..model import Plant
from ..model.parameters import PARAMETERS, plant_parameters
from ..workflows.claims import dimensionless_maps_to_folder
from ..workflows.mapping import family_map_to_folder
from . import UsageError
from ._args import (
    add_cluster_flags,
    add_damping_law_flag,
    add_engine_flags,
    add_measure_flags,
    add_solver_flags,
    check_cluster_flags,
    measure_options,
    real,
    where_used,
)
from ._outdir import check_jobs, check_output_folder
from ._progress import add_progress_flags, progress_bar

#: Cell axes (the family's fixed parameters, x axis first) and the swept values, per family.
FAMILY_DEFAULTS = {
    "pulse-amplitude": {"pulse_duration": "0.02:0.4:20", "step_amplitude": "0:0.1:21",
                        "pulse_amplitude": "0.005:0.3:60"},
    "pulse-duration": {"pulse_amplitude": "0.02:0.3:15", "step_amplitude": "0:0.1:21",
                       "pulse_duration": "0.02:0.4:39"},
    "target-scaled": {"pulse_duration": "0.02:0.4:20", "pulse_ratio": "1:4:13",
                      "step_amplitude": "0.005:0.1:40"},
}
_UNITS = {"pulse_duration": "s", "step_amplitude": "m", "pulse_amplitude": "m", "pulse_ratio": "1"}
_DIMENSIONLESS = ("d_omega", "xs_over_dstar", "xp_over_dstar")


def _plant_flags():
    """Plant and threshold flags, one value each; a law takes mass, stiffness, threshold and its
    own."""
    return (*plant_parameters(), "threshold")


def add_arguments(parser):
    parser.add_argument("--family", choices=COMMANDED, default="pulse-amplitude",
                        help="command family: its two fixed parameters are the cells, its varied one "
                             "is swept in each (default pulse-amplitude)")
    axes = parser.add_argument_group(
        "cells and sweep (a list a,b,c or start:stop:num); defaults per family: "
        + "; ".join(f"{f}: " + ", ".join(f"--{k.replace('_', '-')} {v}" for k, v in d.items())
                    for f, d in FAMILY_DEFAULTS.items()))
    for name in ("pulse_duration", "step_amplitude", "pulse_amplitude", "pulse_ratio"):
        axes.add_argument("--" + name.replace("_", "-"), dest=name, default=None, metavar="VALUES",
                          help=f"{name.replace('_', ' ')} [{_UNITS[name]}]")
    dim = parser.add_argument_group(
        "dimensionless map (pulse-amplitude family, in the plant's own units)")
    dim.add_argument("--dimensionless", action="store_true",
                     help="cells over d*omega and X_s/D*, X_p/D* swept (D* = (b/k) threshold^p; "
                          "power law only)")
    for name in _DIMENSIONLESS:
        dim.add_argument("--" + name.replace("_", "-"), dest=name, default=None, metavar="VALUES",
                         help=f"(default {DEFAULT_DIMENSIONLESS_MAP[name]})")
    plant = parser.add_argument_group(
        "plant and threshold (SI units; one value each; only the damping law's own)")
    add_damping_law_flag(plant)
    for name in _plant_flags():
        spec = PARAMETERS[name]
        plant.add_argument(spec.flag, dest=name, type=real(spec), default=None, metavar="VALUE",
                           help=f"{spec.help} [{spec.unit}] (default {spec.default:g}"
                                f"{where_used(name)})")
    parser.add_argument("--min-movements", type=int, default=8,
                        help="direct movements needed to test a cell (default 8)")
    parser.add_argument("--min-amplitude-ratio", type=float, default=3.0,
                        help="needed max/min amplitude of them (default 3)")
    parser.add_argument("--min-r2", type=float, default=0.95,
                        help="both R^2 at least this for the relations to hold (default 0.95)")
    parser.add_argument("--forms", action="store_true",
                        help="also compare the competing forms in each cell (AICc); slower")
    add_solver_flags(parser)
    add_measure_flags(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    add_engine_flags(parser)
    add_cluster_flags(parser, resume=False, chunk_default=16384)
    add_progress_flags(parser)


def run(args):
    import json


    check_jobs(args.jobs)  # every flag is checked before anything is written
    check_cluster_flags(args)
    criteria = MapCriteria(args.min_movements, args.min_amplitude_ratio, args.min_r2)
    law = args.damping_law
    own = (*law_parameters(law), "threshold")
    wrong = [n for n in _plant_flags() if getattr(args, n) is not None and n not in own]
    if wrong:
        raise UsageError(f"{PARAMETERS[wrong[0]].flag}: not a parameter of --damping-law {law}; "
                         f"its parameters are "
                         f"{', '.join(PARAMETERS[n].flag for n in _plant_flags() if n in own)}")
    if args.dimensionless and law != "power":
        raise UsageError(f"--dimensionless: only with --damping-law power (its groups p, Pi and "
                         f"D* = (b/k) threshold^p); got --damping-law {law}")
    given = {n: getattr(args, n) for n in own if getattr(args, n) is not None}
    threshold = given.pop("threshold", PARAMETERS["threshold"].default)
    plant = Plant(**given, damping_law=law)
    common = {"engine": args.engine, "jobs": args.jobs, "rtol": args.rtol, "horizon": args.horizon,
              "progress": progress_bar(args), **measure_options(args)}
    names = FAMILY_DEFAULTS[args.family]
    wrong = [n for n in ("pulse_duration", "step_amplitude", "pulse_amplitude", "pulse_ratio")
             if getattr(args, n) is not None and (args.dimensionless or n not in names)]
    if args.dimensionless and args.family != "pulse-amplitude":
        raise UsageError("--dimensionless: only with --family pulse-amplitude")
    if wrong:
        mode = "--dimensionless" if args.dimensionless else f"--family {args.family}"
        raise UsageError(f"--{wrong[0].replace('_', '-')}: not used by {mode}")
    if not args.dimensionless:
        given = [n for n in _DIMENSIONLESS if getattr(args, n) is not None]
        if given:
            raise UsageError(f"--{given[0].replace('_', '-')}: only with --dimensionless")
    out = check_output_folder("--out", args.out)
    if args.dimensionless and (args.cluster or args.scheduler):
        raise UsageError(f"--{'cluster' if args.cluster else 'scheduler'}: not with "
                         f"--dimensionless (its maps run on this machine)")
    if args.dimensionless:
        axes = {n: getattr(args, n) for n in _DIMENSIONLESS if getattr(args, n) is not None}
        for n, text in axes.items():
            parse_axis_spec(n, text)  # a bad spec fails before anything is written or built
        model = ModelSpec("map", plant, "the plant given on the command line")
        result = dimensionless_maps_to_folder(out, {"map": model}, axes=axes, criteria=criteria,
                                              forms=args.forms, threshold=threshold, **common)
        summary = result["models"]["map"]["summary"]
    else:
        # ranges stay unbuilt until the map has checked its size from the counts
        values = {n: parse_axis_spec(n, getattr(args, n) or d) for n, d in names.items()}
        varied = list(names)[2]
        with open_client(args.cluster, args.scheduler) as client:
            summary = family_map_to_folder(
                out, args.family, {n: values[n] for n in list(names)[:2]}, values[varied],
                criteria=criteria, plant=plant, threshold=threshold, forms=args.forms,
                client=client, chunk=args.chunk_size, **common)
    print(json.dumps({"damping_law": law, **{k: summary[k] for k in (
        "n_cells", "n_testable", "n_holds", "fraction_holds", "fraction_untestable")}}))
    return 0
