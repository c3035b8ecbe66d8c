"""Mass and inertia: the slide's particle sum, shapes, and what no rigid body can have."""

import numpy as np
import pytest
from hypothesis import given
from scipy.spatial.transform import Rotation

from reference.bodies import InertiaError, Model, box_inertia, check_inertia, particle_body, sphere_inertia
from reference.state import State, inertia_world, inverse_inertia_world

from .strategies import rotations, spd_inertias


def test_particles_at_box_corners():
    # Eight masses m/8 at (±a/2, ±b/2, ±c/2): Ixx = Σ mᵢ (yᵢ² + zᵢ²) = m (b² + c²)/4, products zero.
    a, b, c, m = 0.2, 0.6, 1.0, 4.0
    corners = np.array([[sx * a / 2, sy * b / 2, sz * c / 2] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    mass, com, J0 = particle_body(np.full(8, m / 8), corners + [1.0, 2.0, 3.0])
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(J0, m / 4 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]), atol=1e-14)


def test_uniform_box_and_sphere():
    np.testing.assert_allclose(box_inertia(12.0, (1, 2, 3)), np.diag([13.0, 10.0, 5.0]))
    np.testing.assert_allclose(sphere_inertia(5.0, 2.0), 8.0 * np.eye(3))


@pytest.mark.parametrize("J, why", [
    (np.diag([1.0, 1.0, 3.0]), "triangle inequality"),
    (np.diag([1.0, -1.0, 1.0]), "positive definite"),
    (np.array([[1.0, 0.1, 0], [0.0, 1.0, 0], [0, 0, 1.0]]), "symmetric"),
    (np.diag([1.0, np.nan, 1.0]), "NaN"),
    (np.zeros((3, 3)), "zero"),
])
def test_impossible_inertias_are_rejected(J, why):
    with pytest.raises(InertiaError, match=why):
        check_inertia(J)


@given(spd_inertias())
def test_inertias_of_real_bodies_pass(J):
    check_inertia(J)


@given(spd_inertias(), rotations())
def test_world_inertia_and_its_inverse(J0, R):
    J = inertia_world(R, J0)
    Jinv = inverse_inertia_world(R, np.linalg.inv(J0))
    np.testing.assert_allclose(J @ Jinv, np.eye(3), atol=1e-9)


def test_static_body_has_zero_inverse_mass_and_inertia():
    model = Model.from_bodies(["ground", "box"], [np.inf, 2.0], [None, np.eye(3)], static=[True, False])
    np.testing.assert_array_equal(model.inv_m, [0.0, 0.5])
    np.testing.assert_array_equal(model.J0_inv[0], 0.0)
    s = State(x=np.zeros((2, 3)), R=np.tile(np.eye(3), (2, 1, 1)), p=np.ones((2, 3)), L=np.ones((2, 3)))
    np.testing.assert_array_equal(s.v(model)[0], 0.0)
    np.testing.assert_array_equal(s.omega(model)[0], 0.0)


def test_state_is_immutable():
    s = State(x=np.zeros((1, 3)), R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.zeros((1, 3)))
    with pytest.raises(ValueError):
        s.x[0, 0] = 1.0
    x = np.zeros((1, 3))
    s = State(x=x, R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.zeros((1, 3)))
    x[0, 0] = 5.0  # the caller's array is not the state's
    assert s.x[0, 0] == 0.0


def test_flat_plate_on_the_triangle_bound_is_accepted():
    # A plate in the xy plane has Iz = Σ m (x² + y²) = Ix + Iy: equality in I1 + I2 ≥ I3 is a real body.
    check_inertia(np.diag([1.0, 2.0, 3.0]))
    # The same plate in a tilted frame: eigvalsh returns the moments with round-off (~1e-16 relative),
    # which the input tolerance TOL_INERTIA_INPUT = 1e-9 must absorb.
    V = Rotation.from_rotvec([0.3, -1.1, 0.7]).as_matrix()
    check_inertia(V @ np.diag([1.0, 2.0, 3.0]) @ V.T)
    a, b, m = 0.3, 0.7, 2.0  # a uniform a × b plate of mass m
    check_inertia(np.diag([m * b * b / 12, m * a * a / 12, m * (a * a + b * b) / 12]))


@pytest.mark.parametrize("order", [(0, 1, 2), (2, 0, 1), (1, 2, 0)])
def test_moments_beyond_the_triangle_bound_are_rejected(order):
    # I1 + I2 = 3 < I3 = 3.001 by 3.3e-4 relative: far beyond the 1e-9 input tolerance, in any order.
    moments = np.array([1.0, 2.0, 3.001])[list(order)]
    with pytest.raises(InertiaError, match="triangle inequality"):
        check_inertia(np.diag(moments))
