"""The built-in scenes of persistent contact at the acceleration level (box-pivot, ball-over-edge, box-rocking,
ball-incline-flat) against answers found without the simulator (``validation.persistent``).

The fast tests check that each scene is the one its answer is for and that the answers hold what the
mechanics says of them (the rocking ratio from the impulse written out with vectors, not from its formula);
the slow ones run each scene as a user gets it (``rigid simulate NAME``: rk4, dt = 1e-3) and hold it to the
answer at the tolerances of issue 21's Done-when.
"""

import numpy as np
import pytest

import reference as rb
from reference.collision.world import TOL_TOUCH
from reference.scene import scene_from_dict
from validation import builtin, compare, persistent

# rad, m, relative: the bounds for rk4 at dt = 1e-3 (measured: tilt 4.7e-12 rad, the ball's path 5.6e-11 m, the
# energies 6e-13 and 4.3e-12 relative)
TOL_TILT = 1e-8
TOL_PATH = 1e-8
TOL_ENERGY = 1e-9
# relative: the lift-off and the slip are located by Brent on the force's indicator to round-off of the step's
# motion (measured 2e-12 s on the slip, 9e-11 relative on the lift-off)
TOL_EVENT = 1e-9
# A landing is located inside the touching band (world.TOL_TOUCH × the sizes, δ = 3.5e-10 m for this box on a plane):
# at 0.27 m/s the impact comes δ/v ≈ 1.3e-9 s after the closed form's instant, and the held edge stays that deep until
# the lift-out moves it out (positions only), which raises the potential energy by at most m|g|δ (3.4e-9 J) per
# landing: the energies after landing k are held to k m|g|δ, the largest rise between samples to m|g|δ.
LANDING_SPEED_FLOOR = 0.2  # m/s: the rocking box lands at 0.27 and 0.23 m/s, above this
ROUNDOFF = 1e-12  # the closed forms' own arithmetic (a few float operations on the scene's numbers)


def _touch_depth(scene):
    box = scene.bodies[0]
    return TOL_TOUCH * 0.5 * float(np.linalg.norm(box.size))  # the plane's own size counts 0


def _same_scene(name, made):
    a, b = builtin.resolve(name).to_dict(), made.to_dict()
    for key in ("name", "description", "duration"):
        a.pop(key), b.pop(key)
    assert a == b


# --- fast: the scenes are those of the answers, and the answers are right --------------------------------------


def test_box_pivot_is_validation_persistents_box():
    _same_scene("box-pivot", persistent.box_scene("acceleration"))
    tilt0, w, h, g, m, mu = persistent.pivot_of(builtin.resolve("box-pivot"))
    assert abs(tilt0 - persistent.BOX_TH0) < ROUNDOFF and (w, h, g, m, mu) == (0.2, 0.6, 9.81, 1.0, 1.0)


def test_box_rocking_is_the_box_released_at_ten_degrees():
    _same_scene("box-rocking", persistent.box_scene("acceleration", tilt0=np.radians(10.0)))
    tilt0, w, h, *_ = persistent.pivot_of(builtin.resolve("box-rocking"))
    assert abs(tilt0 - np.radians(10.0)) < ROUNDOFF and tilt0 < np.arctan2(w, h)  # its centre is over its base


def test_ball_over_edge_is_validation_persistents_ball():
    _same_scene("ball-over-edge", persistent.ball_scene("acceleration"))
    th0, v0, r, g, edge = persistent.over_edge_of(builtin.resolve("ball-over-edge"))
    assert abs(th0 - persistent.BALL_TH0) < ROUNDOFF and abs(v0 - persistent.V0) < ROUNDOFF
    np.testing.assert_allclose(edge, persistent.EDGE, atol=ROUNDOFF)


