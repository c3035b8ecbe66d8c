"""The explicit Euler step R ← R + h (J⁻¹L)× R leaves SO(3): singular values 1, √(1 + h²‖ω‖²) (twice).

Slide "Damit sieht der Algorithmus für eine explizite Euler-Integration so aus": per step

    x ← x + Δt m⁻¹ p,   p ← p + Δt f,   R ← R + Δt (J⁻¹ l)× R,   l ← l + Δt τ.

The R update is R⁺ = (I + h K) R with K = [ω]×. Because Kᵀ = −K,

    (I + hK)ᵀ(I + hK) = I − h² K² = I + h² (‖ω‖² I − ω ωᵀ),

whose eigenvalues are 1 (along ω) and 1 + h²‖ω‖² (twice, across ω). So for a rotation R the singular
values of R⁺ are 1, √(1 + h²‖ω‖²), √(1 + h²‖ω‖²), det R⁺ = 1 + h²‖ω‖², and ‖R⁺ᵀR⁺ − I‖_F = √2 h²‖ω‖²:
every step stretches the body across ω. The steps compound: det is multiplicative, so after n steps
det Rₙ = Πₖ (1 + h²‖ωₖ‖²); at constant ω, I + hK is a normal matrix and the singular values of (I + hK)ⁿ
are (1 + h²‖ω‖²)^{n/2} — unbounded growth for fixed h.

Consequence for the next step: J⁻¹ = R J0⁻¹ Rᵀ assumed R⁻¹ = Rᵀ (``inertia_transform``); for the drifted
R⁺ it is no longer the inverse of R⁺ J0 R⁺ᵀ. Example: J0 = I, R = I, ω = e_z, h = 1/2:
R⁺ J0⁻¹ R⁺ᵀ = diag(5/4, 5/4, 1), but (R⁺ J0 R⁺ᵀ)⁻¹ = diag(4/5, 4/5, 1).

Erratum (an omission): the slide presents this loop without saying that R must be re-orthonormalised
(or integrated on SO(3), e.g. R ← exp(h[ω]×) R) — as written, R stops being a rotation matrix at once.

Cross-check: ``reference.integrators.euler_step`` — its new R has the lambdified singular values, its
four updates are the slide's, and over n steps det R compounds as Πₖ (1 + h²‖ωₖ‖²).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import _common as c

NAME = "euler_rotation_drift"
TOPIC = "Explizite Euler-Integration der Bewegungsgleichungen"
STATEMENT = r"""
(I + h[\omega]_\times)^{\mathsf T}(I + h[\omega]_\times) = I + h^2(\|\omega\|^2 I - \omega\omega^{\mathsf T}),\quad
\sigma\big((I + h[\omega]_\times)R\big) = \Big(1,\ \sqrt{1+h^2\|\omega\|^2},\ \sqrt{1+h^2\|\omega\|^2}\Big),\quad
\det = 1 + h^2\|\omega\|^2
"""
PROOF = r"""
Kᵀ = −K gives (I + hK)ᵀ(I + hK) = I − h²K², and K² = ωωᵀ − ‖ω‖² I (zero matrix of differences). Its
characteristic polynomial is (λ − 1)(λ − 1 − h²‖ω‖²)² (expands to zero), so the squared singular
values are 1, 1 + h²‖ω‖², 1 + h²‖ω‖², for (I + hK)R too since RᵀR = I. det(I + hK) = 1 + h²‖ω‖², and
I + hK is normal ((I + hK)ᵀ(I + hK) = (I + hK)(I + hK)ᵀ), so at constant ω its n-th power has the n-th
powers of these singular values.
Counterexample for J⁻¹ = R J0⁻¹ Rᵀ after one step: J0 = I, ω = e_z, h = 1/2 gives diag(5/4, 5/4, 1) vs
diag(4/5, 4/5, 1).
Cross-check: at 20 random states (anisotropic bodies, rotations, L) and steps h, `euler_step` returns
x + h p/m, p + h f, L + h τ and an R whose singular values are the lambdified ones; over 50 torque-free
steps of an anisotropic body, det R₅₀ = Πₖ (1 + h²‖ωₖ‖²) and no singular value drops below 1.
"""
ERRATUM = (
    "Omission: the explicit Euler loop's update R = R + Δt (J⁻¹l)× R does not keep R a rotation. Each step "
    "multiplies R by I + Δt[ω]×, whose singular values are 1, √(1 + Δt²‖ω‖²), √(1 + Δt²‖ω‖²): the body is "
    "stretched across ω and R grows like (1 + Δt²‖ω‖²)^{n/2} over n steps; then J⁻¹ = R J0⁻¹ Rᵀ is no longer "
    "the inverse of R J0 Rᵀ (for J0 = I, ω = e_z, Δt = 1/2: diag(5/4, 5/4, 1) vs diag(4/5, 4/5, 1)). The slide "
    "should say that R must be re-orthonormalised (or updated as R ← exp(Δt[ω]×) R). It also precomputes "
    "only J0⁻¹ and never says that the loop's J⁻¹ is R J0⁻¹ Rᵀ, formed anew at every step."
)
ARTEFACTS = (
    "\"S+ = ∆t ·dS\" on the state-vector slide is S += Δt · dS (the \"+=\" split by the extraction).",
)


def prove():
    omega = c.vector("omega")
    h, lam = sp.symbols("h lambda", real=True)
    K = c.skew(omega)
    ww = c.dot(omega, omega)
    M = (sp.eye(3) + h * K).T * (sp.eye(3) + h * K)
    gram = c.is_zero(M - (sp.eye(3) + h**2 * (ww * sp.eye(3) - omega * omega.T)))
    square = c.is_zero(K * K - (omega * omega.T - ww * sp.eye(3)))
    charpoly = c.is_zero((lam * sp.eye(3) - M).det() - (lam - 1) * (lam - 1 - h**2 * ww) ** 2)
    det = c.is_zero((sp.eye(3) + h * K).det() - (1 + h**2 * ww))
    normal = c.is_zero(M - (sp.eye(3) + h * K) * (sp.eye(3) + h * K).T)

    half = sp.Rational(1, 2)
    R1 = sp.eye(3) + half * c.skew(sp.Matrix([0, 0, 1]))  # one step from R = I, J0 = I
    counterexample = (R1 * R1.T == sp.diag(sp.Rational(5, 4), sp.Rational(5, 4), 1)) and (
        (R1 * R1.T).inv() == sp.diag(sp.Rational(4, 5), sp.Rational(4, 5), 1)
    )
    return gram and square and charpoly and det and normal and counterexample


def _singular_values():
    omega = c.vector("omega")
    h = sp.Symbol("h", positive=True)
    grow = sp.sqrt(1 + h**2 * c.dot(omega, omega))
    return [list(omega), h], [grow, grow, sp.Integer(1)]


def cross_check(euler_step=None, samples=20, seed=118):
    """``euler_step(model, state, f, τ, h)`` (default: ``reference.integrators.euler_step``) against the slide."""
    if euler_step is None:
        from reference.integrators import euler_step
    from reference.bodies import Model
    from reference.state import State

    args, sv = _singular_values()
    f_sv = sp.lambdify(args, sv, "numpy")
    gen = c.rng(seed)
    n = 3
    for _ in range(samples):
        model = c.random_model(gen, n)
        state = c.random_state(gen, n)
        f, tau, h = gen.normal(size=(n, 3)), gen.normal(size=(n, 3)), gen.uniform(1e-3, 0.2)
        new = euler_step(model, state, f, tau, h)
        omega = state.omega(model)
        if not (
            c.close(new.x, state.x + h * state.p * model.inv_m[:, None])
            and c.close(new.p, state.p + h * f)
            and c.close(new.L, state.L + h * tau)
        ):
            return False
        for i in range(n):
            expected = np.array(f_sv(omega[i], h), dtype=float)
            if not c.close(np.linalg.svd(new.R[i], compute_uv=False), expected):
                return False
            # the update itself, from the model's J0⁻¹ (not from the reference's ω): R + h [R J0⁻¹ Rᵀ L]× R
            R = state.R[i]
            w = R @ model.J0_inv[i] @ R.T @ state.L[i]
            W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
            if not c.close(new.R[i], R + h * W @ R):
                return False
    # compounding: det is multiplicative, so after n steps det Rₙ = Πₖ (1 + h²‖ωₖ‖²) exactly, whatever
    # the ωₖ of each step (here a torque-free anisotropic body, whose ω wanders as R drifts)
    model = Model.from_bodies(["racket"], [1.0], [np.diag([0.5, 1.0, 1.4])])
    state = State(x=np.zeros((1, 3)), R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.array([[0.3, 1.0, 0.2]]))
    h, growth = 0.05, 1.0
    for _ in range(50):
        growth *= 1.0 + h**2 * float(np.sum(state.omega(model) ** 2))
        state = euler_step(model, state, np.zeros((1, 3)), np.zeros((1, 3)), h)
    sv = np.linalg.svd(state.R[0], compute_uv=False)
    return c.close(np.linalg.det(state.R[0]), growth, rtol=1e-9) and sv.min() > 1.0 - c.TOL_RTOL


def derive():
    return c.timed(globals(), prove, cross_check)
