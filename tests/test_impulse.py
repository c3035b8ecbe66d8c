"""The collision impulse (reference/collision/impulse.py): the lecture's steps 4–6, checked by what they
must achieve — the restitution law, conservation of momentum, the energy loss, a static body unmoved."""

import numpy as np
import pytest

from reference.bodies import Model, box_inertia, sphere_inertia
from reference.collision import impulse as im
from reference.state import State, inverse_inertia_world, kinetic_energy

from derivations._common import anisotropic_inertia, random_rotation, rng

# Float64 round-off of a few dozen operations on O(1) to O(10) numbers.
TOL = 1e-12


def colliding_pair(seed, static_b=False):
    """Two anisotropic, rotated bodies touching at one point with off-centre offsets, approaching there.

    Returns (model, state, ra, rb, n) with n a unit normal from B to A and v_rel⁻ < 0.
    """
    gen = rng(seed)
    model = Model.from_bodies(["A", "B"], gen.uniform(0.5, 2.0, 2), [anisotropic_inertia(gen) for _ in range(2)],
                              static=[False, static_b])
    p = gen.normal(size=(2, 3))
    L = gen.normal(size=(2, 3))
    if static_b:
        p[1] = L[1] = 0.0
    state = State(x=gen.normal(size=(2, 3)), R=random_rotation(gen, 2), p=p, L=L)
    ra = gen.normal(size=3)
    rb = state.x[0] + ra - state.x[1]  # the same contact point seen from B
    n = gen.normal(size=3)
    n /= np.linalg.norm(n)
    if v_rel(model, state, ra, rb, n) > 0:
        n = -n
    return model, state, ra, rb, n


def v_rel(model, state, ra, rb, n):
    v, w = state.v(model), state.omega(model)
    return im.relative_velocity(n, v[0], w[0], ra, v[1], w[1], rb)


def collide(model, state, ra, rb, n, eps):
    """The lecture's steps 4–6 with the reference functions. Returns (state after, v_rel⁻, wa, wb, Δp)."""
    J_inv = state.J_inv(model)
    v_minus = v_rel(model, state, ra, rb, n)
    wa = im.effective_inverse_mass(model.inv_m[0], J_inv[0], ra, n)
    wb = im.effective_inverse_mass(model.inv_m[1], J_inv[1], rb, n)
    dp = im.impulse_magnitude(v_minus, eps, wa, wb)
    pa, La, pb, Lb = im.apply_impulse(state.p[0], state.L[0], state.p[1], state.L[1], ra, rb, n, dp)
    return state.replace(p=np.stack([pa, pb]), L=np.stack([La, Lb])), v_minus, wa, wb, dp


# --------------------------------------------------------------------------------------------------
# velocities and classification
# --------------------------------------------------------------------------------------------------


