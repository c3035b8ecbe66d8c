"""The contact space: K contacts among N bodies, and the linear algebra that maps body velocities to contact
velocities and contact impulses back to the bodies. The frictionless response (``response.py``) and
friction (``friction.py``) both work in it; neither needs the other for it.

Notation. Body velocities u = (v, ω) per body, (N, 6); the generalised mass M = diag(m I, J) per body,
J = R J0 Rᵀ (static bodies: M⁻¹ = 0). Contact k joins body a_k and b_k at the world point c_k with the unit
normal n_k from b_k to a_k; r = c − x from each body's centre of mass. Along any unit direction d at the
contact, the relative velocity of the two body points is a row of the contact Jacobian:

    d·(v_a + ω_a × r_a − v_b − ω_b × r_b) = G_k,d u,
    G_k,d = [ dᵀ, (r_a × d)ᵀ ]  at body a,   [ −dᵀ, −(r_b × d)ᵀ ]  at body b,   0 elsewhere

(``jacobian``). Two forms: the normal one, d = n (one row per contact: v_rel = G u, the slide's v_rel,
``contact_jacobian``), and the frame one, d = n, t1, t2 with (n, t1, t2) orthonormal (``tangent_basis``,
``contact_frames``; three rows per contact: (v_n, v_t) = G u, ``frame_jacobian``). Impulses λ along the
same rows change the velocities by Δu = M⁻¹ Gᵀ λ, so the contact velocities change by W λ with the
Delassus matrix

    W = G M⁻¹ Gᵀ      (for one contact and d = n: W = wa + wb, the slide's denominator; ``delassus``)

or, factored through the mass roots (``mass_roots``), W = Aᵀ A with A = M^(−½) Gᵀ. The impulses' effect on
the momenta is their wrench on each body: Σ ±Λ and Σ ±r × Λ about the COM (``wrench_of``,
``vector_wrench``). Contacts joined through moving bodies form an island (``islands``): W is block
diagonal in them, so each island is a problem of its own.

Arrays: a, b (K,) body indices; points (K, 3) m; normals (K, 3) unit; u (N, 6) m/s and rad/s; G in the
shapes each builder states; impulses N s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..algebra import cross
from .impulse import relative_velocity

__all__ = [
    "ContactPoint",
    "ContactSet",
    "body_velocities",
    "normal_speeds",
    "relative_velocities",
    "tangent_basis",
    "island_of",
    "contact_frames",
    "jacobian",
    "contact_jacobian",
    "frame_jacobian",
    "mass_roots",
    "delassus",
    "islands",
    "wrench_of",
    "vector_wrench",
    "pair_keys",
    "member",
    "distinct",
    "NO_FEATURE",
    "among",
]

# ``feature`` of a contact whose features are not known (a ContactPoint made by hand)
NO_FEATURE = (-1, -1, -1)


@dataclass(frozen=True)
class ContactPoint:
    """One contact of the response: bodies a and b (indices), world point c, unit normal n from b to a;
    feature = (kind, feature of a, feature of b) as numbers (``narrow_phase.KINDS``, ``feature_number``):
    the same contact at another instant has the same pair and feature."""

    a: int
    b: int
    point: np.ndarray
    normal: np.ndarray
    distance: float = 0.0
    kind: str = ""
    feature: tuple = NO_FEATURE


@dataclass(frozen=True, eq=False)
class ContactSet:
    """K contacts as arrays, the form the response computes with; also a sequence of ContactPoint.

    a, b : (K,) body indices;  point : (K, 3) world points, m;  normal : (K, 3) unit normals from b to a;
    distance : (K,) signed gaps, m;  kind : (K,) object array of kind names;  feature : (K, 3) int, the
    (kind, feature of a, feature of b) of each (``ContactPoint.feature``).

    ``contacts[k]`` is the k-th ContactPoint; an index array, a mask or a slice gives a ContactSet of those.
    """

    a: np.ndarray
    b: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    distance: np.ndarray
    kind: np.ndarray
    feature: np.ndarray = None

    def __post_init__(self):
        if self.feature is None:
            object.__setattr__(self, "feature", np.full((len(self.a), 3), -1, dtype=np.int64))

    @classmethod
    def of(cls, contacts):
        """A ContactSet of a ContactSet (itself) or of any sequence of ContactPoint."""
        if isinstance(contacts, cls):
            return contacts
        contacts = list(contacts)
        return cls(np.array([c.a for c in contacts], dtype=int), np.array([c.b for c in contacts], dtype=int),
                   np.array([c.point for c in contacts], dtype=float).reshape(-1, 3),
                   np.array([c.normal for c in contacts], dtype=float).reshape(-1, 3),
                   np.array([c.distance for c in contacts], dtype=float),
                   np.array([c.kind for c in contacts], dtype=object),
                   np.array([c.feature for c in contacts], dtype=np.int64).reshape(-1, 3))

    @classmethod
    def concatenate(cls, sets):
        sets = [cls.of(s) for s in sets]
        if not sets:
            return cls.of([])
        return cls(*(np.concatenate([getattr(s, f) for s in sets]) for f in
                     ("a", "b", "point", "normal", "distance", "kind", "feature")))

    def __len__(self):
        return len(self.a)

    def __getitem__(self, k):
        if isinstance(k, (int, np.integer)):
            return ContactPoint(int(self.a[k]), int(self.b[k]), self.point[k], self.normal[k],
                                float(self.distance[k]), str(self.kind[k]), tuple(self.feature[k].tolist()))
        return ContactSet(self.a[k], self.b[k], self.point[k], self.normal[k], self.distance[k], self.kind[k],
                          self.feature[k])

    def rows(self):
        """(K, 5) int: (a, b, kind, feature of a, feature of b) of each contact, what identifies it over time."""
        return np.column_stack([self.a, self.b, self.feature]).astype(np.int64).reshape(-1, 5)

    def __iter__(self):
        return (self[k] for k in range(len(self)))


def body_velocities(model, state):
    """u = (v, ω) per body, (N, 6): v = p/m, ω = J⁻¹L (0 for static bodies)."""
    return np.concatenate([state.v(model), state.omega(model)], axis=1)


def normal_speeds(state, contacts, u):
    """G u without forming G: v_rel,k = n·(v_a + ω_a × r_a − v_b − ω_b × r_b) for body velocities u (N, 6).
    (K,) m/s."""
    s = ContactSet.of(contacts)
    return relative_velocity(s.normal, u[s.a, :3], u[s.a, 3:], s.point - state.x[s.a],
                             u[s.b, :3], u[s.b, 3:], s.point - state.x[s.b])


def relative_velocities(model, state, contacts):
    """v_rel (K,) = n·(ẋa − ẋb) at each contact, m/s; negative when approaching."""
    if not len(contacts):
        return np.zeros(0)
    return normal_speeds(state, contacts, body_velocities(model, state))


def tangent_basis(n):
    """t1, t2 (K, 3) each: unit tangents with (n, t1, t2) a right-handed orthonormal frame.

    t1 = (n × e)/|n × e| for the coordinate axis e least aligned with n, t2 = n × t1.
    """
    n = np.atleast_2d(np.asarray(n, dtype=float))
    e = np.zeros_like(n)
    e[np.arange(len(n)), np.argmin(np.abs(n), axis=1)] = 1.0
    t1 = cross(n, e)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, cross(n, t1)


def contact_frames(contacts):
    """(K, 3, 3): the rows n, t1, t2 of each contact's frame (``tangent_basis``)."""
    n = ContactSet.of(contacts).normal
    t1, t2 = tangent_basis(n)
    return np.stack([n, t1, t2], axis=1)


