"""The step with collisions: the lecture's loop, with its collision steps in order.

One step of h is ``advance(world, state, memory, t, h) -> (state, memory, events)``: the constant contact
model (``ContactWorld``: shapes, sizes, the integrator's motion, the settings), the state s(t) and what the
last step carried to this one (``ContactMemory``) in; s(t + h), what this step carries to the next, and the
events of the step out. Nothing else is read or kept (MuJoCo's ``mj_step(m, d)``; Box2D-Lite's arbiters).

Each sub-step is a column of stages, the lecture's collision steps in the order they run:

    broad phase: which pairs can meet in what is left of the step      _broad_phase
    contacts of those pairs: points, normals, distances (steps 2, 3)    _touching (lifted out if deep)
    classify by v_rel (4); impulses for the colliding ones (5, 6)        _respond
    resting contacts: forces that hold over the sub-step, λ/h           _resting_forces
    motion with those forces                                            world.motion
    the first event in the sub-step: an impact (step 1), a new corner   _first_event
        that comes down, or a slide that stops
    … and again from that event, until the step is done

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
from ..dynamics import System
from ..effects import Gravity
from ..state import State
from ..trajectory import Event
from . import broad_phase, friction, narrow_phase, response
from .impulse import COLLIDING, RESTING, SEPARATING
from .shapes import from_spec
from .time_of_impact import TOL_BISECTION_TIME, first_contact

from . import CollisionError

__all__ = ["ContactWrench", "ContactWorld", "ContactMemory", "ContactTally", "advance", "ContactSettings", "exact_motion", "TOL_TOUCH", "MAX_SUBSTEPS",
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
    with friction at least v_rest·h, the distance the velocity hysteresis of ``_respond`` lets a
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


# --- the constant model and the memory ------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ContactWorld:
    """What contact needs of the model, derived once: the system, the motion, the settings, and per body its
    shape, bounding radius ρ (m; 0 for a plane), gravity and the padded vertex table of the batched narrow
    phase. Never changes during a run (MuJoCo's mjModel beside mjData).

    system   : the constant model and the force effects (``dynamics.System``)
    motion   : motion(system, state, h) -> State, the integrator's step or the closed form
    settings : ContactSettings
    """

    system: System
    motion: object
    settings: ContactSettings
    shapes: tuple
    radius: np.ndarray  # (N,) bounding radii ρ, m (0 for planes)
    g: np.ndarray  # (N, 3) gravity of each moving body, m/s² (0 for static ones)
    accel: float  # |g|, m/s²: the scale of the path's sag
    damping: float  # linear damping rate, 1/s (0 without damping)
    broad: object  # broad_phase.BroadPhase of the shapes
    touch_margin: np.ndarray  # (N,) TOL_TOUCH · 2ρ: the broad phase's contact distance
    is_sphere: np.ndarray  # (N,) bool
    is_plane: np.ndarray  # (N,) bool
    is_polytope: np.ndarray  # (N,) bool: box or convex
    plane_normal: np.ndarray  # (N, 3) outward normal of each plane (0 for other bodies)
    vertices: np.ndarray  # (N, V, 3) body-frame vertices, padded to the most
    vertex_valid: np.ndarray  # (N, V) bool: which of them are real

    @classmethod
    def of(cls, system, motion, settings):
        model = system.model
        shapes = tuple(from_spec(s) for s in model.shapes)
        radius = np.array([0.0 if s.kind == "plane" else s.bounding_radius for s in shapes])
        g = [np.asarray(e.g, dtype=float) for e in system.effects if isinstance(e, Gravity)]
        is_sphere = np.array([s.kind == "sphere" for s in shapes], dtype=bool)
        is_plane = np.array([s.kind == "plane" for s in shapes], dtype=bool)
        is_polytope = ~(is_sphere | is_plane)
        most = max([len(s.vertices) for s in shapes if s.kind not in ("sphere", "plane")], default=0)
        vertices = np.zeros((len(shapes), most, 3))
        vertex_valid = np.zeros((len(shapes), most), dtype=bool)
        for k in np.flatnonzero(is_polytope):
            count = len(shapes[k].vertices)
            vertices[k, :count] = shapes[k].vertices
            vertex_valid[k, :count] = True
        return cls(
            system=system, motion=motion, settings=settings, shapes=shapes, radius=radius,
            g=np.where(model.dynamic[:, None], sum(g, np.zeros(3))[None, :], 0.0),
            accel=float(sum(np.linalg.norm(x) for x in g)),
            damping=sum(e.linear for e in system.effects if hasattr(e, "linear")),
            broad=broad_phase.BroadPhase(list(shapes), model.dynamic),
            touch_margin=TOL_TOUCH * 2.0 * radius + 1e-300,
            is_sphere=is_sphere, is_plane=is_plane, is_polytope=is_polytope,
            plane_normal=np.array([s.normal if s.kind == "plane" else np.zeros(3) for s in shapes],
                                  dtype=float).reshape(-1, 3),
            vertices=vertices, vertex_valid=vertex_valid)

    def with_motion(self, motion):
        """The same world stepped by another motion (the bench times the integrator's bare step)."""
        return replace(self, motion=motion)


@dataclass(frozen=True)
class ContactTally:
    """Counters of a run, carried with the memory so that a resumed run reports what one straight run would."""

    substeps: int = 0  # sub-steps cut by an event (impact, new corner, stop)
    narrow_calls: int = 0  # narrow-phase calls (0 when all bodies stay apart)
    lifts: int = 0  # post-stabilisation moves of penetrating contacts
    stick_events: int = 0  # sliding contacts that stopped within a step (and stick from then on)
    impacts: int = 0  # events other than stops
    max_residual: float = 0.0  # largest complementarity residual of any solve, m/s


@dataclass(frozen=True, eq=False)
class ContactMemory:
    """Everything one step carries to the next (frozen; a new one is returned by each ``advance``).

    held         : (H,) sorted pair keys (min·N + max) of the pairs held by resting forces at the step's end
    loaded       : {pair (i, j): ((3,) points of A in its body frame, …)} that carried load in the last
                   friction solve: they close their gaps (``_friction_forces``)
    sliding      : frozenset of pairs with a sliding contact in the last friction solve
    apart_until  : s, time up to which the broad phase has cleared every pair (−inf: none)
    horizon      : s, how far the broad phase looked ahead last while everything was apart
    speed_floor  : m/s, the round-off level of v_rel (None until the first step sets it from its state)
    tally        : ContactTally, the run's counters
    """

    held: np.ndarray = field(default_factory=lambda: _NO_KEYS)
    loaded: dict = field(default_factory=dict)
    sliding: frozenset = frozenset()
    apart_until: float = -np.inf
    horizon: float = 0.0
    speed_floor: float | None = None
    tally: ContactTally = ContactTally()

    def to_arrays(self):
        """The memory as named numpy arrays (for a trajectory file): exact, so a resumed run is bit-identical."""
        loaded = [(i, j, p) for (i, j), points in sorted(self.loaded.items()) for p in points]
        t = self.tally
        return {
            "held": np.asarray(self.held, dtype=np.int64),
            "loaded_pairs": np.array([(i, j) for i, j, _ in loaded], dtype=np.int64).reshape(-1, 2),
            "loaded_points": np.array([p for _, _, p in loaded], dtype=float).reshape(-1, 3),
            "sliding": np.array(sorted(self.sliding), dtype=np.int64).reshape(-1, 2),
            "clock": np.array([self.apart_until, self.horizon,
                               np.nan if self.speed_floor is None else self.speed_floor, t.max_residual]),
            "counts": np.array([t.substeps, t.narrow_calls, t.lifts, t.stick_events, t.impacts], dtype=np.int64),
        }

    @classmethod
    def from_arrays(cls, a):
        """The inverse of ``to_arrays``."""
        loaded = {}
        for (i, j), p in zip(np.asarray(a["loaded_pairs"]).tolist(), np.asarray(a["loaded_points"], dtype=float)):
            loaded.setdefault((i, j), []).append(p)
        apart_until, horizon, floor, residual = (float(v) for v in a["clock"])
        substeps, narrow, lifts, sticks, impacts = (int(v) for v in a["counts"])
        return cls(held=np.asarray(a["held"], dtype=int), loaded=loaded,
                   sliding=frozenset(tuple(p) for p in np.asarray(a["sliding"]).tolist()),
                   apart_until=apart_until, horizon=horizon, speed_floor=None if np.isnan(floor) else floor,
                   tally=ContactTally(substeps, narrow, lifts, sticks, impacts, residual))


class _Step:
    """The scratch of one ``advance``: the memory as it changes within the step, the counters and the
    events of the step, and what a stage hands the next (``stopping``). Built from a memory, read off as
    the next one; nothing of it outlives the step."""

    def __init__(self, world, memory, h):
        self.world = world
        self.h = h  # the step being taken, s
        self.held = memory.held  # the pairs held in the last stage; ``_respond`` sets this stage's
        self.held_before = memory.held  # the pairs held before this stage (``_friction_forces`` reads it)
        self.loaded = memory.loaded
        self.sliding = memory.sliding
        self.apart_until = memory.apart_until
        self.horizon = memory.horizon
        self.speed_floor = memory.speed_floor
        t = memory.tally
        self.substeps, self.narrow_calls, self.lifts = t.substeps, t.narrow_calls, t.lifts
        self.stick_events, self.impacts, self.max_residual = t.stick_events, t.impacts, t.max_residual
        self.events = []
        self.stopping = []  # contacts whose slip stops at the end of the current sub-step

    def memory(self):
        return ContactMemory(
            held=self.held, loaded=self.loaded, sliding=self.sliding, apart_until=self.apart_until,
            horizon=self.horizon, speed_floor=self.speed_floor,
            tally=ContactTally(self.substeps, self.narrow_calls, self.lifts, self.stick_events,
                               self.impacts + len(self.events) - sum(e.classification == STICK for e in self.events),
                               self.max_residual))

    def residual(self, value):
        self.max_residual = max(self.max_residual, value)


# --- one step: the column -------------------------------------------------------------------------------

def advance(world, state, memory, t, h):
    """s(t), memory → s(t + h), memory, events: one step of h with every impact inside it resolved at its time.

    world : ContactWorld (constant);  state : State at t;  memory : ContactMemory of the last step (a fresh
    ``ContactMemory()`` at the start of a run);  t, h : s.  -> (State at t + h, ContactMemory, tuple of Event)
    """
    step = _Step(world, memory, h)
    if step.speed_floor is None:  # the round-off level of v_rel, from the scene's speeds at the start
        step.speed_floor = TOL_SPEED_ROUNDOFF * _speed_scale(world, state, h)
    if t + h <= step.apart_until:  # the broad phase already cleared this step
        return world.motion(world.system, state, h), step.memory(), ()
    done = 0.0
    for _ in range(MAX_SUBSTEPS):
        rest = h - done
        if rest <= 0.0:
            return state, step.memory(), tuple(step.events)
        # broad phase: the pairs that can meet over what is left of the step
        predicted, pairs = _broad_phase(world, state, rest)
        if not len(pairs):  # the cheap path: all bodies apart, only the broad phase ran
            step.held = _NO_KEYS
            if done == 0.0:
                _clear_ahead(step, state, t, h)
            return world.motion(world.system, state, rest), step.memory(), tuple(step.events)
        # contacts of those pairs (steps 2, 3); a penetration is lifted out, positions only
        state, touching = _touching(step, state, pairs)
        # classify by v_rel (step 4), impulses for the colliding ones (steps 5, 6); which contacts rest
        state, resting, leaving = _respond(step, state, t + done, touching)
        # resting contacts: the forces that hold them over the sub-step (to where a slide stops)
        forces, span = _resting_forces(step, state, resting, rest)
        # the motion under those forces
        moved = world.system if forces is None else System(world.system.model, world.system.effects + (forces,))
        end = world.motion(moved, state, span)
        # the first event in the sub-step: an impact (step 1), a new corner coming down, a slide that stops
        hit, stops = _first_event(step, moved, state, end, span, rest, predicted, pairs, resting, leaving)
        if stops:  # a sliding contact stopped: it sticks from here
            _record_stops(step, t + done + span, end)
            state, done = end, done + span
        elif hit is None:
            return end, step.memory(), tuple(step.events)
        else:
            state = world.motion(moved, state, hit) if hit > 0.0 else state
            done += hit
        step.substeps += 1
    raise ContactError(f"more than {MAX_SUBSTEPS} impacts within one step at t = {t:g} s: bounces accumulate "
                       "faster than the step resolves them (raise [contact] resting_speed or lower dt)")


# --- the stages -----------------------------------------------------------------------------------------

def _broad_phase(world, state, h):
    """The pairs (P, 2) that can meet over the sub-step h from ``state``, and the prediction they came from
    (x0, x1, margin), which ``_first_event`` checks the motion as taken against."""
    predicted = (state.x,) + _prediction(world, state, h)
    return predicted, world.broad.pair_array(*predicted)


def _touching(step, state, pairs):
    """Steps 2 and 3 for the candidate pairs: their contacts now; if one penetrates deeper than the contact
    distance, the bodies are lifted out (``_lift_out``) and the contacts found again. -> (state, contacts)"""
    world = step.world
    touching = _contacts_now(step, state, pairs)
    if np.any(touching.distance < -_touch(world, touching.a, touching.b)):  # penetrating: lift out, again
        state = _lift_out(step, state, touching)
        touching = _contacts_now(step, state, pairs)
    return state, touching


def _first_event(step, system, state, end, span, rest, predicted, pairs, resting, leaving):
    """The first event over the sub-step from ``state`` to ``end`` (span): the time τ of the first impact of
    a pair not held, or of a new contact point of a held pair (a box rocking onto its next corner), or None;
    and whether the sub-step ends at a stop instead (span < rest and nothing earlier). -> (τ or None, stops)"""
    world = step.world
    keys = _keys(world, pairs[:, 0], pairs[:, 1])
    if not _covered(world, predicted, state, end, span):  # and the pairs along the motion as taken
        keys = np.unique(np.concatenate([keys, _keys(world, *_pairs(world, state, end, span).T)]))
        pairs = np.stack([keys // world.system.model.n, keys % world.system.model.n], axis=1)
    held = step.held
    hit = _first_impact(step, system, state, end, span, pairs, held, leaving)
    if len(held):
        rocking = _new_contact_in_held(step, system, state, span if hit is None else hit, pairs[_member(keys, held)],
                                       resting, end if hit is None else None)
        if rocking is not None:
            hit = rocking
    return hit, hit is None and span < rest


# --- broad phase ----------------------------------------------------------------------------------------

def _pairs(world, s0, s1, h):
    """Broad phase over the sub-step from s0 to s1 (positions), grown by the path's sag and contact distance."""
    sag = world.accel * h * h / 8.0  # a parabola leaves its chord by at most a h²/8
    return world.broad.pair_array(s0.x, s1.x, sag + world.touch_margin)


def _prediction(world, state, h):
    """Where the broad phase looks before a sub-step is taken: each COM from x to the ballistic
    x + h v + ½ h² g, grown by the path's sag a h²/8 and by a h² for the integrator's deviation from it
    (first-order methods are off by O(a h²)), a = |g| + (damping rate)·|v| per body. -> (x1, margin)."""
    v = state.v(world.system.model)
    a = world.accel + (world.damping * np.linalg.norm(v, axis=1) if world.damping else 0.0)
    return state.x + h * v + 0.5 * h * h * world.g, 1.125 * a * h * h + world.touch_margin


def _predicted_pairs(world, state, h):
    """Broad phase over a sub-step before it is taken (``_prediction``)."""
    return world.broad.pair_array(state.x, *_prediction(world, state, h))


def _covered(world, predicted, s0, s1, h):
    """Did the prediction's swept spheres contain those of the motion as taken from s0 to s1 over h
    (``_pairs``), so that the broad phase along the motion can find no pair it did not?

    predicted = (x0, x1, margin). The segments x0 → x1 and s0.x → s1.x are, at each fraction of the way,
    at most δ = max(|Δx0|, |Δx1|) apart; so the taken capsule (radius ρ + m) lies in the predicted one
    (radius ρ + margin) if δ + m ≤ margin, and then so do their boxes and their reach towards a plane.
    """
    x0, x1, margin = predicted
    m = world.accel * h * h / 8.0 + world.touch_margin
    delta = np.maximum(np.linalg.norm(s0.x - x0, axis=1), np.linalg.norm(s1.x - x1, axis=1))
    return bool(np.all(delta + m <= margin))


def _clear_ahead(step, state, t, h):
    """Look further ahead while everything is apart: if the predicted boxes over a horizon H of many steps
    meet no pair, no broad phase is needed until t + H. H doubles from 2h up to APART_HORIZON_STEPS steps
    while it stays clear, and starts again at 2h after any step that was not. The prediction's margins
    (sag and the integrator's O(a H²) deviation from the ballistic path) hold over H as over one step."""
    H = min(max(2.0 * step.horizon, 2.0 * h), APART_HORIZON_STEPS * h)
    if not len(_predicted_pairs(step.world, state, H)):
        step.apart_until, step.horizon = t + H, H
    else:
        step.horizon = h


def _touch(world, i, j):
    return TOL_TOUCH * (world.radius[i] + world.radius[j])


def _hold(step, i, j):
    return hold_band(step.world.radius[i] + step.world.radius[j], step.world.settings, step.h)


def _keys(world, a, b):
    """One integer per unordered body pair (arrays a, b): min·N + max."""
    return np.minimum(a, b) * world.system.model.n + np.maximum(a, b)


def _held_mask(step, a, b):
    """(K,) bool: was the pair (a_k, b_k) held by resting forces in the previous stage?"""
    return _member(_keys(step.world, a, b), step.held)


# --- contacts (steps 2, 3) ------------------------------------------------------------------------------

def _contacts_now(step, state, pairs, margin=None):
    """Steps 2 and 3: all contact points of the touching pairs ((P, 2), rows i < j), as a
    response.ContactSet in the order of the pairs. A held pair keeps its contacts within the hold band,
    another within the touching distance. Sphere–plane and polyhedron–plane pairs (many bodies on the
    ground) are found in one vectorised call each, the others pair by pair. ``margin``: (P,) instead of
    those distances."""
    world = step.world
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    i, j = pairs[:, 0], pairs[:, 1]
    step.narrow_calls += len(pairs)
    if margin is None:
        margin = np.where(_held_mask(step, i, j), _hold(step, i, j), _touch(world, i, j))
    parts, rank = [], []
    batched = np.zeros(len(pairs), dtype=bool)
    for shaped, contacts_of in ((world.is_sphere, _sphere_plane), (world.is_polytope, _polytope_plane)):
        shape_first, plane_first = shaped[i] & world.is_plane[j], world.is_plane[i] & shaped[j]
        k = np.flatnonzero(shape_first | plane_first)
        batched[k] = True
        if len(k):
            flip = plane_first[k]  # A is the plane: the normal points from the other body (B) to it
            part, row = contacts_of(world, state, i[k], j[k], flip, margin[k])
            parts.append(part)
            rank.append(k[row])
    for k in np.flatnonzero(~batched):
        a, b = int(i[k]), int(j[k])
        found = narrow_phase.contacts(world.shapes[a], state.x[a], state.R[a], world.shapes[b], state.x[b],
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


def _sphere_plane(world, state, i, j, flip, margin):
    """Contacts of the pairs (i_k, j_k) of a sphere and a plane (the plane is i_k where ``flip``), all at
    once: (ContactSet, the row of each contact's pair)."""
    sphere, plane = np.where(flip, j, i), np.where(flip, i, j)
    n = world.plane_normal[plane]
    hit, on_sphere, on_plane, d = narrow_phase.sphere_plane_arrays(
        state.x[sphere], world.radius[sphere], state.x[plane], n, margin)
    kind = _SPHERE_PLANE_KINDS[flip.astype(int)]
    return response.ContactSet(i[hit], j[hit], (0.5 * (on_sphere + on_plane))[hit],
                               np.where(flip[:, None], -n, n)[hit], d[hit], kind[hit]), np.flatnonzero(hit)


def _polytope_plane(world, state, i, j, flip, margin):
    """The same for pairs of a polyhedron and a plane: a vertex–face contact at each vertex within the margin."""
    body, plane = np.where(flip, j, i), np.where(flip, i, j)
    n = world.plane_normal[plane]
    vertices = state.x[body][:, None, :] + np.einsum("mij,mvj->mvi", state.R[body], world.vertices[body])
    row, _, on_body, on_plane, d = narrow_phase.polytope_plane_arrays(
        vertices, world.vertex_valid[body], state.x[plane], n, margin)
    flip = flip[row]
    return response.ContactSet(i[row], j[row], 0.5 * (on_body + on_plane), np.where(flip[:, None], -n[row], n[row]),
                               d, _POLYTOPE_PLANE_KINDS[flip.astype(int)]), row


def _lift_out(step, state, touching):
    """Post-stabilisation: move the bodies (not their velocities) so that no contact penetrates.

    x ← x + Δx,  R ← exp([Δθ]×) R  with (Δx, Δθ) = response.separating_displacement.
    """
    from ..algebra import exp_so3

    dq = response.separating_displacement(step.world.system.model, state, touching)
    step.lifts += 1
    return state.replace(x=state.x + dq[:, :3], R=exp_so3(dq[:, 3:]) @ state.R)


# --- classify and impulses (steps 4–6) ------------------------------------------------------------------

def _respond(step, state, t, touching):
    """Steps 4–6 at one instant: classify, resolve impacts in rounds, record; returns (state, the contacts
    held by resting forces from here, the keys of the pairs that touch but move apart).

    Colliding contacts (v_rel < −v_rest) bounce with ε. A contact that then still approaches, slower
    than v_rest, lands: a plastic impact (ε = 0) stops it, and from then on resting forces hold it. So
    nothing sinks: the resting forces start from a contact that no longer approaches.
    """
    world = step.world
    step.held_before = step.held
    if not len(touching):
        step.held = _NO_KEYS
        return state, touching[:0], _NO_KEYS
    model, settings = world.system.model, world.settings
    v_rest = max(settings.resting_speed, step.speed_floor)
    v_leave = max(TOL_LEAVE * v_rest, step.speed_floor)
    v = response.relative_velocities(model, state, touching)
    was_held = _held_mask(step, touching.a, touching.b)
    if np.any(v < -v_rest):
        result = response.impact_rounds(model, state, touching, settings.restitution, v_rest, settings.friction)
        step.residual(result.residual)
        hit = (result.impulse > 0.0) | (v < -v_rest)
        _record(step, t, touching, result.classes, result.v_before, result.v_after, result.impulse, only=hit)
        state, v = result.state, result.v_after
    if np.any(v < -v_leave):  # landings too slow to bounce: plastic
        result = response.impact_rounds(model, state, touching, 0.0, v_leave, settings.friction)
        step.residual(result.residual)
        landed = (result.impulse > 0.0) & (result.v_before < -v_leave) & ~was_held  # a new landing
        _record(step, t, touching, tuple(RESTING for _ in touching), result.v_before, result.v_after,
                result.impulse, only=landed)
        state, v = result.state, result.v_after
    penetrating = touching.distance < -_touch(world, touching.a, touching.b)
    # held: not moving apart, or still penetrating. A contact of a pair held in the last stage stays held
    # while it drifts apart slower than v_rest: a pivot's material point leaves its circle by O(|ω|² r h)
    # over a constant-force step, so its contact "separates" at ~|ω|² r h < |g| h = v_rest each step (below
    # v_rest as long as gravity keeps the pivot down). Without this the edge would fly and land again every
    # step, and with friction every landing would cut the step again. Held, a contact that truly opens
    # gets λ = 0 from the complementarity and leaves the contacts when its gap exceeds TOL_HOLD.
    # (Only with friction, where the closing speed of _friction_forces keeps such a gap from adding up;
    # frictionless, a held gap would drift, so there the edge flies and lands, as docs/contact.md says.)
    hysteresis = was_held & (settings.friction > 0.0)
    keep = (v <= np.where(hysteresis, max(v_rest, v_leave), v_leave)) | penetrating
    resting = touching[keep]
    held = _distinct(_keys(world, resting.a, resting.b))  # contacts come in the order of their pairs
    leaving = np.setdiff1d(_keys(world, touching.a, touching.b), held) if len(resting) < len(touching) else _NO_KEYS
    step.held = held
    return state, resting, leaving


def _record(step, t, contacts, classes, v_before, v_after, impulse, only=None):
    names = step.world.system.model.names
    for k, c in enumerate(contacts):
        if only is not None and not only[k]:
            continue
        step.events.append(Event(
            time=float(t), bodies=(names[c.a], names[c.b]), kind=c.kind, impulse=float(impulse[k]),
            classification=classes[k], point=tuple(float(v) for v in c.point),
            normal=tuple(float(v) for v in c.normal), v_rel_before=float(v_before[k]),
            v_rel_after=float(v_after[k])))


def _speed_scale(world, state, h):
    """The largest point speed |v| + |ω|ρ of the state, plus |g|·h, m/s."""
    model = world.system.model
    spin = np.linalg.norm(state.omega(model), axis=1) * world.radius
    return float(np.max(np.linalg.norm(state.v(model), axis=1) + spin) + world.accel * h)


# --- resting contact ------------------------------------------------------------------------------------

def _resting_forces(step, state, resting, h):
    """The constant contact forces over h that hold the resting contacts (λ/h), or None; and the length of
    the sub-step they hold for: h, or less when a sliding contact stops within the step (friction)."""
    world = step.world
    model = world.system.model
    step.stopping = []
    if not resting:
        return None, h
    f, tau = world.system.force_torque(state)
    J_inv_tau = mat_vec(state.R, model.body_rate(mat_T_vec(state.R, tau)))  # J⁻¹τ = R J0⁻¹ Rᵀ τ
    F = np.concatenate([model.inv_m[:, None] * f, J_inv_tau], axis=1)
    u = response.body_velocities(model, state)
    if world.settings.friction > 0.0:
        return _friction_forces(step, state, resting, u, F, h)
    u_star = u + h * F  # u* = u + h M⁻¹F: where the smooth forces lead
    lam, residual = response.resting_impulses(model, state, resting, u_star)
    step.residual(residual)
    if not np.any(lam > 0.0):
        return None, h
    P, H = response.wrench_of(state, resting, lam, model.n)
    return ContactWrench(P / h, H / h, world.radius), h


def _was_loaded(step, state, c):
    """Did this contact (the same point of body A, to within the hold band: a pivot's point drifts by up
    to that in a step) carry load in the last friction solve?"""
    world = step.world
    local = state.R[c.a].T @ (c.point - state.x[c.a])
    same = max(TOL_SAME_FEATURE * (world.radius[c.a] + world.radius[c.b]), _hold(step, c.a, c.b))
    return any(np.linalg.norm(local - k) <= same for k in step.loaded.get(_pair(c), ()))


def _friction_forces(step, state, resting, u, F, h):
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
    world = step.world
    model, settings = world.system.model, world.settings
    problem = friction.ContactProblem.of(model, state, resting, settings.friction)
    # only contacts that carried load in the last solve (the same point of A) close their gaps: a landing
    # corner is not pulled down, and round-off gaps at four corners (not those of any rigid motion that
    # keeps them sticking) never make the law unsolvable
    gaps = np.array([c.distance if c.distance > _touch(world, c.a, c.b) and _was_loaded(step, state, c) else 0.0
                     for c in resting])
    sol = problem.solve(u + h * F, u, closing=gaps / h)
    step.residual(sol.residual)
    slip0 = problem.velocities(u)[:, 1:]
    speed0 = np.linalg.norm(slip0, axis=1)
    v_slip = max(TOL_LEAVE * max(settings.resting_speed, step.speed_floor), step.speed_floor)
    # a contact stops if it slid: in the last solve (its pair had a sliding contact), or since it landed
    # (its pair was not held). A contact that stuck in the last solve starts the next with a slip of
    # O(|ω|² r h) — the constant-force step leaves a pivot's material point off its circle — which the
    # next solve removes: that is no stop (and would cut every step of a pivot into ever shorter ones).
    # (The pairs held are those of the previous stage: ``_respond`` set step.held to this stage's, which
    # are exactly the pairs of ``resting``; so "not held" is read from the memory the stage started with.)
    slid = (np.array([_pair(c) in step.sliding for c in resting], dtype=bool).reshape(-1)
            | ~_member(_keys(world, resting.a, resting.b), step.held_before))
    stopped = np.array([m == friction.STICK for m in sol.modes]) & (speed0 > v_slip) & slid
    span = h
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
            if short is not None and short.residual <= TOL_STOP_RESIDUAL * step.speed_floor / TOL_SPEED_ROUNDOFF:
                sol, span = short, float(tau[k])
                step.residual(sol.residual)
                step.stopping = [(resting[j], state.R[resting[j].a].T @ (resting[j].point - state.x[resting[j].a]),
                                  float(sol.velocity[j, 0]))
                                 for j in np.flatnonzero(stopped & (tau <= span * (1 + 1e-12)))]
        except friction.FrictionError:
            pass  # no consistent modes with the slip held on (the contact does not simply stop): the step's end
    step.sliding = frozenset(_pair(c) for c, m in zip(resting, sol.modes) if m == friction.SLIDE)
    loaded = {}
    for c, lam_n in zip(resting, sol.impulse[:, 0]):
        if lam_n > 0.0:
            loaded.setdefault(_pair(c), []).append(state.R[c.a].T @ (c.point - state.x[c.a]))
    step.loaded = loaded
    impulses = problem.impulses(sol.impulse)
    if not np.any(sol.impulse[:, 0] > 0.0):
        return None, span
    P, H = response.vector_wrench(state, resting, impulses, model.n)
    return ContactWrench(P / span, H / span, world.radius), span


def _record_stops(step, t, state):
    """A "stick" event for each contact whose slip stopped at t: its point is the contact point at t (of the
    pair's contacts now, the one nearest to where A's material point went), v_rel the normal velocity of the
    solve (~0: it rests), the impulse 0 (no impact)."""
    if not step.stopping:
        return
    moved = []
    for c, local, _ in step.stopping:
        carried = state.x[c.a] + state.R[c.a] @ local
        now = _contacts_now(step, state, [_pair(c)])
        moved.append(min(now, key=lambda d: np.linalg.norm(d.point - carried)) if now else
                     replace(c, point=carried))
    v = np.array([vn for _, _, vn in step.stopping])
    n = len(moved)
    _record(step, t, moved, tuple(STICK for _ in range(n)), v, v, np.zeros(n))
    step.stick_events += n
    step.stopping = []


# --- the first event (step 1) ---------------------------------------------------------------------------

def _speed_bound(world, s0, s1, i, j):
    """V ≥ |ḋ| of the pair over the sub-step: relative COM speed + |ω| ρ of each, at both ends (|Δv| is
    convex in time under constant forces; |ω| ≤ √(2 T_rot / I_min), and T_rot is constant in torque-free
    rotation)."""
    model = world.system.model
    bound = 0.0
    for s in (s0, s1):
        v = s.v(model)
        rel = np.linalg.norm(v[i] - v[j])
        spin = 0.0
        for k in (i, j):
            if model.dynamic[k] and world.radius[k] > 0.0:
                # |ω| ≤ √(2 T_rot / I_min): ω·Jω = 2 T_rot ≥ I_min |ω|² (tighter than |L|/I_min by √(I_max/I_min))
                L = s.L[k]
                T_rot = 0.5 * L @ (s.J_inv(model)[k] @ L)
                I_min = 1.0 / np.max(np.linalg.eigvalsh(model.J0_inv[k]))
                spin += np.sqrt(2.0 * T_rot / I_min) * world.radius[k]
        bound = max(bound, rel + spin)
    return 1.1 * bound  # 10 % above the bound: the integrator's motion is not exactly the true one


def _first_impact(step, system, state, end, h, pairs, held, leaving):
    """The earliest time of impact over the pairs ((P, 2)) not held, along the motion, or None.
    held, leaving : pair keys (``_keys``) of the pairs held and of those touching but moving apart."""
    world = step.world
    best = None
    keys = _keys(world, pairs[:, 0], pairs[:, 1])
    free = ~_member(keys, held)
    leaving = set(leaving.tolist())
    for (i, j), key in zip(pairs[free].tolist(), keys[free].tolist()):
        idx = [i, j]
        sub = system.subset(idx)
        sub0 = state.subset(idx)
        a, b = world.shapes[i], world.shapes[j]

        def d(tau, sub=sub, sub0=sub0, a=a, b=b):
            s = world.motion(sub, sub0, tau) if tau > 0.0 else sub0
            return narrow_phase.distance(a, s.x[0], s.R[0], b, s.x[1], s.R[1])

        horizon = h if best is None else best
        found = first_contact(d, 0.0, horizon, _speed_bound(world, state, end, i, j), _touch(world, i, j),
                              method=world.settings.toi, leaving=key in leaving)
        if found is not None and (best is None or found[0] < best):
            best = found[0]
    return best


def _new_contact_in_held(step, system, state, h, pairs, resting, end=None):
    """For the pairs held by resting forces: the first τ at which a contact point other than the held ones
    penetrates deeper than the contact distance (a box rocking onto its next corner), or None.
    ``end``: the whole system's motion over h if already taken (then the test at h reads it, and only a
    pair with a new point there is searched, by its own motion).

    A held pair's distance stays ~0, so its new contacts cannot be found by the root of the distance;
    they are found by bisection on "does a new point penetrate?", as the slide's Intervallhalbierung.
    A contact point is one of the held ones if it sits at the same place in either body's frame.
    """
    world = step.world
    best = None
    # a sphere touches anything convex at one point: no other point can come to penetrate
    pairs = pairs[~(world.is_sphere[pairs[:, 0]] | world.is_sphere[pairs[:, 1]])]
    resting_keys = _keys(world, resting.a, resting.b)
    if end is not None and len(pairs):  # the test at h for all pairs at once: search only those with a new point
        pairs = pairs[_new_point_at(step, state, end, pairs, resting, resting_keys)]
    for i, j in pairs.tolist():
        held_here = list(resting[resting_keys == _keys(world, i, j)])
        if not held_here:
            continue
        idx = [i, j]
        sub = system.subset(idx)
        sub0 = state.subset(idx)
        known = [(sub0.R[0].T @ (c.point - sub0.x[0]), sub0.R[1].T @ (c.point - sub0.x[1])) for c in held_here]
        touch = _touch(world, i, j)
        same_place = TOL_SAME_FEATURE * (world.radius[i] + world.radius[j])
        a_shape, b_shape = world.shapes[i], world.shapes[j]

        def new_point_penetrates(tau, sub=sub, sub0=sub0, known=known, touch=touch, same=same_place,
                                 a_shape=a_shape, b_shape=b_shape, idx=idx):
            s = end.subset(idx) if end is not None and tau == h else world.motion(sub, sub0, tau)
            step.narrow_calls += 1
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


def _new_point_at(step, state, end, pairs, resting, resting_keys):
    """(P,) bool: does a contact point other than the pair's held ones (``resting``, at ``state``)
    penetrate deeper than the contact distance at ``end``? ``new_point_penetrates`` of
    ``_new_contact_in_held`` at h for all pairs at once (resting_keys: sorted, as resting is)."""
    world = step.world
    i, j = pairs[:, 0], pairs[:, 1]
    found = _contacts_now(step, end, pairs, margin=-_touch(world, i, j))
    new = np.zeros(len(pairs), dtype=bool)
    if not len(found):
        return new
    a, b = found.a, found.b
    local_a = mat_T_vec(end.R[a], found.point - end.x[a])  # where the found points sit in A's and B's frames
    local_b = mat_T_vec(end.R[b], found.point - end.x[b])
    keys = _keys(world, a, b)
    first, stop = np.searchsorted(resting_keys, keys, "left"), np.searchsorted(resting_keys, keys, "right")
    known = np.zeros(len(found), dtype=bool)
    same = TOL_SAME_FEATURE * (world.radius[a] + world.radius[b])
    for m in range(int(np.max(stop - first, initial=0))):  # the held points of each found one's pair
        k = np.minimum(first + m, len(resting) - 1)
        valid = first + m < stop
        held_a = mat_T_vec(state.R[a], resting.point[k] - state.x[a])
        held_b = mat_T_vec(state.R[b], resting.point[k] - state.x[b])
        known |= valid & ((np.linalg.norm(local_a - held_a, axis=1) <= same)
                          | (np.linalg.norm(local_b - held_b, axis=1) <= same))
    new_keys = np.unique(keys[~known])
    return _member(_keys(world, i, j), new_keys)
