"""The simulation loop, built from what the scene declares and nothing else.

    init state s(t0)
    loop:
        accumulate forces f, τ of the declared effects
        integrate ṡ over one step (the chosen integrator)
        [contact] broad phase → contacts → classify by v_rel → impulses → resting forces → time of impact
                  (``collision.world.advance``: the step is cut at every impact)
        record the state at output times

``build_pipeline(scene, integrator)`` lists the stages with the reason each one is there, and the
stages it leaves out with the reason for that; ``simulate`` runs exactly that list.
"""

from __future__ import annotations

import math
import platform
from dataclasses import dataclass

import numpy as np

from . import integrators as _integrators
from .collision import CollisionError
from .dynamics import System
from .effects import FORCE_EFFECTS, Damping, Gravity
from .trajectory import Trajectory

__all__ = ["SimulationError", "Pipeline", "build_pipeline", "simulate", "check_resume", "DEFAULT_INTEGRATOR"]

DEFAULT_INTEGRATOR = "rk4"
__version__ = "0.1.0"


class SimulationError(ValueError):
    """A simulation that cannot run as asked (bad dt or duration, unknown integrator, unsupported effect)."""


@dataclass(frozen=True)
class Stage:
    """One stage of the pipeline: its name, why it runs (or not), and the function that runs it (for the
    stages of the contact step: the very object ``collision.world.advance`` calls, ``world.COLUMN``)."""

    name: str
    why: str
    run: object = None

    @property
    def where(self):
        """The dotted name of the function that runs the stage ("" if it has none)."""
        if self.run is None:
            return ""
        module = getattr(self.run, "__module__", "") or ""
        return f"{module.removeprefix('reference.')}.{getattr(self.run, '__qualname__', repr(self.run))}"


@dataclass(frozen=True, eq=False)
class Pipeline:
    """What one step will do: the force effects, the integrator, and the stages run and skipped."""

    system: System
    integrator: _integrators.Integrator
    stages: tuple  # Stage, in order
    skipped: tuple  # Stage: what is not run, and why
    contact: object = None  # collision.world.ContactSettings when "contact" is declared

    def explain(self):
        lines = [f"integrator: {self.integrator.name} — {self.integrator.summary}"]
        lines += ["stages per step:"]
        lines += [f"  {k}. {s.name}{f' [{s.where}]' if s.where else ''}: {s.why}" for k, s in enumerate(self.stages, 1)]
        if self.contact is not None:
            from .scene import CONTACT_SWITCHES

            lines += ["beyond the slide (switches in [contact]; docs/contact.md, \"Beyond the slide\"):"]
            lines += [f"  - {name} = {'false' if name in self.contact.off else 'true'}: {meaning}"
                      for name, meaning in CONTACT_SWITCHES.items()]
            lines += [f'  - persistent = "{self.contact.persistent}": resting contact held by '
                      + ("forces from the state at the acceleration level (collision.acceleration)"
                         if self.contact.persistent == "acceleration" else "impulses λ/h over the step (the velocity level)")]
        if self.skipped:
            lines += ["not run:"]
            lines += [f"  - {s.name}: {s.why}" for s in self.skipped]
        return "\n".join(lines)


def _force_effects(scene):
    """The force effects the scene declares, in a fixed order, and nothing else."""
    effects = []
    if "gravity" in scene.effects:
        effects.append(Gravity(np.asarray(scene.gravity, dtype=float)))
    if "damping" in scene.effects:
        effects.append(Damping(scene.damping.linear, scene.damping.angular))
    return tuple(effects)


