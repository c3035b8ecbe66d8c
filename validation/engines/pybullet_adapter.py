"""The scene in pybullet: one base-only multibody per moving body, in a DIRECT (no GUI) connection.

Translation (see also ``validation.engines`` and docs/engines.md), each item measured on pybullet 3.2.7:

* base frame := the principal frame of J0 (``principal_frames``): ``baseInertialFrame`` = identity,
  ``changeDynamics(localInertiaDiagonal=I, mass=m)``, the collision shape turned by Vᵀ inside the base.
  Then the base frame, the inertial frame and the COM frame coincide, so ``getBasePositionAndOrientation``
  (which reports the inertial frame) is unambiguous: Q = R V in, R = Q Vᵀ out. (Setting the inertia of a
  ``useMaximalCoordinates`` body without ``mass`` in the same call sets its mass to 0 and gives NaN:
  mass is always passed.)
* quaternions: pybullet's (x, y, z, w), converted by ``_xyzw``/``_wxyz`` here and nowhere else.
* velocities: ``resetBaseVelocity`` and ``getBaseVelocity`` are both world frame (COM velocity, ω).
* damping: pybullet's own damping is *not* ours: a multibody loses v·c(1 + |v|)·h per step (linear plus
  quadratic drag), a maximal-coordinates body v ← v(1 − c)^h. Both are set to 0 (the default 0.04 would
  damp every scene), and the scene's damping f = −c p, τ = −k L is applied as an external force and torque
  at the COM, evaluated at the start of each step (explicit, first order).
* velocity clamp: a multibody clamps its base velocities to 100 m/s and 100 rad/s unless told otherwise;
  ``maxJointVelocity`` is raised to ``MAX_VELOCITY``.
* sleeping: disabled (``ACTIVATION_STATE_DISABLE_SLEEPING``) so that a slow body is never frozen.
* every one of these choices is a setting (``SETTINGS``: linearDamping, angularDamping, maxJointVelocity,
  sleeping, and the engine parameters below); ``PYBULLET_DEFAULTS`` sets each to pybullet's own value, the
  "out of the box" configuration of ``rigid compare``.
* time step: ``fixedTimeStep = dt`` with ``numSubSteps = 0``: every ``stepSimulation`` is one step of
  fixedTimeStep, no sub-stepping.
* integrator: pybullet has one: semi-implicit (symplectic) Euler, v ← v + h a(x, v), then x ← x + h v.
  The gyroscopic term ω × Jω is included (a tennis racket flips; see docs/engines.md): explicitly in a
  multibody (energy grows), implicitly in a maximal-coordinates rigid body (energy decays).
* gravity: ``setGravity`` = the scene's g if "gravity" is declared, else 0.
"""

from __future__ import annotations

import math

import numpy as np

from reference.algebra import matrix_to_quat_wxyz, quat_wxyz_to_matrix

from ..errors import EngineError
from .translation import body_lines, effect_lines, engine_initial_frames, open_engine, state_from_engine
from .settings import Setting, describe, resolve

__all__ = ["Session", "explain", "version", "MAX_VELOCITY", "SETTINGS", "PYBULLET_DEFAULTS"]

# Above any speed a scene can mean (m/s and rad/s), so that pybullet's clamp of base velocities never acts.
MAX_VELOCITY = 1e10
OPTIONS = ("maximal_coordinates", "bodies", "settings")


def version():
    from importlib.metadata import version as _v

    import pybullet  # noqa: F401  (fails clearly if it is not installed)

    return _v("pybullet")


def _xyzw(q_wxyz):
    """(w, x, y, z) → pybullet's (x, y, z, w). The one place where the two orders meet."""
    q = np.asarray(q_wxyz, dtype=float)
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]


def _wxyz(q_xyzw):
    """pybullet's (x, y, z, w) → (w, x, y, z)."""
    x, y, z, w = q_xyzw
    return np.array([w, x, y, z], dtype=float)


