"""Figures shared by the command line and the report (matplotlib, one style for the project)."""

from __future__ import annotations

import matplotlib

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
    """Two panels over time, one line per configuration: the scene's own quantity, and E(t) − E(0)."""
    from .compare import mechanical_energy

    label, f, log = _quantity(result, scene)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8))
    for row in result["rows"]:
        tr = row["traj"]
        name = row["label"] + (" ≈" if row["approximate"] else "")
        style = "-" if row["engine"] != "reference" else "k--" if row is not result["rows"][0] else ":"
        (a.semilogy if log else a.plot)(tr.t, f(tr), style if row["engine"] == "reference" else "-", label=name,
                                        lw=1.2 if row["engine"] == "reference" else 1.0)
        E = mechanical_energy(scene, tr)
        b.plot(tr.t, E - E[0], style if row["engine"] == "reference" else "-", lw=1.0)
    a.set_xlabel("t [s]")
    a.set_ylabel(label)
    b.set_xlabel("t [s]")
    b.set_ylabel("E(t) − E(0) [J]  (T + V)")
    a.set_title(f"{scene.name}: {label.split(' [')[0]}")
    b.set_title("energy")
    a.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
