import numpy as np


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def euler_step(model, state, force, torque, h):
    x = state.x + h * state.p / model.m[:, None]
    p = state.p + h * force
    L = state.L + h * torque  # updated first ...
    R = np.empty_like(state.R)
    for i in range(len(model.m)):
        J_inv = state.R[i] @ model.J0_inv[i] @ state.R[i].T
        omega = J_inv @ L[i]  # ... and then used for the rotation
        R[i] = state.R[i] + h * _skew(omega) @ state.R[i]
    return x, R, p, L