def test_the_rocking_ratio_is_the_impulse_at_the_new_edge():
    """ω⁺/ω⁻ from the impulse written out: the box flat, turning at ω⁻ about the edge O = (+w/2, −h/2) (relative
    to the centre, x–z plane), lands on O' = (−w/2, −h/2); an impulse P at O' alone (plastic: O' stops; the box
    turns about O' after it). Solve m Δv = P, J Δω = r' × P with v⁺(O') = 0 for P (3 unknowns in the plane), then
    ω⁺. Against 1 − (3/2) sin²α."""
    w, h, m = 0.2, 0.6, 1.0
    J = m * (w * w + h * h) / 12.0  # about y, through the centre
    omega = -1.0  # about y; the top moves toward −x: the box falls back about O onto O'
    O, O2 = np.array([w / 2, -h / 2]), np.array([-w / 2, -h / 2])

    def velocity(v, om, r):  # v + ω ŷ × r in the x–z plane: ŷ × (x, z) = (z, −x)
        return v + om * np.array([r[1], -r[0]])

    v = -velocity(np.zeros(2), omega, O)  # the centre's velocity so that O is at rest
    # unknowns P = (Px, Pz): v⁺ = v + P/m, ω⁺ = ω + (r' × P)_y / J with (r × P)_y = r_z P_x − r_x P_z
    A = np.array([[1.0 / m + O2[1] * O2[1] / J, -O2[1] * O2[0] / J],
                  [-O2[0] * O2[1] / J, 1.0 / m + O2[0] * O2[0] / J]])
    P = np.linalg.solve(A, -velocity(v, omega, O2))
    omega_after = omega + (O2[1] * P[0] - O2[0] * P[1]) / J
    assert omega_after / omega == pytest.approx(persistent.rocking_ratio(w, h), abs=ROUNDOFF)
    assert P[1] > 0.0  # the ground pushes up: a real impulse, not a pull


def test_the_rocking_closed_form_adds_up():
    """The energies fall by r² of what is above the rest; the later landings come after twice the fall from the
    amplitude (the rise and the fall are mirror images)."""
    c = persistent.rocking_closed(np.radians(10.0), impacts=3)
    rest = persistent.M * persistent.G * persistent.H / 2
    above0 = persistent.M * persistent.G * persistent.D * (np.cos(persistent.ALPHA - np.radians(10.0))
                                                           - np.cos(persistent.ALPHA))
    for k, E in enumerate(c["energies"], start=1):
        assert E - rest == pytest.approx(c["ratio"] ** (2 * k) * above0, rel=1e-12)
    gaps = np.diff(c["times"])
    assert np.all(gaps < 2 * c["times"][0]) and np.all(np.diff(gaps) < 0)  # lower amplitudes rock faster


def test_the_rocking_times_are_the_quadrature_of_the_pendulum():
    """Each rock's fall time from rest at the amplitude θa to the landing, T(θa) = ∫₀^θa dθ / θ̇(θ) with θ̇ from
    energy, θ̇² = (2 m g d / J_e)(cos(α − θ) − cos(α − θa)) — with θ = θa (1 − u²) to take the root singularity
    at θa out of the integrand — against rocking_closed's landing times (an ODE with a terminal event): t₁ = T(θ0),
    then twice T(θ_k) between landings k and k + 1 (a rise and a mirror-image fall)."""
    from scipy.integrate import quad

    w, h, g, m = persistent.W, persistent.H, persistent.G, persistent.M
    d, alpha, J_e = 0.5 * np.hypot(w, h), np.arctan2(w, h), m * (w * w + h * h) / 3.0

    def fall(amplitude):
        def integrand(u):
            theta = amplitude * (1.0 - u * u)
            drop = np.cos(alpha - amplitude) - np.cos(alpha - theta)  # ≥ 0: the centre is lower at θ < θa
            return 2.0 * amplitude * u / np.sqrt(2.0 * m * g * d * drop / J_e)
        return quad(integrand, 0.0, 1.0, epsabs=0.0, epsrel=1e-12, limit=200)[0]

    closed = persistent.rocking_closed(np.radians(10.0), impacts=3)
    rest = m * g * h / 2
    amplitudes = [np.radians(10.0)] + [alpha - np.arccos(np.cos(alpha) + (E - rest) / (m * g * d))
                                      for E in closed["energies"][:2]]
    expected = np.cumsum([fall(amplitudes[0]), 2 * fall(amplitudes[1]), 2 * fall(amplitudes[2])])
    np.testing.assert_allclose(closed["times"], expected, rtol=1e-9)  # the ODE's rtol 1e-13, the quadrature's 1e-12


