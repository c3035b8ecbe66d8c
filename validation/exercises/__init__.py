"""Course exercises: a student's own code for a lecture step, checked by the properties that check the
reference, with feedback in the lecture's terms.

    EXERCISES        name -> Exercise, in lecture order (the names are the reference functions')
    get(name)        the Exercise, or an ExerciseError listing the names
    check_exercise   run every property of an exercise on an implementation, here (``core``)
    check_file       the same on a student's file, in a subprocess with a time and a memory limit (``sandbox``)

The exercises are defined in ``inertia`` (the cross product and the inertia tensor), ``motion`` (the state's
derivative and the Euler step) and ``contact`` (contact normals and the impulse); ``core`` runs them.
"""

from __future__ import annotations

from ..errors import UserError
from .core import Exercise, Verdict, check_exercise, check_property  # noqa: F401


class ExerciseError(UserError):
    """An unknown exercise, an unreadable submission, a bad request to the checker."""


def _catalog():
    from . import contact, inertia, motion

    return {e.name: e for e in (*inertia.EXERCISES, *motion.EXERCISES, *contact.EXERCISES)}


def exercises():
    """name -> Exercise, in lecture order."""
    return _catalog()


def get(name):
    catalog = _catalog()
    if name not in catalog:
        raise ExerciseError(f"unknown exercise {name!r}; known: {', '.join(catalog)}")
    return catalog[name]
