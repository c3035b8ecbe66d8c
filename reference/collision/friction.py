"""Friction: Coulomb's law at every contact, in impacts and in resting contact.

The slides name friction only in their example of resting contact ("ein Würfel, der auf einer schiefen
Ebene rutscht": a cube sliding down an incline). This file adds the tangential half of the contact.

Contact frame. Contact k has its unit normal n (from B to A) and two tangents t1, t2 with (n, t1, t2)
orthonormal (``contact_space.tangent_basis``; nothing depends on which pair, by isotropy). The relative
velocity of the two body points at the contact, ẋa − ẋb, has the components

    v_k = (v_n, v_t) = (n, t1, t2)ᵀ (ẋa − ẋb)                         (v_n is the slide's v_rel)

and A receives the impulse λ_n n + λ_t1 t1 + λ_t2 t2 (B the opposite). Stacked over K contacts,
v = G u with the frame Jacobian G (3K × 6N, rows [d, r_a × d] at a and −[d, r_b × d] at b for d = n, t1,
t2; ``contact_space.frame_jacobian``), Δu = M⁻¹Gᵀλ, and so

    v⁺ = v_free + W λ,     W = G M⁻¹ Gᵀ  (3K × 3K, the Delassus matrix, ``contact_space.delassus``; for one
                                           contact its nn entry is the slide's wa + wb)

Coulomb's law, isotropic: the impulse lies in the circular cone K_μ = {(λ_n, λ_t) : |λ_t| ≤ μ λ_n} and

    λ_n ≥ 0,  v_n⁺ ≥ 0,  λ_n v_n⁺ = 0           no pull, no penetration, a push only where in contact
    |λ_t| < μ λ_n   ⇒  v_t⁺ = 0                  sticking
    v_t⁺ ≠ 0        ⇒  λ_t = −μ λ_n v_t⁺/|v_t⁺|  sliding: full strength, against the slip

(one μ for static and kinetic friction, as scene format v1 has it): the velocity-level problem with the
exact circular cone. Where it comes from, what it avoids (a polyhedral cone, the convex relaxation that
lifts a sliding body off its support) and what it does not do are in docs/friction.md, once. De Saxcé's
bipotential writes the law as one cone complementarity: with the modified velocity ũ = v⁺ + μ|v_t⁺| e_n,

    λ ∈ K_μ,  ũ ∈ K_μ* = K_{1/μ},  λ·ũ = 0    ⇔    λ = P_K(λ − ũ)      (P_K: projection onto K_μ)

and the misfit |λ − P_K(λ − ũ)| (λ scaled to m/s by the contact's own w = W_nn) is the residual this module
reports: zero exactly when Coulomb's law holds.

Solution. The law is not the optimality condition of a convex problem (unlike the frictionless LCP of
``response.py``), and it need not have a unique solution. ``solve_coulomb`` finds one by an active set: guess
each contact's mode (apart, sticking, or sliding in a direction ŝ), solve the linear equations the modes
give (sticking: v⁺ = 0; sliding: v_n⁺ = 0 with λ_t = −μ λ_n ŝ; apart: λ = 0) by least squares with the
minimum norm — so four coplanar corners that carry a box between them get the symmetric share of the
unique motion — then correct the modes that break the law and solve again. The guess comes from the
slip before the step, so a contact that went on sliding or sticking is solved in one round. Should the
modes cycle, the fallback finds them (``_fallback``): a few sweeps of projected Gauss–Seidel on the cone (the
method of most engines), then Newton's method on De Saxcé's equation λ = P_K(λ − ũ) from there, or from the
fixed point on its slip term (each round a cone program); Gauss–Seidel's sweeps to their cap only where
neither settles. The active set then finishes from the modes found. The answer is verified: ``residual`` is
computed from λ and v⁺ alone.

Impacts (``impact_impulse``). Newton's restitution law with friction gains energy if done naively: solving
for v_n⁺ = −ε v_n⁻ and a sticking v_t⁺ = 0 can add energy when W couples the normal and the tangents (an
off-centre contact). Here an impact has Poisson's two phases, each with Coulomb's law:

    compression   λ_c: Coulomb's law for v_free = v⁻ (a perfectly plastic impact with friction)
    restitution   λ_r: normal impulses ε λ_n,c (Poisson), friction of maximal dissipation from the velocity
                  v₁ = v⁻ + W λ_c after compression: min ½ λ_rᵀWλ_r + λ_rᵀv₁ over |λ_r,t| ≤ μ ε λ_n,c
    λ = λ_c + λ_r

so the contact sticks or slides in each phase as Coulomb says, and a slip that stops during restitution
stays stopped (Routh's result for a sphere). It conserves momentum (internal impulses), stays in the cone,
and never gains energy for 0 ≤ ε ≤ 1: λ_r,t = ε λ_c,t is one of the frictions the restitution minimises
over, so ΔT is at most that of λ = (1 + ε) λ_c, and

    ΔT((1 + ε) λ_c) = (1 + ε) λ_cᵀ v⁻ + ½ (1 + ε)² λ_cᵀ W λ_c,    λ_cᵀ v⁻ = λ_cᵀ v₁ − λ_cᵀ W λ_c,
    λ_cᵀ v₁ = −Σ μ λ_n |v_t,1| = −D ≤ 0 (slip work; λ_n v_n,1 = 0),   so
    ΔT ≤ −(1 + ε) D − ½ (1 − ε²) λ_cᵀ W λ_c ≤ 0

Without friction it is the slide's impulse (and the simultaneous Newton law of ``response.py``: that LCP's
λ is (1 + ε) times its ε = 0 solution). A contact that slides throughout the impact gets Newton's law with
Coulomb's full-strength friction; one that sticks leaves with no tangential contact velocity.

Arrays: W (3K, 3K); v (3K,) or (K, 3) in the contact frame (n, t1, t2); λ likewise; units m/s and N s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contact_space import body_velocities, contact_frames, delassus, frame_jacobian, islands

from . import CollisionError

__all__ = [
    "APART",
    "STICK",
    "SLIDE",
    "CoulombSolution",
    "ContactProblem",
    "FrictionError",
    "project_cone",
    "coulomb_residual",
    "solve_coulomb",
    "contact_impulses",
    "impact_impulse",
    "world_impulses",
    "TOL_MODE",
]

APART = "apart"  # λ = 0, v_n⁺ ≥ 0
STICK = "stick"  # v⁺ = 0, λ in the cone
SLIDE = "slide"  # v_n⁺ = 0, λ_t = −μ λ_n ŝ with ŝ = v_t⁺/|v_t⁺|

# Modes are accepted when the law holds to this fraction of the problem's speed scale (max |v_free|, |Wλ|):
# the active set's linear solve leaves ~1e-15 of it, so 1e-10 decides modes with five orders to spare and
# never calls a contact sliding because of round-off.
TOL_MODE = 1e-10
# The slip directions of sliding contacts are found by Newton's method (``_slip_directions``) until they change
# by less than this (radians, roughly): round-off. Where the slip keeps its way that takes no step.
TOL_SLIP_DIRECTION = 1e-14
MAX_NEWTON_STEPS = 30
MAX_HALVINGS = 6  # of a Newton step that would not bring the directions closer to their slips
# Clarabel's tolerances (duality gap, absolute and relative, and feasibility) for the share of an indeterminate
# load (``_redistribute``), relative to the largest impulse (scaled to 1); what they leave near a cone's surface
# is taken up by CONE_MARGIN below.
CLARABEL_TOL = 1e-12
# An interior point ends near a cone's surface, not on it: where the least-norm share lies on the surface (the back
# corners of a box held at the friction limit) it came out up to 6e-11 of the load outside, on one corner of a
# symmetric pair. The cones of the cone program are narrowed by this fraction of μ, so that the share lies inside
# the true cones (the share moves by ~1e-9 of the load; the motion, which no share changes, does not).
CONE_MARGIN = 1e-9
# Mode corrections of the active set before falling back to projected Gauss–Seidel.
MAX_MODE_ROUNDS = 30
# Block Gauss–Seidel for the restitution phase's friction (a convex problem: it converges; one contact takes
# one sweep): it stops when a sweep changes no contact's tangential velocity by more than this fraction of the
# speeds (round-off), or after so many sweeps.
TOL_RESTITUTION = 1e-13
MAX_RESTITUTION_SWEEPS = 1000
RIM_RANGE = 1e300  # |c|/radius beyond which the rim's multiplier κ ~ |c|/radius would overflow its bracket
# Projected Gauss–Seidel sweeps (fallback only) and its stopping residual, relative to the speed scale.
MAX_PGS_SWEEPS = 20000
TOL_PGS = 1e-12
# The fallback's stages (``_fallback``): Gauss–Seidel's first sweeps only bring λ near a solution (its rate is
# linear, and slow where contacts share a load: a sphere wedged in a corner took all 20 000 sweeps); Newton's
# method on De Saxcé's equation then finishes it quadratically where it can (2–8 steps from 200 sweeps on the
# sphere column of ``validation.piles``). Where neither settles, the fixed point on the slip term starts Newton
# again, and only then does Gauss–Seidel sweep on to MAX_PGS_SWEEPS.
PGS_WARM_SWEEPS = 200
MAX_NATURAL_NEWTON_STEPS = 20
MAX_FIXED_POINT_ROUNDS = 40


class FrictionError(CollisionError):
    """Coulomb's law could not be satisfied as asked."""


