"""Report section "engines": the same built-in scenes in MuJoCo and pybullet, against the exact motion.

Remake: ``rigid report --only engines``.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

import reference as rb
from reference.algebra import rotation_angle_between

from .. import builtin
from .common import PLOT_FLOOR, Figure, Section, remake, timed

KEY = "engines"

ENGINE_SCENES = ("spinning-projectile", "tumbling-projectile", "symmetric-top", "major-axis-spin", "tennis-racket")
ENGINE_RUNS = (("mujoco", {"integrator": "RK4"}), ("mujoco", {"integrator": "Euler"}), ("pybullet", {}),
               ("reference", {"integrator": "rk4"}))
# Extra runs at a finer step: (scene, engine, options, dt) — pybullet is first order, so its 10 s tumbling
# projectile is shown at dt = 1e-4 too (the engines issue's bound: about 0.1 rad there).
EXTRA_RUNS = (("tumbling-projectile", "pybullet", {}, 1e-4),)


def section(progress):
    from .. import engines as adapters

    rows, curves = [], {}
    for name in ENGINE_SCENES:
        scene = builtin.resolve(name)
        progress(f"engines: {name} exact")
        exact = rb.simulate(scene, integrator="exact")
        runs = [(engine, options, None) for engine, options in ENGINE_RUNS]
        runs += [(engine, options, dt) for scene_name, engine, options, dt in EXTRA_RUNS if scene_name == name]
        for engine, options, dt in runs:
            label = engine + (f" {options['integrator']}" if options else "") + (f" dt={dt:g}" if dt else "")
            progress(f"engines: {name} {label}")
            traj, seconds = timed(adapters.run, scene, engine=engine, dt=dt, **options)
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
    figures = [Figure("engines", fig, f"Orientation error of each engine over time. Remake: {remake(KEY)}.")]
    return Section(KEY, "The same scenes in MuJoCo and pybullet", "\n".join(md), figures, data)
