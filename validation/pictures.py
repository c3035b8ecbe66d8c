"""Pictures of the motion: the quantities people look at, over time, for one or several trajectories.

    QUANTITIES                 name -> Quantity (label, unit, how to compute it, log axis?)
    plot_trajectories(runs, show, body=None)   -> a matplotlib Figure, a panel per quantity, one line per run
    plot(traj, …, show=[…], scene=None)         the same for trajectories, gravity found from their scene
    legend_label(traj)         "mujoco rk4, dt = 1e-3 s" from the trajectory's own meta

A run is (trajectory, gravity): gravity (3,) m/s² or None, for the potential energy. Every panel has its
label and unit; contact events, when a trajectory has them, are marked on the time axis of every panel.
The style is the project's (validation.plots): readable at slide size, vector output where asked.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .plots import PLOT_FLOOR, plt

__all__ = ["QUANTITIES", "Quantity", "plot_trajectories", "plot", "gravity_of", "legend_label", "PlotError"]


class PlotError(ValueError):
    """A request the plot cannot answer: an unknown quantity, a trajectory without what it needs."""


@dataclass(frozen=True)
class Quantity:
    """One panel: label and unit of the y axis, and values(traj, i, gravity) -> (T,) or (T, k) with names."""

    name: str
    label: str
    unit: str
    values: Callable
    parts: tuple = ()  # names of the columns of a (T, k) value, for the legend
    log: bool = False
    needs: str = ""  # "inertia" (m and J0 in the trajectory), "" for none


def _omega_body(traj, i, g):
    return traj.body_omega()[:, i]


def _L(traj, i, g):
    L = traj.L[:, i]
    return np.column_stack([L, np.linalg.norm(np.einsum("tji,tj->ti", traj.R[:, i], L), axis=1)])


def _energy(traj, i, g):
    T = traj.kinetic_energy()[:, i]
    m = traj.m[i] if np.isfinite(traj.m[i]) else 0.0
    V = -m * traj.x[:, i] @ np.asarray(g, dtype=float) if g is not None else np.zeros_like(T)
    return np.column_stack([T, V, T + V])


def _energy_error(traj, i, g):
    E = _energy(traj, i, g)[:, 2]
    scale = abs(E[0]) if E[0] != 0.0 else max(float(np.max(np.abs(E))), 1e-300)
    return np.maximum(np.abs(E - E[0]) / scale, PLOT_FLOOR)


def _orthonormality(traj, i, g):
    from reference.algebra import orthonormality_error

    return np.maximum(orthonormality_error(traj.R[:, i]), PLOT_FLOOR)


def _height(traj, i, g):
    if g is None or not np.any(g):
        return traj.x[:, i, 2]
    up = -np.asarray(g, dtype=float) / np.linalg.norm(g)
    return traj.x[:, i] @ up


def _speed(traj, i, g):
    return np.linalg.norm(traj.p[:, i], axis=1) / traj.m[i]


QUANTITIES = {q.name: q for q in (
    Quantity("omega", "body-frame ω", "rad/s", _omega_body, parts=("ω₁", "ω₂", "ω₃"), needs="inertia"),
    Quantity("L", "world L and |RᵀL|", "kg m²/s", _L, parts=("Lx", "Ly", "Lz", "|RᵀL|")),
    Quantity("energy", "energy", "J", _energy, parts=("kinetic", "potential", "total"), needs="inertia"),
    Quantity("energy-error", "|E − E₀| / |E₀|", "", _energy_error, log=True, needs="inertia"),
    Quantity("orthonormality", "‖RᵀR − I‖", "", _orthonormality, log=True),
    Quantity("height", "height", "m", _height),
    Quantity("position", "position", "m", lambda traj, i, g: traj.x[:, i], parts=("x", "y", "z")),
    Quantity("speed", "speed |v|", "m/s", _speed, needs="inertia"),
)}

STYLES = ("-", "--", ":", "-.")


def legend_label(traj):
    """Engine, integrator and step from the trajectory's meta: "reference rk4, dt = 0.001 s"."""
    meta = traj.meta
    engine = meta.get("engine", "?")
    integrator = meta.get("integrator", "")
    if engine != "reference" and integrator.startswith(engine):
        integrator = integrator[len(engine):].strip()
    if engine == "pybullet":
        integrator = (meta.get("engine_settings") or {}).get("bodies", integrator) or integrator
    dt = meta.get("dt")
    return " ".join(p for p in (engine, integrator) if p) + (f", dt = {dt:g} s" if dt else "")


