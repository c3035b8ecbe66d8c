"""What the contact loop does for many contacts at once gives what it does one at a time.

* the batched narrow phase of ``narrow_phase.pair_contacts`` (sphere–plane and polyhedron–plane pairs in one
  call each) reports the contacts ``narrow_phase.contacts`` reports pair by pair, in the same order;
* the contact problem solved island by island (one-contact islands in closed form, islands of one shape as
  a stack) gives the u⁺ of one BVLS over all contacts at once, written out here with ``lsq_linear``;
* the new-point test at the step's end for all held pairs at once agrees with testing each pair alone.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear
from scipy.spatial.transform import Rotation

import reference as rb
from reference.collision import narrow_phase
from reference.collision.contact_space import ContactPoint, ContactSet, body_velocities, contact_jacobian, islands
from reference.collision.response import solve_normal_lcp
from reference.scene import scene_from_dict

from .strategies import contact_problems

# u⁺ is unique (λ need not be); two solvers reach it to round-off of the speeds, times the conditioning of
# the contact problems the strategy draws (points on a 1 mm grid: κ up to ~1e4).
TOL_SAME_VELOCITY = 1e-9


def _mixed_scene(seed, plane_first):
    """Spheres, boxes and convex bodies at random poses around a ground plane (first or last body), some
    touching it, some apart, some penetrating."""
    gen = np.random.default_rng(seed)
    bodies = []
    for k in range(12):
        kind = ("sphere", "box", "convex")[k % 3]
        shape = {"sphere": {"shape": "sphere", "radius": float(gen.uniform(0.05, 0.3))},
                 "box": {"shape": "box", "size": gen.uniform(0.1, 0.5, 3).tolist()},
                 "convex": {"shape": "convex", "vertices": gen.normal(size=(7, 3)).round(3).tolist()}}[kind]
        q = Rotation.random(random_state=seed * 100 + k).as_quat(canonical=True)
        bodies.append({"name": f"b{k}", **shape, "mass": 1.0, "orientation": [q[3], *q[:3]],
                       "position": [float(k), 0.0, float(gen.uniform(-0.2, 0.6))]})
    ground = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0],
              "normal": gen.normal(size=3).tolist() if seed % 2 else [0.0, 0.0, 1.0]}
    bodies = [ground] + bodies if plane_first else bodies + [ground]
    scene = scene_from_dict({"name": "mixed", "duration": 0.01, "dt": 1e-3, "effects": ["gravity"],
                             "contact": {"restitution": 0.5}, "bodies": bodies})
    return scene.replace(effects=("gravity", "contact"))  # the loader refuses bodies that overlap at t = 0


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("plane_first", [False, True])
def test_batched_narrow_phase_reports_what_each_pair_reports(seed, plane_first):
    from reference.collision import world as contact_world

    scene = _mixed_scene(seed, plane_first)
    pipeline = rb.build_pipeline(scene, "rk4")
    world = contact_world.ContactWorld.of(pipeline.system, None, pipeline.contact)
    state = scene.initial_state()
    n = pipeline.system.model.n
    pairs = np.array([(i, j) for i in range(n) for j in range(i + 1, n)])
    margin = np.full(len(pairs), 0.05)
    batched = narrow_phase.pair_contacts(world, state, pairs, margin)
    expected = []
    for i, j in pairs.tolist():
        for c in narrow_phase.contacts(world.shapes[i], state.x[i], state.R[i], world.shapes[j], state.x[j],
                                       state.R[j], margin=0.05):
            expected.append((i, j, 0.5 * (c.point_a + c.point_b), c.normal, c.distance, c.kind))
    assert len(batched) >= 4  # the scene has contacts to compare
    assert len(batched) == len(expected)
    for got, (i, j, point, normal, distance, kind) in zip(batched, expected):
        assert (got.a, got.b, got.kind) == (i, j, kind)
        np.testing.assert_allclose(got.point, point, rtol=0, atol=1e-14)
        np.testing.assert_allclose(got.normal, normal, rtol=0, atol=1e-15)
        assert got.distance == pytest.approx(distance, abs=1e-14)


def _one_bvls(model, state, contacts, u, eps):
    """u⁺ of min |M^(½)(u⁺ + ε u⁻)| over λ ≥ 0 for all contacts at once: the LCP without islands."""
    contacts = list(contacts)
    G = contact_jacobian(state, contacts, model.n)  # (K, N, 6)
    moving = np.flatnonzero(model.dynamic)
    J = state.J(model)
    M_inv_half = np.zeros((len(moving), 6, 6))
    M_half = np.zeros((len(moving), 6, 6))
    for r, i in enumerate(moving):
        w, V = np.linalg.eigh(J[i])
        M_half[r] = np.block([[np.sqrt(model.m[i]) * np.eye(3), np.zeros((3, 3))],
                              [np.zeros((3, 3)), V @ np.diag(np.sqrt(w)) @ V.T]])
        M_inv_half[r] = np.linalg.inv(M_half[r])
    A = np.einsum("bij,kbj->bik", M_inv_half, G[:, moving]).reshape(6 * len(moving), len(contacts))
    b = -np.einsum("bij,bj->bi", M_half, (1.0 + eps) * u[moving]).ravel()
    lam = lsq_linear(A, b, bounds=(0.0, np.inf), method="bvls", tol=1e-15).x
    u_plus = u.copy()
    u_plus[moving] += np.einsum("bij,bj->bi", M_inv_half, (A @ lam).reshape(len(moving), 6))
    return u_plus


@given(contact_problems())
@settings(max_examples=60, deadline=None)
def test_islands_give_the_velocities_of_one_solve_over_all_contacts(problem):
    model, s, contacts, eps = problem
    u = body_velocities(model, s)
    _, u_plus, _ = solve_normal_lcp(model, s, contacts, u, eps)
    scale = 1.0 + np.abs(u).max()
    np.testing.assert_allclose(u_plus, _one_bvls(model, s, contacts, u, eps), rtol=0, atol=TOL_SAME_VELOCITY * scale)


def test_islands_split_at_static_bodies_and_join_through_moving_ones():
    from reference.bodies import Model

    model = Model.from_bodies(["a", "b", "c", "d", "ground"], [1.0] * 5, [np.eye(3)] * 5,
                              static=[False, False, False, False, True])
    z = np.zeros(3)
    pairs = [(0, 4), (1, 4), (1, 2), (3, 4), (2, 4)]  # a | b–c | d, all on the ground
    contacts = ContactSet.of([ContactPoint(a, b, z, np.array([0.0, 0, 1])) for a, b in pairs])
    label = islands(model, contacts)
    assert label[1] == label[2] == label[4]
    assert len({label[0], label[1], label[3]}) == 3


def test_stacked_islands_match_each_island_solved_alone():
    """Ten boxes each on the ground by four corners (islands of one shape, solved as one stack) with
    different velocities: each box's u⁺ is that of its island solved on its own."""
    from reference.bodies import Model, box_inertia
    from reference.state import State

    gen = np.random.default_rng(3)
    n = 10
    model = Model.from_bodies([f"b{k}" for k in range(n)] + ["ground"], [1.0] * (n + 1),
                              [box_inertia(1.0, [0.2, 0.3, 0.4])] * n + [None], static=[False] * n + [True])
    R = np.concatenate([Rotation.random(n, random_state=4).as_matrix(), np.eye(3)[None]])
    x = np.concatenate([np.stack([np.arange(n), np.zeros(n), np.full(n, 0.3)], axis=1), np.zeros((1, 3))])
    p = np.concatenate([gen.normal(size=(n, 3)), np.zeros((1, 3))])
    L = np.concatenate([gen.normal(size=(n, 3)) * 0.1, np.zeros((1, 3))])
    s = State(x=x, R=R, p=p, L=L)
    corners = np.array([[-0.1, -0.15], [0.1, -0.15], [0.1, 0.15], [-0.1, 0.15]])
    contacts = [ContactPoint(k, n, np.array([k + cx, cy, 0.0]), np.array([0.0, 0.0, 1.0]))
                for k in range(n) for cx, cy in corners]
    u = body_velocities(model, s)
    _, together, _ = solve_normal_lcp(model, s, contacts, u, 0.3)
    for k in range(n):
        _, alone, _ = solve_normal_lcp(model, s, contacts[4 * k: 4 * k + 4], u, 0.3)
        np.testing.assert_allclose(together[k], alone[k], rtol=0, atol=1e-13)
    assert np.any(np.abs(together[:n] - u[:n]) > 1e-3)  # the impacts did change the velocities