@dataclass(frozen=True)
class CoulombSolution:
    """A solution of Coulomb's law at K contacts, in the contact frames (n, t1, t2).

    impulse  : (K, 3) λ = (λ_n, λ_t1, λ_t2), N s, A's share (B gets −λ)
    velocity : (K, 3) v⁺ = v_free + W λ, m/s
    modes    : (K,) "apart" | "stick" | "slide"
    residual : De Saxcé misfit max_k |λ̄_k − P_K(λ̄_k − ũ_k)|, m/s (λ̄ = W_nn λ): 0 when the law holds
    method   : "active set" (the active set from the guessed modes settled) | "projected Gauss-Seidel" (its
               modes cycled: Gauss–Seidel found them, and the active set finished from those)
    rounds   : mode rounds of the active set that gave the answer (1: the guessed modes held; each further
               one corrected modes); 0 when the fallback's own answer is returned
    fallback : where the modes cycled, the fallback's stage that found them (``_fallback``): "Newton" (after
               Gauss–Seidel's first sweeps), "fixed point" (on the slip term, then Newton), or "Gauss-Seidel"
               (its sweeps to the cap); "" when the active set settled from the guessed modes
    """

    impulse: np.ndarray
    velocity: np.ndarray
    modes: tuple
    residual: float
    method: str
    rounds: int = 0
    fallback: str = ""


def project_cone(lam, mu):
    """P_K(λ) (..., 3): the nearest point of the cone |λ_t| ≤ μ λ_n to λ = (λ_n, λ_t1, λ_t2).

    Inside: λ.  In the polar cone (μ|λ_t| ≤ −λ_n): 0.  Else onto the cone's surface:
    λ_n' = (λ_n + μ|λ_t|)/(1 + μ²),  λ_t' = μ λ_n' λ_t/|λ_t|.
    """
    lam = np.asarray(lam, dtype=float)
    ln, lt = lam[..., 0], lam[..., 1:]
    s = np.linalg.norm(lt, axis=-1)
    out = np.array(lam)
    polar = mu * s <= -ln
    side = ~polar & (s > mu * ln)
    n_new = (ln + mu * s) / (1.0 + mu * mu)
    scale = np.where(s > 0.0, mu * n_new / np.where(s > 0.0, s, 1.0), 0.0)
    out[..., 0] = np.where(polar, 0.0, np.where(side, n_new, ln))
    out[..., 1:] = np.where(polar[..., None], 0.0, np.where(side[..., None], scale[..., None] * lt, lt))
    return out


def _project_one(ln, l1, l2, mu):
    """``project_cone`` of one impulse (λ_n, λ_t1, λ_t2) given as floats, with the same operations (Gauss–Seidel's
    inner loop, where an array call per contact cost most of the sweep). -> (3,) list"""
    s = math.sqrt(l1 * l1 + l2 * l2)
    if mu * s <= -ln:  # in the polar cone
        return [0.0, 0.0, 0.0]
    if s > mu * ln:  # onto the surface
        n_new = (ln + mu * s) / (1.0 + mu * mu)
        scale = mu * n_new / s if s > 0.0 else 0.0
        return [n_new, scale * l1, scale * l2]
    return [ln, l1, l2]


def coulomb_residual(W, lam, v, mu):
    """max_k |λ̄_k − P_K(λ̄_k − ũ_k)|, m/s: 0 exactly when (λ, v) satisfies Coulomb's law (De Saxcé).

    λ̄ = W_nn,k λ_k (the speed the contact's normal impulse alone gives it), ũ = v + μ|v_t| e_n.
    W (3K, 3K); lam, v (K, 3).
    """
    lam = np.asarray(lam, dtype=float).reshape(-1, 3)
    v = np.asarray(v, dtype=float).reshape(-1, 3)
    if len(lam) == 0:
        return 0.0
    w = np.diag(W)[0::3]
    lam_bar = w[:, None] * lam
    u = v.copy()
    u[:, 0] += mu * np.linalg.norm(v[:, 1:], axis=1)
    return float(np.max(np.linalg.norm(lam_bar - project_cone(lam_bar - u, mu), axis=1)))


