"""The mechanisms of the contact step beyond the slides, each behind a switch of [contact]
(``scene.CONTACT_SWITCHES``; docs/contact.md, "Beyond the slide").

Every switch is on by default, so a scene that names none runs as before; each test turns one off and shows
what the mechanism buys: with it off, the failure it exists for appears (a pivoting box that flies and lands
every step, a slide whose stop is found only at the end of a step, ...), or, for the one that only saves time,
the same run at a higher cost.
"""

from __future__ import annotations

import numpy as np
import pytest

import reference as rb
from reference.collision import broad_phase, friction
from reference.scene import CONTACT_SWITCHES, SceneError, scene_from_dict
from validation import builtin

from validation.beyond import falling_ball, pivoting_box, rocking_box, short_slide, spinning_stack, switched_off


_off = switched_off


def _contact(traj):
    return traj.meta["contact"]


# --- the switches in the scene format ------------------------------------------------------------------

def _scene_with(**contact):
    return {"name": "switches", "duration": 0.1, "dt": 1e-3, "effects": ["gravity", "contact"],
            "gravity": [0.0, 0.0, -9.81], "contact": {"restitution": 0.5, **contact},
            "bodies": [{"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0, 0, 0.5]},
                       {"name": "ground", "shape": "plane", "position": [0, 0, 0], "normal": [0, 0, 1]}]}


def test_every_switch_is_on_unless_the_scene_turns_it_off():
    assert scene_from_dict(_scene_with()).contact.off == frozenset()
    named = scene_from_dict(_scene_with(**{name: True for name in CONTACT_SWITCHES}))
    assert named.contact.off == frozenset()
    off = scene_from_dict(_scene_with(hysteresis=False, rocking=False, look_ahead=True))
    assert off.contact.off == {"hysteresis", "rocking"}


@pytest.mark.parametrize("name", list(CONTACT_SWITCHES))
def test_a_switch_that_is_not_a_boolean_is_one_error_naming_it(name):
    with pytest.raises(SceneError) as err:
        scene_from_dict(_scene_with(**{name: 0}))
    assert err.value.field == f"contact.{name}"
    assert "must be true or false" in str(err.value) and CONTACT_SWITCHES[name] in str(err.value)


def test_a_misspelt_switch_is_refused_with_a_suggestion():
    with pytest.raises(SceneError, match="did you mean 'hysteresis'"):
        scene_from_dict(_scene_with(hysterisis=False))


def test_switches_survive_to_dict_and_show_in_explain_and_meta():
    scene = scene_from_dict(_scene_with(lift_out=False, speed_floor=False))
    again = scene_from_dict(scene.to_dict())
    assert again.contact.off == {"lift_out", "speed_floor"}
    text = rb.build_pipeline(scene, "rk4").explain()
    assert "  - lift_out = false:" in text and "  - rocking = true:" in text
    assert _contact(rb.simulate(scene, "rk4", duration=0.01))["off"] == ["lift_out", "speed_floor"]
    assert "off" not in _contact(rb.simulate(scene_from_dict(_scene_with()), "rk4", duration=0.01))


def test_all_switches_named_on_is_the_default_run_bit_for_bit():
    # the same scene written out with every switch named true, loaded back: the run is the default's
    plain = builtin.load("box-stack")
    data = plain.to_dict()
    data["contact"].update({name: True for name in CONTACT_SWITCHES})
    named = scene_from_dict(data)
    assert named.contact.off == frozenset() and set(data["contact"]) >= set(CONTACT_SWITCHES)
    a, b = rb.simulate(plain, "symplectic_euler", duration=0.3), rb.simulate(named, "symplectic_euler", duration=0.3)
    for key in "xRpL":
        assert np.array_equal(getattr(a, key), getattr(b, key))
    # and one named false is another run (the switch is read from the file, not only from ContactSpec)
    data["contact"]["hysteresis"] = False
    assert scene_from_dict(data).contact.off == {"hysteresis"}


# --- what each buys ------------------------------------------------------------------------------------

# The pivoting box of test_resume (a tall box tipping on its bottom edge, μ = 1, ε = 0) over 0.1 s = 100
# steps: held, its edge never leaves the ground (no impact); a mechanism that holds it, switched off, lets the
# edge fly and land again every step (two corners, one landing each, per step).
LANDS_EVERY_STEP = 50  # impacts in 100 steps: far above 0, and below the ~2 per step measured (198)


@pytest.mark.parametrize("switch", ["hold_band", "hysteresis"])
def test_without_it_a_pivoting_box_flies_and_lands_every_step(switch):
    scene = pivoting_box()
    held = _contact(rb.simulate(scene, "symplectic_euler"))
    assert held["impacts"] == 0 and held["substeps"] == 0
    flying = _contact(rb.simulate(_off(scene, switch), "symplectic_euler"))
    assert flying["impacts"] >= LANDS_EVERY_STEP


def test_without_closing_gaps_the_pivot_drifts_off_until_it_flies():
    # the pivot's material point leaves its circle by O(|ω|² r h²) each constant-force step: held but not
    # pulled back, the gap adds up until it exceeds the hold band and the edge flies, then lands
    scene = pivoting_box()
    flying = _contact(rb.simulate(_off(scene, "close_gaps"), "symplectic_euler"))
    assert flying["impacts"] > 0
    assert _contact(rb.simulate(scene, "symplectic_euler"))["impacts"] == 0


def test_look_ahead_changes_nothing_but_the_broad_phase_calls(monkeypatch):
    # a ball falling 0.4 m before it lands: while apart, the look-ahead clears up to 64 steps per broad phase
    scene = falling_ball()
    calls = []
    real = broad_phase.candidates
    monkeypatch.setattr(broad_phase, "candidates", lambda *a: calls.append(1) or real(*a))
    ahead = rb.simulate(scene, "symplectic_euler")
    n_ahead, calls[:] = len(calls), []
    every = rb.simulate(_off(scene, "look_ahead"), "symplectic_euler")
    for key in "xRpL":
        assert np.array_equal(getattr(ahead, key), getattr(every, key))
    assert len(calls) >= 300 and n_ahead < len(calls) / 4  # one per step without it; far fewer with it


def test_without_gauss_seidel_modes_that_cycle_are_an_error():
    # the yawed box on an incline near its limit (tan θ = 1.05 μ, ψ = 0.7): its corners' modes cycle in the
    # active set (tests/test_friction_law.py); Gauss–Seidel finds them, and without it the solve says so
    from .test_friction_law import G, _box_flat_on_incline, _velocities
    from reference.collision.friction import ContactProblem

    size, m, h, mu = (0.4, 0.3, 0.1), 2.0, 1e-2, 0.5
    theta = np.arctan(1.05 * mu)
    model, s, contacts, _, _ = _box_flat_on_incline(size, m, 0.7, theta, [0.0, 0.0, -G * h])
    u_free = _velocities(model, s)
    with_fallback = ContactProblem.of(model, s, contacts, mu).solve(u_free, u_before=np.zeros_like(u_free))
    assert with_fallback.method == "projected Gauss-Seidel"
    with pytest.raises(friction.FrictionError, match="gauss_seidel"):
        ContactProblem.of(model, s, contacts, mu, gauss_seidel=False).solve(u_free, u_before=np.zeros_like(u_free))


def test_without_rocking_the_next_edge_lands_late_and_sunk_in():
    # held on one edge, the box's other edge comes down: with the search it lands inside the step, at the
    # bisection's time, and never penetrates; without it the landing is seen only at the end of the step,
    # after the edge sank in, and the bodies are lifted out
    scene = rocking_box()
    dt = scene.dt
    found = rb.simulate(scene, "symplectic_euler")
    late = rb.simulate(_off(scene, "rocking"), "symplectic_euler")
    t_found, t_late = found.events[0].time, late.events[0].time
    assert _contact(found)["position_corrections"] == 0 and _contact(found)["substeps"] >= 1
    assert abs(t_found / dt - round(t_found / dt)) > 1e-6  # inside a step
    assert _contact(late)["position_corrections"] >= 1
    assert t_late / dt == pytest.approx(round(t_late / dt), abs=1e-9) and t_found < t_late < t_found + dt


def test_without_stop_in_step_a_slide_stops_unseen_at_a_step_end():
    # a box pushed at v0 = 0.1 m/s over flat ground with μ = 0.4 decelerates at μ|g| and stops at
    # t* = v0/(μ|g|) = 25.484 ms, inside the 26th step of 1 ms: with the switch the sub-step ends there (a
    # "stick" event at t*, to round-off: the kinetic friction is constant, so the slip falls linearly); without
    # it the solve finds the box sticking only at the end of that step, and records no stop
    from validation.beyond import SLIDE_G, SLIDE_MU, SLIDE_V0

    scene = short_slide()
    t_stop = SLIDE_V0 / (SLIDE_MU * SLIDE_G)
    seen = rb.simulate(scene, "symplectic_euler")
    stops = [e.time for e in seen.events if e.classification == "stick"]
    assert len(stops) == 4  # the four corners stop together
    np.testing.assert_allclose(stops, t_stop, rtol=0, atol=1e-12)  # round-off of a few hundred steps' sums
    unseen = rb.simulate(_off(scene, "stop_in_step"), "symplectic_euler")
    assert not [e for e in unseen.events if e.classification == "stick"]
    assert _contact(unseen)["stick_events"] == 0 and _contact(seen)["stick_events"] == 4


def test_without_lift_out_an_edge_that_sank_in_stays_sunk():
    # with the rocking search off, the box's second edge is found only after it sank in (~2e-5 m); the
    # post-stabilisation then lifts it out (positions only), and without it the depth stays to the end
    scene = _off(rocking_box(), "rocking")
    half = np.array([0.1, 0.1, 0.05])
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half

    def lowest(traj):  # the lowest corner's height above the ground at each sample, m
        return (np.einsum("tij,vj->tvi", traj.R[:, 0], corners)[..., 2] + traj.x[:, 0, 2][:, None]).min(axis=1)

    lifted, sunk = rb.simulate(scene, "symplectic_euler"), rb.simulate(_off(scene, "rocking", "lift_out"), "symplectic_euler")
    depth = -lowest(sunk).min()
    assert depth > 1e-6  # it did sink in, by far more than the touching distance (1e-9 of the size)
    assert _contact(lifted)["position_corrections"] >= 1 and _contact(sunk)["position_corrections"] == 0
    assert lowest(lifted)[-1] >= -1e-12  # lifted out: on the ground, to round-off
    assert -lowest(sunk)[-1] == pytest.approx(depth, rel=1e-3)  # still sunk at the end


def test_without_the_speed_floor_round_off_becomes_impacts():
    # two boxes stacked in free space, turning together about their common vertical axis and drifting: a
    # rigid motion of the pair, so v_rel = 0 at the interface in exact arithmetic and ~1e-17 m/s in floating
    # point; without gravity the resting speed is 0, and without the floor those round-off speeds are
    # "impacts" that trade ever smaller impulses until the step gives up: either an impact's rounds do not
    # settle (round-off speeds keep reappearing among the four corners) or the impacts in one step pile up
    scene = spinning_stack()
    quiet = rb.simulate(scene, "symplectic_euler")
    assert _contact(quiet)["impacts"] == 0 and not quiet.events
    with pytest.raises(rb.SimulationError, match="impact did not settle in|more than 1000 impacts within one step"):
        rb.simulate(_off(scene, "speed_floor"), "symplectic_euler")


def test_without_redistribution_a_box_pushed_below_the_limit_falls_back_to_gauss_seidel():
    # a box on the floor pushed at 0.96 of what friction can stop in one step: all four corners stick, but
    # the least-norm impulses put a corner outside its cone (the share among four coplanar corners is not
    # unique); redistribution finds the share inside every cone and the active set settles in two rounds,
    # without it the modes cycle and only the fallback finds them (and with that off too, an error)
    from .test_friction_law import _box_on_floor, _velocities
    from reference.collision.friction import ContactProblem

    size, m, yaw, mu, h, G = (0.85, 0.35, 0.3), 3.0, 5.06, 0.74, 2.4e-3, 9.81
    push = 0.96 * mu * G * h * np.array([np.cos(3 * yaw), np.sin(3 * yaw), 0.0])
    model, s, contacts = _box_on_floor(list(size), m, yaw, push - np.array([0.0, 0.0, G * h]))
    u = _velocities(model, s)
    shared = ContactProblem.of(model, s, contacts, mu).solve(u)
    assert (shared.method, shared.rounds, shared.modes) == ("active set", 2, ("stick",) * 4)
    plain = ContactProblem.of(model, s, contacts, mu, redistribute=False).solve(u)
    assert plain.method == "projected Gauss-Seidel"
    with pytest.raises(friction.FrictionError):
        ContactProblem.of(model, s, contacts, mu, redistribute=False, gauss_seidel=False).solve(u)


def test_with_every_switch_off_the_lectures_algorithm_bounces_a_ball_as_the_closed_form():
    # a ball dropped from 0.9 m above the ground (ε = 0.5, g = 9.81): the slide's steps alone (broad phase,
    # contacts, classify, impulse, time of impact) give impacts at t_1 = √(2h/g), t_(k+1) = t_k + 2 ε^k v_1/g
    # (each rebound at ε^k v_1 flies 2 ε^k v_1/g); ``exact`` moves the ball by the closed form between them
    scene = switched_off(builtin.load("bouncing-ball-05"), *CONTACT_SWITCHES).replace(duration=1.2)
    traj = rb.simulate(scene, "exact")
    h, g, eps = 0.9, 9.81, 0.5
    v1 = np.sqrt(2 * g * h)
    expected = np.sqrt(2 * h / g) + np.concatenate([[0.0], np.cumsum(2 * v1 / g * eps ** np.arange(1, 6))])
    times = np.array([e.time for e in traj.events if e.classification == "colliding"])
    n = int(np.sum(expected < 1.2))
    # the roots of the exact motion's distance, to Brent's tolerance, accumulated over n impacts
    np.testing.assert_allclose(times[:n], expected[:n], rtol=0, atol=1e-12)
    assert _contact(traj)["off"] == sorted(CONTACT_SWITCHES)


def _pushed_box():
    """The pushed box of the redistribution test, as contacts of an impact: its four corners on the floor,
    approaching at g h (plus the push along the floor), from ``_box_on_floor`` of test_friction_law."""
    from .test_friction_law import _box_on_floor

    size, m, yaw, mu, h, G = (0.85, 0.35, 0.3), 3.0, 5.06, 0.74, 2.4e-3, 9.81
    push = 0.96 * mu * G * h * np.array([np.cos(3 * yaw), np.sin(3 * yaw), 0.0])
    model, s, contacts = _box_on_floor(list(size), m, yaw, push - np.array([0.0, 0.0, G * h]))
    return model, s, contacts, mu


def test_the_impact_with_friction_reads_the_solver_switches_too():
    # the same four corners met as an impact (v_rel = −g h at each): the compression is the same Coulomb
    # problem, so with redistribution it settles, without it and without the fallback it is an error; the
    # switches reach the impact through response.impact_rounds(..., off=...), as world._respond passes them
    from reference.collision.response import impact_rounds

    model, s, contacts, mu = _pushed_box()
    settled = impact_rounds(model, s, contacts, 0.0, 0.0, mu, off=frozenset({"gauss_seidel"}))
    assert settled.rounds >= 1 and np.all(settled.v_after >= -1e-12)
    with pytest.raises(friction.FrictionError, match="gauss_seidel"):
        impact_rounds(model, s, contacts, 0.0, 0.0, mu, off=frozenset({"redistribute", "gauss_seidel"}))


def test_the_step_passes_the_solver_switches_to_the_resting_solve():
    # the pushed box of the redistribution test as a scene: lying flat on the floor and moving along it at
    # 0.96 of what friction stops in one step, so its first resting solve is that Coulomb problem; through
    # world.advance, without redistribution and without the fallback the run stops with the solver's error
    # naming the switch; either one alone lets the box stop (it is at rest after the step)
    size, m, yaw, mu, h, G = (0.85, 0.35, 0.3), 3.0, 5.06, 0.74, 2.4e-3, 9.81
    push = 0.96 * mu * G * h * np.array([np.cos(3 * yaw), np.sin(3 * yaw), 0.0])
    scene = scene_from_dict({
        "name": "pushed-box", "duration": 5 * h, "dt": h, "effects": ["gravity", "contact", "friction"],
        "gravity": [0.0, 0.0, -G], "contact": {"restitution": 0.0, "friction": mu}, "bodies": [
            {"name": "box", "shape": "box", "size": list(size), "mass": m, "position": [0.3, -0.2, size[2] / 2],
             "orientation": [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)], "velocity": push.tolist()},
            {"name": "floor", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}]})
    for one in ("redistribute", "gauss_seidel"):
        stopped = rb.simulate(_off(scene, one), "symplectic_euler")
        assert np.abs(stopped.p[-1, 0] / m).max() < 1e-12  # friction stopped it within the first step
    with pytest.raises(rb.SimulationError, match=r"gauss_seidel\) is off"):
        rb.simulate(_off(scene, "redistribute", "gauss_seidel"), "symplectic_euler")