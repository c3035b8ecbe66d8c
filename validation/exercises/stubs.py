"""A stub for an exercise, generated from the catalog so it cannot drift from what the checker checks.

    stub(name)                      for a student: the task, not the answer
    stub(name, with_solution=True)  for an instructor: the reference's docstring (its formula) and the task

A student's stub states the task: the slide it comes from, the inputs and what to return with their shapes,
frames and units (``Exercise.inputs``, ``Exercise.returns``), what is checked (``Property.brief``) and the
command that checks it; it holds the reference function's signature and ``raise NotImplementedError`` — and
no formula: the lecture's steps are the answer, and the slide is where to find them (for ``impulse_magnitude``
the slide's own formula is wrong, see docs/errata.md: finding that out is part of the exercise).

The instructor's stub (``--with-solution``) is the reference's signature and docstring, with the formula,
and the task as the instructor's sheet words it (``Exercise.task``).
"""

from __future__ import annotations

import inspect
import textwrap

from . import get

LECTURE = 'the lecture "Rigid Body Simulation" (G. Zachmann, Virtuelle Realität)'


def stub(name, with_solution=False):
    """The text of the stub file for exercise ``name``: the task (default) or, ``with_solution``, the
    reference's docstring with its formula."""
    exercise = get(name)
    return _with_solution(exercise) if with_solution else _task(exercise)


def _task(exercise):
    name = exercise.name
    signature = inspect.signature(exercise.reference_function())
    width = max(len(p.name) for p in exercise.properties)
    checked = "\n".join(_hanging(f"    {p.name:<{width}}  ", p.brief) for p in exercise.properties)
    doc = f"{exercise.gloss[0].upper() + exercise.gloss[1:]}.\n\nParameters\n----------\n"
    doc += "".join(_entry(*entry) for entry in exercise.inputs)
    doc += "\nReturns\n-------\n" + "".join(_entry(*entry) for entry in exercise.returns)
    body = textwrap.indent(f'"""{doc}"""', "    ")
    slide = textwrap.fill(f'Slide: "{exercise.slide}", in {LECTURE}.', width=100)
    note = "\n\n" + textwrap.fill(exercise.note, width=100) if exercise.note else ""
    return f'''"""Exercise {name}: {exercise.gloss}.

{slide}

Write the function below: its docstring states the inputs and what to return, with their units; how to
compute it is the lecture's, and yours to find.{note}

Checked, on the lecture's examples first and then on inputs drawn at random (the same on every run):

{checked}

Check it with:

    rigid exercise check {name} THIS_FILE.py
"""

import numpy as np


def {name}{signature}:
{body}
    raise NotImplementedError("{name}: not written yet")
'''


def _entry(name, kind, meaning):
    return f"{name} : {kind}\n" + textwrap.fill(meaning, width=96, initial_indent="    ", subsequent_indent="    ",
                         break_on_hyphens=False) + "\n"


def _hanging(head, text):
    return textwrap.fill(text, width=100, initial_indent=head, subsequent_indent=" " * len(head),
                         break_on_hyphens=False)


def _with_solution(exercise):
    """Today's stub: the reference's signature and docstring, the task, the command that checks it."""
    name = exercise.name
    function = exercise.reference_function()
    signature = inspect.signature(function)
    doc = inspect.getdoc(function) or ""
    doc = doc.replace('"""', "'''")
    body = textwrap.indent(f'"""{doc}"""' if "\n" not in doc else f'"""{doc}\n"""', "    ")
    task = textwrap.fill(exercise.task, width=100, subsequent_indent="")
    return f'''"""Exercise {name}: {exercise.gloss}.

Slide: "{exercise.slide}" ({exercise.gloss}).

{task}

Check it with:

    rigid exercise check {name} THIS_FILE.py
"""

import numpy as np


def {name}{signature}:
{body}
    raise NotImplementedError("{name}: not written yet")
'''
