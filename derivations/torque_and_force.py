"""Torque and total force: τ = Σ rᵢ × fᵢ, f = Σ fᵢ.

Slides "Drehmoment (torque)" and "Gesamtkraft auf das Objekt": a force fᵢ on particle i exerts the torque
τᵢ = rᵢ × fᵢ about the centre of mass (rᵢ = xᵢ − x is the lever arm); the body feels f = Σ fᵢ and
τ = Σ τᵢ = Σ rᵢ × fᵢ. "Das Drehmoment hängt von der Position ab, wo die Tangentialkraft angreift": unlike
f, τ depends on where the force acts, but only through the part of rᵢ across fᵢ.

These are definitions; what is proven is what they imply and what the simulator relies on:

1. only the point of application across the force matters: (r + λ f) × f = r × f (a force may slide
   along its line of action);
2. about another point O: Σ (xᵢ − O) × fᵢ = τ + (x − O) × f;
3. a uniform field fᵢ = mᵢ g (gravity) gives f = m g and τ = 0, because Σ mᵢ rᵢ = 0 — which is why
   gravity may be applied at the centre of mass with no torque (``reference.effects.Gravity``);
4. internal forces between the particles, fᵢⱼ = λᵢⱼ (xᵢ − xⱼ) = −fⱼᵢ (central, Newton's third law),
   contribute nothing to f and nothing to τ — the "magic" rigid connection drops out of both sums.

Proven with N = 4 particles, general masses, positions and forces. Cross-check:
``reference.effects.Gravity.force_torque`` against the lambdified particle sums for random particle bodies.
"""

from __future__ import annotations

import itertools

import numpy as np
import sympy as sp

from . import _common as c

NAME = "torque_and_force"
TOPIC = "Drehmoment (torque) und Gesamtkraft"
STATEMENT = r"""
f = \sum_i f_i,\;\; \tau = \sum_i r_i\times f_i:\quad (r+\lambda f)\times f = r\times f,\;\;
\sum_i (x_i - O)\times f_i = \tau + (x-O)\times f,\;\;
f_i = m_i g \Rightarrow (f,\tau) = (m g, 0),\;\;
f_{ij} = \lambda_{ij}(x_i - x_j) \Rightarrow \textstyle\sum_{i\ne j} f_{ij} = 0 = \sum_{i\ne j} r_i\times f_{ij}
"""
PROOF = r"""
(1) λ f × f = 0. (2) xᵢ − O = rᵢ + (x − O), and the second part crosses the sum of the forces.
(3) Σ rᵢ × mᵢ g = (Σ mᵢ rᵢ) × g = 0 with the origin at the centre of mass (r̄₄ eliminated by Σ mᵢ r̄ᵢ = 0).
(4) The pair (i, j) gives λᵢⱼ(xᵢ − xⱼ) + λᵢⱼ(xⱼ − xᵢ) = 0 to f, and
(xᵢ − x) × λᵢⱼ(xᵢ − xⱼ) + (xⱼ − x) × λᵢⱼ(xⱼ − xᵢ) = λᵢⱼ (xᵢ − xⱼ) × (xᵢ − xⱼ) = 0 to τ.
All expand to zero vectors for N = 4 particles.
Cross-check: at 20 random particle bodies, `Gravity(g).force_torque` gives the lambdified Σ mᵢ g and
Σ rᵢ × mᵢ g (the latter 0 to round-off) — so applying gravity at the COM is exact, not an approximation.
"""
ERRATUM = None

N = 4


def prove():
    r, f = c.vector("r"), c.vector("f")
    lam = sp.Symbol("lambda", real=True)
    sliding = c.is_zero(c.cross(r + lam * f, f) - c.cross(r, f))

    x, O = c.vector("x"), c.vector("O")
    rs = [c.vector(f"r{i}") for i in range(N)]
    fs = [c.vector(f"f{i}") for i in range(N)]
    ftot = sum(fs, sp.zeros(3, 1))
    tau = sum((c.cross(ri, fi) for ri, fi in zip(rs, fs)), sp.zeros(3, 1))
    about_O = sum((c.cross(x + ri - O, fi) for ri, fi in zip(rs, fs)), sp.zeros(3, 1))
    moved = c.is_zero(about_O - (tau + c.cross(x - O, ftot)))

    masses, rbar = c.particles(N)
    g = c.vector("g")
    m = sum(masses)
    f_grav = sum((mi * g for mi in masses), sp.zeros(3, 1))
    tau_grav = sum((c.cross(ri, mi * g) for mi, ri in zip(masses, rbar)), sp.zeros(3, 1))
    gravity = c.is_zero(f_grav - m * g) and c.is_zero(tau_grav)

    xs = [c.vector(f"x{i}") for i in range(N)]
    f_int = [sp.zeros(3, 1) for _ in range(N)]
    for i, j in itertools.combinations(range(N), 2):
        lij = sp.Symbol(f"lambda_{i}{j}", real=True)
        f_int[i] += lij * (xs[i] - xs[j])  # f_ij, the force of j on i
        f_int[j] += lij * (xs[j] - xs[i])  # f_ji = −f_ij
    internal = c.is_zero(sum(f_int, sp.zeros(3, 1))) and c.is_zero(
        sum((c.cross(xs[i] - x, f_int[i]) for i in range(N)), sp.zeros(3, 1))
    )
    return sliding and moved and gravity and internal


def cross_check(gravity_force_torque=None, samples=20, seed=109):
    """``gravity_force_torque(model, state, g)`` (default: ``reference.effects.Gravity``) against the particle sums."""
    from reference.bodies import Model, particle_body
    from reference.state import State

    if gravity_force_torque is None:
        from reference.effects import Gravity

        def gravity_force_torque(model, state, g):
            return Gravity(np.asarray(g)).force_torque(model, state)

    mi, ri, g = sp.Symbol("m_i", positive=True), c.vector("r"), c.vector("g")
    per_particle = sp.lambdify([mi, list(ri), list(g)], [list(mi * g), list(c.cross(ri, mi * g))], "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        masses, points = c.random_particles(gen)
        m, com, J0 = particle_body(masses, points)
        R = c.random_rotation(gen)
        g = gen.normal(size=3)
        r_world = (points - com) @ R.T  # rᵢ = R r̄ᵢ
        sums = [per_particle(mk, rk, g) for mk, rk in zip(masses, r_world)]
        f_expected = np.sum([np.array(s[0], dtype=float) for s in sums], axis=0)
        tau_expected = np.sum([np.array(s[1], dtype=float) for s in sums], axis=0)
        model = Model.from_bodies(["body"], [m], [J0])
        state = State(x=com[None], R=R[None], p=np.zeros((1, 3)), L=np.zeros((1, 3)))
        f, tau = gravity_force_torque(model, state, g)
        if not (c.close(f[0], f_expected) and c.close(tau[0], tau_expected, atol=1e-12 * m * np.linalg.norm(g))):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
