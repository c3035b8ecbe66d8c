"""Narrow phase (lecture, steps 2 and 3: "alle Kontakte bestimmen", "Kontaktnormale n berechnen").

Two shapes at their poses; find every point where they touch (or come within ``margin``) and the normal
there. The slide has two kinds of contact for polyhedra:

    vertex–face   a vertex of one body on a face of the other;   n = the face's outward normal
    edge–edge     an edge of each body, crossing;                n = ±(ea × eb)/|ea × eb|

The slide writes n = ea × eb; the impulse needs it normalised and pointing from B to A (the erratum in
``derivations.edge_edge_normal``). Spheres add the smooth kinds: a sphere touches with the point of its
surface nearest to the other shape.

Each ``Contact`` holds the point on A's surface, the point on B's surface, the unit normal n from B to A
(the convention of ``impulse``: v_rel = n·(ẋa − ẋb)) and the signed distance

    d = n·(point_a − point_b)        > 0 apart,  = 0 touching,  < 0 penetrating (m)

and its kind, named "feature of A-feature of B" so that swapping A and B swaps the kind:

    "vertex-face" ↔ "face-vertex",  "edge-edge",  "sphere-sphere",  "sphere-plane" ↔ "plane-sphere",
    "sphere-face" ↔ "face-sphere",  "sphere-edge" ↔ "edge-sphere",  "sphere-vertex" ↔ "vertex-sphere"

(a polyhedron on the ground plane is "vertex-face": the plane is the face).

    contacts(shape_a, x_a, R_a, shape_b, x_b, R_b, margin=0.0) -> [Contact, ...]
    sphere_plane_arrays(x, radius, p, normal, margin)  # many sphere–plane pairs at once (the common case)
    polytope_plane_arrays(vertices, valid, p, normal, margin)  # and many polyhedron–plane pairs
    distance(shape_a, x_a, R_a, shape_b, x_b, R_b) -> float    # cheap lower bound, for the time of impact

Poses: x (3,) is the centre of mass in the world (for a plane, a point on it), R (3, 3) body → world, so a
body point r̄ is at x + R r̄ (shapes.py). Units: m.

Polyhedra: the separating-axis test
-----------------------------------
Along a unit axis u, the gap between the projections of A and B, with B on the +u side,

    g(u) = min_{b ∈ B} u·b − max_{a ∈ A} u·a

is never more than the Euclidean distance (projection does not lengthen a segment), and the two bodies
are apart iff g(u) > 0 for some u. For convex polyhedra it is enough to try the normals of the faces of
the Minkowski difference M = B − A = {b − a}: the face normals of A, those of B, and ea × eb for every pair
of edges that together form a face of M. Over that finite set, max g is

    > 0  apart (a lower bound of the distance, equal to it when the closest features are a vertex and a
         face or two crossing edges, i.e. when the nearest point of M is inside one of its faces),
    = 0  touching,
    < 0  overlapping: minus the penetration depth, and the axis is the direction of least penetration.

An edge pair forms a face of M iff some direction n is an outward normal of A along edge a and −n an
outward normal of B along edge b, i.e. iff the plane ⊥ n can touch A along a and B along b from opposite
sides. The outward normals of a body along an edge form the arc between the normals of the edge's two
faces (the edge's image on the Gauss sphere), so the test is whether the arc of a and the arc of b,
negated, cross; then n = ±(ea × eb)/|ea × eb| is their crossing point. Pairs that fail can never decide
the test (the set above is complete without them), and for them the supporting features along ea × eb are
not the two edges; they are left out (the idea is D. Gregorius, "The separating axis test between convex
polyhedra", GDC 2013).

The contacts come from the best axis. A face axis gives the reference face and, on the other body, the
incident face: the face through its deepest vertex that is most anti-parallel to the reference normal;
the incident polygon is clipped against the side planes of the reference face (Sutherland–Hodgman, as
Box2D clips its incident edge) and every clipped point within ``margin`` is a vertex–face contact. So a
box flat on a face gives its four corners, and overlapping faces the vertices of the clipped polygon. An
edge axis gives one edge–edge contact: the closest points of the two edges.
"""

from __future__ import annotations

import functools
import weakref
from dataclasses import dataclass

import numpy as np

from ..algebra import cross
from .contact_space import ContactPoint, ContactSet
from .shapes import Plane, Polytope, Sphere

__all__ = ["Contact", "contacts", "face_normal", "edge_edge_normal", "sphere_plane_arrays", "polytope_plane_arrays",
           "distance", "KINDS", "KIND_CODE", "feature_number", "swap_kind", "TOL_PARALLEL", "TOL_FACE_BIAS", "TOL_ON_PLANE", "padded_vertices",
           "pair_contacts"]

# Edge pairs with |ea × eb| < TOL_PARALLEL (unit edges: the sine of their angle) are skipped. Normalising
# ea × eb divides its round-off (~1e-16) by |ea × eb|, so at 1e-6 the axis is still good to ~1e-10; and
# for exactly parallel edges the face normals already complete the test (parallel edges make no face of
# the Minkowski difference). Where the bodies overlap, skipping a nearly parallel pair changes the depth
# by at most about TOL_PARALLEL × the edge length; where they are apart, see `distance`.
TOL_PARALLEL = 1e-6

# Bias toward face axes, relative to the pair's size (sum of the bounding radii): an edge axis is chosen
# only if its gap beats the best face gap by more than this, and two face gaps closer than this are a tie
# (decided by the larger face, so a box on a bigger box gets its own four corners). The gaps carry
# round-off of ~1e-16 × size from a few dozen operations; 1e-9 is far above that (a box resting flat is
# never an edge–edge contact from round-off) and far below any geometric difference that matters here.
TOL_FACE_BIAS = 1e-9

# A polygon vertex this close to a side plane (relative to the pair's size) lies on it: it is kept and no
# intersection point is made next to it, so a box flush with a face's edge gives no duplicate points.
TOL_ON_PLANE = 1e-12

KINDS = ("vertex-face", "face-vertex", "edge-edge", "sphere-sphere", "sphere-plane", "plane-sphere",
         "sphere-face", "face-sphere", "sphere-edge", "edge-sphere", "sphere-vertex", "vertex-sphere")
KIND_CODE = {kind: code for code, kind in enumerate(KINDS)}  # the first number of a contact's feature


def feature_number(poly, what, index):
    """The number of a polyhedron's feature: vertex v → v, edge e → V + e, face f → V + E + f (V vertices,
    E edges). A sphere's or a plane's one feature (its surface) is 0."""
    if what == "vertex":
        return int(index)
    if what == "edge":
        return len(poly.vertices) + int(index)
    return len(poly.vertices) + len(poly.edges) + int(index)


