"""The ``rapidmove`` command line: a thin layer, each command calling one library function.

Heavy third-party modules (scipy, pandas, matplotlib, numba) are imported by the commands
when they run, so ``rapidmove --help`` stays fast.
"""

import argparse
import contextlib
import difflib
import importlib
import re
import signal
import sys
import threading

from .._version import __version__
from ..errors import ParameterError
from ._examples import epilog
from ._outputs import OUTPUT_FLAGS, report, snapshot

__all__ = ["main"]

# (command name, module under rapidmove.cli, one-line help). Each module has
# ``add_arguments(parser)`` and ``run(args) -> int``.
COMMANDS = [
    ("simulate", "simulate_cmd", "simulate one movement and print its metrics"),
    ("figure", "figure_cmd", "draw one of the paper's explanatory figures"),
    ("sweep", "sweep_cmd", "simulate a grid of parameters into a movement table"),
    ("fit", "fit_cmd", "fit the main-sequence relations to a movement table"),
    ("map", "map_cmd", "map where in command space the main-sequence relations hold"),
    ("sensitivity", "sensitivity_cmd",
     "Shapley effects and one-at-a-time sensitivity of the main-sequence fits to the parameters"),
    ("reproduce", "reproduce_cmd", "reproduce the paper end to end: figures, tables, map, report"),
    ("command", "command_cmd",
     "find the pulse-step command of a target amplitude (and peak velocity or duration)"),
    ("segment", "segment_cmd", "cut a recording (EyeLink .asc, CSV) into rapid movements"),
    ("fit-model", "fit_model_cmd",
     "fit plant models (every damping law) and kinematic rivals to a recording's movements"),
    ("plot-main-sequence", "plot_main_sequence_cmd",
     "draw the paper's Fig. 1: main sequence of a movement table"),
    ("explore", "explore_cmd",
     "explore the model in the browser: sliders, the movement, the main sequence and the map"),
]


class UsageError(Exception):
    """Bad command-line input, reported in one line with exit status 2."""


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that unfinished outputs are removed on the way out."""


def _on_sigterm(signum, frame):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second SIGTERM does not cut the clean-up short
    raise Terminated()


@contextlib.contextmanager
def _sigterm_raises():
    """Turn SIGTERM into :class:`Terminated` for the block (main thread only; else unchanged)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "SIGTERM"):
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan"
_NEGATIVE_VALUE = re.compile(rf"^-(?:{_NUMBER})(?:[:,]\s*[-+]?(?:{_NUMBER}))*$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # A negative number in any float spelling (-1e-3, -inf), and a range or list that
        # starts with one (-0.02:0.12:100, -0.1,0.1), is a value, not a flag (argparse's own
        # pattern knows only -1 and -0.5).
        self._negative_number_matcher = _NEGATIVE_VALUE

    def _subparser(self, name):
        """The parser of command ``name`` (argparse keeps it in its subparsers action)."""
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                return action.choices[name]
        raise KeyError(name)

    def error(self, message):  # one line, no usage dump: the message names the flag
        if message.startswith("unrecognized arguments"):
            message += self._suggestion(message.split(":", 1)[1].split())
        if message.startswith(("unrecognized arguments", "the following arguments are required")):
            message += f" (the valid flags: {self.prog} --help)"
        raise UsageError(f"{self.prog}: {message}")

    def _suggestion(self, words):
        """'; did you mean --pulse-amplitude?' for the first unknown flag close to a real one."""
        flags = [f for f in self._option_string_actions if f.startswith("--")]
        for word in words:
            if word.startswith("--"):
                close = difflib.get_close_matches(word.split("=", 1)[0], flags, n=1, cutoff=0.6)
                if close:
                    return f"; did you mean {close[0]}?"
        return ""


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Flags' help wrapped as usual; the description and the examples kept as written."""


def build_parser(commands=None):
    """The command line's parser; with ``commands`` (names), the flags of those commands alone.

    Every command is listed either way; a command's flags come from its module, which imports
    the library functions it calls, so a run builds only the commands it names and
    ``rapidmove --help`` imports none.
    """
    parser = _Parser(
        prog="rapidmove",
        allow_abbrev=False,
        description="Rapid movements of nonlinear muscle models (Karniel & Inbar 1999). "
        "All model quantities are SI: m, s, kg, N/m.",
        epilog="examples:\n  rapidmove simulate --format json\n"
               "  rapidmove reproduce --out rapidmove-reproduction\n"
               "  rapidmove COMMAND --help      (each command's flags and examples)",
        formatter_class=_HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"rapidmove {__version__}")
    sub = parser.add_subparsers(dest="subcommand", metavar="COMMAND", parser_class=_Parser)
    for name, module, help_text in COMMANDS:
        p = sub.add_parser(name, help=help_text, description=help_text, allow_abbrev=False,
                           formatter_class=_HelpFormatter)
        p.set_defaults(_module=module)
        if commands is not None and name not in commands:
            continue
        importlib.import_module(f"{__name__}.{module}").add_arguments(p)
        writes = any(a.dest in OUTPUT_FLAGS for a in p._actions)
        if writes and "--quiet" not in p._option_string_actions:
            p.add_argument("--quiet", action="store_true",
                           help="no messages on stderr (the 'wrote FILE' lines); errors only")
        p.epilog = epilog(name, writes=writes)
    return parser


def main(argv=None) -> int:
    """Run the command line; return the exit status.

    0 success; 2 bad input or an output that cannot be written (one line on stderr); 130
    interrupted (SIGINT), 143 terminated (SIGTERM). Interrupted or terminated, no output is
    left half-written: temporaries are removed and earlier outputs stay as they were.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        with _sigterm_raises():
            return _run(argv)
    except Terminated:
        print("error: terminated", file=sys.stderr)
        return 143


def _run(argv):
    try:
        # the commands argv names (a value spelled as a command builds that one too: harmless)
        parser = build_parser(commands=set(argv))
        args, extra = parser.parse_known_args(argv)
        if args.subcommand is None:
            if extra:  # e.g. an unknown flag before any command
                parser.error(f"unrecognized arguments: {' '.join(extra)}")
            parser.print_help()
            return 2
        if extra:  # name the command whose flags were wrong, and point to its own help
            parser._subparser(args.subcommand).error(f"unrecognized arguments: {' '.join(extra)}")
        module = importlib.import_module(f"{__name__}.{args._module}")
        before = snapshot(args)
        status = int(module.run(args) or 0)
        if status == 0:
            report(before, args)
        return status
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # ParameterError, DataError, OutputError and friends
        message = _as_flags(str(exc)) if isinstance(exc, ParameterError) else str(exc)
        lines = [line for line in message.splitlines() if line.strip()]
        print(f"error: {lines[0] if lines else type(exc).__name__}", file=sys.stderr)
        return 2
    except OSError as exc:  # any other file-system error: one line naming the path
        where = f"{exc.filename}: " if exc.filename is not None else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help and --version end argparse with exit status 0
        return exc.code if isinstance(exc.code, int) else 0
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


def _as_flags(message):
    """Name a parameter the way the user typed it: 'pulse_duration: ...' -> '--pulse-duration: ...'."""
    head, sep, rest = message.partition(":")
    if sep and head.isidentifier():
        return "--" + head.replace("_", "-") + sep + rest
    return message


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
