"""``rapidmove figure pulse-step``: the paper's Fig. 2, for any command."""

from ..io.atomic import check_output_path
from ..model.columns import model_from_values
from ..plots import plot_command, save_figure
from ..plots.save import FIGURE_SUFFIXES
from . import UsageError
from ._args import COMMAND_PARAMETERS, add_command_flag, add_parameter_flags, model_values


def add_arguments(parser):
    parser.add_argument("name", choices=("pulse-step", "command"),
                        help="which figure: pulse-step (Fig. 2, the paper's command) or command "
                             "(Fig. 2 for the command given by --command)")
    parser.add_argument("--out", required=True, metavar="FILE", help="output file (.png, .svg, .pdf)")
    add_command_flag(parser.add_argument_group("command"))
    # the figure draws the command alone: no plant, so no plant flags
    add_parameter_flags(parser, title="command parameters (SI units)", names=COMMAND_PARAMETERS)
    parser.set_defaults(damping_law="power")


def run(args):
    out = check_output_path("--out", args.out, FIGURE_SUFFIXES)
    if args.name == "pulse-step" and args.command != "pulse-step":
        raise UsageError(f"--command: figure pulse-step draws the pulse-step; for "
                         f"--command {args.command} use 'rapidmove figure command'")
    _law, shape, command, values = model_values(args)
    _plant, command = model_from_values(values, command=command if command is not None else shape)
    ax = plot_command(command)
    save_figure(ax.figure, out)
    return 0
