"""The inertia of a uniform solid sphere: J0 = (2/5) m r² I.

Not on the slides; ``reference.bodies.sphere_inertia`` is the default inertia of a scene's sphere. With
density ρ = m / (4/3 π R³) and spherical coordinates r = s (sin θ cos φ, sin θ sin φ, cos θ),
dV = s² sin θ ds dθ dφ:

    J0 = ∫₀^R ∫₀^π ∫₀^{2π} ρ (s² I − r rᵀ) s² sin θ dφ dθ ds = (2/5) m R² I.

A sphere's J0 is a multiple of I: every axis is principal. That is why a sphere cannot reveal a
misplaced J⁻¹ in the collision impulse (``impulse_magnitude``).

Cross-check: ``sphere_inertia`` against the lambdified integral at random masses and radii.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp

from . import _common as c

NAME = "sphere_inertia"
TOPIC = "Der Trägheitstensor (Kugel; reference.bodies.sphere_inertia)"
STATEMENT = r"""
\int_{|r|\le R} \frac{3m}{4\pi R^3}\big(r^{\mathsf T}r\,I - r r^{\mathsf T}\big)\,dV = \tfrac{2}{5}\,m R^2 I
"""
PROOF = r"""
In spherical coordinates every entry is a product of a power of s with a trigonometric polynomial in
θ, φ; sympy integrates them exactly: the off-diagonal entries vanish (∫ cos φ sin φ dφ = 0, …) and each
diagonal entry is (3m/(4πR³)) · (R⁵/5) · (8π/3) = (2/5) m R².
Cross-check: `sphere_inertia(m, R)` equals the lambdified integral at 20 random (m, R).
"""
ERRATUM = None


@functools.lru_cache(maxsize=None)
def _integral():
    m, R = sp.symbols("m R", positive=True)
    s, theta, phi = sp.symbols("s theta phi", nonnegative=True)
    r = s * sp.Matrix([sp.sin(theta) * sp.cos(phi), sp.sin(theta) * sp.sin(phi), sp.cos(theta)])
    rho = 3 * m / (4 * sp.pi * R**3)
    integrand = rho * (s**2 * sp.eye(3) - r * r.T) * s**2 * sp.sin(theta)

    def integrate(e):
        e = sp.integrate(sp.expand(e), (phi, 0, 2 * sp.pi))
        e = sp.integrate(sp.expand(e), (theta, 0, sp.pi))
        return sp.integrate(e, (s, 0, R))

    # J is symmetric: integrate the upper triangle only
    J = sp.zeros(3, 3)
    for i in range(3):
        for j in range(i, 3):
            J[i, j] = J[j, i] = integrate(integrand[i, j])
    return (m, R), J


def prove():
    (m, R), J = _integral()
    return c.is_zero(J - sp.Rational(2, 5) * m * R**2 * sp.eye(3))


def cross_check(sphere_inertia=None, samples=20, seed=115):
    """``sphere_inertia`` (default: the reference one) against the integral."""
    if sphere_inertia is None:
        from reference.bodies import sphere_inertia
    args, J = _integral()
    f = sp.lambdify(args, J, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        m, R = gen.uniform(0.1, 3.0, size=2)
        if not c.close(sphere_inertia(m, R), np.array(f(m, R), dtype=float)):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