GEOMS = {"box": "GEOM_BOX (half extents)", "sphere": "GEOM_SPHERE", "plane": "GEOM_PLANE (planeNormal)",
         "convex": "GEOM_MESH from the vertices (a convex hull)"}
BODIES = ("multibody", "maximal")

# pybullet's own defaults (PhysicsServerCommandProcessor, measured on 3.2.7), set explicitly on every run: some of
# them are process-global (contactBreakingThreshold) and would leak from one run into the next.
SETTINGS = (
    Setting("restitutionVelocityThreshold", "float", None, "below this approach speed, m/s, nothing bounces "
            "(pybullet's default 0.2; here the reference's resting speed, |g| dt by default)", low=0.0),
    Setting("contactBreakingThreshold", "float", 0.02, "contacts are kept or made this far apart, m "
            "(process-global in pybullet: set on every run)", positive=True),
    Setting("contactERP", "float", 0.08, "penetration push-out per step of a contact (pybullet's default)", low=0.0),
    Setting("erp", "float", 0.2, "error reduction of non-contact constraints (pybullet's default)", low=0.0),
    Setting("frictionERP", "float", 0.2, "error reduction of friction constraints (pybullet's default)", low=0.0),
    Setting("enableConeFriction", "int", 1, "1: the circular cone (multibody solver only; rigid bodies always "
            "use two directions); 0: the pyramid of two directions", low=0),
    Setting("numSolverIterations", "int", 50, "sequential-impulse iterations per step (pybullet's default)", low=1),
    Setting("solverResidualThreshold", "float", 1e-7, "the solver stops below this residual (pybullet's default)",
            positive=True),
    Setting("useSplitImpulse", "int", 1, "1: push out deep penetration by a position-only impulse (rigid bodies "
            "only; the multibody solver ignores it)", low=0),
    Setting("splitImpulsePenetrationThreshold", "float", -0.04, "split impulse only for penetration deeper than "
            "this, m (pybullet's default -0.04)"),
    Setting("collisionMargin", "float", None, "every shape's collision margin, m (pybullet's default 0.001: inside "
            "a box, outside a mesh)", low=0.0),
    Setting("linearDamping", "float", 0.0, "pybullet's own linear damping of every body (its default 0.04 damps "
            "every scene: set to 0 here; the scene's damping is applied as a force)", low=0.0),
    Setting("angularDamping", "float", 0.0, "pybullet's own angular damping of every body (its default 0.04: set "
            "to 0 here)", low=0.0),
    Setting("maxJointVelocity", "float", MAX_VELOCITY, "clamp of a multibody's base velocities, m/s and rad/s "
            "(pybullet's default 100: raised here so that it never acts)", positive=True),
    Setting("sleeping", "int", 0, "1: pybullet may put a slow body to sleep (its default); 0: never (here)", low=0),
)

# Every setting at pybullet's own value, as a user gets it without tuning anything ("pybullet defaults" in
# ``rigid compare``): restitutionVelocityThreshold 0.2 m/s, damping 0.04, the 100 m/s clamp, sleeping allowed.
# Only the translation of the scene itself stays (√ε and √μ on every body, gravity, dt, shapes); collisionMargin
# is left unset, which is pybullet's own default.
PYBULLET_DEFAULTS = {"restitutionVelocityThreshold": 0.2, "contactBreakingThreshold": 0.02, "contactERP": 0.08,
                     "erp": 0.2, "frictionERP": 0.2, "enableConeFriction": 1, "numSolverIterations": 50,
                     "solverResidualThreshold": 1e-7, "useSplitImpulse": 1, "splitImpulsePenetrationThreshold": -0.04,
                     "linearDamping": 0.04, "angularDamping": 0.04,
                     "maxJointVelocity": 100.0, "sleeping": 1}
ENGINE_PARAMETERS = ("restitutionVelocityThreshold", "contactBreakingThreshold", "contactERP", "erp",
                     "frictionERP", "enableConeFriction", "numSolverIterations", "solverResidualThreshold",
                     "useSplitImpulse", "splitImpulsePenetrationThreshold")


