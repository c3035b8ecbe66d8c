"""``rigid compare``: one scene (or all) in the reference and every engine configuration, side by side.

    rigid compare SCENE|--all [--engines mujoco pybullet] [--set ENGINE:KEY=VALUE ...] [--out DIR] [--json]
                  [--jobs N] [--scheduler ADDRESS]
                  [--save-baseline | --check-baseline] [--baselines DIR]
"""

from __future__ import annotations

import json
import os
import sys

from ..errors import EXIT_CHECK_FAILED, UserError
from .common import add_parallel_arguments, check_parallel_arguments

BASELINES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "baselines")


def register(sub):
    co = sub.add_parser("compare", help="a scene in the reference and every engine configuration: errors "
                                        "against the exact answer, plots, regression baselines")
    co.add_argument("scene", nargs="?", help="a TOML file or a built-in name (or --all)")
    co.add_argument("--all", action="store_true", help="every built-in scene")
    co.add_argument("--engines", nargs="+", default=["mujoco", "pybullet"], choices=["mujoco", "pybullet"])
    co.add_argument("--set", dest="settings", action="append", default=[], metavar="ENGINE:KEY=VALUE",
                    help="an engine setting for every configuration of that engine (repeatable), e.g. "
                         "mujoco:impratio=10 or pybullet:numSolverIterations=10")
    co.add_argument("--out", default=None, metavar="DIR",
                    help="write per scene a plot (PNG) and the table (JSON) into DIR (made if it is not there)")
    co.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    group = co.add_mutually_exclusive_group()
    group.add_argument("--save-baseline", action="store_true",
                       help="write every engine's metrics, with each run's dt, duration and settings, to "
                            "BASELINES/<engine>-<version>.json")
    group.add_argument("--check-baseline", action="store_true",
                       help="a verdict per engine row: every setting that changed (reported as such) and every "
                            "metric that moved beyond its tolerance; exit 1 if any did (or an engine has no "
                            "baseline)")
    co.add_argument("--baselines", default=BASELINES, help=f"the baseline directory (default {BASELINES})")
    add_parallel_arguments(co)
    co.set_defaults(func=cmd_compare)


def cmd_compare(args):
    from .. import builtin, compare

    if args.all == bool(args.scene):
        raise UserError("give one SCENE or --all (not both, not neither)")
    names = [name for name, _ in builtin.describe()] if args.all else [args.scene]
    scenes = [builtin.resolve(name) for name in names]  # every scene checked before anything runs
    overrides = parse_overrides(args.settings, args.engines)
    check_parallel_arguments(args)
    if args.out:
        make_folder(args.out)  # before the runs, not after them
    from ..parallel import default_jobs, run_tasks

    jobs = args.jobs if args.jobs is not None else default_jobs()
    if jobs == 1 and args.scheduler is None:
        def progress(message):
            print(f"  {message}", file=sys.stderr, flush=True)

        results = []
        for k, scene in enumerate(scenes, 1):
            print(f"[{k}/{len(scenes)}] {scene.name}", file=sys.stderr, flush=True)
            results.append(compare.compare(scene, engines=tuple(args.engines), progress=progress, overrides=overrides))
    else:
        where = f"the Dask cluster at {args.scheduler}" if args.scheduler else f"{min(jobs, len(scenes))} processes"
        print(f"comparing {len(scenes)} scene(s) on {where} (wall times share the machine)", file=sys.stderr)
        results = run_tasks(compare.compare_task, [(scene, tuple(args.engines), overrides) for scene in scenes],
                            jobs=jobs, scheduler=args.scheduler,
                            progress=lambda done, total, task: print(f"[{done}/{total}] {task[0].name} done",
                                                                     file=sys.stderr, flush=True))
    status = 0
    document = {"results": [compare.serialisable(r) for r in results]}
    verdicts = {}
    if args.check_baseline:
        changes, notes = compare.check_baseline(results, args.baselines)
        verdicts = compare.baseline_verdicts(results, changes, args.baselines)
        document["baseline"] = {"notes": notes, "changes": [c._asdict() for c in changes]}
        for doc, result in zip(document["results"], results):
            for row in doc["rows"]:
                row["baseline"] = verdicts[result["scene"]][row["label"]]
        if changes or any("no baseline stored" in n for n in notes):
            status = EXIT_CHECK_FAILED
    for scene, result in zip(scenes, results):
        if args.out:
            write_scene(result, scene, args.out)
        if not args.json:
            print(compare.format_table(result, verdicts.get(result["scene"]) if args.check_baseline else None))
            print()
    if args.save_baseline:
        paths = compare.save_baseline(results, args.baselines)
        document["baselines_written"] = paths
        for path in paths:
            print(f"wrote {path}", file=sys.stderr)
    if args.check_baseline:
        for note in notes:
            print(note, file=sys.stderr)
        if not args.json:
            print(format_changes(changes))
    if args.json:
        print(json.dumps(compare.clean(document), indent=1, allow_nan=False))
    return status


