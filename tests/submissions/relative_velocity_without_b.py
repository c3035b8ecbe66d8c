import numpy as np


def relative_velocity(n, va, wa_omega, ra, vb, wb_omega, rb):
    xa_dot = va + np.cross(wa_omega, ra)
    return float(np.dot(n, xa_dot))
