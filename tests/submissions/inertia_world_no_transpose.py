import numpy as np


def inertia_world(R, J0):
    return np.asarray(R) @ np.asarray(J0)
