"""Contact in the engine adapters, checked independently of the adapters' own code.

Each direct run below is written from the engines' own APIs (MJCF + mj_step, pybullet DIRECT) following the
mapping the adapters DOCUMENT (their docstrings and ``engines.explain``), never by calling or copying the
adapter's functions. The one adapter function used for an expected parameter is
``mujoco_adapter.damping_ratio``, which is itself checked against the closed form and a numerical integration.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from reference.scene import scene_from_dict
from validation import builtin, engines

# --- tolerances ----------------------------------------------------------------------------------------

# A direct run of the same model and the same floating-point operations as the adapter's; the only freedom
# is the last bits of the parameters (quaternion signs, repr of numbers). Measured: 0 to ~1e-15 m.
TOL_FAITHFUL = 1e-9
# solve_ivp (DOP853) at rtol = atol = 1e-12 over one contact: measured |ε_ode − ε_closed| ≤ 1.1e-12.
TOL_RESTITUTION_ODE = 1e-9
# brentq in damping_ratio runs to xtol = rtol = 1e-15: the closed form of its ζ returns ε to 6e-17 (measured).
TOL_INVERSE = 1e-12
# pybullet's restitution with contactERP = erp = 0 and a 0.1 mm breaking threshold: first-bounce ratio is ε
# to ~1e-3 (a colleague's measurement); measured here 1.6e-3 (speeds one step either side, where gravity
# changes v by g dt = 0.23 % of the impact speed) and 1.7e-3 (apex), against a gap ε − ε² = 0.21.
TOL_PYBULLET_BOUNCE = 3e-3
# MuJoCo's spring–damper mapping at dt = τ/20 (dt 1e-4, τ 2e-3): measured first-bounce error 1.2e-2 (ε 0.5),
# 3.9e-3 (0.9), 1.3e-4 (1.0). Contacts are found at step starts, up to v dt = 0.42 mm inside (16 % of the
# contact's depth v/ω0), so the error depends on where the impact falls in a step (not monotone in dt:
# 7.5e-3 at dt 4e-4 for ε 0.5) but is bounded by O(dt/τ); at dt 1e-3 (τ/2) it is 0.07-0.11.
TOL_MUJOCO_BOUNCE = 2e-2
# At dt = τ/80 (2.5e-5) the measured error is ≤ 2.8e-4: the mapping converges to ε.
TOL_MUJOCO_BOUNCE_FINE = 2e-3
# A resting convex body: MuJoCo sinks (1 − d) g/(d K) ≈ 1e-6 m; pybullet's mesh margin is 1 mm outside
# the hull; both well within 2 mm, while MuJoCo's recentring of a frustum would be off by 11 mm.
TOL_REST_HEIGHT = 2e-3
# A body at rest on its face must not turn: measured 4e-17 rad (MuJoCo), 1.4e-4 rad (pybullet's mesh settles).
TOL_REST_TILT = 1e-3


def _needs(engine):
    return pytest.importorskip(engine, reason=f"{engine} is not installed")


# --- scenes ----------------------------------------------------------------------------------------------

def _random_rotation(seed):
    return Rotation.random(random_state=seed).as_matrix()


def tilted_box_scene(duration=1.0):
    """A box with a full (non-diagonal) J0 dropped tilted and spinning on a plane with friction."""
    U = _random_rotation(3)
    J0 = U @ np.diag([0.011, 0.017, 0.023]) @ U.T  # principal axes not the body axes
    q = Rotation.from_rotvec([0.4, -0.3, 0.2]).as_quat()  # x, y, z, w
    return scene_from_dict({
        "name": "tilted-box", "duration": duration, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.5, "friction": 0.4},
        "bodies": [
            {"name": "box", "shape": "box", "size": [0.3, 0.2, 0.1], "mass": 2.0, "inertia": J0.tolist(),
             "position": [0.0, 0.0, 0.4], "orientation": [q[3], q[0], q[1], q[2]],
             "velocity": [0.5, -0.2, 0.0], "angular_velocity": [1.0, 2.0, -0.5]},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
        ],
    })


def ball_drop_scene(restitution=0.8, dt=1e-3, duration=1.0):
    return scene_from_dict({
        "name": f"ball-drop-{restitution:g}", "duration": duration, "dt": dt, "output_dt": dt,
        "effects": ["gravity", "contact"], "gravity": [0.0, 0.0, -9.81], "contact": {"restitution": restitution},
        "bodies": [
            {"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0.0, 0.0, 1.0]},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
        ],
    })


def SCENES():
    return {"ball-drop": (builtin.resolve("ball-drop"), 2.0), "tilted-box": (tilted_box_scene(), 1.0)}


# --- helpers written here from the documented mapping -------------------------------------------------------

def principal(J0):
    """J0 = V diag(I) Vᵀ with det V = +1 (numpy's eigh, a reflection turned into a rotation)."""
    J0 = 0.5 * (J0 + J0.T)
    I, V = np.linalg.eigh(J0)
    if np.linalg.det(V) < 0:
        V[:, 2] = -V[:, 2]
    return I, V


def wxyz(M):
    x, y, z, w = Rotation.from_matrix(M).as_quat()
    return np.array([w, x, y, z])


def xyzw(M):
    return [float(c) for c in Rotation.from_matrix(M).as_quat()]


def from_wxyz(q):
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


def num(values):
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))


