"""Timing framed fairly (issue 24, item 6): every timing is the minimum of several runs with its spread, MuJoCo
is timed in C in the work-precision sweep (the same steps as the adapter's Python loop, ending in the same
state), the accuracy race says what it is, and the report says on which machine.

No test asserts a wall time: they check how times are taken, what is timed, and what is said about it.
"""

import os
import time

import numpy as np
import pytest

from validation import builtin, race, sweep, timing


def test_timed_runs_keeps_the_minimum_the_slowest_and_how_many_runs():
    calls = []

    def run():
        calls.append(1)
        return len(calls)

    result, t = timing.timed_runs(run, 4)
    assert result == 5 and len(calls) == 5  # one warm-up, four timed runs
    assert t.runs == 4 and 0 <= t.min <= t.max


def test_a_long_run_counts_its_warm_up_and_stops_at_the_budget():
    def slow():
        time.sleep(0.02)

    _, t = timing.timed_runs(slow, 5, budget=0.03, long_run=0.01)  # 0.02 s warm-up is a run; a second passes 0.03 s
    assert t.runs == 1 and t.min == t.max >= 0.02
    _, t = timing.timed_runs(slow, 3, budget=1.0, long_run=0.01)
    assert t.runs == 3


def test_a_timing_is_written_as_minimum_and_spread_over_the_runs():
    assert timing.format_seconds(timing.Timing(0.0123, 0.0141, 5)) == "min 12.3 ms, spread 12.3–14.1 ms over 5 runs"
    assert timing.format_seconds(timing.Timing(2.5, 2.5, 1)) == "2.5 s, 1 run"


def test_the_machine_is_named_with_its_cpus_and_that_it_may_be_loaded():
    m = timing.machine()
    assert m["cpus"] == os.cpu_count() and m["cpu"]
    line = timing.machine_line(m)
    assert f"{m['cpus']} CPU" in line and m["cpu"] in line and "other work" in line


@pytest.mark.parametrize("name, integrator, duration", [("spinning-projectile", "rk4", 0.3),
                                                        ("bouncing-ball-05", "euler", 0.6)])
def test_mujocos_c_run_takes_the_adapters_steps_and_ends_in_its_state(name, integrator, duration):
    """The C run (mj_step with nstep, no state read) is the same computation as the adapter's Python loop: the
    same compiled model and the same steps, so the same final state to the bit (what makes its time a fair time
    for the errors measured on the loop's samples)."""
    pytest.importorskip("mujoco")
    from reference.simulate import sampling
    from validation import engines

    scene = builtin.resolve(name).replace(duration=duration)
    for dt in (4e-3, 1e-3):
        traj = engines.run(scene, "mujoco", dt=dt, integrator=integrator)
        c = sweep.MujocoCRun(scene, dt, integrator=integrator)
        for _ in range(2):  # a second run starts again from the initial state
            c.run()
            s = c.final_state()
            assert np.array_equal(s.x, traj.x[-1]) and np.array_equal(s.p, traj.p[-1])
            assert np.array_equal(s.L, traj.L[-1])
        assert c.nstep == int(np.sum(sampling(scene, dt, None).steps))  # every step of the grid, in C


def test_sweep_times_mujoco_in_c_and_keeps_its_python_loop_beside():
    pytest.importorskip("mujoco")
    scene = builtin.resolve("spinning-projectile").replace(duration=0.2)
    result = sweep.sweep(scene, engines=("mujoco",), factors=(2.0, 1.0), rtols=(1e-6,), repeats=2,
                         methods=("euler",))
    for p in result["points"]:
        assert p["runs"] >= 1 and p["seconds"] <= p["seconds_max"]
        if p["engine"] == "mujoco":
            assert p["timed"] == "C" and p["runs"] == sweep.C_REPEATS and p["nstep"] > 0
            assert p["loop_runs"] == 1 and p["loop_seconds"] == p["loop_seconds_max"]  # context: one run
        else:
            assert p["timed"] == "simulate" and p["runs"] == 2
    table = sweep.format_table(result)
    assert "spread" in table and "C: mj_step" in table and "Python loop of the adapter" in table


def _row(scene, ours, theirs):
    return {"scene": scene, "ours": ours, "mujoco": theirs, "ratio": ours["seconds"] / theirs["seconds"]}


def test_the_race_says_what_it_is_from_its_winners():
    exact = {"side": "reference", "method": "exact", "seconds": 0.002, "seconds_max": 0.003, "runs": 7,
             "orientation_error": 1e-9}
    rk4 = {"side": "mujoco", "method": "mujoco rk4", "dt": 0.0025, "seconds": 0.004, "seconds_max": 0.005,
           "runs": 7, "orientation_error": 5e-7}
    rows = [_row("tennis-racket", exact, rk4), _row("symmetric-top", exact, rk4)]
    text = race.framing(rows)
    assert "fastest configuration of each side" in text and f"{race.RACE_TARGET:g} rad" in text
    assert "ours the closed form (exact) in 2 of 2 scenes" in text and "MuJoCo's RK4 in 2 of 2 scenes" in text
    table = race.format_race(rows)
    assert "min 2 ms, spread 2–3 ms over 7 runs" in table and "min 4 ms, spread 4–5 ms over 7 runs" in table


def test_the_work_precision_section_shows_c_and_loop_times_side_by_side():
    from validation.report import work_precision as wp

    result = {"dts": [1e-3, 2e-3], "points": [
        {"method": "mujoco rk4", "engine": "mujoco", "dt": 1e-3, "timed": "C", "nstep": 2000, "seconds": 0.004,
         "seconds_max": 0.005, "runs": 5, "loop_seconds": 0.2, "loop_seconds_max": 0.3, "loop_runs": 2},
        {"method": "rk4", "engine": "reference", "dt": 1e-3, "timed": "simulate", "seconds": 0.1,
         "seconds_max": 0.1, "runs": 1}]}
    text = "\n".join(wp._timing_table(result))
    assert "| mujoco rk4 | 0.001 | 2000 | min 4 ms, spread 4–5 ms over 5 runs | min 200 ms, spread 200–300 ms " \
           "over 2 runs | 50× |" in text
    assert "**C**" in text and "**Python loop**" in text and "rk4 |" not in text.replace("mujoco rk4 |", "")
