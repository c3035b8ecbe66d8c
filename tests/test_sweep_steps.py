"""A sweep's points are run, labelled and fitted at the step each run took.

Every run at a dt that does not divide the output interval (4 ms on the built-ins' 10 ms) takes the fewest equal
steps per interval no longer than dt (``integrators.output_steps``: 3 of 3.33 ms), in the reference and in both
engines' adapters alike. A sweep that labels such a point "dt = 0.004" and fits its order against 4, 2, 1 ms
measures exact fourth-order errors as order 3.47, second order as 1.74, first as 0.87, and then explains the
shortfall as a pre-asymptotic coarsest step: the committed report did. These tests hold the points to the steps
they took and the orders to the declared ones.
"""

import math

import re

import pytest

from validation import builtin, sweep

# Fitted against the steps taken (3.33, 2, 1 ms) over 0.5 s of the spinning projectile: rk4 4.00, splitting 2.00,
# euler 1.01 (measured); against the nominal 4, 2, 1 ms the same errors fit 3.48, 1.74, 0.87 (the fault). 0.1 tells
# the two apart with room for the measurement.
TOL_ORDER = 0.1
# The lecture's Euler and symplectic Euler on a 1 s ball drop (the first apex, an event's error): 1.006 and 1.001
# at the steps taken, 0.87 against the nominal steps.
TOL_CONTACT_ORDER = 0.1


def test_the_step_taken_is_the_output_interval_split_into_equal_steps_no_longer_than_dt():
    """4 ms on a 10 ms output interval is 3 steps of 10/3 ms; a dt that divides it is itself (not dt + an ulp)."""
    scene = builtin.resolve("spinning-projectile")
    assert scene.output_dt == pytest.approx(0.01) and scene.dt == pytest.approx(1e-3)
    assert sweep.step_taken(scene, 4e-3) == pytest.approx(0.01 / 3, rel=1e-12)
    assert sweep.step_taken(scene, 2e-3) == 2e-3 and sweep.step_taken(scene, 1e-3) == 1e-3
    assert sweep.steps_of(scene, 4e-3) == round(scene.duration / (0.01 / 3))
    assert sweep.sweep_steps(scene) == [sweep.step_taken(scene, f * scene.dt) for f in sweep.STEP_FACTORS]
    assert sweep.sweep_steps(scene, (4.0, 3.5, 1.0)) == [sweep.step_taken(scene, 4e-3), 1e-3]  # 4 and 3.5 ms: one


def test_free_flight_points_are_labelled_and_fitted_at_the_step_they_took():
    """Every fixed-step point's dt is duration / steps (MuJoCo's C run takes the same nstep); the measured orders
    are the declared ones, with no note calling the coarsest step pre-asymptotic."""
    pytest.importorskip("mujoco")
    scene = builtin.resolve("spinning-projectile").replace(duration=0.5)
    result = sweep.sweep(scene, engines=("mujoco",), repeats=1, rtols=(), methods=("euler", "rk4", "splitting"))
    assert result["dts"] == sweep.sweep_steps(scene) and result["dts"][0] == pytest.approx(0.01 / 3, rel=1e-12)
    fixed = [p for p in result["points"] if p.get("dt")]
    assert fixed
    for p in fixed:
        assert p["dt"] * p["steps"] == pytest.approx(scene.duration, rel=1e-12), p["method"]
        if p.get("timed") == "C":
            assert p["nstep"] == p["steps"], p["method"]
    for name, o in result["orders"].items():
        assert abs(o["measured"] - o["declared"]) < TOL_ORDER, (name, o)
        assert "not yet asymptotic" not in sweep.order_note(result, name), name
    # the table labels the coarsest points by the step taken, 3.33 ms, never the 4 ms asked for (a token of its own:
    # a wall time such as 0.0047 s contains the digits "0.004", as a CI run showed)
    table = sweep.format_table(result)
    assert "0.00333333" in table and not re.search(r"(?<![\d.])0\.004(?![\d])", table)


def test_contact_points_are_labelled_and_fitted_at_the_step_they_took():
    """The contact sweeps split the output interval the same way: a drop's first-order methods fit 1."""
    scene = builtin.resolve("ball-drop").replace(duration=1.0)
    result = sweep.sweep(scene, engines=(), repeats=1, methods=("euler", "symplectic_euler"))
    for p in (p for p in result["points"] if p.get("dt")):
        assert p["dt"] * p["steps"] == pytest.approx(scene.duration, rel=1e-12), p["method"]
    for name in ("euler", "symplectic_euler"):
        measured = result["orders"][name]["measured"]
        assert math.isfinite(measured) and abs(measured - 1.0) < TOL_CONTACT_ORDER, (name, measured)


def test_the_report_names_the_steps_the_sweeps_ran():
    """The section says 3.33, 2, 1 ms and why (4 ms does not divide the 10 ms output interval), not "4, 2 and 1 ×
    the scene's step" as the steps run; a point is named by the step it took."""
    from validation.report import work_precision as wp

    scenes = [builtin.resolve(name) for name in wp.SWEEP_SCENES]
    text = wp.steps_sentence(scenes)
    assert "steps of 3.33, 2, 1 ms (4, 2, 1 × the scene's 1 ms step" in text
    assert "4 ms does not divide the 10 ms output interval, so each interval is 3 steps of 3.33 ms" in text
    assert "run at 4, 2 and 1 × the scene's step" not in wp.swept_sentence(scenes)
    point = {"method": "rk4", "engine": "reference", "dt": 0.01 / 3, "steps": 600, "nstep": 600}
    assert wp._where(point, 2.0) == "dt = 0.00333"
