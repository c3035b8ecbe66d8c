"""The simulator with Coulomb friction, against closed forms: a box on an incline (sliding above tan θ = μ,
sticking below, for any tilt, yaw and box orientation), isotropy, a box sliding to a stop, a sphere that
slides and then rolls, a ball with backspin bouncing back, a stack of boxes, and a box tipping over a table.
"""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from scipy.spatial.transform import Rotation

import reference as rb
from reference.algebra import matrix_to_quat_wxyz
from reference.scene import scene_from_dict
from validation import builtin

G = 9.81  # m/s², the scenes' gravity
BOX = (0.4, 0.3, 0.2)  # m, the incline box
MASS = 2.0  # kg

# Done-when figures of the friction issue.
TOL_ACCELERATION = 1e-4  # relative: sliding acceleration against g (sin θ − μ cos θ)
TOL_ON_PLANE = 1e-6  # m: the sliding box stays on the plane
TOL_STICK = 1e-6  # m: a sticking box moves less than this in 2 s
TOL_STOP_DISTANCE = 1e-4  # relative: the box sliding to a stop
TOL_AFTER_STOP = 1e-9  # m: and then stays
TOL_ROLL_TIME = 1e-4  # relative: the sphere starts rolling at 2 v₀/(7 μ g)
TOL_ROLL_SPEED = 1e-6  # relative: at 5 v₀/7
TOL_STACK = 1e-6  # m: the top of the stack in 10 s
TOL_ISOTROPY = 1e-9  # relative: the same acceleration on the incline turned by any yaw
# The Coulomb residual (De Saxcé misfit, m/s) the active set leaves: round-off of speeds of order 1 m/s.
TOL_RESIDUAL = 1e-12
# Round-off of O(1) velocities, positions and momenta after some 10³ steps (each step adds ~1e-16).
TOL_ROUNDOFF = 1e-12
# A "stick" event's time: the stop is found by a linear formula, exact to round-off; 1e-9 relative leaves
# three orders above what is measured (1e-14) and is still six below a step's granularity.
TOL_EVENT_TIME = 1e-9
# rad/s: a translating box's spin is round-off of torques that balance (~1e-14 measured); a box turned by
# an unbalanced friction torque spins at 1e-3 (the oscillating slip directions did).
TOL_SPIN = 1e-9
# Round-off of energies of order 10 J summed over some 10³ steps.
TOL_ENERGY_ROUNDOFF = 1e-12


def incline_scene(tilt, yaw, spin, mu, eps=0.5, duration=0.5, dt=1e-2):
    """A box at rest, bottom face down, on a plane tilted by ``tilt`` towards the direction ``yaw`` (about z),
    the box turned by ``spin`` about the plane's normal. Gravity −z. Returns (scene, normal, downhill)."""
    q_box = matrix_to_quat_wxyz(Rotation.from_euler("ZYZ", [yaw, tilt, spin]).as_matrix())  # Rz(yaw) Ry(tilt) Rz(spin)
    n = np.array([np.sin(tilt) * np.cos(yaw), np.sin(tilt) * np.sin(yaw), np.cos(tilt)])
    downhill = np.array([np.cos(tilt) * np.cos(yaw), np.cos(tilt) * np.sin(yaw), -np.sin(tilt)])
    scene = scene_from_dict({
        "name": "incline", "duration": duration, "dt": dt, "effects": ["gravity", "contact", "friction"],
        "gravity": [0, 0, -G], "contact": {"restitution": eps, "friction": mu}, "bodies": [
            {"name": "box", "shape": "box", "size": list(BOX), "mass": MASS,
             "position": list(0.5 * BOX[2] * n), "orientation": list(q_box)},
            {"name": "incline", "shape": "plane", "position": [0, 0, 0], "normal": list(n)}]})
    return scene, n, downhill


def sliding_acceleration(traj, downhill):
    """The box's acceleration along the slope from its velocities (exact under constant forces)."""
    v = traj.p[:, 0] / MASS @ downhill
    return np.polyfit(traj.t, v, 1)[0]


