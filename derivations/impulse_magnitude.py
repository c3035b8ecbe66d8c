"""The impulse magnitude: Δp = −(1 + ε) v_rel⁻ / (wa + wb), with B receiving −Δp n (erratum).

Slides "5. Schritt: bestimme Δp so, dass unmittelbar nach der Kollision v_rel⁺ = −ε v_rel⁻",
"Jetzt noch einsetzen, um Δp zu bestimmen" and "6. Schritt: neue Geschwindigkeiten berechnen".

A receives the impulse +Δp n at ra, and B — Newton's third law — receives −Δp n at rb. By
``effective_inverse_mass``, (Δẋa)·n = Δp wa and (Δẋb)·n = −Δp wb, with wb = 1/mB + (rb × n)ᵀJB⁻¹(rb × n)
defined like wa. Hence

    v_rel⁺ = v_rel⁻ + (Δẋa)·n − (Δẋb)·n = v_rel⁻ + Δp wa + Δp wb = v_rel⁻ + Δp (wa + wb) ≝ −ε v_rel⁻
    ⇒  Δp = −(1 + ε) v_rel⁻ / (wa + wb),

and the new velocities are

    vA⁺ = vA⁻ + mA⁻¹ Δp n,          ωA⁺ = ωA⁻ + JA⁻¹ (rA × Δp n),
    vB⁺ = vB⁻ − mB⁻¹ Δp n,          ωB⁺ = ωB⁻ − JB⁻¹ (rB × Δp n).

Erratum: the slide writes v_rel⁺ = v_rel⁻ + p wa − p wb = v_rel⁻ + p (wa − wb) and gets
p = (1 + ε) v_rel⁻ / (wb − wa). That is what one gets if B received +Δp n, i.e. the same impulse as A —
which contradicts Newton's third law and the slide's own step 6 (vB⁺ = vB⁻ − mB⁻¹ p n). The slide's
formula divides by zero for two equal bodies in a symmetric contact (wa = wb), and otherwise gives the
wrong impulse, often with the wrong sign. Counterexample: wa = 1, wb = 3 (1/kg), ε = 1/2, v_rel⁻ = −1 m/s:
the slide gives p = −3/4 N s (pulling the bodies together) and, applied as in step 6, v_rel⁺ = −4 m/s;
the correct Δp = 3/8 N s gives v_rel⁺ = 1/2 m/s = −ε v_rel⁻.

Cross-check (``cross_check``, parametrised by the implementation): the reference pipeline
relative_velocity → effective_inverse_mass → impulse_magnitude → apply_impulse on random colliding
pairs of anisotropic bodies with off-centre contacts: Δp equals the lambdified formula, and the velocities
after the impulse satisfy v_rel⁺ = −ε v_rel⁻. With a deliberately wrong effective_inverse_mass (J⁻¹ in the
wrong place) it fails — but not for spheres (tests/test_derivations.py).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "impulse_magnitude"
TOPIC = "Δp bestimmen (Stoßzahl ε) und neue Geschwindigkeiten"
STATEMENT = r"""
v_{rel}^+ = v_{rel}^- + \Delta p\,(w_a + w_b) = -\varepsilon\, v_{rel}^-
\;\Rightarrow\; \Delta p = \frac{-(1+\varepsilon)\,v_{rel}^-}{w_a + w_b},\quad
v_A^+ = v_A^- + \tfrac{\Delta p}{m_A} n,\; v_B^+ = v_B^- - \tfrac{\Delta p}{m_B} n,\;
\omega_A^+ = \omega_A^- + J_A^{-1}(r_A\times\Delta p\, n),\; \omega_B^+ = \omega_B^- - J_B^{-1}(r_B\times\Delta p\, n)
"""
PROOF = r"""
With general symmetric Ka = JA⁻¹, Kb = JB⁻¹, general velocities and contact offsets, the velocities of
step 6 give v_rel⁺ − v_rel⁻ − Δp(wa + wb) = Δp (1/mA + 1/mB)(n·n − 1), zero for a unit normal; solving
v_rel⁻ + Δp(wa + wb) = −ε v_rel⁻ gives the single root Δp = −(1 + ε)v_rel⁻/(wa + wb), and with it
v_rel⁺ + ε v_rel⁻ = 0. Giving B +Δp n instead reproduces the slide's v_rel⁻ + Δp(wa − wb) and its root
(1 + ε)v_rel⁻/(wb − wa): the slide's sign error. Its denominator is 0 for wa = wb; for wa = 1, wb = 3,
ε = 1/2, v_rel⁻ = −1 it gives −3/4 and v_rel⁺ = −4 (exact rationals).
Cross-check: 20 random colliding pairs (anisotropic, rotated, off-centre contacts; one pair against a
static body): the reference pipeline's Δp equals the lambdified formula and v_rel⁺ = −ε v_rel⁻; the
static body's velocities stay 0.
"""
ERRATUM = (
    "The slide's impulse p = (1 + ε) v_rel⁻ / (wb − wa) is wrong. Its line v_rel⁺ = v_rel⁻ + p wa − p wb treats B "
    "as receiving +p n, like A; but B receives −p n (Newton's third law, and the slide's own step 6 "
    "vB⁺ = vB⁻ − mB⁻¹ p n), so (Δẋb)·n = −p wb and v_rel⁺ = v_rel⁻ + p (wa + wb). Correct: "
    "Δp = −(1 + ε) v_rel⁻ / (wa + wb). The slide's version divides by zero for two equal bodies (wa = wb), and "
    "for wa = 1, wb = 3, ε = 1/2, v_rel⁻ = −1 it gives p = −3/4 (pulling the bodies together) and v_rel⁺ = −4 "
    "instead of 1/2."
)
ARTEFACTS = (
    "\"p = (1 + �)v−rel / (wb − wa)\": � is the extraction's ε; the sign and the denominator are the slide's own.",
)


def _bodies():
    """General symbols for a contact between A and B."""
    syms = {k: c.vector(k) for k in ("n", "va", "wa", "ra", "vb", "wb", "rb")}
    syms["Ka"], syms["Kb"] = c.symmetric("Ka"), c.symmetric("Kb")
    syms["ma"], syms["mb"] = sp.symbols("ma_inv mb_inv", nonnegative=True)
    return syms


def _v_rel(s, va, wa, vb, wb):
    return c.dot(s["n"], (va + c.cross(wa, s["ra"])) - (vb + c.cross(wb, s["rb"])))


def _w(m_inv, K, r, n):
    rn = c.cross(r, n)
    return m_inv + (rn.T * K * rn)[0, 0]


def _after(s, dp, sign_b):
    """Velocities after A gets +Δp n and B gets sign_b·Δp n."""
    n = s["n"]
    va = s["va"] + s["ma"] * dp * n
    wa = s["wa"] + s["Ka"] * c.cross(s["ra"], dp * n)
    vb = s["vb"] + sign_b * s["mb"] * dp * n
    wb = s["wb"] + sign_b * s["Kb"] * c.cross(s["rb"], dp * n)
    return va, wa, vb, wb


def impulse_formula(v_rel, eps, wa, wb):
    """Δp = −(1 + ε) v_rel⁻/(wa + wb) (sympy or numbers)."""
    return -(1 + eps) * v_rel / (wa + wb)


def slide_formula(v_rel, eps, wa, wb):
    """The slide's p = (1 + ε) v_rel⁻/(wb − wa) — wrong, kept for the errata tests."""
    return (1 + eps) * v_rel / (wb - wa)


