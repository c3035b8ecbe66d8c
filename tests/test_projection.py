"""Drift held on the manifold (``acceleration.project``, the column's stage ``_onto_contacts``, switch
``project``): after each sub-step at the acceleration level the held contacts' gaps go back to 0 by moving
positions, and their normal velocities (and slips, where sticking) to 0 by the impulse orthogonal in the
kinetic metric, which never adds kinetic energy. Checked against answers found without it:

- a ball below or above its plane goes straight back onto it, and loses its normal velocity only (the
  projection of a point over a plane, in closed form);
- a ball sticking on a plane with a slip is left rolling: the tangential impulse P = −s/(1/m + r²/I) at the
  contact point, as the classical rolling impulse gives it;
- a box near its four corners on a plane, moved by a small rigid motion: every gap and row rate is 0 after,
  and the kinetic energy never rises (hypothesis);
- a column of spheres wedged between walls under symplectic Euler (dt = 1e-2) stays out of every wall and
  sphere at the acceleration level with the projection; with it switched off the drift of the integrator
  takes them ~1e-6 m in (the switch is what holds them).

Tolerances: TOL_GAP = 1e-12 m for gaps after the projection (0.1 m bodies: Gauss–Newton leaves ~1e-17 after
its second round; round-off of positions ~1e-16); TOL_SPEED = 1e-12 m/s for the rates after it (velocities of
~1 m/s, small dense solves); TOL_ENERGY = 1e-12 relative for the kinetic energy never rising (round-off);
TOL_INSIDE = 1e-9 m, the touching distance of docs/contact.md, as tests/test_closing_gaps.py holds the
velocity level to.
"""

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.collision import acceleration as acc
from reference.collision import narrow_phase
from reference.collision.shapes import from_spec
from reference.collision.world import ContactMemory, ContactWorld, advance
from reference.scene import scene_from_dict
from reference.simulate import build_pipeline, simulate
from reference.state import State
from validation import piles

from . import test_closing_gaps as closing_gaps

TOL_GAP = 1e-12
TOL_SPEED = 1e-12
TOL_ENERGY = 1e-12
TOL_INSIDE = 1e-9

GROUND = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}
R_BALL, M_BALL = 0.1, 2.0


def _scene(body, persistent="acceleration", off=()):
    data = {"name": "case", "duration": 0.2, "dt": 1e-3, "gravity": [0.0, 0.0, -9.81],
            "contact": {"restitution": 0.0, "friction": 0.5, "persistent": persistent, **{k: False for k in off}},
            "effects": ["gravity", "contact", "friction"], "bodies": [body, GROUND]}
    return scene_from_dict(data)


def _ball(z, v, w):
    return _scene({"name": "ball", "shape": "sphere", "radius": R_BALL, "mass": M_BALL, "position": [0.3, -0.2, z],
                   "velocity": v, "angular_velocity": w})


def _ball_contact(scene):
    model, state = scene.model(), scene.initial_state()
    # the ball's centre over the plane's face: point-face, one = the ball, two = the ground
    plane_normal = np.concatenate([state.R[1].T @ np.array([0.0, 0.0, 1.0]), [0.0]])
    return model, state, (acc.Held("point-face", 0, 1, np.zeros(3), R_BALL, plane_normal),)


def _kinetic(model, state):
    v, w = state.v(model), state.omega(model)
    return 0.5 * float(np.sum(v * state.p) + np.sum(w * state.L))


def test_a_ball_off_its_plane_goes_straight_back_and_loses_only_its_normal_velocity():
    for z in (R_BALL - 3e-6, R_BALL + 2e-6):
        model, state, held = _ball_contact(_ball(R_BALL, [0.4, -0.3, 0.05], [1.0, 2.0, -0.5]))
        state = state.replace(x=np.array([[0.3, -0.2, z], state.x[1]]))  # (a scene may not start overlapping)
        moved, (gap, speed) = acc.project(model, state, held, (acc.NORMAL,))
        assert abs(moved.x[0, 2] - R_BALL) <= TOL_GAP and np.allclose(moved.x[0, :2], state.x[0, :2], rtol=0, atol=TOL_GAP)
        assert np.allclose(moved.R[0], state.R[0], rtol=0, atol=1e-15)  # a normal through the centre turns nothing
        assert abs(moved.p[0, 2]) <= TOL_SPEED * M_BALL  # the normal velocity is gone
        assert np.allclose(moved.p[0, :2], state.p[0, :2], rtol=0, atol=TOL_SPEED * M_BALL)
        assert np.allclose(moved.L[0], state.L[0], rtol=0, atol=TOL_SPEED)
        # (the gap of a 3e-6 m offset of 0.1 m coordinates carries ~1e-16 / 3e-6 = 3e-11 of round-off)
        assert np.isclose(gap, abs(z - R_BALL), rtol=1e-9) and np.isclose(speed, 0.05, rtol=1e-12)


