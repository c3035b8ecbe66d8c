import numpy as np


def derivative(model, state, force, torque):
    xdot = state.p * model.inv_m[:, None]
    omega = state.L / np.diagonal(model.J0, axis1=1, axis2=2)  # w = L / I
    Rdot = np.empty_like(state.R)
    for i, w in enumerate(omega):
        W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        Rdot[i] = W @ state.R[i]
    return xdot, Rdot, force, torque