def test_the_answers_refuse_scenes_they_do_not_fit():
    mirrored = persistent.box_scene().to_dict()  # x → −x: on its −x edge, tipping toward −x
    box = mirrored["bodies"][0]
    box["position"][0], box["orientation"][2] = -box["position"][0], -box["orientation"][2]
    with pytest.raises(ValueError, match="tilted toward"):  # the pendulum is the +x edge's
        persistent.pivot_of(scene_from_dict(mirrored))
    with pytest.raises(ValueError, match="plastic rocking box"):  # its centre beyond its base: it tips over
        persistent.rocking_of(persistent.box_scene(tilt0=np.radians(30.0)))
    with pytest.raises(ValueError, match="slips at"):  # friction lets go before the tilt is compared
        compare.expected(persistent.box_scene(mu=0.3).replace(name="box-pivot"), "edge-pivot")
    assert persistent.slip_time(mu=0.1) == 0.0  # |f_t| > μ f_n at the release


def test_the_slip_time_is_where_the_ground_force_leaves_the_cone():
    t = persistent.slip_time()
    for s, inside in ((t - 1e-6, True), (t + 1e-6, False)):
        fx, fz = persistent.box_ground_force(s)
        assert (abs(fx) < persistent.MU * fz) == inside
    assert persistent.slip_time(mu=100.0) is None or persistent.slip_time(mu=100.0) > t


# --- the ball from the incline onto the flat -------------------------------------------------------------------

# rk4 is exact on a constant acceleration (the roll down the slope, the roll on the flat) and the landing is a root
# of the exact time of impact: a run at any dt is the closed form to round-off of its steps (measured at dt = 1e-2,
# 100 steps: 4e-16 m, 3e-16 s, 1.3e-15 m/s, either level; at 1e-3, 1000 steps: 7e-15 m, 2e-15 s, 1e-14 m/s).
TOL_ROLL = 1e-12


def _roll():
    scene = builtin.resolve("ball-incline-flat")
    return scene, persistent.roll_of(scene)


def test_the_roll_and_the_landing_are_newton_euler_written_out():
    """The rolling acceleration from the three equations of rolling as one linear system, and the landing from
    the impulse–momentum equations with vectors (the ground's normal impulse and friction at the point r below
    the centre; ε = 0 and no slip after), not from ``roll_closed``'s formulas."""
    scene, (c0, theta, r, k, g, z_ground) = _roll()
    m = float(scene.bodies[0].mass)
    I = k * m * r * r
    closed = persistent.roll_closed(c0, theta, r, k, g, z_ground)
    # energy, rolling: ½ m (1 + k) v² = m g Δz at the landing, the centre down from z0 to z_ground + r
    assert abs(0.5 * (1.0 + k) * closed["v_land"] ** 2 - g * (c0[2] - z_ground - r)) <= ROUNDOFF
    # rolling: m a = m g sin θ − f, I α = f r, a = α r  (unknowns a, α, f; f up the slope)
    a, _, f = np.linalg.solve([[m, 0.0, 1.0], [0.0, I, -r], [1.0, -r, 0.0]], [m * g * np.sin(theta), 0.0, 0.0])
    assert abs(a - closed["a"]) <= ROUNDOFF * a and abs(a - 5.0 / 7.0 * g * np.sin(theta)) <= ROUNDOFF * a
    assert abs(f / (m * g * np.cos(theta)) - closed["rolling_friction"]) <= ROUNDOFF
    assert closed["rolling_friction"] <= scene.contact.friction and closed["friction_ratio"] <= scene.contact.friction
    # where it lands: the centre r above the ground, still r from the slope's plane
    n_slope = np.array([np.sin(theta), 0.0, np.cos(theta)])
    c = closed["c_land"]
    assert abs(c[2] - (z_ground + r)) <= ROUNDOFF and abs(n_slope @ c - r) <= ROUNDOFF
    assert abs(0.5 * a * closed["t_land"] ** 2 - np.linalg.norm(c - c0)) <= ROUNDOFF
    # the landing: rolling down the slope before it (the contact point on the slope still), then the impulse
    v = closed["v_land"] * closed["slope"]
    w = closed["v_land"] / r * np.array([0.0, 1.0, 0.0])
    assert np.allclose(v + np.cross(w, -r * n_slope), 0.0, atol=ROUNDOFF)
    rho = np.array([0.0, 0.0, -r])  # centre → the ground's contact point

    def after(P):
        return v + P / m, w + np.cross(rho, P) / I

    def conditions(P):  # normal velocity 0 (ε = 0), and no slip at the ground's point
        v1, w1 = after(P)
        return np.array([v1[2], (v1 + np.cross(w1, rho))[0]])

    zero = conditions(np.zeros(3))
    M = np.column_stack([conditions(np.array([0.0, 0.0, 1.0])) - zero, conditions(np.array([1.0, 0.0, 0.0])) - zero])
    P_n, P_t = np.linalg.solve(M, -zero)
    v1, w1 = after(np.array([P_t, 0.0, P_n]))
    assert abs(v1[0] - closed["v_after"]) <= ROUNDOFF and abs(v1[2]) <= ROUNDOFF
    assert abs(P_t / P_n - closed["friction_ratio"]) <= ROUNDOFF and P_n > 0.0
    assert n_slope @ v1 > 0.0  # the slope's contact leaves: it takes no impulse
    lost = 0.5 * m * (v @ v - v1 @ v1) + 0.5 * I * (w @ w - w1 @ w1)
    assert abs(lost - m * closed["energy_lost_per_kg"]) <= ROUNDOFF