def _solve_modes(W, v_free, mu, modes, slip):
    """λ (K, 3) and v⁺ (K, 3) for fixed modes, by minimum-norm least squares.

    stick k: unknowns λ_k (3), equations v_k⁺ = 0 (3);  slide k: unknown λ_n,k, λ_k = λ_n,k (1, −μ ŝ_k),
    equation v_n,k⁺ = 0;  apart k: λ_k = 0, no equation.
    """
    K = len(modes)
    cols, rows = [], []
    for k, m in enumerate(modes):
        if m == STICK:
            for d in range(3):
                col = np.zeros(3 * K)
                col[3 * k + d] = 1.0
                cols.append(col)
                rows.append(3 * k + d)
        elif m == SLIDE:
            col = np.zeros(3 * K)
            col[3 * k] = 1.0
            col[3 * k + 1:3 * k + 3] = -mu * slip[k]
            cols.append(col)
            rows.append(3 * k)
    lam = np.zeros(3 * K)
    B = np.array(cols).T if cols else np.zeros((3 * K, 0))  # (3K, m): unknowns → λ
    if cols:
        C = W[rows] @ B  # the equations' rows of W, on the unknowns
        x = np.linalg.lstsq(C, -v_free[rows], rcond=None)[0]
        lam = B @ x
    v = v_free + W @ lam
    return lam.reshape(K, 3), v.reshape(K, 3), B


def _slip_directions(W, v_free, mu, modes, slip, fixed, tol, w):
    """The sliding contacts' directions ŝ_k = v_t,k⁺/|v_t,k⁺| for the given modes, and the minimum-norm λ with them.

    For fixed directions, ``_solve_modes`` gives λ and v⁺; the directions must be those of the slips they make,
    a fixed point ŝ = v_t⁺(ŝ)/|v_t⁺(ŝ)|. It is found by Newton's method on the law's equations in λ,

        stick k:  v_k⁺ = 0;     slide k:  v_n,k⁺ = 0,   w_k (λ_t,k + μ λ_n,k v_t,k⁺/|v_t,k⁺|) = 0

    (v⁺ = v_free + W λ; the last has the derivative w_k (E_t,k + μ ŝ_k e_n,kᵀ + μ λ_n,k (I − ŝ_k ŝ_kᵀ) W_t,k/|v_t,k⁺|),
    E picking λ's components and W_t,k the contact's tangential rows of W), each step a minimum-norm least
    squares (the equations are singular where contacts share a load). After a step the directions of its
    slips are taken and λ solved again with them by ``_solve_modes``, so that λ is always the minimum-norm one
    of its directions; the step is halved while that does not bring the directions closer to their slips
    (and the plain step halfway towards them is taken where no half helps). Where the slips keep their way
    it ends at once, with no step; where friction turns the body it converges quadratically.

    A contact whose slip would stop or reverse keeps its ŝ meanwhile: that is a mode change, for the rules of
    ``_active_set``. (Where the slip is small against what the friction does to it, ŝ ↦ v_t⁺(ŝ)/|v_t⁺(ŝ)|
    repels and neither this nor the plain iteration finds it; the modes then cycle, and Gauss–Seidel finds
    them in ``solve_coulomb``.) Contacts in ``fixed`` keep ŝ.  -> (λ (K, 3), v⁺ (K, 3), B, ŝ (K, 2))
    """
    lam, v, B = _solve_modes(W, v_free, mu, modes, slip)
    sliding = [k for k, m in enumerate(modes) if m == SLIDE and mu > 0.0 and not fixed[k]]
    active = [k for k, m in enumerate(modes) if m != APART]
    at = {k: 3 * i for i, k in enumerate(active)}  # where contact k's impulse sits among the unknowns
    cols = (3 * np.array(active, dtype=int)[:, None] + np.arange(3)).reshape(-1)
    for _ in range(MAX_NEWTON_STEPS):
        turning = [k for k in sliding if _keeps_its_way(v[k, 1:], slip[k], tol)]
        change = _misalignment(v, slip, turning)
        if change <= TOL_SLIP_DIRECTION:
            break
        flat = lam.reshape(-1)
        F, J = [], []
        for k in active:
            if modes[k] == STICK:
                F.extend(v[k])
                J.extend(W[3 * k:3 * k + 3, cols])
                continue
            F.append(v[k, 0])
            J.append(W[3 * k, cols])
            s, speed = slip[k], np.linalg.norm(v[k, 1:])
            tangential = np.zeros((2, len(cols)))
            tangential[:, at[k] + 1:at[k] + 3] = np.eye(2)
            if k in turning and speed > 0.0:  # ŝ = v_t⁺/|v_t⁺| moves with λ
                s = v[k, 1:] / speed
                tangential += (mu * flat[3 * k] / speed) * (np.eye(2) - np.outer(s, s)) @ W[3 * k + 1:3 * k + 3, cols]
            tangential[:, at[k]] += mu * s
            F.extend(w[k] * (flat[3 * k + 1:3 * k + 3] + mu * flat[3 * k] * s))
            J.extend(w[k] * tangential)
        step = np.linalg.lstsq(np.array(J), -np.array(F), rcond=None)[0]
        for alpha in 0.5 ** np.arange(MAX_HALVINGS + 1):  # the full step, else halves of it, while it helps
            trial = flat.copy()
            trial[cols] += alpha * step
            v_trial = (v_free + W @ trial).reshape(-1, 3)
            new_slip = slip.copy()
            for k in turning:
                new_slip[k] = _unit(v_trial[k, 1:], slip[k])
            found = _solve_modes(W, v_free, mu, modes, new_slip)
            if _misalignment(found[1], new_slip, turning) < change:
                break
        else:  # no part of Newton's step helps: the plain step halfway towards the slips (it contracts)
            new_slip = slip.copy()
            for k in turning:
                new_slip[k] = _unit(slip[k] + _unit(v[k, 1:], slip[k]), slip[k])
            found = _solve_modes(W, v_free, mu, modes, new_slip)
        lam, v, B = found
        slip = new_slip
    return lam, v, B, slip


def _keeps_its_way(vt, s, tol):
    """A slip v_t⁺ that is not ~0 and keeps the sense of ŝ (one that stops or reverses is a mode change)."""
    return np.linalg.norm(vt) > tol and vt @ s > 0.0


def _misalignment(v, slip, contacts):
    """max over ``contacts`` of |v_t⁺/|v_t⁺| − ŝ| (2 where a slip is 0 or reverses): how far the directions are
    from their slips."""
    out = 0.0
    for k in contacts:
        speed = np.linalg.norm(v[k, 1:])
        out = max(out, 2.0 if speed == 0.0 or v[k, 1:] @ slip[k] <= 0.0 else
                  float(np.linalg.norm(v[k, 1:] / speed - slip[k])))
    return out


