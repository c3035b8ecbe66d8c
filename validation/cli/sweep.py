"""``rigid sweep``: what accuracy costs in time — every method over a range of steps against the exact motion.

    rigid sweep SCENE [--engines mujoco pybullet] [--repeats N] [--json] [--out DIR]
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys

from ..errors import UserError

CSV_COLUMNS = ("method", "engine", "dt", "rtol", "seconds", "orientation_error", "energy_error", "quantity_error")


def register(sub):
    sw = sub.add_parser("sweep", help="work-precision: every integrator and engine over a range of steps, "
                                      "error against the exact motion and wall time")
    sw.add_argument("scene", help="a TOML file or a built-in name (free flight: an exact motion is needed)")
    sw.add_argument("--engines", nargs="*", default=["mujoco", "pybullet"], choices=["mujoco", "pybullet"])
    sw.add_argument("--repeats", type=int, default=2, help="timed runs per point after a warm-up (default 2)")
    sw.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    sw.add_argument("--out", default=None, help="write sweep-SCENE.json, .csv and .png into DIR")
    sw.set_defaults(func=cmd_sweep)


def cmd_sweep(args):
    from .. import builtin, sweep
    from ..compare import clean
    from ..files import save_figure, write_whole
    from reference.simulate import package_versions

    if args.repeats < 1:
        raise UserError(f"--repeats must be a whole number >= 1, got {args.repeats}")
    scene = builtin.resolve(args.scene)
    try:
        result = sweep.sweep(scene, engines=tuple(args.engines), repeats=args.repeats,
                             progress=lambda m: print(f"  {m}", file=sys.stderr, flush=True))
    except ValueError as err:
        raise UserError(str(err)) from None
    result["versions"] = package_versions()
    result = clean(result)  # strict JSON: a value not measured is null
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        base = os.path.join(args.out, f"sweep-{scene.name}")
        write_whole(base + ".json", json.dumps(result, indent=1, allow_nan=False) + "\n")
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for p in result["points"]:
            writer.writerow({k: "" if p.get(k) is None else p[k] for k in CSV_COLUMNS})
        write_whole(base + ".csv", buf.getvalue())
        save_figure(sweep.figure(result), base + ".png")
        print(f"wrote {base}.json, .csv and .png", file=sys.stderr)
    if args.json:
        print(json.dumps(result, indent=1, allow_nan=False))
    else:
        print(sweep.format_table(result))
    return 0