def parse_overrides(assignments, engines):
    """``["mujoco:impratio=10", ...]`` → {"mujoco": {"impratio": "10"}}, each checked against the engine's settings."""
    from ..engines import cli_options

    out = {}
    for text in assignments:
        engine, sep, rest = text.partition(":")
        if not sep or engine not in ("mujoco", "pybullet"):
            raise UserError(f"--set takes ENGINE:KEY=VALUE with ENGINE mujoco or pybullet, got {text!r}")
        if engine not in engines:
            raise UserError(f"--set {text!r}: {engine} is not among --engines {' '.join(engines)}")
        options = cli_options(engine, assignments=[rest])  # checks the key and the value
        out.setdefault(engine, {}).update(options["settings"])
    return out


def format_changes(changes):
    """What differs from the baseline: first each configuration that ran with another dt, duration or setting
    (a changed setting, not a regression; the metrics it moved listed under it), then the metrics that moved
    with everything else the same (regressions)."""
    if not changes:
        return "baseline: every setting as stored and every metric within its tolerance"
    row_of = lambda c: (c.scene, c.configuration, c.engine, c.version)  # noqa: E731
    changed = {}
    for c in changes:
        if c.kind == "setting":
            changed.setdefault(row_of(c), []).append(c)
    lines = []
    if changed:
        lines.append(f"baseline: {len(changed)} configuration(s) ran with changed settings — changed settings, not "
                     "metric regressions (scene, configuration: setting old -> new; the metrics they moved below)")
        for (scene, label, engine, version), settings in changed.items():
            lines.append(f"  {scene}, {label} ({engine} {version}): settings changed: "
                         + "; ".join(f"{c.metric}: {c.old!r} -> {c.new!r}" for c in settings))
            for c in changes:
                if c.kind == "metric" and row_of(c) == (scene, label, engine, version):
                    lines.append(f"    moved with them: {c.metric}: {c.old!r} -> {c.new!r}")
    regressions = [c for c in changes if c.kind != "setting" and row_of(c) not in changed]
    if regressions:
        lines.append(f"baseline: {len(regressions)} metric(s) moved beyond tolerance with the same settings "
                     "(scene, configuration, metric: old -> new)")
        for c in regressions:
            lines.append(f"  {c.scene}, {c.configuration} ({c.engine} {c.version}), {c.metric}: {c.old!r} -> {c.new!r}")
    return "\n".join(lines)


def make_folder(out):
    """Create the folder ``out`` (and its parents) unless it is there, and check that a file can be written in
    it: one UserError line if not, before any run."""
    import tempfile

    if os.path.exists(out) and not os.path.isdir(out):
        raise UserError(f"--out {out}: is a file, not a folder")
    try:
        os.makedirs(out, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, suffix=".probe")
    except OSError as err:
        raise UserError(f"--out {out}: cannot write there ({err.strerror})") from None
    os.close(fd)
    os.unlink(probe)


def write_scene(result, scene, out):
    """DIR/<scene>.png (the overlay plot) and DIR/<scene>.json (the table), each written whole."""
    from .. import compare
    from ..files import save_figure, write_whole
    from ..plots import comparison_figure

    path = os.path.join(out, f"{scene.name}.png")
    save_figure(comparison_figure(result, scene), path)
    write_whole(os.path.join(out, f"{scene.name}.json"),
                json.dumps(compare.serialisable(result), indent=1, allow_nan=False) + "\n")
    print(f"wrote {path} and {scene.name}.json", file=sys.stderr)
