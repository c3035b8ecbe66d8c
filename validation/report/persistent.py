"""Report section "persistent": persistent contact at the velocity level and at the acceleration level.

The two formulations of ``[contact] persistent`` side by side with MuJoCo and pybullet, on the two scenes of
``validation.persistent`` whose answers are found without the simulator:

    pivot   the tall box tipping about its bottom edge on rough ground: the tilt θ(t) against the 1-DOF solve
            I_e θ̈ = m g d sin(θ − α) (``box_tilt``), the energy (conserved while the edge holds: ε = 0, no slip
            before the closed-form slip time, after the run), and the order in dt of both levels;
    ball    the frictionless ball round a block's sharp edge: its centre against the circle and then the parabola
            (``ball_centre``), the energy, and the time and angle it leaves the edge (``ball_leave``) against the
            acceleration level's lift-off event;

each with a figure of the errors over time, a table (largest errors, the slip or leave time, the wall time) and
a paragraph of what it shows, made from this run's numbers; then every check, and what the acceleration level
does not do (docs/contact.md). ``section`` is the column of these parts, joined (``common.join``); each part is a
measurement (``_measure``) and pure functions of its numbers (``box_checks``, ``ball_checks``, ``table``,
``box_text``, ``ball_text``, ``caption``, ``figure``), which the tests call on synthetic numbers.

Remake: ``rigid report --only persistent`` (about 30 s on two cores; the velocity-level ball is half of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import matplotlib.pyplot as plt
import numpy as np

import reference as rb
from reference.collision.acceleration import LIFT_OFF, SLIP

from .. import persistent as P
from ..compare import CONFIGURATIONS, mechanical_energy
from ..plots import METHOD_COLORS, method_color, method_style, outside_legend
from .collisions import timed_wall, wall_cell, wall_fields, wall_header, wall_note, wall_timing
from .common import PLOT_FLOOR, Figure, Section, docs_link, join, md_table, remake, sci, verdict

KEY = "persistent"
TITLE = "Persistent contact: velocity level and acceleration level"

# --- tolerances -----------------------------------------------------------------------------------
# The acceleration level with rk4 at dt = 1e-3 (the targets of tests/test_acceleration_contact.py, which holds the
# simulator to the same numbers). Each lies 10 to 1000 times above what it measures (pivot tilt 6.6e-12 rad, ball
# path 5.6e-11 m, energies 3.5e-12 and 4.3e-12, event times 1e-10 relative: rk4's O(h⁴) of the constrained motion
# and round-off) and four or more orders below the velocity level's error on the same scene (1.8e-3 rad, 4e-4 m,
# energy 3e-4 and 3e-5), so a miss means the forces are no longer solved from the state in the stages, not a small
# error.
TOL_TILT = 1e-8  # rad: the pivot's tilt against the 1-DOF solve
TOL_PATH = 1e-8  # m: the ball's centre against the circle, then the parabola
TOL_ENERGY = 1e-9  # relative: |E(t) − E(0)| / |E(0)| of either scene (the contact forces do no work on either)
TOL_LEAVE = 1e-9  # relative: the lift-off's time against t* (quadrature) and its angle against θ* (closed form)
# The order p = log2(e(2Δt) / e(Δt)) of the pivot's tilt error from dt = 1e-3 to 2e-3 (measured 0.99 and 3.99):
# the velocity level's impulses held constant over a step are first order where the contact point moves on the
# body, the acceleration level is rk4's order 4. The ranges tell each from its neighbours (0 or 2; 3 or 5): the
# acceleration level's is the ratio 10–22 of tests/test_acceleration_contact.py (ORDER_RANGE), as an order.
ORDER_VELOCITY = (0.7, 1.3)
ORDER_ACCELERATION = (3.3, 4.5)

DT_COARSE = 2 * P.DT  # s: the second step of the order (the pivot only: its runs at 2e-3 take ~2.5 s together)

# --- the runs -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Run:
    """One run of a scene: its label, the engine, the scene's ``persistent`` level, ``engines.run``'s options.

    The engines ignore ``persistent`` (their contact is their own); they run the velocity-level scene."""

    label: str
    engine: str  # "reference" | "mujoco" | "pybullet"
    persistent: str  # "velocity" | "acceleration"
    options: dict = field(default_factory=dict)
    contact: str = ""  # how the run holds a resting contact, for the table


def _configuration(label):
    """``engines.run``'s options of the engine configuration ``label`` of compare.CONFIGURATIONS."""
    return dict(next(c for c in CONFIGURATIONS if c.label == label).options)