def test_a_sticking_ball_with_a_slip_is_left_rolling_by_the_rolling_impulse():
    v, w = np.array([0.4, -0.3, 0.0]), np.array([1.0, 2.0, -0.5])
    model, state, held = _ball_contact(_ball(R_BALL, list(v), list(w)))
    moved, _ = acc.project(model, state, held, (acc.STICK,))
    inertia = 0.4 * M_BALL * R_BALL ** 2  # a solid ball
    n = np.array([0.0, 0.0, 1.0])
    slip = v + np.cross(w, -R_BALL * n)  # the contact point's velocity (tangential: v has no normal part)
    P = -slip / (1.0 / M_BALL + R_BALL ** 2 / inertia)  # Δs = P/m + (r²/I) P for a tangential P at the point
    assert np.allclose(moved.p[0], M_BALL * v + P, rtol=0, atol=TOL_SPEED * M_BALL)
    assert np.allclose(moved.L[0], inertia * w + np.cross(-R_BALL * n, P), rtol=0, atol=TOL_SPEED * inertia)
    after = moved.v(model)[0] + np.cross(moved.omega(model)[0], -R_BALL * n)
    assert np.linalg.norm(after) <= TOL_SPEED  # it rolls
    assert _kinetic(model, moved) < _kinetic(model, state)


def _box(offset, tilt, v, w):
    """The box flat on the ground, then moved by a small rigid motion: up by ``offset``, turned by ``tilt`` about
    x (its corners stay those of a rigid box, so some set of gaps and rates can be zeroed at once)."""
    scene = _scene({"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0, "position": [0.1, 0.2, 0.1],
                    "velocity": v, "angular_velocity": w})
    model, state = scene.model(), scene.initial_state()
    c, s = np.cos(tilt), np.sin(tilt)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    x = state.x.copy()
    x[0, 2] += offset
    Rs = state.R.copy()
    Rs[0] = R @ Rs[0]
    L = state.L.copy()
    L[0] = R @ state.L[0]  # the same body-frame spin
    return scene, model, state.replace(x=x, R=Rs, L=L)


small = st.floats(-1e-4, 1e-4, allow_nan=False)  # one Gauss–Newton round would leave ~1e-9 m
speed = st.floats(-1.0, 1.0, allow_nan=False)


@given(small, small, st.lists(speed, min_size=6, max_size=6),
       st.lists(st.sampled_from([acc.NORMAL, acc.STICK, acc.OFF]), min_size=4, max_size=4))
@settings(max_examples=40, deadline=None)
def test_a_box_on_four_corners_is_put_back_on_them_and_never_gains_kinetic_energy(offset, tilt, u, modes):
    scene, model, state = _box(offset, tilt, u[:3], u[3:])
    world = ContactWorld.of(build_pipeline(scene, "rk4").system, None, build_pipeline(scene, "rk4").contact)
    found = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-3]))
    assert len(found) == 4
    held = tuple(acc.held_contact(world, c, state) for c in found)
    moved, _ = acc.project(model, state, held, tuple(modes))
    assert _kinetic(model, moved) <= _kinetic(model, state) * (1 + TOL_ENERGY) + 1e-300
    v, w = moved.v(model), moved.omega(model)
    for c, m in zip(held, modes):
        if m == acc.OFF:
            continue
        g = acc.geometry(c, moved.x, moved.R, v, w)
        assert abs(g.g) <= TOL_GAP
        point = v[0] + np.cross(w[0], g.p - moved.x[0])  # the box's material velocity at the corner
        assert abs(point @ g.n) <= TOL_SPEED * (1 + np.max(np.abs(u)))
        if m == acc.STICK:
            assert np.linalg.norm(point) <= TOL_SPEED * (1 + np.max(np.abs(u)))


unit = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1)


