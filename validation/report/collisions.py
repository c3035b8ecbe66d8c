"""Report section "collisions": the built-in contact scenes against their closed forms.

Every expected value here is a closed form computed from the scene's own parameters (heights, masses,
sizes, ε, g); the measured value comes from the trajectory and its events. Subsections:

    steps            the lecture's 1.–6. Schritt on one bouncing ball: z(t) against the closed-form apexes, a
                     vertex–face and an edge–edge contact from the narrow phase with their normals, and the
                     Kollisionsart (colliding, resting, separating) of every contact event
    bounces          apex of flight k against h0 ε^(2k) and impact times against t_k, every integrator and dt
    rest             ε = 0.8: the first resting event against t∞, within the bound of the resting speed
    elastic          ε = 1: the apex over 200 bounces
    corner           the box dropped corner first: the first impact's impulse and energy loss, E(t)
    cradles          Newton's cradle: the final velocities of the five balls, with gaps and touching
    two_boxes        edge on edge in free space: p, L about the origin, and the energy loss
    flat             the flat landing, four corners at once: no spin, v⁺ = −ε v⁻
    bullet           nothing tunnels through a thin wall at a large step
    events           the first events of one scene

``section`` is the column of the subsections, each a function of that name that runs its measurement
(``_bounces`` …) and returns its text and figures as a ``Section``, then ``join``; how contact is simulated is in
docs/contact.md, which the text links to. Wall times (``timed_wall``, shared with the friction and free-flight
sections): the minimum of 2–5 runs with its spread where a run takes at most LONG = timing.ONCE_ABOVE = 1 s,
else one run, and every wall column's header says which (``wall_header``).

Remake: ``rigid report --only collisions`` (about 70 s on two cores; ``WORKLOAD`` sets what runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal

import matplotlib.pyplot as plt
import numpy as np

import reference as rb
from reference.algebra import quat_wxyz_to_matrix
from reference.free_rotation import torque_free_rotation

from .. import builtin, timing
from ..closed_forms import apex_heights, drop_geometry, impact_times, time_of_rest  # noqa: F401
from ..compare import mechanical_energy
from ..plots import outside_legend
from ..timing import Timing, format_seconds, timed_runs
from .common import COLORS, PLOT_FLOOR, Figure, Section, docs_link, join, md_table, remake, sci, timed, verdict

KEY = "collisions"

ALL_INTEGRATORS = ("exact", "rk4", "rkmk4", "splitting", "adaptive", "symplectic_euler", "euler")
# Exact on a parabola: a constant acceleration is integrated without error by these (rk4, rkmk4 and
# splitting are at least second order in x with a constant force; adaptive's DOP853 too), so their bounces
# must meet the same bounds as exact's, apart from round-off.
PARABOLA_EXACT = ("rk4", "rkmk4", "splitting", "adaptive")


@dataclass(frozen=True)
class Workload:
    """What the section runs. The default is the report's; tests pass a smaller one.

    Durations of None are the scene's own.
    """

    bounce_integrators: tuple = ALL_INTEGRATORS
    bounce_dts: tuple = (1e-2, 1e-3)
    fine_dt: float | None = 1e-4  # a third, finer step for the cheap subset below (None: skip)
    fine_integrators: tuple = ("rk4", "symplectic_euler", "euler")
    bounces: int = 4  # apexes k = 1..bounces, impact times k = 1..bounces + 1
    rest_integrators: tuple = ALL_INTEGRATORS
    elastic_runs: tuple = (("exact", None), ("rk4", 1e-2))  # (integrator, dt); rk4 at 1 ms would take ~40 s
    elastic_duration: float | None = None
    corner_integrator: str = "rk4"  # exact refuses it: resting on an edge exerts a torque
    corner_dt: float = 1e-3
    corner_duration: float | None = None
    cradle_integrators: tuple = ("exact", "rk4")
    two_box_integrators: tuple = ("exact", "rk4")
    flat_integrators: tuple = ("exact", "rk4")
    bullet_integrators: tuple = ("exact", "rk4", "euler")
    bullet_dt: float | None = None  # None: the scene's (1e-2 s, the sphere's diameter a hundred times per step)
    events_scene: str = "box-flat-drop"
    events_integrator: str = "exact"
    events_rows: int = 8


WORKLOAD = Workload()

# --- wall times -----------------------------------------------------------------------------------
# Every wall time of the collisions, friction and free-flight tables is the minimum of at least MIN_RUNS timed
# runs, with its slowest run (the spread), as everywhere in the report (``timing.timed_runs``), wherever one run
# takes at most LONG s. A run of at most CHEAP_RUN s is timed after an untimed warm-up, up to WALL_REPEATS times
# while they stay within WALL_BUDGET s; a longer one counts its first run (its first-call costs are then small
# beside it) and is run once more: MIN_RUNS runs, one more than it needs for its result. A run over LONG s is
# timed once, and its cell and note say so.
CHEAP_RUN = 0.25  # s
WALL_REPEATS = 5
WALL_BUDGET = 2 * CHEAP_RUN  # s: the repeats of a cheap run stop here (a run over CHEAP_RUN gets MIN_RUNS only)
MIN_RUNS = 2  # the fewest timed runs a wall time of a run up to LONG s is the minimum of
LONG = timing.ONCE_ABOVE  # s: a run over this is timed once (the report's one rule, ``timing.ONCE_ABOVE``)
REPORT_MINUTES = 10  # the whole report's budget, min


def timed_wall(fn, *args, **kwargs):
    """(fn(*args, **kwargs), ``Timing``): the minimum and spread of MIN_RUNS to WALL_REPEATS runs where one takes
    at most LONG s, else that one run (Timing.runs = 1)."""
    return timed_runs(lambda: fn(*args, **kwargs), WALL_REPEATS, budget=WALL_BUDGET, long_run=CHEAP_RUN,
                      at_least=MIN_RUNS, once_over=LONG)


def wall_fields(timing):
    """A row's wall time for results.json: {"seconds": the minimum, "seconds_max": the slowest run, "runs"}."""
    return {"seconds": timing.min, "seconds_max": timing.max, "runs": timing.runs}


def wall_timing(row):
    """The ``Timing`` of a row written by ``wall_fields``."""
    return Timing(row["seconds"], row.get("seconds_max", row["seconds"]), row.get("runs", 1))


def _runs_span(timings):
    """"5 runs" or "2–5 runs": how many runs the repeated wall times of ``timings`` are the minimum of."""
    counts = sorted({t.runs for t in timings if t.runs > 1})
    return f"{counts[0]} runs" if len(counts) == 1 else f"{counts[0]}–{counts[-1]} runs"


def wall_kind(timings):
    """How a column of wall times was taken: "one run" where every run was timed once, "min of 5 runs" (or "min
    of 2–5 runs") where every one was repeated, "min of 2–5 runs or one run" where the column has both."""
    timings = list(timings)
    if all(t.runs == 1 for t in timings):
        return "one run"
    return f"min of {_runs_span(timings)}" + (" or one run" if any(t.runs == 1 for t in timings) else "")


def wall_header(timings, name="wall"):
    """A wall column's header, saying how its cells were timed (``wall_kind``): "wall [s], one run" (cells in
    seconds), else "wall, min of 5 runs" (each cell with its unit, spread and runs: ``wall_cell``)."""
    kind = wall_kind(timings)
    return f"{name} [s], {kind}" if kind == "one run" else f"{name}, {kind}"


def wall_cell(timing, timings):
    """One cell of the column ``wall_header(timings)`` heads: the seconds alone under "one run", else the
    minimum with its spread and number of runs (``timing.format_seconds``; a single run: "4.2 s, 1 run")."""
    if all(t.runs == 1 for t in timings):
        return f"{timing.min:.2f}"
    return format_seconds(timing)


def _why_once():
    """Why a run over LONG s is timed once, as every single-run wall time says it."""
    return f"the report must stay under {REPORT_MINUTES} minutes"


def wall_text(timing):
    """A wall time in prose: "4.23 s of wall time, one run on this machine (over 1 s: …)", or "wall time min
    25.1 ms, spread 25.1–26.0 ms over 5 runs"."""
    if timing.runs == 1:
        return (f"{timing.min:.2f} s of wall time, one run on this machine (over {LONG:g} s: timed once, because "
                f"{_why_once()})")
    return f"wall time {format_seconds(timing)}"


def wall_note(timings, name="wall", again=False):
    """What a table's text says of its column ``name`` of wall times: repeated runs, single runs, or both.

    The rule (how many runs, after which warm-up, within which budget) is said once per section, under its first
    table with a wall column; ``again=True`` for each later one: then only how many runs this table's cells are
    the minimum of, "as above"."""
    timings = list(timings)
    if all(t.runs == 1 for t in timings) and again:
        return (f"*{name}* is one run of each: every run here takes over {LONG:g} s, timed as above: once, because "
                f"{_why_once()}.")
    if all(t.runs == 1 for t in timings):
        return (f"*{name}* is one run of each on this machine, not a minimum of repeats: every run here takes "
                f"over {LONG:g} s, and is timed once because {_why_once()}.")
    if again:
        single = f", or one run where a run takes over {LONG:g} s" if any(t.runs == 1 for t in timings) else ""
        return f"*{name}* is the minimum of {_runs_span(timings)}{single}, timed as above."
    rule = (f"*{name}* is the minimum of {_runs_span(timings)} on this machine, with the spread to the slowest "
            f"(a run of at most {CHEAP_RUN:g} s: {MIN_RUNS} to {WALL_REPEATS} runs after an untimed warm-up, as many "
            f"as fit in {WALL_BUDGET:g} s; a longer one: its first run and "
            f"{'one' if MIN_RUNS == 2 else MIN_RUNS - 1} more)")
    if any(t.runs == 1 for t in timings):
        return rule + f"; a run over {LONG:g} s is timed once (\"1 run\"), because {_why_once()}."
    return rule + "."


# --- bounds ---------------------------------------------------------------------------------------
# Each table says whether a run meets its bound; the reasons. `exact` advances closed forms from impact to
# impact: round-off only (1e-12). The integrators exact on a parabola err only where an impact is placed inside
# a step, to the contact distance TOL_TOUCH·(ρa + ρb) = 1e-9 of the pair's size (~1e-10 s at these speeds):
# 1e-9 s for times; 1e-6 relative for apexes still catches a Stoßzahl ε off by 1e-6 (apex k moves by
# 2k·δε/ε). The first-order euler and symplectic_euler are shown with their error and not held to a bound.
BOUND_APEX = 1e-6  # relative, apex k = 1..4, integrators exact on a parabola
BOUND_IMPACT_TIME = 1e-9  # s, impact times, integrators exact on a parabola
BOUND_EXACT = 1e-12  # exact: apex (relative) and impact times (s)
BOUND_ELASTIC_APEX = 1e-6  # relative, ε = 1, over 200 bounces: 200 impacts' round-off and placement, with room
BOUND_REST_EXACT = 1e-6  # s: the slack of the rest time, for every run, and how close exact comes to rest at t∞
# (above what the impacts before it add: each placed to ≤ BOUND_IMPACT_TIME, ≤ 136 of them in ball-drop, ~1e-7 s,
# and exact's own early rest 2ε v_rest/(g(1 − ε)) ≈ 8e-8 s at its v_rest ≈ 1e-7 m/s)
BOUND_CRADLE = 1e-9  # m/s: the cradle's final velocities (round-off of the impulse solves, with room)
BOUND_CONSERVED = 1e-12  # relative: p and L of the two boxes, and their energy loss against the closed form
# (an impulse pair changes neither p nor L in exact arithmetic: round-off only)
BOUND_FLAT_SPIN = 1e-9  # rad/s: |ω| after the flat landing (four equal impulses: their torques cancel exactly)
BOUND_FLAT_RATIO = 1e-9  # v⁺/v⁻ of the flat landing against −ε
# Each bound's reason, in the words the text prints beside it (where the bound is used).
WHY = {
    "rest": "ten times the ~1e-7 s that the impacts before the rest (each placed to 1e-9 s) and exact's own "
            "early rest (at its v_rest ≈ 1e-7 m/s) add up to",
    "elastic": "the round-off and placement of 200 impacts, each placed to 1e-9 of the pair's size, with room",
    "cradle": "round-off of the impulse solves, with room",
    "conserved": "an impulse pair changes neither p nor L in exact arithmetic, and the loss is the closed form "
                 "from the same state: round-off only",
    "flat": "the four equal impulses cancel their torques exactly, so both are round-off; a corner left out of "
            "the simultaneous impact would leave an O(1) spin and ratio error",
}
# A rise of T + V between two samples below this fraction of E(0) is round-off (each step adds ~1e-16 of it; a
# thousand steps between impacts leave ~1e-13): the corner-energy caption calls such rises round-off.
ROUNDOFF_ENERGY = 1e-12
# The corner drop's description prints its closed form to 6 significant digits: agreement to half a unit
# in the last digit is all a comparison with the printed value can show.
DESCRIPTION_DIGITS = 6
# The box-corner-drop description's closed form of the first impact: s, m/s, N s, J.
CORNER_DESCRIPTION = {"time": 0.319275, "impact_speed": 3.13209, "impulse": 3.61477, "energy_change": -2.83045}
FIRST_ORDER = ("euler", "symplectic_euler")  # not exact on a parabola: shown with their error, held to no bound

