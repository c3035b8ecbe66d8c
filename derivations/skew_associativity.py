"""Associativity with the skew notation, against the cross product's non-associativity.

Slide "Diese Darstellung hat viele Vorteile": the slide contrasts

    aᵀ·(b × c) ≠ (aᵀ·b) × c        but    aᵀ·(b× · c) = (aᵀ · b×) · c
    a × (b × c) ≠ (a × b) × c       but    a× (b× c) = (a× b×) c

and concludes "bei der Schreibweise mit schief-symmetrischer Matrix gilt die Assoziativität".

What the slide claims is true, read correctly: "a× b× c" is the product of the *matrices* [a]× and [b]×
applied to c, and matrix products are associative, so [a]×([b]× c) = ([a]×[b]×) c and
aᵀ([b]× c) = (aᵀ[b]×) c. The cross product itself is not associative:
a × (b × c) − (a × b) × c = (b·c) a − (a·b) c, which is not zero in general
(a = b = e_x, c = e_y: −e_y versus 0). And the product of two skew matrices is not the skew matrix of
the cross product: [a]×[b]× = b aᵀ − (a·b) I, whereas [a × b]× = [a]×[b]× − [b]×[a]× = b aᵀ − a bᵀ. So
"(a× b×)" must not be read as "(a × b)×". In the first line, (aᵀ·b) × c is not defined at all (a
scalar cannot be crossed with a vector): that "≠" contrasts the groupings, not two values.

Cross-check: ``reference.algebra.skew`` reproduces all four identities at random vectors.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "skew_associativity"
TOPIC = "Vorteile der Schreibweise mit schief-symmetrischer Matrix (Assoziativität)"
STATEMENT = r"""
a\times(b\times c) = ([a]_\times[b]_\times)\,c,\quad
a^{\mathsf T}(b\times c) = (a^{\mathsf T}[b]_\times)\,c,\quad
a\times(b\times c) - (a\times b)\times c = (b\cdot c)\,a - (a\cdot b)\,c,\quad
[a\times b]_\times = [a]_\times[b]_\times - [b]_\times[a]_\times
"""
PROOF = r"""
The two "associativity" claims are matrix associativity: [a]×([b]× c) − ([a]×[b]×) c and
aᵀ([b]× c) − (aᵀ[b]×) c expand to zero. For the vectors, both double cross products follow the
bac–cab rule (a × (b × c) = b(a·c) − c(a·b), (a × b) × c = b(a·c) − a(b·c)); their difference
(b·c) a − (a·b) c is nonzero for a = b = e_x, c = e_y. Also [a]×[b]× = b aᵀ − (a·b) I and the commutator
formula for [a × b]× expand to zero, while [a]×[b]× − [a × b]× = a bᵀ − (a·b) I does not.
Cross-check: at 20 random a, b, c, `skew(a) @ skew(b) @ c == np.cross(a, np.cross(b, c))`, the
commutator formula, and the non-associativity difference, with `reference.algebra.skew`.
"""
ERRATUM = None
ARTEFACTS = (
    "\"aT ·(b × c) �= (aT ·b)× c\": � is the extraction's ≠. The right-hand side is a scalar crossed with a "
    "vector, i.e. not defined; the line contrasts groupings rather than stating an inequality of values.",
)


def prove():
    a, b, cc = c.vector("a"), c.vector("b"), c.vector("c")
    A, B = c.skew(a), c.skew(b)
    claims = c.is_zero(c.cross(a, c.cross(b, cc)) - (A * B) * cc) and c.is_zero(
        (a.T * (B * cc)) - (a.T * B) * cc
    )
    difference = c.cross(a, c.cross(b, cc)) - c.cross(c.cross(a, b), cc)
    bac_cab = c.is_zero(difference - (c.dot(b, cc) * a - c.dot(a, b) * cc))
    e = sp.eye(3)
    counterexample = difference.subs(dict(zip(list(a) + list(b) + list(cc), list(e[:, 0]) * 2 + list(e[:, 1]))))
    not_associative = counterexample == sp.Matrix([0, -1, 0])
    skew_products = c.is_zero(A * B - (b * a.T - c.dot(a, b) * sp.eye(3))) and c.is_zero(
        c.skew(c.cross(a, b)) - (A * B - B * A)
    )
    not_skew_of_cross = not c.is_zero(A * B - c.skew(c.cross(a, b)))
    return claims and bac_cab and not_associative and skew_products and not_skew_of_cross


def cross_check(skew=None, samples=20, seed=106):
    """``skew`` (default: ``reference.algebra.skew``) against the four identities."""
    if skew is None:
        from reference.algebra import skew
    a, b, cc = c.vector("a"), c.vector("b"), c.vector("c")
    diff = sp.lambdify([list(a), list(b), list(cc)], list(c.dot(b, cc) * a - c.dot(a, b) * cc), "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        av, bv, cv = gen.normal(size=(3, 3))
        A, B = skew(av), skew(bv)
        if not (
            c.close(A @ B @ cv, np.cross(av, np.cross(bv, cv)))
            and c.close(av @ (B @ cv), (av @ B) @ cv)
            and c.close(skew(np.cross(av, bv)), A @ B - B @ A)
            and c.close(
                np.cross(av, np.cross(bv, cv)) - np.cross(np.cross(av, bv), cv),
                np.array(diff(av, bv, cv), dtype=float),
            )
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
