"""How an exercise is checked: properties over an implementation, run with hypothesis, reported per property.

A ``Property`` is a claim about a lecture step that holds for any correct implementation ("[a]× b = a × b
for all a, b"). It is written once, as a function of the implementation under test: the test suite hands it
the reference, ``rigid exercise check`` a student's function. An ``Exercise`` is a lecture step (named after
the reference function), its slide, how to read what the function returns, its properties and the mistakes
it knows (a known-wrong variant and the hint that goes with it).

``check_property`` runs one property: the lecture's worked examples first, then hypothesis's inputs with a
fixed seed (derandomized, no example database, no deadline: the same verdict on every run). On a failure
hypothesis shrinks the input, and the result holds the smallest failing input as a call to paste, what was
expected and received, the tolerance, the largest error seen over every input tried and a hint — the one of
a known mistake when the received value is that mistake's, else the property's own.

Every call hands the function copies of its inputs, reports an input changed in place, and reads the output
as float arrays of the expected shapes (a wrong shape or type is its own message). What the function raises
is reported with the frames of the file it came from only (``student_frames``).

The implementation may be a function here (the reference, in the tests) or ``sandbox``'s stand-in for a
student's function in a child process, which raises the same exceptions for what happened there: either way
the checks and the verdict are computed in this process.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import traceback
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Property", "Mistake", "Exercise", "Verdict", "Wrong", "BadOutput", "Crash", "NotStarted", "Context",
           "check_property", "check_exercise", "recognise", "verdict_status", "TimedOut", "as_array", "parts", "literal", "call_text",
           "student_frames", "STATUSES", "PASSED", "WRONG", "CRASHED", "NOT_STARTED", "BAD_OUTPUT", "TIMED_OUT",
           "OUT_OF_MEMORY", "NOT_RUN", "MAX_EXAMPLES"]

PASSED, WRONG, CRASHED, NOT_STARTED, BAD_OUTPUT = "passed", "wrong", "crashed", "not started", "bad output"
TIMED_OUT, OUT_OF_MEMORY, NOT_RUN = "timed out", "out of memory", "not run"
STATUSES = (PASSED, WRONG, CRASHED, NOT_STARTED, BAD_OUTPUT, TIMED_OUT, OUT_OF_MEMORY, NOT_RUN)

# Inputs hypothesis tries per property after the worked examples. The lecture's steps are a few lines of
# arithmetic: a wrong sign, a missing term or a wrong factor shows on almost every input, so 60 finds each
# known mistake at once (tests/test_exercises.py) and a property costs well under a second.
MAX_EXAMPLES = 60


class Wrong(AssertionError):
    """A property does not hold on one input: what, expected and received, the tolerance and the error
    (and a hint of its own, when the failure is not the property's: an input changed in place).

    The figures are labelled for what they are: ``quantity`` names what was compared ("v_rel⁺"), and
    ``received_as`` says where the received figure comes from ("your Δp gives": computed here from the
    function's answer; "your n": the answer itself), so a checklist reads ``expected v_rel⁺ 2.0`` /
    ``your Δp gives -2.0`` rather than a bare "received".
    """

    def __init__(self, what, expected, received, tolerance=None, error=None, hint=None, quantity="",
                 received_as=""):
        super().__init__(what)
        self.what, self.expected, self.received = what, expected, received
        self.tolerance, self.error, self.hint = tolerance, error, hint
        self.quantity, self.received_as = quantity, received_as


class TimedOut(Exception):
    """The function did not return within the time limit (the sandbox killed it)."""


class BadOutput(TypeError):
    """The function returned something of the wrong type or shape."""


class Crash(Exception):
    """The function raised: the exception's type and message and the student's own frames."""

    def __init__(self, error, frames):
        super().__init__(f"{type(error).__name__}: {error}")
        self.error, self.frames = error, frames


class NotStarted(Exception):
    """The function raises NotImplementedError: the stub has not been filled in."""


@dataclass(frozen=True)
class Mistake:
    """A known-wrong variant of a step: the function, and the hint a student who made it gets."""

    name: str
    function: Callable
    hint: str


@dataclass(frozen=True)
class Property:
    """A claim about the step, checked on many inputs.

    name     : short id, e.g. "cross-product"
    says     : the claim in the lecture's terms (the checklist's line; it may hold the formula)
    inputs   : () -> hypothesis strategy of argument tuples for the function
    check    : check(ctx, *args): ctx.run(*args) calls the implementation, ctx.close(...) compares; raises Wrong
    examples : argument tuples tried first, in order (the lecture's worked examples, the simplest cases)
    hint     : what to look at when it fails and no known mistake matches
    checks   : what is checked, told without the answer, for the stub handed to a student and
               docs/exercises.md (default: ``says``, when that gives nothing away)
    """

    name: str
    says: str
    inputs: Callable
    check: Callable
    examples: tuple = ()
    hint: str = ""
    checks: str = ""

    @property
    def brief(self):
        """What is checked, without the answer: ``checks``, or ``says`` where that gives nothing away."""
        return self.checks or self.says


@dataclass(frozen=True)
class Exercise:
    """A lecture step to implement: the reference function it is named after, its slide, its properties.

    read    : read(output) -> the output as float arrays of the expected shapes (raises BadOutput)
    task    : what to write, beyond the reference's docstring (the inputs' attributes, what to return); it may
              hold the formula: it goes into the instructor's stub (``--with-solution``) only
    inputs  : ((parameter, type, meaning with shape, frame and unit), …), one per parameter of the reference
              function, in order: the task as a student's stub states it, without the answer
    returns : ((name, type, meaning with shape, frame and unit), …): what the function returns, likewise
    note    : what else a student's stub says (how a result of several parts may be returned; the law to use
              where the slides give none), without the answer
    """

    name: str
    reference: str  # "module:function"
    slide: str  # the slide's title, German, as in the lecture
    gloss: str  # its English gloss (no formula: it heads the student's stub)
    task: str
    read: Callable
    properties: tuple
    mistakes: tuple = ()
    solution: str = ""  # where the worked solution is: the reference's source, as a link for docs/exercises.md
    inputs: tuple = ()
    returns: tuple = ()
    note: str = ""

    def reference_function(self):
        import importlib

        module, name = self.reference.split(":")
        return getattr(importlib.import_module(module), name)

    @property
    def parameters(self):
        import inspect

        return tuple(inspect.signature(self.reference_function()).parameters)


# --- reading what the function returned ----------------------------------------------------------------

def as_array(value, shape, what="the result"):
    """``value`` as a float array of ``shape`` (None entries: any length), or BadOutput saying what came."""
    if isinstance(value, (str, bytes, dict, set)) or value is None:
        raise BadOutput(f"{what} should be a float array of shape {_shape_text(shape)}, got {type(value).__name__}")
    dtype = getattr(value, "dtype", None)
    if dtype is not None and getattr(dtype, "kind", "") == "f" and dtype.itemsize < 8:
        raise BadOutput(f"{what} is {dtype} (about {7 if dtype.itemsize == 4 else 3} digits): compute in float64, "
                        "numpy's default, so that round-off stays near 1e-16")
    try:
        array = np.array(value, dtype=float)
    except Exception as err:  # noqa: BLE001 — TypeError, ValueError, OverflowError, an __array__ that raises
        raise BadOutput(f"{what} should be a float array of shape {_shape_text(shape)}, got {type(value).__name__} "
                        f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''})") from None
    if shape == () and array.size == 1:  # a number, also as [[w]] from rnᵀ J⁻¹ rn
        return array.reshape(())
    if array.ndim != len(shape) or any(s is not None and s != k for s, k in zip(shape, array.shape)):
        raise BadOutput(f"{what} should have shape {_shape_text(shape)}, got shape {array.shape}")
    return array


def _shape_text(shape):
    return "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


def parts(value, names, what="the result"):
    """A result of several parts (a tuple, a NamedTuple or an object with those attributes) as a tuple."""
    if all(hasattr(value, n) for n in names):
        return tuple(getattr(value, n) for n in names)
    if isinstance(value, (tuple, list)) and len(value) == len(names):
        return tuple(value)
    raise BadOutput(f"{what} should be ({', '.join(names)}): {len(names)} parts, got {type(value).__name__}"
                    + (f" of length {len(value)}" if isinstance(value, (tuple, list)) else ""))


# --- inputs as Python a student can paste ------------------------------------------------------------

def literal(value):
    """Python source that rebuilds ``value``: np.array([...]) for arrays, Class(field=…) for dataclasses."""
    if isinstance(value, np.ndarray):
        return f"np.array({value.tolist()!r})"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (bool, int, np.integer, str)) or value is None:
        return repr(value)
    if isinstance(value, tuple):
        inner = ", ".join(literal(v) for v in value)
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    if isinstance(value, list):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if dataclasses.is_dataclass(value):
        fields = ", ".join(f"{f.name}={literal(getattr(value, f.name))}" for f in dataclasses.fields(value))
        return f"{type(value).__name__}({fields})"
    return repr(value)


def call_text(name, parameters, args):
    """The call ``name(args)`` as lines to paste: imports, then a line per argument, then the call."""
    classes = sorted({type(a) for a in args if dataclasses.is_dataclass(a)}, key=lambda c: c.__name__)
    lines = ["import numpy as np"] + [f"from {c.__module__} import {c.__name__}" for c in classes]
    lines += [f"{p} = {literal(a)}" for p, a in zip(parameters, args)]
    lines.append(f"{name}({', '.join(parameters[: len(args)])})")
    return "\n".join(lines)


# --- calling the function ------------------------------------------------------------------------------

def student_frames(error, path=None):
    """The traceback of ``error`` with only the frames from the file ``path`` (the student's): formatted."""
    frames = traceback.extract_tb(error.__traceback__)
    if path is not None:
        frames = [f for f in frames if f.filename == path]
    return "".join(traceback.format_list(frames))


def _same(a, b):
    """Inputs equal after the call (arrays bit for bit, dataclasses field by field)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return all(_same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


class Context:
    """What a property's check works with: ``run`` calls the implementation, ``close`` compares."""

    def __init__(self, exercise, impl, path=None):
        self.exercise, self.impl, self.path = exercise, impl, path
        self.largest = 0.0  # the largest error seen over every comparison
        self.last_args = None  # the inputs of the latest call of the implementation: the one that failed
        self.answered = False  # the implementation has returned for some input

    def call(self, function, *args):
        """function(*copies of args), read by the exercise; the inputs checked for changes afterwards."""
        copies = copy.deepcopy(args)
        try:
            out = function(*copies)
        except (Wrong, BadOutput, Crash, NotStarted, TimedOut):  # from the sandbox's remote function
            raise
        except NotImplementedError as err:
            if self.answered:  # it answered other inputs: a branch left unwritten is a crash, not a stub
                raise Crash(err, student_frames(err, self.path)) from None
            raise NotStarted() from None
        except BaseException as err:  # noqa: BLE001 — SystemExit, MemoryError, KeyboardInterrupt: the student's
            raise Crash(err, student_frames(err, self.path)) from None
        for name, before, after in zip(self.exercise.parameters, args, copies):
            if not _same(before, after):
                raise Wrong(f"the function changed its input `{name}` in place", "", "", hint=MUTATION_HINT)
        value = self.exercise.read(out)
        return value

    def run(self, *args):
        self.last_args = args
        value = self.call(self.impl, *args)
        self.answered = True
        return value

    def close(self, what, received, expected, atol=0.0, rtol=0.0, *, quantity, received_as=None):
        """received ≈ expected to |r − e| ≤ atol + rtol |e| elementwise; else Wrong with the worst error.

        quantity    : what the figures are, e.g. "v_rel⁺" (the checklist prints "expected v_rel⁺ …")
        received_as : where the received figure comes from, e.g. "your Δp gives" when it is computed from the
                      answer (default "your QUANTITY": the answer itself)
        """
        labels = dict(quantity=quantity, received_as=received_as or f"your {quantity}")
        with np.errstate(all="ignore"):  # a student's inf or NaN is a finding, not a warning
            return self._close(what, received, expected, atol, rtol, labels)

    def _close(self, what, received, expected, atol, rtol, labels):
        received, expected = np.asarray(received, dtype=float), np.asarray(expected, dtype=float)
        if received.shape != expected.shape:
            raise Wrong(f"{what}: shape {received.shape}, expected {expected.shape}", literal(expected),
                        literal(received), **labels)
        bound = atol + rtol * np.abs(expected)
        error = np.abs(received - expected)
        finite = np.isfinite(received)
        ratio = np.where(finite, error / np.where(bound > 0, bound, 1.0), np.inf)
        worst = float(np.max(ratio)) if ratio.size else 0.0
        scale = float(np.max(bound)) if bound.size else 0.0
        if np.all(finite):
            self.largest = max(self.largest, float(np.max(error)) if error.size else 0.0)
        else:
            self.largest = math.inf
        if not (np.all(finite) and np.all(error <= bound)):
            raise Wrong(what, _show(expected), _show(received), tolerance=scale,
                        error=float(np.max(error)) if np.all(finite) else math.inf, **labels)
        return worst

    def that(self, what, condition, expected="", received="", *, quantity="", received_as=None):
        """A yes/no claim: Wrong(what) unless ``condition``; ``expected`` is the condition on ``quantity``
        ("≥ 0"), ``received`` the figure that breaks it (labelled as for ``close``)."""
        if not condition:
            raise Wrong(what, expected, received, quantity=quantity,
                        received_as=received_as or (f"your {quantity}" if quantity else ""))

    def equal(self, what, received, expected, *, quantity, received_as=None):
        """received == expected, for answers that are not numbers (a class: "colliding"); else Wrong."""
        if received != expected:
            raise Wrong(what, repr(expected), repr(received), quantity=quantity,
                        received_as=received_as or f"your {quantity}")


MUTATION_HINT = "compute new values and return them: the lecture's step does not change its inputs (copy first)"


def _show(a):
    a = np.asarray(a, dtype=float)
    return repr(float(a)) if a.ndim == 0 else np.array2string(a, precision=17, separator=", ", max_line_width=100)


# --- running a property ------------------------------------------------------------------------------------

def check_property(exercise, prop, impl, path=None, max_examples=MAX_EXAMPLES):
    """Run ``prop`` of ``exercise`` on ``impl``: a JSON-ready dict (status, call, expected, received, …)."""
    from hypothesis import HealthCheck, Phase, example, given, settings

    ctx = Context(exercise, impl, path)
    last = {}  # the last failing input and its failure: after shrinking, the smallest
    failing = []  # the first few failing inputs, before shrinking made them special, to recognise a mistake by

    def body(args):
        try:
            with np.errstate(all="ignore"):
                prop.check(ctx, *args)
        except (Wrong, BadOutput, Crash, NotStarted, TimedOut) as fail:
            last.update(args=args, call=ctx.last_args or args, fail=fail)
            if len(failing) < RECOGNITION_INPUTS:
                failing.append(args)
            raise

    test = given(prop.inputs())(body)
    for args in reversed(prop.examples):
        test = example(args)(test)
    test = settings(derandomize=True, database=None, deadline=None, max_examples=max_examples,
                    suppress_health_check=list(HealthCheck), report_multiple_bugs=False, print_blob=False,
                    phases=(Phase.explicit, Phase.generate, Phase.shrink))(test)
    result = {"property": prop.name, "says": prop.says, "status": PASSED, "call": "", "expected": "",
              "received": "", "quantity": "", "received_as": "", "tolerance": None, "error": None,
              "largest_error": 0.0, "hint": "", "mistake": None, "detail": ""}
    try:
        test()
    except Exception:  # noqa: BLE001 — the failure itself is in ``last``
        if not last:  # not the implementation's failure: the checker's own, which must never pass silently
            raise
    result["largest_error"] = ctx.largest
    if not last:
        return result
    fail, args = last["fail"], last["args"]
    result["call"] = call_text(exercise.name, exercise.parameters, last["call"])  # the call that failed
    if isinstance(fail, TimedOut):
        result.update(status=TIMED_OUT, call="", detail="the function did not return within the time limit "
                      "(an endless loop?)", hint="look for a loop whose condition never becomes false")
    elif isinstance(fail, NotStarted) and _answers_some(ctx, exercise, prop):
        result.update(status=CRASHED, detail="NotImplementedError for this input, while it answers others: a "
                      "branch is not written yet", hint="write every case of the function")
    elif isinstance(fail, NotStarted):
        result.update(status=NOT_STARTED, call="", hint="the function still raises NotImplementedError: write its body")
    elif isinstance(fail, Crash):
        result.update(status=status_of(fail), detail=f"{fail}\n{fail.frames}".rstrip(), hint=_crash_hint(fail, prop))
    elif isinstance(fail, BadOutput):
        result.update(status=BAD_OUTPUT, detail=str(fail), hint=prop.hint)
    else:
        result.update(status=WRONG, detail=fail.what, expected=fail.expected, received=fail.received,
                      quantity=fail.quantity, received_as=fail.received_as, tolerance=fail.tolerance,
                      error=fail.error, hint=fail.hint or prop.hint)
    if status_of(fail) in (WRONG, CRASHED) and not (isinstance(fail, Wrong) and fail.hint):
        mistake = recognise(exercise, impl, [args, *failing, *drawn(prop, RECOGNITION_INPUTS)], path)
        if mistake is not None:
            result.update(mistake=mistake.name, hint=mistake.hint)
    return _finite(result)


def _answers_some(ctx, exercise, prop):
    """Whether the implementation answers any of a few other inputs (then NotImplementedError is a gap, not a
    stub)."""
    for args in drawn(prop, RECOGNITION_INPUTS):
        try:
            ctx.run(*args[: len(exercise.parameters)])
            return True
        except Exception:  # noqa: BLE001
            continue
    return False


def _finite(result):
    """inf and NaN (a result that overflowed) as None: strict JSON has neither."""
    for key in ("tolerance", "error", "largest_error"):
        if isinstance(result[key], float) and not math.isfinite(result[key]):
            result[key] = None
    return result


def verdict_status(results):
    """passed, not started (every property), or the first status that is not passed."""
    statuses = [r["status"] for r in results]
    if statuses and all(s == NOT_STARTED for s in statuses):
        return NOT_STARTED
    return next((s for s in statuses if s != PASSED), PASSED)


def _crash_hint(fail, prop):
    if isinstance(fail.error, SystemExit):
        return "the function called sys.exit (or exit): return the result instead"
    if isinstance(fail.error, MemoryError):
        return "the function allocated more memory than the checker allows: look for a list or array that grows without end"
    return prop.hint


def status_of(fail):
    if isinstance(fail, TimedOut):
        return TIMED_OUT
    if isinstance(fail, Crash) and isinstance(fail.error, MemoryError):
        return OUT_OF_MEMORY
    return {NotStarted: NOT_STARTED, Crash: CRASHED, BadOutput: BAD_OUTPUT}.get(type(fail), WRONG)


# A mistake is recognised when it does what the implementation does on the smallest failing input, on the
# first few failing inputs and on a few more drawn at random (with a fixed seed): the smallest and the
# lecture's examples are special (ε = 1, a diagonal J0 at R = I), and there two mistakes can agree (L/I and
# J0⁻¹L are the same for a diagonal J0 at R = I; stopping the bodies and a missing 1 are the same at ε = 1).
RECOGNITION_INPUTS = 8


def drawn(prop, count):
    """``count`` inputs of ``prop`` drawn by hypothesis with a fixed seed (the same ones on every run)."""
    from hypothesis import HealthCheck, Phase, given, settings

    got = []

    @settings(derandomize=True, database=None, deadline=None, max_examples=count, phases=(Phase.generate,),
              suppress_health_check=list(HealthCheck))
    @given(prop.inputs())
    def collect(args):
        got.append(args)

    collect()
    return got[:count]


def recognise(exercise, impl, inputs, path=None):
    """The known mistake that does what the implementation does on every input of ``inputs`` (the same
    output to 1e-9 relative, or the same exception), or None."""
    ctx = Context(exercise, impl, path)
    n = len(exercise.parameters)  # a property's extra inputs are not the function's

    def outcome(function, args):
        try:
            with np.errstate(all="ignore"):  # a mistake's 0/0 is its answer (NaN), as the student's is
                return ctx.call(function, *args[:n])
        except Crash as crash:
            return type(crash.error)
        except Exception as err:  # noqa: BLE001 — a wrong shape, a changed input, not started
            return type(err)

    mine = [outcome(impl, args) for args in inputs]
    for mistake in exercise.mistakes:
        if all(_same_outcome(a, outcome(mistake.function, args)) for a, args in zip(mine, inputs)):
            return mistake
    return None


def _same_outcome(a, b):
    if isinstance(a, type) or isinstance(b, type):
        return a is b
    return _all_close(a, b)


def _all_close(a, b, rtol=1e-9):
    if isinstance(a, tuple) or isinstance(b, tuple):
        return isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b) and all(
            _all_close(x, y, rtol) for x, y in zip(a, b))
    if isinstance(a, str) or isinstance(b, str):  # a class ("colliding"), not a number
        return a == b
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    finite = np.abs(b[np.isfinite(b)])
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=rtol, equal_nan=True,
                                                   atol=rtol * (1.0 + float(np.max(finite)) if finite.size else 0.0)))


def check_exercise(exercise, impl, path=None, max_examples=MAX_EXAMPLES, only=None):
    """Every property of ``exercise`` on ``impl`` (or those named in ``only``), in order: a list of dicts.
    A stub stops at the first property ("not started" for all)."""
    results = []
    for prop in exercise.properties:
        if only is not None and prop.name not in only:
            continue
        result = check_property(exercise, prop, impl, path, max_examples)
        results.append(result)
    return results


@dataclass
class Verdict:
    """The properties' results of one exercise on one implementation, and whether all passed."""

    exercise: str
    results: list = field(default_factory=list)

    @property
    def passed(self):
        return bool(self.results) and all(r["status"] == PASSED for r in self.results)

    @property
    def status(self):
        """passed, not started (every property), or the first failing status."""
        return verdict_status(self.results)
