"""Exercises of the collision steps: the contact normal, the relative velocity, w, Δp and the new momenta.

    face_normal             "3. Schritt: Kontaktnormale n berechnen" (vertex–face)   n = the face's normal
    edge_edge_normal        "3. Schritt: Kontaktnormale n berechnen" (edge–edge)     n = ±(ea × eb)/|ea × eb|
    relative_velocity       "4. Schritt: Kollisionsart bestimmen"                    v_rel = (ẋa − ẋb)·n
    effective_inverse_mass  "5. Schritt: bestimme Δp"                                w = 1/m + (r × n)ᵀ J⁻¹ (r × n)
    impulse_magnitude       "5. Schritt: bestimme Δp"                                v_rel⁺ = −ε v_rel⁻
    apply_impulse           "6. Schritt: neue Geschwindigkeiten berechnen"           p ± Δp n, L ± r × Δp n

n is the unit contact normal from B to A; r_a, r_b the contact point relative to each centre of mass. The
time of impact, the classification by v_rel and the friction impulse are in ``impact``; ``EXERCISES`` here
lists all the collision steps in the slides' order.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from .core import Exercise, Mistake, Property, as_array, parts
from .impact import CLASSIFY, FRICTION_IMPULSE, TIME_OF_IMPACT
from .inertia import TOL_ROUNDOFF
from .inputs import finite, rotations, spd_inertias, unit_vectors, vectors

E = np.eye(3)


def _size(*arrays):
    return 1.0 + max(float(np.max(np.abs(np.asarray(a, dtype=float)))) for a in arrays)


def _vector(what):
    return lambda out: as_array(out, (3,), what)


def _number(what):
    return lambda out: as_array(out, (), what)


def _unit(v):
    return v / np.linalg.norm(v)


# --- face_normal --------------------------------------------------------------------------------------

@st.composite
def _faces(draw):
    """A convex polygon of 3 … 8 vertices, counter-clockwise about R e_z, somewhere in space: (polygon, R e_z)."""
    k = draw(st.integers(3, 8))
    radius = draw(st.floats(0.05, 3.0, **finite))
    start = draw(st.floats(0.0, 2 * np.pi, **finite))
    angles = start + 2 * np.pi * np.arange(k) / k
    flat = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(k)], axis=1)
    R = draw(rotations())
    return flat @ R.T + draw(vectors(5.0)), R[:, 2]


def _face_outward(ctx, polygon, normal):
    n = ctx.run(polygon)
    ctx.close("n should be the unit normal on the side from which the vertices run counter-clockwise", n, normal,
              atol=1e-9, quantity="n")


def _face_every_start(ctx, polygon, normal):
    n = ctx.run(polygon)
    for shift in range(1, len(polygon)):
        ctx.close(f"the normal should not depend on which vertex comes first (started at vertex {shift})",
                  ctx.run(np.roll(polygon, -shift, axis=0)), n, atol=1e-9, quantity="n (yours, from vertex 0)",
                  received_as=f"your n from vertex {shift}")


SQUARE = (np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]), E[2])

FACE_NORMAL = Exercise(
    name="face_normal",
    reference="reference.collision.narrow_phase:face_normal",
    slide="3. Schritt: Kontaktnormale n berechnen",
    gloss="the contact normal of a vertex–face contact: the face's outward normal",
    task="polygon is (k, 3): the face's vertices, counter-clockwise seen from outside. Return the unit outward "
         "normal (3,).",
    inputs=(("polygon", "ndarray (k, 3)", "the face's vertices, k ≥ 3, counter-clockwise seen from outside the "
             "body, world frame, m"),),
    returns=(("n", "ndarray (3,)", "the face's unit outward normal, no unit"),),
    read=_vector("n"),
    properties=(
        Property("outward-unit", "n has length 1 and points to the side from which the vertices run "
                 "counter-clockwise", check=_face_outward, inputs=_faces, examples=(SQUARE,),
                 hint="(p1 − p0) × (p2 − p0) points out of a counter-clockwise face; divide it by its length"),
        Property("any-start", "n does not depend on which vertex is listed first", check=_face_every_start,
                 inputs=_faces, examples=(SQUARE,), hint="use vertices of the polygon itself, not fixed coordinates"),
    ),
    mistakes=(
        Mistake("clockwise", lambda p: _unit(np.cross(p[2] - p[0], p[1] - p[0])),
                "the normal points into the body: with the vertices counter-clockwise seen from outside, "
                "(p1 − p0) × (p2 − p0) points out"),
        Mistake("unnormalised", lambda p: np.cross(p[1] - p[0], p[2] - p[0]),
                "n must have length 1: divide the cross product by its length"),
    ),
)


# --- edge_edge_normal ---------------------------------------------------------------------------------

def _edge_pairs():
    def apart(args):
        ea, eb, toward = args
        c = np.cross(ea, eb)
        size = np.linalg.norm(c)
        return size > 1e-3 * np.linalg.norm(ea) * np.linalg.norm(eb) and abs(c @ toward) > 1e-3 * size
    return st.tuples(vectors(2.0), vectors(2.0), vectors(2.0)).filter(apart)


def _edge_normal(ctx, ea, eb, toward):
    n = ctx.run(ea, eb, toward)
    c = np.cross(ea, eb)
    expected = np.sign(c @ toward) * c / np.linalg.norm(c)
    ctx.close("n should be perpendicular to both edges, of length 1, on the side of `toward`", n, expected, atol=1e-9,
              quantity="n")


EDGE_EDGE_NORMAL = Exercise(
    name="edge_edge_normal",
    reference="reference.collision.narrow_phase:edge_edge_normal",
    slide="3. Schritt: Kontaktnormale n berechnen",
    gloss="the contact normal of an edge–edge contact, of unit length and from B to A",
    task="ea, eb are the two edges' directions (3,), not parallel; toward is a vector from B toward A (3,). "
         "Return the unit normal (3,) perpendicular to both edges with n·toward ≥ 0.",
    inputs=(("ea", "ndarray (3,)", "the direction of A's edge, world frame, m (any length)"),
            ("eb", "ndarray (3,)", "the direction of B's edge, not parallel to ea, m (any length)"),
            ("toward", "ndarray (3,)", "any vector from B toward A, m")),
    returns=(("n", "ndarray (3,)", "the unit contact normal, perpendicular to both edges, pointing from B to A "
              "(n·toward ≥ 0), no unit"),),
    read=_vector("n"),
    properties=(
        Property("unit-oriented", "n ⊥ ea, n ⊥ eb, |n| = 1 and n·toward ≥ 0 (from B to A)", check=_edge_normal,
                 inputs=_edge_pairs,
                 examples=((E[1], E[0], E[2]), (np.array([2.0, 0.0, 0.0]), np.array([0.0, 3.0, 0.0]), E[2])),
                 hint="the slide's n = ea × eb must be divided by its length, and its sign chosen so that it "
                      "points from B to A"),
    ),
    mistakes=(
        Mistake("unnormalised", lambda ea, eb, toward: np.sign(np.cross(ea, eb) @ toward) * np.cross(ea, eb),
                "the slide writes n = ea × eb, but its length is |ea||eb| sin θ: divide by |ea × eb| (the impulse "
                "needs |n| = 1)"),
        Mistake("unoriented", lambda ea, eb, toward: _unit(np.cross(ea, eb)),
                "ea × eb may point from A to B: flip it when n·toward < 0, so that n points from B to A"),
    ),
)


# --- relative_velocity ---------------------------------------------------------------------------------

def _contact_motion():
    return st.tuples(unit_vectors(), vectors(5.0), vectors(5.0), vectors(1.0), vectors(5.0), vectors(5.0),
                     vectors(1.0))


def _relative_definition(ctx, n, va, wa, ra, vb, wb, rb):
    v = ctx.run(n, va, wa, ra, vb, wb, rb)
    xa, xb = va + np.cross(wa, ra), vb + np.cross(wb, rb)  # ẋ = v + ω × r at the contact point of each body
    ctx.close("v_rel should be (ẋa − ẋb)·n with ẋ = v + ω × r", v, (xa - xb) @ n,
              atol=TOL_ROUNDOFF * _size(va, vb) * _size(wa, wb), quantity="v_rel")


def _relative_swap(ctx, n, va, wa, ra, vb, wb, rb):
    v = ctx.run(n, va, wa, ra, vb, wb, rb)
    ctx.close("seen from B (A and B swapped, n → −n) v_rel should be the same", ctx.run(-n, vb, wb, rb, va, wa, ra), v,
              atol=TOL_ROUNDOFF * _size(va, vb) * _size(wa, wb), quantity="v_rel (yours, seen from A)",
              received_as="your v_rel seen from B")


FALLING = (E[2], np.array([0.0, 0.0, -1.0]), np.zeros(3), np.array([0.0, 0.0, -0.5]), np.zeros(3), np.zeros(3),
           np.array([0.0, 0.0, 0.5]))  # A falls onto B at rest: v_rel = −1
SPINNING = (E[2], np.zeros(3), np.array([0.0, 2.0, 0.0]), np.array([0.5, 0.0, 0.0]), np.zeros(3),
            np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.5, 0.0]))

RELATIVE_VELOCITY = Exercise(
    name="relative_velocity",
    reference="reference.collision.impulse:relative_velocity",
    slide="4. Schritt: Kollisionsart bestimmen",
    gloss="the relative normal velocity at the contact, whose sign says colliding, resting or separating",
    task="n is the unit normal from B to A; va, vb the centres' velocities, wa_omega, wb_omega the angular "
         "velocities, ra, rb the contact point relative to each centre (all (3,), world). Return v_rel (a number).",
    inputs=(("n", "ndarray (3,)", "the unit contact normal, from B to A, no unit"),
            ("va", "ndarray (3,)", "A's centre-of-mass velocity, world frame, m/s"),
            ("wa_omega", "ndarray (3,)", "A's angular velocity, world frame, rad/s"),
            ("ra", "ndarray (3,)", "the contact point relative to A's centre of mass, m"),
            ("vb", "ndarray (3,)", "B's centre-of-mass velocity, m/s"),
            ("wb_omega", "ndarray (3,)", "B's angular velocity, rad/s"),
            ("rb", "ndarray (3,)", "the contact point relative to B's centre of mass, m")),
    returns=(("v_rel", "float", "the relative velocity of the two contact points along n, m/s (its sign tells "
              "colliding from separating)"),),
    read=_number("v_rel"),
    properties=(
        Property("definition", "v_rel = (ẋa − ẋb)·n with ẋ = v + ω × r",
                 checks="v_rel is the speed at which the two contact points approach (< 0) or part (> 0) along n",
                 check=_relative_definition,
                 inputs=_contact_motion, examples=(FALLING, SPINNING),
                 hint="each contact point moves with its body: ẋ = v + ω × r; then subtract and project on n"),
        Property("either-side", "v_rel is the same seen from B (A ↔ B, n → −n)", check=_relative_swap,
                 inputs=_contact_motion, examples=(FALLING,),
                 hint="both bodies enter v_rel the same way: (ẋa − ẋb)·n"),
    ),
    mistakes=(
        Mistake("without-B", lambda n, va, wa, ra, vb, wb, rb: (va + np.cross(wa, ra)) @ n,
                "v_rel = (ẋa − ẋb)·n: body B's contact point velocity ẋb = vb + ωb × rb is missing"),
        Mistake("centres-only", lambda n, va, wa, ra, vb, wb, rb: (va - vb) @ n,
                "the contact points move with the rotation too: ẋ = v + ω × r, not only the centre's v"),
        Mistake("r-cross-omega", lambda n, va, wa, ra, vb, wb, rb: (va + np.cross(ra, wa) - vb - np.cross(rb, wb)) @ n,
                "a rotating body's point moves at ω × r; r × ω is its opposite"),
    ),
)


# --- effective_inverse_mass ------------------------------------------------------------------------------

def _bodies_at_contacts():
    return st.tuples(st.floats(0.1, 10.0, **finite), st.tuples(spd_inertias(), rotations()), vectors(1.0),
                     unit_vectors()).map(lambda a: (1.0 / a[0], a[1][1] @ np.linalg.inv(a[1][0]) @ a[1][1].T, a[2], a[3]))


def _w_response(ctx, inv_m, J_inv, r, n):
    """The slide's derivation: a unit impulse along n at r changes v by n/m and ω by J⁻¹(r × n); the contact
    point's velocity along n then changes by (Δv + Δω × r)·n, which is w."""
    w = ctx.run(inv_m, J_inv, r, n)
    dv, dw = inv_m * n, J_inv @ np.cross(r, n)
    ctx.close("w should be the change of the contact point's velocity along n per unit impulse along n",
              w, (dv + np.cross(dw, r)) @ n, atol=TOL_ROUNDOFF * _size(inv_m, J_inv) * _size(r) ** 2, quantity="w")


