"""Persistent contact at the acceleration level: contact forces as a function of the state (beyond the slide).

The slides treat resting contact in one sentence; the velocity-level stage (``world._resting_forces``) holds a
resting body with impulses λ/h kept constant over the step, which follows a pivot, an edge or a rolling curve
only to first order. Here, with ``[contact] persistent = "acceleration"``, the contacts and their modes are
fixed between events and the forces follow from the state (Baraff 1994; Pfeiffer and Glocker 1996): in every
stage of the integrator, for the state s of that stage,

    u̇ = u̇_free(s) + M⁻¹ Gᵀ λ,      u̇_free = (f/m, J⁻¹(τ − ω × L))         (the smooth forces alone)
    held normal:      g̈  = G_n u̇ + κ_n(s) = 0                            (the gap's second derivative)
    sticking:         d/dt v_t = G_t u̇ + κ_t(s) = 0                      (the slip stays zero)

one linear solve A λ = −(G u̇_free + κ) with A = G M⁻¹ Gᵀ per evaluation (``solve``: least squares of minimum
norm; four corners of a face hold a box with forces that are not unique, but its motion is). G is the gap's
velocity row, ġ = G u, at the two material points that make the gap, so the forces Gᵀλ do no work on any
motion the contacts allow: the constrained motion conserves energy exactly, and an integrator of order p
conserves it to O(hᵖ). The modes are chosen at each sub-step's start (``choose``: the acceleration-level
complementarity problem, by an active set); a mode that stops holding within the sub-step — a lift-off, a
slip, a foot reaching the end of its face or edge, an open contact coming down — is an event, found by
Brent's method along the motion (``first_change``), and the step is cut there.

The curvature terms κ are what a velocity-level step leaves out. For each pair of features the gap g has a
closed form in the two poses (n from body two to body one, "one" the body the normal points to):

    point–face   (a vertex or a sphere's centre P over a face or a plane, normal ν = R₂ν̄):
                 g = ν·(P − y) − r,   κ = 2 ν̇·ẇ − (g + r)|ν̇|²,            ν̇ = ω₂ × ν, w = P − y
    point–point  (sphere–sphere, sphere–vertex):  g = |w| − r₁ − r₂, w = P₁ − P₂,
                 κ = (|ẇ|² − (n·ẇ)²)/|w|
    point–edge   (a sphere's centre over an edge, direction e, nearest point y):  w = P − y ⊥ e, g = |w| − r,
                 κ = (|u̇|² − (n·u̇)²)/|w| − 2 (ẇ·e + w·ė)(n·ė),   u̇ = ẇ − (ẇ·e + w·ė) e
    edge–edge    (n = ±(e₁ × e₂)/|e₁ × e₂|, nearest points y₁, y₂):  g = n·(y₁ − y₂),
                 κ = 2 ṅ·ẇ − g|ṅ|²,  w = y₁ − y₂

with ẇ the difference of the material velocities of the two points (each point fixed in its body at that
instant), so that g̈ = n·(a₁ − a₂) + κ with a = v̇ + ω̇ × r + ω × (ω × r) the material accelerations. The
slip v_t = t·(v₁(p) − v₂(p)) at the contact point p moves with p: d/dt v_rel = a₁(p) − a₂(p) + ω₁ × (ṗ − v₁(p))
− ω₂ × (ṗ − v₂(p)), with ṗ of each kind (a vertex: its own velocity; a sphere: ċ − r ṅ; two edges: the
nearest points sliding along them). ``tests/test_acceleration_kinematics.py`` checks every κ and ṗ against
derivatives of the same gap, written from its definition, taken by mpmath at 40 digits along a prescribed motion.

Sliding (switch ``slide``): a contact that slips holds its normal row only, and its normal force f_n acts along
n − μ ŝ at the contact point, ŝ = v_t/|v_t| at the stage's state, so kinetic friction −μ f_n ŝ follows the slip
within the step. The forces' columns are then not the rows (A = G M⁻¹ Fᵀ, not symmetric), and where the
sliding contacts' B = G M⁻¹ Fᵀ is no P-matrix (``painleve_margin`` ≤ 0: a contact's own friction turns the
normal acceleration of its force negative, Painlevé's rod) the forces may not exist or not be unique:
``choose`` says so (``Painleve``, an event "painlevé") and the velocity level, whose impulses always have a
solution, takes the sub-step.

What it does not do (yet): a slow slide is left to the velocity level. Kinetic friction along ŝ is stiff near
zero slip: a sideways slip v_y is damped at the rate μ f_n w_t/|v_t| (w_t: the contact's inverse effective
mass along the slip; μ|g|/|v_t| for a block on the ground), which an explicit stage cannot follow once h times
it is above ~1 (on ``box-tipping``, following ŝ in the stages from the slip's start kicked the box 3e-5 m/s off
its mirror plane). So a slide is held here only while |v_t| ≥ SLIDE_STIFFNESS h μ f_n w_t (``slide_floors``); a
contact that starts to slip from rest, or slows below that (an event, "slow"), makes the pair's sub-steps the
velocity level's (implicit in the slip) for the rest of the step, and the slip itself is an event, located
here to round-off. Two parallel edges (a line of contact, not a point) are left to it too, as is the exact
closed form, whose stages evaluate no forces.
"""

from __future__ import annotations

import functools
import itertools
import weakref
from dataclasses import dataclass, field

import numpy as np

from ..algebra import cross, exp_so3, mat_T_vec, mat_vec
from ..dynamics import System
from .contact_space import island_of, tangent_basis

__all__ = ["Held", "held_contact", "Geometry", "geometry", "Geometries", "geometries", "slips", "Solution", "solve", "AccelerationContact", "choose",
           "indicators", "first_change", "NORMAL", "STICK", "SLIDE", "OFF", "LIFT_OFF", "SLIP", "FEATURE", "CLOSE",
           "SLOW", "PAINLEVE", "SLIDE_STIFFNESS", "TOL_PAINLEVE", "MINORS_UP_TO", "Painleve", "painleve_margin",
           "slide_floors",
           "FORCE_EVENTS", "round_off_scales", "TOL_RANK", "TOL_FORCE", "TOL_CONE", "TOL_PARALLEL",
           "MAX_MODE_ROUNDS", "project", "PROJECT_ROUNDS", "TOL_GAP_ROUNDOFF"]

NORMAL, STICK, SLIDE, OFF = "normal", "stick", "slide", "off"  # the modes: normal only (frictionless), sticking,
# sliding (the normal row held, friction −μ f_n ŝ along the slip), open

# Singular values of A below TOL_RANK of its largest are zero: the forces that move nothing (four corners
# pressing a box against itself) are left at zero, the minimum-norm share. (Where corners slide the share of
# the normal forces moves the friction's resultant: a spinning face on four corners; the minimum-norm share
# picks one motion of several, as the velocity level's least-norm share does.) A's nonzero singular values on
# the scenes here span a factor of ~40 (a tall box's pivot); its round-off null space is ~1e-16 of them.
TOL_RANK = 1e-10
# A normal force above −TOL_FORCE × Σ|f_ext| (the weights) is not pulling; an open contact whose gap
# accelerates above −TOL_FORCE × max |f_ext|/m (|g|) is not closing (``choose``).
TOL_FORCE = 1e-9
# A sticking force inside the cone to this fraction: |f_t| ≤ μ f_n (1 + TOL_CONE).
TOL_CONE = 1e-9
# Two edges closer to parallel than this (sine of their angle) touch along a line, not at a point.
TOL_PARALLEL = 1e-6
# A slide is held at the acceleration level while h μ f_n w_t/|v_t| ≤ 1/SLIDE_STIFFNESS: kinetic friction along
# ŝ = v_t/|v_t| damps a sideways slip at the rate μ f_n w_t/|v_t| (w_t the inverse effective mass of the contact
# along the slip, m/s² per N), which an explicit stage follows only while h times it is small (rk4 is stable to
# 2.8 on that axis, and accurate well inside it). Slower, the velocity level (implicit in the slip) takes the
# slide (``slide_floors``).
SLIDE_STIFFNESS = 10.0
# Sliding contacts are Painlevé's case at ``painleve_margin`` ≤ TOL_PAINLEVE (relative: 1 without friction; the
# round-off of its determinants and eigenvalues is ~1e-15). Its principal minors are all taken up to MINORS_UP_TO
# sliding contacts, beyond that those of one and two.
TOL_PAINLEVE = 1e-9
MINORS_UP_TO = 8
# The active set on the normal forces: rounds (plus 4 per contact) before it gives up (then the velocity
# level takes the sub-step); it gives up at once when an active set comes round again.
MAX_MODE_ROUNDS = 16


