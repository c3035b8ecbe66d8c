"""Small linear algebra of rotations, as the lecture uses it.

The skew matrix is written out because it is the point of the slide ("Das Kreuzprodukt kann man
darstellen als a× · b"); quaternion conversions go through scipy's ``Rotation`` in one place, so the
(w, x, y, z) order of scenes and the (x, y, z, w) order of scipy never meet anywhere else.

All functions broadcast over leading axes: a ``(..., 3)`` vector gives a ``(..., 3, 3)`` matrix.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "cross",
    "mat_vec",
    "mat_T_vec",
    "skew",
    "unskew",
    "exp_so3",
    "dexpinv_so3",
    "orthonormalize",
    "orthonormality_error",
    "quat_wxyz_to_matrix",
    "matrix_to_quat_wxyz",
    "rotation_angle_between",
]


def cross(a, b):
    """a × b over the last axis, written out (numpy's ``cross`` costs ~30× more on small arrays). (..., 3)"""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2]
    b1, b2, b3 = b[..., 0], b[..., 1], b[..., 2]
    c = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    c[..., 0] = a2 * b3 - a3 * b2
    c[..., 1] = a3 * b1 - a1 * b3
    c[..., 2] = a1 * b2 - a2 * b1
    return c


def mat_vec(A, v):
    """A v for stacks of 3×3 matrices and vectors. (..., 3)

    The same product as ``(A @ v[..., None])[..., 0]``; numpy's matmul runs a loop of its own per 3×3
    product, einsum one loop over the whole stack (about 1.5× less for a thousand bodies).
    """
    return np.einsum("...ij,...j->...i", A, v)


def mat_T_vec(A, v):
    """Aᵀ v for stacks of 3×3 matrices and vectors (for a rotation R, Rᵀ v is v in the body frame). (..., 3)"""
    return np.einsum("...ji,...j->...i", A, v)


def skew(a):
    """The skew-symmetric matrix [a]× with [a]× b = a × b.

    ::

        [a]× = [[  0, -a3,  a2],
                [ a3,   0, -a1],
                [-a2,  a1,   0]]

    (The extracted slide prints ``a2`` where ``az`` is meant; see ``derivations``.)

    a : (..., 3)  ->  (..., 3, 3)
    """
    a = np.asarray(a, dtype=float)
    A = np.zeros(a.shape + (3,))
    A[..., 0, 1], A[..., 0, 2] = -a[..., 2], a[..., 1]
    A[..., 1, 0], A[..., 1, 2] = a[..., 2], -a[..., 0]
    A[..., 2, 0], A[..., 2, 1] = -a[..., 1], a[..., 0]
    return A


def unskew(A):
    """The vector a of a skew matrix A = [a]× (the antisymmetric part is used). (..., 3, 3) -> (..., 3)"""
    A = np.asarray(A, dtype=float)
    return 0.5 * np.stack(
        [A[..., 2, 1] - A[..., 1, 2], A[..., 0, 2] - A[..., 2, 0], A[..., 1, 0] - A[..., 0, 1]], axis=-1
    )


def exp_so3(theta):
    """The rotation exp([θ]×): a turn by |θ| rad about θ/|θ|, by Rodrigues' formula

    ::

        exp([θ]×) = I + (sin|θ| / |θ|) [θ]× + ((1 − cos|θ|) / |θ|²) [θ]×²,   [θ]×² = θθᵀ − |θ|² I

    The square comes from [a]×[b]× = b aᵀ − (a·b) I with b = a (derivation ``skew_associativity``), not from
    a matrix product. Both coefficients are written with the half angle, sin|θ|/|θ| = 2 k cos(|θ|/2) and
    (1 − cos|θ|)/|θ|² = 2 k², k = sin(|θ|/2)/|θ|, which has no cancellation at small angles (1 − cos does)
    and tends to k = ½ as |θ| → 0 (|θ| = 0 itself is read as 1e-300, where sin(x) = x exactly).

    theta : (..., 3) rotation vector, rad  ->  (..., 3, 3)
    """
    theta = np.asarray(theta, dtype=float)
    a2, sinc, cosc = _rodrigues(theta)
    E = np.einsum("...i,...j->...ij", cosc[..., None] * theta, theta) + skew(sinc[..., None] * theta)  # cθθᵀ + s[θ]×
    diagonal = 1.0 - cosc * a2  # + (1 − c |θ|²) I
    for i in range(3):
        E[..., i, i] += diagonal
    return E


def _rodrigues(theta):
    """|θ|², sin|θ|/|θ| and (1 − cos|θ|)/|θ|², from the half angle (see ``exp_so3``)."""
    a2 = theta[..., 0] ** 2 + theta[..., 1] ** 2 + theta[..., 2] ** 2
    a = np.maximum(np.sqrt(a2), 1e-300)
    k = np.sin(0.5 * a) / a
    return a2, 2.0 * k * np.cos(0.5 * a), 2.0 * k * k


def times_exp_so3(R, theta):
    """R exp([θ]×) without forming exp([θ]×) or a 3×3 matrix product, by Rodrigues' formula:

    ::

        R exp([θ]×) = R + (sin|θ|/|θ|) R[θ]× + ((1 − cos|θ|)/|θ|²) R[θ]×²

    Row i of R[θ]× is rᵢ × θ, since rᵢᵀ[θ]× b = rᵢ·(θ × b) = (rᵢ × θ)·b (the triple product), so row i of
    R[θ]×² is (rᵢ × θ) × θ: two cross products of the rows, which for many bodies costs half of ``exp_so3``
    and a batched matrix product (numpy's ``matmul`` loops per 3×3).

    R : (..., 3, 3), theta : (..., 3) rad  ->  (..., 3, 3)
    """
    R, theta = np.asarray(R, dtype=float), np.asarray(theta, dtype=float)
    _, sinc, cosc = _rodrigues(theta)
    t = theta[..., None, :]  # the same θ for the three rows
    u = cross(R, t)  # rows rᵢ × θ: R[θ]×
    return R + sinc[..., None, None] * u + cosc[..., None, None] * cross(u, t)


def dexpinv_so3(theta, u):
    """The inverse of the derivative of the exponential map on so(3), applied to u.

    ::

        dexp⁻¹_θ(u) = u − ½ θ×u + (1 − (|θ|/2) cot(|θ|/2)) / |θ|² · θ×(θ×u)

    It turns the body of a Lie-group ODE R' = [ω]× R into an ODE on the algebra, θ' = dexp⁻¹_θ(ω), used by
    the Runge–Kutta–Munthe-Kaas method. For small |θ| the coefficient tends to 1/12.

    theta, u : (..., 3)  ->  (..., 3)
    """
    theta = np.asarray(theta, dtype=float)
    u = np.asarray(u, dtype=float)
    a = np.sqrt(np.sum(theta * theta, axis=-1, keepdims=True))
    small = a < 1e-4
    a_safe = np.where(small, 1.0, a)
    half = 0.5 * a_safe
    coef = np.where(small, 1.0 / 12.0 + a**2 / 720.0, (1.0 - half / np.tan(half)) / a_safe**2)
    tu = cross(theta, u)
    return u - 0.5 * tu + coef * cross(theta, tu)


def orthonormalize(R):
    """The rotation nearest to R in the Frobenius norm (polar decomposition, via SVD). (..., 3, 3)"""
    U, _, Vt = np.linalg.svd(R)
    Q = U @ Vt
    # A reflection (det −1) cannot come from a small perturbation of a rotation, but guard anyway.
    d = np.sign(np.linalg.det(Q))[..., None, None]
    return np.where(d < 0, U @ np.diag([1.0, 1.0, -1.0]) @ Vt, Q)


def orthonormality_error(R):
    """‖RᵀR − I‖ (Frobenius norm): how far R has left SO(3). (..., 3, 3) -> (...)"""
    R = np.asarray(R, dtype=float)
    return np.linalg.norm(np.swapaxes(R, -1, -2) @ R - np.eye(3), axis=(-2, -1))


def quat_wxyz_to_matrix(q):
    """Rotation matrix (body → world) of a quaternion in the scene order (w, x, y, z), normalised first.

    Through scipy's ``Rotation`` (not the written-out R(q) = (w² − v·v) I + 2 v vᵀ + 2 w [v]×, which is a few
    times cheaper for one body): near the separatrix ``rk4_body`` converts every step, and with the written-out
    form its round-off floor on the tennis racket rose from 9.0e-9 to 4.1e-8 rad (dt = 1e-3, 20 s), measured.

    (..., 4) -> (..., 3, 3)
    """
    q = np.asarray(q, dtype=float)
    xyzw = np.concatenate([q[..., 1:], q[..., :1]], axis=-1).reshape(-1, 4)
    return Rotation.from_quat(xyzw).as_matrix().reshape(q.shape[:-1] + (3, 3))


def matrix_to_quat_wxyz(R):
    """Unit quaternion (w, x, y, z) with w ≥ 0 of a rotation matrix. (..., 3, 3) -> (..., 4)"""
    R = np.asarray(R, dtype=float)
    xyzw = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat(canonical=True)
    return np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=-1).reshape(R.shape[:-2] + (4,))


def rotation_angle_between(Ra, Rb):
    """The angle (rad) of the rotation Ra Rbᵀ: the orientation error between two rotations. -> (...)

    Computed from the rotation vector, which is accurate for small angles (an arccos of the trace is not).
    Ra, Rb need only be near SO(3); they are projected onto it first.
    """
    D = orthonormalize(np.asarray(Ra) @ np.swapaxes(np.asarray(Rb), -1, -2))
    flat = D.reshape(-1, 3, 3)
    return np.linalg.norm(Rotation.from_matrix(flat).as_rotvec(), axis=-1).reshape(D.shape[:-2])
