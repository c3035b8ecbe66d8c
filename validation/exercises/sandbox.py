"""Checking a student's file with its function in a child process, never in the checker's own.

``check_file(name, path, function)`` starts ``python -I -m validation.exercises.worker``, which loads the file
and then only calls the function on the inputs this process sends, answering with the output. The
properties, the comparisons, the hints and the verdict are all computed here, so nothing the student's code
does in its process — patching numpy, writing on the answer channel — can make a wrong function pass.

Limits: each property may take ``time_limit`` seconds of calls; a call still running then is killed with
the child's whole process group and the property is "timed out", the ones after it "not run" (they would
wait as long again). In the child, RLIMIT_AS bounds the memory, so an allocation without bound raises
MemoryError there ("out of memory"); ``sys.exit`` raises SystemExit, caught like any exception. A child that
dies (``os._exit``, a segfault) makes the property "crashed", and the next property gets a fresh child.

What this does not protect against (docs/instructors.md): the file runs with the grader's user rights, so it
can read and write the grader's files, use the network, start processes, and import the reference's
solution. Run untrusted submissions in a container or a throw-away account; the limits here keep a grading
run going and its verdicts honest, they are not a security boundary.
"""

from __future__ import annotations

import builtins
import os
import selectors
import signal
import subprocess
import sys
import time

from . import ExerciseError, get
from .core import (
    CRASHED, MUTATION_HINT, NOT_RUN, NOT_STARTED, PASSED, TIMED_OUT, BadOutput, Crash, NotStarted, TimedOut, Wrong,
)
from .wire import MAX_LINE, decode, dumps, encode, loads

__all__ = ["check_file", "TIME_LIMIT", "MEMORY_LIMIT", "parse_target"]

# Per property, seconds of the function's calls: the reference needs well under a second for any property;
# 20 s leaves a slow but correct student function room.
TIME_LIMIT = 20.0
# Address space the student's code may add to the checker's own, bytes: the exercises' inputs are a few
# vectors, so any correct function needs kilobytes; 512 MB stops a runaway allocation long before the machine
# swaps.
MEMORY_LIMIT = 512 * 2**20
# Startup of a child (Python, numpy, the reference) until it says it is loading the file, seconds.
STARTUP = 30.0


def parse_target(target):
    """"FILE.py" or "FILE.py:FUNCTION" -> (path, function or None)."""
    if ":" in target and not os.path.exists(target):
        path, function = target.rsplit(":", 1)
        return path, (function or None)
    return target, None


class _ChildDied(Exception):
    """The child process ended while a call was running (os._exit, a signal, a garbled answer)."""


class _Child:
    """One child process with the student's function loaded, answering calls."""

    def __init__(self, name, path, function, memory_limit, time_limit):
        self.request = {"exercise": name, "file": os.path.abspath(path), "function": function,
                        "memory_limit": memory_limit}
        self.time_limit = time_limit
        self.proc = None
        self.buffer = b""

    def start(self):
        """Start it and load the file: None when ready, else (status, detail) for every property."""
        env = dict(os.environ, PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1", OMP_NUM_THREADS="1",
                   OPENBLAS_NUM_THREADS="1")
        self.proc = subprocess.Popen([sys.executable, "-I", "-m", "validation.exercises.worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env,
                                     cwd=os.path.dirname(self.request["file"]) or ".", start_new_session=True)
        self._send(self.request)
        deadline = time.monotonic() + STARTUP
        while True:
            try:
                message = self._receive(deadline)
            except TimedOut:
                self.close()
                return TIMED_OUT, f"loading the file did not finish within {self.time_limit:g} s"
            except _ChildDied as died:
                self.close()
                return CRASHED, f"loading the file ended the checking process ({died})"
            event = message.get("event")
            if event == "loading":
                deadline = time.monotonic() + self.time_limit  # the file's own top level gets the time limit
            elif event == "ready":
                return None
            elif event == "load-error":
                self.close()
                return message.get("status", CRASHED), str(message.get("detail", ""))

    def call(self, args, deadline):
        """The child's reply to one call (a dict), or TimedOut / _ChildDied."""
        try:
            self._send({"args": [encode(a) for a in args]})
        except (BrokenPipeError, OSError):
            raise _ChildDied(self._how()) from None
        return self._receive(deadline)

    def _send(self, message):
        self.proc.stdin.write(dumps(message).encode())
        self.proc.stdin.flush()

    def _receive(self, deadline):
        selector = selectors.DefaultSelector()
        selector.register(self.proc.stdout, selectors.EVENT_READ)
        try:
            while b"\n" not in self.buffer:
                wait = deadline - time.monotonic()
                if wait <= 0 or not selector.select(timeout=wait):
                    self.close()
                    raise TimedOut()
                chunk = os.read(self.proc.stdout.fileno(), 1 << 20)
                if not chunk:
                    raise _ChildDied(self._how())
                self.buffer += chunk
                if len(self.buffer) > MAX_LINE:
                    self.close()
                    raise _ChildDied(f"an answer of more than {MAX_LINE} bytes")
        finally:
            selector.close()
        line, self.buffer = self.buffer.split(b"\n", 1)
        try:
            message = loads(line)
        except ValueError:
            self.close()
            raise _ChildDied("it wrote something that is not an answer on the checker's channel") from None
        if not isinstance(message, dict):
            self.close()
            raise _ChildDied("it wrote something that is not an answer on the checker's channel")
        return message

    def _how(self):
        code = self.proc.wait()
        self.close()
        return f"killed by signal {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"

    def close(self):
        if self.proc is None or self.proc.stdin.closed:
            return
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)  # the whole group: threads, forks and all
        except ProcessLookupError:
            pass
        self.proc.wait()
        for stream in (self.proc.stdin, self.proc.stdout):
            try:
                stream.close()
            except OSError:
                pass


