"""``rigid exercise``: a student's implementation of a lecture step, checked by the properties of the reference.

    rigid exercise list [--json]
    rigid exercise stub NAME [--out FILE] [--with-solution]
    rigid exercise check NAME FILE.py[:FUNCTION] [--json] [--time-limit S] [--memory-limit MB]
    rigid exercise check-all DIR [--exercise NAME] [--out FILE.csv] [--jobs N]

``stub`` writes the task for a student (inputs, outputs, units, the slide, what is checked; no formula);
``--with-solution`` the instructor's version with the reference's docstring and its formula.

``check`` runs the function in a child process with a time and a memory limit and prints a checklist, one
line per property (passed / wrong / crashed / not started / bad output / timed out / out of memory / not
run); for a failing one the smallest failing input as a call to paste, the expected figure and the one the
function's answer gives, each labelled for what it is (``expected v_rel⁺`` / ``your Δp gives``), with the
tolerance, the largest error seen and a hint in the lecture's terms. Exit status 0 if every property
passes, 1 if not, 2 for a bad request (an unknown exercise, a missing file). ``check-all`` grades every .py
file of a folder (the exercise found from the function names the file defines) into one CSV.
"""

from __future__ import annotations

import ast
import csv
import io
import json
import os
import sys

from ..errors import EXIT_CHECK_FAILED, UserError

MARK = {"passed": "✓", "wrong": "✗", "crashed": "✗", "bad output": "✗", "timed out": "✗", "out of memory": "✗",
        "not started": "·", "not run": "·"}


def register(sub):
    ex = sub.add_parser("exercise", help="course exercises: list them, write a stub, check a student's function")
    commands = ex.add_subparsers(dest="exercise_command", required=True)

    ls = commands.add_parser("list", help="the exercises, with their slides")
    ls.add_argument("--json", action="store_true")
    ls.set_defaults(func=cmd_list)

    st = commands.add_parser("stub", help="a file to start from: the task (inputs, outputs, units, the slide, what "
                                          "is checked), the signature and raise NotImplementedError")
    st.add_argument("name")
    st.add_argument("--out", metavar="FILE", default=None, help="write it here (default: print it)")
    st.add_argument("--with-solution", action="store_true",
                    help="the instructor's stub: the reference's docstring, with the formula")
    st.set_defaults(func=cmd_stub)

    ch = commands.add_parser("check", help="check a student's function against every property of the exercise")
    ch.add_argument("name")
    ch.add_argument("target", metavar="FILE.py[:FUNCTION]", help="the file, and the function if not named NAME")
    ch.add_argument("--json", action="store_true", help="one JSON document, for graders")
    _limits(ch)
    ch.set_defaults(func=cmd_check)

    ca = commands.add_parser("check-all", help="grade every .py file in a folder into one CSV")
    ca.add_argument("folder", metavar="DIR")
    ca.add_argument("--exercise", metavar="NAME", default=None,
                    help="the exercise of every file (default: found from the functions each file defines)")
    ca.add_argument("--out", metavar="FILE.csv", default=None, help="write the CSV here (default: print it)")
    ca.add_argument("--jobs", type=int, default=None, help="files checked at once (default: the number of cores)")
    _limits(ca)
    ca.set_defaults(func=cmd_check_all)


def _limits(parser):
    from ..exercises.sandbox import MEMORY_LIMIT, TIME_LIMIT

    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT, metavar="S",
                        help=f"seconds per property before the function counts as looping (default {TIME_LIMIT:g})")
    parser.add_argument("--memory-limit", type=float, default=MEMORY_LIMIT / 2**20, metavar="MB",
                        help=f"memory the function may allocate (default {MEMORY_LIMIT / 2**20:g} MB)")


def _check_limits(args):
    if not args.time_limit > 0:
        raise UserError(f"--time-limit must be > 0 s, got {args.time_limit:g}")
    if not args.memory_limit > 0:
        raise UserError(f"--memory-limit must be > 0 MB, got {args.memory_limit:g}")


