"""Tests of the exact torque-free motion (reference/free_rotation.py).

The referee is an independent numerical solve written here: Euler's equations in the body frame,
J0 ω̇ = (J0 ω) × ω with the full (non-diagonal) J0, plus the quaternion kinematics q̇ = ½ q ⊗ (0, ω), by
DOP853 at rtol = atol = 1e-13. Orientations are compared by the rotation angle of R_exact R_refᵀ.
Where the ODE itself is not accurate enough (near the separatrix), closed forms, conservation laws and a
30-digit mpmath solve (slow) take its place.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from reference.free_rotation import _jacobi, body_angular_velocity, torque_free_rotation

from .independent import ODE_ATOL, ODE_RTOL, matrix_quaternion, quaternion_matrix, reference_solve

# --- tolerances ---------------------------------------------------------------------------------------

# Against the referee over 10 s for well-conditioned bodies: DOP853 itself is ≤ 3e-12 rad (rad/s) off
# there (measured); 1e-10 leaves it 30× room and is 100× tighter than the 1e-8 that callers require.
TOL_VS_ODE = 1e-10
# Closed forms evaluated with scipy's Rotation (spherical, symmetric and steady bodies): a turn by Θ rad is
# only known to ~Θ ε, so the tolerance is per radian turned (measured ≤ 5ε per radian).
TOL_PER_RADIAN = 1e-14
# Orthonormality and det of R, conservation of L and E, the flow property: pure round-off, also at 1e4 s.
TOL_ROUNDOFF = 1e-12
# Fourth-order central differences with step H_FD: truncation H⁴|ω⁽⁵⁾|/30 ≈ 1e-11 for |ω| ~ 3 rad/s,
# plus round-off ε|ω|/H ≈ 1e-13 (measured ≤ 3.5e-11).
H_FD = 1e-3
TOL_FD = 1e-9
# Jacobi functions against 260-digit mpmath, at arguments up to |u| ≈ 50 K: the argument itself is only
# known to ε|u| ≈ 1e-14 after reduction by the period.
TOL_JACOBI = 1e-13
# The 30-digit referee near the separatrix: the solution moves by ≤ 3e3 rad/s per unit relative change of
# the data (I or ω0; measured for the tennis racket over 20 s), so the 1.1e-16 rounding of the data alone
# allows 3.3e-13; 1e-11 leaves a factor 30.
TOL_VS_MPMATH = 1e-11


# --- the independent referee (tests/independent.py) -----------------------------------------------------


def rotation_angle(R, R_ref):
    """Angle of R R_refᵀ, rad (accurate near 0, unlike arccos of the trace). (T,)"""
    return Rotation.from_matrix(R @ np.swapaxes(R_ref, -1, -2)).magnitude()


def box_inertia(mass, size):
    """Principal moments of a solid box with full edge lengths size (3,), kg m²."""
    a, b, c = size
    return mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def body_setup(I, w_principal, seed):
    """A body with principal moments I, turned by a random Q inside its body frame (so J0 = Q diag(I) Qᵀ is
    full), a random tilted R0, and the spin ω_body = Q ω_principal. Returns J0, R0, L, ω_body, Q."""
    Q = Rotation.random(random_state=seed).as_matrix()
    J0 = Q @ np.diag(I) @ Q.T
    R0 = Rotation.random(random_state=seed + 1000).as_matrix()
    w_body = Q @ np.asarray(w_principal, dtype=float)
    return J0, R0, R0 @ J0 @ w_body, w_body, Q


def world_omega(R, J0, L):
    """ω = R J0⁻¹ Rᵀ L, world frame. (T, 3)"""
    return np.einsum("tij,jk,tlk,l->ti", R, np.linalg.inv(J0), R, L)


# --- against the independent ODE solve ----------------------------------------------------------------

GENERAL_BODIES = {
    # name: (principal moments, principal-frame ω0)
    "turns about axis 3 (M² > 2E·I2)": ([1.0, 2.0, 3.5], [0.3, 0.5, 2.0]),
    "turns about axis 1 (M² < 2E·I2)": ([1.0, 2.0, 3.5], [2.0, 0.5, 0.3]),
    "wide polhode about axis 3": ([1.0, 2.0, 3.5], [1.0, 1.0, 1.0]),
    "near the intermediate axis (1 − m ≈ 5e-3)": ([0.7, 1.3, 2.2], [0.05, 2.0, 0.07]),
    "nearly oblate, spin near its equator": ([1.0, 1.001, 2.0], [1.5, 0.4, 0.1]),
    "nearly prolate, spin near its equator": ([1.0, 1.999, 2.0], [0.1, 0.4, 1.5]),
}


@pytest.mark.parametrize("name", GENERAL_BODIES)
def test_orientation_matches_independent_ode_solve(name):
    """A full non-diagonal J0, tilted R0 and an off-axis spin, over 10 s: the exact R(t) and ω(t) agree with
    the DOP853 solve of Euler's equations and the quaternion ODE at every sample."""
    I, w_principal = GENERAL_BODIES[name]
    J0, R0, L, w_body, Q = body_setup(I, w_principal, seed=7)
    t = np.linspace(0.0, 10.0, 201)
    w_ref, R_ref, _ = reference_solve(J0, R0, w_body, t)

    R = torque_free_rotation(J0, R0, L, t)
    assert rotation_angle(R, R_ref).max() <= TOL_VS_ODE
    assert np.abs(world_omega(R, J0, L) - np.einsum("tij,tj->ti", R_ref, w_ref)).max() <= TOL_VS_ODE
    w_exact = body_angular_velocity(I, w_principal, t) @ Q.T  # principal → body frame
    assert np.abs(w_exact - w_ref).max() <= TOL_VS_ODE


