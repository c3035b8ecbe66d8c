"""The checker's child process: loads a student's file and checks one exercise's properties on its function.

Run by ``sandbox.check_file`` as ``python -m validation.exercises.worker`` with a JSON request on stdin
({"exercise", "file", "function", "properties", "memory_limit", "max_examples"}); it answers with JSON
lines on the stdout it was started with — {"event": "loading"}, then {"event": "start", "property"} and
{"event": "result", "result"} per property, or {"event": "load-error", "status", "detail"} — and the student's own prints go to stderr, so they cannot
garble the answer. The memory limit (RLIMIT_AS) is set after the checker's imports and before the student's
file is loaded; the parent enforces the time limit by killing this process.
"""

from __future__ import annotations

import importlib.util
import json
import os
import sys


def _protocol():
    """A private copy of stdout for the answers; fd 1 (and sys.stdout) then point at stderr."""
    fd = os.dup(1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    return os.fdopen(fd, "w", buffering=1, encoding="utf-8")


def _limit_memory(extra_bytes):
    """Allow ``extra_bytes`` of address space beyond what the checker itself has mapped by now."""
    import resource

    with open("/proc/self/statm") as f:
        mapped = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    limit = mapped + int(extra_bytes)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _load(path, function):
    """The student's function, or (status, detail) saying why it cannot be had."""
    from .core import CRASHED, student_frames

    spec = importlib.util.spec_from_file_location("submission", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as err:
        return None, (CRASHED, f"the file does not parse: {err.msg} (line {err.lineno})")
    except BaseException as err:  # noqa: BLE001 — a student's file may raise anything, sys.exit included
        return None, (CRASHED, f"loading the file raised {type(err).__name__}: {err}\n{student_frames(err, path)}".rstrip())
    impl = getattr(module, function, None)
    if not callable(impl):
        return None, ("not found", f"{os.path.basename(path)} has no function {function!r}")
    return impl, None


def main():
    out = _protocol()
    request = json.loads(sys.stdin.read())
    from . import get
    from .core import check_property

    exercise = get(request["exercise"])
    path = os.path.abspath(request["file"])
    wanted = request.get("properties") or [p.name for p in exercise.properties]
    if request.get("memory_limit"):
        _limit_memory(request["memory_limit"])
    out.write(json.dumps({"event": "loading"}) + "\n")
    impl, failure = _load(path, request.get("function") or exercise.name)
    if failure is not None:
        out.write(json.dumps({"event": "load-error", "status": failure[0], "detail": failure[1]}) + "\n")
        return 0
    for prop in exercise.properties:
        if prop.name not in wanted:
            continue
        out.write(json.dumps({"event": "start", "property": prop.name}) + "\n")
        result = check_property(exercise, prop, impl, path=path, max_examples=request.get("max_examples", 60))
        out.write(json.dumps({"event": "result", "result": result}, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
