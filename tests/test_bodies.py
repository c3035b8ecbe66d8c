"""Mass and inertia: the slide's particle sum, shapes, and what no rigid body can have."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from reference.bodies import (
    InertiaError,
    Model,
    box_inertia,
    check_inertia,
    particle_body,
    polyhedron_mass_properties,
    sphere_inertia,
)
from reference.collision.shapes import ShapeError, box, polytope_from_points
from reference.state import State, inertia_world, inverse_inertia_world

from .strategies import rotations, spd_inertias, vectors


def test_particles_at_box_corners():
    # Eight masses m/8 at (±a/2, ±b/2, ±c/2): Ixx = Σ mᵢ (yᵢ² + zᵢ²) = m (b² + c²)/4, products zero.
    a, b, c, m = 0.2, 0.6, 1.0, 4.0
    corners = np.array([[sx * a / 2, sy * b / 2, sz * c / 2] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    mass, com, J0 = particle_body(np.full(8, m / 8), corners + [1.0, 2.0, 3.0])
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(J0, m / 4 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]), atol=1e-14)


def test_uniform_box_and_sphere():
    np.testing.assert_allclose(box_inertia(12.0, (1, 2, 3)), np.diag([13.0, 10.0, 5.0]))
    np.testing.assert_allclose(sphere_inertia(5.0, 2.0), 8.0 * np.eye(3))


@pytest.mark.parametrize("J, why", [
    (np.diag([1.0, 1.0, 3.0]), "triangle inequality"),
    (np.diag([1.0, -1.0, 1.0]), "positive definite"),
    (np.array([[1.0, 0.1, 0], [0.0, 1.0, 0], [0, 0, 1.0]]), "symmetric"),
    (np.diag([1.0, np.nan, 1.0]), "NaN"),
    (np.zeros((3, 3)), "zero"),
])
def test_impossible_inertias_are_rejected(J, why):
    with pytest.raises(InertiaError, match=why):
        check_inertia(J)


@given(spd_inertias())
def test_inertias_of_real_bodies_pass(J):
    check_inertia(J)


@given(spd_inertias(), rotations())
def test_world_inertia_and_its_inverse(J0, R):
    J = inertia_world(R, J0)
    Jinv = inverse_inertia_world(R, np.linalg.inv(J0))
    np.testing.assert_allclose(J @ Jinv, np.eye(3), atol=1e-9)


def test_static_body_has_zero_inverse_mass_and_inertia():
    model = Model.from_bodies(["ground", "box"], [np.inf, 2.0], [None, np.eye(3)], static=[True, False])
    np.testing.assert_array_equal(model.inv_m, [0.0, 0.5])
    np.testing.assert_array_equal(model.J0_inv[0], 0.0)
    s = State(x=np.zeros((2, 3)), R=np.tile(np.eye(3), (2, 1, 1)), p=np.ones((2, 3)), L=np.ones((2, 3)))
    np.testing.assert_array_equal(s.v(model)[0], 0.0)
    np.testing.assert_array_equal(s.omega(model)[0], 0.0)


def test_model_subset_is_those_rows_in_that_order():
    # bodies b2, b0 of a model of four (one static, each with its own mass, inertia and shape): the subset's
    # per-body arrays are exactly those rows, in the order asked for, as constant as the model's
    J0 = [np.diag([1.0, 2.0, 3.0]), None, box_inertia(3.0, [1.0, 2.0, 3.0]), sphere_inertia(4.0, 0.5)]
    shapes = tuple({"shape": "box", "size": [k + 1.0, 1.0, 1.0]} for k in range(4))
    model = Model.from_bodies(["b0", "ground", "b2", "b3"], [1.0, 1.0, 3.0, 4.0], J0, shapes,
                              static=[False, True, False, False])
    idx = [2, 0, 1]
    sub = model.subset(idx)
    assert sub.names == ("b2", "b0", "ground") and sub.n == 3
    assert sub.shapes == (shapes[2], shapes[0], shapes[1])
    for field in ("m", "inv_m", "J0", "J0_inv"):
        np.testing.assert_array_equal(getattr(sub, field), getattr(model, field)[idx])
        assert not getattr(sub, field).flags.writeable
    np.testing.assert_array_equal(sub.dynamic, [True, True, False])
    np.testing.assert_array_equal(sub.principal_axes[1], model.principal_axes[1][idx])
    assert model.subset(np.array([False, True, False, True])).names == ("ground", "b3")  # a mask keeps the order
    assert Model.from_bodies(["a", "b"], [1.0, 2.0], [np.eye(3)] * 2).subset([1]).shapes == ()


def test_state_is_immutable():
    s = State(x=np.zeros((1, 3)), R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.zeros((1, 3)))
    with pytest.raises(ValueError):
        s.x[0, 0] = 1.0
    x = np.zeros((1, 3))
    s = State(x=x, R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.zeros((1, 3)))
    x[0, 0] = 5.0  # the caller's array is not the state's
    assert s.x[0, 0] == 0.0


def test_flat_plate_on_the_triangle_bound_is_accepted():
    # A plate in the xy plane has Iz = Σ m (x² + y²) = Ix + Iy: equality in I1 + I2 ≥ I3 is a real body.
    check_inertia(np.diag([1.0, 2.0, 3.0]))
    # The same plate in a tilted frame: eigvalsh returns the moments with round-off (~1e-16 relative),
    # which the input tolerance TOL_INERTIA_INPUT = 1e-9 must absorb.
    V = Rotation.from_rotvec([0.3, -1.1, 0.7]).as_matrix()
    check_inertia(V @ np.diag([1.0, 2.0, 3.0]) @ V.T)
    a, b, m = 0.3, 0.7, 2.0  # a uniform a × b plate of mass m
    check_inertia(np.diag([m * b * b / 12, m * a * a / 12, m * (a * a + b * b) / 12]))


@pytest.mark.parametrize("order", [(0, 1, 2), (2, 0, 1), (1, 2, 0)])
def test_moments_beyond_the_triangle_bound_are_rejected(order):
    # I1 + I2 = 3 < I3 = 3.001 by 3.3e-4 relative: far beyond the 1e-9 input tolerance, in any order.
    moments = np.array([1.0, 2.0, 3.001])[list(order)]
    with pytest.raises(InertiaError, match="triangle inequality"):
        check_inertia(np.diag(moments))


# --- the uniform convex polyhedron: volume, centre of mass and J0 by the exact polyhedral formulas -----------

# The formula sums one product of O(1) numbers per boundary triangle (12 for a box, a few dozen for a small
# hull), each correct to a few ulps (1.1e-16): 1e-14 relative leaves room for that sum and nothing more.
TOL_POLYHEDRON_ROUNDOFF = 1e-14


def relative_error(actual, expected):
    """max |actual − expected| / max |expected|, entrywise over an array."""
    return float(np.max(np.abs(np.asarray(actual) - expected)) / np.max(np.abs(expected)))


@pytest.mark.parametrize("size, mass", [((1.0, 2.0, 3.0), 12.0), ((0.1, 0.4, 0.8), 1.0), ((1e-3, 5.0, 7.0), 0.3)])
def test_box_given_as_a_convex_reproduces_box_inertia(size, mass):
    """The eight corners of an a × b × c box, as a convex: volume abc, COM at the centre, J0 = box_inertia."""
    half = 0.5 * np.asarray(size)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    for solid in (polyhedron_mass_properties(corners, mass), polyhedron_mass_properties(box(size), mass)):
        assert solid.volume == pytest.approx(np.prod(size), rel=TOL_POLYHEDRON_ROUNDOFF)
        np.testing.assert_allclose(solid.com, 0.0, atol=TOL_POLYHEDRON_ROUNDOFF * max(size))
        assert relative_error(solid.J0, box_inertia(mass, size)) <= TOL_POLYHEDRON_ROUNDOFF


def test_right_corner_tetrahedron_closed_form():
    """The tetrahedron (0, a e₁, b e₂, c e₃), from the textbook integrals over x/a + y/b + z/c ≤ 1:
    V = abc/6, x̄ = (a, b, c)/4, and about the centroid
    J0 = (m/80) [[3(b² + c²), ab, ac], [ab, 3(a² + c²), bc], [ac, bc, 3(a² + b²)]]."""
    a, b, c, m = 0.3, 0.5, 1.1, 2.0
    solid = polyhedron_mass_properties([[0, 0, 0], [a, 0, 0], [0, b, 0], [0, 0, c]], m)
    expected = m / 80 * np.array([[3 * (b * b + c * c), a * b, a * c],
                                  [a * b, 3 * (a * a + c * c), b * c],
                                  [a * c, b * c, 3 * (a * a + b * b)]])
    assert solid.volume == pytest.approx(a * b * c / 6, rel=TOL_POLYHEDRON_ROUNDOFF)
    np.testing.assert_allclose(solid.com, [a / 4, b / 4, c / 4], rtol=TOL_POLYHEDRON_ROUNDOFF)
    assert relative_error(solid.J0, expected) <= TOL_POLYHEDRON_ROUNDOFF


def sympy_mass_properties(points, mass):
    """Independent answer: exact rational integrals of 1, r and r rᵀ over the hull of integer ``points``,
    by sympy's polytope_integrate (Chin, Lasserre and Sukumar's method, sharing no code with reference/),
    over the faces of scipy's ConvexHull, oriented outward. Returns (V, com, J0) as floats."""
    import sympy as sp
    from sympy.integrals.intpoly import polytope_integrate

    x, y, z = sp.symbols("x y z")
    pts = np.asarray(points, dtype=int)
    hull = ConvexHull(pts)
    faces = []
    for simplex, eq in zip(hull.simplices, hull.equations):
        a, b, c = pts[simplex]
        if np.dot(np.cross(b - a, c - a), eq[:3]) < 0:  # counter-clockwise seen from outside
            simplex = simplex[[0, 2, 1]]
        faces.append([int(i) for i in simplex])
    r = (x, y, z)
    monomials = [sp.Integer(1), *r] + [r[i] * r[j] for i in range(3) for j in range(i, 3)]
    integral = polytope_integrate([[tuple(int(v) for v in p) for p in pts]] + faces, monomials, max_degree=2)
    V = integral[1]
    first = sp.Matrix([integral[q] for q in r])
    second = sp.Matrix(3, 3, lambda i, j: integral[r[min(i, j)] * r[max(i, j)]])
    com = first / V
    C = second - V * com * com.T  # ∫ (r − x̄)(r − x̄)ᵀ dV
    J0 = sp.Rational(mass) / V * (C.trace() * sp.eye(3) - C)
    return float(V), np.array(com, dtype=float).ravel(), np.array(J0, dtype=float)


