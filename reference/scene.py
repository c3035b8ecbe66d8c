"""Scenes: the TOML scene format v1 (DESIGN.md, "Scene format v1"), read and checked.

A scene says what to simulate and nothing else: the bodies (shape, mass, body inertia and initial state),
the effects that act on them (only those are simulated), and the time grid (duration, dt, output_dt).

    scene = load_scene("racket.toml")      # or scene_from_dict({...})
    model = scene.model()                  # the constant part: m, J0, shapes   (reference.bodies.Model)
    s0 = scene.initial_state()             # the changing part: x, R, p, L      (reference.state.State)

A scene is in SI units; vectors are in the world frame except ``size``, ``vertices`` and ``inertia`` (body
frame; ``inertia`` about the centre of mass) and a plane's ``normal`` (world frame, as a plane has no
orientation of its own). Quaternions are (w, x, y, z), body → world. A convex body's ``vertices`` may be
written about any origin: the solid is their convex hull, and its centre of mass (uniform density) is put at
``position``. The initial state follows from the scene as

    x = position,   R = R(q),   p = m v,   L = J ω = R J0 Rᵀ ω        (p = L = 0 for a static body)

Checking is strict because a typo must never silently change the physics: an unknown key, a missing or
ill-typed value, NaN or inf, an impossible inertia or a contradiction between effects and tables is a
``SceneError`` that names the file, the body and the field and says what is allowed. Only the first
problem found is reported.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from dataclasses import dataclass

import numpy as np

from . import bodies
from .algebra import quat_wxyz_to_matrix
from .integrators import INTEGRATORS
from .state import State

__all__ = [
    "SceneError",
    "RestingSpeedWarning",
    "BodySpec",
    "ContactSpec",
    "DampingSpec",
    "Scene",
    "EFFECTS",
    "SHAPES",
    "TOI_METHODS",
    "load_scene",
    "scene_from_dict",
]

EFFECTS = ("gravity", "contact", "friction", "damping")  # known in v1; "friction" needs "contact"
SHAPES = ("box", "sphere", "plane", "convex")
TOI_METHODS = ("root", "bisection")  # [contact] toi: exact root of the signed distance | the slide's bisection
# [contact] persistent: how resting contact is held between impacts: impulses λ/h held over the step
# (the default) | forces from the state at the acceleration level, with events where modes change
PERSISTENT_LEVELS = ("velocity", "acceleration")
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # m/s², used only with the "gravity" effect

# A quaternion typed to 7 significant digits has |q| within about 1e-7 of 1; 1e-6 accepts that and
# rejects a quaternion someone forgot to normalise (|q| = 1.0001 is not a typo of a unit quaternion).
TOL_QUAT_NORM = 1e-6
# Physical inputs are bounded so that what is derived from them stays finite and normal in double precision:
# a mass or length within [PHYSICAL_MIN, PHYSICAL_MAX] and speeds, positions and accelerations at most
# PHYSICAL_MAX in size keep 1/m, m r² (inertia), m v, J ω and ½ m v² within about 1e±200, far from overflow
# (1.8e308) and from subnormal numbers (below 2.2e-308), which lose digits and overflow when inverted.
PHYSICAL_MIN, PHYSICAL_MAX = 1e-50, 1e50
PHYSICAL_WHY = "so that 1/m, the inertia m r², the momenta and the energy stay finite in double precision"

# A convex body's vertices whose solid has its centre of mass within this fraction of the solid's extent
# of the origin are taken as already about the COM and not shifted again. Computing the COM of a hull is
# exact up to a few ulps per face (about 1e-16 relative each), so vertices written by ``Scene.to_dict``
# (shifted to the COM once) reload bit for bit, while a COM that is off by any measurable amount is moved.
TOL_COM_AT_ORIGIN = 1e-13

# With "contact", two bodies (not both static) that overlap at t = 0 by more than this fraction of the pair's
# size ρa + ρb (bounding radii; a plane counts 0) are refused: the contact step would push them apart at once,
# creating energy (cubes stacked inside each other swap places). Bodies meant to touch but placed by rounding
# stay within it: a position or a unit quaternion typed to 7 significant digits (as TOL_QUAT_NORM allows) is
# off by about 1e-7 of the size (a box tilted by 1e-7 rad dips its corners 1e-7 ρ into the plane); 1e-6 is
# also the fraction of the size within which the contact step holds a pair as touching (world.TOL_HOLD). The
# narrow phase's depth carries round-off of ~1e-16 of the size, ten orders below; a real mistake (the cube
# sunk 0.05 m into another: 0.14 of ρa + ρb) is five orders above.
TOL_START_OVERLAP = 1e-6

# The keys allowed at each level, in the order the format documents them.
SCENE_KEYS = (
    "name", "description", "duration", "dt", "output_dt", "integrator", "effects", "gravity",
    "contact", "damping", "bodies",
)  # fmt: skip
# The mechanisms of the contact step beyond the slides, each behind a switch of [contact] (true by default:
# today's behaviour; all false: the lecture's algorithm as written). docs/contact.md, "Beyond the slide",
# says why each exists and what it costs; the names and one-line meanings live here, where the loader checks them.
CONTACT_SWITCHES = {
    "speed_floor": "v_rel below 1e-12 of the scene's speed scale is round-off: it neither approaches nor separates",
    "look_ahead": "while every body is apart, the broad phase clears up to 64 steps at once",
    "hold_band": "a pair held in the last stage keeps its contacts while its gap is within the hold band",
    "hysteresis": "a held contact drifting apart slower than the resting speed stays held (with friction)",
    "close_gaps": "a held point that carried load closes its gap over the step (with friction)",
    "stop_in_step": "a slide that stops within the step ends the sub-step there (with friction)",
    "rocking": "a new contact point of a held pair coming down is an event, found by bisection",
    "lift_out": "a contact deeper than the touching distance is lifted out, positions only (post-stabilisation)",
    "project": "after each sub-step the contacts held at the acceleration level are put back on them: gaps to 0 "
               "(positions), then normal velocities and sticking slips to 0 (kinetic energy never added)",
    "slide": "a sliding contact is held at the acceleration level (its normal, friction -mu f_n along the slip) "
             "while it slips fast enough for an explicit stage, not handed to the velocity level",
    "redistribute": "impulses that move the bodies alike are shared out least-norm inside the cones (a cone program, Clarabel)",
    "gauss_seidel": "when the active set's modes cycle, projected Gauss-Seidel finds them (friction)",
}
CONTACT_KEYS = ("restitution", "friction", "toi", "resting_speed", "persistent", *CONTACT_SWITCHES)
DAMPING_KEYS = ("linear", "angular")
BODY_KEYS = (
    "name", "shape", "static", "size", "radius", "normal", "vertices", "mass", "inertia",
    "position", "orientation", "velocity", "angular_velocity",
)  # fmt: skip

# The one dimension key of each shape, and how to write it.
SHAPE_KEY = {"box": "size", "sphere": "radius", "plane": "normal", "convex": "vertices"}
SHAPE_KEY_HELP = {
    "box": "size = [a, b, c], the full edge lengths in m, each > 0",
    "sphere": "radius, a finite number > 0 m",
    "plane": "normal = [nx, ny, nz], the outward normal in the world frame (non-zero)",
    "convex": "vertices = [[x, y, z], ...], at least 4 distinct finite points in the body frame, m, that span "
              "a solid (their convex hull is the body)",
}


# --- errors ---------------------------------------------------------------------------------------


class SceneError(ValueError):
    """A scene that cannot be simulated as written.

    file   : the scene's file path (or "<builtin:NAME>", "<dict>")
    body   : the body's name (or "bodies[i]" when it has no usable name); None for scene-level problems
    field  : the key, dotted inside a table ("contact.restitution"); None for the file as a whole
    reason : what is wrong and what is allowed

    ``str(err)`` is one line:  ``<file>: body '<name>': field '<field>': <reason>``.
    """

    def __init__(self, file, reason, body=None, field=None):
        self.file = str(file)
        self.body = body
        self.field = field
        self.reason = " ".join(str(reason).splitlines())  # one line, always
        super().__init__(str(self))

    def __str__(self):
        parts = [self.file]
        if self.body is not None:
            parts.append(f"body '{self.body}'")
        if self.field is not None:
            parts.append(f"field '{self.field}'")
        return ": ".join(parts + [self.reason])

    def __reduce__(self):  # picklable across processes despite the custom signature
        return (SceneError, (self.file, self.reason, self.body, self.field))


class RestingSpeedWarning(UserWarning):
    """The default resting speed |g|·dt is above every speed at which the scene's bodies can meet
    (``Scene.meeting_speed``), so every impact would be treated as resting contact. One line: what, and what
    to do (a smaller dt, or ``[contact] resting_speed``). Emitted by ``reference.simulate.contact_settings``;
    ``rigid`` prints it as ``rigid COMMAND: warning: MESSAGE``."""


# --- the parsed scene -------------------------------------------------------------------------------


def _frozen(values, shape=None):
    """A read-only float copy, so that nobody can change a scene behind its back."""
    arr = np.array(values, dtype=float)
    if shape is not None:
        arr = arr.reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class BodySpec:
    """One body as the scene describes it (checked; arrays are read-only).

    name             : unique within the scene
    shape            : "box" | "sphere" | "plane" | "convex"
    static           : never moves (inverse mass and inertia 0); a plane is always static
    mass             : kg; math.inf for a static body
    J0               : (3, 3) body inertia about the COM, kg m², checked by bodies.check_inertia; None if static
    position         : (3,) COM (for a plane: a point on it), world frame, m
    orientation      : (4,) unit quaternion (w, x, y, z), body → world (normalised copy of the input)
    velocity         : (3,) COM velocity, world frame, m/s
    angular_velocity : (3,) ω, world frame, rad/s
    size             : (3,) box: full edge lengths, m
    radius           : sphere radius, m
    normal           : (3,) plane: outward unit normal, world frame (the solid is on the other side)
    vertices         : (V, 3) convex: the hull's vertices in the body frame about the centre of mass, m
                       (the scene's points shifted by their solid's COM; interior points dropped)
    """

    name: str
    shape: str
    static: bool
    mass: float
    J0: np.ndarray | None
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    size: np.ndarray | None = None
    radius: float | None = None
    normal: np.ndarray | None = None
    vertices: np.ndarray | None = None

    def shape_dict(self):
        """The shape and its dimension, as ``Model.shapes`` holds it (and ``collision.shapes.from_spec`` reads
        it): {"shape": ..., "size"|"radius"|"normal"|"vertices": ...}; a convex body's vertices about the COM."""
        key = SHAPE_KEY[self.shape]
        return {"shape": self.shape, key: getattr(self, key)}