def _w_centred(ctx, inv_m, J_inv, r, n):
    ctx.close("a contact on the line of n through the centre (r ∥ n) turns nothing: w = 1/m",
              ctx.run(inv_m, J_inv, 0.7 * n, n), inv_m, atol=TOL_ROUNDOFF * _size(inv_m, J_inv),
              quantity="w = 1/m", received_as="your w at r = 0.7 n")


LEVER = (1.0, np.eye(3), np.array([1.0, 0.0, 0.0]), E[2])  # w = 1 + 1 = 2

EFFECTIVE_INVERSE_MASS = Exercise(
    name="effective_inverse_mass",
    reference="reference.collision.impulse:effective_inverse_mass",
    slide="5. Schritt: bestimme Δp",
    gloss="the effective inverse mass w of a body at the contact",
    task="inv_m = 1/m (a number), J_inv the world inverse inertia (3, 3), r the contact point relative to the "
         "centre (3,), n the unit normal (3,). Return w = 1/m + (r × n)ᵀ J⁻¹ (r × n) (a number).",
    inputs=(("inv_m", "float", "1/m, the body's inverse mass, 1/kg"),
            ("J_inv", "ndarray (3, 3)", "the body's inverse inertia tensor in world coordinates, 1/(kg m²)"),
            ("r", "ndarray (3,)", "the contact point relative to the body's centre of mass, world frame, m"),
            ("n", "ndarray (3,)", "the unit contact normal, no unit")),
    returns=(("w", "float", "the effective inverse mass: how much the contact point's velocity along n changes "
              "per unit impulse along n, 1/kg"),),
    read=_number("w"),
    properties=(
        Property("impulse-response", "w is the change of ẋ·n at the contact per unit impulse along n",
                 check=_w_response, inputs=_bodies_at_contacts, examples=(LEVER,),
                 hint="w = 1/m + (r × n)ᵀ J⁻¹ (r × n): the translation's share plus the rotation's"),
        Property("centred", "a contact in line with the centre (r ∥ n) gives w = 1/m", check=_w_centred,
                 inputs=_bodies_at_contacts, examples=(LEVER,),
                 hint="the rotation's share (r × n)ᵀ J⁻¹ (r × n) vanishes for r ∥ n"),
    ),
    mistakes=(
        Mistake("J-not-inverse", lambda inv_m, J_inv, r, n: inv_m + np.cross(r, n) @ np.linalg.inv(J_inv) @ np.cross(r, n),
                "w needs the inverse inertia: (r × n)ᵀ J⁻¹ (r × n), not J"),
        Mistake("no-translation", lambda inv_m, J_inv, r, n: np.cross(r, n) @ J_inv @ np.cross(r, n),
                "the term 1/m is missing: the impulse also moves the centre of mass"),
    ),
)


