"""The narrow phase (reference/collision/narrow_phase.py): the lecture's steps 2 and 3 — every contact,
vertex–face or edge–edge, and its normal — checked against what is known without it:

(a) distances and closest points against a general-purpose optimiser over the two shapes' points
    (SLSQP over convex combinations of the vertices), overlap against a linear program, and the
    penetration depth against a search over all directions;
(b) configurations with closed forms (a sphere on a plane, a box flat, on a corner, on an edge, two boxes
    edge on edge, a box on a bigger or smaller box, overlapping faces);
(c) swapping A and B swaps the contacts; (d) a rigid motion of both moves the contacts with them;
(e) properties over random shapes and poses (hypothesis).
"""

from functools import lru_cache

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, minimize
from scipy.spatial.transform import Rotation

from reference.collision.narrow_phase import KINDS, Contact, contacts, distance, swap_kind
from reference.collision.shapes import Plane, Sphere, box

from .strategies import pair_poses, planes, polytopes, random_hull, rotations, solid_shapes, unit_vectors, vectors

# Round-off of the geometry: a few dozen operations on coordinates of up to ~10 m.
TOL_ROUNDOFF = 1e-12
# Comparisons of two different computations of the same pose-dependent quantity (other frame, other
# order of operations, rotations composed): ~1e-15 relative on coordinates of up to ~20 m, with margin.
TOL_FRAME = 1e-9
# SLSQP on the squared distance, ftol = 1e-16: the distance comes out to ~1e-8 m or better, the closest
# points (where unique) to ~1e-5 m (the objective is flat to second order at the minimum).
TOL_OPTIMISER = 1e-7
TOL_OPTIMISER_POINTS = 1e-4
# A direction is "an axis" when it is within 1e-6 rad of one.
TOL_SAME_DIRECTION = 1e-6
# The contacts of a configuration that touches exactly on paper, built with rotations and square roots,
# may be apart by round-off; this margin (1 nm) catches them without admitting anything else.
TOUCH = 1e-9

I = np.eye(3)
Z = np.array([0.0, 0.0, 1.0])
UNIT_CUBE = box([1.0, 1.0, 1.0])


def rot(axis, degrees):
    return Rotation.from_rotvec(np.radians(degrees) * np.asarray(axis, dtype=float)).as_matrix()


# --------------------------------------------------------------------------------------------------
# independent computations: an optimiser, a linear program, a search over directions
# --------------------------------------------------------------------------------------------------


def world_vertices(poly, x, R):
    return x + poly.vertices @ R.T


def hull_distance(Va, Vb):
    """min |Σ λ_i a_i − Σ μ_j b_j| over λ, μ ≥ 0 summing to 1 (SLSQP): (distance, point of A, point of B)."""
    na, nb = len(Va), len(Vb)

    def f(z):
        d = z[:na] @ Va - z[na:] @ Vb
        return d @ d, np.concatenate([2.0 * Va @ d, -2.0 * Vb @ d])

    sums = [{"type": "eq", "fun": lambda z: z[:na].sum() - 1.0, "jac": lambda z: np.r_[np.ones(na), np.zeros(nb)]},
            {"type": "eq", "fun": lambda z: z[na:].sum() - 1.0, "jac": lambda z: np.r_[np.zeros(na), np.ones(nb)]}]
    z0 = np.r_[np.full(na, 1.0 / na), np.full(nb, 1.0 / nb)]
    res = minimize(f, z0, jac=True, method="SLSQP", bounds=[(0.0, 1.0)] * (na + nb), constraints=sums,
                   options=dict(ftol=1e-16, maxiter=1000))
    pa, pb = res.x[:na] @ Va, res.x[na:] @ Vb
    return float(np.linalg.norm(pa - pb)), pa, pb


def hulls_overlap(Va, Vb):
    """Whether some point is a convex combination of both vertex sets (a linear feasibility problem)."""
    na, nb = len(Va), len(Vb)
    A_eq = np.zeros((5, na + nb))
    A_eq[:3, :na], A_eq[:3, na:] = Va.T, -Vb.T
    A_eq[3, :na], A_eq[4, na:] = 1.0, 1.0
    res = linprog(np.zeros(na + nb), A_eq=A_eq, b_eq=[0, 0, 0, 1, 1], bounds=(0, None), method="highs",
                  options=dict(primal_feasibility_tolerance=1e-10))
    return res.status == 0


def fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5**0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def penetration_depth(Va, Vb):
    """min over unit u of the overlap max_A u·a − min_B u·b: 20 000 directions, then Nelder–Mead from the best
    few. (The translation of least length that separates the two hulls.)"""

    def overlap(u):
        u = u / np.linalg.norm(u)
        return np.max(Va @ u) - np.min(Vb @ u)

    U = fibonacci_sphere(20000)
    values = np.max(Va @ U.T, axis=0) - np.min(Vb @ U.T, axis=0)
    best = min(values)
    for u0 in U[np.argsort(values)[:5]]:
        res = minimize(overlap, u0, method="Nelder-Mead", options=dict(xatol=1e-12, fatol=1e-14, maxiter=4000))
        best = min(best, res.fun)
    return float(best)


def candidate_axes(a, R_a, b, R_b):
    """The face normals of both bodies and the cross products of their edges, world, unit rows."""
    ea, eb = a.edge_directions() @ R_a.T, b.edge_directions() @ R_b.T
    c = np.cross(ea[:, None], eb[None, :]).reshape(-1, 3)
    c = c[np.linalg.norm(c, axis=1) > 1e-3]
    return np.vstack([a.face_normals @ R_a.T, b.face_normals @ R_b.T, c / np.linalg.norm(c, axis=1)[:, None]])


def depth_below_surface(shape, x, R, p):
    """Signed distance of the point p from the shape's surface, > 0 outside (to check points lie on it)."""
    if isinstance(shape, Sphere):
        return np.linalg.norm(p - x) - shape.radius
    if isinstance(shape, Plane):
        return shape.normal @ (p - x)
    return np.max(shape.face_normals @ (R.T @ (p - x)) - shape.face_offsets)


@lru_cache(maxsize=None)
def random_pair(seed, reach=(0.2, 1.2)):
    """Two random polyhedra (boxes or hulls of 8 points), random orientations, centres f × (r_a + r_b) apart
    with f uniform in ``reach``."""
    gen = np.random.default_rng(seed)

    def shape():
        return box(gen.uniform(0.2, 2.0, 3)) if gen.random() < 0.5 else random_hull(int(gen.integers(2**32)))

    a, b = shape(), shape()
    R_a, R_b = Rotation.random(2, random_state=seed).as_matrix()
    x_a = gen.normal(size=3)
    u = gen.normal(size=3)
    x_b = x_a + gen.uniform(*reach) * (a.bounding_radius + b.bounding_radius) * u / np.linalg.norm(u)
    return a, x_a, R_a, b, x_b, R_b


