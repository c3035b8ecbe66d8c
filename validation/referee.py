"""An independent solve of a torque-free rotation, for measuring ``exact`` itself (``rigid bench``'s race).

It shares no code with ``reference/``: Euler's equations in the body frame, J0 ω̇ = (J0 ω) × ω (the full
J0), and the quaternion kinematics q̇ = ½ q ⊗ (0, ω), by scipy's DOP853 at rtol = atol = 1e-13 (where DOP853
stops improving in double precision). Unlike the reference's ``adaptive``, which integrates R as nine numbers
and world L (its rates couple every error of R back into ω), the body rates here depend on ω alone, so it
stays accurate near the separatrix (tennis racket, 20 s: ~1e-9 rad, against 1e-13 of a 20-digit mpmath solve;
see tests/test_free_rotation.py).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

__all__ = ["torque_free_referee", "referee_error", "REFEREE_RTOL"]

REFEREE_RTOL = 1e-13


def torque_free_referee(J0, R0, L, t):
    """R (T, 3, 3) body → world at times t (sorted, from 0) of a body with inertia J0 starting at R0 with the
    world angular momentum L."""
    J0 = np.asarray(J0, dtype=float)
    J0_inv = np.linalg.inv(J0)
    w0 = J0_inv @ (np.asarray(R0).T @ np.asarray(L, dtype=float))  # body-frame ω
    x, y, z, w = Rotation.from_matrix(R0).as_quat()

    def rhs(_, s):
        omega, (qw, qx, qy, qz) = s[:3], s[3:]
        a, b, c = omega
        return np.concatenate([J0_inv @ np.cross(J0 @ omega, omega),
                               0.5 * np.array([-qx * a - qy * b - qz * c, qw * a + qy * c - qz * b,
                                               qw * b + qz * a - qx * c, qw * c + qx * b - qy * a])])

    t = np.asarray(t, dtype=float)
    sol = solve_ivp(rhs, (t[0], t[-1]), np.concatenate([w0, [w, x, y, z]]), method="DOP853", t_eval=t,
                    rtol=REFEREE_RTOL, atol=REFEREE_RTOL)
    if not sol.success:
        raise RuntimeError(f"referee: solve_ivp failed: {sol.message}")
    q = sol.y[3:].T
    return Rotation.from_quat(np.column_stack([q[:, 1:], q[:, :1]])).as_matrix()


def referee_error(scene, traj, ids):
    """``traj``'s largest orientation error (rad) against the referee, over the bodies ``ids`` of ``scene`` (torque-free
    from its initial state): what the race and the work-precision sweep measure the exact flow by."""
    from reference.algebra import rotation_angle_between

    model, s0 = scene.model(), scene.initial_state()
    return max(float(np.max(rotation_angle_between(
        traj.R[:, i], torque_free_referee(model.J0[i], s0.R[i], s0.L[i], traj.t - traj.t[0])))) for i in ids)