def cmd_list(args):
    from .. import exercises

    catalog = exercises.exercises()
    if args.json:
        print(json.dumps({"exercises": [{"name": e.name, "slide": e.slide, "gloss": e.gloss, "reference": e.reference,
                                         "properties": [p.name for p in e.properties]} for e in catalog.values()]},
                         indent=1, ensure_ascii=False))
        return 0
    width = max(len(n) for n in catalog)
    for e in catalog.values():
        print(f"{e.name:<{width}}  {e.slide} — {e.gloss}")
    return 0


def cmd_stub(args):
    from ..exercises.stubs import stub
    from ..files import write_whole

    text = stub(args.name, with_solution=args.with_solution)
    if args.out:
        if os.path.exists(args.out):
            raise UserError(f"{args.out} exists: not overwriting a file that may hold a student's work")
        write_whole(args.out, text)
        print(f"wrote {args.out}: fill in {args.name}, then run: rigid exercise check {args.name} {args.out}",
              file=sys.stderr)
    else:
        print(text, end="")
    return 0


def cmd_check(args):
    from ..exercises.sandbox import check_file, parse_target

    _check_limits(args)
    path, function = parse_target(args.target)
    verdict = check_file(args.name, path, function, time_limit=args.time_limit,
                         memory_limit=int(args.memory_limit * 2**20))
    if args.json:
        print(json.dumps(verdict, indent=1, ensure_ascii=False, default=float))
    else:
        print(format_checklist(verdict))
    return 0 if verdict["passed"] else EXIT_CHECK_FAILED


def format_checklist(verdict):
    from ..exercises import get

    exercise = get(verdict["exercise"])
    lines = [f"{exercise.name} — \"{exercise.slide}\" ({exercise.gloss}): {verdict['file']}"
             + (f":{verdict['function']}" if verdict["function"] != exercise.name else "")]
    for r in verdict["properties"]:
        seen = f"  (largest error {r['largest_error']:.1e})" if r["status"] == "passed" and r["largest_error"] else ""
        lines.append(f"  {MARK.get(r['status'], '?')} {r['property']:<24} {r['status']:<13} {r['says']}{seen}")
        if r["status"] in ("passed", "not started", "not run"):
            if r["status"] == "not run":
                lines.append(f"      {r['detail']}")
            continue
        if r["detail"]:
            lines += [f"      {line}" for line in r["detail"].splitlines()]
        if r["call"]:
            lines.append("      smallest failing input:")
            lines += [f"          {line}" for line in r["call"].splitlines()]
        if r["expected"] or r["received"]:
            lines += _figures(r)
        if r["tolerance"] is not None:
            error = "not finite" if r["error"] is None else f"{r['error']:.3g}"
            largest = "not finite" if r["largest_error"] is None else f"{r['largest_error']:.3g}"
            lines.append(f"      tolerance {r['tolerance']:.3g}, error {error}, largest error seen {largest}")
        if r["hint"]:
            lines.append(f"      hint: {r['hint']}")
    statuses = [r["status"] for r in verdict["properties"]]
    passed = statuses.count("passed")
    if verdict["status"] == "not started":
        lines.append(f"not started: {exercise.name} still raises NotImplementedError")
    else:
        lines.append(f"{passed} of {len(statuses)} properties pass" + ("" if verdict["passed"] else
                                                                        f" ({verdict['status']})"))
    return "\n".join(lines)


def _figures(result):
    """The expected figure and the function's, each labelled for what it is:

        expected v_rel⁺  2.0
        your Δp gives    -2.0
    """
    quantity = result.get("quantity") or ""
    left = f"expected {quantity}".rstrip()
    right = result.get("received_as") or (f"your {quantity}" if quantity else "yours")
    width = max(len(left), len(right))
    return [f"      {left:<{width}}  {_hang(result['expected'], width)}",
            f"      {right:<{width}}  {_hang(result['received'], width)}"]


def _hang(text, width):
    """A figure of several lines (a matrix) with its continuation lines under its first."""
    return str(text).replace("\n", "\n" + " " * (6 + width + 2))


# --- grading a folder -------------------------------------------------------------------------------------