@dataclass(frozen=True, eq=False)
class Held:
    """One contact held between events, by its features, in the body frames of its two bodies.

    kind    : "point-face" | "point-point" | "point-edge" | "edge-edge"
    one, two: body indices; the normal points from two to one
    point   : (3,) body-frame point of one (a vertex, or a sphere's centre); or (2, 3) its edge (edge–edge)
    radius  : r of one (a sphere), 0 for a vertex or an edge
    other   : body-frame feature of two: (4,) face normal and offset (point–face: ν̄·y = offset on the face),
              (3,) point (point–point), (2, 3) edge ends (point–edge, edge–edge)
    radius2 : r of two (point–point with a sphere), else 0
    sign    : edge–edge: n = sign · (e₁ × e₂)/|e₁ × e₂|
    row     : (5,) the contact's ``ContactSet.rows`` row (a, b, kind, features): what identifies it over time
    sides   : point–face on a polytope's face: (S, 4) its side planes m̄, offset in two's frame (m̄·ȳ ≤ offset
              inside the face); None for a plane (no sides)
    """

    kind: str
    one: int
    two: int
    point: np.ndarray
    radius: float
    other: np.ndarray
    radius2: float = 0.0
    sign: float = 1.0
    row: tuple = ()
    sides: np.ndarray | None = None


def _feature(shape, number):
    """("vertex" | "edge" | "face", index) of a polytope's feature number (``narrow_phase.feature_number``)."""
    V, E = len(shape.vertices), len(shape.edges)
    if number < V:
        return "vertex", number
    if number < V + E:
        return "edge", number - V
    return "face", number - V - E


def _face_sides(world, body, number):
    """The side planes (S, 4) of a polytope's face (``narrow_phase`` topology), body frame; None for a plane."""
    shape = world.shapes[body]
    if shape.kind == "plane":
        return None
    from .narrow_phase import _topology

    top = _topology(shape)
    k = _feature(shape, int(number))[1]
    span = slice(top.side_start[k], top.side_start[k + 1])
    return np.concatenate([top.side_normal[span], top.side_offset[span, None]], axis=1)


def _side(world, state, body, number):
    """A body's feature as (what, body-frame data): ("sphere", centre 0), ("face", (ν̄, offset)),
    ("vertex", point), ("edge", (2, 3) ends); a plane is a face through its position with its normal."""
    shape = world.shapes[body]
    if shape.kind == "sphere":
        return "sphere", np.zeros(3)
    if shape.kind == "plane":  # its normal is given in the world: in its body frame, Rᵀ n
        return "face", np.concatenate([state.R[body].T @ np.asarray(shape.normal, dtype=float), [0.0]])
    what, k = _feature(shape, int(number))
    if what == "vertex":
        return what, np.asarray(shape.vertices[k], dtype=float)
    if what == "edge":
        return what, np.asarray(shape.vertices[shape.edges[k]], dtype=float)
    return what, np.concatenate([shape.face_normals[k], [shape.face_offsets[k]]])


# ContactWorld -> {row: Held}: the Held of given features is a constant of the world (body-frame features; a plane's
# normal in its frame, Rᵀ n, is constant as a plane is always static), but for two edges (whether they are
# parallel, and the sign of their normal, are the state's)
_HELD = weakref.WeakKeyDictionary()


def held_contact(world, contact, state):
    """The Held form of a ContactPoint of the narrow phase (its features), or None where the gap of its
    features has no form here (a clipped edge crossing a face's side; a contact made by hand). Kept per world
    and contact, so that a contact held step after step is one Held (and what is cached of it, once)."""
    row = (int(contact.a), int(contact.b), *(int(v) for v in contact.feature))
    kept = _HELD.setdefault(world, {})
    if row in kept:
        return kept[row]
    held = _held_contact(world, contact, state)
    if held is not None and held.kind != "edge-edge":
        kept[row] = held
    return held


def _held_contact(world, contact, state):
    code, fa, fb = contact.feature
    if code < 0:
        return None
    a, b = contact.a, contact.b
    (wa, da), (wb, db) = _side(world, state, a, fa), _side(world, state, b, fb)
    radius = {i: (world.shapes[i].radius if world.shapes[i].kind == "sphere" else 0.0) for i in (a, b)}
    row = tuple(int(v) for v in (a, b, code, fa, fb))
    pointlike = ("sphere", "vertex")
    if wa in pointlike and wb == "face":
        return Held("point-face", a, b, da, radius[a], db, row=row, sides=_face_sides(world, b, fb))
    if wb in pointlike and wa == "face":
        return Held("point-face", b, a, db, radius[b], da, row=row, sides=_face_sides(world, a, fa))
    if wa in pointlike and wb in pointlike and "sphere" in (wa, wb):
        return Held("point-point", a, b, da, radius[a], db, radius[b], row=row)
    if wa == "sphere" and wb == "edge":
        return Held("point-edge", a, b, da, radius[a], db, row=row)
    if wb == "sphere" and wa == "edge":
        return Held("point-edge", b, a, db, radius[b], da, row=row)
    if wa == "edge" and wb == "edge":  # two edges crossing (kind edge-edge, or a clipped point of face contact)
        ea, eb = state.R[a] @ (da[1] - da[0]), state.R[b] @ (db[1] - db[0])
        if np.linalg.norm(cross(ea, eb)) <= TOL_PARALLEL * np.linalg.norm(ea) * np.linalg.norm(eb):
            return None  # parallel: a line of contact, not a point (the velocity level holds it)
        held = Held("edge-edge", a, b, da, 0.0, db, row=row)
        n = geometry(held, state.x, state.R, np.zeros((len(state.x), 3)), np.zeros((len(state.x), 3))).n
        sign = 1.0 if n @ np.asarray(contact.normal) >= 0.0 else -1.0
        return Held("edge-edge", a, b, da, 0.0, db, sign=sign, row=row)
    return None


@dataclass(frozen=True)
class Geometry:
    """A held contact at one state: normal n (two → one), gap g, the material points y1, y2 whose normal
    velocities make ġ, the curvature κ of g̈ beyond the material accelerations, the contact point p and ṗ;
    and ``extent`` (m), how far the nearest points lie inside their features (the foot inside the face's
    polygon, on the edge segments): the gap's form holds while it is ≥ 0 (+inf: a plane, a point)."""

    n: np.ndarray
    g: float
    y1: np.ndarray
    y2: np.ndarray
    kappa: float
    p: np.ndarray
    pdot: np.ndarray
    extent: float = np.inf


def _unit(v):
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class Geometries:
    """The Geometry of K held contacts at one state, as arrays over them: n, y1, y2, p, pdot (K, 3); g, kappa,
    extent (K,)."""

    n: np.ndarray
    g: np.ndarray
    y1: np.ndarray
    y2: np.ndarray
    kappa: np.ndarray
    p: np.ndarray
    pdot: np.ndarray
    extent: np.ndarray

    def __getitem__(self, k):
        return Geometry(self.n[k], float(self.g[k]), self.y1[k], self.y2[k], float(self.kappa[k]), self.p[k],
                        self.pdot[k], float(self.extent[k]))


