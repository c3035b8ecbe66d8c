"""The default resting speed v_rest = |g|·dt (``collision.world.default_resting_speed``, applied by
``simulate.contact_settings``): the default itself, exactly, and what it decides — a landing slower than
|g|·dt is resting contact (plastic), not a bounce.

Contacts approaching slower than v_rest rest rather than bounce: a bounce slower than |g|·dt would last about
one step (2ε v/|g| ≤ 2ε dt), which the step cannot resolve. Any other factor (½|g|·dt, 2|g|·dt) is a
different simulator, so the default is stated here to the last bit and through its consequence.
"""

import numpy as np
import pytest

from reference import integrators
from reference.scene import scene_from_dict
from reference.simulate import contact_settings, simulate
from validation import builtin

RADIUS = 0.1  # m, the ball's
# The ball's height above its resting height |x_z − r| after it landed: the resting contact holds it to the
# round-off of the contact solve and of the post-stabilisation (~1e-16 m at these sizes); far below the 4 mm
# a bounce at ε v⁻ = 0.04 m/s would rise, v²/(2|g|).
TOL_ON_THE_GROUND = 1e-9
# Round-off of one contact solve on O(0.1) numbers.
TOL_ROUNDOFF = 1e-12


def _ball_scene(gravity, dt, v0=-0.07, gap=1e-4, restitution=0.5, **contact):
    """A ball of radius 0.1 m a gap above a ground plane (normal along −g), moving at v0 along −ĝ: it lands
    at sqrt(v0² + 2|g| gap), 0.083 m/s for the defaults with |g| = 9.81."""
    g = np.asarray(gravity, dtype=float)
    down = g / np.linalg.norm(g)
    return scene_from_dict({
        "name": "slow-landing", "duration": 0.2, "dt": dt, "effects": ["gravity", "contact"],
        "gravity": g.tolist(), "contact": {"restitution": restitution, **contact},
        "bodies": [
            {"name": "ball", "shape": "sphere", "radius": RADIUS, "mass": 1.0,
             "position": (-(RADIUS + gap) * down).tolist(), "velocity": (-v0 * down).tolist()},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": (-down).tolist()},
        ]})


@pytest.mark.parametrize("integrator", ["rk4", "euler", "symplectic_euler", "splitting"])
def test_default_resting_speed_is_g_times_dt_exactly(integrator):
    # |g| = |(3, −4, −12)| = 13 m/s² and dt = 1/128 s are exact in binary, so |g|·dt = 13/128 m/s exactly
    method = integrators.get(integrator)
    scene = _ball_scene([3.0, -4.0, -12.0], 1.0 / 128, v0=-2.0)
    assert contact_settings(scene, method).resting_speed == 13.0 / 128  # dt: the scene's
    assert contact_settings(scene, method, 1.0 / 1024).resting_speed == 13.0 / 1024  # dt: the one run with
    ball_drop = builtin.load("ball-drop")  # a built-in scene with gravity and no resting_speed
    assert ball_drop.contact.resting_speed is None
    g = float(np.linalg.norm(ball_drop.gravity))
    assert contact_settings(ball_drop, method, 1e-3).resting_speed == g * 1e-3


def test_a_given_resting_speed_and_no_gravity_are_not_the_default():
    method = integrators.get("rk4")
    assert contact_settings(_ball_scene([0.0, 0.0, -9.81], 1e-2, resting_speed=1e-3), method).resting_speed == 1e-3
    weightless = _ball_scene([0.0, 0.0, -9.81], 1e-2).replace(effects=("contact",))
    assert contact_settings(weightless, method).resting_speed == 0.0


def test_a_landing_slower_than_g_dt_is_resting_contact_not_a_bounce():
    # dt = 10 ms: |g|·dt = 0.098 m/s. The ball lands at 0.083 m/s — faster than ½|g|·dt = 0.049 m/s — so with the
    # default it is resting contact: one event classed "resting", v_rel⁺ = 0 (plastic, although ε = 0.5), and
    # it stays on the ground. A resting speed of half the default would class it colliding and bounce it at
    # ε v⁻ = 0.04 m/s.
    dt, g = 1e-2, 9.81
    scene = _ball_scene([0.0, 0.0, -g], dt)
    traj = simulate(scene, integrator="rk4")
    landing = traj.events[0]
    assert 0.5 * g * dt < -landing.v_rel_before < g * dt  # the case lies between the default and its half
    assert [e.classification for e in traj.events] == ["resting"]
    assert landing.v_rel_after == 0.0
    assert landing.impulse == pytest.approx(-landing.v_rel_before * 1.0, rel=TOL_ROUNDOFF)  # m |v⁻|: all stopped
    after = traj.t > landing.time + dt
    np.testing.assert_allclose(traj.x[after, 0, 2], RADIUS, rtol=0, atol=TOL_ON_THE_GROUND)
