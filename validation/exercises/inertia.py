"""Exercises of the first half of the lecture: the cross product as a matrix, and the inertia tensor.

    skew           "Das Kreuzprodukt"                                      [a]× with [a]× b = a × b
    particle_body  "Der Trägheitstensor"                                   m, x, J0 of a set of particles
    box_inertia    "Der Trägheitstensor" (a box)                           (m/12) diag(b²+c², a²+c², a²+b²)
    inertia_world  "Die effiziente Berechnung des Trägheitstensors J(t)"   J = R J0 Rᵀ

Each property says what any correct answer satisfies, computed here another way than the reference does
(a cross product, an axis moment as a sum over particles, a Gauss cubature of the box): the reference
passing them is a test of the reference too.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from .core import Exercise, Mistake, Property, as_array, parts
from .inputs import finite, rotations, spd_inertias, unit_vectors, vectors

# Round-off: each formula here is a handful of products and sums of inputs of size ≤ 10, so a correct
# answer, however it is written (a matrix product, np.cross, a loop), is within ~1e-15 of the size of the
# quantity. 1e-12 of that size leaves room for any equivalent formulation; every known mistake is off by
# at least a tenth of it (a wrong sign, a missing term, a factor 4).
TOL_ROUNDOFF = 1e-12


def _size(*arrays):
    return 1.0 + max(float(np.max(np.abs(a))) for a in arrays)


# --- skew ---------------------------------------------------------------------------------------------

def _skew_cross(ctx, a, b):
    A = ctx.run(a)
    ctx.close(f"skew(a) @ b should be a × b (here b = {b.tolist()})", A @ b, np.cross(a, b),
              atol=TOL_ROUNDOFF * _size(a) * _size(b), quantity="a × b", received_as="your skew(a) @ b gives")


def _skew_antisymmetric(ctx, a):
    A = ctx.run(a)
    ctx.close("skew(a) should be antisymmetric: skew(a)ᵀ = −skew(a), zero diagonal", A.T, -A,
              atol=TOL_ROUNDOFF * _size(a), quantity="−skew(a)", received_as="the transpose of your skew(a)")


def _skew_right(a):
    """[a]×ᵀ: every sign swapped (it computes b × a)."""
    a1, a2, a3 = a
    return np.array([[0.0, a3, -a2], [-a3, 0.0, a1], [a2, -a1, 0.0]])


def _skew_one_sign(a):
    """One entry's sign wrong (the bottom row's first)."""
    a1, a2, a3 = a
    return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [a2, a1, 0.0]])


E = np.eye(3)

SKEW = Exercise(
    name="skew",
    reference="reference.algebra:skew",
    slide="Das Kreuzprodukt",
    gloss="the cross product as a skew-symmetric matrix",
    task="Return the 3×3 matrix [a]× of one vector a (shape (3,)), so that [a]× @ b equals a × b.",
    inputs=(("a", "ndarray (3,)", "a vector, in any unit"),),
    returns=(("A", "ndarray (3, 3)", "the matrix [a]× of the slide: A @ b is a × b for every b, in the unit of a"),),
    read=lambda out: as_array(out, (3, 3), "skew(a)"),
    properties=(
        Property("cross-product", "[a]× b = a × b for every a and b", check=_skew_cross,
                 inputs=lambda: st.tuples(vectors(), vectors()),
                 examples=((E[0], E[1]), (E[2], E[0]), (np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 2.0]))),
                 hint="row i of [a]× dotted with b must give component i of a × b = (a2 b3 − a3 b2, a3 b1 − a1 b3, "
                      "a1 b2 − a2 b1)"),
        Property("antisymmetric", "[a]×ᵀ = −[a]×: the matrix is skew-symmetric", check=_skew_antisymmetric,
                 inputs=lambda: st.tuples(vectors()), examples=((np.array([1.0, 2.0, 3.0]),),),
                 hint="each entry below the diagonal is minus its mirror above it, and the diagonal is zero"),
    ),
    mistakes=(
        Mistake("transposed", _skew_right,
                "your matrix is [a]×ᵀ = −[a]×: it computes b × a. Row 1 of [a]× is (0, −a3, a2)"),
        Mistake("one-sign", _skew_one_sign,
                "one entry has the wrong sign, so the matrix is not antisymmetric: compare each entry below the "
                "diagonal with its mirror"),
    ),
)


# --- particle_body ------------------------------------------------------------------------------------

@st.composite
def _particles(draw):
    n = draw(st.integers(1, 6))
    masses = np.array(draw(st.lists(st.floats(0.1, 10.0, **finite), min_size=n, max_size=n)))
    points = np.array(draw(st.lists(st.lists(st.floats(-5.0, 5.0, **finite), min_size=3, max_size=3),
                                    min_size=n, max_size=n)))
    return masses, points


def _read_particle_body(out):
    m, x, J0 = parts(out, ("m", "x", "J0"), "particle_body(...)")
    return as_array(m, (), "m"), as_array(x, (3,), "x"), as_array(J0, (3, 3), "J0")


def _particles_mass_centre(ctx, masses, points):
    m, x, _ = ctx.run(masses, points)
    scale = _size(masses) * _size(points)
    ctx.close("m should be the sum of the particle masses", m, masses.sum(), atol=TOL_ROUNDOFF * scale,
              quantity="m")
    ctx.close("x should be the centre of mass: Σ mᵢ (xᵢ − x) = 0", (masses[:, None] * (points - x)).sum(axis=0),
              np.zeros(3), atol=TOL_ROUNDOFF * scale * len(masses), quantity="Σ mᵢ (xᵢ − x)",
              received_as="your x gives")


def _particles_axis_moments(ctx, masses, points, u):
    """uᵀ J0 u = Σ mᵢ (distance of particle i from the axis through x along u)² for any unit u."""
    _, _, J0 = ctx.run(masses, points)
    x = (masses[:, None] * points).sum(axis=0) / masses.sum()
    r = points - x
    scale = _size(masses) * _size(points) ** 2 * len(masses)
    for axis in (E[0], E[1], E[2], u):
        distance2 = np.sum(np.cross(r, axis) ** 2, axis=1)  # |r̄ᵢ × u|² = squared distance from the axis
        ctx.close(f"uᵀ J0 u should be Σ mᵢ · (distance from the axis)² for u = {axis.tolist()}", axis @ J0 @ axis,
                  masses @ distance2, atol=TOL_ROUNDOFF * scale, quantity="the moment about u",
                  received_as="your J0 gives")
    ctx.close("J0 should be symmetric", J0.T, J0, atol=TOL_ROUNDOFF * scale, quantity="J0",
              received_as="the transpose of your J0")


def _particles_about_the_centre(ctx, masses, points, t):
    """Moving every particle by t moves x by t and leaves J0 (about the centre of mass) as it was."""
    m0, x0, J0 = ctx.run(masses, points)
    m1, x1, J1 = ctx.run(masses, points + t)
    scale = _size(masses) * _size(points, t) ** 2 * len(masses)
    ctx.close(f"x should move with the particles (all moved by t = {t.tolist()})", x1 - x0, t,
              atol=TOL_ROUNDOFF * _size(points, t), quantity="the shift of x", received_as="your x moved by")
    ctx.close(f"J0 is about the centre of mass: moving all particles by t = {t.tolist()} must not change it", J1, J0,
              atol=TOL_ROUNDOFF * scale, quantity="J0 (your J0 before the move)", received_as="your J0 after it")


def _particles_about_origin(masses, points):
    m = masses.sum()
    x = (masses[:, None] * points).sum(axis=0) / m
    rr = np.einsum("i,ij,ij->", masses, points, points)
    return m, x, rr * np.eye(3) - np.einsum("i,ij,ik->jk", masses, points, points)


def _particles_outer_only(masses, points):
    m = masses.sum()
    x = (masses[:, None] * points).sum(axis=0) / m
    r = points - x
    return m, x, -np.einsum("i,ij,ik->jk", masses, r, r)


def _particles_unweighted_centre(masses, points):
    x = points.mean(axis=0)
    r = points - x
    rr = np.einsum("i,ij,ij->", masses, r, r)
    return masses.sum(), x, rr * np.eye(3) - np.einsum("i,ij,ik->jk", masses, r, r)


TWO = (np.array([1.0, 1.0]), np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]))  # a dumbbell: J0 = diag(0, 2, 2)
CORNERS = (np.ones(8), np.array([[i, j, k] for i in (-1.0, 1.0) for j in (-1.0, 1.0) for k in (-1.0, 1.0)]))

PARTICLE_BODY = Exercise(
    name="particle_body",
    reference="reference.bodies:particle_body",
    slide="Der Trägheitstensor",
    gloss="the inertia tensor of rigidly connected particles",
    task="masses is (n,), points is (n, 3). Return (m, x, J0): the total mass, the centre of mass (3,) and the "
         "inertia tensor (3, 3) about the centre of mass.",
    inputs=(("masses", "ndarray (n,)", "the particle masses mᵢ > 0, kg"),
            ("points", "ndarray (n, 3)", "the particle positions xᵢ, in a frame fixed to the body, m")),
    returns=(("m", "float", "the total mass, kg"),
             ("x", "ndarray (3,)", "the centre of mass, in the frame of points, m"),
             ("J0", "ndarray (3, 3)", "the inertia tensor about the centre of mass, in that frame, kg m²")),
    read=_read_particle_body,
    properties=(
        Property("mass-and-centre", "m = Σ mᵢ and the centre of mass x has Σ mᵢ (xᵢ − x) = 0",
                 check=_particles_mass_centre, inputs=lambda: _particles(), examples=(TWO, CORNERS),
                 hint="x = (1/m) Σ mᵢ xᵢ: each position weighted by its mass"),
        Property("axis-moments", "uᵀ J0 u = Σ mᵢ · (distance of particle i from the axis through x along u)²",
                 check=_particles_axis_moments, inputs=lambda: st.tuples(_particles(), unit_vectors()).map(
                     lambda a: (*a[0], a[1])),
                 examples=((*TWO, E[2]), (*CORNERS, E[0])),
                 hint="J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ) with r̄ᵢ = xᵢ − x; its diagonal entries are Σ mᵢ (y² + z²) …"),
        Property("about-the-centre", "J0 is about the centre of mass: moving every particle by t leaves it as it is",
                 check=_particles_about_the_centre, inputs=lambda: st.tuples(_particles(), vectors(5.0)).map(
                     lambda a: (*a[0], a[1])),
                 examples=((*TWO, np.array([0.0, 0.0, 3.0])),),
                 hint="use the positions relative to the centre of mass, r̄ᵢ = xᵢ − x, not the positions themselves"),
    ),
    mistakes=(
        Mistake("about-origin", _particles_about_origin,
                "J0 is about the centre of mass: use r̄ᵢ = xᵢ − x, not xᵢ (yours is about the origin)"),
        Mistake("outer-only", _particles_outer_only,
                "J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ): the term r̄ᵢᵀ r̄ᵢ I is missing (it comes from −[r̄ᵢ]×[r̄ᵢ]×)"),
        Mistake("unweighted-centre", _particles_unweighted_centre,
                "the centre of mass weights each position by its mass: x = Σ mᵢ xᵢ / Σ mᵢ, not the plain mean"),
    ),
)


# --- box_inertia ----------------------------------------------------------------------------------------

def _boxes():
    return st.tuples(st.floats(0.1, 10.0, **finite),
                     st.lists(st.floats(0.05, 3.0, **finite), min_size=3, max_size=3).map(np.array))


def _read_inertia(out):
    return as_array(out, (3, 3), "the inertia")


def _box_gauss(ctx, mass, size):
    """A uniform box has the inertia of 8 particles of m/8 at (±a, ±b, ±c)/(2√3): along each edge the mean of
    x² over [−a/2, a/2] is a²/12, and the two-point Gauss rule ±a/(2√3) integrates x² exactly."""
    J = ctx.run(mass, size)
    g = size / (2.0 * np.sqrt(3.0))
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float) * g
    expected = mass / 8.0 * sum(r @ r * np.eye(3) - np.outer(r, r) for r in corners)
    ctx.close("J should be the inertia of the uniform box: that of 8 particles m/8 at (±a, ±b, ±c)/(2√3)", J,
              expected, atol=TOL_ROUNDOFF * mass * _size(size) ** 2, quantity="J")


def _box_scaling(ctx, mass, size):
    J = ctx.run(mass, size)
    ctx.close("J should grow with the square of the size: J(2·size) = 4 J(size)", ctx.run(mass, 2.0 * size), 4.0 * J,
              atol=TOL_ROUNDOFF * mass * _size(size) ** 2, quantity="4 J(size) (from your J)",
              received_as="your J(2·size)")
    ctx.close("J should be proportional to the mass: J(3m) = 3 J(m)", ctx.run(3.0 * mass, size), 3.0 * J,
              atol=TOL_ROUNDOFF * mass * _size(size) ** 2, quantity="3 J(m) (from your J)", received_as="your J(3m)")
    moments = np.diag(J)
    ctx.that("the moments of a real body obey the triangle inequality I1 + I2 ≥ I3",
             all(moments[i] + moments[(i + 1) % 3] >= moments[(i + 2) % 3] * (1 - 1e-12) for i in range(3)),
             expected="I1 + I2 ≥ I3 for every order", received=np.array2string(moments),
             quantity="moments (the diagonal of J)", received_as="your moments")


def _box_half_lengths(mass, size):
    a, b, c = size
    return mass / 3.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def _box_own_edge(mass, size):
    a, b, c = size
    return mass / 12.0 * np.diag([a * a, b * b, c * c])


def _box_full_squares(mass, size):
    a, b, c = size
    return mass / 12.0 * np.diag([a * a + b * b, b * b + c * c, a * a + c * c])


UNIT_CUBE = (12.0, np.array([1.0, 1.0, 1.0]))  # J = 2 I

BOX_INERTIA = Exercise(
    name="box_inertia",
    reference="reference.bodies:box_inertia",
    slide="Der Trägheitstensor",
    gloss="the inertia tensor of a uniform box",
    task="mass is a number (kg), size the full edge lengths (a, b, c) along the body's x, y, z (m). Return the "
         "3×3 inertia tensor about the centre, in the box's own frame.",
    inputs=(("mass", "float", "the box's mass, uniform, kg"),
            ("size", "ndarray (3,)", "the full edge lengths (a, b, c) along the body's x, y, z, m")),
    returns=(("J0", "ndarray (3, 3)", "the inertia tensor about the centre, in the box's own frame, kg m²"),),
    read=_read_inertia,
    properties=(
        Property("uniform-box", "J is the inertia of the uniform box, equal to that of 8 particles m/8 at "
                 "(±a, ±b, ±c)/(2√3)",
                 checks="J is the inertia tensor of the uniform box, computed here another way",
                 check=_box_gauss, inputs=_boxes,
                 examples=(UNIT_CUBE, (1.0, np.array([0.1, 0.4, 0.8]))),
                 hint="J = (m/12) diag(b² + c², a² + c², a² + b²): each moment comes from the extent across its axis"),
        Property("scaling", "J ∝ m and ∝ size², and its moments obey the triangle inequality", check=_box_scaling,
                 inputs=_boxes, examples=(UNIT_CUBE,), hint="J is linear in m and quadratic in the edge lengths"),
    ),
    mistakes=(
        Mistake("half-lengths", _box_half_lengths,
                "size holds the full edge lengths: J = (m/12)(b² + c²) …; (m/3)(b² + c²) is the formula for half-lengths"),
        Mistake("own-edge", _box_own_edge,
                "the moment about the x axis comes from the extent across it, b and c: (m/12)(b² + c²), not a²"),
        Mistake("axes-swapped", _box_full_squares,
                "the moments are in the wrong order: Jxx = (m/12)(b² + c²) belongs to the x axis, across which the box "
                "extends by b and c"),
    ),
)


# --- inertia_world --------------------------------------------------------------------------------------

def _inertia_axis_moment(ctx, R, J0, u):
    """The moment about a world axis u is the body's moment about the same axis in body coordinates, Rᵀu."""
    J = ctx.run(R, J0)
    ub = R.T @ u
    ctx.close(f"uᵀ J u should be (Rᵀu)ᵀ J0 (Rᵀu) for the world axis u = {u.tolist()}", u @ J @ u, ub @ J0 @ ub,
              atol=TOL_ROUNDOFF * _size(J0), quantity="the moment about u", received_as="your J gives")
    ctx.close("J should be symmetric", J.T, J, atol=TOL_ROUNDOFF * _size(J0), quantity="J",
              received_as="the transpose of your J")