def _dot(a, b):
    return np.einsum("ki,ki->k", a, b)


def _frozen(a):
    a.setflags(write=False)
    return a


@functools.lru_cache(maxsize=64)
def _bodies(held):
    """The bodies one, two (K,) of a tuple of held contacts: kept, as a sub-step solves them at many states."""
    return (_frozen(np.array([c.one for c in held], dtype=int)), _frozen(np.array([c.two for c in held], dtype=int)))


@functools.lru_cache(maxsize=64)
def _face_features(held):
    """The body-frame features of point–face contacts: points (K, 3), faces ν̄, offset (K, 4), radii (K, 1)."""
    return (_frozen(np.array([c.point for c in held], dtype=float).reshape(-1, 3)),
            _frozen(np.array([c.other for c in held], dtype=float).reshape(-1, 4)),
            _frozen(np.array([c.radius for c in held], dtype=float).reshape(-1, 1)))


@functools.lru_cache(maxsize=64)
def _side_planes(held):
    """The side planes of point–face contacts' faces, (K, S, 4) (``Held.sides``, padded with planes that bound
    nothing: m̄ = 0, offset ∞; a plane's contact has only those), or None when no face has sides."""
    if all(c.sides is None for c in held):
        return None
    S = max(len(c.sides) for c in held if c.sides is not None)
    sides = np.zeros((len(held), S, 4))
    sides[:, :, 3] = np.inf
    for k, c in enumerate(held):
        if c.sides is not None:
            sides[k, :len(c.sides)] = c.sides
    return _frozen(sides)


def _point_faces(held, x, R, v, w):
    """``Geometries`` of point–face contacts (a vertex or a sphere's centre P over a face or a plane), all K at
    once: the contacts of a box on the ground, of a pile on its floor, are this kind."""
    held = tuple(held)
    i, j = _bodies(held)
    point, face, radius = _face_features(held)
    P = x[i] + mat_vec(R[i], point)
    nu = mat_vec(R[j], face[:, :3])  # the face's outward normal, world
    height = _dot(nu, P - x[j]) - face[:, 3]  # ν·(P − y) for y on the face
    y2 = P - height[:, None] * nu  # the face point under P
    nudot = cross(w[j], nu)
    v_P = v[i] + cross(w[i], P - x[i])  # the material velocities at P (of one) and y2 (of two)
    wdot = v_P - (v[j] + cross(w[j], y2 - x[j]))
    kappa = 2.0 * _dot(nudot, wdot) - height * _dot(nudot, nudot)
    sides = _side_planes(held)
    if sides is None:  # all on planes: no sides
        extent = np.full(len(held), np.inf)
    else:  # the foot inside the face's polygon: offset − m̄·ȳ₂ ≥ 0 for every side
        foot = mat_T_vec(R[j], y2 - x[j])
        extent = np.min(sides[:, :, 3] - (sides[:, :, :3] @ foot[:, :, None])[:, :, 0], axis=1)
    return Geometries(nu, height - radius[:, 0], P, y2, kappa, P - radius * nu, v_P - radius * nudot, extent)


def geometries(held, x, R, v, w):
    """``Geometries`` of the held contacts at the poses x (N, 3), R (N, 3, 3) and velocities v, ω (N, 3): the
    point–face ones at once (``_point_faces``), the others one by one (``geometry``)."""
    if all(c.kind == "point-face" for c in held):
        return _point_faces(held, x, R, v, w)
    parts = [None if c.kind == "point-face" else geometry(c, x, R, v, w) for c in held]
    faces = [k for k, gk in enumerate(parts) if gk is None]
    if faces:
        batch = _point_faces([held[k] for k in faces], x, R, v, w)
        for q, k in enumerate(faces):
            parts[k] = batch[q]
    vectors = ("n", "y1", "y2", "p", "pdot")
    return Geometries(**{f: np.array([getattr(gk, f) for gk in parts], dtype=float).reshape(
        (len(held), 3) if f in vectors else (len(held),)) for f in ("n", "g", "y1", "y2", "kappa", "p", "pdot", "extent")})


def geometry(held, x, R, v, w):
    """The Geometry of ``held`` at the poses x (N, 3), R (N, 3, 3) and velocities v, ω (N, 3) (world)."""
    i, j = held.one, held.two

    def at(k, y):  # the material velocity of body k at the world point y: v + ω × (y − x)
        return v[k] + cross(w[k], y - x[k])

    if held.kind == "point-face":
        return _point_faces((held,), x, R, v, w)[0]
    if held.kind == "point-point":
        P1, P2 = x[i] + R[i] @ held.point, x[j] + R[j] @ held.other
        d = P1 - P2
        size = np.linalg.norm(d)
        n = d / size
        wdot = at(i, P1) - at(j, P2)
        ndot = (wdot - n * (n @ wdot)) / size
        kappa = (wdot @ wdot - (n @ wdot) ** 2) / size
        p = P1 - held.radius * n
        return Geometry(n, size - held.radius - held.radius2, P1, P2, kappa, p, at(i, P1) - held.radius * ndot)
    if held.kind == "point-edge":
        P = x[i] + R[i] @ held.point
        E0, E1 = x[j] + R[j] @ held.other[0], x[j] + R[j] @ held.other[1]
        e = _unit(E1 - E0)
        along_edge = (P - E0) @ e
        y2 = E0 + along_edge * e  # the nearest point of the edge's line
        d = P - y2
        size = np.linalg.norm(d)
        n = d / size
        edot = cross(w[j], e)
        wdot = at(i, P) - at(j, y2)
        along = wdot @ e + d @ edot  # d/dt (w·e)
        udot = wdot - along * e
        kappa = (udot @ udot - (n @ udot) ** 2) / size - 2.0 * along * (n @ edot)
        ndot = (udot - n * (n @ udot)) / size
        p = P - held.radius * n
        extent = min(along_edge, np.linalg.norm(E1 - E0) - along_edge)  # the foot on the segment
        return Geometry(n, size - held.radius, P, y2, kappa, p, at(i, P) - held.radius * ndot, extent)
    # edge–edge
    A0, A1 = x[i] + R[i] @ held.point[0], x[i] + R[i] @ held.point[1]
    B0, B1 = x[j] + R[j] @ held.other[0], x[j] + R[j] @ held.other[1]
    ea, eb = _unit(A1 - A0), _unit(B1 - B0)
    c = cross(ea, eb)
    size = np.linalg.norm(c)
    n = held.sign * c / size
    # the nearest points of the two lines: (y1 − y2)·ea = (y1 − y2)·eb = 0
    M = np.array([[ea @ ea, -(eb @ ea)], [ea @ eb, -(eb @ eb)]])
    s, t = np.linalg.solve(M, [-(A0 - B0) @ ea, -(A0 - B0) @ eb])
    y1, y2 = A0 + s * ea, B0 + t * eb
    gap = n @ (y1 - y2)
    ea_dot, eb_dot = cross(w[i], ea), cross(w[j], eb)
    cdot = cross(ea_dot, eb) + cross(ea, eb_dot)
    ndot = held.sign * (cdot - (c / size) * ((c / size) @ cdot)) / size
    wdot = at(i, y1) - at(j, y2)
    kappa = 2.0 * ndot @ wdot - gap * (ndot @ ndot)
    # how the nearest points slide along their edges: d/dt of the two conditions, y1, y2 material at this instant
    d = y1 - y2
    sdot, tdot = np.linalg.solve(M, [-(wdot @ ea + d @ ea_dot), -(wdot @ eb + d @ eb_dot)])
    pdot = 0.5 * (at(i, y1) + sdot * ea + at(j, y2) + tdot * eb)
    extent = min(s, np.linalg.norm(A1 - A0) - s, t, np.linalg.norm(B1 - B0) - t)  # both on their segments
    return Geometry(n, gap, y1, y2, kappa, 0.5 * (y1 + y2), pdot, extent)