# --- impulse_magnitude --------------------------------------------------------------------------------------

def _collisions():
    return st.tuples(st.floats(-10.0, -1e-3, **finite), st.floats(0.0, 1.0, **finite),
                     st.floats(0.01, 10.0, **finite), st.one_of(st.just(0.0), st.floats(0.01, 10.0, **finite)))


def _restitution_law(ctx, v_rel, eps, wa, wb):
    dp = ctx.run(v_rel, eps, wa, wb)
    ctx.close("after the impulse v_rel⁺ = v_rel⁻ + Δp (wa + wb) should be −ε v_rel⁻", v_rel + dp * (wa + wb),
              -eps * v_rel, atol=TOL_ROUNDOFF * _size(v_rel), quantity="v_rel⁺", received_as="your Δp gives")
    ctx.that("a colliding contact (v_rel⁻ < 0) is pushed apart: Δp ≥ 0", dp >= 0.0, "≥ 0", repr(float(dp)),
             quantity="Δp")


HEAD_ON = (-2.0, 1.0, 1.0, 1.0)  # two unit masses, elastic: Δp = 2
ON_THE_GROUND = (-1.0, 0.5, 1.0, 0.0)  # a unit mass on a static body: Δp = 1.5

IMPULSE_MAGNITUDE = Exercise(
    name="impulse_magnitude",
    reference="reference.collision.impulse:impulse_magnitude",
    slide="5. Schritt: bestimme Δp",
    gloss="the size of the collision impulse, from the restitution law",
    task="v_rel < 0 the relative normal velocity before the impact, restitution ε in [0, 1], wa, wb the effective "
         "inverse masses (wb = 0 for a static body). Return Δp (a number) such that v_rel⁺ = −ε v_rel⁻.",
    inputs=(("v_rel", "float", "the relative normal velocity just before the impact, v_rel⁻ < 0 (colliding), m/s"),
            ("restitution", "float", "the coefficient of restitution ε in [0, 1], no unit"),
            ("wa", "float", "A's effective inverse mass at the contact, 1/kg"),
            ("wb", "float", "B's effective inverse mass at the contact, 1/kg (0 for a static body)")),
    returns=(("dp", "float", "the size Δp of the impulse along n (A gets +Δp n, B −Δp n) after which the bodies "
              "leave with v_rel⁺ = −ε v_rel⁻, N s"),),
    read=_number("Δp"),
    properties=(
        Property("restitution-law", "v_rel⁺ = v_rel⁻ + Δp (wa + wb) = −ε v_rel⁻, with Δp ≥ 0",
                 checks="after your Δp the bodies leave with v_rel⁺ = −ε v_rel⁻, and Δp pushes them apart (Δp ≥ 0)",
                 check=_restitution_law,
                 inputs=_collisions, examples=(HEAD_ON, ON_THE_GROUND),
                 hint="A gets +Δp n and B −Δp n, so v_rel changes by Δp (wa + wb); solve for Δp"),
    ),
    mistakes=(
        Mistake("slide-sign", lambda v, e, wa, wb: (1.0 + e) * v / (wb - wa),
                "the slide's Δp = (1 + ε) v_rel⁻ / (wb − wa) is wrong (see the errata): B receives −Δp n, so its w "
                "adds to A's: Δp = −(1 + ε) v_rel⁻ / (wa + wb)"),
        Mistake("no-one-plus", lambda v, e, wa, wb: -e * v / (wa + wb),
                "the factor is (1 + ε), not ε: the impulse first stops the approach (1) and then reverses ε of it"),
        Mistake("stop-only", lambda v, e, wa, wb: -v / (wa + wb),
                "v_rel⁺ = −ε v_rel⁻ needs the factor (1 + ε): yours only stops the bodies (ε is missing)"),
    ),
)