def steps_between(t, dt):
    """Equal steps of at most dt between two output times (the sampling ``engines.run`` documents)."""
    gaps = np.diff(t)
    k = np.maximum(1, np.ceil(gaps / dt * (1.0 - 1e-12))).astype(int)
    return gaps / k, k


def closed_form_restitution(zeta):
    """Unilateral Kelvin–Voigt restitution (Schwager & Pöschel 2007)."""
    if zeta == 0.0:
        return 1.0
    s = math.sqrt(1.0 - zeta**2)
    return math.exp(-(zeta / s) * (math.pi - math.atan2(2.0 * zeta * s, 1.0 - 2.0 * zeta**2)))


def mujoco_direct(scene, t, dt, integrator="RK4", contact_time=None):
    """The scene as a hand-written MJCF, stepped with mj_step at the output times t: (x, R) per dynamic body."""
    import mujoco

    from validation.engines.mujoco_adapter import damping_ratio

    model, s0 = scene.model(), scene.initial_state()
    eps = scene.contact.restitution
    mu = scene.contact.friction if "friction" in scene.effects else 0.0
    tau = 10 * dt if contact_time is None else contact_time
    K = (math.pi / tau) ** 2
    B = 2.0 * damping_ratio(eps) * math.sqrt(K)
    collide = (f'condim="{3 if mu > 0 else 1}" friction="{num([mu, 0, 0])}" solref="{num([-K, -B])}" '
               f'solimp="0.99 0.99 0.001 0.5 2" margin="0" gap="0"')
    world, bodies, frames = [], [], []
    for i, b in enumerate(scene.bodies):
        if b.static:
            assert b.shape == "plane" and np.allclose(b.normal, [0, 0, 1])
            world.append(f'<geom type="plane" size="0 0 1" pos="{num(s0.x[i])}" {collide}/>')
            continue
        I, V = principal(np.asarray(b.J0))
        Q = s0.R[i] @ V
        shape = (f'type="sphere" size="{num(b.radius)}"' if b.shape == "sphere"
                 else f'type="box" size="{num(np.asarray(b.size) / 2)}"')
        bodies.append(f'<body name="{b.name}" pos="{num(s0.x[i])}" quat="{num(wxyz(Q))}"><freejoint/>'
                      f'<inertial pos="0 0 0" mass="{num(b.mass)}" diaginertia="{num(I)}"/>'
                      f'<geom {shape} quat="{num(wxyz(V.T))}" {collide}/></body>')
        frames.append((i, V, Q))
    g = scene.gravity
    xml = (f'<mujoco><compiler inertiafromgeom="false"/>'
           f'<option timestep="{num(dt)}" integrator="{integrator}" gravity="{num(g)}" cone="elliptic" '
           f'iterations="100" tolerance="1e-10" solver="Newton"/>'
           f'<worldbody>{"".join(world + bodies)}</worldbody></mujoco>')
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    v, w = s0.v(model), s0.omega(model)
    for j, (i, V, Q) in enumerate(frames):
        d.qpos[7 * j: 7 * j + 7] = np.concatenate([s0.x[i], wxyz(Q)])
        d.qvel[6 * j: 6 * j + 3] = v[i]
        d.qvel[6 * j + 3: 6 * j + 6] = Q.T @ w[i]  # free-joint angular velocity: body frame
    xs, Rs = [], []

    def record():
        xs.append([d.qpos[7 * j: 7 * j + 3].copy() for j in range(len(frames))])
        Rs.append([from_wxyz(d.qpos[7 * j + 3: 7 * j + 7]) @ V.T for j, (_, V, _) in enumerate(frames)])

    record()
    for h, k in zip(*steps_between(t, dt)):
        m.opt.timestep = h
        for _ in range(k):
            mujoco.mj_step(m, d)
        record()
    return np.array(xs), np.array(Rs), [i for i, _, _ in frames]


