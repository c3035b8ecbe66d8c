"""Report section "work-precision": what accuracy costs in time, every method of ours beside the engines.

    sweeps     ``validation.sweep`` on the tennis racket, the stable spin, the spinning projectile, the bouncing
               ball and the incline: one log–log diagram per scene (error against wall time), its measured
               orders, and a paragraph saying what it shows
    race       ``validation.race``: who reaches 1e-6 rad first on the torque-free scenes (MuJoCo in its C rollout)
    growth     ``validation.bench.free_growth``: µs per step for N free boxes beside ``mj_step``, the exponent
    resting    ``validation.bench.resting_growth``: N spheres resting on a plane beside MuJoCo tuned and out of the box
    effects    ``validation.bench.effect_costs``: the same bodies with and without each effect

Timings are wall-clock on the machine that made the report (the section says which: ``timing.machine``, also in
``results.json``); each is the minimum of several runs with its spread (``timing.timed_runs``), and MuJoCo is
timed in C (``sweep.MujocoCRun``: ``mj_step(m, d, nstep)``; the race: ``mujoco.rollout``). The ratios,
measured side by side in one run, are what carries over to another machine.

Every timing table says what was simulated (duration, steps, dt; a sweep point's dt is the step its run took,
``sweep.step_taken``, named so by ``_where``, and its order is fitted against it) and with which engine settings
(``engine_settings``: read from the compiled model's session; the race's from its own sessions; the bench's from
``_bench_settings``).
``race_and_sweep`` says, from their numbers, why the race and a sweep may name different MuJoCo steps on one
scene: they try different steps, with the same error measure and the same C step (both timings per step given).
The bench tables show their spread where ``validation.bench`` records it (``us_per_step_max``), else say it
does not.
"""

from __future__ import annotations

import inspect
import math

import numpy as np

from reference.integrators import INTEGRATORS

from .. import bench, builtin, race, sweep, timing
from ..engines.mujoco_adapter import CONTACT_STEPS
from .common import Figure, Section, md_table

KEY = "work-precision"
TITLE = "What accuracy costs in time"  # the heading; links use heading_anchor(TITLE)

SWEEP_SCENES = ("tennis-racket", "major-axis-spin", "spinning-projectile", "bouncing-ball-05", "incline-slide")
SWEEP_REPEATS = 2  # timed runs per point after the warm-up, as ``rigid sweep`` takes them (MuJoCo's C runs: 5)
# s: a point whose run takes at most this is the minimum of at least two timed runs, with the spread; a longer one
# is timed once, its only run the figure (the report's one rule, ``timing.ONCE_ABOVE``)
SWEEP_ONCE_ABOVE = timing.ONCE_ABOVE
# s: the timed runs of a point stop once they would pass this (``timing.timed_runs``: no further run once the runs
# so far and one more of the fastest would pass it): twice SWEEP_ONCE_ABOVE gives a run of at most that a second
SWEEP_BUDGET = 2 * SWEEP_ONCE_ABOVE
# On contact scenes the error is that of an event (an apex, an acceleration), the same for every 4th-order
# method: the report sweeps one of each kind there (``rigid sweep`` takes them all).
CONTACT_METHODS = ("symplectic_euler", "rk4")
# The racket's 20 s at N = 1 are numpy's per-call overhead many times over: the report sweeps the lecture's rk4
# beside rk4_body, the Euler methods and splitting there (rkmk4 is swept on the other two free scenes).
# The stable spin's 10 s likewise: rk4_body and rkmk4 (18 and 15 s of its 62 s in the report's run of 25 December
# 2026, warm-ups included) are swept on the racket (rk4_body) and the projectile (both), so the report leaves them
# out there.
METHODS = {"tennis-racket": ("euler", "symplectic_euler", "rk4", "rk4_body", "splitting"),
           "major-axis-spin": ("euler", "symplectic_euler", "rk4", "splitting")}
# Why the report leaves a fixed-step integrator out of a scene's sweep (METHODS).
WHY_LEFT_OUT = {"tennis-racket": "to keep the section within the report's time budget: the racket's 20 s at N = 1 "
                                 "are numpy's per-call overhead many times over",
                "major-axis-spin": "to keep the section within the report's time budget (rk4_body is swept on "
                                   "the racket, both on the projectile)"}


def swept_methods(scene):
    """The reference integrators the report sweeps over dt on ``scene``: CONTACT_METHODS with contact, METHODS'
    list where it has one, else every fixed-step integrator."""
    if "contact" in scene.effects:
        return CONTACT_METHODS
    return METHODS.get(scene.name) or tuple(name for name, it in INTEGRATORS.items() if it.fixed_step)