def _cone_violations(lam, modes, mu, w, tol):
    """Contacts whose impulse breaks its mode's bounds: λ_n < 0, or a sticking one outside the cone."""
    out = []
    for k, m in enumerate(modes):
        ln, lt = w[k] * lam[k, 0], w[k] * lam[k, 1:]
        if (m in (STICK, SLIDE) and ln < -tol) or (m == STICK and np.linalg.norm(lt) > mu * ln + tol):
            out.append(k)
    return out


def _redistribute(W, B, lam, modes, mu, w, tol):
    """Among the impulses that move the bodies alike, the least-norm one inside every cone, or None.

    Where contacts are statically indeterminate (four corners of a box face; a box on a box) the impulses
    λ + B N z, with N spanning the null space of W B, change no body's motion (W B z = 0 ⇔ M^(−½) Gᵀ B z = 0):
    they are the forces that cancel inside the rigid bodies, as a table's four legs may share its weight in
    any way. The minimum-norm λ of the least squares need not lie in the cones even when one of these does;
    this finds the one of least norm that does: with λ = B x and x = x₀ + N z (NᵀN = I),

        min ½ zᵀz + (Nᵀx₀)ᵀz   over   (μ λ̄_n,k, λ̄_t,k) in the second-order cone where k sticks,
                                      λ̄_n,k ≥ 0 where it slides            (λ̄ = W_nn λ, in m/s)

    a second-order cone program (strictly convex over a convex set: unique, and as symmetric as the
    contacts), solved by Clarabel's interior point (CLARABEL_TOL, in cones narrowed by CONE_MARGIN). None
    where it has no solution (or the solution breaks a cone by more than tol).
    """
    import clarabel
    from scipy import sparse

    WB = W @ B
    if WB.shape[1] == 0:
        return None
    _, S, Vt = np.linalg.svd(WB)
    rank = int(np.sum(S > S[0] * max(WB.shape) * np.finfo(float).eps)) if S.size and S[0] > 0 else 0
    N = Vt[rank:].T  # (m, n_null)
    if N.shape[1] == 0:
        return None
    x0 = np.linalg.lstsq(B, lam.reshape(-1), rcond=None)[0]
    scale = max(float(np.max(np.abs(x0))), 1e-300)
    x0 = x0 / scale
    K = len(modes)
    BN = (B @ N).reshape(K, 3, -1) * w[:, None, None]  # d(impulse in m/s)/dz, (K, 3, n_null)
    base = (B @ x0).reshape(K, 3) * w[:, None]

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = CLARABEL_TOL
    # the narrowed cones first; where only a share on a cone's surface fits (a load at the friction limit) they
    # leave none, and the true cones are solved, _cone_violations then judging the interior point's answer
    for margin in (CONE_MARGIN, 0.0):
        # Clarabel's form: A z + s = b, s in the cones: s = (μ' λ̄_n, λ̄_t) of a sticking contact, λ̄_n of a sliding one
        A, b, cones = [], [], []
        for k, m in enumerate(modes):
            if m == STICK and mu > 0.0:
                narrowed = np.array([mu * (1.0 - margin), 1.0, 1.0])
                A.append(-BN[k] * narrowed[:, None])
                b.append(base[k] * narrowed)
                cones.append(clarabel.SecondOrderConeT(3))
            elif m in (STICK, SLIDE):
                A.append(-BN[k, :1])
                b.append(base[k, :1])
                cones.append(clarabel.NonnegativeConeT(1))
        if not cones:
            return None
        found = clarabel.DefaultSolver(sparse.identity(N.shape[1], format="csc"), N.T @ x0,
                                       sparse.csc_matrix(np.vstack(A)), np.concatenate(b), cones, settings).solve()
        if found.status in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
            break
    else:
        return None
    new = (B @ (x0 + N @ np.asarray(found.x))).reshape(K, 3) * scale
    if _cone_violations(new, modes, mu, w, tol):
        return None
    return new


def _unit(t, fallback):
    s = np.linalg.norm(t)
    return t / s if s > 0.0 else fallback


def _active_set(W, v_free, mu, modes, slip, tol, fixed=None, redistribute=True):
    """Iterate modes until Coulomb's law holds (to tol, m/s); returns (λ, v, modes, rounds) or None if it does
    not settle within MAX_MODE_ROUNDS.

    fixed : (K,) bool or None: contacts that slide in their given direction whatever v⁺ (kinetic friction
    held on, used to find when a slip stops within a step).
    redistribute : where the impulses leave a cone, first look for an indeterminate share that fits
    (``_redistribute``; the switch ``[contact] redistribute``).
    """
    modes = list(modes)
    fixed = np.zeros(len(modes), bool) if fixed is None else np.asarray(fixed, bool)
    slip = np.array(slip, dtype=float)
    w = np.maximum(np.diag(W)[0::3], 1e-300)
    seen = set()
    for rounds in range(1, MAX_MODE_ROUNDS + 1):
        state = (tuple(modes), slip.tobytes())  # the round's input: modes and slip directions, to the bit
        if state in seen:  # it came back: the rounds cycle (Gauss–Seidel finds the modes, in solve_coulomb)
            return None
        seen.add(state)
        lam, v, B, slip = _slip_directions(W, v_free, mu, modes, slip, fixed, tol, w)
        if redistribute and _cone_violations(lam, modes, mu, w, tol):  # an indeterminate share may fit the cones
            shared = _redistribute(W, B, lam, modes, mu, w, tol)
            if shared is not None:
                lam = shared
                v = (v_free + W @ lam.reshape(-1)).reshape(-1, 3)
        changed = False
        for k, m in enumerate(modes):
            ln, lt, vn, vt = w[k] * lam[k, 0], w[k] * lam[k, 1:], v[k, 0], v[k, 1:]
            if fixed[k] and m == SLIDE and ln >= -tol:
                continue
            if m in (STICK, SLIDE) and ln < -tol:  # pulls: the contact opens
                modes[k], changed = APART, True
            elif m == STICK and np.linalg.norm(lt) > mu * ln + tol:  # outside the cone: it slides
                modes[k], changed = SLIDE, True
                slip[k] = _unit(-lt, slip[k])
            elif m == SLIDE and mu > 0.0 and (vt @ slip[k] < -tol or
                                              np.linalg.norm(vt - (vt @ slip[k]) * slip[k]) > tol):
                modes[k], changed = STICK, True  # the slip would reverse: it stops within the step, and sticks
            elif m == APART and vn < -tol:  # would penetrate: it is in contact
                modes[k], changed = (SLIDE if mu == 0.0 else STICK), True
        if not changed:
            return lam, v, tuple(modes), rounds
    return None


