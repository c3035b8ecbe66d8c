"""The skew matrix: a × b = [a]× b, and [a]×ᵀ = −[a]×.

Slide "Das Kreuzprodukt kann man darstellen als a× · b": the cross product with a fixed vector a is a
linear map, so it has a matrix,

    [a]× = [[ 0,  −a_z,  a_y],
            [ a_z,  0,  −a_x],
            [−a_y,  a_x,  0 ]],

and that matrix is skew-symmetric: ([a]×)ᵀ = −[a]×. Its vector is read back by ``unskew``.

Cross-check: ``reference.algebra.skew`` and ``unskew`` against the lambdified [a]× and the cross product.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "skew_matrix"
TOPIC = "Das Kreuzprodukt als schief-symmetrische Matrix"
STATEMENT = r"""
a\times b = [a]_\times b,\quad
[a]_\times = \begin{pmatrix}0&-a_z&a_y\\ a_z&0&-a_x\\ -a_y&a_x&0\end{pmatrix},\quad
[a]_\times^{\mathsf T} = -[a]_\times
"""
PROOF = r"""
Multiply out [a]× b and compare with the componentwise cross product (a_y b_z − a_z b_y, …): the
difference is the zero vector for general a, b; [a]×ᵀ + [a]× is the zero matrix. The slide's matrix as
extracted, with "a2" where a_z belongs, fails already for a = e_z (it becomes the zero matrix, though
e_z × e_x = e_y), so "a2" is the extraction's rendering of a_z, not a different formula.
Cross-check: at 20 random a, b, `skew(a) @ b` equals the lambdified [a]× b and `np.cross(a, b)`,
`skew(a).T == -skew(a)`, and `unskew(skew(a)) == a`.
"""
ERRATUM = None
ARTEFACTS = (
    "The extracted matrix reads [[0, −a2, ay], [a2, 0, −ax], [−ay, ax, 0]]: \"a2\" is a_z (the subscript z "
    "came out as 2). Read literally as the second component a_y, the matrix is wrong (for a = e_z it is the "
    "zero matrix), which no slide intends.",
    "\"(ax)T = −ax\" is ([a]×)ᵀ = −[a]×, with the × superscript flattened.",
)


def prove():
    a, b = c.vector("a"), c.vector("b")
    A = c.skew(a)
    product = c.is_zero(A * b - c.cross(a, b))
    antisymmetric = c.is_zero(A.T + A)
    # the extraction read literally: a_z replaced by a_y ("a2") is not the cross product
    literal = A.subs(a[2], a[1])
    literal_fails = not c.is_zero((literal * b - c.cross(a, b)).subs({a[0]: 0, a[1]: 0, a[2]: 1}))
    return product and antisymmetric and literal_fails


def cross_check(skew=None, unskew=None, samples=20, seed=105):
    """``skew``/``unskew`` (default: ``reference.algebra``) against the lambdified [a]×."""
    from reference import algebra

    skew = skew or algebra.skew
    unskew = unskew or algebra.unskew
    a = c.vector("a")
    f = sp.lambdify([list(a)], c.skew(a), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        av, bv = gen.normal(size=3), gen.normal(size=3)
        S = skew(av)
        if not (
            c.close(S, np.array(f(av), dtype=float))
            and c.close(S @ bv, np.cross(av, bv))
            and c.close(S.T, -S)
            and c.close(unskew(S), av)
        ):
            return False
    # vectorised over leading axes, as the simulator uses it: (N, 3) -> (N, 3, 3)
    many = gen.normal(size=(5, 3))
    return c.close(skew(many), np.array([f(v) for v in many], dtype=float))


def derive():
    return c.timed(globals(), prove, cross_check)