def test_negative_times_match_the_ode_run_backwards():
    """t < 0 is the same closed form; the referee integrates backwards from the same state."""
    J0, R0, L, w_body, _ = body_setup(*GENERAL_BODIES["turns about axis 1 (M² < 2E·I2)"], seed=3)
    t = -np.linspace(0.0, 10.0, 101)
    _, R_ref, _ = reference_solve(J0, R0, w_body, t)
    assert rotation_angle(torque_free_rotation(J0, R0, L, t), R_ref).max() <= TOL_VS_ODE


# --- closed forms of the degenerate branches ----------------------------------------------------------


@pytest.mark.parametrize("shape", ["oblate", "prolate"])
@pytest.mark.parametrize("axis", ["diagonal J0", "tilted symmetry axis"])
def test_symmetric_body_precesses_regularly(shape, axis):
    """Two equal moments I1 about every axis ⊥ n and I3 about n: J0 = I1·1 + (I3 − I1) n nᵀ. The body turns
    uniformly about L at M/I1 while spinning about its own axis n at β = −(I3 − I1)(n·ω)/I1:

        R(t) = exp(t (M/I1) [L̂]×) R0 exp(t β [n]×),   ω_body(t) = exp(−t β [n]×) ω0

    (m = 0 exactly for a diagonal J0; a tilted n makes eigh's moments differ by ~1e-16 instead)."""
    I1, I3 = (1.0, 1.8) if shape == "oblate" else (1.0, 0.3)
    n = np.array([0.0, 0.0, 1.0]) if axis == "diagonal J0" else np.array([0.48, -0.6, 0.64])
    J0 = I1 * np.eye(3) + (I3 - I1) * np.outer(n, n)
    R0 = Rotation.from_rotvec([0.4, -1.1, 0.3]).as_matrix()
    w0 = np.array([0.7, -0.4, 1.9])
    L = R0 @ J0 @ w0
    M = np.linalg.norm(L)
    beta = -(I3 - I1) * (n @ w0) / I1
    t = np.linspace(-50.0, 50.0, 401)

    about_L = Rotation.from_rotvec(np.outer(t * M / I1, L / M)).as_matrix()
    about_n = Rotation.from_rotvec(np.outer(t * beta, n)).as_matrix()
    R_closed = about_L @ R0 @ about_n
    turned = np.abs(t).max() * (M / I1 + abs(beta))
    assert rotation_angle(torque_free_rotation(J0, R0, L, t), R_closed).max() <= TOL_PER_RADIAN * turned
    if axis == "diagonal J0":
        w_closed = Rotation.from_rotvec(np.outer(-t * beta, n)).apply(w0)
        w = body_angular_velocity(np.diag(J0), w0, t)
        assert np.abs(w - w_closed).max() <= TOL_PER_RADIAN * turned * np.linalg.norm(w0)


