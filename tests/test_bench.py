"""The benchmark harness (its timings are printed, never asserted)."""

import json

import numpy as np
import pytest

from reference.integrators import INTEGRATORS
from validation import bench
from validation.cli import EXIT_BAD_INPUT, main


def test_bench_times_every_fixed_step_integrator_for_each_body_count():
    rows = bench.bench(steps=3, counts=(1, 4))
    assert [r["integrator"] for r in rows] == [n for n, it in INTEGRATORS.items() if it.fixed_step]
    for r in rows:
        assert r["us_per_step_1"] > 0 and r["us_per_step_4"] > 0
        assert r["us_per_body_step_ratio"] == pytest.approx(r["us_per_step_1"] / (r["us_per_step_4"] / 4))


def test_bench_bodies_are_valid_tumbling_bodies():
    system, state = bench.tumbling_bodies(5)
    np.testing.assert_allclose(state.R @ np.swapaxes(state.R, 1, 2), np.tile(np.eye(3), (5, 1, 1)), atol=1e-14)
    assert np.all(np.linalg.norm(state.omega(system.model), axis=1) > 0)


def test_bench_cli_json_and_bad_steps(capsys):
    assert main(["bench", "--only", "steps", "contact", "--steps", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {r["integrator"] for r in doc["bench"]} == {n for n, it in INTEGRATORS.items() if it.fixed_step}
    assert "numpy" in doc["versions"]
    assert {r["integrator"] for r in doc["contact"]} == set(bench.CONTACT_INTEGRATORS)
    assert main(["bench", "--steps", "0"]) == EXIT_BAD_INPUT
    assert "steps" in capsys.readouterr().err
    assert main(["bench", "--counts", "0"]) == EXIT_BAD_INPUT
    assert "counts" in capsys.readouterr().err


def test_bench_says_when_its_figures_are_noise_and_prints_versions(capsys):
    """Ten steps timed once are noise (the issue's example): the text says so under the section's table and
    ends with the versions; --json carries the same sentence under "noise"."""
    import numpy
    import scipy

    assert main(["bench", "--only", "steps", "--steps", "10", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    table, _, rest = out.partition("NOISE: the steps figures are noise")
    assert "µs/step" in table and rest  # under the table
    assert "--repeats 1" in rest.splitlines()[0] and "more --steps" in rest.splitlines()[0]
    versions = next(line for line in out.splitlines() if line.startswith("versions: "))
    assert f"numpy {numpy.__version__}" in versions and f"scipy {scipy.__version__}" in versions
    assert main(["bench", "--only", "steps", "--steps", "10", "--repeats", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["noise"]) == {"bench"} and doc["versions"]["numpy"] == numpy.__version__


def test_noise_is_a_short_run_or_one_repeat_of_a_run_too_short_to_stand_alone():
    from validation.timing import LONG_RUN

    long_enough = 10 * bench.NOISE_RUN  # well above the short-run floor, well below LONG_RUN
    assert long_enough < LONG_RUN
    assert bench.noise_note("steps", 0.5 * bench.NOISE_RUN, repeats=3) is not None  # short, even as a minimum
    assert bench.noise_note("steps", long_enough, repeats=1) is not None  # one run: no minimum over repeats
    assert bench.noise_note("steps", long_enough, repeats=3) is None
    assert bench.noise_note("steps", 2 * LONG_RUN, repeats=1) is None  # a long single run is a measurement


def test_shortest_run_is_steps_times_the_time_per_step():
    rows = [{"steps": 100, "us_per_step_1": 20.0, "us_per_step_64": 50.0, "us_per_body_step_ratio": 1e6}]
    assert bench.shortest_runs("steps", rows) == pytest.approx(100 * 20e-6)  # not the ratio column
    growth = {"counts": [1, 10], "steps": [1000, 100], "us_per_step": {"a": [5.0, 30.0], "b": [4.0, 60.0]}}
    assert bench.shortest_runs("growth", growth) == pytest.approx(min(1000 * 4e-6, 100 * 30e-6))


def test_contact_overhead_runs_only_the_broad_phase_for_bodies_apart():
    rows = bench.contact_overhead(steps=5, counts=(1, 3))
    assert [(r["integrator"], r["bodies"]) for r in rows] == [(i, n) for i in bench.CONTACT_INTEGRATORS for n in (1, 3)]
    for r in rows:
        assert r["narrow_phase_calls"] == 0  # apart: no pair ever reached the narrow phase
        assert r["ratio"] == pytest.approx(r["us_per_step_contact"] / r["us_per_step"])


def test_apart_scene_is_the_same_scene_with_and_without_contact():
    a, b = bench.apart_scene(4, False), bench.apart_scene(4, True)
    assert "contact" in b.effects and "contact" not in a.effects
    np.testing.assert_array_equal(a.initial_state().x, b.initial_state().x)


def test_growth_times_every_method_on_the_same_bodies_beside_mujoco():
    result = bench.free_growth(counts=(1, 3), repeats=1)
    labels = [label for label, _, _ in bench.FREE_METHODS]
    assert list(result["us_per_step"]) == labels
    assert result["ratio"]["mujoco euler"] == [1.0, 1.0]
    for label in labels:
        assert all(v > 0 for v in result["us_per_step"][label])
        a, b = result["us_per_step"][label], result["us_per_step"]["mujoco euler"]
        assert result["ratio"][label] == pytest.approx([x / y for x, y in zip(a, b)])
    assert np.isnan(result["exponent"]["euler"])  # no counts >= 100: no fit


def test_growth_and_effect_costs_keep_the_slowest_round_beside_the_minimum():
    # the spread the report's bench tables show: each figure the minimum of its rounds, beside their slowest
    result = bench.free_growth(counts=(1, 2), repeats=3)
    for label, values in result["us_per_step"].items():
        slowest = result["us_per_step_max"][label]
        assert len(slowest) == len(values) and all(m >= v > 0 for v, m in zip(values, slowest)), label
    for row in bench.effect_costs(n=2, steps=5, repeats=3):
        assert row["us_per_step_max"] >= row["us_per_step"] > 0, row["effects"]


def test_fitted_exponent_recovers_a_power_law():
    counts = [100, 1000, 10000]
    assert bench.fitted_exponent(counts, [3e-4 * n**1.3 for n in counts]) == pytest.approx(1.3)
    assert bench.fitted_exponent([1, 10, 100, 1000], [5.0, 5.0, 7.0, 70.0]) == pytest.approx(1.0)  # from 100 up


def test_bench_scenes_are_what_they_say():
    boxes = bench.boxes_scene(5)
    assert boxes.effects == ("gravity",) and len(boxes.bodies) == 5
    resting = bench.resting_scene(4)
    s0, model = resting.initial_state(), resting.model()
    assert "contact" in resting.effects
    dynamic = np.flatnonzero(model.dynamic)
    np.testing.assert_allclose(s0.x[dynamic, 2], 0.1)  # every sphere touches the plane z = 0 (radius 0.1)
    gaps = np.linalg.norm(s0.x[dynamic, None, :2] - s0.x[None, dynamic, :2], axis=-1)[np.triu_indices(4, 1)]
    assert gaps.min() > 0.2  # and no sphere touches another


def test_mujoco_runner_steps_the_compiled_scene():
    scene = bench.boxes_scene(2)
    run = bench._mujoco_runner(scene, "euler", 7)
    run()
    assert run.session.d.time == pytest.approx(7 * scene.dt)


def test_race_entries_reach_the_target_and_exact_matches_the_independent_referee():
    from validation import builtin, race

    row = race.race_scene(builtin.resolve("spinning-projectile"), repeats=1)
    exact = row["points"][0]
    assert exact["method"] == "exact" and exact["error_against"] == "referee"
    assert exact["orientation_error"] < 1e-9  # the closed form against DOP853 on Euler's equations (2 s)
    for side in ("ours", "mujoco"):
        assert row[side]["orientation_error"] <= race.RACE_TARGET
    assert row["ratio"] == pytest.approx(row["ours"]["seconds"] / row["mujoco"]["seconds"])
    for side, name in (("ours", "reference"), ("mujoco", "mujoco")):  # each entry is its side's fastest in reach
        reached = [p["seconds"] for p in row["points"] if p["side"] == name and p["orientation_error"] <= race.RACE_TARGET]
        assert row[side]["seconds"] == min(reached)
    # MuJoCo's rollout is read back correctly: its finest RK4 run is close to the exact motion
    rk4 = [p for p in row["points"] if p["method"] == "mujoco rk4"]
    assert rk4[-1]["orientation_error"] < 1e-6


def test_simulate_path_splits_the_call_into_set_up_and_loop_beside_the_bare_step():
    """Two calls of simulate that differ by steps − 1 steps: loop and set-up add up to the whole call, and each
    ratio is its two figures (timings themselves are never asserted)."""
    rows = bench.simulate_path(n=3, steps=6, integrators=("symplectic_euler", "rk4"), every=(1, 2), repeats=1)
    assert [(r["integrator"], r["sample_every"]) for r in rows] == [
        ("symplectic_euler", 1), ("rk4", 1), ("symplectic_euler", 2), ("rk4", 2)]
    for r in rows:
        assert r["bodies"] == 3 and r["steps"] == 6 and r["us_per_step_bare"] > 0 and r["us_per_step_mujoco"] > 0
        whole = r["us_per_step_simulate"] * r["steps"]
        assert r["setup_ms"] * 1e3 + r["steps"] * r["us_per_step_loop"] == pytest.approx(whole)
        assert r["loop_over_bare"] == pytest.approx(r["us_per_step_loop"] / r["us_per_step_bare"])
        assert r["simulate_over_bare"] == pytest.approx(r["us_per_step_simulate"] / r["us_per_step_bare"])
        assert r["simulate_over_mujoco"] == pytest.approx(r["us_per_step_simulate"] / r["us_per_step_mujoco"])
        assert r["bare_over_mujoco"] == pytest.approx(r["us_per_step_bare"] / r["us_per_step_mujoco"])
    text = bench.format_simulate_path(rows)
    assert "the user's path" in text and "loop/bare" in text and "every 2" in text
    with pytest.raises(ValueError, match="steps"):
        bench.simulate_path(n=3, steps=1, repeats=1)


def test_bench_growth_reports_the_users_path_in_text_and_json(monkeypatch, capsys):
    import functools

    small = functools.partial(bench.simulate_path, n=2, steps=4, integrators=("symplectic_euler",), every=(1,))
    monkeypatch.setattr(bench, "simulate_path", small)
    assert main(["bench", "--only", "growth", "--counts", "1", "2", "--repeats", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (row,) = doc["simulate_path"]
    assert row["integrator"] == "symplectic_euler" and row["loop_over_bare"] > 0 and "growth" in doc
    assert main(["bench", "--only", "growth", "--counts", "1", "2", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert out.index("N free boxes under gravity") < out.index("the user's path: simulate on 2 free boxes")


def test_resting_bench_runs_mujoco_tuned_and_out_of_the_box_and_says_how_it_is_timed():
    """Beside the tuned "mujoco euler" (the adapter's contact) the resting bench runs "mujoco defaults", MuJoCo's own
    solref and pyramidal cone; its text says MuJoCo runs in C and that the exponent is of the whole step's cost."""
    pytest.importorskip("mujoco")
    result = bench.resting_growth(counts=(1, 2), repeats=1)
    assert list(result["us_per_step"]) == ["symplectic_euler", "mujoco euler", "mujoco defaults"]
    assert all(v > 0 for v in result["us_per_step"]["mujoco defaults"])
    scene = bench.resting_scene(2)
    defaults = bench._MujocoSteps(scene, bench.MUJOCO_OUT_OF_THE_BOX, 1).session.settings
    tuned = bench._MujocoSteps(scene, "euler", 1).session.settings
    assert defaults["cone"] == "pyramidal" and list(defaults["solref"]) == [0.02, 1.0]
    assert tuned["cone"] == "elliptic" and defaults["integrator"] == tuned["integrator"] == "mujoco Euler"
    text = bench.format_growth(result, "resting", per_body=True)
    assert "mujoco defaults" in text and "mujoco.mj_step(m, d, nstep)" in text
    assert "the cost of a whole step of all N bodies (1 + the slope of the per-body cells)" in text


def test_effect_costs_record_the_step_and_the_time_simulated():
    rows = bench.effect_costs(n=2, steps=5, repeats=1)
    for row in rows:
        assert row["dt"] == 1e-3 and row["simulated"] == pytest.approx(5e-3), row["effects"]
    assert "5 steps of dt = 0.001 s (0.005 s simulated)" in bench.format_effect_costs(rows)
