"""The scene in MuJoCo: a generated MJCF with one free body per moving body, and its contacts.

Translation (see also ``validation.engines`` and docs/engines.md):

* body frame := the principal frame of J0 (``principal_frames``): ``<inertial diaginertia="I1 I2 I3">`` at the
  body origin, the geom turned by Vᵀ inside the body; qpos = (x, quat(Q)), Q = R V, in MuJoCo's (w, x, y, z).
* free joint velocities: qvel[0:3] is the COM velocity in the world frame; qvel[3:6] is ω in the BODY frame
  (here: the principal frame), so ω_body = Qᵀ ω_world in, ω_world = Q ω_body out.
* state is read from qpos/qvel after each mj_step — not from xpos/xmat, which mj_step leaves at the
  positions *before* its last integration.
* integrator: ``integrator`` = "rk4" (default: 4th order, the best for smooth free flight), "euler"
  (semi-implicit, damping implicit), "implicit", "implicitfast"; timestep = dt.
* gravity: ``opt.gravity`` = the scene's g if "gravity" is declared, else 0.
* damping: f = −c p, τ = −k L is MuJoCo's joint damping qfrc = −d·qvel per dof with
  d = c·m on the three translational dofs (p = m v) and d = k·Iᵢ on the three rotational ones. This is exact
  only because the rotational dofs are principal-frame components, where L = diag(I) ω. In a non-principal
  body frame a per-dof damping cannot give −k L (L = J0 ω couples the components).
* without "contact": collisions disabled (``<flag contact="disable"/>``, contype = conaffinity = 0) and static
  bodies left out. With "contact": every body's geom collides (static ones are geoms of the world body: a
  plane as ``type="plane"``, boxes, spheres, convex bodies as ``type="mesh"`` from their vertices, whose
  convex hull MuJoCo collides), ``margin = gap = 0``.
* restitution: MuJoCo has none; its contact is a spring–damper in constraint space. With a constant impedance
  (``solimp`` dmin = dmax = d) and solref in its direct form (−K, −B), the normal gap r obeys
  r̈ + B ṙ + K r = (1 − d) a₀ while in contact (MuJoCo's "Solver parameters": a₁ + d (b v + k r) = (1 − d) a₀
  with b = B/dmax, k = K d/dmax²). The contact only pushes, so it lets go when B ṙ + K r reaches 0, before r
  returns to 0: the rebound is the unilateral Kelvin–Voigt one, ``unilateral_restitution(ζ)`` (closed form),
  and ``damping_ratio`` inverts it. K = (π/τ)² with τ the contact time (``contact_time``, default 10 dt;
  ``settings={"contact_time": S}`` holds it at S seconds whatever dt, so a sweep over dt keeps one stiffness),
  B = 2ζ√K. The bilateral formula ζ = −ln ε/√(π² + ln² ε) would overshoot ε (0.550 instead of 0.5). What MuJoCo
  then achieves also depends on the step (contacts are found at step starts): measured, and marked
  *approximate* in the result, never claimed exact.
* friction: condim 3 with friction (sliding μ, torsional and rolling 0), condim 1 without; ``cone`` =
  "elliptic" by default (MuJoCo's own default "pyramidal" makes the friction limit depend on the slip's
  direction); two geoms combine by the maximum of their friction, so every geom gets the scene's μ.
"""

from __future__ import annotations

import logging
import math
from xml.sax.saxutils import quoteattr

import numpy as np

from reference.algebra import matrix_to_quat_wxyz, quat_wxyz_to_matrix

from ..errors import EngineError
from .translation import body_lines, effect_lines, engine_initial_frames, open_engine, state_from_engine
from .settings import Setting, describe, resolve

__all__ = ["Session", "mjcf", "explain", "version", "INTEGRATORS", "DEFAULT_INTEGRATOR", "SETTINGS",
           "contact_parameters", "damping_ratio", "unilateral_restitution", "MUJOCO_DEFAULTS",
           "MUJOCO_DEFAULT_INTEGRATOR", "CONTACT_STEPS"]

# Our option value → MuJoCo's integrator attribute (the names MJCF uses).
INTEGRATORS = {"rk4": "RK4", "euler": "Euler", "implicit": "implicit", "implicitfast": "implicitfast"}
DEFAULT_INTEGRATOR = "rk4"
SOLVERS = {"newton": "Newton", "cg": "CG", "pgs": "PGS"}  # our setting value → MJCF's solver attribute
OPTIONS = ("integrator", "settings")