def test_roll_of_refuses_scenes_it_does_not_fit():
    scene = builtin.resolve("ball-incline-flat")
    moving, hovering, flat, bouncy, smooth = (scene.to_dict() for _ in range(5))
    moving["bodies"][0]["velocity"] = [0.1, 0.0, 0.0]
    hovering["bodies"][0]["position"][2] += 1e-3
    flat["bodies"][1]["normal"] = [-0.5, 0.0, 0.8660254037844386]  # falls toward −x
    bouncy["contact"]["restitution"] = 0.5
    smooth["effects"] = ["gravity", "contact"]  # μ is then 0, whatever [contact] says
    for changed, what in ((moving, "at rest"), (hovering, "at rest"), (flat, "normal"), (bouncy, "plastic"),
                          (smooth, "plastic")):
        with pytest.raises(ValueError, match=what):
            persistent.roll_of(scene_from_dict(changed))
    with pytest.raises(ValueError, match="before the ball lands"):
        compare.expected(scene.replace(duration=0.5), "incline-to-flat")


@pytest.mark.parametrize("level", ["acceleration", "velocity"])
def test_the_ball_rolls_lands_and_rolls_on_as_the_closed_form(level):
    """At dt = 1e-2 (rk4 is exact here: ``TOL_ROLL``), either level of persistent contact."""
    import dataclasses

    scene, where = _roll()
    scene = scene.replace(dt=1e-2, contact=dataclasses.replace(scene.contact, persistent=level))
    traj = rb.simulate(scene, "rk4")
    kind = compare.CLOSED_FORMS["ball-incline-flat"]
    measured, exact = compare.MEASURES[kind](scene, traj), compare.expected(scene, kind)
    for key, value in exact.items():
        assert abs(measured[key] - value) <= TOL_ROLL * max(1.0, abs(value)), (key, measured[key], value)
    v_exact, w_exact = persistent.roll_velocity(traj.t, *where)
    v = traj.p[:, 0] / traj.m[0]
    r = where[2]  # ω = |v|/r: its tolerance is the speed's over r
    assert np.max(np.abs(v - v_exact)) <= TOL_ROLL and np.max(np.abs(traj.omega()[:, 0] - w_exact)) <= TOL_ROLL / r
    landings = [e for e in traj.events if e.classification == "colliding"]
    assert len(landings) == 1 and set(landings[0].bodies) == {"ball", "ground"}  # one landing, no chatter
    E = compare.mechanical_energy(scene, traj)
    before, after = traj.t < exact["landing time [s]"], traj.t > exact["landing time [s]"]
    assert np.ptp(E[before]) <= TOL_ROLL * E[0] and np.ptp(E[after]) <= TOL_ROLL * E[0]  # rolling does no work