def jacobian(state, contacts, directions, column_a, column_b, n_columns):
    """G (K, D, C, 6): the rows of the contact velocities along D unit directions d per contact,

        d·(ẋa − ẋb) at c_k = Σ_c G[k, d, c] · u_c,
        G[k, d] = [dᵀ, (r_a × d)ᵀ] in column column_a[k],  −[dᵀ, (r_b × d)ᵀ] in column column_b[k]

    directions : (K, D, 3): D = 1 the normals (``contact_jacobian``), D = 3 the frames (``frame_jacobian``)
    column_a, column_b : (K,) the column of each contact's body a and b among C = n_columns; a column of
        n_columns or more means the body has none (static, or outside the problem): it gets no entries.
    """
    s = ContactSet.of(contacts)
    directions = np.asarray(directions, dtype=float)
    G = np.zeros((len(s), directions.shape[1], n_columns, 6))
    for body, column, sign in ((s.a, column_a, 1.0), (s.b, column_b, -1.0)):
        k = np.flatnonzero(column < n_columns)
        r = s.point[k] - state.x[body[k]]  # r = c − x
        G[k, :, column[k], :3] = sign * directions[k]  # ±d
        G[k, :, column[k], 3:] = sign * cross(r[:, None, :], directions[k])  # ±(r × d)
    return G


