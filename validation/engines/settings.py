"""Engine settings: each adapter declares the settings a comparison may change, with their kind and default.

    SETTINGS = (Setting("cone", "choice", "elliptic", "friction cone", choices=("elliptic", "pyramidal")), ...)
    values = resolve("mujoco", SETTINGS, {"cone": "pyramidal"})      # checked, defaults filled in
    key, value = parse_assignment("impratio=10")                     # from `--set KEY=VALUE`

Every value is checked here, once, and a bad one is an ``EngineError`` of one line that names the engine,
the setting and what is allowed. A setting the user gave is recorded in the trajectory's meta beside the
defaults the adapter chose, so a saved result says exactly how it was made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import EngineError

__all__ = ["Setting", "resolve", "parse_assignment", "describe"]


@dataclass(frozen=True)
class Setting:
    """One engine setting.

    name    : the engine's own name for it (MuJoCo's ``opt`` field or attribute, pybullet's keyword)
    kind    : "float" (finite), "int", "choice" (one of ``choices``), "floats" (``count`` finite numbers,
              or any of the counts in a tuple)
    default : the value the adapter uses when the user gives none (None: derived from the scene, see help)
    help    : one line: what it does and where the default comes from
    low     : smallest allowed value (inclusive) for float and int; None: no bound
    positive: a float must be > 0 (strictly)
    """

    name: str
    kind: str
    default: object
    help: str
    choices: tuple = ()
    count: object = None
    low: float | None = None
    positive: bool = False

    def allowed(self):
        if self.kind == "choice":
            return " | ".join(self.choices)
        if self.kind == "floats":
            counts = self.count if isinstance(self.count, tuple) else (self.count,)
            return " or ".join(f"{c} numbers" for c in counts) + " separated by commas"
        bound = ("> 0" if self.positive else f">= {self.low:g}" if self.low is not None else "finite")
        return f"{'a whole number' if self.kind == 'int' else 'a number'} {bound}"

    def check(self, engine, value):
        """The value converted to its kind, or EngineError (one line) naming the setting and what is allowed."""

        def fail():
            raise EngineError(f"{engine}: setting {self.name}={value!r} is not allowed; {self.name} takes "
                              f"{self.allowed()} ({self.help})")

        if self.kind == "choice":
            text = str(value).strip().lower()
            if text not in self.choices:
                fail()
            return text
        if self.kind == "floats":
            counts = self.count if isinstance(self.count, tuple) else (self.count,)
            try:
                items = value.replace(",", " ").split() if isinstance(value, str) else list(value)
                numbers = [float(v) for v in items]
            except (TypeError, ValueError):
                fail()
            if len(numbers) not in counts or not all(math.isfinite(v) for v in numbers):
                fail()
            return tuple(numbers)
        try:
            number = float(value)
        except (TypeError, ValueError):
            fail()
        if not math.isfinite(number):
            fail()
        if self.kind == "int":
            if number != int(number):
                fail()
            number = int(number)
        if self.positive and not number > 0:
            fail()
        if self.low is not None and number < self.low:
            fail()
        return number


def resolve(engine, settings, given):
    """The engine's settings: every given one checked, the others at their defaults.

    Returns (values, chosen): ``values`` maps every setting's name to its value (None where the adapter
    derives it from the scene), ``chosen`` the ones the user gave (checked), for the meta.
    """
    known = {s.name: s for s in settings}
    given = dict(given or {})
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise EngineError(f"{engine}: unknown setting(s) {', '.join(unknown)}; allowed: {', '.join(known) or 'none'}"
                          f" (`rigid simulate SCENE --engine {engine} --explain` lists them)")
    chosen = {key: known[key].check(engine, value) for key, value in given.items()}
    values = {s.name: s.default for s in settings}
    values.update(chosen)
    return values, chosen


def parse_assignment(text):
    """``"KEY=VALUE"`` → (key, value as text); EngineError-free: a ValueError with one line if there is no '='."""
    key, sep, value = str(text).partition("=")
    if not sep or not key.strip() or not value.strip():
        raise ValueError(f"--set takes KEY=VALUE (for example --set cone=pyramidal), got {text!r}")
    return key.strip(), value.strip()


def describe(settings):
    """Lines for ``--explain``: every setting, its default and what it takes."""
    lines = []
    for s in settings:
        default = "from the scene" if s.default is None else (
            ",".join(f"{v:g}" for v in s.default) if isinstance(s.default, tuple) else f"{s.default}")
        lines.append(f"  --set {s.name}=... : {s.allowed()}; default {default} — {s.help}")
    return lines