def test_spherical_body_turns_uniformly_about_L():
    """J0 = I·1: ω = L/I is constant in the world and R(t) = exp(t [ω]×) R0."""
    J0 = 0.25 * np.eye(3)
    R0 = Rotation.from_rotvec([0.2, 0.9, -0.5]).as_matrix()
    L = np.array([0.3, -0.2, 0.9])
    t = np.linspace(-100.0, 100.0, 101)
    R_closed = Rotation.from_rotvec(np.outer(t, L / 0.25)).as_matrix() @ R0
    turned = 100.0 * np.linalg.norm(L) / 0.25
    assert rotation_angle(torque_free_rotation(J0, R0, L, t), R_closed).max() <= TOL_PER_RADIAN * turned
    assert np.array_equal(body_angular_velocity([0.25] * 3, [1.0, 2.0, 3.0], t), np.tile([1.0, 2.0, 3.0], (101, 1)))


@pytest.mark.parametrize("k", [0, 1, 2], ids=["largest moment", "intermediate (unstable)", "smallest moment"])
def test_steady_spin_about_each_principal_axis(k):
    """Spin exactly about a principal axis, the unstable intermediate one included, is a uniform turn:
    R(t) = R0 exp(t [ω_body]×), and ω stays ω0. "Exactly" is meant in floating point: R0 = P Rz(0.7) with
    an exact permutation P and the turn about e_k keeps R0ᵀ L exactly along e_k (a generic R0 leaves
    ~1e-17 off the axis, which the intermediate axis rightly amplifies by e^{λt})."""
    I = box_inertia(1.0, [0.1, 0.4, 0.8])  # I_x > I_y > I_z
    J0 = np.diag(I)
    R0 = np.eye(3)[[2, 0, 1]] @ Rotation.from_rotvec(0.7 * np.eye(3)[k]).as_matrix()
    w_body = 4.0 * np.eye(3)[k]
    t = np.linspace(-30.0, 30.0, 121)
    R_closed = R0 @ Rotation.from_rotvec(np.outer(t, w_body)).as_matrix()
    turned = 30.0 * 4.0
    assert rotation_angle(torque_free_rotation(J0, R0, R0 @ J0 @ w_body, t), R_closed).max() <= TOL_PER_RADIAN * turned
    assert np.array_equal(body_angular_velocity(I, w_body, t), np.tile(w_body, (len(t), 1)))


@pytest.mark.parametrize("k", [0, 2], ids=["smallest moment", "largest moment"])
def test_spin_near_a_stable_axis_of_a_full_inertia_stays_uniform(k):
    """With a non-diagonal J0 the principal axis is known only to round-off, so the spin is off-axis by
    ~1e-16 and takes the elliptic branch with a tiny polhode around e_k, where the Euler angles with e_k as
    pole would be singular (θ ≈ 0). It must still give the uniform turn, to round-off, over 1e3 s."""
    I = [1.0, 2.0, 3.5]
    J0, R0, L, w_body, Q = body_setup(I, 2.0 * np.eye(3)[k], seed=11)
    t = np.linspace(-1e3, 1e3, 201)
    R_closed = R0 @ Rotation.from_rotvec(np.outer(t, w_body)).as_matrix()
    turned = 1e3 * 2.0
    assert rotation_angle(torque_free_rotation(J0, R0, L, t), R_closed).max() <= TOL_PER_RADIAN * turned


def test_zero_angular_momentum_keeps_the_initial_orientation():
    J0, R0, _, _, _ = body_setup([1.0, 2.0, 3.5], [0.0, 0.0, 0.0], seed=5)
    t = np.array([-3.0, 0.0, 1.0, 1e4])
    R = torque_free_rotation(J0, R0, np.zeros(3), t)
    assert np.array_equal(R, np.broadcast_to(R0, (4, 3, 3)))
    assert np.array_equal(body_angular_velocity([1.0, 2.0, 3.5], np.zeros(3), t), np.zeros((4, 3)))


# --- near and on the separatrix -----------------------------------------------------------------------


def perturbation_gain(I, w0, t, delta=1e-10):
    """κ(t) = max over unit perturbations δ of |ω(t; ω0 + δ|ω0|) − ω(t; ω0)| / (δ|ω0|): how much an error in
    ω, made at any time, grows by t. Estimated from the exact solution along the coordinate axes. (T,)"""
    w = body_angular_velocity(I, w0, t)
    scale = delta * np.linalg.norm(w0)
    gains = [np.abs(body_angular_velocity(I, w0 + scale * e, t) - w).max(axis=1) / scale for e in np.eye(3)]
    return np.maximum.accumulate(np.max(gains, axis=0))


