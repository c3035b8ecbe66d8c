"""Angular momentum: L = Σ rᵢ × pᵢ, and L̇ = τ because Σ ṙᵢ × pᵢ = 0.

Slides "Der Drehimpuls (angular momentum)": particle i has lᵢ = rᵢ × pᵢ = mᵢ rᵢ × ẋᵢ, the body L = Σ lᵢ, and

    L̇ = Σ ṙᵢ × pᵢ + Σ rᵢ × ṗᵢ = Σ rᵢ × fᵢ = τ,   with   Σ ṙᵢ × pᵢ = Σ (ẋᵢ − ẋ) × mᵢẋᵢ = 0   (*)

The slide proves (*) under its assumption that the centre of mass rests at the origin (ẋ = 0), so that
Σ ẋᵢ × mᵢẋᵢ = 0 term by term. The assumption is not needed: in general
Σ (ẋᵢ − v) × mᵢ ẋᵢ = −v × Σ mᵢ ẋᵢ = −v × m v = 0, so L about the moving centre of mass obeys L̇ = τ too —
which is what the simulator integrates. And Σ rᵢ × ṗᵢ = τ needs the internal forces to be central
(``torque_and_force``), so that they exert no net torque.

Proven for an arbitrary motion x(t), R(t) (free functions): Σ ṙᵢ × pᵢ = 0 and L̇ = Σ rᵢ × mᵢ ẍᵢ;
N = 4 general particles (the first moment Σ mᵢ r̄ᵢ kept as a factor, then set to 0).

Cross-check: ``reference.dynamics.derivative`` returns L̇ = τ at random states.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "angular_momentum"
TOPIC = "Der Drehimpuls (angular momentum)"
STATEMENT = r"""
L = \sum_i r_i\times p_i,\quad
\dot L = \underbrace{\sum_i \dot r_i\times p_i}_{=\,-v\times m v\,=\,0} + \sum_i r_i\times \dot p_i
= \sum_i r_i \times f_i = \tau
"""
PROOF = r"""
With xᵢ = x(t) + R(t) r̄ᵢ, rᵢ = R r̄ᵢ, pᵢ = mᵢ ẋᵢ (x and the nine entries of R free functions of t):
Σ ṙᵢ × pᵢ = Σ mᵢ (Ṙ r̄ᵢ) × ẋ + Σ mᵢ (Ṙ r̄ᵢ) × (Ṙ r̄ᵢ) = (Ṙ Σ mᵢ r̄ᵢ) × ẋ, which vanishes because
Σ mᵢ r̄ᵢ = 0; and d/dt Σ rᵢ × pᵢ = Σ ṙᵢ × pᵢ + Σ rᵢ × mᵢẍᵢ (product rule). Both differences expand to
zero vectors for general particles. No assumption ẋ = 0 is used (the slide makes one). With
mᵢẍᵢ = fᵢ + Σⱼ fᵢⱼ and central internal forces (`torque_and_force`), L̇ = Σ rᵢ × fᵢ = τ.
Cross-check: at 20 random states of 3 bodies, `derivative(model, state, f, τ).Ldot == τ`.
"""
ERRATUM = None

N = 4


def prove():
    # unconstrained particles: the proof shows where Σ mᵢ r̄ᵢ enters, then sets it to 0
    masses, rbar = c.particles(N, constrained=False)
    first_moment = sum((mi * ri for mi, ri in zip(masses, rbar)), sp.zeros(3, 1))  # Σ mᵢ r̄ᵢ
    t = sp.Symbol("t", real=True)
    x_t = sp.Matrix([sp.Function(f"x_{k}")(t) for k in range(1, 4)])
    R_t = sp.Matrix(3, 3, lambda i, j: sp.Function(f"R_{i + 1}{j + 1}")(t))
    rs = [R_t * ri for ri in rbar]  # rᵢ = R r̄ᵢ
    ps = [mi * (x_t + ri).diff(t) for mi, ri in zip(masses, rs)]  # pᵢ = mᵢ ẋᵢ
    L = sum((c.cross(ri, pi) for ri, pi in zip(rs, ps)), sp.zeros(3, 1))
    star = sum((c.cross(ri.diff(t), pi) for ri, pi in zip(rs, ps)), sp.zeros(3, 1))  # Σ ṙᵢ × pᵢ
    # (*) Σ ṙᵢ × pᵢ = (Ṙ Σ mᵢ r̄ᵢ) × ẋ, which is 0 because Σ mᵢ r̄ᵢ = 0 (ẋ = 0 is not needed)
    star_vanishes = c.is_zero(star - c.cross(R_t.diff(t) * first_moment, x_t.diff(t)))
    torque = sum((c.cross(ri, mi * (x_t + ri).diff(t, 2)) for mi, ri in zip(masses, rs)), sp.zeros(3, 1))
    rate = c.is_zero(L.diff(t) - star - torque)  # L̇ = Σ ṙᵢ × pᵢ + Σ rᵢ × ṗᵢ
    return star_vanishes and rate


def cross_check(derivative=None, samples=20, seed=111):
    """``derivative`` (default: ``reference.dynamics.derivative``) against L̇ = τ."""
    if derivative is None:
        from reference.dynamics import derivative

    gen = c.rng(seed)
    n = 3
    for _ in range(samples):
        model = c.random_model(gen, n)
        state = c.random_state(gen, n)
        tau = gen.normal(size=(n, 3))
        if not c.close(derivative(model, state, np.zeros((n, 3)), tau).Ldot, tau):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
