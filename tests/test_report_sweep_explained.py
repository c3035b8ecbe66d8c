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
    assert text.startswith(f"Every point of at most {wp.SWEEP_ONCE_ABOVE:g} s a run is the minimum of at least 2 timed runs")
    assert f"1 point(s) (rk4_body at dt = 0.002) take longer than {wp.SWEEP_ONCE_ABOVE:g} s a run and were timed once" in text
    assert "budget" not in text
    assert wp._runs_sentence(points[:1] + points[2:]).startswith("Every point is the minimum of at least 2")


@pytest.mark.parametrize("seconds, runs, calls", [(0.2, 2, 3), (0.8 * wp.SWEEP_ONCE_ABOVE, 2, 2),
                                                   (wp.SWEEP_ONCE_ABOVE, 2, 2), (1.1 * wp.SWEEP_ONCE_ABOVE, 1, 1)])
def test_a_sweep_point_of_at_most_once_above_is_timed_at_least_twice(monkeypatch, seconds, runs, calls):
    """With the report's repeats and budget a run of at most SWEEP_ONCE_ABOVE s is timed at least twice, a longer
    one once; a run over timing.LONG_RUN counts its cold first run as one of them, so it costs one run more, not
    two (a run of 0.8 s: two runs in all)."""
    clock, done = [0.0], []
    monkeypatch.setattr(timing, "time", types.SimpleNamespace(perf_counter=lambda: clock[0]))

    def run():
        done.append(1)
        clock[0] += seconds

    _, t = timing.timed_runs(run, wp.SWEEP_REPEATS, wp.SWEEP_BUDGET)
    assert (t.runs, len(done)) == (runs, calls)


# --- the whole section, from constructed results: what each table states, and what is said once -------------------


def _fake_sweep(scene, engines=(), methods=None, **kwargs):
    """A sweep result of the shape ``sweep.sweep`` returns, at the steps it would run (no run)."""
    dts = sweep.sweep_steps(scene)
    key = "quantity_error" if "contact" in scene.effects else "orientation_error"
    points = []
    for method, engine, order in (("rk4", "reference", 4), ("mujoco euler", "mujoco", 1)):
        for dt in dts:
            p = _point(method, 1e-2 * (dt / dts[-1]) ** order, seconds=1e-3, runs=2, engine=engine, key=key, dt=dt,
                       steps=sweep.steps_of(scene, dt))
            if engine == "mujoco":
                p.update(timed="C", nstep=p["steps"], loop_seconds=1e-2, loop_seconds_max=1e-2, loop_runs=1)
            points.append(p)
    result = {"scene": scene.name, "duration": scene.duration, "repeats": 2, "dts": dts, "points": points,
              "tuning": {"mujoco euler": "tuned"},
              "orders": {m: {"declared": o, "measured": float(o)} for m, o in (("rk4", 4), ("mujoco euler", 1))}}
    if "contact" in scene.effects:
        result.update(quantity="bottom apex 1 [m]", closed_form=0.225, contact_time=0.01)
        result["tuning"]["mujoco defaults"] = "out of the box"
    return result