def prove():
    s = _bodies()
    dp, eps = sp.Symbol("Delta_p", real=True), sp.Symbol("epsilon", nonnegative=True)
    n = s["n"]
    unit = c.dot(n, n) - 1  # 0 for a unit normal
    v_minus = _v_rel(s, s["va"], s["wa"], s["vb"], s["wb"])
    wa, wb = _w(s["ma"], s["Ka"], s["ra"], n), _w(s["mb"], s["Kb"], s["rb"], n)

    v_plus = _v_rel(s, *_after(s, dp, -1))  # B gets −Δp n
    law = c.is_zero(v_plus - v_minus - dp * (wa + wb) - dp * (s["ma"] + s["mb"]) * unit)

    V, Wa, Wb = sp.symbols("v_rel W_a W_b", real=True)
    roots = sp.solve(sp.Eq(V + dp * (Wa + Wb), -eps * V), dp)
    solved = len(roots) == 1 and c.is_zero(roots[0] - impulse_formula(V, eps, Wa, Wb))

    v_slide = _v_rel(s, *_after(s, dp, +1))  # the slide's bookkeeping: B gets +Δp n
    slide_line = c.is_zero(v_slide - v_minus - dp * (wa - wb) - dp * (s["ma"] - s["mb"]) * unit)
    slide_roots = sp.solve(sp.Eq(V + dp * (Wa - Wb), -eps * V), dp)
    slide_root = len(slide_roots) == 1 and c.is_zero(slide_roots[0] - slide_formula(V, eps, Wa, Wb))

    half = sp.Rational(1, 2)
    # Two equal bodies meeting symmetrically (same m and J⁻¹, contact points mirrored, r_b = −r_a) have
    # w_b = w_a for every n, so the slide's denominator w_b − w_a is identically zero there.
    equal_bodies = c.is_zero(_w(s["ma"], s["Ka"], -s["ra"], n) - wa)
    p_slide = slide_formula(-1, half, 1, 3)
    p_true = impulse_formula(-1, half, 1, 3)
    counterexample = (
        p_slide == -sp.Rational(3, 4)
        and -1 + p_slide * (1 + 3) == -4
        and p_true == sp.Rational(3, 8)
        and -1 + p_true * (1 + 3) == half
    )
    return law and solved and slide_line and slide_root and equal_bodies and counterexample


