"""The two scenes where the level of persistent contact shows, and their answers found without the simulator.

``[contact] persistent = "velocity"`` (the default) holds resting contact by impulses held constant over the
step, first order where the contact point moves on a body (a pivot); ``"acceleration"`` solves the contact
forces from the state in every integrator stage (``reference.collision.acceleration``, docs/contact.md,
"Persistent contact at the acceleration level"). The scenes are those of tests/test_acceleration_contact.py:

* ``box_scene``: a tall box (0.2 × 0.3 × 0.6 m, 1 kg) released at rest tilted 30° about its bottom edge on
  rough ground (μ = 1, ε = 0), dt = 1e-3, 0.46 s (before friction lets go). The edge holds, so the box is a
  pendulum about it: ``box_tilt`` is the one-degree-of-freedom solve of

      I_e θ̈ = m g d sin(θ − α),   I_e = m (w² + H²)/3,   d = ½ √(w² + H²),   α = atan(w / H)

  (I_e: the box's moment about its edge, parallel axes; d: edge to centre; α: the angle of the centre off
  the box's axis, so the centre is upright at θ = α), by scipy's DOP853 at rtol 1e-13.

* ``ball_scene``: a frictionless ball (r = 0.1 m, 0.5 kg) sliding round the sharp top edge (0.5, ·, 1) of a
  static 1 m block from θ0 = 0.05 rad off the top at v0 = 0.3 m/s along the circle, 0.4 s. On the circle,
  energy gives v(θ)² = v0² + 2 g r (cos θ0 − cos θ); the normal force m g cos θ − m v²/r vanishes at

      cos θ* = (v0²/(g r) + 2 cos θ0) / 3,    t* = ∫_θ0^θ* r dθ / v(θ)   (quad),

  after which the centre follows the parabola from there at v(θ*) along the tangent: ``ball_centre``.

Energy is conserved in both (ε = 0, the edge does no work: it does not slide; the ball is frictionless), so
E(t) − E(0) is an error too.

* ``roll_of`` / ``roll_closed`` (the built-in ball-incline-flat, where the level does not show: the contact
  point of a ball rolling on a plane moves on no curve of a body, so both levels are exact): a ball rolls down
  an incline at a = g sin θ/(1 + k) (k = J/(m r²), 2/5 for a solid ball), lands plastically on the flat at its
  foot keeping its angular momentum about the ground's contact point, v' = v (cos θ + k)/(1 + k), and rolls on.

* ``slab_of`` / ``slab_closed`` (the built-in box-off-slab): a box slides flat along a slab at x0 + v0 t − ½ μ g t²
  until the centre of pressure of the slab's force, μ h/2 ahead of its centre, reaches the slab's end; then it
  tips over the end while sliding (a slide: the acceleration level hands it to the velocity level, so that part
  is first order at both), falls and comes to rest flat on the ground.

numpy and scipy only at import time; the simulator is imported by the builders.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad, solve_ivp

G = 9.81
DT = 1e-3

# the tall box: width W (x), depth 0.3 (y), height H, mass M, released at rest tilted by BOX_TH0 about its edge
W, DEPTH, H, M, BOX_TH0 = 0.2, 0.3, 0.6, 1.0, np.radians(30.0)
MU = 1.0
D, ALPHA, I_EDGE = 0.5 * np.hypot(W, H), np.arctan2(W, H), M * (W * W + H * H) / 3.0
BOX_DURATION, BOX_OUTPUT_DT = 0.46, 1e-2

# the ball: radius R_BALL round the block's edge EDGE, from BALL_TH0 off the top at V0 along the circle
R_BALL, BALL_MASS, BALL_TH0, V0 = 0.1, 0.5, 0.05, 0.3
EDGE = np.array([0.5, 0.0, 1.0])
BALL_DURATION, BALL_OUTPUT_DT = 0.4, 5e-3


def box_scene(persistent="velocity", duration=BOX_DURATION, tilt0=BOX_TH0, mu=MU):
    """The tall box on its edge as a ``reference.scene.Scene`` at the ``persistent`` level, released at rest
    tilted by ``tilt0`` (rad) on ground of friction ``mu``."""
    from reference.scene import scene_from_dict

    c, s = np.cos(tilt0), np.sin(tilt0)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # about y: the top tips toward +x
    x = np.array([W / 2, 0, 0]) - R @ np.array([W / 2, 0, -H / 2])  # the edge x = W/2 on the ground
    return scene_from_dict({
        "name": "box-pivot", "duration": duration, "dt": DT, "output_dt": BOX_OUTPUT_DT,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -G],
        "contact": {"restitution": 0.0, "friction": mu, "persistent": persistent},
        "bodies": [
            {"name": "box", "shape": "box", "size": [W, DEPTH, H], "mass": M,
             "position": [float(x[0]), 0.0, float(x[2])],
             "orientation": [float(np.cos(tilt0 / 2)), 0.0, float(np.sin(tilt0 / 2)), 0.0]},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
        ]})


def ball_scene(persistent="velocity", duration=BALL_DURATION):
    """The ball round the block's edge as a ``reference.scene.Scene`` at the ``persistent`` level."""
    from reference.scene import scene_from_dict

    c = EDGE + R_BALL * np.array([np.sin(BALL_TH0), 0.0, np.cos(BALL_TH0)])
    v = V0 * np.array([np.cos(BALL_TH0), 0.0, -np.sin(BALL_TH0)])
    return scene_from_dict({
        "name": "ball-over-edge", "duration": duration, "dt": DT, "output_dt": BALL_OUTPUT_DT,
        "effects": ["gravity", "contact"], "gravity": [0.0, 0.0, -G],
        "contact": {"restitution": 0.0, "persistent": persistent},
        "bodies": [
            {"name": "ball", "shape": "sphere", "radius": R_BALL, "mass": BALL_MASS,
             "position": [float(v_) for v_ in c], "velocity": [float(v_) for v_ in v]},
            {"name": "block", "shape": "box", "size": [1.0, 1.0, 1.0], "static": True, "position": [0.0, 0.0, 0.5]},
        ]})