def test_tennis_racket_matches_ode_within_its_conditioning():
    """The tennis racket (box 0.1 × 0.4 × 0.8 m, 1 kg, ω = (0.01, 5, 0.01) rad/s about the intermediate axis,
    1 − m ≈ 2e-6) flips every ~4.4 s. Each DOP853 step errs by up to rtol·|ω| + atol, and later flips amplify
    an error by up to κ (``perturbation_gain``), so the referee is only good to n_steps · κ · (rtol|ω| + atol),
    5e-6 rad/s by 20 s. That bound is pessimistic (DOP853 is 6e-9 rad/s off, and no tighter tolerance
    helps: it sits on a round-off floor), but it is what the conditioning justifies; the sharp check is
    the 30-digit one below. The exact ω must lie within the bound, R within its integral over time."""
    I = box_inertia(1.0, [0.1, 0.4, 0.8])
    J0 = np.diag(I)
    w0 = np.array([0.01, 5.0, 0.01])
    R0 = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    t = np.linspace(0.0, 20.0, 401)
    w_ref, R_ref, n_steps = reference_solve(J0, R0, w0, t)

    bound = n_steps * perturbation_gain(I, w0, t) * (ODE_RTOL * np.linalg.norm(w0) + ODE_ATOL)
    assert np.all(np.abs(body_angular_velocity(I, w0, t) - w_ref).max(axis=1) <= bound)
    angle_bound = np.concatenate([[0.0], np.cumsum(0.5 * (bound[1:] + bound[:-1]) * np.diff(t))]) + TOL_VS_ODE
    assert np.all(rotation_angle(torque_free_rotation(J0, R0, R0 @ J0 @ w0, t), R_ref) <= angle_bound)


SEPARATRIX_I = np.array([1.0, 5.0, 9.0])
# ω = (3, 1, 1): M² − 2E·I2 = I3(I3 − I2)·1 − I1(I2 − I1)·9 = 36 − 36 = 0 exactly in floating point.
SEPARATRIX_W = np.array([3.0, 1.0, 1.0])


@pytest.mark.parametrize("offset", [-1e-9, 0.0, 1e-9], ids=["about axis 1", "on the separatrix", "about axis 3"])
def test_both_sides_of_the_separatrix_meet_the_ode(offset):
    """Just below (m = 1 − 1e-9, turning about axis 1), exactly on (m = 1: sn = tanh, cn = dn = sech) and
    just above (about axis 3) the separatrix, forwards and backwards for 4 s (the approach to the saddle
    amplifies errors by e^{λ|t|}, λ ≈ 2.9 /s, so the ODE is useless much longer): within the ODE's bound."""
    w0 = SEPARATRIX_W + np.array([0.0, 0.0, offset])
    J0 = np.diag(SEPARATRIX_I)
    R0 = np.eye(3)[[1, 2, 0]]  # exact, so that R0ᵀ L keeps the offset exactly (0 on the separatrix)
    for t in [np.linspace(0.0, 4.0, 81), -np.linspace(0.0, 4.0, 81)]:
        w_ref, R_ref, n_steps = reference_solve(J0, R0, w0, t)
        bound = n_steps * perturbation_gain(SEPARATRIX_I, w0, t) * (ODE_RTOL * np.linalg.norm(w0) + ODE_ATOL)
        assert np.all(np.abs(body_angular_velocity(SEPARATRIX_I, w0, t) - w_ref).max(axis=1) <= bound + TOL_VS_ODE)
        angle_bound = np.concatenate([[0.0], np.cumsum(0.5 * (bound[1:] + bound[:-1]) * np.abs(np.diff(t)))])
        R = torque_free_rotation(J0, R0, R0 @ J0 @ w0, t)
        assert np.all(rotation_angle(R, R_ref) <= angle_bound + TOL_VS_ODE)