def _centripetal(w, r):
    return cross(w, cross(w, r))


@dataclass(frozen=True)
class Solution:
    """The contact forces at one state: per held contact its normal force f_n (N), its friction force
    (3,) (N, world; 0 unless sticking or sliding), the normal acceleration g̈ that results (m/s²: 0 where held,
    ≥ 0 where open), and the slip velocity (3,) at the point; and the wrench on the bodies, f and τ (N, 3)."""

    normal: np.ndarray
    friction: np.ndarray
    gap_acceleration: np.ndarray
    slip: np.ndarray
    gap: np.ndarray
    f: np.ndarray
    tau: np.ndarray
    gap_rate: np.ndarray = None  # ġ, m/s
    extent: np.ndarray = None  # Geometry.extent of each, m
    residual: float = 0.0  # max |g̈| over the held normals and |d/dt v_t| over the sticking ones, m/s²
    mobility: np.ndarray = None  # w_t of each sliding contact along its slip (0 for the others), m/s² per N
    # (A, B): G M⁻¹ Gᵀ and G M⁻¹ Fᵀ over the normal rows of the sliding contacts, in their order (``painleve_margin``);
    # None if none slides
    blocks: tuple = None


@functools.lru_cache(maxsize=64)
def _open_and_sticking(modes):
    """(K,) bool masks of a tuple of modes: which contacts are open, which stick."""
    modes = np.asarray(modes, dtype=object)
    return _frozen(modes == OFF), _frozen(modes == STICK)


@functools.lru_cache(maxsize=64)
def _sliding(modes):
    """(K,) bool mask of a tuple of modes: which contacts slide."""
    return _frozen(np.asarray(modes, dtype=object) == SLIDE)


@functools.lru_cache(maxsize=64)
def _mode_index(modes):
    """The contacts not open, and the sticking ones, of a tuple of modes: (on, stick) index arrays (of
    ``_open_and_sticking``'s masks)."""
    off, stick = _open_and_sticking(modes)
    return _frozen(np.flatnonzero(~off)), _frozen(np.flatnonzero(stick))


def _mode_rows(modes, n, r1, r2, q1, q2):
    """The rows of the held contacts in their modes, from the per-contact arrays (K, 3): a normal row along n at
    the material points (levers r1, r2) for each contact not open, and two tangent rows along t1, t2
    (``tangent_basis`` of n) at the contact point (levers q1, q2) for each sticking one. -> (on, stick, rows_k:
    each row's contact, d, lever1, lever2, t1, t2 of the sticking ones)."""
    on, stick = _mode_index(tuple(modes))
    t1, t2 = tangent_basis(n[stick]) if len(stick) else (np.zeros((0, 3)), np.zeros((0, 3)))
    rows_k = np.concatenate([on, stick, stick])
    d = np.concatenate([n[on], t1, t2]).reshape(-1, 3)
    lever1 = np.concatenate([r1[on], q1[stick], q1[stick]]).reshape(-1, 3)
    lever2 = np.concatenate([r2[on], q2[stick], q2[stick]]).reshape(-1, 3)
    return on, stick, rows_k, d, lever1, lever2, t1, t2


class Rows:
    """The rows of the held contacts, row r along d_r at the levers lever1_r on body one_r and lever2_r on two_r:

        G_r u = g1_r · u_one + g2_r · u_two,    g1 = [d, lever1 × d],  g2 = −[d, lever2 × d]    (u = (v, ω))

    kept by row (G has two blocks of 6 per row, whatever the number of bodies), with A = G M⁻¹ Gᵀ solved by
    islands: rows that share no moving body do not couple (A is block diagonal over the islands, the sets of
    moving bodies linked by rows), so each island's λ is the least squares of minimum norm of its own block,
    its own singular values cut at TOL_RANK of its own largest. Islands of the same number of rows are solved
    together (a row of frictionless boxes on the ground: one stacked solve of 4 × 4 blocks).

    The cut per island is a change from one solve over all rows, whose cut was relative to the largest singular
    value of all of A: there, an island whose A is below TOL_RANK of another's (a 1e-10 lighter or softer
    scale) had its forces set to 0; here it is solved at its own scale, so a result does not depend on which
    other bodies are in the scene."""

    def __init__(self, model, J_inv, one, two, d, lever1, lever2, friction=None):
        self.one, self.two = one, two
        self.g1 = np.concatenate([d, cross(lever1, d)], axis=1)
        self.g2 = -np.concatenate([d, cross(lever2, d)], axis=1)
        # the wrench each row's λ applies, per side: Gᵀ's rows, or with ``friction`` (rows, e1, e2) those rows'
        # own plus e1, e2 (a sliding contact's normal row: its force is n − μ ŝ); A = G M⁻¹ Fᵀ is then not symmetric
        self.f1, self.f2 = self.g1, self.g2
        if friction is not None:
            at, e1, e2 = friction
            self.f1, self.f2 = self.g1.copy(), self.g2.copy()
            self.f1[at] += e1
            self.f2[at] += e2
        self.h1 = _inverse_mass_times(model.inv_m[one], J_inv[one], self.f1)  # M⁻¹ f per row and side
        self.h2 = _inverse_mass_times(model.inv_m[two], J_inv[two], self.f2)
        self._moving_mask = model.inv_m > 0.0
        self.islands = _islands(self._moving_mask.tobytes(), _index_bytes(one), _index_bytes(two))

    @functools.cached_property
    def moving(self):
        """The moving bodies the rows touch (indices)."""
        touched = np.zeros(len(self._moving_mask), dtype=bool)
        touched[self.one] = touched[self.two] = True
        return np.flatnonzero(touched & self._moving_mask)

    def rates(self, u):
        """G u, (R,), for per-body 6-vectors u (N, 6)."""
        return _dot(self.g1, u[self.one]) + _dot(self.g2, u[self.two])

    def wrench(self, lam, n_bodies):
        """Gᵀ λ (Fᵀ λ with ``friction``) per body, (N, 6): the force and torque (or impulse) of the rows; a static body
        takes the reaction into its momentum (it does not move)."""
        out = np.zeros((n_bodies, 6))
        np.add.at(out, self.one, lam[:, None] * self.f1)
        np.add.at(out, self.two, lam[:, None] * self.f2)
        return out

    def solve(self, b):
        """λ = A⁺ b (R,), island by island (rows on static bodies only: 0)."""
        lam = np.zeros(len(b))
        for rows in self.islands:  # (I, R_i): the rows of I islands of R_i rows each
            A = self._block(rows)
            lam[rows] = np.einsum("kij,kj->ki", np.linalg.pinv(A, rcond=TOL_RANK), b[rows])
        return lam

    def _block(self, rows, h1=None, h2=None):
        """A = G M⁻¹ Fᵀ of each island of ``rows`` (I, R_i): A_rs = Σ over the moving bodies rows r and s
        share of g_r · M⁻¹ f_s (the static sides carry h = 0; F = G but for sliding rows). The two sides of every row at once: the products
        of the 2 R_i sides, kept where two sides are on one body, then summed side with side."""
        R = rows.shape[1]
        body = np.concatenate([self.one[rows], self.two[rows]], axis=1)  # (I, 2 R_i): one's sides, then two's
        g = np.concatenate([self.g1[rows], self.g2[rows]], axis=1)
        h1, h2 = (self.h1, self.h2) if h1 is None else (h1, h2)  # M⁻¹ f per row and side (given: other forces)
        h = np.concatenate([h1[rows], h2[rows]], axis=1)
        sides = np.where(body[:, :, None] == body[:, None, :], np.einsum("kri,ksi->krs", g, h), 0.0)
        return sides[:, :R, :R] + sides[:, :R, R:] + sides[:, R:, :R] + sides[:, R:, R:]


