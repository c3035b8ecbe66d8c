"""Rotation algebra: the skew matrix, the exponential map and its inverse derivative, quaternions."""

import numpy as np
import pytest
from hypothesis import example, given
from scipy.spatial.transform import Rotation

from reference.algebra import (
    cross,
    dexpinv_so3,
    exp_so3,
    matrix_to_quat_wxyz,
    orthonormality_error,
    orthonormalize,
    quat_wxyz_to_matrix,
    rotation_angle_between,
    skew,
    unskew,
)

from .strategies import unit_quaternions, vectors

# Finite differences with step 1e-6 are accurate to ~1e-10 on unit-scale quantities.
TOL_FINITE_DIFFERENCE = 1e-8


@given(vectors(), vectors())
@example(np.zeros(3), np.ones(3))
def test_skew_matrix_is_the_cross_product(a, b):
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-12)
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=1e-12)
    np.testing.assert_array_equal(skew(a).T, -skew(a))
    np.testing.assert_allclose(unskew(skew(a)), a)


@given(vectors(scale=4.0))
@example(np.zeros(3))
@example(np.array([1e-9, 0.0, 0.0]))
@example(np.array([np.pi, 0.0, 0.0]))
def test_exp_matches_scipy(theta):
    np.testing.assert_allclose(exp_so3(theta), Rotation.from_rotvec(theta).as_matrix(), atol=1e-14)


@given(vectors(scale=3.0), vectors(scale=1.0))
@example(np.zeros(3), np.array([1.0, 2.0, 3.0]))
@example(np.array([1e-6, 2e-6, 0.0]), np.array([0.0, 1.0, 0.0]))
def test_dexpinv_inverts_the_derivative_of_exp(theta, u):
    # d/ds exp(θ + s dexp⁻¹_θ(u)) exp(θ)ᵀ at s = 0 must be [u]×.
    v = dexpinv_so3(theta, u)
    s = 1e-6
    D = (exp_so3(theta + s * v) - exp_so3(theta - s * v)) / (2 * s) @ exp_so3(theta).T
    np.testing.assert_allclose(D, skew(u), atol=TOL_FINITE_DIFFERENCE * max(1.0, np.linalg.norm(v)))


@given(unit_quaternions())
def test_quaternion_round_trip(q):
    R = quat_wxyz_to_matrix(q)
    assert orthonormality_error(R) < 1e-14
    q2 = matrix_to_quat_wxyz(R)
    assert np.allclose(q2, q, atol=1e-12) or np.allclose(q2, -q, atol=1e-12)


def test_quaternion_order_is_w_first():
    # A quarter turn about z: (w, x, y, z) = (cos 45°, 0, 0, sin 45°) maps x to y.
    R = quat_wxyz_to_matrix([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_orthonormalize_and_angle_between():
    R = exp_so3(np.array([0.3, -0.2, 0.5]))
    noisy = R + 1e-6 * np.arange(9).reshape(3, 3)
    assert orthonormality_error(orthonormalize(noisy)) < 1e-14
    assert rotation_angle_between(exp_so3(np.array([0, 0, 1e-9])), np.eye(3)) == pytest.approx(1e-9, rel=1e-6)