@pytest.mark.parametrize("points", [
    [[0, 0, 0], [3, 1, 0], [1, 4, 1], [2, 1, 5]],  # a general tetrahedron
    np.random.default_rng(1).integers(-5, 6, size=(12, 3)).tolist(),  # a hull with interior points
    np.random.default_rng(7).integers(-9, 10, size=(30, 3)).tolist(),
], ids=["tetrahedron", "hull-12", "hull-30"])
def test_polyhedron_against_exact_integration(points):
    mass = 3  # an integer, so that sympy's answer stays exact
    V, com, J0 = sympy_mass_properties(points, mass)
    solid = polyhedron_mass_properties(points, mass)
    assert solid.volume == pytest.approx(V, rel=TOL_POLYHEDRON_ROUNDOFF)
    assert relative_error(solid.com, com) <= TOL_POLYHEDRON_ROUNDOFF
    assert relative_error(solid.J0, J0) <= TOL_POLYHEDRON_ROUNDOFF


# Monte Carlo: n points uniform in the bounding box; an estimate's standard error is σ/√n of its sample.
# |error| ≤ 5 standard errors fails by chance with probability 6e-7 per quantity (normal tails; the seed
# is fixed, so the test is deterministic and the bound says how far from the truth a correct code can be).
MC_SAMPLES = 400_000
MC_SIGMAS = 5.0


