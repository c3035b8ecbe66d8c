"""Where a result was made: the commit and the machine, for the report's header, results.json and the engine
baselines (``compare.save_baseline``), so that a report pairs with a baseline.

    commit()        "b3cfa9a", or "b3cfa9a (with uncommitted changes)", or "unknown" outside a checkout
    machine()       {"system", "architecture", "processor", "cpus"}
    machine_line()  "Linux 6.1 x86_64, AMD EPYC, 2 CPUs"
"""

from __future__ import annotations

import os
import platform
import subprocess

from .timing import cpu_model

__all__ = ["REPOSITORY", "commit", "machine", "machine_line"]

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # validation/ → the checkout's root


def _git(*args):
    """stdout of a read-only git command in the repository, or None (no git, not a checkout, an error)."""
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}  # `git status` must not refresh (write) the index
    try:
        done = subprocess.run(["git", "-C", REPOSITORY, *args], capture_output=True, text=True, timeout=10, env=env)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def commit():
    """The commit the report was made from: ``git rev-parse --short HEAD``, with " (with uncommitted changes)"
    when tracked files differ from it; "unknown" outside a git checkout."""
    head = _git("rev-parse", "--short", "HEAD")
    if not head:
        return "unknown"
    changes = _git("status", "--porcelain", "--untracked-files=no")
    return head + (" (with uncommitted changes)" if changes else "")


def machine():
    """The machine a report ran on: operating system, architecture, CPU model and count (timings depend on it)."""
    return {"system": f"{platform.system()} {platform.release()}", "architecture": platform.machine() or "unknown",
            "processor": cpu_model(), "cpus": os.cpu_count() or 1}


def machine_line(m=None):
    """One line for a header: "Linux 6.1 x86_64, AMD EPYC, 2 CPUs"."""
    m = machine() if m is None else m
    return f"{m['system']} {m['architecture']}, {m['processor']}, {m['cpus']} CPU" + ("" if m["cpus"] == 1 else "s")