ROCK_TH0, ROCK_DURATION = np.radians(10.0), 1.0  # the rocking box: released at 10° (< α), two landings in 1 s


def rocking_scene(persistent="velocity", duration=ROCK_DURATION):
    """The tall box released at rest tilted by ROCK_TH0 on its edge, its centre over its base: it rocks
    (``rocking_closed``); the built-in box-rocking at the ``persistent`` level."""
    return box_scene(persistent, duration=duration, tilt0=ROCK_TH0).replace(name="box-rocking")


SCENES = {"box-pivot": box_scene, "ball-over-edge": ball_scene, "box-rocking": rocking_scene}


# --- the box: a pendulum about its edge ---------------------------------------------------------------------


def _pivot_rhs(t, y, w=W, h=H, g=G):
    theta, omega = y
    d, alpha = 0.5 * np.hypot(w, h), np.arctan2(w, h)
    return [omega, 3.0 * g * d * np.sin(theta - alpha) / (w * w + h * h)]  # m g d sin(θ − α) / I_e, I_e = m (w² + h²)/3


_PIVOT = {}  # (tilt0, w, h, g) -> the dense solution of the pivot


def _pivot(tilt0, w=W, h=H, g=G):
    key = (float(tilt0), float(w), float(h), float(g))
    if key not in _PIVOT:
        _PIVOT[key] = solve_ivp(_pivot_rhs, (0.0, 0.6), [tilt0, 0.0], args=(w, h, g), rtol=1e-13, atol=1e-14,
                                method="DOP853", dense_output=True).sol
    return _PIVOT[key]


def box_tilt(t, tilt0=BOX_TH0, w=W, h=H, g=G):
    """θ(t), rad: the tilt of the box about its edge (0: upright), from the 1-DOF solve (DOP853, rtol 1e-13), for
    a box of width ``w`` and height ``h`` (m) released at rest at ``tilt0`` under gravity ``g``; t ≤ 0.6 s."""
    return _pivot(tilt0, w, h, g)(np.asarray(t, dtype=float))[0]


def box_ground_force(t, tilt0=BOX_TH0, w=W, h=H, g=G, m=M):
    """The ground's force on the box (x, z), N, while the edge holds: f = m a_cm − m g, the centre at
    d (sin φ, cos φ) from the edge, φ = θ − α, so a_cm = d θ̈ (cos φ, −sin φ) − d θ̇² (sin φ, cos φ)."""
    theta, omega = _pivot(tilt0, w, h, g)(float(t))
    alpha = _pivot_rhs(t, [theta, omega], w, h, g)[1]
    d, phi = 0.5 * np.hypot(w, h), theta - np.arctan2(w, h)
    acc = d * alpha * np.array([np.cos(phi), -np.sin(phi)]) - d * omega * omega * np.array([np.sin(phi), np.cos(phi)])
    return m * acc + m * np.array([0.0, g])


def slip_time(tilt0=BOX_TH0, w=W, h=H, g=G, mu=MU):
    """When the edge lets go: the first t where |f_t| = μ f_n on the pivot's ground force (Brent, to 1e-14 s),
    searched on a 1 ms grid up to 0.6 s; None if friction holds that long."""
    from scipy.optimize import brentq

    def margin(t):
        fx, fz = box_ground_force(t, tilt0, w, h, g)
        return mu * fz - abs(fx)

    grid = np.arange(0.0, 0.6, 1e-3)
    vals = np.array([margin(t) for t in grid])
    k = np.flatnonzero(vals < 0.0)
    if k.size == 0:
        return None
    if k[0] == 0:
        return 0.0  # friction cannot hold the edge at the release
    return float(brentq(margin, grid[k[0] - 1], grid[k[0]], xtol=1e-14, rtol=4 * np.finfo(float).eps))


