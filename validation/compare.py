"""Engines side by side on one scene: every configuration against the exact answer or the reference's best.

    result = compare(builtin.resolve("ball-drop"))            # every engine configuration, the reference
    print(format_table(result))                               # one row per configuration
    save_baseline([result, ...], "validation/baselines")      # per engine and version
    moved = check_baseline([result, ...], "validation/baselines")   # every metric that moved

A scene's metrics are of two kinds:

* **against a closed form** where the mechanics gives one (``CLOSED_FORMS``: the apex heights and impact
  times of a drop, an incline's acceleration, the drift of a body at rest, a slide's stopping distance, the
  rolling speed, the cradle's final velocities, the bullet's rebound). The expected values come from
  ``validation.closed_forms`` and the scene's own numbers, never from a simulation;
* **against the reference's best** for the scene (``best_method``: the exact flow where the scene allows
  it, else the scene's own method): the largest COM distance and orientation angle over the run. For a
  torque-free scene the best is the exact motion, so these are errors against the closed form too.

Every configuration also reports its energy change (T + V at the end minus at the start, J), the deepest penetration an engine
let happen, and its wall time. What an engine only approximates (``meta["approximate"]``) is carried into
every row and marked in every table.

Every metric carries its **reference kind** (``metric_kinds``): ``CLOSED`` ("closed form": unique physics, so a
difference is an error and an engine may be called off), ``LAW`` ("our law (one of several)": the reference's
answer where the mechanics leaves a choice, such as a simultaneous impact, so a difference is a difference) or
``CHAOTIC`` ("chaotic — statistics only": a trajectory distance means nothing, only conserved quantities and
statistics compare). Every row carries the dt, duration and settings its run actually used (from the
trajectory's meta, ``run_settings``), and so does every baseline; ``check_baseline`` reports a changed setting as a
changed setting, not as a metric regression.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections import namedtuple
from dataclasses import dataclass, field

import numpy as np

from reference.algebra import rotation_angle_between
from reference.collision.shapes import box

from . import closed_forms as cf
from .engines.mujoco_adapter import MUJOCO_DEFAULT_INTEGRATOR, MUJOCO_DEFAULTS
from .engines.pybullet_adapter import PYBULLET_DEFAULTS
from .files import write_whole

__all__ = ["Configuration", "CONFIGURATIONS", "OUT_OF_THE_BOX", "COMPARED", "CLOSED_FORMS", "compare", "best_method",
           "format_table", "save_baseline", "check_baseline", "baseline_verdicts", "BASELINE_RTOL", "BASELINE_ATOL",
           "CLOSED", "LAW", "CHAOTIC", "metric_kinds", "run_settings", "format_settings", "Change"]


@dataclass(frozen=True)
class Configuration:
    """One way to run a scene: a label, the engine and ``validation.engines.run``'s options.

    contact_only : run it only on scenes with contact (a contact setting means nothing in free flight)
    friction_only: run it only on scenes with friction
    tuning       : "out of the box" (every setting at the engine's own default) or "tuned" (settings chosen
                   here to represent the scene better; which ones is in each row's settings)
    """

    label: str
    engine: str
    options: dict = field(default_factory=dict)
    contact_only: bool = False
    friction_only: bool = False
    tuning: str = "tuned"

    def applies(self, scene):
        return (not self.contact_only or "contact" in scene.effects) and \
            (not self.friction_only or "friction" in scene.effects)


# The engine configurations every comparison runs (``--engines`` selects by engine). pybullet's defaults are
# its own (contactERP 0.08, contactBreakingThreshold 0.02); "pybullet exact-eps" is the setting under which
# its restitution is exact (no speculative contact margin, no push-out), to show what the defaults cost.
CONFIGURATIONS = (
    Configuration("mujoco rk4", "mujoco", {"integrator": "rk4"}),
    Configuration("mujoco euler", "mujoco", {"integrator": "euler"}),
    Configuration("mujoco implicitfast", "mujoco", {"integrator": "implicitfast"}),
    Configuration("mujoco rk4 pyramidal", "mujoco", {"integrator": "rk4", "settings": {"cone": "pyramidal"}},
                  friction_only=True),
    Configuration("pybullet", "pybullet", {"bodies": "multibody"}),
    Configuration("pybullet maximal", "pybullet", {"bodies": "maximal"}),
    Configuration("pybullet exact-eps", "pybullet", {"bodies": "multibody", "settings": {
        "contactBreakingThreshold": 1e-4, "contactERP": 0.0, "erp": 0.0}}, contact_only=True),
)

# The engines as a user gets them: every setting at the engine's own default (MuJoCo: its default integrator
# Euler, solref (0.02, 1), solimp (0.9, 0.95, …), the pyramidal cone, tolerance 1e-8; pybullet: restitution
# threshold 0.2 m/s, damping 0.04, the 100 m/s velocity clamp, sleeping allowed). Only the scene is translated
# (shapes, masses, gravity, dt, μ; pybullet's √ε and √μ per body). Not part of CONFIGURATIONS: these rows show
# what the tuning of CONFIGURATIONS buys. The work-precision sweep runs both (``sweep.engine_configurations``).
OUT_OF_THE_BOX = (
    Configuration("mujoco defaults", "mujoco", {"integrator": MUJOCO_DEFAULT_INTEGRATOR,
                                                "settings": dict(MUJOCO_DEFAULTS)}, tuning="out of the box"),
    Configuration("pybullet defaults", "pybullet", {"bodies": "multibody", "settings": dict(PYBULLET_DEFAULTS)},
                  tuning="out of the box"),
)
# What ``compare`` runs by default: each engine's out-of-the-box row first, then its tuned ones.
COMPARED = tuple(c for engine in ("mujoco", "pybullet") for c in (*OUT_OF_THE_BOX, *CONFIGURATIONS)
                 if c.engine == engine)

# Built-in scenes with a closed form, and which one (see ``expected``).
CLOSED_FORMS = {
    "ball-drop": "drop", "bouncing-ball-05": "drop", "bouncing-ball-09": "drop", "elastic-ball": "drop",
    "box-flat-drop": "drop",
    "incline-slide": "incline", "incline-yawed": "incline", "incline-stick": "rest",
    "box-resting": "rest", "box-stack": "rest",
    "box-slide-stop": "slide-stop", "sphere-roll": "roll",
    "cradle-gaps": "cradle", "cradle-touching": "cradle", "bullet-wall": "rebound",
    "box-corner-drop": "corner", "backspin-bounce": "backspin", "billiard-break": "momentum",
    "boxes-edge-on-edge": "momentum", "box-tipping": "pivot",
    "box-pivot": "edge-pivot", "ball-over-edge": "over-edge", "box-rocking": "rocking",
    "ball-incline-flat": "incline-to-flat", "box-off-slab": "off-slab",
}

# --- what each metric is held against ----------------------------------------------------------------------------

CLOSED = "closed form"  # unique physics: a difference is an error ("off")
LAW = "our law (one of several)"  # the reference's choice where the mechanics leaves one: a difference, not an error
CHAOTIC = "chaotic — statistics only"  # a trajectory distance means nothing; conserved quantities still compare
KIND_TAGS = {CLOSED: "closed form", LAW: "our law", CHAOTIC: "chaotic"}  # short, for table headers

# Scenes whose closed-form quantities are the reference's law rather than unique physics: the touching cradle's
# final velocities are those of impacts in rounds (one simultaneous-impact law of several).
LAW_SCENES = ("cradle-touching",)
# Scenes whose motion is chaotic: a distance from the reference's run is no error (the break's balls scatter
# differently for any difference at all); momentum is still conserved by every law.
CHAOTIC_SCENES = ("billiard-break",)
# Contact scenes whose best reference run is itself the closed-form motion (one frictionless impact at a time,
# a flat landing, a body at rest or sliding straight; the one edge–edge impact of boxes-edge-on-edge, a single
# frictionless point; backspin-bounce's one bounce of a sphere in gross slip, where every Coulomb impact law gives
# the same impulses: a sphere's normal and tangential parts do not couple, and the friction is μ λ_n throughout):
# there the distance from the best is an error too. In every other contact scene the best run follows our
# contact law, one of several (box-corner-drop's and box-tipping's later landings on several corners at once,
# the touching cradle's simultaneous impact).
BEST_IS_CLOSED_FORM = ("ball-drop", "bouncing-ball-05", "bouncing-ball-09", "elastic-ball", "box-flat-drop",
                       "box-resting", "box-stack", "incline-stick", "incline-slide", "incline-yawed",
                       "box-slide-stop", "cradle-gaps", "bullet-wall", "boxes-edge-on-edge", "backspin-bounce")
# Contact scenes whose best run is the scene's own integrator (the exact flow refuses them) and still the
# closed-form motion: sphere-roll, the slip then rolling at 5v₀/7 of Coulomb friction on a sphere (unique), where
# rk4 integrates the slip's constant forces exactly and cuts the stick inside its step (x to 1e-13 m, the turn
# to 2e-8 rad of the closed form; the friction section measures v and ω r to 1e-13).
OWN_BEST_IS_CLOSED_FORM = ("sphere-roll",)
CONTACT_METRICS = ("COM vs best [m]", "orientation vs best [rad]", "energy change [J]", "penetration [m]")


# What a metric measures where its name alone would mislead (printed under every table that has it).
METRIC_NOTES = {
    "impact 1 [s]": "impact 1 [s] is the free fall from the release to the first contact: it tests the integrator, "
                    "not the contact (which shows in the apexes, the rebound and the penetration)",
}


def conserves_energy(scene):
    """Does T + V stay constant in ``scene`` (no contact, or ε = 1 without friction or damping, or at rest)?"""
    if "damping" in scene.effects:
        return False
    if "contact" not in scene.effects or CLOSED_FORMS.get(scene.name) in ("rest", "over-edge"):
        return True  # over-edge: a frictionless ball slides round the edge and leaves it, no impact
    return scene.contact.restitution == 1.0 and "friction" not in scene.effects


def metric_kinds(scene, metrics, best):
    """{metric: reference kind} for every metric of a ``scene``'s rows (``metrics``: their names), ``best`` the
    reference's best method. Closed-form quantities are CLOSED (LAW in LAW_SCENES); the distances from the
    best are CLOSED where the best is the unique motion (free flight: the exact flow, or with damping the
    adaptive solution at rtol 1e-12; contact scenes in BEST_IS_CLOSED_FORM with the exact flow as their best, and
    those in OWN_BEST_IS_CLOSED_FORM whichever it is), CHAOTIC in CHAOTIC_SCENES, else
    LAW; the energy change is CLOSED (nothing adds energy: ≤ 0, or = 0 where ``conserves_energy``), and so is
    the penetration (rigid bodies: 0)."""
    exact_best = ("contact" not in scene.effects or (best == "reference exact" and scene.name in BEST_IS_CLOSED_FORM)
                  or scene.name in OWN_BEST_IS_CLOSED_FORM)
    vs_best = CHAOTIC if scene.name in CHAOTIC_SCENES else CLOSED if exact_best else LAW
    out = {}
    for m in metrics:
        if m in ("COM vs best [m]", "orientation vs best [rad]"):
            out[m] = vs_best
        elif m in ("energy change [J]", "penetration [m]"):
            out[m] = CLOSED
        else:
            out[m] = LAW if scene.name in LAW_SCENES else CLOSED
    return out


def energy_expectation(scene):
    """What the closed form says of the energy change: "= 0" or "≤ 0" (J)."""
    return "= 0" if conserves_energy(scene) else "≤ 0"


PIVOT_ANGLE = 0.2  # rad: where box-tipping's pivot rate is compared (reached at about 0.45 s, before it slides off)
BOUNCES = 3  # apex heights and impact times compared per drop
FLIGHT_GAP = 2e-3  # m: a flight counts when the bottom rises this far above the plane (clear of any engine's
#                    contact: MuJoCo's soft contact releases below the surface, pybullet's margin is 1 mm)
FREE_FALL_TOLERANCE = 1e-6  # of g Δt: round-off in v_z over one output interval (~1e-16 m/s per step, 1e4 steps)

# Baseline tolerance: engines are deterministic, so a metric moves only when the engine or its settings do.
# 1e-6 relative allows for a different BLAS or compiler on another machine; the absolute floor keeps a
# metric that is zero to round-off (a drift of 1e-15 m) from flagging noise.
BASELINE_RTOL = 1e-6
BASELINE_ATOL = 1e-9


# --- the reference's best ----------------------------------------------------------------------------------


def best_method(scene):
    """The reference's most accurate method for ``scene`` and its options: the exact flow when the scene has
    no damping (free flight and contact between torque-free flights), else the scene's own method; a scene
    that holds resting contact at the acceleration level (``[contact] persistent``) is run by its own stepping
    method (rk4 unless it names one): ``exact`` keeps the velocity level, first order at a pivot."""
    if "damping" in scene.effects:
        return "adaptive", {"rtol": 1e-12, "atol": 1e-14}
    if "contact" in scene.effects and getattr(scene.contact, "persistent", None) == "acceleration":
        return (scene.integrator if scene.integrator not in (None, "exact", "splitting") else "rk4"), {}
    return "exact", {}


def _run_reference(scene, integrator, options):
    import reference as rb
    from reference.simulate import SimulationError

    try:
        return rb.simulate(scene, integrator=integrator, **options), integrator
    except SimulationError:
        own = scene.integrator or "rk4"
        return rb.simulate(scene, integrator=own), own


# --- measuring a trajectory -----------------------------------------------------------------------------------


def _g(scene):
    return float(np.linalg.norm(scene.acting_gravity))


def _moving(scene):
    return [i for i, b in enumerate(scene.bodies) if not b.static]


def _flights(vz, t, g):
    """The free flights of a dropped body: [(first, last), ...] runs of samples joined by free fall.

    Between two samples of one flight v_z falls by exactly g Δt; any contact in between (an impact, a soft
    contact's push, resting) breaks that. The comparison allows FREE_FALL_TOLERANCE of g Δt for round-off.
    """
    free = np.abs(np.diff(vz) + g * np.diff(t)) <= FREE_FALL_TOLERANCE * g * np.diff(t)
    runs, start = [], None
    for k, flag in enumerate(free):
        if flag and start is None:
            start = k
        if not flag and start is not None:
            runs.append((start, k))
            start = None
    if start is not None:
        runs.append((start, len(t) - 1))
    return runs


def measure_drop(scene, traj):
    """Apex heights of the bottom above the plane after bounces 1..BOUNCES and impact times 1..BOUNCES.

    In flight z − offset + v_z²/(2g) is the apex of the parabola at every sample, and the landing follows
    from the last sample of a flight: τ = (v_z + √(v_z² + 2 g gap))/g — both exact for ballistic motion, so
    the output sampling does not limit them.
    """
    i, h0, g, eps, offset, z_plane = cf.drop_geometry(scene)
    gap = traj.x[:, i, 2] - offset - z_plane
    vz = traj.p[:, i, 2] / traj.m[i]
    runs = [r for r in _flights(vz, traj.t, g) if gap[r[0] : r[1] + 1].max() > FLIGHT_GAP]
    out = {}
    for k in range(1, BOUNCES + 1):
        out[f"bottom apex {k} [m]"] = float("nan")
        out[f"impact {k} [s]"] = float("nan")
    for n, (a, b) in enumerate(runs[: BOUNCES + 1]):
        if n >= 1:
            out[f"bottom apex {n} [m]"] = float(np.median(gap[a : b + 1] + vz[a : b + 1] ** 2 / (2.0 * g)))
        if n < BOUNCES and b < len(traj.t) - 1:
            out[f"impact {n + 1} [s]"] = float(traj.t[b] + (vz[b] + math.sqrt(vz[b] ** 2 + 2.0 * g * gap[b])) / g)
    return out


def _incline(scene):
    i = _moving(scene)[0]
    plane = next(p for p in scene.bodies if p.shape == "plane")
    n = np.asarray(plane.normal, dtype=float)
    g = np.asarray(scene.gravity, dtype=float)
    along = g - (g @ n) * n
    theta = math.acos(float(np.clip(-(g @ n) / np.linalg.norm(g), -1.0, 1.0)))
    return i, along / np.linalg.norm(along), theta


def measure_incline(scene, traj):
    """The downhill acceleration, m/s²: the slope of the downhill velocity over the last three quarters of the
    run (a constant force gives a straight line; the first quarter lets a soft contact settle)."""
    i, downhill, _ = _incline(scene)
    v = traj.p[:, i] / traj.m[i] @ downhill
    keep = traj.t >= 0.25 * traj.t[-1]
    return {"acceleration [m/s²]": float(np.polyfit(traj.t[keep], v[keep], 1)[0])}


def measure_rest(scene, traj):
    """The largest displacement of any moving body from where it started, m (a body at rest stays)."""
    ids = _moving(scene)
    return {"drift at rest [m]": float(np.max(np.linalg.norm(traj.x[:, ids] - traj.x[:1, ids], axis=-1)))}


def measure_slide_stop(scene, traj):
    i = _moving(scene)[0]
    d = traj.x[-1, i, :2] - traj.x[0, i, :2]
    return {"stopping distance [m]": float(np.linalg.norm(d)),
            "final speed [m/s]": float(np.linalg.norm(traj.p[-1, i] / traj.m[i]))}


def measure_roll(scene, traj):
    i = _moving(scene)[0]
    return {"rolling speed [m/s]": float(np.linalg.norm(traj.p[-1, i, :2] / traj.m[i]))}


def measure_cradle(scene, traj):
    ids = _moving(scene)
    v = traj.p[-1, ids, 0] / traj.m[ids]
    return {f"v {scene.bodies[i].name} [m/s]": float(x) for i, x in zip(ids, v)}


def measure_rebound(scene, traj):
    i = _moving(scene)[0]
    return {"velocity after [m/s]": float(traj.p[-1, i, 0] / traj.m[i]),
            "tunnelled": float(traj.x[-1, i, 0] > scene.bodies[1 - i].position[0])}


def _free_runs(scene, traj, i):
    g = _g(scene)
    return _flights(traj.p[:, i, 2] / traj.m[i], traj.t, g), g


def _landing(traj, i, b, g, offset):
    """The time the ballistic path through sample b brings the body's lowest point (``offset`` below the COM)
    to z = 0 while falling: t_b + (v_z + √(v_z² + 2 g z))/g (earlier than t_b if it is already below; NaN if
    the parabola never reaches z = 0)."""
    z, vz = traj.x[b, i, 2] - offset, traj.p[b, i, 2] / traj.m[i]
    disc = vz * vz + 2.0 * g * z
    return float(traj.t[b] + (vz + math.sqrt(disc)) / g) if disc >= 0.0 else float("nan")


def measure_corner(scene, traj):
    """The first impact of the box dropped corner first: its time (the ballistic landing of the lowest corner
    from the last free sample) and its impulse, Δp_z = m (v_z⁺ − v_z⁻) with both velocities extrapolated
    ballistically to that time from the free samples either side. That is the impulse of the whole first
    contact episode: one impact in the reference (checked against the closed form), in an engine whatever
    its soft or sequential contact does before the box flies free again. NaN if the landing does not fall
    between the last free sample and the next one."""
    i = _moving(scene)[0]
    runs, g = _free_runs(scene, traj, i)
    out = {"impact 1 [s]": float("nan"), "impulse 1 [N s]": float("nan")}
    if len(runs) < 1 or runs[0][1] >= len(traj.t) - 1:
        return out
    b = runs[0][1]
    corners = box(scene.bodies[i].size).vertices  # body frame, about the COM
    offset = -float(np.min(corners @ traj.R[b, i][2]))  # the lowest corner below the COM (orientation frozen)
    t1 = _landing(traj, i, b, g, offset)
    if not traj.t[b] <= t1 <= traj.t[b + 1]:
        return out
    out["impact 1 [s]"] = t1
    if len(runs) >= 2:
        a = runs[1][0]
        m = traj.m[i]
        before = traj.p[b, i, 2] - m * g * (t1 - traj.t[b])
        after = traj.p[a, i, 2] + m * g * (traj.t[a] - t1)
        out["impulse 1 [N s]"] = float(after - before)
    return out


def measure_backspin(scene, traj):
    """The backspin ball's first impact time, and in the flight after it v_x, ω_y (constant in flight) and the
    apex of the bottom (z − r + v_z²/2g)."""
    i = _moving(scene)[0]
    r = scene.bodies[i].radius
    runs, g = _free_runs(scene, traj, i)
    out = {"impact 1 [s]": float("nan"), "bottom apex 1 [m]": float("nan"), "v_x after 1 [m/s]": float("nan"),
           "omega_y after 1 [rad/s]": float("nan")}
    if runs and runs[0][1] < len(traj.t) - 1:
        out["impact 1 [s]"] = _landing(traj, i, runs[0][1], g, r)
    if len(runs) >= 2:
        a, b = runs[1]
        k = slice(a, b + 1)
        vz = traj.p[k, i, 2] / traj.m[i]
        out["bottom apex 1 [m]"] = float(np.median(traj.x[k, i, 2] - r + vz * vz / (2.0 * g)))
        out["v_x after 1 [m/s]"] = float(np.median(traj.p[k, i, 0] / traj.m[i]))
        out["omega_y after 1 [rad/s]"] = float(np.median(traj.omega()[k, i, 1]))
    return out


def measure_momentum(scene, traj):
    """The change of total momentum (horizontal only under gravity: the ground pushes vertically) and, in free
    space, of the total angular momentum about the origin Σ (x × p + L): conserved by every impact."""
    ids = _moving(scene)
    P = traj.p[:, ids].sum(axis=1)
    if "gravity" in scene.effects:
        return {"horizontal momentum change [N s]": float(np.max(np.linalg.norm(P[:, :2] - P[:1, :2], axis=-1)))}
    L = (np.cross(traj.x[:, ids], traj.p[:, ids]) + traj.L[:, ids]).sum(axis=1)
    return {"momentum change [N s]": float(np.max(np.linalg.norm(P - P[:1], axis=-1))),
            "angular momentum change [N m s]": float(np.max(np.linalg.norm(L - L[:1], axis=-1)))}


def measure_pivot(scene, traj):
    """box-tipping: the pivot rate θ̇ where the tilt θ (about y) first reaches PIVOT_ANGLE, interpolated."""
    i = _moving(scene)[0]
    R = traj.R[:, i]
    theta = np.arctan2(R[:, 0, 2], R[:, 2, 2])
    omega = traj.omega()[:, i, 1]
    past = np.flatnonzero(theta >= PIVOT_ANGLE)
    if past.size == 0 or past[0] == 0:
        return {f"pivot rate at {PIVOT_ANGLE:g} rad [rad/s]": float("nan")}
    k = past[0]
    s = (PIVOT_ANGLE - theta[k - 1]) / (theta[k] - theta[k - 1])
    return {f"pivot rate at {PIVOT_ANGLE:g} rad [rad/s]": float(omega[k - 1] + s * (omega[k] - omega[k - 1]))}


PIVOT_TIME = 0.4  # s: where box-pivot's tilt is compared (58.5°; the edge lets go at 0.47 s, validation.persistent)


def _sample_at(traj, t):
    """The index of the output sample at time ``t`` (the output grid holds it to round-off); ValueError else."""
    k = int(np.argmin(np.abs(np.asarray(traj.t) - t)))
    if abs(traj.t[k] - t) > 1e-9:
        raise ValueError(f"no output sample at t = {t:g} s")
    return k


def measure_edge_pivot(scene, traj):
    """box-pivot: the box's tilt about y at PIVOT_TIME while its edge holds, and E(PIVOT_TIME) − E(0), J."""
    from .persistent import tilt

    k = _sample_at(traj, PIVOT_TIME)
    E = mechanical_energy(scene, traj)
    return {f"tilt at {PIVOT_TIME:g} s [rad]": float(tilt(traj)[k]),
            f"energy change to {PIVOT_TIME:g} s [J]": float(E[k] - E[0])}


def measure_over_edge(scene, traj):
    """ball-over-edge: the largest distance of the ball's centre from its exact path over the output samples (the
    circle about the edge, then the parabola: ``validation.persistent.ball_centre``), m; and E(end) − E(0), J."""
    from .persistent import ball_centre, over_edge_of

    th0, v0, r, g, edge = over_edge_of(scene)
    exact = ball_centre(traj.t, th0, v0, r, g, edge)
    E = mechanical_energy(scene, traj)
    return {"centre off the exact path [m]": float(np.max(np.linalg.norm(traj.x[:, 0] - exact, axis=1))),
            "energy change [J]": float(E[-1] - E[0])}


def measure_rocking(scene, traj):
    """box-rocking: the mechanical energy after impacts 1 and 2, J, each at the output sample nearest the middle
    of the rock that follows it (between the closed-form impact times: the energy is constant there)."""
    from .persistent import energy_after_landing, rocking_of

    where = rocking_of(scene)
    return {f"energy after impact {k} [J]": energy_after_landing(traj, k, *where) for k in (1, 2)}


def measure_incline_to_flat(scene, traj):
    """ball-incline-flat: the largest distance of the ball's centre from its exact path over the output samples
    (rolling down the slope, the landing, rolling on the flat: ``validation.persistent.roll_centre``), m; the
    time of its first impact on the ground (``traj.events``; NaN if none), s; its speed at the end, m/s; and the
    energy lost, E(0) − E(end), J."""
    from .persistent import roll_centre, roll_of

    i = 0
    exact = roll_centre(traj.t, *roll_of(scene))
    ball, ground = scene.bodies[0].name, scene.bodies[2].name
    landings = [e.time for e in traj.events if set(e.bodies) == {ball, ground} and e.impulse > 0.0]
    E = mechanical_energy(scene, traj)
    return {"centre off the exact path [m]": float(np.max(np.linalg.norm(traj.x[:, i] - exact, axis=1))),
            "landing time [s]": float(landings[0]) if landings else float("nan"),
            "speed at the end [m/s]": float(np.linalg.norm(traj.p[-1, i] / traj.m[i])),
            "energy lost [J]": float(E[0] - E[-1])}


def measure_off_slab(scene, traj):
    """box-off-slab: the largest distance of the box's centre from its exact slide over the output samples while
    it slides flat on the slab (up to ``validation.persistent.slab_closed``'s t_tip), m; the time of its first
    impact on the ground (``traj.events``; NaN if none), s; the largest rise of the mechanical energy from one
    output sample to the next over the run, J (0 if it never rises); and the height of its centre and its speed
    at the end, m and m/s."""
    from .persistent import slab_centre_x, slab_of

    i = 0
    where = slab_of(scene)
    x = slab_centre_x(traj.t, *where)
    on = np.isfinite(x)
    start = np.asarray(scene.bodies[i].position, dtype=float)
    exact = np.column_stack([x[on], np.full(on.sum(), start[1]), np.full(on.sum(), start[2])])
    E = mechanical_energy(scene, traj)
    box, ground = scene.bodies[0].name, scene.bodies[2].name
    landings = [e.time for e in traj.events if set(e.bodies) == {box, ground} and e.impulse > 0.0]
    return {"centre off the exact slide [m]": float(np.max(np.linalg.norm(traj.x[on, i] - exact, axis=1))),
            "first landing [s]": float(landings[0]) if landings else float("nan"),
            "largest energy rise [J]": float(max(0.0, np.max(np.diff(E)))),
            "height at the end [m]": float(traj.x[-1, i, 2]),
            "speed at the end [m/s]": float(np.linalg.norm(traj.p[-1, i] / traj.m[i]))}


MEASURES = {"drop": measure_drop, "corner": measure_corner, "backspin": measure_backspin,
            "momentum": measure_momentum, "pivot": measure_pivot, "incline": measure_incline, "rest": measure_rest,
            "slide-stop": measure_slide_stop, "roll": measure_roll, "cradle": measure_cradle,
            "rebound": measure_rebound, "edge-pivot": measure_edge_pivot, "over-edge": measure_over_edge,
            "rocking": measure_rocking, "incline-to-flat": measure_incline_to_flat, "off-slab": measure_off_slab}


def expected(scene, kind):
    """The closed-form values of ``kind``'s metrics for ``scene`` (same keys as its measure function)."""
    if kind == "drop":
        _, h0, g, eps, _, _ = cf.drop_geometry(scene)
        apex = cf.apex_heights(h0, eps, BOUNCES)
        times = cf.impact_times(h0, g, eps, BOUNCES)
        out = {}
        for k in range(BOUNCES):
            out[f"bottom apex {k + 1} [m]"] = float(apex[k])
            out[f"impact {k + 1} [s]"] = float(times[k])
        return out
    if kind == "corner":
        from reference.algebra import quat_wxyz_to_matrix

        b = scene.bodies[_moving(scene)[0]]
        c = cf.corner_impact(b.mass, b.J0, quat_wxyz_to_matrix(b.orientation), b.position, b.size,
                             scene.contact.restitution, _g(scene))
        return {"impact 1 [s]": c["t1"], "impulse 1 [N s]": c["impulse"]}
    if kind == "backspin":
        b = scene.bodies[_moving(scene)[0]]
        c = cf.backspin_closed(b.mass, b.radius, float(b.velocity[0]), float(b.angular_velocity[1]),
                               float(b.position[2] - b.radius), scene.contact.friction, scene.contact.restitution,
                               _g(scene))
        if not c["gross_slip"]:
            raise ValueError(f"{scene.name}: the closed form assumes gross slip through the impact")
        return {"impact 1 [s]": c["t1"], "bottom apex 1 [m]": c["v_z"] ** 2 / (2.0 * _g(scene)),
                "v_x after 1 [m/s]": c["v_x"], "omega_y after 1 [rad/s]": c["omega_y"]}
    if kind == "momentum":
        if "gravity" in scene.effects:
            return {"horizontal momentum change [N s]": 0.0}
        return {"momentum change [N s]": 0.0, "angular momentum change [N m s]": 0.0}
    if kind == "pivot":
        box, table = scene.bodies[0], scene.bodies[1]
        edge_x = float(table.position[0] + 0.5 * table.size[0])
        _, _, _, rate = cf.pivot_closed(box.size, float(box.mass), float(box.position[0] - edge_x), _g(scene))
        return {f"pivot rate at {PIVOT_ANGLE:g} rad [rad/s]": float(rate(PIVOT_ANGLE))}
    if kind == "incline":
        _, _, theta = _incline(scene)
        return {"acceleration [m/s²]": float(cf.incline_acceleration(theta, scene.contact.friction, _g(scene)))}
    if kind == "rest":
        return {"drift at rest [m]": 0.0}
    if kind == "slide-stop":
        v0 = float(np.linalg.norm(scene.bodies[_moving(scene)[0]].velocity))
        return {"stopping distance [m]": v0**2 / (2.0 * scene.contact.friction * _g(scene)), "final speed [m/s]": 0.0}
    if kind == "roll":
        v0 = float(np.linalg.norm(scene.bodies[_moving(scene)[0]].velocity))
        return {"rolling speed [m/s]": 5.0 * v0 / 7.0}
    if kind == "cradle":  # equal masses, ε = 1: the first ball's velocity ends in the last one
        ids = _moving(scene)
        v0 = float(scene.bodies[ids[0]].velocity[0])
        return {f"v {scene.bodies[i].name} [m/s]": (v0 if i == ids[-1] else 0.0) for i in ids}
    if kind == "rebound":
        i = _moving(scene)[0]
        return {"velocity after [m/s]": -scene.contact.restitution * float(scene.bodies[i].velocity[0]),
                "tunnelled": 0.0}
    if kind == "edge-pivot":
        from .persistent import box_tilt, pivot_of, slip_time

        tilt0, w, h, g, _, mu = pivot_of(scene)
        slips = slip_time(tilt0, w, h, g, mu)
        if slips is not None and slips <= PIVOT_TIME:
            raise ValueError(f"{scene.name}: the edge slips at {slips:g} s, before the tilt is compared "
                             f"({PIVOT_TIME:g} s)")
        return {f"tilt at {PIVOT_TIME:g} s [rad]": float(box_tilt(PIVOT_TIME, tilt0, w, h, g)),
                f"energy change to {PIVOT_TIME:g} s [J]": 0.0}
    if kind == "over-edge":
        return {"centre off the exact path [m]": 0.0, "energy change [J]": 0.0}
    if kind == "rocking":
        from .persistent import rocking_closed, rocking_of

        E = rocking_closed(*rocking_of(scene), impacts=2)["energies"]
        return {"energy after impact 1 [J]": E[0], "energy after impact 2 [J]": E[1]}
    if kind == "incline-to-flat":
        from .persistent import roll_closed, roll_of

        where = roll_of(scene)
        motion = roll_closed(*where)
        if scene.duration <= motion["t_land"]:
            raise ValueError(f"{scene.name}: the run ends at {scene.duration:g} s, before the ball lands "
                             f"({motion['t_land']:g} s)")
        if max(motion["rolling_friction"], motion["friction_ratio"]) > scene.contact.friction:
            raise ValueError(f"{scene.name}: friction {scene.contact.friction:g} cannot hold the roll "
                             f"({motion['rolling_friction']:g}) or the landing ({motion['friction_ratio']:g})")
        return {"centre off the exact path [m]": 0.0, "landing time [s]": float(motion["t_land"]),
                "speed at the end [m/s]": float(motion["v_after"]),
                "energy lost [J]": float(scene.bodies[0].mass * motion["energy_lost_per_kg"])}
    if kind == "off-slab":  # it slides flat, tips over the end, lands, and rests on a face (ε = 0): h/2 up
        from .persistent import slab_of, slab_tip

        where = slab_of(scene)
        t_ground = slab_tip(*where)["t_ground"]
        if scene.duration <= t_ground:
            raise ValueError(f"{scene.name}: the run ends at {scene.duration:g} s, before the box lands "
                             f"({t_ground:g} s)")
        return {"centre off the exact slide [m]": 0.0, "first landing [s]": t_ground, "largest energy rise [J]": 0.0,
                "height at the end [m]": 0.5 * where[5], "speed at the end [m/s]": 0.0}
    raise ValueError(kind)


def mechanical_energy(scene, traj):
    """T + V per sample, J (V only with the scene's gravity): the one function for a run of a scene, used by the
    report, the sweeps, the plots and the hard cases (``Trajectory.mechanical_energy`` is the formula)."""
    return traj.mechanical_energy(scene.acting_gravity)


def against(traj, best):
    """The largest COM distance (m) and orientation angle (rad) of ``traj`` from ``best`` over all samples.

    A sample whose orientations are bit for bit those of ``best`` (the best run held against itself) is 0 rad:
    the angle of Ra Rbᵀ would be the round-off of that product (~1e-16 rad), not a distance between the two.
    """
    ids = np.flatnonzero(np.isfinite(traj.m))
    x = float(np.max(np.linalg.norm(traj.x[:, ids] - best.x[:, ids], axis=-1)))
    Ra, Rb = traj.R[:, ids], best.R[:, ids]
    same = np.all(Ra == Rb, axis=(-2, -1))
    R = float(np.max(np.where(same, 0.0, rotation_angle_between(Ra, Rb))))
    return x, R


# --- the settings a run actually used -------------------------------------------------------------------------

# The settings of a run shown beside its metrics and stored in baselines, from meta["engine_settings"] (in this
# order; a key missing from the meta, e.g. a contact setting in free flight, is left out).
SHOWN_SETTINGS = {
    "mujoco": ("contact", "cone", "solref", "solimp", "contact_time", "impratio", "solver", "iterations", "tolerance",
               "noslip_iterations", "condim"),
    "pybullet": ("bodies", "restitutionVelocityThreshold", "contactBreakingThreshold", "contactERP", "erp",
                 "frictionERP", "enableConeFriction", "numSolverIterations", "solverResidualThreshold",
                 "useSplitImpulse", "splitImpulsePenetrationThreshold", "collisionMargin", "material (every body)",
                 "linearDamping", "angularDamping", "maxJointVelocity", "sleeping", "collisions"),
}


def run_settings(traj):
    """{name: value} of what made ``traj``: its integrator and, for an engine, the settings of SHOWN_SETTINGS
    from ``meta["engine_settings"]`` (the values the adapter used, defaults and derived ones included); for the
    reference its options and contact switches. Plain JSON values (tuples as lists)."""
    meta = traj.meta
    out = {"integrator": meta.get("integrator")}
    engine = meta.get("engine")
    if engine in SHOWN_SETTINGS:
        given = meta.get("engine_settings", {})
        for key in SHOWN_SETTINGS[engine]:
            if key == "material (every body)" and key in given:  # the two that the scene sets, per body
                out["restitution (each body)"] = given[key]["restitution"]
                out["lateralFriction (each body)"] = given[key]["lateralFriction"]
            elif key in given:
                value = given[key]
                out[key] = list(value) if isinstance(value, tuple) else value
        if engine == "mujoco" and any(given.get("dof_damping") or ()):
            out["dof_damping"] = list(given["dof_damping"])
    else:
        out.update(meta.get("options") or {})
        contact = meta.get("contact")
        if contact:
            out.update({k: contact[k] for k in ("toi", "resting_speed") if k in contact})
    return clean(out)


def _short(value):
    if isinstance(value, float):
        return f"{value + 0.0:.4g}"  # + 0.0: no "-0"
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(_short(v) for v in value) + ")"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} {_short(v)}" for k, v in value.items()) + "}"
    return str(value)