def test_separatrix_tends_to_steady_spin_about_the_intermediate_axis():
    """On the separatrix ω creeps towards the intermediate axis, ω → (0, ±B, 0) with
    B² = (2E I3 − M²)/(I2(I3 − I2)) (opposite signs for t → ±∞), and the orientation tends to the
    uniform turn about it: R(t + s) = R(t) exp(s ω_b [e2]×) for large t."""
    I, w0 = SEPARATRIX_I, SEPARATRIX_W
    E2, M2 = np.sum(I * w0**2), np.sum((I * w0) ** 2)
    B = np.sqrt((E2 * I[2] - M2) / (I[1] * (I[2] - I[1])))
    w = body_angular_velocity(I, w0, np.array([-200.0, 200.0, 1e4]))
    assert np.abs(np.abs(w) - [0.0, B, 0.0]).max() <= TOL_ROUNDOFF
    assert np.sign(w[0, 1]) == -np.sign(w[1, 1])

    # R0 an exact permutation, so that R0ᵀ L is exactly on the separatrix too (a generic R0 would move
    # it off by ~1e-16, and the body would flip again after ~13 s).
    J0, R0 = np.diag(I), np.eye(3)[[2, 0, 1]]
    s = np.linspace(0.0, 5.0, 11)
    R = torque_free_rotation(J0, R0, R0 @ J0 @ w0, 200.0 + s)
    R_steady = R[0] @ Rotation.from_rotvec(np.outer(s * w[1, 1], [0.0, 1.0, 0.0])).as_matrix()
    assert rotation_angle(R, R_steady).max() <= TOL_PER_RADIAN * (200.0 + 5.0) * B


def elliptic_referee(I, w0, t, dps=30):
    """Landau–Lifshitz §37 evaluated by mpmath at 30 digits, for sorted I1 < I2 < I3 and M² > 2E·I2:
    ω = (A cn, B sn, C dn)(λt + τ0 | m), τ0 = F(φ0 | m) by ``mpmath.ellipf`` (after a turn by π about axis 1
    if ω3 < 0). At 30 digits none of the cancellations near the separatrix matter. (T, 3)"""
    with mpmath.workdps(dps):
        I1, I2, I3 = (mpmath.mpf(x) for x in I)
        w1, w2, w3 = (mpmath.mpf(x) for x in w0)
        flip = -1 if w3 < 0 else 1
        w2, w3 = flip * w2, flip * w3
        E2 = I1 * w1**2 + I2 * w2**2 + I3 * w3**2
        M2 = (I1 * w1) ** 2 + (I2 * w2) ** 2 + (I3 * w3) ** 2
        assert M2 > E2 * I2
        A = mpmath.sqrt((E2 * I3 - M2) / (I1 * (I3 - I1)))
        B = mpmath.sqrt((E2 * I3 - M2) / (I2 * (I3 - I2)))
        C = mpmath.sqrt((M2 - E2 * I1) / (I3 * (I3 - I1)))
        lam = mpmath.sqrt((I3 - I2) * (M2 - E2 * I1) / (I1 * I2 * I3))
        m = (I2 - I1) * (E2 * I3 - M2) / ((I3 - I2) * (M2 - E2 * I1))
        tau0 = mpmath.ellipf(mpmath.atan2(w2 / B, w1 / A), m)
        tau = [lam * mpmath.mpf(s) + tau0 for s in t]
        return np.array(
            [[float(A * mpmath.ellipfun("cn", x, m=m)), float(flip * B * mpmath.ellipfun("sn", x, m=m)),
              float(flip * C * mpmath.ellipfun("dn", x, m=m))] for x in tau]
        )