def build_pipeline(scene, integrator=None, *, dt=None, **options):
    """The stages that ``simulate`` will run for ``scene``, each with its reason (dt: the step to be used,
    default the scene's; it sets the default resting speed of contact).

    SimulationError if the integrator is unknown, cannot run this scene, or does not take ``options``.
    """
    name = integrator or scene.integrator or DEFAULT_INTEGRATOR
    try:
        method = _integrators.get(name)
    except _integrators.IntegratorError as err:
        raise SimulationError(str(err)) from None
    system = System(scene.model(), _force_effects(scene))
    try:
        method.check(system, options)
    except _integrators.IntegratorError as err:
        raise SimulationError(str(err)) from None
    stages, skipped = [], []
    if system.effects:
        for e in system.effects:
            stages.append(Stage("accumulate forces", e.explain + " (declared in effects)"))
    else:
        skipped.append(Stage("accumulate forces", "no force effect declared: f = 0, τ = 0 (free flight)"))
    how = "whole trajectory at once" if not method.fixed_step else "fixed step"
    contact = contact_settings(scene, method, dt) if "contact" in scene.effects else None
    if contact is None:
        stages.append(Stage("integrate", f"{method.name} ({how}): {method.summary}", method.step or method.solve))
    else:
        how = "fixed step, cut at every impact" if method.fixed_step else "closed form between impacts" if (
            method.name == "exact") else "one solve per output interval, cut at every impact"
        stages += _contact_stages(contact, method, how)
    stages.append(Stage("record", "state at each output time"))
    for effect in FORCE_EFFECTS:
        if effect not in scene.effects:
            skipped.append(Stage(effect, "not declared in effects: never computed"))
    if contact is None:
        skipped.append(
            Stage("collision detection and response", "'contact' not declared: collision code is never entered")
        )
    return Pipeline(system, method, tuple(stages), tuple(skipped), contact)


# ``exact`` resolves bounces whose height v²/(2|g|) is at least EXACT_BOUNCE_HEIGHT of the scene's length scale
# X (the largest |x| + ρ of its bodies at the start): about two units in the last place of a position of size
# X; a lower bounce drowns in round-off (and the impacts never end). So its resting speed is
# √(2|g|·EXACT_BOUNCE_HEIGHT·X): 9.9e-8 m/s for a scene of 1 m, and at any scale the same fraction of the
# impact speeds (a drop from h hits at √(2|g|h)): the bounces counted do not depend on the units.
EXACT_BOUNCE_HEIGHT = 5e-16


def length_scale(scene):
    """X = max over bodies of |x| + ρ at the start (ρ the bounding radius; a plane: |a point on it|), m."""
    from .collision.shapes import from_spec

    model, state = scene.model(), scene.initial_state()
    radius = [0.0 if s["shape"] == "plane" else from_spec(s).bounding_radius for s in model.shapes]
    return float(np.max(np.linalg.norm(state.x, axis=1) + np.array(radius)))