def pybullet_direct(scene, t, dt, maximal=False, restitution=None, extra=None):
    """The scene in a hand-written pybullet DIRECT run at the output times t: (x, R, z-velocity) per dynamic
    body. restitution: the per-body value (default √ε, the documented mapping)."""
    import pybullet as p

    model, s0 = scene.model(), scene.initial_state()
    eps = scene.contact.restitution
    mu = scene.contact.friction if "friction" in scene.effects else 0.0
    material = dict(restitution=math.sqrt(eps) if restitution is None else restitution,
                    lateralFriction=math.sqrt(mu), rollingFriction=0.0, spinningFriction=0.0)
    params = dict(restitutionVelocityThreshold=float(np.linalg.norm(scene.gravity)) * dt,
                  contactBreakingThreshold=0.02, contactERP=0.08, erp=0.2, frictionERP=0.2,
                  enableConeFriction=1, numSolverIterations=50, solverResidualThreshold=1e-7,
                  useSplitImpulse=1, splitImpulsePenetrationThreshold=-0.04)
    params.update(extra or {})
    c = p.connect(p.DIRECT)
    try:
        p.setGravity(*map(float, scene.gravity), physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=dt, numSubSteps=0, physicsClientId=c)
        p.setPhysicsEngineParameter(**params, physicsClientId=c)
        v, w = s0.v(model), s0.omega(model)
        handles = []
        order = [i for i, b in enumerate(scene.bodies) if not b.static] + \
                [i for i, b in enumerate(scene.bodies) if b.static]  # moving bodies first, as created by the adapter
        for i in order:
            b = scene.bodies[i]
            if b.static:
                if b.shape == "plane":
                    shape = p.createCollisionShape(p.GEOM_PLANE, planeNormal=list(b.normal), physicsClientId=c)
                    orient = [0, 0, 0, 1]
                else:
                    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=(np.asarray(b.size) / 2).tolist(),
                                                   physicsClientId=c)
                    orient = xyzw(s0.R[i])
                h = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape, basePosition=s0.x[i].tolist(),
                                      baseOrientation=orient, useMaximalCoordinates=maximal, physicsClientId=c)
                p.changeDynamics(h, -1, **material, physicsClientId=c)
                continue
            I, V = principal(np.asarray(b.J0))
            Q = s0.R[i] @ V
            if b.shape == "sphere":
                shape = p.createCollisionShape(p.GEOM_SPHERE, radius=float(b.radius), physicsClientId=c)
            else:
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=(np.asarray(b.size) / 2).tolist(),
                                               collisionFrameOrientation=xyzw(V.T), physicsClientId=c)
            h = p.createMultiBody(baseMass=float(b.mass), baseCollisionShapeIndex=shape,
                                  basePosition=s0.x[i].tolist(), baseOrientation=xyzw(Q),
                                  baseInertialFramePosition=[0, 0, 0], baseInertialFrameOrientation=[0, 0, 0, 1],
                                  useMaximalCoordinates=maximal, physicsClientId=c)
            p.changeDynamics(h, -1, mass=float(b.mass), localInertiaDiagonal=I.tolist(), linearDamping=0.0,
                             angularDamping=0.0, maxJointVelocity=1e10,
                             activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c)
            p.changeDynamics(h, -1, **material, physicsClientId=c)
            p.resetBasePositionAndOrientation(h, s0.x[i].tolist(), xyzw(Q), physicsClientId=c)
            p.resetBaseVelocity(h, v[i].tolist(), w[i].tolist(), physicsClientId=c)
            handles.append((i, h, V))
        xs, Rs, vz = [], [], []

        def record():
            states = [p.getBasePositionAndOrientation(h, physicsClientId=c) for _, h, _ in handles]
            xs.append([np.array(pos) for pos, _ in states])
            Rs.append([Rotation.from_quat(q).as_matrix() @ V.T for (pos, q), (_, _, V) in zip(states, handles)])
            vz.append([p.getBaseVelocity(h, physicsClientId=c)[0][2] for _, h, _ in handles])

        record()
        last = None
        for hstep, k in zip(*steps_between(t, dt)):
            if hstep != last:
                p.setPhysicsEngineParameter(fixedTimeStep=float(hstep), numSubSteps=0, physicsClientId=c)
                last = hstep
            for _ in range(k):
                p.stepSimulation(physicsClientId=c)
            record()
    finally:
        p.disconnect(physicsClientId=c)
    return np.array(xs), np.array(Rs), np.array(vz), [i for i, _, _ in handles]


