"""Argument types and flag groups shared by the commands."""

import argparse
import math

from .._checks import check_int, check_real
from ..distributed.cluster import parse_cluster
from ..laws import DEFAULT_LAW, LAWS, law_parameters
from ..model.columns import model_parameters
from ..model.commands import SHAPES, PiecewiseLinear
from ..model.measures import AMPLITUDE_MEASURES, DEFAULT_THRESHOLD_FRACTION, DURATION_MEASURES
from ..model.parameters import PARAMETERS
from ..solver.simulate import DEFAULT_HORIZON, DEFAULT_RTOL
from . import UsageError

#: The documented typical movement: the paper's plant, d = 0.1 s, X_s = 0.02 m, X_p = 0.1 m.
TYPICAL_COMMAND = dict(SHAPES["pulse-step"].TYPICAL)
#: The parameters of the commands (of some shape), as opposed to the plant's.
COMMAND_PARAMETERS = tuple(dict.fromkeys(n for cls in SHAPES.values() for n in cls.PARAMETERS))
#: Typical values of every command parameter (for help texts and defaults).
_TYPICAL = {k: v for shape in ("ramp", "triphasic", "pulse-step") for k, v in SHAPES[shape].TYPICAL.items()}


def real(spec=None, *, low=None, low_open=False, high=None, high_open=False):
    """An argparse type: a float in the valid range of ``spec`` (or > / >= ``low``, and
    < / <= ``high``)."""

    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = None
        if value is None or not math.isfinite(value):
            valid = spec.valid if spec else "a finite number"
            raise argparse.ArgumentTypeError(f"got {text!r}; expected {valid}")
        try:
            if spec is not None:
                spec.check(value)
            else:  # the package's one range message
                check_real("x", value, low=low, high=high, low_open=low_open,
                           high_open=high_open)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"got {text!r};{str(exc).split(';', 1)[1]}") from None
        return value

    parse.__name__ = "number"  # argparse names the type in its own messages
    return parse


def _where_used(name):
    laws = [law for law, spec in LAWS.items() if name in spec.parameters]
    shapes = [shape for shape, cls in SHAPES.items() if name in cls.PARAMETERS]
    if laws and len(laws) < len(LAWS):
        return f"; law {', '.join(laws)}"
    if shapes and len(shapes) < len(SHAPES) - 1:
        return f"; command {', '.join(shapes)}"
    return ""


def default_text(name):
    """The default of parameter ``name`` in words (typical value for a command parameter)."""
    spec = PARAMETERS[name]
    if spec.default is not None:
        return f"default {spec.default:g}"
    if name == "step_amplitude":
        return "default 0.02; ramp 0.05"
    return f"default {_TYPICAL[name]:g}"


def damping_law_help() -> str:
    """The help of ``--damping-law``: every law with its force, the default first."""
    laws = [f"{name} {spec.formula}" + (" (the paper's, default)" if name == DEFAULT_LAW else "")
            for name, spec in LAWS.items()]
    return "damping force: " + ", ".join(laws)


def add_damping_law_flag(group):
    """``--damping-law`` (dest ``damping_law``, default the paper's power law)."""
    group.add_argument("--damping-law", dest="damping_law", choices=tuple(LAWS), default=DEFAULT_LAW,
                       help=damping_law_help())


def where_used(name):
    """'; law hill' or '; command triphasic' for a parameter of some models only, else ''."""
    return _where_used(name)


def add_model_flags(parser, *, piecewise=True):
    """``--damping-law`` and ``--command`` (a shape, or breakpoints when ``piecewise``)."""
    group = parser.add_argument_group("model")
    add_damping_law_flag(group)
    add_command_flag(group, piecewise=piecewise)
    return group


def add_command_flag(group, *, piecewise=True):
    """``--command``: a shape, or breakpoints t:x,... when ``piecewise``."""
    shapes = [s for s in SHAPES if SHAPES[s].PARAMETERS]
    extra = (" or breakpoints t:x,t:x,... (s:m; linear between them, a jump where two share a "
             "time, constant after the last), e.g. 0:0.1,0.1:0.1,0.1:0.02") if piecewise else ""
    group.add_argument("--command", dest="command", default="pulse-step",
                       metavar="SHAPE" + ("|BREAKPOINTS" if piecewise else ""),
                       help=f"command x_eq(t): {', '.join(shapes)} (default pulse-step){extra}")


