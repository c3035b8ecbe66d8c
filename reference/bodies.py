"""Mass and inertia: the constant model of the bodies (lecture: "berechne m, Schwerpunkt, und J0⁻¹").

The body frame has its origin at the centre of mass, so Σ mᵢ r̄ᵢ = 0, and

    J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ)

is the inertia tensor in body coordinates; in the world it is J(t) = R(t) J0 R(t)ᵀ (see ``state``). For a
solid of uniform density ρ the sum becomes an integral, J0 = ρ ∫ (r̄ᵀ r̄ I − r̄ r̄ᵀ) dV: closed forms for the
box and the sphere, and the exact polyhedral formula for a convex polyhedron
(``polyhedron_mass_properties``).

A static body (the ground plane, a fixed box) is simply a body with inverse mass 0 and inverse inertia 0,
as in Box2D-Lite: the integrators need no special case for it.
"""

from __future__ import annotations

import functools

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "InertiaError",
    "Model",
    "particle_body",
    "box_inertia",
    "sphere_inertia",
    "MassProperties",
    "polyhedron_mass_properties",
    "inertia_from_moments_or_matrix",
    "check_inertia",
]

# Relative tolerance for symmetry and for the triangle inequality of an inertia given by a user:
# inputs are typed to a few digits, so anything within 1e-9 of the bound is accepted as on it.
TOL_INERTIA_INPUT = 1e-9


class InertiaError(ValueError):
    """An inertia tensor that no rigid body can have."""


def particle_body(masses, points):
    """Mass, centre of mass and body inertia of a set of rigidly connected particles, as on the slide.

    m = Σ mᵢ,   x = (1/m) Σ mᵢ xᵢ,   r̄ᵢ = xᵢ − x,   J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ)

    masses : (n,) kg;  points : (n, 3) particle positions in any frame aligned with the body, m.
    Returns (m, x, J0): total mass (kg), centre of mass (3,) in the input frame (m), J0 (3, 3) about it.
    """
    masses = np.asarray(masses, dtype=float)
    points = np.asarray(points, dtype=float)
    m = masses.sum()
    x = (masses[:, None] * points).sum(axis=0) / m
    r = points - x  # r̄ᵢ: so that Σ mᵢ r̄ᵢ = 0
    rr = np.einsum("i,i->", masses, np.einsum("ij,ij->i", r, r))
    J0 = rr * np.eye(3) - np.einsum("i,ij,ik->jk", masses, r, r)
    return m, x, J0


def box_inertia(mass, size):
    """Body inertia of a uniform box with full edge lengths size = (a, b, c), m:  (m/12) diag(b²+c², a²+c², a²+b²)."""
    a, b, c = np.asarray(size, dtype=float)
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def sphere_inertia(mass, radius):
    """Body inertia of a uniform solid sphere:  (2/5) m r² I."""
    return 0.4 * mass * radius**2 * np.eye(3)


class MassProperties(NamedTuple):
    """Volume, centre of mass and body inertia of a uniform solid.

    volume : m³
    com    : (3,) centre of mass, in the frame the solid was given in, m
    J0     : (3, 3) inertia about the centre of mass, axes of that frame, kg m²
    """

    volume: float
    com: np.ndarray
    J0: np.ndarray


# Ĉ = ∫ ξ ξᵀ dξ over the canonical tetrahedron ξ ≥ 0, ξ₁ + ξ₂ + ξ₃ ≤ 1 (volume 1/6):
# ∫ ξ₁² = 1/60 on the diagonal, ∫ ξ₁ ξ₂ = 1/120 off it, i.e. Ĉ = (1/120)(1 1ᵀ + I).
CANONICAL_TETRAHEDRON_SECOND_MOMENT = (np.ones((3, 3)) + np.eye(3)) / 120.0


