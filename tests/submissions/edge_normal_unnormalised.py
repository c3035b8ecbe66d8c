import numpy as np


def edge_edge_normal(ea, eb, toward):
    n = np.cross(ea, eb)  # as on the slide
    if np.dot(n, toward) < 0:
        n = -n
    return n
