"""Course exercises: a student's own code for a lecture step, checked by the properties that check the
reference, with feedback in the lecture's terms.

    EXERCISES        name -> Exercise, in lecture order (the names are the reference functions')
    get(name)        the Exercise, or an ExerciseError listing the names
    check_exercise   run every property of an exercise on an implementation, here (``core``)
    check_file       the same on a student's file, in a subprocess with a time and a memory limit (``sandbox``)

The exercises are defined in ``inertia`` (the cross product and the inertia tensor), ``motion`` (the state's
derivative and the Euler step), ``contact`` (contact normals and the impulse) and ``impact`` (the time of
impact by bisection, the classification by v_rel, the Coulomb friction impulse); ``core`` runs them.
"""

from __future__ import annotations

import difflib

from ..errors import UserError
from .core import Exercise, Verdict, check_exercise, check_property  # noqa: F401


class ExerciseError(UserError):
    """An unknown exercise, an unreadable submission, a bad request to the checker."""


def _catalog():
    from . import contact, inertia, motion  # contact's EXERCISES hold impact's in lecture order

    return {e.name: e for e in (*inertia.EXERCISES, *motion.EXERCISES, *contact.EXERCISES)}


def exercises():
    """name -> Exercise, in lecture order."""
    return _catalog()


def get(name):
    catalog = _catalog()
    if name not in catalog:
        raise ExerciseError(f"unknown exercise {name!r}{did_you_mean(name, catalog)}; known: {', '.join(catalog)}")
    return catalog[name]


def did_you_mean(word, names):
    """The suffix `` (did you mean 'impulse_magnitude'?)`` for a name mistyped or cut short, else "".

    A name that starts with ``word`` comes first ("impulse" → impulse_magnitude), then one that holds it
    ("normal" → face_normal, edge_edge_normal), then one spelled alike ("skwe" → skew); case, hyphens and
    spaces do not count ("Impulse-Magnitude").
    """
    names = list(names)
    key = word.strip().lower().replace("-", "_").replace(" ", "_")
    if not key:
        return ""
    close = ([n for n in names if n.startswith(key)] or [n for n in names if key in n]
             or difflib.get_close_matches(key, names, n=3, cutoff=0.6))
    if not close:
        return ""
    quoted = [repr(n) for n in close[:3]]
    return f" (did you mean {quoted[0] if len(quoted) == 1 else ', '.join(quoted[:-1]) + ' or ' + quoted[-1]}?)"
