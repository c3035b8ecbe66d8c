"""Integrators: from the lecture's explicit Euler to the exact motion.

An integrator is data — its name, its order, what it preserves and how it fails — plus either

* ``step(system, state, h) -> State``: one fixed step, driven by the shared loop ``integrate``; or
* ``solve(system, state0, t_out, dt, **options) -> list[State]``: the whole trajectory at once
  (``adaptive`` hands it to scipy, ``exact`` evaluates the closed form).

``INTEGRATORS`` maps each name to its ``Integrator``; ``integrate`` is the one shared advance.

Every step starts from an immutable ``State`` and returns a new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from .algebra import (
    cross, dexpinv_so3, exp_so3, mat_T_vec, matrix_to_quat_wxyz, orthonormality_error, orthonormalize,
    quat_wxyz_to_matrix, times_exp_so3,
)
from .dynamics import derivative
from .state import State

__all__ = [
    "march",
    "Integrator",
    "INTEGRATORS",
    "IntegratorError",
    "euler_step",
    "symplectic_euler_step",
    "rk4_step",
    "rkmk4_step",
    "rk4_body_step",
    "splitting_step",
    "integrate",
    "pack",
    "unpack",
    "output_steps",
    "StateSeries",
]


class StateSeries(NamedTuple):
    """States at T output times, stacked: x (T, N, 3), R (T, N, 3, 3), p (T, N, 3), L (T, N, 3)."""

    x: np.ndarray
    R: np.ndarray
    p: np.ndarray
    L: np.ndarray

    @classmethod
    def of(cls, states):
        return cls(*(np.stack([getattr(s, k) for s in states]) for k in cls._fields))

    @classmethod
    def empty(cls, T, n):
        """Room for T samples of n bodies, filled one sample at a time by ``put``."""
        return cls(np.empty((T, n, 3)), np.empty((T, n, 3, 3)), np.empty((T, n, 3)), np.empty((T, n, 3)))

    def put(self, j, state):
        """Sample j ← ``state`` (copied in: the series keeps no State)."""
        self.x[j], self.R[j], self.p[j], self.L[j] = state.x, state.R, state.p, state.L

    def states(self):
        return [State(x=self.x[j], R=self.R[j], p=self.p[j], L=self.L[j]) for j in range(len(self.x))]


class IntegratorError(ValueError):
    """An integrator asked to do what it cannot (an unknown name, ``exact`` with a torque, a bad option)."""


@dataclass(frozen=True)
class Integrator:
    """Name, order and character of a method, and the function that advances it."""

    name: str
    order: int | None  # global order of accuracy (None: set by tolerances, or exact)
    summary: str  # the update, in one line
    preserves: str  # what it keeps exactly (to round-off)
    fails: str  # how it goes wrong
    step: Callable | None = None  # fixed-step methods
    solve: Callable | None = None  # whole-trajectory methods
    options: tuple = field(default=())  # keyword options it accepts
    refuses: Callable | None = None  # refuses(system) -> reason (str) it cannot run it, or None
    solve_stacked: Callable | None = None  # like solve, but the samples stacked: a StateSeries
    keeps_so3: bool = False  # its update is a rotation in exact arithmetic (see ``keep_on_so3``)

    def check(self, system, options):
        """IntegratorError if this method cannot run ``system`` or does not take one of ``options``."""
        unknown = set(options) - set(self.options)
        if unknown:
            allowed = ", ".join(self.options) or "none"
            raise IntegratorError(f"{self.name}: unknown option(s) {sorted(unknown)}; allowed: {allowed}")
        reason = self.refuses(system) if self.refuses else None
        if reason:
            raise IntegratorError(reason)

    @property
    def fixed_step(self):
        return self.step is not None

    def keep_on_so3(self, state, steps_taken):
        """Every SO3_PROJECTION_STEPS steps of a method that keeps R on SO(3): R ← its polar factor.

        Each step's rotation is orthogonal to round-off, but a steady spin repeats the same rounding every
        step, so ‖RᵀR − I‖ grows linearly (2e-11 after 10⁶ steps of symplectic Euler, measured) instead of
        as a random walk. The projection moves R by that much, far below any method's error, and costs one
        SVD per body every SO3_PROJECTION_STEPS steps. Methods that do not keep R on SO(3) (the lecture's
        Euler, rk4) are left as they are: their drift is what they show; and ``rk4_body``, which rebuilds R
        from a normalised quaternion every step, has no drift to remove.
        """
        if self.keeps_so3 and steps_taken % SO3_PROJECTION_STEPS == 0:
            return state.replace(R=orthonormalize(state.R))
        return state


# --------------------------------------------------------------------------------------------------
# Fixed-step methods
# --------------------------------------------------------------------------------------------------


def _moved(state, ds, h):
    """s + h·ṡ, component by component (no projection of R)."""
    return State(
        x=state.x + h * ds.xdot,
        R=state.R + h * ds.Rdot,
        p=state.p + h * ds.pdot,
        L=state.L + h * ds.Ldot,
    )


def euler_step(model, state, force, torque, h):
    """The lecture's explicit Euler step, exactly as on the slide (no hidden fix):

    ::

        x ← x + h m⁻¹ p
        p ← p + h f
        R ← R + h (J⁻¹ L)× R
        L ← L + h τ

    The R update is R ← (I + h[ω]×) R, and I + h[ω]× has singular values 1, √(1 + h²|ω|²), √(1 + h²|ω|²):
    every step stretches the body across ω, so R leaves SO(3) and the energy grows (derivation
    ``euler_rotation_drift``).
    """
    return _moved(state, derivative(model, state, force, torque), h)


def _euler(system, state, h):
    return euler_step(system.model, state, *system.force_torque(state), h)


def symplectic_euler_step(system, state, h):
    """Semi-implicit (symplectic) Euler: kick the momenta, then move with the new momenta.

    ::

        p ← p + h f(s),   L ← L + h τ(s)
        x ← x + h m⁻¹ p
        R ← exp(h [ω]×) R   with ω = R J0⁻¹ Rᵀ L (new L, old R)

    For the translation this is the symplectic Euler method; the rotation is the Lie–Euler step, so R stays
    on SO(3) to round-off, but the rotational energy is not conserved (first order drift).
    """
    model = system.model
    f, tau = system.force_torque(state)
    p = state.p + h * f  # p ← p + h f
    L = state.L + h * tau  # L ← L + h τ
    x = state.x + h * model.inv_m[:, None] * p  # x ← x + h p/m
    omega_b = model.body_rate(mat_T_vec(state.R, L))  # ω in the body frame: J0⁻¹ Rᵀ L
    R = times_exp_so3(state.R, h * omega_b)  # R ← exp(h[ω]×) R = R exp(h[ω_b]×), since [Ra]× = R[a]×Rᵀ
    return State(x=x, R=R, p=p, L=L)


def rk4_step(system, state, h):
    """The classical Runge–Kutta method of order 4 on s = (x, R, p, L), with R treated as 9 numbers.

    ::

        k1 = ṡ(s),  k2 = ṡ(s + h/2 k1),  k3 = ṡ(s + h/2 k2),  k4 = ṡ(s + h k3)
        s ← s + h/6 (k1 + 2 k2 + 2 k3 + k4)

    R drifts off SO(3) by O(h⁴) per unit time; the stages evaluate J⁻¹ = R J0⁻¹ Rᵀ at the drifted R.
    """
    k1 = system.derivative(state)
    k2 = system.derivative(_moved(state, k1, h / 2))
    k3 = system.derivative(_moved(state, k2, h / 2))
    k4 = system.derivative(_moved(state, k3, h))
    return State(
        x=state.x + h / 6 * (k1.xdot + 2 * k2.xdot + 2 * k3.xdot + k4.xdot),
        R=state.R + h / 6 * (k1.Rdot + 2 * k2.Rdot + 2 * k3.Rdot + k4.Rdot),
        p=state.p + h / 6 * (k1.pdot + 2 * k2.pdot + 2 * k3.pdot + k4.pdot),
        L=state.L + h / 6 * (k1.Ldot + 2 * k2.Ldot + 2 * k3.Ldot + k4.Ldot),
    )


def rkmk4_step(system, state, h):
    """Runge–Kutta–Munthe-Kaas of order 4: the classical RK4 tableau on the Lie algebra of SO(3).

    R is written R = exp([θ]×) R₀ and θ follows θ' = dexp⁻¹_θ(ω) (see ``algebra.dexpinv_so3``); x, p, L
    take ordinary RK4 stages:

    ::

        θ₁ = 0,        K₁ = dexp⁻¹_θ₁(ω(s₁))
        θ₂ = h/2 K₁,   K₂ = dexp⁻¹_θ₂(ω(s₂)),   s₂ = (x + h/2 ẋ₁, exp(θ₂) R, …)
        θ₃ = h/2 K₂,   K₃ = dexp⁻¹_θ₃(ω(s₃))
        θ₄ = h K₃,     K₄ = dexp⁻¹_θ₄(ω(s₄))
        R ← exp(h/6 (K₁ + 2K₂ + 2K₃ + K₄)) R

    Every stage and the result lie on SO(3) to round-off. Energy and |L| drift like any non-symplectic
    method of order 4: O(h⁴) per unit time.
    """
    k1 = _lie_slopes(system, state, np.zeros_like(state.x))
    th2 = h / 2 * k1[0]
    k2 = _lie_slopes(system, _lie_stage(state, th2, h / 2, k1), th2)
    th3 = h / 2 * k2[0]
    k3 = _lie_slopes(system, _lie_stage(state, th3, h / 2, k2), th3)
    th4 = h * k3[0]
    k4 = _lie_slopes(system, _lie_stage(state, th4, h, k3), th4)
    theta, dx, dp, dL = (h / 6 * (a + 2 * b + 2 * c + d) for a, b, c, d in zip(k1, k2, k3, k4))
    return State(x=state.x + dx, R=exp_so3(theta) @ state.R, p=state.p + dp, L=state.L + dL)


def quaternion_product(a, b):
    """Hamilton product a ⊗ b of quaternions (w, v), (N, 4) each:  (w₁w₂ − v₁·v₂,  w₁v₂ + w₂v₁ + v₁ × v₂)."""
    w1, v1, w2, v2 = a[:, :1], a[:, 1:], b[:, :1], b[:, 1:]
    return np.concatenate([w1 * w2 - np.sum(v1 * v2, axis=1, keepdims=True),
                           w1 * v2 + w2 * v1 + cross(v1, v2)], axis=1)


def rk4_body_step(system, state, h):
    """Classical RK4 on (x, q, p, Λ): the orientation as a unit quaternion q and the angular momentum in the
    body frame, Λ = Rᵀ L — Euler's equations, as MuJoCo's RK4 integrates a free body:

    ::

        ẋ = p/m,   ṗ = f,   Λ̇ = Λ × ω_b + Rᵀ τ,   q̇ = ½ q ⊗ (0, ω_b),   ω_b = J0⁻¹ Λ,   R = R(q/|q|)
        k1..k4 as in ``rk4_step``;  back: R = R(q/|q|), L = R Λ

    Why it is far more accurate than the lecture's ``rk4`` near the separatrix (measured, tennis racket,
    dt = 1e-3, 20 s): there ω = R J0⁻¹ Rᵀ L couples every error of R back into the rate of R (1.0e-5 rad);
    RK4 on a quaternion with world L removes the drift off SO(3) but not that coupling (3.5e-6 rad); with Λ
    the rate ω_b depends on Λ alone, Euler's equations are integrated on their own, and R only follows
    (9.0e-9 rad; MuJoCo's RK4: 2.7e-9; below that, round-off amplified by the flip sets a floor near 1e-8, which
    grows with the number of steps). Every stage's R is a rotation; |q| drifts by O(h⁵) per step and is
    normalised away.
    """
    model = system.model
    y0 = (state.x, matrix_to_quat_wxyz(state.R), state.p, np.einsum("nji,nj->ni", state.R, state.L))
    zero = np.zeros((model.n, 1))

    def slopes(x, q, p, lam):
        R = quat_wxyz_to_matrix(q)  # normalises q
        stage = State(x=x, R=R, p=p, L=np.einsum("nij,nj->ni", R, lam))
        f, tau = system.force_torque(stage)
        omega_b = model.body_rate(lam)
        q_hat = q / np.linalg.norm(q, axis=1, keepdims=True)
        return (stage.v(model), 0.5 * quaternion_product(q_hat, np.concatenate([zero, omega_b], axis=1)), f,
                cross(lam, omega_b) + mat_T_vec(R, tau))

    k1 = slopes(*y0)
    k2 = slopes(*(a + h / 2 * d for a, d in zip(y0, k1)))
    k3 = slopes(*(a + h / 2 * d for a, d in zip(y0, k2)))
    k4 = slopes(*(a + h * d for a, d in zip(y0, k3)))
    x, q, p, lam = (a + h / 6 * (d1 + 2 * d2 + 2 * d3 + d4) for a, d1, d2, d3, d4 in zip(y0, k1, k2, k3, k4))
    R = quat_wxyz_to_matrix(q)
    return State(x=x, R=R, p=p, L=np.einsum("nij,nj->ni", R, lam))


def _lie_slopes(system, stage, theta):
    """(K, ẋ, ṗ, L̇) at a stage whose rotation is exp([θ]×) R₀:  K = dexp⁻¹_θ(ω)."""
    f, tau = system.force_torque(stage)
    return dexpinv_so3(theta, stage.omega(system.model)), stage.v(system.model), f, tau


def _lie_stage(state, theta, ch, slopes):
    """The stage state (x + c h ẋ, exp([θ]×) R, p + c h ṗ, L + c h L̇) from the previous stage's slopes."""
    _, xdot, pdot, Ldot = slopes
    return State(x=state.x + ch * xdot, R=exp_so3(theta) @ state.R, p=state.p + ch * pdot, L=state.L + ch * Ldot)