def _body_kind(bodies, maximal_coordinates):
    if maximal_coordinates is not None:  # the older option: maximal_coordinates=True|False
        return "maximal" if maximal_coordinates else "multibody"
    if bodies not in BODIES:
        raise EngineError(f"pybullet: unknown bodies {bodies!r}; allowed: {', '.join(BODIES)}")
    return bodies


def engine_parameters(scene, dt, values):
    """The setPhysicsEngineParameter keywords of a run (every one explicit) and the per-body material."""
    params = {k: values[k] for k in ENGINE_PARAMETERS}
    if params["restitutionVelocityThreshold"] is None:
        from reference.collision.world import default_resting_speed

        rest = scene.contact.resting_speed if scene.contact is not None else None
        params["restitutionVelocityThreshold"] = rest if rest is not None else default_resting_speed(
            scene.acting_gravity, dt)
    eps = scene.contact.restitution if scene.contact else 0.0
    mu = scene.contact.friction if scene.contact and "friction" in scene.effects else 0.0
    material = {"restitution": math.sqrt(eps), "lateralFriction": math.sqrt(mu), "rollingFriction": 0.0,
                "spinningFriction": 0.0}
    return params, material


class Session:
    """One pybullet DIRECT connection for a scene; ``advance(h, k)`` takes k stepSimulation calls of h seconds."""

    def __init__(self, scene, model, state0, dt=None, bodies="multibody", maximal_coordinates=None, settings=None,
                 **options):
        pybullet = open_engine("pybullet", options, OPTIONS)
        self._p = p = pybullet
        self.model, self.state0 = model, state0
        self.I, self.V, Q, v, omega = engine_initial_frames(model, state0)
        self.kind = _body_kind(bodies, maximal_coordinates)
        self.maximal = self.kind == "maximal"
        self.damping = scene.damping if "damping" in scene.effects else None
        self.contact = "contact" in scene.effects
        dt = scene.dt if dt is None else dt
        values, chosen = resolve("pybullet", SETTINGS, settings)
        params, self.material = engine_parameters(scene, dt, values)
        self.margin = values["collisionMargin"]
        self.body_dynamics = {"linearDamping": float(values["linearDamping"]),
                              "angularDamping": float(values["angularDamping"]),
                              "maxJointVelocity": float(values["maxJointVelocity"])}
        self.sleeping = bool(values["sleeping"])
        self.client = p.connect(p.DIRECT)
        self._h = None
        self.max_penetration = 0.0
        try:
            g = scene.acting_gravity
            p.setGravity(*map(float, g), physicsClientId=self.client)
            p.setPhysicsEngineParameter(fixedTimeStep=float(dt), numSubSteps=0, physicsClientId=self.client)
            p.setPhysicsEngineParameter(**params, physicsClientId=self.client)  # every run: some are global
            self.ids = np.flatnonzero(model.dynamic)
            self.handles = [self._create(scene.bodies[i], model.m[i], self.I[i], self.V[i], state0.x[i], Q[i],
                                         v[i], omega[i]) for i in self.ids]
            self.statics = ([self._create_static(scene.bodies[i], state0.x[i], state0.R[i])
                             for i in np.flatnonzero(~model.dynamic)] if self.contact else [])
        except BaseException:
            self.close()
            raise
        self.settings = {
            "integrator": "pybullet semi-implicit Euler (" + ("btRigidBody, maximal coordinates" if self.maximal
                                                              else "btMultiBody base") + ")",
            "bodies": self.kind,
            "fixedTimeStep": "dt (the last output interval: equal steps <= dt)",
            "numSubSteps": 0,
            "gravity": [float(x) for x in g],
            **self.body_dynamics,
            "scene damping": "external force -c p and torque -k L at the start of each step" if self.damping
            else "none",
            "sleeping": "allowed (pybullet's default)" if self.sleeping else "disabled",
            "given": dict(chosen),
        }
        self.approximate = []
        if self.contact:
            self.settings.update(params)
            self.settings["material (every body)"] = dict(self.material)
            self.settings["collisionMargin"] = self.margin if self.margin is not None else "pybullet default 0.001"
            self.approximate = contact_approximations(scene, params, self.maximal)
        else:
            self.settings["collisions"] = "filtered out"

    def _shape(self, body, V=None):
        """The collision shape of ``body``; V: its principal axes (the shape is turned by Vᵀ inside the base)."""
        p, c = self._p, self.client
        extra = {} if V is None else {"collisionFrameOrientation": _xyzw(matrix_to_quat_wxyz(V.T))}
        if body.shape == "box":
            return p.createCollisionShape(p.GEOM_BOX, halfExtents=(np.asarray(body.size) / 2).tolist(),
                                          physicsClientId=c, **extra)
        if body.shape == "sphere":
            return p.createCollisionShape(p.GEOM_SPHERE, radius=float(body.radius), physicsClientId=c)
        if body.shape == "plane":
            return p.createCollisionShape(p.GEOM_PLANE, planeNormal=np.asarray(body.normal).tolist(),
                                          physicsClientId=c)
        vertices = np.asarray(body.vertices) if V is None else np.asarray(body.vertices) @ V  # rows: Vᵀ v
        return p.createCollisionShape(p.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=c)

    def _material(self, b):
        p, c = self._p, self.client
        extra = {} if self.margin is None else {"collisionMargin": float(self.margin)}
        p.changeDynamics(b, -1, physicsClientId=c, **self.material, **extra)

    def _create_static(self, body, x, R):
        """A static body: mass 0 (pybullet's fixed), at its pose (a plane: a point on it and its normal)."""
        p, c = self._p, self.client
        orientation = [0, 0, 0, 1] if body.shape == "plane" else _xyzw(matrix_to_quat_wxyz(R))
        b = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=self._shape(body), basePosition=x.tolist(),
                              baseOrientation=orientation, useMaximalCoordinates=self.maximal, physicsClientId=c)
        if b < 0:
            raise EngineError(f"pybullet: createMultiBody failed for static body {body.name!r}")
        self._material(b)
        return b

    def _create(self, body, m, I, V, x, Q, v, omega):
        p, c = self._p, self.client
        shape = self._shape(body, V)  # our body axes inside the principal frame: Vᵀ
        b = p.createMultiBody(baseMass=float(m), baseCollisionShapeIndex=shape, basePosition=x.tolist(),
                              baseOrientation=_xyzw(matrix_to_quat_wxyz(Q)),
                              baseInertialFramePosition=[0, 0, 0], baseInertialFrameOrientation=[0, 0, 0, 1],
                              useMaximalCoordinates=self.maximal, physicsClientId=c)
        if b < 0:
            raise EngineError(f"pybullet: createMultiBody failed for body {body.name!r}")
        sleep = {} if self.sleeping else {"activationState": p.ACTIVATION_STATE_DISABLE_SLEEPING}
        p.changeDynamics(b, -1, mass=float(m), localInertiaDiagonal=I.tolist(), **self.body_dynamics, **sleep,
                         physicsClientId=c)
        if self.contact:
            self._material(b)
        else:
            p.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=c)  # collisions off
        p.resetBasePositionAndOrientation(b, x.tolist(), _xyzw(matrix_to_quat_wxyz(Q)), physicsClientId=c)
        p.resetBaseVelocity(b, v.tolist(), omega.tolist(), physicsClientId=c)  # both world frame
        return b

    def advance(self, h, k):
        p, c = self._p, self.client
        if h != self._h:
            p.setPhysicsEngineParameter(fixedTimeStep=float(h), numSubSteps=0, physicsClientId=c)
            self._h = h
        for _ in range(k):
            if self.damping is not None:
                self._apply_damping()
            p.stepSimulation(physicsClientId=c)
            if self.contact:
                self._track_penetration()

    def _track_penetration(self):
        """The deepest penetration over all steps: −min contactDistance over pybullet's contact points."""
        points = self._p.getContactPoints(physicsClientId=self.client)
        if points:
            self.max_penetration = max(self.max_penetration, -min(pt[8] for pt in points))

    def _apply_damping(self):
        """f = −c p, τ = −k L of the current state, at each COM, world frame (cleared by pybullet after the step).

        p = m v and L = Q diag(I) Qᵀ ω from the base's pose and world velocities (no full State: this runs
        every step).
        """
        p, cl = self._p, self.client
        c, k = self.damping.linear, self.damping.angular
        for i, b in zip(self.ids, self.handles):
            pos, quat = p.getBasePositionAndOrientation(b, physicsClientId=cl)
            lin, ang = p.getBaseVelocity(b, physicsClientId=cl)
            Q = quat_wxyz_to_matrix(_wxyz(quat))
            L = Q @ (self.I[i] * (Q.T @ np.asarray(ang)))  # L = Q diag(I) Qᵀ ω
            f = -c * self.model.m[i] * np.asarray(lin)  # f = −c p
            p.applyExternalForce(b, -1, f.tolist(), list(pos), p.WORLD_FRAME, physicsClientId=cl)
            p.applyExternalTorque(b, -1, (-k * L).tolist(), p.WORLD_FRAME, physicsClientId=cl)  # τ = −k L

    def state(self):
        p, c = self._p, self.client
        n = self.model.n
        x, v, omega = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        Q = np.repeat(np.eye(3)[None], n, axis=0)
        for i, b in zip(self.ids, self.handles):
            pos, quat = p.getBasePositionAndOrientation(b, physicsClientId=c)
            lin, ang = p.getBaseVelocity(b, physicsClientId=c)
            x[i], v[i], omega[i] = pos, lin, ang
            q = _wxyz(quat)
            Q[i] = quat_wxyz_to_matrix(q / np.linalg.norm(q))
        return state_from_engine(self.model, self.state0, self.I, self.V, x, Q, v, omega)

    def close(self):
        if self.client is not None and self.client >= 0:
            try:
                self._p.disconnect(physicsClientId=self.client)
            finally:
                self.client = None


