"""The centre of mass in world coordinates, and Σ mᵢ r̄ᵢ = 0 in body coordinates.

Slide "Position, Orientierung, Koordinatensysteme": the body is made of particles i with mass mᵢ, at r̄ᵢ in
body coordinates and xᵢ(t) in world coordinates. The body frame is chosen with its origin at the centre
of mass, i.e. so that Σ mᵢ r̄ᵢ = 0, and the centre of mass in world coordinates is
x(t) = (1/m) Σ mᵢ xᵢ(t), m = Σ mᵢ.

Two facts are proven:

1. Choosing the body origin at c = (1/m) Σ mᵢ x̄ᵢ (for particles given at x̄ᵢ in any body-aligned frame) and
   r̄ᵢ = x̄ᵢ − c gives Σ mᵢ r̄ᵢ = 0.
2. With that choice and xᵢ = R r̄ᵢ + x, the world centre of mass (1/m) Σ mᵢ xᵢ is x, for any matrix R: the
   state's x *is* the centre of mass.

The sympy proof uses N = 4 particles with general masses and positions; no step uses the value of N.
Cross-check: ``reference.bodies.particle_body`` (its returned centre, and Σ mᵢ r̄ᵢ = 0 for its r̄ᵢ).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "centre_of_mass"
TOPIC = "Position, Orientierung, Koordinatensysteme (Masseschwerpunkt)"
STATEMENT = r"""
\bar r_i = \bar x_i - \tfrac{1}{m}\sum_j m_j \bar x_j \;\Rightarrow\; \sum_i m_i \bar r_i = 0,
\qquad x_i = R\,\bar r_i + x \;\Rightarrow\; \tfrac{1}{m}\sum_i m_i x_i = x,\quad m = \sum_i m_i
"""
PROOF = r"""
Σ mᵢ (x̄ᵢ − c) = Σ mᵢ x̄ᵢ − m c = 0 for c = (1/m) Σ mⱼ x̄ⱼ. Then
(1/m) Σ mᵢ (R r̄ᵢ + x) = (1/m) R (Σ mᵢ r̄ᵢ) + x = x; R need not even be a rotation.
sympy: N = 4 general particles, both differences expand to the zero vector.
Cross-check: `particle_body` returns c and J0 about it; at 20 random bodies its centre equals the
lambdified c, Σ mᵢ r̄ᵢ vanishes, and the world centre of the moved particles is x.
"""
ERRATUM = None
ARTEFACTS = (
    "The slide prints Σ mᵢ xᵢ = 0 without the bar of body coordinates; the text (\"in Objektkoordinaten\") "
    "makes clear that Σ mᵢ x̄ᵢ = 0 is meant (in world coordinates it would put the centre of mass at the "
    "world origin).",
)

N = 4


def _centre_symbolic():
    masses, xbar = c.particles(N, constrained=False)
    m = sum(masses)
    centre = sum((mi * xi for mi, xi in zip(masses, xbar)), sp.zeros(3, 1)) / m
    return masses, xbar, centre


def prove():
    masses, xbar, centre = _centre_symbolic()
    m = sum(masses)
    rbar = [xi - centre for xi in xbar]
    first = sum((mi * ri for mi, ri in zip(masses, rbar)), sp.zeros(3, 1))

    # with the origin at the centre of mass (r̄ₙ eliminated through Σ mᵢ r̄ᵢ = 0), move the body by R, x
    masses, rbar = c.particles(N, constrained=True)
    m = sum(masses)
    R, x = c.matrix("R"), c.vector("x")
    world = [R * ri + x for ri in rbar]
    second = sum((mi * xi for mi, xi in zip(masses, world)), sp.zeros(3, 1)) - m * x  # m·(centre − x)
    return c.is_zero(first) and c.is_zero(second)


def cross_check(particle_body=None, samples=20, seed=101):
    """``particle_body`` (default: the reference one) against the lambdified centre of mass."""
    if particle_body is None:
        from reference.bodies import particle_body
    masses, xbar, centre = _centre_symbolic()
    f = sp.lambdify([masses, [list(x) for x in xbar]], list(centre), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        mi = gen.uniform(0.5, 2.0, size=N)
        pts = gen.normal(size=(N, 3))
        m, com, _ = particle_body(mi, pts)
        rbar = pts - com
        R, x = c.random_rotation(gen), gen.normal(size=3)
        world = rbar @ R.T + x  # xᵢ = R r̄ᵢ + x
        if not (
            c.close(m, mi.sum())
            and c.close(com, np.array(f(mi, pts), dtype=float))
            and c.close(mi @ rbar, np.zeros(3))
            and c.close(mi @ world / m, x)
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
