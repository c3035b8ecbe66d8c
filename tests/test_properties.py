"""Properties over random bodies, inertias and states (strategies in tests/strategies.py)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reference.algebra import orthonormality_error
from reference.collision import impulse as imp
from reference.bodies import Model
from reference.dynamics import System
from reference.effects import Gravity
from reference.integrators import INTEGRATORS, integrate
from reference.state import State

from .strategies import rotations, spd_inertias, unit_vectors, vectors

FIXED = [n for n, it in INTEGRATORS.items() if it.fixed_step]
SO3_METHODS = ["symplectic_euler", "rk4_body", "rkmk4", "splitting", "exact"]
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


# Methods that integrate the angular momentum in the body frame (Λ = RᵀL, Euler's equations): their world
# L = RΛ is kept to the method's order, not to round-off (tests/test_integrators.py measures that order).
BODY_FRAME_L = ("rk4_body",)


@settings(max_examples=15)
@given(free_bodies(), st.sampled_from(list(INTEGRATORS)))
def test_torque_free_flight_conserves_world_p_and_L(bodies, name):
    model, s0 = bodies
    states = integrate(name, System(model), s0, T_OUT, DT)
    for s in states:
        np.testing.assert_allclose(s.p, s0.p, rtol=0, atol=TOL_ROUNDOFF * (1 + np.abs(s0.p).max()))
        if name not in BODY_FRAME_L:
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
@given(free_bodies(), st.sampled_from(["rk4", "rk4_body", "rkmk4", "splitting", "exact"]))
def test_accurate_methods_keep_energy(bodies, name):
    # |ω| ≤ 3√3 rad/s, h = 1e-2: splitting's bounded error is O((h|ω|)²) ≈ 3e-3 at worst; RK4-type O(h⁴)
    model, s0 = bodies
    E = np.array([s.energy(model) for s in integrate(name, System(model), s0, T_OUT, DT)])
    tol = {"splitting": 5e-3, "rk4": 1e-5, "rk4_body": 1e-5, "rkmk4": 1e-5, "exact": 1e-12}[name]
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
        # batched and single matmuls may round differently: ~1e-16 per step over 50 steps
        np.testing.assert_allclose(together.R[i], alone.R[0], atol=1e-13)


@settings(max_examples=10)
@given(free_bodies(), vectors(20.0), st.sampled_from(FIXED))
def test_gravity_changes_p_by_m_g_t(bodies, g, name):
    model, s0 = bodies
    s = integrate(name, System(model, (Gravity(g),)), s0, T_OUT, DT)[-1]
    # constant force: every method adds h m g exactly per step, up to round-off (50 additions of ≤ 200 N s)
    np.testing.assert_allclose(s.p, s0.p + model.m[:, None] * g * T_OUT[-1], atol=1e-11 * (1 + np.abs(g).max()))


# --------------------------------------------------------------------------------------------------
# The collision impulse (reference/collision/impulse.py)
# --------------------------------------------------------------------------------------------------

@st.composite
def colliding_pairs(draw):
    """Two bodies (B possibly static) touching at a point, with a normal n from B to A and v_rel < 0."""
    bodies = []
    for static in (False, draw(st.booleans())):
        J0 = draw(spd_inertias())
        R = draw(rotations())
        m = draw(st.floats(0.1, 10.0))
        inv_m, J_inv = (0.0, np.zeros((3, 3))) if static else (1.0 / m, R @ np.linalg.inv(J0) @ R.T)
        v = np.zeros(3) if static else draw(vectors(5.0))
        w = np.zeros(3) if static else draw(vectors(5.0))
        r = draw(vectors(1.0))
        bodies.append(dict(inv_m=inv_m, m=np.inf if static else m, J_inv=J_inv, J=None if static else R @ J0 @ R.T,
                           v=v, w=w, r=r, x=draw(vectors(3.0))))
    n = draw(unit_vectors())
    a, b = bodies
    v_rel = imp.relative_velocity(n, a["v"], a["w"], a["r"], b["v"], b["w"], b["r"])
    if v_rel > -1e-3:  # make it colliding by flipping the normal, or skip if it is (nearly) resting
        n = -n
        v_rel = -v_rel
    assume(v_rel < -1e-3)
    return a, b, n, v_rel


def _after(body, p, L):
    if body["inv_m"] == 0.0:
        return body["v"], body["w"]
    return p * body["inv_m"], body["J_inv"] @ L


def _momenta(body):
    if body["inv_m"] == 0.0:
        return np.zeros(3), np.zeros(3)
    return body["v"] / body["inv_m"], body["J"] @ body["w"]


def _impulse(a, b, n, v_rel, eps):
    wa = imp.effective_inverse_mass(a["inv_m"], a["J_inv"], a["r"], n)
    wb = imp.effective_inverse_mass(b["inv_m"], b["J_inv"], b["r"], n)
    dp = imp.impulse_magnitude(v_rel, eps, wa, wb)
    (pa, La), (pb, Lb) = _momenta(a), _momenta(b)
    return (pa, La, pb, Lb), imp.apply_impulse(pa, La, pb, Lb, a["r"], b["r"], n, dp), (wa, wb, dp)


# Impulses of ~10 N s on unit-scale bodies: round-off in momenta is ~1e-14, in velocities ~1e-12.
TOL_IMPULSE = 1e-9


@given(colliding_pairs(), st.floats(0.0, 1.0))
def test_collision_obeys_the_restitution_law(pair, eps):
    a, b, n, v_rel = pair
    _, (pa, La, pb, Lb), _ = _impulse(a, b, n, v_rel, eps)
    va, wa = _after(a, pa, La)
    vb, wb = _after(b, pb, Lb)
    v_rel_after = imp.relative_velocity(n, va, wa, a["r"], vb, wb, b["r"])
    assert abs(v_rel_after + eps * v_rel) < TOL_IMPULSE * (1 + abs(v_rel))


@given(colliding_pairs(), st.floats(0.0, 1.0), vectors(5.0))
def test_collision_conserves_momentum_and_angular_momentum_about_any_point(pair, eps, origin):
    a, b, n, v_rel = pair
    (pa0, La0, pb0, Lb0), (pa, La, pb, Lb), _ = _impulse(a, b, n, v_rel, eps)
    np.testing.assert_allclose(pa + pb, pa0 + pb0, atol=TOL_IMPULSE)
    # The contact point is the same point for both bodies: x_c = x_a + r_a = x_b + r_b. Put B there.
    xa = a["x"]
    xb = xa + a["r"] - b["r"]

    def total_L(pa, La, pb, Lb):  # about the fixed point `origin`: L_com + (x − o) × p
        return La + np.cross(xa - origin, pa) + Lb + np.cross(xb - origin, pb)

    np.testing.assert_allclose(total_L(pa, La, pb, Lb), total_L(pa0, La0, pb0, Lb0), atol=TOL_IMPULSE * 10)


@given(colliding_pairs(), st.floats(0.0, 1.0))
def test_collision_never_creates_energy_and_loses_the_predicted_amount(pair, eps):
    a, b, n, v_rel = pair
    _, (pa, La, pb, Lb), (wa, wb, dp) = _impulse(a, b, n, v_rel, eps)

    def energy(body, v, w):
        if body["inv_m"] == 0.0:
            return 0.0
        return 0.5 * v @ v / body["inv_m"] + 0.5 * w @ body["J"] @ w

    before = energy(a, a["v"], a["w"]) + energy(b, b["v"], b["w"])
    after = energy(a, *_after(a, pa, La)) + energy(b, *_after(b, pb, Lb))
    dT = imp.energy_change(v_rel, eps, wa, wb)
    assert dT <= 0.0
    assert after - before == pytest.approx(dT, abs=TOL_IMPULSE * (1 + before))