def _inverse_mass_times(inv_m, J_inv, g):
    """M⁻¹ g of each row's body, (R, 6): (1/m) g_v and J⁻¹ g_ω; 0 for a static body (1/m = 0, J0⁻¹ = 0)."""
    return np.concatenate([inv_m[:, None] * g[:, :3], np.einsum("rij,rj->ri", J_inv, g[:, 3:])], axis=1)


@functools.lru_cache(maxsize=16)
def _islands(moving, one, two):
    """The rows grouped by island: [(I, R_i) index arrays], each group the islands with R_i rows
    (``contact_space.island_of``: a set of moving bodies linked by rows; a row between two static bodies is in
    none). From the bytes of the mask of moving bodies and of the rows' bodies: kept, as every stage of a
    sub-step has the same rows."""
    moving = np.frombuffer(moving, dtype=bool)
    of_row = island_of(moving, np.frombuffer(one, dtype=np.intp), np.frombuffer(two, dtype=np.intp))
    order = np.argsort(of_row, kind="stable")
    order = order[of_row[order] >= 0]
    islands = np.split(order, np.flatnonzero(np.diff(of_row[order])) + 1) if len(order) else []
    groups = {}
    for rows in islands:
        groups.setdefault(len(rows), []).append(rows)
    return [_frozen(np.array(g)) for _, g in sorted(groups.items())]


def _index_bytes(index):
    """The bytes of an index array as ``_islands`` reads them back (np.intp)."""
    return np.ascontiguousarray(index, dtype=np.intp).tobytes()


def solve(model, state, held, modes, f_ext, tau_ext, forces_only=False, friction=0.0):
    """The contact forces of the held contacts in the given modes at ``state``, with the smooth forces
    f_ext, τ_ext (N, 3) acting: ``Solution`` (``forces_only``: its wrench (f, τ) alone, for an integrator's
    stage). ``friction``: μ, which a sliding contact's force reads.

    Per held contact (arrays over the K contacts, i = one, j = two): the normal row G_n = [n, r₁ × n] on i and
    −[n, r₂ × n] on j at the material points y₁, y₂ (r = y − x), with the bias n·(ω_i × (ω_i × r₁) − ω_j × (ω_j ×
    r₂)) + κ; a sticking one adds the rows of t₁, t₂ at the contact point p (r = p − x), with the bias
    t·(ω_i × (ω_i × q₁) − ω_j × (ω_j × q₂) + ω_i × (ṗ − v_i(p)) − ω_j × (ṗ − v_j(p))). Then A = G M⁻¹ Gᵀ, and λ
    the least squares of minimum norm of A λ = −(G u̇_free + bias); the forces are Gᵀ λ.

    A sliding contact holds its normal row only, and its λ pushes along n and pulls back along the slip, at the
    contact point: its force is f_n (n − μ ŝ), ŝ = v_t/|v_t| the slip of one over two at p, at this state. Its
    column of the forces is then not its row: F = G but for the sliding rows, A = G M⁻¹ Fᵀ (not symmetric), and
    the forces are Fᵀ λ. What a sliding force does to its own normal acceleration, G M⁻¹ Fᵀ, μ can turn
    negative: Painlevé's case (``painleve_margin``)."""
    n_bodies = model.n
    K = len(held)
    v = state.v(model)
    w = state.omega(model)
    J_inv = state.J_inv(model)
    a_free = np.concatenate([model.inv_m[:, None] * f_ext,
                             np.einsum("nij,nj->ni", J_inv, tau_ext - cross(w, state.L))], axis=1)
    geo = geometries(held, state.x, state.R, v, w)
    one, two = _bodies(tuple(held))
    n, p = geo.n, geo.p
    r1, r2 = geo.y1 - state.x[one], geo.y2 - state.x[two]
    q1, q2 = p - state.x[one], p - state.x[two]
    w1, w2 = w[one], w[two]
    normal_bias = _dot(n, _centripetal(w1, r1) - _centripetal(w2, r2)) + geo.kappa
    # the rows: (contact, direction, lever on one, lever on two, bias); the tangents t1, t2 of the sticking ones
    on, stick, rows_k, d, lever1, lever2, t1, t2 = _mode_rows(modes, n, r1, r2, q1, q2)
    u = np.concatenate([v, w], axis=1)
    slip = _tangential(n, _material(one, q1, u) - _material(two, q2, u))
    sliding = _sliding(tuple(modes))
    i, j = one[stick], two[stick]  # the slip's rate beyond the material rows, of the sticking contacts
    slip_bias = np.zeros((0, 3))
    if len(stick):
        turn = cross(w[i], geo.pdot[stick] - (v[i] + cross(w[i], q1[stick]))) - cross(
            w[j], geo.pdot[stick] - (v[j] + cross(w[j], q2[stick])))
        slip_bias = _centripetal(w[i], q1[stick]) - _centripetal(w[j], q2[stick]) + turn
    bias = np.concatenate([normal_bias[on], _dot(t1, slip_bias), _dot(t2, slip_bias)])
    s_hat = np.zeros((K, 3))
    slid = None
    if np.any(sliding):  # their normal rows (the first len(on) rows, in the order of ``on``) pull back along ŝ
        k = np.flatnonzero(sliding)
        at = np.searchsorted(on, k)
        s_hat[k] = slip[k] / np.linalg.norm(slip[k], axis=1)[:, None]
        s1 = np.concatenate([s_hat[k], cross(q1[k], s_hat[k])], axis=1)  # [ŝ, q × ŝ] on each side
        s2 = np.concatenate([s_hat[k], cross(q2[k], s_hat[k])], axis=1)
        slid = (at, -friction * s1, friction * s2)  # f_n (n − μ ŝ) on one, its reaction on two
    rows = Rows(model, J_inv, one[rows_k], two[rows_k], d, lever1, lever2, friction=slid)
    lam = rows.solve(-(rows.rates(a_free) + bias))
    wrench = rows.wrench(lam, n_bodies)  # Gᵀ λ: (force, torque) per body, the static ones' reactions included
    f, tau = wrench[:, :3], wrench[:, 3:]
    if forces_only:
        return f, tau
    normal = np.zeros(K)
    normal[on] = lam[:len(on)]
    fric = np.zeros((K, 3))
    m_stick = len(stick)
    fric[stick] = lam[len(on):len(on) + m_stick, None] * t1 + lam[len(on) + m_stick:, None] * t2
    fric[sliding] = -friction * normal[sliding, None] * s_hat[sliding]
    mobility = np.zeros(K)
    blocks = None
    if slid is not None:  # w_t = [ŝ, q × ŝ] · M⁻¹ [ŝ, q × ŝ] on each side; A and B over their normal rows
        mobility[k] = _dot(s1, _inverse_mass_times(model.inv_m[one[k]], J_inv[one[k]], s1)) + _dot(
            s2, _inverse_mass_times(model.inv_m[two[k]], J_inv[two[k]], s2))
        frictionless = np.zeros_like(rows.h1), np.zeros_like(rows.h2)  # M⁻¹ g of those rows
        frictionless[0][at] = _inverse_mass_times(model.inv_m[rows.one[at]], J_inv[rows.one[at]], rows.g1[at])
        frictionless[1][at] = _inverse_mass_times(model.inv_m[rows.two[at]], J_inv[rows.two[at]], rows.g2[at])
        blocks = (rows._block(at[None, :], *frictionless)[0], rows._block(at[None, :])[0])
    # what results: g̈, ġ, the slip and its rate, with the forces acting
    u_dot = np.concatenate([a_free[:, :3] + model.inv_m[:, None] * f,
                            a_free[:, 3:] + np.einsum("nij,nj->ni", J_inv, tau)], axis=1)
    accel = _dot(n, _material(one, r1, u_dot) - _material(two, r2, u_dot)) + normal_bias
    rate = _dot(n, _material(one, r1, u) - _material(two, r2, u))
    slip_rate = _tangential(n[stick], _material(i, q1[stick], u_dot) - _material(j, q2[stick], u_dot) + slip_bias)
    residual = float(max(np.max(np.abs(accel[on]), initial=0.0),
                         np.max(np.linalg.norm(slip_rate, axis=1), initial=0.0)))
    return Solution(normal, fric, accel, slip, geo.g, f, tau, rate, geo.extent, residual, mobility, blocks)


