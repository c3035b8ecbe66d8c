"""Report section "engines": the same built-in scenes in MuJoCo and pybullet, against the exact motion.

Remake: ``rigid report --only engines``.
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

import reference as rb
from reference.algebra import rotation_angle_between

from .. import builtin, compare, timing
from ..plots import method_color, method_style, outside_legend
from ..engines.mujoco_adapter import MUJOCO_DEFAULT_INTEGRATOR, MUJOCO_DEFAULTS
from ..engines.pybullet_adapter import PYBULLET_DEFAULTS
from .common import PLOT_FLOOR, Figure, Section, md_table, remake

KEY = "engines"

ENGINE_SCENES = ("spinning-projectile", "tumbling-projectile", "symmetric-top", "major-axis-spin", "tennis-racket")
# (label, engine, options, tuning). "mujoco defaults" is MuJoCo as it comes (its default integrator Euler, every
# setting at MuJoCo's value: in free flight nothing else of the adapter applies); "pybullet defaults" is pybullet
# as it comes (damping 0.04, the 100 rad/s clamp, sleeping allowed), "pybullet" the adapter's tuning (all three off).
ENGINE_RUNS = (("mujoco rk4", "mujoco", {"integrator": "RK4"}, "tuned"),
               ("mujoco defaults", "mujoco", {"integrator": MUJOCO_DEFAULT_INTEGRATOR,
                                              "settings": dict(MUJOCO_DEFAULTS)}, "out of the box"),
               ("pybullet defaults", "pybullet", {"settings": dict(PYBULLET_DEFAULTS)}, "out of the box"),
               ("pybullet", "pybullet", {}, "tuned"),
               ("reference rk4", "reference", {"integrator": "rk4"}, "reference"))
# Extra runs at a finer step: (scene, label, engine, options, tuning, dt) — pybullet is first order, so its 10 s
# tumbling projectile is shown at dt = 1e-4 too (the engines issue's bound: about 0.1 rad there).
EXTRA_RUNS = (("tumbling-projectile", "pybullet", "pybullet", {}, "tuned", 1e-4),)
KIND = compare.CLOSED  # every metric here is held against the exact torque-free motion or conservation
# Each run's wall time is the minimum of up to TIMING_REPEATS timed runs after a warm-up, with the slowest (the
# spread), the section's runs one after another in this process (``timing.timed_runs``; a run over
# ``timing.LONG_RUN`` counts its first run). No further run starts once they would pass TIMING_BUDGET =
# 2 ONCE_ABOVE s, so every run of at most ONCE_ABOVE s is timed at least twice and a longer one once ("1 run").
TIMING_REPEATS = 3
ONCE_ABOVE = timing.ONCE_ABOVE  # s (the report's one rule)
TIMING_BUDGET = 2 * ONCE_ABOVE


def timed(run):
    """(run(), ``timing.Timing``): the section's timing of one configuration's run (TIMING_REPEATS, TIMING_BUDGET)."""
    return timing.timed_runs(run, TIMING_REPEATS, TIMING_BUDGET)


def timing_text(rows):
    """How the table's wall times were taken, from its rows' run counts."""
    counts = sorted({r["runs"] for r in rows})
    repeated = [n for n in counts if n > 1]
    span = "" if not repeated else (f"{repeated[0]}" if len(repeated) == 1 else f"{repeated[0]}–{repeated[-1]}")
    return ("Wall times: the whole `validation.engines.run` call (the engines' steps from a Python loop that reads "
            "every output state: the work-precision section times MuJoCo in C), the runs one after another in this "
            "process, nothing else of the report beside them"
            + (f"; each the minimum of {span} timed runs after a warm-up (a run over {timing.LONG_RUN:g} s counts "
               "its first), with the spread to the slowest" if repeated else "")
            + (f"; {'a run' if repeated else 'every run'} over {ONCE_ABOVE:g} s is timed once (\"1 run\")"
               if 1 in counts else f"; every run here takes at most {ONCE_ABOVE:g} s, so none is timed once")
            + ". " + timing.machine_line())


# Two error curves closer than this (relative, sample by sample) are one line on the figure's log axis, which
# spans many decades: the one drawn later hides the other.
SAME_LINE = 1e-3
# rad: errors both below this are round-off alike (a few ulps of a rotation angle), drawn on one line whatever
# their ratio (at t = 0 two exact starts differ as 8.6e-16 and 1.1e-15 do).
ROUNDOFF_ANGLE = 1e-14
# Why two configurations draw one line, where it is known.
WHY_ONE_LINE = {frozenset({"mujoco defaults", "pybullet"}): "the same semi-implicit Euler step"}


def colour_name(label):
    """The words for a configuration's colour in ``METHOD_COLORS`` ("darkviolet" → "dark violet", "tab:blue" →
    "blue"), so that a caption names the colour the figure draws."""
    name = method_color(label).removeprefix("tab:")
    for prefix in ("dark", "light", "slate", "deep", "medium", "pale"):
        if name.startswith(prefix) and len(name) > len(prefix):
            return f"{prefix} {name[len(prefix):]}"
    return name


def hidden_lines(curves):
    """[(hidden, over)]: each configuration whose error curve lies on a later-drawn one's (within SAME_LINE on
    the same samples, or both round-off below ROUNDOFF_ANGLE), with the topmost line that hides it.
    ``curves``: {label: (t, err)} in the order drawn."""
    labels = list(curves)
    out = []
    for i, a in enumerate(labels):
        ta, ea = curves[a]
        over = [b for b in labels[i + 1:] if len(curves[b][0]) == len(ta) and np.allclose(curves[b][0], ta)
                and np.allclose(np.maximum(curves[b][1], PLOT_FLOOR), np.maximum(ea, PLOT_FLOOR),
                                rtol=SAME_LINE, atol=ROUNDOFF_ANGLE)]
        if over:
            out.append((a, over[-1]))
    return out


def figure_caption(curves, duration):
    """engines.png's caption: what to look at, with the lines that hide others named by their colours
    (``METHOD_COLORS``) as the data has them."""
    pairs = hidden_lines(curves)
    furthest = max(curves, key=lambda label: float(curves[label][1][-1]))
    hidden = "; ".join(
        f"{a} and {b} lie on one line" + (f" ({WHY_ONE_LINE[frozenset({a, b})]})"
                                          if frozenset({a, b}) in WHY_ONE_LINE else "")
        + f": the {colour_name(a)} line of {a} is under the {colour_name(b)} one of {b}" for a, b in pairs)
    return ("spinning-projectile: look at how far apart the orders are over the whole "
            f"run (t = 0 … {duration:g} s, log axis; exact zeros at {PLOT_FLOOR:g}): the fourth-order ones "
            "(reference rk4, mujoco rk4) stay many decades below the first-order ones; "
            + (hidden + "; " if hidden else "every configuration's line is visible; ")
            + f"{furthest} ({colour_name(furthest)})"
            + (", pybullet out of the box with its damping 0.04," if furthest == "pybullet defaults" else "")
            + " drifts furthest. "
            f"Colours as in every figure. Remake: {remake(KEY)}.")


def _errors(traj, exact):
    """(max COM error [m], max orientation error [rad]) of ``traj`` against the exact motion, sample by sample."""
    return (float(np.max(np.linalg.norm(traj.x[:, 0] - exact.x[:, 0], axis=-1))),
            float(rotation_angle_between(traj.R[:, 0], exact.R[:, 0]).max()))


def defaults_cause(progress, rows, exacts):
    """Why pybullet out of the box is far off, measured: on the scene where its COM error is largest (at the
    scene's dt), pybullet's defaults with each setting in which they differ from the tuned run set alone to the
    tuned run's value (left to the adapter), every other default kept; the setting that alone brings the COM error
    (and the orientation error) closest to the tuned run's is its cause.

    Returns None without a "pybullet defaults" row farther off than the tuned one, else {"scene", "dt",
    "defaults": {"x", "orientation"}, "tuned": {"x", "orientation"}, "alone": [{"setting", "default", "value",
    "x", "orientation"}], "cause", "orientation_cause", "drag"}; "drag" (with gravity, where the cause is the
    linear damping): pybullet's multibody drag, a deceleration c (1 + |v|) v, its terminal speed
    v_T = (√(1 + 4g/c) − 1)/2 (c v_T (1 + v_T) = g), the run's last speed and height and the exact motion's.
    """
    from .. import engines as adapters
    from ..engines.pybullet_adapter import SETTINGS

    defaults = [r for r in rows if r["engine"] == "pybullet defaults"]
    if not defaults:
        return None
    worst = max(defaults, key=lambda r: r["x"])
    tuned = next((r for r in rows if r["engine"] == "pybullet" and r["scene"] == worst["scene"]
                  and r["dt"] == worst["dt"]), None)
    if tuned is None or worst["x"] <= tuned["x"]:
        return None
    scene, exact = builtin.resolve(worst["scene"]), exacts[worst["scene"]]
    differ = [st.name for st in SETTINGS if st.name in PYBULLET_DEFAULTS and PYBULLET_DEFAULTS[st.name] != st.default]
    alone = []
    for name in differ:
        progress(f"engines: {scene.name} pybullet defaults but {name}")
        traj = adapters.run(scene, "pybullet", settings={k: v for k, v in PYBULLET_DEFAULTS.items() if k != name})
        x, angle = _errors(traj, exact)
        alone.append({"setting": name, "default": PYBULLET_DEFAULTS[name],
                      "value": compare.run_settings(traj).get(name), "x": x, "orientation": angle})
    cause = min(alone, key=lambda a: abs(a["x"] - tuned["x"]))["setting"]
    turn = min(alone, key=lambda a: abs(a["orientation"] - tuned["orientation"]))["setting"]
    drag = None
    if cause == "linearDamping" and "gravity" in scene.effects:
        c, g = float(PYBULLET_DEFAULTS["linearDamping"]), float(np.linalg.norm(scene.gravity))
        traj = adapters.run(scene, "pybullet", settings=dict(PYBULLET_DEFAULTS))

        def last_speed(t):  # |v| = |p|/m at the last sample, m/s
            return float(np.linalg.norm(t.p[-1, 0]) / t.m[0])

        drag = {"c": c, "g": g, "terminal_speed": (math.sqrt(1.0 + 4.0 * g / c) - 1.0) / 2.0,
                "final_speed": last_speed(traj), "exact_final_speed": last_speed(exact),
                "final_z": float(traj.x[-1, 0, 2]), "exact_final_z": float(exact.x[-1, 0, 2])}
    return {"scene": scene.name, "dt": worst["dt"], "defaults": {"x": worst["x"], "orientation": worst["orientation"]},
            "tuned": {"x": tuned["x"], "orientation": tuned["orientation"]}, "alone": alone, "cause": cause,
            "orientation_cause": turn, "drag": drag}


def _same(a, b):
    """Do two errors read the same in the table (3 significant digits)?"""
    return f"{a:.2e}" == f"{b:.2e}"


def cause_paragraph(cause):
    """The paragraph under the table that says, from ``defaults_cause``'s runs, why pybullet out of the box is
    as far off as its row says."""
    alone = {a["setting"]: a for a in cause["alone"]}
    d, t = cause["defaults"], cause["tuned"]
    main, turn = alone[cause["cause"]], alone[cause["orientation_cause"]]

    def back(a):  # the setting at the tuned run's value, as its meta records it
        value = a["value"]
        return (f"{a['setting']} = {value:g}" if isinstance(value, (int, float)) else
                f"{a['setting']} = {value}" if value is not None else f"{a['setting']} left to the adapter")

    text = (f"**Why pybullet out of the box is {d['x']:.2e} m off in the COM on {cause['scene']}** (its row above, "
            f"dt = {cause['dt']:g} s; tuned: {t['x']:.2e} m). Measured: pybullet's defaults with each setting in "
            "which they differ from the tuned run set back alone, every other default kept, are off in the COM and "
            "the orientation by "
            + "; ".join(f"{back(a)} (default {a['default']:g}): {a['x']:.2e} m, {a['orientation']:.2e} rad"
                        for a in cause["alone"])
            + f". The cause is pybullet's default {main['setting']} = {main['default']:g}: with {back(main)} alone "
            f"the COM error is {main['x']:.2e} m"
            + (", the tuned run's" if _same(main["x"], t["x"]) else f" (tuned: {t['x']:.2e} m)") + ".")
    drag = cause.get("drag")
    if drag:
        text += (f" pybullet's multibody damping is a drag, a deceleration c (1 + |v|) v (c = "
                 f"{drag['c']:g}), so the falling box nears the terminal speed where c v (1 + v) = g, "
                 f"v = (√(1 + 4g/c) − 1)/2 = {drag['terminal_speed']:.3g} m/s: it ends the run at "
                 f"{drag['final_speed']:.3g} m/s and z = {drag['final_z']:.4g} m, where the exact fall is at "
                 f"{drag['exact_final_speed']:.3g} m/s and z = {drag['exact_final_z']:.4g} m.")
    if not _same(d["orientation"], t["orientation"]):
        text += (f" Its orientation error, {d['orientation']:.2e} rad, is {turn['setting']}'s: with {back(turn)} "
                 f"alone it is {turn['orientation']:.2e} rad"
                 + (", the tuned run's" if _same(turn["orientation"], t["orientation"])
                    else f" (tuned: {t['orientation']:.2e} rad)") + ".")
    return text


def section(progress):
    from .. import engines as adapters

    rows, curves, settings, exacts = [], {}, {}, {}
    for name in ENGINE_SCENES:
        scene = builtin.resolve(name)
        progress(f"engines: {name} exact")
        exact = exacts[name] = rb.simulate(scene, integrator="exact")
        runs = [(label, engine, options, tuning, None) for label, engine, options, tuning in ENGINE_RUNS]
        runs += [(label, engine, options, tuning, dt) for scene_name, label, engine, options, tuning, dt in EXTRA_RUNS
                 if scene_name == name]
        for label, engine, options, tuning, dt in runs:
            progress(f"engines: {name} {label}" + (f" dt={dt:g}" if dt else ""))
            traj, took = timed(lambda: adapters.run(scene, engine=engine, dt=dt, **options))
            x, angle = _errors(traj, exact)
            E = traj.kinetic_energy()[:, 0]
            rows.append({"scene": name, "engine": label, "tuning": tuning, "dt": traj.meta["dt"],
                         "duration": traj.meta["duration"], "orientation": angle, "x": x,
                         "energy_drift": float(E[-1] / E[0] - 1) if "gravity" not in scene.effects else None,
                         "seconds": took.min, "seconds_max": took.max, "runs": took.runs,
                         "settings": compare.run_settings(traj)})
            settings.setdefault((label, tuning), []).append(rows[-1]["settings"])
            if name == "spinning-projectile":
                curves[label] = (traj.t, rotation_angle_between(traj.R[:, 0], exact.R[:, 0]))
    cause = defaults_cause(progress, rows, exacts)
    fig, ax = plt.subplots(figsize=(9, 3.6), layout="constrained")
    for label, (t, err) in curves.items():
        ax.semilogy(t, np.maximum(err, PLOT_FLOOR), color=method_color(label), ls=method_style(label), label=label)
    ax.set_xlabel("t [s]")
    ax.set_xlim(0.0, max(float(t[-1]) for t, _ in curves.values()))
    ax.set_ylabel("orientation error against exact [rad]")
    ax.set_title("spinning-projectile, dt = 1 ms, every configuration")
    outside_legend(fig, ax, fontsize=8)
    md = [
        "The same built-in scenes in MuJoCo and pybullet, through `validation.engines.run`, against the exact "
        "motion. How every scene parameter is translated for each engine (frames, quaternion order, body-frame "
        "angular velocity in MuJoCo, pybullet's default damping switched off) is in "
        "[engines.md](../engines.md); `rigid simulate SCENE --engine E --explain` prints it for one scene. "
        "pybullet offers only semi-implicit Euler, so it converges at first order; its multibody step equals "
        "MuJoCo's Euler (MuJoCo's default integrator) in free flight. The tennis racket runs near the separatrix "
        "and amplifies every error. Each engine runs **out of the box** (every setting at its own default) and "
        "tuned (the adapter's choices); the settings of each configuration, as the runs' meta records them, are "
        "in the table below the results.",
        "",
        f"Every metric here is held against a **{KIND}**: the exact torque-free motion (`reference exact`, which "
        "integrates the closed-form flow) for the orientation and the COM, and conservation for the kinetic "
        "energy (without gravity: in the gravity scenes it is not constant, marked \"(gravity)\").",
        "",
        *md_table(["scene", "configuration", "dt [s]", "duration [s]", f"max orientation error [rad] [{KIND}]",
                   f"max COM error [m] [{KIND}]", f"kinetic energy drift [{KIND}]", "wall time (min, spread)"],
                  [[r["scene"], r["engine"], f"{r['dt']:g}", f"{r['duration']:g}", f"{r['orientation']:.2e}",
                    f"{r['x']:.2e}", "(gravity)" if r["energy_drift"] is None else f"{r['energy_drift']:+.2e}",
                    timing.format_seconds(timing.Timing(r["seconds"], r["seconds_max"], r["runs"]))]
                   for r in rows]),
        "",
        *([cause_paragraph(cause), ""] if cause else []),
        timing_text(rows),
        "",
        "Settings of each configuration (from the trajectories' meta; the same in every scene above):",
        "",
        *md_table(["configuration", "tuning", "settings"],
                  [[label, tuning, compare.format_settings(runs[0])
                    + ("" if all(r == runs[0] for r in runs) else " (differs between scenes: see results.json)")]
                   for (label, tuning), runs in settings.items()]),
        "",
        "{figure:engines}",
        "",
    ]
    data = {"rows": rows, "pybullet_defaults_cause": cause}
    figures = [Figure("engines", fig, figure_caption(curves, builtin.resolve("spinning-projectile").duration))]
    return Section(KEY, "The same scenes in MuJoCo and pybullet", "\n".join(md), figures, data)
