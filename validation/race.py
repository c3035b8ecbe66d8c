"""The accuracy race: on a torque-free body, who reaches a given orientation error first, in wall time.

    rows = race()                       # the built-in torque-free scenes of 10–20 s
    print(format_race(rows))            # per scene: our fastest, MuJoCo's fastest, and their ratio

For every candidate (a method at a step, or ``adaptive`` at a tolerance) the run's largest orientation
error over all output samples is measured against ``exact``; the wall time is the minimum over
``repeats`` timed runs after an untimed warm-up. A method's ladder goes from the output interval down by
halves and stops at the first step that reaches the target (a finer step only costs more) or when a step
already takes longer than the fastest candidate found so far (it cannot win). The fastest candidate of
each side that reaches the target is its entry; the ratio is ours over MuJoCo's.

Each side is given its best: ours is the whole ``reference.simulate`` call (scene to Trajectory); MuJoCo is
its C rollout (``mujoco.rollout``) from a compiled model, the compilation and the conversion of the
recorded states left out of its time. ``exact``'s own error, which cannot be measured against itself, is
measured against ``referee.torque_free_referee``, an independent solve of Euler's equations.

Every MuJoCo point records its steps (``nstep``, each of ``dt``: the ladder's steps divide the output interval)
and the settings its compiled model ran with (``settings``: the integrator, contact disabled). MuJoCo's entry is
also timed as the work-precision sweep times MuJoCo, ``mj_step(m, d, nstep)`` on the same model
(``sweep.MujocoCRun``, keys ``mj_step_seconds``…), in the same run, so that the two ways of timing MuJoCo in C
can be compared per step (``per_step_us``): where the race and the sweep name different MuJoCo steps, it is the
steps they try that differ (the race halves the output interval, the sweep takes 4, 2, 1 × the scene's dt and
splits each output interval into equal steps no longer than that), not the clock.
"""

from __future__ import annotations

import math

import numpy as np

from reference.algebra import quat_wxyz_to_matrix, rotation_angle_between

from .referee import referee_error
from .timing import format_seconds, timed_runs

__all__ = ["race", "format_race", "framing", "per_step_us", "mujoco_settings", "RACE_SCENES", "RACE_TARGET"]

# The built-in scenes of a single torque-free body (gravity acts at the COM) over 10–20 s.
RACE_SCENES = ("tumbling-projectile", "tennis-racket", "symmetric-top", "major-axis-spin")
RACE_TARGET = 1e-6  # rad: the largest orientation error a candidate may have over the run
LADDER = 8  # steps per method: output_dt, output_dt/2, … output_dt/2^7
OUR_METHODS = ("rk4_body", "rkmk4", "rk4", "splitting", "symplectic_euler")
ADAPTIVE_RTOLS = (1e-6, 1e-8, 1e-10)
MUJOCO_INTEGRATORS = ("rk4", "implicitfast", "euler")
# Timed runs per candidate, the minimum kept (noise only ever adds): the winners take 1–25 ms, where a spell
# of the machine's jitter is a tenth of the figure; with 3 runs one ratio moved from 0.38 to 0.51 between two
# otherwise identical report runs, with 7 the minimum is reached far more often (the race takes ~50 s).
RACE_REPEATS = 7
# s: no further timed run of a candidate once its runs would pass this (``timing.timed_runs``): a losing step that
# takes seconds is timed once or twice, not seven times (the points say how many runs each had)
RACE_BUDGET = 2.0


def _angle(R, R_exact, ids):
    return float(np.max(rotation_angle_between(R[:, ids], R_exact[:, ids])))


