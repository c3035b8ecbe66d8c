"""What accuracy costs in time: every method over a range of steps, each point its wall time and its error.

    result = sweep(builtin.resolve("spinning-projectile"))   # reference integrators and engine configurations
    print(format_table(result))                              # one row per point, and the fitted orders

A point is one run of one method at one step (``adaptive``: one rtol). Its **wall time** is the minimum over
``repeats`` timed runs after one untimed warm-up (the minimum is the run least disturbed by the machine, as
DifferentialEquations.jl's work-precision diagrams take it); its **errors** are against the exact motion
(``reference`` ``exact``): the largest orientation angle over all output samples, and the largest relative
energy error |E(t)/E(0) − 1| (T + V). The **measured order** of a fixed-step method is the least-squares slope
of log error against log dt over its points above ``NOISE_FLOOR``, printed beside the declared one.

This first step covers scenes whose exact motion is known in closed form (no contact, no damping); contact
scenes and the cost of each effect follow in later steps of the work-precision issue.
"""

from __future__ import annotations

import math
import time

import numpy as np

from reference.algebra import rotation_angle_between
from reference.integrators import INTEGRATORS

__all__ = ["sweep", "format_table", "fitted_order", "STEP_FACTORS", "RTOLS", "NOISE_FLOOR"]

STEP_FACTORS = (4.0, 2.0, 1.0)  # dt = factor × the scene's dt: up to the scene's own step, never finer (cost)
RTOLS = (1e-4, 1e-6, 1e-8, 1e-10)  # adaptive's points (atol = rtol/100)
NOISE_FLOOR = 1e-12  # rad: errors below it are round-off amplified by the motion, not the method's error
ENGINE_CONFIGURATIONS = (
    ("mujoco rk4", "mujoco", {"integrator": "rk4"}, 4),
    ("mujoco euler", "mujoco", {"integrator": "euler"}, 1),
    ("mujoco implicitfast", "mujoco", {"integrator": "implicitfast"}, 1),
    ("pybullet", "pybullet", {"bodies": "multibody"}, 1),
    ("pybullet maximal", "pybullet", {"bodies": "maximal"}, 1),
)


def _errors(scene, traj, exact):
    from .compare import mechanical_energy

    ids = np.flatnonzero(np.isfinite(traj.m))
    angle = float(np.max(rotation_angle_between(traj.R[:, ids], exact.R[:, ids])))
    E = mechanical_energy(scene, traj)
    energy = float(np.max(np.abs(E / E[0] - 1.0))) if E[0] else float(np.max(np.abs(E - E[0])))
    return angle, energy


def _timed_min(run, repeats):
    """(result, minimum wall time over ``repeats`` timed runs after one untimed warm-up)."""
    result = run()
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return result, best


def fitted_order(dts, errors, floor=NOISE_FLOOR):
    """Least-squares slope of log error against log dt over the points above ``floor`` (NaN if fewer than 2)."""
    keep = [(d, e) for d, e in zip(dts, errors) if e > floor and math.isfinite(e)]
    if len(keep) < 2:
        return float("nan")
    d, e = np.log(np.array(keep)).T
    return float(np.polyfit(d, e, 1)[0])