def _inertia_momentum(ctx, R, J0, w_body):
    """A body turning at ω (body coordinates ω_b) has L = R J0 ω_b in the world: J (R ω_b) = R (J0 ω_b)."""
    J = ctx.run(R, J0)
    ctx.close(f"J ω should be the world angular momentum R J0 ω_b (ω_b = {w_body.tolist()})", J @ (R @ w_body),
              R @ (J0 @ w_body), atol=TOL_ROUNDOFF * _size(J0) * _size(w_body), quantity="L = J ω",
              received_as="your J gives")


RZ90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # a quarter turn about z
RACKET = np.diag([0.8 ** 2 + 0.4 ** 2, 0.1 ** 2 + 0.8 ** 2, 0.1 ** 2 + 0.4 ** 2]) / 12.0

INERTIA_WORLD = Exercise(
    name="inertia_world",
    reference="reference.state:inertia_world",
    slide="Die effiziente Berechnung des Trägheitstensors J(t)",
    gloss="the inertia tensor in world coordinates, J(t), from the body's J0",
    task="R is a rotation (3, 3), body → world; J0 the body-frame inertia (3, 3). Return J in world coordinates.",
    inputs=(("R", "ndarray (3, 3)", "the orientation, a rotation: body frame → world frame, no unit"),
            ("J0", "ndarray (3, 3)", "the inertia tensor in the body frame, about the centre of mass, kg m²")),
    returns=(("J", "ndarray (3, 3)", "the same body's inertia tensor in world coordinates, kg m²"),),
    read=_read_inertia,
    properties=(
        Property("axis-moment", "the moment about a world axis u is the body's about Rᵀu: uᵀ J u = (Rᵀu)ᵀ J0 (Rᵀu)",
                 checks="the moment of inertia about any world axis is that of the body about the same axis",
                 check=_inertia_axis_moment, inputs=lambda: st.tuples(rotations(), spd_inertias(), unit_vectors()),
                 examples=((RZ90, RACKET, E[0]), (RZ90, RACKET, np.array([0.6, 0.8, 0.0]))),
                 hint="the tensor turns on both sides: J = R J0 Rᵀ"),
        Property("angular-momentum", "L = J ω = R J0 ω_b for a body turning at ω = R ω_b",
                 checks="J ω is the world angular momentum of the body turning at ω",
                 check=_inertia_momentum, inputs=lambda: st.tuples(rotations(), spd_inertias(), vectors(5.0)),
                 examples=((RZ90, RACKET, E[1]),),
                 hint="J ω = R J0 Rᵀ ω: turn ω into the body frame (Rᵀ), apply J0, turn the result back (R)"),
    ),
    mistakes=(
        Mistake("no-transpose", lambda R, J0: R @ J0,
                "J = R J0 Rᵀ: a tensor is turned on both sides; R J0 alone is not even symmetric"),
        Mistake("backwards", lambda R, J0: R.T @ J0 @ R,
                "Rᵀ J0 R turns the wrong way: R maps the body frame to the world, so J = R J0 Rᵀ"),
    ),
)

EXERCISES = (SKEW, PARTICLE_BODY, BOX_INERTIA, INERTIA_WORLD)