def tilt(traj, body=0):
    """The tilt of a trajectory's body about y, rad: atan2(R[0, 2], R[2, 2]) of its orientation."""
    R = np.asarray(traj.R)[:, body]
    return np.arctan2(R[:, 0, 2], R[:, 2, 2])


def pivot_of(scene):
    """(tilt0, w, h, g, m, μ) of a scene whose first body is a box released at rest tilted about y on its bottom
    edge, on the horizontal plane z = 0 (``box_scene``, the built-ins box-pivot and box-rocking); ValueError else."""
    from reference.algebra import quat_wxyz_to_matrix

    box = scene.bodies[0]
    if box.shape != "box" or np.any(box.velocity) or np.any(box.angular_velocity):
        raise ValueError(f"{scene.name}: the first body is not a box released at rest")
    R = quat_wxyz_to_matrix(box.orientation)
    tilt0 = float(np.arctan2(R[0, 2], R[2, 2]))
    w, h = float(box.size[0]), float(box.size[2])
    edge = np.asarray(box.position) + R @ np.array([np.sign(tilt0) * w / 2, 0.0, -h / 2])
    g = -float(scene.gravity[2])
    if not (np.allclose(R[1], [0, 1, 0], atol=1e-12) and abs(edge[2]) < 1e-12 and np.allclose(scene.gravity[:2], 0)):
        raise ValueError(f"{scene.name}: the box is not tilted about y with its bottom edge on z = 0")
    if tilt0 <= 0.0:  # the pendulum's θ̈ = m g d sin(θ − α)/J_e is the +x edge's (a mirrored box: mirror it back)
        raise ValueError(f"{scene.name}: the box must be tilted toward +x (tilt {tilt0:g} rad)")
    return tilt0, w, h, g, float(box.mass), float(scene.contact.friction)


# --- the rocking box: pivots joined by plastic impacts (Housner 1963) --------------------------------------


def rocking_ratio(w=W, h=H):
    """r = ω⁺/ω⁻ = 1 − (3/2) sin²α, sin α = w / √(w² + h²): a box rocking about one bottom edge lands on the other
    with ε = 0 and pivots on about it, the first edge lifting off. The impulse acts at the new edge only, so the
    angular momentum about it is kept: I_e ω⁺ = I_e ω⁻ − m d² ω⁻ (1 − cos 2α), I_e = (4/3) m d², d the half
    diagonal (Housner, "The behavior of inverted pendulum structures during earthquakes", 1963)."""
    return 1.0 - 1.5 * w * w / (w * w + h * h)


def _fall_time(amplitude, w, h, g):
    """T(θa): the time to pivot from rest at tilt θa (0 < θa < α) down to θ = 0, where the other edge lands
    (DOP853 at rtol 1e-13 on the pendulum about the edge, stopped at θ = 0)."""
    def upright(t, y, *args):
        return y[0]
    upright.terminal, upright.direction = True, -1
    sol = solve_ivp(_pivot_rhs, (0.0, 10.0), [amplitude, 0.0], args=(w, h, g), rtol=1e-13, atol=1e-14,
                    method="DOP853", events=upright)
    return float(sol.t_events[0][0])


def rocking_closed(tilt0=BOX_TH0, w=W, h=H, g=G, m=M, impacts=2):
    """The box released at rest at tilt ``tilt0`` (< α) rocking on rough ground with ε = 0: the impact times
    t_1 = T(θ0), t_{k+1} = t_k + 2 T(θ_k), and the mechanical energy after impact k (zero of potential at
    z = 0), E_k = m g h/2 + r^(2k) (E_0 − m g h/2): each impact keeps r² of the energy above the rest, and
    the amplitude θ_k after it has m g d (cos(α − θ_k) − cos α) = r^(2k) (E_0 − m g h/2).
    -> {"times": [t_1..], "energies": [E_1..], "ratio": r}."""
    d, alpha = 0.5 * np.hypot(w, h), np.arctan2(w, h)
    r = rocking_ratio(w, h)
    above = m * g * d * (np.cos(alpha - tilt0) - np.cos(alpha))  # E_0 − m g h/2: the energy above the rest
    times, energies, t, amplitude = [], [], 0.0, tilt0
    for k in range(1, impacts + 1):
        t += _fall_time(amplitude, w, h, g) * (1.0 if k == 1 else 2.0)
        times.append(t)
        left = r ** (2 * k) * above
        energies.append(float(m * g * h / 2 + left))
        amplitude = alpha - np.arccos(np.cos(alpha) + left / (m * g * d))
    return {"times": times, "energies": energies, "ratio": r}


