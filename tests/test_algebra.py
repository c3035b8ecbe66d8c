"""Rotation algebra: the skew matrix, the exponential map and its inverse derivative, quaternions."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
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
# Products and sums of a few unit-scale doubles (|a|, |b| ≤ 10: products ≤ 100, so ~1e-14 absolute).
TOL_ROUNDOFF = 1e-12


# skew itself ([a]× b = a × b, antisymmetry) is checked by the exercise's properties, which the suite hands the
# reference (tests/test_exercises.py): written once, in validation/exercises/inertia.py.
@given(vectors(), vectors())
@example(np.zeros(3), np.ones(3))
def test_cross_and_unskew_agree_with_numpy_and_skew(a, b):
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=TOL_ROUNDOFF)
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
    assert np.allclose(q2, q, atol=TOL_ROUNDOFF) or np.allclose(q2, -q, atol=TOL_ROUNDOFF)


def test_quaternion_order_is_w_first():
    # A quarter turn about z: (w, x, y, z) = (cos 45°, 0, 0, sin 45°) maps x to y.
    R = quat_wxyz_to_matrix([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_orthonormalize_and_angle_between():
    R = exp_so3(np.array([0.3, -0.2, 0.5]))
    noisy = R + 1e-6 * np.arange(9).reshape(3, 3)
    assert orthonormality_error(orthonormalize(noisy)) < 1e-14
    assert rotation_angle_between(exp_so3(np.array([0, 0, 1e-9])), np.eye(3)) == pytest.approx(1e-9, rel=1e-6)


# --------------------------------------------------------------------------------------------------
# The small-angle series of exp_so3 and dexpinv_so3 (used below |θ| = 1e-4), against the closed forms
# --------------------------------------------------------------------------------------------------

SERIES_BRANCH = 1e-4  # rad: below this |θ| both functions switch to their Taylor series
AXIS = np.array([0.6, -0.48, 0.64])  # a unit axis (0.36 + 0.2304 + 0.4096 = 1) with no zero component
U = np.array([0.3, 1.0, -0.7])
# Angles on both sides of the branch point; 5e-3 and 5e-2 are where a truncated series would already be
# visible in double precision (its next terms, |θ|⁵/120 in exp and |θ|⁶/30240 in dexp⁻¹, exceed 1e-15 there).
ANGLES = [5e-5, 0.99 * SERIES_BRANCH, 1.01 * SERIES_BRANCH, 5e-3, 5e-2, 1.0, 3.0]
# Entries of a rotation matrix are ≤ 1 in size: a correct evaluation is within a few ulp of 1 (2.2e-16).
TOL_ENTRY = 1e-15
# The symmetric off-diagonal part of exp([θ]×) is ((1 − cos|θ|)/|θ|²) θᵢθⱼ ~ 4e-10 at |θ| = 5e-5, but it is
# stored inside entries dominated by the antisymmetric part ~|θ|, whose ulp (~7e-21) limits it to ~2e-11
# relative. 1e-10 sits between that and the |θ|²/12 ≥ 2e-10 relative size of the series' second term.
TOL_SYMMETRIC_PART = 1e-10


def _mp_vector(v):
    import mpmath as mp

    return [mp.mpf(float(x)) for x in v]


def _mp_cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def exp_high_precision(theta):
    """Rodrigues' formula in 40-digit arithmetic: I + (sin a/a) K + ((1 − cos a)/a²) K², rounded to doubles."""
    import mpmath as mp

    with mp.workdps(40):
        t = _mp_vector(theta)
        a = mp.sqrt(sum(x * x for x in t))
        K = mp.matrix([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
        E = mp.eye(3) + (mp.sin(a) / a) * K + ((1 - mp.cos(a)) / a**2) * (K * K)
        return np.array([[float(E[i, j]) for j in range(3)] for i in range(3)])


def dexpinv_high_precision(theta, u):
    """u − ½ θ×u + ((1 − (a/2) cot(a/2))/a²) θ×(θ×u) in 40-digit arithmetic, rounded to doubles."""
    import mpmath as mp

    with mp.workdps(40):
        t, w = _mp_vector(theta), _mp_vector(u)
        a = mp.sqrt(sum(x * x for x in t))
        coef = (1 - (a / 2) * mp.cot(a / 2)) / a**2
        tu = _mp_cross(t, w)
        ttu = _mp_cross(t, tu)
        return np.array([float(w[i] - tu[i] / 2 + coef * ttu[i]) for i in range(3)])


@pytest.mark.parametrize("angle", ANGLES)
def test_exp_matches_high_precision_rodrigues_on_both_branches(angle):
    theta = angle * AXIS
    np.testing.assert_allclose(exp_so3(theta), exp_high_precision(theta), rtol=0, atol=TOL_ENTRY)


@pytest.mark.parametrize("angle", [5e-5, 0.99 * SERIES_BRANCH])
def test_exp_series_keeps_the_symmetric_part_to_its_resolution(angle):
    theta = angle * AXIS
    E, E_hp = exp_so3(theta), exp_high_precision(theta)
    off = ~np.eye(3, dtype=bool)
    S, S_hp = (E + E.T)[off] / 2, (E_hp + E_hp.T)[off] / 2
    np.testing.assert_allclose(S, S_hp, rtol=TOL_SYMMETRIC_PART, atol=0)


@pytest.mark.parametrize("angle", ANGLES)
def test_dexpinv_matches_high_precision_closed_form_on_both_branches(angle):
    # Relative to |u|: the θ×(θ×u) term is ~|θ|²/12 of u, so the series' leading coefficient 1/12 is
    # checked to ~1e-15/(|θ|²/12) relative; its |θ|²/720 correction (~|θ|⁴ of u) is below double resolution.
    theta = angle * AXIS
    np.testing.assert_allclose(dexpinv_so3(theta, U), dexpinv_high_precision(theta, U),
                               rtol=0, atol=TOL_ENTRY * np.linalg.norm(U))


def test_exp_is_continuous_across_the_small_angle_branch():
    # Along one axis exp(θ₊) = exp(θ₋) exp(θ₊ − θ₋), so ‖exp(θ₊) − exp(θ₋)‖_F = ‖exp(Δθ) − I‖_F = 2√2 sin(|Δθ|/2)
    # exactly: the jump across the branch point is O(|Δθ|) = 2e-9, and any mismatch between series and
    # closed form (a coefficient error ε moves entries by ~ε|θ|) shows on top of it.
    below, above = 0.99999 * SERIES_BRANCH * AXIS, 1.00001 * SERIES_BRANCH * AXIS
    jump = np.linalg.norm(exp_so3(above) - exp_so3(below))
    expected = 2 * np.sqrt(2) * np.sin(np.linalg.norm(above - below) / 2)
    # Round-off: entries within TOL_ENTRY of their true values, over a 2e-9 difference.
    assert jump == pytest.approx(expected, rel=0, abs=3 * TOL_ENTRY)


def test_dexpinv_is_continuous_across_the_small_angle_branch():
    # dexp⁻¹_θ(u) − dexp⁻¹_θ'(u) is O(|θ − θ'|) (≈ ½ Δθ × u here); it must equal the high-precision difference.
    below, above = 0.99999 * SERIES_BRANCH * AXIS, 1.00001 * SERIES_BRANCH * AXIS
    jump = dexpinv_so3(above, U) - dexpinv_so3(below, U)
    expected = dexpinv_high_precision(above, U) - dexpinv_high_precision(below, U)
    assert np.linalg.norm(jump) <= np.linalg.norm(above - below) * np.linalg.norm(U)
    np.testing.assert_allclose(jump, expected, rtol=0, atol=3 * TOL_ENTRY * np.linalg.norm(U))


@given(st.lists(st.floats(-1, 1, allow_nan=False), min_size=9, max_size=9), vectors(scale=3.0))
@example([1, 0, 0, 0, 1, 0, 0, 0, 1], np.zeros(3))
@example([1, 0, 0, 0, 1, 0, 0, 0, 1], np.array([1e-9, 0.0, 0.0]))
def test_times_exp_so3_is_R_times_the_exponential(entries, theta):
    """R exp([θ]×) by the rows' cross products equals the product with exp_so3 (itself checked against scipy
    and a high-precision Rodrigues above), to round-off, for any 3×3 R (a rotation or not)."""
    from reference.algebra import times_exp_so3

    R = np.array(entries, dtype=float).reshape(3, 3)
    np.testing.assert_allclose(times_exp_so3(R, theta), R @ exp_so3(theta), rtol=0, atol=TOL_ROUNDOFF)
    stacked = times_exp_so3(np.stack([R, R.T]), np.stack([theta, -theta]))
    np.testing.assert_allclose(stacked[1], R.T @ exp_so3(-theta), rtol=0, atol=TOL_ROUNDOFF)
