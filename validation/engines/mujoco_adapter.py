"""The scene in MuJoCo: a generated MJCF with one free body per moving body.

Translation (see also ``validation.engines`` and docs/engines.md):

* body frame := the principal frame of J0 (``principal_frames``): ``<inertial diaginertia="I1 I2 I3">`` at the
  body origin, the geom turned by Vᵀ inside the body; qpos = (x, quat(Q)), Q = R V, in MuJoCo's (w, x, y, z).
* free joint velocities: qvel[0:3] is the COM velocity in the world frame; qvel[3:6] is ω in the BODY frame
  (here: the principal frame), so ω_body = Qᵀ ω_world in, ω_world = Q ω_body out.
* state is read from qpos/qvel after each mj_step — not from xpos/xmat, which mj_step leaves at the
  positions *before* its last integration.
* integrator: option ``integrator`` = "RK4" (default: 4th order, the best for smooth free flight), "Euler"
  (semi-implicit, damping implicit), "implicit", "implicitfast"; timestep = dt.
* gravity: ``opt.gravity`` = the scene's g if "gravity" is declared, else 0.
* damping: f = −c p, τ = −k L is MuJoCo's joint damping qfrc = −d·qvel per dof with
  d = c·m on the three translational dofs (p = m v) and d = k·Iᵢ on the three rotational ones. This is exact
  only because the rotational dofs are principal-frame components, where L = diag(I) ω. In a non-principal
  body frame a per-dof damping cannot give −k L (L = J0 ω couples the components).
* collisions disabled (``<flag contact="disable"/>``, contype = conaffinity = 0).
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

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

__all__ = ["Session", "mjcf", "explain", "version", "INTEGRATORS", "DEFAULT_INTEGRATOR"]

# Our option value → MuJoCo's integrator attribute (the names MJCF uses).
INTEGRATORS = {"rk4": "RK4", "euler": "Euler", "implicit": "implicit", "implicitfast": "implicitfast"}
DEFAULT_INTEGRATOR = "RK4"
OPTIONS = ("integrator",)


def version():
    import mujoco

    return mujoco.__version__


def _integrator_name(integrator):
    key = str(integrator).lower()
    if key not in INTEGRATORS:
        raise EngineError(f"mujoco: unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS.values())}")
    return INTEGRATORS[key]


def _f(values):
    """Numbers for MJCF at full double precision."""
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))


def mjcf(scene, model=None, state0=None, dt=None, integrator=DEFAULT_INTEGRATOR):
    """The MJCF text for ``scene``: one free body per moving body, in its principal frame; statics left out."""
    model = scene.model() if model is None else model
    state0 = scene.initial_state() if state0 is None else state0
    I, V, Q, _, _ = engine_initial_frames(model, state0)
    g = scene.gravity if "gravity" in scene.effects else np.zeros(3)
    quat = matrix_to_quat_wxyz(Q)
    geom_quat = matrix_to_quat_wxyz(np.swapaxes(V, -1, -2))  # our body axes in the principal frame: Vᵀ
    bodies = []
    for i, b in enumerate(scene.bodies):
        if b.static:
            continue
        if b.shape == "box":
            geom = f'type="box" size="{_f(np.asarray(b.size) / 2)}"'
        else:
            geom = f'type="sphere" size="{_f(b.radius)}"'
        bodies.append(
            f'    <body name={quoteattr(b.name)} pos="{_f(state0.x[i])}" quat="{_f(quat[i])}">\n'
            f'      <freejoint name={quoteattr(b.name)}/>\n'
            f'      <inertial pos="0 0 0" mass="{_f(model.m[i])}" diaginertia="{_f(I[i])}"/>\n'
            f'      <geom {geom} quat="{_f(geom_quat[i])}" contype="0" conaffinity="0"/>\n'
            f"    </body>"
        )
    return (
        f'<mujoco model={quoteattr(scene.name)}>\n'
        f'  <compiler angle="radian" inertiafromgeom="false"/>\n'
        f'  <option timestep="{_f(scene.dt if dt is None else dt)}" integrator="{_integrator_name(integrator)}" '
        f'gravity="{_f(g)}" density="0" viscosity="0">\n'
        f'    <flag contact="disable"/>\n'
        f"  </option>\n"
        f"  <worldbody>\n" + "\n".join(bodies) + "\n  </worldbody>\n</mujoco>\n"
    )


class Session:
    """One MuJoCo model and data for a scene; ``advance(h, k)`` takes k mj_steps of h seconds."""

    def __init__(self, scene, model, state0, integrator=DEFAULT_INTEGRATOR, **options):
        mujoco = open_engine("mujoco", options, OPTIONS)
        self._mujoco = mujoco
        self.model, self.state0 = model, state0
        self.I, self.V, Q, v, omega = engine_initial_frames(model, state0)
        name = _integrator_name(integrator)
        xml = mjcf(scene, model, state0, integrator=name)
        try:
            self.m = mujoco.MjModel.from_xml_string(xml)
        except ValueError as err:
            raise EngineError(f"mujoco: cannot compile the scene: {' '.join(str(err).split())}") from None
        self.d = mujoco.MjData(self.m)
        self.ids = np.flatnonzero(model.dynamic)
        self.qadr, self.vadr = [], []
        for i in self.ids:
            joint = self.m.joint(model.names[i])
            self.qadr.append(int(joint.qposadr[0]))
            self.vadr.append(int(joint.dofadr[0]))
            self.d.qpos[self.qadr[-1] : self.qadr[-1] + 7] = np.concatenate([state0.x[i], matrix_to_quat_wxyz(Q[i])])
            self.d.qvel[self.vadr[-1] : self.vadr[-1] + 3] = v[i]  # world frame
            self.d.qvel[self.vadr[-1] + 3 : self.vadr[-1] + 6] = Q[i].T @ omega[i]  # ω_body = Qᵀ ω_world
        if "damping" in scene.effects:
            c, k = scene.damping.linear, scene.damping.angular
            for i, a in zip(self.ids, self.vadr):
                self.m.dof_damping[a : a + 3] = c * model.m[i]  # −c m v = −c p
                self.m.dof_damping[a + 3 : a + 6] = k * self.I[i]  # −k Iᵢ ωᵢ = −k Lᵢ (principal frame)
        self.settings = {
            "integrator": f"mujoco {name}",
            "timestep": "dt (the last output interval: equal steps <= dt)",
            "gravity": self.m.opt.gravity.tolist(),
            "contact": "disabled",
            "dof_damping": self.m.dof_damping.tolist(),
        }

    def advance(self, h, k):
        self.m.opt.timestep = h
        for _ in range(k):
            self._mujoco.mj_step(self.m, self.d)

    def state(self):
        n = self.model.n
        x, v, omega = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        Q = np.repeat(np.eye(3)[None], n, axis=0)
        for i, qa, va in zip(self.ids, self.qadr, self.vadr):
            qpos, qvel = self.d.qpos, self.d.qvel
            x[i] = qpos[qa : qa + 3]
            Q[i] = quat_wxyz_to_matrix(qpos[qa + 3 : qa + 7] / np.linalg.norm(qpos[qa + 3 : qa + 7]))
            v[i] = qvel[va : va + 3]
            omega[i] = Q[i] @ qvel[va + 3 : va + 6]  # ω_world = Q ω_body
        return state_from_engine(self.model, self.state0, self.I, self.V, x, Q, v, omega)

    def close(self):
        self.m = self.d = None


def explain(scene, integrator=DEFAULT_INTEGRATOR):
    """How each scene parameter is mapped to MuJoCo (lines of text)."""
    model = scene.model()
    name = _integrator_name(integrator)
    lines = ["mapping:"]
    lines += body_lines(scene, model)
    lines += [
        "  body frame: MuJoCo body = principal frame of J0 (diaginertia, COM at the origin); orientation Q = R V, "
        "back R = Q V^T; quaternions (w, x, y, z) as in scenes",
        "  initial velocity: qvel[0:3] = v (world), qvel[3:6] = Q^T omega (free-joint angular velocity is in the "
        "BODY frame); read back from qpos/qvel after each mj_step",
    ]
    lines += effect_lines(
        scene,
        "opt.gravity",
        "joint damping per dof, d = c m on translation and d = k I_i on rotation (exact: the rotational dofs "
        "are principal-frame components, where L_i = I_i omega_i)"
        + ("; with Euler it is integrated implicitly" if name == "Euler" else ""),
    )
    lines += [
        f"  integrator: mujoco {name} with timestep = dt"
        + (" (4th order; the scene's own integrator name applies to the reference only)" if name == "RK4" else
           " (the scene's own integrator name applies to the reference only)"),
        "  gyroscopic term omega x J omega: part of MuJoCo's bias force (RNE), integrated by the chosen integrator",
        "  collisions: disabled (flag contact=disable, contype = conaffinity = 0)",
        "cannot represent:",
        "  contact and friction (refused for now); MuJoCo's soft contact has no restitution coefficient anyway",
        "  damping in a non-principal body frame (avoided by the principal-frame choice above)",
    ]
    if "contact" in scene.effects:
        lines.append("  -> this scene declares 'contact': run() raises EngineError")
    return lines