def rocking_of(scene):
    """(tilt0, w, h, g, m) of a rocking box (``pivot_of``) for which ``rocking_closed`` holds: ε = 0 (plastic
    landings) and 0 < tilt0 < α (its centre over its base, so it falls back); ValueError else."""
    tilt0, w, h, g, m, _ = pivot_of(scene)
    if scene.contact.restitution != 0.0 or tilt0 >= np.arctan2(w, h):
        raise ValueError(f"{scene.name}: not a plastic rocking box (ε = 0 and a tilt below atan(w/h) are needed)")
    return tilt0, w, h, g, m


def energy_after_landing(traj, k, tilt0=ROCK_TH0, w=W, h=H, g=G, m=M):
    """The mechanical energy (J) of a rocking run after its landing k, at the output sample nearest the middle of
    the rock that follows (between the closed-form landings k and k + 1, where the energy is constant); NaN if
    the run ends before that middle."""
    times = rocking_closed(tilt0, w, h, g, m, impacts=k + 1)["times"]
    middle, t = 0.5 * (times[k - 1] + times[k]), np.asarray(traj.t)
    if t[-1] < middle:
        return float("nan")
    return float(traj.mechanical_energy(np.array([0.0, 0.0, -g]))[int(np.argmin(np.abs(t - middle)))])


# --- the ball: the circle about the edge, then the parabola -----------------------------------------------


def ball_speed(theta, th0=BALL_TH0, v0=V0, r=R_BALL, g=G):
    """v(θ), m/s, on the circle: energy, v² = v0² + 2 g r (cos θ0 − cos θ)."""
    return np.sqrt(v0 ** 2 + 2.0 * g * r * (np.cos(th0) - np.cos(theta)))


