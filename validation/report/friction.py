"""Report section "friction": Coulomb friction against closed forms.

Every expected value here is a closed form computed from the scene's own parameters (tilt, μ, ε, sizes,
masses, g); the measured value comes from the trajectory and its events. ``section`` is the column of the
subsections, each a function of that name that runs its measurement (``_incline`` …) and returns its text,
figures and checks as a ``Section``, then ``join``; how friction is simulated is explained once, in
docs/friction.md, which the text links to. Subsections:

    incline          a(θ) over the tilt θ against g(sin θ − μ cos θ) above tan θ = μ and 0 below
    isotropy         the 30° incline turned about the vertical: the same a to round-off (and what a pyramid gives),
                     with the cone against MuJoCo's pyramid drawn from their formulas
    rolling          the sphere's slip-to-roll transition: v(t), ω r(t), the stick time, 5v₀/7, m v₀²/7
    stop             the box sliding to a stop: v₀²/(2μg), v₀/(μg), and no motion after it
    backspin         the bounce with gross slip: v⁺, ω⁺, the impulse and the energy lost
    at_rest          the stack of three boxes for 10 s, the box held on the 30° incline for 2 s
    tipping          θ̇(θ) of the box pivoting over the table's edge against its energy curve, and the order in dt;
                     the whole fall with its geometry, and where the edge lets go (``pivot_forces``)
    every_check      every check with its closed form, measured value, tolerance and verdict
    method           after the results: how friction is simulated (linked) and the largest residual

Remake: ``rigid report --only friction`` (about 20 s on two cores; ``WORKLOAD`` sets what runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

import reference as rb
from reference.algebra import matrix_to_quat_wxyz
from reference.collision.contact_space import tangent_basis
from reference.collision.world import hold_band
from reference.scene import scene_from_dict

from .. import builtin
from ..closed_forms import (backspin_closed, incline_acceleration, incline_frame, pivot_closed,  # noqa: F401
                            sphere_roll_closed)
from ..compare import mechanical_energy
from ..plots import METHOD_COLORS
from .collisions import timed_wall, wall_cell, wall_fields, wall_header, wall_note, wall_text, wall_timing
from .common import COLORS, PLOT_FLOOR, Figure, Section, docs_link, join, md_table, remake, sci, timed, verdict

KEY = "friction"


@dataclass(frozen=True)
class Workload:
    """What the section runs. The default is the report's; tests pass a smaller one.

    Durations of None are the scene's own.
    """

    tilts_deg: tuple = tuple(float(v) for v in np.linspace(2.0, 60.0, 21))  # the incline sweep, degrees
    incline_mu: float = 0.3
    incline_duration: float = 0.3  # s: constant forces are integrated exactly, a few steps show a
    incline_dt: float = 1e-2
    yaws_deg: tuple = tuple(float(v) for v in np.arange(0.0, 360.0, 15.0))  # the isotropy sweep, degrees
    isotropy_tilt_deg: float = 30.0
    roll_dts: tuple = (1e-3, 1e-2)  # sphere-roll with rk4 (exact refuses it: friction exerts a torque)
    stop_integrators: tuple = ("rk4", "exact")
    bounce_integrators: tuple = ("rk4", "exact")
    bounce_duration: float = 0.65  # s: past the second landing at t₁ + 2εV/g = 0.6116 s
    stack_integrators: tuple = ("rk4", "exact")
    stack_duration: float | None = None  # the scene's 10 s
    stick_integrators: tuple = ("rk4", "exact")
    stick_duration: float | None = None  # the scene's 2 s
    tipping_dts: tuple = (2e-3, 1e-3, 5e-4)
    tipping_duration: float = 0.16  # s: the pivot (friction holds the edge up to θ ≈ 0.54 rad)
    tipping_output_dt: float = 2e-3


WORKLOAD = Workload()

# --- tolerances -----------------------------------------------------------------------------------
# Acceptance targets (the same as tests/test_friction.py): what a course or an engine check must tell apart —
# far above what the method reaches (round-off, ~1e-14), so that a miss means a wrong law, not a small error.
TOL_ACCELERATION = 1e-4  # relative: the sliding acceleration against g (sin θ − μ cos θ)
TOL_ON_PLANE = 1e-6  # m: the sliding box stays on the plane (and goes straight down the slope)
TOL_STICK = 1e-6  # m: a box held by friction moves less than this in 2 s
TOL_STOP_DISTANCE = 1e-4  # relative: the box sliding to a stop, against v₀²/(2μg)
TOL_AFTER_STOP = 1e-9  # m: and then stays
TOL_ROLL_TIME = 1e-4  # relative: the sphere starts rolling at 2 v₀/(7 μ g)
TOL_ROLL_SPEED = 1e-6  # relative: at 5 v₀/7
TOL_STACK = 1e-6  # m: every box of the stack in 10 s
TOL_ISOTROPY = 1e-9  # relative: the same acceleration on the incline turned by any yaw
# Round-off tolerances, where the closed form is met exactly (a few hundred operations of ~1e-16 each, with
# room), and the pivot's first-order error (the tolerances tests/test_friction.py holds these to).
TOL_STOP_TIME = 1e-9  # relative: the stop is found inside its step, at v₀/(μg)
TOL_ROLL_ENERGY = 1e-9  # relative: the slip work m v₀²/7
TOL_BOUNCE = 1e-12  # relative: the impulse, v⁺ and ω⁺ of the backspin bounce
TOL_PIVOT_RATE = 2e-3  # relative: θ̇ against the energy curve after 0.05 s, at dt = 1e-3 (first order)
TOL_PIVOT_CIRCLE = 2e-5  # m: the centre on its circle about the edge, at dt = 1e-3
TOL_RESIDUAL = 1e-12  # m/s: the De Saxcé residual of every solve
TOL_ENERGY_ROUNDOFF = 1e-12  # relative: energy rise of the resting scenes (round-off of ~10³ steps)

PIVOT_SETTLE = 0.05  # s: the rate is compared after this (near θ = 0 the relative error of a small rate is large)


# --- closed forms ---------------------------------------------------------------------------------


def pyramid_support(phi, kind):
    """h(φ)/(μ f_n): the friction a pyramid opposes a slip with, for a slip at angle φ to its facet tangent t1.

    The tangential forces a pyramid admits at normal force f_n, and their support function h(φ) = max f·(−ŝ)
    over the set (maximal dissipation: the force that opposes the slip ŝ = −(cos φ, sin φ) most):

        "inscribed"      f = Σ a_i (n + μ d_i), d_i ∈ {±t1, ±t2}, a_i ≥ 0 (edges on the cone):
                         |f_1| + |f_2| ≤ μ f_n, h = μ f_n max(|cos φ|, |sin φ|)  (1/√2 on the diagonal)
        "circumscribed"  |f_1| ≤ μ f_n and |f_2| ≤ μ f_n (each tangent clamped alone):
                         h = μ f_n (|cos φ| + |sin φ|)                            (√2 on the diagonal)

    Both are 1 along a facet tangent (φ = 0 mod 90°). Several contacts with the same normal and frame add
    up to the same set scaled by the total f_n (homothetic sets), so a translating box feels h of the total.
    """
    c, s = np.abs(np.cos(phi)), np.abs(np.sin(phi))
    if kind == "inscribed":
        return np.maximum(c, s)
    if kind == "circumscribed":
        return c + s
    raise ValueError(kind)


def pyramid_ratio(theta, mu, phi, kind):
    """a_pyramid / a_cone of the box sliding straight down at angle φ to the facets: (sin θ − μ h cos θ) /
    (sin θ − μ cos θ) — the downhill acceleration at an instant the slip points straight down (except on a
    facet or a diagonal the maximally dissipating force has a part across the slip, and the path veers)."""
    return (np.sin(theta) - mu * pyramid_support(phi, kind) * np.cos(theta)) / (np.sin(theta) - mu * np.cos(theta))


CONE_SLIP_DEG = 45.0  # the slip direction drawn in the cone figure: the diagonal, where the pyramids differ most


# The friction models drawn in the cone and isotropy figures, in colours no integrator uses (one colour per method
# across the figures): our circular cone black, as the reference is; MuJoCo's inscribed pyramid in the colour of
# its pyramidal configuration; the circumscribed pyramid, which no configuration here uses, grey.
CONE_COLOR = "black"
INSCRIBED_COLOR = METHOD_COLORS["mujoco rk4 pyramidal"]
CIRCUMSCRIBED_COLOR = "tab:gray"


def _cone_figure(mu):
    """The circular friction cone |f_t| ≤ μ f_n against MuJoCo's pyramid (edges n ± μ dᵢ), drawn from the
    formulas (``pyramid_support``): in 3D, and cut at f_n = 1 with the friction each opposes a diagonal slip with."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(10, 5.2))  # one legend below both panels, never cut off (the 3D panel defeats
    # constrained layout: the margins are set by hand)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    a, r = np.meshgrid(np.linspace(0.0, 2.0 * math.pi, 61), np.linspace(0.0, 1.0, 2))
    ax.plot_surface(mu * r * np.cos(a), mu * r * np.sin(a), r, color=CONE_COLOR, alpha=0.25, lw=0)
    ax.plot(mu * np.cos(a[0]), mu * np.sin(a[0]), np.ones_like(a[0]), color=CONE_COLOR, lw=1.2)
    tips = np.array([[mu, 0, 1], [0, mu, 1], [-mu, 0, 1], [0, -mu, 1]], dtype=float)  # n + μ dᵢ
    ax.add_collection3d(Poly3DCollection([[np.zeros(3), tips[k], tips[(k + 1) % 4]] for k in range(4)],
                                         facecolor=INSCRIBED_COLOR, alpha=0.18, edgecolor=INSCRIBED_COLOR))
    for tip in tips:
        ax.plot(*np.stack([np.zeros(3), tip]).T, color=INSCRIBED_COLOR, lw=1.5)
    ax.quiver(0, 0, 0, 0, 0, 1.25, color="k", lw=1, arrow_length_ratio=0.08)
    ax.text(0, 0, 1.3, "n (f_n)", fontsize=8)
    ax.set_xlabel("f_t1 / f_n", fontsize=7)
    ax.set_ylabel("f_t2 / f_n", fontsize=7)
    ax.set_zlabel("f_n", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.view_init(elev=22, azim=-55)
    ax.set_title(f"the contact forces admitted, μ = {mu:g}", fontsize=9)

    ax2 = fig.add_subplot(1, 2, 2)
    t = np.linspace(0.0, 2.0 * math.pi, 361)
    ax2.plot(mu * np.cos(t), mu * np.sin(t), color=CONE_COLOR, lw=1.5, label="circular cone |f_t| ≤ μ f_n (ours)")
    ax2.fill(tips[:, 0], tips[:, 1], facecolor=INSCRIBED_COLOR, alpha=0.12, lw=0)
    ax2.plot(*np.vstack([tips, tips[:1]])[:, :2].T, color=INSCRIBED_COLOR, lw=1.5,
             label="MuJoCo's pyramid, edges n ± μ dᵢ on the cone: |f₁| + |f₂| ≤ μ f_n")
    square = mu * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]])
    ax2.plot(square[:, 0], square[:, 1], color=CIRCUMSCRIBED_COLOR, ls="--", lw=1.2,
             label="pyramid clamping each tangent: |fᵢ| ≤ μ f_n")
    phi = math.radians(CONE_SLIP_DEG)
    u = np.array([math.cos(phi), math.sin(phi)])  # the direction the friction opposes the slip in (−ŝ)
    ax2.plot([-1.4 * mu * u[0], 1.4 * mu * u[0]], [-1.4 * mu * u[1], 1.4 * mu * u[1]], color="0.6", lw=0.6, ls=":")
    for kind, color, lw in (("circumscribed", CIRCUMSCRIBED_COLOR, 4.0), ("cone", CONE_COLOR, 2.5),
                            ("inscribed", INSCRIBED_COLOR, 1.5)):
        h = 1.0 if kind == "cone" else float(pyramid_support(phi, kind))  # the friction along −ŝ, in μ f_n
        ax2.annotate("", mu * h * u, (0.0, 0.0), arrowprops=dict(arrowstyle="-|>", color=color, lw=lw))
        ax2.annotate(f"{h:.3f} μ f_n", mu * h * u, xytext=(6, -10), textcoords="offset points", fontsize=7,
                     color=color)
    ax2.text(-1.5 * mu, 1.45 * mu, f"slip at {CONE_SLIP_DEG:g}° to t1: the friction opposing it (arrows)",
             fontsize=7, color="0.3", va="top")
    ax2.set_aspect("equal")
    ax2.set_xlim(-1.6 * mu, 1.9 * mu)
    ax2.set_ylim(-1.6 * mu, 1.6 * mu)
    ax2.set_xlabel("f_t1 / f_n (along the contact frame's t1)")
    ax2.set_ylabel("f_t2 / f_n")
    ax2.set_title("cut at f_n = 1: the tangential forces each admits", fontsize=9)
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.2, top=0.93, wspace=0.3)
    # one legend for both panels, below them in the figure's margin (kept on ax2, whose lines it lists)
    ax2.legend(loc="lower center", bbox_to_anchor=(0.5, 0.0), bbox_transform=fig.transFigure, ncol=2,
               fontsize=7.5, frameon=False)
    return fig