def _projected_gauss_seidel(W, v_free, mu, lam, tol, sweeps=MAX_PGS_SWEEPS):
    """Block projected Gauss–Seidel on the cone: λ_k ← P_K(λ_k − ρ_k ũ_k), ρ_k = 1/λ_max(W_kk), sweep by sweep,
    from λ, until ``coulomb_residual`` ≤ tol (checked every 10 sweeps) or for ``sweeps`` sweeps."""
    K = len(lam)
    lam = np.array(lam, dtype=float).reshape(K, 3)
    rho = np.array([1.0 / max(np.max(np.linalg.eigvalsh(W[3 * k:3 * k + 3, 3 * k:3 * k + 3])), 1e-300)
                    for k in range(K)])
    flat = lam.reshape(-1)
    for sweep in range(sweeps):
        for k in range(K):
            vk = v_free[3 * k:3 * k + 3] + W[3 * k:3 * k + 3] @ flat
            u0 = float(vk[0] + mu * np.linalg.norm(vk[1:]))
            r, (f0, f1, f2), (_, u1, u2) = rho[k], flat[3 * k:3 * k + 3].tolist(), vk.tolist()
            flat[3 * k:3 * k + 3] = _project_one(f0 - r * u0, f1 - r * u1, f2 - r * u2, mu)
        if sweep % 10 == 9:
            v = (v_free + W @ flat).reshape(K, 3)
            if coulomb_residual(W, flat, v, mu) <= tol:
                break
    return flat.reshape(K, 3), (v_free + W @ flat).reshape(K, 3)


def _fallback(W, v_free, mu, tol):
    """λ (K, 3) and v⁺ (K, 3) where the active set's modes cycle, and the stage that found them.

    Gauss–Seidel's first PGS_WARM_SWEEPS sweeps, then Newton's method on De Saxcé's equation
    (``_natural_map_newton``); where that does not reach tol (m/s), the fixed point on the slip term
    (``_slip_term_fixed_point``) and Newton from it; where neither does, Gauss–Seidel sweeps on from its own
    answer to MAX_PGS_SWEEPS in all, and its answer is returned with its residual, as before these stages.
    -> (λ, v⁺, "Newton" | "fixed point" | "Gauss-Seidel")"""
    K = len(v_free) // 3
    lam, v = _projected_gauss_seidel(W, v_free, mu, np.zeros((K, 3)), tol, PGS_WARM_SWEEPS)
    if coulomb_residual(W, lam, v, mu) <= tol:
        return lam, v, "Gauss-Seidel"
    for stage, start in (("Newton", lambda: lam), ("fixed point", lambda: _slip_term_fixed_point(W, v_free, mu))):
        begin = start()
        found = None if begin is None else _natural_map_newton(W, v_free, mu, begin, tol)
        if found is not None:
            return (*found, stage)
    lam, v = _projected_gauss_seidel(W, v_free, mu, lam, tol, MAX_PGS_SWEEPS - PGS_WARM_SWEEPS)
    return lam, v, "Gauss-Seidel"


def _cone_projection(y, mu):
    """P_K(y) (3,) and its derivative dP/dy (3, 3) at y = (y_n, y_t1, y_t2) (``project_cone``'s three cases;
    on the surface, with ŷ = y_t/|y_t| and c = 1/(1 + μ²), P = a (1, μ ŷ), a = c (y_n + μ|y_t|))."""
    yn, s = y[0], math.hypot(y[1], y[2])
    if s <= mu * yn:  # inside
        return y.copy(), np.eye(3)
    if mu * s <= -yn:  # in the polar cone
        return np.zeros(3), np.zeros((3, 3))
    c, e = 1.0 / (1.0 + mu * mu), y[1:] / s
    a = c * (yn + mu * s)
    D = np.empty((3, 3))
    D[0, 0], D[0, 1:], D[1:, 0] = c, mu * c * e, mu * c * e
    D[1:, 1:] = mu * mu * c * np.outer(e, e) + (mu * a / s) * (np.eye(2) - np.outer(e, e))
    return np.concatenate([[a], mu * a * e]), D


def _natural_map(W, v_free, mu, lam, w, derivative, still=0.0):
    """De Saxcé's equation in λ, F_k = λ_k − P_K(λ_k − ũ_k/w_k) with ũ = v⁺ + μ|v_t⁺| e_n (zero exactly where the
    law holds; w_k |F_k| is ``coulomb_residual``'s misfit), weighted by w, and its derivative if asked (the |v_t|
    term's taken as 0 where |v_t| ≤ still, m/s: the direction of a slip at round-off is noise, not a way).
    -> (w F (3K,), d(w F)/dλ (3K, 3K) or None)"""
    K = len(w)
    v = v_free + W @ lam
    F = np.empty(3 * K)
    J = np.zeros((3 * K, 3 * K)) if derivative else None
    for k in range(K):
        rows = slice(3 * k, 3 * k + 3)
        vk = v[rows]
        slip = math.hypot(vk[1], vk[2])
        u = vk.copy()
        u[0] += mu * slip
        p, D = _cone_projection(lam[rows] - u / w[k], mu)
        F[rows] = w[k] * (lam[rows] - p)
        if derivative:  # dũ/dλ = W_k + μ e_n (v_t/|v_t|)ᵀ W_t,k
            dU = W[rows].copy()
            if slip > still:
                dU[0] += mu * (vk[1] * W[3 * k + 1] + vk[2] * W[3 * k + 2]) / slip
            J[rows] = D @ dU  # d(w F_k)/dλ = w (E_k − D E_k) + D dũ_k/dλ
            J[rows, rows] += w[k] * (np.eye(3) - D)
    return F, J


def _levenberg_marquardt(JtJ, JtF, nu):
    """Levenberg–Marquardt's step δ of (JᵀJ + νI) δ = −JᵀF, or None where that matrix is singular to the
    factorisation (a ν below the round-off of JᵀJ, whose null space is that of J where contacts share a load:
    the 18-box pile's landing raised LinAlgError here at t = 0.1 s): no step at this ν, the next, larger ν is
    tried."""
    try:
        return np.linalg.solve(JtJ + nu * np.eye(len(JtF)), -JtF)
    except np.linalg.LinAlgError:
        return None