def format_settings(settings, keys=None):
    """``settings`` (``run_settings``) as one compact line, "cone=elliptic, solref=(-9870, -44.4), …" (only
    ``keys`` if given)."""
    keys = [k for k in settings if (keys is None or k in keys) and settings[k] is not None]  # None: not used
    return ", ".join(f"{k}={_short(settings[k])}" for k in keys) or "—"


# --- one scene ----------------------------------------------------------------------------------------------


def compare_task(task):
    """``compare(scene, engines, overrides=overrides)`` for task = (scene, engines, overrides): one task of
    ``parallel.run_tasks`` (module-level, so it can be sent to a worker)."""
    scene, engines, overrides = task
    return compare(scene, engines=engines, overrides=overrides)


def compare(scene, engines=("mujoco", "pybullet"), progress=None, configurations=COMPARED, overrides=None):
    """Run ``scene`` in the reference (its best method, and the method the scene names if it names another) and
    every configuration of ``engines``.

    overrides : {engine: {setting: value}} merged into every configuration of that engine (``--set``); the
                label keeps the configuration's name, so a baseline check compares like with like and flags
                what the setting changed.

    Returns a dict: scene, closed_form (kind or None), expected (closed-form values), best (method), dt and
    duration (the scene's), kinds {metric: reference kind} (``metric_kinds``), energy ("= 0" or "≤ 0"), and
    rows — one per run: label, engine, version, tuning ("out of the box", "tuned", "reference"), dt, duration
    and settings (``run_settings``: what the run used, from its meta), metrics {name: value}, errors {name:
    value − expected} (closed form), "COM vs best [m]", "orientation vs best [rad]", "energy change",
    "penetration [m]", seconds, approximate (list of sentences), and the trajectory itself under "traj" (not
    serialised).
    """
    from . import engines as adapters

    say = progress or (lambda message: None)
    kind = CLOSED_FORMS.get(scene.name)
    exp = expected(scene, kind) if kind else {}
    runs = []
    method, options = best_method(scene)
    say(f"{scene.name}: reference {method}")
    start = time.perf_counter()
    best, method = _run_reference(scene, method, options)
    runs.append(("reference " + method, "reference", best, time.perf_counter() - start, "reference"))
    own = scene.integrator  # the method the scene names, if it names one
    if own and own != method:
        say(f"{scene.name}: reference {own}")
        start = time.perf_counter()
        runs.append((f"reference {own}", "reference", adapters.run(scene, "reference", integrator=own),
                     time.perf_counter() - start, "reference"))
    for config in configurations:
        if config.engine not in engines or not config.applies(scene):
            continue
        extra = (overrides or {}).get(config.engine)
        if extra:
            config = Configuration(config.label, config.engine, {**config.options, "settings": {
                **config.options.get("settings", {}), **extra}}, config.contact_only, config.friction_only,
                "tuned")  # a --set override is a tuning, whatever the configuration was
        say(f"{scene.name}: {config.label}")
        start = time.perf_counter()
        traj = adapters.run(scene, config.engine, **config.options)
        runs.append((config.label, config.engine, traj, time.perf_counter() - start, config.tuning))
    rows = []
    for label, engine, traj, seconds, tuning in runs:
        E = mechanical_energy(scene, traj)
        metrics = MEASURES[kind](scene, traj) if kind else {}
        x_err, R_err = against(traj, best)
        metrics.update({"COM vs best [m]": x_err, "orientation vs best [rad]": R_err,
                        "energy change [J]": float(E[-1] - E[0])})
        contact = traj.meta.get("engine_contact")
        if contact is not None:
            metrics["penetration [m]"] = float(contact["max_penetration"])
        rows.append({
            "label": label, "engine": engine, "overrides": dict((overrides or {}).get(engine, {})),
            "version": traj.meta.get("engine_version") or traj.meta.get("versions", {}).get("reference"),
            "tuning": tuning, "dt": traj.meta.get("dt"), "duration": traj.meta.get("duration"),
            "settings": run_settings(traj), "metrics": metrics,
            "errors": {k: metrics[k] - v for k, v in exp.items() if k in metrics},
            "seconds": seconds, "approximate": list(traj.meta.get("approximate", [])), "traj": traj,
        })
    names = list(dict.fromkeys(k for row in rows for k in row["metrics"]))
    return {"scene": scene.name, "closed_form": kind, "expected": exp, "best": f"reference {method}",
            "contact": "contact" in scene.effects, "overrides": overrides or {}, "dt": scene.dt,
            "duration": scene.duration, "kinds": metric_kinds(scene, names, f"reference {method}"),
            "energy": energy_expectation(scene), "rows": rows}