# --- apply_impulse -------------------------------------------------------------------------------------------

def _impulses():
    return st.tuples(vectors(5.0), vectors(2.0), vectors(5.0), vectors(2.0), vectors(1.0), vectors(1.0),
                     unit_vectors(), st.floats(0.0, 5.0, **finite))


def _read_momenta(out):
    pa, La, pb, Lb = parts(out, ("p_a", "L_a", "p_b", "L_b"), "apply_impulse(...)")
    return tuple(as_array(v, (3,), name) for v, name in zip((pa, La, pb, Lb), ("p_a", "L_a", "p_b", "L_b")))


def _impulse_along_n(ctx, pa, La, pb, Lb, ra, rb, n, dp):
    pa1, La1, pb1, Lb1 = ctx.run(pa, La, pb, Lb, ra, rb, n, dp)
    tol = TOL_ROUNDOFF * _size(pa, pb, La, Lb) * _size(dp)
    ctx.close("A's momentum should change by +Δp n", pa1 - pa, dp * n, atol=tol, quantity="the change of p_a",
              received_as="your p_a changed by")
    ctx.close("B's momentum should change by −Δp n (Newton's third law)", pb1 - pb, -dp * n, atol=tol,
              quantity="the change of p_b", received_as="your p_b changed by")
    ctx.close("A's angular momentum should change by r_a × (Δp n)", La1 - La, np.cross(ra, dp * n), atol=tol,
              quantity="the change of L_a", received_as="your L_a changed by")
    ctx.close("B's angular momentum should change by r_b × (−Δp n)", Lb1 - Lb, -np.cross(rb, dp * n), atol=tol,
              quantity="the change of L_b", received_as="your L_b changed by")


