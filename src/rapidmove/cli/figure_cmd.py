"""``rapidmove figure pulse-step``: the paper's Fig. 2."""

from ._args import add_parameter_flags


def add_arguments(parser):
    parser.add_argument("name", choices=("pulse-step",), help="which figure (pulse-step: Fig. 2)")
    parser.add_argument("--out", required=True, metavar="FILE", help="output file (.png, .svg, .pdf)")
    add_parameter_flags(parser)


def run(args):
    from ..io.atomic import check_output_path
    from ..model import PulseStep
    from ..plots import plot_command, save_figure
    from ..plots.save import FIGURE_SUFFIXES

    out = check_output_path("--out", args.out, FIGURE_SUFFIXES)
    command = PulseStep(args.pulse_amplitude, args.pulse_duration, args.step_amplitude)
    ax = plot_command(command)
    save_figure(ax.figure, out)
    print(f"wrote {out}")
    return 0