def test_point_velocity_adds_translation_and_rotation():
    np.testing.assert_allclose(im.point_velocity([1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [5.0, 0.0, 0.0]), [1, 2, 3])
    # spinning about z at 2 rad/s, a point 0.5 m out on x moves at 1 m/s along y
    np.testing.assert_allclose(im.point_velocity([0.0, 0.0, 0.0], [0.0, 0.0, 2.0], [0.5, 0.0, 0.0]), [0, 1, 0])


def test_point_velocity_is_vectorised_over_bodies():
    gen = rng(1)
    v, w, r = gen.normal(size=(3, 5, 3))
    out = im.point_velocity(v, w, r)
    assert out.shape == (5, 3)
    np.testing.assert_allclose(out[3], v[3] + np.cross(w[3], r[3]))


def test_relative_velocity_is_negative_when_approaching():
    n = np.array([0.0, 0.0, 1.0])  # from B (below) to A (above)
    zero = np.zeros(3)
    assert im.relative_velocity(n, [0, 0, -2.0], zero, zero, zero, zero, zero) == pytest.approx(-2.0)
    assert im.relative_velocity(n, zero, zero, zero, [0, 0, -2.0], zero, zero) == pytest.approx(2.0)
    # rotation alone: A spins with ω = −e_x, contact at r = −e_y, so ω × r = e_z: the point lifts off
    assert im.relative_velocity(n, zero, [-1.0, 0, 0], [0, -1.0, 0], zero, zero, zero) == pytest.approx(1.0)


@pytest.mark.parametrize("v, kind", [(0.2, "separating"), (-0.2, "colliding"), (0.0, "resting"),
                                     (0.1, "resting"), (-0.1, "resting")])
def test_classify_by_the_sign_of_v_rel(v, kind):
    assert im.classify(v, 0.1) == kind  # |v_rel| ≤ tol (boundary included) is resting


def test_classify_arrays():
    assert list(im.classify(np.array([1.0, -1.0, 0.0]), 1e-3)) == ["separating", "colliding", "resting"]


# --------------------------------------------------------------------------------------------------
# effective inverse mass
# --------------------------------------------------------------------------------------------------


# w's definition and the centred contact (w = 1/m) are the exercise's properties (validation/exercises/contact.py),
# which tests/test_exercises.py runs on the reference.


def test_effective_inverse_mass_of_a_lever():
    # a box hit at its corner along z: r × n = (y, −x, 0), w = 1/m + y²/Ixx + x²/Iyy for a diagonal J
    m, size = 2.0, np.array([1.0, 2.0, 3.0])
    J = box_inertia(m, size)
    r = np.array([0.5, 1.0, -1.5])
    expected = 1 / m + r[1] ** 2 / J[0, 0] + r[0] ** 2 / J[1, 1]
    assert im.effective_inverse_mass(1 / m, np.linalg.inv(J), r, [0.0, 0.0, 1.0]) == pytest.approx(expected)


def test_effective_inverse_mass_of_a_static_body_is_zero():
    assert im.effective_inverse_mass(0.0, np.zeros((3, 3)), [0.3, -0.2, 0.9], [0.0, 0.0, 1.0]) == 0.0


# --------------------------------------------------------------------------------------------------
# the impulse
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("eps", [0.0, 0.3, 1.0])
@pytest.mark.parametrize("seed", [11, 12, 13])
def test_impulse_gives_the_restitution_law(seed, eps):
    model, state, ra, rb, n = colliding_pair(seed)
    after, v_minus, *_ = collide(model, state, ra, rb, n, eps)
    assert v_minus < 0
    assert v_rel(model, after, ra, rb, n) == pytest.approx(-eps * v_minus, abs=TOL * 10)


@pytest.mark.parametrize("seed", [21, 22, 23])
def test_collision_conserves_momentum(seed):
    model, state, ra, rb, n = colliding_pair(seed)
    after, *_ = collide(model, state, ra, rb, n, 0.5)
    np.testing.assert_allclose(after.p.sum(axis=0), state.p.sum(axis=0), atol=TOL)
    # angular momentum about a fixed point O: Σ (x − O) × p + L
    O = np.array([3.0, -1.0, 2.0])
    L_O = lambda s: sum(np.cross(s.x[k] - O, s.p[k]) + s.L[k] for k in range(2))  # noqa: E731
    np.testing.assert_allclose(L_O(after), L_O(state), atol=TOL * 10)


@pytest.mark.parametrize("eps", [0.0, 0.5, 1.0])
def test_collision_loses_the_predicted_energy(eps):
    model, state, ra, rb, n = colliding_pair(31)
    after, v_minus, wa, wb, _ = collide(model, state, ra, rb, n, eps)
    dT = kinetic_energy(model, after).sum() - kinetic_energy(model, state).sum()
    assert dT == pytest.approx(-(1 - eps**2) * v_minus**2 / (2 * (wa + wb)), abs=TOL * 10)
    assert dT == pytest.approx(im.energy_change(v_minus, eps, wa, wb), abs=TOL * 10)
    assert dT <= TOL
    if eps == 1.0:
        assert abs(dT) < TOL * 10  # elastic: no loss


def test_static_body_gets_no_velocity():
    model, state, ra, rb, n = colliding_pair(41, static_b=True)
    J_inv = state.J_inv(model)
    assert im.effective_inverse_mass(model.inv_m[1], J_inv[1], rb, n) == 0.0
    after, v_minus, *_ = collide(model, state, ra, rb, n, 0.5)
    np.testing.assert_array_equal(after.v(model)[1], 0.0)
    np.testing.assert_array_equal(after.omega(model)[1], 0.0)
    assert v_rel(model, after, ra, rb, n) == pytest.approx(-0.5 * v_minus, abs=TOL * 10)


def test_two_static_bodies_get_no_impulse():
    assert im.impulse_magnitude(-1.0, 0.5, 0.0, 0.0) == 0.0
    assert im.energy_change(-1.0, 0.5, 0.0, 0.0) == 0.0


def test_equal_spheres_head_on_exchange_velocities():
    # the textbook check: equal masses, central elastic impact ⇒ the velocities are exchanged
    m, radius = 1.5, 0.2
    J_inv = np.linalg.inv(sphere_inertia(m, radius))
    n = np.array([1.0, 0.0, 0.0])  # from B (left) to A (right)
    va, vb = np.array([-2.0, 0.0, 0.0]), np.array([0.5, 0.0, 0.0])
    ra, rb = -radius * n, radius * n
    zero = np.zeros(3)
    w = im.effective_inverse_mass(1 / m, J_inv, ra, n)
    dp = im.impulse_magnitude(im.relative_velocity(n, va, zero, ra, vb, zero, rb), 1.0, w, w)
    pa, La, pb, Lb = im.apply_impulse(m * va, zero, m * vb, zero, ra, rb, n, dp)
    np.testing.assert_allclose(pa / m, vb, atol=TOL)
    np.testing.assert_allclose(pb / m, va, atol=TOL)
    np.testing.assert_allclose(La, 0.0, atol=TOL)  # a central impact does not spin the spheres
    np.testing.assert_allclose(Lb, 0.0, atol=TOL)


def test_apply_impulse_does_not_modify_its_inputs():
    p_a, L_a, p_b, L_b = (np.ones(3) * k for k in range(4))
    copies = [a.copy() for a in (p_a, L_a, p_b, L_b)]
    im.apply_impulse(p_a, L_a, p_b, L_b, np.ones(3), -np.ones(3), np.array([0.0, 0.0, 1.0]), 2.0)
    for a, b in zip((p_a, L_a, p_b, L_b), copies):
        np.testing.assert_array_equal(a, b)


def test_impulse_functions_are_vectorised_over_contacts():
    gen = rng(51)
    k = 4
    n = gen.normal(size=(k, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    r = gen.normal(size=(k, 3))
    J0 = np.array([anisotropic_inertia(gen) for _ in range(k)])
    J_inv = inverse_inertia_world(random_rotation(gen, k), np.linalg.inv(J0))
    inv_m = gen.uniform(0.5, 2.0, k)
    w = im.effective_inverse_mass(inv_m, J_inv, r, n)
    assert w.shape == (k,)
    for i in range(k):
        assert w[i] == pytest.approx(im.effective_inverse_mass(inv_m[i], J_inv[i], r[i], n[i]))
    dp = im.impulse_magnitude(-np.ones(k), 0.5, w, w)
    assert dp.shape == (k,)
    zeros = np.zeros((k, 3))
    pa, La, pb, Lb = im.apply_impulse(zeros, zeros, zeros, zeros, r, r, n, dp)
    np.testing.assert_allclose(pa, dp[:, None] * n)
    np.testing.assert_allclose(Lb, -np.cross(r, dp[:, None] * n))