def contact_settings(scene, method, dt=None):
    """ε, the time-of-impact method and the resting speed for ``scene`` run with ``method``.

    The resting speed is the scene's ``[contact] resting_speed`` if given, else |g|·dt for stepping methods
    (``collision.world.default_resting_speed``) and √(2|g|·EXACT_BOUNCE_HEIGHT·X) for ``exact`` (X the
    scene's ``length_scale``); 0 without gravity.

    A default |g|·dt above every speed at which the bodies can meet (``Scene.meeting_speed``: the initial
    point speeds plus what gravity adds falling onto the static bodies) would class every impact as resting
    contact, and one above the speed at which a body first lands on a plane (``Scene.first_landings``) that
    landing: either is a ``RestingSpeedWarning`` (one line, saying which dt or resting_speed would work).
    """
    import warnings

    from .collision.world import ContactSettings, default_resting_speed
    from .scene import RestingSpeedWarning

    g = np.asarray(scene.gravity, dtype=float) if "gravity" in scene.effects else np.zeros(3)
    given = getattr(scene.contact, "resting_speed", None)
    if given is not None:
        v_rest = float(given)
    elif method.name == "exact":
        v_rest = float(np.sqrt(2.0 * np.linalg.norm(g) * EXACT_BOUNCE_HEIGHT * length_scale(scene)))
    else:
        step = scene.dt if dt is None else dt
        v_rest = default_resting_speed(g, step)
        v_meet = scene.meeting_speed() if v_rest > 0.0 else 0.0
        landings = sorted(scene.first_landings(), key=lambda landing: landing[2]) if v_rest > 0.0 else []

        def advice(speed):  # a dt whose |g|·dt is below the speed and the slowest landing, to 3 digits rounded down
            speed = min([speed] + [landing[2] for landing in landings[:1]])
            dt_max = speed / float(np.linalg.norm(g))
            scale = 10.0 ** (math.floor(math.log10(dt_max)) - 2)
            return (f"use dt <= {math.floor(dt_max / scale) * scale:.3g} s, or set [contact] resting_speed below "
                    f"{speed:.3g} m/s")
        said = f"{scene.source}: the default resting speed |g|·dt = {v_rest:.3g} m/s (dt = {step:g} s) is above "
        if 0.0 < v_meet < v_rest:  # (v_meet = 0: nothing can ever meet, so nothing is misclassed)
            warnings.warn(RestingSpeedWarning(
                said + f"{v_meet:.3g} m/s, the fastest the bodies can meet (initial speeds and drop heights), so every "
                f"impact would be treated as resting contact; {advice(v_meet)}"), stacklevel=2)
        elif landings and landings[0][2] < v_rest:  # one landing at least would be a plastic one
            body, plane, speed = landings[0]
            warnings.warn(RestingSpeedWarning(
                said + f"{speed:.3g} m/s, the speed at which {body!r} first lands on {plane!r} (Scene.first_landings), "
                f"so that landing would be treated as resting contact, with no bounce; {advice(speed)}"), stacklevel=2)
    toi = getattr(scene.contact, "toi", None) or "root"
    mu = float(scene.contact.friction) if "friction" in scene.effects else 0.0
    # the acceleration level needs the integrator to evaluate the forces in its stages: the closed form
    # ("exact") and the splitting's exact kicks (which hold x, R fixed) cannot, and keep the velocity level
    persistent = getattr(scene.contact, "persistent", None) or "velocity"
    if method.name in ("exact", "splitting"):
        persistent = "velocity"
    return ContactSettings(restitution=scene.contact.restitution, toi=toi, resting_speed=v_rest, friction=mu,
                           off=frozenset(getattr(scene.contact, "off", frozenset())), persistent=persistent)


def _contact_stages(contact, method, how):
    """The stages of ``collision.world.advance``, from its own table (``world.COLUMN``) in the order it runs
    them; where the column moves the bodies, the motion ``_integrate_with_contact`` gives it (the
    integrator's step or solve, or the closed form for ``exact``)."""
    from .collision.world import COLUMN, exact_motion

    motion = exact_motion if method.name == "exact" else method.step or method.solve
    integrate = Stage("integrate", f"{method.name} ({how}): {method.summary}", motion)
    return [integrate if stage.run is None else Stage(stage.name, stage.explain(contact), stage.run)
            for stage in COLUMN]


def output_times(duration, output_dt):
    """0, output_dt, 2·output_dt, … up to ``duration``; the last interval is shorter if it does not divide."""
    n = math.floor(duration / output_dt * (1 + 1e-12))
    t = output_dt * np.arange(n + 1)
    if duration - t[-1] > 1e-12 * duration:
        t = np.append(t, duration)
    return t


# Limits on the size of one run: the samples must fit in memory (10⁷ samples of one body are ~2 GB),
# and the step count must be representable and finishable (10¹⁰ steps of 60 µs are a week).
MAX_SAMPLES = 10**7
MAX_STEPS = 10**10


@dataclass(frozen=True)
class Sampling:
    """The time grid of a run: checked dt and duration, output times t and fixed steps per interval."""

    dt: float
    duration: float
    output_dt: float
    t: np.ndarray  # (T,) output times, s
    steps: np.ndarray  # (T−1,) equal steps between consecutive outputs, each ≤ dt