def free_rotation_splitting(model, R, L, h):
    """Advance R by h under the torque-free motion, with L (world) fixed, by exact planar rotations.

    In the principal frame the kinetic energy splits as T = Σₖ L̄ₖ²/(2Iₖ), L̄ = (RV)ᵀ L. Each part alone is
    an exact rotation of the body about its own principal axis k by the angle h·L̄ₖ/Iₖ (L̄ₖ is constant
    under it). The symmetric composition

        T₁(h/2) ∘ T₂(h/2) ∘ T₃(h) ∘ T₂(h/2) ∘ T₁(h/2)

    is symplectic, time-reversible and of order 2 (Dullweber, Leimkuhler & McLachlan 1997). It keeps R on
    SO(3) and L exactly, and the energy error stays bounded over long times (no drift).
    """
    V, inv_I = model.principal_axes  # computed once per model
    # principal frame → world: its columns are the principal axes (Q = R when every body frame is principal)
    Q = np.array(R) if model.frames_principal else R @ V
    for k, frac in ((0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)):
        Lbar_k = np.einsum("ni,ni->n", Q[:, :, k], L)  # L̄ₖ = (Q eₖ)·L
        _turn_about_axis(Q, k, frac * h * Lbar_k * inv_I[:, k])  # turn about the body's own axis k
    return Q if model.frames_principal else Q @ np.swapaxes(V, -1, -2)


