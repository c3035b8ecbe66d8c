"""``rigid bench``: what a step costs, per integrator, for one body and for many at once, beside MuJoCo.

The reference integrators are vectorised over bodies: a step of N bodies is one set of numpy calls on
(N, 3) and (N, 3, 3) arrays. For small N the cost is numpy's per-call overhead, so the time per body falls
as N grows; the benchmark prints both and their ratio. Wall-clock figures belong here, never in tests.

* ``bench``: µs per step of every fixed-step integrator, 1 and 64 tumbling bodies (no forces).
* ``free_growth``: µs per step for N = 1 … 10000 free boxes under gravity, every fixed-step integrator and
  MuJoCo's ``mj_step`` (in C: one ``mj_step(m, d, nstep)`` per timed run) on the same bodies in the same run
  (rounds interleaved, so a slow spell of the machine hits both), the ratio to ``mj_step`` and the fitted exponent
  of cost in N.
* ``simulate_path``: the user's path beside that bare step: ``simulate`` on 1000 free boxes (500 steps), split
  into its set-up and its loop (``integrators.march``, the recorded samples, the checks), and over ``mj_step``.
* ``resting_growth``: the same for N spheres resting on a plane (contact declared), per body-step, beside MuJoCo
  tuned ("mujoco euler": the adapter's contact) and out of the box ("mujoco defaults"); the exponent is that of
  the whole step's cost, as in ``free_growth``.
* ``contact_overhead``: what declaring "contact" costs while every body is apart.
* ``contact_scale``: piles of 4 … 72 boxes, a tower of 10 cubes, a row of 100 boxes and mixed spheres and
  boxes (``validation.piles``), ours (each run bounded in wall time, in a child process) beside MuJoCo and
  pybullet: wall per simulated second, the ratio, the growth in N, depth, energy rise, the slowest step.
* ``persistent_costs``: what ``[contact] persistent = "acceleration"`` costs beside the default "velocity" and
  beside MuJoCo and pybullet, on the box pivoting on its edge and the ball round a block's edge
  (``validation.persistent``), with each run's error against the independent answer.
* the accuracy race is ``validation.race``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from reference.bodies import Model, box_inertia
from reference.dynamics import System
from reference.integrators import INTEGRATORS, integrate
from reference.state import State

from . import piles
from .engines.mujoco_adapter import MUJOCO_DEFAULT_INTEGRATOR, MUJOCO_DEFAULTS
from .timing import LONG_RUN, interleaved_min, interleaved_runs, timed_min

BODY_COUNTS = (1, 64)
GROWTH_COUNTS = (1, 10, 100, 1000, 10000)
RESTING_COUNTS = (10, 100, 1000)
GROWTH_REPEATS = 3  # interleaved rounds; each point is its minimum (timing noise only ever adds)
STEP_BUDGET = 2e5  # body-steps per timed run: steps = STEP_BUDGET / N, within [MIN_STEPS, MAX_STEPS]
MIN_STEPS, MAX_STEPS = 10, 1000
RESTING_BUDGET = 2e4  # body-steps per timed run with resting contact


def tumbling_bodies(n, seed=0):
    """n boxes of random edges and orientations, tumbling at |ω| ≈ 5 rad/s: (System, State)."""
    from scipy.spatial.transform import Rotation

    gen = np.random.default_rng(seed)
    J0 = [box_inertia(1.0, gen.uniform(0.1, 0.8, 3)) for _ in range(n)]
    model = Model.from_bodies([f"b{i}" for i in range(n)], [1.0] * n, J0)
    R = Rotation.random(n, random_state=seed).as_matrix()
    w = gen.normal(size=(n, 3)) * 3.0
    L = np.einsum("nij,nj->ni", R @ model.J0 @ np.swapaxes(R, 1, 2), w)
    return System(model), State(x=np.zeros((n, 3)), R=R, p=np.zeros((n, 3)), L=L)


def bench(steps=2000, dt=1e-3, counts=BODY_COUNTS, progress=None, repeats=GROWTH_REPEATS):
    """µs per step for every fixed-step integrator at each body count (``timing.timed_min``: the minimum of
    ``repeats`` runs after a warm-up); rows of dicts."""
    rows = []
    for name, method in INTEGRATORS.items():
        if not method.fixed_step:
            continue
        row = {"integrator": name, "order": method.order, "steps": steps, "repeats": repeats}
        for n in counts:
            if progress:
                progress(f"{name}, {n} bodies")
            system, s0 = tumbling_bodies(n)
            t_out = np.array([0.0, steps * dt])
            _, seconds = timed_min(lambda: integrate(method, system, s0, t_out, dt), repeats)
            row[f"us_per_step_{n}"] = seconds / steps * 1e6
        row["us_per_body_step_ratio"] = (row[f"us_per_step_{counts[0]}"] / counts[0]) / (
            row[f"us_per_step_{counts[-1]}"] / counts[-1])
        rows.append(row)
    return rows


def format_table(rows, counts=BODY_COUNTS):
    head = f"{'integrator':<18}{'order':>6}" + "".join(f"{f'µs/step, N={n}':>18}" for n in counts)
    head += f"{'µs/body-step ratio':>22}"
    lines = [head]
    for r in rows:
        line = f"{r['integrator']:<18}{r['order']:>6}" + "".join(f"{r[f'us_per_step_{n}']:>18.1f}" for n in counts)
        lines.append(line + f"{r['us_per_body_step_ratio']:>21.1f}×")
    lines.append(f"(ratio: time per body and step at N={counts[0]} over N={counts[-1]}: what vectorising "
                 "over bodies saves)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# What declaring "contact" costs while every body is apart
# --------------------------------------------------------------------------------------------------

CONTACT_INTEGRATORS = ("rk4", "splitting")
CONTACT_REPEATS = 3  # the minimum of a few repeats, after a warm-up: timing noise only ever adds


def apart_scene(n, contact, dt=1e-3):
    """n bodies (spheres and boxes alternating, tumbling) 10 m apart on a grid, falling from 1000 m above a
    ground plane, under gravity: with ``contact`` they may collide but never come close within the run."""
    from reference.scene import scene_from_dict

    bodies = []
    for k in range(n):
        shape = {"shape": "box", "size": [0.3, 0.2, 0.4]} if k % 2 else {"shape": "sphere", "radius": 0.2}
        bodies.append({"name": f"b{k}", **shape, "mass": 1.0, "position": [10.0 * (k % 8), 10.0 * (k // 8), 1000.0],
                       "angular_velocity": [0.3, 1.0, 2.0]})
    bodies.append({"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]})
    data = {"name": f"apart-{n}", "duration": 1.0, "dt": dt, "effects": ["gravity"] + (["contact"] if contact else []),
            "bodies": bodies}
    if contact:
        data["contact"] = {"restitution": 0.5}
    return scene_from_dict(data)


def contact_overhead(steps=2000, dt=1e-3, counts=BODY_COUNTS, progress=None):
    """µs per step of the same scene without and with "contact" declared, all bodies apart; rows of dicts
    with the ratio and the narrow-phase calls of the contact run (0: only the broad phase ran)."""
    import reference as rb

    rows = []
    for name in CONTACT_INTEGRATORS:
        for n in counts:
            if progress:
                progress(f"contact overhead, {name}, {n} bodies")
            row = {"integrator": name, "bodies": n, "steps": steps}
            for contact in (False, True):
                scene = apart_scene(n, contact, dt)
                traj = rb.simulate(scene, integrator=name, duration=10 * dt)  # warm-up
                best = np.inf
                for _ in range(CONTACT_REPEATS):
                    t0 = time.perf_counter()
                    traj = rb.simulate(scene, integrator=name, duration=steps * dt)
                    best = min(best, time.perf_counter() - t0)
                row["us_per_step_contact" if contact else "us_per_step"] = best / steps * 1e6
                if contact:
                    row["narrow_phase_calls"] = traj.meta["contact"]["narrow_phase_calls"]
            row["ratio"] = row["us_per_step_contact"] / row["us_per_step"]
            rows.append(row)
    return rows


def format_contact_table(rows):
    lines = [f"{'integrator':<12}{'bodies':>7}{'µs/step':>12}{'with contact':>15}{'ratio':>8}{'narrow calls':>14}"]
    for r in rows:
        lines.append(f"{r['integrator']:<12}{r['bodies']:>7}{r['us_per_step']:>12.1f}{r['us_per_step_contact']:>15.1f}"
                     f"{r['ratio']:>7.2f}×{r['narrow_phase_calls']:>14}")
    lines.append("(the same falling bodies with and without \"contact\" declared, all apart: the broad phase alone "
                 "runs, looking up to 64 steps ahead)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# Growth in N, beside MuJoCo's mj_step on the same bodies
# --------------------------------------------------------------------------------------------------


def boxes_scene(n, dt=1e-3, seed=0, output_dt=None):
    """n boxes of random edges (0.1–0.8 m), orientations and spins (|ω| ≈ 5 rad/s) 3 m apart, under gravity,
    no contact; sampled every step unless ``output_dt`` is given."""
    from scipy.spatial.transform import Rotation

    from reference.scene import scene_from_dict

    gen = np.random.default_rng(seed)
    quats = Rotation.random(n, random_state=seed).as_quat(canonical=True)  # (x, y, z, w)
    side = int(np.ceil(np.sqrt(n)))
    bodies = [{"name": f"b{k}", "shape": "box", "size": gen.uniform(0.1, 0.8, 3).tolist(), "mass": 1.0,
               "position": [3.0 * (k % side), 3.0 * (k // side), 100.0],
               "orientation": [quats[k, 3], *quats[k, :3]],
               "angular_velocity": (gen.normal(size=3) * 3.0).tolist()} for k in range(n)]
    sampled = {} if output_dt is None else {"output_dt": output_dt}
    return scene_from_dict({"name": f"boxes-{n}", "duration": 1.0, "dt": dt, **sampled, "effects": ["gravity"],
                            "bodies": bodies})


RESTING_SHAPES = {"sphere": {"shape": "sphere", "radius": 0.1}, "box": {"shape": "box", "size": [0.2, 0.2, 0.2]}}


def resting_scene(n, dt=1e-3, shape="sphere"):
    """n spheres (r = 0.1 m), or cubes of 0.2 m flat on a face, resting on a ground plane 0.5 m apart,
    under gravity, contact declared (ε = 0.5, no friction): every body touches the plane (a cube by its four
    bottom corners), none touches another."""
    from reference.scene import scene_from_dict

    side = int(np.ceil(np.sqrt(n)))
    bodies = [{"name": f"s{k}", **RESTING_SHAPES[shape], "mass": 1.0,
               "position": [0.5 * (k % side), 0.5 * (k // side), 0.1]} for k in range(n)]
    bodies.append({"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]})
    return scene_from_dict({"name": f"resting-{n}", "duration": 1.0, "dt": dt, "effects": ["gravity", "contact"],
                            "contact": {"restitution": 0.5}, "bodies": bodies})


def _reference_runner(scene, integrator, steps):
    """A callable that takes ``steps`` steps of ``integrator`` on ``scene`` (through the collision loop when
    the scene declares contact, as ``simulate`` does), each call going on from where the last one stopped,
    as ``mj_step`` does: what is timed is the stepping, not building the model (MuJoCo's compile is not timed
    either)."""
    from reference.integrators import get
    from reference.simulate import build_pipeline

    method = get(integrator)
    pipeline = build_pipeline(scene, integrator)
    system, state, dt = pipeline.system, [scene.initial_state()], scene.dt
    if pipeline.contact is not None:
        from reference.collision.world import ContactMemory, ContactWorld, advance

        world = ContactWorld.of(system, lambda sys_, s, h: method.step(sys_, s, h), pipeline.contact)
        carried = [0.0, ContactMemory()]  # the clock and the contact memory, from one timed run to the next

        def run():
            s, (t, memory) = state[0], carried
            for _ in range(steps):
                s, memory, _ = advance(world, s, memory, t, dt)
                t += dt
            state[0], carried[:] = s, [t, memory]
        return run

    def run():
        s = state[0]
        for _ in range(steps):
            s = method.step(system, s, dt)
        state[0] = s
    return run


class _MujocoSteps:
    """A callable that takes ``steps`` mj_steps (in C, one call: ``mujoco.mj_step(m, d, nstep)``) on the compiled
    scene (``session``). ``options``: an integrator name (every other setting at the adapter's, the tuned contact),
    or the adapter's options {"integrator", "settings"} (``MUJOCO_OUT_OF_THE_BOX``: MuJoCo's own defaults)."""

    def __init__(self, scene, options, steps):
        import mujoco

        from .engines import mujoco_adapter

        options = {"integrator": options} if isinstance(options, str) else options
        self._mj_step = mujoco.mj_step
        self.session = mujoco_adapter.Session(scene, scene.model(), scene.initial_state(), dt=scene.dt, **options)
        self.steps = steps

    def __call__(self):
        self._mj_step(self.session.m, self.session.d, nstep=self.steps)


_mujoco_runner = _MujocoSteps


def fitted_exponent(counts, seconds, low=100):
    """Slope of log cost against log N over the counts ≥ ``low`` (NaN with fewer than two)."""
    pts = [(n, s) for n, s in zip(counts, seconds) if n >= low]
    if len(pts) < 2:
        return float("nan")
    n, s = np.log(np.array(pts)).T
    return float(np.polyfit(n, s, 1)[0])


def growth(make_scene, methods, counts, repeats=GROWTH_REPEATS, progress=None, budget=STEP_BUDGET):
    """µs per step of each (label, "reference" | "mujoco", integrator) in ``methods`` at each N in ``counts``.

    Per N, every method is built once and warmed up, then timed in ``repeats`` interleaved rounds; its figure
    is the minimum, and its slowest round the spread. Returns {"counts", "us_per_step": {label: [...]},
    "us_per_step_max": {label: [...]}, "steps": [...]}.
    """
    table = {label: [] for label, _, _ in methods}
    slowest = {label: [] for label, _, _ in methods}
    steps_used = []
    for n in counts:
        scene = make_scene(n)
        steps = min(MAX_STEPS, max(MIN_STEPS, int(budget / n)))
        steps_used.append(steps)
        runners = {label: (_mujoco_runner if side == "mujoco" else _reference_runner)(scene, integrator, steps)
                   for label, side, integrator in methods}
        timed = interleaved_runs(runners, repeats, progress and (lambda what: progress(f"{n} bodies: {what}")))
        for label in runners:
            table[label].append(timed[label].min / steps * 1e6)
            slowest[label].append(timed[label].max / steps * 1e6)
    return {"counts": list(counts), "steps": steps_used, "us_per_step": table, "us_per_step_max": slowest}


FREE_METHODS = [(name, "reference", name) for name, it in INTEGRATORS.items() if it.fixed_step]
FREE_METHODS += [("mujoco euler", "mujoco", "euler"), ("mujoco rk4", "mujoco", "rk4")]
# MuJoCo out of the box, as ``compare.OUT_OF_THE_BOX``'s "mujoco defaults": its own solref, solimp, pyramidal cone,
# solver tolerance (the resting bench's row beside the tuned "mujoco euler"; in free flight it is "mujoco euler"
# bit for bit, its settings acting on contacts only, so the free bench has no such row)
MUJOCO_OUT_OF_THE_BOX = {"integrator": MUJOCO_DEFAULT_INTEGRATOR, "settings": dict(MUJOCO_DEFAULTS)}
RESTING_METHODS = [("symplectic_euler", "reference", "symplectic_euler"), ("mujoco euler", "mujoco", "euler"),
                   ("mujoco defaults", "mujoco", MUJOCO_OUT_OF_THE_BOX)]


def free_growth(counts=GROWTH_COUNTS, repeats=GROWTH_REPEATS, progress=None):
    """``growth`` of N free boxes under gravity (``boxes_scene``), with ratios to mj_step and exponents."""
    result = growth(boxes_scene, FREE_METHODS, counts, repeats, progress)
    return _with_ratios(result, "mujoco euler")


def resting_growth(counts=RESTING_COUNTS, repeats=GROWTH_REPEATS, progress=None, shape="sphere"):
    """``growth`` of N spheres (or cubes: ``shape="box"``) resting on a plane (``resting_scene``) against MuJoCo
    tuned and out of the box (``RESTING_METHODS``). Its "us_per_step" is of the whole step, as ``free_growth``'s
    (a table per body-step divides by N), and so is its exponent."""
    result = growth(lambda n: resting_scene(n, shape=shape), RESTING_METHODS, counts, repeats, progress,
                    budget=RESTING_BUDGET)
    return _with_ratios(result, "mujoco euler")


def _with_ratios(result, baseline):
    base = result["us_per_step"][baseline]
    result["baseline"] = baseline
    result["ratio"] = {label: [a / b for a, b in zip(v, base)] for label, v in result["us_per_step"].items()}
    result["exponent"] = {label: fitted_exponent(result["counts"], v) for label, v in result["us_per_step"].items()}
    return result


def format_growth(result, title, per_body=False):
    counts = result["counts"]
    unit = "µs per body-step" if per_body else "µs per step"
    lines = [f"{title} — {unit}, and in brackets the ratio to {result['baseline']} (same bodies, same run)",
             f"{'method':<18}" + "".join(f"{f'N={n}':>20}" for n in counts) + f"{'exponent':>10}"]
    for label, values in result["us_per_step"].items():
        cells = []
        for n, v, r in zip(counts, values, result["ratio"][label]):
            v = v / n if per_body else v
            cells.append(f"{v:>10.{2 if per_body else 1}f} ({r:>5.2f}×)")
        lines.append(f"{label:<18}" + "".join(f"{c:>20}" for c in cells) + f"{result['exponent'][label]:>10.2f}")
    lines.append("(exponent: slope of log cost over log N from N = 100 up, the cost of a whole step of all N bodies"
                 + (" (1 + the slope of the per-body cells)" if per_body else "")
                 + f"; steps per run: {', '.join(map(str, result['steps']))}; MuJoCo timed in C, one "
                 "mujoco.mj_step(m, d, nstep) call per run)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# The user's path: the same steps through ``simulate``
# --------------------------------------------------------------------------------------------------

PATH_BODIES = 1000
PATH_STEPS = 500
PATH_INTEGRATORS = ("symplectic_euler", "splitting")
PATH_SAMPLING = (1, 10)  # steps per recorded sample: every step (``boxes_scene``'s default), and as the built-ins


def simulate_path(n=PATH_BODIES, steps=PATH_STEPS, integrators=PATH_INTEGRATORS, every=PATH_SAMPLING,
                  repeats=GROWTH_REPEATS, progress=None, mujoco=True):
    """What a user's call costs beside the bare step that ``growth`` times, on n free boxes (``boxes_scene``).

    Per integrator and sampling (a sample every ``every`` steps), timed in the same interleaved rounds
    (``timing.interleaved_min``): the bare step (``_reference_runner``: ``step(system, state, h)`` in a loop),
    ``simulate(scene, integrator, duration=steps·dt)`` (set-up, ``integrators.march``, the recorded Trajectory
    and its checks), the same call for one step, and MuJoCo's ``mj_step`` on the same bodies. Two calls of
    ``simulate`` that differ by steps − 1 steps split its time as set-up + steps × loop:

        loop = (t_run − t_one) / (steps − 1),   set-up = t_one − loop

    Rows of dicts: µs per step of each, set-up in ms, and the ratios loop/bare, whole call/bare and whole call
    per step over mj_step.
    """
    import reference as rb

    if steps < 2:
        raise ValueError(f"simulate_path needs steps >= 2 (two calls that differ by steps - 1), got {steps}")
    rows = []
    for k in every:
        dt = 1e-3
        scene = boxes_scene(n, dt, output_dt=None if k == 1 else k * dt)
        runs, labels = {}, []
        for name in integrators:
            runs[f"{name} bare"] = _reference_runner(scene, name, steps)
            runs[f"{name} simulate"] = lambda name=name: rb.simulate(scene, integrator=name, duration=steps * scene.dt)
            runs[f"{name} one step"] = lambda name=name: rb.simulate(scene, integrator=name, duration=scene.dt)
            labels.append(name)
        if mujoco:
            runs["mujoco"] = _mujoco_runner(scene, "euler", steps)
        best = interleaved_min(runs, repeats, progress and (lambda what: progress(f"simulate path, sample every {k}: "
                                                                                  f"{what}")))
        for name in labels:
            bare, run, one = best[f"{name} bare"], best[f"{name} simulate"], best[f"{name} one step"]
            loop = (run - one) / (steps - 1)
            row = {"integrator": name, "bodies": n, "steps": steps, "sample_every": k,
                   "us_per_step_bare": bare / steps * 1e6, "us_per_step_simulate": run / steps * 1e6,
                   "us_per_step_loop": loop * 1e6, "setup_ms": (one - loop) * 1e3,
                   "loop_over_bare": loop * steps / bare, "simulate_over_bare": run / bare,
                   "us_per_step_mujoco": best["mujoco"] / steps * 1e6 if mujoco else None}
            row["simulate_over_mujoco"] = run / best["mujoco"] if mujoco else None
            row["bare_over_mujoco"] = bare / best["mujoco"] if mujoco else None
            rows.append(row)
    return rows


def format_simulate_path(rows):
    r0 = rows[0]
    lines = [f"the user's path: simulate on {r0['bodies']} free boxes, {r0['steps']} steps, beside the bare step "
             "(µs per step)",
             f"{'integrator':<18}{'sample':>8}{'bare':>9}{'loop':>9}{'loop/bare':>11}{'set-up':>10}"
             f"{'simulate':>10}{'/bare':>8}{'mj_step':>9}{'bare/mj':>9}{'sim/mj':>8}"]
    for r in rows:
        mj = (f"{r['us_per_step_mujoco']:>9.1f}{r['bare_over_mujoco']:>8.2f}×{r['simulate_over_mujoco']:>7.2f}×"
              if r["us_per_step_mujoco"] is not None else f"{'—':>9}{'—':>9}{'—':>8}")
        lines.append(f"{r['integrator']:<18}{'every ' + str(r['sample_every']):>8}{r['us_per_step_bare']:>9.1f}"
                     f"{r['us_per_step_loop']:>9.1f}{r['loop_over_bare']:>10.3f}×{r['setup_ms']:>7.1f} ms"
                     f"{r['us_per_step_simulate']:>10.1f}{r['simulate_over_bare']:>7.3f}×{mj}")
    lines.append("(bare: step(system, state, h) in a loop, as the growth table times it; loop: simulate's cost per step "
                 "without its set-up (integrators.march, recording, checks); set-up: scene.model(), the initial state; "
                 "simulate: the whole call over its steps; mj_step: MuJoCo's Euler on the same bodies, same rounds)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# What each effect costs
# --------------------------------------------------------------------------------------------------

EFFECT_BODIES = 10  # few: the Coulomb problem is one dense solve over all contacts (100 spheres: ~55 ms per step)
EFFECT_INTEGRATOR = "symplectic_euler"


def _spheres(n, z, spin=True):
    side = int(np.ceil(np.sqrt(n)))
    return [{"name": f"s{k}", "shape": "sphere", "radius": 0.1, "mass": 1.0,
             "position": [0.5 * (k % side), 0.5 * (k // side), z],
             "angular_velocity": [0.3, 1.0, 2.0] if spin else [0.0, 0.0, 0.0]} for k in range(n)]


def effect_scenes(n=EFFECT_BODIES, dt=1e-3):
    """The same n spheres under each combination of effects: (label, scene) in order of what is added.

    free flight; the same with [contact] and [damping] tables given but not declared (they must cost
    nothing); gravity; damping; contact with the bodies apart (falling from 1000 m); contact in contact
    (resting on the plane); contact with friction (resting, μ = 0.5).
    """
    from reference.scene import scene_from_dict

    ground = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}

    def scene(label, effects, z, extra=None, static=True, spin=True):
        data = {"name": label, "duration": 1.0, "dt": dt, "effects": effects,
                "bodies": _spheres(n, z, spin) + ([ground] if static else [])}
        data.update(extra or {})
        return label, scene_from_dict(data)

    tables = {"contact": {"restitution": 0.5}, "damping": {"linear": 0.1, "angular": 0.1}}
    return [
        scene("free flight", [], 1000.0),
        scene("free flight, [contact] and [damping] given, not declared", [], 1000.0, tables),
        scene("gravity", ["gravity"], 1000.0),
        scene("gravity + damping", ["gravity", "damping"], 1000.0, {"damping": tables["damping"]}),
        scene("gravity + contact, bodies apart", ["gravity", "contact"], 1000.0, {"contact": tables["contact"]}),
        scene("gravity + contact, resting", ["gravity", "contact"], 0.1, {"contact": tables["contact"]}, spin=False),
        scene("gravity + contact + friction, resting", ["gravity", "contact", "friction"], 0.1,
              {"contact": {"restitution": 0.5, "friction": 0.5}}, spin=False),
    ]


def effect_costs(n=EFFECT_BODIES, steps=100, repeats=GROWTH_REPEATS, progress=None):
    """µs per step of ``EFFECT_INTEGRATOR`` on each of ``effect_scenes``, through ``simulate`` (rounds
    interleaved, minimum kept), and each over free flight."""
    import reference as rb

    scenes = effect_scenes(n)
    runs = {label: (lambda s=s: rb.simulate(s, integrator=EFFECT_INTEGRATOR, duration=steps * s.dt))
            for label, s in scenes}
    timed = interleaved_runs(runs, repeats, progress and (lambda what: progress(f"effect cost: {what}")))
    free = timed["free flight"].min
    return [{"effects": label, "bodies": n, "integrator": EFFECT_INTEGRATOR, "steps": steps, "dt": s.dt,
             "simulated": steps * s.dt,  # s
             "us_per_step": timed[label].min / steps * 1e6, "us_per_step_max": timed[label].max / steps * 1e6,
             "over_free_flight": timed[label].min / free} for label, s in scenes]


def format_effect_costs(rows):
    lines = [f"what each effect costs: {rows[0]['bodies']} spheres, {rows[0]['integrator']}, through simulate, "
             f"{rows[0]['steps']} steps of dt = {rows[0]['dt']:g} s ({rows[0]['simulated']:g} s simulated)",
             f"{'effects':<58}{'µs/step':>10}{'× free flight':>15}"]
    for r in rows:
        lines.append(f"{r['effects']:<58}{r['us_per_step']:>10.1f}{r['over_free_flight']:>14.2f}×")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# When the figures are noise
# --------------------------------------------------------------------------------------------------

# A timed run shorter than this is of the order of what surrounds it (the Python call, the first touch of its
# arrays, a cache-cold start: tens of µs each) and far inside one of the scheduler's time slices (Linux: 3–24
# ms), so one interruption can multiply it; even runs of 1–25 ms, as minima of 3, jittered by a third in the
# accuracy race (docs/performance.md). Below it a figure says more about the machine than about the step.
NOISE_RUN = 1e-3  # s


def shortest_runs(section, data):
    """The shortest timed run of a ``rigid bench`` section's result, s: each figure is one run's wall time over
    its steps, so the shortest run is the least trustworthy figure."""
    if section == "steps":
        return min(r[k] * 1e-6 * r["steps"] for r in data for k in r if k.startswith("us_per_step_"))
    if section in ("growth", "resting"):
        return min(us * 1e-6 * steps for values in data["us_per_step"].values()
                   for us, steps in zip(values, data["steps"]))
    if section == "contact":
        return min(r[k] * 1e-6 * r["steps"] for r in data for k in ("us_per_step", "us_per_step_contact"))
    if section == "effects":
        return min(r["us_per_step"] * 1e-6 * r["steps"] for r in data)
    if section == "simulate_path":  # its least trustworthy figure: the one-step call, set-up and one step
        return min(min(r["us_per_step_bare"] * r["steps"], r["setup_ms"] * 1e3 + r["us_per_step_loop"]) * 1e-6
                   for r in data)
    if section == "switches":
        return min(min(r["seconds_on"], r["seconds_off"]) for r in data)
    if section == "race":  # its figures are each scene's two entries (the fastest run of each side in reach)
        return min((row[side]["seconds"] for row in data for side in ("ours", "mujoco") if row[side]), default=math.inf)
    if section == "persistent":  # whole calls of ours and of the engines that ran (a refusal has no time)
        return min((r["wall"] for r in data if math.isfinite(r["wall"])), default=math.inf)
    raise ValueError(section)


def noise_note(section, shortest, repeats):
    """A sentence if ``section``'s figures are noise, else None: a timed run shorter than NOISE_RUN, or one
    repeat of a run shorter than timing.LONG_RUN (no minimum over repeats to drop a disturbed run; a single
    run longer than that is itself a measurement, as ``timing.timed_min`` takes it)."""
    reasons, remedies = [], []
    if shortest < NOISE_RUN:
        reasons.append(f"the shortest timed run took {shortest * 1e3:.3g} ms (< {NOISE_RUN * 1e3:g} ms: of the order "
                       "of the call around it, and one interruption multiplies it)")
        remedies.append("more --steps" if section in ("steps", "contact") else "the default --counts")
    if repeats == 1 and shortest < LONG_RUN:
        reasons.append("each figure is one run (--repeats 1): no minimum over repeats drops a disturbed one")
        remedies.append("--repeats 3 or more")
    if not reasons:
        return None
    return f"NOISE: the {section} figures are noise, not costs: " + "; ".join(reasons) + \
        " — rerun with " + " and ".join(remedies)


# --------------------------------------------------------------------------------------------------
# Contact at scale: piles, a tower, a row and mixed bodies, ours bounded, beside MuJoCo and pybullet
# --------------------------------------------------------------------------------------------------

SCALE_KINDS = piles.KINDS  # the scenes of ``validation.piles.scenes``
SCALE_PILES = piles.PILE_COUNTS  # boxes per pile
SCALE_COLUMNS = piles.COLUMN_COUNTS  # spheres per column
GROWN_KINDS = ("pile", "column")  # the kinds run at several N: a growth exponent each, and a panel of the plot
SCALE_INTEGRATORS = piles.BENCH_INTEGRATORS  # ours
SCALE_DURATION = piles.BENCH_DURATION  # s simulated per run
SCALE_CAP = piles.BENCH_CAP  # s of wall time per run of ours, from its first step
SCALE_ENGINES = ("mujoco", "pybullet")  # through the adapters, their default integrators (MuJoCo: rk4)
SCALE_REPEATS = 2  # each engine runs this often, around ours (before, after); its faster run is kept
START_UP_BOUND = 300.0  # s: a child that has not started stepping by then is reported, not waited for


@dataclass
class ScaleRun:
    """One bounded run of one method on one scene, as the samples came in.

    status : "done" (to the end) | "over the cap" | "refused" (the simulator said no; ``message`` says why) |
             "failed" (any other error in the run's process: ``message``)
    t      : s, the last output time reached;  steps : wall time of each step, s
    depth  : m, the deepest penetration (ours: at the output times; an engine: over all its steps)
    energies : J, the mechanical energy T + V at each output time reached
    """

    label: str
    status: str = "running"
    message: str = ""
    t: float = 0.0
    steps: list = field(default_factory=list)
    depth: float = 0.0
    energies: list = field(default_factory=list)

    def sample(self, t, step_seconds, depth, energy):
        self.t = float(t)
        self.steps += list(step_seconds)
        self.depth = max(self.depth, float(depth))
        self.energies.append(float(energy))

    def summary(self):
        """The figures of the row: wall per simulated second, the slowest step over the median, the deepest
        penetration, the largest rise of the mechanical energy over its start."""
        steps = np.asarray(self.steps)
        wall = float(steps.sum())
        median = float(np.median(steps)) if len(steps) else math.nan
        return {"status": self.status, "message": self.message, "t_reached": self.t, "steps": len(steps),
                "wall": wall, "seconds_per_simulated_second": wall / self.t if self.t > 0 else math.nan,
                "median_step": median, "slowest_step": float(steps.max()) if len(steps) else math.nan,
                "slowest_over_median": float(steps.max()) / median if len(steps) and median > 0 else math.nan,
                "max_penetration": self.depth,
                "max_energy_rise": max(e - self.energies[0] for e in self.energies) if self.energies else math.nan}


def _mechanical_energy(model, state, g):
    """E = T + V, J: T = Σ ½ (p·v + L·ω), V = −Σ m g·x over the moving bodies."""
    from reference.state import kinetic_energy

    m = np.where(model.dynamic, model.m, 0.0)
    return float(kinetic_energy(model, state).sum() - m @ (np.asarray(state.x) @ g))


def ours_samples(scene, integrator, duration, report):
    """Run ``integrator`` on ``scene`` for ``duration`` s through the loop ``simulate`` runs (``integrators.march``
    over ``collision.world.advance``), each step timed alone; ``report`` gets ("ready", 0, [], depth, E) before the
    first step, then ("sample", t, [step seconds since the last sample], depth, E) at every output time: depth
    (``piles.min_separation``) and E are measured between the timed steps."""
    from reference.collision.world import ContactMemory, ContactWorld, advance
    from reference.integrators import march
    from reference.simulate import build_pipeline, sampling

    grid = sampling(scene, None, duration)
    pipeline = build_pipeline(scene, integrator, dt=grid.dt)
    method, model, g = pipeline.integrator, pipeline.system.model, scene.acting_gravity
    world = ContactWorld.of(pipeline.system, lambda system, s, h: method.step(system, s, h), pipeline.contact)
    seconds, latest, k = [], [scene.initial_state()], [0]

    def measured(kind):
        state = latest[0]
        report((kind, float(grid.t[k[0]]), list(seconds), max(0.0, -piles.min_separation(scene, state)),
                _mechanical_energy(model, state, g)))
        seconds.clear()

    def timed_step(state, memory, t, h):
        start = time.perf_counter()
        state, memory, _ = advance(world, state, memory, t, h)
        seconds.append(time.perf_counter() - start)
        latest[0] = state
        return state, memory

    def sampled(_steps):  # march's progress: after the steps to the next output time
        k[0] += 1
        measured("sample")

    measured("ready")
    march(timed_step, latest[0], grid.t, grid.steps, carry=ContactMemory(),
          keep_on_so3=method.keep_on_so3 if method.keeps_so3 else None, progress=sampled)


def _ours_in_child(conn, scene, integrator, duration, blas_threads):
    """A spawned process's whole work: ``ours_samples`` sent down ``conn``, then ("done",), ("refused",
    message) when the simulator refuses a step (too many impacts in one step, …), or ("failed", message) for
    any other error (the bench reports it and goes on; the traceback goes to stderr)."""
    try:
        from reference.collision import CollisionError
        from reference.simulate import SimulationError

        if blas_threads is not None:  # as many BLAS threads as the parent runs (a child does not inherit them)
            from .parallel import pin_blas_threads

            pin_blas_threads(blas_threads)
        try:
            ours_samples(scene, integrator, duration, conn.send)
        except (CollisionError, SimulationError) as err:
            conn.send(("refused", f"{type(err).__name__}: {err}"))
        else:
            conn.send(("done",))
    except Exception as err:  # noqa: BLE001  (a bug or a broken install: said in the table, not a crash)
        import traceback

        traceback.print_exc()
        conn.send(("failed", f"{type(err).__name__}: {err}"))
    finally:
        conn.close()


def run_ours(scene, integrator, duration=SCALE_DURATION, cap=SCALE_CAP, blas_threads=None, label=None):
    """A ScaleRun of ours, bounded: in a spawned process, stopped when its wall time since the first step
    passes ``cap`` s ("over the cap", with the last output time it reached); a refusal is its message. Never
    raises for what the run does: the bench reports it and goes on."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_ours_in_child, args=(send, scene, integrator, duration, blas_threads), daemon=True)
    child.start()
    send.close()
    run, deadline = ScaleRun(label or f"ours {integrator}"), time.perf_counter() + START_UP_BOUND
    try:
        while run.status == "running":
            if not receive.poll(max(0.0, deadline - time.perf_counter())):
                run.status = "over the cap"
                run.message = (f"over the cap at t = {run.t:.3g} s ({cap:g} s wall)" if run.energies else
                               f"did not start stepping within {START_UP_BOUND:g} s")
                break
            try:
                kind, *data = receive.recv()
            except EOFError:
                child.join()
                run.status, run.message = "failed", f"the run's process ended without a result (exit {child.exitcode})"
                break
            if kind == "ready":
                deadline = time.perf_counter() + cap
            if kind in ("ready", "sample"):
                run.sample(*data)
            elif kind == "refused":
                run.status, run.message = "refused", f"refused at t = {run.t:.3g} s: {data[0]}"
            elif kind == "failed":
                run.status, run.message = "failed", f"failed at t = {run.t:.3g} s: {data[0]}"
            elif kind == "done":
                run.status = "done"
    finally:
        if child.is_alive():
            child.terminate()
        child.join()
        receive.close()
    return run