VELOCITY, ACCELERATION = "reference rk4, velocity level", "reference rk4, acceleration level"
RUNS = (
    Run(VELOCITY, "reference", "velocity", {"integrator": "rk4"}, "impulses λ/h, held over the step"),
    Run(ACCELERATION, "reference", "acceleration", {"integrator": "rk4"}, "forces solved in every rk4 stage"),
    Run("mujoco rk4", "mujoco", "velocity", _configuration("mujoco rk4"), "soft: a spring-damper (solref), per step"),
    Run("pybullet", "pybullet", "velocity", _configuration("pybullet"), "sequential impulses, per step"),
)

# One colour per method, as in every figure: the acceleration level in rk4's, the velocity level in a colour no
# other method of the report uses, the engines in their configurations' own (``plots.METHOD_COLORS``).
COLORS = {VELOCITY: "tab:olive", ACCELERATION: METHOD_COLORS["rk4"]}
TOLERANCE_COLOR, EVENT_COLOR = "0.45", "0.7"


def _color(label):
    return COLORS.get(label) or method_color(label)


def _simulate(scene, run, dt=None):
    """A run of ``scene`` (at ``run.persistent``) -> Trajectory."""
    if run.engine == "reference":
        return rb.simulate(scene, dt=dt, **run.options)
    from .. import engines

    return engines.run(scene, run.engine, dt=P.DT if dt is None else dt, **run.options)


def _events(traj):
    """What a run's events say: their number, the lift-off's time and normal angle (first), the slips, the last."""
    events = list(traj.events)
    lift = [e for e in events if e.classification == LIFT_OFF]
    return {
        "events": len(events),
        "slips": sum(e.classification == SLIP for e in events),
        "lift_offs": len(lift),
        "lift_off_time": float(lift[0].time) if lift else None,
        "lift_off_angle": float(np.arctan2(lift[0].normal[0], lift[0].normal[2])) if lift else None,
        "last_event_time": float(events[-1].time) if events else None,
    }


def _measure(progress, scene_name, runs=RUNS):
    """Every run of the scene: the largest errors, the events and the wall time (``collisions.timed_wall``), with
    the series for the figure. -> (res for results.json, {label: (t, error series, energy series)})."""
    make = P.SCENES[scene_name]
    rows, series = [], {}
    for run in runs:
        progress(f"{KEY}: {scene_name} {run.label}")
        scene = make(run.persistent)
        traj, timing = timed_wall(_simulate, scene, run)
        E = mechanical_energy(scene, traj)
        error, quantity = P.path_error(scene_name, traj)
        rows.append({"label": run.label, "engine": run.engine, "persistent": run.persistent, "contact": run.contact,
                     "path_error": error, "energy_error": P.energy_error(E),
                     **_events(traj), **wall_fields(timing)})
        series[run.label] = (np.asarray(traj.t), P.path_errors(scene_name, traj)[0], P.energy_errors(E))
    scene = make("velocity")
    res = {"scene": scene_name, "dt": float(scene.dt), "duration": float(scene.duration),
           "quantity": quantity, "runs": rows}  # quantity: what ``persistent.path_error`` measures
    return res, series


def _orders(progress, res):
    """The pivot at DT_COARSE for both levels: the tilt error there and the order p = log2(e(2Δt)/e(Δt))."""
    out = {"dt_coarse": DT_COARSE}
    for run in RUNS[:2]:
        progress(f"{KEY}: box-pivot {run.label} at dt = {DT_COARSE:g} s (the order)")
        traj = _simulate(P.box_scene(run.persistent), run, dt=DT_COARSE)
        coarse = P.path_error("box-pivot", traj)[0]
        fine = _row(res, run.label)["path_error"]
        out[run.persistent] = {"path_error_coarse": coarse, "order": math.log2(coarse / fine)}
    return out


def _row(res, label):
    return next(r for r in res["runs"] if r["label"] == label)


# --- the checks -----------------------------------------------------------------------------------