def test_tennis_racket_matches_high_precision_closed_form():
    """The tennis racket's ω over 20 s (4 flips) against the same closed form at 30 digits: double precision
    must not add error beyond the conditioning (TOL_VS_MPMATH; measured 5e-14). Computing m1 as 1 − m would
    cost 1.3e-9 here. Principal order (z, y, x), made proper by ω_x → −ω_x."""
    I = box_inertia(1.0, [0.1, 0.4, 0.8])[[2, 1, 0]]
    w0 = np.array([0.01, 5.0, -0.01])
    t = np.linspace(0.0, 20.0, 81)
    assert np.abs(body_angular_velocity(I, w0, t) - elliptic_referee(I, w0, t)).max() <= TOL_VS_MPMATH


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_tennis_racket_matches_mpmath_referee():
    """The tennis racket over 20 s against Euler's equations and the quaternion ODE solved by mpmath's Taylor
    method at 20 digits (≈ 15 s): agreement to TOL_VS_MPMATH, the conditioning of the problem. Measured:
    ω 8e-15 rad/s, R 1.2e-13 rad, where DOP853 at 1e-13 is 6e-9 rad/s and 1e-9 rad off."""
    I = box_inertia(1.0, [0.1, 0.4, 0.8])
    w0 = np.array([0.01, 5.0, 0.01])
    R0 = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    t = np.linspace(0.0, 20.0, 11)
    with mpmath.workdps(20):
        Im = [mpmath.mpf(x) for x in I]

        def rhs(_, y):
            w1, w2, w3, qw, qx, qy, qz = y
            return [
                (Im[1] - Im[2]) * w2 * w3 / Im[0], (Im[2] - Im[0]) * w3 * w1 / Im[1], (Im[0] - Im[1]) * w1 * w2 / Im[2],
                (-qx * w1 - qy * w2 - qz * w3) / 2, (qw * w1 + qy * w3 - qz * w2) / 2,
                (qw * w2 + qz * w1 - qx * w3) / 2, (qw * w3 + qx * w2 - qy * w1) / 2,
            ]

        solution = mpmath.odefun(rhs, 0, [mpmath.mpf(x) for x in np.concatenate([w0, matrix_quaternion(R0)])])
        y = np.array([[float(v) for v in solution(mpmath.mpf(s))] for s in t])
    J0 = np.diag(I)
    R_ref = np.array([quaternion_matrix(q) for q in y[:, 3:]])
    assert np.abs(body_angular_velocity(I, w0, t) - y[:, :3]).max() <= TOL_VS_MPMATH
    assert rotation_angle(torque_free_rotation(J0, R0, R0 @ J0 @ w0, t), R_ref).max() <= TOL_VS_MPMATH


def test_jacobi_functions_are_accurate_up_to_the_separatrix():
    """sn, cn, dn against 260-digit mpmath for 1 − m from 0.9 down to 1e-200 (scipy alone breaks down below
    1e-10, where its expansion is not periodic), at arguments from 0.3 to ±50 quarter periods."""
    with mpmath.workdps(260):
        for m1 in [0.9, 0.1, 1e-2, 1e-6, 1e-11, 1e-30, 1e-200]:
            m = 1 - mpmath.mpf(m1)
            K = float(mpmath.ellipk(m))
            u = np.array([0.3, 0.99 * K, 3.3 * K, -50.5 * K])
            for name, value in zip(["sn", "cn", "dn"], _jacobi(u, m1)):
                exact = np.array([float(mpmath.ellipfun(name, mpmath.mpf(x), m=m)) for x in u])
                assert np.abs(value - exact).max() <= TOL_JACOBI, (m1, name)


# --- properties ---------------------------------------------------------------------------------------

LONG_TIMES = np.random.default_rng(0).uniform(-1e4, 1e4, 2000)


@pytest.mark.parametrize("name", list(GENERAL_BODIES)[:2])
def test_rotation_stays_orthonormal_at_long_times(name):
    J0, R0, L, _, _ = body_setup(*GENERAL_BODIES[name], seed=1)
    R = torque_free_rotation(J0, R0, L, LONG_TIMES)
    assert np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max() <= TOL_ROUNDOFF
    assert np.abs(np.linalg.det(R) - 1.0).max() <= TOL_ROUNDOFF


@pytest.mark.parametrize("L", [[0.3, 0.5, 7.0], [6.0, 0.5, 0.3]], ids=["about the largest axis", "about the smallest"])
def test_angular_momentum_and_energy_are_conserved(L):
    """R(t) J0 ω_body(t) = L, with ω_body from ``body_angular_velocity`` (so orientation and spin agree), and
    2E = ω·J0 ω is constant, at times up to 1e4 s. J0 is diagonal (moments unsorted) so that both functions
    see the very same principal data, ω0 = R0ᵀ L / I; otherwise its ~1e-16 rounding would shift the two
    phases apart by ~ε λ t."""
    I = np.array([2.0, 3.5, 1.0])
    J0, R0, L = np.diag(I), Rotation.from_rotvec([0.9, -0.4, 0.2]).as_matrix(), np.array(L)
    R = torque_free_rotation(J0, R0, L, LONG_TIMES)
    w = body_angular_velocity(I, (R0.T @ L) / I, LONG_TIMES)
    assert np.abs(np.einsum("tij,j,tj->ti", R, I, w) - L).max() <= TOL_ROUNDOFF * np.linalg.norm(L)
    E2 = np.einsum("ti,i,ti->t", w, I, w)
    assert np.abs(E2 / E2[0] - 1.0).max() <= TOL_ROUNDOFF


