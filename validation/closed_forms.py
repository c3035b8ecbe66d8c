"""Closed forms of the built-in contact scenes: what a ball, a box on an incline or a rolling sphere must do.

Written out from the mechanics (each docstring says how), never taken from the simulator: the report's
sections, `rigid compare` and the tests hold every engine and the reference against these.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["drop_geometry", "impact_times", "apex_heights", "time_of_rest", "incline_acceleration",
           "incline_frame", "sphere_roll_closed"]


def drop_geometry(scene):
    """A sphere dropped on a plane: (ball index, h0, g, ε, radius, plane height).

    h0 : height of the sphere's bottom above the plane at t = 0, m (dropped from rest)
    g  : |gravity|, m/s² (along −z, the plane's normal +z)
    """
    ball = next(i for i, b in enumerate(scene.bodies) if b.shape == "sphere")
    plane = next(b for b in scene.bodies if b.shape == "plane")
    body = scene.bodies[ball]
    if not (np.allclose(plane.normal, [0, 0, 1]) and np.allclose(np.asarray(scene.gravity)[:2], 0)
            and not np.any(body.velocity)):
        raise ValueError(f"{scene.name}: not a drop from rest onto a horizontal plane")
    h0 = float(body.position[2] - body.radius - plane.position[2])
    return ball, h0, float(-scene.gravity[2]), float(scene.contact.restitution), float(body.radius), \
        float(plane.position[2])


def impact_times(h0, g, eps, n):
    """t_k = t1 (1 + 2 Σ_{j=1}^{k−1} ε^j), k = 1..n, t1 = √(2 h0/g): the drop, then flights of 2 ε^j t1.

    (= t1 (1 + 2ε(1 − ε^(k−1))/(1 − ε)) for ε < 1, and t1 (2k − 1) for ε = 1.)
    """
    t1 = math.sqrt(2.0 * h0 / g)
    return np.array([t1 * (1.0 + 2.0 * sum(eps**j for j in range(1, k))) for k in range(1, n + 1)])


def apex_heights(h0, eps, n):
    """h_k = h0 ε^(2k), k = 1..n: the bottom's apex after bounce k (it leaves with ε^k of the first speed)."""
    return np.array([h0 * eps ** (2 * k) for k in range(1, n + 1)])


def time_of_rest(h0, g, eps):
    """t∞ = t1 (1 + 2ε/(1 − ε)): the bounces' times sum to it."""
    return math.sqrt(2.0 * h0 / g) * (1.0 + 2.0 * eps / (1.0 - eps))


def incline_acceleration(theta, mu, g):
    """a = g (sin θ − μ cos θ) if tan θ > μ, else 0 (held by static friction), m/s²."""
    theta = np.asarray(theta, dtype=float)
    return np.where(np.tan(theta) > mu, g * (np.sin(theta) - mu * np.cos(theta)), 0.0)


def incline_frame(tilt, yaw):
    """(n, downhill) of a plane through the origin tilted by ``tilt`` towards the direction ``yaw`` about z."""
    n = np.array([np.sin(tilt) * np.cos(yaw), np.sin(tilt) * np.sin(yaw), np.cos(tilt)])
    downhill = np.array([np.cos(tilt) * np.cos(yaw), np.cos(tilt) * np.sin(yaw), -np.sin(tilt)])
    return n, downhill


def sphere_roll_closed(v0, mu, g, r, m):
    """The ball launched sliding at v₀ without spin: t* = 2v₀/(7μg), x(t*), 5v₀/7, the slip work m v₀²/7."""
    t_star = 2.0 * v0 / (7.0 * mu * g)
    return {"t_star": t_star, "x_star": v0 * t_star - 0.5 * mu * g * t_star**2, "v_roll": 5.0 * v0 / 7.0,
            "energy_lost": m * v0**2 / 7.0}
