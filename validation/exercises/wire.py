"""The checker and its child process talk in JSON lines: arguments one way, results the other.

Only data crosses: numbers, strings, lists, tuples, float arrays and the input records the exercises use
(``reference.bodies.Model`` and ``reference.state.State``, and the signed distances ``Fall`` and ``Tip`` of
``impact``, which a student's function calls; rebuilt from their fields). Nothing is unpickled,
so what a child sends can at worst be wrong data, which the checker then reads like any other result.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math

import numpy as np

__all__ = ["encode", "decode", "dumps", "loads", "MAX_LINE"]

RECORDS = {"reference.bodies:Model", "reference.state:State",  # the only classes a message may rebuild
           "validation.exercises.impact:Fall", "validation.exercises.impact:Tip"}
MAX_LINE = 64 * 2**20  # bytes: a result larger than this is not an answer to these exercises


def _number(x):
    x = float(x)
    return x if math.isfinite(x) else {"float": repr(x)}  # nan, inf, -inf: JSON has none of them


def encode(value):
    """value as JSON-ready data (arrays as {"array": nested lists, "shape"}, records by their fields)."""
    if isinstance(value, np.ndarray):
        flat = [_number(v) for v in np.asarray(value, dtype=float).ravel()] if value.dtype.kind in "fiub" else None
        if flat is None:
            raise TypeError(f"an array of {value.dtype} is not a number array")
        return {"array": flat, "shape": list(value.shape), "dtype": value.dtype.kind}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _number(value)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, tuple):
        return {"tuple": [encode(v) for v in value]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        name = f"{type(value).__module__}:{type(value).__name__}"
        if name not in RECORDS:
            raise TypeError(f"{name} does not cross to the checker's child")
        return {"record": name, "fields": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    raise TypeError(f"a {type(value).__name__} does not cross to the checker's child")


def decode(data):
    """The inverse of ``encode`` (arrays keep their shape; a record is rebuilt only if it is one we know)."""
    if isinstance(data, list):
        return [decode(v) for v in data]
    if not isinstance(data, dict):
        return data
    if "float" in data:
        return float(data["float"])
    if "array" in data:
        values = [decode(v) for v in data["array"]]
        kind = {"b": bool, "i": int, "u": int}.get(data.get("dtype"), float)
        return np.array(values, dtype=kind).reshape(data["shape"])
    if "tuple" in data:
        return tuple(decode(v) for v in data["tuple"])
    if "record" in data:
        if data["record"] not in RECORDS:
            raise ValueError(f"unknown record {data['record']!r}")
        module, name = data["record"].split(":")
        cls = getattr(importlib.import_module(module), name)
        fields = {k: decode(v) for k, v in data["fields"].items()}
        if "names" in fields:
            fields["names"] = tuple(fields["names"])
        if "shapes" in fields:
            fields["shapes"] = tuple(fields["shapes"])
        return cls(**fields)
    return {k: decode(v) for k, v in data.items()}


def dumps(message):
    return json.dumps(message, allow_nan=False) + "\n"


def loads(line):
    if len(line) > MAX_LINE:
        raise ValueError(f"a message of {len(line)} bytes (at most {MAX_LINE})")
    return json.loads(line)
