"""The step with collisions: the lecture's loop, with its collision steps in order.

One step of h is ``advance(world, state, memory, t, h) -> (state, memory, events)``: the constant contact
model (``ContactWorld``: shapes, sizes, the integrator's motion, the settings), the state s(t) and what the
last step carried to this one (``ContactMemory``) in; s(t + h), what this step carries to the next, and the
events of the step out. Nothing else is read or kept (MuJoCo's ``mj_step(m, d)``; Box2D-Lite's arbiters).

Each sub-step is a column of stages, the lecture's collision steps in the order they run (``COLUMN``, which
``--explain`` prints, lists them; a test reads ``advance`` and checks that it calls them in this order):

    broad phase: which pairs can meet in what is left of the step      broad_phase.candidates
    contacts of those pairs: points, normals, distances (steps 2, 3)    _touching (narrow_phase.pair_contacts;
                                                                          lifted out if deep)
    classify by v_rel (4); impulses for the colliding ones (5, 6)        _respond (response.impact_rounds)
    resting contacts: forces that hold over the sub-step, λ/h           _resting_forces (response, friction)
    motion with those forces                                            world.motion
    the first event in the sub-step: an impact (step 1), a new corner   _first_event (time_of_impact)
        that comes down, or a slide that stops
    drift held on the manifold (acceleration level): positions and     _onto_contacts (acceleration.project)
        velocities of the held contacts put back on them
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
from . import acceleration, broad_phase, friction, narrow_phase, response, time_of_impact
from .contact_space import among, distinct, member, pair_keys
from .impulse import COLLIDING, RESTING, SEPARATING, classify
from .shapes import from_spec

from . import CollisionError

__all__ = ["ContactWrench", "ContactWorld", "ContactMemory", "ContactTally", "advance", "ColumnStage", "COLUMN",
           "ContactSettings", "exact_motion", "TOL_TOUCH", "MAX_SUBSTEPS", "default_resting_speed", "ContactError",
           "STICK", "hold_band"]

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
# A held contact approaching no faster than its gap over the step (times 1 + this: round-off) is closing that gap,
# not landing (``_respond``).
TOL_CLOSING = 1e-9
# Relative velocities carry round-off of about 1e-16 of the speeds in the scene; below TOL_SPEED_ROUNDOFF
# times the scene's speed scale (its largest initial point speed, plus |g|·dt) a contact neither approaches
# nor separates. Without it, two touching bodies at rest in free space would trade impacts of 1e-17 m/s.
TOL_SPEED_ROUNDOFF = 1e-12
# A slide stops inside the step (friction) only if Coulomb's law holds at the stop to this fraction of the
# scene's speed scale: a slip that runs straight to zero leaves round-off (1e-16); one whose direction turns
# on the way, or whose neighbours change mode, leaves far more, and then the contact stops at the step's end.
TOL_STOP_RESIDUAL = 1e-9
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
    friction: Coulomb μ (0: frictionless, the normal-only solves of ``response``); off: the mechanisms beyond
    the slide that are switched off (names of ``scene.CONTACT_SWITCHES``; docs/contact.md, "Beyond the slide");
    persistent: how resting contact is held, "velocity" | "acceleration" (``scene.PERSISTENT_LEVELS``)."""

    restitution: float
    toi: str = "root"
    resting_speed: float = 0.0
    friction: float = 0.0
    off: frozenset = frozenset()
    persistent: str = "velocity"  # "velocity": λ/h held over the step; "acceleration": ``acceleration``

    def on(self, switch):
        """Is the mechanism ``switch`` (a name of ``scene.CONTACT_SWITCHES``) in use?"""
        return switch not in self.off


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
    while gravity holds it down). With the switch ``hold_band`` off: the touching distance, as for any pair."""
    if not settings.on("hold_band"):
        band = TOL_TOUCH * np.asarray(size, dtype=float)
        return band if band.ndim else float(band)
    band = TOL_HOLD * np.asarray(size, dtype=float)
    if settings.friction > 0.0:
        band = np.maximum(band, settings.resting_speed * h)
    return band if band.ndim else float(band)


def _pair(c):
    """The sorted body pair (i, j) of a ContactPoint."""
    return (c.a, c.b) if c.a < c.b else (c.b, c.a)


_NO_KEYS = np.zeros(0, dtype=int)
_NOT_IMPACTS = (STICK, *acceleration.FORCE_EVENTS)  # events that are no impact: a stop, a lift-off, a slip
_NO_ROWS = np.zeros((0, 5), dtype=np.int64)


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
    spin_inertia: np.ndarray  # (N,) I_min, kg m² (the least principal moment; inf where a body cannot spin
    #                            a point off its centre: static, or no extent), for the time of impact's speed bound

    @classmethod
    def of(cls, system, motion, settings):
        model = system.model
        shapes = tuple(from_spec(s) for s in model.shapes)
        radius = np.array([0.0 if s.kind == "plane" else s.bounding_radius for s in shapes])
        g = [np.asarray(e.g, dtype=float) for e in system.effects if isinstance(e, Gravity)]
        is_sphere = np.array([s.kind == "sphere" for s in shapes], dtype=bool)
        is_plane = np.array([s.kind == "plane" for s in shapes], dtype=bool)
        is_polytope = ~(is_sphere | is_plane)
        vertices, vertex_valid = narrow_phase.padded_vertices(shapes, is_polytope)
        spinning = model.dynamic & (radius > 0.0)
        largest = np.max(np.linalg.eigvalsh(model.J0_inv), axis=1)  # 1 / I_min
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
            vertices=vertices, vertex_valid=vertex_valid,
            spin_inertia=np.where(spinning, 1.0 / np.where(spinning, largest, 1.0), np.inf))

    def with_motion(self, motion):
        """The same world stepped by another motion (the bench times the integrator's bare step)."""
        return replace(self, motion=motion)

    def keys(self, a, b):
        """One integer per unordered body pair (arrays or ints a, b): min·N + max."""
        return pair_keys(a, b, self.system.model.n)

    def touch(self, i, j):
        """The contact distance of the pairs (i, j), m: TOL_TOUCH × (ρi + ρj)."""
        return TOL_TOUCH * (self.radius[i] + self.radius[j])


@dataclass(frozen=True)
class ContactTally:
    """Counters of a run, carried with the memory so that a resumed run reports what one straight run would."""

    substeps: int = 0  # sub-steps cut by an event (impact, new corner, stop)
    narrow_calls: int = 0  # narrow-phase calls (0 when all bodies stay apart)
    lifts: int = 0  # post-stabilisation moves of penetrating contacts
    stick_events: int = 0  # sliding contacts that stopped within a step (and stick from then on)
    impacts: int = 0  # events other than stops
    max_residual: float = 0.0  # largest complementarity residual of any solve, m/s
    max_projected_gap: float = 0.0  # largest held gap the projection put back to 0 (acceleration level), m
    max_projected_speed: float = 0.0  # largest normal speed or slip it took away, m/s


@dataclass(frozen=True, eq=False)
class ContactMemory:
    """Everything one step carries to the next (frozen; a new one is returned by each ``advance``).

    held         : (H,) sorted pair keys (min·N + max) of the pairs held by resting forces at the step's end
    loaded       : (L, 5) the contacts (``ContactSet.rows``: bodies, kind, features) that carried load in the
                   last friction solve: they close their gaps (``_friction_forces``)
    sliding      : frozenset of pairs with a sliding contact in the last friction solve
    apart_until  : s, time up to which the broad phase has cleared every pair (−inf: none)
    horizon      : s, how far the broad phase looked ahead last while everything was apart
    speed_floor  : m/s, the round-off level of v_rel (None until the first step sets it from its state)
    tally        : ContactTally, the run's counters
    """

    held: np.ndarray = field(default_factory=lambda: _NO_KEYS)
    loaded: np.ndarray = field(default_factory=lambda: _NO_ROWS)
    sliding: frozenset = frozenset()
    apart_until: float = -np.inf
    horizon: float = 0.0
    speed_floor: float | None = None
    tally: ContactTally = ContactTally()

    def to_arrays(self):
        """The memory as named numpy arrays (for a trajectory file): exact, so a resumed run is bit-identical."""
        t = self.tally
        return {
            "held": np.asarray(self.held, dtype=np.int64),
            "loaded": np.asarray(self.loaded, dtype=np.int64).reshape(-1, 5),
            "sliding": np.array(sorted(self.sliding), dtype=np.int64).reshape(-1, 2),
            "clock": np.array([self.apart_until, self.horizon,
                               np.nan if self.speed_floor is None else self.speed_floor, t.max_residual]),
            "counts": np.array([t.substeps, t.narrow_calls, t.lifts, t.stick_events, t.impacts], dtype=np.int64),
            "projected": np.array([t.max_projected_gap, t.max_projected_speed]),
        }

    @classmethod
    def from_arrays(cls, a):
        """The inverse of ``to_arrays``. ValueError for the memory of a file written before contacts carried
        their features (it kept the loaded points by position)."""
        if "loaded" not in a:
            raise ValueError("its contact memory was written by an older version (loaded points by position, "
                             "not by feature): it cannot be continued; run it again")
        loaded = np.asarray(a["loaded"], dtype=np.int64).reshape(-1, 5)
        apart_until, horizon, floor, residual = (float(v) for v in a["clock"])
        substeps, narrow, lifts, sticks, impacts = (int(v) for v in a["counts"])
        gap, speed = (float(v) for v in a.get("projected", (0.0, 0.0)))  # (none in files from before it)
        return cls(held=np.asarray(a["held"], dtype=int), loaded=loaded,
                   sliding=frozenset(tuple(p) for p in np.asarray(a["sliding"]).tolist()),
                   apart_until=apart_until, horizon=horizon, speed_floor=None if np.isnan(floor) else floor,
                   tally=ContactTally(substeps, narrow, lifts, sticks, impacts, residual, gap, speed))


class _Step:
    """The scratch of one ``advance``: the memory as it changes within the step, the counters and the
    events of the step, and what a stage hands the next (``stopping``). Built from a memory, read off as
    the next one; nothing of it outlives the step."""

    def __init__(self, world, memory, h, t=0.0):
        self.world = world
        self.h = h  # the step being taken, s
        self.t0 = t  # the time at its start, s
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
        self.projected = (t.max_projected_gap, t.max_projected_speed)
        self.events = []
        self.stopping = []  # contacts whose slip stops at the end of the current sub-step
        self.never_left = _NO_KEYS  # pairs found moving apart that never got apart: held from here
        # within the step: per pair key, (time into the step, distance then, speed bound then), so that a
        # later sub-step can rule a pair out without the narrow phase (``time_of_impact.first_impact``;
        # emptied by a lift-out)
        self.distances = {}
        # the acceleration level (``acceleration``), within the step: rows of contacts that lifted off at an
        # event (open at once, unless they would close), and of contacts handed to the velocity level for the
        # rest of the step: one that started to slip (it slides from rest at the velocity level), one whose
        # slide slowed to what an explicit stage cannot follow, one of Painlevé's case, one whose feature ended
        # (the narrow phase finds the next one in the next step)
        self.released = set()
        self.handed = set()
        # the separating-axis test of the last contacts found (``narrow_phase.pair_contacts``), which the time
        # of impact reads where the positions are still those (``time_of_impact.first_impact``)
        self.gaps = {}

    def memory(self):
        return ContactMemory(
            held=self.held, loaded=self.loaded, sliding=self.sliding, apart_until=self.apart_until,
            horizon=self.horizon, speed_floor=self.speed_floor,
            tally=ContactTally(self.substeps, self.narrow_calls, self.lifts, self.stick_events,
                               self.impacts + len(self.events) - sum(e.classification in _NOT_IMPACTS
                                                                     for e in self.events),
                               self.max_residual, *self.projected))

    def residual(self, value):
        self.max_residual = max(self.max_residual, value)


# --- one step: the column -------------------------------------------------------------------------------

def advance(world, state, memory, t, h):
    """s(t), memory → s(t + h), memory, events: one step of h with every impact inside it resolved at its time.

    world : ContactWorld (constant);  state : State at t;  memory : ContactMemory of the last step (a fresh
    ``ContactMemory()`` at the start of a run);  t, h : s.  -> (State at t + h, ContactMemory, tuple of Event)
    """
    step = _Step(world, memory, h, t)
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
        predicted, pairs = broad_phase.candidates(world, state, rest)
        if not len(pairs):  # the cheap path: all bodies apart, only the broad phase ran
            step.held = _NO_KEYS
            if done == 0.0 and world.settings.on("look_ahead"):  # and maybe for many steps: look ahead
                until, step.horizon = broad_phase.clear_ahead(world, state, t, h, step.horizon)
                step.apart_until = step.apart_until if until is None else until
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
        hit, stops = _first_event(step, moved, state, end, span, rest, predicted, pairs, resting, leaving, done)
        if hit is not None:  # the sub-step ends at the event
            end = world.motion(moved, state, hit) if hit > 0.0 else state
        # drift held on the manifold (acceleration level): the held contacts' gaps and their rates back to 0
        end = _onto_contacts(step, moved, end)
        if stops:  # a sliding contact stopped: it sticks from here
            _record_stops(step, t + done + span, end)
            state, done = end, done + span
        elif hit is None:
            return end, step.memory(), tuple(step.events)
        else:
            state, done = end, done + hit
        step.substeps += 1
    raise ContactError(f"more than {MAX_SUBSTEPS} impacts within one step at t = {t:g} s: bounces accumulate "
                       "faster than the step resolves them (raise [contact] resting_speed or lower dt)")


# --- the stages -----------------------------------------------------------------------------------------

def _touching(step, state, pairs):
    """Steps 2 and 3 for the candidate pairs: their contacts now; if one penetrates deeper than the contact
    distance, the bodies are lifted out (``_lift_out``) and the contacts found again. -> (state, contacts)"""
    world = step.world
    touching = _contacts_now(step, state, pairs)
    deep = touching.distance < -world.touch(touching.a, touching.b)
    if np.any(deep) and world.settings.on("lift_out"):  # penetrating: lift out, and find the contacts again
        state = _lift_out(step, state, touching)
        touching = _contacts_now(step, state, pairs)
    return state, touching


def _first_event(step, system, state, end, span, rest, predicted, pairs, resting, leaving, done):
    """The first event over the sub-step from ``state`` to ``end`` (span), which starts ``done`` into the step:
    the time τ of the first impact of a pair not held, or of a new contact point of a held pair (a box rocking
    onto its next corner), or None; and whether the sub-step ends at a stop instead (span < rest and nothing
    earlier). -> (τ or None, stops)"""
    world = step.world
    keys = world.keys(pairs[:, 0], pairs[:, 1])
    if not broad_phase.covered(world, predicted, state, end, span):  # and the pairs along the motion as taken
        keys = np.unique(np.concatenate([keys, world.keys(*broad_phase.pairs_along(world, state, end, span).T)]))
        pairs = np.stack([keys // world.system.model.n, keys % world.system.model.n], axis=1)
    held = step.held
    hit, step.never_left = time_of_impact.first_impact(world, system, state, end, span, pairs, held, leaving,
                                                       known=step.distances, now=done, gaps=step.gaps)
    if len(held) and world.settings.on("rocking"):
        rocking, calls = time_of_impact.new_contact_in_held(world, system, state, span if hit is None else hit,
                                                            pairs[member(keys, held)], resting,
                                                            end if hit is None else None)
        step.narrow_calls += calls
        if rocking is not None:
            hit = rocking
    if world.settings.persistent == "acceleration":  # a mode that stops holding: lift-off, slip, stop
        change = _force_event(step, system, state, end, span, step.t0 + done, span if hit is None else hit)
        if change is not None:
            hit = change
    return hit, hit is None and span < rest


def _hold(step, i, j):
    return hold_band(step.world.radius[i] + step.world.radius[j], step.world.settings, step.h)


def _held_mask(step, a, b):
    """(K,) bool: was the pair (a_k, b_k) held by resting forces in the previous stage?"""
    return member(step.world.keys(a, b), step.held)


# --- contacts (steps 2, 3) ------------------------------------------------------------------------------

def _contacts_now(step, state, pairs, margin=None):
    """Steps 2 and 3: all contact points of the pairs ((P, 2), rows i < j) as a ContactSet in the order of
    the pairs (``narrow_phase.pair_contacts``). A held pair keeps its contacts within the hold band, another
    within the touching distance; ``margin``: (P,) instead of those distances."""
    world = step.world
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    i, j = pairs[:, 0], pairs[:, 1]
    step.narrow_calls += len(pairs)
    if margin is None:
        margin = np.where(_held_mask(step, i, j), _hold(step, i, j), world.touch(i, j))
    return narrow_phase.pair_contacts(world, state, pairs, margin, gaps=step.gaps)


def _lift_out(step, state, touching):
    """Post-stabilisation: move the bodies (not their velocities) so that no contact penetrates.

    x ← x + Δx,  R ← exp([Δθ]×) R  with (Δx, Δθ) = response.separating_displacement.
    """
    from ..algebra import exp_so3

    dq = response.separating_displacement(step.world.system.model, state, touching)
    step.lifts += 1
    step.distances = {}  # the bodies moved otherwise than along a sub-step's motion: no kept distance bounds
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
    floor = step.speed_floor if settings.on("speed_floor") else 0.0
    v_rest = max(settings.resting_speed, floor)
    v_leave = max(TOL_LEAVE * v_rest, floor)
    v = response.relative_velocities(model, state, touching)
    was_held = _held_mask(step, touching.a, touching.b)
    colliding = classify(v, v_rest) == COLLIDING  # step 4: the slide's three kinds, by v_rel against v_rest
    if np.any(colliding):
        result = response.impact_rounds(model, state, touching, settings.restitution, v_rest, settings.friction,
                                        settings.off)
        step.residual(result.residual)
        hit = (result.impulse > 0.0) | colliding
        _record(step, t, touching, result.classes, result.v_before, result.v_after, result.impulse, only=hit)
        state, v = result.state, result.v_after
    # a held contact closing its own gap (``_friction_forces``: a loaded point d apart approaches at d/h, to
    # arrive at the step's end) is not landing: stopped here, explicit Euler (which moves with the velocity at the
    # step's start) would never close the gap, and the body would hover, frozen, with that velocity for ever
    # (only where gaps are closed: with friction and the switch close_gaps on, as in _friction_forces)
    closing = (was_held & (touching.distance > world.touch(touching.a, touching.b))
               & (-v <= touching.distance / step.h * (1.0 + TOL_CLOSING))
               & (settings.friction > 0.0) & settings.on("close_gaps"))
    if np.any((classify(v, v_leave) == COLLIDING) & ~closing):  # landings too slow to bounce: plastic
        result = response.impact_rounds(model, state, touching, 0.0, v_leave, settings.friction, settings.off)
        step.residual(result.residual)
        landed = (result.impulse > 0.0) & (result.v_before < -v_leave) & ~was_held  # a new landing
        _record(step, t, touching, tuple(RESTING for _ in touching), result.v_before, result.v_after,
                result.impulse, only=landed)
        state, v = result.state, result.v_after
    penetrating = touching.distance < -world.touch(touching.a, touching.b)
    # held: not moving apart, or still penetrating. A contact of a pair held in the last stage stays held
    # while it drifts apart slower than v_rest: a pivot's material point leaves its circle by O(|ω|² r h)
    # over a constant-force step, so its contact "separates" at ~|ω|² r h < |g| h = v_rest each step (below
    # v_rest as long as gravity keeps the pivot down). Without this the edge would fly and land again every
    # step, and with friction every landing would cut the step again. Held, a contact that truly opens
    # gets λ = 0 from the complementarity and leaves the contacts when its gap exceeds TOL_HOLD.
    # (Only with friction, where the closing speed of _friction_forces keeps such a gap from adding up;
    # frictionless, a held gap would drift, so there the edge flies and lands, as docs/contact.md says.)
    hysteresis = was_held & (settings.friction > 0.0) & settings.on("hysteresis")
    # and a pair that moved apart in the last stage but never got apart (``first_impact``: touching again at
    # once, as its separation is below what its distance resolves) rests; released, it would be found
    # touching again at once, for ever
    never_left = member(world.keys(touching.a, touching.b), step.never_left)
    step.never_left = _NO_KEYS
    keep = (classify(v, np.where(hysteresis, max(v_rest, v_leave), v_leave)) != SEPARATING) | penetrating
    keep |= never_left
    resting = touching[keep]
    held = distinct(world.keys(resting.a, resting.b))  # contacts come in the order of their pairs
    leaving = np.setdiff1d(world.keys(touching.a, touching.b), held) if len(resting) < len(touching) else _NO_KEYS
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
    if world.settings.persistent == "acceleration":
        forces = _acceleration_forces(step, state, resting, h)
        if forces is not None:
            return forces, h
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
    problem = friction.ContactProblem.of(model, state, resting, settings.friction, settings.on("redistribute"),
                                         settings.on("gauss_seidel"))
    # only contacts that carried load in the last solve (the same contact: pair, kind and features) close
    # their gaps: a landing corner is not pulled down, and round-off gaps at four corners (not those of any
    # rigid motion that keeps them sticking) never make the law unsolvable
    gaps = (np.where((resting.distance > world.touch(resting.a, resting.b)) & among(resting.rows(), step.loaded),
                     resting.distance, 0.0) if settings.on("close_gaps") else np.zeros(len(resting)))
    sol = problem.solve(u + h * F, u, closing=gaps / h)
    step.residual(sol.residual)
    slip0 = problem.velocities(u)[:, 1:]
    speed0 = np.linalg.norm(slip0, axis=1)
    v_slip = _slip_floor(step)
    # a contact stops if it slid: in the last solve (its pair had a sliding contact), or since it landed
    # (its pair was not held). A contact that stuck in the last solve starts the next with a slip of
    # O(|ω|² r h) — the constant-force step leaves a pivot's material point off its circle — which the
    # next solve removes: that is no stop (and would cut every step of a pivot into ever shorter ones).
    # (The pairs held are those of the previous stage: ``_respond`` set step.held to this stage's, which
    # are exactly the pairs of ``resting``; so "not held" is read from the memory the stage started with.)
    slid = (np.array([_pair(c) in step.sliding for c in resting], dtype=bool).reshape(-1)
            | ~member(world.keys(resting.a, resting.b), step.held_before))
    stopped = np.array([m == friction.STICK for m in sol.modes]) & (speed0 > v_slip) & slid
    span = h
    if np.any(stopped) and settings.on("stop_in_step"):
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
    step.loaded = resting[sol.impulse[:, 0] > 0.0].rows()
    impulses = problem.impulses(sol.impulse)
    if not np.any(sol.impulse[:, 0] > 0.0):
        return None, span
    P, H = response.vector_wrench(state, resting, impulses, model.n)
    return ContactWrench(P / span, H / span, world.radius), span


def _slip_floor(step):
    """The slip speed below which a contact is still, m/s (``_friction_forces``, and the acceleration level's
    choice of modes): TOL_LEAVE of the resting speed, and not below the round-off floor."""
    settings = step.world.settings
    floor = step.speed_floor if settings.on("speed_floor") else 0.0
    return max(TOL_LEAVE * max(settings.resting_speed, floor), floor)


def _acceleration_forces(step, state, resting, h):
    """The resting contacts held at the acceleration level (``acceleration``): their features held, their
    modes chosen by the acceleration-level complementarity problem at this state, the forces a function of
    the state in every stage of the motion. None where the stage does not apply (a contact whose features
    have no gap form there, or modes it cannot choose): the velocity level then takes the sub-step."""
    world = step.world
    model, settings = world.system.model, world.settings
    held = [acceleration.held_contact(world, c, state) for c in resting]
    if any(c is None or c.row in step.handed for c in held):
        return None
    slides = settings.friction > 0.0 and settings.on("slide")  # slides held here (else the velocity level's)
    chosen = acceleration.choose(model, state, held, settings.friction, world.system.effects, _slip_floor(step),
                                 step.released, step.h if slides else None)
    if isinstance(chosen, acceleration.Painleve):  # said, and the velocity level takes the sub-step
        _record_force_event(step, held[chosen.k], state, 0.0, step.t0 + (step.h - h), acceleration.PAINLEVE)
        step.handed.add(held[chosen.k].row)
        return None
    if chosen is None:
        return None
    modes, sol = chosen
    step.sliding = frozenset(_pair(c) for c, m in zip(resting, modes) if m == acceleration.SLIDE)
    step.loaded = resting[sol.normal > 0.0].rows()
    speeds = np.linalg.norm(sol.slip, axis=1)
    directions = sol.slip / np.where(speeds > 0.0, speeds, 1.0)[:, None]
    return acceleration.AccelerationContact(tuple(held), modes, world.system.effects, settings.friction, step.h,
                                            _slip_floor(step), directions, memo={id(state): (state, sol)})


def _held_at_acceleration(system):
    """The sub-step's ``acceleration.AccelerationContact`` (its held contacts and modes), or None where the
    velocity level holds the contacts."""
    return next((e for e in system.effects if isinstance(e, acceleration.AccelerationContact)), None)


def _force_event(step, system, state, end, span, t, horizon):
    """The first change of mode of the contacts held at the acceleration level within ``horizon`` (≤ span):
    a lift-off, a slip, the end of a feature or an open contact coming down (``acceleration.first_change``), or None. The
    lift-off or slip is recorded as an event, and the next sub-step starts with the new mode."""
    world = step.world
    effect = _held_at_acceleration(system)
    if effect is None:
        return None
    touch = np.array([world.touch(c.one, c.two) for c in effect.held])
    probe = end if horizon >= span else world.motion(system, state, horizon)
    found = acceleration.first_change(effect, world.system.model, world.motion, system, state, probe, horizon, touch)
    if found is None:
        return None
    tau, k, kind, sol = found
    c = effect.held[k]
    if kind == acceleration.LIFT_OFF:
        step.released.add(c.row)
    elif kind in (acceleration.SLIP, acceleration.FEATURE, acceleration.SLOW):
        step.handed.add(c.row)  # (a slide slow enough for the velocity level: it takes the pair from here)
    elif kind == acceleration.CLOSE:  # it comes down: held again from the next sub-step (or an impact there)
        step.released.discard(c.row)
    if kind in acceleration.FORCE_EVENTS:
        moved = world.motion(system, state, tau) if tau > 0.0 else state
        _record_force_event(step, c, moved, tau, t, kind)
    return tau


def _record_force_event(step, c, moved, tau, t, kind):
    """An event of the acceleration level (impulse 0) for the held contact c at ``moved``, the state at t + τ:
    its point and normal those of the held features then, v_rel the normal velocity there."""
    world = step.world
    names = world.system.model.names
    a, b = c.row[0], c.row[1]
    model = world.system.model
    v, w = moved.v(model), moved.omega(model)
    g = acceleration.geometry(c, moved.x, moved.R, v, w)
    n = g.n if c.one == a else -g.n
    v_n = float(n @ (v[a] + np.cross(w[a], g.p - moved.x[a]) - v[b] - np.cross(w[b], g.p - moved.x[b])))
    step.events.append(Event(time=float(t + tau), bodies=(names[a], names[b]), kind=narrow_phase.KINDS[c.row[2]],
                             impulse=0.0, classification=kind, point=tuple(float(v) for v in g.p),
                             normal=tuple(float(v) for v in n), v_rel_before=v_n, v_rel_after=v_n))


def _onto_contacts(step, system, state):
    """The sub-step's end with the contacts held at the acceleration level put back on them: their gaps to 0
    by moving positions, then their normal velocities (and slips, where sticking) to 0 by the projection
    that takes kinetic energy away and adds none (``acceleration.project``); the size of the largest move is
    kept in the tally. The velocity level's own drift is closed by the next step's solve (close_gaps,
    lift_out), so there and with the switch ``project`` off, the state as it is."""
    effect = _held_at_acceleration(system)
    if effect is None or not step.world.settings.on("project"):
        return state
    state, (gap, speed) = acceleration.project(step.world.system.model, state, effect.held, effect.modes)
    step.projected = (max(step.projected[0], gap), max(step.projected[1], speed))
    step.distances = {}  # the bodies moved otherwise than along a sub-step's motion: no kept distance bounds
    return state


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


# --- the column as a table (what ``--explain`` prints) ---------------------------------------------------

@dataclass(frozen=True)
class ColumnStage:
    """One stage of ``advance``'s column: its name, the call that runs it as written in advance's body, the
    function itself (None for ``world.motion``: the integrator's own step, which the pipeline names), and
    explain(settings) -> the line ``--explain`` prints for it."""

    name: str
    call: str
    run: object
    explain: object


def _toi_line(settings):
    how = ("root: Brent's method on the signed distance along the motion, to round-off" if settings.toi == "root"
           else "bisection: halving the step on 'do the shapes overlap' to 1e-12 s")
    return ("the first event in the step: an impact by conservative advancement (nothing tunnels), then " + how
            + "; a new corner of a held pair coming down (bisection); a slide that stops. The step is cut "
            "there and the column runs again from it")


def _impulse_line(settings):
    if not settings.friction:
        return (f"v_rel = n·(ẋa − ẋb): colliding below −{settings.resting_speed:.3g} m/s, resting within it, "
                f"separating above; simultaneous Newton law with ε = {settings.restitution:g} in rounds (a "
                "non-negative least-squares solve per round): no contact left approaching, order-independent")
    return (f"v_rel = n·(ẋa − ẋb): colliding below −{settings.resting_speed:.3g} m/s, resting within it, "
            f"separating above; in rounds, each Poisson's two phases with Coulomb's law (μ = {settings.friction:g}, "
            f"circular cone) in both, restitution ε = {settings.restitution:g} of the normal impulse: energy never rises")


def _resting_line(settings):
    if settings.persistent == "acceleration":
        return ("acceleration level (persistent = \"acceleration\"): the resting contacts' features held, their modes "
                "(" + ("normal" if not settings.friction else f"sticking, μ = {settings.friction:g}")
                + ") chosen by the acceleration-level complementarity problem, the forces solved from the state in "
                "every stage of the integrator (with the gaps' curvature terms); a lift-off, a slip or the end of a "
                "feature is an event, found by Brent's method; where it does not apply (a slide, two parallel "
                "edges) the velocity level: " + _velocity_line(settings))
    return _velocity_line(settings)


def _projection_line(settings):
    if settings.persistent != "acceleration":
        return "none at the velocity level (the next step's solve closes a held gap; a penetration is lifted out)"
    if not settings.on("project"):
        return "off (project): the held contacts drift by the integrator's error"
    return ("the held contacts' gaps put back to 0 (Gauss-Newton on positions, in the metric of the masses), then "
            "their normal velocities and sticking slips to 0 by the impulse orthogonal in the kinetic metric: "
            "kinetic energy is never added; the largest move is meta[\"contact\"][\"max_projected_gap\"]")


def _velocity_line(settings):
    if not settings.friction:
        return "velocity-level complementarity (ε = 0) over the step: forces λ/h ≥ 0 that hold, zero where the contact opens"
    return (f"velocity-level Coulomb complementarity (μ = {settings.friction:g}, circular cone, active set) over the "
            "step: normal and friction forces λ/h; a slide that stops within the step ends the sub-step there, "
            "and the contact sticks")


# The stages in the order ``advance`` calls them (tests/test_column.py reads advance's body and checks it).
COLUMN = (
    ColumnStage("broad phase", "broad_phase.candidates", broad_phase.candidates,
                lambda settings: "sweep and prune over axis-aligned boxes swept over the step; planes by half-space "
                                 "test (only this runs while all bodies are apart)"),
    ColumnStage("contacts (steps 2, 3)", "_touching", _touching,
                lambda settings: "narrow phase of the candidate pairs: vertex-face and edge-edge by the "
                                 "separating-axis test, sphere kinds in closed form; normal from B to A; a "
                                 "penetration is lifted out (positions only)"),
    ColumnStage("classify (step 4) and impulses (steps 5, 6)", "_respond", _respond, _impulse_line),
    ColumnStage("resting contact", "_resting_forces", _resting_forces, _resting_line),
    ColumnStage("integrate", "world.motion", None, None),
    ColumnStage("time of impact (step 1)", "_first_event", _first_event, _toi_line),
    ColumnStage("drift held on the manifold", "_onto_contacts", _onto_contacts, _projection_line),
)
