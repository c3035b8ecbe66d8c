"""The inertia in world coordinates: J(t) = R J0 Rᵀ, and J⁻¹ = R J0⁻¹ Rᵀ, for every rotation R.

Slide "Die effiziente Berechnung des Trägheitstensors J(t)": J changes with time because the particles
move, rᵢ(t) = R(t) r̄ᵢ; but it need not be summed again each step:

    J(t) = Σ mᵢ (rᵢᵀ rᵢ I − rᵢ rᵢᵀ)
         = Σ mᵢ ((R r̄ᵢ)ᵀ(R r̄ᵢ) I − (R r̄ᵢ)(R r̄ᵢ)ᵀ)
         = Σ mᵢ (r̄ᵢᵀ RᵀR r̄ᵢ I − R r̄ᵢ r̄ᵢᵀ Rᵀ)
         = Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − R r̄ᵢ r̄ᵢᵀ Rᵀ)                      (RᵀR = I)
         = Σ mᵢ (R Rᵀ r̄ᵢᵀ r̄ᵢ I − R r̄ᵢ r̄ᵢᵀ Rᵀ)                  (R Rᵀ = I)
         = Σ mᵢ (R r̄ᵢᵀ r̄ᵢ I Rᵀ − R r̄ᵢ r̄ᵢᵀ Rᵀ)
         = R (Σ mᵢ (r̄ᵢᵀ r̄ᵢ I − r̄ᵢ r̄ᵢᵀ)) Rᵀ = R J0 Rᵀ.

The inverse follows from R⁻¹ = Rᵀ: (R J0 Rᵀ)(R J0⁻¹ Rᵀ) = R J0 (RᵀR) J0⁻¹ Rᵀ = I. Both lines use that R
is orthogonal; for the drifted R of an explicit Euler step, R J0⁻¹ Rᵀ is *not* the inverse of R J0 Rᵀ
(``euler_rotation_drift``).

"For every rotation": the chain is checked for a general matrix R, and the only steps that need R to be
a rotation are shown to differ by multiples of RᵀR − I and RRᵀ − I; these vanish for R = R(q), a rational
function of a quaternion q ≠ 0 (``_common.quaternion_rotation``) that reaches every rotation.

Cross-check: ``reference.state.inertia_world`` and ``inverse_inertia_world`` against the lambdified
R J0 Rᵀ and R J0⁻¹ Rᵀ at random rotations and anisotropic inertias, and their product against I.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "inertia_transform"
TOPIC = "Die effiziente Berechnung des Trägheitstensors J(t)"
STATEMENT = r"""
J(t) = \sum_i m_i\big((R\bar r_i)^{\mathsf T}(R\bar r_i)\,I - (R\bar r_i)(R\bar r_i)^{\mathsf T}\big) = R\,J_0\,R^{\mathsf T},
\qquad J^{-1} = R\,J_0^{-1}R^{\mathsf T}\quad\forall R\in SO(3)
"""
PROOF = r"""
(a) R = R(q) rational in a quaternion: RᵀR − I and RRᵀ − I cancel to zero, so every rotation is orthogonal.
(b) For one particle (m, r̄ general) and a general matrix R, each line of the slide's chain minus the next
is zero, except the two steps that use orthogonality: their differences are exactly
m r̄ᵀ(RᵀR − I)r̄ · I and −m r̄ᵀr̄ (RRᵀ − I), zero by (a). So J(t) = R J0 Rᵀ.
(c) For a general symmetric J0 (six symbols), J0 · adj(J0)/det(J0) = I; in matrix algebra
(R J0 Rᵀ)(R J0⁻¹ Rᵀ) = R J0 (RᵀR) J0⁻¹ Rᵀ rewrites to I by RᵀR = I, J0 J0⁻¹ = I, RRᵀ = I.
Cross-check: at 20 random rotations and anisotropic J0, `inertia_world(R, J0)` and
`inverse_inertia_world(R, inv(J0))` equal the lambdified R J0 Rᵀ, R J0⁻¹ Rᵀ, and multiply to I; also
vectorised over 4 bodies.
"""
ERRATUM = None


def prove():
    I = sp.eye(3)
    # (a) every rotation is orthogonal: R(q)ᵀR(q) = R(q)R(q)ᵀ = I identically in the quaternion q
    Rq, _ = c.quaternion_rotation()
    orthogonal = c.is_zero(Rq.T * Rq - I) and c.is_zero(Rq * Rq.T - I)

    # (b) the slide's chain for one particle (J is a sum of such terms), with a general matrix R.
    # Each step is an identity of polynomials; the two steps that need R to be a rotation are checked
    # as "difference = a multiple of (RᵀR − I) or (RRᵀ − I)", which vanishes by (a).
    R, m, rbar = c.matrix("R"), sp.Symbol("m", positive=True), c.vector("rbar")
    r = R * rbar  # rᵢ = R r̄ᵢ
    s = c.dot(rbar, rbar)  # r̄ᵢᵀ r̄ᵢ
    RtR_minus_I, RRt_minus_I = R.T * R - I, R * R.T - I
    lines = [  # (line, what the step to the next line uses: a matrix that is 0 for a rotation)
        (m * (c.dot(r, r) * I - r * r.T), sp.zeros(3, 3)),
        (m * (((R * rbar).T * (R * rbar))[0, 0] * I - (R * rbar) * (R * rbar).T), sp.zeros(3, 3)),
        (
            m * ((rbar.T * R.T * R * rbar)[0, 0] * I - R * rbar * rbar.T * R.T),
            m * (rbar.T * RtR_minus_I * rbar)[0, 0] * I,
        ),
        (m * (s * I - R * rbar * rbar.T * R.T), -m * s * RRt_minus_I),
        (m * (R * R.T * s - R * rbar * rbar.T * R.T), sp.zeros(3, 3)),
        (m * (R * (s * I) * R.T - R * rbar * rbar.T * R.T), sp.zeros(3, 3)),
        (R * (m * (s * I - rbar * rbar.T)) * R.T, None),
    ]
    chain = all(c.is_zero(a - b - uses) for (a, uses), (b, _) in zip(lines, lines[1:]))

    # (c) the inverse: J0 · adj(J0)/det(J0) = I, and in matrix algebra (noncommuting symbols)
    # (R J0 Rᵀ)(R J0⁻¹ Rᵀ) = R J0 (RᵀR) J0⁻¹ Rᵀ → R J0 J0⁻¹ Rᵀ → R Rᵀ → I
    J0 = c.symmetric("J")
    inverse_body = c.is_zero(J0 * (J0.adjugate() / J0.det()) - I)
    Rs, Js, Ks = (sp.MatrixSymbol(name, 3, 3) for name in ("R", "J_0", "K_0"))
    Id = sp.Identity(3)
    product = (Rs * Js * Rs.T) * (Rs * Ks * Rs.T)
    reduced = product.subs(Rs.T * Rs, Id).subs(Js * Ks, Id).subs(Rs * Rs.T, Id)
    inverse_world = reduced == Id
    return orthogonal and chain and inverse_body and inverse_world


def cross_check(inertia_world=None, inverse_inertia_world=None, samples=20, seed=116):
    """``inertia_world``/``inverse_inertia_world`` (default: ``reference.state``) against R J0 Rᵀ, R J0⁻¹ Rᵀ."""
    from reference import state as st

    inertia_world = inertia_world or st.inertia_world
    inverse_inertia_world = inverse_inertia_world or st.inverse_inertia_world
    R, J0 = c.matrix("R"), c.matrix("J")
    f = sp.lambdify([R.tolist(), J0.tolist()], R * J0 * R.T, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        Rv, J = c.random_rotation(gen), c.anisotropic_inertia(gen)
        J_inv = np.linalg.inv(J)
        Jw, Jw_inv = inertia_world(Rv, J), inverse_inertia_world(Rv, J_inv)
        if not (
            c.close(Jw, np.array(f(Rv, J), dtype=float))
            and c.close(Jw_inv, np.array(f(Rv, J_inv), dtype=float))
            and c.close(Jw @ Jw_inv, np.eye(3), rtol=1e-9, atol=1e-9)
        ):
            return False
    Rs = c.random_rotation(gen, 4)
    Js = np.array([c.anisotropic_inertia(gen) for _ in range(4)])
    return c.close(inertia_world(Rs, Js), np.array([f(a, b) for a, b in zip(Rs, Js)], dtype=float))


def derive():
    return c.timed(globals(), prove, cross_check)