def _material(body, r, what):
    """The material velocity (what = u = (v, ω)) or acceleration (u̇, less ω × (ω × r)) of the points r − x."""
    return what[body, :3] + cross(what[body, 3:], r)


def _tangential(n, a):
    """a less its part along n, per row."""
    return a - n * _dot(n, a)[:, None]


def slips(model, state, held):
    """The slip velocities (K, 3) of the held contacts at ``state``: the relative velocity at the contact point
    p, tangent to n (``solve``'s slip, with no forces to find)."""
    u = np.concatenate([state.v(model), state.omega(model)], axis=1)
    geo = geometries(held, state.x, state.R, u[:, :3], u[:, 3:])
    one, two = _bodies(tuple(held))
    return _tangential(geo.n, _material(one, geo.p - state.x[one], u) - _material(two, geo.p - state.x[two], u))


# ``project``'s Gauss–Newton rounds on the held gaps: they stop once no gap is above round-off of the positions
# (TOL_GAP_ROUNDOFF × (1 + the largest |x| of the bodies involved), m), and after PROJECT_ROUNDS at most. A round
# leaves O(|Δq|²/ρ) of the gap: from a drift of 1e-6 m on a 0.1 m body, ~1e-11, then ~1e-21 m.
PROJECT_ROUNDS = 3
TOL_GAP_ROUNDOFF = 8 * np.finfo(float).eps


def project(model, state, held, modes):
    """Drift held on the manifold (beyond the slide): ``state`` put back onto the held contacts.

    Between events the integrator follows g̈ = 0 (and d/dt v_t = 0 where a contact sticks) to its order, so the
    gaps and their rates drift by its error, O(hᵖ) per step: under symplectic Euler at dt = 1e-2 a sphere of a
    wedged column went 1.0e-5 m into its neighbour in one step, under rk4 at 1e-3 the pivot drifts ~1e-13 m.
    After each sub-step the positions go back onto g = 0 for every contact not open, by Gauss–Newton rounds in
    the metric of the masses,

        Δq = −M⁻¹G_nᵀ (G_n M⁻¹ G_nᵀ)⁺ g,    x ← x + Δx,    R ← exp([Δθ]×) R,   L ← exp([Δθ]×) L,

    the body-frame spin Rᵀ L kept (so the kinetic energy ½ Lᵀ J⁻¹ L is: turning R under a fixed L would change
    ω = J⁻¹ L of a body spinning off a principal axis); and then the velocities onto ġ = 0 (and v_t = 0 where
    sticking), by the impulse P = −Gᵀ (G M⁻¹ Gᵀ)⁺ G u: the projection orthogonal in the kinetic metric, which
    takes ½ (G u)ᵀ (G M⁻¹ Gᵀ)⁺ (G u) of kinetic energy away (``solve``'s rows, at the moved state). So the
    projection never adds kinetic energy; the potential energy changes by the move (m g·Δx), as the drift it
    undoes had changed it. There is no velocity feedback (Baumgarte) that would push the gaps shut and add
    energy. A held contact is held at g = 0 both ways: one open by a gap within the hold band, or just starting
    to separate, is closed (the modes say it is held; a lift-off is an event of its own).

    -> (State, (largest |g| put back, m; largest |ġ| or |v_t| taken away, m/s))"""
    on = [k for k, m in enumerate(modes) if m != OFF]
    if not on:
        return state, (0.0, 0.0)
    one_on = np.array([held[k].one for k in on], dtype=int)
    two_on = np.array([held[k].two for k in on], dtype=int)
    still = np.zeros_like(state.x)
    floor = TOL_GAP_ROUNDOFF * (1.0 + float(np.max(np.abs(state.x[np.concatenate([one_on, two_on])]))))
    gap_moved = 0.0
    for _ in range(PROJECT_ROUNDS):
        geo = geometries([held[k] for k in on], state.x, state.R, still, still)
        g = geo.g
        gap_moved = max(gap_moved, float(np.max(np.abs(g))))
        if np.max(np.abs(g)) <= floor:
            break
        n, r1, r2 = geo.n, geo.y1 - state.x[one_on], geo.y2 - state.x[two_on]
        J_inv = state.J_inv(model)
        rows = Rows(model, J_inv, one_on, two_on, n, r1, r2)
        moving = rows.moving
        if not len(moving):
            break
        wrench = rows.wrench(rows.solve(-g), model.n)[moving]  # M Δq = G_nᵀ λ per moving body
        dx = model.inv_m[moving, None] * wrench[:, :3]
        dtheta = np.einsum("bij,bj->bi", J_inv[moving], wrench[:, 3:])
        x, R, L = state.x.copy(), state.R.copy(), state.L.copy()
        turn = exp_so3(dtheta)
        x[moving] += dx
        R[moving] = turn @ R[moving]
        L[moving] = np.einsum("bij,bj->bi", turn, L[moving])  # the body-frame spin Rᵀ L kept: so is ½ Lᵀ J⁻¹ L
        state = state.replace(x=x, R=R, L=L)
    # the velocities: the normal rows of the contacts not open, the tangent rows of the sticking ones (``solve``'s)
    v, w = state.v(model), state.omega(model)
    geo = geometries(held, state.x, state.R, v, w)
    every_one, every_two = _bodies(tuple(held))
    point = geo.p
    _, _, rows_k, d, lever1, lever2, _, _ = _mode_rows(
        modes, geo.n, geo.y1 - state.x[every_one], geo.y2 - state.x[every_two], point - state.x[every_one],
        point - state.x[every_two])
    one, two = every_one[rows_k], every_two[rows_k]
    rows = Rows(model, state.J_inv(model), one, two, d, lever1, lever2)
    Gu = rows.rates(np.concatenate([v, w], axis=1))  # the rows' rates: ġ, and the slips (static bodies do not move)
    if not len(rows.moving) or not np.any(Gu):
        return state, (gap_moved, 0.0)
    impulse = rows.wrench(rows.solve(-Gu), model.n)  # Gᵀ λ per body: (linear, angular); a static one's reaction
    return state.replace(p=state.p + impulse[:, :3], L=state.L + impulse[:, 3:]), (gap_moved, float(np.max(np.abs(Gu))))


MEMO = 2  # states whose Solution an AccelerationContact keeps