def _deviation(traj, x, R, ids):
    dx = np.max(np.abs(traj.x[:, ids] - x))
    dR = np.max(np.abs(traj.R[:, ids] - R))
    return dx, dR


# --- 0. the restitution mapping's closed form ---------------------------------------------------------------

def _integrated_restitution(zeta, omega0=1.0):
    """ε of x'' + 2ζω0 x' + ω0² x = 0 from x = 0, x' = 1, released when ω0² x + 2ζω0 x' ≤ 0 (solve_ivp)."""
    from scipy.integrate import solve_ivp

    def rhs(_, y):
        return [y[1], -2.0 * zeta * omega0 * y[1] - omega0**2 * y[0]]

    def release(_, y):
        return omega0**2 * y[0] + 2.0 * zeta * omega0 * y[1]

    release.terminal, release.direction = True, -1
    # the force starts at 2ζω0 > 0 (or 0 for ζ = 0: then start just inside)
    sol = solve_ivp(rhs, (0.0, 10 * math.pi / omega0), [0.0, 1.0], events=release, rtol=1e-12, atol=1e-12,
                    method="DOP853", first_step=1e-6)
    return -sol.y_events[0][0][1]


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3, 0.5, 0.8, 0.95])
def test_unilateral_restitution_closed_form_matches_integration(zeta):
    eps = closed_form_restitution(zeta)
    assert abs(_integrated_restitution(zeta) - eps) < TOL_RESTITUTION_ODE
    # ABOVE the bilateral oscillator's value exp(-ζπ/√(1-ζ²)): leaving early, the damper works for less time
    # (so the bilateral ζ(ε) would overshoot ε, as the adapter says; its unilateral_restitution docstring's
    # "Below" has the inequality the wrong way round)
    assert eps > math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8, 0.95, 0.999])
def test_damping_ratio_inverts_the_closed_form(eps):
    pytest.importorskip("scipy")
    from validation.engines.mujoco_adapter import damping_ratio

    zeta = damping_ratio(eps)
    assert 0.0 < zeta < 1.0
    assert abs(closed_form_restitution(zeta) - eps) < TOL_INVERSE
    assert damping_ratio(1.0) == 0.0


# --- 1. MuJoCo, faithful translation -------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ball-drop", "tilted-box"])
def test_mujoco_adapter_is_the_documented_mjcf(name):
    _needs("mujoco")
    scene, duration = SCENES()[name]
    traj = engines.run(scene, "mujoco", duration=duration, integrator="rk4")
    x, R, ids = mujoco_direct(scene, traj.t, scene.dt)
    dx, dR = _deviation(traj, x, R, ids)
    print(f"\nmujoco {name}: |dx| {dx:.2e} m, |dR| {dR:.2e}, final z {x[-1, 0, 2]:.6f} m")
    assert dx <= TOL_FAITHFUL and dR <= TOL_FAITHFUL
    assert np.min(x[:, 0, 2]) < 0.3  # it did reach the ground (a contact happened)


# --- 2. pybullet, faithful translation -----------------------------------------------------------------------

@pytest.mark.parametrize("bodies", ["multibody", "maximal"])
@pytest.mark.parametrize("name", ["ball-drop", "tilted-box"])
def test_pybullet_adapter_is_the_documented_direct_run(name, bodies):
    _needs("pybullet")
    scene, duration = SCENES()[name]
    traj = engines.run(scene, "pybullet", duration=duration, bodies=bodies)
    x, R, _, ids = pybullet_direct(scene, traj.t, scene.dt, maximal=bodies == "maximal")
    dx, dR = _deviation(traj, x, R, ids)
    print(f"\npybullet {bodies} {name}: |dx| {dx:.2e} m, |dR| {dR:.2e}, final z {x[-1, 0, 2]:.6f} m")
    assert dx <= TOL_FAITHFUL and dR <= TOL_FAITHFUL
    assert np.min(x[:, 0, 2]) < 0.3