def steps_sentence(scenes):
    """The steps the sweeps run, as the runs take them (``sweep.sweep_steps``): the factors of
    ``sweep.STEP_FACTORS`` × the scene's dt, each output interval split into the fewest equal steps no longer than
    that, so "4 ms" on a 10 ms interval is run, labelled and fitted as 3.33 ms."""
    groups = {}
    for scene in scenes:
        key = (scene.dt, scene.output_dt, tuple(float(f"{h:.9g}") for h in sweep.sweep_steps(scene)))  # ulps apart
        groups.setdefault(key, []).append(scene.name)
    factors = ", ".join(f"{f:g}" for f in sweep.STEP_FACTORS)
    parts = []
    for (dt, output_dt, steps), names in groups.items():
        ms = ", ".join(f"{h * 1e3:.3g}" for h in steps)
        asked = [f * dt for f in sweep.STEP_FACTORS]
        off = [(a, h) for a, h in zip(asked, steps) if not math.isclose(a, h, rel_tol=1e-9)]
        why = "; ".join(f"{a * 1e3:g} ms does not divide the {output_dt * 1e3:g} ms output interval, so each interval "
                        f"is {round(output_dt / h)} steps of {h * 1e3:.3g} ms" for a, h in off)
        parts.append(f"{ms} ms" + (f" on {', '.join(names)}" if len(groups) > 1 else "")
                     + f" ({factors} × the scene's {dt * 1e3:g} ms step as the runs take it"
                     + (f": {why}, in our runs and the engines' alike" if why else "") + ")")
    return ("The fixed-step points run at steps of " + "; ".join(parts) + ": every point is labelled, and every "
            "order fitted, at the step it took")


def swept_sentence(scenes):
    """The section's first sentence: which reference integrators run at the sweep's steps on which scenes, and why
    any fixed-step one is left out (from ``swept_methods``)."""
    every = tuple(name for name, it in INTEGRATORS.items() if it.fixed_step)
    groups = {}
    for scene in scenes:
        groups.setdefault(swept_methods(scene), []).append(scene)
    parts = []
    for methods, group in groups.items():
        names = ", ".join(s.name for s in group)
        if methods == every:
            parts.append(f"on {names} every one ({', '.join(methods)})")
        elif all("contact" in s.effects for s in group):
            parts.append(f"on the contact scenes ({names}) {' and '.join(methods)} only, one of each order: there "
                         "the error is that of an event, the same for every fourth-order method")
        else:
            out = [m for m in every if m not in methods]
            why = "; ".join(WHY_LEFT_OUT[s.name] for s in group if s.name in WHY_LEFT_OUT)
            parts.append(f"on {names} all but {' and '.join(out)} ({', '.join(methods)}"
                         + (f"; {' and '.join(out)} {'are' if len(out) > 1 else 'is'} left out {why}" if why else "")
                         + ")")
    return ("The reference's fixed-step integrators run at the sweep's steps (below): "
            + "; ".join(parts) + " (`rigid sweep SCENE` runs every one on every scene)")


# In free flight tuned pybullet's step (no damping, no velocity clamp) is MuJoCo's semi-implicit Euler to the digit
# (the sweeps show it, and the engines section), and pybullet out of the box adds its damping 0.04, an error of the
# model that no step removes: the report sweeps pybullet where it differs from MuJoCo, on the contact scenes.
FREE_FLIGHT_ENGINES = ("mujoco",)
TARGET = race.RACE_TARGET
RACE_SCENES = race.RACE_SCENES
GROWTH_COUNTS = (100, 1000)  # the exponent is the slope between the two; rigid bench --only growth fits 100 … 10000
GROWTH_REPEATS = 2
RESTING_COUNTS = (10, 100, 1000)
EFFECT_BODIES = 10


def _error_key(result):
    return "quantity_error" if "quantity" in result else "orientation_error"


def _fastest(points, key, target, engine=None):
    ok = [p for p in points if p.get(key) is not None and not p.get("diverged") and p[key] <= target
          and (engine is None or (p["engine"] == "reference") == (engine == "reference"))]
    return min(ok, key=lambda p: p["seconds"]) if ok else None


def _where(p, duration=None):
    """"dt = 0.002" (a sweep's dt is the step the run took, ``sweep.step_taken``: "dt = 0.00333"), or for a point
    whose steps are not all of its dt, "dt = 0.004: 6000 steps of 3.33 ms"; "rtol = 1e-08"; "closed form"."""
    if not p.get("dt"):
        return f"rtol = {p['rtol']:g}" if p.get("rtol") else "closed form"
    where = f"dt = {p['dt']:.3g}"
    if duration and p.get("nstep"):
        h = duration / p["nstep"]
        if not math.isclose(h, p["dt"], rel_tol=1e-9):
            where += f": {p['nstep']} steps of {h * 1e3:.3g} ms"
    return where


# MuJoCo's settings that act in a sweep, in this order (the rest of the session's record: gravity, damping, the
# mapping's own numbers, is the scene's)
SETTING_KEYS = ("integrator", "contact", "cone", "condim", "solref", "solimp", "contact_time", "contact_time_from",
                "impratio", "solver", "iterations", "tolerance", "noslip_iterations")


def mujoco_settings(session):
    """The settings of ``SETTING_KEYS`` a compiled MuJoCo model runs with, from its session's record."""
    return {k: session.settings[k] for k in SETTING_KEYS if session.settings.get(k) is not None}


