"""Mass and inertia: the constant model of the bodies (lecture: "berechne m, Schwerpunkt, und J0⁻¹").

The body frame has its origin at the centre of mass, so Σ mᵢ r̄ᵢ = 0, and

    J0 = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ)

is the inertia tensor in body coordinates; in the world it is J(t) = R(t) J0 R(t)ᵀ (see ``state``).

A static body (the ground plane, a fixed box) is simply a body with inverse mass 0 and inverse inertia 0,
as in Box2D-Lite: the integrators need no special case for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "InertiaError",
    "Model",
    "particle_body",
    "box_inertia",
    "sphere_inertia",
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