# Constant impedance d of every contact (solimp dmin = dmax = d): close to 1 so that the contact follows the
# spring–damper above and a resting body sinks only (1 − d) g / (d K) (a fraction of a micrometre here).
IMPEDANCE = 0.99
# The contact duration τ in steps: MuJoCo's RK4 resolves an oscillation of ω_d dt = π/10 to ~1e-4 per period.
CONTACT_STEPS = 10

SETTINGS = (
    Setting("cone", "choice", "elliptic", "friction cone (MuJoCo's default pyramidal depends on direction)",
            choices=("elliptic", "pyramidal")),
    Setting("impratio", "float", 1.0, "ratio of frictional to normal impedance (MuJoCo's default 1)",
            positive=True),
    Setting("contact_time", "float", None, f"contact duration tau, s, of the restitution mapping "
            f"(default {CONTACT_STEPS} dt)", positive=True),
    Setting("solref", "floats", None, "overrides the mapped solref (two numbers: timeconst, dampratio, or "
            "-stiffness, -damping)", count=2),
    Setting("solimp", "floats", None, f"overrides solimp (default dmin = dmax = {IMPEDANCE}, width 0.001, "
            "midpoint 0.5, power 2)", count=(3, 5)),
    Setting("noslip_iterations", "int", 0, "MuJoCo's no-slip post-solve (default 0: off)", low=0),
    Setting("iterations", "int", 100, "constraint solver iterations (MuJoCo's default 100)", low=1),
    Setting("tolerance", "float", 1e-10, "constraint solver tolerance (MuJoCo's default 1e-8)", positive=True),
    Setting("solver", "choice", "newton", "constraint solver (MuJoCo's default newton)", choices=tuple(SOLVERS)),
)

# Every setting at MuJoCo's own value, as a user gets it without tuning anything ("mujoco defaults" in ``rigid
# compare``, with MuJoCo's default integrator Euler): solref (timeconst 0.02 s, dampratio 1) and solimp
# (0.9, 0.95, 0.001, 0.5, 2) instead of the restitution mapping (MuJoCo has no ε: its default contact is
# critically damped whatever the scene's ε), the pyramidal cone, tolerance 1e-8. The scene's μ, gravity, dt and
# shapes are still translated.
MUJOCO_DEFAULTS = {"cone": "pyramidal", "impratio": 1.0, "solref": (0.02, 1.0), "solimp": (0.9, 0.95, 0.001, 0.5, 2.0),
                   "noslip_iterations": 0, "iterations": 100, "tolerance": 1e-8, "solver": "newton"}
MUJOCO_DEFAULT_INTEGRATOR = "euler"

LOG = logging.getLogger(__name__)

LARGE_SCENE_BODIES = 2000  # above it, the MJCF sets the arena size (see ``mjcf``)


def version():
    import mujoco

    return mujoco.__version__


def route_warnings(mujoco):
    """Send MuJoCo's warnings to Python's logging (stderr by default) instead of its own handler, which also
    appends them to a MUJOCO_LOG.TXT in whatever directory the user happens to be in."""
    mujoco.set_mju_user_warning(lambda message: LOG.warning("MuJoCo: %s", message.strip()))


def _integrator_name(integrator):
    key = str(integrator).lower()
    if key not in INTEGRATORS:
        raise EngineError(f"mujoco: unknown integrator {integrator!r}; allowed: {', '.join(INTEGRATORS)}")
    return INTEGRATORS[key]


def _f(values):
    """Numbers for MJCF at full double precision."""
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))


def unilateral_restitution(zeta):
    """ε of a unilateral linear spring–damper (Kelvin–Voigt) contact with damping ratio ζ < 1, exactly.

    With x the penetration, ẍ + 2βẋ + ω₀² x = 0, β = ζω₀, ω = ω₀√(1 − ζ²), x(0) = 0, ẋ(0) = v₀:
    x = (v₀/ω) e^{−βt} sin ωt. The contact pushes only while its force ω₀² x + 2βẋ > 0; that force vanishes
    at ωt_c = π − atan2(2βω, ω² − β²) (= π − 2 arctan(β/ω)), where ẋ(t_c) = −v₀ e^{−βt_c} exactly, so
        ε = exp(−(β/ω) (π − atan2(2βω, ω² − β²)))
    (Schwager & Pöschel, Granular Matter 2007). Above exp(−ζπ/√(1 − ζ²)), the bilateral oscillator's value:
    the body leaves before x returns to 0, so the damper has less time to take energy. ζ → 1 gives ε → e⁻²; ζ = 0 gives 1.
    """
    if zeta <= 0.0:
        return 1.0
    if zeta >= 1.0:
        return math.exp(-2.0)
    ratio = zeta / math.sqrt(1.0 - zeta**2)  # β/ω
    return math.exp(-ratio * (math.pi - math.atan2(2.0 * ratio, 1.0 - ratio**2)))


