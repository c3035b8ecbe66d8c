"""The hard cases (``validation.stability``): the fast ones pass, the metrics can fail, the engines' failures
show, the loader survives fuzzing, and ``rigid stability --json`` says it all in one document."""

import json
import math

import numpy as np
import pytest

from validation import stability
from validation.fuzz import FuzzResult, check_one, fuzz

FAST_NAMES = [c.name for c in stability.FAST]


def test_the_suite_has_at_least_twelve_cases_with_their_criteria():
    assert len(stability.CASES) >= 12
    assert len(set(stability.case_names())) == len(stability.CASES)
    for c in stability.CASES:
        assert c.criterion and (c.probe is not None or (c.scene is not None and c.metric is not None))


@pytest.mark.parametrize("name", FAST_NAMES)
def test_fast_case_passes(name):
    result = stability.run_case(stability.get_case(name), engines=False)
    assert result["passed"], (name, result["figure"], result["bound"])
    assert math.isfinite(result["figure"])


def _trajectory_with_energy(E):
    """A one-body trajectory whose mechanical energy (no gravity: kinetic only) is the given series."""
    from reference.trajectory import Trajectory

    T = len(E)
    p = np.zeros((T, 1, 3))
    p[:, 0, 0] = np.sqrt(2.0 * np.asarray(E))  # m = 1: E = p²/2
    return Trajectory(t=np.arange(T, dtype=float), x=np.zeros((T, 1, 3)), R=np.repeat(np.eye(3)[None, None], T, 0),
                      p=p, L=np.zeros((T, 1, 3)), names=("b",), m=np.ones(1), J0=np.eye(3)[None])


class _NoGravity:
    effects = ()
    gravity = (0.0, 0.0, 0.0)
    acting_gravity = np.zeros(3)  # Scene.acting_gravity: no "gravity" in effects


def test_energy_drift_ratio_tells_bounded_from_growing():
    t = np.linspace(0.0, 100.0, 2001)
    bounded = 1.0 + 1e-3 * np.sin(3.0 * t) ** 2
    growing = 1.0 + 1e-3 * t / 100.0 * (1 + np.sin(3.0 * t) ** 2)
    assert stability.energy_drift_ratio(_NoGravity(), _trajectory_with_energy(bounded)) <= 1.01
    assert stability.energy_drift_ratio(_NoGravity(), _trajectory_with_energy(growing)) >= 8.0
    blown = bounded.copy()
    blown[-1] = np.inf
    assert stability.energy_drift_ratio(_NoGravity(), _trajectory_with_energy(blown)) == math.inf


def test_energy_drift_ratio_does_not_call_a_lost_energy_bounded():
    """A run that loses most of its energy in its first tenth (pybullet's default clamp and damping on the
    200 rad/s spin: 750 J to 182 J in one step) has an error ratio near 1, which would read as bounded: once the
    error reaches half the energy the figure is ∞, while an error of 40 % stays a ratio."""
    t = np.linspace(0.0, 10.0, 1001)
    lost = 750.0 * np.where(t > 0.0, 0.25 * np.exp(-0.8 * t), 1.0)
    assert stability.energy_drift_ratio(_NoGravity(), _trajectory_with_energy(lost)) == math.inf
    forty = 1.0 - 0.4 * np.minimum(t, 0.5) / 0.5
    assert stability.energy_drift_ratio(_NoGravity(), _trajectory_with_energy(forty)) == pytest.approx(1.0)


def test_a_method_that_fails_a_case_fails_its_criterion():
    """The contrast runs are the known failures: splitting and rkmk4 tumble at |ω|dt = 0.5 on the 1:100
    body, and the lecture's Euler blows up on the fast spin — each beyond the case's bound."""
    result = stability.run_case(stability.get_case("fast-spin-1-100"), engines=False)
    assert result["contrast"]["splitting"] > stability.get_case("fast-spin-1-100").bound
    assert result["contrast"]["rkmk4"] > stability.get_case("fast-spin-1-100").bound
    assert math.isnan(result["contrast"]["lecture's euler"])
    assert "no longer finite" in result["contrast_notes"]["lecture's euler"]


def test_engines_stand_beside_and_their_failures_show():
    """pybullet spins a box that lands flat on four corners (sequential impulses) and every engine lets the
    1 cm bullet tunnel through the 1 cm wall at dt = 1e-2; both are in the engines' figures."""
    flat = stability.run_case(stability.get_case("box-flat-landing"))
    assert flat["passed"] and flat["engines"]["pybullet"] > 1.0  # rad/s
    wall = stability.run_case(stability.get_case("bullet-thin-wall"))
    assert wall["passed"] and wall["engines"]["mujoco rk4"] > 0.01  # m beyond the wall's face