def check(group, name, closed, expected, measured, error, tol, unit="", at_least=None, duration=None):
    """A verdict row, as the friction section's: it holds when at_least ≤ error ≤ tol (tol None: shown, held to
    nothing). A missing or non-finite error fails."""
    if tol is None:
        ok = None
    else:
        ok = bool(error is not None and np.isfinite(error) and error <= tol and (at_least is None or error >= at_least))
    num = (lambda v: None if v is None else float(v))
    return {"group": group, "check": name, "closed_form": closed, "expected": num(expected), "measured": num(measured),
            "error": num(error), "tolerance": tol, "at_least": at_least, "unit": unit, "meets_bound": ok,
            "duration": num(duration)}


def _relative(measured, expected):
    return math.inf if measured is None else abs(measured - expected) / abs(expected)


def box_checks(res):
    """The pivot's checks: the acceleration level's tilt, energy, no event before the slip, both orders; the
    velocity level and the engines shown."""
    acc, T = _row(res, ACCELERATION), res["duration"]
    rows = [
        check("pivot", "tilt, acceleration level", "1-DOF solve J_e θ̈ = m g d sin(θ − α)", 0.0, None,
              acc["path_error"], TOL_TILT, "rad", duration=T),
        check("pivot", "energy, acceleration level", "E(0) (ε = 0, the edge holds)", 0.0, None, acc["energy_error"],
              TOL_ENERGY, "relative", duration=T),
        check("pivot", f"events before {T:g} s, acceleration level", f"none: slips at {res['slip_time']:.4f} s",
              0, acc["events"], acc["events"], 0, duration=T),
    ]
    o = res["order"]
    for level, (lo, hi) in (("velocity", ORDER_VELOCITY), ("acceleration", ORDER_ACCELERATION)):
        rows.append(check("pivot", f"order of the tilt error, {level} level (dt {res['dt']:g}, {o['dt_coarse']:g})",
                          "log2(e(2Δt) / e(Δt))", None, o[level]["order"], o[level]["order"], hi, "", lo, T))
    rows += _shown("pivot", res, "1-DOF solve", "rad")
    return rows


def ball_checks(res):
    """The ball's checks: the acceleration level's path, energy, lift-off time and angle; the others shown."""
    acc, T = _row(res, ACCELERATION), res["duration"]
    t_star, th_star = res["leave_time_closed"], res["leave_angle_closed"]
    rows = [
        check("ball", "centre, acceleration level", "circle about the edge, then the parabola", 0.0, None,
              acc["path_error"], TOL_PATH, "m", duration=T),
        check("ball", "energy, acceleration level", "E(0) (frictionless, ε = 0)", 0.0, None, acc["energy_error"],
              TOL_ENERGY, "relative", duration=T),
        check("ball", "lift-off time, acceleration level", "t* = ∫ r dθ / v(θ)", t_star, acc["lift_off_time"],
              _relative(acc["lift_off_time"], t_star), TOL_LEAVE, "relative", duration=T),
        check("ball", "lift-off angle, acceleration level", "cos θ* = (v0²/(g r) + 2 cos θ0) / 3", th_star,
              acc["lift_off_angle"], _relative(acc["lift_off_angle"], th_star), TOL_LEAVE, "relative", duration=T),
        check("ball", "one lift-off event, acceleration level", "1", 1, acc["lift_offs"], abs(acc["lift_offs"] - 1), 0,
              duration=T),
    ]
    return rows + _shown("ball", res, "circle, then parabola", "m")


def _shown(group, res, closed, unit):
    """The velocity level's and the engines' errors: shown beside the checks, held to nothing (they are what the
    acceleration level is compared with, not what it must meet)."""
    rows = []
    for r in res["runs"]:
        if r["label"] != ACCELERATION:
            rows.append(check(group, f"{res['quantity'].split()[0]}, {r['label']}", closed, 0.0, None, r["path_error"],
                              None, unit, duration=res["duration"]))
            rows.append(check(group, f"energy, {r['label']}", "E(0)", 0.0, None, r["energy_error"], None, "relative",
                              duration=res["duration"]))
    return rows


# --- text, tables and figures ---------------------------------------------------------------------


def _failed(rows):
    return [c["check"] for c in rows if c["meets_bound"] is False]


