"""What makes a matrix a possible inertia tensor: J = Jᵀ, ωᵀJω ≥ 0, and J_xx + J_yy ≥ J_zz.

Not on the slides, but ``reference.bodies.check_inertia`` relies on it to reject the inertia a scene
author types in. From J = Σ mᵢ (rᵢᵀ rᵢ I − rᵢ rᵢᵀ):

    ωᵀ J ω = Σ mᵢ (|rᵢ|²|ω|² − (rᵢ·ω)²) = Σ mᵢ |rᵢ × ω|² ≥ 0            (positive semidefinite)
    J_xx + J_yy − J_zz = Σ mᵢ ((y² + z²) + (x² + z²) − (x² + y²)) = 2 Σ mᵢ zᵢ² ≥ 0,

in every orthonormal frame, in particular the principal one: the principal moments obey the triangle
inequality I₁ + I₂ ≥ I₃. Example of an impossible inertia: diag(1, 1, 3) (positive definite, but no
distribution of mass has it).

Cross-check: ``check_inertia`` accepts the inertias of random particle bodies (also rotated) and the
box and sphere formulas, and rejects diag(1, 1, 3) and an indefinite matrix.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "inertia_triangle_inequality"
TOPIC = "Der Trägheitstensor (zulässige Werte; reference.bodies.check_inertia)"
STATEMENT = r"""
J = J^{\mathsf T},\quad \omega^{\mathsf T}J\omega = \sum_i m_i|r_i\times\omega|^2 \ge 0,\quad
J_{xx}+J_{yy}-J_{zz} = 2\sum_i m_i z_i^2 \ge 0 \;\Rightarrow\; I_1 + I_2 \ge I_3
"""
PROOF = r"""
For N = 4 general particles: J − Jᵀ, ωᵀJω − Σ mᵢ|rᵢ × ω|² (Lagrange's identity) and
J_xx + J_yy − J_zz − 2Σ mᵢ zᵢ² all expand to zero. The bounds hold in any orthonormal frame, hence for the
principal moments (J in its eigenbasis, with any ordering of the axes).
Cross-check: `check_inertia` accepts 20 random particle inertias, rotated as R J0 Rᵀ, and `box_inertia`,
`sphere_inertia`; it raises `InertiaError` for diag(1, 1, 3) and diag(1, −1, 1).
"""
ERRATUM = None

N = 4


def prove():
    masses, rs = c.particles(N, constrained=False)
    omega = c.vector("omega")
    J = sum((mi * (c.dot(ri, ri) * sp.eye(3) - ri * ri.T) for mi, ri in zip(masses, rs)), sp.zeros(3, 3))
    symmetric = c.is_zero(J - J.T)
    energy = sum((mi * c.dot(c.cross(ri, omega), c.cross(ri, omega)) for mi, ri in zip(masses, rs)), sp.Integer(0))
    semidefinite = c.is_zero(c.dot(omega, J * omega) - energy)
    triangle = c.is_zero(J[0, 0] + J[1, 1] - J[2, 2] - 2 * sum(mi * ri[2] ** 2 for mi, ri in zip(masses, rs)))
    return symmetric and semidefinite and triangle


def cross_check(check_inertia=None, samples=20, seed=113):
    """``check_inertia`` (default: the reference one): accepts every possible inertia, rejects impossible ones."""
    from reference.bodies import InertiaError, box_inertia, particle_body, sphere_inertia

    if check_inertia is None:
        from reference.bodies import check_inertia
    gen = c.rng(seed)
    possible = [box_inertia(2.0, [0.1, 0.4, 0.8]), sphere_inertia(1.0, 0.3)]
    for _ in range(samples):
        _, _, J0 = particle_body(*c.random_particles(gen))
        R = c.random_rotation(gen)
        possible.append(R @ J0 @ R.T)
    for J in possible:
        try:
            check_inertia(J)
        except InertiaError:
            return False
    for J in (np.diag([1.0, 1.0, 3.0]), np.diag([1.0, -1.0, 1.0])):
        try:
            check_inertia(J)
        except InertiaError:
            continue
        return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