def _impulse_conserves(ctx, pa, La, pb, Lb, ra, rb, n, dp):
    """With the contact point at the origin the centres are at −r_a and −r_b: the total linear momentum and the
    total angular momentum about the origin, L + x × p summed, do not change."""
    pa1, La1, pb1, Lb1 = ctx.run(pa, La, pb, Lb, ra, rb, n, dp)
    tol = TOL_ROUNDOFF * _size(pa, pb, La, Lb) * _size(dp) * _size(ra, rb)

    def total(pa, La, pb, Lb):
        return La + np.cross(-ra, pa) + Lb + np.cross(-rb, pb)
    ctx.close("the total momentum p_a + p_b should not change", pa1 + pb1, pa + pb, atol=tol,
              quantity="p_a + p_b (before)", received_as="your p_a + p_b after")
    ctx.close("the total angular momentum about the contact point should not change", total(pa1, La1, pb1, Lb1),
              total(pa, La, pb, Lb), atol=tol, quantity="the total angular momentum (before)",
              received_as="yours after")


DROP = (np.array([0.0, 0.0, -1.0]), np.zeros(3), np.zeros(3), np.zeros(3), np.array([0.3, 0.0, -0.5]),
        np.array([0.3, 0.0, 0.5]), E[2], 1.5)