def sweep(scene, engines=("mujoco", "pybullet"), factors=None, rtols=None, repeats=2, progress=None):
    """Every reference integrator (fixed-step ones at dt = factor × scene.dt, ``adaptive`` at each rtol) and
    every engine configuration of ``engines`` at the same steps, against the exact motion.

    Returns {"scene", "dts", "points": [{method, engine, dt | rtol, seconds, orientation_error,
    energy_error}], "orders": {method: {"declared", "measured"}}}. Raises ValueError (one line) for a scene
    without a closed-form motion (contact or damping).
    """
    import reference as rb

    from . import engines as adapters

    if "contact" in scene.effects or "damping" in scene.effects:
        raise ValueError(f"sweep: scene {scene.name!r} declares {sorted(set(scene.effects) & {'contact', 'damping'})}; "
                         "this step of `rigid sweep` covers scenes with an exact motion (free flight, gravity)")
    factors = STEP_FACTORS if factors is None else factors
    rtols = RTOLS if rtols is None else rtols
    say = progress or (lambda message: None)
    say(f"{scene.name}: exact")
    exact = rb.simulate(scene, integrator="exact")
    dts = [f * scene.dt for f in factors]
    points, orders = [], {}
    for name, it in INTEGRATORS.items():
        if name == "exact":
            continue
        if it.fixed_step:
            errs = []
            for dt in dts:
                say(f"{scene.name}: {name} dt={dt:g}")
                traj, seconds = _timed_min(lambda: rb.simulate(scene, integrator=name, dt=dt), repeats)
                angle, energy = _errors(scene, traj, exact)
                points.append({"method": name, "engine": "reference", "dt": dt, "seconds": seconds,
                               "orientation_error": angle, "energy_error": energy})
                errs.append(angle)
            orders[name] = {"declared": it.order, "measured": fitted_order(dts, errs)}
        else:
            for rtol in rtols:
                say(f"{scene.name}: {name} rtol={rtol:g}")
                traj, seconds = _timed_min(
                    lambda: rb.simulate(scene, integrator=name, rtol=rtol, atol=rtol * 1e-2), repeats)
                angle, energy = _errors(scene, traj, exact)
                points.append({"method": name, "engine": "reference", "rtol": rtol, "seconds": seconds,
                               "orientation_error": angle, "energy_error": energy})
    for label, engine, options, declared in ENGINE_CONFIGURATIONS:
        if engine not in engines:
            continue
        errs = []
        for dt in dts:
            say(f"{scene.name}: {label} dt={dt:g}")
            traj, seconds = _timed_min(lambda: adapters.run(scene, engine, dt=dt, **options), repeats)
            angle, energy = _errors(scene, traj, exact)
            points.append({"method": label, "engine": engine, "dt": dt, "seconds": seconds,
                           "orientation_error": angle, "energy_error": energy})
            errs.append(angle)
        orders[label] = {"declared": declared, "measured": fitted_order(dts, errs)}
    return {"scene": scene.name, "duration": scene.duration, "dts": dts, "repeats": repeats, "points": points,
            "orders": orders}


def format_table(result):
    """Plain text: one line per point, then the measured orders beside the declared ones."""
    lines = [f"{result['scene']} ({result['duration']:g} s): error against the exact motion, wall time = min of "
             f"{result['repeats']} runs after a warm-up",
             f"{'method':<22} {'dt / rtol':>10} {'wall [s]':>10} {'orientation [rad]':>18} {'energy (rel.)':>14}"]
    for p in result["points"]:
        step = f"{p['dt']:g}" if "dt" in p else f"rtol {p['rtol']:g}"
        lines.append(f"{p['method']:<22} {step:>10} {p['seconds']:>10.4f} {p['orientation_error']:>18.3e} "
                     f"{p['energy_error']:>14.3e}")
    lines.append("orders (slope of log error over log dt, points above the noise floor "
                 f"{NOISE_FLOOR:g} rad):")
    for name, o in result["orders"].items():
        lines.append(f"  {name:<22} declared {o['declared']}, measured {o['measured']:.2f}")
    return "\n".join(lines)


def figure(result):
    """The work-precision diagram: orientation error against wall time, log–log, one curve per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    methods = list(dict.fromkeys(p["method"] for p in result["points"]))
    colors = plt.cm.tab20(np.linspace(0.0, 1.0, 20))
    for k, name in enumerate(methods):
        pts = [p for p in result["points"] if p["method"] == name]
        style = "o-" if pts[0]["engine"] == "reference" else "s--"
        ax.loglog([p["seconds"] for p in pts], [max(p["orientation_error"], 1e-17) for p in pts], style, ms=4,
                  color=colors[(2 * k) % 20 if k < 10 else (2 * k + 1) % 20], label=name)
    ax.set_xlabel("wall time [s] (min of repeats)")
    ax.set_ylabel("max orientation error against exact [rad]")
    ax.set_title(f"{result['scene']}: what accuracy costs in time")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
