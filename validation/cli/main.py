"""The ``flapwing`` command: parser, exit codes and error messages.

Exit status: 0 a result; 1 a bug (a one-line note; ``--debug`` shows the traceback);
2 bad input or arguments (one line: field, value, what is allowed); 3 a simulation
diverged (one line: where and why; no result file); 4 a finished validate or demo run in
which an asserted agreement tolerance was missed (the report says which); 130 interrupted;
141 the reader of the output went away (a broken pipe).
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import warnings

from flapwing.modal import provenance
from flapwing.modal.definition.errors import ParameterError, SimulationDiverged

from .commands import COMMANDS

DESCRIPTION = (
    "flapwing: Floquet (parametric) stability of flapping insect-like wing structures "
    "(an assumed-modes LTP beam model), cross-checked against a MuJoCo multibody chain."
)
EPILOG = """quick start:
  flapwing demo --out runs/demo          the baseline cross-check (about 1 min of CPU)
  flapwing floquet --phi 150 --ratio 0.85 --theta 120
  flapwing diagram --grid 601 --theta 120 --out runs/baseline
Run `flapwing COMMAND --help` for a command's options and examples.
exit status: 0 result, 2 bad input, 3 simulation diverged, 4 a validate or demo
tolerance missed (report written), 130 interrupted, 1 internal error (a bug)."""


class UsageError(Exception):
    """An argument argparse could not parse or accept."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (raised, not printed with the usage block)."""

    def error(self, message):
        raise UsageError(f"{self.prog}: {' '.join(message.split())}")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the examples' layout and shows every default that is a value."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            action.default not in (None, False, argparse.SUPPRESS)
            and "%(default)" not in text
            and action.option_strings
        ):
            text += " (default: %(default)s)"
        return text


def build_parser() -> argparse.ArgumentParser:
    """The ``flapwing`` parser: one subparser per module of cli.commands.COMMANDS."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--debug",
        action="store_true",
        help="show tracebacks and MuJoCo's warnings (for bug reports)",
    )
    parser = _Parser(
        prog="flapwing",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=_Formatter,
        parents=[common],
    )
    commands = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", title="commands", parser_class=_Parser
    )
    for command in COMMANDS:
        sub = commands.add_parser(
            command.NAME,
            help=command.HELP,
            description=command.HELP,
            epilog=command.EXAMPLES,
            formatter_class=_Formatter,
            parents=[common],
        )
        command.add_arguments(sub)
        sub.set_defaults(run=command.run)
    return parser


_HANDLERS: list[logging.Handler] = []


def _configure_logging(debug: bool) -> None:
    logger = logging.getLogger("flapwing")
    while _HANDLERS:  # main() may run many times in one process (tests)
        logger.removeHandler(_HANDLERS.pop())
    handler = logging.StreamHandler(sys.stderr) if debug else logging.NullHandler()
    logger.addHandler(handler)
    _HANDLERS.append(handler)
    logger.setLevel(logging.DEBUG if debug else logging.WARNING)
    logger.propagate = False  # never Python's last-resort printing of MuJoCo's warnings
    # numpy's RuntimeWarnings would break the one-line contract; --debug shows them
    warnings.simplefilter("default" if debug else "ignore")


def _fail(kind: str, error: BaseException, status: int) -> int:
    message = " ".join(str(error).split()) or type(error).__name__
    print(f"flapwing: {kind}: {message}", file=sys.stderr)
    return status


def main(argv=None) -> int:
    """Run ``flapwing`` with ``argv`` (default: sys.argv[1:]); return the exit status."""
    arguments = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in arguments
    _configure_logging(debug)
    provenance.set_command(arguments)  # every report written names the command that made it
    os.environ.setdefault("MPLBACKEND", "Agg")  # figures are written to files, never shown
    try:
        args = build_parser().parse_args(argv)
        return args.run(args)
    except UsageError as error:
        return _fail("error", error, 2)
    except ParameterError as error:
        if debug:
            raise
        return _fail("error", error, 2)
    except SimulationDiverged as error:
        if debug:
            raise
        return _fail("diverged", error, 3)
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): as SIGPIPE
        sys.stdout = open(os.devnull, "w")
        return 141
    except OSError as error:  # the place given cannot be read or written (disk, permissions)
        if debug:
            raise
        place = error.filename2 or error.filename  # a rename's target, else the file
        if place is not None and error.strerror:
            error = OSError(f"{place}: {error.strerror} (cannot read or write it)")
        return _fail("error", error, 2)
    except KeyboardInterrupt:
        print("flapwing: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # a bug: one line, the traceback only with --debug
        if debug:
            raise
        return _fail("internal error (a bug; rerun with --debug for the traceback)", error, 1)


if __name__ == "__main__":
    sys.exit(main())
