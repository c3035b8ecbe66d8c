"""Hypothesis strategies for the inputs of a lecture step: vectors, rotations, inertias of real bodies.

Shared by the exercises (which hand them to a student's function) and the test suite (tests/strategies.py
re-exports them). Each has a simple anchor (the identity rotation, the unit cube, the z axis) so that
shrinking finds the obvious case first, and a failing input is one a student can read.
"""

import numpy as np
from hypothesis import strategies as st

finite = dict(allow_nan=False, allow_infinity=False)


def vectors(scale=10.0):
    """3-vectors with components in [−scale, scale]."""
    return st.lists(st.floats(-scale, scale, **finite), min_size=3, max_size=3).map(np.array)


@st.composite
def unit_quaternions(draw):
    """Unit quaternions (w, x, y, z); the identity is an anchor."""
    q = draw(st.one_of(st.just(np.array([1.0, 0.0, 0.0, 0.0])), vectors(1.0).flatmap(
        lambda v: st.floats(-1, 1, **finite).map(lambda w: np.concatenate([[w], v])))))
    n = np.linalg.norm(q)
    if n < 1e-3:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return q / n


@st.composite
def rotations(draw):
    """Rotation matrices from unit quaternions."""
    from reference.algebra import quat_wxyz_to_matrix

    return quat_wxyz_to_matrix(draw(unit_quaternions()))


@st.composite
def spd_inertias(draw):
    """Physically possible body inertias: principal moments obeying the triangle inequality, in a random
    principal frame. Anchors: the unit cube (I = 1/6 · identity) and the tennis racket box."""
    anchor = draw(st.sampled_from(["cube", "racket", "random"]))
    if anchor == "cube":
        return np.eye(3) / 6.0
    if anchor == "racket":
        a, b, c = 0.1, 0.4, 0.8
        return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) / 12.0
    # Moments from a box of random edges: always a valid rigid body, triangle inequality included.
    edges = draw(st.lists(st.floats(0.05, 2.0, **finite), min_size=3, max_size=3))
    mass = draw(st.floats(0.1, 10.0, **finite))
    a, b, c = edges
    I = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    V = draw(rotations())
    J = V @ np.diag(I) @ V.T
    return 0.5 * (J + J.T)


@st.composite
def unit_vectors(draw):
    """Unit 3-vectors; the z axis is an anchor."""
    v = draw(st.one_of(st.just(np.array([0.0, 0.0, 1.0])), vectors(1.0)))
    n = np.linalg.norm(v)
    return np.array([0.0, 0.0, 1.0]) if n < 1e-3 else v / n