def run_engine(scene, engine, duration=SCALE_DURATION):
    """A ScaleRun of ``engine`` (its adapter's Session, default integrator) in this process: each step timed
    alone (``advance(h, 1)``, the adapter's own loop, so its penetration tracking counts as it does in ``run``)."""
    from reference.simulate import sampling

    from .engines import EngineError, check_supported, mujoco_adapter, pybullet_adapter

    adapter = {"mujoco": mujoco_adapter, "pybullet": pybullet_adapter}[engine]
    grid = sampling(scene, None, duration)
    model, g = scene.model(), scene.acting_gravity
    run = ScaleRun(f"mujoco {mujoco_adapter.DEFAULT_INTEGRATOR}" if engine == "mujoco" else engine)
    try:
        check_supported(scene, engine)
        session = adapter.Session(scene, model, scene.initial_state(), dt=grid.dt)
    except EngineError as err:
        run.status, run.message = "refused", str(err)
        return run
    try:
        run.sample(0.0, [], 0.0, _mechanical_energy(model, session.state(), g))
        for t, gap, k in zip(grid.t[1:], np.diff(grid.t), grid.steps):
            seconds = []
            for _ in range(int(k)):
                start = time.perf_counter()
                session.advance(gap / k, 1)
                seconds.append(time.perf_counter() - start)
            run.sample(t, seconds, session.max_penetration, _mechanical_energy(model, session.state(), g))
        run.status = "done"
    finally:
        session.close()
    return run


