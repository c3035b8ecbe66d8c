"""docs/exercises.md, generated from the catalog so that it cannot drift from what the checker checks.

    python -m validation.exercises.docs docs/exercises.md      # remake it (tests/test_exercises.py compares)
"""

from __future__ import annotations

import inspect
import os
import sys

from . import exercises

INTRO = """\
# Exercises

Each exercise is one step of the lecture, named after the reference function that implements it. Write the
function yourself, then let the checker hold it against the very properties that the test suite holds the
reference against (`validation/exercises`): it runs your function in a separate process, on the lecture's
examples first and then on inputs drawn at random with a fixed seed (the same verdict on every run), and
prints a checklist: per property *passed*, *wrong*, *crashed*, *not started*, *bad output*, *timed out* or
*out of memory*. For a failing property it shows the smallest input it found as lines you can paste into
Python, the expected figure and the one your answer gives, each labelled for what it is (`expected v_rel⁺
2.0` / `your Δp gives -6.0`: the checker computed v_rel⁺ from your Δp), the tolerance and the largest error
it saw, and a hint in the lecture's terms — a targeted one when your result is that of a known mistake.

```
rigid exercise list                          # the exercises and their slides
rigid exercise stub skew --out skew.py       # the task: inputs, outputs, units, the slide, what is checked
rigid exercise check skew skew.py            # the checklist; exit status 0 when every property passes
rigid exercise check skew mine.py:my_skew    # a function of another name
rigid exercise check skew skew.py --json     # for graders
```

A stub states the task and not the answer: the slide it comes from, the function's signature, its inputs and
what it returns with their shapes, frames and units, what the checker checks, and `raise
NotImplementedError`; the formula is the lecture's, and yours to find (`--with-solution` writes the
instructor's stub, with the reference's docstring and its formula; see [instructors.md](instructors.md)). A
mistyped or shortened name gets a suggestion (`rigid exercise stub impulse`: did you mean
'impulse_magnitude'?).

Inputs are handed to your function as copies; changing one in place is reported. Results are read as float
arrays of the expected shape (a list or a tuple is fine; a wrong shape is its own message). Every expected
answer comes from a closed form or a computation made another way than the reference's, and the reference
passes the same checks in the test suite. The solutions are the reference's functions, linked under each
exercise: look only when you are done.
"""


def _source_link(exercise):
    """The worked solution: ``exercise.solution`` where the reference function is an adapter onto the
    simulator's own code (``time_of_impact``, ``friction_impulse``), else the reference function."""
    function = exercise.reference_function()
    if exercise.solution:
        import importlib

        module, name = exercise.solution.split(":")
        function = getattr(importlib.import_module(module), name)
    path = inspect.getsourcefile(function)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    relative = os.path.relpath(path, root).replace(os.sep, "/")
    return f"`{function.__name__}` in [`{relative}`](../{relative})"  # no line anchor: it would drift


def markdown():
    lines = [INTRO]
    for k, exercise in enumerate(exercises().values(), start=1):
        lines += [f"## {k}. `{exercise.name}` — „{exercise.slide}“", "",
                  f"*{exercise.gloss[0].upper() + exercise.gloss[1:]}.*", "",
                  f"**Write** `{exercise.name}({', '.join(exercise.parameters)})`" + (
                      f". {exercise.note}" if exercise.note else "."), "",
                  "**Inputs:**", ""]
        lines += [f"- `{name}` ({kind}): {meaning}" for name, kind, meaning in exercise.inputs]
        lines += ["", "**Returns:**", ""]
        lines += [f"- `{name}` ({kind}): {meaning}" for name, kind, meaning in exercise.returns]
        lines += ["", "**Checked:**", ""]
        lines += [f"- `{p.name}`: {p.brief}" for p in exercise.properties]
        lines += ["", "**Mistakes it recognises:** " + ", ".join(f"`{m.name}`" for m in exercise.mistakes) + ".", "",
                  "```", f"rigid exercise stub {exercise.name} --out {exercise.name}.py",
                  f"rigid exercise check {exercise.name} {exercise.name}.py", "```", "",
                  f"<details><summary>Solution</summary>\n\nThe reference: {_source_link(exercise)}.\n\n</details>",
                  ""]
    return "\n".join(lines)


def main(argv=None):
    from ..files import write_whole

    argv = sys.argv[1:] if argv is None else argv
    text = markdown()
    if argv:
        write_whole(argv[0], text)
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
