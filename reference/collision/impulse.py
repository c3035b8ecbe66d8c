"""The collision impulse (lecture, steps 4–6: "Kollisionsart bestimmen", "Δp bestimmen", "neue Geschwindigkeiten").

Two bodies A and B touch at the contact point; n is the unit contact normal, pointing from B to A.
Seen from each body's centre of mass the contact point is r_a = x_contact − x_a and r_b = x_contact − x_b.

    ẋ     = v + ω × r                              velocity of a body point (lecture: ẋᵢ = ω × rᵢ + v)
    v_rel = n · (ẋa − ẋb)                           > 0 separating, < 0 colliding, ≈ 0 resting
    w     = 1/m + (r × n)ᵀ J⁻¹ (r × n)              change of ẋ·n per unit impulse along n
    Δp    = −(1 + ε) v_rel⁻ / (wa + wb)             so that v_rel⁺ = −ε v_rel⁻
    A gets +Δp n, B gets −Δp n:   p ← p ± Δp n,   L ← L + r × (±Δp n)

The slide writes Δp = (1 + ε) v_rel⁻ / (wb − wa); that is wrong (B receives −Δp n, so both bodies' w add),
see ``derivations.impulse_magnitude`` and docs/errata.md.

A static body has 1/m = 0 and J⁻¹ = 0: its w is 0 and its velocities v = p/m, ω = J⁻¹L stay 0 whatever
impulse it receives, so nothing here needs a special case for it (as ``invMass == 0`` in Box2D-Lite).

All functions broadcast over leading axes: vectors are (..., 3), matrices (..., 3, 3), scalars (...).
Units: m, s, kg; impulses in N s = kg m/s.
"""

from __future__ import annotations

import numpy as np

from ..algebra import cross

__all__ = [
    "point_velocity",
    "relative_velocity",
    "classify",
    "effective_inverse_mass",
    "impulse_magnitude",
    "apply_impulse",
    "energy_change",
    "SEPARATING",
    "COLLIDING",
    "RESTING",
]

SEPARATING = "separating"  # v_rel > tol:  "Kontakt löst sich auf"
COLLIDING = "colliding"  # v_rel < −tol: "colliding contact"
RESTING = "resting"  # |v_rel| ≤ tol: "resting contact"


def point_velocity(v, omega, r):
    """ẋ = v + ω × r: world velocity of the body point at offset r from the centre of mass.

    v : (..., 3) COM velocity, m/s;  omega : (..., 3) angular velocity, rad/s;  r : (..., 3) offset, m
    -> (..., 3) m/s
    """
    return np.asarray(v, dtype=float) + cross(omega, r)


def relative_velocity(n, va, wa_omega, ra, vb, wb_omega, rb):
    """v_rel = n · (ẋa − ẋb) with ẋa = va + ωa × ra, ẋb = vb + ωb × rb.

    n : (..., 3) unit normal from B to A.  va, vb : COM velocities; wa_omega, wb_omega : angular
    velocities (rad/s, world); ra, rb : contact point relative to each COM. -> (...) m/s; negative when
    the bodies approach each other at the contact.
    """
    xa_dot = point_velocity(va, wa_omega, ra)
    xb_dot = point_velocity(vb, wb_omega, rb)
    return np.einsum("...i,...i->...", np.asarray(n, dtype=float), xa_dot - xb_dot)


def classify(v_rel, tol):
    """"separating" if v_rel > tol, "colliding" if v_rel < −tol, else "resting".

    v_rel : float or (...) m/s;  tol : ≥ 0, m/s.  A scalar gives a str, an array an array of str.
    """
    v_rel = np.asarray(v_rel, dtype=float)
    kind = np.where(v_rel > tol, SEPARATING, np.where(v_rel < -tol, COLLIDING, RESTING))
    return str(kind) if kind.ndim == 0 else kind


