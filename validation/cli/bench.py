"""``rigid bench``: what a step costs, beside MuJoCo on the same bodies, and the accuracy race.

    rigid bench [--only steps|growth|resting|contact|effects|race|switches|contact-scale …] [--counts N …]
                [--steps N] [--repeats N] [--json]
    rigid bench --only contact-scale [--scenes pile tower row mixed column] [--counts N …] [--column-counts N …]
                [--integrators NAME …] [--persistent LEVEL …] [--duration S] [--cap S] [--plot FILE.png]
                [--openblas-unset-too] [--json]
    rigid bench --only profile [--scenes pile …] [--counts N …] [--integrators NAME …] [--duration S]
    rigid bench --only persistent [--repeats N] [--json]

Sections (default: all but ``contact-scale``, ``profile`` and ``persistent``): ``steps`` µs per step of every
integrator for 1 and 64 bodies;
``growth`` N free boxes under gravity against ``mj_step`` with the fitted exponent, then the user's path (``simulate`` on 1000 of
them: its loop and set-up beside the bare step, and over ``mj_step``); ``resting`` N spheres, and N cubes, resting on a plane
against MuJoCo; ``contact`` what declaring contact costs for bodies apart; ``effects`` the same bodies with
and without each effect; ``race`` who reaches 1e-6 rad first on the torque-free scenes; ``switches`` each mechanism
of the contact step beyond the slide on a scene where it acts, on against off (``validation.beyond``);
``contact-scale`` (not in the default run: it takes minutes, and up to --cap per run of ours) piles of 4 … 72
boxes, a tower of 10 cubes, a row of 100 boxes, mixed spheres and boxes, and columns of 1 … 15 spheres between
four walls (``validation.piles``), ours beside MuJoCo and pybullet (``--plot``: the piles' and the columns' wall
time against N), each run of ours in a child process and bounded in wall time; ``profile`` (also only when
named) one run of ours per scene, count and integrator under Python's profiler: the time of each stage of the
contact step's column and of the solvers inside them (``validation.profile``); ``persistent`` (also only when
named: a couple of minutes) what ``[contact] persistent = "acceleration"`` costs beside "velocity" and beside
MuJoCo and pybullet on a box pivoting on its edge and a ball round a block's edge, with each run's error against
the independent answer (``bench.persistent_costs``, ``validation.persistent``). Figures are printed, never
asserted.
The text ends with the versions they belong to; a section whose timed runs are too short to measure a cost
(``bench.noise_note``: a timed run under 1 ms, or one repeat of a run under 0.5 s) says so under its table, and in
``--json`` under "noise".

BLAS threads: ``python -m validation.cli`` runs BLAS on one thread unless RIGID_BLAS_THREADS is "all" or a
number (``validation.parallel.pin_blas_threads_for_cli``); the JSON says under "blas" what this run had.
"""

from __future__ import annotations

import json
import sys

from ..errors import UserError

BLAS_NOTE = ("BLAS threads: `python -m validation.cli` runs numpy's and scipy's OpenBLAS on one thread (runs that "
             "share the cores would otherwise fight); set RIGID_BLAS_THREADS=all to leave BLAS as it starts (a thread "
             "per core), or RIGID_BLAS_THREADS=N for N threads. --json reports what the run had under \"blas\".")

SECTIONS = ("steps", "growth", "resting", "contact", "effects", "race", "switches", "contact-scale", "profile",
            "persistent")
ONLY_WHEN_NAMED = ("contact-scale", "profile", "persistent")  # minutes of runs (issue 22)
DEFAULT_SECTIONS = tuple(s for s in SECTIONS if s not in ONLY_WHEN_NAMED)


