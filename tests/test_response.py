"""Several contacts at one instant (``collision.response``): the simultaneous Newton law solved as an LCP,
impacts in rounds, and resting forces — against the slide's single impulse, conservation laws, the energy
identity ΔT = ½(1 − ε)λᵀv_rel⁻ ≤ 0, symmetry, and what the other laws get wrong.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.bodies import Model, box_inertia, sphere_inertia
from reference.collision import impulse
from reference.collision.contact_space import (
    ContactPoint,
    body_velocities,
    contact_jacobian,
    relative_velocities,
    wrench_of,
)
from reference.collision.response import impact_rounds, solve_normal_lcp
from reference.state import State, kinetic_energy

from .strategies import contact_problems, rotations, spd_inertias, unit_vectors, vectors

# Round-off of sums of a few products of O(1) numbers: momenta, energies, velocities.
TOL_ROUNDOFF = 1e-12
# The KKT conditions of the LCP as BVLS leaves them: to round-off of the speeds (m/s) and impulses (N s).
TOL_KKT = 1e-11


def _state(x, R=None, v=None, w=None, model=None):
    """A State from positions, rotations, velocities and angular velocities (world)."""
    n = len(x)
    R = np.repeat(np.eye(3)[None], n, 0) if R is None else np.asarray(R, dtype=float)
    v = np.zeros((n, 3)) if v is None else np.asarray(v, dtype=float)
    w = np.zeros((n, 3)) if w is None else np.asarray(w, dtype=float)
    J = R @ model.J0 @ np.swapaxes(R, -1, -2)
    p = np.where(model.dynamic[:, None], np.where(model.dynamic, model.m, 0.0)[:, None] * v, 0.0)
    L = np.where(model.dynamic[:, None], np.einsum("nij,nj->ni", J, w), 0.0)
    return State(x=np.asarray(x, dtype=float), R=R, p=p, L=L)


def _angular_momentum_about_origin(model, s):
    """Σ (x × p + L) over the moving bodies (a static body takes up the reaction but never moves)."""
    dyn = model.dynamic
    return (np.cross(s.x, s.p) + s.L)[dyn].sum(axis=0)


# --------------------------------------------------------------------------------------------------
# One contact: the slide's impulse
# --------------------------------------------------------------------------------------------------


@given(spd_inertias(), spd_inertias(), rotations(), rotations(), vectors(1.0), unit_vectors(), vectors(3.0),
       vectors(3.0), vectors(3.0), vectors(3.0), st.floats(0.0, 1.0), st.floats(0.2, 5.0), st.floats(0.2, 5.0))
@settings(max_examples=60)
def test_one_contact_is_the_slides_impulse(Ja, Jb, Ra, Rb, c, n, va, wa, vb, wb, eps, ma, mb):
    model = Model.from_bodies(["a", "b"], [ma, mb], [Ja, Jb])
    s = _state([[0.0, 0, 0], [0.5, 0.2, -0.3]], R=[Ra, Rb], v=[va, vb], w=[wa, wb], model=model)
    contact = ContactPoint(0, 1, np.asarray(c), np.asarray(n))
    v_rel = relative_velocities(model, s, [contact])[0]
    if v_rel >= 0:
        return  # the law pushes only an approaching contact
    lam, u_plus, _ = solve_normal_lcp(model, s, [contact], body_velocities(model, s), eps)
    w_a = impulse.effective_inverse_mass(1 / ma, s.J_inv(model)[0], c - s.x[0], n)
    w_b = impulse.effective_inverse_mass(1 / mb, s.J_inv(model)[1], c - s.x[1], n)
    assert lam[0] == pytest.approx(impulse.impulse_magnitude(v_rel, eps, w_a, w_b), rel=1e-9, abs=1e-12)


# --------------------------------------------------------------------------------------------------
# Many contacts: the LCP's conditions and what follows from them
# --------------------------------------------------------------------------------------------------


@given(contact_problems())
@settings(max_examples=80, deadline=None)
def test_simultaneous_impulses_solve_the_complementarity_problem(problem):
    model, s, contacts, eps = problem
    u = body_velocities(model, s)
    lam, u_plus, residual = solve_normal_lcp(model, s, contacts, u, eps)
    G = contact_jacobian(s, contacts, model.n)
    v_minus = np.einsum("kij,ij->k", G, u)
    v_plus = np.einsum("kij,ij->k", G, u_plus)
    scale = 1.0 + np.abs(v_minus).max()
    w = v_plus + eps * v_minus  # ≥ 0, and 0 where λ > 0
    assert np.all(lam >= 0.0)
    assert np.all(w >= -TOL_KKT * scale)
    assert np.all(np.abs(lam * w) <= TOL_KKT * scale * (1 + lam.max()))
    assert residual <= TOL_KKT * scale * (1 + lam.max())


@given(contact_problems())
@settings(max_examples=80, deadline=None)
def test_simultaneous_impulses_conserve_momentum_and_dissipate(problem):
    model, s, contacts, eps = problem
    u = body_velocities(model, s)
    lam, u_plus, _ = solve_normal_lcp(model, s, contacts, u, eps)
    P, H = wrench_of(s, contacts, lam, model.n)
    after = s.replace(p=s.p + P, L=s.L + H)
    # the impulses are internal: the momenta of all bodies, static ones included, balance exactly
    assert np.allclose(after.p.sum(0), s.p.sum(0), atol=TOL_ROUNDOFF * (1 + np.abs(s.p).max()))
    L0 = (np.cross(s.x, s.p) + s.L).sum(0)
    L1 = (np.cross(after.x, after.p) + after.L).sum(0)
    assert np.allclose(L1, L0, atol=TOL_ROUNDOFF * (1 + np.abs(L0).max() + np.abs(lam).sum()))
    # the velocities the momenta give are the LCP's u⁺
    np.testing.assert_allclose(np.concatenate([after.v(model), after.omega(model)], 1)[model.dynamic],
                               u_plus[model.dynamic], atol=1e-9 * (1 + np.abs(u).max()))
    # ΔT = ½(1 − ε) λᵀ v_rel⁻ ≤ 0 (module docstring of collision.response)
    G = contact_jacobian(s, contacts, model.n)
    v_minus = np.einsum("kij,ij->k", G, u)
    dT = kinetic_energy(model, after).sum() - kinetic_energy(model, s).sum()
    T0 = kinetic_energy(model, s).sum()
    assert dT == pytest.approx(0.5 * (1 - eps) * lam @ v_minus, abs=1e-9 * (1 + T0))
    assert dT <= 1e-9 * (1 + T0)


@given(contact_problems(), st.randoms(use_true_random=False))
@settings(max_examples=40, deadline=None)
def test_result_does_not_depend_on_the_order_of_contacts(problem, rnd):
    model, s, contacts, eps = problem
    u = body_velocities(model, s)
    _, u1, _ = solve_normal_lcp(model, s, contacts, u, eps)
    shuffled = list(contacts)
    rnd.shuffle(shuffled)
    _, u2, _ = solve_normal_lcp(model, s, shuffled, u, eps)
    # u⁺ is unique even where λ is not (the LCP of a PSD matrix); to round-off of the speeds
    np.testing.assert_allclose(u1, u2, atol=1e-9 * (1 + np.abs(u).max()))


# --------------------------------------------------------------------------------------------------
# Impacts with closed forms, and the laws that fail them
# --------------------------------------------------------------------------------------------------

R_BALL = 0.05


def _row_of_balls(n, gap=0.0, v0=1.0):
    """n equal unit-mass balls on the x axis, touching (or ``gap`` apart); the first moves at v0."""
    model = Model.from_bodies([f"b{k}" for k in range(n)], [1.0] * n, [sphere_inertia(1.0, R_BALL)] * n)
    x = np.array([[k * (2 * R_BALL + gap), 0.0, 0.0] for k in range(n)])
    v = np.zeros((n, 3))
    v[0, 0] = v0
    s = _state(x, v=v, model=model)
    contacts = [ContactPoint(k + 1, k, x[k] + [R_BALL, 0, 0], np.array([1.0, 0.0, 0.0])) for k in range(n - 1)]
    return model, s, contacts


@pytest.mark.parametrize("n", [2, 3, 5])
def test_touching_cradle_in_rounds_gives_the_cradles_answer(n):
    # ε = 1, equal masses: the answer of the gaps (each impact an exchange) is that the last ball leaves
    # with v0 and the others rest. The rounds law reproduces it for touching balls.
    model, s, contacts = _row_of_balls(n)
    result = impact_rounds(model, s, contacts, restitution=1.0, v_rest=0.0)
    v = result.state.v(model)[:, 0]
    expected = np.zeros(n)
    expected[-1] = 1.0
    np.testing.assert_allclose(v, expected, atol=TOL_ROUNDOFF)
    assert result.rounds == n - 1
    assert kinetic_energy(model, result.state).sum() == pytest.approx(0.5, rel=TOL_ROUNDOFF)


def test_touching_cradle_plastic_moves_off_together():
    # ε = 0: a perfectly plastic chain ends with every ball at v0/n (momentum n·(v0/n) = v0), as the
    # pairwise plastic impacts converge to; the rounds law reaches it exactly.
    n = 3
    model, s, contacts = _row_of_balls(n)
    result = impact_rounds(model, s, contacts, restitution=0.0, v_rest=0.0)
    np.testing.assert_allclose(result.state.v(model)[:, 0], np.full(n, 1.0 / n), atol=TOL_ROUNDOFF)


def test_one_lcp_over_all_touching_contacts_fails_break_away():
    # What the rounds avoid: one LCP over every touching contact (the usual time-stepping law) sends the
    # struck pair off together, −v/3, 2v/3, 2v/3 for three balls with ε = 1 (notes/contact.md). Momentum
    # and energy are conserved, yet the cradle does not do this: Smith et al.'s break-away fails.
    model, s, contacts = _row_of_balls(3)
    u = body_velocities(model, s)
    _, u_plus, _ = solve_normal_lcp(model, s, contacts, u, 1.0)
    np.testing.assert_allclose(u_plus[:, 0], [-1 / 3, 2 / 3, 2 / 3], atol=TOL_ROUNDOFF)
    p = model.m @ u_plus[:, 0]
    T = 0.5 * model.m @ u_plus[:, 0] ** 2
    assert p == pytest.approx(1.0) and T == pytest.approx(0.5)


def _box_landing_flat(eps=0.5, v=3.0):
    model = Model.from_bodies(["box", "ground"], [2.0, 1.0], [box_inertia(2.0, [0.4, 0.3, 0.2]), None],
                              static=[False, True])
    s = _state([[0, 0, 0.1], [0, 0, 0]], v=[[0, 0, -v], [0, 0, 0]], model=model)
    corners = [ContactPoint(0, 1, np.array([sx * 0.2, sy * 0.15, 0.0]), np.array([0.0, 0.0, 1.0]))
               for sx in (-1, 1) for sy in (-1, 1)]
    return model, s, corners


def test_box_landing_flat_bounces_straight_without_spin():
    model, s, corners = _box_landing_flat()
    result = impact_rounds(model, s, corners, restitution=0.5, v_rest=0.0)
    assert np.abs(result.state.omega(model)[0]).max() <= TOL_ROUNDOFF
    assert result.state.v(model)[0] == pytest.approx([0, 0, 1.5], abs=TOL_ROUNDOFF)
    np.testing.assert_allclose(result.v_after, 1.5, rtol=TOL_ROUNDOFF)


def test_sequential_impulses_spin_a_box_landing_flat():
    # What the simultaneous law avoids: the slide's impulse applied corner after corner (each on the
    # velocities the previous one left) depends on the order and sets the box spinning.
    model, s, corners = _box_landing_flat()
    spins = []
    for order in ([0, 1, 2, 3], [3, 2, 1, 0]):
        state = s
        for k in order:
            c = corners[k]
            v_rel = relative_velocities(model, state, [c])[0]
            if v_rel < 0:
                lam, _, _ = solve_normal_lcp(model, state, [c],
                                             body_velocities(model, state), 0.5)
                P, H = wrench_of(state, [c], lam, model.n)
                state = state.replace(p=state.p + P, L=state.L + H)
        spins.append(state.omega(model)[0])
    assert np.linalg.norm(spins[0]) > 1.0  # rad/s: tipped by the first corner treated
    assert not np.allclose(spins[0], spins[1])  # and a different spin for another order


def test_symmetric_impact_gives_symmetric_result():
    # A ball moving along −x hits two equal balls touching it symmetrically at ±60°: the struck balls
    # leave mirror-symmetric (y ↦ −y) and the striker keeps y-velocity 0.
    r = R_BALL
    model = Model.from_bodies(["s", "u", "d"], [1.0, 1.0, 1.0], [sphere_inertia(1.0, r)] * 3)
    ang = np.radians(60.0)
    xu = 2 * r * np.array([-np.cos(ang), np.sin(ang), 0.0])
    xd = xu * [1, -1, 1]
    s = _state([[0, 0, 0], xu, xd], v=[[-1.0, 0, 0], [0, 0, 0], [0, 0, 0]], model=model)
    contacts = [ContactPoint(k, 0, 0.5 * (s.x[k] + s.x[0]), s.x[k] / np.linalg.norm(s.x[k])) for k in (1, 2)]
    result = impact_rounds(model, s, contacts, restitution=0.8, v_rest=0.0)
    v = result.state.v(model)
    np.testing.assert_allclose(v[1], v[2] * [1, -1, 1], atol=TOL_ROUNDOFF)
    assert abs(v[0, 1]) <= TOL_ROUNDOFF
    assert np.all(result.v_after >= -TOL_ROUNDOFF)


def test_rack_of_touching_balls_is_solved_to_optimality():
    # scipy.optimize.nnls returned a non-optimal point with a wrong residual for this rank-deficient
    # problem (a triangle of touching balls, each also on the table): the resting forces pushed the rack
    # apart at rest. The weights of resting balls must be carried by the table alone.
    r, m, g, h = 0.028575, 0.17, 9.81, 1e-2
    xs = [(0.0, 0.0)]
    xs += [(row * r * np.sqrt(3), (j - row / 2) * 2 * r) for row in range(1, 4) for j in range(row + 1)]
    n = len(xs)
    model = Model.from_bodies([f"b{k}" for k in range(n)] + ["table"], [m] * n + [1.0],
                              [sphere_inertia(m, r)] * n + [None], static=[False] * n + [True])
    x = np.array([[a, b, r] for a, b in xs] + [[0, 0, 0]])
    s = _state(x, model=model)
    contacts = [ContactPoint(k, n, x[k] - [0, 0, r], np.array([0, 0, 1.0])) for k in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            d = x[i] - x[j]
            if abs(np.linalg.norm(d) - 2 * r) < 1e-9:
                contacts.append(ContactPoint(i, j, 0.5 * (x[i] + x[j]), d / np.linalg.norm(d)))
    u_star = np.zeros((n + 1, 6))
    u_star[:n, 2] = -g * h  # where gravity leads over one step
    lam, u_plus, _ = solve_normal_lcp(model, s, contacts, u_star, 0.0)
    np.testing.assert_allclose(u_plus, 0.0, atol=1e-12)
    np.testing.assert_allclose(lam[:n], m * g * h, rtol=1e-12)  # each ball's weight × h, on the table
    assert np.abs(lam[n:]).max() <= 1e-12  # no force between the balls