# --- slow: each scene as a user runs it, against its answer -------------------------------------------------


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in ("box-pivot", "ball-over-edge", "box-rocking"):
        scene = builtin.resolve(name)
        out[name] = (scene, rb.simulate(scene))
    return out


def _rock_sensitivity(above, w=persistent.W, h=persistent.H, g=persistent.G, m=persistent.M):
    """|dlnT/dlnE| of the fall time T from the amplitude whose energy above the rest is ``above`` (J): the
    pendulum's own, by central differences of ``persistent._fall_time`` (an independent 1-DOF solve) at ±1e-4."""
    d, alpha = 0.5 * np.hypot(w, h), np.arctan2(w, h)

    def fall(E):
        return persistent._fall_time(alpha - np.arccos(np.cos(alpha) + E / (m * g * d)), w, h, g)

    step = 1e-4
    return abs(np.log(fall(above * (1 + step)) / fall(above * (1 - step)))) / (2 * step)


def _energy(scene, traj):
    return compare.mechanical_energy(scene, traj)


@pytest.mark.slow  # 18 s: the three scenes
def test_box_pivot_follows_the_pendulum_until_the_slip_and_never_gains_energy(runs):
    scene, traj = runs["box-pivot"]
    slips = [e.time for e in traj.events if e.classification == "slip"]
    assert len(slips) == 1 and abs(slips[0] - persistent.slip_time()) <= TOL_EVENT * slips[0]
    held = traj.t <= slips[0]
    tilt = persistent.tilt(traj)
    assert np.max(np.abs(tilt[held] - persistent.box_tilt(traj.t[held]))) <= TOL_TILT
    E = _energy(scene, traj)
    assert np.max(np.abs(E[held] - E[0])) <= TOL_ENERGY * E[0]
    assert np.max(np.diff(E)) <= TOL_ENERGY * E[0]  # the slide and the landing only take energy away
    kind = compare.CLOSED_FORMS["box-pivot"]
    m, e = compare.MEASURES[kind](scene, traj), compare.expected(scene, kind)
    assert abs(m["tilt at 0.4 s [rad]"] - e["tilt at 0.4 s [rad]"]) <= TOL_TILT
    assert np.isclose(tilt[-1], np.pi / 2, atol=1e-6)  # it ends on its side


@pytest.mark.slow
def test_ball_over_edge_leaves_at_the_closed_form_and_follows_the_parabola(runs):
    scene, traj = runs["ball-over-edge"]
    leaves = [e.time for e in traj.events if e.classification == "lift-off"]
    _, t_leave = persistent.ball_leave()
    assert len(leaves) == 1 and abs(leaves[0] - t_leave) <= TOL_EVENT * t_leave
    assert np.max(np.linalg.norm(traj.x[:, 0] - persistent.ball_centre(traj.t), axis=1)) <= TOL_PATH
    E = _energy(scene, traj)
    assert np.max(np.abs(E - E[0])) <= TOL_ENERGY * E[0]
    assert not [e for e in traj.events if e.classification == "colliding"]  # no impact anywhere


@pytest.mark.slow
def test_box_rocking_loses_the_closed_forms_energy_at_each_landing_and_never_gains(runs):
    scene, traj = runs["box-rocking"]
    closed = persistent.rocking_closed(np.radians(10.0), impacts=3)
    landings = sorted({round(e.time, 12) for e in traj.events if e.classification == "colliding"})
    assert len(landings) == 2  # 0.29 and 0.71 s; the third (1.02 s) is after the run's 1.0 s
    delta = _touch_depth(scene)
    weight = float(scene.bodies[0].mass) * 9.81
    rest = weight * float(scene.bodies[0].size[2]) / 2
    # landing 1: late by the band's δ/v; landing k > 1 also by the rock before it, lengthened by the energy the
    # lift-out gave it: relative (k − 1) m|g|δ / (E − rest), times the rock's sensitivity dlnT/dlnE (measured below)
    sensitivity = _rock_sensitivity(closed["energies"][0] - rest)
    assert 0.0 < sensitivity < 1.0
    for k, (t, t_closed) in enumerate(zip(landings, closed["times"]), start=1):
        late = delta / LANDING_SPEED_FLOOR
        if k > 1:
            rock = closed["times"][k - 1] - closed["times"][k - 2]
            late += rock * sensitivity * (k - 1) * weight * delta / (closed["energies"][k - 2] - rest)
        assert 0.0 <= t - t_closed <= late, k
    kind = compare.CLOSED_FORMS["box-rocking"]
    m, e = compare.MEASURES[kind](scene, traj), compare.expected(scene, kind)
    for k in (1, 2):
        key = f"energy after impact {k} [J]"
        assert abs(m[key] - e[key]) <= k * weight * delta
    assert persistent.path_error("box-rocking", traj)[0] <= weight * delta  # the bench's figure of the same run
    assert np.max(np.diff(_energy(scene, traj))) <= weight * delta