def test_random_hull_against_the_particle_sum_of_monte_carlo_points():
    """The slide's particle sum J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ) over random points inside the hull,
    each with mass m/n: volume, COM and J0 agree with the exact formula within their statistical error."""
    rng = np.random.default_rng(2024)
    points = rng.normal(size=(15, 3)) * [0.3, 0.6, 1.0]
    mass = 2.0
    hull = ConvexHull(points)
    lo, hi = points.min(axis=0), points.max(axis=0)
    samples = rng.uniform(lo, hi, size=(MC_SAMPLES, 3))
    inside = np.all(samples @ hull.equations[:, :3].T + hull.equations[:, 3] <= 0.0, axis=1)
    r = samples[inside]
    n = len(r)
    m_mc, com_mc, J0_mc = particle_body(np.full(n, mass / n), r)
    solid = polyhedron_mass_properties(points, mass)

    box_volume = np.prod(hi - lo)
    f = inside.mean()
    assert abs(f * box_volume - solid.volume) <= MC_SIGMAS * box_volume * np.sqrt(f * (1 - f) / MC_SAMPLES)
    assert m_mc == pytest.approx(mass)
    np.testing.assert_array_less(np.abs(com_mc - solid.com), MC_SIGMAS * r.std(axis=0) / np.sqrt(n))
    rbar = r - com_mc
    integrand = (np.einsum("ij,ij->i", rbar, rbar)[:, None, None] * np.eye(3)
                 - np.einsum("ij,ik->ijk", rbar, rbar))  # per point: r̄ᵀr̄ I − r̄ r̄ᵀ
    standard_error = mass * integrand.std(axis=0) / np.sqrt(n)
    np.testing.assert_array_less(np.abs(J0_mc - solid.J0), MC_SIGMAS * standard_error)