def clean(value):
    """``value`` with every NaN replaced by None, recursively (strict JSON has no NaN: null is "not measured")."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    return value


def serialisable(result):
    """``result`` without the trajectories, NaN as None (for strict JSON)."""
    return clean({**{k: v for k, v in result.items() if k != "rows"},
                  "rows": [{k: v for k, v in row.items() if k != "traj"} for row in result["rows"]]})


# --- tables ----------------------------------------------------------------------------------------------------


def _cell(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value:.3e}" if abs(value) < 1e-3 or abs(value) >= 1e4 else f"{value:.6g}"


YES_NO = ("tunnelled",)  # metrics that are 0 or 1


def _yes_no(value):
    return "—" if value is None or value != value else ("yes" if value else "no")


def display_label(row):
    """The configuration's label, with any --set override it ran with (the baseline key stays the label)."""
    extra = row.get("overrides") or {}
    return row["label"] + ("".join(f" {k}={v}" for k, v in extra.items()) if extra else "")


def _kind(result, metric):
    return result.get("kinds", {}).get(metric, CLOSED)


def column_header(result, metric):
    """The header of ``metric``'s column: "NAME error" for a closed-form quantity with a nonzero expected value,
    else NAME (the value itself: an expected 0, or our law's answer, which is no error), tagged with its
    reference kind, e.g. "bottom apex 1 [m] error [closed form]", "v ball5 [m/s] [our law]"."""
    kind = _kind(result, metric)
    shows_error = metric in result["expected"] and result["expected"][metric] and kind == CLOSED
    return f"{metric}{' error' if shows_error else ''} [{KIND_TAGS[kind]}]"