def assert_contacts_match(found, expected, tol, kinds_up_to_reference=False):
    """The same contacts in any order: each found contact has an expected one with the same points (to tol),
    normal, distance and kind ("vertex-face" and "face-vertex" taken as equal if kinds_up_to_reference)."""
    assert len(found) == len(expected)
    left = list(expected)
    for c in found:
        gaps = [max(np.abs(c.point_a - e.point_a).max(), np.abs(c.point_b - e.point_b).max()) for e in left]
        e = left.pop(int(np.argmin(gaps)))
        np.testing.assert_allclose(c.point_a, e.point_a, atol=tol)
        np.testing.assert_allclose(c.point_b, e.point_b, atol=tol)
        np.testing.assert_allclose(c.normal, e.normal, atol=tol)
        assert c.distance == pytest.approx(e.distance, abs=tol)
        face = {"vertex-face", "face-vertex"}
        assert c.kind == e.kind or (kinds_up_to_reference and {c.kind, e.kind} <= face)


def points(cs, which="a"):
    return np.array(sorted(getattr(c, f"point_{which}").round(9).tolist() for c in cs))


# --------------------------------------------------------------------------------------------------
# (a) against the optimiser, the linear program and the direction search
# --------------------------------------------------------------------------------------------------

SEEDS = range(24)


@pytest.mark.parametrize("seed", SEEDS)
def test_polytope_distance_is_a_lower_bound_and_exact_when_the_nearest_direction_is_an_axis(seed):
    """Random separated pairs: `distance` never exceeds the optimiser's distance D; where the direction of
    the true closest points is a face normal or an edge cross product (vertex–face or edge–edge closest
    features) it equals D, and the nearest contact has the optimiser's points and direction."""
    a, x_a, R_a, b, x_b, R_b = random_pair(seed)
    Va, Vb = world_vertices(a, x_a, R_a), world_vertices(b, x_b, R_b)
    D, pa, pb = hull_distance(Va, Vb)
    d = distance(a, x_a, R_a, b, x_b, R_b)
    assert d <= D + TOL_OPTIMISER
    if D < 1e-6:  # overlapping or touching: checked below
        return
    u = (pa - pb) / D  # from B to A
    if np.max(np.abs(candidate_axes(a, R_a, b, R_b) @ u)) < 1.0 - TOL_SAME_DIRECTION**2 / 2:
        return  # the nearest features are a vertex or an edge against an edge or a vertex: a lower bound only
    assert d == pytest.approx(D, abs=TOL_OPTIMISER)
    nearest = min(contacts(a, x_a, R_a, b, x_b, R_b, margin=D + 0.1), key=lambda c: c.distance)
    assert nearest.distance == pytest.approx(D, abs=TOL_OPTIMISER)
    np.testing.assert_allclose(nearest.normal, u, atol=TOL_OPTIMISER_POINTS)
    np.testing.assert_allclose(nearest.point_a, pa, atol=TOL_OPTIMISER_POINTS)
    np.testing.assert_allclose(nearest.point_b, pb, atol=TOL_OPTIMISER_POINTS)


def test_the_random_pairs_include_both_exact_and_lower_bound_cases():
    """So that the test above is not vacuous: among the separated pairs some are exact, some only bounds."""
    exact = bound = 0
    for seed in SEEDS:
        a, x_a, R_a, b, x_b, R_b = random_pair(seed)
        D = hull_distance(world_vertices(a, x_a, R_a), world_vertices(b, x_b, R_b))[0]
        d = distance(a, x_a, R_a, b, x_b, R_b)
        exact += D > 1e-6 and abs(d - D) < TOL_OPTIMISER
        bound += D > 1e-6 and d < D - 1e-3
    assert exact >= 5 and bound >= 2


@pytest.mark.parametrize("seed", range(8))
def test_overlapping_polytopes_are_minus_the_penetration_depth_apart(seed):
    """Deeply overlapping random pairs: distance = −(least overlap over all directions), and the deepest
    contact is exactly that deep."""
    a, x_a, R_a, b, x_b, R_b = random_pair(1000 + seed, reach=(0.0, 0.1))
    Va, Vb = world_vertices(a, x_a, R_a), world_vertices(b, x_b, R_b)
    depth = penetration_depth(Va, Vb)
    d = distance(a, x_a, R_a, b, x_b, R_b)
    assert depth > 0.0
    assert -d <= depth + TOL_ROUNDOFF  # no direction separates them with less overlap than ours
    assert -d == pytest.approx(depth, abs=1e-8)  # and the search finds no better one
    cs = contacts(a, x_a, R_a, b, x_b, R_b)
    assert cs and min(c.distance for c in cs) == pytest.approx(d, abs=TOL_ROUNDOFF)


@pytest.mark.parametrize("seed", range(12))
def test_sphere_polytope_distance_and_points_match_the_optimiser(seed):
    """Sphere against a polyhedron, centre outside: the exact distance |c − q| − r and the nearest points
    (q from the optimiser over the hull); centre inside: minus the depth to the nearest face plane."""
    gen = np.random.default_rng(500 + seed)
    poly = random_hull(seed) if seed % 2 else box(gen.uniform(0.3, 2.0, 3))
    R = Rotation.random(random_state=seed).as_matrix()
    x = gen.normal(size=3)
    r = gen.uniform(0.1, 1.0)
    u = gen.normal(size=3)
    c = x + gen.uniform(0.0, 2.5) * poly.bounding_radius * u / np.linalg.norm(u)
    sphere = Sphere(r)
    V = world_vertices(poly, x, R)
    D_centre, _, q = hull_distance(c[None, :], V)
    if D_centre > 1e-6:
        expected = D_centre - r
        n = (c - q) / D_centre
    else:  # the centre is inside: the depth is the distance to the nearest facet plane (from scipy's hull)
        from scipy.spatial import ConvexHull

        eq = ConvexHull(V).equations
        k = np.argmax(eq[:, :3] @ c + eq[:, 3])
        expected = eq[k, :3] @ c + eq[k, 3] - r
        n = eq[k, :3]
    assert distance(sphere, c, I, poly, x, R) == pytest.approx(expected, abs=TOL_OPTIMISER)
    (contact,) = contacts(sphere, c, I, poly, x, R, margin=10.0)
    assert contact.distance == pytest.approx(expected, abs=TOL_OPTIMISER)
    np.testing.assert_allclose(contact.normal, n, atol=TOL_OPTIMISER_POINTS)
    np.testing.assert_allclose(contact.point_a, c - r * n, atol=TOL_OPTIMISER_POINTS)
    assert contact.kind in {"sphere-face", "sphere-edge", "sphere-vertex"}
    if D_centre > 1e-6:
        np.testing.assert_allclose(contact.point_b, q, atol=TOL_OPTIMISER_POINTS)


