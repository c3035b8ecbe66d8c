"""The equations of motion: ṡ = (ẋ, Ṙ, ṗ, L̇) = (p/m, (J⁻¹L)× R, f, τ).

Slide "Die Bewegungsgleichungen": with the state s = (x, R, p, L),

    ṡ = (ẋ, Ṙ, ṗ, L̇) = (m⁻¹ p,  ω× R,  f,  τ) = (m⁻¹ p,  (J⁻¹ L)× R,  f,  τ).

Each component is an earlier derivation: ẋ = v = p/m (``linear_momentum``), Ṙ = [ω]× R
(``rotation_derivative``), ṗ = f, L̇ = τ (``linear_momentum``, ``angular_momentum``); and ω = J⁻¹ L because
L = J ω (``inertia_tensor``) with J = R J0 Rᵀ invertible, J⁻¹ = R J0⁻¹ Rᵀ (``inertia_transform``).

Proven here: for every rotation R = R(q) and every symmetric invertible J0, ω = R J0⁻¹ Rᵀ L solves
J ω = L, so [J⁻¹L]× R = [ω]× R; and the body-frame form of the same equation,
[R ω̄]× = R [ω̄]× Rᵀ, so Ṙ = R [ω̄]× with ω̄ = Rᵀ ω = J0⁻¹ Rᵀ L.

Cross-check: ``reference.dynamics.derivative`` against all four lambdified components at random states
of several bodies, one of them static (1/m = 0, J0⁻¹ = 0: it must not move).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "state_derivative"
TOPIC = "Die Bewegungsgleichungen"
STATEMENT = r"""
\dot s = \frac{d}{dt}\begin{pmatrix}x\\R\\p\\L\end{pmatrix}
= \begin{pmatrix} m^{-1}p\\ (J^{-1}L)_\times R\\ f\\ \tau\end{pmatrix},\quad
J^{-1} = R J_0^{-1}R^{\mathsf T}:\;\; J\,(J^{-1}L) = L,\;\; [R\bar\omega]_\times = R[\bar\omega]_\times R^{\mathsf T}
"""
PROOF = r"""
The components are the earlier derivations. What is left to prove: (R J0 Rᵀ)(R J0⁻¹ Rᵀ L) rewrites to L in
matrix algebra by RᵀR = I, J0 J0⁻¹ = I, RRᵀ = I (proven in `inertia_transform`), so ω = J⁻¹L; and
[R ω̄]× = R[ω̄]×Rᵀ for every rotation R = Q/|q|² — the polynomial identity Q[ω̄]×Qᵀ − |q|²[Qω̄]× = 0 (the
cross product commutes with rotations: R(a × b) = Ra × Rb).
Cross-check: 20 random states of 4 bodies (anisotropic inertias, one static), random f, τ:
`derivative(model, state, f, τ)` equals (p/m, [R J0⁻¹ Rᵀ L]× R, f, τ) lambdified, and the static body has
ẋ = 0, Ṙ = 0.
"""
ERRATUM = None


def prove():
    # ω = J⁻¹L solves Jω = L: in matrix algebra (noncommuting symbols), with RᵀR = RRᵀ = I for every
    # rotation and J0 J0⁻¹ = I (both proven in ``inertia_transform``)
    R, J0, J0_inv = sp.MatrixSymbol("R", 3, 3), sp.MatrixSymbol("J_0", 3, 3), sp.MatrixSymbol("K_0", 3, 3)
    L, Id = sp.MatrixSymbol("L", 3, 1), sp.Identity(3)
    J_omega = (R * J0 * R.T) * (R * J0_inv * R.T * L)
    solves = J_omega.subs(R.T * R, Id).subs(J0 * J0_inv, Id).subs(R * R.T, Id).doit() == L

    # body-frame form: [R ω̄]× = R [ω̄]× Rᵀ for every rotation; with R = Q/|q|² (Q polynomial in the
    # quaternion q) this is the polynomial identity Q [ω̄]× Qᵀ = |q|² [Q ω̄]×
    Rq, q = c.quaternion_rotation()
    n2 = sum(v**2 for v in q)
    Q = (Rq * n2).applyfunc(sp.cancel)
    wbar = c.vector("omegabar")
    body_frame = c.is_zero(Q * c.skew(wbar) * Q.T - n2 * c.skew(Q * wbar))
    return solves and body_frame


def _components():
    m_inv = sp.Symbol("minv", nonnegative=True)
    p, L, f, tau = (c.vector(n) for n in ("p", "L", "f", "tau"))
    R, J0_inv = c.matrix("R"), c.matrix("K")
    omega = R * J0_inv * R.T * L  # ω = J⁻¹ L,  J⁻¹ = R J0⁻¹ Rᵀ
    args = [m_inv, list(p), R.tolist(), list(L), J0_inv.tolist(), list(f), list(tau)]
    return args, [m_inv * p, c.skew(omega) * R, f, tau]


def cross_check(derivative=None, samples=20, seed=117):
    """``derivative`` (default: ``reference.dynamics.derivative``) against ṡ = (p/m, (J⁻¹L)× R, f, τ)."""
    if derivative is None:
        from reference.dynamics import derivative

    args, comps = _components()
    fs = [sp.lambdify(args, comp, "numpy") for comp in comps]
    gen = c.rng(seed)
    n = 4
    for _ in range(samples):
        model = c.random_model(gen, n, static=[False, False, False, True])
        state = c.random_state(gen, n)
        f, tau = gen.normal(size=(n, 3)), gen.normal(size=(n, 3))
        ds = derivative(model, state, f, tau)
        for i in range(n):
            values = (model.inv_m[i], state.p[i], state.R[i], state.L[i], model.J0_inv[i], f[i], tau[i])
            expected = [np.array(fn(*values), dtype=float).reshape(-1) for fn in fs]
            got = [ds.xdot[i], ds.Rdot[i], ds.pdot[i], ds.Ldot[i]]
            if not all(c.close(np.reshape(g, -1), e) for g, e in zip(got, expected)):
                return False
        if not (c.close(ds.xdot[-1], 0.0) and c.close(ds.Rdot[-1], 0.0)):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
