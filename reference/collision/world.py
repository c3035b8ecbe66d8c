"""The step with collisions: the lecture's loop, with its collision steps in order.

One step of h from s(t), as a column of stages (each a function in ``reference/collision``):

    move freely over what is left of the step          (the integrator, or the closed form)
    broad phase: which pairs can meet in it            broad_phase.candidate_pairs
    contacts now: points, normals, distances           narrow_phase.contacts          (steps 2, 3)
    classify by v_rel; impulses for colliding ones     response.impact_rounds          (steps 4–6)
    resting contacts: forces that hold, λ/h            response.resting_impulses
    move with those forces, to the first impact        time_of_impact.first_contact    (step 1)
    … and again from the impact, until the step is done

This is the order Guendelman, Bridson and Fedkiw (2003) give a time step — collisions, then the velocity
update with the contact forces, then positions — so that a body resting under gravity is held, not bounced.
A pair that is apart is advanced exactly to its first contact; a pair that rests is held at the velocity
level every step (its distance does not change under the contact forces, up to the integrator's error in
the rotation, which ``_lift_out`` removes by moving positions, not velocities, in the next step).

``motion(system, state, h)`` is the integrator's own step (or the closed form for ``exact``), so the time
of impact is found along the very motion that is simulated.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..algebra import mat_T_vec, mat_vec
from ..bodies import Model
from ..dynamics import System
from ..effects import Gravity
from ..state import State
from ..trajectory import Event
from . import broad_phase, friction, narrow_phase, response
from .impulse import COLLIDING, RESTING, SEPARATING
from .shapes import from_spec
from .time_of_impact import TOL_BISECTION_TIME, first_contact

from . import CollisionError

__all__ = ["ContactWrench", "ContactLoop", "ContactSettings", "exact_motion", "TOL_TOUCH", "MAX_SUBSTEPS",
           "default_resting_speed", "ContactError", "STICK", "hold_band"]

STICK = friction.STICK  # the classification of a stop event: a sliding contact came to rest within the step

# Two shapes are "touching" when their distance is at most TOL_TOUCH × (ρa + ρb) (bounding radii; a
# plane counts 0). The time of impact leaves them at |d| ~ 1e-16 of their size, so 1e-9 of it separates
# touching from apart by seven orders of magnitude either way.
TOL_TOUCH = 1e-9
# A pair held in the previous stage stays in contact while its gap is below TOL_HOLD × (ρa + ρb) (hysteresis):
# over a step, constant contact forces move a pivoting body's supporting edge off its true arc by O(h² ω² r),
# a gap of ~1e-9 m that must not turn a resting edge into a free flight that lands again every step.
TOL_HOLD = 1e-6
# A touching contact is held by resting forces only while it is not moving apart: v_rel ≤ TOL_LEAVE·v_rest.
# A held contact leaves the solve at v_rel ~ 1e-16 of the speeds involved, far below 1e-6 of v_rest; a slow
# bounce (0 < v_rel ≤ v_rest) flies, and lands again within 2 v_rest/|g| = 2 dt, resting then.
TOL_LEAVE = 1e-6
# Relative velocities carry round-off of about 1e-16 of the speeds in the scene; below TOL_SPEED_ROUNDOFF
# times the scene's speed scale (its largest initial point speed, plus |g|·dt) a contact neither approaches
# nor separates. Without it, two touching bodies at rest in free space would trade impacts of 1e-17 m/s.
TOL_SPEED_ROUNDOFF = 1e-12
# A slide stops inside the step (friction) only if Coulomb's law holds at the stop to this fraction of the
# scene's speed scale: a slip that runs straight to zero leaves round-off (1e-16); one whose direction turns
# on the way, or whose neighbours change mode, leaves far more, and then the contact stops at the step's end.
TOL_STOP_RESIDUAL = 1e-9
# A contact point of a held pair is one of the held ones if it lies within this fraction of the pair's size
# of one in either body's frame (a corner is a corner of the box wherever the box is).
TOL_SAME_FEATURE = 1e-6
# While every body is apart, the broad phase looks up to this many steps ahead at once, so that a scene with
# contact declared and nothing touching pays for its broad phase about once per this many steps.
APART_HORIZON_STEPS = 64
# Impacts within one step: more means bounces that accumulate faster than the step can resolve
# (raise the resting speed, or lower dt).
MAX_SUBSTEPS = 1000
# The closed form ("exact") needs the contact forces to exert no torque; a torque below this fraction of
# (|f| + m|g|) ρ is round-off of forces that balance (a box held flat on its four corners, a sphere's normals
# through its centre).
TOL_EXACT_TORQUE = 1e-9


class ContactError(CollisionError):
    """A contact situation the method cannot go on with (too many impacts in a step, exact with a torque)."""


def default_resting_speed(gravity, dt):
    """|g|·dt, m/s: the speed gravity gives in one step. Slower contacts rest rather than bounce.

    Dimensionally sound and scale-free in time: a bounce slower than this would last 2ε|g|dt/|g| = 2ε dt,
    about one step, so the step could not resolve it anyway. Without gravity it is 0: every approach is an
    impact. A ball with restitution ε then comes to rest at most 2 ε v_rest / (|g| (1 − ε)) before the
    closed-form t∞ (the bounces it leaves out).
    """
    return float(np.linalg.norm(gravity)) * float(dt)


@dataclass(frozen=True)
class ContactWrench:
    """The resting contact forces over a step, held constant: f (N, 3) N and τ (N, 3) N·m about each COM."""

    f: np.ndarray
    tau: np.ndarray
    radius: np.ndarray  # (N,) bounding radii ρ, m (0 for planes): the lever scale of the torque check
    name: str = "contact forces"

    @property
    def explain(self):
        return "resting contact forces λ/h from the velocity-level complementarity problem"

    def force_torque(self, model, state):
        return self.f, self.tau

    def kick(self, model, state, h):
        """p ← p + h f,  L ← L + h τ (exact: the forces are constant)."""
        return state.replace(p=state.p + h * self.f, L=state.L + h * self.tau)

    def subset(self, idx):
        return ContactWrench(self.f[idx], self.tau[idx], self.radius[idx])


@dataclass(frozen=True)
class ContactSettings:
    """restitution ε; toi "root" | "bisection"; resting_speed v_rest (m/s): impacts with |v_rel| ≤ v_rest rest;
    friction: Coulomb μ (0: frictionless, the normal-only solves of ``response``)."""

    restitution: float
    toi: str = "root"
    resting_speed: float = 0.0
    friction: float = 0.0


def exact_motion(system, state, h):
    """The closed-form motion over h under gravity and constant contact forces without torque.

    ::

        a = g + f/m,   x ← x + v h + ½ a h²,   p ← p + m a h,   L fixed,
        R ← torque-free rotation of J0 from R with L (``free_rotation``)
    """
    from ..free_rotation import torque_free_rotation

    model = system.model
    dyn = model.dynamic
    acc = np.zeros((model.n, 3))
    weight = np.zeros(model.n)  # m|g|: the scale of the forces that hold a body
    for e in system.effects:
        if isinstance(e, Gravity):
            weight = weight + np.where(dyn, model.m, 0.0) * np.linalg.norm(e.g)
    for e in system.effects:
        if isinstance(e, Gravity):
            acc = acc + np.where(dyn[:, None], np.asarray(e.g, dtype=float)[None, :], 0.0)
        elif isinstance(e, ContactWrench):
            acc = acc + model.inv_m[:, None] * e.f
            scale = (np.linalg.norm(e.f, axis=1) + weight) * e.radius + 1e-300
            if np.any(dyn & (np.linalg.norm(e.tau, axis=1) > TOL_EXACT_TORQUE * scale)):  # static: never moves
                raise ContactError("exact: a resting contact exerts a torque (the body is not held at rest), "
                                   "which has no closed form here; use a fixed-step integrator")
        else:
            raise ContactError(f"exact: no closed form with the effect {e.name!r}")
    v = state.v(model)
    x = state.x + h * v + 0.5 * h * h * acc
    p = state.p + h * np.where(dyn[:, None], model.m[:, None], 0.0) * acc
    R = np.array(state.R)
    for i in np.flatnonzero(dyn):
        if np.any(state.L[i]):
            R[i] = torque_free_rotation(model.J0[i], state.R[i], state.L[i], np.array([h]))[0]
    return State(x=x, R=R, p=p, L=state.L)


def hold_band(size, settings, h):
    """The gap (m) up to which a pair held in the last stage stays in contact: TOL_HOLD of its size ρa + ρb;
    with friction at least v_rest·h, the distance the velocity hysteresis of ``ContactLoop._respond`` lets a
    held contact drift in a step of h (a pivot's point leaves its circle by |ω|² r h² < |g| h² = v_rest h
    while gravity holds it down)."""
    band = TOL_HOLD * np.asarray(size, dtype=float)
    if settings.friction > 0.0:
        band = np.maximum(band, settings.resting_speed * h)
    return band if band.ndim else float(band)


def _pair(c):
    """The sorted body pair (i, j) of a ContactPoint."""
    return (c.a, c.b) if c.a < c.b else (c.b, c.a)


_NO_KEYS = np.zeros(0, dtype=int)
_SPHERE_PLANE_KINDS = np.array(["sphere-plane", "plane-sphere"], dtype=object)
_POLYTOPE_PLANE_KINDS = np.array(["vertex-face", "face-vertex"], dtype=object)


def _member(keys, table):
    """(K,) bool: keys[k] in the sorted array ``table``."""
    at = np.minimum(np.searchsorted(table, keys), max(len(table) - 1, 0))
    return table[at] == keys if len(table) else np.zeros(len(keys), dtype=bool)


def _distinct(sorted_keys):
    """The distinct values of a sorted key array."""
    return sorted_keys[np.concatenate([[True], sorted_keys[1:] != sorted_keys[:-1]])] if len(sorted_keys) else sorted_keys


def _subset_model(model, idx):
    return Model(tuple(model.names[i] for i in idx), model.m[idx], model.inv_m[idx], model.J0[idx],
                 model.J0_inv[idx], tuple(model.shapes[i] for i in idx))


def _subset_system(system, idx):
    effects = tuple(e.subset(idx) if hasattr(e, "subset") else e for e in system.effects)
    return System(_subset_model(system.model, idx), effects)


def _subset_state(state, idx):
    return State(x=state.x[idx], R=state.R[idx], p=state.p[idx], L=state.L[idx])


@dataclass
class ContactLoop:
    """Advances a system with contact step by step and records the events (impacts, landings).

    system   : the constant model and the force effects (``dynamics.System``)
    motion   : motion(system, state, h) -> State, the integrator's step or the closed form
    settings : ContactSettings
    """

    system: System
    motion: object
    settings: ContactSettings
    events: list = field(default_factory=list)
    max_residual: float = 0.0  # largest complementarity residual of any solve, m/s
    speed_floor: float | None = None  # m/s: round-off level of v_rel (set from the first state)
    substeps: int = 0  # impacts found by the time-of-impact search
    narrow_calls: int = 0  # narrow-phase calls (0 when all bodies stay apart)
    lifts: int = 0  # post-stabilisation moves of penetrating contacts
    stick_events: int = 0  # sliding contacts that stopped within a step (and stick from then on)

    def __post_init__(self):
        model = self.system.model
        self.shapes = [from_spec(s) for s in model.shapes]
        self.radius = np.array([0.0 if s.kind == "plane" else s.bounding_radius for s in self.shapes])
        g = [np.asarray(e.g, dtype=float) for e in self.system.effects if isinstance(e, Gravity)]
        self._g = np.where(self.system.model.dynamic[:, None], sum(g, np.zeros(3))[None, :], 0.0)  # (N, 3)
        self._accel = float(sum(np.linalg.norm(x) for x in g))
        self._damping = sum(e.linear for e in self.system.effects if hasattr(e, "linear"))
        self._broad = broad_phase.BroadPhase(self.shapes, self.system.model.dynamic)
        self._touch_margin = TOL_TOUCH * 2.0 * self.radius + 1e-300
        self._apart_until = -np.inf  # time up to which the broad phase has cleared every pair
        self._held = _NO_KEYS  # pairs held by resting forces in the previous stage, as sorted pair keys
        self._is_sphere = np.array([s.kind == "sphere" for s in self.shapes], dtype=bool)
        self._is_plane = np.array([s.kind == "plane" for s in self.shapes], dtype=bool)
        self._plane_normal = np.array([s.normal if s.kind == "plane" else np.zeros(3) for s in self.shapes],
                                      dtype=float).reshape(-1, 3)
        self._is_polytope = ~(self._is_sphere | self._is_plane)
        most = max([len(s.vertices) for s in self.shapes if s.kind not in ("sphere", "plane")], default=0)
        self._vertices = np.zeros((len(self.shapes), most, 3))  # body-frame vertices, padded to the most
        self._vertex_valid = np.zeros((len(self.shapes), most), dtype=bool)
        for k in np.flatnonzero(self._is_polytope):
            count = len(self.shapes[k].vertices)
            self._vertices[k, :count] = self.shapes[k].vertices
            self._vertex_valid[k, :count] = True
        self._horizon = 0.0
        self._stopping = []  # contacts whose slip stops at the end of the current sub-step
        self._sliding_pairs = set()  # pairs with a sliding contact in the last friction solve
        self._step = 0.0  # the step being taken, s
        self._loaded = {}  # pair -> points of A (body frame) that carried load in the last friction solve

    # --- stages ---------------------------------------------------------------------------------
    def _pairs(self, s0, s1, h):
        """Broad phase over the sub-step from s0 to s1 (positions), grown by the path's sag and contact distance."""
        sag = self._accel * h * h / 8.0  # a parabola leaves its chord by at most a h²/8
        return self._broad.pair_array(s0.x, s1.x, sag + self._touch_margin)

    def _prediction(self, state, h):
        """Where the broad phase looks before a sub-step is taken: each COM from x to the ballistic
        x + h v + ½ h² g, grown by the path's sag a h²/8 and by a h² for the integrator's deviation from it
        (first-order methods are off by O(a h²)), a = |g| + (damping rate)·|v| per body. -> (x1, margin)."""
        v = state.v(self.system.model)
        a = self._accel + (self._damping * np.linalg.norm(v, axis=1) if self._damping else 0.0)
        return state.x + h * v + 0.5 * h * h * self._g, 1.125 * a * h * h + self._touch_margin

    def _predicted_pairs(self, state, h):
        """Broad phase over a sub-step before it is taken (``_prediction``)."""
        return self._broad.pair_array(state.x, *self._prediction(state, h))

    def _covered(self, predicted, s0, s1, h):
        """Did the prediction's swept spheres contain those of the motion as taken from s0 to s1 over h
        (``_pairs``), so that the broad phase along the motion can find no pair it did not?

        predicted = (x0, x1, margin). The segments x0 → x1 and s0.x → s1.x are, at each fraction of the way,
        at most δ = max(|Δx0|, |Δx1|) apart; so the taken capsule (radius ρ + m) lies in the predicted one
        (radius ρ + margin) if δ + m ≤ margin, and then so do their boxes and their reach towards a plane.
        """
        x0, x1, margin = predicted
        m = self._accel * h * h / 8.0 + self._touch_margin
        delta = np.maximum(np.linalg.norm(s0.x - x0, axis=1), np.linalg.norm(s1.x - x1, axis=1))
        return bool(np.all(delta + m <= margin))

    def _clear_ahead(self, state, t, h):
        """Look further ahead while everything is apart: if the predicted boxes over a horizon H of many steps
        meet no pair, no broad phase is needed until t + H. H doubles from 2h up to APART_HORIZON_STEPS steps
        while it stays clear, and starts again at 2h after any step that was not. The prediction's margins
        (sag and the integrator's O(a H²) deviation from the ballistic path) hold over H as over one step."""
        H = min(max(2.0 * self._horizon, 2.0 * h), APART_HORIZON_STEPS * h)
        if not len(self._predicted_pairs(state, H)):
            self._apart_until, self._horizon = t + H, H
        else:
            self._horizon = h

    def _touch(self, i, j):
        return TOL_TOUCH * (self.radius[i] + self.radius[j])

    def _hold(self, i, j):
        return hold_band(self.radius[i] + self.radius[j], self.settings, self._step)

    def _keys(self, a, b):
        """One integer per unordered body pair (arrays a, b): min·N + max."""
        return np.minimum(a, b) * self.system.model.n + np.maximum(a, b)

    def _held_mask(self, a, b):
        """(K,) bool: was the pair (a_k, b_k) held by resting forces in the previous stage?"""
        return _member(self._keys(a, b), self._held)

    def _contacts_now(self, state, pairs, margin=None):
        """Steps 2 and 3: all contact points of the touching pairs ((P, 2), rows i < j), as a
        response.ContactSet in the order of the pairs. A held pair keeps its contacts within the hold band,
        another within the touching distance. Sphere–plane and polyhedron–plane pairs (many bodies on the
        ground) are found in one vectorised call each, the others pair by pair. ``margin``: (P,) instead of
        those distances."""
        pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
        i, j = pairs[:, 0], pairs[:, 1]
        self.narrow_calls += len(pairs)
        if margin is None:
            margin = np.where(self._held_mask(i, j), self._hold(i, j), self._touch(i, j))
        parts, rank = [], []
        batched = np.zeros(len(pairs), dtype=bool)
        for shaped, contacts_of in ((self._is_sphere, self._sphere_plane), (self._is_polytope, self._polytope_plane)):
            shape_first, plane_first = shaped[i] & self._is_plane[j], self._is_plane[i] & shaped[j]
            k = np.flatnonzero(shape_first | plane_first)
            batched[k] = True
            if len(k):
                flip = plane_first[k]  # A is the plane: the normal points from the other body (B) to it
                part, row = contacts_of(state, i[k], j[k], flip, margin[k])
                parts.append(part)
                rank.append(k[row])
        for k in np.flatnonzero(~batched):
            a, b = int(i[k]), int(j[k])
            found = narrow_phase.contacts(self.shapes[a], state.x[a], state.R[a], self.shapes[b], state.x[b],
                                          state.R[b], margin=margin[k])
            parts.append([response.ContactPoint(a, b, 0.5 * (c.point_a + c.point_b), np.asarray(c.normal),
                                                float(c.distance), c.kind) for c in found])
            rank.append(np.full(len(found), k))
        if not parts:
            return response.ContactSet.of([])
        if len(parts) == 1:
            return response.ContactSet.of(parts[0])
        out = response.ContactSet.concatenate(parts)
        return out[np.argsort(np.concatenate(rank), kind="stable")]

    def _record(self, t, contacts, classes, v_before, v_after, impulse, only=None):
        names = self.system.model.names
        for k, c in enumerate(contacts):
            if only is not None and not only[k]:
                continue
            self.events.append(Event(
                time=float(t), bodies=(names[c.a], names[c.b]), kind=c.kind, impulse=float(impulse[k]),
                classification=classes[k], point=tuple(float(v) for v in c.point),
                normal=tuple(float(v) for v in c.normal), v_rel_before=float(v_before[k]),
                v_rel_after=float(v_after[k])))

    def _resting_wrench(self, state, resting, h):
        """The constant contact forces over h that hold the resting contacts (λ/h), or None; and the length of
        the sub-step they hold for: h, or less when a sliding contact stops within the step (friction)."""
        model = self.system.model
        if not resting:
            return None, h
        f, tau = self.system.force_torque(state)
        J_inv_tau = mat_vec(state.R, model.body_rate(mat_T_vec(state.R, tau)))  # J⁻¹τ = R J0⁻¹ Rᵀ τ
        F = np.concatenate([model.inv_m[:, None] * f, J_inv_tau], axis=1)
        u = response.body_velocities(model, state)
        if self.settings.friction > 0.0:
            return self._friction_wrench(state, resting, u, F, h)
        u_star = u + h * F  # u* = u + h M⁻¹F: where the smooth forces lead
        lam, residual = response.resting_impulses(model, state, resting, u_star)
        self.max_residual = max(self.max_residual, residual)
        if not np.any(lam > 0.0):
            return None, h
        P, H = response.wrench_of(state, resting, lam, model.n)
        return ContactWrench(P / h, H / h, self.radius), h

    def _friction_wrench(self, state, resting, u, F, h):
        """Resting contact with Coulomb friction over h: λ of ``friction.ContactProblem`` for u* = u + h M⁻¹F.

        A held contact with a gap d > 0 (a pivot's point drifts off its circle by O(|ω|² r h²) per
        constant-force step) may approach at d/h: where it carries load it closes the gap over the step, so
        the drift does not add up until the pair counts as apart (then it would fly and land every few
        steps). Where it carries none, the law is met with λ = 0 as before: nothing pulls.

        A contact that slides at the start of the step and sticks at its end stopped within it. Under
        constant kinetic friction its slip s(τ) along the start direction ŝ is linear in τ (velocities are
        affine in τ, the Jacobian is frozen over the step), so it stops at
            τ* = h s(0) / (s(0) − s_kin(h))
        where s_kin(h) is the slip that kinetic friction held on would reach at h. The sub-step then ends at
        the earliest τ*, with the kinetic forces, and the contact sticks from there (a "stick" event).
        """
        model = self.system.model
        problem = friction.ContactProblem.of(model, state, resting, self.settings.friction)
        # only contacts that carried load in the last solve (the same point of A) close their gaps: a landing
        # corner is not pulled down, and round-off gaps at four corners (not those of any rigid motion that
        # keeps them sticking) never make the law unsolvable
        gaps = np.array([c.distance if c.distance > self._touch(c.a, c.b) and self._was_loaded(state, c) else 0.0
                         for c in resting])
        sol = problem.solve(u + h * F, u, closing=gaps / h)
        self.max_residual = max(self.max_residual, sol.residual)
        slip0 = problem.velocities(u)[:, 1:]
        speed0 = np.linalg.norm(slip0, axis=1)
        v_slip = max(TOL_LEAVE * max(self.settings.resting_speed, self.speed_floor), self.speed_floor)
        # a contact stops if it slid: in the last solve (its pair had a sliding contact), or since it landed
        # (its pair was not held). A contact that stuck in the last solve starts the next with a slip of
        # O(|ω|² r h) — the constant-force step leaves a pivot's material point off its circle — which the
        # next solve removes: that is no stop (and would cut every step of a pivot into ever shorter ones).
        slid = (np.array([_pair(c) in self._sliding_pairs for c in resting], dtype=bool).reshape(-1)
                | ~self._held_mask(resting.a, resting.b))
        stopped = np.array([m == friction.STICK for m in sol.modes]) & (speed0 > v_slip) & slid
        span = h
        self._stopping = []
        if np.any(stopped):
            try:
                kinetic = problem.solve(u + h * F, u, keep_sliding=stopped, closing=gaps / h)
                s_end = np.einsum("ki,ki->k", kinetic.velocity[:, 1:], slip0) / np.where(speed0 > 0, speed0, 1.0)
                with np.errstate(divide="ignore", invalid="ignore"):
                    tau = np.where(stopped & (s_end < speed0), h * speed0 / (speed0 - s_end), np.inf)
                k = int(np.argmin(tau))
                short = None
                if 0.0 < tau[k] < h:
                    short = problem.solve(u + tau[k] * F, u, keep_sliding=stopped, closing=gaps / tau[k])
                # the sub-step holds the law if the slip really ran straight to 0 (one contact, or contacts that
                # stop together); where the others change mode on the way, stop at the step's end instead
                if short is not None and short.residual <= TOL_STOP_RESIDUAL * self.speed_floor / TOL_SPEED_ROUNDOFF:
                    sol, span = short, float(tau[k])
                    self.max_residual = max(self.max_residual, sol.residual)
                    self._stopping = [(resting[j], state.R[resting[j].a].T @ (resting[j].point - state.x[resting[j].a]),
                                       float(sol.velocity[j, 0]))
                                      for j in np.flatnonzero(stopped & (tau <= span * (1 + 1e-12)))]
            except friction.FrictionError:
                pass  # no consistent modes with the slip held on (the contact does not simply stop): the step's end
        self._sliding_pairs = {_pair(c) for c, m in zip(resting, sol.modes) if m == friction.SLIDE}
        self._loaded = {}
        for c, lam_n in zip(resting, sol.impulse[:, 0]):
            if lam_n > 0.0:
                self._loaded.setdefault(_pair(c), []).append(state.R[c.a].T @ (c.point - state.x[c.a]))
        impulses = problem.impulses(sol.impulse)
        if not np.any(sol.impulse[:, 0] > 0.0):
            return None, span
        P, H = response.vector_wrench(state, resting, impulses, model.n)
        return ContactWrench(P / span, H / span, self.radius), span

    def _lift_out(self, state, touching):
        """Post-stabilisation: move the bodies (not their velocities) so that no contact penetrates.

        x ← x + Δx,  R ← exp([Δθ]×) R  with (Δx, Δθ) = response.separating_displacement.
        """
        from ..algebra import exp_so3

        dq = response.separating_displacement(self.system.model, state, touching)
        self.lifts += 1
        return state.replace(x=state.x + dq[:, :3], R=exp_so3(dq[:, 3:]) @ state.R)

    def _speed_bound(self, s0, s1, i, j):
        """V ≥ |ḋ| of the pair over the sub-step: relative COM speed + |ω| ρ of each, at both ends (|Δv| is
        convex in time under constant forces; |ω| ≤ √(2 T_rot / I_min), and T_rot is constant in torque-free
        rotation)."""
        model = self.system.model
        bound = 0.0
        for s in (s0, s1):
            v = s.v(model)
            rel = np.linalg.norm(v[i] - v[j])
            spin = 0.0
            for k in (i, j):
                if model.dynamic[k] and self.radius[k] > 0.0:
                    # |ω| ≤ √(2 T_rot / I_min): ω·Jω = 2 T_rot ≥ I_min |ω|² (tighter than |L|/I_min by √(I_max/I_min))
                    L = s.L[k]
                    T_rot = 0.5 * L @ (s.J_inv(model)[k] @ L)
                    I_min = 1.0 / np.max(np.linalg.eigvalsh(model.J0_inv[k]))
                    spin += np.sqrt(2.0 * T_rot / I_min) * self.radius[k]
            bound = max(bound, rel + spin)
        return 1.1 * bound  # 10 % above the bound: the integrator's motion is not exactly the true one

    def _first_impact(self, system, state, end, h, pairs, held, leaving):
        """The earliest time of impact over the pairs ((P, 2)) not held, along the motion, or None.
        held, leaving : pair keys (``_keys``) of the pairs held and of those touching but moving apart."""
        best = None
        keys = self._keys(pairs[:, 0], pairs[:, 1])
        free = ~_member(keys, held)
        leaving = set(leaving.tolist())
        for (i, j), key in zip(pairs[free].tolist(), keys[free].tolist()):
            idx = [i, j]
            sub = _subset_system(system, idx)
            sub0 = _subset_state(state, idx)
            a, b = self.shapes[i], self.shapes[j]

            def d(tau, sub=sub, sub0=sub0, a=a, b=b):
                s = self.motion(sub, sub0, tau) if tau > 0.0 else sub0
                return narrow_phase.distance(a, s.x[0], s.R[0], b, s.x[1], s.R[1])

            horizon = h if best is None else best[0]
            found = first_contact(d, 0.0, horizon, self._speed_bound(state, end, i, j), self._touch(i, j),
                                  method=self.settings.toi, leaving=key in leaving)
            if found is not None and (best is None or found[0] < best[0]):
                best = (found[0], (i, j))
        return best

    def _new_contact_in_held(self, system, state, h, pairs, resting, end=None):
        """For the pairs held by resting forces: the first τ at which a contact point other than the held ones
        penetrates deeper than the contact distance (a box rocking onto its next corner), or None.
        ``end``: the whole system's motion over h if already taken (then the test at h reads it, and only a
        pair with a new point there is searched, by its own motion).

        A held pair's distance stays ~0, so its new contacts cannot be found by the root of the distance;
        they are found by bisection on "does a new point penetrate?", as the slide's Intervallhalbierung.
        A contact point is one of the held ones if it sits at the same place in either body's frame.
        """
        best = None
        # a sphere touches anything convex at one point: no other point can come to penetrate
        pairs = pairs[~(self._is_sphere[pairs[:, 0]] | self._is_sphere[pairs[:, 1]])]
        resting_keys = self._keys(resting.a, resting.b)
        if end is not None and len(pairs):  # the test at h for all pairs at once: search only those with a new point
            pairs = pairs[self._new_point_at(state, end, pairs, resting, resting_keys)]
        for i, j in pairs.tolist():
            held_here = list(resting[resting_keys == self._keys(i, j)])
            if not held_here:
                continue
            idx = [i, j]
            sub = _subset_system(system, idx)
            sub0 = _subset_state(state, idx)
            known = [(sub0.R[0].T @ (c.point - sub0.x[0]), sub0.R[1].T @ (c.point - sub0.x[1])) for c in held_here]
            touch = self._touch(i, j)
            same_place = TOL_SAME_FEATURE * (self.radius[i] + self.radius[j])
            a_shape, b_shape = self.shapes[i], self.shapes[j]

            def new_point_penetrates(tau, sub=sub, sub0=sub0, known=known, touch=touch, same=same_place,
                                     a_shape=a_shape, b_shape=b_shape, idx=idx):
                s = _subset_state(end, idx) if end is not None and tau == h else self.motion(sub, sub0, tau)
                self.narrow_calls += 1
                for c in narrow_phase.contacts(a_shape, s.x[0], s.R[0], b_shape, s.x[1], s.R[1], margin=-touch):
                    p = 0.5 * (c.point_a + c.point_b)
                    ra, rb = s.R[0].T @ (p - s.x[0]), s.R[1].T @ (p - s.x[1])
                    if not any(np.linalg.norm(ra - ka) <= same or np.linalg.norm(rb - kb) <= same
                               for ka, kb in known):
                        return True
                return False

            horizon = h if best is None else best
            if not new_point_penetrates(horizon):
                continue
            lo, hi = 0.0, horizon
            while hi - lo > TOL_BISECTION_TIME:
                mid = 0.5 * (lo + hi)
                if new_point_penetrates(mid):
                    hi = mid
                else:
                    lo = mid
            best = lo
        return best

    def _sphere_plane(self, state, i, j, flip, margin):
        """Contacts of the pairs (i_k, j_k) of a sphere and a plane (the plane is i_k where ``flip``), all at
        once: (ContactSet, the row of each contact's pair)."""
        sphere, plane = np.where(flip, j, i), np.where(flip, i, j)
        n = self._plane_normal[plane]
        hit, on_sphere, on_plane, d = narrow_phase.sphere_plane_arrays(
            state.x[sphere], self.radius[sphere], state.x[plane], n, margin)
        kind = _SPHERE_PLANE_KINDS[flip.astype(int)]
        return response.ContactSet(i[hit], j[hit], (0.5 * (on_sphere + on_plane))[hit],
                                   np.where(flip[:, None], -n, n)[hit], d[hit], kind[hit]), np.flatnonzero(hit)

    def _polytope_plane(self, state, i, j, flip, margin):
        """The same for pairs of a polyhedron and a plane: a vertex–face contact at each vertex within the margin."""
        body, plane = np.where(flip, j, i), np.where(flip, i, j)
        n = self._plane_normal[plane]
        vertices = state.x[body][:, None, :] + np.einsum("mij,mvj->mvi", state.R[body], self._vertices[body])
        row, _, on_body, on_plane, d = narrow_phase.polytope_plane_arrays(
            vertices, self._vertex_valid[body], state.x[plane], n, margin)
        flip = flip[row]
        return response.ContactSet(i[row], j[row], 0.5 * (on_body + on_plane), np.where(flip[:, None], -n[row], n[row]),
                                   d, _POLYTOPE_PLANE_KINDS[flip.astype(int)]), row

    def _new_point_at(self, state, end, pairs, resting, resting_keys):
        """(P,) bool: does a contact point other than the pair's held ones (``resting``, at ``state``)
        penetrate deeper than the contact distance at ``end``? ``new_point_penetrates`` of
        ``_new_contact_in_held`` at h for all pairs at once (resting_keys: sorted, as resting is)."""
        i, j = pairs[:, 0], pairs[:, 1]
        found = self._contacts_now(end, pairs, margin=-self._touch(i, j))
        new = np.zeros(len(pairs), dtype=bool)
        if not len(found):
            return new
        a, b = found.a, found.b
        local_a = mat_T_vec(end.R[a], found.point - end.x[a])  # where the found points sit in A's and B's frames
        local_b = mat_T_vec(end.R[b], found.point - end.x[b])
        keys = self._keys(a, b)
        first, stop = np.searchsorted(resting_keys, keys, "left"), np.searchsorted(resting_keys, keys, "right")
        known = np.zeros(len(found), dtype=bool)
        same = TOL_SAME_FEATURE * (self.radius[a] + self.radius[b])
        for m in range(int(np.max(stop - first, initial=0))):  # the held points of each found one's pair
            k = np.minimum(first + m, len(resting) - 1)
            valid = first + m < stop
            held_a = mat_T_vec(state.R[a], resting.point[k] - state.x[a])
            held_b = mat_T_vec(state.R[b], resting.point[k] - state.x[b])
            known |= valid & ((np.linalg.norm(local_a - held_a, axis=1) <= same)
                              | (np.linalg.norm(local_b - held_b, axis=1) <= same))
        new_keys = np.unique(keys[~known])
        return _member(self._keys(i, j), new_keys)

    # --- one step -------------------------------------------------------------------------------
    def advance(self, state, t, h):
        """s(t) → s(t + h) with every impact inside the step resolved at its time."""
        done = 0.0
        system = self.system
        self._step = h
        if self.speed_floor is None:
            self.speed_floor = TOL_SPEED_ROUNDOFF * self._speed_scale(state, h)
        if t + h <= self._apart_until:  # the broad phase already cleared this step (see below)
            return self.motion(system, state, h)
        for _ in range(MAX_SUBSTEPS):
            rest = h - done
            if rest <= 0.0:
                return state
            predicted = (state.x,) + self._prediction(state, rest)
            pairs = self._broad.pair_array(*predicted)
            if not len(pairs):  # the cheap path: all bodies apart, only the broad phase ran
                self._held = _NO_KEYS
                if done == 0.0:
                    self._clear_ahead(state, t, h)
                return self.motion(system, state, rest)
            touching = self._contacts_now(state, pairs)
            if np.any(touching.distance < -self._touch(touching.a, touching.b)):  # penetrating: lift out, again
                state = self._lift_out(state, touching)
                touching = self._contacts_now(state, pairs)
            held, leaving, resting = _NO_KEYS, _NO_KEYS, touching[:0]
            step_system = system
            span = rest  # the sub-step: the rest of the step, or up to where a sliding contact stops
            self._stopping = []
            if len(touching):
                state, resting = self._respond(state, t + done, touching)
                wrench, span = self._resting_wrench(state, resting, rest)
                if wrench is not None:
                    step_system = System(system.model, system.effects + (wrench,))
                held = _distinct(self._keys(resting.a, resting.b))  # contacts come in the order of their pairs
                if len(resting) < len(touching):
                    leaving = np.setdiff1d(self._keys(touching.a, touching.b), held)
            self._held = held
            end = self.motion(step_system, state, span)
            keys = self._keys(pairs[:, 0], pairs[:, 1])
            if not self._covered(predicted, state, end, span):  # and the pairs along the motion as taken
                keys = np.unique(np.concatenate([keys, self._keys(*self._pairs(state, end, span).T)]))
                pairs = np.stack([keys // system.model.n, keys % system.model.n], axis=1)
            hit = self._first_impact(step_system, state, end, span, pairs, held, leaving)
            if len(held):
                rocking = self._new_contact_in_held(step_system, state, span if hit is None else hit[0],
                                                    pairs[_member(keys, held)], resting, end if hit is None else None)
                if rocking is not None:
                    hit = (rocking, None)
            if hit is None and span < rest:  # a sliding contact stopped: it sticks from here
                self._record_stops(t + done + span, end)
                state = end
                done += span
                self.substeps += 1
                continue
            if hit is None:
                return end
            tau = hit[0]
            state = self.motion(step_system, state, tau) if tau > 0.0 else state
            done += tau
            self.substeps += 1
        raise ContactError(f"more than {MAX_SUBSTEPS} impacts within one step at t = {t:g} s: bounces accumulate "
                           "faster than the step resolves them (raise [contact] resting_speed or lower dt)")

    def _was_loaded(self, state, c):
        """Did this contact (the same point of body A, to within the hold band: a pivot's point drifts by up
        to that in a step) carry load in the last friction solve?"""
        local = state.R[c.a].T @ (c.point - state.x[c.a])
        same = max(TOL_SAME_FEATURE * (self.radius[c.a] + self.radius[c.b]), self._hold(c.a, c.b))
        return any(np.linalg.norm(local - k) <= same for k in self._loaded.get(_pair(c), ()))

    def _record_stops(self, t, state):
        """A "stick" event for each contact whose slip stopped at t: its point is the contact point at t (of the
        pair's contacts now, the one nearest to where A's material point went), v_rel the normal velocity of the
        solve (~0: it rests), the impulse 0 (no impact)."""
        if not self._stopping:
            return
        moved = []
        for c, local, _ in self._stopping:
            carried = state.x[c.a] + state.R[c.a] @ local
            now = self._contacts_now(state, [_pair(c)])
            moved.append(min(now, key=lambda d: np.linalg.norm(d.point - carried)) if now else
                         replace(c, point=carried))
        v = np.array([vn for _, _, vn in self._stopping])
        n = len(moved)
        self._record(t, moved, tuple(STICK for _ in range(n)), v, v, np.zeros(n))
        self.stick_events += n
        self._stopping = []

    def _speed_scale(self, state, h):
        """The largest point speed |v| + |ω|ρ of the state, plus |g|·h, m/s."""
        model = self.system.model
        spin = np.linalg.norm(state.omega(model), axis=1) * self.radius
        return float(np.max(np.linalg.norm(state.v(model), axis=1) + spin) + self._accel * h)

    def _respond(self, state, t, touching):
        """Steps 4–6 at one instant: classify, resolve impacts in rounds, record; returns (state, held).

        Colliding contacts (v_rel < −v_rest) bounce with ε. A contact that then still approaches, slower
        than v_rest, lands: a plastic impact (ε = 0) stops it, and from then on resting forces hold it. So
        nothing sinks: the resting forces start from a contact that no longer approaches.
        """
        model = self.system.model
        v_rest = max(self.settings.resting_speed, self.speed_floor)
        v_leave = max(TOL_LEAVE * v_rest, self.speed_floor)
        v = response.relative_velocities(model, state, touching)
        was_held = self._held_mask(touching.a, touching.b)
        if np.any(v < -v_rest):
            result = response.impact_rounds(model, state, touching, self.settings.restitution, v_rest,
                                            self.settings.friction)
            self.max_residual = max(self.max_residual, result.residual)
            hit = (result.impulse > 0.0) | (v < -v_rest)
            self._record(t, touching, result.classes, result.v_before, result.v_after, result.impulse, only=hit)
            state, v = result.state, result.v_after
        if np.any(v < -v_leave):  # landings too slow to bounce: plastic
            result = response.impact_rounds(model, state, touching, 0.0, v_leave, self.settings.friction)
            self.max_residual = max(self.max_residual, result.residual)
            landed = (result.impulse > 0.0) & (result.v_before < -v_leave) & ~was_held  # a new landing
            self._record(t, touching, tuple(RESTING for _ in touching), result.v_before, result.v_after,
                         result.impulse, only=landed)
            state, v = result.state, result.v_after
        penetrating = touching.distance < -self._touch(touching.a, touching.b)
        # held: not moving apart, or still penetrating. A contact of a pair held in the last stage stays held
        # while it drifts apart slower than v_rest: a pivot's material point leaves its circle by O(|ω|² r h)
        # over a constant-force step, so its contact "separates" at ~|ω|² r h < |g| h = v_rest each step (below
        # v_rest as long as gravity keeps the pivot down). Without this the edge would fly and land again every
        # step, and with friction every landing would cut the step again. Held, a contact that truly opens
        # gets λ = 0 from the complementarity and leaves the contacts when its gap exceeds TOL_HOLD.
        # (Only with friction, where the closing speed of _friction_wrench keeps such a gap from adding up;
        # frictionless, a held gap would drift, so there the edge flies and lands, as docs/contact.md says.)
        hysteresis = was_held & (self.settings.friction > 0.0)
        keep = (v <= np.where(hysteresis, max(v_rest, v_leave), v_leave)) | penetrating
        return state, touching[keep]
