"""Report section "free-flight": what each integrator makes of a body in free flight, against the exact motion.

The tennis-racket flip, energy and body-frame |L| error of every integrator (and why symplectic_euler gains
more energy there than the lecture's Euler), ‖RᵀR − I‖ and the energy under gravity of the lecture's Euler
against their closed forms, measured convergence orders and a work-precision diagram. ``section`` runs the
racket once with every integrator, then the column of the subsections (``flip``, ``conservation``,
``orthonormality``, ``euler_energy``, ``convergence``), each returning its text and figures as a ``Section``,
then ``join``; what each integrator keeps is explained once in docs/index.md, the Euler step leaving SO(3) in docs/errata.md.
Remake: ``rigid report --only free-flight``.
"""

from __future__ import annotations

from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

import reference as rb
from reference.algebra import orthonormality_error, quat_wxyz_to_matrix, rotation_angle_between
from reference.integrators import INTEGRATORS

from .. import builtin
from .collisions import timed_wall, wall_cell, wall_header, wall_kind, wall_note
from .common import COLORS, FIXED_STEP, PLOT_FLOOR, Figure, Section, docs_link, join, remake, timed
from ..plots import outside_legend
from ..referee import REFEREE_RTOL, referee_error

KEY = "free-flight"
ORDER_DTS = (1e-2, 5e-3, 2.5e-3, 1.25e-3)
ADAPTIVE_RTOLS = (1e-5, 1e-7, 1e-9, 1e-11)


def _energy_and_L_errors(traj, body=0):
    """|E(t)/E(0) − 1| and the error of |L̄| = |Rᵀ L|, the body-frame angular momentum, of one body.

    The world-frame L is a state variable with L̇ = τ = 0 here, so every integrator keeps it exactly; the
    body sees |Rᵀ L|, which equals |L| only while R stays a rotation.
    """
    E = traj.kinetic_energy()[:, body]
    Lbar = np.einsum("tji,tj->ti", traj.R[:, body], traj.L[:, body])
    dE = np.abs(E / E[0] - 1.0)
    dL = np.abs(np.linalg.norm(Lbar, axis=-1) / np.linalg.norm(traj.L[0, body]) - 1.0)
    return dE, dL


def _max_orientation_error(traj, exact):
    return float(np.max(rotation_angle_between(traj.R, exact.R)))


def _fit_order(dts, errors):
    """Least-squares slope of log(error) against log(dt)."""
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


# An orientation error is an angle between two rotations, at most π (half a turn): one above this fraction of π is
# near that ceiling, where the largest angle over the run grows ever slower with the step and bends a fitted order
# below the method's. The lecture's Euler at dt = 0.01 s on the projectile: 2.46 rad (0.78 π), its fit 0.86 against
# a slope of 0.98 between its two finest steps; symplectic_euler's coarsest, 0.36 rad (0.12 π), is far from it.
NEAR_CEILING = 0.5


def ceiling_note(name, declared, dts, errors):
    """Where a fit over ``dts`` (coarsest first) includes an orientation error above ``NEAR_CEILING`` × π, one
    sentence saying so, with the slope between the two finest steps whose errors are both below it (what the order
    is where the angle still grows freely); "" where no error is near the ceiling."""
    near = [(d, e) for d, e in zip(dts, errors) if e > NEAR_CEILING * np.pi]
    if not near:
        return ""
    sizes = ", ".join(f"{e:.2f} rad ({e / np.pi:.2f} π)" for _, e in near)
    which = (f"its coarsest error {sizes} is" if len(near) == 1 and near[0][0] == dts[0] else
             f"its error{'s' if len(near) > 1 else ''} at dt = {', '.join(f'{d:g}' for d, _ in near)} s, {sizes}, "
             f"{'are' if len(near) > 1 else 'is'}")
    text = (f"{name}'s measured order {_fit_order(dts, errors):.2f} (declared {declared}): {which} near the ceiling "
            "π (a rotation angle is at most π), where the angle stops growing")
    free = [(d, e) for d, e in zip(dts, errors) if e <= NEAR_CEILING * np.pi]
    if len(free) >= 2:
        (d1, e1), (d2, e2) = free[-2:]
        text += f"; between the two finest steps the slope is {np.log(e1 / e2) / np.log(d1 / d2):.2f}"
    return text + "."