@pytest.mark.parametrize("name", GENERAL_BODIES)
def test_omega_satisfies_euler_equations_and_R_the_kinematics(name):
    """Fourth-order central differences: I ω̇ = (I ω) × ω for the principal-frame ω, and Ṙ Rᵀ = [ω_world]×
    with ω_world = R J0⁻¹ Rᵀ L, at random times in [−100, 100] s."""
    I, w_principal = GENERAL_BODIES[name]
    I = np.asarray(I)
    t = np.random.default_rng(2).uniform(-100.0, 100.0, 50)
    steps = np.array([-2, -1, 1, 2]) * H_FD
    coefficients = np.array([1, -8, 8, -1]) / (12 * H_FD)

    w = body_angular_velocity(I, w_principal, (t[:, None] + steps).ravel()).reshape(len(t), 4, 3)
    w_dot = np.einsum("s,tsi->ti", coefficients, w)
    w_mid = body_angular_velocity(I, w_principal, t)
    assert np.abs(I * w_dot - np.cross(I * w_mid, w_mid)).max() <= TOL_FD

    J0, R0, L, _, _ = body_setup(I, w_principal, seed=4)
    R = torque_free_rotation(J0, R0, L, (t[:, None] + steps).ravel()).reshape(len(t), 4, 3, 3)
    R_dot = np.einsum("s,tsij->tij", coefficients, R)
    R_mid = torque_free_rotation(J0, R0, L, t)
    W = R_dot @ np.swapaxes(R_mid, 1, 2)
    w_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    assert np.abs(w_fd - world_omega(R_mid, J0, L)).max() <= TOL_FD


@pytest.mark.parametrize("name", GENERAL_BODIES)
def test_restarting_from_a_later_state_gives_the_same_motion(name):
    """The flow property R(t1 + t2) = flow_t2(R(t1)): a restart at t1 recomputes every elliptic constant
    and the phase from the new orientation (L and J0 are unchanged), forwards and backwards."""
    J0, R0, L, _, _ = body_setup(*GENERAL_BODIES[name], seed=9)
    t1, t2 = 7.3, np.linspace(-15.0, 15.0, 61)
    R1 = torque_free_rotation(J0, R0, L, [t1])[0]
    restarted = torque_free_rotation(J0, R1, L, t2)
    assert rotation_angle(restarted, torque_free_rotation(J0, R0, L, t1 + t2)).max() <= TOL_ROUNDOFF


def test_time_order_does_not_matter_and_t0_gives_R0():
    J0, R0, L, _, _ = body_setup(*GENERAL_BODIES["wide polhode about axis 3"], seed=2)
    t = np.array([5.0, -2.0, 0.0, 13.0, 1.0])
    order = np.argsort(t)
    R = torque_free_rotation(J0, R0, L, t)
    assert np.abs(torque_free_rotation(J0, R0, L, t[order]) - R[order]).max() <= TOL_ROUNDOFF
    assert np.abs(R[2] - R0).max() <= TOL_ROUNDOFF


@pytest.mark.parametrize("perm", [(0, 1, 2), (1, 2, 0), (2, 0, 1), (0, 2, 1), (1, 0, 2), (2, 1, 0)])
def test_principal_moments_may_come_in_any_order(perm):
    """Relabelling the principal axes relabels the solution, ω(t; I[π], ω0[π]) = ω(±t; I, ω0)[π]: with the
    same t for a cyclic π, with −t for an odd π, which mirrors the frame and so flips the sign of the
    cross product in Euler's equations."""
    I, w0 = np.array([1.0, 2.0, 3.5]), np.array([0.3, -0.5, 2.0])
    t = np.linspace(-20.0, 20.0, 81)
    perm = list(perm)
    sign = np.linalg.det(np.eye(3)[perm])
    relabelled = body_angular_velocity(I[perm], w0[perm], t)
    assert np.abs(relabelled - body_angular_velocity(I, w0, sign * t)[:, perm]).max() <= TOL_ROUNDOFF