@dataclass(frozen=True, eq=False)
class ContactSpec:
    """The [contact] table, for every pair of bodies.

    restitution   : ε in [0, 1], v_rel⁺ = −ε v_rel⁻
    friction      : Coulomb μ ≥ 0, or None (not given)
    toi           : how the time of impact is found, one of TOI_METHODS: "root" (the exact root of the
                    signed distance over the step) or "bisection" (the slide's Intervallhalbierung)
    resting_speed : m/s, |v_rel| at or below it is resting contact; None: the documented default from the
                    scene's g and dt (|g|·dt for fixed-step integrators, see docs/contact.md)
    off           : the switches of CONTACT_SWITCHES turned off (a frozenset of names; empty by default)
    persistent    : one of PERSISTENT_LEVELS: "velocity" (resting contact by impulses λ/h held over the step)
                    or "acceleration" (forces from the state, ``collision.acceleration``); None: not given
                    (the velocity level)
    """

    restitution: float
    friction: float | None
    toi: str = "root"
    resting_speed: float | None = None
    off: frozenset = frozenset()
    persistent: str | None = None


@dataclass(frozen=True, eq=False)
class DampingSpec:
    """The [damping] table: rates in 1/s, ṗ = −linear·p and L̇ = −angular·L, so p(t) = p0 e^(−linear·t)."""

    linear: float
    angular: float


