"""The unit of ‖ω‖ is radians per second, not revolutions per second (erratum).

Slide "Die Winkelgeschwindigkeit (angular velocity)": ω(t) is the axis of rotation at time t, and ‖ω(t)‖
the speed of rotation, "Einheit ist Umdrehungen/sec" (revolutions per second).

At constant ω the orientation after time t is the rotation exp(t[ω]×) (Rodrigues' formula, see
``_common.rodrigues``): a turn about ω/‖ω‖ by the angle ‖ω‖ t. Its trace is 1 + 2 cos(‖ω‖ t), so the
angle grows at ‖ω‖ radians per second, and the body is back at its start after T = 2π/‖ω‖ — one
revolution takes 2π/‖ω‖ seconds, i.e. ‖ω‖/(2π) revolutions per second. Equivalently, a point at distance
|b| from the axis moves at |ṙ| = |b| ‖ω‖ (next derivation): arc length per time over radius, rad/s.

Counterexample to the slide: ω = (0, 0, 1) read as "one revolution per second" would be back at the
start after 1 s; in fact exp([ω]×·1 s) is a turn by 1 rad (trace 1 + 2 cos 1 ≈ 2.08, not 3).

Cross-check: ``reference.algebra.exp_so3`` (which the integrators use for ω in rad/s) against the
lambdified Rodrigues formula, its period 2π/‖ω‖, and the angle ‖ω‖ t it turns by.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "angular_speed_unit"
TOPIC = "Die Winkelgeschwindigkeit (angular velocity)"
STATEMENT = r"""
\exp(t[\omega]_\times) = I + \frac{\sin(\|\omega\| t)}{\|\omega\|}[\omega]_\times
  + \frac{1-\cos(\|\omega\| t)}{\|\omega\|^2}[\omega]_\times^2,\quad
\operatorname{tr} = 1 + 2\cos(\|\omega\| t),\quad
\exp\!\big(\tfrac{2\pi}{\|\omega\|}[\omega]_\times\big) = I
\;\Rightarrow\; [\|\omega\|] = \mathrm{rad/s}
"""
PROOF = r"""
With s = ‖ω‖: tr [ω]× = 0 and tr [ω]×² = −2s², so tr R(t) = 3 − 2(1 − cos st) = 1 + 2 cos st: R(t) turns by
the angle st. At t = 2π/s, sin = 0 and cos = 1, so R = I; at t = 1/s (one "revolution" in the slide's
unit) R turns by 1 rad. sympy: the trace difference and R(2π/s) − I are zero for general ω.
Cross-check: `exp_so3(tω)` equals the lambdified formula at 20 random ω, t; `exp_so3(2π ω/‖ω‖) = I`;
and its angle (`rotation_angle_between`) is ‖ω‖t for ‖ω‖t < π.
"""
ERRATUM = (
    "The slide gives the unit of ‖ω‖ as revolutions per second (\"Umdrehungen/sec\"). It is radians per "
    "second: at constant ω the body turns by the angle ‖ω‖t (tr exp(t[ω]×) = 1 + 2 cos ‖ω‖t) and completes "
    "a revolution after 2π/‖ω‖ s. Counterexample: ω = (0, 0, 1) would complete a revolution in 1 s; "
    "exp([ω]×·1 s) is a turn by 1 rad (trace 1 + 2 cos 1 ≈ 2.08 ≠ 3)."
)


def prove():
    omega = c.vector("omega")
    t = sp.Symbol("t", real=True)
    R, s = c.rodrigues(omega, t)
    trace = c.is_zero(R.trace() - (1 + 2 * sp.cos(s * t)))
    period = c.is_zero(R.subs(t, 2 * sp.pi / s) - sp.eye(3))
    # the slide's reading: back at the start after 1/s seconds; the trace there is 1 + 2 cos 1, not 3
    slide_trace = sp.expand(R.subs(t, 1 / s).trace())
    slide = c.is_zero(slide_trace - (1 + 2 * sp.cos(1))) and slide_trace != 3
    return trace and period and slide


def cross_check(exp_so3=None, samples=20, seed=103):
    """``exp_so3`` (default: the reference one) against Rodrigues' formula with ‖ω‖ in rad/s."""
    if exp_so3 is None:
        from reference.algebra import exp_so3
    from reference.algebra import rotation_angle_between

    omega = c.vector("omega")
    t = sp.Symbol("t", real=True)
    R, _ = c.rodrigues(omega, t)
    f = sp.lambdify([list(omega), t], R, "numpy")
    gen = c.rng(seed)
    for _ in range(samples):
        w = gen.normal(size=3)
        speed = np.linalg.norm(w)
        tt = gen.uniform(0.0, 0.9 * np.pi / speed)  # an angle below π, where the angle is unambiguous
        Rt = exp_so3(tt * w)
        if not (
            c.close(Rt, np.array(f(w, tt), dtype=float))
            and c.close(exp_so3(2 * np.pi * w / speed), np.eye(3))
            and c.close(rotation_angle_between(Rt, np.eye(3)), speed * tt)
        ):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
