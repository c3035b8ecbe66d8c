"""The relative velocity v_rel = n·(ẋa − ẋb) and the classification of a contact.

Slide "4. Schritt: Kollisionsart bestimmen": xa, xb are the points of A and B that touch at t0, ẋa⁻, ẋb⁻
their velocities just before, n the contact normal (from B to A). With

    v_rel⁻ = n·(ẋa⁻ − ẋb⁻),    ẋa = va + ωa × ra,   ẋb = vb + ωb × rb,

v_rel > 0: the contact breaks up ("Kontakt löst sich auf"); v_rel < 0: colliding contact;
v_rel ≈ 0: resting contact.

Why the sign means what it says: the gap g(t) = n·(pa(t) − pb(t)) between the two body points (each
moving rigidly with its body, n held fixed) has g(t0) = 0 and ġ(t0) = v_rel. So v_rel < 0 means g becomes
negative — the points move into each other — and v_rel > 0 means they move apart. Proven for the actual
rigid motions pa(t) = xa + va t + exp(t[ωa]×) ra, likewise for B, differentiated at t0 = 0.

Cross-check: ``reference.collision.impulse.relative_velocity`` and ``classify`` against the lambdified
v_rel, and against a central difference of the gap.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "relative_velocity"
TOPIC = "Kollisionsart bestimmen (v_rel)"
STATEMENT = r"""
v_{rel} = n\cdot(\dot x_a - \dot x_b) = n\cdot\big((v_a + \omega_a\times r_a) - (v_b + \omega_b\times r_b)\big)
= \tfrac{d}{dt}\Big|_{t_0} n\cdot\big(p_a(t) - p_b(t)\big):\quad
v_{rel} > 0 \text{ separating},\; < 0 \text{ colliding},\; \approx 0 \text{ resting}
"""
PROOF = r"""
pa(t) = xa + va t + exp(t[ωa]×) ra and pb(t) likewise; d/dt n·(pa − pb) at t = 0 minus
n·((va + ωa × ra) − (vb + ωb × rb)) is zero (Rodrigues' formula for both bodies; at t = 0 the
sine and cosine leave a polynomial). Since g(0) = 0, g(t) = v_rel t + O(t²): the sign of v_rel is the sign of
the gap just after t0. The classification is a definition with a tolerance; v_rel is linear in the
velocities, so the tolerance has the unit m/s.
Cross-check: at 20 random contacts `relative_velocity` equals the lambdified v_rel and the central
difference of the gap (bodies moved with `exp_so3`); `classify` returns separating/colliding/resting for
v_rel = +2tol, −2tol, tol/2, also on arrays.
"""
ERRATUM = None
ARTEFACTS = (
    "The extraction scrambles the three cases: it lists \"Kontakt löst sich auf / colliding contact / resting "
    "contact\" and then \"v_rel ≈ 0, v_rel > 0, v_rel = …, v_rel < 0\". The slide's layout pairs v_rel > 0 with "
    "separating, v_rel < 0 with colliding and v_rel ≈ 0 with resting (the only reading consistent with the "
    "gap argument).",
)


def _v_rel_symbols():
    n, va, wa, ra, vb, wb, rb = (c.vector(s) for s in ("n", "va", "wa", "ra", "vb", "wb", "rb"))
    expr = c.dot(n, (va + c.cross(wa, ra)) - (vb + c.cross(wb, rb)))
    return (n, va, wa, ra, vb, wb, rb), expr


def prove():
    (n, va, wa, ra, vb, wb, rb), v_rel = _v_rel_symbols()
    t = sp.Symbol("t", real=True)
    sa, sb = sp.symbols("s_a s_b", positive=True)  # ‖ωa‖, ‖ωb‖
    Ra, _ = c.rodrigues(wa, t, norm=sa)
    Rb, _ = c.rodrigues(wb, t, norm=sb)
    xa, xb = c.vector("xa"), c.vector("xb")
    gap = c.dot(n, (xa + va * t + Ra * ra) - (xb + vb * t + Rb * rb))
    rate = sp.diff(gap, t).subs(t, 0)
    # at t = 0, sin = 0 and cos = 1 leave no trace of ‖ω‖: the difference is a polynomial
    return c.is_zero(rate - v_rel)


def cross_check(relative_velocity=None, classify=None, samples=20, seed=120):
    """``relative_velocity``/``classify`` (default: ``reference.collision.impulse``) against v_rel."""
    from reference.algebra import exp_so3
    from reference.collision import impulse as im

    relative_velocity = relative_velocity or im.relative_velocity
    classify = classify or im.classify
    args, expr = _v_rel_symbols()
    f = sp.lambdify([list(a) for a in args], expr, "numpy")
    gen = c.rng(seed)
    h = c.FD_STEP
    for _ in range(samples):
        n = gen.normal(size=3)
        n /= np.linalg.norm(n)
        va, wa, ra, vb, wb, rb = gen.normal(size=(6, 3))
        expected = float(f(n, va, wa, ra, vb, wb, rb))

        def gap(t):
            pa = va * t + exp_so3(t * wa) @ ra
            pb = vb * t + exp_so3(t * wb) @ rb
            return n @ (pa - pb)

        fd = (gap(h) - gap(-h)) / (2 * h)
        if not (
            c.close(relative_velocity(n, va, wa, ra, vb, wb, rb), expected)
            and c.close(fd, expected, rtol=c.TOL_FINITE_DIFFERENCE, atol=c.TOL_FINITE_DIFFERENCE)
        ):
            return False
    tol = 1e-3
    verdicts = [classify(v, tol) for v in (2 * tol, -2 * tol, tol / 2, -tol / 2)]
    vectorised = list(classify(np.array([2 * tol, -2 * tol, 0.0]), tol))
    return verdicts == [im.SEPARATING, im.COLLIDING, im.RESTING, im.RESTING] and vectorised == [
        im.SEPARATING,
        im.COLLIDING,
        im.RESTING,
    ]


def derive():
    return c.timed(globals(), prove, cross_check)
