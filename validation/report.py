"""The report: the main job. Every number and figure in it is computed here, by code anyone can rerun.

A section is one function ``section(progress) -> Section``: Markdown text plus figures. ``write_report``
runs the sections, renders the figures to PNG and writes ``index.md`` and ``results.json`` into the output
folder — all into a fresh folder first, which then replaces the old one whole, so a report is never half
written.

    rigid report --out docs/report            # everything: index.md, results.json, figures/
    rigid report --only free-flight           # one section: section-free-flight.md, its figures
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import reference as rb  # noqa: E402
from reference.algebra import orthonormality_error, quat_wxyz_to_matrix, rotation_angle_between  # noqa: E402
from reference.integrators import INTEGRATORS  # noqa: E402
from reference.trajectory import jsonable  # noqa: E402

from . import builtin  # noqa: E402

# Energy and momentum errors below this are round-off; the log plots clip there so a zero stays visible.
PLOT_FLOOR = 1e-17


@dataclass
class Figure:
    name: str  # file name without extension
    fig: object  # a matplotlib Figure
    caption: str


@dataclass
class Section:
    key: str
    title: str
    markdown: str  # may contain "{figure:NAME}" where a figure goes; the rest are appended
    figures: list = field(default_factory=list)
    data: dict = field(default_factory=dict)  # numbers for results.json
    files: dict = field(default_factory=dict)  # extra pages written beside index.md: name -> text


def _remake(key):
    return f"`rigid report --only {key} --out DIR`"


# ----------------------------------------------------------------------------------------------------
# Free flight
# ----------------------------------------------------------------------------------------------------

FIXED_STEP = [name for name, it in INTEGRATORS.items() if it.fixed_step]
ORDER_DTS = (1e-2, 5e-3, 2.5e-3, 1.25e-3)
ADAPTIVE_RTOLS = (1e-5, 1e-7, 1e-9, 1e-11)
COLORS = {"euler": "tab:red", "symplectic_euler": "tab:orange", "rk4": "tab:blue", "rkmk4": "tab:green",
          "splitting": "tab:purple", "adaptive": "tab:brown", "exact": "black"}


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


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


def free_flight_section(progress):
    key = "free-flight"
    racket = builtin.resolve("tennis-racket")
    data = {}

    # 1. The flip, exact and with rk4 at the scene's dt.
    progress("tennis racket: exact")
    exact = rb.simulate(racket, integrator="exact")
    runs = {}
    for name in INTEGRATORS:
        if name == "exact":
            continue
        progress(f"tennis racket: {name}")
        runs[name], seconds = _timed(rb.simulate, racket, integrator=name)
        data.setdefault("tennis_racket_seconds", {})[name] = seconds
    runs["exact"] = exact

    w_exact = exact.body_omega()[:, 0]
    w_rk4 = runs["rk4"].body_omega()[:, 0]
    fig1, ax = plt.subplots(figsize=(8, 4.0))
    for k, c in zip(range(3), ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(exact.t, w_exact[:, k], color=c, lw=1.6, label=f"ω{k + 1} exact")
        ax.plot(runs["rk4"].t, w_rk4[:, k], color="k", lw=0.7, ls="--", label="rk4, dt = 1 ms" if k == 0 else None)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("body-frame ω [rad/s]")
    ax.set_title("Tennis racket 0.1×0.4×0.8 m spun about its intermediate axis")
    ax.legend(ncol=4, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    fig1.tight_layout()
    flips = int(np.sum(np.diff(np.sign(w_exact[:, 1])) != 0))
    data["tennis_racket_flips_exact"] = flips

    # 2. Energy and |L| error of every integrator.
    fig2, (axE, axL) = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    table_drift = []
    for name, traj in runs.items():
        dE, dL = _energy_and_L_errors(traj)
        axE.semilogy(traj.t, np.maximum(dE, PLOT_FLOOR), color=COLORS[name], label=name, lw=1)
        axL.semilogy(traj.t, np.maximum(dL, PLOT_FLOOR), color=COLORS[name], label=name, lw=1)
        table_drift.append((name, dE[-1], dL[-1], float(np.max(orthonormality_error(traj.R)))))
    axE.set_title("|E(t)/E(0) − 1|")
    axL.set_title("| |RᵀL| / |L| − 1 |  (body-frame angular momentum)")
    for a in (axE, axL):
        a.set_xlabel("t [s]")
        a.set_ylim(PLOT_FLOOR / 2, None)
    axE.legend(fontsize=7, ncol=2)
    fig2.tight_layout()
    data["tennis_racket_final_errors"] = {n: {"energy": e, "body_L": l, "orthonormality_max": o} for n, e, l, o in table_drift}

    # 3. ‖RᵀR − I‖: every integrator on the racket; and the lecture's Euler against its closed form.
    spin = _pure_spin_scene()
    h = spin.dt
    progress("pure spin: euler")
    euler_spin = rb.simulate(spin, integrator="euler")
    w = np.linalg.norm(spin.bodies[0].angular_velocity)
    n_steps = np.round(euler_spin.t / h)
    closed = np.sqrt(2.0) * ((1.0 + h * h * w * w) ** n_steps - 1.0)
    measured = orthonormality_error(euler_spin.R[:, 0])
    data["euler_pure_spin"] = {"omega": w, "dt": h, "final_measured": float(measured[-1]),
                               "final_closed_form": float(closed[-1]),
                               "max_relative_difference": float(np.max(np.abs(measured[1:] / closed[1:] - 1)))}
    fig3, (axR, axS) = plt.subplots(1, 2, figsize=(10, 3.8))
    for name, traj in runs.items():
        axR.semilogy(traj.t, np.maximum(orthonormality_error(traj.R[:, 0]), PLOT_FLOOR), color=COLORS[name],
                     label=name, lw=1)
    axR.set_title("‖RᵀR − I‖, tennis racket, dt = 1 ms")
    axR.set_xlabel("t [s]")
    axR.legend(fontsize=7, ncol=2)
    axS.plot(euler_spin.t, measured, color=COLORS["euler"], lw=2.5, label="euler, measured")
    axS.plot(euler_spin.t, closed, "k--", lw=1, label="√2((1 + h²|ω|²)ⁿ − 1)")
    axS.set_title(f"lecture's Euler, pure spin |ω| = {w:g} rad/s, h = {h:g} s")
    axS.set_xlabel("t [s]")
    axS.legend(fontsize=8)
    fig3.tight_layout()

    # 4. Convergence order and cost on the spinning projectile (full inertia, gravity).
    proj = builtin.resolve("spinning-projectile")
    progress("projectile: exact")
    proj_exact = rb.simulate(proj, integrator="exact")
    order_rows, cost = [], {}
    for name in FIXED_STEP:
        errs, secs = [], []
        for dt in ORDER_DTS:
            progress(f"order: {name} dt={dt:g}")
            traj, s = _timed(rb.simulate, proj, integrator=name, dt=dt)
            errs.append(_max_orientation_error(traj, proj_exact))
            secs.append(s)
        cost[name] = (secs, errs)
        order_rows.append((name, INTEGRATORS[name].order, _fit_order(ORDER_DTS, errs), errs[-1], secs[-1]))
    errs, secs = [], []
    for rtol in ADAPTIVE_RTOLS:
        progress(f"adaptive rtol={rtol:g}")
        traj, s = _timed(rb.simulate, proj, integrator="adaptive", rtol=rtol, atol=rtol * 1e-2)
        errs.append(_max_orientation_error(traj, proj_exact))
        secs.append(s)
    cost["adaptive"] = (secs, errs)
    data["orders"] = {n: {"declared": d, "measured": m, "finest_error": e, "finest_seconds": s}
                      for n, d, m, e, s in order_rows}
    data["work_precision"] = {n: {"seconds": s, "error": e} for n, (s, e) in cost.items()}

    fig4, (axO, axW) = plt.subplots(1, 2, figsize=(10, 3.8))
    for name in FIXED_STEP:
        axO.loglog(ORDER_DTS, cost[name][1], "o-", color=COLORS[name], label=name)
    axO.set_xlabel("dt [s]")
    axO.set_ylabel("max orientation error [rad]")
    axO.set_title("error against step")
    axO.legend(fontsize=7)
    for name, (s, e) in cost.items():
        axW.loglog(s, e, "o-", color=COLORS[name], label=name)
    axW.set_xlabel("wall time [s]")
    axW.set_title("what accuracy costs in time")
    fig4.tight_layout()

    md = [
        "The lecture's algorithm for a body in free flight, and what each integrator makes of it. The exact "
        "motion (`exact`: ballistic centre of mass, torque-free rotation from Jacobi elliptic functions) is the "
        "referee; `tests/test_free_rotation.py` checks it against an independent DOP853 solve of Euler's "
        "equations and the quaternion ODE.",
        "",
        "### The tennis racket (Dzhanibekov) flip",
        "",
        f"Spun about its intermediate axis, the box turns over again and again: the exact solution changes the "
        f"sign of ω₂ {flips} times in {racket.duration:g} s. rk4 at the scene's step (dashed) lies on it.",
        "",
        "{figure:tennis-racket-flip}",
        "",
        "### Conservation: energy and angular momentum",
        "",
        "Torque-free, both E and the world-frame L are constants. L is a state variable with L̇ = τ = 0, so every "
        "integrator keeps the world L exactly; what differs is the body's view of it, |RᵀL|, which equals |L| "
        "only while R is a rotation. The lecture's Euler gains energy every step; `symplectic_euler` (a Lie–Euler "
        "rotation) is first order too; `splitting` keeps R on SO(3) and its energy error oscillates without "
        "drift; `rk4` and `rkmk4` are accurate to O(h⁴).",
        "",
        "{figure:conservation}",
        "",
        "| integrator | \\|E(T)/E(0) − 1\\| | \\|RᵀL\\|/\\|L\\| − 1 at T | max ‖RᵀR − I‖ | wall time [s] |",
        "|---|---|---|---|---|",
    ]
    for name, e, l, o in table_drift:
        secs = data.get("tennis_racket_seconds", {}).get(name)
        md.append(f"| {name} | {e:.2e} | {l:.2e} | {o:.2e} | {'' if secs is None else f'{secs:.2f}'} |")
    md += [
        "",
        "### Leaving SO(3): ‖RᵀR − I‖",
        "",
        "The slide's update R ← R + h (J⁻¹L)× R equals (I + h[ω]×) R, and I + h[ω]× has singular values "
        "1, √(1 + h²|ω|²), √(1 + h²|ω|²) (derivation `euler_rotation_drift`). For a pure spin about a principal "
        f"axis ω stays constant, so after n steps ‖RᵀR − I‖ = √2((1 + h²|ω|²)ⁿ − 1) exactly: measured and closed "
        f"form differ by at most {data['euler_pure_spin']['max_relative_difference']:.1e} (relative) here. "
        "`rkmk4`, `splitting` and `exact` stay on SO(3) to round-off.",
        "",
        "{figure:orthonormality}",
        "",
        "### Convergence order and cost",
        "",
        f"Scene `spinning-projectile` (full non-diagonal inertia, tilted, off-axis spin, under gravity), "
        f"{proj.duration:g} s; error = largest orientation error against `exact` over all output samples; "
        f"order = least-squares slope over dt = {', '.join(f'{d:g}' for d in ORDER_DTS)} s. "
        f"`adaptive` is run at rtol = {', '.join(f'{r:g}' for r in ADAPTIVE_RTOLS)} (atol = rtol/100). "
        "Wall times are of this machine and run; they vary by a few percent between runs.",
        "",
        "| integrator | declared order | measured order | error at dt = "
        f"{ORDER_DTS[-1]:g} s [rad] | wall time [s] | preserves |",
        "|---|---|---|---|---|---|",
    ]
    for name, d, m, e, s in order_rows:
        md.append(f"| {name} | {d} | {m:.2f} | {e:.2e} | {s:.2f} | {INTEGRATORS[name].preserves} |")
    md += ["", "{figure:convergence}", ""]

    remake = _remake(key)
    figures = [
        Figure("tennis-racket-flip", fig1, f"Body-frame angular velocity of the tennis racket. Remake: {remake}."),
        Figure("conservation", fig2, f"Energy and angular-momentum error over time, every integrator, tennis racket, "
                                     f"dt = {racket.dt:g} s. Remake: {remake}."),
        Figure("orthonormality", fig3, f"Left: ‖RᵀR − I‖ for every integrator. Right: the lecture's Euler against "
                                       f"its closed form. Remake: {remake}."),
        Figure("convergence", fig4, f"Left: measured convergence. Right: work-precision. Remake: {remake}."),
    ]
    return Section(key, "Free flight: integrators against the exact motion", "\n".join(md), figures, data)


def _pure_spin_scene():
    """The major-axis box spun exactly about its major principal axis: ω stays constant, analytically."""
    base = builtin.resolve("major-axis-spin")
    body = base.bodies[0]
    _, V = np.linalg.eigh(body.J0)  # principal axes in the body frame, moments ascending
    axis_world = quat_wxyz_to_matrix(body.orientation) @ V[:, 2]
    spun = replace(body, angular_velocity=5.0 * axis_world)
    return base.replace(bodies=(spun,), effects=(), duration=5.0, dt=1e-3, output_dt=1e-2)


# ----------------------------------------------------------------------------------------------------
# Derivations
# ----------------------------------------------------------------------------------------------------


def derivations_section(progress):
    import derivations

    progress("derivations")
    results = derivations.run_all()
    md = [
        "Every identity the lecture uses, proven with sympy on general symbols and, where `reference/` computes "
        "the same quantity, cross-checked against the code at random points. The full page with statements and "
        "proof outlines is [derivations.md](derivations.md) (written beside this report); the hand-written "
        "discussion of the slides' errors, with the extraction artefacts told apart, is `docs/errata.md` in the "
        "repository. Remake: `rigid derive` (table), `rigid report --only derivations --out DIR` (pages).",
        "",
        "| # | identity | slide topic | holds | numeric cross-check | erratum |",
        "|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(results, 1):
        num = "—" if r.numeric_check is None else ("passed" if r.numeric_check else "**FAILED**")
        md.append(f"| {k} | `{r.name}` | {r.topic} | {'yes' if r.holds else '**NO**'} | {num} | "
                  f"{'yes' if r.erratum else ''} |")
    errata = [r for r in results if r.erratum]
    if errata:
        md += ["", "Errata found:", ""]
        md += [f"- **{r.name}**: {r.erratum}" for r in errata]
    data = derivations.to_json(results)
    return Section("derivations", "Derivations and errata", "\n".join(md), [], data,
                   files={"derivations.md": derivations.markdown(results)})


# ----------------------------------------------------------------------------------------------------
# Engines
# ----------------------------------------------------------------------------------------------------

ENGINE_SCENES = ("spinning-projectile", "symmetric-top", "major-axis-spin", "tennis-racket")
ENGINE_RUNS = (("mujoco", {"integrator": "RK4"}), ("mujoco", {"integrator": "Euler"}), ("pybullet", {}),
               ("reference", {"integrator": "rk4"}))


def engines_section(progress):
    from . import engines

    rows, curves = [], {}
    for name in ENGINE_SCENES:
        scene = builtin.resolve(name)
        progress(f"engines: {name} exact")
        exact = rb.simulate(scene, integrator="exact")
        for engine, options in ENGINE_RUNS:
            label = engine + (f" {options['integrator']}" if options else "")
            progress(f"engines: {name} {label}")
            traj, seconds = _timed(engines.run, scene, engine=engine, **options)
            err = rotation_angle_between(traj.R[:, 0], exact.R[:, 0])
            E = traj.kinetic_energy()[:, 0]
            rows.append((name, label, float(err.max()), float(np.max(np.linalg.norm(traj.x[:, 0] - exact.x[:, 0],
                                                                                     axis=-1))),
                         float(E[-1] / E[0] - 1) if "gravity" not in scene.effects else None, seconds))
            if name == "spinning-projectile":
                curves[label] = (traj.t, err)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for label, (t, err) in curves.items():
        ax.semilogy(t, np.maximum(err, PLOT_FLOOR), label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("orientation error against exact [rad]")
    ax.set_title("spinning-projectile, dt = 1 ms, every engine")
    ax.legend(fontsize=8)
    fig.tight_layout()
    md = [
        "The same built-in scenes in MuJoCo and pybullet, through `validation.engines.run`, against the exact "
        "motion. How every scene parameter is translated for each engine (frames, quaternion order, body-frame "
        "angular velocity in MuJoCo, pybullet's default damping switched off) is in "
        "[engines.md](../engines.md); `rigid simulate SCENE --engine E --explain` prints it for one scene. "
        "pybullet offers only semi-implicit Euler, so it converges at first order; its multibody step equals "
        "MuJoCo's Euler in free flight. The tennis racket runs near the separatrix and amplifies every error.",
        "",
        "| scene | engine | max orientation error [rad] | max COM error [m] | kinetic energy drift | wall time [s] |",
        "|---|---|---|---|---|---|",
    ]
    for name, label, e, x, dE, sec in rows:
        md.append(f"| {name} | {label} | {e:.2e} | {x:.2e} | {'(gravity)' if dE is None else f'{dE:+.2e}'} | "
                  f"{sec:.2f} |")
    md += ["", "{figure:engines}", ""]
    data = {"rows": [dict(zip(("scene", "engine", "orientation", "x", "energy_drift", "seconds"), r)) for r in rows]}
    figures = [Figure("engines", fig, f"Orientation error of each engine over time. Remake: {_remake('engines')}.")]
    return Section("engines", "The same scenes in MuJoCo and pybullet", "\n".join(md), figures, data)


SECTIONS = {
    "free-flight": free_flight_section,
    "engines": engines_section,
    "derivations": derivations_section,
}


# ----------------------------------------------------------------------------------------------------
# Writing
# ----------------------------------------------------------------------------------------------------


def versions():
    """Versions of everything that made the report: the simulator's, plus what the report and engines use."""
    import importlib.metadata as md

    from reference.simulate import package_versions

    out = package_versions()
    for pkg in ("sympy", "matplotlib", "mujoco", "pybullet"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def write_report(out="docs/report", only=None, progress=None):
    """Run the sections and write ``out/index.md``, ``out/results.json`` and ``out/figures/*.png``
    (with ``only``: ``out/section-SECTION.md`` and ``out/results-SECTION.json`` instead of the first two).

    Everything is made in a temporary folder first and moved into ``out`` only when complete; other files
    in ``out`` are never touched.
    """
    keys = list(SECTIONS) if only is None else [only]
    unknown = [k for k in keys if k not in SECTIONS]
    if unknown:
        from .cli import CLIError

        raise CLIError(f"unknown section {unknown[0]!r}; sections: {', '.join(SECTIONS)}")
    if progress is None:
        progress = _stderr_progress()
    out = os.path.abspath(out)
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix=".report-partial-", dir=out)  # same file system: renames are atomic
    try:
        os.makedirs(os.path.join(work, "figures"))
        sections = []
        for k in keys:
            t0 = time.perf_counter()
            section = SECTIONS[k](progress)
            section.data["seconds"] = time.perf_counter() - t0
            sections.append(section)
        # The whole report is index.md + results.json; one section alone (--only) goes to section-SECTION.md +
        # results-SECTION.json, so that remaking one figure never truncates the full report.
        page, data_file = ("index.md", "results.json") if only is None else (f"section-{only}.md", f"results-{only}.json")
        text = _render(sections, work)
        with open(os.path.join(work, page), "w", encoding="utf-8") as fh:
            fh.write(text)
        extra = []
        for section in sections:
            for name, text_of_page in section.files.items():
                with open(os.path.join(work, name), "w", encoding="utf-8") as fh:
                    fh.write(text_of_page)
                extra.append(name)
        results = {"versions": versions(), "sections": {s.key: s.data for s in sections}}
        with open(os.path.join(work, data_file), "w", encoding="utf-8") as fh:
            json.dump(results, fh, indent=2, sort_keys=True, default=jsonable)
        _swap_into_place(work, out, (page, data_file) + tuple(extra))
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    progress(None)
    return os.path.join(out, page)