def plot_trajectories(runs, show, body=None, title=None):
    """A figure with one panel per quantity in ``show``, one line (or group of lines) per run."""
    unknown = [q for q in show if q not in QUANTITIES and q != "events"]
    if unknown:
        raise PlotError(f"unknown quantity {', '.join(unknown)}; known: {', '.join(QUANTITIES)}, events")
    panels = [QUANTITIES[q] for q in show if q != "events"] or [QUANTITIES["height"]]
    marks = "events" in show or any(traj.events for traj, _ in runs)
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.6 * len(panels) + 0.6), sharex=True, squeeze=False,
                             constrained_layout=True)
    axes = axes[:, 0]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    labels = []
    for k, (traj, gravity) in enumerate(runs):
        name = body or _first_moving(traj)
        if name not in traj.names:
            raise PlotError(f"no body {name!r} in the trajectory of {traj.meta.get('scene', '?')}; "
                            f"bodies: {', '.join(traj.names)}")
        i = traj.names.index(name)
        label = legend_label(traj)
        for ax, q in zip(axes, panels):
            if q.needs == "inertia" and (traj.m is None or traj.J0 is None):
                raise PlotError(f"{q.name} needs the masses and inertias, which this trajectory file does not hold")
            y = np.asarray(q.values(traj, i, gravity), dtype=float)
            columns = y.reshape(len(traj.t), -1)
            for j in range(columns.shape[1]):
                ax.plot(traj.t, columns[:, j], STYLES[j % len(STYLES)], color=colours[k % len(colours)], lw=1.2)
        labels.append((label, colours[k % len(colours)]))
        if marks and traj.events:
            times = sorted({e.time for e in traj.events})
            for ax in axes:
                ax.plot(times, np.zeros(len(times)), "|", color=colours[k % len(colours)], ms=8,
                        transform=ax.get_xaxis_transform(), clip_on=False)
    from matplotlib.lines import Line2D

    for ax, q in zip(axes, panels):
        if q.log:
            ax.set_yscale("log")
        ax.set_ylabel(f"{q.label} [{q.unit}]" if q.unit else q.label)
        ax.grid(True, alpha=0.3)
        if len(q.parts) > 1:  # the components by line style, in black; the runs by colour, in the first panel
            ax.legend([Line2D([], [], color="k", ls=STYLES[j % len(STYLES)]) for j in range(len(q.parts))], q.parts,
                      fontsize=8, loc="upper right", ncol=len(q.parts), handlelength=2.5)
    runs_legend = fig.legend([Line2D([], [], color=c, lw=2) for _, c in labels], [l for l, _ in labels],
                             loc="outside lower center", ncol=min(len(labels), 3), fontsize=9)
    runs_legend.set_title(None)
    axes[-1].set_xlabel("t [s]")
    scene = title or runs[0][0].meta.get("scene", "")
    fig.suptitle(f"{scene}: {body or _first_moving(runs[0][0])}" + (" (| contact events)" if marks else ""))
    return fig


def gravity_of(scene):
    """The scene's gravity (3,) m/s² when it has the effect, else None: what a run needs for the potential energy."""
    return np.asarray(scene.gravity, dtype=float) if "gravity" in scene.effects else None


def plot(*trajectories, show=("energy-error",), scene=None, body=None, title=None):
    """A figure of ``show`` for one or several trajectories of the same scene, overlaid.

    ``scene``: the Scene they were made from (for gravity, hence the potential energy); by default the scene
    each trajectory's meta names (a built-in name or a file that is still there).

        traj = rb.simulate(builtin.load("tennis-racket"))
        fig = pictures.plot(traj, show=["omega", "L"])
    """
    from .builtin import scene_of

    if not trajectories:
        raise PlotError("no trajectory to plot")
    runs = [(traj, gravity_of(scene if scene is not None else scene_of(traj))) for traj in trajectories]
    return plot_trajectories(runs, list(show), body=body, title=title)


def _first_moving(traj):
    if traj.m is None:
        return traj.names[0]
    moving = [n for n, m in zip(traj.names, traj.m) if np.isfinite(m)]
    return moving[0] if moving else traj.names[0]
