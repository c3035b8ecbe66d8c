"""``rigid sweep``: the work-precision points, the fitted orders, and the command's files and errors.

No test asserts a wall time (a benchmark prints them); the tests check what was measured against what, and
that the errors behave as the methods' orders say.
"""

import csv
import json
import math

import numpy as np
import pytest

from validation import builtin, sweep
from validation.cli import main

# Slopes over the steps taken, 3.33, 2, 1 ms, on 0.5 s of the spinning projectile: measured 1.00–1.01 for the
# first-order methods, 4.00–4.01 for the RK4-type ones and 2.00 for splitting (over 2 s: 0.98–1.01, 4.00–4.12,
# 2.00). Fitted against the nominal 4, 2, 1 ms they were 0.85–0.88, 3.47–3.57 and 1.74, which 0.6 let pass as
# "the largest steps are not yet asymptotic"; 0.15 fails them and still allows rk4_body's 4.12.
TOL_ORDER = 0.15
TOL_ORDER_CONTACT = 0.6  # the lecture's Euler on a drop: the apex is an event's error (measured 1.00 over 2, 1 ms)


def test_fitted_order_is_the_slope_and_ignores_the_noise_floor():
    dts = [4e-3, 2e-3, 1e-3, 5e-4]
    assert sweep.fitted_order(dts, [3.0 * d**4 for d in dts]) == pytest.approx(4.0, abs=1e-12)
    floor = [3.0 * d**4 for d in dts[:2]] + [1e-15, 1e-16]  # the last two at round-off
    assert sweep.fitted_order(dts, floor) == pytest.approx(4.0, abs=1e-12)
    assert math.isnan(sweep.fitted_order(dts, [1e-15] * 4))
    # an error that does not fall with every smaller step is not in the asymptotic range: no order
    assert math.isnan(sweep.fitted_order(dts[:3], [3.0e-8, 2.4e-8, 4.1e-8]))  # rk4_body on the racket: round-off


# exact against the referee on the spinning projectile: measured 1.6e-12 rad over 2 s (DOP853 at rtol 1e-13 and
# the closed form agree to that); 1e-9 is the race's bound for exact near the separatrix, far above it here.
TOL_EXACT_VS_REFEREE = 1e-9


def test_sweep_points_and_orders_of_the_spinning_projectile():
    pytest.importorskip("mujoco")
    scene = builtin.resolve("spinning-projectile").replace(duration=0.5)
    result = sweep.sweep(scene, engines=("mujoco",), repeats=1)
    by = {}
    for p in result["points"]:
        by.setdefault(p["method"], []).append(p)
        assert p["seconds"] > 0 and p["orientation_error"] >= 0 and p["energy_error"] >= 0
    assert len(by["rk4"]) == len(sweep.STEP_FACTORS) and len(by["adaptive"]) == len(sweep.RTOLS)
    assert {"mujoco rk4", "mujoco euler", "mujoco implicitfast"} <= set(by)
    # free flight: "mujoco defaults" is "mujoco euler" bit for bit (its settings act on contacts only): not swept
    assert "mujoco defaults" not in by
    # exact is a point, measured against the independent referee (not against itself, which would give 0)
    (exact,) = by.pop("exact")
    assert exact["error_against"] == "referee" and 0.0 < exact["orientation_error"] < TOL_EXACT_VS_REFEREE
    for name, o in result["orders"].items():  # fitted against the steps taken: the declared orders, no note
        assert abs(o["measured"] - o["declared"]) < TOL_ORDER, (name, o)
        assert sweep.order_note(result, name) == "", name
    # smaller steps, smaller errors, for every fixed-step method
    for name, pts in by.items():
        if "dt" in pts[0]:
            errs = [p["orientation_error"] for p in sorted(pts, key=lambda p: -p["dt"])]
            assert all(a > b for a, b in zip(errs, errs[1:])), (name, errs)


def test_sweep_refuses_a_scene_without_an_exact_answer(capsys, tmp_path):
    assert main(["sweep", "damped-spin"]) == 2
    err = capsys.readouterr().err.strip()
    assert "damping" in err and "\n" not in err
    mine = tmp_path / "mine.toml"  # a contact scene of one's own: no closed form to hold it against
    mine.write_text(builtin.scene_path("ball-drop").read_text().replace('name = "ball-drop"', 'name = "my-drop"'))
    assert main(["sweep", str(mine)]) == 2
    assert "no closed form" in capsys.readouterr().err
    assert main(["sweep", "spinning-projectile", "--repeats", "0"]) == 2


