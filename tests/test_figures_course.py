"""The figures a course needs (collisions, free flight, friction): each is drawn from the simulator or a closed
form, so these tests check the numbers they are drawn from against the project's own pieces."""

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import reference as rb  # noqa: E402
from reference.collision.impulse import classify  # noqa: E402
from reference.scene import scene_from_dict  # noqa: E402
from validation import builtin  # noqa: E402
from validation.report import collisions, free_flight, friction  # noqa: E402

G = 9.81


def test_the_contact_examples_are_one_vertex_face_and_one_edge_edge_with_their_normals():
    vertex_face, edge_edge = collisions.contact_examples()
    assert [c.kind for c in vertex_face["contacts"]] == ["vertex-face"]
    np.testing.assert_allclose(vertex_face["contacts"][0].normal, [0.0, 0.0, 1.0], atol=1e-12)  # the slab's face
    (c,) = edge_edge["contacts"]
    assert c.kind == "edge-edge" and abs(c.distance) < 1e-12
    ea, eb = (seg[1] - seg[0] for seg in edge_edge["edges"])  # the highlighted edges: n = ±ea × eb / |ea × eb|
    n = np.cross(ea, eb) / np.linalg.norm(np.cross(ea, eb))
    assert abs(abs(n @ c.normal) - 1.0) < 1e-12


def test_the_kollisionsart_figure_shows_the_simulators_own_classes():
    res, (t, z) = collisions._steps_run(lambda what: None, collisions.WORKLOAD)
    classes = [e["class"] for e in res["events"]]
    assert {"colliding", "resting"} <= set(classes)
    for e in res["events"]:
        assert classify(e["v_rel_before"], res["resting_speed"]) == e["class"]
        if e["class"] == "colliding":
            assert e["v_rel_after"] == pytest.approx(-res["eps"] * e["v_rel_before"], rel=1e-9)
    # the bounce z(t): every closed-form apex is met by the run (rk4 is exact on a parabola)
    for k, h in enumerate(res["apexes_closed"][:4]):
        t0, t1 = res["impact_times_closed"][k], res["impact_times_closed"][k + 1]
        flight = (t > t0) & (t < t1)
        assert np.max(z[flight]) == pytest.approx(h, rel=1e-2)  # sampled every ms: the top of the parabola
    assert t[-1] > res["t_inf"]  # the whole run, past the rest


# The launched ball's contact is found touching: its distance is round-off of the 0.1 m radius (the centre is set
# one radius above the plane, exactly representable here), far below the narrow phase's 1e-9 m margin.
TOL_TOUCHING = 1e-12  # m


def test_the_kollisionsart_figure_has_a_contact_of_each_of_the_three_kinds():
    """The lecture's 4. Schritt sorts a contact by v_rel against v_rest: colliding, resting, separating. The
    figure's contacts (the bouncing ball's events and the ball launched up from the plane) hold all three, as
    the simulator's own ``classify`` sorts them, and each kind is drawn as a labelled dot at its v_rel⁻."""
    res, _ = collisions._steps_run(lambda what: None, collisions.WORKLOAD)
    contacts = collisions.kollisionsart_contacts(res)
    v_rest = res["resting_speed"]
    assert {classify(e["v_rel_before"], v_rest) for e in contacts} == {"colliding", "resting", "separating"}
    sep = res["separating"]
    assert abs(sep["distance"]) <= TOL_TOUCHING  # touching at the instant ...
    assert sep["v_rel_before"] == pytest.approx(math.sqrt(2.0 * G * res["h0"]), rel=1e-12)  # ... moving apart
    assert sep["v_rel_before"] > v_rest and sep["impulse"] == 0.0
    fig = collisions._kinds_figure(res)
    (ax,) = fig.axes
    dots = {}
    for ln in ax.get_lines():
        if ln.get_marker() == "o":
            dots.setdefault(ln.get_color(), []).extend(ln.get_ydata())
    labels = {ln.get_label() for ln in ax.get_lines()}
    assert {f"v_rel⁻: {kind}" for kind in ("colliding", "resting", "separating")} <= labels
    green = np.array(dots["tab:green"])
    assert len(green) == 1 and green[0] == pytest.approx(sep["v_rel_before"]) and green[0] > v_rest
    matplotlib.pyplot.close(fig)


