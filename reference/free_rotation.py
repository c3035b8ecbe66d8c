"""The exact torque-free motion of a rigid body (Landau & Lifshitz, *Mechanics*, §37).

Without torque the angular momentum L about the COM is fixed in the world, and in the principal frame of
the body (moments I1 ≤ I2 ≤ I3) the angular velocity obeys Euler's equations

    I1 ω̇1 = (I2 − I3) ω2 ω3,   I2 ω̇2 = (I3 − I1) ω3 ω1,   I3 ω̇3 = (I1 − I2) ω1 ω2,

which conserve 2E = Σ Iᵢ ωᵢ² and M² = |L|² = Σ Iᵢ² ωᵢ². Their solution is a Jacobi elliptic function of
time (``body_angular_velocity``). The orientation then follows from L being fixed: two Euler angles of
the body about L are read off l = I·ω, the third (the precession φ about L) is an integral of an elliptic
function, done by Gauss–Legendre quadrature (``torque_free_rotation``).

    body_angular_velocity(I, w0, t)        -> ω(t), principal frame      (T, 3)
    torque_free_rotation(J0, R0, L, t)     -> R(t), body → world         (T, 3, 3)

The world angular velocity is then ω(t) = R(t) J0⁻¹ R(t)ᵀ L.

Both are exact up to round-off for every body and every initial spin: general bodies on either side of
the separatrix, symmetric bodies (m = 0), the spherical body, steady spin about any principal axis
(including the unstable intermediate one) and the separatrix itself (m = 1). Near the separatrix the
problem is ill-conditioned, but less than the formulas: for the tennis racket (1 − m ≈ 2e-6) a relative
change of 1e-16 in I or ω0 moves ω(20 s) by ≤ 3e-13 rad/s, while the same change in m moves it by 1e-9.
So the code never forms m1 = 1 − m from m: it computes the small quantities M² − 2E·I2 and m1 from sums
of positive terms and hands m1, not m, to the Jacobi functions (``_jacobi``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipj, ellipk, elliprf
from scipy.spatial.transform import Rotation

__all__ = ["torque_free_rotation", "body_angular_velocity"]

# A spin whose Euler right-hand side is below this fraction of I_max |ω|² is treated as steady. Exactly
# steady spins (about a principal axis, or in the plane of two equal moments) give exactly 0; the slack
# only keeps squares of components below ~1e-100 |ω| out of the formulas, where they would underflow.
# Such a component stays 1e-100 small about axes 1 and 3; about axis 2 it needs ~230 e-foldings to grow,
# long after the 1e-16 rounding of the data itself (~37 e-foldings) has made the motion unpredictable.
STEADY_TOL = 1e-100

# About a stable axis (the minor or major one, or in the plane of two equal moments) a spin whose Euler
# right-hand side is below this fraction of I_max |ω|² is steady to round-off: its off-axis part stays that
# small for ever, and the steady formula is then exact to ~1e-14 rad. Without it the polhode formulas see a
# precession 1e-15 slow and lose every digit (a symmetric body spun about a transverse axis, with 1e-18 of
# round-off in J0).
TOL_NEARLY_STEADY = 1e-14

# Principal moments from eigh that differ by less than this fraction of the largest are one moment: the
# eigenvalues of a 3×3 symmetric matrix carry a few ulps of error (~1e-16 relative), 1e-14 leaves room.
TOL_EQUAL_MOMENTS = 1e-14

# Below this complement m1 = 1 − m, Jacobi functions are computed through descending Landen steps, because
# scipy's ``ellipj`` takes m itself (m1 loses its digits to rounding) and, for m1 < 1e-10, switches to a
# tanh expansion that is not periodic. Above it, rounding m = 1 − m1 moves the period K by < 3e-16.
M1_LANDEN = 0.1

# Gauss–Legendre rule for the precession angle φ: nodes per panel and panel width in τ = λt + τ0. The
# integrand is analytic in a strip |Im τ| ≳ π/4 (the pole axis is chosen so that |l_p| ≤ M/√2), so a
# 16-node rule on panels of width 0.5 converges like 6.4^−32 ≈ 1e-26: round-off.
GL_NODES = 16
PANEL_WIDTH = 0.5
MIN_GL_NODES = 4  # never fewer, however narrow the interval (``_gauss_nodes``)

# On the separatrix (m = 1) the integrand tends to its limit like sech²τ ≈ 4 e^−2|τ|; beyond |τ| = 40 the
# remainder (< 1e-34) is dropped and φ grows linearly.
SEPARATRIX_CUTOFF = 40.0


# --- Jacobi elliptic functions, accurate for every m in [0, 1] ------------------------------------------


def _jacobi(u, m1):
    """sn, cn, dn (u | m) with the parameter given by its complement m1 = 1 − m = k'². Each (T,).

    ::

        m1 = 0 (separatrix):  sn = tanh u,  cn = dn = sech u
        m1 < M1_LANDEN:       descending Landen step (DLMF 22.7.1–3) to k̃ = (1 − k')/(1 + k'),
                              whose complement m̃1 = 4k'/(1 + k')² ~ 4√m1 is much larger:
            sn = (1 + k̃) s̃ / (1 + k̃ s̃²),   cn = c̃ d̃ / (1 + k̃ s̃²),   dn = (c̃² + (1 − k̃) s̃²) / (1 + k̃ s̃²)
                              with (s̃, c̃, d̃) = (sn, cn, dn)(u / (1 + k̃) | m̃)
        otherwise:            scipy ``ellipj(r, m)`` after reducing u to r ∈ [−2K, 2K] by the period 4K
                              (scipy's expansions for m → 0 and m → 1 are not periodic in u)

    The period is the one of ``_quarter_period(m1)``, exactly: both follow the same recursion.
    """
    u = np.asarray(u, dtype=float)
    if m1 == 0.0:
        e = np.exp(-np.abs(u))
        sech = 2.0 * e / (1.0 + e * e)
        return np.tanh(u), sech, sech
    if m1 < M1_LANDEN:
        kp = np.sqrt(m1)
        k1 = (1.0 - kp) / (1.0 + kp)
        one_minus_k1 = 2.0 * kp / (1.0 + kp)
        s, c, d = _jacobi(u / (1.0 + k1), 4.0 * kp / (1.0 + kp) ** 2)
        den = 1.0 + k1 * s * s
        return (1.0 + k1) * s / den, c * d / den, (c * c + one_minus_k1 * s * s) / den
    m = 1.0 - m1
    K = ellipk(m)
    r = u - 4.0 * K * np.round(u / (4.0 * K))
    sn, cn, dn, _ = ellipj(r, m)
    return sn, cn, dn


def _quarter_period(m1):
    """K(m), the quarter period of sn and cn, with m = 1 − m1; inf on the separatrix. K = (1 + k̃) K(m̃)."""
    if m1 == 0.0:
        return np.inf
    if m1 < M1_LANDEN:
        kp = np.sqrt(m1)
        return (1.0 + (1.0 - kp) / (1.0 + kp)) * _quarter_period(4.0 * kp / (1.0 + kp) ** 2)
    return float(ellipk(1.0 - m1))


# --- body angular velocity ----------------------------------------------------------------------------


def _is_steady(I, w):
    """True if ω̇ = 0: ω is an eigenvector of diag(I) (a principal axis, or any axis if moments are equal).

    I, w : (3,) principal moments (any order) and principal-frame ω. See STEADY_TOL.
    """
    I1, I2, I3 = I
    w1, w2, w3 = w
    rhs = np.array([(I2 - I3) * w2 * w3, (I3 - I1) * w3 * w1, (I1 - I2) * w1 * w2])
    k = int(np.argmax(np.abs(w)))  # the axis the spin is (nearly) about
    unstable = np.min(I) < I[k] < np.max(I)  # the intermediate axis of a tri-axial body
    tol = STEADY_TOL if unstable else TOL_NEARLY_STEADY
    return bool(np.max(np.abs(rhs)) <= tol * np.max(I) * np.dot(w, w))


@dataclass(frozen=True)
class _Polhode:
    """The closed form of ω(t) for sorted moments I1 ≤ I2 ≤ I3 and a non-steady spin (Landau–Lifshitz §37).

    ::

        ω_a = S_a A cn τ,   ω_b = S_b B sn τ,   ω_c = S_c C dn τ,    τ = λ t + τ0,   parameter m = 1 − m1

    roles (a, b, c) = (1, 2, 3) if M² ≥ 2E·I2 (the body turns about axis 3), else (3, 2, 1) (about axis 1);
    S : (3,) signs of a rotation by π about a principal axis (or none) that makes ω_c(0) > 0 and
    ω_a(0) ≥ 0 before solving (dn > 0, and cn ≥ 0 at the phase τ0 found below).
    pole : the principal axis p ∈ {a, c} used as the pole of the Euler angles about L (see
    ``torque_free_rotation``), the one with the smaller max |l_p| = I_a A or I_c C.
    """

    I: np.ndarray
    roles: tuple
    S: np.ndarray
    A: float
    B: float
    C: float
    lam: float
    m1: float
    tau0: float
    pole: int

    @property
    def M(self):
        """|L| = |I ω|, from τ = 0 where sn = 0 and cn = dn = 1."""
        return float(np.hypot(self.I[self.roles[0]] * self.A, self.I[self.roles[2]] * self.C))

    @property
    def K(self):
        """Quarter period in τ; ω² and l² have period 2K. inf on the separatrix."""
        return _quarter_period(self.m1)

    def omega(self, tau):
        """ω at the phases τ, principal frame, rad/s. (T,) -> (T, 3)"""
        sn, cn, dn = _jacobi(tau, self.m1)
        a, b, c = self.roles
        w = np.empty(np.shape(tau) + (3,))
        w[..., a], w[..., b], w[..., c] = self.A * cn, self.B * sn, self.C * dn
        return w * self.S


def _polhode(I, w0):
    """Solve Euler's equations for sorted moments I (3,), I1 ≤ I2 ≤ I3, and non-steady ω0 (3,).

    With D_x = M² − 2E·I_x (written without cancellation as sums over the other axes),

    ::

        A² = −D_c / (I_a (I_c − I_a)),   B² = −D_c / (I_b (I_c − I_b)),   C² = D_a / (I_c (I_c − I_a))
        λ² = (I_c − I_b) D_a / (I_a I_b I_c)
        m  = (I_b − I_a)(−D_c) / ((I_c − I_b) D_a),   m1 = 1 − m = (I_c − I_a) D_b / ((I_c − I_b) D_a)
        τ0 = F(φ0 | m) = ellipkinc(φ0, m),   φ0 = am τ0 = atan2(ω_b/B, ω_a/A)

    The signs of the differences and the D's flip together in the case (a, b, c) = (3, 2, 1), so the
    ratios are positive in both cases. m1 is computed from D_b = I_c(I_c − I_b) ω_c² − I_a(I_b − I_a) ω_a²,
    the one genuine cancellation of the problem (it vanishes on the separatrix), never as 1 − m.
    τ0 is evaluated as sn·R_F(cn², dn², 1) (Carlson's form of F, DLMF 19.25.5) with sn, cn, dn read from
    ω0: unlike ellipkinc, it never forms 1 − m sin²φ0, which loses digits near the separatrix (5e-12 rad/s
    in ω on the tennis racket).

    Non-steady excludes every zero denominator: I_c = I_a only for a sphere, I_c = I_b or D_a = 0 only
    for spins in the plane of two equal moments or about a principal axis.
    """
    I = np.asarray(I, dtype=float)
    w0 = np.asarray(w0, dtype=float)
    I1, I2, I3 = I
    D2 = I3 * (I3 - I2) * w0[2] ** 2 - I1 * (I2 - I1) * w0[0] ** 2  # M² − 2E·I2: the side of the separatrix
    a, b, c = (0, 1, 2) if D2 >= 0.0 else (2, 1, 0)
    Ia, Ib, Ic = I[a], I[b], I[c]

    # S: a turn by π about axis a (ω_b, ω_c → −ω_b, −ω_c) and/or about axis c (ω_a, ω_b → −ω_a, −ω_b)
    # maps solutions of Euler's equations to solutions; choose it so that ω_c(0) > 0 and ω_a(0) ≥ 0.
    S = np.ones(3)
    if w0[c] < 0.0:
        S[[b, c]] *= -1.0
    if S[a] * w0[a] < 0.0:
        S[[a, b]] *= -1.0
    wa, wb, wc = (S * w0)[[a, b, c]]

    Dc = Ia * (Ia - Ic) * wa**2 + Ib * (Ib - Ic) * wb**2  # M² − 2E·I_c
    Da = Ib * (Ib - Ia) * wb**2 + Ic * (Ic - Ia) * wc**2  # M² − 2E·I_a
    Db = Ia * (Ia - Ib) * wa**2 + Ic * (Ic - Ib) * wc**2  # M² − 2E·I_b (= D2)
    A = np.sqrt(-Dc / (Ia * (Ic - Ia)))
    B = np.sqrt(-Dc / (Ib * (Ic - Ib)))
    C = np.sqrt(Da / (Ic * (Ic - Ia)))
    lam = np.sqrt((Ic - Ib) * Da / (Ia * Ib * Ic))
    m1 = min(max((Ic - Ia) * Db / ((Ic - Ib) * Da), 0.0), 1.0)  # clipped against rounding

    sn0, cn0, dn0 = wb / B, wa / A, wc / C
    tau0 = sn0 * elliprf(cn0**2, dn0**2, 1.0)

    pole = c if Ic * C <= Ia * A else a
    return _Polhode(I=I, roles=(a, b, c), S=S, A=A, B=B, C=C, lam=lam, m1=m1, tau0=tau0, pole=pole)


def _equal_moments_snapped(I):
    """Moments that agree to TOL_EQUAL_MOMENTS relative are made exactly equal (their mean).

    eigh of a symmetric body whose J0 carries round-off off the diagonal (1e-18 in a 0.08 entry) returns two
    moments 1e-17 apart and axes turned arbitrarily in their plane; the polhode formulas then see a
    "tri-axial" body with a separatrix at round-off distance and lose all accuracy. Equal moments are exact:
    any axes in their plane are principal.
    """
    I = np.array(I, dtype=float)
    for k in (0, 1):
        if abs(I[k + 1] - I[k]) <= TOL_EQUAL_MOMENTS * I[2]:
            I[k] = I[k + 1] = 0.5 * (I[k] + I[k + 1])
    return I


def _spin_scale(w):
    """Ω = the power of two just above max |ωᵢ|, or 0 for ω = 0.

    Euler's equations are homogeneous, ω(t; Ω ŵ0) = Ω ω(Ω t; ŵ0), so the formulas run on the unit-size
    spin ŵ0 = ω0/Ω, free of under- and overflow in the squares; a power of two makes the scaling exact.
    """
    size = np.max(np.abs(w))
    return 0.0 if size == 0.0 else float(np.ldexp(1.0, np.frexp(size)[1]))


def _sorting_rotation(I):
    """A signed permutation P with det P = +1 such that the moments of ω' = P ω are sorted ascending.

    I : (3,) moments in any order  ->  P (3, 3), and the sorted moments I' (3,)
    """
    order = np.argsort(I, kind="stable")
    P = np.eye(3)[order]
    if np.linalg.det(P) < 0.0:
        P[2] *= -1.0  # an odd permutation, made proper by reversing one axis
    return P, np.asarray(I, dtype=float)[order]


def body_angular_velocity(I, w0, t):
    """Exact body-frame angular velocity in the PRINCIPAL frame from Euler's equations.

    I  : (3,) principal moments, any order, may be equal, kg m²
    w0 : (3,) principal-frame ω at t = 0, rad/s
    t  : (T,) times, s (any order and sign)
    Returns ω(t) : (T, 3), rad/s.

    For I1 < I2 < I3 (Landau–Lifshitz §37, with 2E = Σ Iᵢωᵢ², M² = Σ Iᵢ²ωᵢ²), when M² > 2E·I2,

    ::

        ω1 = A cn τ,   ω2 = B sn τ,   ω3 = C dn τ,     τ = λ t + τ0,   sn = sn(τ | m) etc.,
        A² = (2E I3 − M²) / (I1 (I3 − I1)),   B² = (2E I3 − M²) / (I2 (I3 − I2)),
        C² = (M² − 2E I1) / (I3 (I3 − I1)),   λ² = (I3 − I2)(M² − 2E I1) / (I1 I2 I3),
        m = k² = (I2 − I1)(2E I3 − M²) / ((I3 − I2)(M² − 2E I1)),

    and with the indices 1 and 3 exchanged when M² < 2E·I2 (the body then turns about axis 1). Jacobi
    functions come from scipy.special.ellipj, which takes the parameter m = k², not the modulus k. The
    phase is τ0 = F(φ0 | m) (scipy.special.ellipkinc), φ0 = atan2(ω2/B, ω1/A).

    Branches:
      - unsorted moments: a proper signed permutation sorts them (Euler's equations keep their form);
      - steady spin (ω an eigenvector of diag(I): about a principal axis, including the unstable
        intermediate one, any axis of a sphere, any axis in the plane of two equal moments, or ω = 0):
        ω(t) = ω0;
      - symmetric bodies: m = 0 falls out of the formula, and sn, cn, dn are sin, cos, 1;
      - ω_c(0) < 0 or ω_a(0) < 0: solved after a turn by π about a principal axis, then turned back;
      - near and on the separatrix (m → 1, sn → tanh, cn, dn → sech): see ``_jacobi``.
    """
    I = np.asarray(I, dtype=float)
    w0 = np.asarray(w0, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    P, I_sorted = _sorting_rotation(I)
    Omega = _spin_scale(w0)
    if Omega == 0.0 or _is_steady(I_sorted, P @ w0 / Omega):
        return np.broadcast_to(w0, t.shape + (3,)).copy()
    pol = _polhode(I_sorted, P @ w0 / Omega)  # ω(t; Ω ŵ0) = Ω ω(Ω t; ŵ0)
    return Omega * pol.omega(pol.lam * Omega * t + pol.tau0) @ P  # ω = Pᵀ ω', row by row


# --- orientation --------------------------------------------------------------------------------------


def _gauss_nodes(width):
    """Nodes for a Gauss–Legendre rule on an interval of ``width`` as accurate as GL_NODES on PANEL_WIDTH.

    For an integrand analytic in the strip |Im s| < d, an n-node rule on an interval of width w converges
    like ρ^(−2n), ρ = 2d/w + √((2d/w)² + 1) (the Bernstein ellipse through the strip's edge); with d = π/4,
    GL_NODES on PANEL_WIDTH gives 6.4^(−32). A narrower interval reaches the same with fewer nodes.
    """
    def rho(w):
        r = 0.5 * np.pi / w
        return r + np.hypot(r, 1.0)

    n = int(np.ceil(GL_NODES * np.log(rho(PANEL_WIDTH)) / np.log(rho(max(width, 1e-300)))))
    return min(GL_NODES, max(MIN_GL_NODES, n))


@functools.lru_cache(maxsize=None)
def _gauss_legendre(n):
    """Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1] (numpy's, computed once per n)."""
    return np.polynomial.legendre.leggauss(n)


def _integral_from_zero(g, x, X):
    """∫₀ˣ g(s) ds for every x in [0, X], by Gauss–Legendre between consecutive breakpoints, summed.

    g : vectorised integrand; x : (T,) upper limits in [0, X]  ->  (T,)
    The breakpoints are the edges of equal panels of width ≤ PANEL_WIDTH and the x themselves; every
    interval between them gets the same rule, with as many nodes as the widest needs (``_gauss_nodes``):
    outputs denser than the panels make narrow intervals and a short rule.
    """
    edges = np.linspace(0.0, X, max(1, int(np.ceil(X / PANEL_WIDTH))) + 1)
    breaks, where = np.unique(np.concatenate([edges, x]), return_inverse=True)
    a, width = breaks[:-1], np.diff(breaks)
    nodes, weights = _gauss_legendre(_gauss_nodes(np.max(width)))
    half = 0.5 * width
    pieces = half * (g(a[:, None] + half[:, None] * (1.0 + nodes)) @ weights)
    total = np.cumsum(pieces, dtype=np.longdouble)  # extended precision where available: the sum runs long
    return np.concatenate([[0.0], total.astype(float)])[where[len(edges):]]


def _precession_phase(f, tau, K, f_inf):
    """Φ(τ) = ∫₀^τ f(s) ds for an even integrand f of period 2K (the precession rate dφ/dτ). (T,) -> (T,)

    ::

        K finite:   Φ(τ) = n Φ(2K) + Φ(r),   τ = 2K n + r,  0 ≤ r < 2K
        K = inf:    Φ(τ) = f_inf τ + sign(τ) ∫₀^min(|τ|, cutoff) (f − f_inf)     (separatrix)
    """
    if np.isfinite(K):
        n = np.floor(tau / (2.0 * K))
        r = np.clip(tau - 2.0 * K * n, 0.0, 2.0 * K)
        Phi = _integral_from_zero(f, np.append(r, 2.0 * K), 2.0 * K)
        return n * Phi[-1] + Phi[:-1]
    x = np.minimum(np.abs(tau), SEPARATRIX_CUTOFF)
    return f_inf * tau + np.sign(tau) * _integral_from_zero(lambda s: f(s) - f_inf, x, SEPARATRIX_CUTOFF)


def _principal_to_L_frame(pol, tau):
    """G(τ) : (T, 3, 3), the rotation principal frame → L-frame (z axis along L), with G l = M e_z.

    With the pole axis p and (p, q, r) cyclic, so that x' = (x_q, x_r, x_p) is a proper frame,

    ::

        G = Rz(φ) Rx(θ) Rz(ψ) P_pole,   cos θ = l_p / M,   ψ = atan2(l_q, l_r),
        φ̇ = M (I_q ω_q² + I_r ω_r²) / (l_q² + l_r²)      (Landau–Lifshitz (37.16), pole p in place of 3)

    φ(τ0) = 0, and dφ/dτ = φ̇ / λ. The pole (see ``_Polhode``) keeps |l_p| ≤ M/√2, so θ stays in
    [π/4, 3π/4], away from the ZXZ singularity θ ∈ {0, π}, and φ̇ has no near singularity.
    """
    p = pol.pole
    q, r = (p + 1) % 3, (p + 2) % 3
    I, M = pol.I, pol.M

    def dphi_dtau(s):  # φ̇ / λ
        w = pol.omega(s)
        l_q, l_r = I[q] * w[..., q], I[r] * w[..., r]
        return M * (l_q * w[..., q] + l_r * w[..., r]) / (l_q**2 + l_r**2) / pol.lam

    b = pol.roles[1]
    f_inf = M / (I[b] * pol.lam)  # separatrix limit: steady spin about axis b, φ̇ = M / I_b
    Phi = _precession_phase(dphi_dtau, np.append(tau, pol.tau0), pol.K, f_inf)
    phi = Phi[:-1] - Phi[-1]

    l = pol.omega(tau) * I
    l_qr = np.hypot(l[:, q], l[:, r])
    P_pole = np.eye(3)[[q, r, p]]
    # cos θ = l_p/M, sin θ = |l_qr|/M;  cos ψ = l_r/|l_qr|, sin ψ = l_q/|l_qr| (|l_qr| > 0: θ ∈ [π/4, 3π/4])
    euler = _euler_zxz(np.cos(phi), np.sin(phi), l[:, p] / M, l_qr / M, l[:, r] / l_qr, l[:, q] / l_qr)
    return (euler.reshape(-1, 3) @ P_pole).reshape(euler.shape)  # E P_pole, row by row


def _euler_zxz(c1, s1, c2, s2, c3, s3):
    """Rz(φ) Rx(θ) Rz(ψ) from the cosines and sines of φ, θ, ψ, (T,) each: (T, 3, 3), entry by entry (the
    direction cosines of Landau & Lifshitz §35)."""
    E = np.empty(np.shape(c1) + (3, 3))
    E[..., 0, 0], E[..., 0, 1], E[..., 0, 2] = c1 * c3 - s1 * c2 * s3, -c1 * s3 - s1 * c2 * c3, s1 * s2
    E[..., 1, 0], E[..., 1, 1], E[..., 1, 2] = s1 * c3 + c1 * c2 * s3, -s1 * s3 + c1 * c2 * c3, -c1 * s2
    E[..., 2, 0], E[..., 2, 1], E[..., 2, 2] = s2 * s3, s2 * c3, c2
    return E


def _stack_product(A, G, B):
    """A G B for a stack G (T, 3, 3) and fixed 3×3 A, B, as two matrix products over the whole stack (one
    BLAS call each) instead of one 3×3 product per element."""
    T = len(G)
    GB = (G.reshape(3 * T, 3) @ B).reshape(T, 3, 3)  # G B, row by row
    return (A @ GB.transpose(1, 0, 2).reshape(3, 3 * T)).reshape(3, T, 3).transpose(1, 0, 2)  # A (G B)


def torque_free_rotation(J0, R0, L, t):
    """Exact orientation of a torque-free rigid body.

    J0 : (3, 3) symmetric positive definite body-frame inertia about the COM, kg m² (may be non-diagonal,
         may have equal moments: symmetric or spherical bodies)
    R0 : (3, 3) rotation body -> world at t = 0
    L  : (3,) angular momentum about the COM, world frame, kg m²/s (conserved); may be zero
    t  : (T,) times since the initial state, s (arbitrary order, may include 0 and negative times)
    Returns R : (T, 3, 3) body -> world at each time, orthonormal to round-off.

    ::

        J0 = V diag(I) Vᵀ  (I1 ≤ I2 ≤ I3, det V = +1),   l0 = Vᵀ R0ᵀ L,   ω0 = l0 / I     (principal frame)
        ω(t) from ``body_angular_velocity``,  l(t) = I ω(t)
        G(t) : principal → L-frame with G l = M e_z (Euler angles φ, θ, ψ about L, ``_principal_to_L_frame``)
        R(t) = Q0 G(t) Vᵀ,   Q0 = R0 V G(0)ᵀ  (L-frame → world, fixed since L is)

    φ(t) = ∫ φ̇ dt is an elliptic integral of the third kind with no elementary form; as φ̇ is an even
    analytic function of τ with period 2K, it is integrated once over [0, 2K] and within the last
    period by Gauss–Legendre panels (``_precession_phase``), vectorised over the output times.

    A steady spin (including L = 0 and every spin of a sphere) is a uniform turn about a fixed axis:
    R(t) = R0 exp(t [ω_body]×), ω_body = J0⁻¹ R0ᵀ L. About the intermediate axis it is steady only if
    Vᵀ R0ᵀ L lies on the axis exactly in floating point: the ~1e-17 that a generic R0 leaves off it grows
    like e^{λt}, as a physical perturbation would.
    """
    J0 = np.asarray(J0, dtype=float)
    R0 = np.asarray(R0, dtype=float)
    L = np.asarray(L, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))

    I, V = np.linalg.eigh(J0)  # J0 = V diag(I) Vᵀ, I ascending
    I = _equal_moments_snapped(I)
    if np.linalg.det(V) < 0.0:
        V[:, 2] *= -1.0
    w0 = V.T @ (R0.T @ L) / I  # principal frame
    Omega = _spin_scale(w0)

    if Omega == 0.0 or _is_steady(I, w0 / Omega):
        return R0 @ Rotation.from_rotvec(t[:, None] * (V @ w0)).as_matrix()

    pol = _polhode(I, w0 / Omega)  # the motion of Ω ŵ0 at t is that of ŵ0 at Ω t
    G = _principal_to_L_frame(pol, np.append(pol.lam * Omega * t, 0.0) + pol.tau0)
    Q0 = R0 @ V @ G[-1].T
    return _stack_product(Q0, G[:-1], V.T)
