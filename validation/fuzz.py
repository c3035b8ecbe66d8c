"""The scene loader under fuzzing: valid scenes mutated at random must be rejected with one clear error
that names its field, or accepted as a scene whose model and state are finite — never a traceback.

A mutation changes one thing of a valid scene (a built-in one, as ``tomllib`` reads it): a value replaced
by one of another type or by an extreme number (huge, tiny, subnormal, zero, negative, NaN, inf, an integer
beyond double precision), a key removed, an unknown key added, or a body duplicated. Each mutated scene is
loaded by ``reference.scene.scene_from_dict``; an accepted one also builds its model and initial state, whose
1/m, inverse inertia, momenta and energy must be finite.

    fuzz(count, seed) -> FuzzResult      # the outcomes, the crashes (with their scene) and the unnamed rejections
"""

from __future__ import annotations

import copy
import math
import traceback
from dataclasses import dataclass, field

import numpy as np

__all__ = ["mutate", "check_one", "fuzz", "FuzzResult", "EXTREMES"]

# Numbers that break naive code: overflow when squared or inverted, subnormal, signed zero, not finite,
# integers beyond double precision (10**400 does not even convert to a float).
EXTREMES = (1e308, -1e308, 1e200, -1e200, 1e-320, -1e-320, 5e-324, 0.0, -0.0, -1.0, math.nan, math.inf,
            -math.inf, 2 ** 64, 10 ** 400, -(10 ** 400), 1e-200, 1e50, 1e51, 1e-51)
# Values of the wrong type.
WRONG_TYPES = ("text", "", True, False, [], [1.0], [[1.0, 2.0]], {}, {"x": 1.0}, None)


def _paths(data, prefix=()):
    """Every (path, value) of a nested dict/list, leaves and containers alike."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((prefix + (k,), v))
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((prefix + (i,), v))
            out += _paths(v, prefix + (i,))
    return out


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


_DELETE = object()


def mutate(data, gen):
    """One random mutation of a scene dict (a deep copy; ``data`` is untouched) and what it did, in words."""
    data = copy.deepcopy(data)
    paths = _paths(data)
    kind = gen.choice(["extreme", "extreme", "type", "missing", "extra", "duplicate"])
    if kind == "duplicate" and data.get("bodies"):
        k = int(gen.integers(len(data["bodies"])))
        data["bodies"].append(copy.deepcopy(data["bodies"][k]))
        return data, f"body {k} duplicated"
    if kind == "extra":
        tables = [()] + [p for p, v in paths if isinstance(v, dict)]
        where = tables[int(gen.integers(len(tables)))]
        node = data
        for key in where:
            node = node[key]
        node["unknown_key"] = 1.0
        return data, f"unknown key added at {where}"
    path, _ = paths[int(gen.integers(len(paths)))]
    if kind == "missing":
        _set(data, path, _DELETE)
        return data, f"{path} removed"
    values = EXTREMES if kind == "extreme" else WRONG_TYPES
    value = values[int(gen.integers(len(values)))]
    _set(data, path, value)
    return data, f"{path} = {value!r}"


@dataclass
class FuzzResult:
    """Counts of each outcome, and the scenes that crashed or were rejected without naming a field."""

    count: int = 0
    accepted: int = 0
    rejected: int = 0
    crashes: list = field(default_factory=list)  # (what was mutated, traceback text)
    unnamed: list = field(default_factory=list)  # (what was mutated, the error message)

    @property
    def failures(self):
        return len(self.crashes) + len(self.unnamed)


def check_one(data, what, result):
    """Load one mutated scene and record its outcome in ``result``."""
    from reference.scene import SceneError, scene_from_dict
    from reference.state import kinetic_energy

    result.count += 1
    try:
        scene = scene_from_dict(data, source="<fuzz>")
    except SceneError as err:
        result.rejected += 1
        if err.field is None and "a scene must be a table" not in str(err):
            result.unnamed.append((what, str(err)))
        return
    except Exception:  # noqa: BLE001 — any other exception is what fuzzing looks for
        result.crashes.append((what, traceback.format_exc(limit=4)))
        return
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise"):  # underflow to 0 is harmless
            model, state = scene.model(), scene.initial_state()
            derived = [model.inv_m, model.J0_inv, state.p, state.L, kinetic_energy(model, state)]
            if not all(np.all(np.isfinite(d)) for d in derived):
                raise FloatingPointError("a derived quantity is not finite")
    except Exception:  # noqa: BLE001
        result.crashes.append((what, traceback.format_exc(limit=4)))
        return
    result.accepted += 1


def fuzz(count=10_000, seed=0, scenes=None, progress=None):
    """``count`` mutated scenes (round robin over the built-in ones, or ``scenes``: dicts), each loaded once."""
    import tomllib

    from . import builtin

    if scenes is None:
        scenes = [tomllib.loads(builtin.scene_path(name).read_text()) for name in builtin.scene_names()]
    gen = np.random.default_rng(seed)
    result = FuzzResult()
    for k in range(count):
        data, what = mutate(scenes[k % len(scenes)], gen)
        check_one(data, what, result)
        if progress is not None and (k + 1) % 1000 == 0:
            progress(f"fuzzing the scene loader: {k + 1}/{count}")
    return result