def _event_cell(res, r):
    """The slip (pivot) or leave (ball) column of a run."""
    if r["engine"] != "reference":
        return "— (the engine reports no events)"
    if res["scene"] == "box-pivot":
        return "none" if not r["slips"] else f"{r['slips']} slip events"
    if r["lift_off_time"] is not None:
        off = _relative(r["lift_off_time"], res["leave_time_closed"])
        return f"{r['lift_off_time']:.9f} (lift-off; {sci(off)} rel. off t*)"
    if r["last_event_time"] is not None:
        return f"no lift-off; last of {r['events']} contact events at {r['last_event_time']:.4f}"
    return "no events"


def table(res):
    """The scene's table: each run's contact, largest error, largest energy error, slip or leave time, wall time."""
    timings = [wall_timing(r) for r in res["runs"]]
    what = "tilt error [rad]" if res["scene"] == "box-pivot" else "centre error [m]"
    when = "slip" if res["scene"] == "box-pivot" else "leaves the edge [s]"
    rows = [[r["label"], r["contact"], sci(r["path_error"]), sci(r["energy_error"]), _event_cell(res, r),
             wall_cell(t, timings)] for r, t in zip(res["runs"], timings)]
    return md_table(["run", "resting contact", f"largest {what}", "largest energy error (rel.)", when,
                     wall_header(timings)], rows)


def box_text(res):
    """What the pivot's table shows, from its numbers."""
    v, a, o = _row(res, VELOCITY), _row(res, ACCELERATION), res["order"]
    return (
        f"At dt = {res['dt']:g} s the velocity level misses the tilt by {sci(v['path_error'])} rad; at dt = "
        f"{o['dt_coarse']:g} s by {sci(o['velocity']['path_error_coarse'])}, order {o['velocity']['order']:.2f}: "
        "first order, because the impulses λ/h are held constant over the step while the contact point moves on the "
        f"box. It also changes the energy by {sci(v['energy_error'])} of E(0). The acceleration level solves the "
        "forces from the state in every rk4 stage and follows the constrained motion at rk4's order: "
        f"{sci(a['path_error'])} rad ({sci(o['acceleration']['path_error_coarse'])} at {o['dt_coarse']:g} s, order "
        f"{o['acceleration']['order']:.2f}), energy to {sci(a['energy_error'])}: "
        f"{sci(v['path_error'] / a['path_error'])} times closer than the velocity level. "
        + _engines_sentence(res, "rad")
        + f" Before {res['duration']:g} s the acceleration level records {a['events']} events; the closed form has "
        f"none: friction holds the edge until μ f_n = |f_t| at t = {res['slip_time']:.4f} s, after the run."
    )


def ball_text(res):
    """What the ball's table shows, from its numbers."""
    v, a = _row(res, VELOCITY), _row(res, ACCELERATION)
    t_star = res["leave_time_closed"]
    if a["lift_off_time"] is None:
        leave = "records no lift-off"
    else:
        off_t = _relative(a["lift_off_time"], t_star)
        off_th = _relative(a["lift_off_angle"], res["leave_angle_closed"])
        leave = (f"leaves at {a['lift_off_time']:.9f} s ({sci(off_t)} relative off t*) and θ = "
                 f"{a['lift_off_angle']:.9f} rad ({sci(off_th)} off θ*)")
    last = ("records no contact event" if v["last_event_time"] is None else
            f"records no lift-off: its last contact event (of {v['events']}) is at {v['last_event_time']:.4f} s, "
            f"{(t_star - v['last_event_time']) * 1e3:.1f} ms before t*")
    return (
        f"The ball leaves the edge at t* = {t_star:.9f} s, θ* = {res['leave_angle_closed']:.9f} rad (the closed "
        f"form). The acceleration level {leave}; its centre stays within {sci(a['path_error'])} m of the exact "
        f"path and its energy within {sci(a['energy_error'])} of E(0). The velocity level is off the path by "
        f"{sci(v['path_error'])} m (energy {sci(v['energy_error'])}) and {last}. " + _engines_sentence(res, "m")
        + " Neither engine reports when the ball leaves."
    )


def _engines_sentence(res, unit):
    """The engines' errors beside the two levels', as ratios (from the numbers of this run)."""
    v, a = _row(res, VELOCITY), _row(res, ACCELERATION)
    mj, pb = _row(res, "mujoco rk4"), _row(res, "pybullet")
    closest = min(mj["path_error"], pb["path_error"]) / a["path_error"]
    return (f"MuJoCo's soft contact (a spring-damper, solved once per step) misses by {sci(mj['path_error'])} {unit} "
            f"(energy {sci(mj['energy_error'])}) and pybullet's sequential impulses, a velocity-level contact, by "
            f"{sci(pb['path_error'])} {unit} (energy {sci(pb['energy_error'])}): "
            f"{mj['path_error'] / v['path_error']:.2g} and {pb['path_error'] / v['path_error']:.2g} times the "
            f"velocity level's error, and {sci(closest)} times the acceleration level's or more.")