def damping_ratio(restitution):
    """The ζ whose unilateral spring–damper rebounds with ε (``unilateral_restitution`` inverted by brentq).

    ε = 1 → ζ = 0. ε ≤ e⁻² (0.135) cannot be reached below critical damping: ζ = 1 is returned and the
    adapter marks the restitution approximate (achieved: e⁻²).
    """
    from scipy.optimize import brentq

    if restitution >= 1.0:
        return 0.0
    if restitution <= math.exp(-2.0):
        return 1.0
    return brentq(lambda z: unilateral_restitution(z) - restitution, 0.0, 1.0 - 1e-15, xtol=1e-15, rtol=1e-15)


def contact_parameters(scene, dt, values):
    """solref, solimp, condim, friction of every geom, and what is approximate (dict).

    values : the resolved ``SETTINGS`` (``settings.resolve``)
    """
    contact = scene.contact
    eps = contact.restitution
    mu = contact.friction if "friction" in scene.effects else 0.0
    tau = values["contact_time"] if values["contact_time"] is not None else CONTACT_STEPS * dt
    tau_from = f"{CONTACT_STEPS} dt" if values["contact_time"] is None else "given (s)"
    zeta = damping_ratio(eps)
    achieved = unilateral_restitution(zeta)
    if values["solref"] is not None:
        solref, mapping = tuple(values["solref"]), "solref given by --set (the restitution mapping is not used)"
        tau, tau_from = None, "not used (solref given)"
    else:
        omega0 = math.pi / tau  # K = (π/τ)²: an undamped contact would last τ
        solref = (-omega0**2, -2.0 * zeta * omega0)  # direct form (−K, −B), mass-normalised
        mapping = (f"eps = {eps:g} -> zeta = {zeta:.6g} (unilateral spring-damper: eps = exp(-(b/w)(pi - "
                   f"atan2(2bw, w^2 - b^2))), b = zeta w0, w = w0 sqrt(1 - zeta^2)); tau = {tau:g} s -> "
                   f"w0 = pi/tau = {omega0:.6g} rad/s; solref = (-K, -B) = (-w0^2, -2 zeta w0) = "
                   f"({solref[0]:.6g}, {solref[1]:.6g})")
    solimp = tuple(values["solimp"]) if values["solimp"] is not None else (IMPEDANCE, IMPEDANCE, 0.001, 0.5, 2.0)
    if tau is None:
        approximate = [f"restitution {eps:g}: not represented (solref = {list(solref)} given, not mapped from eps); "
                       "MuJoCo's soft contact penetrates"]
    else:
        approximate = [f"restitution {eps:g}: MuJoCo's soft contact (a spring-damper of about {tau:g} s) mapped to "
                       "solref; the contact penetrates and the rebound is approximate"
                       + (f" (eps below e^-2 needs overdamping: critical damping gives {achieved:.3f})"
                          if eps < achieved - 1e-12 else "")]
    if mu > 0.0 and values["cone"] == "pyramidal":
        approximate.append(f"friction {mu:g}: pyramidal cone (the limit depends on the slip direction)")
    if mu > 0.0:
        approximate.append(f"friction {mu:g}: soft (regularised) friction, a sticking body creeps")
    return {"solref": solref, "solimp": solimp, "condim": 3 if mu > 0.0 else 1, "friction": (mu, 0.0, 0.0),
            "mapping": mapping, "approximate": approximate, "contact_time": tau, "contact_time_from": tau_from,
            "zeta": zeta,
            "mapped_restitution": achieved}


def _geom(b, extra, assets):
    """The geom attributes for body ``b``'s shape (a mesh asset is added to ``assets``)."""
    if b.shape == "box":
        return f'type="box" size="{_f(np.asarray(b.size) / 2)}" {extra}'
    if b.shape == "sphere":
        return f'type="sphere" size="{_f(b.radius)}" {extra}'
    if b.shape == "plane":
        return f'type="plane" size="0 0 1" {extra}'  # size 0 0: infinite
    name = f"hull{len(assets)}"
    assets.append(f'    <mesh name="{name}" vertex="{_f(np.asarray(b.vertices).ravel())}"/>')
    return f'type="mesh" mesh="{name}" {extra}'


