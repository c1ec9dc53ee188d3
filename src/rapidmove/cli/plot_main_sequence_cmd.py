"""``rapidmove plot-main-sequence``: the paper's Fig. 1 for a movement table.

Units come from the table's ``.units.json`` sidecar (written by ``rapidmove segment``); a
simulated table is SI. ``--model`` overlays a second table: on the same axes when its units are
the same, otherwise on its own pair of axes (top and right edges, in red).
"""

import sys

from ..errors import ParameterError
from ..io.atomic import check_output_path
from ..plots.main_sequence import plot_main_sequence
from ..plots.save import FIGURE_SUFFIXES, save_figure
from ..recordings.tables import read_movement_table


def add_arguments(parser):
    parser.add_argument("table", metavar="TABLE",
                        help="movement table (.csv or .parquet), e.g. from rapidmove segment")
    parser.add_argument("--out", required=True, metavar="FILE",
                        help="figure to write (.png, .svg or .pdf)")
    parser.add_argument("--model", metavar="TABLE2",
                        help="overlay a second (e.g. simulated) movement table")
    parser.add_argument("--max-reversals", type=int, default=None, metavar="N",
                        help="use only movements with at most N reversals")
    parser.add_argument("--units", metavar="UNIT",
                        help="position unit of TABLE when it has no .units.json (e.g. deg, m)")
    parser.add_argument("--title", help="title of the upper panel")
    parser.add_argument("--label", default="measured",
                        help="legend name of TABLE (default: measured)")
    parser.add_argument("--model-label", default="model",
                        help="legend name of TABLE2 (default: model)")


def _units_for(table, unit):
    if unit:
        table.attrs["units"] = {"amplitude": unit, "peak_velocity": f"{unit}/s",
                                "duration": "s"}
    return table


def run(args):
    out = check_output_path("--out", args.out, FIGURE_SUFFIXES)
    if args.max_reversals is not None and args.max_reversals < 0:
        raise ValueError(f"--max-reversals: got {args.max_reversals}; expected a whole number >= 0")
    for flag, text in (("--title", args.title), ("--label", args.label),
                       ("--model-label", args.model_label)):
        if text is not None:
            _check_title(text, flag)
    table = _units_for(read_movement_table(args.table), args.units)
    model = read_movement_table(args.model) if args.model is not None else None
    fig = plot_main_sequence(table, model=model, max_reversals=args.max_reversals,
                             title=args.title, label=args.label, model_label=args.model_label)
    save_figure(fig, out)
    for name, fits in fig.main_sequence_fits.items():
        lin, log = fits["linear"], fits["logarithmic"]
        sys.stdout.write(
            f"{name}: n = {fits['n']}; peak_velocity = {lin['slope']:.4g} |A| "
            f"{lin['intercept']:+.4g} (R^2 = {lin['r2']:.3f}); duration = {log['slope']:.4g} "
            f"ln|A| {log['intercept']:+.4g} (R^2 = {log['r2']:.3f})\n")
    return 0


def _check_title(title, flag="--title"):
    """A ParameterError for a text matplotlib cannot typeset (unbalanced $...$ mathtext)."""
    from matplotlib.mathtext import MathTextParser

    parts = title.replace("\\$", "").split("$")
    if len(parts) % 2 == 0:  # an odd number of dollars: matplotlib draws the text as it is
        return
    parser = MathTextParser("path")
    for math in parts[1::2]:
        try:
            parser.parse(f"${math}$")
        except ValueError as exc:
            reason = " ".join(str(exc).split())
            raise ParameterError(f"{flag}: got {title!r}; cannot be typeset ({reason})") from None
