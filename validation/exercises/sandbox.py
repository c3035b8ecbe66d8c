"""Checking a student's file in a child process with a time and a memory limit, never in the checker's own.

``check_file(name, path, function)`` starts ``python -m validation.exercises.worker``, which loads the file
and runs the exercise's properties one by one, answering a line per property. This process waits for each
answer at most ``time_limit`` seconds: a function that does not return is killed and reported as "timed
out", and the properties after it as "not run" (they would only wait as long again). A child that dies (a
segfault, ``os._exit``) is reported as "crashed" for the property it was on, and a fresh child goes on with
the rest. In the child, RLIMIT_AS bounds the memory, so an allocation without bound raises MemoryError
there ("out of memory"), and SystemExit from ``sys.exit`` is caught like any exception.

What this does not protect against (see docs/instructors.md): the file runs with the grader's user rights,
so it can read and write the grader's files, use the network and start processes. Run untrusted submissions
in a container or a throw-away account; the limits here keep a grading run going, they are not a security
boundary.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time

from . import ExerciseError, get
from .core import CRASHED, NOT_RUN, NOT_STARTED, PASSED, TIMED_OUT

__all__ = ["check_file", "TIME_LIMIT", "MEMORY_LIMIT", "parse_target"]

# Per property, seconds: the reference takes under 4 s for the slowest property (derivative's, 60 inputs of
# up to three bodies, on a loaded 2-core machine); 20 s leaves a slow but correct student function room.
TIME_LIMIT = 20.0
# Address space the student's code may add to the checker's own, bytes: the exercises' inputs are a few
# vectors, so any correct function needs kilobytes; 512 MB stops a runaway allocation long before the machine
# swaps.
MEMORY_LIMIT = 512 * 2**20
LOADING = "<loading the file>"  # what the child is doing between its "loading" and its first "start"
# Startup of a child (Python, numpy, hypothesis, the reference) until it says it is loading the file, seconds.
STARTUP = 30.0


def parse_target(target):
    """"FILE.py" or "FILE.py:FUNCTION" -> (path, function or None)."""
    if ":" in target and not os.path.exists(target):
        path, function = target.rsplit(":", 1)
        return path, (function or None)
    return target, None


def check_file(name, path, function=None, time_limit=TIME_LIMIT, memory_limit=MEMORY_LIMIT, max_examples=None):
    """The verdict on ``function`` (default: the exercise's name) in the student's file ``path``:
    {"exercise", "file", "function", "status", "passed", "properties": [result, …]} (see core.check_property)."""
    exercise = get(name)
    function = function or exercise.name
    if not os.path.isfile(path):
        raise ExerciseError(f"{path}: no such file")
    if not path.endswith(".py"):
        raise ExerciseError(f"{path}: not a Python file (.py)")
    says = {p.name: p.says for p in exercise.properties}
    results = {}
    remaining = list(says)
    while remaining:
        request = {"exercise": name, "file": os.path.abspath(path), "function": function, "properties": remaining,
                   "memory_limit": memory_limit}
        if max_examples is not None:
            request["max_examples"] = max_examples
        outcome = _run_child(request, time_limit)
        for result in outcome["results"]:
            results[result["property"]] = result
        if outcome["load_error"] is not None:
            status, detail = outcome["load_error"]
            for prop in remaining:
                if prop not in results:
                    results[prop] = _result(prop, says[prop], CRASHED if status != NOT_STARTED else status, detail)
            break
        current = outcome["current"]
        if current == LOADING and outcome["ended"] in ("timeout", "died"):  # the file's own top level
            how = (f"did not finish within {time_limit:g} s" if outcome["ended"] == "timeout"
                   else f"ended the process ({outcome['how']})")
            for prop in remaining:
                results[prop] = _result(prop, says[prop], TIMED_OUT if outcome["ended"] == "timeout" else CRASHED,
                                        f"loading the file {how}")
            break
        if outcome["ended"] == "timeout":
            results[current] = _result(current, says[current], TIMED_OUT,
                                       f"the function did not return within {time_limit:g} s (an endless loop?)",
                                       hint="look for a loop whose condition never becomes false")
            for prop in remaining:
                if prop not in results:
                    results[prop] = _result(prop, says[prop], NOT_RUN,
                                            "not run: the function did not return in an earlier property")
            break
        if outcome["ended"] == "died" and current is not None:
            results[current] = _result(current, says[current], CRASHED,
                                       f"the checking process died ({outcome['how']}) while the function ran")
        elif outcome["ended"] == "died":  # before its first property: nothing to blame the student's code for
            raise ExerciseError(f"the checker's child process failed to start ({outcome['how']})")
        remaining = [p for p in remaining if p not in results]
    ordered = [results[p] for p in says]
    statuses = [r["status"] for r in ordered]
    if all(s == NOT_STARTED for s in statuses):
        status = NOT_STARTED
    else:
        status = next((s for s in statuses if s != PASSED), PASSED)
    return {"exercise": name, "file": path, "function": function, "status": status, "passed": status == PASSED,
            "properties": ordered}


def _result(prop, says, status, detail, hint=""):
    return {"property": prop, "says": says, "status": status, "call": "", "expected": "", "received": "",
            "tolerance": None, "error": None, "largest_error": None, "hint": hint, "mistake": None, "detail": detail}


def _run_child(request, time_limit):
    """Run one child until it has answered every property asked, timed out or died."""
    env = dict(os.environ, PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1", OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "validation.exercises.worker"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env,
                            cwd=os.path.dirname(request["file"]) or ".", start_new_session=True)
    proc.stdin.write(json.dumps(request).encode())
    proc.stdin.close()
    outcome = {"results": [], "load_error": None, "current": None, "ended": "done", "how": ""}
    selector = selectors.DefaultSelector()
    selector.register(proc.stdout, selectors.EVENT_READ)
    buffer = b""
    deadline = time.monotonic() + STARTUP + time_limit
    try:
        while True:
            wait = deadline - time.monotonic()
            if wait <= 0 or not selector.select(timeout=wait):
                outcome["ended"] = "timeout"
                break
            chunk = os.read(proc.stdout.fileno(), 65536)
            if not chunk:
                code = proc.wait()
                if outcome["current"] is not None or outcome["load_error"] is None and code != 0:
                    outcome["ended"] = "died"
                    outcome["how"] = (f"killed by signal {signal.Signals(-code).name}" if code < 0
                                      else f"exit code {code}")
                break
            buffer += chunk
            *lines, buffer = buffer.split(b"\n")
            for line in lines:
                message = json.loads(line)
                if message["event"] == "loading":  # the checker is up: the file's own code gets the time limit
                    outcome["current"] = LOADING
                    deadline = time.monotonic() + time_limit
                elif message["event"] == "start":
                    outcome["current"] = message["property"]
                    deadline = time.monotonic() + time_limit
                elif message["event"] == "result":
                    outcome["results"].append(message["result"])
                    outcome["current"] = None
                elif message["event"] == "load-error":
                    outcome["load_error"] = (message["status"], message["detail"])
    finally:
        selector.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        proc.stdout.close()
    return outcome