# --------------------------------------------------------------------------------------------------
# The incline: the lecture's example of resting contact
# --------------------------------------------------------------------------------------------------


@given(st.floats(np.radians(5), np.radians(60)), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi),
       st.floats(0.05, 1.2), st.sampled_from([0.0, 0.5]))
@example(np.radians(30), 1.0, 0.470703125, 0.3, 0.5)  # the box turned on the slope: slip directions oscillated
@settings(max_examples=12, deadline=None)
def test_incline_slides_above_tan_theta_and_sticks_below(tilt, yaw, spin, mu, eps):
    # Coulomb: on a plane tilted by θ the box slides with a = g (sin θ − μ cos θ) if tan θ > μ, else it is
    # held. Velocity-level contact with constant forces over a step is exact for a translating box, so the
    # acceleration is checked at a coarse step; restitution must never act (the box neither hops nor
    # bounces). Cases within 5 % of the boundary tan θ = μ are left out (there a → 0).
    ratio = np.tan(tilt) / mu
    if abs(ratio - 1.0) < 0.05:
        return
    scene, n, downhill = incline_scene(tilt, yaw, spin, mu, eps)
    traj = rb.simulate(scene, integrator="rk4")
    x = traj.x[:, 0]
    assert not [e for e in traj.events if e.classification == "colliding"]  # no hop
    assert np.ptp(x @ n) <= TOL_ON_PLANE
    assert np.max(np.linalg.norm(traj.omega()[:, 0], axis=1)) <= TOL_SPIN  # it does not turn
    assert traj.meta["contact"]["max_residual"] <= TOL_RESIDUAL
    if ratio > 1.0:
        expected = G * (np.sin(tilt) - mu * np.cos(tilt))
        assert sliding_acceleration(traj, downhill) == pytest.approx(expected, rel=TOL_ACCELERATION)
        across = x - x[0] - np.outer((x - x[0]) @ downhill, downhill)
        assert np.max(np.linalg.norm(across, axis=1)) <= TOL_ON_PLANE  # straight down the slope
    else:
        long = scene.replace(duration=2.0)
        held = rb.simulate(long, integrator="rk4").x[:, 0]
        assert np.max(np.linalg.norm(held - held[0], axis=1)) <= TOL_STICK


# incline-stick (11-16 s) in the slow run; the default run has sticking in test_incline_slides_above_tan_theta_and_sticks_below
@pytest.mark.parametrize("name", ["incline-slide", pytest.param("incline-stick", marks=pytest.mark.slow), "incline-yawed"])
def test_builtin_inclines_match_their_closed_forms(name):
    scene = builtin.resolve(name)
    ground = scene.bodies[1]
    n = np.asarray(ground.normal, dtype=float)
    tilt = np.arccos(n[2])
    mu = scene.contact.friction
    traj = rb.simulate(scene, integrator="rk4")
    d = np.linalg.norm(traj.x[:, 0] - traj.x[0, 0], axis=1)
    assert not traj.events
    if np.tan(tilt) > mu:
        a = G * (np.sin(tilt) - mu * np.cos(tilt))
        np.testing.assert_allclose(d[1:], 0.5 * a * traj.t[1:] ** 2, rtol=TOL_ACCELERATION)
        assert d[-1] == pytest.approx(4.71257, rel=1e-5)  # as the description says
    else:
        assert d.max() <= TOL_STICK


def test_exact_gives_the_incline_as_rk4_does():
    # The sliding box feels no torque (friction's moment is balanced by the normal forces' shift to the front
    # corners), so the closed-form motion runs it: the same distance to round-off.
    scene = builtin.resolve("incline-slide")
    ex = rb.simulate(scene, integrator="exact")
    rk = rb.simulate(scene, integrator="rk4")
    np.testing.assert_allclose(ex.x[:, 0], rk.x[:, 0], rtol=0, atol=TOL_ROUNDOFF)


