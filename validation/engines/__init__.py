"""Engine adapters: the same scene in pybullet and MuJoCo, returned as the reference's ``Trajectory``.

    traj = run(scene, engine="mujoco")             # or "pybullet", or "reference"
    print(explain(scene, "pybullet"))              # how each scene parameter is mapped, and what is not

Every engine is sampled at the reference's output times, ``output_times(duration, max(output_dt, dt))``,
with ``output_steps`` equal steps of at most dt between two outputs, and returns the same arrays
(t, x, R, p, L: world frame, L about the COM), so every metric and plot works on every engine.

The translation shared by both engines, in one place (the code in ``translation.py``):

* **The engine's body frame is the principal frame of J0.** Write J0 = V diag(I) Vᵀ (columns of V: the
  principal axes in body coordinates, det V = +1). The engine's body then has the diagonal inertia
  diag(I) and the orientation Q = R V; its shape is turned by Vᵀ inside it, so it sits where the scene
  says. Back in our frame, R = Q Vᵀ. This is how a full (non-diagonal) J0 reaches pybullet, which takes
  only a diagonal, and it makes MuJoCo's per-dof damping exact (see ``mujoco_adapter``).
* **Angular velocity** is handed over in the world frame, ω = J⁻¹ L; back, L = Q diag(I) Qᵀ ω.
* **Momentum** p = m v, with the COM at the engine body's origin.
* **Static bodies** are not created in the engine in free flight (no "contact"): nothing can act on or be
  acted on by them. With "contact" they are the engine's fixed geometry. Either way they are recorded at
  their fixed pose with p = L = 0, as the reference does.
* **Contact and friction** go through each engine's own contact model, with the scene's restitution and
  friction mapped as each adapter states; what an engine only approximates is listed in the trajectory's
  ``meta["approximate"]`` (and printed by ``explain``), never run silently as something else.

Each adapter module provides a session class ``Session(scene, model, state0, **options)`` with
``advance(h, k)`` (k steps of h seconds), ``state()`` (a ``reference.state.State`` of all bodies),
``settings`` (a dict for ``meta``) and ``close()``, plus ``explain(scene, **options)`` and ``version()``.
``run`` is the one sampling loop that drives them.
"""

from __future__ import annotations


import numpy as np

__all__ = ["ENGINES", "EngineError", "run", "explain", "principal_frames", "SUPPORTED_EFFECTS"]

ENGINES = ("reference", "pybullet", "mujoco")

# What the adapters can represent: these effects (contact and friction through each engine's own contact
# model, which only approximates the scene's: see each adapter's ``approximate``).
SUPPORTED_EFFECTS = ("gravity", "damping", "contact", "friction")


from ..errors import EngineError  # noqa: E402  (defined below the engines, the CLI and the report)
from .translation import principal_frames  # noqa: E402, F401  (public here; the adapters import translation)


# --- the one entry point ---------------------------------------------------------------------------------


