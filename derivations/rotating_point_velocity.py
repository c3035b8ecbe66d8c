"""ṙᵢ = ω × rᵢ, from the split rᵢ = a + b with a ∥ ω and b ⊥ ω.

Slide "Die Winkelgeschwindigkeit": the centre of mass is fixed, the body turns about ω. Set
rᵢ(t) = xᵢ(t) − x(t) and split rᵢ = a + b with a ∥ ω and b ⊥ ω. The point moves on a circle about the
axis: a stays fixed, b turns, so

    (1) ṙᵢ ⊥ b and ṙᵢ ⊥ ω,      (2) |ṙᵢ| = |b| ‖ω‖.

ω × b satisfies (1) and (2); and ω × a = 0, so ṙᵢ = ω × b = ω × b + ω × a = ω × rᵢ.

The split is a = (ω·r / ω·ω) ω, b = r − a. Conditions (1) and (2) alone fix ṙᵢ only up to its sign
(−ω × b satisfies them too); the sign is the right-hand rule in the definition of ω. The proof therefore
also differentiates the actual motion, rᵢ(t) = exp(t[ω]×) rᵢ(0), at t = 0, which gives +ω × rᵢ.

Cross-check: a central finite difference of ``reference.algebra.exp_so3`` applied to r, and
``reference.collision.impulse.point_velocity`` with v = 0.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "rotating_point_velocity"
TOPIC = "Die Winkelgeschwindigkeit (Zerlegung r = a + b)"
STATEMENT = r"""
a = \tfrac{\omega\cdot r}{\omega\cdot\omega}\,\omega,\; b = r - a:\quad
\omega\times a = 0,\; (\omega\times b)\cdot b = 0,\; (\omega\times b)\cdot\omega = 0,\;
|\omega\times b|^2 = |b|^2\|\omega\|^2,\;
\dot r = \tfrac{d}{dt}\big|_{0} e^{t[\omega]_\times} r = \omega\times b = \omega\times r
"""
PROOF = r"""
With a = (ω·r/ω·ω) ω: ω × a = 0 (a is a multiple of ω) and b·ω = ω·r − ω·r = 0. The vector ω × b is
perpendicular to both factors, and by Lagrange's identity |ω × b|² = |ω|²|b|² − (ω·b)² = |ω|²|b|².
Hence ω × b meets (1) and (2), and ω × r = ω × a + ω × b = ω × b. The sign: d/dt exp(t[ω]×) r at t = 0
is [ω]× r = ω × r (the sin term's derivative; the cos term's vanishes). All six are rational identities
in general ω, r, reduced to zero by sympy.
Cross-check: at 20 random ω, r the central difference of `exp_so3(tω) r` at t = 0 and
`point_velocity(0, ω, r)` both equal the lambdified ω × b.
"""
ERRATUM = None
ARTEFACTS = (
    "\"ṙ(t) = ω(t)× b = ω(t)× b + ω(t)× a\" lost the index i on ṙ; the slide means ṙᵢ(t).",
)


def _split(omega, r):
    a = (c.dot(omega, r) / c.dot(omega, omega)) * omega
    return a, r - a


def prove():
    omega, r = c.vector("omega"), c.vector("r")
    a, b = _split(omega, r)
    wb = c.cross(omega, b)
    t = sp.Symbol("t", real=True)
    R, _ = c.rodrigues(omega, t)
    rdot = (R * r).diff(t).subs(t, 0)
    return all(
        c.is_zero(e)
        for e in (
            c.cross(omega, a),  # ω × a = 0
            c.dot(b, omega),  # b ⊥ ω
            c.dot(wb, b),  # (1): ṙ ⊥ b
            c.dot(wb, omega),  # (1): ṙ ⊥ ω
            c.dot(wb, wb) - c.dot(b, b) * c.dot(omega, omega),  # (2): |ṙ| = |b| ‖ω‖
            wb - c.cross(omega, r),  # ω × b = ω × r
            rdot - wb,  # the motion itself: ṙ(0) = ω × b (the sign)
        )
    )


def cross_check(point_velocity=None, samples=20, seed=104):
    """``point_velocity`` (default: the reference one) and ``exp_so3`` against the lambdified ω × b."""
    if point_velocity is None:
        from reference.collision.impulse import point_velocity
    from reference.algebra import exp_so3

    omega, r = c.vector("omega"), c.vector("r")
    _, b = _split(omega, r)
    f = sp.lambdify([list(omega), list(r)], list(c.cross(omega, b)), "numpy")
    gen = c.rng(seed)
    h = c.FD_STEP
    for _ in range(samples):
        w, rr = gen.normal(size=3), gen.normal(size=3)
        expected = np.array(f(w, rr), dtype=float)
        fd = (exp_so3(h * w) @ rr - exp_so3(-h * w) @ rr) / (2 * h)
        if not (
            c.close(point_velocity(np.zeros(3), w, rr), expected)
            and c.close(fd, expected, rtol=c.TOL_FINITE_DIFFERENCE, atol=c.TOL_FINITE_DIFFERENCE)
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
