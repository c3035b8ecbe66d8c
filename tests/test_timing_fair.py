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


class Clock:
    """A stand-in for ``time`` under which run k (the warm-up is run 0) takes ``seconds[k]``, the last value for
    every later run: each perf_counter() call that ends a run advances it by that run's time, so a test of how
    runs are timed needs no real run."""

    def __init__(self, *seconds):
        self.seconds, self.now, self.calls = seconds, 0.0, 0

    def perf_counter(self):
        if self.calls % 2:  # the end of a run
            self.now += self.seconds[min(self.calls // 2, len(self.seconds) - 1)]
        self.calls += 1
        return self.now


def test_at_least_that_many_runs_are_timed_whatever_the_budget(monkeypatch):
    """A run of 0.375 s after an untimed warm-up of 0.125 s: the budget (0.5 s) allows one timed run, ``at_least``
    asks for two. (Times in binary fractions: their sums are exact.)"""
    monkeypatch.setattr(timing, "time", Clock(0.125, 0.375))
    _, t = timing.timed_runs(lambda: None, 5, budget=0.5, long_run=0.25, at_least=2)
    assert t.runs == 2 and t.min == t.max == 0.375
    monkeypatch.setattr(timing, "time", Clock(0.125, 0.375))
    _, t = timing.timed_runs(lambda: None, 5, budget=0.5, long_run=0.25)  # the default, one at least
    assert t.runs == 1


def test_a_run_over_once_over_is_timed_once_and_a_long_first_run_counts(monkeypatch):
    calls = []
    monkeypatch.setattr(timing, "time", Clock(4.0))
    _, t = timing.timed_runs(lambda: calls.append(1), 5, budget=0.5, long_run=0.25, at_least=2, once_over=3.0)
    assert t.runs == 1 and t.min == 4.0 and len(calls) == 1  # the first run is the measurement, never repeated
    calls.clear()
    monkeypatch.setattr(timing, "time", Clock(2.0, 1.5))  # a cold first run of 2 s, then 1.5 s
    _, t = timing.timed_runs(lambda: calls.append(1), 5, budget=0.5, long_run=0.25, at_least=2, once_over=3.0)
    assert (t.runs, t.min, t.max) == (2, 1.5, 2.0) and len(calls) == 2  # one run more than its result needs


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


def _row(scene, ours, theirs, duration=20.0):
    return {"scene": scene, "duration": duration, "output_dt": 0.01, "ours": ours, "mujoco": theirs,
            "ratio": ours["seconds"] / theirs["seconds"]}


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
    assert "20 s" in table  # the simulated duration of each scene


def test_the_work_precision_section_shows_c_and_loop_times_side_by_side():
    from validation.report import work_precision as wp

    result = {"dts": [1e-3, 2e-3], "duration": 2.0, "points": [
        {"method": "mujoco rk4", "engine": "mujoco", "dt": 1e-3, "timed": "C", "nstep": 2000, "seconds": 0.004,
         "seconds_max": 0.005, "runs": 5, "loop_seconds": 0.2, "loop_seconds_max": 0.3, "loop_runs": 2},
        {"method": "rk4", "engine": "reference", "dt": 1e-3, "timed": "simulate", "seconds": 0.1,
         "seconds_max": 0.1, "runs": 1}]}
    text = "\n".join(wp._timing_table(result))
    assert "| mujoco rk4 | 0.001 | 2000 | 2 | min 4 ms, spread 4–5 ms over 5 runs | min 200 ms, spread 200–300 ms " \
           "over 2 runs | 50× |" in text and "simulated [s]" in text
    assert "**C**" in text and "**Python loop**" in text and "rk4 |" not in text.replace("mujoco rk4 |", "")


def test_interleaved_rounds_keep_the_minimum_the_slowest_round_and_how_many():
    """A slow spell of the machine lands in one round: the figure is the minimum, the spread shows the spell."""
    rounds = []

    def spelled():  # the warm-up, then a slow first round, then fast ones
        rounds.append(1)
        time.sleep(0.03 if len(rounds) == 2 else 0.001)

    times = timing.interleaved_runs({"a": spelled, "b": lambda: None}, 3)
    assert times["a"].runs == times["b"].runs == 3 and len(rounds) == 4  # one warm-up, three rounds
    assert times["a"].max >= 0.03 > 0.02 > times["a"].min  # the spell is the spread, not the figure
    assert timing.interleaved_min({"b": lambda: None}, 2)["b"] >= 0.0


def _point(method, dt, nstep, seconds, error, engine="mujoco"):
    return {"method": method, "engine": engine, "dt": dt, "nstep": nstep, "seconds": seconds, "seconds_max": seconds,
            "runs": 5, "timed": "C", "orientation_error": error}


def test_the_section_says_why_the_race_and_the_sweep_name_different_mujoco_steps():
    """The race halves the output interval (10, 5, 2.5 ms); the sweep takes 4, 2, 1 × dt and fits each into the
    10 ms output interval (4 ms → 3 steps of 3.33 ms): on the tennis racket each finds MuJoCo's RK4 within 1e-6 rad
    at a step the other never tries. The section must say so, with both steps and both C timings per step."""
    from validation.report import work_precision as wp

    sweeps = {"tennis-racket": {"duration": 20.0, "dts": [0.004, 0.002, 0.001], "points": [
        _point("mujoco rk4", 0.004, 6000, 0.046, 1.4e-8), _point("mujoco rk4", 0.002, 10000, 0.074, 1.2e-8),
        _point("mujoco euler", 0.004, 6000, 0.012, 2.97)]}}
    theirs = {"side": "mujoco", "method": "mujoco rk4", "dt": 0.005, "nstep": 4000, "seconds": 0.0225,
              "seconds_max": 0.0237, "runs": 7, "orientation_error": 7.8e-8, "mj_step_seconds": 0.024,
              "mj_step_nstep": 4000}
    exact = {"side": "reference", "method": "exact", "seconds": 0.006, "seconds_max": 0.007, "runs": 7,
             "orientation_error": 2e-9}
    text = wp.race_and_sweep(sweeps, [_row("tennis-racket", exact, theirs)])
    assert "mujoco rk4 (dt = 0.004: 6000 steps of 3.33 ms)" in text  # the steps the sweep's point really took
    assert "mujoco rk4 at dt = 0.005 (4000 steps)" in text
    assert "halves the 10 ms output interval" in text and "4, 2, 1 × the scene's dt" in text
    assert "`mujoco.rollout` 5.62 µs per step, `mj_step(m, d, nstep)` (the sweep's call) 6.00 µs" in text
    assert "7.67 µs per step" in text  # the sweep's own point: 0.046 s / 6000
    # two scenes whose steps differ: why is said once, each scene's own steps and timings each
    sweeps["major-axis-spin"] = sweeps["tennis-racket"]
    both = wp.race_and_sweep(sweeps, [_row("tennis-racket", exact, theirs), _row("major-axis-spin", exact, theirs)])
    assert both.count("halves the 10 ms output interval") == 1 and both.count("µs per step") == 4
    assert "On tennis-racket" in both and "On major-axis-spin" in both
    # where both name the same configuration and steps, it says they agree
    same = dict(theirs, dt=0.004, nstep=6000)
    assert "agree" in wp.race_and_sweep(sweeps, [_row("tennis-racket", exact, same)])
    # a point of the sweep that took steps of its dt says nothing more
    assert wp._where(_point("mujoco rk4", 0.002, 10000, 0.074, 1.2e-8), 20.0) == "dt = 0.002"


def test_the_race_records_mujocos_steps_settings_and_its_time_as_the_sweep_takes_it():
    """MuJoCo's entry of the race says how many steps it took, with which settings (contact disabled on a
    torque-free scene), and is timed the sweep's way too (mj_step × nstep) on the same steps."""
    pytest.importorskip("mujoco")
    scene = builtin.resolve("spinning-projectile")
    row = race.race_scene(scene, repeats=1)
    theirs = row["mujoco"]
    assert theirs["nstep"] == round(scene.duration / theirs["dt"]) == theirs["mj_step_nstep"]
    assert theirs["settings"] == {"integrator": "mujoco RK4", "contact": "disabled"}
    assert theirs["mj_step_runs"] >= 1 and 0 < theirs["mj_step_seconds"] <= theirs["mj_step_seconds_max"]
    assert all(p.get("nstep") for p in row["points"] if p["side"] == "mujoco")
    assert row["duration"] == scene.duration and row["output_dt"] == scene.output_dt


def test_the_bench_tables_give_their_steps_and_their_spread_or_say_it_is_not_recorded():
    from validation.report import work_precision as wp

    growth = {"counts": [100, 1000], "steps": [1000, 200], "us_per_step": {"euler": [36.1, 135.7]},
              "ratio": {"euler": [1.6, 0.58]}, "exponent": {"euler": 0.58}}
    table = wp._growth_table(growth, dt=1e-3)
    assert "| steps timed (simulated) | 1000 (1 s) | 200 (0.2 s) |" in table
    assert "| euler | 36.1 (1.60×) | 135.7 (0.58×) | 0.58 |" in table
    assert "does not record the spread" in wp._spread_note(growth)
    spread = dict(growth, us_per_step_max={"euler": [40.2, 150.0]})
    assert "| euler | 36.1–40.2 (1.60×) | 135.7–150.0 (0.58×) | 0.58 |" in wp._growth_table(spread)
    assert "minimum–slowest" in wp._spread_note(spread)


def test_the_sweep_lists_each_mujoco_configurations_settings_as_its_model_ran_them():
    """The settings table comes from the compiled model's session: the contact time held at 10 ms (10 × the
    scene's dt) in the tuned rows, MuJoCo's own solref and pyramidal cone out of the box."""
    pytest.importorskip("mujoco")
    from validation.report import work_precision as wp

    settings = wp.engine_settings(builtin.resolve("bouncing-ball-05"), ("mujoco",))
    assert settings["mujoco rk4"]["contact_time"] == pytest.approx(10 * builtin.resolve("bouncing-ball-05").dt)
    assert settings["mujoco rk4"]["contact_time_from"] == "given (s)"  # held by the sweep, not the adapter's 10 dt
    assert settings["mujoco rk4"]["cone"] == "elliptic" and settings["mujoco rk4"]["tolerance"] == 1e-10
    assert settings["mujoco defaults"]["cone"] == "pyramidal" and settings["mujoco defaults"]["solref"] == [0.02, 1.0]
    text = "\n".join(wp._settings_table(settings))
    assert "| mujoco rk4 | integrator=mujoco RK4, contact=on, cone=elliptic" in text and "contact_time=0.01" in text
    free = wp.engine_settings(builtin.resolve("tennis-racket"), ("mujoco",))
    assert free["mujoco rk4"] == {"integrator": "mujoco RK4", "contact": "disabled"}
