"""Several contacts at one instant: steps 4–6 of the slides for all of them together, and resting contact.

``impulse.py`` has the slide's impulse for one contact. When a box lands flat on four corners, or a sphere
touches two others, the contacts must be resolved together: one after another, the result depends on their
order (a box landing flat is spun by the first corner treated).

Notation for K contacts among N bodies (``contact_space.py``, which holds the contact set, the Jacobian,
the mass matrices, wrenches and islands that this file and ``friction.py`` share): body velocities
u = (v, ω) per body, the generalised mass M = diag(m I, J); the normal relative velocity of contact k is a
row of the contact Jacobian G (K × 6N):

    v_rel,k = n·(v_a + ω_a × r_a − v_b − ω_b × r_b) = (G u)_k,
    G_k = [ nᵀ, (r_a × n)ᵀ ]  at body a,   [ −nᵀ, −(r_b × n)ᵀ ]  at body b

and normal impulses λ (K,) ≥ 0 change the velocities by Δu = M⁻¹ Gᵀ λ, so that v_rel⁺ = v_rel⁻ + W λ with
W = G M⁻¹ Gᵀ (for one contact W = wa + wb, the slide's denominator).

The simultaneous Newton law: find λ ≥ 0 with

    v_rel⁺ + ε v_rel⁻ ≥ 0,   λ ≥ 0,   λₖ (v_rel⁺ + ε v_rel⁻)ₖ = 0                   (an LCP)

(every contact ends at least as separating as the slide's law asks, and pushes only where it must). It is
the optimality condition of  min ½ λᵀWλ + (1 + ε) λᵀ v_rel⁻  over λ ≥ 0, and with A = M^(−½) Gᵀ that is the
non-negative least-squares problem

    min_{λ ≥ 0} | A λ − b |,   b = −(1 + ε) M^(½) u⁻        (|Aλ − b| = |M^(½) (u⁺ + ε u⁻)|)

solved exactly by the bounded-variable active-set method BVLS (``scipy.optimize.lsq_linear``, finite,
to round-off). (``scipy.optimize.nnls`` was tried first: since SciPy 1.12 it returns non-optimal points
with a wrong residual on rank-deficient problems such as a rack of touching balls, scipy issue #25389;
``tests/test_response.py`` keeps that case.) Consequences, each proven in the docs and
tested: u⁺ is unique (λ need not be: four coplanar corners), so the result depends neither on the order of
the contacts nor of the bodies, and a symmetric impact gives a symmetric result; the impulses are internal,
so total p and L about any fixed point are conserved; and the kinetic energy changes by

    ΔT = ½ (1 − ε) λᵀ v_rel⁻ ≤ 0          (λᵀWλ = −(1 + ε) λᵀ v_rel⁻ at the optimum, and λᵀWλ ≥ 0)

so it never increases for ε ≤ 1 and is conserved for ε = 1. For one contact it is the slide's impulse.

Impact in rounds. One LCP over all touching contacts would move touching bodies off together (three equal
balls in a row, ε = 1: −v/3, 2v/3, 2v/3; the cradle's answer is 0, 0, v). Here an impact is resolved in
rounds: the first takes the approaching contacts (v_rel < −v_rest); each later round adds the contacts
that the previous rounds left approaching and solves again over all contacts taken so far; it stops when no
touching contact approaches. Each round is the LCP above, so each keeps momentum, dissipates (or, for
ε = 1, conserves) energy, and is symmetric. This is the limit of pairwise impacts with vanishing gaps, in
the order in which contacts start to approach. One loop (``rounds``) runs them for either law, chosen once
per impact: Newton's above (``NewtonLaw``), or with friction Poisson's and Coulomb's
(``PoissonCoulombLaw``, ``friction.impact_impulse``).

Resting contact (frictionless, velocity level in the manner of Stewart–Trinkle and Anitescu–Potra): over a
step of h with smooth forces F, the contacts that rest get the impulses λ ≥ 0 of the same LCP with ε = 0
for the velocity u* = u + h M⁻¹F they would have at the end of the step:

    G u⁺ ≥ 0,  λ ≥ 0,  λᵀ G u⁺ = 0,      u⁺ = u* + M⁻¹Gᵀλ

A penetration the integrator leaves (a body pivoting on an edge turns by O(h²) off its arc) is removed by
moving the positions, not the velocities (``separating_displacement``).

The contact force over the step is λ/h (a constant force and torque on each body, added to the smooth
forces), so a body on the ground is held by exactly its weight and neither sinks nor lifts; the force is
zero where the contact opens (complementarity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from ..algebra import mat_vec
from ..state import inverse_inertia_world
from .contact_space import (
    ContactPoint,
    ContactSet,
    body_velocities,
    contact_jacobian,
    islands,
    jacobian,
    mass_roots,
    normal_speeds,
    relative_velocities,
    vector_wrench,
    wrench_of,
)
from .friction import impact_impulse
from .impulse import COLLIDING, apply_impulse, classify, effective_inverse_mass, impulse_magnitude

from . import CollisionError

__all__ = [
    "ContactPoint",
    "ContactSet",
    "islands",
    "body_velocities",
    "contact_jacobian",
    "relative_velocities",
    "solve_normal_lcp",
    "impact_rounds",
    "rounds",
    "NewtonLaw",
    "PoissonCoulombLaw",
    "resting_impulses",
    "separating_displacement",
    "wrench_of",
    "vector_wrench",
    "ImpactResult",
    "MAX_ROUNDS_PER_CONTACT",
    "ResponseError",
]

# BVLS stops when the optimality (KKT) conditions hold to this relative tolerance: round-off, so that
# v_rel⁺ = −ε v_rel⁻ holds to ~1e-15 of the speeds.
TOL_BVLS = 1e-15
# A minimum-norm λ below zero by less than this fraction of its largest entry is round-off of a zero (the
# pseudo-inverse's error is ~1e-16 of the largest times the conditioning): it is clipped, not sent to BVLS,
# which would pick a vertex of a degenerate problem (three coincident contacts: one takes all) instead of
# the symmetric minimum-norm share.
TOL_MIN_NORM_ZERO = 1e-12
# A contact approaching slower than this fraction of the impact's largest |v_rel⁻| is at round-off.
TOL_ROUND_SPEED = 1e-12
# Rounds of one impact: each round adds at least one contact, or ends; a contact may come back after it
# separated (a ball bouncing between a wall and another ball), so allow several visits per contact.
MAX_ROUNDS_PER_CONTACT = 20


class ResponseError(CollisionError):
    """An impact that did not settle within the allowed number of rounds."""


def solve_normal_lcp(model, state, contacts, u_minus, restitution, target=None):
    """λ (K,) ≥ 0 and u⁺ (N, 6) of the LCP  G u⁺ + ε G u⁻ ≥ t,  λ ⊥ (G u⁺ + ε G u⁻ − t),  u⁺ = u⁻ + M⁻¹Gᵀλ.

    u_minus : (N, 6) body velocities before;  restitution : ε;  target : (K,) t ≥ 0 or None (0).
    Solved island by island (``islands``): an island of one contact by the slide's own functions
    (``impulse.effective_inverse_mass``, ``impulse_magnitude``, ``apply_impulse``, broadcast over them),

        λ = max(0, (t − (1 + ε) v_rel⁻) / W),   W = wa + wb   (the slide's impulse, with the target),

    a larger one as min |Aλ − b| over λ ≥ 0 (BVLS) with A = M^(−½)Gᵀ, b = −M^(½)((1 + ε) u⁻ − u_t), where
    u_t = M⁻¹Gᵀ W⁺ t is the least-kinetic-energy velocity change with G u_t = t (exact when t is a rigid
    motion's, as penetration depths of one body are). Returns (λ, u⁺, residual), the residual being the
    complementarity error max_k |min(λ_k W_kk, w_k)| of the solution in m/s (λ_k W_kk: the speed contact k's
    impulse alone gives it), w = G u⁺ + ε G u⁻ − t.
    """
    contacts = ContactSet.of(contacts)
    K = len(contacts)
    u_minus = np.asarray(u_minus, dtype=float)
    u_plus = u_minus.copy()
    lam = np.zeros(K)
    if K == 0:
        return lam, u_plus, 0.0
    target = np.zeros(K) if target is None else np.asarray(target, dtype=float)
    island = islands(model, contacts)
    taken = island >= 0
    size = np.bincount(island[taken])
    single = taken & (size[np.where(taken, island, 0)] == 1)
    residual = 0.0
    if np.any(single):
        k = np.flatnonzero(single)
        lam[k], res = _solve_one_each(model, state, contacts[k], u_minus, u_plus, restitution, target[k])
        residual = max(residual, res)
    shared = np.flatnonzero(taken & ~single)
    order = shared[np.argsort(island[shared], kind="stable")]
    groups = {}  # islands of the same shape (contacts, moving bodies) are solved as one stack
    for k in np.split(order, np.flatnonzero(np.diff(island[order])) + 1) if len(order) else ():
        bodies = np.unique(np.concatenate([contacts.a[k], contacts.b[k]]))
        moving = bodies[model.dynamic[bodies]]
        groups.setdefault((len(k), len(moving)), []).append((k, moving))
    for members in groups.values():
        k = np.array([m[0] for m in members])
        moving = np.array([m[1] for m in members])
        lam[k], res = _solve_islands(model, state, contacts, k, moving, u_minus, u_plus, restitution, target[k])
        residual = max(residual, res)
    return lam, u_plus, residual


def _solve_one_each(model, state, contacts, u_minus, u_plus, restitution, target):
    """Islands of one contact each, all at once: the slide's steps 5 and 6 (``impulse.py``) broadcast over
    the contacts, with the target t beyond the slide (a gap to close, 0 on the slide):

        w = 1/m + (r × n)ᵀ J⁻¹ (r × n) per end,   Δp = max(0, −(1 + ε) v_rel⁻/(wa + wb) + t/(wa + wb)),
        A gets +Δp n at r_a and B −Δp n at r_b:  v⁺ = v⁻ ± Δp n/m,  ω⁺ = ω⁻ ± J⁻¹ (r × Δp n)

    u⁺ of their bodies updated in place. Returns (λ = Δp, residual)."""
    a, b, n = contacts.a, contacts.b, contacts.normal
    r_a, r_b = contacts.point - state.x[a], contacts.point - state.x[b]
    J_inv_a = inverse_inertia_world(state.R[a], model.J0_inv[a])  # world J⁻¹ = R J0⁻¹ Rᵀ (0: static)
    J_inv_b = inverse_inertia_world(state.R[b], model.J0_inv[b])
    wa = effective_inverse_mass(model.inv_m[a], J_inv_a, r_a, n)  # step 5: each body's share of W
    wb = effective_inverse_mass(model.inv_m[b], J_inv_b, r_b, n)
    W = wa + wb  # > 0: an island has a moving body
    v_minus = normal_speeds(state, contacts, u_minus)  # v_rel⁻
    lam = np.maximum(0.0, impulse_magnitude(v_minus, restitution, wa, wb) + target / W)
    zero = np.zeros_like(n)
    dp_a, dL_a, dp_b, dL_b = apply_impulse(zero, zero, zero, zero, r_a, r_b, n, lam)  # step 6: ±Δp n at r
    for body, dp, dL, J_inv in ((a, dp_a, dL_a, J_inv_a), (b, dp_b, dL_b, J_inv_b)):
        moving = model.dynamic[body]  # each moving body is in one contact here: no two writes meet
        i = body[moving]
        u_plus[i, :3] += model.inv_m[i, None] * dp[moving]  # Δv = Δp/m
        u_plus[i, 3:] += mat_vec(J_inv[moving], dL[moving])  # Δω = J⁻¹ ΔL
    w = (1.0 + restitution) * v_minus + W * lam - target  # G u⁺ + ε G u⁻ − t, as G u⁺ = v_rel⁻ + W λ
    return lam, float(np.max(np.abs(np.minimum(lam * W, w))))


def _solve_islands(model, state, contacts, k, moving, u_minus, u_plus, restitution, target):
    """I islands of K contacts and B moving bodies each, as one stack: contacts[k[g]] and bodies moving[g]
    (sorted) for island g; λ (I, K) by ``_nonnegative_least_squares`` of each (``solve_normal_lcp``), u⁺ of
    their bodies updated in place. Returns (λ, residual)."""
    I, K = k.shape
    B = moving.shape[1]
    columns = []
    for body in (contacts.a[k], contacts.b[k]):  # (I, K) each
        at = moving[:, None, :] == body[:, :, None]  # (I, K, B): the body's column in its island (B: static)
        columns.append(np.where(at.any(axis=2), np.argmax(at, axis=2), B).ravel())
    sub = contacts[k.ravel()]  # island after island
    G = jacobian(state, sub, sub.normal[:, None, :], *columns, B)[:, 0].reshape(I, K, B, 6)  # normal rows
    root, inv_root = (m.reshape(I, B, 6, 6) for m in mass_roots(model, state, moving.ravel()))
    A = np.einsum("gbij,gkbj->gbik", inv_root, G).reshape(I, 6 * B, K)  # M^(−½) Gᵀ
    u_m = u_minus[moving]  # (I, B, 6)
    shift = np.zeros_like(u_m)
    if np.any(target):
        W = np.swapaxes(A, 1, 2) @ A
        mu = mat_vec(np.linalg.pinv(W, rcond=_LSTSQ_RCOND * K), target)
        shift = np.einsum("gbij,gbj->gbi", inv_root, mat_vec(A, mu).reshape(I, B, 6))  # u_t = M⁻¹Gᵀ W⁺ t
    rhs = -np.einsum("gbij,gbj->gbi", root, (1.0 + restitution) * u_m - shift).reshape(I, 6 * B)
    lam = _nonnegative_least_squares(A, rhs)
    u_plus[moving] = u_m + np.einsum("gbij,gbj->gbi", inv_root, mat_vec(A, lam).reshape(I, B, 6))  # M⁻¹Gᵀλ
    w = np.einsum("gkbj,gbj->gk", G, u_plus[moving] + restitution * u_m) - target
    residual = float(np.max(np.abs(np.minimum(lam * np.einsum("gik,gik->gk", A, A), w))))  # λ_k W_kk: m/s
    return lam, residual


# The minimum-norm least squares cuts singular values below this times max(rows, columns) times the largest,
# as numpy.linalg.lstsq does by default (four coplanar corners make A rank-deficient).
_LSTSQ_RCOND = np.finfo(float).eps


def _nonnegative_least_squares(A, b):
    """argmin |Aλ − b| over λ ≥ 0, for a stack of problems A (I, M, K), b (I, M): λ (I, K).

    First the unconstrained least squares of all at once (minimum norm, by the pseudo-inverse): where its λ
    is ≥ 0 it is the answer (every contact pushes; the gradient Aᵀ(b − Aλ) is 0). Elsewhere BVLS, the
    bounded active-set method of ``scipy.optimize.lsq_linear``. The first covers resting contact (a body on
    its supports), which runs every step, at a tenth of BVLS's cost.
    """
    lam = mat_vec(np.linalg.pinv(A, rcond=_LSTSQ_RCOND * max(A.shape[1:])), b)
    floor = -TOL_MIN_NORM_ZERO * np.max(np.abs(lam), axis=1, initial=0.0)[:, None]
    for g in np.flatnonzero(np.any(lam < floor, axis=1)):
        lam[g] = lsq_linear(A[g], b[g], bounds=(0.0, np.inf), method="bvls", tol=TOL_BVLS).x
    return np.maximum(lam, 0.0)  # a −1e-18 of either solver is a zero


def _momenta(model, state, u):
    """(p, L) from body velocities u (N, 6): p = m v, L = J ω; static bodies keep theirs."""
    J = state.J(model)
    p = np.where(model.dynamic[:, None], model.m[:, None] * u[:, :3], state.p)
    L = np.where(model.dynamic[:, None], np.einsum("nij,nj->ni", J, u[:, 3:]), state.L)
    return p, L


@dataclass(frozen=True)
class ImpactResult:
    """What one impact did: the new state, per contact its class before, v_rel⁻, v_rel⁺ and total impulse."""

    state: object
    classes: tuple  # per contact: "colliding" | "resting" | "separating" (before the impact)
    v_before: np.ndarray  # (K,) m/s
    v_after: np.ndarray  # (K,) m/s
    impulse: np.ndarray  # (K,) N s, summed over rounds
    rounds: int
    residual: float  # largest complementarity error of the rounds, m/s


def impact_rounds(model, state, contacts, restitution, v_rest, friction=0.0, off=frozenset()):
    """Resolve an impact at one instant in rounds (module docstring). contacts: the touching ContactPoints;
    off: the switches of [contact] turned off (``scene.CONTACT_SWITCHES``) that the impact reads:
    ``speed_floor`` (the round-off floor of ``rounds``), ``redistribute`` and ``gauss_seidel`` (the friction solve).

    The law is chosen once, then ``rounds`` runs it. Without friction it is Newton's (``NewtonLaw``): the
    momenta change by impulses along the normals only, p ← p + Σ ±λ n, L ← L + Σ ±r × λ n (exactly the
    slide's step 6 for every contact; a static body's p and L take up the reaction). With friction μ > 0
    each round is Poisson's law with Coulomb's (``PoissonCoulombLaw``, ``friction.impact_impulse``: Coulomb's
    law in compression, then restitution of ε times its normal impulse with Coulomb's friction again), and
    the impulses have tangential parts (``ImpactResult.impulse`` keeps the normal ones, as for an Event).
    """
    law = PoissonCoulombLaw(restitution, friction, frozenset(off)) if friction > 0.0 else NewtonLaw(restitution)
    return rounds(model, state, contacts, law, v_rest, round_off_floor="speed_floor" not in off)


@dataclass(frozen=True)
class NewtonLaw:
    """Newton's law ε, normal impulses only: a round is ``solve_normal_lcp`` for the body velocities u (N, 6)
    it carries (the state stays); at the end the momenta change once, by the summed normal impulses."""

    restitution: float
    name = "impact"

    def start(self, model, state):
        return body_velocities(model, state)  # u⁻

    def speeds(self, model, state, contacts, u):
        return normal_speeds(state, contacts, u)  # v_rel = G u

    def round(self, model, state, taken, u):
        lam, u, residual = solve_normal_lcp(model, state, taken, u, self.restitution)
        return u, lam, residual

    def end(self, model, state, contacts, u, total):
        P, H = wrench_of(state, contacts, total, model.n)
        return state.replace(p=state.p + P, L=state.L + H)  # p ← p + Σ ±λ n,  L ← L + Σ ±r × λ n


@dataclass(frozen=True)
class PoissonCoulombLaw:
    """Poisson's restitution ε with Coulomb's friction μ (``friction.impact_impulse``): a round carries the
    state, and its impulse vectors (normal and tangential) change the momenta at once."""

    restitution: float
    friction: float
    off: frozenset = frozenset()  # switches of [contact] turned off: redistribute, gauss_seidel reach the solve
    name = "impact with friction"

    def start(self, model, state):
        return state

    def speeds(self, model, state, contacts, new):
        return relative_velocities(model, new, contacts)

    def round(self, model, state, taken, new):
        lam, vectors, residual = impact_impulse(model, new, taken, self.friction, self.restitution,
                                                "redistribute" not in self.off, "gauss_seidel" not in self.off)
        P, H = vector_wrench(new, taken, vectors, model.n)
        return new.replace(p=new.p + P, L=new.L + H), lam[:, 0], residual  # a static body takes up the reaction

    def end(self, model, state, contacts, new, total):
        return new


def rounds(model, state, contacts, law, v_rest, round_off_floor=True):
    """The rounds of one impact under ``law`` (``NewtonLaw`` or ``PoissonCoulombLaw``; module docstring): the
    first round takes the contacts approaching faster than v_rest, each later one adds those the rounds so
    far left approaching, until none approaches. round_off_floor: the floor below (the switch ``speed_floor``).
    -> ImpactResult (impulse: the normal ones, summed)."""
    contacts = ContactSet.of(contacts)
    K = len(contacts)
    v_before = relative_velocities(model, state, contacts)
    classes = tuple(str(c) for c in classify(v_before, v_rest))  # the slide's step 4, for every contact
    total = np.zeros(K)
    taken = np.zeros(K, bool)
    carry = law.start(model, state)
    count, residual = 0, 0.0
    # below round-off of this impact's own speeds a contact does not approach (each round leaves ~1e-16 of
    # them): without this floor an elastic impact would trade ever smaller round-off impulses
    floor = TOL_ROUND_SPEED * float(np.max(np.abs(v_before), initial=0.0)) if round_off_floor else 0.0
    threshold = max(v_rest, floor)
    for _ in range(MAX_ROUNDS_PER_CONTACT * max(K, 1)):
        approaching = classify(law.speeds(model, state, contacts, carry), threshold) == COLLIDING
        if not np.any(approaching):  # no touching contact approaches: the impact is over
            break
        taken |= approaching
        idx = np.flatnonzero(taken)
        carry, lam, res = law.round(model, state, contacts[idx], carry)
        total[idx] += lam
        residual = max(residual, res)
        count += 1
    else:
        raise ResponseError(f"{law.name} did not settle in {count} rounds ({K} contacts)")
    new = law.end(model, state, contacts, carry, total)
    v_after = relative_velocities(model, new, contacts)
    return ImpactResult(new, classes, v_before, v_after, total, count, residual)


def resting_impulses(model, state, contacts, u_star):
    """λ (K,) ≥ 0 over the step for resting contacts (ε = 0), and the residual.

    u_star : (N, 6) the velocities the smooth forces alone would give at the end of the step.
    """
    lam, _, residual = solve_normal_lcp(model, state, contacts, u_star, 0.0)
    return lam, residual


def separating_displacement(model, state, contacts):
    """Post-stabilisation: the smallest displacement (in the kinetic metric) that lifts every penetrating
    contact out, Δq = (Δx, Δθ) per body (N, 6), from the same complementarity problem with u⁻ = 0 and the
    target G Δq ≥ −d (Cline & Pai 2003). It moves positions only: velocities, hence momenta, are untouched,
    so a correction never feeds a body the speed a velocity target would (which sets a resting box rocking).
    """
    contacts = ContactSet.of(contacts)
    depth = np.maximum(0.0, -contacts.distance)
    _, dq, _ = solve_normal_lcp(model, state, contacts, np.zeros((model.n, 6)), 0.0, target=depth)
    return dq
