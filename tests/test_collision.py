"""The simulator with contact, against closed forms: bouncing balls, the Zeno point, Newton's cradle, two boxes
meeting edge on edge, a box landing flat, resting, tunnelling — and that contact code runs only when asked.
"""

import numpy as np
import pytest

from hypothesis import given, settings

import reference as rb
from reference.scene import scene_from_dict
from validation import builtin

from .strategies import bullets

G = 9.81  # m/s², the scenes' gravity
H0 = 0.9  # m, the bouncing balls' drop height (bottom above the plane)
R_BALL = 0.1  # m
T1 = np.sqrt(2 * H0 / G)  # s, first impact

# Integrators exact on a parabola: between impacts they reproduce free fall to round-off.
PARABOLA_EXACT = ["rk4", "rk4_body", "rkmk4", "splitting", "adaptive"]
# Done-when: apexes to 1e-6 relative, impact times to 1e-9 s (exact: 1e-12) for these integrators.
TOL_APEX = 1e-6
TOL_IMPACT_TIME = 1e-9
TOL_EXACT = 1e-12


def impact_time(k, eps):
    """t_k = t1 (1 + 2ε(1 − ε^(k−1))/(1 − ε)): impact k (k = 1, 2, …) of a ball dropped from H0."""
    return T1 * (1 + 2 * eps * (1 - eps ** (k - 1)) / (1 - eps)) if eps < 1 else T1 * (2 * k - 1)


def colliding(traj):
    return [e for e in traj.events if e.classification == "colliding"]


def apexes(traj, eps, kmax):
    """Apex of flight k = 1..kmax, as bottom height + v_z²/(2g) at the sample nearest the middle of the flight
    (for a parabola this is the apex exactly, at any time of the flight)."""
    out = []
    for k in range(1, kmax + 1):
        mid = 0.5 * (impact_time(k, eps) + impact_time(k + 1, eps))
        j = int(np.argmin(np.abs(traj.t - mid)))
        z = traj.x[j, 0, 2] - R_BALL
        vz = traj.p[j, 0, 2] / traj.m[0]
        out.append(z + vz * vz / (2 * G))
    return np.array(out)


def bouncing(eps, duration):
    scene = builtin.resolve({0.5: "bouncing-ball-05", 0.8: "ball-drop", 0.9: "bouncing-ball-09",
                             1.0: "elastic-ball"}[eps])
    return scene.replace(duration=duration, output_dt=1e-3)


# --------------------------------------------------------------------------------------------------
# Bounces
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("eps", [0.5, 0.9])
@pytest.mark.parametrize("dt", [1e-3, 1e-2])
@pytest.mark.parametrize("integrator", PARABOLA_EXACT)
def test_bounce_apexes_and_impact_times_match_the_closed_form(integrator, dt, eps):
    scene = bouncing(eps, impact_time(5, eps) + 1e-3)
    traj = rb.simulate(scene, integrator=integrator, dt=dt)
    hits = colliding(traj)[:5]
    times = np.array([e.time for e in hits])
    np.testing.assert_allclose(times, [impact_time(k, eps) for k in range(1, 6)], rtol=0, atol=TOL_IMPACT_TIME)
    expected = H0 * eps ** (2 * np.arange(1, 5))
    np.testing.assert_allclose(apexes(traj, eps, 4), expected, rtol=TOL_APEX)


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("eps", [0.5, 0.9])
@pytest.mark.parametrize("integrator", PARABOLA_EXACT)
def test_bounce_at_the_smallest_step(integrator, eps):
    scene = bouncing(eps, impact_time(5, eps) + 1e-3)
    traj = rb.simulate(scene, integrator=integrator, dt=1e-4)
    times = np.array([e.time for e in colliding(traj)[:5]])
    np.testing.assert_allclose(times, [impact_time(k, eps) for k in range(1, 6)], rtol=0, atol=TOL_IMPACT_TIME)
    np.testing.assert_allclose(apexes(traj, eps, 4), H0 * eps ** (2 * np.arange(1, 5)), rtol=TOL_APEX)