def run(scene, engine="reference", dt=None, duration=None, **options):
    """Simulate ``scene`` in ``engine`` and return a ``reference.trajectory.Trajectory``.

    engine   : "reference" (``reference.simulate``), "pybullet" or "mujoco"
    dt       : step, s (default: the scene's); the engines take exactly this step (the last interval to
               ``duration`` is split into equal steps ≤ dt, as the reference does)
    duration : s (default: the scene's)
    options  : "reference": passed to ``reference.simulate`` (integrator, rtol, …);
               "mujoco": integrator = "rk4" (default) | "euler" | "implicit" | "implicitfast" (MuJoCo's own
               names "RK4", "Euler" too), settings = {name: value} (``mujoco_adapter.SETTINGS``);
               "pybullet": bodies = "multibody" (default, btMultiBody) | "maximal" (btRigidBody; the older
               maximal_coordinates=True means the same), settings = {name: value}
               (``pybullet_adapter.SETTINGS``)

    The trajectory's meta records the engine, its version, every setting (``engine_settings``; the ones
    given in ``engine_settings["given"]``), what the engine can only approximate (``approximate``: a list of
    sentences, empty if nothing) and, with contact, the deepest penetration over all steps.

    Raises EngineError (one line) for an unknown engine, option or setting, or a scene the engine cannot
    represent.
    """
    if engine == "reference":
        import reference as rb

        return rb.simulate(scene, dt=dt, duration=duration, **options)
    adapter = _adapter(engine)
    from reference.simulate import SimulationError, package_versions, sampling
    from reference.trajectory import Trajectory

    try:
        grid = sampling(scene, dt, duration)  # the reference's checks and time grid
    except SimulationError as err:
        raise EngineError(str(err)) from None
    check_supported(scene, engine)
    dt, duration, output_dt, t, steps = grid.dt, grid.duration, grid.output_dt, grid.t, grid.steps

    model = scene.model()
    state0 = scene.initial_state()

    session = adapter.Session(scene, model, state0, dt=dt, **options)
    try:
        states = [session.state()]
        for gap, k in zip(np.diff(t), steps):
            session.advance(gap / k, int(k))  # k equal steps of h = gap/k ≤ dt
            states.append(session.state())
        settings = dict(session.settings)
        penetration = session.max_penetration
        unstable_at = getattr(session, "unstable_at", None)
    finally:
        session.close()

    versions = package_versions()
    versions[engine] = adapter.version()
    meta = {
        "scene": scene.name,
        "source": scene.source,
        "engine": engine,
        "engine_version": adapter.version(),
        "integrator": settings.pop("integrator"),
        "engine_settings": settings,
        "options": {k: v for k, v in options.items() if k != "settings"},
        "approximate": list(session.approximate),
        "dt": dt,
        "max_step": float(np.max(np.diff(t) / steps)),
        "duration": duration,
        "output_dt": output_dt,
        "effects": list(scene.effects),
        "versions": versions,
    }
    if unstable_at is not None:
        meta["engine_unstable_at"] = unstable_at  # the engine reset a state that blew up (MuJoCo), by then
    if "contact" in scene.effects:
        meta["engine_contact"] = {"max_penetration": penetration, "restitution": scene.contact.restitution,
                                  "friction": scene.contact.friction if "friction" in scene.effects else 0.0}
    return Trajectory.from_states(t, states, model.names, model=model, meta=meta)


def explain(scene, engine, **options):
    """How each scene parameter is mapped for ``engine`` with ``options`` (as ``run`` takes them), and what it
    cannot represent or only approximates (text, several lines)."""
    if engine == "reference":
        import reference as rb

        return rb.build_pipeline(scene).explain()
    adapter = _adapter(engine)
    lines = [f"scene {scene.name!r} in {engine} ({_version_or_missing(adapter)})"]
    problem = _unsupported(scene, engine)
    if problem:
        lines.append(f"CANNOT RUN: {problem}")
    lines += adapter.explain(scene, **options)
    return "\n".join(lines)


def cli_options(engine, integrator=None, bodies=None, assignments=()):
    """``run``'s options from the command line's --integrator, --bodies and --set KEY=VALUE (checked here).

    Raises EngineError (one line, listing what is allowed) for an integrator, body kind or setting the
    engine does not have.
    """
    from .settings import parse_assignment

    adapter = _adapter(engine)
    options = {}
    if integrator is not None:
        if engine != "mujoco":
            raise EngineError(f"{engine} has one integrator (semi-implicit Euler): --integrator does not apply")
        adapter._integrator_name(integrator)  # checks
        options["integrator"] = integrator.lower()
    if bodies is not None:
        if engine != "pybullet":
            raise EngineError(f"--bodies applies to pybullet only (multibody | maximal), not to {engine}")
        options["bodies"] = adapter._body_kind(bodies, None)
    settings = {}
    for text in assignments:
        try:
            key, value = parse_assignment(text)
        except ValueError as err:
            raise EngineError(str(err)) from None
        settings[key] = value
    if settings:
        from .settings import resolve

        resolve(engine, adapter.SETTINGS, settings)  # checks every one before anything runs
        options["settings"] = settings
    return options


# --- shared checks and frames ------------------------------------------------------------------------------


def check_supported(scene, engine):
    """Raise EngineError unless every effect of ``scene`` can be represented."""
    problem = _unsupported(scene, engine)
    if problem:
        raise EngineError(f"{engine}: scene {scene.name!r}: {problem}")


def _unsupported(scene, engine):
    extra = [e for e in scene.effects if e not in SUPPORTED_EFFECTS]
    if extra:
        return f"effects {extra} are not supported by the {engine} adapter (supported: {', '.join(SUPPORTED_EFFECTS)})"
    return None


def _adapter(engine):
    if engine == "mujoco":
        from . import mujoco_adapter

        return mujoco_adapter
    if engine == "pybullet":
        from . import pybullet_adapter

        return pybullet_adapter
    raise EngineError(f"unknown engine {engine!r}; known: {', '.join(ENGINES)}")


def _version_or_missing(adapter):
    try:
        return adapter.version()
    except ImportError:
        return "not installed"
