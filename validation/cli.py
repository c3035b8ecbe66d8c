"""The command line ``rigid``: simulate, scenes, derive, bench, report.

A bad input exits with status 2 and one line on stderr (no traceback); ``--json`` prints one JSON document
on stdout; long work shows progress on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

EXIT_BAD_INPUT = 2
EXIT_CHECK_FAILED = 1


class CLIError(Exception):
    """A user error with a one-line message."""


def _progress_bar(total, desc):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", file=sys.stderr, mininterval=0.5, leave=False)


def cmd_simulate(args):
    import reference as rb
    from reference.simulate import sampling, total_steps

    from . import builtin, engines

    scene = builtin.resolve(args.scene)
    options = {}
    if args.rtol is not None:
        options["rtol"] = args.rtol
    if args.atol is not None:
        options["atol"] = args.atol
    if args.engine != "reference" and (args.integrator or options):
        raise CLIError("--integrator, --rtol and --atol apply to --engine reference only "
                       f"(see `rigid simulate {args.scene} --engine {args.engine} --explain`)")
    sampling(scene, args.dt, args.duration)  # checks dt and duration before anything runs
    if args.explain:
        if args.engine != "reference":
            print(engines.explain(scene, args.engine))
            return 0
        pipeline = rb.build_pipeline(scene, args.integrator, **options)
        model = pipeline.system.model
        print(f"scene {scene.name!r} from {scene.source}: {model.n} bodies ({int(model.dynamic.sum())} moving), "
              f"effects {list(scene.effects) or '[] (free flight)'}")
        print(f"duration {args.duration or scene.duration} s, dt {args.dt or scene.dt} s, "
              f"output every {max(scene.output_dt, args.dt or scene.dt)} s")
        print(pipeline.explain())
        return 0
    if args.engine == "reference":
        pipeline = rb.build_pipeline(scene, args.integrator, **options)  # all checks before the progress bar
        bar = None
        if pipeline.integrator.fixed_step:
            bar = _progress_bar(total_steps(scene, args.dt, args.duration), f"{scene.name} ({pipeline.integrator.name})")
        try:
            traj = rb.simulate(scene, integrator=args.integrator, dt=args.dt, duration=args.duration,
                               progress=None if bar is None else bar.update, **options)
        finally:
            if bar is not None:
                bar.close()
    else:
        traj = engines.run(scene, engine=args.engine, dt=args.dt, duration=args.duration)
    if args.out:
        traj.save(args.out)
        print(f"wrote {args.out}", file=sys.stderr)
    _print_summary(traj, scene)
    return 0


def _print_summary(traj, scene):
    E = None
    if traj.J0 is not None:
        E = traj.kinetic_energy().sum(axis=1)  # T
        if "gravity" in scene.effects:  # + V = −Σ m g·x over the moving bodies
            m = np.where(np.isfinite(traj.m), traj.m, 0.0)
            E = E - np.einsum("n,tni,i->t", m, traj.x, np.asarray(scene.gravity, dtype=float))
    print(f"{traj.meta.get('scene')}: {len(traj.t)} samples, t = {traj.t[0]:g} … {traj.t[-1]:g} s, "
          f"engine {traj.meta.get('engine')}, integrator {traj.meta.get('integrator')}")
    for i, name in enumerate(traj.names):
        print(f"  {name:>16}: x(T) = {np.array2string(traj.x[-1, i], precision=6)} m, "
              f"L(T) = {np.array2string(traj.L[-1, i], precision=6)} kg m²/s")
    if E is not None and E[0] != 0:
        kind = "mechanical energy (T + V)" if "gravity" in scene.effects else "kinetic energy"
        print(f"  {kind}: E(end)/E(0) − 1 = {E[-1] / E[0] - 1:.3e}")


def cmd_scenes(args):
    from . import builtin

    for name, description in builtin.describe():
        first = description.strip().splitlines()[0] if description.strip() else ""
        print(f"{name:<22} {first}")
    return 0


def cmd_derive(args):
    import derivations

    results = derivations.run_all(progress=(lambda name: print(f"  {name}", file=sys.stderr)) if not args.json else None)
    if args.markdown:
        from reference.trajectory import write_text_atomic

        write_text_atomic(args.markdown, derivations.markdown(results))
        print(f"wrote {args.markdown}", file=sys.stderr)
    if args.json:
        print(json.dumps(derivations.to_json(results), indent=2))
    else:
        print(f"{'name':<36} {'topic':<40} {'holds':<6} {'numeric':<8} {'time':>7}")
        for r in results:
            num = "-" if r.numeric_check is None else ("ok" if r.numeric_check else "FAIL")
            flag = "yes" if r.holds else "NO"
            print(f"{r.name:<36} {r.topic[:40]:<40} {flag:<6} {num:<8} {r.seconds:6.2f}s"
                  + ("   (erratum)" if r.erratum else ""))
        print(f"{sum(r.holds for r in results)}/{len(results)} hold; "
              f"{sum(1 for r in results if r.erratum)} errata; see docs/errata.md")
    failed = [r for r in results if not r.holds or r.numeric_check is False]
    return EXIT_CHECK_FAILED if failed else 0


def cmd_bench(args):
    from . import bench

    if args.steps < 1:
        raise CLIError(f"--steps must be a whole number >= 1, got {args.steps}")
    progress = None if args.json else (lambda what: print(f"  timing {what}", file=sys.stderr))
    rows = bench.bench(steps=args.steps, progress=progress)
    if args.json:
        from reference.simulate import package_versions

        print(json.dumps({"bench": rows, "versions": package_versions()}, indent=2))
    else:
        print(bench.format_table(rows))
    return 0


def cmd_report(args):
    from . import report

    path = report.write_report(args.out, only=args.only)
    print(f"wrote {path}", file=sys.stderr)
    return 0


class _OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (exit 2), like every other bad input."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser():
    from reference.integrators import INTEGRATORS

    parser = _OneLineParser(prog="rigid", description="Rigid-body reference simulator and validation suite")
    sub = parser.add_subparsers(dest="command", required=True)

    sim = sub.add_parser("simulate", help="simulate a scene (a TOML file or a built-in name)")
    sim.add_argument("scene")
    sim.add_argument("--engine", default="reference", choices=["reference", "pybullet", "mujoco"])
    sim.add_argument("--integrator", choices=list(INTEGRATORS), default=None)
    sim.add_argument("--dt", type=float, default=None, help="step, s (default: the scene's)")
    sim.add_argument("--duration", type=float, default=None, help="s (default: the scene's)")
    sim.add_argument("--rtol", type=float, default=None, help="adaptive only")
    sim.add_argument("--atol", type=float, default=None, help="adaptive only")
    sim.add_argument("--out", default=None, help="write the trajectory to FILE.npz")
    sim.add_argument("--explain", action="store_true", help="print the pipeline's stages and why, then stop")
    sim.set_defaults(func=cmd_simulate)

    sc = sub.add_parser("scenes", help="list the built-in scenes")
    sc.set_defaults(func=cmd_scenes)

    de = sub.add_parser("derive", help="run every derivation check")
    de.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    de.add_argument("--markdown", metavar="FILE", default=None,
                    help="also write the derivations page (docs/derivations.md is made this way)")
    de.set_defaults(func=cmd_derive)

    be = sub.add_parser("bench", help="what a step costs per integrator, for 1 and for 64 bodies")
    be.add_argument("--steps", type=int, default=2000, help="steps per measurement (default 2000)")
    be.add_argument("--json", action="store_true")
    be.set_defaults(func=cmd_bench)

    rep = sub.add_parser("report", help="the main job: the report with figures")
    rep.add_argument("--out", default="docs/report", help="folder (default: docs/report)")
    rep.add_argument("--only", default=None, help="make only this section (see the report's index)")
    rep.set_defaults(func=cmd_report)
    return parser


def main(argv=None):
    from reference.scene import SceneError
    from reference.simulate import SimulationError

    from .engines import EngineError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (SceneError, SimulationError, EngineError, CLIError) as err:
        print(f"rigid {args.command}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as err:
        print(f"rigid {args.command}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"rigid {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
