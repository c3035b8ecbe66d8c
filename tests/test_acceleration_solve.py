"""The acceleration level's solve and mode choice (``reference.collision.acceleration``) on small systems
whose answers are known without it:

- the contact forces between two free bodies are equal and opposite and exert no net moment (Newton's third
  law, for any state), and they meet their rows: g̈ = 0 and, sticking, the slip's rate 0;
- ``choose`` picks the modes of the acceleration-level complementarity problem: the motion it gives is the
  one of every active set that satisfies complementarity, found by trying them all (frictionless);
- a contact given with its bodies the other way round is the same contact;
- a ball rolling down a rough incline while it spins about the normal accelerates at 5/7 g sin θ on a
  straight line and keeps its spin (the contact point moves on the ball: the rate of the slip needs ṗ);
- a box on a 45° incline with μ = 0.5 < 1 slides (its force would leave the cone), at g (sin θ − μ cos θ): the
  velocity level takes the slide from rest, the acceleration level once it is fast (``acceleration.slide_floors``).

Tolerances: TOL = 1e-10 of the quantity's scale for the algebra (floats, solves of condition ≲ 1e3);
TOL_ROLL = 1e-9 relative for the rolling ball (rk4 at dt = 1e-3 on a polynomial motion: round-off);
TOL_SLIDE = 1e-9 relative for the slide (either level is exact there: constant forces).
"""

import itertools

import numpy as np
import pytest

from reference.collision import acceleration as acc
from reference.collision import narrow_phase
from reference.collision.contact_space import ContactPoint
from reference.collision.world import ContactSettings, ContactWorld
from reference.dynamics import System
from reference.effects import Gravity
from reference.scene import load_scene, scene_from_dict
from reference.simulate import simulate

TOL = 1e-10
TOL_ROLL = 1e-9
TOL_SLIDE = 1e-9
# the box of the mode tests: 2 kg under 9.81 m/s²; an active set takes a normal force above −TOL_FORCE·m g and
# a gap acceleration above −TOL_FORCE·g as zero (``acceleration.choose``), so two sets it would both accept
# give wrenches that differ by up to about that force: TOL_WRENCH is twice it (N, and N m at levers < 1 m)
TOL_F = acc.TOL_FORCE * 2.0 * 9.81
TOL_A = acc.TOL_FORCE * 9.81
TOL_WRENCH = 2.0 * TOL_F


def _scene(bodies, friction=None, persistent=None, duration=0.1, output_dt=None):
    """A scene under gravity with contact (ε = 0) and the given bodies (``scene_from_dict``)."""
    contact = {"restitution": 0.0}
    if friction is not None:
        contact["friction"] = friction
    if persistent is not None:
        contact["persistent"] = persistent
    data = {"name": "case", "duration": duration, "dt": 1e-3, "gravity": [0.0, 0.0, -9.81], "contact": contact,
            "effects": ["gravity", "contact"] + (["friction"] if friction is not None else []), "bodies": bodies}
    if output_dt is not None:
        data["output_dt"] = output_dt
    return scene_from_dict(data)


def _floats(a):
    return [float(v) for v in a]


GROUND = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}


def _two_spheres(seed):
    """Two free spheres touching (r = 0.3 and 0.2), with random velocities and spins."""
    rng = np.random.default_rng(seed)
    v1, v2, w1, w2 = (_floats(rng.normal(size=3)) for _ in range(4))
    return _scene([
        {"name": "a", "shape": "sphere", "radius": 0.3, "mass": 2.0, "position": [0.0, 0.0, 0.5],
         "velocity": v1, "angular_velocity": w1},
        {"name": "b", "shape": "sphere", "radius": 0.2, "mass": 0.7,
         "position": [0.1, -0.2, float(0.5 - np.sqrt(0.25 - 0.05))], "velocity": v2, "angular_velocity": w2}])


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("mode", [acc.NORMAL, acc.STICK])
def test_forces_between_free_bodies_obey_the_third_law_and_meet_their_rows(seed, mode):
    scene = _two_spheres(seed)
    model, state = scene.model(), scene.initial_state()
    held = (acc.Held("point-point", 0, 1, np.zeros(3), 0.3, np.zeros(3), 0.2),)
    assert abs(acc.geometry(held[0], state.x, state.R, state.v(model), state.omega(model)).g) <= TOL
    gravity = Gravity(np.array(scene.gravity))
    sol = acc.solve(model, state, held, (mode,), *gravity.force_torque(model, state))
    scale = np.max(np.abs(sol.f)) + 1e-300
    assert np.allclose(sol.f.sum(axis=0), 0.0, atol=TOL * scale)
    moment = sol.tau + np.cross(state.x, sol.f)
    assert np.allclose(moment.sum(axis=0), 0.0, atol=TOL * scale * 10)
    assert sol.residual <= TOL * 100  # g̈ (and the slip's rate) vanish, m/s²
    assert abs(sol.gap_acceleration[0]) <= TOL * 100