def contact_approximations(scene, params, maximal=False):
    """What pybullet's contact model does differently from the scene's, in sentences (for meta and tables)."""
    eps = scene.contact.restitution
    ways = []
    if params["restitutionVelocityThreshold"] > 0:
        ways.append(f"no bounce below {params['restitutionVelocityThreshold']:.3g} m/s "
                    "(restitutionVelocityThreshold)")
    if params["contactBreakingThreshold"] > 1e-3:
        ways.append(f"speculative contacts up to {params['contactBreakingThreshold']:g} m apart lose gap/dt of "
                    "the rebound (contactBreakingThreshold)")
    if params["contactERP"] > 0:
        ways.append(f"the penetration push-out adds speed (contactERP {params['contactERP']:g})")
    out = [f"restitution {eps:g}: sequential impulses; " + ("; ".join(ways) if ways else
           "exact at the first bounce (measured), the penetration left uncorrected")]
    if "friction" in scene.effects:
        mu = scene.contact.friction
        if maximal:
            out.append(f"friction {mu:g}: rigid-body solver, two friction directions per contact whatever "
                       "enableConeFriction says (measured: 1.7 % too strong on an incline, and the sliding box "
                       "turns by 1 rad)")
        elif not params["enableConeFriction"]:
            out.append(f"friction {mu:g}: pyramid of two directions (enableConeFriction 0)")
        else:
            out.append(f"friction {mu:g}: the multibody cone, still direction-dependent (measured: +8.7 % "
                       "downhill acceleration with the box yawed 45° on the incline, exact along its edges)")
    return out


