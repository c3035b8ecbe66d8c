"""What accuracy costs in time: every method over a range of steps, each point its wall time and its error.

    result = sweep(builtin.resolve("spinning-projectile"))   # reference integrators and engine configurations
    print(format_table(result))                              # one row per point, and the fitted orders

A point is one run of one method at one step (``adaptive``: one rtol). Its **wall time** is the minimum over
``repeats`` timed runs after one untimed warm-up (the minimum is the run least disturbed by the machine, as
DifferentialEquations.jl's work-precision diagrams take it; ``timing.timed_runs``, a warm-up longer than
``timing.LONG_RUN`` counting as one of the runs), with the slowest run (``seconds_max``) and the number of runs
(``runs``) beside it. MuJoCo is timed in C: the adapter's session (``validation.engines.run``) is a Python loop
of ``mj_step`` that reads every output state, so the same compiled model is also run as
``mujoco.mj_step(m, d, nstep)`` over the same steps without reading states (``MujocoCRun``); that time is
the point's ``seconds`` (``timed = "C"``), the loop's is ``loop_seconds``. pybullet has no multi-step call: its
points are one ``stepSimulation`` (C) per step from Python (``timed = "python loop"``). Its **errors** are
against the exact motion
(``reference`` ``exact``): the largest orientation angle over all output samples, and the largest relative
energy error |E(t)/E(0) − 1| (T + V). The **measured order** of a fixed-step method is the least-squares slope
of log error against log dt over its points above ``NOISE_FLOOR``, dt being the step each run took
(``step_taken``: the output interval split into equal steps no longer than the dt asked, as the reference and both
engines split it; every point records it as ``dt`` and its number of steps as ``steps``), printed beside the
declared one, and where it
falls short of the declared one or lies well above it (``ORDER_SLACK``, ``ORDER_ABOVE``) ``order_note`` says why
from the points' own slopes.

A built-in contact scene with a closed form (``compare.CLOSED_FORMS``) is swept the same way, its error the
first closed-form quantity (a drop's first apex, an incline's acceleration, a resting box's drift), with
``exact`` (event-driven) as one point of its own. In free flight ``exact`` is a point too, its orientation error
measured against an independent solve of Euler's equations (``referee``, as the race measures it), since the
other points are measured against ``exact`` itself. Damped scenes have no exact motion and are refused.

**MuJoCo's contact is held fixed in seconds.** Its restitution mapping makes the contact a spring–damper of
duration τ (``mujoco_adapter``), by default τ = 10 dt: swept over dt, that would change the contact's stiffness at
every point, so the error would mix the step's error with a different contact model per step. The sweep passes
``settings={"contact_time": τ}`` with τ = ``CONTACT_STEPS`` × the scene's own dt (``held_contact_time``) to every
tuned MuJoCo configuration on a contact scene: the point at the scene's own step is the ``rigid compare`` row,
and the coarser steps resolve the same contact with fewer steps (3.33 ms steps: 3 per contact of 10 ms).

**Out-of-the-box rows**: each engine as a user gets it (``compare.OUT_OF_THE_BOX``) beside the tuned
configurations. "mujoco defaults" only on contact scenes: in free flight its settings (solref, solimp, cone,
tolerance) act on no constraint, so it is "mujoco euler" bit for bit; "pybullet defaults" everywhere (its
default damping 0.04 acts in free flight too).
"""

from __future__ import annotations

import math

import numpy as np

from reference.algebra import rotation_angle_between
from reference.integrators import INTEGRATORS

from .timing import timed_runs

__all__ = ["sweep", "format_table", "fitted_order", "MujocoCRun", "STEP_FACTORS", "RTOLS", "NOISE_FLOOR",
           "held_contact_time", "engine_configurations", "order_note", "undrawn", "step_taken", "steps_of",
           "sweep_steps"]

