"""What the impulse conserves: total momentum, angular momentum about any fixed point; and the energy it takes.

Not stated on the slides, but it is what makes the impulse of ``impulse_magnitude`` physical, and what a
test of a collision should check. A gets +Δp n at the contact point c = xa + ra, B gets −Δp n at the same
point c = xb + rb.

* Linear momentum: (pa + Δp n) + (pb − Δp n) = pa + pb.
* Angular momentum about any fixed point O, L_O = Σ ((x − O) × p + L): the change is
  (xa − O) × Δp n + ra × Δp n − (xb − O) × Δp n − rb × Δp n = ((c − O) − (c − O)) × Δp n = 0.
* Kinetic energy T = ½ p·p/m + ½ Lᵀ J⁻¹ L: the change is Δp v_rel⁻ + ½ Δp² (wa + wb), and with
  Δp = −(1 + ε) v_rel⁻/(wa + wb)

      ΔT = −(1 − ε²) (v_rel⁻)² / (2 (wa + wb)) ≤ 0,

  zero exactly for ε = 1 (elastic) or v_rel⁻ = 0; wa + wb > 0 when one body can move (wa is 1/m plus a
  positive semidefinite quadratic form).

Cross-check: ``reference.collision.impulse.apply_impulse`` and ``energy_change`` with
``reference.state.kinetic_energy`` on random colliding pairs (anisotropic, off-centre contacts).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "impulse_conservation"
TOPIC = "Erhaltungssätze beim Stoß (nicht auf den Folien)"
STATEMENT = r"""
\Delta(p_a + p_b) = 0,\quad
\Delta\textstyle\sum_k\big((x_k - O)\times p_k + L_k\big) = 0\;\;\forall O,\quad
\Delta T = \Delta p\, v_{rel}^- + \tfrac12\Delta p^2 (w_a + w_b) = -\frac{(1-\varepsilon^2)\,(v_{rel}^-)^2}{2\,(w_a + w_b)} \le 0
"""
PROOF = r"""
With general symbols (momenta, offsets, inverse masses, symmetric Ka, Kb, a point O) and xb = xa + ra − rb
(the contact points coincide): the momentum sums are unchanged (zero vectors). The energy change, with
v = p/m and ω = K L, is ΔT = Δp v_rel⁻ + ½Δp²(wa + wb) + ½Δp²(1/ma + 1/mb)(n·n − 1) identically (a
polynomial in Δp), and substituting Δp = −(1 + ε)v_rel⁻/(wa + wb) leaves −(1 − ε²)(v_rel⁻)²/(2(wa + wb)).
Cross-check: 20 random colliding pairs, ε random in [0, 1]: `apply_impulse` keeps pa + pb and L_O about a
random O; `kinetic_energy` before and after differs by `energy_change` and by the lambdified formula.
"""
ERRATUM = None


def prove():
    n, ra, rb, xa, O = (c.vector(k) for k in ("n", "ra", "rb", "xa", "O"))
    pa, La, pb, Lb = (c.vector(k) for k in ("pa", "La", "pb", "Lb"))
    Ka, Kb = c.symmetric("Ka"), c.symmetric("Kb")
    ma, mb = sp.symbols("ma_inv mb_inv", nonnegative=True)
    dp, eps = sp.Symbol("Delta_p", real=True), sp.Symbol("epsilon", nonnegative=True)
    xb = xa + ra - rb  # the contact point c = xa + ra = xb + rb
    J = dp * n
    pa1, La1, pb1, Lb1 = pa + J, La + c.cross(ra, J), pb - J, Lb - c.cross(rb, J)

    linear = c.is_zero((pa1 + pb1) - (pa + pb))

    def L_about_O(pa, La, pb, Lb):
        return c.cross(xa - O, pa) + La + c.cross(xb - O, pb) + Lb

    angular = c.is_zero(L_about_O(pa1, La1, pb1, Lb1) - L_about_O(pa, La, pb, Lb))

    def T(p, L, m_inv, K):
        return (m_inv * c.dot(p, p) + (L.T * K * L)[0, 0]) / 2

    dT = T(pa1, La1, ma, Ka) + T(pb1, Lb1, mb, Kb) - T(pa, La, ma, Ka) - T(pb, Lb, mb, Kb)
    v_rel = c.dot(n, (ma * pa + c.cross(Ka * La, ra)) - (mb * pb + c.cross(Kb * Lb, rb)))
    wa = ma + (c.cross(ra, n).T * Ka * c.cross(ra, n))[0, 0]
    wb = mb + (c.cross(rb, n).T * Kb * c.cross(rb, n))[0, 0]
    energy_quadratic = c.is_zero(dT - (dp * v_rel + dp**2 * (wa + wb) / 2) - dp**2 * (ma + mb) * (c.dot(n, n) - 1) / 2)

    V, W = sp.Symbol("v_rel", real=True), sp.Symbol("W", positive=True)
    dp_star = -(1 + eps) * V / W
    energy_loss = c.is_zero(dp_star * V + dp_star**2 * W / 2 + (1 - eps**2) * V**2 / (2 * W))
    return linear and angular and energy_quadratic and energy_loss


def cross_check(samples=20, seed=123):
    """``apply_impulse``, ``energy_change`` (reference.collision.impulse) and ``kinetic_energy`` (reference.state)."""
    from reference.collision import impulse as im
    from reference.state import kinetic_energy

    E, V, W = sp.symbols("epsilon v_rel W")
    loss = sp.lambdify([E, V, W], -(1 - E**2) * V**2 / (2 * W), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        model = c.random_model(gen, 2)
        state = c.random_state(gen, 2)
        ra = gen.normal(size=3)
        contact = state.x[0] + ra
        rb = contact - state.x[1]
        n = gen.normal(size=3)
        n /= np.linalg.norm(n)
        v, w = state.v(model), state.omega(model)
        v_rel = im.relative_velocity(n, v[0], w[0], ra, v[1], w[1], rb)
        if v_rel > 0:
            n, v_rel = -n, -v_rel  # make it colliding
        eps = gen.uniform(0.0, 1.0)
        J_inv = state.J_inv(model)
        wa = im.effective_inverse_mass(model.inv_m[0], J_inv[0], ra, n)
        wb = im.effective_inverse_mass(model.inv_m[1], J_inv[1], rb, n)
        dp = im.impulse_magnitude(v_rel, eps, wa, wb)
        pa, La, pb, Lb = im.apply_impulse(state.p[0], state.L[0], state.p[1], state.L[1], ra, rb, n, dp)
        after = state.replace(p=np.stack([pa, pb]), L=np.stack([La, Lb]))
        O = gen.normal(size=3)

        def L_O(s):
            return sum(np.cross(s.x[k] - O, s.p[k]) + s.L[k] for k in range(2))

        dT = kinetic_energy(model, after).sum() - kinetic_energy(model, state).sum()
        if not (
            c.close(after.p.sum(axis=0), state.p.sum(axis=0))
            and c.close(L_O(after), L_O(state))
            and c.close(dT, im.energy_change(v_rel, eps, wa, wb), atol=1e-10)
            and c.close(dT, loss(eps, v_rel, wa + wb), atol=1e-10)
            and dT <= 1e-12
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
