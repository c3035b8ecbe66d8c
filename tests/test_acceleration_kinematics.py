"""The acceleration-level contact geometry against high-precision derivatives: for every kind of held contact, the gap g, its rate
ġ = n·(v₁(y₁) − v₂(y₂)), its second derivative g̈ = n·(a₁(y₁) − a₂(y₂)) + κ, the contact point's velocity ṗ
and the slip's rate d/dt v_rel(p) of ``reference.collision.acceleration.geometry`` are compared with mpmath's
derivatives of the same gap, written from its definition, along a prescribed motion of the two bodies
(a uniformly accelerated translation and a rotation about a fixed axis with a constant angular acceleration:
ω and ω̇ are then known exactly).

Tolerance: TOL = 1e-11 of the quantity's scale (the values are O(1); the floats of the module carry ~1e-15,
the 2×2 solves of the edge–edge case a few times more; the derivatives come from mpmath at 40 digits)."""

import mpmath as mp
import numpy as np
import pytest

from reference.collision.acceleration import Held, geometry

TOL = 1e-11
mp.mp.dps = 40  # the derivatives are taken by mpmath.diff at 40 digits: ~1e-30, far below TOL


def _vec(a):
    return mp.matrix([mp.mpf(float(v)) for v in a])


def _dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def _cross(a, b):
    return mp.matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _norm(a):
    return mp.sqrt(_dot(a, a))