def engine_settings(scene, engines):
    """{configuration: {setting: value}}: what each MuJoCo configuration of the sweep of ``scene`` ran with, read
    from the compiled model's session at the scene's step (``sweep.MujocoCRun``: the options the sweep passes,
    the contact time held); pybullet's configurations by the options the sweep passes them."""
    out = {}
    for config, options, _ in sweep.engine_configurations(scene, engines):
        if config.engine == "mujoco":
            out[config.label] = mujoco_settings(sweep.MujocoCRun(scene, scene.dt, **options).session)
        else:
            out[config.label] = {"bodies": options.get("bodies", "multibody"), **options.get("settings", {})}
    return out


def _bench_settings(scene, options):
    """What ``validation.bench`` runs MuJoCo with on ``scene``, read from the session it compiles
    (``bench._MujocoSteps``): at the scene's dt with ``options``, an integrator name (every other setting at the
    adapter's default) or the adapter's options (``bench.MUJOCO_OUT_OF_THE_BOX``)."""
    session = bench._MujocoSteps(scene, options, 1).session
    return ", ".join(f"{k}={_value(v)}" for k, v in mujoco_settings(session).items())


def race_left_out(rows):
    """Why the race has no out-of-the-box row and no pybullet row, one sentence from its own points."""
    euler = [p["orientation_error"] for r in rows for p in r.get("points", [])
             if p.get("method") == "mujoco euler" and p.get("orientation_error") is not None]
    best = f" (MuJoCo's Euler's smallest error in the race: {min(euler):.1e} rad)" if euler else ""
    return ("The race has no out-of-the-box row, as in free flight MuJoCo out of the box is `mujoco euler` bit for "
            "bit (its settings act on contacts only), which the race already runs, and no pybullet row, as tuned "
            "pybullet steps as that same first-order Euler in free flight, which is nowhere near "
            f"{TARGET:g} rad at the race's steps{best}, and pybullet out of the box adds a damping of 0.04 that no "
            "step removes.")


def _value(v):
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    return f"{v:g}" if isinstance(v, float) else str(v)


def _settings_table(settings):
    """The engine configurations' settings, one row each."""
    if not settings:
        return []
    rows = [[label, ", ".join(f"{k}={_value(v)}" for k, v in values.items()) or "the adapter's defaults"]
            for label, values in settings.items()]
    return ["Each engine configuration's settings at the scene's step (how they are read: \"How each side is "
            "timed\" above):", "",
            *md_table(["configuration", "settings"], rows), ""]


def _time(p):
    """A point's time for the prose: "min 12.3 ms, spread 12.3–14.1 ms over 3 runs", MuJoCo's marked as C."""
    return timing.format_seconds(sweep.timing_of(p)) + (", in C" if p.get("timed") == "C" else "")


def _timing_table(result):
    """MuJoCo's points at the scene's own step: the C run (the diagram's time) beside the adapter's Python loop."""
    pts = [p for p in result["points"] if p.get("timed") == "C" and p.get("dt") == min(result["dts"])]
    if not pts:
        return []
    duration = result.get("duration")
    rows = [[p["method"], f"{p['dt']:g}", f"{p['nstep']}", "—" if duration is None else f"{duration:g}",
             timing.format_seconds(sweep.timing_of(p)), timing.format_seconds(sweep.timing_of(p, "loop_")),
             f"{p['loop_seconds'] / p['seconds']:.0f}×"]
            for p in pts]
    return ["MuJoCo at the scene's step, **C** beside the **Python loop** of the adapter (the two are described "
            "under \"How each side is timed\" above):", "",
            *md_table(["configuration", "dt [s]", "steps", "simulated [s]", "C: mj_step × nstep",
                       "Python loop of the adapter", "loop / C"], rows), ""]


# The error a "fastest within" names its winner at: in free flight the race's 1e-6 rad (``TARGET``), so that the
# sweep's fastest and the race's entry (below) answer one question; on a contact scene the same 1e-6, relative of
# the closed form (its quantity has a unit of its own: m, s, m/s²), and of one unit where the closed form is
# smaller (a drift at rest has the closed form 0, where a relative target would ask for an exact zero)
CONTACT_TARGET = 1e-6


def target(result):
    """(error, the words that say it and why) a sweep's "fastest of ours within …" is measured at."""
    if "quantity" not in result:
        return TARGET, f"{TARGET:g} rad of the exact motion (the race's target, so that the two compare)"
    unit = result["quantity"].split("[")[-1].rstrip("]") if "[" in result["quantity"] else ""
    cf = abs(result["closed_form"])
    if cf >= 1.0:
        return CONTACT_TARGET * cf, (f"{CONTACT_TARGET:g} relative of the closed form ({CONTACT_TARGET * cf:.2g} "
                                     f"{unit}: the free-flight sweeps' {CONTACT_TARGET:g}, relative for a quantity "
                                     "with a unit of its own)").replace(" :", ":")
    return CONTACT_TARGET, (f"{CONTACT_TARGET:g} {unit} ({CONTACT_TARGET:g} of the closed form or of 1 "
                            f"{unit or 'unit'}, whichever is larger, so that a closed form near 0 does not ask for an "
                            f"exact zero; the closed form is {cf:.3g} {unit})").replace("  ", " ").replace(" )", ")")


