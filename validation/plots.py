"""Figures shared by the command line and the report (matplotlib, one style for the project).

The rules every figure here keeps (tests/test_figure_hygiene.py checks them on the figures' data): one colour
per method in every figure (``METHOD_COLORS``), every line in the legend and the legend beside the data, never
on it (``outside_legend``), an impact drawn as the instant it is (``break_at``, ``impulse_breaks``), no empty
panel, and the whole run on the time axis.
"""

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

__all__ = ["comparison_figure", "METHOD_COLORS", "method_color", "method_style", "outside_legend", "break_at",
           "isolated", "impulse_breaks", "window", "lone_samples"]

PLOT_FLOOR = 1e-17  # below round-off: where a log axis shows an exact zero

# One colour per method, the same in every figure: the reference's integrators (as report.common.COLORS has them)
# and each engine configuration of ``compare.COMPARED`` (plus the engines section's labels, written the same way).
# A label is looked up lower-case, without a leading "reference " and a trailing " ≈" (``method_color``).
METHOD_COLORS = {
    # the reference's integrators
    "euler": "tab:red", "symplectic_euler": "tab:orange", "rk4": "tab:blue", "rk4_body": "tab:cyan",
    "rkmk4": "tab:green", "splitting": "tab:purple", "adaptive": "tab:brown", "exact": "black",
    # MuJoCo's configurations
    "mujoco defaults": "slategray", "mujoco rk4": "deeppink", "mujoco euler": "navy",
    "mujoco implicitfast": "teal", "mujoco rk4 pyramidal": "orchid",
    # pybullet's configurations
    # (defaults, pybullet, exact-eps at least ΔE 38 apart in CIELAB from each other and every other colour here)
    "pybullet defaults": "darkkhaki", "pybullet": "darkviolet", "pybullet maximal": "maroon",
    "pybullet exact-eps": "lightsalmon",
}
SPARE_COLORS = ("tab:gray", "tab:olive", "tab:pink", "darkcyan", "indigo")  # for a label not in the table
REFERENCE_EVENTS_COLOR = "0.8"  # the reference's impacts, drawn as ticks behind the data


def _key(label):
    key = label.lower().removesuffix(" ≈").strip()
    return key.removeprefix("reference ").strip()


def method_color(label):
    """The colour of a method or engine configuration in every figure (``METHOD_COLORS``); a label not in the
    table gets a spare colour, the same one every time."""
    key = _key(label)
    if key in METHOD_COLORS:
        return METHOD_COLORS[key]
    return SPARE_COLORS[sum(map(ord, key)) % len(SPARE_COLORS)]


def method_style(label, engine=None):
    """Line style: solid for the reference, dashed for an engine configuration."""
    key = _key(label)
    engine = engine or ("mujoco" if key.startswith("mujoco") else "pybullet" if key.startswith("pybullet")
                        else "reference")
    return "-" if engine == "reference" else "--"


def outside_legend(fig, axes, **kwargs):
    """One legend for the figure, right of the panels (never on the data): an entry per distinct label of the
    lines and collections in ``axes``, in the order drawn."""
    handles = {}
    for ax in np.atleast_1d(axes):
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    # "outside": the figure's constrained layout makes room for it beside the panels (the figure must be made
    # with layout="constrained")
    return fig.legend(list(handles.values()), list(handles), loc="outside right center",
                      fontsize=kwargs.pop("fontsize", 7), frameon=False, **kwargs)


