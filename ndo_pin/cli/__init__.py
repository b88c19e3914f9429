"""The command line: ``python -m ndo_pin COMMAND ...`` (the top layer; nothing imports it).

Adding a command takes one line in ``COMMANDS`` and one module ``ndo_pin/cli/<name>.py``
with a docstring (its first line is the command's help), ``add_arguments(parser)`` and
``run(args) -> int``. ``main`` imports every module in ``COMMANDS`` to build the parser, so
a command module imports its library code inside ``run``, where the work starts.

The error contract of every command: bad arguments, and an unusable output folder, are
refused before any work with one line on stderr (``python -m ndo_pin CMD: error: ...``,
saying what was wrong and what is expected) and exit status 2; so is any ``NdoError`` or
``OSError`` a command raises (warnings are held back then; after a command that succeeded
they follow its output, one line each). Argument types and ``fail`` are in ``ndo_pin.cli.args``.

Interrupts: Ctrl-C (SIGINT) and SIGTERM both unwind the command like an exception, so what
it cleans up in ``finally`` (staging folders, worker processes) is cleaned up; the command
prints one line and exits with 130 (SIGINT) or 143 (SIGTERM).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
import warnings
from typing import NoReturn

from ndo_pin.errors import NdoError
from ndo_pin.solvers import is_panic

__all__ = ["COMMANDS", "DefaultsFormatter", "OneLineParser", "Terminated", "build_parser", "main"]

PROG = "python -m ndo_pin"
DESCRIPTION = (
    "Disturbance observers for robot manipulators: reproduce the paper, demo, bench, estimate"
    " from a robot's log, identify from free motion, robustness study, live: the observer in"
    " a robot's 1 kHz loop (a Franka through franky, or franky-sim); calibrate the drive gains"
    " of an arm that measures current."
)

COMMANDS: dict[str, str] = {  # command -> module; keep sorted
    "bench": "ndo_pin.cli.bench",
    "calibrate": "ndo_pin.cli.calibrate",
    "demo": "ndo_pin.cli.demo",
    "estimate": "ndo_pin.cli.estimate",
    "identify": "ndo_pin.cli.identify",
    "live": "ndo_pin.cli.live",
    "reproduce": "ndo_pin.cli.reproduce",
    "study": "ndo_pin.cli.study",
}


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line (no usage block) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG CMD: error: message (see --help)`` on stderr and exit with 2."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that ends every option's text with ``(default: X)`` when it has a default (not
    None or False) and its text does not state one already."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            not action.option_strings
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or (isinstance(default, list | tuple) and not default)
            or "default" in text
        ):
            return text
        shown = " ".join(map(str, default)) if isinstance(default, list | tuple) else default
        return f"{text} (default: {str(shown).replace('%', '%%')})"


def build_parser() -> OneLineParser:
    """The parser of every command in ``COMMANDS``."""
    from ndo_pin import __version__

    parser = OneLineParser(prog=PROG, description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"ndo_pin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module_name in COMMANDS.items():
        module = importlib.import_module(module_name)
        doc = (module.__doc__ or name).strip()
        doc = doc.replace("``", "")  # reST literals read badly in a terminal
        command = sub.add_parser(
            name, help=doc.splitlines()[0], description=doc, formatter_class=DefaultsFormatter
        )
        command.set_defaults(run=module.run)
        module.add_arguments(command)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the command is (a KeyboardInterrupt, so it unwinds the same way)."""


def _terminate(signum, frame) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command, return its exit status.

    Returns:
        The command's status; 2 for bad input (one line on stderr, no traceback); 130
        when interrupted with Ctrl-C.
    """
    args = build_parser().parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    # Warnings wait until the command is done: after an error, its line is the only one.
    with warnings.catch_warnings(record=True) as caught:
        try:
            status = int(args.run(args) or 0)
        except (NdoError, OSError) as exc:  # OSError: what the file system or network refused
            print(f"{PROG} {args.command}: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except Terminated:
            print(f"{PROG} {args.command}: terminated", file=sys.stderr)
            return 143
        except KeyboardInterrupt:
            print(f"{PROG} {args.command}: interrupted", file=sys.stderr)
            return 130
        except BaseException as exc:  # a Rust panic (PyO3) escapes ``except Exception``
            if not is_panic(exc):
                raise
            print(f"{PROG} {args.command}: error: a solver panicked: {_one_line(exc)}",
                  file=sys.stderr)  # fmt: skip
            return 2
        finally:
            if main_thread:
                signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
    for warning in caught:
        print(f"{PROG} {args.command}: warning: {_one_line(warning.message)}", file=sys.stderr)
    return status


def _one_line(message: object) -> str:
    return " ".join(str(message).split())  # whatever the message holds