def explain(scene, bodies="multibody", maximal_coordinates=None, settings=None, dt=None):
    """How each scene parameter is mapped to pybullet (lines of text)."""
    model = scene.model()
    maximal = _body_kind(bodies, maximal_coordinates) == "maximal"
    values, chosen = resolve("pybullet", SETTINGS, settings)
    kind = "btRigidBody (bodies=maximal, useMaximalCoordinates=True)" if maximal else \
        "btMultiBody base (bodies=multibody, the default)"
    lines = ["mapping:"]
    lines += body_lines(scene, model, GEOMS)
    lines += [
        f"  body: createMultiBody, {kind}; base frame = inertial frame = principal frame of J0, "
        "changeDynamics(mass=m, localInertiaDiagonal=principal moments); the shape is turned by V^T inside it",
        "  orientation: base orientation Q = R V, back R = Q V^T; quaternions converted (w,x,y,z) <-> (x,y,z,w)",
        "  initial velocity: resetBaseVelocity(v, omega), both world frame; read back with getBaseVelocity",
    ]
    lines += effect_lines(
        scene,
        "setGravity",
        "pybullet's own damping (c (1 + |v|) per unit time for a multibody) is not linear: it is set to 0 and "
        "f = -c p, tau = -k L are applied as external force/torque at the COM at the start of each step "
        "(explicit, first order)",
    )
    if "damping" not in scene.effects and (values["linearDamping"] or values["angularDamping"]):
        lines = [line if not line.startswith("  damping: not declared") else
                 "  damping: not declared, but pybullet's own damping is set (below): the bodies are damped"
                 for line in lines]
    lines += [
        "  engine damping: " + (f"linearDamping = angularDamping = {values['linearDamping']:g}"
                                if values["linearDamping"] == values["angularDamping"] else
                                f"linearDamping = {values['linearDamping']:g}, angularDamping = "
                                f"{values['angularDamping']:g}")
        + " (pybullet's default 0.04 would damp every scene; 0 unless set)",
        "  time step: fixedTimeStep = dt, numSubSteps = 0 (one step per stepSimulation)",
        "  integrator: semi-implicit Euler (pybullet has no other); the scene's integrator name applies to the "
        "reference only",
        "  gyroscopic term omega x J omega: included — " + (
            "implicitly (energy decays slowly)" if maximal else "explicitly (energy grows slowly)"),
        f"  base velocity clamp (100 m/s, 100 rad/s by default): maxJointVelocity = {values['maxJointVelocity']:g}",
        "  sleeping: " + ("allowed (pybullet's default)" if values["sleeping"] else "disabled"),
    ]
    approximate = []
    if "contact" in scene.effects:
        params, material = engine_parameters(scene, scene.dt if dt is None else dt, values)
        approximate = contact_approximations(scene, params, maximal)
        lines += [
            "  contact: every body collides; static bodies are mass-0 bodies (a plane: GEOM_PLANE through its point)",
            f"  material of EVERY body (static ones too): restitution sqrt(eps) = {material['restitution']:.6g}, "
            f"lateralFriction sqrt(mu) = {material['lateralFriction']:.6g} (pybullet multiplies the two bodies' "
            "values: the product is the scene's), rollingFriction = spinningFriction = 0",
            "  setPhysicsEngineParameter on every run (contactBreakingThreshold is process-global): "
            + ", ".join(f"{k}={v:g}" for k, v in params.items()),
            "  collisionMargin: " + (f"{values['collisionMargin']:g} m" if values["collisionMargin"] is not None
                                     else "pybullet's default 0.001 m (inside a box, outside a mesh)"),
        ]
    else:
        lines.append("  collisions: filtered out (group/mask 0)")
    if chosen:
        lines.append("  given by --set: " + ", ".join(f"{k}={v}" for k, v in chosen.items()))
    lines += ["settings (--set KEY=VALUE):"] + describe(SETTINGS)
    lines += [
        "cannot represent:",
        "  a full inertia matrix directly (only its diagonal): represented through the principal frame above",
        "  the scene's integrator: only first-order semi-implicit Euler is available",
    ]
    lines += ["approximate (marked in the result's meta):"] + ([f"  {a}" for a in approximate] or ["  nothing"])
    return lines