def _turn_about_axis(Q, k, angle):
    """Q ← Q G: turn frames Q (N, 3, 3) about their own axis k by ``angle`` (N,), rad, in place.

    G is the planar rotation about eₖ, so axis k stays and the other two (i, j) mix:
    qᵢ ← cos·qᵢ + sin·qⱼ,  qⱼ ← −sin·qᵢ + cos·qⱼ.
    """
    i, j = (k + 1) % 3, (k + 2) % 3
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    qi, qj = Q[:, :, i].copy(), Q[:, :, j].copy()
    Q[:, :, i] = c * qi + s * qj
    Q[:, :, j] = c * qj - s * qi


def splitting_step(system, state, h):
    """Strang splitting: half kick, drift (translation and exact-planar-rotation free motion), half kick.

    ::

        (p, L) ← K(h/2)(p, L)          each effect's exact momentum flow, x and R held fixed
        x ← x + h p/m,  R ← free_rotation_splitting(R, L, h)
        (p, L) ← K(h/2)ᵀ(p, L)         the same flows in reverse order (forces at the new configuration)

    Gravity's kick is p ← p + (h/2) m g, damping's p ← p e^(−c h/2), L ← L e^(−c h/2). The step is a
    symmetric composition of exact flows, so it is time-reversible and of order 2; it is symplectic when
    the forces derive from a potential (gravity), not with damping, which is not conservative.
    """
    model = system.model
    half = system.kick(state, h / 2)
    drifted = State(
        x=state.x + h * half.v(model),
        R=free_rotation_splitting(model, state.R, half.L, h),
        p=half.p,
        L=half.L,
    )
    return system.kick(drifted, h / 2, reverse=True)