def _thrown(dt, steps):
    ball = {"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 2.0, "velocity": [3.0, 0.0, 8.0]}
    return scene_from_dict({"name": "thrown", "duration": dt * steps, "dt": dt, "effects": ["gravity"],
                            "gravity": [0.0, 0.0, -G], "bodies": [ball]}, source="<test>")


@pytest.mark.parametrize("integrator, sign", [("euler", 1.0), ("symplectic_euler", -1.0)])
def test_the_translational_energy_of_both_eulers_is_the_closed_form(integrator, sign):
    scene = _thrown(0.01, 100)
    traj = rb.simulate(scene, integrator=integrator)
    g = np.array([0.0, 0.0, -G])
    dE = free_flight._translational_energy(traj, g) - free_flight._translational_energy(traj, g)[0]
    closed = sign * free_flight.euler_energy_closed(2.0, g, 0.01, traj.t)
    np.testing.assert_allclose(dE, closed, rtol=1e-9, atol=1e-12)


def test_one_step_of_the_lecture_euler_gains_the_closed_form_energy_and_lie_euler_nearly_as_much():
    racket = builtin.resolve("tennis-racket")
    h = racket.dt
    one = racket.replace(output_dt=h)
    gain = free_flight.one_step_energy_gain(rb.simulate(one, integrator="exact", duration=h), racket.bodies[0].J0, h)
    T_euler = rb.simulate(one, integrator="euler", duration=h).kinetic_energy()[:, 0]
    T_lie = rb.simulate(one, integrator="symplectic_euler", duration=h).kinetic_energy()[:, 0]
    assert T_euler[1] - T_euler[0] == pytest.approx(gain, rel=1e-6)  # exact but for round-off of ~1e-16 J
    assert T_lie[1] - T_lie[0] == pytest.approx(gain, rel=2e-2)  # to O(h³): h|ω| = 5e-3 relative


def test_the_edge_lets_go_where_friction_reaches_the_cone():
    size, m, overhang, mu = (0.4, 0.3, 0.2), 2.0, 0.05, 0.8
    theta, how = friction.let_go_angle(size, m, overhang, G, mu)
    f_n, f_t = friction.pivot_forces(size, m, overhang, G, theta)
    assert how.startswith("slides") and f_n > 0 and abs(f_t) == pytest.approx(mu * f_n, rel=1e-9)
    before = np.linspace(0.0, theta * (1 - 1e-6), 50)
    f_n, f_t = friction.pivot_forces(size, m, overhang, G, before)
    assert np.all(np.abs(f_t) < mu * f_n)  # held all the way there
    # at rest at θ = 0 the edge carries the weight minus what the start of the turn takes (f = m a + m g)
    rho, phi0, I_e, _ = friction.pivot_closed(size, m, overhang, G)
    f_n0, f_t0 = friction.pivot_forces(size, m, overhang, G, 0.0)
    acc = m * G * rho * math.sin(phi0) / I_e
    assert f_n0 == pytest.approx(m * G - m * rho * acc * math.sin(phi0), rel=1e-12)
    assert f_t0 == pytest.approx(m * rho * acc * math.cos(phi0), rel=1e-12)


def test_the_cone_figure_is_drawn_from_the_formulas():
    fig = friction._cone_figure(0.3)
    axes = fig.get_axes()
    assert len(axes) == 2
    labels = [t.get_text() for t in axes[1].get_legend().get_texts()]
    assert any("cone" in s for s in labels) and any("MuJoCo" in s for s in labels)
    texts = [t.get_text() for t in axes[1].texts]
    for kind in ("inscribed", "circumscribed"):
        h = friction.pyramid_support(math.radians(friction.CONE_SLIP_DEG), kind)
        assert f"{h:.3f} μ f_n" in texts
    matplotlib.pyplot.close(fig)