def add_parameter_flags(parser, *, type_for=None, metavar="VALUE", title=None, names=None):
    """Add the parameter flags (``--mass`` ... ``--threshold``; only ``names`` if given) in SI
    units, default None (the law's or shape's own default is filled in by :func:`model_values`)."""
    group = parser.add_argument_group(title or "movement parameters (SI units)")
    for name, spec in PARAMETERS.items():
        if names is not None and name not in names:
            continue
        group.add_argument(
            spec.flag,
            dest=name,
            type=type_for(spec) if type_for else real(spec),
            default=None,
            metavar=metavar,
            help=f"{spec.help} [{spec.unit}] ({default_text(name)}{_where_used(name)}; "
                 f"valid: {spec.limits})",
        )
    return group


def model_values(args, *, piecewise=True):
    """The model chosen by the flags: ``(damping_law, shape, command, values)``.

    ``shape`` is a named shape or ``"piecewise"`` (then ``command`` is the
    :class:`~rapidmove.model.PiecewiseLinear`, else None); ``values`` holds the model's
    parameters (flags given, else defaults; raw flag values as parsed). A flag of a parameter
    the model does not have is a UsageError naming the flag and the model's parameters.
    """

    law = args.damping_law
    text = args.command
    command = None
    if text in SHAPES and SHAPES[text].PARAMETERS:
        shape = text
        names = model_parameters(law, shape)
    elif piecewise and ":" in text:
        try:
            command = PiecewiseLinear.from_text(text)
        except ValueError as exc:
            raise UsageError(f"--command: {str(exc).split(': ', 1)[1]}; or a shape: "
                             f"{', '.join(s for s in SHAPES if SHAPES[s].PARAMETERS)}") from None
        shape = "piecewise"
        names = tuple(n for n in PARAMETERS if n in (*law_parameters(law), "threshold"))
    else:
        choices = ", ".join(s for s in SHAPES if SHAPES[s].PARAMETERS)
        raise UsageError(f"--command: got {text!r}; expected one of {choices}"
                         + (" or breakpoints t:x,t:x,..." if piecewise else ""))
    wrong = [n for n in PARAMETERS if getattr(args, n, None) is not None and n not in names]
    if wrong:
        flags = ", ".join(PARAMETERS[n].flag for n in wrong)
        what = f"damping law {law!r} with command {'breakpoints' if command else repr(shape)}"
        raise UsageError(f"{flags}: not a parameter of {what}; its parameters are "
                         f"{', '.join(PARAMETERS[n].flag for n in names)}")
    typical = SHAPES[shape].TYPICAL
    values = {}
    for name in names:
        given = getattr(args, name, None)
        if given is not None:
            values[name] = given
        else:
            spec = PARAMETERS[name]
            values[name] = spec.default if spec.default is not None else typical[name]
    return law, shape, command, values


def add_solver_flags(parser):
    group = parser.add_argument_group("solver")
    group.add_argument(
        "--rtol", type=real(low=1e-15), default=DEFAULT_RTOL,
        help=f"relative step tolerance (default {DEFAULT_RTOL:g}; valid 1e-15 to 1e-3)",
    )
    group.add_argument(
        "--horizon", type=real(low=0, low_open=True), default=DEFAULT_HORIZON,
        help=f"longest movement time simulated, s (default {DEFAULT_HORIZON:g})",
    )
    return group


