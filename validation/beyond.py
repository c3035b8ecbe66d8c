"""Beyond the slide: each mechanism of the contact step that the lecture does not have, on a scene where it
acts, run with it on and off — what it buys (the failure that appears without it) and what it costs (wall
time, on against off). ``rigid bench --only switches`` prints the table; docs/contact.md, "Beyond the slide",
quotes it; tests/test_switches.py asserts the failures on the same scenes.

The switches are ``reference.scene.CONTACT_SWITCHES``, keys of [contact], all true by default.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

__all__ = ["pivoting_box", "rocking_box", "short_slide", "spinning_stack", "falling_ball", "sphere_column", "CASES", "switched_off",
           "measure", "format_switches"]

GROUND = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}


def _scene(data):
    from reference.scene import scene_from_dict

    return scene_from_dict(data)


# The mechanisms the scenes below show (hold band, hysteresis, closing gaps, rocking, lift-out, the speed floor)
# are the velocity level's: impulses held over a step, whose drift they undo. At the acceleration level the
# held contacts and their modes are fixed between events and the projection closes the drift, so these
# failures do not appear there; the scenes hold their contacts at the velocity level by name ([contact]
# persistent), whatever the default.
VELOCITY_LEVEL = "velocity"


def pivoting_box():
    """A tall box set tipping about its bottom edge on rough ground (μ = 1, ε = 0), 0.1 s: held, its edge
    never leaves the ground."""
    return _scene({
        "name": "pivoting-box", "duration": 0.1, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.0, "friction": 1.0, "persistent": VELOCITY_LEVEL},
        "bodies": [
            {"name": "box", "shape": "box", "size": [0.1, 0.1, 0.4], "mass": 1.0, "position": [0.0, 0.0, 0.2],
             # tipping about the edge x = 0.05, z = 0: ω about y, v = ω × (x − edge)
             "angular_velocity": [0.0, 1.5, 0.0], "velocity": [0.3, 0.0, 0.075]},
            GROUND]})


def rocking_box():
    """A 0.2 × 0.2 × 0.1 m box standing on one bottom edge, tilted by 10° about y, on rough ground (μ = 1,
    ε = 0), 0.1 s: it rocks down about that edge and its other bottom edge lands at about 0.08 s."""
    tilt = np.radians(10.0)
    R = np.array([[np.cos(tilt), 0.0, np.sin(tilt)], [0.0, 1.0, 0.0], [-np.sin(tilt), 0.0, np.cos(tilt)]])
    x = -(R @ np.array([0.1, 0.0, -0.05]))  # the edge x = +0.1, z = −0.05 of the box on the ground
    return _scene({
        "name": "rocking-box", "duration": 0.1, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.0, "friction": 1.0, "persistent": VELOCITY_LEVEL},
        "bodies": [{"name": "box", "shape": "box", "size": [0.2, 0.2, 0.1], "mass": 1.0, "position": x.tolist(),
                    "orientation": [float(np.cos(tilt / 2)), 0.0, float(np.sin(tilt / 2)), 0.0]}, GROUND]})


SLIDE_V0, SLIDE_MU, SLIDE_G = 0.1, 0.4, 9.81  # m/s, 1, m/s²: the slide stops at v0/(μ g) = 25.484 ms


def short_slide():
    """A box pushed at 0.1 m/s over flat ground with μ = 0.4, 0.04 s: it stops at v0/(μ|g|) = 25.484 ms."""
    return _scene({
        "name": "short-slide", "duration": 0.04, "dt": 1e-3, "effects": ["gravity", "contact", "friction"],
        "gravity": [0.0, 0.0, -SLIDE_G], "contact": {"restitution": 0.0, "friction": SLIDE_MU},
        "bodies": [{"name": "box", "shape": "box", "size": [0.2, 0.2, 0.1], "mass": 1.0,
                    "position": [0.0, 0.0, 0.05], "velocity": [SLIDE_V0, 0.0, 0.0]}, GROUND]})


def spinning_stack():
    """Two boxes stacked in free space, turning together about their common vertical axis and drifting,
    0.1 s: a rigid motion of the pair, v_rel = 0 at the interface in exact arithmetic (~1e-17 m/s in floating
    point), and without gravity a resting speed of 0."""
    turn = [float(np.cos(0.35)), 0.0, 0.0, float(np.sin(0.35))]
    box = {"shape": "box", "size": [0.3, 0.2, 0.1], "orientation": turn, "velocity": [0.07, 0.1, 0.3],
           "angular_velocity": [0.0, 0.0, 3.0]}
    return _scene({
        "name": "spinning-stack", "duration": 0.1, "dt": 1e-3, "effects": ["contact"],
        "contact": {"restitution": 0.5, "persistent": VELOCITY_LEVEL},
        "bodies": [{"name": "a", **box, "mass": 0.3, "position": [0.0, 0.0, 0.0]},
                   {"name": "b", **box, "mass": 0.7, "position": [0.0, 0.0, 0.1]}]})


def falling_ball():
    """A ball dropped from 0.4 m above the ground (ε = 0.5), 0.3 s: apart for its first 0.29 s."""
    return _scene({
        "name": "falling-ball", "duration": 0.3, "dt": 1e-3, "effects": ["gravity", "contact"],
        "gravity": [0.0, 0.0, -9.81], "contact": {"restitution": 0.5},
        "bodies": [{"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0.0, 0.0, 0.5]},
                   GROUND]})


def sphere_column():
    """Four spheres wedged in a column between two walls (``validation.piles.column``), held at the acceleration
    level, 0.2 s at dt = 1e-2: between events the integrator follows g̈ = 0 only to its order."""
    from . import piles

    scene = piles.column(4, duration=0.2)
    return scene.replace(contact=dataclasses.replace(scene.contact, persistent="acceleration"))


def _builtin(name):
    def make():
        from . import builtin

        return builtin.load(name)
    make.__name__ = name
    return make


# switch → (the scene where it acts, what to look at without it). The switches that the friction solve reads
# (redistribute, gauss_seidel) act on the yawed incline near its limit and the pushed box of
# tests/test_switches.py at the solver; here on the built-in scenes where they cost time.
CASES = {
    "speed_floor": (spinning_stack, "round-off speeds become impacts until the step gives up"),
    "look_ahead": (falling_ball, "nothing but time: the broad phase runs every step"),
    "hold_band": (pivoting_box, "the pivot's edge flies and lands every step"),
    "hysteresis": (pivoting_box, "the pivot's edge flies and lands every step"),
    "close_gaps": (pivoting_box, "the pivot's gap adds up until the edge flies"),
    "stop_in_step": (short_slide, "no stop event: the slide is seen stopped only at a step's end"),
    "rocking": (rocking_box, "the next edge lands at the step's end, sunk in, and is lifted out"),
    "lift_out": (rocking_box, "(with rocking off) an edge that sank in stays sunk"),
    "project": (sphere_column, "the held spheres sink into the walls by the integrator's drift"),
    "slide": (_builtin("box-off-slab"), "the slide over the slab's edge is the velocity level's sub-step: first "
                                        "order (under rk4 its first landing 0.44 dt late, against 1.8e-10 s)"),
    "redistribute": (_builtin("incline-stick"), "the same motion; modes settle through more rounds or the fallback"),
    "gauss_seidel": (_builtin("box-tipping"), "modes that cycle are an error"),
}
# A switch whose failure shows only with another mechanism off too: lift_out undoes what rocking prevents.
ALSO_OFF = {"lift_out": ("rocking",)}
INTEGRATOR = "symplectic_euler"


def switched_off(scene, *names):
    """The scene with the mechanisms ``names`` switched off (``ContactSpec.off``)."""
    return scene.replace(contact=dataclasses.replace(scene.contact, off=frozenset(names)))


def _run(scene):
    import reference as rb

    start = time.perf_counter()
    try:
        traj = rb.simulate(scene, integrator=INTEGRATOR)
    except Exception as err:  # the failure the mechanism exists for may be an error
        return time.perf_counter() - start, None, f"{type(err).__name__}: {str(err).split(' (')[0]}"
    return time.perf_counter() - start, traj, ""


def _summary(traj):
    c = traj.meta["contact"]
    return (f"{c['impacts']} impacts, {c['substeps']} cut steps, {c['stick_events']} stops, "
            f"{c['position_corrections']} lifts")


def measure(repeats=3, progress=None):
    """For each switch: its scene run on (as the other switches of ALSO_OFF leave it) and off, the minimum wall
    time of ``repeats`` interleaved runs of each, and what each run did. -> list of dicts."""
    rows = []
    for name, (make, failure) in CASES.items():
        if progress:
            progress(f"switch {name} on {make.__name__}")
        base = switched_off(make(), *ALSO_OFF.get(name, ()))
        off = switched_off(base, name, *ALSO_OFF.get(name, ()))
        best = {"on": np.inf, "off": np.inf}
        seen = {}
        for _ in range(repeats):
            for key, scene in (("on", base), ("off", off)):
                seconds, traj, error = _run(scene)
                best[key] = min(best[key], seconds)
                seen[key] = error or _summary(traj)
        rows.append({"switch": name, "scene": make.__name__.replace("_", "-"), "also_off": list(ALSO_OFF.get(name, ())),
                     "seconds_on": best["on"], "seconds_off": best["off"], "cost": best["on"] / best["off"],
                     "on": seen["on"], "off": seen["off"], "without_it": failure})
    return rows


def format_switches(rows):
    lines = [f"beyond the slide: each switch on its scene, {INTEGRATOR}, on against off (min of repeats)",
             f"{'switch':<14}{'scene':<16}{'on s':>8}{'off s':>8}{'on/off':>8}  on → off"]
    for r in rows:
        lines.append(f"{r['switch']:<14}{r['scene']:<16}{r['seconds_on']:>8.3f}{r['seconds_off']:>8.3f}"
                     f"{r['cost']:>7.2f}×  {r['on']} → {r['off']}")
    return "\n".join(lines)
