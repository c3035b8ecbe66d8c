"""What accuracy costs in time: every method over a range of steps, each point its wall time and its error.

    result = sweep(builtin.resolve("spinning-projectile"))   # reference integrators and engine configurations
    print(format_table(result))                              # one row per point, and the fitted orders

A point is one run of one method at one step (``adaptive``: one rtol). Its **wall time** is the minimum over
``repeats`` timed runs after one untimed warm-up (the minimum is the run least disturbed by the machine, as
DifferentialEquations.jl's work-precision diagrams take it), or the warm-up itself when it took longer than
``timing.LONG_RUN``; its **errors** are against the exact motion
(``reference`` ``exact``): the largest orientation angle over all output samples, and the largest relative
energy error |E(t)/E(0) − 1| (T + V). The **measured order** of a fixed-step method is the least-squares slope
of log error against log dt over its points above ``NOISE_FLOOR``, printed beside the declared one.

A built-in contact scene with a closed form (``compare.CLOSED_FORMS``) is swept the same way, its error the
first closed-form quantity (a drop's first apex, an incline's acceleration, a resting box's drift), with
``exact`` (event-driven) as one point of its own. Damped scenes have no exact motion and are refused; the
cost of each effect follows in a later step of the work-precision issue.
"""

from __future__ import annotations

import math

import numpy as np

from reference.algebra import rotation_angle_between
from reference.integrators import INTEGRATORS

from .timing import timed_min

__all__ = ["sweep", "format_table", "fitted_order", "STEP_FACTORS", "RTOLS", "NOISE_FLOOR"]

STEP_FACTORS = (4.0, 2.0, 1.0)  # dt = factor × the scene's dt: up to the scene's own step, never finer (cost)
RTOLS = (1e-4, 1e-6, 1e-8, 1e-10)  # adaptive's points (atol = rtol/100)
NOISE_FLOOR = 1e-12  # rad: errors below it are round-off amplified by the motion, not the method's error


def _errors(scene, traj, exact):
    from .compare import mechanical_energy

    ids = np.flatnonzero(np.isfinite(traj.m))
    angle = float(np.max(rotation_angle_between(traj.R[:, ids], exact.R[:, ids])))
    E = mechanical_energy(scene, traj)
    energy = float(np.max(np.abs(E / E[0] - 1.0))) if E[0] else float(np.max(np.abs(E - E[0])))
    return angle, energy


def fitted_order(dts, errors, floor=NOISE_FLOOR):
    """Least-squares slope of log error against log dt over the points above ``floor``; NaN if fewer than 2,
    or if the error does not fall with every smaller step (not in the asymptotic range: a round-off floor
    amplified by the motion, or an error that an event sets rather than the step)."""
    keep = sorted((d, e) for d, e in zip(dts, errors) if e > floor and math.isfinite(e))
    if len(keep) < 2 or any(e1 >= e2 for (_, e1), (_, e2) in zip(keep, keep[1:])):
        return float("nan")
    d, e = np.log(np.array(keep)).T
    return float(np.polyfit(d, e, 1)[0])


def engine_configurations(scene, engines):
    """The engine configurations of ``rigid compare`` (``compare.CONFIGURATIONS``) that apply to ``scene``, each
    with the order of its method: 4 for RK4, 1 for every other engine integrator (semi-implicit Euler and
    MuJoCo's implicit variants)."""
    from .compare import CONFIGURATIONS

    return [(c, 4 if c.options.get("integrator") == "rk4" else 1) for c in CONFIGURATIONS
            if c.engine in engines and c.applies(scene)]


