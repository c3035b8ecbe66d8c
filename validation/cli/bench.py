"""``rigid bench``: what a step costs, beside MuJoCo on the same bodies, and the accuracy race.

    rigid bench [--only steps|growth|resting|contact|effects|race|switches …] [--counts N …] [--steps N] [--repeats N] [--json]

Sections (default: all): ``steps`` µs per step of every integrator for 1 and 64 bodies; ``growth`` N free
boxes under gravity against ``mj_step`` with the fitted exponent, then the user's path (``simulate`` on 1000 of
them: its loop and set-up beside the bare step, and over ``mj_step``); ``resting`` N spheres, and N cubes, resting on a plane
against MuJoCo; ``contact`` what declaring contact costs for bodies apart; ``effects`` the same bodies with
and without each effect; ``race`` who reaches 1e-6 rad first on the torque-free scenes; ``switches`` each mechanism
of the contact step beyond the slide on a scene where it acts, on against off (``validation.beyond``). Figures are
printed, never asserted.
The text ends with the versions they belong to; a section whose timed runs are too short to measure a cost
(``bench.noise_note``: a timed run under 1 ms, or one repeat of a run under 0.5 s) says so under its table, and in
``--json`` under "noise".
"""

from __future__ import annotations

import json
import sys

from ..errors import UserError

SECTIONS = ("steps", "growth", "resting", "contact", "effects", "race", "switches")


def register(sub):
    be = sub.add_parser("bench", help="µs per step per integrator and beside MuJoCo's mj_step for N = 1 … 10000 bodies, "
                                      "resting contact, and the accuracy race")
    be.add_argument("--only", nargs="+", choices=SECTIONS, default=None, help="run only these sections")
    be.add_argument("--counts", nargs="+", type=int, default=None,
                    help="body counts for growth and resting (default 1 10 100 1000 10000, and 10 100 1000)")
    be.add_argument("--steps", type=int, default=2000, help="steps per measurement of 'steps' and 'contact' (default 2000)")
    be.add_argument("--repeats", type=int, default=3,
                    help="timed runs per point, after a warm-up; the minimum is kept (default 3)")
    be.add_argument("--json", action="store_true")
    be.set_defaults(func=cmd_bench)


def cmd_bench(args):
    from .. import bench, race

    for name in ("steps", "repeats"):
        if getattr(args, name) < 1:
            raise UserError(f"--{name} must be a whole number >= 1, got {getattr(args, name)}")
    if args.counts is not None and min(args.counts) < 1:
        raise UserError(f"--counts must be whole numbers >= 1, got {args.counts}")
    sections = args.only or SECTIONS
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
    doc["versions"] = versions()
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