# The first apex of a drop: the reference's impacts are exact roots and its flights parabolas (rk4 and exact
# to round-off, measured 3e-15 m); the lecture's Euler errs at first order (measured 3e-3 m at dt = 1 ms).
TOL_DROP_APEX = 1e-12


def test_contact_sweep_holds_each_method_against_the_closed_form():
    scene = builtin.resolve("ball-drop").replace(duration=1.0)
    result = sweep.sweep(scene, engines=(), factors=(2.0, 1.0), repeats=1)
    assert result["quantity"] == "bottom apex 1 [m]" and result["closed_form"] == pytest.approx(0.576)
    err = {(p["method"], p.get("dt")): p["quantity_error"] for p in result["points"]}
    assert err[("exact", None)] < TOL_DROP_APEX and err[("rk4", 1e-3)] < TOL_DROP_APEX
    assert err[("euler", 1e-3)] > 1e-3 and err[("euler", 2e-3)] > err[("euler", 1e-3)]
    assert abs(result["orders"]["euler"]["measured"] - 1.0) < TOL_ORDER_CONTACT
    assert "bottom apex 1" in sweep.format_table(result)
    # each point keeps its signed error (which side of the closed form), the error its magnitude
    for p in result["points"]:
        assert abs(p["quantity_signed"]) == p["quantity_error"]
    assert next(p for p in result["points"] if p["method"] == "euler")["quantity_signed"] != 0.0