def sampling(scene, dt=None, duration=None):
    """The checked time grid for ``scene`` with optional dt and duration overrides (SimulationError if bad:
    dt or duration not > 0, dt > duration, too many samples or steps).

    Output is sampled every ``scene.output_dt``, or every step if dt is larger.
    """
    dt = _positive(scene.dt if dt is None else dt, "dt")
    duration = _positive(scene.duration if duration is None else duration, "duration")
    if dt > duration:
        raise SimulationError(
            f"dt = {dt:g} s is larger than the duration {duration:g} s: the run would be one step of {duration:g} s "
            f"(2 samples); use dt <= duration (e.g. {duration / 100:.3g} s for 100 steps), or a longer duration")
    output_dt = max(scene.output_dt, dt)
    if not duration / output_dt <= MAX_SAMPLES:
        raise SimulationError(
            f"duration {duration:g} s sampled every {output_dt:g} s gives more than {MAX_SAMPLES:.0e} samples; "
            "use a larger output_dt or a shorter duration")
    if not duration / dt <= MAX_STEPS:
        raise SimulationError(f"duration {duration:g} s at dt {dt:g} s is more than {MAX_STEPS:.0e} steps")
    t = output_times(duration, output_dt)
    return Sampling(dt, duration, output_dt, t, _integrators.output_steps(t, dt))