_REMOTE_TYPES = {}


def _exception(kind, message):
    """An exception of the type the child named: the builtin one, or a stand-in class of that name."""
    cls = getattr(builtins, kind, None)
    if not (isinstance(cls, type) and issubclass(cls, BaseException)):
        cls = _REMOTE_TYPES.setdefault(kind, type(kind, (Exception,), {}))
    try:
        return cls(message)
    except Exception:  # noqa: BLE001 — an exception type with another signature
        return _REMOTE_TYPES.setdefault(kind, type(kind, (Exception,), {}))(message)


class _Remote:
    """The student's function as a callable here: each call goes to the child and comes back as data."""

    def __init__(self, child, time_limit):
        self.child, self.time_limit = child, time_limit
        self.deadline = None
        self.failure = None  # a death or a timeout: every later call of this property fails the same way
        self.answered = False

    def start_property(self):
        self.deadline = time.monotonic() + self.time_limit
        self.failure = None

    def __call__(self, *args):
        if self.failure is not None:
            raise self.failure
        try:
            reply = self.child.call(args, self.deadline)
        except TimedOut as err:
            self.failure = err
            raise
        except _ChildDied as died:
            self.failure = Crash(RuntimeError(f"the checking process died ({died}) while the function ran"), "")
            raise self.failure from None
        if "value" in reply:
            self.answered = True
            return decode(reply["value"])
        if "not_started" in reply:
            if self.answered:  # it answered other inputs: a branch left unwritten is a crash, not a stub
                raise Crash(NotImplementedError("raised NotImplementedError for this input"), "")
            raise NotStarted()
        if "error" in reply:
            error = reply["error"]
            raise Crash(_exception(str(error.get("type")), str(error.get("message", ""))), str(error.get("frames", "")))
        if "mutated" in reply:
            names = ", ".join(f"`{n}`" for n in reply["mutated"])
            raise Wrong(f"the function changed its input {names} in place", "", "", hint=MUTATION_HINT)
        if "bad_output" in reply:
            raise BadOutput(str(reply["bad_output"]))
        raise Crash(RuntimeError("the checking process gave an answer the checker does not know"), "")


def check_file(name, path, function=None, time_limit=TIME_LIMIT, memory_limit=MEMORY_LIMIT, max_examples=None):
    """The verdict on ``function`` (default: the exercise's name) in the student's file ``path``:
    {"exercise", "file", "function", "status", "passed", "properties": [result, …]} (see core.check_property)."""
    from .core import MAX_EXAMPLES, check_property, verdict_status

    exercise = get(name)
    function = function or exercise.name
    if not os.path.isfile(path):
        raise ExerciseError(f"{path}: no such file")
    if not path.endswith(".py"):
        raise ExerciseError(f"{path}: not a Python file (.py)")
    results = []
    child = None
    try:
        for k, prop in enumerate(exercise.properties):
            if child is None:
                child = _Child(name, path, function, memory_limit, time_limit)
                failure = child.start()
                if failure is not None:
                    status, detail = failure
                    results += [_result(p, CRASHED if status not in (NOT_STARTED, TIMED_OUT) else status, detail)
                                for p in exercise.properties[k:]]
                    break
                remote = _Remote(child, time_limit)
            remote.start_property()
            result = check_property(exercise, prop, remote, path=os.path.abspath(path),
                                    max_examples=max_examples or MAX_EXAMPLES)
            results.append(result)
            if result["status"] == TIMED_OUT:
                results += [_result(p, NOT_RUN, "not run: the function did not return in an earlier property")
                            for p in exercise.properties[k + 1:]]
                break
            if remote.failure is not None:  # the child is gone: the next property starts a fresh one
                child.close()
                child = None
    finally:
        if child is not None:
            try:
                child._send({"quit": True})
            except (OSError, ValueError):  # already closed (killed after a timeout)
                pass
            child.close()
    status = verdict_status(results)
    return {"exercise": name, "file": path, "function": function, "status": status, "passed": status == PASSED,
            "properties": results}


def _result(prop, status, detail, hint=""):
    return {"property": prop.name, "says": prop.says, "status": status, "call": "", "expected": "", "received": "",
            "quantity": "", "received_as": "", "tolerance": None, "error": None, "largest_error": None, "hint": hint,
            "mistake": None, "detail": detail}