def _rotation(k, angle):
    K = mp.matrix([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return mp.eye(3) + mp.sin(angle) * K + (1 - mp.cos(angle)) * K * K


class Motion:
    """One body: x(t) = x0 + v t + ½ a t², R(t) = Rot(axis, θ0 + w t + ½ α t²) R0."""

    def __init__(self, rng):
        from scipy.spatial.transform import Rotation

        self.x0, self.v, self.a = (rng.normal(size=3) for _ in range(3))
        self.axis = rng.normal(size=3)
        self.axis /= np.linalg.norm(self.axis)
        self.theta0, self.w, self.alpha = rng.normal(size=3)
        q = rng.normal(size=4)
        self.R0 = Rotation.from_quat(q / np.linalg.norm(q)).as_matrix()

    def x(self, t):
        return _vec(self.x0) + _vec(self.v) * t + _vec(self.a) * (t * t / 2)

    def R(self, t):
        return _rotation(_vec(self.axis), self.theta0 + self.w * t + self.alpha * t * t / 2) * mp.matrix(self.R0.tolist())

    def omega(self, t):
        return _vec(self.axis) * (self.w + self.alpha * t)

    def world(self, local, t):
        return self.x(t) + self.R(t) * _vec(local)

    def at0(self):
        """x, R, v, ω, v̇, ω̇ at t = 0 (floats)."""
        R = np.array(self.R(mp.mpf(0)).tolist(), dtype=float)
        return (np.array(self.x0), R, np.array(self.v), self.w * self.axis, np.array(self.a), self.alpha * self.axis)


def _kinds(rng):
    """(Held, g(t), p(t)) for each kind, bodies 0 and 1, written from the gap's definition."""
    m0, m1 = Motion(rng), Motion(rng)
    point, nu, off = rng.normal(size=3), rng.normal(size=3), 0.2
    nu /= np.linalg.norm(nu)
    q = rng.normal(size=3)
    e0, e1, a0, a1 = (rng.normal(size=3) for _ in range(4))

    def face(r):
        def gp(t):
            P, nuw = m0.world(point, t), m1.R(t) * _vec(nu)
            return _dot(nuw, P - m1.x(t)) - off - r, P - r * nuw
        return gp

    def sphere_vertex(t):
        P, Q = m0.world(point, t), m1.world(q, t)
        d = P - Q
        return _norm(d) - 0.25, P - 0.25 * d / _norm(d)

    def edge(t):
        E0, E1 = m1.world(e0, t), m1.world(e1, t)
        return E0, (E1 - E0) / _norm(E1 - E0)

    def sphere_edge(t):
        P = m0.world(point, t)
        E0, e = edge(t)
        u = (P - E0) - _dot(P - E0, e) * e
        return _norm(u) - 0.2, P - 0.2 * u / _norm(u)

    def edge_edge(t):
        A0, A1 = m0.world(a0, t), m0.world(a1, t)
        ea = (A1 - A0) / _norm(A1 - A0)
        E0, e = edge(t)
        c = _cross(ea, e)
        n = c / _norm(c)
        M = mp.matrix([[1, -_dot(e, ea)], [_dot(ea, e), -1]])
        s = mp.lu_solve(M, mp.matrix([-_dot(A0 - E0, ea), -_dot(A0 - E0, e)]))
        y1, y2 = A0 + s[0] * ea, E0 + s[1] * e
        return _dot(n, y1 - y2), (y1 + y2) / 2

    return [
        (Held("point-face", 0, 1, point, 0.3, np.concatenate([nu, [off]])), face(0.3), (m0, m1)),
        (Held("point-face", 0, 1, point, 0.0, np.concatenate([nu, [off]])), face(0.0), (m0, m1)),
        (Held("point-point", 0, 1, point, 0.25, q, 0.0), sphere_vertex, (m0, m1)),
        (Held("point-edge", 0, 1, point, 0.2, np.stack([e0, e1])), sphere_edge, (m0, m1)),
        (Held("edge-edge", 0, 1, np.stack([a0, a1]), 0.0, np.stack([e0, e1])), edge_edge, (m0, m1)),
    ]


def _d(f, k):
    """The k-th derivative at t = 0 of a scalar or vector function of t (mpmath.diff per component)."""
    probe = f(mp.mpf(0))
    if isinstance(probe, mp.matrix):
        return np.array([float(mp.diff(lambda t, i=i: f(t)[i], 0, k)) for i in range(3)])
    return float(mp.diff(f, 0, k))


def _material(x, v, w, vdot, wdot, y):
    """velocity and acceleration of the material point at the world point y."""
    r = y - x
    return v + np.cross(w, r), vdot + np.cross(wdot, r) + np.cross(w, np.cross(w, r))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("which", range(5))
def test_gap_and_its_derivatives(seed, which):
    rng = np.random.default_rng(seed)
    held, gp, (m0, m1) = _kinds(rng)[which]
    x0, R0, v0, w0, vd0, wd0 = m0.at0()
    x1, R1, v1, w1, vd1, wd1 = m1.at0()
    geo = geometry(held, np.stack([x0, x1]), np.stack([R0, R1]), np.stack([v0, v1]), np.stack([w0, w1]))
    g = lambda t: gp(t)[0]  # noqa: E731
    p = lambda t: gp(t)[1]  # noqa: E731
    assert abs(geo.g - _d(g, 0)) <= TOL
    va, aa = _material(x0, v0, w0, vd0, wd0, geo.y1)
    vb, ab = _material(x1, v1, w1, vd1, wd1, geo.y2)
    assert abs(geo.n @ (va - vb) - _d(g, 1)) <= TOL  # ġ = n·(v₁(y₁) − v₂(y₂))
    assert abs(geo.n @ (aa - ab) + geo.kappa - _d(g, 2)) <= TOL  # g̈ = n·(a₁ − a₂) + κ
    assert np.allclose(geo.p, _d(p, 0), rtol=0, atol=TOL)
    assert np.allclose(geo.pdot, _d(p, 1), rtol=0, atol=TOL)  # ṗ
    # the slip's rate at the moving point: d/dt v_rel(p(t)) = a₁(p) − a₂(p) + ω₁ × (ṗ − v₁(p)) − ω₂ × (ṗ − v₂(p))

    def v_rel(t):
        P = p(t)
        return ((_vec(m0.v) + _vec(m0.a) * t) + _cross(m0.omega(t), P - m0.x(t))
                - (_vec(m1.v) + _vec(m1.a) * t) - _cross(m1.omega(t), P - m1.x(t)))

    va_p, aa_p = _material(x0, v0, w0, vd0, wd0, geo.p)
    vb_p, ab_p = _material(x1, v1, w1, vd1, wd1, geo.p)
    rate = aa_p - ab_p + np.cross(w0, geo.pdot - va_p) - np.cross(w1, geo.pdot - vb_p)
    assert np.allclose(rate, _d(v_rel, 1), rtol=0, atol=TOL)
