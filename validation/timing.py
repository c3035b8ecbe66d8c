"""How every benchmark here takes its wall times: the minimum of repeats after a warm-up, with the spread.

The minimum is the run least disturbed by the machine (timing noise only ever adds), as
DifferentialEquations.jl's work-precision diagrams take it; the spread (slowest run) and the number of runs
travel with it, so a reader sees how much the machine moved the figure. Figures are printed, never asserted
by a test. ``machine()`` says where they were taken.
"""

from __future__ import annotations

import math
import os
import platform
import time
from dataclasses import dataclass

__all__ = ["timed_min", "timed_runs", "interleaved_min", "interleaved_runs", "Timing", "format_seconds", "machine", "machine_line", "cpu_model",
           "LONG_RUN", "ONCE_ABOVE"]

LONG_RUN = 0.5  # s: a warm-up this long is itself the measurement (see ``timed_min``)
# s: the report's one rule for how often a run is timed (its collisions, friction, free-flight, engines tables and
# its work-precision sweeps): a run of at most ONCE_ABOVE s is the minimum of at least two timed runs, with the
# spread; a longer one is timed once, its only run the figure, where the run-to-run noise (a few per cent on this
# machine) is a small part of it. At 3 s the second runs of the 1–3 s runs cost ~65 s of a report that must stay
# under 10 minutes (from the runs and seconds of the 25 December 2026 report's rows), for figures whose noise is
# a few per cent.
ONCE_ABOVE = 1.0


@dataclass(frozen=True)
class Timing:
    """Wall times of one measurement, s: the minimum (the figure), the slowest run, and how many were timed."""

    min: float
    max: float
    runs: int

    def __str__(self):
        return format_seconds(self)


def _ms(seconds):
    return f"{seconds * 1e3:.3g} ms" if seconds < 1.0 else f"{seconds:.3g} s"


def format_seconds(timing):
    """"min 12.3 ms, spread 12.3–14.1 ms over 5 runs" (one run: "12.3 ms, 1 run")."""
    if timing.runs <= 1:
        return f"{_ms(timing.min)}, 1 run"
    unit, scale = ("ms", 1e3) if timing.max < 1.0 else ("s", 1.0)
    return (f"min {_ms(timing.min)}, spread {timing.min * scale:.3g}–{timing.max * scale:.3g} {unit} "
            f"over {timing.runs} runs")


def timed_runs(run, repeats, budget=math.inf, long_run=LONG_RUN, at_least=1, once_over=math.inf):
    """(result, ``Timing``) of up to ``repeats`` timed runs after one untimed warm-up.

    A warm-up longer than ``long_run`` is itself a measurement (the first-call costs a warm-up is for, imports,
    caches, compiling a model, are then far below the run-to-run noise). No further run starts once the runs
    timed so far and one more of the fastest would pass ``budget`` seconds, unless fewer than ``at_least`` are
    timed: a run of several seconds is timed ``at_least`` times, where its noise is a small part of it. A run
    over ``once_over`` seconds is never repeated (its first timed run is the figure). ``Timing.runs`` says how
    many it had.
    """
    start = time.perf_counter()
    result = run()
    first = time.perf_counter() - start
    times = [first] if first > long_run else []

    def another():
        if len(times) >= repeats or (times and min(times) > once_over):
            return False
        return len(times) < max(at_least, 1) or sum(times) + min(times) <= budget

    while another():
        start = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - start)
    return result, Timing(min(times), max(times), len(times))


def timed_min(run, repeats):
    """(result, minimum wall time over ``repeats`` timed runs after one untimed warm-up).

    A warm-up longer than LONG_RUN is itself the measurement (and the only run): the first-call costs a
    warm-up is for (imports, caches, compiling a model) are then far below the run-to-run noise.
    """
    start = time.perf_counter()
    result = run()
    first = time.perf_counter() - start
    if first > LONG_RUN:
        return result, first
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return result, best


def interleaved_runs(runs, repeats, progress=None):
    """{label: ``Timing``} of the callables in ``runs`` ({label: run}), each warmed up once, then timed in
    ``repeats`` rounds that take every run in turn: a slow spell of the machine hits all of them alike. Each
    Timing is the minimum over the rounds (the figure), the slowest round (the spread) and the number of rounds."""
    for label, run in runs.items():
        if progress:
            progress(f"{label}: warm-up")
        run()
    times = {label: [] for label in runs}
    for round_ in range(repeats):
        for label, run in runs.items():
            if progress:
                progress(f"{label}, round {round_ + 1}/{repeats}")
            start = time.perf_counter()
            run()
            times[label].append(time.perf_counter() - start)
    return {label: Timing(min(t), max(t), len(t)) if t else Timing(math.inf, math.inf, 0)
            for label, t in times.items()}


def interleaved_min(runs, repeats, progress=None):
    """{label: minimum wall time} of ``interleaved_runs`` (the figure alone, without its spread)."""
    return {label: t.min for label, t in interleaved_runs(runs, repeats, progress).items()}



def cpu_model():
    """The CPU's model name (/proc/cpuinfo on Linux, sysctl on macOS, else platform.processor()), or "unknown"."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    if platform.system() == "Darwin":
        import subprocess

        try:
            done = subprocess.run(["sysctl", "-n", "machdep.cpu.brand_string"], capture_output=True, text=True,
                                  timeout=10)
            if done.returncode == 0 and done.stdout.strip():
                return done.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return platform.processor() or platform.machine() or "unknown"


def machine():
    """Where the timings were taken: {"cpus", "cpu", "system", "python", "load"} (load: the 1, 5 and 15 min
    load averages when the timings began, None where the system has none)."""
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except (OSError, AttributeError):
        load = None
    return {"cpus": os.cpu_count(), "cpu": cpu_model(), "system": f"{platform.system()} {platform.release()}",
            "python": platform.python_version(), "load": load}


def machine_line(m=None):
    """One sentence for a report: the CPU count and model, the system, and that the machine may have been
    loaded (its load average when the timings began)."""
    m = m or machine()
    load = "" if m["load"] is None else f" (load average {m['load'][0]:g} over the last minute when they began)"
    return (f"Timed on {m['cpus']} CPU(s), {m['cpu']}, {m['system']}, Python {m['python']}; the machine may have "
            f"been running other work at the same time{load}, which only ever adds time: the minima are the "
            "figures, the spreads show how much it moved them.")
