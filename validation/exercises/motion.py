"""Exercises of the equations of motion: the state's derivative and one explicit Euler step.

    derivative   "Die Bewegungsgleichungen"                         ṡ = (m⁻¹p, (J⁻¹L)× R, f, τ)
    euler_step   "Algorithmus für eine explizite Euler-Integration"  s ← s + h ṡ(s)

The inputs are N = 1 … 3 bodies: a ``Model`` (names, m, inv_m = 1/m, J0, J0_inv = J0⁻¹, per body) and a
``State`` (x, R, p, L: (N, 3), (N, 3, 3), (N, 3), (N, 3), world frame), as ``reference.bodies`` and
``reference.state`` define them. The expected values are written out here with numpy (a linear solve for
ω, np.cross for the rotation), not taken from the reference.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from .core import Exercise, Mistake, Property, as_array, parts
from .inertia import RACKET, RZ90, TOL_ROUNDOFF  # the tennis racket's J0, a quarter turn about z
from .inputs import finite


@st.composite
def bodies(draw, max_bodies=3):
    """(model, state, force, torque) for 1 … max_bodies moving bodies with real inertias and rotations.

    The numbers come from a numpy generator seeded by hypothesis (three draws per input, not a hundred: the
    strategy is ten times cheaper), so shrinking makes the input smaller by the body count and the seed;
    the lecture's worked examples give the simple inputs.
    """
    from scipy.spatial.transform import Rotation

    from reference.bodies import Model
    from reference.state import State

    n = draw(st.integers(1, max_bodies))
    gen = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    m = gen.uniform(0.1, 10.0, n)
    edges = gen.uniform(0.05, 2.0, (n, 3))  # moments of boxes: real bodies, the triangle inequality holds
    a, b, c = edges.T
    moments = m[:, None] / 12.0 * np.stack([b * b + c * c, a * a + c * c, a * a + b * b], axis=1)
    V = Rotation.random(n, random_state=gen).as_matrix()  # a principal frame that is not the body frame
    J0 = V @ (moments[:, :, None] * np.eye(3)) @ np.swapaxes(V, 1, 2)
    J0 = 0.5 * (J0 + np.swapaxes(J0, 1, 2))
    model = Model(names=tuple(f"b{i}" for i in range(n)), m=m, inv_m=1.0 / m, J0=J0, J0_inv=np.linalg.inv(J0))
    state = State(x=gen.uniform(-5, 5, (n, 3)), R=Rotation.random(n, random_state=gen).as_matrix(),
                  p=gen.uniform(-5, 5, (n, 3)), L=gen.uniform(-2, 2, (n, 3)))
    return model, state, gen.uniform(-10, 10, (n, 3)), gen.uniform(-2, 2, (n, 3))


def _omega(model, state):
    """ω = J⁻¹ L with J = R J0 Rᵀ, by a linear solve (not by J0⁻¹)."""
    J = state.R @ model.J0 @ np.swapaxes(state.R, -1, -2)
    return np.linalg.solve(J, state.L[..., None])[..., 0]


def _size(*arrays):
    return 1.0 + max(float(np.max(np.abs(a))) for a in arrays)


def _scale(model, state):
    """The size of ω and of the velocities, for the tolerances."""
    return _size(state.p * model.inv_m[:, None], _omega(model, state), state.L)


# --- derivative ------------------------------------------------------------------------------------------

def _read_derivative(out):
    xdot, Rdot, pdot, Ldot = parts(out, ("xdot", "Rdot", "pdot", "Ldot"), "derivative(...)")
    return (as_array(xdot, (None, 3), "ẋ (xdot)"), as_array(Rdot, (None, 3, 3), "Ṙ (Rdot)"),
            as_array(pdot, (None, 3), "ṗ (pdot)"), as_array(Ldot, (None, 3), "L̇ (Ldot)"))


def _derivative_translation(ctx, model, state, force, torque):
    xdot, _, pdot, Ldot = ctx.run(model, state, force, torque)
    s = _scale(model, state)
    ctx.close("ẋ should be m⁻¹ p for each body", xdot, state.p / model.m[:, None], atol=TOL_ROUNDOFF * s,
              quantity="ẋ")
    ctx.close("ṗ should be the force f", pdot, force, atol=TOL_ROUNDOFF * _size(force), quantity="ṗ")
    ctx.close("L̇ should be the torque τ", Ldot, torque, atol=TOL_ROUNDOFF * _size(torque), quantity="L̇")


def _derivative_rotation(ctx, model, state, force, torque):
    """Ṙ = [ω]× R: each column of R (a body axis in the world) turns as ω × column, ω = J⁻¹ L."""
    _, Rdot, _, _ = ctx.run(model, state, force, torque)
    w = _omega(model, state)
    expected = np.cross(w[:, :, None], state.R, axis=1)  # ω × each column of R
    ctx.close("Ṙ should be [ω]× R with ω = J⁻¹ L (J = R J0 Rᵀ): every body axis turns as ω × axis", Rdot, expected,
              atol=TOL_ROUNDOFF * _scale(model, state) * len(model.names), quantity="Ṙ")


def _wrong_derivative(omega_of, order="left"):
    def derivative(model, state, force, torque):
        w = omega_of(model, state)
        W = np.zeros(w.shape + (3,))
        W[:, 0, 1], W[:, 0, 2], W[:, 1, 0], W[:, 1, 2], W[:, 2, 0], W[:, 2, 1] = (
            -w[:, 2], w[:, 1], w[:, 2], -w[:, 0], -w[:, 1], w[:, 0])
        Rdot = W @ state.R if order == "left" else state.R @ W
        return state.p / model.m[:, None], Rdot, force, torque
    return derivative


def _omega_body_inertia(model, state):
    return np.einsum("nij,nj->ni", model.J0_inv, state.L)  # J0⁻¹ L: the body's tensor on a world vector


def _omega_over_moments(model, state):
    return state.L / np.diagonal(model.J0, axis1=1, axis2=2)  # L / I: as if R = I and J0 diagonal


def _one_body_at_rest():
    from reference.bodies import Model
    from reference.state import State

    J0 = RACKET[None]
    model = Model(names=("racket",), m=np.array([1.0]), inv_m=np.array([1.0]), J0=J0, J0_inv=np.linalg.inv(J0))
    state = State(x=np.zeros((1, 3)), R=RZ90[None], p=np.array([[1.0, 0.0, 0.0]]), L=np.array([[0.1, 0.2, 0.0]]))
    return model, state, np.array([[0.0, 0.0, -9.81]]), np.zeros((1, 3))


DERIVATIVE = Exercise(
    name="derivative",
    reference="reference.dynamics:derivative",
    slide="Die Bewegungsgleichungen",
    gloss="the equations of motion: the derivative of the state",
    task="model has per body m, inv_m (1/m), J0 and J0_inv; state has x, R, p, L (world frame, one row per body); "
         "force and torque are (N, 3). Return (xdot, Rdot, pdot, Ldot) — a tuple of four arrays, or "
         "reference.dynamics.StateDerivative.",
    inputs=(("model", "reference.bodies.Model", "per body: m (N,) kg, inv_m = 1/m (N,) 1/kg, J0 and J0_inv = J0⁻¹ "
             "(N, 3, 3) in the body frame, kg m² and 1/(kg m²)"),
            ("state", "reference.state.State", "per body, world frame: x (N, 3) m, R (N, 3, 3) body → world (no "
             "unit), p (N, 3) kg m/s, L (N, 3) kg m²/s about the centre of mass"),
            ("force", "ndarray (N, 3)", "the total force on each body, world frame, N"),
            ("torque", "ndarray (N, 3)", "the total torque on each body about its centre of mass, world frame, N m")),
    returns=(("xdot", "ndarray (N, 3)", "ẋ, m/s"), ("Rdot", "ndarray (N, 3, 3)", "Ṙ, 1/s"),
             ("pdot", "ndarray (N, 3)", "ṗ, N"), ("Ldot", "ndarray (N, 3)", "L̇, N m")),
    note="Return the four as a tuple, or as reference.dynamics.StateDerivative. One row per body: the inputs "
         "hold N = 1, 2 or 3 bodies.",
    read=_read_derivative,
    properties=(
        Property("translation-and-forces", "ẋ = m⁻¹ p, ṗ = f, L̇ = τ",
                 checks="ẋ, ṗ and L̇ are those of the slide's equations of motion", check=_derivative_translation,
                 inputs=lambda: bodies(), examples=(_one_body_at_rest(),),
                 hint="the velocity is the momentum over the mass; the momenta change by the force and the torque"),
        Property("rotation", "Ṙ = [ω]× R with ω = J⁻¹ L, J = R J0 Rᵀ",
                 checks="Ṙ turns every body axis with the angular velocity that L gives in the world frame",
                 check=_derivative_rotation,
                 inputs=lambda: bodies(), examples=(_one_body_at_rest(),),
                 hint="ω = J⁻¹ L = R J0⁻¹ Rᵀ L (world frame), and Ṙ = [ω]× R with the skew matrix on the left"),
    ),
    mistakes=(
        Mistake("omega-body-inertia", _wrong_derivative(_omega_body_inertia),
                "ω = J⁻¹ L needs the world inverse inertia J⁻¹ = R J0⁻¹ Rᵀ; J0⁻¹ L applies a body-frame tensor to a "
                "world-frame vector"),
        Mistake("omega-L-over-I", _wrong_derivative(_omega_over_moments),
                "ω is not L divided by the moments: that holds only at R = I for a body in its principal frame. Use "
                "ω = J⁻¹ L = R J0⁻¹ Rᵀ L"),
        Mistake("R-omega-order", _wrong_derivative(lambda model, state: _omega(model, state), order="right"),
                "Ṙ = [ω]× R: the world ω acts from the left. R [ω]× would need ω in body coordinates"),
    ),
)


# --- euler_step --------------------------------------------------------------------------------------------

def _read_state(out):
    x, R, p, L = parts(out, ("x", "R", "p", "L"), "euler_step(...)")
    return (as_array(x, (None, 3), "x"), as_array(R, (None, 3, 3), "R"), as_array(p, (None, 3), "p"),
            as_array(L, (None, 3), "L"))


def _steps():
    return st.tuples(bodies(), st.floats(1e-4, 0.1, **finite)).map(lambda a: (*a[0], a[1]))


def _euler_expected(model, state, force, torque, h, L_for_omega=None):
    w = _omega(model, state) if L_for_omega is None else _omega(model, type(state)(
        x=state.x, R=state.R, p=state.p, L=L_for_omega))
    return (state.x + h * state.p / model.m[:, None], state.R + h * np.cross(w[:, :, None], state.R, axis=1),
            state.p + h * force, state.L + h * torque)


def _euler_one_step(ctx, model, state, force, torque, h):
    x, R, p, L = ctx.run(model, state, force, torque, h)
    ex, eR, ep, eL = _euler_expected(model, state, force, torque, h)
    s = _scale(model, state)
    ctx.close("x should become x + h m⁻¹ p (the old p)", x, ex, atol=TOL_ROUNDOFF * _size(state.x) * s,
              quantity="new x")
    ctx.close("p should become p + h f", p, ep, atol=TOL_ROUNDOFF * _size(state.p, force), quantity="new p")
    ctx.close("L should become L + h τ", L, eL, atol=TOL_ROUNDOFF * _size(state.L, torque), quantity="new L")
    ctx.close("R should become R + h (J⁻¹L)× R, with the L and R at the start of the step", R, eR,
              atol=TOL_ROUNDOFF * s * len(model.names), quantity="new R")


def _euler_zero_step(ctx, model, state, force, torque, h):
    out = ctx.run(model, state, force, torque, 0.0)
    for name, got, was in zip("xRpL", out, (state.x, state.R, state.p, state.L)):  # (m x + 0 p)/m is x to round-off
        ctx.close(f"a step of h = 0 should leave {name} as it was", got, was, atol=TOL_ROUNDOFF * _size(was),
                  quantity=f"{name} (as it was)", received_as=f"your {name} after h = 0")


def _euler_new_L(model, state, force, torque, h):
    return _euler_expected(model, state, force, torque, h, L_for_omega=state.L + h * torque)


def _euler_new_p(model, state, force, torque, h):
    x, R, p, L = _euler_expected(model, state, force, torque, h)
    return state.x + h * p / model.m[:, None], R, p, L


def _spinning_under_torque():
    model, state, force, _ = _one_body_at_rest()
    return model, state, force, np.array([[0.0, 0.0, 0.5]]), 0.01


EULER_STEP = Exercise(
    name="euler_step",
    reference="reference.integrators:euler_step",
    slide="Algorithmus für eine explizite Euler-Integration",
    gloss="one explicit Euler step of the equations of motion",
    task="The inputs of derivative, and the step h (s). Return the new state (x, R, p, L) — a tuple of four "
         "arrays, or reference.state.State — after x ← x + h m⁻¹p, p ← p + h f, R ← R + h (J⁻¹L)× R, L ← L + h τ, "
         "every right-hand side at the start of the step.",
    inputs=(("model", "reference.bodies.Model", "as for derivative: m, inv_m, J0, J0_inv per body (kg, 1/kg, "
             "kg m², 1/(kg m²))"),
            ("state", "reference.state.State", "as for derivative: x (m), R (no unit), p (kg m/s), L (kg m²/s), world "
             "frame"),
            ("force", "ndarray (N, 3)", "the total force on each body during the step, world frame, N"),
            ("torque", "ndarray (N, 3)", "the total torque on each body during the step, world frame, N m"),
            ("h", "float", "the time step, s")),
    returns=(("x, R, p, L", "tuple of four arrays", "the state after one step of the slide's explicit Euler, in "
              "the units of state"),),
    note="Return the four as a tuple, or as reference.state.State.",
    read=_read_state,
    properties=(
        Property("one-step", "s ← s + h ṡ(s): every right-hand side at the start of the step",
                 checks="one step of the slide's explicit Euler, against one computed here", check=_euler_one_step,
                 inputs=_steps, examples=(_spinning_under_torque(),),
                 hint="take ṡ at the start of the step for all four lines: the old p for x, the old L and R for ω"),
        Property("zero-step", "a step of h = 0 leaves the state as it was", check=_euler_zero_step, inputs=_steps,
                 hint="every update is the old value plus h times a slope"),
    ),
    mistakes=(
        Mistake("R-with-new-L", _euler_new_L,
                "the slide's step takes ω = J⁻¹L with the L at the start of the step; turning R with the new L "
                "(after l ← l + h τ) is another method (symplectic Euler)"),
        Mistake("x-with-new-p", _euler_new_p,
                "x ← x + h m⁻¹p uses the momentum at the start of the step; moving with the new p is symplectic Euler"),
    ),
)

EXERCISES = (DERIVATIVE, EULER_STEP)
