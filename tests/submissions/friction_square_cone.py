import numpy as np


def friction_impulse(n, v, w_t, dp, mu):
    slip = v - np.dot(v, n) * n
    stop = -slip / w_t
    return np.clip(stop, -mu * dp, mu * dp)  # each component bounded: a box, not Coulomb's round cone
