"""The checker's child process: loads a student's file and calls its function on the inputs it is sent.

Started by ``sandbox`` as ``python -I -m validation.exercises.worker`` (isolated: neither the working
directory nor PYTHONPATH is on the import path, so a student's ``numpy.py`` or ``copy.py`` cannot replace
the checker's modules). It reads JSON lines on stdin — first {"exercise", "file", "function",
"memory_limit"}, then {"args": [...]} per call and {"quit": true} — and answers on a private copy of the
stdout it was started with: {"event": "loading"}, {"event": "ready"} or {"event": "load-error", "status",
"detail"}, then per call one of {"value"}, {"not_started"}, {"error": {"type", "message", "frames"}},
{"mutated": [names]}, {"bad_output": message}. The student's prints go to stderr.

Only outputs cross: the properties, the comparisons and the verdict are computed by the parent, so nothing
the function does in here (patching numpy, writing on the answer channel) can turn a wrong answer into a
passed property — at most into a crash or garbage, which the parent reports as such.
"""

from __future__ import annotations

import importlib.util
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
        return None, (CRASHED, f"{os.path.basename(path)} has no function {function!r}")
    return impl, None


def _call(exercise, impl, args, path):
    """One call of the student's function: its output, read as the exercise reads it, or what went wrong."""
    from .core import BadOutput, student_frames
    from .wire import encode

    before = [encode(a) for a in args]
    try:
        out = impl(*args)
    except NotImplementedError:
        return {"not_started": True}
    except BaseException as err:  # noqa: BLE001 — SystemExit, KeyboardInterrupt, MemoryError: the student's
        return {"error": {"type": type(err).__name__, "message": str(err)[:2000],
                          "frames": student_frames(err, path)[-4000:]}}
    try:
        changed = [name for name, b, a in zip(exercise.parameters, before, (encode(x) for x in args)) if a != b]
    except Exception:  # noqa: BLE001 — an input turned into something that is not data
        changed = ["(an input)"]
    if changed:
        return {"mutated": changed}
    try:
        return {"value": encode(exercise.read(out))}
    except BadOutput as err:
        return {"bad_output": str(err)}
    except BaseException as err:  # noqa: BLE001 — an __array__ that raises, 10**400, …
        return {"bad_output": f"reading the result raised {type(err).__name__}: {str(err)[:500]}"}


def main():
    out = _protocol()
    from . import get
    from .wire import decode, dumps, loads

    request = loads(sys.stdin.readline())
    exercise = get(request["exercise"])
    path = os.path.abspath(request["file"])
    if request.get("memory_limit"):
        _limit_memory(request["memory_limit"])
    sys.path.append(os.path.dirname(path))  # the student's own helper modules, after everything of ours
    out.write(dumps({"event": "loading"}))
    impl, failure = _load(path, request.get("function") or exercise.name)
    if failure is not None:
        out.write(dumps({"event": "load-error", "status": failure[0], "detail": failure[1]}))
        return 0
    out.write(dumps({"event": "ready"}))
    for line in sys.stdin:
        command = loads(line)
        if command.get("quit"):
            break
        args = decode(command["args"])
        try:
            reply = _call(exercise, impl, tuple(args), path)
            text = dumps(reply)
        except Exception as err:  # noqa: BLE001 — a value that does not encode
            text = dumps({"bad_output": f"the result cannot be read as numbers ({type(err).__name__}: {err})"})
        out.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