def table_rows(result, versions=False, verdicts=None, settings=None):
    """(headers, rows) of ``result``: per configuration the closed-form errors (or the metric where the
    expected value is 0, or where the value is our law's rather than a closed form), the distances from the
    reference's best, energy change, penetration, seconds, each header tagged with its reference kind
    (``column_header``); an approximating configuration is marked with "≈".

    versions : a column with each row's engine version (the reference's package version for its rows)
    verdicts : {configuration label: verdict} (``baseline_verdicts``): a last column with each row's verdict
    settings : a column with each row's settings (``format_settings``): None (no column), "all", or
               {configuration label: the setting names to show}
    """
    closed = list(result["expected"])
    extra = ["COM vs best [m]", "orientation vs best [rad]", "energy change [J]", "penetration [m]"]
    headers = ["configuration"] + (["version"] if versions else []) + \
        [column_header(result, k) for k in closed + extra] + ["wall [s]"]
    if settings is not None:
        headers.append("settings")
    if verdicts is not None:
        headers.append("baseline")
    rows = []
    for row in result["rows"]:
        m, e = row["metrics"], row["errors"]
        cells = [display_label(row) + (" ≈" if row["approximate"] else "")]
        if versions:
            cells.append(f"{row['engine']} {row['version']}")
        cells += [_yes_no(m.get(k)) if k in YES_NO else
                  _cell(e.get(k)) if result["expected"][k] and _kind(result, k) == CLOSED else _cell(m.get(k))
                  for k in closed]
        cells += [_cell(m["COM vs best [m]"]), _cell(m["orientation vs best [rad]"]), _cell(m["energy change [J]"]),
                  _cell(m.get("penetration [m]")), f"{row['seconds']:.2f}"]
        if settings is not None:
            keys = None if settings == "all" else settings.get(row["label"], ())
            cells.append(format_settings(row.get("settings") or {}, keys))
        if verdicts is not None:
            cells.append(verdicts.get(row["label"], "—"))
        rows.append(cells)
    return headers, rows