# --------------------------------------------------------------------------------------------------
# Whole-trajectory methods
# --------------------------------------------------------------------------------------------------


def pack(state):
    """The one place where a State becomes a flat vector (for scipy): [x (3N), R (9N), p (3N), L (3N)]."""
    return np.concatenate([state.x.ravel(), state.R.ravel(), state.p.ravel(), state.L.ravel()])


def unpack(y, n):
    """The inverse of ``pack`` for N = n bodies."""
    i = np.cumsum([0, 3 * n, 9 * n, 3 * n, 3 * n])
    return State(
        x=y[i[0] : i[1]].reshape(n, 3),
        R=y[i[1] : i[2]].reshape(n, 3, 3),
        p=y[i[2] : i[3]].reshape(n, 3),
        L=y[i[3] : i[4]].reshape(n, 3),
    )


# DOP853 defaults: tight enough that the integrator error is below 1e-8 rad over 10 s for the bodies of
# the test suite, loose enough to stay above round-off (relative 1e-13 is where DOP853 stops improving).
ADAPTIVE_RTOL = 1e-12
ADAPTIVE_ATOL = 1e-12
# Bounds on one adaptive solve, so that it fails instead of running on without end. In exact arithmetic
# Ṙ = [ω]× R keeps RᵀR = I, so R leaves SO(3) only by the tolerance (4e-11 over the 20 s tennis racket at
# the defaults, 3e-2 at rtol = atol = 1e-3): ‖RᵀR − I‖ = 0.1 means the derivative itself is wrong (a skew
# matrix with one wrong sign makes R grow toward a blow-up in finite time, and DOP853 shrinks its step
# without end, 3·10⁵ evaluations for the last 3 % of a second). A million evaluations of ṡ is 30 s for one
# body and far more than any run needs (the 20 s tennis racket at the default tolerance takes 8·10³).
ADAPTIVE_SO3_LIMIT = 0.1
ADAPTIVE_MAX_EVALUATIONS = 10**6