# dt asked = factor × the scene's dt: up to the scene's own step, never finer (cost). The step run is
# ``step_taken`` of it: on the built-ins' 10 ms output interval 4 ms becomes 3 steps of 3.33 ms (the sweep's steps
# are 3.33, 2 and 1 ms, ``sweep_steps``), the same runs and cost as at "4 ms", named and fitted at the step taken.
STEP_FACTORS = (4.0, 2.0, 1.0)
RTOLS = (1e-4, 1e-6, 1e-8, 1e-10)  # adaptive's points (atol = rtol/100)
C_REPEATS = 5  # timed runs of a MuJoCo C run at least: each takes milliseconds, where the machine's jitter is large
NOISE_FLOOR = 1e-12  # rad: errors below it are round-off amplified by the motion, not the method's error
# A measured order this far or more below the declared one gets a reason (``order_note``): fitted against the
# steps taken (3.33, 2, 1 ms) the first-order engine methods and the projectile's Euler methods fit 0.92–1.09 (the
# committed report's errors; against the nominal 4, 2, 1 ms they fitted 0.80–0.95), first order as declared; 0.25
# lets them pass without a comment.
ORDER_SLACK = 0.25
# A measured order this far or more above the declared one would be read as the next order up (4.27 for the
# first-order mujoco euler on the incline: "fourth order"), so it gets a reason too (``order_note``). Symplectic
# Euler on the stable spin fits 1.38 against the steps taken (the committed report's errors): a fit of the declared
# order, left without a comment; the racket's rk4 fits 5.0 there (near the separatrix), which gets one.
ORDER_ABOVE = 0.5
EXACT_LEFT_OUT = ("exact is left out: the scene holds persistent contact at the acceleration level, and exact would "
                  "run it at the velocity level (a pivot or an edge has no closed-form motion between events)")
EXACT_FLOOR_FACTOR = 10.0  # an error within this factor of exact's own (against the referee) is at its floor


def _energy_error(scene, traj):
    """max |E(t)/E(0) − 1| over the samples (T + V; the absolute change where E(0) = 0)."""
    from .compare import mechanical_energy

    E = mechanical_energy(scene, traj)
    return float(np.max(np.abs(E / E[0] - 1.0))) if E[0] else float(np.max(np.abs(E - E[0])))


def _errors(scene, traj, exact):
    ids = np.flatnonzero(np.isfinite(traj.m))
    return float(np.max(rotation_angle_between(traj.R[:, ids], exact.R[:, ids]))), _energy_error(scene, traj)


def fitted_order(dts, errors, floor=NOISE_FLOOR):
    """Least-squares slope of log error against log dt over the points above ``floor``; NaN if fewer than 2,
    or if the error does not fall with every smaller step (not in the asymptotic range: a round-off floor
    amplified by the motion, or an error that an event sets rather than the step)."""
    keep = sorted((d, e) for d, e in zip(dts, errors) if e > floor and math.isfinite(e))
    if len(keep) < 2 or any(e1 >= e2 for (_, e1), (_, e2) in zip(keep, keep[1:])):
        return float("nan")
    d, e = np.log(np.array(keep)).T
    return float(np.polyfit(d, e, 1)[0])


class MujocoCRun:
    """The model ``validation.engines.run(scene, "mujoco", dt=dt, **options)`` compiles, stepped in C over the same
    steps: ``run()`` restores the initial state and calls ``mujoco.mj_step(m, d, nstep)`` once per run of equal
    steps (the output grid's intervals split into equal steps <= dt, as the adapter splits them), reading no
    state in between; ``final_state()`` is the state it ends in (the same as the adapter's last sample)."""

    def __init__(self, scene, dt, **options):
        import mujoco
        from reference.simulate import sampling

        from .engines import mujoco_adapter

        grid = sampling(scene, dt, None)
        model, state0 = scene.model(), scene.initial_state()
        self.session = mujoco_adapter.Session(scene, model, state0, dt=grid.dt, **options)
        self._mj = mujoco
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        m, d = self.session.m, self.session.d
        self.initial = np.empty(mujoco.mj_stateSize(m, self._spec))
        mujoco.mj_getState(m, d, self.initial, self._spec)
        self.blocks = []  # [(h, nstep)]: consecutive equal steps, each one mj_step call
        for gap, k in zip(np.diff(grid.t), grid.steps):
            h = gap / k
            if self.blocks and self.blocks[-1][0] == h:
                self.blocks[-1][1] += int(k)
            else:
                self.blocks.append([h, int(k)])
        self.nstep = sum(k for _, k in self.blocks)

    def run(self):
        mj, m, d = self._mj, self.session.m, self.session.d
        mj.mj_setState(m, d, self.initial, self._spec)
        for h, k in self.blocks:
            m.opt.timestep = h
            mj.mj_step(m, d, k)
        return d

    def final_state(self):
        return self.session.state()