# --- 3. pybullet multiplies the two bodies' restitutions -------------------------------------------------------

EXACT = {"contactBreakingThreshold": 1e-4, "contactERP": 0.0, "erp": 0.0}


def sphere_on_box_scene(eps=0.7):
    return scene_from_dict({
        "name": "sphere-on-box", "duration": 1.2, "dt": 1e-3, "output_dt": 1e-3,
        "effects": ["gravity", "contact"], "gravity": [0.0, 0.0, -9.81], "contact": {"restitution": eps},
        "bodies": [
            {"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0.0, 0.0, 1.0]},
            {"name": "table", "shape": "box", "static": True, "size": [2.0, 2.0, 0.2], "position": [0.0, 0.0, -0.1]},
        ],
    })


def first_bounce_ratio(vz):
    """Rebound speed / impact speed at the first sign change of vz from − to +."""
    j = int(np.flatnonzero((vz[:-1] < 0) & (vz[1:] > 0))[0])
    return vz[j + 1] / -vz[j]


def test_pybullet_restitution_is_the_product_so_each_body_gets_sqrt_eps():
    _needs("pybullet")
    eps = 0.7
    scene = sphere_on_box_scene(eps)
    traj = engines.run(scene, "pybullet", settings=EXACT)
    vz_adapter = traj.p[:, 0, 2] / 1.0
    _, _, vz_direct, _ = pybullet_direct(scene, traj.t, scene.dt, restitution=eps, extra=EXACT)
    r_adapter, r_direct = first_bounce_ratio(vz_adapter), first_bounce_ratio(vz_direct[:, 0])
    print(f"\npybullet first bounce: adapter {r_adapter:.6f} (eps {eps}), eps on both {r_direct:.6f} "
          f"(eps^2 {eps**2:.6f})")
    assert abs(r_adapter - eps) < TOL_PYBULLET_BOUNCE
    assert abs(r_direct - eps**2) < TOL_PYBULLET_BOUNCE
    # the apex after the bounce: r + ε² h0 with the adapter
    j = int(np.flatnonzero((vz_adapter[:-1] < 0) & (vz_adapter[1:] > 0))[0])
    apex = np.max(traj.x[j:, 0, 2]) - 0.1
    print(f"apex above contact {apex:.5f} m, closed form {eps**2 * 0.9:.5f} m")
    assert abs(math.sqrt(apex / 0.9) - eps) < TOL_PYBULLET_BOUNCE


# --- 4. the restitution mapping in MuJoCo ----------------------------------------------------------------------

def mujoco_bounce_ratio(eps, dt, tau=2e-3):
    """Rebound / impact speed of the ball's first bounce, each the free-flight speed at touching height."""
    scene = ball_drop_scene(eps, dt=dt, duration=0.5)
    traj = engines.run(scene, "mujoco", integrator="rk4", settings={"contact_time": tau})
    z, vz, g, r = traj.x[:, 0, 2], traj.p[:, 0, 2] / 1.0, 9.81, 0.1
    inside = np.flatnonzero(z < r)
    before, after = inside[0] - 1, inside[-1] + 1
    assert after < len(z) and np.all(np.diff(inside) == 1)  # one contact, left before the end
    v_in = math.sqrt(vz[before] ** 2 + 2 * g * (z[before] - r))  # ballistic speed at z = r
    v_out = math.sqrt(vz[after] ** 2 + 2 * g * (z[after] - r))
    assert vz[before] < 0 < vz[after]
    return v_out / v_in


@pytest.mark.parametrize("eps", [0.5, 0.9, 1.0])
def test_mujoco_first_bounce_is_the_scene_restitution(eps):
    _needs("mujoco")
    fine = mujoco_bounce_ratio(eps, 1e-4)
    coarse = mujoco_bounce_ratio(eps, 1e-3)
    finest = mujoco_bounce_ratio(eps, 2.5e-5)
    print(f"\nmujoco eps {eps}: ratio {fine:.6f} at dt 1e-4, {coarse:.6f} at dt 1e-3, {finest:.6f} at dt 2.5e-5 "
          "(tau 2e-3)")
    assert abs(fine - eps) < TOL_MUJOCO_BOUNCE
    assert abs(fine - eps) < abs(coarse - eps)
    assert abs(finest - eps) < TOL_MUJOCO_BOUNCE_FINE


# --- 5. a convex body rests where its vertices say -------------------------------------------------------------

def frustum_scene():
    """A square frustum (base 0.2 m, top 0.1 m, height 0.1 m) on its base: its COM is at 0.0393 m, 11 mm below
    the mean of its vertices, so a mesh recentred on the wrong point would sit visibly off."""
    base = [[x, y, 0.0] for x in (-0.1, 0.1) for y in (-0.1, 0.1)]
    top = [[x, y, 0.1] for x in (-0.05, 0.05) for y in (-0.05, 0.05)]
    com_z = 0.1 * (0.04 + 2 * 0.02 + 3 * 0.01) / (4 * (0.04 + 0.02 + 0.01))  # h (A1 + 2√(A1A2) + 3A2)/(4(...))
    yaw = Rotation.from_euler("z", 0.3).as_quat()
    scene = scene_from_dict({
        "name": "frustum-rest", "duration": 0.5, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.3, "friction": 0.5},
        "bodies": [
            {"name": "frustum", "shape": "convex", "vertices": base + top, "mass": 1.5,
             "position": [0.1, -0.2, com_z], "orientation": [yaw[3], yaw[0], yaw[1], yaw[2]]},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
        ],
    })
    return scene, com_z


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_convex_body_rests_with_its_lowest_vertex_on_the_plane(engine):
    _needs(engine)
    scene, com_z = frustum_scene()
    verts = np.asarray(scene.bodies[0].vertices)
    assert abs(-verts[:, 2].min() - com_z) < 1e-12  # the scene moved the vertices to the COM
    traj = engines.run(scene, engine)
    R, x = traj.R[-1, 0], traj.x[-1, 0]
    lowest = float(np.min((verts @ R.T + x)[:, 2]))
    tilt = Rotation.from_matrix(R @ traj.R[0, 0].T).magnitude()
    print(f"\n{engine} frustum after 0.5 s: lowest vertex z {lowest:+.2e} m, COM z {x[2]:.6f} "
          f"(closed form {com_z:.6f}), tilt {tilt:.1e} rad")
    assert abs(lowest) < TOL_REST_HEIGHT
    assert abs(x[2] - com_z) < TOL_REST_HEIGHT
    assert tilt < TOL_REST_TILT


