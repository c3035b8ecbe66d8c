"""``rigid stability``: the hard cases that break simulators, each with its criterion, our figure and the
engines' figures.

    rigid stability [--only NAME …] [--fast] [--no-engines] [--json] [--out DIR] [--jobs N] [--scheduler ADDRESS]

Prints a table (or with ``--json`` one document ``{"cases": [{"name", "criterion", "figure", "passed",
"engines": {engine: figure}}, …], "versions": …}``; an engine that failed the run has the figure null and
says why in ``engine_notes``); ``--out DIR`` also writes DIR/stability.json. Exits 1 if any case fails.
Progress on stderr.
"""

from __future__ import annotations

import json
import math
import os
import sys

from ..errors import EXIT_CHECK_FAILED, UserError
from .common import add_parallel_arguments, check_parallel_arguments


def register(sub):
    st = sub.add_parser("stability", help="the hard cases (long spins, degenerate bodies, stiff contacts, "
                                          "fuzzed scenes): criterion, figure, pass/fail, engines beside")
    st.add_argument("--only", nargs="+", metavar="NAME", default=None, help="run only these cases")
    st.add_argument("--fast", action="store_true", help="only the fast cases (those the default tests run)")
    st.add_argument("--no-engines", action="store_true", help="do not run pybullet and MuJoCo beside")
    st.add_argument("--json", action="store_true")
    st.add_argument("--out", metavar="DIR", default=None, help="also write DIR/stability.json")
    add_parallel_arguments(st)
    st.set_defaults(func=cmd_stability)


def _cases(args):
    from .. import stability

    cases = stability.FAST if args.fast else stability.CASES
    if args.only:
        known = stability.case_names()
        unknown = [n for n in args.only if n not in known]
        if unknown:
            raise UserError(f"unknown case {', '.join(unknown)}; known: {', '.join(known)}")
        cases = tuple(c for c in cases if c.name in args.only)
    return cases


def _number(x):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def format_table(results):
    from .. import stability

    lines = [f"{'case':<28}{'figure':>12}{'bound':>10}  {'':<6}engines"]
    for r in results:
        engines = ", ".join(f"{k} {stability.value_text(v, r.get('unit', ''), r['bound'], r.get('engine_notes', {}).get(k, ''))}"
                            for k, v in r["engines"].items())
        lines.append(f"{r['name']:<28}{_number(r['figure']):>12}{_number(r['bound']):>10}  "
                     f"{'pass' if r['passed'] else 'FAIL':<6}{engines}")
    failed = [r["name"] for r in results if not r["passed"]]
    lines.append(f"{len(results) - len(failed)} of {len(results)} cases pass" +
                 (f"; failed: {', '.join(failed)}" if failed else ""))
    return "\n".join(lines)


def document(results):
    from reference.simulate import package_versions

    from ..compare import clean
    from ..engines import mujoco_adapter, pybullet_adapter

    versions = {**package_versions(), "mujoco": mujoco_adapter.version(), "pybullet": pybullet_adapter.version()}
    return clean(_finite({"cases": results, "versions": versions}))


def _finite(value):
    """±inf (a run that blew up) as NaN, which ``clean`` writes as null: strict JSON has neither."""
    if isinstance(value, float) and math.isinf(value):
        return math.nan
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def cmd_stability(args):
    from .. import stability
    from ..files import write_whole

    check_parallel_arguments(args)
    cases = _cases(args)
    progress = lambda what: print(f"  {what}", file=sys.stderr, flush=True)  # noqa: E731
    results = stability.run_cases(cases, engines=not args.no_engines, jobs=args.jobs or 1,
                                  scheduler=args.scheduler, progress=progress)
    doc = document(results)
    text = json.dumps(doc, indent=1, allow_nan=False)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        write_whole(os.path.join(args.out, "stability.json"), text + "\n")
    print(text if args.json else format_table(results))
    return 0 if all(r["passed"] for r in results) else EXIT_CHECK_FAILED