def _paragraph(result):
    """What the diagram shows, from its own numbers."""
    key = _error_key(result)
    pts = result["points"]
    if "quantity" in result:
        what = f"the error of {result['quantity'].replace('_', ' ')} against its closed form {result['closed_form']:.9g}"
    else:
        what = "the largest orientation error against the exact motion"
    goal, said = target(result)
    ours, theirs = _fastest(pts, key, goal, "reference"), _fastest(pts, key, goal, "engine")
    text = [f"Each point is one method at one step: its wall time (x) and {what} (y)."]
    if ours:
        duration = result.get("duration")
        text.append(f"The fastest of ours within {said} is {ours['method']} ({_where(ours, duration)}, "
                    f"{_time(ours)})")
        text.append(f"and of the engines {theirs['method']} ({_where(theirs, duration)}, {_time(theirs)})." if theirs
                    else "and no engine configuration reaches it at the steps swept.")
    runs = _runs_sentence(pts)
    if runs:
        text.append(runs)
    diverged = sorted({p["method"] for p in pts if p.get("diverged")})
    if diverged:
        text.append(f"{', '.join(diverged)} diverged at the coarsest step (state no longer finite): left out.")
    orders = [f"{m} {o['measured']:.2f} (declared {o['declared']}"
              + (f"; {'short of' if o['measured'] < o['declared'] else 'well above'} it: "
                 f"{sweep.order_note(result, m)})" if sweep.order_note(result, m) else ")")
              for m, o in result["orders"].items() if o["measured"] is not None and o["measured"] == o["measured"]]
    flat = [m for m, o in result["orders"].items() if (o["measured"] is None or o["measured"] != o["measured"])
            and m not in sweep.undrawn(result)]
    if orders:
        text.append("Measured orders: " + "; ".join(orders) + ".")
    if flat:
        text.append(f"No order for {', '.join(flat)}: the error does not fall with every smaller step there "
                    "(a round-off floor, or an error set by an event rather than the step).")
    left_out = [m for m in sweep.undrawn(result) if m not in diverged]
    if left_out:
        text.append(f"{', '.join(left_out)} never showed {result.get('quantity', 'the quantity').replace('_', ' ')} "
                    "at any step (no bounce clear of the plane, or no such event): not drawn.")
    if result.get("contact_time"):  # why it is held: said once, in the section's first paragraph
        text.append(f"MuJoCo's tuned rows: τ = {result['contact_time'] * 1e3:g} ms at every step (held, as the "
                    "section's first paragraph says).")
    return " ".join(text)


def _runs_sentence(points):
    """How the points were timed, plainly: each the minimum of its runs with the spread, and those timed once named
    (over SWEEP_ONCE_ABOVE s a run: their only run is the figure); "" where no point records its runs."""
    timed = [p for p in points if not p.get("diverged") and p.get("runs")]
    repeated, once = [p for p in timed if p["runs"] > 1], [p for p in timed if p["runs"] == 1]
    long = all(p["seconds"] > SWEEP_ONCE_ABOVE for p in once)  # the rule held: only runs over it timed once
    which = "Every point" if not once else f"Every point of at most {SWEEP_ONCE_ABOVE:g} s a run" if long \
        else "Every other point"
    text = []
    if repeated:
        text.append(f"{which} is the minimum of at least {min(p['runs'] for p in repeated)} timed runs, with the "
                    f"spread to the slowest (a run over {timing.LONG_RUN:g} s counts its first, cold run as one of "
                    "them)")
    if once:
        names = ", ".join(f"{p['method']} at {_where(p)}" for p in once)
        text.append(f"{len(once)} point(s) ({names}) "
                    + (f"take longer than {SWEEP_ONCE_ABOVE:g} s a run and " if long else "")
                    + "were timed once: that one run is the figure, with no spread")
    return "; ".join(text) + "." if text else ""


def _growth_table(result, per_body=False, dt=None):
    """µs per step (per body-step) of each method at each N, its ratio to MuJoCo, the slowest round beside the
    minimum where ``validation.bench`` records it (``us_per_step_max``), and a last row of the steps each N ran
    (and the time they simulate, ``dt`` given)."""
    counts = result["counts"]
    head = ["method"] + [f"N = {n}" for n in counts] + ["exponent of the step's cost (N ≥ 100)" if per_body
                                                        else "exponent (N ≥ 100)"]
    digits = 2 if per_body else 1
    slowest = result.get("us_per_step_max", {})
    rows = []
    for label, values in result["us_per_step"].items():
        top = slowest.get(label, [None] * len(values))
        cells = [f"{(v / n if per_body else v):.{digits}f}"
                 + ("" if m is None else f"–{(m / n if per_body else m):.{digits}f}") + f" ({r:.2f}×)"
                 for n, v, m, r in zip(counts, values, top, result["ratio"][label])]
        e = result["exponent"][label]
        rows.append([label] + cells + ["—" if e != e else f"{e:.2f}"])
    if result.get("steps"):
        rows.append(["steps timed" + (" (simulated)" if dt else "")]
                    + [f"{k}" + (f" ({k * dt:g} s)" if dt else "") for k in result["steps"]] + [""])
    return "\n".join(md_table(head, rows))


