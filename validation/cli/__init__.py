"""The command line ``rigid``: simulate and scenes, plot, animate and snapshot, derive, bench, compare, sweep, stability, exercise, report.

One module per command group, each with ``register(subparsers)`` that adds its commands; none imports
another's internals. Errors shared with the report live in ``validation.errors``.

A bad input exits with status 2 and one line on stderr (no traceback); ``--json`` prints one JSON document
on stdout; long work shows progress on stderr.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import EXIT_BAD_INPUT, EXIT_CHECK_FAILED, CLIError, UserError
from . import animate, bench, compare, derive, exercise, plot, report, simulate, stability, sweep

__all__ = ["main", "build_parser", "CLIError", "UserError", "EXIT_BAD_INPUT", "EXIT_CHECK_FAILED"]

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


def main(argv=None):
    from reference.scene import SceneError
    from reference.simulate import SimulationError

    from ..engines import EngineError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (SceneError, SimulationError, EngineError, UserError, OSError) as err:
        print(f"rigid {args.command}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"rigid {args.command}: interrupted", file=sys.stderr)
        return 130
