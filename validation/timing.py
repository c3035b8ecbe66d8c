"""How every benchmark here takes its wall times: the minimum of repeats after a warm-up.

The minimum is the run least disturbed by the machine (timing noise only ever adds), as
DifferentialEquations.jl's work-precision diagrams take it. Figures are printed, never asserted by a test.
"""

from __future__ import annotations

import math
import time

__all__ = ["timed_min", "interleaved_min", "LONG_RUN"]

LONG_RUN = 0.5  # s: a warm-up this long is itself the measurement (see ``timed_min``)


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


def interleaved_min(runs, repeats, progress=None):
    """{label: minimum wall time} of the callables in ``runs`` ({label: run}), each warmed up once, then timed
    in ``repeats`` rounds that take every run in turn: a slow spell of the machine hits all of them alike."""
    for label, run in runs.items():
        if progress:
            progress(f"{label}: warm-up")
        run()
    best = dict.fromkeys(runs, math.inf)
    for round_ in range(repeats):
        for label, run in runs.items():
            if progress:
                progress(f"{label}, round {round_ + 1}/{repeats}")
            start = time.perf_counter()
            run()
            best[label] = min(best[label], time.perf_counter() - start)
    return best