def swap_kind(kind):
    """The kind seen with A and B exchanged: "vertex-face" → "face-vertex", "edge-edge" → "edge-edge"."""
    return "-".join(reversed(kind.split("-")))


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact point between bodies A and B (world frame).

    point_a  : (3,) the contact point on A's surface, m
    point_b  : (3,) the contact point on B's surface, m
    normal   : (3,) unit normal pointing from B to A
    distance : signed n·(point_a − point_b) (to round-off); > 0 apart, < 0 penetrating, m
    kind     : "feature of A-feature of B", one of KINDS
    features : (feature of A, feature of B), each a number of ``feature_number`` (the same contact at the
               next step has the same kind and features: Box2D-Lite's FeaturePair)
    """

    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    distance: float
    kind: str
    features: tuple = (0, 0)

    def swapped(self):
        """The same contact with A and B exchanged: points swap, the normal flips, the kind and features swap."""
        return Contact(self.point_b, self.point_a, _frozen(-self.normal), self.distance, swap_kind(self.kind),
                       self.features[::-1])


def face_normal(polygon):
    """Vertex–face: n = the unit outward normal of the face, from its vertices in counter-clockwise order
    seen from outside (the right-hand rule), as the sum of the cross products of consecutive vertices

    ::

        n = Σₖ pₖ × pₖ₊₁ / |Σₖ pₖ × pₖ₊₁|        (Newell's method; = (p1 − p0) × (p2 − p0) for a triangle)

    which is twice the area vector of the polygon, so every vertex counts and a nearly degenerate corner
    does not spoil the direction. polygon : (k, 3), k ≥ 3, m  ->  (3,)
    """
    p = np.asarray(polygon, dtype=float)
    area2 = np.sum(cross(p, np.roll(p, -1, axis=0)), axis=0)
    return area2 / np.linalg.norm(area2)


def edge_edge_normal(ea, eb, toward):
    """Edge–edge: n = ±(ea × eb)/|ea × eb|, the sign chosen so that n·toward ≥ 0.

    The slide writes n = ea × eb; the impulse needs it of unit length and pointing from B to A (the
    erratum ``derivations.edge_edge_normal``): pass as ``toward`` any vector from B toward A (the line
    between the centres will do for two convex bodies). The separating-axis test asks for the opposite
    side, out of A, and passes an outward normal of A there. ea, eb, toward : (..., 3), the edges not
    parallel  ->  (..., 3)
    """
    c = cross(np.asarray(ea, dtype=float), np.asarray(eb, dtype=float))  # ea × eb
    n = c / np.linalg.norm(c, axis=-1, keepdims=True)
    flip = np.einsum("...i,...i->...", n, np.asarray(toward, dtype=float)) < 0.0
    return np.where(flip[..., None], -n, n)


def _frozen(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _contact(point_a, point_b, normal, distance, kind, features=(0, 0)):
    """A Contact; ``distance`` is the very number the margin was tested on (= n·(point_a − point_b) up to
    round-off), so that a contact is reported exactly when its distance is ≤ margin."""
    return Contact(_frozen(point_a), _frozen(point_b), _frozen(normal), float(distance), kind,
                   (int(features[0]), int(features[1])))


# --------------------------------------------------------------------------------------------------
# the two entry points
# --------------------------------------------------------------------------------------------------


def contacts(shape_a, x_a, R_a, shape_b, x_b, R_b, margin=0.0):
    """Every contact point between A and B whose signed distance is ≤ margin (m); [] if they are farther apart.

    shape_a, shape_b : Sphere, Plane or Polytope (shapes.py), in any order; plane–plane gives [].
    x_a, x_b : (3,) centre of mass, world, m (a plane: a point on it);  R_a, R_b : (3, 3) body → world
    (ignored for a plane, whose normal is given in the world frame).
    -> list of Contact, normals from B to A.
    """
    pose_a = (np.asarray(x_a, dtype=float), np.asarray(R_a, dtype=float))
    pose_b = (np.asarray(x_b, dtype=float), np.asarray(R_b, dtype=float))
    margin = float(margin)
    pair = _pair(shape_a, shape_b)
    if pair is None:  # two planes: static, never in contact
        return []
    fn, swap = pair
    if swap:
        return [c.swapped() for c in fn(shape_b, *pose_b, shape_a, *pose_a, margin)]
    return fn(shape_a, *pose_a, shape_b, *pose_b, margin)


def distance(shape_a, x_a, R_a, shape_b, x_b, R_b):
    """A signed separation of A and B, m: 0 when they touch, < 0 (minus the penetration depth) when they
    overlap, and when apart a lower bound of their Euclidean distance.

    Spheres, planes, and a sphere or plane with a polyhedron: the exact signed distance. Two polyhedra: the
    separating-axis value max_u g(u) over the faces of their Minkowski difference (module docstring), exact
    for vertex–face and crossing edge–edge separation, lower where the nearest features are a vertex or an
    edge against an edge or a vertex.

    Continuity: each gap is continuous in the poses, and an edge axis enters or leaves the set of faces of
    M only where it meets a face axis with the same gap. The exception is a pair of edges turning parallel:
    the limit of their axis depends on how they approach, so a positive edge gap fades linearly to 0 as
    |ea × eb| falls from 2·TOL_PARALLEL to TOL_PARALLEL, where the pair is skipped (still a lower bound;
    unchanged above). What remains is a jump of at most about TOL_PARALLEL × the edge length, and a steep
    (but continuous) change while two edges pass close to parallel.

    Two planes: n·(p_b − p_a) if their normals are opposite, else −inf (half-spaces that are not parallel
    always overlap).
    """
    pose_a = (np.asarray(x_a, dtype=float), np.asarray(R_a, dtype=float))
    pose_b = (np.asarray(x_b, dtype=float), np.asarray(R_b, dtype=float))
    pair = _pair(shape_a, shape_b)
    if pair is None:
        return _plane_plane_distance(shape_a, pose_a[0], shape_b, pose_b[0])
    fn, swap = pair
    dist = _DISTANCE[fn]
    if swap:
        return float(dist(shape_b, *pose_b, shape_a, *pose_a))
    return float(dist(shape_a, *pose_a, shape_b, *pose_b))


def _pair(shape_a, shape_b):
    """(the function for this pair of shape classes, whether A and B must be exchanged), None for two planes."""
    key = (type(shape_a), type(shape_b))
    if key in _CONTACTS:
        return _CONTACTS[key], False
    if key[::-1] in _CONTACTS:
        return _CONTACTS[key[::-1]], True
    if key == (Plane, Plane):
        return None
    raise TypeError(f"no narrow phase for {type(shape_a).__name__} and {type(shape_b).__name__}")


def _plane_plane_distance(plane_a, p_a, plane_b, p_b):
    if np.allclose(plane_a.normal, -plane_b.normal, rtol=0.0, atol=TOL_PARALLEL):
        return float(plane_a.normal @ (p_b - p_a))
    return -np.inf


# --------------------------------------------------------------------------------------------------
# spheres and planes
# --------------------------------------------------------------------------------------------------


def _sphere_sphere(a, x_a, R_a, b, x_b, R_b, margin):
    """n = (x_a − x_b)/|x_a − x_b|,  d = |x_a − x_b| − r_a − r_b,  points x_a − r_a n and x_b + r_b n.

    Concentric spheres have no direction between them; n = e_z is taken.
    """
    d = _sphere_sphere_distance(a, x_a, R_a, b, x_b, R_b)
    if d > margin:
        return []
    n = _unit_or_z(x_a - x_b)
    return [_contact(x_a - a.radius * n, x_b + b.radius * n, n, d, "sphere-sphere")]


def _sphere_sphere_distance(a, x_a, R_a, b, x_b, R_b):
    return np.linalg.norm(x_a - x_b) - a.radius - b.radius


def _unit_or_z(v):
    """v/|v|, e_z for v = 0. Scaled by max |vᵢ| first, so that a tiny v (even subnormal) gives a unit vector."""
    biggest = np.max(np.abs(v))
    if biggest == 0.0:
        return np.array([0.0, 0.0, 1.0])
    v = v / biggest
    return v / np.linalg.norm(v)


def _sphere_plane(a, x_a, R_a, plane, p, R_p, margin):
    """h = n·(x_a − p) the centre's height over the plane (n its outward normal, from B to A),
    d = h − r,  points x_a − r n (on the sphere) and x_a − h n (its foot on the plane)."""
    n = plane.normal
    h = n @ (x_a - p)
    if h - a.radius > margin:
        return []
    return [_contact(x_a - a.radius * n, x_a - h * n, n, h - a.radius, "sphere-plane")]


def sphere_plane_arrays(x, radius, p, normal, margin):
    """``_sphere_plane`` for M sphere–plane pairs at once (the sphere is A): h = n·(x − p), d = h − r.

    x : (M, 3) centres;  radius : (M,);  p : (M, 3) points on the planes;  normal : (M, 3) their outward
    normals;  margin : (M,) or scalar. -> (touching (M,) bool: d ≤ margin, point on the sphere x − r n,
    foot on the plane x − h n, d), all (M, ...) and for every pair, touching or not.
    """
    h = np.einsum("ki,ki->k", normal, x - p)
    d = h - radius
    return d <= margin, x - radius[:, None] * normal, x - h[:, None] * normal, d


def _sphere_plane_distance(a, x_a, R_a, plane, p, R_p):
    return plane.normal @ (x_a - p) - a.radius


def _polytope_plane(poly, x_a, R_a, plane, p, R_p, margin):
    """Vertex–face with the plane as the face: every vertex v = x_a + R_a v̄ with height
    h = n·(v − p) ≤ margin, at points v and v − h n (its foot on the plane), normal n (from the plane to A)."""
    n = plane.normal
    v = x_a + poly.vertices @ R_a.T  # (V, 3) world
    h = (v - p) @ n  # (V,) heights over the plane
    return [_contact(v[i], v[i] - h[i] * n, n, h[i], "vertex-face", (i, 0)) for i in np.flatnonzero(h <= margin)]


def polytope_plane_arrays(vertices, valid, p, normal, margin):
    """``_polytope_plane`` for M polyhedron–plane pairs at once (the polyhedron is A).

    vertices : (M, V, 3) world vertices (padded);  valid : (M, V) which are real;  p, normal : (M, 3) a
    point on each plane and its outward normal;  margin : (M,). -> (pair (C,), vertex (C,), point on A (the
    vertex), foot on the plane, d), one row per vertex within the margin, in the order of pairs, then vertices.
    """
    h = np.einsum("mvi,mi->mv", vertices - p[:, None, :], normal)
    pair, vertex = np.nonzero(valid & (h <= margin[:, None]))
    v, d = vertices[pair, vertex], h[pair, vertex]
    return pair, vertex, v, v - d[:, None] * normal[pair], d


def _polytope_plane_distance(poly, x_a, R_a, plane, p, R_p):
    return np.min((x_a + poly.vertices @ R_a.T - p) @ plane.normal)


# --------------------------------------------------------------------------------------------------
# a sphere and a polyhedron
# --------------------------------------------------------------------------------------------------


def _sphere_polytope(sphere, x_a, R_a, poly, x_b, R_b, margin):
    """The sphere (A) against the polyhedron's point q nearest to its centre c (B's frame: c = R_bᵀ(x_a − x_b)):

        outside:  n = (c − q)/|c − q|,  d = |c − q| − r     (q on a face, an edge or a vertex)
        inside:   the face of least depth s = max_k (n_k·c − o_k) ≤ 0:  n = n_k,  q = c − s n_k,  d = s − r

    points c − r n on the sphere and q on the polyhedron; the kind names q's feature ("sphere-face", …).
    """
    c = R_b.T @ (x_a - x_b)
    q, n, gap, (feature, index) = _closest_on_polytope(poly, c)
    if gap - sphere.radius > margin:
        return []
    n_world = R_b @ n
    return [_contact(x_a - sphere.radius * n_world, x_b + R_b @ q, n_world, gap - sphere.radius, f"sphere-{feature}",
                     (0, feature_number(poly, feature, index)))]


def _sphere_polytope_distance(sphere, x_a, R_a, poly, x_b, R_b):
    return _closest_on_polytope(poly, R_b.T @ (x_a - x_b))[2] - sphere.radius


def _closest_on_polytope(poly, c):
    """The point q of the polyhedron's surface nearest to c, all in its body frame.

    -> (q (3,), n (3,) unit outward normal at q toward c, signed distance of c from the surface (< 0
    inside), (feature "face" | "edge" | "vertex", its index)).

    Outside, q is the nearest of: the foot of c on each face plane it is above, if that foot is inside the
    face polygon (all its side planes), and the nearest point of each edge segment (a vertex where the
    segment parameter is clamped to an end). Faces come first, so a tie goes to the face.
    """
    top = _topology(poly)
    s = poly.face_normals @ c - poly.face_offsets  # (F,) height of c over each face plane
    if np.max(s) <= 0.0:  # inside (or on the surface): leave through the nearest face
        k = int(np.argmax(s))
        n = poly.face_normals[k]
        return c - s[k] * n, n, float(s[k]), ("face", k)
    # feet on the faces: q_k = c − s_k n_k, valid where s_k > 0 and q_k is inside face k
    feet = c - s[:, None] * poly.face_normals  # (F, 3)
    side = np.einsum("ij,ij->i", top.side_normal, feet[top.side_face]) - top.side_offset  # (S,)
    in_face = np.logical_and.reduceat(side <= 0.0, top.side_start[:-1]) & (s > 0.0)  # (F,)
    face_gap = np.where(in_face, s, np.inf)
    # nearest points of the edges: q = v0 + t e, t = clamp((c − v0)·e / e·e, 0, 1)
    v0 = poly.vertices[poly.edges[:, 0]]
    e = poly.vertices[poly.edges[:, 1]] - v0  # (E, 3)
    t = np.clip(np.einsum("ij,ij->i", c - v0, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    on_edge = v0 + t[:, None] * e
    edge_gap = np.linalg.norm(c - on_edge, axis=1)
    k = int(np.argmin(face_gap))
    j = int(np.argmin(edge_gap))
    if face_gap[k] <= edge_gap[j]:
        return feet[k], poly.face_normals[k], float(s[k]), ("face", k)
    q = on_edge[j]
    feature = ("edge", j) if 0.0 < t[j] < 1.0 else ("vertex", poly.edges[j, 0 if t[j] == 0.0 else 1])
    return q, _unit_or_z(c - q), float(edge_gap[j]), feature


# --------------------------------------------------------------------------------------------------
# two polyhedra: the separating-axis test
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Topology:
    """What the narrow phase needs of a polyhedron beyond shapes.Polytope, body frame (built once per shape).

    size         : bounding radius, m (the scale of the round-off tolerances)
    edge_dir     : (E, 3) unit edge directions (shapes.Polytope.edge_directions)
    arc_start, arc_end : (E, 3) the outward normals of the two faces along each edge: the ends of the
                   edge's arc on the Gauss sphere;  arc_normal : (E, 3) arc_start × arc_end
    vertex_faces : V arrays, the faces through each vertex
    face_area    : (F,) m²
    side_face    : (S,) for each edge of each face (a "side"), the face it bounds; sides grouped by face
    side_start   : (F + 1,) face k's sides are side_start[k]:side_start[k + 1]
    side_normal  : (S, 3) outward normal of the side plane (in the face's plane, pointing off the face)
    side_offset  : (S,) m; a point q of the face's plane is inside the face iff side_normal·q ≤ side_offset
    side_edge    : (S,) the edge (index into shapes.Polytope.edges) of each side: side k of face f runs from
                   its vertex k to vertex k + 1
    """

    size: float
    edge_dir: np.ndarray
    arc_start: np.ndarray
    arc_end: np.ndarray
    arc_normal: np.ndarray
    vertex_faces: tuple
    face_area: np.ndarray
    side_face: np.ndarray
    side_start: np.ndarray
    side_normal: np.ndarray
    side_offset: np.ndarray
    side_edge: np.ndarray


_TOPOLOGY = weakref.WeakKeyDictionary()  # Polytope -> _Topology (shapes are constant; built on first use)


def _topology(poly):
    if poly not in _TOPOLOGY:
        _TOPOLOGY[poly] = _build_topology(poly)
    return _TOPOLOGY[poly]


def _build_topology(poly):
    edge_index = {tuple(e): i for i, e in enumerate(poly.edges.tolist())}
    edge_faces = [[] for _ in poly.edges]
    vertex_faces = [[] for _ in poly.vertices]
    side_face, side_normal, side_offset, side_start, side_edge, area = [], [], [], [], [], []
    for f, (face, n) in enumerate(zip(poly.faces, poly.face_normals)):
        side_start.append(len(side_face))
        p = poly.vertices[list(face)]
        q = np.roll(p, -1, axis=0)  # the next vertex, counter-clockwise about n
        area.append(0.5 * np.sum(cross(p, q) @ n))
        for k, (i, j) in enumerate(zip(face, face[1:] + face[:1])):
            edge_faces[edge_index[tuple(sorted((i, j)))]].append(f)
            side_edge.append(edge_index[tuple(sorted((i, j)))])
            vertex_faces[i].append(f)
            m = cross(q[k] - p[k], n)  # counter-clockwise about n: (edge) × n points off the face
            m = m / np.linalg.norm(m)
            side_face.append(f)
            side_normal.append(m)
            side_offset.append(m @ p[k])
    assert all(len(fs) == 2 for fs in edge_faces), "every edge of a closed polyhedron bounds two faces"
    arc_start, arc_end = (poly.face_normals[list(fs)] for fs in zip(*edge_faces))
    return _Topology(
        size=poly.bounding_radius,
        edge_dir=poly.edge_directions(),
        arc_start=arc_start,
        arc_end=arc_end,
        arc_normal=cross(arc_start, arc_end),
        vertex_faces=tuple(np.array(fs, dtype=int) for fs in vertex_faces),
        face_area=np.array(area),
        side_face=np.array(side_face, dtype=int),
        side_start=np.array(side_start + [len(side_face)], dtype=int),
        side_normal=np.array(side_normal),
        side_offset=np.array(side_offset),
        side_edge=np.array(side_edge, dtype=int),
    )


@dataclass(frozen=True)
class _Axes:
    """The candidate separating axes of two polyhedra and their gaps, all in A's body frame.

    R, t : B's pose in A's frame, r̄ ↦ R r̄ + t
    b_vertices, b_normals, b_offsets : B's vertices, face normals and offsets moved into A's frame
    gap_a : (Fa,) g(n_k) for A's face normals: min_b n_k·b − o_k
    gap_b : (Fb,) g(−m_k) for B's face normals m_k (A beyond B's face): min_a m_k·a − o_k
    edge_pairs : (P, 2) (edge of A, edge of B) for the pairs that form a face of M
    edge_normals : (P, 3) their unit axes n, pointing out of A along its edge (toward B)
    edge_sine : (P,) |ea × eb| of the two unit edge directions
    gap_edge : (P,) g(n) = n·(b_j − a_i) for points a_i, b_j of the two edges
    """

    R: np.ndarray
    t: np.ndarray
    b_vertices: np.ndarray
    b_normals: np.ndarray
    b_offsets: np.ndarray
    gap_a: np.ndarray
    gap_b: np.ndarray
    edge_pairs: np.ndarray
    edge_normals: np.ndarray
    edge_sine: np.ndarray
    gap_edge: np.ndarray

    def best(self):
        return max(self.gap_a.max(), self.gap_b.max(), self.gap_edge.max(initial=-np.inf))


def _separating_axes(a, b, R, t):
    """All candidate axes for A and B with B placed in A's frame by r̄ ↦ R r̄ + t (R = R_aᵀR_b,
    t = R_aᵀ(x_b − x_a)): working relative to A keeps the round-off independent of where the pair is.
    (``_SeparatingAxes`` of the one pair.)"""
    many = _SeparatingAxes.of((a,), (b,), R[None], t[None], cache=False)
    return _Axes(R, t, many.b_vertices[0], many.b_normals[0], many.b_offsets[0], many.gap_a[0], many.gap_b[0],
                 np.stack([many.edge_a, many.edge_b], axis=1), many.edge_normals, many.edge_sine, many.gap_edge)


@dataclass(frozen=True)
class _SeparatingAxes:
    """``_Axes`` of P pairs of polyhedra at once, each pair's B in its A's frame by (R, t) (P, 3, 3), (P, 3):
    the face gaps stacked over the pairs, the edge pairs that form faces of M flattened over all of them
    (``edge_pair``: which pair each belongs to). The pairs must share their shapes' vertex, face and edge counts
    (``polytope_gaps`` groups them)."""

    b_vertices: np.ndarray  # (P, Vb, 3)
    b_normals: np.ndarray  # (P, Fb, 3)
    b_offsets: np.ndarray  # (P, Fb)
    gap_a: np.ndarray  # (P, Fa)
    gap_b: np.ndarray  # (P, Fb)
    edge_pair: np.ndarray  # (Q,) the pair of each edge axis
    edge_a: np.ndarray  # (Q,) its edge of A
    edge_b: np.ndarray  # (Q,) its edge of B
    edge_normals: np.ndarray  # (Q, 3)
    edge_sine: np.ndarray  # (Q,)
    gap_edge: np.ndarray  # (Q,)

    @classmethod
    def of(cls, polys_a, polys_b, R, t, cache=True):
        """``cache``: the stacked arrays of the shapes are kept for the next call with the same shapes (a batch);
        a single pair's are views, not kept (the many pairs of a stack would evict the batches')."""
        stacked = _stacked if cache else _stacked_arrays
        A, B = stacked(tuple(polys_a)), stacked(tuple(polys_b))
        RT = np.swapaxes(R, 1, 2)
        vb = B["vertices"] @ RT + t[:, None, :]  # (P, Vb, 3)
        nb = B["face_normals"] @ RT  # (P, Fb, 3)
        ob = B["face_offsets"] + (nb @ t[:, :, None])[:, :, 0]  # (P, Fb)

        # face axes: g = (nearest vertex of the other body) − (the face's own offset)
        gap_a = np.min(vb @ np.swapaxes(A["face_normals"], 1, 2), axis=1) - A["face_offsets"]  # (P, Fa)
        gap_b = np.min(A["vertices"] @ np.swapaxes(nb, 1, 2), axis=1) - ob  # (P, Fb)

        # edge axes ea × eb, for the pairs whose Gauss arcs cross: the arc of A's edge (from normal p1 to p2)
        # and the arc of B's edge negated (from −m1 to −m2; negating both ends keeps m1 × m2 as its normal)
        p1, p2, u = A["arc_start"], A["arc_end"], A["arc_normal"]
        q1, q2, w = -B["arc_start"] @ RT, -B["arc_end"] @ RT, B["arc_normal"] @ RT
        k, i, j = np.nonzero(_arcs_cross(p1, p2, u, q1, q2, w))  # (P, Ea, Eb) -> the pairs that form faces of M
        ea = A["edge_dir"][k, i]
        eb = (B["edge_dir"][k, j][:, None, :] @ RT[k])[:, 0, :]
        length = np.linalg.norm(cross(ea, eb), axis=1)  # |ea × eb|
        keep = length > TOL_PARALLEL
        k, i, j, length = k[keep], i[keep], j[keep], length[keep]
        n = edge_edge_normal(ea[keep], eb[keep], toward=p1[k, i] + p2[k, i])  # on A's arc: out of A, toward B
        a0 = A["vertices"][k, A["edges"][k, i, 0]]
        b0 = vb[k, B["edges"][k, j, 0]]
        gap_edge = np.einsum("ij,ij->i", n, b0 - a0)  # n ⊥ both edges: any point of each edge will do
        return cls(vb, nb, ob, gap_a, gap_b, k, i, j, n, length, gap_edge)

    def best(self):
        """(P,) the largest gap of each pair over its axes (``_Axes.best``)."""
        return self._largest(self.gap_edge)

    def separation(self):
        """(P,) ``distance`` of each pair: its edge gaps faded near parallel (``_faded``)."""
        return self._largest(_faded(self.gap_edge, self.edge_sine))

    def _largest(self, edge_gaps):
        """(P,) the largest of each pair's face gaps and of its ``edge_gaps`` (Q,)."""
        largest = np.maximum(self.gap_a.max(axis=1), self.gap_b.max(axis=1))
        np.maximum.at(largest, self.edge_pair, edge_gaps)
        return largest


