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
* time step: ``fixedTimeStep = dt`` with ``numSubSteps = 0``: every ``stepSimulation`` is one step of
  fixedTimeStep, no sub-stepping.
* integrator: pybullet has one: semi-implicit (symplectic) Euler, v ← v + h a(x, v), then x ← x + h v.
  The gyroscopic term ω × Jω is included (a tennis racket flips; see docs/engines.md): explicitly in a
  multibody (energy grows), implicitly in a maximal-coordinates rigid body (energy decays).
* gravity: ``setGravity`` = the scene's g if "gravity" is declared, else 0.
"""

from __future__ import annotations

import numpy as np

from reference.algebra import matrix_to_quat_wxyz, quat_wxyz_to_matrix

from . import (
    EngineError,
    body_lines,
    effect_lines,
    engine_initial_frames,
    open_engine,
    state_from_engine,
)

__all__ = ["Session", "explain", "version", "MAX_VELOCITY"]

# Above any speed a scene can mean (m/s and rad/s), so that pybullet's clamp of base velocities never acts.
MAX_VELOCITY = 1e10
OPTIONS = ("maximal_coordinates",)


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


class Session:
    """One pybullet DIRECT connection for a scene; ``advance(h, k)`` takes k stepSimulation calls of h seconds."""

    def __init__(self, scene, model, state0, maximal_coordinates=False, **options):
        pybullet = open_engine("pybullet", options, OPTIONS)
        self._p = p = pybullet
        self.model, self.state0 = model, state0
        self.I, self.V, Q, v, omega = engine_initial_frames(model, state0)
        self.maximal = bool(maximal_coordinates)
        self.damping = scene.damping if "damping" in scene.effects else None
        self.client = p.connect(p.DIRECT)
        self._h = None
        try:
            g = scene.gravity if "gravity" in scene.effects else np.zeros(3)
            p.setGravity(*map(float, g), physicsClientId=self.client)
            p.setPhysicsEngineParameter(fixedTimeStep=float(scene.dt), numSubSteps=0, physicsClientId=self.client)
            self.ids = np.flatnonzero(model.dynamic)
            self.handles = [self._create(scene.bodies[i], model.m[i], self.I[i], self.V[i], state0.x[i], Q[i],
                                         v[i], omega[i]) for i in self.ids]
        except BaseException:
            self.close()
            raise
        self.settings = {
            "integrator": "pybullet semi-implicit Euler (" + ("btRigidBody, maximal coordinates" if self.maximal
                                                              else "btMultiBody base") + ")",
            "fixedTimeStep": "dt (the last output interval: equal steps <= dt)",
            "numSubSteps": 0,
            "gravity": [float(x) for x in g],
            "linearDamping": 0.0,
            "angularDamping": 0.0,
            "scene damping": "external force -c p and torque -k L at the start of each step" if self.damping
            else "none",
            "maxJointVelocity": MAX_VELOCITY,
            "sleeping": "disabled",
        }

    def _create(self, body, m, I, V, x, Q, v, omega):
        p, c = self._p, self.client
        frame = _xyzw(matrix_to_quat_wxyz(V.T))  # our body axes inside the principal frame: Vᵀ
        if body.shape == "box":
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=(np.asarray(body.size) / 2).tolist(),
                                           collisionFrameOrientation=frame, physicsClientId=c)
        else:
            shape = p.createCollisionShape(p.GEOM_SPHERE, radius=float(body.radius), physicsClientId=c)
        b = p.createMultiBody(baseMass=float(m), baseCollisionShapeIndex=shape, basePosition=x.tolist(),
                              baseOrientation=_xyzw(matrix_to_quat_wxyz(Q)),
                              baseInertialFramePosition=[0, 0, 0], baseInertialFrameOrientation=[0, 0, 0, 1],
                              useMaximalCoordinates=self.maximal, physicsClientId=c)
        if b < 0:
            raise EngineError(f"pybullet: createMultiBody failed for body {body.name!r}")
        p.changeDynamics(b, -1, mass=float(m), localInertiaDiagonal=I.tolist(), linearDamping=0.0,
                         angularDamping=0.0, maxJointVelocity=MAX_VELOCITY,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c)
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


def explain(scene, maximal_coordinates=False):
    """How each scene parameter is mapped to pybullet (lines of text)."""
    model = scene.model()
    kind = "btRigidBody (useMaximalCoordinates=True)" if maximal_coordinates else "btMultiBody base (default)"
    lines = ["mapping:"]
    lines += body_lines(scene, model)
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
    lines += [
        "  engine damping: linearDamping = angularDamping = 0 (pybullet's default 0.04 would damp every scene)",
        "  time step: fixedTimeStep = dt, numSubSteps = 0 (one step per stepSimulation)",
        "  integrator: semi-implicit Euler (pybullet has no other); the scene's integrator name applies to the "
        "reference only",
        "  gyroscopic term omega x J omega: included — " + (
            "implicitly (energy decays slowly)" if maximal_coordinates else "explicitly (energy grows slowly)"),
        f"  base velocity clamp (100 m/s, 100 rad/s by default): raised to {MAX_VELOCITY:g} (maxJointVelocity)",
        "  sleeping: disabled; collisions: filtered out (group/mask 0)",
        "cannot represent:",
        "  contact and friction (refused for now); pybullet multiplies the two bodies' restitution and friction",
        "  a full inertia matrix directly (only its diagonal): represented through the principal frame above",
        "  the scene's integrator: only first-order semi-implicit Euler is available",
    ]
    if "contact" in scene.effects:
        lines.append("  -> this scene declares 'contact': run() raises EngineError")
    return lines