def _plane_quat(normal):
    """(w, x, y, z) of a rotation taking the geom's +z onto the plane's outward normal."""
    from scipy.spatial.transform import Rotation

    n = np.asarray(normal, dtype=float)
    if np.allclose(n, [0.0, 0.0, 1.0]):
        return np.array([1.0, 0.0, 0.0, 0.0])
    rot, _ = Rotation.align_vectors([n], [[0.0, 0.0, 1.0]])
    return matrix_to_quat_wxyz(rot.as_matrix())


def mjcf(scene, model=None, state0=None, dt=None, integrator=DEFAULT_INTEGRATOR, settings=None):
    """The MJCF text for ``scene``: one free body per moving body, in its principal frame; static bodies as
    world geoms when the scene declares contact (else left out)."""
    model = scene.model() if model is None else model
    state0 = scene.initial_state() if state0 is None else state0
    dt = scene.dt if dt is None else dt
    values, _ = resolve("mujoco", SETTINGS, settings)
    I, V, Q, _, _ = engine_initial_frames(model, state0)
    g = scene.acting_gravity
    quat = matrix_to_quat_wxyz(Q)
    geom_quat = matrix_to_quat_wxyz(np.swapaxes(V, -1, -2))  # our body axes in the principal frame: Vᵀ
    contact = "contact" in scene.effects
    if contact:
        c = contact_parameters(scene, dt, values)
        collide = (f'contype="1" conaffinity="1" condim="{c["condim"]}" friction="{_f(c["friction"])}" '
                   f'solref="{_f(c["solref"])}" solimp="{_f(c["solimp"])}" margin="0" gap="0"')
    else:
        collide = 'contype="0" conaffinity="0"'
    assets, statics, bodies = [], [], []
    for i, b in enumerate(scene.bodies):
        if b.static:
            if contact:
                q = _plane_quat(b.normal) if b.shape == "plane" else matrix_to_quat_wxyz(state0.R[i])
                statics.append(f'    <geom name={quoteattr(b.name)} pos="{_f(state0.x[i])}" quat="{_f(q)}" '
                               + _geom(b, collide, assets) + "/>")
            continue
        bodies.append(
            f'    <body name={quoteattr(b.name)} pos="{_f(state0.x[i])}" quat="{_f(quat[i])}">\n'
            f'      <freejoint name={quoteattr(b.name)}/>\n'
            f'      <inertial pos="0 0 0" mass="{_f(model.m[i])}" diaginertia="{_f(I[i])}"/>\n'
            f'      <geom name={quoteattr(b.name)} quat="{_f(geom_quat[i])}" ' + _geom(b, collide, assets) + "/>\n"
            f"    </body>"
        )
    option = (f'  <option timestep="{_f(dt)}" integrator="{_integrator_name(integrator)}" gravity="{_f(g)}" '
              f'density="0" viscosity="0"')
    if contact:
        option += (f' cone="{values["cone"]}" impratio="{_f(values["impratio"])}" '
                   f'noslip_iterations="{values["noslip_iterations"]}" iterations="{values["iterations"]}" '
                   f'tolerance="{_f(values["tolerance"])}" solver="{SOLVERS[values["solver"]]}">\n'
                   f"  </option>\n")
    else:
        option += '>\n    <flag contact="disable"/>\n  </option>\n'
    asset = ("  <asset>\n" + "\n".join(assets) + "\n  </asset>\n") if assets else ""
    # MuJoCo's default arena runs out near 10⁴ bodies ("Could not allocate memory"): give large scenes 8 kB each
    size = f'  <size memory="{math.ceil(8e-3 * len(bodies))}M"/>\n' if len(bodies) > LARGE_SCENE_BODIES else ""
    return (
        f'<mujoco model={quoteattr(scene.name)}>\n'
        f'  <compiler angle="radian" inertiafromgeom="false"/>\n'
        + size + option + asset +
        "  <worldbody>\n" + "\n".join(statics + bodies) + "\n  </worldbody>\n</mujoco>\n"
    )


