"""Hypothesis strategies for rigid bodies, in one place (the basic ones live in validation.exercises.inputs,
which the exercises share, and are re-exported here).

Each strategy has a simple anchor (``@example``-like ``just``/``sampled_from`` values mixed in) so that
shrinking finds obvious cases first: the identity rotation, the unit cube, a body at rest.
"""

import numpy as np
from hypothesis import strategies as st

from validation.exercises.inputs import (  # noqa: F401 — re-exported for the tests
    finite, rotations, spd_inertias, unit_quaternions, unit_vectors, vectors,
)

# --------------------------------------------------------------------------------------------------
# shapes and poses for the narrow phase (reference/collision/narrow_phase.py)
# --------------------------------------------------------------------------------------------------


def random_hull(seed, n=8):
    """The convex hull of n standard-normal points drawn with ``seed``, as a Polytope about the mean of its
    vertices (inside it, as a centre of mass is)."""
    from reference.collision.shapes import polytope_from_points

    hull = polytope_from_points(np.random.default_rng(seed).normal(size=(n, 3)))
    return hull.shifted(hull.vertices.mean(axis=0))


@st.composite
def polytopes(draw):
    """Convex polyhedra: the unit cube (anchor), boxes with edges in [0.2, 2] m, and hulls of 5 to 12
    random points (seeded, so a failing example is reproducible by its seed)."""
    from reference.collision.shapes import box

    kind = draw(st.sampled_from(["cube", "box", "hull"]))
    if kind == "cube":
        return box([1.0, 1.0, 1.0])
    if kind == "box":
        return box(draw(st.lists(st.floats(0.2, 2.0, **finite), min_size=3, max_size=3)))
    return random_hull(draw(st.integers(0, 2**32 - 1)), n=draw(st.integers(5, 12)))


@st.composite
def solid_shapes(draw):
    """A sphere (radius in [0.1, 2] m; the unit sphere is an anchor) or a polyhedron (``polytopes``)."""
    from reference.collision.shapes import Sphere

    if draw(st.booleans()):
        return draw(polytopes())
    return Sphere(draw(st.one_of(st.just(1.0), st.floats(0.1, 2.0, **finite))))


@st.composite
def planes(draw):
    """A ground plane: its shape (outward normal; +z is an anchor) and a point on it (the origin an anchor)."""
    from reference.collision.shapes import Plane

    point = draw(st.one_of(st.just(np.zeros(3)), vectors(2.0)))
    return Plane(draw(unit_vectors())), point


@st.composite
def pair_poses(draw, reach=1.2, closest=0.0):
    """Poses (x_a, R_a, x_b, R_b) of two bodies of bounding radii r_a, r_b (given to the returned function)
    with the centres |x_b − x_a| = f (r_a + r_b) apart, f in [closest, reach]: overlapping, touching or apart."""
    x_a = draw(st.one_of(st.just(np.zeros(3)), vectors(5.0)))
    R_a, R_b = draw(rotations()), draw(rotations())
    u = draw(unit_vectors())
    f = draw(st.floats(closest, reach, **finite))
    return lambda r_a, r_b: (x_a, R_a, x_a + f * (r_a + r_b) * u, R_b)


# --------------------------------------------------------------------------------------------------
# simultaneous contacts (reference/collision/contact_space.py, response.py)
# --------------------------------------------------------------------------------------------------


def _contact_state(model, x, R, v, w):
    """The State of bodies at x with rotations R, COM velocities v and angular velocities w (world);
    static bodies get p = L = 0."""
    from reference.state import State

    J = R @ model.J0 @ np.swapaxes(R, -1, -2)
    m = np.where(model.dynamic, model.m, 0.0)
    p = np.where(model.dynamic[:, None], m[:, None] * v, 0.0)
    L = np.where(model.dynamic[:, None], np.einsum("nij,nj->ni", J, w), 0.0)
    return State(x=x, R=R, p=p, L=L)


@st.composite
def contact_problems(draw):
    """Three moving bodies with random anisotropic inertias and velocities, and 1–5 contacts among them
    (random points and normals), plus optionally a static body; and ε. -> (model, state, contacts, ε)"""
    from reference.bodies import Model
    from reference.collision.contact_space import ContactPoint

    n = 3
    masses = draw(st.lists(st.floats(0.2, 5.0), min_size=n, max_size=n))
    inertias = [draw(spd_inertias()) for _ in range(n)]
    static = draw(st.booleans())
    names = ["a", "b", "c"] + (["ground"] if static else [])
    model = Model.from_bodies(names, masses + ([1.0] if static else []), inertias + ([None] if static else []),
                             static=[False] * n + ([True] if static else []))
    N = model.n
    x = np.array([draw(vectors(1.0)) for _ in range(N)])
    R = np.array([draw(rotations()) for _ in range(N)])
    v = np.array([draw(vectors(2.0)) for _ in range(N)])
    w = np.array([draw(vectors(2.0)) for _ in range(N)])
    s = _contact_state(model, x, R, v, w)
    K = draw(st.integers(1, 5))
    contacts = []
    for _ in range(K):
        a, b = draw(st.sampled_from([(i, j) for i in range(N) for j in range(N) if i != j and i < n]))
        # points on a 1 mm grid and normals to 3 digits: contacts a narrow phase could report. Two contacts
        # 1e-13 m apart with one normal make the problem ill-conditioned (κ ~ 1e13): u⁺ is then unique
        # only to ~1e-7, which is the arithmetic's limit, not the law's.
        point = np.round(draw(vectors(1.0)), 3)
        normal = np.round(draw(unit_vectors()), 3)
        normal = normal / np.linalg.norm(normal) if np.linalg.norm(normal) > 0.5 else np.array([0.0, 0.0, 1.0])
        contacts.append(ContactPoint(a, b, point, normal))
    eps = draw(st.sampled_from([0.0, 0.5, 1.0]) | st.floats(0.0, 1.0))
    return model, s, contacts, eps


@st.composite
def bullets(draw):
    """A small fast sphere aimed at a thin static box: (radius m, speed m/s, wall thickness m, dt s, aim
    offset m, direction). Anchor: the Done-when case, a 1 cm sphere at 100 m/s against 1 cm at dt = 1e-2."""
    anchor = (0.005, 100.0, 0.01, 1e-2, 0.0, np.array([1.0, 0.0, 0.0]))
    if draw(st.booleans()):
        return anchor
    radius = draw(st.floats(0.001, 0.02, **finite))
    speed = draw(st.floats(10.0, 1000.0, **finite))
    thickness = draw(st.floats(0.001, 0.02, **finite))
    dt = draw(st.sampled_from([1e-3, 1e-2, 5e-2]))
    offset = draw(st.floats(-0.2, 0.2, **finite))  # where it hits the wall's 0.5 m face, m
    tilt = draw(vectors(0.3))  # off the wall's normal
    direction = np.array([1.0, 0.0, 0.0]) + np.array([0.0, tilt[1], tilt[2]])
    return radius, speed, thickness, dt, offset, direction / np.linalg.norm(direction)