@pytest.mark.parametrize("eps", [0.5, 0.9])
def test_exact_bounces_to_round_off(eps):
    scene = bouncing(eps, impact_time(9, eps) + 1e-3)
    traj = rb.simulate(scene, integrator="exact")
    times = np.array([e.time for e in colliding(traj)[:9]])
    np.testing.assert_allclose(times, [impact_time(k, eps) for k in range(1, 10)], rtol=TOL_EXACT)
    np.testing.assert_allclose(apexes(traj, eps, 8), H0 * eps ** (2 * np.arange(1, 9)), rtol=TOL_EXACT)
    # each impact returns the ball with ε times its speed: v_rel⁺ = −ε v_rel⁻
    for e in colliding(traj)[:9]:
        assert e.v_rel_after == pytest.approx(-eps * e.v_rel_before, rel=TOL_EXACT)
        assert e.kind == "sphere-plane" and e.bodies == ("ball", "ground")


def test_first_order_integrators_miss_the_impact_times_by_order_dt():
    # euler and symplectic_euler are not exact on a parabola; their impact times are off by O(dt).
    scene = bouncing(0.5, 1.0)
    for name in ("euler", "symplectic_euler"):
        err = abs(colliding(rb.simulate(scene, integrator=name, dt=1e-3))[0].time - T1)
        assert 1e-5 < err < 1e-2


def test_elastic_ball_keeps_its_apex_over_200_bounces():
    traj = rb.simulate(builtin.resolve("elastic-ball"), integrator="exact")
    hits = colliding(traj)
    assert len(hits) >= 200
    apex = apexes(traj, 1.0, 199)
    assert np.max(np.abs(apex / H0 - 1)) < TOL_APEX


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_elastic_ball_keeps_its_apex_with_rk4():
    scene = builtin.resolve("elastic-ball").replace(output_dt=1e-3)
    traj = rb.simulate(scene, integrator="rk4")
    assert np.max(np.abs(apexes(traj, 1.0, 199) / H0 - 1)) < TOL_APEX


# --------------------------------------------------------------------------------------------------
# The Zeno point: infinitely many bounces end in resting contact at t∞
# --------------------------------------------------------------------------------------------------

EPS_ZENO = 0.8
T_INF = T1 * (1 + 2 * EPS_ZENO / (1 - EPS_ZENO))
# Resting contact: the ball's centre moves less than this in 10 s after coming to rest (Done-when).
TOL_REST_DRIFT = 1e-9


def _rest(traj):
    landing = [e for e in traj.events if e.classification == "resting"]
    assert landing, "the ball never came to rest"
    return landing[0].time


SLOW = pytest.mark.slow  # 10-17 s each: the default run keeps the exact and the coarse-step case


@pytest.mark.parametrize("integrator,dt", [("exact", None), pytest.param("rk4", 1e-3, marks=SLOW), ("rk4", 1e-2),
                                           pytest.param("splitting", 1e-3, marks=SLOW),
                                           pytest.param("symplectic_euler", 1e-3, marks=SLOW)])
def test_bounces_end_in_resting_contact_at_t_infinity(integrator, dt):
    scene = builtin.resolve("ball-drop").replace(duration=T_INF + 10.5)
    traj = rb.simulate(scene, integrator=integrator, dt=dt)
    t_rest = _rest(traj)
    v_rest = traj.meta["contact"]["resting_speed"]
    # the bounces slower than v_rest are left out: together they last 2ε v_rest / (g (1 − ε))
    bound = 2 * EPS_ZENO * v_rest / (G * (1 - EPS_ZENO))
    if integrator == "exact":
        assert abs(t_rest - T_INF) < 1e-6  # Done-when
    if integrator != "symplectic_euler":  # first order: its impact times are off by O(dt) already
        assert T_INF - bound - TOL_IMPACT_TIME <= t_rest <= T_INF + TOL_IMPACT_TIME
    # then it rests: no more events, no sinking, no jitter
    assert not [e for e in traj.events if e.time > t_rest + 1e-9]
    after = traj.t >= t_rest + 0.05
    z = traj.x[after, 0, 2]
    assert np.ptp(traj.x[after, 0], axis=0).max() < TOL_REST_DRIFT
    assert abs(z[0] - R_BALL) < TOL_REST_DRIFT
    assert traj.t[after][-1] - traj.t[after][0] >= 10.0