# --- 6. orientation of the fixed geometry, and of an asymmetric hull (from the mutation review) ----------------

# An irregular wedge (a triangular prism with a slanted face): its principal axes are not its body axes, so
# its hull must be turned into the principal frame (Vᵀ) exactly as the inertia is.
WEDGE = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.12], [0.3, 0.0, 0.05],
         [0.0, 0.2, 0.08]]


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_asymmetric_hull_rests_on_its_flat_face(engine):
    """The wedge placed on its bottom face (z = 0 in its own vertices) stays there: every bottom vertex at
    z ≈ 0, no tilt. A hull turned by V instead of Vᵀ (or not at all) would stand on a corner and fall."""
    _needs(engine)
    scene = scene_from_dict({
        "name": "wedge", "duration": 0.5, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.2, "friction": 0.8},
        "bodies": [{"name": "wedge", "shape": "convex", "vertices": WEDGE, "mass": 1.0, "position": [0, 0, 1]},
                   {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}]})
    verts = np.asarray(scene.bodies[0].vertices)  # about the COM now (loaded 1 m up: bodies may not overlap)
    lift = -verts[:, 2].min()  # put the bottom face on the plane
    scene = scene.replace(bodies=(scene.bodies[0].__class__(**{**scene.bodies[0].__dict__,
                                                               "position": np.array([0.0, 0.0, lift])}),
                                  scene.bodies[1]))
    _, V = principal(scene.bodies[0].J0)
    assert not np.allclose(np.abs(V), np.eye(3), atol=0.05)  # the case under test: principal ≠ body axes
    traj = engines.run(scene, engine)
    bottom = verts[:, 2] < verts[:, 2].min() + 1e-12
    z = (verts @ traj.R[-1, 0].T + traj.x[-1, 0])[bottom, 2]
    tilt = Rotation.from_matrix(traj.R[-1, 0] @ traj.R[0, 0].T).magnitude()
    assert np.all(np.abs(z) < TOL_REST_HEIGHT), z
    assert tilt < TOL_REST_TILT