class _MujocoRollout:
    """One compiled MuJoCo model of ``scene`` at step dt, rolled out in C; R at the output times."""

    def __init__(self, scene, integrator, dt):
        import mujoco
        from mujoco import rollout

        from .engines import mujoco_adapter

        self._rollout = rollout.rollout
        model, state0 = scene.model(), scene.initial_state()
        self.session = mujoco_adapter.Session(scene, model, state0, dt=dt, integrator=integrator)
        m, d = self.session.m, self.session.d
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, self.initial, spec)
        self.every = int(round(scene.output_dt / dt))
        self.nstep = self.every * int(round(scene.duration / scene.output_dt))
        self.out = np.empty((1, self.nstep, self.initial.size))
        self.state0 = state0

    def run(self):
        self._rollout(self.session.m, self.session.d, self.initial[None], nstep=self.nstep, state=self.out)
        return self.out

    def rotations(self, out):
        """R (T, N, 3, 3) at the output times, in our body frames (R = Q Vᵀ), the first sample the initial one."""
        s = self.session
        samples = out[0, self.every - 1 :: self.every]
        R = np.repeat(self.state0.R[None], len(samples) + 1, axis=0)
        for i, qa in zip(s.ids, s.qadr):
            q = samples[:, 1 + qa + 3 : 1 + qa + 7]  # the state starts with the time, then qpos
            R[1:, i] = quat_wxyz_to_matrix(q / np.linalg.norm(q, axis=1, keepdims=True)) @ s.V[i].T
        return R


def _ladder(scene, candidate, best_time, repeats):
    """Halve the step from the output interval until ``candidate(dt)`` -> (Timing, error[, extra fields]) reaches
    the target or costs more than ``best_time``; the points tried."""
    points = []
    for k in range(LADDER):
        dt = scene.output_dt / 2**k
        timing, error, *extra = candidate(dt)
        points.append({"dt": dt, **_times(timing), "orientation_error": error, **(extra[0] if extra else {})})
        if error <= RACE_TARGET or timing.min > best_time:
            break
    return points


def _times(timing):
    """A point's timing fields: the minimum (``seconds``, the figure), the slowest run and the number of runs."""
    return {"seconds": timing.min, "seconds_max": timing.max, "runs": timing.runs}


def mujoco_settings(session):
    """The settings a race's compiled MuJoCo model ran with, from its session: the integrator and the contact (the
    race's scenes are torque-free, so contact is disabled and no contact setting acts)."""
    return {k: session.settings[k] for k in ("integrator", "contact") if k in session.settings}


def per_step_us(p, prefix=""):
    """µs per step of a MuJoCo point (``prefix`` "mj_step_": its time as the sweep takes it), or None."""
    seconds = p.get(f"{prefix}seconds")
    return None if seconds is None or not p.get("nstep") else seconds / p["nstep"] * 1e6


def _fastest(points):
    ok = [p for p in points if p["orientation_error"] <= RACE_TARGET]
    return min(ok, key=lambda p: p["seconds"]) if ok else None


def race_scene(scene, repeats=RACE_REPEATS, progress=None):
    """Both sides' candidates on one scene; {"scene", "ours", "mujoco", "ratio", "points"}."""
    import reference as rb

    say = progress or (lambda message: None)
    say(f"race {scene.name}: exact")
    exact, t_exact = timed_runs(lambda: rb.simulate(scene, integrator="exact"), repeats, RACE_BUDGET)
    ids = np.flatnonzero(np.isfinite(exact.m))
    points = [{"side": "reference", "method": "exact", **_times(t_exact),
               "orientation_error": referee_error(scene, exact, ids), "error_against": "referee"}]
    best = {"reference": t_exact.min, "mujoco": math.inf}

    for rtol in ADAPTIVE_RTOLS:
        say(f"race {scene.name}: adaptive rtol={rtol:g}")
        traj, timing = timed_runs(lambda: rb.simulate(scene, integrator="adaptive", rtol=rtol, atol=rtol), repeats,
                                    RACE_BUDGET)
        points.append({"side": "reference", "method": "adaptive", "rtol": rtol, **_times(timing),
                       "orientation_error": _angle(traj.R, exact.R, ids)})
        if points[-1]["orientation_error"] <= RACE_TARGET:
            best["reference"] = min(best["reference"], timing.min)
            break

    for name in OUR_METHODS:
        def ours(dt, name=name):
            say(f"race {scene.name}: {name} dt={dt:g}")
            traj, timing = timed_runs(lambda: rb.simulate(scene, integrator=name, dt=dt), repeats, RACE_BUDGET)
            return timing, _angle(traj.R, exact.R, ids)
        for p in _ladder(scene, ours, best["reference"], repeats):
            points.append({"side": "reference", "method": name, **p})
            if p["orientation_error"] <= RACE_TARGET:
                best["reference"] = min(best["reference"], p["seconds"])

    for integrator in MUJOCO_INTEGRATORS:
        def theirs(dt, integrator=integrator):
            say(f"race {scene.name}: mujoco {integrator} dt={dt:g}")
            roll = _MujocoRollout(scene, integrator, dt)
            out, timing = timed_runs(roll.run, repeats, RACE_BUDGET)
            return timing, _angle(roll.rotations(out), exact.R, ids), {
                "nstep": roll.nstep, "settings": mujoco_settings(roll.session), "timed": "mujoco.rollout (C)"}
        for p in _ladder(scene, theirs, best["mujoco"], repeats):
            points.append({"side": "mujoco", "method": f"mujoco {integrator}", **p})
            if p["orientation_error"] <= RACE_TARGET:
                best["mujoco"] = min(best["mujoco"], p["seconds"])

    ours = _fastest([p for p in points if p["side"] == "reference"])
    theirs = _fastest([p for p in points if p["side"] == "mujoco"])
    if theirs is not None:  # the winner timed the sweep's way too (mj_step × nstep), to compare the two C timings
        from .sweep import MujocoCRun

        say(f"race {scene.name}: {theirs['method']} dt={theirs['dt']:g} as mj_step × nstep")
        c_run = MujocoCRun(scene, theirs["dt"], integrator=theirs["method"].removeprefix("mujoco "))
        _, c_timing = timed_runs(c_run.run, repeats, RACE_BUDGET)
        theirs.update(mj_step_seconds=c_timing.min, mj_step_seconds_max=c_timing.max, mj_step_runs=c_timing.runs,
                      mj_step_nstep=c_run.nstep)
    ratio = ours["seconds"] / theirs["seconds"] if ours and theirs else float("nan")
    return {"scene": scene.name, "duration": scene.duration, "output_dt": scene.output_dt, "target": RACE_TARGET,
            "ours": ours,
            "mujoco": theirs, "ratio": ratio, "points": points}