@pytest.mark.parametrize("duration", [2.0, pytest.param(None, marks=pytest.mark.slow)])  # None: the scene's 10 s
def test_a_box_resting_on_the_plane_stays_put(duration):
    traj = rb.simulate(builtin.resolve("box-resting"), integrator="rk4", duration=duration)
    assert np.abs(traj.x[:, 0] - traj.x[0, 0]).max() < TOL_REST_DRIFT
    E = traj.kinetic_energy()[:, 0] + traj.m[0] * G * traj.x[:, 0, 2]
    assert E.max() <= E[0] * (1 + 1e-12)  # no energy gained
    assert traj.events == ()
    assert traj.meta["contact"]["max_residual"] < 1e-12


@pytest.mark.parametrize("restitution", [0.0, 0.5])
def test_a_box_lifting_off_too_slowly_to_get_apart_rests(restitution):
    # A box lying flat 0.1 nm into the ground (within the touching distance: no lift-out) and moving up at
    # 1e-7 m/s: it separates (v_rel > v_leave = 1e-6 v_rest), but gravity turns it round after
    # v/g = 1e-8 s, having risen v²/2g = 5e-16 m, so it never gets apart. Once this was found "touching
    # again at once" at every probe and released again, 1000 times, and the run was refused ("more than
    # 1000 impacts within one step"; box-corner-drop met it at t = 0.98 s under a change of round-off).
    # It rests: no event, a sub-step or so, and the box stays where it lies.
    scene = scene_from_dict({
        "name": "never-leaves", "duration": 0.05, "dt": 1e-3, "effects": ["gravity", "contact"],
        "contact": {"restitution": restitution}, "bodies": [
            {"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0,
             "position": [0, 0, 0.1 - 1e-10], "velocity": [0, 0, 1e-7]},
            {"name": "ground", "shape": "plane", "position": [0, 0, 0], "normal": [0, 0, 1]}]})
    traj = rb.simulate(scene)
    assert traj.events == ()
    assert traj.meta["contact"]["substeps"] <= 2  # held at the first step, not released again
    assert np.abs(traj.x[:, 0, 2] - 0.1).max() <= 1e-10  # never deeper than it started, never lifted off
    assert np.abs(traj.p[-1, 0] / traj.m[0]).max() <= 1e-12  # at rest


# --------------------------------------------------------------------------------------------------
# Impacts between bodies
# --------------------------------------------------------------------------------------------------

TOL_CRADLE = 1e-9  # Done-when


@pytest.mark.parametrize("integrator", ["exact", "rk4", "splitting"])
def test_cradle_with_gaps_passes_the_velocity_down_the_row(integrator):
    traj = rb.simulate(builtin.resolve("cradle-gaps"), integrator=integrator)
    v = traj.p[-1, :, 0] / traj.m
    np.testing.assert_allclose(v, [0, 0, 0, 0, 1.0], atol=TOL_CRADLE)
    times = [e.time for e in colliding(traj)]
    np.testing.assert_allclose(times, [1e-3, 2e-3, 3e-3, 4e-3], atol=TOL_IMPACT_TIME)


def test_touching_cradle_gives_what_the_rounds_law_promises():
    # docs/contact.md: touching contacts are resolved in rounds, the limit of vanishing gaps — for ε = 1
    # and equal masses that is the cradle's answer, all at t = 0.
    traj = rb.simulate(builtin.resolve("cradle-touching"), integrator="exact")
    np.testing.assert_allclose(traj.p[-1, :, 0] / traj.m, [0, 0, 0, 0, 1.0], atol=TOL_CRADLE)
    assert all(e.time == 0.0 for e in traj.events)


def _edge_on_edge():
    scene = builtin.resolve("boxes-edge-on-edge")
    traj = rb.simulate(scene, integrator="exact")
    return scene, traj