def _seconds(value):
    return "—" if value is None else (f"{value * 1e3:g} ms" if value < 1.0 else f"{value:g} s")


def step_line(result):
    """ "dt = 1 ms, duration = 4 s" of the comparison, and any row that ran with another dt or duration."""
    rows = result["rows"]
    dt, duration = result.get("dt"), result.get("duration")
    other = [f"{display_label(r)}: dt = {_seconds(r.get('dt'))}, duration = {_seconds(r.get('duration'))}"
             for r in rows if (r.get("dt"), r.get("duration")) != (dt, duration)]
    return (f"dt = {_seconds(dt)}, duration = {_seconds(duration)} (every row"
            + (f" but {'; '.join(other)})" if other else ")"))


def reference_lines(result):
    """What the table is held against, one line per reference kind: the closed-form values, our law's values
    (one of several), and which columns are which kind (so "error" and "off" belong to closed forms only)."""
    kinds = result.get("kinds", {})
    exp = result["expected"]
    lines = []
    closed = [k for k in exp if kinds.get(k, CLOSED) == CLOSED]
    law = [k for k in exp if kinds.get(k) == LAW]
    if closed:
        lines.append(f"{CLOSED}: " + ", ".join(f"{k} = {_cell(exp[k])}" for k in closed))
    if law:
        lines.append(f"{LAW}: " + ", ".join(f"{k} = {_cell(exp[k])}" for k in law)
                     + " (the reference's answer where the mechanics leaves a choice: an engine's differs, it is "
                       "not off)")
    if not exp:
        lines.append("no closed-form quantity: the columns are distances from " + result["best"])
    by_kind = {}
    for k in [*exp, *CONTACT_METRICS]:
        if k in kinds:
            by_kind.setdefault(kinds[k], []).append(k)
    lines += [note for metric, note in METRIC_NOTES.items() if metric in exp]
    energy = result.get("energy")
    lines.append("reference kind of each column — " + "; ".join(
        f"{kind}: " + ", ".join(k + (f" ({energy})" if k == "energy change [J]" and energy else "")
                                 for k in names)
        for kind, names in by_kind.items()) + f"; distances are from {result['best']}")
    return lines