def cross_check(
    effective_inverse_mass=None,
    impulse_magnitude=None,
    *,
    inertia_a=None,
    inertia_b=None,
    contact=None,
    restitution=0.5,
    samples=20,
    seed=122,
):
    """Run the reference collision pipeline on random colliding pairs; True if v_rel⁺ = −ε v_rel⁻ and
    Δp matches the formula.

    effective_inverse_mass, impulse_magnitude : implementations under test (default: the reference ones)
    inertia_a, inertia_b : fixed body inertias J0 (default: random anisotropic ones)
    contact : fixed contact offset r_a = r_b (default: random, off-centre)
    """
    from reference.collision import impulse as im
    from reference.state import inverse_inertia_world

    effective_inverse_mass = effective_inverse_mass or im.effective_inverse_mass
    impulse_magnitude = impulse_magnitude or im.impulse_magnitude
    V, E, Wa, Wb = sp.symbols("v_rel epsilon W_a W_b")
    formula = sp.lambdify([V, E, Wa, Wb], impulse_formula(V, E, Wa, Wb), "numpy")
    gen = c.rng(seed)

    def body(J0):
        J0 = c.anisotropic_inertia(gen) if J0 is None else np.asarray(J0, dtype=float)
        return 1.0 / gen.uniform(0.5, 2.0), inverse_inertia_world(c.random_rotation(gen), np.linalg.inv(J0))

    for k in range(samples):
        (ma, Ka), (mb, Kb) = body(inertia_a), body(inertia_b)
        if k == samples - 1:
            mb, Kb = 0.0, np.zeros((3, 3))  # B static: the ground
        n = gen.normal(size=3)
        n /= np.linalg.norm(n)
        ra = gen.normal(size=3) if contact is None else np.asarray(contact, dtype=float)
        rb = gen.normal(size=3) if contact is None else np.asarray(contact, dtype=float)
        p_a, L_a = gen.normal(size=3), gen.normal(size=3)
        p_b, L_b = (gen.normal(size=3), gen.normal(size=3)) if mb > 0 else (np.zeros(3), np.zeros(3))

        def v_rel_of(p_a, L_a, p_b, L_b):
            return im.relative_velocity(n, ma * p_a, Ka @ L_a, ra, mb * p_b, Kb @ L_b, rb)

        v_minus = v_rel_of(p_a, L_a, p_b, L_b)
        if v_minus > 0:  # make it a colliding contact: reverse all motion (v_rel is linear in it)
            p_a, L_a, p_b, L_b = -p_a, -L_a, -p_b, -L_b
            v_minus = -v_minus
        wa, wb = effective_inverse_mass(ma, Ka, ra, n), effective_inverse_mass(mb, Kb, rb, n)
        dp = impulse_magnitude(v_minus, restitution, wa, wb)
        new = im.apply_impulse(p_a, L_a, p_b, L_b, ra, rb, n, dp)
        v_plus = v_rel_of(*new)
        true_wa = ma + np.cross(ra, n) @ Ka @ np.cross(ra, n)
        true_wb = mb + np.cross(rb, n) @ Kb @ np.cross(rb, n)
        static_stays = mb > 0 or _static_body_stays(new)
        if not (
            c.close(dp, formula(v_minus, restitution, true_wa, true_wb))
            and c.close(v_plus, -restitution * v_minus)
            and static_stays
        ):
            return False
    return True


def _static_body_stays(new):
    """B static: after the impulse, the reference State of a static body (inverse mass and inertia 0, as
    ``Model.from_bodies(static=...)`` makes it) still has v = 0 and ω = 0, whatever p and L it took up."""
    from reference.bodies import Model
    from reference.state import State

    model = Model.from_bodies(["A", "B"], [1.0, np.inf], [np.eye(3), None], static=[False, True])
    p_a, L_a, p_b, L_b = new
    state = State(x=np.zeros((2, 3)), R=np.tile(np.eye(3), (2, 1, 1)), p=np.stack([p_a, p_b]),
                  L=np.stack([L_a, L_b]))
    return c.close(state.v(model)[1], 0.0) and c.close(state.omega(model)[1], 0.0)


def derive():
    return c.timed(globals(), prove, cross_check)