@pytest.mark.slow  # 7 s
def test_ball_incline_flat_as_a_user_runs_it_is_the_closed_form():
    scene = builtin.resolve("ball-incline-flat")
    traj = rb.simulate(scene)
    kind = compare.CLOSED_FORMS["ball-incline-flat"]
    measured, exact = compare.MEASURES[kind](scene, traj), compare.expected(scene, kind)
    for key, value in exact.items():
        assert abs(measured[key] - value) <= TOL_ROLL * max(1.0, abs(value)), (key, measured[key], value)
    assert traj.meta["contact"]["max_projected_gap"] <= TOL_ROLL  # nothing to put back: rk4 is exact here


# --- the box sliding off the slab ---------------------------------------------------------------------------------

# rk4 is exact on the flat slide (a constant deceleration): measured 7e-16 m at dt = 2e-3, 2.3e-15 m at 1e-3
TOL_SLIDE = 1e-12
# s per s of dt: over the slab's end the box slides on the edge; at the velocity level (and with the switch
# ``slide`` off) that slide is first order: the first landing comes 0.457 dt (2e-3) and 0.438 dt (1e-3) after
# the independent solve's (the acceleration level holds the slide: 3.1e-9 and 1.8e-10 s)
TOL_LANDING_PER_DT = 0.6
# s: the first landing at the acceleration level, rk4 at dt = 1e-3 (measured 1.8e-10 s); and the events that
# bound the slide over the edge, the rear corners lifting off the slab at t_tip (measured 5e-11 s) and the rear
# corner reaching the edge at t_corner (a feature change; measured 6.4e-10 s, Brent on the foot's extent)
TOL_LANDING = 1e-8
TOL_SLAB_EVENT = 1e-8
# m: the box at rest on the ground, its centre h/2 above it: measured 4.6e-11 m at worst (acceleration level,
# dt = 2e-3), inside the touching band of this box on a plane (TOL_TOUCH × its half diagonal, 8.7e-11 m)
TOL_REST = 1e-9


def _slab():
    scene = builtin.resolve("box-off-slab")
    return scene, persistent.slab_of(scene)


