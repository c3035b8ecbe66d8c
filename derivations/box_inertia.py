"""The inertia of a uniform box: J0 = (m/12) diag(b² + c², a² + c², a² + b²).

Not on the slides (they derive J for particles); ``reference.bodies.box_inertia`` is the default inertia
of a scene's box. The particle sum becomes an integral over the solid with density ρ = m/(abc):

    J0 = ∫ ρ (rᵀr I − r rᵀ) dV   over   [−a/2, a/2] × [−b/2, b/2] × [−c/2, c/2],

and the box's symmetry kills the products of inertia (∫ x y dV = 0, ...).

Cross-check: ``box_inertia(m, (a, b, c))`` against the lambdified integral at random sizes and masses,
and against the particle inertia of a uniform grid of points filling the box.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp

from . import _common as c

NAME = "box_inertia"
TOPIC = "Der Trägheitstensor (Quader; reference.bodies.box_inertia)"
STATEMENT = r"""
\int_{\text{box}} \frac{m}{abc}\big(r^{\mathsf T}r\,I - r r^{\mathsf T}\big)\,dV
= \frac{m}{12}\operatorname{diag}\!\big(b^2+c^2,\; a^2+c^2,\; a^2+b^2\big)
"""
PROOF = r"""
Integrate the nine polynomial entries over the box (sympy `integrate`): ∫ x² dV = a³bc/12 and cyclic,
∫ x y dV = 0 and cyclic; with ρ = m/(abc) the difference to (m/12) diag(b² + c², a² + c², a² + b²) is the
zero matrix for general a, b, c, m > 0.
Cross-check: `box_inertia` equals the lambdified integral at 20 random (m, a, b, c), and `particle_body` of
n³ = 20³ equal particles at the midpoints of a grid filling the box gives exactly (1 − 1/n²) times it
(the mean of the squared midpoints along an edge a is a²/12 · (1 − 1/n²)).
"""
ERRATUM = None

# n³ equal particles at the midpoints of a grid filling the box: the mean of the squared midpoints along
# an edge of length a is a²/12 · (1 − 1/n²), so the grid's inertia is exactly (1 − 1/n²) times the box's.
GRID = 20


@functools.lru_cache(maxsize=None)
def _integral():
    m, a, b, cc = sp.symbols("m a b c", positive=True)
    x, y, z = r = sp.Matrix(sp.symbols("x y z", real=True))
    rho = m / (a * b * cc)
    integrand = rho * (c.dot(r, r) * sp.eye(3) - r * r.T)
    J = integrand.applyfunc(
        lambda e: sp.integrate(e, (x, -a / 2, a / 2), (y, -b / 2, b / 2), (z, -cc / 2, cc / 2))
    )
    return (m, a, b, cc), J


def prove():
    (m, a, b, cc), J = _integral()
    return c.is_zero(J - m / 12 * sp.diag(b**2 + cc**2, a**2 + cc**2, a**2 + b**2))


def cross_check(box_inertia=None, samples=20, seed=114):
    """``box_inertia`` (default: the reference one) against the integral and a particle grid."""
    if box_inertia is None:
        from reference.bodies import box_inertia
    from reference.bodies import particle_body

    args, J = _integral()
    f = sp.lambdify(args, J, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        m, *size = gen.uniform(0.1, 3.0, size=4)
        if not c.close(box_inertia(m, size), np.array(f(m, *size), dtype=float)):
            return False
    m, size = 2.0, np.array([0.1, 0.4, 0.8])
    axes = [(np.arange(GRID) + 0.5) / GRID * s - s / 2 for s in size]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    _, _, J_grid = particle_body(np.full(len(points), m / len(points)), points)
    return c.close(J_grid, (1.0 - 1.0 / GRID**2) * box_inertia(m, size), atol=c.TOL_ATOL * m)


def derive():
    return c.timed(globals(), prove, cross_check)