@given(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))
@example(1.0, 0.470703125)  # found by hypothesis: the plain slip-direction iteration oscillated (now Newton's)
@settings(max_examples=8, deadline=None)
def test_incline_is_isotropic_in_yaw(yaw, spin):
    # The circular cone has no preferred direction: turning the incline (and the box on it) about the vertical
    # changes nothing but the direction. A pyramid would change the acceleration by up to tens of %.
    tilt, mu = np.radians(30), 0.3
    reference_scene, _, down0 = incline_scene(tilt, 0.0, 0.0, mu)
    a0 = sliding_acceleration(rb.simulate(reference_scene, integrator="rk4"), down0)
    scene, _, downhill = incline_scene(tilt, yaw, spin, mu)
    a = sliding_acceleration(rb.simulate(scene, integrator="rk4"), downhill)
    assert a == pytest.approx(a0, rel=TOL_ISOTROPY)
    assert a0 == pytest.approx(G * (np.sin(tilt) - mu * np.cos(tilt)), rel=TOL_ISOTROPY)


# --------------------------------------------------------------------------------------------------
# Sliding to a stop, rolling, bouncing with spin
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("integrator", ["rk4", "exact", "splitting"])
def test_box_slides_to_a_stop_after_v0_squared_over_2_mu_g(integrator):
    scene = builtin.resolve("box-slide-stop")
    (box, _) = scene.bodies
    v0 = np.linalg.norm(box.velocity)
    mu = scene.contact.friction
    traj = rb.simulate(scene, integrator=integrator)
    x = traj.x[:, 0]
    stops = [e for e in traj.events if e.classification == "stick"]
    assert stops and stops[0].time == pytest.approx(v0 / (mu * G), rel=TOL_EVENT_TIME)  # found inside its step
    distance = np.linalg.norm(x[-1] - x[0])
    assert distance == pytest.approx(v0**2 / (2 * mu * G), rel=TOL_STOP_DISTANCE)
    after = traj.t > stops[0].time + 1e-9
    assert np.max(np.linalg.norm(x[after] - x[-1], axis=1)) <= TOL_AFTER_STOP
    direction = (x[-1] - x[0]) / distance
    np.testing.assert_allclose(direction, box.velocity / v0, atol=TOL_ROUNDOFF)  # no turning off course


def test_sliding_sphere_rolls_from_2v0_over_7_mu_g_at_5v0_over_7():
    scene = builtin.resolve("sphere-roll")
    (ball, _) = scene.bodies
    v0, mu, r, m = ball.velocity[0], scene.contact.friction, ball.radius, ball.mass
    traj = rb.simulate(scene, integrator="rk4")
    (stick,) = [e for e in traj.events if e.classification == "stick"]
    assert stick.time == pytest.approx(2 * v0 / (7 * mu * G), rel=TOL_ROLL_TIME)
    rolling = traj.t > stick.time
    v = traj.p[rolling, 0, 0] / m
    w = traj.omega()[rolling, 0, 1]
    np.testing.assert_allclose(v, 5 * v0 / 7, rtol=TOL_ROLL_SPEED)
    np.testing.assert_allclose(w * r, 5 * v0 / 7, rtol=TOL_ROLL_SPEED)  # rolls: ω r = v
    E = traj.kinetic_energy()[:, 0]
    assert E[0] - E[-1] == pytest.approx(m * v0**2 / 7, rel=TOL_EVENT_TIME)  # the slip work (the stop's round-off)
    before = (traj.t > 0.05) & (traj.t < stick.time)  # sliding: v = v₀ − μ g t, ω r = (5/2) μ g t
    np.testing.assert_allclose(traj.p[before, 0, 0] / m, v0 - mu * G * traj.t[before], rtol=TOL_ROUNDOFF)
    np.testing.assert_allclose(traj.omega()[before, 0, 1] * r, 2.5 * mu * G * traj.t[before], rtol=TOL_ROUNDOFF)