def _racket_runs(progress, racket):
    """The tennis racket with every integrator at the scene's dt -> ({name: trajectory}, {name: ``Timing``}),
    each run timed by ``timed_wall`` (exact, the referee, untimed)."""
    progress("tennis racket: exact")
    exact = rb.simulate(racket, integrator="exact")
    runs, seconds = {}, {}
    for name in INTEGRATORS:
        if name == "exact":
            continue
        progress(f"tennis racket: {name}")
        runs[name], seconds[name] = timed_wall(rb.simulate, racket, integrator=name)
    runs["exact"] = exact
    return runs, seconds


# --- the subsections ------------------------------------------------------------------------------


def flip(racket, runs, seconds):
    """The flip, exact and with rk4 at the scene's dt."""
    exact = runs["exact"]
    w_exact = exact.body_omega()[:, 0]
    w_rk4 = runs["rk4"].body_omega()[:, 0]
    fig, ax = plt.subplots(figsize=(8, 4.0))
    for k, style in enumerate(COMPONENT_STYLES):  # exact in its colour, as in every figure, one style a component
        ax.plot(exact.t, w_exact[:, k], color=COLORS["exact"], lw=2.4, alpha=0.45, ls=style, label=f"ω{k + 1} exact")
    for k in range(3):  # rk4 in its own colour, thin and solid on top
        ax.plot(runs["rk4"].t, w_rk4[:, k], color=COLORS["rk4"], lw=0.9,
                label=f"rk4, dt = {racket.dt:g} s" if k == 0 else None)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("body-frame ω [rad/s]")
    ax.set_title("Tennis racket 0.1×0.4×0.8 m spun about its intermediate axis")
    ax.legend(ncol=4, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    fig.tight_layout()
    flips = int(np.sum(np.diff(np.sign(w_exact[:, 1])) != 0))
    md = [
        f"Spun about its intermediate axis, the box turns over again and again: the exact solution changes the "
        f"sign of ω₂ {flips} times in {racket.duration:g} s. rk4 at the scene's step (thin blue) lies on it.",
        "",
        "{figure:tennis-racket-flip}",
        "",
    ]
    figure = Figure("tennis-racket-flip", fig, flip_caption(racket, flips, float(np.max(np.abs(w_exact[:, 1]))),
                                                            _max_orientation_error(runs["rk4"], exact)))
    return Section("flip", "The tennis racket (Dzhanibekov) flip", "\n".join(md), [figure],
                   {"tennis_racket_seconds": {n: t.min for n, t in seconds.items()},
                    "tennis_racket_seconds_max": {n: t.max for n, t in seconds.items()},
                    "tennis_racket_runs": {n: t.runs for n, t in seconds.items()}, "tennis_racket_flips_exact": flips})


# The flip figure's ω₁, ω₂, ω₃ (exact): all in exact's black, as in every other figure, told apart by line style (a
# colour for each would take a colour some method or configuration has, or one close to it); the caption names them.
COMPONENT_STYLES = ("-", "--", ":")
COMPONENT_NAMES = ("solid", "dashed", "dotted")


def flip_caption(racket, flips, w2_max, rk4_orientation):
    """What to look at in the flip figure: the sign changes of ω₂ (``flips`` of them, between ±``w2_max`` rad/s),
    and rk4 on the exact lines (``rk4_orientation``: its largest orientation error, rad)."""
    c1, c2, c3 = COMPONENT_NAMES
    return (f"Body-frame angular velocity of the tennis racket, t = 0 … {racket.duration:g} s, exact in translucent black (ω₁ "
            f"{c1}, ω₂ {c2}, ω₃ {c3}). Look at ω₂ turning over between ±{w2_max:.3g} rad/s, {flips} sign "
            f"change{'' if flips == 1 else 's'}, while ω₁ and ω₃ peak only during "
            "each flip, and at rk4 (thin blue) lying on the exact lines through every flip: at dt = "
            f"{racket.dt:g} s it stays within {rk4_orientation:.1e} rad of the exact orientation. "
            f"Remake: {remake(KEY)}.")


def conservation(racket, runs, seconds):
    """Energy and |L| error of every integrator."""
    fig, (axE, axL) = plt.subplots(1, 2, figsize=(11, 3.8), sharex=True, layout="constrained")
    table_drift = []
    for name, traj in runs.items():
        dE, dL = _energy_and_L_errors(traj)
        axE.semilogy(traj.t, np.maximum(dE, PLOT_FLOOR), color=COLORS[name], label=name, lw=1)
        axL.semilogy(traj.t, np.maximum(dL, PLOT_FLOOR), color=COLORS[name], label=name, lw=1)
        # every run against exact; exact itself (0 against itself by construction) against the independent referee
        orientation = (referee_error(racket, traj, [0]) if name == "exact"
                       else _max_orientation_error(traj, runs["exact"]))
        table_drift.append((name, dE[-1], dL[-1], float(np.max(orthonormality_error(traj.R))), orientation))
    axE.set_title("|E(t)/E(0) − 1|")
    axL.set_title("| |RᵀL| / |L| − 1 |  (body-frame angular momentum)")
    for a in (axE, axL):
        a.set_xlabel("t [s]")
        a.set_ylim(PLOT_FLOOR / 2, None)
    outside_legend(fig, (axE, axL), fontsize=8)
    errors = {n: {"energy": e, "body_L": l, "orthonormality_max": o, "orientation_max": a,
                  "orientation_against": "referee" if n == "exact" else "exact"}
              for n, e, l, o, a in table_drift}
    md = [
        f"Every integrator runs the racket for {racket.duration:g} s (to t_end) at dt = {racket.dt:g} s. "
        "Torque-free, both E and the world-frame L are constants. Why every integrator that steps L keeps the "
        "world L exactly, so that what differs is the body's view of it, |RᵀL|, and what each integrator keeps "
        "and how it fails: " + docs_link("index.md", INTEGRATORS_AT_A_GLANCE) + ". Near the separatrix the "
        "formulation matters more than the order: the lecture's `rk4` (R as 9 numbers, ω = R J0⁻¹ Rᵀ L) ends "
        f"{errors['rk4']['orientation_max']:.1e} rad from the exact motion, `rk4_body` "
        "(the same RK4 tableau on a unit quaternion and the body-frame angular momentum RᵀL) "
        f"{errors['rk4_body']['orientation_max']:.1e} rad.",
        "",
        "{figure:conservation}",
        "",
        "| integrator | \\|E(t_end)/E(0) − 1\\| | \\|RᵀL\\|/\\|L\\| − 1 at t_end | max ‖RᵀR − I‖ "
        "| max orientation error [rad] "
        f"| {wall_header(seconds.values(), 'wall time')} |",
        "|---|---|---|---|---|---|",
    ]
    for name, e, l, o, a in table_drift:
        wall = seconds.get(name)  # exact is the referee, run untimed
        against = " (against the referee)" if name == "exact" else ""
        md.append(f"| {name} | {e:.2e} | {l:.2e} | {o:.2e} | {a:.2e}{against} | "
                  f"{'—' if wall is None else wall_cell(wall, seconds.values())} |")
    md += [
        "",
        wall_note(seconds.values(), "wall time") + " `exact` (—) is the referee and is not timed. The orientation "
        "error of every run is against `exact`; exact's own, against itself 0 by construction, is measured against "
        "an independent solve of Euler's equations (`validation.referee`: DOP853 at rtol "
        f"{REFEREE_RTOL:g}, sharing no code with `reference/`), as the race and the sweep measure it.",
        "",
        "Reading the table. L is the world-frame angular momentum about the centre of mass — the state "
        "variable, constant here; RᵀL is the same vector in body coordinates, whose length changes only when "
        "R stops being a rotation (the lecture's Euler) or the integrator steps RᵀL itself (`rk4_body`). The "
        "orientation error is the angle of the rotation that takes the run's R to the exact one: it can never "
        "exceed π (two orientations are at most half a turn apart), so 3.14 rad means the run has lost the "
        "orientation entirely — its flips come at other times — not that it is a little worse than 1 rad.",
        "",
    ]
    md += _why_symplectic_gains_more(racket, runs, errors)
    figure = Figure("conservation", fig, "Energy and angular-momentum error over time, every integrator, tennis "
                    f"racket, dt = {racket.dt:g} s: look for the flat lines of the methods that keep a quantity "
                    "and the steps up at each flip of those that do not. Remake: " + remake(KEY) + ".")
    return Section("conservation", "Conservation: energy and angular momentum", "\n".join(md), [figure],
                   {"tennis_racket_final_errors": errors})


def _why_symplectic_gains_more(racket, runs, errors):
    """Why symplectic_euler ends with a larger energy error than the lecture's Euler on the racket: measured."""
    e, s = errors["euler"]["energy"], errors["symplectic_euler"]["energy"]
    h = racket.dt
    gain = one_step_energy_gain(runs["exact"], racket.bodies[0].J0, h)
    one = racket.replace(output_dt=h)
    first = {}
    for n in ("euler", "symplectic_euler"):  # one step of each from the scene's start
        T = rb.simulate(one, integrator=n, duration=h).kinetic_energy()[:, 0]
        first[n] = float(T[1] - T[0])
    word = "larger" if s > e else "smaller"
    return [
        f"Why `symplectic_euler` ends with a {word} energy error than the lecture's Euler here ({s:.2e} against "
        f"{e:.2e}): \"symplectic\" is a property of its translation. For the rotation both are first-order "
        "steps that gain energy, and from the same state they gain the same: one step adds ½h²uᵀJ0⁻¹u, "
        "u = ω_b × RᵀL (J0 the body's inertia tensor, the lecture's J in body coordinates; exact for the "
        "lecture's Euler, to O(h³) for the Lie–Euler rotation). The first step here: euler "
        f"+{first['euler']:.4e} J, symplectic_euler +{first['symplectic_euler']:.4e} J, ½h²uᵀJ0⁻¹u = "
        f"{gain:.4e} J. The gain is largest where RᵀL turns fastest, in each "
        "flip, and the two runs pass the flips at different moments (the lecture's Euler inflates the body, "
        "symplectic_euler does not), so what they have gathered after 20 s differs by a factor of about "
        f"{max(e, s) / min(e, s):.1f}. Neither ranks above the other for the energy; what symplectic_euler keeps "
        "is R on SO(3) and |RᵀL| (its column is 0).",
        "",
    ]


def orthonormality(progress, runs):
    """‖RᵀR − I‖: every integrator on the racket; and the lecture's Euler against its closed form."""
    spin = _pure_spin_scene()
    h = spin.dt
    progress("pure spin: euler")
    euler_spin = rb.simulate(spin, integrator="euler")
    w = np.linalg.norm(spin.bodies[0].angular_velocity)
    n_steps = np.round(euler_spin.t / h)
    closed = np.sqrt(2.0) * ((1.0 + h * h * w * w) ** n_steps - 1.0)
    measured = orthonormality_error(euler_spin.R[:, 0])
    res = {"omega": w, "dt": h, "final_measured": float(measured[-1]), "final_closed_form": float(closed[-1]),
           "max_relative_difference": float(np.max(np.abs(measured[1:] / closed[1:] - 1)))}
    fig, (axR, axS) = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained")
    worst = {}
    for name, traj in runs.items():
        err = orthonormality_error(traj.R[:, 0])
        worst[name] = float(np.max(err))
        axR.semilogy(traj.t, np.maximum(err, PLOT_FLOOR), color=COLORS[name], label=name, lw=1)
    racket_dt = next((tr.meta.get("dt") for n, tr in runs.items() if n != "exact"), None)
    axR.set_title("‖RᵀR − I‖, tennis racket" + (f", dt = {racket_dt:g} s" if racket_dt else ""), fontsize=9)
    axR.set_xlabel("t [s]")
    axS.plot(euler_spin.t, measured, color=COLORS["euler"], lw=2.5, label="euler, measured")
    axS.plot(euler_spin.t, closed, "k--", lw=1, label="√2((1 + h²|ω|²)ⁿ − 1)")
    axS.set_title(f"lecture's Euler, pure spin |ω| = {w:g} rad/s, h = {h:g} s", fontsize=9)
    axS.set_xlabel("t [s]")
    for a, ncol in ((axR, 4), (axS, 1)):  # each panel's legend below it, off the data
        a.legend(fontsize=7, ncol=ncol, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
    md = [
        "The slide's update R ← R + h (J⁻¹L)× R stretches R off SO(3) at every step (why, and the proof: "
        + docs_link("errata.md", ERRATUM_EULER) + "): for a pure spin about a principal axis, after n steps "
        "‖RᵀR − I‖ = √2((1 + h²|ω|²)ⁿ − 1) exactly. Measured and closed "
        f"form differ by at most {res['max_relative_difference']:.1e} (relative) here. "
        + ", ".join(f"`{n}`" for n, v in worst.items() if v <= TOL_SO3_ROUNDOFF)
        + f" stay on SO(3) to round-off (‖RᵀR − I‖ ≤ {TOL_SO3_ROUNDOFF:g} on the racket).",
        "",
        "{figure:orthonormality}",
        "",
    ]
    figure = Figure("orthonormality", fig, orthonormality_caption(res, worst))
    return Section("orthonormality", "Leaving SO(3): ‖RᵀR − I‖", "\n".join(md), [figure],
                   {"euler_pure_spin": res, "tennis_racket_orthonormality_max": worst})


# ‖RᵀR − I‖ below this over the racket's 2e4 steps is round-off: ~1e-16 per step, adding up as a random walk to
# ~1e-14; an integrator that leaves SO(3) by its truncation error (rk4: h⁴ per step) is far above it.
TOL_SO3_ROUNDOFF = 1e-13


def orthonormality_caption(res, worst):
    """What to look at in the orthonormality figure, with its numbers. worst: {integrator: max ‖RᵀR − I‖}."""
    kept = [n for n, v in worst.items() if v <= TOL_SO3_ROUNDOFF]
    drift = [n for n, v in worst.items() if v > TOL_SO3_ROUNDOFF and n != "euler"]
    left = ""
    if "euler" in worst:
        left = f"Left: look at the lecture's euler climbing to ‖RᵀR − I‖ = {worst['euler']:.2g}"
        if kept:
            left += f", while {', '.join(kept)} stay at round-off (below {TOL_SO3_ROUNDOFF:g})"
        if drift:
            left += f" and {', '.join(drift)} drift to at most {max(worst[n] for n in drift):.1e}"
        left += ". "
    return (left + "Right: look at the measured line and the closed form √2((1 + h²|ω|²)ⁿ − 1) lying on one "
            f"another, at most {res['max_relative_difference']:.1e} apart (relative). Remake: {remake(KEY)}.")


ENERGY_SCENE = "spinning-projectile"  # under gravity: the translation's energy error has a closed form
ENERGY_DTS = (1e-2, 1e-3)


def _translational_energy(traj, g, body=0):
    """E_t = |p|²/(2m) − m g·x of one body, J (its translation only; the rotation is not in it)."""
    m = traj.m[body]
    return np.sum(traj.p[:, body] ** 2, axis=1) / (2.0 * m) - m * traj.x[:, body] @ g


def euler_energy_closed(m, g, h, t):
    """E_t(t) − E_t(0) of the lecture's Euler under constant gravity g, after n = t/h steps: + ½ m |g|² h t.

    x ← x + h v (the old v), v ← v + h g: vₙ = v₀ + n h g and xₙ = x₀ + n h v₀ + h² g n(n − 1)/2, so
    ½ m |vₙ|² − m g·xₙ − E₀ = ½ m |g|² h² (n² − n(n − 1)) = ½ m |g|² h² n. For symplectic Euler (x moves with
    the new v) n(n − 1) becomes n(n + 1): − ½ m |g|² h t, the same size, the other sign.
    """
    return 0.5 * m * float(np.dot(g, g)) * h * np.asarray(t)


def one_step_energy_gain(traj0, J0, h):
    """½ h² uᵀ J0⁻¹ u, u = ω_b × L̄ (L̄ = RᵀL, ω_b = J0⁻¹ L̄): the rotational energy both first-order steps
    add in one step from a rotation R (the lecture's Euler exactly: Rᵀ⁺L = L̄ − h u, so T⁺ − T = −h ω_b·u +
    ½ h² uᵀJ0⁻¹u, and ω_b·u = 0; the Lie–Euler step of symplectic_euler to O(h³))."""
    Lb = traj0.R[0, 0].T @ traj0.L[0, 0]
    u = np.cross(np.linalg.solve(J0, Lb), Lb)
    return 0.5 * h * h * float(u @ np.linalg.solve(J0, u))


def euler_energy(progress):
    """The lecture's Euler's energy under gravity against its closed form, and symplectic Euler's beside."""
    scene = builtin.resolve(ENERGY_SCENE)
    g = np.asarray(scene.gravity, dtype=float)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    rows, seconds = [], 0.0
    for dt, ls in zip(ENERGY_DTS, ("-", "--")):
        for name, sign in (("euler", 1.0), ("symplectic_euler", -1.0)):
            progress(f"{ENERGY_SCENE}: {name} dt={dt:g}")
            traj, s = timed(rb.simulate, scene, integrator=name, dt=dt)
            seconds += s
            dE = _translational_energy(traj, g) - _translational_energy(traj, g)[0]
            closed = sign * euler_energy_closed(traj.m[0], g, dt, traj.t)
            rows.append({"integrator": name, "dt": dt, "final": float(dE[-1]), "closed_final": float(closed[-1]),
                         "max_difference": float(np.max(np.abs(dE - closed)))})
            ax.plot(traj.t, dE, ls, color=COLORS[name], lw=2.2, alpha=0.6, label=f"{name}, dt = {dt:g} s")
            ax.plot(traj.t, closed, ":", color="k", lw=1)
    ax.plot([], [], ":", color="k", label="closed form ±½ m|g|² h t")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("E_t(t) − E_t(0) [J]")
    ax.set_title(f"{ENERGY_SCENE}: energy of the translation, |p|²/(2m) − m g·x", fontsize=9)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    worst = max(r["max_difference"] for r in rows)
    md = [
        "Under gravity the lecture's Euler gains energy in the translation too, and there it has a closed form: "
        "x ← x + h v moves with the old velocity, so every step adds ½ m|g|² h² — after a time t, "
        "ΔE = +½ m|g|² h t, growing for ever however small h is. `symplectic_euler` moves with the new velocity "
        "and loses exactly as much (−½ m|g|² h t): on a fall neither stays bounded (the bounded energy error of a "
        f"symplectic method is a statement about bounded motions). Measured on `{ENERGY_SCENE}` (its translation; the rotation is "
        f"left out of E_t), at dt = {', '.join(f'{d:g}' for d in ENERGY_DTS)} s: the runs lie on the closed forms "
        f"to {worst:.1e} J.",
        "",
        "{figure:euler-energy}",
        "",
    ]
    figure = Figure("euler-energy", fig, "Energy of the translation of the spinning projectile, E_t(t) − E_t(0), "
                    "with the lecture's Euler (gains) and symplectic Euler (loses), at dt = "
                    f"{' and '.join(f'{d:g}' for d in ENERGY_DTS)} s, against the closed "
                    "form ±½ m|g|² h t (dotted): look for each thick line on its dotted one, and for the slope "
                    f"falling with the step as h does. Remake: {remake(KEY)}.")
    return Section("euler_energy", "The lecture's Euler under gravity: its energy in closed form", "\n".join(md),
                   [figure], {"euler_energy": {"scene": ENERGY_SCENE, "runs": rows, "seconds": seconds}})


def guide_label(order):
    """The legend entry of the convergence figure's guides of ``order``, in both panels (one entry)."""
    return f"guide, order {order}: slope {order} against dt, −{order} against wall time"


def convergence(progress):
    """Convergence order and cost on the spinning projectile (full inertia, gravity)."""
    proj = builtin.resolve("spinning-projectile")
    progress("projectile: exact")
    proj_exact = rb.simulate(proj, integrator="exact")
    order_rows, cost = [], {}
    for name in FIXED_STEP:
        errs, secs = [], []
        for dt in ORDER_DTS:
            progress(f"order: {name} dt={dt:g}")
            traj, s = timed_wall(rb.simulate, proj, integrator=name, dt=dt)
            errs.append(_max_orientation_error(traj, proj_exact))
            secs.append(s)
        cost[name] = (secs, errs)
        order_rows.append((name, INTEGRATORS[name].order, _fit_order(ORDER_DTS, errs), errs[-1], secs[-1]))
    errs, secs = [], []
    for rtol in ADAPTIVE_RTOLS:
        progress(f"adaptive rtol={rtol:g}")
        traj, s = timed_wall(rb.simulate, proj, integrator="adaptive", rtol=rtol, atol=rtol * 1e-2)
        errs.append(_max_orientation_error(traj, proj_exact))
        secs.append(s)
    cost["adaptive"] = (secs, errs)
    walls = [t for s, _ in cost.values() for t in s]  # every timed run, the figure's points
    data = {"orders": {n: {"declared": d, "measured": m, "finest_error": e, "finest_seconds": s.min,
                           "finest_seconds_max": s.max, "finest_runs": s.runs}
                       for n, d, m, e, s in order_rows},
            "work_precision": {n: {"seconds": [t.min for t in s], "seconds_max": [t.max for t in s],
                                   "runs": [t.runs for t in s], "error": e} for n, (s, e) in cost.items()}}

    fig, (axO, axW) = plt.subplots(1, 2, figsize=(11.5, 3.8), layout="constrained")
    for name in FIXED_STEP:
        axO.loglog(ORDER_DTS, cost[name][1], "o-", color=COLORS[name], label=name)
    # slope guides: error ∝ dt^p for p = 1, 2, 4, each 3× above the methods of declared order p at the finest
    # step (so it runs beside them), labelled at its coarse end
    dts = np.array(ORDER_DTS, dtype=float)
    for order, ls in ((1, ":"), (2, "--"), (4, "-.")):
        of_order = [cost[n][1][-1] for n in FIXED_STEP if INTEGRATORS[n].order == order]
        if not of_order:
            continue
        guide = 3.0 * max(of_order) * (dts / dts[-1]) ** order
        axO.loglog(dts, guide, color="0.45", ls=ls, lw=1.0, label=guide_label(order))
        axO.annotate(str(order), (dts[0], guide[0]), xytext=(3, 0), textcoords="offset points", fontsize=7,
                     color="0.35", va="center")
    axO.minorticks_off()
    axO.set_xticks(dts, [f"{d:g}" for d in dts])
    axO.set_xlabel("dt [s]")
    axO.set_ylabel("max orientation error [rad]")
    axO.set_title("error against step")
    for name, (s, e) in cost.items():  # each point at its minimum, a bar to its slowest run (the spread)
        axW.loglog([t.min for t in s], e, "o-", color=COLORS[name], label=name)
        axW.hlines(e, [t.min for t in s], [t.max for t in s], color=COLORS[name], lw=2.5, alpha=0.5)
    axW.plot([], [], color="0.5", lw=2.5, alpha=0.5, label="bar: from the fastest run to the slowest (the spread)")
    # slope guides: a run of a fixed-step method of order p costs ∝ 1/dt, so its error ∝ (wall time)^−p; each guide
    # runs 3× above the method of order p with the largest error, over that method's span of wall time, labelled at
    # its dear (finest) end
    for order, ls in ((1, ":"), (2, "--"), (4, "-.")):
        of_order = [n for n in FIXED_STEP if INTEGRATORS[n].order == order]
        if not of_order:
            continue
        secs, errs = cost[max(of_order, key=lambda n: cost[n][1][-1])]
        span = np.array([secs[0].min, secs[-1].min])  # coarsest (cheapest) and finest run
        guide = 3.0 * errs[-1] * (span / span[1]) ** -order
        axW.loglog(span, guide, color="0.45", ls=ls, lw=1.0, label=guide_label(order))  # one legend entry for both
        axW.annotate(f"−{order}", (span[1], guide[1]), xytext=(3, 0), textcoords="offset points", fontsize=7,
                     color="0.35", va="center")
    axW.set_xlabel(f"wall time [s], {wall_kind(walls)}")
    axW.set_title("what accuracy costs in time")
    outside_legend(fig, (axO, axW))
    md = [
        f"Scene `spinning-projectile` (full non-diagonal inertia, tilted, off-axis spin, under gravity), "
        f"every run for {proj.duration:g} s; error = largest orientation error against `exact` over all output "
        "samples; "
        f"order = least-squares slope over dt = {', '.join(f'{d:g}' for d in ORDER_DTS)} s. "
        f"`adaptive` is run at rtol = {', '.join(f'{r:g}' for r in ADAPTIVE_RTOLS)} (atol = rtol/100). "
        + wall_note(walls, "wall time", again=True) + " In the figure each point sits at its minimum, with a bar to "
        "its slowest run.",
        "",
        "| integrator | declared order | measured order | error at dt = "
        f"{ORDER_DTS[-1]:g} s [rad] | {wall_header([r[4] for r in order_rows], 'wall time')} | preserves |",
        "|---|---|---|---|---|---|",
    ]
    for name, d, m, e, s in order_rows:
        md.append(f"| {name} | {d} | {m:.2f} | {e:.2e} | {wall_cell(s, [r[4] for r in order_rows])} "
                  f"| {INTEGRATORS[name].preserves} |")
    ceiling = [n for n in (ceiling_note(name, INTEGRATORS[name].order, ORDER_DTS, cost[name][1])
                           for name in FIXED_STEP) if n]
    md += ["", *([" ".join(ceiling), ""] if ceiling else []), "{figure:convergence}", ""]
    figure = Figure("convergence", fig, "Left: the error against the step, with guides of slope 1, 2 and 4: look "
                    "for each method's line parallel to the guide of its order. Right: the same runs (and `adaptive` "
                    "over rtol) as error against wall time, with the same guides at slopes −1, −2 and −4 (a run of "
                    "a fixed-step method costs ∝ 1/dt, so error ∝ dt^p ∝ (wall time)^−p): lower left is better; "
                    "look for where the fourth-order methods overtake the cheap first-order ones. "
                    f"Remake: {remake(KEY)}.")
    return Section("convergence", "Convergence order and cost", "\n".join(md), [figure], data)


# The headings of the docs pages this section links to (tests/test_report.py checks they exist).
INTEGRATORS_AT_A_GLANCE = "Integrators at a glance"  # docs/index.md
ERRATUM_EULER = "3. The explicit Euler step for R leaves SO(3) (omission; misleading)"  # docs/errata.md

INTRO = [
    "The lecture's algorithm for a body in free flight, and what each integrator makes of it. The exact "
    "motion (`exact`: ballistic centre of mass, torque-free rotation from Jacobi elliptic functions) is the "
    "referee; `tests/test_free_rotation.py` checks it against an independent DOP853 solve of Euler's "
    "equations and the quaternion ODE.",
    "",
]


# --- the section ----------------------------------------------------------------------------------


def section(progress):
    racket = builtin.resolve("tennis-racket")
    runs, seconds = _racket_runs(progress, racket)
    parts = [
        flip(racket, runs, seconds),
        conservation(racket, runs, seconds),
        orthonormality(progress, runs),
        euler_energy(progress),
        convergence(progress),
    ]
    return join(KEY, "Free flight: integrators against the exact motion", INTRO, parts)


def _pure_spin_scene():
    """The major-axis box spun exactly about its major principal axis: ω stays constant, analytically."""
    base = builtin.resolve("major-axis-spin")
    body = base.bodies[0]
    _, V = np.linalg.eigh(body.J0)  # principal axes in the body frame, moments ascending
    axis_world = quat_wxyz_to_matrix(body.orientation) @ V[:, 2]
    spun = replace(body, angular_velocity=5.0 * axis_world)
    return base.replace(bodies=(spun,), effects=(), duration=5.0, dt=1e-3, output_dt=1e-2)