# What the "wall [s]" column is: ``compare`` times each configuration once (a comparison is about the physics; the
# work-precision sweep times engines properly, as minima of repeats with their spread).
WALL_NOTE = ("wall [s]: one run of each configuration (scene translation and engine compilation included), not a "
             "minimum of repeats: its order of magnitude, no more")


def format_table(result, verdicts=None):
    """Plain text: the scene, dt and duration, what it is held against (each column's reference kind), one line
    per configuration with its engine's version, each configuration's settings (from its run's meta), the
    approximations, and a footer on the baseline: with ``verdicts`` ({label: verdict}, from
    ``baseline_verdicts``) each row's is in the last column and the footer sums them up; without, the footer
    says that no baseline was checked (so a zero exit status says only that every run finished)."""
    headers, rows = table_rows(result, versions=True, verdicts=verdicts)
    widths = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(headers)]
    if result["expected"]:
        against_what = "against closed forms" if all(
            _kind(result, k) == CLOSED for k in result["expected"]) else "against our law (one of several)"
    elif result["best"] == "reference exact" and not result.get("contact"):
        against_what = "against the exact motion (the closed-form flow, reference exact)"
    else:
        against_what = "no closed form: against " + result["best"]
    lines = [f"{result['scene']} — {against_what}", step_line(result), *reference_lines(result),
             "  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip()]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.append("settings (what each run used, from its meta):")
    lines += [f"  {display_label(r)} ({r.get('tuning', 'tuned')}): {format_settings(r.get('settings') or {})}"
              for r in result["rows"]]
    lines.append(WALL_NOTE)
    lines += approximation_notes(result)
    lines.append(baseline_footer(verdicts))
    return "\n".join(lines)


def baseline_footer(verdicts):
    """The table's last line: what the baseline check said of its rows, or that there was none."""
    if verdicts is None:
        return ("baseline: not checked (--check-baseline holds every engine row against the stored baseline of "
                "its version and exits 1 if a metric moved)")
    said = [v for v in verdicts.values() if v != REFERENCE_VERDICT]
    failed = [v for v in said if not v.startswith(PASS)]
    if not said:
        return "baseline: no engine rows to check (the reference is held to its closed forms by the tests)"
    return (f"baseline: {len(said) - len(failed)} of {len(said)} engine rows pass"
            + (f", {len(failed)} do not" if failed else "")
            + f" (within {BASELINE_RTOL:g} relative + {BASELINE_ATOL:g} absolute; the reference rows are not "
              "baselined)")


def approximation_notes(result):
    """One line per distinct reason a configuration is approximate, naming the configurations it applies to."""
    by_reason = {}
    for row in result["rows"]:
        for reason in row["approximate"]:
            by_reason.setdefault(reason, []).append(display_label(row))
    return [f"≈ {', '.join(labels)}: {reason}" for reason, labels in by_reason.items()]


# --- baselines ----------------------------------------------------------------------------------------------------


def _baseline_path(directory, engine, version):
    return os.path.join(directory, f"{engine}-{version}.json")


BASELINE_FORMAT = 2  # 2: "runs" holds each row's dt, duration and settings beside "scenes" (its metrics); 1: metrics only


def save_baseline(results, directory):
    """Write every engine row's metrics of ``results`` to ``directory/<engine>-<version>.json``; returns the paths.

    The file maps scene → configuration label → metric → value ("scenes"), and scene → configuration label →
    {dt, duration, settings} ("runs": what the run used, ``run_settings``), with the versions that made it and
    where and when ("made": the commit, the date and the machine, ``validation.provenance``).
    Scenes this run did not touch are kept from the file already there.
    """
    import datetime

    from reference.simulate import package_versions

    from .provenance import commit, machine

    # where and when the figures were made (as a report's header says), so that a baseline pairs with a report
    made = {"commit": commit(), "date": datetime.date.today().isoformat(), "machine": machine()}
    per_engine = {}
    for result in results:
        for row in result["rows"]:
            if row["engine"] == "reference":
                continue
            key = (row["engine"], row["version"])
            metrics, runs = per_engine.setdefault(key, ({}, {}))
            metrics.setdefault(result["scene"], {})[row["label"]] = clean(row["metrics"])
            runs.setdefault(result["scene"], {})[row["label"]] = clean(
                {"dt": row.get("dt"), "duration": row.get("duration"), "settings": row.get("settings") or {}})
    paths = []
    for (engine, version), (scenes, runs) in sorted(per_engine.items()):
        path = _baseline_path(directory, engine, version)
        doc = {"engine": engine, "version": version, "format": BASELINE_FORMAT, "versions": package_versions(),
               "made": made, "tolerance": {"rtol": BASELINE_RTOL, "atol": BASELINE_ATOL}, "scenes": scenes,
               "runs": runs}
        if os.path.exists(path):  # keep the scenes this run did not touch
            with open(path, encoding="utf-8") as f:
                old = json.load(f)
            doc["scenes"] = {**old.get("scenes", {}), **scenes}
            doc["runs"] = {**old.get("runs", {}), **runs}
        write_whole(path, json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + "\n")
        paths.append(path)
    return paths


def _version_key(version):
    return tuple(int(p) if p.isdigit() else 0 for p in str(version).replace("-", ".").split("."))


def nearest_baseline(directory, engine, version):
    """(path, stored version, exact?) of the baseline for ``engine`` at ``version``, or the nearest stored
    version if that one is missing; (None, None, False) if there is none for the engine."""
    exact = _baseline_path(directory, engine, version)
    if os.path.exists(exact):
        return exact, version, True
    if not os.path.isdir(directory):
        return None, None, False
    stored = [f[len(engine) + 1 : -5] for f in os.listdir(directory)
              if f.startswith(engine + "-") and f.endswith(".json")]
    if not stored:
        return None, None, False
    target = _version_key(version)
    near = min(stored, key=lambda v: (sum(abs(a - b) * 1000.0 ** -k for k, (a, b) in
                                          enumerate(zip(_version_key(v) + (0,) * 4, target + (0,) * 4)))))
    return _baseline_path(directory, engine, near), near, False


def moved(old, new, rtol=BASELINE_RTOL, atol=BASELINE_ATOL):
    """Has a metric moved beyond the tolerance? (None or NaN — not measured — against the same has not;
    against a number it has.)"""
    if old is None or new is None:
        return old is not new
    if math.isnan(old) or math.isnan(new):
        return math.isnan(old) != math.isnan(new)
    return abs(new - old) > rtol * abs(old) + atol


PASS = "pass"
REFERENCE_VERDICT = "—"  # the reference's rows are not baselined (its tests hold it to the closed forms)
NOT_RECORDED = "settings not recorded"  # a baseline older than BASELINE_FORMAT 2, or a row saved without them

# One difference from the baseline. kind: "metric" (a metric moved beyond tolerance, appeared or disappeared),
# "setting" (the run used another dt, duration or setting than the stored one: metric = its name), "missing"
# (the configuration is not in the baseline).
Change = namedtuple("Change", "engine version scene configuration metric old new kind", defaults=("metric",))


def same_setting(old, new):
    """Is a setting unchanged? Numbers within the baseline tolerance (a derived value such as solref may differ in
    its last bit on another machine), lists and dicts item by item, anything else equal."""
    if isinstance(old, bool) or isinstance(new, bool):
        return old == new
    if isinstance(old, (int, float)) and isinstance(new, (int, float)):
        return not moved(float(old), float(new))
    if isinstance(old, (list, tuple)) and isinstance(new, (list, tuple)):
        return len(old) == len(new) and all(same_setting(a, b) for a, b in zip(old, new))
    if isinstance(old, dict) and isinstance(new, dict):
        return set(old) == set(new) and all(same_setting(old[k], new[k]) for k in old)
    return old == new


def setting_changes(stored, row):
    """[(name, old, new)] of every dt, duration and setting of ``row`` that differs from ``stored`` (a baseline's
    {dt, duration, settings})."""
    old = {"dt": stored.get("dt"), "duration": stored.get("duration"), **(stored.get("settings") or {})}
    new = clean({"dt": row.get("dt"), "duration": row.get("duration"), **(row.get("settings") or {})})
    return [(k, old.get(k), new.get(k)) for k in dict.fromkeys([*old, *new]) if not same_setting(old.get(k), new.get(k))]


def _load_baseline(cache, directory, engine, version):
    """(doc, stored version, exact?) of the baseline for engine and version, or None; cached by (engine, version)."""
    key = (engine, version)
    if key not in cache:
        path, stored, exact = nearest_baseline(directory, engine, version)
        if path is None:
            cache[key] = None
        else:
            with open(path, encoding="utf-8") as f:
                cache[key] = (json.load(f), stored, exact)
    return cache[key]


def _stored_run(doc, scene, label):
    """The stored {dt, duration, settings} of a configuration, or None (not recorded)."""
    return doc.get("runs", {}).get(scene, {}).get(label)


def baseline_verdicts(results, changes, directory):
    """{scene: {configuration label: verdict}} for ``check_baseline``'s ``changes``: "pass", "pass vs V" (the
    nearest stored version V stood in for the engine's own), "moved: N metrics", "settings changed: NAMES" (with
    "; N metrics moved with them" — a changed setting, not a metric regression), "not in the baseline", "no
    baseline" (none stored for the engine: the check fails), or "—" for the reference's rows; "(settings not
    recorded)" is added where the baseline predates stored settings."""
    out, cache = {}, {}
    for result in results:
        verdicts = out.setdefault(result["scene"], {})
        for row in result["rows"]:
            if row["engine"] == "reference":
                verdicts[row["label"]] = REFERENCE_VERDICT
                continue
            loaded = _load_baseline(cache, directory, row["engine"], row["version"])
            if loaded is None:
                verdicts[row["label"]] = "no baseline"
                continue
            doc, stored, exact = loaded
            mine = [Change(*c) for c in changes
                    if tuple(c[:4]) == (row["engine"], row["version"], result["scene"], row["label"])]
            vs = "" if exact else f" vs {stored}"
            missing = [c for c in mine if c.kind == "missing"]
            settings = [c.metric for c in mine if c.kind == "setting"]
            metrics = [c for c in mine if c.kind == "metric"]
            unrecorded = "" if missing or _stored_run(doc, result["scene"], row["label"]) else f" ({NOT_RECORDED})"
            n = len(metrics)
            if missing:
                verdict = "not in the baseline"
            elif settings:
                verdict = f"settings changed: {', '.join(settings)}" + (
                    f"; {n} metric{'s' if n > 1 else ''} moved with them" if n else "")
            elif metrics:
                verdict = f"moved: {n} metric{'s' if n > 1 else ''}"
            else:
                verdict = PASS
            verdicts[row["label"]] = verdict + vs + unrecorded
    return out


def check_baseline(results, directory):
    """Every engine row of ``results`` against the stored baselines: its dt, duration and settings, then its metrics.

    Returns (changes, notes): changes = [Change(engine, version, scene, configuration, metric, old, new, kind)]
    — kind "setting" for each dt, duration or setting that differs from the stored one (reported as a changed
    setting: the metrics it moved follow as kind "metric"), "metric" for each metric that moved beyond
    BASELINE_RTOL·|old| + BASELINE_ATOL, appeared or disappeared, "missing" for a configuration the baseline
    does not have; notes = sentences about which baseline each engine was compared with (the nearest stored
    version if its own is missing) and which baselines do not record settings.
    """
    changes, notes, cache, unrecorded = [], [], {}, set()
    for result in results:
        for row in result["rows"]:
            if row["engine"] == "reference":
                continue
            key = (row["engine"], row["version"])
            first = key not in cache
            loaded = _load_baseline(cache, directory, *key)
            if first and loaded is None:
                notes.append(f"{key[0]} {key[1]}: no baseline stored in {directory}")
            if loaded is None:
                continue
            doc, stored, exact = loaded
            if first and not exact:
                notes.append(f"{key[0]} {key[1]}: no baseline for this version; compared with the nearest "
                             f"stored one, {key[0]} {stored}")
            old_metrics = doc["scenes"].get(result["scene"], {}).get(row["label"])
            if old_metrics is None:
                changes.append(Change(*key, result["scene"], row["label"], "(not in the baseline)", None, None,
                                      "missing"))
                continue
            run = _stored_run(doc, result["scene"], row["label"])
            if run is None:
                unrecorded.add((key[0], stored))
            else:
                changes += [Change(*key, result["scene"], row["label"], name, old, new, "setting")
                            for name, old, new in setting_changes(run, row)]
            new_metrics = clean(row["metrics"])
            for metric in sorted(set(old_metrics) | set(new_metrics)):
                old, new = old_metrics.get(metric), new_metrics.get(metric)
                if moved(old, new):
                    changes.append(Change(*key, result["scene"], row["label"], metric, old, new))
    notes += [f"{engine} {version}: {NOT_RECORDED} in its baseline for some configurations (an older baseline "
              "file): only their metrics were compared" for engine, version in sorted(unrecorded)]
    return changes, notes
