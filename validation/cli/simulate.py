"""``rigid simulate`` and ``rigid scenes``: run one scene and print its summary (and its contact events).

    rigid simulate SCENE [--engine E] [--integrator NAME] [--bodies multibody|maximal] [--set KEY=VALUE ...]
                         [--dt S] [--duration S] [--out FILE.npz] [--explain] [--events]
    rigid scenes
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import UserError

# The classifications of a contact event (``reference.collision.impulse``), in the order a summary lists them.
EVENT_CLASSES = ("colliding", "resting", "separating", "stick")  # stick: a slide that stopped (friction)


def register(sub):
    from reference.integrators import INTEGRATORS

    sim = sub.add_parser("simulate", help="simulate a scene (a TOML file or a built-in name)")
    sim.add_argument("scene")
    sim.add_argument("--engine", default="reference", choices=["reference", "pybullet", "mujoco"])
    sim.add_argument("--integrator", default=None,
                     help=f"reference: {', '.join(INTEGRATORS)} (default: the scene's); mujoco: "
                          "euler, implicit, implicitfast, rk4 (default rk4); pybullet has one")
    sim.add_argument("--bodies", default=None, help="pybullet only: multibody (default, btMultiBody) | maximal "
                                                    "(btRigidBody)")
    sim.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                     help="an engine setting (repeatable); `--explain` with --engine lists them")
    sim.add_argument("--dt", type=float, default=None, help="step, s (default: the scene's)")
    sim.add_argument("--duration", type=float, default=None, help="s (default: the scene's)")
    sim.add_argument("--rtol", type=float, default=None, help="adaptive only")
    sim.add_argument("--atol", type=float, default=None, help="adaptive only")
    sim.add_argument("--out", default=None, help="write the trajectory to FILE.npz")
    sim.add_argument("--resume", default=None, metavar="FILE.npz",
                     help="continue the reference run saved in FILE.npz (by --out) from its last sample up to "
                          "--duration: the result is bit for bit one straight run (integrator, dt and options "
                          "default to the file's)")
    sim.add_argument("--explain", action="store_true", help="print the pipeline's stages and why, then stop")
    sim.add_argument("--events", action="store_true",
                     help="after the summary, print every contact event (time, bodies, kind, classification, "
                          "point, normal, v_rel before and after, impulse)")
    sim.set_defaults(func=cmd_simulate)

    sc = sub.add_parser("scenes", help="list the built-in scenes")
    sc.set_defaults(func=cmd_scenes)


def _progress_bar(total, desc):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", file=sys.stderr, mininterval=0.5, leave=False)


def cmd_simulate(args):
    from reference.integrators import INTEGRATORS

    import reference as rb
    from reference.simulate import check_resume, sampling, total_steps

    from .. import builtin, engines

    scene = builtin.resolve(args.scene)
    options = {}
    if args.rtol is not None:
        options["rtol"] = args.rtol
    if args.atol is not None:
        options["atol"] = args.atol
    if args.engine == "reference":
        if args.integrator is not None and args.integrator not in INTEGRATORS:
            raise UserError(f"unknown integrator {args.integrator!r} for --engine reference; allowed: "
                            f"{', '.join(INTEGRATORS)}")
        if args.bodies is not None or args.settings:
            given = "--bodies" if args.bodies is not None else "--set"
            raise UserError(f"{given} applies to --engine pybullet or mujoco only (see --help)")
    else:
        if options:
            raise UserError("--rtol and --atol apply to --engine reference only "
                            f"(see `rigid simulate {args.scene} --engine {args.engine} --explain`)")
        engine_options = engines.cli_options(args.engine, args.integrator, args.bodies, args.settings)
    resume = None
    if args.resume is not None:
        if args.engine != "reference":
            raise UserError("--resume continues a reference run only (engines keep no memory to continue from)")
        resume = _load_resume(args.resume)
        args.integrator = args.integrator or resume.meta.get("integrator")
        args.dt = args.dt if args.dt is not None else resume.meta.get("dt")
        options = options or dict(resume.meta.get("options") or {})
    grid = sampling(scene, args.dt, args.duration)  # checks dt and duration before anything runs
    if args.explain:
        if args.engine != "reference":
            print(engines.explain(scene, args.engine, dt=args.dt, **engine_options))
            return 0
        pipeline = rb.build_pipeline(scene, args.integrator, dt=args.dt, **options)
        model = pipeline.system.model
        print(f"scene {scene.name!r} from {scene.source}: {model.n} bodies ({int(model.dynamic.sum())} moving), "
              f"effects {list(scene.effects) or '[] (free flight)'}")
        print(f"duration {args.duration or scene.duration} s, dt {args.dt or scene.dt} s, "
              f"output every {max(scene.output_dt, args.dt or scene.dt)} s")
        print(pipeline.explain())
        return 0
    if args.engine == "reference":
        pipeline = rb.build_pipeline(scene, args.integrator, dt=args.dt, **options)  # all checks before the progress bar
        bar = None
        done = 0 if resume is None else int(grid.steps[:check_resume(resume, scene, args.integrator, args.dt,
                                                                     args.duration, **options)].sum())
        if pipeline.integrator.fixed_step:
            bar = _progress_bar(total_steps(scene, args.dt, args.duration) - done,
                                f"{scene.name} ({pipeline.integrator.name})")
        try:
            traj = rb.simulate(scene, integrator=args.integrator, dt=args.dt, duration=args.duration,
                               progress=None if bar is None else bar.update, resume=resume, **options)
        finally:
            if bar is not None:
                bar.close()
    else:
        traj = engines.run(scene, engine=args.engine, dt=args.dt, duration=args.duration, **engine_options)
        for note in traj.meta.get("approximate", []):
            print(f"approximate in {args.engine}: {note}", file=sys.stderr)
    if args.out:
        traj.save(args.out)
        print(f"wrote {args.out}", file=sys.stderr)
    _print_summary(traj, scene)
    if args.events:
        print(events_table(traj.events))
    return 0


def _load_resume(path):
    """The Trajectory saved in ``path``, or one UserError line saying why it cannot be read."""
    import reference as rb

    try:
        return rb.Trajectory.load(path)
    except FileNotFoundError:
        raise UserError(f"--resume {path}: no such file") from None
    except (OSError, ValueError, KeyError) as err:
        raise UserError(f"--resume {path}: not a trajectory file written by `rigid simulate --out` ({err})") from None


def _print_summary(traj, scene):
    print(f"{traj.meta.get('scene')}: {len(traj.t)} samples, t = {traj.t[0]:g} … {traj.t[-1]:g} s, "
          f"engine {traj.meta.get('engine')}, integrator {traj.meta.get('integrator')}")
    static = _static(traj, scene)
    for i, name in enumerate(traj.names):
        if static[i]:  # its p and L only hold the reactions it absorbed: a student would read them as motion
            print(f"  {name:>16}: x = {np.array2string(traj.x[-1, i], precision=6)} m, static (never moves; "
                  "the contact reactions it takes up are not shown as momentum)")
            continue
        print(f"  {name:>16}: x(T) = {np.array2string(traj.x[-1, i], precision=6)} m, "
              f"L(T) = {np.array2string(traj.L[-1, i], precision=6)} kg m²/s")
    line = energy_line(traj, scene)
    if line:
        print("  " + line)
    if "contact" in traj.meta:
        print("  " + contact_summary(traj.events, traj.meta["contact"]))


def _static(traj, scene):
    """Per body: static (infinite mass, a plane, or ``static = true``)?"""
    if traj.m is not None:
        return [not np.isfinite(m) for m in traj.m]
    return [b.static or b.shape == "plane" for b in scene.bodies]


def energy_scale(traj, scene):
    """(E_scale in J, what it is): a size of the run's energy that does not depend on where z = 0 is, as E(0)
    does through V = −m g·x: the larger of the run's largest kinetic energy T_max and, under gravity,
    Σ m|g|ρ over the moving bodies (ρ: a body's reach from its centre of mass, so m|g|ρ lifts it by its own
    size), which a body at rest still has."""
    from reference.collision.shapes import from_spec

    T_max = float(np.max(traj.kinetic_energy().sum(axis=1)))
    lift = 0.0
    g = float(np.linalg.norm(scene.acting_gravity))
    if g > 0.0:
        shapes = scene.model().shapes
        lift = sum(float(m) * g * from_spec(shapes[i]).bounding_radius
                   for i, m in enumerate(traj.m) if np.isfinite(m))
    if T_max >= lift:
        return T_max, "the largest kinetic energy of the run"
    return lift, "Σ m|g|ρ over the moving bodies, ρ the reach from the centre of mass"


def energy_line(traj, scene):
    """The summary's energy line: ΔE = E(end) − E(0) in J (independent of where V = 0 is), and ΔE over
    ``energy_scale`` (E(0) itself is not a scale: moving z = 0 changes it at will). None without J0."""
    from ..compare import mechanical_energy

    if traj.J0 is None:
        return None
    E = mechanical_energy(scene, traj)  # T + V
    kind = "mechanical energy (T + V)" if "gravity" in scene.effects else "kinetic energy"
    change = float(E[-1] - E[0])
    scale, what = energy_scale(traj, scene)
    if not scale > 0.0:
        return f"{kind}: ΔE = E(end) − E(0) = {change:.6g} J (nothing moves)"
    return (f"{kind}: ΔE = E(end) − E(0) = {change:.6g} J = {change / scale:.3e} E_scale, "
            f"E_scale = {scale:.6g} J ({what})")


def contact_summary(events, contact):
    """One line: events by classification, first and last event time, max residual, resting speed.

    events  : the Trajectory's events
    contact : ``traj.meta["contact"]`` (restitution, toi, resting_speed, max_residual, …)
    """
    counts = {c: sum(1 for e in events if e.classification == c) for c in EVENT_CLASSES}
    if not counts["stick"]:
        del counts["stick"]  # frictionless runs read as before
    other = len(events) - sum(counts.values())
    parts = [f"{n} {c}" for c, n in counts.items()] + ([f"{other} other"] if other else [])
    when = (f"first at t = {events[0].time:.9g} s, last at t = {events[-1].time:.9g} s" if events
            else "none recorded")
    return (f"contact: {len(events)} events ({', '.join(parts)}); {when}; "
            f"max complementarity residual {contact.get('max_residual', float('nan')):.2e} m/s; "
            f"resting speed {contact.get('resting_speed', float('nan')):.3g} m/s; "
            f"ε = {contact.get('restitution', float('nan')):g}"
            + ("" if not events else " (--events prints them all)"))


# Columns of the events table: header, width, and how a value is written. Times to 1e-9 s, the precision the
# exact integrator's impact times are checked to; velocities and impulses to 7 significant digits.
def _vec(v):
    return "(" + ", ".join(f"{float(c):+.6f}" for c in v) + ")" if len(v) else "—"


EVENT_COLUMNS = (
    ("#", 5, None),
    ("impact", 6, None),  # which simultaneous impact and round (validation.events)
    ("round", 7, None),
    ("time [s]", 14, lambda e: f"{e.time:.9f}"),
    ("bodies (A, B)", 24, lambda e: f"{e.bodies[0]}, {e.bodies[1]}"),
    ("kind", 14, lambda e: e.kind),
    ("class", 11, lambda e: e.classification or "—"),
    ("point [m]", 33, lambda e: _vec(e.point)),
    ("normal B→A", 33, lambda e: _vec(e.normal)),
    ("v_rel⁻ [m/s]", 14, lambda e: f"{e.v_rel_before:+.6e}"),
    ("v_rel⁺ [m/s]", 14, lambda e: f"{e.v_rel_after:+.6e}"),
    ("Δp [N s]", 13, lambda e: f"{e.impulse:.6e}"),
)


def events_table(events):
    """Every event, one line each, under a header that says what an impact and its rounds are (plain text,
    fixed-width columns; ``validation.events`` labels the rows)."""
    import textwrap

    from ..events import ROUNDS_EXPLAINED, impact_rounds

    if not events:
        return "events: none recorded"
    labels = impact_rounds(events)
    impacts = len({n for n, _ in labels if n is not None})
    header = "  ".join(f"{h:>{w}}" if h in ("#", "impact") else f"{h:<{w}}" for h, w, _ in EVENT_COLUMNS)
    lines = [f"events: {len(events)} in {impacts} impact{'s' if impacts != 1 else ''}",
             *textwrap.wrap(ROUNDS_EXPLAINED, width=110, initial_indent="  ", subsequent_indent="  "),
             header.rstrip()]
    for k, (e, (impact, round_)) in enumerate(zip(events, labels), 1):
        cells = [f"{k:>{EVENT_COLUMNS[0][1]}}", f"{impact if impact is not None else '—':>{EVENT_COLUMNS[1][1]}}",
                 f"{round_ or '—':<{EVENT_COLUMNS[2][1]}}"]
        cells += [f"{fmt(e):<{w}}" for _, w, fmt in EVENT_COLUMNS[3:]]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)


def cmd_scenes(args):
    from .. import builtin

    for name, description in builtin.describe():
        first = description.strip().splitlines()[0] if description.strip() else ""
        print(f"{name:<22} {first}")
    return 0