def _growth(labels, counts):
    return {"counts": list(counts), "steps": [1000 // n for n in counts], "baseline": "mujoco euler",
            "us_per_step": {m: [float(n) for n in counts] for m in labels},
            "us_per_step_max": {m: [float(n) for n in counts] for m in labels},
            "ratio": {m: [1.0 for _ in counts] for m in labels}, "exponent": {m: 1.0 for m in labels}}


@pytest.fixture
def section_text(monkeypatch):
    """The section's markdown, every sweep, race and bench replaced by constructed results of their shapes."""
    pytest.importorskip("mujoco")  # the bench's MuJoCo settings are read from a compiled session
    import matplotlib.pyplot as plt

    from validation import bench, race

    monkeypatch.setattr(wp.sweep, "sweep", _fake_sweep)
    monkeypatch.setattr(wp.sweep, "figure", lambda result: plt.figure())
    monkeypatch.setattr(wp, "engine_settings", lambda scene, engines: {"mujoco euler": {"integrator": "mujoco Euler"}})
    monkeypatch.setattr(wp, "Figure", lambda name, fig, caption: plt.close(fig))
    euler = {"side": "mujoco", "method": "mujoco euler", "dt": 0.0025, "nstep": 8000, "seconds": 0.01,
             "orientation_error": 7.4e-4}
    rk4 = {"side": "mujoco", "method": "mujoco rk4", "dt": 0.01, "nstep": 1000, "seconds": 0.005, "seconds_max": 0.005,
           "runs": 7, "orientation_error": 4.5e-9}
    exact = {"side": "reference", "method": "exact", "seconds": 0.0015, "seconds_max": 0.0016, "runs": 7,
             "orientation_error": 8e-13}
    rows = [{"scene": "symmetric-top", "duration": 10.0, "output_dt": 0.01, "ours": exact, "mujoco": rk4,
             "ratio": 0.3, "points": [euler, rk4, exact]}]
    monkeypatch.setattr(race, "race", lambda **kwargs: rows)
    monkeypatch.setattr(bench, "free_growth", lambda **kwargs: _growth([m for m, _, _ in bench.FREE_METHODS],
                                                                       wp.GROWTH_COUNTS))
    monkeypatch.setattr(bench, "resting_growth", lambda **kwargs: _growth([m for m, _, _ in bench.RESTING_METHODS],
                                                                          wp.RESTING_COUNTS))
    monkeypatch.setattr(bench, "effect_costs", lambda **kwargs: [
        {"effects": label, "bodies": 10, "steps": 100, "dt": 1e-3, "simulated": 0.1, "us_per_step": 50.0,
         "us_per_step_max": 51.0, "over_free_flight": 1.0} for label in ("free flight", "gravity")])
    text = wp.section(lambda message: None).markdown
    plt.close("all")
    return text


def _subsection(text, title):
    return text.split(f"### {title}")[1].split("\n### ")[0]


def test_what_the_sweeps_repeat_is_said_once_in_the_section(section_text):
    """The C run against the Python loop, and why MuJoCo's contact time is held, are each said once, in the
    section's opening paragraphs; each sweep refers back to them."""
    assert section_text.count("one `mj_step` per step from Python") == 1
    assert section_text.count("would change the contact's stiffness") == 1
    assert section_text.count("every other setting as `rigid compare` sets it") == 1  # and 5 settings tables:
    assert section_text.count("| mujoco euler | integrator=mujoco Euler |") == len(wp.SWEEP_SCENES)
    assert section_text.count("each engine out of the box (every setting at its own default)") == 0
    assert section_text.count("is that of one event-driven quantity") == 1
    for name in ("bouncing-ball-05", "incline-slide"):
        assert "(held, as the section's first paragraph says)" in _subsection(section_text, name)
    for name in wp.SWEEP_SCENES:
        assert "**C** beside the **Python loop**" in _subsection(section_text, name)


def test_the_section_says_which_pybullet_steps_as_mujocos_euler(section_text):
    """Only tuned pybullet steps as MuJoCo's Euler in free flight: out of the box its damping 0.04 acts there."""
    intro = section_text.split("### ")[0]
    assert "In free flight pybullet's step is MuJoCo's Euler" not in intro
    assert "tuned pybullet (no damping, no velocity clamp) steps as MuJoCo's Euler to the digit" in intro
    assert "default damping 0.04" in intro and "100 rad/s" in intro


def test_every_bench_and_race_table_states_its_settings(section_text):
    """The race says why it has no out-of-the-box and no pybullet row; the growth and resting benches say MuJoCo
    is timed in C; the resting bench gives its dt, its out-of-the-box MuJoCo row and settings, and that its
    exponent is of the whole step's cost; the effects table its steps, dt and simulated time."""
    race_text = _subsection(section_text, "The accuracy race")
    assert "no out-of-the-box row" in race_text and "no pybullet row" in race_text
    assert "MuJoCo's Euler's smallest error in the race: 7.4e-04 rad" in race_text
    growth = _subsection(section_text, "What a step costs, beside MuJoCo")
    assert "`mujoco.mj_step(m, d, nstep)`" in growth and "timed in C" in growth
    # the exponent as the table computes it: the slope between the counts that ran (N = 100 and 1000), not a fit
    # "over 100 … 10000", which only `rigid bench --only growth` makes
    assert "slope of log cost over log N between N = 100 and 1000" in growth
    assert "fits it over 100 … 10000" not in growth
    resting = _subsection(section_text, "Resting contact, beside MuJoCo")
    assert "at dt = 0.001 s" in resting and "timed in C" in resting
    assert "| mujoco defaults |" in resting and "out of the box: integrator=mujoco Euler" in resting
    assert "cone=pyramidal" in resting and "solref=(0.02, 1)" in resting
    assert "exponent of the step's cost" in resting and "the whole step's cost in N" in resting
    effects = _subsection(section_text, "What each effect costs")
    assert "100 steps of dt = 0.001 s (0.1 s simulated)" in effects


def test_an_order_above_the_declared_one_at_every_step_is_called_a_cancelled_leading_term():
    """rk4 on the racket fits 5.00 at both slopes: a steady order above 4 is the method's error with its leading
    term cancelled on that motion, not "not the truncation error" (which the first note said of it)."""
    points = [_point("rk4", e, dt=d, seconds=0.5, key="orientation_error")
              for d, e in zip((4e-3, 2e-3, 1e-3), (32e-9, 1e-9, 1e-9 / 32))]
    result = {"scene": "s", "duration": 2.0, "dts": [4e-3, 2e-3, 1e-3], "points": points, "tuning": {},
              "orders": {"rk4": {"declared": 4, "measured": 5.0}}}
    note = sweep.order_note(result, "rk4")
    assert "a steady order 5.0, so the leading term of the order-4 error cancels" in note
    assert "lower bound" in note and "not the method's truncation error" not in note
