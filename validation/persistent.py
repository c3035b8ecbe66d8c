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
E(t) − E(0) is an error too. numpy and scipy only at import time; the simulator is imported by the builders.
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


SCENES = {"box-pivot": box_scene, "ball-over-edge": ball_scene}


# --- the box: a pendulum about its edge ---------------------------------------------------------------------


def _pivot_rhs(t, y):
    theta, omega = y
    return [omega, M * G * D * np.sin(theta - ALPHA) / I_EDGE]


_PIVOT = {}  # tilt0 -> the dense solution of the pivot


def _pivot(tilt0):
    if tilt0 not in _PIVOT:
        _PIVOT[tilt0] = solve_ivp(_pivot_rhs, (0.0, 0.6), [tilt0, 0.0], rtol=1e-13, atol=1e-14, method="DOP853",
                                  dense_output=True).sol
    return _PIVOT[tilt0]


def box_tilt(t, tilt0=BOX_TH0):
    """θ(t), rad: the tilt of the box about its edge (0: upright), from the 1-DOF solve (DOP853, rtol 1e-13)."""
    return _pivot(tilt0)(np.asarray(t, dtype=float))[0]


def box_ground_force(t, tilt0=BOX_TH0):
    """The ground's force on the box (x, z), N, while the edge holds: f = m a_cm − m g, the centre at
    d (sin φ, cos φ) from the edge, φ = θ − α, so a_cm = d θ̈ (cos φ, −sin φ) − d θ̇² (sin φ, cos φ)."""
    theta, omega = _pivot(tilt0)(float(t))
    alpha = _pivot_rhs(t, [theta, omega])[1]
    phi = theta - ALPHA
    acc = D * alpha * np.array([np.cos(phi), -np.sin(phi)]) - D * omega * omega * np.array([np.sin(phi), np.cos(phi)])
    return M * acc + M * np.array([0.0, G])


def tilt(traj, body=0):
    """The tilt of a trajectory's body about y, rad: atan2(R[0, 2], R[2, 2]) of its orientation."""
    R = np.asarray(traj.R)[:, body]
    return np.arctan2(R[:, 0, 2], R[:, 2, 2])


# --- the ball: the circle about the edge, then the parabola -----------------------------------------------


def ball_speed(theta):
    """v(θ), m/s, on the circle: energy, v² = v0² + 2 g r (cos θ0 − cos θ)."""
    return np.sqrt(V0 ** 2 + 2.0 * G * R_BALL * (np.cos(BALL_TH0) - np.cos(theta)))


def ball_leave():
    """(θ*, t*): where the normal force m g cos θ − m v²/r vanishes, and when (the quadrature of r dθ / v)."""
    th = np.arccos((V0 ** 2 / (G * R_BALL) + 2.0 * np.cos(BALL_TH0)) / 3.0)
    t = quad(lambda a: R_BALL / ball_speed(a), BALL_TH0, th, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return th, t


def _on_circle(theta):
    return EDGE + R_BALL * np.array([np.sin(theta), 0.0, np.cos(theta)])


def ball_centre(t):
    """The exact centre at times ``t`` (s), (len(t), 3): on the circle (θ̇ = v(θ)/r, DOP853 at rtol 1e-13) up
    to t*, then the parabola p* + v* s − ½ g s² ẑ, s = t − t*, from the point and velocity where it leaves."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    th_leave, t_leave = ball_leave()
    out = np.empty((len(t), 3))
    early = t <= t_leave
    if early.any():
        sol = solve_ivp(lambda s, y: [ball_speed(y[0]) / R_BALL], (0.0, t_leave), [BALL_TH0], rtol=1e-13,
                        atol=1e-15, method="DOP853", dense_output=True).sol
        for k in np.flatnonzero(early):
            out[k] = _on_circle(sol(t[k])[0])
    p = _on_circle(th_leave)
    v = ball_speed(th_leave) * np.array([np.cos(th_leave), 0.0, -np.sin(th_leave)])
    s = t[~early] - t_leave
    out[~early] = p + v * s[:, None] - 0.5 * G * (s * s)[:, None] * np.array([0.0, 0.0, 1.0])
    return out


# --- a run against the answer -----------------------------------------------------------------------------


def path_error(scene_name, traj):
    """The largest error over the output times: of the tilt (rad) for the box, of the centre (m) for the ball.
    -> (value, what)."""
    t = np.asarray(traj.t)
    if scene_name == "box-pivot":
        return float(np.max(np.abs(tilt(traj) - box_tilt(t)))), "tilt [rad]"
    x = np.asarray(traj.x)[:, 0]
    return float(np.max(np.linalg.norm(x - ball_centre(t), axis=1))), "centre [m]"


def energy_error(energies):
    """max |E(t) − E(0)| / |E(0)| over a run's output times."""
    E = np.asarray(energies, dtype=float)
    return float(np.max(np.abs(E - E[0])) / abs(E[0]))