def _natural_map_newton(W, v_free, mu, lam, tol):
    """Newton's method on De Saxcé's equation from λ (K, 3); (λ, v⁺) once ``coulomb_residual`` ≤ tol, None if
    MAX_NATURAL_NEWTON_STEPS run out or no step lowers the misfit Σ w²|F|².

    Each step is the minimum-norm least squares of the linearised equation (singular where contacts share a
    load), taken whole or halved (MAX_HALVINGS) where that lowers the misfit by Armijo's rule; where no half
    does (a step across one of the cone's kinks, where the piecewise derivative of ``_cone_projection`` holds
    on one side only), Levenberg–Marquardt's shorter step (JᵀJ + νI) δ = −JᵀF, ν raised tenfold from the misfit
    until it helps. A semismooth Newton method: quadratic near a solution off the kinks."""
    K = len(lam)
    w = np.maximum(np.diag(W)[0::3], 1e-300)
    lam = np.array(lam, dtype=float).reshape(-1)
    F, J = _natural_map(W, v_free, mu, lam, w, True, tol)
    for _ in range(MAX_NATURAL_NEWTON_STEPS + 1):
        if np.max(np.linalg.norm(F.reshape(K, 3), axis=1)) <= tol:  # w_k |F_k| is coulomb_residual's misfit
            return lam.reshape(K, 3), (v_free + W @ lam).reshape(K, 3)
        merit = F @ F
        newton = np.linalg.lstsq(J, -F, rcond=None)[0]
        JtJ, JtF = J.T @ J, J.T @ F
        tries = [(0.5 ** k, newton) for k in range(MAX_HALVINGS + 1)]
        tries += [(1.0, lambda nu=nu: _levenberg_marquardt(JtJ, JtF, nu))
                  for nu in math.sqrt(merit) * 10.0 ** np.arange(-2, 10)]
        for alpha, step in tries:
            step = step() if callable(step) else step
            if step is None:
                continue
            trial = lam + alpha * step
            F_trial = _natural_map(W, v_free, mu, trial, w, False)[0]
            if F_trial @ F_trial <= (1.0 - 1e-4 * alpha) * merit:
                break
        else:
            return None
        lam = trial
        F, J = _natural_map(W, v_free, mu, lam, w, True, tol)
    return None


def _slip_term_fixed_point(W, v_free, mu):
    """λ (K, 3) from the fixed point on De Saxcé's slip term (Cadoux's method): with s = μ|v_t⁺| e_n held from
    the last λ, the law is the optimality condition of the convex cone program

        min ½ λᵀWλ + λᵀ(v_free + s)   over λ_k in K_μ

    (its multiplier is ũ = v⁺ + s in the dual cone, complementary to λ), solved by Clarabel; s is then updated,
    MAX_FIXED_POINT_ROUNDS times or until λ stops changing. A start for Newton, not an answer: the interior
    point leaves its own tolerance in λ. None where a round's cone program is not solved."""
    import clarabel
    from scipy import sparse

    K = len(v_free) // 3
    scale = max(float(np.max(np.abs(v_free))), 1e-300)
    P = sparse.triu(sparse.csc_matrix(W)).tocsc()
    A = -sparse.block_diag([np.diag([mu, 1.0, 1.0])] * K, format="csc")  # (μ λ_n, λ_t) in the second-order cone
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = CLARABEL_TOL
    lam = np.zeros(3 * K)
    for _ in range(MAX_FIXED_POINT_ROUNDS):
        v = (v_free + W @ lam).reshape(K, 3)
        shift = np.zeros((K, 3))
        shift[:, 0] = mu * np.hypot(v[:, 1], v[:, 2])
        found = clarabel.DefaultSolver(P, (v_free + shift.reshape(-1)) / scale, A, np.zeros(3 * K),
                                       [clarabel.SecondOrderConeT(3)] * K, settings).solve()
        if found.status not in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
            return None  # no start: the fallback goes on to Gauss–Seidel's sweeps
        new = scale * np.asarray(found.x)
        done = np.max(np.abs(new - lam)) <= 1e-10 * max(float(np.max(np.abs(new))), 1e-300)
        lam = new
        if done:
            break
    return lam.reshape(K, 3)


def _modes_of(lam, v, mu, tol, w):
    """The modes a (near-)solution shows: apart where λ_n ≈ 0, sliding on the cone's surface, else sticking."""
    modes, slip = [], np.zeros((len(lam), 2))
    for k in range(len(lam)):
        ln, lt = w[k] * lam[k, 0], w[k] * lam[k, 1:]
        if ln <= tol:
            modes.append(APART)
        elif mu > 0.0 and np.linalg.norm(lt) >= mu * ln - tol and np.linalg.norm(v[k, 1:]) > tol:
            modes.append(SLIDE)
            slip[k] = v[k, 1:] / np.linalg.norm(v[k, 1:])
        elif mu == 0.0:
            modes.append(SLIDE)
        else:
            modes.append(STICK)
    return modes, slip


def solve_coulomb(W, v_free, mu, slip_before=None, keep_sliding=None, redistribute=True, gauss_seidel=True,
                  scale=None):
    """A solution of Coulomb's law v⁺ = v_free + W λ at K contacts (module docstring).

    W : (3K, 3K) Delassus matrix;  v_free : (3K,) or (K, 3) contact velocities without contact impulses, m/s;
    mu : friction coefficient ≥ 0;  slip_before : (K, 2) tangential velocities before the step (m/s), to
    guess the modes (sliding where they are not ~0), or None (guess: sticking);  keep_sliding : (K,) bool or
    None: contacts that slide in the direction of slip_before throughout (kinetic friction held on).
    redistribute, gauss_seidel : the switches of the same names in [contact] (``_active_set``; the fallback
    to projected Gauss–Seidel when the modes cycle: off, that is a FrictionError).  scale : m/s, the speed
    the mode tolerances are relative to (default max |v_free|; an island solved alone passes its problem's).
    -> CoulombSolution
    """
    W = np.asarray(W, dtype=float)
    v_free = np.asarray(v_free, dtype=float).reshape(-1)
    K = len(v_free) // 3
    if K == 0:
        return CoulombSolution(np.zeros((0, 3)), np.zeros((0, 3)), (), 0.0, "active set", 0)
    scale = max(float(np.max(np.abs(v_free))), 1e-300) if scale is None else scale
    tol = TOL_MODE * scale
    guess = np.zeros((K, 2)) if slip_before is None else np.asarray(slip_before, dtype=float).reshape(K, 2)
    modes, slip = [], np.zeros((K, 2))
    for k in range(K):
        s = np.linalg.norm(guess[k])
        if mu == 0.0:
            modes.append(SLIDE)  # no friction: the tangents are free
        elif s > tol:
            modes.append(SLIDE)
            slip[k] = guess[k] / s
        else:
            modes.append(STICK)
    if keep_sliding is not None:
        keep_sliding = np.asarray(keep_sliding, bool)
        for k in np.flatnonzero(keep_sliding):
            modes[k], slip[k] = SLIDE, _unit(guess[k], np.array([1.0, 0.0]))
    found = _active_set(W, v_free, mu, modes, slip, tol, keep_sliding, redistribute)
    method = "active set"
    if found is None and keep_sliding is None and not gauss_seidel:
        raise FrictionError(f"Coulomb's law at {K} contacts: the active set's modes cycle, and the fallback that "
                            "would find them ([contact] gauss_seidel) is off")
    stage = ""
    if found is None and keep_sliding is None:  # modes cycled: let the fallback find them, then finish exactly from those
        lam0, v0, stage = _fallback(W, v_free, mu, TOL_PGS * scale)
        w = np.maximum(np.diag(W)[0::3], 1e-300)
        modes, slip = _modes_of(lam0, v0, mu, 1e3 * tol, w)
        found = _active_set(W, v_free, mu, modes, slip, tol, redistribute=redistribute)
        if found is None:
            found = (lam0, v0, tuple(_modes_of(lam0, v0, mu, tol, w)[0]), 0)
        method = "projected Gauss-Seidel"
    if found is None:
        raise FrictionError(f"Coulomb's law at {K} contacts: no consistent modes with kinetic friction held on")
    lam, v, modes, rounds = found
    return CoulombSolution(lam, v, modes, coulomb_residual(W, lam, v, mu), method, rounds, stage)