def step_taken(scene, dt):
    """s: the step a run of ``scene`` asked for step ``dt`` takes, the reference's ``simulate`` and both engines'
    adapters alike: each output interval split into the fewest equal steps no longer than dt
    (``integrators.output_steps``), h = interval / ⌈interval / dt⌉. A dt that does not divide the output interval
    is not the step run: 4 ms on a 10 ms interval is 3 steps of 3.33 ms. (The longest of them where the intervals
    differ, a shorter last one.)"""
    from reference.simulate import sampling

    grid = sampling(scene, dt, None)
    h = np.diff(grid.t) / grid.steps
    i = int(np.argmax(h))
    for clean in (float(dt), grid.output_dt / int(grid.steps[i])):  # the output times' ulps off: 1 ms, not 1 ms + ulp
        if math.isclose(h[i], clean, rel_tol=1e-9):
            return clean
    return float(h[i])


def steps_of(scene, dt):
    """The number of steps a run of ``scene`` at ``dt`` takes over its duration (the output intervals' sum)."""
    from reference.simulate import sampling

    return int(sampling(scene, dt, None).steps.sum())


def sweep_steps(scene, factors=None):
    """The steps a sweep of ``scene`` runs, largest first, each once: ``step_taken`` of factor × scene.dt for each
    of ``factors`` (default ``STEP_FACTORS``). Every point is run, labelled and fitted at its step as taken, so that
    the measured order is the slope against the step the method took (fitted against the nominal 4, 2, 1 ms, exact
    fourth-order errors at 3.33, 2, 1 ms give 3.47, second order 1.74, first 0.87)."""
    factors = STEP_FACTORS if factors is None else factors
    return sorted({step_taken(scene, f * scene.dt) for f in factors}, reverse=True)


def held_contact_time(scene):
    """τ, s: the MuJoCo contact time every point of a sweep of ``scene`` uses, ``CONTACT_STEPS`` × the scene's
    own dt (the contact ``rigid compare`` gives MuJoCo at that step); None for a scene without contact."""
    from .engines.mujoco_adapter import CONTACT_STEPS

    return CONTACT_STEPS * scene.dt if "contact" in scene.effects else None


def _held(scene, config):
    """``config``'s options with MuJoCo's contact time held at ``held_contact_time`` (where the restitution
    mapping is used: not where solref is given, as out of the box, nor where a contact time is given)."""
    options = dict(config.options)
    settings = dict(options.get("settings", {}))
    if config.engine == "mujoco" and "contact" in scene.effects and "solref" not in settings \
            and "contact_time" not in settings:
        settings["contact_time"] = held_contact_time(scene)
        options["settings"] = settings
    return options


def engine_configurations(scene, engines):
    """The engine configurations of ``rigid compare`` that apply to ``scene``: each engine's out-of-the-box one
    (``compare.OUT_OF_THE_BOX``; MuJoCo's only with contact, where it differs from "mujoco euler") and the tuned
    ones (``compare.CONFIGURATIONS``), each as (configuration, options the sweep runs it with, order of its
    method): 4 for RK4, 1 for every other engine integrator (semi-implicit Euler and MuJoCo's implicit variants).
    The options hold MuJoCo's contact time fixed in seconds (``_held``)."""
    from .compare import CONFIGURATIONS, OUT_OF_THE_BOX

    out = [c for c in OUT_OF_THE_BOX if c.engine != "mujoco" or "contact" in scene.effects]
    return [(c, _held(scene, c), 4 if c.options.get("integrator") == "rk4" else 1)
            for c in (*out, *CONFIGURATIONS) if c.engine in engines and c.applies(scene)]