def race(names=RACE_SCENES, repeats=RACE_REPEATS, progress=None):
    """``race_scene`` for each built-in scene in ``names``."""
    from . import builtin

    return [race_scene(builtin.resolve(name), repeats, progress) for name in names]


def _where(p):
    return f"dt={p['dt']:g}" if "dt" in p else f"rtol={p['rtol']:g}" if "rtol" in p else "closed form"


def _timing(p):
    from .timing import Timing

    return Timing(p["seconds"], p.get("seconds_max", p["seconds"]), p.get("runs", 1))


def _entry(p):
    if p is None:
        return "none reaches it"
    steps = f" ({p['nstep']} steps)" if p.get("nstep") else ""
    return f"{p['method']} {_where(p)}{steps}: {format_seconds(_timing(p))}; {p['orientation_error']:.1e} rad"


def _name(p):
    if p is None:
        return "none"
    if p["method"] == "exact":
        return "the closed form (exact)"
    return p["method"].removeprefix("mujoco ").replace("rk4", "RK4").replace("euler", "Euler") \
        if p["side"] == "mujoco" else p["method"]


def framing(rows):
    """What the race is, from its rows: "the fastest configuration of each side that reaches 1e-6 rad — ours the
    closed form (exact) in 4 of 4 scenes, MuJoCo's RK4 in 4 of 4"."""
    def winners(side):
        names = [_name(r[side]) for r in rows]
        counts = {n: names.count(n) for n in dict.fromkeys(names)}
        return ", ".join(f"{n} in {k} of {len(rows)} scene{'s' if len(rows) > 1 else ''}" for n, k in counts.items())

    return (f"the fastest configuration of each side that reaches {RACE_TARGET:g} rad (the largest orientation error "
            f"over the run): ours {winners('ours')}; MuJoCo's {winners('mujoco')}. It is not one method against "
            "another at the same step: each side's winner is whatever of its methods and steps gets there first")


def format_race(rows):
    lines = [f"accuracy race: {framing(rows)} "
             "(ours: the whole simulate call; MuJoCo: its C rollout, compilation excluded, contact disabled; times: "
             "the minimum of the runs, with the spread)",
             f"{'scene':<22}{'simulated':>10}  {'ours':<70}{'MuJoCo':<80}{'ratio':>7}"]
    for r in rows:
        lines.append(f"{r['scene']:<22}{r['duration']:>8g} s  {_entry(r['ours']):<70}{_entry(r['mujoco']):<80}"
                     f"{r['ratio']:>6.2f}×")
    return "\n".join(lines)
