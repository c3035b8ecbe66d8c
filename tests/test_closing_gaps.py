"""A held contact that closes its gap (``[contact] close_gaps``, ``ContactProblem.solve(..., closing=...)``)
closes its own gap and no other: contact by contact, the law for ṽ = v⁺ + (d/h, 0, 0) (a speculative contact).

The finding that made it so: the closing speeds were once projected onto the contact velocities a rigid motion
can have (c = W W⁺ t), which, where contacts share a load (W singular: spheres wedged in a column), handed
part of one contact's closing speed to others; a sphere held against a wall with a gap of 9e-7 m was driven
4.7e-6 m into it in one step of 4 spheres in a column (``validation.piles.column``, t = 0.12 → 0.13 s).
"""

import numpy as np

from reference.collision import narrow_phase
from reference.collision.friction import ContactProblem
from reference.collision.shapes import from_spec
from reference.collision.world import ContactMemory, ContactWorld, advance
from reference.simulate import build_pipeline
from validation import piles

from .test_friction_law import _box_on_floor, _velocities

# The project's guarantee (issue 22, item 5) is 1e-6 m at output times; at every step a held contact may sit at
# most its own round-off inside: the contact distance, 1e-9 m and below.
TOL_INSIDE = 1e-9  # m
# velocities of a solve, relative to the problem's speed scale: the active set's least squares leave ~1e-15
TOL_SPEED = 1e-12


def test_a_column_of_spheres_wedged_between_walls_never_goes_inside_a_wall_or_another_sphere():
    scene = piles.column(4, duration=0.2)
    pipeline = build_pipeline(scene, "symplectic_euler", dt=scene.dt)
    world = ContactWorld.of(pipeline.system, lambda system, s, h: pipeline.integrator.step(system, s, h),
                            pipeline.contact)
    model = scene.model()
    shapes = [from_spec(s) for s in model.shapes]
    state, memory, t = scene.initial_state(), ContactMemory(), 0.0
    for _ in range(round(0.2 / scene.dt)):
        state, memory, _ = advance(world, state, memory, t, scene.dt)
        t += scene.dt
        d, a, b = deepest(model, shapes, state)
        assert d >= -TOL_INSIDE, (t, scene.bodies[a].name, scene.bodies[b].name, d)


def deepest(model, shapes, state):
    """(the smallest distance of any pair with a moving body, m; its two bodies)."""
    return min((narrow_phase.distance(shapes[a], state.x[a], state.R[a], shapes[b], state.x[b], state.R[b]), a, b)
               for a in range(model.n) for b in range(a + 1, model.n) if model.dynamic[a] or model.dynamic[b])


def _pressed_box():
    size, m, G, h = (0.4, 0.3, 0.2), 2.0, 9.81, 1e-2
    model, s, contacts = _box_on_floor(list(size), m, 0.3, np.array([0.0, 0.0, -G * h]))
    return ContactProblem.of(model, s, contacts, 0.5), _velocities(model, s), G * h


def test_a_closing_speed_no_rigid_motion_gives_alone_pushes_no_other_contact_in():
    # a box pressed flat on four corners (W singular: rank 6 of 12), one corner with a gap to close at c: no
    # motion of the box closes that corner and keeps the other three (three points fix the plane), so nothing
    # closes — every corner keeps v_n >= 0; the nearest motion alone (W W⁺ t) tilted the box, closing the corner
    # at 0.75 c and pushing two others in at 0.25 c
    problem, u, scale = _pressed_box()
    c = np.array([1e-3, 0.0, 0.0, 0.0])  # m/s: a gap of 1e-5 m closed over h = 1e-2 s
    sol = problem.solve(u, closing=c)
    assert np.all(sol.velocity[:, 0] >= -TOL_SPEED * scale)
    assert sol.residual <= TOL_SPEED * scale


def test_a_closing_speed_a_rigid_motion_gives_closes_exactly_its_contacts():
    # the two corners of one edge with the same gap: the turn about the opposite edge closes both and moves the
    # other two not at all, so the loaded corners approach at exactly c and the others stay at v_n = 0
    problem, u, scale = _pressed_box()
    c = np.array([1e-3, 1e-3, 0.0, 0.0])  # corners 0 and 1 share the edge x = −a/2 (test_friction_law._box_on_floor)
    sol = problem.solve(u, closing=c)
    assert np.all(sol.impulse[:, 0] > 0.0)  # all four carry the weight
    assert np.allclose(sol.velocity[:, 0], -c, rtol=0, atol=TOL_SPEED * scale)
    assert sol.residual <= TOL_SPEED * scale
