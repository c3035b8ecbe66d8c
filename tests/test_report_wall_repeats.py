"""Every wall time of the collisions, friction and free-flight tables is the minimum of at least two runs, with its
spread, wherever one run takes at most ``collisions.LONG`` s (issue 24, item 6); only a run over LONG is timed
once, and its cell and its table's text say so, and why.

``collisions.timed_wall`` on a function that sleeps 0.3 s (over CHEAP_RUN, so its first run counts), then the
sections on small cases with a stand-in clock (``test_timing_fair.Clock``) under which every run takes 0.3 s,
the dearest run still to be repeated, or just over LONG: no real run needs to be that long.
"""

import re
import time

import pytest

from validation import timing
from validation.report import collisions

from .test_report_wall_columns import WITH_TABLE, prose, run, wall_columns
from .test_timing_fair import Clock

SLEEP = 0.3  # s: over CHEAP_RUN (the first run is a measurement), far under LONG


def test_a_run_over_cheap_is_the_minimum_of_two_its_first_run_counting():
    calls = []

    def sleeper():
        calls.append(1)
        time.sleep(SLEEP)

    assert collisions.CHEAP_RUN < SLEEP <= collisions.LONG
    _, t = collisions.timed_wall(sleeper)
    assert t.runs >= collisions.MIN_RUNS >= 2 and SLEEP <= t.min <= t.max
    assert len(calls) == t.runs  # no warm-up beside them: one run more than its result needs


def test_a_run_over_long_is_timed_once(monkeypatch):
    calls = []
    monkeypatch.setattr(timing, "time", Clock(collisions.LONG + 0.5))
    _, t = collisions.timed_wall(lambda: calls.append(1))
    assert t.runs == 1 == len(calls) and t.min == collisions.LONG + 0.5
    assert collisions.wall_cell(t, [t, timing.Timing(0.1, 0.2, 2)]).endswith(" s, 1 run")  # in a mixed column


@pytest.mark.parametrize("name", WITH_TABLE + ["collisions.steps"])
def test_no_wall_time_of_a_run_up_to_long_is_a_single_run(name, monkeypatch):
    monkeypatch.setattr(timing, "time", Clock(SLEEP))  # every run takes 0.3 s
    section = run(name, monkeypatch)
    for header, cells in wall_columns(section.markdown):
        assert re.search(r", min of \d+(–\d+)? runs$", header), (name, header)
        for cell in [c for c in cells if c != "—"]:  # the free-flight referee, exact, is not timed
            runs = int(re.search(r"over (\d+) runs$", cell).group(1))
            assert runs >= collisions.MIN_RUNS, (name, cell)
    text = prose(section.markdown)
    assert not re.search(r"one run|1 run", text), name
    assert re.search(r"\*wall( time)?\* is the minimum of \d+(–\d+)? runs|over \d+ runs", text), name


@pytest.mark.parametrize("name", WITH_TABLE + ["collisions.steps"])
def test_a_run_over_long_is_one_run_and_says_why(name, monkeypatch):
    monkeypatch.setattr(timing, "time", Clock(collisions.LONG + 0.5))
    section = run(name, monkeypatch)
    for header, cells in wall_columns(section.markdown):
        assert header.endswith("[s], one run"), (name, header)
    text = prose(section.markdown)
    assert f"over {collisions.LONG:g} s" in text and f"under {collisions.REPORT_MINUTES} minutes" in text, name
    assert not re.search(r"min of|minimum of \d|over \d+ runs", text), name