def test_boxes_edge_on_edge_conserve_momentum_and_lose_the_closed_form_energy():
    scene, traj = _edge_on_edge()
    (hit,) = colliding(traj)
    assert hit.kind == "edge-edge"
    # n = ea × eb normalised and oriented from the lower box (B) to the upper (A): +z here
    np.testing.assert_allclose(hit.normal, [0, 0, 1], atol=1e-12)
    assert hit.time == pytest.approx((1 - 0.2 * np.sqrt(2)) / 1.5, rel=1e-12)
    P = traj.p.sum(axis=1)
    L = (np.cross(traj.x, traj.p) + traj.L).sum(axis=1)  # about the origin
    scale_p = np.abs(traj.p).max()
    scale_L = np.abs(np.cross(traj.x, traj.p)).max() + np.abs(traj.L).max()
    assert np.abs(P - P[0]).max() <= 1e-12 * scale_p
    assert np.abs(L - L[0]).max() <= 1e-12 * scale_L
    # ΔT = −(1 − ε²)(v_rel⁻)²/(2(wa + wb)), with w = 1/m + (r × n)ᵀ J⁻¹ (r × n) from the state before
    before = int(np.searchsorted(traj.t, hit.time)) - 1
    model = scene.model()
    c, n = np.array(hit.point), np.array(hit.normal)
    w = 0.0
    for i in (0, 1):
        R = traj.R[before, i]
        J_inv = R @ np.linalg.inv(model.J0[i]) @ R.T
        rn = np.cross(c - traj.x[before, i] - traj.p[before, i] / traj.m[i] * (hit.time - traj.t[before]), n)
        w += 1 / traj.m[i] + rn @ J_inv @ rn
    eps = scene.contact.restitution
    dT = traj.kinetic_energy().sum(axis=1)[-1] - traj.kinetic_energy().sum(axis=1)[0]
    assert dT == pytest.approx(-(1 - eps**2) * hit.v_rel_before**2 / (2 * w), rel=1e-12)


@pytest.mark.parametrize("integrator", ["exact", "rk4"])
def test_box_landing_flat_bounces_without_spin(integrator):
    scene = builtin.resolve("box-flat-drop")
    traj = rb.simulate(scene, integrator=integrator, duration=0.4)
    first = [e for e in colliding(traj) if abs(e.time - colliding(traj)[0].time) < 1e-12]
    assert len(first) == 4 and {e.kind for e in first} == {"vertex-face"}
    t1 = np.sqrt(2 * 0.5 / G)
    assert first[0].time == pytest.approx(t1, abs=TOL_IMPACT_TIME)
    after = traj.t > t1
    assert np.abs(traj.omega()[after, 0]).max() <= 1e-9  # Done-when
    for e in first:
        assert e.v_rel_after == pytest.approx(-scene.contact.restitution * e.v_rel_before, rel=1e-9)


def test_box_corner_first_takes_the_closed_form_first_impact():
    # The description's closed form: Δp = (1 + ε) v / w at the corner, ΔT = −(1 − ε²) v²/(2w).
    scene = builtin.resolve("box-corner-drop")
    traj = rb.simulate(scene, integrator="rk4", duration=0.35)
    (hit,) = colliding(traj)
    assert hit.kind == "vertex-face" and hit.time == pytest.approx(np.sqrt(2 * 0.5 / G), abs=1e-8)
    R = traj.R[0, 0]
    J_inv = R @ np.linalg.inv(scene.model().J0[0]) @ R.T
    r = np.array(hit.point) - traj.x[0, 0] - np.array([0, 0, -0.5])  # the corner: the body only fell 0.5 m
    rn = np.cross(r, [0, 0, 1.0])
    w = 1 / 2.0 + rn @ J_inv @ rn
    v = G * np.sqrt(2 * 0.5 / G)
    # v⁻ assumes a fall of exactly 0.5 m; the scene's pose is written to 9 digits, so the fall is 0.5 m only
    # to ~1e-9 m and v⁻ to ~1e-9 relative (measured: the impulse agrees to 1.8e-10)
    assert hit.impulse == pytest.approx(1.5 * v / w, rel=1e-8)