def ball_leave(th0=BALL_TH0, v0=V0, r=R_BALL, g=G):
    """(θ*, t*): where the normal force m g cos θ − m v²/r vanishes, and when (the quadrature of r dθ / v)."""
    th = np.arccos((v0 ** 2 / (g * r) + 2.0 * np.cos(th0)) / 3.0)
    t = quad(lambda a: r / ball_speed(a, th0, v0, r, g), th0, th, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return th, t


def _on_circle(theta, edge, r):
    return edge + r * np.array([np.sin(theta), 0.0, np.cos(theta)])


def ball_centre(t, th0=BALL_TH0, v0=V0, r=R_BALL, g=G, edge=EDGE):
    """The exact centre at times ``t`` (s), (len(t), 3): on the circle (θ̇ = v(θ)/r, DOP853 at rtol 1e-13) up
    to t*, then the parabola p* + v* s − ½ g s² ẑ, s = t − t*, from the point and velocity where it leaves."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    edge = np.asarray(edge, dtype=float)
    th_leave, t_leave = ball_leave(th0, v0, r, g)
    out = np.empty((len(t), 3))
    early = t <= t_leave
    if early.any():
        sol = solve_ivp(lambda s, y: [ball_speed(y[0], th0, v0, r, g) / r], (0.0, t_leave), [th0], rtol=1e-13,
                        atol=1e-15, method="DOP853", dense_output=True).sol
        for k in np.flatnonzero(early):
            out[k] = _on_circle(sol(t[k])[0], edge, r)
    p = _on_circle(th_leave, edge, r)
    v = ball_speed(th_leave, th0, v0, r, g) * np.array([np.cos(th_leave), 0.0, -np.sin(th_leave)])
    s = t[~early] - t_leave
    out[~early] = p + v * s[:, None] - 0.5 * g * (s * s)[:, None] * np.array([0.0, 0.0, 1.0])
    return out


def over_edge_of(scene):
    """(θ0, v0, r, g, edge) of a scene whose first body is a ball on the top +x edge of the static box that is
    its second body, moving along the circle about that edge in the x–z plane (``ball_scene``, the built-in
    ball-over-edge); ValueError else."""
    ball, block = scene.bodies[0], scene.bodies[1]
    if ball.shape != "sphere" or block.shape != "box" or not block.static or \
            not np.allclose(np.abs(block.orientation), [1.0, 0.0, 0.0, 0.0]):
        raise ValueError(f"{scene.name}: not a ball (first body) on the edge of a static, axis-aligned box "
                         "(second body)")
    edge = np.asarray(block.position, dtype=float) + 0.5 * np.array([block.size[0], 0.0, block.size[2]])
    edge[1] = float(ball.position[1])
    rel, v = np.asarray(ball.position) - edge, np.asarray(ball.velocity, dtype=float)
    r = float(ball.radius)
    if not (abs(np.linalg.norm(rel) - r) < 1e-12 * max(r, 1.0) and abs(rel @ v) < 1e-12 and abs(v[1]) < 1e-15
            and np.allclose(scene.gravity[:2], 0) and not np.any(ball.angular_velocity)):
        raise ValueError(f"{scene.name}: the ball is not on the block's edge moving along the circle about it")
    th0 = float(np.arctan2(rel[0], rel[2]))
    return th0, float(np.linalg.norm(v)), r, -float(scene.gravity[2]), edge


# --- the ball from an incline onto the flat: rolling, a plastic landing that sticks, rolling -------------------


def roll_of(scene):
    """(c0, θ, r, k, g, z_ground) of a scene whose first body is a ball at rest touching the static plane that is
    its second body (normal (sin θ, 0, cos θ), 0 < θ < 90°: the slope falls toward +x), above the static horizontal
    plane that is its third (z = z_ground), with friction, a plastic contact (ε = 0) and no damping: the built-in
    ball-incline-flat. k = J/(m r²) of the ball (2/5 for a solid one); ValueError else."""
    if len(scene.bodies) != 3:
        raise ValueError(f"{scene.name}: not a ball, an incline and the ground (three bodies)")
    ball, incline, ground = scene.bodies
    if ball.shape != "sphere" or incline.shape != "plane" or ground.shape != "plane":
        raise ValueError(f"{scene.name}: not a ball (first body) on an incline plane (second) above a ground "
                         "plane (third)")
    n, up = np.asarray(incline.normal, dtype=float), np.asarray(ground.normal, dtype=float)
    c0, r, m = np.asarray(ball.position, dtype=float), float(ball.radius), float(ball.mass)
    k = float(ball.J0[0, 0]) / (m * r * r)
    if not (np.allclose(up, [0.0, 0.0, 1.0]) and abs(n[1]) < 1e-15 and n[0] > 0.0 and n[2] > 0.0
            and np.allclose(ball.J0, k * m * r * r * np.eye(3), rtol=1e-12, atol=0.0)):
        raise ValueError(f"{scene.name}: the incline's normal is not (sin θ, 0, cos θ) with 0 < θ < 90°, the "
                         "ground's not +z, or the ball's inertia not isotropic")
    if scene.contact.restitution != 0.0 or "friction" not in scene.effects or "damping" in scene.effects:
        raise ValueError(f"{scene.name}: the answer is for a plastic landing (restitution 0) with friction and no "
                         "damping")
    if np.any(ball.velocity) or np.any(ball.angular_velocity) or \
            abs(n @ (c0 - incline.position) - r) > 1e-12 * max(r, 1.0) or \
            c0[2] - r <= float(ground.position[2]) or not np.allclose(scene.gravity[:2], 0.0):
        raise ValueError(f"{scene.name}: the ball is not at rest on the incline above the ground, or gravity "
                         "is not vertical")
    return c0, float(np.arctan2(n[0], n[2])), r, k, -float(scene.gravity[2]), float(ground.position[2])


def roll_closed(c0, theta, r, k, g, z_ground):
    """The ball's motion (``roll_of``'s arguments) as a dict. Rolling without slipping down the slope
    ŝ = (cos θ, 0, −sin θ), m a = m g sin θ − f and k m r² a/r = f r give a = g sin θ/(1 + k) ("a": 5/7 g sin θ
    for a solid ball); its centre reaches z_ground + r after d = (z0 − z_ground − r)/sin θ along ŝ, at
    "t_land" = √(2d/a) with "v_land" = a t. The landing is plastic (ε = 0) and sticks, and the incline's contact
    separates at once (the centre's velocity turns horizontal, away from the slope), so the ground's impulse
    acts alone, at its contact point: the angular momentum about that point, m r (v cos θ + k v) before and
    m r (1 + k) v' after, is kept: "v_after" = v (cos θ + k)/(1 + k) (v (5 cos θ + 2)/7 for a solid ball), then
    rolling at constant speed along +x. "energy_lost_per_kg" = ½ (1 + k)(v² − v'²), J/kg; "c_land" the
    centre at the landing; "friction_ratio" the tangential impulse over the normal one the landing needs,
    k (1 − cos θ)/((1 + k) sin θ), and "rolling_friction" the force ratio on the slope, k tan θ/(1 + k): both
    must be within μ for the answer to hold."""
    slope = np.array([np.cos(theta), 0.0, -np.sin(theta)])
    a = g * np.sin(theta) / (1.0 + k)
    d = (c0[2] - z_ground - r) / np.sin(theta)
    t_land = np.sqrt(2.0 * d / a)
    v_land = a * t_land
    v_after = v_land * (np.cos(theta) + k) / (1.0 + k)
    return {"a": a, "t_land": t_land, "v_land": v_land, "v_after": v_after, "slope": slope,
            "c_land": c0 + d * slope, "energy_lost_per_kg": 0.5 * (1.0 + k) * (v_land ** 2 - v_after ** 2),
            "friction_ratio": k * (1.0 - np.cos(theta)) / ((1.0 + k) * np.sin(theta)),
            "rolling_friction": k * np.tan(theta) / (1.0 + k)}


def roll_centre(t, c0, theta, r, k, g, z_ground):
    """The exact centre at times ``t`` (s), (len(t), 3): c0 + ½ a t² ŝ on the slope up to the landing, then
    c_land + v'(t − t*) x̂ on the flat (``roll_closed``)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    m = roll_closed(c0, theta, r, k, g, z_ground)
    on_slope = (t <= m["t_land"])[:, None]
    slope = c0 + (0.5 * m["a"] * t * t)[:, None] * m["slope"]
    flat = m["c_land"] + (m["v_after"] * (t - m["t_land"]))[:, None] * np.array([1.0, 0.0, 0.0])
    return np.where(on_slope, slope, flat)


def roll_velocity(t, c0, theta, r, k, g, z_ground):
    """The exact velocity and spin at times ``t``, ((len(t), 3), (len(t), 3)): a t ŝ on the slope, v' x̂ on the
    flat, and ω = (|v|/r) ŷ, rolling, throughout."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    m = roll_closed(c0, theta, r, k, g, z_ground)
    on_slope = t <= m["t_land"]
    speed = np.where(on_slope, m["a"] * t, m["v_after"])
    v = np.where(on_slope[:, None], speed[:, None] * m["slope"], speed[:, None] * np.array([1.0, 0.0, 0.0]))
    return v, (speed / r)[:, None] * np.array([0.0, 1.0, 0.0])


# --- a box sliding along a slab and over its end -------------------------------------------------------------


def slab_of(scene):
    """(x0, v0, μ, g, w, h, x_end, top) of a scene whose first body is a box (width w along x, height h) sitting
    flat on the top face (z = top) of the static box that is its second body (the slab), sliding along +x toward
    the slab's end x_end without spin, above the static horizontal plane that is its third (the ground), with
    friction, ε = 0 and no damping: the built-in box-off-slab; ValueError else."""
    if len(scene.bodies) != 3:
        raise ValueError(f"{scene.name}: not a box, a slab and the ground (three bodies)")
    box, slab, ground = scene.bodies
    if box.shape != "box" or slab.shape != "box" or not slab.static or ground.shape != "plane":
        raise ValueError(f"{scene.name}: not a box (first body) on a static box (second) above a ground plane "
                         "(third)")
    c0, v0 = np.asarray(box.position, dtype=float), np.asarray(box.velocity, dtype=float)
    size, top = np.asarray(box.size, dtype=float), float(slab.position[2] + 0.5 * slab.size[2])
    x_end = float(slab.position[0] + 0.5 * slab.size[0])
    from reference.bodies import box_inertia

    gravity = np.asarray(scene.acting_gravity, dtype=float)
    if not (np.allclose(ground.normal, [0.0, 0.0, 1.0]) and np.allclose(gravity[:2], 0.0) and gravity[2] < 0.0
            and np.allclose(box.orientation, [1.0, 0.0, 0.0, 0.0])
            and np.allclose(slab.orientation, [1.0, 0.0, 0.0, 0.0])):
        raise ValueError(f"{scene.name}: the box and the slab are not axis-aligned, the ground's normal is not +z "
                         "or gravity does not act straight down")
    if not np.allclose(box.J0, box_inertia(box.mass, size), rtol=1e-12, atol=0.0):
        raise ValueError(f"{scene.name}: the box's inertia is not a uniform box's")
    if scene.contact.restitution != 0.0 or "friction" not in scene.effects or not scene.contact.friction > 0.0 \
            or "damping" in scene.effects:
        raise ValueError(f"{scene.name}: the answer is for a plastic contact (restitution 0) with friction (μ > 0) "
                         "and no damping")
    if abs(c0[2] - 0.5 * size[2] - top) > 1e-12 or np.any(box.angular_velocity) or v0[0] <= 0.0 or \
            np.any(v0[1:]) or abs(c0[1] - slab.position[1]) + 0.5 * size[1] > 0.5 * slab.size[1] or \
            c0[0] + 0.5 * size[0] > x_end or c0[0] - 0.5 * size[0] < x_end - float(slab.size[0]) or \
            float(ground.position[2]) != 0.0:
        raise ValueError(f"{scene.name}: the box is not sitting on the slab, clear of its ends, sliding along +x "
                         "without spin, or the ground is not z = 0")
    return (float(c0[0]), float(v0[0]), float(scene.contact.friction), -float(gravity[2]), float(size[0]),
            float(size[2]), x_end, top)


def slab_closed(x0, v0, mu, g, w, h, x_end, top):
    """The box's flat slide on the slab (``slab_of``'s arguments) as a dict. Sliding, the slab's normal force is
    m g and its friction μ m g against the motion, at the bottom face, h/2 below the centre: x = x0 + v0 t −
    ½ μ g t², v = v0 − μ g t. The friction's moment about the centre, μ m g h/2, is balanced by the normal
    force's: the centre of pressure lies μ h/2 ahead of the centre, and the box slides flat while that point is
    on the slab: until the centre reaches "x_tip" = x_end − μ h/2, at "t_tip" with "v_tip"
    (√(v0² − 2 μ g (x_tip − x0))), where it starts to tip over the end. ValueError if it stops before that."""
    x_tip = x_end - 0.5 * mu * h
    v2 = v0 * v0 - 2.0 * mu * g * (x_tip - x0)
    if v2 <= 0.0:
        raise ValueError(f"the box stops after {v0 * v0 / (2.0 * mu * g):g} m, before it reaches the slab's end "
                         f"({x_tip - x0:g} m)")
    v_tip = float(np.sqrt(v2))
    return {"x_tip": x_tip, "v_tip": v_tip, "t_tip": (v0 - v_tip) / (mu * g)}


def slab_centre_x(t, *where):
    """The exact x of the box's centre at times ``t`` (s) up to ``slab_closed``'s t_tip (NaN after it); ``where``
    is ``slab_of``'s tuple."""
    x0, v0, mu, g = where[:4]
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.where(t <= slab_closed(*where)["t_tip"], x0 + v0 * t - 0.5 * mu * g * t * t, np.nan)


def _box_axes(tilt):
    """The box's x and z axes in the (x, z) plane, turned by ``tilt`` about y (its front, +x, going down); for an
    array of tilts (T,), each axis (2, T)."""
    return np.array([np.cos(tilt), -np.sin(tilt)]), np.array([np.sin(tilt), np.cos(tilt)])


def _on_the_edge(y, edge, mu, g, w, h):
    """The box sliding over the slab's end, its bottom face on the end's edge ``edge`` (x, z), at the state
    y = (x, z, tilt, v_x, v_z, ω_y): (N/m, the accelerations (a_x, a_z, ω̇), the slip of the face's material
    point over the edge along the face, where the edge is along the face from the centre). Newton–Euler per unit
    mass (k² = (w² + h²)/12 the radius of gyration) with the edge's force N (ẑ_b − μ sign(s) x̂_b), N from the
    gap g = −r·ẑ_b − h/2 (r: centre → edge) held at g̈ = a·ẑ_b + 2ω v·x̂_b − ω̇ r·x̂_b + ω² r·ẑ_b = 0, linear in N."""
    x, z, tilt, vx, vz, om = y
    xb, zb = _box_axes(tilt)
    r, v = edge - np.array([x, z]), np.array([vx, vz])
    s = (v + om * np.array([r[1], -r[0]])) @ xb  # v + ω × r along the face
    d = zb - mu * np.sign(s) * xb  # the edge's force per unit N
    k2 = (w * w + h * h) / 12.0
    turn = (r[1] * d[0] - r[0] * d[1]) / k2  # ω̇ per unit N/m: (r × d)_y / k²
    free = -g * zb[1] + 2.0 * om * (v @ xb) + om * om * (r @ zb)  # g̈ without the edge's force
    n = -free / (d @ zb - turn * (r @ xb))
    return n, np.array([n * d[0], n * d[1] - g, n * turn]), s, r @ xb


FLIGHT_GRID = 1e-5  # s: the flight is checked against the slab at these times (a corner moves < 30 µm in one)


def slab_tip(x0, v0, mu, g, w, h, x_end, top, rtol=1e-13):
    """The box from where it starts to tip over the slab's end (``slab_closed``) to its first touch of the ground,
    solved without the simulator, as a dict. On the edge: ``_on_the_edge``'s motion, by scipy's DOP853 at
    ``rtol`` (atol 1e-15), until the box's rear bottom corner reaches the edge ("t_corner", a feature change;
    the normal force stays positive throughout, its least per unit mass "n_min" in m/s², so the box never lifts
    off the edge before that) or the normal force or the slip vanish (ValueError: not this scene's case). Then
    the rear corner moves on past the edge and away from the slab, and the box flies: its centre on a parabola,
    its tilt turning at a constant rate, until its lowest corner reaches z = 0 at "t_ground" (Brent's method on
    the closed form) with "tilt_ground" (rad) and the centre "centre_ground" (x, z); "on_edge" is the dense
    solution on the edge, y(t) for t_tip ≤ t ≤ t_corner. ValueError if the flying box would pass through the slab
    before that."""
    from scipy.optimize import brentq

    start = slab_closed(x0, v0, mu, g, w, h, x_end, top)
    edge = np.array([x_end, top])

    def rhs(t, y):
        return np.concatenate([y[3:], _on_the_edge(y, edge, mu, g, w, h)[1]])

    events = [lambda t, y: _on_the_edge(y, edge, mu, g, w, h)[0],  # the edge's normal force
              lambda t, y: _on_the_edge(y, edge, mu, g, w, h)[2],  # the slip
              lambda t, y: _on_the_edge(y, edge, mu, g, w, h)[3] + 0.5 * w]  # the rear corner at the edge
    for e in events:
        e.terminal = True
    y0 = np.array([start["x_tip"], top + 0.5 * h, 0.0, start["v_tip"], 0.0, 0.0])
    sol = solve_ivp(rhs, (start["t_tip"], start["t_tip"] + 10.0), y0, method="DOP853", rtol=rtol, atol=1e-15,
                    events=events, dense_output=True)
    if not len(sol.t_events[2]) or len(sol.t_events[0]) or len(sol.t_events[1]):
        raise ValueError("the box lifts off the edge, stops slipping on it or never leaves it: not the case solved")
    t_c, y_c = float(sol.t_events[2][0]), sol.y_events[2][0]
    n_min = min(_on_the_edge(y, edge, mu, g, w, h)[0] for y in sol.sol(np.linspace(start["t_tip"], t_c, 2001)).T)
    # the flight: corners c ± (w/2) x̂_b ± (h/2) ẑ_b, at the times t (T,): (T, 4, 2), and c (T, 2)
    signs = np.array([(sx, sz) for sx in (-0.5, 0.5) for sz in (-0.5, 0.5)])

    def flight(t):
        tau = np.atleast_1d(np.asarray(t, dtype=float)) - t_c
        c = y_c[:2] + np.outer(tau, y_c[3:5]) - np.outer(0.5 * g * tau * tau, [0.0, 1.0])
        tilt = y_c[2] + y_c[5] * tau
        xb, zb = (axis.T for axis in _box_axes(tilt))  # (T, 2) each
        p = c[:, None] + (signs[:, 0] * w)[None, :, None] * xb[:, None] + (signs[:, 1] * h)[None, :, None] * zb[:, None]
        return p, c, xb, zb

    fall = np.sqrt(2.0 * (top + h) / g) + 1.0  # s: longer than any fall from the slab (the lowest corner ≤ top + h)
    ts = np.linspace(t_c, t_c + fall, int(fall / FLIGHT_GRID) + 1)
    p, c, xb, zb = flight(ts)
    hit = int(np.flatnonzero(p[:, :, 1].min(axis=1) < 0.0)[0])
    r = edge - c[:hit + 1]
    over = np.any((p[:hit + 1, :, 0] < x_end) & (p[:hit + 1, :, 1] < top), axis=1)  # a corner in the slab
    under = (np.abs(np.sum(r * xb[:hit + 1], axis=1)) <= 0.5 * w) & (-np.sum(r * zb[:hit + 1], axis=1) < 0.5 * h)
    if np.any(over[1:] | under[1:]):
        raise ValueError(f"the flying box meets the slab again at {ts[1:][np.argmax(over[1:] | under[1:])]:g} s: "
                         "not the case solved")
    t_ground = brentq(lambda t: flight(t)[0][0, :, 1].min(), ts[hit - 1], ts[hit], xtol=1e-15,
                      rtol=4 * np.finfo(float).eps)
    return {"t_tip": start["t_tip"], "t_corner": t_c, "state_corner": y_c, "n_min": float(n_min), "on_edge": sol.sol,
            "t_ground": float(t_ground), "tilt_ground": float(y_c[2] + y_c[5] * (t_ground - t_c)),
            "centre_ground": flight(t_ground)[1][0]}


# --- a run against the answer -----------------------------------------------------------------------------


def path_errors(scene_name, traj):
    """The error at each output time: |θ − θ_exact| (rad) for the box on its edge, |x − x_exact| (m) for the
    ball. -> (values, what)."""
    t = np.asarray(traj.t)
    if scene_name == "box-pivot":
        return np.abs(tilt(traj) - box_tilt(t)), "tilt [rad]"
    return np.linalg.norm(np.asarray(traj.x)[:, 0] - ball_centre(t), axis=1), "centre [m]"


def path_error(scene_name, traj):
    """The largest of ``path_errors`` over the output times; for the rocking box the error of its energy after
    the first landing (J, ``rocking_closed``). -> (value, what)."""
    if scene_name == "box-rocking":  # the energy after the first landing (NaN: the run ends before its rock)
        error = abs(energy_after_landing(traj, 1) - rocking_closed(ROCK_TH0, impacts=1)["energies"][0])
        return float(error), "energy after landing 1 [J]"
    errors, what = path_errors(scene_name, traj)
    return float(np.max(errors)), what


def energy_errors(energies):
    """|E(t) − E(0)| / |E(0)| at each of a run's output times."""
    E = np.asarray(energies, dtype=float)
    return np.abs(E - E[0]) / abs(E[0])


def energy_error(energies):
    """max |E(t) − E(0)| / |E(0)| over a run's output times."""
    return float(np.max(energy_errors(energies)))