def sweep(scene, engines=("mujoco", "pybullet"), factors=None, rtols=None, repeats=2, progress=None, methods=None,
          budget=math.inf):
    """Every reference integrator (fixed-step ones at each step of ``sweep_steps``: factor × scene.dt as the runs
    take it, ``adaptive`` at each rtol in free flight) and every engine configuration of ``engines`` at the same
    steps, against the exact answer.

    Free flight: the errors are the orientation angle and relative energy against ``exact``, and ``exact`` is a
    point of its own, its angle against the independent ``referee`` (and "error_against": "referee"). A built-in contact
    scene with a closed form (``compare.CLOSED_FORMS``): the error is that of its first closed-form quantity
    (a drop's first apex, an incline's acceleration, a resting box's drift), and ``exact`` (event-driven) is a
    point of its own.

    Returns {"scene", "dts" (the steps taken, s), "points": [{method, engine, dt (the step taken) and steps |
    rtol, seconds, errors…}], "orders": {method:
    {"declared", "measured"}}, "tuning": {configuration: "tuned" | "out of the box"}} (contact: also "quantity",
    "closed_form", and with MuJoCo "contact_time", s: the τ held at every step). ``methods``: the fixed-step reference
    integrators to sweep (default all). ``budget``: seconds a point's timed runs may take (``timing.timed_runs``:
    a run longer than that is timed fewer than ``repeats`` times, at least once). Raises ValueError (one line)
    for a scene without an exact answer (damping, or contact without a closed form).
    """
    import reference as rb
    from reference.simulate import SimulationError

    from . import engines as adapters
    from .compare import CLOSED_FORMS, MEASURES, expected

    factors = STEP_FACTORS if factors is None else factors
    rtols = RTOLS if rtols is None else rtols
    say = progress or (lambda message: None)
    result = {"scene": scene.name, "duration": scene.duration, "repeats": repeats,
              "budget": budget if math.isfinite(budget) else None}  # s per point; None: none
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
            # NaN: the run never showed the quantity; the signed error says on which side (``order_note``)
            return {"quantity_error": abs(measured - value), "quantity_signed": measured - value}
        main_error, floor = "quantity_error", 1e-14
    else:
        say(f"{scene.name}: exact")
        exact = rb.simulate(scene, integrator="exact")

        def errors(traj):
            angle, energy = _errors(scene, traj, exact)
            return {"orientation_error": angle, "energy_error": energy}
        main_error, floor = "orientation_error", NOISE_FLOOR

    points, orders = [], {}

    def point(method, engine, run, c_run=None, **where):
        try:  # MuJoCo's Python loop is context beside its C time: timed once (its warm-up is the measurement)
            traj, timing = timed_runs(run, 1, long_run=0.0) if c_run else timed_runs(run, repeats, budget)
        except SimulationError as err:  # the motion left double precision (the lecture's Euler at a large step)
            say(f"{scene.name}: {method} {where}: diverged ({err})")
            points.append({"method": method, "engine": engine, **where, "seconds": float("nan"),
                           main_error: float("nan"), "diverged": str(err)})
            return float("nan")
        p = {"method": method, "engine": engine, **where, "seconds": timing.min, "seconds_max": timing.max,
             "runs": timing.runs, "timed": "python loop" if engine == "pybullet" else "simulate", **errors(traj)}
        if c_run is not None:  # MuJoCo: the C run of the same model is the point's time, the loop's beside it
            runner = c_run()
            _, c_timing = timed_runs(runner.run, max(repeats, C_REPEATS), budget)
            p.update(loop_seconds=timing.min, loop_seconds_max=timing.max, loop_runs=timing.runs,
                     seconds=c_timing.min, seconds_max=c_timing.max, runs=c_timing.runs, timed="C",
                     nstep=runner.nstep)
        points.append(p)
        return points[-1][main_error]

    dts = sweep_steps(scene, factors)  # the steps the runs take (``step_taken``), not factor × dt
    steps = {dt: steps_of(scene, dt) for dt in dts}  # steps per run at each dt, every point's "steps"
    runs = [(name, "reference", {"integrator": name}, it.order) for name, it in INTEGRATORS.items()
            if it.fixed_step and (methods is None or name in methods)]
    configurations = engine_configurations(scene, engines)
    runs += [(c.label, c.engine, options, order) for c, options, order in configurations]
    result["tuning"] = {c.label: c.tuning for c, _, _ in configurations}
    if any(c.engine == "mujoco" for c, _, _ in configurations) and "contact" in scene.effects:
        result["contact_time"] = held_contact_time(scene)  # s, every tuned MuJoCo point's (out of the box: solref)
    if "contact" in scene.effects and getattr(scene.contact, "persistent", "velocity") == "acceleration":
        # exact runs persistent contact at the velocity level (a pivot or an edge has no closed-form motion
        # between events): its point would be another formulation's error, not the exact flow's
        result["exact_left_out"] = EXACT_LEFT_OUT
    elif "contact" in scene.effects:
        say(f"{scene.name}: exact")
        try:
            point("exact", "reference", lambda: rb.simulate(scene, integrator="exact"))
        except SimulationError as err:
            say(f"{scene.name}: exact refuses it ({err})")
    else:  # exact: timed as every point, its error against the independent referee (not against itself)
        from .referee import referee_error

        say(f"{scene.name}: exact (against the referee)")
        _, t_exact = timed_runs(lambda: rb.simulate(scene, integrator="exact"), repeats, budget)
        ids = np.flatnonzero(np.isfinite(exact.m))
        points.append({"method": "exact", "engine": "reference", "seconds": t_exact.min, "seconds_max": t_exact.max,
                       "runs": t_exact.runs, "timed": "simulate", "error_against": "referee",
                       "orientation_error": referee_error(scene, exact, ids),
                       "energy_error": _energy_error(scene, exact)})
        for rtol in rtols:
            say(f"{scene.name}: adaptive rtol={rtol:g}")
            point("adaptive", "reference",
                  lambda: rb.simulate(scene, integrator="adaptive", rtol=rtol, atol=rtol * 1e-2), rtol=rtol)
    for label, engine, options, declared in runs:
        errs = []
        for dt in dts:
            say(f"{scene.name}: {label} dt={dt:g}")
            c_run = (lambda: MujocoCRun(scene, dt, **options)) if engine == "mujoco" else None
            errs.append(point(label, engine, lambda: adapters.run(scene, engine, dt=dt, **options), c_run, dt=dt,
                              steps=steps[dt]))
        orders[label] = {"declared": declared, "measured": fitted_order(dts, errs, floor=floor)}
    result.update(dts=dts, points=points, orders=orders)
    return result