def add_measure_flags(parser, *, amplitude=True, duration=True):
    """``--amplitude-measure`` (net or primary) and ``--duration-measure`` with
    ``--threshold-fraction`` (:mod:`rapidmove.model.measures`), as a command takes them; read
    them with :func:`measure_options` (a flag not given is None here, so that a command's
    output without them is what it was before they existed)."""
    group = parser.add_argument_group("movement measures (docs/guide/measures.md)")
    if amplitude:
        group.add_argument(
            "--amplitude-measure", choices=AMPLITUDE_MEASURES, default=None,
            help="net: the paper's, to where the movement ends after any overshoot and return "
                 "(default); primary: to its first stop or velocity reversal")
    if duration:
        group.add_argument(
            "--duration-measure", choices=DURATION_MEASURES, default=None,
            help="absolute: durations end at --threshold (default, the paper's); relative: at "
                 "--threshold-fraction of each movement's own peak velocity")
        group.add_argument(
            "--threshold-fraction", type=real(low=0, low_open=True, high=1, high_open=True),
            default=None, metavar="F",
            help=f"with --duration-measure relative: the level as a fraction of the peak "
                 f"velocity (default {DEFAULT_THRESHOLD_FRACTION:g}; valid 0 < F < 1)")
    return group


def measure_options(args, *, amplitude=True):
    """The measure keywords of a command's library call (``amplitude_measure`` too unless
    ``amplitude`` is false), defaults filled in; ``--threshold-fraction`` without
    ``--duration-measure relative`` is a UsageError."""
    measure = getattr(args, "duration_measure", None) or "absolute"
    fraction = getattr(args, "threshold_fraction", None)
    if fraction is not None and measure != "relative":
        raise UsageError(f"--threshold-fraction: got {fraction:g}; only with "
                         "--duration-measure relative")
    out = {"duration_measure": measure,
           "threshold_fraction": DEFAULT_THRESHOLD_FRACTION if fraction is None else fraction}
    if amplitude:
        out["amplitude_measure"] = getattr(args, "amplitude_measure", None) or "net"
    return out


def measures_given(args):
    """Whether any measure flag was given."""
    return any(getattr(args, name, None) is not None
               for name in ("amplitude_measure", "duration_measure", "threshold_fraction"))


def add_engine_flags(parser):
    """``--engine`` and ``--jobs`` of the commands that simulate many movements."""
    parser.add_argument("--engine", choices=("batch", "reference"), default="batch",
                        help="batch: the compiled kernel in parallel (default); reference: the "
                        "same kernel in plain Python, one movement at a time (slow)")
    parser.add_argument("--jobs", type=int, default=None,
                        help="threads of the batch engine (default: all cores)")


def add_cluster_flags(parser, *, resume=True, chunk_default=65536, chunk=True, task=""):
    """``--cluster local:N`` / ``--scheduler ADDRESS`` (a Dask cluster; dask.distributed is
    optional), ``--chunk-size`` (unless ``chunk`` is false: a task is not a number of
    movements) and, when the command writes its movements in parts, ``--resume``. ``task``
    says what one task is, in the group's title."""
    group = parser.add_argument_group(
        "cluster (dask.distributed: pip install \"rapidmove[distributed]\")" + task)
    where = group.add_mutually_exclusive_group()
    where.add_argument("--cluster", default=None, metavar="local:N",
                       help="run on a local Dask cluster of N worker processes, started and "
                            "closed by the command (one task each; the kernel's threads share "
                            "the cores out)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on the Dask cluster of a running scheduler, e.g. "
                            "tcp://host:8786" + (" (the output folder must be shared with the "
                                                  "workers)" if resume else ""))
    if chunk:
        group.add_argument("--chunk-size", dest="chunk_size", type=int, default=None,
                           metavar="N",
                           help=f"movements per task{' and per Parquet part' if resume else ''} "
                                f"(default {chunk_default})")
    if resume:
        group.add_argument("--resume", action="store_true",
                           help="keep the parts of an interrupted run of the same sweep and "
                                "compute only the missing ones")
    return group


def check_cluster_flags(args):
    """Check ``--cluster``, ``--chunk-size`` (before anything is written; a missing
    dask.distributed is found when the client is opened)."""

    if getattr(args, "cluster", None) is not None:
        parse_cluster(args.cluster)
    if getattr(args, "chunk_size", None) is not None:
        check_int("chunk_size", args.chunk_size, low=1, high=2**24)