def polyhedron_mass_properties(polytope_or_points, mass):
    """Volume, centre of mass and J0 of a uniform solid convex polyhedron of total ``mass`` (kg), exactly.

    The solid is cut into tetrahedra (o, a, b, c), one for each triangle (a, b, c) of its boundary (each
    face fanned into triangles, counter-clockwise seen from outside), with o the mean of the vertices.
    With the edge matrix A = [a − o, b − o, c − o] (columns) the tetrahedron is r = o + A ξ over the
    canonical one, dV = det A dξ, so (Tonon 2004, "Explicit exact formulas for the 3-D tetrahedron
    inertia tensor in terms of its vertex coordinates"):

        V_k = det A / 6                                  volume (signed: > 0 for an outward triangle)
        d_k = (a + b + c − 3o) / 4                       its centroid, relative to o
        C_k = ∫_k (r − o)(r − o)ᵀ dV = det A · A Ĉ Aᵀ,   Ĉ = (1/120)(1 1ᵀ + I)

    Summed over the boundary's triangles, with ρ = m / V:

        V = Σ V_k,    x = o + d,   d = Σ V_k d_k / V     (the slide's Schwerpunkt, Σ mᵢ r̄ᵢ = 0)
        C = Σ C_k − V d dᵀ                               second moment about x (parallel axes)
        J0 = ρ (tr C · I − C)                            the slide's J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ)

    polytope_or_points : a ``collision.shapes.Polytope``, or points (n, 3) whose convex hull is the solid
                         (``shapes.polytope_from_points``, which raises ShapeError for points that span no
                         solid), m
    mass               : kg
    Returns MassProperties(volume m³, com (3,) m in the input frame, J0 (3, 3) kg m² about the com).
    """
    from .collision.shapes import Polytope, polytope_from_points  # here: collision/ builds on bodies, not back

    poly = polytope_or_points if isinstance(polytope_or_points, Polytope) else polytope_from_points(polytope_or_points)
    vertices = np.asarray(poly.vertices, dtype=float)
    o = vertices.mean(axis=0)
    triangles = np.array([(f[0], f[k], f[k + 1]) for f in poly.faces for k in range(1, len(f) - 1)])
    A = np.swapaxes(vertices[triangles] - o, 1, 2)  # (T, 3, 3): columns a − o, b − o, c − o
    det_A = np.linalg.det(A)

    V_k = det_A / 6.0
    d_k = A.sum(axis=2) / 4.0  # (a + b + c − 3o) / 4
    C_k = det_A[:, None, None] * A @ CANONICAL_TETRAHEDRON_SECOND_MOMENT @ np.swapaxes(A, 1, 2)

    V = V_k.sum()
    d = (V_k[:, None] * d_k).sum(axis=0) / V
    C = C_k.sum(axis=0) - V * np.outer(d, d)  # about the centre of mass x = o + d
    C = 0.5 * (C + C.T)  # symmetric up to round-off; exactly so
    rho = mass / V
    J0 = rho * (np.trace(C) * np.eye(3) - C)
    return MassProperties(volume=float(V), com=o + d, J0=J0)


def inertia_from_moments_or_matrix(value):
    """A 3×3 inertia from 3 principal moments (a diagonal matrix) or from a 3×3 matrix. Not yet checked."""
    J = np.asarray(value, dtype=float)
    if J.shape == (3,):
        return np.diag(J)
    if J.shape == (3, 3):
        return J.copy()
    raise InertiaError(f"must be 3 principal moments or a 3×3 matrix, got shape {J.shape}")


def check_inertia(J):
    """Raise InertiaError unless J is a physically possible inertia tensor.

    A rigid body's J0 is symmetric positive definite, and its principal moments satisfy the triangle
    inequality I₁ + I₂ ≥ I₃ (for every ordering): Iₓ + I_y = Σ mᵢ (xᵢ² + yᵢ² + 2zᵢ²) ≥ Σ mᵢ (xᵢ² + yᵢ²) = I_z.
    """
    J = np.asarray(J, dtype=float)
    if J.shape != (3, 3):
        raise InertiaError(f"must be 3×3, got shape {J.shape}")
    if not np.all(np.isfinite(J)):
        raise InertiaError("contains NaN or inf")
    scale = np.max(np.abs(J))
    if scale == 0.0:
        raise InertiaError("is zero; it must be symmetric positive definite")
    if np.max(np.abs(J - J.T)) > TOL_INERTIA_INPUT * scale:
        raise InertiaError("is not symmetric")
    I = scale * np.linalg.eigvalsh(0.5 * (J + J.T) / scale)  # scaled: no overflow for huge entries
    if I[0] <= 0.0:
        raise InertiaError(f"is not positive definite (principal moments {_fmt(I)})")
    if I[0] + I[1] < I[2] * (1.0 - TOL_INERTIA_INPUT):
        raise InertiaError(
            f"breaks the triangle inequality I1 + I2 >= I3 (principal moments {_fmt(I)}): no rigid body has it"
        )
    return 0.5 * (J + J.T)


def _fmt(values):
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


