"""The command line ``rigid``: simulate and scenes, plot, animate and snapshot, derive, bench, compare, sweep, stability, exercise, report.

One module per command group, each with ``register(subparsers)`` that adds its commands; none imports
another's internals. Errors shared with the report live in ``validation.errors``.

A bad input exits with status 2 and one line on stderr (no traceback); a warning of the simulator to the
user (``reference.scene.RestingSpeedWarning``) is one line on stderr too; ``--json`` prints one JSON document
on stdout; long work shows progress on stderr.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from ..errors import EXIT_BAD_INPUT, EXIT_CHECK_FAILED, CLIError, UserError
from . import animate, bench, compare, derive, exercise, plot, report, simulate, stability, sweep

__all__ = ["main", "console_main", "build_parser", "CLIError", "UserError", "EXIT_BAD_INPUT", "EXIT_CHECK_FAILED"]

COMMAND_GROUPS = (simulate, plot, animate, derive, bench, compare, sweep, stability, exercise, report)  # in the order `rigid --help` lists them


class _OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (exit 2), like every other bad input."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser():
    parser = _OneLineParser(prog="rigid", description="Rigid-body reference simulator and validation suite")
    sub = parser.add_subparsers(dest="command", required=True)
    for group in COMMAND_GROUPS:
        group.register(sub)
    return parser


def console_main():
    """The ``rigid`` command (and ``python -m validation.cli``): BLAS on one thread unless ``RIGID_BLAS_THREADS``
    says otherwise (``validation.parallel.pin_blas_threads_for_cli``), then ``main``. ``main`` itself leaves the
    BLAS threads alone, so a program or test that calls it keeps its own."""
    from ..parallel import pin_blas_threads_for_cli

    try:
        pin_blas_threads_for_cli()
    except ValueError as err:
        print(f"rigid: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return main()


def main(argv=None):
    from reference.scene import SceneError
    from reference.simulate import SimulationError

    from ..engines import EngineError

    parser = build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings():  # restores the warning machinery when the command ends
        warnings.showwarning = _one_line_warnings(args.command, warnings.showwarning)
        try:
            return args.func(args)
        except (SceneError, SimulationError, EngineError, UserError, OSError) as err:
            print(f"rigid {args.command}: error: {err}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except KeyboardInterrupt:
            print(f"rigid {args.command}: interrupted", file=sys.stderr)
            return 130


def _one_line_warnings(command, show):
    """A ``warnings.showwarning`` that prints the simulator's warnings to the user (``RestingSpeedWarning``)
    as one line on stderr, ``rigid COMMAND: warning: MESSAGE``, each message once, and passes every other
    warning on to ``show`` (Python's own display, for programmers)."""
    from reference.scene import RestingSpeedWarning

    shown = set()

    def showwarning(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, RestingSpeedWarning):
            return show(message, category, filename, lineno, file, line)
        if str(message) not in shown:
            shown.add(str(message))
            print(f"rigid {command}: warning: {message}", file=sys.stderr)

    return showwarning