@st.composite
def hull_points(draw):
    """Points whose hull is a solid: 4 to 20 normal-distributed points in an anisotropic cloud (from a drawn
    seed). Anchor: the corners of the unit cube."""
    if draw(st.booleans()):
        return np.array([[sx, sy, sz] for sx in (0, 1) for sy in (0, 1) for sz in (0, 1)], dtype=float)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(4, 20))
    return rng.normal(size=(n, 3)) * [1.0, 0.5, 2.0]


# A rotation and a shift of up to 10 m change each coordinate by a few ulps of 10 (2e-15), which moves
# volume, COM and J0 of an O(1) solid by about that relative to its size; 1e-12 is that with a safety
# factor for thin random hulls (whose J0 is smaller than the square of their extent).
TOL_RIGID_MOTION = 1e-12


@given(hull_points(), rotations(), vectors(10.0))
@example(np.eye(4)[:, :3], np.eye(3), np.zeros(3))  # the corner tetrahedron at rest
def test_polyhedron_moves_with_its_points(points, R, t):
    """Points r → R r + t: V stays, the COM moves the same way, J0 → R J0 Rᵀ (it is about the COM)."""
    mass = 1.7
    solid = polyhedron_mass_properties(points, mass)
    moved = polyhedron_mass_properties(points @ R.T + t, mass)
    extent = np.max(np.abs(points - points.mean(axis=0)))
    assert moved.volume == pytest.approx(solid.volume, rel=TOL_RIGID_MOTION)
    np.testing.assert_allclose(moved.com, R @ solid.com + t, atol=TOL_RIGID_MOTION * (extent + np.max(np.abs(t))))
    scale = mass * extent**2
    np.testing.assert_allclose(moved.J0, R @ solid.J0 @ R.T, atol=TOL_RIGID_MOTION * scale)
    check_inertia(solid.J0)  # a uniform solid is a real rigid body


# Qhull sums its own facets' volumes; both are exact up to a few ulps per facet.
TOL_QHULL_VOLUME = 1e-12


@given(hull_points())
def test_polyhedron_volume_is_qhulls(points):
    """The volume Σ det A / 6 is the one scipy's Qhull computes for the same hull."""
    assert polyhedron_mass_properties(points, 1.0).volume == pytest.approx(ConvexHull(points).volume,
                                                                            rel=TOL_QHULL_VOLUME)


def test_polyhedron_ignores_interior_points_and_scales_with_mass():
    """The hull is the solid: points inside it change nothing; J0 is linear in the mass."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    inner = np.random.default_rng(3).uniform(-0.9, 0.9, size=(20, 3))
    solid = polyhedron_mass_properties(corners, 1.0)
    padded = polyhedron_mass_properties(np.vstack([inner[:10], corners, inner[10:]]), 1.0)
    assert padded.volume == pytest.approx(solid.volume, rel=TOL_POLYHEDRON_ROUNDOFF)
    np.testing.assert_allclose(padded.J0, solid.J0, rtol=TOL_POLYHEDRON_ROUNDOFF)
    np.testing.assert_allclose(polyhedron_mass_properties(corners, 5.0).J0, 5.0 * solid.J0,
                               rtol=TOL_POLYHEDRON_ROUNDOFF)
    poly = polytope_from_points(corners)
    np.testing.assert_array_equal(polyhedron_mass_properties(poly, 1.0).J0, solid.J0)


def test_points_that_span_no_solid_are_shape_errors():
    with pytest.raises(ShapeError, match="at least 4 points"):
        polyhedron_mass_properties([[0, 0, 0], [1, 0, 0], [0, 1, 0]], 1.0)
    with pytest.raises(ShapeError, match="one plane"):
        polyhedron_mass_properties([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], 1.0)
