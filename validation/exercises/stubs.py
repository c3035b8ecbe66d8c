"""A stub for an exercise, generated from the reference so it cannot drift: the signature, the reference's
docstring, what to write, and ``raise NotImplementedError``."""

from __future__ import annotations

import inspect
import textwrap

from . import get


def stub(name):
    """The text of the stub file for exercise ``name``."""
    exercise = get(name)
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