def effective_inverse_mass(inv_m, J_inv, r, n):
    """w = 1/m + (r × n)ᵀ J⁻¹ (r × n): the change of ẋ·n at the contact per unit impulse along n.

    The slide's derivation: Δv = Δp n/m, Δω = J⁻¹ (r × Δp n), and
    (Δω × r + Δv)·n = Δp ((J⁻¹(r×n)) × r · n + 1/m) = Δp ((r × n)ᵀ J⁻¹ (r × n) + 1/m)
    by the triple product and the symmetry of J⁻¹.

    inv_m : (...) 1/kg (0: static);  J_inv : (..., 3, 3) world inverse inertia, 1/(kg m²) (0: static);
    r : (..., 3) contact point relative to the COM, m;  n : (..., 3) unit normal.  -> (...) 1/kg
    """
    rn = cross(r, n)  # r × n
    return np.asarray(inv_m, dtype=float) + np.einsum("...i,...ij,...j->...", rn, J_inv, rn)


def impulse_magnitude(v_rel, restitution, wa, wb):
    """Δp = −(1 + ε) v_rel⁻ / (wa + wb), from v_rel⁺ = v_rel⁻ + Δp (wa + wb) = −ε v_rel⁻.

    v_rel : (...) pre-impact relative normal velocity, m/s (negative when colliding);
    restitution : ε in [0, 1];  wa, wb : (...) effective inverse masses, 1/kg.
    -> (...) N s, ≥ 0 for a colliding contact. Two static bodies (wa + wb = 0) cannot be pushed apart:
    their impulse is 0.
    """
    v_rel = np.asarray(v_rel, dtype=float)
    w = np.asarray(wa, dtype=float) + np.asarray(wb, dtype=float)
    movable = w > 0.0
    dp = np.where(movable, -(1.0 + restitution) * v_rel / np.where(movable, w, 1.0), 0.0)
    return float(dp) if dp.ndim == 0 else dp


def apply_impulse(p_a, L_a, p_b, L_b, r_a, r_b, n, dp):
    """The momenta after the impulse: A gets +Δp n at r_a, B gets −Δp n at r_b.

    ::

        p_a ← p_a + Δp n,    L_a ← L_a + r_a × (Δp n)
        p_b ← p_b − Δp n,    L_b ← L_b − r_b × (Δp n)

    (so v⁺ = v⁻ ± Δp n/m and ω⁺ = ω⁻ ± J⁻¹(r × Δp n), the slide's step 6).
    p, L : (..., 3) linear and angular momentum (about the COM), world;  r_a, r_b : (..., 3) m;
    n : (..., 3) unit normal from B to A;  dp : (...) N s.  Returns new (p_a, L_a, p_b, L_b); the inputs
    are not modified. A static body's p and L take up the reaction (so the totals balance exactly), but
    its velocities v = p/m = 0 and ω = J⁻¹L = 0 do not change.
    """
    impulse = np.asarray(dp, dtype=float)[..., None] * np.asarray(n, dtype=float)  # Δp n
    return (
        np.asarray(p_a, dtype=float) + impulse,
        np.asarray(L_a, dtype=float) + cross(r_a, impulse),
        np.asarray(p_b, dtype=float) - impulse,
        np.asarray(L_b, dtype=float) - cross(r_b, impulse),
    )


def energy_change(v_rel, restitution, wa, wb):
    """ΔT = −(1 − ε²) (v_rel⁻)² / (2 (wa + wb)) ≤ 0: the kinetic energy the impulse takes out, J.

    (0 for ε = 1, the fully elastic impact; all of the normal relative motion's energy for ε = 0.)
    v_rel : (...) m/s;  restitution : ε;  wa, wb : (...) 1/kg.  -> (...) J
    """
    v_rel = np.asarray(v_rel, dtype=float)
    w = np.asarray(wa, dtype=float) + np.asarray(wb, dtype=float)
    movable = w > 0.0
    dT = np.where(movable, -(1.0 - restitution**2) * v_rel**2 / (2.0 * np.where(movable, w, 1.0)), 0.0)
    return float(dT) if dT.ndim == 0 else dT