def test_ball_with_backspin_bounces_back():
    # Gross slip through the impact (9 m/s > (7/2) μ (1 + ε) V = 6.3 m/s): normal impulse (1 + ε) m V, friction
    # μ (1 + ε) m V against the slip; v_x 1 → −0.8 m/s, ω_y −80 → −35 rad/s, v_z → +εV.
    scene = builtin.resolve("backspin-bounce")
    (ball, _) = scene.bodies
    m, r, mu, eps = ball.mass, ball.radius, scene.contact.friction, scene.contact.restitution
    V = np.sqrt(2 * G * (ball.position[2] - r))
    traj = rb.simulate(scene, integrator="rk4")
    (hit,) = [e for e in traj.events if e.classification == "colliding"]
    assert hit.time == pytest.approx(V / G, rel=TOL_EVENT_TIME)
    assert hit.impulse == pytest.approx((1 + eps) * m * V, rel=TOL_ROUNDOFF)
    j = traj.t > hit.time
    J_t = mu * (1 + eps) * m * V
    np.testing.assert_allclose(traj.p[j, 0, 0] / m, ball.velocity[0] - J_t / m, rtol=TOL_ROUNDOFF)
    I = 0.4 * m * r * r
    np.testing.assert_allclose(traj.omega()[j, 0, 1], ball.angular_velocity[1] + r * J_t / I, rtol=TOL_ROUNDOFF)
    assert traj.p[-1, 0, 0] < 0.0  # it comes back


# --------------------------------------------------------------------------------------------------
# Stacking and tipping
# --------------------------------------------------------------------------------------------------


def test_three_box_stack_stands_still():
    scene = builtin.resolve("box-stack")
    traj = rb.simulate(scene, integrator="rk4")
    top = traj.index("top")
    assert np.max(np.linalg.norm(traj.x[:, top] - traj.x[0, top], axis=1)) <= TOL_STACK
    assert not traj.events
    E = traj.kinetic_energy().sum(axis=1) + G * (traj.m[None, :3] * traj.x[:, :3, 2]).sum(axis=1)
    assert np.max(E - E[0]) <= TOL_ENERGY_ROUNDOFF * E[0]
    assert traj.meta["contact"]["max_residual"] <= TOL_RESIDUAL


def test_box_pivots_over_the_table_edge_on_its_energy_curve():
    # While friction holds the edge, the box turns about it: the centre on a circle of radius ρ about the edge
    # and ½ I_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ)). Velocity-level contact is first order at a pivot (each
    # constant-force step leaves the pivot's material point off its circle by O(|ω|² ρ h²)): the rate is
    # 1.0e-3 off (relative) at 0.15 s at dt = 1e-3 and the centre 9e-6 m off the circle (measured); the
    # tolerances allow twice that. Past θ ≈ 0.54 rad the closed form's friction demand exceeds μ = 0.8.
    scene = builtin.resolve("box-tipping").replace(duration=0.16)
    traj = rb.simulate(scene, integrator="rk4")
    m, d, c = 2.0, 0.05, 0.1
    rho, phi0 = np.hypot(d, c), np.arctan2(d, c)
    I_e = m * (0.4**2 + 0.2**2) / 12 + m * rho**2
    R = traj.R[:, 0]
    theta = np.arctan2(R[:, 0, 2], R[:, 2, 2])
    rate = np.sqrt(2 * m * G * rho * (np.cos(phi0) - np.cos(phi0 + theta)) / I_e)
    late = traj.t > 0.05
    np.testing.assert_allclose(traj.omega()[late, 0, 1], rate[late], rtol=2e-3)
    x = traj.x[:, 0]
    assert np.max(np.abs(np.hypot(x[:, 0] - 0.5, x[:, 2] - 0.8) - rho)) <= 2e-5
    assert not [e for e in traj.events if e.classification == "colliding"]
    assert np.all(np.abs(x[:, 1]) <= TOL_ROUNDOFF)  # symmetric: no sideways motion


