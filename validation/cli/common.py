"""What several command groups share: the options of commands that run independent tasks."""

from __future__ import annotations

from ..errors import UserError

__all__ = ["add_parallel_arguments", "check_parallel_arguments", "check_writable"]


def add_parallel_arguments(parser):
    """--jobs N and --scheduler ADDRESS, shared by the commands that run independent tasks."""
    parser.add_argument("--jobs", type=int, default=None,
                        help="worker processes for independent runs (default: the number of cores; 1: here)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="send the runs to a Dask cluster at ADDRESS instead (needs the extra 'cluster')")


def check_parallel_arguments(args):
    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be a whole number >= 1, got {args.jobs}")


def check_writable(out):
    """UserError unless a file can be created beside ``out`` (checked before the work, not after it)."""
    import os
    import tempfile

    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise UserError(f"--out {out}: cannot write there, no such folder {folder}")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, suffix=".probe")
    except OSError as err:
        raise UserError(f"--out {out}: cannot write in {folder} ({err.strerror})") from None
    os.close(fd)
    os.unlink(probe)
