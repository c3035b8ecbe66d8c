"""Figures shared by the command line and the report (matplotlib, one style for the project)."""

from __future__ import annotations

import sys

import matplotlib

# Files only (the command line, the report, the tests): no window, no display needed. Inside IPython or Jupyter
# the session's own backend stays, so that a figure from validation.pictures shows inline in a notebook.
if "IPython" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reference.algebra import rotation_angle_between  # noqa: E402

__all__ = ["comparison_figure"]

PLOT_FLOOR = 1e-17  # below round-off: where a log axis shows an exact zero


def _quantity(result, scene):
    """What matters for the scene: (label, function traj -> values over time, log scale?)."""
    from .compare import CLOSED_FORMS, _incline, _moving

    kind = CLOSED_FORMS.get(scene.name)
    i = _moving(scene)[0]
    if kind == "incline":
        _, downhill, _ = _incline(scene)
        return "distance downhill [m]", lambda tr: (tr.x[:, i] - tr.x[0, i]) @ downhill, False
    if kind == "rest":
        ids = _moving(scene)
        return "drift from the start [m]", lambda tr: np.maximum(np.max(np.linalg.norm(
            tr.x[:, ids] - tr.x[:1, ids], axis=-1), axis=1), PLOT_FLOOR), True
    if kind in ("slide-stop", "roll", "cradle", "rebound"):
        return f"speed of {scene.bodies[i].name} [m/s]", lambda tr: np.linalg.norm(tr.p[:, i] / tr.m[i], axis=-1), False
    if "contact" in scene.effects:
        return f"height of {scene.bodies[i].name} [m]", lambda tr: tr.x[:, i, 2], False
    best = result["rows"][0]["traj"]
    return "orientation vs the reference's best [rad]", lambda tr: np.maximum(
        rotation_angle_between(tr.R[:, i], best.R[:, i]), PLOT_FLOOR), True


def comparison_figure(result, scene):
    """Three panels over time, one line per configuration: the scene's own quantity (with the reference's
    contact events as grey ticks), E(t) − E(0), and for the first moving body the first body-frame component
    of ω (free flight: Rᵀ J⁻¹ L, where a first-order engine's tumbling drifts first) or |ω| (with contact:
    where a landing spins a body up)."""
    from .compare import _moving, mechanical_energy

    label, f, log = _quantity(result, scene)
    i = _moving(scene)[0]
    contact = "contact" in scene.effects
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 3.8))
    best = result["rows"][0]["traj"]
    for row in result["rows"]:
        tr = row["traj"]
        name = row["label"] + (" ≈" if row["approximate"] else "")
        ref = row["engine"] == "reference"
        style = ("k--" if row is result["rows"][0] else "k:") if ref else "-"
        (a.semilogy if log else a.plot)(tr.t, f(tr), style, label=name, lw=1.2 if ref else 1.0)
        E = mechanical_energy(scene, tr)
        b.plot(tr.t, E - E[0], style, lw=1.0)
        if contact:
            c.plot(tr.t, np.linalg.norm(tr.omega()[:, i], axis=-1), style, lw=0.9)
        else:
            c.plot(tr.t, tr.body_omega()[:, i, 0], style, lw=0.9)  # Rᵀ ω, first component
    for e in getattr(best, "events", None) or []:  # the reference's impacts, as ticks on the time axis
        a.axvline(e.time, color="0.85", lw=0.6, zorder=0)
    a.set_xlabel("t [s]")
    a.set_ylabel(label)
    b.set_xlabel("t [s]")
    b.set_ylabel("E(t) − E(0) [J]  (T + V)")
    c.set_xlabel("t [s]")
    c.set_ylabel(f"|ω| of {scene.bodies[i].name} [rad/s]" if contact else
                 f"body-frame ω₁ of {scene.bodies[i].name} [rad/s]")
    a.set_title(f"{scene.name}: {label.split(' [')[0]}" + (" (grey: reference events)" if best.events else ""),
                fontsize=9)
    b.set_title("energy", fontsize=9)
    c.set_title("angular speed" if contact else "angular velocity in the body frame, first component", fontsize=9)
    a.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