def test_box_dropped_corner_first_settles_on_a_face_without_gaining_energy():
    # Frictionless, under gravity: between impacts the mechanical energy is constant, at impacts it drops,
    # so it never rises; the box ends at rest on a face (here its 0.2 m edge vertical: centre at 0.1 m).
    # Before the next-contact search for held pairs and the position-only correction, it rocked for ever,
    # one impact per step, and gained 3.6e-5 J between samples.
    scene = builtin.resolve("box-corner-drop")
    traj = rb.simulate(scene, integrator="rk4")
    E = traj.kinetic_energy()[:, 0] + traj.m[0] * G * traj.x[:, 0, 2]
    assert np.max(np.diff(E)) <= 1e-12 * E[0]
    # at rest on the face: the centre at 0.1 m to within the contact distance (penetration below it is
    # contact, and is not corrected)
    from reference.collision.world import TOL_TOUCH

    rho = np.linalg.norm([0.2, 0.15, 0.1])  # the box's bounding radius, m
    assert abs(traj.x[-1, 0, 2] - 0.1) <= TOL_TOUCH * rho
    assert np.linalg.norm(traj.omega()[-1, 0]) < 1e-9
    assert max(e.time for e in traj.events) < 1.5  # at rest well before the end (3 s)


def test_tipping_plank_falls_as_the_closed_form_says():
    # A plank 0.6 × 0.05 × 0.05 m standing on one bottom edge at θ0 = 30°, released from rest on a
    # frictionless floor, ε = 0. No horizontal force: the centre of mass falls straight down, and energy
    # gives θ̇(θ)² = 2g(y(θ0) − y(θ)) / ((a cos θ − b sin θ)² + I/m), y = a sin θ + b cos θ, so the far edge
    # lands at T = ∫ dθ/θ̇ (quadrature, independent of the simulator) with v = −2a θ̇(0). Held on its edge, the
    # plank needs contact forces with a torque about its centre; the landing is a new contact of a held pair.
    from scipy.integrate import quad

    length, width, m, th0 = 0.6, 0.05, 1.0, np.radians(30.0)
    a, b = length / 2, width / 2
    inertia = m * (length**2 + width**2) / 12
    height = lambda th: a * np.sin(th) + b * np.cos(th)  # noqa: E731
    rate = lambda th: np.sqrt(2 * G * (height(th0) - height(th)) / ((a * np.cos(th) - b * np.sin(th)) ** 2  # noqa: E731
                                                                      + inertia / m))
    T = quad(lambda th: 1 / rate(th), 0.0, th0, limit=200)[0]
    scene = scene_from_dict({
        "name": "plank", "duration": 0.25, "dt": 1e-3, "effects": ["gravity", "contact"],
        "contact": {"restitution": 0.0}, "bodies": [
            {"name": "plank", "shape": "box", "size": [length, width, width], "mass": m,
             "position": [0, 0, height(th0)], "orientation": [np.cos(th0 / 2), 0, np.sin(th0 / 2), 0]},
            {"name": "floor", "shape": "plane", "position": [0, 0, 0], "normal": [0, 0, 1]}]})
    traj = rb.simulate(scene, integrator="rk4")
    (landing, *_) = colliding(traj)
    # velocity-level resting contact is first order: 7.6e-6 s at dt = 1e-3, 7.6e-7 s at 1e-4 (measured)
    assert landing.time == pytest.approx(T, abs=2e-5)
    assert landing.v_rel_before == pytest.approx(-2 * a * rate(0.0), rel=1e-4)
    assert np.abs(traj.x[:, 0, :2]).max() <= 1e-12  # no horizontal force
    E = traj.kinetic_energy()[:, 0] + m * G * traj.x[:, 0, 2]
    assert np.max(np.diff(E)) <= 1e-12 * E[0]


