"""Step 1 of the collision slides: "exakten Kollisionszeitpunkt t0 berechnen — durch Intervallhalbierung
oder durch continuous collision detection".

Given a pair's signed distance along the motion over a step, d(τ) for τ in [0, h] (``narrow_phase.distance``
of the two shapes at the poses the integrator — or the closed form — gives at τ), find the first τ where
d(τ) ≤ 0.

Continuous detection by conservative advancement (Mirtich 1996): if the distance can shrink no faster than
V (a bound on the rate |ḋ| over the step: relative COM speed plus |ω|ρ of each body), then no contact can
happen before τ + d(τ)/V. Stepping by d/V therefore never jumps over a contact, however thin the bodies and
however fast they move: **nothing tunnels**, provided V is a true bound and d never exceeds the true
distance (the separating-axis distance of polytopes is a lower bound, so it qualifies). The one exception
is a pair that hovers just above contact for a long time (``HOVER_ADVANCES``): it is then advanced by at
least ``HOVER_FRACTION`` of the step, so only features thicker than V·1e-3·h are guaranteed.

Each advance also probes ahead: twice as far, or 1.5 times as far as the secant through the last two
advances points the crossing, whichever is farther. A probe with d < 0 brackets the contact, which is then
refined

* ``"root"`` (default): by Brent's method (``scipy.optimize.brentq``) on d itself, to round-off
  (xtol ``TOL_ROOT_TIME``); the impact time is exact up to the accuracy of the motion;
* ``"bisection"``: by halving the bracket on the question "do the shapes overlap?" (the slide's
  Intervallhalbierung) until it is shorter than ``TOL_BISECTION_TIME``; the time returned is the bracket's
  lower end, where the shapes do not yet overlap, so it errs early by less than that tolerance.

A contact the advancement approaches without a probe finding a crossing (grazing, d → 0⁺ with ḋ → 0) ends
the advancement when d ≤ ``touch`` (the contact distance); that τ is returned.

Caveat of the probe: the bracket [τ, probe] is certain to hold no contact before τ + d/V; if it held an
entry, an exit and a second entry after that, Brent's method could return a later crossing. For convex
shapes that needs a pass through one body and back within the probe, which a probe of a few d/V cannot
hold while d is less than the bodies' thickness.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from . import narrow_phase
from .contact_space import among, member

from . import CollisionError

__all__ = ["first_contact", "bisect", "speed_bounds", "first_impact", "new_contact_in_held", "new_point_at", "is_new",
           "TOL_ROOT_TIME", "TOL_BISECTION_TIME", "MAX_ADVANCES", "TOIError"]

# Brent's xtol, s: the impact time is wanted to round-off; 1e-15 s is below the resolution of a double
# at t ≈ 10 s (1.8e-15 s), so brentq stops on its relative tolerance (4 eps) first.
TOL_ROOT_TIME = 1e-15
# The slide's bisection stops when the bracket is shorter than this, s. 1e-12 s: with speeds up to 100 m/s
# the bodies are then placed to 1e-10 m, far below any contact distance used here.
TOL_BISECTION_TIME = 1e-12
# Conservative advancement converges geometrically only when the bound V is loose; a pair that needs more
# advances than this within one step is reported as an error rather than looped on.
MAX_ADVANCES = 10_000
# The secant probe looks this much beyond the crossing the last two advances point to, so that a crossing
# at a nearly steady approach speed is bracketed on the first try (Brent then converges superlinearly).
PROBE_OVERSHOOT = 1.5
# A pair that hovers just above contact (an edge pivoting 1e-9 m above the floor: d/V ~ 1e-10 s) would take
# millions of safe advances to cross a step. After HOVER_ADVANCES advances without a bracket, each advance
# is at least HOVER_FRACTION of the interval: the guarantee then holds for features thicker than
# V·HOVER_FRACTION·h (1 mm for a body at 100 m/s and h = 1e-2 s), and the search ends within ~1/HOVER_FRACTION
# more advances.
HOVER_ADVANCES = 64
HOVER_FRACTION = 1e-3
# A pair that starts a step touching and separating is first advanced by this fraction of the step at most
# (then halved until it is apart), so that the search can leave the contact it starts in.
LEAVE_FRACTION = 1.0 / 16.0


class TOIError(CollisionError):
    """The time-of-impact search could not finish (no convergence within MAX_ADVANCES)."""


def first_contact(d, t0, t1, speed_bound, touch, method="root", leaving=False):
    """The first τ in (t0, t1] with d(τ) ≤ 0, or None if the pair stays apart over the interval.

    d           : callable τ ↦ signed distance, m (continuous; ≤ the true distance when positive)
    t0, t1      : the interval, s
    speed_bound : V ≥ |ḋ| over the interval, m/s (> 0; 0 means the distance cannot change)
    touch       : contact distance, m: an advancement that gets this close without crossing stops there
    method      : "root" (Brent on d) or "bisection" (halving on overlap)
    leaving     : the pair starts touching (d(t0) ≈ 0) and separating: search for the next contact after it
                  has left the current one

    Returns (τ, d(τ)).
    """
    if method not in ("root", "bisection"):
        raise ValueError(f"unknown time-of-impact method {method!r}; known: root, bisection")
    if leaving:
        start = _leave(d, t0, t1)
        if start[0] == "bracket":
            return _refine(d, start[1], start[2], method)
        tau, d_tau = start[1], start[2]
        if d_tau <= 0.0:  # it never left: touching again at once, at t0 (the caller holds it: first_impact)
            return t0, d_tau
    else:
        tau, d_tau = t0, d(t0)
        if d_tau <= 0.0:
            return tau, d_tau
    prev = None  # the previous advance (τ, d), for the secant probe
    for advance in range(MAX_ADVANCES):
        if tau >= t1:
            return None
        step = d_tau / speed_bound if speed_bound > 0.0 else math.inf
        if tau + step >= t1:  # the distance cannot close before t1 at the bounded speed: apart throughout
            return None
        if advance >= HOVER_ADVANCES:  # hovering just above contact: advance by a fixed fraction at least
            step = max(step, (t1 - t0) * HOVER_FRACTION)
        probe = tau + 2.0 * step
        if prev is not None and d_tau < prev[1]:  # secant: where the last two advances point the crossing
            crossing = tau + d_tau * (tau - prev[0]) / (prev[1] - d_tau)
            probe = max(probe, tau + PROBE_OVERSHOOT * (crossing - tau))
        probe = min(probe, t1)
        d_probe = d(probe)
        if d_probe <= 0.0:
            return _refine(d, tau, probe, method)
        if d_tau <= touch and prev is not None and d_tau < prev[1]:  # grazing: closing in, no crossing ahead
            return tau, d_tau
        safe = min(tau + step, t1)
        if safe >= probe:  # the probe reached the end of the interval and found no contact
            return None
        prev = (tau, d_tau)
        # |ḋ| ≤ V: between τ and the probe the distance stays above (d(τ) + d(probe) − V (probe − τ))/2; where
        # that clears the contact distance (no contact, and no grazing stop in between), on to the probe
        if d_tau + d_probe - speed_bound * (probe - tau) > 2.0 * touch:
            tau, d_tau = probe, d_probe
        else:
            tau, d_tau = safe, d(safe)
    raise TOIError(f"time of impact: no convergence after {MAX_ADVANCES} conservative advances")


def _leave(d, t0, t1):
    """For a pair touching at t0 and separating: where the search may start.

    Probes t0 + (t1 − t0)·LEAVE_FRACTION; if the pair is apart there, the search goes on from it
    ("start", τ, d(τ)). If it is touching again, halves towards t0 until it is apart and returns the bracket
    ("bracket", a, b) of the return. If it is apart at no probe, it never left: ("start", τ, d(τ)) at the
    smallest probe, with d ≤ 0: ``first_contact`` returns t0, the contact is there at once.
    """
    b = t0 + (t1 - t0) * LEAVE_FRACTION
    d_b = d(b)
    if d_b > 0.0:
        return "start", b, d_b
    dt = b - t0
    for _ in range(60):
        dt *= 0.5
        a = t0 + dt
        d_a = d(a)
        if d_a > 0.0:
            return "bracket", a, b
        b, d_b = a, d_a
    return "start", b, d_b


def _refine(d, a, b, method):
    """The contact time in a bracket [a, b] with d(a) > 0 ≥ d(b)."""
    if method == "root":
        tau = brentq(d, a, b, xtol=TOL_ROOT_TIME, rtol=4 * 2.220446049250313e-16, maxiter=200)
        return tau, d(tau)  # |d| at round-off level, of either sign
    a = bisect(lambda tau: d(tau) <= 0.0, a, b)  # Intervallhalbierung on "do they overlap?"
    return a, d(a)


def bisect(overlaps, lo, hi):
    """The slide's Intervallhalbierung: halve [lo, hi] (``overlaps(lo)`` false, ``overlaps(hi)`` true) on the
    question until it is shorter than TOL_BISECTION_TIME; the lower end, where there is no overlap yet."""
    while hi - lo > TOL_BISECTION_TIME:
        mid = 0.5 * (lo + hi)
        if overlaps(mid):
            hi = mid
        else:
            lo = mid
    return lo


# --- the contact step's stage "first event in the step" -------------------------------------------------
# world: the contact step's constants (``world.ContactWorld``: system, motion, shapes, radius, settings, and
# ``keys``/``touch`` per pair); system: the system whose motion is taken (with the resting contact forces);
# state and end: the bodies at the start and end of the sub-step of h.

def speed_bounds(world, s0, s1, pairs):
    """(P,) V ≥ |ḋ| of each pair ((P, 2)) over the sub-step: relative COM speed + |ω| ρ of each, at both ends
    (|Δv| is convex in time under constant forces; |ω| ≤ √(2 T_rot / I_min), and T_rot is constant in
    torque-free rotation), all pairs at once."""
    model = world.system.model
    i, j = pairs[:, 0], pairs[:, 1]
    spinning, I_min = np.isfinite(world.spin_inertia), world.spin_inertia
    bound = np.zeros(len(pairs))
    for s in (s0, s1):
        v = s.v(model)
        # |ω| ≤ √(2 T_rot / I_min): ω·Jω = 2 T_rot ≥ I_min |ω|² (tighter than |L|/I_min by √(I_max/I_min))
        T_rot = 0.5 * np.einsum("ki,ki->k", s.L, np.einsum("kij,kj->ki", s.J_inv(model), s.L))
        spin = np.where(spinning, np.sqrt(2.0 * np.maximum(T_rot, 0.0) / I_min) * world.radius, 0.0)
        bound = np.maximum(bound, np.linalg.norm(v[i] - v[j], axis=1) + spin[i] + spin[j])
    return 1.1 * bound  # 10 % above the bound: the integrator's motion is not exactly the true one


def first_impact(world, system, state, end, h, pairs, held, leaving, known=None, now=0.0, gaps=None):
    """Step 1 for the pairs ((P, 2)) not held: the earliest time of impact along the motion, or None
    (``first_contact`` on each pair's distance along its own motion, the horizon shrinking to the best);
    and the keys of the pairs that were moving apart but never got apart (touching again at τ = 0: they
    separate slower than the distance resolves, so they rest — the caller holds them).
    held, leaving : pair keys (``world.keys``) of the pairs held and of those touching but moving apart.
    known, now : within one step, {pair key: (t, d, V)}: a lower bound d of the pair's distance at t into the
    step, and the speed bound V of the sub-step that started at t; and how far into the step this one starts.
    Since |ḋ| ≤ V along that sub-step's motion, which the bodies followed up to now, d(now) ≥ d − V (now − t);
    a pair whose bound reaches this sub-step's V·h cannot meet in it — the pair ``first_contact`` would rule
    out from d(now) — and is skipped without the narrow phase, its bound carried to now with this sub-step's
    V. Every pair this call measures or skips is entered; every other entry (a pair held, leaving, or not a
    candidate now: not bounded over this sub-step) is dropped. The caller empties it when something else
    moves the bodies (a lift-out). gaps: ``narrow_phase.pair_contacts``' separating-axis results, or None: where
    they are of these positions (the same x and R arrays), the pairs' d(0) are read from them, not made again.
    -> (τ or None, keys)"""
    best, never_left = None, []
    known = {} if known is None else known
    keys = world.keys(pairs[:, 0], pairs[:, 1])
    free = ~member(keys, held)
    leaving = set(leaving.tolist())
    bounds = speed_bounds(world, state, end, pairs[free])
    start = _polytope_distances(world, state, pairs[free], gaps)  # d(0) of the pairs of polyhedra, all at once
    visited = set()
    for (i, j), key, V, d0 in zip(pairs[free].tolist(), keys[free].tolist(), bounds.tolist(), start.tolist()):
        horizon = h if best is None else best
        if key in known and key not in leaving:
            t, d_then, V_then = known[key]
            bound = d_then - V_then * (now - t)  # d(now) >= this, |ḋ| <= V_then since t
            if bound >= V * horizon:  # apart throughout, as d(0) would show
                known[key] = (now, bound, V)  # from here the bound moves at this sub-step's V
                visited.add(key)
                continue
        if d0 == d0 and key not in leaving and d0 > 0.0 and (V <= 0.0 or d0 / V >= horizon):
            known[key] = (now, d0, V)  # apart throughout: what ``first_contact`` finds from d(0) alone
            visited.add(key)
            continue
        idx = [i, j]
        sub, sub0 = _pair_system(system, state, idx)
        a, b = world.shapes[i], world.shapes[j]

        def d(tau, sub=sub, sub0=sub0, a=a, b=b, key=key, V=V, idx=idx, d0=d0):
            if tau == 0.0 and d0 == d0:  # known: the batch's (the same number ``distance`` gives)
                out = d0
            else:
                s = _pair_motion(world, system, state, sub, sub0, idx, tau) if tau > 0.0 else sub0
                out = narrow_phase.distance(a, s.x[0], s.R[0], b, s.x[1], s.R[1])
            if tau == 0.0:
                known[key] = (now, out, V)
                visited.add(key)
            return out

        found = first_contact(d, 0.0, horizon, V, world.touch(i, j), method=world.settings.toi,
                              leaving=key in leaving)
        if found is not None and found[0] == 0.0 and key in leaving:
            never_left.append(key)
        if found is not None and (best is None or found[0] < best):
            best = found[0]
    for key in [k for k in known if k not in visited]:  # not bounded over this sub-step: forgotten
        del known[key]
    return best, np.array(sorted(never_left), dtype=int)


def _polytope_distances(world, state, pairs, gaps=None):
    """``narrow_phase.distance`` of the pairs ((P, 2)) at ``state`` where both bodies are polyhedra, all at once
    (``narrow_phase.polytope_gaps``: bit for bit the same numbers; read from ``gaps`` where it holds them for
    these positions); NaN for the other pairs. (P,)"""
    out = np.full(len(pairs), np.nan)
    both = np.flatnonzero(world.is_polytope[pairs[:, 0]] & world.is_polytope[pairs[:, 1]])
    if len(both) and gaps and gaps["x"] is state.x and gaps["R"] is state.R:
        made = dict(zip(world.keys(gaps["pairs"][:, 0], gaps["pairs"][:, 1]).tolist(), gaps["separation"].tolist()))
        out[both] = [made.get(key, np.nan) for key in world.keys(pairs[both, 0], pairs[both, 1]).tolist()]
        both = both[np.isnan(out[both])]
    if len(both):
        i, j = pairs[both, 0], pairs[both, 1]
        out[both] = narrow_phase.polytope_gaps([world.shapes[a] for a in i], state.x[i], state.R[i],
                                               [world.shapes[b] for b in j], state.x[j], state.R[j])[1]
    return out


def new_contact_in_held(world, system, state, h, pairs, resting, end=None):
    """For the pairs held by resting forces: the first τ at which a contact other than the held ones
    penetrates deeper than the contact distance (a box rocking onto its next corner), or None; and the
    narrow-phase calls it took. ``end``: the whole system's motion over h if already taken (then the test at
    h reads it, and only a pair with a new contact there is searched, by its own motion).

    A held pair's distance stays ~0, so its new contacts cannot be found by the root of the distance;
    they are found by bisection on "does a new contact penetrate?", as the slide's Intervallhalbierung.
    A contact is one of the held ones if it has the same features (``ContactSet.rows``, ``is_new``).
    -> (τ or None, calls)
    """
    best, calls = None, 0
    # a sphere touches anything convex at one point: no other point can come to penetrate
    pairs = pairs[~(world.is_sphere[pairs[:, 0]] | world.is_sphere[pairs[:, 1]])]
    held = resting.rows()
    if end is not None and len(pairs):  # the test at h for all pairs at once: search only those with a new point
        calls += len(pairs)
        pairs = pairs[new_point_at(world, end, pairs, held)]
    resting_keys = world.keys(resting.a, resting.b)
    for i, j in pairs.tolist():
        if not np.any(resting_keys == world.keys(i, j)):
            continue
        idx = [i, j]
        sub, sub0 = _pair_system(system, state, idx)
        touch = world.touch(i, j)
        a_shape, b_shape = world.shapes[i], world.shapes[j]

        def new_point_penetrates(tau, sub=sub, sub0=sub0, touch=touch, a_shape=a_shape, b_shape=b_shape, idx=idx,
                                 i=i, j=j):
            nonlocal calls
            s = end.subset(idx) if end is not None and tau == h else _pair_motion(world, system, state, sub, sub0, idx,
                                                                                  tau)
            calls += 1
            found = narrow_phase.contacts(a_shape, s.x[0], s.R[0], b_shape, s.x[1], s.R[1], margin=-touch)
            rows = [(i, j, narrow_phase.KIND_CODE[c.kind], *c.features) for c in found]
            return bool(np.any(is_new(rows, held)))

        horizon = h if best is None else best
        if not new_point_penetrates(horizon):
            continue
        best = bisect(new_point_penetrates, 0.0, horizon)
    return best, calls


def _pair_system(system, state, idx):
    """The pair's own system and state (None for the system where an effect couples the bodies, such as the
    contact forces of the acceleration level, which depend on every body held with them)."""
    if any(getattr(e, "couples", False) for e in system.effects):
        return None, state.subset(idx)
    return system.subset(idx), state.subset(idx)


def _pair_motion(world, system, state, sub, sub0, idx, tau):
    """The pair's state τ along the motion: its own motion, or the whole system's read off for the pair where
    the bodies are coupled (``_pair_system`` gave no system of its own)."""
    if sub is None:
        return world.motion(system, state, tau).subset(idx)
    return world.motion(sub, sub0, tau)


def new_point_at(world, end, pairs, held):
    """(P,) bool: does a contact other than the held ones (``held``: their ``ContactSet.rows``) penetrate
    deeper than the contact distance at ``end``? The predicate of ``new_contact_in_held`` at h for all pairs
    at once."""
    i, j = pairs[:, 0], pairs[:, 1]
    found = narrow_phase.pair_contacts(world, end, pairs, -world.touch(i, j))
    new = is_new(found.rows(), held)
    return member(world.keys(i, j), np.unique(world.keys(found.a[new], found.b[new])))


def is_new(rows, held):
    """(K,) bool: which of the contacts ``rows`` ((K, 5), ``ContactSet.rows``) are none of the held ones
    (the same bodies, kind and features: the same vertex on the same face, the same two edges)."""
    return ~among(rows, held)
