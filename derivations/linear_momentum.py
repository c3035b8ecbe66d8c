"""Linear momentum: p = Σ mᵢ ẋᵢ = m v, and ṗ = f.

Slides "Der lineare Impuls" and "Wie verändert sich der lineare Impuls über die Zeit?": particle i has
pᵢ = mᵢ ẋᵢ, and the body

    p = Σ mᵢ ẋᵢ = Σ mᵢ (ω × rᵢ + v) = ω × Σ mᵢ rᵢ + v Σ mᵢ = m v,

because Σ mᵢ rᵢ = R Σ mᵢ r̄ᵢ = 0. Then ṗ = m v̇ = m a = f. The second step deserves its reason: each
particle obeys mᵢ ẍᵢ = fᵢ + Σⱼ fᵢⱼ (external force plus the internal forces holding the body together);
summed, the internal forces cancel (``torque_and_force``), and Σ mᵢ ẍᵢ = d/dt Σ mᵢ ẋᵢ = ṗ.

Proven: the slide's chain; and for an *arbitrary* motion x(t), R(t) (nine free functions, R need not
even be a rotation) that Σ mᵢ d/dt(x + R r̄ᵢ) = m ẋ and Σ mᵢ d²/dt²(x + R r̄ᵢ) = m ẍ.
N = 4 particles with general masses, Σ mᵢ r̄ᵢ = 0 imposed by eliminating r̄₄.

Cross-check: ``State.v`` (v = p/m) against the lambdified Σ mᵢ ẋᵢ / m of random particle bodies, and
``reference.dynamics.derivative`` (ẋ = p/m, ṗ = f).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "linear_momentum"
TOPIC = "Der lineare Impuls (linear momentum)"
STATEMENT = r"""
p = \sum_i m_i\dot x_i = \sum_i m_i(\omega\times r_i + v) = \omega\times\sum_i m_i r_i + v\sum_i m_i = m v,
\qquad \dot p = \sum_i m_i \ddot x_i = \sum_i f_i = f
"""
PROOF = r"""
With r̄₄ = −(m₁r̄₁ + m₂r̄₂ + m₃r̄₃)/m₄ and rᵢ = R r̄ᵢ: Σ mᵢ(ω × R r̄ᵢ + v) − m v expands to zero. For any
motion x(t), R(t) (sympy Functions), Σ mᵢ (x + R r̄ᵢ)˙ = m ẋ + Ṙ Σ mᵢ r̄ᵢ and
Σ mᵢ (x + R r̄ᵢ)¨ = m ẍ + R̈ Σ mᵢ r̄ᵢ identically, and Σ mᵢ r̄ᵢ = 0; with mᵢẍᵢ = fᵢ + Σⱼ fᵢⱼ and the
internal forces cancelling (`torque_and_force`), ṗ = f.
Cross-check: 20 random particle bodies with random R, ω, v: p = Σ mᵢẋᵢ (lambdified) fed to `State` gives
`State.v(model) = v`; `derivative(...)` returns ẋ = p/m and ṗ = f.
"""
ERRATUM = None

N = 4


def prove():
    masses, rbar = c.particles(N)
    m = sum(masses)
    omega, v, R = c.vector("omega"), c.vector("v"), c.matrix("R")
    p = sum((mi * (c.cross(omega, R * ri) + v) for mi, ri in zip(masses, rbar)), sp.zeros(3, 1))
    chain = c.is_zero(p - m * v)

    # any motion: the R-terms carry the factor Σ mᵢ r̄ᵢ (kept general here, 0 for the body frame)
    masses, rbar = c.particles(N, constrained=False)
    first_moment = sum((mi * ri for mi, ri in zip(masses, rbar)), sp.zeros(3, 1))
    t = sp.Symbol("t", real=True)
    x_t = sp.Matrix([sp.Function(f"x_{k}")(t) for k in range(1, 4)])
    R_t = sp.Matrix(3, 3, lambda i, j: sp.Function(f"R_{i + 1}{j + 1}")(t))
    xs = [x_t + R_t * ri for ri in rbar]
    momentum = sum((mi * xi.diff(t) for mi, xi in zip(masses, xs)), sp.zeros(3, 1))
    rate = sum((mi * xi.diff(t, 2) for mi, xi in zip(masses, xs)), sp.zeros(3, 1))
    m = sum(masses)
    any_motion = c.is_zero(momentum - (m * x_t.diff(t) + R_t.diff(t) * first_moment)) and c.is_zero(
        rate - (m * x_t.diff(t, 2) + R_t.diff(t, 2) * first_moment)
    )
    return chain and any_motion


def cross_check(derivative=None, samples=20, seed=110):
    """``State.v`` and ``derivative`` (default: ``reference.dynamics.derivative``) against p = Σ mᵢẋᵢ = m v."""
    if derivative is None:
        from reference.dynamics import derivative
    from reference.bodies import Model, particle_body
    from reference.state import State

    mi, omega, v, r = sp.Symbol("m_i", positive=True), c.vector("omega"), c.vector("v"), c.vector("r")
    p_i = sp.lambdify([mi, list(omega), list(v), list(r)], list(mi * (c.cross(omega, r) + v)), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        masses, points = c.random_particles(gen)
        m, com, J0 = particle_body(masses, points)
        R, w, vel = c.random_rotation(gen), gen.normal(size=3), gen.normal(size=3)
        r_world = (points - com) @ R.T
        p = np.sum([np.array(p_i(mk, w, vel, rk), dtype=float) for mk, rk in zip(masses, r_world)], axis=0)
        model = Model.from_bodies(["body"], [m], [J0])
        state = State(x=com[None], R=R[None], p=p[None], L=gen.normal(size=(1, 3)))
        f = gen.normal(size=(1, 3))
        ds = derivative(model, state, f, np.zeros((1, 3)))
        if not (c.close(state.v(model)[0], vel) and c.close(ds.xdot, p[None] / m) and c.close(ds.pdot, f)):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