def test_exact_and_rk4_agree_on_a_tumbling_box():
    # Between impacts the corner-first box tumbles; exact follows the closed-form rotation, rk4 integrates
    # it. rk4's global orientation error at dt = 1e-3 over 0.8 s is ~1e-10 rad (measured here: impact times
    # 3e-11 s apart, R 3.5e-10 apart); the tolerances give that a factor 30, far below what a missing
    # rotation costs (R off by O(1)).
    scene = builtin.resolve("box-corner-drop").replace(duration=0.8)
    ex = rb.simulate(scene, integrator="exact")
    rk = rb.simulate(scene, integrator="rk4")
    t_ex = [e.time for e in colliding(ex)][:4]
    t_rk = [e.time for e in colliding(rk)][:4]
    assert len(t_ex) == 4 and np.allclose(t_ex, t_rk, rtol=0, atol=1e-9)
    j = int(np.searchsorted(ex.t, t_ex[1] + 0.01))  # after two impacts: the box is spinning
    assert np.linalg.norm(ex.omega()[j, 0]) > 1.0
    np.testing.assert_allclose(ex.R[j, 0], rk.R[j, 0], rtol=0, atol=1e-8)


def test_first_order_integrator_lands_without_penetrating():
    # The broad phase predicts a step ballistically; symplectic Euler falls h²g further per step than the
    # parabola, so the prediction needs its margin: a ball 7e-4 m above the plane (between ½gh² and gh² at
    # h = 1e-2 s) must be found in the first step, land there, and never sink into the plane.
    scene = scene_from_dict({
        "name": "low", "duration": 0.05, "dt": 1e-2, "effects": ["gravity", "contact"],
        "contact": {"restitution": 0.5}, "bodies": [
            {"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0, 0, 0.1007]},
            {"name": "ground", "shape": "plane", "position": [0, 0, 0], "normal": [0, 0, 1]}]})
    traj = rb.simulate(scene, integrator="symplectic_euler")
    assert traj.events and traj.events[0].time < 1e-2
    assert traj.meta["contact"]["position_corrections"] == 0
    assert (traj.x[:, 0, 2] - 0.1).min() >= -1e-10


def test_fast_small_sphere_never_tunnels_through_a_thin_wall():
    # Done-when: a 1 cm sphere at 100 m/s against a 1 cm box at dt = 1e-2 (1 m per step)
    traj = rb.simulate(builtin.resolve("bullet-wall"), integrator="rk4", dt=1e-2)
    (hit,) = traj.events
    assert hit.time == pytest.approx(0.005, abs=1e-12)
    assert traj.x[:, 0, 0].max() <= -0.005 + 1e-12  # never past the near face (x = 0) minus its radius
    assert traj.p[-1, 0, 0] / traj.m[0] == pytest.approx(-50.0, rel=1e-12)


@given(bullets())
@settings(max_examples=30, deadline=None)
def test_fast_spheres_never_tunnel_through_thin_boxes(bullet):
    # Conservative advancement's guarantee: however far a step would carry the sphere, it is stopped at
    # the wall's near face (x = 0) and bounces; it is never found beyond it.
    radius, speed, thickness, dt, offset, direction = bullet
    start = np.array([-0.3, offset, 0.0]) - 0.3 * direction  # 0.3 m before the face's point it aims at
    start[0] = min(start[0], -radius - 0.05)
    scene = scene_from_dict({
        "name": "bullet", "duration": 2.0 * abs(start[0]) / (speed * direction[0]) + dt, "dt": dt,
        "effects": ["contact"], "contact": {"restitution": 0.5},
        "bodies": [
            {"name": "bullet", "shape": "sphere", "radius": radius, "mass": 0.01, "position": start.tolist(),
             "velocity": (speed * direction).tolist()},
            {"name": "wall", "shape": "box", "size": [thickness, 2.0, 2.0], "static": True,
             "position": [thickness / 2, 0.0, 0.0]}]})
    traj = rb.simulate(scene, integrator="rk4")
    assert len(colliding(traj)) == 1
    assert traj.x[:, 0, 0].max() <= -radius + 1e-9  # never past the near face
    assert traj.p[-1, 0, 0] < 0  # it came back


def test_billiard_break_conserves_horizontal_momentum_and_never_gains_energy():
    scene = builtin.resolve("billiard-break")
    traj = rb.simulate(scene, integrator="exact", duration=0.5)
    dyn = np.isfinite(traj.m)
    P = traj.p[:, dyn, :2].sum(axis=1)
    assert np.abs(P - P[0]).max() <= 1e-12 * np.abs(P).max()
    E = traj.kinetic_energy()[:, dyn].sum(axis=1) + (traj.m[dyn] * G * traj.x[:, dyn, 2]).sum(axis=1)
    assert np.all(np.diff(E) <= 1e-12 * E[0])
    assert np.abs(traj.x[:, dyn, 2] - scene.bodies[0].radius).max() < 1e-12  # on the table, not in it
    assert len([e for e in traj.events if e.impulse > 0]) > 5  # the rack's touching contacts, in rounds


# --------------------------------------------------------------------------------------------------
# Invariances
# --------------------------------------------------------------------------------------------------


def test_permuting_the_bodies_permutes_the_result():
    scene = builtin.resolve("billiard-break").replace(duration=0.2)
    perm = np.random.default_rng(3).permutation(len(scene.bodies))
    other = scene.replace(bodies=tuple(scene.bodies[k] for k in perm))
    a = rb.simulate(scene, integrator="rk4")
    b = rb.simulate(other, integrator="rk4")
    np.testing.assert_allclose(b.x, a.x[:, perm], atol=1e-12)
    np.testing.assert_allclose(b.p, a.p[:, perm], atol=1e-12)
    assert len(a.events) == len(b.events)


def test_bisection_finds_the_impact_within_its_tolerance():
    from reference.collision.time_of_impact import TOL_BISECTION_TIME

    data = builtin.resolve("bouncing-ball-05").to_dict()
    data["contact"]["toi"] = "bisection"
    scene = scene_from_dict(data).replace(duration=impact_time(3, 0.5) + 1e-3)
    traj = rb.simulate(scene, integrator="rk4")
    for k, e in enumerate(colliding(traj)[:3], 1):
        # the bracket's lower end: early by less than the tolerance (plus round-off of t)
        assert impact_time(k, 0.5) - TOL_BISECTION_TIME - 1e-15 <= e.time <= impact_time(k, 0.5) + 1e-15


def test_collision_only_scene_conserves_momentum_and_energy_budget():
    # Two boxes and two balls thrown at each other in free space: many impacts, no external force. p and L
    # about the origin are conserved; energy never rises for ε < 1 and stays for ε = 1.
    for eps in (0.6, 1.0):
        bodies = [
            {"name": "b1", "shape": "box", "size": [0.3, 0.2, 0.25], "mass": 1.0, "position": [-1, 0, 0],
             "velocity": [2, 0.1, 0], "angular_velocity": [0.5, 1, 0]},
            {"name": "b2", "shape": "box", "size": [0.2, 0.3, 0.2], "mass": 2.0, "position": [1, 0.05, 0.02],
             "velocity": [-1.5, 0, 0.05], "angular_velocity": [0, 0.3, 2]},
            {"name": "s1", "shape": "sphere", "radius": 0.1, "mass": 0.5, "position": [0, 1, 0],
             "velocity": [0, -2, 0]},
            {"name": "s2", "shape": "sphere", "radius": 0.15, "mass": 0.7, "position": [0.02, -1, 0.05],
             "velocity": [0, 2, 0]},
        ]
        scene = scene_from_dict({"name": "melee", "duration": 1.5, "dt": 1e-3, "effects": ["contact"],
                                 "contact": {"restitution": eps}, "bodies": bodies})
        traj = rb.simulate(scene, integrator="exact")  # between impacts the closed form: energy exact
        assert len(colliding(traj)) >= 2
        P = traj.p.sum(axis=1)
        L = (np.cross(traj.x, traj.p) + traj.L).sum(axis=1)
        assert np.abs(P - P[0]).max() <= 1e-12 * np.abs(traj.p).max()
        assert np.abs(L - L[0]).max() <= 1e-11 * (np.abs(np.cross(traj.x, traj.p)).max() + np.abs(traj.L).max())
        E = traj.kinetic_energy().sum(axis=1)
        if eps < 1:
            assert E[-1] < E[0] and np.all(np.diff(E) <= 1e-12 * E[0])
        else:
            np.testing.assert_allclose(E, E[0], rtol=1e-12)


# --------------------------------------------------------------------------------------------------
# Simulate only what the scene calls for
# --------------------------------------------------------------------------------------------------


def test_contact_with_bodies_apart_runs_only_the_broad_phase(monkeypatch):
    from reference.collision import narrow_phase

    def boom(*args, **kwargs):
        raise AssertionError("the narrow phase ran although every body stayed apart")

    monkeypatch.setattr(narrow_phase, "contacts", boom)
    monkeypatch.setattr(narrow_phase, "distance", boom)
    scene = builtin.resolve("ball-drop").replace(duration=0.3)  # falls 0.44 m of its 0.9 m
    traj = rb.simulate(scene, integrator="rk4")
    assert traj.events == () and traj.meta["contact"]["narrow_phase_calls"] == 0


def test_free_flight_never_imports_collision_code():
    # In a fresh interpreter (popping modules here would leave two copies of the shape classes behind)
    import subprocess
    import sys

    code = ("import sys, reference as rb; from validation import builtin; "
            "rb.simulate(builtin.resolve('tennis-racket').replace(duration=0.1), integrator='rk4'); "
            "print([m for m in sys.modules if m.startswith('reference.collision.')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_explain_lists_every_collision_stage():
    text = rb.build_pipeline(builtin.resolve("ball-drop"), "rk4").explain()
    for stage in ("broad phase", "contacts (steps 2, 3)", "classify (step 4)", "impulses (steps 5, 6)",
                  "resting contact", "time of impact (step 1)"):
        assert stage in text
    assert "collision code is never entered" not in text


def test_events_survive_save_and_load(tmp_path):
    traj = rb.simulate(builtin.resolve("cradle-gaps"), integrator="exact")
    path = tmp_path / "cradle.npz"
    traj.save(path)
    back = rb.Trajectory.load(path)
    assert back.events == traj.events


def test_a_body_sent_off_by_an_impact_is_caught_by_the_next_time_of_impact_in_the_step():
    """Within one step of 0.02 s (no gravity, ε = 1): B hits A at 0.005 s and sends it at 10 m/s along the
    diagonal towards C, at rest 0.1 m away (its distance measured at the step's start with speed bound 0), and an
    unrelated pair D–E collides at 0.012 s. A reaches C at 0.005 + 0.1/10 = 0.015 s, and must not pass into it:
    the distances kept from earlier sub-steps bound a pair only over the sub-step whose speed bound they carry
    (a review found C ruled out by its stale bound, A ending 0.05 m inside C)."""
    u, r = np.ones(3) / np.sqrt(3.0), 0.1
    A, D = np.zeros(3), np.array([0.0, 5.0, 0.0])

    def sphere(name, x, v=(0.0, 0.0, 0.0)):
        return {"name": name, "shape": "sphere", "radius": r, "mass": 1.0, "position": [float(c) for c in x],
                "velocity": [float(c) for c in v]}

    scene = scene_from_dict({
        "name": "stale", "duration": 0.04, "dt": 0.02, "output_dt": 0.02, "effects": ["contact"],
        "contact": {"restitution": 1.0, "resting_speed": 1e-3},
        "bodies": [sphere("D", D, (10.0, 0.0, 0.0)), sphere("E", D + [2 * r + 0.12, 0.0, 0.0]), sphere("A", A),
                   sphere("B", A - (2 * r + 0.05) * u, 10 * u), sphere("C", A + (2 * r + 0.1) * u)]})
    traj = rb.simulate(scene, "symplectic_euler")
    hits = {e.bodies: e.time for e in traj.events}
    assert hits[("A", "C")] == pytest.approx(0.015, abs=1e-12)  # in the same step as the other two impacts
    gaps = np.linalg.norm(traj.x[:, 2] - traj.x[:, 4], axis=1) - 2 * r
    assert np.all(gaps >= -1e-12)  # A never inside C