class Session:
    """One MuJoCo model and data for a scene; ``advance(h, k)`` takes k mj_steps of h seconds."""

    def __init__(self, scene, model, state0, dt=None, integrator=DEFAULT_INTEGRATOR, settings=None, **options):
        mujoco = open_engine("mujoco", options, OPTIONS)
        self._mujoco = mujoco
        route_warnings(mujoco)
        self.model, self.state0 = model, state0
        self.I, self.V, Q, v, omega = engine_initial_frames(model, state0)
        name = _integrator_name(integrator)
        values, chosen = resolve("mujoco", SETTINGS, settings)
        dt = scene.dt if dt is None else dt
        xml = mjcf(scene, model, state0, dt=dt, integrator=name, settings=settings)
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
            "dof_damping": self.m.dof_damping.tolist(),
            "given": {k: list(v) if isinstance(v, tuple) else v for k, v in chosen.items()},
        }
        self.approximate = []
        self.max_penetration = 0.0
        self.unstable_at = None  # s: when MuJoCo found the state blowing up and reset it (mjWARN_BADQACC)
        if "contact" in scene.effects:
            c = contact_parameters(scene, dt, values)
            self.settings.update({
                "contact": "on", "cone": values["cone"], "impratio": values["impratio"],
                "solref": list(c["solref"]), "solimp": list(c["solimp"]), "condim": c["condim"],
                "friction": list(c["friction"]), "restitution_mapping": c["mapping"],
                "contact_time": c["contact_time"], "contact_time_from": c["contact_time_from"],
                "noslip_iterations": values["noslip_iterations"], "iterations": values["iterations"],
                "tolerance": values["tolerance"], "solver": values["solver"]})
            self.approximate = c["approximate"]
        else:
            self.settings["contact"] = "disabled"

    def advance(self, h, k):
        self.m.opt.timestep = h
        t = self.d.time
        for _ in range(k):
            self._mujoco.mj_step(self.m, self.d)
            if self.d.ncon:  # the deepest penetration over all steps (contacts of the step just taken)
                self.max_penetration = max(self.max_penetration, self.penetration())
        # MuJoCo answers NaN or huge accelerations by resetting the state to the model's initial one, with a
        # warning on stderr only: record it, so that a reset run is not mistaken for a good one
        if self.unstable_at is None and self.d.warning[self._mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            self.unstable_at = t + k * h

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

    def penetration(self):
        """The deepest penetration now, m (0 if nothing touches): −min over MuJoCo's contacts of their distance."""
        if not self.d.ncon:
            return 0.0
        return float(max(0.0, -np.min(self.d.contact.dist[: self.d.ncon])))

    def close(self):
        self.m = self.d = None


GEOMS = {"box": 'geom type="box" (half sizes)', "sphere": 'geom type="sphere"', "plane": 'geom type="plane" (infinite)',
         "convex": 'geom type="mesh" from the vertices (MuJoCo collides their convex hull)'}


def explain(scene, integrator=DEFAULT_INTEGRATOR, settings=None, dt=None):
    """How each scene parameter is mapped to MuJoCo (lines of text)."""
    model = scene.model()
    name = _integrator_name(integrator)
    values, chosen = resolve("mujoco", SETTINGS, settings)
    lines = ["mapping:"]
    lines += body_lines(scene, model, GEOMS)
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
    ]
    approximate = []
    if "contact" in scene.effects:
        c = contact_parameters(scene, scene.dt if dt is None else dt, values)
        approximate = c["approximate"]
        lines += [
            "  contact: every geom collides (contype = conaffinity = 1), margin = gap = 0; static bodies are world geoms",
            f"  restitution: {c['mapping']}",
            f"  solimp = {list(c['solimp'])} (dmin = dmax: constant impedance, so the contact is the spring-damper)",
            f"  friction: condim {c['condim']}, geom friction {list(c['friction'])} (two geoms combine by the max: "
            f"every geom has the scene's mu); cone = {values['cone']}, impratio = {values['impratio']:g}"
            + ("" if "friction" in scene.effects else " (frictionless: condim 1)"),
            f"  solver: {values['solver']}, iterations {values['iterations']}, tolerance {values['tolerance']:g}, "
            f"noslip_iterations {values['noslip_iterations']}",
        ]
    else:
        lines.append("  collisions: disabled (flag contact=disable, contype = conaffinity = 0)")
    if chosen:
        lines.append("  given by --set: " + ", ".join(f"{k}={v}" for k, v in chosen.items()))
    lines += ["settings (--set KEY=VALUE):"] + describe(SETTINGS)
    lines += ["cannot represent:",
              "  damping in a non-principal body frame (avoided by the principal-frame choice above)"]
    lines += ["approximate (marked in the result's meta):"] + ([f"  {a}" for a in approximate] or ["  nothing"])
    return lines
