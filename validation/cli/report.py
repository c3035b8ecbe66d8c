"""``rigid report``: the main job, the report with figures (``validation.report``)."""

from __future__ import annotations

import sys


def register(sub):
    rep = sub.add_parser("report", help="the main job: the report with figures")
    rep.add_argument("--out", default=None, help="folder (default: docs/report; docs for --only gallery)")
    rep.add_argument("--only", default=None,
                     help="make only this section (see the report's index), or the gallery page (gallery)")
    from .common import add_parallel_arguments

    add_parallel_arguments(rep)
    rep.set_defaults(func=cmd_report)


def cmd_report(args):
    from .. import report
    from .common import check_parallel_arguments

    check_parallel_arguments(args)
    path = report.write_report(args.out, only=args.only, jobs=args.jobs, scheduler=args.scheduler)
    print(f"wrote {path}", file=sys.stderr)
    return 0
