"""The response of a contact point to an impulse: (Δẋa)·n = Δp ((ra × n)ᵀ Ja⁻¹ (ra × n) + 1/ma) =: Δp wa.

Slides "Die Änderung im linearen Impuls und Drehimpuls", "Das bewirkt eine (unstetige!) Änderung der
Geschwindigkeit für xa" and "Eine Identität für das Tripel-Produkt": an impulse Δp n at ra changes

    Δp n = mA ΔvA,     ra × (Δp n) = JA ΔωA      (JA is constant during the instant of the impulse)

and hence the contact point's normal velocity by

    (Δẋa)·n = (ΔωA × ra + ΔvA)·n
            = ((JA⁻¹(ra × Δp n)) × ra + mA⁻¹ Δp n)·n
            = Δp ((JA⁻¹(ra × n)) × ra + mA⁻¹ n)·n
            = Δp ((JA⁻¹(ra × n)) × ra · n + mA⁻¹ n·n)
            = Δp ((ra × n)ᵀ JA⁻¹ (ra × n) + mA⁻¹)  =: Δp wa.

The step to the last line uses the triple product (a × b)·c = c·(a × b) = a·(b × c) with a = JA⁻¹(ra × n),
b = ra, c = n, which gives JA⁻¹(ra × n)·(ra × n) = (ra × n)ᵀ(JA⁻¹)ᵀ(ra × n); then (JA⁻¹)ᵀ = JA⁻¹ because the
inverse of a symmetric matrix is symmetric; and n·n = 1.

Cross-check (``cross_check``, which takes the implementation as a parameter): ``effective_inverse_mass``
against the lambdified w *and* against the physical response — apply a unit impulse with
``apply_impulse`` and measure (Δẋa)·n with ``point_velocity``. It needs an anisotropic inertia and an
off-centre contact point to see where J⁻¹ sits: for an isotropic J (a sphere, J⁻¹ = I/j) the misplaced
variant (r × J⁻¹n)·(r × n) equals (r × n)ᵀJ⁻¹(r × n), and for r ∥ n (a centred contact, and every contact
of a sphere) r × n = 0 hides the whole rotational term.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "effective_inverse_mass"
TOPIC = "Änderung der Geschwindigkeit von xa; Tripel-Produkt"
STATEMENT = r"""
(a\times b)\cdot c = c\cdot(a\times b) = a\cdot(b\times c),\quad
(A^{-1})^{\mathsf T} = A^{-1}\;(A = A^{\mathsf T}),\quad
(\Delta\dot x_a)\cdot n = \big(\Delta\omega_A\times r_a + \Delta v_A\big)\cdot n
= \Delta p\,\big((r_a\times n)^{\mathsf T}J_A^{-1}(r_a\times n) + m_A^{-1}\big) =: \Delta p\, w_a
"""
PROOF = r"""
The triple product identities expand to zero for general a, b, c. For a general symmetric A (six
symbols), A⁻¹ = adj(A)/det(A) and (A⁻¹)ᵀ − A⁻¹ cancels to zero. With K = JA⁻¹ a general symmetric matrix,
Δv = m⁻¹ Δp n and Δω = K(r × Δp n), the slide's five lines are checked step by step; the only step with
a nonzero difference is the last, whose difference is exactly Δp m⁻¹ (n·n − 1): the slide's w assumes a
unit normal.
Cross-check: at 20 random anisotropic bodies (random rotation, off-centre contact, unit n),
`effective_inverse_mass` equals the lambdified w and the measured (Δẋa)·n per unit impulse (via
`apply_impulse`, `point_velocity`); static bodies (1/m = 0, J⁻¹ = 0) give w = 0.
"""
ERRATUM = None


def _formula():
    m_inv = sp.Symbol("minv", nonnegative=True)
    r, n, K = c.vector("r"), c.vector("n"), c.matrix("K")
    rn = c.cross(r, n)
    return [m_inv, K.tolist(), list(r), list(n)], m_inv + (rn.T * K * rn)[0, 0]


def prove():
    a, b, cc = c.vector("a"), c.vector("b"), c.vector("c")
    triple = c.is_zero(c.dot(c.cross(a, b), cc) - c.dot(cc, c.cross(a, b))) and c.is_zero(
        c.dot(c.cross(a, b), cc) - c.dot(a, c.cross(b, cc))
    )
    A = c.symmetric("A")
    A_inv = A.adjugate() / A.det()
    symmetric_inverse = c.is_zero(A * A_inv - sp.eye(3)) and c.is_zero(A_inv.T - A_inv)

    K, r, n = c.symmetric("K"), c.vector("r"), c.vector("n")  # K = J⁻¹, symmetric by the lemma
    m_inv, dp = sp.Symbol("minv", nonnegative=True), sp.Symbol("Delta_p", real=True)
    dv, dw = m_inv * dp * n, K * c.cross(r, dp * n)  # Δv = Δp n/m,  Δω = J⁻¹(r × Δp n)
    rn = c.cross(r, n)
    lines = [
        c.dot(c.cross(dw, r) + dv, n),
        c.dot(c.cross(K * c.cross(r, dp * n), r) + m_inv * dp * n, n),
        dp * c.dot(c.cross(K * rn, r) + m_inv * n, n),
        dp * (c.dot(c.cross(K * rn, r), n) + m_inv * c.dot(n, n)),
        dp * ((rn.T * K * rn)[0, 0] + m_inv),
    ]
    uses = [0, 0, 0, dp * m_inv * (c.dot(n, n) - 1)]  # the last step uses n·n = 1
    chain = all(c.is_zero(x - y - u) for x, y, u in zip(lines, lines[1:], uses))
    return triple and symmetric_inverse and chain


def cross_check(effective_inverse_mass=None, *, inertia=None, contact=None, samples=20, seed=121):
    """Check an implementation of w = 1/m + (r × n)ᵀJ⁻¹(r × n); True if it passes.

    effective_inverse_mass : the function under test, (inv_m, J_inv, r, n) -> w
                             (default: ``reference.collision.impulse.effective_inverse_mass``)
    inertia : a fixed body inertia J0 (3, 3) for every sample (default: a random anisotropic one each time)
    contact : a fixed contact offset r (3,) (default: random, off-centre)
    """
    from reference.collision import impulse as im
    from reference.state import inverse_inertia_world

    effective_inverse_mass = effective_inverse_mass or im.effective_inverse_mass
    args, w_expr = _formula()
    f = sp.lambdify(args, w_expr, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        J0 = c.anisotropic_inertia(gen) if inertia is None else np.asarray(inertia, dtype=float)
        J_inv = inverse_inertia_world(c.random_rotation(gen), np.linalg.inv(J0))
        inv_m = 1.0 / gen.uniform(0.5, 2.0)
        r = gen.normal(size=3) if contact is None else np.asarray(contact, dtype=float)
        n = gen.normal(size=3)
        n /= np.linalg.norm(n)
        w = effective_inverse_mass(inv_m, J_inv, r, n)
        # the physical response to a unit impulse along n: (Δẋ)·n with Δv = Δp/m, Δω = J⁻¹ΔL
        dp_a, dL_a, _, _ = im.apply_impulse(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), r, r, n, 1.0)
        response = n @ im.point_velocity(inv_m * dp_a, J_inv @ dL_a, r)
        if not (c.close(w, float(f(inv_m, J_inv, r, n))) and c.close(w, response)):
            return False
    static = effective_inverse_mass(0.0, np.zeros((3, 3)), gen.normal(size=3), np.array([0.0, 0.0, 1.0]))
    return c.close(static, 0.0)


def derive():
    return c.timed(globals(), prove, cross_check)