def _tilted_box(q, gap, u):
    """The box at the orientation of quaternion q (w, x, y, z), its lowest corner ``gap`` above the ground, moving
    with (v, ω) = u, and that corner held (point-face): (model, state, held)."""
    from reference.algebra import quat_wxyz_to_matrix

    scene, model, state = _box(0.0, 0.0, u[:3], u[3:])
    R = quat_wxyz_to_matrix(np.asarray(q, dtype=float))
    corners = np.array([[sx * 0.2, sy * 0.15, sz * 0.1] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    low = corners[int(np.argmin((corners @ R.T)[:, 2]))]
    x = state.x.copy()
    x[0] = [0.1, 0.2, gap - (R @ low)[2]]
    Rs = state.R.copy()
    Rs[0] = R
    L = state.L.copy()
    L[0] = R @ (np.linalg.inv(model.J0_inv[0]) @ (R.T @ np.asarray(u[3:])))  # ω given in the world
    face = np.concatenate([state.R[1].T @ np.array([0.0, 0.0, 1.0]), [0.0]])
    return model, state.replace(x=x, R=Rs, L=L), (acc.Held("point-face", 0, 1, low, 0.0, face),)


@given(unit, small, st.lists(speed, min_size=6, max_size=6))
@settings(max_examples=40, deadline=None)
def test_a_spinning_box_at_any_orientation_is_put_back_without_gaining_kinetic_energy(q, gap, u):
    # the corner moving along the plane (ġ = 0): the velocity stage has nothing to take, so the position stage
    # alone must keep the kinetic energy — turning R under a fixed world L would change it to first order
    model, state, held = _tilted_box(q, gap, u)
    g = acc.geometry(held[0], state.x, state.R, state.v(model), state.omega(model))
    p = state.p.copy()
    p[0] -= model.m[0] * (g.n @ (state.v(model)[0] + np.cross(state.omega(model)[0], g.p - state.x[0]))) * g.n
    state = state.replace(p=p)
    moved, _ = acc.project(model, state, held, (acc.NORMAL,))
    assert _kinetic(model, moved) <= _kinetic(model, state) * (1 + TOL_ENERGY) + 1e-300
    assert abs(acc.geometry(held[0], moved.x, moved.R, moved.v(model), moved.omega(model)).g) <= TOL_GAP


@given(unit, st.lists(speed, min_size=6, max_size=6))
@settings(max_examples=40, deadline=None)
def test_the_velocity_stage_keeps_the_momentum_of_the_box_and_the_ground_together(q, u):
    # on the contact (g = 0: no position move), the impulse acts on the box and its reaction on the static ground:
    # Σ p and Σ (x × p + L) over both are unchanged
    model, state, held = _tilted_box(q, 0.0, u)
    moved, _ = acc.project(model, state, held, (acc.STICK,))

    def momenta(s):
        return s.p.sum(axis=0), (np.cross(s.x, s.p) + s.L).sum(axis=0)

    (p0, h0), (p1, h1) = momenta(state), momenta(moved)
    scale = 1.0 + np.max(np.abs(u)) * model.m[0]
    assert np.allclose(p1, p0, rtol=0, atol=TOL_SPEED * scale) and np.allclose(h1, h0, rtol=0, atol=TOL_SPEED * scale)
    slip = state.v(model)[0] + np.cross(state.omega(model)[0], acc.geometry(
        held[0], state.x, state.R, state.v(model), state.omega(model)).p - state.x[0])
    if np.linalg.norm(slip) > 1e-6:  # (the box's own momentum did change: the slip is taken away)
        assert not np.allclose(moved.p[0], state.p[0], rtol=0, atol=1e-9)


def _deepest_in_a_column(off=()):
    scene = piles.column(4, duration=0.2)
    scene = dataclasses.replace(scene, contact=dataclasses.replace(scene.contact, persistent="acceleration",
                                                                   off=frozenset(off)))
    pipeline = build_pipeline(scene, "symplectic_euler", dt=scene.dt)
    world = ContactWorld.of(pipeline.system, lambda system, s, h: pipeline.integrator.step(system, s, h),
                            pipeline.contact)
    model = scene.model()
    shapes = [from_spec(s) for s in model.shapes]
    state, memory, t, deepest = scene.initial_state(), ContactMemory(), 0.0, 0.0
    for _ in range(round(0.2 / scene.dt)):
        state, memory, _ = advance(world, state, memory, t, scene.dt)
        t += scene.dt
        deepest = min(deepest, closing_gaps.deepest(model, shapes, state)[0])
    return deepest, memory.tally


def test_a_column_of_spheres_under_symplectic_euler_stays_out_of_the_walls_with_the_projection_only():
    deepest, tally = _deepest_in_a_column()
    assert deepest >= -TOL_INSIDE
    assert tally.max_projected_gap > 1e-7  # the drift it put back (measured 1.0e-5 m in one step)
    without, tally = _deepest_in_a_column(off=("project",))
    assert without < -100 * TOL_INSIDE  # measured −9.1e-7 m
    assert tally.max_projected_gap == 0.0


def test_the_run_reports_what_the_projection_moved_and_the_velocity_level_does_not_project():
    ball = {"name": "ball", "shape": "sphere", "radius": R_BALL, "mass": M_BALL, "position": [0.0, 0.0, R_BALL],
            "velocity": [0.5, 0.0, 0.0], "angular_velocity": [0.0, 5.0, 0.0]}  # rolling: v = ω r
    meta = simulate(_scene(ball), "symplectic_euler", duration=0.05).meta["contact"]
    assert 0.0 <= meta["max_projected_gap"] <= 1e-9 and 0.0 <= meta["max_projected_speed"] <= 1e-6  # (no drift here)
    on, off = (simulate(_scene(ball, persistent="velocity", off=o), "rk4", duration=0.05) for o in ((), ("project",)))
    assert "max_projected_gap" not in on.meta["contact"]
    assert np.array_equal(on.x, off.x) and np.array_equal(on.L, off.L)  # the velocity level: the switch does nothing