def _stacked_arrays(polys):
    """The arrays of a tuple of polyhedra of one size, stacked (P, ...): their vertices, face normals and
    offsets, edges, and of their topologies the Gauss arcs and edge directions (for one, views of its own)."""
    tops = [_topology(p) for p in polys]
    if len(polys) == 1:
        out = {f: getattr(polys[0], f)[None] for f in ("vertices", "face_normals", "face_offsets", "edges")}
        out.update({f: getattr(tops[0], f)[None] for f in ("arc_start", "arc_end", "arc_normal", "edge_dir")})
        return out
    out = {f: np.stack([getattr(p, f) for p in polys]) for f in ("vertices", "face_normals", "face_offsets", "edges")}
    out.update({f: np.stack([getattr(x, f) for x in tops]) for f in ("arc_start", "arc_end", "arc_normal", "edge_dir")})
    return out


@functools.lru_cache(maxsize=16)
def _stacked(polys):
    """``_stacked_arrays``, kept (read-only): the pairs of a scene at rest come back step after step."""
    out = _stacked_arrays(polys)
    for a in out.values():
        if a.flags.owndata:
            a.setflags(write=False)
    return out


def _faded(gap_edge, edge_sine):
    """A positive edge gap fades linearly to 0 as |ea × eb| falls from 2·TOL_PARALLEL to TOL_PARALLEL, where the
    pair is skipped: still a lower bound, and the maximum stays continuous (see ``distance``)."""
    fade = np.clip(edge_sine / TOL_PARALLEL - 1.0, 0.0, 1.0)
    return np.where(gap_edge > 0.0, gap_edge * fade, gap_edge)