# N: the exponent is fitted over the counts from here up (``bench.fitted_exponent``'s ``low``, read, not copied)
GROWTH_FROM = inspect.signature(bench.fitted_exponent).parameters["low"].default


def growth_exponent_sentence(result):
    """What the growth table's exponent is, from the counts ``result`` ran: between two counts from ``GROWTH_FROM``
    up, the slope of log cost over log N between them; over more, the least-squares slope; and what
    ``rigid bench --only growth`` runs (``bench.GROWTH_COUNTS``) and fits over."""
    ran = [n for n in result["counts"] if n >= GROWTH_FROM]
    bench_fit = [n for n in bench.GROWTH_COUNTS if n >= GROWTH_FROM]
    bench_runs = (f"`rigid bench --only growth` runs N = {', '.join(map(str, bench.GROWTH_COUNTS))} and fits it by "
                  f"least squares over N = {', '.join(map(str, bench_fit))}")
    if len(ran) == 2:
        what = (f"the slope of log cost over log N between N = {ran[0]} and {ran[1]}, the two counts from "
                f"{GROWTH_FROM} up that ran here: two points, not a least-squares fit")
    elif len(ran) > 2:
        what = (f"the least-squares slope of log cost over log N over N = {', '.join(map(str, ran))}, the counts "
                f"from {GROWTH_FROM} up run here")
    else:
        what = f"not measured here (—): fewer than two counts from {GROWTH_FROM} up ran"
    return f"The exponent is {what}" + ("" if ran == bench_fit else f"; {bench_runs}") + "."


def _spread_note(*results):
    """What a bench table says of its spread: min–slowest round where ``validation.bench`` records it (a
    ``us_per_step_max`` beside each ``us_per_step``), else that it does not."""
    if results and all(r.get("us_per_step_max") for r in results):
        return "each cell is the minimum–slowest of those rounds"
    return ("`validation.bench` does not record the spread of those rounds: each cell is their minimum (the machine "
            "and its load are named at the top of this section)")


def race_and_sweep(sweeps, rows):
    """Where the race's MuJoCo entry and the sweep's fastest MuJoCo point within the target name different steps,
    why, from their own numbers: the steps each tries, the same error measure (said once), and both C timings per
    step."""
    text, differ = [], []
    for r in rows:
        result, theirs = sweeps.get(r["scene"]), r.get("mujoco")
        if result is None or theirs is None:
            continue
        best = _fastest(result["points"], "orientation_error", TARGET, "engine")
        rollout = race.per_step_us(theirs)
        mj_step = race.per_step_us({"seconds": theirs.get("mj_step_seconds"), "nstep": theirs.get("mj_step_nstep")})
        clocks = ""
        if rollout is not None and mj_step is not None:
            clocks = (f" In C, on the race's model at its step: `mujoco.rollout` {rollout:.2f} µs per step, "
                      f"`mj_step(m, d, nstep)` (the sweep's call) {mj_step:.2f} µs, in the same run")
            if best is not None and best.get("nstep"):
                clocks += (f"; the sweep's point, timed earlier in the section: "
                           f"{best['seconds'] / best['nstep'] * 1e6:.2f} µs per step")
            clocks += "."
        race_where = f"{theirs['method']} at dt = {theirs['dt']:g} ({theirs.get('nstep', '?')} steps)"
        if best is None:
            text.append(f"On {r['scene']} no engine point of the sweep reaches {TARGET:g} rad at the steps it tries; "
                        f"the race's {race_where} does, at a step the sweep does not try.{clocks}")
            continue
        if best["method"] == theirs["method"] and best.get("nstep") == theirs.get("nstep"):
            text.append(f"On {r['scene']} the sweep and the race agree: {race_where}.{clocks}")
            continue
        differ.append((r, result))
        text.append(f"On {r['scene']} the sweep's fastest MuJoCo point within {TARGET:g} rad is {best['method']} "
                    f"({_where(best, result.get('duration'))}), the race's {race_where}.{clocks}")
    if differ:  # why they differ, once: the steps each tries
        r, result = differ[0]
        out_ms = r.get("output_dt", 0.0) * 1e3
        factors = ", ".join(f"{f:g}" for f in sweep.STEP_FACTORS)
        taken = ", ".join(f"{dt * 1e3:.3g}" for dt in result["dts"])
        text.append(f"They name different steps because the race halves the {out_ms:g} ms output interval ({out_ms:g}, "
                    f"{out_ms / 2:g}, {out_ms / 4:g} ms, …) and the sweep asks {factors} × the scene's dt and splits "
                    f"each output interval into the fewest equal steps no longer than that ({taken} ms): neither tries "
                    "the other's winning step. The error is the same measure in both (the largest orientation angle "
                    "against `exact` over the output samples), and both time MuJoCo in C.")
    return " ".join(text)



