"""Closed forms of the built-in contact scenes: what a ball, a box on an incline or a rolling sphere must do.

Written out from the mechanics (each docstring says how), never taken from the simulator: the report's
sections, `rigid compare` and the tests hold every engine and the reference against these.
"""

from __future__ import annotations

import math

import numpy as np

from reference.collision.shapes import box

__all__ = ["drop_geometry", "impact_times", "apex_heights", "time_of_rest", "incline_acceleration",
           "incline_frame", "sphere_roll_closed", "backspin_closed", "pivot_closed", "corner_impact"]


def drop_geometry(scene):
    """A body dropped from rest on a horizontal plane, bottom first: (body index, h0, g, ε, bottom offset,
    plane height). The body is the first sphere, or else the first box, axis-aligned so that it lands flat.

    h0     : height of the body's bottom above the plane at t = 0, m
    g      : |gravity|, m/s² (along −z, the plane's normal +z)
    offset : the bottom's depth below the COM: the radius, or half the box's height, m
    """
    kinds = ("sphere", "box")
    ball = next(i for kind in kinds for i, b in enumerate(scene.bodies) if b.shape == kind and not b.static)
    plane = next(b for b in scene.bodies if b.shape == "plane")
    body = scene.bodies[ball]
    flat = body.shape == "sphere" or np.allclose(np.abs(body.orientation), [1, 0, 0, 0])
    if not (flat and np.allclose(plane.normal, [0, 0, 1]) and np.allclose(np.asarray(scene.gravity)[:2], 0)
            and not np.any(body.velocity) and not np.any(body.angular_velocity)):
        raise ValueError(f"{scene.name}: not a drop from rest onto a horizontal plane, bottom first")
    offset = float(body.radius) if body.shape == "sphere" else 0.5 * float(body.size[2])
    h0 = float(body.position[2] - offset - plane.position[2])
    return ball, h0, float(-scene.gravity[2]), float(scene.contact.restitution), offset, float(plane.position[2])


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


def backspin_closed(m, r, v_x, omega_y, h, mu, eps, g):
    """The solid ball (J_e = ⅖ m r², its moment of inertia about a diameter) dropped from rest in z with its bottom
    h above the ground, v_x, ω_y.

    V = √(2gh) at t₁ = V/g; slip s⁻ = v_x − ω_y r. Gross slip through the impact if s⁻ > (7/2) μ (1 + ε) V
    (the slip falls by J_t (1/m + r²/J_e) = (7/2) J_t/m): then λ_n = (1 + ε) m V, J_t = μ λ_n against the slip,
    v_x⁺ = v_x − J_t/m, ω_y⁺ = ω_y + r J_t/J_e, v_z⁺ = εV, the next landing at t₁ + 2εV/g, and
    ΔE = −(1 − ε²) m V²/2 − J_t (s⁻ + s⁺)/2 (the slip is linear in the impulse: J_t times the mean slip).
    """
    I = 0.4 * m * r * r
    V = math.sqrt(2.0 * g * h)
    t1 = V / g
    slip = v_x - omega_y * r
    lam_n = (1.0 + eps) * m * V
    J_t = mu * lam_n
    slip_after = slip - J_t * (1.0 / m + r * r / I)
    return {"V": V, "t1": t1, "slip_before": slip, "gross_slip": bool(slip > 3.5 * mu * (1.0 + eps) * V),
            "impulse": lam_n, "J_t": J_t, "v_x": v_x - J_t / m, "v_z": eps * V, "omega_y": omega_y + r * J_t / I,
            "slip_after": slip_after, "t2": t1 + 2.0 * eps * V / g,
            "energy_change": -(1.0 - eps**2) * 0.5 * m * V * V - J_t * 0.5 * (slip + slip_after)}


def pivot_closed(size, mass, overhang, g):
    """The box of box-tipping pivoting on the table's edge: ρ, φ₀, J_e and θ̇(θ) from ½ J_e θ̇² = m g ρ (cos φ₀ −
    cos(φ₀ + θ)). overhang: the centre's distance beyond the edge, m; c = half the height."""
    c = 0.5 * size[2]
    rho, phi0 = math.hypot(overhang, c), math.atan2(overhang, c)
    I_e = mass * (size[0] ** 2 + size[2] ** 2) / 12.0 + mass * rho**2

    def rate(theta):
        return np.sqrt(np.maximum(2.0 * mass * g * rho * (np.cos(phi0) - np.cos(phi0 + theta)) / I_e, 0.0))

    return rho, phi0, I_e, rate


def corner_impact(m, J0, R0, position, size, eps, g):
    """A box dropped from rest, not spinning, at orientation R0 onto the plane z = 0: its first impact.

    The lowest corner c (world offset r = R0 c from the COM) reaches z = 0 at t1 = √(2 z_low/g) at speed
    V = g t1, the orientation still R0 (no spin before the impact). The slide's impulse along n = +z:
    Δp = (1 + ε) V / w with w = 1/m + (r × n)ᵀ J⁻¹ (r × n), J⁻¹ = R0 J0⁻¹ R0ᵀ; ΔE = −(1 − ε²) V²/(2w).
    Returns {"t1", "V", "impulse", "energy_change", "r"}.
    """
    world = box(size).vertices @ np.asarray(R0).T  # r of each corner, world frame
    k = int(np.argmin(world[:, 2]))
    r = world[k]
    z_low = float(position[2] + r[2])
    t1 = math.sqrt(2.0 * z_low / g)
    V = g * t1
    n = np.array([0.0, 0.0, 1.0])
    rn = np.cross(r, n)
    J_inv = np.asarray(R0) @ np.linalg.inv(J0) @ np.asarray(R0).T
    w = 1.0 / m + float(rn @ J_inv @ rn)
    return {"t1": t1, "V": V, "impulse": (1.0 + eps) * V / w, "energy_change": -(1.0 - eps**2) * V * V / (2.0 * w),
            "r": r}