@dataclass(frozen=True, eq=False)
class Scene:
    """A checked scene. Build it with ``load_scene`` or ``scene_from_dict``; vary it with ``replace``.

    name, description : what it is
    duration          : simulated time, s
    dt                : step of fixed-step integrators, s
    output_dt         : sampling of the recorded trajectory, s (≥ dt; the scene's dt if not given)
    integrator        : default integrator name (one of reference.integrators.INTEGRATORS), or None
    effects           : the effects to simulate, each once, from EFFECTS
    gravity           : (3,) m/s², used only with "gravity" (``acting_gravity``: what acts, zeros without it)
    contact, damping  : the [contact] and [damping] tables, or None
    bodies            : the bodies, in scene order (the order of the trajectory's arrays)
    source            : where it came from: a file path, "<builtin:NAME>" or "<dict>"
    """

    name: str
    description: str
    duration: float
    dt: float
    output_dt: float
    integrator: str | None
    effects: tuple[str, ...]
    gravity: np.ndarray
    contact: ContactSpec | None
    damping: DampingSpec | None
    bodies: tuple[BodySpec, ...]
    source: str

    @property
    def acting_gravity(self):
        """g: (3,) m/s², the gravity that acts — ``gravity`` with the effect "gravity", zeros without it.

        The one place that reads the effect for the acceleration (forces, potential energy, g-scaled speeds).
        """
        return np.asarray(self.gravity, dtype=float) if "gravity" in self.effects else np.zeros(3)

    def model(self):
        """The constant model of the bodies: names, masses, body inertias and shapes (``bodies.Model``)."""
        return bodies.Model.from_bodies(
            [b.name for b in self.bodies],
            [b.mass for b in self.bodies],
            [b.J0 for b in self.bodies],
            shapes=[b.shape_dict() for b in self.bodies],
            static=[b.static for b in self.bodies],
        )

    def initial_state(self):
        """s0 = (x, R, p, L):  x = position,  R = R(q),  p = m v,  L = R J0 Rᵀ ω  (p = L = 0 if static)."""
        x = np.array([b.position for b in self.bodies])
        R = quat_wxyz_to_matrix(np.array([b.orientation for b in self.bodies]))
        p = np.zeros((len(self.bodies), 3))
        L = np.zeros((len(self.bodies), 3))
        for i, b in enumerate(self.bodies):
            if not b.static:
                p[i] = b.mass * b.velocity  # p = m v
                L[i] = R[i] @ b.J0 @ R[i].T @ b.angular_velocity  # L = J ω,  J = R J0 Rᵀ
        return State(x=x, R=R, p=p, L=L)

    def first_landings(self):
        """The speed at which each moving body first lands on each plane it falls towards, m/s, if it neither
        spins nor meets anything on the way: [(body, plane, speed)] for the bodies apart from the plane at
        t = 0 (gap d > 0 from the body's lowest point along the plane's normal n, over its vertices or its
        radius; a gap within TOL_START_OVERLAP of its size is touching) moving towards it or pulled towards it:
        the normal speed at the plane is
        √((v·n)² + 2 (−g·n) d) (zero pull and v·n ≥ 0: it never lands, no entry). Exact for a body that does
        not turn before it lands; the warning of ``reference.simulate.contact_settings`` compares the
        slowest with the resting speed."""
        from .collision.shapes import from_spec

        g = self.acting_gravity
        out = []
        planes = [b for b in self.bodies if b.shape == "plane"]
        for b in self.bodies:
            if b.static or b.shape == "plane":
                continue
            shape = from_spec(b.shape_dict())
            R = quat_wxyz_to_matrix(np.asarray(b.orientation, dtype=float))
            for p in planes:
                n = from_spec(p.shape_dict()).normal
                reach = shape.radius if shape.kind == "sphere" else float(np.max(-(shape.vertices @ R.T) @ n))
                gap = float((np.asarray(b.position) - np.asarray(p.position)) @ n) - reach
                approach, pull = -float(np.asarray(b.velocity) @ n), -float(g @ n)
                # touching, to the tolerance of placing bodies in contact (a box on an incline is 1e-11 m off)
                if gap <= TOL_START_OVERLAP * shape.bounding_radius or (pull <= 0.0 and approach <= 0.0):
                    continue
                squared = approach * approach + 2.0 * pull * gap  # a body thrown up comes back at its speed
                if squared > 0.0:
                    out.append((b.name, p.name, math.sqrt(squared)))
        return out

    def meeting_speed(self):
        """An estimate of the fastest relative speed at which two bodies can meet, m/s, from the initial state:

            v_meet = u₁ + u₂ + √(2 max D)

        u₁ ≥ u₂ are the two largest point speeds at t = 0, u = |v| + |ω| ρ (no point of a body moves faster;
        ρ its bounding radius), so u₁ + u₂ bounds the initial relative speed of any two points of two bodies.
        D is what gravity adds. Uniform gravity accelerates every moving body alike, so it changes relative
        velocities only against what does not fall: static bodies and planes (and what rests on them, which
        lies above them). A moving body whose highest point is n·(x − p) + ρ above a plane (outward normal n)
        can fall at most that far towards it, pulled by −g·n: D = (−g·n)(n·(x − p) + ρ); onto a static finite
        body, from its top to the other's bottom along ĝ = g/|g|: D = |g| (ĝ·(x_k − x) + ρ + ρ_k). Only
        positive D count; without "gravity" D = 0. A single body meets nothing: 0.

        An estimate, not a bound: impacts can pass energy on (a light ball falling on top of a heavy one
        rebounds faster than either fell), and a body sliding down an endless incline speeds up without
        limit; but it is the scale of the impacts the initial state sets up, at a cost of O(N·S) for N
        bodies, S of them static.
        """
        from .collision.shapes import from_spec

        if len(self.bodies) < 2:
            return 0.0
        shapes = [from_spec(b.shape_dict()) for b in self.bodies]
        rho = np.array([0.0 if s.kind == "plane" else s.bounding_radius for s in shapes])
        x = np.array([b.position for b in self.bodies])
        moving = np.array([not b.static for b in self.bodies])
        u = np.where(moving, [np.linalg.norm(b.velocity) + np.linalg.norm(b.angular_velocity) * r
                              for b, r in zip(self.bodies, rho)], 0.0)
        v0 = float(np.sum(np.sort(u)[-2:]))  # u₁ + u₂ (u₁ alone for a single body)
        g = self.acting_gravity
        D = [0.0]
        if np.any(g) and moving.any():
            for k in np.flatnonzero(~moving):
                if shapes[k].kind == "plane":  # D = (−g·n)(n·(x − p) + ρ), for a plane gravity pulls towards
                    n = shapes[k].normal
                    if -g @ n > 0.0:
                        D.append((-g @ n) * np.max((x[moving] - x[k]) @ n + rho[moving]))
                else:  # D = |g| (ĝ·(x_k − x) + ρ + ρ_k) = g·(x_k − x) + |g| (ρ + ρ_k)
                    D.append(np.max((x[k] - x[moving]) @ g + np.linalg.norm(g) * (rho[moving] + rho[k])))
        return v0 + math.sqrt(2.0 * max(D))

    def replace(self, **changes):
        """A copy with some fields changed (``dataclasses.replace``; the new values are not re-checked)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self):
        """The scene as a plain dict in format v1, such that ``scene_from_dict(scene.to_dict())`` is the same scene.

        The inertia is always written out as a 3×3 matrix, and [contact] always names its ``toi``, so nothing
        depends on a default. A convex body's vertices are written about its centre of mass, so that reloading
        puts the same solid with the same COM at the same position.
        """
        data = {
            "name": self.name,
            "description": self.description,
            "duration": self.duration,
            "dt": self.dt,
            "output_dt": self.output_dt,
            "effects": list(self.effects),
            "gravity": self.gravity.tolist(),
        }
        if self.integrator is not None:
            data["integrator"] = self.integrator
        if self.contact is not None:
            data["contact"] = {"restitution": self.contact.restitution, "toi": self.contact.toi}
            if self.contact.friction is not None:
                data["contact"]["friction"] = self.contact.friction
            if self.contact.resting_speed is not None:
                data["contact"]["resting_speed"] = self.contact.resting_speed
            if self.contact.persistent is not None:
                data["contact"]["persistent"] = self.contact.persistent
            for name in CONTACT_SWITCHES:
                if name in self.contact.off:
                    data["contact"][name] = False
        if self.damping is not None:
            data["damping"] = {"linear": self.damping.linear, "angular": self.damping.angular}
        data["bodies"] = [_body_to_dict(b) for b in self.bodies]
        return data


def _body_to_dict(b):
    d = {"name": b.name, "shape": b.shape, "static": b.static}
    key = SHAPE_KEY[b.shape]
    value = getattr(b, key)
    d[key] = value.tolist() if isinstance(value, np.ndarray) else value
    if not b.static:
        d["mass"] = b.mass
        d["inertia"] = b.J0.tolist()
    d["position"] = b.position.tolist()
    if b.shape != "plane":  # a plane takes no orientation (see _parse_body)
        d["orientation"] = b.orientation.tolist()
    if not b.static:
        d["velocity"] = b.velocity.tolist()
        d["angular_velocity"] = b.angular_velocity.tolist()
    return d


# --- reading ------------------------------------------------------------------------------------------


def load_scene(path, *, name_for_errors=None):
    """Read and check a TOML scene file. Raises SceneError naming ``name_for_errors`` (default: the path).

    ``Scene.source`` is ``name_for_errors`` if given (e.g. "<builtin:tennis-racket>"), else the path.
    """
    label = str(path) if name_for_errors is None else str(name_for_errors)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(label, f"TOML syntax error: {err}") from err
    except UnicodeDecodeError as err:
        raise SceneError(label, f"is not UTF-8 text (byte {err.start}); a TOML file must be UTF-8") from err
    except OSError as err:
        raise SceneError(label, f"cannot read the scene file: {err.strerror or err}") from err
    return scene_from_dict(data, source=label)


def scene_from_dict(data, source="<dict>"):
    """Check a scene given as a dict (as ``tomllib`` returns it) and build it. Raises SceneError naming ``source``."""
    return _parse_scene(data, _Where(str(source)))


class _Where:
    """Where in the scene the checker is, so that every error names the file, the body and the field."""

    def __init__(self, file, body=None):
        self.file = file
        self.body = body

    def inside(self, body):
        return _Where(self.file, body)

    def fail(self, field, reason):
        raise SceneError(self.file, reason, body=self.body, field=field)


def _parse_scene(data, w):
    if not isinstance(data, dict):
        w.fail(None, f"a scene must be a table of keys, got {_show(data)}")
    _check_keys(w, data, SCENE_KEYS, "")

    name = _string(w, "name", _required(w, data, "name", "the scene's name, a non-empty string"), "the scene's name")
    description = data.get("description", "")
    if not isinstance(description, str):
        w.fail("description", f"must be a string, got {_show(description)}")

    # time grid
    duration = _positive(w, "duration", _required(w, data, "duration", "the simulated time, a number > 0 s"), "s")
    dt = _positive(w, "dt", _required(w, data, "dt", "the time step, a number > 0 s"), "s")
    output_dt = dt
    if "output_dt" in data:
        output_dt = _positive(w, "output_dt", data["output_dt"], "s")
        if output_dt < dt:
            w.fail(
                "output_dt",
                f"must be >= dt = {dt!r} s (a trajectory cannot be sampled more finely than it is computed), "
                f"got {output_dt!r}",
            )
    integrator = None
    if "integrator" in data:
        integrator = _string(w, "integrator", data["integrator"], "an integrator name such as \"rk4\"")
        if integrator not in INTEGRATORS:
            w.fail("integrator", f"unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS)}")

    # effects and their tables
    effects = _effects(w, data.get("effects", []))
    gravity = _frozen(_vector(w, "gravity", data.get("gravity", DEFAULT_GRAVITY), 3, "m/s²"))
    contact = _contact(w, data["contact"]) if "contact" in data else None
    damping = _damping(w, data["damping"]) if "damping" in data else None
    if "contact" in effects and contact is None:
        w.fail(
            "contact", 'missing; effects lists "contact", so a [contact] table with restitution in [0, 1] is required'
        )
    if "friction" in effects and contact.friction is None:
        w.fail("contact.friction", 'missing; effects lists "friction", so [contact] needs friction, a Coulomb μ >= 0')
    if "damping" in effects and damping is None:
        w.fail(
            "damping",
            'missing; effects lists "damping", so a [damping] table with linear and angular rates >= 0 1/s is required',
        )

    # bodies
    raw = _required(w, data, "bodies", "at least one body, each a [[bodies]] table")
    if not isinstance(raw, (list, tuple)) or not all(isinstance(b, dict) for b in raw):
        w.fail("bodies", f"must be an array of tables, each written [[bodies]], got {_show(raw)}")
    if not raw:
        w.fail("bodies", "is empty; a scene needs at least one [[bodies]] table")
    first_index = {}  # body name → index of the first body with it
    specs = []
    for i, table in enumerate(raw):
        spec = _parse_body(w, i, table, first_index)
        first_index[spec.name] = i
        specs.append(spec)
    if "contact" in effects and len(specs) > 1:
        _check_start_overlap(w, specs)

    return Scene(
        name=name,
        description=description,
        duration=duration,
        dt=dt,
        output_dt=output_dt,
        integrator=integrator,
        effects=effects,
        gravity=gravity,
        contact=contact,
        damping=damping,
        bodies=tuple(specs),
        source=w.file,
    )


def _check_start_overlap(w, specs):
    """SceneError if two bodies interpenetrate at t = 0 by more than TOL_START_OVERLAP × (ρa + ρb).

    Called only with the "contact" effect: without it bodies pass through each other by design, so an
    overlap is legal. Two static bodies never move, so theirs is legal too. The pairs that can touch at all
    come from the broad phase (bounding spheres, a plane by its half-space), so N bodies pay an O(N log N)
    sort and one narrow-phase call per pair whose bounding spheres meet, never N²; a pair's depth is −d, with
    d the narrow phase's signed distance (minus the penetration depth where they overlap). The body named is
    the moving one of a moving–static pair, else the later one in the scene (the one placed on the other);
    the pair reported is the first in that order.
    """
    from .collision import narrow_phase
    from .collision.broad_phase import BroadPhase
    from .collision.shapes import from_spec

    shapes = [from_spec(b.shape_dict()) for b in specs]
    x = np.array([b.position for b in specs])
    R = quat_wxyz_to_matrix(np.array([b.orientation for b in specs]))
    moving = np.array([not b.static for b in specs])
    rho = np.array([0.0 if s.kind == "plane" else s.bounding_radius for s in shapes])

    def named_first(i, j):  # (the body to name, the other)
        later = moving[i] == moving[j] and i > j
        return (i, j) if (moving[i] and not moving[j]) or later else (j, i)

    with np.errstate(all="ignore"):  # extreme values the loader accepts: a depth that is not finite is no overlap
        pairs = sorted(named_first(i, j) for i, j in BroadPhase(shapes, moving).pair_array(x, x, 0.0).tolist())
        for i, j in pairs:
            depth = -narrow_phase.distance(shapes[i], x[i], R[i], shapes[j], x[j], R[j])
            if math.isfinite(depth) and depth > TOL_START_OVERLAP * (rho[i] + rho[j]):
                break
        else:
            return
    w.inside(specs[i].name).fail(
        "position",
        f"overlaps body {specs[j].name!r} by {depth:.3g} m at t = 0; bodies may touch (and overlap by at most "
        f"{TOL_START_OVERLAP:g} of their size ρa + ρb = {rho[i] + rho[j]:.3g} m, as rounding): place them apart "
        "or touching",
    )


def _effects(w, value):
    known = ", ".join(EFFECTS)
    if not isinstance(value, (list, tuple)) or not all(isinstance(e, str) for e in value):
        w.fail("effects", f"must be a list of effect names from {known}, got {_show(value)}")
    effects = []
    for e in value:
        if e not in EFFECTS:
            w.fail("effects", f"unknown effect {e!r}{_did_you_mean(e, EFFECTS)}; known effects: {known}")
        if e in effects:
            w.fail("effects", f"lists {e!r} twice; list each effect once")
        effects.append(e)
    if "friction" in effects and "contact" not in effects:
        w.fail("effects", '"friction" needs "contact" (friction acts only at contacts); add "contact" to effects')
    return tuple(effects)


def _contact(w, table):
    if not isinstance(table, dict):
        w.fail("contact", f"must be a table [contact] with restitution (and friction), got {_show(table)}")
    _check_keys(w, table, CONTACT_KEYS, "contact.")
    allowed_e = "a finite number in [0, 1] (ε: 0 plastic, 1 elastic)"
    e = _required(w, table, "restitution", allowed_e, "contact.", "in [contact]")
    e = _number(w, "contact.restitution", e, allowed_e)
    if not 0.0 <= e <= 1.0:
        w.fail("contact.restitution", f"must be {allowed_e}, got {e!r}")
    mu = None
    if "friction" in table:
        allowed_mu = "a finite number >= 0 (Coulomb μ)"
        mu = _number(w, "contact.friction", table["friction"], allowed_mu)
        if mu < 0.0:
            w.fail("contact.friction", f"must be {allowed_mu}, got {mu!r}")
    toi = table.get("toi", "root")
    if toi not in TOI_METHODS:
        hint = _did_you_mean(toi, TOI_METHODS) if isinstance(toi, str) else ""
        w.fail(
            "contact.toi",
            f'must be "root" (exact root of the signed distance) or "bisection" (halving the step){hint}, '
            f"got {_show(toi)}",
        )
    resting_speed = None
    if "resting_speed" in table:
        allowed_v = "a finite number > 0 m/s (|v_rel| at or below it is resting contact)"
        resting_speed = _number(w, "contact.resting_speed", table["resting_speed"], allowed_v)
        if not resting_speed > 0.0:
            w.fail("contact.resting_speed", f"must be {allowed_v}, got {_show(table['resting_speed'])}")
    persistent = table.get("persistent")
    if persistent is not None and persistent not in PERSISTENT_LEVELS:
        hint = _did_you_mean(persistent, PERSISTENT_LEVELS) if isinstance(persistent, str) else ""
        w.fail("contact.persistent",
               f'must be "velocity" (impulses held over the step) or "acceleration" (forces from the state, '
               f'events where modes change){hint}, got {_show(persistent)}')
    off = set()
    for name, meaning in CONTACT_SWITCHES.items():
        if name in table:
            if not isinstance(table[name], bool):
                w.fail(f"contact.{name}", f"must be true or false (a switch: {meaning}), got {_show(table[name])}")
            if not table[name]:
                off.add(name)
    return ContactSpec(restitution=e, friction=mu, toi=toi, resting_speed=resting_speed, off=frozenset(off),
                       persistent=persistent)


def _damping(w, table):
    if not isinstance(table, dict):
        w.fail("damping", f"must be a table [damping] with linear and angular rates in 1/s, got {_show(table)}")
    _check_keys(w, table, DAMPING_KEYS, "damping.")
    rates = {}
    for key in DAMPING_KEYS:
        allowed = "a finite number >= 0 1/s (use 0 for none)"
        field = "damping." + key
        rates[key] = _number(w, field, _required(w, table, key, allowed, "damping.", "in [damping]"), allowed)
        if rates[key] < 0.0:
            w.fail(field, f"must be {allowed}; a negative rate would feed energy in, got {rates[key]!r}")
    return DampingSpec(**rates)


def _parse_body(w_scene, i, table, first_index):
    if not isinstance(table, dict):  # pragma: no cover - the caller checks that every body is a table
        w_scene.fail(f"bodies[{i}]", f"must be a table, got {_show(table)}")
    raw_name = table.get("name")
    w = w_scene.inside(raw_name if isinstance(raw_name, str) and raw_name.strip() else f"bodies[{i}]")
    _check_keys(w, table, BODY_KEYS, "")

    name = _string(w, "name", _required(w, table, "name", "a non-empty string naming the body"), "the body's name")
    if name in first_index:
        w.fail("name", f"duplicate: bodies[{first_index[name]}] is already called {name!r}; body names must be unique")

    shape = _required(w, table, "shape", "one of " + ", ".join(SHAPES))
    if shape not in SHAPES:
        hint = _did_you_mean(shape, SHAPES) if isinstance(shape, str) else ""
        w.fail("shape", f"must be one of {', '.join(SHAPES)}{hint}, got {_show(shape)}")

    is_plane = shape == "plane"
    static = table.get("static", is_plane)
    if not isinstance(static, bool):
        w.fail("static", f"must be true or false, got {_show(static)}")
    if is_plane and not static:
        w.fail("static", "a plane is always static; leave static out or set static = true")
    who = "a plane" if is_plane else "a static body"

    # the shape's dimension, and no other shape's
    for other, key in SHAPE_KEY.items():
        if other != shape and key in table:
            w.fail(key, f"a {shape} has no {key} (only a {other} has); a {shape} takes {SHAPE_KEY_HELP[shape]}")
    key = SHAPE_KEY[shape]
    dim = _required(w, table, key, SHAPE_KEY_HELP[shape], when=f"for a {shape}")
    size = radius = normal = vertices = None
    if shape == "convex":
        vertices = _convex_vertices(w, dim)
    elif shape == "box":
        size = _vector(w, "size", dim, 3, "full edge lengths, m, each > 0")
        if np.any(size <= 0.0):
            w.fail("size", f"must be 3 edge lengths > 0 m, got {_show(dim)}")
        if np.any(size < PHYSICAL_MIN):
            w.fail("size", f"must have every edge at least {PHYSICAL_MIN:g} m, {PHYSICAL_WHY}; got {_show(dim)}")
        size = _frozen(size)
    elif shape == "sphere":
        radius = _positive(w, "radius", dim, "m")
    else:
        n = _vector(w, "normal", dim, 3, "the outward normal, world frame, non-zero")
        if not np.linalg.norm(n) > 0.0:
            w.fail("normal", f"must be a non-zero vector (the outward normal, world frame), got {_show(dim)}")
        normal = _frozen(n / np.linalg.norm(n))

    # mass and body inertia: J0 about the COM, body frame
    if static:
        for k in ("mass", "inertia"):
            if k in table:
                fix = "leave it out" if is_plane else "leave it out, or set static = false to let the body move"
                w.fail(k, f"{who} has no {k}: it never moves (its inverse mass and inertia are 0); {fix}")
        mass, J0 = math.inf, None
    else:
        mass = _required(w, table, "mass", "a number > 0 kg (or static = true for a body that never moves)",
                         when="for a moving body")
        mass = _positive(w, "mass", mass, "kg")
        if "inertia" in table:
            J0 = _inertia(w, table["inertia"])
        else:
            if shape == "box":
                J0 = bodies.box_inertia(mass, size)
            elif shape == "sphere":
                J0 = bodies.sphere_inertia(mass, radius)
            else:  # convex: the exact polyhedral J0 of the uniform solid (vertices already about its COM)
                J0 = bodies.polyhedron_mass_properties(vertices, mass).J0
            try:
                J0 = bodies.check_inertia(J0)
            except bodies.InertiaError as err:  # e.g. a tiny body whose inertia underflows to 0
                w.fail(key, f"the uniform-density inertia of this {shape} {err}; give dimensions (or an "
                            "inertia) of a physically sensible scale")
        J0 = _frozen(J0)

    # initial state
    position = _frozen(_vector(w, "position", table.get("position", (0.0, 0.0, 0.0)), 3, "m"))
    orientation = _frozen(_quaternion(w, table.get("orientation", (1.0, 0.0, 0.0, 0.0))))
    if is_plane and np.linalg.norm(orientation[1:]) > TOL_QUAT_NORM:
        w.fail(
            "orientation",
            "a plane is placed by position (a point on it) and normal (world frame) alone; "
            "leave orientation out (or write [1, 0, 0, 0])",
        )
    velocity = _frozen(_vector(w, "velocity", table.get("velocity", (0.0, 0.0, 0.0)), 3, "m/s"))
    angular_velocity = _frozen(
        _vector(w, "angular_velocity", table.get("angular_velocity", (0.0, 0.0, 0.0)), 3, "rad/s, world frame")
    )
    if static:
        for k, v in (("velocity", velocity), ("angular_velocity", angular_velocity)):
            if np.any(v != 0.0):
                w.fail(k, f"{who} never moves: {k} must be [0, 0, 0] or left out, got {_show(table[k])}")

    return BodySpec(
        name=name,
        shape=shape,
        static=static,
        mass=mass,
        J0=J0,
        position=position,
        orientation=orientation,
        velocity=velocity,
        angular_velocity=angular_velocity,
        size=size,
        radius=radius,
        normal=normal,
        vertices=vertices,
    )


def _convex_vertices(w, value):
    """The hull's vertices (V, 3) about the centre of mass of the uniform solid, read-only.

    The points may be written about any origin; the body's origin is its centre of mass, so the hull is
    shifted by it (``bodies.polyhedron_mass_properties``), unless it is there already to TOL_COM_AT_ORIGIN.
    """
    allowed = SHAPE_KEY_HELP["convex"]
    triples = _is_sequence(value) and all(
        _is_sequence(p) and len(p) == 3 and all(_is_number(v) for v in p) for p in value
    )
    if not triples:
        w.fail("vertices", f"must be a list of [x, y, z] points (m, body frame), got {_show(value)}")
    from .collision.shapes import ShapeError, polytope_from_points  # only a convex body needs the hull

    points = np.array([[_as_float(v) for v in p] for p in value], dtype=float).reshape(-1, 3)
    if np.any(np.isfinite(points) & (np.abs(points) > PHYSICAL_MAX)):  # (NaN and inf: the hull says so below)
        w.fail("vertices", f"must have every coordinate at most {PHYSICAL_MAX:g} m in size, "
                           f"{PHYSICAL_WHY}; got {_show(value)}")
    with np.errstate(all="ignore"):  # huge points overflow to inf; the checks below say so
        try:
            hull = polytope_from_points(points)
        except ShapeError as err:
            w.fail("vertices", f"{err}; must be {allowed}")
        solid = bodies.polyhedron_mass_properties(hull, 1.0)  # volume and COM do not depend on the mass
        vertices = hull.vertices
        extent = float(np.max(np.abs(vertices - vertices.mean(axis=0))))
        if not (math.isfinite(extent) and 0.0 < solid.volume < math.inf and np.all(np.isfinite(solid.com))):
            w.fail("vertices", f"the solid's volume {solid.volume:g} m³ is beyond the range of floating point; "
                               "give vertices of a physically sensible scale")
        if extent < PHYSICAL_MIN:
            w.fail("vertices", f"must span at least {PHYSICAL_MIN:g} m, {PHYSICAL_WHY}; got {_show(value)}")
        if np.max(np.abs(solid.com)) > TOL_COM_AT_ORIGIN * extent:
            vertices = vertices - solid.com
    return _frozen(vertices)


# --- checks of single values ---------------------------------------------------------------------------


def _check_keys(w, table, allowed, prefix):
    """Unknown keys are errors: a misspelt key must not silently fall back to a default."""
    for key in table:
        if key not in allowed:
            where = f" in [{prefix.rstrip('.')}]" if prefix else ""
            w.fail(
                prefix + str(key),
                f"unknown key{_did_you_mean(str(key), allowed)}; allowed keys{where}: {', '.join(allowed)}",
            )


def _required(w, table, key, what, prefix="", when=""):
    """table[key], else "missing; required [when]: what"."""
    if key not in table:
        w.fail(prefix + key, f"missing; required{' ' + when if when else ''}: {what}")
    return table[key]


def _did_you_mean(word, choices):
    close = difflib.get_close_matches(word, choices, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _is_number(v):
    """An int or float (numpy's included); a bool is not a number, even though Python says it is an int."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _as_float(v):
    try:
        return float(v)
    except OverflowError:  # an integer beyond the range of a float
        return math.inf


def _number(w, field, value, allowed):
    """A finite number, else an error saying ``must be <allowed>``."""
    x = _as_float(value) if _is_number(value) else math.nan
    if not math.isfinite(x):
        w.fail(field, f"must be {allowed}, got {_show(value)}")
    return x


def _positive(w, field, value, unit):
    """A number > 0 within [PHYSICAL_MIN, PHYSICAL_MAX] (in ``unit``)."""
    allowed = f"a finite number > 0 {unit}"
    x = _number(w, field, value, allowed)
    if not x > 0.0:
        w.fail(field, f"must be {allowed}, got {_show(value)}")
    if not PHYSICAL_MIN <= x <= PHYSICAL_MAX:
        w.fail(field, f"must be between {PHYSICAL_MIN:g} and {PHYSICAL_MAX:g} {unit}, {PHYSICAL_WHY}; got {_show(value)}")
    return x


def _string(w, field, value, what):
    if not isinstance(value, str) or not value.strip():
        w.fail(field, f"must be a non-empty string ({what}), got {_show(value)}")
    return value


def _is_sequence(v):
    return isinstance(v, (list, tuple)) or (isinstance(v, np.ndarray) and v.ndim >= 1)


def _vector(w, field, value, n, meaning):
    """A list of n finite numbers, each at most PHYSICAL_MAX in size, as a float array (n,)."""
    ok = _is_sequence(value) and len(value) == n and all(_is_number(v) for v in value)
    arr = np.array([_as_float(v) for v in value]) if ok else None
    if not ok or not np.all(np.isfinite(arr)):
        w.fail(field, f"must be a list of {n} finite numbers ({meaning}), got {_show(value)}")
    if np.any(np.abs(arr) > PHYSICAL_MAX):
        w.fail(field, f"must have every component at most {PHYSICAL_MAX:g} in size ({meaning}), {PHYSICAL_WHY}; "
                      f"got {_show(value)}")
    return arr


def _quaternion(w, value):
    """A unit quaternion (w, x, y, z), normalised; |q| must be within TOL_QUAT_NORM of 1."""
    q = _vector(w, "orientation", value, 4, "a unit quaternion w, x, y, z")
    norm = float(np.linalg.norm(q))
    if norm == 0.0:
        w.fail("orientation", "is the zero quaternion; must be a unit quaternion [w, x, y, z], e.g. [1, 0, 0, 0]")
    if abs(norm - 1.0) > TOL_QUAT_NORM:
        w.fail(
            "orientation",
            f"must be a unit quaternion [w, x, y, z] (norm within {TOL_QUAT_NORM:g} of 1), got norm {norm:.9g}",
        )
    return q / norm


def _inertia(w, value):
    """J0 from 3 principal moments or a 3×3 matrix, checked as physically possible (bodies.check_inertia)."""
    allowed = "3 principal moments [I1, I2, I3] or a 3×3 matrix [[..], [..], [..]] in kg m², body frame about the COM"
    ok = _is_sequence(value) and len(value) == 3
    if ok and all(_is_number(v) for v in value):
        J = np.array([_as_float(v) for v in value])
    elif ok and all(_is_sequence(row) and len(row) == 3 and all(_is_number(v) for v in row) for row in value):
        J = np.array([[_as_float(v) for v in row] for row in value])
    else:
        J = None
    if J is None or not np.all(np.isfinite(J)):
        w.fail("inertia", f"must be {allowed}, got {_show(value)}")
    if np.any(np.abs(J) > PHYSICAL_MAX ** 3):
        w.fail("inertia", f"must have every entry at most {PHYSICAL_MAX ** 3:g} kg m² in size, {PHYSICAL_WHY}; "
                          f"got {_show(value)}")
    try:
        J0 = bodies.check_inertia(bodies.inertia_from_moments_or_matrix(J))
        moments = np.linalg.eigvalsh(J0)
        low, high = PHYSICAL_MIN ** 3, PHYSICAL_MAX ** 3  # m r² of masses and lengths within the bounds
        if not (low <= moments[0] and moments[-1] <= high):
            w.fail("inertia", f"must have its principal moments between {low:g} and {high:g} kg m², {PHYSICAL_WHY}; "
                              f"got {_show(value)}")
        return J0
    except bodies.InertiaError as err:
        w.fail(
            "inertia",
            f"{err}; allowed: a symmetric positive definite matrix whose principal moments satisfy I1 + I2 >= I3",
        )


def _show(value, limit=80):
    """A value as the scene's author wrote it, for an error message ("got ...")."""
    if isinstance(value, (bool, np.bool_)):
        return f"{str(bool(value)).lower()} (a boolean)"
    if isinstance(value, str):
        return f"{value!r} (a string)"
    if isinstance(value, dict):
        return "a table"
    text = _fmt(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _fmt(value):
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "{table}"
    if _is_sequence(value):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return repr(value)