def _positive(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not (
        math.isfinite(value) and value > 0
    ):
        raise SimulationError(f"{what} must be a finite number > 0 s, got {value!r}")
    return float(value)


def simulate(scene, integrator=None, dt=None, duration=None, progress=None, resume=None, **options):
    """Simulate ``scene`` and return its Trajectory.

    integrator : a name from ``reference.integrators.INTEGRATORS``; default the scene's, else "rk4"
    dt         : step of fixed-step integrators, s (default: the scene's); never exceeded
    duration   : s (default: the scene's)
    progress   : optional callable(steps_done) for progress display
    resume     : a Trajectory of an earlier run of this scene (same integrator, dt and options, from
                 ``Trajectory.load``) to continue from its last sample up to ``duration``: the result, its
                 samples and events followed by the new ones, is bit for bit the one straight run
    options    : integrator options (``adaptive``: rtol, atol, method)

    Output is sampled every ``scene.output_dt`` (or every step if dt is larger).
    """
    grid = sampling(scene, dt, duration)
    pipeline = build_pipeline(scene, integrator, dt=grid.dt, **options)
    start = _resume_point(resume, scene, pipeline, grid, options) if resume is not None else _Start.fresh(scene)
    t_run = grid.t[start.k:]
    memory = None
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported by _check_finite below
            if pipeline.contact is None:
                series = _integrators.integrate(
                    pipeline.integrator, pipeline.system, start.state, t_run, grid.dt,
                    progress=progress, stacked=True, taken=start.taken, **options,
                )
            else:
                states, memory, found = _integrate_with_contact(pipeline, start, t_run, grid.steps[start.k:],
                                                                progress, options)
                series = _integrators.StateSeries.of(states)
    except _integrators.IntegratorError as err:
        raise SimulationError(str(err)) from None
    except CollisionError as err:  # too many impacts in a step, exact with a torque, …: one line for the user
        raise SimulationError(str(err)) from None
    meta = {
        "scene": scene.name,
        "source": scene.source,
        "engine": "reference",
        "engine_version": __version__,
        "integrator": pipeline.integrator.name,
        "options": {k: v for k, v in options.items()},
        "dt": grid.dt,
        "max_step": float(np.max(np.diff(grid.t) / grid.steps)) if pipeline.integrator.fixed_step else None,
        "duration": grid.duration,
        "output_dt": grid.output_dt,
        "effects": list(scene.effects),
        "versions": package_versions(),
    }
    events = ()
    if memory is not None:
        c, tally = pipeline.contact, memory.tally
        meta["contact"] = {"restitution": c.restitution, "toi": c.toi, "resting_speed": c.resting_speed,
                           "friction": c.friction,
                           "impacts": tally.impacts, "stick_events": tally.stick_events,
                           "substeps": tally.substeps,
                           "max_residual": tally.max_residual, "narrow_phase_calls": tally.narrow_calls,
                           "position_corrections": tally.lifts}
        if c.persistent == "acceleration":  # what the projection onto the held contacts moved (at most)
            meta["contact"].update(max_projected_gap=tally.max_projected_gap,
                                   max_projected_speed=tally.max_projected_speed)
        if c.off:  # the mechanisms beyond the slide that were switched off
            meta["contact"]["off"] = sorted(c.off)
        if c.persistent != "velocity":  # (recorded only when not the default, so earlier files read the same)
            meta["contact"]["persistent"] = c.persistent
        events = start.events + tuple(found)
    carried = None
    if pipeline.integrator.fixed_step or memory is not None:  # what a resumed run needs to go on bit for bit
        stepped = grid.steps[start.k:] if pipeline.integrator.fixed_step else np.ones(len(t_run) - 1, dtype=int)
        carried = {"steps_taken": np.array(start.taken + int(stepped.sum()), dtype=np.int64)}
        if memory is not None:
            carried.update({"memory_" + k: v for k, v in memory.to_arrays().items()})
    if start.k:
        meta["resumed_at"] = float(grid.t[start.k])
        series = _integrators.StateSeries(*(np.concatenate([np.asarray(getattr(start.before, f))[:start.k], a])
                                            for f, a in zip(_integrators.StateSeries._fields, series)))
    model = pipeline.system.model
    # exact's L is one read-only row seen at every time (its conserved L₀): the trajectory gets its own array
    L = series.L if series.L.flags.owndata else np.array(series.L)
    traj = Trajectory(t=grid.t, x=series.x, R=series.R, p=series.p, L=L, names=tuple(model.names),
                      events=events, meta=meta, m=np.asarray(model.m), J0=np.asarray(model.J0), carried=carried)
    _check_finite(traj)
    return traj


def _integrate_with_contact(pipeline, start, t_out, steps, progress, options):
    """The loop with collisions (``integrators.march``), each step ``collision.world.advance`` with the
    contact memory carried from step to step beside the state. -> (states at t_out, the last memory, events)

    Fixed-step methods take their steps of ≤ dt; ``exact`` and ``adaptive`` take one step per output
    interval (the closed form, or one solve_ivp), each cut at every impact.
    """
    from .collision.world import ContactWorld, advance, exact_motion

    method = pipeline.integrator
    if method.fixed_step:
        def motion(system, state, h):
            return method.step(system, state, h)
    elif method.name == "exact":
        motion = exact_motion
        steps = np.ones(len(t_out) - 1, dtype=int)
    else:
        def motion(system, state, h):
            return method.solve(system, state, np.array([0.0, h]), h, **options)[-1]
        steps = np.ones(len(t_out) - 1, dtype=int)
    world = ContactWorld.of(pipeline.system, motion, pipeline.contact)
    events = []

    def step(state, memory, t, h):
        try:
            state, memory, found = advance(world, state, memory, t, h)
        except CollisionError as err:  # say when: "exact refuses" at 0.9 s is not the same as at 0 s
            raise type(err)(f"{err} (in the step from t = {t:.6g} s)") from None
        events.extend(found)
        return state, memory

    states, memory, _ = _integrators.march(step, start.state, t_out, steps, carry=start.memory, taken=start.taken,
                                           keep_on_so3=method.keep_on_so3 if method.keeps_so3 else None,
                                           progress=progress)
    return states, memory, events


@dataclass(frozen=True, eq=False)
class _Start:
    """Where a run starts: the index k of its first sample in the grid, the state there, the steps taken
    before it, the contact memory, and (resumed) the earlier run's samples and events."""

    k: int
    state: object
    taken: int = 0
    memory: object = None
    events: tuple = ()
    before: object = None  # the earlier Trajectory (resumed)

    @classmethod
    def fresh(cls, scene):
        if "contact" not in scene.effects:  # free flight never enters collision code
            return cls(0, scene.initial_state())
        from .collision.world import ContactMemory

        return cls(0, scene.initial_state(), memory=ContactMemory())


def check_resume(traj, scene, integrator=None, dt=None, duration=None, **options):
    """SimulationError if ``simulate(scene, integrator, dt, duration, resume=traj, **options)`` would refuse to
    continue ``traj`` (so a caller can say so before any progress is shown); else the sample it starts from."""
    grid = sampling(scene, dt, duration)
    pipeline = build_pipeline(scene, integrator, dt=grid.dt, **options)
    return _resume_point(traj, scene, pipeline, grid, options).k


def _resume_point(traj, scene, pipeline, grid, options):
    """The _Start of a run that continues ``traj`` (SimulationError if it cannot be continued bit for bit)."""
    from .collision.world import ContactMemory
    from .state import State

    meta = traj.meta or {}

    def refuse(why):
        raise SimulationError(f"cannot resume from the file of {meta.get('scene', '?')!r}: {why}")

    if meta.get("engine") != "reference":
        refuse(f"it was made by {meta.get('engine', 'an unknown engine')!r}; only reference runs can be resumed")
    if meta.get("scene") != scene.name:
        refuse(f"it is a run of {meta.get('scene')!r}, not of {scene.name!r}")
    method = pipeline.integrator
    if not method.fixed_step and pipeline.contact is None:
        refuse(f"{method.name} solves a free flight as a whole trajectory, which a continuation would not "
               "reproduce bit for bit; run it again with --duration")
    if traj.carried is None:
        refuse("it holds no continuation (written by an earlier version, or by a whole-trajectory method)")
    mismatched = [f"{key} {meta.get(key)!r} (now {now!r})" for key, now in (
        ("integrator", method.name), ("dt", grid.dt), ("output_dt", grid.output_dt), ("options", dict(options)))
        if meta.get(key) != now]
    if pipeline.contact is not None:  # the [contact] table as the run used it: ε, μ, toi, v_rest, switches off
        c, was = pipeline.contact, meta.get("contact") or {}
        mismatched += [f"[contact] {key} {was.get(key, default)!r} (now {now!r})" for key, now, default in (
            ("restitution", c.restitution, None), ("friction", c.friction, None), ("toi", c.toi, None),
            ("resting_speed", c.resting_speed, None), ("off", sorted(c.off), []))
            if was.get(key, default) != now]
    if mismatched:
        refuse("it was run with " + ", ".join(mismatched) + "; resume with the same settings")
    t = np.asarray(traj.t, dtype=float)
    k = len(t) - 1
    if len(grid.t) <= k + 1 or not np.array_equal(grid.t[:k + 1], t):
        if len(grid.t) <= k + 1 and np.array_equal(grid.t, t[:len(grid.t)]):
            refuse(f"it already reaches t = {t[-1]:g} s; ask for a longer --duration")
        refuse(f"its samples (to t = {t[-1]:g} s) are not the start of this run's output times (every "
               f"{grid.output_dt:g} s to {grid.duration:g} s): it ended between two outputs")
    state = State(x=traj.x[k], R=traj.R[k], p=traj.p[k], L=traj.L[k])
    carried = traj.carried
    memory = None
    if pipeline.contact is not None:
        arrays = {key[len("memory_"):]: v for key, v in carried.items() if key.startswith("memory_")}
        if not arrays:
            refuse("it holds no contact memory")
        try:
            memory = ContactMemory.from_arrays(arrays)
        except ValueError as err:
            refuse(str(err))
    return _Start(k, state, int(carried["steps_taken"]), memory, tuple(traj.events), traj)


def _check_finite(traj):
    """SimulationError at the first sample where the motion left double precision (NaN or inf), naming
    the bodies whose state did."""
    arrays = (traj.x, traj.R, traj.p, traj.L)
    with np.errstate(over="ignore", invalid="ignore"):  # one pass each: a NaN or an inf makes its sum non-finite,
        if all(math.isfinite(np.sum(a)) for a in arrays):  # and a sum that overflows falls through to the search
            return
    T, N = len(traj.t), len(traj.names)
    finite = np.ones((T, N), dtype=bool)
    for a in arrays:
        finite &= np.isfinite(a.reshape(T, N, -1)).all(axis=2)
    if not finite.all():
        k = int(np.argmin(finite.all(axis=1)))
        names = [traj.names[i] for i in np.flatnonzero(~finite[k])]
        which = f"body {names[0]!r}" if len(names) == 1 else "bodies " + ", ".join(map(repr, names))
        raise SimulationError(
            f"the state of {which} is no longer finite at t = {traj.t[k]:g} s (overflow: the step is too large "
            "for this integrator, or the scene's values are too extreme)")


def package_versions():
    """Versions of what made a result: python, numpy, scipy, and this package."""
    import scipy

    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "reference": __version__}


def total_steps(scene, dt=None, duration=None):
    """How many fixed steps ``simulate`` will take (for progress bars)."""
    return int(sampling(scene, dt, duration).steps.sum())