@dataclass(frozen=True, eq=False)
class Model:
    """The constant part of a simulation: what the bodies are, never where they are.

    names   : N body names
    m       : (N,) mass, kg (inf for a static body)
    inv_m   : (N,) 1/m, 1/kg (0 for a static body)
    J0      : (N, 3, 3) body-frame inertia about the COM, kg m² (0 for a static body)
    J0_inv  : (N, 3, 3) its inverse (0 for a static body)
    shapes  : N shape descriptions (dicts: "shape" and its dimensions), for collision and drawing
    """

    names: tuple
    m: np.ndarray
    inv_m: np.ndarray
    J0: np.ndarray
    J0_inv: np.ndarray
    shapes: tuple = ()

    @property
    def n(self):
        """Number of bodies N."""
        return len(self.names)

    @property
    def dynamic(self):
        """(N,) bool: which bodies move (inverse mass > 0)."""
        return self.inv_m > 0.0

    @functools.cached_property
    def principal_axes(self):
        """(V, 1/I): principal frames V (N, 3, 3), det V = +1, columns the principal axes in the body frame,
        and the inverse principal moments (N, 3); J0⁻¹ = V diag(1/I) Vᵀ (0 for static bodies). A body whose
        J0 is diagonal (a box, a sphere, any body given in its principal frame) keeps V = I and its own axis
        order; the others take eigh's. Computed once: the model is constant."""
        inv_I, V = np.linalg.eigh(self.J0_inv)
        V = V * np.sign(np.linalg.det(V))[:, None, None]
        diagonal = self._diagonal_inertia
        V = np.where(diagonal[:, None, None], np.eye(3), V)
        inv_I = np.where(diagonal[:, None], np.diagonal(self.J0_inv, axis1=1, axis2=2), inv_I)
        for arr in (V, inv_I):
            arr.setflags(write=False)
        return V, inv_I

    @functools.cached_property
    def _diagonal_inertia(self):
        """(N,) bool: J0⁻¹ (hence J0) is diagonal: the body frame is principal."""
        return np.all((self.J0_inv == 0.0) | np.eye(3, dtype=bool), axis=(1, 2))

    @functools.cached_property
    def frames_principal(self):
        """True if every body frame is principal: J0 (and J0⁻¹) diagonal for all bodies, so V = I."""
        return bool(np.all(self._diagonal_inertia))

    def body_rate(self, Lambda):
        """ω_b = J0⁻¹ Λ: body-frame angular velocities from body-frame angular momenta Λ = Rᵀ L, (N, 3).

        When every body frame is principal, J0⁻¹ is diagonal and the product is one multiplication.
        """
        if self.frames_principal:
            return np.diagonal(self.J0_inv, axis1=1, axis2=2) * Lambda
        return np.einsum("nij,nj->ni", self.J0_inv, Lambda)

    def subset(self, idx):
        """The model of the bodies idx (M,) (indices, in that order; or an (N,) bool mask): every per-body
        field's rows idx, read-only as in ``from_bodies``. Body i of the subset is body idx[i] here."""
        idx = np.asarray(idx)
        idx = np.flatnonzero(idx) if idx.dtype == bool else idx.astype(int, copy=False).reshape(-1)
        arrays = [a[idx] for a in (self.m, self.inv_m, self.J0, self.J0_inv)]
        for arr in arrays:
            arr.setflags(write=False)
        shapes = tuple(self.shapes[i] for i in idx) if self.shapes else ()
        return Model(tuple(self.names[i] for i in idx), *arrays, shapes)

    @classmethod
    def from_bodies(cls, names, masses, inertias, shapes=(), static=None):
        """Build a model; a body with ``static[i]`` true gets inverse mass and inverse inertia 0."""
        n = len(names)
        static = np.zeros(n, bool) if static is None else np.asarray(static, bool)
        m = np.array([np.inf if s else float(mi) for mi, s in zip(masses, static)], dtype=float)
        inv_m = np.where(static, 0.0, 1.0 / np.where(static, 1.0, m))
        J0 = np.zeros((n, 3, 3))
        J0_inv = np.zeros((n, 3, 3))
        for i, (J, s) in enumerate(zip(inertias, static)):
            if not s:
                J0[i] = J
                J0_inv[i] = np.linalg.inv(J)
                J0_inv[i] = 0.5 * (J0_inv[i] + J0_inv[i].T)
        for arr in (m, inv_m, J0, J0_inv):
            arr.setflags(write=False)
        return cls(tuple(names), m, inv_m, J0, J0_inv, tuple(shapes))