CAPTION = {  # what to look at in each diagram
    "tennis-racket": "which methods reach small errors at all near the separatrix (the racket amplifies every "
                     "error: the Euler methods stay near the ceiling π), and how steeply the others fall against "
                     "the slope guides",
    "major-axis-spin": "the slope of each line against the guides: the fourth-order methods near −4, the Euler "
                       "methods far shallower; and where MuJoCo's C step sits in time beside ours at equal error",
    "spinning-projectile": "the same slopes as on the stable spin, and the gap in time between MuJoCo in C and "
                           "our numpy steps at equal error",
    "bouncing-ball-05": "how the error of the first apex is set by the method's kind, not the step: exact and rk4 "
                        "at round-off (the apex is a root between parabolas), symplectic Euler falling at first "
                        "order, the engines at their contact models' error: MuJoCo's tuned rows fall from the "
                        "coarsest step (where the held contact gets the fewest steps) toward their model's own, "
                        "pybullet's do not fall with the step",
    "incline-slide": "the error of the acceleration: every method of ours at round-off whatever the step, the "
                     "engines' set by their contact models rather than the step",
}


def _why_undrawn(result, method):
    """Why ``sweep.figure`` leaves ``method`` out: every point diverged, or the quantity never showed."""
    pts = [p for p in result["points"] if p["method"] == method]
    return "diverged" if all(p.get("diverged") for p in pts) else \
        f"never showed {result.get('quantity', 'its error').split(' [')[0]}"


def _engine_span(result):
    """The engines' smallest and largest error at the scene's own step, for a contact caption ("" if none)."""
    errs = [p["quantity_error"] for p in result["points"] if p["engine"] != "reference"
            and p.get("dt") == min(result["dts"]) and p.get("quantity_error") == p.get("quantity_error")
            and p.get("quantity_error") is not None]
    unit = result["quantity"].split("[")[-1].rstrip("]") if "[" in result["quantity"] else ""
    return f" (the engines at the scene's own step: {min(errs):.1e} to {max(errs):.1e} {unit} off)" if errs else ""