BOX = (0.4, 0.3, 0.2)  # m, the incline box of incline-slide
BOX_MASS = 2.0  # kg


def incline_scene(tilt, yaw, mu, g, duration, dt, eps=0.5):
    """The box of incline-slide at rest, bottom face down, on a plane tilted by ``tilt`` towards ``yaw``, the
    box turned with the plane. -> (scene, n, downhill). (As tests/test_friction.py's incline_scene, spin 0.)"""
    q = matrix_to_quat_wxyz(Rotation.from_euler("ZYZ", [yaw, tilt, 0.0]).as_matrix())  # z → the plane's normal
    n, downhill = incline_frame(tilt, yaw)
    scene = scene_from_dict({
        "name": "incline", "duration": duration, "dt": dt, "output_dt": dt,
        "effects": ["gravity", "contact", "friction"], "gravity": [0, 0, -g],
        "contact": {"restitution": eps, "friction": mu}, "bodies": [
            {"name": "box", "shape": "box", "size": list(BOX), "mass": BOX_MASS,
             "position": list(0.5 * BOX[2] * n), "orientation": list(q)},
            {"name": "incline", "shape": "plane", "position": [0, 0, 0], "normal": list(n)}]})
    return scene, n, downhill


# --- the checks -----------------------------------------------------------------------------------


class Checks:
    """Every check of the section: (name, closed form, expected, measured, error, tolerance, verdict, the
    duration of the runs it is measured on), and the largest complementarity residual of all runs.

    ``duration``: s simulated by the runs the checks added next are measured on, set by the measurement before
    it adds them (None: runs of several durations)."""

    def __init__(self):
        self.rows = []
        self.residuals = {}
        self.duration = None

    def add(self, group, name, closed, expected, measured, error, tol, unit=""):
        """A check that holds when error ≤ tol (tol None: shown, held to nothing)."""
        ok = None if tol is None else bool(np.isfinite(error) and error <= tol)
        row = {"group": group, "check": name, "closed_form": closed, "expected": _num(expected),
               "measured": _num(measured), "error": _num(error), "tolerance": tol, "unit": unit, "meets_bound": ok,
               "duration": _num(self.duration)}
        self.rows.append(row)
        return ok

    def residual(self, label, traj):
        self.residuals[label] = float(traj.meta["contact"]["max_residual"])


def _num(v):
    return None if v is None else float(v)


# --- formatting -----------------------------------------------------------------------------------


def _g(value, digits=9):
    return "—" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


_e, _verdict, _table = sci, verdict, md_table  # common formatting


def _dts(runs):
    """The steps of ``runs`` (rows with "dt") as the text says them: "0.001 and 0.01", "0.002, 0.001 and 0.0005"."""
    dts = [f"{r['dt']:g}" for r in runs]
    return dts[0] if len(dts) == 1 else ", ".join(dts[:-1]) + " and " + dts[-1]


def _g_of(scene):
    return float(np.linalg.norm(scene.gravity))


# --- subsections ----------------------------------------------------------------------------------


def _downhill_acceleration(traj, downhill, m):
    """The box's acceleration along the slope from its velocities (exact under constant forces), m/s²."""
    v = traj.p[:, 0] / m @ downhill
    return float(np.polyfit(traj.t, v, 1)[0])