def test_the_slab_answer_is_newton_euler_written_out():
    """The flat slide's end from the two supports' forces as a linear system; the slide over the edge checked by
    the geometry of its solution (the edge stays on the face), its energy against friction's work, and the flight
    from the corner's state by the parabola."""
    from scipy.integrate import quad
    from scipy.spatial.transform import Rotation

    scene, where = _slab()
    x0, v0, mu, g, w, h, x_end, top = where
    flat = persistent.slab_closed(*where)
    assert abs(x0 + v0 * flat["t_tip"] - 0.5 * mu * g * flat["t_tip"] ** 2 - flat["x_tip"]) <= ROUNDOFF

    def supports(xc):  # per unit weight: N_rear + N_front = 1, moments about the centre balance with friction's
        # N at the rear edge (xc − w/2) and at the slab's end (the front of the contact), friction μ at h/2 below
        return np.linalg.solve([[1.0, 1.0], [-(-0.5 * w), -(x_end - xc)]], [1.0, -mu * 0.5 * h])

    assert abs(supports(flat["x_tip"])[0]) <= ROUNDOFF and supports(flat["x_tip"] - 1e-3)[0] > 0.0
    tip = persistent.slab_tip(*where)
    assert tip["n_min"] > 0.0 and flat["t_tip"] < tip["t_corner"] < tip["t_ground"] < scene.duration
    edge = np.array([x_end, 0.0, top])
    ts = np.linspace(flat["t_tip"], tip["t_corner"], 201)
    k2 = (w * w + h * h) / 12.0
    energy = []
    for t in ts:
        x, z, tilt, vx, vz, om = tip["on_edge"](t)
        R = Rotation.from_rotvec([0.0, tilt, 0.0]).as_matrix()  # the box turned about y by the tilt
        r_body = R.T @ (edge - np.array([x, 0.0, z]))
        assert abs(r_body[2] + 0.5 * h) <= TOL_PATH  # the edge on the bottom face (z = −h/2 in the box's frame)
        energy.append(0.5 * (vx * vx + vz * vz) + 0.5 * k2 * om * om + g * z)

    def friction_power(t):  # μ N |slip|, per unit mass
        n, _, slip, _ = persistent._on_the_edge(tip["on_edge"](t), edge[[0, 2]], mu, g, w, h)
        return mu * n * abs(slip)

    work = quad(friction_power, flat["t_tip"], tip["t_corner"], epsabs=1e-13, epsrel=1e-12, limit=200)[0]
    assert abs(energy[0] - energy[-1] - work) <= TOL_ENERGY * energy[0]
    x, z, tilt, vx, vz, om = tip["state_corner"]
    assert abs(x - 0.5 * w * np.cos(tilt) - 0.5 * h * np.sin(tilt) - x_end) <= TOL_PATH  # its rear corner on the edge
    tau = tip["t_ground"] - tip["t_corner"]
    centre = np.array([x + vx * tau, z + vz * tau - 0.5 * g * tau * tau])
    assert np.allclose(centre, tip["centre_ground"], atol=ROUNDOFF)
    R = Rotation.from_rotvec([0.0, tip["tilt_ground"], 0.0]).as_matrix()
    front_bottom = np.array([centre[0], 0.0, centre[1]]) + R @ np.array([0.5 * w, 0.0, -0.5 * h])
    assert abs(front_bottom[2]) <= ROUNDOFF  # the front bottom corner touches the ground


def test_slab_of_refuses_scenes_it_does_not_fit():
    scene = builtin.resolve("box-off-slab")
    sideways, spinning, bouncy, over, slow, weightless, hollow, smooth = (scene.to_dict() for _ in range(8))
    sideways["bodies"][0]["velocity"] = [2.0, 0.1, 0.0]
    spinning["bodies"][0]["angular_velocity"] = [0.0, 0.0, 1.0]
    bouncy["contact"]["restitution"] = 0.5
    over["bodies"][0]["position"][0] = 0.48  # its front beyond the slab's end
    weightless["effects"] = ["contact", "friction"]
    hollow["bodies"][0]["inertia"] = [0.003, 0.003, 0.003]  # not a uniform 0.1 m cube's (1/600 kg m²)
    smooth["contact"]["friction"] = 0.0
    for changed, what in ((sideways, "along"), (spinning, "spin"), (bouncy, "plastic"), (over, "clear"),
                          (weightless, "gravity"), (hollow, "inertia"), (smooth, "μ > 0")):
        with pytest.raises(ValueError, match=what):
            persistent.slab_of(scene_from_dict(changed))
    slow["bodies"][0]["velocity"] = [1.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="stops"):
        persistent.slab_closed(*persistent.slab_of(scene_from_dict(slow)))
    with pytest.raises(ValueError, match="before the box lands"):
        compare.expected(scene.replace(duration=0.3), "off-slab")


def _no_chatter(traj):
    """No impact on the slab at all (the edge's force stays positive to the corner: the box never leaves it), the
    ground's impacts at two instants (an edge, then the face), and no contact ever sunk beyond the touching band
    (no lift-out: a box left to fall through the face it slides on sinks a little each step and is lifted out)."""
    impacts = [e for e in traj.events if e.impulse > 0.0]
    assert not [e for e in impacts if "slab" in e.bodies]
    assert len({e.time for e in impacts}) == 2 and all(set(e.bodies) == {"box", "ground"} for e in impacts)
    assert traj.meta["contact"]["position_corrections"] == 0