def polytope_gaps(polys_a, x_a, R_a, polys_b, x_b, R_b):
    """The separating-axis test of P pairs of polyhedra at once: (best, separation), each (P,): the largest gap
    over each pair's candidate axes (a pair has no contact within any margin below it: ``_polytope_polytope``
    returns none) and its ``distance``. Pair by pair the same numbers as ``contacts`` and ``distance`` find, bit for
    bit (``_separating_axes`` is this with one pair), the pairs grouped by their shapes' vertex, face and edge
    counts. polys_a, polys_b : P Polytopes each;  x_a, x_b : (P, 3);  R_a, R_b : (P, 3, 3)."""
    best, separation = np.empty(len(polys_a)), np.empty(len(polys_a))
    groups = {}
    for k, (a, b) in enumerate(zip(polys_a, polys_b)):
        groups.setdefault((len(a.vertices), len(a.faces), len(a.edges), len(b.vertices), len(b.faces),
                           len(b.edges)), []).append(k)
    for group in groups.values():
        a, b = polys_a[group[0]], polys_b[group[0]]
        chunk = max(1, PAIRS_AT_ONCE // (len(a.edges) * len(b.edges)))  # (P, Ea, Eb) arrays of bounded size
        for start in range(0, len(group), chunk):
            ks = np.array(group[start:start + chunk])
            best[ks], separation[ks] = _gaps_of(polys_a, x_a, R_a, polys_b, x_b, R_b, ks)
    return best, separation


# ``polytope_gaps`` takes a group of pairs in chunks of at most this many edge pairs (its (P, Ea, Eb) arrays of the
# Gauss arcs: 1e6 doubles, 8 MB each; for boxes, 12 × 12 edges, 6 944 pairs at once)
PAIRS_AT_ONCE = 1_000_000


def _gaps_of(polys_a, x_a, R_a, polys_b, x_b, R_b, ks):
    """``polytope_gaps`` of the pairs ks, whose shapes have the same counts."""
    Rt_a = np.swapaxes(R_a[ks], 1, 2)
    R, t = Rt_a @ R_b[ks], (Rt_a @ (x_b[ks] - x_a[ks])[:, :, None])[:, :, 0]  # ``_relative_pose`` of each
    axes = _SeparatingAxes.of([polys_a[k] for k in ks], [polys_b[k] for k in ks], R, t)
    return axes.best(), axes.separation()


def _arcs_cross(p1, p2, u, q1, q2, w):
    """(Ea, Eb) whether the short great arc p1→p2 (rows of (Ea, 3)) and the arc q1→q2 (rows of (Eb, 3)) cross
    (or (P, Ea, Eb) for stacks of P such).

    With u = p1 × p2 and w = q1 × q2 the normals of their great circles: the p-arc crosses the q-circle iff
    p1 and p2 lie on opposite sides of it, at the point P = sign(p2·w)((p2·w) p1 − (p1·w) p2) (a positive
    combination of p1 and p2, so on the arc); likewise the q-arc crosses the p-circle at
    Q = sign(q2·u)((q2·u) q1 − (q1·u) q2). Both circles meet in ±P, so the arcs cross iff P·Q > 0.
    """
    def T(m):  # the transpose of a matrix, or of each of a stack
        return np.swapaxes(m, -1, -2)

    p1w, p2w = p1 @ T(w), p2 @ T(w)  # (Ea, Eb)
    q1u, q2u = T(q1 @ T(u)), T(q2 @ T(u))  # (Ea, Eb)
    # P·Q expanded with the Gram matrices pᵢ·qⱼ, so no (Ea, Eb, 3) arrays are needed
    PQ = np.sign(p2w) * np.sign(q2u) * (p2w * q2u * (p1 @ T(q1)) - p2w * q1u * (p1 @ T(q2))
                                         - p1w * q2u * (p2 @ T(q1)) + p1w * q1u * (p2 @ T(q2)))
    return (p1w * p2w < 0.0) & (q1u * q2u < 0.0) & (PQ > 0.0)


def _relative_pose(x_a, R_a, x_b, R_b):
    """B's pose in A's body frame: r̄ ↦ R r̄ + t with R = R_aᵀR_b, t = R_aᵀ(x_b − x_a)."""
    return R_a.T @ R_b, R_a.T @ (x_b - x_a)


def _polytope_polytope_distance(a, x_a, R_a, b, x_b, R_b):
    axes = _separating_axes(a, b, *_relative_pose(x_a, R_a, x_b, R_b))
    edge = _faded(axes.gap_edge, axes.edge_sine)
    return max(axes.gap_a.max(), axes.gap_b.max(), edge.max(initial=-np.inf))


def _polytope_polytope(a, x_a, R_a, b, x_b, R_b, margin):
    """The separating-axis test, then the contacts of its best axis (module docstring).

    Choice of axis: the face of A or of B with the largest gap, unless an edge pair's gap is larger by more
    than TOL_FACE_BIAS × size. Between A's and B's best faces within that bias, the larger face is the
    reference; faces of equal area are ordered by world quantities (``_reference_is_a``), a rule that does
    not depend on which body is called A, so that swapping A and B only swaps the result.
    """
    axes = _separating_axes(a, b, *_relative_pose(x_a, R_a, x_b, R_b))
    if axes.best() > margin:
        return []
    bias = TOL_FACE_BIAS * (_topology(a).size + _topology(b).size)
    ka, kb = int(np.argmax(axes.gap_a)), int(np.argmax(axes.gap_b))
    gap_face = max(axes.gap_a[ka], axes.gap_b[kb])
    if axes.gap_edge.size and axes.gap_edge.max() > gap_face + bias:
        found = [_edge_edge(a, b, axes, int(np.argmax(axes.gap_edge)))]
    elif _reference_is_a(a, x_a, R_a, ka, axes.gap_a[ka], b, x_b, R_b, kb, axes.gap_b[kb], bias):
        found = _face_contacts(a, b, axes, "a", ka, margin)
    else:
        found = _face_contacts(a, b, axes, "b", kb, margin)
    # back to the world: r̄ ↦ x_a + R_a r̄
    return [_contact(x_a + R_a @ pa, x_a + R_a @ pb, R_a @ n, d, kind, features)
            for pa, pb, n, d, kind, features in found]


def _reference_is_a(a, x_a, R_a, ka, gap_a, b, x_b, R_b, kb, gap_b, bias):
    """Whether A's face ka (rather than B's face kb) is the reference face: the larger gap; within the bias
    the larger face; for equal faces the larger of (world normal, world offset of the face's plane,
    centre), compared in that order — quantities that do not depend on which body is called A."""
    if abs(gap_a - gap_b) > bias:
        return gap_a > gap_b
    area_a, area_b = _topology(a).face_area[ka], _topology(b).face_area[kb]
    if abs(area_a - area_b) > TOL_FACE_BIAS * max(area_a, area_b):
        return area_a > area_b
    n_a, n_b = R_a @ a.face_normals[ka], R_b @ b.face_normals[kb]
    key_a = (*n_a, n_a @ x_a + a.face_offsets[ka], *x_a)
    key_b = (*n_b, n_b @ x_b + b.face_offsets[kb], *x_b)
    return key_a > key_b


def _face_contacts(a, b, axes, reference, k, margin):
    """Vertex–face contacts on the reference face k (of "a" or "b"), in A's frame: [(pa, pb, n, d, kind,
    (feature of A, feature of B))].

    The incident face is the face through the other body's deepest vertex along −n (n the reference
    face's outward normal) whose normal is most anti-parallel to n; its polygon, clipped against the
    reference face's side planes, gives points p at height s = n·p − o over the reference plane; those
    with s ≤ margin are contacts, with p on the incident face and p − s n on the reference face.

    Features: each point of the clipped polygon is where two of its edges meet, and each edge lies on an
    incident edge or a side of the reference face (``_clip`` carries that along): two incident edges meet
    at an incident vertex (on the reference face), an incident edge and a side at the two edges, two
    sides at a reference vertex (on the incident face).
    """
    if reference == "a":
        ref = a
        n, offset = a.face_normals[k], a.face_offsets[k]
        side_normal, side_offset = _sides(a, k, np.eye(3), np.zeros(3))
        inc_vertices, inc_normals, inc = axes.b_vertices, axes.b_normals, b
    else:
        ref = b
        n, offset = axes.b_normals[k], axes.b_offsets[k]
        side_normal, side_offset = _sides(b, k, axes.R, axes.t)
        inc_vertices, inc_normals, inc = a.vertices, a.face_normals, a
    deepest = int(np.argmin(inc_vertices @ n))
    through = _topology(inc).vertex_faces[deepest]
    f = int(through[np.argmin(inc_normals[through] @ n)])
    polygon = inc_vertices[list(inc.faces[f])]
    inc_top, ref_top = _topology(inc), _topology(ref)
    along = inc_top.side_edge[inc_top.side_start[f]:inc_top.side_start[f + 1]]  # side i: edge (v_i, v_i+1)
    tol = TOL_ON_PLANE * (_topology(a).size + _topology(b).size)
    ref_sides = ref_top.side_edge[ref_top.side_start[k]:ref_top.side_start[k + 1]]
    for m, o, edge in zip(side_normal, side_offset, ref_sides):
        polygon, along = _clip(polygon, m, o, tol, along, -1 - edge)  # a side of the reference face: < 0
    polygon, along = _without_repeats(polygon, tol, along)
    lines = np.stack([np.roll(along, 1), along], axis=1)  # point i: where its edges in and out meet
    s = polygon @ n - offset  # height over the reference face
    keep = s <= margin
    on_incident, on_reference = polygon[keep], polygon[keep] - s[keep, None] * n
    features = [_point_features(inc, f, ref, k, pair) for pair in lines[keep].tolist()]
    if reference == "b":  # A's vertices on B's face; B's outward normal points from B to A
        return [(p, q, n, d, "vertex-face", fs) for p, q, d, fs in zip(on_incident, on_reference, s[keep], features)]
    return [(q, p, -n, d, "face-vertex", fs[::-1]) for p, q, d, fs in zip(on_incident, on_reference, s[keep], features)]


def _point_features(inc, f, ref, k, lines):
    """(feature of the incident body, feature of the reference body) of a clipped point on the two lines
    ``lines``: an incident edge e (≥ 0) or a side −1 − e of the reference face (edge e of the reference)."""
    inc_edges = [e for e in lines if e >= 0]
    ref_edges = [-1 - e for e in lines if e < 0]
    if len(inc_edges) == 2:  # an incident vertex on the reference face
        return _meeting(inc, *inc_edges), feature_number(ref, "face", k)
    if len(ref_edges) == 2:  # a reference vertex on the incident face
        return feature_number(inc, "face", f), _meeting(ref, *ref_edges)
    return feature_number(inc, "edge", inc_edges[0]), feature_number(ref, "edge", ref_edges[0])


def _meeting(poly, e1, e2):
    """The feature where edges e1 and e2 of a face meet: their common vertex (the edge itself if e1 = e2)."""
    common = set(poly.edges[e1].tolist()) & set(poly.edges[e2].tolist())
    return feature_number(poly, "vertex", common.pop()) if e1 != e2 and common else feature_number(poly, "edge", e1)


def _sides(poly, k, R, t):
    """The side planes of face k moved by r̄ ↦ R r̄ + t: (normals (S, 3), offsets (S,))."""
    top = _topology(poly)
    rows = slice(top.side_start[k], top.side_start[k + 1])
    normals = top.side_normal[rows] @ R.T
    return normals, top.side_offset[rows] + normals @ t


def _clip(polygon, m, o, tol, along, line):
    """Sutherland–Hodgman: the part of the convex polygon (P, 3) with m·p ≤ o, in order, and what each of
    its edges lies on (``along`` (P,): edge i runs from point i to point i + 1; ``line``: the clipping plane's).

    Going round the polygon, each vertex inside (m·p − o ≤ tol) is kept, and where an edge goes from
    strictly inside to strictly outside (or back) the crossing point p_i + (d_i/(d_i − d_i+1))(p_i+1 − p_i)
    is added. An edge from a kept point lies on the old edge, except from a crossing on the way out, or from
    a vertex on the plane whose next is outside: that edge runs along the clipping plane.
    """
    d = polygon @ m - o
    d_next, p_next = _next(d), _next(polygon)
    inside = d <= tol
    crosses = ((d < -tol) & (d_next > tol)) | ((d > tol) & (d_next < -tol))
    frac = np.where(crosses, d / np.where(crosses, d - d_next, 1.0), 0.0)
    crossing = polygon + frac[:, None] * (p_next - polygon)
    from_vertex = np.where(_next(inside) | crosses, along, line)
    from_crossing = np.where(inside, line, along)  # leaving (then i is inside) or coming back
    keep = np.stack([inside, crosses], axis=1)  # (P, 2): vertex i, then the crossing on edge (i, i+1)
    return np.stack([polygon, crossing], axis=1)[keep], np.stack([from_vertex, from_crossing], axis=1)[keep]


def _next(a):
    """The rows of a shifted by one, cyclically: a[1], a[2], …, a[0] (np.roll without its overhead)."""
    return np.concatenate((a[1:], a[:1]))


def _without_repeats(polygon, tol, along):
    """The polygon without vertices that repeat the next one (cyclically), which clipping leaves where the
    faces meet only along a line (two boxes side by side, touching along an edge); and what its edges lie
    on (a point left out takes its edge of no length with it)."""
    step = np.linalg.norm(_next(polygon) - polygon, axis=1)  # to the next vertex, cyclically
    keep = step > tol if np.any(step > tol) else np.arange(len(polygon)) == 0
    return polygon[keep], along[keep]


def _edge_edge(a, b, axes, p):
    """The edge–edge contact of pair p, in A's frame: the closest points pa, pb of the two edges, and
    n = −axis = ±(ea × eb)/|ea × eb| from B to A, so d = n·(pa − pb) is the pair's gap."""
    i, j = axes.edge_pairs[p]
    a0, a1 = a.vertices[a.edges[i]]
    b0, b1 = axes.b_vertices[b.edges[j]]
    pa, pb = _closest_points_of_segments(a0, a1, b0, b1)
    return pa, pb, -axes.edge_normals[p], axes.gap_edge[p], "edge-edge", (feature_number(a, "edge", i),
                                                                          feature_number(b, "edge", j))


def _closest_points_of_segments(a0, a1, b0, b1):
    """The closest points a0 + s(a1 − a0) and b0 + t(b1 − b0), s, t in [0, 1], of two non-parallel segments.

    |a0 + s d1 − b0 − t d2|² is least, without the bounds, where its gradient vanishes:

        [d1·d1  −d1·d2] [s]   [−d1·r]
        [d1·d2  −d2·d2] [t] = [−d2·r],      r = a0 − b0

    Clamp s to [0, 1]; the best t for that s is (d2·(r + s d1))/(d2·d2), clamped; if it had to be clamped,
    the best s for that t, clamped. (The function is convex, so this reaches the minimum over the square.)
    """
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    aa, bb, ab, ar, br = d1 @ d1, d2 @ d2, d1 @ d2, d1 @ r, d2 @ r
    s = np.clip((ab * br - ar * bb) / (aa * bb - ab * ab), 0.0, 1.0)  # aa·bb − ab² > 0: not parallel
    t = (br + s * ab) / bb
    if not 0.0 <= t <= 1.0:
        t = np.clip(t, 0.0, 1.0)
        s = np.clip((t * ab - ar) / aa, 0.0, 1.0)
    return a0 + s * d1, b0 + t * d2


_CONTACTS = {
    (Sphere, Sphere): _sphere_sphere,
    (Sphere, Plane): _sphere_plane,
    (Polytope, Plane): _polytope_plane,
    (Sphere, Polytope): _sphere_polytope,
    (Polytope, Polytope): _polytope_polytope,
}
_DISTANCE = {
    _sphere_sphere: _sphere_sphere_distance,
    _sphere_plane: _sphere_plane_distance,
    _polytope_plane: _polytope_plane_distance,
    _sphere_polytope: _sphere_polytope_distance,
    _polytope_polytope: _polytope_polytope_distance,
}


# --------------------------------------------------------------------------------------------------
# many pairs at once: the contact step's stage "contacts of the pairs"
# --------------------------------------------------------------------------------------------------

_SPHERE_PLANE_KINDS = np.array(["sphere-plane", "plane-sphere"], dtype=object)
_POLYTOPE_PLANE_KINDS = np.array(["vertex-face", "face-vertex"], dtype=object)


def padded_vertices(shapes, is_polytope):
    """The body-frame vertices of every polyhedron in one table, for the batched polyhedron–plane contacts:
    (N, V, 3) padded to the most vertices of any, and (N, V) bool, which of them are real."""
    most = max([len(shapes[k].vertices) for k in np.flatnonzero(is_polytope)], default=0)
    vertices = np.zeros((len(shapes), most, 3))
    valid = np.zeros((len(shapes), most), dtype=bool)
    for k in np.flatnonzero(is_polytope):
        count = len(shapes[k].vertices)
        vertices[k, :count] = shapes[k].vertices
        valid[k, :count] = True
    return vertices, valid


def pair_contacts(world, state, pairs, margin, gaps=None):
    """Steps 2 and 3 for many pairs ((P, 2), rows i < j): every contact point within margin (P,) of each,
    as a ``contact_space.ContactSet`` in the order of the pairs (and within a pair, as ``contacts`` gives
    them). Sphere–plane and polyhedron–plane pairs (many bodies on the ground) are found in one vectorised
    call each; pairs of polyhedra are tested for a separating axis all at once (``polytope_gaps``), and those
    within their margin, like the other pairs, found pair by pair with ``contacts``.

    world : the contact step's constants (``world.ContactWorld``: shapes, radius, is_sphere, is_plane,
    is_polytope, plane_normal, vertices, vertex_valid);  state : the bodies' State;  gaps : a dict or None: given,
    it is filled with what the separating-axis test found, {"x": state.x, "R": state.R, "pairs": (Q, 2),
    "separation": (Q,)}, for a later step at the same positions (``time_of_impact.first_impact``).
    """
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    i, j = pairs[:, 0], pairs[:, 1]
    parts, rank = [], []
    batched = np.zeros(len(pairs), dtype=bool)
    for shaped, contacts_of in ((world.is_sphere, _spheres_on_planes), (world.is_polytope, _polytopes_on_planes)):
        shape_first, plane_first = shaped[i] & world.is_plane[j], world.is_plane[i] & shaped[j]
        k = np.flatnonzero(shape_first | plane_first)
        batched[k] = True
        if len(k):
            flip = plane_first[k]  # A is the plane: the normal points from the other body (B) to it
            part, row = contacts_of(world, state, i[k], j[k], flip, margin[k])
            parts.append(part)
            rank.append(k[row])
    # two polyhedra: the separating-axis test of all such pairs at once; only those within their margin go on
    polytopes = np.flatnonzero(~batched & world.is_polytope[i] & world.is_polytope[j])
    if len(polytopes):
        best, separation = polytope_gaps([world.shapes[a] for a in i[polytopes]], state.x[i[polytopes]],
                                         state.R[i[polytopes]], [world.shapes[b] for b in j[polytopes]],
                                         state.x[j[polytopes]], state.R[j[polytopes]])
        if gaps is not None:
            gaps.update(x=state.x, R=state.R, pairs=pairs[polytopes], separation=separation)
        batched[polytopes[best > margin[polytopes]]] = True  # apart: no contacts (``_polytope_polytope``'s test)
    for k in np.flatnonzero(~batched):
        a, b = int(i[k]), int(j[k])
        found = contacts(world.shapes[a], state.x[a], state.R[a], world.shapes[b], state.x[b], state.R[b],
                         margin=margin[k])
        parts.append([ContactPoint(a, b, 0.5 * (c.point_a + c.point_b), np.asarray(c.normal), float(c.distance),
                                   c.kind, (KIND_CODE[c.kind], *c.features)) for c in found])
        rank.append(np.full(len(found), k))
    if not parts:
        return ContactSet.of([])
    if len(parts) == 1:
        return ContactSet.of(parts[0])
    out = ContactSet.concatenate(parts)
    return out[np.argsort(np.concatenate(rank), kind="stable")]


def _spheres_on_planes(world, state, i, j, flip, margin):
    """Contacts of the pairs (i_k, j_k) of a sphere and a plane (the plane is i_k where ``flip``), all at
    once: (ContactSet, the row of each contact's pair)."""
    sphere, plane = np.where(flip, j, i), np.where(flip, i, j)
    n = world.plane_normal[plane]
    hit, on_sphere, on_plane, d = sphere_plane_arrays(state.x[sphere], world.radius[sphere], state.x[plane], n, margin)
    kind = _SPHERE_PLANE_KINDS[flip.astype(int)]
    feature = np.zeros((len(i), 3), dtype=np.int64)
    feature[:, 0] = np.where(flip, KIND_CODE["plane-sphere"], KIND_CODE["sphere-plane"])
    return ContactSet(i[hit], j[hit], (0.5 * (on_sphere + on_plane))[hit], np.where(flip[:, None], -n, n)[hit],
                      d[hit], kind[hit], feature[hit]), np.flatnonzero(hit)


def _polytopes_on_planes(world, state, i, j, flip, margin):
    """The same for pairs of a polyhedron and a plane: a vertex–face contact at each vertex within the margin."""
    body, plane = np.where(flip, j, i), np.where(flip, i, j)
    n = world.plane_normal[plane]
    vertices = state.x[body][:, None, :] + np.einsum("mij,mvj->mvi", state.R[body], world.vertices[body])
    row, vertex, on_body, on_plane, d = polytope_plane_arrays(vertices, world.vertex_valid[body], state.x[plane], n,
                                                              margin)
    flip = flip[row]
    feature = np.column_stack([np.where(flip, KIND_CODE["face-vertex"], KIND_CODE["vertex-face"]),
                               np.where(flip, 0, vertex), np.where(flip, vertex, 0)]).astype(np.int64)
    return ContactSet(i[row], j[row], 0.5 * (on_body + on_plane), np.where(flip[:, None], -n[row], n[row]), d,
                      _POLYTOPE_PLANE_KINDS[flip.astype(int)], feature), row