APPLY_IMPULSE = Exercise(
    name="apply_impulse",
    reference="reference.collision.impulse:apply_impulse",
    slide="6. Schritt: neue Geschwindigkeiten berechnen",
    gloss="the new momenta after the impulse (and so the new velocities)",
    task="p_a, L_a, p_b, L_b the momenta before (3,) each; r_a, r_b the contact point relative to each centre; n the "
         "unit normal from B to A; dp the impulse Δp (a number). Return (p_a, L_a, p_b, L_b) after it.",
    inputs=(("p_a", "ndarray (3,)", "A's momentum before the impulse, world frame, kg m/s"),
            ("L_a", "ndarray (3,)", "A's angular momentum about its centre of mass, before, kg m²/s"),
            ("p_b", "ndarray (3,)", "B's momentum before, kg m/s"),
            ("L_b", "ndarray (3,)", "B's angular momentum before, kg m²/s"),
            ("r_a", "ndarray (3,)", "the contact point relative to A's centre of mass, m"),
            ("r_b", "ndarray (3,)", "the contact point relative to B's centre of mass, m"),
            ("n", "ndarray (3,)", "the unit contact normal, from B to A, no unit"),
            ("dp", "float", "the impulse's size Δp ≥ 0 (A receives it along +n), N s")),
    returns=(("p_a, L_a, p_b, L_b", "tuple of four ndarray (3,)", "the momenta after the impulse, kg m/s and "
              "kg m²/s"),),
    read=_read_momenta,
    properties=(
        Property("along-the-normal", "A gets +Δp n at r_a, B gets −Δp n at r_b", check=_impulse_along_n,
                 inputs=_impulses, examples=(DROP,),
                 hint="p_a ← p_a + Δp n, L_a ← L_a + r_a × (Δp n); B the same with −Δp n and r_b"),
        Property("conserves", "the total momentum and angular momentum do not change", check=_impulse_conserves,
                 inputs=_impulses, examples=(DROP,),
                 hint="what A receives, B gives: equal and opposite impulses at the same point"),
    ),
    mistakes=(
        Mistake("same-sign", lambda pa, La, pb, Lb, ra, rb, n, dp: (pa + dp * n, La + np.cross(ra, dp * n),
                                                                     pb + dp * n, Lb + np.cross(rb, dp * n)),
                "B receives the opposite impulse −Δp n (Newton's third law): both bodies pushed the same way "
                "create momentum"),
        Mistake("no-lever", lambda pa, La, pb, Lb, ra, rb, n, dp: (pa + dp * n, La + dp * n, pb - dp * n, Lb - dp * n),
                "the angular momentum changes by the impulse's moment r × (Δp n), not by Δp n itself"),
        Mistake("n-cross-r", lambda pa, La, pb, Lb, ra, rb, n, dp: (pa + dp * n, La + np.cross(dp * n, ra),
                                                                     pb - dp * n, Lb - np.cross(dp * n, rb)),
                "the moment of an impulse at r is r × (Δp n); (Δp n) × r is its opposite"),
    ),
)

# The collision steps in the slides' order, with those of ``impact`` (step 1, the kind of contact of step 4,
# and the friction beside step 5's Δp) among them.
EXERCISES = (TIME_OF_IMPACT, FACE_NORMAL, EDGE_EDGE_NORMAL, RELATIVE_VELOCITY, CLASSIFY, EFFECTIVE_INVERSE_MASS,
             IMPULSE_MAGNITUDE, FRICTION_IMPULSE, APPLY_IMPULSE)
