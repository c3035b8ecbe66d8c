"""The simulation loop, built from what the scene declares and nothing else.

    init state s(t0)
    loop:
        accumulate forces f, τ of the declared effects
        integrate ṡ over one step (the chosen integrator)
        [contact] find time of impact → contacts → classify by v_rel → impulses     (not in this version)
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
from .dynamics import System
from .effects import Damping, Gravity
from .trajectory import Trajectory

__all__ = ["SimulationError", "Pipeline", "build_pipeline", "simulate", "DEFAULT_INTEGRATOR"]

DEFAULT_INTEGRATOR = "rk4"
__version__ = "0.1.0"


class SimulationError(ValueError):
    """A simulation that cannot run as asked (bad dt or duration, unknown integrator, unsupported effect)."""


@dataclass(frozen=True)
class Stage:
    name: str
    why: str


@dataclass(frozen=True, eq=False)
class Pipeline:
    """What one step will do: the force effects, the integrator, and the stages run and skipped."""

    system: System
    integrator: _integrators.Integrator
    stages: tuple  # Stage, in order
    skipped: tuple  # Stage: what is not run, and why

    def explain(self):
        lines = [f"integrator: {self.integrator.name} — {self.integrator.summary}"]
        lines += ["stages per step:"]
        lines += [f"  {k}. {s.name}: {s.why}" for k, s in enumerate(self.stages, 1)]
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


def build_pipeline(scene, integrator=None):
    """The stages that ``simulate`` will run for ``scene``, each with its reason."""
    name = integrator or scene.integrator or DEFAULT_INTEGRATOR
    try:
        method = _integrators.get(name)
    except _integrators.IntegratorError as err:
        raise SimulationError(str(err)) from None
    if "contact" in scene.effects:
        raise SimulationError(
            f"scene {scene.name!r} declares 'contact': collision handling is not implemented in this version "
            "(free flight only: effects 'gravity' and 'damping')"
        )
    system = System(scene.model(), _force_effects(scene))
    stages, skipped = [], []
    if system.effects:
        for e in system.effects:
            stages.append(Stage("accumulate forces", e.explain + " (declared in effects)"))
    else:
        skipped.append(Stage("accumulate forces", "no force effect declared: f = 0, τ = 0 (free flight)"))
    how = "whole trajectory at once" if not method.fixed_step else "fixed step"
    stages.append(Stage("integrate", f"{method.name} ({how}): {method.summary}"))
    stages.append(Stage("record", "state at each output time"))
    for effect in ("gravity", "damping"):
        if effect not in scene.effects:
            skipped.append(Stage(effect, "not declared in effects: never computed"))
    skipped.append(
        Stage("collision detection and response", "'contact' not declared: collision code is never entered")
    )
    return Pipeline(system, method, tuple(stages), tuple(skipped))


def output_times(duration, output_dt):
    """0, output_dt, 2·output_dt, … up to ``duration``; the last interval is shorter if it does not divide."""
    n = math.floor(duration / output_dt * (1 + 1e-12))
    t = output_dt * np.arange(n + 1)
    if duration - t[-1] > 1e-12 * duration:
        t = np.append(t, duration)
    return t


def _positive(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not (
        math.isfinite(value) and value > 0
    ):
        raise SimulationError(f"{what} must be a finite number > 0 s, got {value!r}")
    return float(value)


def simulate(scene, integrator=None, dt=None, duration=None, progress=None, **options):
    """Simulate ``scene`` and return its Trajectory.

    integrator : a name from ``reference.integrators.INTEGRATORS``; default the scene's, else "rk4"
    dt         : step of fixed-step integrators, s (default: the scene's); never exceeded
    duration   : s (default: the scene's)
    progress   : optional callable(steps_done) for progress display
    options    : integrator options (``adaptive``: rtol, atol, method)

    Output is sampled every ``scene.output_dt`` (or every step if dt is larger).
    """
    dt = _positive(scene.dt if dt is None else dt, "dt")
    duration = _positive(scene.duration if duration is None else duration, "duration")
    pipeline = build_pipeline(scene, integrator)
    output_dt = max(scene.output_dt, dt)
    t = output_times(duration, output_dt)
    try:
        states = _integrators.integrate(
            pipeline.integrator, pipeline.system, scene.initial_state(), t, dt, progress=progress, **options
        )
    except _integrators.IntegratorError as err:
        raise SimulationError(str(err)) from None
    steps = _integrators.output_steps(t, dt)
    meta = {
        "scene": scene.name,
        "source": scene.source,
        "engine": "reference",
        "engine_version": __version__,
        "integrator": pipeline.integrator.name,
        "options": {k: v for k, v in options.items()},
        "dt": dt,
        "max_step": float(np.max(np.diff(t) / steps)) if pipeline.integrator.fixed_step else None,
        "duration": duration,
        "output_dt": output_dt,
        "effects": list(scene.effects),
        "versions": package_versions(),
    }
    return Trajectory.from_states(t, states, pipeline.system.model.names, model=pipeline.system.model, meta=meta)


def package_versions():
    """Versions of what made a result: python, numpy, scipy, and this package."""
    import scipy

    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "reference": __version__}


def total_steps(scene, dt=None, duration=None):
    """How many fixed steps ``simulate`` will take (for progress bars)."""
    dt = _positive(scene.dt if dt is None else dt, "dt")
    duration = _positive(scene.duration if duration is None else duration, "duration")
    t = output_times(duration, max(scene.output_dt, dt))
    return int(_integrators.output_steps(t, dt).sum())
