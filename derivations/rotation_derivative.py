"""Ṙ = [ω]× R: the derivative of the orientation.

Slides "Schreibe die Rotationsmatrix R(t) als [r₁ r₂ r₃]" and "Mit der a×-Darstellung können wir die
Ableitung der Rotation nun so schreiben": the columns rₖ of R are the body axes, vectors fixed in the
body, so each turns like a body point, ṙₖ = ω × rₖ (``rotating_point_velocity``). Column by column,

    Ṙ = [ω × r₁  ω × r₂  ω × r₃] = [ω]× [r₁ r₂ r₃] = [ω]× R.

"Hier kommt also die ursprüngliche Orientierung mit ins Spiel": Ṙ depends on R itself, not only on ω.

Proven: (1) [ω]× R has the columns ω × rₖ, for a general matrix R; (2) the actual motion at constant ω,
R(t) = exp(t[ω]×) R₀, satisfies Ṙ(t) = [ω]× R(t) at every t, not only at t = 0 (with s = ‖ω‖ and
K = [ω]×: Ṙ = cos(st) K R₀ + sin(st)/s K² R₀, and K R(t) equals this because K³ = −s² K; R₀ = I without
loss, since a constant factor on the right commutes with d/dt).

Cross-check: ``reference.dynamics.derivative`` (its Rdot = [J⁻¹L]× R) at random states, and a central
difference of ``exp_so3(tω) R₀``.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "rotation_derivative"
TOPIC = "Die Ableitung der Rotation"
STATEMENT = r"""
\dot R = \big[\,\omega\times r_1\;\; \omega\times r_2\;\; \omega\times r_3\,\big] = [\omega]_\times R,
\qquad \tfrac{d}{dt}\big(e^{t[\omega]_\times}R_0\big) = [\omega]_\times\, e^{t[\omega]_\times} R_0 \;\;\forall t
"""
PROOF = r"""
Column k of [ω]× R is [ω]× rₖ = ω × rₖ (`skew_matrix`), for any 3×3 R. For the motion itself, write
S = sin(st), C = cos(st) after differentiating Rodrigues' formula: Ṙ − [ω]×R = (C − 1)/s² · (s²K + K³) R₀,
and K³ + (ω·ω) K = 0 is a polynomial identity, so the difference expands to a matrix of zeros.
Cross-check: at 20 random states of 3 bodies (random rotations, anisotropic inertias, momenta),
`derivative(model, state, f, τ).Rdot` equals the lambdified [J⁻¹L]× R, and the central difference of
`exp_so3(tω) @ R0` at t = 0 equals [ω]× R0.
"""
ERRATUM = None


def prove():
    omega, R = c.vector("omega"), c.matrix("R")
    columns = c.is_zero(c.skew(omega) * R - sp.Matrix.hstack(*[c.cross(omega, R[:, k]) for k in range(3)]))

    # the motion R(t) = exp(t[ω]×) R₀; a constant R₀ on the right commutes with d/dt, so R₀ = I suffices
    t = sp.Symbol("t", real=True)
    S, C = sp.symbols("S C", real=True)
    s = sp.Symbol("s", positive=True)  # s = ‖ω‖
    Rt, _ = c.rodrigues(omega, t, norm=s)
    trig = {sp.sin(s * t): S, sp.cos(s * t): C}
    Rdot = Rt.diff(t).xreplace(trig)
    motion = c.is_zero_given_norm(Rdot - c.skew(omega) * Rt.xreplace(trig), s, omega)
    return columns and motion


def cross_check(derivative=None, samples=20, seed=107):
    """``derivative`` (default: ``reference.dynamics.derivative``) against Ṙ = [J⁻¹L]× R."""
    if derivative is None:
        from reference.dynamics import derivative
    from reference.algebra import exp_so3

    L, R, Jinv = c.vector("L"), c.matrix("R"), c.matrix("K")
    f = sp.lambdify([list(L), R.tolist(), Jinv.tolist()], c.skew(Jinv * L) * R, "numpy")
    gen = c.rng(seed)
    h = c.FD_STEP
    for _ in range(samples):
        n = 3
        model = c.random_model(gen, n)
        state = c.random_state(gen, n)
        ds = derivative(model, state, np.zeros((n, 3)), np.zeros((n, 3)))
        Jinv_w = state.R @ model.J0_inv @ np.swapaxes(state.R, 1, 2)  # R J0⁻¹ Rᵀ from the model, not the code
        expected = np.array([f(state.L[i], state.R[i], Jinv_w[i]) for i in range(n)], dtype=float)
        w, R0 = gen.normal(size=3), c.random_rotation(gen)
        fd = (exp_so3(h * w) @ R0 - exp_so3(-h * w) @ R0) / (2 * h)
        wR0 = np.array(f(w, R0, np.eye(3)), dtype=float)  # [ω]× R0 (J⁻¹ = I, L = ω)
        tol = c.TOL_FINITE_DIFFERENCE
        if not (c.close(ds.Rdot, expected) and c.close(fd, wR0, rtol=tol, atol=tol)):
            return False
    return True


def derive():
    return c.timed(globals(), prove, cross_check)