BOUNCE_OUTPUT_DT = 1e-3  # s: the shortest flight measured (ε = 0.5, k = 4: 2ε⁴t1 = 54 ms) has ~50 samples
REST_OUTPUT_DT = 1e-3  # s: fine enough to see the last bounces before t∞
REST_WINDOW = (0.6, 0.3)  # s before and after t∞ that the rest figure shows (the last bounces, then the rest)


# --- closed forms ---------------------------------------------------------------------------------


def rest_bound(eps, g, v_rest):
    """2ε v_rest / (g (1 − ε)), s: how much earlier than t∞ a ball may rest that stops bouncing below v_rest
    (the flights left out: 2v/g for v = ε v_rest, ε² v_rest, …)."""
    return 2.0 * eps * v_rest / (g * (1.0 - eps))


def effective_inverse_mass(m, J_inv, r, n):
    """w = 1/m + (r × n)ᵀ J⁻¹ (r × n), 1/kg: the slide's denominator for one body (0 for a static one).

    m: kg (inf if static); J_inv: (3, 3) world, 1/(kg m²); r: (3,) contact point − COM, m; n: (3,) unit normal.
    Written out here rather than taken from ``reference.collision.impulse``, so that the expected value does
    not come from the code it checks.
    """
    rn = np.cross(r, n)
    return (0.0 if not math.isfinite(m) else 1.0 / m) + float(rn @ J_inv @ rn)


# --- measuring a trajectory -----------------------------------------------------------------------


def flights(traj, body, end_time):
    """(start, end) of each flight of ``body``: from each of its colliding events to its next event of any
    kind (a later impact or a landing), or to ``end_time``."""
    name = traj.names[body]
    times = [e.time for e in traj.events if name in e.bodies]
    starts = [e.time for e in traj.events if name in e.bodies and e.classification == "colliding"]
    out = []
    for s in starts:
        later = [t for t in times if t > s]
        out.append((s, min(later) if later else end_time))
    return out


def apex_at_mid_flight(traj, body, flight, g, bottom_offset):
    """The apex of a flight, z − offset + v_z²/(2g) at the sample nearest its middle (for a parabola every
    sample of the flight gives the apex exactly; the middle one is farthest from the impacts). NaN if no
    sample lies inside the flight."""
    start, end = flight
    inside = np.flatnonzero((traj.t > start) & (traj.t < end))
    if inside.size == 0:
        return float("nan")
    i = inside[np.argmin(np.abs(traj.t[inside] - 0.5 * (start + end)))]
    vz = traj.p[i, body, 2] / traj.m[body]
    return float(traj.x[i, body, 2] - bottom_offset + vz * vz / (2.0 * g))


def colliding_times(traj, body):
    name = traj.names[body]
    return np.array([e.time for e in traj.events if name in e.bodies and e.classification == "colliding"])


def _padded(values, n):
    out = np.full(n, np.nan)
    out[: min(n, len(values))] = values[:n]
    return out


def state_at(traj, i, t, gravity):
    """The free flight from sample i to time t (no impact in between): x, R, p, L, J⁻¹ (world) and ω of
    every body, (N, 3) or (N, 3, 3); zero J⁻¹ and ω for static bodies.

    x ← x + v τ + ½ g τ², p ← p + m g τ, L fixed, R by the exact torque-free rotation (τ = t − t_i).
    """
    tau = t - traj.t[i]
    dyn = np.isfinite(traj.m)
    g = np.where(dyn[:, None], np.asarray(gravity, dtype=float)[None, :], 0.0)
    v = np.where(dyn[:, None], traj.p[i] / np.where(dyn, traj.m, 1.0)[:, None], 0.0)
    x = traj.x[i] + v * tau + 0.5 * g * tau * tau
    p = traj.p[i] + np.where(dyn, traj.m, 0.0)[:, None] * g * tau
    R = np.array(traj.R[i])
    J_inv = np.zeros((len(traj.names), 3, 3))
    for k in np.flatnonzero(dyn):
        if np.any(traj.L[i, k]):
            R[k] = torque_free_rotation(traj.J0[k], traj.R[i, k], traj.L[i, k], np.array([tau]))[0]
        J_inv[k] = R[k] @ np.linalg.inv(traj.J0[k]) @ R[k].T
    omega = np.einsum("nij,nj->ni", J_inv, traj.L[i])
    return x, R, p, traj.L[i], J_inv, omega


def bracket(traj, t):
    """Indices of the samples just before and just after time t."""
    after = int(np.searchsorted(traj.t, t, side="right"))
    return after - 1, after


def angular_momentum_about_origin(traj, k):
    """Σ (x × p + L) of all bodies at sample k, and its scale Σ (|x||p| + |L|) for relative errors."""
    x, p, L = traj.x[k], traj.p[k], traj.L[k]
    return np.sum(np.cross(x, p) + L, axis=0), float(np.sum(np.linalg.norm(x, axis=1) * np.linalg.norm(p, axis=1)
                                                           + np.linalg.norm(L, axis=1)))


# --- formatting -----------------------------------------------------------------------------------


_e, _verdict, _table = sci, verdict, md_table  # common formatting


def _dt_cell(row):
    """A table's dt cell: the run's step, s, or — for exact, which takes no step (its dt sets the output grid)."""
    return "—" if row["integrator"] == "exact" else f"{row['dt']:g}"


# --- subsections ----------------------------------------------------------------------------------


def _bounces(progress, w):
    """Apex and impact-time errors of every integrator and dt, for ε = 0.5 and 0.9."""
    K = w.bounces
    runs = [(name, dt) for dt in w.bounce_dts for name in w.bounce_integrators]
    if w.fine_dt is not None:
        runs += [(name, w.fine_dt) for name in w.fine_integrators]
    results = {}
    for scene_name in ("bouncing-ball-05", "bouncing-ball-09"):
        scene = builtin.resolve(scene_name).replace(output_dt=BOUNCE_OUTPUT_DT)
        ball, h0, g, eps, radius, plane_z = drop_geometry(scene)
        t_k = impact_times(h0, g, eps, K + 2)
        h_k = apex_heights(h0, eps, K)
        duration = 0.5 * (t_k[K] + t_k[K + 1])  # mid-way through flight K + 1: impacts 1..K+1 happen
        rows = []
        for name, dt in runs:
            progress(f"collisions: {scene_name} {name} dt={dt:g}")
            traj, timing = timed_wall(rb.simulate, scene, integrator=name, dt=dt, duration=duration)
            fl = flights(traj, ball, traj.t[-1])[:K]
            apex = _padded([apex_at_mid_flight(traj, ball, f, g, radius + plane_z) for f in fl], K)
            apex_err = np.abs(apex / h_k - 1.0)
            time_err = np.abs(_padded(colliding_times(traj, ball), K + 1) - t_k[: K + 1])
            if name == "exact":
                ok = bool(np.all(apex_err <= BOUND_EXACT) and np.all(time_err <= BOUND_EXACT))
            elif name in FIRST_ORDER:
                ok = None
            else:
                ok = bool(np.all(apex_err <= BOUND_APEX) and np.all(time_err <= BOUND_IMPACT_TIME))
            rows.append({"integrator": name, "dt": dt, "apex_relative_error": apex_err.tolist(),
                         "impact_time_error": time_err.tolist(), **wall_fields(timing), "meets_bound": ok})
        results[eps] = {"scene": scene_name, "h0": h0, "g": g, "t1": float(t_k[0]),
                        "impact_times": t_k[: K + 1].tolist(), "apexes": h_k.tolist(), "duration": duration,
                        "runs": rows}

    dts = sorted({dt for _, dt in runs}, reverse=True)
    figs = {}
    for what, ylabel in (("apex_relative_error", "|apex / (h0 ε^(2k)) − 1|"),
                         ("impact_time_error", "|τ_k − t_k| [s]")):
        fig, axes = plt.subplots(len(results), len(dts), figsize=(3.6 * len(dts) + 1.6, 3.2 * len(results)),
                                 sharey=True, squeeze=False, layout="constrained")
        for r, (eps, res) in enumerate(results.items()):
            for c, dt in enumerate(dts):
                ax = axes[r, c]
                for row in res["runs"]:
                    if row["dt"] != dt:
                        continue
                    y = np.asarray(row[what])
                    k = np.arange(1, len(y) + 1)
                    ax.semilogy(k, np.maximum(y, PLOT_FLOOR), color=COLORS[row["integrator"]], lw=1,
                                label=row["integrator"], **OVERLAP_STYLE.get(row["integrator"], {"marker": "o",
                                                                                                 "ms": 4}))
                ax.set_title(f"ε = {eps:g}, dt = {dt:g} s", fontsize=9)
                ax.set_xlabel("bounce k" if what.startswith("apex") else "impact k")
                ax.set_xticks(np.arange(1, (K if what.startswith("apex") else K + 1) + 1))
                if c == 0:
                    ax.set_ylabel(ylabel)
        outside_legend(fig, axes.ravel())
        figs[what] = fig
    return results, figs["apex_relative_error"], figs["impact_time_error"]


# Two pairs of methods lie on one another on the bounces, so on a log axis one line would hide the other; the one
# drawn on top is dashed with open markers, and the caption says how close they are (``overlap``):
# symplectic_euler over the lecture's euler (both first order; measured: within 1 % at dt = 1e-4 s, 6 % at 1e-3 s,
# 24 % at 1e-2 s), and rkmk4 over rk4 (the same RK4 tableau for the translation: the same parabola, the same
# impacts, to the last digit).
OVERLAP_STYLE = {"symplectic_euler": {"marker": "s", "ms": 7, "mfc": "none", "ls": "--", "zorder": 3},
                 "rkmk4": {"marker": "D", "ms": 7, "mfc": "none", "ls": "--", "zorder": 3}}
OVERLAPS = (("symplectic_euler", "euler"), ("rkmk4", "rk4"))  # (drawn on top, underneath)


