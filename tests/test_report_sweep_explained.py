"""The work-precision section explains what would confuse a reader where it appears: the error each sweep's
"fastest within" is measured at, and why (a relative 1e-6 of the incline's 2.356 m/s² printed as "2e-06" read as a
typo for the 1e-6 of the other sweeps); an order well above the declared one; and how the points were timed (every
point of at most 3 s the minimum of at least two runs with the spread, a longer one timed once, said plainly).

The results are constructed (no sweep runs): the text is checked against the numbers it is given.
"""

import types

import pytest

from validation import sweep, timing
from validation.report import work_precision as wp


def _contact(quantity, closed_form, points, orders=None):
    return {"scene": "s", "duration": 2.0, "quantity": quantity, "closed_form": closed_form, "dts": [4e-3, 2e-3, 1e-3],
            "points": points, "orders": orders or {}, "tuning": {}}


def _point(method, error, seconds=0.1, runs=2, engine="reference", key="quantity_error", **where):
    return {"method": method, "engine": engine, key: error, "seconds": seconds, "seconds_max": seconds * 1.01,
            "runs": runs, **where}


def test_each_sweep_says_its_target_and_why():
    """Incline: 1e-6 relative of its closed form 2.356 m/s², given as 2.4e-06 m/s² (it was "within 2e-06"); an
    apex of 0.225 m: 1e-6 m, the floor of one unit said; free flight: the race's 1e-6 rad. The fastest point is
    the one within the target stated."""
    incline = _contact("acceleration [m/s²]", 2.3562872366623955,
                       [_point("exact", 7e-15, seconds=0.23), _point("rk4", 2.0e-6, seconds=0.1, dt=1e-3)])
    text = wp._paragraph(incline)
    assert "within 1e-06 relative of the closed form (2.4e-06 m/s²" in text and "2e-06 is" not in text
    assert "is rk4 (dt = 0.001" in text  # 2.0e-6 is within 2.36e-6: the faster point wins
    incline["points"][1]["quantity_error"] = 2.5e-6  # outside the stated target: exact is the fastest within it
    assert "is exact (closed form" in wp._paragraph(incline)
    apex = wp._paragraph(_contact("bottom apex 1 [m]", 0.225, [_point("exact", 2.5e-16)]))
    assert "within 1e-06 m (1e-06 of the closed form or of 1 m, whichever is larger" in apex
    assert "the closed form is 0.225 m" in apex
    free = {"scene": "s", "duration": 2.0, "dts": [1e-3], "orders": {}, "tuning": {},
            "points": [_point("exact", 1.6e-12, key="orientation_error", error_against="referee")]}
    assert "within 1e-06 rad of the exact motion (the race's target" in wp._paragraph(free)


def test_an_order_well_above_the_declared_one_is_explained_in_the_text():
    """mujoco euler on the incline fits 3.61 against a declared 1: the paragraph says "well above it" and why;
    an order that matches its declared one has no note."""
    points = [_point("mujoco euler", e, engine="mujoco", dt=d, seconds=1e-3, runs=5)
              for d, e in zip((4e-3, 2e-3, 1e-3), (8.297e-3, 4.014e-3, 5.588e-5))]
    points += [_point("mujoco defaults", e, engine="mujoco", dt=d, seconds=1e-3, runs=5)
               for d, e in zip((4e-3, 2e-3, 1e-3), (8e-3, 4e-3, 2e-3))]
    result = _contact("acceleration [m/s²]", 2.3562872366623955, points)
    dts = result["dts"]
    result["orders"] = {m: {"declared": 1, "measured": sweep.fitted_order(
        dts, [p["quantity_error"] for p in points if p["method"] == m])} for m in ("mujoco euler", "mujoco defaults")}
    text = wp._paragraph(result)
    assert "mujoco euler 3.61 (declared 1; well above it: slopes 1.05, then 6.17" in text
    assert "mujoco defaults 1.00 (declared 1)" in text


def test_how_the_points_were_timed_is_said_plainly():
    """Every point of at most SWEEP_ONCE_ABOVE s a run has at least two runs; one above it is named, timed once."""
    points = [_point("rk4", 1e-9, seconds=0.9, runs=2, dt=1e-3),
              _point("rk4_body", 1e-9, seconds=3.3, runs=1, dt=2e-3),
              _point("mujoco rk4", 1e-9, seconds=0.01, runs=5, engine="mujoco", dt=1e-3)]
    text = wp._runs_sentence(points)
    assert text.startswith("Every point of at most 3 s a run is the minimum of at least 2 timed runs")
    assert "1 point(s) (rk4_body at dt = 0.002) take longer than 3 s a run and were timed once" in text
    assert "budget" not in text
    assert wp._runs_sentence(points[:1] + points[2:]).startswith("Every point is the minimum of at least 2")


@pytest.mark.parametrize("seconds, runs, calls", [(0.2, 2, 3), (1.6, 2, 2), (2.9, 2, 2), (3.1, 1, 1)])
def test_a_sweep_point_of_at_most_3_s_is_timed_at_least_twice(monkeypatch, seconds, runs, calls):
    """With the report's repeats and budget a run of at most SWEEP_ONCE_ABOVE s is timed at least twice, a longer
    one once; a run over timing.LONG_RUN counts its cold first run as one of them, so it costs one run more, not
    two (a run of 1.6 s: two runs in all; at the old 1.5 s budget it had one)."""
    clock, done = [0.0], []
    monkeypatch.setattr(timing, "time", types.SimpleNamespace(perf_counter=lambda: clock[0]))

    def run():
        done.append(1)
        clock[0] += seconds

    _, t = timing.timed_runs(run, wp.SWEEP_REPEATS, wp.SWEEP_BUDGET)
    assert (t.runs, len(done)) == (runs, calls)
