"""Errors and exit codes shared by the command line and the report, below both (neither imports the other).

A ``UserError`` is a mistake in what the user asked for (an unknown section, a bad option value), told in
one line: the command line prints it as ``rigid COMMAND: error: MESSAGE`` on stderr, with no traceback, and
exits with ``EXIT_BAD_INPUT``. Errors of the simulator itself (``reference.SceneError``,
``reference.SimulationError``) and of the engines (``validation.engines.EngineError``) are reported the same way.
"""

from __future__ import annotations

__all__ = ["UserError", "CLIError", "EngineError", "EXIT_BAD_INPUT", "EXIT_CHECK_FAILED"]

EXIT_BAD_INPUT = 2  # a bad input: one line on stderr (argparse uses 2 for usage errors too)
EXIT_CHECK_FAILED = 1  # the command ran, and a check it reports did not hold (``rigid derive``)


class UserError(Exception):
    """A user error with a one-line message."""


CLIError = UserError  # the name the command line has always exported


class EngineError(ValueError):
    """A scene, option or setting that an engine adapter cannot represent (one-line message).

    Defined here, below the engines, the command line and the report; ``validation.engines.EngineError``
    is the same class.
    """