COLUMNS = ("file", "exercise", "function", "status", "passed", "properties_passed", "properties", "failed",
           "mistake", "hint", "imports_solution")
SOLUTION_PACKAGES = ("reference", "validation", "derivations")  # importing these is importing the answer


def imports_solution(path):
    """Whether the file imports the project's own packages (where the solutions are), read with ast."""
    try:
        tree = ast.parse(open(path, encoding="utf-8").read(), filename=path)
    except (SyntaxError, UnicodeDecodeError, ValueError, OSError):
        return False
    for node in ast.walk(tree):
        names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                 [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
        if any(n.split(".")[0] in SOLUTION_PACKAGES for n in names):
            return True
    return False


def exercises_defined(path):
    """The exercises whose function the file defines (or imports) at its top level (read with ast: nothing
    runs); None if the file does not parse."""
    from .. import exercises

    try:
        tree = ast.parse(open(path, encoding="utf-8").read(), filename=path)
    except (SyntaxError, UnicodeDecodeError, ValueError):
        return None
    names = {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}
    names |= {a.asname or a.name for node in tree.body if isinstance(node, ast.ImportFrom) for a in node.names}
    return [n for n in exercises.exercises() if n in names]


def grade_folder(folder, exercise=None, jobs=None, time_limit=None, memory_limit=None, progress=None):
    """One row (a dict of COLUMNS) per file and exercise, files in name order."""
    from concurrent.futures import ThreadPoolExecutor

    from ..exercises import get
    from ..exercises.sandbox import MEMORY_LIMIT, TIME_LIMIT, check_file

    if not os.path.isdir(folder):
        raise UserError(f"{folder}: not a folder")
    if exercise is not None:
        get(exercise)  # an unknown name is a bad request, before any file is graded
    files = sorted(f for f in os.listdir(folder) if f.endswith(".py"))
    tasks = []
    for name in files:
        path = os.path.join(folder, name)
        found = [exercise] if exercise else exercises_defined(path)
        if not found:
            tasks.append((path, None))
        tasks += [(path, e) for e in found]

    def grade(task):
        path, name = task
        row = {"file": os.path.basename(path), "exercise": name or "", "function": name or "", "passed": False,
               "properties_passed": 0, "properties": 0, "failed": "", "mistake": "",
               "imports_solution": imports_solution(path)}
        if name is None:
            return {**row, "status": "no exercise",
                    "hint": "the file defines no exercise's function (or does not parse)"}
        try:
            verdict = check_file(name, path, time_limit=time_limit or TIME_LIMIT,
                                 memory_limit=memory_limit or MEMORY_LIMIT)
        except Exception as err:  # noqa: BLE001 — one file must not stop the grading of the others
            return {**row, "status": "checker error", "hint": f"{type(err).__name__}: {err}"}
        props = verdict["properties"]
        failed = [r for r in props if r["status"] != "passed"]
        if progress:
            progress(f"{os.path.basename(path)}: {name} {verdict['status']}")
        return {"file": os.path.basename(path), "exercise": name, "function": verdict["function"],
                "status": verdict["status"], "passed": verdict["passed"],
                "properties_passed": len(props) - len(failed), "properties": len(props),
                "failed": ";".join(r["property"] for r in failed),
                "mistake": next((r["mistake"] for r in failed if r["mistake"]), "") or "",
                "hint": failed[0]["hint"] if failed else "", "imports_solution": row["imports_solution"]}

    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        return list(pool.map(grade, tasks))


def cmd_check_all(args):
    from ..files import write_whole

    _check_limits(args)
    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be a whole number >= 1, got {args.jobs}")
    rows = grade_folder(args.folder, args.exercise, args.jobs, args.time_limit, int(args.memory_limit * 2**20),
                        progress=lambda what: print(f"  {what}", file=sys.stderr, flush=True))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    if args.out:
        write_whole(args.out, buffer.getvalue())
        print(f"wrote {args.out}: {len(rows)} rows, {sum(r['passed'] for r in rows)} passed", file=sys.stderr)
    else:
        print(buffer.getvalue(), end="")
    return 0