def _adaptive_solve(system, state0, t_out, dt, rtol=ADAPTIVE_RTOL, atol=ADAPTIVE_ATOL, method="DOP853"):
    """scipy's ``solve_ivp`` on the packed state; error per step ≤ atol + rtol·|y|."""
    for name, value in (("rtol", rtol), ("atol", atol)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not (
            math.isfinite(value) and value > 0
        ):
            raise IntegratorError(f"adaptive: {name} must be a finite number > 0, got {value!r}")
    model = system.model
    n = model.n
    evaluations = 0

    def rhs(t, y):
        nonlocal evaluations
        evaluations += 1
        if evaluations > ADAPTIVE_MAX_EVALUATIONS:
            raise IntegratorError(
                f"adaptive: gave up at t = {t:.6g} s after {ADAPTIVE_MAX_EVALUATIONS:.0e} evaluations of ṡ "
                f"(rtol = {rtol:g}): the motion is too fast or too stiff for {method} at this tolerance"
            )
        ds = system.derivative(unpack(y, n))
        return np.concatenate([ds.xdot.ravel(), ds.Rdot.ravel(), ds.pdot.ravel(), ds.Ldot.ravel()])

    def off_so3(_t, y):  # crosses zero where the worst R leaves SO(3) by ADAPTIVE_SO3_LIMIT
        return ADAPTIVE_SO3_LIMIT - float(np.max(orthonormality_error(unpack(y, n).R)))

    off_so3.terminal = True
    sol = solve_ivp(rhs, (t_out[0], t_out[-1]), pack(state0), method=method, t_eval=t_out, rtol=rtol, atol=atol,
                    events=off_so3)
    if sol.status == 1:
        t_off = float(sol.t_events[0][0])
        worst = int(np.argmax(orthonormality_error(unpack(sol.y_events[0][0], n).R)))
        raise IntegratorError(
            f"adaptive: R of body {model.names[worst]!r} left SO(3) (‖RᵀR − I‖ = {ADAPTIVE_SO3_LIMIT:g}) at "
            f"t = {t_off:.6g} s: Ṙ = [ω]× R keeps R a rotation, so either the tolerance (rtol = {rtol:g}) is far "
            "too loose or the derivative is wrong"
        )
    if not sol.success:
        raise IntegratorError(f"adaptive: solve_ivp failed: {sol.message}")
    return [unpack(sol.y[:, j], n) for j in range(len(t_out))]


def _exact_stacked(system, state0, t_out, dt):
    """The exact free flight: ballistic centre of mass and the torque-free rotation.

    ::

        x(t) = x₀ + v₀ t + ½ g t²,   p(t) = p₀ + m g t,   L(t) = L₀,
        R(t) = torque-free rotation of J0 from R₀ with the conserved L₀ (``free_rotation``)

    Uniform gravity acts at the COM and gives no torque; any other effect is refused (``_exact_refuses``,
    checked by ``integrate`` before this runs).
    """
    from .free_rotation import torque_free_rotation

    model = system.model
    t = np.asarray(t_out, dtype=float) - t_out[0]
    g = np.zeros(3)
    for e in system.effects:
        g = np.asarray(e.g, dtype=float)
    dyn = model.dynamic
    v0 = state0.v(model)
    x = state0.x[None] + t[:, None, None] * v0[None] + 0.5 * t[:, None, None] ** 2 * np.where(dyn, 1.0, 0.0)[None, :, None] * g
    p = state0.p[None] + t[:, None, None] * np.where(dyn, model.m, 0.0)[None, :, None] * g
    R = np.repeat(state0.R[None], len(t), axis=0)
    for i in np.flatnonzero(dyn):
        R[:, i] = torque_free_rotation(model.J0[i], state0.R[i], state0.L[i], t)
    return StateSeries(x=x, R=R, p=p, L=np.broadcast_to(state0.L, x.shape))


def _exact_solve(system, state0, t_out, dt):
    """``_exact_stacked``, one State per output time."""
    return _exact_stacked(system, state0, t_out, dt).states()


def _exact_refuses(system):
    """Why ``exact`` cannot run this system (None if it can): it knows free flight and uniform gravity only."""
    others = [e.name for e in system.effects if e.name != "gravity"]
    if others:
        return f"exact: the closed form covers free flight and uniform gravity only; the scene declares {others}"
    return None


INTEGRATORS = {
    it.name: it
    for it in [
        Integrator(
            "euler", 1, "s ← s + h ṡ(s), exactly as on the slide",
            "nothing: not even RᵀR = I",
            "R's singular values grow by √(1 + h²|ω|²) per step: the body inflates, energy grows",
            step=_euler,
        ),
        Integrator(
            "symplectic_euler", 1, "kick p, L; then x ← x + h p/m, R ← exp(h[ω]×)R",
            "R on SO(3); symplectic for the translation (a modified energy is kept; on a fall E drifts by −½ m|g|² h t)",
            "first order; rotational energy drifts",
            step=symplectic_euler_step, keeps_so3=True,
        ),
        Integrator(
            "rk4", 4, "classical Runge–Kutta 4 on (x, R, p, L), R as 9 numbers",
            "nothing exactly; errors are O(h⁴)",
            "R drifts slowly off SO(3); energy and |L| drift secularly",
            step=rk4_step,
        ),
        Integrator(
            "rk4_body", 4, "classical Runge–Kutta 4 on (x, q, p, RᵀL): unit quaternion, Euler's equations",
            "R on SO(3) to round-off (q normalised at every stage and step)",
            "energy and world L drift at O(h⁴) (Λ = RᵀL is the state, not L); near the separatrix its orientation "
            "error is over 100× below rk4's",
            # not projected (keeps_so3 False): its R is rebuilt from the normalised q every step, so no rounding
            # accumulates in R; projecting it anyway every 1024 steps perturbs the flip near the separatrix and
            # raised the tennis racket's error from 9.0e-9 to 4.8e-8 rad (measured)
            step=rk4_body_step,
        ),
        Integrator(
            "rkmk4", 4, "Runge–Kutta–Munthe-Kaas 4: RK4 on so(3) with dexp⁻¹, R ← exp(θ)R",
            "R on SO(3) to round-off",
            "energy and |L| drift like RK4 (not symplectic)",
            step=rkmk4_step, keeps_so3=True,
        ),
        Integrator(
            "splitting", 2, "Strang: half kick, drift with exact planar rotations T1 T2 T3 T2 T1, half kick",
            "R on SO(3), world L exactly (torque-free); time-reversible, symplectic under gravity",
            "second order only: the phase error grows linearly in time, energy error bounded",
            step=splitting_step, keeps_so3=True,
        ),
        Integrator(
            "adaptive", None, "scipy solve_ivp (DOP853, order 8) with error control atol + rtol|y|",
            "nothing exactly; error set by rtol/atol",
            "cost grows as tolerances tighten; R drifts off SO(3) at the tolerance level",
            solve=_adaptive_solve,
            options=("rtol", "atol", "method"),
        ),
        Integrator(
            "exact", None, "closed form: ballistic COM, torque-free rotation by Jacobi elliptic functions",
            "everything, to round-off",
            "refuses any effect other than gravity",
            solve=_exact_solve,
            solve_stacked=_exact_stacked,
            refuses=_exact_refuses,
        ),
    ]
}


# --------------------------------------------------------------------------------------------------
# The shared advance
# --------------------------------------------------------------------------------------------------


def output_steps(t_out, dt):
    """Number of equal steps per output interval: the smallest k with (t_{j+1} − t_j)/k ≤ dt.

    When an interval is a whole multiple of dt (the usual case) the step is dt. The output times carry a
    rounding error of about an ulp of t itself, not of the gap, so late in a long run a gap of exactly 10 dt
    comes out 10 dt (1 + 4e-12) at t = 10⁴ periods: without the slack below one interval in eight took 11
    steps there, and the changing step size showed up as a jump in a symplectic method's energy error.
    """
    t_out = np.asarray(t_out, dtype=float)
    gaps = np.diff(t_out)
    rounding = 4.0 * np.finfo(float).eps * np.abs(t_out[1:])  # s: a few ulps of the time itself
    return np.maximum(1, np.ceil((gaps - rounding) / dt * (1.0 - 1e-12))).astype(int)


def get(name):
    """The integrator called ``name``, or an IntegratorError listing the known names."""
    try:
        return INTEGRATORS[name]
    except KeyError:
        raise IntegratorError(f"unknown integrator {name!r}; known: {', '.join(INTEGRATORS)}") from None


SO3_PROJECTION_STEPS = 1024


def march(advance, state0, t_out, steps, carry=None, taken=0, keep_on_so3=None, progress=None, stacked=False):
    """The fixed-step loop, the one every stepping run goes through (free flight and contact alike).

    Between consecutive output times t_k and t_{k+1}, steps[k] equal steps of h = (t_{k+1} − t_k)/steps[k],
    the j-th from t = t_k + j h:

        state, carry ← advance(state, carry, t, h);   taken ← taken + 1;   state ← keep_on_so3(state, taken)

    ``carry`` is whatever the step hands the next (the contact memory; None in free flight), ``taken`` the
    steps already taken before state0 (a resumed run continues the count). -> (states at t_out, carry, taken):
    a list of States, or with ``stacked`` a StateSeries written sample by sample as the run goes (no State
    is kept, so each step reuses the memory the one before it freed, as a bare loop of steps does).
    """
    samples = StateSeries.empty(len(t_out), len(state0.x)) if stacked else [None] * len(t_out)
    record = samples.put if stacked else samples.__setitem__
    record(0, state0)
    state = state0
    for sample, (t0, gap, k) in enumerate(zip(t_out[:-1], np.diff(t_out), steps), start=1):
        h = gap / k
        for j in range(k):
            state, carry = advance(state, carry, t0 + j * h, h)
            taken += 1
            if keep_on_so3 is not None:
                state = keep_on_so3(state, taken)
        if progress is not None:
            progress(int(k))
        record(sample, state)
    return samples, carry, taken


def integrate(integrator, system, state0, t_out, dt, progress=None, stacked=False, taken=0, **options):
    """Advance ``state0`` (at t_out[0]) through the output times t_out with ``integrator``.

    Fixed-step methods take ``output_steps(t_out, dt)`` equal steps between outputs (``march``; ``taken``:
    the steps taken before state0). ``progress`` is an optional callable(steps_done) for long runs. Returns
    a list of States, one per output time, or with ``stacked`` a StateSeries (what ``simulate`` records;
    ``exact`` makes it without a State per sample).
    """
    if isinstance(integrator, str):
        integrator = get(integrator)
    integrator.check(system, options)
    if not (math.isfinite(dt) and dt > 0):
        raise IntegratorError(f"dt must be a finite number > 0 s, got {dt!r}")
    t_out = np.asarray(t_out, dtype=float)
    if not integrator.fixed_step:
        if stacked and integrator.solve_stacked is not None:
            return integrator.solve_stacked(system, state0, t_out, dt, **options)
        states = integrator.solve(system, state0, t_out, dt, **options)
        return StateSeries.of(states) if stacked else states
    step = integrator.step

    def advance(state, carry, t, h):
        return step(system, state, h), carry

    samples, _, _ = march(advance, state0, t_out, output_steps(t_out, dt), taken=taken,
                          keep_on_so3=integrator.keep_on_so3 if integrator.keeps_so3 else None, progress=progress,
                          stacked=stacked)
    return samples
