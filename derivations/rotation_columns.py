"""The columns of R are the body axes in world coordinates; xᵢ(t) = R(t) r̄ᵢ + x(t).

Slide "Die Position eines Punktes zur Zeit t" / "Die geometrische Interpretation der Matrix R(t)": the
body's x axis is a = (1, 0, 0) in body coordinates, and R(t) a is the first column of R(t); likewise for
b and c. Hence R(t) = [a(t) b(t) c(t)] column by column, and a particle with body coordinates r̄ᵢ is at

    xᵢ(t) = R(t) r̄ᵢ + x(t) = x(t) + r̄ᵢ₁ a(t) + r̄ᵢ₂ b(t) + r̄ᵢ₃ c(t),

i.e. one walks from the centre of mass along the world body axes by the body coordinates.

The scenes give orientations as unit quaternions q = (w, x, y, z) (body → world). The proof also shows
that the columns of the quaternion's rotation matrix are the rotated axes q eₖ q̄, which pins down the
convention of ``reference.algebra.quat_wxyz_to_matrix`` (and the (w, x, y, z) order).

Cross-check: ``quat_wxyz_to_matrix`` at random quaternions against the lambdified q eₖ q̄, and the
particle positions it gives.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from sympy.algebras.quaternion import Quaternion

from . import _common as c

NAME = "rotation_columns"
TOPIC = "Die geometrische Interpretation der Matrix R(t)"
STATEMENT = r"""
R\,e_k = \text{column } k \text{ of } R,\qquad
x_i(t) = R(t)\,\bar r_i + x(t) = x(t) + \textstyle\sum_k \bar r_{ik}\, R(t) e_k,\qquad
R(q)\,e_k = q\,e_k\,\bar q / |q|^2
"""
PROOF = r"""
For a general 3×3 matrix, R eₖ picks column k, and R r̄ = Σₖ r̄ₖ R eₖ by linearity (a matrix of zeros).
For the quaternion q = (w, x, y, z), the Hamilton product q (0, eₖ) q̄ / |q|² equals column k of the
rotation matrix R(q) used throughout (`_common.quaternion_rotation`), entry by entry.
Cross-check: at 20 random unit quaternions, `quat_wxyz_to_matrix(q)` has the lambdified q eₖ q̄ as its
columns, and R r̄ + x is the walk along the axes.
"""
ERRATUM = None
ARTEFACTS = (
    "The slide's \"x(t) = R(t)xi + x(t)\" lost the index i and the bar: it is xᵢ(t) = R(t) x̄ᵢ + x(t).",
)


def _rotated_axes():
    """The three rotated axes q eₖ q̄ / |q|² (Hamilton products), as the columns of a 3×3 matrix."""
    w, x, y, z = q = sp.symbols("q_w q_x q_y q_z", real=True)
    quat = Quaternion(w, x, y, z)
    n2 = w**2 + x**2 + y**2 + z**2
    cols = []
    for k in range(3):
        e = [0, 0, 0]
        e[k] = 1
        rotated = quat * Quaternion(0, *e) * quat.conjugate()
        cols.append([rotated.b / n2, rotated.c / n2, rotated.d / n2])
    return sp.Matrix(cols).T, q


def prove():
    R = c.matrix("R")
    rbar, x = c.vector("rbar"), c.vector("x")
    columns = all(c.is_zero(R * sp.eye(3)[:, k] - R[:, k]) for k in range(3))
    walk = c.is_zero((R * rbar + x) - (x + sum((rbar[k] * (R * sp.eye(3)[:, k]) for k in range(3)), sp.zeros(3, 1))))

    axes, q = _rotated_axes()
    Rq, _ = c.quaternion_rotation(q)
    quaternion = c.is_zero(axes - Rq)
    return columns and walk and quaternion


def cross_check(quat_to_matrix=None, samples=20, seed=102):
    """``quat_to_matrix`` (default: ``reference.algebra.quat_wxyz_to_matrix``) against q eₖ q̄."""
    if quat_to_matrix is None:
        from reference.algebra import quat_wxyz_to_matrix as quat_to_matrix
    axes, q = _rotated_axes()
    f = sp.lambdify(q, axes, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        qv = gen.normal(size=4)
        qv /= np.linalg.norm(qv)
        R = quat_to_matrix(qv)
        rbar, x = gen.normal(size=3), gen.normal(size=3)
        walk = x + rbar[0] * R[:, 0] + rbar[1] * R[:, 1] + rbar[2] * R[:, 2]
        if not (c.close(R, np.array(f(*qv), dtype=float)) and c.close(R @ rbar + x, walk)):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