def register(sub):
    from .. import piles  # the section's defaults (numpy only: the simulator is imported when a bench runs)

    be = sub.add_parser("bench", help="µs per step per integrator and beside MuJoCo's mj_step for N = 1 … 10000 bodies, "
                                      "resting contact, and the accuracy race",
                        description="Cost per step and scaling, beside MuJoCo in the same run (ratios). Sections: "
                                    "all but contact-scale, profile and persistent by default; those only when "
                                    "named with --only (minutes: contact-scale bounds each run of ours by --cap).",
                        epilog=BLAS_NOTE)
    be.add_argument("--only", nargs="+", choices=SECTIONS, default=None,
                    help="run only these sections (default: all but contact-scale, profile and persistent, which "
                         "run only when named here)")
    be.add_argument("--counts", nargs="+", type=int, default=None,
                    help="body counts for growth and resting (default 1 10 100 1000 10000, and 10 100 1000); "
                         "boxes per pile for contact-scale (default 4 9 18 36 72)")
    scale = be.add_argument_group("contact-scale", "piles, a tower, a row and mixed bodies; ours bounded per run")
    scale.add_argument("--scenes", nargs="+", choices=piles.KINDS, default=None,
                       help="which scenes (default: all: " + " ".join(piles.KINDS) + ")")
    scale.add_argument("--column-counts", nargs="+", type=int, default=None, metavar="N",
                       help="spheres per column (default " + " ".join(map(str, piles.COLUMN_COUNTS)) + ")")
    scale.add_argument("--plot", default=None, metavar="FILE.png",
                       help="also draw the wall time per simulated second against N of the piles and the columns")
    scale.add_argument("--integrators", nargs="+", default=None, metavar="NAME",
                       help="our fixed-step integrators (default " + " ".join(piles.BENCH_INTEGRATORS) + ")")
    scale.add_argument("--persistent", nargs="+", choices=("velocity", "acceleration"), default=None,
                       metavar="LEVEL",
                       help="run ours with [contact] persistent at each of these levels (velocity, acceleration; "
                            "default: each scene's own, the velocity level), each its own row 'ours NAME, LEVEL'")
    scale.add_argument("--duration", type=float, default=piles.BENCH_DURATION, metavar="S",
                       help=f"simulated seconds per run (default {piles.BENCH_DURATION:g}; the issue's figures: 1)")
    scale.add_argument("--cap", type=float, default=piles.BENCH_CAP, metavar="S",
                       help=f"wall seconds per run of ours from its first step (default {piles.BENCH_CAP:g}); a run "
                            "over it is reported as 'over the cap at t = ... s'")
    scale.add_argument("--openblas-unset-too", action="store_true",
                       help="also re-run the section in a child process with OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE "
                            "unset, and report both (the kernel each ran: threadpoolctl)")
    be.add_argument("--steps", type=int, default=2000, help="steps per measurement of 'steps' and 'contact' (default 2000)")
    be.add_argument("--repeats", type=int, default=3,
                    help="timed runs per point, after a warm-up; the minimum is kept (default 3); "
                         "contact-scale: runs of each engine around ours, the fastest kept")
    be.add_argument("--json", action="store_true")
    be.set_defaults(func=cmd_bench)


def cmd_bench(args):
    from .. import bench, race

    for name in ("steps", "repeats"):
        if getattr(args, name) < 1:
            raise UserError(f"--{name} must be a whole number >= 1, got {getattr(args, name)}")
    if args.counts is not None and min(args.counts) < 1:
        raise UserError(f"--counts must be whole numbers >= 1, got {args.counts}")
    if args.column_counts is not None and min(args.column_counts) < 1:
        raise UserError(f"--column-counts must be whole numbers >= 1, got {args.column_counts}")
    sections = args.only or DEFAULT_SECTIONS
    if "contact-scale" in sections or "profile" in sections:
        _check_contact_scale(args)
    progress = lambda what: print(f"  timing {what}", file=sys.stderr, flush=True)  # noqa: E731
    doc, text, noise = {}, [], {}

    def judged(section, key, repeats):  # the section's figures, and a line under them if they are noise
        note = bench.noise_note(section, bench.shortest_runs(section, doc[key]), repeats)
        if note:
            noise[key] = note
            text[-1] += "\n" + note

    if "steps" in sections:
        doc["bench"] = bench.bench(steps=args.steps, progress=progress, repeats=args.repeats)
        text.append(bench.format_table(doc["bench"]))
        judged("steps", "bench", args.repeats)
    if "growth" in sections:
        doc["growth"] = bench.free_growth(counts=args.counts or bench.GROWTH_COUNTS, repeats=args.repeats,
                                          progress=progress)
        text.append(bench.format_growth(doc["growth"], "N free boxes under gravity, dt = 1e-3"))
        judged("growth", "growth", args.repeats)
        doc["simulate_path"] = bench.simulate_path(repeats=args.repeats, progress=progress)
        text.append(bench.format_simulate_path(doc["simulate_path"]))
        judged("simulate_path", "simulate_path", args.repeats)
    if "resting" in sections:
        doc["resting"] = bench.resting_growth(counts=args.counts or bench.RESTING_COUNTS, repeats=args.repeats,
                                              progress=progress)
        text.append(bench.format_growth(doc["resting"], "N spheres resting on a plane (contact)", per_body=True))
        judged("resting", "resting", args.repeats)
        doc["resting_boxes"] = bench.resting_growth(counts=args.counts or bench.RESTING_COUNTS, repeats=args.repeats,
                                                    progress=progress, shape="box")
        text.append(bench.format_growth(doc["resting_boxes"], "N cubes resting flat on a plane, four corners each "
                                        "(contact)", per_body=True))
        judged("resting", "resting_boxes", args.repeats)
    if "contact" in sections:
        doc["contact"] = bench.contact_overhead(steps=args.steps, progress=progress)
        text.append(bench.format_contact_table(doc["contact"]))
        judged("contact", "contact", bench.CONTACT_REPEATS)
    if "effects" in sections:
        doc["effects"] = bench.effect_costs(repeats=args.repeats, progress=progress)
        text.append(bench.format_effect_costs(doc["effects"]))
        judged("effects", "effects", args.repeats)
    if "race" in sections:
        doc["race"] = race.race(repeats=args.repeats, progress=progress)
        text.append(race.format_race(doc["race"]))
        judged("race", "race", args.repeats)
    if "switches" in sections:
        from .. import beyond

        doc["switches"] = beyond.measure(repeats=args.repeats, progress=progress)
        text.append(beyond.format_switches(doc["switches"]))
        judged("switches", "switches", args.repeats)
    if "contact-scale" in sections:
        _contact_scale(args, doc, text, progress)
    if "profile" in sections:
        _profile(args, doc, text, progress)
    if "persistent" in sections:
        doc["persistent"] = bench.persistent_costs(repeats=args.repeats, progress=progress)
        text.append(bench.format_persistent_costs(doc["persistent"]))
        judged("persistent", "persistent", args.repeats)
    doc["versions"] = versions()
    doc["blas"] = blas_info()
    doc["noise"] = noise
    if args.json:
        from ..compare import clean

        print(json.dumps(clean(doc), indent=2, allow_nan=False))
    else:
        print("\n\n".join(text))
        print("\nversions: " + ", ".join(f"{name} {v}" for name, v in doc["versions"].items()))
        if noise:
            print(f"{len(noise)} section(s) measured too briefly to be costs (NOISE above): "
                  "compare figures only from runs without that line")
    return 0


