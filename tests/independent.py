"""An independent high-accuracy solution of free flight, written from the textbook equations only.

It shares no code with ``reference/``: Newton's law for the centre of mass, Euler's equations in the body
frame, I ω̇ = (I ω) × ω, and the quaternion kinematics q̇ = ½ q ⊗ (0, ω_body), all integrated together
by DOP853 at rtol = atol = 1e-13 (the level where DOP853 stops improving in double precision).
"""

import numpy as np
from scipy.integrate import solve_ivp

RTOL = ATOL = 1e-13


def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def quat_to_matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def free_flight(J0, q0, w_world0, x0, v0, g, t):
    """Independent solve. J0 body inertia (3,3); q0 (w,x,y,z) body→world; ω₀ world; x0, v0, g (3,); t (T,).

    Returns (x (T,3), R (T,3,3), omega_world (T,3)).
    """
    J0 = np.asarray(J0, float)
    J0inv = np.linalg.inv(J0)
    R0 = quat_to_matrix(np.asarray(q0, float))
    wb0 = R0.T @ np.asarray(w_world0, float)

    def rhs(_t, y):
        x, v, q, wb = y[0:3], y[3:6], y[6:10], y[10:13]
        dq = 0.5 * _quat_mul(q, np.concatenate([[0.0], wb]))
        dwb = J0inv @ np.cross(J0 @ wb, wb)
        return np.concatenate([v, g, dq, dwb])

    y0 = np.concatenate([x0, v0, np.asarray(q0, float) / np.linalg.norm(q0), wb0])
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, method="DOP853", t_eval=t, rtol=RTOL, atol=ATOL)
    assert sol.success
    R = np.stack([quat_to_matrix(sol.y[6:10, j]) for j in range(len(t))])
    w = np.einsum("tij,jt->ti", R, sol.y[10:13])
    return sol.y[0:3].T, R, w
