"""``rigid stability``: the hard cases that break simulators, each with a pass criterion, our figure and the
engines' figures on the same scene.

A case is a small declarative record (``Case``): a scene (a function that builds it), how the reference runs
it (``reference.simulate`` options), a metric of the trajectory and the bound it must stay within; or, for a
case that is not one simulation (the loader under fuzzing, a run that must stop with a clear error), a probe
that returns the figure. The engines that can represent the scene run it too, at the same step, and their
figure stands beside ours — including where they fail, which is the point. Each engine runs twice or more:
out of the box (``compare.OUT_OF_THE_BOX``: every setting at the engine's own default) and in the tuned
configurations of ``rigid compare``, so that what the tuning buys, or costs, is in the table. ``contrast`` runs
show the same scene with a method that is known to fail it (the lecture's explicit Euler), beside, not judged.

    CASES                      the suite, in the order of the report
    run_case(case) -> dict     {"name", "criterion", "figure", "bound", "passed", "dt", "duration", "engines",
                                "engine_tuning", "engine_verdicts", "engine_settings", "contrast", "seconds"}
    run_cases(cases, ...)      all of them (in a process pool with ``jobs``), in order
    verdict(value, bound)      "pass" | "fail" | "blew up" | "failed" (no finite figure)
    stack_contact_time(...)    why MuJoCo's tuned contact does not let box-stack rest (the report's figure)

Every bound below is named and justified where it is defined.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .compare import OUT_OF_THE_BOX as _COMPARED_OUT_OF_THE_BOX

__all__ = ["Case", "CASES", "FAST", "run_case", "run_cases", "case_names", "get_case", "verdict", "value_text",
           "BLOW_UP_FACTOR", "OUT_OF_THE_BOX", "tuning", "beside_defaults", "stack_contact_time"]


@dataclass(frozen=True)
class Case:
    """One hard case.

    name      : short id (``rigid stability --only NAME``)
    criterion : what must hold, in words, with the bound
    bound     : the case passes when its figure is ≤ bound
    unit      : the figure's unit ("" for ratios and counts)
    scene     : () -> reference.scene.Scene, or None with a probe
    options   : reference.simulate options (integrator, dt, duration, ...)
    metric    : (scene, trajectory) -> figure
    probe     : () -> figure, instead of scene + metric
    engines   : (label, engine, options) of the engine runs on the same scene (options for validation.engines.run)
    contrast  : (label, reference.simulate options) of runs by methods known to fail the case, shown beside
    fast      : part of the default test suite
    short     : (options, what they shorten) for a long case: how the report runs it within its time
                (``rigid stability`` always runs the case in full)
    step      : for a probe (no one scene), its step in words for the tables ("1 s"); a case with a scene
                takes dt and duration from its options, else its scene (``steps``)
    reference : what the figure is held against (REFERENCE_KINDS: a closed form, an independent solve, the
                run's own growth, a count of faults)
    why       : the bound's reason, one short phrase (the named tolerance's comment, said for the tables)
    not_run   : (label, why) of the configurations of ENGINE_CONFIGURATIONS the case does not run
                (``not_run_reasons`` adds a probe's, which runs no engine at all)
    """

    name: str
    criterion: str
    bound: float
    unit: str = ""
    scene: object = None
    options: dict = field(default_factory=dict)
    metric: object = None
    probe: object = None
    engines: tuple = ()
    contrast: tuple = ()
    fast: bool = False
    short: tuple = ()
    step: str = ""
    reference: str = ""
    why: str = ""
    not_run: tuple = ()

    def builtin(self):
        """(the built-in scene this case runs, {what it changes}) if its scene is a built-in one under the case's
        own name (``_builtin``), else None."""
        return getattr(self.scene, "builtin", None)

    def steps(self):
        """(dt, duration) in s that the reference and every engine run this case at (its options', else its
        scene's); (None, None) for a probe (``step`` says how it steps)."""
        if self.scene is None:
            return None, None
        scene = self.scene()
        return float(self.options.get("dt", scene.dt)), float(self.options.get("duration", scene.duration))

    def shortened(self):
        """The case as the report runs it: its ``short`` options, and the criterion saying so."""
        if not self.short:
            return self
        from dataclasses import replace

        options, what = self.short
        return replace(self, options={**self.options, **options}, criterion=f"{self.criterion} [in the report: {what}]")

    def figure(self):
        if self.probe is not None:
            return float(self.probe())
        import reference as rb

        scene = self.scene()
        return float(self.metric(scene, rb.simulate(scene, **self.options)))


def _engine_figure(case, engine, options):
    """The case's metric on an engine's run at the reference's step and duration; (figure, note, settings):
    settings are those the adapter used (``compare.run_settings`` of the run's meta; {} if it raised)."""
    from .compare import run_settings
    from .engines import run

    scene = case.scene()
    keep = {k: case.options[k] for k in ("dt", "duration") if k in case.options}
    try:
        with np.errstate(all="ignore"):
            traj = run(scene, engine, **keep, **options)
            value = float(case.metric(scene, traj))
    except Exception as err:  # noqa: BLE001 — an engine that fails the case is a result, not a crash
        return math.nan, f"{type(err).__name__}: {str(err).splitlines()[0][:160]}", {}
    settings = run_settings(traj)
    if "engine_unstable_at" in traj.meta:
        return math.nan, (f"blew up by t = {traj.meta['engine_unstable_at']:.4g} s and reset its state "
                          "(its figure from the reset run would be meaningless)"), settings
    if math.isfinite(value):
        return value, "", settings
    if _blew_up(scene, traj):
        return value, f"∞: {INFINITE[None]}", settings
    return value, f"∞: {INFINITE.get(case.metric.__name__, INFINITE_FINITE)}", settings


def _blew_up(scene, traj):
    """Did the run blow up: a sample of its state (x, p, R, L) not finite, or its mechanical energy's size more
    than BLOW_UP_FACTOR × its start's (pybullet's 200 rad/s box, held at its 1e10 rad/s clamp: E = 4.9e18 J)?"""
    if not all(bool(np.all(np.isfinite(getattr(traj, name)))) for name in ("x", "p", "R", "L")):
        return True
    with np.errstate(all="ignore"):
        E = _energy(scene, traj)
    return bool(not np.all(np.isfinite(E)) or (E[0] != 0.0 and np.max(np.abs(E)) > BLOW_UP_FACTOR * abs(E[0])))


# What a metric's ∞ means: None's where the state left double precision (a blow-up); the metric's own where the
# state stayed finite and the metric calls the run lost (a failure, not a blow-up).
INFINITE = {None: "the run blew up (its state no longer finite, or its energy above 10⁶ × its start)",
            "stack_drift": "the energy rose above its start, the state finite",
            "energy_drift_ratio": "its energy error reached half its energy, the state finite"}
INFINITE_FINITE = "its metric is ∞, the state finite"
BLEW_UP_WORDS = ("blew up", "no longer finite")  # in a run's note: its state left the numbers (a blow-up)
# A finite figure this far above the bound (or above 1, for bounds below 1) is a run that blew up, not a
# measurement: no metric here reaches 10⁶ × its bound but by leaving the physics (pybullet's tumble fraction
# 2.4e17 on fast-spin-1-100, where 1 is a full tumble); the report draws it at the panel's edge.
BLOW_UP_FACTOR = 1e6
PASS, FAIL, BLEW_UP, FAILED = "pass", "fail", "blew up", "failed"


def verdict(value, bound, note=""):
    """A run's figure against its case's bound: PASS (≤ bound), FAIL, BLEW_UP (a finite figure more than
    BLOW_UP_FACTOR × max(bound, 1), or no finite figure because the state blew up: its ``note`` says so, as
    ``_engine_figure`` and ``reference.simulate``'s error word it, BLEW_UP_WORDS) or FAILED (no finite figure
    from a run that did not blow up: it raised, or its metric is ∞ with the state finite, such as an energy
    error of half the energy)."""
    if value is None or not math.isfinite(value):
        return BLEW_UP if any(w in (note or "") for w in BLEW_UP_WORDS) else FAILED
    if value > BLOW_UP_FACTOR * max(bound, 1.0):
        return BLEW_UP
    return PASS if value <= bound else FAIL


def _number(value, digits=3):
    """A figure in the tables' style, its exponent without "+" or leading zeros: 2.39e+17 → "2.39e17"."""
    mantissa, _, exponent = f"{value:.{digits}g}".partition("e")
    return mantissa + (f"e{int(exponent)}" if exponent else "")


def value_text(value, unit, bound, note=""):
    """A run's figure in words for the tables and the figure: "0.00339 m"; a blow-up as one, "blew up: 2.4e17
    (bound 0.1)" with the unit; no finite figure as "failed" with the first words of ``note`` (why)."""
    suffix = f" {unit}" if unit else ""
    kind = verdict(value, bound, note)
    if kind == FAILED:
        return "failed" + (f": {_short(note)}" if note else "")
    if kind == BLEW_UP and not (value is not None and math.isfinite(value)):
        words = _short(note)
        return words if words.startswith("blew up") else "blew up: " + words
    if kind == BLEW_UP:
        return f"blew up: {_number(value, 2)}{suffix} (bound {_number(bound)}{suffix})"
    return _number(value) + suffix


def _short(note):
    """A failed run's note in a few words: when it blew up, or the error's first clause."""
    import re

    found = re.search(r"(blew up by t = \S+ s|no longer finite at t = \S+ s)", note or "")
    if found:
        return found.group(1)
    if note == f"∞: {INFINITE[None]}":
        return "∞, " + INFINITE[None].removeprefix("the run blew up (").rstrip(")")
    if note.startswith("∞: "):
        return note
    return note.split(" (")[0][:40]


def _contrast_figure(case, options):
    import reference as rb

    scene = case.scene()
    try:
        with np.errstate(all="ignore"):
            return float(case.metric(scene, rb.simulate(scene, **{**case.options, **options}))), ""
    except Exception as err:  # noqa: BLE001
        return math.nan, f"{type(err).__name__}: {str(err).splitlines()[0][:160]}"


def run_case(case, engines=True):
    """Run one case (and its engine and contrast runs): a JSON-ready dict."""
    t0 = time.perf_counter()
    figure = case.figure()
    dt, duration = case.steps()
    out = {"name": case.name, "criterion": case.criterion, "figure": figure, "bound": case.bound,
           "unit": case.unit, "passed": bool(figure <= case.bound), "dt": dt, "duration": duration,
           "step": case.step, "engines": {}, "engine_tuning": {}, "engine_verdicts": {}, "engine_notes": {},
           "engine_settings": {}, "contrast": {}, "contrast_notes": {}, "reference": case.reference,
           "why": case.why, "not_run": not_run_reasons(case), "builtin": builtin_text(case)}
    if engines:
        for label, engine, options in case.engines:
            out["engines"][label], note, out["engine_settings"][label] = _engine_figure(case, engine, options)
            out["engine_tuning"][label] = tuning(label)
            out["engine_verdicts"][label] = verdict(out["engines"][label], case.bound, note)
            if note:
                out["engine_notes"][label] = note
    for label, options in case.contrast:
        out["contrast"][label], note = _contrast_figure(case, options)
        if note:
            out["contrast_notes"][label] = note
    out["seconds"] = time.perf_counter() - t0
    return out


def _run_named(task):
    name, engines, short = task
    case = get_case(name)
    return run_case(case.shortened() if short else case, engines)


def run_cases(cases=None, engines=True, jobs=1, scheduler=None, progress=None, short=False):
    """Every case (or those given), in order; with jobs > 1 in a process pool, or on a Dask cluster
    (``scheduler``): the figures are the same however they were run. ``short``: the long cases as the
    report runs them (``Case.short``)."""
    from .parallel import run_tasks

    cases = CASES if cases is None else cases
    tasks = [(c.name, engines, short) for c in cases]
    return run_tasks(_run_named, tasks, jobs=jobs, scheduler=scheduler,
                     progress=progress and (lambda k, n, task: progress(f"stability: {task[0]} ({k}/{n})")))


def case_names():
    return [c.name for c in CASES]


def get_case(name):
    for c in CASES:
        if c.name == name:
            return c
    raise KeyError(name)


# --------------------------------------------------------------------------------------------------
# scenes and metrics
# --------------------------------------------------------------------------------------------------

def _scene(name, bodies, duration, dt, effects=(), output_dt=None, **tables):
    from reference.scene import scene_from_dict

    data = {"name": name, "duration": duration, "dt": dt, "effects": list(effects), "bodies": bodies, **tables}
    if output_dt is not None:
        data["output_dt"] = output_dt
    return scene_from_dict(data, source=f"<stability:{name}>")


def _ground(normal=(0.0, 0.0, 1.0)):
    return {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": list(normal)}


def _energy(scene, traj):
    from .compare import mechanical_energy

    return mechanical_energy(scene, traj)


# A ratio of energy errors measures their growth only while the error is small against the energy itself: at
# half of E0 the motion is another one. On the 200 rad/s spin pybullet blows up at t = 0.885 s, within the first
# tenth, its |ω| held at the 1e10 rad/s clamp per axis (E = 4.9e18 J), and its defaults' 100 rad/s clamp takes 3/4
# of the energy in the first step: ratios of 1.03 and 1.01, which would read as bounded.
ENERGY_GONE = 0.5


def energy_drift_ratio(scene, traj):
    """max |E − E0| over the run / max |E − E0| over its first tenth: ≤ 2 for an error that stays bounded
    (it reaches its size within the first tenth and does not grow), ~10 for one that grows linearly.
    A run whose energy is not finite, or whose error reaches ENERGY_GONE × |E0|, gives inf."""
    E = _energy(scene, traj)
    if not np.all(np.isfinite(E)):
        return math.inf
    err = np.abs(E - E[0])
    if err.max() >= ENERGY_GONE * abs(E[0]):
        return math.inf
    first = err[: max(2, len(err) // 10)].max()
    return float(err.max() / first) if first > 0.0 else (0.0 if err.max() == 0.0 else math.inf)


def orthonormality(scene, traj):
    """max over samples and bodies of ‖RᵀR − I‖ (moving bodies)."""
    from reference.algebra import orthonormality_error

    moving = np.isfinite(traj.m)
    R = traj.R[:, moving]
    return float(np.max(orthonormality_error(R))) if np.all(np.isfinite(R)) else math.inf


def tumble_fraction(scene, traj):
    """How far the spin drifts toward tumbling: max |T − T0| / (L²/(2 J2) − T0) for body 0 spinning near its
    major axis (principal moments J1 < J2 < J3 of its J0, the lecture's J). T = L²/(2 J2) is the separatrix: at
    1 the body tumbles. An update that keeps |L| but loses rotational energy drifts there; one that keeps both
    stays near 0."""
    I = np.linalg.eigvalsh(traj.J0[0])
    T = traj.kinetic_energy()[:, 0] - 0.5 * np.sum(traj.p[:, 0] ** 2, axis=1) / traj.m[0]
    L2 = np.sum(traj.L[:, 0] ** 2, axis=1)
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(L2))):
        return math.inf
    return float(np.max(np.abs(T - T[0])) / (L2[0] / (2.0 * I[1]) - T[0]))


# ---- free flight: long and fast spins -------------------------------------------------------------

RACKET_SPIN = [0.5, 5.0, 0.5]  # rad/s about the intermediate axis of the 0.1 × 0.4 × 0.8 box, well off it
RACKET_PERIODS = 10_000
RACKET_STEPS_PER_PERIOD = 40


def _box_moments(size, mass=1.0):
    a, b, c = size
    return np.array([b * b + c * c, a * a + c * c, a * a + b * b]) * mass / 12.0


def torque_free_period(I, w):
    """The period of ω(t) in the body frame (Landau & Lifshitz §37): T = 4 K(m) / λ with moments sorted
    J1 < J2 < J3 (principal moments; I in the code) on the side of the separatrix the spin is on (L² > 2E J2,
    else J1 ↔ J3; L² is Landau's M²),

        λ² = (J3 − J2)(L² − 2E J1) / (J1 J2 J3),   m = (J2 − J1)(2E J3 − L²) / ((J3 − J2)(L² − 2E J1)).
    """
    from scipy.special import ellipk

    order = np.argsort(I)
    I, w = np.asarray(I, dtype=float)[order], np.asarray(w, dtype=float)[order]
    M2, E2 = float(np.sum((I * w) ** 2)), float(np.sum(I * w * w))
    if M2 < E2 * I[1]:
        I = I[::-1]
    lam = math.sqrt((I[2] - I[1]) * (M2 - E2 * I[0]) / (I[0] * I[1] * I[2]))
    m = (I[1] - I[0]) * (E2 * I[2] - M2) / ((I[2] - I[1]) * (M2 - E2 * I[0]))
    return 4.0 * float(ellipk(m)) / lam


def _racket_period():
    return torque_free_period(_box_moments([0.1, 0.4, 0.8]), RACKET_SPIN)


def _racket(periods):
    T = _racket_period()
    dt = T / RACKET_STEPS_PER_PERIOD
    body = {"name": "racket", "shape": "box", "size": [0.1, 0.4, 0.8], "mass": 1.0, "angular_velocity": RACKET_SPIN}
    return _scene("intermediate-axis-long", [body], duration=periods * T, dt=dt, output_dt=T / 4)


FAST_SPIN_SIZE = [0.2, 0.3, 0.6]  # a box whose major axis is its shortest edge, z after sorting (Izz largest)


def _fast_spin(rate, dt, duration, moments=None, tilt=0.01):
    """A body spinning at ``rate`` rad/s about its major axis (body z), tilted by ``tilt`` rad toward x."""
    body = {"name": "spinner", "shape": "box", "size": [0.6, 0.3, 0.2], "mass": 1.0,
            "angular_velocity": [rate * math.sin(tilt), 0.0, rate * math.cos(tilt)]}
    if moments is not None:
        body["inertia"] = list(moments)
    return _scene("fast-spin", [body], duration=duration, dt=dt, output_dt=max(dt, duration / 2000))


# ---- torque-free degenerate bodies, against an independent solve -----------------------------------

def _degenerate_bodies():
    """A thin rod (J_min/J_max = 1e-6), a flat plate on the triangle inequality's edge (J1 + J2 = J3), a
    symmetric top and a sphere, each tumbling, far apart (no forces)."""
    bodies = []
    for k, (name, moments, w) in enumerate([
            ("rod", [1e-6, 1.0, 1.0], [3.0, 0.4, 0.2]),
            ("plate", [1.0, 2.0, 3.0], [0.3, 2.0, 0.5]),
            ("top", [1.0, 1.0, 1.8], [0.7, 0.0, 3.0]),
            ("sphere", [0.4, 0.4, 0.4], [1.0, -2.0, 0.5])]):
        bodies.append({"name": name, "shape": "sphere", "radius": 0.1, "mass": 1.0, "inertia": moments,
                       "position": [3.0 * k, 0.0, 0.0], "angular_velocity": w})
    return _scene("degenerate-bodies", bodies, duration=10.0, dt=1e-3, output_dt=0.01)


def _separatrix_bodies():
    """Spins on the separatrix of the racket (L² = 2E J2 exactly: ω1 and ω3 with J1(J1 − J2) ω1² =
    J3(J2 − J3) ω3²) and within 1e-12 of it on either side, for 5 s. Near the separatrix a perturbation δ
    grows like δ e^(λt) (λ ≈ 1.45/s here): over 5 s round-off grows to ~1e-13 rad, over 20 s to 1e-4 rad,
    which no method and no referee in double precision can beat; 5 s keeps the comparison meaningful."""
    I = _box_moments([0.1, 0.4, 0.8])  # Ixx > Iyy > Izz
    bodies = []
    for k, offset in enumerate([0.0, 1e-12, -1e-12]):
        wz = 0.3
        wx = math.sqrt(I[2] * (I[1] - I[2]) / (I[0] * (I[0] - I[1]))) * wz * (1.0 + offset)
        bodies.append({"name": f"separatrix{k}", "shape": "box", "size": [0.1, 0.4, 0.8], "mass": 1.0,
                       "position": [3.0 * k, 0.0, 0.0], "angular_velocity": [wx, 2.0, wz]})
    return _scene("separatrix", bodies, duration=5.0, dt=1e-3, output_dt=0.01)


def referee_error(scene, traj):
    """max orientation error (rad) of every body against ``validation.referee`` (Euler's equations and the
    quaternion by DOP853 at 1e-13, sharing no code with the reference); inf if anything is not finite."""
    from reference.algebra import rotation_angle_between

    from .referee import torque_free_referee

    if not np.all(np.isfinite(traj.R)):
        return math.inf
    worst = 0.0
    for i in range(len(traj.names)):
        R_ref = torque_free_referee(traj.J0[i], traj.R[0, i], traj.L[0, i], traj.t)
        worst = max(worst, float(np.max(rotation_angle_between(traj.R[:, i], R_ref))))
    return worst


# ---- contact ------------------------------------------------------------------------------------------

def _two_spheres(m_light, m_heavy, eps=0.5):
    """A light sphere flying at 1 m/s into a heavy one at rest, head on, no gravity."""
    bodies = [{"name": "light", "shape": "sphere", "radius": 0.05, "mass": m_light, "position": [-0.5, 0.0, 0.0],
               "velocity": [1.0, 0.0, 0.0]},
              {"name": "heavy", "shape": "sphere", "radius": 0.05, "mass": m_heavy, "position": [0.0, 0.0, 0.0]}]
    return _scene("mass-ratio", bodies, duration=1.0, dt=1e-3, output_dt=0.01, effects=["contact"],
                  contact={"restitution": eps})


def impact_law_error(scene, traj):
    """After the impact: |v_rel⁺ + ε v_rel⁻| / |v_rel⁻| and the largest relative change of total momentum
    over the run, the larger of the two; v_rel from the first and the last sample (the spheres fly apart
    after one impact), so any engine's trajectory is measured the same way."""
    moving = np.flatnonzero(np.isfinite(traj.m))
    v = traj.p[:, moving] / traj.m[moving][None, :, None]
    if not np.all(np.isfinite(v)):
        return math.inf
    before, after = v[0, 0, 0] - v[0, 1, 0], v[-1, 0, 0] - v[-1, 1, 0]
    law = abs(after + scene.contact.restitution * before) / abs(before)
    P = traj.p[:, moving].sum(axis=1)
    return max(law, float(np.max(np.linalg.norm(P - P[0], axis=1)) / np.linalg.norm(P[0])))


GRAZING_SPEED = 1e-7  # m/s toward the plane, beside 1 m/s along it: v_rel⁻ → 0⁻


def _grazing():
    ball = {"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0.0, 0.0, 0.1 + 1e-9],
            "velocity": [1.0, 0.0, -GRAZING_SPEED]}
    return _scene("grazing", [ball, _ground()], duration=0.1, dt=1e-3, output_dt=1e-3, effects=["contact"],
                  contact={"restitution": 0.5})


def grazing_error(scene, traj):
    """A grazing impact must still obey v⁺ = −ε v⁻ and leave the ball above the plane: the relative error
    of the rebound speed at the end, or 1 if the ball ends below the plane by more than 1e-12 m."""
    z = traj.x[:, 0, 2] - 0.1
    if not np.all(np.isfinite(z)) or z.min() < -1e-12:
        return 1.0
    vz = traj.p[-1, 0, 2] / traj.m[0]
    return abs(vz - scene.contact.restitution * GRAZING_SPEED) / (scene.contact.restitution * GRAZING_SPEED)


def _builtin(name, **changes):
    def make():
        from . import builtin
        from reference.scene import scene_from_dict

        data = builtin.load(name).to_dict()
        data.update(changes)
        return scene_from_dict(data, source=f"<stability:{name}>")
    make.builtin = (name, dict(changes))
    return make


def spin_after_landing(scene, traj):
    """max |ω| (rad/s) of the box over the run: a box landing flat on four corners at once must not spin."""
    from reference.trajectory import Trajectory  # noqa: F401 — the method below is Trajectory's

    w = traj.omega()[:, 0]
    return float(np.max(np.linalg.norm(w, axis=1))) if np.all(np.isfinite(w)) else math.inf


def energy_gain(scene, traj):
    """max over the run of (E(t) − E(0)) / E(0): contact may only take energy away (E is measured from the
    ground plane, so E(0) > 0)."""
    E = _energy(scene, traj)
    if not np.all(np.isfinite(E)):
        return math.inf
    return float(np.max(E - E[0]) / abs(E[0]))


def _edge_landing():
    """A box landing on an edge: rotated 30° about x, dropped from rest 0.3 m above the ground."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_euler("x", 30.0, degrees=True).as_quat()
    box = {"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0, "position": [0.0, 0.0, 0.5],
           "orientation": [q[3], q[0], q[1], q[2]]}
    return _scene("edge-landing", [box, _ground()], duration=1.5, dt=1e-3, output_dt=1e-3,
                  effects=["gravity", "contact"], contact={"restitution": 0.5})


def _corner_balance():
    """A cube balanced on one corner: its body diagonal vertical, at rest, under gravity (an equilibrium,
    unstable: on the frictionless corner the tilt grows like e^(λt), λ = √(3√3 g/a) ≈ 16/s for a = 0.2 m
    (J_e = m a²/6 about the centre, the weight's lever ℓθ with ℓ = a√3/2), from round-off only)."""
    from scipy.spatial.transform import Rotation

    a = 0.2
    diagonal = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)
    turn = Rotation.align_vectors([[0.0, 0.0, 1.0]], [diagonal])[0]
    q = turn.as_quat()
    cube = {"name": "cube", "shape": "box", "size": [a, a, a], "mass": 1.0,
            "position": [0.0, 0.0, a * math.sqrt(3.0) / 2.0], "orientation": [q[3], q[0], q[1], q[2]]}
    return _scene("corner-balance", [cube, _ground()], duration=1.0, dt=1e-3, output_dt=1e-2,
                  effects=["gravity", "contact"], contact={"restitution": 0.5})


def corner_tilt(scene, traj):
    """The angle (rad) between the cube's body diagonal d and the vertical at the end of the run, atan2(|d_xy|, d_z):
    from d's horizontal part, so that a tilt of 1e-13 rad reads as such (arccos(d_z) resolves no angle below
    arccos(1 − 1 ulp) = 1.5e-8 rad, and R's round-off alone puts d_z a few ulps below 1: it read 5.4e-8 rad)."""
    R = traj.R[-1, 0]
    if not np.all(np.isfinite(R)):
        return math.inf
    d = R @ (np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0))
    return float(math.atan2(math.hypot(d[0], d[1]), d[2]))


ELASTIC_BOUNCES = 200  # the built-in elastic-ball's: its 171.5 s hold 200 impacts and half a flight after the last


def apex_error(scene, traj):
    """max over the run of |z + v_z²/(2g) − h0| (m) of the first body, a sphere: the apex of its bottom's parabola
    through every sample, exact in flight whatever the sampling; with ε = 1 it is the drop height h0 (the bottom's
    initial height, from the scene) for ever. Samples within 1e-9 m of the plane (at an impact) are left out.
    A ball that stops bouncing leaves no flight to measure, so it is held to the flights it no longer makes: not
    found flying for a whole flight period 2√(2h0/g) (or up to the end), it has lost the whole drop height, h0
    (MuJoCo's default contact rests the ball 0.37 mm inside the plane, where no sample is a flight)."""
    g = float(np.linalg.norm(scene.gravity))
    radius = scene.bodies[0].radius
    h0 = float(scene.initial_state().x[0, 2]) - radius
    bottom = traj.x[:, 0, 2] - radius
    vz = traj.p[:, 0, 2] / traj.m[0]
    if not (np.all(np.isfinite(bottom)) and np.all(np.isfinite(vz))):
        return math.inf
    flying = bottom > 1e-9
    error = float(np.max(np.abs(bottom[flying] + vz[flying] ** 2 / (2.0 * g) - h0))) if flying.any() else h0
    seen = np.concatenate([traj.t[:1], traj.t[flying], traj.t[-1:]])
    return max(error, h0) if np.max(np.diff(seen)) > 2.0 * math.sqrt(2.0 * h0 / g) else error


def bounces_counted(scene, traj):
    return sum(1 for e in traj.events if e.classification == "colliding")


# The time of impact leaves a touching pair within TOL_TOUCH (1e-9) of its size (0.26 m here) of each other.
TOL_WALL = 1e-9


def tunnelled(scene, traj):
    """How far (m) the bullet's surface was found beyond the wall's near face over the samples (≤ TOL_WALL:
    never inside or beyond it; a bullet that tunnels flies on, and ends ``tunnel_distances()[1]`` beyond)."""
    x = traj.x[:, 0, 0]
    if not np.all(np.isfinite(x)):
        return math.inf
    return float(x.max() - (0.0 - 0.005))


def tunnel_distances(scene=None):
    """(after the first step, at the end of the run) in m: how far beyond the wall's near face the surface of a
    bullet that never meets the wall is, flying on at its speed from its start (bullet-wall's numbers)."""
    scene = scene or _builtin("bullet-wall")()
    ball, wall = scene.bodies[0], scene.bodies[1]
    face = float(wall.position[0]) - 0.5 * float(wall.size[0])
    start = float(ball.position[0]) + float(ball.radius) - face
    v = float(ball.velocity[0])
    return start + v * scene.dt, start + v * scene.duration


def stack_drift(scene, traj):
    """The top box's largest displacement (m) over the run, or inf if energy rose by more than round-off
    (1e-9 of the stack's potential energy)."""
    top = traj.names.index("top")
    E = _energy(scene, traj)
    if not np.all(np.isfinite(E)) or np.max(E - E[0]) > 1e-9 * abs(E[0]):
        return math.inf
    return float(np.max(np.linalg.norm(traj.x[:, top] - traj.x[0, top], axis=1)))


# MuJoCo's contact times of the stack study: 2 to 20 steps of box-stack's dt = 1e-2 s (0.1 s is the tuned 10 dt).
STACK_CONTACT_TIMES = (0.02, 0.05, 0.1, 0.2)
STACK_FINE_DT = 1e-3  # s: the tuned contact of 0.1 s resolved by 100 steps instead of 10


def stack_contact_time(duration=10.0, taus=STACK_CONTACT_TIMES):
    """Why MuJoCo's tuned contact moves box-stack's top box by millimetres where its defaults let it rest: its
    height z − z0 (m) at every step, and the largest |z − z0| over every step against the contact time τ.

    The tuned contact is a spring–damper of duration τ = 10 dt (0.1 s here), K = (π/τ)², damped only as much as
    ε = 0.5 asks (ζ ≈ 0.26: ``mujoco_adapter.damping_ratio``); MuJoCo's default is critically damped (ζ = 1,
    time constant 0.02 s). Runs (MuJoCo RK4 unless said): "tuned" (the rk4 row), "defaults" (the out-of-the-box
    row, MuJoCo's Euler), "tuned, dt = 1e-3" (τ held at 0.1 s), and per τ at dt = 1e-2 the restitution mapping
    ("ε-damped") and the same K critically damped ("ζ = 1").

    Returns {"dt", "series": {label: (t, dz)}, "taus", "drift": {"ε-damped": [m per τ], "ζ = 1": [...]},
    "still_moving": {the same: highest − lowest dz over the last second, m; 0 at rest}, "settled": {label:
    (lowest, highest) dz over the last second, m}}: a run at rest has lowest = highest.
    """
    from .engines import run
    from .engines.mujoco_adapter import CONTACT_STEPS

    dt = float(_builtin("box-stack")().dt)

    def top_dz(scene, **options):
        with np.errstate(all="ignore"):
            traj = run(scene, "mujoco", **options)
        dz = traj.x[:, traj.names.index("top"), 2] - traj.x[0, traj.names.index("top"), 2]
        last = dz[traj.t >= traj.t[-1] - 1.0]
        return traj.t, dz, (float(last.min()), float(last.max()))

    every_step = _builtin("box-stack", duration=duration, output_dt=dt)()
    fine = _builtin("box-stack", duration=duration, output_dt=dt, dt=STACK_FINE_DT)()
    tau = CONTACT_STEPS * dt
    runs = {f"tuned (τ = {CONTACT_STEPS} dt = {tau:g} s, ε-damped)": (every_step, {"integrator": "rk4"}),
            "defaults (Euler, time constant 0.02 s, ζ = 1)": (every_step, OUT_OF_THE_BOX["mujoco"][2]),
            f"tuned at dt = {STACK_FINE_DT:g} s (τ held at {tau:g} s)":
                (fine, {"integrator": "rk4", "settings": {"contact_time": tau}})}
    series, settled = {}, {}
    for name, (scene, opts) in runs.items():
        t, dz, settled[name] = top_dz(scene, **opts)
        series[name] = (t, dz)
    drift, still = {"ε-damped": [], "ζ = 1": []}, {"ε-damped": [], "ζ = 1": []}
    for contact_time in taus:
        K = (math.pi / contact_time) ** 2
        for name, settings in (("ε-damped", {"contact_time": contact_time}),
                               ("ζ = 1", {"solref": (-K, -2.0 * math.sqrt(K))})):  # direct form, B = 2√K
            _, dz, (lowest, highest) = top_dz(every_step, integrator="rk4", settings=settings)
            drift[name].append(float(np.max(np.abs(dz))))
            still[name].append(highest - lowest)
    return {"dt": dt, "series": series, "taus": list(taus), "drift": drift, "still_moving": still,
            "settled": settled}


# ---- scale: the same dimensionless result at 1 mm and 1 km, 1 g and 1 t --------------------------------

SCALES = [(1e-3, 1e-3), (1e-3, 1e3), (1.0, 1.0), (1e3, 1e-3), (1e3, 1e3)]  # (length m, mass kg)


def _scaled_drop(length, mass):
    """A ball of radius 0.1 L dropped from 0.5 L (bottom), ε = 0.5, for three bounces."""
    g = 9.81
    t1 = math.sqrt(2.0 * 0.5 * length / g)
    ball = {"name": "ball", "shape": "sphere", "radius": 0.1 * length, "mass": mass,
            "position": [0.0, 0.0, 0.6 * length]}
    return _scene("scaled-drop", [ball, _ground()], duration=3.0 * t1, dt=t1 / 300, output_dt=t1 / 300,
                  effects=["gravity", "contact"], contact={"restitution": 0.5})


def scale_spread():
    """The dimensionless impact times t_k √(g/h0) of the first three impacts at each scale, against the
    closed form √2 (1, 1 + 2ε, 1 + 2ε + 2ε²): the largest relative deviation over all scales."""
    import reference as rb

    g, eps = 9.81, 0.5
    expected = math.sqrt(2.0) * np.array([1.0, 1.0 + 2 * eps, 1.0 + 2 * eps + 2 * eps ** 2])
    worst = 0.0
    for length, mass in SCALES:
        traj = rb.simulate(_scaled_drop(length, mass), integrator="exact")
        times = np.array([e.time for e in traj.events if e.classification == "colliding"][:3])
        if len(times) < 3:
            return math.inf
        worst = max(worst, float(np.max(np.abs(times * math.sqrt(g / (0.5 * length)) / expected - 1.0))))
    return worst


# ---- clear errors ------------------------------------------------------------------------------------

def overflow_message():
    """The lecture's Euler at a huge step on a fast spin leaves double precision: the simulator must stop
    with one SimulationError naming the body and the time. 0 if it does, 1 if not (no error, another
    exception, or a message without the body's name or a time)."""
    import reference as rb
    from reference.simulate import SimulationError

    body = {"name": "spinner", "shape": "box", "size": [0.1, 0.4, 0.8], "mass": 1.0,
            "angular_velocity": [3.0, 50.0, 1.0]}
    scene = _scene("overflow", [body], duration=200.0, dt=1.0)
    try:
        with np.errstate(all="ignore"):
            rb.simulate(scene, integrator="euler")
    except SimulationError as err:
        text = str(err)
        return 0.0 if ("'spinner'" in text and "t = " in text and "\n" not in text) else 1.0
    except Exception:  # noqa: BLE001
        return 1.0
    return 1.0


FUZZ_SCENES = 10_000


def loader_failures(count=FUZZ_SCENES):
    """Tracebacks plus rejections that name no field, over ``count`` mutated built-in scenes (``fuzz``)."""
    from .fuzz import fuzz

    return fuzz(count, seed=0).failures


# --------------------------------------------------------------------------------------------------
# the suite
# --------------------------------------------------------------------------------------------------

# Round-off of one body's orthonormality after many steps of an SO(3)-preserving update: each step
# multiplies by an orthogonal matrix rounded to ~1e-16, and the error walks like a random walk: √(10⁶)·1e-16
# = 1e-13; 1e-12 leaves a factor 10.
TOL_SO3 = 1e-12
# The closed form against the DOP853 referee (rtol 1e-13): the referee's own error over 10–20 s is ~1e-9 rad
# near the separatrix (validation.referee), 1e-11 elsewhere.
TOL_EXACT = 1e-8
# The simultaneous Newton law holds to round-off of the speeds: ~1e-16 relative, times the mass ratio's
# conditioning (1e6): 1e-9.
TOL_IMPACT_LAW = 1e-9
# A cube on a corner is held by a force through its COM: tilt grows only from round-off at e^(λt), λ = √(3√3 g/a)
# ≈ 16/s for a 0.2 m cube on the frictionless corner (measured: ~2e-13 rad after 1 s); 1e-6 is far above that and
# far below falling (0.6 rad).
TOL_CORNER_TILT = 1e-6
TOL_APEX = 1e-6  # m, the figure: the apex of an elastic ball after 200 bounces
TOL_STACK_DRIFT = 1e-6  # m over 10⁵ steps, the box-stack scene's own criterion
# Impact times at every scale against the closed form: an impact is placed within the contact distance
# TOL_TOUCH·(ρa + ρb) = 1e-9 · 0.1 L of its root (when the conservative advancement reaches it before a probe
# brackets it), an error of up to 1e-10 of t1 at any scale; three impacts accumulate it: 1e-9.
TOL_SCALE = 1e-9

# An engine run: (label, engine, options of validation.engines.run), labelled as ``rigid compare`` labels them.
MUJOCO_RK4 = ("mujoco rk4", "mujoco", {"integrator": "rk4"})
PYBULLET = ("pybullet", "pybullet", {})
PYBULLET_MAXIMAL = ("pybullet maximal", "pybullet", {"bodies": "maximal"})
# Each engine as a user gets it, every setting at the engine's own default (``compare.OUT_OF_THE_BOX``: MuJoCo's
# Euler, solref (0.02, 1), solimp (0.9, 0.95, …), pyramidal cone; pybullet's damping 0.04, restitution threshold
# 0.2 m/s, the 100 m/s and rad/s clamp, sleeping). In free flight MuJoCo's contact settings act on nothing, so
# there "mujoco defaults" is MuJoCo's Euler; pybullet's damping, clamp and sleeping act in free flight too.
OUT_OF_THE_BOX = {c.engine: (c.label, c.engine, c.options) for c in _COMPARED_OUT_OF_THE_BOX}
EULER = (("lecture's euler", {"integrator": "euler"}),)


def tuning(label):
    """"out of the box" for an engine's own defaults, "tuned" for a configuration chosen here."""
    return "out of the box" if label in {row[0] for row in OUT_OF_THE_BOX.values()} else "tuned"


def beside_defaults(*tuned):
    """A case's engine runs: for each engine among the ``tuned`` ones its out-of-the-box row first, then its
    tuned ones (the order of ``rigid compare``)."""
    rows = []
    for engine in dict.fromkeys(row[1] for row in tuned):
        rows += [OUT_OF_THE_BOX[engine], *(row for row in tuned if row[1] == engine)]
    return tuple(rows)

# Every engine configuration a case with a scene runs, each engine out of the box first: a case that leaves one
# out says why (``Case.not_run``).
ENGINE_CONFIGURATIONS = beside_defaults(MUJOCO_RK4, PYBULLET, PYBULLET_MAXIMAL)
ALL_ENGINES = ENGINE_CONFIGURATIONS

# What a case's figure is held against, as the tables tag it (the contact section's tags, and two of this suite's).
CLOSED_FORM = "closed form"  # unique physics: an exact property or value of the motion (R ∈ SO(3), v⁺ = −ε v⁻)
INDEPENDENT = "independent solve"  # validation.referee: Euler's equations by DOP853 at rtol 1e-13, no shared code
GROWTH = "growth ratio"  # the run against itself: its error over the run over its error in the first tenth
COUNT = "count"  # faults counted: any is one too many
REFERENCE_KINDS = (CLOSED_FORM, INDEPENDENT, GROWTH, COUNT)


def not_run_reasons(case):
    """{label: why} of every configuration of ENGINE_CONFIGURATIONS the case does not run: a probe runs none (it
    is no one scene an engine could be given); otherwise the case's own ``not_run`` (tests/test_stability_engines.py
    checks that a configuration left out always has its reason there)."""
    labels = [row[0] for row in ENGINE_CONFIGURATIONS]
    if case.scene is None:
        return {label: "a probe, not one scene: nothing for an engine to run" for label in labels}
    run = {row[0] for row in case.engines}
    given = dict(case.not_run)
    return {label: given.get(label, "") for label in labels if label not in run}


def builtin_text(case):
    """"the built-in `NAME`" where the case runs a built-in scene under its own name, with what it changes
    (duration, sampling), else ""."""
    found = case.builtin()
    if not found:
        return ""
    name, changes = found
    said = ", ".join(f"{k} {v:g} s" if isinstance(v, (int, float)) else f"{k} {v}" for k, v in changes.items())
    own = float(_builtin(name)().duration)
    _, duration = case.steps()
    if "duration" in changes and duration is not None and duration != changes["duration"]:
        said += f"; run here for {duration:g} s" + (", the built-in's own duration" if duration == own else "")
    return f"the built-in `{name}`" + (f", {said}" if said else "")


CASES = (
    Case("intermediate-axis-long",
         f"a spin about the intermediate axis for {RACKET_PERIODS} periods of ω(t) with `splitting` at "
         f"{RACKET_STEPS_PER_PERIOD} steps per period: the energy error stays bounded "
         "(max over the run ≤ 2 × max over its first tenth)",
         2.0, "×", scene=lambda: _racket(RACKET_PERIODS), options={"integrator": "splitting"},
         metric=energy_drift_ratio, engines=ALL_ENGINES,
         reference=GROWTH,
         why=("a bounded error reaches its size in the first tenth and stays (1); one growing linearly "
              "reads ~10"),
         contrast=(("lecture's euler (100× smaller step, 5 periods)",
                    {"integrator": "euler", "dt": _racket_period() / (100 * RACKET_STEPS_PER_PERIOD),
                     "duration": 5 * _racket_period()}),),
         short=({"duration": 1000 * _racket_period()}, "1000 periods")),
    Case("fast-spin-energy",
         "a box spinning at 200 rad/s 0.01 rad off its major axis, `splitting` at dt = 1e-3 for 10 s "
         "(|ω|dt = 0.2): the energy error stays bounded (max over the run ≤ 2 × max over its first tenth)",
         2.0, "×", scene=lambda: _fast_spin(200.0, 1e-3, 10.0), options={"integrator": "splitting"},
         # "mujoco defaults" is MuJoCo's Euler here (free flight): it blows up, and MuJoCo resets the state
         metric=energy_drift_ratio, engines=ALL_ENGINES,
         reference=GROWTH,
         why=("a bounded error reaches its size in the first tenth and stays (1); one growing linearly "
              "reads ~10"), contrast=EULER, fast=True),
    Case("fast-spin-orthonormal",
         "the same box: R stays a rotation, max ‖RᵀR − I‖ ≤ 1e-10 over the 10⁴ steps",
         1e-10, "", scene=lambda: _fast_spin(200.0, 1e-3, 10.0), options={"integrator": "splitting"},
         metric=orthonormality, engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why=("a rotation has RᵀR = I exactly; a rounding of 1e-16 repeated every step adds to 1e-12 over "
              "10⁴ steps, and 1e-10 leaves a factor 100"),
         contrast=(("rk4 (R as 9 numbers)", {"integrator": "rk4"}),),
         fast=True),
    Case("fast-spin-1-100",
         "inertia ratio 1:100 (moments 1, 99.5, 100 kg m²), |ω|dt = 0.5, 0.01 rad off the major axis, "
         "`rk4_body`, 10⁴ steps: no drift into tumbling (the rotational energy stays within a tenth of the way "
         "to the separatrix energy L²/(2 J2), J2 the middle principal moment); `splitting` and `rkmk4` keep |L| "
         "and a bounded energy error, "
         "yet cross it (the axes' turns of 0.5 rad do not commute)",
         0.1, "", scene=lambda: _fast_spin(500.0, 1e-3, 10.0, moments=[1.0, 99.5, 100.0]),
         options={"integrator": "rk4_body"}, metric=tumble_fraction, engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why=("the exact motion keeps T and |L| (0 of the way); 1 is a tumble, a tenth tells drifting from"
              " holding"),
         contrast=(("splitting", {"integrator": "splitting"}), ("rkmk4", {"integrator": "rkmk4"}), *EULER),
         fast=True),
    *(Case(f"so3-1e6-{method}",
           f"`{method}` keeps R on SO(3) over 10⁶ steps of a tumbling box (dt = 1e-3, |ω| = 5 rad/s): "
           f"max ‖RᵀR − I‖ ≤ {TOL_SO3:g}",
           TOL_SO3, "", scene=lambda: _fast_spin(5.0, 1e-3, 1000.0, tilt=0.7), options={"integrator": method},
           metric=orthonormality, engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="a rotation has RᵀR = I exactly; round-off walking √(10⁶)·1e-16 = 1e-13, a factor 10 above",
           short=({"duration": 50.0}, "5·10⁴ steps"))
      for method in ("symplectic_euler", "splitting", "rk4_body", "rkmk4")),
    Case("degenerate-bodies-exact",
         "`exact` on a thin rod (principal moments J_min/J_max = 1e-6), a plate with J1 + J2 = J3, a symmetric "
         "top and a sphere, "
         f"10 s: max orientation error against an independent DOP853 solve ≤ {TOL_EXACT:g} rad, nothing NaN",
         TOL_EXACT, "rad", scene=_degenerate_bodies, options={"integrator": "exact"}, metric=referee_error,
         engines=ALL_ENGINES,
         reference=INDEPENDENT,
         why="the referee's own error over 10–20 s: ~1e-9 rad near the separatrix, 1e-11 elsewhere",
         fast=True),
    Case("separatrix-exact",
         "`exact` on spins on the separatrix (|L|² = 2E·J2) and within 1e-12 of it on either side, 5 s: max "
         f"orientation error against the independent solve ≤ {TOL_EXACT:g} rad, nothing NaN",
         TOL_EXACT, "rad", scene=_separatrix_bodies, options={"integrator": "exact"}, metric=referee_error,
         engines=ALL_ENGINES,
         reference=INDEPENDENT,
         why=("the referee's own error: ~1e-9 rad near the separatrix; over 5 s round-off grows only to "
              "~1e-13 rad"), fast=True),
    Case("mass-ratio-1e6",
         "a 1 g sphere hits a 1 t sphere at 1 m/s (ε = 0.5): v_rel⁺ = −ε v_rel⁻ and total momentum, each to "
         f"{TOL_IMPACT_LAW:g} relative",
         TOL_IMPACT_LAW, "", scene=lambda: _two_spheres(1e-3, 1e3), options={"integrator": "exact"},
         metric=impact_law_error, engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why=("round-off of the speeds (~1e-16) times the mass ratio's conditioning (1e6), a factor 10 "
              "above"), fast=True),
    Case("grazing-impact",
         f"a ball meeting the plane at {GRAZING_SPEED:g} m/s while sliding at 1 m/s (ε = 0.5, no gravity): it "
         "rebounds at ε times that (relative error ≤ 1e-6) and never ends below the plane",
         1e-6, "", scene=_grazing, options={"integrator": "rk4"}, metric=grazing_error,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="1e-6 of the 5e-8 m/s rebound is 5e-14 m/s, a few hundred ulps of the 1 m/s sliding speed",
         fast=True),
    Case("box-flat-landing",
         "a box landing exactly flat on its four corners at once (simultaneous contacts): max |ω| ≤ 1e-9 rad/s",
         1e-9, "rad/s", scene=_builtin("box-flat-drop"), options={"integrator": "rk4"}, metric=spin_after_landing,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why=("by symmetry the simultaneous impulses give no spin; their round-off, ~1e-16 of the landing "
              "speed over the box's half-size, is ~1e-14 rad/s"), fast=True),
    Case("box-edge-landing",
         "a box landing on an edge (tilted 30°): the mechanical energy never rises (max (E − E0)/E0 ≤ 1e-9)",
         1e-9, "", scene=_edge_landing, options={"integrator": "rk4"}, metric=energy_gain,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="contact only takes energy; round-off of E over 1500 steps stays ~1e-13 of E0", fast=True),
    Case("box-corner-balance",
         f"a cube balanced on one corner at rest stays balanced for 1 s: tilt of its diagonal ≤ {TOL_CORNER_TILT:g} rad",
         TOL_CORNER_TILT, "rad", scene=_corner_balance, options={"integrator": "rk4"}, metric=corner_tilt,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="only round-off tips it, grown at λ = √(3√3 g/a) ≈ 16/s (frictionless corner): ~2e-13 rad after 1 s, "
             "measured; falling is 0.6 rad",
         fast=True),
    Case("elastic-ball-200",
         f"the built-in `elastic-ball` (ε = 1, its bottom dropped from 0.9 m), {ELASTIC_BOUNCES} bounces: every apex "
         f"within {TOL_APEX:g} m of the drop height",
         TOL_APEX, "m", scene=_builtin("elastic-ball"), options={"integrator": "exact"}, metric=apex_error,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="a micrometre after 200 bounces; the exact flow's event times keep it to ~1e-13 m",
         contrast=(("symplectic_euler", {"integrator": "symplectic_euler"}),)),
    Case("bullet-thin-wall",
         "a 1 cm sphere at 100 m/s against a 1 cm wall at dt = 1e-2 (1 m per step): it is never found beyond "
         f"the wall's near face (its surface's largest x over the samples minus the face ≤ {TOL_WALL:g} m; "
         f"a tunnelling one flies on: {tunnel_distances()[0]:.3g} m beyond after the first step, "
         f"{tunnel_distances()[1]:.3g} m at the end of the run)",
         TOL_WALL, "m", scene=_builtin("bullet-wall"), options={"integrator": "rk4"}, metric=tunnelled,
         engines=ALL_ENGINES,
         reference=CLOSED_FORM, why="the time of impact leaves a touching pair within 1e-9 of its size", fast=True),
    Case("box-stack-1e5",
         f"three boxes stacked on the ground with friction, 10⁵ steps of dt = 1e-2: the top box moves ≤ "
         f"{TOL_STACK_DRIFT:g} m and the energy never rises",
         TOL_STACK_DRIFT, "m", scene=_builtin("box-stack", duration=1000.0, output_dt=1.0),
         options={"integrator": "symplectic_euler"}, metric=stack_drift, engines=ALL_ENGINES,
         reference=CLOSED_FORM,
         why="the box-stack scene's own criterion: a micrometre over 10⁵ steps, where rest is exact",
         short=({"duration": 10.0}, "10³ steps: a step of this stack costs ~13 ms")),
    Case("scale-invariance",
         "a bouncing ball (ε = 0.5) at 1 mm, 1 m and 1 km and at 1 g, 1 kg and 1 t: the dimensionless impact "
         f"times t_k √(g/h0) against the closed form, largest relative deviation ≤ {TOL_SCALE:g}",
         TOL_SCALE, "", probe=scale_spread, reference=CLOSED_FORM,
         why=("an impact is placed within 1e-10 of t₁ at any scale (the contact distance, 1e-9 of the "
              "size); three accumulate to 1e-9"), fast=True,
         step="dt = t₁/300 at each scale (t₁ the first impact; `exact`, event-driven), 3 t₁"),
    Case("overflow-stops-clearly",
         "the lecture's Euler at dt = 1 s on a fast spin leaves double precision: one error naming the body "
         "and the time (0 = it does)",
         0.0, "", probe=overflow_message, reference=COUNT,
         why="any other outcome is a fault", fast=True, step="dt = 1 s, 200 s (stops long before)"),
    Case("loader-fuzz",
         f"{FUZZ_SCENES} built-in scenes mutated at random (wrong types, extreme and subnormal numbers, missing "
         "and extra keys, duplicated bodies): tracebacks plus rejections that name no field = 0",
         0.0, "", probe=loader_failures, reference=COUNT,
         why="any traceback or unnamed rejection is a fault", step="— (loads scenes, simulates none)"),
)

FAST = tuple(c for c in CASES if c.fast)