def order_note(result, name):
    """Why ``name``'s measured order falls short of its declared one, or lies well above it, in one line from the
    sweep's own points ("" where it is within ``ORDER_SLACK`` below and ``ORDER_ABOVE`` above, or has no measured
    order):

    * short of it on a contact scene: the error is the contact's (a soft contact, the contact found at a step's
      start: first order in dt at best), not the integrator's;
    * short of it in free flight (``_slopes_note``): the slopes between successive steps; the finest one steeper
      than the coarsest and within ``ORDER_SLACK`` of the declared order: the coarsest step is not yet in the
      asymptotic range; the coarsest within it and the finest shallower: the error flattens at a floor that is not
      the truncation error (round-off accumulated over the steps, or exact's own error); neither: only that the
      error follows no one power of dt over the steps (mujoco rk4 on the racket: slopes 0.40, then 2.10 over
      3.33, 2, 1 ms, while from the race's 5 ms point to 3.33 ms the slope is 4.2: fourth order already at the
      coarse step, the error stalls near 1e-8, then falls again);
    * and where the smallest error is within ``EXACT_FLOOR_FACTOR`` of exact's own against the referee, that:
      there a measurement against exact stops resolving the method's error;
    * well above it (``_above_note``): the slopes between successive steps, and which fall is faster than the
      declared order allows; where one is (the error falls k× for a step r× smaller, k far above rᵖ), the finer
      error is a near-cancellation, not a higher order.
    """
    o = result["orders"][name]
    m, declared = o["measured"], o["declared"]
    if m is None or m != m or declared - ORDER_SLACK < m < declared + ORDER_ABOVE:
        return ""
    key = "quantity_error" if "quantity" in result else "orientation_error"
    pts = sorted((p for p in result["points"] if p["method"] == name and p.get("dt") and not p.get("diverged")),
                 key=lambda p: -p["dt"])
    dts, errs = [p["dt"] for p in pts], [p[key] for p in pts]
    slopes = [math.log(e1 / e2) / math.log(d1 / d2) for d1, d2, e1, e2 in zip(dts, dts[1:], errs, errs[1:])
              if e1 > 0 and e2 > 0]
    if m >= declared + ORDER_ABOVE:
        return _above_note(result, pts, key, declared)
    if "quantity" in result:
        return ("the contact limits it: the error is that of the contact (a soft contact, or one found at a step's "
                "start, first order in dt at best), not of the free-flight integrator")
    exact = next((p for p in result["points"] if p["method"] == "exact" and p.get("error_against") == "referee"),
                 None)
    parts = []
    if len(slopes) >= 2:
        parts.append(_slopes_note(slopes, declared))
    if exact is not None and min(errs) <= EXACT_FLOOR_FACTOR * exact[key]:
        parts.append(f"{'and ' if parts else ''}its smallest error, {min(errs):.1e} rad, is within "
                     f"{EXACT_FLOOR_FACTOR:g}× of exact's own ({exact[key]:.1e} rad against the referee), where a "
                     "measurement against exact stops resolving it")
    return "; ".join(parts)


