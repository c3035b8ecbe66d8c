"""The state s = (x, R, p, L) and what is derived from it: here, the kinetic energy by hand."""

import numpy as np
import pytest

from reference.bodies import Model
from reference.state import State

from . import independent

# A tilted box with a full (non-diagonal) body inertia, moving and tumbling about no principal axis;
# mass ≠ 1 so that p·p and p·v differ. Principal moments 0.0145, 0.0307, 0.0378 kg m².
M_BOX = 2.5  # kg
J_FULL = np.array([[0.034, 0.004, -0.003], [0.004, 0.028, 0.005], [-0.003, 0.005, 0.021]])
Q_TILT = np.array([0.8988771, 0.2996257, -0.1997505, 0.2496881])
V = np.array([3.0, -1.0, 8.0])  # m/s, world
W = np.array([2.0, -3.0, 6.0])  # rad/s, world
# A dozen flops and one 3×3 inverse (condition number 2.6) on numbers of order 1: round-off.
TOL_ROUNDOFF = 1e-13


def hand_kinetic_energy(m, J0, R, v, w):
    """T = ½ m |v|² + ½ ωᵀ J ω with J = R J0 Rᵀ, written out as sums over components."""
    J = R @ J0 @ R.T
    translational = 0.5 * m * sum(v[i] * v[i] for i in range(3))
    rotational = 0.5 * sum(w[i] * J[i, j] * w[j] for i in range(3) for j in range(3))
    return translational + rotational


def test_energy_is_half_m_v_squared_plus_half_omega_J_omega():
    # Box and a static ground: the ground (inverse mass and inertia 0) has no kinetic energy whatever
    # p and L it is given.
    model = Model.from_bodies(["box", "ground"], [M_BOX, np.inf], [J_FULL, None], static=[False, True])
    R = independent.quaternion_matrix(Q_TILT)
    state = State(
        x=np.zeros((2, 3)),
        R=np.stack([R, np.eye(3)]),
        p=np.stack([M_BOX * V, np.ones(3)]),  # p = m v
        L=np.stack([R @ J_FULL @ R.T @ W, np.ones(3)]),  # L = J ω
    )
    expected = hand_kinetic_energy(M_BOX, J_FULL, R, V, W)
    assert state.energy(model)[0] == pytest.approx(expected, rel=TOL_ROUNDOFF)
    assert state.energy(model)[1] == 0.0


@pytest.mark.parametrize("moving", ["translation", "rotation"])
def test_energy_of_pure_translation_and_pure_rotation(moving):
    # Each half of the formula on its own, so that a wrong factor on one cannot hide behind the other.
    model = Model.from_bodies(["box"], [M_BOX], [J_FULL])
    R = independent.quaternion_matrix(Q_TILT)
    v = V if moving == "translation" else np.zeros(3)
    w = W if moving == "rotation" else np.zeros(3)
    state = State(x=np.zeros((1, 3)), R=R[None], p=(M_BOX * v)[None], L=(R @ J_FULL @ R.T @ w)[None])
    assert state.energy(model)[0] == pytest.approx(hand_kinetic_energy(M_BOX, J_FULL, R, v, w), rel=TOL_ROUNDOFF)


def test_state_subset_is_those_rows_in_that_order():
    # three bodies with different x, R, p, L: the subset's arrays are rows idx of each, in that order, and
    # read-only like any state's; with the model's subset it gives the same derived quantities
    rng = np.random.default_rng(7)
    R = np.array([independent.quaternion_matrix(q / np.linalg.norm(q)) for q in rng.normal(size=(3, 4))])
    s = State(x=rng.normal(size=(3, 3)), R=R, p=rng.normal(size=(3, 3)), L=rng.normal(size=(3, 3)))
    idx = [2, 1]
    sub = s.subset(idx)
    for field in ("x", "R", "p", "L"):
        np.testing.assert_array_equal(getattr(sub, field), getattr(s, field)[idx])
        assert not getattr(sub, field).flags.writeable
    model = Model.from_bodies(["a", "b", "c"], [1.0, M_BOX, 3.0], [np.eye(3), J_FULL, 2.0 * np.eye(3)])
    np.testing.assert_array_equal(sub.omega(model.subset(idx)), s.omega(model)[idx])
    np.testing.assert_array_equal(s.subset(np.array([False, True, True])).x, s.x[1:])