def world_impulses(contacts, lam, frames=None):
    """The impulse vectors A receives at each contact, (K, 3) world: λ_n n + λ_t1 t1 + λ_t2 t2."""
    frames = contact_frames(contacts) if frames is None else frames
    return np.einsum("kd,kdi->ki", np.asarray(lam, dtype=float).reshape(-1, 3), frames)


@dataclass(frozen=True)
class ContactProblem:
    """Coulomb's law at K contacts of a state, set up: frames (K, 3, 3), G (K, 3, N, 6), W (3K, 3K), and the
    island of each contact (K,) (``contact_space.islands``: W is block diagonal in them, so each is solved
    on its own, at the cost of the islands rather than of their product)."""

    contacts: tuple
    frames: np.ndarray
    G: np.ndarray
    W: np.ndarray
    mu: float
    redistribute: bool = True  # the switches of [contact] (``solve_coulomb``)
    gauss_seidel: bool = True
    island: np.ndarray = None

    @classmethod
    def of(cls, model, state, contacts, mu, redistribute=True, gauss_seidel=True):
        frames = contact_frames(contacts)
        G = frame_jacobian(state, contacts, model.n, frames)
        island = islands(model, contacts) if len(contacts) else np.zeros(0, dtype=int)
        return cls(tuple(contacts), frames, G, delassus(model, state, G), float(mu), redistribute, gauss_seidel,
                   island)

    def velocities(self, u):
        """Contact-frame velocities (K, 3) of body velocities u (N, 6)."""
        return np.einsum("kdij,ij->kd", self.G, u)

    def solve(self, u_free, u_before=None, keep_sliding=None, closing=None):
        """Coulomb's law for body velocities u_free (N, 6) before the contact impulses; u_before (N, 6): the
        velocities at the start of the step, whose slip guesses the modes (default u_free); closing (K,) m/s
        or None: the law is solved for v⁺ + c, c the contact velocities of a motion of the bodies nearest to
        normal speeds `closing` that approaches no contact faster than its own closing speed (a loaded contact
        with a gap d approaches at d/h and closes it over the step; ``_closing_shift``).
        -> CoulombSolution, its velocity the true v⁺"""
        v_free = self.velocities(u_free)
        before = v_free if u_before is None else self.velocities(u_before)
        groups = [np.flatnonzero(self.island == g) for g in np.unique(self.island)]
        if len(groups) <= 1:  # one island: the whole problem
            return self._solve_island(self.W, v_free, before, keep_sliding, closing, None)
        scale = max(float(np.max(np.abs(v_free))), 1e-300)  # the tolerances of the whole problem, for each part
        K = len(v_free)
        lam, velocity, modes = np.zeros((K, 3)), np.zeros((K, 3)), [None] * K
        residual, methods, rounds, stages = 0.0, set(), 0, set()
        for k in groups:
            rows = (3 * k[:, None] + np.arange(3)).reshape(-1)
            part = self._solve_island(self.W[np.ix_(rows, rows)], v_free[k], before[k],
                                      None if keep_sliding is None else np.asarray(keep_sliding, bool)[k],
                                      None if closing is None else np.asarray(closing, dtype=float)[k], scale)
            lam[k], velocity[k] = part.impulse, part.velocity
            for j, m in zip(k, part.modes):
                modes[j] = m
            residual, rounds = max(residual, part.residual), max(rounds, part.rounds)
            methods.add(part.method)
            stages.add(part.fallback)
        method = "projected Gauss-Seidel" if "projected Gauss-Seidel" in methods else "active set"
        stage = next((s for s in ("Gauss-Seidel", "fixed point", "Newton") if s in stages), "")  # the costliest
        return CoulombSolution(lam, velocity, tuple(modes), residual, method, rounds, stage)

    def _solve_island(self, W, v_free, before, keep_sliding, closing, scale):
        if closing is None:
            return solve_coulomb(W, v_free, self.mu, before[:, 1:], keep_sliding, self.redistribute,
                                 self.gauss_seidel, scale)
        shift = _closing_shift(W, np.asarray(closing, dtype=float))
        sol = solve_coulomb(W, v_free + shift, self.mu, before[:, 1:], keep_sliding, self.redistribute,
                            self.gauss_seidel, scale)
        return CoulombSolution(sol.impulse, sol.velocity - shift, sol.modes, sol.residual, sol.method, sol.rounds,
                               sol.fallback)

    def impulses(self, lam):
        """World impulse vectors (K, 3) of contact-frame impulses λ (K, 3)."""
        return world_impulses(self.contacts, lam, self.frames)


def _closing_shift(W, closing):
    """c (K, 3): the contact velocities of a motion of the bodies (c = W y: then the law for v⁺ + c is as
    solvable as for v⁺) nearest to the closing speeds t = (closing_k, 0, 0), with no contact approached faster
    than its own: 0 ≤ c_n,k ≤ closing_k,

        min ½ |W y − t|²   over   0 ≤ (W y)_n,k ≤ closing_k

    a convex quadratic program (unique c): the nearest motion itself, c = W W⁺ t by least squares, where it keeps
    the bounds (to TOL_MODE of the closing speeds), else solved by Clarabel (CLARABEL_TOL). The law then holds for
    ṽ = v⁺ + c: a loaded contact with a gap closes it at c_n (its closing speed where a rigid motion can give
    it), and no contact is pushed in by another's closing (the nearest motion alone, c = W W⁺ t, hands part of
    one contact's closing to the others where contacts share a load: a sphere wedged in a column was driven
    4.7e-6 m into a wall whose gap was 9e-7 m) nor pulled apart (c_n < 0 would make it leave: energy).
    Where nothing closes, 0."""
    K = len(closing)
    if not np.any(closing > 0.0):
        return np.zeros((K, 3))
    target = np.zeros((K, 3))
    target[:, 0] = closing
    nearest = (W @ np.linalg.lstsq(W, target.reshape(-1), rcond=None)[0]).reshape(K, 3)  # W W⁺ t
    slack = TOL_MODE * float(np.max(closing))
    if np.all(nearest[:, 0] >= -slack) and np.all(nearest[:, 0] <= closing + slack):  # within the bounds already
        return nearest
    import clarabel
    from scipy import sparse

    unit = float(np.max(closing))
    target = target.reshape(-1) / unit
    Wn = W[0::3]  # (K, 3K): the normal rows
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = CLARABEL_TOL
    P = sparse.triu(sparse.csc_matrix(W.T @ W)).tocsc()
    A = sparse.csc_matrix(np.vstack([-Wn, Wn]))
    b = np.concatenate([np.zeros(K), closing / unit])
    found = clarabel.DefaultSolver(P, -(W.T @ target), A, b, [clarabel.NonnegativeConeT(2 * K)], settings).solve()
    if found.status not in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        return np.zeros((K, 3))  # (y = 0 is feasible: never expected) no closing rather than an unbounded one
    c = (W @ np.asarray(found.x)).reshape(K, 3) * unit
    c[:, 0] = np.clip(c[:, 0], 0.0, closing)  # the interior point's round-off off its bounds
    return c