def sweep(scene, engines=("mujoco", "pybullet"), factors=None, rtols=None, repeats=2, progress=None, methods=None):
    """Every reference integrator (fixed-step ones at dt = factor × scene.dt, ``adaptive`` at each rtol in free
    flight) and every engine configuration of ``engines`` at the same steps, against the exact answer.

    Free flight: the errors are the orientation angle and relative energy against ``exact``. A built-in contact
    scene with a closed form (``compare.CLOSED_FORMS``): the error is that of its first closed-form quantity
    (a drop's first apex, an incline's acceleration, a resting box's drift), and ``exact`` (event-driven) is a
    point of its own.

    Returns {"scene", "dts", "points": [{method, engine, dt | rtol, seconds, errors…}], "orders": {method:
    {"declared", "measured"}}} (contact: also "quantity", "closed_form"). ``methods``: the fixed-step reference
    integrators to sweep (default all). Raises ValueError (one line) for a scene without an exact answer
    (damping, or contact without a closed form).
    """
    import reference as rb
    from reference.simulate import SimulationError

    from . import engines as adapters
    from .compare import CLOSED_FORMS, MEASURES, expected

    factors = STEP_FACTORS if factors is None else factors
    rtols = RTOLS if rtols is None else rtols
    say = progress or (lambda message: None)
    result = {"scene": scene.name, "duration": scene.duration, "repeats": repeats}
    if "damping" in scene.effects:
        raise ValueError(f"sweep: scene {scene.name!r} declares damping, which has no exact motion to measure the "
                         "error against (free flight with or without gravity, or a built-in contact scene)")
    if "contact" in scene.effects:
        if scene.name not in CLOSED_FORMS:
            raise ValueError(f"sweep: contact scene {scene.name!r} has no closed form to measure the error against "
                             f"(the built-in ones that do: {', '.join(sorted(CLOSED_FORMS))})")
        kind = CLOSED_FORMS[scene.name]
        key, value = next(iter(expected(scene, kind).items()))
        result.update(quantity=key, closed_form=value)

        def errors(traj):
            measured = MEASURES[kind](scene, traj).get(key, float("nan"))
            return {"quantity_error": abs(measured - value)}  # NaN: the run never showed the quantity
        main_error, floor = "quantity_error", 1e-14
    else:
        say(f"{scene.name}: exact")
        exact = rb.simulate(scene, integrator="exact")

        def errors(traj):
            angle, energy = _errors(scene, traj, exact)
            return {"orientation_error": angle, "energy_error": energy}
        main_error, floor = "orientation_error", NOISE_FLOOR

    points, orders = [], {}

    def point(method, engine, run, **where):
        try:
            traj, seconds = timed_min(run, repeats)
        except SimulationError as err:  # the motion left double precision (the lecture's Euler at a large step)
            say(f"{scene.name}: {method} {where}: diverged ({err})")
            points.append({"method": method, "engine": engine, **where, "seconds": float("nan"),
                           main_error: float("nan"), "diverged": str(err)})
            return float("nan")
        points.append({"method": method, "engine": engine, **where, "seconds": seconds, **errors(traj)})
        return points[-1][main_error]

    dts = [f * scene.dt for f in factors]
    runs = [(name, "reference", {"integrator": name}, it.order) for name, it in INTEGRATORS.items()
            if it.fixed_step and (methods is None or name in methods)]
    runs += [(c.label, c.engine, c.options, order) for c, order in engine_configurations(scene, engines)]
    if "contact" in scene.effects:
        say(f"{scene.name}: exact")
        try:
            point("exact", "reference", lambda: rb.simulate(scene, integrator="exact"))
        except SimulationError as err:
            say(f"{scene.name}: exact refuses it ({err})")
    else:
        for rtol in rtols:
            say(f"{scene.name}: adaptive rtol={rtol:g}")
            point("adaptive", "reference",
                  lambda: rb.simulate(scene, integrator="adaptive", rtol=rtol, atol=rtol * 1e-2), rtol=rtol)
    for label, engine, options, declared in runs:
        errs = []
        for dt in dts:
            say(f"{scene.name}: {label} dt={dt:g}")
            errs.append(point(label, engine, lambda: adapters.run(scene, engine, dt=dt, **options), dt=dt))
        orders[label] = {"declared": declared, "measured": fitted_order(dts, errs, floor=floor)}
    result.update(dts=dts, points=points, orders=orders)
    return result


def format_table(result):
    """Plain text: one line per point, then the measured orders beside the declared ones."""
    if "quantity" in result:
        lines = [f"{result['scene']} ({result['duration']:g} s): error of {result['quantity']} against its closed "
                 f"form {result['closed_form']:.9g}, wall time = min of {result['repeats']} runs after a warm-up",
                 f"{'method':<22} {'dt':>10} {'wall [s]':>10} {'error':>14}"]
        for p in result["points"]:
            err = p["quantity_error"]
            if p.get("diverged"):
                lines.append(f"{p['method']:<22} {p.get('dt') or float('nan'):>10g} {'—':>10} {'diverged':>14}")
                continue
            lines.append(f"{p['method']:<22} {p.get('dt') or float('nan'):>10g} {p['seconds']:>10.4f} "
                         + (f"{err:>14.3e}" if err is not None and err == err else f"{'not seen':>14}"))
        lines.append("orders (slope of log error over log dt, where the error is not round-off):")
        for name, o in result["orders"].items():
            m = o["measured"]
            lines.append(f"  {name:<22} declared (free flight) {o['declared']}, measured "
                         + (f"{m:.2f}" if m is not None and m == m else "—"))
        return "\n".join(lines)
    lines = [f"{result['scene']} ({result['duration']:g} s): error against the exact motion, wall time = min of "
             f"{result['repeats']} runs after a warm-up",
             f"{'method':<22} {'dt / rtol':>10} {'wall [s]':>10} {'orientation [rad]':>18} {'energy (rel.)':>14}"]
    for p in result["points"]:
        step = f"{p['dt']:g}" if "dt" in p else f"rtol {p['rtol']:g}"
        if p.get("diverged"):
            lines.append(f"{p['method']:<22} {step:>10} {'—':>10} {'diverged (state no longer finite)':>33}")
            continue
        lines.append(f"{p['method']:<22} {step:>10} {p['seconds']:>10.4f} {p['orientation_error']:>18.3e} "
                     f"{p['energy_error']:>14.3e}")
    lines.append("orders (slope of log error over log dt, points above the noise floor "
                 f"{NOISE_FLOOR:g} rad):")
    for name, o in result["orders"].items():
        m = o["measured"]
        lines.append(f"  {name:<22} declared {o['declared']}, measured " + (f"{m:.2f}" if m is not None and m == m else "—"))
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
        errs = [p.get("orientation_error", p.get("quantity_error")) for p in pts]
        errs = [float("nan") if e is None else max(e, 1e-17) for e in errs]
        ax.loglog([p["seconds"] for p in pts], errs, style, ms=4,
                  color=colors[(2 * k) % 20 if k < 10 else (2 * k + 1) % 20], label=name)
    ax.set_xlabel("wall time [s] (min of repeats)")
    ax.set_ylabel(f"error of {result['quantity']} against its closed form" if "quantity" in result
                  else "max orientation error against exact [rad]")
    ax.set_title(f"{result['scene']}: what accuracy costs in time")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