def section(progress):
    here = timing.machine()
    md = [
        swept_sentence([builtin.resolve(name) for name in SWEEP_SCENES]) + "; `adaptive` runs "
        "over rtol, `exact` once; every MuJoCo and pybullet configuration of `rigid compare` at the same steps. "
        + steps_sentence([builtin.resolve(name) for name in SWEEP_SCENES]) + ". "
        f"Each point's wall time is the minimum of {SWEEP_REPEATS} timed runs after an untimed warm-up "
        f"(a run over {timing.LONG_RUN:g} s counts its first, cold run as one of the {SWEEP_REPEATS}, and a point "
        f"whose run takes over {SWEEP_ONCE_ABOVE:g} s is timed once, that run its figure), drawn with a thin bar "
        "to its slowest run (the spread; `rigid sweep SCENE` and results.json give every point's runs and spread); "
        "its error is measured against the exact motion "
        "or the scene's closed form; in free flight `exact` is a point too, its error against an independent "
        "solve of Euler's equations (`validation.referee`), as the race measures it. On a contact scene the error "
        "is that of one event-driven quantity (an apex, an acceleration), so its orders are those of the event's "
        "location, not of free flight, and the engines' errors include their contact models' own. "
        "In free flight tuned pybullet (no damping, no velocity clamp) steps as MuJoCo's Euler to the digit, "
        "and pybullet out of the box adds its default damping 0.04, an error of the model that no step removes "
        "(its 100 m/s and 100 rad/s clamp on base velocities too, for a faster body), so pybullet is swept on the "
        "contact scenes only (`rigid sweep` runs both everywhere). Each engine's out-of-the-box row "
        "(\"mujoco defaults\", \"pybullet defaults\": every setting at the engine's own default) runs beside "
        "its tuned ones on the contact scenes; in free flight \"mujoco defaults\" is \"mujoco euler\" bit for "
        "bit (its settings act on contacts only), so it is not repeated there. **MuJoCo's contact time is held.** "
        f"Its tuned rows hold the contact time τ fixed in seconds over the sweep ({CONTACT_STEPS} × the scene's own "
        f"dt, the contact of `rigid compare` at that step), not at the adapter's default {CONTACT_STEPS} dt per "
        "point, which would change the contact's stiffness with every point: every point of a line is the same "
        "contact model (the out-of-the-box row keeps MuJoCo's own solref).",
        "",
        "**How each side is timed.** Ours: the whole `reference.simulate` call (scene to trajectory). MuJoCo: "
        f"**C** is `mujoco.mj_step(m, d, nstep)` on the compiled model over the same steps, no state read (at least "
        f"{sweep.C_REPEATS} runs, compilation excluded): the diagrams' time. Its errors come from the adapter's "
        "session (`validation.engines.run`), the **Python loop**: one `mj_step` per step from Python, every output "
        "state read and converted, timed too (once: it is context; the C run ends in the same state, bit for bit), "
        "and shown beside the C time in a table under each diagram. pybullet has no multi-step call: each step is "
        "one `stepSimulation` (C) from Python, so its times include that loop. The settings table under each "
        "diagram gives each engine configuration's settings at the scene's step: MuJoCo's as its compiled model "
        "ran them, from the session the sweep times; pybullet's the options the sweep passes, every other setting "
        "as `rigid compare` sets it (listed in the section \"Contact scenes in MuJoCo and pybullet\"). Diagrams go "
        "down and to the left: more accuracy for less time.",
        "",
        timing.machine_line(here),
        "",
    ]
    figures, data = [], {"sweeps": {}, "machine": here}
    for name in SWEEP_SCENES:
        scene = builtin.resolve(name)
        methods = swept_methods(scene)
        engines = ("mujoco", "pybullet") if "contact" in scene.effects else FREE_FLIGHT_ENGINES
        result = sweep.sweep(scene, engines=engines, repeats=SWEEP_REPEATS, methods=methods, budget=SWEEP_BUDGET,
                             progress=lambda m: progress(f"work-precision: {m}"))
        result["settings"] = engine_settings(scene, engines) if "mujoco" in engines else {}
        data["sweeps"][name] = result
        look = CAPTION.get(name, "where each method's points fall against the slope guides") \
            + (_engine_span(result) if "quantity" in result else "")
        left_out = sweep.undrawn(result)
        skipped = [] if "contact" in scene.effects else [m for m, it in INTEGRATORS.items()
                                                         if it.fixed_step and m not in methods]
        figures.append(Figure(f"work-precision-{name}", sweep.figure(result),
                              f"{name} ({scene.duration:g} s, the whole run): look at {look}. Grey guides of slope "
                              "−1, −2, −4: an order-p method's points fall along (wall time)^−p. MuJoCo at its "
                              "C time"
                              + ("; exact's point is its error against the independent referee"
                                 if any(p.get("error_against") == "referee" for p in result["points"]) else "")
                              + (f", its tuned rows with the contact time held at {result['contact_time'] * 1e3:g} ms"
                                 if result.get("contact_time") else "")
                              + (". Not drawn, no finite error at any step: " + ", ".join(
                                  f"{m} ({_why_undrawn(result, m)})" for m in left_out) if left_out else "")
                              + (f". Not swept here: {', '.join(skipped)} (the section's first paragraph says why)"
                                 if skipped else "")
                              + f". Remake: `rigid sweep {name} --out DIR`."))
        md += [f"### {name}", "", f"{{figure:work-precision-{name}}}", "", _paragraph(result), "",
               *_timing_table(result), *_settings_table(result["settings"]),
               f"Remake: `rigid sweep {name} --out DIR` (JSON, CSV and this diagram).", ""]

    progress("work-precision: the accuracy race")
    rows = race.race(names=RACE_SCENES, progress=lambda m: progress(f"work-precision: {m}"))
    data["race"] = rows
    md += ["### The accuracy race", "",
           f"What it is: on each torque-free built-in scene, {race.framing(rows)}. "
           "Ours is the whole `reference.simulate` call; MuJoCo's is its C rollout "
           "(`mujoco.rollout`) from a compiled model, compilation excluded. Each method's step is halved from the "
           "output interval until it reaches the target or costs more than the best so far. `exact`'s own error "
           "is measured against an independent solve of Euler's equations (`validation.referee`). Each time is the "
           f"minimum of {race.RACE_REPEATS} runs after a warm-up, with the spread; the ratio is of the minima. "
           f"MuJoCo's settings: {_race_settings(rows)}. {race_left_out(rows)}", ""]
    md += (md_table(["scene", "simulated [s]", "ours", "MuJoCo", "ours / MuJoCo"],
                       [[r["scene"], f"{r['duration']:g}", race._entry(r["ours"]), race._entry(r["mujoco"]),
                         "—" if r["ratio"] != r["ratio"] else f"{r['ratio']:.2f}×"] for r in rows]))
    md += ["", "**The race and the sweep.** " + (race_and_sweep(data["sweeps"], rows) or
                                                   "No scene is both raced and swept."), "",
           "Remake: `rigid bench --only race`.", ""]

    progress("work-precision: free bodies beside mj_step")
    growth = bench.free_growth(counts=GROWTH_COUNTS, repeats=GROWTH_REPEATS,
                               progress=lambda m: progress(f"work-precision: {m}"))
    data["growth"] = growth
    md += ["### What a step costs, beside MuJoCo", "",
           "µs per step for N free boxes under gravity (dt = 1e-3, no contact), and in brackets the ratio to "
           "MuJoCo's `mj_step` (Euler) on the same bodies, timed in interleaved rounds of the same run. MuJoCo is "
           "timed in C here and in the next table: one `mujoco.mj_step(m, d, nstep)` call per timed run on the "
           "compiled model, no state read (compilation excluded, as our model's building is). For few "
           "bodies numpy's per-call overhead dominates ours; from a thousand bodies on the vectorised steps meet "
           f"MuJoCo's. {growth_exponent_sentence(growth)} Each figure in this and the next two tables is the "
           "minimum "
           f"of interleaved rounds ({GROWTH_REPEATS} here, {bench.GROWTH_REPEATS} for resting contact and the effects) "
           "(`timing.interleaved_runs`: every run in turn, so a slow spell of the machine hits all alike); "
           f"{_spread_note(growth)}. MuJoCo here: {_bench_settings(bench.boxes_scene(1), 'euler')} (and RK4; "
           "MuJoCo out of the box would be `mujoco euler` bit for bit here, its settings acting on contacts "
           "only). The "
           "last row gives the steps each N was timed over and the time they simulate.", "",
           _growth_table(growth, dt=bench.boxes_scene(1).dt), "", "Remake: `rigid bench --only growth`.", ""]

    progress("work-precision: resting spheres and cubes beside MuJoCo")
    resting = bench.resting_growth(counts=RESTING_COUNTS, progress=lambda m: progress(f"work-precision: {m}"))
    cubes = bench.resting_growth(counts=RESTING_COUNTS, progress=lambda m: progress(f"work-precision: cubes, {m}"),
                                 shape="box")
    data["resting"], data["resting_boxes"] = resting, cubes
    md += ["### Resting contact, beside MuJoCo", "",
           f"µs per body-step (the step's time over N) for N spheres resting on a plane (contact declared, every "
           f"sphere touching it), and for N cubes resting flat on it (four corners each), at dt = "
           f"{bench.resting_scene(1).dt:g} s, symplectic Euler beside MuJoCo's Euler on the same bodies, tuned "
           "(\"mujoco euler\": the adapter's contact, as `rigid compare` runs it) and out of the box (\"mujoco "
           "defaults\": MuJoCo's own solref, solimp, cone and tolerance), each timed in C as above; the ratios are "
           "to the tuned row. The exponent is that of the whole step's cost in N, as in the table above (one more "
           "than the slope of the per-body cells): 1 is linear in N. The last row gives the steps each N was "
           "timed over and the time they simulate. The contact stages work on all contacts at once: the broad "
           "phase picks a uniform grid or the sweep, whichever has fewer candidates; sphere–plane and "
           "polyhedron–plane contacts are found in one call each; the resting problem splits into islands (bodies joined through moving bodies), "
           "one-contact islands in closed form and islands of one shape as one stack. What is left is numpy's "
           "per-call cost (it dominates for few bodies) and, for cubes, the least-squares solve of each "
           "four-corner island (see docs/performance.md).", "",
           f"MuJoCo tuned: {_bench_settings(bench.resting_scene(1), 'euler')}; out of the box: "
           f"{_bench_settings(bench.resting_scene(1), bench.MUJOCO_OUT_OF_THE_BOX)}; "
           f"{_spread_note(resting, cubes)}.", "",
           "Spheres:", "", _growth_table(resting, per_body=True, dt=bench.resting_scene(1).dt), "",
           "Cubes:", "", _growth_table(cubes, per_body=True, dt=bench.resting_scene(1, shape="box").dt), "",
           "Remake: `rigid bench --only resting`.", ""]

    progress("work-precision: what each effect costs")
    effects = bench.effect_costs(n=EFFECT_BODIES, progress=lambda m: progress(f"work-precision: {m}"))
    data["effects"] = effects
    md += ["### What each effect costs", "",
           f"The same {EFFECT_BODIES} spheres with one effect added at a time, `{bench.EFFECT_INTEGRATOR}` through "
           "`simulate`. A table given in the scene but not declared in `effects` is never read by the pipeline: "
           f"its row costs what free flight costs. Each row is timed over {_effect_run(effects)}; "
           f"{_spread_note(*effects)}.", "",
           "\n".join(md_table(["effects", "µs per step", "× free flight"],
                               [[r["effects"], f"{r['us_per_step']:.1f}" + (f"–{r['us_per_step_max']:.1f}"
                                                                              if r.get("us_per_step_max") else ""),
                                 f"{r['over_free_flight']:.2f}×"] for r in effects])),
           "", "Remake: `rigid bench --only effects`.", ""]
    return Section(KEY, TITLE, "\n".join(md), figures, _finite(data))


def _effect_run(effects):
    """"100 steps of dt = 0.001 s (0.1 s simulated)": what each row of the effects table ran."""
    if not effects:
        return "—"
    steps, dt = effects[0]["steps"], effects[0]["dt"]
    return f"{steps} steps of dt = {dt:g} s ({steps * dt:g} s simulated)"


def _race_settings(rows):
    """The settings MuJoCo's race entries ran with ("integrator=mujoco RK4, contact=disabled (every scene)"), or per
    scene where they differ."""
    texts = {r["scene"]: ", ".join(f"{k}={_value(v)}" for k, v in r["mujoco"].get("settings", {}).items())
             for r in rows if r.get("mujoco")}
    if not any(texts.values()):
        return "not recorded"
    if len(set(texts.values())) == 1:
        return next(iter(texts.values())) + " (every scene)"
    return "; ".join(f"{scene}: {t}" for scene, t in texts.items())


def _finite(value):
    """``value`` with inf replaced by None (results.json is strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, np.floating):
        return _finite(float(value))
    return value