def contact_jacobian(state, contacts, n_bodies):
    """G (K, N, 6), the normal form: v_rel,k = Σ_bodies G[k, i] · u_i, G_k = [n, r_a × n] at a and
    −[n, r_b × n] at b."""
    s = ContactSet.of(contacts)
    return jacobian(state, s, s.normal[:, None, :], s.a, s.b, n_bodies)[:, 0]


def frame_jacobian(state, contacts, n_bodies, frames=None):
    """G (K, 3, N, 6), the frame form: v_k,d = Σ_i G[k, d, i] · u_i for d = n, t1, t2; rows [d, r_a × d] at a,
    −[d, r_b × d] at b. frames : (K, 3, 3) rows n, t1, t2 (default ``contact_frames``)."""
    s = ContactSet.of(contacts)
    frames = contact_frames(s) if frames is None else frames
    return jacobian(state, s, frames, s.a, s.b, n_bodies)


def mass_roots(model, state, bodies):
    """M^(½) and M^(−½) blocks (B, 6, 6) for the listed (moving) bodies: diag(√m I, J^(½)), J^(½) = R J0^(½) Rᵀ
    = Q diag(√I) Qᵀ with Q = R V the principal axes in the world (``Model.principal_axes``)."""
    V, inv_I = model.principal_axes
    Q = state.R[bodies] @ V[bodies]
    sqrt_m = np.sqrt(model.m[bodies])[:, None, None]
    root = np.zeros((len(bodies), 6, 6))
    inv_root = np.zeros((len(bodies), 6, 6))
    root[:, :3, :3] = sqrt_m * np.eye(3)
    inv_root[:, :3, :3] = np.eye(3) / sqrt_m
    root[:, 3:, 3:] = np.einsum("bij,bj,bkj->bik", Q, 1.0 / np.sqrt(inv_I[bodies]), Q)
    inv_root[:, 3:, 3:] = np.einsum("bij,bj,bkj->bik", Q, np.sqrt(inv_I[bodies]), Q)
    return root, inv_root


def delassus(model, state, G):
    """W = G M⁻¹ Gᵀ (3K, 3K) from G (K, 3, N, 6): M⁻¹ = diag(1/m I, J⁻¹) per body, 0 for static bodies."""
    K, _, N, _ = G.shape
    Minv = np.zeros((N, 6, 6))
    Minv[:, :3, :3] = model.inv_m[:, None, None] * np.eye(3)
    Minv[:, 3:, 3:] = state.J_inv(model)
    Minv[~model.dynamic] = 0.0
    Gf = G.reshape(3 * K, N, 6)
    GM = np.einsum("aij,ijk->aik", Gf, Minv)  # G M⁻¹, body by body
    return GM.reshape(3 * K, 6 * N) @ Gf.reshape(3 * K, 6 * N).T  # one matrix product (BLAS)