@settings(max_examples=30)
@given(polytopes(), polytopes(), pair_poses())
def test_sign_of_distance_agrees_with_a_linear_program(a, b, poses):
    """distance < 0 exactly where the two hulls share a point (linear feasibility), away from touching."""
    x_a, R_a, x_b, R_b = poses(a.bounding_radius, b.bounding_radius)
    d = distance(a, x_a, R_a, b, x_b, R_b)
    if abs(d) > 1e-9:
        assert (d < 0) == hulls_overlap(world_vertices(a, x_a, R_a), world_vertices(b, x_b, R_b))


# --------------------------------------------------------------------------------------------------
# (b) configurations with closed forms
# --------------------------------------------------------------------------------------------------


def test_sphere_resting_on_a_tilted_plane_touches_below_its_centre():
    n = np.array([0.0, 0.6, 0.8])
    point = np.array([1.0, 2.0, 3.0])
    plane, ball = Plane(n), Sphere(0.5)
    for h in (0.5, 0.7, 0.3):  # centre height over the plane: touching, 0.2 apart, 0.2 deep
        x = point + np.array([0.3, -0.8, 0.6]) + h * n  # (0.3, −0.8, 0.6) lies in the plane
        (c,) = contacts(ball, x, I, plane, point, I, margin=0.25)
        assert c.kind == "sphere-plane"
        np.testing.assert_allclose(c.normal, n)
        np.testing.assert_allclose(c.point_a, x - 0.5 * n, atol=TOL_ROUNDOFF)
        np.testing.assert_allclose(c.point_b, x - h * n, atol=TOL_ROUNDOFF)
        assert c.distance == pytest.approx(h - 0.5, abs=TOL_ROUNDOFF)
        assert distance(ball, x, I, plane, point, I) == pytest.approx(h - 0.5, abs=TOL_ROUNDOFF)
    assert contacts(ball, point + 0.8 * n, I, plane, point, I, margin=0.25) == []


def test_two_spheres_touch_on_the_line_of_centres():
    a, b = Sphere(1.0), Sphere(0.5)
    x_a, x_b = np.array([3.0, 0.0, 4.0]), np.zeros(3)  # 5 m apart, gap 3.5
    (c,) = contacts(a, x_a, I, b, x_b, I, margin=4.0)
    n = np.array([0.6, 0.0, 0.8])
    assert c.kind == "sphere-sphere"
    np.testing.assert_allclose(c.normal, n)
    np.testing.assert_allclose(c.point_a, x_a - n, atol=TOL_ROUNDOFF)
    np.testing.assert_allclose(c.point_b, 0.5 * n, atol=TOL_ROUNDOFF)
    assert c.distance == pytest.approx(3.5) == distance(a, x_a, I, b, x_b, I)
    assert contacts(a, x_a, I, b, x_b, I) == []
    (c,) = contacts(a, x_b, I, b, x_b, I)  # concentric: no direction between them; e_z is taken
    np.testing.assert_allclose(c.normal, Z)
    assert c.distance == pytest.approx(-1.5)


@pytest.mark.parametrize("yaw", [0.0, 30.0, 90.0])
def test_box_flat_on_a_plane_gives_its_four_corners(yaw):
    """A 1 × 2 × 0.5 box resting on z = 0, turned by `yaw` about z: its four bottom corners, normal e_z,
    distances 0, kind vertex–face."""
    b, R = box([1.0, 2.0, 0.5]), rot(Z, yaw)
    x = np.array([0.3, -0.2, 0.25])
    cs = contacts(b, x, R, Plane(Z), np.zeros(3), I, margin=TOUCH)
    corners = x + np.array([[sx * 0.5, sy * 1.0, -0.25] for sx in (-1, 1) for sy in (-1, 1)]) @ R.T
    assert len(cs) == 4 and {c.kind for c in cs} == {"vertex-face"}
    np.testing.assert_allclose(points(cs, "a"), points([_P(p) for p in corners]), atol=1e-9)
    for c in cs:
        np.testing.assert_allclose(c.normal, Z)
        assert abs(c.distance) < TOUCH
        np.testing.assert_allclose(c.point_b, c.point_a * [1, 1, 0], atol=1e-12)
    assert abs(distance(b, x, R, Plane(Z), np.zeros(3), I)) < TOUCH


class _P:
    """A stand-in with point_a = point_b = p, to compare point sets with `points`."""

    def __init__(self, p):
        self.point_a = self.point_b = np.asarray(p)


def corner_down():
    """The rotation that turns the unit cube's corner (−½, −½, −½) straight down: the diagonal onto −e_z."""
    d = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)
    axis = np.cross(d, Z)
    return rot(axis / np.linalg.norm(axis), np.degrees(np.arccos(d @ Z)))