def overlap(res_by_eps, what, name, under):
    """{dt: the largest relative difference between ``name``'s and ``under``'s ``what`` (apex or impact-time
    errors) over both ε and every bounce where both are finite (two zeros: no difference)}, for each dt where
    both were run."""
    worst = {}
    for res in res_by_eps.values():
        rows = {(r["integrator"], r["dt"]): np.asarray(r[what], dtype=float) for r in res["runs"]}
        for (n, dt), a in rows.items():
            b = rows.get((under, dt))
            if n != name or b is None:
                continue
            both = np.isfinite(a) & np.isfinite(b)
            ok = both & (b != 0)
            diff = [np.abs(a[ok] / b[ok] - 1.0)] + [np.zeros(int(np.sum(both & (a == 0) & (b == 0))))]
            diff = np.concatenate(diff)
            if diff.size:
                worst[dt] = max(worst.get(dt, 0.0), float(np.max(diff)))
    return worst


def euler_overlap(res_by_eps, what):
    """``overlap`` of symplectic_euler over the lecture's euler."""
    return overlap(res_by_eps, what, "symplectic_euler", "euler")


def _rest(progress, w):
    """ε = 0.8 (ball-drop): the time of the first resting event against t∞."""
    scene = builtin.resolve("ball-drop").replace(output_dt=REST_OUTPUT_DT)
    ball, h0, g, eps, radius, plane_z = drop_geometry(scene)
    t_inf = time_of_rest(h0, g, eps)
    rows, curves = [], {}
    for name in w.rest_integrators:
        progress(f"collisions: ball-drop {name}")
        traj, timing = timed_wall(rb.simulate, scene, integrator=name)
        v_rest = traj.meta["contact"]["resting_speed"]
        bound = rest_bound(eps, g, v_rest)
        name_ball = traj.names[ball]
        resting = [e.time for e in traj.events if name_ball in e.bodies and e.classification == "resting"]
        t_rest = resting[0] if resting else None
        row = {"integrator": name, "resting_speed": v_rest, "bound": bound, "t_rest": t_rest, **wall_fields(timing),
               "events": len(traj.events)}
        if t_rest is not None:
            after = traj.t > t_rest
            drift = float(np.max(np.abs(traj.x[after, ball] - traj.x[after, ball][0]))) if np.any(after) else 0.0
            early = t_inf - t_rest
            within = bool(-BOUND_REST_EXACT <= early <= bound + BOUND_REST_EXACT) and (
                name != "exact" or abs(early) <= BOUND_REST_EXACT)
            row.update(early=early, drift_after_rest=drift, rest_seconds=float(traj.t[-1] - t_rest),
                       within=None if name in FIRST_ORDER else within)
        else:
            speeds = [abs(e.v_rel_before) for e in traj.events if name_ball in e.bodies][-5:]
            row.update(last_impact_speed=float(np.mean(speeds)) if speeds else None,
                       euler_equilibrium=g * traj.meta["dt"] / (1.0 - eps),
                       within=None if name in FIRST_ORDER else False)
        rows.append(row)
        curves[name] = (traj.t, traj.x[:, ball, 2] - radius - plane_z)
    t0, t1 = t_inf - REST_WINDOW[0], t_inf + REST_WINDOW[1]
    fig, ax = plt.subplots(figsize=(9, 3.4), layout="constrained")
    for name, (t, z) in curves.items():
        sel = (t > t0) & (t < t1)
        ax.plot(t[sel], z[sel] * 1e3, color=COLORS[name], lw=1, label=name)
    ax.axvline(t_inf, color="k", ls=":", lw=1, label="t∞ (closed form)")
    ax.set_xlim(t0, t1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("bottom height [mm]")
    ax.set_title(f"ball-drop (ε = {eps:g}): t = {t0:.3g} … {t1:.3g} s of {float(scene.duration):g} s, around "
                 f"t∞ = {t_inf:.6f} s; dt = {scene.dt:g} s", fontsize=9)
    outside_legend(fig, ax, fontsize=8)
    return {"t_inf": t_inf, "eps": eps, "g": g, "dt": scene.dt, "duration": float(scene.duration),
            "window": [t0, t1], "runs": rows}, fig


def rest_caption(res):
    """What to look at in the rest figure, with its numbers: which runs rest within their bound of t∞ and how
    early, and what the first-order ones do instead."""
    runs = {r["integrator"]: r for r in res["runs"]}
    meet = [n for n, r in runs.items() if r["within"]]
    t0, t1 = res["window"]
    parts = [f"Bottom height of the ball in ball-drop, t = {t0:.3g} … {t1:.3g} s of its {res['duration']:g} s "
             "(the last bounces before t∞, dotted). "]
    if meet:
        worst = max((runs[n] for n in meet), key=lambda r: r["early"])
        parts.append(f"Look at {', '.join(meet)} lying on one another (the last drawn on top) and coming to rest "
                     f"at most {worst['early']:.1e} s before t∞, within the bound 2ε v_rest/(g(1 − ε)) "
                     f"({worst['bound']:.1e} s at v_rest = {worst['resting_speed']:.3g} m/s)")
        if "exact" in runs and runs["exact"]["t_rest"] is not None:
            parts.append(f"; exact rests {abs(runs['exact']['early']):.1e} s from t∞")
        parts.append(". ")
    for n, r in runs.items():
        if n in meet:
            continue
        if r["t_rest"] is None:
            parts.append(f"{n} never rests: it keeps bouncing" + (
                f", its impacts settling near g·dt/(1 − ε) = {r['euler_equilibrium']:.3g} m/s. " if n == "euler"
                else ". "))
        elif n in FIRST_ORDER:
            parts.append(f"{n} (first order, held to no bound) rests {r['early']:.3g} s before t∞. ")
        else:
            parts.append(f"{n} misses its bound: it rests {r['early']:.3g} s before t∞. ")
    return "".join(parts) + f"Remake: {remake(KEY)}."


def _elastic(progress, w):
    """ε = 1: the apex of every flight over 200 bounces, and the impact times t1 (2k − 1)."""
    scene = builtin.resolve("elastic-ball")
    ball, h0, g, eps, radius, plane_z = drop_geometry(scene)
    rows, curves = [], {}
    for name, dt in w.elastic_runs:
        progress(f"collisions: elastic-ball {name}" + ("" if dt is None else f" dt={dt:g}"))
        traj, timing = timed_wall(rb.simulate, scene, integrator=name, dt=dt, duration=w.elastic_duration)
        fl = flights(traj, ball, traj.t[-1])
        apex = np.array([apex_at_mid_flight(traj, ball, f, g, radius + plane_z) for f in fl])
        dev = np.abs(apex / h0 - 1.0)
        hits = colliding_times(traj, ball)
        t_k = impact_times(h0, g, eps, len(hits))
        rows.append({"integrator": name, "dt": traj.meta["dt"], "bounces": len(hits),
                     "max_apex_deviation": float(np.nanmax(dev)) if dev.size else None,
                     "max_impact_time_error": float(np.max(np.abs(hits - t_k))) if hits.size else None,
                     **wall_fields(timing),
                     "meets_bound": bool(dev.size and np.nanmax(dev) <= BOUND_ELASTIC_APEX)})
        curves[f"{name}, dt = {traj.meta['dt']:g} s" if name != "exact" else name] = (name, dev)
    fig, ax = plt.subplots(figsize=(9, 3.2), layout="constrained")
    for label, (name, dev) in curves.items():
        ax.semilogy(np.arange(1, len(dev) + 1), np.maximum(dev, PLOT_FLOOR), ".", ms=3, color=COLORS[name],
                    label=label)
    ax.axhline(BOUND_ELASTIC_APEX, color="grey", ls="--", lw=0.8, label=f"bound {BOUND_ELASTIC_APEX:g}")
    ax.set_xlabel("bounce k")
    ax.set_ylabel("|apex / h0 − 1|")
    ax.set_title("elastic-ball (ε = 1): apex after every bounce", fontsize=9)
    outside_legend(fig, ax, fontsize=8, markerscale=3)
    return {"h0": h0, "duration": float(scene.duration if w.elastic_duration is None else w.elastic_duration),
            "runs": rows}, fig


def elastic_caption(res):
    """What to look at in the elastic figure: how far below its bound every apex stays."""
    devs = [r["max_apex_deviation"] for r in res["runs"] if r["max_apex_deviation"] is not None]
    bounces = max((r["bounces"] for r in res["runs"]), default=0)
    if not devs:
        return f"Apex deviation after each of the elastic ball's bounces (none measured). Remake: {remake(KEY)}."
    worst = max(devs)
    decades = math.floor(math.log10(BOUND_ELASTIC_APEX / worst)) if worst > 0 else None
    below = f", {decades} decades under the dashed bound {BOUND_ELASTIC_APEX:g}" if decades else ""
    return (f"Apex deviation |apex/h0 − 1| after each of the elastic ball's {bounces} bounces. Look at every "
            f"apex of every run staying within {worst:.1e} of h0{below}: at ε = 1 each impact gives back "
            f"the energy it takes, to round-off, and the apex h0 with it. Remake: {remake(KEY)}.")


def matches_written(measured, written):
    """Whether ``measured`` agrees with a number as the description writes it to half a unit in its last written
    digit: |measured − written| ≤ ½ · 10^(exponent of its last digit), i.e. ``measured`` rounds to ``written``
    (3.614771925 against 3.61478: 8.1e-6 > 5e-6, no). The digits are ``written``'s shortest repr, as the
    description prints it; a NaN never matches."""
    if not math.isfinite(measured):
        return False
    digits = Decimal(repr(float(written)))
    half_unit = Decimal(5).scaleb(digits.as_tuple().exponent - 1)
    return bool(abs(Decimal(float(measured)) - digits) <= half_unit)


def description_misprints(c):
    """[(quantity, written, closed form)] for each row of the corner table whose description number is not the
    closed form (from the state) rounded to the written digits (``matches_written``)."""
    desc = c["description"]
    rows = (("impact time", "time", c["t1_closed"]), ("|v_rel⁻|", "impact_speed", -c["v_rel_before_closed"]),
            ("Δp", "impulse", c["impulse_closed"]), ("ΔE", "energy_change", c["energy_change_closed"]))
    return [(q, desc[key], closed) for q, key, closed in rows
            if not c["matches_description"][key] and not matches_written(closed, desc[key])]


def _corner(progress, w):
    """The box dropped corner first: the first impact against the closed form, and E(t)."""
    scene = builtin.resolve("box-corner-drop")
    body = scene.bodies[0]
    g = np.asarray(scene.gravity, dtype=float)
    eps = float(scene.contact.restitution)
    R0 = quat_wxyz_to_matrix(body.orientation)
    half = 0.5 * np.asarray(body.size)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    z_low = float(np.min(body.position[2] + corners @ R0[2]))  # lowest corner above the plane z = 0
    t1 = math.sqrt(2.0 * z_low / -g[2])

    name = w.corner_integrator
    progress(f"collisions: box-corner-drop {name} dt={w.corner_dt:g}")
    traj, seconds = timed(rb.simulate, scene, integrator=name, dt=w.corner_dt, duration=w.corner_duration)
    E = mechanical_energy(scene, traj)
    first = next(e for e in traj.events if e.classification == "colliding")
    before, after = bracket(traj, first.time)
    others = [e for e in traj.events if first.time < e.time <= traj.t[after]]
    x, R, p, L, J_inv, omega = state_at(traj, before, first.time, g)
    n = np.asarray(first.normal)
    r = np.asarray(first.point) - x[0]
    v_minus = float(n @ (p[0] / traj.m[0] + np.cross(omega[0], r)))  # the ground is at rest
    w_a = effective_inverse_mass(traj.m[0], J_inv[0], r, n)
    impulse_closed = (1.0 + eps) * -v_minus / w_a
    dE_closed = -(1.0 - eps**2) * v_minus**2 / (2.0 * w_a)
    dE_measured = float(E[after] - E[before]) if not others else float("nan")
    desc = CORNER_DESCRIPTION
    # resting energy: on the face whose normal ends up vertical, the COM is that half-size above the plane
    up = int(np.argmax(np.abs(traj.R[-1, 0][2])))
    E_rest = float(traj.m[0] * -g[2] * half[up])
    rises = np.diff(E)
    late = traj.t[-1] - 0.5
    data = {
        "integrator": name, "dt": traj.meta["dt"], "seconds": seconds, "events": len(traj.events),
        "first_time": first.time, "t1_closed": t1, "first_kind": first.kind,
        "lever_arm": r.tolist(), "v_rel_before": first.v_rel_before, "v_rel_before_closed": v_minus,
        "impact_speed_closed": -g[2] * t1, "w": w_a,
        "impulse": first.impulse, "impulse_closed": impulse_closed,
        "energy_change": dE_measured, "energy_change_closed": dE_closed, "description": desc,
        "matches_description": {
            "time": matches_written(first.time, desc["time"]),
            "impact_speed": matches_written(-first.v_rel_before, desc["impact_speed"]),
            "impulse": matches_written(first.impulse, desc["impulse"]),
            "energy_change": matches_written(dE_measured, desc["energy_change"])},
        "max_energy_rise_between_samples": float(np.max(rises)), "E_end": float(E[-1]), "E_rest_face": E_rest,
        "colliding_events_last_half_second": sum(1 for e in traj.events if e.time > late
                                                 and e.classification == "colliding"),
        "omega_end": float(np.linalg.norm(traj.omega()[-1, 0])),
    }
    changed = np.flatnonzero(rises != 0.0)
    data["last_energy_change"] = float(traj.t[1:][changed[-1]]) if changed.size else 0.0
    data["duration"], data["E_start"] = float(traj.t[-1]), float(E[0])
    fig, (ax, axd) = plt.subplots(1, 2, figsize=(11, 3.4), sharex=True, layout="constrained")
    ax.plot(traj.t, E, color=COLORS.get(name, "k"), lw=1, label="T + V")
    ax.axhline(E_rest, color="grey", ls="--", lw=0.8, label="at rest on a face")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("T + V [J]")
    ax.set_title(f"box-corner-drop, {name}, dt = {traj.meta['dt']:g} s", fontsize=9)
    up_, down = rises > 0.0, rises < 0.0  # unchanged samples (free flight, rest) are left out of the log plot
    axd.semilogy(traj.t[1:][up_], rises[up_], ".", ms=2, color="tab:red", label="rise between samples")
    axd.semilogy(traj.t[1:][down], -rises[down], ".", ms=2, color="0.35", label="drop between samples")
    axd.axvline(data["last_energy_change"], color="k", ls=":", lw=0.8, label="last change of E")
    axd.set_xlabel("t [s]")
    axd.set_ylabel("|E(tᵢ) − E(tᵢ₋₁)| [J]")
    axd.set_title(f"energy change between samples: none after t = {data['last_energy_change']:.3g} s",
                  fontsize=9)
    ax.set_xlim(0.0, data["duration"])  # both panels, the whole run (shared x)
    outside_legend(fig, (ax, axd), fontsize=8, markerscale=4)
    return data, fig


def corner_caption(c):
    """What to look at in the corner-energy figure, and where its right panel's points stop."""
    rise = max(c["max_energy_rise_between_samples"], 0.0)
    note = ", round-off" if rise <= ROUNDOFF_ENERGY * c["E_start"] else ""
    return (f"Mechanical energy of the corner-first drop ({c['integrator']}, dt = {c['dt']:g} s) over the whole "
            f"run, t = 0 … {c['duration']:g} s. Look at T + V falling only in steps, at the impacts, to the dashed "
            f"level at rest on a face ({c['E_end']:.4f} J against {c['E_rest_face']:.4f} J), and never rising "
            f"between samples by more than {rise:.1e} J (red{note}). Right: every sample where E changes; none "
            f"changes after t = {c['last_energy_change']:.3g} s (dotted): T + V is constant from there, so the "
            f"right panel is empty from there to {c['duration']:g} s. "
            f"Remake: {remake(KEY)}.")


def _cradles(progress, w):
    """Newton's cradle, with gaps and touching: final velocities against the closed form (0, 0, 0, 0, v0)."""
    out = {}
    for scene_name in ("cradle-gaps", "cradle-touching"):
        scene = builtin.resolve(scene_name)
        v0 = float(scene.bodies[0].velocity[0])
        xs = np.array([b.position[0] for b in scene.bodies])
        radius = scene.bodies[0].radius
        gaps = np.diff(xs) - 2.0 * radius  # m, between neighbours
        t_hits = np.cumsum(gaps) / v0  # each impact hands v0 on; the next ball then closes its gap
        expected = np.zeros(len(scene.bodies))
        expected[-1] = v0
        rows = []
        for name in w.cradle_integrators:
            progress(f"collisions: {scene_name} {name}")
            traj, seconds = timed(rb.simulate, scene, integrator=name)
            v = traj.p[-1, :, 0] / traj.m
            E = traj.kinetic_energy().sum(axis=1)
            P = traj.p.sum(axis=1)
            times = np.array([e.time for e in traj.events if e.classification == "colliding"])
            rows.append({"integrator": name, "dt": traj.meta["dt"], "velocities": v.tolist(),
                         "max_velocity_error": float(np.max(np.abs(v - expected))),
                         "momentum_error": float(np.max(np.abs(P[:, 0] / P[0, 0] - 1))),
                         "energy_error": float(np.max(np.abs(E / E[0] - 1))),
                         "impact_times": times.tolist(),
                         "impact_time_error": float(np.max(np.abs(times - t_hits))) if (
                             scene_name == "cradle-gaps" and len(times) == len(t_hits)) else None,
                         "events": len(traj.events), "seconds": seconds, "duration": float(traj.t[-1]),
                         "meets_bound": bool(np.max(np.abs(v - expected)) <= BOUND_CRADLE)})
        out[scene_name] = {"v0": v0, "gaps": gaps.tolist(), "impact_times_closed": t_hits.tolist(), "runs": rows}
    return out


def _two_boxes(progress, w):
    """Edge on edge in free space: Δp, ΔL about the origin, and ΔT against −(1 − ε²)(v_rel⁻)²/(2(wa + wb))."""
    scene = builtin.resolve("boxes-edge-on-edge")
    eps = float(scene.contact.restitution)
    up, lo = scene.bodies
    # the closed form of the description: the lowest edge of "upper" (along x; its 45° cross-section in y–z)
    # meets the highest edge of "lower" (along y; cross-section in x–z), approaching at the speed difference
    gap = (up.position[2] - lo.position[2]) - 0.5 * math.hypot(up.size[1], up.size[2]) \
        - 0.5 * math.hypot(lo.size[0], lo.size[2])
    v_closing = float(up.velocity[2] - lo.velocity[2])
    t_closed = gap / -v_closing
    # The ideal geometry: edges exactly along x and y. Lower is hit on its own axis (no lever arm); upper at
    # `lever` along its edge, turning about y, where its moment is m(sx² + sz²)/12 (its y and z moments are
    # equal, sy = sz, so the 45° turn about x leaves it).
    lever = float(lo.position[0] - up.position[0])
    w_ideal = 1.0 / up.mass + lever**2 / (up.mass * (up.size[0] ** 2 + up.size[2] ** 2) / 12.0) + 1.0 / lo.mass
    impulse_ideal = (1.0 + eps) * -v_closing / w_ideal
    g = np.zeros(3)
    rows = []
    for name in w.two_box_integrators:
        progress(f"collisions: boxes-edge-on-edge {name}")
        traj, seconds = timed(rb.simulate, scene, integrator=name)
        hits = [e for e in traj.events if e.classification == "colliding"]
        e = hits[0]
        before, after = bracket(traj, e.time)
        x, R, p, L, J_inv, omega = state_at(traj, before, e.time, g)
        n = np.asarray(e.normal)
        point = np.asarray(e.point)
        ra, rb_ = point - x[0], point - x[1]
        v_rel = float(n @ (p[0] / traj.m[0] + np.cross(omega[0], ra) - p[1] / traj.m[1] - np.cross(omega[1], rb_)))
        wa = effective_inverse_mass(traj.m[0], J_inv[0], ra, n)
        wb = effective_inverse_mass(traj.m[1], J_inv[1], rb_, n)
        dT_closed = -(1.0 - eps**2) * v_rel**2 / (2.0 * (wa + wb))
        T = traj.kinetic_energy().sum(axis=1)
        dT = float(T[after] - T[before])
        P0, P1 = traj.p[before].sum(axis=0), traj.p[after].sum(axis=0)
        p_scale = float(np.sum(np.linalg.norm(traj.p[before], axis=1)))
        dp_rel = float(max(np.linalg.norm(P1 - P0), np.linalg.norm(traj.p[-1].sum(axis=0) - traj.p[0].sum(axis=0)))
                       / p_scale)
        (L0, s0), (L1, s1), (Ls, ss), (Le, se) = (angular_momentum_about_origin(traj, k)
                                                  for k in (before, after, 0, len(traj.t) - 1))
        dL_rel = float(max(np.linalg.norm(L1 - L0), np.linalg.norm(Le - Ls)) / max(s0, s1, ss, se))
        # the ideal crossing: x of the lower box's centre (its edge runs along y), y of the upper's (along x)
        offset = float(math.hypot(point[0] - x[1, 0], point[1] - x[0, 1]))
        dT_rel = abs(dT / dT_closed - 1.0)
        rows.append({"integrator": name, "dt": traj.meta["dt"], "events": len(traj.events), "time": e.time,
                     "time_closed": t_closed,
                     "kind": e.kind, "normal": list(e.normal), "v_rel_before": e.v_rel_before,
                     "v_rel_before_from_state": v_rel, "v_rel_after": e.v_rel_after, "wa": wa, "wb": wb,
                     "impulse": e.impulse, "impulse_closed": (1.0 + eps) * -v_rel / (wa + wb),
                     "energy_change": dT, "energy_change_closed": dT_closed, "energy_relative_error": dT_rel,
                     "momentum_relative_change": dp_rel, "angular_momentum_relative_change": dL_rel,
                     "point_offset_from_ideal_crossing": offset,
                     "seconds": seconds, "duration": float(traj.t[-1]),
                     "meets_bound": bool(dp_rel <= BOUND_CONSERVED and dL_rel <= BOUND_CONSERVED
                                         and dT_rel <= BOUND_CONSERVED)})
    return {"eps": eps, "v_closing": v_closing, "time_closed": t_closed, "w_ideal": w_ideal,
            "duration": float(scene.duration),
            "impulse_ideal": impulse_ideal, "runs": rows}


def _flat(progress, w):
    """The box landing flat: four corners at once, |ω| after and v⁺/v⁻ of the COM against −ε."""
    scene = builtin.resolve("box-flat-drop")
    body = scene.bodies[0]
    eps = float(scene.contact.restitution)
    g = np.asarray(scene.gravity, dtype=float)
    z_low = float(body.position[2] - 0.5 * body.size[2])
    t1 = math.sqrt(2.0 * z_low / -g[2])
    rows = []
    for name in w.flat_integrators:
        progress(f"collisions: box-flat-drop {name}")
        traj, seconds = timed(rb.simulate, scene, integrator=name)
        hits = [e for e in traj.events if e.classification == "colliding"]
        t_hit = hits[0].time
        first = [e for e in hits if e.time == t_hit]
        before, after = bracket(traj, t_hit)
        v_minus = state_at(traj, before, t_hit, g)[2][0, 2] / traj.m[0]
        v_plus = traj.p[after, 0, 2] / traj.m[0] - g[2] * (traj.t[after] - t_hit)  # back along the parabola
        spin_after = float(np.linalg.norm(traj.omega()[after, 0]))
        spin_max = float(np.max(np.linalg.norm(traj.omega()[:, 0], axis=1)))
        ratio = float(v_plus / v_minus)
        impulses = [e.impulse for e in first]
        rows.append({"integrator": name, "dt": traj.meta["dt"], "t1": t_hit, "t1_closed": t1, "contacts": len(first),
                     "impulses_spread": float((max(impulses) - min(impulses)) / max(impulses)),
                     "v_minus": float(v_minus), "v_plus": float(v_plus), "ratio": ratio,
                     "omega_after_first": spin_after, "omega_max": spin_max, "seconds": seconds,
                     "duration": float(traj.t[-1]),
                     "meets_bound": bool(spin_max <= BOUND_FLAT_SPIN and abs(ratio + eps) <= BOUND_FLAT_RATIO)})
    return {"eps": eps, "t1_closed": t1, "v_minus_closed": g[2] * t1, "duration": float(scene.duration),
            "runs": rows}


def _bullet(progress, w):
    """The 1 cm sphere at 100 m/s against a 1 cm wall at a step of many diameters (the scene's dt, or the workload's):
    the impact at the closed-form time, never beyond the face."""
    scene = builtin.resolve("bullet-wall")
    ball, wall = scene.bodies
    eps = float(scene.contact.restitution)
    v0 = float(ball.velocity[0])
    near_face = float(wall.position[0] - 0.5 * wall.size[0])
    t_closed = (near_face - (ball.position[0] + ball.radius)) / v0
    rows = []
    for name in w.bullet_integrators:
        progress(f"collisions: bullet-wall {name}")
        traj, seconds = timed(rb.simulate, scene, integrator=name, dt=w.bullet_dt)
        hits = [e for e in traj.events if e.classification == "colliding"]
        front = traj.x[:, 0, 0] + ball.radius
        rows.append({"integrator": name, "dt": traj.meta["dt"], "impacts": len(hits),
                     "time": hits[0].time if hits else None,
                     "time_error": abs(hits[0].time - t_closed) if hits else None,
                     "contact_point_x": hits[0].point[0] if hits else None,
                     "max_front_x": float(np.max(front)), "v_after": float(traj.p[-1, 0, 0] / traj.m[0]),
                     "seconds": seconds, "duration": float(traj.t[-1]),
                     "stays_in_front": bool(np.all(front <= near_face) and hits)})
    return {"v0": v0, "eps": eps, "near_face": near_face, "time_closed": t_closed,
            "dt": float(scene.dt if w.bullet_dt is None else w.bullet_dt), "duration": float(scene.duration),
            "runs": rows}


def _events_table(progress, w):
    scene = builtin.resolve(w.events_scene)
    progress(f"collisions: {w.events_scene} events ({w.events_integrator})")
    traj = rb.simulate(scene, integrator=w.events_integrator)
    rows = []
    for k, e in enumerate(traj.events[: w.events_rows], 1):
        vec = lambda v: "(" + ", ".join(f"{c:+.4f}" for c in v) + ")"  # noqa: E731
        rows.append([k, f"{e.time:.9f}", f"{e.bodies[0]}, {e.bodies[1]}", e.kind, e.classification, vec(e.point),
                     vec(e.normal), f"{e.v_rel_before:+.6f}", f"{e.v_rel_after:+.6f}", f"{e.impulse:.6f}"])
    return {"scene": w.events_scene, "integrator": w.events_integrator, "events": len(traj.events),
            "duration": float(traj.t[-1]),
            "shown": [dict(e.__dict__) for e in traj.events[: w.events_rows]]}, rows


# --- the lecture's steps on small examples --------------------------------------------------------

STEPS_SCENE = "bouncing-ball-05"
STEPS_INTEGRATOR = "rk4"  # exact on a parabola; at dt = 1 ms its resting speed |g|·dt shows all three classes
STEPS_DURATION = 1.5  # s: past t∞ = 1.285 s, where the ball comes to rest
STEPS_OUTPUT_DT = 1e-3  # s: the last flights last a few ms


def _box_edges(shape, x, R):
    """The 12 edges of a box at pose (x, R) as (2, 3) world segments."""
    verts = x + shape.vertices @ R.T
    return [verts[list(e)] for e in shape.edges]


def _nearest_edge(shape, x, R, point):
    """The edge of ``shape`` at (x, R) nearest to ``point``, as a (2, 3) world segment."""
    def dist(seg):
        a, b = seg
        s = np.clip((point - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        return np.linalg.norm(a + s * (b - a) - point)
    return min(_box_edges(shape, x, R), key=dist)


def contact_examples():
    """Two small configurations through the narrow phase (``narrow_phase.contacts``), one of each kind of the
    slide's 2. Schritt: a box standing on one corner on a slab (vertex–face) and the two boxes of
    boxes-edge-on-edge moved until their edges touch (edge–edge). -> [{"title", "bodies": [(shape, x, R)],
    "contacts": [Contact], "edges": [(2, 3), (2, 3)] or []}], body A first (the normal points from B to A)."""
    from reference.collision import narrow_phase
    from reference.collision.shapes import box

    out = []
    # vertex–face: the corner-drop box (its body diagonal tilted) with its lowest corner on the slab's top face
    corner = builtin.resolve("box-corner-drop").bodies[0]
    a, Ra = box(corner.size), quat_wxyz_to_matrix(corner.orientation)
    xa = np.array([0.0, 0.0, -float(np.min(a.vertices @ Ra.T[:, 2]))])  # lowest corner at z = 0
    b, xb, Rb = box((0.8, 0.6, 0.1)), np.array([0.0, 0.0, -0.05]), np.eye(3)
    found = narrow_phase.contacts(a, xa, Ra, b, xb, Rb, margin=1e-9)
    out.append({"title": "vertex–face: n = the face's normal", "bodies": [(a, xa, Ra), (b, xb, Rb)],
                "contacts": found, "edges": []})
    # edge–edge: boxes-edge-on-edge, the upper box lowered until its lowest edge touches the lower's top edge
    up, lo = builtin.resolve("boxes-edge-on-edge").bodies
    a, Ra = box(up.size), quat_wxyz_to_matrix(up.orientation)
    b, Rb = box(lo.size), quat_wxyz_to_matrix(lo.orientation)
    xb = np.asarray(lo.position, dtype=float)
    top_b = float(np.max(b.vertices @ Rb.T[:, 2]))
    low_a = float(np.min(a.vertices @ Ra.T[:, 2]))
    xa = np.array([up.position[0], up.position[1], xb[2] + top_b - low_a])
    found = narrow_phase.contacts(a, xa, Ra, b, xb, Rb, margin=1e-9)
    edges = [_nearest_edge(a, xa, Ra, found[0].point_a), _nearest_edge(b, xb, Rb, found[0].point_b)] if found else []
    out.append({"title": "edge–edge: n = e_a × e_b / |e_a × e_b|", "bodies": [(a, xa, Ra), (b, xb, Rb)],
                "contacts": found, "edges": edges})
    return out


def _contact_figure(examples):
    """Each example in 3D: the bodies' edges (A blue, B grey), the contact points and the normal n (B → A)."""
    fig = plt.figure(figsize=(10, 4.4))
    for k, ex in enumerate(examples):
        ax = fig.add_subplot(1, len(examples), k + 1, projection="3d")
        for (shape, x, R), color in zip(ex["bodies"], ("tab:blue", "0.55")):
            for seg in _box_edges(shape, x, R):
                ax.plot(*seg.T, color=color, lw=1)
        for seg, name in zip(ex["edges"], ("e_a", "e_b")):
            ax.plot(*seg.T, color="tab:orange", lw=3)
            ax.text(*(seg[1] + 0.02), name, color="tab:orange", fontsize=9)
        for c in ex["contacts"]:
            p, n = np.asarray(c.point_b), np.asarray(c.normal)
            ax.scatter(*p, color="tab:red", s=25, depthshade=False)
            ax.quiver(*p, *(0.25 * n), color="tab:red", lw=2, arrow_length_ratio=0.25)
        if ex["contacts"]:  # the normal's value in the panel's top-left corner, off the bodies' edges
            c = ex["contacts"][0]
            ax.text2D(0.0, 0.97, f"red arrow: n = ({', '.join(f'{round(v, 2) + 0.0:.2f}' for v in c.normal)})",
                      transform=ax.transAxes, color="tab:red", fontsize=8, va="top")
        pts = np.vstack([x + shape.vertices @ R.T for shape, x, R in ex["bodies"]])
        centre, half = pts.mean(axis=0), 0.5 * float(np.max(np.ptp(pts, axis=0)))
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
            setter(c - half, c + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=18, azim=-60 + 35 * k)
        kinds = sorted({c.kind for c in ex["contacts"]})
        ax.set_title(f"{ex['title']}\n(narrow phase: {len(ex['contacts'])} contact, kind {', '.join(kinds)})",
                     fontsize=9)
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
        ax.set_zlabel("z [m]", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.tight_layout()
    return fig


def _steps_run(progress, w):
    """The bouncing ball once, with rk4 at the scene's dt: its height, events and closed forms."""
    scene = builtin.resolve(STEPS_SCENE).replace(output_dt=STEPS_OUTPUT_DT)
    ball, h0, g, eps, radius, plane_z = drop_geometry(scene)
    progress(f"collisions: {STEPS_SCENE} {STEPS_INTEGRATOR} (the lecture's steps)")
    traj, timing = timed_wall(rb.simulate, scene, integrator=STEPS_INTEGRATOR, duration=STEPS_DURATION)
    n = sum(1 for e in traj.events if e.classification == "colliding")
    t_k = impact_times(h0, g, eps, n + 1)
    h_k = apex_heights(h0, eps, n)
    v_rest = traj.meta["contact"]["resting_speed"]
    res = {"scene": STEPS_SCENE, "integrator": STEPS_INTEGRATOR, "dt": traj.meta["dt"], "h0": h0, "g": g,
           "eps": eps, "t_inf": time_of_rest(h0, g, eps), "resting_speed": v_rest, **wall_fields(timing),
           "impact_times_closed": t_k.tolist(), "apexes_closed": h_k.tolist(),
           "events": [{"time": e.time, "class": e.classification, "v_rel_before": e.v_rel_before,
                       "v_rel_after": e.v_rel_after, "impulse": e.impulse} for e in traj.events]}
    res["separating"] = separating_example(res)
    return res, (traj.t, traj.x[:, ball, 2] - radius - plane_z)


def separating_example(res):
    """The 4. Schritt on a contact that comes apart: the bouncing ball's ball set down on its plane, touching
    (d = 0), and launched straight up at √(2 g h0) (the drop run backwards, at t = 0). The narrow phase finds
    the contact, v_rel = n·(ẋa − ẋb) = +√(2 g h0) > v_rest, and ``classify`` calls it separating: no impulse.
    -> an event like those of ``_steps_run``: {"time", "class", "v_rel_before", "v_rel_after", "impulse",
    "distance"}."""
    from reference.collision import narrow_phase
    from reference.collision.impulse import classify, relative_velocity
    from reference.collision.shapes import from_spec

    scene = builtin.resolve(STEPS_SCENE)
    ball, plane = scene.bodies
    sphere, ground = from_spec({"shape": "sphere", "radius": ball.radius}), from_spec(
        {"shape": "plane", "normal": plane.normal})
    n_up = np.asarray(plane.normal, dtype=float) / np.linalg.norm(plane.normal)
    x = np.asarray(plane.position, dtype=float) + ball.radius * n_up  # touching: the bottom on the plane
    v = math.sqrt(2.0 * res["g"] * res["h0"]) * n_up
    (c,) = narrow_phase.contacts(sphere, x, np.eye(3), ground, np.asarray(plane.position, dtype=float), np.eye(3),
                                 margin=1e-9)
    zero = np.zeros(3)
    v_rel = float(relative_velocity(c.normal, v, zero, c.point_a - x, zero, zero, c.point_b - plane.position))
    return {"time": 0.0, "class": classify(v_rel, res["resting_speed"]), "v_rel_before": v_rel,
            "v_rel_after": v_rel, "impulse": 0.0, "distance": float(c.distance)}


def kollisionsart_contacts(res):
    """Every contact the Kollisionsart figure classifies: the bouncing ball's events, then the launched ball's
    (``separating_example``), each with its "class" and v_rel⁻."""
    return list(res["events"]) + [res["separating"]]


def _bounce_figure(res, curve):
    """z(t) of the ball's bottom over the whole run, the closed-form apexes h0 ε^(2k) and impact times t_k."""
    t, z = curve
    eps, t_k, h_k = res["eps"], np.array(res["impact_times_closed"]), np.array(res["apexes_closed"])
    t1 = t_k[0]
    fig, ax = plt.subplots(figsize=(9, 3.4))
    ax.plot(t, z, color=COLORS[res["integrator"]], lw=1.2, label=f"{res['integrator']}, dt = {res['dt']:g} s")
    apex_t = t_k[: len(h_k)] + eps ** np.arange(1, len(h_k) + 1) * t1  # half a flight of 2ε^k t1 after impact k
    ax.plot([0.0], [res["h0"]], "k_", ms=14, mew=1.5)
    ax.plot(apex_t, h_k, "k_", ms=14, mew=1.5, label="closed form: apex h0 ε^(2k) at t_k + ε^k t1")
    ax.plot(t_k, np.zeros_like(t_k), "k|", ms=10, mew=1.2, label="closed form: impact t_k")
    for k in range(min(3, len(h_k))):
        ax.annotate(f"h{k + 1} = {h_k[k]:.4g} m", (apex_t[k], h_k[k]), xytext=(6, 4), textcoords="offset points",
                    fontsize=7)
    ax.axvline(res["t_inf"], color="k", ls=":", lw=0.8)
    ax.text(res["t_inf"], 0.3 * res["h0"], " t∞", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("bottom height z [m]")
    ax.set_title(f"{res['scene']} (ε = {eps:g}): the whole run against the closed form", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def _kinds_figure(res):
    """The slide's 4. Schritt on the bouncing ball's events: v_rel⁻ against the resting speed, and v_rel⁺."""
    v_rest = res["resting_speed"]
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.axhspan(-v_rest, v_rest, color="tab:blue", alpha=0.15, lw=0)
    ax.axhline(0.0, color="0.6", lw=0.6)
    colors = {"colliding": "tab:red", "resting": "tab:blue", "separating": "tab:green"}
    seen = set()
    for e in kollisionsart_contacts(res):
        c = e["class"]
        ax.plot(e["time"], e["v_rel_before"], "o", color=colors[c], ms=5,
                label=None if c in seen else f"v_rel⁻: {c}")
        seen.add(c)
        if c == "colliding":
            ax.plot(e["time"], e["v_rel_after"], "^", color=colors["separating"], ms=5,
                    label=None if "after" in seen else "v_rel⁺ = −ε v_rel⁻ after the impulse\n(> 0: the contact comes apart)")
            ax.plot([e["time"]] * 2, [e["v_rel_before"], e["v_rel_after"]], color="0.7", lw=0.6, zorder=0)
            seen.add("after")
    ax.set_yscale("symlog", linthresh=v_rest)
    decades = 10.0 ** np.arange(math.ceil(math.log10(v_rest)), 2)
    ax.set_yticks(np.concatenate([-decades[::-1], [0.0], decades]))
    ax.text(res["events"][0]["time"], 0.5 * v_rest, f"  resting band: |v_rel| ≤ v_rest = {v_rest:.3g} m/s",
            va="center", fontsize=7, color="tab:blue")
    sep = res["separating"]
    ax.annotate("separating: the ball launched\nup from the plane (t = 0)", (sep["time"], sep["v_rel_before"]),
                xytext=(8, -4), textcoords="offset points", fontsize=7, color=colors["separating"], va="top")
    ax.set_xlabel("t [s] of the event")
    ax.set_ylabel("v_rel = n·(ẋa − ẋb) [m/s]")
    ax.set_title(f"Kollisionsart of every contact of {res['scene']} ({res['integrator']}, dt = {res['dt']:g} s) "
                 "and of the ball launched up from its plane:\n"
                 "v_rel < −v_rest colliding, |v_rel| ≤ v_rest resting, v_rel > v_rest separating", fontsize=8.5)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    return fig


def kollisionsart_caption(res):
    """What to look at in the Kollisionsart figure: one contact of each kind, with its v_rel."""
    kinds = {}
    for e in kollisionsart_contacts(res):
        kinds.setdefault(e["class"], []).append(e)
    n = {k: len(v) for k, v in kinds.items()}
    sep = res["separating"]
    return (f"v_rel of every contact of the bouncing ball, and of the ball launched up from the plane, against the "
            f"resting band ±v_rest = ±{res['resting_speed']:.3g} m/s (blue; symmetric log scale): the three kinds "
            f"of the 4. Schritt. Look for the {n.get('colliding', 0)} red impacts below the band (colliding), each "
            "lifted by its impulse to a green triangle v_rel⁺ = −ε v_rel⁻ (above the band while the bounces are "
            f"fast{_slow_rebounds_caption(kinds.get('colliding', []), res['resting_speed'])}); the blue "
            f"contact{'s' if n.get('resting', 0) != 1 else ''} inside the band (resting: the ball stays on the "
            "plane from then on); and the green dot at "
            f"t = 0, v_rel = +{sep['v_rel_before']:.3g} m/s above the band: the launched ball's contact, "
            f"{sep['class']} from the start, with no impulse. Remake: {remake(KEY)}.")


def _slow_rebounds_caption(colliding, v_rest):
    """The Kollisionsart caption's words for the rebounds slower than v_rest, as many as there are (``_slow_rebounds``
    says the same in the text): "; the last rebound, slower than v_rest, lands inside it", "; the last 2 …", or ""."""
    slow = [e for e in colliding if e["v_rel_after"] <= v_rest]
    if not slow:
        return ""
    if len(slow) == 1:
        return "; the last rebound, slower than v_rest, lands inside it"
    return f"; the last {len(slow)} rebounds, slower than v_rest, land inside it"


def _slow_rebounds(colliding, v_rest):
    """", the last k of them slower than v_rest (inside the resting band)" where some rebounds are, else ""."""
    slow = [e for e in colliding if e["v_rel_after"] <= v_rest]
    if not slow:
        return ""
    return f"; the last {len(slow)}, at v_rel⁺ ≤ v_rest, rebound inside the resting band" if len(slow) > 1 else (
        f"; the last, at v_rel⁺ = {slow[0]['v_rel_after']:.2g} m/s ≤ v_rest, rebounds inside the resting band")


def steps(progress, w):
    """The lecture's six steps (1.–6. Schritt) on small examples: z(t) of one bounce, both contact kinds with
    their normals, and the three Kollisionsarten."""
    res, curve = _steps_run(progress, w)
    examples, contact_timing = timed_wall(contact_examples)
    colliding = [e for e in res["events"] if e["class"] == "colliding"]
    resting = [e for e in res["events"] if e["class"] == "resting"]
    md = [
        "The slide's collision handling in six steps, each a stage of the simulator's contact step "
        "(the reading guide " + docs_link("index.md", READING_GUIDE) + " names the file of each):",
        "",
        "1. Schritt — exakten Kollisionszeitpunkt t0 berechnen: the time of impact, a root of the signed "
        "distance along the integrator's own motion (or the slide's Intervallhalbierung, `toi = \"bisection\"`).",
        "2. Schritt — alle Kontakte berechnen: the narrow phase finds every vertex–face and edge–edge contact.",
        "3. Schritt — Kontaktnormale n berechnen: the face's normal, or e_a × e_b normalised, pointing from B "
        "to A.",
        "4. Schritt — Kollisionsart bestimmen: v_rel = n·(ẋa − ẋb) < 0 colliding, ≈ 0 resting, > 0 the contact "
        "comes apart (separating). \"≈ 0\" is |v_rel| ≤ v_rest, the resting speed.",
        "5. Schritt — Δp bestimmen, so dass v_rel⁺ = −ε v_rel⁻, with the Stoßzahl (coefficient of restitution) "
        "ε: ε = 1 fully elastic, ε = 0 fully inelastic.",
        "6. Schritt — neue Geschwindigkeiten berechnen: v_A⁺ = v_A⁻ + Δp n/m_A and L_A⁺ = L_A⁻ + r_A × Δp n "
        "(body B with the opposite sign).",
        "",
        f"One run shows them all: `{res['scene']}` (Stoßzahl ε = {res['eps']:g}) with {res['integrator']} at dt = "
        f"{res['dt']:g} s for {STEPS_DURATION:g} s ({wall_text(wall_timing(res))}). Look at how each "
        "flight's apex meets the closed form h0 ε^(2k) and each landing the closed-form t_k, until the flights "
        f"shrink to nothing at t∞ = {res['t_inf']:.6f} s:",
        "",
        "{figure:bounce-z}",
        "",
        "The two kinds of contact of the 2. Schritt, drawn from what the narrow phase returns for two small "
        "configurations (the box of `box-corner-drop` on one corner, and the two boxes of `boxes-edge-on-edge` "
        f"moved until their edges touch; {wall_text(contact_timing)}): the contact point and its normal n, "
        "from B to A (3. Schritt).",
        "",
        "{figure:contact-kinds}",
        "",
        f"The 4. Schritt on the same bouncing ball: its {len(colliding)} impacts arrive with v_rel⁻ below −v_rest "
        f"(colliding), the impulse of the 5. Schritt turns each into v_rel⁺ = −ε v_rel⁻ > 0 (the contact comes "
        f"apart{_slow_rebounds(colliding, res['resting_speed'])}), and {'the last contact' if resting else 'none'}"
        + (f", at v_rel⁻ = {resting[0]['v_rel_before']:.2e} m/s inside the band, is resting: the ball stays on "
           "the plane from then on." if resting else " is resting.")
        + f" v_rest = |g|·dt = {res['resting_speed']:.3g} m/s here (why: "
        + docs_link("contact.md", CONTACT_RESTING_SPEED) + "). The third kind, a contact that is already coming "
        f"apart when it is found: the same ball set down on the plane and launched straight up at "
        f"√(2 g h0) = {res['separating']['v_rel_before']:.3g} m/s (the drop run backwards) touches it at t = 0 "
        f"(d = {res['separating']['distance']:g} m) with v_rel = +{res['separating']['v_rel_before']:.3g} m/s "
        f"> v_rest: {res['separating']['class']}, and it gets no impulse.",
        "",
        "{figure:kollisionsart}",
        "",
    ]
    rk = remake(KEY)
    figures = [
        Figure("bounce-z", _bounce_figure(res, curve), "The ball's bottom height z(t) over the whole run (line) with "
               "the closed-form apexes h0 ε^(2k) (bars) and impact times t_k (ticks on the floor): look for the line "
               f"touching every bar and tick; dotted, t∞ where the bounces accumulate. Remake: {rk}."),
        Figure("contact-kinds", _contact_figure(examples), "Vertex–face (left) and edge–edge (right) contacts as "
               "the narrow phase finds them: body A blue, B grey, the contact point and its unit normal n (red, "
               "from B to A); right, the two edges e_a, e_b whose cross product is n. Look for n along the face's "
               f"normal on the left and across both edges on the right. Remake: {rk}."),
        Figure("kollisionsart", _kinds_figure(res), kollisionsart_caption(res)),
    ]
    data = {"steps": {**res, "contact_examples": [
        {"title": ex["title"], "contacts": [{"kind": c.kind, "point": c.point_b.tolist(), "normal": c.normal.tolist(),
                                             "distance": c.distance} for c in ex["contacts"]]}
        for ex in examples], "contact_examples_seconds": contact_timing.min,
        "contact_examples_seconds_max": contact_timing.max, "contact_examples_runs": contact_timing.runs}}
    return Section("steps", "The lecture's six steps on one bounce", "\n".join(md), figures, data)


# --- the subsections: each runs its measurement, then writes its text -----------------------------


def percent(fraction):
    """A relative difference in per cent that shows its size: "2.3 %" to one decimal from 0.05 % up, below that
    with two significant digits ("2.3e-05 %"), and an exact zero as "0 %"."""
    if fraction == 0.0:
        return "0 %"
    value = 100.0 * fraction
    return f"{value:.1f} %" if abs(value) >= 0.05 else f"{value:.2g} %"


def _euler_overlap_text(worst):
    if not worst:
        return ""
    return (" symplectic_euler (orange, dashed, open squares) differs from the lecture's euler (red) by at most "
            + ", ".join(f"{percent(v)} at dt = {dt:g} s" for dt, v in sorted(worst.items()))
            + ": where that is a few per cent their lines overlap (both are first order and err alike in the "
            "flights), the squares show where symplectic_euler lies under euler.")


def _rk4_overlap_text(worst):
    """What the caption says of rkmk4 drawn over rk4: that they coincide, and how closely (``overlap``)."""
    if not worst:
        return ""
    if max(worst.values()) == 0.0:
        how = "identical at every bounce and dt"
    else:
        how = "within " + ", ".join(f"{v:.1e} (relative) at dt = {dt:g} s" for dt, v in sorted(worst.items()))
    return (f" rk4 (blue dots) and rkmk4 (green, dashed, open diamonds) coincide, {how}: both move the centre "
            "of mass with the same RK4 tableau, so the diamonds sit on rk4's dots.")


def bounces(progress, w):
    res_by_eps, fig_apex, fig_times = _bounces(progress, w)
    K = w.bounces
    first = next(iter(res_by_eps.values()))
    md = [
        f"A sphere dropped from rest, its bottom h0 = {first['h0']:g} m above the plane, g = {first['g']:g} m/s². "
        f"Flight k (after impact k) has the apex h0 ε^(2k); impact k is at t_k = t1(1 + 2ε(1 − ε^(k−1))/(1 − ε)), "
        f"t1 = √(2h0/g) = {first['t1']:.6f} s. The apex of flight k is measured as the bottom height plus "
        "v_z²/(2g) at the sample nearest the middle of the flight (on a parabola that is the apex exactly), "
        f"with samples every {BOUNCE_OUTPUT_DT:g} s (or every step if dt is larger); the flights are bounded by "
        "the run's own events. `exact` and `adaptive` take no fixed step: for them dt only sets the output grid "
        "and (adaptive) the resting speed |g|·dt. Columns k = 1..4: |apex/(h0 ε^(2k)) − 1|; then the largest "
        f"|τ_k − t_k| over impacts k = 1..{K + 1}; — where the run has no such flight (it came to rest "
        f"earlier). Each run lasts until the middle of flight {K + 1} (its duration above each table). "
        f"Bounds: exact {BOUND_EXACT:g} (both); "
        f"{', '.join(PARABOLA_EXACT)} {BOUND_APEX:g} (apex) and {BOUND_IMPACT_TIME:g} s (times). "
        + wall_note([wall_timing(row) for res in res_by_eps.values() for row in res["runs"]]),
        "",
    ]
    for eps, res in res_by_eps.items():
        md += [f"**ε = {eps:g}** (`{res['scene']}`, every run for {res['duration']:.6g} s; apexes "
               + ", ".join(f"{h:.6g}" for h in res["apexes"]) + " m; impacts at "
               + ", ".join(f"{t:.6f}" for t in res["impact_times"]) + " s)", ""]
        table, walls = [], [wall_timing(row) for row in res["runs"]]
        for row, wall in zip(res["runs"], walls):
            table.append([row["integrator"], f"{row['dt']:g}"] + [_e(v) for v in row["apex_relative_error"]]
                         + [_e(np.nanmax(row["impact_time_error"]) if np.any(np.isfinite(row["impact_time_error"]))
                               else None), wall_cell(wall, walls), _verdict(row["meets_bound"])])
        md += _table(["integrator", "dt [s]"] + [f"k = {k}" for k in range(1, K + 1)]
                     + ["max \\|τ_k − t_k\\| [s]", wall_header(walls), "meets"], table) + [""]
    md += ["{figure:bounce-apex}", "", "{figure:bounce-impact-times}", ""]
    rk = remake(KEY)

    def overlaps(what):
        return _euler_overlap_text(euler_overlap(res_by_eps, what)) + _rk4_overlap_text(
            overlap(res_by_eps, what, "rkmk4", "rk4"))

    figures = [
        Figure("bounce-apex", fig_apex, "Relative apex error |apex/(h0 ε^(2k)) − 1| of bounce k, every integrator "
               f"and dt (round-off zeros clipped at {PLOT_FLOOR:g}): look at the two first-order methods falling "
               "tenfold with each tenfold smaller dt, the others at round-off." + overlaps("apex_relative_error")
               + (f" The panels at dt = {w.fine_dt:g} s show only {', '.join(w.fine_integrators)}."
                  if w.fine_dt is not None else "") + f" Remake: {rk}."),
        Figure("bounce-impact-times", fig_times, f"Impact time error |τ_k − t_k|, k = 1..{K + 1}."
               + overlaps("impact_time_error") + f" Remake: {rk}."),
    ]
    return Section("bounces", "Bouncing ball: apex heights and impact times", "\n".join(md), figures,
                   {"bounces": {str(k): v for k, v in res_by_eps.items()}})


def rest(progress, w):
    res, fig = _rest(progress, w)
    md = [
        f"`ball-drop`: the bounces accumulate at t∞ = t1(1 + 2ε/(1 − ε)) = {res['t_inf']:.9f} s. A contact slower "
        "than the resting speed v_rest rests instead of bouncing, so the first resting event may come early by "
        "the flights left out, at most 2ε v_rest/(g(1 − ε)) (v_rest from the run's `meta[\"contact\"]`; how it "
        "is chosen: " + docs_link("contact.md", CONTACT_RESTING_SPEED) + f"). dt = {res['dt']:g} s, every run for "
        f"the scene's {res['duration']:g} s. \"meets\": "
        f"t∞ − bound − {BOUND_REST_EXACT:g} s ≤ τ_rest ≤ t∞ + {BOUND_REST_EXACT:g} s, and for exact |τ_rest − t∞| ≤ "
        f"{BOUND_REST_EXACT:g} s (the slack {BOUND_REST_EXACT:g} s: {WHY['rest']}; the bound "
        "assumes flights integrated exactly, so the first-order methods are not held to it). Drift: the largest "
        "displacement of the ball after the first resting event. "
        + wall_note([wall_timing(row) for row in res["runs"]], again=True),
        "",
    ]
    table, walls = [], [wall_timing(row) for row in res["runs"]]
    for row, wall in zip(res["runs"], walls):
        if row["t_rest"] is None:
            table.append([row["integrator"], _e(row["resting_speed"], 2), _e(row["bound"], 2), "never", "—", "—",
                          row["events"], wall_cell(wall, walls), _verdict(row["within"])])
        else:
            table.append([row["integrator"], _e(row["resting_speed"], 2), _e(row["bound"], 2),
                          f"{row['t_rest']:.9f}", f"{row['early']:+.2e}", _e(row["drift_after_rest"]),
                          row["events"], wall_cell(wall, walls), _verdict(row["within"])])
    md += _table(["integrator", "v_rest [m/s]", "bound [s]", "τ_rest [s]", "t∞ − τ_rest [s]",
                  "drift after rest [m]", "events", wall_header(walls), "meets"], table) + [""]
    for row in [r for r in res["runs"] if r["t_rest"] is None]:
        md += [f"`{row['integrator']}` never rests: its last impacts come at {row['last_impact_speed']:.4f} m/s, "
               f"well above v_rest. The explicit Euler parabola returns each flight g·dt faster than it left "
               f"(x ← x + h v with the old v), so the bounces settle where ε(v + g·dt) = v, at an impact speed of "
               f"about g·dt/(1 − ε) = {row['euler_equilibrium']:.4f} m/s (the root-found impact inside a step "
               "shifts it a little).", ""]
    md += ["{figure:rest}", ""]
    figure = Figure("rest", fig, rest_caption(res))
    return Section("rest", "Coming to rest: ε = 0.8", "\n".join(md), [figure], {"rest": res})


def elastic(progress, w):
    res, fig = _elastic(progress, w)
    walls = [wall_timing(r) for r in res["runs"]]
    md = [f"`elastic-ball` (ε = 1), every run for {res['duration']:g} s: every apex is h0 = {res['h0']:g} m and "
          "impact k is at t1(2k − 1). "
          f"Bound: {BOUND_ELASTIC_APEX:g} relative ({WHY['elastic']}). " + wall_note(walls, again=True), ""]
    md += _table(["integrator", "dt [s]", "bounces", "max \\|apex/h0 − 1\\|", "max \\|τ_k − t1(2k − 1)\\| [s]",
                  wall_header(walls), "meets"],
                 [[r["integrator"], _dt_cell(r), r["bounces"],
                   _e(r["max_apex_deviation"]), _e(r["max_impact_time_error"]), wall_cell(wall, walls),
                   _verdict(r["meets_bound"])] for r, wall in zip(res["runs"], walls)]) + ["", "{figure:elastic}", ""]
    figure = Figure("elastic", fig, elastic_caption(res))
    return Section("elastic", "A perfectly elastic ball: 200 bounces", "\n".join(md), [figure], {"elastic": res})


def corner(progress, w):
    c, fig = _corner(progress, w)
    desc = c["description"]
    md = [
        f"`box-corner-drop`, {c['integrator']} at dt = {c['dt']:g} s for {c['duration']:g} s (exact refuses this "
        "scene: once the box "
        "rests on an edge the contact force exerts a torque, which has no closed form here). The closed form of "
        "the first impact is computed from the state just before it (the last sample before the impact, carried "
        "to the impact time along the exact free flight): the lever arm r from the centre of mass to the "
        f"contact point, w = 1/m + (r × n)ᵀJ⁻¹(r × n) = {c['w']:.6f} 1/kg, Δp = (1 + ε)|v_rel⁻|/w and "
        "ΔE = −(1 − ε²)(v_rel⁻)²/(2w); the description's values (printed to "
        f"{DESCRIPTION_DIGITS} digits) are compared to half a unit in their last digit. The measured ΔE is the "
        "change of T + V between the samples that bracket the impact (T + V is constant in free flight).",
        "",
    ]
    md += _table(["quantity", "measured", "closed form (from the state)", "description", "matches description"], [
        ["impact time [s]", f"{c['first_time']:.9f}", f"{c['t1_closed']:.9f} (√(2 z_low/g))",
         f"{desc['time']}", _verdict(c["matches_description"]["time"])],
        ["v_rel⁻ [m/s]", f"{c['v_rel_before']:.9f}", f"{c['v_rel_before_closed']:.9f} (−g t1 = "
         f"{-c['impact_speed_closed']:.9f})", f"{-desc['impact_speed']}",
         _verdict(c["matches_description"]["impact_speed"])],
        ["Δp [N s]", f"{c['impulse']:.9f}", f"{c['impulse_closed']:.9f}", f"{desc['impulse']}",
         _verdict(c["matches_description"]["impulse"])],
        ["ΔE [J]", f"{c['energy_change']:.9f}", f"{c['energy_change_closed']:.9f}",
         f"{desc['energy_change']}", _verdict(c["matches_description"]["energy_change"])],
    ]) + [""]
    misprinted = description_misprints(c)
    if misprinted:
        md += ["Where a row says no, the description's own number is off: " + "; ".join(
            f"its {q} = {written} is not the closed form {closed:.9f} rounded to its digits" for q, written, closed
            in misprinted) + " (the scene's description rounds it wrongly).",
            ""]
    md += [
        f"Over the whole run ({c['events']} events): T + V ends at {c['E_end']:.6f} J against "
        f"{c['E_rest_face']:.6f} J at rest on the face it lies on; between two samples it rises by at most "
        f"{c['max_energy_rise_between_samples']:.2e} J (frictionless, only gravity: it should never rise between "
        f"impacts); in the last 0.5 s there are {c['colliding_events_last_half_second']} colliding events and "
        f"|ω| at the end is {c['omega_end']:.2e} rad/s.",
        "",
        "{figure:corner-energy}",
        "",
    ]
    figure = Figure("corner-energy", fig, corner_caption(c))
    return Section("corner", "The box dropped corner first", "\n".join(md), [figure], {"corner": c})


def cradles(progress, w):
    res_by_scene = _cradles(progress, w)
    md = ["Five equal balls, the first at v0 = 1 m/s, ε = 1, no gravity. Closed form: balls 1–4 at rest and "
          "ball 5 at v0 (with gaps: four exchanges of velocity at t = cumulative gap / v0; touching: what the "
          "impact law in rounds promises, " + docs_link("contact.md", CONTACT_IMPACTS) + "). Errors: largest "
          f"|v_i − v_i,closed|, and the relative change of total p_x and kinetic energy over the run. Bound: "
          f"{BOUND_CRADLE:g} m/s ({WHY['cradle']}).", ""]
    table = []
    for scene_name, res in res_by_scene.items():
        for r in res["runs"]:
            table.append([scene_name, r["integrator"], _dt_cell(r), f"{r['duration']:g}",
                          ", ".join(f"{v:+.3g}" for v in r["velocities"]),
                          _e(r["max_velocity_error"]), _e(r["momentum_error"]), _e(r["energy_error"]),
                          _e(r["impact_time_error"]), r["events"], _verdict(r["meets_bound"])])
    md += _table(["scene", "integrator", "dt [s]", "duration [s]", "final v_x of balls 1–5 [m/s]",
                  "max velocity error [m/s]",
                  "\\|Δp_x\\|/p_x", "\\|ΔT\\|/T", "impact time error [s]", "events", "meets"], table) + [""]
    gaps = res_by_scene.get("cradle-gaps")
    if gaps:
        md += ["Closed-form impact times with gaps: " + ", ".join(f"{t * 1e3:.6f}" for t in gaps["impact_times_closed"])
               + " ms.", ""]
    return Section("cradles", "Newton's cradle", "\n".join(md), [], {"cradles": res_by_scene})


def two_boxes(progress, w):
    boxes = _two_boxes(progress, w)
    md = [
        f"`boxes-edge-on-edge` (ε = {boxes['eps']:g}, no gravity), every run for {boxes['duration']:g} s: the edges "
        "meet at t = gap/closing speed = "
        f"{boxes['time_closed']:.9f} s with v_rel⁻ = {boxes['v_closing']:g} m/s. wa and wb are computed here from "
        "the state just before the impact and the event's point and normal; the energy loss is compared with "
        "−(1 − ε²)(v_rel⁻)²/(2(wa + wb)), total p and L about the origin (Σ x × p + L) between the samples "
        "around the impact and over the whole run, relative to Σ|p| and Σ(|x||p| + |L|). "
        f"Bound: {BOUND_CONSERVED:g} (relative; {WHY['conserved']}). The ideal geometry (edges exactly along x "
        "and y) would give "
        f"wa + wb = {boxes['w_ideal']:.6f} 1/kg and Δp = {boxes['impulse_ideal']:.10f} N s; the scene's "
        "quaternions are written to 9 digits, so its "
        f"edges are off the axes by about 1e-9 rad and the contact point lies "
        f"{boxes['runs'][0]['point_offset_from_ideal_crossing'] if boxes['runs'] else float('nan'):.1e} m from "
        "the ideal crossing: hence the few 1e-10 in Δp and ΔT, which the closed form from the state accounts for.",
        "",
    ]
    md += _table(["integrator", "dt [s]", "kind", "normal", "τ − t_closed [s]", "v_rel⁻ [m/s]", "v_rel⁺/v_rel⁻",
                  "wa, wb [1/kg]",
                  "Δp [N s] (closed form)", "\\|ΔP\\| rel.", "\\|ΔL_O\\| rel.", "ΔT [J] (closed form)",
                  "ΔT rel. error", "meets"],
                 [[r["integrator"], _dt_cell(r), r["kind"], "(" + ", ".join(f"{v:.3g}" for v in r["normal"]) + ")",
                   f"{r['time'] - r['time_closed']:+.1e}", f"{r['v_rel_before']:.12f}",
                   f"{r['v_rel_after'] / r['v_rel_before']:.12f}", f"{r['wa']:.6f}, {r['wb']:.6f}",
                   f"{r['impulse']:.10f} ({r['impulse_closed']:.10f})", _e(r["momentum_relative_change"]),
                   _e(r["angular_momentum_relative_change"]),
                   f"{r['energy_change']:.10f} ({r['energy_change_closed']:.10f})", _e(r["energy_relative_error"]),
                   _verdict(r["meets_bound"])] for r in boxes["runs"]]) + [""]
    return Section("two_boxes", "Two boxes edge on edge in free space", "\n".join(md), [], {"two_boxes": boxes})


def flat(progress, w):
    res = _flat(progress, w)
    md = [f"`box-flat-drop`, every run for {res['duration']:g} s: it lands on four corners at once at "
          f"t1 = {res['t1_closed']:.9f} s with "
          f"v⁻ = {res['v_minus_closed']:.6f} m/s. v⁻ and v⁺ of the centre of mass are the samples around the "
          "impact carried to it along the parabola; |ω| is the largest over the whole run (it should stay "
          f"at round-off). Bounds: |ω| ≤ {BOUND_FLAT_SPIN:g} rad/s, |v⁺/v⁻ + ε| ≤ {BOUND_FLAT_RATIO:g} "
          f"({WHY['flat']}).", ""]
    md += _table(["integrator", "dt [s]", "τ1 − t1 [s]", "contacts at τ1", "impulse spread (rel.)", "v⁺/v⁻",
                  "v⁺/v⁻ + ε", "\\|ω\\| after τ1 [rad/s]", "max \\|ω\\| [rad/s]", "meets"],
                 [[r["integrator"], _dt_cell(r), f"{r['t1'] - r['t1_closed']:+.1e}", r["contacts"],
                   _e(r["impulses_spread"]),
                   f"{r['ratio']:.12f}", _e(r["ratio"] + res["eps"]), _e(r["omega_after_first"]),
                   _e(r["omega_max"]), _verdict(r["meets_bound"])] for r in res["runs"]]) + [""]
    return Section("flat", "The box landing flat", "\n".join(md), [], {"flat": res})


def bullet(progress, w):
    res = _bullet(progress, w)
    md = [f"`bullet-wall`: a 1 cm sphere at {res['v0']:g} m/s, a wall 1 cm thick with its near face at "
          f"x = {res['near_face']:g} m, dt = {res['dt']:g} s ({res['v0'] * res['dt']:g} m per step), every run for "
          f"{res['duration']:g} s. Closed "
          "form: the impact at "
          f"{res['time_closed']:g} s, then −ε v0 = {-res['eps'] * res['v0']:g} m/s. \"front\" is the "
          "sphere's leading point x + r at the samples (every step); the contact point is the event's. \"stays in "
          "front\": an impact is found and the front is never beyond the near face at any sample (bound 0 m, "
          f"no slack: a step moves the sphere {res['v0'] * res['dt']:g} m, so one that passed the wall would be "
          "beyond its face at the next sample).", ""]
    md += _table(["integrator", "impacts", "τ [s]", "\\|τ − t\\| [s]", "contact point x [m]", "max front x [m]",
                  "v_x after [m/s]", "stays in front"],
                 [[r["integrator"], r["impacts"], "—" if r["time"] is None else f"{r['time']:.9f}",
                   _e(r["time_error"]), _e(r["contact_point_x"]), f"{r['max_front_x']:.6f}", f"{r['v_after']:g}",
                   _verdict(r["stays_in_front"])] for r in res["runs"]]) + [""]
    return Section("bullet", "The bullet and the thin wall", "\n".join(md), [], {"bullet": res})


def events(progress, w):
    res, rows = _events_table(progress, w)
    md = [f"The first {len(rows)} of its {res['events']} events in a run for {res['duration']:g} s, as "
          f"`rigid simulate {res['scene']} "
          f"--integrator {res['integrator']} --events` prints them all: four corners at each landing, "
          "resolved together.", ""]
    md += _table(["#", "time [s]", "bodies (A, B)", "kind", "class", "point [m]", "normal (B→A)", "v_rel⁻ [m/s]",
                  "v_rel⁺ [m/s]", "Δp [N s]"], rows) + [""]
    return Section("events", f"Events of `{res['scene']}` ({res['integrator']})", "\n".join(md), [], {"events": res})


# The headings of docs/contact.md and docs/index.md this section links to (tests/test_report_prose.py checks they
# exist).
CONTACT_TIME_OF_IMPACT = "Time of impact (step 1)"
CONTACT_RESTING_SPEED = "Classification and the resting speed"
CONTACT_IMPACTS = "Impacts: the simultaneous Newton law, in rounds (steps 4–6)"
READING_GUIDE = "Reading guide: from the slides to the code"  # docs/index.md: which file holds each step


def intro():
    return [
        "The scenes with `contact` — the lecture's second half, its 1.–6. Schritt: time of impact, contacts, "
        "contact normal, Kollisionsart by v_rel (colliding, resting, separating), the impulse with the Stoßzahl "
        "ε, new velocities — each against the closed form in its description, computed here from the scene's "
        "own parameters. The first subsection walks through the six steps on one bouncing ball; where each "
        "step is in the code: the reading guide " + docs_link("index.md", READING_GUIDE) + ". `exact` (the "
        "closed-form free flight from impact to impact) is the referee; the fixed-step integrators cut their "
        "step at every impact, found along their own motion (" + docs_link("contact.md", CONTACT_TIME_OF_IMPACT) + "). "
        "\"meets\" says whether a run is within its bound, and each bound has its reason: `exact` is held to "
        f"round-off ({BOUND_EXACT:g}); the integrators exact on a parabola ({', '.join(PARABOLA_EXACT)}) err only "
        "where an impact is placed inside a step, to 1e-9 of the pair's size, and are held to "
        f"{BOUND_IMPACT_TIME:g} s in time and {BOUND_APEX:g} in apex (which still catches a Stoßzahl off by "
        "1e-6: apex k moves by 2k δε/ε). A dash (—) under \"meets\" marks a method held to no bound: "
        f"{' and '.join(sorted(FIRST_ORDER))} are first order, and a parabola is not exact for them; under "
        "\"dt\" it marks `exact`, which takes no step (its dt only sets the output grid). Remake: "
        + remake(KEY) + ".",
        "",
    ]


# --- the section ----------------------------------------------------------------------------------


def section(progress):
    w = WORKLOAD
    parts = [
        steps(progress, w),
        bounces(progress, w),
        rest(progress, w),
        elastic(progress, w),
        corner(progress, w),
        cradles(progress, w),
        two_boxes(progress, w),
        flat(progress, w),
        bullet(progress, w),
        events(progress, w),
    ]
    return join(KEY, "Collisions: bounces, resting contact and impacts against closed forms", intro(), parts)
