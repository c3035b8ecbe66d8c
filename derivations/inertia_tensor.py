"""The inertia tensor: L = J ω with J = Σ −mᵢ [rᵢ]×[rᵢ]× = Σ mᵢ (rᵢᵀrᵢ I − rᵢrᵢᵀ), and its components.

Slides "Wegen unserer Annahme, dass v = 0, gilt ..." and "J kann man auch so schreiben": with ẋᵢ = ω × rᵢ,

    L = Σ rᵢ × (mᵢ ẋᵢ) = Σ mᵢ rᵢ × (ω × rᵢ) = Σ −mᵢ rᵢ × (rᵢ × ω) = (Σ −mᵢ [rᵢ]×[rᵢ]×) ω = J ω,

    J = Σ mᵢ ((rᵢᵀ rᵢ) I − rᵢ rᵢᵀ) = Σ mᵢ [[r_y² + r_z², −r_x r_y, −r_x r_z],
                                        [−r_y r_x, r_x² + r_z², −r_y r_z],
                                        [−r_z r_x, −r_z r_y, r_x² + r_y²]].

The slide assumes v = 0. It is not needed for L about the centre of mass: the extra term is
Σ rᵢ × mᵢ v = (Σ mᵢ rᵢ) × v = 0.

Erratum (misleading): the state slide says l "entspricht Winkelgeschwindigkeit". L determines ω
(ω = J⁻¹L), but it is not parallel to ω unless ω is a principal axis: for J = diag(1, 2, 3) and
ω = (1, 1, 0), L = (1, 2, 0) and L × ω = (0, 0, −1) ≠ 0. Code that takes ω ∥ L (ω = L/I) is wrong for every
body that is not a sphere-like one.

Cross-check: ``reference.bodies.particle_body`` (J0) against the lambdified sum, and
L = Σ rᵢ × mᵢ ẋᵢ of the moving particles against ``reference.state.inertia_world(R, J0) @ ω`` and
``State.omega``.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "inertia_tensor"
TOPIC = "Der Trägheitstensor (inertia tensor)"
STATEMENT = r"""
L = \sum_i r_i\times m_i(\omega\times r_i + v) = J\omega,\quad
J = \sum_i -m_i[r_i]_\times[r_i]_\times = \sum_i m_i\big(r_i^{\mathsf T}r_i\,I - r_i r_i^{\mathsf T}\big)
= \sum_i m_i\begin{pmatrix} r_{iy}^2+r_{iz}^2 & -r_{ix}r_{iy} & -r_{ix}r_{iz}\\
 -r_{iy}r_{ix} & r_{ix}^2+r_{iz}^2 & -r_{iy}r_{iz}\\ -r_{iz}r_{ix} & -r_{iz}r_{iy} & r_{ix}^2+r_{iy}^2\end{pmatrix}
"""
PROOF = r"""
Per particle, r × (ω × r) = −r × (r × ω) = −[r]×[r]× ω, and −[r]×² = (rᵀr) I − r rᵀ = the component
matrix (three matrices of zeros for general r). For N = 4 general particles,
Σ rᵢ × mᵢ(ω × rᵢ + v) − J ω − (Σ mᵢ rᵢ) × v expands to zero, and Σ mᵢ rᵢ = 0 in the body frame, so L = Jω
with or without the slide's v = 0. L ∥ ω fails for J = diag(1, 2, 3), ω = (1, 1, 0).
Cross-check: at 20 random particle bodies, `particle_body` returns the lambdified J0; after a random
rotation R and random ω, v, the particles' Σ rᵢ × mᵢẋᵢ equals `inertia_world(R, J0) @ ω`, and `State.omega`
gives ω back from that L.
"""
ERRATUM = (
    "Misleading: the state slide says l (angular momentum) \"entspricht Winkelgeschwindigkeit\", as p "
    "\"entspricht linearer Geschwindigkeit\". But p = m v is parallel to v, while L = J ω is parallel to ω "
    "only along a principal axis. Counterexample: J = diag(1, 2, 3), ω = (1, 1, 0) gives L = (1, 2, 0), "
    "L × ω = (0, 0, −1) ≠ 0. ω must be computed as J⁻¹ L, never as L divided by one moment of inertia (L/J_e)."
)

N = 4


def _component_matrix(r):
    x, y, z = r
    return sp.Matrix(
        [[y**2 + z**2, -x * y, -x * z], [-y * x, x**2 + z**2, -y * z], [-z * x, -z * y, x**2 + y**2]]
    )


def _particle_inertia(m, r):
    return m * (c.dot(r, r) * sp.eye(3) - r * r.T)


def prove():
    r, omega, v = c.vector("r"), c.vector("omega"), c.vector("v")
    S = c.skew(r)
    per_particle = (
        c.is_zero(c.cross(r, c.cross(omega, r)) - (-S * S * omega))
        and c.is_zero(-S * S - (c.dot(r, r) * sp.eye(3) - r * r.T))
        and c.is_zero(-S * S - _component_matrix(r))
    )
    masses, rs = c.particles(N, constrained=False)
    J = sum((_particle_inertia(mi, ri) for mi, ri in zip(masses, rs)), sp.zeros(3, 3))
    first_moment = sum((mi * ri for mi, ri in zip(masses, rs)), sp.zeros(3, 1))
    L = sum((c.cross(ri, mi * (c.cross(omega, ri) + v)) for mi, ri in zip(masses, rs)), sp.zeros(3, 1))
    body = c.is_zero(L - (J * omega + c.cross(first_moment, v)))
    # the erratum's counterexample: L = J ω is not parallel to ω
    L_ex = sp.diag(1, 2, 3) * sp.Matrix([1, 1, 0])
    not_parallel = c.cross(L_ex, sp.Matrix([1, 1, 0])) == sp.Matrix([0, 0, -1])
    return per_particle and body and not_parallel


def cross_check(particle_body=None, samples=20, seed=112):
    """``particle_body`` (default: the reference one), ``inertia_world`` and ``State.omega`` against L = Jω."""
    if particle_body is None:
        from reference.bodies import particle_body
    from reference.bodies import Model
    from reference.state import State, inertia_world

    mi, r, omega, v = sp.Symbol("m_i", positive=True), c.vector("r"), c.vector("omega"), c.vector("v")
    J_i = sp.lambdify([mi, list(r)], _particle_inertia(mi, r), "numpy")
    L_i = sp.lambdify([mi, list(r), list(omega), list(v)], list(c.cross(r, mi * (c.cross(omega, r) + v))), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        masses, points = c.random_particles(gen)
        m, com, J0 = particle_body(masses, points)
        rbar = points - com
        J0_expected = np.sum([np.array(J_i(mk, rk), dtype=float) for mk, rk in zip(masses, rbar)], axis=0)
        R, w, vel = c.random_rotation(gen), gen.normal(size=3), gen.normal(size=3)
        r_world = rbar @ R.T
        L = np.sum([np.array(L_i(mk, rk, w, vel), dtype=float) for mk, rk in zip(masses, r_world)], axis=0)
        model = Model.from_bodies(["body"], [m], [J0])
        state = State(x=com[None], R=R[None], p=(m * vel)[None], L=L[None])
        if not (
            c.close(J0, J0_expected)
            and c.close(inertia_world(R, J0) @ w, L)
            and c.close(state.omega(model)[0], w, rtol=1e-9)
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