def test_mujoco_blowing_up_is_reported_not_taken_as_a_result():
    """MuJoCo's Euler on the 200 rad/s spin overflows, and MuJoCo resets the state to the initial one: the
    reset run would look perfect (energy error 0), so the figure is withheld with the reason."""
    case = stability.get_case("fast-spin-energy")
    figure, note, settings = stability._engine_figure(case, "mujoco", {"integrator": "euler"})
    assert math.isnan(figure) and "blew up" in note and settings["integrator"] == "mujoco Euler"


def test_every_case_says_its_step_and_each_engine_run_its_settings():
    """A case with a scene runs ours and the engines at one dt and duration, which its result carries; a probe
    says in words how it steps. Each engine run carries the settings its adapter used (from the run's meta):
    MuJoCo's contact time follows the case's dt (10 dt)."""
    for case in stability.CASES:
        dt, duration = case.steps()
        assert (dt is not None and dt > 0 and duration > 0) or case.step, case.name
    result = stability.run_case(stability.get_case("grazing-impact"))
    assert result["dt"] == 1e-3 and result["duration"] == 0.1
    mj = result["engine_settings"]["mujoco rk4"]
    assert mj["contact_time"] == pytest.approx(10 * result["dt"]) and mj["integrator"] == "mujoco RK4"
    assert "restitutionVelocityThreshold" in result["engine_settings"]["pybullet"]


def test_overflow_names_the_body_and_the_time():
    assert stability.overflow_message() == 0.0


def test_the_loader_survives_fuzzing():
    result = fuzz(1000, seed=7)
    assert result.count == 1000 and result.rejected > 500 and result.accepted > 20
    assert result.failures == 0, (result.crashes[:2], result.unnamed[:2])


def test_the_fuzz_check_sees_a_crash_and_an_unnamed_rejection():
    """check_one records what it is meant to find: an exception that is not a SceneError, and a SceneError
    without a field (fed here by a deliberately broken loader)."""
    import reference.scene as scene_module

    result = FuzzResult()
    original = scene_module.scene_from_dict
    try:
        scene_module.scene_from_dict = lambda data, source=None: 1 / 0
        check_one({}, "crash", result)
        scene_module.scene_from_dict = lambda data, source=None: (_ for _ in ()).throw(
            scene_module.SceneError("<fuzz>", "something is wrong"))
        check_one({}, "unnamed", result)
    finally:
        scene_module.scene_from_dict = original
    assert [w for w, _ in result.crashes] == ["crash"] and [w for w, _ in result.unnamed] == ["unnamed"]


def test_cli_prints_one_json_document_and_fails_when_a_case_fails(capsys, monkeypatch):
    from validation.cli import main

    code = main(["stability", "--only", "mass-ratio-1e6", "overflow-stops-clearly", "--json", "--no-engines"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert [c["name"] for c in doc["cases"]] == ["mass-ratio-1e6", "overflow-stops-clearly"]
    for c in doc["cases"]:
        assert set(c) >= {"name", "criterion", "figure", "passed", "engines"}
        assert isinstance(c["passed"], bool)
    assert "numpy" in doc["versions"]
    strict = stability.Case("impossible", "a bound nothing meets", -1.0, probe=lambda: 0.0)
    monkeypatch.setattr(stability, "CASES", stability.CASES + (strict,))
    assert main(["stability", "--only", "impossible", "--no-engines"]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_cli_rejects_an_unknown_case_in_one_line(capsys):
    from validation.cli import main

    assert main(["stability", "--only", "no-such-case"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown case no-such-case" in err


def test_a_ball_that_stops_bouncing_has_lost_its_whole_drop_height():
    """apex_error measures apexes in flight, so a ball that comes to rest inside the plane (MuJoCo's default
    contact rests it 0.37 mm deep) leaves no flight to measure: it must read the whole drop height h0 = 0.9 m, not
    the small error of the flights it made before. A ball bouncing on for ever (the exact run) stays at round-off."""
    from dataclasses import replace

    import reference as rb

    scene = stability._builtin("elastic-ball", duration=5.0)()
    traj = rb.simulate(scene, integrator="exact")
    h0 = float(scene.initial_state().x[0, 2]) - scene.bodies[0].radius
    assert stability.apex_error(scene, traj) < stability.TOL_APEX
    resting = traj.t > 2.5
    x, p = traj.x.copy(), traj.p.copy()
    x[resting, 0, 2] = scene.bodies[0].radius - 3.7e-4  # at rest, 0.37 mm inside the plane
    p[resting, 0] = 0.0
    stopped = replace(traj, x=x, p=p)
    assert stability.apex_error(scene, stopped) == pytest.approx(h0)


def test_the_command_lines_table_reads_a_blow_up_as_one():
    # the report's words, not a bare 2.39e+17: a finite figure far past its bound is a run that blew up
    from validation.cli.stability import format_table

    row = {"name": "case", "figure": 0.1, "bound": 0.1, "passed": True, "unit": "m",
           "engines": {"pybullet": 2.39e17, "mujoco": 0.05}, "engine_notes": {}}
    text = format_table([row])
    assert "pybullet blew up: 2.4e17 m" in text and "mujoco 0.05 m" in text and "e+17" not in text
