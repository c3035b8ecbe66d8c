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

__all__ = ["stages", "inside", "profile", "format_profile"]


def _key(function):
    """The profiler's key of a Python function: (file, first line, name)."""
    code = function.__code__
    return code.co_filename, code.co_firstlineno, code.co_name


def stages():
    """(name, keys) of the column's stages, from its own table (``world.COLUMN``), in the order it runs them; the
    stage the integrator runs (``world.motion``, no function of the column's) is the pipeline's ``motion``."""
    from reference.collision.world import COLUMN

    return [(s.name, [_key(s.run)] if s.run is not None else None) for s in COLUMN]


def inside():
    """(label, function) of the work inside the stages, wherever it is called from (nested labels indented)."""
    from reference.collision import friction, narrow_phase, time_of_impact

    return [("Coulomb's law, active set (solve_coulomb)", friction.solve_coulomb),
            ("  slip directions (Newton)", friction._slip_directions),
            ("  indeterminate share (Clarabel)", friction._redistribute),
            ("  projected Gauss-Seidel fallback", friction._projected_gauss_seidel),
            ("impact restitution phase friction", friction.restitution_friction),
            ("time of impact per pair (first_contact)", time_of_impact.first_contact),
            ("narrow phase: distance", narrow_phase.distance),
            ("narrow phase: contacts", narrow_phase.pair_contacts)]


def profile(scene, integrator, duration=None):
    """Run ``scene`` with ``integrator`` under cProfile: a list of rows {"label", "kind" ("stage" | "inside" |
    "total"), "seconds", "calls", "share"} (share of the column's time), the run's wall time included as the
    "total" row (profiled)."""
    from reference.collision.world import advance
    from reference.simulate import simulate

    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.enable()
    simulate(scene, integrator, duration=duration)
    profiler.disable()
    wall = time.perf_counter() - start
    stats = pstats.Stats(profiler).stats  # key -> (primitive calls, calls, own time, cumulative, callers)
    column = _key(advance)
    total, column_calls = (stats[column][3], stats[column][1]) if column in stats else (0.0, 0)

    def row(label, kind, seconds, calls):
        return {"label": label, "kind": kind, "seconds": seconds, "calls": calls,
                "share": seconds / total if total else float("nan")}

    rows = [row("the column (world.advance), profiled", "total", total, column_calls),
            row("the whole run (simulate), profiled", "total", wall, 1)]
    for name, keys in stages():  # only what the column calls directly
        if keys is None:  # the integrator's motion: the pipeline's function of that name
            keys = [k for k in stats if k[0].endswith("/reference/simulate.py") and k[2] == "motion"]
        called = [stats[k][4][column] for k in keys if k in stats and column in stats[k][4]]
        rows.append(row(name, "stage", sum(c[3] for c in called), sum(c[1] for c in called)))
    for label, function in inside():
        found = stats.get(_key(function), (0, 0, 0.0, 0.0))
        rows.append(row(label, "inside", found[3], found[1]))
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