def _check_contact_scale(args):
    from reference.integrators import INTEGRATORS

    for name in args.integrators or ():
        if name not in INTEGRATORS or not INTEGRATORS[name].fixed_step:
            fixed = [n for n, it in INTEGRATORS.items() if it.fixed_step]
            raise UserError(f"--integrators: {name!r} is not a fixed-step integrator; use one of {', '.join(fixed)}")
    for name in ("duration", "cap"):
        value = getattr(args, name)
        if not value > 0 or value == float("inf"):
            raise UserError(f"--{name} must be a number of seconds > 0, got {value}")


def _contact_scale(args, doc, text, progress):
    """The contact-scale section, and with --openblas-unset-too the same again in a child process with both
    OPENBLAS variables unset (its JSON under "contact_scale_openblas_unset")."""
    from .. import bench

    options = {"kinds": args.scenes or bench.SCALE_KINDS, "counts": args.counts or bench.SCALE_PILES,
               "column_counts": args.column_counts or bench.SCALE_COLUMNS,
               "integrators": args.integrators or bench.SCALE_INTEGRATORS, "duration": args.duration,
               "cap": args.cap, "repeats": args.repeats, "levels": tuple(args.persistent or (None,))}
    doc["contact_scale"] = bench.contact_scale(**options, progress=progress)
    text.append(bench.format_contact_scale(doc["contact_scale"]))
    if args.plot:
        bench.plot_contact_scale(doc["contact_scale"], args.plot)
        text[-1] += f"\nfigure: {args.plot}"
    if not args.openblas_unset_too:
        return
    was = {k: v for k, v in doc["contact_scale"]["openblas_env"].items() if v is not None}
    if not was:
        text[-1] += ("\n--openblas-unset-too: neither " + " nor ".join(bench.OPENBLAS_ENV) + " is set here: the run "
                     "above is already the one without them")
        doc["contact_scale_openblas_unset"] = None
        return
    progress("contact-scale again, with " + " and ".join(was) + " unset (a child process)")
    rerun = bench.contact_scale_without_openblas_env(options)
    doc["contact_scale_openblas_unset"] = rerun
    text.append(bench.format_contact_scale(rerun, title="contact at scale, OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE "
                                                         "unset"))


def _profile(args, doc, text, progress):
    """The profile section: for each scene kind of --scenes (default: pile), each of --counts (default 4) and each
    of --integrators (default symplectic_euler), one run of --duration under the profiler (``validation.profile``)."""
    from .. import piles, profile

    doc["profile"] = []
    for kind in args.scenes or ("pile",):
        for n in (args.counts or (4,)) if kind in ("pile", "mixed") else (None,):
            scene = getattr(piles, kind)(n, duration=args.duration) if n else getattr(piles, kind)(duration=args.duration)
            for integrator in args.integrators or ("symplectic_euler",):
                progress(f"profiling {scene.name}, {integrator}, {args.duration:g} s")
                rows = profile.profile(scene, integrator)
                doc["profile"].append({"scene": scene.name, "integrator": integrator, "duration": args.duration,
                                       "rows": rows})
                text.append(profile.format_profile(rows, f"where the time goes: {scene.name}, {integrator}, "
                                                         f"{args.duration:g} s simulated (under cProfile)"))


def blas_info():
    """The BLAS libraries of this process, their threads and kernels (``validation.parallel.blas_info``), or a
    sentence if threadpoolctl is missing."""
    try:
        from ..parallel import blas_info as info

        return info()
    except ImportError as err:
        return f"unknown: {err}"


def versions():
    """The versions the figures belong to: Python, numpy, scipy, the reference, and MuJoCo if installed."""
    from reference.simulate import package_versions

    out = dict(package_versions())
    try:
        from ..engines import mujoco_adapter

        out["mujoco"] = mujoco_adapter.version()
    except ImportError:
        out["mujoco"] = "not installed"
    return out
