"""Where the contact step's time goes, stage by stage of its column (``rigid bench --only profile``).

    rows = profile(piles.pile(4, duration=0.2), "symplectic_euler")   # one run under cProfile
    print(format_profile(rows))

The step (``reference.collision.world.advance``) is a column of stages; this runs one scene under Python's
profiler and reads, from the profiler's caller table, the time spent in each stage *called from the column*
(a stage's own callees included), and then the time of the solvers inside them wherever they are called
from. The profiler slows Python code by about 1.5–2× and numpy's kernels not at all, so the shares are those
of a profiled run: read them as where to look, not as absolute costs (the bench's other sections time runs
without it).
"""

from __future__ import annotations

import cProfile
import pstats
import time

__all__ = ["STAGES", "INSIDE", "profile", "format_profile"]

# (label, file, function) of the stages ``world.advance`` calls, in the column's order
STAGES = (
    ("broad phase", "broad_phase.py", "candidates"),
    ("contacts now (steps 2, 3)", "world.py", "_touching"),
    ("impacts (steps 4-6, rounds)", "world.py", "_respond"),
    ("resting forces (friction, the normal LCP)", "world.py", "_resting_forces"),
    ("motion (free, or under the resting forces)", "simulate.py", "motion"),
    ("first event (time of impact, rocking)", "world.py", "_first_event"),
    ("stops inside the step", "world.py", "_record_stops"),
)
# (label, file, function) of the work inside the stages, wherever it is called from
INSIDE = (
    ("Coulomb's law, active set (solve_coulomb)", "friction.py", "solve_coulomb"),
    ("  slip directions (Newton)", "friction.py", "_slip_directions"),
    ("  indeterminate share (Clarabel)", "friction.py", "_redistribute"),
    ("  projected Gauss-Seidel fallback", "friction.py", "_projected_gauss_seidel"),
    ("impact restitution phase friction", "friction.py", "restitution_friction"),
    ("time of impact per pair (first_contact)", "time_of_impact.py", "first_contact"),
    ("narrow phase: distance", "narrow_phase.py", "distance"),
    ("narrow phase: contacts", "narrow_phase.py", "pair_contacts"),
)
COLUMN = ("world.py", "advance")


def _find(stats, filename, function):
    """The profiler's keys (file, line, function) whose file ends with ``filename`` and whose name is ``function``."""
    return [key for key in stats if key[0].endswith("/" + filename) and key[2] == function]


def profile(scene, integrator, duration=None):
    """Run ``scene`` with ``integrator`` under cProfile: a list of rows {"label", "kind" ("stage" | "inside" |
    "total"), "seconds", "calls", "share"} (share of the column's time), the run's wall time included as the
    "total" row (profiled)."""
    from reference.simulate import simulate

    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.enable()
    simulate(scene, integrator, duration=duration)
    profiler.disable()
    wall = time.perf_counter() - start
    stats = pstats.Stats(profiler).stats  # key -> (primitive calls, calls, own time, cumulative, callers)
    column = _find(stats, *COLUMN)
    total = sum(stats[k][3] for k in column)
    rows = [{"label": "the column (world.advance), profiled", "kind": "total", "seconds": total,
             "calls": sum(stats[k][1] for k in column), "share": 1.0},
            {"label": "the whole run (simulate), profiled", "kind": "total", "seconds": wall, "calls": 1,
             "share": wall / total if total else float("nan")}]
    for label, filename, function in STAGES:  # only what the column calls directly
        seconds = calls = 0
        for key in _find(stats, filename, function):
            for caller, (_, n, _, cumulative) in stats[key][4].items():
                if caller in column:
                    seconds, calls = seconds + cumulative, calls + n
        rows.append({"label": label, "kind": "stage", "seconds": seconds, "calls": calls,
                     "share": seconds / total if total else float("nan")})
    for label, filename, function in INSIDE:
        keys = _find(stats, filename, function)
        seconds, calls = sum(stats[k][3] for k in keys), sum(stats[k][1] for k in keys)
        rows.append({"label": label, "kind": "inside", "seconds": seconds, "calls": calls,
                     "share": seconds / total if total else float("nan")})
    return rows


def format_profile(rows, title=""):
    """A text table of ``profile``'s rows."""
    width = max(len(r["label"]) for r in rows)
    lines = [title] if title else []
    lines.append(f"{'stage':<{width}}  {'seconds':>8}  {'share':>6}  {'calls':>7}")
    for kind, heading in (("total", None), ("stage", "the column's stages (each with what it calls)"),
                          ("inside", "inside the stages (wherever called; nested rows are part of the one above)")):
        if heading:
            lines.append(f"-- {heading}")
        for r in (r for r in rows if r["kind"] == kind):
            lines.append(f"{r['label']:<{width}}  {r['seconds']:8.2f}  {100 * r['share']:5.1f}%  {r['calls']:7d}")
    return "\n".join(lines)