def _slopes_note(slopes, declared):
    """What the slopes between successive steps (coarsest first) of an order short of the ``declared`` one show:
    the finest slope within ``ORDER_SLACK`` of the declared order, the coarser ones shallower: the coarsest step is
    not yet asymptotic (the steepening reaches the order); the coarsest slope within it, the finer ones shallower:
    the error flattens at a floor that is not the truncation error; neither: only that the error follows no one
    power of dt over these steps (a slope between two points cannot tell a pre-asymptotic step from a stall of the
    error between them, so no cause is named).
    """
    coarsest, finest = slopes[0], slopes[-1]
    of_order = declared - ORDER_SLACK  # a slope above it is of the declared order (or steeper)
    shown = f"slope {coarsest:.2f}, then {finest:.2f} between the two finest steps"
    if finest > of_order and finest > coarsest:
        return f"{shown}: the coarsest step is not yet asymptotic"
    if coarsest > of_order and finest < coarsest:
        return f"{shown}: the error flattens at a floor there, not the truncation error"
    return (f"the error does not follow one power of dt over these steps (slopes "
            f"{', then '.join(f'{s:.2f}' for s in slopes)})")


def _above_note(result, pts, key, declared):
    """``order_note`` for an order ``ORDER_ABOVE`` or more above the declared one: the slopes between successive
    steps ``pts`` (coarsest first), the steepest fall (k× for a step r× smaller, where the declared order p gives
    rᵖ×), and why: a fall far faster than the order allows where the other slopes are not is a near-cancellation
    at the finer step (the error passing close to zero there; where the signed errors are known, whether they change
    sign),
    not a higher order; on a contact scene the error is the contact model's, which need not follow a power of dt.
    """
    unit = result["quantity"].split("[")[-1].rstrip("]") if "quantity" in result and "[" in result["quantity"] \
        else ("rad" if key == "orientation_error" else "")
    pairs = [(a, b, math.log(a[key] / b[key]) / math.log(a["dt"] / b["dt"])) for a, b in zip(pts, pts[1:])
             if a[key] > 0 and b[key] > 0]  # NaN (never seen) and exact zeros have no slope
    if not pairs:
        return ""
    slopes = [s for _, _, s in pairs]
    steps = ", ".join(f"{p['dt'] * 1e3:.3g}" for p in pts)
    text = (f"slope{'s' if len(slopes) > 1 else ''} {', then '.join(f'{s:.2f}' for s in slopes)} between "
            f"successive steps ({steps} ms)")
    coarse, fine, _ = max(pairs, key=lambda pair: pair[2])
    r, k = coarse["dt"] / fine["dt"], coarse[key] / fine[key]
    text += (f": from dt = {coarse['dt']:.3g} to {fine['dt']:.3g} s the error falls {k:.0f}×, where an "
             f"order-{declared} "
             f"error falls {r ** declared:.0f}×")
    if min(slopes) < declared + ORDER_ABOVE:  # one steep fall among slopes of the declared order: a cancellation
        text += (f", so the error at {fine['dt']:.3g} s ({fine[key]:.1e} {unit}".rstrip() + ") is a near-cancellation "
                 "at that step (the error passing close to zero there), not a higher order")
    else:
        # as steady a slope at every step is the method's error with its leading term cancelled on this motion
        # (the declared order is what the method guarantees for every motion, not what every error shows)
        text += (f", and as fast at every step: a steady order {min(slopes):.1f}, so the leading term of the "
                 f"order-{declared} error cancels on this motion and quantity; the declared order is what the "
                 "method guarantees for every motion, a lower bound of what one error shows")
    signed = [p.get("quantity_signed") for p in pts]
    if all(v is not None and v == v for v in signed):
        flips = [f"{a['dt']:.3g} and {b['dt']:.3g} s" for a, b, u, v in zip(pts, pts[1:], signed, signed[1:])
                 if (u > 0) != (v > 0)]
        text += (f" (signed errors {', '.join(f'{v:+.1e}' for v in signed)}"
                 + (f": it changes sign between {'; '.join(flips)})" if flips else ")"))
    if "quantity" in result:
        text += ("; on a contact scene the error is the contact model's (a soft contact's settling and chatter "
                 "differ at every step), which need not follow a power of dt at all")
    return text


def timing_of(p, prefix=""):
    """The ``timing.Timing`` of a point (``prefix="loop_"``: a MuJoCo point's Python loop)."""
    from .timing import Timing

    return Timing(p[f"{prefix}seconds"], p.get(f"{prefix}seconds_max", p[f"{prefix}seconds"]),
                  p.get(f"{prefix}runs", 1))