def _box_on_plane(seed):
    """A frictionless box on the plane z = 0 with its four corners touching, a random spin and velocity."""
    rng = np.random.default_rng(seed)
    return _scene([{"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0, "position": [0.0, 0.0, 0.1],
                    "velocity": [float(rng.normal()), float(rng.normal()), 0.0],
                    "angular_velocity": _floats([3 * rng.normal(), 3 * rng.normal(), rng.normal()])}, GROUND])


@pytest.mark.parametrize("seed", range(6))
def test_choose_gives_the_motion_of_the_complementarity_problem(seed):
    scene = _box_on_plane(seed)
    model, state = scene.model(), scene.initial_state()
    gravity = Gravity(np.array(scene.gravity))
    world = ContactWorld.of(System(model, (gravity,)), None, ContactSettings(restitution=0.0))
    found = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-9]))
    assert len(found) == 4
    held = tuple(acc.held_contact(world, c, state) for c in found)
    chosen = acc.choose(model, state, held, 0.0, (gravity,), 1e-12)
    assert chosen is not None
    modes, sol = chosen
    f_ext, tau_ext = gravity.force_torque(model, state)
    valid = []
    for on in itertools.product([False, True], repeat=4):
        trial = acc.solve(model, state, held, tuple(acc.NORMAL if a else acc.OFF for a in on), f_ext, tau_ext)
        if (all(trial.normal[k] >= -TOL_F for k in range(4) if on[k])
                and all(trial.gap_acceleration[k] >= -TOL_A for k in range(4) if not on[k])
                and trial.residual <= TOL_A):
            valid.append(trial)
    assert valid
    for trial in valid:  # the motion is unique though the forces need not be: the same wrench on the box
        assert np.allclose(trial.f[0], sol.f[0], atol=TOL_WRENCH) and np.allclose(trial.tau[0], sol.tau[0], atol=TOL_WRENCH)
    # and the chosen modes satisfy complementarity themselves
    for k, m in enumerate(modes):
        if m == acc.OFF:
            assert sol.gap_acceleration[k] >= -TOL_A
        else:
            assert sol.normal[k] >= -TOL_F


def test_a_contact_with_its_bodies_the_other_way_round_is_the_same_contact():
    scene = _box_on_plane(0)
    model, state = scene.model(), scene.initial_state()
    world = ContactWorld.of(System(model, ()), None, ContactSettings(restitution=0.0))
    found = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-9]))
    c = found[0]
    swapped = ContactPoint(c.b, c.a, c.point, -c.normal, c.distance, narrow_phase.swap_kind(c.kind),
                           (c.feature[0], c.feature[2], c.feature[1]))
    code = narrow_phase.KIND_CODE[swapped.kind]
    swapped = ContactPoint(swapped.a, swapped.b, swapped.point, swapped.normal, swapped.distance, swapped.kind,
                           (code, swapped.feature[1], swapped.feature[2]))
    h1, h2 = acc.held_contact(world, c, state), acc.held_contact(world, swapped, state)
    assert (h1.one, h1.two) == (h2.one, h2.two) == (0, 1)  # the normal points to the box either way
    v, w = state.v(model), state.omega(model)
    g1, g2 = acc.geometry(h1, state.x, state.R, v, w), acc.geometry(h2, state.x, state.R, v, w)
    assert np.allclose(g1.n, g2.n) and np.allclose(g1.n, c.normal) and abs(g1.g - c.distance) <= TOL