@dataclass(frozen=True, eq=False)
class AccelerationContact:
    """The effect of the held contacts in fixed modes: ``force_torque(model, state)`` solves for the contact
    forces at that state (``solve``), with the other effects' forces as the smooth ones.

    held : tuple of Held;  modes : tuple of mode names;  others : the system's other effects;
    friction : μ (the cone the sticking forces must stay in: ``indicators``; the sliding ones' friction);
    step : s, the step (a sliding contact is held while it slips faster than ``slide_floors`` of it);
    least : m/s, the slowest slip held in any case; directions : (K, 3) each sliding contact's slip direction at
    the sub-step's start (its margin is the slip along it: a slip that turns back is caught)."""

    held: tuple
    modes: tuple
    others: tuple
    friction: float
    step: float = 0.0
    least: float = 0.0
    directions: np.ndarray = None
    name: str = "contact forces (acceleration level)"
    couples: bool = True  # the forces of one body depend on the others': motions of part of the system are wrong
    # the Solutions at the last MEMO states solved at, by the state's identity (a State is not changed in
    # place): the sub-step's start is solved by ``choose``, by the event search's margins and by the
    # integrator's first stage; its end by the search (margins at the end, then again if a margin crossed)
    memo: dict = field(default_factory=dict, repr=False)

    @property
    def explain(self):
        return "contact forces from the state at the acceleration level (held contacts in fixed modes)"

    def solution(self, model, state):
        kept = self.memo.get(id(state))
        if kept is not None and kept[0] is state:
            return kept[1]
        sol = solve(model, state, self.held, self.modes, *System(model, self.others).force_torque(state),
                    friction=self.friction)
        if len(self.memo) >= MEMO:
            self.memo.pop(next(iter(self.memo)))
        self.memo[id(state)] = (state, sol)
        return sol

    def force_torque(self, model, state):
        kept = self.memo.get(id(state))
        if kept is not None and kept[0] is state:
            return kept[1].f, kept[1].tau
        return solve(model, state, self.held, self.modes, *System(model, self.others).force_torque(state),
                     forces_only=True, friction=self.friction)


def round_off_scales(model, f_ext):
    """(N, m/s²): TOL_FORCE of Σ|f_ext| (the weights, under gravity) and of the largest |f_ext|/m (|g|). A
    normal force above −the first is not pulling, a gap accelerating above −the second is not closing
    (``choose``); a normal force within the first of 0 carries no load (``first_change``)."""
    norms = np.linalg.norm(f_ext, axis=1)
    return TOL_FORCE * float(np.sum(norms)), TOL_FORCE * float(np.max(norms * model.inv_m, initial=0.0))


@dataclass(frozen=True)
class Painleve:
    """``choose``'s answer where sliding contacts would have to hold but their own friction turns the normal
    acceleration their normal forces make negative (``painleve_margin`` ≤ TOL_PAINLEVE; k the first of them):
    no nonnegative forces may hold them, or several may (Painlevé's paradox). The velocity level takes the
    sub-step: its impulses always have a solution, and meet the case with a tangential impact (the slide
    stops at once)."""

    k: int
    margin: float


def painleve_margin(model, state, held, sliding, friction):
    """How far the sliding contacts (indices ``sliding``) are from Painlevé's case, over their normal rows G with
    forces F = G − μ [ŝ, q × ŝ] (A = G M⁻¹ Gᵀ, normal accelerations per unit normal forces without friction;
    B = G M⁻¹ Fᵀ with it): the least of det B_SS / det A_SS over the sets S of sliding contacts whose A_SS is
    not singular (all of them up to MINORS_UP_TO contacts, else those of one and two). Their normal forces have
    one solution for every smooth force exactly when B is a P-matrix (every principal minor positive), so at or
    below 0 the forces that would hold them may not exist, or not be unique. For one contact it is
    g_n·M⁻¹f_n / g_n·M⁻¹g_n (Painlevé's rod on its end). Where the rows depend on each other (a face on four
    corners: A singular) the least real part of the eigenvalues of B x = λ A x on A's range is taken too (there
    the forces are not unique anyway, the motion is). It does not count the other held rows (a sticking contact
    of the same bodies: B's Schur complement), and it is checked where ``choose`` picks the modes, not inside
    a sub-step."""
    sub = tuple(held[i] for i in np.asarray(sliding, dtype=int))
    zero = np.zeros((model.n, 3))
    sol = solve(model, state, sub, (SLIDE,) * len(sub), zero, zero, friction=friction)
    return _margin_of(*sol.blocks)


@functools.lru_cache(maxsize=64)
def _subsets(K, size):
    """The sets of ``size`` of K indices, (C(K, size), size)."""
    return _frozen(np.array(list(itertools.combinations(range(K), size)), dtype=np.intp).reshape(-1, size))


def _margin_of(A, B):
    """``painleve_margin`` of the blocks A = G M⁻¹ Gᵀ and B = G M⁻¹ Fᵀ of the sliding normal rows."""
    K = len(A)
    margins = []
    diag = np.diag(A)
    for size in (range(1, K + 1) if K <= MINORS_UP_TO else (1, 2)):  # the principal minors, each over its
        sets = _subsets(K, size)  # frictionless one (where that one is not singular)
        rows, cols = sets[:, :, None], sets[:, None, :]  # (sets, size, size) submatrices
        det_A = np.linalg.det(A[rows, cols])
        fine = det_A > TOL_RANK * np.prod(diag[sets], axis=1)
        if np.any(fine):
            margins.append(float(np.min(np.linalg.det(B[rows, cols][fine]) / det_A[fine])))
    s, U = np.linalg.eigh(A)
    keep = s > TOL_RANK * max(float(s[-1]), 0.0)
    if np.any(~keep) and np.any(keep):  # dependent rows (a face on four corners): the eigenvalues on A's range
        T = U[:, keep] / np.sqrt(s[keep])
        margins.append(float(np.min(np.linalg.eigvals(T.T @ B @ T).real)))
    return float(min(margins)) if margins else np.inf


def slide_floors(sol, friction, h, least):
    """(K,) m/s: the slowest slip each sliding contact of ``sol`` is held at here, SLIDE_STIFFNESS h μ f_n w_t (the
    rate at which kinetic friction damps a sideways slip is μ f_n w_t/|v_t|), and not below ``least``."""
    return np.maximum(least, SLIDE_STIFFNESS * h * friction * np.maximum(sol.normal, 0.0) * sol.mobility)


def choose(model, state, held, friction, others, speed_floor, released=frozenset(), step=None):
    """The modes of the held contacts at ``state``: the acceleration-level complementarity problem
    (f_n ≥ 0, g̈ ≥ 0, f_n g̈ = 0; with friction every loaded contact sticks, its force in the cone), by an
    active set on the normal forces. ``released``: rows of contacts that have just lifted off (f_n = 0 and
    g̈ = 0 at once): open unless they would close. ``speed_floor`` (m/s): slower slips and normal speeds are
    round-off. With friction every held contact that does not slip sticks, its force in the cone; with ``step``
    (s; None: no slide is held here) one that slips slides (SLIDE: its normal held, friction −μ f_n ŝ) if it
    slips faster than ``slide_floors``, else the velocity level takes the sub-step; without, a slipping contact
    can only be open. An open contact closes if ġ < −speed_floor, or if ġ is round-off and g̈ < 0; a slipping one
    whenever g̈ < 0, however fast it moves apart (within the speeds of a held contact): a box sliding over the
    end of a slab leaves the velocity level's sub-step moving off the edge at a few mm/s (the level's first-order
    error in the turning face), and left open it would fall back onto the edge, a landing the sliding box never
    makes.
    -> (modes tuple, Solution); ``Painleve`` where the sliding contacts of the modes found, or of any round when
    none are found, may not have forces or unique ones (``painleve_margin``); or None where no consistent modes
    are found: an active set seen before (the rounds cycle), a solution whose rows are not met (drift or an
    over-constrained set: the least squares leave a residual), a slip that would close with no slide held here,
    a slide too slow for it, or a sticking force outside its cone."""
    f_ext, tau_ext = System(model, others).force_torque(state)
    K = len(held)
    scale_f, scale_a = round_off_scales(model, f_ext)
    # with friction every contact that carries load sticks, or slides if it slips; a slipping one with no slide
    # held here can only be open (see the module's "What it does not do")
    base = STICK if friction > 0.0 else NORMAL
    speed = np.linalg.norm(slips(model, state, held), axis=1)
    slipping = (friction > 0.0) & (speed > speed_floor)
    sliding = slipping if step is not None else np.zeros(K, dtype=bool)
    active = np.array([c.row not in released for c in held], dtype=bool) & (~slipping | sliding)
    seen = set()
    ever = np.zeros(K, dtype=bool)  # the contacts held sliding in any round

    def painleve(which):
        k = np.flatnonzero(which)
        margin = painleve_margin(model, state, held, k, friction) if len(k) else np.inf
        return Painleve(int(k[0]), margin) if margin <= TOL_PAINLEVE else None

    for _ in range(MAX_MODE_ROUNDS + 4 * K):
        if active.tobytes() in seen:
            return painleve(ever)  # the rounds cycle: Painlevé's, or no modes found
        seen.add(active.tobytes())
        ever |= active & sliding
        modes = tuple((SLIDE if slides else base) if on else OFF for on, slides in zip(active.tolist(),
                                                                                      sliding.tolist()))
        sol = solve(model, state, held, modes, f_ext, tau_ext, friction=friction)
        pulling = np.flatnonzero(active & (sol.normal < -scale_f))
        closing = np.flatnonzero(~active & ((sol.gap_rate < -speed_floor) | (
            ((sol.gap_rate <= speed_floor) | slipping) & (sol.gap_acceleration < -scale_a))))
        if len(pulling):  # the one pulling hardest opens (the first of equals)
            active[pulling[np.argmin(sol.normal[pulling])]] = False
            continue
        if len(closing):  # the one closing fastest is held
            k = closing[np.argmin(sol.gap_acceleration[closing])]
            if slipping[k] and not sliding[k]:
                return None  # a slow slip comes to carry load: it slides at the velocity level
            active[k] = True
            continue
        if sol.residual > scale_a:
            return painleve(ever)  # the rows are not met (drift, or more constraints than the motion allows)
        sticking = _open_and_sticking(modes)[1]
        cone = friction * np.maximum(sol.normal, 0.0) * (1 + TOL_CONE) + scale_f
        if np.any(sticking & (np.linalg.norm(sol.friction, axis=1) > cone)):
            return None  # one starts to slip: the velocity level takes this sub-step
        held_sliding = active & sliding
        if np.any(held_sliding):
            margin = _margin_of(*sol.blocks)  # modes found, but maybe not the only ones
            if margin <= TOL_PAINLEVE:
                return Painleve(int(np.flatnonzero(held_sliding)[0]), margin)
            if np.any(held_sliding & (speed < slide_floors(sol, friction, step, speed_floor))):
                return None  # a slide too slow to follow here: the velocity level's (implicit in the slip)
        return modes, sol
    return None