def contact_impulses(model, state, contacts, u_free, mu, u_before=None, redistribute=True, gauss_seidel=True):
    """Coulomb's law at the contacts for body velocities u_free (N, 6) without contact impulses.

    u_before : (N, 6) the velocities at the start of the step, whose slip guesses the modes (default u_free).
    redistribute, gauss_seidel : the switches of [contact] (``solve_coulomb``).
    -> (CoulombSolution, world impulse vectors (K, 3))
    """
    problem = ContactProblem.of(model, state, contacts, mu, redistribute, gauss_seidel)
    sol = problem.solve(u_free, u_before)
    return sol, problem.impulses(sol.impulse)


def restitution_friction(W, v1, lam_n, mu, start=None):
    """The restitution phase's friction: λ_t (K, 2) of maximal dissipation with the normal impulses fixed.

    With λ_n fixed, Coulomb's friction is the minimiser of the kinetic energy after the phase,
        min ½ λᵀWλ + λᵀv₁  over |λ_t,k| ≤ μ λ_n,k                      (a convex problem: unique v_t⁺)
    whose optimality conditions are exactly the law's tangential half: v_t⁺ = 0 inside the disc (sticking),
    λ_t = −μ λ_n v_t⁺/|v_t⁺| on its rim (sliding). Solved by block Gauss–Seidel over the contacts (each
    block the exact minimiser over its disc, by the disc's projection of the Newton point if it lies inside,
    else by a one-dimensional search on the rim's multiplier), warm-started from ``start``.
    W (3K, 3K); v1 (3K,) contact velocities before the phase; lam_n (K,) fixed normal impulses.
    """
    from scipy.optimize import brentq

    K = len(lam_n)
    lt = np.zeros((K, 2)) if start is None else np.array(start, dtype=float).reshape(K, 2)
    Wr = W.reshape(K, 3, K, 3)
    lam = np.zeros((K, 3))
    lam[:, 0] = lam_n
    lam[:, 1:] = lt
    scale = max(float(np.max(np.abs(v1))), 1e-300)
    for _ in range(MAX_RESTITUTION_SWEEPS):
        biggest = 0.0
        for k in range(K):
            radius = float(mu * lam_n[k])
            A = Wr[k, 1:, k, 1:]  # (2, 2) the block's tangential mobility
            # the tangential velocity without this block's friction
            b = v1[3 * k + 1:3 * k + 3] + W[3 * k + 1:3 * k + 3] @ lam.reshape(-1) - A @ lam[k, 1:]
            if radius <= 0.0:
                new = np.zeros(2)
            else:
                free = -np.linalg.solve(A, b)  # sticking: A x + b = 0
                if np.linalg.norm(free) <= radius:
                    new = free
                else:  # on the rim: (A + κ I) x = −b with |x| = radius, κ > 0; with A = Q diag(a) Qᵀ and
                    # c = −Qᵀb, x(κ) = Q (c / (a + κ)), so |x(κ)| − radius is a sum of two terms (no solve)
                    a, Q = np.linalg.eigh(A)
                    c = -(Q.T @ b)
                    (a0, a1), (c0, c1) = a.tolist(), c.tolist()

                    def rim(kappa):
                        return math.hypot(c0 / (a0 + kappa), c1 / (a1 + kappa)) - radius
                    # a disc ~1e-300 of the velocity it would stop (ε or λ_n at the bottom of the doubles): no
                    # friction, where the doubling below would overflow to κ = inf
                    if not math.hypot(c0, c1) / radius < RIM_RANGE:
                        new = np.zeros(2)
                    elif rim(0.0) <= 0.0:  # the Newton point lies on the rim to round-off (the two solves disagree)
                        new = free * min(1.0, radius / np.linalg.norm(free))
                    else:  # |x(κ)| < |c|/κ: the doubling ends by κ = 2|c|/radius
                        hi = 1.0
                        while rim(hi) > 0.0:
                            hi *= 2.0
                        kappa = brentq(rim, 0.0, hi, xtol=1e-16 * hi, rtol=4 * np.finfo(float).eps)
                        new = Q @ (c / (a + kappa))
            biggest = max(biggest, float(np.max(np.abs(A @ (new - lam[k, 1:])))))
            lam[k, 1:] = new
        if biggest <= TOL_RESTITUTION * scale:  # the sweep changed no tangential velocity beyond round-off
            break
    return lam[:, 1:]


def impact_impulse(model, state, contacts, mu, restitution, redistribute=True, gauss_seidel=True):
    """The impact law with friction (module docstring): compression λ_c by Coulomb's law for v_free = G u⁻,
    then restitution with the normal impulses ε λ_n,c and Coulomb's friction (``restitution_friction``).

    redistribute, gauss_seidel : the switches of [contact] (``solve_coulomb``), for the compression.
    -> (λ (K, 3) in the contact frames, world impulse vectors (K, 3), residual of the compression, m/s)
    """
    problem = ContactProblem.of(model, state, contacts, mu, redistribute, gauss_seidel)
    sol = problem.solve(body_velocities(model, state))
    lam = sol.impulse.copy()
    if restitution > 0.0:
        v1 = (problem.velocities(body_velocities(model, state)) + (problem.W @ sol.impulse.reshape(-1)).reshape(-1, 3))
        rest_n = restitution * sol.impulse[:, 0]
        rest_t = restitution_friction(problem.W, v1.reshape(-1), rest_n, mu, start=restitution * sol.impulse[:, 1:])
        lam[:, 0] += rest_n
        lam[:, 1:] += rest_t
    return lam, problem.impulses(lam), sol.residual