def islands(model, contacts):
    """(K,) the island of each contact: contacts joined through moving bodies share one (a static body joins
    nothing, so boxes on one ground are separate islands); −1 for a contact between two static bodies.

    The contact problem splits over islands (W = G M⁻¹ Gᵀ is block diagonal in them), so each is solved
    on its own: the same λ and u⁺ as one solve over all, at the cost of the islands, not of their product.
    """
    s = ContactSet.of(contacts)
    return island_of(model.dynamic, s.a, s.b)


def island_of(dynamic, a, b):
    """(K,) the island of each link between bodies a[k] and b[k] (contacts, or the rows of held contacts),
    with ``dynamic`` (N,) the bodies that move: as ``islands``."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    dyn = dynamic
    both = dyn[a] & dyn[b]
    if not np.any(both):  # every contact joins one moving body to a static one: that body is its island
        return np.where(dyn[a], a, np.where(dyn[b], b, -1))
    graph = coo_matrix((np.ones(int(both.sum())), (a[both], b[both])), shape=(len(dyn), len(dyn)))
    _, label = connected_components(graph, directed=False)
    return np.where(dyn[a], label[a], np.where(dyn[b], label[b], -1))


def wrench_of(state, contacts, lam, n_bodies):
    """The total impulse and its moment about each COM, (N, 3) and (N, 3): Σ ±λ n, Σ ±r × λ n."""
    n = ContactSet.of(contacts).normal
    return vector_wrench(state, contacts, np.asarray(lam, dtype=float)[:, None] * n, n_bodies)


def vector_wrench(state, contacts, impulse, n_bodies):
    """The same for impulse vectors Λ (K, 3) that A receives (B the opposite), normal and tangential alike:
    Σ ±Λ_k per body and Σ ±r × Λ_k about its COM."""
    s = ContactSet.of(contacts)
    a, b, points = s.a, s.b, s.point
    impulse = np.asarray(impulse, dtype=float).reshape(-1, 3)
    P = _sum_per_body(a, impulse, n_bodies) - _sum_per_body(b, impulse, n_bodies)
    H = (_sum_per_body(a, cross(points - state.x[a], impulse), n_bodies)
         - _sum_per_body(b, cross(points - state.x[b], impulse), n_bodies))
    return P, H


def _sum_per_body(body, vectors, n_bodies):
    """Σ_k vectors[k] over the k with body[k] = i, for each body i: (N, 3)."""
    return np.stack([np.bincount(body, weights=vectors[:, c], minlength=n_bodies) for c in range(3)], axis=1)


# --- the identity of pairs across steps -----------------------------------------------------------------

def among(rows, table):
    """(K,) bool: is rows[k] ((K, 5) of ``ContactSet.rows``) one of the rows of ``table`` ((L, 5))? The same
    contact as one of table's: the same bodies, kind and features."""
    rows, table = np.asarray(rows, dtype=np.int64).reshape(-1, 5), np.asarray(table, dtype=np.int64).reshape(-1, 5)
    if not len(rows) or not len(table):
        return np.zeros(len(rows), dtype=bool)
    span = np.maximum(rows.max(axis=0), table.max(axis=0)) + 2  # each column in 0 … span − 1 after + 1
    return np.isin(np.ravel_multi_index((rows + 1).T, span), np.ravel_multi_index((table + 1).T, span))


def pair_keys(a, b, n_bodies):
    """One integer per unordered body pair (arrays a, b): min·N + max."""
    return np.minimum(a, b) * n_bodies + np.maximum(a, b)


def member(keys, table):
    """(K,) bool: keys[k] in the sorted array ``table``."""
    at = np.minimum(np.searchsorted(table, keys), max(len(table) - 1, 0))
    return table[at] == keys if len(table) else np.zeros(len(keys), dtype=bool)


def distinct(sorted_keys):
    """The distinct values of a sorted key array."""
    return sorted_keys[np.concatenate([[True], sorted_keys[1:] != sorted_keys[:-1]])] if len(sorted_keys) else sorted_keys
