"""Fingerprints of the built-in scenes: did a change of the code change any result, and by how much?

A refactoring that "changes no physics" should leave every built-in scene's run bit for bit as it was;
a change of round-off only should leave it within a few ulps (or, on a chaotic scene, within what the
chaos makes of a few ulps). This records each scene's run in one file and compares two such files::

    python -m validation.fingerprint write before.npz            # on the old code (e.g. a git worktree
    python -m validation.fingerprint write after.npz             #   on PYTHONPATH), then on the new
    python -m validation.fingerprint compare before.npz after.npz

``write`` simulates every built-in scene for min(its duration, ``--seconds``) with its own integrator
and dt and keeps x, R, p, L at every sample, the event times, kinds and v_rel before/after, and the
contact counters of ``meta["contact"]``; ``--persistent acceleration`` runs every scene with contact at the
acceleration level (a change to that level is then seen on all of them, not only on the scenes that name it). ``compare`` prints per scene "identical" or the largest absolute
difference of each array, and exits 1 if any scene differs (``--tolerance`` allows a difference).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

__all__ = ["record", "write", "compare", "main"]

STATE_FIELDS = ("x", "R", "p", "L")


def record(name, seconds=3.0, persistent=None):
    """The fingerprint of the built-in scene ``name``: {field: array} (state samples, events, counters);
    ``persistent`` ("velocity" | "acceleration"), if given, holds its resting contact at that level instead of
    the scene's own ([contact] persistent)."""
    import dataclasses

    from reference.simulate import simulate

    from .builtin import load

    scene = load(name)
    if persistent is not None and "contact" in scene.effects:
        scene = scene.replace(contact=dataclasses.replace(scene.contact, persistent=persistent))
    traj = simulate(scene, duration=min(scene.duration, seconds))
    out = {f: np.asarray(getattr(traj, f)) for f in STATE_FIELDS}
    out["t"] = np.asarray(traj.t)
    events = list(traj.events)
    out["event_time"] = np.array([e.time for e in events], dtype=float)
    out["event_kind"] = np.array([f"{e.kind} {e.classification}" for e in events], dtype=str)
    for field in ("impulse", "v_rel_before", "v_rel_after"):
        out[f"event_{field}"] = np.array([getattr(e, field) for e in events], dtype=float)
    out["contact"] = np.array(json.dumps(traj.meta.get("contact", {}), sort_keys=True, default=str))
    return out


def write(path, names=None, seconds=3.0, progress=print, persistent=None):
    """Fingerprint every built-in scene (or ``names``) into one .npz at ``path``, written whole (``persistent``:
    as ``record``)."""
    import io

    from .builtin import scene_names
    from .files import write_whole_bytes

    arrays = {}
    for name in names or scene_names():
        progress(f"  {name}")
        for field, value in record(name, seconds, persistent).items():
            arrays[f"{name}/{field}"] = value
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_whole_bytes(path, buffer.getvalue())


def compare(before, after, tolerance=0.0):
    """Rows (scene, verdict, {field: largest |difference|}) for two fingerprint files; verdict is
    "identical", "within" (every difference ≤ tolerance) or "differs"."""
    a, b = np.load(before), np.load(after)
    scenes = sorted({k.split("/")[0] for k in a.files} | {k.split("/")[0] for k in b.files})
    rows = []
    for scene in scenes:
        diffs, same = {}, True
        for field in sorted({k.split("/", 1)[1] for k in a.files + b.files if k.startswith(scene + "/")}):
            key = f"{scene}/{field}"
            if key not in a.files or key not in b.files:
                diffs[field], same = "missing", False
                continue
            x, y = a[key], b[key]
            if np.array_equal(x, y):
                continue
            same = False
            if x.shape != y.shape or x.dtype.kind not in "fc":
                diffs[field] = f"shape {x.shape} vs {y.shape}" if x.shape != y.shape else "changed"
            else:
                diffs[field] = float(np.nanmax(np.abs(x - y)))
        within = all(isinstance(d, float) and d <= tolerance for d in diffs.values())
        rows.append((scene, "identical" if same else ("within" if within else "differs"), diffs))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m validation.fingerprint", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("write", help="fingerprint the built-in scenes into FILE.npz")
    w.add_argument("path")
    w.add_argument("--scenes", nargs="+", default=None)
    w.add_argument("--seconds", type=float, default=3.0, help="simulate at most this long per scene (default 3)")
    w.add_argument("--persistent", choices=("velocity", "acceleration"), default=None,
                   help="hold resting contact at this level in every scene with contact (default: each scene's own)")
    c = sub.add_parser("compare", help="compare two fingerprint files")
    c.add_argument("before")
    c.add_argument("after")
    c.add_argument("--tolerance", type=float, default=0.0, help="largest absolute difference allowed (default 0)")
    args = parser.parse_args(argv)
    if args.command == "write":
        write(args.path, args.scenes, args.seconds, persistent=args.persistent)
        return 0
    rows = compare(args.before, args.after, args.tolerance)
    for scene, verdict, diffs in rows:
        detail = ", ".join(f"{f} {d:.3g}" if isinstance(d, float) else f"{f} {d}" for f, d in diffs.items())
        print(f"{scene:28s} {verdict}{': ' + detail if detail else ''}")
    changed = sum(v == "differs" for _, v, _ in rows)
    print(f"{len(rows) - changed} of {len(rows)} scenes {'identical' if not args.tolerance else 'within tolerance'}")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