def test_the_filers_box_dropped_onto_the_slope_with_the_lectures_euler_comes_to_rest_flat():
    # Issue 23 item 3 with the filer's scene, as found by an audit (its energy line was the issue's -2.437 at
    # 4c1012b): the box of the test below released 2 cm above the incline, whose normal is typed to four digits,
    # (0.342, 0, 0.9397) - 0.0004 degrees off the box's 20 degrees, so it lands on its rear edge and the front edge
    # comes down last. It used to hover for ever: the front corners, loaded across their 5.3 um gap, were given
    # the speed d/h that closes it, and the next step's plastic landing took that speed away before explicit
    # Euler (which moves with the velocity at the step's start) could use it - frozen 2.7 um up with |v| =
    # 2.7e-3 m/s, no stop event. A held contact closing its own gap is not a landing (world._respond).
    theta = np.radians(20.0)
    n = np.array([np.sin(theta), 0.0, np.cos(theta)])
    downhill = np.array([np.cos(theta), 0.0, -np.sin(theta)])
    scene = scene_from_dict({
        "name": "incline-drop", "duration": 2.0, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.2, "friction": 0.5},
        "bodies": [{"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0, "position": (0.12 * n).tolist(),
                    "orientation": [float(np.cos(theta / 2)), 0.0, float(np.sin(theta / 2)), 0.0],
                    "velocity": (2.0 * downhill).tolist()},
                   {"name": "incline", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.342, 0.0, 0.9397]}]})
    traj = rb.simulate(scene, "euler")
    assert [e for e in traj.events if e.classification == "stick"]  # it stops, and says so
    assert np.linalg.norm(traj.p[-1, 0]) <= 1e-9 and np.linalg.norm(traj.L[-1, 0]) <= 1e-9
    plane = np.array([0.342, 0.0, 0.9397]) / np.linalg.norm([0.342, 0.0, 0.9397])
    half = np.array([0.2, 0.15, 0.1])
    bottom = np.array([[a, b, -1.0] for a in (-1, 1) for b in (-1, 1)]) * half
    heights = (traj.x[-1, 0] + bottom @ traj.R[-1, 0].T) @ plane
    assert np.max(np.abs(heights)) <= 1e-9  # all four bottom corners on the plane: flat, not on its rear edge


def test_the_lectures_euler_brings_a_box_thrown_down_a_slope_to_rest_on_it():
    # Issue 23's case, as reconstructed: a 0.4 × 0.3 × 0.2 m box on a 20° incline (μ = 0.5 > tan 20°, ε = 0.2)
    # thrown at 2 m/s downhill decelerates at g (μ cos θ − sin θ) and stops at v0 / that = 1.5946 s; with the
    # lecture's explicit Euler it must stop there (a stick event, within a step: the stop is found inside the
    # step from the slip's linear fall), stay at rest (|v| at round-off) and on the plane (no hovering, no
    # sinking), at the cost of a flat-ground run (its narrow-phase calls: two per pair and step, the contacts
    # and the rocking test at the step's end; a step cut again and again, as reported, makes thousands)
    theta, mu, v0, g, dt = np.radians(20.0), 0.5, 2.0, 9.81, 1e-3
    n = np.array([np.sin(theta), 0.0, np.cos(theta)])
    downhill = np.array([np.cos(theta), 0.0, -np.sin(theta)])
    scene = scene_from_dict({
        "name": "incline-throw", "duration": 1.8, "dt": dt, "effects": ["gravity", "contact", "friction"],
        "gravity": [0.0, 0.0, -g], "contact": {"restitution": 0.2, "friction": mu},
        "bodies": [{"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 1.0, "position": (0.1 * n).tolist(),
                    "orientation": [float(np.cos(theta / 2)), 0.0, float(np.sin(theta / 2)), 0.0],
                    "velocity": (v0 * downhill).tolist()},
                   {"name": "incline", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": n.tolist()}]})
    traj = rb.simulate(scene, "euler")
    t_stop = v0 / (g * (mu * np.cos(theta) - np.sin(theta)))
    stops = [e.time for e in traj.events if e.classification == "stick"]
    assert stops and abs(stops[0] - t_stop) <= dt
    assert np.linalg.norm(traj.p[-1, 0]) <= 1e-9 and np.linalg.norm(traj.L[-1, 0]) <= 1e-9
    half = np.array([0.2, 0.15, 0.1])
    corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * half
    heights = (traj.x[-1, 0] + corners @ traj.R[-1, 0].T) @ n
    assert abs(heights.min()) <= 1e-9  # resting on the plane, not 2.7 µm above it
    assert traj.meta["contact"]["narrow_phase_calls"] <= 2.01 * round(1.8 / dt)  # no cut steps piling up