# The incline: MuJoCo RK4 and pybullet measured 1.2e-3 and 3e-4 m/s² from g (sin θ − μ cos θ) = 2.356 m/s²
# (soft friction, first-order stepping); 1 % of a is far below what a wrongly oriented plane gives (a flat
# plane: no sliding at all; a mirrored one: sliding the other way).
TOL_INCLINE = 0.01


@pytest.mark.parametrize("engine, options", [("mujoco", {"integrator": "rk4"}), ("pybullet", {})])
def test_box_slides_down_a_tilted_plane_at_the_closed_form_acceleration(engine, options):
    from validation import compare

    _needs(engine)
    scene = builtin.resolve("incline-slide")
    traj = engines.run(scene, engine, **options)
    (key, a_closed), = compare.expected(scene, "incline").items()
    a = compare.measure_incline(scene, traj)[key]
    assert abs(a / a_closed - 1.0) < TOL_INCLINE
    _, downhill, _ = compare._incline(scene)
    moved = traj.x[-1, 0] - traj.x[0, 0]
    assert moved @ downhill > 0.99 * np.linalg.norm(moved)  # straight down the slope


# A box held by static friction (μ = 0.9 > tan 20°) on a tilted static box: it stays within the engines'
# creep (MuJoCo's soft friction: a few mm over 0.5 s at most); a ramp turned the wrong way or not at all would
# leave the box tilted over a face it does not lie on, and it would tip off or slide away.
TOL_RAMP_DRIFT = 5e-3


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_box_rests_on_a_tilted_static_box(engine):
    _needs(engine)
    tilt = Rotation.from_euler("y", 20, degrees=True)
    q = tilt.as_quat()
    wxyz_q = [q[3], q[0], q[1], q[2]]
    up = tilt.apply([0.0, 0.0, 1.0])
    ramp_size, box_size = np.array([2.0, 1.0, 0.2]), np.array([0.2, 0.2, 0.1])
    centre = up * (0.5 * ramp_size[2] + 0.5 * box_size[2])
    scene = scene_from_dict({
        "name": "ramp", "duration": 0.5, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.0, "friction": 0.9},
        "bodies": [{"name": "box", "shape": "box", "size": box_size.tolist(), "mass": 1.0,
                    "position": centre.tolist(), "orientation": wxyz_q},
                   {"name": "ramp", "shape": "box", "size": ramp_size.tolist(), "static": True,
                    "position": [0.0, 0.0, 0.0], "orientation": wxyz_q}]})
    traj = engines.run(scene, engine)
    drift = np.max(np.linalg.norm(traj.x[:, 0] - traj.x[0, 0], axis=-1))
    assert drift < TOL_RAMP_DRIFT, drift


def test_mujoco_penetration_is_the_deepest_over_all_steps():
    """ball-drop: the impact at 4.2 m/s sinks the ball about v τ/π ≈ 1.3 cm (τ = 10 ms); at rest it sinks
    only (1 − d) g/(d K) ≈ 1e-6 m. The recorded maximum must be the impact's, not the last step's."""
    _needs("mujoco")
    traj = engines.run(builtin.resolve("ball-drop"), "mujoco")
    v_impact, tau = math.sqrt(2 * 9.81 * 0.9), 10e-3
    assert 0.5 * v_impact * tau / math.pi < traj.meta["engine_contact"]["max_penetration"] < 2 * v_impact * tau / math.pi


def test_mujoco_solver_setting_reaches_the_model():
    _needs("mujoco")
    import mujoco

    from validation.engines import mujoco_adapter

    scene = builtin.resolve("ball-drop")
    for name, enum in (("cg", mujoco.mjtSolver.mjSOL_CG), ("pgs", mujoco.mjtSolver.mjSOL_PGS),
                       ("newton", mujoco.mjtSolver.mjSOL_NEWTON)):
        session = mujoco_adapter.Session(scene, scene.model(), scene.initial_state(), settings={"solver": name})
        assert session.m.opt.solver == enum


def test_mujoco_plane_is_infinite():
    """A ball dropped 50 m from the origin still lands on the plane (MuJoCo's plane size 0 0: infinite)."""
    _needs("mujoco")
    scene = builtin.resolve("ball-drop")
    ball = scene.bodies[0]
    far = scene.replace(duration=1.0, bodies=(ball.__class__(**{**ball.__dict__,
                                                               "position": ball.position + [50.0, 50.0, 0.0]}),
                                              scene.bodies[1]))
    traj = engines.run(far, "mujoco")
    assert traj.x[:, 0, 2].min() > 0.5 * ball.radius