def _slab_run(level, dt):
    import dataclasses

    scene, where = _slab()
    scene = scene.replace(dt=dt, contact=dataclasses.replace(scene.contact, persistent=level))
    return scene, where, rb.simulate(scene, "rk4")


@pytest.mark.parametrize("level", ["acceleration", "velocity"])
def test_the_box_slides_off_the_slab_and_rests_without_chatter(level):
    """At dt = 2e-3, either level: the slide on the closed form, the first landing within first order of the
    independent solve, no impact on the slab at all (the edge's force stays positive to the corner: the box never
    leaves it), the ground's impacts at two instants (an edge, then the face) and no lift-out (``_no_chatter``), the
    energy never rising, at rest on a face at the end, on its mirror plane y = 0."""
    dt = 2e-3
    scene, where, traj = _slab_run(level, dt)
    m, e = compare.MEASURES["off-slab"](scene, traj), compare.expected(scene, "off-slab")
    assert m["centre off the exact slide [m]"] <= TOL_SLIDE
    assert abs(m["first landing [s]"] - e["first landing [s]"]) <= TOL_LANDING_PER_DT * dt
    assert abs(m["height at the end [m]"] - e["height at the end [m]"]) <= TOL_REST
    assert m["speed at the end [m/s]"] <= TOL_REST / scene.dt  # (at rest: no more than the band per step)
    E = _energy(scene, traj)
    assert m["largest energy rise [J]"] <= TOL_ENERGY * E[0]
    _no_chatter(traj)
    assert np.max(np.abs(traj.x[:, 0, 1])) <= TOL_PATH  # the mirror plane
    up = traj.R[-1, 0] @ np.eye(3)
    assert np.max(np.abs(np.abs(up) - np.round(np.abs(up)))) <= TOL_PATH  # flat on a face: its axes on the world's


# the error ratio of the first landing when dt doubles: order 4 at the acceleration level (measured 16.9), 1
# without the switch ``slide`` (the velocity level's slide: measured 2.09)
ORDER_FOUR = (10.0, 22.0)
ORDER_ONE = (1.6, 2.6)


@pytest.mark.slow  # 20 s
def test_box_off_slab_as_a_user_runs_it_is_the_independent_solve_at_order_four():
    scene, where = _slab()
    traj = rb.simulate(scene)
    kind = compare.CLOSED_FORMS["box-off-slab"]
    measured, exact = compare.MEASURES[kind](scene, traj), compare.expected(scene, kind)
    assert measured["centre off the exact slide [m]"] <= TOL_SLIDE
    assert measured["largest energy rise [J]"] <= TOL_ENERGY * _energy(scene, traj)[0]
    assert abs(measured["height at the end [m]"] - exact["height at the end [m]"]) <= TOL_REST
    _no_chatter(traj)
    error = abs(measured["first landing [s]"] - exact["first landing [s]"])
    assert error <= TOL_LANDING
    tip = persistent.slab_tip(*where)
    lift_offs = [e.time for e in traj.events if e.classification == "lift-off" and "slab" in e.bodies]
    features = [e.time for e in traj.events if e.classification == "feature" and "slab" in e.bodies]
    assert lift_offs and all(abs(t - tip["t_tip"]) <= TOL_SLAB_EVENT for t in lift_offs)  # the rear corners
    assert min(abs(t - tip["t_corner"]) for t in features) <= TOL_SLAB_EVENT  # the rear corner at the edge
    coarse = _slab_run("acceleration", 2 * scene.dt)[2]
    ratio = abs(compare.MEASURES[kind](scene, coarse)["first landing [s]"] - exact["first landing [s]"]) / error
    assert ORDER_FOUR[0] <= ratio <= ORDER_FOUR[1], ratio
    import dataclasses

    off = [scene.replace(dt=dt, contact=dataclasses.replace(scene.contact, off=frozenset({"slide"})))
           for dt in (scene.dt, 2 * scene.dt)]
    late = [compare.MEASURES[kind](s, rb.simulate(s))["first landing [s]"] - exact["first landing [s]"] for s in off]
    assert 0.0 < late[0] <= TOL_LANDING_PER_DT * scene.dt and ORDER_ONE[0] <= late[1] / late[0] <= ORDER_ONE[1]
