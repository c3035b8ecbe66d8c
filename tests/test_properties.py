"""Properties over random bodies, inertias and states (strategies in tests/strategies.py)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.algebra import orthonormality_error
from reference.bodies import Model
from reference.dynamics import System
from reference.effects import Gravity
from reference.integrators import INTEGRATORS, integrate
from reference.state import State

from .strategies import rotations, spd_inertias, vectors

FIXED = [n for n, it in INTEGRATORS.items() if it.fixed_step]
SO3_METHODS = ["symplectic_euler", "rkmk4", "splitting", "exact"]
# Round-off in a sum of ~100 steps of unit-scale quantities.
TOL_ROUNDOFF = 1e-12


@st.composite
def free_bodies(draw, n_max=3):
    """Up to n_max bodies with random mass, inertia, orientation and |ω| ≤ 3 rad/s."""
    n = draw(st.integers(1, n_max))
    J0 = [draw(spd_inertias()) for _ in range(n)]
    m = [draw(st.floats(0.1, 10.0)) for _ in range(n)]
    R = np.stack([draw(rotations()) for _ in range(n)])
    w = np.stack([draw(vectors(3.0)) for _ in range(n)])
    v = np.stack([draw(vectors(5.0)) for _ in range(n)])
    model = Model.from_bodies([f"b{i}" for i in range(n)], m, J0)
    L = np.einsum("nij,nj->ni", R @ model.J0 @ np.swapaxes(R, 1, 2), w)
    state = State(x=np.zeros((n, 3)), R=R, p=np.asarray(m)[:, None] * v, L=L)
    return model, state


T_OUT = np.linspace(0.0, 0.5, 6)
DT = 1e-2


@settings(max_examples=15)
@given(free_bodies(), st.sampled_from(list(INTEGRATORS)))
def test_torque_free_flight_conserves_world_p_and_L(bodies, name):
    model, s0 = bodies
    states = integrate(name, System(model), s0, T_OUT, DT)
    for s in states:
        np.testing.assert_allclose(s.p, s0.p, rtol=0, atol=TOL_ROUNDOFF * (1 + np.abs(s0.p).max()))
        np.testing.assert_allclose(s.L, s0.L, rtol=0, atol=TOL_ROUNDOFF * (1 + np.abs(s0.L).max()))


@settings(max_examples=15)
@given(free_bodies(), st.sampled_from(SO3_METHODS))
def test_so3_methods_keep_R_orthonormal(bodies, name):
    model, s0 = bodies
    for s in integrate(name, System(model), s0, T_OUT, DT):
        assert np.all(orthonormality_error(s.R) < TOL_ROUNDOFF)


@settings(max_examples=15)
@given(free_bodies())
def test_lecture_euler_never_loses_energy(bodies):
    # (I + h[ω]×) stretches R across ω, and with it J⁻¹ shrinks there: T = ½ L·J⁻¹L cannot decrease.
    model, s0 = bodies
    E = [s.energy(model) for s in integrate("euler", System(model), s0, T_OUT, DT)]
    assert np.all(np.diff(np.array(E), axis=0) >= -TOL_ROUNDOFF * (1 + np.abs(E[0]).max()))


@settings(max_examples=15)
@given(free_bodies(), st.sampled_from(["rk4", "rkmk4", "splitting", "exact"]))
def test_accurate_methods_keep_energy(bodies, name):
    # |ω| ≤ 3√3 rad/s, h = 1e-2: splitting's bounded error is O((h|ω|)²) ≈ 3e-3 at worst; RK4-type O(h⁴)
    model, s0 = bodies
    E = np.array([s.energy(model) for s in integrate(name, System(model), s0, T_OUT, DT)])
    tol = {"splitting": 5e-3, "rk4": 1e-5, "rkmk4": 1e-5, "exact": 1e-12}[name]
    assert np.all(np.abs(E - E[0]) <= tol * E[0] + 1e-14)


@settings(max_examples=10)
@given(free_bodies(n_max=4), st.sampled_from(FIXED))
def test_bodies_do_not_interact_through_vectorisation(bodies, name):
    # N bodies stepped together equal each body stepped alone (to round-off in the batched matmul).
    model, s0 = bodies
    together = integrate(name, System(model), s0, T_OUT, DT)[-1]
    for i in range(model.n):
        one = Model.from_bodies([model.names[i]], [model.m[i]], [model.J0[i]])
        alone = integrate(name, System(one), State(x=s0.x[i:i + 1], R=s0.R[i:i + 1], p=s0.p[i:i + 1],
                                                   L=s0.L[i:i + 1]), T_OUT, DT)[-1]
        np.testing.assert_allclose(together.R[i], alone.R[0], atol=1e-13)


@settings(max_examples=10)
@given(free_bodies(), vectors(20.0), st.sampled_from(FIXED))
def test_gravity_changes_p_by_m_g_t(bodies, g, name):
    model, s0 = bodies
    s = integrate(name, System(model, (Gravity(g),)), s0, T_OUT, DT)[-1]
    np.testing.assert_allclose(s.p, s0.p + model.m[:, None] * g * T_OUT[-1], atol=1e-11 * (1 + np.abs(g).max()))