def contact_scale_row(kind, scene, integrators=SCALE_INTEGRATORS, duration=SCALE_DURATION, cap=SCALE_CAP,
                      engines=SCALE_ENGINES, repeats=SCALE_REPEATS, blas_threads=None, progress=None, levels=(None,)):
    """One scene of the section: every engine ``repeats`` times around ours (half before, half after; the
    faster run kept, so a slow spell of the machine while ours runs does not make ours look better), ours
    once per integrator and level of persistent contact (bounded, ``run_ours``; ``levels``: None for the scene's
    own, labelled "ours NAME"; "velocity" or "acceleration" in ``[contact] persistent``, "ours NAME, LEVEL");
    -> {"scene", "kind", "bodies", "dt", "duration", "methods": {label: ScaleRun.summary() + "ratio_to_mujoco"}}
    in the order engines, then ours."""
    say = progress or (lambda what: None)
    engine_runs = {e: [] for e in engines}

    def engines_round(which):
        for engine in engines:
            say(f"{scene.name}: {engine}, run {which}")
            engine_runs[engine].append(run_engine(scene, engine, duration))

    for which in range(1, (repeats + 1) // 2 + 1):
        engines_round(which)
    ours = []
    for name in integrators:
        for level in levels:
            label = f"ours {name}" if level is None else f"ours {name}, {level}"
            at = scene if level is None else scene.replace(contact=dataclasses.replace(scene.contact, persistent=level))
            say(f"{scene.name}: {label} (cap {cap:g} s)")
            ours.append(run_ours(at, name, duration, cap, blas_threads, label=label))
    for which in range((repeats + 1) // 2 + 1, repeats + 1):
        engines_round(which)
    runs = [min(engine_runs[e], key=lambda r: r.summary()["wall"]) for e in engines] + ours
    methods = {r.label: r.summary() for r in runs}
    mujoco = next((s for label, s in methods.items() if label.startswith("mujoco") and s["status"] == "done"), None)
    for s in methods.values():
        s["ratio_to_mujoco"] = (s["seconds_per_simulated_second"] / mujoco["seconds_per_simulated_second"]
                                if mujoco else math.nan)
    return {"scene": scene.name, "kind": kind, "bodies": int(np.sum(scene.model().dynamic)), "dt": scene.dt,
            "duration": duration, "methods": methods}


def contact_scale(kinds=SCALE_KINDS, counts=SCALE_PILES, integrators=SCALE_INTEGRATORS, duration=SCALE_DURATION,
                  cap=SCALE_CAP, repeats=SCALE_REPEATS, progress=None, column_counts=SCALE_COLUMNS, levels=(None,)):
    """The section: a ``contact_scale_row`` per scene of ``piles.scenes(kinds, counts, column_counts=...)``, the
    growth exponent in N of each method over the piles and over the columns it ran to the end (slope of log
    wall-per-simulated-second over log N: "exponent" for the piles, "column_exponent" for the columns), and the
    BLAS this ran on (threadpoolctl: threads and the kernel OpenBLAS chose, with OPENBLAS_CORETYPE and
    OPENBLAS_L2_SIZE as they were set)."""
    from .parallel import blas_info

    blas = blas_info()
    threads = min((lib["num_threads"] for lib in blas), default=None)
    rows = [contact_scale_row(kind, scene, integrators, duration, cap, repeats=repeats, blas_threads=threads,
                              progress=progress, levels=tuple(levels))
            for kind, scene in piles.scenes(kinds, counts, column_counts=column_counts)]
    return {"duration": duration, "cap": cap, "repeats": repeats, "rows": rows,
            "exponent": growth_exponents(rows, "pile"), "column_exponent": growth_exponents(rows, "column"),
            "blas": blas, "openblas_env": {k: os.environ.get(k) for k in OPENBLAS_ENV}}


def growth_exponents(rows, kind):
    """{method: {"exponent", "over": [N]}}: the slope of log(wall per simulated second) over log N of the
    ``kind``'s rows that method ran to the end (NaN with fewer than two)."""
    labels = next((r["methods"] for r in rows), {})
    out = {}
    for label in labels:
        done = [(r["bodies"], r["methods"][label]["seconds_per_simulated_second"]) for r in rows
                if r["kind"] == kind and r["methods"].get(label, {}).get("status") == "done"]
        out[label] = {"exponent": fitted_exponent(*zip(*done), low=0) if len(done) >= 2 else math.nan,
                      "over": [n for n, _ in done]}
    return out


def plot_contact_scale(result, path):
    """The section's figure at ``path`` (written whole): for each kind run at several N (piles of boxes, columns
    of spheres), the wall time per simulated second against N, log–log, one line per method, a run that did not
    reach the end drawn as an open marker at the figure it had when it stopped (a lower bound)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .files import save_figure
    from .plots import method_color

    kinds = [k for k in GROWN_KINDS if sum(r["kind"] == k for r in result["rows"]) >= 2]
    if not kinds:
        raise ValueError("no kind was run at two or more counts: nothing to plot against N (run pile or column)")
    fig, axes = plt.subplots(1, len(kinds), figsize=(7.6 * len(kinds), 4.2), squeeze=False, constrained_layout=True)
    what = {"pile": "boxes in the pile (dt = 1e-3)", "column": "spheres in the column (dt = 1e-2)"}
    for ax, kind in zip(axes[0], kinds):
        rows = [r for r in result["rows"] if r["kind"] == kind]
        for label in rows[0]["methods"]:
            runs = [(r["bodies"], r["methods"][label]) for r in rows if label in r["methods"]]
            color = method_color(label.removeprefix("ours ") if label.startswith("ours ") else label)
            done = [(n, s["seconds_per_simulated_second"]) for n, s in runs if s["status"] == "done"]
            short = [(n, s["seconds_per_simulated_second"]) for n, s in runs
                     if s["status"] != "done" and math.isfinite(s["seconds_per_simulated_second"])]
            if done:
                ax.plot(*zip(*done), "o-", color=color, label=label)
            if short:
                ax.plot(*zip(*short), "o", mfc="none", color=color,
                        label=f"{label}: stopped early (a lower bound)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks([r["bodies"] for r in rows], [str(r["bodies"]) for r in rows])
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel(f"N, {what.get(kind, kind)}")
        ax.set_ylabel("wall time per simulated second [s]")
        ax.set_title(f"{kind}: {result['duration']:g} s simulated per run")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))  # beside the panel, off the data
    save_figure(fig, path)
    plt.close(fig)


OPENBLAS_ENV = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")  # set on some machines for older OpenBLAS builds


def format_contact_scale(result, title="contact at scale"):
    lines = [f"{title} — {result['duration']:g} s simulated per run; ours in a child process, each run capped at "
             f"{result['cap']:g} s wall; engines {result['repeats']}× around ours, the faster kept",
             f"{'scene':<11}{'bodies':>7}  {'method':<34}{'s per sim s':>12}{'× MuJoCo':>10}{'deepest [m]':>13}"
             f"{'E rise [J]':>12}{'slowest/median':>16}  status"]
    for row in result["rows"]:
        first = True
        for label, s in row["methods"].items():
            head = f"{row['scene']:<11}{row['bodies']:>7}" if first else " " * 18
            first = False
            status = "to the end" if s["status"] == "done" else s["message"]
            lines.append(f"{head}  {label:<34}{_g(s['seconds_per_simulated_second'], 's'):>12}"
                         f"{_g(s['ratio_to_mujoco'], '×'):>10}{_g(s['max_penetration']):>13}"
                         f"{_g(s['max_energy_rise']):>12}{_g(s['slowest_over_median'], '×'):>16}  {status}")
    for key, what in (("exponent", "piles"), ("column_exponent", "columns")):
        growth = [f"{label} {_g(e['exponent'])} (N = {', '.join(map(str, e['over'])) or '—'})"
                  for label, e in result.get(key, {}).items()]
        lines.append(f"growth exponent in N over the {what} run to the end: " + "; ".join(growth))
    kernels = ", ".join(f"{lib['file']}: {lib['num_threads']} thread(s), kernel {lib['architecture']}"
                        for lib in result["blas"])
    env = ", ".join(f"{k}={v}" if v is not None else f"{k} unset" for k, v in result["openblas_env"].items())
    lines.append(f"BLAS: {kernels}; {env}")
    lines.append("(s per sim s: wall time of the steps over the simulated time reached; deepest: ours at the output "
                 "times, the engines over all steps; E rise: the largest T + V above its start; slowest/median: of "
                 "single steps)")
    return "\n".join(lines)


def _g(value, unit=""):
    if value is None or not math.isfinite(value):
        return "—"
    return f"{value:.3g}{unit if unit == '×' else (' ' + unit if unit else '')}"


def contact_scale_without_openblas_env(options):
    """``contact_scale(**options)`` again in a child process (``python -m validation.cli bench --only
    contact-scale --json``) whose environment lacks OPENBLAS_ENV, this process's own left as it is: the
    child's result, whose "blas" says which kernel OpenBLAS chose without them."""
    import json
    import subprocess
    import sys

    argv = [sys.executable, "-m", "validation.cli", "bench", "--only", "contact-scale", "--json",
            "--scenes", *options["kinds"], "--counts", *map(str, options["counts"]),
            "--column-counts", *map(str, options["column_counts"]),
            "--integrators", *options["integrators"], "--duration", repr(options["duration"]),
            "--cap", repr(options["cap"]), "--repeats", str(options["repeats"])]
    if any(level is not None for level in options.get("levels", (None,))):
        argv += ["--persistent", *options["levels"]]
    env = {k: v for k, v in os.environ.items() if k not in OPENBLAS_ENV}
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the checkout this code runs from
    env["PYTHONPATH"] = os.pathsep.join([here] + [p for p in [env.get("PYTHONPATH")] if p])
    done = subprocess.run(argv, env=env, stdout=subprocess.PIPE, check=True, text=True)
    return json.loads(done.stdout)["contact_scale"]


# --------------------------------------------------------------------------------------------------
# What persistent contact at the acceleration level costs
# --------------------------------------------------------------------------------------------------

PERSISTENT_LEVELS = ("velocity", "acceleration")
PERSISTENT_INTEGRATOR = "rk4"
PERSISTENT_ENGINES = ("mujoco", "pybullet")  # through ``run_engine``: the adapters' sessions, default integrators
PERSISTENT_REPEATS = 3


def persistent_costs(repeats=PERSISTENT_REPEATS, progress=None, duration=None, engines=PERSISTENT_ENGINES):
    """What ``[contact] persistent = "acceleration"`` costs beside the default "velocity", and beside MuJoCo
    (and pybullet), on the three scenes of ``validation.persistent`` (the box on its edge, the ball round the
    block's edge, the rocking box), with each run's accuracy against the scene's independent answer.

    Per scene (``duration``: s simulated, default the scene's own), ours at both levels (``simulate`` with
    ``PERSISTENT_INTEGRATOR``, the whole call) and each engine (``run_engine``, the whole call: the session's
    set-up and its steps) are each warmed up once, then timed in ``repeats`` interleaved rounds
    (``timing.interleaved_runs``): the figure is the minimum, the slowest round the spread. The engines are
    given the velocity-level scene (they have their own contact; the switch is ours). Accuracy: the largest
    error over the output times of the tilt (box, rad) or of the centre (ball, m), and max |E(t) − E(0)| / |E(0)|;
    an engine's energy is its timed run's (``ScaleRun.energies``), its path from ``engines.run`` on the same
    scene (``ScaleRun`` carries no states; the adapters' loop is the same, so its energies agree bit for bit).

    Rows of dicts, scene by scene: scene, method, engine, persistent, status ("done" | "refused"), message,
    duration, dt, integrator, repeats, wall, wall_max, runs, seconds_per_simulated_second, ratio_to_mujoco,
    error, error_of, energy_error, engine_steps_wall (an engine's steps alone, its fastest round).
    """
    import reference as rb

    from . import engines as adapters
    from . import persistent

    rows = []
    for name, make in persistent.SCENES.items():
        scenes = {level: make(level, **({} if duration is None else {"duration": duration}))
                  for level in PERSISTENT_LEVELS}
        simulated = scenes["velocity"].duration
        last, runs, refused = {}, {}, {}
        for level, scene in scenes.items():
            label = f"ours {PERSISTENT_INTEGRATOR}, {level}"
            runs[label] = lambda label=label, scene=scene: last.__setitem__(
                label, [rb.simulate(scene, integrator=PERSISTENT_INTEGRATOR)])
        engine_scene = scenes["velocity"]
        for engine in engines:
            try:
                adapters.check_supported(engine_scene, engine)
                adapters._adapter(engine).version()  # ImportError if the engine is not installed
            except (adapters.EngineError, ImportError) as err:
                refused[engine] = f"{type(err).__name__}: {err}" if isinstance(err, ImportError) else str(err)
                continue
            label = f"mujoco {adapters.mujoco_adapter.DEFAULT_INTEGRATOR}" if engine == "mujoco" else engine
            runs[label] = lambda label=label, engine=engine: last.setdefault(label, []).append(
                run_engine(engine_scene, engine, simulated))
        timed = interleaved_runs(runs, repeats, progress and (lambda what: progress(f"persistent, {name}: {what}")))
        out = {}
        for label, t in timed.items():
            row = {"scene": name, "method": label, "duration": simulated, "dt": engine_scene.dt,
                   "integrator": PERSISTENT_INTEGRATOR if label.startswith("ours") else label.partition(" ")[2] or None,
                   "repeats": repeats, "status": "done", "message": "", "wall": t.min, "wall_max": t.max,
                   "runs": t.runs, "seconds_per_simulated_second": t.min / simulated, "engine_steps_wall": None}
            if label.startswith("ours"):
                level = label.rpartition(", ")[2]
                traj = last[label][-1]
                row.update(engine="reference", persistent=level)
                row["error"], row["error_of"] = persistent.path_error(name, traj)
                row["energy_error"] = persistent.energy_error(traj.mechanical_energy(scenes[level].gravity))
            else:
                engine = "mujoco" if label.startswith("mujoco") else label
                row.update(engine=engine, persistent=None)
                done = [r for r in last[label] if r.status == "done"]
                if len(done) < len(last[label]):  # the engine said no to a step: no time, no accuracy
                    bad = next(r for r in last[label] if r.status != "done")
                    row.update(status=bad.status, message=bad.message, wall=math.nan, wall_max=math.nan,
                               seconds_per_simulated_second=math.nan, error=math.nan, error_of=None,
                               energy_error=math.nan)
                else:
                    row["engine_steps_wall"] = min(r.summary()["wall"] for r in done)
                    row["energy_error"] = persistent.energy_error(done[-1].energies)
                    if progress:
                        progress(f"persistent, {name}: {label}: its trajectory for the path error (untimed)")
                    traj = adapters.run(engine_scene, engine, duration=simulated)
                    row["error"], row["error_of"] = persistent.path_error(name, traj)
            out[label] = row
        for engine, message in refused.items():
            label = f"mujoco {adapters.mujoco_adapter.DEFAULT_INTEGRATOR}" if engine == "mujoco" else engine
            out[label] = {"scene": name, "method": label, "engine": engine, "persistent": None, "duration": simulated,
                          "dt": engine_scene.dt, "integrator": None, "repeats": repeats, "status": "refused",
                          "message": message, "wall": math.nan, "wall_max": math.nan, "runs": 0,
                          "seconds_per_simulated_second": math.nan, "engine_steps_wall": None, "error": math.nan,
                          "error_of": None, "energy_error": math.nan}
        mujoco = next((r for label, r in out.items() if label.startswith("mujoco") and r["status"] == "done"), None)
        for r in out.values():
            r["ratio_to_mujoco"] = r["wall"] / mujoco["wall"] if mujoco else math.nan
        rows += list(out.values())
    return rows


def format_persistent_costs(rows):
    """The section's table: per scene, ours at both levels and the engines, wall time and accuracy."""
    from .timing import cpu_model

    r0 = rows[0]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    lasting = ", ".join(f"{s} {next(r['duration'] for r in rows if r['scene'] == s):g} s" for s in scenes)
    lines = [f"persistent contact, velocity against acceleration level — ours {r0['integrator'] or 'rk4'} through "
             f"simulate, dt = {r0['dt']:g} s, {lasting} simulated; wall: the minimum of {r0['repeats']} interleaved "
             f"runs (after a warm-up) on this machine ({os.cpu_count()} CPUs, {cpu_model()}), whole calls",
             None]
    errors = []
    for r in rows:
        what, _, unit = (r["error_of"] or "").rpartition(" ")
        errors.append(f"{r['error']:.2g} {unit.strip('[]')} ({what})" if what and math.isfinite(r["error"]) else "—")
    width = max(22, 2 + max(map(len, errors)))
    lines[-1] = (f"{'scene':<16}{'method':<26}{'wall [s]':>10}{'spread [s]':>18}{'s per sim s':>13}{'× MuJoCo':>10}"
                 f"{'max error':>{width}}{'max |ΔE|/E0':>13}  status")
    for r, error in zip(rows, errors):
        spread = (f"{r['wall']:.3g}–{r['wall_max']:.3g}" if math.isfinite(r["wall"]) else "—")
        status = "to the end" if r["status"] == "done" else r["message"]
        lines.append(f"{r['scene']:<16}{r['method']:<26}{_g(r['wall']):>10}{spread:>18}"
                     f"{_g(r['seconds_per_simulated_second']):>13}{_g(r['ratio_to_mujoco'], '×'):>10}{error:>{width}}"
                     f"{_g(r['energy_error']):>13}  {status}")
    lines.append("(max error: over the output times, of the box's tilt against the 1-DOF solve about its edge, or "
                 "of the ball's centre against the circle and then the parabola; the rocking box's: of its energy "
                 "after the first landing against Housner's r² (validation.persistent); ΔE: E(t) − E(0), which the "
                 "pivot and the ball conserve and the rocking box loses at its landings only; the engines run the "
                 "velocity-level scene with their own contact, their energy from the timed run, their path from "
                 "validation.engines.run)")
    return "\n".join(lines)