# first_change's root search: its xtol 4 ε span is 52 halvings of the span, and Brent takes a bisection step
# whenever interpolation does not shrink the bracket enough, so 200 iterations are never reached
BRENT_ITERATIONS = 200

# what a force event is called in ``Trajectory.events`` (classification), by indicator
LIFT_OFF, SLIP, FEATURE, CLOSE, SLOW = "lift-off", "slip", "feature", "close", "slow"
PAINLEVE = "painlevé"  # (``Painleve``: recorded when ``choose`` finds one)
FORCE_EVENTS = (LIFT_OFF, SLIP, FEATURE, PAINLEVE)  # the events this stage adds to ``Trajectory.events`` (impulse 0)


def indicators(effect, model, state, touch):
    """The signed margins by which the modes still hold at ``state``, (M,), with what each one is:
    [(k, what)]. Each is ≥ 0 while the mode holds: an active normal force f_n (lift-off at 0), μ f_n − |f_t|
    of a sticking one (slip at 0), the gap + touch of an open one (it comes down), and of every one how far
    its nearest points lie inside their features (``Geometry.extent``: at 0 a feature changes, a ball's foot
    reaching the end of an edge, a vertex the side of a face); a sliding one's f_n and its slip along its
    direction at the sub-step's start less ``slide_floors`` (at 0 the slide is slow enough for the velocity
    level, or turns back)."""
    sol = effect.solution(model, state)
    off, stick = _open_and_sticking(effect.modes)
    slide = _sliding(effect.modes)
    second = stick | slide
    featured = np.flatnonzero(np.isfinite(sol.extent))  # (within the touching distance of the boundary is on it:
    # a corner exactly on a corner of a flush face stays there)
    # per contact in order: an open one's gap + touch; a held one's f_n, and after it a sticking one's
    # μ f_n − |f_t| or a sliding one's slip along its start direction less its floor
    first = np.where(off, sol.gap + touch, sol.normal)
    start = np.cumsum(1 + second) - (1 + second)  # where each contact's margins begin
    values = np.empty(len(first) + int(np.sum(second)) + len(featured))
    values[start] = first
    values[start[stick] + 1] = (effect.friction * sol.normal - np.linalg.norm(sol.friction, axis=1))[stick]
    along = np.einsum("ki,ki->k", sol.slip, effect.directions) if np.any(slide) else np.zeros(len(slide))
    values[start[slide] + 1] = (along - slide_floors(sol, effect.friction, effect.step, effect.least))[slide]
    values[len(values) - len(featured):] = sol.extent[featured] + touch[featured]
    return values, _margins_named(effect.modes, featured.tobytes()), sol


@functools.lru_cache(maxsize=64)
def _margins_named(modes, featured):
    """What each of ``indicators``' margins is, [(k, what)], for the modes and the contacts with a finite
    extent (the bytes of their indices)."""
    what = []
    for k, m in enumerate(modes):
        what += [(k, CLOSE)] if m == OFF else [(k, LIFT_OFF)] + (
            [(k, SLIP)] if m == STICK else [(k, SLOW)] if m == SLIDE else [])
    return tuple(what) + tuple((int(k), FEATURE) for k in np.frombuffer(featured, dtype=np.intp))


@functools.lru_cache(maxsize=64)
def _lift_offs(what):
    """(M,) bool: which of ``indicators``' margins are normal forces (a lift-off at 0)."""
    return _frozen(np.array([kind == LIFT_OFF for _, kind in what], dtype=bool))


def first_change(effect, model, motion, system, state, end, span, touch):
    """The first τ in (0, span] at which a mode stops holding along the motion, to round-off (Brent's method
    on that margin along motion(system, state, τ)), or None: (τ, k, what, Solution at τ). Only margins that
    are negative at the end are searched (one that dips and recovers within the step is not seen)."""
    from scipy.optimize import brentq

    start, what, _ = indicators(effect, model, state, touch)
    # a normal force within round-off of 0 at the start carries no load (choose's scale: TOL_FORCE of the
    # weights): it lifts off when it would pull beyond that, not each time round-off crosses 0 (a rack of
    # touching balls at rest: lift-offs by round-off, and which ones depends on the order of the bodies)
    slack = round_off_scales(model, System(model, effect.others).force_torque(state)[0])[0]
    shift = np.where(_lift_offs(what) & (np.abs(start) <= slack), slack, 0.0)
    start = start + shift
    at_end = indicators(effect, model, end, touch)[0] + shift
    crossed = np.flatnonzero(at_end < np.minimum(start, 0.0)).tolist()  # (below 0 at the start: at once)
    best = None
    for q in crossed:
        def margin(tau, q=q):
            at = motion(system, state, tau) if tau > 0.0 else state
            return indicators(effect, model, at, touch)[0][q] + shift[q]
        lo = margin(0.0)
        # to round-off of the span (4 ε span: 1e-18 s in a 1 ms step, below the round-off of t itself): an
        # absolute xtol bounds Brent's iterations, where 1e-300 did not for a crossing at ~1e-30 s of the start
        tau = 0.0 if lo < 0.0 else brentq(margin, 0.0, span, xtol=4 * np.finfo(float).eps * span,
                                          rtol=4 * np.finfo(float).eps, maxiter=BRENT_ITERATIONS)
        if best is None or tau < best[0]:
            best = (tau, what[q][0], what[q][1])
    if best is None:
        return None
    tau, k, kind = best
    sol = indicators(effect, model, motion(system, state, tau) if tau > 0.0 else state, touch)[2]
    return tau, k, kind, sol
