"""An independent high-accuracy solution of free flight, written from the textbook equations only.

It shares no code with ``reference/``: Euler's equations in the body frame, J0 ω̇ = (J0 ω) × ω with the full
(non-diagonal) J0, and the quaternion kinematics q̇ = ½ q ⊗ (0, ω_body), integrated together by DOP853 at
rtol = atol = 1e-13 (the level where DOP853 stops improving in double precision); the centre of mass by
its closed form x(t) = x0 + v0 t + ½ g t².
"""

import numpy as np
from scipy.integrate import solve_ivp

ODE_RTOL = ODE_ATOL = 1e-13  # the referee's DOP853 tolerances


def quaternion_matrix(q):
    """Body → world rotation of a unit quaternion q = (w, x, y, z), written out. (4,) -> (3, 3)"""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_quaternion(R):
    """A unit quaternion (w, x, y, z) of the rotation R (Shepperd's method, largest pivot)."""
    tr = np.trace(R)
    k = np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]])
    if k == 0:
        w = 0.5 * np.sqrt(1 + tr)
        return np.array([w, R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / np.array([1, 4 * w, 4 * w, 4 * w])
    i, j, l = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][k - 1]
    v = np.empty(3)
    v[i] = 0.5 * np.sqrt(1 + R[i, i] - R[j, j] - R[l, l])
    v[j] = (R[j, i] + R[i, j]) / (4 * v[i])
    v[l] = (R[l, i] + R[i, l]) / (4 * v[i])
    return np.concatenate([[(R[l, j] - R[j, l]) / (4 * v[i])], v])


def euler_quaternion_rhs(J0, J0_inv):
    """ẏ for y = (ω (3,) body frame, q (4,)): J0 ω̇ = (J0 ω) × ω,  q̇ = ½ q ⊗ (0, ω)."""

    def rhs(_, y):
        w, (qw, qx, qy, qz) = y[:3], y[3:]
        w_dot = J0_inv @ np.cross(J0 @ w, w)
        a, b, c = w
        q_dot = 0.5 * np.array(
            [-qx * a - qy * b - qz * c, qw * a + qy * c - qz * b, qw * b + qz * a - qx * c, qw * c + qx * b - qy * a]
        )
        return np.concatenate([w_dot, q_dot])

    return rhs


def reference_solve(J0, R0, w_body0, t):
    """The referee at times t (all ≥ 0 or all ≤ 0, sorted away from 0): ω_body (T, 3), R (T, 3, 3), and the
    number of DOP853 steps (12 evaluations each)."""
    y0 = np.concatenate([w_body0, matrix_quaternion(R0)])
    sol = solve_ivp(
        euler_quaternion_rhs(J0, np.linalg.inv(J0)), (0.0, t[-1]), y0, method="DOP853",
        rtol=ODE_RTOL, atol=ODE_ATOL, t_eval=t,
    )
    assert sol.success
    return sol.y[:3].T, np.array([quaternion_matrix(q) for q in sol.y[3:].T]), sol.nfev // 12


def free_flight(J0, q0, w_world0, x0, v0, g, t):
    """Independent solve. J0 body inertia (3,3); q0 (w,x,y,z) body→world; ω₀ world; x0, v0, g (3,); t (T,)
    from 0, sorted. Returns (x (T,3), R (T,3,3), omega_world (T,3))."""
    J0 = np.asarray(J0, float)
    R0 = quaternion_matrix(np.asarray(q0, float))
    w_body, R, _ = reference_solve(J0, R0, R0.T @ np.asarray(w_world0, float), np.asarray(t, float))
    tt = np.asarray(t, float)[:, None]
    x = np.asarray(x0, float) + np.asarray(v0, float) * tt + 0.5 * np.asarray(g, float) * tt**2
    return x, R, np.einsum("tij,tj->ti", R, w_body)