def spread(p):
    """How a point was timed, for a table: "min 12.3 ms, spread 12.3–14.1 ms over 3 runs" and, for MuJoCo, "(C:
    mj_step nstep; its Python loop: min …)"."""
    from .timing import format_seconds

    text = format_seconds(timing_of(p))
    if p.get("timed") == "C":
        text += f" (C: mj_step × {p['nstep']}; Python loop of the adapter: {format_seconds(timing_of(p, 'loop_'))})"
    return text


def _held_lines(result):
    """What the tuned and out-of-the-box rows are, and MuJoCo's contact time held fixed, for the tables."""
    lines = []
    if result.get("contact_time"):
        lines.append(f"MuJoCo's contact time held at {result['contact_time'] * 1e3:g} ms at every dt (tuned rows; "
                     "the out-of-the-box row uses MuJoCo's own solref 0.02 s)")
    out = [label for label, tuning in result.get("tuning", {}).items() if tuning == "out of the box"]
    if out:
        lines.append(f"out of the box (every setting at the engine's default): {', '.join(out)}")
    return lines


def format_table(result):
    """Plain text: one line per point, then the measured orders beside the declared ones."""
    if "quantity" in result:
        lines = [f"{result['scene']} ({result['duration']:g} s): error of {result['quantity']} against its closed "
                 f"form {result['closed_form']:.9g}, wall time = min of {result['repeats']} runs after a warm-up "
                 "(spread: the slowest; MuJoCo in C, its Python loop beside)",
                 f"{'method':<22} {'dt':>10} {'wall [s]':>10} {'error':>14}  spread"]
        for p in result["points"]:
            err = p["quantity_error"]
            if p.get("diverged"):
                lines.append(f"{p['method']:<22} {p.get('dt') or float('nan'):>10g} {'—':>10} {'diverged':>14}")
                continue
            lines.append(f"{p['method']:<22} {p.get('dt') or float('nan'):>10g} {p['seconds']:>10.4f} "
                         + (f"{err:>14.3e}" if err is not None and err == err else f"{'not seen':>14}")
                         + f"  {spread(p)}")
        lines += _held_lines(result)
        if result.get("exact_left_out"):
            lines.append(result["exact_left_out"])
        lines.append("orders (slope of log error over log dt, dt the step each run took, where the error is not "
                     "round-off):")
        for name, o in result["orders"].items():
            m, note = o["measured"], order_note(result, name)
            lines.append(f"  {name:<22} declared (free flight) {o['declared']}, measured "
                         + (f"{m:.2f}" if m is not None and m == m else "—") + (f": {note}" if note else ""))
        return "\n".join(lines)
    lines = [f"{result['scene']} ({result['duration']:g} s): error against the exact motion, wall time = min of "
             f"{result['repeats']} runs after a warm-up (spread: the slowest; MuJoCo in C, its Python loop beside)",
             f"{'method':<22} {'dt / rtol':>10} {'wall [s]':>10} {'orientation [rad]':>18} {'energy (rel.)':>14}"
             "  spread"]
    for p in result["points"]:
        step = f"{p['dt']:g}" if "dt" in p else f"rtol {p['rtol']:g}" if "rtol" in p else "closed form"
        if p.get("diverged"):
            lines.append(f"{p['method']:<22} {step:>10} {'—':>10} {'diverged (state no longer finite)':>33}")
            continue
        lines.append(f"{p['method']:<22} {step:>10} {p['seconds']:>10.4f} {p['orientation_error']:>18.3e} "
                     f"{p['energy_error']:>14.3e}  {spread(p)}")
    lines += _held_lines(result)
    if any(p.get("error_against") == "referee" for p in result["points"]):
        lines.append("exact: its orientation error against an independent solve of Euler's equations (referee)")
    lines.append("orders (slope of log error over log dt, dt the step each run took, points above the noise floor "
                 f"{NOISE_FLOOR:g} rad):")
    for name, o in result["orders"].items():
        m, note = o["measured"], order_note(result, name)
        lines.append(f"  {name:<22} declared {o['declared']}, measured " + (f"{m:.2f}" if m is not None and m == m else "—")
                     + (f": {note}" if note else ""))
    return "\n".join(lines)