def _wall_sentence(res):
    return wall_note([wall_timing(r) for r in res["runs"]], again=res["scene"] != "box-pivot")


def _checks_sentence(rows):
    held = [c for c in rows if c["meets_bound"] is not None]
    failed = _failed(rows)
    return (f"{len(held) - len(failed)} of {len(held)} checks meet their tolerance"
            + ("." if not failed else "; not met: " + "; ".join(failed) + "."))


def caption(res):
    """The figure's caption: what each panel shows and what to look at."""
    a = _row(res, ACCELERATION)
    others = [r["path_error"] for r in res["runs"] if r["label"] != ACCELERATION]
    what = ("the tilt error |θ − θ_exact| against the 1-DOF solve" if res["scene"] == "box-pivot" else
            "the centre's distance |x − x_exact| from the circle and then the parabola (the grey line: t*)")
    tol = TOL_TILT if res["scene"] == "box-pivot" else TOL_PATH
    return (f"{res['scene']}, dt = {res['dt']:g} s, {res['duration']:g} s: top {what}, bottom the energy error "
            f"|E(t) − E(0)|/|E(0)|, on log axes (an error of exactly 0 drawn at {PLOT_FLOOR:g}). The acceleration "
            f"level (the lowest lines) stays under its dotted tolerances ({tol:g}, {TOL_ENERGY:g}), at most "
            f"{sci(a['path_error'])} and {sci(a['energy_error'])}; the largest top-panel errors of the velocity "
            f"level and the engines lie between {sci(min(others))} and {sci(max(others))}. "
            f"Remake: {remake(KEY)}.")


def figure(res, series):
    """Two panels over time, log y: the path (or tilt) error and the energy error, a line per run."""
    fig, (ax, axe) = plt.subplots(2, 1, figsize=(9, 5.6), sharex=True, layout="constrained")
    for r in res["runs"]:
        t, err, de = series[r["label"]]
        style = dict(color=_color(r["label"]), ls=method_style(r["label"], r["engine"]), lw=1.4, label=r["label"])
        ax.semilogy(t, np.maximum(err, PLOT_FLOOR), **style)
        axe.semilogy(t, np.maximum(de, PLOT_FLOOR), **style)
    tol = TOL_TILT if res["scene"] == "box-pivot" else TOL_PATH
    label = "tolerance of the acceleration level"
    ax.axhline(tol, color=TOLERANCE_COLOR, ls=":", lw=1, label=label)
    axe.axhline(TOL_ENERGY, color=TOLERANCE_COLOR, ls=":", lw=1, label=label)
    if res["scene"] == "ball-over-edge":
        for a in (ax, axe):
            a.axvline(res["leave_time_closed"], color=EVENT_COLOR, lw=1, label="t*: the ball leaves (closed form)")
    ax.set_ylabel("tilt error [rad]" if res["scene"] == "box-pivot" else "centre error [m]")
    axe.set_ylabel("|E(t) − E(0)| / |E(0)|")
    axe.set_xlabel("t [s]")
    ax.set_xlim(0.0, res["duration"])
    ax.set_title(f"{res['scene']}: velocity level, acceleration level and the engines (dt = {res['dt']:g} s)",
                 fontsize=9)
    outside_legend(fig, [ax, axe], fontsize=8)
    return fig


# --- the parts ------------------------------------------------------------------------------------


def _part(res, series, checks, title, text):
    name = f"{KEY}-{res['scene']}"
    md = [text(res), "", f"Every run for {res['duration']:g} s at dt = {res['dt']:g} s (the engines at the same "
          "step, on the same scene). " + _wall_sentence(res), "", *table(res), "", "{figure:" + name + "}", ""]
    return Section(res["scene"], title, "\n".join(md), [Figure(name, figure(res, series), caption(res))],
                   {res["scene"]: res}, checks=checks)


