"""The velocity of a body point: ẋᵢ = ω × (xᵢ − x) + v = ω × rᵢ + v.

Slide "Die Geschwindigkeit eines Punktes": with xᵢ(t) = R(t) r̄ᵢ + x(t),

    ẋᵢ = Ṙ r̄ᵢ + ẋ = [ω]× R r̄ᵢ + v = ω × (R r̄ᵢ + x − x) + v = ω × (xᵢ − x) + v,

and with rᵢ = xᵢ − x, ẋᵢ = ω × rᵢ + v. (Translation and rotation superpose: a purely translating body,
ω = 0, has ẋᵢ = v for every point, as on the slide "Die lineare Geschwindigkeit".)

Proven for the actual motion x(t) = x₀ + v t, R(t) = exp(t[ω]×) R₀ at every t, and for the slide's
chain with Ṙ = [ω]× R and a general matrix R.

Cross-check: ``reference.collision.impulse.point_velocity`` against the lambdified ω × rᵢ + v, and against
a central difference of a body point moved by ``exp_so3``.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "point_velocity"
TOPIC = "Die Geschwindigkeit eines Punktes"
STATEMENT = r"""
x_i = R\bar r_i + x \;\Rightarrow\;
\dot x_i = \dot R\,\bar r_i + \dot x = [\omega]_\times R\,\bar r_i + v = \omega\times(x_i - x) + v = \omega\times r_i + v
"""
PROOF = r"""
Substitute Ṙ = [ω]× R (`rotation_derivative`) and ẋ = v: [ω]× R r̄ᵢ = ω × (R r̄ᵢ) = ω × (xᵢ − x), which is
the slide's "+ x − x" step; the difference expands to zero for general R, r̄ᵢ, ω, v. For the motion
x(t) = x₀ + vt, R(t) = exp(t[ω]×)R₀, d/dt xᵢ(t) − (ω × (xᵢ(t) − x(t)) + v) reduces to zero at every t
(sin and cos of ‖ω‖t replaced by symbols S, C after differentiating).
Cross-check: at 20 random (v, ω, r̄, R₀), `point_velocity(v, ω, R₀ r̄)` equals the lambdified formula and
the central difference of `exp_so3(tω) R₀ r̄ + x₀ + tv` at t = 0; also vectorised over 5 points.
"""
ERRATUM = None
ARTEFACTS = (
    "\"xi(t) = R(t)xi + x(t)\" and \"ẋi = Ṙ xi + ẋ\" lost the bar of body coordinates on the right: "
    "xᵢ(t) = R(t) x̄ᵢ + x(t), ẋᵢ = Ṙ x̄ᵢ + ẋ.",
)


def _formula():
    omega, v, r = c.vector("omega"), c.vector("v"), c.vector("r")
    return (omega, v, r), c.cross(omega, r) + v


def prove():
    omega, v, rbar, x = c.vector("omega"), c.vector("v"), c.vector("rbar"), c.vector("x")
    R = c.matrix("R")
    chain = c.is_zero((c.skew(omega) * R * rbar + v) - (c.cross(omega, (R * rbar + x) - x) + v))

    # the motion: x(t) = x₀ + v t, R(t) = exp(t[ω]×) R₀; only r₀ = R₀ r̄ᵢ enters
    t = sp.Symbol("t", real=True)
    S, C = sp.symbols("S C", real=True)
    s = sp.Symbol("s", positive=True)  # s = ‖ω‖
    Rt, _ = c.rodrigues(omega, t, norm=s)
    r0, x0 = c.vector("r0"), c.vector("x0")
    xt = x0 + v * t
    xi = Rt * r0 + xt
    trig = {sp.sin(s * t): S, sp.cos(s * t): C}
    motion = c.is_zero_given_norm(xi.diff(t).xreplace(trig) - (c.cross(omega, xi - xt) + v).xreplace(trig), s, omega)
    return chain and motion


def cross_check(point_velocity=None, samples=20, seed=108):
    """``point_velocity`` (default: the reference one) against ω × r + v and a finite difference."""
    if point_velocity is None:
        from reference.collision.impulse import point_velocity
    from reference.algebra import exp_so3

    args, expr = _formula()
    f = sp.lambdify([list(a) for a in args], list(expr), "numpy")
    gen = c.rng(seed)
    h = c.FD_STEP
    for _ in range(samples):
        w, v, rbar, x0 = gen.normal(size=(4, 3))
        R0 = c.random_rotation(gen)
        r = R0 @ rbar
        moved = lambda t: exp_so3(t * w) @ R0 @ rbar + x0 + t * v  # noqa: E731  xᵢ(t)
        fd = (moved(h) - moved(-h)) / (2 * h)
        expected = np.array(f(w, v, r), dtype=float)
        if not (
            c.close(point_velocity(v, w, r), expected)
            and c.close(fd, expected, rtol=c.TOL_FINITE_DIFFERENCE, atol=c.TOL_FINITE_DIFFERENCE)
        ):
            return False
    W, V, Rr = gen.normal(size=(3, 5, 3))
    return c.close(point_velocity(V, W, Rr), np.array([f(*z) for z in zip(W, V, Rr)], dtype=float))


def derive():
    return c.timed(globals(), prove, cross_check)