def test_a_ball_rolls_down_a_rough_incline_spinning_about_the_normal():
    th, r, spin = np.radians(20.0), 0.1, 7.0
    n = np.array([np.sin(th), 0.0, np.cos(th)])
    scene = _scene([{"name": "ball", "shape": "sphere", "radius": r, "mass": 1.0, "position": _floats(r * n),
                     "angular_velocity": _floats(spin * n)},
                    {"name": "incline", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": _floats(n)}],
                   friction=1.0, persistent="acceleration", duration=0.5, output_dt=1e-2)
    traj = simulate(scene, "rk4")
    down = np.array([np.cos(th), 0.0, -np.sin(th)])
    a = 5.0 / 7.0 * 9.81 * np.sin(th)
    expected = r * n + 0.5 * a * traj.t[:, None] ** 2 * down
    assert np.max(np.linalg.norm(traj.x[:, 0] - expected, axis=1)) <= TOL_ROLL * np.max(np.abs(expected))
    omega = traj.omega()[:, 0]
    assert np.allclose(omega @ n, spin, rtol=TOL_ROLL, atol=0.0)  # the spin about the normal is kept
    assert not traj.events


def test_a_box_that_must_slide_slides(tmp_path):
    from validation.builtin import scene_path

    th, mu = np.radians(45.0), 0.5
    text = scene_path("incline-slide").read_text()
    text = text.replace("friction = 0.3\n", 'friction = 0.5\npersistent = "acceleration"\n')
    text = text.replace("normal = [0.5, 0.0, 0.8660254037844386]", f"normal = [{float(np.sin(th))!r}, 0.0, {float(np.cos(th))!r}]")
    c = 0.1  # the box's half height: its centre c above the plane, its faces along the slope
    q = [float(np.cos(th / 2)), 0.0, float(np.sin(th / 2)), 0.0]
    text = text.replace("position = [0.05, 0.0, 0.08660254037844387]",
                        f"position = [{float(c * np.sin(th))!r}, 0.0, {float(c * np.cos(th))!r}]")
    text = text.replace("orientation = [0.9659258262890683, 0.0, 0.25881904510252074, 0.0]",
                        f"orientation = [{q[0]!r}, 0.0, {q[2]!r}, 0.0]")
    path = tmp_path / "slide.toml"
    path.write_text(text)
    traj = simulate(load_scene(path), "rk4", duration=0.5)
    a = 9.81 * (np.sin(th) - mu * np.cos(th))
    down = np.array([np.cos(th), 0.0, -np.sin(th)])
    s = (traj.x[:, 0] - traj.x[0, 0]) @ down
    assert np.allclose(s, 0.5 * a * traj.t ** 2, rtol=0.0, atol=TOL_SLIDE * 0.5 * a * traj.t[-1] ** 2)


def test_a_contact_held_again_is_one_held_in_its_world_but_two_crossing_edges_are_made_anew():
    """``held_contact`` keeps the Held of given features per world (its body-frame data are constants of the
    world, so a contact held step after step is one object and what is cached of it is made once); two edges
    are made anew each time (whether they are parallel, and the sign of their normal, are the state's)."""
    scene = _box_on_plane(0)
    model, state = scene.model(), scene.initial_state()
    world = ContactWorld.of(System(model, ()), None, ContactSettings(restitution=0.0))
    found = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-9]))
    first = [acc.held_contact(world, c, state) for c in found]
    moved = state.replace(x=state.x + np.array([0.3, -0.2, 0.0]))
    assert all(acc.held_contact(world, c, moved) is h for c, h in zip(found, first))
    other = ContactWorld.of(System(model, ()), None, ContactSettings(restitution=0.0))
    for c, h in zip(found, first):
        again = acc.held_contact(other, c, state)
        assert again is not h and (again.kind, again.one, again.two, again.row) == (h.kind, h.one, h.two, h.row)
        assert np.array_equal(again.point, h.point) and np.array_equal(again.other, h.other)
    # two boxes edge on edge: the upper one turned 45° about y (an edge along y down), the lower 45° about x
    s45 = np.sin(np.pi / 8)
    c45 = np.cos(np.pi / 8)
    d = 0.5 * np.sqrt(2.0)  # a unit cube's half diagonal of a face: its centre to a turned edge
    crossed = scene_from_dict({"name": "edges", "duration": 0.1, "dt": 1e-3, "effects": ["contact"],
                               "contact": {"restitution": 0.0}, "bodies": [
        {"name": "upper", "shape": "box", "size": [1.0, 1.0, 1.0], "mass": 1.0, "position": [0.0, 0.0, 2 * d],
         "orientation": [c45, 0.0, s45, 0.0]},
        {"name": "lower", "shape": "box", "size": [1.0, 1.0, 1.0], "mass": 1.0, "position": [0.0, 0.0, 0.0],
         "orientation": [c45, s45, 0.0, 0.0]}]})
    model, state = crossed.model(), crossed.initial_state()
    world = ContactWorld.of(System(model, ()), None, ContactSettings(restitution=0.0))
    (c,) = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-9]))
    h1, h2 = acc.held_contact(world, c, state), acc.held_contact(world, c, state)
    assert h1.kind == h2.kind == "edge-edge" and h1 is not h2 and h1.sign == h2.sign