def test_box_on_a_corner_gives_one_vertex_face_contact_on_a_plane_and_on_a_bigger_box():
    R = corner_down()
    x = np.array([0.2, 0.1, np.sqrt(3.0) / 2])  # the lowest corner at height 0
    (c,) = contacts(UNIT_CUBE, x, R, Plane(Z), np.zeros(3), I, margin=TOUCH)
    assert c.kind == "vertex-face"
    np.testing.assert_allclose(c.point_a, [0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(c.normal, Z)
    big = box([4.0, 4.0, 1.0])  # top face at z = 0
    (c,) = contacts(UNIT_CUBE, x, R, big, np.array([0.0, 0.0, -0.5]), I, margin=TOUCH)
    assert c.kind == "vertex-face"
    np.testing.assert_allclose(c.point_a, [0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(c.point_b, [0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(c.normal, Z, atol=1e-12)
    # and swapped: the big box's face against the corner
    (s,) = contacts(big, np.array([0.0, 0.0, -0.5]), I, UNIT_CUBE, x, R, margin=TOUCH)
    assert s.kind == "face-vertex"
    np.testing.assert_allclose(s.normal, -Z, atol=1e-12)
    # lifted by 0.3: face-separated, so `distance` is the Euclidean distance 0.3 exactly
    lifted = x + 0.3 * Z
    assert distance(UNIT_CUBE, lifted, R, big, np.array([0.0, 0.0, -0.5]), I) == pytest.approx(0.3, abs=1e-12)
    assert contacts(UNIT_CUBE, lifted, R, big, np.array([0.0, 0.0, -0.5]), I, margin=0.29) == []


def test_box_on_an_edge_gives_its_two_end_points():
    R = rot([1.0, 0.0, 0.0], 45.0)  # the unit cube on its edge along x
    x = np.array([0.0, 0.0, np.sqrt(0.5)])
    cs = contacts(UNIT_CUBE, x, R, Plane(Z), np.zeros(3), I, margin=TOUCH)
    np.testing.assert_allclose(points(cs, "a"), [[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]], atol=1e-12)


@pytest.mark.parametrize("gap", [0.0, 0.1, -0.05])
def test_crossed_edges_give_one_edge_edge_contact_with_the_oriented_cross_product(gap):
    """A (above) turned 45° about x, so its lowest edge runs along ea = e_x; B (below) turned 45° about y,
    its top edge along eb = e_y. They cross above the origin: one edge–edge contact with
    n = (ea × eb)/|ea × eb| = e_z from B to A, points (0, 0, gap) and (0, 0, 0), distance gap."""
    h = np.sqrt(0.5)
    R_a, R_b = rot([1, 0, 0], 45.0), rot([0, 1, 0], 45.0)
    x_a, x_b = np.array([0.0, 0.0, h + gap]), np.array([0.0, 0.0, -h])
    (c,) = contacts(UNIT_CUBE, x_a, R_a, UNIT_CUBE, x_b, R_b, margin=0.1 + TOUCH)
    assert c.kind == "edge-edge"
    np.testing.assert_allclose(c.normal, np.cross([1, 0, 0], [0, 1, 0]), atol=1e-12)
    np.testing.assert_allclose(c.point_a, [0.0, 0.0, gap], atol=1e-12)
    np.testing.assert_allclose(c.point_b, [0.0, 0.0, 0.0], atol=1e-12)
    assert c.distance == pytest.approx(gap, abs=1e-12)
    assert distance(UNIT_CUBE, x_a, R_a, UNIT_CUBE, x_b, R_b) == pytest.approx(gap, abs=1e-12)
    # A below B: the normal still points from B to A, now −e_z (the slide's ea × eb alone would not say)
    (s,) = contacts(UNIT_CUBE, -x_a, R_a, UNIT_CUBE, -x_b, R_b, margin=0.1 + TOUCH)
    np.testing.assert_allclose(s.normal, -Z, atol=1e-12)
    assert s.distance == pytest.approx(gap, abs=1e-12)


def test_box_flat_on_a_bigger_box_gives_its_four_corners():
    small, big = box([1.0, 0.6, 0.4]), box([3.0, 3.0, 1.0])
    R = rot(Z, 20.0)
    x = np.array([0.4, -0.3, 0.7])  # bottom face at z = 0.5, the big box's top
    cs = contacts(small, x, R, big, np.zeros(3), I, margin=TOUCH)
    corners = x + np.array([[sx * 0.5, sy * 0.3, -0.2] for sx in (-1, 1) for sy in (-1, 1)]) @ R.T
    assert len(cs) == 4 and {c.kind for c in cs} == {"vertex-face"}
    np.testing.assert_allclose(points(cs, "a"), points([_P(p) for p in corners]), atol=1e-9)
    np.testing.assert_allclose(points(cs, "b"), points(cs, "a"), atol=1e-9)
    for c in cs:
        np.testing.assert_allclose(c.normal, Z, atol=1e-12)
        assert abs(c.distance) < TOUCH


def test_bigger_box_on_a_smaller_one_gives_the_smaller_face_corners():
    """The reference face is the larger one: the contacts are the small box's top corners, "face-vertex"."""
    small, big = box([1.0, 0.6, 0.4]), box([3.0, 3.0, 1.0])
    x_small = np.array([0.2, 0.1, -0.2])  # top face at z = 0
    cs = contacts(big, np.array([0.0, 0.0, 0.5]), I, small, x_small, I, margin=TOUCH)
    expected = [[x, y, 0.0] for x in (-0.3, 0.7) for y in (-0.2, 0.4)]
    assert len(cs) == 4 and {c.kind for c in cs} == {"face-vertex"}
    np.testing.assert_allclose(points(cs, "b"), expected, atol=1e-12)
    for c in cs:
        np.testing.assert_allclose(c.normal, Z)


def test_equal_boxes_flat_and_shifted_give_the_overlap_rectangle():
    """Two unit cubes stacked, the top one shifted by (0.5, 0.25): the faces overlap in
    [0, 0.5] × [−0.25, 0.5], whose four corners are the contacts."""
    x_top = np.array([0.5, 0.25, 1.0])
    cs = contacts(UNIT_CUBE, x_top, I, UNIT_CUBE, np.zeros(3), I, margin=TOUCH)
    expected = [[x, y, 0.5] for x in (0.0, 0.5) for y in (-0.25, 0.5)]
    np.testing.assert_allclose(points(cs, "a"), expected, atol=1e-12)
    np.testing.assert_allclose(points(cs, "b"), expected, atol=1e-12)
    assert {c.kind for c in cs} <= {"vertex-face", "face-vertex"} and len({c.kind for c in cs}) == 1


def test_boxes_side_by_side_touching_along_an_edge_give_its_two_ends_once():
    """Unit cube B at the origin, A at (1, 1, 0.3): they touch along the vertical line x = y = ½ for
    z in [−0.2, 0.5]; the contacts are its two ends, each once (clipping a face that meets the other only
    along a line must not repeat points)."""
    cs = contacts(UNIT_CUBE, np.array([1.0, 1.0, 0.3]), I, UNIT_CUBE, np.zeros(3), I, margin=TOUCH)
    np.testing.assert_allclose(points(cs, "a"), [[0.5, 0.5, -0.2], [0.5, 0.5, 0.5]], atol=1e-12)
    for c in cs:
        assert abs(c.distance) < TOUCH
        assert c.normal @ [1.0, 1.0, 0.0] > 0.0  # from B toward A: +x or +y, both are normals there


def test_a_square_turned_45_degrees_on_a_square_gives_the_octagon():
    """Unit cube on a unit cube, turned 45° about z: the faces overlap in a regular octagon with vertices
    (±½, ±(√½ − ½)) and (±(√½ − ½), ±½)."""
    cs = contacts(UNIT_CUBE, np.array([0.0, 0.0, 1.0]), rot(Z, 45.0), UNIT_CUBE, np.zeros(3), I, margin=TOUCH)
    s = np.sqrt(0.5) - 0.5
    expected = [[x, y, 0.5] for x, y in [(0.5, s), (0.5, -s), (-0.5, s), (-0.5, -s),
                                         (s, 0.5), (-s, 0.5), (s, -0.5), (-s, -0.5)]]
    np.testing.assert_allclose(points(cs, "a"), np.array(sorted(expected)), atol=1e-12)


def test_box_sunk_into_a_box_face_reports_the_depth_at_every_corner():
    """A unit cube 0.1 deep in a bigger box's top face: four corners at distance −0.1."""
    pair = (UNIT_CUBE, np.array([0.0, 0.0, 0.9]), I, box([3.0, 3.0, 1.0]), np.zeros(3), I)
    cs = contacts(*pair)
    assert len(cs) == 4
    for c in cs:
        assert c.distance == pytest.approx(-0.1)
        assert c.point_a[2] == pytest.approx(0.4) and c.point_b[2] == pytest.approx(0.5)
    assert distance(*pair) == pytest.approx(-0.1)


def test_sphere_against_a_box_face_edge_vertex_and_from_inside():
    """Unit cube at the origin, sphere of radius 0.25; the centre above a face, beside an edge, beyond a
    corner, and inside (nearest face +x at depth 0.1)."""
    ball = Sphere(0.25)
    cases = [  # centre, nearest point q of the cube, kind
        ([0.1, 0.2, 1.0], [0.1, 0.2, 0.5], "sphere-face"),
        ([1.0, 0.2, 1.0], [0.5, 0.2, 0.5], "sphere-edge"),
        ([1.0, 1.5, -1.0], [0.5, 0.5, -0.5], "sphere-vertex"),
    ]
    for centre, q, kind in cases:
        centre, q = np.array(centre), np.array(q)
        (c,) = contacts(ball, centre, I, UNIT_CUBE, np.zeros(3), I, margin=2.0)
        n = (centre - q) / np.linalg.norm(centre - q)
        assert c.kind == kind
        np.testing.assert_allclose(c.point_b, q, atol=1e-12)
        np.testing.assert_allclose(c.normal, n, atol=1e-12)
        assert c.distance == pytest.approx(np.linalg.norm(centre - q) - 0.25)
    (c,) = contacts(ball, np.array([0.4, 0.1, 0.0]), I, UNIT_CUBE, np.zeros(3), I)
    assert c.kind == "sphere-face"
    np.testing.assert_allclose(c.normal, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(c.point_b, [0.5, 0.1, 0.0])
    assert c.distance == pytest.approx(-0.1 - 0.25)


def test_two_planes_have_no_contacts():
    assert contacts(Plane(Z), np.zeros(3), I, Plane(-Z), np.ones(3), I) == []
    assert distance(Plane(Z), np.zeros(3), I, Plane(-Z), np.array([0.0, 0.0, 2.0]), I) == pytest.approx(2.0)
    assert distance(Plane(Z), np.zeros(3), I, Plane(np.array([1.0, 0.0, 0.0])), np.zeros(3), I) == -np.inf


def test_every_kind_swaps_to_a_kind():
    assert {swap_kind(k) for k in KINDS} == set(KINDS)
    assert swap_kind("vertex-face") == "face-vertex" and swap_kind("edge-edge") == "edge-edge"


# --------------------------------------------------------------------------------------------------
# (c), (d), (e): properties over random shapes and poses
# --------------------------------------------------------------------------------------------------


@st.composite
def any_pair(draw, closest=0.0):
    """(shape_a, x_a, R_a, shape_b, x_b, R_b): two solids near each other, or a solid and a plane; the
    centres at least `closest` × (r_a + r_b) apart (or over the plane)."""
    a = draw(solid_shapes())
    if draw(st.integers(0, 3)) == 0:
        plane, point = draw(planes())
        x_a = point + plane.normal * draw(st.floats(closest - 0.5, 1.2)) * a.bounding_radius
        pair = (a, x_a, draw(rotations()), plane, point, I)
        return pair if draw(st.booleans()) else pair[3:] + pair[:3]
    b = draw(solid_shapes())
    x_a, R_a, x_b, R_b = draw(pair_poses(closest=closest))(a.bounding_radius, b.bounding_radius)
    return a, x_a, R_a, b, x_b, R_b


# Deep overlap (more than a tenth of the smaller body's radius) is left out of the symmetry properties:
# there several axes can tie exactly (concentric spheres have no direction at all; a cube pushed diagonally
# into an aligned cube is as deep along x as along y), and which one is reported depends on the order of
# the faces and on the world frame. (Two equal solids in one place cannot be reported symmetrically by any
# rule.) The simulator asks for contacts at the time of impact, where the overlap is round-off.
DEEP = 0.1


def shallow(a, x_a, R_a, b, x_b, R_b):
    radii = [s.bounding_radius for s in (a, b) if not isinstance(s, Plane)]
    return distance(a, x_a, R_a, b, x_b, R_b) >= -DEEP * min(radii)


MARGIN = 0.05


@settings(max_examples=60)
@given(any_pair(closest=0.5))
def test_swapping_a_and_b_swaps_points_flips_normals_and_swaps_kinds_and_features(pair):
    a, x_a, R_a, b, x_b, R_b = pair
    assume(shallow(*pair))
    forward = contacts(a, x_a, R_a, b, x_b, R_b, margin=MARGIN)
    backward = contacts(b, x_b, R_b, a, x_a, R_a, margin=MARGIN)
    assert_contacts_match(backward, [c.swapped() for c in forward], TOL_FRAME)
    # and the features with them: A's vertex on B's face becomes B's vertex on A's face
    assert sorted((c.kind, c.features) for c in backward) == sorted((c.kind, c.features) for c in
                                                                   (c.swapped() for c in forward))
    assert distance(b, x_b, R_b, a, x_a, R_a) == pytest.approx(distance(a, x_a, R_a, b, x_b, R_b), abs=TOL_FRAME)


def moved(shape, x, R, Q, s):
    """The shape's pose after the rigid motion y ↦ Q y + s (a plane's normal turns with it)."""
    if isinstance(shape, Plane):
        return Plane(Q @ shape.normal), Q @ x + s, R
    return shape, Q @ x + s, Q @ R


@settings(max_examples=60)
@given(any_pair(closest=0.5), rotations(), vectors(10.0))
def test_a_rigid_motion_of_both_moves_the_contacts_with_them(pair, Q, s):
    """y ↦ Q y + s applied to both bodies: points map the same way, normals turn by Q, distances and kinds
    stay (a face on a face of equal area is a tie, decided by the world normals, so there vertex–face and
    face–vertex may trade places; the points do not)."""
    a, x_a, R_a, b, x_b, R_b = pair
    assume(shallow(*pair))
    before = contacts(a, x_a, R_a, b, x_b, R_b, margin=MARGIN)
    after = contacts(*moved(a, x_a, R_a, Q, s), *moved(b, x_b, R_b, Q, s), margin=MARGIN)
    expected = [Contact(Q @ c.point_a + s, Q @ c.point_b + s, Q @ c.normal, c.distance, c.kind) for c in before]
    assert_contacts_match(after, expected, TOL_FRAME, kinds_up_to_reference=len(before) > 1)
    d_after = distance(*moved(a, x_a, R_a, Q, s), *moved(b, x_b, R_b, Q, s))
    assert d_after == pytest.approx(distance(a, x_a, R_a, b, x_b, R_b), abs=TOL_FRAME)


@settings(max_examples=80)
@given(any_pair(), st.floats(0.0, 0.5))
# centres 5e-160 apart: v/|v| of a subnormal v is not a unit vector unless v is scaled first
@example((Sphere(1.0), np.zeros(3), I, Sphere(1.0), np.array([0.0, 0.0, 5.49624906e-160]), I), 0.0)
def test_every_contact_is_a_pair_of_surface_points_with_a_unit_normal_within_the_margin(pair, margin):
    a, x_a, R_a, b, x_b, R_b = pair
    cs = contacts(a, x_a, R_a, b, x_b, R_b, margin=margin)
    for c in cs:
        assert c.kind in KINDS
        assert np.linalg.norm(c.normal) == pytest.approx(1.0, abs=TOL_ROUNDOFF)
        assert c.distance == pytest.approx(c.normal @ (c.point_a - c.point_b), abs=TOL_ROUNDOFF)
        assert c.distance <= margin
        assert abs(depth_below_surface(a, x_a, R_a, c.point_a)) < TOL_FRAME
        assert abs(depth_below_surface(b, x_b, R_b, c.point_b)) < TOL_FRAME
    d = distance(a, x_a, R_a, b, x_b, R_b)
    if d < 0.0:  # overlapping: there are contacts, and the deepest is as deep as `distance` says
        assert cs and min(c.distance for c in cs) == pytest.approx(d, abs=TOL_FRAME)
    if cs:  # distance is a lower bound of the contact distances
        assert d <= min(c.distance for c in cs) + TOL_FRAME
    else:
        assert d > -TOL_FRAME


@settings(max_examples=40)
@given(any_pair(), st.floats(0.0, 1.0))
# touching spheres whose distance, recomputed from the contact points, came out 1e-16 above the margin
@example((Sphere(0.38946865334935754), np.zeros(3), I, Sphere(1.0), np.array([0.0, 0.0, 1.3894686533493575]), I), 0.5)
def test_a_larger_margin_keeps_every_contact(pair, margin):
    a, x_a, R_a, b, x_b, R_b = pair
    tight = contacts(a, x_a, R_a, b, x_b, R_b, margin=0.0)
    loose = contacts(a, x_a, R_a, b, x_b, R_b, margin=margin)
    assert len(loose) >= len(tight)
    assert_contacts_match([c for c in loose if c.distance <= 0.0], tight, TOL_ROUNDOFF)


def largest_jump(f, t0, t1, n=64):
    t = np.linspace(t0, t1, n + 1)
    d = np.abs(np.diff([f(ti) for ti in t]))
    k = int(np.argmax(d))
    return d[k], t[k], t[k + 1]


@settings(max_examples=25)
@given(polytopes(), polytopes(), pair_poses(reach=1.0), unit_vectors(), st.floats(0.05, 1.0))
def test_polytope_distance_is_continuous_along_a_rotation(a, b, poses, axis, start):
    """B turns about `axis` through its centre from `start` to start + 0.3 rad. The largest jump of
    `distance` between 64 samples must shrink (to a quarter or less) when its interval is sampled 64 times
    finer, at one of three levels; a discontinuity would not shrink. (The value is continuous but can be
    steep where two edges pass close to parallel, hence the levels.)"""
    x_a, R_a, x_b, R_b = poses(a.bounding_radius, b.bounding_radius)

    def f(theta):
        return distance(a, x_a, R_a, b, x_b, rot(axis, np.degrees(theta)) @ R_b)

    jump, t0, t1 = largest_jump(f, start, start + 0.3)
    for _ in range(3):
        finer, t0, t1 = largest_jump(f, t0, t1)
        if finer <= jump / 4 + TOL_ROUNDOFF:
            return
    raise AssertionError(f"distance jumps by {finer:.3g} within [{t0!r}, {t1!r}] (coarse {jump:.3g})")


@settings(max_examples=30)
@given(polytopes(), polytopes(), pair_poses(reach=1.0))
def test_distance_is_zero_at_first_touch(a, b, poses):
    """Move B along the line of centres until `distance` changes sign (brentq): there the two hulls just
    touch — the linear program finds them overlapping 10 µm deeper and apart 10 µm farther."""
    from scipy.optimize import brentq

    x_a, R_a, x_b, R_b = poses(a.bounding_radius, b.bounding_radius)
    u = x_b - x_a
    if np.linalg.norm(u) < 1e-3:
        u = Z
    u = u / np.linalg.norm(u)
    far = a.bounding_radius + b.bounding_radius + 1.0

    def f(s):
        return distance(a, x_a, R_a, b, x_a + s * u, R_b)

    s0 = brentq(f, 0.0, far, xtol=1e-13) if f(0.0) < 0 else None
    if s0 is None:
        return
    assert abs(f(s0)) < 1e-9
    Va = world_vertices(a, x_a, R_a)
    assert hulls_overlap(Va, world_vertices(b, x_a + (s0 - 1e-5) * u, R_b))
    assert not hulls_overlap(Va, world_vertices(b, x_a + (s0 + 1e-5) * u, R_b))


# --- the slide's two contact normals, as functions ----------------------------------------------------------

@given(polytopes())
def test_face_normal_of_each_face_is_the_polytopes_outward_normal(poly):
    """Newell's normal of each face polygon (vertices counter-clockwise from outside) is the normal the hull
    stored for it (from Qhull's plane equations, an independent route)."""
    from reference.collision.narrow_phase import face_normal

    for face, n in zip(poly.faces, poly.face_normals):
        np.testing.assert_allclose(face_normal(poly.vertices[list(face)]), n, atol=1e-9)


def test_edge_edge_normal_is_unit_perpendicular_and_on_the_side_asked():
    from reference.collision.narrow_phase import edge_edge_normal

    ea, eb = np.array([2.0, 0.0, 0.0]), np.array([0.0, 3.0, 0.5])  # not unit: n must still be
    n = edge_edge_normal(ea, eb, toward=[0.0, 0.0, -1.0])
    assert n @ ea == 0.0 and abs(n @ eb) < 1e-15 and abs(np.linalg.norm(n) - 1.0) < 1e-15 and n[2] < 0.0
    np.testing.assert_array_equal(edge_edge_normal(ea, eb, toward=[0.0, 0.0, 1.0]), -n)
    stacked = edge_edge_normal(np.stack([ea, eb]), np.stack([eb, ea]), toward=np.stack([[0, 0, -1.0]] * 2))
    np.testing.assert_array_equal(stacked, [n, n])


# --------------------------------------------------------------------------------------------------
# features: what each contact touches, so that the same contact is known at the next step
# --------------------------------------------------------------------------------------------------

from reference.collision.narrow_phase import KIND_CODE, feature_number  # noqa: E402
from reference.collision.shapes import Polytope  # noqa: E402

# A contact point lies on its feature to round-off of the geometry (clipping, projections): TOL_FRAME.


def feature_of(shape, f):
    """("vertex" | "edge" | "face", index) of feature number f of a polyhedron (``feature_number``'s inverse)."""
    V, E = len(shape.vertices), len(shape.edges)
    return ("vertex", f) if f < V else ("edge", f - V) if f < V + E else ("face", f - V - E)


def off_feature(shape, x, R, f, p):
    """How far the world point p is from feature f of the shape at pose (x, R), m (0 for a sphere's or a
    plane's one feature, which every contact touches)."""
    if not isinstance(shape, Polytope):
        assert f == 0
        return 0.0
    q = R.T @ (np.asarray(p) - x)  # body frame
    what, k = feature_of(shape, f)
    if what == "vertex":
        return float(np.linalg.norm(q - shape.vertices[k]))
    if what == "edge":
        v0, v1 = shape.vertices[shape.edges[k]]
        t = np.clip((q - v0) @ (v1 - v0) / ((v1 - v0) @ (v1 - v0)), 0.0, 1.0)
        return float(np.linalg.norm(q - (v0 + t * (v1 - v0))))
    return float(abs(shape.face_normals[k] @ q - shape.face_offsets[k]))  # on the face's plane


@settings(max_examples=80)
@given(any_pair(closest=0.5))
def test_every_contact_lies_on_its_features(pair):
    a, x_a, R_a, b, x_b, R_b = pair
    assume(shallow(*pair))
    for c in contacts(a, x_a, R_a, b, x_b, R_b, margin=MARGIN):
        fa, fb = c.features
        assert off_feature(a, x_a, R_a, fa, c.point_a) <= TOL_FRAME
        assert off_feature(b, x_b, R_b, fb, c.point_b) <= TOL_FRAME


def test_a_box_on_a_bigger_box_touches_with_its_corners_on_the_top_face():
    big = box([3.0, 3.0, 1.0])
    cs = contacts(UNIT_CUBE, np.array([0.2, 0.1, 1.0]), I, big, np.zeros(3), I, margin=TOUCH)
    top = feature_number(big, "face", int(np.argmax(big.face_normals @ Z)))
    assert len(cs) == 4
    assert {c.features[1] for c in cs} == {top}
    corners = {c.features[0] for c in cs}  # four distinct vertices of the cube, its bottom ones
    assert len(corners) == 4 and all(UNIT_CUBE.vertices[v][2] == -0.5 for v in corners)
    assert all(c.kind == "vertex-face" for c in cs)


def test_a_box_sliding_over_an_edge_keeps_its_features_while_its_points_move():
    """The unit cube over the edge x = 1.5 of a bigger box's top face: the clipped polygon has two of the
    cube's corners and two points where the cube's bottom edges cross the table's edge. Slid by 1 cm (as in
    box-tipping slipping off the table), the crossing points move with the edge's place on the cube, and
    every contact keeps its features: the same contacts, by key, though not by place."""
    big = box([3.0, 3.0, 1.0])
    before = contacts(UNIT_CUBE, np.array([1.3, 0.0, 1.0]), I, big, np.zeros(3), I, margin=TOUCH)
    after = contacts(UNIT_CUBE, np.array([1.31, 0.0, 1.0]), I, big, np.zeros(3), I, margin=TOUCH)
    assert len(before) == 4
    assert sorted(c.features for c in before) == sorted(c.features for c in after)
    crossings = [c for c in before if feature_of(big, c.features[1])[0] == "edge"]
    assert len(crossings) == 2  # on the table's edge, and on an edge of the cube (its bottom edges along x)
    for c in crossings:
        assert c.point_b[0] == pytest.approx(1.5)
        assert feature_of(UNIT_CUBE, c.features[0])[0] == "edge"
    moved = {c.features: c.point_a for c in after}
    for c in crossings:  # in the cube's frame the crossing moved 1 cm back along the cube's edge
        np.testing.assert_allclose((moved[c.features] - [1.31, 0.0, 1.0]) - (c.point_a - [1.3, 0.0, 1.0]),
                                   [-0.01, 0.0, 0.0], atol=1e-12)
    corner = [c for c in before if c not in crossings]
    assert all(feature_of(UNIT_CUBE, c.features[0])[0] == "vertex" for c in corner)


def test_crossed_edges_name_their_two_edges():
    """The crossed cubes of the edge–edge test: A's lowest edge along e_x, B's top edge along e_y."""
    h = np.sqrt(0.5)
    R_a, R_b = rot([1, 0, 0], 45.0), rot([0, 1, 0], 45.0)
    (c,) = contacts(UNIT_CUBE, np.array([0.0, 0.0, h]), R_a, UNIT_CUBE, np.array([0.0, 0.0, -h]), R_b, margin=TOUCH)
    (what_a, ea), (what_b, eb) = feature_of(UNIT_CUBE, c.features[0]), feature_of(UNIT_CUBE, c.features[1])
    assert c.kind == "edge-edge" and what_a == what_b == "edge"
    for R, e, axis in ((R_a, ea, [1, 0, 0]), (R_b, eb, [0, 1, 0])):
        v0, v1 = UNIT_CUBE.vertices[UNIT_CUBE.edges[e]]
        np.testing.assert_allclose(np.abs(R @ (v1 - v0)), axis, atol=1e-12)  # the edge named runs along the axis


def test_a_sphere_names_the_face_edge_or_vertex_it_touches():
    ball = Sphere(0.25)
    for centre, what in (([0.1, 0.2, 1.0], "face"), ([1.0, 0.2, 1.0], "edge"), ([1.0, 1.5, -1.0], "vertex")):
        (c,) = contacts(ball, np.array(centre), I, UNIT_CUBE, np.zeros(3), I, margin=2.0)
        assert c.features[0] == 0 and feature_of(UNIT_CUBE, c.features[1])[0] == what


def test_kind_codes_number_every_kind_once():
    assert sorted(KIND_CODE.values()) == list(range(len(KINDS))) and set(KIND_CODE) == set(KINDS)


@pytest.mark.parametrize("turn", [0.0, 30.0])
@pytest.mark.parametrize("sx, sy", [(1, 1), (-1, 1), (1, -1), (-1, -1)])
@pytest.mark.parametrize("on_top", [1, -1])
def test_two_faces_overlapping_at_a_corner_give_a_vertex_of_each_and_two_crossings(turn, sx, sy, on_top):
    """A unit cube on (or under) a unit cube, shifted by (±½, ±½) and turned about z: the faces overlap in a
    quadrilateral with a corner of each cube and two points where their edges cross. Clipping makes the
    crossings one after another, so each clipped point must carry the lines it lies on through every later
    clip (in every quadrant, which changes the order in which the polygon meets the side planes)."""
    x_a = np.array([0.5 * sx, 0.5 * sy, on_top])
    cs = contacts(UNIT_CUBE, x_a, rot(Z, turn), UNIT_CUBE, np.zeros(3), I, margin=TOUCH)
    kinds = sorted((feature_of(UNIT_CUBE, c.features[0])[0], feature_of(UNIT_CUBE, c.features[1])[0]) for c in cs)
    assert kinds == [("edge", "edge"), ("edge", "edge"), ("face", "vertex"), ("vertex", "face")]
    for c in cs:
        assert off_feature(UNIT_CUBE, x_a, rot(Z, turn), c.features[0], c.point_a) <= TOL_FRAME
        assert off_feature(UNIT_CUBE, np.zeros(3), I, c.features[1], c.point_b) <= TOL_FRAME


# --------------------------------------------------------------------------------------------------
# many pairs of polyhedra at once (``polytope_gaps``, the contact step's test of all pairs)
# --------------------------------------------------------------------------------------------------


@settings(max_examples=25)
@given(st.lists(st.tuples(polytopes(), polytopes(), pair_poses()), min_size=1, max_size=6))
def test_the_batched_separating_axis_test_is_each_pairs_own_bit_for_bit(pairs):
    """Mixed shapes (boxes, hulls of 5 to 12 points: grouped by their counts), overlapping, touching or apart:
    the separation is ``distance`` of each pair, the same float; and a pair has no contact within any margin
    below its best gap (what lets ``pair_contacts`` skip it)."""
    from reference.collision.narrow_phase import _relative_pose, _separating_axes, polytope_gaps

    polys_a, polys_b, poses = [], [], []
    for a, b, pose in pairs:
        polys_a.append(a)
        polys_b.append(b)
        poses.append(pose(a.bounding_radius, b.bounding_radius))
    x_a, R_a, x_b, R_b = (np.array([p[k] for p in poses]) for k in range(4))
    best, separation = polytope_gaps(polys_a, x_a, R_a, polys_b, x_b, R_b)
    for k, (a, b) in enumerate(zip(polys_a, polys_b)):
        assert separation[k] == distance(a, x_a[k], R_a[k], b, x_b[k], R_b[k])
        assert best[k] == _separating_axes(a, b, *_relative_pose(x_a[k], R_a[k], x_b[k], R_b[k])).best()
        assert separation[k] <= best[k]  # the fade only lowers edge gaps
        below = best[k] - 1e-9 * max(1.0, abs(best[k]))
        assert contacts(a, x_a[k], R_a[k], b, x_b[k], R_b[k], margin=below) == []


def test_the_batched_test_in_chunks_is_the_same(monkeypatch):
    """A group of pairs taken in chunks (here one pair at a time: ``PAIRS_AT_ONCE`` of one box pair's 12 × 12 edge
    pairs) gives the same floats as in one pass."""
    from reference.collision import narrow_phase

    rng = np.random.default_rng(3)
    n = 40
    polys_a = [box(rng.uniform(0.1, 1.0, 3)) for _ in range(n)]
    polys_b = [box(rng.uniform(0.1, 1.0, 3)) for _ in range(n)]
    x_a, x_b = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    R_a = Rotation.random(n, random_state=4).as_matrix()
    R_b = Rotation.random(n, random_state=5).as_matrix()
    whole = narrow_phase.polytope_gaps(polys_a, x_a, R_a, polys_b, x_b, R_b)
    monkeypatch.setattr(narrow_phase, "PAIRS_AT_ONCE", 144)
    chunked = narrow_phase.polytope_gaps(polys_a, x_a, R_a, polys_b, x_b, R_b)
    assert all(np.array_equal(u, v) for u, v in zip(whole, chunked))


def test_the_time_of_impact_reads_the_separating_axes_the_contacts_found(monkeypatch):
    """A row of boxes on the ground, apart from each other: each sub-step's time of impact takes the pairs'
    d(0) from the test ``pair_contacts`` made at the same positions (``gaps``), so the batch runs once per
    sub-step, not twice; where the positions differ (other arrays) it is made again, with the same numbers."""
    import reference as rb
    from reference.collision import narrow_phase, time_of_impact
    from validation import piles

    scene = piles.row(4, duration=0.01)
    calls = []
    batch = narrow_phase.polytope_gaps

    def counting(*args):
        calls.append(len(args[0]))
        return batch(*args)

    monkeypatch.setattr(narrow_phase, "polytope_gaps", counting)
    traj = rb.simulate(scene, "rk4")
    shared = len(calls)
    assert shared > 0
    made = time_of_impact._polytope_distances
    monkeypatch.setattr(time_of_impact, "_polytope_distances",
                        lambda world, state, pairs, gaps=None: made(world, state, pairs))  # never shared
    calls.clear()
    again = rb.simulate(scene, "rk4")
    assert len(calls) > shared  # without the shared results, the time of impact makes the batch itself
    assert np.array_equal(traj.x, again.x) and np.array_equal(traj.p, again.p)