def _render(sections, folder):
    v = versions()
    lines = [
        "# Rigid-body reference: report",
        "",
        "Generated by `rigid report`; every figure and number below is computed by the code in this repository "
        "(see each caption for the command that remakes it).",
        "",
        "Versions: " + ", ".join(f"{k} {val}" for k, val in v.items()) + ".",
        "",
        "Contents: " + ", ".join(f"[{s.title}](#{s.key})" for s in sections),
        "",
    ]
    for s in sections:
        lines += [f'<a id="{s.key}"></a>', "", f"## {s.title}", ""]
        body = s.markdown
        for f in s.figures:
            path = os.path.join(folder, "figures", f"{f.name}.png")
            f.fig.savefig(path, dpi=110, metadata={"Software": None})
            plt.close(f.fig)
            block = f"![{f.name}](figures/{f.name}.png)\n\n*{f.caption}*"
            token = "{figure:" + f.name + "}"
            body = body.replace(token, block) if token in body else body + "\n\n" + block
        lines += [body, ""]
    return "\n".join(lines)


def _swap_into_place(work, out, files):
    """Move the finished report from ``work`` into ``out``, touching nothing else there.

    Each file is renamed over its old version, so it appears whole or not at all. Figures of sections not
    remade (``--only``) and other files in ``out`` (hand-written docs, say) are left alone.
    """
    figures = os.path.join(out, "figures")
    os.makedirs(figures, exist_ok=True)
    for name in sorted(os.listdir(os.path.join(work, "figures"))):
        os.replace(os.path.join(work, "figures", name), os.path.join(figures, name))
    for name in files:
        os.replace(os.path.join(work, name), os.path.join(out, name))
    shutil.rmtree(work, ignore_errors=True)


def _stderr_progress():
    start = time.perf_counter()

    def progress(what):
        if what is None:
            print(f"[report {time.perf_counter() - start:6.1f}s] done", file=sys.stderr)
        else:
            print(f"[report {time.perf_counter() - start:6.1f}s] {what}", file=sys.stderr, flush=True)

    return progress