def test_sweep_writes_json_csv_and_png_whole(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep, "STEP_FACTORS", (2.0, 1.0))
    monkeypatch.setattr(sweep, "RTOLS", (1e-6,))
    short = tmp_path / "short.toml"
    text = builtin.scene_path("spinning-projectile").read_text().replace("duration = 2.0", "duration = 0.2")
    short.write_text(text)
    assert main(["sweep", str(short), "--engines", "--repeats", "1", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads((tmp_path / "sweep-spinning-projectile.json").read_text())
    assert doc["versions"]["numpy"] == np.__version__ and doc["points"]
    rows = list(csv.DictReader((tmp_path / "sweep-spinning-projectile.csv").open()))
    assert len(rows) == len(doc["points"]) and {"euler", "adaptive"} <= {r["method"] for r in rows}
    assert (tmp_path / "sweep-spinning-projectile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.tmp*"))


def test_sweep_holds_mujocos_contact_time_in_seconds_and_runs_the_engines_out_of_the_box():
    """On a contact scene every tuned MuJoCo configuration runs with the contact time held at 10 × the scene's
    own dt at every step of the sweep (the adapter's default, 10 dt, would change the contact's stiffness per
    point), as the run's meta records; the out-of-the-box rows run beside, with MuJoCo's own solref."""
    pytest.importorskip("mujoco")
    from validation import engines
    from validation.engines.mujoco_adapter import CONTACT_STEPS

    scene = builtin.resolve("ball-drop").replace(duration=0.3)
    configs = {c.label: (c, options) for c, options, _ in sweep.engine_configurations(scene, ("mujoco", "pybullet"))}
    assert {"mujoco defaults", "pybullet defaults"} <= set(configs)
    assert configs["mujoco defaults"][0].tuning == "out of the box"
    held = CONTACT_STEPS * scene.dt
    assert sweep.held_contact_time(scene) == held
    for label in ("mujoco rk4", "mujoco euler", "mujoco implicitfast"):
        config, options = configs[label]
        assert options["settings"]["contact_time"] == held
        traj = engines.run(scene, "mujoco", dt=4 * scene.dt, **options)  # the coarsest step: τ stays 10 ms
        st = traj.meta["engine_settings"]
        assert st["contact_time"] == pytest.approx(held, rel=1e-15) and st["contact_time_from"] == "given (s)"
        assert "contact_time" not in config.options.get("settings", {})  # compare's configuration is untouched
    assert "contact_time" not in configs["mujoco defaults"][1]["settings"]  # solref given: no mapping to hold
    free = {c.label for c, _, _ in sweep.engine_configurations(builtin.resolve("spinning-projectile"),
                                                                ("mujoco", "pybullet"))}
    assert "mujoco defaults" not in free and "pybullet defaults" in free
    result = sweep.sweep(scene, engines=("mujoco",), factors=(2.0, 1.0), repeats=1, methods=())
    assert result["contact_time"] == held and result["tuning"]["mujoco defaults"] == "out of the box"
    assert "held at 10 ms" in sweep.format_table(result)


def _result(errs, declared, contact=False, exact=None, dts=(4e-3, 2e-3, 1e-3)):
    key = "quantity_error" if contact else "orientation_error"
    points = [{"method": "m", "engine": "reference", "dt": d, key: e} for d, e in zip(dts, errs)]
    if exact is not None:
        points.append({"method": "exact", "engine": "reference", "error_against": "referee", key: exact})
    result = {"points": points, "dts": list(dts),
              "orders": {"m": {"declared": declared, "measured": sweep.fitted_order(dts, errs)}}}
    if contact:
        result.update(quantity="bottom apex 1 [m]", closed_form=0.225)
    return result


def test_an_order_short_of_the_declared_one_says_why():
    """Within ORDER_SLACK of the declared order: no comment. Short of it: on a contact scene the contact is the
    reason; in free flight the slopes say whether the coarsest step is pre-asymptotic or the error flattens, and
    a flattening error near exact's own is named as the floor of the measurement."""
    assert sweep.order_note(_result([8e-3, 4.1e-3, 2.05e-3], 1), "m") == ""  # 0.96: first order as declared
    contact = sweep.order_note(_result([0.2, 0.04, 0.039], 4, contact=True), "m")  # slope 1.2, declared 4
    assert "contact" in contact
    early = sweep.order_note(_result([1e-4, 2e-5, 1.25e-6], 4), "m")  # slopes 2.3 then 4
    assert "not yet asymptotic" in early and "4.00" in early
    flat = sweep.order_note(_result([1e-8, 6.25e-10, 3e-10], 4, exact=1e-10), "m")  # slopes 4 then 1.06
    assert "flattens" in flat and "exact's own" in flat
    assert "exact's own" not in sweep.order_note(_result([1e-8, 6.25e-10, 3e-10], 4, exact=1e-13), "m")
    near = sweep.order_note(_result([1e-4, 2e-5, 1.25e-6], 4, exact=1e-6), "m")  # pre-asymptotic, and at the floor
    assert "not yet asymptotic" in near and "exact's own" in near


# mujoco rk4 on the racket in the committed report (20 s): 1.41e-08, 1.15e-08, 2.68e-09 rad at the steps taken, 3.33,
# 2, 1 ms (slopes 0.40, then 2.10), exact's own 1.98e-09 rad; the race's point at 5 ms, 7.80e-08 rad, lies a slope
# 4.2 above the 3.33 ms one: fourth order at the coarse step already, then a stall near 1e-8
RACKET_DTS = (0.01 / 3, 2e-3, 1e-3)
RACKET_MUJOCO_RK4 = (1.4126502e-08, 1.1518548e-08, 2.6835737e-09)


def test_a_steepening_that_stops_short_of_the_order_is_not_called_pre_asymptotic():
    """"The coarsest step is not yet asymptotic" only where the finest slope reaches the declared order (within
    ORDER_SLACK): mujoco rk4's 0.40, then 2.10 on the racket is no fourth-order error yet at any step, and the race's
    5 ms point shows the coarse step is fourth order already; the note gives the slopes and names no cause, and
    keeps the floor of exact's own error."""
    racket = sweep.order_note(_result(RACKET_MUJOCO_RK4, 4, exact=1.978e-09, dts=RACKET_DTS), "m")
    assert "not yet asymptotic" not in racket and "flattens" not in racket
    assert "the error does not follow one power of dt over these steps (slopes 0.40, then 2.10)" in racket
    assert "within 10× of exact's own (2.0e-09 rad against the referee)" in racket
    # at the edge: a finest slope of 3.8 is within ORDER_SLACK of 4, one of 3.7 is not (slopes 1, then each)
    dts = (4e-3, 2e-3, 1e-3)
    reached = sweep.order_note(_result([1e-4, 5e-5, 5e-5 / 2 ** 3.8], 4, dts=dts), "m")
    assert "slope 1.00, then 3.80 between the two finest steps: the coarsest step is not yet asymptotic" in reached
    short = sweep.order_note(_result([1e-4, 5e-5, 5e-5 / 2 ** 3.7], 4, dts=dts), "m")
    assert "not yet asymptotic" not in short and "(slopes 1.00, then 3.70)" in short
    # the mirror: a flattening is "at a floor" only where the coarsest slope is of the declared order
    stall = sweep.order_note(_result([1e-4, 5e-5, 4e-5], 4, dts=dts), "m")  # slopes 1.00, then 0.32
    assert "flattens" not in stall and "(slopes 1.00, then 0.32)" in stall


def test_a_step_that_does_not_divide_the_output_interval_is_named_with_the_steps_it_took():
    """dt = 4 ms does not divide the projectile's 10 ms output interval: the sweep (as the adapter) splits each
    interval into the fewest equal steps no longer than dt, 3 of 3.33 ms, so the point asked for 4 ms is the point
    at dt = 3.33 ms, 3 steps per interval, and the report names it so (it was "dt = 0.004: … steps of 3.33 ms",
    and its order was fitted against 4 ms). This is why the race (10 ms halved: 5 ms, 2.5 ms) and the sweep name
    different MuJoCo steps on the same scene."""
    pytest.importorskip("mujoco")
    from validation.report import work_precision as wp

    scene = builtin.resolve("spinning-projectile").replace(duration=0.1)
    result = sweep.sweep(scene, engines=("mujoco",), factors=(4.0, 2.0), rtols=(), repeats=1, methods=())
    intervals = round(scene.duration / scene.output_dt)
    assert result["dts"] == [scene.output_dt / 3, 2 * scene.dt]
    by_dt = {p["dt"]: p for p in result["points"] if p["method"] == "mujoco rk4"}
    assert by_dt[scene.output_dt / 3]["nstep"] == by_dt[scene.output_dt / 3]["steps"] == 3 * intervals
    assert by_dt[2 * scene.dt]["nstep"] == 5 * intervals  # 2 ms divides 10 ms: steps of dt itself
    assert wp._where(by_dt[scene.output_dt / 3], scene.duration) == "dt = 0.00333"
    assert wp._where(by_dt[2 * scene.dt], scene.duration) == "dt = 0.002"


def test_an_order_well_above_the_declared_one_says_why():
    """A measured order ORDER_ABOVE or more above the declared one would be read as a higher order: the note gives
    the slopes between successive steps and names the fall no order-p error makes as a cancellation. The points are
    mujoco euler's on the incline in the committed report (8.3e-3, 4.0e-3, 5.6e-5 m/s² at 4, 2, 1 ms: fit 3.61,
    declared 1). A fit of the declared order gets no note."""
    incline = _result([8.297e-3, 4.014e-3, 5.588e-5], 1, contact=True)
    assert incline["orders"]["m"]["measured"] == pytest.approx(3.61, abs=0.01)
    note = sweep.order_note(incline, "m")
    assert "slopes 1.05, then 6.17" in note and "falls 72×" in note and "falls 2×" in note
    assert "cancellation" in note and "contact model" in note
    # free flight, a first-order method whose error falls 16× per halving at every step: no cancellation to blame
    steep = sweep.order_note(_result([1.6e-3, 1e-4, 6.25e-6], 1), "m")
    assert "at every step" in steep and "cancellation" not in steep and "contact" not in steep
    # where the points carry their signed errors, a change of sign is named
    for p, signed in zip(incline["points"], (8.297e-3, -4.014e-3, -5.588e-5)):
        p["quantity_signed"] = signed
    assert "changes sign between 0.004 and 0.002 s" in sweep.order_note(incline, "m")
    # the declared order, and within ORDER_ABOVE above it: no note
    assert sweep.order_note(_result([8e-3, 4e-3, 2e-3], 1, contact=True), "m") == ""
    assert sweep.order_note(_result([8e-3, 3.6e-3, 1.6e-3], 1), "m") == ""  # 1.16 for a declared 1
    assert sweep.order_note(_result([1e-4, 6.25e-6, 3.9e-7], 4), "m") == ""  # 4.00


# rk4 on a pivot and on a ball over an edge at the acceleration level, fitted over 3.33, 2 and 1 ms: measured 3.97
# (the ball) and 3.9–4.0 (the pivot); the velocity level would fit about 1 (docs/contact.md)
TOL_ORDER_PERSISTENT = 0.3


@pytest.mark.slow  # ~30 s: rk4 at three steps on two scenes, each run twice
@pytest.mark.parametrize("name", ["box-pivot", "ball-over-edge"])
def test_a_contact_sweep_at_the_acceleration_level_converges_at_rk4s_order(name):
    result = sweep.sweep(builtin.resolve(name), engines=(), methods=("rk4",), repeats=1)
    assert abs(result["orders"]["rk4"]["measured"] - 4.0) < TOL_ORDER_PERSISTENT
    assert all(p["method"] != "exact" for p in result["points"])  # exact would run the velocity level
    assert result["exact_left_out"] in sweep.format_table(result)