def _incline(progress, w, checks, g):
    """a(θ) over the tilt, against g (sin θ − μ cos θ) above tan θ = μ and 0 below."""
    mu = w.incline_mu
    rows = []
    for deg in w.tilts_deg:
        tilt = math.radians(deg)
        progress(f"friction: incline θ = {deg:.1f}°")
        scene, n, down = incline_scene(tilt, 0.0, mu, g, w.incline_duration, w.incline_dt)
        traj, seconds = timed(rb.simulate, scene, integrator="rk4")
        checks.residual(f"incline {deg:.1f}°", traj)
        x = traj.x[:, 0]
        a = _downhill_acceleration(traj, down, BOX_MASS)
        a_closed = float(incline_acceleration(tilt, mu, g))
        slides = math.tan(tilt) > mu
        across = x - x[0] - np.outer((x - x[0]) @ down, down)
        rows.append({"tilt_deg": deg, "slides": slides, "a": a, "a_closed": a_closed,
                     "relative_error": abs(a / a_closed - 1.0) if slides else None,
                     "absolute_error": abs(a - a_closed),
                     "displacement": float(np.max(np.linalg.norm(x - x[0], axis=1))),
                     "height_change": float(np.ptp(x @ n)), "across_slope": float(np.max(np.linalg.norm(across, axis=1))),
                     "omega_max": float(np.max(np.linalg.norm(traj.omega()[:, 0], axis=1))),
                     "colliding_events": sum(1 for e in traj.events if e.classification == "colliding"),
                     "events": len(traj.events), "seconds": seconds})
    slide = [r for r in rows if r["slides"]]
    stick = [r for r in rows if not r["slides"]]
    boundary = math.degrees(math.atan(mu))
    res = {"mu": mu, "g": g, "duration": w.incline_duration, "dt": w.incline_dt, "boundary_deg": boundary,
           "runs": rows,
           "max_relative_error_slide": max((r["relative_error"] for r in slide), default=float("nan")),
           "max_acceleration_stick": max((abs(r["a"]) for r in stick), default=float("nan")),
           "max_displacement_stick": max((r["displacement"] for r in stick), default=float("nan")),
           "max_height_change": max(r["height_change"] for r in rows),
           "max_across_slope": max((r["across_slope"] for r in slide), default=float("nan")),
           "max_omega": max(r["omega_max"] for r in rows),
           "colliding_events": sum(r["colliding_events"] for r in rows)}
    checks.duration = w.incline_duration
    checks.add("incline", f"a(θ), {len(slide)} tilts with tan θ > μ", "g (sin θ − μ cos θ)", None, None,
               res["max_relative_error_slide"], TOL_ACCELERATION, "relative")
    if stick:
        checks.add("incline", f"held, {len(stick)} tilts with tan θ < μ ({w.incline_duration:g} s)", "0 m",
                   0.0, res["max_displacement_stick"], res["max_displacement_stick"], TOL_STICK, "m")
    checks.add("incline", "on the plane (every tilt)", "n·x constant", None, None, res["max_height_change"],
               TOL_ON_PLANE, "m")
    checks.add("incline", "straight down the slope (sliding tilts)", "0 m across", 0.0, res["max_across_slope"],
               res["max_across_slope"], TOL_ON_PLANE, "m")

    fig, (ax, axe) = plt.subplots(1, 2, figsize=(10, 3.6))
    th = np.radians(np.linspace(0.0, max(w.tilts_deg) + 2.0, 600))
    ax.plot(np.degrees(th), incline_acceleration(th, mu, g), color="k", lw=1, label="g (sin θ − μ cos θ), 0 if tan θ ≤ μ")
    ax.plot([r["tilt_deg"] for r in rows], [r["a"] for r in rows], "o", ms=4, color=COLORS["rk4"],
            label=f"rk4, dt = {w.incline_dt:g} s")
    ax.axvline(boundary, color="grey", ls=":", lw=1)
    ax.text(boundary, ax.get_ylim()[1] * 0.45, f" tan θ = μ ({boundary:.2f}°)", fontsize=8)
    ax.set_xlabel("tilt θ [°]")
    ax.set_ylabel("acceleration down the slope [m/s²]")
    ax.set_title(f"box on an incline, μ = {mu:g}", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    err = [abs(r["a"] - r["a_closed"]) / (r["a_closed"] if r["slides"] else 1.0) for r in rows]
    axe.semilogy([r["tilt_deg"] for r in rows], np.maximum(err, PLOT_FLOOR), "o", ms=4, color=COLORS["rk4"])
    axe.axhline(TOL_ACCELERATION, color="grey", ls="--", lw=0.8)
    axe.axvline(boundary, color="grey", ls=":", lw=1)
    axe.set_xlabel("tilt θ [°]")
    axe.set_ylabel("|a / a_closed − 1| (sliding), |a| [m/s²] (held)")
    axe.set_title(f"error; dashed: the tolerance {TOL_ACCELERATION:g}; floor {PLOT_FLOOR:g}", fontsize=9)
    fig.tight_layout()
    return res, fig


def _isotropy(progress, w, checks, g):
    """The same incline turned about the vertical (the box with it): a(ψ)/a(0) − 1, and a pyramid's ratio."""
    mu = w.incline_mu
    tilt = math.radians(w.isotropy_tilt_deg)
    rows = []
    a0 = None
    for deg in (0.0,) + tuple(y for y in w.yaws_deg if y != 0.0):
        yaw = math.radians(deg)
        progress(f"friction: incline yawed ψ = {deg:.0f}°")
        scene, n, down = incline_scene(tilt, yaw, mu, g, w.incline_duration, w.incline_dt)
        traj, seconds = timed(rb.simulate, scene, integrator="rk4")
        checks.residual(f"isotropy {deg:.0f}°", traj)
        x = traj.x[:, 0]
        a = _downhill_acceleration(traj, down, BOX_MASS)
        if a0 is None:
            a0 = a
        across = x - x[0] - np.outer((x - x[0]) @ down, down)
        t1, t2 = tangent_basis(n)
        phi = math.atan2(float(down @ t2[0]), float(down @ t1[0]))  # the slip's angle in the solver's contact frame
        rows.append({"yaw_deg": deg, "a": a, "deviation": a / a0 - 1.0,
                     "across_slope": float(np.max(np.linalg.norm(across, axis=1))), "frame_angle_deg": math.degrees(phi),
                     "seconds": seconds})
    rows.sort(key=lambda r: r["yaw_deg"])
    a_closed = float(incline_acceleration(tilt, mu, g))
    res = {"tilt_deg": w.isotropy_tilt_deg, "mu": mu, "a0": a0, "a_closed": a_closed,
           "a0_relative_error": abs(a0 / a_closed - 1.0), "runs": rows,
           "max_deviation": max(abs(r["deviation"]) for r in rows),
           "max_across_slope": max(r["across_slope"] for r in rows),
           "pyramid_inscribed_max": float(pyramid_ratio(tilt, mu, math.pi / 4, "inscribed") - 1.0),
           "pyramid_circumscribed_min": float(pyramid_ratio(tilt, mu, math.pi / 4, "circumscribed") - 1.0)}
    checks.duration = w.incline_duration
    checks.add("isotropy", f"a(ψ) / a(0) − 1 over {len(rows)} yaws", "0", 0.0, None, res["max_deviation"],
               TOL_ISOTROPY, "relative")
    checks.add("isotropy", "a(0), θ = 30°", "g (sin θ − μ cos θ)", a_closed, a0, res["a0_relative_error"],
               TOL_ISOTROPY, "relative")
    checks.add("isotropy", "straight down the slope (every yaw)", "0 m across", 0.0, res["max_across_slope"],
               res["max_across_slope"], TOL_ON_PLANE, "m")

    fig, (ax, axr) = plt.subplots(1, 2, figsize=(10, 3.6))
    yaws = [r["yaw_deg"] for r in rows]
    ax.semilogy(yaws, np.maximum([abs(r["deviation"]) for r in rows], PLOT_FLOOR), "o", ms=4, color=COLORS["rk4"])
    ax.axhline(TOL_ISOTROPY, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("yaw ψ [°]")
    ax.set_ylabel("|a(ψ) / a(0) − 1|")
    ax.set_xticks(np.arange(0, 361, 45))
    ax.set_title(f"circular cone: dashed the tolerance {TOL_ISOTROPY:g}, floor {PLOT_FLOOR:g}", fontsize=9)
    dense = np.radians(np.linspace(0.0, 360.0, 1441))
    phis = []
    for yaw in dense:
        n, down = incline_frame(tilt, yaw)
        t1, t2 = tangent_basis(n)
        phis.append(math.atan2(float(down @ t2[0]), float(down @ t1[0])))
    phis = np.array(phis)
    res["pyramid_inscribed_max_this_frame"] = float(np.max(pyramid_ratio(tilt, mu, phis, "inscribed")) - 1.0)
    res["pyramid_circumscribed_min_this_frame"] = float(np.min(pyramid_ratio(tilt, mu, phis, "circumscribed")) - 1.0)
    folded = math.degrees(phis[np.argmin(np.abs(np.degrees(dense) - 45.0))]) % 90.0
    res["frame_angle_at_45_deg"] = float(min(folded, 90.0 - folded))  # from the nearest facet tangent
    axr.plot(np.degrees(dense), pyramid_ratio(tilt, mu, phis, "inscribed"), color=INSCRIBED_COLOR, lw=1,
             label="inscribed pyramid (edges n ± μ tᵢ)")
    axr.plot(np.degrees(dense), pyramid_ratio(tilt, mu, phis, "circumscribed"), color=CIRCUMSCRIBED_COLOR, lw=1,
             label="circumscribed pyramid (|f_tᵢ| ≤ μ f_n)")
    axr.plot(yaws, [r["a"] / a0 for r in rows], "o", ms=4, color=COLORS["rk4"], label="measured (circular cone)")
    axr.set_xlabel("yaw ψ [°]")
    axr.set_ylabel("a(ψ) / a(0)")
    axr.set_xticks(np.arange(0, 361, 45))
    axr.set_title("pyramids on this solver's contact frame (closed form)", fontsize=9)
    # the legend below the panel, off the curves (inside, it would hide the circumscribed pyramid's dips)
    axr.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)
    fig.tight_layout()
    return res, fig


def _rolling(progress, w, checks):
    """sphere-roll: slip, spin-up and rolling against v₀ − μgt, (5/2)μgt, 5v₀/7 after t* = 2v₀/(7μg)."""
    scene = builtin.resolve("sphere-roll")
    ball = scene.bodies[0]
    g, mu = _g_of(scene), float(scene.contact.friction)
    v0, r, m = float(ball.velocity[0]), float(ball.radius), float(ball.mass)
    closed = sphere_roll_closed(v0, mu, g, r, m)
    rows, curves = [], {}
    checks.duration = float(scene.duration)
    for dt in w.roll_dts:
        progress(f"friction: sphere-roll rk4 dt={dt:g}")
        traj, timing = timed_wall(rb.simulate, scene, integrator="rk4", dt=dt)
        checks.residual(f"sphere-roll dt={dt:g}", traj)
        sticks = [e.time for e in traj.events if e.classification == "stick"]
        t_stick = sticks[0] if sticks else float("nan")
        v = traj.p[:, 0, 0] / m
        wr = traj.omega()[:, 0, 1] * r
        rolling = traj.t > t_stick
        sliding = (traj.t > 0.0) & (traj.t < t_stick)
        E = traj.kinetic_energy()[:, 0]
        row = {"dt": dt, "t_stick": t_stick, "stick_events": len(sticks), "events": len(traj.events),
               "time_relative_error": abs(t_stick / closed["t_star"] - 1.0),
               "roll_speed_error": float(np.max(np.abs(v[rolling] / closed["v_roll"] - 1.0))) if np.any(rolling) else float("nan"),
               "roll_spin_error": float(np.max(np.abs(wr[rolling] / closed["v_roll"] - 1.0))) if np.any(rolling) else float("nan"),
               "slide_speed_error": float(np.max(np.abs(v[sliding] - (v0 - mu * g * traj.t[sliding])))),
               "slide_spin_error": float(np.max(np.abs(wr[sliding] - 2.5 * mu * g * traj.t[sliding]))),
               "energy_lost": float(E[0] - E[-1]),
               "x_at_stick": float(np.interp(t_stick, traj.t, traj.x[:, 0, 0])) if np.isfinite(t_stick) else None,
               **wall_fields(timing)}
        row["energy_relative_error"] = abs(row["energy_lost"] / closed["energy_lost"] - 1.0)
        rows.append(row)
        curves[dt] = (traj.t, v, wr)
        checks.add("rolling", f"stick event, dt = {dt:g} s", "t* = 2v₀/(7μg)", closed["t_star"], t_stick,
                   row["time_relative_error"], TOL_ROLL_TIME, "relative")
        checks.add("rolling", f"v and ω r after t*, dt = {dt:g} s", "5v₀/7", closed["v_roll"], None,
                   max(row["roll_speed_error"], row["roll_spin_error"]), TOL_ROLL_SPEED, "relative")
        checks.add("rolling", f"energy lost, dt = {dt:g} s", "m v₀²/7", closed["energy_lost"], row["energy_lost"],
                   row["energy_relative_error"], TOL_ROLL_ENERGY, "relative")
    res = {"v0": v0, "mu": mu, "g": g, "radius": r, "mass": m, **closed, "duration": float(scene.duration),
           "runs": rows}

    fig, (ax, axe) = plt.subplots(1, 2, figsize=(10, 3.6))
    t = np.linspace(0.0, float(scene.duration), 500)
    ax.plot(t, np.where(t < closed["t_star"], v0 - mu * g * t, closed["v_roll"]), color="k", lw=1,
            label="v: v₀ − μgt, then 5v₀/7")
    ax.plot(t, np.where(t < closed["t_star"], 2.5 * mu * g * t, closed["v_roll"]), color="grey", lw=1,
            label="ω r: (5/2)μgt, then 5v₀/7")
    dt0 = w.roll_dts[0]
    tt, v, wr = curves[dt0]
    ax.plot(tt, v, "o", ms=3, color=COLORS["rk4"], label=f"v, rk4 dt = {dt0:g} s")
    # ω r with open squares while it slides; from t* on it equals v (rolling), so there it is a dashed line over
    # v's dots, which stay visible
    slide = tt <= closed["t_star"]
    ax.plot(tt[slide], wr[slide], "s", ms=3, mfc="none", color=COLORS["rk4"], label=f"ω r, rk4 dt = {dt0:g} s")
    ax.plot(tt[~slide], wr[~slide], "--", lw=1.3, color="0.2", zorder=3,
            label="ω r after t*, dashed: = v (they coincide)")
    ax.axvline(closed["t_star"], color="grey", ls=":", lw=1)
    ax.text(closed["t_star"], 0.2, " t*", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[m/s]")
    ax.set_title(f"sphere-roll: v₀ = {v0:g} m/s, μ = {mu:g}", fontsize=9)
    ax.legend(fontsize=7, loc="center right")
    for (dt, (tt, v, wr)), marker in zip(curves.items(), ".x+1"):  # every run rk4's: in its colour, a marker per dt
        vc = np.where(tt < closed["t_star"], v0 - mu * g * tt, closed["v_roll"])
        wc = np.where(tt < closed["t_star"], 2.5 * mu * g * tt, closed["v_roll"])
        axe.semilogy(tt, np.maximum(np.abs(v - vc), PLOT_FLOOR), "-", marker=marker, ms=3, lw=0.6,
                     color=COLORS["rk4"], label=f"|v − closed|, dt = {dt:g} s")
        slide = tt <= closed["t_star"]  # after t*, ω r = v: its error a dashed line without markers over v's
        axe.semilogy(tt[slide], np.maximum(np.abs(wr - wc), PLOT_FLOOR)[slide], "--", marker=marker, ms=3, lw=0.6,
                     color="0.45", label=f"|ω r − closed|, dt = {dt:g} s (after t*: dashed, = |v − closed|)")
        axe.semilogy(tt[~slide], np.maximum(np.abs(wr - wc), PLOT_FLOOR)[~slide], "--", lw=1.3, color="0.2",
                     zorder=3)
    axe.axvline(closed["t_star"], color="grey", ls=":", lw=1)
    axe.set_xlabel("t [s]")
    axe.set_ylabel("error [m/s]")
    axe.set_title(f"error against the closed form (floor {PLOT_FLOOR:g})", fontsize=9)
    axe.legend(fontsize=6)
    fig.tight_layout()
    return res, fig


def _stop(progress, w, checks):
    """box-slide-stop: distance v₀²/(2μg), stop time v₀/(μg), no motion after the stop."""
    scene = builtin.resolve("box-slide-stop")
    box = scene.bodies[0]
    g, mu, m = _g_of(scene), float(scene.contact.friction), float(box.mass)
    u0 = np.asarray(box.velocity, dtype=float)
    v0 = float(np.linalg.norm(u0))
    t_stop, d_stop = v0 / (mu * g), v0**2 / (2.0 * mu * g)
    rows, curves = [], {}
    checks.duration = float(scene.duration)
    for name in w.stop_integrators:
        progress(f"friction: box-slide-stop {name}")
        traj, timing = timed_wall(rb.simulate, scene, integrator=name)
        checks.residual(f"box-slide-stop {name}", traj)
        x = traj.x[:, 0]
        stops = [e.time for e in traj.events if e.classification == "stick"]
        t_s = stops[0] if stops else float("nan")
        distance = float(np.linalg.norm(x[-1] - x[0]))
        after = traj.t > t_s + 1e-9
        drift = float(np.max(np.linalg.norm(x[after] - x[-1], axis=1))) if np.any(after) else float("nan")
        speed_after = float(np.max(np.linalg.norm(traj.p[after, 0], axis=1) / m)) if np.any(after) else float("nan")
        direction = (x[-1] - x[0]) / distance
        row = {"integrator": name, "t_stop": t_s, "stick_events": len(stops), "events": len(traj.events),
               "distance": distance, "distance_relative_error": abs(distance / d_stop - 1.0),
               "time_relative_error": abs(t_s / t_stop - 1.0), "drift_after_stop": drift,
               "speed_after_stop": speed_after,
               "off_course": float(np.linalg.norm(direction - u0 / v0)),
               "omega_max": float(np.max(np.linalg.norm(traj.omega()[:, 0], axis=1))), **wall_fields(timing)}
        rows.append(row)
        curves[name] = (traj.t, np.linalg.norm(traj.p[:, 0], axis=1) / m)
        checks.add("stop", f"distance, {name}", "v₀²/(2μg)", d_stop, distance, row["distance_relative_error"],
                   TOL_STOP_DISTANCE, "relative")
        checks.add("stop", f"stop time (stick event), {name}", "v₀/(μg)", t_stop, t_s, row["time_relative_error"],
                   TOL_STOP_TIME, "relative")
        checks.add("stop", f"motion after the stop, {name}", "0 m", 0.0, drift, drift, TOL_AFTER_STOP, "m")
    res = {"v0": v0, "mu": mu, "g": g, "t_stop": t_stop, "distance": d_stop, "duration": float(scene.duration),
           "dt": float(scene.dt), "runs": rows}

    fig, ax = plt.subplots(figsize=(8, 3.2))
    t = np.linspace(0.0, float(scene.duration), 500)
    ax.plot(t, np.maximum(v0 - mu * g * t, 0.0), color="grey", lw=3, alpha=0.5, label="max(v₀ − μgt, 0)")
    for name, (tt, s) in curves.items():
        ax.plot(tt, s, "o" if name == "rk4" else "x", ms=3, color=COLORS[name], label=name)
    ax.axvline(t_stop, color="grey", ls=":", lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|v| [m/s]")
    ax.set_title(f"box-slide-stop: v₀ = {v0:g} m/s, μ = {mu:g}; dotted: v₀/(μg) = {t_stop:.6f} s", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return res, fig


def _backspin(progress, w, checks):
    """backspin-bounce: v⁺, ω⁺, the impulse and ΔE of the bounce with gross slip, and the next landing."""
    scene = builtin.resolve("backspin-bounce")
    ball, ground = scene.bodies
    g, mu, eps = _g_of(scene), float(scene.contact.friction), float(scene.contact.restitution)
    m, r = float(ball.mass), float(ball.radius)
    h = float(ball.position[2] - r - ground.position[2])
    closed = backspin_closed(m, r, float(ball.velocity[0]), float(ball.angular_velocity[1]), h, mu, eps, g)
    gvec = np.asarray(scene.gravity, dtype=float)
    rows = []
    checks.duration = float(scene.duration if w.bounce_duration is None else w.bounce_duration)
    for name in w.bounce_integrators:
        progress(f"friction: backspin-bounce {name}")
        traj, timing = timed_wall(rb.simulate, scene, integrator=name, duration=w.bounce_duration)
        checks.residual(f"backspin-bounce {name}", traj)
        hits = [e for e in traj.events if e.classification == "colliding"]
        first = hits[0]
        after = int(np.searchsorted(traj.t, first.time, side="right"))
        tau = traj.t[after] - first.time
        v_after = traj.p[after, 0] / m - gvec * tau  # back along the parabola to the impact
        w_after = traj.omega()[after, 0]
        E = mechanical_energy(scene, traj)
        dE = float(E[after] - E[after - 1])
        second = hits[1].time if len(hits) > 1 else float("nan")
        row = {"integrator": name, "t1": first.time, "impulse": first.impulse, "v_after": v_after.tolist(),
               "omega_after": w_after.tolist(), "energy_change": dE, "t2": second, "colliding_events": len(hits),
               **wall_fields(timing),
               "v_x_error": abs(v_after[0] / closed["v_x"] - 1.0), "v_z_error": abs(v_after[2] / closed["v_z"] - 1.0),
               "omega_error": abs(w_after[1] / closed["omega_y"] - 1.0),
               "impulse_error": abs(first.impulse / closed["impulse"] - 1.0),
               "energy_error": abs(dE / closed["energy_change"] - 1.0),
               "sideways": float(max(abs(v_after[1]), abs(w_after[0]), abs(w_after[2])))}
        rows.append(row)
        checks.add("backspin", f"normal impulse, {name}", "(1 + ε) m V", closed["impulse"], first.impulse,
                   row["impulse_error"], TOL_BOUNCE, "relative")
        checks.add("backspin", f"v_x⁺, {name}", "v_x − μ(1 + ε)V", closed["v_x"], v_after[0], row["v_x_error"],
                   TOL_BOUNCE, "relative")
        checks.add("backspin", f"v_z⁺, {name}", "εV", closed["v_z"], v_after[2], row["v_z_error"], TOL_BOUNCE,
                   "relative")
        checks.add("backspin", f"ω_y⁺, {name}", "ω_y + r μ(1 + ε) m V / J_e, J_e = ⅖ m r²", closed["omega_y"],
                   w_after[1],
                   row["omega_error"], TOL_BOUNCE, "relative")
        checks.add("backspin", f"ΔE of the bounce, {name}", "−(1 − ε²)mV²/2 − Δp_t(s⁻ + s⁺)/2",
                   closed["energy_change"], dE, row["energy_error"], TOL_BOUNCE, "relative")
        checks.add("backspin", f"second landing, {name}", "t₁ + 2εV/g", closed["t2"], second,
                   abs(second - closed["t2"]), None, "s")
    return {"mu": mu, "eps": eps, "g": g, "h": h, **closed, "duration": checks.duration, "dt": float(scene.dt),
            "runs": rows}


def _at_rest(progress, w, checks):
    """box-stack for 10 s and incline-stick for 2 s: displacement, energy change, residual, events."""
    out = {}
    for scene_name, integrators, duration, tol, label in (
            ("box-stack", w.stack_integrators, w.stack_duration, TOL_STACK, "stack"),
            ("incline-stick", w.stick_integrators, w.stick_duration, TOL_STICK, "stick")):
        scene = builtin.resolve(scene_name)
        dynamic = [i for i, b in enumerate(scene.bodies) if not (b.shape == "plane" or b.static)]
        rows, curves = [], {}
        for name in integrators:
            progress(f"friction: {scene_name} {name}")
            traj, timing = timed_wall(rb.simulate, scene, integrator=name, duration=duration)
            checks.residual(f"{scene_name} {name}", traj)
            disp = {traj.names[i]: float(np.max(np.linalg.norm(traj.x[:, i] - traj.x[0, i], axis=1))) for i in dynamic}
            E = mechanical_energy(scene, traj)
            rows.append({"integrator": name, "duration": float(traj.t[-1]), "dt": traj.meta["dt"],
                         "displacement": disp, "max_displacement": max(disp.values()),
                         "energy_rise": float(np.max(E - E[0])), "energy_drop": float(np.max(E[0] - E)),
                         "energy": float(E[0]), "events": len(traj.events),
                         "residual": float(traj.meta["contact"]["max_residual"]), **wall_fields(timing)})
            curves[name] = (traj.t, {traj.names[i]: np.linalg.norm(traj.x[:, i] - traj.x[0, i], axis=1) for i in dynamic})
            T = float(traj.t[-1])
            checks.duration = T
            checks.add(label, f"{scene_name}: largest displacement in {T:g} s, {name}", "0 m", 0.0,
                       rows[-1]["max_displacement"], rows[-1]["max_displacement"], tol, "m")
            checks.add(label, f"{scene_name}: energy rise, {name}", "0 J", 0.0, rows[-1]["energy_rise"],
                       rows[-1]["energy_rise"] / abs(rows[-1]["energy"]), TOL_ENERGY_ROUNDOFF, "relative")
            checks.add(label, f"{scene_name}: contact events, {name}", "none", 0, len(traj.events), len(traj.events),
                       0, "")
        out[scene_name] = {"runs": rows, "curves": curves}
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, (scene_name, res) in zip(axes, out.items()):
        for name, (t, disp) in res.pop("curves").items():
            for k, (body, d) in enumerate(disp.items()):
                ax.semilogy(t, np.maximum(d, PLOT_FLOOR), ["-", "--", ":"][k % 3], color=COLORS[name], lw=1,
                            label=f"{body}, {name}")
        ax.axhline(TOL_STACK if scene_name == "box-stack" else TOL_STICK, color="grey", ls="--", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|x(t) − x(0)| [m]")
        ax.set_title(f"{scene_name}: dashed the tolerance; floor {PLOT_FLOOR:g}", fontsize=9)
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return out, fig


def _tipping(progress, w, checks):
    """box-tipping: θ̇(θ) during the pivot against ½ J_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ)), at three dt
    (J_e: the moment of inertia about the edge, ``pivot_closed``'s I_e)."""
    scene = builtin.resolve("box-tipping")
    box, table = scene.bodies[0], scene.bodies[1]
    g, m = _g_of(scene), float(box.mass)
    edge_x = float(table.position[0] + 0.5 * table.size[0])
    top_z = float(table.position[2] + 0.5 * table.size[2])
    overhang = float(box.position[0] - edge_x)
    rho, phi0, I_e, rate = pivot_closed(box.size, m, overhang, g)
    mu = float(scene.contact.friction)
    size = 0.5 * (float(np.linalg.norm(box.size)) + float(np.linalg.norm(table.size)))  # ρa + ρb: half-diagonals
    rows, curves = [], {}
    for dt in w.tipping_dts:
        progress(f"friction: box-tipping rk4 dt={dt:g}")
        sc = scene.replace(output_dt=max(w.tipping_output_dt, dt))
        traj, timing = timed_wall(rb.simulate, sc, integrator="rk4", dt=dt, duration=w.tipping_duration)
        checks.residual(f"box-tipping dt={dt:g}", traj)
        R = traj.R[:, 0]
        theta = np.arctan2(R[:, 0, 2], R[:, 2, 2])
        thdot = traj.omega()[:, 0, 1]
        closed = rate(theta)
        late = traj.t > PIVOT_SETTLE
        x = traj.x[:, 0]
        circle = np.abs(np.hypot(x[:, 0] - edge_x, x[:, 2] - top_z) - rho)
        E = mechanical_energy(scene, traj)
        rows.append({"dt": dt, "theta_end": float(theta[-1]), "rate_end": float(thdot[-1]),
                     "rate_closed_end": float(closed[-1]),
                     "rate_error_end": float(abs(thdot[-1] / closed[-1] - 1.0)),
                     "rate_error_max": float(np.max(np.abs(thdot[late] / closed[late] - 1.0))) if np.any(late)
                     else float("nan"),
                     "circle_error_max": float(np.max(circle)),
                     "energy_rise_max": float(np.max(np.diff(E))), "energy_change": float(E[-1] - E[0]),
                     "sideways": float(np.max(np.abs(x[:, 1]))),
                     "colliding_events": sum(1 for e in traj.events if e.classification == "colliding"),
                     "events": len(traj.events), "steps": int(round(w.tipping_duration / dt)), **wall_fields(timing)})
        rows[-1]["first_event"] = traj.events[0].time if traj.events else None
        rows[-1]["hold_band"] = hold_band(size, rb.build_pipeline(sc, "rk4", dt=dt).contact, dt)
        rows[-1]["rate_at_first_event"] = (float(np.interp(traj.events[0].time, traj.t, thdot)) if traj.events
                                           else None)
        curves[dt] = (traj.t, theta, thdot, closed)
    # The rate error at the end, and at the last common sample before any run's first contact event (a run
    # whose pivot leaves the hold band and lands again is no longer the pure pivot the closed form describes).
    firsts = [r["first_event"] for r in rows if r["first_event"] is not None]
    t_clean = min(firsts) if firsts else w.tipping_duration
    for row, (t, theta, thdot, closed) in zip(rows, curves.values()):
        i = int(np.searchsorted(t, t_clean, side="left")) - 1 if firsts else len(t) - 1
        row["t_clean"] = float(t[i])
        row["rate_error_clean"] = float(abs(thdot[i] / closed[i] - 1.0))
    dts = np.array([r["dt"] for r in rows])

    def fitted_order(errs):
        errs = np.asarray(errs)
        return float(np.polyfit(np.log(dts), np.log(errs), 1)[0]) if len(errs) > 1 and np.all(errs > 0) else float("nan")

    errs = np.array([r["rate_error_end"] for r in rows])
    errs_clean = np.array([r["rate_error_clean"] for r in rows])
    order, order_clean = fitted_order(errs), fitted_order(errs_clean)
    res = {"rho": rho, "phi0": phi0, "I_e": I_e, "mu": mu, "edge_x": edge_x, "top_z": top_z,
           "duration": w.tipping_duration, "runs": rows, "order": order, "t_clean": min(r["t_clean"] for r in rows),
           "order_clean": order_clean,
           "clean_differs": bool(firsts)}  # a contact event before the end: the error before it is another fit
    checks.duration = w.tipping_duration
    for row in rows:
        at_1ms = abs(row["dt"] - 1e-3) < 1e-12
        checks.add("tipping", f"θ̇ at t = {w.tipping_duration:g} s, dt = {row['dt']:g} s", "energy curve θ̇(θ)",
                   row["rate_closed_end"], row["rate_end"], row["rate_error_end"],
                   TOL_PIVOT_RATE if at_1ms else None, "relative")
    for row in rows:
        if abs(row["dt"] - 1e-3) < 1e-12:
            checks.add("tipping", f"θ̇ after {PIVOT_SETTLE:g} s, dt = 1e-3 s", "energy curve θ̇(θ)", None, None,
                       row["rate_error_max"], TOL_PIVOT_RATE, "relative")
            checks.add("tipping", "centre on its circle about the edge, dt = 1e-3 s", "ρ", rho, None,
                       row["circle_error_max"], TOL_PIVOT_CIRCLE, "m")
    checks.add("tipping", f"order of the rate error at t = {w.tipping_duration:g} s ({len(rows)} step sizes)",
               "1 (velocity-level contact at a pivot)", 1.0, order, abs(order - 1.0), None, "")
    if res["clean_differs"]:
        checks.add("tipping", f"order of the rate error at t = {res['t_clean']:g} s, before any contact event",
                   "1 (velocity-level contact at a pivot)", 1.0, order_clean, abs(order_clean - 1.0), None, "")
    return res, _tipping_figure(curves, rate, dts, errs, errs_clean, res)


def _tipping_figure(curves, rate, dts, errs, errs_clean, res):
    """Left: θ̇(θ) of each step (rk4's colour, a marker per dt) against the energy curve. Right: the rate error at
    the end against dt with a slope-1 guide, and the error at ``res["t_clean"]``, the last sample before any
    run's first contact event, only where that is before the end (``res["clean_differs"]``: else it is the same
    line, and one label would be drawn twice)."""
    fig, (ax, axc) = plt.subplots(1, 2, figsize=(10, 3.6))
    th = np.linspace(0.0, max(float(np.max(c[1])) for c in curves.values()) * 1.05, 400)
    ax.plot(th, rate(th), color="k", lw=1, label="½ J_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ))")
    for (dt, (_, theta, thdot, _)), marker in zip(curves.items(), "osx^"):
        ax.plot(theta, thdot, marker, ms=3, mfc="none", color=COLORS["rk4"], label=f"rk4, dt = {dt:g} s")
    ax.set_xlabel("θ [rad]")
    ax.set_ylabel("θ̇ [rad/s]")
    ax.set_title(f"box-tipping: the pivot, first {res['duration']:g} s", fontsize=9)
    ax.legend(fontsize=7)
    axc.loglog(dts, errs, "o-", color=COLORS["rk4"], label=f"at the end, t = {res['duration']:g} s "
               f"(order {res['order']:.2f})")
    if res["clean_differs"]:
        axc.loglog(dts, errs_clean, "s--", mfc="none", color=COLORS["rk4"],
                   label=f"at t = {res['t_clean']:g} s, before any contact event (order {res['order_clean']:.2f})")
    axc.loglog(dts, errs[-1] * dts / dts[-1], ":", color="grey", label="slope 1 (first order)")
    axc.set_xlabel("dt [s]")
    axc.set_ylabel("|θ̇/θ̇_closed − 1|")
    axc.set_title("the rate error against dt", fontsize=9)
    axc.legend(fontsize=7)
    fig.tight_layout()
    return fig


FALL_DT = 2e-3  # s: the whole fall (0.8 s); at 1e-3 the slide off the edge costs ~10 s of wall time
FALL_SNAPSHOTS = 9  # outlines of the box drawn over the fall


def pivot_forces(size, mass, overhang, g, theta):
    """The edge's force on the box while it pivots, from the closed form θ̇(θ) of ``pivot_closed``: (f_n, f_t),
    N, along the box's bottom-face normal and along the face.

    The centre moves on the circle of radius ρ about the edge at the angle ψ = φ₀ + θ from the vertical, so
    its acceleration is a = −ρ θ̇² e_r + ρ θ̈ e_ψ (e_r = (sin ψ, cos ψ), e_ψ = (cos ψ, −sin ψ) in x–z), with
    θ̈ = m g ρ sin ψ / J_e (the torque of gravity about the edge; J_e the moment about the edge), and the edge supplies F = m a + m g ẑ.
    The face the edge touches turns with the box: its normal is (sin θ, cos θ), its tangent (cos θ, −sin θ).
    The edge holds while |f_t| ≤ μ f_n and f_n > 0.
    """
    rho, phi0, I_e, rate = pivot_closed(size, mass, overhang, g)
    theta = np.asarray(theta, dtype=float)
    psi = phi0 + theta
    w2, acc = rate(theta) ** 2, mass * g * rho * np.sin(psi) / I_e
    Fx = mass * rho * (-w2 * np.sin(psi) + acc * np.cos(psi))
    Fz = mass * g - mass * rho * (w2 * np.cos(psi) + acc * np.sin(psi))
    return Fx * np.sin(theta) + Fz * np.cos(theta), Fx * np.cos(theta) - Fz * np.sin(theta)


def let_go_angle(size, mass, overhang, g, mu):
    """The first θ at which the edge can no longer hold the pivoting box: |f_t| = μ f_n (it slides off) or
    f_n = 0 (it lifts off), by bisection on ``pivot_forces``; and which of the two."""
    def slack(theta):
        f_n, f_t = pivot_forces(size, mass, overhang, g, theta)
        return min(mu * f_n - abs(f_t), f_n)

    grid = np.linspace(0.0, math.pi / 2, 2001)
    k = next(i for i, th in enumerate(grid) if slack(th) <= 0.0)
    lo, hi = grid[k - 1], grid[k]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if slack(mid) > 0.0 else (lo, mid)
    f_n, f_t = pivot_forces(size, mass, overhang, g, hi)
    return float(hi), ("slides (|f_t| = μ f_n)" if f_n > 1e-9 else "lifts off (f_n = 0)")


def _fall(progress):
    """box-tipping over its whole run: the pivot, the slide off the edge, the fall, the landing on the floor."""
    from scipy.integrate import quad

    scene = builtin.resolve("box-tipping")
    box, table = scene.bodies[0], scene.bodies[1]
    g, m, mu = _g_of(scene), float(box.mass), float(scene.contact.friction)
    edge_x = float(table.position[0] + 0.5 * table.size[0])
    top_z = float(table.position[2] + 0.5 * table.size[2])
    overhang = float(box.position[0] - edge_x)
    rho, phi0, I_e, rate = pivot_closed(box.size, m, overhang, g)
    theta_go, how = let_go_angle(box.size, m, overhang, g, mu)
    t_go = quad(lambda th: 1.0 / rate(th), 0.0, theta_go)[0]  # t(θ) = ∫ dθ/θ̇ along the closed form
    progress(f"friction: box-tipping rk4 dt={FALL_DT:g}, the whole fall")
    sc = scene.replace(output_dt=FALL_DT)
    traj, timing = timed_wall(rb.simulate, sc, integrator="rk4", dt=FALL_DT)
    R = traj.R[:, 0]
    theta = np.unwrap(np.arctan2(R[:, 0, 2], R[:, 2, 2]))
    x = traj.x[:, 0]
    off = np.abs(np.hypot(x[:, 0] - edge_x, x[:, 2] - top_z) - rho)
    leaves = int(np.argmax(off > TOL_FALL_CIRCLE)) if np.any(off > TOL_FALL_CIRCLE) else None
    floor = [e.time for e in traj.events if "floor" in e.bodies]
    res = {"dt": FALL_DT, "duration": float(traj.t[-1]), **wall_fields(timing), "rho": rho, "phi0": phi0,
           "lever_arm_start": rho * math.sin(phi0), "theta_let_go": theta_go, "how": how, "t_let_go": t_go,
           "t_leaves_circle": None if leaves is None else float(traj.t[leaves]),
           "theta_leaves_circle": None if leaves is None else float(theta[leaves]),
           "t_floor": floor[0] if floor else None, "theta_end": float(theta[-1]),
           "events": len(traj.events)}
    return res, (traj, theta, x, edge_x, top_z, rate)


TOL_FALL_CIRCLE = 1e-4  # m: the centre counts as off its circle about the edge (the pivot is over) beyond this


def _fall_figure(res, run, scene_box, table_size):
    """Left: the geometry (pivot, ρ, lever arm, φ₀) and the box's outline over the fall. Right: θ(t) against
    the closed-form pivot, with the moment the edge lets go."""
    from scipy.integrate import quad

    traj, theta, x, edge_x, top_z, rate = run
    fig, (ax, axf, axt) = plt.subplots(1, 3, figsize=(16, 5.0), gridspec_kw={"width_ratios": [1.1, 1.1, 1.2]})
    hx, hz = 0.5 * scene_box.size[0], 0.5 * scene_box.size[2]
    corners = np.array([[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz], [-hx, -hz]])

    def outline(k):
        c, s = math.cos(theta[k]), math.sin(theta[k])  # R_y(θ) in the x–z plane: x' = c x + s z, z' = −s x + c z
        return np.column_stack([x[k, 0] + c * corners[:, 0] + s * corners[:, 1],
                                x[k, 2] - s * corners[:, 0] + c * corners[:, 1]])

    go = int(np.searchsorted(traj.t, res["t_let_go"]))
    for a in (ax, axf):
        a.fill([edge_x - table_size[0], edge_x, edge_x, edge_x - table_size[0]], [0.0, 0.0, top_z, top_z],
               color="0.85", lw=0)
        a.axhline(0.0, color="0.4", lw=1)
        a.set_aspect("equal")
        a.set_xlabel("x [m]")
    # left: the geometry at t = 0 — pivot, ρ, φ₀, gravity and its lever arm about the pivot
    ax.plot(*outline(0).T, color="k", lw=1.5, label="t = 0")
    ax.plot(*outline(go).T, color="tab:orange", lw=1.3, label=f"t = {traj.t[go]:.3f} s, the first sample after\nthe edge lets go (t = {res['t_let_go']:.4f} s)")
    ax.plot(edge_x, top_z, "o", color="tab:red", ms=6, zorder=5)
    ax.annotate("pivot: the table's edge", (edge_x, top_z), xytext=(-120, -22), textcoords="offset points",
                fontsize=7.5, color="tab:red", arrowprops=dict(arrowstyle="->", color="tab:red", lw=0.8))
    ax.plot([edge_x, x[0, 0]], [top_z, x[0, 2]], color="tab:red", lw=1.4)
    ax.plot(x[0, 0], x[0, 2], "k+", ms=8)
    ax.annotate(f"centre; ρ = {res['rho']:.4f} m from the pivot", (x[0, 0], x[0, 2]),
                xytext=(edge_x + 0.1, top_z + 0.33),
                fontsize=7, color="tab:red", va="top",
                arrowprops=dict(arrowstyle="->", color="tab:red", lw=0.6, shrinkA=1, shrinkB=3))
    ax.plot([edge_x, edge_x], [top_z, top_z + 0.26], color="tab:red", lw=0.6, ls="--")
    ax.text(edge_x + 0.005, top_z + 0.245, f"φ₀ = {res['phi0']:.3f} rad: ρ from the vertical", fontsize=7,
            color="tab:red")
    ax.annotate("", (x[0, 0], x[0, 2] - 0.15), (x[0, 0], x[0, 2]), arrowprops=dict(arrowstyle="-|>", color="k"))
    ax.text(x[0, 0] + 0.008, x[0, 2] - 0.07, "m g", fontsize=8)
    ax.annotate("", (edge_x, top_z - 0.035), (x[0, 0], top_z - 0.035),
                arrowprops=dict(arrowstyle="<->", color="tab:purple", lw=1, shrinkA=0, shrinkB=0))
    # the lever arm's label below the table top, under every outline (the lowest corner drawn is ~0.13 m down)
    ax.text(edge_x + 0.06, top_z - 0.16, f"lever arm of m g: ρ sin(φ₀ + θ)\n= {res['lever_arm_start']:.3f} m "
            "at θ = 0 (arrow above)", fontsize=7, color="tab:purple", va="top")
    ax.set_xlim(edge_x - 0.3, edge_x + 0.35)
    ax.set_ylim(top_z - 0.25, top_z + 0.35)
    ax.set_ylabel("z [m]")
    ax.set_title("the pivot: torque m g ρ sin(φ₀ + θ) about the edge", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    # middle: the whole fall; a few outlines labelled with their time, the labels in a column right of every
    # outline (each with an arrow to its outline's rightmost corner), the legend below the panel
    snapshots = np.unique(np.linspace(0, len(traj.t) - 1, FALL_SNAPSHOTS).astype(int))
    for k in snapshots:
        axf.plot(*outline(k).T, color="0.55", lw=0.7)
    axf.plot(*outline(go).T, color="tab:orange", lw=1.3)
    axf.plot(x[:, 0], x[:, 2], color=COLORS["rk4"], lw=0.9, ls=":", label="path of the centre")
    label_x = max(float(np.max(outline(k)[:, 0])) for k in list(snapshots) + [go]) + 0.05
    for ks in fall_labels(traj.t, x, theta, snapshots):
        corner = outline(ks[0])[np.argmax(outline(ks[0])[:, 0])]
        axf.annotate("t = " + ", ".join(f"{traj.t[k]:.1f}" for k in ks) + " s", corner,
                     xytext=(label_x, x[ks[0], 2]), fontsize=7, color="0.3", va="center",
                     arrowprops=dict(arrowstyle="-", color="0.6", lw=0.6, shrinkA=1, shrinkB=1))
    axf.text(edge_x - 0.02, 0.4 * top_z, "table", ha="right", fontsize=8, color="0.3")
    axf.text(label_x, 0.015, "floor", fontsize=8, color="0.3")
    axf.set_xlim(edge_x - 0.25, label_x + 0.3)
    axf.set_ylim(-0.05, x[0, 2] + 0.15)
    axf.set_title(f"the whole fall: the box every {traj.t[-1] / (FALL_SNAPSHOTS - 1):.2f} s (orange: it lets go)",
                  fontsize=9)
    axf.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)

    axt.plot(traj.t, theta, color=COLORS["rk4"], lw=1.2, label=f"θ(t), rk4, dt = {res['dt']:g} s")
    th = np.linspace(1e-6, res["theta_let_go"], 200)
    t_closed = np.array([quad(lambda s: 1.0 / rate(s), 0.0, v)[0] for v in th])
    axt.plot(t_closed, th, "k--", lw=1.2, label="closed form while the edge holds: t(θ) = ∫ dθ/θ̇")
    axt.axvline(res["t_let_go"], color="tab:orange", lw=1)
    axt.text(res["t_let_go"], 0.2, f" edge lets go: θ = {res['theta_let_go']:.3f} rad,\n {res['how']}",
             fontsize=7, color="tab:orange")
    if res["t_floor"] is not None:
        axt.axvline(res["t_floor"], color="0.5", lw=0.8, ls=":")
        axt.text(res["t_floor"], 0.5, " lands on\n the floor", fontsize=7, color="0.35")
    axt.set_xlabel("t [s]")
    axt.set_ylabel("θ: the box's turn about y [rad]")
    axt.set_title("the whole run: pivot, slide off the edge, fall, landing", fontsize=9)
    axt.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False, ncol=2)  # off the lines
    fig.tight_layout()
    return fig


FALL_LABEL_GAP = 0.1  # m: a labelled outline's centre at least this far (in height) from every other labelled one


def fall_labels(t, x, theta, snapshots):
    """Which outlines of the fall figure get a time label: [[snapshot indices]], each list one outline (the
    snapshots that coincide with it: the box at rest on the floor, drawn once per snapshot). The first and the
    last are labelled, then each other in time whose centre lies FALL_LABEL_GAP in height from every label."""
    groups = []
    for k in snapshots:
        same = groups and np.allclose([x[k, 0], x[k, 2], theta[k]], [x[groups[-1][0], 0], x[groups[-1][0], 2],
                                                                      theta[groups[-1][0]]], atol=1e-9)
        if same:
            groups[-1].append(int(k))
        else:
            groups.append([int(k)])
    chosen = [groups[0]] + ([groups[-1]] if len(groups) > 1 else [])
    for g in groups[1:-1]:
        if all(abs(x[g[0], 2] - x[c[0], 2]) >= FALL_LABEL_GAP for c in chosen):
            chosen.append(g)
    return sorted(chosen)


# --- the captions: what to look at in each figure, with the figure's own numbers (from its results) ----------


def incline_caption(inc):
    """friction-incline's caption, from ``_incline``'s results."""
    runs = inc["runs"]
    ok = sum(1 for r in runs if (r["relative_error"] if r["slides"] else r["absolute_error"]) <= TOL_ACCELERATION)
    held = [r for r in runs if not r["slides"]]
    return (f"Acceleration down the incline over the tilt θ (μ = {inc['mu']:g}): look at the points on the curve "
            f"g(sin θ − μ cos θ) above tan θ = μ (dotted, θ = {inc['boundary_deg']:.2f}°) and on 0 below it, where "
            f"friction holds the box. Right: their error, {ok} of the {len(runs)} tilts under the dashed tolerance "
            f"{TOL_ACCELERATION:g}: at most {_e(inc['max_relative_error_slide'])} relative where it slides"
            + (f", |a| ≤ {_e(inc['max_acceleration_stick'])} m/s² where it is held" if held else "")
            + f" (round-off; exact zeros drawn at {PLOT_FLOOR:g}). Remake: {remake(KEY)}.")


def isotropy_caption(iso):
    """friction-isotropy's caption, from ``_isotropy``'s results."""
    ok = sum(1 for r in iso["runs"] if abs(r["deviation"]) <= TOL_ISOTROPY)
    return (f"Left: look at |a(ψ)/a(0) − 1| of the {iso['tilt_deg']:g}° incline turned by ψ about the vertical against "
            f"the dashed tolerance {TOL_ISOTROPY:g}: {ok} of the {len(iso['runs'])} yaws under it, at most "
            f"{_e(iso['max_deviation'])} (exact zeros drawn at {PLOT_FLOOR:g}); the circular cone has no preferred "
            f"direction. Right: the measured a(ψ)/a(0), within {_e(iso['max_deviation'])} of 1, against a pyramid on "
            f"the solver's contact frame, which would slide up to {100 * iso['pyramid_inscribed_max_this_frame']:.1f} % "
            f"faster (inscribed) or {-100 * iso['pyramid_circumscribed_min_this_frame']:.1f} % slower (circumscribed), "
            f"with cusps where the frame switches its axis (ψ = 45° + k·90°). Remake: {remake(KEY)}.")


def rolling_caption(rol):
    """friction-rolling's caption, from ``_rolling``'s results."""
    worst = max(max(r["slide_speed_error"], r["slide_spin_error"],
                    rol["v_roll"] * max(r["roll_speed_error"], r["roll_spin_error"])) for r in rol["runs"])
    return (f"sphere-roll: look at v falling as v₀ − μgt from v₀ = {rol['v0']:g} m/s and ω r rising as (5/2)μgt "
            f"until they meet at t* = 2v₀/(7μg) = {rol['t_star']:.4f} s (dotted), at 5v₀/7 = {rol['v_roll']:.4f} m/s, "
            "then both constant: the sphere rolls, and ω r, dashed from t* on, lies on v (they coincide). Right: "
            "the errors against the closed form, at most "
            f"{_e(worst)} m/s at dt = " + " and ".join(f"{r['dt']:g}" for r in rol["runs"]) + " s"
            + f" (round-off; exact zeros drawn at {PLOT_FLOOR:g}). Remake: {remake(KEY)}.")


def stop_caption(st):
    """friction-stop's caption, from ``_stop``'s results."""
    return (f"box-slide-stop: look at |v| falling linearly from v₀ = {st['v0']:g} m/s to zero at v₀/(μg) = "
            f"{st['t_stop']:.4f} s (dotted) and staying 0: "
            + "; ".join(f"{r['integrator']} stops at {r['t_stop']:.6f} s ({_e(r['time_relative_error'])} relative off "
                        f"it) and moves {_e(r['drift_after_stop'])} m after" for r in st["runs"])
            + f". Remake: {remake(KEY)}.")


def rest_caption(rest):
    """friction-rest's caption, from ``_at_rest``'s results."""
    said = []
    for scene_name, res in rest.items():
        worst = max(res["runs"], key=lambda r: r["max_displacement"])
        said.append(f"{scene_name} at most {_e(worst['max_displacement'])} m in {worst['duration']:g} s "
                    f"({worst['integrator']}; tolerance {TOL_STACK if scene_name == 'box-stack' else TOL_STICK:g} m)")
    return ("Displacement of each box of box-stack and of the box held on the incline (incline-stick): look at the "
            "lines against their dashed tolerance: " + ", ".join(said) + f" (exact zeros drawn at {PLOT_FLOOR:g}). "
            f"Remake: {remake(KEY)}.")


def tipping_caption(tp):
    """friction-tipping's caption, from ``_tipping``'s results."""
    runs = sorted(tp["runs"], key=lambda r: r["dt"])
    theta = max(r["theta_end"] for r in runs)
    return (f"box-tipping: look at the points of each of the {len(runs)} step sizes lying on the energy curve θ̇(θ) "
            "over "
            f"the pivot's first {tp['duration']:g} s (θ = 0 … {theta:.3f} rad). Right: the rate error at the end "
            f"falling with dt at first order (fitted {tp['order']:.2f}, the dotted slope 1): "
            + ", ".join(f"{_e(r['rate_error_end'], 2)} at dt = {r['dt']:g} s" for r in reversed(runs))
            + (f"; dashed, at t = {tp['t_clean']:g} s, before the first contact event (order {tp['order_clean']:.2f})"
               if tp["clean_differs"] else "")
            + f". Remake: {remake(KEY)}.")


# --- the subsections: each runs its measurement, then writes its text -----------------------------


def _part(key, title, md, figures, res, checks):
    """One subsection: its text (lines), figures, numbers under ``key`` and its checks (with the residual of
    each run, merged over the subsections by ``join``)."""
    return Section(key, title, "\n".join(md), figures, {key: res, "residuals": checks.residuals}, checks=checks.rows)


def incline(progress, w, g):
    checks = Checks()
    inc, fig = _incline(progress, w, checks, g)
    md = [
        f"The box of `incline-slide` ({BOX[0]:g} × {BOX[1]:g} × {BOX[2]:g} m, {BOX_MASS:g} kg) at rest on a plane "
        f"tilted by θ, μ = {inc['mu']:g}, built with `scene_from_dict` as `tests/test_friction.py` does, "
        f"{len(inc['runs'])} tilts from {min(w.tilts_deg):g}° to {max(w.tilts_deg):g}°, rk4 at dt = "
        f"{inc['dt']:g} s for {inc['duration']:g} s (under constant forces the velocity-level step is exact for "
        "a translating box). Closed form: a = g(sin θ − μ cos θ) above the stick–slip boundary tan θ = μ "
        f"(θ = {inc['boundary_deg']:.4f}°), held (a = 0) below. The acceleration is the slope of a line fitted "
        "to the velocity along the slope.",
        "",
    ]
    md += _table(["quantity", "measured", "tolerance", "meets"], [
        [f"max \\|a/a_closed − 1\\| where tan θ > μ ({sum(r['slides'] for r in inc['runs'])} tilts)",
         _e(inc["max_relative_error_slide"]), f"{TOL_ACCELERATION:g}",
         _verdict(inc["max_relative_error_slide"] <= TOL_ACCELERATION)],
        [f"max \\|a\\| where tan θ < μ ({sum(not r['slides'] for r in inc['runs'])} tilts) [m/s²]",
         _e(inc["max_acceleration_stick"]), "—", "—"],
        [f"max displacement where tan θ < μ, {inc['duration']:g} s [m]", _e(inc["max_displacement_stick"]),
         f"{TOL_STICK:g}", _verdict(inc["max_displacement_stick"] <= TOL_STICK)
         if np.isfinite(inc["max_displacement_stick"]) else "—"],
        ["max change of n·x, every tilt [m]", _e(inc["max_height_change"]), f"{TOL_ON_PLANE:g}",
         _verdict(inc["max_height_change"] <= TOL_ON_PLANE)],
        ["max distance across the slope [m]", _e(inc["max_across_slope"]), f"{TOL_ON_PLANE:g}",
         _verdict(inc["max_across_slope"] <= TOL_ON_PLANE)],
        ["max \\|ω\\| [rad/s]", _e(inc["max_omega"]), "—", "—"],
        ["colliding events (restitution never acts)", inc["colliding_events"], "0", _verdict(inc["colliding_events"] == 0)],
    ]) + ["", "{figure:friction-incline}", ""]
    figure = Figure("friction-incline", fig, incline_caption(inc))
    return _part("incline", "The incline: acceleration over the tilt", md, [figure], inc, checks)


def isotropy(progress, w, g):
    checks = Checks()
    iso, fig = _isotropy(progress, w, checks, g)
    md = [
        f"The {iso['tilt_deg']:g}° incline (μ = {iso['mu']:g}) turned by the yaw ψ about the vertical, the box "
        f"turned with it, {len(iso['runs'])} yaws from 0° to {max(w.yaws_deg):g}°, as above. The circular cone "
        "has no preferred direction, so a(ψ) must equal a(0): the largest |a(ψ)/a(0) − 1| is "
        f"{_e(iso['max_deviation'])} (tolerance {TOL_ISOTROPY:g}: {_verdict(iso['max_deviation'] <= TOL_ISOTROPY)}), "
        f"a(0) = {iso['a0']:.12f} m/s² against g(sin θ − μ cos θ) = {iso['a_closed']:.12f} m/s², and the largest "
        f"distance across the slope is {_e(iso['max_across_slope'])} m. The solver's contact frame "
        "(`tangent_basis`: t1 = n × e, e the axis least aligned with n) is fixed in the world, so the slope "
        "direction moves through it as ψ turns, and a friction law tied to that frame would show it.",
        "",
        "A pyramid would. Derived here, not measured: under maximal dissipation the force opposing a slip at "
        "angle φ to the facet tangent t1 is the pyramid's support function h(φ). A pyramid with its edges on "
        "the cone (forces Σ aᵢ(n + μdᵢ), dᵢ = ±t1, ±t2 — the form of MuJoCo's pyramidal cone) admits "
        "|f_1| + |f_2| ≤ μ f_n, h = μ f_n max(|cos φ|, |sin φ|): 1/√2 of the cone's friction on the diagonal, "
        f"so the box slides faster, by up to {100 * iso['pyramid_inscribed_max']:+.1f} % on this incline "
        "((sin θ − μ cos θ/√2)/(sin θ − μ cos θ) − 1). A pyramid that clamps each tangent alone, |f_i| ≤ μ f_n, "
        "has h = μ f_n (|cos φ| + |sin φ|), √2 on the diagonal, and the box slides slower, by up to "
        f"{-100 * iso['pyramid_circumscribed_min']:.1f} %. The right panel draws both with φ(ψ) the slope's angle "
        "in this solver's own frame; that frame switches its reference axis at ψ = 45° + k·90° (hence the cusps), "
        f"where the slope lies {iso['frame_angle_at_45_deg']:.1f}° from the nearest facet tangent rather than on "
        "the diagonal (45°), so a "
        f"pyramid on it would give {100 * iso['pyramid_inscribed_max_this_frame']:+.1f} % and "
        f"{100 * iso['pyramid_circumscribed_min_this_frame']:+.1f} % at most. "
        "The ratio is the downhill acceleration at an instant the box slides straight down; off the facets and "
        "diagonals the maximally dissipating force also pushes across the slip and the path veers. The "
        "incline-yawed description quotes +31 % for MuJoCo's default pyramidal cone at ψ = 45°, in line with the "
        "inscribed pyramid's diagonal value.",
        "",
        "{figure:friction-cone}",
        "",
        "{figure:friction-isotropy}",
        "",
    ]
    cone, cone_seconds = timed(_cone_figure, iso["mu"])
    iso["cone_figure_seconds"] = cone_seconds
    figure = Figure("friction-isotropy", fig, isotropy_caption(iso))
    diagonal = math.radians(CONE_SLIP_DEG)
    cone_figure = Figure("friction-cone", cone, "The circular cone we solve with against MuJoCo's pyramid, drawn "
                         f"from their formulas (μ = {iso['mu']:g}, no engine run). Left: the forces each admits. "
                         f"Right: cut at f_n = 1, with the friction each opposes a slip at {CONE_SLIP_DEG:g}° with: "
                         "look for the red arrow stopping short of the circle "
                         f"({float(pyramid_support(diagonal, 'inscribed')):.3f} of the cone's friction: MuJoCo's "
                         "default slides faster there) and the dashed square's reaching past it "
                         f"({float(pyramid_support(diagonal, 'circumscribed')):.3f}). Remake: {remake(KEY)}.")
    return _part("isotropy", "Isotropy: the incline turned about the vertical", md, [cone_figure, figure], iso,
                 checks)


def rolling(progress, w):
    checks = Checks()
    rol, fig = _rolling(progress, w, checks)
    walls = [wall_timing(r) for r in rol["runs"]]
    md = [
        f"`sphere-roll`: a solid ball (r = {rol['radius']:g} m, {rol['mass']:g} kg) launched at v₀ = {rol['v0']:g} "
        f"m/s without spin, μ = {rol['mu']:g}. While it slides v = v₀ − μgt and ω r = (5/2)μgt; the slip "
        f"vanishes at t* = 2v₀/(7μg) = {rol['t_star']:.9f} s (after {rol['x_star']:.6f} m) and from then on it "
        f"rolls at 5v₀/7 = {rol['v_roll']:.9f} m/s, having lost m v₀²/7 = {rol['energy_lost']:.9f} J to slip. "
        f"rk4 (exact refuses it: friction exerts a torque) at dt = {_dts(rol['runs'])} s, "
        f"each run for the scene's {rol['duration']:g} s; the stick event is the one the step "
        "cut at the stop (above). " + wall_note(walls),
        "",
    ]
    md += _table(["dt [s]", "stick event [s]", "\\|t/t* − 1\\|", "max \\|v/(5v₀/7) − 1\\| after",
                  "max \\|ω r/(5v₀/7) − 1\\| after", "max \\|v − (v₀ − μgt)\\| before [m/s]",
                  "max \\|ω r − (5/2)μgt\\| before [m/s]", "energy lost [J]", "\\|ΔE/(m v₀²/7) − 1\\|",
                  wall_header(walls)],
                 [[f"{r['dt']:g}", f"{r['t_stick']:.9f}", _e(r["time_relative_error"]), _e(r["roll_speed_error"]),
                   _e(r["roll_spin_error"]), _e(r["slide_speed_error"]), _e(r["slide_spin_error"]),
                   f"{r['energy_lost']:.9f}", _e(r["energy_relative_error"]), wall_cell(wall, walls)]
                  for r, wall in zip(rol["runs"], walls)]) + ["", "{figure:friction-rolling}", ""]
    figure = Figure("friction-rolling", fig, rolling_caption(rol))
    return _part("rolling", "The sphere: from sliding to rolling", md, [figure], rol, checks)


def stop(progress, w):
    checks = Checks()
    st, fig = _stop(progress, w, checks)
    walls = [wall_timing(r) for r in st["runs"]]
    md = [
        f"`box-slide-stop`: launched at v₀ = {st['v0']:g} m/s on flat ground, μ = {st['mu']:g}. It decelerates at "
        f"μg and stops at v₀/(μg) = {st['t_stop']:.9f} s after v₀²/(2μg) = {st['distance']:.9f} m, then stays; "
        f"every run for the scene's {st['duration']:g} s at its dt = {st['dt']:g} s (exact takes no step: for it dt "
        "only sets the output grid). "
        "The stop time is the first stick event (four corners at once); \"after\" is the largest displacement "
        "from the final position after it; \"off course\" is |direction of travel − v₀/|v₀||. "
        + wall_note(walls, again=True),
        "",
    ]
    md += _table(["integrator", "stop [s]", "\\|t/t_stop − 1\\|", "distance [m]", "\\|d/d_stop − 1\\|",
                  "motion after the stop [m]", "max speed after [m/s]", "off course", "max \\|ω\\| [rad/s]",
                  "events", wall_header(walls)],
                 [[r["integrator"], f"{r['t_stop']:.9f}", _e(r["time_relative_error"]), f"{r['distance']:.9f}",
                   _e(r["distance_relative_error"]), _e(r["drift_after_stop"]), _e(r["speed_after_stop"]),
                   _e(r["off_course"]), _e(r["omega_max"]), r["events"], wall_cell(wall, walls)]
                  for r, wall in zip(st["runs"], walls)]) + ["", "{figure:friction-stop}", ""]
    figure = Figure("friction-stop", fig, stop_caption(st))
    return _part("stop", "The box sliding to a stop", md, [figure], st, checks)


def backspin(progress, w):
    checks = Checks()
    b = _backspin(progress, w, checks)
    walls = [wall_timing(r) for r in b["runs"]]
    md = [
        f"`backspin-bounce`: it lands at t₁ = V/g = {b['t1']:.9f} s with V = {b['V']:.9f} m/s; its contact point "
        f"slips forward at s⁻ = v_x − ω_y r = {b['slip_before']:g} m/s, more than (7/2)μ(1 + ε)V = "
        f"{3.5 * b['mu'] * (1 + b['eps']) * b['V']:.4g} m/s, so it slips through the whole impact "
        f"(gross slip: {_verdict(b['gross_slip'])}): the normal impulse is Δp = (1 + ε)mV = {b['impulse']:.9f} N s "
        "and "
        f"the friction impulse Δp_t = μ(1 + ε)mV = {b['J_t']:.9f} N s backwards, so it leaves at "
        f"v = ({b['v_x']:.6g}, 0, "
        f"{b['v_z']:.6g}) m/s with ω_y = {b['omega_y']:.6g} rad/s (the slip falls to s⁺ = {b['slip_after']:.6g} "
        f"m/s) and lands again at t₁ + 2εV/g = {b['t2']:.9f} s. Energy: ΔE = −(1 − ε²)mV²/2 − Δp_t(s⁻ + s⁺)/2 = "
        f"{b['energy_change']:.9f} J (the slip is linear in the impulse). v⁺ is the sample after the impact "
        f"carried back to it along the parabola; ΔE is the change of T + V between the samples around it; "
        f"every run goes on for {b['duration']:g} s, past the second landing, at the scene's dt = {b['dt']:g} s "
        "(as above, exact takes no step). " + wall_note(walls, again=True),
        "",
    ]
    md += _table(["integrator", "t₁ [s]", "Δp [N s]", "v⁺ [m/s]", "ω⁺ [rad/s]", "ΔE [J]", "max rel. error",
                  "second landing [s]", wall_header(walls)],
                 [[r["integrator"], f"{r['t1']:.9f}", f"{r['impulse']:.9f}",
                   "(" + ", ".join(f"{v:+.9f}" for v in r["v_after"]) + ")",
                   "(" + ", ".join(f"{v:+.6f}" for v in r["omega_after"]) + ")", f"{r['energy_change']:.9f}",
                   _e(max(r["v_x_error"], r["v_z_error"], r["omega_error"], r["impulse_error"], r["energy_error"])),
                   _g(r["t2"]), wall_cell(wall, walls)] for r, wall in zip(b["runs"], walls)]) + [""]
    return _part("backspin", "The ball with backspin bouncing back", md, [], b, checks)


def at_rest(progress, w):
    checks = Checks()
    rest, fig = _at_rest(progress, w, checks)
    rows = [(scene_name, r) for scene_name, res in rest.items() for r in res["runs"]]
    walls = [wall_timing(r) for _, r in rows]
    md = [
        "`box-stack`: three boxes stacked on the ground, resting on four corners per pair, friction 0.5, for "
        "10 s; `incline-stick`: the box on the 30° incline with μ = 0.7 > tan 30°, for 2 s. Closed form: "
        "nothing moves, the energy does not change, and no contact events happen. Displacement: the largest "
        "|x(t) − x(0)| of each box; energy: the largest rise and drop of T + V; residual: the run's "
        "`meta[\"contact\"][\"max_residual\"]`. "
        + wall_note(walls, again=True),
        "",
    ]
    table = []
    for (scene_name, r), wall in zip(rows, walls):
        table.append([scene_name, r["integrator"], f"{r['dt']:g}", f"{r['duration']:g}",
                      ", ".join(f"{k} {_e(v)}" for k, v in r["displacement"].items()),
                      _e(r["energy_rise"]), _e(r["energy_drop"]), _e(r["residual"]), r["events"],
                      wall_cell(wall, walls)])
    md += _table(["scene", "integrator", "dt [s]", "duration [s]", "max displacement [m]", "energy rise [J]",
                  "energy drop [J]", "residual [m/s]", "events", wall_header(walls)], table) + ["", "{figure:friction-rest}", ""]
    figure = Figure("friction-rest", fig, rest_caption(rest))
    return _part("at_rest", "At rest: the stack and the box held on the incline", md, [figure], rest, checks)


def tipping(progress, w):
    checks = Checks()
    tp, fig = _tipping(progress, w, checks)
    walls = [wall_timing(r) for r in tp["runs"]]
    md = [
        f"`box-tipping`: while friction (μ = {tp['mu']:g}) holds the edge, the box turns about it, its centre on "
        f"the circle of radius ρ = {tp['rho']:.6f} m, with ½ J_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ)), "
        f"φ₀ = {tp['phi0']:.6f} rad, J_e = {tp['I_e']:.7f} kg m² (the moment of inertia about the edge: J, as "
        "in the lecture, is the inertia tensor; the scene's description writes I_e). θ from R (atan2(R_xz, R_zz)), θ̇ = ω_y. "
        f"rk4 for the first {tp['duration']:g} s of the pivot at {len(tp['runs'])} step sizes, dt = "
        f"{_dts(tp['runs'])} s. The velocity-level "
        "contact is first order at a pivot, whatever the integrator's order (why: "
        + docs_link("friction.md", FRICTION_LIMITS) + "). Fitted order "
        f"of the rate error at t = {tp['duration']:g} s: {tp['order']:.3f}"
        + (f"; at t = {tp['t_clean']:g} s, the last sample before any run's first contact event: "
           f"{tp['order_clean']:.3f}" if tp["clean_differs"] else
           " (no run has a contact event in this span: the edge stays held throughout, and the error at the end is "
           "the clean first-order one)")
        + ". (The tolerances hold dt = 1e-3 s, as the test does.) "
        + wall_note(walls, again=True),
        "",
    ]
    for r in tp["runs"]:
        if r["events"]:
            md += [f"At dt = {r['dt']:g} s the edge does not stay held: from t = {r['first_event']:.4f} s "
                   f"(θ̇ = {r['rate_at_first_event']:.3f} rad/s) the gap each constant-force step leaves at the "
                   "pivot, about θ̇²ρh², is wider than the hold band `world.hold_band` = "
                   f"{r['hold_band']:.2e} m (it is reached near θ̇ = "
                   f"√(band/ρ)/h = {math.sqrt(r['hold_band'] / tp['rho']) / r['dt']:.2f} rad/s), the pair counts as "
                   "apart, and it lands again as a \"resting\" contact — "
                   f"{r['events']} events in {tp['duration']:g} s — while T + V rises between samples by up to "
                   f"{r['energy_rise_max']:.1e} J. That run's error at the end is no longer the clean first-order "
                   "one, hence the two fits.", ""]
    held_runs = [r for r in tp["runs"] if not r["events"]]
    if held_runs:
        md += ["Where the edge stays held, T + V still rises between some samples, by at most "
               + ", ".join(f"{r['energy_rise_max']:.1e} J (dt = {r['dt']:g} s)" for r in held_runs)
               + ": small and falling fast with the step, but not the \"energy never rising\" the scene's "
               "description asks for; it is shown here, held to no tolerance.", ""]
    clean = tp["clean_differs"]  # the error before the first contact event: a column only if it is not the end's
    md += _table(["dt [s]", "steps", "θ at the end [rad]", "θ̇ [rad/s]", "θ̇ closed [rad/s]",
                  "\\|θ̇/θ̇_closed − 1\\| at the end", f"max after {PIVOT_SETTLE:g} s"]
                 + [f"at t = {tp['t_clean']:g} s"] * clean
                 + ["max off the circle [m]", "max rise of T + V per sample [J]", "events (first at [s])",
                    wall_header(walls)],
                 [[f"{r['dt']:g}", r["steps"], f"{r['theta_end']:.6f}", f"{r['rate_end']:.6f}",
                   f"{r['rate_closed_end']:.6f}", _e(r["rate_error_end"], 2), _e(r["rate_error_max"], 2)]
                  + [_e(r["rate_error_clean"], 2)] * clean
                  + [_e(r["circle_error_max"]), _e(r["energy_rise_max"]),
                     f"{r['events']}" + ("" if r["first_event"] is None else f" ({r['first_event']:.4f})"),
                     wall_cell(wall, walls)] for r, wall in zip(tp["runs"], walls)]) + ["", "{figure:friction-tipping}", ""]
    figure = Figure("friction-tipping", fig, tipping_caption(tp))
    fall, run = _fall(progress)
    tp["fall"] = fall
    scene = builtin.resolve("box-tipping")
    fall_figure = Figure("friction-tipping-fall", _fall_figure(fall, run, scene.bodies[0], scene.bodies[1].size),
                         "box-tipping over its whole run. Left: the geometry — the pivot at the table's edge, the "
                         "centre ρ from it at φ₀ from the vertical, and the lever arm ρ sin(φ₀ + θ) of gravity about "
                         "the pivot. Middle: the box at equal times over the run, a few outlines labelled with their time t (right "
                         "of them); orange where the edge lets go. Right: "
                         "θ(t) against the closed-form pivot; look for the line leaving the dashed curve at the "
                         f"orange line, where friction can no longer hold the edge: θ = {fall['theta_let_go']:.3f} rad "
                         f"at t = {fall['t_let_go']:.3f} s along the closed form"
                         + (f", the floor reached at t = {fall['t_floor']:.3f} s" if fall["t_floor"] is not None else "")
                         + f". Remake: {remake(KEY)}.")
    leaves = ("" if fall["t_leaves_circle"] is None else
              f" In the run the centre leaves its circle about the edge (by more than {TOL_FALL_CIRCLE:g} m) at "
              f"t = {fall['t_leaves_circle']:.3f} s, θ = {fall['theta_leaves_circle']:.3f} rad: the slide takes a "
              "few steps to carry it off the circle.")
    md += [
        f"The whole run, at dt = {fall['dt']:g} s ({wall_text(wall_timing(fall))}; the finer steps above stop "
        "at 0.16 s, before the slide off the edge, the costly part): the box pivots about the edge, driven by the torque "
        "m g ρ sin(φ₀ + θ) of gravity about it (lever arm ρ sin(φ₀ + θ), "
        f"{fall['lever_arm_start']:.3f} m at the start). The edge lets go where the force it must supply leaves the "
        "cone: with the closed form θ̇(θ) above, the centre's acceleration −ρθ̇² e_r + ρθ̈ e_ψ gives the edge's "
        "force m a + m g ẑ, and its parts along the box's bottom face and across it give f_t and f_n "
        f"(`pivot_forces`). |f_t| = μ f_n first at θ = {fall['theta_let_go']:.4f} rad, reached along the closed "
        f"form at t = ∫ dθ/θ̇ = {fall['t_let_go']:.4f} s: the box {fall['how'].split(' (')[0]} off the edge there, "
        "before f_n would vanish." + leaves
        + (f" It lands on the floor at t = {fall['t_floor']:.3f} s" if fall["t_floor"] is not None else "")
        + f" and ends upside down (θ = {fall['theta_end']:.4f} rad).",
        "",
        "{figure:friction-tipping-fall}",
        "",
    ]
    return _part("tipping", "The box tipping over the table's edge", md, [figure, fall_figure], tp, checks)


def every_check(parts):
    """The residual of all runs held to its tolerance, then every check of the section in one table."""
    residuals = {label: r for part in parts for label, r in part.data["residuals"].items()}
    worst_label, worst = max(residuals.items(), key=lambda kv: kv[1])
    checks = Checks()
    checks.add("residual", f"largest De Saxcé residual of all {len(residuals)} runs ({worst_label})", "0 m/s", 0.0,
               worst, worst, TOL_RESIDUAL, "m/s")
    rows = [c for part in parts for c in part.checks] + checks.rows
    md = [
        "Each check with its closed form, the expected and measured value, the error compared with the "
        "tolerance, and the verdict. The tolerances are of three kinds, each for its reason. Acceptance "
        "targets — what a course or an engine check must tell apart: acceleration "
        f"{TOL_ACCELERATION:g} relative, on the plane {TOL_ON_PLANE:g} m, stick {TOL_STICK:g} m in 2 s, stop "
        f"distance {TOL_STOP_DISTANCE:g}, roll time {TOL_ROLL_TIME:g}, roll speed {TOL_ROLL_SPEED:g}, stack "
        f"{TOL_STACK:g} m in 10 s. They lie far above what the method reaches (round-off, about 1e-14 in the "
        "table), so a miss means a wrong law, not a small inaccuracy — a pyramid instead of the cone misses by "
        "tens of percent. Round-off tolerances — where the closed form must be met exactly, a few hundred "
        f"floating-point operations of ~1e-16 each with room to spare: isotropy {TOL_ISOTROPY:g}, after the stop "
        f"{TOL_AFTER_STOP:g} m, stop time {TOL_STOP_TIME:g}, slip work {TOL_ROLL_ENERGY:g}, the bounce "
        f"{TOL_BOUNCE:g}, residual {TOL_RESIDUAL:g} m/s, energy rise {TOL_ENERGY_ROUNDOFF:g} relative. And the "
        f"pivot's first-order error: its rate {TOL_PIVOT_RATE:g} and circle {TOL_PIVOT_CIRCLE:g} m at dt = 1e-3 s, "
        "about twice the error the velocity-level contact makes at a pivot at that step (it halves with dt, "
        "see the tipping table). — : shown, held to nothing. *duration* is the time simulated by the runs a "
        "check is measured on (— for the residual, taken over every run of the section).",
        "",
    ]
    table = []
    for c in rows:
        unit = f" {c['unit']}" if c["unit"] and c["unit"] != "relative" else ""
        table.append([c["group"], c["check"], c["closed_form"], _g(c["expected"]), _g(c["measured"]),
                      _e(c["error"]) + (" (rel.)" if c["unit"] == "relative" else unit),
                      "—" if c["tolerance"] is None else f"{c['tolerance']:g}",
                      "—" if c.get("duration") is None else f"{c['duration']:g}", _verdict(c["meets_bound"])])
    md += _table(["group", "check", "closed form", "expected", "measured", "error", "tolerance", "duration [s]",
                  "meets"], table)
    failed = [c["check"] for c in rows if c["meets_bound"] is False]
    held = [c for c in rows if c["meets_bound"] is not None]
    md += ["", f"{len(held) - len(failed)} of {len(held)} checks meet their tolerance"
           + ("." if not failed else "; not met: " + "; ".join(failed) + "."), ""]
    data = {"checks": rows, "residuals": residuals, "max_residual": worst}
    return Section("checks", "Every check", "\n".join(md), [], data, checks=checks.rows)


def intro():
    """What the section is: friction is beyond the slides; the results come first, the method after them."""
    return [
        "Friction is beyond the lecture's slides: they treat frictionless contact only, with the impulse Δp "
        "along the normal n (5. Schritt). This section adds Coulomb friction and holds it to closed forms "
        "computed from each scene's own parameters: the results first, each with its closed form and verdict, "
        "then every check in one table, then how a contact with friction is simulated. Remake: " + remake(KEY)
        + ".",
        "",
    ]


def method(checks):
    """After the results: where the friction law is explained (once, in docs/friction.md), and the residual."""
    (residual,) = checks.checks
    label, worst = max(checks.data["residuals"].items(), key=lambda kv: kv[1])
    md = [
        "How a contact with friction is simulated — Coulomb's law with the circular cone at the velocity level, "
        "its active-set solve, Poisson's impacts with friction, the stop inside a step — is explained once, in "
        + docs_link("friction.md") + ". Every solution is verified by De Saxcé's residual, zero exactly when "
        "Coulomb's law holds (" + docs_link("friction.md", FRICTION_SOLVE) + "); the largest over all runs of "
        f"this section is {worst:.1e} m/s ({label}; verdict at {TOL_RESIDUAL:g} m/s, a few hundred "
        f"round-offs of the speeds: {_verdict(residual['meets_bound'])}).",
        "",
    ]
    return Section("method", "How friction is simulated here", "\n".join(md))


# The headings of docs/friction.md this section links to (tests/test_report_friction.py checks they exist).
FRICTION_SOLVE = "Resting contact: a velocity-level complementarity problem per step"
FRICTION_LIMITS = "What it does not do"


# --- the section ----------------------------------------------------------------------------------


def section(progress):
    w, g = WORKLOAD, 9.81  # the friction scenes' gravity; the incline scenes are built with it
    parts = [
        incline(progress, w, g),
        isotropy(progress, w, g),
        rolling(progress, w),
        stop(progress, w),
        backspin(progress, w),
        at_rest(progress, w),
        tipping(progress, w),
    ]
    checks = every_check(parts)
    return join(KEY, "Friction: Coulomb's law against closed forms", intro(), parts + [checks, method(checks)])