SLOPE_ORDERS = (1, 2, 4)  # the guides drawn: an order-p method's error falls as (wall time)^-p
SLOPE_STYLES = ((0, (1, 1.5)), "-.", (0, (5, 2)))  # dotted, dash-dot, dashed: told apart without colour


def undrawn(result):
    """The methods ``figure`` leaves out: no finite error at any step (diverged, or the quantity never seen)."""
    key = "quantity_error" if "quantity" in result else "orientation_error"
    methods = dict.fromkeys(p["method"] for p in result["points"])
    return [m for m in methods if not any(p["method"] == m and p.get(key) is not None and p[key] == p[key]
                                          for p in result["points"])]


def figure(result):
    """The work-precision diagram: the error against wall time, log–log, one curve per method (its colour from
    ``plots.method_color``, the reference solid with circles, engines dashed with squares; MuJoCo at its C
    time; a thin grey bar from each point to its slowest run shows the spread), and guides of slope −1, −2, −4:
    a method of order p at a step h costs ∝ 1/h and errs ∝ hᵖ, so its points fall along (wall time)^−p. One
    legend right of the axes, an entry per line. A method with no finite error at any step (diverged, or the
    quantity never seen: ``undrawn``) is left out; the caption must say so."""
    from .plots import PLOT_FLOOR, method_color, method_style, outside_legend, plt

    fig, ax = plt.subplots(figsize=(9, 5), layout="constrained")
    methods = list(dict.fromkeys(p["method"] for p in result["points"]))
    key = "quantity_error" if "quantity" in result else "orientation_error"
    drawn, spans = [], []  # spans: (seconds, seconds_max, error, colour) of every point timed more than once
    for name in methods:
        pts = [p for p in result["points"] if p["method"] == name and not p.get("diverged")]
        if not any(p.get(key) is not None and p[key] == p[key] for p in pts):
            continue  # diverged, or never showed the quantity, at every step: nothing to draw, no legend entry
        ref = pts[0]["engine"] == "reference"
        errs = [p.get(key) for p in pts]
        errs = [float("nan") if e is None else max(e, PLOT_FLOOR) for e in errs]
        secs = [p["seconds"] for p in pts]
        label = name + (" (C)" if pts[0].get("timed") == "C" else "")
        ax.loglog(secs, errs, marker="o" if ref else "s", ms=4, color=method_color(name),
                  ls=method_style(name, pts[0]["engine"]), label=label)
        drawn += [(t, e) for t, e in zip(secs, errs) if t == t and e == e and e > PLOT_FLOOR]
        spans += [(p["seconds"], p["seconds_max"], e) for p, e in zip(pts, errs)
                  if p.get("runs", 1) > 1 and p.get("seconds_max", 0) > p["seconds"] and e == e]
    if spans:  # one grey artist for all spreads (one legend entry): a bar from the fastest run to the slowest
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection([[(a, e), (b, e)] for a, b, e in spans], colors="0.5", lw=0.9,
                                         label="spread: fastest to slowest run"))
    if drawn:  # the guides, in the bottom left (fast and accurate: where few points are), over one decade of wall
        # time from the fastest point down to the smallest error, each labelled at its end
        t, e = np.array(drawn).T
        t0, top = float(t.min()), float(e.max())
        start = min(float(e.min()) * 10.0 ** max(SLOPE_ORDERS), top)  # the steepest ends at the smallest error
        span = np.array([t0, t0 * 10.0])
        for order, ls in zip(SLOPE_ORDERS, SLOPE_STYLES):
            guide = start * (span / t0) ** -order
            ax.loglog(span, guide, color="0.45", ls=ls, lw=1.0, label=f"guide: slope −{order} (order {order})")
            ax.annotate(f"−{order}", (span[1], guide[1]), xytext=(3, 0), textcoords="offset points", fontsize=7,
                        color="0.35", va="center")
        ax.set_ylim(max(min(float(e.min()), start / 10.0 ** max(SLOPE_ORDERS)) / 10.0, PLOT_FLOOR), top * 10.0)
    ax.set_xlabel("wall time [s] (min of repeats; MuJoCo: mj_step in C)")
    ax.set_ylabel(f"error of {result['quantity']} against its closed form" if "quantity" in result
                  else "max orientation error against exact [rad]"
                  + ("\n(exact's own: against the referee)" if any(p.get("error_against") == "referee"
                                                                   for p in result["points"]) else ""))
    ax.set_title(f"{result['scene']}: what accuracy costs in time")
    outside_legend(fig, ax)
    return fig