def pivot(progress):
    res, series = _measure(progress, "box-pivot")
    res["slip_time"] = P.slip_time()  # μ f_n = |f_t| along the 1-DOF solve, s
    res["order"] = _orders(progress, res)
    rows = box_checks(res)
    return _part(res, series, rows, "The box pivoting about its bottom edge", box_text)


def ball(progress):
    res, series = _measure(progress, "ball-over-edge")
    res["leave_angle_closed"], res["leave_time_closed"] = (float(v) for v in P.ball_leave())
    rows = ball_checks(res)
    return _part(res, series, rows, "The ball sliding round the block's edge", ball_text)


def check_cell(c):
    """A check's error cell: the error with its unit ("(rel.)" for relative ones)."""
    unit = " (rel.)" if c["unit"] == "relative" else (f" {c['unit']}" if c["unit"] else "")
    return (f"{c['error']:.4g}" if c["error"] is not None and c["at_least"] is not None else sci(c["error"])) + unit


def _bound_cell(c):
    if c["tolerance"] is None:
        return "—"
    return f"{c['at_least']:g} to {c['tolerance']:g}" if c["at_least"] is not None else f"{c['tolerance']:g}"


def every_check(parts):
    """Every check of the section in one table: the closed form, expected, measured, error, bound, verdict."""
    rows = [c for part in parts for c in part.checks]
    md = [
        "Each check with its closed form, the error and its bound. The tolerances are the acceleration level's at "
        f"dt = {P.DT:g} s: tilt {TOL_TILT:g} rad, path {TOL_PATH:g} m, energy {TOL_ENERGY:g} and event times and "
        f"angles {TOL_LEAVE:g} relative — 10 to 1000 times what it measures (rk4's O(h⁴) and round-off) and "
        "four or more orders below the velocity level's errors, so that a miss means the forces are no longer "
        f"solved in the stages. The orders are held to ranges that tell 1 from 0 and 2 ({ORDER_VELOCITY[0]:g} to "
        f"{ORDER_VELOCITY[1]:g}) and 4 from 3 and 5 ({ORDER_ACCELERATION[0]:g} to {ORDER_ACCELERATION[1]:g}). "
        "The velocity level's and the engines' errors are shown, held to nothing (—).",
        "",
    ]
    md += md_table(["group", "check", "closed form", "expected", "measured", "error", "bound", "meets"], [
        [c["group"], c["check"], c["closed_form"], "—" if c["expected"] is None else f"{c['expected']:.9g}",
         "—" if c["measured"] is None else f"{c['measured']:.9g}", check_cell(c), _bound_cell(c),
         verdict(c["meets_bound"])] for c in rows])
    md += ["", _checks_sentence(rows), ""]
    return Section("checks", "Every check", "\n".join(md), [], {"checks": rows,
                                                               "failed": _failed(rows)})


# The heading of docs/contact.md the section links to.
CONTACT_HEADING = "Persistent contact at the acceleration level"


def limits():
    """What the section does not show, and what the acceleration level does not do."""
    md = [
        "How the acceleration level solves its forces, and what it leaves out, is in "
        + docs_link("contact.md", CONTACT_HEADING) + ". It is not the default: `[contact] persistent = "
        '"acceleration"` turns it on. A sliding contact is left to the velocity level (kinetic friction is too stiff '
        "near zero slip for an explicit stage), so the pivot is run only up to its slip; so are two parallel edges, "
        "the step after a feature ends, and sets of modes the active set cannot settle. `exact` and `splitting` keep "
        "the velocity level (their stages evaluate no forces). The engines run their own contact at the same step; "
        "they have no acceleration-level setting to compare.",
        "",
    ]
    return Section("limits", "What the acceleration level does not do", "\n".join(md))


def intro():
    return [
        "`[contact] persistent` chooses how a resting contact is held: `\"velocity\"` (the default) by impulses "
        "λ/h held constant over the step, `\"acceleration\"` by forces solved from the state in every stage of the "
        "integrator. Here both, with rk4, beside MuJoCo and pybullet, on two scenes whose answers are found without "
        "the simulator (`validation.persistent`): a box pivoting about its bottom edge and a ball sliding round a "
        f"block's edge until it leaves it. Remake: {remake(KEY)}.",
        "",
    ]


def section(progress):
    parts = [pivot(progress), ball(progress)]
    return join(KEY, TITLE, intro(), parts + [every_check(parts), limits()])