def break_at(t, y, cuts):
    """(t, y) with a NaN inserted after each sample index in ``cuts``: matplotlib does not draw across a NaN, so
    a jump at an impact is drawn as an instant, not as a ramp between the two samples around it."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    cuts = np.unique(np.asarray(cuts, dtype=int))
    cuts = cuts[(cuts >= 0) & (cuts < len(t) - 1)]
    if not len(cuts):
        return t, y
    return np.insert(t, cuts + 1, np.nan), np.insert(y, cuts + 1, np.nan)


def isolated(y):
    """Indices of the samples of ``y`` with a NaN (or the end) on both sides: a break leaves them as single points,
    which a line alone does not draw, so they get a marker (``markevery``)."""
    ok = np.isfinite(np.asarray(y, dtype=float))
    before = np.concatenate([[False], ok[:-1]])
    after = np.concatenate([ok[1:], [False]])
    return np.flatnonzero(ok & ~before & ~after).tolist()


IMPULSE_FACTOR = 10.0  # a momentum change above this many times m g Δt in one sample interval is an impulse


def impulse_breaks(traj, scene, events=None):
    """Sample intervals [i, i+1] with an impact in them: those holding one of ``events``' times (the reference's
    exact impacts), and those over which some body's momentum changes by more than IMPULSE_FACTOR × m g Δt
    (+ 1e-9 kg m/s: more than gravity or a resting or sliding contact gives it in that interval) and by more than
    IMPULSE_FACTOR × the smaller change of the intervals either side (a jump, not a steady force such as a
    damping: an engine's impact, found from its own samples)."""
    t = np.asarray(traj.t)
    cuts = [int(np.searchsorted(t, e.time) - 1) for e in (events or [])]
    if len(t) > 2:
        dt = np.diff(t)
        g = float(np.linalg.norm(scene.gravity)) if "gravity" in scene.effects else 0.0
        ids = np.flatnonzero(np.isfinite(traj.m))
        dp = np.linalg.norm(np.diff(traj.p[:, ids], axis=0), axis=-1)  # (T-1, n)
        allowed = IMPULSE_FACTOR * traj.m[ids][None] * max(g, 1.0) * dt[:, None] + 1e-9
        end = np.full_like(dp[:1], np.inf)
        pad = np.vstack([end, dp, end])
        around = np.minimum(pad[:-2], pad[2:])  # the smaller change either side (∞ beyond the ends)
        jump = (dp > allowed) & (dp > IMPULSE_FACTOR * around)
        cuts += np.flatnonzero(np.any(jump, axis=1)).tolist()
    return sorted(set(cuts))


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
    if kind in ("slide-stop", "roll", "cradle", "rebound", "incline-to-flat"):
        return f"speed of {scene.bodies[i].name} [m/s]", lambda tr: np.linalg.norm(tr.p[:, i] / tr.m[i], axis=-1), False
    if "contact" in scene.effects:
        return f"height of {scene.bodies[i].name}'s centre [m]", lambda tr: tr.x[:, i, 2], False
    best = result["rows"][0]["traj"]
    return "orientation vs the reference's best [rad]", lambda tr: np.maximum(
        rotation_angle_between(tr.R[:, i], best.R[:, i]), PLOT_FLOOR), True


EMPTY_PANEL = 1e-12  # rad/s: a panel of |ω| whose every line stays below this shows nothing (dropped)


LONE_DOT = 3  # points: the marker of a sample alone between two breaks (the reference's)
LONE_DOT_ENGINE = 1.5  # points, and light (ENGINE_DOT_ALPHA): an engine's lone samples are every sample inside its
ENGINE_DOT_ALPHA = 0.35  # soft contact (hundreds on elastic-ball), which at full size would hide the lines


def _dots(kw, y):
    """``kw`` with a marker on each sample a break leaves alone (an impact within the first output interval): the
    reference's at LONE_DOT, an engine's (dashed) small and light."""
    alone = isolated(y)
    if not alone:
        return kw
    if kw.get("ls") == "--":
        from matplotlib.colors import to_rgba

        return {**kw, "marker": "o", "ms": LONE_DOT_ENGINE, "markevery": alone, "mec": "none",
                "mfc": to_rgba(kw["color"], ENGINE_DOT_ALPHA)}
    return {**kw, "marker": "o", "ms": LONE_DOT, "markevery": alone}


# More flights than this between the reference's impacts, each wider than VISIBLE_FLIGHT of the run, fill a
# whole-run panel solid (the elastic ball's 200 bounces): the first panel then shows a window. Impacts that
# accumulate (a drop coming to rest, four corners at once) make no visible flights and do not count.
DENSE_FLIGHTS = 60
VISIBLE_FLIGHT = 1.0 / 500.0  # of the run's duration: about two pixels of a panel
WINDOW_IMPACTS = 6  # the window: the last this many of the reference's impacts, to the end of the run


def _events(result):
    return getattr(result["rows"][0]["traj"], "events", None) or []


def _cuts(result, scene, row):
    """The sample intervals at which ``row``'s lines break (``impulse_breaks``; the reference with its events)."""
    if "contact" not in scene.effects:
        return []
    return impulse_breaks(row["traj"], scene, _events(result) if row is result["rows"][0] else None)


def window(result, scene):
    """(t0, t1, shown, impacts): the span the first panel of ``comparison_figure`` shows when the reference's
    colliding impacts leave more than DENSE_FLIGHTS visible flights (its last WINDOW_IMPACTS impacts, to the end:
    where drift has built up most), else None (the whole run)."""
    times = sorted(e.time for e in _events(result) if getattr(e, "classification", "colliding") == "colliding")
    t_end = max(float(r["traj"].t[-1]) for r in result["rows"])
    if len(times) <= WINDOW_IMPACTS or np.sum(np.diff(times) > VISIBLE_FLIGHT * t_end) <= DENSE_FLIGHTS:
        return None
    start = times[-WINDOW_IMPACTS]
    t0 = max(0.0, start - 0.5 * (start - times[-WINDOW_IMPACTS - 1]))  # from mid-flight before the first shown
    return t0, t_end, WINDOW_IMPACTS, len(times)


def lone_samples(result, scene):
    """{label: samples of E(t) − E(0) that ``comparison_figure`` draws as lone dots}: a sample with a break on both
    sides (``isolated``), only for the configurations that have any."""
    from .compare import mechanical_energy

    out = {}
    for row in result["rows"]:
        E = mechanical_energy(scene, row["traj"])
        _, y = break_at(row["traj"].t, E - E[0], _cuts(result, scene, row))
        if isolated(y):
            out[row["label"]] = len(isolated(y))
    return out


def comparison_figure(result, scene):
    """Up to three panels over the whole run, one line per configuration: the scene's own quantity (with the
    reference's contact events as grey ticks), E(t) − E(0), and for the first moving body the first body-frame
    component of ω (free flight: Rᵀ J⁻¹ L, where a first-order engine's tumbling drifts first) or |ω| (with
    contact: where a landing spins a body up; dropped when no configuration spins it, below EMPTY_PANEL).

    Colours are ``method_color``'s (the same method, the same colour in every figure), the reference solid,
    engines dashed; one legend right of the panels, an entry per line. A velocity, the energy and |ω| are broken
    at every impact (``impulse_breaks``), so an impact is drawn as the instant it is, not as a ramp; a sample
    with a break on both sides is a dot (``lone_samples`` lists them, for the caption). With more than
    DENSE_FLIGHTS visible flights the first panel shows only ``window``'s span (the others the whole run)."""
    from .compare import _moving, mechanical_energy

    label, f, log = _quantity(result, scene)
    jumps = label.startswith("speed")  # a speed jumps at an impact; a height, a distance or a drift does not
    i = _moving(scene)[0]
    contact = "contact" in scene.effects
    events = _events(result)
    span = window(result, scene)
    spin = {}
    for row in result["rows"]:
        tr = row["traj"]
        spin[row["label"]] = (np.linalg.norm(tr.omega()[:, i], axis=-1) if contact else tr.body_omega()[:, i, 0])
    show_spin = not contact or max(float(np.nanmax(np.abs(w))) for w in spin.values()) > EMPTY_PANEL
    fig, axes = plt.subplots(1, 3 if show_spin else 2, figsize=(16 if show_spin else 11.5, 3.8),
                             layout="constrained")
    a, b = axes[0], axes[1]
    c = axes[2] if show_spin else None
    for row in result["rows"]:
        tr = row["traj"]
        name = row["label"] + (" ≈" if row["approximate"] else "")
        ref = row["engine"] == "reference"
        kw = {"color": method_color(row["label"]), "ls": method_style(row["label"], row["engine"]),
              "lw": 1.3 if ref else 1.0, "label": name}
        cuts = _cuts(result, scene, row)
        ta, ya = break_at(tr.t, f(tr), cuts) if jumps else (tr.t, f(tr))
        (a.semilogy if log else a.plot)(ta, ya, **_dots(kw, ya))
        E = mechanical_energy(scene, tr)
        tb, yb = break_at(tr.t, E - E[0], cuts)
        b.plot(tb, yb, **_dots(kw, yb))
        if c is not None:
            tc, yc = break_at(tr.t, spin[row["label"]], cuts)
            c.plot(tc, yc, **_dots(kw, yc))
    t_end = max(float(r["traj"].t[-1]) for r in result["rows"])
    # the reference's impacts inside the first panel's window: a tick at its left edge (t = 0) is the axis itself
    ticks = [e.time for e in events if (span[0] if span is not None else 0.0) < e.time <= t_end]
    if ticks:  # the reference's impacts, as ticks on the time axis: one artist, one legend entry
        a.vlines(ticks, 0, 1, transform=a.get_xaxis_transform(), color=REFERENCE_EVENTS_COLOR,
                 lw=0.6, zorder=0, label="reference's contact events")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.set_xlim(0.0, t_end)
    if span is not None:  # the first panel: a window at the end; the others keep the whole run
        a.set_xlim(span[0], span[1])
    a.set_ylabel(label)
    b.set_ylabel("E(t) − E(0) [J]  (T + V)")
    a.set_title(f"{scene.name}: {label.split(' [')[0]}" + (" (grey: the reference's contact events)" if ticks else "")
                + (f"\nt = {span[0]:.4g} … {span[1]:.4g} s only: the last {span[2]} of {span[3]} impacts"
                   if span is not None else ""), fontsize=9)
    b.set_title("energy", fontsize=9)
    if c is not None:
        c.set_ylabel(f"|ω| of {scene.bodies[i].name} [rad/s]" if contact else
                     f"body-frame ω₁ of {scene.bodies[i].name} [rad/s]")
        c.set_title("angular speed" if contact else "angular velocity in the body frame, first component",
                    fontsize=9)
    outside_legend(fig, axes)
    return fig
